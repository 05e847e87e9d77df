//! The rotation that carries the generator when the control points move (docs/design.md,
//! "Rigid-motion equivariance").
//!
//! With rest control points `p_i` and current ones `q_i` (centroids `p̄`, `q̄`), the Kabsch
//! rotation maximises `tr(Rᵀ H)` for the cross-covariance
//!
//! ```text
//! H = Σ_i (q_i − q̄)(p_i − p̄)ᵀ,      R_Kabsch = polar(H)   (the rotation factor of H)
//! ```
//!
//! so a rigid motion `q_i = Q p_i + t` gives `R = Q`. But when the points are (nearly) collinear —
//! a straight timber, or the flattened target of Exp. 2 — `H` has (nearly) rank one and the roll
//! about the line is undetermined: a millimetre off the line would roll the whole timber. Any
//! exactly equivariant rule has this singularity, so we damp it with a fixed-point iteration that
//! starts at the identity:
//!
//! ```text
//! R_0 = I,   R_{k+1} = polar(H + μ R_k),   μ = ρ ‖H‖_F,   k < ROLL_ITERATIONS
//! ```
//!
//! A rigid motion is a fixed point (`polar(Q S + μ Q) = Q`), and the error in the roll about the
//! polygon's long axis shrinks by `r = 2μ / (σ_2 + σ_3 + 2μ)` per step (`σ_k` the singular values
//! of `H`), so `r^ROLL_ITERATIONS` of it remains. A 12 m plank bent by 0.6 m has `r ≈ 0.024`:
//! rigid motions are exact to ~1e-13. A straighter one, bent by 6 cm (`r ≈ 0.71`), follows 93 %
//! of a rigid roll about its chord (tested) and leaves the rest to the twist angles. A straight
//! polygon gets the rotation nearest the identity — the smallest swing, no roll. (Figures for the
//! default `ρ =` [`ROLL_DAMPING`].)
//!
//! Near a straight polygon the roll stays sensitive: from a flattened 12 m plank (rest bent by
//! 0.6 m across its face), moving the middle control points 1 mm sideways turns the generator by
//! 0.39 rad, 1 cm by 1.5 rad — the Kabsch rotation aligns the rest bend with the new one. A larger
//! `ρ` (e.g. 1e-2) trades rigid-roll exactness for smoothness there.

use ffdkit_geom::Vec3;
use nalgebra::Matrix3;

/// Default damping weight `ρ = μ / ‖H‖_F` of the roll about (nearly) collinear control polygons.
pub const ROLL_DAMPING: f64 = 1e-4;

/// Fixed number of damped polar steps (a fixed count keeps the rotation a smooth function of the
/// control points, which finite-difference Jacobians rely on).
pub const ROLL_ITERATIONS: usize = 8;

/// The rotation carrying the rest control points `rest` onto `current` (same length, ≥ 2), damped
/// with weight `damping = ρ ≥ 0` about collinear configurations as described in the module
/// documentation (`ρ = 0` is plain Kabsch). Returns a proper rotation matrix (`RᵀR = I`,
/// `det R = 1`).
///
/// ```
/// use ffdkit_geom::Vec3;
/// use ffdkit_rsffd::carry::{ROLL_DAMPING, carry_rotation};
/// use nalgebra::Rotation3;
/// let rest = [Vec3::zeros(), Vec3::new(1.0, 0.2, 0.0), Vec3::new(2.0, 0.2, 0.1), Vec3::new(3.0, 0.0, 0.0)];
/// let q = Rotation3::from_euler_angles(0.4, -0.2, 1.0);
/// let moved: Vec<Vec3> = rest.iter().map(|p| q * p + Vec3::new(5.0, 0.0, 1.0)).collect();
/// assert!((carry_rotation(&rest, &moved, ROLL_DAMPING) - q.matrix()).norm() < 1e-12);
/// ```
pub fn carry_rotation(rest: &[Vec3], current: &[Vec3], damping: f64) -> Matrix3<f64> {
    carry(rest, current, damping, false).0
}

/// [`carry_rotation`] and its exact derivatives `∂R/∂q_{i,k}` with respect to each coordinate
/// `k` of each current point `q_i` (column `3 i + k`), carried through every damped step:
///
/// ```text
/// ∂H/∂q_{i,k} = e_k (p_i − p̄)ᵀ,   ∂μ = ρ ⟨H, ∂H⟩ / ‖H‖_F,   ∂M_k = ∂H + μ ∂R_k + ∂μ R_k
/// R = polar(M),  S = Rᵀ M (symmetric):  ∂R = R [ω]×,  ω = (tr(S) I − S)⁻¹ vee(Rᵀ ∂M − ∂Mᵀ R)
/// ```
///
/// (the last from `Rᵀ ∂M − ∂Mᵀ R = [ω]× S + S [ω]× = [(tr(S) I − S) ω]×`).
pub fn carry_rotation_derivative(
    rest: &[Vec3],
    current: &[Vec3],
    damping: f64,
) -> (Matrix3<f64>, Vec<Matrix3<f64>>) {
    carry(rest, current, damping, true)
}

/// The damped iteration of the module documentation; with `derivative`, also `∂R/∂q_{i,k}`
/// (column `3 i + k`), else an empty list.
fn carry(
    rest: &[Vec3],
    current: &[Vec3],
    damping: f64,
    derivative: bool,
) -> (Matrix3<f64>, Vec<Matrix3<f64>>) {
    debug_assert_eq!(rest.len(), current.len());
    let n = rest.len() as f64;
    let p_bar = rest.iter().sum::<Vec3>() / n;
    let q_bar = current.iter().sum::<Vec3>() / n;
    let h = rest
        .iter()
        .zip(current)
        .map(|(p, q)| (q - q_bar) * (p - p_bar).transpose())
        .sum::<Matrix3<f64>>();
    let columns = if derivative { 3 * rest.len() } else { 0 };
    let mut r = Matrix3::identity();
    let mut dr = vec![Matrix3::zeros(); columns];
    let h_norm = h.norm();
    if h_norm == 0.0 {
        return (r, dr);
    }
    // ∂H/∂q_{i,k} = e_k (p_i − p̄)ᵀ (the centroid's share sums to zero).
    let dh: Vec<Matrix3<f64>> = (0..columns)
        .map(|c| {
            let mut m = Matrix3::zeros();
            m.set_row(c % 3, &(rest[c / 3] - p_bar).transpose());
            m
        })
        .collect();
    let mu = damping * h_norm;
    if mu == 0.0 {
        r = polar_rotation(&h);
        polar_derivative(&r, &h, &dh, &mut dr);
        return (r, dr);
    }
    let dmu: Vec<f64> = dh.iter().map(|d| damping * h.dot(d) / h_norm).collect();
    let mut dm = vec![Matrix3::zeros(); columns];
    for _ in 0..ROLL_ITERATIONS {
        let m = h + r * mu;
        for (c, d) in dm.iter_mut().enumerate() {
            *d = dh[c] + dr[c] * mu + r * dmu[c];
        }
        r = polar_rotation(&m);
        polar_derivative(&r, &m, &dm, &mut dr);
    }
    (r, dr)
}

/// The derivatives `∂R` of `R = polar(m)` along each of `dm` (formula at
/// [`carry_rotation_derivative`]), written to `dr`.
fn polar_derivative(
    r: &Matrix3<f64>,
    m: &Matrix3<f64>,
    dm: &[Matrix3<f64>],
    dr: &mut [Matrix3<f64>],
) {
    if dm.is_empty() {
        return;
    }
    let s = r.tr_mul(m);
    let Some(k) = (Matrix3::identity() * s.trace() - s).try_inverse() else {
        // Two vanishing singular values: the rotation is undetermined (no finite derivative).
        dr.iter_mut().for_each(|d| *d = Matrix3::zeros());
        return;
    };
    for (d, dmc) in dr.iter_mut().zip(dm) {
        let a = r.tr_mul(dmc) - dmc.tr_mul(r);
        let omega = k * Vec3::new(a[(2, 1)], a[(0, 2)], a[(1, 0)]);
        *d = r * omega.cross_matrix();
    }
}

/// The rotation factor of `m` (the proper rotation maximising `tr(Rᵀ m)`), by SVD with the
/// determinant sign fixed on the smallest singular value.
fn polar_rotation(m: &Matrix3<f64>) -> Matrix3<f64> {
    let svd = m.svd(true, true);
    let (u, v_t) = (svd.u.expect("requested U"), svd.v_t.expect("requested Vᵀ"));
    let mut u = u;
    if (u * v_t).determinant() < 0.0 {
        // nalgebra sorts singular values in decreasing order: flip the last column.
        let i = (0..3)
            .min_by(|&a, &b| svd.singular_values[a].total_cmp(&svd.singular_values[b]))
            .expect("three singular values");
        u.column_mut(i).neg_mut();
    }
    u * v_t
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;
    use nalgebra::{Rotation3, Unit};
    use proptest::prelude::*;

    fn bent_plank() -> Vec<Vec3> {
        // Control points of a 12 m cubic bent by 0.6 m (sagitta): 0.8 m = 4/3 · 0.6 at the middle two.
        vec![
            Vec3::new(-6.0, 0.0, 0.0),
            Vec3::new(-2.0, 0.8, 0.0),
            Vec3::new(2.0, 0.8, 0.0),
            Vec3::new(6.0, 0.0, 0.0),
        ]
    }

    fn is_rotation(r: &Matrix3<f64>) {
        assert!((r.transpose() * r - Matrix3::identity()).norm() <= 1e-13);
        assert_relative_eq!(r.determinant(), 1.0, epsilon = 1e-13);
    }

    #[test]
    fn identity_for_unmoved_points() {
        let p = bent_plank();
        assert!((carry_rotation(&p, &p, ROLL_DAMPING) - Matrix3::identity()).norm() <= 1e-14);
    }

    #[test]
    fn flattened_target_gets_the_smallest_swing() {
        // Rest bent in the xy plane, target on the x axis: the rotation is about z only (no roll).
        let p = bent_plank();
        let q: Vec<Vec3> = p.iter().map(|p| Vec3::new(p.x, 0.0, 0.0)).collect();
        let r = carry_rotation(&p, &q, ROLL_DAMPING);
        is_rotation(&r);
        assert!((r * Vec3::z() - Vec3::z()).norm() <= 1e-12);
    }

    #[test]
    fn nearly_straight_polygons_do_not_roll() {
        // A straight rod with 1e-6 m noise bent by 1 cm: undamped Kabsch would roll it by O(1).
        let p: Vec<Vec3> = (0..4)
            .map(|i| Vec3::new(4.0 * i as f64, 0.0, 1e-6 * (i % 2) as f64))
            .collect();
        let q: Vec<Vec3> = p
            .iter()
            .enumerate()
            .map(|(i, p)| p + Vec3::new(0.0, if i == 1 || i == 2 { 0.01 } else { 0.0 }, 0.0))
            .collect();
        let r = carry_rotation(&p, &q, ROLL_DAMPING);
        let roll = (r * Vec3::z()).dot(&Vec3::y()).abs();
        assert!(roll < 1e-3, "roll {roll}");
    }

    /// Roll angle about x that `carry_rotation` recovers for a rigid roll `psi` of `p` about x.
    fn recovered_roll(p: &[Vec3], psi: f64) -> f64 {
        let q = Rotation3::from_axis_angle(&Vec3::x_axis(), psi);
        let moved: Vec<Vec3> = p.iter().map(|x| q * x).collect();
        let r = carry_rotation(p, &moved, ROLL_DAMPING);
        (r * Vec3::y()).z.atan2((r * Vec3::y()).y)
    }

    #[test]
    fn rigid_rolls_are_followed_as_far_as_the_bend_determines_them() {
        let sagitta = |s: f64| -> Vec<Vec3> {
            bent_plank()
                .iter()
                .map(|p| Vec3::new(p.x, p.y * s / 0.6, 0.0))
                .collect()
        };
        // Bent by 0.6 m: r ≈ 0.024, r⁸ ≈ 1e-13.
        assert!((recovered_roll(&sagitta(0.6), 0.5) - 0.5).abs() < 1e-12);
        // Bent by 6 cm: r ≈ 0.71, r⁸ ≈ 7 % of the roll is left to the twist angles.
        let left = 1.0 - recovered_roll(&sagitta(0.06), 0.5) / 0.5;
        assert!(left > 0.05 && left < 0.08, "{left}");
        // Straight: no roll at all.
        assert!(recovered_roll(&sagitta(0.0), 0.5).abs() < 1e-12);
    }

    #[test]
    fn the_derivative_matches_central_differences() {
        // A bent polygon moved non-rigidly, damped (the run's setting) and plain Kabsch.
        let p = bent_plank();
        let q: Vec<Vec3> = p
            .iter()
            .enumerate()
            .map(|(i, x)| {
                let t = i as f64;
                Rotation3::from_euler_angles(0.3, -0.2, 0.5) * x
                    + Vec3::new(0.1 * t, -0.05 * t * t, 0.2 * (t - 1.5).abs())
            })
            .collect();
        for damping in [ROLL_DAMPING, 1e-2, 0.0] {
            let (r, dr) = carry_rotation_derivative(&p, &q, damping);
            assert!((r - carry_rotation(&p, &q, damping)).norm() == 0.0);
            assert_eq!(dr.len(), 12);
            let h = 1e-6;
            let mut largest: f64 = 0.0;
            for (c, d) in dr.iter().enumerate() {
                let (mut qp, mut qm) = (q.clone(), q.clone());
                qp[c / 3][c % 3] += h;
                qm[c / 3][c % 3] -= h;
                let fd = (carry_rotation(&p, &qp, damping) - carry_rotation(&p, &qm, damping))
                    / (2.0 * h);
                assert!(
                    (fd - d).norm() <= 1e-7,
                    "damping {damping} column {c}: {}",
                    (fd - d).norm()
                );
                largest = largest.max(d.norm());
            }
            assert!(
                largest > 0.05,
                "the rotation must depend on the points ({largest})"
            );
        }
    }

    proptest! {
        #![proptest_config(ProptestConfig {
            rng_seed: proptest::test_runner::RngSeed::Fixed(20261216),
            failure_persistence: None,
            ..ProptestConfig::default()
        })]

        #[test]
        fn rigid_motions_are_recovered(
            ax in -1.0f64..1.0, ay in -1.0f64..1.0, az in -1.0f64..1.0, angle in -3.1f64..3.1,
            t in prop::array::uniform3(-10.0f64..10.0),
            bend in 0.3f64..2.0, lift in -0.5f64..0.5,
        ) {
            prop_assume!(ax * ax + ay * ay + az * az > 1e-2);
            let axis = Unit::new_normalize(Vec3::new(ax, ay, az));
            let q = Rotation3::from_axis_angle(&axis, angle);
            let mut p = bent_plank();
            p[1].y = bend;
            p[2].z = lift;
            let moved: Vec<Vec3> = p.iter().map(|x| q * x + Vec3::from(t)).collect();
            let r = carry_rotation(&p, &moved, ROLL_DAMPING);
            is_rotation(&r);
            prop_assert!((r - q.matrix()).norm() < 1e-11, "{}", (r - q.matrix()).norm());
        }
    }
}
