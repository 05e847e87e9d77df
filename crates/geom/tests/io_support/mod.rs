//! Seeded sample data shared by the `io_*` tests.
// Each `io_*` test binary uses a subset of these helpers.
#![allow(dead_code)]

use std::path::Path;

use ffdkit_geom::{PointCloud, Property, PropertyValues, Scalar, TriMesh, Vec3};
use nalgebra::{UnitQuaternion, Vector3};
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;

/// `n` random points in [-50, 50)³ stored as `scalar` (values exactly representable in it),
/// with colours (`uchar`), normals (`float`), intensity (`ushort`) and one property of each
/// remaining type.
pub fn sample_cloud(seed: u64, n: usize, scalar: Scalar) -> PointCloud {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let positions = (0..n)
        .map(|_| {
            let p = Vec3::new(rng.random::<f64>(), rng.random(), rng.random()) * 100.0
                - Vec3::repeat(50.0);
            match scalar {
                Scalar::F32 => p.map(|c| c as f32 as f64),
                _ => p,
            }
        })
        .collect();
    let prop = |name: &str, values: PropertyValues| Property {
        name: name.into(),
        values,
    };
    let mut properties = Vec::new();
    for c in ["red", "green", "blue"] {
        properties.push(prop(
            c,
            PropertyValues::U8((0..n).map(|_| rng.random()).collect()),
        ));
    }
    for c in ["nx", "ny", "nz"] {
        properties.push(prop(
            c,
            PropertyValues::F32((0..n).map(|_| rng.random::<f32>() * 2.0 - 1.0).collect()),
        ));
    }
    properties.push(prop(
        "intensity",
        PropertyValues::U16((0..n).map(|_| rng.random()).collect()),
    ));
    properties.push(prop(
        "label",
        PropertyValues::I8((0..n).map(|_| rng.random()).collect()),
    ));
    properties.push(prop(
        "ring",
        PropertyValues::I16((0..n).map(|_| rng.random()).collect()),
    ));
    properties.push(prop(
        "id",
        PropertyValues::I32((0..n).map(|_| rng.random()).collect()),
    ));
    properties.push(prop(
        "frame",
        PropertyValues::U32((0..n).map(|_| rng.random()).collect()),
    ));
    properties.push(prop(
        "time",
        PropertyValues::F64((0..n).map(|_| rng.random::<f64>() * 1e9).collect()),
    ));
    PointCloud {
        positions,
        properties,
        position_scalar: scalar,
    }
}

/// A closed octahedron with vertices exactly representable in `f32`.
pub fn octahedron() -> TriMesh {
    let v = [
        [1.5, 0.0, 0.0],
        [-1.5, 0.0, 0.0],
        [0.0, 2.25, 0.0],
        [0.0, -2.25, 0.0],
        [0.0, 0.0, 0.125],
        [0.0, 0.0, -0.125],
    ];
    let t = [
        [0, 2, 4],
        [2, 1, 4],
        [1, 3, 4],
        [3, 0, 4],
        [2, 0, 5],
        [1, 2, 5],
        [3, 1, 5],
        [0, 3, 5],
    ];
    TriMesh::new(
        v.iter().map(|p| Vec3::new(p[0], p[1], p[2])).collect(),
        t.to_vec(),
    )
}

/// A mesh whose vertices need `f64` (random, seeded), with `n` vertices and fanned triangles.
pub fn random_mesh(seed: u64, n: usize) -> TriMesh {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let vertices = (0..n)
        .map(|_| Vec3::new(rng.random(), rng.random(), rng.random()) * 3.0)
        .collect();
    let triangles = (1..n as u32 - 1).map(|i| [0, i, i + 1]).collect();
    TriMesh::new(vertices, triangles)
}

/// Two scans written with the `e57` crate's writer: the second posed (90° about z, then
/// translated), with one invalid point; both with intensity and colour.
pub fn write_e57(path: &Path) -> Vec<(Vec3, f32, [u8; 3])> {
    use e57::{E57Writer, Quaternion, Record, RecordValue, Transform, Translation};
    let mut writer = E57Writer::from_file(path, "file-guid").unwrap();
    let prototype = vec![
        Record::CARTESIAN_X_F64,
        Record::CARTESIAN_Y_F64,
        Record::CARTESIAN_Z_F64,
        Record::CARTESIAN_INVALID_STATE,
        Record::INTENSITY_U16,
        Record::COLOR_RED_U8,
        Record::COLOR_GREEN_U8,
        Record::COLOR_BLUE_U8,
    ];
    let half = std::f64::consts::FRAC_PI_4;
    let pose = Transform {
        rotation: Quaternion {
            w: half.cos(),
            x: 0.0,
            y: 0.0,
            z: half.sin(),
        },
        translation: Translation {
            x: 10.0,
            y: 20.0,
            z: 30.0,
        },
    };
    let rotation = UnitQuaternion::from_axis_angle(&Vector3::z_axis(), 2.0 * half);
    let mut expected = Vec::new();
    for (scan, transform) in [None, Some(pose)].into_iter().enumerate() {
        let mut pc = writer
            .add_pointcloud(&format!("scan-{scan}"), prototype.clone())
            .unwrap();
        let posed = transform.is_some();
        pc.set_transform(transform);
        for i in 0..4 {
            let p = Vec3::new(i as f64, 1.0 + scan as f64, 0.5 * i as f64);
            let invalid = i == 2;
            let (intensity, colour) = (1000 * i as i64 + 1, [i as u8 * 10, 200, 255 - scan as u8]);
            pc.add_point(vec![
                RecordValue::Double(p.x),
                RecordValue::Double(p.y),
                RecordValue::Double(p.z),
                RecordValue::Integer(if invalid { 2 } else { 0 }),
                RecordValue::Integer(intensity),
                RecordValue::Integer(colour[0] as i64),
                RecordValue::Integer(colour[1] as i64),
                RecordValue::Integer(colour[2] as i64),
            ])
            .unwrap();
            if !invalid {
                let world = if posed {
                    rotation * p + Vec3::new(10.0, 20.0, 30.0)
                } else {
                    p
                };
                expected.push((world, intensity as f32, colour));
            }
        }
        pc.finalize().unwrap();
    }
    writer.finalize().unwrap();
    expected
}
