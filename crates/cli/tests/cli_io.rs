//! `ffdkit convert` and `ffdkit info` run as a user would: exit codes, outputs, one-line errors,
//! nothing left behind on failure.

mod common;

use std::path::Path;

use common::{ffdkit, files_in, stderr};
use ffdkit_geom::io::{self, PlyEncoding, ply};
use ffdkit_geom::{PointCloud, Property, PropertyValues, Scalar, TriMesh, Vec3};

/// A small cloud with colours and normals, positions exact in f32.
fn cloud() -> PointCloud {
    let n = 50;
    let positions = (0..n)
        .map(|i| Vec3::new(i as f64 * 0.25, -(i as f64) / 8.0, (i * i) as f64 / 16.0))
        .collect();
    let red = Property {
        name: "red".into(),
        values: PropertyValues::U8((0..n).map(|i| (i * 5) as u8).collect()),
    };
    let nx = Property {
        name: "nx".into(),
        values: PropertyValues::F32((0..n).map(|i| (i as f32 / 7.0).sin()).collect()),
    };
    PointCloud {
        positions,
        properties: vec![red, nx],
        position_scalar: Scalar::F32,
    }
}

#[test]
fn convert_keeps_properties_through_ascii_ply() {
    let dir = tempfile::tempdir().unwrap();
    let (input, output) = (dir.path().join("in.ply"), dir.path().join("out.ply"));
    ply::write(&input, &cloud(), &[], PlyEncoding::BinaryBigEndian).unwrap();
    let out = ffdkit(&[Path::new("convert"), &input, &output, Path::new("--ascii")]);
    assert!(out.status.success(), "{}", stderr(&out));
    assert!(
        std::fs::read(&output)
            .unwrap()
            .starts_with(b"ply\nformat ascii 1.0\n")
    );
    assert_eq!(io::read_cloud(&output).unwrap(), cloud());
}

#[test]
fn convert_mesh_to_stl_and_obj_and_points_to_las() {
    let dir = tempfile::tempdir().unwrap();
    let input = dir.path().join("tet.ply");
    let mesh = TriMesh::new(
        vec![Vec3::zeros(), Vec3::x(), Vec3::y(), Vec3::z()],
        vec![[0, 1, 2], [0, 3, 1], [1, 3, 2], [0, 2, 3]],
    );
    io::write_mesh(&input, &mesh).unwrap();
    for name in ["tet.stl", "tet.obj"] {
        let output = dir.path().join(name);
        let out = ffdkit(&[Path::new("convert"), &input, &output]);
        assert!(out.status.success(), "{name}: {}", stderr(&out));
        assert_eq!(io::read_mesh(&output).unwrap(), mesh, "{name}");
    }
    let las = dir.path().join("tet.las");
    let out = ffdkit(&[Path::new("convert"), &input, &las]);
    assert!(out.status.success(), "{}", stderr(&out));
    assert!(
        stderr(&out).contains("4 triangles are dropped"),
        "{}",
        stderr(&out)
    );
    // LAS stores integers at scale 1e-9 for this unit extent: positions within half a step.
    let back = io::read_cloud(&las).unwrap().positions;
    assert_eq!(back.len(), 4);
    assert!(
        back.iter()
            .zip(&mesh.vertices)
            .all(|(a, b)| (a - b).amax() <= 0.5e-9 + 1e-15),
        "{back:?}"
    );
}

#[test]
fn info_reports_counts_bounds_and_properties() {
    let dir = tempfile::tempdir().unwrap();
    let input = dir.path().join("c.ply");
    ply::write(&input, &cloud(), &[], PlyEncoding::BinaryLittleEndian).unwrap();
    let out = ffdkit(&[Path::new("info"), &input, Path::new("--json")]);
    assert!(out.status.success(), "{}", stderr(&out));
    let info: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(info["format"], "PLY");
    assert_eq!(info["points"], 50);
    assert_eq!(info["triangles"], 0);
    assert_eq!(info["position_type"], "f32");
    assert_eq!(
        info["bounds"]["min"],
        serde_json::json!([0.0, -49.0 / 8.0, 0.0])
    );
    assert_eq!(
        info["bounds"]["max"],
        serde_json::json!([49.0 * 0.25, 0.0, 49.0 * 49.0 / 16.0])
    );
    assert_eq!(
        info["properties"],
        serde_json::json!([{ "name": "red", "type": "u8" }, { "name": "nx", "type": "f32" }])
    );
    let text = ffdkit(&[Path::new("info"), &input]);
    assert!(text.status.success());
    assert!(String::from_utf8_lossy(&text.stdout).contains("properties: red (u8), nx (f32)"));
}

#[test]
fn bad_input_exits_2_with_one_line_and_no_output() {
    let dir = tempfile::tempdir().unwrap();
    let bad = dir.path().join("bad.ply");
    std::fs::write(&bad, "ply\nformat ascii 1.0\nelement vertex 2\nproperty float x\nproperty float y\nproperty float z\nend_header\n0 0 0\n1 oops 2\n").unwrap();
    let output = dir.path().join("out.ply");
    let out = ffdkit(&[Path::new("convert"), &bad, &output]);
    assert_eq!(out.status.code(), Some(2));
    let err = stderr(&out);
    assert_eq!(err.lines().count(), 1, "{err}");
    assert!(err.contains("bad.ply") && err.contains("line 9"), "{err}");
    assert_eq!(files_in(dir.path()), ["bad.ply"], "nothing written");

    let missing = dir.path().join("missing.stl");
    let out = ffdkit(&[Path::new("info"), &missing]);
    assert_eq!(out.status.code(), Some(2));
    assert!(stderr(&out).contains("missing.stl"), "{}", stderr(&out));

    // Writing a cloud with NaN is refused before anything is written.
    let nan = dir.path().join("nan.ply");
    std::fs::write(&nan, "ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\nproperty float y\nproperty float z\nend_header\nnan 0 0\n").unwrap();
    let out = ffdkit(&[Path::new("convert"), &nan, &dir.path().join("nan.obj")]);
    assert_eq!(out.status.code(), Some(2));
    assert!(stderr(&out).contains("not finite"), "{}", stderr(&out));
    assert_eq!(files_in(dir.path()), ["bad.ply", "nan.ply"]);
}

#[test]
fn convert_refuses_to_overwrite_its_input() {
    let dir = tempfile::tempdir().unwrap();
    let input = dir.path().join("c.ply");
    ply::write(&input, &cloud(), &[], PlyEncoding::Ascii).unwrap();
    let before = std::fs::read(&input).unwrap();
    let same = dir.path().join(".").join("c.ply");
    let out = ffdkit(&[Path::new("convert"), &input, &same]);
    assert_eq!(out.status.code(), Some(2));
    assert!(
        stderr(&out).contains("refusing to overwrite the input"),
        "{}",
        stderr(&out)
    );
    assert_eq!(std::fs::read(&input).unwrap(), before);
    let out = ffdkit(&[Path::new("convert"), &input, &dir.path().join("c.xyz")]);
    assert_eq!(out.status.code(), Some(2));
    assert!(
        stderr(&out).contains("unknown extension"),
        "{}",
        stderr(&out)
    );
    let out = ffdkit(&[Path::new("convert"), &input, &dir.path().join("c.stl")]);
    assert_eq!(out.status.code(), Some(2));
    assert!(
        stderr(&out).contains("STL stores triangles only"),
        "{}",
        stderr(&out)
    );
}
