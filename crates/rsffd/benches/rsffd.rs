//! RS-FFD benchmarks: `cargo bench -p ffdkit-rsffd --bench rsffd`.
//!
//! - `fit_30k`: [`RuledSurface::fit`] (L1 skeleton included) of a 30 k-point bent, twisted,
//!   noisy plank with holes, on one core. Target ≤ 0.5 s.
//! - `deform_1m`: [`DeformedModel::deform`] of 1 M embedded points with bent, stretched and
//!   twisted parameters, on one core; divan prints the throughput (items/s = points/s).
//!   Target ≥ 10 M points/s.
//! - `fit_1_4m`: the fit of the same plank with 1.4 M points, on every core. Target ≤ 1.5 s for
//!   `ffdkit fit` of 1.4 M points, whole process.
//! - `embed_1m` / `embed_exact_1m`: [`embed`] of 1 M points on one core, tabulated and certified
//!   (the default) against the exact search per point ([`embed_point`]): the ratio is the
//!   embedding's speed-up in `ffdkit deform`.
//! - `build_model`: [`DeformedModel::new`] alone (what each finite-difference column of the
//!   assembly pays before evaluating its few hundred correspondence points).

use divan::Bencher;
use divan::counter::ItemsCount;
use ffdkit_geom::Vec3;
use ffdkit_rsffd::deform::{DeformedModel, Params};
use ffdkit_rsffd::embed::{embed, embed_point};
use ffdkit_rsffd::fit::FitSettings;
use ffdkit_rsffd::ruled::RuledSurface;
use ffdkit_synth::{PlankDims, SampleOptions, sample_arc_plank};

fn main() {
    divan::main();
}

/// A 12 m × 0.5 m × 0.06 m plank bent by 0.6 m and twisted by 0.3 rad, outer face, with `density`
/// points/m² (6 m² of face), 2 mm noise and 6 holes.
fn plank(density: f64) -> Vec<Vec3> {
    let dims = PlankDims {
        length: 12.0,
        width: 0.5,
        thickness: 0.06,
    };
    let opts = SampleOptions {
        density,
        noise: 0.002,
        holes: 6,
        seed: 1,
        ..SampleOptions::default()
    };
    sample_arc_plank(dims, 0.6, 0.3, &opts)
        .expect("valid plank")
        .points
}

fn one_core<T: Send>(f: impl FnOnce() -> T + Send) -> T {
    rayon::ThreadPoolBuilder::new()
        .num_threads(1)
        .build()
        .expect("thread pool")
        .install(f)
}

#[divan::bench(sample_count = 10)]
fn fit_30k(bencher: Bencher) {
    let points = plank(5000.0);
    assert!(
        (28_000..=30_000).contains(&points.len()),
        "{}",
        points.len()
    );
    bencher.counter(ItemsCount::new(points.len())).bench(|| {
        one_core(|| {
            RuledSurface::fit(divan::black_box(&points), &FitSettings::default()).expect("fit")
        })
    });
}

#[divan::bench(sample_count = 10)]
fn deform_1m(bencher: Bencher) {
    let points = plank(1_000_000.0 / 6.0);
    let ruled = RuledSurface::fit(&points, &FitSettings::default()).expect("fit");
    let embedding = embed(&ruled, &points);
    let rest = ruled.rest_params();
    let params = Params {
        control_points: rest
            .control_points
            .iter()
            .enumerate()
            .map(|(i, p)| p + Vec3::new(0.002 * i as f64, 0.05 * (i % 2) as f64, -0.03 * i as f64))
            .collect(),
        twist: (0..rest.twist.len())
            .map(|i| 0.05 * i as f64 - 0.07)
            .collect(),
    };
    bencher.counter(ItemsCount::new(embedding.len())).bench(|| {
        one_core(|| {
            let model = DeformedModel::new(&ruled, &params).expect("valid params");
            model.deform(divan::black_box(&embedding))
        })
    });
}

#[divan::bench(sample_count = 5)]
fn fit_1_4m(bencher: Bencher) {
    let points = plank(1_400_000.0 / 6.0);
    bencher.counter(ItemsCount::new(points.len())).bench(|| {
        RuledSurface::fit(divan::black_box(&points), &FitSettings::default()).expect("fit")
    });
}

#[divan::bench(sample_count = 5)]
fn embed_1m(bencher: Bencher) {
    let points = plank(1_000_000.0 / 6.0);
    let ruled = RuledSurface::fit(&points, &FitSettings::default()).expect("fit");
    bencher
        .counter(ItemsCount::new(points.len()))
        .bench(|| one_core(|| embed(&ruled, divan::black_box(&points))));
}

#[divan::bench(sample_count = 3)]
fn embed_exact_1m(bencher: Bencher) {
    let points = plank(1_000_000.0 / 6.0);
    let ruled = RuledSurface::fit(&points, &FitSettings::default()).expect("fit");
    bencher.counter(ItemsCount::new(points.len())).bench(|| {
        divan::black_box(&points)
            .iter()
            .map(|x| embed_point(&ruled, x))
            .collect::<Vec<_>>()
    });
}

#[divan::bench]
fn build_model(bencher: Bencher) {
    let points = plank(2000.0);
    let ruled = RuledSurface::fit(&points, &FitSettings::default()).expect("fit");
    let mut params = ruled.rest_params();
    params.control_points[1].y += 0.05;
    params.twist[2] = 0.1;
    bencher.bench(|| {
        DeformedModel::new(&ruled, divan::black_box(&params))
            .expect("valid params")
            .length()
    });
}
