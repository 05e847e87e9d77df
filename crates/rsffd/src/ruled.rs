//! The rest ruled surface of one timber [RS-FFD, Sect. 3.1, Eq. 1, 5, 6, 14].
//!
//! ```text
//! r(β, γ) = d(β) + γ g(β)                                   [Eq. 1]
//! g(β)    = (v − (l1·v) l1) / ‖v − (l1·v) l1‖,  l1 = d'(β)/‖d'(β)‖   [Eq. 5]
//! L(β)    = rows (l1, g, l1 × g)                            [Eq. 6]
//! ξ̃       = Σ_j ‖c_j − c_{j+1}‖,  c_j = d(β_j), β_j equally spaced   [Eq. 14]
//! ```
//!
//! `d` is an open B-spline (clamped cubic with 4 control points by default), `v` a unit vector in
//! world space along the timber's width. Frames are `Matrix3<f64>` whose **rows** are `l1, l2, l3`
//! (the paper's `L`), so local coordinates are `(s, t, u)ᵀ = L (x − d(β))` and
//! `x = d(β) + Lᵀ (s, t, u)ᵀ` [Eq. 7].

use ffdkit_geom::Vec3;
use ffdkit_spline::Curve3;
use nalgebra::Matrix3;
use serde::{Deserialize, Serialize};

use crate::carry::ROLL_DAMPING;
use crate::deform::Params;
use crate::error::RsffdError;
use crate::twist::TwistWeights;

/// Largest directrix degree supported (embedded points keep their basis values in fixed arrays).
pub const MAX_DIRECTRIX_DEGREE: usize = 5;

/// Which medial skeleton the directrix is fitted to.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum SkeletonMethod {
    /// The L1-medial skeleton [Huang et al. 2013], as in the paper.
    #[default]
    L1,
    /// Slice centroids along the principal axis: a fast path for plank-like clouds.
    Slices,
}

/// Deformation options stored with the ruled surface.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct RuledOptions {
    /// Expansion rates `r = (r1, r2, r3)` along the fibre `l1`, radial `l2` and tangential `l3`
    /// directions [Eq. 11]; the paper's `1 : 5 : 10` by default.
    pub anisotropy: [f64; 3],
    /// How the control-point twist angles are averaged [Eq. 8].
    pub twist_weights: TwistWeights,
    /// Damping `ρ ≥ 0` of the generator's roll about (nearly) straight control polygons
    /// ([`crate::carry`]; 0 = plain Kabsch).
    pub roll_damping: f64,
}

impl Default for RuledOptions {
    fn default() -> Self {
        RuledOptions {
            anisotropy: [1.0, 5.0, 10.0],
            twist_weights: TwistWeights::Normalised,
            roll_damping: ROLL_DAMPING,
        }
    }
}

/// The frame rows `(l1, l2, l3)` from a directrix derivative and a generator direction:
/// `l1 = d'/‖d'‖`, `l2` = Gram–Schmidt of `v` against `l1` [Eq. 5], `l3 = l1 × l2` [Eq. 6].
/// Degenerate (NaN) when `d' = 0` or `v ∥ d'`; callers validate at construction.
#[inline]
pub(crate) fn frame_from(derivative: &Vec3, v: &Vec3) -> Matrix3<f64> {
    let [l1, l2, l3] = frame_axes(derivative, v);
    Matrix3::from_rows(&[l1.transpose(), l2.transpose(), l3.transpose()])
}

/// The rows of [`frame_from`] as vectors `[l1, l2, l3]`.
#[inline]
pub(crate) fn frame_axes(derivative: &Vec3, v: &Vec3) -> [Vec3; 3] {
    let l1 = derivative / derivative.norm();
    let g = v - l1 * l1.dot(v);
    let l2 = g / g.norm();
    [l1, l2, l1.cross(&l2)]
}

/// Checks a frame built by [`frame_from`]: finite, and the generator not within ~0.06° of the
/// tangent.
pub(crate) fn check_frame(derivative: &Vec3, v: &Vec3, beta: f64) -> Result<(), RsffdError> {
    let n = derivative.norm();
    if n == 0.0 || !n.is_finite() {
        return Err(RsffdError::DegenerateFrame {
            beta,
            reason: "the directrix tangent vanishes (coincident control points); spread the control points",
        });
    }
    if (v - derivative * (derivative.dot(v) / (n * n))).norm() <= 1e-3 * v.norm() {
        return Err(RsffdError::DegenerateFrame {
            beta,
            reason: "the generator is parallel to the directrix tangent; the generator must cross the timber's width",
        });
    }
    Ok(())
}

/// One timber's rest ruled surface: directrix, generator, discrete points and rest length.
///
/// Serialised (JSON) through [`crate::file::RuledSurfaceFile`]; loading recomputes and
/// re-validates everything.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(
    try_from = "crate::file::RuledSurfaceFile",
    into = "crate::file::RuledSurfaceFile"
)]
pub struct RuledSurface {
    directrix: Curve3,
    generator: Vec3,
    discrete_points: usize,
    length: f64,
    options: RuledOptions,
    skeleton: Vec<Vec3>,
    skeleton_method: Option<SkeletonMethod>,
}

impl RuledSurface {
    /// A ruled surface from its rest directrix (open, degree ≤ [`MAX_DIRECTRIX_DEGREE`]), the
    /// generator direction `generator` (normalised here unless already unit), `discrete_points ≥ 2` and options.
    ///
    /// # Errors
    /// [`RsffdError::InvalidParameter`] for a periodic directrix, a too-high degree, fewer than 2
    /// discrete points or bad options; [`RsffdError::NonFiniteParameter`] for a non-finite or zero
    /// generator; [`RsffdError::DegenerateFrame`] when a discrete frame is undefined.
    pub fn new(
        directrix: Curve3,
        generator: Vec3,
        discrete_points: usize,
        options: RuledOptions,
    ) -> Result<RuledSurface, RsffdError> {
        if directrix.is_periodic() {
            return Err(RsffdError::invalid(
                "directrix periodicity",
                1.0,
                "the directrix must be an open curve",
            ));
        }
        if directrix.degree() > MAX_DIRECTRIX_DEGREE {
            return Err(RsffdError::invalid(
                "degree",
                directrix.degree() as f64,
                format!("use a directrix degree from 1 to {MAX_DIRECTRIX_DEGREE}"),
            ));
        }
        if discrete_points < 2 {
            return Err(RsffdError::invalid(
                "discrete_points",
                discrete_points as f64,
                "use at least 2 discrete points",
            ));
        }
        for (k, r) in options.anisotropy.iter().enumerate() {
            if !r.is_finite() {
                return Err(RsffdError::NonFiniteParameter {
                    item: "anisotropy",
                    index: k,
                    value: *r,
                });
            }
        }
        if options.roll_damping < 0.0 || !options.roll_damping.is_finite() {
            return Err(RsffdError::invalid(
                "roll_damping",
                options.roll_damping,
                "use a finite damping >= 0 (default 1e-4, 0 = plain Kabsch)",
            ));
        }
        for (k, c) in generator.iter().enumerate() {
            if !c.is_finite() {
                return Err(RsffdError::NonFiniteParameter {
                    item: "generator",
                    index: k,
                    value: *c,
                });
            }
        }
        if generator.norm() == 0.0 {
            return Err(RsffdError::invalid(
                "generator length",
                0.0,
                "give a non-zero generator direction",
            ));
        }
        // Normalise, but leave an already unit vector bit for bit (so a JSON round trip is exact).
        let generator = if (generator.norm() - 1.0).abs() <= 4.0 * f64::EPSILON {
            generator
        } else {
            generator.normalize()
        };
        let mut ruled = RuledSurface {
            directrix,
            generator,
            discrete_points,
            length: 0.0,
            options,
            skeleton: Vec::new(),
            skeleton_method: None,
        };
        for j in 0..discrete_points {
            let beta = ruled.discrete_param(j);
            check_frame(&ruled.directrix.derivative(beta, 1), &ruled.generator, beta)?;
        }
        ruled.length = polyline_length(&ruled.directrix, discrete_points);
        if ruled.length == 0.0 || !ruled.length.is_finite() {
            return Err(RsffdError::invalid(
                "directrix length",
                ruled.length,
                "the directrix must not be a point",
            ));
        }
        Ok(ruled)
    }

    /// The same surface remembering the skeleton it was fitted to (for the JSON file).
    pub fn with_skeleton(mut self, method: SkeletonMethod, points: Vec<Vec3>) -> RuledSurface {
        self.skeleton_method = Some(method);
        self.skeleton = points;
        self
    }

    /// The same surface with the across-grain anisotropy switched off, `r2 = r3 = 0`, so that a
    /// deformation keeps the cross-section [Eq. 11]:
    ///
    /// ```text
    /// x̂ = d̂(β_c) + (1 + r1 m) s l̂1 + t l̂2 + u l̂3,    m = ξ/ξ̃ − 1
    /// ```
    ///
    /// The frame `L̂` is orthonormal, so every section across the fibre keeps its size and shape
    /// (it only moves and turns with the directrix); the along-grain stretch follows the
    /// directrix's length (points past its ends, `s ≠ 0`, scale by `1 + r1 m`).
    pub fn keeping_section(mut self) -> RuledSurface {
        self.options.anisotropy[1] = 0.0;
        self.options.anisotropy[2] = 0.0;
        self
    }

    /// The rest directrix `d(β)`.
    pub fn directrix(&self) -> &Curve3 {
        &self.directrix
    }

    /// The unit generator direction `v` (world space) [Eq. 5].
    pub fn generator(&self) -> Vec3 {
        self.generator
    }

    /// Number of discrete points `n_d` along the directrix.
    pub fn discrete_points(&self) -> usize {
        self.discrete_points
    }

    /// The `j`-th discrete parameter `β_j = a + (b − a) j / (n_d − 1)` on the domain `[a, b]`.
    pub fn discrete_param(&self, j: usize) -> f64 {
        self.directrix.sample_param(j, self.discrete_points)
    }

    /// Rest length `ξ̃` of the directrix over its discrete points [Eq. 14].
    pub fn length(&self) -> f64 {
        self.length
    }

    /// Deformation options (anisotropy, twist weights).
    pub fn options(&self) -> RuledOptions {
        self.options
    }

    /// The skeleton points the directrix was fitted to (empty if not fitted).
    pub fn skeleton(&self) -> &[Vec3] {
        &self.skeleton
    }

    /// The skeleton method used by the fit, if any.
    pub fn skeleton_method(&self) -> Option<SkeletonMethod> {
        self.skeleton_method
    }

    /// The same surface under a similarity: directrix control points and skeleton mapped by
    /// `point`, the generator by `direction` (its linear part). A similarity maps a B-spline by
    /// its control points exactly, and the rest length follows it.
    ///
    /// # Errors
    /// Those of [`RuledSurface::new`] (none when the maps are a similarity).
    pub fn mapped(
        &self,
        point: impl Fn(&Vec3) -> Vec3,
        direction: impl Fn(&Vec3) -> Vec3,
    ) -> Result<RuledSurface, RsffdError> {
        let control = self.directrix.control_points().iter().map(&point).collect();
        let directrix = Curve3::new(self.directrix.knots().clone(), control)?;
        let mut out = RuledSurface::new(
            directrix,
            direction(&self.generator),
            self.discrete_points,
            self.options,
        )?;
        out.skeleton = self.skeleton.iter().map(&point).collect();
        out.skeleton_method = self.skeleton_method;
        Ok(out)
    }

    /// The parameters that leave the timber as it is: rest control points, zero twist.
    pub fn rest_params(&self) -> Params {
        Params {
            control_points: self.directrix.control_points().to_vec(),
            twist: vec![0.0; self.directrix.control_points().len()],
        }
    }

    /// Rest point `d(β)` and rest frame `L(β)` (rows `l1, l2, l3`) [Eq. 6].
    pub fn frame_at(&self, beta: f64) -> (Vec3, Matrix3<f64>) {
        let [d, d1, _] = self.directrix.derivs(beta);
        (d, frame_from(&d1, &self.generator))
    }
}

/// `Σ_j ‖c_j − c_{j+1}‖` over `n` equally spaced parameters of `curve` [Eq. 14].
pub(crate) fn polyline_length(curve: &Curve3, n: usize) -> f64 {
    let mut prev = curve.eval(curve.sample_param(0, n));
    let mut total = 0.0;
    for j in 1..n {
        let c = curve.eval(curve.sample_param(j, n));
        total += (c - prev).norm();
        prev = c;
    }
    total
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

    fn arc() -> Curve3 {
        Curve3::clamped(
            3,
            vec![
                Vec3::new(0.0, 0.0, 0.0),
                Vec3::new(1.0, 0.3, 0.0),
                Vec3::new(2.0, 0.3, 0.0),
                Vec3::new(3.0, 0.0, 0.0),
            ],
        )
        .unwrap()
    }

    #[test]
    fn frames_are_right_handed_orthonormal_with_l1_along_the_tangent() {
        let r = RuledSurface::new(
            arc(),
            Vec3::new(0.1, 0.0, 2.0),
            100,
            RuledOptions::default(),
        )
        .unwrap();
        assert_relative_eq!(r.generator().norm(), 1.0, epsilon = 1e-15);
        for beta in [0.0, 0.3, 0.77, 1.0] {
            let (d, l) = r.frame_at(beta);
            assert!((d - r.directrix().eval(beta)).norm() <= 1e-15);
            assert!((l * l.transpose() - Matrix3::identity()).norm() <= 1e-14);
            assert_relative_eq!(l.determinant(), 1.0, epsilon = 1e-14);
            let t = r.directrix().derivative(beta, 1).normalize();
            assert!((l.row(0).transpose() - t).norm() <= 1e-14);
            // l2 is v minus its tangential part, normalised.
            let g = r.generator() - t * t.dot(&r.generator());
            assert!((l.row(1).transpose() - g.normalize()).norm() <= 1e-14);
        }
    }

    #[test]
    fn rest_length_is_the_discrete_polyline_length() {
        let r = RuledSurface::new(arc(), Vec3::z(), 7, RuledOptions::default()).unwrap();
        let pts = arc().sample(7);
        let direct: f64 = pts.windows(2).map(|w| (w[1] - w[0]).norm()).sum();
        assert_relative_eq!(r.length(), direct, max_relative = 1e-15);
        // Fine sampling converges to the arc length.
        let fine = RuledSurface::new(arc(), Vec3::z(), 2000, RuledOptions::default()).unwrap();
        assert_relative_eq!(fine.length(), arc().arc_length(), max_relative = 1e-6);
    }

    #[test]
    fn degenerate_inputs_are_typed_errors() {
        let line =
            Curve3::clamped(3, (0..4).map(|i| Vec3::new(i as f64, 0.0, 0.0)).collect()).unwrap();
        assert!(matches!(
            RuledSurface::new(line, Vec3::x(), 100, RuledOptions::default()),
            Err(RsffdError::DegenerateFrame { .. })
        ));
        assert!(matches!(
            RuledSurface::new(
                arc(),
                Vec3::new(f64::NAN, 0.0, 1.0),
                100,
                RuledOptions::default()
            ),
            Err(RsffdError::NonFiniteParameter {
                item: "generator",
                index: 0,
                ..
            })
        ));
        assert!(matches!(
            RuledSurface::new(arc(), Vec3::z(), 1, RuledOptions::default()),
            Err(RsffdError::InvalidParameter {
                name: "discrete_points",
                ..
            })
        ));
        let point = Curve3::clamped(3, vec![Vec3::zeros(); 4]).unwrap();
        assert!(matches!(
            RuledSurface::new(point, Vec3::z(), 100, RuledOptions::default()),
            Err(RsffdError::DegenerateFrame { .. })
        ));
    }
}

/// Fixtures the unit tests of several modules share.
#[cfg(test)]
pub(crate) mod fixtures {
    use super::*;

    /// A 6 m timber bent in y and lifted in z: cubic directrix with control points (0, 0, 0),
    /// (2, 0.6, 0), (4, 0.6, 0.2), (6, 0, 0), generator (0, 0.1, 1), 100 discrete points.
    pub(crate) fn bent_timber(options: RuledOptions) -> RuledSurface {
        let c = Curve3::clamped(
            3,
            vec![
                Vec3::new(0.0, 0.0, 0.0),
                Vec3::new(2.0, 0.6, 0.0),
                Vec3::new(4.0, 0.6, 0.2),
                Vec3::new(6.0, 0.0, 0.0),
            ],
        )
        .unwrap();
        RuledSurface::new(c, Vec3::new(0.0, 0.1, 1.0), 100, options).unwrap()
    }
}
