//! Thinning a cloud without looking at how it is written: the same points in another order,
//! rotated, moved or scaled thin to the same points.
//!
//! Every sub-sample an algorithm draws from a scan (the skeleton's inputs, the overlap test's
//! points) decides part of its answer; drawn by file position or at random, it makes the answer
//! depend on the point order, and on the last bits of the coordinates wherever a choice sits on
//! a near-tie. Here the choices are made in the cloud's own principal frame (centroid `c`, axes
//! `a_k`, coordinates `p'_k = (p − c)·a_k`):
//!
//! - the canonical order: the points sorted by `(|p'_0|, |p'_1|, |p'_2|)` (ties by index). It
//!   does not depend on the input order nor on the axes' signs; two points swap places only
//!   where their keys tie to within the coordinates' rounding, which among `n` points spread over
//!   an extent `E` happens about `n² ε / E` times (`ε` the rounding).
//! - [`voxel_thin`]: one point per occupied cell of a cubic grid of side `h` centred on `c` and
//!   aligned with the axes (cell `k = ⌊p'/h + ½⌋`, so flipping an axis maps the grid onto
//!   itself), the point nearest its cell's centre; `h` is searched so that about `target`
//!   cells are occupied. A rounding `ε` moves a point across a cell face with probability
//!   ~`ε / h`, so about `n ε / h` choices change — for a 150 000-point scan at a 4·10⁶ m offset
//!   (`ε` ≈ 10⁻⁹ m, `h` ≈ 1 mm) a fraction of one point, where a draw in the canonical order
//!   changes hundreds.

use rayon::prelude::*;

use crate::Vec3;
use crate::pca::Pca;

/// Cell-size search passes of [`voxel_thin`] at most.
const SEARCH_PASSES: usize = 8;

/// [`voxel_thin`] accepts a cell size once the occupied cells are within this fraction below the
/// target.
const SEARCH_SLACK: f64 = 0.2;

/// The principal coordinates `p'` of every point (module documentation).
fn principal(points: &[Vec3], pca: &Pca) -> Vec<Vec3> {
    points
        .par_iter()
        .map(|p| {
            let d = p - pca.centroid;
            Vec3::new(
                d.dot(&pca.axes[0]),
                d.dot(&pca.axes[1]),
                d.dot(&pca.axes[2]),
            )
        })
        .collect()
}

/// The indices `idx` sorted by their points' absolute principal coordinates, ties by index.
fn sort_canonically(idx: &mut [usize], local: &[Vec3]) {
    idx.par_sort_unstable_by(|&i, &j| {
        let (a, b) = (local[i].abs(), local[j].abs());
        a.x.total_cmp(&b.x)
            .then(a.y.total_cmp(&b.y))
            .then(a.z.total_cmp(&b.z))
            .then(i.cmp(&j))
    });
}

/// The cell of principal coordinates `p` in the grid of side `h` (module documentation), packed
/// into one integer (21 bits per axis, offset to be non-negative; a grid is at most 2²⁰ cells
/// across either side of the centroid, which the cell sizes searched for never approach).
fn cell(p: &Vec3, h: f64) -> u64 {
    const HALF: i64 = 1 << 20;
    let k = |c: f64| ((c / h + 0.5).floor() as i64).clamp(-HALF, HALF - 1) + HALF;
    ((k(p.x) as u64) << 42) | ((k(p.y) as u64) << 21) | k(p.z) as u64
}

/// Occupied cells of the grid of side `h`.
fn occupied(local: &[Vec3], h: f64) -> usize {
    let mut cells: Vec<u64> = local.par_iter().map(|p| cell(p, h)).collect();
    cells.par_sort_unstable();
    cells.dedup();
    cells.len()
}

/// The centre of packed cell `c` at side `h`.
fn centre(c: u64, h: f64) -> Vec3 {
    const HALF: i64 = 1 << 20;
    let k = |shift: u32| (((c >> shift) & ((1 << 21) - 1)) as i64 - HALF) as f64 * h;
    Vec3::new(k(42), k(21), k(0))
}

/// Indices of at most `target` points of `points`, one per occupied grid cell (module
/// documentation), in the canonical order; all of them when there are at most `target`.
/// `pca` is the points' own [`Pca`].
///
/// The cell side is searched (at most a few sorting passes over the cloud) for between
/// `(1 − 0.2) target` and `target` occupied cells; should the search end above `target`, the
/// first `target` cells in the canonical order are kept.
///
/// ```
/// use ffdkit_geom::{Vec3, pca::Pca, thin::voxel_thin};
/// // A 2 × 1 sheet of 200 × 100 points thins to about 1 000, spread over the whole sheet.
/// let pts: Vec<Vec3> = (0..20_000)
///     .map(|i| Vec3::new(0.01 * (i % 200) as f64, 0.01 * (i / 200) as f64, 0.0))
///     .collect();
/// let kept = voxel_thin(&pts, &Pca::of(&pts).unwrap(), 1000);
/// assert!(kept.len() <= 1000 && kept.len() >= 800, "{}", kept.len());
/// assert!(kept.iter().any(|&i| pts[i].x < 0.1) && kept.iter().any(|&i| pts[i].x > 1.9));
/// ```
pub fn voxel_thin(points: &[Vec3], pca: &Pca, target: usize) -> Vec<usize> {
    PrincipalCloud::new(points, pca).voxel_thin(target)
}

/// A cloud in its principal coordinates, to thin it to several sizes ([`voxel_thin`]) for the
/// price of one change of coordinates.
pub struct PrincipalCloud {
    local: Vec<Vec3>,
}

impl PrincipalCloud {
    /// `points` in the principal frame of `pca` (the points' own [`Pca`]).
    pub fn new(points: &[Vec3], pca: &Pca) -> Self {
        PrincipalCloud {
            local: principal(points, pca),
        }
    }

    /// [`voxel_thin`] of the cloud.
    pub fn voxel_thin(&self, target: usize) -> Vec<usize> {
        thin_local(&self.local, target)
    }
}

/// [`voxel_thin`] on principal coordinates `local`.
fn thin_local(local: &[Vec3], target: usize) -> Vec<usize> {
    if local.len() <= target || target == 0 {
        let mut idx: Vec<usize> = if target == 0 {
            Vec::new()
        } else {
            (0..local.len()).collect()
        };
        sort_canonically(&mut idx, local);
        return idx;
    }
    // The occupied count falls as a power of the cell side (h⁻² for a surface, h⁻³ for a
    // volume): secant steps on log count against log h from the bounding box's cell for
    // `target` cells of a volume.
    let extent = local.iter().fold(Vec3::zeros(), |m, p| m.sup(&p.abs())) * 2.0;
    let volume = extent.map(|e| e.max(1e-12 * extent.max())).product();
    let goal = (1.0 - 0.5 * SEARCH_SLACK) * target as f64;
    let mut h = (volume / goal).cbrt();
    let mut best: Option<(f64, usize)> = None;
    let mut last: Option<(f64, usize)> = None;
    for _ in 0..SEARCH_PASSES {
        let n = occupied(local, h);
        let fits = n <= target;
        if fits && best.is_none_or(|(_, m)| n > m) {
            best = Some((h, n));
        }
        if fits && n as f64 >= (1.0 - SEARCH_SLACK) * target as f64 {
            break;
        }
        // The local exponent from the last two passes (a surface's 2 to begin with).
        let slope = match last {
            Some((h0, n0)) if n0 != n && h0 != h => {
                ((n as f64).ln() - (n0 as f64).ln()) / (h.ln() - h0.ln())
            }
            _ => -2.0,
        }
        .clamp(-3.0, -0.5);
        last = Some((h, n));
        h *= ((goal.ln() - (n as f64).ln()) / slope).exp();
    }
    let h = best.map_or(h, |(h, _)| h);
    // One point per cell: the nearest to the cell's centre (ties by index).
    let mut cells: Vec<(u64, f64, usize)> = local
        .par_iter()
        .enumerate()
        .map(|(i, p)| {
            let c = cell(p, h);
            (c, (p - centre(c, h)).norm_squared(), i)
        })
        .collect();
    cells.par_sort_unstable_by(|a, b| a.0.cmp(&b.0).then(a.1.total_cmp(&b.1)).then(a.2.cmp(&b.2)));
    cells.dedup_by(|later, first| later.0 == first.0);
    let mut kept: Vec<usize> = cells.into_iter().map(|(_, _, i)| i).collect();
    sort_canonically(&mut kept, local);
    kept.truncate(target);
    kept
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::{Rotation3, Unit};
    use rand::{RngExt, SeedableRng};
    use rand_chacha::ChaCha8Rng;

    /// A noisy, curved strip of `n` points, 10 × 1 × 0.2.
    fn strip(n: usize) -> Vec<Vec3> {
        let mut rng = ChaCha8Rng::seed_from_u64(3);
        (0..n)
            .map(|_| {
                let (u, v): (f64, f64) = (rng.random_range(0.0..10.0), rng.random_range(0.0..1.0));
                Vec3::new(u, v, 0.02 * (u - 5.0).powi(2) + rng.random_range(0.0..0.01))
            })
            .collect()
    }

    /// The kept points of `points`, as points.
    fn kept(points: &[Vec3], target: usize) -> Vec<Vec3> {
        voxel_thin(points, &Pca::of(points).unwrap(), target)
            .into_iter()
            .map(|i| points[i])
            .collect()
    }

    #[test]
    fn the_same_points_are_kept_in_any_order_orientation_and_scale() {
        let pts = strip(30_000);
        let base = kept(&pts, 2000);
        assert!(base.len() <= 2000 && base.len() >= 1600, "{}", base.len());
        let reversed: Vec<Vec3> = pts.iter().rev().copied().collect();
        assert_eq!(kept(&reversed, 2000), base);
        let rot = Rotation3::from_axis_angle(&Unit::new_normalize(Vec3::new(0.3, -0.5, 0.8)), 2.1);
        let (s, t) = (1000.0, Vec3::new(5e5, 4.1e6, 50.0));
        let moved: Vec<Vec3> = reversed.iter().map(|p| rot * p * s + t).collect();
        let back: Vec<Vec3> = kept(&moved, 2000)
            .iter()
            .map(|p| rot.inverse() * (p - t) / s)
            .collect();
        assert_eq!(back.len(), base.len());
        let worst = back
            .iter()
            .zip(&base)
            .map(|(a, b)| (a - b).norm())
            .fold(0.0, f64::max);
        assert!(worst < 1e-6, "the kept points differ by {worst:e}");
    }

    #[test]
    fn thinning_covers_the_cloud_evenly_and_keeps_small_clouds_whole() {
        let pts = strip(30_000);
        let k = kept(&pts, 1000);
        // Every tenth of the strip's length keeps a share within a factor of 2 of the mean.
        let mut bins = [0usize; 10];
        for p in &k {
            bins[(p.x as usize).min(9)] += 1;
        }
        let mean = k.len() as f64 / 10.0;
        assert!(
            bins.iter()
                .all(|&b| (b as f64) > 0.5 * mean && (b as f64) < 2.0 * mean),
            "{bins:?}"
        );
        let small = strip(500);
        assert_eq!(
            voxel_thin(&small, &Pca::of(&small).unwrap(), 1000).len(),
            500
        );
        assert!(voxel_thin(&small, &Pca::of(&small).unwrap(), 0).is_empty());
    }
}
