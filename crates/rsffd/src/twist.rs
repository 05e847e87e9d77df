//! Twist of the generator about the directrix [RS-FFD, Eq. 8–10].
//!
//! The twist angle at a directrix point `d(β)` is an inverse-distance average of the angles `α_i`
//! carried by the control points `p_i`:
//!
//! ```text
//! d_i = ‖d(β) − p_i‖
//! Normalised (default):  α(β) = Σ_i α_i d_i⁻¹ / Σ_j d_j⁻¹             (weights sum to 1)
//! Paper (literal Eq. 8): α(β) = Σ_i α_i d_i⁻¹ / sqrt(Σ_j d_j⁻²)
//! ```
//!
//! A directrix point exactly on a control point (the clamped ends always are) gives that point's
//! angle, the limit of both weightings. The twisted frame rotates the
//! generator right-handed about the unit tangent `l1` (pointing towards increasing `β`):
//!
//! ```text
//! l̂2 = cos α · l2 + sin α · l3,   l̂3 = l1 × l̂2 = cos α · l3 − sin α · l2      [Eq. 9–10]
//! ```

use ffdkit_geom::Vec3;
use ffdkit_spline::Curve3;
use nalgebra::Matrix3;
use serde::{Deserialize, Serialize};

/// How the per-control-point twist angles are averaged along the directrix.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum TwistWeights {
    /// Inverse-distance weights normalised to sum to one: equal angles give exactly that twist.
    #[default]
    Normalised,
    /// The paper's literal Eq. 8, `d_i⁻¹ / sqrt(Σ_j d_j⁻²)`; the weights sum to more than one.
    Paper,
}

/// The twist angle `α(β)` (radians) at the directrix point `at`, from the control points and
/// their angles (same length, at least one) [Eq. 8].
///
/// ```
/// use ffdkit_geom::Vec3;
/// use ffdkit_rsffd::twist::{twist_angle, TwistWeights};
/// let ctrl = [Vec3::zeros(), Vec3::new(1.0, 0.0, 0.0), Vec3::new(2.0, 0.0, 0.0)];
/// // Equal angles and normalised weights: exactly that angle anywhere.
/// let a = twist_angle(&Vec3::new(0.3, 0.2, 0.0), &ctrl, &[0.1; 3], TwistWeights::Normalised);
/// assert!((a - 0.1).abs() < 1e-15);
/// // On a control point the angle is that point's own.
/// let b = twist_angle(&ctrl[0], &ctrl, &[0.5, 0.0, 0.0], TwistWeights::Paper);
/// assert_eq!(b, 0.5);
/// ```
pub fn twist_angle(
    at: &Vec3,
    control_points: &[Vec3],
    angles: &[f64],
    weights: TwistWeights,
) -> f64 {
    debug_assert_eq!(control_points.len(), angles.len());
    let (mut num, mut den) = (0.0, 0.0);
    for (p, a) in control_points.iter().zip(angles) {
        let d = (at - p).norm();
        if d == 0.0 {
            // The limit of both weightings on a control point: its own angle.
            return *a;
        }
        let w = 1.0 / d;
        num += a * w;
        den += match weights {
            TwistWeights::Normalised => w,
            TwistWeights::Paper => w * w,
        };
    }
    match weights {
        TwistWeights::Normalised => num / den,
        TwistWeights::Paper => num / den.sqrt(),
    }
}

/// The gradient of [`twist_angle`]: `(α, g, ∂α/∂α_i)` with `g_i` the share of control point `i`
/// in `∂α/∂at`, so that `∂α/∂at = Σ_i g_i` and `∂α/∂p_i = −g_i` [Eq. 8]:
///
/// ```text
/// w_i = 1/d_i,  ∂w_i/∂at = −(at − p_i)/d_i³
/// Normalised: α = Σ α_i w_i / W,  W = Σ w_j:        ∂α/∂w_i = (α_i − α)/W,          ∂α/∂α_i = w_i/W
/// Paper:      α = Σ α_i w_i / √E, E = Σ w_j²:       ∂α/∂w_i = (α_i − α w_i/√E)/√E,  ∂α/∂α_i = w_i/√E
/// ```
///
/// On a control point (`d_i = 0`, as at the clamped ends, where the directrix follows that
/// control point) `α = α_i`: `∂α/∂α_i = 1` and no positional derivative.
pub fn twist_angle_gradient(
    at: &Vec3,
    control_points: &[Vec3],
    angles: &[f64],
    weights: TwistWeights,
) -> (f64, Vec<Vec3>, Vec<f64>) {
    let n = control_points.len();
    let mut g = vec![Vec3::zeros(); n];
    let mut da = vec![0.0; n];
    if let Some(i) = control_points.iter().position(|p| at == p) {
        da[i] = 1.0;
        return (angles[i], g, da);
    }
    let alpha = twist_angle(at, control_points, angles, weights);
    let w: Vec<f64> = control_points
        .iter()
        .map(|p| 1.0 / (at - p).norm())
        .collect();
    let norm = match weights {
        TwistWeights::Normalised => w.iter().sum::<f64>(),
        TwistWeights::Paper => w.iter().map(|v| v * v).sum::<f64>().sqrt(),
    };
    for i in 0..n {
        let dw = match weights {
            TwistWeights::Normalised => (angles[i] - alpha) / norm,
            TwistWeights::Paper => (angles[i] - alpha * w[i] / norm) / norm,
        };
        g[i] = (at - control_points[i]) * (-dw * w[i].powi(3));
        da[i] = w[i] / norm;
    }
    (alpha, g, da)
}

/// The frame `frame` (rows `l1, l2, l3`) twisted by `alpha` radians right-handed about `l1`
/// [Eq. 10]: rows `l1, cos α l2 + sin α l3, cos α l3 − sin α l2`.
pub fn twist_frame(frame: &Matrix3<f64>, alpha: f64) -> Matrix3<f64> {
    let (s, c) = alpha.sin_cos();
    let l2 = frame.row(1);
    let l3 = frame.row(2);
    let mut out = *frame;
    out.set_row(1, &(l2 * c + l3 * s));
    out.set_row(2, &(l3 * c - l2 * s));
    out
}

/// Cells per knot span of a [`TwistTable`].
pub const TWIST_CELLS_PER_SPAN: usize = 4096;

/// Largest deviation of the interpolated `(cos α, sin α)` from the exact values at a cell's
/// midpoint for the cell to be interpolated; points of other cells get the exact angle.
pub const TWIST_TOLERANCE: f64 = 1e-11;

/// `(cos α(β), sin α(β))` of the twist along a directrix [Eq. 8], tabulated on a uniform grid of
/// `β` (step `h`) and interpolated by the cubic through the four nearest nodes: a look-up instead
/// of `n_c` distances and a sine and cosine per point. The interpolation error is
/// `h⁴ |f⁗(ξ)| |Π_j (x − x_j)| / 24`, whose node polynomial peaks at a cell's midpoint, so each
/// cell is checked against the exact value there: a cell off by more than [`TWIST_TOLERANCE`] is
/// marked, and [`TwistTable::cos_sin`] computes the exact angle in it (near a control point the
/// curve passes close to, where the inverse-distance weights change fast).
#[derive(Debug, Clone)]
pub struct TwistTable {
    start: f64,
    /// Cells per unit of `β`, `1/h`.
    scale: f64,
    /// `(cos α, sin α)` at the nodes `β_k = a + k h`.
    nodes: Vec<[f64; 2]>,
    /// Per cell: interpolated within [`TWIST_TOLERANCE`].
    good: Vec<bool>,
    control_points: Vec<Vec3>,
    angles: Vec<f64>,
    weights: TwistWeights,
}

impl TwistTable {
    /// The table of the twist of `curve` (the deformed directrix) by `angles` (one per control
    /// point) with `weights`.
    pub fn new(curve: &Curve3, angles: &[f64], weights: TwistWeights) -> TwistTable {
        let (a, b) = curve.domain();
        let n = TWIST_CELLS_PER_SPAN * curve.knots().num_spans();
        let h = (b - a) / n as f64;
        let control_points = curve.control_points().to_vec();
        let exact = |beta: f64| {
            let (s, c) = twist_angle(&curve.eval(beta), &control_points, angles, weights).sin_cos();
            [c, s]
        };
        let nodes: Vec<[f64; 2]> = (0..=n)
            .map(|k| exact(if k == n { b } else { a + h * k as f64 }))
            .collect();
        let mut table = TwistTable {
            start: a,
            scale: 1.0 / h,
            nodes,
            good: vec![true; n],
            control_points: Vec::new(),
            angles: angles.to_vec(),
            weights,
        };
        table.good = (0..n)
            .map(|k| {
                let [c, s] = exact(a + h * (k as f64 + 0.5));
                let [ci, si] = table.interpolate(k, k as f64 + 0.5);
                (c - ci).abs().max((s - si).abs()) <= TWIST_TOLERANCE
            })
            .collect();
        table.control_points = control_points;
        table
    }

    /// The cubic through the four nodes around cell `k` (shifted inwards at the ends) at grid
    /// coordinate `x` (`β = a + x h`), by Lagrange's formula.
    #[inline]
    fn interpolate(&self, k: usize, x: f64) -> [f64; 2] {
        let j = k.saturating_sub(1).min(self.nodes.len() - 4);
        let u = x - j as f64;
        let (u1, u2, u3) = (u - 1.0, u - 2.0, u - 3.0);
        let w = [
            -u1 * u2 * u3 / 6.0,
            0.5 * u * u2 * u3,
            -0.5 * u * u1 * u3,
            u * u1 * u2 / 6.0,
        ];
        let n = &self.nodes[j..j + 4];
        [0, 1].map(|i| w[0] * n[0][i] + w[1] * n[1][i] + w[2] * n[2][i] + w[3] * n[3][i])
    }

    /// `(cos α, sin α)` at `β` (in the domain), the directrix point there being `at`: interpolated
    /// in a checked cell, else exact.
    #[inline]
    pub fn cos_sin(&self, beta: f64, at: &Vec3) -> (f64, f64) {
        let x = (beta - self.start) * self.scale;
        // `as` truncates and saturates (NaN to 0); the clamp keeps the last node's cell.
        let k = (x.max(0.0) as usize).min(self.good.len() - 1);
        if self.good[k] {
            let [c, s] = self.interpolate(k, x);
            (c, s)
        } else {
            let (s, c) =
                twist_angle(at, &self.control_points, &self.angles, self.weights).sin_cos();
            (c, s)
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;
    use nalgebra::{Rotation3, Unit};

    #[test]
    fn the_table_follows_the_exact_angle_and_computes_it_near_a_control_point() {
        // A bent directrix, and one whose second control point lies on the curve's path almost
        // (the curve passes within millimetres of it, where the weights change fast).
        let ctrl = ctrl();
        let angles = [0.3, -0.5, 0.8, 0.1];
        let bent = Curve3::clamped(3, ctrl.clone()).unwrap();
        let mut near = ctrl;
        near[1] = bent.eval(0.3) + Vec3::new(0.0, 0.0, 2e-3);
        let close = Curve3::clamped(2, near).unwrap();
        for (curve, flagged) in [(&bent, false), (&close, true)] {
            for weights in [TwistWeights::Normalised, TwistWeights::Paper] {
                let table = TwistTable::new(curve, &angles, weights);
                assert_eq!(
                    table.good.iter().any(|g| !g),
                    flagged,
                    "{weights:?}: cells computed exactly"
                );
                let mut worst: f64 = 0.0;
                for k in 0..=20_000 {
                    let beta = k as f64 / 20_000.0 + if k % 2 == 0 { 0.0 } else { 1.3e-5 };
                    let beta = beta.min(1.0);
                    let at = curve.eval(beta);
                    let (s, c) =
                        twist_angle(&at, curve.control_points(), &angles, weights).sin_cos();
                    let (ct, st) = table.cos_sin(beta, &at);
                    worst = worst.max((ct - c).abs()).max((st - s).abs());
                }
                assert!(worst <= 2.0 * TWIST_TOLERANCE, "{weights:?}: {worst:e}");
            }
        }
    }

    fn ctrl() -> Vec<Vec3> {
        vec![
            Vec3::new(0.0, 0.0, 0.0),
            Vec3::new(1.0, 0.5, 0.0),
            Vec3::new(2.0, 0.5, 0.2),
            Vec3::new(3.0, 0.0, 0.0),
        ]
    }

    #[test]
    fn weights_match_the_direct_formulas_off_the_control_points() {
        let c = ctrl();
        let angles = [0.1, -0.2, 0.3, 0.05];
        let at = Vec3::new(1.3, 0.1, -0.4);
        let inv: Vec<f64> = c.iter().map(|p| 1.0 / (at - p).norm()).collect();
        let sum: f64 = inv.iter().sum();
        let sum2: f64 = inv.iter().map(|x| x * x).sum();
        let direct_norm: f64 = angles.iter().zip(&inv).map(|(a, w)| a * w / sum).sum();
        let direct_paper: f64 = angles
            .iter()
            .zip(&inv)
            .map(|(a, w)| a * w / sum2.sqrt())
            .sum();
        assert_relative_eq!(
            twist_angle(&at, &c, &angles, TwistWeights::Normalised),
            direct_norm,
            max_relative = 1e-14
        );
        assert_relative_eq!(
            twist_angle(&at, &c, &angles, TwistWeights::Paper),
            direct_paper,
            max_relative = 1e-14
        );
    }

    #[test]
    fn paper_weights_overshoot_equal_angles() {
        // Literal Eq. 8 weights sum to Σ d_i⁻¹ / sqrt(Σ d_i⁻²) > 1 away from the control points.
        let c = ctrl();
        let a = twist_angle(
            &Vec3::new(1.5, 0.3, 0.0),
            &c,
            &[0.1; 4],
            TwistWeights::Paper,
        );
        assert!(a > 0.1 * 1.2, "{a}");
    }

    #[test]
    fn the_angle_is_continuous_towards_a_control_point() {
        let c = ctrl();
        let angles = [0.4, -0.2, 0.3, 0.05];
        for w in [TwistWeights::Normalised, TwistWeights::Paper] {
            let near = twist_angle(&(c[1] + Vec3::new(1e-9, 0.0, 0.0)), &c, &angles, w);
            assert_relative_eq!(near, -0.2, epsilon = 1e-8);
            assert_eq!(twist_angle(&c[1], &c, &angles, w), -0.2);
        }
    }

    #[test]
    fn the_gradient_matches_central_differences() {
        let c = ctrl();
        let angles = [0.1, -0.2, 0.3, 0.05];
        let at = Vec3::new(1.3, 0.1, -0.4);
        let h = 1e-6;
        for w in [TwistWeights::Normalised, TwistWeights::Paper] {
            let (alpha, g, da) = twist_angle_gradient(&at, &c, &angles, w);
            assert_eq!(alpha, twist_angle(&at, &c, &angles, w));
            let grad_at: Vec3 = g.iter().sum();
            for k in 0..3 {
                let mut e = Vec3::zeros();
                e[k] = h;
                let fd = (twist_angle(&(at + e), &c, &angles, w)
                    - twist_angle(&(at - e), &c, &angles, w))
                    / (2.0 * h);
                assert_relative_eq!(grad_at[k], fd, epsilon = 1e-8);
                for i in 0..4 {
                    let (mut cp, mut cm) = (c.clone(), c.clone());
                    cp[i][k] += h;
                    cm[i][k] -= h;
                    let fd = (twist_angle(&at, &cp, &angles, w)
                        - twist_angle(&at, &cm, &angles, w))
                        / (2.0 * h);
                    assert_relative_eq!(-g[i][k], fd, epsilon = 1e-8);
                }
            }
            for i in 0..4 {
                let (mut ap, mut am) = (angles, angles);
                ap[i] += h;
                am[i] -= h;
                let fd = (twist_angle(&at, &c, &ap, w) - twist_angle(&at, &c, &am, w)) / (2.0 * h);
                assert_relative_eq!(da[i], fd, epsilon = 1e-8);
            }
            assert!(grad_at.norm() > 0.01);
        }
        // On a control point: that point's angle, moved by it alone.
        let (alpha, g, da) = twist_angle_gradient(&c[0], &c, &angles, TwistWeights::Normalised);
        assert_eq!(alpha, 0.1);
        assert_eq!(da, vec![1.0, 0.0, 0.0, 0.0]);
        assert!(g.iter().all(|v| v.norm() == 0.0));
    }

    #[test]
    fn twisting_is_a_right_handed_rotation_about_l1() {
        let frame = Rotation3::from_euler_angles(0.3, -0.7, 1.1).into_inner();
        let alpha = 0.37;
        let twisted = twist_frame(&frame, alpha);
        let axis = Unit::new_normalize(frame.row(0).transpose());
        let rot = Rotation3::from_axis_angle(&axis, alpha);
        for k in 0..3 {
            let expected = rot * frame.row(k).transpose();
            assert!((twisted.row(k).transpose() - expected).norm() <= 1e-15);
        }
        // l2 turns towards l3 for a positive angle.
        assert!(twisted.row(1).dot(&frame.row(2)) > 0.0);
    }
}
