//! Arc length of curves: `L(a, b) = ∫_a^b ‖C'(t)‖ dt`, by adaptive Gauss–Legendre quadrature on
//! each knot span (the integrand is smooth inside a span), to a relative accuracy of
//! [`ARC_LENGTH_RELATIVE`] per span.

use crate::curve::Curve;
use crate::quadrature::{gauss_legendre, integrate};
use crate::tolerance::{ARC_LENGTH_MAX_DEPTH, ARC_LENGTH_RELATIVE};

/// Points of the rule used on each (sub)interval.
const RULE_POINTS: usize = 10;

impl<const D: usize> Curve<D> {
    /// Total length of the curve over its domain (the whole loop for a periodic curve).
    pub fn arc_length(&self) -> f64 {
        let (a, b) = self.domain();
        self.arc_length_between(a, b)
    }

    /// Length of the arc from parameter `a` to `b`; negative when `a > b`. Open curves clamp
    /// both into the domain; periodic curves take unwrapped parameters, so `(0.9, 1.1)` is the
    /// arc across the seam and `(0, 2)` twice the loop.
    pub fn arc_length_between(&self, a: f64, b: f64) -> f64 {
        if a > b {
            return -self.arc_length_between(b, a);
        }
        let rule = gauss_legendre(RULE_POINTS);
        let speed = |t: f64| self.derivs(t)[1].norm();
        let cuts = self.span_cuts(a, b);
        cuts.windows(2)
            .map(|w| {
                let whole = integrate(&rule, w[0], w[1], speed);
                let tol = ARC_LENGTH_RELATIVE * whole.abs();
                adaptive(
                    &rule,
                    &speed,
                    (w[0], w[1]),
                    whole,
                    tol,
                    ARC_LENGTH_MAX_DEPTH,
                )
            })
            .sum()
    }

    /// `a`, the span break points strictly between `a` and `b`, and `b` (`a ≤ b`).
    fn span_cuts(&self, a: f64, b: f64) -> Vec<f64> {
        let mut cuts = Vec::new();
        if self.is_periodic() {
            let n = self.control_points().len() as f64;
            cuts.push(a);
            let mut k = (a * n).floor() + 1.0;
            while k / n < b {
                cuts.push(k / n);
                k += 1.0;
            }
            cuts.push(b);
        } else {
            let (lo, hi) = self.domain();
            let (a, b) = (a.clamp(lo, hi), b.clamp(lo, hi));
            cuts.push(a);
            cuts.extend(
                self.knots()
                    .breakpoints()
                    .into_iter()
                    .filter(|&k| k > a && k < b),
            );
            cuts.push(b);
        }
        cuts
    }
}

/// Bisects `[a, b]` until the two halves agree with the whole to `tol` (each half then gets
/// `tol / 2`, so the error bound of the pieces adds up to the span's).
fn adaptive(
    rule: &(Vec<f64>, Vec<f64>),
    f: &impl Fn(f64) -> f64,
    (a, b): (f64, f64),
    whole: f64,
    tol: f64,
    depth: usize,
) -> f64 {
    let m = 0.5 * (a + b);
    let left = integrate(rule, a, m, f);
    let right = integrate(rule, m, b, f);
    let both = left + right;
    if depth == 0 || (both - whole).abs() <= tol {
        return both;
    }
    adaptive(rule, f, (a, m), left, 0.5 * tol, depth - 1)
        + adaptive(rule, f, (m, b), right, 0.5 * tol, depth - 1)
}

#[cfg(test)]
mod tests {
    use crate::{Curve2, Curve3, Vector};
    use approx::assert_relative_eq;

    #[test]
    fn collinear_control_points_give_the_segment_length() {
        let d = Vector::<3>::new(1.0, 2.0, -2.0);
        let ctrl = [0.0, 0.1, 0.5, 0.6, 2.0, 3.0]
            .iter()
            .map(|&s| d * s)
            .collect();
        let c = Curve3::clamped(3, ctrl).unwrap();
        assert_relative_eq!(c.arc_length(), 9.0, max_relative = 1e-13);
    }

    /// The quadratic Bézier with control points (0,0), (½,0), (1,1) is the parabola (t, t²), whose
    /// length on [0, s] is `s√(1+4s²)/2 + asinh(2s)/4`.
    #[test]
    fn parabola_arc_length_matches_closed_form() {
        let c = Curve2::clamped(
            2,
            vec![
                Vector::<2>::new(0.0, 0.0),
                Vector::<2>::new(0.5, 0.0),
                Vector::<2>::new(1.0, 1.0),
            ],
        )
        .unwrap();
        let exact = |s: f64| s * (1.0 + 4.0 * s * s).sqrt() / 2.0 + (2.0 * s).asinh() / 4.0;
        assert_relative_eq!(c.arc_length(), exact(1.0), max_relative = 1e-13);
        assert_relative_eq!(
            c.arc_length_between(0.2, 0.7),
            exact(0.7) - exact(0.2),
            max_relative = 1e-13
        );
        assert_relative_eq!(
            c.arc_length_between(0.7, 0.2),
            exact(0.2) - exact(0.7),
            max_relative = 1e-13
        );
    }

    #[test]
    fn periodic_arc_lengths_add_up_across_the_seam() {
        let ctrl = (0..8)
            .map(|i| {
                let a = i as f64 * std::f64::consts::TAU / 8.0;
                Vector::<2>::new(2.0 * a.cos(), a.sin())
            })
            .collect();
        let c = Curve2::periodic(3, ctrl).unwrap();
        let total = c.arc_length();
        assert_relative_eq!(
            c.arc_length_between(0.0, 2.0),
            2.0 * total,
            max_relative = 1e-12
        );
        assert_relative_eq!(
            c.arc_length_between(0.9, 1.1),
            c.arc_length_between(0.9, 1.0) + c.arc_length_between(0.0, 0.1),
            max_relative = 1e-12
        );
    }

    /// The curve turns back inside its span (`‖C'‖` has a kink, adaptive bisection must
    /// converge onto it): the quadratic Bézier (0,0), (−⅓,0), (⅓,0) is `x(t) = t² − ⅔t`, whose
    /// length is `∫₀¹ |2t − ⅔| dt = 5/9` (the turn at `t = ⅓` is no bisection point).
    #[test]
    fn turning_back_inside_a_span_converges() {
        let ctrl = [0.0, -1.0 / 3.0, 1.0 / 3.0]
            .iter()
            .map(|&x| Vector::<2>::new(x, 0.0))
            .collect();
        let c = Curve2::clamped(2, ctrl).unwrap();
        assert_relative_eq!(c.arc_length(), 5.0 / 9.0, max_relative = 1e-12);
    }
}
