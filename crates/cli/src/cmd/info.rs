//! `ffdkit info FILE`: what ffdkit reads in a file.

use std::path::PathBuf;

/// Arguments of `ffdkit info`.
#[derive(clap::Args)]
pub struct Args {
    /// A point cloud or mesh (PLY, OBJ, STL, E57, LAS/LAZ).
    pub file: PathBuf,
}

/// Prints counts, bounds and properties of `args.file`.
pub fn run(args: Args) -> anyhow::Result<()> {
    anyhow::bail!("{}: reading is not implemented yet", args.file.display())
}
