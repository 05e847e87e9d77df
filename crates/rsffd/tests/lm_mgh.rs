//! The Levenberg–Marquardt solver on MINPACK's test set: the 18 Moré–Garbow–Hillstrom
//! least-squares problems from the 53 starts of MINPACK's test driver, against the oracle in
//! `tests/data/mgh_oracle.json` (MINPACK lmder1's published results and the minima listed by
//! Moré, Garbow & Hillstrom 1981; made by `scripts/mgh_fixtures.py`).
//!
//! A start reaches a published minimum `f*` when its final `Σ f_i²` is within [`REL_TOL`] of it,
//! or below [`ZERO_SSQ`] when `f* = 0`. Every analytic Jacobian is first checked against
//! central differences.

use std::ops::ControlFlow;

use ffdkit_rsffd::lm::mgh::{MghProblem, MghStart, driver_starts};
use ffdkit_rsffd::lm::{
    ConvergenceTest, LeastSquaresProblem, LmOptions, LmReport, SparseJacobian, StopReason,
    central_difference_jacobian, minimize,
};
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use serde_json::Value;

/// Relative agreement with a published minimum: the tables give six significant digits (half a
/// unit of the last is 5·10⁻⁶ relative); the solver stops within ftol ≈ 1.5·10⁻⁸ of its minimum.
const REL_TOL: f64 = 1e-5;
/// `Σ f²` counted as a zero minimum: ten orders of magnitude below the smallest non-zero minimum
/// of the set (4.7·10⁻¹⁰, Watson n = 12), above MINPACK's largest zero result (4·10⁻²⁶).
const ZERO_SSQ: f64 = 1e-20;

/// One start of the oracle.
struct Oracle {
    start: MghStart,
    minpack_ssq: f64,
    minpack_nfev: usize,
    published: Option<Vec<f64>>,
}

fn oracle() -> Vec<Oracle> {
    let text = include_str!("data/mgh_oracle.json");
    let rows: Vec<Value> = serde_json::from_str(text).unwrap();
    let starts = driver_starts();
    assert_eq!(rows.len(), starts.len());
    rows.iter()
        .zip(starts)
        .map(|(row, start)| {
            let p = start.problem;
            let dims = [&row["problem"], &row["n"], &row["m"]].map(|v| v.as_u64().unwrap());
            assert_eq!(dims, [p.problem, p.n, p.m].map(|v| v as u64));
            assert_eq!(row["factor"].as_f64(), Some(start.factor));
            Oracle {
                start,
                minpack_ssq: row["minpack"]["ssq"].as_f64().unwrap(),
                minpack_nfev: row["minpack"]["nfev"].as_u64().unwrap() as usize,
                published: row["published"]
                    .as_array()
                    .map(|v| v.iter().map(|f| f.as_f64().unwrap()).collect()),
            }
        })
        .collect()
}

/// Whether `ssq` is the minimum `f*` (see the module docs).
fn matches(ssq: f64, minimum: f64) -> bool {
    if minimum == 0.0 {
        ssq <= ZERO_SSQ
    } else {
        (ssq - minimum).abs() <= REL_TOL * minimum
    }
}

fn run(start: &MghStart, options: &LmOptions) -> LmReport {
    let mut problem = start.problem;
    minimize(&mut problem, &start.x0(), options, |_| {
        ControlFlow::Continue(())
    })
    .unwrap()
}

#[test]
fn every_jacobian_matches_central_differences() {
    let mut rng = ChaCha8Rng::seed_from_u64(13);
    for start in driver_starts() {
        let mut problem = start.problem;
        let x0 = start.x0();
        let moved: Vec<f64> = x0
            .iter()
            .map(|v| v + 0.05 * v.abs().max(1.0) * rng.random_range(-1.0..1.0))
            .collect();
        for x in [x0, moved] {
            let numeric = central_difference_jacobian(&mut problem, &x, 1e-6);
            let mut jac = SparseJacobian::new(problem.m, problem.n);
            problem.jacobian(&x, &mut jac);
            let analytic = jac.to_dense();
            let err = (&analytic - &numeric).amax() / analytic.amax().max(1.0);
            assert!(err < 1e-6, "{problem:?} at {x:?}: Jacobian off by {err}");
        }
    }
}

#[test]
fn every_driver_start_reaches_a_published_minimum_in_fewer_evaluations_than_minpack() {
    let (mut reached, mut with_minimum) = (0, 0);
    let (mut nfev, mut minpack_nfev) = (0, 0);
    for case in oracle() {
        let start = case.start;
        let report = run(&start, &start.driver_options());
        let p = start.problem;
        let label = format!(
            "problem {} n {} m {} ×{}",
            p.problem, p.n, p.m, start.factor
        );
        let Some(minima) = &case.published else {
            // No published minimum: MINPACK's result is the oracle.
            assert!(
                matches(report.cost, case.minpack_ssq),
                "{label}: Σf² {} against MINPACK's {}",
                report.cost,
                case.minpack_ssq
            );
            continue;
        };
        with_minimum += 1;
        nfev += report.residual_evaluations();
        minpack_nfev += case.minpack_nfev;
        assert!(
            minima.iter().any(|&f| matches(report.cost, f)),
            "{label}: stopped ({:?}) at Σf² {} away from {minima:?}",
            report.stop_reason,
            report.cost
        );
        reached += 1;
    }
    assert_eq!((reached, with_minimum), (50, 50));
    assert!(
        nfev <= minpack_nfev,
        "{nfev} evaluations against MINPACK's {minpack_nfev}"
    );
}

/// Where Moré, Garbow & Hillstrom give the minimiser, the driver starts end there: Rosenbrock
/// at (1, 1), the helical valley at (1, 0, 0), Box 3-D at (1, 10, 1), (10, 1, −1) or on the line
/// x1 = x2, x3 = 0. Brown almost-linear's f = 1 is listed at (0, …, 0, n + 1), inside a set
/// that is flat to working precision (f_i = 0 for i < n and a product of n − 1 near-zero
/// factors): ends there must have those residuals (to 10⁻⁸, F being 1 to 10⁻¹⁶).
#[test]
fn driver_starts_end_at_the_published_minimisers() {
    let near = |x: &[f64], target: &[f64], tol: f64| {
        x.iter().zip(target).all(|(a, b)| (a - b).abs() <= tol)
    };
    let mut checked = 0;
    for start in driver_starts() {
        let report = run(&start, &start.driver_options());
        let (x, p) = (&report.x, start.problem);
        let ok = match p.problem {
            4 => near(x, &[1.0, 1.0], 1e-8),
            5 => near(x, &[1.0, 0.0, 0.0], 1e-8),
            12 => {
                near(x, &[1.0, 10.0, 1.0], 1e-6)
                    || near(x, &[10.0, 1.0, -1.0], 1e-6)
                    || ((x[0] - x[1]).abs() <= 1e-6 && x[2].abs() <= 1e-6)
            }
            16 if matches(report.cost, 1.0) => {
                let mut r = vec![0.0; p.m];
                let mut problem = p;
                problem.residuals(x, &mut r);
                let mut target = vec![0.0; p.m];
                target[p.m - 1] = -1.0;
                near(&r, &target, 1e-8)
            }
            _ => continue,
        };
        assert!(ok, "{p:?} ×{}: ended at {x:?}", start.factor);
        checked += 1;
    }
    assert_eq!(checked, 3 + 3 + 1 + 2);
}

/// `min over s of Σ_i (2 + 2i − e^(i s))²` by golden-section search on [0, 1]: Jennrich–Sampson's
/// value in the limit where one coordinate goes to −∞ (a second, derivative-free method).
fn jennrich_sampson_limit() -> f64 {
    let g = |s: f64| -> f64 {
        (1..=10)
            .map(|i| {
                let t = f64::from(i);
                (2.0 + 2.0 * t - (t * s).exp()).powi(2)
            })
            .sum()
    };
    let phi = (5f64.sqrt() - 1.0) / 2.0;
    let (mut lo, mut hi) = (0.0, 1.0);
    while hi - lo > 1e-12 {
        let (a, b) = (hi - phi * (hi - lo), lo + phi * (hi - lo));
        if g(a) < g(b) {
            hi = b;
        } else {
            lo = a;
        }
    }
    g(0.5 * (lo + hi))
}

/// The zero-residual test is absolute: Jennrich–Sampson from 10·x0 = (3, 4) starts at
/// `F ≈ 10³⁵`, where a test relative to `F(x0)` took `F = 2479` for zero. From there the solver
/// follows the valley where one exponential vanishes, to the limit `x1 → −∞`.
#[test]
fn zero_residual_test_is_not_relative_to_the_start() {
    let start = MghStart {
        problem: MghProblem {
            problem: 13,
            n: 2,
            m: 10,
        },
        factor: 10.0,
    };
    let report = run(&start, &LmOptions::default());
    assert!(
        report.initial_cost > 1e34,
        "F(x0) = {}",
        report.initial_cost
    );
    assert_ne!(
        report.stop_reason,
        StopReason::Converged {
            which: ConvergenceTest::ZeroResidual
        }
    );
    assert!(report.x[0].min(report.x[1]) < -100.0, "x = {:?}", report.x);
    let limit = jennrich_sampson_limit();
    assert!(
        (report.cost - limit).abs() <= 1e-8 * limit,
        "Σf² {} against the limit {limit}",
        report.cost
    );
}

/// A start whose residuals are finite but whose `Σ f²` overflows is solved, not refused:
/// Rosenbrock from (−10⁸⁰, 1), where `f1 = −10¹⁶¹`.
#[test]
fn start_with_overflowing_cost_is_solved() {
    let mut problem = MghProblem {
        problem: 4,
        n: 2,
        m: 2,
    };
    let report = minimize(&mut problem, &[-1e80, 1.0], &LmOptions::default(), |_| {
        ControlFlow::Continue(())
    })
    .unwrap();
    assert_eq!(report.initial_cost, f64::INFINITY);
    assert!(report.cost <= ZERO_SSQ, "Σf² {}", report.cost);
    assert!((report.x[0] - 1.0).abs() < 1e-9 && (report.x[1] - 1.0).abs() < 1e-9);
}

/// The same residuals, with the Jacobian by central differences.
struct Numeric(MghProblem);

impl LeastSquaresProblem for Numeric {
    fn num_params(&self) -> usize {
        self.0.n
    }
    fn num_residuals(&self) -> usize {
        self.0.m
    }
    fn residuals(&mut self, x: &[f64], r: &mut [f64]) {
        self.0.residuals(x, r);
    }
    fn jacobian(&mut self, x: &[f64], jac: &mut SparseJacobian) {
        let dense = central_difference_jacobian(&mut self.0, x, 1e-6);
        *jac = SparseJacobian::from_dense(&dense);
    }
}

#[test]
fn bard_minimum_with_finite_difference_jacobian() {
    let bard = MghProblem {
        problem: 8,
        n: 3,
        m: 15,
    };
    let mut numeric = Numeric(bard);
    let report = minimize(
        &mut numeric,
        &bard.standard_start(),
        &LmOptions::default(),
        |_| ControlFlow::Continue(()),
    )
    .unwrap();
    assert!(matches(report.cost, 8.21487e-3), "Σf² {}", report.cost);
}

/// Extended Rosenbrock, n = 400 [Moré et al. 1981, problem 21]:
/// f_{2i−1} = 10(x_{2i} − x_{2i−1}²), f_{2i} = 1 − x_{2i−1}; each row touches one or two of the
/// 400 parameters, as the assembly's rows do, and the solver takes its normal-equation path.
struct ExtendedRosenbrock {
    n: usize,
}

impl LeastSquaresProblem for ExtendedRosenbrock {
    fn num_params(&self) -> usize {
        self.n
    }
    fn num_residuals(&self) -> usize {
        self.n
    }
    fn residuals(&mut self, x: &[f64], r: &mut [f64]) {
        for i in (0..self.n).step_by(2) {
            r[i] = 10.0 * (x[i + 1] - x[i] * x[i]);
            r[i + 1] = 1.0 - x[i];
        }
    }
    fn jacobian(&mut self, x: &[f64], jac: &mut SparseJacobian) {
        for i in (0..self.n).step_by(2) {
            jac.push(i, i, -20.0 * x[i]);
            jac.push(i, i + 1, 10.0);
            jac.push(i + 1, i, -1.0);
        }
    }
}

#[test]
fn extended_rosenbrock_with_400_sparse_parameters() {
    let mut p = ExtendedRosenbrock { n: 400 };
    let x0: Vec<f64> = (0..400)
        .map(|i| if i % 2 == 0 { -1.2 } else { 1.0 })
        .collect();
    let numeric = central_difference_jacobian(&mut p, &x0, 1e-6);
    let mut jac = SparseJacobian::new(400, 400);
    p.jacobian(&x0, &mut jac);
    assert_eq!(jac.num_entries(), 600);
    assert!((jac.to_dense() - numeric).amax() < 1e-6);
    let report = minimize(&mut p, &x0, &LmOptions::default(), |_| {
        ControlFlow::Continue(())
    })
    .unwrap();
    assert!(matches!(report.stop_reason, StopReason::Converged { .. }));
    assert!(report.cost <= ZERO_SSQ, "Σf² {}", report.cost);
    assert!(report.x.iter().all(|v| (v - 1.0).abs() < 1e-9));
}
