//! `ffdkit pairs propose PROJECT.toml --out NEW.toml [--spacing S] [--max-gap G]`: correspondence
//! pairs found along the seams of adjacent components
//! ([`ffdkit_rsffd::assembly::propose`]); `ffdkit pairs check PROJECT.toml`: the checks
//! `assemble` runs on every pairs file, exit 1 when anything is flagged.

use std::path::{Path, PathBuf};

use anyhow::{Context, bail};
use ffdkit_geom::Vec3;
use ffdkit_geom::io::atomic::write_atomic;
use ffdkit_rsffd::assembly::pair_check::{CloudIndex, check_project};
use ffdkit_rsffd::assembly::propose::{Seam, default_max_gap, propose_seam, seam_sides, side_key};
use ffdkit_rsffd::assembly::read_clouds;
use ffdkit_rsffd::assembly::slide::{Stretch, align_slides};
use ffdkit_rsffd::project::{Project, write_pairs_csv};

use crate::paths::{Output, check_outputs};
use crate::run_folder::RunFolder;

/// Fewest points a cloud needs for its boundary to be found.
const MIN_CLOUD_POINTS: usize = 10;

/// Arguments of `ffdkit pairs`.
#[derive(clap::Args, Debug)]
pub struct Args {
    /// What to do.
    #[command(subcommand)]
    pub what: What,
}

/// The `pairs` subcommands.
#[derive(clap::Subcommand, Debug)]
pub enum What {
    /// Propose pairs along the seams of adjacent components; write NEW.toml and its pairs/*.csv.
    Propose(ProposeArgs),
    /// Check every pairs file against the clouds (exit 0: nothing flagged, 1: flagged, 2: bad input).
    Check(CheckArgs),
}

/// Arguments of `ffdkit pairs propose`.
#[derive(clap::Args, Debug)]
pub struct ProposeArgs {
    /// The project: its `[[correspondence]]` entries (without `pairs`) name the adjacent
    /// components; without any, every two components that come within the gap are adjacent.
    pub project: PathBuf,
    /// The new project file; its pairs go to pairs/A-B.csv beside it (never over an input).
    #[arg(long)]
    pub out: PathBuf,
    /// Interval between stations along a seam, two pairs each: on the two edges, and 1 point
    /// spacing below them (input units, > 0; default: the larger of the seam length / 20 and
    /// 12 point spacings; a seam asking for more than 100 000 pairs is refused).
    #[arg(long, value_parser = |s: &str| ffdkit_rsffd::ranges::SPACING.parse(s))]
    pub spacing: Option<f64>,
    /// Largest gap between the clouds along a seam (input units; default: the larger of 5
    /// median point spacings and a third of the narrower cloud's width; > 0).
    #[arg(long, value_parser = |s: &str| ffdkit_rsffd::ranges::MAX_GAP.parse(s))]
    pub max_gap: Option<f64>,
    /// Pair each long seam's edges at the same place along it as scanned, instead of undoing
    /// the slide that the butt joints and the ends shared by two timbers measure (the `slide`
    /// column of the table).
    #[arg(long)]
    pub keep_slide: bool,
}

/// Arguments of `ffdkit pairs check`.
#[derive(clap::Args, Debug)]
pub struct CheckArgs {
    /// The project whose pairs to check.
    pub project: PathBuf,
}

/// Runs a `pairs` subcommand.
pub fn run(args: Args) -> anyhow::Result<()> {
    match args.what {
        What::Propose(a) => propose(a),
        What::Check(a) => check(a),
    }
}

/// `(median, max)` of the distances `‖x_a − x_b‖` of `pairs`.
fn gaps(pairs: &[(Vec3, Vec3)]) -> (f64, f64) {
    let mut d: Vec<f64> = pairs.iter().map(|(x, y)| (x - y).norm()).collect();
    d.sort_by(f64::total_cmp);
    (
        d.get(d.len() / 2).copied().unwrap_or(0.0),
        d.last().copied().unwrap_or(0.0),
    )
}

/// Whether the axis-aligned boxes of `a` and `b`, grown by `g`, meet.
fn boxes_meet(a: &[Vec3], b: &[Vec3], g: f64) -> bool {
    let bounds = |c: &[Vec3]| {
        c.iter().fold(
            (Vec3::repeat(f64::INFINITY), Vec3::repeat(f64::NEG_INFINITY)),
            |(lo, hi), p| (lo.inf(p), hi.sup(p)),
        )
    };
    let ((la, ha), (lb, hb)) = (bounds(a), bounds(b));
    (0..3).all(|k| la[k] - g <= hb[k] && lb[k] - g <= ha[k])
}

fn propose(args: ProposeArgs) -> anyhow::Result<()> {
    let project = Project::load_layout(&args.project)?;
    for w in &project.warnings {
        eprintln!("warning: {w}");
    }
    if project.components.len() < 2 {
        bail!(
            "{}: a single component; pairs need two adjacent components",
            args.project.display()
        );
    }
    let out_dir = match args.out.parent() {
        Some(p) if !p.as_os_str().is_empty() => p.to_path_buf(),
        _ => PathBuf::from("."),
    };
    let pairs_dir = out_dir.join("pairs");
    let inputs = project.inputs();
    check_outputs(
        &inputs,
        &[
            Output::File(&args.out, "--out"),
            Output::Dir(&pairs_dir, "--out"),
        ],
    )?;
    // pairs/ is written whole (a temporary sibling renamed into place); an existing pairs/ is
    // replaced only when it is an earlier proposal (its run marker says so), which is known
    // before any work.
    let folder = RunFolder::create(&pairs_dir, "pairs propose")?;

    let clouds = read_clouds(&project)?;
    for (c, (cloud, _)) in project.components.iter().zip(&clouds) {
        if cloud.len() < MIN_CLOUD_POINTS {
            bail!(
                "{}: component {} has {} points, too few to find its boundary (at least {MIN_CLOUD_POINTS})",
                c.points.display(),
                c.name,
                cloud.len()
            );
        }
    }
    let lambda = project.parameters.lambda;
    let index: Vec<CloudIndex> = clouds
        .iter()
        .map(|(c, _)| CloudIndex::new(&c.positions, lambda))
        .collect();
    let listed = !project.correspondences.is_empty();
    let candidates: Vec<(usize, usize)> = if listed {
        project.correspondences.iter().map(|c| (c.a, c.b)).collect()
    } else {
        // Found seams in an order of their clouds that does not depend on the listing's.
        let keys: Vec<(f64, usize)> = clouds.iter().map(|(c, _)| side_key(&c.positions)).collect();
        let n = project.components.len();
        (0..n)
            .flat_map(|i| (i + 1..n).map(move |j| (i, j)))
            .map(|(i, j)| seam_sides(i, j, &keys))
            .collect()
    };
    let name = |i: usize| project.components[i].name.as_str();
    let mut seams: Vec<(usize, usize, Seam)> = Vec::new();
    // Components whose clouds came within the gap of each other but gave no pairs (warned).
    let mut met: Vec<(usize, usize)> = Vec::new();
    for (a, b) in candidates {
        let (pa, pb) = (&clouds[a].0.positions, &clouds[b].0.positions);
        let g = args
            .max_gap
            .unwrap_or_else(|| default_max_gap(pa, &index[a], pb, &index[b]));
        let seam = if boxes_meet(pa, pb, g) {
            propose_seam(pa, &index[a], pb, &index[b], g, args.spacing)
                .with_context(|| format!("{}-{}", name(a), name(b)))?
        } else {
            None
        };
        if let Some(s) = seam.as_ref().filter(|s| s.split > 0) {
            let stations = s.split + s.rejected + s.pairs.len() / 2;
            let outcome = if s.pairs.is_empty() {
                "nothing proposed on it; pair this seam by hand".to_string()
            } else {
                format!(
                    "so its {} pairs may pair the wrong places; check them in the report's \
                     viewer, or pair this seam by hand",
                    s.pairs.len()
                )
            };
            eprintln!(
                "warning: {}-{}: {} of its {stations} stations held two separate stretches of \
                 edge and were dropped: the seam is not one strip (a cut across a closed surface \
                 is a loop), {outcome}",
                name(a),
                name(b),
                s.split,
            );
        }
        match seam {
            Some(s) if !s.pairs.is_empty() => seams.push((a, b, s)),
            Some(s) => {
                met.push((a, b));
                if s.split == 0 {
                    eprintln!(
                        "warning: {}-{}: the clouds come within {g:.6} of each other, but no \
                         station along the seam holds enough points to place both edges; nothing \
                         proposed (give a larger --max-gap, or pair them by hand)",
                        name(a),
                        name(b)
                    );
                }
            }
            None if listed => eprintln!(
                "warning: {}-{}: the clouds never come within {g:.6} of each other; nothing \
                 proposed (give a larger --max-gap, or pair them by hand)",
                name(a),
                name(b)
            ),
            None => {}
        }
    }
    if !listed && !seams.is_empty() {
        // A component no seam reaches would be held by nothing but its constraints.
        for (i, c) in project.components.iter().enumerate() {
            let touches = |(a, b): (usize, usize)| a == i || b == i;
            if !seams.iter().any(|(a, b, _)| touches((*a, *b))) && !met.iter().any(|&m| touches(m))
            {
                eprintln!(
                    "warning: {}: comes within the gap of no other component; nothing proposed \
                     for it (give a larger --max-gap, or list its neighbours as \
                     [[correspondence]] entries without pairs)",
                    c.name
                );
            }
        }
    }
    if seams.is_empty() {
        if met.is_empty() {
            eprintln!(
                "warning: {}: no two components come within the gap of each other; nothing \
                 proposed or written (give a larger --max-gap)",
                args.project.display()
            );
        } else {
            eprintln!(
                "warning: {}: no seam gave pairs (the warnings above say why); nothing written",
                args.project.display()
            );
        }
        return Ok(());
    }

    if !args.keep_slide {
        let fixed: Vec<bool> = project.components.iter().map(|c| c.fixed).collect();
        let frames: Vec<Stretch> = clouds
            .iter()
            .map(|(c, _)| Stretch::of(&c.positions))
            .collect();
        align_slides(&mut seams, &frames, &fixed);
    }
    println!(
        "pair       seam length  spacing  ends aligned     slide   pairs  rejected  median gap  max gap"
    );
    for (a, b, s) in &seams {
        println!(
            "{:<10} {:>11.4}  {:>7.4}  {:>12}  {:>8.5}  {:>6}  {:>8}  {:>10.5}  {:>7.5}",
            format!("{}-{}", name(*a), name(*b)),
            s.length,
            s.spacing,
            if s.ends_aligned { "yes" } else { "no" },
            s.slide,
            s.pairs.len(),
            s.rejected,
            s.median_gap,
            s.max_gap
        );
    }
    write_project(&args, &project, (&out_dir, folder), &seams)
}

/// Writes the new project (the input's TOML with its correspondences replaced, component paths
/// rebased onto `out_dir`) and its pairs files (into `folder`, the proposal's `pairs/` being
/// written), through the TOML serialiser.
fn write_project(
    args: &ProposeArgs,
    project: &Project,
    (out_dir, folder): (&Path, RunFolder),
    seams: &[(usize, usize, Seam)],
) -> anyhow::Result<()> {
    let text = std::fs::read_to_string(&args.project)
        .with_context(|| format!("{}: cannot read", args.project.display()))?;
    let mut table: toml::Table = text
        .parse()
        .with_context(|| format!("{}: not TOML", args.project.display()))?;
    let absolute = |p: &Path| {
        std::fs::canonicalize(p).with_context(|| format!("{}: cannot resolve", p.display()))
    };
    // A folder not made yet is not the project's.
    let same_dir = out_dir.exists()
        && absolute(out_dir)?
            == absolute(
                args.project
                    .parent()
                    .filter(|p| !p.as_os_str().is_empty())
                    .unwrap_or(Path::new(".")),
            )?;
    if !same_dir && let Some(toml::Value::Array(components)) = table.get_mut("component") {
        for (raw, c) in components.iter_mut().zip(&project.components) {
            let Some(raw) = raw.as_table_mut() else {
                continue;
            };
            raw.insert(
                "points".into(),
                absolute(&c.points)?.display().to_string().into(),
            );
            if let Some(rest) = &c.rest {
                raw.insert("rest".into(), absolute(rest)?.display().to_string().into());
            }
        }
    }
    let name = |i: usize| project.components[i].name.as_str();
    let file_of = |a: usize, b: usize| format!("{}-{}.csv", name(a), name(b));
    let mut entries = Vec::new();
    for (a, b, _) in seams {
        let mut e = toml::Table::new();
        e.insert("a".into(), name(*a).into());
        e.insert("b".into(), name(*b).into());
        e.insert("pairs".into(), format!("pairs/{}", file_of(*a, *b)).into());
        entries.push(toml::Value::Table(e));
    }
    table.insert("correspondence".into(), toml::Value::Array(entries));
    let text = toml::to_string(&table)?;
    for (a, b, s) in seams {
        write_pairs_csv(&folder.path().join(file_of(*a, *b)), &s.pairs)?;
    }
    let pairs_dir = folder.commit()?;
    if let Err(e) = write_atomic(&args.out, |w| w.write_all(text.as_bytes())) {
        // Nothing half-written: the pairs go with the project that names them.
        let _ = std::fs::remove_dir_all(&pairs_dir);
        return Err(e.into());
    }
    let total: usize = seams.iter().map(|s| s.2.pairs.len()).sum();
    let slides = if args.keep_slide {
        String::from("slides kept as scanned")
    } else {
        format!(
            "slides undone from {} butt joints and {} shared ends",
            seams.iter().filter(|s| s.2.ends_aligned).count(),
            seams.iter().map(|s| s.2.shared_ends.len()).sum::<usize>()
        )
    };
    eprintln!(
        "ffdkit: proposed {total} pairs on {} seams ({slides}); wrote {}",
        seams.len(),
        args.out.display()
    );
    Ok(())
}

fn check(args: CheckArgs) -> anyhow::Result<()> {
    let project = Project::load(&args.project)?;
    for w in &project.warnings {
        eprintln!("warning: {w}");
    }
    let clouds = read_clouds(&project)?;
    let mut flagged = 0;
    println!("pairs file                                pairs  median gap  max gap   far  looks");
    for ((name, check), c) in check_project(&project, &clouds)
        .into_iter()
        .zip(&project.correspondences)
    {
        let (median, max) = gaps(&c.pairs);
        let looks = check.diagnosis.map_or("-", |d| d.message());
        println!(
            "{name:<40} {:>6}  {median:>10.5}  {max:>7.5}  {:>4}  {looks}",
            check.pairs, check.far_pairs
        );
        if check.far_pairs > 0 || check.diagnosis.is_some() {
            flagged += 1;
            eprintln!(
                "warning: {name}: {} of {} pairs far from their own clouds{}; fix the file",
                check.far_pairs,
                check.pairs,
                check
                    .diagnosis
                    .map_or(String::new(), |d| format!(", {}", d.message()))
            );
        }
    }
    if flagged > 0 {
        // Exit 1: the check ran and found something (2 is kept for unreadable input).
        std::process::exit(1);
    }
    Ok(())
}
