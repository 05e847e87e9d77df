//! `ffdkit report RUN_DIR`: writes `RUN_DIR/report.html` for an assembly or vdm run
//! (`ffdkit report DIR/NAME.json` writes `DIR/NAME.report.html` for one vdm result).

use std::path::PathBuf;

/// Arguments of `ffdkit report`.
#[derive(clap::Args)]
pub struct Args {
    /// A directory written by `ffdkit assemble --out DIR`, the directory of a `ffdkit vdm`
    /// result (OUT.json beside OUT.obj/.ply/.stl and its PNGs), or that OUT.json.
    pub run_dir: PathBuf,
}

/// Writes the report and prints its path.
pub fn run(args: Args) -> anyhow::Result<()> {
    let path = crate::report::write(&args.run_dir)?;
    println!("{}", path.display());
    Ok(())
}
