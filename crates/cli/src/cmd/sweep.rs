//! `ffdkit sweep PROJECT.toml --out DIR`: the assembly over a small grid of constraint settings,
//! the alternative restorations side by side in `DIR/index.html`.
//!
//! The grid comes from the project's `[sweep]` table
//! ([`ffdkit_rsffd::project::sweep::SweepGrid`]), each of whose axes a flag replaces; with
//! neither, [`SweepGrid::default_for`] (the total-elasticity threshold ×½, ×1, ×2, each with and
//! without twist). The clouds are read, checked and fitted once; the alternatives are solved from
//! that one setup, `--jobs` at a time. Writes, as a whole (a temporary sibling renamed into place):
//! `DIR/NAME/` per alternative, exactly as `ffdkit assemble` writes a run (so `ffdkit report`,
//! `deform --component` and `compare` work on it), `DIR/sweep.json` (the grid, every alternative's
//! headline figures and the distances between alternatives) and `DIR/index.html`.

use std::ops::ControlFlow;
use std::path::PathBuf;
use std::sync::atomic::Ordering;
use std::time::Instant;

use crate::report::render::{self, Item, Paint, RenderOptions, Shape, View};
use anyhow::Context;
use ffdkit_geom::Vec3;
use ffdkit_geom::io::atomic::write_atomic;
use ffdkit_rsffd::assembly::Assembly;
use ffdkit_rsffd::assembly::report::Report;
use ffdkit_rsffd::assembly::solve::AssemblyStop;
use ffdkit_rsffd::project::Project;
use ffdkit_rsffd::project::sweep::{Alternative, SweepGrid};
use ffdkit_rsffd::ranges;
use rayon::prelude::*;
use serde::Serialize;

use super::assemble::{Run, read_checked_clouds, setup, write_run};
use crate::paths::{Output, check_outputs};
use crate::report::sweep::{AlternativeCard, page};
use crate::run_folder::RunFolder;

/// Arguments of `ffdkit sweep`.
#[derive(clap::Args, Debug)]
pub struct Args {
    /// The project file (TOML), optionally with a `[sweep]` table.
    pub project: PathBuf,
    /// Output folder, written as a whole; one run folder per alternative inside, `index.html`
    /// and `sweep.json`. Never a folder holding a file the project reads.
    #[arg(long)]
    pub out: PathBuf,
    /// Thresholds of the total elasticity to try, comma-separated (replaces the table's).
    #[arg(long, value_delimiter = ',', value_parser = |s: &str| ranges::TOTAL_ELASTICITY.parse(s))]
    pub total_elasticity: Vec<f64>,
    /// Thresholds of the uniform elasticity to try, comma-separated.
    #[arg(long, value_delimiter = ',', value_parser = |s: &str| ranges::UNIFORM_ELASTICITY.parse(s))]
    pub uniform_elasticity: Vec<f64>,
    /// Thresholds of the bending (radians) to try, comma-separated.
    #[arg(long, value_delimiter = ',', value_parser = |s: &str| ranges::BENDING.parse(s))]
    pub bending: Vec<f64>,
    /// With and/or without twist: `on`, `off` or `on,off`.
    #[arg(long, value_delimiter = ',', value_enum)]
    pub twist: Vec<OnOff>,
    /// Most Levenberg–Marquardt iterations per alternative (overrides the project).
    #[arg(long, value_parser = |s: &str| ranges::MAX_ITERATIONS.parse(s))]
    pub max_iterations: Option<usize>,
    /// Start every alternative from the flattened state (Exp. 2).
    #[arg(long)]
    pub from_flat: bool,
    /// Alternatives solved at once [1, 64]; default: the number of cores.
    #[arg(long, value_parser = |s: &str| ranges::JOBS.parse(s))]
    pub jobs: Option<usize>,
    /// Do not write each alternative's `report.html` (the index page is always written).
    #[arg(long)]
    pub no_reports: bool,
    /// Solve even when more than half of a correspondence's pairs lie far from their clouds.
    #[arg(long)]
    pub allow_far_pairs: bool,
}

/// `--twist`.
#[derive(clap::ValueEnum, Clone, Copy, Debug, PartialEq, Eq)]
pub enum OnOff {
    /// With twist.
    On,
    /// Without twist.
    Off,
}

/// Points per alternative kept for the distances between alternatives (every k-th point).
const DISTANCE_POINTS: usize = 200_000;
/// Thumbnail size in pixels.
const THUMBNAIL: (usize, usize) = (360, 240);

/// One alternative in `sweep.json`.
#[derive(Debug, Serialize)]
struct AlternativeSummary<'a> {
    name: &'a str,
    label: &'a str,
    total_elasticity: f64,
    uniform_elasticity: f64,
    bending: f64,
    twist: bool,
    mean_distance_initial: f64,
    mean_distance_final: f64,
    largest_length_change_pct: f64,
    overlaps_final: usize,
    iterations: usize,
    stop_reason: &'a str,
}

/// `sweep.json`.
#[derive(Debug, Serialize)]
struct SweepRecord<'a> {
    project: String,
    grid: &'a SweepGrid,
    alternatives: Vec<AlternativeSummary<'a>>,
    /// RMS distance between the restored points of alternatives `i` and `j` (input units).
    distances: &'a [Vec<f64>],
    /// Points per alternative the distances were measured on.
    distance_points: usize,
}

/// One solved alternative: its report and restored points (thinned to [`DISTANCE_POINTS`]).
struct Solved {
    report: Report,
    members: Vec<(String, Vec<Vec3>)>,
    seconds: f64,
}

/// The grid of this run: the table's axes replaced by the flags', or the default grid.
fn grid(args: &Args, project: &Project) -> SweepGrid {
    let flags = SweepGrid {
        total_elasticity: args.total_elasticity.clone(),
        uniform_elasticity: args.uniform_elasticity.clone(),
        bending: args.bending.clone(),
        twist: args.twist.iter().map(|t| *t == OnOff::On).collect(),
    };
    let table = project.sweep.clone().unwrap_or_default();
    let grid = table.overridden_by(&flags);
    if grid.is_empty() {
        SweepGrid::default_for(&project.parameters)
    } else {
        grid
    }
}

/// Every `step`-th point of each member, `step` chosen so that all members keep at most
/// [`DISTANCE_POINTS`] points together.
fn thin(members: Vec<(String, Vec<Vec3>)>) -> Vec<(String, Vec<Vec3>)> {
    let total: usize = members.iter().map(|(_, p)| p.len()).sum();
    let step = total.div_ceil(DISTANCE_POINTS).max(1);
    members
        .into_iter()
        .map(|(n, p)| (n, p.into_iter().step_by(step).collect()))
        .collect()
}

/// RMS distance between two alternatives' (same) points.
fn rms_between(a: &[(String, Vec<Vec3>)], b: &[(String, Vec<Vec3>)]) -> f64 {
    let (mut sum, mut n) = (0.0, 0usize);
    for ((_, p), (_, q)) in a.iter().zip(b) {
        for (x, y) in p.iter().zip(q) {
            sum += (x - y).norm_squared();
            n += 1;
        }
    }
    if n == 0 { 0.0 } else { (sum / n as f64).sqrt() }
}

/// The mean over alternatives of each (thinned) restored point.
fn mean_shape(solved: &[Solved]) -> Vec<Vec<Vec3>> {
    let first = &solved[0].members;
    first
        .iter()
        .enumerate()
        .map(|(m, (_, pts))| {
            (0..pts.len())
                .map(|k| {
                    solved.iter().map(|s| s.members[m].1[k]).sum::<Vec3>() / solved.len() as f64
                })
                .collect()
        })
        .collect()
}

/// A thumbnail of `members` from the shared camera `frame`, each point coloured by its
/// `scalars` (per member) through viridis over `range`, or by component when `None`.
fn thumbnail(
    members: &[(String, Vec<Vec3>)],
    scalars: Option<&[Vec<f64>]>,
    range: (f64, f64),
    frame: [Vec3; 2],
) -> anyhow::Result<Vec<u8>> {
    let items: Vec<Item> = members
        .iter()
        .enumerate()
        .map(|(i, (_, p))| Item {
            shape: Shape::Points(p),
            paint: match scalars {
                Some(s) => Paint::Scalar(&s[i]),
                None => Paint::Solid(render::palette(i)),
            },
        })
        .collect();
    let opts = RenderOptions {
        width: THUMBNAIL.0,
        height: THUMBNAIL.1,
        splat_radius: 0.8,
        frame: Some(frame),
        scalar_range: Some(range),
        ..RenderOptions::default()
    };
    let img = render::render(&items, &View::preset(render::Preset::ThreeQuarter), &opts)?;
    img.encode_png().context("encoding a thumbnail")
}

/// Solves one alternative from the shared setup and writes its run folder.
fn solve_one(
    alt: &Alternative,
    base: &Project,
    clouds: &ffdkit_rsffd::assembly::ProjectClouds,
    assembly: &Assembly,
    far_pairs: &[ffdkit_rsffd::assembly::pair_check::FarPairReport],
    from_flat: bool,
    dir: &std::path::Path,
) -> anyhow::Result<Solved> {
    let t = Instant::now();
    let stop = crate::signals::stop_flag();
    let project = Project {
        parameters: alt.parameters.clone(),
        ..base.clone()
    };
    let settings = assembly.solve_settings(&project.parameters);
    let t_solve = Instant::now();
    let outcome = assembly.run(from_flat, &project.parameters, &settings, |_| {
        if stop.load(Ordering::SeqCst) {
            ControlFlow::Break(())
        } else {
            ControlFlow::Continue(())
        }
    })?;
    if outcome.solution.stop_reason == AssemblyStop::Interrupted {
        return Err(crate::signals::Interrupted.into());
    }
    let solve_secs = t_solve.elapsed().as_secs_f64();
    std::fs::create_dir(dir).with_context(|| format!("{}: cannot create", dir.display()))?;
    let (report, members) = write_run(
        dir,
        &Run {
            project: &project,
            clouds,
            assembly,
            outcome: &outcome,
            far_pairs: far_pairs.to_vec(),
            gltf: false,
            setup: 0.0,
            solve: solve_secs,
        },
    )?;
    Ok(Solved {
        report,
        members: thin(members),
        seconds: t.elapsed().as_secs_f64(),
    })
}

/// Runs the sweep (module documentation).
pub fn run(args: Args) -> anyhow::Result<()> {
    let stop = crate::signals::stop_flag();
    let mut project = Project::load(&args.project)?;
    check_outputs(&project.inputs(), &[Output::Dir(&args.out, "--out")])?;
    let grid = grid(&args, &project);
    if let Some(m) = args.max_iterations {
        project.parameters.max_iterations = m;
    }
    let alternatives = grid
        .alternatives(&project.parameters)
        .with_context(|| format!("{}: the sweep's grid", args.project.display()))?;
    let folder = RunFolder::create(&args.out, "sweep")?;
    let t_setup = Instant::now();
    let (clouds, far_pairs) = read_checked_clouds(&project, args.allow_far_pairs)?;
    crate::signals::check(&stop)?;
    let assembly = setup(&project, &clouds)?;
    crate::signals::check(&stop)?;
    let jobs = args
        .jobs
        .unwrap_or_else(|| std::thread::available_parallelism().map_or(1, |n| n.get()))
        .min(alternatives.len());
    eprintln!(
        "ffdkit: set up {} pieces in {:.1} s; solving {} alternatives, {jobs} at a time \
         (Ctrl-C stops and writes nothing)",
        assembly.pieces.len(),
        t_setup.elapsed().as_secs_f64(),
        alternatives.len()
    );
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(jobs)
        .build()
        .context("starting the sweep's threads")?;
    let done = std::sync::atomic::AtomicUsize::new(0);
    let solved: Vec<Solved> = pool.install(|| {
        alternatives
            .par_iter()
            .map(|alt| {
                let s = solve_one(
                    alt,
                    &project,
                    &clouds,
                    &assembly,
                    &far_pairs,
                    args.from_flat,
                    &folder.path().join(&alt.name),
                )?;
                let k = done.fetch_add(1, Ordering::SeqCst) + 1;
                eprintln!(
                    "ffdkit: [{k}/{}] {} ({}): eps_reg {:.5} -> {:.5}, {} iterations ({}), {:.1} s",
                    alternatives.len(),
                    alt.name,
                    alt.label,
                    s.report.mean_distance_initial,
                    s.report.mean_distance_final,
                    s.report.iterations,
                    s.report.stop_reason,
                    s.seconds
                );
                Ok(s)
            })
            .collect::<anyhow::Result<Vec<Solved>>>()
    })?;
    crate::signals::check(&stop)?;

    let distances: Vec<Vec<f64>> = solved
        .iter()
        .map(|a| {
            solved
                .iter()
                .map(|b| rms_between(&a.members, &b.members))
                .collect()
        })
        .collect();
    let scanned = thin(assembly.deformed_members(&assembly.start(false, &project.parameters)?.0)?);
    let frame = std::iter::once(&scanned)
        .chain(solved.iter().map(|s| &s.members))
        .flat_map(|m| m.iter().flat_map(|(_, p)| p.iter()))
        .fold(
            [Vec3::repeat(f64::INFINITY), Vec3::repeat(f64::NEG_INFINITY)],
            |[lo, hi], p| [lo.inf(p), hi.sup(p)],
        );
    // Colour: each point's distance from the mean of all alternatives, one scale for all.
    let mean = mean_shape(&solved);
    let spread: Vec<Vec<Vec<f64>>> = solved
        .iter()
        .map(|s| {
            s.members
                .iter()
                .zip(&mean)
                .map(|((_, p), q)| p.iter().zip(q).map(|(a, b)| (a - b).norm()).collect())
                .collect()
        })
        .collect();
    let largest = spread
        .iter()
        .flatten()
        .flatten()
        .fold(0.0_f64, |m, &d| m.max(d));
    let range = (0.0, if largest > 0.0 { largest } else { 1.0 });
    let mut cards = Vec::with_capacity(solved.len());
    for ((alt, s), d) in alternatives.iter().zip(&solved).zip(&spread) {
        let dir = folder.path().join(&alt.name);
        if !args.no_reports {
            crate::report::write(&dir)?;
        }
        cards.push(AlternativeCard {
            name: alt.name.clone(),
            label: alt.label.clone(),
            report: s.report.clone(),
            thumbnail: thumbnail(&s.members, Some(d), range, frame)?,
            has_report: !args.no_reports,
        });
        crate::signals::check(&stop)?;
    }
    let record = SweepRecord {
        project: args.project.display().to_string(),
        grid: &grid,
        alternatives: alternatives
            .iter()
            .zip(&solved)
            .map(|(a, s)| AlternativeSummary {
                name: &a.name,
                label: &a.label,
                total_elasticity: a.parameters.total_elasticity,
                uniform_elasticity: a.parameters.uniform_elasticity,
                bending: a.parameters.bending,
                twist: a.parameters.twist,
                mean_distance_initial: s.report.mean_distance_initial,
                mean_distance_final: s.report.mean_distance_final,
                largest_length_change_pct: s
                    .report
                    .components
                    .iter()
                    .map(|c| c.length_change_pct.abs())
                    .fold(0.0, f64::max),
                overlaps_final: s.report.overlaps_final,
                iterations: s.report.iterations,
                stop_reason: &s.report.stop_reason,
            })
            .collect(),
        distances: &distances,
        distance_points: solved
            .first()
            .map_or(0, |s| s.members.iter().map(|(_, p)| p.len()).sum()),
    };
    let dir = folder.path();
    let html = page(
        &args.project.display().to_string(),
        &thumbnail(&scanned, None, range, frame)?,
        &cards,
        &distances,
        largest,
    );
    write_atomic(&dir.join("index.html"), |w| w.write_all(html.as_bytes()))?;
    let json = serde_json::to_string_pretty(&record)?;
    write_atomic(&dir.join("sweep.json"), |w| w.write_all(json.as_bytes()))?;
    crate::signals::check(&stop)?;
    let out = folder.commit()?;
    println!("alternative\teps_reg\tlargest length change %\toverlaps\titerations\tstop");
    for a in &record.alternatives {
        println!(
            "{}\t{:.6}\t{:.3}\t{}\t{}\t{}",
            a.name,
            a.mean_distance_final,
            a.largest_length_change_pct,
            a.overlaps_final,
            a.iterations,
            a.stop_reason
        );
    }
    eprintln!("ffdkit: sweep {}", out.join("index.html").display());
    Ok(())
}
