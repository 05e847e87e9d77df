//! Levenberg–Marquardt with a trust region, after MINPACK's `lmder` [Moré 1978], for problems
//! with sparse Jacobian rows.
//!
//! Minimises the sum of squares
//! ```text
//! F(x) = Σ_i r_i(x)²          x ∈ Rⁿ, r ∈ Rᵐ
//! ```
//! (the form of [Moré et al. 1981] and of Eq. 22 in [RS-FFD], whose terms are sums of
//! squared residuals). Each iteration takes the step `p` that minimises the linear model within
//! a trust region of radius `Δ` in the scaled norm `‖D p‖`:
//! ```text
//! (JᵀJ + λ D²) p = −Jᵀr,   λ ≥ 0 such that ‖D p‖ ≈ Δ (or λ = 0 inside it)   [Moré 1978, Eq. 3.2]
//! ```
//! with `D_k` the largest norm of Jacobian column `k` seen so far. The system is solved in
//! column-scaled form (module `trust`): by dense QR of `J D⁻¹` for small problems, by Cholesky
//! of the scaled normal equations for large sparse ones (the assembly's), whose entries all lie
//! in `[−1, 1]`. The trial `x + p` is accepted when the gain ratio
//! ```text
//! ρ = (1 − ‖r(x + p)‖² / ‖r‖²) / (‖J p‖² / ‖r‖² + 2 λ ‖D p‖² / ‖r‖²)
//! ```
//! is at least 10⁻⁴; `Δ` shrinks (by 0.1–0.5) when `ρ ≤ 1/4` and grows to `1.75 ‖D p‖` when
//! `ρ ≥ 3/4` [Moré 1978, §7]. Stopping follows `lmder`'s tests (ftol on the actual and predicted
//! relative reduction, xtol on `Δ` relative to `‖D x‖`, gtol on the gradient cosine). Everything
//! is computed from `‖r‖` without overflow, so a start whose `F` overflows is solved too.
//!
//! No crate fits 400+ parameters with sparse rows (the `levenberg-marquardt` crate is a dense
//! MINPACK port), hence this one; JᵀJ is dense
//! `n × n`, fine up to a few thousand parameters. Parameters held fixed are left out of the
//! problem with [`ParamSubset`]. [`mgh`] holds MINPACK's test problems, on which the solver
//! reaches the published minima in fewer evaluations than MINPACK (the `mgh` example).
//!
//! References: [Moré et al. 1981] Moré, Garbow & Hillstrom, "Testing unconstrained optimization
//! software", ACM TOMS 7(1); [Moré 1978] "The Levenberg–Marquardt algorithm: implementation and
//! theory", LNM 630; [RS-FFD] the assembly paper (docs/design.md).

mod jacobian;
pub mod mgh;
mod subset;
mod trust;

use std::ops::ControlFlow;

use nalgebra::DVector;

use crate::RsffdError;

pub use jacobian::SparseJacobian;
pub use subset::ParamSubset;

/// A nonlinear least-squares problem: `m` residuals `r(x)` of `n` parameters and their
/// Jacobian as sparse rows.
pub trait LeastSquaresProblem {
    /// Number of parameters `n`.
    fn num_params(&self) -> usize;

    /// Number of residuals `m`.
    fn num_residuals(&self) -> usize;

    /// Writes `r(x)` into `r` (length `m`). Non-finite values are allowed: the solver treats a
    /// trial point with a non-finite residual as a failed step.
    fn residuals(&mut self, x: &[f64], r: &mut [f64]);

    /// Fills `jac` (`m × n`, already cleared) with `J[i][k] = ∂r_i/∂x_k` at `x`. The solver
    /// always calls [`LeastSquaresProblem::residuals`] at the same `x` first, so a problem may
    /// reuse what it computed there.
    fn jacobian(&mut self, x: &[f64], jac: &mut SparseJacobian);
}

/// Tolerances and limits of [`minimize`]. Defaults: MINPACK's `sqrt(ε_machine)` for ftol and
/// xtol, gtol 0 (as MINPACK), the paper's 10 000 iterations [RS-FFD, Table 1].
/// Tolerances below the machine epsilon ε act as ε (MINPACK's "no further improvement possible"
/// tests, reported here as convergence).
#[derive(Debug, Clone, PartialEq)]
pub struct LmOptions {
    /// Stop when both the actual and the predicted relative reduction of `F` are `≤ ftol`.
    pub ftol: f64,
    /// Stop when the trust radius `Δ ≤ xtol · ‖D x‖` (it bounds the scaled step `‖D p‖`).
    pub xtol: f64,
    /// Stop when `max_k |(Jᵀr)_k| / (sqrt((JᵀJ)_kk) · ‖r‖) ≤ gtol` (the cosine between `r` and
    /// each column of `J`).
    pub gtol: f64,
    /// Maximum number of trial steps (each costs one residual evaluation).
    pub max_iterations: usize,
    /// Initial Levenberg parameter `λ₀` relative to `D²` (dimensionless): where the first
    /// step's search for `λ` starts. The search then fits `λ` to the trust radius, so this only
    /// changes how many factorisations the first step takes.
    pub initial_damping: f64,
}

impl Default for LmOptions {
    fn default() -> Self {
        Self {
            ftol: 1.490_116_119_384_765_6e-8,
            xtol: 1.490_116_119_384_765_6e-8,
            gtol: 0.0,
            max_iterations: 10_000,
            initial_damping: 1e-3,
        }
    }
}

/// Which convergence test stopped the solver.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, serde::Serialize)]
#[serde(rename_all = "snake_case")]
pub enum ConvergenceTest {
    /// The relative reduction of `F`, actual and predicted, fell below ftol.
    Ftol,
    /// The scaled step fell below xtol relative to the scaled parameters.
    Xtol,
    /// The residual vector is (numerically) orthogonal to every Jacobian column.
    Gtol,
    /// The residuals vanished: `F` is zero or below the smallest normal `f64` (≈ 2.2·10⁻³⁰⁸),
    /// an absolute test (MINPACK stops on an exactly zero residual).
    ZeroResidual,
}

/// Why [`minimize`] stopped. In every case the report holds the best point found.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, serde::Serialize)]
#[serde(rename_all = "snake_case")]
pub enum StopReason {
    /// A convergence test passed.
    Converged {
        /// The test that passed.
        which: ConvergenceTest,
    },
    /// [`LmOptions::max_iterations`] trial steps were taken.
    MaxIterations,
    /// The iteration callback asked to stop (Ctrl-C, a time limit).
    Interrupted,
    /// The Jacobian or gradient at the current point is not finite, or the damped system could
    /// not be factored even with very large damping.
    NumericalFailure,
}

/// What the iteration callback sees after every trial step (and once before the first, with
/// `iteration == 0`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct IterationInfo {
    /// Trial steps taken so far.
    pub iteration: usize,
    /// `F` at the best point so far.
    pub cost: f64,
    /// `F` at this trial point (equal to `cost` at iteration 0).
    pub trial_cost: f64,
    /// Scaled step length `‖D p‖` of this trial (0 at iteration 0).
    pub step_norm: f64,
    /// Levenberg parameter `λ` of this trial (0 for a Gauss–Newton step), relative to `D²`.
    pub mu: f64,
    /// Gain ratio `ρ` of this trial (NaN at iteration 0).
    pub gain_ratio: f64,
    /// Whether the trial point was accepted.
    pub accepted: bool,
}

/// The outcome of [`minimize`].
#[derive(Debug, Clone, PartialEq)]
pub struct LmReport {
    /// The best parameters found (length `n`).
    pub x: Vec<f64>,
    /// `F(x)`.
    pub cost: f64,
    /// `F` at the starting point.
    pub initial_cost: f64,
    /// Trial steps taken.
    pub iterations: usize,
    /// Jacobian evaluations (one per accepted step, plus the first).
    pub jacobian_evaluations: usize,
    /// Why the solver stopped.
    pub stop_reason: StopReason,
}

impl LmReport {
    /// Residual evaluations made: one per trial step and one at the start (MINPACK's `nfev`).
    pub fn residual_evaluations(&self) -> usize {
        self.iterations + 1
    }
}

/// Minimum gain ratio for a trial point to be accepted (MINPACK's `1e-4`).
const ACCEPT_RATIO: f64 = 1e-4;
/// Growth of the trust radius after a good step, `Δ ← EXPAND · ‖D p‖`. MINPACK uses 2; 1.75
/// was chosen by measuring the MINPACK test set (53 starts): with 2 the curved valleys of
/// Kowalik–Osborne (100·x0) and Meyer (10·x0) make the radius alternate between a step that is
/// too long and one that is too short, and take 509 and 1772 evaluations (MINPACK's limits are
/// 500 and 400); 1.7, 1.75 and 1.8 take 330–345 and 201–212, while 1.5, 1.6, 1.9 and 2.5 each
/// exceed one of the limits.
const EXPAND: f64 = 1.75;
/// Jacobians with at most this many entries `m·n` are factored by dense QR, larger ones by
/// the normal equations.
const DENSE_LIMIT: usize = 1 << 16;
/// The first trust radius is at most this multiple of `‖D x0‖` (MINPACK's `factor`), or this
/// value itself when `x0 = 0`.
const STEP_BOUND: f64 = 100.0;

/// Minimises `F(x) = Σ r_i(x)²` from `x0` by Levenberg–Marquardt (see the module docs).
///
/// `callback` runs before the first step and after every trial step; returning
/// `ControlFlow::Break(())` stops the solver with [`StopReason::Interrupted`]. Only points that
/// lower `F` are accepted, so the report's `x` is always the best point seen.
///
/// ```
/// use std::ops::ControlFlow;
/// use ffdkit_rsffd::lm::{LeastSquaresProblem, LmOptions, SparseJacobian, minimize};
///
/// /// Rosenbrock as least squares: r = (10 (x1 − x0²), 1 − x0), minimum 0 at (1, 1).
/// struct Rosenbrock;
/// impl LeastSquaresProblem for Rosenbrock {
///     fn num_params(&self) -> usize { 2 }
///     fn num_residuals(&self) -> usize { 2 }
///     fn residuals(&mut self, x: &[f64], r: &mut [f64]) {
///         r[0] = 10.0 * (x[1] - x[0] * x[0]);
///         r[1] = 1.0 - x[0];
///     }
///     fn jacobian(&mut self, x: &[f64], jac: &mut SparseJacobian) {
///         jac.push(0, 0, -20.0 * x[0]);
///         jac.push(0, 1, 10.0);
///         jac.push(1, 0, -1.0);
///     }
/// }
/// let report = minimize(&mut Rosenbrock, &[-1.2, 1.0], &LmOptions::default(), |info| {
///     if info.iteration > 1000 { ControlFlow::Break(()) } else { ControlFlow::Continue(()) }
/// })
/// .unwrap();
/// assert!((report.x[0] - 1.0).abs() < 1e-8 && (report.x[1] - 1.0).abs() < 1e-8);
/// ```
///
/// # Errors
/// [`RsffdError::NonFiniteStart`] if a residual at `x0` is not finite. A start whose residuals
/// are finite but whose `F` overflows is accepted (the solver works with `‖r‖`, computed without
/// overflow); its `initial_cost` is then `+∞`.
///
/// # Panics
/// If `x0.len() != problem.num_params()` (a bug in the caller).
pub fn minimize<P, F>(
    problem: &mut P,
    x0: &[f64],
    options: &LmOptions,
    mut callback: F,
) -> Result<LmReport, RsffdError>
where
    P: LeastSquaresProblem + ?Sized,
    F: FnMut(&IterationInfo) -> ControlFlow<()>,
{
    let n = problem.num_params();
    let m = problem.num_residuals();
    assert_eq!(x0.len(), n, "starting point length differs from num_params");

    let mut x = DVector::from_column_slice(x0);
    let mut r = vec![0.0; m];
    problem.residuals(x.as_slice(), &mut r);
    if !r.iter().all(|v| v.is_finite()) {
        return Err(RsffdError::NonFiniteStart {
            cost: sum_of_squares(&r),
        });
    }
    let mut r_norm = euclidean_norm(&r);
    let mut cost = sum_of_squares(&r);
    let initial_cost = cost;
    let (ftol, xtol, gtol) = (
        options.ftol.max(f64::EPSILON),
        options.xtol.max(f64::EPSILON),
        options.gtol.max(f64::EPSILON),
    );

    let mut jac = SparseJacobian::new(m, n);
    let mut trial_r = vec![0.0; m];
    let mut scale = DVector::<f64>::zeros(n);
    let mut radius = 0.0;
    let mut lambda = options.initial_damping.max(0.0);
    let mut first_step = true;
    let mut iteration = 0;
    let mut jacobian_evaluations = 0;

    let start = IterationInfo {
        iteration: 0,
        cost,
        trial_cost: cost,
        step_norm: 0.0,
        mu: lambda,
        gain_ratio: f64::NAN,
        accepted: false,
    };
    let stop_reason = 'solve: {
        if callback(&start).is_break() {
            break 'solve StopReason::Interrupted;
        }
        if r_norm == 0.0 {
            break 'solve StopReason::Converged {
                which: ConvergenceTest::ZeroResidual,
            };
        }
        loop {
            // Linearise at the current (accepted) point; D_k = max over iterations of ‖J_k‖.
            jac.clear();
            problem.jacobian(x.as_slice(), &mut jac);
            jacobian_evaluations += 1;
            let column_norms = jac.column_norms();
            if !column_norms.iter().all(|c| c.is_finite()) {
                break 'solve StopReason::NumericalFailure;
            }
            for (d, &c) in scale.iter_mut().zip(&column_norms) {
                *d = if jacobian_evaluations == 1 && c == 0.0 {
                    1.0
                } else {
                    d.max(c)
                };
            }
            let system = if m * n <= DENSE_LIMIT {
                let mut dense = jac.to_dense();
                for (mut column, d) in dense.column_iter_mut().zip(scale.iter()) {
                    column /= *d;
                }
                let scaled_r: Vec<f64> = r.iter().map(|v| v / r_norm).collect();
                trust::ScaledSystem::qr(dense, &scaled_r)
            } else {
                let (a, b) = jac.scaled_normal_equations(&r, scale.as_slice(), r_norm);
                trust::ScaledSystem::Normal { a, b }
            };
            let b = system.gradient();
            if !b.iter().all(|v| v.is_finite()) {
                break 'solve StopReason::NumericalFailure;
            }
            let b_norm = b.norm();
            let mut x_norm = euclidean_norm(scale.component_mul(&x).as_slice());
            if jacobian_evaluations == 1 {
                radius = if x_norm > 0.0 {
                    STEP_BOUND * x_norm
                } else {
                    STEP_BOUND
                };
            }
            // MINPACK's gradient test: the cosine between r and each column of J.
            let cosine = (0..n)
                .filter(|&k| column_norms[k] > 0.0)
                .map(|k| b[k].abs() * scale[k] / column_norms[k])
                .fold(0.0, f64::max);
            if cosine <= gtol {
                break 'solve StopReason::Converged {
                    which: ConvergenceTest::Gtol,
                };
            }

            // Trial steps, shrinking the trust radius, until one is accepted.
            loop {
                if iteration >= options.max_iterations {
                    break 'solve StopReason::MaxIterations;
                }
                let Some(step) = trust::levenberg_step(&system, b_norm, radius / r_norm, lambda)
                else {
                    break 'solve StopReason::NumericalFailure;
                };
                lambda = step.lambda;
                let step_norm = step.q.norm() * r_norm;
                let trial = &x + step.q.component_div(&scale) * r_norm;
                if first_step {
                    radius = radius.min(step_norm);
                }
                iteration += 1;
                problem.residuals(trial.as_slice(), &mut trial_r);
                let trial_norm = if trial_r.iter().all(|v| v.is_finite()) {
                    euclidean_norm(&trial_r)
                } else {
                    f64::INFINITY
                };
                let trial_cost = sum_of_squares(&trial_r);
                // Relative reductions of F, actual (−1 when ‖r‖ grows tenfold or more, as MINPACK) and
                // predicted by the linear model: (F − ‖r + Jp‖²)/F = ‖Jp‖²/F + 2λ‖Dp‖²/F, as
                // (JᵀJ + λD²)p = −Jᵀr [Moré 1978, Eq. 4.4].
                let actual = if 0.1 * trial_norm < r_norm {
                    1.0 - (trial_norm / r_norm).powi(2)
                } else {
                    -1.0
                };
                let model = system.model(&step.q);
                let damping = lambda * step.q.norm_squared();
                let predicted = model + 2.0 * damping;
                let directional = -(model + damping);
                let gain_ratio = if predicted != 0.0 {
                    actual / predicted
                } else {
                    0.0
                };
                // Trust-region update [Moré 1978, §7].
                if gain_ratio <= 0.25 {
                    let mut shrink = if actual >= 0.0 {
                        0.5
                    } else {
                        0.5 * directional / (directional + 0.5 * actual)
                    };
                    if 0.1 * trial_norm >= r_norm || shrink.is_nan() || shrink < 0.1 {
                        shrink = 0.1;
                    }
                    radius = shrink * radius.min(step_norm / 0.1);
                    lambda /= shrink;
                } else if lambda == 0.0 || gain_ratio >= 0.75 {
                    radius = EXPAND * step_norm;
                    lambda *= 0.5;
                }
                let accepted = gain_ratio >= ACCEPT_RATIO;
                let info = IterationInfo {
                    iteration,
                    cost,
                    trial_cost,
                    step_norm,
                    mu: step.lambda,
                    gain_ratio,
                    accepted,
                };
                if accepted {
                    x = trial;
                    std::mem::swap(&mut r, &mut trial_r);
                    r_norm = trial_norm;
                    cost = trial_cost;
                    x_norm = euclidean_norm(scale.component_mul(&x).as_slice());
                    first_step = false;
                }
                if callback(&IterationInfo { cost, ..info }).is_break() {
                    break 'solve StopReason::Interrupted;
                }
                let which = if cost < f64::MIN_POSITIVE {
                    Some(ConvergenceTest::ZeroResidual)
                } else if actual.abs() <= ftol && predicted <= ftol && gain_ratio <= 2.0 {
                    Some(ConvergenceTest::Ftol)
                } else if radius <= xtol * x_norm {
                    Some(ConvergenceTest::Xtol)
                } else {
                    None
                };
                if let Some(which) = which {
                    break 'solve StopReason::Converged { which };
                }
                if accepted {
                    break;
                }
            }
        }
    };
    Ok(LmReport {
        x: x.as_slice().to_vec(),
        cost,
        initial_cost,
        iterations: iteration,
        jacobian_evaluations,
        stop_reason,
    })
}

/// `Σ r_i²` (`+∞` if it overflows).
fn sum_of_squares(r: &[f64]) -> f64 {
    r.iter().map(|v| v * v).sum()
}

/// `‖r‖`, without overflow or underflow: the entries are scaled by the largest first.
fn euclidean_norm(r: &[f64]) -> f64 {
    let largest = r.iter().fold(0.0f64, |acc, v| acc.max(v.abs()));
    if largest == 0.0 || !largest.is_finite() {
        return largest;
    }
    largest * r.iter().map(|v| (v / largest).powi(2)).sum::<f64>().sqrt()
}

/// The dense `m × n` Jacobian of `problem` at `x` by central differences,
/// `J[i][k] ≈ (r_i(x + h_k e_k) − r_i(x − h_k e_k)) / (2 h_k)` with `h_k = step · max(1, |x_k|)`.
///
/// An oracle for checking analytic Jacobians in tests, and a fallback for small problems; it costs
/// `2n` residual evaluations, so the assembly never uses it on the whole parameter vector.
pub fn central_difference_jacobian<P: LeastSquaresProblem + ?Sized>(
    problem: &mut P,
    x: &[f64],
    step: f64,
) -> nalgebra::DMatrix<f64> {
    let (m, n) = (problem.num_residuals(), problem.num_params());
    let mut jac = nalgebra::DMatrix::zeros(m, n);
    let mut xp = x.to_vec();
    let (mut rp, mut rm) = (vec![0.0; m], vec![0.0; m]);
    for k in 0..n {
        let h = step * x[k].abs().max(1.0);
        xp[k] = x[k] + h;
        problem.residuals(&xp, &mut rp);
        xp[k] = x[k] - h;
        problem.residuals(&xp, &mut rm);
        xp[k] = x[k];
        for i in 0..m {
            jac[(i, k)] = (rp[i] - rm[i]) / (2.0 * h);
        }
    }
    jac
}

#[cfg(test)]
mod tests {
    use super::{
        LeastSquaresProblem, LmOptions, ParamSubset, SparseJacobian, StopReason, minimize,
    };
    use approx::assert_relative_eq;
    use std::ops::ControlFlow;

    /// `r_i = x_i − t_i` for `i < n`, plus `r_n = x_0 · x_1 − t_0 t_1`: minimum 0 at `t`.
    struct Shifted {
        target: Vec<f64>,
    }

    impl LeastSquaresProblem for Shifted {
        fn num_params(&self) -> usize {
            self.target.len()
        }
        fn num_residuals(&self) -> usize {
            self.target.len() + 1
        }
        fn residuals(&mut self, x: &[f64], r: &mut [f64]) {
            let n = self.target.len();
            for i in 0..n {
                r[i] = x[i] - self.target[i];
            }
            r[n] = x[0] * x[1] - self.target[0] * self.target[1];
        }
        fn jacobian(&mut self, x: &[f64], jac: &mut SparseJacobian) {
            let n = self.target.len();
            for i in 0..n {
                jac.push(i, i, 1.0);
            }
            jac.push(n, 0, x[1]);
            jac.push(n, 1, x[0]);
        }
    }

    #[test]
    fn subset_keeps_fixed_parameters_and_solves_the_rest() {
        let mut problem = Shifted {
            target: vec![1.0, 2.0, 3.0, 4.0],
        };
        let full = vec![1.0, 0.0, 3.0, 0.0];
        let mut sub = ParamSubset::new(&mut problem, full, vec![1, 3]);
        let x0 = sub.initial();
        assert_eq!(x0, vec![0.0, 0.0]);
        let rep = minimize(&mut sub, &x0, &LmOptions::default(), |_| {
            ControlFlow::Continue(())
        })
        .unwrap();
        let x = sub.expand(&rep.x);
        assert_relative_eq!(
            x.as_slice(),
            [1.0, 2.0, 3.0, 4.0].as_slice(),
            epsilon = 1e-8
        );
        assert!(rep.cost < 1e-16, "cost {}", rep.cost);
    }

    #[test]
    fn callback_stops_early_and_best_state_is_returned() {
        let mut problem = Shifted {
            target: vec![1e3, -2e3],
        };
        let mut costs = Vec::new();
        let rep = minimize(&mut problem, &[0.0, 0.0], &LmOptions::default(), |info| {
            costs.push(info.cost);
            if info.iteration == 2 {
                ControlFlow::Break(())
            } else {
                ControlFlow::Continue(())
            }
        })
        .unwrap();
        assert_eq!(rep.stop_reason, StopReason::Interrupted);
        assert_eq!(rep.iterations, 2);
        assert_eq!(costs.len(), 3);
        assert!(costs.windows(2).all(|w| w[1] <= w[0]), "costs {costs:?}");
        let mut r = [0.0; 3];
        problem.residuals(&rep.x, &mut r);
        assert_eq!(rep.cost, r.iter().map(|v| v * v).sum::<f64>());
        assert!(rep.cost < rep.initial_cost);
    }

    #[test]
    fn max_iterations_is_honoured() {
        let mut problem = Shifted {
            target: vec![1e3, -2e3, 5.0],
        };
        let options = LmOptions {
            max_iterations: 1,
            ..LmOptions::default()
        };
        let rep = minimize(&mut problem, &[0.0; 3], &options, |_| {
            ControlFlow::Continue(())
        })
        .unwrap();
        assert_eq!(rep.stop_reason, StopReason::MaxIterations);
        assert_eq!(rep.iterations, 1);
    }

    #[test]
    fn all_parameters_fixed_converges_at_once() {
        let mut problem = Shifted {
            target: vec![1.0, 2.0],
        };
        let mut sub = ParamSubset::new(&mut problem, vec![0.0, 0.0], Vec::new());
        let rep = minimize(&mut sub, &[], &LmOptions::default(), |_| {
            ControlFlow::Continue(())
        })
        .unwrap();
        let which = super::ConvergenceTest::Gtol;
        assert_eq!(rep.stop_reason, StopReason::Converged { which });
        assert_eq!((rep.iterations, rep.cost), (0, 1.0 + 4.0 + 4.0));
    }

    #[test]
    fn non_finite_start_is_an_error() {
        let mut problem = Shifted {
            target: vec![1.0, 2.0],
        };
        let err = minimize(
            &mut problem,
            &[f64::NAN, 0.0],
            &LmOptions::default(),
            |_| ControlFlow::Continue(()),
        );
        assert!(matches!(err, Err(crate::RsffdError::NonFiniteStart { .. })));
    }
}
