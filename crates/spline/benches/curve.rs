//! Curve evaluation throughput and a VDM-sized fairing solve.
//!
//! Run: `cargo bench -p ffdkit-spline --bench curve`.

use divan::Bencher;
use divan::counter::ItemsCount;
use ffdkit_spline::{Curve3, Fairing, KnotVector, SolvePath, Vector};

fn main() {
    divan::main();
}

const N_PARAMS: usize = 1_000_000;

/// A clamped cubic in R³ with 32 control points on a helix.
fn helix() -> Curve3 {
    let ctrl = (0..32)
        .map(|i| {
            let a = i as f64 * 0.4;
            Vector::<3>::new(a.cos(), a.sin(), 0.1 * a)
        })
        .collect();
    Curve3::clamped(3, ctrl).unwrap()
}

/// Parameters in a scrambled (golden-ratio) order, so span lookup is not trivially predicted.
fn params() -> Vec<f64> {
    let phi = 0.5 * (5f64.sqrt() - 1.0);
    (0..N_PARAMS).map(|i| (i as f64 * phi).fract()).collect()
}

/// `Curve::eval` at 1 M parameters (cubic, 3D); items/s is evaluations per second.
#[divan::bench(sample_count = 20)]
fn eval_cubic_3d(bencher: Bencher) {
    let (c, ts) = (helix(), params());
    bencher.counter(ItemsCount::new(N_PARAMS)).bench_local(|| {
        ts.iter().fold(Vector::<3>::zeros(), |acc, &t| {
            acc + c.eval(divan::black_box(t))
        })
    });
}

/// `Curve::derivs` (point, first and second derivative) at 1 M parameters.
#[divan::bench(sample_count = 20)]
fn derivs_cubic_3d(bencher: Bencher) {
    let (c, ts) = (helix(), params());
    bencher.counter(ItemsCount::new(N_PARAMS)).bench_local(|| {
        ts.iter().fold(Vector::<3>::zeros(), |acc, &t| {
            acc + c.derivs(divan::black_box(t))[2]
        })
    });
}

/// `Curve::project` of 100 000 points scattered around the helix (coarse sampling + Newton).
#[divan::bench(sample_count = 10)]
fn project_cubic_3d(bencher: Bencher) {
    let c = helix();
    let pts: Vec<Vector<3>> = params()
        .iter()
        .take(100_000)
        .enumerate()
        .map(|(i, &t)| c.eval(t) + Vector::<3>::new(0.05, -0.03, 0.02) * ((i % 7) as f64 - 3.0))
        .collect();
    bencher.counter(ItemsCount::new(pts.len())).bench_local(|| {
        pts.iter()
            .map(|p| c.project(divan::black_box(p)).t)
            .sum::<f64>()
    });
}

/// 16×16 cubic grid (the VDM default) with the thin-plate weights (1, 2, 1); Gram matrix
/// precomputed once, outside the timing.
fn fairing() -> Fairing {
    let k = KnotVector::clamped(3, 16).unwrap();
    Fairing::new(k.clone(), k, [1.0, 2.0, 1.0])
}

/// KKT path: 200 constraints, one per cell of a 20×10 grid (jittered), from a smooth warp.
#[divan::bench(sample_count = 10)]
fn fairing_kkt_16x16_200(bencher: Bencher) {
    let fair = fairing();
    let params: Vec<(f64, f64)> = (0..200)
        .map(|k| {
            let (i, j) = (k / 10, k % 10);
            let jitter = |s: usize| 0.3 + 0.4 * ((s * 7919 % 101) as f64 / 101.0);
            (
                (i as f64 + jitter(k)) / 20.0,
                (j as f64 + jitter(k + 57)) / 10.0,
            )
        })
        .collect();
    let targets: Vec<Vector<2>> = params
        .iter()
        .map(|&(u, v)| Vector::<2>::new(u + 0.05 * (3.0 * v).sin(), v + 0.05 * (2.0 * u).cos()))
        .collect();
    assert_eq!(fair.solve(&params, &targets).unwrap().path, SolvePath::Kkt);
    bencher.bench_local(|| fair.solve(divan::black_box(&params), &targets).unwrap());
}

/// Fallback path: 200 samples of a circle mapped onto a square (nearly dependent constraints,
/// as in a VDM silhouette match), solved by least squares plus fairing.
#[divan::bench(sample_count = 10)]
fn fairing_fallback_16x16_200(bencher: Bencher) {
    let fair = fairing();
    let (params, targets): (Vec<(f64, f64)>, Vec<Vector<2>>) = (0..200)
        .map(|i| {
            let a = i as f64 * std::f64::consts::TAU / 200.0;
            let (c, s) = (a.cos(), a.sin());
            let m = c.abs().max(s.abs());
            (
                (0.5 + 0.35 * c, 0.5 + 0.35 * s),
                Vector::<2>::new(0.5 + 0.35 * c / m, 0.5 + 0.35 * s / m),
            )
        })
        .unzip();
    let path = fair.solve(&params, &targets).unwrap().path;
    assert!(matches!(path, SolvePath::LeastSquares { .. }));
    bencher.bench_local(|| fair.solve(divan::black_box(&params), &targets).unwrap());
}
