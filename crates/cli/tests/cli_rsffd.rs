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
