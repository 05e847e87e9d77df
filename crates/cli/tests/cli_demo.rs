//! `ffdkit demo --quick` run as a user would: every run's report exists and is linked from
//! `index.html`, the runs' own JSON files meet the issues' thresholds, and a directory of other
//! files is refused with exit code 2 and left untouched.

mod common;

use std::ffi::OsStr;
use std::path::Path;
use std::process::Output;

use common::{ffdkit, json};

/// Runs `ffdkit demo --quick --out OUT`.
fn demo(out: &Path) -> Output {
    ffdkit(&[
        OsStr::new("demo"),
        OsStr::new("--quick"),
        OsStr::new("--out"),
        out.as_os_str(),
    ])
}

fn num(v: &serde_json::Value, key: &str) -> f64 {
    v[key]
        .as_f64()
        .unwrap_or_else(|| panic!("{key} missing in {v}"))
}

/// Every `attr="…"` value in `html`.
fn attribute_values<'a>(html: &'a str, attr: &str) -> Vec<&'a str> {
    let open = format!("{attr}=\"");
    html.match_indices(&open)
        .map(|(i, _)| {
            let rest = &html[i + open.len()..];
            &rest[..rest.find('"').expect("closed attribute")]
        })
        .collect()
}

#[test]
fn quick_demo_writes_linked_reports_meeting_the_thresholds() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path().join("demo");
    let out = demo(&dir);
    let stderr = common::stderr(&out);
    assert!(out.status.success(), "{stderr}");
    assert!(
        stderr.contains("[1/"),
        "stages are named on stderr: {stderr}"
    );

    let index = std::fs::read_to_string(dir.join("index.html")).unwrap();
    let links = attribute_values(&index, "href");
    for run in ["exp1-scanned", "sphube", "cylinder-cone"] {
        let report = format!("{run}/report.html");
        assert!(links.contains(&report.as_str()), "{report} not linked");
    }
    // One report per run: the demo's vdm runs have no second `NAME.report.html`.
    assert!(!dir.join("sphube/sphube.report.html").exists());
    for target in links.iter().chain(&attribute_values(&index, "src")) {
        assert!(dir.join(target).is_file(), "index links a missing {target}");
    }
    // Every report the index links is a page, not an empty file.
    for link in &links {
        let page = std::fs::read_to_string(dir.join(link)).unwrap();
        assert!(
            page.starts_with("<!DOCTYPE html>") && page.len() > 10_000,
            "{link}"
        );
    }

    // VDM: the sphube from V1 ≥ 0.97 (free mode); axis mode also keeps V2 ≥ 0.99.
    let sphube = &json(&dir.join("sphube/sphube.json"))["metrics"];
    assert!(num(sphube, "iou_view1") >= 0.97, "{sphube}");
    assert_eq!(sphube["folds"], false);
    let axis = &json(&dir.join("cylinder-cone/cylinder-cone.json"))["metrics"];
    assert_eq!(axis["mode"], "axis");
    assert!(num(axis, "iou_view1") >= 0.97, "{axis}");
    assert!(num(axis, "iou_view2") >= 0.99, "{axis}");

    // Assembly Exp. 1: ε_reg falls by ≥ 80 %, lengths within ±0.5 %, closer to truth.
    let exp1 = json(&dir.join("exp1-scanned/report.json"));
    let (before, after) = (
        num(&exp1, "mean_distance_initial"),
        num(&exp1, "mean_distance_final"),
    );
    assert!(after <= 0.2 * before, "eps_reg {before} -> {after}");
    for c in exp1["components"].as_array().unwrap() {
        assert!(num(c, "length_change_pct").abs() <= 0.5, "{c}");
    }
    let rms_before = num(&json(&dir.join("boat/truth.json")), "rms");
    let rms_after = num(&json(&dir.join("exp1-scanned/truth.json")), "rms");
    assert!(
        rms_after < rms_before,
        "RMS to truth {rms_before} -> {rms_after}"
    );
    // The index shows the numbers of the JSON files.
    assert!(
        index.contains(&format!("{before:.4} → {after:.4}")),
        "{index}"
    );

    // A second demo into the same directory replaces its runs.
    assert!(demo(&dir).status.success());
}

#[test]
fn refuses_a_non_empty_directory_it_did_not_make() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path().join("mine");
    std::fs::create_dir(&dir).unwrap();
    std::fs::write(dir.join("notes.txt"), "keep me").unwrap();
    let out = demo(&dir);
    let stderr = common::stderr(&out);
    assert_eq!(out.status.code(), Some(2), "{stderr}");
    assert_eq!(stderr.trim_end().lines().count(), 1, "{stderr}");
    assert!(stderr.contains("not made by `ffdkit demo`"), "{stderr}");
    let names: Vec<_> = std::fs::read_dir(&dir)
        .unwrap()
        .map(|e| e.unwrap().file_name())
        .collect();
    assert_eq!(names, ["notes.txt"], "nothing written");
}
