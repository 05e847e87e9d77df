//! Tensor-product B-spline surfaces `S: [a,b]×[c,d] → R^D` (usually `[0, 1]²`).
//!
//! ```text
//! S(u, v) = Σ_i Σ_j N_{i,p}(u) N_{j,q}(v) P_{i,j}        [VDM 2007, Eq. 2]
//! ```
//!
//! Control grid row-major: `ctrl[i * nv + j]`, `i` the u-index (`0 … nu − 1`), `j` the v-index.

use crate::Vector;
use crate::error::{SplineError, check_finite};
use crate::knots::{KnotVector, MAX_ORDER};

/// A tensor-product B-spline surface (clamps `(u, v)` into its domain).
#[derive(Debug, Clone, PartialEq)]
pub struct Surface<const D: usize> {
    ku: KnotVector,
    kv: KnotVector,
    ctrl: Vec<Vector<D>>,
}

/// A surface point and its partial derivatives up to second order.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SurfacePartials<const D: usize> {
    /// `S(u, v)`.
    pub s: Vector<D>,
    /// `∂S/∂u`.
    pub su: Vector<D>,
    /// `∂S/∂v`.
    pub sv: Vector<D>,
    /// `∂²S/∂u²`.
    pub suu: Vector<D>,
    /// `∂²S/∂u∂v`.
    pub suv: Vector<D>,
    /// `∂²S/∂v²`.
    pub svv: Vector<D>,
}

impl<const D: usize> Surface<D> {
    /// A surface on knot vectors `ku`, `kv` with `ku.num_basis() · kv.num_basis()` finite control
    /// points in row-major order (`ctrl[i * nv + j]`).
    pub fn new(ku: KnotVector, kv: KnotVector, ctrl: Vec<Vector<D>>) -> Result<Self, SplineError> {
        let expected = ku.num_basis() * kv.num_basis();
        if ctrl.len() != expected {
            return Err(SplineError::ControlPointCount {
                what: "surface",
                expected,
                got: ctrl.len(),
            });
        }
        check_finite("control point", &ctrl)?;
        Ok(Self { ku, kv, ctrl })
    }

    /// Knot vector in `u` (first grid index).
    pub fn knots_u(&self) -> &KnotVector {
        &self.ku
    }

    /// Knot vector in `v` (second grid index).
    pub fn knots_v(&self) -> &KnotVector {
        &self.kv
    }

    /// Control points, row-major `ctrl[i * nv + j]`.
    pub fn control_points(&self) -> &[Vector<D>] {
        &self.ctrl
    }

    /// Grid size `(nu, nv)`.
    pub fn grid(&self) -> (usize, usize) {
        (self.ku.num_basis(), self.kv.num_basis())
    }

    /// Visits the non-zero tensor basis products: `f(ctrl index, N_i(u)·N_j(v))`. No allocation.
    fn for_each_weight(&self, u: f64, v: f64, mut f: impl FnMut(usize, f64)) {
        let (u, su) = self.ku.locate(u);
        let (v, sv) = self.kv.locate(v);
        let (mut bu, mut bv) = ([0.0; MAX_ORDER], [0.0; MAX_ORDER]);
        self.ku.basis_into(su, u, &mut bu);
        self.kv.basis_into(sv, v, &mut bv);
        let (p, q, nv) = (self.ku.degree(), self.kv.degree(), self.kv.num_basis());
        for (a, wu) in bu.iter().enumerate().take(p + 1) {
            let row = (su - p + a) * nv + sv - q;
            for (b, wv) in bv.iter().enumerate().take(q + 1) {
                f(row + b, wu * wv);
            }
        }
    }

    /// `S(u, v)`; `(u, v)` clamped into the domain.
    pub fn eval(&self, u: f64, v: f64) -> Vector<D> {
        let mut acc = Vector::<D>::zeros();
        self.for_each_weight(u, v, |i, w| acc += self.ctrl[i] * w);
        acc
    }

    /// `S` and its first and second partial derivatives at `(u, v)`.
    pub fn partials(&self, u: f64, v: f64) -> SurfacePartials<D> {
        let (u, su) = self.ku.locate(u);
        let (v, sv) = self.kv.locate(v);
        let (mut du, mut dv) = ([[0.0; MAX_ORDER]; 3], [[0.0; MAX_ORDER]; 3]);
        self.ku.ders_into(su, u, &mut du);
        self.kv.ders_into(sv, v, &mut dv);
        let (p, q, nv) = (self.ku.degree(), self.kv.degree(), self.kv.num_basis());
        let z = Vector::<D>::zeros();
        let mut out = SurfacePartials {
            s: z,
            su: z,
            sv: z,
            suu: z,
            suv: z,
            svv: z,
        };
        let rows = self.ctrl[(su - p) * nv..].chunks(nv).take(p + 1);
        for (a, row) in rows.enumerate() {
            let (u0, u1, u2) = (du[0][a], du[1][a], du[2][a]);
            for (b, &c) in row[sv - q..=sv].iter().enumerate() {
                let (v0, v1, v2) = (dv[0][b], dv[1][b], dv[2][b]);
                out.s += c * (u0 * v0);
                out.su += c * (u1 * v0);
                out.sv += c * (u0 * v1);
                out.suu += c * (u2 * v0);
                out.suv += c * (u1 * v1);
                out.svv += c * (u0 * v2);
            }
        }
        out
    }

    /// The `(p + 1)(q + 1)` pairs `(index, N_i(u) N_j(v))` with `S(u, v) = Σ w · ctrl[index]`:
    /// one row of the constraint matrix of [`crate::Fairing::solve`].
    pub fn basis_weights(&self, u: f64, v: f64) -> Vec<(usize, f64)> {
        let mut out = Vec::with_capacity((self.ku.degree() + 1) * (self.kv.degree() + 1));
        self.for_each_weight(u, v, |i, w| out.push((i, w)));
        out
    }
}

impl Surface<2> {
    /// The identity map: control points at the Greville abscissae `P_{i,j} = (ξ_i, η_j)`, so
    /// `S(u, v) = (u, v)` exactly (linear precision of B-splines).
    ///
    /// ```
    /// use ffdkit_spline::{KnotVector, Surface};
    /// let s = Surface::identity(KnotVector::clamped(3, 7).unwrap(), KnotVector::clamped(2, 4).unwrap());
    /// let p = s.eval(0.3, 0.8);
    /// assert!((p.x - 0.3).abs() < 1e-15 && (p.y - 0.8).abs() < 1e-15);
    /// assert!((s.jacobian_det(0.3, 0.8) - 1.0).abs() < 1e-13);
    /// ```
    pub fn identity(ku: KnotVector, kv: KnotVector) -> Self {
        let (gu, gv) = (ku.greville(), kv.greville());
        let ctrl = gu
            .iter()
            .flat_map(|&x| gv.iter().map(move |&y| Vector::<2>::new(x, y)))
            .collect();
        Self { ku, kv, ctrl }
    }

    /// Jacobian determinant `det [S_u S_v] = x_u y_v − x_v y_u` of the planar map at `(u, v)`;
    /// negative where the map folds over.
    pub fn jacobian_det(&self, u: f64, v: f64) -> f64 {
        let d = self.partials(u, v);
        d.su.x * d.sv.y - d.sv.x * d.su.y
    }

    /// `(min det, u, v)` of [`Surface::jacobian_det`] over the `n × n` grid of equally spaced
    /// parameters covering the domain, ends included (`n` is raised to at least 2). A map is
    /// fold-free on that grid iff the minimum is positive.
    pub fn min_jacobian_det(&self, samples_per_axis: usize) -> (f64, f64, f64) {
        let n = samples_per_axis.max(2);
        let ((ua, ub), (va, vb)) = (self.ku.domain(), self.kv.domain());
        let mut best = (f64::INFINITY, ua, va);
        for i in 0..n {
            let u = ua + (ub - ua) * i as f64 / (n - 1) as f64;
            for j in 0..n {
                let v = va + (vb - va) * j as f64 / (n - 1) as f64;
                let det = self.jacobian_det(u, v);
                if det < best.0 {
                    best = (det, u, v);
                }
            }
        }
        best
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

    fn knots() -> (KnotVector, KnotVector) {
        (
            KnotVector::clamped(3, 6).unwrap(),
            KnotVector::new(2, vec![0.0, 0.0, 0.0, 0.3, 0.5, 0.5, 1.0, 1.0, 1.0]).unwrap(),
        )
    }

    /// `A(u, v) = M (u, v)ᵀ + c`.
    fn affine(u: f64, v: f64) -> Vector<2> {
        Vector::<2>::new(2.0 * u + 0.5 * v + 1.0, -0.3 * u + 1.5 * v - 2.0)
    }

    fn affine_surface() -> Surface<2> {
        let (ku, kv) = knots();
        let id = Surface::identity(ku.clone(), kv.clone());
        let ctrl = id
            .control_points()
            .iter()
            .map(|p| affine(p.x, p.y))
            .collect();
        Surface::new(ku, kv, ctrl).unwrap()
    }

    #[test]
    fn identity_reproduces_parameters_and_has_unit_jacobian() {
        let (ku, kv) = knots();
        let s = Surface::identity(ku, kv);
        for i in 0..=10 {
            for j in 0..=10 {
                let (u, v) = (i as f64 / 10.0, j as f64 / 10.0);
                assert_relative_eq!(s.eval(u, v).as_slice(), [u, v].as_slice(), epsilon = 1e-14);
                assert_relative_eq!(s.jacobian_det(u, v), 1.0, epsilon = 1e-13);
            }
        }
        assert_relative_eq!(s.min_jacobian_det(25).0, 1.0, epsilon = 1e-13);
    }

    #[test]
    fn affine_map_has_its_determinant_and_zero_second_derivatives() {
        let s = affine_surface();
        let det = 2.0 * 1.5 - 0.5 * -0.3;
        for (u, v) in [(0.1, 0.2), (0.5, 0.5), (0.93, 0.31), (1.0, 0.0)] {
            assert_relative_eq!(
                s.eval(u, v).as_slice(),
                affine(u, v).as_slice(),
                epsilon = 1e-13
            );
            assert_relative_eq!(s.jacobian_det(u, v), det, epsilon = 1e-12);
            let d = s.partials(u, v);
            assert_relative_eq!(d.su.as_slice(), [2.0, -0.3].as_slice(), epsilon = 1e-12);
            assert_relative_eq!(d.sv.as_slice(), [0.5, 1.5].as_slice(), epsilon = 1e-12);
            for z in [d.suu, d.suv, d.svv] {
                assert!(z.norm() < 1e-10, "{z:?}");
            }
        }
    }

    #[test]
    fn partials_match_central_differences() {
        let (ku, kv) = knots();
        let n = ku.num_basis() * kv.num_basis();
        let ctrl = (0..n)
            .map(|k| Vector::<3>::new((k as f64).sin(), (1.7 * k as f64).cos(), (k % 5) as f64))
            .collect();
        let s = Surface::new(ku, kv, ctrl).unwrap();
        let h = 1e-5;
        for (u, v) in [(0.21, 0.17), (0.62, 0.71), (0.4, 0.9)] {
            let d = s.partials(u, v);
            assert_relative_eq!(d.s.as_slice(), s.eval(u, v).as_slice(), epsilon = 1e-14);
            let fu = (s.eval(u + h, v) - s.eval(u - h, v)) / (2.0 * h);
            let fv = (s.eval(u, v + h) - s.eval(u, v - h)) / (2.0 * h);
            let fuv = (s.partials(u, v + h).su - s.partials(u, v - h).su) / (2.0 * h);
            let fuu = (s.partials(u + h, v).su - s.partials(u - h, v).su) / (2.0 * h);
            let fvv = (s.partials(u, v + h).sv - s.partials(u, v - h).sv) / (2.0 * h);
            for (a, b) in [
                (d.su, fu),
                (d.sv, fv),
                (d.suv, fuv),
                (d.suu, fuu),
                (d.svv, fvv),
            ] {
                assert_relative_eq!(
                    a.as_slice(),
                    b.as_slice(),
                    epsilon = 1e-6 * (1.0 + a.norm())
                );
            }
        }
    }

    /// `S(u, v) = (g(u), v)` with a non-monotone spline `g` folds where `g' < 0`; its Jacobian
    /// determinant is `g'(u)`.
    #[test]
    fn min_jacobian_det_catches_a_folded_map() {
        let (ku, kv) = (
            KnotVector::clamped(3, 6).unwrap(),
            KnotVector::clamped(3, 6).unwrap(),
        );
        let xs = [0.0, 0.5, 0.1, 0.6, 0.8, 1.0];
        let g = crate::Curve::<1>::new(
            ku.clone(),
            xs.iter().map(|&x| Vector::<1>::new(x)).collect(),
        )
        .unwrap();
        let gv = kv.greville();
        let ctrl = xs
            .iter()
            .flat_map(|&x| gv.iter().map(move |&y| Vector::<2>::new(x, y)))
            .collect();
        let s = Surface::new(ku, kv, ctrl).unwrap();
        let (det, u, v) = s.min_jacobian_det(50);
        assert!(det < 0.0, "min det {det}");
        assert_relative_eq!(det, g.derivs(u)[1].x, epsilon = 1e-12);
        assert_eq!(s.jacobian_det(u, v), det);
    }

    #[test]
    fn bad_grids_are_typed_errors() {
        let (ku, kv) = knots();
        assert!(matches!(
            Surface::new(ku.clone(), kv.clone(), vec![Vector::<2>::zeros(); 5]),
            Err(SplineError::ControlPointCount {
                expected: 36,
                got: 5,
                ..
            })
        ));
        let mut c = vec![Vector::<2>::zeros(); 36];
        c[7].x = f64::INFINITY;
        assert!(matches!(
            Surface::new(ku, kv, c),
            Err(SplineError::NonFinite { index: 7, .. })
        ));
    }
}
