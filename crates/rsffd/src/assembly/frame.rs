//! The solver's frame: where and in what units the assembly is solved, whatever the project is
//! written in.
//!
//! Real scans arrive in millimetres or metres, at georeferenced origins (UTM, national grids:
//! offsets of 10⁵–10⁷) and in any orientation. The restoration must be a property of the
//! physical problem, not of those numbers, so every cloud and pair is mapped into one frame
//! before anything is fitted, and every output is mapped back:
//!
//! ```text
//! q = Rᵀ (x − o) / s          (input → solver),       x = s R q + o   (solver → input)
//! o = centroid of every point of every component cloud
//! R = principal axes a_k of those points about o (columns, right-handed), each signed so that
//!     the third moment Σ ((x − o)·a_k)³ of the points along it is positive
//!     (k = 0, 1; a_2 = a_0 × a_1)
//! s = median over components of the cloud's extent along its own principal axis / UNITS_PER_TIMBER
//! ```
//!
//! - **Translation** removes the offset: every coordinate the solver sees is O(project size),
//!   so finite-difference steps, LM's step test `‖D^½ δ‖ ≤ xtol ‖D^½ x‖` and the f64 arithmetic
//!   are the same at the origin and at a UTM offset.
//! - **Rotation** makes the solver's axes the project's own: LM scales each parameter by its
//!   column norm (`D = diag(JᵀJ)`, [Moré 1978]), which is not invariant under a rotation of the
//!   coordinates, and so a rotated project would take another path. The axes' signs come from
//!   the data (the skewness along each axis), not from the input axes, so a rotated input gives
//!   the same solver coordinates to rounding: a sign convention tied to the input axes would
//!   hand the solver a mirrored problem for some rotations, whose path (the fits' orientations,
//!   the order of ties) differs, and whose answer differs within the stopping tolerance
//!   (measured: 4·10⁻⁶ of the size of a cut scan). (Projects whose two principal variances are
//!   equal have no unique frame, and a project symmetric about a principal plane has no skewness
//!   along its normal — that axis then keeps Pca's input-tied sign; a rotation then changes the
//!   path by rounding and the stopping tolerance only.)
//! - **Scale** fixes the balance of the objective [RS-FFD, Eq. 22]: the alignment term is a sum
//!   of squared distances, in length², and the constraint terms [Eq. 19–21] are dimensionless, so
//!   a project written in millimetres would weigh its gaps 10⁶ times more than in metres. The
//!   solver measures lengths in tenths of the median timber length: on the paper's boat, whose
//!   timbers are about ten metres long, that is about the metre its Table 1 was set in.
//!
//! Every length the user gives (`lambda`) stays in input units and is divided by `s`; every
//! length the run reports (distances, directrix lengths, `ε_reg`) is multiplied back.

use ffdkit_geom::Vec3;
use ffdkit_geom::pca::Pca;
use nalgebra::Matrix3;

use crate::RsffdError;
use crate::deform::Params;
use crate::ruled::RuledSurface;

/// The solver's unit of length is the median timber length over this many (module docs).
pub const UNITS_PER_TIMBER: f64 = 10.0;

/// A similarity `x = s R q + o` between the input coordinates `x` and the solver's `q`.
#[derive(Debug, Clone, PartialEq)]
pub struct SolverFrame {
    /// `o`, the input point at the solver's origin.
    pub origin: Vec3,
    /// `R`, whose columns are the solver's axes in input coordinates (a proper rotation).
    pub rotation: Matrix3<f64>,
    /// `s > 0`, the input length of one solver unit.
    pub scale: f64,
}

impl SolverFrame {
    /// The identity frame (input coordinates as they are).
    pub fn identity() -> SolverFrame {
        SolverFrame {
            origin: Vec3::zeros(),
            rotation: Matrix3::identity(),
            scale: 1.0,
        }
    }

    /// The frame of a project whose component clouds are `clouds` (module documentation).
    ///
    /// # Errors
    /// [`RsffdError::Geom`] when a cloud has fewer than 3 points or a non-finite coordinate;
    /// [`RsffdError::InvalidParameter`] when the clouds have no extent.
    pub fn of<'a>(clouds: impl IntoIterator<Item = &'a [Vec3]>) -> Result<SolverFrame, RsffdError> {
        let clouds: Vec<&[Vec3]> = clouds.into_iter().collect();
        let mut extents = clouds
            .iter()
            .map(|c| {
                let pca = Pca::of(c)?;
                let along = c.iter().map(|p| (p - pca.centroid).dot(&pca.axes[0]));
                let (lo, hi) = along.fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), t| {
                    (lo.min(t), hi.max(t))
                });
                Ok(hi - lo)
            })
            .collect::<Result<Vec<f64>, RsffdError>>()?;
        extents.sort_by(f64::total_cmp);
        let median = match extents.len() {
            0 => 0.0,
            n if n % 2 == 1 => extents[n / 2],
            n => 0.5 * (extents[n / 2 - 1] + extents[n / 2]),
        };
        if !(median > 0.0 && median.is_finite()) {
            return Err(RsffdError::invalid(
                "median component extent",
                median,
                "give component clouds that extend along a direction",
            ));
        }
        let all: Vec<Vec3> = clouds.iter().flat_map(|c| c.iter().copied()).collect();
        let pca = Pca::of(&all)?;
        let a0 = skew_signed(&all, &pca, 0);
        let a1 = skew_signed(&all, &pca, 1);
        Ok(SolverFrame {
            origin: pca.centroid,
            rotation: Matrix3::from_columns(&[a0, a1, a0.cross(&a1).normalize()]),
            scale: median / UNITS_PER_TIMBER,
        })
    }

    /// `q = Rᵀ (x − o) / s`.
    pub fn to_solver(&self, x: &Vec3) -> Vec3 {
        self.rotation.tr_mul(&(x - self.origin)) / self.scale
    }

    /// `x = s R q + o`.
    pub fn to_input(&self, q: &Vec3) -> Vec3 {
        self.rotation * q * self.scale + self.origin
    }

    /// A direction (normal, generator) from solver to input axes: `R n`.
    pub fn direction_to_input(&self, n: &Vec3) -> Vec3 {
        self.rotation * n
    }

    /// A direction from input to solver axes: `Rᵀ n`.
    pub fn direction_to_solver(&self, n: &Vec3) -> Vec3 {
        self.rotation.tr_mul(n)
    }

    /// A length in input units, in solver units: `l / s`.
    pub fn length_to_solver(&self, l: f64) -> f64 {
        l / self.scale
    }

    /// A length in solver units, in input units: `s l`.
    pub fn length_to_input(&self, l: f64) -> f64 {
        l * self.scale
    }

    /// A ruled surface in solver coordinates, in input coordinates (directrix control points and
    /// skeleton mapped, generator rotated; the rest length follows).
    ///
    /// # Errors
    /// Those of [`RuledSurface::mapped`] (none for a valid surface and frame).
    pub fn ruled_to_input(&self, ruled: &RuledSurface) -> Result<RuledSurface, RsffdError> {
        ruled.mapped(|q| self.to_input(q), |n| self.direction_to_input(n))
    }

    /// Deformation parameters in solver coordinates, in input coordinates (control points mapped;
    /// twist angles are angles and stay).
    pub fn params_to_input(&self, params: &Params) -> Params {
        Params {
            control_points: params
                .control_points
                .iter()
                .map(|q| self.to_input(q))
                .collect(),
            twist: params.twist.clone(),
        }
    }
}

/// Below this skewness `|γ| = |m₃| / σ³` along an axis, its sign is left to [`Pca`]'s
/// convention: far above the rounding of `m₃` (≈ 10⁻¹⁵ relative), far below the skewness of any
/// real scan along its principal axes.
const MIN_SKEWNESS: f64 = 1e-9;

/// Principal axis `k` of `points`, signed so that the points' third moment along it is positive
/// (module documentation), or as [`Pca`] signs it when the skewness is below [`MIN_SKEWNESS`].
fn skew_signed(points: &[Vec3], pca: &Pca, k: usize) -> Vec3 {
    let a = pca.axes[k];
    let n = points.len() as f64;
    let m3 = points
        .iter()
        .map(|p| (p - pca.centroid).dot(&a).powi(3))
        .sum::<f64>()
        / n;
    let sigma3 = pca.variances[k].powf(1.5);
    if m3.abs() > MIN_SKEWNESS * sigma3 && m3 < 0.0 {
        -a
    } else {
        a
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;
    use nalgebra::{Rotation3, Unit};

    fn plank(offset: Vec3, along: Vec3, n: usize) -> Vec<Vec3> {
        (0..n)
            .map(|i| {
                let t = i as f64 / (n - 1) as f64;
                offset + along * t + Vec3::new(0.0, 0.05 * ((i % 7) as f64), 0.01 * (i % 3) as f64)
            })
            .collect()
    }

    #[test]
    fn the_frame_maps_a_similar_project_to_the_same_solver_points() {
        let a = plank(Vec3::zeros(), Vec3::new(10.0, 0.0, 0.0), 50);
        let b = plank(Vec3::new(0.0, 1.0, 0.2), Vec3::new(12.0, 0.5, 0.0), 60);
        let frame = SolverFrame::of([a.as_slice(), b.as_slice()]).unwrap();
        // The median of the two extents (≈ 10 and ≈ 12) over UNITS_PER_TIMBER.
        assert!(frame.scale > 1.0 && frame.scale < 1.25, "{}", frame.scale);
        // A generic rotation and half turns about the input axes (under which an axis-tied sign
        // convention would hand the solver a mirrored problem).
        let rotations = [
            Rotation3::from_axis_angle(&Unit::new_normalize(Vec3::new(1.0, 2.0, 3.0)), 0.7),
            Rotation3::from_axis_angle(&Vec3::z_axis(), std::f64::consts::PI),
            Rotation3::from_axis_angle(&Vec3::x_axis(), std::f64::consts::PI),
            Rotation3::from_axis_angle(&Unit::new_normalize(Vec3::new(0.3, -0.5, 0.8)), 2.1),
        ];
        for rot in rotations {
            let (s, t) = (1000.0, Vec3::new(5e5, 4.1e6, 50.0));
            let map = |p: &Vec3| rot * p * s + t;
            let a2: Vec<Vec3> = a.iter().map(map).collect();
            let b2: Vec<Vec3> = b.iter().map(map).collect();
            let frame2 = SolverFrame::of([a2.as_slice(), b2.as_slice()]).unwrap();
            assert_relative_eq!(frame2.scale, s * frame.scale, max_relative = 1e-12);
            for (p, p2) in a.iter().zip(&a2).chain(b.iter().zip(&b2)) {
                let (q, q2) = (frame.to_solver(p), frame2.to_solver(p2));
                // Equal, signs included: the axes are signed by the data.
                assert!((q - q2).norm() < 1e-9, "{rot:?}: {q} vs {q2}");
                assert!((frame2.to_input(&q2) - p2).norm() < 1e-9 * s);
            }
        }
        assert_relative_eq!(frame.rotation.determinant(), 1.0, epsilon = 1e-12);
    }

    #[test]
    fn a_cloud_without_extent_is_refused() {
        let p = vec![Vec3::new(1.0, 2.0, 3.0); 10];
        assert!(SolverFrame::of([p.as_slice()]).is_err());
    }
}
