//! The fidelity study of docs/fidelity.md: what limits how close a restoration comes to the
//! boat as built. Run with
//!
//! ```text
//! cargo run --release -p ffdkit-synth --example fidelity -- --out DIR [--full] [--boat NAME]
//! ```
//!
//! Writes `DIR/fidelity.md` (the tables; also printed as they are made) and leaves nothing
//! else behind: each boat is generated into a temporary folder under DIR and removed. The study
//! boats are small (3–4 k points a plank, minutes in all); `--full` adds the 26 × 30 k boat of
//! `ffdkit synth boat` for the defaults and the chosen control points only. `--boat NAME` runs
//! one boat of the study; `--variant TEXT` (repeatable) only the runs whose label contains it;
//! `--pair-noise X` another picking error.
//!
//! Each study boat also gets a "Local minima" table: the defaults from other starts (flat,
//! perturbed, the truth itself), coarse to fine, and the multi-start that keeps the lowest
//! cost, with the solver's objective at the end and at the truth (docs/fidelity.md).

use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use ffdkit_rsffd::constraints::ConstraintWeights;
use ffdkit_rsffd::project::Parameters;
use ffdkit_synth::boat::{BoatOptions, synth_boat};
use ffdkit_synth::fidelity::{Cost, Restoration, RunSpec, Start, restore, study_boats};

/// A variant of the run: its label and how it differs from the defaults.
struct Variant {
    label: &'static str,
    spec: RunSpec,
}

fn variants(last_plank: &str) -> Vec<Variant> {
    let d = Parameters::default();
    let with = |f: &dyn Fn(&mut Parameters)| {
        let mut p = d.clone();
        f(&mut p);
        RunSpec::exp1(p)
    };
    let mut v = vec![
        Variant {
            label: "defaults",
            spec: RunSpec::exp1(d.clone()),
        },
        Variant {
            label: "bending θ_th 0.1",
            spec: with(&|p| p.bending = 0.1),
        },
        Variant {
            label: "bending θ_th 0.1, control_points = 6",
            spec: with(&|p| {
                p.bending = 0.1;
                p.control_points = 6;
            }),
        },
    ];
    for (label, n) in [
        ("control_points = 5", 5),
        ("control_points = 6", 6),
        ("control_points = 8", 8),
    ] {
        v.push(Variant {
            label,
            spec: with(&|p| p.control_points = n),
        });
    }
    v.extend([
        Variant {
            label: "Exp. 2: from the flat state",
            spec: RunSpec {
                start: Start::Flat,
                ..RunSpec::exp1(d.clone())
            },
        },
        Variant {
            label: "one overlap round",
            spec: RunSpec {
                max_rounds: Some(1),
                ..RunSpec::exp1(d.clone())
            },
        },
        Variant {
            label: "no overlap detection",
            spec: with(&|p| p.overlap = false),
        },
        Variant {
            label: "bending θ_th 0.025",
            spec: with(&|p| p.bending = 0.025),
        },
        Variant {
            label: "bending θ_th 0.2",
            spec: with(&|p| p.bending = 0.2),
        },
        Variant {
            label: "uniform ζ_th 0.02",
            spec: with(&|p| p.uniform_elasticity = 0.02),
        },
        Variant {
            label: "sigmoid a 50",
            spec: with(&|p| p.sigmoid_a = 50.0),
        },
        Variant {
            label: "sigmoid a 300",
            spec: with(&|p| p.sigmoid_a = 300.0),
        },
        Variant {
            label: "sigmoid a 1000",
            spec: with(&|p| p.sigmoid_a = 1000.0),
        },
        Variant {
            label: "no bending term (w_bnd = 0)",
            spec: with(&|p| p.weights.bending = 0.0),
        },
        Variant {
            label: "no uniform term (w_uel = 0)",
            spec: with(&|p| p.weights.uniform = 0.0),
        },
        Variant {
            label: "weights ×10",
            spec: with(&|p| {
                p.weights.total = 10.0;
                p.weights.uniform = 10.0;
                p.weights.bending = 10.0;
            }),
        },
        Variant {
            label: "total_sigmoid_a 100 (Table 1 literal)",
            spec: with(&|p| p.total_sigmoid_a = p.sigmoid_a),
        },
        Variant {
            label: "gauge: the last plank (a sheer plank) held",
            spec: RunSpec {
                gauge: Some(last_plank.to_string()),
                ..RunSpec::exp1(d.clone())
            },
        },
        Variant {
            label: "no twist (Fig. 18a)",
            spec: with(&|p| p.twist = false),
        },
        Variant {
            label: "no constraints",
            spec: with(&|p| p.constraints = false),
        },
    ]);
    v
}

/// Perturbed starts of the local-minimum runs: seeds and the size of the draw (m).
const PERTURBED: [u64; 3] = [1, 2, 3];
const PERTURBATION: f64 = 0.005;

/// The runs that ask whether the solver's local minima limit fidelity: other starts of the
/// defaults, and continuation from fewer control points.
fn minima_variants() -> Vec<Variant> {
    let d = Parameters::default();
    let from = |start| RunSpec {
        start,
        ..RunSpec::exp1(d.clone())
    };
    let mut v = vec![
        Variant {
            label: "start: as scanned (Exp. 1, defaults)",
            spec: from(Start::Scanned),
        },
        Variant {
            label: "start: flat (Exp. 2)",
            spec: from(Start::Flat),
        },
    ];
    for (label, seed) in [
        "start: scanned + 5 mm, seed 1",
        "start: scanned + 5 mm, seed 2",
        "start: scanned + 5 mm, seed 3",
    ]
    .into_iter()
    .zip(PERTURBED)
    {
        v.push(Variant {
            label,
            spec: from(Start::Perturbed {
                seed,
                size: PERTURBATION,
            }),
        });
    }
    v.extend([
        Variant {
            label: "start: the truth (P*_q)",
            spec: from(Start::Truth),
        },
        Variant {
            label: "start: the truth, no bending term (w_bnd = 0)",
            spec: RunSpec {
                start: Start::Truth,
                ..RunSpec::exp1(Parameters {
                    weights: ConstraintWeights {
                        bending: 0.0,
                        ..d.weights
                    },
                    ..d.clone()
                })
            },
        },
        Variant {
            label: "start: the truth, no uniform term (w_uel = 0)",
            spec: RunSpec {
                start: Start::Truth,
                ..RunSpec::exp1(Parameters {
                    weights: ConstraintWeights {
                        uniform: 0.0,
                        ..d.weights
                    },
                    ..d.clone()
                })
            },
        },
        Variant {
            label: "coarse to fine: 3 control points (degree 2) → the defaults' 4",
            spec: from(Start::Coarse {
                degree: 2,
                control_points: 3,
            }),
        },
        Variant {
            label: "no constraints, start: the truth (P*_q)",
            spec: RunSpec {
                start: Start::Truth,
                ..RunSpec::exp1(Parameters {
                    constraints: false,
                    ..d.clone()
                })
            },
        },
        Variant {
            label: "no constraints, from the scanned state",
            spec: RunSpec::exp1(Parameters {
                constraints: false,
                ..d.clone()
            }),
        },
        Variant {
            label: "control_points = 8, from the scanned state",
            spec: RunSpec::exp1(Parameters {
                control_points: 8,
                ..d.clone()
            }),
        },
        Variant {
            label: "coarse to fine: 4 → 8 control points",
            spec: RunSpec {
                start: Start::Coarse {
                    degree: 3,
                    control_points: 4,
                },
                ..RunSpec::exp1(Parameters {
                    control_points: 8,
                    ..d.clone()
                })
            },
        },
    ]);
    v
}

const MINIMA_HEADER: &str = "| run | cost at the end: pairs + constraints | the truth's (P*_q) | ε_reg restored (truth's own) | RMS aligned: scanned → restored | largest \\|Δlength\\| | free directions | iterations, rounds, stop | s |\n| --- | --- | --- | --- | --- | --- | --- | --- | --- |\n";

fn minima_row(label: &str, r: &Restoration) -> String {
    let cost = |c: &Cost| {
        format!(
            "{:.3e} = {:.3e} + {:.3e}",
            c.total(),
            c.alignment,
            c.constraints
        )
    };
    format!(
        "| {label} | {} | {} | {:.4} ({:.4}) | {:.1} → {:.1} mm ({:+.0} %) | {:.2} % | {} | {}, {}, {} | {:.0} |\n",
        cost(&r.cost),
        cost(&r.cost_truth),
        r.eps_final,
        r.eps_truth,
        1e3 * r.rms_scanned_aligned,
        1e3 * r.rms_aligned,
        -100.0 * r.shape_gain(),
        r.largest_length_change_pct,
        r.undetermined.len(),
        r.iterations,
        r.rounds,
        r.stop,
        r.seconds
    )
}

const HEADER: &str = "| run | ε_reg: scanned → restored (truth's own) | RMS aligned: scanned → restored | RMS raw: scanned → restored | largest \\|Δlength\\| | iterations, rounds, stop | s |\n| --- | --- | --- | --- | --- | --- | --- |\n";

fn table_row(label: &str, r: &Restoration) -> String {
    format!(
        "| {label} | {:.4} → {:.4} ({:.4}; ×{:.2}) | {:.1} → {:.1} mm ({:+.0} %) | {:.1} → {:.1} mm ({:+.0} %) | {:.2} % | {}, {}, {} | {:.0} |\n",
        r.eps_initial,
        r.eps_final,
        r.eps_truth,
        r.eps_final / r.eps_truth,
        1e3 * r.rms_scanned_aligned,
        1e3 * r.rms_aligned,
        -100.0 * r.shape_gain(),
        1e3 * r.rms_scanned,
        1e3 * r.rms,
        -100.0 * r.raw_gain(),
        r.largest_length_change_pct,
        r.iterations,
        r.rounds,
        r.stop,
        r.seconds
    )
}

/// Generates `options` into a fresh folder under `out`, runs `runs`, removes the folder; each
/// run's line is written by `row`.
fn study(
    out: &Path,
    name: &str,
    options: &BoatOptions,
    runs: &[Variant],
    row: fn(&str, &Restoration) -> String,
    md: &mut String,
) -> anyhow::Result<Vec<(String, Restoration)>> {
    let dir = out.join(format!("boat-{name}"));
    if dir.exists() {
        std::fs::remove_dir_all(&dir)?;
    }
    let boat = synth_boat(options)?;
    boat.write(&dir)?;
    let mut results = Vec::new();
    for v in runs {
        let r = restore(&boat, &dir, &v.spec)?;
        let line = row(v.label, &r);
        print!("{name}: {line}");
        md.push_str(&line);
        results.push((v.label.to_string(), r));
    }
    std::fs::remove_dir_all(&dir)?;
    Ok(results)
}

fn main() -> anyhow::Result<()> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let value = |flag: &str| {
        args.iter()
            .position(|a| a == flag)
            .and_then(|i| args.get(i + 1).cloned())
    };
    let Some(out) = value("--out").map(PathBuf::from) else {
        anyhow::bail!("usage: fidelity --out DIR [--full] [--boat NAME]");
    };
    let full = args.iter().any(|a| a == "--full");
    let only = value("--boat");
    // `--variant TEXT` (repeatable): only the runs whose label contains one of them.
    let picked: Vec<&String> = args
        .windows(2)
        .filter(|w| w[0] == "--variant")
        .map(|w| &w[1])
        .collect();
    let keep =
        |v: &Variant| picked.is_empty() || picked.iter().any(|t| v.label.contains(t.as_str()));
    std::fs::create_dir_all(&out)?;
    let mut md = String::from("# Fidelity study: the tables\n\n");
    writeln!(
        md,
        "Made by `cargo run --release -p ffdkit-synth --example fidelity -- --out DIR{}`. \
         ε_reg in m (Eq. 13); RMS in mm over every point; *aligned* after the best rigid \
         motion of the whole restored hull onto the truth. Δlength from the scanned length.\n",
        if full { " --full" } else { "" }
    )?;
    for b in study_boats() {
        if only.as_deref().is_some_and(|o| o != b.name) {
            continue;
        }
        let last = format!("p{:02}", b.options.planks);
        write!(md, "## {}: {}\n\n{HEADER}", b.name, b.what)?;
        let runs: Vec<Variant> = variants(&last).into_iter().filter(&keep).collect();
        let mut options = b.options.clone();
        // `--pair-noise X`: the study boats with another picking error.
        if let Some(x) = value("--pair-noise") {
            options.pair_noise = x.parse()?;
        }
        let results = study(&out, b.name, &options, &runs, table_row, &mut md)?;
        // Multi-start: of Exp. 1 and Exp. 2, the run with the lower ε_reg.
        let of = |label: &str| {
            results
                .iter()
                .find(|(l, _)| l.starts_with(label))
                .map(|(_, r)| r)
        };
        if let (Some(e1), Some(e2)) = (of("defaults"), of("Exp. 2")) {
            let best = if e2.eps_final < e1.eps_final { e2 } else { e1 };
            md.push_str(&table_row(
                "multi-start: the lower ε_reg of Exp. 1 and Exp. 2",
                best,
            ));
        }
        // Local minima: other starts, continuation, and the multi-start that keeps the lowest
        // cost (the solver's own measure) of the scanned, flat and perturbed starts.
        let minima: Vec<Variant> = minima_variants().into_iter().filter(&keep).collect();
        if !minima.is_empty() {
            write!(
                md,
                "\nLocal minima: other starts of the defaults ({} mm perturbations), and \
                 continuation (cost: Eq. 22 at overlap weights 1, solver units):\n\n{MINIMA_HEADER}",
                1e3 * PERTURBATION
            )?;
            let results = study(&out, b.name, &options, &minima, minima_row, &mut md)?;
            if let Some((_, best)) = results
                .iter()
                .filter(|(l, _)| l.starts_with("start:") && !l.contains("truth"))
                .min_by(|a, b| a.1.cost.total().total_cmp(&b.1.cost.total()))
            {
                md.push_str(&minima_row(
                    "multi-start: the lowest cost of the scanned, flat and perturbed starts",
                    best,
                ));
            }
            for (label, r) in results.iter().filter(|(_, r)| !r.undetermined.is_empty()) {
                writeln!(
                    md,
                    "\nFree directions at the end of \"{label}\" (σ/σ_max: the direction): {}.",
                    r.undetermined.join("; ")
                )?;
            }
        }
        if !picked.is_empty() {
            continue;
        }
        // Hand-picked pairs: the paper's Table 2 contrast needs a realistic picking error, and
        // the bending threshold's gain at 0.5 mm is weighed against it.
        let d = Parameters::default();
        for noise in [0.003, 0.01] {
            write!(
                md,
                "\nWith a {} mm picking error on every pair end (`pair_noise = {noise}`):\n\n{HEADER}",
                1e3 * noise
            )?;
            let noisy = BoatOptions {
                pair_noise: noise,
                ..b.options.clone()
            };
            let contrast = [
                Variant {
                    label: "constraints (defaults)",
                    spec: RunSpec::exp1(d.clone()),
                },
                Variant {
                    label: "bending θ_th 0.1",
                    spec: RunSpec::exp1(Parameters {
                        bending: 0.1,
                        ..d.clone()
                    }),
                },
                Variant {
                    label: "no constraints",
                    spec: RunSpec::exp1(Parameters {
                        constraints: false,
                        ..d.clone()
                    }),
                },
            ];
            study(&out, b.name, &noisy, &contrast, table_row, &mut md)?;
        }
        // What the pairs cannot see: a whole-hull sag keeps every seam closed.
        write!(
            md,
            "\nThe same boat hogged by 5 cm amidships (`sag = 0.05`):\n\n{HEADER}"
        )?;
        let sagged = BoatOptions {
            sag: 0.05,
            ..b.options.clone()
        };
        study(
            &out,
            b.name,
            &sagged,
            &[Variant {
                label: "defaults",
                spec: RunSpec::exp1(d),
            }],
            table_row,
            &mut md,
        )?;
        md.push('\n');
        std::fs::write(out.join("fidelity.md"), &md)?;
    }
    if full {
        write!(
            md,
            "## full: `ffdkit synth boat` defaults, 26 planks × 30 k points, 42 m\n\n{HEADER}"
        )?;
        let runs: Vec<Variant> = variants("p26")
            .into_iter()
            .filter(|v| {
                if picked.is_empty() {
                    v.label.starts_with("defaults") || v.label == "bending θ_th 0.1"
                } else {
                    keep(v)
                }
            })
            .collect();
        study(
            &out,
            "full",
            &BoatOptions::default(),
            &runs,
            table_row,
            &mut md,
        )?;
    }
    std::fs::write(out.join("fidelity.md"), &md)?;
    eprintln!("wrote {}", out.join("fidelity.md").display());
    Ok(())
}
