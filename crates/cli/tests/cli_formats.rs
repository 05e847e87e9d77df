//! `ffdkit convert` between LAS/LAZ, PLY, E57, OFF and glTF, and `ffdkit fit`'s quality record,
//! run as a user would.

mod common;

use std::path::Path;

use common::{ffdkit, s, stderr};
use ffdkit_geom::Vec3;
use ffdkit_geom::io;

fn las_fixture(name: &str) -> std::path::PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../geom/tests/fixtures/las")
        .join(name)
}

#[test]
fn laz_through_ply_and_back_keeps_every_field_and_obj_warns_once() {
    let dir = tempfile::tempdir().unwrap();
    let (ply, las, obj) = (
        dir.path().join("a.ply"),
        dir.path().join("b.las"),
        dir.path().join("c.obj"),
    );
    let src = las_fixture("pf8.laz");
    for (from, to) in [(&src, &ply), (&ply, &las)] {
        let out = ffdkit(&["convert", s(from), s(to)]);
        assert!(out.status.success(), "{}", stderr(&out));
        assert!(stderr(&out).is_empty(), "{}", stderr(&out));
    }
    let a = io::read_cloud(&src).unwrap();
    let b = io::read_cloud(&las).unwrap();
    for p in &a.properties {
        assert_eq!(b.property(&p.name), Some(p), "{}", p.name);
    }
    let out = ffdkit(&["convert", s(&src), s(&obj)]);
    assert!(out.status.success());
    let err = stderr(&out);
    assert_eq!(err.lines().count(), 1, "{err}");
    assert!(
        err.starts_with("warning: OBJ cannot store") && err.contains("'nir'"),
        "{err}"
    );
}

#[test]
fn obj_converts_to_glb_and_off() {
    let dir = tempfile::tempdir().unwrap();
    let obj = dir.path().join("t.obj");
    std::fs::write(
        &obj,
        "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 0 1\nf 1 2 3\nf 1 3 4\n",
    )
    .unwrap();
    for name in ["t.glb", "t.off"] {
        let out = ffdkit(&["convert", s(&obj), s(&dir.path().join(name))]);
        assert!(out.status.success(), "{name}: {}", stderr(&out));
        assert!(
            String::from_utf8_lossy(&out.stdout).contains("2 triangles"),
            "{name}"
        );
    }
    let back = io::read_mesh(&dir.path().join("t.off")).unwrap();
    assert_eq!(back.triangles, vec![[0, 1, 2], [0, 2, 3]]);
}

#[test]
fn fit_records_quality_and_warns_on_a_blob() {
    let dir = tempfile::tempdir().unwrap();
    let n = 3000;
    let egg: Vec<Vec3> = (0..n)
        .map(|i| {
            let (t, p) = (
                i as f64 * 2.399963,
                (1.0 - 2.0 * (i as f64 + 0.5) / n as f64).acos(),
            );
            Vec3::new(1.6 * p.sin() * t.cos(), p.sin() * t.sin(), 0.8 * p.cos())
        })
        .collect();
    let path = dir.path().join("egg.ply");
    io::write_cloud(&path, &ffdkit_geom::PointCloud::from_positions(egg)).unwrap();
    let json = dir.path().join("egg.json");
    let out = ffdkit(&["fit", s(&path), "--out", s(&json)]);
    assert!(out.status.success(), "{}", stderr(&out));
    let warnings: Vec<String> = stderr(&out)
        .lines()
        .filter(|l| l.starts_with("warning:"))
        .map(str::to_string)
        .collect();
    assert_eq!(warnings.len(), 1, "{warnings:?}");
    assert!(
        warnings[0].contains("egg.ply") && warnings[0].contains("crop it"),
        "{warnings:?}"
    );
    let v: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&json).unwrap()).unwrap();
    let e = v["quality"]["elongation"].as_f64().unwrap();
    assert!(e > 1.0 && e < 3.0, "{e}");
    assert_eq!(v["quality"]["branches"], 1);
}
