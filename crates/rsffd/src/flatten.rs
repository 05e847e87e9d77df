//! Flattening a timber: straightening its directrix, as in the paper's Exp. 2 [RS-FFD, Sect. 5.5].
//!
//! The straight directrix lies on the line through the centroid `c̄` of the discrete points
//! along the unit tangent `e` at the middle of the parameter domain (the central discrete point
//! when `n_d` is odd), with zero twist:
//!
//! ```text
//! c̄ = (1/n_d) Σ_j d(β_j),     e = d'(β_mid)/‖d'(β_mid)‖
//! Projection (the paper):  q_i = c̄ + ((p_i − c̄)·e) e               (shortens a bent timber)
//! KeepLength (default):    q_i = c̄ + (λ_i − μ) e,
//!     λ = argmin Σ_j (Σ_i N_i(β_j) λ_i − σ_j)²,  λ_0 = 0,  λ_{n−1} = ξ̃,   σ_j = arc length to c_j
//! ```
//!
//! `KeepLength` lays the discrete points out along the line at (a least-squares fit of) their
//! arc-length positions, so the straight directrix is exactly as long as the bent one (its ends are
//! `λ_0` and `λ_{n−1}`), a bent timber keeps its fibre length and the local spacing (the uniform
//! elasticity of Eq. 15) changes little; `μ` (the mean of `λ(β_j)`) keeps the centroid.

use ffdkit_geom::Vec3;
use ffdkit_spline::{Vector, fit_curve};

use crate::deform::{DeformedModel, Params};
use crate::error::RsffdError;
use crate::ruled::RuledSurface;

/// How the control points are placed on the straight line.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum FlattenMode {
    /// Keep the directrix length (arc-length placement; the default).
    #[default]
    KeepLength,
    /// The paper's plain projection of the control points onto the line.
    Projection,
}

/// The flat state of a timber and its length change.
#[derive(Debug, Clone, PartialEq)]
pub struct FlattenResult {
    /// Straight control points, zero twist.
    pub params: Params,
    /// Rest directrix length `ξ̃` [Eq. 14], input units.
    pub length_before: f64,
    /// Straight directrix length `ξ` [Eq. 14], input units.
    pub length_after: f64,
}

impl FlattenResult {
    /// Relative length change `ξ/ξ̃ − 1`.
    pub fn length_change(&self) -> f64 {
        self.length_after / self.length_before - 1.0
    }
}

/// Straightens the directrix of `ruled` (module documentation for the two modes).
///
/// ```
/// use ffdkit_geom::Vec3;
/// use ffdkit_rsffd::fit::FitSettings;
/// use ffdkit_rsffd::flatten::{FlattenMode, flatten};
/// use ffdkit_rsffd::ruled::RuledSurface;
/// // A 4 m plank bent into an arc of sagitta 0.2 m, 0.3 m wide.
/// let (r, half) = (10.1_f64, 2.0_f64);
/// let mut points = Vec::new();
/// for i in 0..=200 {
///     let a = (i as f64 / 100.0 - 1.0) * (half / r);
///     for j in 0..7 {
///         points.push(Vec3::new(r * a.sin(), 0.05 * j as f64 - 0.15, r * a.cos() - r));
///     }
/// }
/// let ruled = RuledSurface::fit(&points, &FitSettings::default())?;
/// let flat = flatten(&ruled, FlattenMode::KeepLength)?;
/// // Straight: every control point on the line through the first and the last.
/// let q = &flat.params.control_points;
/// let d = (q[q.len() - 1] - q[0]).normalize();
/// assert!(q.iter().all(|p| (p - q[0]).cross(&d).norm() < 1e-9));
/// // And as long as the bent directrix.
/// assert!(flat.length_change().abs() < 1e-3, "{}", flat.length_change());
/// # Ok::<(), ffdkit_rsffd::RsffdError>(())
/// ```
///
/// # Errors
/// [`RsffdError::Spline`] if the arc-length fit fails, [`RsffdError::DegenerateFrame`] if the
/// flat state has an undefined frame (the generator along the line).
pub fn flatten(ruled: &RuledSurface, mode: FlattenMode) -> Result<FlattenResult, RsffdError> {
    let curve = ruled.directrix();
    let n_d = ruled.discrete_points();
    let params: Vec<f64> = (0..n_d).map(|j| ruled.discrete_param(j)).collect();
    let discrete: Vec<Vec3> = params.iter().map(|&b| curve.eval(b)).collect();
    let centroid = discrete.iter().sum::<Vec3>() / n_d as f64;
    let (a, b) = curve.domain();
    let e = curve.derivative(0.5 * (a + b), 1).normalize();
    let control_points = match mode {
        FlattenMode::Projection => curve
            .control_points()
            .iter()
            .map(|p| centroid + e * (p - centroid).dot(&e))
            .collect(),
        FlattenMode::KeepLength => {
            let mut sigma = Vec::with_capacity(n_d);
            let mut acc = 0.0;
            for (j, c) in discrete.iter().enumerate() {
                if j > 0 {
                    acc += (c - discrete[j - 1]).norm();
                }
                sigma.push(Vector::<1>::new(acc));
            }
            let ends = (Vector::<1>::new(0.0), Vector::<1>::new(acc));
            let lambda = fit_curve(&sigma, &params, curve.knots().clone(), Some(ends))?;
            let mu = params.iter().map(|&b| lambda.eval(b).x).sum::<f64>() / n_d as f64;
            lambda
                .control_points()
                .iter()
                .map(|l| centroid + e * (l.x - mu))
                .collect()
        }
    };
    let params = Params {
        twist: vec![0.0; curve.control_points().len()],
        control_points,
    };
    let length_after = DeformedModel::new(ruled, &params)?.length();
    Ok(FlattenResult {
        params,
        length_before: ruled.length(),
        length_after,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::ruled::RuledOptions;
    use approx::assert_relative_eq;
    use ffdkit_spline::Curve3;

    /// A 12 m plank bent by 0.6 m in z and 0.3 m in y, width along y.
    fn bent() -> RuledSurface {
        let c = Curve3::clamped(
            3,
            vec![
                Vec3::new(-6.0, 0.0, 0.0),
                Vec3::new(-2.0, 0.4, 0.8),
                Vec3::new(2.0, -0.1, 0.8),
                Vec3::new(6.0, 0.0, 0.0),
            ],
        )
        .unwrap();
        RuledSurface::new(c, Vec3::y(), 100, RuledOptions::default()).unwrap()
    }

    /// Largest distance of the flat directrix's discrete points from the flattening line.
    fn off_line(r: &RuledSurface, f: &FlattenResult) -> f64 {
        let (a, b) = r.directrix().domain();
        let e = r.directrix().derivative(0.5 * (a + b), 1).normalize();
        let c = r.directrix().sample(100).iter().sum::<Vec3>() / 100.0;
        let flat = Curve3::clamped(3, f.params.control_points.clone()).unwrap();
        flat.sample(100)
            .iter()
            .map(|p| ((p - c) - e * (p - c).dot(&e)).norm())
            .fold(0.0, f64::max)
    }

    #[test]
    fn keep_length_is_straight_and_keeps_length_and_centroid() {
        let r = bent();
        let f = flatten(&r, FlattenMode::KeepLength).unwrap();
        assert!(off_line(&r, &f) < 1e-9 * r.length());
        assert_relative_eq!(f.length_after, r.length(), max_relative = 1e-6);
        assert_eq!(f.params.twist, vec![0.0; 4]);
        let flat = Curve3::clamped(3, f.params.control_points.clone()).unwrap();
        let c0 = r.directrix().sample(100).iter().sum::<Vec3>() / 100.0;
        let c1 = flat.sample(100).iter().sum::<Vec3>() / 100.0;
        assert!((c0 - c1).norm() <= 1e-12);
    }

    #[test]
    fn projection_shortens_a_bent_timber() {
        let r = bent();
        let f = flatten(&r, FlattenMode::Projection).unwrap();
        assert!(off_line(&r, &f) < 1e-9 * r.length());
        // The projected length is the chord-like extent along e, shorter than the arc.
        assert!(f.length_change() < -1e-3, "{}", f.length_change());
        let direct: f64 = f
            .params
            .control_points
            .first()
            .zip(f.params.control_points.last())
            .map(|(a, b)| (b - a).norm())
            .unwrap();
        assert_relative_eq!(f.length_after, direct, max_relative = 1e-12);
    }

    /// Angle the carried generator turns when the middle control points of the flat state move
    /// `d` sideways (along the width), with roll damping `rho`.
    fn sideways_turn(rho: f64, d: f64) -> f64 {
        let c = Curve3::clamped(
            3,
            vec![
                Vec3::new(-6.0, 0.0, 0.0),
                Vec3::new(-2.0, 0.0, 0.8),
                Vec3::new(2.0, 0.0, 0.8),
                Vec3::new(6.0, 0.0, 0.0),
            ],
        )
        .unwrap();
        let options = RuledOptions {
            roll_damping: rho,
            ..RuledOptions::default()
        };
        let r = RuledSurface::new(c, Vec3::y(), 100, options).unwrap();
        let mut p = flatten(&r, FlattenMode::KeepLength).unwrap().params;
        let g0 = DeformedModel::new(&r, &p).unwrap().generator();
        p.control_points[1].y += d;
        p.control_points[2].y += d;
        DeformedModel::new(&r, &p)
            .unwrap()
            .generator()
            .dot(&g0)
            .clamp(-1.0, 1.0)
            .acos()
    }

    #[test]
    fn the_roll_near_the_flat_state_is_as_sensitive_as_documented() {
        // See `carry`: default damping, 1 mm sideways turns the generator by ≈ 0.39 rad.
        assert!((sideways_turn(crate::carry::ROLL_DAMPING, 1e-3) - 0.39).abs() < 0.01);
        assert!(sideways_turn(1e-2, 1e-3) < 0.03);
    }

    #[test]
    fn a_straight_timber_is_left_as_it_is() {
        let c = Curve3::clamped(
            3,
            (0..4)
                .map(|i| Vec3::new(2.0 * i as f64, 1.0, 0.5))
                .collect(),
        )
        .unwrap();
        let r = RuledSurface::new(c, Vec3::y(), 100, RuledOptions::default()).unwrap();
        for mode in [FlattenMode::KeepLength, FlattenMode::Projection] {
            let f = flatten(&r, mode).unwrap();
            for (q, p) in f
                .params
                .control_points
                .iter()
                .zip(r.directrix().control_points())
            {
                assert!((q - p).norm() <= 1e-9);
            }
        }
    }
}
