//! Least-squares curve fitting to points with given parameters (open, optionally with fixed end
//! control points, and closed/periodic).
//!
//! ```text
//! P̄ = argmin_P Σ_j ‖C(t_j) − x_j‖²,   C(t) = Σ_i N_{i,p}(t) P_i      (cf. [RS-FFD, Eq. 2, 4])
//! ```
//!
//! solved through the SVD of the `m × n` collocation matrix `A[j][i] = N_{i,p}(t_j)` with a
//! rank check (Schoenberg–Whitney: every basis function needs data under its support).

use nalgebra::DMatrix;

use crate::Vector;
use crate::curve::Curve;
use crate::error::{SplineError, check_finite};
use crate::knots::KnotVector;
use crate::tolerance::{COINCIDENT_RELATIVE, RANK_RELATIVE};

/// Cumulative polyline lengths `L_j` (with `L_0 = 0`) and the total length; when `closed`, the
/// total includes the closing segment from the last point back to the first.
fn cumulative_lengths<const D: usize>(points: &[Vector<D>], closed: bool) -> (Vec<f64>, f64) {
    let mut acc = Vec::with_capacity(points.len());
    let mut total = 0.0;
    for (j, p) in points.iter().enumerate() {
        if j > 0 {
            total += (p - points[j - 1]).norm();
        }
        acc.push(total);
    }
    if closed && let (Some(first), Some(last)) = (points.first(), points.last()) {
        total += (first - last).norm();
    }
    (acc, total)
}

/// Chord-length parameters of an open polyline: `t_j = L_j / L`, so `t_0 = 0` and `t_{m−1} = 1`,
/// with `L_j` the length of the polyline up to point `j`. A polyline of zero length gets uniform
/// parameters `j / (m − 1)` (a single point gets `[0]`).
pub fn chord_length_params<const D: usize>(points: &[Vector<D>]) -> Vec<f64> {
    let (acc, total) = cumulative_lengths(points, false);
    let m = points.len();
    if total > 0.0 {
        acc.iter().map(|l| l / total).collect()
    } else {
        (0..m)
            .map(|j| {
                if m > 1 {
                    j as f64 / (m - 1) as f64
                } else {
                    0.0
                }
            })
            .collect()
    }
}

/// Closed chord-length parameters of a closed polyline (first point not repeated):
/// `t_j = L_j / L` with `L` including the closing segment, so `t_0 = 0` and all `t_j < 1`.
/// A polyline of zero length gets uniform parameters `j / m`.
pub fn closed_chord_length_params<const D: usize>(points: &[Vector<D>]) -> Vec<f64> {
    let (acc, total) = cumulative_lengths(points, true);
    let m = points.len();
    if total > 0.0 {
        acc.iter().map(|l| l / total).collect()
    } else {
        (0..m).map(|j| j as f64 / m as f64).collect()
    }
}

/// Errors unless the (finite) `points` are enough spread-out points for `unknowns` control points.
fn check_data<const D: usize>(points: &[Vector<D>], unknowns: usize) -> Result<(), SplineError> {
    if points.len() < unknowns {
        return Err(SplineError::TooFewPoints {
            points: points.len(),
            needed: unknowns,
        });
    }
    let scale = points.iter().map(|p| p.norm()).fold(0.0, f64::max);
    let spread = points
        .iter()
        .map(|p| (p - points[0]).norm())
        .fold(0.0, f64::max);
    if unknowns > 0 && spread <= COINCIDENT_RELATIVE * (1.0 + scale) {
        return Err(SplineError::CoincidentPoints {
            count: points.len(),
        });
    }
    Ok(())
}

/// Number of singular values above `relative ·` the largest.
pub(crate) fn numerical_rank(
    svd: &nalgebra::SVD<f64, nalgebra::Dyn, nalgebra::Dyn>,
    relative: f64,
) -> usize {
    let top = svd.singular_values.max();
    svd.singular_values
        .iter()
        .filter(|&&s| s > relative * top)
        .count()
}

/// Minimises `Σ_j ‖Σ_{(i,w) ∈ rows[j]} w·X_i − rhs_j‖²` over `n` unknown points `X` (SVD, rank-checked).
fn least_squares<const D: usize>(
    rows: &[Vec<(usize, f64)>],
    n: usize,
    rhs: &[Vector<D>],
) -> Result<Vec<Vector<D>>, SplineError> {
    let m = rows.len();
    let mut a = DMatrix::<f64>::zeros(m, n);
    for (j, row) in rows.iter().enumerate() {
        for &(i, w) in row {
            a[(j, i)] += w;
        }
    }
    let b = DMatrix::<f64>::from_fn(m, D, |j, d| rhs[j][d]);
    let svd = a.svd(true, true);
    if numerical_rank(&svd, RANK_RELATIVE) < n {
        return Err(SplineError::SingularSystem {
            what: "curve fit",
            remedy: "some control point has no data under its basis function (Schoenberg–Whitney); \
                     use fewer control points or spread the parameters",
        });
    }
    let x = svd
        .solve(&b, 0.0)
        .map_err(|_| SplineError::SingularSystem {
            what: "curve fit",
            remedy: "the least-squares system could not be solved; use fewer control points",
        })?;
    Ok((0..n)
        .map(|i| Vector::<D>::from_fn(|d, _| x[(i, d)]))
        .collect())
}

/// Least-squares fit of an open curve on `knots` to `points` at parameters `params`.
///
/// With `ends = Some((a, b))` the first and last control points are fixed to `a` and `b` (for a
/// clamped knot vector these are the curve's end points) and only the interior ones are fitted.
/// Needs at least as many points as unknown control points, not all coincident.
///
/// ```
/// use ffdkit_spline::{fit_curve, chord_length_params, KnotVector, Vector};
/// let pts: Vec<Vector<2>> = (0..10).map(|i| Vector::<2>::new(i as f64, 2.0 * i as f64)).collect();
/// let c = fit_curve(&pts, &chord_length_params(&pts), KnotVector::clamped(3, 4).unwrap(), None).unwrap();
/// assert!((c.eval(0.5) - Vector::<2>::new(4.5, 9.0)).norm() < 1e-12);
/// ```
pub fn fit_curve<const D: usize>(
    points: &[Vector<D>],
    params: &[f64],
    knots: KnotVector,
    ends: Option<(Vector<D>, Vector<D>)>,
) -> Result<Curve<D>, SplineError> {
    if params.len() != points.len() {
        return Err(SplineError::LengthMismatch {
            what: "fit_curve parameters (one per point)",
            expected: points.len(),
            got: params.len(),
        });
    }
    check_finite("point", points)?;
    if let Some(index) = params.iter().position(|t| !t.is_finite()) {
        return Err(SplineError::NonFinite {
            what: "parameter",
            index,
        });
    }
    if let Some((a, b)) = ends {
        check_finite("fixed end point", &[a, b])?;
    }
    let n = knots.num_basis();
    let fixed = if ends.is_some() { 2 } else { 0 };
    let unknowns = n - fixed;
    check_data(points, unknowns)?;
    let template = Curve::new(knots, vec![Vector::<D>::zeros(); n])?;
    let mut rows = Vec::with_capacity(points.len());
    let mut rhs = Vec::with_capacity(points.len());
    for (p, &t) in points.iter().zip(params) {
        let mut row = template.basis_weights(t);
        let mut r = *p;
        if let Some((a, b)) = ends {
            row.retain(|&(i, w)| match i {
                0 => {
                    r -= a * w;
                    false
                }
                i if i == n - 1 => {
                    r -= b * w;
                    false
                }
                _ => true,
            });
            row.iter_mut().for_each(|e| e.0 -= 1);
        }
        rows.push(row);
        rhs.push(r);
    }
    let inner = if unknowns > 0 {
        least_squares(&rows, unknowns, &rhs)?
    } else {
        Vec::new()
    };
    let ctrl = match ends {
        Some((a, b)) => std::iter::once(a)
            .chain(inner)
            .chain(std::iter::once(b))
            .collect(),
        None => inner,
    };
    let mut curve = template;
    curve.set_control_points(ctrl)?;
    Ok(curve)
}

/// Least-squares fit of a closed (periodic, uniform) curve with `n_ctrl` control points to an
/// ordered closed polyline (first point not repeated at the end), at the
/// [`closed_chord_length_params`] `t_j = L_j / L` (`L` including the closing segment).
///
/// ```
/// use ffdkit_spline::{fit_periodic, Vector};
/// let square = [(0.0, 0.0), (1.0, 0.0), (1.0, 1.0), (0.0, 1.0)];
/// let pts: Vec<Vector<2>> = square.iter().map(|&(x, y)| Vector::<2>::new(x, y)).collect();
/// let c = fit_periodic(&pts, 3, 4).unwrap();
/// // Four points, four control points: the cubic interpolates the corners.
/// assert!((c.eval(0.25) - pts[1]).norm() < 1e-14);
/// assert!(c.is_periodic() && (c.eval(0.0) - c.eval(1.0)).norm() < 1e-15);
/// ```
pub fn fit_periodic<const D: usize>(
    closed_polyline: &[Vector<D>],
    degree: usize,
    n_ctrl: usize,
) -> Result<Curve<D>, SplineError> {
    let mut curve = Curve::periodic(degree, vec![Vector::<D>::zeros(); n_ctrl])?;
    check_finite("point", closed_polyline)?;
    check_data(closed_polyline, n_ctrl)?;
    let rows: Vec<_> = closed_chord_length_params(closed_polyline)
        .into_iter()
        .map(|t| curve.basis_weights(t))
        .collect();
    let ctrl = least_squares(&rows, n_ctrl, closed_polyline)?;
    curve.set_control_points(ctrl)?;
    Ok(curve)
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;
    use rand::{RngExt, SeedableRng};
    use rand_chacha::ChaCha8Rng;

    fn v3(x: f64, y: f64, z: f64) -> Vector<3> {
        Vector::<3>::new(x, y, z)
    }

    fn reference() -> Curve<3> {
        let k = KnotVector::new(
            3,
            vec![0.0, 0.0, 0.0, 0.0, 0.2, 0.5, 0.55, 1.0, 1.0, 1.0, 1.0],
        )
        .unwrap();
        let ctrl = vec![
            v3(0.0, 0.0, 0.0),
            v3(1.0, 2.0, 0.0),
            v3(2.0, -1.0, 1.0),
            v3(3.0, 0.5, 2.0),
            v3(4.0, 3.0, 0.0),
            v3(5.0, 1.0, -1.0),
            v3(6.0, 0.0, 0.0),
        ];
        Curve::new(k, ctrl).unwrap()
    }

    fn assert_ctrl_eq<const D: usize>(a: &[Vector<D>], b: &[Vector<D>], eps: f64) {
        assert_eq!(a.len(), b.len());
        for (x, y) in a.iter().zip(b) {
            assert_relative_eq!(x.as_slice(), y.as_slice(), epsilon = eps);
        }
    }

    #[test]
    fn fit_recovers_the_curve_it_sampled() {
        let c = reference();
        let mut rng = ChaCha8Rng::seed_from_u64(7);
        let mut ts: Vec<f64> = (0..40).map(|_| rng.random::<f64>()).collect();
        ts.extend([0.0, 1.0, 0.21, 0.52, 0.53]);
        let pts: Vec<_> = ts.iter().map(|&t| c.eval(t)).collect();
        let fit = fit_curve(&pts, &ts, c.knots().clone(), None).unwrap();
        assert_ctrl_eq(fit.control_points(), c.control_points(), 1e-11);
        let ends = Some((c.control_points()[0], c.control_points()[6]));
        let fit = fit_curve(&pts, &ts, c.knots().clone(), ends).unwrap();
        assert_ctrl_eq(fit.control_points(), c.control_points(), 1e-11);
    }

    #[test]
    fn fixed_ends_are_honoured_on_noisy_data() {
        let mut rng = ChaCha8Rng::seed_from_u64(11);
        let pts: Vec<_> = (0..50)
            .map(|j| {
                let x = j as f64 / 49.0;
                v3(x, (6.0 * x).sin(), 0.0)
                    + v3(0.0, rng.random::<f64>() - 0.5, rng.random::<f64>() - 0.5) * 0.1
            })
            .collect();
        let (a, b) = (v3(-0.1, 0.3, 0.0), v3(1.2, -0.4, 0.5));
        let params = chord_length_params(&pts);
        let c = fit_curve(
            &pts,
            &params,
            KnotVector::clamped(3, 8).unwrap(),
            Some((a, b)),
        )
        .unwrap();
        assert_eq!(c.eval(0.0), a);
        assert_eq!(c.eval(1.0), b);
    }

    #[test]
    fn chord_length_params_are_normalised_lengths() {
        let pts = [
            v3(0.0, 0.0, 0.0),
            v3(3.0, 4.0, 0.0),
            v3(3.0, 4.0, 5.0),
            v3(3.0, 4.0, 10.0),
        ];
        let t = chord_length_params(&pts);
        assert_eq!(t, vec![0.0, 1.0 / 3.0, 2.0 / 3.0, 1.0]);
        assert_eq!(
            chord_length_params(&[v3(1.0, 1.0, 1.0); 3]),
            vec![0.0, 0.5, 1.0]
        );
    }

    /// A periodic cubic with 12 control points fitted to a 200-point polyline on the unit circle
    /// stays within the cubic spline interpolation bound `5/384 · h⁴ · max|f⁗|` of the circle
    /// (`h = 2π/12`, `f = cos, sin`).
    #[test]
    fn periodic_fit_of_a_circle_polyline_is_close_to_the_circle() {
        let circle: Vec<_> = (0..200)
            .map(|j| {
                let a = j as f64 * std::f64::consts::TAU / 200.0;
                Vector::<2>::new(a.cos(), a.sin())
            })
            .collect();
        let c = fit_periodic(&circle, 3, 12).unwrap();
        assert!(c.is_periodic());
        let bound = 5.0 / 384.0 * (std::f64::consts::TAU / 12.0).powi(4);
        for q in c.sample(1000) {
            assert!((q.norm() - 1.0).abs() < bound, "radius {}", q.norm());
        }
    }

    #[test]
    fn degenerate_fits_are_typed_errors() {
        let k = KnotVector::clamped(3, 6).unwrap();
        let pts: Vec<_> = (0..5).map(|i| v3(i as f64, 0.0, 0.0)).collect();
        let t = chord_length_params(&pts);
        assert!(matches!(
            fit_curve(&pts, &t, k.clone(), None),
            Err(SplineError::TooFewPoints {
                points: 5,
                needed: 6
            })
        ));
        let same = vec![v3(1.0, 2.0, 3.0); 20];
        assert!(matches!(
            fit_curve(&same, &chord_length_params(&same), k.clone(), None),
            Err(SplineError::CoincidentPoints { count: 20 })
        ));
        assert!(matches!(
            fit_curve(&pts, &t[..4], k.clone(), None),
            Err(SplineError::LengthMismatch {
                expected: 5,
                got: 4,
                ..
            })
        ));
        let mut nan = pts.clone();
        nan[3].x = f64::NAN;
        assert!(matches!(
            fit_curve(&nan, &t, k.clone(), None),
            Err(SplineError::NonFinite { index: 3, .. })
        ));
        // All parameters in the first span: the last basis functions see no data.
        let many: Vec<_> = (0..30).map(|i| v3(i as f64, (i * i) as f64, 0.0)).collect();
        let squeezed: Vec<f64> = (0..30).map(|i| 0.1 * i as f64 / 29.0).collect();
        assert!(matches!(
            fit_curve(&many, &squeezed, k, None),
            Err(SplineError::SingularSystem { .. })
        ));
        assert!(matches!(
            fit_periodic(&same, 3, 6),
            Err(SplineError::CoincidentPoints { .. })
        ));
        assert!(matches!(
            fit_periodic(&pts[..4], 3, 6),
            Err(SplineError::TooFewPoints { .. })
        ));
    }
}
