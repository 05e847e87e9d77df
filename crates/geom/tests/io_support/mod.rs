//! Seeded sample data shared by the `io_*` tests.
// Each `io_*` test binary uses a subset of these helpers.
#![allow(dead_code)]

use ffdkit_geom::{PointCloud, Property, PropertyValues, Scalar, TriMesh, Vec3};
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
