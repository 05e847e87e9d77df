//! `ffdkit info FILE [--json]`: what ffdkit reads in a file.

use std::path::PathBuf;

use ffdkit_geom::Scalar;
use ffdkit_geom::io::{self, Format};

/// Arguments of `ffdkit info`.
#[derive(clap::Args)]
pub struct Args {
    /// A point cloud or mesh (PLY, OBJ, STL, E57, LAS/LAZ).
    pub file: PathBuf,
    /// Print one JSON object instead of text.
    #[arg(long)]
    pub json: bool,
}

/// Prints the format, point (vertex) and triangle counts, bounds, and the properties with their
/// types of `args.file`.
pub fn run(args: Args) -> anyhow::Result<()> {
    let format = Format::from_path(&args.file)?;
    let geometry = io::read(&args.file)?;
    super::convert::warn_read(&args.file, &geometry);
    let cloud = &geometry.cloud;
    let (lo, hi) = cloud
        .bounds()
        .ok_or_else(|| anyhow::anyhow!("{}: no points", args.file.display()))?;
    let properties: Vec<(&str, &str)> = cloud
        .properties
        .iter()
        .map(|p| (p.name.as_str(), type_name(p.values.scalar())))
        .collect();
    if args.json {
        let info = serde_json::json!({
            "file": args.file.display().to_string(),
            "format": format.name(),
            "points": cloud.len(),
            "triangles": geometry.triangles.len(),
            "position_type": type_name(cloud.position_scalar),
            "bounds": { "min": [lo.x, lo.y, lo.z], "max": [hi.x, hi.y, hi.z] },
            "properties": properties.iter().map(|(n, t)| serde_json::json!({ "name": n, "type": t })).collect::<Vec<_>>(),
        });
        println!("{info}");
    } else {
        println!("file:       {}", args.file.display());
        println!("format:     {}", format.name());
        println!("points:     {}", cloud.len());
        println!("triangles:  {}", geometry.triangles.len());
        println!("positions:  {}", type_name(cloud.position_scalar));
        println!(
            "bounds:     min ({}, {}, {})  max ({}, {}, {})",
            lo.x, lo.y, lo.z, hi.x, hi.y, hi.z
        );
        let list: Vec<String> = properties
            .iter()
            .map(|(n, t)| format!("{n} ({t})"))
            .collect();
        println!(
            "properties: {}",
            if list.is_empty() {
                "none".to_string()
            } else {
                list.join(", ")
            }
        );
    }
    Ok(())
}

/// The Rust name of a scalar type (`u8`, `f32`, …).
fn type_name(s: Scalar) -> &'static str {
    match s {
        Scalar::I8 => "i8",
        Scalar::U8 => "u8",
        Scalar::I16 => "i16",
        Scalar::U16 => "u16",
        Scalar::I32 => "i32",
        Scalar::U32 => "u32",
        Scalar::F32 => "f32",
        Scalar::F64 => "f64",
    }
}
