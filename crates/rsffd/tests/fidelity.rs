//! How close a restoration comes to the boat as built, on two differently shaped boats of the
//! fidelity study (docs/fidelity.md, `ffdkit_synth::fidelity::study_boats`): "round" (8
//! planks, 3 strakes, round sections) and "punt" (10 planks, 5 strakes, flat bottom, twists ×2).
//! Run in release mode (`cargo test -p ffdkit-rsffd --release --test fidelity`; 155 s on
//! the shared 2-core machine while other jobs ran).
//!
//! With the constraints on (the defaults, Table 1's thresholds), on each boat: the shape error
//! (RMS to the truth after the best rigid alignment, the gauge-free measure of
//! `ffdkit_synth::fidelity`) falls at least as far as measured less a margin of 5 points;
//! ε_reg ends at most 1.3× the truth's own; every timber stays within its ±0.5 % band;
//! without twist ε_reg ends higher (Fig. 18a): clearly on "round" (measured 1.14×, asserted
//! more than 1.08×), barely on "punt" (1.03×, asserted more than 1×; 1.12× before the skeleton's
//! inputs were thinned by a grid instead of a seeded draw — the contrast there rests on how the
//! timbers were fitted, docs/fidelity.md); with a 1 cm picking error on the pairs the unconstrained timbers leave the
//! band (measured 6.4 % and 3.1 %, asserted more than 1 %) while the constrained ones stay in
//! it (Table 2). And the study's trade-off: a looser bending threshold (0.1) brings precisely
//! picked pairs (0.5 mm) much closer (measured 1.4× and 1.9× less shape error, asserted more
//! than 1.2×), but on the round hull with 3 mm pairs it ends far from the boat (measured 3.6×
//! the defaults' error, asserted more than 1.5×): why the default stays at Table 1's 0.05.
//!
//! A 50 % fall of the shape error is not reached at the defaults: "round" 48 %, "punt" 2 %
//! (docs/fidelity.md says what limits them); the test holds the measured values. And it is not
//! the solver's local minima that stop it: on "round", the objective of Eq. 22 at the boat as
//! built is far above what the solver finds (measured 142×, asserted more than 20×), nearly all
//! of it the constraint terms (99.4 %, asserted more than 90 %), and started at the truth the
//! solver leaves it for the state it reaches from the scan (17.0 against 17.2 mm; cost 2.78e-3
//! against 2.74e-3, asserted within 10 %).

use std::path::Path;

use ffdkit_rsffd::project::Parameters;
use ffdkit_synth::boat::{Boat, BoatOptions, synth_boat};
use ffdkit_synth::fidelity::{Restoration, RunSpec, Start, restore, study_boats};

/// Margin on the measured fall of the shape error, in fractions (5 points).
const MARGIN: f64 = 0.05;

fn written(dir: &Path, options: &BoatOptions) -> Boat {
    let boat = synth_boat(options).unwrap();
    boat.write(dir).unwrap();
    boat
}

/// The boat of `options` with a picking error of `pair_noise` on every pair end, written in
/// `dir`, restored as each of `specs` says.
fn twin_runs(
    dir: &Path,
    options: &BoatOptions,
    pair_noise: f64,
    specs: [RunSpec; 2],
) -> (Restoration, Restoration) {
    let boat = written(
        dir,
        &BoatOptions {
            pair_noise,
            ..options.clone()
        },
    );
    let [a, b] = specs.map(|s| restore(&boat, dir, &s).unwrap());
    (a, b)
}

fn with(f: impl Fn(&mut Parameters)) -> RunSpec {
    let mut p = Parameters::default();
    f(&mut p);
    RunSpec::exp1(p)
}

fn show(boat: &str, run: &str, r: &Restoration) {
    eprintln!(
        "{boat} {run}: eps {:.4} -> {:.4} (truth {:.4}), shape {:.1} -> {:.1} mm ({:+.0} %), \
         raw {:.1} -> {:.1} mm, |dL| {:.2} %",
        r.eps_initial,
        r.eps_final,
        r.eps_truth,
        1e3 * r.rms_scanned_aligned,
        1e3 * r.rms_aligned,
        -100.0 * r.shape_gain(),
        1e3 * r.rms_scanned,
        1e3 * r.rms,
        r.largest_length_change_pct
    );
}

/// The findings on one study boat; `measured_gain` is the fall of its shape error measured
/// with the defaults; `loose_fails_at_3mm`: whether to check that the looser bending ends far
/// from the boat at a 3 mm picking error.
fn findings_hold(name: &str, measured_gain: f64, no_twist_ratio: f64, loose_fails_at_3mm: bool) {
    let study = study_boats().into_iter().find(|b| b.name == name).unwrap();
    let tmp = tempfile::tempdir().unwrap();
    let boat = written(tmp.path(), &study.options);

    let restored = restore(&boat, tmp.path(), &RunSpec::exp1(Parameters::default())).unwrap();
    show(name, "defaults", &restored);
    assert!(
        restored.shape_gain() >= measured_gain - MARGIN,
        "{name}: shape error fell by {:.3}, measured {measured_gain}",
        restored.shape_gain()
    );
    assert!(
        restored.eps_final <= 1.3 * restored.eps_truth,
        "{name}: eps_reg {} against the truth's own {}",
        restored.eps_final,
        restored.eps_truth
    );
    assert!(
        restored.largest_length_change_pct <= 0.5,
        "{name}: a timber changed length by {} %",
        restored.largest_length_change_pct
    );

    // Table 1's bending threshold holds the timbers to their scanned bends: a looser one lets
    // precisely picked pairs undo them.
    let loose = restore(&boat, tmp.path(), &with(|p| p.bending = 0.1)).unwrap();
    show(name, "bending 0.1", &loose);
    assert!(
        restored.rms_aligned > 1.2 * loose.rms_aligned,
        "{name}: bending 0.1 {} mm against the default's {} mm",
        loose.rms_aligned,
        restored.rms_aligned
    );

    // Without twist (plain B-spline FFD, Fig. 18a): worse.
    let no_twist = restore(&boat, tmp.path(), &with(|p| p.twist = false)).unwrap();
    show(name, "no twist", &no_twist);
    assert!(
        no_twist.eps_final > no_twist_ratio * restored.eps_final,
        "{name}: eps_reg without twist {} against {}",
        no_twist.eps_final,
        restored.eps_final
    );

    // Hand-picked pairs (1 cm): unconstrained timbers leave the band (Table 2).
    let (constrained, free) = twin_runs(
        &tmp.path().join("1cm"),
        &study.options,
        0.01,
        [
            RunSpec::exp1(Parameters::default()),
            with(|p| p.constraints = false),
        ],
    );
    show(name, "1 cm pairs, constraints", &constrained);
    show(name, "1 cm pairs, no constraints", &free);
    assert!(constrained.largest_length_change_pct <= 0.5);
    assert!(
        free.largest_length_change_pct > 1.0,
        "{name}: unconstrained length change only {} %",
        free.largest_length_change_pct
    );

    // With 3 mm pairs the looser bending fits the picking error instead.
    if loose_fails_at_3mm {
        let (tight, loose) = twin_runs(
            &tmp.path().join("3mm"),
            &study.options,
            0.003,
            [
                RunSpec::exp1(Parameters::default()),
                with(|p| p.bending = 0.1),
            ],
        );
        show(name, "3 mm pairs, defaults", &tight);
        show(name, "3 mm pairs, bending 0.1", &loose);
        assert!(
            loose.rms_aligned > 1.5 * tight.rms_aligned,
            "{name}, 3 mm pairs: bending 0.1 {} mm against the default's {} mm",
            loose.rms_aligned,
            tight.rms_aligned
        );
    }
}

#[test]
fn the_findings_hold_on_a_round_hull() {
    findings_hold("round", 0.48, 1.08, true);
}

#[test]
fn the_findings_hold_on_a_flat_bottomed_hull() {
    findings_hold("punt", 0.02, 1.0, false);
}

#[test]
fn started_at_the_truth_the_solver_leaves_it_for_the_state_it_reaches_from_the_scan() {
    let study = study_boats()
        .into_iter()
        .find(|b| b.name == "round")
        .unwrap();
    let tmp = tempfile::tempdir().unwrap();
    let boat = written(tmp.path(), &study.options);
    let scanned = restore(&boat, tmp.path(), &RunSpec::exp1(Parameters::default())).unwrap();
    let truth = RunSpec {
        start: Start::Truth,
        ..RunSpec::exp1(Parameters::default())
    };
    let from_truth = restore(&boat, tmp.path(), &truth).unwrap();
    show("round", "defaults", &scanned);
    show("round", "from the truth", &from_truth);
    // The run from the truth starts at P*_q: its first ε_reg is the truth's own.
    assert!(
        (from_truth.eps_initial - from_truth.eps_truth).abs() <= 1e-9 * from_truth.eps_truth,
        "start {} against the truth's own {}",
        from_truth.eps_initial,
        from_truth.eps_truth
    );
    // The boat as built is no minimum of the objective: its constraint terms (measured from the
    // scanned state) charge the distortion's undoing far more than the gaps cost.
    let (found, at_truth) = (scanned.cost, scanned.cost_truth);
    assert!(
        at_truth.total() > 20.0 * found.total(),
        "cost at the truth {at_truth:?} against the solution's {found:?}"
    );
    assert!(at_truth.constraints > 0.9 * at_truth.total());
    // From the truth the solver goes back to (about) the same cost and no closer shape.
    assert!(
        (from_truth.cost.total() - found.total()).abs() <= 0.1 * found.total(),
        "from the truth {:?}, from the scan {found:?}",
        from_truth.cost
    );
    assert!(
        from_truth.rms_aligned > 0.9 * scanned.rms_aligned,
        "from the truth {} m, from the scan {} m",
        from_truth.rms_aligned,
        scanned.rms_aligned
    );
    assert!(from_truth.rms_aligned > 0.5 * from_truth.rms_scanned_aligned);
}
