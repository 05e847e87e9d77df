//! Non-rigid assembly of many timbers with RS-FFD [RS-FFD, Sect. 4, Eq. 12–22].
//!
//! 1. [`Assembly::setup`]: one [`Piece`] per group (a component without a group is a group of
//!    one): ruled surface, embedding, constraint rest state; every correspondence's pairs embedded
//!    in their pieces ([`PairSet`]).
//! 2. [`Assembly::start`]: the starting parameters, the scanned state (Exp. 1) or every free piece
//!    flattened (Exp. 2, [RS-FFD, Sect. 5.5]), with the pieces whose flat state already breaks a
//!    constraint threshold.
//! 3. [`solve::solve`]: Levenberg–Marquardt rounds on [`problem::AssemblyProblem`] with overlap
//!    flags ([`overlap`]) re-detected between rounds.
//! 4. [`report`]: the run report (Table 2 lengths, Eq. 13 distances, overlaps, stop reason),
//!    the history and the parameter files.
//!
//! [`Assembly::run`] ([`run`]) is steps 2 and 3 in one call, and [`report::Report::new`] of its
//! [`Outcome`] step 4: what every caller runs once the project is set up.
//!
//! ```text
//! {P̃, Ã} = argmin Σ_s c_s² Σ_k ‖w_sk (x̂_a,k − x̂_b,k)‖² + ε_cons      [RS-FFD, Eq. 22]
//! ```
//!
//! Two planks side by side, the second moved 3 cm off its seam; the pairs on the seam pull it
//! back (the first plank is the gauge):
//!
//! ```
//! use std::ops::ControlFlow;
//! use ffdkit_geom::{PointCloud, Vec3};
//! use ffdkit_rsffd::assembly::Assembly;
//! use ffdkit_rsffd::project::Project;
//!
//! // A 4 m × 0.3 m plank at `y0`, both faces sampled; `shift` moves it.
//! let plank = |y0: f64, shift: Vec3| -> PointCloud {
//!     let mut p = Vec::new();
//!     for i in 0..=100 {
//!         for j in 0..=6 {
//!             for z in [-0.02, 0.02] {
//!                 p.push(Vec3::new(0.04 * i as f64, y0 + 0.05 * j as f64, z) + shift);
//!             }
//!         }
//!     }
//!     PointCloud::from_positions(p)
//! };
//! let shift = Vec3::new(0.0, 0.03, 0.01);
//! let clouds = vec![(plank(0.0, Vec3::zeros()), None), (plank(0.3, shift), None)];
//! // The seam y = 0.3, as each plank was scanned: the same point, once per side.
//! let rows: Vec<String> = [0.5, 1.5, 2.5, 3.5]
//!     .iter()
//!     .flat_map(|&x| [-0.02, 0.02].map(move |z: f64| (x, z)))
//!     .map(|(x, z)| {
//!         let b = Vec3::new(x, 0.3, z) + shift;
//!         format!("[{x}, 0.3, {z}, {}, {}, {}]", b.x, b.y, b.z)
//!     })
//!     .collect();
//! let toml = format!(
//!     "[parameters]\nlambda = 0.1\n\n[[component]]\nname = \"a\"\npoints = \"a.ply\"\n\n\
//!      [[component]]\nname = \"b\"\npoints = \"b.ply\"\n\n\
//!      [[correspondence]]\na = \"a\"\nb = \"b\"\npairs = [{}]\n",
//!     rows.join(", ")
//! );
//! let dir = tempfile::tempdir().unwrap();
//! for (name, (cloud, _)) in ["a", "b"].iter().zip(&clouds) {
//!     ffdkit_geom::io::write_cloud(&dir.path().join(format!("{name}.ply")), cloud)?;
//! }
//! let project = Project::parse(&toml, &dir.path().join("boat.toml"))?;
//! let assembly = Assembly::setup(&project, &clouds)?;
//! let settings = assembly.solve_settings(&project.parameters);
//! let outcome = assembly.run(false, &project.parameters, &settings, |_| ControlFlow::Continue(()))?;
//! let solution = &outcome.solution;
//! assert!(solution.initial.mean_distance > 0.03);
//! assert!(solution.last.mean_distance < 0.1 * solution.initial.mean_distance);
//! # Ok::<(), ffdkit_rsffd::RsffdError>(())
//! ```
//!
//! Where this departs from the paper's literal form (docs/design.md), with the evidence in the
//! items' docs:
//! - [`problem::AlignmentScale::Sum`] (`c_s = 1`) by default rather than `1/sqrt(n_p n_s)`: with
//!   the mean form and Table 1's weights the constraints' slope at the scanned state freezes every
//!   timber's shape.
//! - [`crate::constraints::TimberConstraints::residuals`]: the constant floor `ς_a(−th)` is left out of the residuals
//!   (same minimiser, 26 instead of 9 433 iterations on a 6-plank boat) and `|Δ|` is rounded off
//!   within 2 % of each threshold (without it the solver stalls at the scanned state).
//! - The total-elasticity term has its own steepness, `a_tel = 10 000` by default
//!   ([`crate::constraints::ConstraintParams::total_a`]): Table 1's `a = 100` with
//!   `ξ_th = 0.005` is a linear penalty inside the band that never lets a scanned stretch be
//!   undone; on the full synthetic boat Exp. 1 then moved away from the truth (RMS 0.042 →
//!   0.168 m) where the steep term comes closer (→ 0.036 m).
//! - A group is one piece fitted to its members' merged clouds; a `rest` cloud sets what the
//!   constraints measure from by a parameter fit, the surface being fitted to the scanned cloud
//!   ([`component`]).
//!
//! Reports quote ε_reg exactly as Eq. 13 (mean distance, input units, no penalty) and ε_cons as
//! Eq. 18 (floor included).

pub mod component;
pub mod determined;
pub mod frame;
pub mod overlap;
pub mod pair_check;
pub mod problem;
pub mod propose;
pub mod report;
pub mod run;
pub mod slide;
pub mod solve;

use ffdkit_geom::{PointCloud, Vec3};
use rayon::prelude::*;

pub use component::{MemberCloud, Piece};
pub use frame::SolverFrame;
pub use problem::PairSet;
pub use run::Outcome;
pub use solve::{Solution, SolveSettings, solve};

use crate::RsffdError;
use crate::deform::{DeformedModel, Params};
use crate::fit::FitSettings;
use crate::flatten::{FlattenMode, flatten};
use crate::project::{Parameters, Project};
use crate::ruled::RuledOptions;

/// Most overlap rounds of a run.
pub const MAX_ROUNDS: usize = 20;

/// The Levenberg–Marquardt `ftol` of a run (relative reduction of the cost per step; MINPACK's
/// default is `sqrt(ε_machine) ≈ 1.5·10⁻⁸`). With the steep total-elasticity term the cost has
/// a long flat valley: on the full 26 × 30 k synthetic boat Exp. 1 took 2 212 iterations
/// (76 s solve) at MINPACK's value and 280 (8 s) at 10⁻⁶, for the same ε_reg (0.0029 m), lengths
/// and overlaps and RMS to truth 0.0361 vs 0.0355 m.
pub const FTOL: f64 = 1e-6;

/// The set-up assembly: pieces and embedded correspondences, in the solver's frame.
#[derive(Debug, Clone)]
pub struct Assembly {
    /// One piece per group, in the order of [`Project::groups`], in solver coordinates.
    pub pieces: Vec<Piece>,
    /// One set per correspondence, in project order.
    pub sets: Vec<PairSet>,
    /// The map between the project's coordinates and the solver's ([`frame`]).
    pub frame: SolverFrame,
}

/// A project's clouds as read from disk, in component order: the scanned cloud and the
/// optional rest cloud.
pub type ProjectClouds = Vec<(PointCloud, Option<PointCloud>)>;

/// Reads every component's cloud (and rest cloud) of `project`.
///
/// # Errors
/// As [`read_clouds_noting`].
pub fn read_clouds(project: &Project) -> Result<ProjectClouds, RsffdError> {
    read_clouds_noting(project).map(|(clouds, _)| clouds)
}

/// [`read_clouds`], with what the readers changed or left out of each file
/// ([`ffdkit_geom::io::Metadata::read_warnings`]) as `file: what` lines, for the caller to
/// print.
///
/// # Errors
/// [`RsffdError::ComponentSetup`] naming the component, wrapping the reader's
/// [`RsffdError::Geom`] error (which names the file).
pub fn read_clouds_noting(project: &Project) -> Result<(ProjectClouds, Vec<String>), RsffdError> {
    let mut notes = Vec::new();
    let mut clouds = Vec::with_capacity(project.components.len());
    for c in &project.components {
        let wrap = |e: ffdkit_geom::GeomError| RsffdError::ComponentSetup {
            component: c.name.clone(),
            source: Box::new(e.into()),
        };
        let mut read = |path: &std::path::Path| -> Result<PointCloud, RsffdError> {
            let g = ffdkit_geom::io::read(path).map_err(wrap)?;
            g.cloud
                .validate(&path.display().to_string())
                .map_err(wrap)?;
            notes.extend(
                g.metadata
                    .read_warnings
                    .iter()
                    .map(|w| format!("{}: {w}", path.display())),
            );
            Ok(g.cloud)
        };
        let cloud = read(&c.points)?;
        let rest = c.rest.as_deref().map(&mut read).transpose()?;
        clouds.push((cloud, rest));
    }
    Ok((clouds, notes))
}

/// The ruled-surface fit settings of a project's parameters (degree, control points, discrete
/// points, anisotropy; the rest at their defaults).
pub fn fit_settings(parameters: &Parameters) -> FitSettings {
    FitSettings {
        degree: parameters.degree,
        control_points: parameters.control_points,
        discrete_points: parameters.discrete_points,
        options: RuledOptions {
            anisotropy: parameters.anisotropy,
            ..RuledOptions::default()
        },
        ..FitSettings::default()
    }
}

impl Assembly {
    /// Sets up the pieces of `project` from `clouds` (one per component, in order; positions
    /// only are used) and embeds its correspondences, all mapped into the solver's frame
    /// ([`SolverFrame::of`] the component clouds) first.
    ///
    /// # Errors
    /// Those of [`SolverFrame::of`] and of [`Piece::new`], naming the piece.
    ///
    /// # Panics
    /// If `clouds` does not have one entry per component (a bug in the caller).
    pub fn setup(project: &Project, clouds: &ProjectClouds) -> Result<Assembly, RsffdError> {
        assert_eq!(
            clouds.len(),
            project.components.len(),
            "one cloud per component"
        );
        let frame = SolverFrame::of(clouds.iter().map(|(c, _)| c.positions.as_slice()))?;
        let to_solver =
            |points: &[Vec3]| -> Vec<Vec3> { points.iter().map(|p| frame.to_solver(p)).collect() };
        let settings = fit_settings(&project.parameters);
        let pieces = project
            .groups
            .par_iter()
            .map(|g| {
                let members = g
                    .members
                    .iter()
                    .map(|&i| MemberCloud {
                        name: project.components[i].name.clone(),
                        points: to_solver(&clouds[i].0.positions),
                        rest: clouds[i].1.as_ref().map(|r| to_solver(&r.positions)),
                    })
                    .collect();
                Piece::new(&g.name, members, g.fixed, &settings)
            })
            .collect::<Result<Vec<_>, _>>()?;
        let sets = project
            .correspondences
            .iter()
            .enumerate()
            .map(|(i, c)| {
                let (a, b) = (project.components[c.a].group, project.components[c.b].group);
                let pairs: Vec<(Vec3, Vec3)> = c
                    .pairs
                    .iter()
                    .map(|(x, y)| (frame.to_solver(x), frame.to_solver(y)))
                    .collect();
                PairSet::new(i, &pieces, a, b, &pairs)
            })
            .collect();
        Ok(Assembly {
            pieces,
            sets,
            frame,
        })
    }

    /// The solver settings of a project's parameters for this assembly: its lengths (`λ`)
    /// converted to solver units, its distances reported in input units.
    pub fn solve_settings(&self, parameters: &Parameters) -> SolveSettings {
        SolveSettings {
            max_iterations: parameters.max_iterations,
            constraints: parameters
                .constraints
                .then(|| parameters.constraint_params()),
            twist: parameters.twist,
            overlap_radius: parameters
                .overlap
                .then(|| self.frame.length_to_solver(parameters.lambda)),
            penalty: parameters.penalty,
            max_rounds: MAX_ROUNDS,
            ftol: FTOL,
            alignment: problem::AlignmentScale::default(),
            round_tol: solve::ROUND_TOL,
            jacobian: problem::JacobianMode::default(),
            report_unit: self.frame.scale,
        }
    }

    /// The starting parameters: every piece as scanned, or with `from_flat` every free piece
    /// flattened ([`FlattenMode::KeepLength`]). Also returns the names of the free pieces whose
    /// flat state exceeds a constraint threshold of `parameters` relative to the rest state
    /// (Exp. 2 checks the flat state is within range).
    ///
    /// # Errors
    /// Those of [`flatten`] and [`DeformedModel::new`], naming the piece.
    pub fn start(
        &self,
        from_flat: bool,
        parameters: &Parameters,
    ) -> Result<(Vec<Params>, Vec<String>), RsffdError> {
        let cp = parameters.constraint_params();
        // Each piece flattened on its own (in parallel): its parameters, and whether its flat
        // state breaks a threshold.
        let states = self
            .pieces
            .par_iter()
            .map(|p| {
                if !from_flat || p.fixed {
                    return Ok((p.ruled.rest_params(), false));
                }
                let wrap = |source| RsffdError::ComponentSetup {
                    component: p.name.clone(),
                    source: Box::new(source),
                };
                let flat = flatten(&p.ruled, FlattenMode::KeepLength).map_err(wrap)?;
                let frames = DeformedModel::new(&p.ruled, &flat.params)
                    .map_err(wrap)?
                    .discrete_frames();
                let violated = p.constraints.summary(&frames, &cp).violated();
                Ok((flat.params, violated))
            })
            .collect::<Result<Vec<_>, RsffdError>>()?;
        let violations = self
            .pieces
            .iter()
            .zip(&states)
            .filter(|(_, (_, violated))| *violated)
            .map(|(p, _)| p.name.clone())
            .collect();
        let params = states.into_iter().map(|(params, _)| params).collect();
        Ok((params, violations))
    }

    /// Every member's full cloud deformed by `params` (one per piece, solver coordinates), as
    /// `(name, points)` in input coordinates, in project component order of the groups.
    ///
    /// # Errors
    /// Those of [`DeformedModel::new`].
    pub fn deformed_members(
        &self,
        params: &[Params],
    ) -> Result<Vec<(String, Vec<Vec3>)>, RsffdError> {
        let mut out = Vec::new();
        for (piece, p) in self.pieces.iter().zip(params) {
            let model = DeformedModel::new(&piece.ruled, p)?;
            let all = model.deform(&piece.embedding);
            for m in &piece.members {
                let points = all[m.range.clone()]
                    .iter()
                    .map(|q| self.frame.to_input(q))
                    .collect();
                out.push((m.name.clone(), points));
            }
        }
        Ok(out)
    }
}
