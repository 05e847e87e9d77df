//! PLY reader and writer: round trips in every encoding, hand-encoded files as oracles, faces,
//! unknown elements, and malformed files.

mod io_support;

use std::path::Path;

use ffdkit_geom::io::{Geometry, PlyEncoding, ply};
use ffdkit_geom::{GeomError, PropertyValues, Scalar, Vec3};
use io_support::{random_mesh, sample_cloud};

const ENCODINGS: [PlyEncoding; 3] = [
    PlyEncoding::Ascii,
    PlyEncoding::BinaryLittleEndian,
    PlyEncoding::BinaryBigEndian,
];

fn encode(g: &Geometry, encoding: PlyEncoding) -> Vec<u8> {
    let mut bytes = Vec::new();
    ply::encode(&g.cloud, &g.triangles, encoding, &mut bytes).unwrap();
    bytes
}

fn parse(bytes: &[u8]) -> Result<Geometry, GeomError> {
    ply::parse(bytes, Path::new("test.ply"))
}

fn parse_err(bytes: &[u8]) -> String {
    parse(bytes)
        .expect_err("malformed file accepted")
        .to_string()
}

#[test]
fn clouds_round_trip_exactly_in_every_encoding() {
    for scalar in [Scalar::F32, Scalar::F64] {
        let g = Geometry::from_cloud(sample_cloud(7, 300, scalar));
        for encoding in ENCODINGS {
            let bytes = encode(&g, encoding);
            let back = parse(&bytes).unwrap();
            assert_eq!(back, g, "{encoding:?} {scalar:?}");
            assert_eq!(
                encode(&back, encoding),
                bytes,
                "second write differs ({encoding:?} {scalar:?})"
            );
        }
    }
}

#[test]
fn meshes_round_trip_with_vertex_properties() {
    let mesh = random_mesh(3, 40);
    let mut cloud = sample_cloud(4, 40, Scalar::F64);
    cloud.positions = mesh.vertices.clone();
    let g = Geometry {
        cloud,
        triangles: mesh.triangles,
        metadata: Default::default(),
    };
    for encoding in ENCODINGS {
        assert_eq!(parse(&encode(&g, encoding)).unwrap(), g, "{encoding:?}");
    }
}

#[test]
fn write_and_read_a_file() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("cloud.ply");
    let cloud = sample_cloud(9, 50, Scalar::F32);
    ply::write(&path, &cloud, &[], PlyEncoding::BinaryBigEndian).unwrap();
    assert_eq!(ply::read(&path).unwrap().cloud, cloud);
}

/// A big-endian file with mixed types, a quad, an unknown element with a list, and the face
/// element before the vertices, encoded by hand.
#[test]
fn hand_encoded_big_endian_file() {
    let mut bytes = b"ply\nformat binary_big_endian 1.0\ncomment made by hand\nobj_info none\n\
element face 2\nproperty uchar flags\nproperty list uint8 uint32 vertex_indices\n\
element camera 1\nproperty list ushort float32 params\nproperty double focal\n\
element vertex 4\nproperty double x\nproperty double y\nproperty double z\nproperty uchar red\nproperty int16 t\n\
end_header\n"
        .to_vec();
    // Faces: a quad and a triangle.
    bytes.push(9);
    bytes.push(4);
    for i in [0u32, 1, 2, 3] {
        bytes.extend(i.to_be_bytes());
    }
    bytes.push(0);
    bytes.push(3);
    for i in [3u32, 2, 1] {
        bytes.extend(i.to_be_bytes());
    }
    // Camera: two params and a focal length, all skipped.
    bytes.extend(2u16.to_be_bytes());
    bytes.extend(1.0f32.to_be_bytes());
    bytes.extend(2.0f32.to_be_bytes());
    bytes.extend(35.0f64.to_be_bytes());
    let points: [[f64; 3]; 4] = [
        [0.1, 0.2, 0.3],
        [-1.0, 2.5, 1e-300],
        [4.0, 5.0, 6.0],
        [7.0, 8.0, -9.75],
    ];
    for (i, p) in points.iter().enumerate() {
        for c in p {
            bytes.extend(c.to_be_bytes());
        }
        bytes.push(10 * i as u8);
        bytes.extend((-(i as i16)).to_be_bytes());
    }
    let g = parse(&bytes).unwrap();
    assert_eq!(
        g.cloud.positions,
        points.map(|p| Vec3::new(p[0], p[1], p[2])).to_vec()
    );
    assert_eq!(g.cloud.position_scalar, Scalar::F64);
    assert_eq!(g.triangles, vec![[0, 1, 2], [0, 2, 3], [3, 2, 1]]);
    assert_eq!(
        g.cloud.property("red").unwrap().values,
        PropertyValues::U8(vec![0, 10, 20, 30])
    );
    assert_eq!(
        g.cloud.property("t").unwrap().values,
        PropertyValues::I16(vec![0, -1, -2, -3])
    );
    assert_eq!(g.cloud.properties.len(), 2);
}

#[test]
fn ascii_file_with_faces_and_unknown_elements() {
    let text = "ply\r\nformat ascii 1.0\r\nelement vertex 4\r\nproperty float x\r\nproperty float y\r\nproperty float z\r\n\
property uchar red\r\nelement edge 1\r\nproperty int vertex1\r\nproperty int vertex2\r\nelement face 1\r\n\
property list uchar int vertex_index\r\nend_header\r\n0 0 0 255\r\n1 0 0 0\r\n1 1 0.5 7\r\n0 1 -2.5e-3 9\r\n0 1\r\n4 0 1 2 3\r\n";
    let g = parse(text.as_bytes()).unwrap();
    assert_eq!(g.cloud.positions[3], Vec3::new(0.0, 1.0, -2.5e-3f32 as f64));
    assert_eq!(g.cloud.position_scalar, Scalar::F32);
    assert_eq!(
        g.cloud.property("red").unwrap().values,
        PropertyValues::U8(vec![255, 0, 7, 9])
    );
    assert_eq!(g.triangles, vec![[0, 1, 2], [0, 2, 3]]);
}

fn header(format: &str, vertices: usize) -> String {
    format!(
        "ply\nformat {format} 1.0\nelement vertex {vertices}\nproperty float x\nproperty float y\nproperty float z\nend_header\n"
    )
}

#[test]
fn malformed_files_are_errors_naming_the_place() {
    let cloud = Geometry::from_cloud(sample_cloud(1, 10, Scalar::F32));
    let binary = encode(&cloud, PlyEncoding::BinaryLittleEndian);
    let header_len = binary
        .windows(11)
        .position(|w| w == b"end_header\n")
        .unwrap()
        + 11;

    let e = parse_err(&binary[..header_len - 5]);
    assert!(
        e.contains("test.ply") && e.contains("truncated PLY header"),
        "{e}"
    );
    let e = parse_err(&binary[..binary.len() - 3]);
    assert!(
        e.contains("truncated PLY body") && e.contains(&format!("byte {header_len}")),
        "{e}"
    );
    let mut longer = binary.clone();
    longer.extend([0, 0]);
    assert!(parse_err(&longer).contains("2 bytes after the last PLY element"));

    let e = parse_err(format!("{}0 0 0\n1 x 2\n", header("ascii", 2)).as_bytes());
    assert!(
        e.contains("line 9") && e.contains("'x' is not a valid float for property 'y'"),
        "{e}"
    );
    let e = parse_err(format!("{}0 0 0\n1 2\n", header("ascii", 2)).as_bytes());
    assert!(e.contains("ends inside element 'vertex' record 1"), "{e}");
    let e = parse_err(format!("{}0 0 0\n1 2 3\n", header("ascii", 1)).as_bytes());
    assert!(e.contains("line 9: data after the last PLY element"), "{e}");
    let e = parse_err(format!("{}0 0 0\n1 nan 3\n", header("ascii", 2)).as_bytes());
    assert!(e.contains("coordinate 1 is not finite"), "{e}");
    let e = parse_err(header("ascii", 0).as_bytes());
    assert!(e.contains("no points"), "{e}");
    let e = parse_err(header("binary_little_endian", 1 << 60).as_bytes());
    assert!(e.contains("truncated PLY body"), "{e}");
}

#[test]
fn bad_faces_are_errors() {
    let base = "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\nproperty float z\nelement face 1\nproperty list uchar int vertex_indices\nend_header\n0 0 0\n1 0 0\n0 1 0\n";
    let e = parse_err(format!("{base}3 0 1 3\n").as_bytes());
    assert!(e.contains("face 0: vertex index 3 is out of range"), "{e}");
    let e = parse_err(format!("{base}3 0 -1 2\n").as_bytes());
    assert!(e.contains("vertex index -1"), "{e}");
    let e = parse_err(format!("{base}2 0 1\n").as_bytes());
    assert!(e.contains("face 0 has 2 corners"), "{e}");
    let e = parse_err(base.replace("vertex_indices", "corners").as_bytes());
    assert!(e.contains("no 'vertex_indices' list"), "{e}");
    let e = parse_err(base.replace("property float y\n", "").as_bytes());
    assert!(e.contains("no 'y' property"), "{e}");
}

#[test]
fn refuses_unwritable_property_names() {
    let mut cloud = sample_cloud(2, 3, Scalar::F32);
    cloud.properties[0].name = "two words".into();
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("c.ply");
    let e = ply::write(&path, &cloud, &[], PlyEncoding::Ascii)
        .unwrap_err()
        .to_string();
    assert!(e.contains("'two words'"), "{e}");
    assert!(!path.exists());
}

/// Files written by plyfile (`scripts/ply_fixtures.py`), values recomputed from its formulas.
#[test]
fn reads_files_written_by_plyfile() {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/fixtures/ply");
    for name in ["ascii", "binary_little_endian", "binary_big_endian"] {
        let g = ply::read(&dir.join(format!("plyfile_{name}.ply"))).unwrap();
        let c = &g.cloud;
        assert_eq!(c.len(), 7, "{name}");
        for i in 0..7 {
            let want = Vec3::new(
                (i as f32 * 0.1f32) as f64,
                -(i as f64) / 3.0,
                ((i * i) as f32 / 1024.0) as f64,
            );
            assert_eq!(c.positions[i], want, "{name} vertex {i}");
        }
        assert_eq!(
            c.position_scalar,
            Scalar::F64,
            "mixed float/double positions widen to double"
        );
        assert_eq!(
            c.property("red").unwrap().values,
            PropertyValues::U8((0..7).map(|i| 30 * i).collect())
        );
        assert_eq!(
            c.property("nx").unwrap().values,
            PropertyValues::F32((0..7).map(|i| (i as f32 - 3.0) / 4.0).collect())
        );
        assert_eq!(
            c.property("intensity").unwrap().values,
            PropertyValues::U16((0..7).map(|i| 1000 * i + 7).collect())
        );
        assert_eq!(
            g.triangles,
            vec![
                [0, 1, 2],
                [0, 2, 3],
                [2, 3, 4],
                [4, 5, 6],
                [4, 6, 0],
                [4, 0, 1]
            ],
            "{name}"
        );
    }
}
