//! `ffdkit demo [--out DIR] [--quick]`: the README's first command.
//!
//! Runs the toolkit end to end on built-in and synthetic data, each run in its own directory of
//! `DIR` with its `report.html`:
//! 1. a synthetic boat (`boat/`, as `ffdkit synth boat` writes it), restored from the scanned
//!    state (`exp1-scanned/`, the paper's Exp. 1) and, unless `--quick`, from flat timbers
//!    (`exp2-flat/`, Exp. 2); RMS to the boat's `truth/` before and after in `truth.json`;
//! 2. the sphube (`sphube/`: sphere → cube silhouette, free mode, [VDM 2007]) and a
//!    cylinder showing a cone's profile from above (`cylinder-cone/`, axis-restricted mode);
//! 3. `DIR/index.html` linking the reports, with the headline numbers read back from the runs'
//!    JSON files.
//!
//! `DIR` must be absent, empty, or made by an earlier demo (it holds the marker file
//! [`MARKER`]); the demo never writes into a directory of other files.

use std::path::{Path, PathBuf};

use anyhow::{Context, bail};
use ffdkit_geom::io::atomic::write_atomic;
use ffdkit_geom::primitives::Primitive;
use ffdkit_rsffd::assembly::report::Report;
use ffdkit_synth::boat::{self, BoatOptions};
use ffdkit_vdm::{Metrics, Mode};
use indicatif::{ProgressBar, ProgressStyle};
use serde::Deserialize;

use crate::report::assemble::read_report;
use crate::report::html::escape;
use crate::report::vdm::RunRecord;

use super::compare::compare_dirs;
use super::{assemble, vdm};

/// Arguments of `ffdkit demo`.
#[derive(clap::Args, Debug)]
pub struct Args {
    /// Where every output goes (created; refused when it holds files not made by a demo).
    #[arg(long, default_value = "ffdkit-demo")]
    pub out: PathBuf,
    /// A small boat and Exp. 1 only (well under a minute).
    #[arg(long)]
    pub quick: bool,
}

/// The file that marks a directory as made by `ffdkit demo`.
pub const MARKER: &str = ".ffdkit-demo";

/// One view-dependent model of the demo.
struct VdmRun {
    /// Run directory under `DIR`, also the mesh's file stem.
    name: &'static str,
    /// Title in the index.
    title: &'static str,
    base: Primitive,
    target: Primitive,
    view1: &'static str,
    view2: &'static str,
    mode: Mode,
}

/// The view-dependent models: the paper's sphube, and a cylinder whose top view becomes a
/// cone's side profile while its side view stays exactly a rectangle (axis mode).
const VDM_RUNS: [VdmRun; 2] = [
    VdmRun {
        name: "sphube",
        title: "Sphube: a sphere showing a cube's silhouette from +z (free mode)",
        base: Primitive::Sphere,
        target: Primitive::Cube,
        view1: "+z",
        view2: "+x",
        mode: Mode::Free,
    },
    VdmRun {
        name: "cylinder-cone",
        title: "A cylinder showing a cone's profile from +z, its own from +x (axis mode)",
        base: Primitive::Cylinder,
        target: Primitive::Cone,
        view1: "+z",
        view2: "+x",
        mode: Mode::Axis,
    },
];

/// One assembly experiment of the demo.
struct AssemblyRun {
    /// Run directory under `DIR`.
    name: &'static str,
    /// Title in the index.
    title: &'static str,
    /// Start from flattened timbers (Exp. 2).
    from_flat: bool,
}

/// Exp. 1 and Exp. 2 of [RS-FFD, Sect. 5].
const ASSEMBLY_RUNS: [AssemblyRun; 2] = [
    AssemblyRun {
        name: "exp1-scanned",
        title: "Exp. 1: boat restored from the scanned (distorted) state",
        from_flat: false,
    },
    AssemblyRun {
        name: "exp2-flat",
        title: "Exp. 2: boat restored from flattened timbers",
        from_flat: true,
    },
];

/// The synthetic boat's directory under `DIR`.
const BOAT_DIR: &str = "boat";
/// RMS of each state against the boat's truth, written into the boat and each assembly run.
const TRUTH_JSON: &str = "truth.json";

/// Sizes of the demo: `--quick` or full.
struct Plan {
    /// The synthetic boat.
    boat: BoatOptions,
    /// A cap on the solver's iterations.
    max_iterations: usize,
    /// How many of [`ASSEMBLY_RUNS`] to run.
    experiments: usize,
}

impl Plan {
    fn new(quick: bool) -> Plan {
        if quick {
            // The small test case: 6 planks × 2 k points on a 14 m hull.
            Plan {
                boat: BoatOptions {
                    planks: 6,
                    points_per_plank: 2_000,
                    length: 14.0,
                    ..BoatOptions::default()
                },
                // ε_reg levels off within ~200 iterations; the cap keeps the test quick.
                max_iterations: 400,
                experiments: 1,
            }
        } else {
            // The full-size boat of `ffdkit synth boat` (26 planks × 30 k points, 42 m).
            Plan {
                boat: BoatOptions::default(),
                max_iterations: 3_000,
                experiments: 2,
            }
        }
    }
}

/// Runs the demo (module documentation) and prints where to look.
pub fn run(args: Args) -> anyhow::Result<()> {
    prepare_dir(&args.out)?;
    let dir = args
        .out
        .canonicalize()
        .with_context(|| format!("{}: cannot resolve", args.out.display()))?;
    let plan = Plan::new(args.quick);
    let assembly = &ASSEMBLY_RUNS[..plan.experiments];
    let stages = (1 + assembly.len() + VDM_RUNS.len() + 1) as u64;
    let bar = ProgressBar::new(stages);
    bar.set_style(
        ProgressStyle::with_template("ffdkit demo [{bar:20}] {pos}/{len} {msg} ({elapsed})")
            .expect("valid template"),
    );
    // Stage names go to stderr even when it is not a terminal (the bar is then hidden).
    let stage = |name: &str| {
        let line = format!("ffdkit demo: [{}/{stages}] {name}", bar.position() + 1);
        bar.suspend(|| eprintln!("{line}"));
        bar.set_message(name.to_string());
    };

    let mut entries = Vec::new();
    stage("synthetic boat");
    let boat = dir.join(BOAT_DIR);
    synth_boat(&boat, &plan)?;
    write_truth(&boat.join("components"), &boat)?;
    bar.inc(1);
    for run in assembly {
        stage(run.title);
        let run_dir = dir.join(run.name);
        bar.suspend(|| {
            assemble::run(assemble::Args {
                project: boat.join("project.toml"),
                out: run_dir.clone(),
                max_iterations: Some(plan.max_iterations),
                no_constraints: false,
                no_twist: false,
                no_overlap: false,
                from_flat: run.from_flat,
                quiet: false,
                no_report: false,
                gltf: false,
                allow_far_pairs: false,
                jacobian: assemble::JacobianArg::Analytic,
            })
        })?;
        write_truth(&run_dir.join("components"), &run_dir)?;
        entries.push(Entry::assembly(&dir, run)?);
        bar.inc(1);
    }
    for run in &VDM_RUNS {
        stage(run.title);
        build_model(&dir, run)?;
        entries.push(Entry::vdm(&dir, run)?);
        bar.inc(1);
    }
    stage("index.html");
    let index = dir.join("index.html");
    let page = index_page(&entries, &plan);
    write_atomic(&index, |w| w.write_all(page.as_bytes()))?;
    bar.inc(1);
    bar.finish_and_clear();

    println!("Open {} in a browser. Reports:", index.display());
    for e in &entries {
        println!("  {}", dir.join(&e.report).display());
    }
    Ok(())
}

/// Creates `dir` with the marker, or accepts it when it is empty or an earlier demo's (then
/// removes that demo's run directories so no stale run is linked).
fn prepare_dir(dir: &Path) -> anyhow::Result<()> {
    if dir.exists() {
        if !dir.is_dir() {
            bail!(
                "{}: exists and is not a directory; choose another --out",
                dir.display()
            );
        }
        let empty = std::fs::read_dir(dir)
            .with_context(|| format!("{}: cannot list", dir.display()))?
            .next()
            .is_none();
        if !empty && !dir.join(MARKER).is_file() {
            bail!(
                "{}: not empty and not made by `ffdkit demo` (no {MARKER}); choose another --out or an empty directory",
                dir.display()
            );
        }
        let runs = ASSEMBLY_RUNS.iter().map(|r| r.name);
        for name in runs
            .chain(VDM_RUNS.iter().map(|r| r.name))
            .chain([BOAT_DIR])
        {
            let sub = dir.join(name);
            if sub.is_dir() {
                std::fs::remove_dir_all(&sub)
                    .with_context(|| format!("{}: cannot remove the old run", sub.display()))?;
            }
        }
    }
    std::fs::create_dir_all(dir).with_context(|| format!("{}: cannot create", dir.display()))?;
    write_atomic(&dir.join(MARKER), |w| {
        w.write_all(b"made by `ffdkit demo`; the demo may replace this directory's runs\n")
    })?;
    Ok(())
}

/// Writes the synthetic boat of `plan` into `dir`, as `ffdkit synth boat` does.
fn synth_boat(dir: &Path, plan: &Plan) -> anyhow::Result<()> {
    boat::synth_boat(&plan.boat)?.write(dir)?;
    Ok(())
}

/// Writes `out/truth.json`: the clouds of `clouds` against the boat's `truth/`.
fn write_truth(clouds: &Path, out: &Path) -> anyhow::Result<()> {
    let truth = out
        .parent()
        .expect("runs live in the demo directory")
        .join(BOAT_DIR)
        .join("truth");
    let c = compare_dirs(clouds, &truth)?;
    let text = serde_json::to_string_pretty(&c)? + "\n";
    write_atomic(&out.join(TRUTH_JSON), |w| w.write_all(text.as_bytes()))?;
    Ok(())
}

/// Builds one view-dependent model into `dir/NAME/NAME.obj` (`ffdkit vdm`) with its report.
fn build_model(dir: &Path, run: &VdmRun) -> anyhow::Result<()> {
    let run_dir = dir.join(run.name);
    std::fs::create_dir_all(&run_dir)
        .with_context(|| format!("{}: cannot create", run_dir.display()))?;
    vdm::build_and_write(&vdm::Args {
        base: format!("builtin:{}", run.base.name()),
        view1: run.view1.into(),
        target: format!("builtin:{}", run.target.name()),
        view2: run.view2.into(),
        out: run_dir.join(format!("{}.obj", run.name)),
        resolution: 1024,
        grid: 16,
        samples: 200,
        mode: run.mode,
        map: ffdkit_vdm::pipeline::MapKind::Cdt,
        max_triangles: 0,
        subdivide: None,
        allow_oblique: false,
        builtin_resolution: Primitive::DEFAULT_RESOLUTION,
        no_report: true,
        gltf: false,
    })?;
    // `build_and_write` writes no report (`no_report` is read by `vdm::run` only): this is the
    // run directory's `report.html`, which the index links, not `ffdkit vdm`'s NAME.report.html.
    crate::report::write(&run_dir)?;
    Ok(())
}

/// The overall RMS of a `truth.json`.
#[derive(Deserialize)]
struct TruthJson {
    rms: f64,
}

/// One run in the index.
struct Entry {
    title: &'static str,
    /// The report, relative to `DIR`.
    report: String,
    /// A picture, relative to `DIR`.
    thumbnail: String,
    numbers: Numbers,
}

/// The headline numbers of a run.
enum Numbers {
    Assembly {
        run: Box<Report>,
        rms_before: f64,
        rms_after: f64,
    },
    Vdm(Box<Metrics>),
}

impl Entry {
    fn assembly(dir: &Path, run: &AssemblyRun) -> anyhow::Result<Entry> {
        let run_dir = dir.join(run.name);
        let before: TruthJson = read_json(&dir.join(BOAT_DIR).join(TRUTH_JSON))?;
        let after: TruthJson = read_json(&run_dir.join(TRUTH_JSON))?;
        Ok(Entry {
            title: run.title,
            report: format!("{}/report.html", run.name),
            thumbnail: format!("{}/figures/after-three-quarter.png", run.name),
            numbers: Numbers::Assembly {
                run: Box::new(read_report(&run_dir.join("report.json"))?),
                rms_before: before.rms,
                rms_after: after.rms,
            },
        })
    }

    fn vdm(dir: &Path, run: &VdmRun) -> anyhow::Result<Entry> {
        let json = dir.join(run.name).join(format!("{}.json", run.name));
        let record = RunRecord::read(&json)?;
        Ok(Entry {
            title: run.title,
            report: format!("{}/report.html", run.name),
            thumbnail: format!("{}/figures/output-three-quarter.png", run.name),
            numbers: Numbers::Vdm(Box::new(record.metrics)),
        })
    }
}

/// Reads a JSON file into `T`, naming the file in the error.
fn read_json<T: serde::de::DeserializeOwned>(path: &Path) -> anyhow::Result<T> {
    let text =
        std::fs::read_to_string(path).with_context(|| format!("reading {}", path.display()))?;
    serde_json::from_str(&text).with_context(|| format!("{}: unexpected content", path.display()))
}

const STYLE: &str = "body{font-family:system-ui,sans-serif;margin:2em auto;max-width:1100px;color:#222;padding:0 1em}\
table{border-collapse:collapse;margin:.5em 0 2em}td,th{border:1px solid #ccc;padding:.3em .6em;text-align:right;vertical-align:middle}\
th{background:#f2f2f2}td:first-child,th:first-child{text-align:left}img{width:180px;height:auto;border:1px solid #ddd}";

/// The index page: one table per kind of run, each row linking its report.
fn index_page(entries: &[Entry], plan: &Plan) -> String {
    let mut assembly = String::new();
    let mut models = String::new();
    for e in entries {
        let link = format!(
            "<td><a href=\"{r}\">{t}</a></td><td><a href=\"{r}\"><img src=\"{i}\" alt=\"\"></a></td>",
            r = escape(&e.report),
            t = escape(e.title),
            i = escape(&e.thumbnail)
        );
        match &e.numbers {
            Numbers::Assembly {
                run,
                rms_before,
                rms_after,
            } => {
                let fall = 100.0 * (1.0 - run.mean_distance_final / run.mean_distance_initial);
                let worst = run
                    .components
                    .iter()
                    .map(|c| c.length_change_pct.abs())
                    .fold(0.0, f64::max);
                assembly += &format!(
                    "<tr>{link}<td>{:.4} → {:.4} (−{fall:.0} %)</td><td>{rms_before:.4} → {rms_after:.4}</td>\
                     <td>{} → {}</td><td>{worst:.3}</td><td>{} ({})</td></tr>\n",
                    run.mean_distance_initial,
                    run.mean_distance_final,
                    run.overlaps_initial,
                    run.overlaps_final,
                    run.iterations,
                    escape(&run.stop_reason)
                );
            }
            Numbers::Vdm(m) => {
                models += &format!(
                    "<tr>{link}<td>{:.4}</td><td>{:.4}</td><td>{:.4}</td><td>{:.3}{}</td></tr>\n",
                    m.iou_view1,
                    m.iou_view2,
                    m.hausdorff_view1,
                    m.min_jacobian_det,
                    if m.folds { " (folds)" } else { "" }
                );
            }
        }
    }
    let b = &plan.boat;
    let size = format!(
        "{} planks × {} points on a {} m hull (seed {})",
        b.planks, b.points_per_plank, b.length, b.seed
    );
    let flavour = if plan.experiments < ASSEMBLY_RUNS.len() {
        format!(
            "Quick demo: {size}, Exp. 1 only. Run <code>ffdkit demo</code> without \
             <code>--quick</code> for the full-size boat and Exp. 2."
        )
    } else {
        format!("Full demo: {size}.")
    };
    format!(
        "<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\"><title>ffdkit demo</title>\
         <style>{STYLE}</style></head><body>\n<h1>ffdkit demo</h1>\n<p>{flavour} Every run has its own \
         directory with its inputs, outputs and <code>report.html</code>.</p>\n\
         <h2>Non-rigid assembly of a synthetic boat (RS-FFD)</h2>\n\
         <p>Synthetic planks in <code>{BOAT_DIR}/</code> (as scanned: bent, twisted, stretched and displaced; \
         <code>{BOAT_DIR}/truth/</code> is the undistorted hull).</p>\n<table><tr><th>run</th><th></th>\
         <th>ε<sub>reg</sub> (mean pair distance, m)</th><th>RMS to truth (m)</th><th>overlaps</th>\
         <th>max |length change| (%)</th><th>iterations</th></tr>\n{assembly}</table>\n\
         <h2>View-dependent models</h2>\n<table><tr><th>model</th><th></th><th>IoU from V1 vs target</th>\
         <th>IoU from V2 vs original</th><th>Hausdorff from V1 (of diagonal)</th><th>min det J</th></tr>\n\
         {models}</table>\n</body></html>\n"
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn refuses_a_directory_of_other_files_and_accepts_its_own() {
        let tmp = tempfile::tempdir().unwrap();
        let dir = tmp.path().join("d");
        prepare_dir(&dir).unwrap();
        assert!(dir.join(MARKER).is_file());
        std::fs::create_dir(dir.join("sphube")).unwrap();
        std::fs::write(dir.join("sphube").join("old.txt"), "x").unwrap();
        prepare_dir(&dir).unwrap();
        assert!(!dir.join("sphube").exists(), "the old run is removed");

        let other = tmp.path().join("other");
        std::fs::create_dir(&other).unwrap();
        std::fs::write(other.join("thesis.tex"), "keep me").unwrap();
        let err = prepare_dir(&other).unwrap_err().to_string();
        assert!(err.contains("not made by `ffdkit demo`"), "{err}");
        assert_eq!(
            std::fs::read_to_string(other.join("thesis.tex")).unwrap(),
            "keep me"
        );
        assert!(!other.join(MARKER).exists());
    }
}
