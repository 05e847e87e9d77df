//! The run report of an assembly: `report.json`, `history.csv`,
//! `params.json`.
//!
//! Lengths are the paper's Table 2 [RS-FFD, Sect. 5.5]: per component the directrix length
//! `ξ` (Eq. 14) of its piece at the constraint rest state and at the end,
//! `length_change_pct = 100 (ξ_final / ξ_rest − 1)`. Members of a group share their group's
//! directrix, so they report the group's lengths. Distances are Eq. 13 without the penalty, in
//! input units.

use std::io::Write;

use serde::{Deserialize, Serialize};

use super::solve::{AssemblyStop, HistoryRow};
use super::{Assembly, Outcome};
use crate::RsffdError;
use crate::deform::{DeformedModel, Params};
use crate::file::RuledSurfaceFile;
use crate::fit::FitQuality;
use crate::project::Parameters;

/// One row of the Table 2 list.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ComponentReport {
    /// Component name.
    pub name: String,
    /// The piece (group) it deforms with.
    pub piece: String,
    /// Number of points.
    pub points: usize,
    /// Whether it was held fixed.
    pub fixed: bool,
    /// Directrix length at the constraint rest state, input units.
    pub initial_length: f64,
    /// Directrix length at the end.
    pub final_length: f64,
    /// `100 (final / initial − 1)`.
    pub length_change_pct: f64,
    /// How well its piece's rest ruled surface fits the piece's cloud (lengths in input units).
    pub quality: FitQuality,
}

/// Seconds per stage.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct Seconds {
    /// Reading, ruled-surface fits, embeddings.
    pub setup: f64,
    /// The start (flattening the timbers, Exp. 2) and the solver, overlap rounds included.
    pub solve: f64,
    /// Writing the outputs.
    pub writing: f64,
}

/// `report.json`: written by `ffdkit assemble` and read back (serde) by `ffdkit report`.
///
/// Fields a run may lack (older runs, or nothing to record) read as empty: no convergence
/// test, the scanned start, no flat violations, no project file named, no far pairs, no
/// distances, no determinacy analysis.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Report {
    /// Table 2: one entry per component, in project order of the groups.
    pub components: Vec<ComponentReport>,
    /// `ε_reg` at the start (Eq. 13, no penalty).
    pub mean_distance_initial: f64,
    /// `ε_reg` at the end.
    pub mean_distance_final: f64,
    /// `ε_cons` at the start above its floor ([`super::problem::Evaluation::constraint_cost`];
    /// free pieces; 0 without constraints).
    pub constraint_cost_initial: f64,
    /// `ε_cons` at the end.
    pub constraint_cost_final: f64,
    /// Flagged pairs at the start.
    pub overlaps_initial: usize,
    /// Flagged pairs at the end.
    pub overlaps_final: usize,
    /// Trial steps over all rounds.
    pub iterations: usize,
    /// Overlap rounds.
    pub rounds: usize,
    /// Whether the run converged: the last round met a convergence test and the overlap
    /// rounds ended on their own.
    pub converged: bool,
    /// `converged`, `max_iterations`, `max_rounds`, `stalled` or `interrupted`
    /// ([`super::solve::AssemblyStop`]).
    pub stop_reason: String,
    /// When converged, the last round's convergence test (`ftol`, `xtol`, `gtol`,
    /// `zero_residual`).
    #[serde(default)]
    pub convergence_test: Option<String>,
    /// When converged, why the overlap rounds ended (`flags_repeated`, `settled`).
    #[serde(default)]
    pub rounds_end: Option<String>,
    /// Whether the run started from the flattened state (Exp. 2).
    #[serde(default)]
    pub from_flat: bool,
    /// With `from_flat`: the pieces whose flat state exceeds a constraint threshold.
    #[serde(default)]
    pub flat_violations: Vec<String>,
    /// Seconds per stage.
    pub seconds: Seconds,
    /// The parameters in force.
    pub parameters: Parameters,
    /// The project file (absolute when it could be resolved).
    #[serde(default)]
    pub project: String,
    /// Pair ends farther from their own cloud than the check allows
    /// ([`super::pair_check`]); empty when every pair sits on its clouds.
    #[serde(default)]
    pub far_pairs: Vec<super::pair_check::FarPairReport>,
    /// Distance of every correspondence pair at the start, in set order (Fig. 15 histogram).
    #[serde(default)]
    pub distances_initial: Vec<f64>,
    /// Distance of every pair at the end.
    #[serde(default)]
    pub distances_final: Vec<f64>,
    /// The directions the correspondences and constraints leave free at the end
    /// ([`super::determined`]).
    #[serde(default)]
    pub determinacy: super::determined::Determinacy,
}

/// `‖x̂_a,k − x̂_b,k‖` of every pair of every set at `params` (one per piece, solver
/// coordinates), in set order, in input units.
///
/// # Errors
/// Those of [`DeformedModel::new`].
pub fn pair_distances(assembly: &Assembly, params: &[Params]) -> Result<Vec<f64>, RsffdError> {
    let models = assembly
        .pieces
        .iter()
        .zip(params)
        .map(|(piece, p)| DeformedModel::new(&piece.ruled, p))
        .collect::<Result<Vec<_>, _>>()?;
    let frame = &assembly.frame;
    Ok(assembly
        .sets
        .iter()
        .flat_map(|set| {
            let (ma, mb) = (&models[set.a], &models[set.b]);
            set.ea
                .iter()
                .zip(&set.eb)
                .map(move |(a, b)| frame.length_to_input((ma.point(a) - mb.point(b)).norm()))
        })
        .collect())
}

/// The name of a serialisable unit enum value (`"ftol"`, `"flags_repeated"`).
fn name_of(value: &impl Serialize) -> Option<String> {
    serde_json::to_value(value)
        .ok()
        .and_then(|v| v.as_str().map(str::to_string))
}

impl Report {
    /// The report of the run `outcome` on `assembly` ([`Assembly::run`]), for the project file
    /// `project` and the `parameters` it ran under.
    ///
    /// # Errors
    /// Those of [`DeformedModel::new`] for the start or final parameters.
    pub fn new(
        assembly: &Assembly,
        outcome: &Outcome,
        project: &std::path::Path,
        parameters: &Parameters,
        seconds: Seconds,
    ) -> Result<Report, RsffdError> {
        let solution = &outcome.solution;
        let mut components = Vec::new();
        let frame = &assembly.frame;
        for (piece, p) in assembly.pieces.iter().zip(&solution.params) {
            let mut quality = piece.quality;
            quality.rms_residual = frame.length_to_input(quality.rms_residual);
            let initial = frame.length_to_input(piece.constraints.rest_length());
            let fin = frame.length_to_input(DeformedModel::new(&piece.ruled, p)?.length());
            for m in &piece.members {
                components.push(ComponentReport {
                    name: m.name.clone(),
                    piece: piece.name.clone(),
                    points: m.range.len(),
                    fixed: piece.fixed,
                    initial_length: initial,
                    final_length: fin,
                    length_change_pct: 100.0 * (fin / initial - 1.0),
                    quality,
                });
            }
        }
        let (convergence_test, rounds_end) = match solution.stop_reason {
            AssemblyStop::Converged { test, rounds } => (name_of(&test), name_of(&rounds)),
            _ => (None, None),
        };
        Ok(Report {
            components,
            mean_distance_initial: solution.initial.mean_distance,
            mean_distance_final: solution.last.mean_distance,
            constraint_cost_initial: solution.initial.constraint_cost,
            constraint_cost_final: solution.last.constraint_cost,
            overlaps_initial: solution.overlaps_initial,
            overlaps_final: solution.overlaps_final,
            iterations: solution.iterations,
            rounds: solution.rounds,
            converged: solution.stop_reason.converged(),
            stop_reason: solution.stop_reason.name().to_string(),
            convergence_test,
            rounds_end,
            from_flat: outcome.from_flat,
            flat_violations: outcome.flat_violations.clone(),
            seconds,
            parameters: parameters.clone(),
            project: std::fs::canonicalize(project)
                .unwrap_or_else(|_| project.to_path_buf())
                .display()
                .to_string(),
            far_pairs: Vec::new(),
            distances_initial: pair_distances(assembly, &outcome.start)?,
            distances_final: pair_distances(assembly, &solution.params)?,
            determinacy: super::determined::determinacy(
                assembly,
                &solution.params,
                &assembly.solve_settings(parameters),
            )?,
        })
    }
}

/// Writes `history.csv`: header `iteration,mean_distance,constraint_cost,overlaps`, one row per
/// [`HistoryRow`], floats in shortest round-trip form.
///
/// # Errors
/// The writer's I/O errors.
pub fn write_history(mut w: impl Write, rows: &[HistoryRow]) -> std::io::Result<()> {
    writeln!(w, "iteration,mean_distance,constraint_cost,overlaps")?;
    for r in rows {
        writeln!(
            w,
            "{},{},{},{}",
            r.iteration, r.mean_distance, r.constraint_cost, r.overlaps
        )?;
    }
    Ok(())
}

/// One piece's entry of `params.json`: its rest ruled surface and the final target, each a
/// [`RuledSurfaceFile`] (`ffdkit deform CLOUD --ruled R --target T` takes them as files).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct PieceParams {
    /// The piece (group) name.
    pub name: String,
    /// Its members' component names.
    pub members: Vec<String>,
    /// The rest ruled surface (rest control points, zero twist).
    pub ruled: RuledSurfaceFile,
    /// The final control points and twist angles on the same surface.
    pub target: RuledSurfaceFile,
}

/// The `params.json` entries of `params` (one per piece, solver coordinates), in input
/// coordinates: `ffdkit deform` applies them to the input clouds as they are.
///
/// # Errors
/// Those of [`super::SolverFrame::ruled_to_input`].
pub fn piece_params(
    assembly: &Assembly,
    params: &[Params],
) -> Result<Vec<PieceParams>, RsffdError> {
    assembly
        .pieces
        .iter()
        .zip(params)
        .map(|(piece, p)| {
            let ruled = assembly.frame.ruled_to_input(&piece.ruled)?;
            Ok(PieceParams {
                name: piece.name.clone(),
                members: piece.members.iter().map(|m| m.name.clone()).collect(),
                ruled: ruled.to_file(&ruled.rest_params()),
                target: ruled.to_file(&assembly.frame.params_to_input(p)),
            })
        })
        .collect()
}
