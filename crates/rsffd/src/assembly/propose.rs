//! Proposing correspondence pairs along the seam of two adjacent components.
//!
//! The paper's correspondences are points picked by hand at fixed intervals along each seam
//! (the rope holes, [RS-FFD, Sect. 4.1]), points of the two timbers that coincide once built.
//! Here they are found from the clouds alone. Each cloud's facing band is cut into stations
//! along the seam, and at each station both clouds' edges are estimated and paired:
//!
//! ```text
//! band(a, b) = { x ∈ a : dist(x, b) ≤ G }                 (the facing boundary of a)
//! u          = principal axis of band(a, b),  t(x) = (x − x̄)·u
//! t_k        = t₀ + k S,  k = 0, 1, …                      (stations S apart, centred where both bands are)
//! Q          = { x ∈ band(a, b) : |t(x) − t_k| ≤ W/2 }     (a's window at station k)
//! c, n       = mean of Q, normal of its plane (least principal axis)
//! u' = normalise(u − (u·n) n),  w = n × u'   (pointing to b; u: see "Along the seam")
//! v₁ ≥ … ≥ v_K  the largest of (x − c)·w over Q;   e = v₁ + (v₁ − v_K) / (K − 1)  ("The edge")
//! E_a(t_k)   = c + (t_k − t(c) − e w·u) / (u'·u) · u' + e w   (a's edge at the station, t = t_k)
//! pairs k    = (E_a, E_b),  (E_a − h n_a, E_b − h n_b)     (n_b oriented as n_a)
//! ```
//!
//! and likewise `E_b(t_k)` on `band(b, a)`. The second pair of a station, `h` below the
//! surfaces, says that the two surfaces meet at the same angle as scanned (a row of pairs on one
//! line is a hinge).
//!
//! **The edge.** A cloud sampled uniformly up to its edge has its largest `v` short of the edge
//! by about one gap of the order statistics, so the edge `e` is the largest `v` plus the mean of
//! the `K − 1` gaps above `v_K` (the unbiased estimate of a uniform sample's end point). Pairing
//! the samples nearest the other cloud instead would pull the edges into each other by that
//! shortfall, a few centimetres at a few thousand points a plank. A scan's noise `σ` blurs the
//! edge the other way: where the window has `ρ σ ≥ NOISE_DENSITY` points per `σ` across (`ρ`
//! its points per unit `v`, over the window's whole `v` range), the largest `v` lie in the
//! noise's tail beyond the edge (by 4 mm a side at `σ` = 2 mm and 30 000 points a plank). There,
//! with the points uniform up to `E` and blurred by `N(0, σ²)` (isotropic noise), the expected
//! count above `v` is `ρ σ g((E − v)/σ)`, `g(z) = z Φ(z) + φ(z)`, and
//!
//! ```text
//! e = (1/K) Σ_{i<K} (v_i + σ z_i),   g(z_i) = (i + ½) / (ρ σ)
//! ```
//!
//! (each of the `K` largest put where its rank is expected; `σ → 0` gives `v_i + (i + ½)/ρ`).
//! `σ` is the RMS residual of the window's heights `(x − c)·n` about their least-squares
//! quadric in the window's two in-plane coordinates (the scatter about a smooth surface, not
//! its bend). Below `NOISE_DENSITY` the blur moves the largest `v` by less than the sampling
//! does and the uniform estimate stands.
//!
//! **Along the seam.** A long seam curves, so its chord `u` leaves the edge at its ends (by 4°
//! on the full-size synthetic boat's sheer seams); measured across `n × u'` the window's largest
//! `v` slid to its end along the edge, and the edges came out up to 3 cm past each other. So a
//! seam not measured across two timbers (as a butt joint is) is measured twice: the second time
//! each side's window is measured across its first-pass edge's direction there
//! (`E(t_{k+1}) − E(t_{k−1})`, one-sided at the ends), `u'` being that direction in the window's
//! plane, and the edge point is put where `(E − x̄)·u = t_k`. On the full-size synthetic boat this
//! and the noise's correction take the edges' error across the long seams from 8.9 to 1.5 mm RMS
//! (carried to the truth).
//!
//! **Shared ends.** Nothing in two smooth facing edges tells where along them a point belongs;
//! only where the timbers end does. An end of the seam is shared when neither cloud has a point
//! near the band's extreme point there (within `END_REACH · G`) that lies more than `G` past the
//! band's end: both timbers end there, as at a butt joint's two corners. When both ends are
//! shared, `b`'s band ends `(l_b, h_b)` (the end point of a uniform sample, as for `e`) are
//! carried onto `a`'s, `φ(t) = l_a + (t − l_b) (h_a − l_a) / (h_b − l_b)`, and the station at
//! `t_k` on `a` meets `b`'s at `φ⁻¹(t_k)`; otherwise both sides are taken at the same `t`, which
//! keeps their slide as scanned. At such a butt joint `t` is then measured across the two
//! timbers instead, along `u = normalise(ν_a + ν_b)`, `ν = n × p` of each cloud's points within
//! `BUTT_AXIS_WIDTHS` widths of the other (`p` their principal axis, `n` their least one, `ν`
//! oriented as the band's axis; only where those points are elongated and both `ν` within
//! `BUTT_AXIS_MAX_TURN_DEGREES` of that axis: timbers end to end), and the ends, windows
//! and stations follow it: a joint opened as a wedge has a trapezoidal band, whose principal
//! axis is off the joint (by up to 11° on the synthetic boats), which set the ends and the
//! edges centimetres off. One shared end alone does not set a seam's slide here: measured on the
//! synthetic boat at 3 000 points a plank, the end of a long seam is found only to a few
//! centimetres (one gap of the few points near a corner, and the end face is not square to the
//! seam's axis), which is no better than the slide as scanned and made the restoration worse. It
//! is kept ([`Seam::shared_ends`]) as one weak measurement among all the seams' of how far the
//! timbers slid ([`super::slide`]), which then moves the long seams' `b` ends.
//!
//! **Smoothing.** Each station's edge comes from a few dozen points; on a seam of at least
//! `SMOOTH_MIN_STATIONS` stations the four rows of pair ends (`E_a`, `E_b` and the points `h`
//! below them) are each replaced by their least-squares polynomial in `t_k` of degree
//! `min(SMOOTH_DEGREE, n / SMOOTH_STATIONS_PER_TERM)` (a timber's edge is smooth: a parabolic
//! bend and a linear twist on a smooth hull).
//!
//! Where the paper is silent: the default gap
//! `G = max(GAP_SPACINGS · spacing, GAP_WIDTH_FRACTION · width)` (spacing: the larger median
//! nearest-neighbour distance of the two clouds; width: the smaller of the two clouds' middle
//! principal extents `√(12 σ₂²)`, a timber's width), the default interval
//! `S = max(L / PAIRS_PER_SEAM, W₀ / 2)` (stations nearer than that share more than half of
//! their points), the window `W = max(S, W₀)`, `W₀ = EDGE_WINDOW_SPACINGS · spacing`,
//! `K = EDGE_POINTS`, `h = DEPTH_SPACINGS · spacing`; stations whose edge gap `‖E_a − E_b‖`
//! exceeds `median + OUTLIER_MADS · σ` of the seam's gaps are rejected,
//! `σ = max(1.4826 · MAD, SIGMA_FLOOR · median)`; smoothing follows the rejection.

use ffdkit_geom::Vec3;
use nalgebra::{Matrix3, SymmetricEigen};

use super::pair_check::CloudIndex;

/// Stations per seam when no interval is given (on seams longer than 20 half windows).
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

/// An end of a seam is shared when neither cloud has a point within this many gaps `G` of the
/// band's extreme point there that lies more than `G` past the band's end.
pub const END_REACH: f64 = 3.0;

/// Largest relative difference of the two clouds' seam lengths that shared ends may align
/// (more: the ends are not the same corners, and the slide is kept as scanned).
pub const MAX_END_STRETCH: f64 = 0.1;

/// A butt joint's seam axis runs across both timbers' long axes, each taken from the cloud's
/// points within this many widths (the narrower cloud's, [`width`]) of the other cloud.
pub const BUTT_AXIS_WIDTHS: f64 = 4.0;

/// Least elongation `√(λ₁/λ₂)` of those points for their long axis to be used.
pub const BUTT_AXIS_ELONGATION: f64 = 2.0;

/// Largest angle, in degrees, between the band's axis and the direction across a timber for the
/// seam to be taken across the timbers (more: the timbers lie side by side, not end to end).
pub const BUTT_AXIS_MAX_TURN_DEGREES: f64 = 30.0;

/// Fewest stations on a seam for its pair ends to be smoothed.
pub const SMOOTH_MIN_STATIONS: usize = 8;

/// Highest degree of the smoothing polynomial.
pub const SMOOTH_DEGREE: usize = 4;

/// Stations per term of the smoothing polynomial at least (the degree is lowered on seams of
/// fewer).
pub const SMOOTH_STATIONS_PER_TERM: usize = 4;

/// Points nearest the edge that estimate it at a station (`K`).
pub const EDGE_POINTS: usize = 10;

/// Window along the seam for a station's edge, in median point spacings (`W`, at least `S`).
pub const EDGE_WINDOW_SPACINGS: f64 = 24.0;

/// Largest extent of a station's window across the seam's axis, in gaps `G`, for it to hold one
/// stretch of edge (`one_stretch`; a strip's window is about `G` across, somewhat more where the
/// seam turns from its axis within the window).
pub const SPLIT_SPREAD: f64 = 2.5;

/// Points per noise deviation `σ` across a window's edge from which the edge is taken as
/// blurred by the noise (module documentation, "The edge"; below: as uniform up to it).
pub const NOISE_DENSITY: f64 = 2.0;

/// Depth of a station's second pair below the surfaces, in median point spacings (`h`).
pub const DEPTH_SPACINGS: f64 = 1.0;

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
    /// Whether both clouds end at both ends of the seam (a butt joint's corners), which then
    /// fix the slide along it; otherwise the stations pair the edges at the same place as
    /// scanned, until [`super::slide::align_slides`] moves the `b` ends.
    pub ends_aligned: bool,
    /// The seam's axis (unit): the direction of `t` along which its stations lie.
    pub axis: Vec3,
    /// How far the `b` ends were moved along the seam to undo its slide as scanned
    /// ([`super::slide::align_slides`]; 0 until then, and where the ends are aligned).
    pub slide: f64,
    /// The seam's ends where both clouds end (a long seam's shared corner), when not both are.
    pub shared_ends: Vec<SharedEnd>,
    /// The proposed pairs `(x_a, x_b)`, two a station (on the edges, then `h` below them).
    pub pairs: Vec<(Vec3, Vec3)>,
    /// Stations rejected as gap outliers.
    pub rejected: usize,
    /// Stations dropped because a window held two stretches of edge (`one_stretch`): the
    /// seam is not one strip along its axis (a cut across a closed surface is a loop).
    pub split: usize,
    /// Median edge gap `‖E_a − E_b‖` of the kept stations.
    pub median_gap: f64,
    /// Largest edge gap of the kept stations.
    pub max_gap: f64,
}

/// An end of a seam where both clouds end, as scanned.
#[derive(Debug, Clone, PartialEq)]
pub struct SharedEnd {
    /// `a`'s end on the seam's axis.
    pub point: Vec3,
    /// How far past `a`'s end `b`'s lies along the seam's axis, `e_b − e_a`.
    pub offset: f64,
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

/// A cloud's key for [`seam_sides`]: its largest principal variance and its number of points.
pub fn side_key(points: &[Vec3]) -> (f64, usize) {
    let (_, eig) = principal(points.iter().copied());
    (eig.eigenvalues.max(), points.len())
}

/// The two clouds `i`, `j` of a seam in the order the proposal takes them, `a` first: the
/// longer (the larger largest principal variance), then the one of more points, then `i` (keys
/// from [`side_key`]). The proposal is not symmetric in `a` and `b` (the seam's axis and
/// stations are `a`'s), so found seams are taken in this order, which does not depend on the
/// order in which a project lists its components.
pub fn seam_sides(i: usize, j: usize, keys: &[(f64, usize)]) -> (usize, usize) {
    let ((li, ni), (lj, nj)) = (keys[i], keys[j]);
    if lj > li || (lj == li && nj > ni) {
        (j, i)
    } else {
        (i, j)
    }
}

/// The default gap `G` of two clouds (module documentation).
pub fn default_max_gap(a: &[Vec3], ia: &CloudIndex, b: &[Vec3], ib: &CloudIndex) -> f64 {
    (GAP_SPACINGS * ia.spacing.max(ib.spacing)).max(GAP_WIDTH_FRACTION * width(a).min(width(b)))
}

/// The median of `v` (sorted in place; 0 when empty).
pub(super) fn median(v: &mut [f64]) -> f64 {
    v.sort_by(f64::total_cmp);
    v.get(v.len() / 2).copied().unwrap_or(0.0)
}

/// The points of `a`'s sample ([`CloudIndex::sample`], about [`super::pair_check::SAMPLE`] points spread
/// over it) within `max_gap` of the cloud `ib` indexes.
fn band(a: &[Vec3], ia: &CloudIndex, ib: &CloudIndex, max_gap: f64) -> Vec<Vec3> {
    ia.sample(a)
        .iter()
        .map(|&i| a[i])
        .filter(|p| ib.distance(p) <= max_gap)
        .collect()
}

/// A band's points and their positions `t` along the seam, sorted by `t` (stably: ties keep
/// the sample's order, itself independent of how the cloud is written), so that a station's
/// window `|t − t_k| ≤ W/2` is one contiguous run, found by bisection.
fn sorted_along(band: Vec<Vec3>, t: impl Fn(&Vec3) -> f64) -> (Vec<Vec3>, Vec<f64>) {
    let mut along: Vec<(f64, Vec3)> = band.into_iter().map(|p| (t(&p), p)).collect();
    along.sort_by(|x, y| x.0.total_cmp(&y.0));
    along.into_iter().map(|(s, p)| (p, s)).unzip()
}

/// A station's window: the points of `band` (sorted along the seam, [`sorted_along`], at
/// positions `ts`) with `|φ(t) − t_k| ≤ half`, `φ = to_a` the band's positions on `a`'s scale.
/// `φ` is non-decreasing (the identity, or [`SeamAlong::to_a`], whose scale is within
/// [`MAX_END_STRETCH`] of 1), and so is its rounding, so they are the run between two
/// bisections: `O(log n)` a station instead of a scan of the band.
fn window<'a>(
    band: &'a [Vec3],
    ts: &[f64],
    to_a: impl Fn(f64) -> f64,
    tk: f64,
    half: f64,
) -> &'a [Vec3] {
    let start = ts.partition_point(|&s| to_a(s) - tk < -half);
    let end = ts.partition_point(|&s| to_a(s) - tk <= half);
    &band[start..end]
}

/// Where a band ends along the seam, `(low, high)`, from its positions `ts` sorted ascending
/// (at least one): its extreme `t` moved out by the mean gap of the [`EDGE_POINTS`] extreme
/// ones (the end point of a uniform sample, as for the edge).
fn ends(ts: &[f64]) -> (f64, f64) {
    let k = EDGE_POINTS.min(ts.len()) - 1;
    let n = ts.len() - 1;
    let gap = |d: f64| if k > 0 { d / k as f64 } else { 0.0 };
    (ts[0] - gap(ts[k] - ts[0]), ts[n] + gap(ts[n] - ts[n - k]))
}

/// The slide of `b` along the seam: the map `φ(t_b) = scale t_b + offset` from `b`'s positions
/// along the seam to the positions of `a` they meet (module documentation, "Shared ends").
#[derive(Debug, Clone, Copy)]
struct SeamAlong {
    scale: f64,
    offset: f64,
}

impl SeamAlong {
    /// The map carrying `b`'s band ends `(low, high)` onto `a`'s when both ends are shared and
    /// that stretches `b` by at most [`MAX_END_STRETCH`]; `None` (as scanned) otherwise.
    fn from_ends(
        (la, ha): (f64, f64),
        (lb, hb): (f64, f64),
        [low, high]: [bool; 2],
    ) -> Option<Self> {
        let scale = (ha - la) / (hb - lb);
        (low && high && (scale - 1.0).abs() <= MAX_END_STRETCH).then_some(SeamAlong {
            scale,
            offset: la - scale * lb,
        })
    }

    /// `b` as scanned: `φ(t) = t`.
    const IDENTITY: SeamAlong = SeamAlong {
        scale: 1.0,
        offset: 0.0,
    };

    /// `φ(t_b)`.
    fn to_a(self, tb: f64) -> f64 {
        self.scale * tb + self.offset
    }

    /// `φ⁻¹(t_a)`.
    fn to_b(self, ta: f64) -> f64 {
        (ta - self.offset) / self.scale
    }
}

/// The direction across a timber near its end at a butt joint: `n × p` of the cloud's sample
/// points within `reach` of the other cloud (indexed as `other`), `p` their principal axis and
/// `n` their least one (the strip's normal); `None` unless the strip is elongated,
/// `λ₁ ≥ BUTT_AXIS_ELONGATION² λ₂` (a strip no longer than wide has no long axis).
fn across_timber(
    (cloud, index): (&[Vec3], &CloudIndex),
    other: &CloudIndex,
    reach: f64,
) -> Option<Vec3> {
    let strip: Vec<Vec3> = index
        .sample(cloud)
        .iter()
        .map(|&i| cloud[i])
        .filter(|p| other.distance(p) <= reach)
        .collect();
    let (_, eig) = principal(strip.iter().copied());
    let mut order = [0, 1, 2];
    order.sort_by(|&i, &j| eig.eigenvalues[i].total_cmp(&eig.eigenvalues[j]));
    let [least, middle, largest] = order;
    if strip.len() < 3
        || eig.eigenvalues[largest] < BUTT_AXIS_ELONGATION.powi(2) * eig.eigenvalues[middle]
    {
        return None;
    }
    let column = |k: usize| eig.eigenvectors.column(k).into_owned();
    column(least).cross(&column(largest)).try_normalize(1e-12)
}

/// Whether a station's window holds one stretch of edge: its points' extent across the seam's
/// axis `u` (the larger principal extent `√(12 λ)` of their offsets from their mean with the
/// `u` component removed) at most [`SPLIT_SPREAD`] gaps `G`. A band is `G` wide across; a slab
/// through a loop of edge, as a cut across a closed surface makes, holds two arcs the loop's
/// width apart.
fn one_stretch(window: &[Vec3], axis: Vec3, max_gap: f64) -> bool {
    if window.len() < 3 {
        return true;
    }
    let across = |p: &Vec3| p - p.dot(&axis) * axis;
    let (_, eig) = principal(window.iter().map(across));
    (12.0 * eig.eigenvalues.max().max(0.0)).sqrt() <= SPLIT_SPREAD * max_gap
}

/// One side's edge at a station: the point `E` and the window's normal `n` (module
/// documentation); `None` with fewer than `EDGE_POINTS + 2` points in the window. `local` is the
/// seam's direction at the station (the axis, or the tangent of the first pass's edges).
fn edge_at(
    window: &[Vec3],
    facing: Vec3,
    (mean, axis): (Vec3, Vec3),
    local: Vec3,
    t: f64,
) -> Option<(Vec3, Vec3)> {
    if window.len() < EDGE_POINTS + 2 {
        return None;
    }
    let (c, eig) = principal(window.iter().copied());
    let n = eig.eigenvectors.column(eig.eigenvalues.imin()).into_owned();
    let along = (local - local.dot(&n) * n).try_normalize(1e-12)?;
    let mut w = n.cross(&along);
    if (facing - c).dot(&w) < 0.0 {
        w = -w;
    }
    let mut v: Vec<f64> = window.iter().map(|p| (p - c).dot(&w)).collect();
    v.sort_by(|x, y| y.total_cmp(x));
    let e = edge_of(&v, scatter(window, c, (along, w, n)));
    // E = c + s along + e w at the station: (E − mean)·axis = t.
    let slide = (t - (c - mean).dot(&axis) - e * w.dot(&axis)) / along.dot(&axis);
    if !slide.is_finite() {
        return None;
    }
    Some((c + slide * along + e * w, n))
}

/// The scatter of `window`'s points about a smooth surface: the RMS residual of their heights
/// `(p − c)·n` from the least-squares quadric in `((p − c)·along, (p − c)·w)`.
fn scatter(window: &[Vec3], c: Vec3, (along, w, n): (Vec3, Vec3, Vec3)) -> f64 {
    let rows = window.len();
    let basis = nalgebra::DMatrix::from_fn(rows, 6, |i, j| {
        let d = window[i] - c;
        let (s, r) = (d.dot(&along), d.dot(&w));
        [1.0, s, r, s * s, s * r, r * r][j]
    });
    let h = nalgebra::DVector::from_fn(rows, |i, _| (window[i] - c).dot(&n));
    let Ok(coef) = basis.clone().svd(true, true).solve(&h, 1e-12) else {
        return 0.0;
    };
    let dof = rows.saturating_sub(6).max(1) as f64;
    ((h - basis * coef).norm_squared() / dof).sqrt()
}

/// `g(z) = z Φ(z) + φ(z)`: the expected count above `v`, per `ρ σ`, of points uniform (density
/// `ρ` per unit `v`) up to an edge `E` and blurred by `N(0, σ²)`, at `z = (E − v)/σ`.
fn tail_count(z: f64) -> f64 {
    let phi = (-0.5 * z * z).exp() / (2.0 * std::f64::consts::PI).sqrt();
    z * 0.5 * libm::erfc(-z / std::f64::consts::SQRT_2) + phi
}

/// The edge `e` of points uniform up to it along `v` and blurred by noise `σ`, from the values
/// `v` sorted descending (at least `EDGE_POINTS + 2`; module documentation, "The edge").
fn edge_of(v: &[f64], sigma: f64) -> f64 {
    let k = EDGE_POINTS;
    let last = v.len() - 1;
    let rho = last as f64 / (v[0] - v[last]).max(f64::MIN_POSITIVE);
    let density = rho * sigma;
    if !density.is_finite() || density < NOISE_DENSITY {
        return v[0] + (v[0] - v[k - 1]) / (k - 1) as f64;
    }
    // E = v_i + σ z_i, g(z_i) = (i + ½)/(ρ σ); g is increasing, from 0 at −∞, so bisection.
    let z = |i: usize| {
        let y = (i as f64 + 0.5) / density;
        let (mut lo, mut hi) = (-40.0, y + 1.0);
        for _ in 0..80 {
            let mid = 0.5 * (lo + hi);
            if tail_count(mid) < y {
                lo = mid;
            } else {
                hi = mid;
            }
        }
        0.5 * (lo + hi)
    };
    (0..k).map(|i| v[i] + sigma * z(i)).sum::<f64>() / k as f64
}

/// One station of a seam: its two pairs (the edges, and the points `h` below them), `a`'s
/// normal `n_a` there, its edge gap `‖E_a − E_b‖` and its position `t_k` along the seam.
struct Station {
    pairs: [(Vec3, Vec3); 2],
    normal: Vec3,
    gap: f64,
    t: f64,
}

/// Replaces each of a seam's four rows of pair ends (a's and b's edge, and the points below
/// them) by its least-squares polynomial in the station position `t` (module documentation,
/// "Smoothing"); seams of fewer than [`SMOOTH_MIN_STATIONS`] stations are left as they are.
fn smooth(stations: &mut [Station]) {
    let n = stations.len();
    if n < SMOOTH_MIN_STATIONS {
        return;
    }
    let degree = SMOOTH_DEGREE.min(n / SMOOTH_STATIONS_PER_TERM);
    let (lo, hi) = stations
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(l, h), s| {
            (l.min(s.t), h.max(s.t))
        });
    let (mid, half) = (0.5 * (lo + hi), (0.5 * (hi - lo)).max(f64::MIN_POSITIVE));
    let basis = nalgebra::DMatrix::from_fn(n, degree + 1, |i, j| {
        ((stations[i].t - mid) / half).powi(j as i32)
    });
    let svd = basis.clone().svd(true, true);
    for row in 0..4 {
        let values = nalgebra::DMatrix::from_fn(n, 3, |i, k| {
            let pair = &stations[i].pairs[row / 2];
            (if row % 2 == 0 { pair.0 } else { pair.1 })[k]
        });
        let Ok(coef) = svd.solve(&values, 1e-12) else {
            return;
        };
        let fitted = &basis * coef;
        for (i, s) in stations.iter_mut().enumerate() {
            let pair = &mut s.pairs[row / 2];
            let p = if row % 2 == 0 {
                &mut pair.0
            } else {
                &mut pair.1
            };
            *p = Vec3::new(fitted[(i, 0)], fitted[(i, 1)], fitted[(i, 2)]);
        }
    }
}

/// Proposes pairs between clouds `a` and `b` (indexed as `ia`, `ib`) within gap `max_gap`, one
/// station per interval `spacing` (default: module documentation), two pairs a station (module
/// documentation); `None` when the clouds do not come within `max_gap` of each other along a
/// stretch ([`MIN_BAND_POINTS`]).
///
/// # Errors
/// [`ProposeError`] for a non-positive interval or gap, or one giving too many pairs.
pub fn propose_seam(
    a: &[Vec3],
    ia: &CloudIndex,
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
    let (band_a, band_b) = (band(a, ia, ib, max_gap), band(b, ib, ia, max_gap));
    if band_a.len() < MIN_BAND_POINTS || band_b.len() < MIN_BAND_POINTS {
        return Ok(None);
    }
    let (mean, eig) = principal(band_a.iter().copied());
    let axis = eig.eigenvectors.column(eig.eigenvalues.imax()).into_owned();
    let t = |p: &Vec3| (p - mean).dot(&axis);
    let (band_a, ta) = sorted_along(band_a, t);
    let (band_b, tb) = sorted_along(band_b, t);
    let (ea, eb) = (ends(&ta), ends(&tb));
    // Whether a cloud reaches past its band's end (low: −1, high: +1) near that end.
    let continues =
        |(cloud, index): (&[Vec3], &CloudIndex), band: &[Vec3], ts: &[f64], end: f64, side: f64| {
            let extreme = ts
                .iter()
                .zip(band)
                .max_by(|x, y| (side * x.0).total_cmp(&(side * y.0)))
                .map_or(Vec3::zeros(), |(_, p)| *p);
            index.sample(cloud).iter().map(|&i| cloud[i]).any(|p| {
                (p - extreme).norm() <= END_REACH * max_gap && side * (t(&p) - end) > max_gap
            })
        };
    let shared = [(ea.0, eb.0, -1.0), (ea.1, eb.1, 1.0)].map(|(end_a, end_b, side)| {
        !continues((a, ia), &band_a, &ta, end_a, side)
            && !continues((b, ib), &band_b, &tb, end_b, side)
    });
    let mut fixed = SeamAlong::from_ends(ea, eb, shared);
    // One shared end: where both timbers end together (module documentation, "Shared ends").
    let shared_ends: Vec<SharedEnd> = [(ea.0, eb.0), (ea.1, eb.1)]
        .into_iter()
        .zip(shared)
        .filter(|&(_, s)| s && fixed.is_none())
        .map(|((end_a, end_b), _)| SharedEnd {
            point: mean + axis * end_a,
            offset: end_b - end_a,
        })
        .collect();
    // At a butt joint, t is measured across the two timbers (module documentation).
    let across = fixed.and_then(|_| {
        let reach = BUTT_AXIS_WIDTHS * width(a).min(width(b));
        let oriented = |c: (&[Vec3], &CloudIndex), other: &CloudIndex| {
            let v = across_timber(c, other, reach)?;
            let v = if v.dot(&axis) < 0.0 { -v } else { v };
            (v.dot(&axis) >= BUTT_AXIS_MAX_TURN_DEGREES.to_radians().cos()).then_some(v)
        };
        (oriented((a, ia), ib)? + oriented((b, ib), ia)?).try_normalize(1e-12)
    });
    let across_timbers = across.is_some();
    let (axis, band_a, ta, band_b, tb) = match across {
        Some(u) => {
            let t = |p: &Vec3| (p - mean).dot(&u);
            let ((band_a, ta), (band_b, tb)) = (sorted_along(band_a, t), sorted_along(band_b, t));
            fixed = SeamAlong::from_ends(ends(&ta), ends(&tb), shared);
            (u, band_a, ta, band_b, tb)
        }
        None => (axis, band_a, ta, band_b, tb),
    };
    let along = fixed.unwrap_or(SeamAlong::IDENTITY);
    let extent = |ts: &[f64]| (ts[0], ts[ts.len() - 1]);
    let ((la, ha), (lb, hb)) = (extent(&ta), extent(&tb));
    let (lb, hb) = (along.to_a(lb), along.to_a(hb));
    let (lo, hi) = (la.max(lb), ha.min(hb));
    if hi < lo {
        return Ok(None);
    }
    let length = hi - lo;
    let point_spacing = ia.spacing.max(ib.spacing);
    let min_window = EDGE_WINDOW_SPACINGS * point_spacing;
    let spacing = spacing.unwrap_or((length / PAIRS_PER_SEAM).max(0.5 * min_window));
    let count = if length > 0.0 {
        (length / spacing).floor() + 1.0
    } else {
        1.0
    };
    if 2.0 * count > MAX_PAIRS_PER_SEAM as f64 {
        return Err(ProposeError::TooManyPairs {
            spacing,
            length,
            count: 2.0 * count,
        });
    }
    let half = 0.5 * spacing.max(min_window);
    let depth = DEPTH_SPACINGS * point_spacing;
    let centre = |q: &[Vec3], band: &[Vec3]| {
        let q = if q.is_empty() { band } else { q };
        q.iter().sum::<Vec3>() / q.len() as f64
    };
    // Station k's position and both sides' windows (the same in both passes).
    let windows = |k: usize| {
        let tk = lo + 0.5 * (length - (count - 1.0) * spacing) + k as f64 * spacing;
        (
            tk,
            window(&band_a, &ta, |s| s, tk, half),
            window(&band_b, &tb, |s| along.to_a(s), tk, half),
        )
    };
    // Both edges at station k, along the directions `(u_a, u_b)` there.
    let edges = |k: usize, (ua, ub): (Vec3, Vec3)| {
        let (tk, qa, qb) = windows(k);
        let (ca, cb) = (centre(qa, &band_a), centre(qb, &band_b));
        Some((
            k,
            tk,
            edge_at(qa, cb, (mean, axis), ua, tk)?,
            edge_at(qb, ca, (mean, axis), ub, along.to_b(tk))?,
        ))
    };
    let (whole, split): (Vec<usize>, Vec<usize>) = (0..count as usize).partition(|&k| {
        let (_, qa, qb) = windows(k);
        one_stretch(qa, axis, max_gap) && one_stretch(qb, axis, max_gap)
    });
    let split = split.len();
    let mut found: Vec<_> = whole
        .into_iter()
        .filter_map(|k| edges(k, (axis, axis)))
        .collect();
    // A long seam curves: its edges again, along the first pass's edges (module documentation,
    // "Along the seam").
    if !across_timbers && found.len() >= 3 {
        let last = found.len() - 1;
        type Found = (usize, f64, (Vec3, Vec3), (Vec3, Vec3));
        let tangent = |i: usize, edge: fn(&Found) -> Vec3| {
            let (before, after) = (&found[i.saturating_sub(1)], &found[(i + 1).min(last)]);
            let d = (edge(after) - edge(before)).try_normalize(1e-12)?;
            Some(if d.dot(&axis) < 0.0 { -d } else { d })
        };
        let directions: Vec<Option<(Vec3, Vec3)>> = (0..found.len())
            .map(|i| Some((tangent(i, |f| f.2.0)?, tangent(i, |f| f.3.0)?)))
            .collect();
        found = found
            .iter()
            .zip(directions)
            .filter_map(|(f, d)| edges(f.0, d?))
            .collect();
    }
    let mut stations: Vec<Station> = Vec::new();
    let mut previous: Option<Vec3> = None;
    for (_, tk, (ea, na), (eb, nb)) in found {
        // One side of the surfaces along the whole seam (the rows are smoothed together).
        let na = match previous {
            Some(p) if na.dot(&p) < 0.0 => -na,
            _ => na,
        };
        previous = Some(na);
        let nb = if na.dot(&nb) < 0.0 { -nb } else { nb };
        stations.push(Station {
            pairs: [(ea, eb), (ea - depth * na, eb - depth * nb)],
            normal: na,
            gap: (ea - eb).norm(),
            t: tk,
        });
    }
    // Which side of the surfaces is "below" (the normals' sign, chained along the seam from an
    // eigenvector's arbitrary one): the side the two clouds' mass lies on, as seen from the
    // seam — the inside of a hull's bend, whatever the clouds' writing.
    let mass = {
        let all = ia
            .sample(a)
            .iter()
            .map(|&i| a[i])
            .chain(ib.sample(b).iter().map(|&i| b[i]));
        all.clone().sum::<Vec3>() / all.count().max(1) as f64
    };
    let side: f64 = stations
        .iter()
        .map(|s| s.normal.dot(&(mass - s.pairs[0].0)))
        .sum();
    if side > 0.0 {
        for s in &mut stations {
            let ((ea, eb), (da, db)) = (s.pairs[0], s.pairs[1]);
            s.pairs[1] = (2.0 * ea - da, 2.0 * eb - db);
        }
    }
    let mut gaps: Vec<f64> = stations.iter().map(|s| s.gap).collect();
    let med = median(&mut gaps);
    let mut deviations: Vec<f64> = gaps.iter().map(|g| (g - med).abs()).collect();
    let sigma = (1.4826 * median(&mut deviations)).max(SIGMA_FLOOR * med);
    let limit = med + OUTLIER_MADS * sigma;
    let (mut kept, rejected): (Vec<_>, Vec<_>) = stations.into_iter().partition(|s| s.gap <= limit);
    smooth(&mut kept);
    let mut kept_gaps: Vec<f64> = kept.iter().map(|s| s.gap).collect();
    let max_gap = kept_gaps.iter().copied().fold(0.0, f64::max);
    Ok(Some(Seam {
        length,
        spacing,
        ends_aligned: fixed.is_some(),
        axis,
        slide: 0.0,
        shared_ends,
        pairs: kept.into_iter().flat_map(|s| s.pairs).collect(),
        rejected: rejected.len(),
        split,
        median_gap: median(&mut kept_gaps),
        max_gap,
    }))
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::Rotation3;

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
        let seam = propose_seam(&a, &ia, &b, &ib, g, Some(0.1))
            .unwrap()
            .unwrap();
        assert!((seam.length - 2.0).abs() < 1e-9, "{}", seam.length);
        // 21 stations, two pairs each.
        assert_eq!(seam.pairs.len(), 42);
        let depth = DEPTH_SPACINGS * 0.01;
        for (k, (x, y)) in seam.pairs.iter().enumerate() {
            // a's edge y = 0.3 and b's edge y = 0.33 (the grid's last rows: every gap above
            // v_K is 0), straight across, on the plane or h below it (either side of it).
            assert!(
                (x.y - 0.3).abs() < 1e-9 && (y.y - 0.33).abs() < 1e-9,
                "{x} {y}"
            );
            assert!((x.x - 0.1 * (k / 2) as f64).abs() < 1e-9, "{k}: {x}");
            assert!((x.x - y.x).abs() < 1e-9);
            let z = if k % 2 == 0 { 0.0 } else { depth };
            assert!(
                (x.z.abs() - z).abs() < 1e-9 && (x.z - y.z).abs() < 1e-9,
                "{x} {y}"
            );
        }
        assert!((seam.median_gap - 0.03).abs() < 1e-9);
        // Default interval: L / 20, but at least half a window (24 spacings of 0.01); the
        // stations centred on the seam.
        let seam = propose_seam(&a, &ia, &b, &ib, g, None).unwrap().unwrap();
        assert!((seam.spacing - 0.12).abs() < 1e-9, "{}", seam.spacing);
        assert_eq!(seam.pairs.len(), 2 * 17);
        assert!(
            (seam.pairs[0].0.x - 0.04).abs() < 1e-9,
            "{}",
            seam.pairs[0].0
        );
        // Far apart: no seam; absurd intervals refused.
        let far = strip(1.0, 0.3);
        let ifar = CloudIndex::new(&far, 0.01);
        assert_eq!(propose_seam(&a, &ia, &far, &ifar, g, None).unwrap(), None);
        assert!(matches!(
            propose_seam(&a, &ia, &b, &ib, g, Some(1e-9)),
            Err(ProposeError::TooManyPairs { .. })
        ));
        assert!(matches!(
            propose_seam(&a, &ia, &b, &ib, g, Some(0.0)),
            Err(ProposeError::NotPositive { .. })
        ));
    }

    /// A butt joint: two strips end to end across a 2 cm gap, the second slid 3 cm along the
    /// joint. Both clouds end at both ends of the joint (its corners), so the pairs undo the
    /// slide; taken at the same place along the joint they would keep it.
    #[test]
    fn a_butt_joints_corners_undo_the_slide_along_it() {
        // Strips along y (0.3 wide): a on x ∈ [0, 1], b on x ∈ [1.02, 2.02], y + 0.03.
        let grid = |x0: f64, y0: f64| -> Vec<Vec3> {
            (0..=100)
                .flat_map(|i| {
                    (0..=30)
                        .map(move |j| Vec3::new(x0 + 0.01 * i as f64, y0 + 0.01 * j as f64, 0.0))
                })
                .collect()
        };
        let (a, b) = (grid(0.0, 0.0), grid(1.02, 0.03));
        let (ia, ib) = (CloudIndex::new(&a, 0.01), CloudIndex::new(&b, 0.01));
        let g = default_max_gap(&a, &ia, &b, &ib);
        let seam = propose_seam(&a, &ia, &b, &ib, g, None).unwrap().unwrap();
        assert!(seam.ends_aligned);
        assert!(seam.pairs.len() >= 2, "{}", seam.pairs.len());
        // To a tenth of the point spacing: the slide makes a's band uneven (its corner at y = 0
        // lies farther from b), which tilts the band's axis slightly off y.
        for (x, y) in &seam.pairs {
            assert!((y.y - x.y - 0.03).abs() < 1e-3, "{x} {y}");
            assert!(
                (x.x - 1.0).abs() < 1e-3 && (y.x - 1.02).abs() < 1e-3,
                "{x} {y}"
            );
        }
        // b ending 0.2 short of a's corner: one end shared only, the slide kept as scanned.
        let b: Vec<Vec3> = b.into_iter().filter(|p| p.y <= 0.13 + 1e-9).collect();
        let ib = CloudIndex::new(&b, 0.01);
        let seam = propose_seam(&a, &ia, &b, &ib, g, None).unwrap().unwrap();
        assert!(!seam.ends_aligned);
        for (x, y) in &seam.pairs {
            assert!((y.y - x.y).abs() < 1e-3, "{x} {y}");
        }
    }

    /// A station's window found by bisection on the sorted band holds exactly the points a
    /// scan of the band finds, `|φ(t) − t_k| ≤ W/2`, points on the window's bounds included,
    /// as scanned and through a stretched slide.
    #[test]
    fn a_window_by_bisection_is_the_scan_of_the_band() {
        use rand::{RngExt, SeedableRng};
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(5);
        // Positions on a grid of 1/64 (ties, and points exactly W/2 from a station: binary
        // fractions are exact) and random.
        let band: Vec<Vec3> = (0..300)
            .map(|i| Vec3::new((i / 2) as f64 / 64.0, 0.0, 0.0))
            .chain((0..400).map(|_| Vec3::new(rng.random_range(-0.1..2.1), 0.0, 0.0)))
            .collect();
        let (band, ts) = sorted_along(band, |p| p.x);
        assert!(ts.windows(2).all(|w| w[0] <= w[1]));
        let stretch = SeamAlong {
            scale: 1.0 + MAX_END_STRETCH,
            offset: -0.03,
        };
        for to_a in [SeamAlong::IDENTITY, stretch] {
            for k in 0..=16 {
                let (tk, half) = (k as f64 / 8.0, 0.125);
                let got = window(&band, &ts, |s| to_a.to_a(s), tk, half);
                if to_a.scale == 1.0 {
                    assert!(got.first().is_some_and(|p| tk - p.x == half) || k == 0);
                }
                let scanned: Vec<Vec3> = band
                    .iter()
                    .zip(&ts)
                    .filter(|(_, s)| (to_a.to_a(**s) - tk).abs() <= half)
                    .map(|(p, _)| *p)
                    .collect();
                assert_eq!(got, &scanned[..], "station {k}");
                assert!(!got.is_empty());
            }
        }
    }

    /// A wedge-opened butt joint on sparse samples: b turned 6° in the plane about its corner,
    /// so that the gap opens from 3 to 8 cm across the joint, and slid 2 cm along it. Its band
    /// is a trapezoid whose principal axis is off the joint; the pairs are placed along the
    /// direction across the two strips' long axes, and their ends meet where the strips meet.
    #[test]
    fn a_wedge_opened_butt_joint_gets_its_pairs_along_the_joint() {
        let turn = Rotation3::from_axis_angle(&Vec3::z_axis(), -6f64.to_radians());
        let origin = Vec3::new(2.03, 0.02, 0.0);
        let mut worst: f64 = 0.0;
        for seed in 0..4 {
            let a = random_rect(2.0, 0.5, 2000, 10 + seed);
            let b: Vec<Vec3> = random_rect(2.0, 0.5, 2000, 20 + seed)
                .iter()
                .map(|p| origin + turn * p)
                .collect();
            let (ia, ib) = (CloudIndex::new(&a, 0.01), CloudIndex::new(&b, 0.01));
            let g = default_max_gap(&a, &ia, &b, &ib);
            let seam = propose_seam(&a, &ia, &b, &ib, g, None).unwrap().unwrap();
            assert!(seam.ends_aligned && !seam.pairs.is_empty());
            for (x, y) in &seam.pairs {
                // Where along the joint each end lies, in its own strip's frame.
                let along_b = (turn.inverse() * (y - origin)).y;
                worst = worst.max((along_b - x.y).abs());
            }
        }
        assert!(worst < 0.015, "{worst}");
    }

    /// Two strips bent along circles about the origin (the seam an arc of radius 40 m, 0.2 rad
    /// long, 1 cm wide): its chord leaves the edges by up to 0.1 rad at its ends, yet every
    /// pair's ends lie on the two edges, to a third of the 1 cm point spacing. Measured across
    /// the chord (one pass), the windows' largest `v` slid to their ends and the pairs missed the
    /// edges by up to 2 cm.
    #[test]
    fn a_curved_seams_pairs_lie_on_its_edges() {
        let arc = |r0: f64, r1: f64| -> Vec<Vec3> {
            let rows = ((r1 - r0) / 0.01).round() as usize;
            (0..=800)
                .flat_map(|i| {
                    let theta = -0.1 + 0.2 * i as f64 / 800.0;
                    (0..=rows).map(move |j| {
                        let r = r0 + 0.01 * j as f64;
                        Vec3::new(r * theta.cos(), r * theta.sin(), 0.0)
                    })
                })
                .collect()
        };
        let (a, b) = (arc(39.7, 40.0), arc(40.01, 40.31));
        let (ia, ib) = (CloudIndex::new(&a, 0.01), CloudIndex::new(&b, 0.01));
        let g = default_max_gap(&a, &ia, &b, &ib);
        let seam = propose_seam(&a, &ia, &b, &ib, g, None).unwrap().unwrap();
        assert!(seam.pairs.len() >= 30, "{}", seam.pairs.len());
        let worst = seam
            .pairs
            .iter()
            .step_by(2)
            .map(|(x, y)| {
                (x.xy().norm() - 40.0)
                    .abs()
                    .max((y.xy().norm() - 40.01).abs())
            })
            .fold(0.0, f64::max);
        assert!(worst < 0.003, "{worst}");
    }

    /// A noisy edge: values uniform up to 0 and blurred by `N(0, σ²)`, 20 000 a metre (40
    /// points a σ). The uniform estimate's largest values lie in the noise's tail, past the
    /// edge by more than σ; the blurred model's lands within a fifth of σ. Sparse values (fewer
    /// than `NOISE_DENSITY` a σ) keep the uniform estimate.
    #[test]
    fn a_noisy_edge_is_found_where_the_points_end_not_where_the_noise_reaches() {
        use rand::{RngExt, SeedableRng};
        use rand_distr::{Distribution, Normal};
        let sigma = 0.002;
        let (mut model, mut uniform) = (0.0, 0.0);
        for seed in 0..8 {
            let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(seed);
            let noise = Normal::new(0.0, sigma).unwrap();
            let mut v: Vec<f64> = (0..2000)
                .map(|_| rng.random_range(-0.1..0.0) + noise.sample(&mut rng))
                .collect();
            v.sort_by(|x, y| y.total_cmp(x));
            model += edge_of(&v, sigma) / 8.0;
            uniform += edge_of(&v, 0.0) / 8.0;
        }
        assert!(uniform > sigma, "uniform estimate {uniform}");
        assert!(model.abs() < 0.2 * sigma, "blurred model {model}");
        // Sparse points (fewer than NOISE_DENSITY a σ): the uniform estimate.
        let v: Vec<f64> = (0..50).map(|i| -0.002 * i as f64).collect();
        assert_eq!(edge_of(&v, 0.001), edge_of(&v, 0.0));
    }

    /// Two tubes end to end, a 2 cm cut between them: the seam is a loop, and a slab of it across
    /// the band's axis holds two arcs of edge. Such stations are dropped and counted, so that the
    /// user is told; strips side by side have none.
    #[test]
    fn a_cut_across_a_tube_is_a_loop_and_its_stations_are_dropped() {
        let tube = |x0: f64| -> Vec<Vec3> {
            (0..=100)
                .flat_map(|i| {
                    (0..126).map(move |j| {
                        let phi = std::f64::consts::TAU * j as f64 / 126.0;
                        Vec3::new(x0 + 0.01 * i as f64, 0.2 * phi.cos(), 0.2 * phi.sin())
                    })
                })
                .collect()
        };
        let (a, b) = (tube(0.0), tube(1.02));
        let (ia, ib) = (CloudIndex::new(&a, 0.01), CloudIndex::new(&b, 0.01));
        let g = default_max_gap(&a, &ia, &b, &ib);
        let stations = |s: &Seam| s.split + s.rejected + s.pairs.len() / 2;
        let seam = propose_seam(&a, &ia, &b, &ib, g, None).unwrap().unwrap();
        assert!(
            2 * seam.split > stations(&seam),
            "{} of {}",
            seam.split,
            stations(&seam)
        );
        let (a, b) = (strip(0.0, 0.3), strip(0.33, 0.3));
        let (ia, ib) = (CloudIndex::new(&a, 0.01), CloudIndex::new(&b, 0.01));
        let seam = propose_seam(&a, &ia, &b, &ib, g, None).unwrap().unwrap();
        assert_eq!(seam.split, 0);
    }

    /// `n` points uniform on `[0, l] × [0, w]` (seeded).
    fn random_rect(l: f64, w: f64, n: usize, seed: u64) -> Vec<Vec3> {
        use rand::{RngExt, SeedableRng};
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(seed);
        (0..n)
            .map(|_| Vec3::new(rng.random_range(0.0..l), rng.random_range(0.0..w), 0.0))
            .collect()
    }

    /// `n` points uniform on `[0, 2] × [y0, y0 + w]` (seeded).
    fn random_strip(y0: f64, w: f64, n: usize, seed: u64) -> Vec<Vec3> {
        random_rect(2.0, w, n, seed)
            .into_iter()
            .map(|p| Vec3::new(p.x, y0 + p.y, 0.0))
            .collect()
    }

    /// Clouds larger than the band's sample ([`super::super::pair_check::SAMPLE`]) are
    /// thinned by their geometry, not their point order: the same strips with their points
    /// reversed and interleaved get the same pairs.
    #[test]
    fn large_clouds_get_the_same_pairs_in_any_point_order() {
        let (a, b) = (
            random_strip(0.0, 0.3, 60_000, 3),
            random_strip(0.31, 0.3, 60_000, 4),
        );
        let seam = |a: &[Vec3], b: &[Vec3]| {
            let (ia, ib) = (CloudIndex::new(a, 0.01), CloudIndex::new(b, 0.01));
            assert!(ia.sample(a).len() < a.len() && ib.sample(b).len() < b.len());
            let g = default_max_gap(a, &ia, b, &ib);
            propose_seam(a, &ia, b, &ib, g, None).unwrap().unwrap()
        };
        let reorder = |c: &[Vec3]| -> Vec<Vec3> {
            let (even, odd): (Vec<_>, Vec<_>) =
                c.iter().rev().enumerate().partition(|(i, _)| i % 2 == 0);
            odd.into_iter().chain(even).map(|(_, p)| *p).collect()
        };
        let (x, y) = (seam(&a, &b), seam(&reorder(&a), &reorder(&b)));
        assert_eq!(x.pairs.len(), y.pairs.len());
        assert!(x.pairs.len() >= 20, "{}", x.pairs.len());
        for ((a0, b0), (a1, b1)) in x.pairs.iter().zip(&y.pairs) {
            assert!(
                (a0 - a1).norm() < 1e-9 && (b0 - b1).norm() < 1e-9,
                "{a0} {a1}, {b0} {b1}"
            );
        }
    }

    /// On sparse random samples the edge estimate lands on the edges, where the samples nearest
    /// the other cloud lie short of them: strips touching at y = 0.3 (the truth of a seam) get
    /// pairs whose ends nearly meet, far nearer than their nearest samples do.
    #[test]
    fn sparse_samples_get_pairs_on_the_edges_not_short_of_them() {
        // 1 500 points on 0.6 m²: 5 cm apart on average, like a scanned plank at 3 000 points.
        let (a, b) = (
            random_strip(0.0, 0.3, 1500, 1),
            random_strip(0.3, 0.3, 1500, 2),
        );
        let (ia, ib) = (CloudIndex::new(&a, 0.01), CloudIndex::new(&b, 0.01));
        let g = default_max_gap(&a, &ia, &b, &ib);
        let seam = propose_seam(&a, &ia, &b, &ib, g, None).unwrap().unwrap();
        assert!(seam.pairs.len() >= 30, "{}", seam.pairs.len());
        let mean = |d: &mut dyn Iterator<Item = f64>| {
            let v: Vec<f64> = d.collect();
            v.iter().sum::<f64>() / v.len() as f64
        };
        // Edge estimates: the ends' distances from the true edge y = 0.3, and the pair gaps.
        let off = mean(
            &mut seam
                .pairs
                .iter()
                .flat_map(|(x, y)| [x, y])
                .map(|p| (p.y - 0.3).abs()),
        );
        // Across the seam (the slide along it, from the strips' shared ends, is below).
        let gap = mean(&mut seam.pairs.iter().map(|(x, y)| (x.yz() - y.yz()).norm()));
        let slide = mean(&mut seam.pairs.iter().map(|(x, y)| x.x - y.x));
        // The nearest samples: a's sample nearest b in each station's interval, and b's nearest.
        let near = mean(&mut seam.pairs.iter().step_by(2).map(|(x, _)| {
            a.iter()
                .filter(|p| (p.x - x.x).abs() <= 0.5 * seam.spacing)
                .map(|p| ib.distance(p))
                .fold(f64::INFINITY, f64::min)
        }));
        assert!(
            off < 0.25 * near && gap < 0.4 * near,
            "edge {off}, gap {gap}, nearest {near}"
        );
        // Both strips end at x = 0 and 2: the ends align them to within half their 2 cm point
        // spacing (the ends are found to about one gap of the few points near the corners).
        assert!(seam.ends_aligned);
        assert!(slide.abs() < 0.5 * 0.02, "slide {slide}");
    }
}
