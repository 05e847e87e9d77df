//! Closest-point (foot-point) projection onto a curve.
//!
//! Minimises `d(t)² = ‖C(t) − P‖²`. Coarse sampling (a few samples per knot span) finds the
//! discrete local minima; each is refined by safeguarded Newton on the stationarity condition
//!
//! ```text
//! g(t) = C'(t)·(C(t) − P) = 0,     g'(t) = C''(t)·(C(t) − P) + ‖C'(t)‖²
//! ```
//!
//! inside the bracket of its neighbouring samples (bisection when a Newton step leaves it). The best
//! refined candidate wins. Open curves stay in their domain; periodic ones wrap into `[0, 1)`.

use crate::Vector;
use crate::curve::Curve;
use crate::tolerance::{NEWTON_MAX_ITERATIONS, PARAM_EPSILON, PROJECTION_SAMPLES_PER_SPAN};

/// The closest point of a curve to a query point.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Projection<const D: usize> {
    /// Curve parameter of the foot point (in the domain; periodic: in `[0, 1)`).
    pub t: f64,
    /// The foot point `C(t)`.
    pub point: Vector<D>,
    /// `‖C(t) − P‖`.
    pub distance: f64,
}

impl<const D: usize> Curve<D> {
    /// The closest point of the curve to `p` (see the module docs for the method). Does not
    /// allocate. A non-finite `p` gives `distance = NaN` at the domain start.
    ///
    /// ```
    /// use ffdkit_spline::{Curve2, Vector};
    /// let c = Curve2::clamped(1, vec![Vector::<2>::new(0.0, 0.0), Vector::<2>::new(4.0, 0.0)]).unwrap();
    /// let f = c.project(&Vector::<2>::new(1.0, 3.0));
    /// assert!((f.t - 0.25).abs() < 1e-12 && (f.distance - 3.0).abs() < 1e-12);
    /// ```
    pub fn project(&self, p: &Vector<D>) -> Projection<D> {
        let (a, b) = self.domain();
        if !p.iter().all(|c| c.is_finite()) {
            return Projection {
                t: a,
                point: self.eval(a),
                distance: f64::NAN,
            };
        }
        let m = PROJECTION_SAMPLES_PER_SPAN * self.knots().num_spans();
        let step = (b - a) / m as f64;
        let periodic = self.is_periodic();
        // Open: samples 0..=m (both ends); periodic: 0..m with wrapping neighbours.
        let count = if periodic { m } else { m + 1 };
        let d2 = |i: usize| (self.eval(a + step * i as f64) - p).norm_squared();
        let first = d2(0);
        let mut prev = if periodic { d2(count - 1) } else { first };
        let mut cur = first;
        let mut best = Projection {
            t: a,
            point: self.eval(a),
            distance: f64::INFINITY,
        };
        for i in 0..count {
            let next = match i + 1 {
                j if j < count => d2(j),
                _ if periodic => first,
                _ => cur,
            };
            if cur <= prev && cur <= next {
                let ti = a + step * i as f64;
                let lo = if periodic || i > 0 { ti - step } else { ti };
                let hi = if periodic || i + 1 < count {
                    ti + step
                } else {
                    ti
                };
                let t = self.refine(p, lo, hi, ti).0;
                let point = self.eval(t);
                let distance = (point - p).norm();
                if distance < best.distance {
                    let t = if periodic { t - t.floor() } else { t };
                    let t = if periodic && t >= 1.0 { 0.0 } else { t };
                    best = Projection { t, point, distance };
                }
            }
            (prev, cur) = (cur, next);
        }
        best
    }

    /// Safeguarded Newton for `g(t) = 0` on `[lo, hi]` starting at `t`: the last iterate, and
    /// whether it converged (`g = 0` or a step below the tolerance) within
    /// [`NEWTON_MAX_ITERATIONS`].
    fn refine(&self, p: &Vector<D>, lo: f64, hi: f64, t: f64) -> (f64, bool) {
        let refined = refine_by(|t| self.derivs(t), p, lo, hi, t, PARAM_EPSILON);
        (refined.t, refined.converged)
    }
}

/// The end of a [`refine_by`] run: the last iterate `t`, whether it converged, and the curve
/// point and derivative there, `C(t)` and `C'(t)`.
///
/// They are carried from the last evaluation at `s` over the last step `δ = t − s` by Taylor's
/// formula, `C(s) + δ C'(s) + δ²/2 C''(s)` and `C'(s) + δ C''(s)`: the step is below the
/// tolerance, so the remainders `‖C'''‖ |δ|³/6` and `‖C'''‖ δ²/2` are at the level of rounding
/// and no further evaluation is needed.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Refined<const D: usize> {
    /// The last iterate.
    pub t: f64,
    /// `g(t) = 0`, a Newton step below the tolerance (or below `t`'s rounding), or a bisection
    /// step below [`PARAM_EPSILON`], within [`NEWTON_MAX_ITERATIONS`].
    pub converged: bool,
    /// `C(t)`.
    pub point: Vector<D>,
    /// `C'(t)`.
    pub tangent: Vector<D>,
}

/// [`Curve::refine`] with the curve given by `derivs(t) = [C(t), C'(t), C''(t)]`, stopping
/// after a Newton step below `tol · (1 + |t|)` (a bisection step: below `PARAM_EPSILON`), or
/// when a Newton step towards a minimum no longer changes `t` (it is below `t`'s rounding; the
/// bracket test would take that for a step out of the bracket and bisect away from the root).
#[inline]
pub(crate) fn refine_by<const D: usize>(
    derivs: impl Fn(f64) -> [Vector<D>; 3],
    p: &Vector<D>,
    mut lo: f64,
    mut hi: f64,
    mut t: f64,
    tol: f64,
) -> Refined<D> {
    let mut last = derivs(t);
    for _ in 0..NEWTON_MAX_ITERATIONS {
        let [c, d1, d2] = last;
        let r = c - p;
        let g = d1.dot(&r);
        let h = d2.dot(&r) + d1.norm_squared();
        let newton = t - g / h;
        if g == 0.0 || (h > 0.0 && newton == t) {
            return Refined {
                t,
                converged: true,
                point: c,
                tangent: d1,
            };
        }
        if g > 0.0 {
            hi = t;
        } else {
            lo = t;
        }
        let is_newton = h > 0.0 && newton > lo && newton < hi;
        let next = if is_newton { newton } else { 0.5 * (lo + hi) };
        let limit = if is_newton { tol } else { PARAM_EPSILON };
        if (next - t).abs() <= limit * (1.0 + t.abs()) {
            let step = next - t;
            return Refined {
                t: next,
                converged: true,
                point: c + (d1 + d2 * (0.5 * step)) * step,
                tangent: d1 + d2 * step,
            };
        }
        t = next;
        last = derivs(t);
    }
    let [c, d1, _] = last;
    Refined {
        t,
        converged: false,
        point: c,
        tangent: d1,
    }
}

#[cfg(test)]
mod tests {
    use super::{PARAM_EPSILON, refine_by};
    use crate::{Curve2, Curve3, Vector};
    use approx::assert_relative_eq;

    fn wavy() -> Curve2 {
        let ctrl = (0..9)
            .map(|i| Vector::<2>::new(i as f64, if i % 2 == 0 { 0.0 } else { 1.5 }))
            .collect();
        Curve2::clamped(3, ctrl).unwrap()
    }

    /// A point offset along the normal at `t*` by less than the radius of curvature projects back
    /// to `t*`; the distance is no larger than a 200 001-sample brute-force minimum.
    #[test]
    fn projection_finds_the_foot_point_and_beats_brute_force() {
        let c = wavy();
        for k in 1..40 {
            let ts = k as f64 / 40.0;
            let [_, d1, d2] = c.derivs(ts);
            let normal = Vector::<2>::new(-d1.y, d1.x).normalize();
            let speed = d1.norm();
            let curvature = (d1.x * d2.y - d1.y * d2.x).abs() / speed.powi(3);
            // Offset on the convex side, a quarter of the radius of curvature (capped).
            let sign = if (d1.x * d2.y - d1.y * d2.x) > 0.0 {
                -1.0
            } else {
                1.0
            };
            let offset = (0.25 / curvature.max(1e-9)).min(0.1);
            let q = c.eval(ts) + normal * (sign * offset);
            let f = c.project(&q);
            assert_relative_eq!(f.t, ts, epsilon = 1e-10);
            assert_relative_eq!(f.distance, offset, epsilon = 1e-10);
            let brute = (0..=200_000)
                .map(|i| (c.eval(i as f64 / 200_000.0) - q).norm())
                .fold(f64::INFINITY, f64::min);
            assert!(f.distance <= brute + 1e-12);
        }
    }

    #[test]
    fn newton_stops_when_its_step_no_longer_changes_t() {
        // Points near the wavy curve, Newton started 1e-3 off the foot point, for both
        // tolerances in use. A converged iterate whose Newton step is below t's rounding used to
        // fail the bracket test and bisect away from the root, and take 30-odd evaluations to
        // come back (one start in a few dozen); now every run stops within a few evaluations,
        // converged, at the exact projection's parameter, with the curve point and derivative
        // there.
        let c = wavy();
        let mut worst = 0;
        for k in 0..2000 {
            let ts = 0.01 + 0.98 * k as f64 / 2000.0;
            let [point, d1, _] = c.derivs(ts);
            let normal = Vector::<2>::new(-d1.y, d1.x).normalize();
            let q = point + normal * (0.05 * ((k % 7) as f64 - 3.0) / 3.0);
            let exact = c.project(&q);
            for tol in [1e-7, PARAM_EPSILON] {
                let calls = std::cell::Cell::new(0);
                let found = refine_by(
                    |t| {
                        calls.set(calls.get() + 1);
                        c.derivs(t)
                    },
                    &q,
                    0.0,
                    1.0,
                    exact.t + if k % 2 == 0 { 1e-3 } else { -1e-3 },
                    tol,
                );
                assert!(found.converged);
                assert!(
                    (found.t - exact.t).abs() <= 1e-12,
                    "{q:?}: {} against {}",
                    found.t,
                    exact.t
                );
                let [p, d, _] = c.derivs(found.t);
                // Carried over the last step δ (≤ 2e-7 here): ‖C'''‖ δ²/2 relative to ‖C'‖.
                assert!((found.point - p).norm() <= 1e-13 * p.norm());
                assert!((found.tangent - d).norm() <= 1e-11 * d.norm(), "{tol}");
                worst = worst.max(calls.get());
            }
        }
        assert!(worst <= 6, "{worst} evaluations");
    }

    #[test]
    fn projection_of_a_non_finite_point_is_nan() {
        let f = wavy().project(&Vector::<2>::new(f64::NAN, 0.0));
        assert!(f.distance.is_nan());
    }

    #[test]
    fn projection_clamps_to_the_ends_of_open_curves() {
        let c = wavy();
        let f = c.project(&Vector::<2>::new(-3.0, -1.0));
        assert_eq!(f.t, 0.0);
        assert_eq!(f.point, Vector::<2>::new(0.0, 0.0));
        let f = c.project(&Vector::<2>::new(12.0, 0.0));
        assert_eq!(f.t, 1.0);
    }

    #[test]
    fn projection_onto_a_periodic_circle_wraps() {
        let n = 16;
        let ctrl = (0..n)
            .map(|i| {
                let a = i as f64 * std::f64::consts::TAU / n as f64;
                Vector::<3>::new(a.cos(), a.sin(), 0.0)
            })
            .collect();
        let c = Curve3::periodic(3, ctrl).unwrap();
        for k in 0..50 {
            let t = (k as f64 + 0.5) / 50.0;
            let q = c.eval(t) * 1.05 + Vector::<3>::new(0.0, 0.0, 0.01);
            let f = c.project(&q);
            assert!((0.0..1.0).contains(&f.t));
            // The near-circle is convex: the radial push keeps the foot point close to t.
            assert!((f.t - t).abs() < 0.02, "t = {t}, got {}", f.t);
            let brute = (0..100_000)
                .map(|i| (c.eval(i as f64 / 100_000.0) - q).norm())
                .fold(f64::INFINITY, f64::min);
            assert!(f.distance <= brute + 1e-12);
        }
    }
}
