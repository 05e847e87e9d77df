//! Embedding a cloud in its rest ruled surface, once, for many deformations [RS-FFD, Eq. 7].
//!
//! Each point `x` keeps the parameter `β_c` of its closest directrix point (continuous foot-point
//! projection, not the nearest discrete point) and its local coordinates in the rest frame:
//!
//! ```text
//! β_c = argmin_β ‖x − d(β)‖,     (s, t, u)ᵀ = L(β_c) (x − d(β_c)),     x = d(β_c) + Lᵀ(β_c) (s, t, u)ᵀ
//! ```
//!
//! It also keeps the `p + 1` non-zero basis values `N_{first+k}(β_c)` and their derivatives, so a
//! deformation evaluates `d(β_c) = Σ_k N_{first+k} q_{first+k}` and `d'(β_c)` without any knot search.
//! Deformation never re-projects.

use ffdkit_geom::Vec3;
use ffdkit_spline::{Curve3, ProjectionTable};
use nalgebra::Matrix3;
use rayon::prelude::*;

use crate::ruled::{MAX_DIRECTRIX_DEGREE, RuledSurface, frame_from};

/// Length of the per-point basis buffers.
const ORDER: usize = MAX_DIRECTRIX_DEGREE + 1;

/// One point embedded in a ruled surface: `β_c`, `(s, t, u)` and the basis values at `β_c`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct EmbeddedPoint {
    /// Parameter `β_c` of the closest directrix point.
    pub beta: f64,
    /// Local coordinates `(s, t, u)` in the rest frame `L(β_c)` [Eq. 7].
    pub local: Vec3,
    first: usize,
    basis: [f64; ORDER],
    dbasis: [f64; ORDER],
}

impl EmbeddedPoint {
    /// Directrix point and derivative `(d(β_c), d'(β_c))` for control points `ctrl` (the rest or a
    /// deformed set on the same knots); `order = p + 1`.
    #[inline]
    pub(crate) fn directrix(&self, ctrl: &[Vec3], order: usize) -> (Vec3, Vec3) {
        let mut d = Vec3::zeros();
        let mut d1 = Vec3::zeros();
        for k in 0..order {
            let q = &ctrl[self.first + k];
            d += q * self.basis[k];
            d1 += q * self.dbasis[k];
        }
        (d, d1)
    }

    /// The directrix point `d(β)` itself (`(s, t, u) = 0`) with the basis of `curve` at `β`.
    pub(crate) fn on_directrix(curve: &Curve3, beta: f64) -> EmbeddedPoint {
        let (first, n, dn) = curve.knots().basis_and_derivative(beta);
        EmbeddedPoint {
            beta,
            local: Vec3::zeros(),
            first,
            basis: std::array::from_fn(|k| n[k]),
            dbasis: std::array::from_fn(|k| dn[k]),
        }
    }

    /// `(N_i(β_c), N_i'(β_c))` of control point `i` (zero outside the point's `p + 1` non-zero
    /// basis functions; `order = p + 1`).
    #[inline]
    pub(crate) fn basis_of(&self, i: usize, order: usize) -> (f64, f64) {
        match i.checked_sub(self.first) {
            Some(k) if k < order => (self.basis[k], self.dbasis[k]),
            _ => (0.0, 0.0),
        }
    }

    /// The rest frame `L(β_c)` of this point in `ruled`.
    pub(crate) fn rest_frame(&self, ruled: &RuledSurface) -> Matrix3<f64> {
        let (_, d1) = self.directrix(
            ruled.directrix().control_points(),
            ruled.directrix().degree() + 1,
        );
        frame_from(&d1, &ruled.generator())
    }
}

/// A cloud embedded in a ruled surface, in the cloud's point order.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Embedding {
    points: Vec<EmbeddedPoint>,
}

impl Embedding {
    /// The embedded points, in input order.
    pub fn points(&self) -> &[EmbeddedPoint] {
        &self.points
    }

    /// Number of points.
    pub fn len(&self) -> usize {
        self.points.len()
    }

    /// True for an empty embedding.
    pub fn is_empty(&self) -> bool {
        self.points.is_empty()
    }
}

/// Embeds one (finite) point in `ruled` [Eq. 7].
///
/// ```
/// use ffdkit_geom::Vec3;
/// use ffdkit_rsffd::embed::embed_point;
/// use ffdkit_rsffd::ruled::{RuledOptions, RuledSurface};
/// use ffdkit_spline::{Curve3, ProjectionTable};
/// let line = Curve3::clamped(3, (0..4).map(|i| Vec3::new(i as f64, 0.0, 0.0)).collect()).unwrap();
/// let ruled = RuledSurface::new(line, Vec3::y(), 100, RuledOptions::default()).unwrap();
/// let e = embed_point(&ruled, &Vec3::new(1.5, 0.2, -0.1));
/// assert!((e.beta - 0.5).abs() < 1e-12);
/// assert!((e.local - Vec3::new(0.0, 0.2, -0.1)).norm() < 1e-12); // l1 = x, l2 = y, l3 = z
/// ```
pub fn embed_point(ruled: &RuledSurface, x: &Vec3) -> EmbeddedPoint {
    embed_at(ruled, x, ruled.directrix().project(x).t)
}

/// `x` embedded at the foot-point parameter `beta` [Eq. 7].
fn embed_at(ruled: &RuledSurface, x: &Vec3, beta: f64) -> EmbeddedPoint {
    let curve = ruled.directrix();
    let mut e = EmbeddedPoint::on_directrix(curve, beta);
    let (d, d1) = e.directrix(curve.control_points(), curve.degree() + 1);
    e.local = frame_from(&d1, &ruled.generator()) * (x - d);
    e
}

/// Embeds every point of `points` (finite coordinates) in `ruled`, in parallel; the same result
/// as [`embed_point`] per point. A directrix that advances along its chord (any timber's) is
/// tabulated once and each foot point is certified from the table
/// ([`ffdkit_spline::ProjectionTable`]), the exact search running only where the certificate
/// fails (points near a centre of curvature, far away); other directrices use the exact search.
pub fn embed(ruled: &RuledSurface, points: &[Vec3]) -> Embedding {
    let embedder = Embedder::new(ruled);
    Embedding {
        points: points.par_iter().map(|x| embedder.embed(x)).collect(),
    }
}

/// A rest ruled surface ready to embed points one at a time, for callers that stream a cloud
/// (deform it in place) instead of keeping an [`Embedding`]: the directrix's
/// [`ffdkit_spline::ProjectionTable`] is built once, as [`embed`] does.
#[derive(Debug, Clone)]
pub struct Embedder<'a> {
    ruled: &'a RuledSurface,
    table: Option<ProjectionTable<3>>,
}

impl<'a> Embedder<'a> {
    /// The embedder of `ruled` (tabulates its directrix when it advances along its chord).
    pub fn new(ruled: &'a RuledSurface) -> Embedder<'a> {
        Embedder {
            ruled,
            table: ruled.directrix().projection_table(),
        }
    }

    /// One (finite) point embedded [Eq. 7]; the same as [`embed`] and [`embed_point`] give.
    #[inline]
    pub fn embed(&self, x: &Vec3) -> EmbeddedPoint {
        embed_at(self.ruled, x, self.foot_param(x))
    }

    /// The foot-point parameter `β_c` of a (finite) point, as [`Embedder::embed`] finds it.
    #[inline]
    pub fn foot_param(&self, x: &Vec3) -> f64 {
        match &self.table {
            Some(table) => table.project(x).t,
            None => self.ruled.directrix().project(x).t,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::ruled::RuledOptions;
    use crate::ruled::fixtures::bent_timber;
    use rand::{RngExt, SeedableRng};
    use rand_chacha::ChaCha8Rng;

    fn ruled() -> RuledSurface {
        bent_timber(RuledOptions::default())
    }

    #[test]
    fn local_coordinates_reconstruct_the_point_and_beta_is_the_foot_point() {
        let r = ruled();
        let mut rng = ChaCha8Rng::seed_from_u64(7);
        let pts: Vec<Vec3> = (0..200)
            .map(|_| {
                Vec3::new(
                    rng.random_range(-0.5..6.5),
                    rng.random_range(-0.3..0.9),
                    rng.random_range(-0.3..0.3),
                )
            })
            .collect();
        let emb = embed(&r, &pts);
        assert_eq!(emb.len(), pts.len());
        for (x, e) in pts.iter().zip(emb.points()) {
            let (d, l) = r.frame_at(e.beta);
            assert!((d + l.transpose() * e.local - *x).norm() <= 1e-12);
            // Brute-force foot point on a fine sampling: no sample is closer.
            let dist = (x - d).norm();
            let best = (0..=4000)
                .map(|k| (r.directrix().eval(k as f64 / 4000.0) - x).norm())
                .fold(f64::INFINITY, f64::min);
            assert!(dist <= best + 1e-9, "{dist} > {best}");
            // Interior foot points are orthogonal: no tangential coordinate.
            if e.beta > 1e-9 && e.beta < 1.0 - 1e-9 {
                assert!(e.local.x.abs() < 1e-9, "s = {}", e.local.x);
            }
        }
    }

    #[test]
    fn the_tabulated_embedding_equals_the_exact_one_point_by_point() {
        let r = ruled();
        assert!(r.directrix().projection_table().is_some());
        let mut rng = ChaCha8Rng::seed_from_u64(8);
        // Around the timber, beyond its ends, and far off (where the exact search takes over).
        let pts: Vec<Vec3> = (0..3000)
            .map(|k| {
                let spread = if k % 10 == 0 { 30.0 } else { 1.0 };
                Vec3::new(
                    rng.random_range(-1.0..7.0),
                    rng.random_range(-0.5..0.9) * spread,
                    rng.random_range(-0.4..0.4) * spread,
                )
            })
            .collect();
        for (x, e) in pts.iter().zip(embed(&r, &pts).points()) {
            let exact = embed_point(&r, x);
            assert!((e.beta - exact.beta).abs() <= 1e-9, "{x:?}");
            assert!(
                (e.local - exact.local).norm() <= 1e-9 * (1.0 + x.norm()),
                "{x:?}"
            );
        }
    }
}
