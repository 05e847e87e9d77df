//! `ffdkit compare DIR_A DIR_B [--json OUT]`: per component and overall RMS and max distance
//! between same-index points of same-named clouds ([`ffdkit_rsffd::compare`]).

use std::path::{Path, PathBuf};

use ffdkit_geom::io::atomic::write_atomic;
use ffdkit_rsffd::compare::compare_dirs;

use crate::paths::{Output, check_outputs};

/// Arguments of `ffdkit compare`.
#[derive(clap::Args, Debug)]
pub struct Args {
    /// First directory (`components/*.ply` or `*.ply`).
    pub dir_a: PathBuf,
    /// Second directory.
    pub dir_b: PathBuf,
    /// Also write the comparison as JSON here.
    #[arg(long)]
    pub json: Option<PathBuf>,
}

/// Every file directly in `dir` and in `dir/components` (what [`compare_dirs`] may read).
fn files_under(dir: &Path) -> Vec<PathBuf> {
    [dir.to_path_buf(), dir.join("components")]
        .iter()
        .filter_map(|d| std::fs::read_dir(d).ok())
        .flatten()
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| p.is_file())
        .collect()
}

/// Compares and prints a table (and writes JSON when asked).
pub fn run(args: Args) -> anyhow::Result<()> {
    if let Some(json) = &args.json {
        let inputs: Vec<PathBuf> = [&args.dir_a, &args.dir_b]
            .iter()
            .flat_map(|d| files_under(d))
            .collect();
        let inputs: Vec<&Path> = inputs.iter().map(PathBuf::as_path).collect();
        check_outputs(&inputs, &[Output::File(json, "--json")])?;
    }
    let c = compare_dirs(&args.dir_a, &args.dir_b)?;
    println!(
        "{:<24} {:>10} {:>12} {:>12}",
        "component", "points", "rms", "max"
    );
    for d in &c.components {
        println!(
            "{:<24} {:>10} {:>12.6} {:>12.6}",
            d.name, d.points, d.rms, d.max
        );
    }
    println!(
        "{:<24} {:>10} {:>12.6} {:>12.6}",
        "overall", c.points, c.rms, c.max
    );
    for (names, dir) in [(&c.only_in_a, &args.dir_a), (&c.only_in_b, &args.dir_b)] {
        if !names.is_empty() {
            eprintln!("ffdkit: only in {}: {}", dir.display(), names.join(", "));
        }
    }
    if let Some(path) = &args.json {
        let text = serde_json::to_string_pretty(&c)?;
        write_atomic(path, |w| w.write_all(text.as_bytes()))?;
    }
    Ok(())
}
