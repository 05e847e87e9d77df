//! Ruled-surface FFD: deforming an embedded timber [RS-FFD, Sect. 3.2, Eq. 8–11].
//!
//! For new control points `q_i` and twist angles `α_i` (one per control point, radians):
//!
//! ```text
//! d̂(β)  = Σ_i N_i(β) q_i                                   deformed directrix
//! v̂     = R v,  R = carry_rotation(p, q)                   generator carried rigidly (docs/design.md)
//! l̂1    = d̂'/‖d̂'‖,  g = GS(v̂, l̂1),  L = (l̂1, g, l̂1 × g)   [Eq. 5–6]
//! α(β)  = inverse-distance average of α_i, distances ‖d̂(β) − q_i‖    [Eq. 8]
//! L̂(β)  = L twisted by α(β) right-handed about l̂1          [Eq. 9–10]
//! m     = ξ/ξ̃ − 1,  ξ = Σ_j ‖d̂(β_j) − d̂(β_{j+1})‖              [Eq. 14]
//! x̂     = d̂(β_c) + (1 + r1 m) s l̂1 + (1 + r2 m) t l̂2 + (1 + r3 m) u l̂3   [Eq. 11]
//! ```
//!
//! The paper fixes `r1 = 1` and leaves `s` unscaled; `s` is zero for every point whose foot point
//! is inside the directrix and only points beyond its ends have `s ≠ 0`, which then stretch with
//! the fibre. With the rest parameters every point comes back to where it was (rounding only); a
//! rigid motion of the control points (zero twist) moves every point by that motion.

use ffdkit_geom::Vec3;
use ffdkit_spline::project_table::PowerBasis;
use ffdkit_spline::{Curve3, ProjectionTable};
use nalgebra::Matrix3;
use rayon::prelude::*;

use crate::carry::carry_rotation;
use crate::embed::{EmbeddedPoint, Embedding};
use crate::error::RsffdError;
use crate::ruled::{RuledSurface, check_frame, frame_axes, frame_from, polyline_length};
use crate::twist::{TwistTable, twist_angle, twist_frame};

/// Deformation parameters of one timber: one control point and one twist angle per rest control
/// point.
#[derive(Debug, Clone, PartialEq)]
pub struct Params {
    /// New directrix control points `q_i`, `n_c`.
    pub control_points: Vec<Vec3>,
    /// Twist angle `α_i` per control point, radians in `[−π, π]`, `n_c`.
    pub twist: Vec<f64>,
}

impl Params {
    /// Checks the parameters against `ruled`: as many control points and twist angles as it has
    /// control points, all finite, every twist within `[−π, π]`.
    ///
    /// # Errors
    /// [`RsffdError::ParameterCount`], [`RsffdError::NonFiniteParameter`] (index = control point),
    /// [`RsffdError::TwistOutOfRange`].
    pub fn validate(&self, ruled: &RuledSurface) -> Result<(), RsffdError> {
        let n = ruled.directrix().control_points().len();
        if self.control_points.len() != n {
            return Err(RsffdError::ParameterCount {
                item: "control_points",
                got: self.control_points.len(),
                expected: n,
            });
        }
        if self.twist.len() != n {
            return Err(RsffdError::ParameterCount {
                item: "twist",
                got: self.twist.len(),
                expected: n,
            });
        }
        for (index, p) in self.control_points.iter().enumerate() {
            if let Some(&value) = p.iter().find(|c| !c.is_finite()) {
                return Err(RsffdError::NonFiniteParameter {
                    item: "control_points",
                    index,
                    value,
                });
            }
        }
        for (index, &value) in self.twist.iter().enumerate() {
            if !value.is_finite() {
                return Err(RsffdError::NonFiniteParameter {
                    item: "twist",
                    index,
                    value,
                });
            }
            if value.abs() > std::f64::consts::PI {
                return Err(RsffdError::TwistOutOfRange { index, value });
            }
        }
        Ok(())
    }
}

/// The ruled surface deformed by one set of [`Params`]: build once per parameter set (cheap: no
/// allocation proportional to the cloud), then evaluate any embedded point.
#[derive(Debug, Clone)]
pub struct DeformedModel<'a> {
    ruled: &'a RuledSurface,
    curve: Curve3,
    twist: Vec<f64>,
    twist_free: bool,
    generator: Vec3,
    length: f64,
    scale: Vec3,
}

impl<'a> DeformedModel<'a> {
    /// The deformation of `ruled` by `params`.
    ///
    /// # Errors
    /// Those of [`Params::validate`]; [`RsffdError::DegenerateFrame`] when a deformed discrete
    /// frame is undefined (coincident control points, or the generator turned onto the tangent).
    pub fn new(ruled: &'a RuledSurface, params: &Params) -> Result<DeformedModel<'a>, RsffdError> {
        params.validate(ruled)?;
        let rest = ruled.directrix();
        let curve = Curve3::new(rest.knots().clone(), params.control_points.clone())?;
        let generator = carry_rotation(
            rest.control_points(),
            &params.control_points,
            ruled.options().roll_damping,
        ) * ruled.generator();
        for j in 0..ruled.discrete_points() {
            let beta = ruled.discrete_param(j);
            check_frame(&curve.derivative(beta, 1), &generator, beta)?;
        }
        let length = polyline_length(&curve, ruled.discrete_points());
        let m = length / ruled.length() - 1.0;
        let r = ruled.options().anisotropy;
        Ok(DeformedModel {
            ruled,
            curve,
            twist_free: params.twist.iter().all(|a| *a == 0.0),
            twist: params.twist.clone(),
            generator,
            length,
            scale: Vec3::new(1.0 + r[0] * m, 1.0 + r[1] * m, 1.0 + r[2] * m),
        })
    }

    /// The rest ruled surface this deforms.
    pub fn ruled(&self) -> &RuledSurface {
        self.ruled
    }

    /// The deformed directrix `d̂`.
    pub fn directrix(&self) -> &Curve3 {
        &self.curve
    }

    /// The carried generator direction `v̂ = R v` (unit, world space).
    pub fn generator(&self) -> Vec3 {
        self.generator
    }

    /// Deformed directrix length `ξ` over the discrete points [Eq. 14].
    pub fn length(&self) -> f64 {
        self.length
    }

    /// The twist angles `α_i`, one per control point (radians).
    pub fn twist_angles(&self) -> &[f64] {
        &self.twist
    }

    /// The scale factors `(1 + r1 m, 1 + r2 m, 1 + r3 m)` of Eq. 11, `m = ξ/ξ̃ − 1`.
    pub fn scale(&self) -> Vec3 {
        self.scale
    }

    /// Twisted frame `L̂` at a directrix point `d` with derivative `d1` [Eq. 8–10].
    #[inline]
    fn twisted(&self, d: &Vec3, d1: &Vec3) -> Matrix3<f64> {
        let frame = frame_from(d1, &self.generator);
        if self.twist_free {
            frame
        } else {
            let alpha = twist_angle(
                d,
                self.curve.control_points(),
                &self.twist,
                self.ruled.options().twist_weights,
            );
            twist_frame(&frame, alpha)
        }
    }

    /// Deformed point `d̂(β)` and twisted frame `L̂(β)` (rows `l̂1, l̂2, l̂3`) [Eq. 10].
    pub fn frame_at(&self, beta: f64) -> (Vec3, Matrix3<f64>) {
        let [d, d1, _] = self.curve.derivs(beta);
        (d, self.twisted(&d, &d1))
    }

    /// The `n_d` discrete directrix points `ĉ_j = d̂(β_j)` and their frames `L̂_j`, the input of the
    /// constraint terms [Eq. 14–17].
    pub fn discrete_frames(&self) -> Vec<(Vec3, Matrix3<f64>)> {
        (0..self.ruled.discrete_points())
            .map(|j| self.frame_at(self.ruled.discrete_param(j)))
            .collect()
    }

    /// The deformed position of one embedded point [Eq. 11].
    #[inline]
    pub fn point(&self, e: &EmbeddedPoint) -> Vec3 {
        let (d, d1) = e.directrix(self.curve.control_points(), self.curve.degree() + 1);
        let [l1, l2, l3] = frame_axes(&d1, &self.generator);
        let w = self.scale.component_mul(&e.local);
        // Eq. 10 folded in: t l̂2 + u l̂3 = (t cos α − u sin α) l2 + (t sin α + u cos α) l3.
        let (c2, c3) = if self.twist_free {
            (w.y, w.z)
        } else {
            let alpha = twist_angle(
                &d,
                self.curve.control_points(),
                &self.twist,
                self.ruled.options().twist_weights,
            );
            let (s, c) = alpha.sin_cos();
            (w.y * c - w.z * s, w.y * s + w.z * c)
        };
        d + l1 * w.x + l2 * c2 + l3 * c3
    }

    /// Every point of `embedding`, deformed, in order (in parallel).
    pub fn deform(&self, embedding: &Embedding) -> Vec<Vec3> {
        embedding
            .points()
            .par_iter()
            .map(|e| self.point(e))
            .collect()
    }

    /// A surface normal `n` at the embedded point `e`, carried by the local linear map of Eq. 11
    /// (rotation `L̂ᵀ L` and the anisotropic scale, inverse-transposed) and re-normalised:
    ///
    /// ```text
    /// n̂ = normalise(L̂ᵀ diag(1/(1 + r_k m)) L n)
    /// ```
    pub fn rotate_normal(&self, e: &EmbeddedPoint, n: &Vec3) -> Vec3 {
        let (d, d1) = e.directrix(self.curve.control_points(), self.curve.degree() + 1);
        let local = (e.rest_frame(self.ruled) * n).component_div(&self.scale);
        self.twisted(&d, &d1).tr_mul(&local).normalize()
    }
}

/// Embeds and deforms one point at a time, for a cloud deformed in place (no [`Embedding`]
/// kept): `x ↦ x̂` of [Eq. 7] then [Eq. 11]. A rest directrix with a [`ProjectionTable`] gives
/// the foot point and its tangent from its power form, and the deformed directrix is evaluated
/// in power form too ([`PowerBasis`]: Horner's rule, no knot search); the twist's sine and cosine
/// come from a [`TwistTable`]. The result equals [`DeformedModel::point`] of
/// [`crate::embed::Embedder::embed`] up to rounding and the table's checked tolerance
/// ([`crate::twist::TWIST_TOLERANCE`] in angle).
#[derive(Debug, Clone)]
pub struct PointDeformer<'a> {
    model: &'a DeformedModel<'a>,
    /// The rest directrix's table and the deformed directrix in power form, when it has one.
    table: Option<(ProjectionTable<3>, PowerBasis<3>)>,
    twist: Option<TwistTable>,
}

impl<'a> PointDeformer<'a> {
    /// The deformer of `model`'s rest surface into `model`.
    pub fn new(model: &'a DeformedModel<'a>) -> PointDeformer<'a> {
        let ruled = model.ruled();
        PointDeformer {
            model,
            table: ruled
                .directrix()
                .projection_table()
                .map(|table| (table, PowerBasis::new(model.directrix()))),
            twist: (!model.twist_free).then(|| {
                TwistTable::new(
                    model.directrix(),
                    model.twist_angles(),
                    ruled.options().twist_weights,
                )
            }),
        }
    }

    /// The deformed position of the (finite) point `x` of the rest cloud [Eq. 7, Eq. 11].
    #[inline]
    pub fn point(&self, x: &Vec3) -> Vec3 {
        let rest = self.model.ruled.directrix();
        let certified = self.table.as_ref().and_then(|(table, deformed)| {
            let (foot, d1) = table.project_certified_with_tangent(x)?;
            let [q, q1, _] = deformed.derivs(foot.t);
            Some((foot.t, foot.point, d1, q, q1))
        });
        let (beta, d, d1, q, q1) = certified.unwrap_or_else(|| {
            let beta = rest.project(x).t;
            let [d, d1, _] = rest.derivs(beta);
            let [q, q1, _] = self.model.curve.derivs(beta);
            (beta, d, d1, q, q1)
        });
        let [l1, l2, l3] = frame_axes(&d1, &self.model.ruled.generator());
        let r = x - d;
        let local = Vec3::new(l1.dot(&r), l2.dot(&r), l3.dot(&r));
        let [m1, m2, m3] = frame_axes(&q1, &self.model.generator);
        let w = self.model.scale.component_mul(&local);
        let (c2, c3) = match &self.twist {
            None => (w.y, w.z),
            Some(table) => {
                let (c, s) = table.cos_sin(beta, &q);
                (w.y * c - w.z * s, w.y * s + w.z * c)
            }
        };
        q + m1 * w.x + m2 * c2 + m3 * c3
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::embed::{embed, embed_point};
    use crate::ruled::RuledOptions;
    use crate::ruled::fixtures::bent_timber;
    use crate::twist::TwistWeights;
    use approx::assert_relative_eq;
    use nalgebra::{Rotation3, Unit};
    use proptest::prelude::*;
    use rand::{RngExt, SeedableRng};
    use rand_chacha::ChaCha8Rng;

    /// A 6 m timber bent in y and lifted in z, width along z, 0.4 m × 0.1 m section.
    fn ruled(weights: TwistWeights) -> RuledSurface {
        bent_timber(RuledOptions {
            twist_weights: weights,
            ..RuledOptions::default()
        })
    }

    /// Points around the directrix (and a little past its ends), embedded.
    fn cloud(r: &RuledSurface, seed: u64) -> (Vec<Vec3>, Embedding) {
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let pts: Vec<Vec3> = (0..300)
            .map(|_| {
                let beta: f64 = rng.random_range(-0.02..1.02);
                let (d, l) = r.frame_at(beta.clamp(0.0, 1.0));
                let s = if (0.0..=1.0).contains(&beta) {
                    0.0
                } else {
                    6.0 * (beta - beta.clamp(0.0, 1.0))
                };
                d + l.tr_mul(&Vec3::new(
                    s,
                    rng.random_range(-0.05..0.05),
                    rng.random_range(-0.2..0.2),
                ))
            })
            .collect();
        let e = embed(r, &pts);
        (pts, e)
    }

    fn max_dist(a: &[Vec3], b: &[Vec3]) -> f64 {
        a.iter()
            .zip(b)
            .map(|(x, y)| (x - y).norm())
            .fold(0.0, f64::max)
    }

    #[test]
    fn rest_parameters_are_the_identity() {
        for w in [TwistWeights::Normalised, TwistWeights::Paper] {
            let r = ruled(w);
            let (pts, e) = cloud(&r, 1);
            let model = DeformedModel::new(&r, &r.rest_params()).unwrap();
            assert_relative_eq!(model.length(), r.length(), max_relative = 1e-15);
            assert!(max_dist(&model.deform(&e), &pts) < 1e-9 * r.length());
        }
    }

    #[test]
    fn discrete_frames_are_the_rest_frames_at_rest() {
        let r = ruled(TwistWeights::Normalised);
        let model = DeformedModel::new(&r, &r.rest_params()).unwrap();
        let frames = model.discrete_frames();
        assert_eq!(frames.len(), 100);
        for (j, (c, l)) in frames.iter().enumerate() {
            let (c0, l0) = r.frame_at(r.discrete_param(j));
            assert!((*c - c0).norm() <= 1e-14);
            assert!((*l - l0).norm() <= 1e-12);
        }
    }

    #[test]
    fn stretching_scales_the_section_anisotropically() {
        // Stretch the directrix by 1 % along x: m = ξ/ξ̃ − 1; the section scales by 1 + r_k m.
        let r = ruled(TwistWeights::Normalised);
        let (_, e) = cloud(&r, 2);
        let mut p = r.rest_params();
        for q in &mut p.control_points {
            q.x *= 1.01;
        }
        let model = DeformedModel::new(&r, &p).unwrap();
        let m = model.length() / r.length() - 1.0;
        assert!(m > 0.005);
        for ep in e.points().iter().take(50) {
            let x = model.point(ep);
            let (d, l) = model.frame_at(ep.beta);
            let local = l * (x - d);
            assert_relative_eq!(local.y, (1.0 + 5.0 * m) * ep.local.y, epsilon = 1e-12);
            assert_relative_eq!(local.z, (1.0 + 10.0 * m) * ep.local.z, epsilon = 1e-12);
        }
    }

    #[test]
    fn keeping_the_section_keeps_the_distance_to_the_directrix() {
        // Bend the timber (control points 1 and 2 moved 0.15 m across): with Eq. 11's default
        // anisotropy every point's distance to the directrix grows by (1 + r2 m) or (1 + r3 m);
        // keeping the section, every distance stays what it was (oracle: ‖x̂ − d̂(β_c)‖ against
        // ‖(t, u)‖, the rest distance).
        let r = ruled(TwistWeights::Normalised);
        let (_, e) = cloud(&r, 5);
        let mut p = r.rest_params();
        p.control_points[1].y += 0.15;
        p.control_points[2].y += 0.15;
        let grown = DeformedModel::new(&r, &p).unwrap();
        let m = grown.length() / r.length() - 1.0;
        assert!(m > 1e-3, "{m}");
        let kept_surface = r.clone().keeping_section();
        let kept = DeformedModel::new(&kept_surface, &p).unwrap();
        assert_eq!(kept.length(), grown.length());
        assert_eq!(kept.scale(), Vec3::new(1.0 + m, 1.0, 1.0));
        for ep in e.points().iter().filter(|ep| ep.local.x == 0.0) {
            let rest = ep.local.yz().norm();
            let (d, _) = kept.frame_at(ep.beta);
            assert_relative_eq!((kept.point(ep) - d).norm(), rest, epsilon = 1e-12);
            let (d, _) = grown.frame_at(ep.beta);
            let far = (grown.point(ep) - d).norm();
            assert!(
                far >= (1.0 + 5.0 * m) * rest - 1e-12 && far <= (1.0 + 10.0 * m) * rest + 1e-12
            );
        }
    }

    #[test]
    fn the_point_deformer_equals_the_exact_path_within_its_bound() {
        // Bent and twisted: two control points moved across and up, twists of both signs, both
        // weightings, the section kept and not; points around the timber, past its ends, and
        // far off (the exact projection there). Bound: 1e-9 of the timber's length.
        let mut rng = ChaCha8Rng::seed_from_u64(12);
        for w in [TwistWeights::Normalised, TwistWeights::Paper] {
            for keep in [false, true] {
                let r = if keep {
                    ruled(w).keeping_section()
                } else {
                    ruled(w)
                };
                let (mut pts, _) = cloud(&r, 13);
                pts.extend((0..300).map(|_| {
                    Vec3::new(
                        rng.random_range(-3.0..9.0),
                        rng.random_range(-8.0..8.0),
                        rng.random_range(-8.0..8.0),
                    )
                }));
                let mut p = r.rest_params();
                p.control_points[1] += Vec3::new(0.1, 0.3, -0.2);
                p.control_points[2] += Vec3::new(-0.05, 0.1, 0.25);
                p.twist = vec![0.2, -0.6, 0.9, -0.3];
                let model = DeformedModel::new(&r, &p).unwrap();
                let fast = PointDeformer::new(&model);
                let worst = pts
                    .iter()
                    .map(|x| (fast.point(x) - model.point(&embed_point(&r, x))).norm())
                    .fold(0.0, f64::max);
                assert!(worst <= 1e-9 * r.length(), "{w:?} keep {keep}: {worst:e}");
                // Without twist the same (no table).
                p.twist = vec![0.0; 4];
                let model = DeformedModel::new(&r, &p).unwrap();
                let fast = PointDeformer::new(&model);
                for x in &pts {
                    let exact = model.point(&embed_point(&r, x));
                    assert!((fast.point(x) - exact).norm() <= 1e-12 * r.length());
                }
            }
        }
    }

    #[test]
    fn bad_parameters_are_typed_errors() {
        let r = ruled(TwistWeights::Normalised);
        let mut p = r.rest_params();
        p.twist[2] = -3.2;
        assert!(matches!(
            DeformedModel::new(&r, &p),
            Err(RsffdError::TwistOutOfRange { index: 2, .. })
        ));
        let mut p = r.rest_params();
        p.control_points.push(Vec3::zeros());
        assert!(matches!(
            DeformedModel::new(&r, &p),
            Err(RsffdError::ParameterCount {
                item: "control_points",
                ..
            })
        ));
        let mut p = r.rest_params();
        p.control_points[1].z = f64::INFINITY;
        assert!(matches!(
            DeformedModel::new(&r, &p),
            Err(RsffdError::NonFiniteParameter {
                item: "control_points",
                index: 1,
                ..
            })
        ));
        let mut p = r.rest_params();
        p.control_points = vec![Vec3::new(1.0, 1.0, 1.0); 4];
        assert!(matches!(
            DeformedModel::new(&r, &p),
            Err(RsffdError::DegenerateFrame { .. })
        ));
    }

    #[test]
    fn normals_turn_with_the_frame() {
        // A rigid rotation of the control points rotates normals by the same rotation.
        let r = ruled(TwistWeights::Normalised);
        let (_, e) = cloud(&r, 3);
        let q = Rotation3::from_euler_angles(0.2, 0.5, -0.4);
        let p = Params {
            control_points: r
                .rest_params()
                .control_points
                .iter()
                .map(|x| q * x)
                .collect(),
            twist: vec![0.0; 4],
        };
        let model = DeformedModel::new(&r, &p).unwrap();
        let n = Vec3::new(0.3, -0.2, 0.9).normalize();
        for ep in e.points().iter().take(20) {
            assert!((model.rotate_normal(ep, &n) - q * n).norm() <= 1e-12);
        }
    }

    fn rotation(ax: f64, ay: f64, az: f64, angle: f64) -> Rotation3<f64> {
        Rotation3::from_axis_angle(&Unit::new_normalize(Vec3::new(ax, ay, az)), angle)
    }

    proptest! {
        #![proptest_config(ProptestConfig {
            cases: 64,
            rng_seed: proptest::test_runner::RngSeed::Fixed(20261216),
            failure_persistence: None,
            ..ProptestConfig::default()
        })]

        #[test]
        fn identity_for_any_rest_surface(
            lift in prop::array::uniform6(-1.0f64..1.0), seed in 0u64..1000,
        ) {
            let c = Curve3::clamped(3, vec![
                Vec3::new(0.0, 0.0, 0.0), Vec3::new(2.0, lift[0], lift[1]),
                Vec3::new(4.0, lift[2], lift[3]), Vec3::new(6.0, lift[4], lift[5]),
            ]).unwrap();
            let r = RuledSurface::new(c, Vec3::new(0.0, 0.3, 1.0), 100, RuledOptions::default()).unwrap();
            let (pts, e) = cloud(&r, seed);
            let model = DeformedModel::new(&r, &r.rest_params()).unwrap();
            prop_assert!(max_dist(&model.deform(&e), &pts) < 1e-9 * r.length());
        }

        #[test]
        fn rigid_motions_of_the_control_points_move_points_rigidly(
            ax in -1.0f64..1.0, ay in -1.0f64..1.0, az in 0.1f64..1.0, angle in -3.1f64..3.1,
            t in prop::array::uniform3(-20.0f64..20.0), seed in 0u64..1000,
        ) {
            let r = ruled(TwistWeights::Normalised);
            let (pts, e) = cloud(&r, seed);
            let q = rotation(ax, ay, az, angle);
            let shift = Vec3::from(t);
            let p = Params {
                control_points: r.rest_params().control_points.iter().map(|x| q * x + shift).collect(),
                twist: vec![0.0; 4],
            };
            let model = DeformedModel::new(&r, &p).unwrap();
            let moved: Vec<Vec3> = pts.iter().map(|x| q * x + shift).collect();
            prop_assert!(max_dist(&model.deform(&e), &moved) < 1e-9 * r.length());
        }

        #[test]
        fn uniform_twist_rotates_each_section_about_the_directrix(alpha in -3.1f64..3.1, seed in 0u64..1000) {
            let r = ruled(TwistWeights::Normalised);
            let (pts, e) = cloud(&r, seed);
            let p = Params { control_points: r.rest_params().control_points, twist: vec![alpha; 4] };
            let model = DeformedModel::new(&r, &p).unwrap();
            for (x, ep) in pts.iter().zip(e.points()) {
                let (d, l) = r.frame_at(ep.beta);
                let axis = Unit::new_normalize(l.row(0).transpose());
                let expected = d + Rotation3::from_axis_angle(&axis, alpha) * (x - d);
                prop_assert!((model.point(ep) - expected).norm() < 1e-9 * r.length());
            }
        }

        #[test]
        fn a_positive_twist_turns_the_width_towards_l3(alpha in 0.01f64..1.0, beta in 0.0f64..1.0) {
            // Literal Eq. 8 weights sum to between 1 and sqrt(n_c) = 2: the turn is in [α, 2α].
            let r = ruled(TwistWeights::Paper);
            let model = DeformedModel::new(&r, &Params { control_points: r.rest_params().control_points, twist: vec![alpha; 4] }).unwrap();
            let (_, rest) = r.frame_at(beta);
            let (_, twisted) = model.frame_at(beta);
            let turned = twisted.row(1).dot(&rest.row(2)).atan2(twisted.row(1).dot(&rest.row(1)));
            prop_assert!(turned >= alpha - 1e-12 && turned <= 2.0 * alpha + 1e-12, "{turned} for {alpha}");
        }
    }
}
