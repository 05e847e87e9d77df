//! Comparing two sets of same-named clouds point by point: how a restoration is measured
//! against a reference.
//!
//! For each name present in both sets, with `n` points in the same order:
//!
//! ```text
//! d_i = ‖a_i − b_i‖,   rms = sqrt((1/n) Σ_i d_i²),   max = max_i d_i
//! overall: the same over the points of every component together
//! ```
//!
//! Where the clouds come from (files, a run folder) is the caller's business.

use ffdkit_geom::Vec3;
use serde::Serialize;

use crate::RsffdError;

/// The distances of one component.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ComponentDistance {
    /// The cloud's name.
    pub name: String,
    /// Points compared.
    pub points: usize,
    /// Root-mean-square distance, input units.
    pub rms: f64,
    /// Largest distance.
    pub max: f64,
}

/// The comparison of two sets of clouds.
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
    /// Names only in the first set, sorted.
    pub only_in_a: Vec<String>,
    /// Names only in the second set, sorted.
    pub only_in_b: Vec<String>,
}

/// `(Σ d², max d)` over same-index points.
fn distances(a: &[Vec3], b: &[Vec3]) -> (f64, f64) {
    a.iter().zip(b).fold((0.0, 0.0), |(s, m), (p, q)| {
        let d = (p - q).norm();
        (s + d * d, f64::max(m, d))
    })
}

/// A cloud and its name: the positions of one component.
pub type NamedCloud = (String, Vec<Vec3>);

/// Compares the same-named clouds of `a` and `b` (module documentation); names are matched
/// exactly, whatever the order of either set.
///
/// # Errors
/// [`RsffdError::InvalidParameter`] when the sets share no cloud name, or two same-named clouds
/// differ in point count (naming the cloud).
pub fn compare(a: &[NamedCloud], b: &[NamedCloud]) -> Result<Comparison, RsffdError> {
    let mut components = Vec::new();
    let (mut sum, mut max, mut points) = (0.0, 0.0_f64, 0);
    for (name, pa) in a {
        let Some((_, pb)) = b.iter().find(|(n, _)| n == name) else {
            continue;
        };
        if pa.len() != pb.len() {
            return Err(RsffdError::invalid(
                "point count",
                pb.len() as f64,
                format!(
                    "cloud `{name}` has {} points in the first set and {} in the second; compare clouds with the same points in the same order",
                    pa.len(),
                    pb.len()
                ),
            ));
        }
        let (s, m) = distances(pa, pb);
        let n = pa.len();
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
            "the two sets share no cloud name; name the clouds of a restoration as those of its reference",
        ));
    }
    components.sort_by(|x, y| x.name.cmp(&y.name));
    let only = |l: &[NamedCloud], other: &[NamedCloud]| {
        let mut names: Vec<String> = l
            .iter()
            .filter(|(n, _)| !other.iter().any(|(m, _)| m == n))
            .map(|(n, _)| n.clone())
            .collect();
        names.sort();
        names
    };
    Ok(Comparison {
        only_in_a: only(a, b),
        only_in_b: only(b, a),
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

    #[test]
    fn rms_and_max_against_hand_values() {
        let p = vec![Vec3::zeros(), Vec3::x(), Vec3::y()];
        let q = vec![
            Vec3::new(0.0, 0.0, 3.0),
            Vec3::x(),
            Vec3::new(0.0, 5.0, 0.0),
        ];
        let a = vec![("t".to_string(), p.clone())];
        let b = vec![("extra".to_string(), p.clone()), ("t".to_string(), q)];
        let c = compare(&a, &b).unwrap();
        // d = (3, 0, 4): rms = sqrt(25/3), max = 4.
        assert_eq!(c.components.len(), 1);
        assert!((c.rms - (25.0_f64 / 3.0).sqrt()).abs() < 1e-12);
        assert!((c.max - 4.0).abs() < 1e-12);
        assert_eq!(c.only_in_b, vec!["extra".to_string()]);
        assert!(c.only_in_a.is_empty());
        let same = compare(&a, &a).unwrap();
        assert_eq!((same.rms, same.max), (0.0, 0.0));
    }

    #[test]
    fn overall_pools_the_points_and_mismatches_are_errors() {
        // Two components: one point off by 1, two points off by 2 → overall sqrt((1 + 8) / 3).
        let z = |n: usize| vec![Vec3::zeros(); n];
        let a = vec![("u".to_string(), z(1)), ("v".to_string(), z(2))];
        let b = vec![
            ("v".to_string(), vec![Vec3::new(2.0, 0.0, 0.0); 2]),
            ("u".to_string(), vec![Vec3::new(0.0, 1.0, 0.0)]),
        ];
        let c = compare(&a, &b).unwrap();
        assert_eq!(c.points, 3);
        assert!((c.rms - 3.0_f64.sqrt()).abs() < 1e-12);
        assert_eq!(c.max, 2.0);
        assert_eq!(c.components[0].name, "u");
        let short = vec![("u".to_string(), z(2))];
        let e = compare(&a, &short).unwrap_err().to_string();
        assert!(
            e.contains("cloud `u` has 1 points in the first set and 2"),
            "{e}"
        );
        assert!(compare(&a, &[("w".to_string(), z(1))]).is_err());
    }
}
