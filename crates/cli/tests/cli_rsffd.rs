//! `ffdkit fit`, `ffdkit deform` and `ffdkit flatten` run as a user would: identity round trip,
//! properties and normals kept, one-line errors with exit code 2, nothing written on failure.

mod common;

use std::path::{Path, PathBuf};

use common::{ffdkit, s, stderr};
use ffdkit_geom::io;
use ffdkit_geom::{PointCloud, Property, PropertyValues, Scalar, Vec3};
use ffdkit_rsffd::file::RuledSurfaceFile;
use ffdkit_synth::{PlankDims, SampleOptions, sample_arc_plank};

/// A 6 m plank bent by 0.3 m and twisted by 0.2 rad (≈ 3 k points) with a colour and unit
/// normals (the plank's face normal), positions in f64.
fn plank_cloud(dir: &Path) -> (PathBuf, PointCloud) {
    let dims = PlankDims {
        length: 6.0,
        width: 0.4,
        thickness: 0.05,
    };
    let opts = SampleOptions {
        density: 1250.0,
        noise: 0.001,
        seed: 4,
        ..SampleOptions::default()
    };
    let plank = sample_arc_plank(dims, 0.3, 0.2, &opts).unwrap();
    let n = plank.points.len();
    let normals: Vec<Vec3> = plank
        .local
        .iter()
        .map(|l| plank.shape.frame(l.x).thickness)
        .collect();
    let float = |k: usize| PropertyValues::F32(normals.iter().map(|v| v[k] as f32).collect());
    let cloud = PointCloud {
        positions: plank.points,
        properties: vec![
            Property {
                name: "red".into(),
                values: PropertyValues::U8((0..n).map(|i| (i % 251) as u8).collect()),
            },
            Property {
                name: "nx".into(),
                values: float(0),
            },
            Property {
                name: "ny".into(),
                values: float(1),
            },
            Property {
                name: "nz".into(),
                values: float(2),
            },
        ],
        position_scalar: Scalar::F64,
    };
    let path = dir.join("plank.ply");
    io::write_cloud(&path, &cloud).unwrap();
    (path, cloud)
}

fn fit(dir: &Path, cloud: &Path) -> PathBuf {
    let ruled = dir.join("ruled.json");
    let out = ffdkit(&["fit", s(cloud), "--out", s(&ruled), "--skeleton", "slices"]);
    assert!(out.status.success(), "{}", stderr(&out));
    ruled
}

fn read_file(path: &Path) -> RuledSurfaceFile {
    serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap()
}

fn write_file(path: &Path, f: &RuledSurfaceFile) {
    std::fs::write(path, serde_json::to_string(f).unwrap()).unwrap();
}

fn normals(c: &PointCloud) -> Vec<Vec3> {
    let p = |name: &str| c.property(name).unwrap().values.clone();
    let (x, y, z) = (p("nx"), p("ny"), p("nz"));
    (0..c.len())
        .map(|i| Vec3::new(x.get_f64(i), y.get_f64(i), z.get_f64(i)))
        .collect()
}

/// `ffdkit deform CLOUD --ruled RULED --target TARGET --out OUT` as argument strings.
fn deform_args<'a>(
    cloud: &'a Path,
    ruled: &'a Path,
    target: &'a Path,
    out: &'a Path,
) -> [&'a str; 8] {
    [
        "deform",
        s(cloud),
        "--ruled",
        s(ruled),
        "--target",
        s(target),
        "--out",
        s(out),
    ]
}

/// Runs `ffdkit deform`, expects success and reads the output.
fn deform_ok(cloud: &Path, ruled: &Path, target: &Path, out: &Path) -> PointCloud {
    let o = ffdkit(&deform_args(cloud, ruled, target, out));
    assert!(o.status.success(), "{}", stderr(&o));
    io::read_cloud(out).unwrap()
}

#[test]
fn fit_then_deform_by_a_copy_is_the_identity() {
    let dir = tempfile::tempdir().unwrap();
    let (cloud_path, cloud) = plank_cloud(dir.path());
    assert!((2000..4000).contains(&cloud.len()), "{}", cloud.len());
    let ruled = fit(dir.path(), &cloud_path);
    let file = read_file(&ruled);
    assert_eq!(
        (file.degree, file.control_points.len(), file.discrete_points),
        (3, 4, 100)
    );
    assert_eq!(file.twist, vec![0.0; 4]);
    assert!((file.length - 6.0).abs() < 0.1, "{}", file.length);
    assert_eq!(file.anisotropy, [1.0, 5.0, 10.0]);
    let target = dir.path().join("target.json");
    std::fs::copy(&ruled, &target).unwrap();
    let out_path = dir.path().join("out.ply");
    let back = deform_ok(&cloud_path, &ruled, &target, &out_path);
    assert_eq!(back.len(), cloud.len());
    let worst = back
        .positions
        .iter()
        .zip(&cloud.positions)
        .map(|(a, b)| (a - b).norm())
        .fold(0.0, f64::max);
    assert!(worst < 1e-9 * 6.0, "{worst}");
    assert_eq!(back.property("red"), cloud.property("red"));
    let worst_n = normals(&back)
        .iter()
        .zip(normals(&cloud))
        .map(|(a, b)| (a - b).norm())
        .fold(0.0, f64::max);
    assert!(worst_n < 1e-6, "{worst_n}");
}

#[test]
fn a_twisted_target_turns_points_and_normals_together() {
    let dir = tempfile::tempdir().unwrap();
    let (cloud_path, cloud) = plank_cloud(dir.path());
    let ruled = fit(dir.path(), &cloud_path);
    let mut file = read_file(&ruled);
    file.twist = vec![0.3; 4];
    let target = dir.path().join("target.json");
    write_file(&target, &file);
    let out_path = dir.path().join("out.ply");
    let back = deform_ok(&cloud_path, &ruled, &target, &out_path);
    // A uniform twist of 0.3 rad about the directrix turns every face normal by 0.3 rad.
    for (a, b) in normals(&back).iter().zip(normals(&cloud)) {
        assert!((a.norm() - 1.0).abs() < 1e-6);
        let angle = a.dot(&b).clamp(-1.0, 1.0).acos();
        assert!((angle - 0.3).abs() < 0.02, "{angle}");
    }
    let moved = back
        .positions
        .iter()
        .zip(&cloud.positions)
        .map(|(a, b)| (a - b).norm())
        .fold(0.0, f64::max);
    assert!(moved > 0.03, "{moved}");
}

/// Runs `args`, expects exit code 2 with a one-line error containing `needle`, and no `out` file.
fn fails(args: &[&str], needle: &str, out: &Path) {
    let o = ffdkit(args);
    let err = stderr(&o);
    assert_eq!(o.status.code(), Some(2), "{err}");
    assert_eq!(err.trim_end().lines().count(), 1, "{err}");
    assert!(err.contains(needle), "expected '{needle}' in: {err}");
    assert!(!out.exists(), "{} was written", out.display());
}

#[test]
fn bad_targets_and_clouds_exit_2_and_write_nothing() {
    let dir = tempfile::tempdir().unwrap();
    let (cloud_path, _) = plank_cloud(dir.path());
    let ruled = fit(dir.path(), &cloud_path);
    let good = read_file(&ruled);
    let target = dir.path().join("target.json");
    let out = dir.path().join("out.ply");
    let deform = deform_args(&cloud_path, &ruled, &target, &out);

    let mut t = good.clone();
    t.control_points.push([0.0, 0.0, 0.0]);
    write_file(&target, &t);
    fails(
        &deform,
        "control_points: 5 values given, the ruled surface has 4",
        &out,
    );

    let mut t = good.clone();
    t.twist[1] = 3.5;
    write_file(&target, &t);
    fails(&deform, "twist[1] = 3.5 rad is outside [-pi, pi]", &out);

    // JSON has no NaN: a hand-edited "NaN" is a parse error naming the file.
    let text =
        serde_json::to_string(&good)
            .unwrap()
            .replacen("\"twist\":[0.0", "\"twist\":[NaN", 1);
    std::fs::write(&target, text).unwrap();
    fails(&deform, "target.json", &out);

    let few = dir.path().join("few.ply");
    io::write_cloud(
        &few,
        &PointCloud::from_positions((0..5).map(|i| Vec3::new(i as f64, 0.0, 0.0)).collect()),
    )
    .unwrap();
    let json = dir.path().join("few.json");
    fails(
        &["fit", s(&few), "--out", s(&json)],
        "at least 10 are needed",
        &json,
    );

    let ball = dir.path().join("ball.ply");
    let pts = (0..400)
        .map(|i| {
            let (t, p) = (
                i as f64 * 2.399963,
                (1.0 - 2.0 * (i as f64 + 0.5) / 400.0).acos(),
            );
            Vec3::new(p.sin() * t.cos(), p.sin() * t.sin(), p.cos())
        })
        .collect();
    io::write_cloud(&ball, &PointCloud::from_positions(pts)).unwrap();
    fails(
        &["flatten", s(&ball), "--out", s(&out)],
        "no dominant direction",
        &out,
    );
}

#[test]
fn an_output_that_is_an_input_is_refused_and_inputs_are_kept() {
    let dir = tempfile::tempdir().unwrap();
    let (cloud_path, _) = plank_cloud(dir.path());
    let ruled = fit(dir.path(), &cloud_path);
    let target = dir.path().join("target.json");
    std::fs::copy(&ruled, &target).unwrap();
    let inputs = [&cloud_path, &ruled, &target].map(|p| (p, std::fs::read(p).unwrap()));
    // The same file by another spelling is still the input.
    let cloud_again = dir.path().join(".").join("plank.ply");
    let flat = dir.path().join("flat.ply");
    let cases: Vec<Vec<&str>> = vec![
        vec!["fit", s(&cloud_path), "--out", s(&cloud_path)],
        vec!["fit", s(&cloud_path), "--out", s(&cloud_again)],
        deform_args(&cloud_path, &ruled, &target, &cloud_path).to_vec(),
        deform_args(&cloud_path, &ruled, &target, &ruled).to_vec(),
        deform_args(&cloud_path, &ruled, &target, &target).to_vec(),
        vec!["flatten", s(&cloud_path), "--out", s(&cloud_again)],
        vec![
            "flatten",
            s(&cloud_path),
            "--out",
            s(&flat),
            "--ruled-out",
            s(&cloud_path),
        ],
    ];
    for args in cases {
        let o = ffdkit(&args);
        let err = stderr(&o);
        assert_eq!(o.status.code(), Some(2), "{args:?}: {err}");
        assert_eq!(err.trim_end().lines().count(), 1, "{args:?}: {err}");
        assert!(err.contains("refusing to overwrite"), "{args:?}: {err}");
        for (path, bytes) in &inputs {
            assert!(
                std::fs::read(path).unwrap() == *bytes,
                "{args:?} changed {}",
                path.display()
            );
        }
        assert!(!flat.exists(), "{args:?} wrote {}", flat.display());
    }
}

#[test]
fn flatten_keeps_the_length_unless_projecting() {
    let dir = tempfile::tempdir().unwrap();
    let (cloud_path, cloud) = plank_cloud(dir.path());
    let out_path = dir.path().join("flat.ply");
    let ruled = dir.path().join("ruled.json");
    let out = ffdkit(&[
        "flatten",
        s(&cloud_path),
        "--out",
        s(&out_path),
        "--ruled-out",
        s(&ruled),
        "--skeleton",
        "slices",
    ]);
    assert!(out.status.success(), "{}", stderr(&out));
    assert!(
        stderr(&out).contains("(+0.0000 %)") || stderr(&out).contains("(-0.0000 %)"),
        "{}",
        stderr(&out)
    );
    assert!(ruled.exists());
    let flat = io::read_cloud(&out_path).unwrap();
    assert_eq!(flat.len(), cloud.len());
    // The bent plank (0.3 m sagitta) becomes straight: its spread off the plane of its face (the
    // smallest principal variance, the bend's) collapses to what its 0.2 rad twist leaves.
    let spread = |c: &PointCloud| ffdkit_geom::pca::Pca::of(&c.positions).unwrap().variances[2];
    assert!(
        spread(&flat) < 0.1 * spread(&cloud),
        "{} vs {}",
        spread(&flat),
        spread(&cloud)
    );
    let proj = ffdkit(&[
        "flatten",
        s(&cloud_path),
        "--out",
        s(&out_path),
        "--projection",
        "--skeleton",
        "slices",
    ]);
    assert!(proj.status.success(), "{}", stderr(&proj));
    assert!(stderr(&proj).contains("(-"), "{}", stderr(&proj));
}

/// `ffdkit deform CLOUD --ruled RULED --out OUT` followed by `extra`, run; expects success and
/// returns the output and what was printed.
fn deform_with(cloud: &Path, ruled: &Path, out: &Path, extra: &[&str]) -> (PointCloud, String) {
    let mut args = vec!["deform", s(cloud), "--ruled", s(ruled), "--out", s(out)];
    args.extend_from_slice(extra);
    let o = ffdkit(&args);
    assert!(o.status.success(), "{args:?}: {}", stderr(&o));
    (io::read_cloud(out).unwrap(), stderr(&o))
}

#[test]
fn moves_and_twists_on_the_command_line_equal_a_hand_written_target() {
    let dir = tempfile::tempdir().unwrap();
    let (cloud_path, cloud) = plank_cloud(dir.path());
    let ruled = fit(dir.path(), &cloud_path);
    let out = dir.path().join("out.ply");
    // The independent path: a full target written by hand, control points moved and twisted.
    let mut full = read_file(&ruled);
    full.control_points[1][0] += 0.02;
    full.control_points[1][1] += 0.15;
    full.control_points[1][2] -= 0.05;
    full.control_points[2][1] += 0.15;
    full.twist[2] = 0.2;
    let target = dir.path().join("target.json");
    write_file(&target, &full);
    let by_file = deform_ok(&cloud_path, &ruled, &target, &out);
    let edits = [
        "--move",
        "1:0.02,0.15,-0.05",
        "--move",
        "2:0,0.15,0",
        "--twist",
        "2:0.2",
    ];
    let (by_flags, printed) = deform_with(&cloud_path, &ruled, &out, &edits);
    // The same sums of the same floats on both paths: the same points, bit for bit.
    assert_eq!(by_flags.positions, by_file.positions);
    assert_ne!(by_flags.positions, cloud.positions);
    assert!(
        printed.contains("cross-section: t (along the generator) +"),
        "{printed}"
    );
    // A minimal target holding only control points, the twist given as a flag on top of it.
    let minimal = dir.path().join("minimal.json");
    let points = serde_json::json!({ "control_points": full.control_points });
    std::fs::write(&minimal, points.to_string()).unwrap();
    let (on_top, _) = deform_with(
        &cloud_path,
        &ruled,
        &out,
        &["--target", s(&minimal), "--twist", "2:0.2"],
    );
    assert_eq!(on_top.positions, by_file.positions);
    // A minimal target holding only the twist.
    let twist_only = dir.path().join("twist.json");
    std::fs::write(&twist_only, r#"{"twist": [0, 0, 0.2, 0]}"#).unwrap();
    let (a, _) = deform_with(&cloud_path, &ruled, &out, &["--target", s(&twist_only)]);
    let (b, _) = deform_with(&cloud_path, &ruled, &out, &["--twist", "2:0.2"]);
    assert_eq!(a.positions, b.positions);
}

/// The mean distance of `points` to the directrix with `control_points` on `file`'s knots, by
/// brute force over 4000 samples of it (independent of the embedding's foot-point projection);
/// points nearest an end sample (past the directrix) are left out.
fn mean_distance_to_directrix(
    points: &[Vec3],
    file: &RuledSurfaceFile,
    control_points: &[[f64; 3]],
) -> f64 {
    let knots = ffdkit_spline::KnotVector::new(file.degree, file.knots.clone()).unwrap();
    let ctrl = control_points.iter().map(|p| Vec3::from(*p)).collect();
    let samples = ffdkit_spline::Curve3::new(knots, ctrl)
        .unwrap()
        .sample(4000);
    let (mut sum, mut n) = (0.0, 0);
    for x in points {
        let (k, d) = samples
            .iter()
            .enumerate()
            .map(|(k, c)| (k, (x - c).norm()))
            .fold((0, f64::INFINITY), |a, b| if b.1 < a.1 { b } else { a });
        if k > 0 && k + 1 < samples.len() {
            sum += d;
            n += 1;
        }
    }
    assert!(n > points.len() / 2, "{n} of {}", points.len());
    sum / n as f64
}

/// The `+X.XX` before `label` in `printed` (e.g. `area` in `area +42.00 %`), as a number.
fn printed_percent(printed: &str, label: &str) -> f64 {
    let at = printed
        .find(label)
        .unwrap_or_else(|| panic!("{label} in {printed}"))
        + label.len();
    printed[at..]
        .split_whitespace()
        .next()
        .unwrap()
        .parse()
        .unwrap()
}

#[test]
fn keep_section_keeps_the_across_grain_size_of_a_bent_plank() {
    let dir = tempfile::tempdir().unwrap();
    let (cloud_path, cloud) = plank_cloud(dir.path());
    let ruled = fit(dir.path(), &cloud_path);
    let file = read_file(&ruled);
    let out = dir.path().join("out.ply");
    // Bend the plank further: the inner control points 0.15 m more along its existing bend
    // (from the chord's middle towards the directrix's middle).
    let q = &file.control_points;
    let curve = ffdkit_spline::Curve3::new(
        ffdkit_spline::KnotVector::new(file.degree, file.knots.clone()).unwrap(),
        q.iter().map(|p| Vec3::from(*p)).collect(),
    )
    .unwrap();
    let chord_mid = (Vec3::from(q[0]) + Vec3::from(q[3])) / 2.0;
    let bend = (curve.eval(0.5) - chord_mid).normalize() * 0.15;
    let by = format!("{},{},{}", bend.x, bend.y, bend.z);
    let moved: Vec<[f64; 3]> = q
        .iter()
        .enumerate()
        .map(|(i, p)| {
            let k = if i == 1 || i == 2 { 1.0 } else { 0.0 };
            [p[0] + k * bend.x, p[1] + k * bend.y, p[2] + k * bend.z]
        })
        .collect();
    let moves = ["--move", &format!("1:{by}"), "--move", &format!("2:{by}")];
    let rest_size = mean_distance_to_directrix(&cloud.positions, &file, q);

    let (grown, printed) = deform_with(&cloud_path, &ruled, &out, &moves);
    let change =
        100.0 * (mean_distance_to_directrix(&grown.positions, &file, &moved) / rest_size - 1.0);
    let (t, u) = (
        printed_percent(&printed, "generator) "),
        printed_percent(&printed, "u "),
    );
    let length = printed_percent(&printed, "(");
    eprintln!("length {length} %, printed t {t} % u {u} %, measured {change:.3} %");
    // Eq. 11: t and u scale by 1 + 5m and 1 + 10m; the mean distance (mostly along t, the width)
    // grows between the two.
    assert!(length > 0.1, "{printed}");
    assert!(
        (t - 5.0 * length).abs() < 0.02 && (u - 10.0 * length).abs() < 0.02,
        "{printed}"
    );
    assert!(
        change > 0.9 * t && change < 1.1 * u,
        "measured {change} % for {printed}"
    );

    let mut kept_args = moves.to_vec();
    kept_args.push("--keep-section");
    let (kept, printed) = deform_with(&cloud_path, &ruled, &out, &kept_args);
    let kept_change =
        100.0 * (mean_distance_to_directrix(&kept.positions, &file, &moved) / rest_size - 1.0);
    eprintln!("kept: measured {kept_change:.4} %");
    assert!(
        printed.contains("area +0.00 % (kept by --keep-section)"),
        "{printed}"
    );
    assert!(
        kept_change.abs() < 0.02 * change,
        "{kept_change} % against {change} %"
    );

    // --scale-length 1.02: the length grows by 2 % exactly; kept, the section does not.
    let (_, printed) = deform_with(&cloud_path, &ruled, &out, &["--scale-length", "1.02"]);
    assert!(
        printed.contains("(+2.0000 %)") && printed.contains("area +32.00 %"),
        "{printed}"
    );
    let (stretched, printed) = deform_with(
        &cloud_path,
        &ruled,
        &out,
        &["--scale-length", "1.02", "--keep-section"],
    );
    assert!(printed.contains("(+2.0000 %)"), "{printed}");
    let origin = Vec3::from(q[0]);
    let scaled: Vec<[f64; 3]> = q
        .iter()
        .map(|p| (origin + (Vec3::from(*p) - origin) * 1.02).into())
        .collect();
    let stretched_change =
        mean_distance_to_directrix(&stretched.positions, &file, &scaled) / rest_size - 1.0;
    assert!(stretched_change.abs() < 1e-3, "{stretched_change}");
}

#[test]
fn bad_edits_exit_2_naming_the_problem_and_write_nothing() {
    let dir = tempfile::tempdir().unwrap();
    let (cloud_path, _) = plank_cloud(dir.path());
    let ruled = fit(dir.path(), &cloud_path);
    let out = dir.path().join("out.ply");
    let target = dir.path().join("target.json");
    let base = [
        "deform",
        s(&cloud_path),
        "--ruled",
        s(&ruled),
        "--out",
        s(&out),
    ];
    let run = |extra: &[&str], needle: &str| {
        let mut args = base.to_vec();
        args.extend_from_slice(extra);
        fails(&args, needle, &out);
    };
    run(
        &["--move", "4:0,0,0"],
        "move index = 4 is out of range: expected an integer in [0, 3]",
    );
    run(&["--twist", "9:0.1"], "twist index = 9 is out of range");
    for bad in [
        "1:0,0",
        "1:0,0,0,0",
        "x:0,0,0",
        "1:nan,0,0",
        "1:0,inf,0",
        "1:2e6,0,0",
    ] {
        run(
            &["--move", bad],
            &format!("move = {bad} is out of range: expected I:DX,DY,DZ"),
        );
    }
    for bad in ["1:3.5", "1:nan", "1"] {
        run(
            &["--twist", bad],
            "expected I:RADIANS with I a control point index and RADIANS a number in [-3.14",
        );
    }
    run(
        &["--twist", "1:2", "--twist", "1:2"],
        "twist[1] = 4 rad is outside [-pi, pi]",
    );
    for bad in ["0", "nan", "20", "-1"] {
        run(
            &["--scale-length", bad],
            "is out of range: expected a number in [0.1, 10]",
        );
    }
    run(&["--scale-length", "0.8"], "turns the section inside out");
    run(&[], "the following required arguments were not provided");
    run(
        &["--keep-section"],
        "the following required arguments were not provided",
    );
    std::fs::write(&target, r#"{"control_points": [[0,0,0],[1,0,0],[2,0,0]]}"#).unwrap();
    run(
        &["--target", s(&target)],
        "target.json: control_points: 3 values given, the ruled surface has 4 control points",
    );
    std::fs::write(&target, r#"{"twist": [0, 0, 0, 0], "degree": 2}"#).unwrap();
    run(&["--target", s(&target)], "target.json: target degree = 2");
    std::fs::write(&target, "{}").unwrap();
    run(&["--target", s(&target)], "target.json: target fields");
    std::fs::write(&target, r#"{"twist": [0, 0, 0, 0], "controlpoints": []}"#).unwrap();
    run(
        &["--target", s(&target)],
        "target.json: target key = \"controlpoints\" is out of range",
    );
    // Outputs that are inputs are refused with edits too, and the inputs stay.
    std::fs::write(&target, r#"{"twist": [0, 0.1, 0.1, 0]}"#).unwrap();
    let inputs = [&cloud_path, &ruled, &target].map(|p| (p, std::fs::read(p).unwrap()));
    for out in [&cloud_path, &ruled, &target] {
        let o = ffdkit(&[
            "deform",
            s(&cloud_path),
            "--ruled",
            s(&ruled),
            "--target",
            s(&target),
            "--move",
            "1:0,0.1,0",
            "--out",
            s(out),
        ]);
        assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
        assert!(
            stderr(&o).contains("refusing to overwrite"),
            "{}",
            stderr(&o)
        );
    }
    for (path, bytes) in &inputs {
        assert!(
            std::fs::read(path).unwrap() == *bytes,
            "{} changed",
            path.display()
        );
    }
}

#[test]
fn deform_warns_once_about_what_the_output_cannot_keep() {
    let dir = tempfile::tempdir().unwrap();
    let (cloud_path, cloud) = plank_cloud(dir.path());
    let ruled = fit(dir.path(), &cloud_path);
    let obj = dir.path().join("out.obj");
    let (back, printed) = deform_with(&cloud_path, &ruled, &obj, &["--twist", "1:0.1"]);
    assert_eq!(back.len(), cloud.len());
    let warnings: Vec<&str> = printed
        .lines()
        .filter(|l| l.starts_with("warning:"))
        .collect();
    assert_eq!(warnings.len(), 1, "{printed}");
    assert!(
        warnings[0].contains("OBJ cannot store") && warnings[0].contains("'red'"),
        "{printed}"
    );
    // PLY keeps everything: silence.
    let ply = dir.path().join("out.ply");
    let (_, printed) = deform_with(&cloud_path, &ruled, &ply, &["--twist", "1:0.1"]);
    assert!(!printed.contains("warning:"), "{printed}");
}

#[test]
fn fit_names_what_its_reader_left_out() {
    // An OBJ with vertex normals: the OBJ reader keeps positions only, and `fit` says so once,
    // naming the file; the same cloud as PLY fits in silence.
    let dir = tempfile::tempdir().unwrap();
    let (ply, cloud) = plank_cloud(dir.path());
    let mut text = String::new();
    for p in &cloud.positions {
        text += &format!("v {} {} {}\n", p.x, p.y, p.z);
    }
    text += "vn 0 0 1\n";
    let obj = dir.path().join("plank.obj");
    std::fs::write(&obj, text).unwrap();
    let run = |cloud: &Path| {
        let out = ffdkit(&[
            "fit",
            s(cloud),
            "--out",
            s(&dir.path().join("r.json")),
            "--skeleton",
            "slices",
        ]);
        assert!(out.status.success(), "{}", stderr(&out));
        stderr(&out)
    };
    let printed = run(&obj);
    let warnings: Vec<&str> = printed
        .lines()
        .filter(|l| l.starts_with("warning:"))
        .collect();
    assert_eq!(warnings.len(), 1, "{printed}");
    assert!(warnings[0].contains("plank.obj"), "{printed}");
    assert!(!run(&ply).contains("warning:"));
}

#[test]
fn flatten_warns_once_about_what_the_output_cannot_keep() {
    let dir = tempfile::tempdir().unwrap();
    let (cloud_path, cloud) = plank_cloud(dir.path());
    let flat = |out: &Path| {
        let o = ffdkit(&[
            "flatten",
            s(&cloud_path),
            "--out",
            s(out),
            "--skeleton",
            "slices",
        ]);
        assert!(o.status.success(), "{}", stderr(&o));
        stderr(&o)
    };
    let obj = dir.path().join("flat.obj");
    let printed = flat(&obj);
    let warnings: Vec<&str> = printed
        .lines()
        .filter(|l| l.starts_with("warning:"))
        .collect();
    assert_eq!(warnings.len(), 1, "{printed}");
    assert!(warnings[0].contains("'red'"), "{printed}");
    assert_eq!(io::read_cloud(&obj).unwrap().len(), cloud.len());
    // PLY keeps every property: silence, and the colours come back as given.
    let ply = dir.path().join("flat.ply");
    assert!(!flat(&ply).contains("warning:"));
    let back = io::read_cloud(&ply).unwrap();
    assert_eq!(back.property("red"), cloud.property("red"));
}
