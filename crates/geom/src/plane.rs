//! Least-squares plane through a 3D point set, with an in-plane 2D frame.
//!
//! The plane minimising the sum of squared orthogonal distances passes through the centroid `c`
//! and is normal to the covariance's eigenvector of smallest eigenvalue [Pearson 1901]:
//!
//! ```text
//! n = argmin_{‖n‖=1} Σ ((p_i − c) · n)²  = axes[2] of the PCA (see `pca`)
//! ```

use crate::pca::Pca;
use crate::{GeomError, Vec2, Vec3};

/// Relative spread below which points count as collinear: `λ_1 ≤ COLLINEAR_TOLERANCE · λ_0`,
/// where `λ_0 ≥ λ_1` are the two largest PCA variances (a width below about 10⁻⁶ of the length).
pub const COLLINEAR_TOLERANCE: f64 = 1e-12;

/// A plane with an orthonormal right-handed frame: `u_axis × v_axis = normal`.
///
/// In-plane coordinates of `p` are `((p − origin)·u, (p − origin)·v)`, its signed distance is
/// `(p − origin)·normal`.
#[derive(Debug, Clone, PartialEq)]
pub struct Plane {
    /// A point on the plane (the centroid of the fitted points).
    pub origin: Vec3,
    /// Unit normal.
    pub normal: Vec3,
    /// First in-plane unit axis (the direction of largest spread for a fitted plane).
    pub u_axis: Vec3,
    /// Second in-plane unit axis, `normal × u_axis`.
    pub v_axis: Vec3,
}

impl Plane {
    /// Least-squares plane of `points` (at least 3, finite, not collinear): origin at the
    /// centroid, `u_axis, v_axis, normal` = the PCA axes (sign convention of [`Pca`]).
    ///
    /// ```
    /// use ffdkit_geom::{Vec3, plane::Plane};
    /// let pts = [Vec3::new(0.0, 0.0, 1.0), Vec3::new(2.0, 0.0, 1.0), Vec3::new(0.0, 1.0, 1.0)];
    /// let plane = Plane::fit(&pts).unwrap();
    /// assert!((plane.normal.z.abs() - 1.0).abs() < 1e-12);
    /// assert!(plane.signed_distance(&Vec3::new(5.0, 5.0, 1.0)).abs() < 1e-12);
    /// ```
    ///
    /// # Errors
    /// The errors of [`Pca::of`], and [`GeomError::Degenerate`] when the points are coincident
    /// or collinear (see [`COLLINEAR_TOLERANCE`]), which leaves the normal undetermined.
    pub fn fit(points: &[Vec3]) -> Result<Plane, GeomError> {
        let pca = Pca::of(points)?;
        let [l0, l1, _] = pca.variances;
        if l0 == 0.0 || l1 <= COLLINEAR_TOLERANCE * l0 {
            return Err(GeomError::Degenerate {
                what: "plane fit".into(),
                message: format!(
                    "the {} points are {} (variances {l0:e}, {l1:e}); a plane needs points \
                     spread in two directions",
                    points.len(),
                    if l0 == 0.0 { "coincident" } else { "collinear" }
                ),
            });
        }
        let [u_axis, v_axis, normal] = pca.axes;
        Ok(Plane {
            origin: pca.centroid,
            normal,
            u_axis,
            v_axis,
        })
    }

    /// In-plane coordinates `((p − origin)·u_axis, (p − origin)·v_axis)` of the orthogonal
    /// projection of `p`.
    pub fn project(&self, p: &Vec3) -> Vec2 {
        let d = p - self.origin;
        Vec2::new(d.dot(&self.u_axis), d.dot(&self.v_axis))
    }

    /// Signed distance `(p − origin)·normal`, positive on the side the normal points to.
    pub fn signed_distance(&self, p: &Vec3) -> f64 {
        (p - self.origin).dot(&self.normal)
    }
}

#[cfg(test)]
mod tests {
    use approx::assert_relative_eq;
    use rand::{RngExt, SeedableRng};
    use rand_chacha::ChaCha8Rng;
    use rand_distr::{Distribution, Normal};

    use super::*;

    #[test]
    fn noisy_planar_points_recover_the_normal() {
        let mut rng = ChaCha8Rng::seed_from_u64(5);
        let normal = Vec3::new(0.3, -0.5, 0.8).normalize();
        let u = normal.cross(&Vec3::x()).normalize();
        let v = normal.cross(&u);
        let origin = Vec3::new(100.0, 200.0, -30.0);
        let noise = Normal::new(0.0, 0.01).unwrap();
        let pts: Vec<Vec3> = (0..5000)
            .map(|_| {
                let (a, b): (f64, f64) = (rng.random_range(-2.0..2.0), rng.random_range(-1.0..1.0));
                origin + a * u + b * v + noise.sample(&mut rng) * normal
            })
            .collect();
        let plane = Plane::fit(&pts).unwrap();
        // Tilt error ≈ σ_noise / (σ_b · √n) ≈ 0.01 / (0.58 · 71) ≈ 2.5e-4 rad (bound: 1.4e-3).
        assert!(
            plane.normal.dot(&normal).abs() > 1.0 - 1e-6,
            "{:?}",
            plane.normal
        );
        assert!(plane.signed_distance(&origin).abs() < 1e-3);
        // The frame is orthonormal and right-handed; u is the long (a) direction.
        assert_relative_eq!(
            plane.u_axis.cross(&plane.v_axis).dot(&plane.normal),
            1.0,
            epsilon = 1e-12
        );
        // In-plane axis error ≈ σ_a σ_b / ((σ_a² − σ_b²) √n) ≈ 0.67 / 71 ≈ 0.0094 rad (bound: 0.04).
        assert!(plane.u_axis.dot(&u).abs() > 0.04f64.cos());
        // Projection and signed distance reconstruct any point.
        let p = Vec3::new(101.0, 199.0, -29.0);
        let q = plane.project(&p);
        let back = plane.origin
            + q.x * plane.u_axis
            + q.y * plane.v_axis
            + plane.signed_distance(&p) * plane.normal;
        assert_relative_eq!((back - p).norm(), 0.0, epsilon = 1e-9);
    }

    #[test]
    fn exact_plane_has_zero_residuals() {
        let pts: Vec<Vec3> = (0..20)
            .map(|i| Vec3::new((i % 5) as f64, (i / 5) as f64, 2.0 * (i % 5) as f64 - 1.0))
            .collect();
        let plane = Plane::fit(&pts).unwrap();
        let n = Vec3::new(2.0, 0.0, -1.0).normalize();
        assert_relative_eq!(plane.normal.dot(&n).abs(), 1.0, epsilon = 1e-12);
        for p in &pts {
            assert!(plane.signed_distance(p).abs() < 1e-12);
        }
    }

    #[test]
    fn collinear_and_coincident_points_are_rejected() {
        let line: Vec<Vec3> = (0..10)
            .map(|i| Vec3::new(1.0, 2.0, 3.0) * i as f64)
            .collect();
        assert!(matches!(
            Plane::fit(&line),
            Err(GeomError::Degenerate { .. })
        ));
        let same = vec![Vec3::new(1.0, 1.0, 1.0); 5];
        assert!(matches!(
            Plane::fit(&same),
            Err(GeomError::Degenerate { .. })
        ));
        assert!(matches!(
            Plane::fit(&line[..2]),
            Err(GeomError::Degenerate { .. })
        ));
    }
}
