//! Curve evaluation throughput and a VDM-sized fairing solve.
//!
//! Run: `cargo bench -p ffdkit-spline --bench curve`.

use divan::Bencher;
use divan::counter::ItemsCount;
use ffdkit_spline::{Curve3, Fairing, KnotVector, Vector};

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

/// KKT fairing solve on a 16×16 cubic grid with 200 constraints mapping a circle onto a
/// rounded square (the VDM default size); the Gram matrix is precomputed once.
#[divan::bench(sample_count = 10)]
fn fairing_solve_16x16_200(bencher: Bencher) {
    let k = KnotVector::clamped(3, 16).unwrap();
    let fair = Fairing::new(k.clone(), k, [1.0, 2.0, 1.0]);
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
    bencher.bench_local(|| fair.solve(divan::black_box(&params), &targets).unwrap());
}
