//! Readers that rescale or skip data say so in `Metadata::read_warnings`: E57 colour stored in
//! 16 bits (written here by the `e57` crate's own writer) is scaled to 8 bits with a warning,
//! 8-bit colour is read as stored, silently; skipped OBJ normals, texture coordinates and vertex
//! colours and OFF face colours are counted.

mod io_support;

use e57::{E57Writer, Record, RecordDataType, RecordName, RecordValue};
use ffdkit_geom::io;
use io_support::write_e57;

#[test]
fn sixteen_bit_e57_colour_is_scaled_with_a_warning() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("colour16.e57");
    let mut writer = E57Writer::from_file(&path, "colour16").unwrap();
    let u16_channel = |name| Record {
        name,
        data_type: RecordDataType::Integer { min: 0, max: 65535 },
    };
    let prototype = vec![
        Record::CARTESIAN_X_F64,
        Record::CARTESIAN_Y_F64,
        Record::CARTESIAN_Z_F64,
        u16_channel(RecordName::ColorRed),
        u16_channel(RecordName::ColorGreen),
        u16_channel(RecordName::ColorBlue),
    ];
    let mut pc = writer.add_pointcloud("scan", prototype).unwrap();
    let levels = [0i64, 257, 32896, 65535];
    for (i, &c) in levels.iter().enumerate() {
        pc.add_point(vec![
            RecordValue::Double(i as f64),
            RecordValue::Double(0.0),
            RecordValue::Double(1.0),
            RecordValue::Integer(c),
            RecordValue::Integer(65535 - c),
            RecordValue::Integer(c),
        ])
        .unwrap();
    }
    pc.finalize().unwrap();
    writer.finalize().unwrap();

    let g = io::read(&path).unwrap();
    assert_eq!(
        g.metadata.read_warnings.len(),
        1,
        "{:?}",
        g.metadata.read_warnings
    );
    assert!(
        g.metadata.read_warnings[0].contains("stored in [0, 65535]"),
        "{:?}",
        g.metadata.read_warnings
    );
    // The scaling itself: c / 65535 × 255, rounded (257 is one 8-bit step).
    let red = g.cloud.property("red").unwrap();
    let expected = [0.0, 1.0, 128.0, 255.0];
    for (i, e) in expected.iter().enumerate() {
        assert_eq!(red.values.get_f64(i), *e, "point {i}");
    }

    let plain = dir.path().join("colour8.e57");
    write_e57(&plain);
    assert!(io::read(&plain).unwrap().metadata.read_warnings.is_empty());
}

#[test]
fn obj_normals_texture_and_vertex_colours_skipped_are_reported() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("n.obj");
    std::fs::write(
        &path,
        "v 0 0 0 1 0 0\nv 1 0 0 0 1 0\nv 0 1 0 0 0 1\nvn 0 0 1\nvt 0 0\nvt 1 0\nf 1/1/1 2/2/1 3/1/1\n",
    )
    .unwrap();
    let g = io::read(&path).unwrap();
    assert_eq!(g.triangles, vec![[0, 1, 2]]);
    assert_eq!(
        g.metadata.read_warnings,
        vec![
            "OBJ 1 normals (vn), 2 texture coordinates (vt), 3 vertex colours (v x y z r g b) are \
             not read (positions and faces only); convert the file to PLY with a tool that keeps \
             them"
                .to_string()
        ]
    );
    // Positions and faces only (a homogeneous `w` is not a colour): silence.
    std::fs::write(&path, "v 0 0 0\nv 1 0 0 1\nv 0 1 0\nf 1 2 3\n").unwrap();
    assert!(io::read(&path).unwrap().metadata.read_warnings.is_empty());
}

#[test]
fn off_face_colours_skipped_are_reported() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("f.off");
    std::fs::write(
        &path,
        "OFF\n4 2 0\n0 0 0\n1 0 0\n0 1 0\n0 0 1\n3 0 1 2 255 0 0\n3 0 1 3\n",
    )
    .unwrap();
    let g = io::read(&path).unwrap();
    assert_eq!(g.triangles.len(), 2);
    assert_eq!(g.metadata.read_warnings.len(), 1);
    assert!(g.metadata.read_warnings[0].contains("OFF face colours (1 faces)"));
    std::fs::write(&path, "OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n").unwrap();
    assert!(io::read(&path).unwrap().metadata.read_warnings.is_empty());
}
