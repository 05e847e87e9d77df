//! `ffdkit vdm` run as a user would: outputs and metrics, one-line errors with exit code 2, and
//! nothing written on failure.

mod common;

use std::path::Path;
use std::process::Output;

use common::{files_in, glb_json, json, stderr};
use ffdkit_geom::Vec3;
use ffdkit_geom::io;
use ffdkit_geom::primitives::is_watertight;

/// Runs `ffdkit vdm ARGS` in `dir`.
fn ffdkit(dir: &Path, args: &[&str]) -> Output {
    common::ffdkit_in(dir, &[&["vdm"], args].concat())
}

#[test]
fn sphube_from_builtins_writes_mesh_metrics_and_pictures() {
    let dir = tempfile::tempdir().unwrap();
    let out = ffdkit(
        dir.path(),
        &[
            "--base",
            "builtin:sphere?res=64",
            "--view1",
            "+z",
            "--target",
            "builtin:cube",
            "--view2",
            "+x",
            "--out",
            "s.obj",
            "--gltf",
        ],
    );
    assert!(out.status.success(), "{}", stderr(&out));
    assert_eq!(
        files_in(dir.path()),
        [
            "s.base-view1.png",
            "s.figures",
            "s.glb",
            "s.json",
            "s.obj",
            "s.output-view1.png",
            "s.output-view2.png",
            "s.report.html",
            "s.target-view2.png"
        ]
    );
    // The report is written by default, and said where.
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert!(
        stdout.lines().any(|l| l.ends_with("s.report.html")),
        "{stdout}"
    );
    let page = std::fs::read_to_string(dir.path().join("s.report.html")).unwrap();
    assert!(page.starts_with("<!DOCTYPE html>"), "{}", &page[..100]);
    let record = json(&dir.path().join("s.json"));
    let m = &record["metrics"];
    assert_eq!(m["resolution"], 1024);
    assert_eq!(m["mode"], "free");
    assert!(m["iou_view1"].as_f64().unwrap() >= 0.97, "{m}");
    assert_eq!(m["folds"], false);
    assert_eq!(m["output"]["self_intersecting_faces"], 0);
    assert_eq!(m["output"]["manifold"], true);
    assert_eq!(stderr(&out), "", "silence when all is well");
    let mesh = io::read(&dir.path().join("s.obj"))
        .unwrap()
        .into_mesh(Path::new("s.obj"))
        .unwrap();
    assert_eq!(mesh.vertices.len() as u64, m["vertices"].as_u64().unwrap());
    assert!(is_watertight(&mesh));
    // OUT.glb holds the same mesh: as many positions and indices as the OBJ.
    let gltf = glb_json(&dir.path().join("s.glb"));
    let accessors = gltf["accessors"].as_array().unwrap();
    let prim = &gltf["meshes"][0]["primitives"][0];
    let position = &accessors[prim["attributes"]["POSITION"].as_u64().unwrap() as usize];
    assert_eq!(
        position["count"].as_u64().unwrap() as usize,
        mesh.vertices.len()
    );
    let indices = &accessors[prim["indices"].as_u64().unwrap() as usize];
    assert_eq!(
        indices["count"].as_u64().unwrap() as usize,
        3 * mesh.triangles.len()
    );
    // The picture of the output from V1 is a PNG of the raster size.
    let png = std::fs::read(dir.path().join("s.output-view1.png")).unwrap();
    assert!(png.starts_with(b"\x89PNG"));
    assert_eq!(u32::from_be_bytes(png[16..20].try_into().unwrap()), 1024);
}

#[test]
fn new_self_intersections_are_a_warning_naming_the_option_that_avoids_them() {
    // The Stanford bunny (npm `bunny`) as the airplane (pyvista's `airplane.ply`) with the fair
    // B-spline map: the map folds and faces cross; axis mode, cut along its map's cells, adds none
    // (both measured exactly).
    let data = Path::new(env!("CARGO_MANIFEST_DIR")).join("../vdm/tests/data");
    let dir = tempfile::tempdir().unwrap();
    let (bunny, airplane) = (data.join("bunny.obj"), data.join("airplane.ply"));
    let out = ffdkit(
        dir.path(),
        &[
            "--base",
            bunny.to_str().unwrap(),
            "--target",
            airplane.to_str().unwrap(),
            "--map",
            "bspline",
            "--out",
            "b.ply",
            "--no-report",
        ],
    );
    assert!(out.status.success(), "{}", stderr(&out));
    let err = stderr(&out);
    let lines: Vec<&str> = err.lines().collect();
    assert_eq!(lines.len(), 1, "{err}");
    assert!(
        lines[0].starts_with("warning: ")
            && lines[0].ends_with("rerun with --mode axis, which adds none"),
        "{err}"
    );
    let m = json(&dir.path().join("b.json"))["metrics"].clone();
    assert_eq!(m["input"]["self_intersecting_faces"], 0);
    let added = m["output"]["self_intersecting_faces"].as_u64().unwrap();
    assert!(
        added > 0 && lines[0].contains(&format!(" {added} faces")),
        "{m}"
    );
    assert_eq!(
        (
            m["input"]["watertight"].clone(),
            m["input"]["manifold"].clone()
        ),
        (true.into(), true.into())
    );
    // Taking the advice: no warning.
    let again = ffdkit(
        dir.path(),
        &[
            "--base",
            bunny.to_str().unwrap(),
            "--target",
            airplane.to_str().unwrap(),
            "--mode",
            "axis",
            "--out",
            "f.ply",
            "--no-report",
        ],
    );
    assert!(again.status.success(), "{}", stderr(&again));
    assert_eq!(stderr(&again), "");
    let m = json(&dir.path().join("f.json"))["metrics"].clone();
    assert_eq!(m["output"]["self_intersecting_faces"], 0);
}

#[test]
fn axis_mode_keeps_the_view_from_v2_and_reads_files() {
    let dir = tempfile::tempdir().unwrap();
    // The base from a file (a builtin written as PLY), the output as STL.
    let cyl = ffdkit_geom::primitives::Primitive::Cylinder
        .mesh(48)
        .unwrap();
    let g = io::Geometry::from_mesh(cyl);
    io::write(
        &dir.path().join("cyl.ply"),
        &g.cloud,
        &g.triangles,
        io::Encoding::Binary,
    )
    .unwrap();
    let out = ffdkit(
        dir.path(),
        &[
            "--base",
            "cyl.ply",
            "--view1",
            "-y",
            "--target",
            "builtin:tri-prism",
            "--view2",
            "+z",
            "--out",
            "a.stl",
            "--mode",
            "axis",
            "--resolution",
            "512",
            "--subdivide",
            "8",
            "--no-report",
        ],
    );
    assert!(out.status.success(), "{}", stderr(&out));
    assert_eq!(
        files_in(dir.path()),
        [
            "a.base-view1.png",
            "a.json",
            "a.output-view1.png",
            "a.output-view2.png",
            "a.stl",
            "a.target-view2.png",
            "cyl.ply"
        ],
        "--no-report: no report, no figures; no --gltf: no .glb"
    );
    let m = json(&dir.path().join("a.json"))["metrics"].clone();
    assert_eq!(m["mode"], "axis");
    assert!(m["iou_view2"].as_f64().unwrap() >= 0.99, "{m}");
    assert!(m["iou_view1"].as_f64().unwrap() >= 0.95, "{m}");
    let mesh = io::read(&dir.path().join("a.stl"))
        .unwrap()
        .into_mesh(Path::new("a.stl"))
        .unwrap();
    assert!(
        is_watertight(&mesh),
        "STL round trip (welded on reading) keeps the mesh closed"
    );
    // Axis mode moves vertices only along V2 = z: x and y of every vertex stay on the cylinder's
    // subdivided surface, i.e. within its radius.
    assert!(
        mesh.vertices
            .iter()
            .all(|v| Vec3::new(v.x, v.y, 0.0).norm() <= 1.0 + 1e-5)
    );
}

#[test]
fn bad_input_is_one_line_exit_2_and_writes_nothing() {
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(dir.path().join("points.obj"), "v 0 0 0\nv 1 0 0\nv 0 1 0\n").unwrap();
    std::fs::write(
        dir.path().join("nan.obj"),
        "v 0 0 0\nv nan 0 0\nv 0 1 0\nf 1 2 3\n",
    )
    .unwrap();
    // Each case: options replacing the defaults below (by name), and a phrase the error must hold.
    let defaults = [
        ("--base", "builtin:sphere"),
        ("--target", "builtin:cube"),
        ("--out", "o.obj"),
    ];
    let cases: Vec<(Vec<&str>, &str)> = vec![
        (vec!["--view1", "0,0,0"], "cannot be normalised"),
        (vec!["--view2", "+w"], "cannot read view"),
        (vec!["--view2", "1,0,0.2"], "--allow-oblique"),
        (vec!["--max-triangles", "20000001"], "max-triangles"),
        (vec!["--view2", "-z"], "parallel"),
        (
            vec!["--resolution", "32"],
            "resolution = 32 is out of range: expected an integer in [64, 16384]",
        ),
        (
            vec!["--resolution", "20000"],
            "resolution = 20000 is out of range: expected an integer in [64, 16384]",
        ),
        (
            vec!["--samples", "300"],
            "use at most 256 samples or a grid of at least 18",
        ),
        (
            vec!["--grid", "2"],
            "grid = 2 is out of range: expected an integer in [4, 48]",
        ),
        (vec!["--subdivide", "0"], "subdivide"),
        (
            vec!["--view1", "+x", "--target", "points.obj"],
            "points.obj",
        ),
        (vec!["--target", "nan.obj"], "not finite"),
        (vec!["--target", "builtin:teapot"], "unknown built-in shape"),
        (vec!["--target", "builtin:cube?res=x"], "res=N"),
        (vec!["--out", "o.las"], "points only"),
    ];
    for (extra, needle) in cases {
        let mut args: Vec<&str> = Vec::new();
        for (name, value) in defaults {
            if !extra.contains(&name) {
                args.extend([name, value]);
            }
        }
        args.extend(&extra);
        let out = ffdkit(dir.path(), &args);
        let err = stderr(&out);
        assert_eq!(out.status.code(), Some(2), "{extra:?}: {err}");
        assert_eq!(
            err.trim_end().lines().count(),
            1,
            "{extra:?}: one line: {err}"
        );
        assert!(err.contains(needle), "{extra:?}: {err:?} lacks {needle:?}");
        assert_eq!(
            files_in(dir.path()),
            ["nan.obj", "points.obj"],
            "{extra:?} left files"
        );
    }
}

#[test]
fn an_output_that_is_an_input_is_refused_and_left_alone() {
    let dir = tempfile::tempdir().unwrap();
    let triangle = "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n";
    std::fs::write(dir.path().join("a.obj"), triangle).unwrap();
    std::fs::write(dir.path().join("b.obj"), triangle).unwrap();
    let cases: [&[&str]; 3] = [
        &[
            "--base",
            "a.obj",
            "--target",
            "builtin:cube",
            "--out",
            "a.obj",
        ],
        &[
            "--base",
            "builtin:sphere",
            "--target",
            "a.obj",
            "--out",
            "./a.obj",
        ],
        &["--base", "a.obj", "--target", "b.obj", "--out", "b.obj"],
    ];
    for args in cases {
        let out = ffdkit(dir.path(), args);
        let err = stderr(&out);
        assert_eq!(out.status.code(), Some(2), "{args:?}: {err}");
        assert_eq!(err.trim_end().lines().count(), 1, "{args:?}: {err}");
        assert!(err.contains("refusing to overwrite"), "{args:?}: {err}");
        assert_eq!(files_in(dir.path()), ["a.obj", "b.obj"], "{args:?}");
        for name in ["a.obj", "b.obj"] {
            let text = std::fs::read_to_string(dir.path().join(name)).unwrap();
            assert_eq!(text, triangle, "{args:?} changed {name}");
        }
    }
}

#[test]
fn flat_target_seen_edge_on_has_zero_area() {
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(
        dir.path().join("flat.obj"),
        "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n",
    )
    .unwrap();
    let out = ffdkit(
        dir.path(),
        &[
            "--base",
            "builtin:sphere",
            "--target",
            "flat.obj",
            "--view2",
            "+x",
            "--out",
            "o.obj",
        ],
    );
    assert_eq!(out.status.code(), Some(2));
    assert!(stderr(&out).contains("zero area"), "{}", stderr(&out));
    assert_eq!(files_in(dir.path()), ["flat.obj"]);
}

#[test]
fn a_report_failure_is_one_line_exit_2_and_keeps_the_model() {
    let dir = tempfile::tempdir().unwrap();
    // A directory where the report page goes makes writing the report fail.
    std::fs::create_dir(dir.path().join("r.report.html")).unwrap();
    let out = ffdkit(
        dir.path(),
        &[
            "--base",
            "builtin:sphere?res=24",
            "--target",
            "builtin:cube",
            "--resolution",
            "256",
            "--out",
            "r.obj",
        ],
    );
    let err = stderr(&out);
    assert_eq!(out.status.code(), Some(2), "{err}");
    assert_eq!(err.trim_end().lines().count(), 1, "{err}");
    assert!(err.contains("report could not be written"), "{err}");
    assert!(err.contains("ffdkit report r.json"), "{err}");
    for kept in ["r.obj", "r.json", "r.output-view1.png"] {
        assert!(dir.path().join(kept).is_file(), "{kept} removed: {err}");
    }
}

/// Vertices of the viewer state `name` in a report page.
fn viewer_vertices(page: &str, name: &str) -> usize {
    use base64::Engine;
    let tag = "id=\"ffdkit-viewer-data\">";
    let rest = &page[page.find(tag).expect("no viewer data") + tag.len()..];
    let data: serde_json::Value =
        serde_json::from_str(&rest[..rest.find("</script>").unwrap()].replace("<\\/", "</"))
            .unwrap();
    let state = data["states"]
        .as_array()
        .unwrap()
        .iter()
        .find(|s| s["name"] == name)
        .unwrap_or_else(|| panic!("no state {name}"));
    state["objects"]
        .as_array()
        .unwrap()
        .iter()
        .map(|o| {
            let bytes = base64::engine::general_purpose::STANDARD
                .decode(o["positions"].as_str().unwrap())
                .unwrap();
            bytes.len() / 12
        })
        .sum()
}

#[test]
fn the_report_rebuilds_the_base_that_ran() {
    use ffdkit_geom::primitives::Primitive;
    let dir = tempfile::tempdir().unwrap();
    let out = ffdkit(
        dir.path(),
        &[
            "--base",
            "builtin:sphere",
            "--target",
            "builtin:cube",
            "--builtin-resolution",
            "24",
            "--resolution",
            "256",
            "--out",
            "b.obj",
        ],
    );
    assert!(out.status.success(), "{}", stderr(&out));
    let record = json(&dir.path().join("b.json"));
    assert_eq!(
        record["inputs"]["base"],
        serde_json::json!({"kind": "builtin", "shape": "sphere", "resolution": 24})
    );
    assert_eq!(
        record["inputs"]["view1"],
        serde_json::json!([0.0, 0.0, 1.0])
    );
    assert_eq!(record["inputs"]["mode"], "free");
    let ran = Primitive::Sphere.mesh(24).unwrap().vertices.len();
    let default = Primitive::Sphere
        .mesh(Primitive::DEFAULT_RESOLUTION)
        .unwrap()
        .vertices
        .len();
    assert_ne!(ran, default, "the test must tell the resolutions apart");
    let page = std::fs::read_to_string(dir.path().join("b.report.html")).unwrap();
    assert_eq!(viewer_vertices(&page, "base"), ran);
    assert!(page.contains("built-in sphere at resolution 24"));
    // `ffdkit report` on the record rebuilds the same base.
    std::fs::remove_file(dir.path().join("b.report.html")).unwrap();
    let again = common::ffdkit_in(dir.path(), &["report", "b.json"]);
    assert!(again.status.success(), "{}", stderr(&again));
    let page = std::fs::read_to_string(dir.path().join("b.report.html")).unwrap();
    assert_eq!(viewer_vertices(&page, "base"), ran);
}
