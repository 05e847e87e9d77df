//! Estimating a timber's rest ruled surface from its point cloud [RS-FFD, Sect. 3.1.1–3.1.2].
//!
//! 1. **Skeleton**: the L1-medial skeleton [Huang et al. 2013] (or the slice fast path), one branch
//!    ordered along the timber and extended to its ends.
//! 2. **Directrix** [Eq. 2–4]: a clamped B-spline fitted to the skeleton by least squares with its
//!    end points fixed at the skeleton's extremes along the skeleton's principal axis, then
//!    foot-point re-parametrisation until the fit stops improving.
//! 3. **Generator** [Eq. 5]: the width direction, taken from the cross-sections rather than the
//!    global PCA (whose second axis is the bend for a strongly bent plank; docs/design.md). The cloud is
//!    cut into `GENERATOR_STATIONS` slabs by foot-point parameter; in each, the offsets
//!    `r = x − d(β)` (perpendicular to the tangent) are centred and the dominant axis `w_k` of
//!    their covariance is the in-surface direction across the tangent. The `w_k` are sign-aligned
//!    from the middle outwards and averaged:
//!
//! ```text
//! C_k = Σ_{x ∈ slab k} (r − r̄_k)(r − r̄_k)ᵀ,   w_k = top eigenvector of C_k,   v = Σ_k w_k / ‖Σ_k w_k‖
//! ```
//!
//! A plank bent across its face keeps `w_k` constant (the width); one bent in its own plane has
//! `w_k` turning with the tangent, and their mean is still in that plane across the chord, which
//! Gram–Schmidt turns into the width at every `β`. The sign of `v` is fixed so that its
//! largest-magnitude component is positive.
//!
//! [`FitQuality`] then says how well the surface describes the cloud and whether the cloud is
//! one timber at all (beyond the paper, which assumes it is).

use ffdkit_geom::Vec3;
use ffdkit_geom::knn::KdTree;
use ffdkit_geom::pca::Pca;
use ffdkit_geom::skeleton::{L1Options, Skeleton, l1_medial_skeleton, slice_skeleton};
use ffdkit_spline::{Curve3, FitOptions, fit_reparametrised};
use nalgebra::{Matrix3, SymmetricEigen};
use serde::{Deserialize, Serialize};

use crate::error::RsffdError;
use crate::ruled::{RuledOptions, RuledSurface, SkeletonMethod};

/// Number of parameter slabs the generator is estimated from.
pub const GENERATOR_STATIONS: usize = 24;

/// Fewest points a slab needs to count in the generator estimate.
pub const MIN_STATION_POINTS: usize = 8;

/// At most this many points (every k-th, deterministic) enter the generator estimate.
pub const GENERATOR_MAX_POINTS: usize = 6000;

/// Below this elongation (length over width) a cloud is not timber-like ([`FitQuality::warnings`]).
pub const MIN_ELONGATION: f64 = 3.0;

/// Below this coverage the directrix misses part of the cloud ([`FitQuality::warnings`]).
pub const MIN_COVERAGE: f64 = 0.9;

/// A point lies off the timber (on a branch) when its distance across the directrix exceeds this
/// many times the median of those distances: a plank's cross-section, whatever its aspect ratio,
/// stays within about twice its median (the median is at least a quarter of the width), a
/// pipe's within one.
pub const BRANCH_DISTANCE: f64 = 2.5;

/// How well a fitted ruled surface describes its cloud, and whether the cloud looks like one
/// timber. Measured on at most [`GENERATOR_MAX_POINTS`] points (every k-th), each with its
/// foot point `d(β)` on the directrix, frame `(l1, l2, l3)` there [Eq. 6] and offset
/// `r = x − d(β)`; `ρ = ‖r − (r·l1) l1‖` is its distance across the directrix.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct FitQuality {
    /// The directrix's chord `‖d(b) − d(a)‖` over the cloud's extent along the chord: 1 when the
    /// directrix reaches both ends of the cloud.
    pub coverage: f64,
    /// RMS distance of the points to the ruled surface, `√mean (r·l3)²`, in the cloud's units
    /// (for a board of thickness `h` fitted well, about `h/√12`).
    pub rms_residual: f64,
    /// Directrix length over the cloud's width `2 · q95(ρ)`.
    pub elongation: f64,
    /// Branches along the directrix: 1 plus the groups (by foot parameter) of points farther
    /// than [`BRANCH_DISTANCE`] times the median `ρ`, each of at least 10 points and 0.5 % of
    /// the sample; points beyond the directrix's ends do not count.
    pub branches: usize,
    /// How far the control polygon leaves the cloud: the largest distance from the polygon
    /// (each edge sampled 16 times) to the nearest point, over the width.
    pub outside: f64,
}

impl FitQuality {
    /// The quality of `ruled` fitted to `points`.
    pub fn of(ruled: &RuledSurface, points: &[Vec3]) -> FitQuality {
        let stride = points.len().div_ceil(GENERATOR_MAX_POINTS).max(1);
        let sample: Vec<Vec3> = points.iter().step_by(stride).copied().collect();
        let d = ruled.directrix();
        let (a, b) = d.domain();
        let (p0, p1) = (d.eval(a), d.eval(b));
        let chord = (p1 - p0).norm();
        let axis = (p1 - p0) / chord;
        let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
        let mut squares = 0.0;
        let mut across = Vec::with_capacity(sample.len());
        for x in &sample {
            let u = (x - p0).dot(&axis);
            (lo, hi) = (lo.min(u), hi.max(u));
            let foot = d.project(x);
            let (origin, frame) = ruled.frame_at(foot.t);
            let r = x - origin;
            let l1: Vec3 = frame.row(0).transpose();
            let l3: Vec3 = frame.row(2).transpose();
            squares += r.dot(&l3).powi(2);
            let inside = foot.t > a + 1e-9 * (b - a) && foot.t < b - 1e-9 * (b - a);
            across.push(((r - l1 * r.dot(&l1)).norm(), foot.t, inside));
        }
        let mut rho: Vec<f64> = across.iter().map(|&(r, _, _)| r).collect();
        rho.sort_by(f64::total_cmp);
        let quantile = |q: f64| rho[((rho.len() - 1) as f64 * q).round() as usize];
        let width = 2.0 * quantile(0.95);
        let far = BRANCH_DISTANCE * quantile(0.5);
        let mut far_t: Vec<f64> = across
            .iter()
            .filter(|&&(r, _, inside)| inside && r > far)
            .map(|&(_, t, _)| t)
            .collect();
        far_t.sort_by(f64::total_cmp);
        let min_group = (sample.len() / 200).max(10);
        let gap = (b - a) / GENERATOR_STATIONS as f64;
        let mut groups = 0;
        let mut start = 0;
        for i in 1..=far_t.len() {
            if i == far_t.len() || far_t[i] - far_t[i - 1] > gap {
                groups += usize::from(i - start >= min_group);
                start = i;
            }
        }
        let tree = KdTree::new(&sample);
        let polygon = d.control_points();
        let outside = polygon
            .windows(2)
            .flat_map(|w| (0..=16).map(move |k| w[0] + (w[1] - w[0]) * (k as f64 / 16.0)))
            .map(|p| tree.nearest(&p).1)
            .fold(0.0, f64::max);
        FitQuality {
            coverage: chord / (hi - lo),
            rms_residual: (squares / sample.len() as f64).sqrt(),
            elongation: ruled.length() / width,
            branches: 1 + groups,
            outside: outside / width,
        }
    }

    /// One sentence per problem, each saying what to do: a cloud that is not timber-like
    /// (elongation below [`MIN_ELONGATION`]), branched, or poorly covered (coverage below
    /// [`MIN_COVERAGE`]). Empty when the fit looks sound.
    pub fn warnings(&self) -> Vec<String> {
        let mut w = Vec::new();
        if self.elongation < MIN_ELONGATION {
            w.push(format!(
                "the cloud is only {:.1} times as long as it is wide (a timber is at least {MIN_ELONGATION}): \
                 it is not timber-like and a ruled surface describes it poorly; crop it to one \
                 timber",
                self.elongation
            ));
        }
        if self.branches > 1 {
            w.push(format!(
                "the cloud has {} branches along the directrix (points far across it): crop it to one \
                 member, or fit with --skeleton slices or more --control-points",
                self.branches
            ));
        }
        if self.coverage < MIN_COVERAGE {
            w.push(format!(
                "the directrix spans only {:.2} of the cloud's extent (at least {MIN_COVERAGE}): \
                 fit with --skeleton slices or more --control-points, or crop stray points",
                self.coverage
            ));
        }
        w
    }
}

/// Settings of [`RuledSurface::fit`]; the defaults are the paper's (Table 1 and Sect. 3).
#[derive(Debug, Clone, PartialEq)]
pub struct FitSettings {
    /// Directrix degree (default 3).
    pub degree: usize,
    /// Directrix control points (default 4).
    pub control_points: usize,
    /// Discrete points `n_d` (default 100).
    pub discrete_points: usize,
    /// Skeleton method (default [`SkeletonMethod::L1`]).
    pub skeleton: SkeletonMethod,
    /// Options of the L1-medial skeleton.
    pub l1: L1Options,
    /// Slices of the slice skeleton (default 40).
    pub slices: usize,
    /// Most directrix fits of the foot-point re-parametrisation (default 50).
    pub max_iterations: usize,
    /// Relative RMS improvement below which re-parametrisation stops (default 1e-6).
    pub tolerance: f64,
    /// Deformation options stored with the surface.
    pub options: RuledOptions,
}

impl Default for FitSettings {
    fn default() -> Self {
        FitSettings {
            degree: 3,
            control_points: 4,
            discrete_points: 100,
            skeleton: SkeletonMethod::L1,
            l1: L1Options::default(),
            slices: 40,
            max_iterations: 50,
            tolerance: 1e-6,
            options: RuledOptions::default(),
        }
    }
}

impl RuledSurface {
    /// Fits the rest ruled surface of the cloud `points` (module documentation for the method).
    ///
    /// # Errors
    /// [`RsffdError::Geom`] from the skeleton: too few points, non-finite coordinates, no dominant
    /// direction (a ball of points); [`RsffdError::Spline`] from the directrix fit;
    /// [`RsffdError::TooFewPoints`] when fewer than 3 cross-sections have enough points for the
    /// generator; and the errors of [`RuledSurface::new`].
    pub fn fit(points: &[Vec3], settings: &FitSettings) -> Result<RuledSurface, RsffdError> {
        let skeleton = match settings.skeleton {
            SkeletonMethod::L1 => l1_medial_skeleton(points, &settings.l1)?,
            SkeletonMethod::Slices => slice_skeleton(points, settings.slices)?,
        };
        let directrix = fit_directrix(&skeleton, settings)?;
        let generator = estimate_generator(&directrix, points)?;
        Ok(RuledSurface::new(
            directrix,
            generator,
            settings.discrete_points,
            settings.options,
        )?
        .with_skeleton(settings.skeleton, skeleton.points))
    }
}

/// The directrix fitted to an ordered skeleton, ends fixed at its extremes along its principal
/// axis [Eq. 4].
fn fit_directrix(skeleton: &Skeleton, settings: &FitSettings) -> Result<Curve3, RsffdError> {
    let pts = &skeleton.points;
    let (mut first, mut last) = (0, pts.len() - 1);
    if pts.len() >= 3 {
        let pca = Pca::of(pts)?;
        let along = |i: usize| (pts[i] - pca.centroid).dot(&pca.axes[0]);
        let lo = (0..pts.len())
            .min_by(|&a, &b| along(a).total_cmp(&along(b)))
            .expect("non-empty");
        let hi = (0..pts.len())
            .max_by(|&a, &b| along(a).total_cmp(&along(b)))
            .expect("non-empty");
        (first, last) = (lo.min(hi), lo.max(hi));
    }
    let mut options = FitOptions::new(settings.degree, settings.control_points);
    options.ends = Some((pts[first], pts[last]));
    options.max_iterations = settings.max_iterations;
    options.tolerance = settings.tolerance;
    Ok(fit_reparametrised(&pts[first..=last], &options)?.curve)
}

/// The generator direction `v` of the cloud around `directrix` (module documentation).
fn estimate_generator(directrix: &Curve3, points: &[Vec3]) -> Result<Vec3, RsffdError> {
    let stride = points.len().div_ceil(GENERATOR_MAX_POINTS).max(1);
    let (a, b) = directrix.domain();
    let mut offsets: Vec<Vec<Vec3>> = vec![Vec::new(); GENERATOR_STATIONS];
    for x in points.iter().step_by(stride) {
        let foot = directrix.project(x);
        let k = (((foot.t - a) / (b - a) * GENERATOR_STATIONS as f64) as usize)
            .min(GENERATOR_STATIONS - 1);
        offsets[k].push(x - foot.point);
    }
    let widths: Vec<Vec3> = offsets
        .iter()
        .filter(|r| r.len() >= MIN_STATION_POINTS)
        .map(|r| {
            let mean = r.iter().sum::<Vec3>() / r.len() as f64;
            let c = r
                .iter()
                .map(|x| (x - mean) * (x - mean).transpose())
                .sum::<Matrix3<f64>>();
            let eig = SymmetricEigen::new(c);
            let top = eig.eigenvalues.imax();
            eig.eigenvectors.column(top).into_owned()
        })
        .collect();
    if widths.len() < 3 {
        return Err(RsffdError::TooFewPoints {
            what: "generator estimate (cross-sections with enough points)",
            got: widths.len(),
            need: 3,
        });
    }
    // Align signs from the middle outwards, each with its aligned neighbour.
    let mid = widths.len() / 2;
    let mut aligned = widths.clone();
    for k in (0..mid).rev().chain(mid + 1..widths.len()) {
        let neighbour = if k < mid {
            aligned[k + 1]
        } else {
            aligned[k - 1]
        };
        if aligned[k].dot(&neighbour) < 0.0 {
            aligned[k] = -aligned[k];
        }
    }
    let v = aligned.iter().sum::<Vec3>().normalize();
    let big = v.iamax();
    Ok(if v[big] < 0.0 { -v } else { v })
}

#[cfg(test)]
mod tests {
    use super::*;
    use ffdkit_geom::skeleton::Skeleton;
    use ffdkit_synth::{Bend, PlankDims, PlankShape, SampleOptions, Twist, sample_plank};

    const DIMS: PlankDims = PlankDims {
        length: 12.0,
        width: 0.5,
        thickness: 0.06,
    };

    /// Hausdorff distance between the fitted directrix and the true centreline (dense samples).
    fn directrix_error(r: &RuledSurface, shape: &PlankShape) -> f64 {
        let fitted = Skeleton {
            points: r.directrix().sample(400),
        };
        let truth = Skeleton {
            points: shape.directrix(400),
        };
        fitted.hausdorff(&truth)
    }

    /// Angle (degrees, sign-free) between the fitted generator `v` and the true width (constant
    /// along an untwisted plank). Twisted and S-curved planks: `tests/rsffd_synth.rs`.
    fn generator_error(r: &RuledSurface, shape: &PlankShape) -> f64 {
        let w = shape.frame(DIMS.length / 2.0).width;
        r.generator().dot(&w).abs().min(1.0).acos().to_degrees()
    }

    fn plank(bend: Bend, twist: Twist, opts: SampleOptions) -> (PlankShape, Vec<Vec3>) {
        let shape = PlankShape::new(DIMS, bend, twist).unwrap();
        let p = sample_plank(shape.clone(), &opts).unwrap();
        (shape, p.points)
    }

    #[test]
    fn strongly_bent_plank_gives_the_width_not_the_bend() {
        // 12 m × 0.5 m bent by 0.6 m: the global PCA's second axis is the bend (z), not the width.
        let opts = SampleOptions {
            density: 2000.0,
            noise: 0.002,
            holes: 6,
            hole_radius: 0.15,
            seed: 3,
            ..SampleOptions::default()
        };
        let (shape, pts) = plank(Bend::Arc { sagitta: 0.6 }, Twist::None, opts);
        let pca = Pca::of(&pts).unwrap();
        assert!(
            pca.axes[1].z.abs() > 0.9,
            "the test needs the bend as PCA axis 1: {:?}",
            pca.axes[1]
        );
        for method in [SkeletonMethod::L1, SkeletonMethod::Slices] {
            let r = RuledSurface::fit(
                &pts,
                &FitSettings {
                    skeleton: method,
                    ..FitSettings::default()
                },
            )
            .unwrap();
            assert!(
                generator_error(&r, &shape) < 2.0,
                "{method:?}: {}°",
                generator_error(&r, &shape)
            );
            assert!(
                directrix_error(&r, &shape) < 0.01 * DIMS.length,
                "{method:?}: {}",
                directrix_error(&r, &shape)
            );
        }
    }

    #[test]
    fn a_ball_of_points_has_no_dominant_direction() {
        let pts: Vec<Vec3> = (0..500)
            .map(|i| {
                let (t, p) = (
                    i as f64 * 2.399963,
                    (1.0 - 2.0 * (i as f64 + 0.5) / 500.0).acos(),
                );
                Vec3::new(p.sin() * t.cos(), p.sin() * t.sin(), p.cos())
            })
            .collect();
        let e = RuledSurface::fit(&pts, &FitSettings::default()).unwrap_err();
        assert!(e.to_string().contains("no dominant direction"), "{e}");
        let few = RuledSurface::fit(&pts[..5], &FitSettings::default()).unwrap_err();
        assert!(few.to_string().contains("at least"), "{few}");
    }

    /// Seeded uniform points on the lateral surface of the cylinder of radius `r` from `a` to `b`.
    fn tube(a: Vec3, b: Vec3, r: f64, n: usize, seed: u64) -> Vec<Vec3> {
        use rand::{RngExt, SeedableRng};
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(seed);
        let axis = (b - a).normalize();
        let u = axis.cross(&Vec3::new(0.3, 0.5, 0.8)).normalize();
        let v = axis.cross(&u);
        (0..n)
            .map(|_| {
                let (s, phi) = (
                    rng.random::<f64>(),
                    rng.random::<f64>() * std::f64::consts::TAU,
                );
                a + (b - a) * s + r * (u * phi.cos() + v * phi.sin())
            })
            .collect()
    }

    fn quality(pts: &[Vec3]) -> FitQuality {
        let r = RuledSurface::fit(pts, &FitSettings::default()).unwrap();
        FitQuality::of(&r, pts)
    }

    #[test]
    fn straight_and_bent_planks_fit_without_a_warning() {
        let opts = SampleOptions {
            density: 400.0,
            noise: 0.001,
            seed: 5,
            ..SampleOptions::default()
        };
        for bend in [Bend::Straight, Bend::Arc { sagitta: 0.6 }] {
            let (_, pts) = plank(bend.clone(), Twist::None, opts.clone());
            let q = quality(&pts);
            assert!(
                q.warnings().is_empty(),
                "{bend:?}: {q:?} {:?}",
                q.warnings()
            );
            assert_eq!(q.branches, 1, "{bend:?}");
            assert!(q.coverage > 0.95 && q.coverage < 1.01, "{bend:?}: {q:?}");
            // Length 12 over width 0.5.
            assert!(
                q.elongation > 20.0 && q.elongation < 28.0,
                "{bend:?}: {q:?}"
            );
            // Points on the faces lie ±h/2 off the surface: RMS about h/2.
            assert!(q.rms_residual < 0.6 * DIMS.thickness, "{bend:?}: {q:?}");
            // A straight plank's polygon runs inside it; a cubic's inner control points stand off
            // an arc of sagitta s by about s/3 (0.2 m here, 0.4 widths).
            let standoff = match bend {
                Bend::Arc { sagitta } => sagitta / 3.0 / DIMS.width,
                _ => 0.0,
            };
            assert!((q.outside - standoff).abs() < 0.2, "{bend:?}: {q:?}");
        }
    }

    #[test]
    fn a_pipe_with_a_t_branch_is_branched() {
        let mut pts = tube(Vec3::zeros(), Vec3::new(3.0, 0.0, 0.0), 0.08, 6000, 1);
        pts.extend(tube(
            Vec3::new(1.2, 0.08, 0.0),
            Vec3::new(1.2, 0.9, 0.0),
            0.08,
            1800,
            2,
        ));
        let q = quality(&pts);
        assert!(q.branches >= 2, "{q:?}");
        assert!(
            q.warnings().iter().any(|w| w.contains("branches")),
            "{:?}",
            q.warnings()
        );
        // The same pipe without its branch is one timber.
        let plain = quality(&pts[..6000]);
        assert_eq!(plain.branches, 1, "{plain:?}");
        assert!(plain.warnings().is_empty(), "{:?}", plain.warnings());
    }

    #[test]
    fn a_bunny_like_blob_is_not_timber_like() {
        // An egg with two ears: 1.6 × 1.0 × 0.8 semi-axes (dominant enough for the skeleton).
        let n = 4000;
        let mut pts: Vec<Vec3> = (0..n)
            .map(|i| {
                let (t, p) = (
                    i as f64 * 2.399963,
                    (1.0 - 2.0 * (i as f64 + 0.5) / n as f64).acos(),
                );
                Vec3::new(
                    1.6 * p.sin() * t.cos(),
                    1.0 * p.sin() * t.sin(),
                    0.8 * p.cos(),
                )
            })
            .collect();
        pts.extend(tube(
            Vec3::new(1.0, 0.3, 0.5),
            Vec3::new(1.3, 0.4, 1.4),
            0.1,
            400,
            3,
        ));
        pts.extend(tube(
            Vec3::new(1.0, -0.3, 0.5),
            Vec3::new(1.3, -0.4, 1.4),
            0.1,
            400,
            4,
        ));
        let q = quality(&pts);
        assert!(q.elongation < MIN_ELONGATION, "{q:?}");
        assert!(
            q.warnings()[0].contains("not timber-like"),
            "{:?}",
            q.warnings()
        );
    }
}
