//! One assembly run, the sequence every caller goes through once the project is set up: the
//! start ([`Assembly::start`]: the scanned state, or Exp. 2's flattened timbers
//! [RS-FFD, Sect. 5.5]) and the solve ([`solve`]); [`super::report::Report::new`] then
//! reports the [`Outcome`].
//!
//! `ffdkit assemble`, `ffdkit sweep`, the fidelity study and the tests all run it, so the state
//! a report describes is the state that was solved.

use std::ops::ControlFlow;

use super::Assembly;
use super::solve::{Progress, Solution, SolveSettings, solve};
use crate::RsffdError;
use crate::deform::Params;
use crate::project::Parameters;

/// What a run started from and where the solver ended.
#[derive(Debug, Clone)]
pub struct Outcome {
    /// Whether it started from the flattened state (Exp. 2).
    pub from_flat: bool,
    /// The starting parameters, one per piece (solver frame).
    pub start: Vec<Params>,
    /// With `from_flat`: the free pieces whose flat state exceeds a constraint threshold.
    pub flat_violations: Vec<String>,
    /// The solver's result.
    pub solution: Solution,
}

impl Assembly {
    /// Starts from the scanned state (or, with `from_flat`, every free piece flattened) under
    /// `parameters`' thresholds and solves with `settings` (usually
    /// [`Assembly::solve_settings`] of the same parameters). `callback` is the solver's: it runs
    /// after every trial step, and `ControlFlow::Break` stops with the best state so far.
    ///
    /// # Errors
    /// Those of [`Assembly::start`] and [`solve`].
    pub fn run(
        &self,
        from_flat: bool,
        parameters: &Parameters,
        settings: &SolveSettings,
        callback: impl FnMut(&Progress) -> ControlFlow<()>,
    ) -> Result<Outcome, RsffdError> {
        let (start, flat_violations) = self.start(from_flat, parameters)?;
        let solution = solve(&self.pieces, &self.sets, start.clone(), settings, callback)?;
        Ok(Outcome {
            from_flat,
            start,
            flat_violations,
            solution,
        })
    }
}
