//! A real scan cut into pieces and distorted as if each piece had been scanned loose: the
//! assembly's test on data that ffdkit did not make.
//!
//! With `o` the scan's centroid and `a₀, a₁, a₂` its principal axes, the scan is cut across
//! `a₀` into `n` slabs of equal length `L` (piece `k` holds the points whose `(x − o)·a₀` lies in
//! its slab; the file order is kept). Piece 0 stays as it is, the gauge; piece `k ≥ 1` is bent
//! along `a₂` about its own centroid `c_k` and then moved rigidly:
//!
//! ```text
//! s = 2 (x − c_k)·a₀ / L,     x' = x + β L (1 − s²) a₂            (bend, sagitta β L)
//! scanned = c_k + Q_k (x' − c_k) + δ L d_k                          (Q_k: δ radians about a
//!                                                                   seeded axis; d_k a seeded unit)
//! ```
//!
//! Pairs: every scan point within `w L` of a cut, as each neighbour sees it (its image under
//! either side's distortion), each end picked with a Gaussian error of `σ L` per axis, so the
//! true pairs coincide in the truth state. All sizes are relative to `L`, so the same options
//! suit a scan in millimetres or in metres.

use ffdkit_geom::Vec3;
use ffdkit_geom::pca::Pca;
use nalgebra::{Rotation3, Unit};
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rand_distr::StandardNormal;

use crate::SynthError;
use crate::boat::{Boat, BoatPairs, BoatPlank};
use ffdkit_rsffd::project::Parameters;
use ffdkit_rsffd::ranges;

/// How [`cut_scan`] cuts and distorts.
#[derive(Debug, Clone, PartialEq)]
pub struct CutOptions {
    /// Pieces `n` (default 3).
    pub pieces: usize,
    /// Sagitta of each loose piece's bend over the piece length, `β` (default 0.03).
    pub bend: f64,
    /// Rigid displacement `δ`: translation over the piece length and rotation in radians
    /// (default 0.03).
    pub displacement: f64,
    /// Half-width of the pair slab about each cut over the piece length, `w` (default 0.02).
    pub band: f64,
    /// Picking error σ per axis over the piece length (default 0.003).
    pub pick_noise: f64,
    /// Seed of the displacements and the picking errors (default 0).
    pub seed: u64,
}

impl Default for CutOptions {
    fn default() -> Self {
        CutOptions {
            pieces: 3,
            bend: 0.03,
            displacement: 0.03,
            band: 0.02,
            pick_noise: 0.003,
            seed: 0,
        }
    }
}

/// `λ` of a cut project over the piece length: the neighbourhood of plane fitting and overlap
/// detection [RS-FFD, Sect. 4.1.1], as the paper's 0.5 m is to its timbers' width.
pub const LAMBDA_PER_PIECE: f64 = 0.15;

/// The parameters of a cut project: the defaults, `λ` from the piece length
/// ([`LAMBDA_PER_PIECE`]).
pub fn cut_parameters(cut: &Boat) -> Parameters {
    Parameters {
        lambda: LAMBDA_PER_PIECE * cut.planks[0].length,
        ..Parameters::default()
    }
}

/// The fewest pairs a cut must give (a plane of pairs holds a piece; fewer is a cut through a
/// thin neck or a band too narrow for the scan's spacing).
pub const MIN_PAIRS_PER_CUT: usize = 3;

/// Cuts `scan` (module documentation) into a project with its truth: pieces `piece1 … pieceN`
/// along the scan's longest axis, `piece1` the gauge.
///
/// # Errors
/// [`SynthError::OutOfRange`] for an option out of its range; [`SynthError::Geom`] for a scan
/// with a non-finite point or too few points for a principal frame;
/// [`SynthError::InvalidParameter`] for a piece with fewer than
/// [`ffdkit_rsffd::assembly::component::MIN_COMPONENT_POINTS`] points or a cut with fewer than
/// [`MIN_PAIRS_PER_CUT`] pairs, or more pairs in all than a project holds
/// ([`ffdkit_rsffd::ranges::MAX_PAIRS`]), saying which option to change.
pub fn cut_scan(scan: &[Vec3], opts: &CutOptions) -> Result<Boat, SynthError> {
    let n = ranges::PIECES.check(opts.pieces)?;
    ranges::BEND.check(opts.bend)?;
    ranges::DISPLACEMENT.check(opts.displacement)?;
    ranges::BAND.check(opts.band)?;
    ranges::PICK_NOISE.check(opts.pick_noise)?;
    let pca = Pca::of(scan)?;
    let (o, a0, a2) = (pca.centroid, pca.axes[0], pca.axes[2]);
    let along = |x: &Vec3| (x - o).dot(&a0);
    let (lo, hi) = scan
        .iter()
        .map(along)
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(l, h), t| {
            (l.min(t), h.max(t))
        });
    let length = (hi - lo) / n as f64;
    let piece_of = |x: &Vec3| (((along(x) - lo) / length) as usize).min(n - 1);
    let mut members: Vec<Vec<usize>> = vec![Vec::new(); n];
    for (i, x) in scan.iter().enumerate() {
        members[piece_of(x)].push(i);
    }
    let min_points = ffdkit_rsffd::assembly::component::MIN_COMPONENT_POINTS;
    if let Some(k) = members.iter().position(|m| m.len() < min_points) {
        return Err(SynthError::invalid(
            "points in a piece",
            members[k].len() as f64,
            format!(
                "piece {} of {n} holds fewer than {min_points} points: give fewer --pieces or a \
                 denser scan",
                k + 1
            ),
        ));
    }
    let mut rng = ChaCha8Rng::seed_from_u64(opts.seed);
    // The gauge piece has none: its points stay bit for bit as scanned.
    let distortions: Vec<Option<Distortion>> = members
        .iter()
        .enumerate()
        .map(|(k, m)| {
            let centre = m.iter().map(|&i| scan[i]).sum::<Vec3>() / m.len() as f64;
            (k > 0).then(|| {
                let mut unit =
                    || Unit::new_normalize(Vec3::from_fn(|_, _| rng.sample(StandardNormal)));
                let (axis, shift) = (unit(), unit());
                let sign = if rng.random_bool(0.5) { 1.0 } else { -1.0 };
                Distortion {
                    centre,
                    sagitta: opts.bend * length * sign,
                    rotation: Rotation3::from_axis_angle(&axis, opts.displacement),
                    shift: shift.into_inner() * opts.displacement * length,
                }
            })
        })
        .collect();
    let place = |k: usize, x: &Vec3| match &distortions[k] {
        Some(d) => d.apply(x, a0, a2, length),
        None => *x,
    };
    let width = (n as f64).log10().floor() as usize + 1;
    let name = |k: usize| format!("piece{:0width$}", k + 1);
    let planks = members
        .iter()
        .enumerate()
        .map(|(k, m)| BoatPlank {
            name: name(k),
            strake: 0,
            x0: lo + k as f64 * length,
            length,
            scanned: m.iter().map(|&i| place(k, &scan[i])).collect(),
            truth: m.iter().map(|&i| scan[i]).collect(),
            source: m.clone(),
        })
        .collect();
    let sigma = opts.pick_noise * length;
    let mut correspondences = Vec::with_capacity(n - 1);
    for k in 0..n - 1 {
        let cut = lo + (k + 1) as f64 * length;
        let mut pick =
            |x: Vec3| x + Vec3::from_fn(|_, _| sigma * rng.sample::<f64, _>(StandardNormal));
        let pairs: Vec<(Vec3, Vec3)> = scan
            .iter()
            .filter(|x| (along(x) - cut).abs() <= opts.band * length)
            .map(|x| (pick(place(k, x)), pick(place(k + 1, x))))
            .collect();
        if pairs.len() < MIN_PAIRS_PER_CUT {
            return Err(SynthError::invalid(
                "pairs at a cut",
                pairs.len() as f64,
                format!(
                    "the cut between {} and {} has fewer than {MIN_PAIRS_PER_CUT} scan points \
                     within the band: raise --band or give fewer --pieces",
                    name(k),
                    name(k + 1)
                ),
            ));
        }
        correspondences.push(BoatPairs {
            a: k,
            b: k + 1,
            pairs,
        });
    }
    let total: usize = correspondences.iter().map(|c| c.pairs.len()).sum();
    if total > ranges::MAX_PAIRS {
        return Err(SynthError::invalid(
            "pairs at the cuts",
            total as f64,
            format!(
                "a project holds at most {} pairs: narrow --band",
                ranges::MAX_PAIRS
            ),
        ));
    }
    Ok(Boat {
        planks,
        correspondences,
    })
}

/// One piece's distortion (module documentation).
struct Distortion {
    centre: Vec3,
    sagitta: f64,
    rotation: Rotation3<f64>,
    shift: Vec3,
}

impl Distortion {
    fn apply(&self, x: &Vec3, a0: Vec3, a2: Vec3, length: f64) -> Vec3 {
        let s = 2.0 * (x - self.centre).dot(&a0) / length;
        let bent = x + a2 * (self.sagitta * (1.0 - s * s));
        self.centre + self.rotation * (bent - self.centre) + self.shift
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A bent bar of `n` points, 1 × 0.1 × 0.05.
    fn bar(n: usize) -> Vec<Vec3> {
        let mut rng = ChaCha8Rng::seed_from_u64(2);
        (0..n)
            .map(|_| {
                let t: f64 = rng.random_range(0.0..1.0);
                Vec3::new(
                    t,
                    0.1 * rng.random_range(0.0..1.0) + 0.05 * t * t,
                    0.05 * rng.random_range(0.0..1.0),
                )
            })
            .collect()
    }

    #[test]
    fn pairs_coincide_in_the_truth_and_the_gauge_piece_is_unmoved() {
        let scan = bar(3000);
        let opts = CutOptions {
            pick_noise: 0.0,
            ..CutOptions::default()
        };
        let cut = cut_scan(&scan, &opts).unwrap();
        assert_eq!(cut.planks.len(), 3);
        assert_eq!(
            cut.planks.iter().map(|p| p.truth.len()).sum::<usize>(),
            scan.len()
        );
        assert!(cut.planks[0].scanned == cut.planks[0].truth);
        assert_eq!(cut.planks[2].name, "piece3");
        // Every pair end is the image of one scan point under either side's distortion: pushed
        // back through the two distortions they meet (here: the gap they open is the distortion).
        for c in &cut.correspondences {
            assert!(c.pairs.len() >= MIN_PAIRS_PER_CUT);
            let gap =
                c.pairs.iter().map(|(a, b)| (a - b).norm()).sum::<f64>() / c.pairs.len() as f64;
            assert!(gap > 0.005 && gap < 0.1, "mean gap {gap}");
        }
        // The same seed cuts the same project; another moves the pieces elsewhere.
        let again = cut_scan(&scan, &opts).unwrap();
        assert!(again.planks[1].scanned == cut.planks[1].scanned);
        let other = cut_scan(
            &scan,
            &CutOptions {
                seed: 1,
                ..opts.clone()
            },
        )
        .unwrap();
        assert!(other.planks[1].scanned != cut.planks[1].scanned);
    }

    #[test]
    fn a_piece_or_cut_too_thin_is_refused_naming_the_option() {
        let scan = bar(3000);
        let e = cut_scan(
            &scan,
            &CutOptions {
                pieces: 64,
                ..CutOptions::default()
            },
        )
        .unwrap_err();
        assert!(e.to_string().contains("--pieces"), "{e}");
        let e = cut_scan(
            &scan,
            &CutOptions {
                band: 1e-7,
                ..CutOptions::default()
            },
        )
        .unwrap_err();
        assert!(e.to_string().contains("--band"), "{e}");
        let e = cut_scan(
            &scan,
            &CutOptions {
                pieces: 1,
                ..CutOptions::default()
            },
        )
        .unwrap_err();
        assert!(e.to_string().contains("pieces"), "{e}");
    }
}
