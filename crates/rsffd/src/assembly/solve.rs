//! Solving the assembly: Levenberg–Marquardt rounds with overlap flags re-detected between them
//! [RS-FFD, Sect. 4.1–4.4, Eq. 12, 22].
//!
//! ```text
//! flags₀ = detect(start)
//! round r: minimise Σ r² with weights w_sk = p if flags_r[s][k] else 1
//!          (from the last round's state and damping: a warm start)
//!          flags_{r+1} = detect(result)
//! the rounds end when flags_{r+1} equals the flags of this or any earlier round (a cycle),
//! when ε_reg changed by at most `round_tol` (relative) over the round, when the iterations run
//! out, when the callback stops, or after `max_rounds` rounds
//! ```
//!
//! Iterations count trial steps over all rounds together; the history has one row per trial
//! step (and one for the start) with the measures of the best state so far.
//!
//! The run's [`AssemblyStop`] says what happened, and says `converged` only when it did: the
//! last round's Levenberg–Marquardt met a convergence test, the rounds ended on their own
//! (flags repeated or ε_reg settled). A run that hits the round cap is `max_rounds`; one in which
//! no trial step was ever accepted and the step test stopped it (the damping grew until the
//! steps vanished) is `stalled`, as is one whose damped system could not be solved.

use std::ops::ControlFlow;
use std::sync::Mutex;
use std::time::{Duration, Instant};

use super::component::Piece;
use super::overlap::{OverlapScene, detect, partner_points};
use super::problem::{
    AlignmentScale, AssemblyProblem, CallTimes, Evaluation, JacobianMode, PairSet,
};
use crate::RsffdError;
use crate::constraints::ConstraintParams;
use crate::deform::Params;
use crate::lm::{ConvergenceTest, LmOptions, LmReport, ParamSubset, StopReason, minimize};

/// What [`solve`] does.
#[derive(Debug, Clone, PartialEq)]
pub struct SolveSettings {
    /// Most Levenberg–Marquardt trial steps over all rounds (Table 1: 10 000).
    pub max_iterations: usize,
    /// The constraint terms, or `None` to leave them out (`--no-constraints`).
    pub constraints: Option<ConstraintParams>,
    /// Whether twist angles vary (`--no-twist` holds them at their start values).
    pub twist: bool,
    /// The overlap radius `λ` (input units), or `None` to skip overlap detection
    /// (`--no-overlap`).
    pub overlap_radius: Option<f64>,
    /// The penalty `p > 1` of Eq. 12 on flagged pairs.
    pub penalty: f64,
    /// Most overlap rounds.
    pub max_rounds: usize,
    /// The Levenberg–Marquardt `ftol` of every round ([`LmOptions::ftol`]).
    pub ftol: f64,
    /// Scaling of the alignment residuals.
    pub alignment: AlignmentScale,
    /// The rounds end when `ε_reg` changes by at most this fraction over a round
    /// ([`ROUND_TOL`]).
    pub round_tol: f64,
    /// The input length of one solver length unit: the history, the progress and the
    /// solution's [`Evaluation`]s quote `ε_reg` multiplied by it, in input units (1 when the
    /// pieces are in input coordinates; [`super::SolverFrame::scale`]).
    pub report_unit: f64,
    /// How the Jacobian is formed (`--jacobian fd` checks the analytic one).
    pub jacobian: JacobianMode,
}

/// Default [`SolveSettings::round_tol`]: the rounds end once a round changes `ε_reg` by at most
/// 0.1 %. Re-detected flags keep switching a few pairs on and off near a seam (the count
/// wandered between 43 and 50 over 14 rounds on the synthetic boat) while `ε_reg` no longer
/// moves; more rounds then only spend iterations.
pub const ROUND_TOL: f64 = 1e-3;

/// Why the overlap rounds ended.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum RoundsEnd {
    /// The flags detected after a round were those of that or an earlier round.
    FlagsRepeated,
    /// `ε_reg` changed by at most [`SolveSettings::round_tol`] over the last round.
    Settled,
}

/// Why [`solve`] stopped (module documentation).
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "snake_case", tag = "reason")]
pub enum AssemblyStop {
    /// The last round met `test` and the rounds ended by `rounds`.
    Converged {
        /// The Levenberg–Marquardt test of the last round.
        test: ConvergenceTest,
        /// Why the rounds ended.
        rounds: RoundsEnd,
    },
    /// [`SolveSettings::max_iterations`] trial steps were taken.
    MaxIterations,
    /// [`SolveSettings::max_rounds`] rounds ran and the flags still changed.
    MaxRounds,
    /// No trial step lowered the cost, or the damped system could not be solved.
    Stalled,
    /// The callback stopped the run (Ctrl-C).
    Interrupted,
}

impl AssemblyStop {
    /// Whether the run converged.
    pub fn converged(&self) -> bool {
        matches!(self, AssemblyStop::Converged { .. })
    }

    /// The reason's name: `converged`, `max_iterations`, `max_rounds`, `stalled`,
    /// `interrupted`.
    pub fn name(&self) -> &'static str {
        match self {
            AssemblyStop::Converged { .. } => "converged",
            AssemblyStop::MaxIterations => "max_iterations",
            AssemblyStop::MaxRounds => "max_rounds",
            AssemblyStop::Stalled => "stalled",
            AssemblyStop::Interrupted => "interrupted",
        }
    }
}

impl std::fmt::Display for AssemblyStop {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            AssemblyStop::Converged { test, rounds } => {
                let test = serde_json::to_value(test).unwrap_or_default();
                let rounds = serde_json::to_value(rounds).unwrap_or_default();
                write!(
                    f,
                    "converged ({}, rounds {})",
                    test.as_str().unwrap_or("?"),
                    rounds.as_str().unwrap_or("?").replace('_', " ")
                )
            }
            other => f.write_str(&other.name().replace('_', " ")),
        }
    }
}

/// One row of the run's history.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct HistoryRow {
    /// Trial steps so far (0 = the start).
    pub iteration: usize,
    /// `ε_reg` (Eq. 13, no penalty) of the best state so far, input units.
    pub mean_distance: f64,
    /// `ε_cons` (Eq. 18) of the best state so far.
    pub constraint_cost: f64,
    /// Flagged pairs in force during this iteration.
    pub overlaps: usize,
}

/// Where the time of a [`solve`] went (wall clock).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct SolveTimings {
    /// Overlap detection, every round: deforming the thinned clouds, their kd-trees and the
    /// per-pair tests ([`super::overlap`]).
    pub overlap: Duration,
    /// Residual and Jacobian evaluations, over all rounds.
    pub calls: CallTimes,
    /// The whole solve. What neither the overlaps nor the calls took is the Levenberg–Marquardt
    /// step itself (normal equations, Cholesky factorisations, the damping search).
    pub total: Duration,
}

impl SolveTimings {
    /// The Levenberg–Marquardt step's time: the total less overlaps, residuals and Jacobians.
    pub fn step(&self) -> Duration {
        self.total
            .saturating_sub(self.overlap + self.calls.residuals + self.calls.jacobian)
    }
}

/// The outcome of [`solve`]: the best state found and how it was reached.
#[derive(Debug, Clone)]
pub struct Solution {
    /// Final parameters, one per piece.
    pub params: Vec<Params>,
    /// One row per trial step, plus the start.
    pub history: Vec<HistoryRow>,
    /// Trial steps over all rounds.
    pub iterations: usize,
    /// Overlap rounds run.
    pub rounds: usize,
    /// Why the run stopped.
    pub stop_reason: AssemblyStop,
    /// Measures at the start.
    pub initial: Evaluation,
    /// Measures at the end.
    pub last: Evaluation,
    /// Flagged pairs at the start.
    pub overlaps_initial: usize,
    /// Flagged pairs at the end (detected on the final state).
    pub overlaps_final: usize,
    /// Where the time went.
    pub timings: SolveTimings,
}

/// What the progress callback sees after each trial step.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Progress {
    /// Overlap round (0-based).
    pub round: usize,
    /// The history row of this step.
    pub row: HistoryRow,
}

/// The overlap flags at `params` (all `false` without overlap detection).
fn flags(
    pieces: &[Piece],
    sets: &[PairSet],
    params: &[Params],
    radius: Option<f64>,
    time: &mut Duration,
) -> Result<Vec<Vec<bool>>, RsffdError> {
    let start = Instant::now();
    let flags = match radius {
        None => Ok(sets.iter().map(|s| vec![false; s.len()]).collect()),
        Some(lambda) => {
            let scene = OverlapScene::new(pieces, params)?;
            Ok(detect(
                &scene,
                sets,
                &partner_points(pieces, sets, params),
                lambda,
            ))
        }
    };
    *time += start.elapsed();
    flags
}

fn count(flags: &[Vec<bool>]) -> usize {
    flags.iter().flatten().filter(|f| **f).count()
}

/// Assembles `pieces` by moving their parameters from `start` (one per piece) to bring the
/// pairs of `sets` together (module documentation). `callback` runs after every trial step;
/// `ControlFlow::Break` stops with [`AssemblyStop::Interrupted`] and the best state so far.
///
/// # Errors
/// [`RsffdError::NonFiniteStart`] when the residuals at `start` are not finite, and the errors
/// of [`crate::deform::DeformedModel::new`] for invalid start parameters.
///
/// # Panics
/// If `start` does not have one entry per piece (a bug in the caller).
pub fn solve(
    pieces: &[Piece],
    sets: &[PairSet],
    start: Vec<Params>,
    settings: &SolveSettings,
    mut callback: impl FnMut(&Progress) -> ControlFlow<()>,
) -> Result<Solution, RsffdError> {
    assert_eq!(start.len(), pieces.len(), "one start state per piece");
    if pieces.iter().all(|p| p.fixed) {
        return Err(RsffdError::invalid(
            "free components",
            0.0,
            "every component is fixed; leave at least one component or group free",
        ));
    }
    let started = Instant::now();
    let mut timings = SolveTimings::default();
    let stats = Mutex::new(Evaluation::default());
    let mut params = start;
    let mut current = flags(
        pieces,
        sets,
        &params,
        settings.overlap_radius,
        &mut timings.overlap,
    )?;
    let mut seen: Vec<Vec<Vec<bool>>> = Vec::new();
    let overlaps_initial = count(&current);
    let mut history = Vec::new();
    let mut iterations = 0;
    let mut rounds = 0;
    let mut accepted_steps = 0;
    let mut damping = LmOptions::default().initial_damping;
    let unit = settings.report_unit;
    let stop_reason = loop {
        let weights = current
            .iter()
            .map(|f| {
                f.iter()
                    .map(|&o| if o { settings.penalty } else { 1.0 })
                    .collect()
            })
            .collect();
        let mut problem = AssemblyProblem::new(
            pieces,
            sets,
            weights,
            settings.constraints,
            settings.alignment,
            settings.twist,
            &stats,
        )
        .with_jacobian(settings.jacobian);
        let full = problem.layout(&params);
        let free = problem.free_parameters();
        let options = LmOptions {
            max_iterations: settings.max_iterations - iterations,
            ftol: settings.ftol,
            initial_damping: damping,
            ..LmOptions::default()
        };
        let overlaps = count(&current);
        let mut best = Evaluation::default();
        let mut round_start = f64::NAN;
        let mut interrupted = false;
        let (round, offset) = (rounds, iterations);
        let report = {
            let mut sub = ParamSubset::new(&mut problem, full, free);
            let x0 = sub.initial();
            let report = minimize(&mut sub, &x0, &options, |info| {
                if info.iteration == 0 || info.accepted {
                    best = *stats.lock().unwrap_or_else(|e| e.into_inner());
                }
                if info.iteration == 0 {
                    round_start = best.mean_distance;
                } else {
                    damping = info.mu;
                }
                accepted_steps += usize::from(info.accepted);
                if info.iteration == 0 && offset > 0 {
                    return ControlFlow::Continue(());
                }
                let row = HistoryRow {
                    iteration: offset + info.iteration,
                    mean_distance: best.mean_distance * unit,
                    constraint_cost: best.constraint_cost,
                    overlaps,
                };
                history.push(row);
                let flow = callback(&Progress { round, row });
                interrupted |= flow.is_break();
                flow
            })?;
            LmReport {
                x: sub.expand(&report.x),
                ..report
            }
        };
        rounds += 1;
        iterations += report.iterations;
        timings.calls += problem.call_times();
        params = problem.split(&report.x);
        let next = flags(
            pieces,
            sets,
            &params,
            settings.overlap_radius,
            &mut timings.overlap,
        )?;
        // Flags seen before (the last round's, or an earlier one's: a cycle) end the rounds.
        let repeated = next == current || seen.contains(&next);
        let settled = (best.mean_distance - round_start).abs()
            <= settings.round_tol * round_start.abs().max(f64::MIN_POSITIVE);
        seen.push(std::mem::replace(&mut current, next));
        // Only the step test passed and no step was ever accepted: the damping grew until the
        // trial steps vanished, nothing moved.
        let stuck = accepted_steps == 0
            && report.stop_reason
                == StopReason::Converged {
                    which: ConvergenceTest::Xtol,
                };
        match report.stop_reason {
            StopReason::Interrupted => break AssemblyStop::Interrupted,
            _ if interrupted => break AssemblyStop::Interrupted,
            StopReason::NumericalFailure => break AssemblyStop::Stalled,
            StopReason::MaxIterations => break AssemblyStop::MaxIterations,
            StopReason::Converged { .. } if stuck => break AssemblyStop::Stalled,
            StopReason::Converged { which } if repeated || settled => {
                break AssemblyStop::Converged {
                    test: which,
                    rounds: if repeated {
                        RoundsEnd::FlagsRepeated
                    } else {
                        RoundsEnd::Settled
                    },
                };
            }
            StopReason::Converged { .. } if iterations >= settings.max_iterations => {
                break AssemblyStop::MaxIterations;
            }
            StopReason::Converged { .. } if rounds >= settings.max_rounds => {
                break AssemblyStop::MaxRounds;
            }
            StopReason::Converged { .. } => {}
        }
    };
    let evaluation = |h: &HistoryRow| Evaluation {
        mean_distance: h.mean_distance,
        constraint_cost: h.constraint_cost,
    };
    Ok(Solution {
        params,
        overlaps_final: count(&current),
        initial: history.first().map_or(Evaluation::default(), evaluation),
        last: history.last().map_or(Evaluation::default(), evaluation),
        history,
        iterations,
        rounds,
        stop_reason,
        overlaps_initial,
        timings: SolveTimings {
            total: started.elapsed(),
            ..timings
        },
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::assembly::component::MemberCloud;
    use crate::fit::FitSettings;
    use ffdkit_geom::Vec3;
    use ffdkit_synth::{Bend, PlankDims, PlankShape, SampleOptions, Twist, sample_plank};

    /// Two 4 m planks side by side (edges at y = 0.2); `b` as scanned is shifted by `shift` and
    /// bent by `sagitta` relative to its true place. Pairs: 9 points along the seam.
    fn toy(shift: Vec3, sagitta: f64) -> (Vec<Piece>, Vec<PairSet>) {
        let dims = PlankDims {
            length: 4.0,
            width: 0.4,
            thickness: 0.04,
        };
        let opts = |seed| SampleOptions {
            density: 1500.0,
            seed,
            ..SampleOptions::default()
        };
        let flat = PlankShape::new(dims, Bend::Straight, Twist::None).unwrap();
        let bent = PlankShape::new(dims, Bend::Arc { sagitta }, Twist::None).unwrap();
        let a = sample_plank(flat.clone(), &opts(1)).unwrap();
        let b = sample_plank(flat.clone(), &opts(2)).unwrap();
        let side = Vec3::new(0.0, 0.4, 0.0);
        let b_scanned: Vec<Vec3> = bent
            .place(&b.local)
            .iter()
            .map(|p| p + side + shift)
            .collect();
        let seam: Vec<Vec3> = (0..9)
            .map(|i| Vec3::new(0.5 * i as f64, 0.2, 0.02))
            .collect();
        let pairs: Vec<(Vec3, Vec3)> = seam
            .iter()
            .map(|x| {
                let local_b = Vec3::new(x.x, -0.2, 0.02);
                (
                    flat.place_point(x),
                    bent.place_point(&local_b) + side + shift,
                )
            })
            .collect();
        let settings = FitSettings::default();
        let member = |name: &str, points| MemberCloud {
            name: name.into(),
            points,
            rest: None,
        };
        let pieces = vec![
            Piece::new("a", vec![member("a", a.points)], true, &settings).unwrap(),
            Piece::new("b", vec![member("b", b_scanned)], false, &settings).unwrap(),
        ];
        let sets = vec![PairSet::new(0, &pieces, 0, 1, &pairs)];
        (pieces, sets)
    }

    fn settings(constraints: bool) -> SolveSettings {
        SolveSettings {
            max_iterations: 500,
            constraints: constraints.then(ConstraintParams::default),
            twist: true,
            overlap_radius: Some(0.5),
            penalty: 5.0,
            max_rounds: MAX_TEST_ROUNDS,
            ftol: LmOptions::default().ftol,
            alignment: AlignmentScale::Sum,
            round_tol: ROUND_TOL,
            report_unit: 1.0,
            jacobian: JacobianMode::Analytic,
        }
    }

    const MAX_TEST_ROUNDS: usize = 5;

    #[test]
    fn a_rigid_gap_closes_at_no_constraint_cost() {
        let (pieces, sets) = toy(Vec3::new(0.03, 0.05, -0.02), 0.0);
        let start: Vec<Params> = pieces.iter().map(|p| p.ruled.rest_params()).collect();
        let sol = solve(&pieces, &sets, start, &settings(true), |_| {
            ControlFlow::Continue(())
        })
        .unwrap();
        assert!(sol.initial.mean_distance > 0.05);
        assert!(
            sol.last.mean_distance < 0.05 * sol.initial.mean_distance,
            "{} -> {}",
            sol.initial.mean_distance,
            sol.last.mean_distance
        );
        // A rigid move costs no constraint: the cost above its floor starts and stays at zero
        // (measured exactly 0: the solver makes no non-rigid move here).
        assert_eq!(sol.initial.constraint_cost, 0.0);
        assert!(
            sol.last.constraint_cost <= 1e-9,
            "constraint cost above its floor {}",
            sol.last.constraint_cost
        );
        assert_eq!(sol.overlaps_final, 0);
        // The history never increases (best state so far) and starts at the start.
        assert_eq!(sol.history[0].iteration, 0);
        assert!(
            sol.history
                .windows(2)
                .all(|w| w[1].mean_distance <= w[0].mean_distance
                    || w[1].constraint_cost < w[0].constraint_cost)
        );
    }

    #[test]
    fn a_bend_is_undone_without_constraints_and_the_callback_stops() {
        let (pieces, sets) = toy(Vec3::zeros(), 0.04);
        let start: Vec<Params> = pieces.iter().map(|p| p.ruled.rest_params()).collect();
        let free = solve(&pieces, &sets, start.clone(), &settings(false), |_| {
            ControlFlow::Continue(())
        })
        .unwrap();
        assert!(free.last.mean_distance < 0.05 * free.initial.mean_distance);
        let mut calls = 0;
        let stopped = solve(&pieces, &sets, start, &settings(false), |p| {
            calls += 1;
            if p.row.iteration >= 3 {
                ControlFlow::Break(())
            } else {
                ControlFlow::Continue(())
            }
        })
        .unwrap();
        assert_eq!(stopped.stop_reason, AssemblyStop::Interrupted);
        assert_eq!(stopped.iterations, 3);
        // The state returned is the best one recorded when the callback stopped the solve.
        // (Not necessarily a lower ε_reg than the start: LM lowers the sum of squared pair
        // distances, and the mean of the distances can rise while it does.)
        assert_eq!(stopped.history.len(), 4, "start + 3 trial steps");
        let best = stopped.history.last().unwrap();
        assert_eq!(stopped.last.mean_distance, best.mean_distance);
        assert_eq!(stopped.last.constraint_cost, best.constraint_cost);
    }
}
