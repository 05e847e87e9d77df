//! Proposing correspondence pairs along the seam of two adjacent components.
//!
//! The paper's correspondences are points picked by hand at fixed intervals along each seam
//! (the rope holes, [RS-FFD, Sect. 4.1]); here they are found from the clouds alone:
//!
//! ```text
//! band(a, b) = { x ∈ a : dist(x, b) ≤ G }                 (the facing boundary of a)
//! u          = principal axis of band(a, b),  t(x) = (x − x̄)·u,  L = max t − min t
//! bin k      = { x ∈ band : ⌊(t(x) − min t) / S⌋ = k }     (fixed intervals S along the seam)
//! pair k     = (x_k, nearest point of b to x_k),  x_k = argmin_{x ∈ bin k} dist(x, b)
//! ```
//!
//! The point of each interval nearest the other cloud is `a`'s boundary point facing `b`; its
//! partner is `b`'s nearest point, its boundary point facing `a`. Where the paper is silent:
//! the default gap `G = max(GAP_SPACINGS · spacing, GAP_WIDTH_FRACTION · width)` (spacing: the
//! larger median nearest-neighbour distance of the two clouds; width: the smaller of the two
//! clouds' middle principal extents `√(12 σ₂²)`, a timber's width), the default interval
//! `S = L / PAIRS_PER_SEAM`, and pairs whose gap exceeds `median + OUTLIER_MADS · σ` of the seam's gaps
//! are rejected, `σ = max(1.4826 · MAD, SIGMA_FLOOR · median)`.

use ffdkit_geom::Vec3;
use nalgebra::{Matrix3, SymmetricEigen};

use super::pair_check::CloudIndex;

/// Pairs per seam when no interval is given.
pub const PAIRS_PER_SEAM: f64 = 20.0;

/// Most pairs one seam may get (a smaller interval is refused).
pub const MAX_PAIRS_PER_SEAM: usize = 100_000;

/// Default gap in median point spacings (the lower bound of `G`).
pub const GAP_SPACINGS: f64 = 5.0;

/// Default gap as a fraction of the narrower cloud's width.
pub const GAP_WIDTH_FRACTION: f64 = 1.0 / 3.0;

/// Pairs whose gap is more than this many robust deviations above the seam's median are
/// rejected as outliers.
pub const OUTLIER_MADS: f64 = 3.0;

/// The robust deviation is at least this fraction of the median gap (seams of equal gaps keep
/// every pair).
pub const SIGMA_FLOOR: f64 = 0.05;

/// Fewest band points that make a seam (fewer: the clouds only touch at a point).
pub const MIN_BAND_POINTS: usize = 3;

/// At most this many points of `a` are tested for the band (every k-th).
const BAND_SAMPLE: usize = 50_000;

/// Why no seam could be sampled.
#[derive(Debug, thiserror::Error, PartialEq)]
pub enum ProposeError {
    /// The interval asks for more than [`MAX_PAIRS_PER_SEAM`] pairs.
    #[error(
        "spacing {spacing} on a seam {length:.6} long gives {count} pairs, more than {MAX_PAIRS_PER_SEAM}; choose a larger --spacing"
    )]
    TooManyPairs {
        /// The interval asked for.
        spacing: f64,
        /// The seam length.
        length: f64,
        /// The pairs it would give.
        count: f64,
    },
    /// The interval or gap is not a finite positive length.
    #[error("{what} = {value} must be a finite length > 0")]
    NotPositive {
        /// `spacing` or `max_gap`.
        what: &'static str,
        /// The value given.
        value: f64,
    },
}

/// The pairs proposed on one seam.
#[derive(Debug, Clone, PartialEq)]
pub struct Seam {
    /// Length `L` of the seam along its principal axis, input units.
    pub length: f64,
    /// The interval `S` used.
    pub spacing: f64,
    /// The proposed pairs `(x_a, x_b)`.
    pub pairs: Vec<(Vec3, Vec3)>,
    /// Pairs rejected as gap outliers.
    pub rejected: usize,
    /// Median gap of the kept pairs.
    pub median_gap: f64,
    /// Largest gap of the kept pairs.
    pub max_gap: f64,
}

/// Mean and covariance eigen-decomposition of `points` (at least one).
fn principal(
    points: impl Iterator<Item = Vec3> + Clone,
) -> (Vec3, SymmetricEigen<f64, nalgebra::U3>) {
    let n = points.clone().count().max(1) as f64;
    let mean = points.clone().fold(Vec3::zeros(), |s, p| s + p) / n;
    let cov = points.fold(Matrix3::zeros(), |s, p| {
        let d = p - mean;
        s + d * d.transpose()
    }) / n;
    (mean, cov.symmetric_eigen())
}

/// The width of a cloud: its middle principal extent `√(12 σ₂²)` (the full width of a uniform
/// strip of that variance).
pub fn width(points: &[Vec3]) -> f64 {
    let (_, eig) = principal(points.iter().copied());
    let mut v: Vec<f64> = eig.eigenvalues.iter().map(|x| x.max(0.0)).collect();
    v.sort_by(f64::total_cmp);
    (12.0 * v[1]).sqrt()
}

/// The default gap `G` of two clouds (module documentation).
pub fn default_max_gap(a: &[Vec3], ia: &CloudIndex, b: &[Vec3], ib: &CloudIndex) -> f64 {
    (GAP_SPACINGS * ia.spacing.max(ib.spacing)).max(GAP_WIDTH_FRACTION * width(a).min(width(b)))
}

/// The median of `v` (sorted in place; 0 when empty).
fn median(v: &mut [f64]) -> f64 {
    v.sort_by(f64::total_cmp);
    v.get(v.len() / 2).copied().unwrap_or(0.0)
}

/// Proposes pairs from cloud `a` to cloud `b` (indexed as `ia`, `ib`) within gap `max_gap`, one
/// per interval `spacing` (default `L / PAIRS_PER_SEAM`); `None` when the clouds do not come
/// within `max_gap` of each other along a stretch ([`MIN_BAND_POINTS`]).
///
/// # Errors
/// [`ProposeError`] for a non-positive interval or gap, or one giving too many pairs.
pub fn propose_seam(
    a: &[Vec3],
    b: &[Vec3],
    ib: &CloudIndex,
    max_gap: f64,
    spacing: Option<f64>,
) -> Result<Option<Seam>, ProposeError> {
    for (what, value) in [("max_gap", Some(max_gap)), ("spacing", spacing)] {
        if let Some(value) = value.filter(|v| !(v.is_finite() && *v > 0.0)) {
            return Err(ProposeError::NotPositive { what, value });
        }
    }
    let step = a.len().div_ceil(BAND_SAMPLE).max(1);
    let band: Vec<(Vec3, f64)> = a
        .iter()
        .step_by(step)
        .map(|p| (*p, ib.distance(p)))
        .filter(|(_, d)| *d <= max_gap)
        .collect();
    if band.len() < MIN_BAND_POINTS {
        return Ok(None);
    }
    let (mean, eig) = principal(band.iter().map(|(p, _)| *p));
    let axis = eig.eigenvectors.column(eig.eigenvalues.imax()).into_owned();
    let t: Vec<f64> = band.iter().map(|(p, _)| (p - mean).dot(&axis)).collect();
    let (lo, hi) = t
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(l, h), &x| {
            (l.min(x), h.max(x))
        });
    let length = hi - lo;
    let spacing = spacing.unwrap_or(length / PAIRS_PER_SEAM);
    let count = (length / spacing).floor() + 1.0;
    if count > MAX_PAIRS_PER_SEAM as f64 {
        return Err(ProposeError::TooManyPairs {
            spacing,
            length,
            count,
        });
    }
    // A zero-length seam (all band points on one plane across the axis) is one interval.
    let bins = count as usize;
    let mut best: Vec<Option<(Vec3, f64)>> = vec![None; bins];
    for ((p, d), t) in band.iter().zip(&t) {
        let k = if spacing > 0.0 && length > 0.0 {
            (((t - lo) / spacing) as usize).min(bins - 1)
        } else {
            0
        };
        if best[k].is_none_or(|(_, e)| *d < e) {
            best[k] = Some((*p, *d));
        }
    }
    let candidates: Vec<(Vec3, Vec3, f64)> = best
        .into_iter()
        .flatten()
        .map(|(p, _)| {
            let (j, d) = ib.nearest(&p);
            (p, b[j], d)
        })
        .collect();
    let mut gaps: Vec<f64> = candidates.iter().map(|c| c.2).collect();
    let med = median(&mut gaps);
    let mut deviations: Vec<f64> = gaps.iter().map(|g| (g - med).abs()).collect();
    let sigma = (1.4826 * median(&mut deviations)).max(SIGMA_FLOOR * med);
    let limit = med + OUTLIER_MADS * sigma;
    let (kept, rejected): (Vec<_>, Vec<_>) = candidates.into_iter().partition(|c| c.2 <= limit);
    let mut kept_gaps: Vec<f64> = kept.iter().map(|c| c.2).collect();
    let max_gap = kept_gaps.iter().copied().fold(0.0, f64::max);
    Ok(Some(Seam {
        length,
        spacing,
        pairs: kept.into_iter().map(|(x, y, _)| (x, y)).collect(),
        rejected: rejected.len(),
        median_gap: median(&mut kept_gaps),
        max_gap,
    }))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A `w` wide, 2 m long grid of points 1 cm apart at `y0 ≤ y ≤ y0 + w`.
    fn strip(y0: f64, w: f64) -> Vec<Vec3> {
        let rows = (w / 0.01).round() as usize + 1;
        (0..=200)
            .flat_map(|i| {
                (0..rows).map(move |j| Vec3::new(0.01 * i as f64, y0 + 0.01 * j as f64, 0.0))
            })
            .collect()
    }

    #[test]
    fn two_strips_a_gap_apart_get_pairs_across_the_gap_at_fixed_intervals() {
        let (a, b) = (strip(0.0, 0.3), strip(0.33, 0.3));
        let (ia, ib) = (CloudIndex::new(&a, 0.01), CloudIndex::new(&b, 0.01));
        let g = default_max_gap(&a, &ia, &b, &ib);
        // width √12·σ of a uniform 0.3 strip ≈ 0.3 (a grid: slightly more), so G ≈ 0.1.
        assert!((g - 0.1).abs() < 0.01, "{g}");
        let seam = propose_seam(&a, &b, &ib, g, Some(0.1)).unwrap().unwrap();
        assert!((seam.length - 2.0).abs() < 1e-9, "{}", seam.length);
        assert_eq!(seam.pairs.len(), 21);
        for (x, y) in &seam.pairs {
            // a's edge row y = 0.3 and b's edge row y = 0.33, straight across.
            assert!(
                (x.y - 0.3).abs() < 1e-9 && (y.y - 0.33).abs() < 1e-9,
                "{x} {y}"
            );
            assert!((x.x - y.x).abs() < 1e-9);
        }
        assert!((seam.median_gap - 0.03).abs() < 1e-9);
        // Default interval: L / 20.
        let seam = propose_seam(&a, &b, &ib, g, None).unwrap().unwrap();
        assert!((seam.spacing - 0.1).abs() < 1e-9);
        // Far apart: no seam; absurd intervals refused.
        let far = strip(1.0, 0.3);
        let ifar = CloudIndex::new(&far, 0.01);
        assert_eq!(propose_seam(&a, &far, &ifar, g, None).unwrap(), None);
        assert!(matches!(
            propose_seam(&a, &b, &ib, g, Some(1e-9)),
            Err(ProposeError::TooManyPairs { .. })
        ));
        assert!(matches!(
            propose_seam(&a, &b, &ib, g, Some(0.0)),
            Err(ProposeError::NotPositive { .. })
        ));
    }
}
