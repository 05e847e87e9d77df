//! `ffdkit assemble PROJECT.toml --out DIR [--max-iterations N] [--no-constraints] [--no-twist]
//! [--no-overlap] [--from-flat] [--no-report] [--gltf]`: non-rigid assembly of many timbers
//! [RS-FFD, Sect. 4].
//!
//! Writes, only after the project, every cloud and the setup have been validated:
//! `DIR/components/NAME.ply` (each component deformed, same points, order and properties,
//! normals carried), `DIR/report.json`, `DIR/history.csv`, `DIR/params.json` (per piece its
//! rest surface and final target) and `DIR/ruled/PIECE.json` + `DIR/target/PIECE.json` for
//! `ffdkit deform CLOUD --ruled … --target …`; with `--gltf` also `DIR/gltf/NAME.glb` (each
//! deformed cloud as binary glTF, colours kept). Last, unless `--no-report`, `DIR/report.html`
//! ([`crate::report::write`]); a report failure is an error that leaves the run's files in place.
//! Ctrl-C stops the solver and writes the best state so far with `"stop_reason": "interrupted"`;
//! during the setup or the writing it leaves no run folder (an earlier one as it was). Either
//! way the command exits with 130.

use std::ops::ControlFlow;
use std::path::{Path, PathBuf};
use std::sync::atomic::Ordering;
use std::time::Instant;

use anyhow::Context;
use ffdkit_geom::io::atomic::write_atomic;
use ffdkit_geom::io::gltf::write_glb_cloud;
use ffdkit_geom::io::{
    Encoding, Format, Geometry, Metadata, coarse_f32_positions, read_metadata, write_geometry,
};
use ffdkit_geom::{PointCloud, Vec3};
use ffdkit_rsffd::assembly::pair_check::{FarPairReport, check_project};
use ffdkit_rsffd::assembly::problem::JacobianMode;
use ffdkit_rsffd::assembly::report::{Report, Seconds, piece_params, write_history};
use ffdkit_rsffd::assembly::solve::AssemblyStop;
use ffdkit_rsffd::assembly::{Assembly, Outcome, ProjectClouds, SolveSettings, read_clouds_noting};
use ffdkit_rsffd::project::{Parameters, Project};
use indicatif::{ProgressBar, ProgressStyle};

use crate::paths::{Output, check_outputs};
use crate::run_folder::RunFolder;

/// Arguments of `ffdkit assemble`.
#[derive(clap::Args, Debug)]
pub struct Args {
    /// The project file (TOML: parameters, components, correspondences).
    pub project: PathBuf,
    /// Output folder, written as a whole: filled beside it and renamed into place when
    /// complete (an existing run of that name is replaced only then). Never the project's
    /// folder nor any folder holding a file the project reads.
    #[arg(long)]
    pub out: PathBuf,
    /// Most Levenberg–Marquardt iterations (overrides the project).
    #[arg(long, value_parser = |s: &str| ffdkit_rsffd::ranges::MAX_ITERATIONS.parse(s))]
    pub max_iterations: Option<usize>,
    /// Leave the constraint terms out (the paper's Table 2 contrast).
    #[arg(long)]
    pub no_constraints: bool,
    /// Hold the twist angles at zero (plain B-spline FFD, Fig. 18a).
    #[arg(long)]
    pub no_twist: bool,
    /// Skip overlap detection.
    #[arg(long)]
    pub no_overlap: bool,
    /// Start from every free component flattened (Exp. 2).
    #[arg(long)]
    pub from_flat: bool,
    /// No progress bar.
    #[arg(long)]
    pub quiet: bool,
    /// Do not write `DIR/report.html`.
    #[arg(long)]
    pub no_report: bool,
    /// Also write each deformed component as binary glTF, `DIR/gltf/NAME.glb`.
    #[arg(long)]
    pub gltf: bool,
    /// How the solver's Jacobian is formed: `analytic` (exact, the default) or `fd` (central
    /// differences, a check of the analytic one; about 4 times slower).
    #[arg(long, value_enum, default_value_t = JacobianArg::Analytic)]
    pub jacobian: JacobianArg,
    /// Solve even when more than half of a correspondence's pairs lie far from their own
    /// clouds (by default an error: such a file is usually in other units, or has a and b
    /// swapped).
    #[arg(long)]
    pub allow_far_pairs: bool,
}

/// `--jacobian`.
#[derive(clap::ValueEnum, Clone, Copy, Debug, PartialEq, Eq)]
pub enum JacobianArg {
    /// By the chain rule through the RS-FFD.
    Analytic,
    /// By central differences.
    Fd,
}

impl From<JacobianArg> for JacobianMode {
    fn from(a: JacobianArg) -> Self {
        match a {
            JacobianArg::Analytic => JacobianMode::Analytic,
            JacobianArg::Fd => JacobianMode::Fd,
        }
    }
}

/// At most this many `warning:` lines per correspondence list its far pairs.
const FAR_LINES: usize = 10;

/// Checks every pair end against its own cloud before solving ([`check_project`]): a
/// `warning:` line per far end (at most [`FAR_LINES`] per set), and an error naming the file and
/// what it looks like when more than half of a set is far, unless `allow`.
fn check_pairs(
    project: &Project,
    clouds: &ffdkit_rsffd::assembly::ProjectClouds,
    allow: bool,
) -> anyhow::Result<Vec<FarPairReport>> {
    let mut far = Vec::new();
    for (name, check) in check_project(project, clouds) {
        for f in check.far.iter().take(FAR_LINES) {
            eprintln!(
                "warning: {name}: pair {} end {} is {:.6} from its own cloud (more than {:.6}); \
                 check that pair",
                f.row + 1,
                f.side,
                f.distance,
                f.threshold
            );
        }
        if check.far.len() > FAR_LINES {
            eprintln!(
                "warning: {name}: {} more far pair ends (all in report.json)",
                check.far.len() - FAR_LINES
            );
        }
        if check.is_bad() && !allow {
            let why = check.diagnosis.map_or(
                "they may be in other units or belong to other components",
                |d| d.message(),
            );
            anyhow::bail!(
                "{name}: {why} ({} of {} pairs far from their own clouds); fix the file, or \
                 pass --allow-far-pairs to solve anyway",
                check.far_pairs,
                check.pairs
            );
        }
        far.extend(check.far.into_iter().map(|end| FarPairReport {
            file: name.clone(),
            end,
        }));
    }
    Ok(far)
}

/// Writes `value` as pretty JSON to `path`, atomically.
fn write_json(path: &Path, value: &impl serde::Serialize) -> anyhow::Result<()> {
    let text = serde_json::to_string_pretty(value)?;
    write_atomic(path, |w| w.write_all(text.as_bytes()))?;
    Ok(())
}

/// Creates `dir`, naming it in the error.
fn create_dir(dir: &Path) -> anyhow::Result<()> {
    std::fs::create_dir_all(dir).with_context(|| format!("{}: cannot create", dir.display()))
}

impl Args {
    /// Applies the command-line overrides to the project's `parameters`: `--max-iterations` when
    /// given; the `--no-*` flags switch the corresponding feature off (they never switch one on).
    fn override_parameters(&self, p: &mut Parameters) {
        if let Some(n) = self.max_iterations {
            p.max_iterations = n;
        }
        p.constraints &= !self.no_constraints;
        p.twist &= !self.no_twist;
        p.overlap &= !self.no_overlap;
    }
}

/// Runs the assembly (module documentation).
pub fn run(args: Args) -> anyhow::Result<()> {
    let t_setup = Instant::now();
    let stop = crate::signals::stop_flag();
    let mut project = Project::load(&args.project)?;
    for w in &project.warnings {
        eprintln!("warning: {w}");
    }
    check_outputs(&project.inputs(), &[Output::Dir(&args.out, "--out")])?;
    let folder = RunFolder::create(&args.out, "assemble")?;
    args.override_parameters(&mut project.parameters);
    let (clouds, far_pairs) = read_checked_clouds(&project, args.allow_far_pairs)?;
    crate::signals::check(&stop)?;
    let assembly = setup(&project, &clouds)?;
    let setup = t_setup.elapsed().as_secs_f64();
    crate::signals::check(&stop)?;

    eprintln!(
        "ffdkit: set up {} pieces in {setup:.1} s; solving (Ctrl-C stops and keeps the best state)",
        assembly.pieces.len()
    );
    let max = project.parameters.max_iterations as u64;
    let bar = if args.quiet {
        ProgressBar::hidden()
    } else {
        let bar = ProgressBar::new(max);
        bar.set_style(
            ProgressStyle::with_template("{msg} [{bar:30}] {pos}/{len} iterations ({elapsed})")
                .expect("valid template"),
        );
        bar
    };
    let t_solve = Instant::now();
    let settings = SolveSettings {
        jacobian: args.jacobian.into(),
        ..assembly.solve_settings(&project.parameters)
    };
    let outcome = assembly.run(args.from_flat, &project.parameters, &settings, |p| {
        bar.set_position(p.row.iteration as u64);
        bar.set_message(format!(
            "round {} eps_reg {:.5} cons {:.4} overlaps {}",
            p.round + 1,
            p.row.mean_distance,
            p.row.constraint_cost,
            p.row.overlaps
        ));
        if stop.load(Ordering::SeqCst) {
            ControlFlow::Break(())
        } else {
            ControlFlow::Continue(())
        }
    })?;
    bar.finish_and_clear();
    let solve_secs = t_solve.elapsed().as_secs_f64();
    // A signal from here on abandons the run folder (the solve's own stop writes the best
    // state; one after it means the writing itself is unwanted).
    let signals_at_solve_end = crate::signals::received();

    let (report, _) = write_run(
        folder.path(),
        &Run {
            project: &project,
            clouds: &clouds,
            assembly: &assembly,
            outcome: &outcome,
            far_pairs,
            gltf: args.gltf,
            setup,
            solve: solve_secs,
        },
    )?;
    let page = if args.no_report {
        Ok(None)
    } else {
        crate::report::write(folder.path()).map(Some)
    };
    crate::signals::check_since(signals_at_solve_end)?;
    let out = folder.commit()?;
    let worst = report
        .components
        .iter()
        .map(|c| c.length_change_pct.abs())
        .fold(0.0, f64::max);
    eprintln!(
        "ffdkit: {} components, eps_reg {:.5} -> {:.5}, overlaps {} -> {}, {} iterations ({}), \
         largest length change {:.3} %, {:.1} s setup + {:.1} s solve + {:.1} s writing",
        report.components.len(),
        report.mean_distance_initial,
        report.mean_distance_final,
        report.overlaps_initial,
        report.overlaps_final,
        report.iterations,
        outcome.solution.stop_reason,
        worst,
        report.seconds.setup,
        report.seconds.solve,
        report.seconds.writing
    );
    if !report.flat_violations.is_empty() {
        eprintln!(
            "ffdkit: flat state outside the constraint thresholds: {}",
            report.flat_violations.join(", ")
        );
    }
    warn_if_little_moved(&report, &project);
    warn_if_undetermined(&report);
    match page {
        Ok(Some(_)) => eprintln!("ffdkit: report {}", out.join("report.html").display()),
        Ok(None) => {}
        Err(e) => {
            return Err(e.context(format!(
                "the run's results are in {}, but its report could not be written \
                 (retry with `ffdkit report {}`)",
                out.display(),
                out.display()
            )));
        }
    }
    if outcome.solution.stop_reason == AssemblyStop::Interrupted || stop.load(Ordering::SeqCst) {
        return Err(crate::signals::Interrupted.into());
    }
    Ok(())
}

/// Reads every cloud of `project` (validated by [`read_clouds_noting`]; what the readers left
/// out and float32 positions far from the origin warned) and the pairs against their clouds ([`check_pairs`]).
pub(crate) fn read_checked_clouds(
    project: &Project,
    allow_far_pairs: bool,
) -> anyhow::Result<(ProjectClouds, Vec<FarPairReport>)> {
    let (clouds, notes) = read_clouds_noting(project)?;
    for n in &notes {
        eprintln!("warning: {n}");
    }
    // The reader has validated every cloud (at least one point, all finite).
    for ((cloud, _), c) in clouds.iter().zip(&project.components) {
        if let Some(w) = coarse_f32_positions(cloud) {
            eprintln!("warning: {}: {w}", c.points.display());
        }
    }
    let far_pairs = check_pairs(project, &clouds, allow_far_pairs)?;
    Ok((clouds, far_pairs))
}

/// [`Assembly::setup`], with a `warning:` line for each piece whose cloud does not look like a
/// timber ([`ffdkit_rsffd::fit::FitQuality`]).
pub(crate) fn setup(project: &Project, clouds: &ProjectClouds) -> anyhow::Result<Assembly> {
    let assembly = Assembly::setup(project, clouds)?;
    for piece in &assembly.pieces {
        for w in piece.quality.warnings() {
            eprintln!("warning: {}: {w}", piece.name);
        }
    }
    Ok(assembly)
}

/// One solved assembly, as [`write_run`] writes it.
pub(crate) struct Run<'a> {
    /// The project, with the parameters this run used.
    pub project: &'a Project,
    /// Its clouds, as read.
    pub clouds: &'a ProjectClouds,
    /// The set-up assembly.
    pub assembly: &'a Assembly,
    /// Where the run started and where the solver ended.
    pub outcome: &'a Outcome,
    /// Pair ends far from their own clouds.
    pub far_pairs: Vec<FarPairReport>,
    /// Also write `gltf/NAME.glb`.
    pub gltf: bool,
    /// Seconds of setup.
    pub setup: f64,
    /// Seconds of the start and the solve.
    pub solve: f64,
}

/// The deformed clouds of a run, `(component name, positions)`, as written.
pub(crate) type Members = Vec<(String, Vec<Vec3>)>;

/// Writes `run` into the (temporary) run folder `dir` as the module documentation lists,
/// except `report.html`, and returns its report and the deformed clouds it wrote (each member
/// deformed once).
pub(crate) fn write_run(dir: &Path, run: &Run) -> anyhow::Result<(Report, Members)> {
    let Run {
        project,
        clouds,
        assembly,
        outcome,
        ..
    } = *run;
    let solution = &outcome.solution;
    // Everything in memory first, then written.
    let t_write = Instant::now();
    let params = piece_params(assembly, &solution.params)?;
    let deformed = assembly.deformed_members(&solution.params)?;
    let mut outputs: Vec<(String, PointCloud)> = Vec::with_capacity(deformed.len());
    for (name, positions) in deformed {
        let index = project
            .component_index(&name)
            .expect("members are project components");
        let cloud = &clouds[index].0;
        let out = if cloud.property("nx").is_some() {
            // Normals turn with the deformation: deform in input coordinates, as
            // `ffdkit deform --component` does with params.json.
            let piece = assembly
                .pieces
                .iter()
                .position(|p| p.members.iter().any(|m| m.name == name))
                .expect("every member has a piece");
            let ruled = assembly
                .frame
                .ruled_to_input(&assembly.pieces[piece].ruled)?;
            let target = assembly.frame.params_to_input(&solution.params[piece]);
            super::deform::deform_cloud(cloud, &ruled, &target)?
        } else {
            let mut out = cloud.clone();
            out.positions = positions;
            out
        };
        outputs.push((name, out));
    }
    create_dir(&dir.join("components"))?;
    create_dir(&dir.join("ruled"))?;
    create_dir(&dir.join("target"))?;
    for (name, cloud) in &mut outputs {
        let input = &project.components[project
            .component_index(name)
            .expect("members are project components")]
        .points;
        let taken = std::mem::replace(cloud, PointCloud::from_positions(Vec::new()));
        *cloud = write_component(&dir.join("components"), name, input, taken)?;
    }
    if run.gltf {
        create_dir(&dir.join("gltf"))?;
        for (name, cloud) in &outputs {
            write_glb_cloud(&dir.join("gltf").join(format!("{name}.glb")), cloud)?;
        }
    }
    for p in &params {
        write_json(
            &dir.join("ruled").join(format!("{}.json", p.name)),
            &p.ruled,
        )?;
        write_json(
            &dir.join("target").join(format!("{}.json", p.name)),
            &p.target,
        )?;
    }
    write_json(&dir.join("params.json"), &params)?;
    write_atomic(&dir.join("history.csv"), |w| {
        write_history(w, &solution.history)
    })?;
    let seconds = Seconds {
        setup: run.setup,
        solve: run.solve,
        writing: t_write.elapsed().as_secs_f64(),
    };
    let mut report = Report::new(
        assembly,
        outcome,
        &project.path,
        &project.parameters,
        seconds,
    )?;
    report.far_pairs = run.far_pairs.clone();
    write_json(&dir.join("report.json"), &report)?;
    let members = outputs
        .into_iter()
        .map(|(name, cloud)| (name, cloud.positions))
        .collect();
    Ok((report, members))
}

/// Writes the deformed `cloud` of component `name`, read from `input`, into `folder` in the
/// format of its input when that is LAS or LAZ (`NAME.las`, `NAME.laz`: the input's header, so
/// its coordinate system, scale and offset, kept), else as `NAME.ply` (every per-point property
/// kept). One `warning:` line says what the output cannot keep (e.g. coordinates moved beyond
/// what the input's LAS scale and offset can store). Gives the cloud back (not copied).
fn write_component(
    folder: &Path,
    name: &str,
    input: &Path,
    cloud: PointCloud,
) -> anyhow::Result<PointCloud> {
    let format = Format::from_path(input)?;
    let (extension, metadata) = match format {
        Format::Las | Format::Laz => (
            format.extension(),
            read_metadata(input).with_context(|| format!("component {name:?}"))?,
        ),
        _ => (Format::Ply.extension(), Metadata::default()),
    };
    let path = folder.join(format!("{name}.{extension}"));
    let geometry = Geometry {
        cloud,
        triangles: Vec::new(),
        metadata,
    };
    let losses = Format::from_path(&path)?.losses(&geometry)?;
    if !losses.is_empty() {
        eprintln!("warning: {}: {}", path.display(), losses.join("; "));
    }
    write_geometry(&path, &geometry, Encoding::Binary)?;
    Ok(geometry.cloud)
}

/// Prints a `warning:` line listing what the pairs and constraints leave free
/// ([`ffdkit_rsffd::assembly::determined`]), at most three directions.
fn warn_if_undetermined(report: &Report) {
    let free = &report.determinacy.undetermined;
    if free.is_empty() {
        return;
    }
    let listed: Vec<&str> = free
        .iter()
        .take(3)
        .map(|d| d.description.as_str())
        .collect();
    eprintln!(
        "warning: the pairs and constraints do not determine {} direction{} of the restoration \
         ({}{}); add correspondences on those timbers or fix them (all in report.json, \
         determinacy)",
        free.len(),
        if free.len() == 1 { "" } else { "s" },
        listed.join("; "),
        if free.len() > 3 { "; …" } else { "" }
    );
}

/// Least relative fall of `ε_reg` a run should reach; below it [`warn_if_little_moved`] warns.
const LITTLE_MOVED: f64 = 0.05;

/// Prints a `warning:` line naming the likely causes when `ε_reg` fell by less than
/// [`LITTLE_MOVED`] (and the run was not interrupted).
fn warn_if_little_moved(report: &Report, project: &Project) {
    let (before, after) = (report.mean_distance_initial, report.mean_distance_final);
    if report.stop_reason == "interrupted" || before <= 0.0 || after < (1.0 - LITTLE_MOVED) * before
    {
        return;
    }
    let fixed: Vec<&str> = report
        .components
        .iter()
        .filter(|c| c.fixed)
        .map(|c| c.name.as_str())
        .collect();
    eprintln!(
        "warning: eps_reg fell by only {:.1} % ({before:.6} -> {after:.6}); check that the pairs \
         are in the clouds' units and each pair's a and b lie on components a and b \
         (`ffdkit pairs check`), that lambda = {} suits the clouds' units, and that the fixed \
         components ({}) do not hold everything in place",
        100.0 * (1.0 - after / before),
        project.parameters.lambda,
        fixed.join(", ")
    );
}

#[cfg(test)]
mod tests {
    use super::*;

    fn args(max_iterations: Option<usize>, no_constraints: bool, no_overlap: bool) -> Args {
        Args {
            project: PathBuf::from("p.toml"),
            out: PathBuf::from("out"),
            max_iterations,
            no_constraints,
            no_twist: false,
            no_overlap,
            from_flat: false,
            quiet: true,
            no_report: true,
            gltf: false,
            allow_far_pairs: false,
            jacobian: JacobianArg::Analytic,
        }
    }

    #[test]
    fn overrides_replace_iterations_and_only_switch_features_off() {
        let mut p = Parameters {
            twist: false,
            ..Parameters::default()
        };
        let before = p.clone();
        args(None, false, false).override_parameters(&mut p);
        assert_eq!(p, before);
        args(Some(7), true, true).override_parameters(&mut p);
        assert_eq!(
            (p.max_iterations, p.constraints, p.twist, p.overlap),
            (7, false, false, false)
        );
        assert_eq!(
            Parameters {
                max_iterations: before.max_iterations,
                constraints: true,
                overlap: true,
                ..p
            },
            before
        );
    }
}
