//! The full synthetic boat (26 planks × 30 000 points): Exp. 1 (from the scanned state) and
//! Exp. 2 (from the flattened state). One command:
//!
//! ```text
//! cargo bench -p ffdkit-rsffd --bench assemble
//! ```
//!
//! Per experiment: seconds per stage as in `ffdkit assemble` (setup: project file, reading the
//! clouds, the pair checks, ruled-surface fits, embeddings, the start state; each printed too;
//! solve: Levenberg–Marquardt rounds with overlap
//! detection; writing: every deformed cloud as PLY), iterations, rounds and ms per LM
//! iteration; the shares of the solve measured by the solver itself
//! (`assembly::solve::SolveTimings`: overlap detection, Jacobians, residuals, the LM step);
//! and the answer: ε_reg, the largest length change, overlaps, RMS to the truth. Before them,
//! one residual evaluation and one Jacobian of each mode (analytic, finite differences) are
//! timed at the scanned state (mean of `CALLS`). A plain timed run rather than divan: one run
//! of each experiment is the measurement, and the solver's counts are part of it.
//! `scripts/bench_assemble.sh` compares two `ffdkit` binaries on the whole process.

use std::ops::ControlFlow;
use std::path::Path;
use std::time::{Duration, Instant};

use ffdkit_geom::io::write_cloud;
use ffdkit_geom::{PointCloud, Vec3};
use ffdkit_rsffd::assembly::pair_check::check_project;
use ffdkit_rsffd::assembly::problem::{AssemblyProblem, Evaluation, JacobianMode};
use ffdkit_rsffd::assembly::{Assembly, read_clouds, solve};
use ffdkit_rsffd::deform::DeformedModel;
use ffdkit_rsffd::lm::{LeastSquaresProblem, SparseJacobian};
use ffdkit_rsffd::project::Project;
use ffdkit_synth::boat::{Boat, BoatOptions, synth_boat};

fn rms_to_truth(members: &[(String, Vec<Vec3>)], boat: &Boat) -> f64 {
    let (mut sum, mut n) = (0.0, 0usize);
    for (name, points) in members {
        let plank = boat.planks.iter().find(|p| &p.name == name).expect("plank");
        for (p, q) in points.iter().zip(&plank.truth) {
            sum += (p - q).norm_squared();
            n += 1;
        }
    }
    (sum / n as f64).sqrt()
}

/// Calls per timed evaluation in [`per_call`].
const CALLS: u32 = 20;

/// Prints the mean ms of one residual evaluation and of one Jacobian in each mode at the
/// scanned state.
fn per_call(dir: &Path) {
    let project = Project::load(dir.join("project.toml")).expect("project");
    let clouds = read_clouds(&project).expect("clouds");
    let assembly = Assembly::setup(&project, &clouds).expect("setup");
    let (start, _) = assembly.start(false, &project.parameters).expect("start");
    let settings = assembly.solve_settings(&project.parameters);
    let stats = std::sync::Mutex::new(Evaluation::default());
    let mut problem =
        AssemblyProblem::unweighted(&assembly.pieces, &assembly.sets, &settings, &stats);
    let x = problem.layout(&start);
    let mut r = vec![0.0; problem.num_residuals()];
    let t = Instant::now();
    for _ in 0..CALLS {
        problem.residuals(&x, &mut r);
    }
    let residual_ms = t.elapsed().as_secs_f64() * 1e3 / f64::from(CALLS);
    let mut line = format!(
        "per call at the scanned state ({} residuals, {} parameters): residuals {residual_ms:.2} ms",
        problem.num_residuals(),
        problem.num_params()
    );
    for mode in [JacobianMode::Analytic, JacobianMode::Fd] {
        let mut p =
            AssemblyProblem::unweighted(&assembly.pieces, &assembly.sets, &settings, &stats)
                .with_jacobian(mode);
        p.residuals(&x, &mut r);
        let mut jac = SparseJacobian::new(p.num_residuals(), p.num_params());
        let t = Instant::now();
        for _ in 0..CALLS {
            jac.clear();
            p.jacobian(&x, &mut jac);
        }
        let ms = t.elapsed().as_secs_f64() * 1e3 / f64::from(CALLS);
        line += &format!(" | Jacobian {mode:?} {ms:.2} ms");
    }
    println!("{line}");
}

/// Percentage of `part` in `whole`.
fn pct(part: Duration, whole: Duration) -> f64 {
    100.0 * part.as_secs_f64() / whole.as_secs_f64().max(f64::MIN_POSITIVE)
}

/// Runs one experiment and prints its stages, the shares of the solve (from the solver's own
/// `SolveTimings`) and its answer: ε_reg, the largest length change, overlaps, RMS to truth.
fn experiment(dir: &Path, boat: &Boat, from_flat: bool) {
    let t = Instant::now();
    let project = Project::load(dir.join("project.toml")).expect("project");
    let clouds = read_clouds(&project).expect("clouds");
    let reading = t.elapsed().as_secs_f64();
    let stage = Instant::now();
    let far = check_project(&project, &clouds)
        .iter()
        .map(|(_, c)| c.far_pairs)
        .sum::<usize>();
    let checking = stage.elapsed().as_secs_f64();
    let stage = Instant::now();
    let assembly = Assembly::setup(&project, &clouds).expect("setup");
    let pieces = stage.elapsed().as_secs_f64();
    let stage = Instant::now();
    let (start, violations) = assembly
        .start(from_flat, &project.parameters)
        .expect("start");
    let starting = stage.elapsed().as_secs_f64();
    let setup = t.elapsed().as_secs_f64();
    let solution = solve(
        &assembly.pieces,
        &assembly.sets,
        start.clone(),
        &assembly.solve_settings(&project.parameters),
        |_| ControlFlow::Continue(()),
    )
    .expect("solve");
    let t = Instant::now();
    let members = assembly.deformed_members(&solution.params).expect("deform");
    let out = dir.join(if from_flat { "exp2" } else { "exp1" });
    std::fs::create_dir_all(&out).expect("output dir");
    for (name, points) in &members {
        write_cloud(
            &out.join(format!("{name}.ply")),
            &PointCloud::from_positions(points.clone()),
        )
        .expect("write");
    }
    let writing = t.elapsed().as_secs_f64();
    let largest_length_change = assembly
        .pieces
        .iter()
        .zip(&solution.params)
        .map(|(piece, p)| {
            let length = DeformedModel::new(&piece.ruled, p).expect("final").length();
            100.0 * (length / piece.constraints.rest_length() - 1.0).abs()
        })
        .fold(0.0, f64::max);
    let rms_start = rms_to_truth(&assembly.deformed_members(&start).expect("start"), boat);
    let timings = &solution.timings;
    let calls = &timings.calls;
    let solve_secs = timings.total.as_secs_f64();
    let name = if from_flat { "Exp. 2" } else { "Exp. 1" };
    println!(
        "{name}: setup {setup:.2} s  solve {solve_secs:.2} s  writing {writing:.2} s  total \
         {:.2} s | {} iterations, {} rounds, {:.1} ms per iteration, {}",
        setup + solve_secs + writing,
        solution.iterations,
        solution.rounds,
        1e3 * solve_secs / solution.iterations.max(1) as f64,
        solution.stop_reason,
    );
    println!(
        "{name}: setup stages: project and clouds {reading:.2} s, pair checks {checking:.2} s \
         ({far} far pairs), pieces (fits, embeddings) and pairs {pieces:.2} s, start {starting:.2} s"
    );
    println!(
        "{name}: solve shares: overlap detection {:.0} % ({} detections, {:.0} ms each), \
         Jacobian {:.0} % ({} calls, {:.1} ms each), residuals {:.0} % ({} calls, {:.1} ms each), \
         LM step {:.0} %",
        pct(timings.overlap, timings.total),
        solution.rounds + 1,
        1e3 * timings.overlap.as_secs_f64() / (solution.rounds + 1) as f64,
        pct(calls.jacobian, timings.total),
        calls.jacobian_calls,
        1e3 * calls.jacobian.as_secs_f64() / calls.jacobian_calls.max(1) as f64,
        pct(calls.residuals, timings.total),
        calls.residual_calls,
        1e3 * calls.residuals.as_secs_f64() / calls.residual_calls.max(1) as f64,
        pct(timings.step(), timings.total),
    );
    println!(
        "{name}: eps_reg {:.5} -> {:.5} m | largest length change {:.3} % | overlaps {} -> {} | \
         RMS to truth {:.4} -> {:.4} m{}",
        solution.initial.mean_distance,
        solution.last.mean_distance,
        largest_length_change,
        solution.overlaps_initial,
        solution.overlaps_final,
        rms_start,
        rms_to_truth(&members, boat),
        if violations.is_empty() {
            String::new()
        } else {
            format!(" | flat state out of range: {}", violations.join(", "))
        }
    );
}

fn main() {
    // `cargo bench` passes `--bench`; nothing to parse.
    let tmp = tempfile::tempdir().expect("temp dir");
    let dir = tmp.path();
    let t = Instant::now();
    let boat = synth_boat(&BoatOptions::default()).expect("boat");
    boat.write(dir).expect("write boat");
    let scanned: Vec<(String, Vec<Vec3>)> = boat
        .planks
        .iter()
        .map(|p| (p.name.clone(), p.scanned.clone()))
        .collect();
    println!(
        "synthetic boat: {} planks × {} points, {} correspondences, written in {:.2} s; \
         RMS scanned to truth {:.4} m",
        boat.planks.len(),
        BoatOptions::default().points_per_plank,
        boat.correspondences.len(),
        t.elapsed().as_secs_f64(),
        rms_to_truth(&scanned, &boat)
    );
    per_call(dir);
    experiment(dir, &boat, false);
    experiment(dir, &boat, true);
}
