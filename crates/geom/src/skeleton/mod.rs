//! Curve skeletons of elongated point clouds: one branch, its points ordered end to end.
//!
//! Two methods:
//! - [`l1_medial_skeleton`]: the L1-medial skeleton [Huang et al. 2013], localised L1-medians
//!   with repulsion and a growing neighbourhood, then branch tracing. Works for any bend.
//! - [`slice_skeleton`]: a fast path for plank-like clouds: slices along the principal axis,
//!   one centroid per slice. Only valid while every slice cuts the cloud once (a gentle bend).
//!
//! Both refuse clouds with no dominant direction (see [`MAX_VARIANCE_RATIO`]) and extend their
//! two end points to the extremes of the cloud (beyond the paper: the L1-medians of a branch end
//! see a one-sided neighbourhood and stop short of it; a directrix fitted between the skeleton's
//! extremes needs the whole length). The returned branch runs towards increasing coordinate along
//! the cloud's first principal axis.

mod l1;
mod slices;

pub use l1::{L1Options, l1_medial_skeleton};
pub use slices::slice_skeleton;

use rayon::prelude::*;

use crate::knn::KdTree3;
use crate::pca::Pca;
use crate::{GeomError, Vec3};

/// Fewest input points either skeleton accepts.
pub const MIN_POINTS: usize = 10;

/// Largest accepted ratio `λ₁ / λ₀` of the cloud's second to first principal variance. Above it
/// the cloud has no dominant direction (a sphere or a cube of points gives ≈ 1, a 12 m × 0.5 m
/// plank bent by 0.6 m ≈ 0.002, a half circle ≈ 0.19) and no single branch describes it.
pub const MAX_VARIANCE_RATIO: f64 = 0.5;

/// A one-branch curve skeleton: points ordered along the branch, end to end.
#[derive(Debug, Clone, PartialEq)]
pub struct Skeleton {
    /// Branch points in order, at least 2.
    pub points: Vec<Vec3>,
}

impl Skeleton {
    /// Length of the polyline through the points.
    pub fn length(&self) -> f64 {
        self.points.windows(2).map(|w| (w[1] - w[0]).norm()).sum()
    }

    /// Distance from `p` to the polyline (its segments, not only its vertices).
    pub fn distance_to(&self, p: &Vec3) -> f64 {
        match self.points.as_slice() {
            [] => f64::INFINITY,
            [only] => (p - only).norm(),
            pts => pts
                .windows(2)
                .map(|w| {
                    let (a, ab) = (w[0], w[1] - w[0]);
                    let t = ((p - a).dot(&ab) / ab.norm_squared()).clamp(0.0, 1.0);
                    if t.is_nan() {
                        (p - a).norm()
                    } else {
                        (p - a - t * ab).norm()
                    }
                })
                .fold(f64::INFINITY, f64::min),
        }
    }

    /// Symmetric vertex-to-polyline Hausdorff distance:
    /// `max(max_{a ∈ self} d(a, other), max_{b ∈ other} d(b, self))` over the vertices, with `d`
    /// the distance to the other polyline ([`Skeleton::distance_to`]). `O(n·m)`.
    pub fn hausdorff(&self, other: &Skeleton) -> f64 {
        let one_way = |a: &Skeleton, b: &Skeleton| {
            a.points
                .iter()
                .map(|p| b.distance_to(p))
                .fold(0.0, f64::max)
        };
        one_way(self, other).max(one_way(other, self))
    }
}

/// PCA of `points`, refusing too few points, non-finite ones and a cloud with no dominant
/// direction (`λ₁/λ₀ > MAX_VARIANCE_RATIO`, or all points equal).
fn dominant_axis(what: &str, points: &[Vec3]) -> Result<Pca, GeomError> {
    if points.len() < MIN_POINTS {
        return Err(GeomError::Degenerate {
            what: what.into(),
            message: format!(
                "{} points given, at least {MIN_POINTS} are needed",
                points.len()
            ),
        });
    }
    let pca = Pca::of(points)?;
    let [l0, l1, _] = pca.variances;
    let ratio = l1 / l0;
    if !(l0 > 0.0 && ratio <= MAX_VARIANCE_RATIO) {
        return Err(GeomError::Degenerate {
            what: what.into(),
            message: format!(
                "the cloud has no dominant direction: principal variance ratio λ1/λ0 = {ratio:.3} \
                 exceeds {MAX_VARIANCE_RATIO} (a blob or sphere of points, not an elongated \
                 timber)"
            ),
        });
    }
    Ok(pca)
}

/// Orders `branch` towards increasing `(p − centroid)·axis` and extends both ends to the cloud's
/// extremes. For each end `e`, with outward direction `d` the [`chord_tangent`] over `lookback`
/// and `C` the cloud points whose nearest branch point is `e`: the reach is
/// `ρ = max_{q ∈ C} (q − e)·d`; if `ρ > 0` the centre `c` of the end slab
/// `{q ∈ C : (q − e)·d ≥ ρ − lookback/4}` across `d` ([`midrange_across`]), moved along `d` to
/// the reach (`c + ((e + ρd − c)·d) d`), becomes the new end point: across the branch the slab's
/// centre, not `e + ρ d`, so that a small error in `d` tilts the slab instead of moving the end
/// sideways; its mid-range, not its centroid, because a slab cut obliquely through a tube samples
/// one side more densely (the centroid put tube ends 3–9 % of the radius off the centre line, the
/// mid-range under 5 %).
fn finish_branch(mut branch: Vec<Vec3>, cloud: &[Vec3], pca: &Pca, lookback: f64) -> Skeleton {
    let along = |p: &Vec3| (p - pca.centroid).dot(&pca.axes[0]);
    if along(&branch[branch.len() - 1]) < along(&branch[0]) {
        branch.reverse();
    }
    let tree = KdTree3::new(&branch);
    let last = branch.len() - 1;
    let dirs = [
        -chord_tangent(&branch, 0, lookback),
        chord_tangent(&branch, last, lookback),
    ];
    let ends = [0, last];
    let nearest: Vec<usize> = cloud.par_iter().map(|q| tree.nearest(q).0).collect();
    let mut new_ends = [None, None];
    for slot in 0..2 {
        let (e, d) = (branch[ends[slot]], dirs[slot]);
        if !d.iter().all(|c| c.is_finite()) {
            continue;
        }
        let cluster = || {
            cloud
                .iter()
                .zip(&nearest)
                .filter(|(_, k)| **k == ends[slot])
        };
        let reach = cluster()
            .map(|(q, _)| (q - e).dot(&d))
            .fold(f64::NEG_INFINITY, f64::max);
        if reach > 0.0 {
            let slab: Vec<Vec3> = cluster()
                .filter(|(q, _)| (*q - e).dot(&d) >= reach - 0.25 * lookback)
                .map(|(q, _)| *q)
                .collect();
            let c = midrange_across(&slab, &d);
            new_ends[slot] = Some(c + (e + reach * d - c).dot(&d) * d);
        }
    }
    if let Some(p) = new_ends[1] {
        branch.push(p);
    }
    if let Some(p) = new_ends[0] {
        branch.insert(0, p);
    }
    Skeleton { points: branch }
}

/// The centre of `points`' extent across the unit direction `d`: in the plane normal to `d`, the
/// midpoint of the range along each principal axis of the projected points. Unlike the centroid
/// it does not lean towards the side a slab cut obliquely through a tube samples more densely.
fn midrange_across(points: &[Vec3], d: &Vec3) -> Vec3 {
    let n = points.len() as f64;
    let centroid = points.iter().sum::<Vec3>() / n;
    let flat = |p: &Vec3| {
        let v = p - centroid;
        v - d * v.dot(d)
    };
    let cov = points
        .iter()
        .map(|p| {
            let v = flat(p);
            v * v.transpose()
        })
        .sum::<nalgebra::Matrix3<f64>>();
    let eig = cov.symmetric_eigen();
    let mut centre = centroid;
    for k in 0..3 {
        let axis: Vec3 = eig.eigenvectors.column(k).into();
        if axis.dot(d).abs() > 0.5 {
            continue; // the direction along d itself (zero variance after flattening)
        }
        let (lo, hi) = points
            .iter()
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), p| {
                let t = flat(p).dot(&axis);
                (lo.min(t), hi.max(t))
            });
        centre += axis * 0.5 * (lo + hi);
    }
    centre
}

/// Unit tangent of the polyline `branch` at vertex `k`: the chord between the vertices nearest
/// to arc length `span` before and after `k` (clamped to the ends; at least one vertex apart).
/// Not finite for coincident vertices.
fn chord_tangent(branch: &[Vec3], k: usize, span: f64) -> Vec3 {
    let last = branch.len() - 1;
    let (mut lo, mut run) = (k, 0.0);
    while lo > 0 && (run < span || lo == k) {
        run += (branch[lo] - branch[lo - 1]).norm();
        lo -= 1;
    }
    let (mut hi, mut run) = (k, 0.0);
    while hi < last && (run < span || hi == k) {
        run += (branch[hi + 1] - branch[hi]).norm();
        hi += 1;
    }
    (branch[hi] - branch[lo]).normalize()
}

#[cfg(test)]
mod tests;
