//! PLY binary throughput for 1 M points with `x y z` float properties (the common scan layout):
//! decoding from memory (`ply::parse`), encoding to memory (`ply::encode`), and a read of a
//! temporary file (disk cache included). Target: ≥ 50 M points/s decoding on one core.
//! `decode_with_properties` adds float normals and uchar colours (the column-by-column path).
//!
//! Run: `cargo bench -p ffdkit-geom --bench ply`.

use std::path::Path;

use divan::Bencher;
use divan::counter::ItemsCount;
use ffdkit_geom::io::{PlyEncoding, ply};
use ffdkit_geom::{PointCloud, Property, PropertyValues, Scalar, Vec3};
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;

const POINTS: usize = 1_000_000;

fn main() {
    divan::main();
}

fn cloud() -> PointCloud {
    let mut rng = ChaCha8Rng::seed_from_u64(1);
    let positions = (0..POINTS)
        .map(|_| {
            Vec3::new(
                rng.random::<f32>() as f64,
                rng.random::<f32>() as f64,
                rng.random::<f32>() as f64,
            )
        })
        .collect();
    PointCloud {
        positions,
        properties: Vec::new(),
        position_scalar: Scalar::F32,
    }
}

fn encoded(encoding: PlyEncoding) -> Vec<u8> {
    encode_cloud(&cloud(), encoding)
}

fn encode_cloud(cloud: &PointCloud, encoding: PlyEncoding) -> Vec<u8> {
    let mut bytes = Vec::new();
    ply::encode(cloud, &[], encoding, &mut bytes).expect("writing to memory");
    bytes
}

#[divan::bench(args = [PlyEncoding::BinaryLittleEndian, PlyEncoding::BinaryBigEndian])]
fn decode(bencher: Bencher, encoding: PlyEncoding) {
    let bytes = encoded(encoding);
    bencher.counter(ItemsCount::new(POINTS)).bench(|| {
        ply::parse(divan::black_box(&bytes), Path::new("bench.ply")).expect("valid file")
    });
}

#[divan::bench]
fn decode_with_properties(bencher: Bencher) {
    let mut cloud = cloud();
    let column = |k: usize| {
        (0..POINTS)
            .map(|i| ((i * (k + 1)) % 1000) as f32 / 1000.0)
            .collect()
    };
    for (k, name) in ["nx", "ny", "nz"].into_iter().enumerate() {
        cloud.properties.push(Property {
            name: name.into(),
            values: PropertyValues::F32(column(k)),
        });
    }
    for (k, name) in ["red", "green", "blue"].into_iter().enumerate() {
        cloud.properties.push(Property {
            name: name.into(),
            values: PropertyValues::U8((0..POINTS).map(|i| (i * (k + 3)) as u8).collect()),
        });
    }
    let bytes = encode_cloud(&cloud, PlyEncoding::BinaryLittleEndian);
    bencher.counter(ItemsCount::new(POINTS)).bench(|| {
        ply::parse(divan::black_box(&bytes), Path::new("bench.ply")).expect("valid file")
    });
}

#[divan::bench]
fn encode(bencher: Bencher) {
    let cloud = cloud();
    let mut bytes = Vec::with_capacity(POINTS * 12 + 1000);
    bencher.counter(ItemsCount::new(POINTS)).bench_local(|| {
        bytes.clear();
        ply::encode(&cloud, &[], PlyEncoding::BinaryLittleEndian, &mut bytes)
            .expect("writing to memory");
    });
}

#[divan::bench]
fn read_file(bencher: Bencher) {
    let dir = tempfile::tempdir().expect("temporary directory");
    let path = dir.path().join("bench.ply");
    std::fs::write(&path, encoded(PlyEncoding::BinaryLittleEndian)).expect("writing the file");
    bencher
        .counter(ItemsCount::new(POINTS))
        .bench(|| ply::read(&path).expect("valid file"));
}
