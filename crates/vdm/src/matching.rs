//! Matching two closed outlines and sampling the constraint pairs [VDM 2007, Sect. 4.2], after
//! Cohen, Elber & Bar-Yehuda 1997 (matching by first-order differential features).
//!
//! Both outlines are normalised to `[0, 1]²` (each by its own bounding box) and counter-clockwise,
//! then resampled at `n` points equally spaced by arc length. A cyclic start offset is seeded by a
//! brute-force cyclic cross-correlation of the unit tangents and positions,
//!
//! ```text
//! s* = argmax_s Σ_i  t1_i · t2_{i+s}  −  w_p |p1_i − p2_{i+s}|²
//! ```
//!
//! then refined around `s*` by a monotone dynamic-programming alignment (dynamic time warping)
//! with the local cost `c(i, j) = (1 − t1_i · t2_j) + w_p |p1_i − p2_j|²`; the offset with the
//! cheapest alignment wins. The alignment path gives a monotone re-parametrisation `φ` from arc
//! fraction on C1 to arc fraction on C2, and the `f` constraint pairs are
//! `(C1(k/f), C2(φ(k/f)))` [VDM 2007, Eq. 3].

use ffdkit_geom::Vec2;
use ffdkit_geom::contour::resample_closed;
use ffdkit_geom::polygon::signed_area;

/// An affine normalisation `p ↦ (p − lo) ⊘ size` (component-wise) of a bounding box onto
/// `[0, 1]²` [VDM 2007, Sect. 4.2].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Normalisation {
    /// Lower corner of the box.
    pub lo: Vec2,
    /// Box size (both components positive).
    pub size: Vec2,
}

impl Normalisation {
    /// The normalisation of the box `[lo, hi]`.
    pub fn of_box(lo: Vec2, hi: Vec2) -> Self {
        Normalisation { lo, size: hi - lo }
    }

    /// `(p − lo) ⊘ size`.
    pub fn apply(&self, p: Vec2) -> Vec2 {
        (p - self.lo).component_div(&self.size)
    }

    /// `lo + q ⊙ size`.
    pub fn invert(&self, q: Vec2) -> Vec2 {
        self.lo + q.component_mul(&self.size)
    }
}

/// A closed polyline evaluated by arc-length fraction `s ∈ [0, 1)` (wrapped modulo 1).
#[derive(Debug, Clone, PartialEq)]
pub struct ArcPolyline {
    points: Vec<Vec2>,
    /// `cum[k]` = length from `points[0]` to `points[k]`; `cum[n]` = total (closing segment in).
    cum: Vec<f64>,
}

impl ArcPolyline {
    /// The closed polyline through `points` (at least 3, not all equal; the first is not repeated),
    /// made counter-clockwise if it is not.
    pub fn ccw(points: &[Vec2]) -> Self {
        let mut points = points.to_vec();
        if signed_area(&points) < 0.0 {
            points.reverse();
        }
        let n = points.len();
        let mut cum = Vec::with_capacity(n + 1);
        cum.push(0.0);
        for k in 0..n {
            cum.push(cum[k] + (points[(k + 1) % n] - points[k]).norm());
        }
        ArcPolyline { points, cum }
    }

    /// Total length.
    pub fn length(&self) -> f64 {
        self.cum[self.points.len()]
    }

    /// The vertices, counter-clockwise.
    pub fn points(&self) -> &[Vec2] {
        &self.points
    }

    /// The point at arc-length fraction `s` (any real; wrapped modulo 1).
    pub fn at(&self, s: f64) -> Vec2 {
        at_parameter(&self.points, &self.cum, s)
    }
}

/// The point at fraction `s` (wrapped modulo 1) of the closed polyline `points` whose vertex `k`
/// sits at parameter `cum[k]` (increasing from 0; `cum[n]` the total).
pub(crate) fn at_parameter(points: &[Vec2], cum: &[f64], s: f64) -> Vec2 {
    let n = points.len();
    let l = s.rem_euclid(1.0) * cum[n];
    let k = cum.partition_point(|&c| c <= l).clamp(1, n) - 1;
    let seg = cum[k + 1] - cum[k];
    let t = if seg > 0.0 { (l - cum[k]) / seg } else { 0.0 };
    points[k] + t * (points[(k + 1) % n] - points[k])
}

/// A constraint pair `(P1, P2)`: the point of C1 and the point of C2 it must map to.
pub type Pair = (Vec2, Vec2);

/// A monotone alignment path of sample index pairs `(i, j)`.
type Path = Vec<(usize, usize)>;

/// Parameters of [`match_curves`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MatchOptions {
    /// Points per outline for the alignment (`n`).
    pub samples: usize,
    /// Weight `w_p` of the squared position difference against the tangent term.
    pub position_weight: f64,
    /// Extra cost of a non-diagonal alignment step (a change of relative speed).
    pub step_penalty: f64,
    /// The DP alignment tries offsets `s* − r … s* + r` (in samples).
    pub refine: usize,
}

impl Default for MatchOptions {
    fn default() -> Self {
        MatchOptions {
            samples: 512,
            position_weight: 20.0,
            step_penalty: 0.01,
            refine: 8,
        }
    }
}

/// The result of matching C1 to C2: a monotone map `φ` from arc fraction on C1 to arc fraction
/// on C2, `φ(0) = shift`, `φ(1) = shift + 1`.
#[derive(Debug, Clone, PartialEq)]
pub struct CurveMatch {
    /// Arc fraction on C2 matched to C1's start point.
    pub shift: f64,
    /// Total alignment cost `Σ c(i, j)` along the path.
    pub cost: f64,
    /// `φ(i / n)` for `i = 0 … n`, non-decreasing, not wrapped.
    phi: Vec<f64>,
}

impl CurveMatch {
    /// `φ(s)` for `s ∈ [0, 1]` (linear between the alignment samples), not wrapped.
    pub fn eval(&self, s: f64) -> f64 {
        let n = self.phi.len() - 1;
        let x = s.clamp(0.0, 1.0) * n as f64;
        let i = (x.floor() as usize).min(n - 1);
        let t = x - i as f64;
        self.phi[i] + t * (self.phi[i + 1] - self.phi[i])
    }
}

/// Positions and unit tangents of `n` arc-length samples.
fn features(c: &ArcPolyline, n: usize) -> (Vec<Vec2>, Vec<Vec2>) {
    let p = resample_closed(c.points(), n);
    let t = (0..n)
        .map(|i| {
            let d = p[(i + 1) % n] - p[(i + n - 1) % n];
            let len = d.norm();
            if len > 0.0 { d / len } else { Vec2::zeros() }
        })
        .collect();
    (p, t)
}

/// Matches outline `c1` to outline `c2` (both normalised to `[0, 1]²`, counter-clockwise; see
/// the module documentation).
///
/// ```
/// use ffdkit_geom::Vec2;
/// use ffdkit_vdm::matching::{ArcPolyline, MatchOptions, match_curves};
/// // A square against the same square started at another corner: the match maps each point of
/// // the first onto the same point of the second, a quarter of the way round.
/// let corners = [(0.0, 0.0), (1.0, 0.0), (1.0, 1.0), (0.0, 1.0)].map(|(x, y)| Vec2::new(x, y));
/// let c1 = ArcPolyline::ccw(&corners);
/// let mut turned = corners;
/// turned.rotate_left(1);
/// let c2 = ArcPolyline::ccw(&turned);
/// let m = match_curves(&c1, &c2, &MatchOptions::default());
/// for s in [0.1, 0.3, 0.6, 0.9] {
///     let off = (m.eval(s) - (s - 0.25)).rem_euclid(1.0);
///     assert!(off.min(1.0 - off) < 0.02, "s = {s}: phi = {}", m.eval(s));
/// }
/// ```
pub fn match_curves(c1: &ArcPolyline, c2: &ArcPolyline, opts: &MatchOptions) -> CurveMatch {
    let n = opts.samples.max(8);
    let w = opts.position_weight;
    let (p1, t1) = features(c1, n);
    let (p2, t2) = features(c2, n);
    let local = |i: usize, j: usize| {
        (1.0 - t1[i % n].dot(&t2[j % n])) + w * (p1[i % n] - p2[j % n]).norm_squared()
    };
    // Seed: brute-force cyclic correlation.
    let seed = (0..n)
        .map(|s| (s, (0..n).map(|i| local(i, i + s)).sum::<f64>()))
        .min_by(|a, b| a.1.total_cmp(&b.1))
        .map(|(s, _)| s)
        .expect("n ≥ 8");
    let r = opts.refine.min(n / 2) as isize;
    let mut best: Option<(f64, usize, Path)> = None;
    for d in -r..=r {
        let s = (seed as isize + d).rem_euclid(n as isize) as usize;
        let (cost, path) = align(n, opts.step_penalty, |i, j| local(i, j + s));
        if best.as_ref().is_none_or(|b| cost < b.0) {
            best = Some((cost, s, path));
        }
    }
    let (cost, s, path) = best.expect("at least one offset tried");
    // φ(i/n) = (s + mean of the j matched to i) / n. Rows i = 0 and i = n are the same point of
    // C1: pool them (row n's j shifted by −n) so that φ(1) = φ(0) + 1 exactly.
    let mut sum = vec![0.0; n + 1];
    let mut count = vec![0usize; n + 1];
    for &(i, j) in &path {
        let (i, j) = if i == n {
            (0, j as f64 - n as f64)
        } else {
            (i, j as f64)
        };
        sum[i] += j;
        count[i] += 1;
    }
    let mut phi: Vec<f64> = (0..n)
        .map(|i| (s as f64 + sum[i] / count[i] as f64) / n as f64)
        .collect();
    phi.push(phi[0] + 1.0);
    CurveMatch {
        shift: phi[0],
        cost,
        phi,
    }
}

/// Dynamic time warping of the index sequences `0 … n` against `0 … n` under `cost`, with the
/// monotone steps (1, 1), (1, 0), (0, 1), the last two charged `step_penalty` extra (so the path
/// leaves the diagonal, i.e. the speeds differ, only where the features pay for it), from (0, 0)
/// to (n, n). Returns the total cost and the path, each `i` and each `j` visited at least once.
fn align(n: usize, step_penalty: f64, cost: impl Fn(usize, usize) -> f64) -> (f64, Path) {
    let m = n + 1;
    let mut acc = vec![f64::INFINITY; m * m];
    // Accumulated cost of reaching (i, j) from each predecessor: diagonal, from i − 1, from j − 1.
    let preds = |acc: &[f64], i: usize, j: usize| {
        let get = |ok: bool, k: usize, extra: f64| if ok { acc[k] + extra } else { f64::INFINITY };
        [
            get(i > 0 && j > 0, (i.max(1) - 1) * m + j.max(1) - 1, 0.0),
            get(i > 0, (i.max(1) - 1) * m + j, step_penalty),
            get(j > 0, i * m + j.max(1) - 1, step_penalty),
        ]
    };
    for i in 0..m {
        for j in 0..m {
            let prev = if i == 0 && j == 0 {
                0.0
            } else {
                preds(&acc, i, j).into_iter().fold(f64::INFINITY, f64::min)
            };
            acc[i * m + j] = prev + cost(i, j);
        }
    }
    let mut path = vec![(n, n)];
    let (mut i, mut j) = (n, n);
    while i > 0 || j > 0 {
        let [diag, up, left] = preds(&acc, i, j);
        if diag <= up && diag <= left {
            (i, j) = (i - 1, j - 1);
        } else if up <= left {
            i -= 1;
        } else {
            j -= 1;
        }
        path.push((i, j));
    }
    path.reverse();
    (acc[m * m - 1], path)
}

/// The `f` constraint pairs `(C1(k/f), C2(φ(k/f)))`, `k = 0 … f − 1` [VDM 2007, Eq. 3].
pub fn constraint_pairs(c1: &ArcPolyline, c2: &ArcPolyline, m: &CurveMatch, f: usize) -> Vec<Pair> {
    (0..f)
        .map(|k| {
            let s = k as f64 / f as f64;
            (c1.at(s), c2.at(m.eval(s)))
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::TAU;

    /// A lopsided star-ish blob, normalised to [0, 1]², sampled at angles `theta(u)`.
    fn blob(count: usize, theta: impl Fn(f64) -> f64) -> Vec<Vec2> {
        let pts: Vec<Vec2> = (0..count)
            .map(|k| {
                let a = theta(k as f64 / count as f64);
                let r = 1.0 + 0.25 * (3.0 * a).cos() + 0.15 * (2.0 * a).sin();
                Vec2::new(r * a.cos(), r * a.sin())
            })
            .collect();
        let lo = pts.iter().fold(pts[0], |m, p| m.inf(p));
        let hi = pts.iter().fold(pts[0], |m, p| m.sup(p));
        let n = Normalisation::of_box(lo, hi);
        pts.iter().map(|&p| n.apply(p)).collect()
    }

    #[test]
    fn recovers_the_shift_of_a_reparametrised_copy() {
        let c1 = ArcPolyline::ccw(&blob(1500, |u| TAU * u));
        for start in [0.7, 2.9, 5.1] {
            // Same curve, another start angle and a non-uniform speed (point spacing varies 3:1).
            let c2 = ArcPolyline::ccw(&blob(1100, |u| start + TAU * (u + 0.08 * (TAU * u).sin())));
            let m = match_curves(&c1, &c2, &MatchOptions::default());
            // Oracle: the arc fraction on C2 of the point nearest to C1's start.
            let expect = (0..20_000)
                .map(|k| k as f64 / 20_000.0)
                .min_by(|&a, &b| {
                    (c2.at(a) - c1.at(0.0))
                        .norm()
                        .total_cmp(&(c2.at(b) - c1.at(0.0)).norm())
                })
                .unwrap();
            let diff = (m.eval(0.0) - expect + 0.5).rem_euclid(1.0) - 0.5;
            assert!(
                diff.abs() < 3.0 / 512.0,
                "start {start}: shift {} vs {expect}",
                m.eval(0.0)
            );
            // Matched points coincide all the way round.
            for k in 0..200 {
                let s = k as f64 / 200.0;
                let d = (c1.at(s) - c2.at(m.eval(s))).norm();
                assert!(d < 0.01, "start {start}, s {s}: matched points {d} apart");
            }
        }
    }

    #[test]
    fn map_is_monotone_and_spans_one_turn() {
        let c1 = ArcPolyline::ccw(&blob(400, |u| TAU * u));
        let square = [
            Vec2::new(0.0, 0.0),
            Vec2::new(1.0, 0.0),
            Vec2::new(1.0, 1.0),
            Vec2::new(0.0, 1.0),
        ];
        let c2 = ArcPolyline::ccw(&square);
        let m = match_curves(
            &c1,
            &c2,
            &MatchOptions {
                samples: 128,
                ..Default::default()
            },
        );
        let vals: Vec<f64> = (0..=300).map(|k| m.eval(k as f64 / 300.0)).collect();
        assert!(vals.windows(2).all(|w| w[1] >= w[0]));
        assert!(
            (vals[300] - vals[0] - 1.0).abs() < 2.0 / 128.0,
            "{} {}",
            vals[0],
            vals[300]
        );
        let pairs = constraint_pairs(&c1, &c2, &m, 40);
        assert_eq!(pairs.len(), 40);
        // Targets lie on the square's boundary.
        for (_, q) in pairs {
            let d = q.x.min(q.y).min(1.0 - q.x).min(1.0 - q.y);
            assert!(d.abs() < 1e-12, "{q:?}");
        }
    }

    #[test]
    fn clockwise_input_is_reversed_and_arc_fraction_is_uniform() {
        let cw = [
            Vec2::new(0.0, 0.0),
            Vec2::new(0.0, 1.0),
            Vec2::new(2.0, 1.0),
            Vec2::new(2.0, 0.0),
        ];
        let c = ArcPolyline::ccw(&cw);
        assert!(signed_area(c.points()) > 0.0);
        assert_eq!(c.length(), 6.0);
        // Reversed order starts at (2, 0); a quarter of the length (1.5) is (1.5, 1).
        assert!((c.at(0.25) - Vec2::new(1.5, 1.0)).norm() < 1e-12);
        assert!((c.at(1.25) - c.at(0.25)).norm() < 1e-12, "wraps modulo 1");
        let n = Normalisation::of_box(Vec2::new(1.0, 2.0), Vec2::new(3.0, 6.0));
        assert!((n.apply(Vec2::new(2.0, 3.0)) - Vec2::new(0.5, 0.25)).norm() < 1e-15);
        assert!((n.invert(Vec2::new(0.5, 0.25)) - Vec2::new(2.0, 3.0)).norm() < 1e-15);
    }
}
