//! Malformed input never panics: every truncation and seeded random corruptions of files in
//! each format give an error (or, where the damage leaves a valid file, a valid result).

mod io_support;

use std::path::Path;

use ffdkit_geom::io::{self, Geometry, PlyEncoding, ply};
use ffdkit_geom::{PointCloud, Property, PropertyValues, Scalar};
use io_support::{octahedron, sample_cloud};
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;

/// Writes `bytes` to `name` in a fresh directory and reads it back through `io::read`.
fn read_bytes(name: &str, bytes: &[u8]) -> Result<Geometry, ffdkit_geom::GeomError> {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join(name);
    std::fs::write(&path, bytes).unwrap();
    io::read(&path)
}

/// The file `write` produces under `name`.
fn written(name: &str, write: impl FnOnce(&Path)) -> Vec<u8> {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join(name);
    write(&path);
    std::fs::read(&path).unwrap()
}

/// `count` copies of `bytes`, each with 1–4 random bytes replaced (seeded).
fn corruptions(bytes: &[u8], seed: u64, count: usize) -> Vec<Vec<u8>> {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    (0..count)
        .map(|_| {
            let mut b = bytes.to_vec();
            for _ in 0..rng.random_range(1..=4) {
                let i = rng.random_range(0..b.len());
                b[i] = rng.random();
            }
            b
        })
        .collect()
}

fn mesh_geometry() -> Geometry {
    let mut g = Geometry::from_mesh(octahedron());
    g.cloud.properties.push(Property {
        name: "red".into(),
        values: PropertyValues::U8(vec![1, 2, 3, 4, 5, 6]),
    });
    g
}

#[test]
fn ply_every_truncation_and_corruption() {
    let g = mesh_geometry();
    for encoding in [
        PlyEncoding::Ascii,
        PlyEncoding::BinaryLittleEndian,
        PlyEncoding::BinaryBigEndian,
    ] {
        let mut bytes = Vec::new();
        ply::encode(&g.cloud, &g.triangles, encoding, &mut bytes).unwrap();
        for end in 0..bytes.len() {
            let result = ply::parse(&bytes[..end], Path::new("t.ply"));
            // An ASCII prefix that stops just before the final line end is still complete.
            let complete = encoding == PlyEncoding::Ascii && end == bytes.len() - 1;
            assert_eq!(result.is_ok(), complete, "{encoding:?} cut at {end}");
        }
        for b in corruptions(&bytes, 1, 2000) {
            let _ = ply::parse(&b, Path::new("t.ply"));
        }
    }
}

#[test]
fn obj_and_stl_every_truncation_and_corruption() {
    let stl = written("m.stl", |p| io::write_mesh(p, &octahedron()).unwrap());
    for end in 0..stl.len() {
        assert!(
            read_bytes("m.stl", &stl[..end]).is_err(),
            "STL cut at {end}"
        );
    }
    for b in corruptions(&stl, 2, 300) {
        let _ = read_bytes("m.stl", &b);
    }
    let obj = written("m.obj", |p| io::write_mesh(p, &octahedron()).unwrap());
    for end in 0..obj.len() {
        let _ = read_bytes("m.obj", &obj[..end]);
    }
    for b in corruptions(&obj, 3, 300) {
        let _ = read_bytes("m.obj", &b);
    }
}

fn small_las_cloud() -> PointCloud {
    let c = sample_cloud(8, 40, Scalar::F64);
    let intensity = c.property("intensity").unwrap().clone();
    PointCloud {
        positions: c.positions,
        properties: vec![intensity],
        position_scalar: Scalar::F64,
    }
}

#[test]
fn las_and_laz_truncations_and_corruptions() {
    for name in ["c.las", "c.laz"] {
        let bytes = written(name, |p| io::write_cloud(p, &small_las_cloud()).unwrap());
        for end in (0..bytes.len()).step_by(7) {
            assert!(
                read_bytes(name, &bytes[..end]).is_err(),
                "{name} cut at {end}"
            );
        }
        for b in corruptions(&bytes, 4, 200) {
            let _ = read_bytes(name, &b);
        }
    }
}

#[test]
fn e57_truncations_and_corruptions() {
    let bytes = written("s.e57", |p| {
        io_support::write_e57(p);
    });
    for end in (0..bytes.len()).step_by(97) {
        assert!(
            read_bytes("s.e57", &bytes[..end]).is_err(),
            "E57 cut at {end}"
        );
    }
    for b in corruptions(&bytes, 5, 200) {
        let _ = read_bytes("s.e57", &b);
    }
}
