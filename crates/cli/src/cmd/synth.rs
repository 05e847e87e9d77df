//! `ffdkit synth boat --out DIR [--seed N] [--planks 26] [--length 42] [--points-per-plank 30000]
//! [--noise 0.002] [--distortion 1.0] [--pair-spacing 0.5] [--pair-noise 0.0005] [--flare 1.2]
//! [--rocker 0.03] [--strakes N] [--bend-scale 1] [--twist-scale 1] [--sag 0]`: a synthetic
//! hull of planks written as a ready assembly project ([`ffdkit_synth::boat`]).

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
    let What::Boat(a) = args.what;
    // Before the work: the folder must be new, empty or an earlier synthetic project.
    let folder = RunFolder::create(&a.out, "project.toml")?;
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
