//! Estimating a timber's rest ruled surface from its point cloud [RS-FFD, Sect. 3.1.1–3.1.2].
//!
//! 1. **Skeleton**: the L1-medial skeleton [Huang et al. 2013] (or the slice fast path), one branch
//!    ordered along the timber and extended to its ends.
//! 2. **Directrix** [Eq. 2–4]: a clamped B-spline fitted to the skeleton by least squares with its
//!    end points fixed at the skeleton's extremes along the skeleton's principal axis, then
//!    foot-point re-parametrisation until the fit stops improving.
//! 3. **Generator** [Eq. 5]: the width direction, taken from the cross-sections rather than the
//!    global PCA (whose second axis is the bend for a strongly bent plank, DESIGN.md). The cloud is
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

use ffdkit_geom::Vec3;
use ffdkit_geom::pca::Pca;
use ffdkit_geom::skeleton::{L1Options, Skeleton, l1_medial_skeleton, slice_skeleton};
use ffdkit_spline::{Curve3, FitOptions, fit_reparametrised};
use nalgebra::{Matrix3, SymmetricEigen};

use crate::error::RsffdError;
use crate::ruled::{RuledOptions, RuledSurface, SkeletonMethod};

/// Number of parameter slabs the generator is estimated from.
pub const GENERATOR_STATIONS: usize = 24;

/// Fewest points a slab needs to count in the generator estimate.
pub const MIN_STATION_POINTS: usize = 8;

/// At most this many points (every k-th, deterministic) enter the generator estimate.
pub const GENERATOR_MAX_POINTS: usize = 6000;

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
    use crate::synth::{Bend, PlankDims, PlankShape, SampleOptions, Twist, sample_plank};
    use ffdkit_geom::skeleton::Skeleton;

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
}
