//! `ffdkit deform CLOUD --ruled RULED.json --target TARGET.json --out OUT`: deforms a timber by new
//! control points and twist angles (RS-FFD, Sect. 3.2). With `--component NAME`, `--target` is an
//! assembly's `params.json` and both the rest surface and the target come from NAME's entry.

use std::path::{Path, PathBuf};

use anyhow::Context;
use ffdkit_geom::io;
use ffdkit_geom::{PointCloud, PropertyValues, Vec3};
use ffdkit_rsffd::assembly::report::PieceParams;
use ffdkit_rsffd::deform::{DeformedModel, Params};
use ffdkit_rsffd::embed::embed;
use ffdkit_rsffd::file::RuledSurfaceFile;
use ffdkit_rsffd::ruled::RuledSurface;
use indicatif::{ProgressBar, ProgressStyle};

use crate::paths::refuse_input_as_output;

/// Clouds above this many points show a progress bar on stderr.
pub const PROGRESS_THRESHOLD: usize = 100_000;

/// Points embedded and deformed per step (bounds the memory of the embedding).
const CHUNK: usize = 65_536;

/// Arguments of `ffdkit deform`.
#[derive(clap::Args, Debug)]
pub struct Args {
    /// The timber's point cloud (PLY, OBJ, STL, E57, LAS/LAZ).
    pub cloud: PathBuf,
    /// Its rest ruled surface (from `ffdkit fit`); not with `--component`.
    #[arg(
        long,
        required_unless_present = "component",
        conflicts_with = "component"
    )]
    pub ruled: Option<PathBuf>,
    /// The target: RULED.json with new `control_points` and `twist` (radians), or with
    /// `--component` the `params.json` of an `ffdkit assemble` run.
    #[arg(long)]
    pub target: PathBuf,
    /// Take the rest surface and the target of this component (or of its group) from the
    /// `params.json` given as `--target`.
    #[arg(long)]
    pub component: Option<String>,
    /// The deformed cloud to write (same points, order and properties; normals rotated).
    #[arg(long)]
    pub out: PathBuf,
}

/// Reads a JSON file into `T`, naming the file in errors.
fn read_json<T: serde::de::DeserializeOwned>(path: &Path) -> anyhow::Result<T> {
    let text = std::fs::read_to_string(path).with_context(|| format!("{}", path.display()))?;
    serde_json::from_str(&text).with_context(|| format!("{}", path.display()))
}

/// The rest surface and target of component `name` (or of the group it belongs to) from an
/// assembly's `params.json`.
fn piece_surfaces(path: &Path, name: &str) -> anyhow::Result<(RuledSurface, RuledSurfaceFile)> {
    let pieces: Vec<PieceParams> = read_json(path)?;
    let piece = pieces
        .into_iter()
        .find(|p| p.name == name || p.members.iter().any(|m| m == name))
        .with_context(|| format!("{}: no component named \"{name}\"", path.display()))?;
    let ruled = RuledSurface::try_from(piece.ruled)
        .with_context(|| format!("{}: component \"{name}\"", path.display()))?;
    Ok((ruled, piece.target))
}

/// The float values of property `name`, if the cloud has it as `f32`/`f64`.
fn float_property(cloud: &PointCloud, name: &str) -> Option<Vec<f64>> {
    let p = cloud.property(name)?;
    matches!(p.values, PropertyValues::F32(_) | PropertyValues::F64(_))
        .then(|| (0..p.values.len()).map(|i| p.values.get_f64(i)).collect())
}

/// Writes `values` back into the float property `name`, in its own precision.
fn set_float_property(cloud: &mut PointCloud, name: &str, values: impl Iterator<Item = f64>) {
    if let Some(p) = cloud.properties.iter_mut().find(|p| p.name == name) {
        match &mut p.values {
            PropertyValues::F32(v) => v.iter_mut().zip(values).for_each(|(x, n)| *x = n as f32),
            PropertyValues::F64(v) => v.iter_mut().zip(values).for_each(|(x, n)| *x = n),
            _ => {}
        }
    }
}

/// `cloud` deformed by `params` on `ruled`: positions moved, `nx, ny, nz` (float) normals carried
/// with the local frame, every other property unchanged. A progress bar on stderr for clouds over
/// [`PROGRESS_THRESHOLD`] points.
pub fn deform_cloud(
    cloud: &PointCloud,
    ruled: &RuledSurface,
    params: &Params,
) -> anyhow::Result<PointCloud> {
    let model = DeformedModel::new(ruled, params)?;
    let normals = match (
        float_property(cloud, "nx"),
        float_property(cloud, "ny"),
        float_property(cloud, "nz"),
    ) {
        (Some(x), Some(y), Some(z)) => Some((x, y, z)),
        _ => None,
    };
    let bar = if cloud.len() > PROGRESS_THRESHOLD {
        let bar = ProgressBar::new(cloud.len() as u64);
        bar.set_style(
            ProgressStyle::with_template("{msg} [{bar:40}] {human_pos}/{human_len} points ({eta})")
                .expect("valid template"),
        );
        bar.set_message("deforming");
        bar
    } else {
        ProgressBar::hidden()
    };
    let mut out = cloud.clone();
    let mut rotated = Vec::with_capacity(if normals.is_some() { cloud.len() } else { 0 });
    for (k, chunk) in cloud.positions.chunks(CHUNK).enumerate() {
        let embedding = embed(ruled, chunk);
        let start = k * CHUNK;
        out.positions[start..start + chunk.len()].copy_from_slice(&model.deform(&embedding));
        if let Some((x, y, z)) = &normals {
            rotated.extend(embedding.points().iter().enumerate().map(|(i, e)| {
                let j = start + i;
                model.rotate_normal(e, &Vec3::new(x[j], y[j], z[j]))
            }));
        }
        bar.inc(chunk.len() as u64);
    }
    bar.finish_and_clear();
    if normals.is_some() {
        for (axis, name) in ["nx", "ny", "nz"].iter().enumerate() {
            set_float_property(&mut out, name, rotated.iter().map(|n| n[axis]));
        }
    }
    Ok(out)
}

/// Deforms `args.cloud` from `args.ruled` to `args.target` and writes `args.out`.
pub fn run(args: Args) -> anyhow::Result<()> {
    let mut inputs: Vec<&Path> = vec![&args.cloud, &args.target];
    inputs.extend(args.ruled.as_deref());
    refuse_input_as_output(&args.out, &inputs, "--out")?;
    let (ruled, target): (RuledSurface, RuledSurfaceFile) = match (&args.ruled, &args.component) {
        (Some(ruled), _) => (read_json(ruled)?, read_json(&args.target)?),
        (None, Some(name)) => piece_surfaces(&args.target, name)?,
        (None, None) => {
            anyhow::bail!("give --ruled RULED.json, or --component NAME with params.json")
        }
    };
    let params = ruled
        .params_from_file(&target)
        .with_context(|| format!("{}", args.target.display()))?;
    let length = DeformedModel::new(&ruled, &params)
        .with_context(|| format!("{}", args.target.display()))?
        .length();
    let cloud = io::read_cloud(&args.cloud)?;
    let out = deform_cloud(&cloud, &ruled, &params)?;
    io::write_cloud(&args.out, &out)?;
    eprintln!(
        "ffdkit: deformed {} points: directrix length {:.6} -> {:.6} ({:+.4} %)",
        cloud.len(),
        ruled.length(),
        length,
        100.0 * (length / ruled.length() - 1.0)
    );
    Ok(())
}
