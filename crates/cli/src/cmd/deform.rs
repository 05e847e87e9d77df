//! `ffdkit deform CLOUD --ruled RULED.json [--target TARGET.json] [--move I:DX,DY,DZ]…
//! [--twist I:RADIANS]… [--scale-length F] [--keep-section] --out OUT`: deforms a timber by new
//! control points and twist angles (RS-FFD, Sect. 3.2). The target may hold only
//! `control_points` and/or `twist`; the edits apply on top of it, or of the rest surface without
//! one ([`ffdkit_rsffd::edit`]). With `--component NAME`, `--target` is an assembly's
//! `params.json` and both the rest surface and the target come from NAME's entry.

use std::path::{Path, PathBuf};

use anyhow::Context;
use ffdkit_geom::io::Encoding;
use ffdkit_geom::{PointCloud, PropertyValues, Vec3};
use ffdkit_rsffd::assembly::report::PieceParams;
use ffdkit_rsffd::deform::{DeformedModel, Params, PointDeformer};
use ffdkit_rsffd::edit::{Edits, Move, Twist};
use ffdkit_rsffd::embed::Embedder;
use ffdkit_rsffd::file::{RuledSurfaceFile, TargetFile};
use ffdkit_rsffd::ranges;
use ffdkit_rsffd::ruled::RuledSurface;
use indicatif::{ProgressBar, ProgressStyle};
use rayon::prelude::*;

use super::convert::{read_checked, write_warning_losses};
use crate::paths::refuse_input_as_output;

/// Clouds above this many points show a progress bar on stderr.
pub const PROGRESS_THRESHOLD: usize = 100_000;

/// Points embedded and deformed per progress-bar step.
const CHUNK: usize = 65_536;

/// Arguments of `ffdkit deform`.
#[derive(clap::Args, Debug)]
#[command(group(
    clap::ArgGroup::new("deformation")
        .required(true)
        .multiple(true)
        .args(["target", "moves", "twist", "scale_length"])
))]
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
    /// The target: a RULED.json copy with new `control_points` and `twist` (radians) — or only
    /// one of them, the rest from RULED.json —, or with `--component` the `params.json` of an
    /// `ffdkit assemble` run. Without it the edits apply to the rest surface.
    #[arg(long)]
    pub target: Option<PathBuf>,
    /// Take the rest surface and the target of this component (or of its group) from the
    /// `params.json` given as `--target`.
    #[arg(long, requires = "target")]
    pub component: Option<String>,
    /// Move control point I (from 0) of the target's (or rest) directrix by (DX, DY, DZ), in the
    /// cloud's units; repeatable, repeats add up.
    #[arg(long = "move", value_name = "I:DX,DY,DZ", value_parser = |s: &str| s.parse::<Move>())]
    pub moves: Vec<Move>,
    /// Add RADIANS to the twist angle of control point I (the rest's twist is 0); repeatable.
    #[arg(long, value_name = "I:RADIANS", value_parser = |s: &str| s.parse::<Twist>())]
    pub twist: Vec<Twist>,
    /// Stretch the directrix by F along its length: control points scaled by F about the first
    /// one (the start stays, the length becomes exactly F times, the bend scales with it); applied
    /// before the moves.
    #[arg(long, value_name = "F", value_parser = |s: &str| ranges::SCALE_LENGTH.parse(s))]
    pub scale_length: Option<f64>,
    /// Keep the cross-section: no across-grain scaling (r2 = r3 = 0 in Eq. 11), the along-grain
    /// stretch still follows the directrix.
    #[arg(long)]
    pub keep_section: bool,
    /// The deformed cloud to write (same points, order, properties, triangles and header such as
    /// a LAS file's CRS; normals rotated; one `warning:` line lists what its format cannot keep).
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

/// `cloud` deformed by `params` on `ruled` (a copy; see [`deform_cloud_in_place`]).
pub fn deform_cloud(
    cloud: &PointCloud,
    ruled: &RuledSurface,
    params: &Params,
) -> anyhow::Result<PointCloud> {
    let mut out = cloud.clone();
    deform_cloud_in_place(&mut out, ruled, params)?;
    Ok(out)
}

/// Deforms `cloud` by `params` on `ruled`, in place: positions moved, `nx, ny, nz` (float)
/// normals carried with the local frame, every other property unchanged. Each point is embedded
/// and deformed in one pass (no embedding is kept), in parallel; without normals by
/// [`PointDeformer`] (within its stated bound of the exact path). A progress bar on stderr for
/// clouds over [`PROGRESS_THRESHOLD`] points.
pub fn deform_cloud_in_place(
    cloud: &mut PointCloud,
    ruled: &RuledSurface,
    params: &Params,
) -> anyhow::Result<()> {
    let model = DeformedModel::new(ruled, params)?;
    let embedder = Embedder::new(ruled);
    let fast = PointDeformer::new(&model);
    let mut normals: Option<Vec<Vec3>> = match (
        float_property(cloud, "nx"),
        float_property(cloud, "ny"),
        float_property(cloud, "nz"),
    ) {
        (Some(x), Some(y), Some(z)) => Some(
            x.iter()
                .zip(&y)
                .zip(&z)
                .map(|((x, y), z)| Vec3::new(*x, *y, *z))
                .collect(),
        ),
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
    for (k, chunk) in cloud.positions.chunks_mut(CHUNK).enumerate() {
        match &mut normals {
            Some(normals) => {
                let (start, len) = (k * CHUNK, chunk.len());
                chunk
                    .par_iter_mut()
                    .zip(&mut normals[start..start + len])
                    .for_each(|(x, n)| {
                        let e = embedder.embed(x);
                        *x = model.point(&e);
                        *n = model.rotate_normal(&e, n);
                    });
            }
            None => chunk.par_iter_mut().for_each(|x| *x = fast.point(x)),
        }
        bar.inc(chunk.len() as u64);
    }
    bar.finish_and_clear();
    if let Some(normals) = normals {
        for (axis, name) in ["nx", "ny", "nz"].iter().enumerate() {
            set_float_property(cloud, name, normals.iter().map(|n| n[axis]));
        }
    }
    Ok(())
}

/// The rest surface and the base parameters the edits apply to: `--component`'s entry, or
/// `--ruled` with `--target` (or its rest parameters without a target).
fn surface_and_base(args: &Args) -> anyhow::Result<(RuledSurface, Params)> {
    let (ruled, target) = match (&args.ruled, &args.component, &args.target) {
        (_, Some(name), Some(params)) => {
            let (ruled, target) = piece_surfaces(params, name)?;
            (ruled, Some(TargetFile::from(target)))
        }
        (Some(ruled), None, target) => (
            read_json::<RuledSurface>(ruled)?,
            target.as_deref().map(read_json::<TargetFile>).transpose()?,
        ),
        _ => anyhow::bail!("give --ruled RULED.json, or --component NAME with params.json"),
    };
    let base = match (&target, &args.target) {
        (Some(t), Some(path)) => ruled
            .params_from_target(t)
            .with_context(|| format!("{}", path.display()))?,
        _ => ruled.rest_params(),
    };
    Ok((ruled, base))
}

/// What the anisotropy of Eq. 11 does to the section across the grain, as one line: the
/// factors `1 + r2 m` (along the generator, `t`) and `1 + r3 m` (`u`) in % and the area's.
fn section_line(model: &DeformedModel, kept: bool) -> String {
    let k = model.scale();
    let r = model.ruled().options().anisotropy;
    let how = if kept {
        "kept by --keep-section".to_string()
    } else {
        format!(
            "Eq. 11 with r2 = {}, r3 = {}; --keep-section keeps it",
            r[1], r[2]
        )
    };
    format!(
        "ffdkit: cross-section: t (along the generator) {:+.2} %, u {:+.2} %, area {:+.2} % ({how})",
        100.0 * (k.y - 1.0),
        100.0 * (k.z - 1.0),
        100.0 * (k.y * k.z - 1.0),
    )
}

/// Deforms `args.cloud` from `args.ruled` by `args.target` and the edits, and writes `args.out`.
pub fn run(args: Args) -> anyhow::Result<()> {
    let mut inputs: Vec<&Path> = vec![&args.cloud];
    inputs.extend(args.target.as_deref());
    inputs.extend(args.ruled.as_deref());
    refuse_input_as_output(&args.out, &inputs, "--out")?;
    let (ruled, base) = surface_and_base(&args)?;
    let ruled = if args.keep_section {
        ruled.keeping_section()
    } else {
        ruled
    };
    let edits = Edits {
        scale_length: args.scale_length,
        moves: args.moves.clone(),
        twists: args.twist.clone(),
    };
    let params = edits.apply(&base)?;
    let source = match (&args.target, edits.is_empty()) {
        (Some(t), true) => t.display().to_string(),
        (Some(t), false) => format!("{} with the edits", t.display()),
        (None, _) => "the edited rest surface".to_string(),
    };
    let model = DeformedModel::new(&ruled, &params).context(source.clone())?;
    let k = model.scale();
    if k.y <= 0.0 || k.z <= 0.0 {
        anyhow::bail!(
            "{source}: the directrix shrinks by {:.2} %, which turns the section inside out under Eq. 11 (1 + r m = {:.3}, {:.3}); give --keep-section or a smaller change",
            100.0 * (1.0 - model.length() / ruled.length()),
            k.y,
            k.z
        );
    }
    let geometry = read_checked(&args.cloud)?;
    let n = geometry.cloud.len();
    // Deformed in place: the output keeps the input's triangles and header (e.g. a LAS file's CRS).
    let mut deformed = geometry;
    deform_cloud_in_place(&mut deformed.cloud, &ruled, &params)?;
    write_warning_losses(&args.out, deformed, Encoding::Binary)?;
    eprintln!(
        "ffdkit: deformed {n} points: directrix length {:.6} -> {:.6} ({:+.4} %)",
        ruled.length(),
        model.length(),
        100.0 * (model.length() / ruled.length() - 1.0)
    );
    eprintln!("{}", section_line(&model, args.keep_section));
    Ok(())
}
