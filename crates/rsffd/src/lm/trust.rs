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
use nalgebra::{DMatrix, DVector, Dyn};

/// Iterations of the `λ` search (MINPACK's 10).
const MAX_SEARCH: usize = 10;
/// Relative tolerance on `‖q‖ = Δ` (MINPACK's 0.1).
const RADIUS_TOL: f64 = 0.1;

/// A step of the scaled system and the Levenberg parameter that produced it.
pub(super) struct Step {
    /// The scaled step `q = D p / ‖r‖`.
    pub q: DVector<f64>,
    /// `λ` (0 for the Gauss–Newton step).
    pub lambda: f64,
}

/// `q(λ)` and the Cholesky factor it came from, or `None` if `Â + λI` is not numerically
/// positive definite or the step is not finite.
fn solve(a: &DMatrix<f64>, b: &DVector<f64>, lambda: f64) -> Option<(DVector<f64>, Cholesky<f64, Dyn>)> {
    let mut damped = a.clone();
    for k in 0..a.nrows() {
        damped[(k, k)] += lambda;
    }
    let chol = Cholesky::new(damped)?;
    let q = -chol.solve(b);
    q.iter().all(|v| v.is_finite()).then_some((q, chol))
}

/// The Newton correction `(φ/Δ) / ‖L⁻¹ q/‖q‖‖²` of `λ` at a step `q` of length `q_norm`.
fn correction(chol: &Cholesky<f64, Dyn>, q: &DVector<f64>, q_norm: f64, radius: f64) -> f64 {
    let w = chol
        .l_dirty()
        .solve_lower_triangular(&(q / q_norm))
        .map_or(f64::NAN, |w| w.norm_squared());
    (q_norm - radius) / radius / w
}

/// The step for trust radius `radius` (in the scaled units of `q`), starting the `λ` search
/// from `lambda` (the previous iteration's). `None` if no `λ` gives a finite step.
pub(super) fn levenberg_step(
    a: &DMatrix<f64>,
    b: &DVector<f64>,
    radius: f64,
    lambda: f64,
) -> Option<Step> {
    let b_norm = b.norm();
    // Gauss–Newton, and the lower bound on λ it gives when Â is positive definite.
    let (mut lower, mut phi) = (0.0, f64::INFINITY);
    if let Some((q, chol)) = solve(a, b, 0.0) {
        let q_norm = q.norm();
        phi = q_norm - radius;
        if phi <= RADIUS_TOL * radius {
            return Some(Step { q, lambda: 0.0 });
        }
        let l = correction(&chol, &q, q_norm, radius);
        if l.is_finite() {
            lower = l.max(0.0);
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
        let Some((q, chol)) = solve(a, b, lambda) else {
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
        let step = correction(&chol, &q, q_norm, radius);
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
    use super::levenberg_step;
    use approx::assert_relative_eq;
    use nalgebra::{DMatrix, DVector};

    #[test]
    fn gauss_newton_inside_the_radius_and_damped_step_on_it() {
        let a = DMatrix::from_row_slice(2, 2, &[1.0, 0.3, 0.3, 0.5]);
        let b = DVector::from_vec(vec![0.4, -0.2]);
        let gn = -a.clone().cholesky().unwrap().solve(&b);
        let step = levenberg_step(&a, &b, 2.0 * gn.norm(), 0.0).unwrap();
        assert_eq!(step.lambda, 0.0);
        assert_relative_eq!(step.q, gn, epsilon = 1e-14);
        // A radius a quarter of the Gauss–Newton length: the step has that length to 10 %, and
        // solves the damped system with the λ returned.
        let radius = 0.25 * gn.norm();
        let step = levenberg_step(&a, &b, radius, 0.0).unwrap();
        assert!(step.lambda > 0.0);
        assert!((step.q.norm() - radius).abs() <= 0.1 * radius, "{}", step.q.norm());
        let residual = (&a + DMatrix::identity(2, 2) * step.lambda) * &step.q + &b;
        assert!(residual.norm() < 1e-12);
    }

    #[test]
    fn singular_matrix_still_gives_a_step_on_the_radius() {
        // Rank one: Gauss–Newton does not exist.
        let a = DMatrix::from_row_slice(2, 2, &[1.0, 1.0, 1.0, 1.0]);
        let b = DVector::from_vec(vec![0.5, 0.5]);
        let step = levenberg_step(&a, &b, 0.1, 0.0).unwrap();
        assert!((step.q.norm() - 0.1).abs() <= 0.01, "{}", step.q.norm());
        assert!(step.q.dot(&b) < 0.0);
    }
}
