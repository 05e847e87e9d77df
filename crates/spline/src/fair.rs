//! Thin-plate fairing of tensor-product surfaces with interpolation constraints.
//!
//! The fairing energy of `S = Σ P_{ij} N_i(u) N_j(v)` [VDM 2007, Eq. 4]
//!
//! ```text
//! E(S) = ∫∫ ν1 ‖S_uu‖² + ν2 ‖S_uv‖² + ν3 ‖S_vv‖² du dv = Σ_d x_dᵀ G x_d
//! G = ν1 U₂ ⊗ V₀ + ν2 U₁ ⊗ V₁ + ν3 U₀ ⊗ V₂,   U_k[i][l] = ∫ N_i^{(k)} N_l^{(k)} du  (V_k likewise)
//! ```
//!
//! is a quadratic form in each coordinate column `x_d` of the control grid (row-major,
//! `x[i * nv + j]`). The 1D Gram matrices are integrated exactly by `(p + 1)`-point Gauss–Legendre
//! per knot span (integrands of degree ≤ 2p).
//!
//! [`Fairing::solve`] minimises `E` subject to `S(u_k, v_k) = Q_k`, i.e. `C x_d = q_d` with
//! `C[k][i·nv + j] = N_i(u_k) N_j(v_k)`, through the KKT (Lagrange) system [VDM 2007, Eq. 5]
//!
//! ```text
//! [ G  Cᵀ ] [ x_d ]   [ 0   ]
//! [ C  0  ] [ μ_d ] = [ q_d ]        (one LU factorisation for all D coordinates)
//! ```
//!
//! When `C` has more rows than columns or is numerically rank-deficient (duplicated, conflicting
//! or nearly dependent constraints; tolerance [`CONSTRAINT_RANK_RELATIVE`]) it falls back to least
//! squares plus fairing, `(G + w CᵀC) x_d = w Cᵀ q_d`.

use nalgebra::{DMatrix, SymmetricEigen};

use crate::Vector;
use crate::error::{SplineError, check_finite};
use crate::fit::numerical_rank;
use crate::knots::{KnotVector, MAX_ORDER};
use crate::quadrature::gauss_legendre;
use crate::surface::Surface;
use crate::tolerance::{CONSTRAINT_RANK_RELATIVE, FALLBACK_DATA_WEIGHT, RANK_RELATIVE};

/// Precomputed fairing energy of one control grid; solve many constraint sets against it.
#[derive(Debug, Clone)]
pub struct Fairing {
    ku: KnotVector,
    kv: KnotVector,
    nu: [f64; 3],
    gram: DMatrix<f64>,
    /// Columns span the zero-energy control grids (`N × k`).
    null_space: DMatrix<f64>,
}

/// How [`Fairing::solve`] obtained its surface.
#[derive(Debug, Clone, PartialEq)]
pub enum SolvePath {
    /// Exact interpolation through the KKT system.
    Kkt,
    /// Least squares plus fairing, `(G + weight · CᵀC) x = weight · Cᵀ q`.
    LeastSquares {
        /// Why the KKT system was not used.
        reason: String,
        /// The data weight used.
        weight: f64,
    },
}

/// Result of [`Fairing::solve`].
#[derive(Debug, Clone)]
pub struct FairSolution<const D: usize> {
    /// The fair surface.
    pub surface: Surface<D>,
    /// Which solver produced it.
    pub path: SolvePath,
    /// `max_k ‖S(u_k, v_k) − Q_k‖` (units of the targets).
    pub max_residual: f64,
    /// Fairing energy `E(S)`.
    pub energy: f64,
}

/// `[U₀, U₁, U₂]`, `U_k[i][l] = ∫ N_i^{(k)} N_l^{(k)}` over the domain, exact.
fn gram_1d(k: &KnotVector) -> [DMatrix<f64>; 3] {
    let (n, p) = (k.num_basis(), k.degree());
    let (nodes, weights) = gauss_legendre(p + 1);
    let mut mats = [
        DMatrix::zeros(n, n),
        DMatrix::zeros(n, n),
        DMatrix::zeros(n, n),
    ];
    let mut ders = [[0.0; MAX_ORDER]; 3];
    for w in k.breakpoints().windows(2) {
        let (half, mid) = (0.5 * (w[1] - w[0]), 0.5 * (w[0] + w[1]));
        for (x, wt) in nodes.iter().zip(&weights) {
            let (t, span) = k.locate(mid + half * x);
            k.ders_into(span, t, &mut ders);
            let first = span - p;
            for (mat, row) in mats.iter_mut().zip(&ders) {
                for a in 0..=p {
                    for b in 0..=p {
                        mat[(first + a, first + b)] += wt * half * row[a] * row[b];
                    }
                }
            }
        }
    }
    mats
}

impl Fairing {
    /// Precomputes the Gram matrix `G` of the energy with weights `nu = [ν1, ν2, ν3]` (≥ 0;
    /// [VDM 2007] uses `[1, 2, 1]`) and its zero-energy space (the affine maps when all `ν > 0`).
    pub fn new(ku: KnotVector, kv: KnotVector, nu: [f64; 3]) -> Self {
        let [u0, u1, u2] = gram_1d(&ku);
        let [v0, v1, v2] = gram_1d(&kv);
        let nv = kv.num_basis();
        let n = ku.num_basis() * nv;
        let gram = DMatrix::from_fn(n, n, |r, c| {
            let (i, j, k, l) = (r / nv, r % nv, c / nv, c % nv);
            nu[0] * u2[(i, k)] * v0[(j, l)]
                + nu[1] * u1[(i, k)] * v1[(j, l)]
                + nu[2] * u0[(i, k)] * v2[(j, l)]
        });
        let null_space = if nu.iter().all(|&x| x > 0.0) {
            // Zero energy ⇔ S_uu = S_uv = S_vv = 0 ⇔ S affine: spanned by 1, u, v (Greville).
            let (gu, gv) = (ku.greville(), kv.greville());
            DMatrix::from_fn(n, 3, |r, c| [1.0, gu[r / nv], gv[r % nv]][c])
        } else {
            let eig = SymmetricEigen::new(gram.clone());
            let top = eig.eigenvalues.amax();
            let cols: Vec<usize> = (0..n)
                .filter(|&i| eig.eigenvalues[i] <= RANK_RELATIVE * top)
                .collect();
            DMatrix::from_fn(n, cols.len(), |r, c| eig.eigenvectors[(r, cols[c])])
        };
        Self {
            ku,
            kv,
            nu,
            gram,
            null_space,
        }
    }

    /// The knot vector in `u`.
    pub fn knots_u(&self) -> &KnotVector {
        &self.ku
    }

    /// The knot vector in `v`.
    pub fn knots_v(&self) -> &KnotVector {
        &self.kv
    }

    /// The weights `[ν1, ν2, ν3]`.
    pub fn weights(&self) -> [f64; 3] {
        self.nu
    }

    /// The `N × N` Gram matrix `G` (`N = nu · nv`, row-major grid index), symmetric positive
    /// semi-definite.
    pub fn energy_matrix(&self) -> &DMatrix<f64> {
        &self.gram
    }

    /// `E(S) = Σ_d x_dᵀ G x_d` for a surface on this grid.
    ///
    /// # Panics
    /// If `s` has a different number of control points than this grid (a programming error).
    pub fn energy<const D: usize>(&self, s: &Surface<D>) -> f64 {
        let ctrl = s.control_points();
        assert_eq!(
            ctrl.len(),
            self.gram.nrows(),
            "surface grid differs from the fairing grid"
        );
        (0..D)
            .map(|d| {
                let x = nalgebra::DVector::from_iterator(ctrl.len(), ctrl.iter().map(|p| p[d]));
                x.dot(&(&self.gram * &x))
            })
            .sum()
    }

    /// Minimises the fairing energy subject to `S(u_k, v_k) = Q_k` (`params[k] = (u_k, v_k)`,
    /// `targets[k] = Q_k`) through the KKT system; falls back to least squares plus fairing (and
    /// says why in [`SolvePath`]) when there are more constraints than control points or the
    /// constraint matrix is numerically rank-deficient (duplicated, conflicting or nearly dependent
    /// constraints, see [`CONSTRAINT_RANK_RELATIVE`]).
    ///
    /// Errors: length mismatch, non-finite input, or constraints that leave a zero-energy map
    /// undetermined (for `ν > 0`: fewer than three constraints not on one line).
    ///
    /// ```
    /// use ffdkit_spline::{Fairing, KnotVector, SolvePath, Vector};
    /// let k = KnotVector::clamped(3, 6).unwrap();
    /// let fair = Fairing::new(k.clone(), k, [1.0, 2.0, 1.0]);
    /// // Constraints taken from the affine map (u, v) ↦ (2u + 1, u + v).
    /// let params = [(0.1, 0.2), (0.8, 0.3), (0.4, 0.9), (0.6, 0.6)];
    /// let targets: Vec<Vector<2>> =
    ///     params.iter().map(|&(u, v)| Vector::<2>::new(2.0 * u + 1.0, u + v)).collect();
    /// let sol = fair.solve(&params, &targets).unwrap();
    /// assert_eq!(sol.path, SolvePath::Kkt);
    /// assert!(sol.max_residual < 1e-12 && sol.energy.abs() < 1e-9);
    /// assert!((sol.surface.eval(0.5, 0.5) - Vector::<2>::new(2.0, 1.0)).norm() < 1e-10);
    /// ```
    pub fn solve<const D: usize>(
        &self,
        params: &[(f64, f64)],
        targets: &[Vector<D>],
    ) -> Result<FairSolution<D>, SplineError> {
        if targets.len() != params.len() {
            return Err(SplineError::LengthMismatch {
                what: "fairing targets (one per parameter pair)",
                expected: params.len(),
                got: targets.len(),
            });
        }
        if let Some(index) = params
            .iter()
            .position(|(u, v)| !(u.is_finite() && v.is_finite()))
        {
            return Err(SplineError::NonFinite {
                what: "constraint parameter",
                index,
            });
        }
        check_finite("target", targets)?;
        let c = self.constraint_matrix(params);
        let q = DMatrix::<f64>::from_fn(params.len(), D, |k, d| targets[k][d]);
        self.check_zero_energy_pinned(&c)?;
        let (x, path) = match fallback_reason(&c) {
            None => (self.solve_kkt(&c, &q)?, SolvePath::Kkt),
            Some(reason) => {
                let (x, weight) = self.solve_least_squares(&c, &q)?;
                (x, SolvePath::LeastSquares { reason, weight })
            }
        };
        let n = c.ncols();
        let surface = Surface::new(
            self.ku.clone(),
            self.kv.clone(),
            (0..n)
                .map(|i| Vector::<D>::from_fn(|d, _| x[(i, d)]))
                .collect(),
        )?;
        let max_residual = params
            .iter()
            .zip(targets)
            .map(|(&(u, v), t)| (surface.eval(u, v) - t).norm())
            .fold(0.0, f64::max);
        let energy = self.energy(&surface);
        Ok(FairSolution {
            surface,
            path,
            max_residual,
            energy,
        })
    }

    /// `C[k][i·nv + j] = N_i(u_k) N_j(v_k)`, shape `f × N`.
    fn constraint_matrix(&self, params: &[(f64, f64)]) -> DMatrix<f64> {
        let n = self.gram.nrows();
        let template = Surface::new(
            self.ku.clone(),
            self.kv.clone(),
            vec![Vector::<1>::zeros(); n],
        )
        .expect("a zero grid on valid knot vectors");
        let mut c = DMatrix::<f64>::zeros(params.len(), n);
        for (k, &(u, v)) in params.iter().enumerate() {
            for (i, w) in template.basis_weights(u, v) {
                c[(k, i)] += w;
            }
        }
        c
    }

    /// Errors unless the constraints determine every zero-energy map: `C · Z` of full column rank.
    fn check_zero_energy_pinned(&self, c: &DMatrix<f64>) -> Result<(), SplineError> {
        let k = self.null_space.ncols();
        let pinned = if k == 0 || c.nrows() == 0 {
            0
        } else {
            numerical_rank(&(c * &self.null_space).svd(false, false), RANK_RELATIVE)
        };
        if pinned < k {
            return Err(SplineError::SingularSystem {
                what: "fairing solve",
                remedy: "the constraints leave a zero-energy (affine) map free; add at least \
                         three constraints that do not lie on one line",
            });
        }
        Ok(())
    }

    /// KKT solve with `G` scaled to unit max entry (`C` has entries in `[0, 1]`).
    fn solve_kkt(&self, c: &DMatrix<f64>, q: &DMatrix<f64>) -> Result<DMatrix<f64>, SplineError> {
        let (n, f, d) = (self.gram.nrows(), c.nrows(), q.ncols());
        // ν = 0 gives G = 0: nothing to scale.
        let scale = if self.gram.amax() > 0.0 {
            self.gram.amax()
        } else {
            1.0
        };
        let mut k = DMatrix::<f64>::zeros(n + f, n + f);
        k.view_mut((0, 0), (n, n)).copy_from(&(&self.gram / scale));
        k.view_mut((n, 0), (f, n)).copy_from(c);
        k.view_mut((0, n), (n, f)).copy_from(&c.transpose());
        let mut rhs = DMatrix::<f64>::zeros(n + f, d);
        rhs.view_mut((n, 0), (f, d)).copy_from(q);
        let sol = k.lu().solve(&rhs).ok_or(SplineError::SingularSystem {
            what: "fairing KKT system",
            remedy: "spread the constraints over the domain",
        })?;
        Ok(sol.rows(0, n).into_owned())
    }

    /// `(G / w + CᵀC) x = Cᵀ q` with `w = FALLBACK_DATA_WEIGHT · trace(G) / trace(CᵀC)`
    /// (`w = 1` when `G = 0`).
    fn solve_least_squares(
        &self,
        c: &DMatrix<f64>,
        q: &DMatrix<f64>,
    ) -> Result<(DMatrix<f64>, f64), SplineError> {
        let ctc = c.transpose() * c;
        // G = 0 (ν = 0): plain least squares, any positive weight.
        let trace_g = self.gram.trace();
        let weight = if trace_g > 0.0 {
            FALLBACK_DATA_WEIGHT * trace_g / ctc.trace()
        } else {
            1.0
        };
        let a = &self.gram / weight + ctc;
        let chol = a.cholesky().ok_or(SplineError::SingularSystem {
            what: "fairing least squares",
            remedy: "spread the constraints over the domain",
        })?;
        Ok((chol.solve(&(c.transpose() * q)), weight))
    }
}

/// Why the KKT system cannot be used for constraint matrix `c` (`f × N`), if it cannot: more
/// constraints than control points, or numerical rank below `f` at [`CONSTRAINT_RANK_RELATIVE`].
fn fallback_reason(c: &DMatrix<f64>) -> Option<String> {
    let (f, n) = c.shape();
    if f > n {
        return Some(format!("{f} constraints exceed the {n} control points"));
    }
    let rank = numerical_rank(&c.clone().svd(false, false), CONSTRAINT_RANK_RELATIVE);
    (rank < f).then(|| {
        format!(
            "constraint matrix has rank {rank} < {f} constraints \
             (duplicated, conflicting or nearly dependent)"
        )
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::quadrature::integrate;
    use approx::assert_relative_eq;
    use rand::{RngExt, SeedableRng};
    use rand_chacha::ChaCha8Rng;

    const NU: [f64; 3] = [1.0, 2.0, 1.0];

    fn grid(n: usize) -> (KnotVector, KnotVector) {
        (
            KnotVector::clamped(3, n).unwrap(),
            KnotVector::clamped(3, n).unwrap(),
        )
    }

    fn affine(p: (f64, f64)) -> Vector<2> {
        Vector::<2>::new(1.5 * p.0 - 0.4 * p.1 + 0.2, 0.3 * p.0 + 0.8 * p.1 - 1.0)
    }

    /// One random point in each cell of an `nx × ny` grid (kept 20 % away from the cell borders).
    fn spread_params(rng: &mut ChaCha8Rng, nx: usize, ny: usize) -> Vec<(f64, f64)> {
        let mut out = Vec::new();
        for i in 0..nx {
            for j in 0..ny {
                let (a, b) = (
                    0.2 + 0.6 * rng.random::<f64>(),
                    0.2 + 0.6 * rng.random::<f64>(),
                );
                out.push(((i as f64 + a) / nx as f64, (j as f64 + b) / ny as f64));
            }
        }
        out
    }

    fn random_params(rng: &mut ChaCha8Rng, k: usize) -> Vec<(f64, f64)> {
        (0..k)
            .map(|_| (rng.random::<f64>(), rng.random::<f64>()))
            .collect()
    }

    fn assert_is_affine(s: &Surface<2>) {
        let id = Surface::identity(s.knots_u().clone(), s.knots_v().clone());
        for (p, g) in s.control_points().iter().zip(id.control_points()) {
            assert_relative_eq!(p.as_slice(), affine((g.x, g.y)).as_slice(), epsilon = 1e-10);
        }
    }

    /// Energy from the Gram matrix equals a direct 2D quadrature of
    /// `ν1‖S_uu‖² + ν2‖S_uv‖² + ν3‖S_vv‖²` from surface partials (higher-order rule per span).
    #[test]
    fn gram_energy_matches_direct_quadrature() {
        let ku = KnotVector::new(
            3,
            vec![0.0, 0.0, 0.0, 0.0, 0.3, 0.4, 0.8, 1.0, 1.0, 1.0, 1.0],
        )
        .unwrap();
        let kv = KnotVector::clamped(2, 5).unwrap();
        let fair = Fairing::new(ku.clone(), kv.clone(), [0.7, 1.3, 2.1]);
        let mut rng = ChaCha8Rng::seed_from_u64(3);
        let ctrl = (0..7 * 5)
            .map(|_| Vector::<3>::from_fn(|_, _| rng.random::<f64>() - 0.5))
            .collect();
        let s = Surface::new(ku.clone(), kv.clone(), ctrl).unwrap();
        let rule = gauss_legendre(8);
        let mut direct = 0.0;
        for wu in ku.breakpoints().windows(2) {
            for wv in kv.breakpoints().windows(2) {
                direct += integrate(&rule, wu[0], wu[1], |u| {
                    integrate(&rule, wv[0], wv[1], |v| {
                        // Evaluate inside the span (the right-continuous span at a break point
                        // would pick the neighbouring polynomial piece).
                        let d = s.partials(u, v);
                        0.7 * d.suu.norm_squared()
                            + 1.3 * d.suv.norm_squared()
                            + 2.1 * d.svv.norm_squared()
                    })
                });
            }
        }
        assert_relative_eq!(fair.energy(&s), direct, max_relative = 1e-12);
        let g = fair.energy_matrix();
        assert_relative_eq!((g - g.transpose()).amax(), 0.0, epsilon = 1e-12 * g.amax());
    }

    #[test]
    fn affine_constraints_give_the_affine_map_with_zero_energy_on_the_kkt_path() {
        let (ku, kv) = grid(8);
        let fair = Fairing::new(ku, kv, NU);
        let mut rng = ChaCha8Rng::seed_from_u64(1);
        let params = spread_params(&mut rng, 6, 7);
        let targets: Vec<_> = params.iter().map(|&p| affine(p)).collect();
        let sol = fair.solve(&params, &targets).unwrap();
        assert_eq!(sol.path, SolvePath::Kkt);
        assert_is_affine(&sol.surface);
        assert!(sol.max_residual < 1e-12, "{}", sol.max_residual);
        // Zero to rounding: relative to Σ_d |x_d|ᵀ |G| |x_d|, the sum the energy cancels down from.
        let g = fair.energy_matrix().abs();
        let scale: f64 = (0..2)
            .map(|d| {
                let ctrl = sol.surface.control_points();
                let x =
                    nalgebra::DVector::from_iterator(g.nrows(), ctrl.iter().map(|p| p[d].abs()));
                x.dot(&(&g * &x))
            })
            .sum();
        assert!(
            sol.energy.abs() < 1e-14 * scale,
            "{} vs {scale}",
            sol.energy
        );
    }

    /// KKT optimality: the solution interpolates, and moving it within the constraints' null
    /// space `z` raises the energy by exactly `ε² zᵀGz` (the gradient is orthogonal to `null(C)`).
    #[test]
    fn kkt_solution_is_the_constrained_minimum() {
        let (ku, kv) = grid(6);
        let fair = Fairing::new(ku, kv, NU);
        let mut rng = ChaCha8Rng::seed_from_u64(2);
        let params = random_params(&mut rng, 12);
        let targets: Vec<_> = params
            .iter()
            .map(|_| Vector::<2>::from_fn(|_, _| rng.random::<f64>()))
            .collect();
        let sol = fair.solve(&params, &targets).unwrap();
        assert_eq!(sol.path, SolvePath::Kkt);
        assert!(sol.max_residual < 1e-10);
        let n = fair.energy_matrix().nrows();
        let mut c = DMatrix::<f64>::zeros(params.len(), n);
        for (k, &(u, v)) in params.iter().enumerate() {
            for (i, w) in sol.surface.basis_weights(u, v) {
                c[(k, i)] = w;
            }
        }
        // Rows of the thin SVD's Vᵀ span the row space of C; remove it from random vectors.
        let vt = c.clone().svd(false, true).v_t.unwrap();
        for _ in 0..5 {
            let r = nalgebra::DVector::<f64>::from_fn(n, |_, _| rng.random::<f64>() - 0.5);
            let z = &r - vt.transpose() * (&vt * &r);
            assert!((&c * &z).amax() < 1e-12);
            let eps = 1e-3;
            let moved: Vec<_> = sol
                .surface
                .control_points()
                .iter()
                .enumerate()
                .map(|(i, p)| p + Vector::<2>::new(eps * z[i], -eps * z[i]))
                .collect();
            let s2 = Surface::new(fair.knots_u().clone(), fair.knots_v().clone(), moved).unwrap();
            let zgz = z.dot(&(fair.energy_matrix() * &z));
            let rise = fair.energy(&s2) - sol.energy;
            assert_relative_eq!(rise, 2.0 * eps * eps * zgz, max_relative = 1e-6);
        }
    }

    #[test]
    fn duplicated_constraints_fall_back_and_still_give_the_affine_map() {
        let (ku, kv) = grid(6);
        let fair = Fairing::new(ku, kv, NU);
        let mut rng = ChaCha8Rng::seed_from_u64(4);
        let mut params = random_params(&mut rng, 15);
        params.push(params[3]);
        let targets: Vec<_> = params.iter().map(|&p| affine(p)).collect();
        let sol = fair.solve(&params, &targets).unwrap();
        assert!(
            matches!(sol.path, SolvePath::LeastSquares { .. }),
            "{:?}",
            sol.path
        );
        assert_is_affine(&sol.surface);
        assert!(sol.max_residual < 1e-10);
    }

    /// Two constraints at one parameter pull to `A(p) ± δ`: the least-squares optimum is their
    /// mean, so the affine map stays optimal (zero energy, residual δ at both).
    #[test]
    fn conflicting_constraints_fall_back_to_least_squares() {
        let (ku, kv) = grid(6);
        let fair = Fairing::new(ku, kv, NU);
        let mut rng = ChaCha8Rng::seed_from_u64(5);
        let mut params = random_params(&mut rng, 15);
        let mut targets: Vec<_> = params.iter().map(|&p| affine(p)).collect();
        let p0 = (0.4, 0.6);
        let delta = Vector::<2>::new(0.03, -0.04);
        params.extend([p0, p0]);
        targets.extend([affine(p0) + delta, affine(p0) - delta]);
        let sol = fair.solve(&params, &targets).unwrap();
        let SolvePath::LeastSquares { reason, weight } = &sol.path else {
            panic!("{:?}", sol.path)
        };
        assert!(reason.contains("rank"), "{reason}");
        assert!(*weight > 0.0);
        assert_is_affine(&sol.surface);
        assert_relative_eq!(sol.max_residual, delta.norm(), epsilon = 1e-10);
    }

    #[test]
    fn more_constraints_than_control_points_fall_back() {
        let (ku, kv) = grid(4);
        let fair = Fairing::new(ku, kv, NU);
        let mut rng = ChaCha8Rng::seed_from_u64(6);
        let params = random_params(&mut rng, 30);
        let targets: Vec<_> = params.iter().map(|&p| affine(p)).collect();
        let sol = fair.solve(&params, &targets).unwrap();
        let SolvePath::LeastSquares { reason, .. } = &sol.path else {
            panic!("{:?}", sol.path)
        };
        assert!(reason.contains("exceed"), "{reason}");
        assert_is_affine(&sol.surface);
    }

    /// With `ν2 = 0` the twist `uv` costs nothing: the zero-energy space (found by eigen-
    /// decomposition) holds bilinear maps, and bilinear constraints are met with zero energy.
    #[test]
    fn zero_weight_enlarges_the_zero_energy_space() {
        let (ku, kv) = grid(5);
        let fair = Fairing::new(ku, kv, [1.0, 0.0, 1.0]);
        assert_eq!(fair.null_space.ncols(), 4);
        let bilinear = |(u, v): (f64, f64)| Vector::<2>::new(u + 0.5 * u * v, v - 0.25 * u * v);
        let mut rng = ChaCha8Rng::seed_from_u64(8);
        let params = random_params(&mut rng, 20);
        let targets: Vec<_> = params.iter().map(|&p| bilinear(p)).collect();
        let sol = fair.solve(&params, &targets).unwrap();
        assert_eq!(sol.path, SolvePath::Kkt);
        assert!(sol.energy.abs() < 1e-12, "{}", sol.energy);
        assert_relative_eq!(
            sol.surface.eval(0.3, 0.9).as_slice(),
            bilinear((0.3, 0.9)).as_slice(),
            epsilon = 1e-10
        );
    }

    /// `ν = 0` leaves no energy: with more constraints than control points the fallback is plain
    /// least squares, which still reproduces affine data exactly.
    #[test]
    fn zero_energy_weights_reduce_to_plain_least_squares() {
        let (ku, kv) = grid(4);
        let fair = Fairing::new(ku, kv, [0.0; 3]);
        let mut rng = ChaCha8Rng::seed_from_u64(9);
        let params = spread_params(&mut rng, 6, 6);
        let targets: Vec<_> = params.iter().map(|&p| affine(p)).collect();
        let sol = fair.solve(&params, &targets).unwrap();
        assert_eq!(
            sol.path,
            SolvePath::LeastSquares {
                reason: "36 constraints exceed the 16 control points".into(),
                weight: 1.0
            }
        );
        assert_is_affine(&sol.surface);
    }

    #[test]
    fn bad_constraints_are_typed_errors() {
        let (ku, kv) = grid(5);
        let fair = Fairing::new(ku, kv, NU);
        let line: Vec<_> = (0..10).map(|k| (k as f64 / 9.0, 0.5)).collect();
        let t: Vec<_> = line.iter().map(|&p| affine(p)).collect();
        assert!(matches!(
            fair.solve(&line, &t),
            Err(SplineError::SingularSystem { .. })
        ));
        assert!(matches!(
            fair.solve(&line, &t[..9]),
            Err(SplineError::LengthMismatch { .. })
        ));
        let mut nan = line.clone();
        nan[2].1 = f64::NAN;
        assert!(matches!(
            fair.solve(&nan, &t),
            Err(SplineError::NonFinite { index: 2, .. })
        ));
        let mut bad_t = t.clone();
        bad_t[4].y = f64::INFINITY;
        assert!(matches!(
            fair.solve(&line, &bad_t),
            Err(SplineError::NonFinite { index: 4, .. })
        ));
        assert!(matches!(
            fair.solve::<2>(&[], &[]),
            Err(SplineError::SingularSystem { .. })
        ));
    }

    /// 100 samples of a circle on a 16×16 cubic grid: the constraint matrix is numerically
    /// rank-deficient (σ_min/σ_max ≈ 1.3e-6), exact interpolation would be wild, so the solve
    /// falls back and its energy stays near that of 50 well-separated samples (KKT path).
    #[test]
    fn nearly_dependent_constraints_on_a_curve_fall_back() {
        let k = KnotVector::clamped(3, 16).unwrap();
        let fair = Fairing::new(k.clone(), k, NU);
        let circle_to_square = |f: usize| -> (Vec<(f64, f64)>, Vec<Vector<2>>) {
            (0..f)
                .map(|i| {
                    let a = i as f64 * std::f64::consts::TAU / f as f64;
                    let (c, s) = (a.cos(), a.sin());
                    let m = c.abs().max(s.abs());
                    (
                        (0.5 + 0.35 * c, 0.5 + 0.35 * s),
                        Vector::<2>::new(0.5 + 0.35 * c / m, 0.5 + 0.35 * s / m),
                    )
                })
                .unzip()
        };
        let (p50, t50) = circle_to_square(50);
        let sparse = fair.solve(&p50, &t50).unwrap();
        assert_eq!(sparse.path, SolvePath::Kkt);
        let (p100, t100) = circle_to_square(100);
        let dense = fair.solve(&p100, &t100).unwrap();
        assert!(
            matches!(dense.path, SolvePath::LeastSquares { .. }),
            "{:?}",
            dense.path
        );
        assert!(
            dense.energy < 2.0 * sparse.energy,
            "{} vs {}",
            dense.energy,
            sparse.energy
        );
        assert!(dense.max_residual < 0.01, "{}", dense.max_residual);
    }
}
