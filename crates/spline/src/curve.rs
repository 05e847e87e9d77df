//! B-spline curves in `R^D`, open (clamped or general knots) and closed (periodic, uniform).
//!
//! ```text
//! C(t) = Σ_i N_{i,p}(t) P_i            [RS-FFD, Eq. 2]
//! ```
//!
//! A periodic curve with `n` distinct control points uses the uniform knot vector
//! [`KnotVector::periodic`] and the wrapped control sequence `P_0 … P_{n−1}, P_0 … P_{p−1}`; its
//! parameter domain is `[0, 1)` and any `t` is wrapped modulo 1.

use crate::Vector;
use crate::error::{SplineError, check_finite};
use crate::knots::{KnotVector, MAX_ORDER};

/// A B-spline curve `C: [a, b] → R^D` (or `R/Z → R^D` when periodic).
#[derive(Debug, Clone, PartialEq)]
pub struct Curve<const D: usize> {
    knots: KnotVector,
    ctrl: Vec<Vector<D>>,
    periodic: bool,
}

/// A planar B-spline curve.
pub type Curve2 = Curve<2>;
/// A spatial B-spline curve.
pub type Curve3 = Curve<3>;

impl<const D: usize> Curve<D> {
    /// An open curve on `knots`; needs `knots.num_basis()` finite control points.
    pub fn new(knots: KnotVector, ctrl: Vec<Vector<D>>) -> Result<Self, SplineError> {
        if ctrl.len() != knots.num_basis() {
            return Err(SplineError::ControlPointCount {
                what: "curve",
                expected: knots.num_basis(),
                got: ctrl.len(),
            });
        }
        check_finite("control point", &ctrl)?;
        Ok(Self {
            knots,
            ctrl,
            periodic: false,
        })
    }

    /// An open curve on the clamped (open-uniform) knot vector [`KnotVector::clamped`]; it starts
    /// at `ctrl[0]` and ends at `ctrl[n−1]`.
    ///
    /// ```
    /// use ffdkit_spline::{Curve2, Vector};
    /// let c = Curve2::clamped(1, vec![Vector::<2>::new(0.0, 0.0), Vector::<2>::new(2.0, 0.0)]).unwrap();
    /// assert_eq!(c.eval(0.25), Vector::<2>::new(0.5, 0.0));
    /// ```
    pub fn clamped(degree: usize, ctrl: Vec<Vector<D>>) -> Result<Self, SplineError> {
        Self::new(KnotVector::clamped(degree, ctrl.len())?, ctrl)
    }

    /// A closed uniform curve through the `n ≥ p + 1` control points `ctrl` (not repeated);
    /// domain `[0, 1)`, parameters wrap modulo 1. The curve is `C^{p−1}` everywhere.
    pub fn periodic(degree: usize, ctrl: Vec<Vector<D>>) -> Result<Self, SplineError> {
        let knots = KnotVector::periodic(degree, ctrl.len())?;
        check_finite("control point", &ctrl)?;
        Ok(Self {
            knots,
            ctrl,
            periodic: true,
        })
    }

    /// Whether the curve is closed (periodic).
    pub fn is_periodic(&self) -> bool {
        self.periodic
    }

    /// Degree `p` (order `p + 1`).
    pub fn degree(&self) -> usize {
        self.knots.degree()
    }

    /// The knot vector (for a periodic curve: the extended uniform one, see [`KnotVector::periodic`]).
    pub fn knots(&self) -> &KnotVector {
        &self.knots
    }

    /// Control points (periodic: the `n` distinct ones).
    pub fn control_points(&self) -> &[Vector<D>] {
        &self.ctrl
    }

    /// Replaces the control points by as many new, finite ones.
    pub fn set_control_points(&mut self, ctrl: Vec<Vector<D>>) -> Result<(), SplineError> {
        if ctrl.len() != self.ctrl.len() {
            return Err(SplineError::ControlPointCount {
                what: "set_control_points",
                expected: self.ctrl.len(),
                got: ctrl.len(),
            });
        }
        check_finite("control point", &ctrl)?;
        self.ctrl = ctrl;
        Ok(())
    }

    /// Parameter domain: `[τ_p, τ_{m−p−1}]` (open) or `(0, 1)` meaning `[0, 1)` (periodic).
    pub fn domain(&self) -> (f64, f64) {
        self.knots.domain()
    }

    /// Wraps (periodic) or clamps (open) `t`, returning it with its knot span.
    fn locate(&self, t: f64) -> (f64, usize) {
        if self.periodic {
            let w = t - t.floor();
            // `t − floor(t)` can round up to 1.0 for tiny negative t.
            self.knots.locate(if w >= 1.0 { 0.0 } else { w })
        } else {
            self.knots.locate(t)
        }
    }

    /// Control point index of basis function `i` (wrapped for periodic curves; `i < 2n` always).
    #[inline]
    fn index(&self, i: usize) -> usize {
        if i >= self.ctrl.len() {
            i - self.ctrl.len()
        } else {
            i
        }
    }

    /// The curve point `C(t) = Σ N_{i,p}(t) P_i`; open curves clamp `t` into the domain.
    /// Does not allocate.
    pub fn eval(&self, t: f64) -> Vector<D> {
        let (t, span) = self.locate(t);
        let mut n = [0.0; MAX_ORDER];
        self.knots.basis_into(span, t, &mut n);
        let first = span - self.degree();
        let mut acc = Vector::<D>::zeros();
        for (j, w) in n.iter().enumerate().take(self.degree() + 1) {
            acc += self.ctrl[self.index(first + j)] * *w;
        }
        acc
    }

    /// `[C(t), C'(t), C''(t)]`, derivatives with respect to `t`. Does not allocate.
    pub fn derivs(&self, t: f64) -> [Vector<D>; 3] {
        let mut ders = [[0.0; MAX_ORDER]; 3];
        let (t, span) = self.locate(t);
        self.knots.ders_into(span, t, &mut ders);
        let first = span - self.degree();
        let mut out = [Vector::<D>::zeros(); 3];
        for (o, row) in out.iter_mut().zip(&ders) {
            for (j, w) in row.iter().enumerate().take(self.degree() + 1) {
                *o += self.ctrl[self.index(first + j)] * *w;
            }
        }
        out
    }

    /// The `k`-th derivative `C^{(k)}(t)` (zero for `k > p`).
    pub fn derivative(&self, t: f64, k: usize) -> Vector<D> {
        if k > self.degree() {
            return Vector::<D>::zeros();
        }
        let mut ders = [[0.0; MAX_ORDER]; MAX_ORDER];
        let (t, span) = self.locate(t);
        self.knots.ders_into(span, t, &mut ders);
        let first = span - self.degree();
        (0..=self.degree()).fold(Vector::<D>::zeros(), |acc, j| {
            acc + self.ctrl[self.index(first + j)] * ders[k][j]
        })
    }

    /// The `p + 1` pairs `(i, w)` with `C(t) = Σ w · ctrl[i]` (indices wrapped for periodic curves,
    /// all distinct). One row of the collocation matrix used by fitting.
    pub fn basis_weights(&self, t: f64) -> Vec<(usize, f64)> {
        let (t, span) = self.locate(t);
        let mut n = [0.0; MAX_ORDER];
        self.knots.basis_into(span, t, &mut n);
        let first = span - self.degree();
        (0..=self.degree())
            .map(|j| (self.index(first + j), n[j]))
            .collect()
    }

    /// The `k`-th of `n` equally spaced parameters: open `a + (b − a)·k/(n − 1)` (both ends
    /// included), periodic `k / n` (end excluded).
    pub fn sample_param(&self, k: usize, n: usize) -> f64 {
        let (a, b) = self.domain();
        if self.periodic {
            k as f64 / n as f64
        } else if n < 2 {
            a
        } else {
            a + (b - a) * k as f64 / (n - 1) as f64
        }
    }

    /// `n` curve points at the parameters [`Curve::sample_param`]`(k, n)`, `k = 0 … n − 1`.
    pub fn sample(&self, n: usize) -> Vec<Vector<D>> {
        (0..n).map(|k| self.eval(self.sample_param(k, n))).collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

    fn v3(x: f64, y: f64, z: f64) -> Vector<3> {
        Vector::<3>::new(x, y, z)
    }

    /// A clamped cubic with 4 control points is the cubic Bézier curve:
    /// `B(t) = (1−t)³P0 + 3(1−t)²t P1 + 3(1−t)t² P2 + t³ P3`.
    #[test]
    fn clamped_cubic_with_four_points_is_bezier() {
        let p = [
            v3(0.0, 0.0, 0.0),
            v3(1.0, 2.0, 0.5),
            v3(3.0, -1.0, 2.0),
            v3(4.0, 1.0, -1.0),
        ];
        let c = Curve3::clamped(3, p.to_vec()).unwrap();
        for k in 0..=20 {
            let t = k as f64 / 20.0;
            let s = 1.0 - t;
            let b = p[0] * s.powi(3)
                + p[1] * (3.0 * s * s * t)
                + p[2] * (3.0 * s * t * t)
                + p[3] * t.powi(3);
            let db = (p[1] - p[0]) * (3.0 * s * s)
                + (p[2] - p[1]) * (6.0 * s * t)
                + (p[3] - p[2]) * (3.0 * t * t);
            let ddb =
                (p[2] - p[1] * 2.0 + p[0]) * (6.0 * s) + (p[3] - p[2] * 2.0 + p[1]) * (6.0 * t);
            let [c0, c1, c2] = c.derivs(t);
            assert_relative_eq!(c.eval(t).as_slice(), b.as_slice(), epsilon = 1e-14);
            assert_relative_eq!(c0.as_slice(), b.as_slice(), epsilon = 1e-14);
            assert_relative_eq!(c1.as_slice(), db.as_slice(), epsilon = 1e-13);
            assert_relative_eq!(c2.as_slice(), ddb.as_slice(), epsilon = 1e-12);
            assert_relative_eq!(
                c.derivative(t, 3).as_slice(),
                ((p[3] - p[2] * 3.0 + p[1] * 3.0 - p[0]) * 6.0).as_slice(),
                epsilon = 1e-12
            );
            assert_eq!(c.derivative(t, 4), Vector::<3>::zeros());
        }
    }

    #[test]
    fn periodic_curve_wraps_and_is_smooth_across_the_seam() {
        let ctrl: Vec<Vector<2>> = (0..7)
            .map(|i| {
                let a = i as f64;
                Vector::<2>::new(a.cos() * (1.0 + 0.1 * a), (2.0 * a).sin())
            })
            .collect();
        let c = Curve2::periodic(3, ctrl).unwrap();
        assert!(c.is_periodic());
        assert_relative_eq!(
            c.eval(0.3).as_slice(),
            c.eval(1.3).as_slice(),
            epsilon = 1e-14
        );
        assert_relative_eq!(
            c.eval(0.3).as_slice(),
            c.eval(-0.7).as_slice(),
            epsilon = 1e-14
        );
        let [a0, a1, a2] = c.derivs(1.0 - 1e-12);
        let [b0, b1, b2] = c.derivs(0.0);
        assert_relative_eq!(a0.as_slice(), b0.as_slice(), epsilon = 1e-9);
        assert_relative_eq!(a1.as_slice(), b1.as_slice(), epsilon = 1e-7);
        assert_relative_eq!(a2.as_slice(), b2.as_slice(), epsilon = 1e-5);
        let w = c.basis_weights(0.95);
        let mut idx: Vec<usize> = w.iter().map(|&(i, _)| i).collect();
        idx.sort_unstable();
        idx.dedup();
        assert_eq!(idx.len(), 4);
        let recon = w.iter().fold(Vector::<2>::zeros(), |a, &(i, x)| {
            a + c.control_points()[i] * x
        });
        assert_relative_eq!(recon.as_slice(), c.eval(0.95).as_slice(), epsilon = 1e-14);
    }

    #[test]
    fn sample_includes_ends_for_open_and_excludes_for_periodic() {
        let pts = vec![v3(0.0, 0.0, 0.0), v3(1.0, 0.0, 0.0), v3(2.0, 1.0, 0.0)];
        let open = Curve3::clamped(2, pts.clone()).unwrap();
        let s = open.sample(5);
        assert_eq!(s.len(), 5);
        assert_eq!(s[0], pts[0]);
        assert_eq!(s[4], pts[2]);
        let closed = Curve3::periodic(2, pts).unwrap();
        let s = closed.sample(4);
        assert_eq!(s[1], closed.eval(0.25));
        assert_eq!(s[3], closed.eval(0.75));
    }

    #[test]
    fn bad_control_points_are_typed_errors() {
        let k = KnotVector::clamped(3, 5).unwrap();
        assert!(matches!(
            Curve3::new(k, vec![v3(0.0, 0.0, 0.0); 4]),
            Err(SplineError::ControlPointCount {
                expected: 5,
                got: 4,
                ..
            })
        ));
        let mut bad = vec![v3(0.0, 0.0, 0.0); 4];
        bad[2].y = f64::NAN;
        assert!(matches!(
            Curve3::clamped(3, bad.clone()),
            Err(SplineError::NonFinite { index: 2, .. })
        ));
        let mut c = Curve3::clamped(3, vec![v3(0.0, 0.0, 0.0); 4]).unwrap();
        assert!(c.set_control_points(bad).is_err());
        assert!(c.set_control_points(vec![v3(1.0, 0.0, 0.0); 3]).is_err());
        assert!(matches!(
            Curve3::periodic(3, vec![v3(0.0, 0.0, 0.0); 3]),
            Err(SplineError::TooFewControlPoints { .. })
        ));
    }
}
