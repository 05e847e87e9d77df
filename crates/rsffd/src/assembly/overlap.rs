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
//!
//! The test is evaluated in an equivalent, cheaper form. The loops' total winding number is 1
//! exactly on the union `A_α` of the kept Delaunay triangles of `π(N_b)` (circumradius ≤ α) and
//! 0 off it, so (away from the boundary itself, a set of measure zero)
//!
//! ```text
//! overlap(k) ⇔ ∃ y ∈ N_a : π(y) ∈ A_α(π(N_b))
//! ```
//!
//! and two facts bound the work:
//! 1. `A_α ⊂ conv π(N_b)`: only the candidates `C = { π(y) : y ∈ N_a, π(y) in the convex hull
//!    (grown by [`HULL_MARGIN`]·α against rounding) }` can be inside; with none (four pairs in
//!    five on the synthetic boat) no triangulation is built at all, and when a line separates
//!    `π(N_a)` from `π(N_b)` not even the hull.
//! 2. Locality: a kept triangle `T ∋ q` has a circumdisk `D` of radius ≤ α holding `q`, so
//!    `D ⊂ B(q, 2α)`, and `T` is Delaunay iff `D` holds no point of `π(N_b)`, which only the
//!    points within `2α` of `q` decide. Hence for `S = { p ∈ π(N_b) : ‖p − q‖ ≤ 2α for some
//!    q ∈ C }`, `q ∈ A_α(π(N_b)) ⇔ q ∈ A_α(S)` for every `q ∈ C`: the shape is built on `S` only
//!    and each candidate located in it ([`AlphaShape::contains`]), stopping at the first inside.
//!
//! The flags equal the literal form's (boundary loops of all of `π(N_b)`, winding numbers of
//! every point of `N_a`) on the synthetic boat's scanned and perturbed states (tests below).

use ffdkit_geom::alpha_shape::AlphaShape;
use ffdkit_geom::hull::ConvexHull;
use ffdkit_geom::knn::KdTree3;
use ffdkit_geom::plane::Plane;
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

/// How far outside the convex hull of `π(N_b)` (in alpha radii) a point of `π(N_a)` still counts
/// as a candidate: a margin far above the rounding of the hull's orientation tests, far below
/// a point spacing.
pub const HULL_MARGIN: f64 = 1e-9;

/// One pair's neighbourhoods projected onto their plane, with the alpha radius.
struct Projected {
    /// `π(N_a)`.
    pa: Vec<Vec2>,
    /// `π(N_b)`.
    pb: Vec<Vec2>,
    /// The alpha radius.
    alpha: f64,
}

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

    /// The neighbourhoods of `partner` (a point of `b`) on `a` and `b` projected onto their
    /// plane, or `None` when the pair cannot overlap (fewer than 3 points on a side, a
    /// degenerate plane or neighbourhood).
    fn projected(&self, a: usize, b: usize, partner: &Vec3, lambda: f64) -> Option<Projected> {
        let na = self.neighbourhood(a, partner, lambda);
        let nb = self.neighbourhood(b, partner, lambda);
        if na.len() < 3 || nb.len() < 3 {
            return None;
        }
        let all: Vec<Vec3> = na.iter().chain(&nb).copied().collect();
        let plane = Plane::fit(&all).ok()?;
        let pb: Vec<Vec2> = nb.iter().map(|p| plane.project(p)).collect();
        let (lo, hi) = pb.iter().fold(
            (Vec2::repeat(f64::INFINITY), Vec2::repeat(f64::NEG_INFINITY)),
            |(lo, hi), p| (lo.inf(p), hi.sup(p)),
        );
        let area = (hi - lo).product();
        if area.is_nan() || area <= 0.0 {
            return None;
        }
        Some(Projected {
            pa: na.iter().map(|p| plane.project(p)).collect(),
            alpha: ALPHA_SPACINGS * (area / pb.len() as f64).sqrt(),
            pb,
        })
    }

    /// Whether component `a`'s points near `partner` (a point of `b`) lie inside `b`'s projected
    /// alpha shape (module documentation: candidates in the hull, the shape of their
    /// surroundings only).
    pub fn overlaps(&self, a: usize, b: usize, partner: &Vec3, lambda: f64) -> bool {
        let Some(Projected { pa, pb, alpha }) = self.projected(a, b, partner, lambda) else {
            return false;
        };
        if separated(&pa, &pb, HULL_MARGIN * alpha) {
            return false;
        }
        let hull = ConvexHull::of(&pb);
        let candidates: Vec<Vec2> = pa
            .into_iter()
            .filter(|q| hull.contains_within(q, HULL_MARGIN * alpha))
            .collect();
        if candidates.is_empty() {
            return false;
        }
        let reach2 = (2.0 * alpha * (1.0 + HULL_MARGIN)).powi(2);
        let near: Vec<Vec2> = pb
            .into_iter()
            .filter(|p| candidates.iter().any(|q| (p - q).norm_squared() <= reach2))
            .collect();
        let Ok(shape) = AlphaShape::new(&near, alpha) else {
            return false;
        };
        candidates.iter().any(|q| shape.contains(q))
    }
}

/// Whether a line separates `pa` from `pb` with `margin` to spare, tried along the direction
/// `d` from `pa`'s centroid to `pb`'s: `max_{q ∈ pa} d·q < min_{p ∈ pb} d·p − margin`. Then no
/// point of `pa` is within `margin` of `pb`'s convex hull (no candidate) and the hull need not
/// be built; a seam whose sides do not interleave is settled so.
fn separated(pa: &[Vec2], pb: &[Vec2], margin: f64) -> bool {
    let centroid = |p: &[Vec2]| p.iter().sum::<Vec2>() / p.len() as f64;
    let Some(d) = (centroid(pb) - centroid(pa)).try_normalize(0.0) else {
        return false;
    };
    let low_b = pb.iter().map(|p| d.dot(p)).fold(f64::INFINITY, f64::min);
    let high_a = pa
        .iter()
        .map(|q| d.dot(q))
        .fold(f64::NEG_INFINITY, f64::max);
    high_a < low_b - margin
}

/// The deformed `b` points of every set at `params`.
pub fn partner_points(pieces: &[Piece], sets: &[PairSet], params: &[Params]) -> Vec<Vec<Vec3>> {
    sets.iter()
        .map(
            |set| match DeformedModel::new(&pieces[set.b].ruled, &params[set.b]) {
                Ok(model) => set.eb.iter().map(|e| model.point(e)).collect(),
                Err(_) => Vec::new(),
            },
        )
        .collect()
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
    use crate::assembly::Assembly;
    use crate::assembly::component::fixtures::side_plank;
    use crate::project::Project;
    use ffdkit_geom::alpha_shape::alpha_shape_polygons;
    use ffdkit_geom::polygon::loops_winding_number;
    use ffdkit_synth::boat::{BoatOptions, synth_boat};
    use rand::{RngExt, SeedableRng};
    use rand_chacha::ChaCha8Rng;

    /// The test as [RS-FFD, Sect. 4.1.1] states it: the boundary loops of the alpha shape of all
    /// of `π(N_b)`, and the winding number of every point of `π(N_a)`.
    fn literal_overlaps(scene: &OverlapScene, a: usize, b: usize, x: &Vec3, lambda: f64) -> bool {
        let Some(Projected { pa, pb, alpha }) = scene.projected(a, b, x, lambda) else {
            return false;
        };
        let Ok(loops) = alpha_shape_polygons(&pb, alpha) else {
            return false;
        };
        pa.iter().any(|p| loops_winding_number(p, &loops) != 0)
    }

    #[test]
    fn flags_equal_the_literal_tests_on_a_boat_scanned_and_perturbed() {
        // 8 planks × 8 000 points (every point enters the scene), the defaults otherwise.
        let dir = tempfile::tempdir().unwrap();
        let options = BoatOptions {
            planks: 8,
            points_per_plank: OVERLAP_POINTS,
            ..BoatOptions::default()
        };
        synth_boat(&options).unwrap().write(dir.path()).unwrap();
        let project = Project::load(dir.path().join("project.toml")).unwrap();
        let clouds = crate::assembly::read_clouds(&project).unwrap();
        let assembly = Assembly::setup(&project, &clouds).unwrap();
        let lambda = assembly.frame.length_to_solver(project.parameters.lambda);
        let scanned: Vec<Params> = assembly
            .pieces
            .iter()
            .map(|p| p.ruled.rest_params())
            .collect();
        // Every control point moved by up to ±5 cm (solver units) per coordinate, twists by up
        // to ±0.02 rad: seams open, close and cross.
        let mut rng = ChaCha8Rng::seed_from_u64(13);
        let step = assembly.frame.length_to_solver(0.05);
        let perturbed: Vec<Params> = scanned
            .iter()
            .map(|p| Params {
                control_points: p
                    .control_points
                    .iter()
                    .map(|q| q + Vec3::from_fn(|_, _| step * (2.0 * rng.random::<f64>() - 1.0)))
                    .collect(),
                twist: p
                    .twist
                    .iter()
                    .map(|t| t + 0.02 * (2.0 * rng.random::<f64>() - 1.0))
                    .collect(),
            })
            .collect();
        for (state, params) in [("scanned", &scanned), ("perturbed", &perturbed)] {
            let scene = OverlapScene::new(&assembly.pieces, params).unwrap();
            let partners = partner_points(&assembly.pieces, &assembly.sets, params);
            let flags = detect(&scene, &assembly.sets, &partners, lambda);
            let (mut pairs, mut flagged) = (0, 0);
            for ((set, pts), f) in assembly.sets.iter().zip(&partners).zip(&flags) {
                for (x, &flag) in pts.iter().zip(f) {
                    let literal = literal_overlaps(&scene, set.a, set.b, x, lambda);
                    assert_eq!(
                        flag, literal,
                        "{state}: set {} pair at {x:?}",
                        set.correspondence
                    );
                    pairs += 1;
                    flagged += usize::from(flag);
                }
            }
            // Both states have overlaps to find, and pairs that are not.
            assert!(
                flagged >= 10 && flagged < pairs,
                "{state}: {flagged} of {pairs} flagged"
            );
        }
    }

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
