//! A synthetic hull of planks in the spirit of the Khufu boat [RS-FFD, Sect. 5], for the
//! assembly's tests, benchmark and demo.
//!
//! **Hull.** `x` runs along the boat (`|x| ≤ L/2`), the girth `σ` across it from one sheer
//! (`−S`) through the keel (`0`) to the other (`+S`). Each section is a circular arc of radius
//! `ρ(x)` parametrised by arc length, so `σ` is exact girth; the sections get rounder towards
//! the ends and the keel line rises (rocker):
//!
//! ```text
//! H(x, σ) = (x,  ρ sin(σ/ρ),  ρ (1 − cos(σ/ρ)) + R u²),   u = 2x/L,
//! ρ(x) = S / (ψ₀ (1 + 0.6 u²)),   ψ₀ = flare (1.2 rad),   R = rocker · L (0.03 L)
//! outward normal n = normalise(H_σ × H_x)
//! ```
//!
//! A small `flare` gives a flat, wide bottom (a punt), a large one a round, deep section; the
//! strake count `n_s` sets the girth and so the beam.
//!
//! **Planks.** `n_s` strakes (odd, about `planks / 2.4`, the middle one the keel) of width
//! `w = 0.5` split the girth, `S = n_s w / 2`. Each strake covers `|x| ≤ 0.45 L` and is cut into
//! planks at staggered butt joints. A plank's flat local coordinates `(ℓ, y, z)` (from
//! [`sample_plank`] on a straight [`PlankShape`], outer face `z = T/2`) map onto the hull:
//! `truth(ℓ, y, z) = H(x₀ + ℓ, σ_c + y) + (z − T/2) n`.
//!
//! **As scanned.** Each plank is distorted within the physical limits of [RS-FFD, Table 1] —
//! stretch `e` (`|e| ≤ 0.2 %`), a parabolic bend of sagitta `b_n` along the normal and `b_w`
//! along the width, a linear twist `τ(ℓ) = t (2ℓ/L_p − 1)` about its centreline — and then
//! displaced rigidly (a rotation of a few tenths of a degree about its centroid, a few
//! centimetres of translation, outwards from the keel so that gaps open). With the plank
//! frame `(c, t̂, ŵ, n̂)(ℓ)` on its centreline and `s = 2ℓ/L_p − 1`:
//!
//! ```text
//! p' = c + R_t̂(τ(ℓ)) (p − c) + e (ℓ − L_p/2) t̂ + (1 − s²) (b_n n̂ + b_w ŵ)
//! scanned = Q p' + d        (Q, d rigid)
//! ```
//!
//! The first plank (`p01`, on the keel) is left exactly in its true state, the gauge, so that
//! distances to the truth are meaningful. All magnitudes scale with `distortion`, the bends
//! also with `bend_scale` and the twists with `twist_scale`. At the default scales, per segment
//! of the directrix (`L_p / 99`) the bend and twist change the frames by far less than `θ_th`,
//! the stretch stays below `ξ_th`.
//!
//! **Sag.** A whole-hull distortion on top, the same smooth field on every scanned point and
//! pair end: the hull hogs by `sag` metres amidships (`Δz = −sag (1 − u²)`, the ends fixed).
//! It keeps every seam closed, so no correspondence sees it: it measures what the pairs cannot
//! determine. (With a sag the gauge plank sags too: it is then not in its true state.)
//!
//! **Correspondences.** Rope holes on the seams between adjacent strakes every `pair_spacing`,
//! each giving two pairs (its ends on the outer and on the inner face: a row of outer-face points
//! alone is a line, about which a plank with one seam could hinge freely), and two holes per butt
//! joint on the outer face, at points that coincide in the truth state; each side moves with its
//! own plank's distortion, and then gets a picking error `N(0, pair_noise² I)`. Everything is seeded
//! (`ChaCha8Rng`).

use std::path::Path;

use ffdkit_geom::io::atomic::write_atomic;
use ffdkit_geom::io::{Encoding, Format, Geometry, write_geometry};
use ffdkit_geom::{PointCloud, Vec3};
use nalgebra::{Rotation3, Unit};
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution, Normal};

use super::{PlankDims, PlankShape, SampleOptions, Twist, sample_plank};
use crate::Bend;
use crate::SynthError;
use ffdkit_rsffd::project::{ComponentEntry, CorrespondenceEntry, Parameters, ProjectFile};
use ffdkit_rsffd::ranges;

/// Plank width `w`, input units (metres).
pub const PLANK_WIDTH: f64 = 0.5;

/// Plank thickness `T`.
pub const PLANK_THICKNESS: f64 = 0.06;

/// Settings of [`synth_boat`] (the `ffdkit synth boat` flags).
#[derive(Debug, Clone, PartialEq)]
pub struct BoatOptions {
    /// Number of planks (≥ 2; default 26).
    pub planks: usize,
    /// Boat length `L` (default 42 m).
    pub length: f64,
    /// Points per plank (default 30 000).
    pub points_per_plank: usize,
    /// Gaussian noise `σ` on every point (default 0.002 m).
    pub noise: f64,
    /// Scale of the distortion and displacement (default 1; 0 = the truth state).
    pub distortion: f64,
    /// Hole spacing along the seams (default 0.5 m).
    pub pair_spacing: f64,
    /// Standard deviation of the error of every picked hole position, per coordinate and side
    /// (default 0.0005 m: correspondences are picked by hand, [RS-FFD, Sect. 5.2, 5.4]).
    pub pair_noise: f64,
    /// Random seed (default 0).
    pub seed: u64,
    /// Section half-angle `ψ₀` at midships, radians (default 1.2; 0.3–1.5).
    pub flare: f64,
    /// Rise of the keel line at the ends as a fraction of the length (default 0.03; 0–0.1).
    pub rocker: f64,
    /// Number of strakes (odd; default `None`: about `planks / 2.4`).
    pub strakes: Option<usize>,
    /// Scale of every plank's bends on top of `distortion` (default 1).
    pub bend_scale: f64,
    /// Scale of every plank's twist on top of `distortion` (default 1).
    pub twist_scale: f64,
    /// Hogging of the whole hull amidships, metres (default 0; module documentation).
    pub sag: f64,
}

impl Default for BoatOptions {
    fn default() -> Self {
        BoatOptions {
            planks: 26,
            length: 42.0,
            points_per_plank: 30_000,
            noise: 0.002,
            distortion: 1.0,
            pair_spacing: 0.5,
            pair_noise: 0.0005,
            seed: 0,
            flare: 1.2,
            rocker: 0.03,
            strakes: None,
            bend_scale: 1.0,
            twist_scale: 1.0,
            sag: 0.0,
        }
    }
}

/// One synthetic plank.
#[derive(Debug, Clone)]
pub struct BoatPlank {
    /// Name (`p01`, `p02`, …); `p01` is on the keel and is the fixed gauge.
    pub name: String,
    /// Strake index (0 = one sheer, `n_s − 1` the other).
    pub strake: usize,
    /// Start of the plank along the boat.
    pub x0: f64,
    /// Plank length `L_p`.
    pub length: f64,
    /// The assembled (true) positions, `n`.
    pub truth: Vec<Vec3>,
    /// The as-scanned positions, same order, `n`.
    pub scanned: Vec<Vec3>,
    /// For a piece cut from a scan ([`crate::cut`]), the index in the scan of each point, `n`;
    /// empty for a synthetic plank.
    pub source: Vec<usize>,
}

/// The pairs between two planks.
#[derive(Debug, Clone)]
pub struct BoatPairs {
    /// Index of plank `a`.
    pub a: usize,
    /// Index of plank `b`.
    pub b: usize,
    /// `(x_a, x_b)` in the as-scanned state.
    pub pairs: Vec<(Vec3, Vec3)>,
}

/// A synthetic boat: planks and their correspondences.
#[derive(Debug, Clone)]
pub struct Boat {
    /// The planks (keel strake first).
    pub planks: Vec<BoatPlank>,
    /// One entry per pair of adjacent planks.
    pub correspondences: Vec<BoatPairs>,
}

/// The hull surface of a boat of length `len` with half girth `half`.
#[derive(Debug, Clone, Copy)]
struct Hull {
    len: f64,
    half: f64,
    flare: f64,
    rocker: f64,
    sag: f64,
}

impl Hull {
    fn at(&self, x: f64, sigma: f64) -> Vec3 {
        let u = 2.0 * x / self.len;
        let rho = self.half / (self.flare * (1.0 + 0.6 * u * u));
        let a = sigma / rho;
        Vec3::new(
            x,
            rho * a.sin(),
            rho * (1.0 - a.cos()) + self.rocker * self.len * u * u,
        )
    }

    /// `(H_x, H_σ)` by central differences.
    fn tangents(&self, x: f64, sigma: f64) -> (Vec3, Vec3) {
        let h = 1e-5;
        (
            (self.at(x + h, sigma) - self.at(x - h, sigma)) / (2.0 * h),
            (self.at(x, sigma + h) - self.at(x, sigma - h)) / (2.0 * h),
        )
    }

    /// The whole-hull sag field at `p` (module documentation).
    fn sagged(&self, p: &Vec3) -> Vec3 {
        let u = (2.0 * p.x / self.len).clamp(-1.0, 1.0);
        p - Vec3::z() * (self.sag * (1.0 - u * u))
    }

    fn normal(&self, x: f64, sigma: f64) -> Vec3 {
        let (hx, hs) = self.tangents(x, sigma);
        hs.cross(&hx).normalize()
    }
}

/// A plank's place on the hull and its distortion.
#[derive(Debug, Clone, Copy)]
struct Layout {
    strake: usize,
    x0: f64,
    length: f64,
    sigma: f64,
}

#[derive(Debug, Clone, Copy)]
struct Distortion {
    stretch: f64,
    bend_n: f64,
    bend_w: f64,
    twist: f64,
    rotation: Rotation3<f64>,
    translation: Vec3,
    centroid: Vec3,
}

impl Layout {
    /// The hull point of flat local coordinates `(ℓ, y, z)`.
    fn truth(&self, hull: &Hull, local: &Vec3) -> Vec3 {
        let (x, s) = (self.x0 + local.x, self.sigma + local.y);
        hull.at(x, s) + (local.z - PLANK_THICKNESS / 2.0) * hull.normal(x, s)
    }

    /// The as-scanned position of the true point `p` with local `ℓ` (module documentation).
    fn scanned(&self, hull: &Hull, d: &Distortion, ell: f64, p: &Vec3) -> Vec3 {
        let x = self.x0 + ell;
        let c = hull.at(x, self.sigma);
        let (hx, _) = hull.tangents(x, self.sigma);
        let t = hx.normalize();
        let n = hull.normal(x, self.sigma);
        let w = n.cross(&t);
        let s = 2.0 * ell / self.length - 1.0;
        let twist = Rotation3::from_axis_angle(&Unit::new_normalize(t), d.twist * s);
        let bent = c
            + twist * (p - c)
            + t * (d.stretch * (ell - self.length / 2.0))
            + (n * d.bend_n + w * d.bend_w) * (1.0 - s * s);
        let q = d.rotation * (bent - d.centroid) + d.centroid + d.translation;
        hull.sagged(&q)
    }
}

/// The strake count for `planks` planks: the odd number nearest `planks / 2.4`, in `1..=planks`.
fn strake_count(planks: usize) -> usize {
    let n = (planks as f64 / 2.4).round().max(1.0) as usize;
    let odd = if n.is_multiple_of(2) { n + 1 } else { n };
    odd.min(planks).max(1)
}

/// Generates a synthetic boat (module documentation).
///
/// # Errors
/// [`SynthError::OutOfRange`] for a value outside its range in [`ranges`];
/// [`SynthError::InvalidParameter`] for more than [`ranges::MAX_BOAT_POINTS`] points or
/// [`ranges::MAX_PAIRS`] pairs in all, or a boat too short for its planks (each plank must be at
/// least 1 m long).
pub fn synth_boat(opts: &BoatOptions) -> Result<Boat, SynthError> {
    ranges::PLANKS.check(opts.planks)?;
    ranges::POINTS_PER_PLANK.check(opts.points_per_plank)?;
    let len = ranges::LENGTH.check(opts.length)?;
    let spacing = ranges::PAIR_SPACING.check(opts.pair_spacing)?;
    ranges::NOISE.check(opts.noise)?;
    ranges::DISTORTION.check(opts.distortion)?;
    ranges::PAIR_NOISE.check(opts.pair_noise)?;
    if opts.planks.saturating_mul(opts.points_per_plank) > ranges::MAX_BOAT_POINTS {
        return Err(SynthError::invalid(
            "points per plank",
            opts.points_per_plank as f64,
            format!(
                "{} planks × {} points exceed {} points in all; give fewer points or planks",
                opts.planks,
                opts.points_per_plank,
                ranges::MAX_BOAT_POINTS
            ),
        ));
    }
    ranges::FLARE.check(opts.flare)?;
    ranges::ROCKER.check(opts.rocker)?;
    ranges::SAG.check(opts.sag)?;
    ranges::DISTORTION_SCALE.check(opts.bend_scale)?;
    ranges::DISTORTION_SCALE.check(opts.twist_scale)?;
    let n_s = match opts.strakes {
        None => strake_count(opts.planks),
        Some(n) => {
            if n == 0 || n.is_multiple_of(2) || n > opts.planks {
                return Err(SynthError::invalid(
                    "strakes",
                    n as f64,
                    format!("must be odd and at most the plank count ({})", opts.planks),
                ));
            }
            n
        }
    };
    let mut rng = ChaCha8Rng::seed_from_u64(opts.seed);
    let hull = Hull {
        len,
        half: n_s as f64 * PLANK_WIDTH / 2.0,
        flare: opts.flare,
        rocker: opts.rocker,
        sag: opts.sag,
    };
    let strake_len = 0.9 * len;
    let keel = n_s / 2;
    // Strakes from the keel outwards: keel, keel+1, keel−1, keel+2, …
    let order: Vec<usize> = std::iter::once(keel)
        .chain((1..=keel).flat_map(|k| [keel + k, keel - k]))
        .filter(|&s| s < n_s)
        .collect();
    let mut layouts = Vec::with_capacity(opts.planks);
    for (rank, &strake) in order.iter().enumerate() {
        let k = opts.planks / n_s + usize::from(rank < opts.planks % n_s);
        let stagger = if strake % 2 == 0 { 0.15 } else { -0.15 };
        let mut cuts = vec![0.0];
        for j in 1..k {
            let jitter: f64 = rng.random_range(-0.2..0.2);
            cuts.push(strake_len * (j as f64 + stagger + jitter) / k as f64);
        }
        cuts.push(strake_len);
        for w in cuts.windows(2) {
            if w[1] - w[0] < 1.0 {
                return Err(SynthError::invalid(
                    "boat length",
                    len,
                    format!("too short for {} planks; give a longer boat", opts.planks),
                ));
            }
            layouts.push(Layout {
                strake,
                x0: -strake_len / 2.0 + w[0],
                length: w[1] - w[0],
                sigma: -hull.half + (strake as f64 + 0.5) * PLANK_WIDTH,
            });
        }
    }
    let dist = opts.distortion;
    let mut planks = Vec::with_capacity(layouts.len());
    let mut distortions = Vec::with_capacity(layouts.len());
    for (i, lay) in layouts.iter().enumerate() {
        let dims = PlankDims {
            length: lay.length,
            width: PLANK_WIDTH,
            thickness: PLANK_THICKNESS,
        };
        let shape = PlankShape::new(dims, Bend::Straight, Twist::None)?;
        let sample = sample_plank(
            shape,
            &SampleOptions {
                density: opts.points_per_plank as f64 / (lay.length * PLANK_WIDTH),
                noise: opts.noise,
                seed: opts.seed.wrapping_mul(1000).wrapping_add(i as u64),
                ..SampleOptions::default()
            },
        )?;
        let truth: Vec<Vec3> = sample.local.iter().map(|l| lay.truth(&hull, l)).collect();
        let centroid = truth.iter().sum::<Vec3>() / truth.len() as f64;
        let sign = |rng: &mut ChaCha8Rng| if rng.random_bool(0.5) { 1.0 } else { -1.0 };
        let (rotation, translation) = if i == 0 {
            (Rotation3::identity(), Vec3::zeros())
        } else {
            let axis = Vec3::new(
                rng.random_range(-1.0..1.0),
                rng.random_range(-1.0..1.0),
                rng.random_range(-1.0..1.0),
            );
            let angle = dist * rng.random_range(0.002..0.006);
            // Outwards from the keel across the girth, plus a little along the normal and boat.
            let mid = lay.x0 + lay.length / 2.0;
            let (_, hs) = hull.tangents(mid, lay.sigma);
            let across = hs.normalize() * lay.sigma.signum();
            let t = across * rng.random_range(0.02..0.05)
                + hull.normal(mid, lay.sigma) * rng.random_range(-0.02..0.02)
                + Vec3::x() * rng.random_range(-0.03..0.03);
            (
                Rotation3::from_axis_angle(&Unit::new_normalize(axis), angle),
                t * dist,
            )
        };
        // The gauge plank keeps its true shape and pose.
        let dist = if i == 0 { 0.0 } else { dist };
        let d = Distortion {
            stretch: dist * rng.random_range(-0.002..0.002),
            bend_n: opts.bend_scale
                * dist
                * sign(&mut rng)
                * rng.random_range(0.5..1.0)
                * 0.0015
                * lay.length,
            bend_w: opts.bend_scale * dist * rng.random_range(-1.0..1.0) * 0.0008 * lay.length,
            twist: opts.twist_scale * dist * sign(&mut rng) * rng.random_range(0.5..1.0) * 0.06,
            rotation,
            translation,
            centroid,
        };
        let scanned = if i == 0 {
            truth.iter().map(|p| hull.sagged(p)).collect()
        } else {
            sample
                .local
                .iter()
                .zip(&truth)
                .map(|(l, p)| lay.scanned(&hull, &d, l.x, p))
                .collect()
        };
        planks.push(BoatPlank {
            name: format!("p{:02}", i + 1),
            strake: lay.strake,
            x0: lay.x0,
            length: lay.length,
            truth,
            scanned,
            source: Vec::new(),
        });
        distortions.push(d);
    }
    // Pair points: a true hull point on the outer face, seen by plank a at local `la` and by b.
    let pair = |a: usize, b: usize, la: Vec3, lb: Vec3| {
        let p = layouts[a].truth(&hull, &la);
        (
            layouts[a].scanned(&hull, &distortions[a], la.x, &p),
            layouts[b].scanned(&hull, &distortions[b], lb.x, &p),
        )
    };
    let top = PLANK_THICKNESS / 2.0;
    let mut correspondences: Vec<BoatPairs> = Vec::new();
    let mut push = |a: usize, b: usize, p: (Vec3, Vec3)| match correspondences
        .iter_mut()
        .find(|c| c.a == a && c.b == b)
    {
        Some(c) => c.pairs.push(p),
        None => correspondences.push(BoatPairs {
            a,
            b,
            pairs: vec![p],
        }),
    };
    // Butt joints: consecutive planks of one strake.
    for (a, la) in layouts.iter().enumerate() {
        if let Some(b) = layouts
            .iter()
            .position(|lb| lb.strake == la.strake && (lb.x0 - (la.x0 + la.length)).abs() < 1e-9)
        {
            for y in [-PLANK_WIDTH / 4.0, PLANK_WIDTH / 4.0] {
                let p = pair(a, b, Vec3::new(la.length, y, top), Vec3::new(0.0, y, top));
                push(a, b, p);
            }
        }
    }
    // Seams between strakes s and s + 1, every `spacing` along the boat.
    let margin = 0.05;
    let steps = (strake_len / spacing).floor() as usize;
    // Two pairs per seam hole: bound them before making any.
    let seam_pairs = 2 * n_s.saturating_sub(1) * steps;
    if seam_pairs > ranges::MAX_PAIRS {
        return Err(SynthError::invalid(
            "pair spacing",
            spacing,
            format!(
                "{seam_pairs} pairs exceed {} in all; give a pair spacing of at least {:.3} m",
                ranges::MAX_PAIRS,
                2.0 * n_s.saturating_sub(1) as f64 * strake_len / ranges::MAX_PAIRS as f64
            ),
        ));
    }
    for s in 0..n_s.saturating_sub(1) {
        for k in 0..steps {
            let x = -strake_len / 2.0 + (k as f64 + 0.5) * spacing;
            let find = |strake: usize| {
                layouts.iter().position(|l| {
                    l.strake == strake && x > l.x0 + margin && x < l.x0 + l.length - margin
                })
            };
            let (Some(a), Some(b)) = (find(s), find(s + 1)) else {
                continue;
            };
            let (la, lb) = (&layouts[a], &layouts[b]);
            // The rope hole's two ends, on the outer and on the inner face.
            for z in [top, -top] {
                let p = pair(
                    a,
                    b,
                    Vec3::new(x - la.x0, PLANK_WIDTH / 2.0, z),
                    Vec3::new(x - lb.x0, -PLANK_WIDTH / 2.0, z),
                );
                push(a, b, p);
            }
        }
    }
    let picking = Normal::new(0.0, opts.pair_noise).map_err(|_| {
        SynthError::invalid("pair noise", opts.pair_noise, "must be finite and ≥ 0")
    })?;
    for c in &mut correspondences {
        for (a, b) in &mut c.pairs {
            for p in [a, b] {
                *p += Vec3::from_fn(|_, _| picking.sample(&mut rng));
            }
        }
    }
    Ok(Boat {
        planks,
        correspondences,
    })
}

impl Boat {
    /// Writes the boat as a ready project under `dir` (created if missing):
    /// `project.toml` (default parameters written in full, through
    /// [`ProjectFile`] so that it always parses; `p01` fixed), `components/NAME.ply` (as scanned),
    /// `pairs/A-B.csv`, `truth/NAME.ply` (same point order). Every file is written atomically.
    ///
    /// # Errors
    /// [`SynthError::Geom`] for I/O failures, naming the file; [`SynthError::Project`] if the
    /// project cannot be written as TOML.
    pub fn write(&self, dir: &Path) -> Result<(), SynthError> {
        self.write_project(
            dir,
            &Parameters::default(),
            "Synthetic boat (ffdkit synth boat). Parameters: the defaults [RS-FFD, Table 1].",
            None,
        )
    }

    /// [`Boat::write`] with `parameters` in the project and `title` as its first comment line.
    /// With the `scan` its pieces were cut from ([`BoatPlank::source`]) and the scan file's
    /// format, each piece keeps its points' properties, and a LAS/LAZ scan gives LAS/LAZ pieces
    /// with its header (coordinate system, scale and offset); the clouds are PLY otherwise.
    ///
    /// # Errors
    /// Those of [`Boat::write`].
    ///
    /// # Panics
    /// With a `scan`, if a plank's [`BoatPlank::source`] does not index it (a bug in the
    /// caller).
    pub fn write_project(
        &self,
        dir: &Path,
        parameters: &Parameters,
        title: &str,
        scan: Option<(&Geometry, Format)>,
    ) -> Result<(), SynthError> {
        for sub in ["components", "pairs", "truth"] {
            let d = dir.join(sub);
            std::fs::create_dir_all(&d).map_err(|e| ffdkit_geom::GeomError::Io {
                path: d.clone(),
                source: e,
            })?;
        }
        let format = match scan {
            Some((_, f @ (Format::Las | Format::Laz))) => f,
            _ => Format::Ply,
        };
        let scan = scan.map(|(g, _)| g);
        let metadata = scan.map(|g| g.metadata.clone()).unwrap_or_default();
        let cloud = |p: &BoatPlank, positions: &[Vec3]| match scan {
            Some(g) => PointCloud {
                positions: positions.to_vec(),
                ..g.cloud.select(&p.source)
            },
            None => PointCloud::from_positions(positions.to_vec()),
        };
        let mut components = Vec::with_capacity(self.planks.len());
        for (i, p) in self.planks.iter().enumerate() {
            let file = format!("{}.{}", p.name, format.extension());
            for (sub, positions) in [("components", &p.scanned), ("truth", &p.truth)] {
                let geometry = Geometry {
                    cloud: cloud(p, positions),
                    triangles: Vec::new(),
                    metadata: metadata.clone(),
                };
                write_geometry(&dir.join(sub).join(&file), &geometry, Encoding::Binary)?;
            }
            let entry = ComponentEntry::new(&p.name, format!("components/{file}"));
            components.push(if i == 0 { entry.fixed() } else { entry });
        }
        let mut correspondences = Vec::with_capacity(self.correspondences.len());
        for c in &self.correspondences {
            let (a, b) = (&self.planks[c.a].name, &self.planks[c.b].name);
            let file = format!("pairs/{a}-{b}.csv");
            write_atomic(&dir.join(&file), |w| {
                writeln!(w, "ax,ay,az,bx,by,bz")?;
                for (x, y) in &c.pairs {
                    writeln!(w, "{},{},{},{},{},{}", x.x, x.y, x.z, y.x, y.y, y.z)?;
                }
                Ok(())
            })?;
            correspondences.push(CorrespondenceEntry {
                a: a.clone(),
                b: b.clone(),
                pairs: file.into(),
            });
        }
        let project = ProjectFile {
            parameters: parameters.clone(),
            components,
            correspondences,
        };
        let toml = format!("# {title}\n\n{}", project.to_toml()?);
        write_atomic(&dir.join("project.toml"), |w| w.write_all(toml.as_bytes()))?;
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn small(distortion: f64) -> Boat {
        synth_boat(&BoatOptions {
            planks: 6,
            length: 12.0,
            points_per_plank: 500,
            noise: 0.0,
            pair_noise: 0.0,
            distortion,
            ..BoatOptions::default()
        })
        .unwrap()
    }

    #[test]
    fn pairs_coincide_in_the_truth_state_and_separate_when_scanned() {
        let truth = small(0.0);
        assert_eq!(truth.planks.len(), 6);
        let mut n = 0;
        for c in &truth.correspondences {
            for (a, b) in &c.pairs {
                assert!((a - b).norm() < 1e-9);
                n += 1;
            }
        }
        assert!(n > 20, "{n} pairs");
        for p in &truth.planks {
            assert!(
                p.truth
                    .iter()
                    .zip(&p.scanned)
                    .all(|(a, b)| (a - b).norm() < 1e-12)
            );
        }
        let scanned = small(1.0);
        let gaps: Vec<f64> = scanned
            .correspondences
            .iter()
            .flat_map(|c| c.pairs.iter().map(|(a, b)| (a - b).norm()))
            .collect();
        let mean = gaps.iter().sum::<f64>() / gaps.len() as f64;
        assert!(mean > 0.01 && mean < 0.2, "mean gap {mean}");
        // The gauge plank is as it truly is.
        assert_eq!(scanned.planks[0].name, "p01");
        assert_eq!(scanned.planks[0].scanned, scanned.planks[0].truth);
    }

    #[test]
    fn a_sag_moves_every_plank_and_keeps_every_seam_closed() {
        let sagged = synth_boat(&BoatOptions {
            planks: 6,
            length: 12.0,
            points_per_plank: 500,
            noise: 0.0,
            pair_noise: 0.0,
            distortion: 0.0,
            sag: 0.05,
            ..BoatOptions::default()
        })
        .unwrap();
        for c in &sagged.correspondences {
            for (a, b) in &c.pairs {
                assert!((a - b).norm() < 1e-9);
            }
        }
        // Amidships the hull has dropped by the sag, the ends not at all.
        for p in &sagged.planks {
            for (s, t) in p.scanned.iter().zip(&p.truth) {
                let u = 2.0 * t.x / 12.0;
                assert!((t.z - s.z - 0.05 * (1.0 - u * u)).abs() < 1e-9);
                assert!((s.x - t.x).abs() < 1e-9 && (s.y - t.y).abs() < 1e-9);
            }
        }
    }

    #[test]
    fn hull_options_shape_the_hull_and_bad_ones_are_refused() {
        let make = |o: BoatOptions| {
            synth_boat(&BoatOptions {
                planks: 10,
                length: 12.0,
                points_per_plank: 300,
                distortion: 0.0,
                ..o
            })
        };
        let strakes = |b: &Boat| b.planks.iter().map(|p| p.strake).max().unwrap() + 1;
        let five = make(BoatOptions {
            strakes: Some(5),
            ..BoatOptions::default()
        })
        .unwrap();
        assert_eq!(strakes(&five), 5);
        assert_eq!(strakes(&make(BoatOptions::default()).unwrap()), 5);
        let three = make(BoatOptions {
            strakes: Some(3),
            ..BoatOptions::default()
        })
        .unwrap();
        assert_eq!(strakes(&three), 3);
        // A flat bottom is shallower: the sheer strake's points lie lower than on a round hull.
        let depth = |flare: f64| {
            let b = make(BoatOptions {
                flare,
                rocker: 0.0,
                ..BoatOptions::default()
            })
            .unwrap();
            b.planks
                .iter()
                .flat_map(|p| p.truth.iter().map(|q| q.z))
                .fold(f64::MIN, f64::max)
        };
        let (flat, round) = (depth(0.5), depth(1.4));
        assert!(flat < 0.6 * round, "flat {flat}, round {round}");
        for bad in [
            BoatOptions {
                strakes: Some(4),
                ..BoatOptions::default()
            },
            BoatOptions {
                strakes: Some(11),
                ..BoatOptions::default()
            },
            BoatOptions {
                flare: 2.0,
                ..BoatOptions::default()
            },
            BoatOptions {
                sag: -1.0,
                ..BoatOptions::default()
            },
            BoatOptions {
                twist_scale: f64::NAN,
                ..BoatOptions::default()
            },
        ] {
            assert!(make(bad).is_err());
        }
    }

    #[test]
    fn planks_lie_on_the_hull_with_their_width_and_same_seed_same_boat() {
        let a = small(1.0);
        let b = small(1.0);
        for (p, q) in a.planks.iter().zip(&b.planks) {
            assert_eq!(p.scanned, q.scanned);
        }
        // Truth points are within the plank width of the strake centre line, on the hull.
        let hull = Hull {
            len: 12.0,
            half: 3.0 * PLANK_WIDTH / 2.0,
            flare: 1.2,
            rocker: 0.03,
            sag: 0.0,
        };
        for p in &a.planks {
            let x = p.x0 + p.length / 2.0;
            let sigma = -hull.half + (p.strake as f64 + 0.5) * PLANK_WIDTH;
            let centre = hull.at(x, sigma);
            let nearest = p
                .truth
                .iter()
                .map(|q| (q - centre).norm())
                .fold(f64::INFINITY, f64::min);
            assert!(nearest < 0.1, "{}: {nearest}", p.name);
        }
        assert_eq!(strake_count(26), 11);
        assert_eq!(strake_count(6), 3);
    }
}
