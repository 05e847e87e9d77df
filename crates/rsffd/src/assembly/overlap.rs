//! Overlap detection between adjacent components on a local 2D plane [RS-FFD, Sect. 4.1.1,
//! Fig. 8].
//!
//! For pair `k` of a correspondence, `x = x̂_a,k` on component `a` and its partner `x̂ = x̂_b,k`
//! on `b` (both deformed):
//!
//! ```text
//! N_a = { y ∈ a : ‖y − x̂‖ ≤ λ },   N_b = { y ∈ b : ‖y − x̂‖ ≤ λ }
//! plane Π = least-squares plane of N_a ∪ N_b,   π = projection onto Π
//! B = alpha-shape boundary loops of π(N_b)          (outer CCW, holes CW)
//! overlap(k) ⇔ ∃ y ∈ N_a : Σ_loops n_w(π(y), loop) ≠ 0      (winding number, Sunday 2021)
//! ```
//!
//! Choices where the paper is silent: the clouds are thinned to at most [`OVERLAP_POINTS`] points
//! per component (every k-th point) and each neighbourhood to at most [`NEIGHBOURHOOD_POINTS`];
//! the alpha radius is `ALPHA_SPACINGS` times the mean spacing of `π(N_b)`, `sqrt(area of its
//! bounding box / |N_b|)`, so the boundary follows the partner's edge within a few point
//! spacings. Neighbourhoods with fewer than 3 points on either side, or a degenerate plane, are
//! not overlaps. The flags are piecewise constant in the parameters: they are recomputed between
//! Levenberg–Marquardt rounds, never inside a Jacobian (docs/design.md, "Overlap").

use ffdkit_geom::alpha_shape::alpha_shape_polygons;
use ffdkit_geom::knn::KdTree3;
use ffdkit_geom::plane::Plane;
use ffdkit_geom::polygon::loops_winding_number;
use ffdkit_geom::{Vec2, Vec3};
use rayon::prelude::*;

use super::component::Piece;
use super::problem::PairSet;
use crate::deform::{DeformedModel, Params};

/// Most points per component the overlap test looks at.
pub const OVERLAP_POINTS: usize = 8000;

/// Most points per side of one neighbourhood.
pub const NEIGHBOURHOOD_POINTS: usize = 400;

/// Alpha radius in mean point spacings of the partner's projected neighbourhood.
pub const ALPHA_SPACINGS: f64 = 3.0;

/// The thinned, deformed clouds of every piece and their kd-trees, at one parameter state.
pub struct OverlapScene {
    clouds: Vec<Vec<Vec3>>,
    trees: Vec<KdTree3>,
}

impl OverlapScene {
    /// Deforms at most [`OVERLAP_POINTS`] points of every piece by `params` (one per piece).
    ///
    /// # Errors
    /// [`crate::RsffdError`] from [`DeformedModel::new`] for invalid parameters.
    pub fn new(pieces: &[Piece], params: &[Params]) -> Result<Self, crate::RsffdError> {
        let clouds = pieces
            .par_iter()
            .zip(params)
            .map(|(piece, p)| {
                let model = DeformedModel::new(&piece.ruled, p)?;
                let e = piece.embedding.points();
                let step = e.len().div_ceil(OVERLAP_POINTS).max(1);
                Ok(e.iter().step_by(step).map(|e| model.point(e)).collect())
            })
            .collect::<Result<Vec<Vec<Vec3>>, crate::RsffdError>>()?;
        let trees = clouds.par_iter().map(|c| KdTree3::new(c)).collect();
        Ok(OverlapScene { clouds, trees })
    }

    /// Points of piece `c` within `radius` of `centre`, thinned to [`NEIGHBOURHOOD_POINTS`].
    fn neighbourhood(&self, c: usize, centre: &Vec3, radius: f64) -> Vec<Vec3> {
        let mut idx: Vec<usize> = self.trees[c]
            .within_unsorted(centre, radius)
            .into_iter()
            .map(|(i, _)| i)
            .collect();
        idx.sort_unstable();
        let step = idx.len().div_ceil(NEIGHBOURHOOD_POINTS).max(1);
        idx.iter()
            .step_by(step)
            .map(|&i| self.clouds[c][i])
            .collect()
    }

    /// Whether component `a`'s points near `partner` (a point of `b`) lie inside `b`'s projected
    /// boundary (module documentation).
    pub fn overlaps(&self, a: usize, b: usize, partner: &Vec3, lambda: f64) -> bool {
        let na = self.neighbourhood(a, partner, lambda);
        let nb = self.neighbourhood(b, partner, lambda);
        if na.len() < 3 || nb.len() < 3 {
            return false;
        }
        let all: Vec<Vec3> = na.iter().chain(&nb).copied().collect();
        let Ok(plane) = Plane::fit(&all) else {
            return false;
        };
        let pb: Vec<Vec2> = nb.iter().map(|p| plane.project(p)).collect();
        let (lo, hi) = pb.iter().fold(
            (Vec2::repeat(f64::INFINITY), Vec2::repeat(f64::NEG_INFINITY)),
            |(lo, hi), p| (lo.inf(p), hi.sup(p)),
        );
        let area = (hi - lo).product();
        if area.is_nan() || area <= 0.0 {
            return false;
        }
        let alpha = ALPHA_SPACINGS * (area / pb.len() as f64).sqrt();
        let Ok(loops) = alpha_shape_polygons(&pb, alpha) else {
            return false;
        };
        na.iter()
            .any(|p| loops_winding_number(&plane.project(p), &loops) != 0)
    }
}

/// The overlap flag of every pair of every set at the state of `scene`; `points[s][k]` is the
/// deformed `b` point of pair `k` of set `s`.
pub fn detect(
    scene: &OverlapScene,
    sets: &[PairSet],
    partners: &[Vec<Vec3>],
    lambda: f64,
) -> Vec<Vec<bool>> {
    sets.par_iter()
        .zip(partners)
        .map(|(set, pts)| {
            pts.par_iter()
                .map(|x| scene.overlaps(set.a, set.b, x, lambda))
                .collect()
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::assembly::component::fixtures::side_plank;

    /// A gently bent plank (0.4 m wide, 4 m long) shifted sideways by `dy`.
    fn piece(name: &str, dy: f64, seed: u64) -> Piece {
        side_plank(name, 4.0, 0.05, 3000.0, seed, dy, false)
    }

    #[test]
    fn side_by_side_planks_overlap_only_when_they_interpenetrate() {
        // Plank a spans y ∈ [−0.2, 0.2]; b is 0.42 (a 2 cm gap), 0.40 (touching) or 0.30
        // (10 cm overlap) to the side. The partner point is on b's near edge, mid-length.
        for (dy, expected) in [(0.42, false), (0.40, false), (0.30, true)] {
            let pieces = [piece("a", 0.0, 1), piece("b", dy, 2)];
            let params: Vec<Params> = pieces.iter().map(|p| p.ruled.rest_params()).collect();
            let scene = OverlapScene::new(&pieces, &params).unwrap();
            let partner = Vec3::new(0.0, dy - 0.2, 0.02 + 0.05);
            assert_eq!(scene.overlaps(0, 1, &partner, 0.5), expected, "offset {dy}");
        }
    }
}
