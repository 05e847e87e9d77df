//! E57 writing: ffdkit's E57 reads back exactly, and an independent reader (pye57, over
//! libE57Format) reads the committed file ffdkit writes with the same points
//! (scripts/e57_fixtures.py made `fixtures/e57/pye57_read.json` from `ffdkit_written.e57`).

use std::path::{Path, PathBuf};

use ffdkit_geom::io::{self, Encoding, Format, Geometry};
use ffdkit_geom::{PointCloud, Property, PropertyValues, Scalar, Vec3};

fn fixture(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("tests/fixtures/e57")
        .join(name)
}

/// 30 points on a helix at a UTM-like offset, `u16` intensity and `u8` colour, closed forms.
fn helix() -> PointCloud {
    let n = 30;
    let prop = |name: &str, values| Property {
        name: name.into(),
        values,
    };
    PointCloud {
        positions: (0..n)
            .map(|i| {
                let t = i as f64 / 4.0;
                Vec3::new(512_000.0 + t.cos(), 4_100_000.0 + t.sin(), 0.1 * t)
            })
            .collect(),
        properties: vec![
            prop(
                "intensity",
                PropertyValues::U16((0..n).map(|i| 2000 * i as u16 + 7).collect()),
            ),
            prop(
                "red",
                PropertyValues::U8((0..n).map(|i| 8 * i as u8).collect()),
            ),
            prop(
                "green",
                PropertyValues::U8((0..n).map(|i| 255 - 8 * i as u8).collect()),
            ),
            prop("blue", PropertyValues::U8(vec![128; n])),
        ],
        position_scalar: Scalar::F64,
    }
}

#[test]
fn e57_round_trips_points_raw_intensity_and_colour() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("h.e57");
    let cloud = helix();
    io::write_cloud(&path, &cloud).unwrap();
    let back = io::read(&path).unwrap();
    assert_eq!(back.cloud.positions, cloud.positions);
    assert_eq!(back.metadata.e57_intensity_limits, Some([0.0, 65535.0]));
    for p in &cloud.properties {
        let q = back.cloud.property(&p.name).unwrap();
        for i in 0..cloud.len() {
            assert_eq!(q.values.get_f64(i), p.values.get_f64(i), "{} {i}", p.name);
        }
    }
    // Float intensity keeps its limits through E57 → E57.
    let mut g = back.clone();
    g.metadata.e57_intensity_limits = Some([-5.0, 70000.0]);
    let again = dir.path().join("again.e57");
    io::write_geometry(&again, &g, Encoding::Binary).unwrap();
    let back2 = io::read(&again).unwrap();
    assert_eq!(back2.metadata.e57_intensity_limits, Some([-5.0, 70000.0]));
    assert_eq!(back2.cloud, back.cloud);
    // E57 → LAS maps the raw float intensity from the limits to 16 bits, and says so.
    let las = dir.path().join("h.las");
    let losses = Format::Las.losses(&g).unwrap();
    assert!(
        losses.len() == 1 && losses[0].contains("[-5, 70000]"),
        "{losses:?}"
    );
    io::write_geometry(&las, &g, Encoding::Binary).unwrap();
    let l = io::read_cloud(&las).unwrap();
    for i in 0..g.cloud.len() {
        let raw = g.cloud.property("intensity").unwrap().values.get_f64(i);
        let expected = ((raw + 5.0) / 70005.0 * 65535.0).round();
        assert_eq!(
            l.property("intensity").unwrap().values.get_f64(i),
            expected,
            "{i}"
        );
    }
    // What E57 cannot hold is named.
    let mut extra = Geometry::from_cloud(cloud);
    extra.cloud.properties.push(Property {
        name: "nx".into(),
        values: PropertyValues::F32(vec![0.0; 30]),
    });
    let losses = Format::E57.losses(&extra).unwrap();
    assert!(
        losses.len() == 1 && losses[0].contains("'nx'"),
        "{losses:?}"
    );
}

#[test]
fn an_independent_reader_reads_what_ffdkit_writes() {
    let committed = fixture("ffdkit_written.e57");
    if std::env::var_os("FFDKIT_REGENERATE_FIXTURES").is_some() {
        io::write_cloud(&committed, &helix()).unwrap();
    }
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("h.e57");
    io::write_cloud(&path, &helix()).unwrap();
    // ffdkit writes the committed file byte for byte, so pye57's reading of it applies.
    assert_eq!(
        std::fs::read(&path).unwrap(),
        std::fs::read(&committed).unwrap()
    );
    let read: serde_json::Map<String, serde_json::Value> =
        serde_json::from_str(&std::fs::read_to_string(fixture("pye57_read.json")).unwrap())
            .unwrap();
    let column = |name: &str| -> Vec<f64> {
        read[name]
            .as_array()
            .unwrap()
            .iter()
            .map(|v| v.as_f64().unwrap())
            .collect()
    };
    let cloud = helix();
    for (axis, name) in ["cartesianX", "cartesianY", "cartesianZ"]
        .into_iter()
        .enumerate()
    {
        let c = column(name);
        assert_eq!(c.len(), cloud.len());
        for (i, v) in c.into_iter().enumerate() {
            assert_eq!(v, cloud.positions[i][axis], "{name}[{i}]");
        }
    }
    for (e57, ours) in [
        ("intensity", "intensity"),
        ("colorRed", "red"),
        ("colorGreen", "green"),
        ("colorBlue", "blue"),
    ] {
        let p = cloud.property(ours).unwrap();
        for (i, v) in column(e57).into_iter().enumerate() {
            assert_eq!(v, p.values.get_f64(i), "{e57}[{i}]");
        }
    }
    assert_eq!(column("intensityLimits"), vec![0.0, 65535.0]);
}
