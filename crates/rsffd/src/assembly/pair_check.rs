//! Checking correspondence pairs against the clouds before solving.
//!
//! A pair `(x_a, x_b)` says that a point of component `a` and one of component `b` belong
//! together, so each end must lie on its own cloud. Pairs typed in the wrong units, with `a` and
//! `b` swapped or with a slip of the keyboard pull the assembly apart silently; so every end is
//! measured against its own cloud:
//!
//! ```text
//! far(x, C) ⇔ dist(x, C) > max(λ, FAR_SPACINGS · spacing(C))
//! spacing(C) = median over (a sample of) C of the distance to the nearest other point
//! ```
//!
//! A set whose far pairs are most of it is explained where it can be: its coordinates fit after
//! ×1000 or ×0.001 (the pairs look like millimetres, or metres, for clouds in the other unit).
//! A set most of whose pairs have both ends much nearer the other side's cloud than their own
//! (by [`SWAP_RATIO`]) has `a` and `b` swapped: seam pairs sit close to both clouds, so distance thresholds alone cannot see it.

use ffdkit_geom::Vec3;
use ffdkit_geom::knn::KdTree;
use ffdkit_geom::pca::Pca;
use ffdkit_geom::thin::voxel_thin;
use std::sync::OnceLock;

use rayon::prelude::*;
use serde::{Deserialize, Serialize};

use super::ProjectClouds;
use crate::project::Project;

/// A pair end is far when it is more than this many median point spacings from its cloud (and
/// farther than `λ`).
pub const FAR_SPACINGS: f64 = 10.0;

/// A pair looks swapped when each end is nearer the other side's cloud than this fraction of its
/// distance to its own (a margin against seam pairs, which sit about equally near both).
pub const SWAP_RATIO: f64 = 0.5;

/// About this many points of a cloud enter its spacing estimate.
const SPACING_SAMPLE: usize = 2000;

/// About this many points of a cloud stand for it where a seam is looked for
/// ([`CloudIndex::sample`]).
pub const SAMPLE: usize = 50_000;

/// About `target` points of `points` spread over them ([`ffdkit_geom::thin::voxel_thin`]), or
/// all of them when they have no principal frame (fewer than three, or all on one point).
fn thinned(points: &[Vec3], target: usize) -> Vec<usize> {
    match Pca::of(points) {
        Ok(pca) => voxel_thin(points, &pca, target),
        Err(_) => (0..points.len()).collect(),
    }
}

/// One cloud prepared for the checks: its kd-tree and far-distance threshold.
pub struct CloudIndex {
    tree: KdTree<3>,
    /// Median distance from a point to its nearest neighbour (of a sample), input units.
    pub spacing: f64,
    /// `max(λ, FAR_SPACINGS · spacing)`, input units.
    pub threshold: f64,
    /// [`CloudIndex::sample`], drawn when first asked for (the pair checks do not need it).
    sample: OnceLock<Vec<usize>>,
}

impl CloudIndex {
    /// Indexes `points` (at least 2) for pair checks with overlap radius `lambda`.
    pub fn new(points: &[Vec3], lambda: f64) -> CloudIndex {
        let tree = KdTree::new(points);
        let mut gaps: Vec<f64> = thinned(points, SPACING_SAMPLE)
            .iter()
            .filter_map(|&i| tree.knn(&points[i], 2).get(1).map(|&(_, d)| d))
            .collect();
        gaps.sort_by(f64::total_cmp);
        let spacing = gaps.get(gaps.len() / 2).copied().unwrap_or(0.0);
        CloudIndex {
            tree,
            spacing,
            threshold: lambda.max(FAR_SPACINGS * spacing),
            sample: OnceLock::new(),
        }
    }

    /// Indices of about [`SAMPLE`] points spread over the cloud (every point when it has no
    /// more), in an order of their own, drawn by [`ffdkit_geom::thin`] so that the sample does
    /// not depend on how the cloud is written (its point order, units, origin, orientation).
    /// `points` must be the points the index was made of; the sample is drawn on the first call.
    pub fn sample(&self, points: &[Vec3]) -> &[usize] {
        self.sample.get_or_init(|| thinned(points, SAMPLE))
    }

    /// Index of and distance to the nearest point of the cloud (`(0, ∞)` for an empty cloud).
    pub fn nearest(&self, x: &Vec3) -> (usize, f64) {
        self.tree
            .knn(x, 1)
            .first()
            .copied()
            .unwrap_or((0, f64::INFINITY))
    }

    /// Distance from `x` to the nearest point of the cloud (∞ for an empty cloud or NaN).
    pub fn distance(&self, x: &Vec3) -> f64 {
        self.nearest(x).1
    }
}

/// One flagged pair end.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct FarPair {
    /// Row of the pair in its set (0-based, header not counted).
    pub row: usize,
    /// `"a"` or `"b"`: which end is far.
    pub side: String,
    /// Its distance to its own cloud, input units.
    pub distance: f64,
    /// The threshold it exceeded.
    pub threshold: f64,
}

/// What a set of pairs looks like when most of it is far from its clouds.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Diagnosis {
    /// The ends fit the other side's clouds.
    Swapped,
    /// The coordinates fit after ×0.001: pairs in millimetres for clouds in metres.
    Millimetres,
    /// The coordinates fit after ×1000: pairs in metres for clouds in millimetres.
    Metres,
}

impl Diagnosis {
    /// What the diagnosis says to the user.
    pub fn message(&self) -> &'static str {
        match self {
            Diagnosis::Swapped => "a and b look swapped",
            Diagnosis::Millimetres => {
                "the pairs look like millimetres for clouds in metres (they fit after x 0.001)"
            }
            Diagnosis::Metres => {
                "the pairs look like metres for clouds in millimetres (they fit after x 1000)"
            }
        }
    }
}

/// The check of one set of pairs.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SetCheck {
    /// Number of pairs.
    pub pairs: usize,
    /// Every far end, by row.
    pub far: Vec<FarPair>,
    /// Pairs with at least one far end.
    pub far_pairs: usize,
    /// What the set looks like when most of its ends are nearer the other side's cloud
    /// (swapped) or far from every cloud (other units), if anything explains it.
    pub diagnosis: Option<Diagnosis>,
}

impl SetCheck {
    /// Whether more than half of the set's pairs are far.
    pub fn mostly_far(&self) -> bool {
        2 * self.far_pairs > self.pairs
    }

    /// Whether the set is unusable as given (an error unless allowed): mostly far, or swapped.
    pub fn is_bad(&self) -> bool {
        self.mostly_far() || self.diagnosis == Some(Diagnosis::Swapped)
    }
}

/// Checks `pairs` (`(x_a, x_b)`) against the clouds of their components (module
/// documentation).
pub fn check_set(pairs: &[(Vec3, Vec3)], a: &CloudIndex, b: &CloudIndex) -> SetCheck {
    let mut far = Vec::new();
    let mut far_pairs = 0;
    for (row, (xa, xb)) in pairs.iter().enumerate() {
        let mut any = false;
        for (side, x, cloud) in [("a", xa, a), ("b", xb, b)] {
            let distance = cloud.distance(x);
            if distance.is_nan() || distance > cloud.threshold {
                far.push(FarPair {
                    row,
                    side: side.into(),
                    distance,
                    threshold: cloud.threshold,
                });
                any = true;
            }
        }
        far_pairs += usize::from(any);
    }
    let fits = |map: &dyn Fn(&Vec3, &Vec3) -> (Vec3, Vec3)| {
        let fitting = pairs
            .iter()
            .filter(|(xa, xb)| {
                let (ya, yb) = map(xa, xb);
                a.distance(&ya) <= a.threshold && b.distance(&yb) <= b.threshold
            })
            .count();
        2 * fitting > pairs.len()
    };
    let nearer_other = pairs
        .iter()
        .filter(|(xa, xb)| {
            b.distance(xa) < SWAP_RATIO * a.distance(xa)
                && a.distance(xb) < SWAP_RATIO * b.distance(xb)
        })
        .count();
    let mut check = SetCheck {
        pairs: pairs.len(),
        far,
        far_pairs,
        diagnosis: (2 * nearer_other > pairs.len()).then_some(Diagnosis::Swapped),
    };
    if check.mostly_far() && check.diagnosis.is_none() {
        check.diagnosis = if fits(&|xa, xb| (xa * 1e-3, xb * 1e-3)) {
            Some(Diagnosis::Millimetres)
        } else if fits(&|xa, xb| (xa * 1e3, xb * 1e3)) {
            Some(Diagnosis::Metres)
        } else {
            None
        };
    }
    check
}

/// One far pair end as the run report lists it: the set's file (or `inline #N`), row, side and
/// distance.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct FarPairReport {
    /// The pairs file, or `inline #N` for the N-th correspondence (1-based) given inline.
    pub file: String,
    /// The far end.
    #[serde(flatten)]
    pub end: FarPair,
}

/// [`check_set`] of every correspondence of `project` against `clouds` (one per component, in
/// order), with `(set name, check)` per correspondence; the name is its file or `inline #N`.
pub fn check_project(project: &Project, clouds: &ProjectClouds) -> Vec<(String, SetCheck)> {
    let lambda = project.parameters.lambda;
    // One index per cloud that a correspondence names, built in parallel.
    let mut used = vec![false; clouds.len()];
    for c in &project.correspondences {
        used[c.a] = true;
        used[c.b] = true;
    }
    let index: Vec<Option<CloudIndex>> = clouds
        .par_iter()
        .zip(&used)
        .map(|((cloud, _), &used)| used.then(|| CloudIndex::new(&cloud.positions, lambda)))
        .collect();
    project
        .correspondences
        .par_iter()
        .enumerate()
        .map(|(k, c)| {
            let (a, b) = (
                index[c.a].as_ref().expect("indexed"),
                index[c.b].as_ref().expect("indexed"),
            );
            let name = c
                .source
                .as_ref()
                .map_or_else(|| format!("inline #{}", k + 1), |p| p.display().to_string());
            (name, check_set(&c.pairs, a, b))
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A 1 m × 0.2 m grid of points 1 cm apart at height `z`.
    fn sheet(z: f64) -> Vec<Vec3> {
        (0..100)
            .flat_map(|i| (0..20).map(move |j| Vec3::new(0.01 * i as f64, 0.01 * j as f64, z)))
            .collect()
    }

    #[test]
    fn good_far_swapped_and_wrong_unit_pairs_are_told_apart() {
        let (ca, cb) = (sheet(0.0), sheet(0.5));
        let (a, b) = (CloudIndex::new(&ca, 0.05), CloudIndex::new(&cb, 0.05));
        assert!((a.threshold - 0.1).abs() < 1e-12, "{}", a.threshold);
        let good: Vec<(Vec3, Vec3)> = (0..10)
            .map(|i| {
                let x = 0.1 * i as f64;
                (Vec3::new(x, 0.1, 0.001), Vec3::new(x, 0.1, 0.499))
            })
            .collect();
        let ok = check_set(&good, &a, &b);
        assert_eq!((ok.far_pairs, ok.diagnosis), (0, None));

        let mut one_far = good.clone();
        one_far[3].1 = Vec3::new(1e6, 0.0, 0.0);
        let c = check_set(&one_far, &a, &b);
        assert_eq!(c.far_pairs, 1);
        assert_eq!((c.far[0].row, c.far[0].side.as_str()), (3, "b"));
        assert!(!c.mostly_far());

        let swapped: Vec<_> = good.iter().map(|(x, y)| (*y, *x)).collect();
        let c = check_set(&swapped, &a, &b);
        assert!(c.is_bad(), "{c:?}");
        assert_eq!(c.diagnosis, Some(Diagnosis::Swapped));

        let mm: Vec<_> = good.iter().map(|(x, y)| (x * 1e3, y * 1e3)).collect();
        assert_eq!(
            check_set(&mm, &a, &b).diagnosis,
            Some(Diagnosis::Millimetres)
        );
        let (am, bm) = (
            CloudIndex::new(&ca.iter().map(|p| p * 1e3).collect::<Vec<_>>(), 50.0),
            CloudIndex::new(&cb.iter().map(|p| p * 1e3).collect::<Vec<_>>(), 50.0),
        );
        assert_eq!(
            check_set(&good, &am, &bm).diagnosis,
            Some(Diagnosis::Metres)
        );
    }
}
