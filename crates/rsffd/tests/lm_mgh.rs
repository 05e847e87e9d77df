//! The Levenberg–Marquardt solver on the Moré–Garbow–Hillstrom test problems
//! [Moré, Garbow & Hillstrom 1981, "Testing unconstrained optimization software", ACM TOMS 7(1)],
//! from their standard starting points, against the published minima `f* = Σ f_i(x*)²`.
//!
//! Where the paper lists `f*` to six digits we assert agreement within one unit of its last
//! digit; where `f* = 0` we assert `f ≤ xtol² f(x0)`; where it lists `x*`
//! we assert that too. Every analytic Jacobian is first checked against central differences.

use std::ops::ControlFlow;

use approx::assert_relative_eq;
use ffdkit_rsffd::lm::{
    LeastSquaresProblem, LmOptions, LmReport, SparseJacobian, StopReason,
    central_difference_jacobian, minimize,
};

/// A small MGH problem: residuals and the dense row-major `m × n` Jacobian in closed form.
struct Mgh {
    n: usize,
    m: usize,
    f: fn(&[f64], &mut [f64]),
    jac: fn(&[f64], &mut [f64]),
}

impl LeastSquaresProblem for Mgh {
    fn num_params(&self) -> usize {
        self.n
    }
    fn num_residuals(&self) -> usize {
        self.m
    }
    fn residuals(&mut self, x: &[f64], r: &mut [f64]) {
        (self.f)(x, r);
    }
    fn jacobian(&mut self, x: &[f64], jac: &mut SparseJacobian) {
        let mut dense = vec![0.0; self.m * self.n];
        (self.jac)(x, &mut dense);
        for i in 0..self.m {
            for k in 0..self.n {
                jac.push(i, k, dense[i * self.n + k]);
            }
        }
    }
}

/// The same residuals, with the Jacobian by central differences.
struct Numeric(Mgh);

impl LeastSquaresProblem for Numeric {
    fn num_params(&self) -> usize {
        self.0.n
    }
    fn num_residuals(&self) -> usize {
        self.0.m
    }
    fn residuals(&mut self, x: &[f64], r: &mut [f64]) {
        (self.0.f)(x, r);
    }
    fn jacobian(&mut self, x: &[f64], jac: &mut SparseJacobian) {
        let dense = central_difference_jacobian(&mut self.0, x, 1e-6);
        *jac = SparseJacobian::from_dense(&dense);
    }
}

/// Checks the analytic Jacobian against central differences at `x`, relative to the largest
/// entry (the difference step's truncation error is `O(h²)`).
fn check_jacobian(problem: &mut Mgh, x: &[f64], tol: f64) {
    let numeric = central_difference_jacobian(problem, x, 1e-6);
    let mut jac = SparseJacobian::new(problem.m, problem.n);
    problem.jacobian(x, &mut jac);
    let analytic = jac.to_dense();
    let scale = analytic.amax().max(1.0);
    let err = (&analytic - &numeric).amax() / scale;
    assert!(
        err < tol,
        "Jacobian differs from central differences by {err} at {x:?}"
    );
}

fn solve(problem: &mut dyn LeastSquaresProblem, x0: &[f64]) -> LmReport {
    let report = minimize(problem, x0, &LmOptions::default(), |_| {
        ControlFlow::Continue(())
    })
    .unwrap();
    assert!(
        matches!(report.stop_reason, StopReason::Converged { .. }),
        "stopped with {:?} after {} iterations, cost {}",
        report.stop_reason,
        report.iterations,
        report.cost
    );
    report
}

/// `|f − published| < unit`, `unit` the place value of the published figure's last digit.
fn assert_published(f: f64, published: f64, unit: f64) {
    assert!(
        (f - published).abs() < unit,
        "f = {f}, published {published}"
    );
}

/// `f ≤ tol² f(x0)` with the default `tol = xtol ≈ 1.5·10⁻⁸`: `‖r‖` fell by that factor, as far
/// as the default stopping tests take a zero-residual problem.
fn assert_zero(rep: &LmReport) {
    let tol = LmOptions::default().xtol;
    let bound = tol * tol * rep.initial_cost;
    assert!(rep.cost <= bound, "cost {} above {bound}", rep.cost);
}

fn prepare(mut problem: Mgh, points: &[&[f64]]) -> Mgh {
    for x in points {
        check_jacobian(&mut problem, x, 1e-6);
    }
    problem
}

// ---------------------------------------------------------------------------------------------
// Problem definitions, numbered as in MGH 1981.

/// (1) Rosenbrock: f1 = 10(x2 − x1²), f2 = 1 − x1.
fn rosenbrock() -> Mgh {
    Mgh {
        n: 2,
        m: 2,
        f: |x, r| {
            r[0] = 10.0 * (x[1] - x[0] * x[0]);
            r[1] = 1.0 - x[0];
        },
        jac: |x, j| j.copy_from_slice(&[-20.0 * x[0], 10.0, -1.0, 0.0]),
    }
}

/// (2) Freudenstein–Roth: f1 = −13 + x1 + ((5 − x2)x2 − 2)x2, f2 = −29 + x1 + ((x2 + 1)x2 − 14)x2.
fn freudenstein_roth() -> Mgh {
    Mgh {
        n: 2,
        m: 2,
        f: |x, r| {
            r[0] = -13.0 + x[0] + ((5.0 - x[1]) * x[1] - 2.0) * x[1];
            r[1] = -29.0 + x[0] + ((x[1] + 1.0) * x[1] - 14.0) * x[1];
        },
        jac: |x, j| {
            let y = x[1];
            j.copy_from_slice(&[
                1.0,
                y * (10.0 - 3.0 * y) - 2.0,
                1.0,
                y * (2.0 + 3.0 * y) - 14.0,
            ]);
        },
    }
}

/// (3) Powell badly scaled: f1 = 10⁴ x1 x2 − 1, f2 = e^(−x1) + e^(−x2) − 1.0001.
fn powell_badly_scaled() -> Mgh {
    Mgh {
        n: 2,
        m: 2,
        f: |x, r| {
            r[0] = 1e4 * x[0] * x[1] - 1.0;
            r[1] = (-x[0]).exp() + (-x[1]).exp() - 1.0001;
        },
        jac: |x, j| j.copy_from_slice(&[1e4 * x[1], 1e4 * x[0], -(-x[0]).exp(), -(-x[1]).exp()]),
    }
}

/// (4) Brown badly scaled: f1 = x1 − 10⁶, f2 = x2 − 2·10⁻⁶, f3 = x1 x2 − 2.
fn brown_badly_scaled() -> Mgh {
    Mgh {
        n: 2,
        m: 3,
        f: |x, r| {
            r[0] = x[0] - 1e6;
            r[1] = x[1] - 2e-6;
            r[2] = x[0] * x[1] - 2.0;
        },
        jac: |x, j| j.copy_from_slice(&[1.0, 0.0, 0.0, 1.0, x[1], x[0]]),
    }
}

/// (6) Jennrich–Sampson, m = 10: f_i = 2 + 2i − (e^(i x1) + e^(i x2)).
fn jennrich_sampson() -> Mgh {
    Mgh {
        n: 2,
        m: 10,
        f: |x, r| {
            for (i, ri) in r.iter_mut().enumerate() {
                let t = (i + 1) as f64;
                *ri = 2.0 + 2.0 * t - ((t * x[0]).exp() + (t * x[1]).exp());
            }
        },
        jac: |x, j| {
            for i in 0..10 {
                let t = (i + 1) as f64;
                j[2 * i] = -t * (t * x[0]).exp();
                j[2 * i + 1] = -t * (t * x[1]).exp();
            }
        },
    }
}

/// (7) Helical valley: f1 = 10(x3 − 10θ(x1, x2)), f2 = 10(√(x1² + x2²) − 1), f3 = x3, with
/// 2πθ = atan(x2/x1) for x1 > 0 and atan(x2/x1) + π for x1 < 0.
fn helical_valley() -> Mgh {
    Mgh {
        n: 3,
        m: 3,
        f: |x, r| {
            let tau = std::f64::consts::TAU;
            let theta = if x[0] > 0.0 {
                (x[1] / x[0]).atan() / tau
            } else if x[0] < 0.0 {
                (x[1] / x[0]).atan() / tau + 0.5
            } else {
                0.25f64.copysign(x[1])
            };
            r[0] = 10.0 * (x[2] - 10.0 * theta);
            r[1] = 10.0 * (x[0].hypot(x[1]) - 1.0);
            r[2] = x[2];
        },
        jac: |x, j| {
            let rr = x[0] * x[0] + x[1] * x[1];
            let tau = std::f64::consts::TAU;
            let rn = rr.sqrt();
            j.copy_from_slice(&[
                100.0 * x[1] / (tau * rr),
                -100.0 * x[0] / (tau * rr),
                10.0,
                10.0 * x[0] / rn,
                10.0 * x[1] / rn,
                0.0,
                0.0,
                0.0,
                1.0,
            ]);
        },
    }
}

const BARD_Y: [f64; 15] = [
    0.14, 0.18, 0.22, 0.25, 0.29, 0.32, 0.35, 0.39, 0.37, 0.58, 0.73, 0.96, 1.34, 2.10, 4.39,
];

/// (8) Bard: f_i = y_i − (x1 + u_i / (v_i x2 + w_i x3)), u_i = i, v_i = 16 − i, w_i = min(u_i, v_i).
fn bard() -> Mgh {
    fn uvw(i: usize) -> (f64, f64, f64) {
        let u = (i + 1) as f64;
        let v = 16.0 - u;
        (u, v, u.min(v))
    }
    Mgh {
        n: 3,
        m: 15,
        f: |x, r| {
            for (i, ri) in r.iter_mut().enumerate() {
                let (u, v, w) = uvw(i);
                *ri = BARD_Y[i] - (x[0] + u / (v * x[1] + w * x[2]));
            }
        },
        jac: |x, j| {
            for i in 0..15 {
                let (u, v, w) = uvw(i);
                let den = (v * x[1] + w * x[2]).powi(2);
                j[3 * i..3 * i + 3].copy_from_slice(&[-1.0, u * v / den, u * w / den]);
            }
        },
    }
}

const MEYER_Y: [f64; 16] = [
    34780.0, 28610.0, 23650.0, 19630.0, 16370.0, 13720.0, 11540.0, 9744.0, 8261.0, 7030.0, 6005.0,
    5147.0, 4427.0, 3820.0, 3307.0, 2872.0,
];

/// (10) Meyer: f_i = x1 exp(x2 / (t_i + x3)) − y_i, t_i = 45 + 5i.
fn meyer() -> Mgh {
    Mgh {
        n: 3,
        m: 16,
        f: |x, r| {
            for (i, ri) in r.iter_mut().enumerate() {
                let t = 45.0 + 5.0 * (i + 1) as f64;
                *ri = x[0] * (x[1] / (t + x[2])).exp() - MEYER_Y[i];
            }
        },
        jac: |x, j| {
            for i in 0..16 {
                let d = 45.0 + 5.0 * (i + 1) as f64 + x[2];
                let e = (x[1] / d).exp();
                j[3 * i..3 * i + 3].copy_from_slice(&[e, x[0] * e / d, -x[0] * e * x[1] / (d * d)]);
            }
        },
    }
}

/// (12) Box three-dimensional, m = 10: f_i = e^(−t x1) − e^(−t x2) − x3(e^(−t) − e^(−10t)),
/// t = 0.1 i.
fn box_3d() -> Mgh {
    Mgh {
        n: 3,
        m: 10,
        f: |x, r| {
            for (i, ri) in r.iter_mut().enumerate() {
                let t = 0.1 * (i + 1) as f64;
                *ri =
                    (-t * x[0]).exp() - (-t * x[1]).exp() - x[2] * ((-t).exp() - (-10.0 * t).exp());
            }
        },
        jac: |x, j| {
            for i in 0..10 {
                let t = 0.1 * (i + 1) as f64;
                j[3 * i..3 * i + 3].copy_from_slice(&[
                    -t * (-t * x[0]).exp(),
                    t * (-t * x[1]).exp(),
                    -((-t).exp() - (-10.0 * t).exp()),
                ]);
            }
        },
    }
}

/// (13) Powell singular: f1 = x1 + 10x2, f2 = √5(x3 − x4), f3 = (x2 − 2x3)², f4 = √10(x1 − x4)².
fn powell_singular() -> Mgh {
    Mgh {
        n: 4,
        m: 4,
        f: |x, r| {
            r[0] = x[0] + 10.0 * x[1];
            r[1] = 5f64.sqrt() * (x[2] - x[3]);
            r[2] = (x[1] - 2.0 * x[2]).powi(2);
            r[3] = 10f64.sqrt() * (x[0] - x[3]).powi(2);
        },
        jac: |x, j| {
            let (s5, s10) = (5f64.sqrt(), 10f64.sqrt());
            let (a, b) = (x[1] - 2.0 * x[2], x[0] - x[3]);
            j.copy_from_slice(&[
                1.0,
                10.0,
                0.0,
                0.0,
                0.0,
                0.0,
                s5,
                -s5,
                0.0,
                2.0 * a,
                -4.0 * a,
                0.0,
                2.0 * s10 * b,
                0.0,
                0.0,
                -2.0 * s10 * b,
            ]);
        },
    }
}

const KO_Y: [f64; 11] = [
    0.1957, 0.1947, 0.1735, 0.1600, 0.0844, 0.0627, 0.0456, 0.0342, 0.0323, 0.0235, 0.0246,
];
const KO_U: [f64; 11] = [
    4.0, 2.0, 1.0, 0.5, 0.25, 0.167, 0.125, 0.1, 0.0833, 0.0714, 0.0625,
];

/// (15) Kowalik–Osborne: f_i = y_i − x1(u_i² + u_i x2) / (u_i² + u_i x3 + x4).
fn kowalik_osborne() -> Mgh {
    Mgh {
        n: 4,
        m: 11,
        f: |x, r| {
            for (i, ri) in r.iter_mut().enumerate() {
                let u = KO_U[i];
                *ri = KO_Y[i] - x[0] * (u * u + u * x[1]) / (u * u + u * x[2] + x[3]);
            }
        },
        jac: |x, j| {
            for i in 0..11 {
                let u = KO_U[i];
                let num = u * u + u * x[1];
                let den = u * u + u * x[2] + x[3];
                let q = x[0] * num / (den * den);
                j[4 * i..4 * i + 4].copy_from_slice(&[-num / den, -x[0] * u / den, q * u, q]);
            }
        },
    }
}

// ---------------------------------------------------------------------------------------------

#[test]
fn rosenbrock_reaches_zero_at_one_one() {
    let mut p = prepare(rosenbrock(), &[&[-1.2, 1.0], &[0.3, -0.7]]);
    let rep = solve(&mut p, &[-1.2, 1.0]);
    assert_zero(&rep);
    assert_relative_eq!(rep.x.as_slice(), [1.0, 1.0].as_slice(), epsilon = 1e-9);
}

#[test]
fn freudenstein_roth_local_minimum_from_standard_start() {
    let mut p = prepare(freudenstein_roth(), &[&[0.5, -2.0], &[11.4, -0.9]]);
    let rep = solve(&mut p, &[0.5, -2.0]);
    // MGH 1981: f = 48.9842 at (11.41…, −0.8968…).
    assert_published(rep.cost, 48.9842, 1e-4);
    assert_relative_eq!(rep.x[0], 11.41, epsilon = 5e-3);
    assert_relative_eq!(rep.x[1], -0.8968, epsilon = 5e-5);
}

#[test]
fn freudenstein_roth_global_minimum_from_good_start() {
    let mut p = prepare(freudenstein_roth(), &[&[6.0, 3.0]]);
    let rep = solve(&mut p, &[6.0, 3.0]);
    assert_zero(&rep);
    assert_relative_eq!(rep.x.as_slice(), [5.0, 4.0].as_slice(), epsilon = 1e-9);
}

#[test]
fn powell_badly_scaled_reaches_zero() {
    let mut p = prepare(powell_badly_scaled(), &[&[0.0, 1.0], &[1e-5, 9.0]]);
    let rep = solve(&mut p, &[0.0, 1.0]);
    // MGH 1981: f = 0 at (1.098…e−5, 9.106…).
    assert_zero(&rep);
    assert_relative_eq!(rep.x[0], 1.098e-5, max_relative = 1e-3);
    assert_relative_eq!(rep.x[1], 9.106, max_relative = 1e-3);
}

#[test]
fn brown_badly_scaled_reaches_zero() {
    let mut p = prepare(brown_badly_scaled(), &[&[1e6 - 3.0, 3e-6], &[5e5, 4e-6]]);
    let rep = solve(&mut p, &[1.0, 1.0]);
    assert_zero(&rep);
    assert_relative_eq!(rep.x[0], 1e6, max_relative = 1e-12);
    assert_relative_eq!(rep.x[1], 2e-6, max_relative = 1e-9);
}

#[test]
fn jennrich_sampson_minimum() {
    let mut p = prepare(jennrich_sampson(), &[&[0.3, 0.4], &[0.25, 0.26]]);
    let rep = solve(&mut p, &[0.3, 0.4]);
    // MGH 1981: f = 124.362 at x1 = x2 = 0.2578.
    assert_published(rep.cost, 124.362, 1e-3);
    assert_relative_eq!(
        rep.x.as_slice(),
        [0.2578, 0.2578].as_slice(),
        epsilon = 5e-5
    );
}

#[test]
fn helical_valley_reaches_zero_at_one_zero_zero() {
    let mut p = prepare(helical_valley(), &[&[-1.0, 0.0, 0.0], &[0.7, 0.4, -0.3]]);
    let rep = solve(&mut p, &[-1.0, 0.0, 0.0]);
    assert_zero(&rep);
    assert_relative_eq!(rep.x.as_slice(), [1.0, 0.0, 0.0].as_slice(), epsilon = 1e-9);
}

#[test]
fn bard_minimum() {
    let mut p = prepare(bard(), &[&[1.0, 1.0, 1.0], &[0.08, 1.1, 2.3]]);
    let rep = solve(&mut p, &[1.0, 1.0, 1.0]);
    // MGH 1981: f = 8.21487e−3.
    assert_published(rep.cost, 8.21487e-3, 1e-8);
}

#[test]
fn bard_minimum_with_finite_difference_jacobian() {
    let mut p = Numeric(bard());
    let rep = solve(&mut p, &[1.0, 1.0, 1.0]);
    assert_published(rep.cost, 8.21487e-3, 1e-8);
}

#[test]
fn meyer_minimum() {
    let mut p = prepare(meyer(), &[&[0.02, 4000.0, 250.0], &[0.0056, 6181.0, 345.0]]);
    let rep = solve(&mut p, &[0.02, 4000.0, 250.0]);
    // MGH 1981: f = 87.9458.
    assert_published(rep.cost, 87.9458, 1e-4);
}

#[test]
fn box_3d_reaches_zero() {
    let mut p = prepare(box_3d(), &[&[0.0, 10.0, 20.0], &[1.2, 9.0, 0.8]]);
    let rep = solve(&mut p, &[0.0, 10.0, 20.0]);
    // MGH 1981: f = 0 at (1, 10, 1), (10, 1, −1) and wherever x1 = x2, x3 = 0.
    assert_zero(&rep);
    let x = &rep.x;
    let on_line = (x[0] - x[1]).abs() < 1e-6 && x[2].abs() < 1e-6;
    let at_a = (x[0] - 1.0).abs() < 1e-6 && (x[1] - 10.0).abs() < 1e-6 && (x[2] - 1.0).abs() < 1e-6;
    let at_b = (x[0] - 10.0).abs() < 1e-6 && (x[1] - 1.0).abs() < 1e-6 && (x[2] + 1.0).abs() < 1e-6;
    assert!(
        on_line || at_a || at_b,
        "x = {x:?} is none of the published minimisers"
    );
}

#[test]
fn powell_singular_reaches_zero_at_origin() {
    let mut p = prepare(
        powell_singular(),
        &[&[3.0, -1.0, 0.0, 1.0], &[0.2, 0.5, -0.4, 0.9]],
    );
    let rep = solve(&mut p, &[3.0, -1.0, 0.0, 1.0]);
    assert_zero(&rep);
    assert!(rep.x.iter().all(|v| v.abs() < 1e-4), "x = {:?}", rep.x);
}

#[test]
fn kowalik_osborne_minimum() {
    let mut p = prepare(
        kowalik_osborne(),
        &[&[0.25, 0.39, 0.415, 0.39], &[0.19, 0.19, 0.12, 0.14]],
    );
    let rep = solve(&mut p, &[0.25, 0.39, 0.415, 0.39]);
    // MGH 1981: f = 3.07505e−4.
    assert_published(rep.cost, 3.07505e-4, 1e-9);
}

/// (21) Extended Rosenbrock, n = 400: f_{2i−1} = 10(x_{2i} − x_{2i−1}²), f_{2i} = 1 − x_{2i−1};
/// each row touches one or two of the 400 parameters, as the assembly's rows do.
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
    let rep = solve(&mut p, &x0);
    assert_zero(&rep);
    assert!(rep.x.iter().all(|v| (v - 1.0).abs() < 1e-9));
}
