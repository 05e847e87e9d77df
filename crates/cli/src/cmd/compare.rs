//! `ffdkit compare DIR_A DIR_B [--json OUT]`: per component and overall RMS and max distance
//! between same-index points of same-named clouds ([`ffdkit_rsffd::compare`]).
//!
//! A directory's clouds are the `.ply`, `.las` and `.laz` files of `DIR/components` when that
//! folder exists (a run folder of `ffdkit assemble`, which writes a LAS/LAZ component in its own
//! format), else of `DIR`, each named by its file stem.

use std::path::{Path, PathBuf};

use anyhow::Context;
use ffdkit_geom::io::Format;
use ffdkit_geom::io::atomic::write_atomic;
use ffdkit_rsffd::compare::{Comparison, NamedCloud, compare};

use crate::paths::{Output, check_outputs};

/// Arguments of `ffdkit compare`.
#[derive(clap::Args, Debug)]
pub struct Args {
    /// First directory (its `components/` clouds, or its own: `.ply`, `.las`, `.laz`).
    pub dir_a: PathBuf,
    /// Second directory.
    pub dir_b: PathBuf,
    /// Also write the comparison as JSON here.
    #[arg(long)]
    pub json: Option<PathBuf>,
}

/// The folder holding `dir`'s clouds (module documentation).
fn cloud_folder(dir: &Path) -> PathBuf {
    let sub = dir.join("components");
    if sub.is_dir() { sub } else { dir.to_path_buf() }
}

/// The formats a run folder's clouds are written in (`ffdkit assemble`): PLY, or a LAS/LAZ
/// component's own format.
const RUN_CLOUD_FORMATS: [Format; 3] = [Format::Ply, Format::Las, Format::Laz];

/// The file of component `name` in the run folder `dir`: `components/NAME.ply`, or `.las` /
/// `.laz` when that is the one there.
pub(crate) fn component_file(dir: &Path, name: &str) -> PathBuf {
    let file = |f: Format| {
        dir.join("components")
            .join(format!("{name}.{}", f.extension()))
    };
    RUN_CLOUD_FORMATS
        .into_iter()
        .map(file)
        .find(|p| p.is_file())
        .unwrap_or_else(|| file(Format::Ply))
}

/// The clouds of `dir` (module documentation), read, sorted by name.
///
/// # Errors
/// An unreadable folder or cloud, or two clouds of one name (`a.ply` and `a.las`).
fn clouds_in(dir: &Path) -> anyhow::Result<Vec<NamedCloud>> {
    let root = cloud_folder(dir);
    let mut paths = Vec::new();
    for entry in std::fs::read_dir(&root).with_context(|| format!("listing {}", root.display()))? {
        let path = entry
            .with_context(|| format!("listing {}", root.display()))?
            .path();
        let is_cloud = Format::from_path(&path).is_ok_and(|f| RUN_CLOUD_FORMATS.contains(&f));
        if let (true, Some(stem)) = (is_cloud, path.file_stem().and_then(|s| s.to_str())) {
            paths.push((stem.to_string(), path.clone()));
        }
    }
    paths.sort();
    if let Some(w) = paths.windows(2).find(|w| w[0].0 == w[1].0) {
        anyhow::bail!(
            "{} and {}: two clouds named {:?}; keep one",
            w[0].1.display(),
            w[1].1.display(),
            w[0].0
        );
    }
    paths
        .into_iter()
        .map(|(name, path)| Ok((name, ffdkit_geom::io::read_cloud(&path)?.positions)))
        .collect()
}

/// Compares the same-named clouds of directories `a` and `b` (module documentation).
///
/// # Errors
/// An unreadable directory or cloud; no common name, or two same-named clouds of different
/// point counts (naming both directories).
pub fn compare_dirs(a: &Path, b: &Path) -> anyhow::Result<Comparison> {
    let (la, lb) = (clouds_in(a)?, clouds_in(b)?);
    compare(&la, &lb).with_context(|| {
        format!(
            "{} against {} (clouds in components/ or the directory itself)",
            cloud_folder(a).display(),
            cloud_folder(b).display()
        )
    })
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

#[cfg(test)]
mod tests {
    use super::*;
    use ffdkit_geom::io::write_cloud;
    use ffdkit_geom::{PointCloud, Vec3};

    #[test]
    fn a_run_folder_is_read_from_components_and_a_plain_one_from_itself() {
        let dir = tempfile::tempdir().unwrap();
        let (a, b) = (dir.path().join("a"), dir.path().join("b"));
        std::fs::create_dir_all(a.join("components")).unwrap();
        std::fs::create_dir_all(&b).unwrap();
        let p = vec![Vec3::zeros(), Vec3::x(), Vec3::y()];
        let q = vec![
            Vec3::new(0.0, 0.0, 3.0),
            Vec3::x(),
            Vec3::new(0.0, 5.0, 0.0),
        ];
        let cloud = |v: &[Vec3]| PointCloud::from_positions(v.to_vec());
        write_cloud(&a.join("components/t.ply"), &cloud(&p)).unwrap();
        // Beside components/, not one of a's clouds.
        write_cloud(&a.join("stray.ply"), &cloud(&p)).unwrap();
        write_cloud(&b.join("t.ply"), &cloud(&q)).unwrap();
        write_cloud(&b.join("extra.ply"), &cloud(&p)).unwrap();
        std::fs::write(b.join("notes.txt"), "not a cloud").unwrap();
        let c = compare_dirs(&a, &b).unwrap();
        // d = (3, 0, 4): rms = sqrt(25/3), max = 4 (f32 PLY coordinates).
        assert_eq!(c.components.len(), 1);
        assert!((c.rms - (25.0_f64 / 3.0).sqrt()).abs() < 1e-6);
        assert!((c.max - 4.0).abs() < 1e-6);
        assert_eq!(c.only_in_b, vec!["extra".to_string()]);
        assert!(c.only_in_a.is_empty());
        let same = compare_dirs(&a, &a.join("components")).unwrap();
        assert_eq!((same.rms, same.max), (0.0, 0.0));
        let e = format!(
            "{:#}",
            compare_dirs(&a, &dir.path().join("missing")).unwrap_err()
        );
        assert!(e.contains("missing"), "{e}");
        let empty = dir.path().join("empty");
        std::fs::create_dir_all(&empty).unwrap();
        let e = format!("{:#}", compare_dirs(&a, &empty).unwrap_err());
        assert!(
            e.contains("share no cloud name") && e.contains("empty"),
            "{e}"
        );
    }

    #[test]
    fn las_and_laz_clouds_count_and_two_of_one_name_are_refused() {
        let dir = tempfile::tempdir().unwrap();
        let (a, b) = (dir.path().join("a"), dir.path().join("b"));
        std::fs::create_dir_all(a.join("components")).unwrap();
        std::fs::create_dir_all(&b).unwrap();
        let p = vec![Vec3::zeros(), Vec3::x(), Vec3::y()];
        let cloud = PointCloud::from_positions(p);
        write_cloud(&a.join("components/t.laz"), &cloud).unwrap();
        write_cloud(&b.join("t.las"), &cloud).unwrap();
        assert_eq!(component_file(&a, "t"), a.join("components/t.laz"));
        assert_eq!(component_file(&a, "u"), a.join("components/u.ply"));
        let c = compare_dirs(&a, &b).unwrap();
        assert_eq!((c.components.len(), c.points), (1, 3));
        assert!(c.max < 1e-6, "{}", c.max);
        write_cloud(&b.join("t.ply"), &cloud).unwrap();
        let e = format!("{:#}", compare_dirs(&a, &b).unwrap_err());
        assert!(e.contains("two clouds named \"t\""), "{e}");
    }
}
