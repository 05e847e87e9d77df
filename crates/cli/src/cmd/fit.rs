//! `ffdkit fit CLOUD --out RULED.json`: fits a timber's rest ruled surface (RS-FFD, Sect. 3.1).

use std::path::{Path, PathBuf};

use anyhow::Context;
use ffdkit_geom::io::atomic::write_atomic;
use ffdkit_rsffd::fit::{FitQuality, FitSettings};
use ffdkit_rsffd::ruled::{RuledOptions, RuledSurface, SkeletonMethod};
use ffdkit_rsffd::twist::TwistWeights;

use crate::paths::refuse_input_as_output;

/// Skeleton choice on the command line.
#[derive(Clone, Copy, Debug, clap::ValueEnum)]
pub enum Skeleton {
    /// L1-medial skeleton (the paper's).
    L1,
    /// Slice centroids along the principal axis (fast, gently bent planks only).
    Slices,
}

/// Twist weighting on the command line.
#[derive(Clone, Copy, Debug, clap::ValueEnum)]
pub enum Weights {
    /// Inverse-distance weights summing to one (default).
    Normalised,
    /// The paper's literal Eq. 8 (weights sum to more than one).
    Paper,
}

/// Fit options shared by `ffdkit fit` and `ffdkit flatten`.
#[derive(clap::Args, Debug)]
pub struct FitArgs {
    /// Directrix degree.
    #[arg(long, default_value_t = 3, value_parser = |s: &str| ffdkit_rsffd::ranges::DEGREE.parse(s))]
    pub degree: usize,
    /// Directrix control points.
    #[arg(long, default_value_t = 4, value_parser = |s: &str| ffdkit_rsffd::ranges::CONTROL_POINTS.parse(s))]
    pub control_points: usize,
    /// Discrete points along the directrix (lengths and constraints).
    #[arg(long, default_value_t = 100, value_parser = |s: &str| ffdkit_rsffd::ranges::DISCRETE_POINTS.parse(s))]
    pub discrete_points: usize,
    /// Medial skeleton the directrix is fitted to.
    #[arg(long, value_enum, default_value_t = Skeleton::L1)]
    pub skeleton: Skeleton,
    /// Expansion rates r1,r2,r3 along the fibre, radial and tangential directions (Eq. 11).
    #[arg(
        long,
        value_name = "R1,R2,R3",
        value_delimiter = ',',
        default_values_t = [1.0, 5.0, 10.0],
        allow_hyphen_values = true,
        value_parser = |s: &str| ffdkit_rsffd::ranges::ANISOTROPY.parse(s)
    )]
    pub anisotropy: Vec<f64>,
    /// How the control points' twist angles are averaged along the directrix (Eq. 8).
    #[arg(long, value_enum, default_value_t = Weights::Normalised)]
    pub twist_weights: Weights,
    /// Damping of the generator's roll about nearly straight control polygons (0 = plain Kabsch).
    #[arg(
        long,
        default_value_t = ffdkit_rsffd::carry::ROLL_DAMPING,
        value_parser = |s: &str| ffdkit_rsffd::ranges::ROLL_DAMPING.parse(s)
    )]
    pub roll_damping: f64,
}

impl FitArgs {
    /// The library settings for these options.
    pub fn settings(&self) -> anyhow::Result<FitSettings> {
        let &[r1, r2, r3] = self.anisotropy.as_slice() else {
            anyhow::bail!(
                "--anisotropy takes three comma-separated rates R1,R2,R3, got {}",
                self.anisotropy.len()
            );
        };
        Ok(FitSettings {
            degree: self.degree,
            control_points: self.control_points,
            discrete_points: self.discrete_points,
            skeleton: match self.skeleton {
                Skeleton::L1 => SkeletonMethod::L1,
                Skeleton::Slices => SkeletonMethod::Slices,
            },
            options: RuledOptions {
                anisotropy: [r1, r2, r3],
                twist_weights: match self.twist_weights {
                    Weights::Normalised => TwistWeights::Normalised,
                    Weights::Paper => TwistWeights::Paper,
                },
                roll_damping: self.roll_damping,
            },
            ..FitSettings::default()
        })
    }
}

/// Arguments of `ffdkit fit`.
#[derive(clap::Args, Debug)]
pub struct Args {
    /// The timber's point cloud (PLY, OBJ, STL, E57, LAS/LAZ).
    pub cloud: PathBuf,
    /// The ruled surface to write (JSON).
    #[arg(long)]
    pub out: PathBuf,
    #[command(flatten)]
    pub fit: FitArgs,
}

/// Reads `path` (with its triangles and header, for writing it back) and fits its ruled
/// surface.
pub fn fit_cloud(
    path: &Path,
    fit: &FitArgs,
) -> anyhow::Result<(ffdkit_geom::io::Geometry, RuledSurface)> {
    let settings = fit.settings()?;
    let geometry = super::convert::read_checked(path)?;
    let ruled = RuledSurface::fit(&geometry.cloud.positions, &settings)
        .with_context(|| format!("{}", path.display()))?;
    Ok((geometry, ruled))
}

/// Writes `json` to `path` atomically.
pub fn write_json(path: &Path, json: &impl serde::Serialize) -> anyhow::Result<()> {
    let text = serde_json::to_string_pretty(json)?;
    write_atomic(path, |w| w.write_all(text.as_bytes()))?;
    Ok(())
}

/// Fits the ruled surface of `args.cloud` and writes it to `args.out`, with its
/// [`FitQuality`] under `quality` (ignored when the surface is loaded); prints one `warning:`
/// line per problem the quality shows.
pub fn run(args: Args) -> anyhow::Result<()> {
    refuse_input_as_output(&args.out, &[&args.cloud], "--out")?;
    let (geometry, ruled) = fit_cloud(&args.cloud, &args.fit)?;
    let quality = FitQuality::of(&ruled, &geometry.cloud.positions);
    let mut json = serde_json::to_value(&ruled)?;
    if let serde_json::Value::Object(map) = &mut json {
        map.insert("quality".into(), serde_json::to_value(quality)?);
    }
    write_json(&args.out, &json)?;
    for w in quality.warnings() {
        eprintln!("warning: {}: {w}", args.cloud.display());
    }
    eprintln!(
        "ffdkit: fitted {} points: directrix length {:.6}, {} control points, {} skeleton points; \
         coverage {:.3}, RMS residual {:.3e}, elongation {:.1}, {} branch(es), outside {:.2}",
        geometry.cloud.len(),
        ruled.length(),
        ruled.directrix().control_points().len(),
        ruled.skeleton().len(),
        quality.coverage,
        quality.rms_residual,
        quality.elongation,
        quality.branches,
        quality.outside
    );
    Ok(())
}
