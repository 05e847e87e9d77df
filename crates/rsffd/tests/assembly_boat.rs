//! The paper's findings on a small synthetic boat [RS-FFD, Sect. 5.4–5.5, Table 2, Fig. 18a]:
//! 6 planks × 2 000 points, the whole chain (synth → project file → setup → solve → report).
//! Run in release mode (`cargo test -p ffdkit-rsffd --release --test assembly_boat`).

use std::ops::ControlFlow;
use std::path::Path;

use ffdkit_geom::Vec3;
use ffdkit_rsffd::assembly::report::{Report, Seconds};
use ffdkit_rsffd::assembly::{Assembly, read_clouds};
use ffdkit_rsffd::project::{Parameters, Project};
use ffdkit_synth::boat::{Boat, BoatOptions, synth_boat};

/// One run: its report and the RMS distance of its output to the truth.
struct Run {
    report: Report,
    truth_rms: f64,
}

fn boat(dir: &Path, planks: usize, points_per_plank: usize) -> Boat {
    seeded_boat(dir, planks, points_per_plank, 1)
}

fn seeded_boat(dir: &Path, planks: usize, points_per_plank: usize, seed: u64) -> Boat {
    let boat = synth_boat(&BoatOptions {
        planks,
        points_per_plank,
        seed,
        ..BoatOptions::default()
    })
    .unwrap();
    boat.write(dir).unwrap();
    boat
}

fn rms(a: &[(String, Vec<Vec3>)], boat: &Boat) -> f64 {
    let (mut sum, mut n) = (0.0, 0);
    for (name, points) in a {
        let plank = boat.planks.iter().find(|p| &p.name == name).unwrap();
        for (p, q) in points.iter().zip(&plank.truth) {
            sum += (p - q).norm_squared();
            n += 1;
        }
    }
    (sum / n as f64).sqrt()
}

fn run(dir: &Path, boat: &Boat, from_flat: bool) -> Run {
    run_with(dir, boat, from_flat, |_| {})
}

/// [`run`] with the project's parameters changed by `tweak` first.
fn run_with(dir: &Path, boat: &Boat, from_flat: bool, tweak: impl Fn(&mut Parameters)) -> Run {
    let mut project = Project::load(dir.join("project.toml")).unwrap();
    tweak(&mut project.parameters);
    let clouds = read_clouds(&project).unwrap();
    let assembly = Assembly::setup(&project, &clouds).unwrap();
    let outcome = assembly
        .run(
            from_flat,
            &project.parameters,
            &assembly.solve_settings(&project.parameters),
            |_| ControlFlow::Continue(()),
        )
        .unwrap();
    let truth_rms = rms(
        &assembly.deformed_members(&outcome.solution.params).unwrap(),
        boat,
    );
    let report = Report::new(
        &assembly,
        &outcome,
        &project.path,
        &project.parameters,
        Seconds::default(),
    )
    .unwrap();
    // `report.json` reads back as the same typed record.
    let json = serde_json::to_string(&report).unwrap();
    assert_eq!(serde_json::from_str::<Report>(&json).unwrap(), report);
    Run { report, truth_rms }
}

/// RMS distance of the as-scanned state to the truth.
fn rms_scanned(boat: &Boat) -> f64 {
    let scanned: Vec<(String, Vec<Vec3>)> = boat
        .planks
        .iter()
        .map(|p| (p.name.clone(), p.scanned.clone()))
        .collect();
    rms(&scanned, boat)
}

fn largest_length_change(r: &Report) -> f64 {
    r.components
        .iter()
        .map(|c| c.length_change_pct.abs())
        .fold(0.0, f64::max)
}

/// Exp. 1's findings [RS-FFD, Sect. 5.4]: converged, ε_reg down by 80 %, every timber within the
/// ±0.5 % length band, overlaps not increased, closer to the truth than the scanned state.
fn assert_exp1_findings(run: &Run, rms_scanned: f64) {
    let r = &run.report;
    assert!(r.converged, "Exp. 1 stopped by {}", r.stop_reason);
    assert!(
        r.mean_distance_final <= 0.2 * r.mean_distance_initial,
        "Exp. 1: eps_reg {} -> {} (must fall by 80 %)",
        r.mean_distance_initial,
        r.mean_distance_final
    );
    assert!(largest_length_change(r) <= 0.5, "{:?}", r.components);
    assert!(r.overlaps_final <= r.overlaps_initial);
    assert!(
        run.truth_rms < rms_scanned,
        "RMS to truth {rms_scanned} -> {}",
        run.truth_rms
    );
}

#[test]
fn the_papers_findings_hold_on_a_small_boat() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path();
    let boat = boat(dir, 6, 2000);
    let rms_scanned = rms_scanned(&boat);

    // Exp. 1: from the scanned state.
    let exp1 = run(dir, &boat, false);
    let r1 = &exp1.report;
    assert_exp1_findings(&exp1, rms_scanned);

    // Exp. 2: from the flattened state; the constraints hold, eps_reg is reported.
    let exp2 = run(dir, &boat, true);
    let r2 = &exp2.report;
    assert!(r2.converged, "Exp. 2 stopped by {}", r2.stop_reason);
    assert!(r2.from_flat && r2.flat_violations.is_empty());
    assert!(largest_length_change(r2) <= 0.5, "{:?}", r2.components);
    assert!(r2.mean_distance_final < 0.2 * r2.mean_distance_initial);
    eprintln!(
        "eps_reg final: Exp. 1 {:.5}, Exp. 2 {:.5}",
        r1.mean_distance_final, r2.mean_distance_final
    );

    // No twist (plain B-spline FFD, Fig. 18a): clearly worse than Exp. 1.
    let no_twist = run_with(dir, &boat, false, |p| p.twist = false);
    assert!(
        no_twist.report.mean_distance_final > 1.1 * r1.mean_distance_final,
        "no twist {} vs {}",
        no_twist.report.mean_distance_final,
        r1.mean_distance_final
    );

    // No constraints: the pairs are met more closely, but the solution is not determined by
    // them and drifts away from the truth [RS-FFD, Sect. 5.5, Fig. 17].
    let free = run_with(dir, &boat, false, |p| p.constraints = false);
    assert!(free.report.mean_distance_final < r1.mean_distance_final);
    assert!(
        free.truth_rms > 2.0 * exp1.truth_rms,
        "without constraints {} vs {}",
        free.truth_rms,
        exp1.truth_rms
    );
    assert!(largest_length_change(&free.report) > largest_length_change(r1));
}

/// The total-elasticity term's own steepness (`total_sigmoid_a`, default 10 000) against the
/// paper's literal one (`= sigmoid_a = 100`, `a ξ_th = 0.5`: a linear penalty inside the band
/// that holds every length at its scanned value). On a wider boat (14 planks, 5 strakes) the
/// literal form leaves the planks' stretches in, the misfit accumulates strake by strake and
/// Exp. 1 ends farther from the truth than it started (0.051 → 0.069 m); the steep one undoes
/// the stretches within the band and comes closer (→ 0.038 m).
#[test]
fn a_steep_total_elasticity_term_lets_exp1_approach_the_truth() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path();
    let boat = boat(dir, 14, 500);
    let rms_scanned = rms_scanned(&boat);

    let steep = run(dir, &boat, false);
    let r = &steep.report;
    assert_exp1_findings(&steep, rms_scanned);
    // Lengths do move (stretches of up to 0.2 % are undone), inside the band.
    assert!(largest_length_change(r) > 0.05, "{:?}", r.components);

    let literal = run_with(dir, &boat, false, |p| {
        p.total_sigmoid_a = p.sigmoid_a;
    });
    assert!(
        literal.truth_rms > steep.truth_rms,
        "literal {} vs steep {}",
        literal.truth_rms,
        steep.truth_rms
    );
    assert!(largest_length_change(&literal.report) < 0.05);
}

/// The paper's Table 2 contrast [RS-FFD, Sect. 5.5]: its correspondences were picked by hand, and
/// without the constraints "the slight difference or number of corresponding points would cause
/// the overall balance to be lost" — timbers stretch beyond the ±0.5 % band to meet imprecise
/// pairs, while with the constraints every timber stays within it. Modelled here by a 1 cm
/// picking error on every hole position (manual picking on a scan is off by millimetres to a few
/// centimetres); at the default 0.5 mm the unconstrained lengths have no reason to leave the band.
/// (ε_reg cannot fall by 80 % at this noise: even a perfect assembly keeps the picking error.)
#[test]
fn without_constraints_hand_picked_pairs_stretch_timbers_beyond_the_band() {
    for seed in [1, 2] {
        let tmp = tempfile::tempdir().unwrap();
        let dir = tmp.path();
        let boat = synth_boat(&BoatOptions {
            planks: 6,
            points_per_plank: 2000,
            pair_noise: 0.01,
            seed,
            ..BoatOptions::default()
        })
        .unwrap();
        boat.write(dir).unwrap();
        let constrained = run(dir, &boat, false);
        let free = run_with(dir, &boat, false, |p| p.constraints = false);
        let (c, f) = (
            largest_length_change(&constrained.report),
            largest_length_change(&free.report),
        );
        assert!(c <= 0.5, "seed {seed}: constrained length change {c} %");
        assert!(
            f > 0.5,
            "seed {seed}: unconstrained length change only {f} %"
        );
    }
}

#[test]
fn pieces_that_interpenetrate_at_the_start_are_resolved_and_the_penalty_is_exercised() {
    // Eight planks as scanned: neighbours cross each other along their seams at the start
    // (39 pairs flagged). The assembly resolves most of them. The penalty of Eq. 12 (p = 5)
    // weighs the flagged pairs, so the solution differs from p = 1 (flags detected, not
    // weighed); on this boat both end with few flags (measured: 8 with p = 5, 4 with p = 1), so
    // it is closing the gaps, not the penalty, that resolves them here.
    let tmp = tempfile::tempdir().unwrap();
    let boat = seeded_boat(tmp.path(), 8, 3000, 0);
    let penalised = run(tmp.path(), &boat, false);
    let plain = run_with(tmp.path(), &boat, false, |p| p.penalty = 1.0);
    for (name, r) in [("p = 5", &penalised.report), ("p = 1", &plain.report)] {
        assert!(
            r.overlaps_initial >= 20,
            "{name}: {} flagged at the start",
            r.overlaps_initial
        );
        assert!(
            3 * r.overlaps_final <= r.overlaps_initial,
            "{name}: {} -> {}",
            r.overlaps_initial,
            r.overlaps_final
        );
    }
    let (a, b) = (
        penalised.report.mean_distance_final,
        plain.report.mean_distance_final,
    );
    assert!(
        (a - b).abs() > 1e-6 * a,
        "the penalty changed nothing: eps_reg {a} and {b}"
    );
}
