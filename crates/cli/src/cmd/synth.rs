//! `ffdkit synth boat --out DIR [--seed N] [--planks 26] [--length 42] [--points-per-plank 30000]
//! [--noise 0.002] [--distortion 1.0] [--pair-spacing 0.5] [--pair-noise 0.0005] [--flare 1.2]
//! [--rocker 0.03] [--strakes N] [--bend-scale 1] [--twist-scale 1] [--sag 0]`: a synthetic
//! hull of planks written as a ready assembly project ([`ffdkit_synth::boat`]).
//!
//! `ffdkit synth cut SCAN --out DIR [--pieces 3] [--bend 0.03] [--displacement 0.03]
//! [--band 0.02] [--pick-noise 0.003] [--seed N]`: any scan cut into loose pieces with true pairs
//! and its truth ([`ffdkit_synth::cut`]): the assembly tried on data ffdkit did not make.

use std::path::PathBuf;

use ffdkit_synth::boat::{BoatOptions, synth_boat};

use crate::run_folder::RunFolder;

/// Arguments of `ffdkit synth`.
#[derive(clap::Args, Debug)]
pub struct Args {
    /// What to make.
    #[command(subcommand)]
    pub what: What,
}

/// The synthetic data sets.
#[derive(clap::Subcommand, Debug)]
pub enum What {
    /// A hull of planks: DIR/project.toml, components/*.ply (as scanned), pairs/*.csv,
    /// truth/*.ply (assembled, same point order).
    Boat(BoatArgs),
    /// Any scan cut into pieces along its longest axis, each piece but the first bent and moved as
    /// if scanned loose: DIR/project.toml, components/*.ply, pairs/*.csv (the scan's points near
    /// each cut, as both sides see them), truth/*.ply (the pieces as in SCAN). Sizes are
    /// fractions of the piece length, so any unit works.
    Cut(CutArgs),
}

/// Arguments of `ffdkit synth cut`.
#[derive(clap::Args, Debug)]
pub struct CutArgs {
    /// The scan (any cloud or mesh format `ffdkit convert` reads; its vertices are used).
    pub scan: PathBuf,
    /// Output folder, written as a whole (as for `synth boat`).
    #[arg(long)]
    pub out: PathBuf,
    /// Pieces, cut across the scan's longest principal axis at equal lengths.
    #[arg(long, default_value_t = 3, value_parser = |s: &str| ffdkit_rsffd::ranges::PIECES.parse(s))]
    pub pieces: usize,
    /// Sagitta of each loose piece's bend, as a fraction of the piece length.
    #[arg(long, default_value_t = 0.03, value_parser = |s: &str| ffdkit_rsffd::ranges::BEND.parse(s))]
    pub bend: f64,
    /// Rigid displacement of each loose piece: translation as a fraction of the piece length,
    /// and rotation in radians.
    #[arg(long, default_value_t = 0.03, value_parser = |s: &str| ffdkit_rsffd::ranges::DISPLACEMENT.parse(s))]
    pub displacement: f64,
    /// Half-width of the slab about each cut whose points become pairs, as a fraction of the
    /// piece length (raise it for a sparse scan).
    #[arg(long, default_value_t = 0.02, value_parser = |s: &str| ffdkit_rsffd::ranges::BAND.parse(s))]
    pub band: f64,
    /// Picking error of each pair end (σ per axis), as a fraction of the piece length.
    #[arg(long, default_value_t = 0.003, value_parser = |s: &str| ffdkit_rsffd::ranges::PICK_NOISE.parse(s))]
    pub pick_noise: f64,
    /// Random seed of the displacements and picking errors.
    #[arg(long, default_value_t = 0)]
    pub seed: u64,
}

/// Arguments of `ffdkit synth boat`.
#[derive(clap::Args, Debug)]
pub struct BoatArgs {
    /// Output folder, written as a whole (an earlier synthetic project there is replaced once
    /// the new one is complete; any other non-empty folder is refused).
    #[arg(long)]
    pub out: PathBuf,
    /// Random seed.
    #[arg(long, default_value_t = 0)]
    pub seed: u64,
    /// Number of planks.
    #[arg(long, default_value_t = 26, value_parser = |s: &str| ffdkit_rsffd::ranges::PLANKS.parse(s))]
    pub planks: usize,
    /// Boat length (m).
    #[arg(long, default_value_t = 42.0, value_parser = |s: &str| ffdkit_rsffd::ranges::LENGTH.parse(s))]
    pub length: f64,
    /// Points per plank.
    #[arg(long, default_value_t = 30_000, value_parser = |s: &str| ffdkit_rsffd::ranges::POINTS_PER_PLANK.parse(s))]
    pub points_per_plank: usize,
    /// Gaussian noise on every point (m).
    #[arg(long, default_value_t = 0.002, value_parser = |s: &str| ffdkit_rsffd::ranges::NOISE.parse(s))]
    pub noise: f64,
    /// Scale of the distortion and displacement (0 = the truth state).
    #[arg(long, default_value_t = 1.0, value_parser = |s: &str| ffdkit_rsffd::ranges::DISTORTION.parse(s))]
    pub distortion: f64,
    /// Hole spacing along the seams (m).
    #[arg(long, default_value_t = 0.5, value_parser = |s: &str| ffdkit_rsffd::ranges::PAIR_SPACING.parse(s))]
    pub pair_spacing: f64,
    /// Hand-picking error of the hole positions: each pair end gets Gaussian noise of this σ per
    /// axis (m, ≥ 0); manual picking on a scan is off by millimetres to a few centimetres.
    #[arg(long, default_value_t = 0.0005, value_parser = |s: &str| ffdkit_rsffd::ranges::PAIR_NOISE.parse(s))]
    pub pair_noise: f64,
    /// Section half-angle at midships (rad): small for a flat bottom, large for a round, deep
    /// hull.
    #[arg(long, default_value_t = 1.2, value_parser = |s: &str| ffdkit_rsffd::ranges::FLARE.parse(s))]
    pub flare: f64,
    /// Rise of the keel line at the ends, as a fraction of the length.
    #[arg(long, default_value_t = 0.03, value_parser = |s: &str| ffdkit_rsffd::ranges::ROCKER.parse(s))]
    pub rocker: f64,
    /// Number of strakes (odd, at most the plank count; default about planks / 2.4).
    #[arg(long)]
    pub strakes: Option<usize>,
    /// Scale of every plank's bends on top of --distortion.
    #[arg(long, default_value_t = 1.0, value_parser = |s: &str| ffdkit_rsffd::ranges::DISTORTION_SCALE.parse(s))]
    pub bend_scale: f64,
    /// Scale of every plank's twist on top of --distortion.
    #[arg(long, default_value_t = 1.0, value_parser = |s: &str| ffdkit_rsffd::ranges::DISTORTION_SCALE.parse(s))]
    pub twist_scale: f64,
    /// Hogging of the whole hull amidships (m): a distortion that keeps every seam closed.
    #[arg(long, default_value_t = 0.0, value_parser = |s: &str| ffdkit_rsffd::ranges::SAG.parse(s))]
    pub sag: f64,
}

/// Generates and writes the data set.
pub fn run(args: Args) -> anyhow::Result<()> {
    let a = match args.what {
        What::Boat(a) => a,
        What::Cut(c) => return cut(c),
    };
    // Before the work: the folder must be new, empty or an earlier synthetic project.
    let folder = RunFolder::create(&a.out, "synth")?;
    let boat = synth_boat(&BoatOptions {
        planks: a.planks,
        length: a.length,
        points_per_plank: a.points_per_plank,
        noise: a.noise,
        distortion: a.distortion,
        pair_spacing: a.pair_spacing,
        pair_noise: a.pair_noise,
        seed: a.seed,
        flare: a.flare,
        rocker: a.rocker,
        strakes: a.strakes,
        bend_scale: a.bend_scale,
        twist_scale: a.twist_scale,
        sag: a.sag,
    })?;
    boat.write(folder.path())?;
    folder.commit()?;
    let pairs: usize = boat.correspondences.iter().map(|c| c.pairs.len()).sum();
    eprintln!(
        "ffdkit: wrote {} planks, {} correspondences ({} pairs) to {}",
        boat.planks.len(),
        boat.correspondences.len(),
        pairs,
        a.out.display()
    );
    Ok(())
}

/// `ffdkit synth cut`.
fn cut(a: CutArgs) -> anyhow::Result<()> {
    use anyhow::Context as _;
    use ffdkit_synth::cut::{CutOptions, cut_parameters, cut_scan};
    // The scan may lie in an earlier synthetic project that --out would replace.
    crate::paths::check_outputs(&[&a.scan], &[crate::paths::Output::Dir(&a.out, "--out")])?;
    let geometry = super::convert::read_checked(&a.scan)?;
    let folder = RunFolder::create(&a.out, "synth")?;
    let cut = cut_scan(
        &geometry.cloud.positions,
        &CutOptions {
            pieces: a.pieces,
            bend: a.bend,
            displacement: a.displacement,
            band: a.band,
            pick_noise: a.pick_noise,
            seed: a.seed,
        },
    )
    .with_context(|| format!("{}", a.scan.display()))?;
    let title = format!(
        "{} cut into {} pieces (ffdkit synth cut); truth/ holds the pieces as in the scan",
        a.scan.display(),
        a.pieces
    );
    cut.write_project(
        folder.path(),
        &cut_parameters(&cut),
        &title,
        Some((&geometry, ffdkit_geom::io::Format::from_path(&a.scan)?)),
    )?;
    folder.commit()?;
    let pairs: usize = cut.correspondences.iter().map(|c| c.pairs.len()).sum();
    eprintln!(
        "ffdkit: wrote {} pieces of {} points, {} cuts ({} pairs) to {}",
        cut.planks.len(),
        geometry.cloud.positions.len(),
        cut.correspondences.len(),
        pairs,
        a.out.display()
    );
    Ok(())
}
