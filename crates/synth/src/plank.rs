//! The shape of a synthetic plank: a bent centreline, a twist profile and the frame they carry.
//!
//! See [`PlankShape`] for the map and the frame convention.

use std::fmt;
use std::sync::Arc;

use ffdkit_geom::Vec3;
use ffdkit_spline::Curve3;

use super::centreline::Centreline;
use crate::SynthError;

/// Size of the unbent plank, in the cloud's units (metres for scans). All three are positive.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PlankDims {
    /// Length `L` along the fibre (the centreline's arc length).
    pub length: f64,
    /// Width `W` across, along the generator.
    pub width: f64,
    /// Thickness `T` through.
    pub thickness: f64,
}

/// How the centreline is bent. Every bend keeps the centreline's arc length equal to the plank
/// length.
#[derive(Debug, Clone)]
pub enum Bend {
    /// A straight centreline along world `+x`.
    Straight,
    /// One circular arc in the `xz` plane whose greatest distance from its chord is `|sagitta|`
    /// (towards `+z` when positive). `|sagitta| ≤ L/π` (a half circle at most); 0 is straight.
    Arc {
        /// Signed sagitta: `R (1 − cos(L / 2R))` for the arc's radius `R`.
        sagitta: f64,
    },
    /// Two circular arcs of length `L/2` each, bulging to opposite sides (towards `+z`, then
    /// `−z`, when positive), tangent-continuous where they meet: an S. `|sagitta|` is each arc's
    /// distance from its own chord, at most `L/(2π)`.
    SCurve {
        /// Signed sagitta of the first half.
        sagitta: f64,
    },
    /// Any open curve, used where it lies (world coordinates). The plank follows it by arc
    /// length, centred on it (the curve must be at least `L` long); its untwisted width starts
    /// as `width` made perpendicular to the curve's first tangent and is carried along without
    /// turning about the tangent (a rotation-minimising frame, by double reflection
    /// [Wang et al. 2008, "Computation of rotation minimizing frames", ACM TOG 27(1)]).
    Curve {
        /// The centreline, any parametrisation.
        curve: Curve3,
        /// Initial width direction (need not be unit or perpendicular, must not be tangent).
        width: Vec3,
    },
}

/// The twist angle profile `φ(x)` in radians, `x ∈ [0, L]` the arc length along the centreline.
/// Positive angles turn the width right-handedly about the tangent.
#[derive(Clone, Default)]
pub enum Twist {
    /// No twist: `φ ≡ 0`.
    #[default]
    None,
    /// Uniform twist from `φ(0) = 0` to `φ(L) = total`: `φ(x) = total · x / L`.
    Linear {
        /// Total twist over the length, radians.
        total: f64,
    },
    /// Any profile. It must be finite on `[0, L]` (checked on 1001 equally spaced samples).
    Profile(Arc<dyn Fn(f64) -> f64 + Send + Sync>),
}

impl fmt::Debug for Twist {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Twist::None => write!(f, "Twist::None"),
            Twist::Linear { total } => write!(f, "Twist::Linear {{ total: {total} }}"),
            Twist::Profile(_) => write!(f, "Twist::Profile(..)"),
        }
    }
}

/// The right-handed orthonormal frame of the plank at one point of its centreline.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Frame {
    /// The centreline point `c(x)`.
    pub origin: Vec3,
    /// Unit tangent `c'(x)`, along the fibre (towards increasing `x`).
    pub tangent: Vec3,
    /// Unit width direction `w(x)` (the true generator), twisted.
    pub width: Vec3,
    /// Unit thickness direction `n(x) = tangent × width`.
    pub thickness: Vec3,
}

/// A bent and twisted plank: the map from flat local coordinates to world space.
///
/// It maps *flat local coordinates* `(x, y, z)` of the unbent plank
/// (`x ∈ [0, L]` along, `y ∈ [−W/2, W/2]` across, `z ∈ [−T/2, T/2]` through) to world space:
///
/// ```text
/// place(x, y, z) = c(x) + y·w(x) + z·n(x)
/// ```
///
/// where `c` is the centreline parametrised by arc length (`‖c'(x)‖ = 1`, so the fibre length
/// `L` is kept whatever the bend) and `(t, w, n) = (c', w, t × w)` is the right-handed frame at
/// `x`: tangent, width, thickness. The untwisted width `w₀` is transported along the centreline
/// without turning about it; the twist `φ(x)` then turns it right-handedly about the tangent:
///
/// ```text
/// w(x) = cos φ(x)·w₀(x) + sin φ(x)·n₀(x),     n(x) = −sin φ(x)·w₀(x) + cos φ(x)·n₀(x)
/// ```
///
/// World placement of the built-in bends: the centreline lies in the world `xz` plane, its chord
/// along `+x` centred on the origin, the untwisted width is world `+y` and the untwisted thickness
/// direction is `t × y` (world `+z` where the tangent is `+x`). A positive sagitta bulges towards
/// `+z`, so the `z = +T/2` face is the convex (outer) one.
#[derive(Debug, Clone)]
pub struct PlankShape {
    dims: PlankDims,
    line: Centreline,
    twist: Twist,
}

/// Checks that `value` is finite and positive.
fn positive(name: &'static str, value: f64) -> Result<f64, SynthError> {
    if value.is_finite() && value > 0.0 {
        Ok(value)
    } else {
        Err(SynthError::invalid(
            name,
            value,
            "must be a positive finite number",
        ))
    }
}

impl PlankShape {
    /// A plank of size `dims`, bent by `bend` and twisted by `twist`.
    ///
    /// ```
    /// use ffdkit_synth::{Bend, PlankDims, PlankShape, Twist};
    /// let dims = PlankDims { length: 12.0, width: 0.5, thickness: 0.06 };
    /// let shape = PlankShape::new(dims, Bend::Arc { sagitta: 0.6 }, Twist::None).unwrap();
    /// let mid = shape.frame(6.0).origin;
    /// assert!((mid.z - 0.6).abs() < 1e-12); // the arc's middle is `sagitta` above its chord
    /// ```
    ///
    /// # Errors
    /// [`SynthError::InvalidParameter`] for a non-positive or non-finite dimension, a sagitta
    /// beyond a half circle (`L/π` for an arc, `L/2π` for an S-curve) or non-finite, a curve
    /// that is periodic or shorter than `L`, a width hint tangent to the curve, and a twist that
    /// is not finite on `[0, L]`.
    pub fn new(dims: PlankDims, bend: Bend, twist: Twist) -> Result<PlankShape, SynthError> {
        let len = positive("plank length", dims.length)?;
        positive("plank width", dims.width)?;
        positive("plank thickness", dims.thickness)?;
        let (sagitta, pieces) = match bend {
            Bend::Straight => (0.0, 1),
            Bend::Arc { sagitta } => (sagitta, 1),
            Bend::SCurve { sagitta } => (sagitta, 2),
            Bend::Curve { curve, width } => {
                let line = Centreline::curve(curve, len, width)?;
                return PlankShape::checked(PlankShape { dims, line, twist });
            }
        };
        let max = len / (pieces as f64 * std::f64::consts::PI);
        if !(sagitta.is_finite() && sagitta.abs() <= max) {
            return Err(SynthError::invalid(
                "plank sagitta",
                sagitta,
                format!("must be finite with |sagitta| ≤ {max} (a half circle per arc)"),
            ));
        }
        let line = Centreline::arcs(sagitta, len, pieces);
        PlankShape::checked(PlankShape { dims, line, twist })
    }

    /// `shape` if its twist is finite on `[0, L]`.
    fn checked(shape: PlankShape) -> Result<PlankShape, SynthError> {
        let len = shape.dims.length;
        for k in 0..=1000 {
            let x = len * k as f64 / 1000.0;
            let phi = shape.twist_angle(x);
            if !phi.is_finite() {
                return Err(SynthError::invalid(
                    "plank twist",
                    phi,
                    format!("the twist profile must be finite on [0, {len}]; it is not at {x}"),
                ));
            }
        }
        Ok(shape)
    }

    /// The plank's size.
    pub fn dims(&self) -> PlankDims {
        self.dims
    }

    /// The twist angle `φ(x)` in radians.
    pub fn twist_angle(&self, x: f64) -> f64 {
        match &self.twist {
            Twist::None => 0.0,
            Twist::Linear { total } => total * x / self.dims.length,
            Twist::Profile(f) => f(x),
        }
    }

    /// The frame at arc length `x` along the centreline. `x` outside `[0, L]` extends the first
    /// or last piece of the centreline (noise can push points slightly past the ends).
    pub fn frame(&self, x: f64) -> Frame {
        let (origin, tangent, w0) = self.line.at(x);
        let n0 = tangent.cross(&w0);
        let (sin, cos) = self.twist_angle(x).sin_cos();
        Frame {
            origin,
            tangent,
            width: cos * w0 + sin * n0,
            thickness: -sin * w0 + cos * n0,
        }
    }

    /// World position of the flat local point `local = (x, y, z)`:
    /// `c(x) + y·w(x) + z·n(x)`.
    pub fn place_point(&self, local: &Vec3) -> Vec3 {
        let f = self.frame(local.x);
        f.origin + local.y * f.width + local.z * f.thickness
    }

    /// World positions of flat local points (`n` in, `n` out, same order): see
    /// [`PlankShape::place_point`].
    pub fn place(&self, local: &[Vec3]) -> Vec<Vec3> {
        local.iter().map(|p| self.place_point(p)).collect()
    }

    /// The true directrix: `n ≥ 2` centreline points at equal arc-length steps `L / (n − 1)`,
    /// from `c(0)` to `c(L)`.
    pub fn directrix(&self, n: usize) -> Vec<Vec3> {
        self.stations(n).map(|x| self.frame(x).origin).collect()
    }

    /// The true generators: the unit width directions `w(x)` at the [`PlankShape::directrix`]
    /// stations.
    pub fn generators(&self, n: usize) -> Vec<Vec3> {
        self.stations(n).map(|x| self.frame(x).width).collect()
    }

    /// `n ≥ 2` equally spaced arc lengths from 0 to `L`.
    fn stations(&self, n: usize) -> impl Iterator<Item = f64> + '_ {
        assert!(n >= 2, "PlankShape: at least 2 stations, {n} asked");
        (0..n).map(move |k| self.dims.length * k as f64 / (n - 1) as f64)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;
    use ffdkit_geom::skeleton::Skeleton;

    const DIMS: PlankDims = PlankDims {
        length: 12.0,
        width: 0.5,
        thickness: 0.06,
    };

    fn polyline_length(p: &[Vec3]) -> f64 {
        Skeleton { points: p.to_vec() }.length()
    }

    #[test]
    fn fibre_length_is_kept_by_every_bend() {
        for bend in [
            Bend::Straight,
            Bend::Arc { sagitta: 0.6 },
            Bend::Arc { sagitta: -3.0 },
            Bend::Arc {
                sagitta: 12.0 / std::f64::consts::PI,
            },
            Bend::SCurve { sagitta: 0.4 },
        ] {
            let shape = PlankShape::new(DIMS, bend.clone(), Twist::None).unwrap();
            // A chord of a circle of radius R ≥ 12/π over arc Δ = 6e-5 is shorter than the arc by
            // Δ³/24R² < 6e-17: the polyline deficit is below 1e-11 relative.
            let len = polyline_length(&shape.directrix(200_001));
            assert_relative_eq!(len, 12.0, max_relative = 1e-10);
            // Unit speed, by central differences of the placed centreline (off the S-curve's
            // junction at x = 6, where the curvature jumps).
            for k in 1..21 {
                let x = 0.55 * k as f64;
                let e = 1e-5;
                let d = shape.place_point(&Vec3::new(x + e, 0.0, 0.0))
                    - shape.place_point(&Vec3::new(x - e, 0.0, 0.0));
                assert_relative_eq!(d.norm() / (2.0 * e), 1.0, max_relative = 1e-8);
                let f = shape.frame(x);
                assert!((d.normalize() - f.tangent).norm() < 1e-8, "{bend:?} at {x}");
            }
        }
    }

    #[test]
    fn sagitta_and_chord_are_where_documented() {
        let shape = PlankShape::new(DIMS, Bend::Arc { sagitta: 0.6 }, Twist::None).unwrap();
        let ends = [shape.frame(0.0).origin, shape.frame(12.0).origin];
        assert!((ends[0] + ends[1]).norm() < 1e-12);
        assert_relative_eq!(ends[0].z, 0.0, epsilon = 1e-12);
        assert!(ends[1].x > 0.0);
        let top = shape
            .directrix(1001)
            .iter()
            .map(|p| p.z)
            .fold(f64::MIN, f64::max);
        assert_relative_eq!(top, 0.6, epsilon = 1e-12);

        let s = PlankShape::new(DIMS, Bend::SCurve { sagitta: 0.3 }, Twist::None).unwrap();
        assert_relative_eq!(s.frame(3.0).origin.z, 0.3, epsilon = 1e-12);
        assert_relative_eq!(s.frame(9.0).origin.z, -0.3, epsilon = 1e-12);
        assert!(s.frame(6.0).origin.norm() < 1e-12);
    }

    #[test]
    fn frames_are_right_handed_and_orthonormal() {
        let twist = Twist::Profile(Arc::new(|x: f64| 0.3 * (x / 2.0).sin()));
        let shape = PlankShape::new(DIMS, Bend::SCurve { sagitta: 0.5 }, twist).unwrap();
        for k in 0..=24 {
            let f = shape.frame(0.5 * k as f64);
            let m = nalgebra::Matrix3::from_columns(&[f.tangent, f.width, f.thickness]);
            assert!((m.transpose() * m - nalgebra::Matrix3::identity()).norm() < 1e-12);
            assert_relative_eq!(m.determinant(), 1.0, epsilon = 1e-12);
        }
    }

    /// The twist measured from placed points only: the width is `place(x, 1, 0) − place(x, 0, 0)`,
    /// the tangent a central difference, and the untwisted width is world `+y` (documented).
    fn measured_twist(shape: &PlankShape, x: f64) -> f64 {
        let c = shape.place_point(&Vec3::new(x, 0.0, 0.0));
        let w = shape.place_point(&Vec3::new(x, 1.0, 0.0)) - c;
        let e = 1e-6;
        let t = (shape.place_point(&Vec3::new(x + e, 0.0, 0.0))
            - shape.place_point(&Vec3::new(x - e, 0.0, 0.0)))
        .normalize();
        let n0 = t.cross(&Vec3::y());
        w.dot(&n0).atan2(w.dot(&Vec3::y()))
    }

    #[test]
    fn twist_profile_is_recovered_from_placed_frames() {
        let linear = PlankShape::new(
            DIMS,
            Bend::Arc { sagitta: 1.0 },
            Twist::Linear { total: 0.8 },
        )
        .unwrap();
        let custom = Twist::Profile(Arc::new(|x: f64| 0.5 * (x / 12.0).powi(2) - 0.2));
        let custom = PlankShape::new(DIMS, Bend::SCurve { sagitta: 0.3 }, custom).unwrap();
        for k in 1..24 {
            let x = 0.5 * k as f64;
            assert_relative_eq!(measured_twist(&linear, x), 0.8 * x / 12.0, epsilon = 1e-8);
            let want = 0.5 * (x / 12.0).powi(2) - 0.2;
            assert_relative_eq!(measured_twist(&custom, x), want, epsilon = 1e-8);
        }
    }

    #[test]
    fn straight_untwisted_plank_is_the_identity_shifted() {
        let shape = PlankShape::new(DIMS, Bend::Straight, Twist::None).unwrap();
        let p = shape.place_point(&Vec3::new(2.0, 0.1, -0.02));
        assert!((p - Vec3::new(-4.0, 0.1, -0.02)).norm() < 1e-12);
        assert_eq!(shape.generators(3)[1], Vec3::y());
    }

    #[test]
    fn bad_parameters_are_refused_with_their_name() {
        let bad = |dims, bend, twist| PlankShape::new(dims, bend, twist).unwrap_err().to_string();
        let zero_width = PlankDims { width: 0.0, ..DIMS };
        assert!(bad(zero_width, Bend::Straight, Twist::None).contains("plank width = 0"));
        let nan = PlankDims {
            length: f64::NAN,
            ..DIMS
        };
        assert!(bad(nan, Bend::Straight, Twist::None).contains("plank length = NaN"));
        assert!(bad(DIMS, Bend::Arc { sagitta: 4.0 }, Twist::None).contains("plank sagitta = 4"));
        assert!(bad(DIMS, Bend::SCurve { sagitta: 2.0 }, Twist::None).contains("sagitta"));
        let blow_up = Twist::Profile(Arc::new(|x: f64| 1.0 / (x - 6.0)));
        assert!(bad(DIMS, Bend::Straight, blow_up).contains("plank twist"));
    }

    fn space_curve() -> Curve3 {
        let ctrl = [
            [0.0, 0.0, 0.0],
            [3.0, 1.5, 0.8],
            [6.0, -1.5, 2.4],
            [9.0, 0.8, 0.0],
            [13.0, 0.0, -1.6],
        ];
        Curve3::clamped(3, ctrl.iter().map(|c| Vec3::from(*c)).collect()).unwrap()
    }

    #[test]
    fn a_straight_curve_is_followed_by_arc_length() {
        // Collinear, unevenly spaced control points: the speed varies, the arc length does not.
        let u = Vec3::new(1.0, 2.0, 2.0) / 3.0;
        let ctrl = [0.0, 0.1, 2.5, 3.0].iter().map(|&a| a * u).collect();
        let curve = Curve3::clamped(3, ctrl).unwrap();
        let dims = PlankDims {
            length: 2.0,
            ..DIMS
        };
        let bend = Bend::Curve {
            curve,
            width: Vec3::z(),
        };
        let shape = PlankShape::new(dims, bend, Twist::None).unwrap();
        let w = (Vec3::z() - u.z * u).normalize();
        for k in 0..=20 {
            let x = 0.1 * k as f64;
            // Centred on the 3-long curve: x = 0 sits 0.5 along it.
            let p = shape.place_point(&Vec3::new(x, 0.2, 0.0));
            assert!(
                (p - ((0.5 + x) * u + 0.2 * w)).norm() < 1e-10,
                "at {x}: {p}"
            );
        }
    }

    #[test]
    fn a_planar_curve_keeps_its_width_normal_to_the_plane() {
        let ctrl = [
            [0.0, 0.0, 0.0],
            [4.0, 0.0, 1.5],
            [8.0, 0.0, -1.0],
            [13.0, 0.0, 0.5],
        ];
        let curve = Curve3::clamped(3, ctrl.iter().map(|c| Vec3::from(*c)).collect()).unwrap();
        let bend = Bend::Curve {
            curve,
            width: 2.0 * Vec3::y(),
        };
        let shape = PlankShape::new(DIMS, bend, Twist::None).unwrap();
        assert_relative_eq!(
            polyline_length(&shape.directrix(20_001)),
            12.0,
            max_relative = 1e-8
        );
        for k in 0..=48 {
            let f = shape.frame(0.25 * k as f64);
            assert!((f.width - Vec3::y()).norm() < 1e-12, "{k}: {}", f.width);
            assert!(f.tangent.y.abs() < 1e-15 && f.origin.y.abs() < 1e-15);
        }
    }

    #[test]
    fn a_space_curve_carries_a_rotation_minimising_frame() {
        let bend = Bend::Curve {
            curve: space_curve(),
            width: Vec3::y(),
        };
        let plain = PlankShape::new(DIMS, bend.clone(), Twist::None).unwrap();
        let twisted = PlankShape::new(DIMS, bend, Twist::Linear { total: 0.7 }).unwrap();
        assert_relative_eq!(
            polyline_length(&plain.directrix(20_001)),
            12.0,
            max_relative = 1e-8
        );
        let e = 1e-4;
        for k in 1..24 {
            let x = 0.5 * k as f64 + 0.01;
            let f = plain.frame(x);
            // No turning about the tangent: the width's derivative has no thickness component.
            let dw = (plain.frame(x + e).width - plain.frame(x - e).width) / (2.0 * e);
            assert!(
                dw.dot(&f.thickness).abs() < 1e-5,
                "at {x}: {}",
                dw.dot(&f.thickness)
            );
            // Unit speed and tangent, by central differences.
            let d = (plain.frame(x + e).origin - plain.frame(x - e).origin) / (2.0 * e);
            assert!((d - f.tangent).norm() < 1e-7, "at {x}");
            // The twist turns the rotation-minimising width by φ(x) about the tangent.
            let w = twisted.frame(x).width;
            let phi = w.dot(&f.thickness).atan2(w.dot(&f.width));
            assert_relative_eq!(phi, 0.7 * x / 12.0, epsilon = 1e-12);
        }
    }

    #[test]
    fn bad_curves_are_refused() {
        let err = |bend| {
            PlankShape::new(DIMS, bend, Twist::None)
                .unwrap_err()
                .to_string()
        };
        let short = Curve3::clamped(1, vec![Vec3::zeros(), Vec3::x()]).unwrap();
        let msg = err(Bend::Curve {
            curve: short,
            width: Vec3::y(),
        });
        assert!(
            msg.contains("plank bend curve length = ") && msg.contains("as long as the plank (12)")
        );
        let fine = Bend::Curve {
            curve: space_curve(),
            width: Vec3::y(),
        };
        let start = PlankShape::new(DIMS, fine, Twist::None)
            .unwrap()
            .frame(0.0)
            .tangent;
        let msg = err(Bend::Curve {
            curve: space_curve(),
            width: -3.0 * start,
        });
        assert!(msg.contains("not tangent"), "{msg}");
    }
}
