//! How close a restoration of a synthetic [`Boat`] comes to the boat as built: one assembly run
//! (setup → start → solve, as `ffdkit assemble` does) measured against the truth, for the
//! fidelity study (`examples/fidelity.rs`, docs/fidelity.md) and its acceptance test.
//!
//! Measures of a run, all in input units (metres):
//!
//! ```text
//! ε_reg                  Eq. 13 of the pairs at the start and at the end      [RS-FFD, Eq. 13]
//! ε_reg of the truth     Eq. 13 at the parameters P*_q that carry each scanned piece onto its
//!                        true points (least squares, as a rest cloud is fitted): what the
//!                        deformation model reaches if it finds the boat as built
//! RMS raw                sqrt(mean_i ‖x_i − y_i‖²) over every point, same index, no alignment
//! RMS aligned            the same after the best rigid motion (R, t) of all restored points
//!                        together onto the truth: argmin Σ ‖R x_i + t − y_i‖² (Kabsch)
//! cost                   the solver's objective Σ r² with every overlap weight 1 (solver
//!                        units), at the end and at P*_q                        [RS-FFD, Eq. 22]
//! ```
//!
//! A run starts where its [`Start`] says: as scanned (Exp. 1), flattened (Exp. 2), at the truth,
//! perturbed, or coarse to fine. A start with a lower final cost but a shape no closer to the
//! truth says the solver's local minima are not what limits fidelity.
//!
//! Raw RMS depends on the gauge (which timber is held, and where): a restorer does not know
//! where the boat stood, only its shape, so the aligned RMS is the headline measure and the raw
//! one is kept beside it.

use std::ops::ControlFlow;
use std::path::Path;
use std::sync::Mutex;
use std::time::Instant;

use ffdkit_geom::Vec3;
use ffdkit_rsffd::assembly::problem::{AssemblyProblem, Evaluation};
use ffdkit_rsffd::assembly::report::{Report, Seconds};
use ffdkit_rsffd::assembly::run::Outcome;
use ffdkit_rsffd::assembly::{
    Assembly, MemberCloud, PairSet, Piece, SolveSettings, fit_settings, read_clouds, solve,
};
use ffdkit_rsffd::deform::{DeformedModel, Params};
use ffdkit_rsffd::lm::LeastSquaresProblem;
use ffdkit_rsffd::project::{Parameters, Project};
use nalgebra::Matrix3;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution, Normal};

use crate::SynthError;
use crate::boat::{Boat, BoatOptions};

/// A boat of the fidelity study.
#[derive(Debug, Clone)]
pub struct StudyBoat {
    /// Its short name.
    pub name: &'static str,
    /// What sets it apart, one line.
    pub what: &'static str,
    /// How it is made.
    pub options: BoatOptions,
}

/// The study's boats (docs/fidelity.md): three hulls that differ in shape, size and
/// distortion, small enough (3–4 k points a plank) to run in seconds each.
pub fn study_boats() -> Vec<StudyBoat> {
    let d = BoatOptions::default();
    vec![
        StudyBoat {
            name: "round",
            what: "8 planks, 3 strakes, 16 m, round sections (flare 1.2), rocker 0.03, distortion 1",
            options: BoatOptions {
                planks: 8,
                length: 16.0,
                points_per_plank: 4000,
                seed: 1,
                ..d.clone()
            },
        },
        StudyBoat {
            name: "punt",
            what: "10 planks, 5 strakes, 12 m, flat bottom (flare 0.5), rocker 0.01, twists ×2",
            options: BoatOptions {
                planks: 10,
                length: 12.0,
                points_per_plank: 3000,
                strakes: Some(5),
                flare: 0.5,
                rocker: 0.01,
                twist_scale: 2.0,
                seed: 2,
                ..d.clone()
            },
        },
        StudyBoat {
            name: "deep",
            what: "14 planks, 5 strakes, 24 m, deep sections (flare 1.45), rocker 0.06, \
                   distortion 1.5, bends ×2",
            options: BoatOptions {
                planks: 14,
                length: 24.0,
                points_per_plank: 3000,
                flare: 1.45,
                rocker: 0.06,
                distortion: 1.5,
                bend_scale: 2.0,
                seed: 3,
                ..d.clone()
            },
        },
    ]
}

/// Where a run's solve starts.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Start {
    /// Every piece as scanned (Exp. 1) [RS-FFD, Sect. 5.4].
    Scanned,
    /// Every free piece flattened (Exp. 2) [RS-FFD, Sect. 5.5].
    Flat,
    /// The truth's parameters `P*_q`: where the solver goes from the boat as built.
    Truth,
    /// As scanned, every free control point moved by a seeded `N(0, size² I)` (input units).
    Perturbed {
        /// The seed of the draw.
        seed: u64,
        /// The standard deviation of each coordinate's move, input units.
        size: f64,
    },
    /// Continuation: solved first from the scanned state with directrices of `degree` and
    /// `control_points` control points (all else as the run's parameters), the result carried
    /// onto the run's own surfaces by a least-squares fit of their parameters to the coarse
    /// solution's points (as a `rest` cloud is fitted).
    Coarse {
        /// Directrix degree of the first, coarse solve.
        degree: usize,
        /// Control points of the first, coarse solve (more than `degree`).
        control_points: usize,
    },
}

/// What one run does differently from the written project.
#[derive(Debug, Clone, PartialEq)]
pub struct RunSpec {
    /// The parameters in force (replacing the project's).
    pub parameters: Parameters,
    /// Where the solve starts.
    pub start: Start,
    /// The component held fixed (the gauge), when not the project's own.
    pub gauge: Option<String>,
    /// Most overlap rounds, when not the solver's default.
    pub max_rounds: Option<usize>,
}

impl RunSpec {
    /// Exp. 1 with `parameters`, the project's gauge and the solver's rounds.
    pub fn exp1(parameters: Parameters) -> RunSpec {
        RunSpec {
            parameters,
            start: Start::Scanned,
            gauge: None,
            max_rounds: None,
        }
    }
}

/// The solver's objective `Σ r²` (Eq. 22, overlap weights 1, solver units) in its two parts.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Cost {
    /// `Σ_s Σ_k ‖x̂_a,k − x̂_b,k‖²`: the pairs' part.
    pub alignment: f64,
    /// `ε_cons` above its floor (Eq. 18; 0 without constraints).
    pub constraints: f64,
}

impl Cost {
    /// Both parts together: the objective.
    pub fn total(&self) -> f64 {
        self.alignment + self.constraints
    }
}

/// The measures of one run (module documentation), input units.
#[derive(Debug, Clone, PartialEq)]
pub struct Restoration {
    /// `ε_reg` at the start.
    pub eps_initial: f64,
    /// `ε_reg` at the end.
    pub eps_final: f64,
    /// `ε_reg` of the truth as the deformation model represents it.
    pub eps_truth: f64,
    /// RMS to the truth as scanned, raw.
    pub rms_scanned: f64,
    /// RMS to the truth as restored, raw.
    pub rms: f64,
    /// RMS to the truth as scanned, after the best rigid alignment.
    pub rms_scanned_aligned: f64,
    /// RMS to the truth as restored, after the best rigid alignment.
    pub rms_aligned: f64,
    /// Largest `|length change|` of a timber from its scanned length, percent.
    pub largest_length_change_pct: f64,
    /// Levenberg–Marquardt trial steps.
    pub iterations: usize,
    /// Overlap rounds.
    pub rounds: usize,
    /// Why the run stopped (`converged`, `max_rounds`, …).
    pub stop: &'static str,
    /// Flagged pairs at the end.
    pub overlaps_final: usize,
    /// The objective at the end.
    pub cost: Cost,
    /// The objective at the truth's parameters `P*_q`.
    pub cost_truth: Cost,
    /// The directions the data and constraints leave free at the end, smallest singular value
    /// first ([`ffdkit_rsffd::assembly::determined`]): `σ/σ_max` and the direction in words.
    pub undetermined: Vec<String>,
    /// Wall-clock seconds of setup and solve (with a coarse solve first, both; not the fit of
    /// the truth's parameters).
    pub seconds: f64,
}

impl Restoration {
    /// `1 − rms_aligned / rms_scanned_aligned`: the fraction of the shape error removed.
    pub fn shape_gain(&self) -> f64 {
        1.0 - self.rms_aligned / self.rms_scanned_aligned
    }

    /// `1 − rms / rms_scanned`: the fraction of the raw (gauge-dependent) error removed.
    pub fn raw_gain(&self) -> f64 {
        1.0 - self.rms / self.rms_scanned
    }
}

/// Runs the assembly of the boat written in `dir` (by [`Boat::write`]) as `spec` says and
/// measures it against `boat`'s truth.
///
/// # Errors
/// [`SynthError::Project`] for a project that does not load, set up or solve, or a gauge that
/// names no component.
pub fn restore(boat: &Boat, dir: &Path, spec: &RunSpec) -> Result<Restoration, SynthError> {
    let started = Instant::now();
    let mut project = Project::load(dir.join("project.toml"))?;
    project.parameters = spec.parameters.clone();
    if let Some(name) = &spec.gauge {
        let Some(i) = project.components.iter().position(|c| &c.name == name) else {
            return Err(SynthError::invalid(
                "gauge",
                f64::NAN,
                format!("no component is named {name}"),
            ));
        };
        let g = project.components[i].group;
        for (k, group) in project.groups.iter_mut().enumerate() {
            group.fixed = k == g;
        }
        for c in &mut project.components {
            c.fixed = c.group == g;
        }
    }
    let clouds = read_clouds(&project)?;
    let assembly = Assembly::setup(&project, &clouds)?;
    let parameters = &project.parameters;
    let mut settings = assembly.solve_settings(parameters);
    if let Some(r) = spec.max_rounds {
        settings.max_rounds = r;
    }
    // The truth's parameters are a measure, not part of the run: their fit is not timed.
    let fitting = Instant::now();
    let truth_params = carried_params(&assembly, parameters, |name| {
        boat.planks
            .iter()
            .find(|p| p.name == name)
            .map(|p| p.truth.clone())
    })?;
    let truth_fit = fitting.elapsed();
    let (start, flat_violations) = match spec.start {
        Start::Scanned | Start::Flat => assembly.start(spec.start == Start::Flat, parameters)?,
        Start::Truth => (truth_params.clone(), Vec::new()),
        Start::Perturbed { seed, size } => (perturbed(&assembly, seed, size)?, Vec::new()),
        Start::Coarse {
            degree,
            control_points,
        } => {
            let mut coarse_project = project.clone();
            coarse_project.parameters.degree = degree;
            coarse_project.parameters.control_points = control_points;
            let coarse = Assembly::setup(&coarse_project, &clouds)?;
            let mut coarse_settings = coarse.solve_settings(&coarse_project.parameters);
            coarse_settings.max_rounds = settings.max_rounds;
            let outcome =
                coarse.run(false, &coarse_project.parameters, &coarse_settings, |_| {
                    ControlFlow::Continue(())
                })?;
            let solved = coarse.deformed_members(&outcome.solution.params)?;
            let carried = carried_params(&assembly, parameters, |name| {
                solved
                    .iter()
                    .find(|(n, _)| n == name)
                    .map(|(_, points)| points.clone())
            })?;
            (carried, Vec::new())
        }
    };
    let solution = solve(
        &assembly.pieces,
        &assembly.sets,
        start.clone(),
        &settings,
        |_| ControlFlow::Continue(()),
    )?;
    let seconds = (started.elapsed() - truth_fit).as_secs_f64();
    let outcome = Outcome {
        from_flat: spec.start == Start::Flat,
        start,
        flat_violations,
        solution,
    };
    let report = Report::new(
        &assembly,
        &outcome,
        &project.path,
        parameters,
        Seconds::default(),
    )?;
    let solution = &outcome.solution;
    let eps_truth =
        mean_distance(&assembly.pieces, &assembly.sets, &truth_params)? * assembly.frame.scale;
    let restored = assembly.deformed_members(&solution.params)?;
    let (restored, scanned, truth) = gather(boat, &restored);
    Ok(Restoration {
        eps_initial: report.mean_distance_initial,
        eps_final: report.mean_distance_final,
        eps_truth,
        rms_scanned: rms(&scanned, &truth),
        rms: rms(&restored, &truth),
        rms_scanned_aligned: rms(&align(&scanned, &truth), &truth),
        rms_aligned: rms(&align(&restored, &truth), &truth),
        largest_length_change_pct: report
            .components
            .iter()
            .map(|c| c.length_change_pct.abs())
            .fold(0.0, f64::max),
        iterations: solution.iterations,
        rounds: solution.rounds,
        stop: solution.stop_reason.name(),
        overlaps_final: solution.overlaps_final,
        cost: objective(&assembly, &settings, &solution.params),
        cost_truth: objective(&assembly, &settings, &truth_params),
        undetermined: report
            .determinacy
            .undetermined
            .iter()
            .map(|d| format!("{:.0e}: {}", d.singular_value_ratio, d.description))
            .collect(),
        seconds,
    })
}

/// `Σ r²` of the assembly problem (Eq. 22) at `params` with every overlap weight 1 and the
/// terms of `settings`, in its parts [RS-FFD, Eq. 22].
fn objective(assembly: &Assembly, settings: &SolveSettings, params: &[Params]) -> Cost {
    let stats = Mutex::new(Evaluation::default());
    let mut problem =
        AssemblyProblem::unweighted(&assembly.pieces, &assembly.sets, settings, &stats);
    let x = problem.layout(params);
    let mut r = vec![0.0; problem.num_residuals()];
    problem.residuals(&x, &mut r);
    let total: f64 = r.iter().map(|v| v * v).sum();
    let constraints = stats
        .lock()
        .unwrap_or_else(|e| e.into_inner())
        .constraint_cost;
    Cost {
        alignment: total - constraints,
        constraints,
    }
}

/// The scanned state with every free piece's control points moved by independent
/// `N(0, size² I)` draws (`size` in input units), twists zero.
fn perturbed(assembly: &Assembly, seed: u64, size: f64) -> Result<Vec<Params>, SynthError> {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let normal = Normal::new(0.0, assembly.frame.length_to_solver(size))
        .map_err(|e| SynthError::invalid("perturbation size", size, e.to_string()))?;
    Ok(assembly
        .pieces
        .iter()
        .map(|p| {
            let mut params = p.ruled.rest_params();
            if !p.fixed {
                for q in &mut params.control_points {
                    *q += Vec3::from_fn(|_, _| normal.sample(&mut rng));
                }
            }
            params
        })
        .collect())
}

/// Per piece, the parameters that carry its scanned points onto `target(member)` (input
/// units, same order as its scanned points; solver frame out): the rest-cloud fit of
/// [`Piece::new`] with the target as the rest cloud. With the truth as the target these are
/// `P*_q`.
fn carried_params(
    assembly: &Assembly,
    parameters: &Parameters,
    target: impl Fn(&str) -> Option<Vec<Vec3>>,
) -> Result<Vec<Params>, SynthError> {
    let settings = fit_settings(parameters);
    let solver = |points: &[Vec3]| -> Vec<Vec3> {
        points.iter().map(|p| assembly.frame.to_solver(p)).collect()
    };
    assembly
        .pieces
        .iter()
        .map(|piece| {
            let members = piece
                .members
                .iter()
                .map(|m| {
                    let rest = target(&m.name).ok_or_else(|| {
                        SynthError::invalid(
                            "component",
                            f64::NAN,
                            format!("{} is not a plank of the boat", m.name),
                        )
                    })?;
                    Ok(MemberCloud {
                        name: m.name.clone(),
                        points: piece.points[m.range.clone()].to_vec(),
                        rest: Some(solver(&rest)),
                    })
                })
                .collect::<Result<Vec<_>, SynthError>>()?;
            Ok(Piece::new(&piece.name, members, piece.fixed, &settings)?.rest_params)
        })
        .collect()
}

/// `ε_reg` of Eq. 13 (solver units) of `sets` at `params` [RS-FFD, Eq. 13].
fn mean_distance(pieces: &[Piece], sets: &[PairSet], params: &[Params]) -> Result<f64, SynthError> {
    let models = pieces
        .iter()
        .zip(params)
        .map(|(p, q)| DeformedModel::new(&p.ruled, q))
        .collect::<Result<Vec<_>, _>>()?;
    let per_set: Vec<f64> = sets
        .iter()
        .filter(|s| !s.is_empty())
        .map(|s| {
            let (a, b) = (&models[s.a], &models[s.b]);
            s.ea.iter()
                .zip(&s.eb)
                .map(|(x, y)| (a.point(x) - b.point(y)).norm())
                .sum::<f64>()
                / s.len() as f64
        })
        .collect();
    Ok(per_set.iter().sum::<f64>() / per_set.len().max(1) as f64)
}

/// The restored, scanned and true points of every plank of `restored`, concatenated in the
/// same order.
fn gather(boat: &Boat, restored: &[(String, Vec<Vec3>)]) -> (Vec<Vec3>, Vec<Vec3>, Vec<Vec3>) {
    let (mut r, mut s, mut t) = (Vec::new(), Vec::new(), Vec::new());
    for (name, points) in restored {
        if let Some(plank) = boat.planks.iter().find(|p| &p.name == name) {
            r.extend_from_slice(points);
            s.extend_from_slice(&plank.scanned);
            t.extend_from_slice(&plank.truth);
        }
    }
    (r, s, t)
}

/// Root-mean-square same-index distance.
pub fn rms(a: &[Vec3], b: &[Vec3]) -> f64 {
    let sum: f64 = a.iter().zip(b).map(|(p, q)| (p - q).norm_squared()).sum();
    (sum / a.len().max(1) as f64).sqrt()
}

/// `a` moved by the rigid motion that brings it closest to `b` in the least-squares sense
/// (Kabsch: `H = Σ (a_i − ā)(b_i − b̄)ᵀ = U Σ Vᵀ`, `R = V diag(1, 1, det(V Uᵀ)) Uᵀ`,
/// `t = b̄ − R ā`). Written here because the 3 × 3 SVD is all it takes.
pub fn align(a: &[Vec3], b: &[Vec3]) -> Vec<Vec3> {
    let n = a.len().min(b.len()).max(1) as f64;
    let ca = a.iter().sum::<Vec3>() / n;
    let cb = b.iter().sum::<Vec3>() / n;
    let h: Matrix3<f64> = a
        .iter()
        .zip(b)
        .map(|(p, q)| (p - ca) * (q - cb).transpose())
        .sum();
    let svd = h.svd(true, true);
    let (Some(u), Some(v_t)) = (svd.u, svd.v_t) else {
        return a.to_vec();
    };
    let v = v_t.transpose();
    let d = (v * u.transpose()).determinant().signum();
    let r = v * Matrix3::from_diagonal(&Vec3::new(1.0, 1.0, d)) * u.transpose();
    a.iter().map(|p| r * (p - ca) + cb).collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::{Rotation3, Unit};

    #[test]
    fn alignment_undoes_a_rigid_motion_and_no_more() {
        let b: Vec<Vec3> = (0..50)
            .map(|i| {
                let t = i as f64;
                Vec3::new(t.sin() * 3.0, (0.7 * t).cos(), 0.1 * t)
            })
            .collect();
        let rot = Rotation3::from_axis_angle(&Unit::new_normalize(Vec3::new(1.0, 2.0, -0.5)), 2.4);
        let shift = Vec3::new(10.0, -4.0, 2.0);
        let moved: Vec<Vec3> = b.iter().map(|p| rot * p + shift).collect();
        assert!(rms(&moved, &b) > 1.0);
        assert!(rms(&align(&moved, &b), &b) < 1e-12);
        // A mirror image is not a rigid motion: it cannot be undone.
        let mirrored: Vec<Vec3> = b.iter().map(|p| Vec3::new(-p.x, p.y, p.z)).collect();
        assert!(rms(&align(&mirrored, &b), &b) > 0.1);
        // Aligning never increases the RMS (the identity is one of the motions).
        let bent: Vec<Vec3> = b
            .iter()
            .map(|p| p + Vec3::new(0.0, 0.0, 0.01 * p.x * p.x))
            .collect();
        assert!(rms(&align(&bent, &b), &b) <= rms(&bent, &b) + 1e-15);
    }
}
