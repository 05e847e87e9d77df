//! The 3-2-1 Euler angles of the relative rotation between adjacent frames [RS-FFD, Eq. 16], and
//! their gradient with respect to the rotation matrix (for the bending Jacobian).
//!
//! ```text
//! m = R_3(θ3) R_2(θ2) R_1(θ1),   R_k(θ) = turn by θ about the k-th coordinate axis
//! θ1 = atan2(m21, m22) ∈ (−π, π]     θ2 = −asin(m20) ∈ [−π/2, π/2]     θ3 = atan2(m10, m00) ∈ (−π, π]
//! ```

use nalgebra::Matrix3;

/// The 3-2-1 Euler angles `[θ1, θ2, θ3]` of a rotation `m = R_3(θ3) R_2(θ2) R_1(θ1)`, where
/// `R_k(θ)` turns by `θ` about the `k`-th coordinate axis [RS-FFD, Eq. 16] (formulas in the
/// module documentation).
pub fn euler_321(m: &Matrix3<f64>) -> [f64; 3] {
    [
        m[(2, 1)].atan2(m[(2, 2)]),
        -m[(2, 0)].clamp(-1.0, 1.0).asin(),
        m[(1, 0)].atan2(m[(0, 0)]),
    ]
}

/// The rotation `R_3(θ3) R_2(θ2) R_1(θ1)` of the angles `[θ1, θ2, θ3]` (inverse of [`euler_321`]
/// for `θ2 ∈ (−π/2, π/2)`).
pub fn rotation_321(theta: [f64; 3]) -> Matrix3<f64> {
    let (s1, c1) = theta[0].sin_cos();
    let (s2, c2) = theta[1].sin_cos();
    let (s3, c3) = theta[2].sin_cos();
    let r1 = Matrix3::new(1.0, 0.0, 0.0, 0.0, c1, -s1, 0.0, s1, c1);
    let r2 = Matrix3::new(c2, 0.0, s2, 0.0, 1.0, 0.0, -s2, 0.0, c2);
    let r3 = Matrix3::new(c3, -s3, 0.0, s3, c3, 0.0, 0.0, 0.0, 1.0);
    r3 * r2 * r1
}

/// `x` wrapped to `(−π, π]`.
pub(crate) fn wrap_angle(x: f64) -> f64 {
    let tau = std::f64::consts::TAU;
    let w = x - tau * (x / tau).round();
    if w <= -std::f64::consts::PI {
        w + tau
    } else {
        w
    }
}

/// The directional derivative `dθ_l = Σ_ab ∂θ_l/∂m_ab · dm_ab` of angle `l` (0-based) of
/// [`euler_321`] at `m` along `dm`; 0 for `θ2` at gimbal lock (`|m20| = 1`).
pub(crate) fn euler_derivative(m: &Matrix3<f64>, dm: &Matrix3<f64>, l: usize) -> f64 {
    match l {
        0 => {
            let q = m[(2, 1)].powi(2) + m[(2, 2)].powi(2);
            (m[(2, 2)] * dm[(2, 1)] - m[(2, 1)] * dm[(2, 2)]) / q
        }
        1 => {
            let c = 1.0 - m[(2, 0)].powi(2);
            if c > 0.0 { -dm[(2, 0)] / c.sqrt() } else { 0.0 }
        }
        _ => {
            let q = m[(0, 0)].powi(2) + m[(1, 0)].powi(2);
            (m[(0, 0)] * dm[(1, 0)] - m[(1, 0)] * dm[(0, 0)]) / q
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_derivative_matches_central_differences() {
        let m = rotation_321([0.3, -0.4, 1.2]);
        let dm = Matrix3::new(0.1, -0.3, 0.2, 0.5, 0.05, -0.2, 0.3, 0.4, -0.1);
        let h = 1e-6;
        for l in 0..3 {
            let fd = (euler_321(&(m + dm * h))[l] - euler_321(&(m - dm * h))[l]) / (2.0 * h);
            let an = euler_derivative(&m, &dm, l);
            assert!((fd - an).abs() <= 1e-8, "angle {l}: {an} vs {fd}");
            assert!(an.abs() > 0.05, "angle {l} must move");
        }
    }
}
