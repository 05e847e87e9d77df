//! The JSON form of a ruled surface (`ffdkit fit --out RULED.json`) and of deformation targets.
//!
//! A target (`ffdkit deform --target TARGET.json`, [`TargetFile`]) has the same shape as the ruled
//! surface with new `control_points` and `twist` (radians); a copy of the ruled surface is the
//! identity. Every field of a target but one of `control_points` and `twist` may be left out: the
//! missing ones come from the rest surface (`{"twist": [0, 0.2, 0.2, 0]}` twists a rest timber);
//! `degree` and `knots`, when given, must be the rest surface's.
//!
//! ```text
//! { "degree": 3, "knots": [0,0,0,0,1,1,1,1], "control_points": [[x,y,z], …] (n×3),
//!   "twist": [0,0,0,0] (n), "generator": [x,y,z], "discrete_points": 100, "length": ξ̃,
//!   "anisotropy": [1,5,10], "twist_weights": "normalised" | "paper", "roll_damping": 1e-4,
//!   "skeleton_method": "l1" | "slices" | null, "skeleton": [[x,y,z], …] }
//! ```

use ffdkit_geom::Vec3;
use ffdkit_spline::{Curve3, KnotVector};
use serde::{Deserialize, Serialize};

use crate::deform::Params;
use crate::error::RsffdError;
use crate::ruled::{RuledOptions, RuledSurface, SkeletonMethod};
use crate::twist::TwistWeights;

/// The serialised ruled surface (field meanings in the module documentation). `length` is
/// informational: loading recomputes it from the control points.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct RuledSurfaceFile {
    /// Directrix degree `p`.
    pub degree: usize,
    /// Directrix knot vector (`n + p + 1` values).
    pub knots: Vec<f64>,
    /// Directrix control points, `n × 3`.
    pub control_points: Vec<[f64; 3]>,
    /// Twist angle per control point, radians (zeros for a rest surface).
    pub twist: Vec<f64>,
    /// Unit generator direction `v` (world space).
    pub generator: [f64; 3],
    /// Number of discrete points `n_d`.
    pub discrete_points: usize,
    /// Directrix length over the discrete points (Eq. 14), input units.
    pub length: f64,
    /// Anisotropy `(r1, r2, r3)` of Eq. 11.
    #[serde(default = "default_anisotropy")]
    pub anisotropy: [f64; 3],
    /// Twist weighting of Eq. 8.
    #[serde(default)]
    pub twist_weights: TwistWeights,
    /// Roll damping of the carried generator ([`crate::carry`]).
    #[serde(default = "default_roll_damping")]
    pub roll_damping: f64,
    /// The skeleton method used by the fit.
    #[serde(default)]
    pub skeleton_method: Option<SkeletonMethod>,
    /// The skeleton points the directrix was fitted to.
    #[serde(default)]
    pub skeleton: Vec<[f64; 3]>,
}

/// The keys of a RULED.json file (`quality` is what `ffdkit fit` adds): a target may hold them,
/// and only them.
pub const RULED_KEYS: [&str; 13] = [
    "degree",
    "knots",
    "control_points",
    "twist",
    "generator",
    "discrete_points",
    "length",
    "anisotropy",
    "twist_weights",
    "roll_damping",
    "skeleton_method",
    "skeleton",
    "quality",
];

/// A deformation target: new `control_points` and/or `twist` for a rest surface, the rest taken
/// from it (module documentation). The other keys of a full RULED.json copy are ignored; any key
/// outside [`RULED_KEYS`] (a typo such as `control_point`) is refused.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct TargetFile {
    /// Must equal the rest directrix degree when given.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub degree: Option<usize>,
    /// Must equal the rest directrix knots when given.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub knots: Option<Vec<f64>>,
    /// New control points `q_i`, `n × 3` (the rest ones when absent).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub control_points: Option<Vec<[f64; 3]>>,
    /// Twist angle per control point, radians (zeros when absent).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub twist: Option<Vec<f64>>,
    /// Every other key, checked against [`RULED_KEYS`] and otherwise unused.
    #[serde(flatten, skip_serializing)]
    pub other: std::collections::BTreeMap<String, serde_json::Value>,
}

impl From<RuledSurfaceFile> for TargetFile {
    fn from(f: RuledSurfaceFile) -> TargetFile {
        TargetFile {
            degree: Some(f.degree),
            knots: Some(f.knots),
            control_points: Some(f.control_points),
            twist: Some(f.twist),
            other: Default::default(),
        }
    }
}

fn default_anisotropy() -> [f64; 3] {
    RuledOptions::default().anisotropy
}

fn default_roll_damping() -> f64 {
    RuledOptions::default().roll_damping
}

fn finite_points(item: &'static str, points: &[[f64; 3]]) -> Result<Vec<Vec3>, RsffdError> {
    points
        .iter()
        .enumerate()
        .map(|(i, p)| match p.iter().find(|c| !c.is_finite()) {
            Some(&value) => Err(RsffdError::NonFiniteParameter {
                item,
                index: i,
                value,
            }),
            None => Ok(Vec3::from(*p)),
        })
        .collect()
}

impl TryFrom<RuledSurfaceFile> for RuledSurface {
    type Error = RsffdError;

    fn try_from(f: RuledSurfaceFile) -> Result<RuledSurface, RsffdError> {
        // The same ranges as the fit's options and the project's keys, checked before any
        // work (a file's `discrete_points = 429496729620` meant 4·10¹¹ frames to check).
        crate::ranges::DEGREE.check(f.degree)?;
        crate::ranges::CONTROL_POINTS.check(f.control_points.len())?;
        crate::ranges::DISCRETE_POINTS.check(f.discrete_points)?;
        let ctrl = finite_points("control_points", &f.control_points)?;
        if f.twist.len() != ctrl.len() {
            return Err(RsffdError::ParameterCount {
                item: "twist",
                got: f.twist.len(),
                expected: ctrl.len(),
            });
        }
        if let Some((index, &value)) = f.twist.iter().enumerate().find(|(_, a)| **a != 0.0) {
            return Err(RsffdError::invalid(
                "twist of a rest ruled surface",
                value,
                format!(
                    "twist[{index}] must be 0 in a rest surface (RULED.json); put twists in the target"
                ),
            ));
        }
        let directrix = Curve3::new(KnotVector::new(f.degree, f.knots)?, ctrl)?;
        let options = RuledOptions {
            anisotropy: f.anisotropy,
            twist_weights: f.twist_weights,
            roll_damping: f.roll_damping,
        };
        let ruled = RuledSurface::new(
            directrix,
            Vec3::from(f.generator),
            f.discrete_points,
            options,
        )?;
        Ok(match f.skeleton_method {
            Some(method) => ruled.with_skeleton(method, finite_points("skeleton", &f.skeleton)?),
            None => ruled,
        })
    }
}

impl From<RuledSurface> for RuledSurfaceFile {
    fn from(r: RuledSurface) -> RuledSurfaceFile {
        r.to_file(&r.rest_params())
    }
}

impl RuledSurface {
    /// The JSON form of this surface with `params` (control points, twist) in place of the rest
    /// ones: the file [`RuledSurface::params_from_file`] reads back. `params` must have one entry
    /// per control point.
    pub fn to_file(&self, params: &Params) -> RuledSurfaceFile {
        let c = self.directrix();
        let options = self.options();
        RuledSurfaceFile {
            degree: c.degree(),
            knots: c.knots().knots().to_vec(),
            control_points: params
                .control_points
                .iter()
                .map(|p| [p.x, p.y, p.z])
                .collect(),
            twist: params.twist.clone(),
            generator: self.generator().into(),
            discrete_points: self.discrete_points(),
            length: self.length(),
            anisotropy: options.anisotropy,
            twist_weights: options.twist_weights,
            roll_damping: options.roll_damping,
            skeleton_method: self.skeleton_method(),
            skeleton: self.skeleton().iter().map(|p| [p.x, p.y, p.z]).collect(),
        }
    }

    /// The deformation parameters of a full target file for this surface (see
    /// [`RuledSurface::params_from_target`]).
    ///
    /// # Errors
    /// Those of [`RuledSurface::params_from_target`].
    pub fn params_from_file(&self, target: &RuledSurfaceFile) -> Result<Params, RsffdError> {
        self.params_from_target(&TargetFile::from(target.clone()))
    }

    /// The deformation parameters of a target for this surface, its missing fields taken from the
    /// rest, validated by [`Params::validate`].
    ///
    /// # Errors
    /// [`RsffdError::OutOfRange`] for a key that is not one of [`RULED_KEYS`];
    /// [`RsffdError::InvalidParameter`] when the target has neither `control_points` nor `twist`,
    /// or its degree or knots differ from this surface's, and every error of [`Params::validate`]
    /// (a count that is not this surface's number of control points, non-finite values, twists
    /// outside `[−π, π]`).
    pub fn params_from_target(&self, target: &TargetFile) -> Result<Params, RsffdError> {
        let c = self.directrix();
        if let Some(key) = target
            .other
            .keys()
            .find(|k| !RULED_KEYS.contains(&k.as_str()))
        {
            return Err(RsffdError::OutOfRange(crate::ranges::OutOfRange {
                key: "target key",
                value: format!("\"{key}\""),
                expected:
                    "\"control_points\" and/or \"twist\" (the other keys of RULED.json are ignored)"
                        .into(),
            }));
        }
        if target.control_points.is_none() && target.twist.is_none() {
            return Err(RsffdError::invalid(
                "target fields",
                0.0,
                "a target needs \"control_points\" (n × 3) and/or \"twist\" (n radians)",
            ));
        }
        if let Some(degree) = target.degree
            && degree != c.degree()
        {
            return Err(RsffdError::invalid(
                "target degree",
                degree as f64,
                format!(
                    "the ruled surface has degree {}; leave it out or start the target from a copy of RULED.json",
                    c.degree()
                ),
            ));
        }
        if let Some(knots) = &target.knots
            && knots.as_slice() != c.knots().knots()
        {
            return Err(RsffdError::invalid(
                "target knots",
                knots.len() as f64,
                "the target's knots must equal the ruled surface's; leave them out or start from a copy of RULED.json",
            ));
        }
        let rest = self.rest_params();
        let params = Params {
            control_points: match &target.control_points {
                Some(points) => finite_points("control_points", points)?,
                None => rest.control_points,
            },
            twist: target.twist.clone().unwrap_or(rest.twist),
        };
        params.validate(self)?;
        Ok(params)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn ruled() -> RuledSurface {
        let c = Curve3::clamped(
            3,
            vec![
                Vec3::new(0.0, 0.0, 0.0),
                Vec3::new(1.0, 0.3, 0.0),
                Vec3::new(2.0, 0.3, 0.1),
                Vec3::new(3.0, 0.0, 0.0),
            ],
        )
        .unwrap();
        RuledSurface::new(c, Vec3::new(0.0, 0.2, 1.0), 50, RuledOptions::default())
            .unwrap()
            .with_skeleton(SkeletonMethod::Slices, vec![Vec3::new(0.5, 0.1, 0.0)])
    }

    #[test]
    fn json_round_trip_is_exact() {
        let r = ruled();
        let json = serde_json::to_string(&r).unwrap();
        let back: RuledSurface = serde_json::from_str(&json).unwrap();
        assert_eq!(back, r);
        let file: RuledSurfaceFile = serde_json::from_str(&json).unwrap();
        assert_eq!(file.twist, vec![0.0; 4]);
        assert_eq!(file.knots, vec![0.0, 0.0, 0.0, 0.0, 1.0, 1.0, 1.0, 1.0]);
        assert_eq!(r.params_from_file(&file).unwrap(), r.rest_params());
    }

    #[test]
    fn bad_targets_name_the_item() {
        let r = ruled();
        let good = RuledSurfaceFile::from(r.clone());
        let mut t = good.clone();
        t.control_points.pop();
        assert!(matches!(
            r.params_from_file(&t),
            Err(RsffdError::ParameterCount {
                item: "control_points",
                got: 3,
                expected: 4
            })
        ));
        let mut t = good.clone();
        t.control_points[2][1] = f64::NAN;
        assert!(matches!(
            r.params_from_file(&t),
            Err(RsffdError::NonFiniteParameter {
                item: "control_points",
                index: 2,
                ..
            })
        ));
        let mut t = good.clone();
        t.twist[1] = 3.5;
        assert!(matches!(
            r.params_from_file(&t),
            Err(RsffdError::TwistOutOfRange { index: 1, .. })
        ));
        let mut t = good.clone();
        t.twist[3] = f64::NAN;
        assert!(matches!(
            r.params_from_file(&t),
            Err(RsffdError::NonFiniteParameter {
                item: "twist",
                index: 3,
                ..
            })
        ));
        // A twisted surface is not a rest surface.
        let mut t = good;
        t.twist[0] = 0.1;
        assert!(RuledSurface::try_from(t).is_err());
    }

    #[test]
    fn a_minimal_target_takes_the_rest_from_the_surface() {
        let r = ruled();
        let full = RuledSurfaceFile::from(r.clone());
        let twist: TargetFile = serde_json::from_str(r#"{"twist": [0, 0.2, -0.1, 0]}"#).unwrap();
        let p = r.params_from_target(&twist).unwrap();
        assert_eq!(p.control_points, r.rest_params().control_points);
        assert_eq!(p.twist, vec![0.0, 0.2, -0.1, 0.0]);
        // Only control points: the same parameters as the full file with those points.
        let text = r#"{"control_points": [[0,0,0],[1,0.5,0],[2,0.3,0.1],[3,0,0]]}"#;
        let moved: TargetFile = serde_json::from_str(text).unwrap();
        let mut f = full.clone();
        f.control_points[1] = [1.0, 0.5, 0.0];
        assert_eq!(
            r.params_from_target(&moved).unwrap(),
            r.params_from_file(&f).unwrap()
        );
        // A full copy read as a target is the identity.
        let copy: TargetFile =
            serde_json::from_str(&serde_json::to_string(&full).unwrap()).unwrap();
        assert_eq!(r.params_from_target(&copy).unwrap(), r.rest_params());
    }

    #[test]
    fn a_minimal_target_with_wrong_counts_or_nothing_is_refused() {
        let r = ruled();
        let short: TargetFile = serde_json::from_str(r#"{"twist": [0, 0.2]}"#).unwrap();
        assert_eq!(
            r.params_from_target(&short).unwrap_err().to_string(),
            "twist: 2 values given, the ruled surface has 4 control points"
        );
        let typo: TargetFile =
            serde_json::from_str(r#"{"twist": [0, 0, 0, 0], "control_point": []}"#).unwrap();
        assert!(
            r.params_from_target(&typo)
                .unwrap_err()
                .to_string()
                .contains("target key = \"control_point\" is out of range"),
        );
        let empty: TargetFile = serde_json::from_str("{}").unwrap();
        assert!(matches!(
            r.params_from_target(&empty),
            Err(RsffdError::InvalidParameter {
                name: "target fields",
                ..
            })
        ));
        let wrong: TargetFile =
            serde_json::from_str(r#"{"degree": 2, "twist": [0, 0, 0, 0]}"#).unwrap();
        assert!(matches!(
            r.params_from_target(&wrong),
            Err(RsffdError::InvalidParameter {
                name: "target degree",
                ..
            })
        ));
    }
}
