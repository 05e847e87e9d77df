//! The Levenberg–Marquardt step for a trust radius: Moré's `lmpar` [Moré 1978, §5] on the
//! column-scaled normal equations.
//!
//! In scaled variables `q = D p / ‖r‖` the step solves
//! ```text
//! (Â + λ I) q = −b̂            Â = ĴᵀĴ,  b̂ = Ĵᵀr̂,  Ĵ = J D⁻¹,  r̂ = r / ‖r‖
//! ```
//! and `λ ≥ 0` is chosen so that `φ(λ) = ‖q(λ)‖ − Δ` is within `0.1 Δ` of zero, or `λ = 0` when
//! the Gauss–Newton step is already shorter than `1.1 Δ`. `λ` follows the safeguarded Newton
//! iteration on `1/‖q(λ)‖` of [Moré 1978, Eq. 5.5], `λ⁺ = λ + (φ/Δ) / ‖L⁻¹ q/‖q‖‖²` with
//! `Â + λI = LLᵀ`, kept within bounds `[λ_l, λ_u]` that tighten as it goes.

use nalgebra::linalg::Cholesky;
use nalgebra::{DMatrix, DVector, Dyn, PermutationSequence};

/// Iterations of the `λ` search (MINPACK's 10).
const MAX_SEARCH: usize = 10;
/// Relative tolerance on `‖q‖ = Δ` (MINPACK's 0.1).
const RADIUS_TOL: f64 = 0.1;

/// The linearised, column-scaled problem `min ‖Ĵ q + r̂‖` at one point, factored once.
pub(super) enum ScaledSystem {
    /// The normal equations `Â = ĴᵀĴ`, `b̂ = Ĵᵀr̂` (for large sparse Jacobians: `Â` is `n × n`
    /// whatever `m`).
    Normal {
        /// `Â`.
        a: DMatrix<f64>,
        /// `b̂`.
        b: DVector<f64>,
    },
    /// `Ĵ P = Q R` by Householder QR with column pivoting (as MINPACK), with `c = Qᵀ r̂` (its
    /// first `n` entries). Used for small Jacobians: `R` keeps the accuracy that `Â = RᵀR`
    /// squares away, which matters near singular minimisers [Moré 1978, §3].
    Qr {
        /// The `n × n` upper-triangular `R`.
        r: DMatrix<f64>,
        /// The first `n` entries of `Qᵀ r̂`.
        c: DVector<f64>,
        /// The column permutation `P`.
        p: PermutationSequence<Dyn>,
    },
}

impl ScaledSystem {
    /// The QR form of a dense scaled Jacobian `Ĵ` (`m × n`) and scaled residuals `r̂`.
    pub(super) fn qr(j: DMatrix<f64>, r: &[f64]) -> Self {
        let n = j.ncols();
        let (j, mut c) = if j.nrows() >= n {
            (j, DVector::from_column_slice(r))
        } else {
            // Fewer residuals than parameters: pad with zero rows (zero residuals).
            let mut padded = DMatrix::zeros(n, n);
            padded.rows_mut(0, j.nrows()).copy_from(&j);
            let mut c = DVector::zeros(n);
            c.rows_mut(0, r.len()).copy_from_slice(r);
            (padded, c)
        };
        let qr = j.col_piv_qr();
        qr.q_tr_mul(&mut c);
        Self::Qr {
            r: qr.r(),
            c: c.rows(0, n).into_owned(),
            p: qr.p().clone(),
        }
    }

    /// `b̂ = Ĵᵀ r̂`, the scaled gradient.
    pub(super) fn gradient(&self) -> DVector<f64> {
        match self {
            Self::Normal { b, .. } => b.clone(),
            Self::Qr { r, c, p } => {
                let mut b = r.tr_mul(c);
                p.inv_permute_rows(&mut b);
                b
            }
        }
    }

    /// `‖Ĵ q‖²`, the model's quadratic term.
    pub(super) fn model(&self, q: &DVector<f64>) -> f64 {
        match self {
            Self::Normal { a, .. } => (a * q).dot(q).max(0.0),
            Self::Qr { r, p, .. } => {
                let mut z = q.clone();
                p.permute_rows(&mut z);
                (r * z).norm_squared()
            }
        }
    }

    /// The solution `q(λ)` of `(Â + λI) q = −b̂` and `‖L⁻¹ q/‖q‖‖²` for `LLᵀ = Â + λI` (the
    /// derivative term of the `λ` iteration); `None` if the system is numerically singular or
    /// the step not finite.
    fn solve(&self, lambda: f64) -> Option<(DVector<f64>, f64)> {
        let curvature = |l: &DMatrix<f64>, z: &DVector<f64>| {
            l.solve_lower_triangular(&(z / z.norm()))
                .map_or(f64::NAN, |w| w.norm_squared())
        };
        let (q, w) = match self {
            Self::Normal { a, b } => {
                let mut damped = a.clone();
                for k in 0..a.nrows() {
                    damped[(k, k)] += lambda;
                }
                let chol = Cholesky::new(damped)?;
                let q = -chol.solve(b);
                let w = curvature(&chol.l(), &q);
                (q, w)
            }
            Self::Qr { r, c, p } => {
                // In permuted variables z = Pᵀq: min ‖R z + c‖, damped by a second QR of
                // [R; √λ I] [Moré 1978, §3].
                let (z, r2) = if lambda == 0.0 {
                    (-r.solve_upper_triangular(c)?, r.clone())
                } else {
                    let n = r.nrows();
                    let mut stacked = DMatrix::zeros(2 * n, n);
                    stacked.rows_mut(0, n).copy_from(r);
                    stacked
                        .rows_mut(n, n)
                        .set_diagonal(&DVector::from_element(n, lambda.sqrt()));
                    let mut rhs = DVector::zeros(2 * n);
                    rhs.rows_mut(0, n).copy_from(c);
                    let qr = stacked.qr();
                    qr.q_tr_mul(&mut rhs);
                    let r2 = qr.r();
                    (-r2.solve_upper_triangular(&rhs.rows(0, n))?, r2)
                };
                let w = curvature(&r2.transpose(), &z);
                let mut q = z;
                p.inv_permute_rows(&mut q);
                (q, w)
            }
        };
        q.iter().all(|v| v.is_finite()).then_some((q, w))
    }
}

/// A step of the scaled system and the Levenberg parameter that produced it.
pub(super) struct Step {
    /// The scaled step `q = D p / ‖r‖`.
    pub q: DVector<f64>,
    /// `λ` (0 for the Gauss–Newton step).
    pub lambda: f64,
}

/// The Newton correction `(φ/Δ) / ‖L⁻¹ q/‖q‖‖²` of `λ` at a step of length `q_norm`.
fn correction(curvature: f64, q_norm: f64, radius: f64) -> f64 {
    (q_norm - radius) / radius / curvature
}

/// The step for trust radius `radius` (in the scaled units of `q`), starting the `λ` search
/// from `lambda` (the previous iteration's). `b_norm` is `‖b̂‖`. `None` if no `λ` gives a
/// finite step.
pub(super) fn levenberg_step(
    system: &ScaledSystem,
    b_norm: f64,
    radius: f64,
    lambda: f64,
) -> Option<Step> {
    // Gauss–Newton, and the lower bound on λ it gives when Â is positive definite.
    let (mut lower, mut phi) = (0.0, f64::INFINITY);
    if let Some((q, w)) = system.solve(0.0) {
        let q_norm = q.norm();
        phi = q_norm - radius;
        if phi <= RADIUS_TOL * radius {
            return Some(Step { q, lambda: 0.0 });
        }
        let bound = correction(w, q_norm, radius);
        if bound.is_finite() {
            lower = bound.max(0.0);
        }
    }
    let mut upper = b_norm / radius;
    if upper == 0.0 {
        upper = f64::MIN_POSITIVE / radius.min(RADIUS_TOL);
    }
    let mut lambda = lambda.clamp(lower, upper.max(lower));
    let mut best = None;
    for search in 1..=MAX_SEARCH {
        if lambda == 0.0 {
            lambda = f64::MIN_POSITIVE.max(1e-3 * upper);
        }
        let Some((q, w)) = system.solve(lambda) else {
            lower = lower.max(lambda);
            lambda = (10.0 * lambda).max(f64::EPSILON);
            continue;
        };
        let q_norm = q.norm();
        let previous = phi;
        phi = q_norm - radius;
        let done = phi.abs() <= RADIUS_TOL * radius
            || (lower == 0.0 && phi <= previous && previous < 0.0)
            || search == MAX_SEARCH;
        if done || q_norm == 0.0 {
            return Some(Step { q, lambda });
        }
        let step = correction(w, q_norm, radius);
        best = Some(Step { q, lambda });
        if phi > 0.0 {
            lower = lower.max(lambda);
        } else {
            upper = upper.min(lambda);
        }
        if !step.is_finite() {
            break;
        }
        lambda = lower.max(lambda + step);
    }
    best
}

#[cfg(test)]
mod tests {
    use super::{ScaledSystem, levenberg_step};
    use approx::assert_relative_eq;
    use nalgebra::{DMatrix, DVector};

    /// The normal-equation and QR forms of `min ‖J q + r‖`.
    fn both(j: &DMatrix<f64>, r: &[f64]) -> [ScaledSystem; 2] {
        let rv = DVector::from_column_slice(r);
        [
            ScaledSystem::Normal {
                a: j.transpose() * j,
                b: j.transpose() * &rv,
            },
            ScaledSystem::qr(j.clone(), r),
        ]
    }

    #[test]
    fn gauss_newton_inside_the_radius_and_damped_step_on_it() {
        let j = DMatrix::from_row_slice(3, 2, &[1.0, 0.3, 0.0, 0.5, 0.2, -0.4]);
        let r = [0.4, -0.2, 0.1];
        let a = j.transpose() * &j;
        let b = j.transpose() * DVector::from_column_slice(&r);
        let gn = -a.clone().cholesky().unwrap().solve(&b);
        for system in both(&j, &r) {
            assert_relative_eq!(system.gradient().as_slice(), b.as_slice(), epsilon = 1e-14);
            assert_relative_eq!(
                system.model(&gn),
                (&j * &gn).norm_squared(),
                epsilon = 1e-14
            );
            let step = levenberg_step(&system, b.norm(), 2.0 * gn.norm(), 0.0).unwrap();
            assert_eq!(step.lambda, 0.0);
            assert_relative_eq!(step.q.as_slice(), gn.as_slice(), epsilon = 1e-13);
            // A radius a quarter of the Gauss–Newton length: the step has that length to 10 %,
            // and solves the damped system with the λ returned.
            let radius = 0.25 * gn.norm();
            let step = levenberg_step(&system, b.norm(), radius, 0.0).unwrap();
            assert!(step.lambda > 0.0);
            assert!(
                (step.q.norm() - radius).abs() <= 0.1 * radius,
                "{}",
                step.q.norm()
            );
            let residual = (&a + DMatrix::identity(2, 2) * step.lambda) * &step.q + &b;
            assert!(residual.norm() < 1e-12, "{residual}");
        }
    }

    #[test]
    fn singular_matrix_still_gives_a_step_on_the_radius() {
        // Rank one: Gauss–Newton does not exist.
        let j = DMatrix::from_row_slice(2, 2, &[1.0, 1.0, 0.0, 0.0]);
        let r = [0.5, 0.3];
        for system in both(&j, &r) {
            let b = system.gradient();
            let step = levenberg_step(&system, b.norm(), 0.1, 0.0).unwrap();
            assert!((step.q.norm() - 0.1).abs() <= 0.01, "{}", step.q.norm());
            assert!(step.q.dot(&b) < 0.0);
        }
    }
}
