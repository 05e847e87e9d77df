//! kd-tree throughput on 1 M uniform random points in a 10 m cube: building a [`KdTree3`] and
//! answering 1 M k = 8 nearest-neighbour queries (counted as items/s: points built, queries
//! answered). Reference: a 1.4 M-point immutable kiddo tree built in ~0.4 s on the development machine.
//!
//! Run: `cargo bench -p ffdkit-geom --bench knn`.

use divan::Bencher;
use divan::counter::ItemsCount;
use ffdkit_geom::Vec3;
use ffdkit_geom::knn::KdTree3;
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;

const POINTS: usize = 1_000_000;
const QUERIES: usize = 1_000_000;

fn main() {
    divan::main();
}

fn random_points(seed: u64, n: usize) -> Vec<Vec3> {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    (0..n)
        .map(|_| Vec3::new(rng.random(), rng.random(), rng.random()) * 10.0)
        .collect()
}

#[divan::bench(sample_count = 5, sample_size = 1)]
fn build(bencher: Bencher) {
    let points = random_points(1, POINTS);
    bencher
        .counter(ItemsCount::new(POINTS))
        .bench(|| KdTree3::new(divan::black_box(&points)));
}

#[divan::bench(sample_count = 5, sample_size = 1)]
fn knn8(bencher: Bencher) {
    let tree = KdTree3::new(&random_points(1, POINTS));
    let queries = random_points(2, QUERIES);
    bencher.counter(ItemsCount::new(QUERIES)).bench(|| {
        let mut checksum = 0usize;
        for q in &queries {
            checksum = checksum.wrapping_add(tree.knn(divan::black_box(q), 8)[7].0);
        }
        checksum
    });
}
