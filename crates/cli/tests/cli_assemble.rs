//! `ffdkit synth boat`, `ffdkit assemble` and `ffdkit compare` run as a user would: a small
//! boat end to end, and every bad input of a project as a one-line error with exit code 2 and
//! nothing written into the output directory.

mod common;

use std::path::Path;

use common::{ffdkit, files_in, s, stderr};
use ffdkit_geom::io::{read_cloud, write_cloud};
use ffdkit_geom::{PointCloud, Vec3};

/// The 6-plank × 1 000-point boat of these tests (seed 3).
fn small_boat(dir: &Path) {
    common::synth_boat(dir, 6, 1000, 3);
}

#[test]
fn a_small_boat_end_to_end() {
    let tmp = tempfile::tempdir().unwrap();
    let boat = tmp.path().join("boat");
    small_boat(&boat);
    let run = tmp.path().join("run");
    let out = ffdkit(&[
        "assemble",
        s(&boat.join("project.toml")),
        "--out",
        s(&run),
        "--quiet",
        "--gltf",
    ]);
    assert!(out.status.success(), "{}", stderr(&out));
    // The HTML report is written by default, and said where.
    let page = std::fs::read_to_string(run.join("report.html")).unwrap();
    assert!(page.starts_with("<!DOCTYPE html>"), "{}", &page[..100]);
    assert!(
        stderr(&out).contains(&format!("report {}", run.join("report.html").display())),
        "{}",
        stderr(&out)
    );
    let report: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(run.join("report.json")).unwrap()).unwrap();
    let components = report["components"].as_array().unwrap();
    assert_eq!(components.len(), 6);
    for c in components {
        assert!(c["length_change_pct"].as_f64().unwrap().abs() <= 0.5);
        let name = c["name"].as_str().unwrap();
        let input = read_cloud(&boat.join("components").join(format!("{name}.ply"))).unwrap();
        let output = read_cloud(&run.join("components").join(format!("{name}.ply"))).unwrap();
        assert_eq!(input.len(), output.len());
        // --gltf: the deformed cloud as binary glTF, every point, colours kept.
        let gltf = common::glb_json(&run.join("gltf").join(format!("{name}.glb")));
        let attributes = &gltf["meshes"][0]["primitives"][0]["attributes"];
        let position = attributes["POSITION"].as_u64().unwrap() as usize;
        assert_eq!(
            gltf["accessors"][position]["count"].as_u64().unwrap() as usize,
            output.len()
        );
        assert_eq!(
            attributes.get("COLOR_0").is_some(),
            output.property("red").is_some(),
            "{name}"
        );
        assert_eq!(c["points"].as_u64().unwrap() as usize, input.len());
    }
    let (initial, last) = (
        report["mean_distance_initial"].as_f64().unwrap(),
        report["mean_distance_final"].as_f64().unwrap(),
    );
    assert!(last < 0.5 * initial, "{initial} -> {last}");
    assert!(report["seconds"]["solve"].as_f64().is_some());
    let history = std::fs::read_to_string(run.join("history.csv")).unwrap();
    let mut lines = history.lines();
    assert_eq!(
        lines.next(),
        Some("iteration,mean_distance,constraint_cost,overlaps")
    );
    let rows: Vec<&str> = lines.collect();
    assert_eq!(
        rows.len(),
        report["iterations"].as_u64().unwrap() as usize + 1
    );
    // params.json pieces and the per-piece files that `ffdkit deform` reads.
    let params: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(run.join("params.json")).unwrap()).unwrap();
    assert_eq!(params.as_array().unwrap().len(), 6);
    let deformed = tmp.path().join("p02.ply");
    let out = ffdkit(&[
        "deform",
        s(&boat.join("components/p02.ply")),
        "--ruled",
        s(&run.join("ruled/p02.json")),
        "--target",
        s(&run.join("target/p02.json")),
        "--out",
        s(&deformed),
    ]);
    assert!(out.status.success(), "{}", stderr(&out));
    let a = read_cloud(&deformed).unwrap();
    let b = read_cloud(&run.join("components/p02.ply")).unwrap();
    let worst = a
        .positions
        .iter()
        .zip(&b.positions)
        .map(|(p, q)| (p - q).norm())
        .fold(0.0, f64::max);
    assert!(
        worst < 1e-5,
        "deform reproduces the assembly output: {worst}"
    );
    // The same straight from params.json: byte-identical to the per-piece files' result.
    let from_params = tmp.path().join("p02-from-params.ply");
    let out = ffdkit(&[
        "deform",
        s(&boat.join("components/p02.ply")),
        "--target",
        s(&run.join("params.json")),
        "--component",
        "p02",
        "--out",
        s(&from_params),
    ]);
    assert!(out.status.success(), "{}", stderr(&out));
    assert_eq!(
        std::fs::read(&from_params).unwrap(),
        std::fs::read(&deformed).unwrap()
    );
    let out = ffdkit(&[
        "deform",
        s(&boat.join("components/p02.ply")),
        "--target",
        s(&run.join("params.json")),
        "--component",
        "nope",
        "--out",
        s(&tmp.path().join("nope.ply")),
    ]);
    assert_eq!(out.status.code(), Some(2));
    assert!(stderr(&out).contains("no component named \"nope\""));
    assert!(!tmp.path().join("nope.ply").exists());
    // compare: the run is closer to the truth than the scanned state.
    let json = tmp.path().join("cmp.json");
    let out = ffdkit(&[
        "compare",
        s(&run),
        s(&boat.join("truth")),
        "--json",
        s(&json),
    ]);
    assert!(out.status.success(), "{}", stderr(&out));
    let after: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&json).unwrap()).unwrap();
    let out = ffdkit(&[
        "compare",
        s(&boat),
        s(&boat.join("truth")),
        "--json",
        s(&json),
    ]);
    assert!(out.status.success(), "{}", stderr(&out));
    let before: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&json).unwrap()).unwrap();
    assert!(after["rms"].as_f64().unwrap() < before["rms"].as_f64().unwrap());
}

/// Writes `project.toml` with `text` beside two small plank clouds `a.ply`, `b.ply` (and a
/// 5-point `tiny.ply`), returns its path.
fn project(dir: &Path, text: &str) -> std::path::PathBuf {
    let plank = |dy: f64| {
        PointCloud::from_positions(
            (0..400)
                .map(|i| Vec3::new((i % 100) as f64 * 0.04, (i / 100) as f64 * 0.1 + dy, 0.0))
                .collect(),
        )
    };
    write_cloud(&dir.join("a.ply"), &plank(0.0)).unwrap();
    write_cloud(&dir.join("b.ply"), &plank(0.5)).unwrap();
    write_cloud(&dir.join("b_rest.ply"), &plank(0.6)).unwrap();
    write_cloud(
        &dir.join("short.ply"),
        &PointCloud::from_positions(vec![Vec3::zeros(); 5]),
    )
    .unwrap();
    let p = dir.join("project.toml");
    std::fs::write(&p, text).unwrap();
    p
}

const A_B: &str = "[[component]]\nname = \"a\"\npoints = \"a.ply\"\n\
                   [[component]]\nname = \"b\"\npoints = \"b.ply\"\n";

const PAIRS: &str = "[[correspondence]]\na = \"a\"\nb = \"b\"\npairs = [[0, 0.3, 0, 0, 0.5, 0]]\n";

#[test]
fn bad_inputs_are_one_line_errors_and_write_nothing() {
    let cases: Vec<(&str, String, Option<&str>, &str)> = vec![
        (
            "unknown component",
            format!("{A_B}[[correspondence]]\na = \"a\"\nb = \"zz\"\npairs = [[0,0,0,0,0,0]]\n"),
            None,
            "zz",
        ),
        (
            "duplicate name",
            format!("{A_B}[[component]]\nname = \"a\"\npoints = \"a.ply\"\n{PAIRS}"),
            None,
            "used twice",
        ),
        (
            "pairs column count",
            format!("{A_B}[[correspondence]]\na = \"a\"\nb = \"b\"\npairs = \"p.csv\"\n"),
            Some("ax,ay,az,bx,by,bz\n0,0,0,0,0\n"),
            "p.csv",
        ),
        (
            "pairs NaN",
            format!("{A_B}[[correspondence]]\na = \"a\"\nb = \"b\"\npairs = \"p.csv\"\n"),
            Some("ax,ay,az,bx,by,bz\n0,0,NaN,0,0,0\n"),
            "p.csv",
        ),
        (
            "rest point count",
            format!(
                "[[component]]\nname = \"a\"\npoints = \"a.ply\"\n[[component]]\nname = \"b\"\n\
                 points = \"b.ply\"\nrest = \"short.ply\"\n{PAIRS}"
            ),
            None,
            "\"b\"",
        ),
        (
            "too few points",
            format!(
                "[[component]]\nname = \"a\"\npoints = \"a.ply\"\n[[component]]\nname = \"b\"\n\
                 points = \"short.ply\"\n{PAIRS}"
            ),
            None,
            "\"b\"",
        ),
        (
            "no correspondences",
            A_B.to_string(),
            None,
            "correspondence",
        ),
        (
            "mixed group",
            "[[component]]\nname = \"a\"\npoints = \"a.ply\"\ngroup = \"g\"\nfixed = true\n\
             [[component]]\nname = \"b\"\npoints = \"b.ply\"\ngroup = \"g\"\nfixed = false\n"
                .to_string()
                + PAIRS,
            None,
            "g",
        ),
        (
            "penalty below 1",
            format!("[parameters]\npenalty = 0.5\n{A_B}{PAIRS}"),
            None,
            "penalty",
        ),
        (
            "negative threshold",
            format!("[parameters]\ntotal_elasticity = -0.1\n{A_B}{PAIRS}"),
            None,
            "total_elasticity",
        ),
    ];
    for (what, text, csv, needle) in cases {
        let tmp = tempfile::tempdir().unwrap();
        let p = project(tmp.path(), &text);
        if let Some(csv) = csv {
            std::fs::write(tmp.path().join("p.csv"), csv).unwrap();
        }
        let out_dir = tmp.path().join("out");
        let out = ffdkit(&["assemble", s(&p), "--out", s(&out_dir), "--quiet"]);
        let err = stderr(&out);
        assert_eq!(out.status.code(), Some(2), "{what}: {err}");
        assert_eq!(err.trim_end().lines().count(), 1, "{what}: {err}");
        assert!(err.contains(needle), "{what}: {err}");
        assert!(!out_dir.exists(), "{what}: output directory created");
    }
}

#[test]
fn no_report_skips_it_and_a_rerun_replaces_the_run_folder_whole() {
    let tmp = tempfile::tempdir().unwrap();
    let boat = tmp.path().join("boat");
    small_boat(&boat);
    let project = boat.join("project.toml");
    let run = tmp.path().join("run");
    let args = ["assemble", s(&project), "--out", s(&run), "--quiet"];
    // An earlier run, with a file it did not write left in it.
    let out = ffdkit(&[&args[..], &["--max-iterations", "1", "--no-report"]].concat());
    assert!(out.status.success(), "{}", stderr(&out));
    std::fs::write(run.join("components/stale.ply"), b"from an earlier run").unwrap();
    let out = ffdkit(&[&args[..], &["--max-iterations", "3", "--no-report"]].concat());
    assert!(out.status.success(), "{}", stderr(&out));
    assert!(run.join("report.json").is_file());
    assert!(!run.join("report.html").exists());
    assert!(!run.join("figures").exists());
    assert!(!run.join("gltf").exists(), "no --gltf, no glTF");
    assert!(
        !run.join("components/stale.ply").exists(),
        "stale file kept"
    );
    let names: Vec<String> = files_in(tmp.path());
    assert_eq!(names, ["boat", "run"], "temporary folders left behind");
}

/// The project's own folder, or any folder holding a file the project reads, is refused as
/// `--out` before any work, and the inputs stay as they were.
#[test]
fn an_out_folder_holding_the_inputs_is_refused_and_the_inputs_kept() {
    let tmp = tempfile::tempdir().unwrap();
    let boat = tmp.path().join("boat");
    small_boat(&boat);
    let project = boat.join("project.toml");
    let before = std::fs::read(boat.join("components/p01.ply")).unwrap();
    for out_dir in [
        boat.clone(),
        boat.join("components"),
        boat.join("pairs/.."),
        tmp.path().to_path_buf(),
    ] {
        let out = ffdkit(&["assemble", s(&project), "--out", s(&out_dir), "--quiet"]);
        let err = stderr(&out);
        assert_eq!(out.status.code(), Some(2), "{}: {err}", out_dir.display());
        assert_eq!(err.trim_end().lines().count(), 1, "{err}");
        assert!(err.contains("holds the input"), "{err}");
    }
    assert_eq!(
        std::fs::read(boat.join("components/p01.ply")).unwrap(),
        before
    );
    assert!(!boat.join("report.json").exists());
}

#[test]
fn a_negative_pair_noise_is_refused_and_writes_nothing() {
    let tmp = tempfile::tempdir().unwrap();
    let out_dir = tmp.path().join("boat");
    let out = ffdkit(&["synth", "boat", "--out", s(&out_dir), "--pair-noise=-0.01"]);
    let err = stderr(&out);
    assert_eq!(out.status.code(), Some(2), "{err}");
    assert_eq!(err.trim_end().lines().count(), 1, "{err}");
    assert!(
        err.contains("pair_noise = -0.01 is out of range: expected a number in [0, 10]"),
        "{err}"
    );
    assert!(!out_dir.exists(), "output directory created: {err}");
}

/// Ctrl-C (SIGINT) during the solve stops it cleanly: every output written, the report marked
/// `"stop_reason": "interrupted"`, exit 130 so that scripts can tell it from a finished run. The signal is sent once the command has said it is
/// solving (its handler is installed by then); the solve of this boat takes seconds.
#[cfg(unix)]
#[test]
fn ctrl_c_stops_the_solve_and_writes_the_best_state() {
    use std::io::{BufRead, BufReader};
    use std::process::{Command, Stdio};

    let tmp = tempfile::tempdir().unwrap();
    let boat = tmp.path().join("boat");
    let out = ffdkit(&[
        "synth",
        "boat",
        "--out",
        s(&boat),
        "--planks",
        "26",
        "--points-per-plank",
        "500",
    ]);
    assert!(out.status.success(), "{}", stderr(&out));
    let run = tmp.path().join("run");
    let mut child = Command::new(env!("CARGO_BIN_EXE_ffdkit"))
        .args(["assemble", s(&boat.join("project.toml")), "--out", s(&run)])
        .args(["--quiet", "--no-report"])
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let mut lines = BufReader::new(child.stderr.take().unwrap()).lines();
    let mut said = Vec::new();
    for line in lines.by_ref() {
        let line = line.unwrap();
        let solving = line.contains("solving");
        said.push(line);
        if solving {
            break;
        }
    }
    assert!(
        said.last().is_some_and(|l| l.contains("solving")),
        "{said:?}"
    );
    let kill = Command::new("kill")
        .args(["-INT", &child.id().to_string()])
        .status()
        .unwrap();
    assert!(kill.success());
    said.extend(lines.map(Result::unwrap));
    let status = child.wait().unwrap();
    assert_eq!(status.code(), Some(130), "{said:?}");
    let report = common::json(&run.join("report.json"));
    assert_eq!(report["stop_reason"], "interrupted", "{said:?}");
    assert_eq!(report["converged"], false);
    for k in 1..=26 {
        assert!(
            run.join(format!("components/p{k:02}.ply")).is_file(),
            "p{k:02}"
        );
    }
    assert!(run.join("params.json").is_file());
}

/// Pairs in the wrong units or one pair 10⁶ away are caught before solving: a `warning:` per
/// far pair; a file mostly far is an error (exit 2) that names it and says what it looks like,
/// and `--allow-far-pairs` solves anyway. (Swapped files are recognised by their ends lying
/// nearer the other side's cloud, `pair_check`'s unit test; this boat's hole pairs sit on the
/// seam, equally near both planks, where no check can tell a from b.)
#[test]
fn far_and_wrong_unit_pairs_are_caught_before_solving() {
    let tmp = tempfile::tempdir().unwrap();
    let boat = tmp.path().join("boat");
    small_boat(&boat);
    let project = boat.join("project.toml");
    let file = boat.join("pairs/p01-p02.csv");
    let good = std::fs::read_to_string(&file).unwrap();
    let rows: Vec<Vec<f64>> = good
        .lines()
        .skip(1)
        .map(|l| l.split(',').map(|v| v.parse().unwrap()).collect())
        .collect();
    let write = |rows: &[Vec<f64>]| {
        let mut text = String::from("ax,ay,az,bx,by,bz\n");
        for r in rows {
            let cells: Vec<String> = r.iter().map(f64::to_string).collect();
            text += &(cells.join(",") + "\n");
        }
        std::fs::write(&file, text).unwrap();
    };
    let run = |extra: &[&str]| {
        let out_dir = tmp.path().join("run");
        let args = ["assemble", s(&project), "--out", s(&out_dir), "--quiet"];
        let out = ffdkit(&[&args[..], &["--max-iterations", "2", "--no-report"], extra].concat());
        (out.status.code(), stderr(&out))
    };
    let mm: Vec<Vec<f64>> = rows
        .iter()
        .map(|r| r.iter().map(|v| v * 1e3).collect())
        .collect();
    write(&mm);
    let (code, err) = run(&[]);
    assert_eq!(code, Some(2), "{err}");
    assert!(err.contains("look like millimetres"), "{err}");
    let (code, err) = run(&["--allow-far-pairs"]);
    assert_eq!(code, Some(0), "{err}");

    let mut one_far = rows.clone();
    one_far[0][3] += 1e6;
    write(&one_far);
    let (code, err) = run(&[]);
    assert_eq!(code, Some(0), "{err}");
    let warned: Vec<&str> = err.lines().filter(|l| l.starts_with("warning: ")).collect();
    assert!(
        warned
            .iter()
            .any(|l| l.contains("p01-p02.csv: pair 1 end b")),
        "{err}"
    );
    let report = common::json(&tmp.path().join("run/report.json"));
    assert_eq!(report["far_pairs"][0]["row"], 0, "{report}");
    assert_eq!(report["far_pairs"][0]["side"], "b");

    write(&rows);
    let (code, err) = run(&[]);
    assert_eq!(code, Some(0), "{err}");
    assert!(!err.contains("far from"), "{err}");
}

/// `--jacobian fd` checks the analytic Jacobian end to end: both restore the small boat to about
/// the same ε_reg; the report carries each component's fit quality.
#[test]
fn the_fd_jacobian_restores_like_the_analytic_one() {
    let tmp = tempfile::tempdir().unwrap();
    let boat = tmp.path().join("boat");
    small_boat(&boat);
    let project = boat.join("project.toml");
    let mut finals = Vec::new();
    for mode in ["analytic", "fd"] {
        let run = tmp.path().join(mode);
        let out = ffdkit(&[
            "assemble",
            s(&project),
            "--out",
            s(&run),
            "--quiet",
            "--no-report",
            "--jacobian",
            mode,
        ]);
        assert!(out.status.success(), "{mode}: {}", stderr(&out));
        let report = common::json(&run.join("report.json"));
        assert_eq!(report["converged"], true, "{mode}: {report}");
        let q = &report["components"][1]["quality"];
        assert!(q["coverage"].as_f64().unwrap() > 0.9, "{q}");
        assert!(q["elongation"].as_f64().unwrap() > 3.0, "{q}");
        let (a, b) = (
            report["mean_distance_initial"].as_f64().unwrap(),
            report["mean_distance_final"].as_f64().unwrap(),
        );
        assert!(b < 0.2 * a, "{mode}: eps_reg {a} -> {b}");
        finals.push(b);
    }
    assert!(
        (finals[0] - finals[1]).abs() <= 0.05 * finals[0],
        "analytic {} vs fd {}",
        finals[0],
        finals[1]
    );
}

/// `synth cut` on a real scan (the Stanford dragon fixture of ffdkit-rsffd): a project that
/// `assemble` restores, whose restored pieces `compare` finds closer to the truth than the
/// scanned ones; bad options and inputs exit 2 with one line and write nothing.
#[test]
fn a_scan_cut_by_synth_cut_is_a_project_that_assembles() {
    let tmp = tempfile::tempdir().unwrap();
    let scan = Path::new(env!("CARGO_MANIFEST_DIR")).join("../rsffd/tests/data/dragon_res4.ply");
    let cut = tmp.path().join("cut");
    let out = ffdkit(&["synth", "cut", s(&scan), "--out", s(&cut), "--band", "0.03"]);
    assert!(out.status.success(), "{}", stderr(&out));
    for k in 1..=3 {
        assert!(cut.join(format!("components/piece{k}.ply")).is_file());
        assert!(cut.join(format!("truth/piece{k}.ply")).is_file());
    }
    assert_eq!(std::fs::read_dir(cut.join("pairs")).unwrap().count(), 2);
    let run = tmp.path().join("run");
    let out = ffdkit(&[
        "assemble",
        s(&cut.join("project.toml")),
        "--out",
        s(&run),
        "--no-report",
    ]);
    assert!(out.status.success(), "{}", stderr(&out));
    let rms = |dir: &Path| -> f64 {
        let out = ffdkit(&["compare", s(dir), s(&cut.join("truth"))]);
        assert!(out.status.success(), "{}", stderr(&out));
        let text = String::from_utf8_lossy(&out.stdout).to_string() + &stderr(&out);
        let line = text
            .lines()
            .find(|l| l.starts_with("overall"))
            .unwrap()
            .to_string();
        line.split_whitespace().nth(2).unwrap().parse().unwrap()
    };
    let (scanned, restored) = (rms(&cut.join("components")), rms(&run.join("components")));
    assert!(
        restored < 0.8 * scanned,
        "RMS to the truth {scanned} -> {restored}"
    );

    for (args, needle) in [
        (vec!["--pieces", "1"], "pieces = 1 is out of range"),
        (vec!["--band", "1e-7"], "raise --band"),
        (vec!["--pieces", "64"], "give fewer --pieces"),
    ] {
        let out_dir = tmp.path().join("bad");
        let mut all = vec!["synth", "cut", s(&scan), "--out", s(&out_dir)];
        all.extend(args);
        let out = ffdkit(&all);
        let err = stderr(&out);
        assert_eq!(out.status.code(), Some(2), "{err}");
        assert_eq!(err.trim_end().lines().count(), 1, "{err}");
        assert!(err.contains(needle), "{needle}: {err}");
        assert!(!out_dir.exists(), "{err}");
    }
    // A scan inside an earlier cut project that --out would replace is refused, and kept.
    let inside = cut.join("components/piece2.ply");
    let before = std::fs::read(&inside).unwrap();
    let out = ffdkit(&["synth", "cut", s(&inside), "--out", s(&cut)]);
    assert_eq!(out.status.code(), Some(2), "{}", stderr(&out));
    assert!(stderr(&out).contains("refusing"), "{}", stderr(&out));
    assert_eq!(std::fs::read(&inside).unwrap(), before);
    let missing = tmp.path().join("nothing.ply");
    let out = ffdkit(&[
        "synth",
        "cut",
        s(&missing),
        "--out",
        s(&tmp.path().join("x")),
    ]);
    assert_eq!(out.status.code(), Some(2));
    assert!(stderr(&out).contains("nothing.ply"), "{}", stderr(&out));
}

/// A component given as LAZ comes out as LAZ with its input's header: its coordinate system
/// (the geom fixture's WKT, UTM zone 32N) and records kept; `compare` and `report` find it.
#[test]
fn a_laz_component_is_written_as_laz_with_its_coordinate_system() {
    use ffdkit_geom::io::{Encoding, Geometry, read_metadata, write_geometry};
    let tmp = tempfile::tempdir().unwrap();
    let boat = tmp.path().join("boat");
    small_boat(&boat);
    let crs_source =
        Path::new(env!("CARGO_MANIFEST_DIR")).join("../geom/tests/fixtures/las/pf7.las");
    let metadata = read_metadata(&crs_source).unwrap();
    let scanned = read_cloud(&boat.join("components/p02.ply")).unwrap();
    let laz = boat.join("components/p02.laz");
    let geometry = Geometry {
        cloud: scanned.clone(),
        triangles: Vec::new(),
        metadata,
    };
    write_geometry(&laz, &geometry, Encoding::Binary).unwrap();
    std::fs::remove_file(boat.join("components/p02.ply")).unwrap();
    let toml = std::fs::read_to_string(boat.join("project.toml")).unwrap();
    assert!(toml.contains("components/p02.ply"));
    std::fs::write(
        boat.join("project.toml"),
        toml.replace("components/p02.ply", "components/p02.laz"),
    )
    .unwrap();

    let run = tmp.path().join("run");
    let out = ffdkit(&["assemble", s(&boat.join("project.toml")), "--out", s(&run)]);
    assert!(out.status.success(), "{}", stderr(&out));
    assert!(!stderr(&out).contains("p02.laz"), "{}", stderr(&out));
    assert!(!run.join("components/p02.ply").exists());
    assert!(run.join("components/p01.ply").is_file());
    let written = run.join("components/p02.laz");
    let header = read_metadata(&written).unwrap().las.expect("a LAS header");
    let wkt = header
        .vlrs()
        .iter()
        .find(|v| v.is_wkt_crs())
        .expect("the input's WKT kept");
    assert!(String::from_utf8_lossy(&wkt.data).contains("UTM zone 32N"));
    let restored = read_cloud(&written).unwrap();
    assert_eq!(restored.len(), scanned.len());
    // It moved (the assembly deforms it) and kept its per-point properties.
    assert!(
        restored
            .positions
            .iter()
            .zip(&scanned.positions)
            .any(|(a, b)| (a - b).norm() > 1e-3)
    );
    for p in &scanned.properties {
        assert!(restored.property(&p.name).is_some(), "{} kept", p.name);
    }
    let out = ffdkit(&["compare", s(&run), s(&boat.join("truth"))]);
    assert!(out.status.success(), "{}", stderr(&out));
    let table = String::from_utf8_lossy(&out.stdout).to_string();
    assert!(table.lines().any(|l| l.starts_with("p02")), "{table}");
    assert!(std::fs::read_to_string(run.join("report.html")).is_ok());
    let out = ffdkit(&["report", s(&run)]);
    assert!(out.status.success(), "{}", stderr(&out));
}

/// `synth cut` of a LAZ scan writes LAZ pieces with the scan's header (its coordinate system)
/// and each point's properties, the truth pieces holding the scan's own points and values.
#[test]
fn a_laz_scan_is_cut_into_laz_pieces_with_its_properties_and_crs() {
    use ffdkit_geom::io::{Encoding, Geometry, read_metadata, write_geometry};
    use ffdkit_geom::{Property, PropertyValues};
    let tmp = tempfile::tempdir().unwrap();
    let fixtures = Path::new(env!("CARGO_MANIFEST_DIR")).join("..");
    let mut cloud = read_cloud(&fixtures.join("rsffd/tests/data/dragon_res4.ply")).unwrap();
    let n = cloud.len();
    // In millimetres, so that the LAS grid (the fixture's scale) keeps every point apart.
    cloud.positions.iter_mut().for_each(|p| *p *= 1000.0);
    cloud.properties.push(Property {
        name: "intensity".into(),
        values: PropertyValues::U16((0..n).map(|i| (i * 7 % 65_536) as u16).collect()),
    });
    let metadata = read_metadata(&fixtures.join("geom/tests/fixtures/las/pf7.las")).unwrap();
    let scan = tmp.path().join("dragon.laz");
    let geometry = Geometry {
        cloud,
        triangles: Vec::new(),
        metadata,
    };
    write_geometry(&scan, &geometry, Encoding::Binary).unwrap();
    let cut = tmp.path().join("cut");
    let out = ffdkit(&["synth", "cut", s(&scan), "--out", s(&cut), "--band", "0.03"]);
    assert!(out.status.success(), "{}", stderr(&out));
    let read = read_cloud(&scan).unwrap();
    let key = |p: &Vec3| [p.x.to_bits(), p.y.to_bits(), p.z.to_bits()];
    let intensity = |c: &PointCloud, i: usize| c.property("intensity").unwrap().values.get_f64(i);
    let by_position: std::collections::HashMap<_, _> = read
        .positions
        .iter()
        .enumerate()
        .map(|(i, p)| (key(p), intensity(&read, i)))
        .collect();
    assert_eq!(by_position.len(), n, "every scan point at its own position");
    let mut points = 0;
    for k in 1..=3 {
        for sub in ["components", "truth"] {
            let piece = cut.join(format!("{sub}/piece{k}.laz"));
            let header = read_metadata(&piece).unwrap().las.expect("a LAS header");
            assert!(
                header.vlrs().iter().any(|v| v.is_wkt_crs()),
                "{sub}/piece{k}"
            );
        }
        let truth = read_cloud(&cut.join(format!("truth/piece{k}.laz"))).unwrap();
        for (i, p) in truth.positions.iter().enumerate() {
            assert_eq!(by_position.get(&key(p)), Some(&intensity(&truth, i)));
        }
        points += truth.len();
    }
    assert_eq!(points, n);
    let project = std::fs::read_to_string(cut.join("project.toml")).unwrap();
    assert!(project.contains("components/piece1.laz"), "{project}");
}
