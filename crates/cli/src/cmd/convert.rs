//! `ffdkit convert IN OUT [--ascii]`: converts between geometry formats by extension.

use std::path::{Path, PathBuf};

use ffdkit_geom::io::{self, Encoding, Format, Geometry};

use crate::paths::refuse_input_as_output;

/// Arguments of `ffdkit convert`.
#[derive(clap::Args)]
pub struct Args {
    /// The file to read (PLY, OBJ, OFF, STL, E57, LAS/LAZ).
    pub input: PathBuf,
    /// The file to write (PLY, OBJ, OFF, STL, E57, LAS/LAZ, glTF `.glb`); never the input.
    pub output: PathBuf,
    /// Write PLY as ASCII instead of binary little-endian.
    #[arg(long)]
    pub ascii: bool,
}

/// Prints one `warning:` line naming `path` for each thing its reader changed: `f32` positions
/// too coarse for the cloud ([`io::coarse_f32_positions`]) and the reader's own
/// [`read_warnings`](ffdkit_geom::io::Metadata::read_warnings) (e.g. E57 colour scaled to 8 bits).
pub(crate) fn warn_read(path: &Path, geometry: &Geometry) {
    let coarse = io::coarse_f32_positions(&geometry.cloud);
    for w in coarse.iter().chain(&geometry.metadata.read_warnings) {
        eprintln!("warning: {}: {w}", path.display());
    }
}

/// Reads `path` (every reader validates its points: at least one, all finite; [`io::read`])
/// and prints what its reader changed ([`warn_read`]).
pub(crate) fn read_checked(path: &Path) -> anyhow::Result<Geometry> {
    let geometry = io::read(path)?;
    warn_read(path, &geometry);
    Ok(geometry)
}

/// Writes `geometry` to `path` in the format its extension names, after one `warning:` line
/// listing whatever that format cannot keep (properties; triangles, dropped when it stores
/// points only). Returns what was written.
pub(crate) fn write_warning_losses(
    path: &Path,
    mut geometry: Geometry,
    encoding: Encoding,
) -> anyhow::Result<Geometry> {
    let format = Format::from_path(path)?;
    let mut losses = format.losses(&geometry)?;
    if !format.holds_triangles() && !geometry.triangles.is_empty() {
        losses.push(format!(
            "{} stores points only; the {} triangles are dropped and the vertices written",
            format.name(),
            geometry.triangles.len()
        ));
        geometry.triangles.clear();
    }
    if !losses.is_empty() {
        eprintln!("warning: {}", losses.join("; "));
    }
    io::write_geometry(path, &geometry, encoding)?;
    Ok(geometry)
}

/// Reads `args.input` and writes it to `args.output` in the format its extension names, keeping
/// every property the output format can store and warning about the others. Triangles are
/// dropped, with a warning, when the output stores points only. The output appears only when the
/// write succeeded.
pub fn run(args: Args) -> anyhow::Result<()> {
    refuse_input_as_output(&args.output, &[&args.input], "output file")?;
    let format = Format::from_path(&args.output)?;
    let encoding = if args.ascii {
        Encoding::Ascii
    } else {
        Encoding::Binary
    };
    let geometry = io::read(&args.input)?;
    warn_read(&args.input, &geometry);
    let geometry = write_warning_losses(&args.output, geometry, encoding)?;
    println!(
        "{}: {} points, {} triangles ({})",
        args.output.display(),
        geometry.cloud.len(),
        geometry.triangles.len(),
        format.name()
    );
    Ok(())
}
