//! One deformable piece of an assembly: a component, or a whole group of components that deform
//! and move as one [RS-FFD, Sect. 5.4] ("the components constituting the bottom of the boat were
//! treated as a one-piece object").
//!
//! Setup, once per run:
//! 1. merge the members' scanned clouds (file order) and fit one rest ruled surface to them
//!    [RS-FFD, Sect. 3.1];
//! 2. embed the merged cloud (for the output) [RS-FFD, Eq. 7];
//! 3. measure the constraint rest state [RS-FFD, Eq. 14–17]: the scanned state itself, or, when
//!    every member has a `rest` cloud (same points, same order), the parameters `P_rest` that
//!    carry the embedded scanned points onto the rest points, found by least squares on at most
//!    [`REST_FIT_POINTS`] points:
//!
//! ```text
//! P_rest = argmin_P Σ_i ‖x̂_i(P) − y_i‖²,   rest frames = discrete frames of the model at P_rest
//! ```
//!
//! The surface is fitted to the scanned cloud (not to the rest cloud) so that the solver starts
//! exactly at the scanned state (the rest parameters of the fitted surface reproduce every
//! scanned point), and the rest cloud only sets what the constraints measure change from.

use std::ops::{ControlFlow, Range};

use ffdkit_geom::Vec3;

use crate::RsffdError;
use crate::constraints::TimberConstraints;
use crate::deform::{DeformedModel, Params};
use crate::embed::{Embedding, embed};
use crate::fit::{FitQuality, FitSettings};
use crate::lm::{LeastSquaresProblem, LmOptions, SparseJacobian, minimize};
use crate::ruled::RuledSurface;

/// Fewest points a component (or group) needs for its ruled surface.
pub const MIN_COMPONENT_POINTS: usize = 100;

/// At most this many points (every k-th) enter the rest-state parameter fit.
pub const REST_FIT_POINTS: usize = 2000;

/// One member of a piece: a project component and its points' range in the merged cloud.
#[derive(Debug, Clone, PartialEq)]
pub struct Member {
    /// The component's name (its output file is `components/NAME.ply`).
    pub name: String,
    /// Its points in [`Piece::points`] (and in [`Piece::embedding`]), in its file order.
    pub range: Range<usize>,
}

/// The clouds of one member as read from disk: scanned positions and, optionally, the rest
/// positions (same count, same order).
#[derive(Debug, Clone, PartialEq)]
pub struct MemberCloud {
    /// The component's name.
    pub name: String,
    /// Scanned positions, `n`.
    pub points: Vec<Vec3>,
    /// Rest positions, `n` (checked), when the project gives a `rest` cloud.
    pub rest: Option<Vec<Vec3>>,
}

/// A deformable piece of the assembly (a component or a group): one rest ruled surface, one
/// parameter block (control points and twist angles), one set of constraint rest measures.
#[derive(Debug, Clone)]
pub struct Piece {
    /// The group's name (the component's name for a group of one).
    pub name: String,
    /// The members in file order.
    pub members: Vec<Member>,
    /// Whether the piece stays where it is (the gauge).
    pub fixed: bool,
    /// The rest ruled surface, fitted to the merged scanned cloud.
    pub ruled: RuledSurface,
    /// The merged scanned cloud, `n`.
    pub points: Vec<Vec3>,
    /// The merged cloud embedded in [`Piece::ruled`], `n`.
    pub embedding: Embedding,
    /// The constraint rest measures (scanned state, or the `rest` clouds' state).
    pub constraints: TimberConstraints,
    /// The parameters of the constraint rest state (the surface's rest parameters unless the
    /// members have `rest` clouds).
    pub rest_params: Params,
    /// How well [`Piece::ruled`] fits [`Piece::points`] (lengths in the piece's coordinates).
    pub quality: FitQuality,
}

impl Piece {
    /// Sets up a piece from its members' clouds (module documentation for the steps).
    ///
    /// # Errors
    /// [`RsffdError::ComponentSetup`] naming the piece, wrapping [`RsffdError::TooFewPoints`]
    /// (fewer than [`MIN_COMPONENT_POINTS`] points), [`RsffdError::NonFiniteParameter`] (a
    /// non-finite coordinate), [`RsffdError::RestPointCount`], or an error of the ruled-surface
    /// fit, the rest fit or the constraint rest state. Only some members having a rest cloud is
    /// [`RsffdError::InvalidParameter`].
    pub fn new(
        name: &str,
        members: Vec<MemberCloud>,
        fixed: bool,
        settings: &FitSettings,
    ) -> Result<Piece, RsffdError> {
        Self::build(name, members, fixed, settings).map_err(|source| RsffdError::ComponentSetup {
            component: name.to_string(),
            source: Box::new(source),
        })
    }

    fn build(
        name: &str,
        members: Vec<MemberCloud>,
        fixed: bool,
        settings: &FitSettings,
    ) -> Result<Piece, RsffdError> {
        let mut points = Vec::new();
        let mut rest_points = Vec::new();
        let mut ranges = Vec::with_capacity(members.len());
        let with_rest = members.iter().filter(|m| m.rest.is_some()).count();
        if with_rest != 0 && with_rest != members.len() {
            return Err(RsffdError::invalid(
                "members with a rest cloud",
                with_rest as f64,
                format!("give every member of group \"{name}\" a rest cloud, or none"),
            ));
        }
        for m in members {
            if let Some((index, value)) = m
                .points
                .iter()
                .enumerate()
                .find_map(|(i, p)| p.iter().find(|c| !c.is_finite()).map(|&v| (i, v)))
            {
                return Err(RsffdError::NonFiniteParameter {
                    item: "point",
                    index,
                    value,
                });
            }
            if let Some(rest) = m.rest {
                if rest.len() != m.points.len() {
                    return Err(RsffdError::RestPointCount {
                        component: m.name,
                        got: rest.len(),
                        expected: m.points.len(),
                    });
                }
                rest_points.extend(rest);
            }
            let start = points.len();
            points.extend(m.points);
            ranges.push(Member {
                name: m.name,
                range: start..points.len(),
            });
        }
        if points.len() < MIN_COMPONENT_POINTS {
            return Err(RsffdError::TooFewPoints {
                what: "assembly component",
                got: points.len(),
                need: MIN_COMPONENT_POINTS,
            });
        }
        let ruled = RuledSurface::fit(&points, settings)?;
        let embedding = embed(&ruled, &points);
        let rest_params = if rest_points.is_empty() {
            ruled.rest_params()
        } else {
            fit_params(&ruled, &embedding, &rest_points)?
        };
        let constraints =
            TimberConstraints::new(&DeformedModel::new(&ruled, &rest_params)?.discrete_frames())?;
        let quality = FitQuality::of(&ruled, &points);
        Ok(Piece {
            name: name.to_string(),
            quality,
            members: ranges,
            fixed,
            ruled,
            points,
            embedding,
            constraints,
            rest_params,
        })
    }

    /// Number of directrix control points `n_c` (the parameter block holds `4 n_c` values).
    pub fn num_control_points(&self) -> usize {
        self.ruled.directrix().control_points().len()
    }
}

/// The parameter block of a piece as a flat vector: `n_c` control points `(x, y, z)` then `n_c`
/// twist angles, `4 n_c` values.
pub fn params_to_block(params: &Params) -> Vec<f64> {
    params
        .control_points
        .iter()
        .flat_map(|p| [p.x, p.y, p.z])
        .chain(params.twist.iter().copied())
        .collect()
}

/// The inverse of [`params_to_block`] for `n_c = block.len() / 4`.
pub fn block_to_params(block: &[f64]) -> Params {
    let n_c = block.len() / 4;
    Params {
        control_points: block[..3 * n_c]
            .chunks_exact(3)
            .map(|c| Vec3::new(c[0], c[1], c[2]))
            .collect(),
        twist: block[3 * n_c..].to_vec(),
    }
}

/// `Σ_i ‖x̂_i(P) − y_i‖²` over a subset of embedded points: the rest-state fit.
struct RestFit<'a> {
    ruled: &'a RuledSurface,
    embedding: &'a Embedding,
    targets: &'a [Vec3],
    sample: Vec<usize>,
}

impl RestFit<'_> {
    fn eval(&self, x: &[f64], r: &mut [f64]) {
        match DeformedModel::new(self.ruled, &block_to_params(x)) {
            Ok(model) => {
                for (k, &i) in self.sample.iter().enumerate() {
                    let d = model.point(&self.embedding.points()[i]) - self.targets[i];
                    r[3 * k..3 * k + 3].copy_from_slice(d.as_slice());
                }
            }
            Err(_) => r.fill(f64::NAN),
        }
    }
}

impl LeastSquaresProblem for RestFit<'_> {
    fn num_params(&self) -> usize {
        4 * self.ruled.directrix().control_points().len()
    }
    fn num_residuals(&self) -> usize {
        3 * self.sample.len()
    }
    fn residuals(&mut self, x: &[f64], r: &mut [f64]) {
        self.eval(x, r);
    }
    fn jacobian(&mut self, x: &[f64], jac: &mut SparseJacobian) {
        let dense = crate::lm::central_difference_jacobian(self, x, 1e-6);
        *jac = SparseJacobian::from_dense(&dense);
    }
}

/// The parameters whose deformation of `embedding` best matches `targets` (same order) in least
/// squares, from the rest parameters (module documentation).
fn fit_params(
    ruled: &RuledSurface,
    embedding: &Embedding,
    targets: &[Vec3],
) -> Result<Params, RsffdError> {
    let step = targets.len().div_ceil(REST_FIT_POINTS).max(1);
    let mut problem = RestFit {
        ruled,
        embedding,
        targets,
        sample: (0..targets.len()).step_by(step).collect(),
    };
    let x0 = params_to_block(&ruled.rest_params());
    let options = LmOptions {
        max_iterations: 200,
        ..LmOptions::default()
    };
    let report = minimize(&mut problem, &x0, &options, |_| ControlFlow::Continue(()))?;
    Ok(block_to_params(&report.x))
}

/// Test pieces shared by the assembly modules' tests.
#[cfg(test)]
pub(crate) mod fixtures {
    use super::{MemberCloud, Piece};
    use crate::fit::FitSettings;
    use ffdkit_geom::Vec3;
    use ffdkit_synth::{PlankDims, SampleOptions, sample_arc_plank};

    /// A plank `length` m long, 0.4 m wide and 0.04 m thick, bent by `sagitta`, sampled at
    /// `density` points/m² with `seed`, shifted sideways (+y) by `dy`, as a one-member piece.
    pub(crate) fn side_plank(
        name: &str,
        length: f64,
        sagitta: f64,
        density: f64,
        seed: u64,
        dy: f64,
        fixed: bool,
    ) -> Piece {
        let dims = PlankDims {
            length,
            width: 0.4,
            thickness: 0.04,
        };
        let opts = SampleOptions {
            density,
            seed,
            ..SampleOptions::default()
        };
        let points = sample_arc_plank(dims, sagitta, 0.0, &opts)
            .unwrap()
            .points
            .iter()
            .map(|p| p + Vec3::new(0.0, dy, 0.0))
            .collect();
        let member = MemberCloud {
            name: name.into(),
            points,
            rest: None,
        };
        Piece::new(name, vec![member], fixed, &FitSettings::default()).unwrap()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use ffdkit_synth::{Bend, PlankDims, PlankShape, SampleOptions, Twist, sample_plank};

    fn plank(bend: Bend, twist: Twist) -> Vec<Vec3> {
        let dims = PlankDims {
            length: 4.0,
            width: 0.4,
            thickness: 0.05,
        };
        let shape = PlankShape::new(dims, bend, twist).unwrap();
        sample_plank(
            shape,
            &SampleOptions {
                density: 1500.0,
                ..SampleOptions::default()
            },
        )
        .unwrap()
        .points
    }

    #[test]
    fn block_round_trip() {
        let p = Params {
            control_points: vec![Vec3::new(1.0, 2.0, 3.0), Vec3::new(4.0, 5.0, 6.0)],
            twist: vec![0.1, -0.2],
        };
        assert_eq!(block_to_params(&params_to_block(&p)), p);
    }

    #[test]
    fn rest_cloud_sets_the_constraint_reference() {
        // Scanned: a bent plank; rest: the same points, straight. The rest parameters must carry
        // the scanned points close onto the rest points, and the scanned state must then violate
        // the bending constraint relative to that rest state (a 0.3 m arc over 4 m turns the
        // tangent by ~0.6 rad in total, but slowly), while the rest state itself costs nothing
        // beyond the sigmoid floor.
        let scanned = plank(Bend::Arc { sagitta: 0.3 }, Twist::None);
        let rest = plank(Bend::Straight, Twist::None);
        let settings = FitSettings::default();
        let piece = Piece::new(
            "p",
            vec![MemberCloud {
                name: "p".into(),
                points: scanned.clone(),
                rest: Some(rest.clone()),
            }],
            false,
            &settings,
        )
        .unwrap();
        let model = DeformedModel::new(&piece.ruled, &piece.rest_params).unwrap();
        let moved = model.deform(&piece.embedding);
        let rms_to_rest = |points: &[Vec3]| {
            (points
                .iter()
                .zip(&rest)
                .map(|(a, b)| (a - b).norm_squared())
                .sum::<f64>()
                / rest.len() as f64)
                .sqrt()
        };
        let (rms, before) = (rms_to_rest(&moved), rms_to_rest(&scanned));
        assert!(rms < 0.1 * before, "rest fit rms {rms} vs {before}");
        let scanned_frames = DeformedModel::new(&piece.ruled, &piece.ruled.rest_params())
            .unwrap()
            .discrete_frames();
        let dev = piece
            .constraints
            .deviations(&scanned_frames, crate::constraints::UniformForm::Relative);
        assert!(dev.total < 0.01, "both planks are 4 m long: {}", dev.total);
        let max_bend = dev.bending.iter().flatten().fold(0.0_f64, |m, v| m.max(*v));
        assert!(
            max_bend > 1e-3,
            "the bent state must differ from the straight rest: {max_bend}"
        );
    }

    #[test]
    fn bad_members_are_named() {
        let settings = FitSettings::default();
        let few = vec![MemberCloud {
            name: "tiny".into(),
            points: vec![Vec3::zeros(); 10],
            rest: None,
        }];
        let err = Piece::new("tiny", few, false, &settings).unwrap_err();
        assert!(err.to_string().contains("\"tiny\"") && err.to_string().contains("10 points"));
        let mismatch = vec![MemberCloud {
            name: "m".into(),
            points: plank(Bend::Straight, Twist::None),
            rest: Some(vec![Vec3::zeros(); 5]),
        }];
        let err = Piece::new("m", mismatch, false, &settings).unwrap_err();
        assert!(matches!(
            err,
            RsffdError::ComponentSetup { ref source, .. }
                if matches!(**source, RsffdError::RestPointCount { got: 5, .. })
        ));
    }
}
