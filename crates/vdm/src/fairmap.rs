//! The fair planar map `S` that carries outline C1 onto outline C2 [VDM 2007, Sect. 4.3].
//!
//! `S` is a uniform clamped bicubic B-spline surface `[0, 1]² → R²` on a `g × g` control grid
//! (default 16 × 16), minimising the thin-plate energy [VDM 2007, Eq. 4]
//!
//! ```text
//! E(S) = ∫∫ ν1 ‖S_uu‖² + ν2 ‖S_uv‖² + ν3 ‖S_vv‖² du dv,   ν = (1, 2, 1)
//! ```
//!
//! subject to `S(P1_k) = P2_k` for the constraint pairs [VDM 2007, Eq. 3], solved by
//! [`Fairing::solve`] through the KKT system of [VDM 2007, Eq. 5] (least squares plus fairing
//! when the constraints conflict, reported in [`FairMap::path`]).
//!
//! The outlines are normalised to `[0, 1]²`; the map's domain holds them inset by
//! [`DOMAIN_INSET`] on every side, `d(p) = m + (1 − 2m) p`, so that mesh vertices a pixel outside
//! the traced outline still lie inside the spline's domain. `map(p) = d⁻¹(S(d(p)))`.

use ffdkit_geom::Vec2;
use ffdkit_spline::{Fairing, KnotVector, SolvePath, Surface, Vector};

use crate::error::VdmError;
use crate::injectivity::jacobian_positive;
use crate::matching::Pair;

/// Margin `m` between the normalised outlines and the border of the spline's domain.
pub const DOMAIN_INSET: f64 = 0.1;
/// Parameters per axis of the dense fold-over check (`min det ∂S/∂(u, v)`).
pub const FOLD_SAMPLES: usize = 201;
/// Smallest grid (a cubic needs 4 control points per side).
pub const MIN_GRID: usize = 4;
/// Largest grid (the dense KKT system has `g² + f` unknowns).
pub const MAX_GRID: usize = 48;

/// Fewest constraint pairs [`FairMap::solve_without_folds`] goes down to.
pub const MIN_PAIRS: usize = 8;

/// Normalised point → domain point `m + (1 − 2m) p`.
pub fn to_domain(p: Vec2) -> Vec2 {
    p * (1.0 - 2.0 * DOMAIN_INSET) + Vec2::repeat(DOMAIN_INSET)
}

/// Domain point → normalised point (inverse of [`to_domain`]).
pub fn from_domain(q: Vec2) -> Vec2 {
    (q - Vec2::repeat(DOMAIN_INSET)) / (1.0 - 2.0 * DOMAIN_INSET)
}

/// The uniform clamped cubic knot vector with `grid` control points.
fn knots(grid: usize) -> Result<KnotVector, VdmError> {
    Ok(KnotVector::clamped(3, grid)?)
}

/// How many control points of a `grid × grid` map influence at least one of the normalised
/// positions `points`: the most independent interpolation constraints the grid can take there.
pub fn capacity(grid: usize, points: &[Vec2]) -> Result<usize, VdmError> {
    let k = knots(grid)?;
    let id = Surface::<2>::identity(k.clone(), k);
    let mut used = vec![false; grid * grid];
    for p in points {
        let q = to_domain(*p);
        for (i, w) in id.basis_weights(q.x, q.y) {
            used[i] |= w > 0.0;
        }
    }
    Ok(used.iter().filter(|&&u| u).count())
}

/// What [`FairMap::solve_without_folds`] settled on.
#[derive(Debug, Clone)]
pub struct Unfolded {
    /// The map.
    pub map: FairMap,
    /// The constraint pairs it interpolates.
    pub pairs: Vec<Pair>,
    /// Its minimum Jacobian determinant over the interior points.
    pub min_det: f64,
}

/// A solved fair map with its diagnostics.
#[derive(Debug, Clone)]
pub struct FairMap {
    /// `S` on the inset domain.
    pub surface: Surface<2>,
    /// KKT or least-squares fallback (with its reason).
    pub path: SolvePath,
    /// `max_k ‖map(P1_k) − P2_k‖` in normalised units.
    pub max_residual: f64,
    /// Thin-plate energy `E(S)`.
    pub energy: f64,
    /// `(min det, u, v)` of the Jacobian of `S` over a `FOLD_SAMPLES²` parameter grid; the map
    /// folds over where it is `≤ 0`.
    pub min_jacobian: (f64, f64, f64),
}

impl FairMap {
    /// Solves for the map with `pairs[k] = (P1_k, P2_k)` (normalised `[0, 1]²` coordinates) on a
    /// `grid × grid` control grid with energy weights `nu`.
    pub fn solve(pairs: &[Pair], grid: usize, nu: [f64; 3]) -> Result<Self, VdmError> {
        let k = knots(grid)?;
        let fairing = Fairing::new(k.clone(), k, nu);
        let params: Vec<(f64, f64)> = pairs
            .iter()
            .map(|(p, _)| to_domain(*p))
            .map(|q| (q.x, q.y))
            .collect();
        let targets: Vec<Vector<2>> = pairs.iter().map(|(_, t)| to_domain(*t)).collect();
        let sol = fairing.solve(&params, &targets)?;
        let min_jacobian = sol.surface.min_jacobian_det(FOLD_SAMPLES);
        Ok(FairMap {
            surface: sol.surface,
            path: sol.path,
            max_residual: sol.max_residual / (1.0 - 2.0 * DOMAIN_INSET),
            energy: sol.energy,
            min_jacobian,
        })
    }

    /// [`FairMap::solve`] with all `pairs`; if the map folds over at one of the normalised
    /// `interior` points (where the mesh is), again with `⌊0.8 f⌋` pairs spread evenly along the
    /// outline, and so on down to [`MIN_PAIRS`]: exact interpolation of many constraints on a
    /// coarse grid oscillates (Schoenberg–Whitney is only just met), fewer constraints give a fair
    /// map. Returns the first fold-free map (or the one with the largest minimum determinant) and
    /// the pairs it interpolates.
    pub fn solve_without_folds(
        pairs: &[Pair],
        grid: usize,
        nu: [f64; 3],
        interior: &[Vec2],
    ) -> Result<Unfolded, VdmError> {
        let mut best: Option<Unfolded> = None;
        let mut f = pairs.len();
        loop {
            let used: Vec<Pair> = (0..f).map(|k| pairs[k * pairs.len() / f]).collect();
            let map = Self::solve(&used, grid, nu)?;
            let min_det = map.min_jacobian_at(interior);
            if best.as_ref().is_none_or(|b| min_det > b.min_det) {
                best = Some(Unfolded {
                    map,
                    pairs: used,
                    min_det,
                });
            }
            let det = min_det;
            let next = f * 4 / 5;
            if det > 0.0 || next < MIN_PAIRS {
                break;
            }
            f = next;
        }
        Ok(best.expect("at least one solve"))
    }

    /// `map(p) = d⁻¹(S(d(p)))` for a normalised point `p`.
    pub fn map(&self, p: Vec2) -> Vec2 {
        let q = to_domain(p);
        from_domain(self.surface.eval(q.x, q.y))
    }

    /// Whether `det ∂S/∂(u, v) > 0` is proven ([`jacobian_positive`]) on every knot cell holding
    /// one of the normalised `points`. Sufficient, not necessary: `false` means "not shown".
    pub fn proven_fold_free(&self, points: &[Vec2]) -> bool {
        let (ku, kv) = (self.surface.knots_u(), self.surface.knots_v());
        let mut cells: Vec<(usize, usize)> = points
            .iter()
            .map(|&x| {
                let d = to_domain(x);
                (ku.span(d.x), kv.span(d.y))
            })
            .collect();
        cells.sort_unstable();
        cells.dedup();
        jacobian_positive(&self.surface, &cells)
    }

    /// `min det ∂S/∂(u, v)` over the normalised points `points` (e.g. a dense sample of the
    /// base silhouette, where the mesh is: folds elsewhere move no vertex); `+∞` when empty.
    pub fn min_jacobian_at(&self, points: &[Vec2]) -> f64 {
        points
            .iter()
            .map(|&p| {
                let q = to_domain(p);
                self.surface.jacobian_det(q.x, q.y)
            })
            .fold(f64::INFINITY, f64::min)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::TAU;

    fn circle(n: usize, c: Vec2, r: f64) -> Vec<Vec2> {
        (0..n)
            .map(|k| TAU * k as f64 / n as f64)
            .map(|a| c + r * Vec2::new(a.cos(), a.sin()))
            .collect()
    }

    #[test]
    fn constraints_from_an_affine_map_give_that_map() {
        let affine =
            |p: Vec2| Vec2::new(0.8 * p.x + 0.3 * p.y + 0.05, -0.2 * p.x + 0.9 * p.y + 0.1);
        let pairs: Vec<Pair> = circle(60, Vec2::new(0.5, 0.5), 0.45)
            .into_iter()
            .map(|p| (p, affine(p)))
            .collect();
        let m = FairMap::solve(&pairs, 12, [1.0, 2.0, 1.0]).unwrap();
        assert_eq!(m.path, SolvePath::Kkt);
        assert!(m.max_residual < 1e-9, "{}", m.max_residual);
        assert!(
            m.energy.abs() < 1e-9,
            "an affine map has no bending energy: {}",
            m.energy
        );
        for i in 0..=10 {
            for j in 0..=10 {
                let p = Vec2::new(i as f64 / 10.0, j as f64 / 10.0);
                assert!((m.map(p) - affine(p)).norm() < 1e-8, "at {p:?}");
            }
        }
        assert!(m.proven_fold_free(&[Vec2::new(0.3, 0.6), Vec2::new(0.9, 0.1)]));
        // det of the affine part, 0.8·0.9 + 0.3·0.2 = 0.78, everywhere.
        assert!((m.min_jacobian.0 - 0.78).abs() < 1e-8);
        assert!((m.min_jacobian_at(&[Vec2::new(0.3, 0.6)]) - 0.78).abs() < 1e-8);
    }

    /// Outer ring fixed, inner ring mirrored left-right: the orientation flips inside, so any
    /// interpolating map folds.
    fn folding_pairs(c: Vec2) -> Vec<Pair> {
        let mut pairs: Vec<Pair> = circle(40, c, 0.45).into_iter().map(|p| (p, p)).collect();
        pairs.extend(
            circle(24, c, 0.2)
                .into_iter()
                .map(|p| (p, Vec2::new(1.0 - p.x, p.y))),
        );
        pairs
    }

    #[test]
    fn fold_over_check_catches_a_folding_map() {
        let c = Vec2::new(0.5, 0.5);
        let pairs = folding_pairs(c);
        let m = FairMap::solve(&pairs, 16, [1.0, 2.0, 1.0]).unwrap();
        assert!(m.max_residual < 1e-6, "{:?}", m.path);
        assert!(m.min_jacobian.0 <= 0.0, "min det {:?}", m.min_jacobian);
        // The fold is inside the inner ring, where the orientation flips.
        let inner: Vec<Vec2> = circle(24, c, 0.1);
        assert!(m.min_jacobian_at(&inner) <= 0.0 || m.min_jacobian_at(&[c]) <= 0.0);
        assert!(m.surface.jacobian_det(m.min_jacobian.1, m.min_jacobian.2) <= 0.0);
        // Where it folds, no proof can be had; on the fixed outer ring it need not be.
        let (u, v) = (m.min_jacobian.1, m.min_jacobian.2);
        assert!(!m.proven_fold_free(&[from_domain(Vec2::new(u, v))]));
    }

    #[test]
    fn fewer_constraints_when_the_map_folds() {
        // The folding constraint set of the test above cannot be unfolded by thinning it out
        // (the fold is in the data), so the best map is returned with its negative determinant;
        // an affine set is kept whole.
        let c = Vec2::new(0.5, 0.5);
        let pairs = folding_pairs(c);
        let inside: Vec<Vec2> = (0..=40)
            .flat_map(|i| (0..=40).map(move |j| Vec2::new(i as f64 / 40.0, j as f64 / 40.0)))
            .filter(|p| (p - c).norm() < 0.45)
            .collect();
        let Unfolded {
            pairs: used,
            min_det: det,
            ..
        } = FairMap::solve_without_folds(&pairs, 16, [1.0, 2.0, 1.0], &inside).unwrap();
        assert!(det <= 0.0 && used.len() >= MIN_PAIRS && used.len() <= pairs.len());
        let shear: Vec<Pair> = circle(50, c, 0.45)
            .into_iter()
            .map(|p| (p, Vec2::new(p.x + 0.2 * p.y, p.y)))
            .collect();
        let Unfolded {
            map: m,
            pairs: used,
            min_det: det,
        } = FairMap::solve_without_folds(&shear, 16, [1.0, 2.0, 1.0], &inside).unwrap();
        assert_eq!(used.len(), 50);
        assert!((det - 1.0).abs() < 1e-8 && (m.min_jacobian_at(&inside) - det).abs() < 1e-15);
    }

    #[test]
    fn capacity_counts_the_control_points_near_the_outline() {
        // Brute force: a control point acts on the circle iff its support square
        // [t_i, t_{i+4}]² (in domain coordinates) contains a circle point.
        let pts = circle(400, Vec2::new(0.5, 0.5), 0.5);
        for grid in [6, 8, 16] {
            let k = KnotVector::clamped(3, grid).unwrap();
            let t = k.knots();
            let mut brute = 0;
            for i in 0..grid {
                for j in 0..grid {
                    let inside = |x: f64, a: usize| x > t[a] && x < t[a + 4];
                    brute += usize::from(
                        pts.iter()
                            .map(|&p| to_domain(p))
                            .any(|q| inside(q.x, i) && inside(q.y, j)),
                    );
                }
            }
            assert_eq!(capacity(grid, &pts).unwrap(), brute, "grid {grid}");
        }
        assert!(capacity(16, &pts).unwrap() < 256);
    }
}
