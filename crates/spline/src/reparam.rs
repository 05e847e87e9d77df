//! Curve fitting with iterative foot-point re-parametrisation.
//!
//! Start from chord-length parameters, fit by least squares, replace each parameter by the
//! parameter of the data point's closest curve point (its foot point), refit, and repeat while the
//! RMS error keeps falling. Each round can only lower the error: projection lowers every residual
//! for the current curve, and the refit is optimal for the new parameters. This is the directrix
//! fit of [RS-FFD, Eq. 4], with the closest-point pairing taken from data to curve.

use crate::Vector;
use crate::curve::Curve;
use crate::error::SplineError;
use crate::fit::{chord_length_params, fit_curve};
use crate::knots::KnotVector;

/// Options of [`fit_reparametrised`].
#[derive(Debug, Clone, PartialEq)]
pub struct FitOptions<const D: usize> {
    /// Degree of the clamped curve.
    pub degree: usize,
    /// Number of control points (open-uniform knots on `[0, 1]`).
    pub n_ctrl: usize,
    /// Fixed first and last control points (= curve end points), or `None` to fit them too.
    pub ends: Option<(Vector<D>, Vector<D>)>,
    /// Maximum number of fits (the chord-length fit counts as the first).
    pub max_iterations: usize,
    /// Stop when a round lowers the RMS error by less than `tolerance · rms` (relative).
    pub tolerance: f64,
}

impl<const D: usize> FitOptions<D> {
    /// Free ends, at most 50 fits, relative tolerance `1e-6`.
    pub fn new(degree: usize, n_ctrl: usize) -> Self {
        Self {
            degree,
            n_ctrl,
            ends: None,
            max_iterations: 50,
            tolerance: 1e-6,
        }
    }
}

/// Result of [`fit_reparametrised`].
#[derive(Debug, Clone, PartialEq)]
pub struct FitResult<const D: usize> {
    /// The best curve found.
    pub curve: Curve<D>,
    /// Its parameter for each data point.
    pub params: Vec<f64>,
    /// RMS error `sqrt(Σ_j ‖C(t_j) − x_j‖² / m)` at those parameters.
    pub rms: f64,
    /// Number of fits performed (≥ 1).
    pub iterations: usize,
    /// RMS error after each accepted fit, non-increasing; `rms_history[0]` is the chord-length fit.
    pub rms_history: Vec<f64>,
}

/// `sqrt(Σ_j ‖C(t_j) − x_j‖² / m)`.
fn rms_error<const D: usize>(curve: &Curve<D>, points: &[Vector<D>], params: &[f64]) -> f64 {
    let sum: f64 = points
        .iter()
        .zip(params)
        .map(|(p, &t)| (curve.eval(t) - p).norm_squared())
        .sum();
    (sum / points.len() as f64).sqrt()
}

/// Fits a clamped curve to `points` (ordered along the curve): chord-length start, then
/// fit → project (foot points) → refit until the error stops falling (see module docs).
///
/// Errors as [`fit_curve`] for the first fit; a later refit whose system turns singular ends the
/// iteration with the best curve so far.
///
/// ```
/// use ffdkit_spline::{fit_reparametrised, FitOptions, Vector};
/// // Samples of the parabola (x, x²) bunched towards x = 0: chord length is a poor start.
/// let pts: Vec<Vector<2>> =
///     (0..40).map(|j| (j as f64 / 39.0).powi(3)).map(|x| Vector::<2>::new(x, x * x)).collect();
/// let fit = fit_reparametrised(&pts, &FitOptions::new(2, 3)).unwrap();
/// assert!(fit.rms < 0.1 * fit.rms_history[0]);
/// ```
pub fn fit_reparametrised<const D: usize>(
    points: &[Vector<D>],
    options: &FitOptions<D>,
) -> Result<FitResult<D>, SplineError> {
    let knots = KnotVector::clamped(options.degree, options.n_ctrl)?;
    let mut params = chord_length_params(points);
    let mut curve = fit_curve(points, &params, knots.clone(), options.ends)?;
    let mut rms = rms_error(&curve, points, &params);
    let mut history = vec![rms];
    let mut iterations = 1;
    while iterations < options.max_iterations && rms > 0.0 {
        let next_params: Vec<f64> = points.iter().map(|p| curve.project(p).t).collect();
        iterations += 1;
        let Ok(next) = fit_curve(points, &next_params, knots.clone(), options.ends) else {
            break;
        };
        let next_rms = rms_error(&next, points, &next_params);
        if next_rms >= rms {
            break;
        }
        let gain = rms - next_rms;
        (curve, params, rms) = (next, next_params, next_rms);
        history.push(rms);
        if gain <= options.tolerance * history[history.len() - 2] {
            break;
        }
    }
    Ok(FitResult {
        curve,
        params,
        rms,
        iterations,
        rms_history: history,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::fit::fit_curve;

    /// Points sampled from a known cubic at strongly non-uniform parameters: chord-length
    /// parameters are wrong, foot-point iteration should drive the error far down.
    fn data() -> (Curve<3>, Vec<Vector<3>>) {
        let ctrl = vec![
            Vector::<3>::new(0.0, 0.0, 0.0),
            Vector::<3>::new(1.0, 3.0, 0.0),
            Vector::<3>::new(3.0, -2.0, 1.0),
            Vector::<3>::new(5.0, 2.0, 1.0),
            Vector::<3>::new(6.0, 0.0, 0.0),
        ];
        let c = Curve::clamped(3, ctrl).unwrap();
        let pts = (0..60).map(|j| c.eval((j as f64 / 59.0).powi(2))).collect();
        (c, pts)
    }

    #[test]
    fn reparametrised_fit_never_increases_error_and_beats_chord_length() {
        let (c, pts) = data();
        let chord = fit_curve(
            &pts,
            &chord_length_params(&pts),
            KnotVector::clamped(3, 5).unwrap(),
            None,
        )
        .unwrap();
        let chord_rms = rms_error(&chord, &pts, &chord_length_params(&pts));
        let r = fit_reparametrised(&pts, &FitOptions::new(3, 5)).unwrap();
        assert_eq!(r.rms_history[0], chord_rms);
        assert!(r.rms_history.windows(2).all(|w| w[1] <= w[0]));
        assert!(r.iterations > 1);
        assert!(
            r.rms < 0.1 * chord_rms,
            "rms {} vs chord {}",
            r.rms,
            chord_rms
        );
        // The true curve is representable: over the parameter range the data cover, the fit
        // stays within a few RMS of it (beyond that range free ends may overshoot).
        let (t0, t1) = (r.params[0], r.params[59]);
        let worst = (0..=100)
            .map(|k| {
                c.project(&r.curve.eval(t0 + (t1 - t0) * k as f64 / 100.0))
                    .distance
            })
            .fold(0.0, f64::max);
        assert!(worst < 10.0 * r.rms, "worst {worst}, rms {}", r.rms);
    }

    #[test]
    fn reparametrised_fit_keeps_fixed_ends() {
        let (c, pts) = data();
        let a = c.eval(0.0) + Vector::<3>::new(0.0, 0.1, 0.0);
        let b = c.eval(1.0);
        let mut o = FitOptions::new(3, 6);
        o.ends = Some((a, b));
        let r = fit_reparametrised(&pts, &o).unwrap();
        assert_eq!(r.curve.eval(0.0), a);
        assert_eq!(r.curve.eval(1.0), b);
        assert!(r.rms <= r.rms_history[0]);
    }

    #[test]
    fn bad_options_are_typed_errors() {
        let (_, pts) = data();
        assert!(matches!(
            fit_reparametrised(&pts, &FitOptions::new(0, 5)),
            Err(SplineError::DegreeZero)
        ));
        assert!(matches!(
            fit_reparametrised(&pts[..3], &FitOptions::new(3, 5)),
            Err(SplineError::TooFewPoints { .. })
        ));
        let mut nan = pts.clone();
        nan[7].z = f64::NAN;
        assert!(matches!(
            fit_reparametrised(&nan, &FitOptions::new(3, 5)),
            Err(SplineError::NonFinite {
                what: "point",
                index: 7
            })
        ));
    }
}
