//! Fast closest-point projection onto an open curve that runs monotonically along its chord,
//! certified against the exact search of [`Curve::project`].
//!
//! For many query points (embedding a scan of millions of points in a timber's directrix) the
//! exact search samples every span and refines each discrete minimum. A curve whose coordinate
//! along its chord, `u(t) = (C(t) − C(a))·e` with `e` the unit chord, grows strictly tabulates
//! `u ↦ t`; a query `P` then starts Newton at `t₀ = t(u(P))` and refines once. The answer is
//! *certified* to be the global closest point, or the exact search runs instead:
//!
//! ```text
//! f(t) = ½‖C(t) − P‖²,   f''(t) = ‖C'(t)‖² + C''(t)·(C(t) − P) ≥ c² − A₂ D_W
//! ```
//!
//! with `c ≤ u'(t) ≤ ‖C'(t)‖` a lower bound of the chord speed, `A₂ ≥ ‖C''‖` and `V ≥ ‖C'‖`
//! bounds from the derivative curves' control points (the convex hull property), and `t_n` the
//! refined parameter at distance `d_n`. Every curve point at distance `≤ d_n` from `P` has
//! `|u(t) − u(P)| ≤ d_n`, so lies in the parameter window `W = t([u(P) − d_n, u(P) + d_n])`
//! (read off the table, widened to whole cells). On `W`, `‖C(t) − P‖ ≤ D_W = d_n + V |W|`; when
//! `c² > A₂ D_W`, `f` is strictly convex on `W` and the stationary `t_n` (or a domain end where
//! `f` increases inwards) is the unique minimiser of `f` on `W`, hence on the whole curve. Points
//! near the centres of curvature, far away, or on a curve that doubles back fail the test and take
//! the exact path.

use crate::Vector;
use crate::curve::Curve;
use crate::knots::MAX_ORDER;
use crate::project::{Projection, refine_by};

/// Table cells per knot span (at least [`MIN_CELLS`] in all).
pub const CELLS_PER_SPAN: usize = 64;

/// Fewest table cells.
pub const MIN_CELLS: usize = 256;

/// Longest walk from the interpolated guess of a table index before a binary search takes over.
const WALK: usize = 8;

/// Newton stops after a parameter step below this (relative to `1 + |t|`): convergence is
/// quadratic from the table's start, `e_{k+1} ≈ K e_k²` with `K = f'''/2f''` (of order one on a
/// timber's directrix, whose speed is its length), so the error left after the step is of order
/// `K · 10⁻¹⁴`, far below the Newton tolerance of the exact search (`PARAM_EPSILON`, which costs
/// one iteration more). On the 12 m plank of `scripts/bench_fit_deform.sh` the second step from
/// the table's start is below `7·10⁻⁸`: two evaluations of the curve per point, none after the
/// last step ([`crate::project::Refined`]).
const NEWTON_STEP: f64 = 1e-7;

/// A curve tabulated by its chord coordinate for fast certified projection (module docs).
#[derive(Debug, Clone)]
pub struct ProjectionTable<const D: usize> {
    curve: Curve<D>,
    origin: Vector<D>,
    /// Unit chord `e`.
    axis: Vector<D>,
    /// Parameters `t_i` (uniform) and chord coordinates `u_i = u(t_i)` (strictly increasing).
    t: Vec<f64>,
    u: Vec<f64>,
    /// The curve in power form: the Newton iterations evaluate `C, C', C''` by Horner's rule.
    power: PowerBasis<D>,
    /// Per cell `[t_i, t_{i+1}]`: `(c, V, A₂)`, bounds of `u'` from below (positive) and of
    /// `‖C'‖`, `‖C''‖` from above.
    cells: Vec<[f64; 3]>,
    /// The cells' bounds over the whole curve: `(min c, max V, max A₂)`, for a first
    /// certificate that needs no table look-up.
    global: [f64; 3],
    /// Table step `h = (b − a) / n`.
    step: f64,
}

/// A curve in power form: per knot span `[τ_s, τ_{s+1})` the coefficients `C^{(k)}(τ_s) / k!`,
/// so that `C(t) = Σ_k c_k (t − τ_s)^k` evaluates with its first two derivatives by Horner's
/// rule, a fraction of the cost of the B-spline recursion and equal to it up to rounding.
#[derive(Debug, Clone)]
pub struct PowerBasis<const D: usize> {
    degree: usize,
    starts: Vec<f64>,
    coefficients: Vec<[Vector<D>; MAX_ORDER]>,
}

impl<const D: usize> PowerBasis<D> {
    /// The power form of the open (clamped or not) B-spline `curve` on its domain.
    pub fn new(curve: &Curve<D>) -> PowerBasis<D> {
        let breaks = curve.knots().breakpoints();
        let starts = breaks[..breaks.len() - 1].to_vec();
        let p = curve.degree();
        let coefficients = starts
            .iter()
            .map(|&ts| {
                let mut c = [Vector::<D>::zeros(); MAX_ORDER];
                let mut factorial = 1.0;
                for (k, ck) in c.iter_mut().enumerate().take(p + 1) {
                    factorial *= k.max(1) as f64;
                    *ck = curve.derivative(ts, k) / factorial;
                }
                c
            })
            .collect();
        PowerBasis {
            degree: p,
            starts,
            coefficients,
        }
    }

    /// `[C(t), C'(t), C''(t)]` (`t` in the domain; below it, the first span's polynomial).
    #[inline]
    pub fn derivs(&self, t: f64) -> [Vector<D>; 3] {
        let k = if self.starts.len() == 1 {
            0
        } else {
            self.starts.partition_point(|&s| s <= t).max(1) - 1
        };
        let (c, s) = (&self.coefficients[k], t - self.starts[k]);
        let (mut v, mut d1, mut d2) = (c[self.degree], Vector::<D>::zeros(), Vector::<D>::zeros());
        for j in (0..self.degree).rev() {
            d2 = d2 * s + d1 * 2.0;
            d1 = d1 * s + v;
            v = v * s + c[j];
        }
        [v, d1, d2]
    }
}

/// The control points of the derivative of the B-spline with knots `knots`, degree `p` and
/// control points `ctrl`: `Q_i = p (P_{i+1} − P_i) / (τ_{i+p+1} − τ_{i+1})` on `τ_1 … τ_{m−2}`
/// (terms over an empty interval are dropped: their basis function vanishes).
fn derivative_points<const D: usize>(
    knots: &[f64],
    p: usize,
    ctrl: &[Vector<D>],
) -> Vec<Vector<D>> {
    (0..ctrl.len().saturating_sub(1))
        .filter_map(|i| {
            let span = knots[i + p + 1] - knots[i + 1];
            (span > 0.0).then(|| (ctrl[i + 1] - ctrl[i]) * (p as f64 / span))
        })
        .collect()
}

impl<const D: usize> Curve<D> {
    /// The [`ProjectionTable`] of this curve, or `None` when it does not apply: a periodic curve,
    /// degree below 2, a kink (an interior knot of multiplicity ≥ `p`), a closed chord, or a curve
    /// that does not advance strictly along its chord.
    ///
    /// ```
    /// use ffdkit_spline::{Curve3, Vector};
    /// let pts = [[0.0, 0.0, 0.0], [1.0, 0.4, 0.0], [2.0, 0.4, 0.1], [3.0, 0.0, 0.0]];
    /// let c = Curve3::clamped(3, pts.iter().map(|p| Vector::<3>::from(*p)).collect()).unwrap();
    /// let table = c.projection_table().unwrap();
    /// let q = Vector::<3>::new(1.3, 0.5, 0.2);
    /// assert!((table.project(&q).t - c.project(&q).t).abs() < 1e-12);
    /// ```
    pub fn projection_table(&self) -> Option<ProjectionTable<D>> {
        let p = self.degree();
        if self.is_periodic() || p < 2 {
            return None;
        }
        let knots = self.knots().knots();
        let (a, b) = self.domain();
        let breaks = self.knots().breakpoints();
        let kinked = breaks[1..breaks.len() - 1]
            .iter()
            .any(|&k| knots.iter().filter(|&&x| x == k).count() >= p);
        let origin = self.eval(a);
        let chord = self.eval(b) - origin;
        if kinked || chord.norm() == 0.0 || !chord.norm().is_finite() {
            return None;
        }
        let axis = chord.normalize();
        let first = derivative_points(knots, p, self.control_points());
        let second = derivative_points(&knots[1..knots.len() - 1], p - 1, &first);
        let third = derivative_points(&knots[2..knots.len() - 2], p - 2, &second);
        let max_norm = |v: &[Vector<D>]| v.iter().map(|q| q.norm()).fold(0.0, f64::max);
        let (accel, jerk) = (max_norm(&second), max_norm(&third));
        let n = (CELLS_PER_SPAN * self.knots().num_spans()).max(MIN_CELLS);
        let h = (b - a) / n as f64;
        let t: Vec<f64> = (0..=n)
            .map(|i| if i == n { b } else { a + h * i as f64 })
            .collect();
        // (u, u', ‖C'‖, ‖C''‖) at the samples.
        let at: Vec<[f64; 4]> = t
            .iter()
            .map(|&ti| {
                let [c, d1, d2] = self.derivs(ti);
                [(c - origin).dot(&axis), d1.dot(&axis), d1.norm(), d2.norm()]
            })
            .collect();
        // Per cell, by the mean value theorem on the cell's half-width h/2: ‖C''‖ from its end
        // values and ‖C'''‖ ≤ A₃ (p ≥ 3: C'' is continuous; p = 2: C'' jumps at knots, so the
        // global A₂), then ‖C'‖ and u' (|u''| ≤ ‖C''‖) from theirs.
        let cells: Vec<[f64; 3]> = at
            .windows(2)
            .map(|w| {
                let a2 = if p >= 3 {
                    (0.5 * (w[0][3] + w[1][3]) + 0.5 * jerk * h).min(accel)
                } else {
                    accel
                };
                let c = 0.5 * (w[0][1] + w[1][1]) - 0.5 * a2 * h;
                let v = 0.5 * (w[0][2] + w[1][2]) + 0.5 * a2 * h;
                [c, v, a2]
            })
            .collect();
        let u: Vec<f64> = at.iter().map(|s| s[0]).collect();
        let increasing = u.windows(2).all(|w| w[1] > w[0]) && cells.iter().all(|c| c[0] > 0.0);
        let global = cells
            .iter()
            .fold([f64::INFINITY, 0.0, 0.0], |[c, v, a2], cell| {
                [c.min(cell[0]), v.max(cell[1]), a2.max(cell[2])]
            });
        increasing.then(|| ProjectionTable {
            curve: self.clone(),
            origin,
            axis,
            t,
            u,
            power: PowerBasis::new(self),
            cells,
            global,
            step: h,
        })
    }
}
impl<const D: usize> ProjectionTable<D> {
    /// The tabulated curve.
    pub fn curve(&self) -> &Curve<D> {
        &self.curve
    }

    /// The closest point of the curve to `p`: the certified fast answer, else
    /// [`Curve::project`]. Equal to [`Curve::project`] up to the Newton tolerance whenever that
    /// search finds the global minimum.
    pub fn project(&self, p: &Vector<D>) -> Projection<D> {
        self.project_certified(p)
            .unwrap_or_else(|| self.curve.project(p))
    }

    /// The fast answer when it is certified to be the global closest point (module docs), else
    /// `None` (also for a non-finite `p`).
    pub fn project_certified(&self, p: &Vector<D>) -> Option<Projection<D>> {
        self.project_certified_with_tangent(p)
            .map(|(found, _)| found)
    }

    /// [`ProjectionTable::project_certified`] with the derivative `C'(t)` at the foot point
    /// (from the power form, as the foot point itself).
    #[inline]
    pub fn project_certified_with_tangent(
        &self,
        p: &Vector<D>,
    ) -> Option<(Projection<D>, Vector<D>)> {
        let (a, b) = self.curve.domain();
        let ux = (p - self.origin).dot(&self.axis);
        if !ux.is_finite() {
            return None;
        }
        let t0 = self.param_at(ux);
        // A domain end where f increases into the domain is the answer as it stands.
        let end = (t0 == a || t0 == b)
            .then(|| {
                let [c, d1, _] = self.derivs(t0);
                (t0, c, d1)
            })
            .filter(|(t, c, d1)| {
                let slope = d1.dot(&(c - p));
                (*t == a && slope >= 0.0) || (*t == b && slope <= 0.0)
            });
        let (t, foot, d1) = match end {
            Some(found) => found,
            None => self.refine(p, a, b, t0)?,
        };
        let r = foot - p;
        let g = d1.dot(&r);
        // A domain end counts only where f increases into the domain.
        if (t == a && g < 0.0) || (t == b && g > 0.0) {
            return None;
        }
        let d = r.norm();
        let found = Projection {
            t,
            point: foot,
            distance: d,
        };
        // First with the whole curve's bounds: the window W below spans at most
        // 2(d + margin)/c + 2h in t (u' ≥ c, widened by a cell at each end), so this test
        // implies the windowed one and needs no table look-up.
        let margin = 1e-9 * (self.u[self.u.len() - 1] + d);
        let [c, v, a2] = self.global;
        let width = (2.0 * (d + margin) / c + 2.0 * self.step).min(b - a);
        if c * c > a2 * (d + v * width) * (1.0 + 1e-9) {
            return Some((found, d1));
        }
        // Window W: whole cells covering u ∈ [u(P) − d, u(P) + d] (with a rounding margin).
        let lo = self.partition_u(ux - d - margin, true).saturating_sub(1);
        let hi = self
            .partition_u(ux + d + margin, false)
            .min(self.u.len() - 1);
        let [c, v, a2] = self.cells[lo..hi.max(lo + 1)]
            .iter()
            .fold([f64::INFINITY, 0.0, 0.0], |[c, v, a2], cell| {
                [c.min(cell[0]), v.max(cell[1]), a2.max(cell[2])]
            });
        let reach = d + v * (self.t[hi] - self.t[lo]);
        let convex = c * c > a2 * reach * (1.0 + 1e-9);
        convex.then_some((found, d1))
    }

    /// `t(u)`: linear interpolation of the table, clamped to the domain.
    fn param_at(&self, u: f64) -> f64 {
        let n = self.u.len() - 1;
        if u <= self.u[0] {
            return self.t[0];
        }
        if u >= self.u[n] {
            return self.t[n];
        }
        let k = self.partition_u(u, true) - 1;
        let s = (u - self.u[k]) / (self.u[k + 1] - self.u[k]);
        self.t[k] + s * (self.t[k + 1] - self.t[k])
    }

    /// The number of table entries `u_i < v` (`u_i ≤ v` when `inclusive`), i.e.
    /// `self.u.partition_point(..)`. The chord coordinate grows almost uniformly with the table's
    /// uniform `t`, so the index is guessed by linear interpolation between the table's ends and
    /// corrected by a short walk (a step or two, against eight or more dependent loads of a
    /// binary search); a walk longer than [`WALK`] steps falls back to the binary search.
    #[inline]
    fn partition_u(&self, v: f64, inclusive: bool) -> usize {
        let u = &self.u;
        let n = u.len();
        let below = |x: f64| if inclusive { x <= v } else { x < v };
        let (u0, u1) = (u[0], u[n - 1]);
        // `as` truncates (no libm call), maps a NaN guess to 0 and saturates; the walk corrects it.
        let mut i = (((v - u0) / (u1 - u0) * (n - 1) as f64).max(0.0) as usize).min(n);
        for _ in 0..WALK {
            if i > 0 && !below(u[i - 1]) {
                i -= 1;
            } else if i < n && below(u[i]) {
                i += 1;
            } else {
                return i;
            }
        }
        u.partition_point(|&x| below(x))
    }

    /// Newton from `t0` on `[a, b]` ([`refine_by`]): `(t, C(t), C'(t))`, or `None` when it does not
    /// converge.
    #[inline]
    fn refine(
        &self,
        p: &Vector<D>,
        a: f64,
        b: f64,
        t0: f64,
    ) -> Option<(f64, Vector<D>, Vector<D>)> {
        let found = refine_by(|t| self.derivs(t), p, a, b, t0, NEWTON_STEP);
        found
            .converged
            .then_some((found.t, found.point, found.tangent))
    }

    /// `[C(t), C'(t), C''(t)]` from the power basis (`t` in the domain).
    #[inline]
    fn derivs(&self, t: f64) -> [Vector<D>; 3] {
        self.power.derivs(t)
    }

    /// The tabulated curve in power form.
    pub fn power(&self) -> &PowerBasis<D> {
        &self.power
    }
}

#[cfg(test)]
mod tests {
    use crate::{Curve2, Curve3, Vector};
    use rand::{RngExt, SeedableRng};
    use rand_chacha::ChaCha8Rng;

    type V3 = Vector<3>;

    /// A bent, twisted timber-like directrix: 6 control points, 3 spans, chord along x.
    fn directrix() -> Curve3 {
        let ctrl = [
            [0.0, 0.0, 0.0],
            [2.0, 0.3, 0.6],
            [4.5, -0.2, 1.1],
            [7.0, 0.4, 0.9],
            [9.5, 0.1, 0.3],
            [12.0, 0.0, -0.2],
        ];
        Curve3::clamped(3, ctrl.iter().map(|p| V3::from(*p)).collect()).unwrap()
    }

    /// Dense brute-force minimum distance (an oracle independent of both searches).
    fn brute(c: &Curve3, q: &V3) -> f64 {
        (0..=100_000)
            .map(|i| (c.eval(i as f64 / 100_000.0) - q).norm())
            .fold(f64::INFINITY, f64::min)
    }

    /// Random points around the timber, beyond both ends, and around the centres of curvature
    /// (where two basins compete and the fast path must give way to the exact search).
    fn queries(c: &Curve3, seed: u64) -> Vec<V3> {
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let mut out = Vec::new();
        for _ in 0..400 {
            let t = rng.random::<f64>();
            let off = V3::from_fn(|_, _| rng.random_range(-0.4..0.4));
            out.push(c.eval(t) + off);
        }
        for end in [0.0, 1.0] {
            let [p, d1, _] = c.derivs(end);
            let out_dir = if end == 0.0 { -d1 } else { d1 }.normalize();
            for _ in 0..100 {
                let off = V3::from_fn(|_, _| rng.random_range(-0.3..0.3));
                out.push(p + out_dir * rng.random_range(-0.2..0.5) + off);
            }
        }
        for _ in 0..300 {
            let t = rng.random_range(0.02..0.98);
            let [_, d1, d2] = c.derivs(t);
            let speed = d1.norm();
            let tangent = d1 / speed;
            let normal_acc = d2 - tangent * d2.dot(&tangent);
            let kappa = normal_acc.norm() / (speed * speed);
            let centre = c.eval(t) + normal_acc.normalize() / kappa;
            let jitter = V3::from_fn(|_, _| rng.random_range(-0.5..0.5));
            out.push(centre + jitter * rng.random::<f64>());
        }
        out
    }

    #[test]
    fn tabulated_projection_equals_the_exact_one_and_gives_way_where_basins_compete() {
        let c = directrix();
        let table = c.projection_table().expect("monotone along its chord");
        let (mut certified, mut fallback) = ([0; 2], 0);
        for (k, q) in queries(&c, 11).into_iter().enumerate() {
            let exact = c.project(&q);
            let fast = table.project(&q);
            match table.project_certified(&q) {
                Some(f) => {
                    certified[usize::from(k >= 600)] += 1;
                    assert_eq!(f, fast);
                }
                None => fallback += 1,
            }
            assert!(
                (fast.t - exact.t).abs() <= 1e-9,
                "q = {q:?}: t {} against exact {}",
                fast.t,
                exact.t
            );
            assert!((fast.distance - exact.distance).abs() <= 1e-9 * exact.distance.max(1.0));
            assert!(fast.distance <= brute(&c, &q) + 1e-12);
        }
        // Both paths are exercised: most points near the timber certify, those near the
        // centres of curvature (radius ≥ 10 m here) do not.
        assert!(certified[0] > 540, "{certified:?} certified");
        assert!(certified[1] < 300, "{certified:?} certified");
        assert!(fallback > 100, "{fallback} fell back");
    }

    #[test]
    fn every_certified_answer_is_the_global_minimum_near_a_tight_bend() {
        // A planar arc-like cubic with a tight bend: certification must never accept a local
        // minimum of the wrong basin.
        let ctrl = [[0.0, 0.0], [1.0, 1.5], [2.0, 1.5], [3.0, 0.0]];
        let c = Curve2::clamped(3, ctrl.iter().map(|p| Vector::<2>::from(*p)).collect()).unwrap();
        let table = c.projection_table().expect("monotone in x");
        let mut rng = ChaCha8Rng::seed_from_u64(5);
        let mut certified = 0;
        for _ in 0..3000 {
            let q = Vector::<2>::new(rng.random_range(-1.0..4.0), rng.random_range(-1.0..3.0));
            if let Some(f) = table.project_certified(&q) {
                certified += 1;
                let best = (0..=100_000)
                    .map(|i| (c.eval(i as f64 / 100_000.0) - q).norm())
                    .fold(f64::INFINITY, f64::min);
                assert!(f.distance <= best + 1e-12, "{q:?}: {} > {best}", f.distance);
            }
        }
        assert!(certified > 300 && certified < 3000, "{certified}");
    }

    #[test]
    fn curves_that_double_back_or_close_are_not_tabulated() {
        let u = [[0.0, 0.0], [3.0, 0.0], [3.0, 2.0], [0.0, 2.0]];
        let c = Curve2::clamped(3, u.iter().map(|p| Vector::<2>::from(*p)).collect()).unwrap();
        assert!(
            c.projection_table().is_none(),
            "a U turns back along its chord"
        );
        let line = Curve2::clamped(1, vec![Vector::<2>::zeros(), Vector::<2>::new(1.0, 0.0)]);
        assert!(line.unwrap().projection_table().is_none(), "degree 1");
        let ring: Vec<Vector<2>> = (0..8)
            .map(|i| {
                let a = i as f64 * std::f64::consts::TAU / 8.0;
                Vector::<2>::new(a.cos(), a.sin())
            })
            .collect();
        assert!(
            Curve2::periodic(3, ring)
                .unwrap()
                .projection_table()
                .is_none()
        );
    }
}
