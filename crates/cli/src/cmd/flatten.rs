//! `ffdkit flatten CLOUD --out OUT [--ruled-out RULED.json] [--projection]`: straightens a
//! timber's directrix (RS-FFD, Exp. 2), keeping its length unless `--projection`.

use std::path::{Path, PathBuf};

use ffdkit_geom::io::{Encoding, Geometry};
use ffdkit_rsffd::flatten::{FlattenMode, flatten};

use super::convert::write_warning_losses;
use super::deform::deform_cloud;
use super::fit::{FitArgs, fit_cloud, write_json};
use crate::paths::{Output, check_outputs};
use crate::run_folder::FileSet;

/// Arguments of `ffdkit flatten`.
#[derive(clap::Args, Debug)]
pub struct Args {
    /// The timber's point cloud (PLY, OBJ, STL, E57, LAS/LAZ).
    pub cloud: PathBuf,
    /// The flattened cloud to write (same points, order and properties; normals rotated).
    #[arg(long)]
    pub out: PathBuf,
    /// Also write the fitted rest ruled surface (JSON).
    #[arg(long)]
    pub ruled_out: Option<PathBuf>,
    /// The paper's plain projection of the control points onto the line (shortens bent timbers)
    /// instead of keeping the directrix length.
    #[arg(long)]
    pub projection: bool,
    #[command(flatten)]
    pub fit: FitArgs,
}

/// Fits, flattens and writes `args.out` (and `args.ruled_out`) as a set ([`FileSet`]: both or
/// neither, earlier files kept on a failure), reporting the length change.
pub fn run(args: Args) -> anyhow::Result<()> {
    let mut outputs = vec![Output::File(&args.out, "--out")];
    outputs.extend(
        args.ruled_out
            .as_deref()
            .map(|p| Output::File(p, "--ruled-out")),
    );
    check_outputs(&[&args.cloud], &outputs)?;
    let targets: Vec<&Path> = outputs.iter().map(Output::path).collect();
    let set = FileSet::create(&targets)?;
    let (geometry, ruled) = fit_cloud(&args.cloud, &args.fit)?;
    let n = geometry.cloud.len();
    let mode = if args.projection {
        FlattenMode::Projection
    } else {
        FlattenMode::KeepLength
    };
    let flat = flatten(&ruled, mode)?;
    // The flattened cloud keeps the input's triangles and header (e.g. a LAS file's CRS).
    let out = Geometry {
        cloud: deform_cloud(&geometry.cloud, &ruled, &flat.params)?,
        ..geometry
    };
    if let Some(path) = &args.ruled_out {
        write_json(&set.path(path), &ruled)?;
    }
    write_warning_losses(&set.path(&args.out), out, Encoding::Binary)?;
    set.commit()?;
    eprintln!(
        "ffdkit: flattened {} points: directrix length {:.6} -> {:.6} ({:+.4} %)",
        n,
        flat.length_before,
        flat.length_after,
        100.0 * flat.length_change()
    );
    Ok(())
}
