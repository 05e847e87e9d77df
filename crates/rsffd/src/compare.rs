//! Comparing two sets of same-named clouds point by point (`ffdkit compare`):
//! how a restoration is measured against a reference.
//!
//! For each name present in both directories, with `n` points in the same order:
//!
//! ```text
//! d_i = ‖a_i − b_i‖,   rms = sqrt((1/n) Σ_i d_i²),   max = max_i d_i
//! overall: the same over the points of every component together
//! ```
//!
//! A directory's clouds are `DIR/components/*.ply` when that folder exists, else `DIR/*.ply`.

use std::path::{Path, PathBuf};

use ffdkit_geom::Vec3;
use serde::Serialize;

use crate::RsffdError;

/// The distances of one component.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ComponentDistance {
    /// The cloud's name (file stem).
    pub name: String,
    /// Points compared.
    pub points: usize,
    /// Root-mean-square distance, input units.
    pub rms: f64,
    /// Largest distance.
    pub max: f64,
}

/// The comparison of two directories.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Comparison {
    /// Per common name, sorted by name.
    pub components: Vec<ComponentDistance>,
    /// Points compared in total.
    pub points: usize,
    /// RMS over all points.
    pub rms: f64,
    /// Largest distance over all points.
    pub max: f64,
    /// Names only in the first directory.
    pub only_in_a: Vec<String>,
    /// Names only in the second directory.
    pub only_in_b: Vec<String>,
}

/// The `.ply` clouds of `dir` (module documentation), sorted by name.
fn clouds_in(dir: &Path) -> Result<Vec<(String, PathBuf)>, RsffdError> {
    let sub = dir.join("components");
    let root = if sub.is_dir() { sub } else { dir.to_path_buf() };
    let io = |e| ffdkit_geom::GeomError::Io {
        path: root.clone(),
        source: e,
    };
    let mut out = Vec::new();
    for entry in std::fs::read_dir(&root).map_err(io)? {
        let path = entry.map_err(io)?.path();
        let stem = path
            .file_stem()
            .and_then(|s| s.to_str())
            .map(str::to_string);
        if let (true, Some(stem)) = (
            path.extension()
                .is_some_and(|e| e.eq_ignore_ascii_case("ply")),
            stem,
        ) {
            out.push((stem, path));
        }
    }
    out.sort();
    Ok(out)
}

/// `(Σ d², max d)` over same-index points.
fn distances(a: &[Vec3], b: &[Vec3]) -> (f64, f64) {
    a.iter().zip(b).fold((0.0, 0.0), |(s, m), (p, q)| {
        let d = (p - q).norm();
        (s + d * d, f64::max(m, d))
    })
}

/// Compares the same-named clouds of `a` and `b` (module documentation).
///
/// # Errors
/// [`RsffdError::Geom`] for an unreadable directory or cloud; [`RsffdError::InvalidParameter`]
/// when the directories share no cloud name, or two same-named clouds differ in point count
/// (naming the cloud).
pub fn compare_dirs(a: &Path, b: &Path) -> Result<Comparison, RsffdError> {
    let (la, lb) = (clouds_in(a)?, clouds_in(b)?);
    let mut components = Vec::new();
    let (mut sum, mut max, mut points) = (0.0, 0.0_f64, 0);
    for (name, pa) in &la {
        let Some((_, pb)) = lb.iter().find(|(n, _)| n == name) else {
            continue;
        };
        let ca = ffdkit_geom::io::read_cloud(pa)?;
        let cb = ffdkit_geom::io::read_cloud(pb)?;
        if ca.len() != cb.len() {
            return Err(RsffdError::invalid(
                "point count",
                cb.len() as f64,
                format!(
                    "{} has {} points, {} has {}; compare clouds with the same points in the same order",
                    pa.display(),
                    ca.len(),
                    pb.display(),
                    cb.len()
                ),
            ));
        }
        let (s, m) = distances(&ca.positions, &cb.positions);
        let n = ca.len();
        components.push(ComponentDistance {
            name: name.clone(),
            points: n,
            rms: if n > 0 { (s / n as f64).sqrt() } else { 0.0 },
            max: m,
        });
        sum += s;
        max = max.max(m);
        points += n;
    }
    if components.is_empty() {
        return Err(RsffdError::invalid(
            "common clouds",
            0.0,
            format!(
                "{} and {} share no .ply cloud name (looked in components/ or the directory itself)",
                a.display(),
                b.display()
            ),
        ));
    }
    let names = |l: &[(String, PathBuf)], other: &[(String, PathBuf)]| {
        l.iter()
            .filter(|(n, _)| !other.iter().any(|(m, _)| m == n))
            .map(|(n, _)| n.clone())
            .collect()
    };
    Ok(Comparison {
        only_in_a: names(&la, &lb),
        only_in_b: names(&lb, &la),
        components,
        points,
        rms: if points > 0 {
            (sum / points as f64).sqrt()
        } else {
            0.0
        },
        max,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use ffdkit_geom::PointCloud;
    use ffdkit_geom::io::write_cloud;

    #[test]
    fn rms_and_max_against_hand_values() {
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
        write_cloud(
            &a.join("components/t.ply"),
            &PointCloud::from_positions(p.clone()),
        )
        .unwrap();
        write_cloud(&b.join("t.ply"), &PointCloud::from_positions(q)).unwrap();
        write_cloud(&b.join("extra.ply"), &PointCloud::from_positions(p)).unwrap();
        let c = compare_dirs(&a, &b).unwrap();
        // d = (3, 0, 4): rms = sqrt(25/3), max = 4.
        assert_eq!(c.components.len(), 1);
        assert!((c.rms - (25.0_f64 / 3.0).sqrt()).abs() < 1e-6);
        assert!((c.max - 4.0).abs() < 1e-6);
        assert_eq!(c.only_in_b, vec!["extra".to_string()]);
        let same = compare_dirs(&a, &a.join("components")).unwrap();
        assert_eq!((same.rms, same.max), (0.0, 0.0));
    }
}
