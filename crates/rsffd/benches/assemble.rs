//! The full synthetic boat (26 planks × 30 000 points): Exp. 1 (from the scanned state) and
//! Exp. 2 (from the flattened state), seconds per stage, iterations, final ε_reg and RMS to the
//! truth. One command:
//!
//! ```text
//! cargo bench -p ffdkit-rsffd --bench assemble
//! ```
//!
//! Stages as in `ffdkit assemble`: setup (project file, reading the clouds, ruled-surface fits,
//! embeddings), solve (Levenberg–Marquardt rounds with overlap detection), writing (every
//! deformed cloud as PLY), and ms per LM iteration. Exp. 1 runs with the analytic Jacobian and
//! again with the finite-difference one (`JacobianMode::Fd`); before them, one residual
//! evaluation and one Jacobian of each mode are timed at the scanned state (mean of
//! `CALLS`). A plain timed run rather than divan: one run of each experiment is the
//! measurement, and the solver's counts are part of it.

use std::ops::ControlFlow;
use std::path::Path;
use std::time::Instant;

use ffdkit_geom::io::write_cloud;
use ffdkit_geom::{PointCloud, Vec3};
use ffdkit_rsffd::assembly::problem::{AssemblyProblem, Evaluation, JacobianMode};
use ffdkit_rsffd::assembly::{Assembly, SolveSettings, read_clouds, solve};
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

/// Mean ms of one residual evaluation and of one Jacobian in each mode at the scanned state
/// (returned in the order Analytic, Fd).
fn per_call(dir: &Path) -> [f64; 2] {
    let project = Project::load(dir.join("project.toml")).expect("project");
    let clouds = read_clouds(&project).expect("clouds");
    let assembly = Assembly::setup(&project, &clouds).expect("setup");
    let (start, _) = assembly.start(false, &project.parameters).expect("start");
    let settings = assembly.solve_settings(&project.parameters);
    let stats = std::sync::Mutex::new(Evaluation::default());
    let weights = assembly.sets.iter().map(|s| vec![1.0; s.len()]).collect();
    let mut problem = AssemblyProblem::new(
        &assembly.pieces,
        &assembly.sets,
        weights,
        settings.constraints,
        settings.alignment,
        settings.twist,
        &stats,
    );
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
    let mut out = [0.0; 2];
    for (slot, mode) in [JacobianMode::Analytic, JacobianMode::Fd]
        .into_iter()
        .enumerate()
    {
        let mut p = AssemblyProblem::new(
            &assembly.pieces,
            &assembly.sets,
            assembly.sets.iter().map(|s| vec![1.0; s.len()]).collect(),
            settings.constraints,
            settings.alignment,
            settings.twist,
            &stats,
        )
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
        out[slot] = ms;
    }
    println!("{line}");
    out
}

/// Runs one experiment; `jacobian_ms` is the per-call Jacobian time of `mode` ([`per_call`]),
/// from which the Jacobian's share of the solve is estimated: one Jacobian per accepted step
/// (a history row whose best measures changed) and one per round.
fn experiment(dir: &Path, boat: &Boat, from_flat: bool, mode: JacobianMode, jacobian_ms: f64) {
    let t = Instant::now();
    let project = Project::load(dir.join("project.toml")).expect("project");
    let clouds = read_clouds(&project).expect("clouds");
    let assembly = Assembly::setup(&project, &clouds).expect("setup");
    let (start, violations) = assembly
        .start(from_flat, &project.parameters)
        .expect("start");
    let setup = t.elapsed().as_secs_f64();
    let t = Instant::now();
    let solution = solve(
        &assembly.pieces,
        &assembly.sets,
        start,
        &SolveSettings {
            jacobian: mode,
            ..assembly.solve_settings(&project.parameters)
        },
        |_| ControlFlow::Continue(()),
    )
    .expect("solve");
    let solve_secs = t.elapsed().as_secs_f64();
    let accepted = solution
        .history
        .windows(2)
        .filter(|w| {
            (w[0].mean_distance, w[0].constraint_cost) != (w[1].mean_distance, w[1].constraint_cost)
        })
        .count();
    let jacobians = accepted + solution.rounds;
    let share = jacobians as f64 * jacobian_ms / (1e3 * solve_secs);
    let t = Instant::now();
    let members = assembly.deformed_members(&solution.params).expect("deform");
    let out = dir.join(format!(
        "{}-{mode:?}",
        if from_flat { "exp2" } else { "exp1" }
    ));
    std::fs::create_dir_all(&out).expect("output dir");
    for (name, points) in &members {
        write_cloud(
            &out.join(format!("{name}.ply")),
            &PointCloud::from_positions(points.clone()),
        )
        .expect("write");
    }
    let writing = t.elapsed().as_secs_f64();
    println!(
        "{:<6} {:<8} setup {:6.2} s  solve {:6.2} s ({:5.1} ms/iteration)  writing {:5.2} s  \
         total {:6.2} s | {:4} iterations, ~{} Jacobians (~{:.0} % of the solve), {:2} rounds, {} | eps_reg {:.5} -> {:.5} m | overlaps \
         {} -> {} | RMS to truth {:.4} m{}",
        if from_flat { "Exp. 2" } else { "Exp. 1" },
        format!("{mode:?}"),
        setup,
        solve_secs,
        1e3 * solve_secs / solution.iterations.max(1) as f64,
        writing,
        setup + solve_secs + writing,
        solution.iterations,
        jacobians,
        100.0 * share,
        solution.rounds,
        solution.stop_reason,
        solution.initial.mean_distance,
        solution.last.mean_distance,
        solution.overlaps_initial,
        solution.overlaps_final,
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
    let [analytic, fd] = per_call(dir);
    experiment(dir, &boat, false, JacobianMode::Analytic, analytic);
    experiment(dir, &boat, false, JacobianMode::Fd, fd);
    experiment(dir, &boat, true, JacobianMode::Analytic, analytic);
}
