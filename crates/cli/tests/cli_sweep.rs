//! `ffdkit sweep` as a user would run it: every alternative is the run `ffdkit assemble` makes
//! with the same settings, the page shows every alternative, the paper's twist contrast holds,
//! and bad grids and outputs are refused before any work.

mod common;

use std::path::Path;

use common::{ffdkit, files_in, json, s, stderr};

/// A small boat (6 planks × 2 000 points) in `dir`.
fn small_boat(dir: &Path) {
    common::synth_boat(dir, 6, 2000, 11);
}

#[test]
fn a_sweep_writes_every_alternative_as_assemble_would_and_shows_them_all() {
    let tmp = tempfile::tempdir().unwrap();
    let boat = tmp.path().join("boat");
    small_boat(&boat);
    let project = boat.join("project.toml");
    let out = tmp.path().join("sweep");
    let run = ffdkit(&[
        "sweep",
        s(&project),
        "--out",
        s(&out),
        "--total-elasticity",
        "0.0025,0.005",
        "--twist",
        "on,off",
        "--jobs",
        "2",
        "--no-reports",
    ]);
    assert!(run.status.success(), "{}", stderr(&run));
    let names = [
        "01-total0.0025",
        "02-total0.0025-notwist",
        "03-total0.005",
        "04-total0.005-notwist",
    ];
    let mut expected: Vec<String> = names.iter().map(|n| n.to_string()).collect();
    expected.extend([
        ".ffdkit-run".into(),
        "index.html".into(),
        "sweep.json".into(),
    ]);
    expected.sort();
    assert_eq!(files_in(&out), expected);

    // Alternative 04 (the project's threshold, no twist) is exactly `assemble --no-twist`.
    let single = tmp.path().join("single");
    let a = ffdkit(&[
        "assemble",
        s(&project),
        "--out",
        s(&single),
        "--no-twist",
        "--no-report",
        "--quiet",
    ]);
    assert!(a.status.success(), "{}", stderr(&a));
    let mine = json(&out.join(names[3]).join("report.json"));
    let theirs = json(&single.join("report.json"));
    for key in [
        "mean_distance_final",
        "iterations",
        "overlaps_final",
        "stop_reason",
    ] {
        assert_eq!(mine[key], theirs[key], "{key}");
    }
    assert_eq!(
        files_in(&out.join(names[3]).join("components")),
        files_in(&single.join("components"))
    );

    // The record: every alternative, the settings applied, symmetric distances.
    let record = json(&out.join("sweep.json"));
    let alts = record["alternatives"].as_array().unwrap();
    assert_eq!(alts.len(), 4);
    let eps: Vec<f64> = alts
        .iter()
        .map(|a| a["mean_distance_final"].as_f64().unwrap())
        .collect();
    assert_eq!(alts[1]["twist"], false);
    assert_eq!(alts[2]["total_elasticity"], 0.005);
    // The paper's contrast (Fig. 18): without twist the gaps close clearly less.
    assert!(eps[1] > 1.1 * eps[0] && eps[3] > 1.1 * eps[2], "{eps:?}");
    let d = record["distances"].as_array().unwrap();
    for (i, row) in d.iter().enumerate() {
        assert_eq!(row[i].as_f64().unwrap(), 0.0);
        for (j, x) in row.as_array().unwrap().iter().enumerate() {
            assert_eq!(*x, d[j][i]);
        }
    }
    assert!(d[0][1].as_f64().unwrap() > 0.0, "twist changes the shape");

    // The page shows every alternative, each with its thumbnail.
    let html = std::fs::read_to_string(out.join("index.html")).unwrap();
    assert_eq!(html.matches("class=\"alternative\"").count(), 4);
    for n in names {
        assert!(html.contains(&format!("data-name=\"{n}\"")), "{n}");
    }
    assert_eq!(html.matches("data:image/png;base64,").count(), 5);
}

#[test]
fn the_projects_sweep_table_is_the_grid_and_bad_grids_are_refused() {
    let tmp = tempfile::tempdir().unwrap();
    let boat = tmp.path().join("boat");
    small_boat(&boat);
    let text = std::fs::read_to_string(boat.join("project.toml")).unwrap();
    let with = |extra: &str| {
        let p = boat.join("sweep.toml");
        std::fs::write(&p, format!("{text}\n{extra}\n")).unwrap();
        p
    };

    let bad = with("[sweep]\nbending = [-1.0]");
    let run = ffdkit(&["sweep", s(&bad), "--out", s(&tmp.path().join("x"))]);
    assert_eq!(run.status.code(), Some(2));
    let err = stderr(&run);
    assert!(
        err.contains("sweep.toml") && err.contains("[sweep] bending = -1"),
        "{err}"
    );
    assert_eq!(err.trim().lines().count(), 1, "{err}");
    assert!(!tmp.path().join("x").exists());

    let big = with(
        "[sweep]\ntotal_elasticity = [0.001, 0.002, 0.003, 0.004, 0.005, 0.006, 0.007, 0.008, 0.009]\nuniform_elasticity = [0.01, 0.02, 0.03, 0.04, 0.05, 0.06, 0.07, 0.08]",
    );
    let run = ffdkit(&["sweep", s(&big), "--out", s(&tmp.path().join("x"))]);
    assert_eq!(run.status.code(), Some(2));
    assert!(
        stderr(&run).contains("alternatives = 72"),
        "{}",
        stderr(&run)
    );

    // A flag out of range names itself and its range.
    let project = boat.join("project.toml");
    let run = ffdkit(&[
        "sweep",
        s(&project),
        "--out",
        s(&tmp.path().join("x")),
        "--jobs",
        "0",
    ]);
    assert_eq!(run.status.code(), Some(2));
    assert!(stderr(&run).contains("[1, 64]"), "{}", stderr(&run));

    // The output may not hold the project's inputs.
    let run = ffdkit(&["sweep", s(&project), "--out", s(&boat)]);
    assert_eq!(run.status.code(), Some(2));
    assert!(boat.join("components").is_dir());

    // A table with one axis: two alternatives, with the table's values.
    let table = with("[sweep]\ntwist = [true, false]\n");
    let out = tmp.path().join("t");
    let run = ffdkit(&[
        "sweep",
        s(&table),
        "--out",
        s(&out),
        "--no-reports",
        "--max-iterations",
        "5",
    ]);
    assert!(run.status.success(), "{}", stderr(&run));
    let record = json(&out.join("sweep.json"));
    let alts = record["alternatives"].as_array().unwrap();
    assert_eq!(alts.len(), 2);
    assert_eq!(alts[0]["name"], "01");
    assert_eq!(alts[1]["name"], "02-notwist");
    assert!(alts.iter().all(|a| a["iterations"].as_u64().unwrap() <= 5));
}

/// Run by scripts/report_browser_test.sh on a sweep folder and the DOM headless Chromium made of
/// its index.html: every alternative of sweep.json is on the page, and the browser decoded every
/// image (the scanned state and one thumbnail per alternative).
#[test]
#[ignore = "needs a browser's DOM dump: scripts/report_browser_test.sh"]
fn browser_sweep_page_shows_every_alternative() {
    let var = |k: &str| std::env::var(k).unwrap_or_else(|_| panic!("{k} is not set"));
    let (dir, dom) = (var("FFDKIT_SWEEP"), var("FFDKIT_DOM"));
    let record = json(&Path::new(&dir).join("sweep.json"));
    let alts = record["alternatives"].as_array().unwrap();
    assert!(!alts.is_empty());
    let dom = std::fs::read_to_string(dom).unwrap();
    for a in alts {
        let name = a["name"].as_str().unwrap();
        assert!(
            dom.contains(&format!("data-name=\"{name}\"")),
            "{name} is not on the page"
        );
    }
    let n = alts.len() + 1;
    assert!(
        dom.contains(&format!("data-images=\"{n}/{n}\"")),
        "the browser did not decode all {n} images"
    );
}
