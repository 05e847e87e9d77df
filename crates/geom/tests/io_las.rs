//! LAS/LAZ without loss, on fixtures written by laspy + lazrs (scripts/las_fixtures.py): every
//! field of point formats 0–10 and the extra bytes read as laspy reads them; LAS → LAS, LAZ →
//! LAZ and LAS → LAZ reproduce every point record and the header's records bit for bit.

use std::path::{Path, PathBuf};

use ffdkit_geom::io::{self, Encoding, Format};
use ffdkit_geom::{PointCloud, Property, PropertyValues, Scalar, Vec3};

fn fixture(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("tests/fixtures/las")
        .join(name)
}

/// The fixture's point records (decompressed) and header, as the `las` crate reads them.
fn records(path: &Path) -> (Vec<u8>, las::Header) {
    let mut reader = las::Reader::from_path(path).unwrap();
    let header = reader.header().clone();
    (reader.read_all().unwrap().raw_bytes().to_vec(), header)
}

/// The header's VLRs and EVLRs other than LASzip's (which depends on compression).
fn user_records(h: &las::Header) -> Vec<las::Vlr> {
    h.all_vlrs()
        .filter(|v| !las::laz::is_laszip_vlr(v))
        .cloned()
        .collect()
}

fn laz_formats() -> [u8; 7] {
    [0, 1, 2, 3, 6, 7, 8]
}

#[test]
fn every_field_of_formats_0_to_10_reads_as_laspy_reads_it() {
    for k in 0..=10 {
        let path = fixture(&format!("pf{k}.las"));
        let expected: serde_json::Map<String, serde_json::Value> = serde_json::from_str(
            &std::fs::read_to_string(fixture(&format!("pf{k}.json"))).unwrap(),
        )
        .unwrap();
        let floats = |name: &str| -> Vec<f64> {
            expected[name]
                .as_array()
                .unwrap()
                .iter()
                .map(|v| v.as_f64().unwrap())
                .collect()
        };
        let (scales, offsets) = (floats("scales"), floats("offsets"));
        let cloud = io::read_cloud(&path).unwrap();
        assert_eq!(cloud.len(), 20, "pf{k}");
        for (axis, name) in ["X", "Y", "Z"].into_iter().enumerate() {
            for (i, n) in floats(name).into_iter().enumerate() {
                assert_eq!(
                    cloud.positions[i][axis],
                    scales[axis] * n + offsets[axis],
                    "pf{k} {name}[{i}]"
                );
            }
        }
        let mut checked = 0;
        for (name, values) in &expected {
            if ["X", "Y", "Z", "scales", "offsets"].contains(&name.as_str()) {
                continue;
            }
            let p = cloud
                .property(name)
                .unwrap_or_else(|| panic!("pf{k}: no property {name}"));
            for (i, v) in values.as_array().unwrap().iter().enumerate() {
                assert_eq!(
                    p.values.get_f64(i),
                    v.as_f64().unwrap(),
                    "pf{k} {name}[{i}]"
                );
            }
            checked += 1;
        }
        // Every property ffdkit reads is one laspy reads.
        assert_eq!(checked, cloud.properties.len(), "pf{k}");
        assert!(checked >= 15, "pf{k}: {checked}");
    }
}

/// Converts `from` to `to` through ffdkit and asserts the records and header survive.
fn assert_lossless(from: &Path, to: &Path) {
    let geometry = io::read(from).unwrap();
    let format = Format::from_path(to).unwrap();
    assert!(
        format.losses(&geometry).unwrap().is_empty(),
        "{}",
        from.display()
    );
    io::write_geometry(to, &geometry, Encoding::Binary).unwrap();
    let (a, ha) = records(from);
    let (b, hb) = records(to);
    let what = format!("{} -> {}", from.display(), to.display());
    assert_eq!(a, b, "point records, {what}");
    assert_eq!(
        hb.point_format().is_compressed,
        format == Format::Laz,
        "{what}"
    );
    let mut fa = *ha.point_format();
    fa.is_compressed = hb.point_format().is_compressed;
    assert_eq!(&fa, hb.point_format(), "{what}");
    assert_eq!(ha.version(), hb.version(), "{what}");
    assert_eq!(ha.transforms(), hb.transforms(), "{what}");
    assert_eq!(ha.system_identifier(), hb.system_identifier(), "{what}");
    assert_eq!(ha.generating_software(), hb.generating_software(), "{what}");
    assert_eq!(ha.date(), hb.date(), "{what}");
    assert_eq!(ha.guid(), hb.guid(), "{what}");
    assert_eq!(ha.gps_time_type(), hb.gps_time_type(), "{what}");
    assert_eq!(ha.file_source_id(), hb.file_source_id(), "{what}");
    // Bounds are recomputed (laspy rounds them slightly differently): equal to within the scale.
    let (ba, bb, t) = (ha.bounds(), hb.bounds(), hb.transforms());
    for (a, b, s) in [
        (ba.min.x, bb.min.x, t.x.scale),
        (ba.max.y, bb.max.y, t.y.scale),
        (ba.min.z, bb.min.z, t.z.scale),
    ] {
        assert!((a - b).abs() <= s, "{what}: bounds {a} {b}");
    }
    assert_eq!(user_records(&ha), user_records(&hb), "{what}");
    assert!(hb.has_crs_vlrs(), "{what}");
    // ffdkit reads its own output as it read the source.
    let back = io::read(to).unwrap();
    assert_eq!(back.cloud, geometry.cloud, "{what}");
}

#[test]
fn las_to_las_laz_to_laz_las_to_laz_are_bit_exact() {
    let dir = tempfile::tempdir().unwrap();
    for k in 0..=10u8 {
        let las = fixture(&format!("pf{k}.las"));
        assert_lossless(&las, &dir.path().join(format!("a{k}.las")));
        if laz_formats().contains(&k) {
            let laz = fixture(&format!("pf{k}.laz"));
            assert_lossless(&laz, &dir.path().join(format!("b{k}.laz")));
            assert_lossless(&las, &dir.path().join(format!("c{k}.laz")));
            assert_lossless(&laz, &dir.path().join(format!("d{k}.las")));
        }
    }
}

#[test]
fn crs_and_evlr_survive() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("o.laz");
    let g = io::read(&fixture("pf7.las")).unwrap();
    io::write_geometry(&out, &g, Encoding::Binary).unwrap();
    let (_, h) = records(&out);
    let wkt = h.vlrs().iter().find(|v| v.is_wkt_crs()).expect("WKT kept");
    assert!(String::from_utf8_lossy(&wkt.data).contains("UTM zone 32N"));
    assert!(h.has_wkt_crs());
    assert_eq!(h.evlrs().len(), 1);
    assert_eq!(h.evlrs()[0].data, b"large record payload".repeat(3));
    assert_eq!(
        h.date().map(|d| d.to_string()).as_deref(),
        Some("2024-03-17")
    );
    assert_eq!(h.system_identifier(), "ffdkit fixture (laspy)");
    let (_, h2) = records(&fixture("pf2.las"));
    assert!(h2.vlrs().iter().any(|v| v.is_geotiff_crs()));
}

#[test]
fn extra_properties_become_extra_bytes() {
    let dir = tempfile::tempdir().unwrap();
    let n = 50;
    let positions: Vec<Vec3> = (0..n)
        .map(|i| Vec3::new(512_000.0 + i as f64 * 0.25, 4_100_000.0 - i as f64, 3.5))
        .collect();
    let prop = |name: &str, values| Property {
        name: name.into(),
        values,
    };
    let cloud = PointCloud {
        positions,
        properties: vec![
            prop(
                "intensity",
                PropertyValues::U16((0..n).map(|i| i as u16 * 1000).collect()),
            ),
            prop(
                "confidence",
                PropertyValues::F32((0..n).map(|i| i as f32 / 7.0).collect()),
            ),
            prop(
                "label",
                PropertyValues::I16((0..n).map(|i| i as i16 - 25).collect()),
            ),
            prop(
                "nx",
                PropertyValues::F64((0..n).map(|i| (i as f64).sin()).collect()),
            ),
            prop(
                "segment",
                PropertyValues::U32((0..n).map(|i| i as u32 * 99_999).collect()),
            ),
            prop(
                "flag",
                PropertyValues::I8((0..n).map(|i| i as i8 - 9).collect()),
            ),
        ],
        position_scalar: Scalar::F64,
    };
    for name in ["e.las", "e.laz"] {
        let path = dir.path().join(name);
        let g = io::Geometry::from_cloud(cloud.clone());
        assert!(
            Format::from_path(&path)
                .unwrap()
                .losses(&g)
                .unwrap()
                .is_empty()
        );
        io::write_cloud(&path, &cloud).unwrap();
        let back = io::read_cloud(&path).unwrap();
        for p in &cloud.properties {
            assert_eq!(back.property(&p.name), Some(p), "{name}: {}", p.name);
        }
        assert_eq!(
            back.property("return_number").unwrap().values,
            PropertyValues::U8(vec![0; n])
        );
        let (_, h) = records(&path);
        assert_eq!(h.point_format().extra_bytes, 4 + 2 + 8 + 4 + 1, "{name}");
        // Positions on a 0.25 m / 1 m grid are exact at the chosen power-of-ten scale.
        assert_eq!(back.positions, cloud.positions, "{name}");
    }
}

#[test]
fn what_cannot_be_kept_is_reported() {
    let mut g = io::read(&fixture("pf3.las")).unwrap();
    let long = "a_property_name_longer_than_thirty_two_bytes";
    g.cloud.properties.push(Property {
        name: long.into(),
        values: PropertyValues::U8(vec![1; g.cloud.len()]),
    });
    g.cloud.positions[0].x += 1.0e7;
    let Some(PropertyValues::U8(returns)) = g
        .cloud
        .properties
        .iter_mut()
        .find(|p| p.name == "return_number")
        .map(|p| &mut p.values)
    else {
        panic!("pf3 has return numbers")
    };
    returns[3] = 7;
    let losses = Format::Las.losses(&g).unwrap();
    assert_eq!(losses.len(), 3, "{losses:?}");
    assert!(losses[0].contains(long), "{losses:?}");
    assert!(losses[1].contains("LAS 1.4"), "{losses:?}");
    assert!(losses[2].contains("scale/offset"), "{losses:?}");
    // The write still succeeds, with new transforms that hold the moved point.
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("moved.las");
    io::write_geometry(&out, &g, Encoding::Binary).unwrap();
    let back = io::read_cloud(&out).unwrap();
    assert!((back.positions[0].x - g.cloud.positions[0].x).abs() <= 0.5);
    assert!(back.property(long).is_none());
    assert_eq!(
        back.property("return_number").unwrap().values.get_f64(3),
        7.0
    );
    assert_eq!(records(&out).1.version(), las::Version::new(1, 4));
    assert!(back.property("temperature").is_some());
}

#[test]
fn values_that_do_not_fit_the_point_format_are_errors() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("bad.las");
    let cloud = PointCloud {
        positions: vec![Vec3::zeros(); 2],
        properties: vec![Property {
            name: "user_data".into(),
            values: PropertyValues::F32(vec![1.0, 2.5]),
        }],
        position_scalar: Scalar::F64,
    };
    let e = io::write_cloud(&out, &cloud).unwrap_err().to_string();
    assert!(
        e.contains("user_data 2.5 of point 1") && e.contains("bad.las"),
        "{e}"
    );
    assert!(!out.exists());
}

#[test]
fn the_metadata_alone_is_the_header_a_full_read_gives() {
    for name in ["pf2.las", "pf7.las"] {
        let path = fixture(name);
        let full = io::read(&path).unwrap().metadata;
        let alone = io::read_metadata(&path).unwrap();
        assert!(alone.las.is_some(), "{name}");
        assert_eq!(alone.las, full.las, "{name}");
    }
    // Other formats keep nothing a writer of another file needs; an unknown extension is an
    // error naming the file.
    let ply = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/fixtures/ply");
    let any_ply = std::fs::read_dir(&ply)
        .unwrap()
        .filter_map(|e| e.ok().map(|e| e.path()))
        .find(|p| p.extension().is_some_and(|e| e == "ply"))
        .unwrap();
    assert_eq!(
        io::read_metadata(&any_ply).unwrap(),
        io::Metadata::default()
    );
    let e = io::read_metadata(Path::new("cloud.xyz"))
        .unwrap_err()
        .to_string();
    assert!(e.contains("cloud.xyz"), "{e}");
    for f in [
        Format::Ply,
        Format::Obj,
        Format::Off,
        Format::Glb,
        Format::Stl,
        Format::E57,
        Format::Las,
        Format::Laz,
    ] {
        let named = format!("x.{}", f.extension());
        assert_eq!(Format::from_path(Path::new(&named)).unwrap(), f);
    }
}

#[test]
fn the_coordinate_system_is_kept_when_the_point_format_is_not() {
    // Bare positions (none of point format 7's fields) written with pf7's header: a fresh
    // point format, the header's WKT and EVLR kept.
    let dir = tempfile::tempdir().unwrap();
    let metadata = io::read(&fixture("pf7.las")).unwrap().metadata;
    let cloud = PointCloud::from_positions(vec![
        Vec3::new(500_000.0, 4_100_000.0, 50.0),
        Vec3::new(500_001.5, 4_100_002.0, 51.0),
    ]);
    for name in ["bare.las", "bare.laz"] {
        let out = dir.path().join(name);
        let g = io::Geometry {
            cloud: cloud.clone(),
            triangles: Vec::new(),
            metadata: metadata.clone(),
        };
        io::write_geometry(&out, &g, Encoding::Binary).unwrap();
        let (_, h) = records(&out);
        assert_ne!(h.point_format().to_u8().unwrap(), 7, "{name}");
        let wkt = h.vlrs().iter().find(|v| v.is_wkt_crs()).expect("WKT kept");
        assert!(String::from_utf8_lossy(&wkt.data).contains("UTM zone 32N"));
        assert_eq!(h.evlrs().len(), 1, "{name}");
        let back = io::read_cloud(&out).unwrap();
        for (a, b) in back.positions.iter().zip(&cloud.positions) {
            assert!((a - b).norm() < 1e-3, "{name}: {a} vs {b}");
        }
    }
}
