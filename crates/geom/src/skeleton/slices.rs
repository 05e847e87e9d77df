//! Slice skeleton: centroids of slices across the principal axis (the fast path for planks).

use super::{Skeleton, dominant_axis, finish_branch};
use crate::{GeomError, Vec3};

/// Slice skeleton of an elongated cloud: cut `[t_min, t_max]`, the range of
/// `t_i = (p_i − c)·a₀` along the first principal axis `a₀` (centroid `c`), into `n_slices`
/// equal slices and take the centroid of each non-empty one, in order:
///
/// ```text
/// x_k = mean { p_i : ⌊(t_i − t_min) / Δ⌋ = k },   Δ = (t_max − t_min) / n_slices
/// ```
///
/// then extend both ends to the cloud's extremes (see the [module](super) documentation).
///
/// Valid while each slice cuts the cloud in one piece (a gently bent plank);
/// [`super::l1_medial_skeleton`] is the general method. A missing patch as wide as a good part
/// of a slice pulls that slice's centroid towards the points left (the L1 skeleton's wider
/// window shrugs it off). `O(n)` plus one nearest-neighbour query per point for the ends.
///
/// ```
/// use ffdkit_geom::{Vec3, skeleton::slice_skeleton};
/// // A 3.98 × 0.2 strip: its edges y = ±0.1, sampled in pairs.
/// let pts: Vec<Vec3> = (0..200)
///     .flat_map(|i| [-0.1, 0.1].map(|y| Vec3::new(i as f64 * 0.02, y, 0.0)))
///     .collect();
/// let skel = slice_skeleton(&pts, 8).unwrap();
/// assert_eq!(skel.points.len(), 10); // 8 centroids + 2 extended ends
/// assert!(skel.points.iter().all(|p| p.y.abs() < 1e-12 && p.z.abs() < 1e-12));
/// assert!((skel.length() - 3.98).abs() < 1e-9);
/// ```
///
/// # Errors
/// [`GeomError::Degenerate`] for fewer than [`super::MIN_POINTS`] points, `n_slices < 2`, fewer
/// than 2 non-empty slices, or no dominant direction (naming the variance ratio);
/// [`GeomError::NonFinite`] naming the first non-finite point.
pub fn slice_skeleton(points: &[Vec3], n_slices: usize) -> Result<Skeleton, GeomError> {
    const WHAT: &str = "slice skeleton";
    if n_slices < 2 {
        return Err(GeomError::Degenerate {
            what: WHAT.into(),
            message: format!("{n_slices} slices asked, at least 2 are needed"),
        });
    }
    let pca = dominant_axis(WHAT, points)?;
    let t: Vec<f64> = points
        .iter()
        .map(|p| (p - pca.centroid).dot(&pca.axes[0]))
        .collect();
    let (lo, hi) = t
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), &v| {
            (lo.min(v), hi.max(v))
        });
    let width = (hi - lo) / n_slices as f64;
    let mut sums = vec![(Vec3::zeros(), 0usize); n_slices];
    for (p, &ti) in points.iter().zip(&t) {
        let k = (((ti - lo) / width) as usize).min(n_slices - 1);
        sums[k].0 += p;
        sums[k].1 += 1;
    }
    let centroids: Vec<Vec3> = sums
        .iter()
        .filter(|s| s.1 > 0)
        .map(|(sum, count)| sum / *count as f64)
        .collect();
    if centroids.len() < 2 {
        return Err(GeomError::Degenerate {
            what: WHAT.into(),
            message: format!("only {} non-empty slice: use fewer slices", centroids.len()),
        });
    }
    Ok(finish_branch(centroids, points, &pca, width))
}
