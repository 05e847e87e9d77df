//! Regression tests for outputs that replaced inputs or each other, and for run folders that
//! were not written as a whole (each named after what failed before): every command refuses,
//! with exit 2 and one line naming both paths, before any work.

mod common;

use std::path::Path;

use common::{ffdkit, files_in, s, snapshot, stderr};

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
        "not an earlier ffdkit synth run",
    );
    assert_eq!(files_in(&photos), ["holiday.jpg"]);
}

#[test]
fn flatten_that_cannot_write_one_output_writes_neither() {
    let tmp = tempfile::tempdir().unwrap();
    let boat = tmp.path().join("boat");
    small_boat(&boat);
    let cloud = boat.join("components/p02.ply");
    let work = tmp.path().join("work");
    std::fs::create_dir(&work).unwrap();
    let ruled = work.join("r.json");
    std::fs::write(&ruled, b"earlier").unwrap();
    // `--out` lies under a file, so it cannot be written: before, the ruled surface was
    // written first and replaced the earlier one.
    std::fs::write(work.join("blocker"), b"x").unwrap();
    let out = work.join("blocker/o.ply");
    let before = snapshot(&work);
    refused(
        &[
            "flatten",
            s(&cloud),
            "--out",
            s(&out),
            "--ruled-out",
            s(&ruled),
        ],
        "blocker: cannot create",
    );
    assert_eq!(snapshot(&work), before);
    // Both written when both can be, and nothing else left beside them.
    let out = work.join("o.ply");
    let run = ffdkit(&[
        "flatten",
        s(&cloud),
        "--out",
        s(&out),
        "--ruled-out",
        s(&ruled),
    ]);
    assert!(run.status.success(), "{}", stderr(&run));
    assert_eq!(files_in(&work), ["blocker", "o.ply", "r.json"]);
    assert!(common::json(&ruled).is_object());
}

#[test]
fn vdm_that_cannot_write_one_side_file_keeps_the_earlier_model_whole() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path();
    let model = dir.join("m.obj");
    let vdm = |extra: &[&str]| {
        let mut args = vec![
            "vdm",
            "--base",
            "builtin:sphere?res=16",
            "--target",
            "builtin:cube",
            "--resolution",
            "64",
            "--out",
            s(&model),
            "--no-report",
        ];
        args.extend(extra);
        ffdkit(&args)
    };
    let first = vdm(&[]);
    assert!(first.status.success(), "{}", stderr(&first));
    // The glTF side file's place is taken by a folder: before, the mesh, its JSON and the
    // pictures were written over the earlier ones, then removed, losing both runs.
    std::fs::create_dir(dir.join("m.glb")).unwrap();
    std::fs::write(dir.join("m.glb/keep"), b"x").unwrap();
    let before = snapshot(dir);
    let second = vdm(&["--gltf", "--view1", "-y"]);
    let err = stderr(&second);
    assert_eq!(second.status.code(), Some(2), "{err}");
    assert_eq!(err.trim_end().lines().count(), 1, "{err}");
    assert!(err.contains("m.glb: is a folder"), "{err}");
    assert_eq!(snapshot(dir), before);
    // Once the place is free the new model replaces the earlier one whole, and nothing is
    // left beside it.
    std::fs::remove_dir_all(dir.join("m.glb")).unwrap();
    let third = vdm(&["--gltf", "--view1", "-y"]);
    assert!(third.status.success(), "{}", stderr(&third));
    assert_eq!(
        files_in(dir),
        [
            "m.base-view1.png",
            "m.glb",
            "m.json",
            "m.obj",
            "m.output-view1.png",
            "m.output-view2.png",
            "m.target-view2.png"
        ]
    );
    assert_ne!(
        std::fs::read(&model).unwrap(),
        before.iter().find(|(n, _)| n == "m.obj").unwrap().1
    );
}
