//! Regression tests for outputs that replaced inputs or each other, and for run folders that
//! were not written as a whole (each named after what failed before): every command refuses,
//! with exit 2 and one line naming both paths, before any work.

mod common;

use std::path::Path;

use common::{ffdkit, files_in, s, stderr};

/// A 3-plank × 600-point boat.
fn small_boat(dir: &Path) {
    common::synth_boat(dir, 3, 600, 0);
}

/// One refused command: exit 2, a single line containing `needle`.
fn refused(args: &[&str], needle: &str) {
    let out = ffdkit(args);
    let err = stderr(&out);
    assert_eq!(out.status.code(), Some(2), "{args:?}: {err}");
    assert_eq!(err.trim_end().lines().count(), 1, "{args:?}: {err}");
    assert!(err.contains(needle), "{args:?}: {err}");
}

#[test]
fn compare_json_onto_a_compared_cloud_is_refused_and_the_cloud_kept() {
    let tmp = tempfile::tempdir().unwrap();
    let boat = tmp.path().join("boat");
    small_boat(&boat);
    let cloud = boat.join("components/p01.ply");
    let before = std::fs::read(&cloud).unwrap();
    let (a, b) = (boat.join("components"), boat.join("truth"));
    refused(
        &["compare", s(&a), s(&b), "--json", s(&cloud)],
        "refusing to overwrite the input",
    );
    assert_eq!(std::fs::read(&cloud).unwrap(), before);
    let json = tmp.path().join("cmp.json");
    let out = ffdkit(&["compare", s(&a), s(&b), "--json", s(&json)]);
    assert!(out.status.success(), "{}", stderr(&out));
    assert!(json.is_file());
}

#[test]
fn flatten_with_one_file_for_both_outputs_is_refused() {
    let tmp = tempfile::tempdir().unwrap();
    let boat = tmp.path().join("boat");
    small_boat(&boat);
    let cloud = boat.join("components/p02.ply");
    let o = tmp.path().join("o.ply");
    refused(
        &["flatten", s(&cloud), "--out", s(&o), "--ruled-out", s(&o)],
        "given as both --out and --ruled-out",
    );
    assert!(!o.exists());
}

#[test]
fn synth_replaces_an_earlier_project_whole_and_refuses_other_folders() {
    let tmp = tempfile::tempdir().unwrap();
    let boat = tmp.path().join("boat");
    small_boat(&boat);
    std::fs::write(boat.join("components/stale.ply"), b"left from before").unwrap();
    small_boat(&boat);
    assert!(!boat.join("components/stale.ply").exists());
    assert_eq!(files_in(tmp.path()), ["boat"], "temporary folders left");

    let photos = tmp.path().join("photos");
    std::fs::create_dir(&photos).unwrap();
    std::fs::write(photos.join("holiday.jpg"), b"x").unwrap();
    refused(
        &["synth", "boat", "--out", s(&photos), "--planks", "3"],
        "not an earlier ffdkit run",
    );
    assert_eq!(files_in(&photos), ["holiday.jpg"]);
}
