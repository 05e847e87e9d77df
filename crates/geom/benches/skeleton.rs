//! Skeletons of a 30 k-point curved plank (12 m × 0.5 m × 0.06 m, arc of sagitta 0.6 m, twisted
//! by 0.3 rad, outer face, 2 mm noise): the L1-medial skeleton and the slice skeleton of
//! `ffdkit-geom`. The skeleton is part of the `ffdkit fit` budget (≤ 0.5 s on one core for the
//! whole fit). `l1_medial_1_4m`: the same plank with 1.4 M points, on every core (the L1
//! skeleton's re-centring subset keeps it near the 30 k figure; `ffdkit fit` of 1.4 M points
//! ≤ 1.5 s whole process). Divan reports the time per run and, from the item counter, input
//! points/s.
//!
//! The cloud comes from the synthetic plank generator (`ffdkit-synth`, a dev-dependency).
//! Run: `cargo bench -p ffdkit-geom --bench skeleton`.

use divan::Bencher;
use divan::counter::ItemsCount;
use ffdkit_geom::Vec3;
use ffdkit_geom::skeleton::{L1Options, l1_medial_skeleton, slice_skeleton};
use ffdkit_synth::{PlankDims, SampleOptions, sample_arc_plank};

fn main() {
    divan::main();
}

/// 30 000 points: 2 500 points/m² on the 6 m² outer face.
fn plank() -> Vec<Vec3> {
    plank_with(2500.0)
}

/// The plank with `density` points/m² on its 6 m² outer face.
fn plank_with(density: f64) -> Vec<Vec3> {
    let dims = PlankDims {
        length: 12.0,
        width: 0.5,
        thickness: 0.06,
    };
    let opts = SampleOptions {
        density,
        noise: 0.002,
        seed: 1,
        ..Default::default()
    };
    sample_arc_plank(dims, 0.6, 0.3, &opts).unwrap().points
}

#[divan::bench(sample_count = 20)]
fn l1_medial(bencher: Bencher) {
    let points = plank();
    bencher
        .counter(ItemsCount::new(points.len()))
        .bench(|| l1_medial_skeleton(divan::black_box(&points), &L1Options::default()).unwrap());
}

#[divan::bench(sample_count = 50)]
fn slices_60(bencher: Bencher) {
    let points = plank();
    bencher
        .counter(ItemsCount::new(points.len()))
        .bench(|| slice_skeleton(divan::black_box(&points), 60).unwrap());
}

#[divan::bench(sample_count = 5)]
fn l1_medial_1_4m(bencher: Bencher) {
    let points = plank_with(1_400_000.0 / 6.0);
    bencher
        .counter(ItemsCount::new(points.len()))
        .bench(|| l1_medial_skeleton(divan::black_box(&points), &L1Options::default()).unwrap());
}
