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
//! deformed cloud as PLY). Target (issue 4): Exp. 1 ≤ 30 s on a 2-core machine. A plain timed
//! run rather than divan: one run of each experiment is the measurement, and the solver's
//! counts are part of it.

use std::ops::ControlFlow;
use std::path::Path;
use std::time::Instant;

use ffdkit_geom::io::write_cloud;
use ffdkit_geom::{PointCloud, Vec3};
use ffdkit_rsffd::assembly::{Assembly, read_clouds, solve};
use ffdkit_rsffd::project::Project;
use ffdkit_rsffd::synth::boat::{Boat, BoatOptions, synth_boat};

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

fn experiment(dir: &Path, boat: &Boat, from_flat: bool) {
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
        &assembly.solve_settings(&project.parameters),
        |_| ControlFlow::Continue(()),
    )
    .expect("solve");
    let solve_secs = t.elapsed().as_secs_f64();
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
    println!(
        "{:<6} setup {:6.2} s  solve {:6.2} s  writing {:5.2} s  total {:6.2} s | {:4} iterations, \
         {:2} rounds, {} | eps_reg {:.5} -> {:.5} m | overlaps {} -> {} | RMS to truth {:.4} m{}",
        if from_flat { "Exp. 2" } else { "Exp. 1" },
        setup,
        solve_secs,
        writing,
        setup + solve_secs + writing,
        solution.iterations,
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
    experiment(dir, &boat, false);
    experiment(dir, &boat, true);
}
