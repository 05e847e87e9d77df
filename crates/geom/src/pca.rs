//! Principal component analysis of a 3D point set.
//!
//! For points `p_0 … p_{n-1}` with centroid `c = (1/n) Σ p_i`, the covariance
//!
//! ```text
//! C = (1/n) Σ (p_i − c)(p_i − c)ᵀ        (3×3, symmetric, positive semi-definite)
//! ```
//!
//! is diagonalised as `C = Σ_k λ_k a_k a_kᵀ`, `λ_0 ≥ λ_1 ≥ λ_2 ≥ 0` [Jolliffe 2002].
//! The centroid is taken first and the outer products are summed about it (two passes), so
//! scan coordinates with large offsets lose no precision.

use crate::{GeomError, Vec3};

/// Centroid, principal axes and variances of a 3D point set.
///
/// - `axes[k]` is the unit eigenvector of the covariance for `variances[k]`, sorted by
///   decreasing variance.
/// - Sign convention (deterministic, data-independent): the component of largest magnitude of
///   `axes[0]` and of `axes[1]` is positive (ties broken by lowest coordinate index); then
///   `axes[2] = axes[0] × axes[1]`, so the frame is right-handed.
/// - `variances[k] = a_kᵀ C a_k`, the variance of the points along `axes[k]` (dividing by `n`,
///   not `n − 1`), in squared input units.
///
/// When two variances are equal the corresponding axes are any orthonormal pair of the shared
/// eigenspace (still deterministic for the same input).
#[derive(Debug, Clone, PartialEq)]
pub struct Pca {
    /// Mean of the points.
    pub centroid: Vec3,
    /// Orthonormal, right-handed principal axes, sorted by decreasing variance.
    pub axes: [Vec3; 3],
    /// Variance along each axis (`λ_0 ≥ λ_1 ≥ λ_2 ≥ 0`).
    pub variances: [f64; 3],
}

impl Pca {
    /// PCA of `points` (at least 3, all finite).
    ///
    /// ```
    /// use ffdkit_geom::{Vec3, pca::Pca};
    /// // A strip along x, 0.2 wide in y, flat in z.
    /// let pts: Vec<Vec3> = (0..10)
    ///     .flat_map(|i| [Vec3::new(i as f64, 0.1, 0.0), Vec3::new(i as f64, -0.1, 0.0)])
    ///     .collect();
    /// let pca = Pca::of(&pts).unwrap();
    /// assert!((pca.axes[0] - Vec3::x()).norm() < 1e-12);
    /// assert!((pca.axes[2] - Vec3::z()).norm() < 1e-12);
    /// assert!(pca.variances[0] > pca.variances[1]);
    /// ```
    ///
    /// # Errors
    /// [`GeomError::Degenerate`] for fewer than 3 points, [`GeomError::NonFinite`] naming the
    /// first point with a NaN or infinite coordinate.
    pub fn of(points: &[Vec3]) -> Result<Pca, GeomError> {
        if points.len() < 3 {
            return Err(GeomError::Degenerate {
                what: "PCA".into(),
                message: format!("{} points given, at least 3 are needed", points.len()),
            });
        }
        check_finite("PCA", points)?;
        let n = points.len() as f64;
        let centroid = points.iter().sum::<Vec3>() / n;
        let cov = points
            .iter()
            .map(|p| {
                let d = p - centroid;
                d * d.transpose()
            })
            .sum::<nalgebra::Matrix3<f64>>()
            / n;
        let eig = nalgebra::SymmetricEigen::new(cov);
        let mut order = [0usize, 1, 2];
        order.sort_by(|&a, &b| {
            eig.eigenvalues[b]
                .total_cmp(&eig.eigenvalues[a])
                .then(a.cmp(&b))
        });
        let axis = |k: usize| canonical_sign(eig.eigenvectors.column(order[k]).normalize());
        let a0 = axis(0);
        let a1 = axis(1);
        let a2 = a0.cross(&a1).normalize();
        let variances = [a0, a1, a2].map(|a| (a.transpose() * cov * a)[0].max(0.0));
        Ok(Pca {
            centroid,
            axes: [a0, a1, a2],
            variances,
        })
    }
}

/// `a` or `−a`, whichever has its largest-magnitude component positive (first such on ties).
fn canonical_sign(a: Vec3) -> Vec3 {
    let mut k = 0;
    for i in 1..3 {
        if a[i].abs() > a[k].abs() {
            k = i;
        }
    }
    if a[k] < 0.0 { -a } else { a }
}

/// [`GeomError::NonFinite`] for the first point of `points` with a NaN or infinite coordinate.
pub(crate) fn check_finite(what: &str, points: &[Vec3]) -> Result<(), GeomError> {
    for (index, p) in points.iter().enumerate() {
        if let Some(&value) = p.iter().find(|c| !c.is_finite()) {
            return Err(GeomError::NonFinite {
                what: what.into(),
                index,
                value,
            });
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use approx::assert_relative_eq;
    use nalgebra::{Matrix3, Rotation3};
    use rand::{RngExt, SeedableRng};
    use rand_chacha::ChaCha8Rng;
    use rand_distr::{Distribution, StandardNormal};

    use super::*;

    /// A random rotation from a seeded axis-angle.
    fn random_rotation(rng: &mut ChaCha8Rng) -> Matrix3<f64> {
        let axis = Vec3::new(rng.random::<f64>() - 0.5, rng.random::<f64>() - 0.5, 0.3);
        let angle = rng.random_range(0.3..3.0);
        *Rotation3::from_axis_angle(&nalgebra::Unit::new_normalize(axis), angle).matrix()
    }

    fn assert_frame(pca: &Pca) {
        for k in 0..3 {
            assert_relative_eq!(pca.axes[k].norm(), 1.0, epsilon = 1e-12);
        }
        assert_relative_eq!(pca.axes[0].dot(&pca.axes[1]), 0.0, epsilon = 1e-12);
        assert_relative_eq!(
            (pca.axes[0].cross(&pca.axes[1]) - pca.axes[2]).norm(),
            0.0,
            epsilon = 1e-12
        );
        assert!(pca.variances[0] >= pca.variances[1] && pca.variances[1] >= pca.variances[2]);
    }

    /// Axes agree up to sign (the sign convention is checked separately).
    fn assert_same_axis(a: &Vec3, b: &Vec3, tol: f64) {
        assert!(a.dot(b).abs() > 1.0 - tol, "axis {a:?} differs from {b:?}");
    }

    #[test]
    fn anisotropic_gaussian_recovers_axes_and_variances() {
        let mut rng = ChaCha8Rng::seed_from_u64(7);
        let rot = random_rotation(&mut rng);
        let sigma = [3.0, 1.0, 0.2];
        let centre = Vec3::new(1000.0, -2000.0, 50.0);
        let n = 200_000;
        let pts: Vec<Vec3> = (0..n)
            .map(|_| {
                let z = Vec3::from_fn(|i, _| {
                    let s: f64 = StandardNormal.sample(&mut rng);
                    sigma[i] * s
                });
                centre + rot * z
            })
            .collect();
        let pca = Pca::of(&pts).unwrap();
        assert_frame(&pca);
        // Standard errors: centroid σ/√n ≈ 0.007, relative variance √(2/n) ≈ 0.003.
        assert_relative_eq!((pca.centroid - centre).norm(), 0.0, epsilon = 0.03);
        for (k, s) in sigma.iter().enumerate() {
            assert_relative_eq!(pca.variances[k], s * s, max_relative = 0.015);
            assert_same_axis(&pca.axes[k], &rot.column(k).into(), 1e-3);
        }
    }

    #[test]
    fn rotated_box_has_closed_form_variances() {
        // A regular grid filling a box: m_k equally spaced samples h_k apart along side k have
        // variance h_k²(m_k² − 1)/12 exactly, and the grid's cross-covariances vanish.
        let mut rng = ChaCha8Rng::seed_from_u64(11);
        let rot = random_rotation(&mut rng);
        let m = [41usize, 21, 5];
        let h = [0.1, 0.07, 0.05];
        let mut pts = Vec::new();
        for i in 0..m[0] {
            for j in 0..m[1] {
                for k in 0..m[2] {
                    let local = Vec3::new(i as f64 * h[0], j as f64 * h[1], k as f64 * h[2]);
                    pts.push(rot * local + Vec3::new(5.0, 6.0, 7.0));
                }
            }
        }
        let pca = Pca::of(&pts).unwrap();
        assert_frame(&pca);
        for k in 0..3 {
            let expected = h[k] * h[k] * ((m[k] * m[k]) as f64 - 1.0) / 12.0;
            assert_relative_eq!(pca.variances[k], expected, max_relative = 1e-10);
            assert_same_axis(&pca.axes[k], &rot.column(k).into(), 1e-12);
        }
        let local_centre = Vec3::new(2.0, 0.7, 0.1);
        let centre = rot * local_centre + Vec3::new(5.0, 6.0, 7.0);
        assert_relative_eq!((pca.centroid - centre).norm(), 0.0, epsilon = 1e-12);
    }

    #[test]
    fn sign_convention_makes_largest_component_positive() {
        let mut rng = ChaCha8Rng::seed_from_u64(3);
        let pts: Vec<Vec3> = (0..500)
            .map(|_| {
                Vec3::new(
                    -2.0 * rng.random::<f64>(),
                    rng.random::<f64>(),
                    0.1 * rng.random::<f64>(),
                )
            })
            .collect();
        let pca = Pca::of(&pts).unwrap();
        for a in &pca.axes[..2] {
            let k = a.iamax();
            assert!(a[k] > 0.0, "{a:?}");
        }
        // Mirroring the cloud through the origin leaves the axes unchanged.
        let mirrored: Vec<Vec3> = pts.iter().map(|p| -p).collect();
        let pm = Pca::of(&mirrored).unwrap();
        for k in 0..3 {
            assert_eq!(pm.axes[k], pca.axes[k]);
        }
    }

    #[test]
    fn rejects_too_few_and_non_finite_points() {
        let two = [Vec3::zeros(), Vec3::x()];
        assert!(matches!(Pca::of(&two), Err(GeomError::Degenerate { .. })));
        let bad = [
            Vec3::zeros(),
            Vec3::x(),
            Vec3::new(0.0, f64::NAN, 0.0),
            Vec3::y(),
        ];
        match Pca::of(&bad) {
            Err(GeomError::NonFinite { index, value, .. }) => {
                assert_eq!(index, 2);
                assert!(value.is_nan());
            }
            other => panic!("expected NonFinite, got {other:?}"),
        }
    }
}
