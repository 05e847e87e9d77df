//! The exact derivatives of the RS-FFD with respect to its parameters [RS-FFD, Eq. 5–11, 14], by
//! the chain rule (forward mode, one column per parameter).
//!
//! Columns follow the parameter block of a piece: `3 i + k` is coordinate `k` of control point
//! `q_i`, `3 n_c + i` the twist angle `α_i`. With the notation of [`crate::deform`]:
//!
//! ```text
//! ∂d̂(β)   = N_i(β) e_k,   ∂d̂'(β) = N_i'(β) e_k                          (control point columns)
//! ∂v̂      = ∂R v                                   ([`carry_rotation_derivative`])
//! ∂l̂1     = (∂d̂' − l̂1 (l̂1·∂d̂')) / ‖d̂'‖
//! ∂g      = ∂v̂ − ∂l̂1 (l̂1·v̂) − l̂1 (∂l̂1·v̂ + l̂1·∂v̂),   ∂l2 = (∂g − l2 (l2·∂g)) / ‖g‖
//! ∂l3     = ∂l̂1 × l2 + l̂1 × ∂l2                                           [Eq. 5–6]
//! ∂α      = ∂α/∂at · ∂d̂ + ∂α/∂q_i  or  ∂α/∂α_i    ([`twist_angle_gradient`])   [Eq. 8]
//! ∂l̂2     = cos α ∂l2 + sin α ∂l3 + ∂α l̂3,   ∂l̂3 = cos α ∂l3 − sin α ∂l2 − ∂α l̂2   [Eq. 9–10]
//! ∂m      = Σ_j u_j · (∂ĉ_{j+1} − ∂ĉ_j) / ξ̃,  u_j the unit segment directions      [Eq. 14]
//! ∂x̂      = ∂d̂ + ∂l̂1 w_s + l̂1 ∂w_s + ∂l2 c2 + l2 ∂c2 + ∂l3 c3 + l3 ∂c3             [Eq. 11]
//!           w = (1 + r m) ∘ (s, t, u),  ∂w = r ∘ (s, t, u) ∂m,
//!           c2 = w_t cos α − w_u sin α,  c3 = w_t sin α + w_u cos α
//! ```

use ffdkit_geom::Vec3;
use nalgebra::Matrix3;

use crate::carry::carry_rotation_derivative;
use crate::constraints::FramePoint;
use crate::deform::DeformedModel;
use crate::embed::EmbeddedPoint;
use crate::twist::twist_angle_gradient;

/// The frame rows `l1, l2, l3` of [`crate::ruled::frame_axes`] with what their derivatives need.
struct Frame {
    l: [Vec3; 3],
    tangent_norm: f64,
    g_norm: f64,
}

impl Frame {
    fn new(d1: &Vec3, v: &Vec3) -> Frame {
        let tangent_norm = d1.norm();
        let l1 = d1 / tangent_norm;
        let g = v - l1 * l1.dot(v);
        let g_norm = g.norm();
        let l2 = g / g_norm;
        Frame {
            l: [l1, l2, l1.cross(&l2)],
            tangent_norm,
            g_norm,
        }
    }

    /// `(∂l1, ∂l2, ∂l3)` for a change `dd1` of the directrix derivative and `dv` of the
    /// generator.
    fn tangent(&self, v: &Vec3, dd1: &Vec3, dv: &Vec3) -> [Vec3; 3] {
        let [l1, l2, _] = &self.l;
        let dl1 = (dd1 - l1 * l1.dot(dd1)) / self.tangent_norm;
        let dg = dv - dl1 * l1.dot(v) - l1 * (dl1.dot(v) + l1.dot(dv));
        let dl2 = (dg - l2 * l2.dot(&dg)) / self.g_norm;
        [dl1, dl2, dl1.cross(l2) + l1.cross(&dl2)]
    }
}

/// What every column at one point shares: `d̂`, the untwisted frame, `α` and its gradient
/// ([`twist_angle_gradient`]: per-control-point shares `g`, their sum, `∂α/∂α_i`).
struct Base {
    d: Vec3,
    frame: Frame,
    alpha: f64,
    g: Vec<Vec3>,
    grad_at: Vec3,
    da: Vec<f64>,
}

/// The parameter derivatives of one [`DeformedModel`]: the per-model parts (generator, stretch)
/// computed once, the per-point parts by [`ModelDerivative::point`] and
/// [`ModelDerivative::discrete_frames`].
pub struct ModelDerivative<'m, 'a> {
    model: &'m DeformedModel<'a>,
    /// `∂v̂` per control-point column (`3 n_c`).
    generator: Vec<Vec3>,
    /// `∂m` per control-point column (`3 n_c`), `m = ξ/ξ̃ − 1`.
    stretch: Vec<f64>,
    /// The discrete directrix points with their basis values.
    discrete: Vec<EmbeddedPoint>,
}

impl<'m, 'a> ModelDerivative<'m, 'a> {
    /// The derivatives of `model` (module documentation).
    pub fn new(model: &'m DeformedModel<'a>) -> Self {
        let ruled = model.ruled();
        let curve = model.directrix();
        let order = curve.degree() + 1;
        let ctrl = curve.control_points();
        let (_, dr) = carry_rotation_derivative(
            ruled.directrix().control_points(),
            ctrl,
            ruled.options().roll_damping,
        );
        let v = ruled.generator();
        let generator = dr.iter().map(|d| d * v).collect();
        let discrete: Vec<EmbeddedPoint> = (0..ruled.discrete_points())
            .map(|j| EmbeddedPoint::on_directrix(curve, ruled.discrete_param(j)))
            .collect();
        let points: Vec<Vec3> = discrete
            .iter()
            .map(|e| e.directrix(ctrl, order).0)
            .collect();
        let mut stretch = vec![0.0; 3 * ctrl.len()];
        for (j, w) in points.windows(2).enumerate() {
            let u = (w[1] - w[0]).normalize();
            for (i, s) in stretch.chunks_exact_mut(3).enumerate() {
                let dn = discrete[j + 1].basis_of(i, order).0 - discrete[j].basis_of(i, order).0;
                for k in 0..3 {
                    s[k] += u[k] * dn / ruled.length();
                }
            }
        }
        ModelDerivative {
            model,
            generator,
            stretch,
            discrete,
        }
    }

    /// Number of columns, `4 n_c`.
    pub fn num_columns(&self) -> usize {
        4 * self.model.directrix().control_points().len()
    }

    /// The directrix point, frame and twist at `e` with the twist's gradient.
    fn base(&self, e: &EmbeddedPoint) -> Base {
        let curve = self.model.directrix();
        let ctrl = curve.control_points();
        let (d, d1) = e.directrix(ctrl, curve.degree() + 1);
        let (alpha, g, da) = twist_angle_gradient(
            &d,
            ctrl,
            self.model.twist_angles(),
            self.model.ruled().options().twist_weights,
        );
        Base {
            d,
            frame: Frame::new(&d1, &self.model.generator()),
            alpha,
            grad_at: g.iter().sum(),
            g,
            da,
        }
    }

    /// Calls `column(c, ∂d̂, [∂l1, ∂l2, ∂l3], ∂α, ∂m)` for every column `c` at the embedded
    /// point `e` with base `b` (`∂l` of the untwisted frame).
    fn columns(
        &self,
        e: &EmbeddedPoint,
        b: &Base,
        mut column: impl FnMut(usize, Vec3, [Vec3; 3], f64, f64),
    ) {
        let order = self.model.directrix().degree() + 1;
        let v = self.model.generator();
        let n_c = b.da.len();
        for c in 0..3 * n_c {
            let (i, k) = (c / 3, c % 3);
            let (n, dn) = e.basis_of(i, order);
            let mut dd = Vec3::zeros();
            dd[k] = n;
            let mut dd1 = Vec3::zeros();
            dd1[k] = dn;
            let dl = b.frame.tangent(&v, &dd1, &self.generator[c]);
            let dalpha = b.grad_at[k] * n - b.g[i][k];
            column(c, dd, dl, dalpha, self.stretch[c]);
        }
        for (i, a) in b.da.iter().enumerate() {
            column(3 * n_c + i, Vec3::zeros(), [Vec3::zeros(); 3], *a, 0.0);
        }
    }

    /// The deformed point `x̂` of `e` [Eq. 11] and its derivative per column, written to `out`
    /// ([`ModelDerivative::num_columns`] long).
    ///
    /// # Panics
    /// If `out` has the wrong length (a bug in the caller).
    pub fn point(&self, e: &EmbeddedPoint, out: &mut [Vec3]) -> Vec3 {
        assert_eq!(out.len(), self.num_columns(), "one derivative per column");
        let r = Vec3::from(self.model.ruled().options().anisotropy).component_mul(&e.local);
        let w = self.model.scale().component_mul(&e.local);
        let b = self.base(e);
        let (s, c) = b.alpha.sin_cos();
        let (c2, c3) = (w.y * c - w.z * s, w.y * s + w.z * c);
        let [l1, l2, l3] = b.frame.l;
        self.columns(e, &b, |col, dd, [dl1, dl2, dl3], dalpha, dm| {
            let dw = r * dm;
            let dc2 = dw.y * c - dw.z * s - dalpha * c3;
            let dc3 = dw.y * s + dw.z * c + dalpha * c2;
            out[col] = dd + dl1 * w.x + l1 * dw.x + dl2 * c2 + l2 * dc2 + dl3 * c3 + l3 * dc3;
        });
        b.d + l1 * w.x + l2 * c2 + l3 * c3
    }

    /// The derivatives of [`DeformedModel::discrete_frames`]: per column, the tangent of every
    /// discrete point and twisted frame `(∂ĉ_j, ∂L̂_j)` (rows `∂l̂1, ∂l̂2, ∂l̂3`).
    pub fn discrete_frames(&self) -> Vec<Vec<FramePoint>> {
        let zero = (Vec3::zeros(), Matrix3::zeros());
        let mut out = vec![vec![zero; self.discrete.len()]; self.num_columns()];
        for (j, e) in self.discrete.iter().enumerate() {
            let b = self.base(e);
            let (s, c) = b.alpha.sin_cos();
            let [_, l2, l3] = b.frame.l;
            let (t2, t3) = (l2 * c + l3 * s, l3 * c - l2 * s);
            self.columns(e, &b, |col, dd, [dl1, dl2, dl3], dalpha, _| {
                let dt2 = dl2 * c + dl3 * s + t3 * dalpha;
                let dt3 = dl3 * c - dl2 * s - t2 * dalpha;
                out[col][j] = (
                    dd,
                    Matrix3::from_rows(&[dl1.transpose(), dt2.transpose(), dt3.transpose()]),
                );
            });
        }
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::deform::Params;
    use crate::embed::embed;
    use crate::ruled::fixtures::bent_timber;
    use crate::ruled::{RuledOptions, RuledSurface};
    use crate::twist::TwistWeights;
    use rand::{RngExt, SeedableRng};
    use rand_chacha::ChaCha8Rng;

    /// Random parameters near the rest state: control points moved by up to `spread`, twist
    /// angles within ±`twist`.
    fn random_params(r: &RuledSurface, rng: &mut ChaCha8Rng, spread: f64, twist: f64) -> Params {
        let mut p = r.rest_params();
        for q in &mut p.control_points {
            *q += Vec3::new(
                rng.random_range(-spread..spread),
                rng.random_range(-spread..spread),
                rng.random_range(-spread..spread),
            );
        }
        for a in &mut p.twist {
            *a = if twist > 0.0 {
                rng.random_range(-twist..twist)
            } else {
                0.0
            };
        }
        p
    }

    /// `params` with column `c` moved by `h`.
    fn moved(p: &Params, c: usize, h: f64) -> Params {
        let mut p = p.clone();
        let n_c = p.twist.len();
        if c < 3 * n_c {
            p.control_points[c / 3][c % 3] += h;
        } else {
            p.twist[c - 3 * n_c] += h;
        }
        p
    }

    #[test]
    fn points_and_frames_match_central_differences() {
        let h = 1e-6;
        let mut rng = ChaCha8Rng::seed_from_u64(11);
        for (weights, twist) in [
            (TwistWeights::Normalised, 0.0),
            (TwistWeights::Normalised, 0.4),
            (TwistWeights::Paper, 0.4),
        ] {
            let r = bent_timber(RuledOptions {
                twist_weights: weights,
                ..RuledOptions::default()
            });
            let pts: Vec<Vec3> = (0..40)
                .map(|_| {
                    Vec3::new(
                        rng.random_range(-0.3..6.3),
                        rng.random_range(-0.1..0.7),
                        rng.random_range(-0.3..0.3),
                    )
                })
                .collect();
            let emb = embed(&r, &pts);
            let p = random_params(&r, &mut rng, 0.2, twist);
            let model = DeformedModel::new(&r, &p).unwrap();
            let deriv = ModelDerivative::new(&model);
            let n = deriv.num_columns();
            assert_eq!(n, 16);
            let frames = deriv.discrete_frames();
            let mut out = vec![Vec3::zeros(); n];
            let mut worst: f64 = 0.0;
            let mut largest: f64 = 0.0;
            for c in 0..n {
                let plus = DeformedModel::new(&r, &moved(&p, c, h)).unwrap();
                let minus = DeformedModel::new(&r, &moved(&p, c, -h)).unwrap();
                for e in emb.points() {
                    let x = deriv.point(e, &mut out);
                    assert!((x - model.point(e)).norm() <= 1e-12);
                    let fd = (plus.point(e) - minus.point(e)) / (2.0 * h);
                    worst = worst.max((fd - out[c]).norm());
                    largest = largest.max(out[c].norm());
                }
                let (fp, fm) = (plus.discrete_frames(), minus.discrete_frames());
                for j in 0..fp.len() {
                    let dc = (fp[j].0 - fm[j].0) / (2.0 * h);
                    let dl = (fp[j].1 - fm[j].1) / (2.0 * h);
                    worst = worst.max((dc - frames[c][j].0).norm());
                    worst = worst.max((dl - frames[c][j].1).norm());
                }
            }
            assert!(worst <= 1e-7, "{weights:?}, twist {twist}: {worst}");
            assert!(
                largest > 0.5,
                "the derivatives must be exercised ({largest})"
            );
        }
    }
}
