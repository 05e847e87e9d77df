//! OBJ, OFF, STL, glTF, LAS/LAZ and E57 through `ffdkit_geom::io`: round trips, files written by the
//! format crates' own writers read back with ours, dispatch rules, malformed files.

mod io_support;

use std::path::{Path, PathBuf};

use ffdkit_geom::io::{self, Format, Geometry};
use ffdkit_geom::{PointCloud, Property, PropertyValues, Scalar, TriMesh, Vec3};
use io_support::{octahedron, random_mesh, sample_cloud, write_e57};

fn temp(name: &str) -> (tempfile::TempDir, PathBuf) {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join(name);
    (dir, path)
}

/// The triangles as corner positions, for comparing meshes whose vertices were renumbered.
fn corner_soup(mesh: &TriMesh) -> Vec<[Vec3; 3]> {
    (0..mesh.triangles.len()).map(|t| mesh.corners(t)).collect()
}

#[test]
fn obj_round_trips_exactly() {
    let (_dir, path) = temp("m.obj");
    let mesh = random_mesh(11, 30);
    io::write_mesh(&path, &mesh).unwrap();
    assert_eq!(io::read_mesh(&path).unwrap(), mesh);
    let cloud = PointCloud::from_positions(mesh.vertices.clone());
    io::write_cloud(&path, &cloud).unwrap();
    assert_eq!(io::read_cloud(&path).unwrap(), cloud);
}

#[test]
fn stl_round_trips_and_welds() {
    let (_dir, path) = temp("m.stl");
    let mesh = octahedron();
    io::write_mesh(&path, &mesh).unwrap();
    let back = io::read_mesh(&path).unwrap();
    assert_eq!(
        back.vertices.len(),
        mesh.vertices.len(),
        "corners welded back into shared vertices"
    );
    assert_eq!(corner_soup(&back), corner_soup(&mesh));
    // Read as a cloud, an STL gives its (welded) vertices, marked f32.
    let cloud = io::read_cloud(&path).unwrap();
    assert_eq!(cloud.len(), 6);
    assert_eq!(cloud.position_scalar, Scalar::F32);
}

#[test]
fn stl_truncated_is_an_error() {
    let (_dir, path) = temp("m.stl");
    io::write_mesh(&path, &octahedron()).unwrap();
    let bytes = std::fs::read(&path).unwrap();
    std::fs::write(&path, &bytes[..bytes.len() - 7]).unwrap();
    let e = io::read_mesh(&path).unwrap_err().to_string();
    assert!(e.contains("m.stl") && e.contains("truncated"), "{e}");
}

/// A cloud carrying exactly the properties LAS stores, in LAS's own types.
fn las_cloud() -> PointCloud {
    let base = sample_cloud(5, 200, Scalar::F64);
    let take = |name: &str| base.property(name).unwrap().clone();
    let mut properties = vec![take("intensity")];
    properties.push(Property {
        name: "classification".into(),
        values: PropertyValues::U8((0..200).map(|i| (i % 19) as u8).collect()),
    });
    properties.push(Property {
        name: "gps_time".into(),
        ..take("time")
    });
    for c in ["red", "green", "blue"] {
        let PropertyValues::U8(v) = take(c).values else {
            unreachable!()
        };
        properties.push(Property {
            name: c.into(),
            values: PropertyValues::U16(v.iter().map(|&x| x as u16 * 257).collect()),
        });
    }
    PointCloud {
        positions: base.positions,
        properties,
        position_scalar: Scalar::F64,
    }
}

#[test]
fn las_and_laz_round_trip() {
    let cloud = las_cloud();
    for name in ["c.las", "c.laz"] {
        let (_dir, path) = temp(name);
        io::write_cloud(&path, &cloud).unwrap();
        let back = io::read_cloud(&path).unwrap();
        for p in &cloud.properties {
            assert_eq!(back.property(&p.name), Some(p), "{name}");
        }
        // Point format 3: its other fields read as zeros.
        assert_eq!(back.properties.len(), 12 + 4, "{name}");
        // Extent 100 m: half-extent 50 fits 2e9 steps of 1e-7 m, so positions are within 0.5e-7.
        let worst = back
            .positions
            .iter()
            .zip(&cloud.positions)
            .map(|(a, b)| (a - b).amax())
            .fold(0.0, f64::max);
        assert!(worst <= 0.5e-7 + 1e-12, "{name}: {worst}");
        assert_eq!(back.len(), cloud.len());
    }
}

#[test]
fn las_written_by_the_las_crate() {
    let (_dir, path) = temp("by_las.las");
    let mut builder = las::Builder::from((1, 2));
    builder.point_format = las::point::Format::new(3).unwrap();
    let mut writer = las::Writer::from_path(&path, builder.into_header().unwrap()).unwrap();
    for i in 0..5 {
        let point = las::Point {
            x: i as f64,
            y: 2.0 * i as f64,
            z: -0.25 * i as f64,
            intensity: 100 * i as u16,
            classification: las::point::Classification::Ground,
            gps_time: Some(1000.0 + i as f64),
            color: Some(las::Color::new(i as u16, 2 * i as u16, 65535)),
            ..Default::default()
        };
        writer.write_point(point).unwrap();
    }
    writer.close().unwrap();
    drop(writer);
    let cloud = io::read_cloud(&path).unwrap();
    assert_eq!(cloud.positions[3], Vec3::new(3.0, 6.0, -0.75));
    assert_eq!(
        cloud.property("intensity").unwrap().values,
        PropertyValues::U16(vec![0, 100, 200, 300, 400])
    );
    assert_eq!(
        cloud.property("classification").unwrap().values,
        PropertyValues::U8(vec![2; 5])
    );
    assert_eq!(
        cloud.property("gps_time").unwrap().values.get_f64(4),
        1004.0
    );
    assert_eq!(
        cloud.property("green").unwrap().values,
        PropertyValues::U16(vec![0, 2, 4, 6, 8])
    );
    // Truncated: an error, not a panic.
    let bytes = std::fs::read(&path).unwrap();
    std::fs::write(&path, &bytes[..bytes.len() - 10]).unwrap();
    let e = io::read_cloud(&path).unwrap_err().to_string();
    assert!(e.contains("by_las.las"), "{e}");
    std::fs::write(&path, &bytes[..100]).unwrap();
    assert!(io::read_cloud(&path).is_err());
}

#[test]
fn e57_every_scan_posed_with_intensity_and_colour() {
    let (_dir, path) = temp("scans.e57");
    let expected = write_e57(&path);
    let geometry = io::read(&path).unwrap();
    // Intensity as stored; the limits (here those of the u16 type) kept beside it.
    assert_eq!(geometry.metadata.e57_intensity_limits, Some([0.0, 65535.0]));
    let cloud = geometry.cloud;
    assert_eq!(cloud.len(), expected.len(), "invalid points skipped");
    for (i, (p, intensity, colour)) in expected.iter().enumerate() {
        assert!(
            (cloud.positions[i] - p).amax() <= 1e-12,
            "point {i}: {} vs {p}",
            cloud.positions[i]
        );
        approx::assert_relative_eq!(
            cloud.property("intensity").unwrap().values.get_f64(i),
            *intensity as f64,
            epsilon = 1e-7
        );
        for (name, &c) in ["red", "green", "blue"].iter().zip(colour) {
            assert_eq!(
                cloud.property(name).unwrap().values.get_f64(i),
                c as f64,
                "{name} of point {i}"
            );
        }
    }
    let bytes = std::fs::read(&path).unwrap();
    std::fs::write(&path, &bytes[..bytes.len() / 2]).unwrap();
    let e = io::read_cloud(&path).unwrap_err().to_string();
    assert!(e.contains("scans.e57"), "{e}");
}

#[test]
fn dispatch_rules() {
    let (_dir, path) = temp("x.stl");
    let cloud = PointCloud::from_positions(vec![Vec3::zeros(); 3]);
    let e = io::write_cloud(&path, &cloud).unwrap_err().to_string();
    assert!(
        e.contains("STL stores triangles only") && e.contains(".ply"),
        "{e}"
    );
    let e = io::write_mesh(&path.with_extension("las"), &octahedron())
        .unwrap_err()
        .to_string();
    assert!(e.contains("LAS stores points only"), "{e}");
    let e = io::read_cloud(&path.with_extension("xyz"))
        .unwrap_err()
        .to_string();
    assert!(e.contains("unknown extension"), "{e}");
    assert_eq!(Format::from_path(Path::new("A.PLY")).unwrap(), Format::Ply);
    let e = io::read_cloud(&path.with_extension("ply"))
        .unwrap_err()
        .to_string();
    assert!(e.contains("x.ply") && e.contains("No such file"), "{e}");

    let ply = path.with_extension("ply");
    io::write_cloud(&ply, &cloud).unwrap();
    let e = io::read_mesh(&ply).unwrap_err().to_string();
    assert!(e.contains("no faces"), "{e}");
    let mut bad = cloud.clone();
    bad.positions[1].y = f64::NAN;
    let out = path.with_extension("obj");
    assert!(
        io::write_cloud(&out, &bad)
            .unwrap_err()
            .to_string()
            .contains("not finite")
    );
    assert!(!out.exists());

    let sample = io::Geometry::from_cloud(sample_cloud(1, 2, Scalar::F32));
    // LAS keeps every property (the ones it has no field for as extra bytes).
    assert!(Format::Las.losses(&sample).unwrap().is_empty());
    assert!(Format::Ply.losses(&sample).unwrap().is_empty());
    let obj = Format::Obj.losses(&sample).unwrap();
    assert!(obj.len() == 1 && obj[0].contains("'red'"), "{obj:?}");
}

#[test]
fn off_reads_comments_polygons_face_colours_and_round_trips() {
    let (_dir, path) = temp("g.off");
    std::fs::write(
        &path,
        "OFF # Geomview\n# a unit square and a triangle\n5 2 0\n0 0 0\n1 0 0\n1 1 0\n0 1 0\n0.5 0.5 1.25\n\
         4 0 1 2 3 255 0 0\n3 0 1 4 0.5 0.5 0.5 1\n",
    )
    .unwrap();
    let g = io::read(&path).unwrap();
    assert_eq!(g.cloud.len(), 5);
    assert_eq!(g.cloud.positions[4], Vec3::new(0.5, 0.5, 1.25));
    assert_eq!(g.triangles, vec![[0, 1, 2], [0, 2, 3], [0, 1, 4]]);
    let mesh = random_mesh(9, 30);
    let (_d2, out) = temp("m.off");
    io::write_mesh(&out, &mesh).unwrap();
    assert_eq!(io::read_mesh(&out).unwrap(), mesh);
    // COFF: u8 colours kept.
    let mut coloured = Geometry::from_mesh(octahedron());
    for (name, k) in [("red", 1u8), ("green", 2), ("blue", 3)] {
        coloured.cloud.properties.push(Property {
            name: name.into(),
            values: PropertyValues::U8((0..6).map(|i| i * 40 + k).collect()),
        });
    }
    assert!(Format::Off.losses(&coloured).unwrap().is_empty());
    io::write_geometry(&out, &coloured, io::Encoding::Binary).unwrap();
    let back = io::read(&out).unwrap();
    assert!(std::fs::read_to_string(&out).unwrap().starts_with("COFF\n"));
    for name in ["red", "green", "blue"] {
        assert_eq!(back.cloud.property(name), coloured.cloud.property(name));
    }
    assert_eq!(
        back.cloud.property("alpha").unwrap().values,
        PropertyValues::U8(vec![255; 6])
    );
    for (text, needle) in [
        (&b"PLY\n"[..], "not OFF or COFF"),
        (
            b"OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 7\n",
            "refers to vertex 7",
        ),
        (b"OFF\n3 1 0\n0 0 0\n1 0 0\n", "ends in vertex 2"),
        (b"OFF\n99999999 0 0\n0 0 0\n", "cannot fit"),
        (b"OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n2 0 1\n", "at least 3"),
        (b"", "the file is empty"),
        (b"OFF\n3 1 0\n0 0 \xe6\n", "line 3: not UTF-8"),
    ] {
        std::fs::write(&path, text).unwrap();
        let e = io::read(&path).unwrap_err().to_string();
        assert!(e.contains("g.off") && e.contains(needle), "{e}");
    }
    // A comment in Latin-1 is no error.
    std::fs::write(
        &path,
        b"OFF # \xe9t\xe9\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n",
    )
    .unwrap();
    assert_eq!(io::read(&path).unwrap().triangles.len(), 1);
}

#[test]
fn glb_is_written_for_meshes_and_clouds() {
    let (_dir, path) = temp("o.glb");
    let mesh = Geometry::from_mesh(octahedron());
    io::write_geometry(&path, &mesh, io::Encoding::Binary).unwrap();
    let bytes = std::fs::read(&path).unwrap();
    assert_eq!(&bytes[..4], b"glTF");
    assert_eq!(
        u32::from_le_bytes(bytes[8..12].try_into().unwrap()) as usize,
        bytes.len()
    );
    let json_len = u32::from_le_bytes(bytes[12..16].try_into().unwrap()) as usize;
    let json: serde_json::Value = serde_json::from_slice(&bytes[20..20 + json_len]).unwrap();
    assert_eq!(json["meshes"][0]["primitives"][0]["mode"], 4);
    assert_eq!(json["accessors"][0]["count"], 6);
    io::write_cloud(&path, &sample_cloud(2, 10, Scalar::F32)).unwrap();
    let bytes = std::fs::read(&path).unwrap();
    let json_len = u32::from_le_bytes(bytes[12..16].try_into().unwrap()) as usize;
    let json: serde_json::Value = serde_json::from_slice(&bytes[20..20 + json_len]).unwrap();
    assert_eq!(json["meshes"][0]["primitives"][0]["mode"], 0);
    assert!(json["meshes"][0]["primitives"][0]["attributes"]["COLOR_0"].is_number());
    let e = io::read(&path).unwrap_err().to_string();
    assert!(e.contains("does not read"), "{e}");
}

#[test]
fn float32_positions_far_from_the_origin_are_warned_about() {
    let (_dir, path) = temp("utm.ply");
    let mut cloud = PointCloud::from_positions(
        (0..50)
            .map(|i| {
                let p = Vec3::new(
                    512_000.0 + i as f64 * 0.2,
                    4_100_000.0 + i as f64 * 0.1,
                    12.0,
                );
                p.map(|c| c as f32 as f64)
            })
            .collect(),
    );
    cloud.position_scalar = Scalar::F32;
    io::write_cloud(&path, &cloud).unwrap();
    let back = io::read_cloud(&path).unwrap();
    // Read as given: the f32 values, exactly, as f64.
    assert_eq!(back.positions, cloud.positions);
    assert_eq!(back.position_scalar, Scalar::F32);
    let w = io::coarse_f32_positions(&back).expect("a warning at UTM northings");
    // 4.1e6 lies in [2^21, 2^22): float32 spacing 2^(21-23) = 0.25.
    assert!(
        w.contains("resolves only 0.25 file units") && w.contains("float64"),
        "{w}"
    );
    // The same shape near the origin, or stored as f64, needs no warning.
    let mut near = cloud.clone();
    for p in &mut near.positions {
        *p -= Vec3::new(512_000.0, 4_100_000.0, 0.0);
    }
    assert_eq!(io::coarse_f32_positions(&near), None);
    let mut wide = cloud;
    wide.position_scalar = Scalar::F64;
    assert_eq!(io::coarse_f32_positions(&wide), None);
}
