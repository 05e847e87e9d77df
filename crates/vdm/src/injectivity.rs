//! A proof that a bicubic B-spline planar map does not fold over on given knot cells: its
//! Jacobian determinant is positive there.
//!
//! On one knot cell the map is a bicubic polynomial patch; in Bézier form with control points
//! `P_ij` (`i, j = 0..3`), `S_u` is a Bézier patch with control vectors `a_ij = P_{i+1,j} − P_ij`
//! and `S_v` one with `b_ij = P_{i,j+1} − P_ij` (times 3). Both are convex combinations of their
//! 12 vectors, so by bilinearity of the determinant
//!
//! ```text
//! det(S_u, S_v) = Σ_k Σ_l α_k β_l det(a_k, b_l) > 0   if every det(a_k, b_l) > 0.
//! ```
//!
//! When the test fails the patch is split at its midpoints (de Casteljau) and the four quarters
//! tried, down to [`MAX_DEPTH`] levels: the control vectors converge to the derivatives, so a map
//! with a positive Jacobian is shown so unless it comes very close to zero.

use ffdkit_spline::{Surface, Vector};
use nalgebra::Matrix4;

/// Levels of midpoint subdivision tried per knot cell before giving up (`4^MAX_DEPTH` pieces).
pub const MAX_DEPTH: usize = 5;

/// Control points of a bicubic Bézier patch, `p[i][j]`, `i` along `u`.
type Patch = [[Vector<2>; 4]; 4];

/// Whether `det ∂S/∂(u, v) > 0` is shown on every knot cell `(span_u, span_v)` in `cells` of the
/// cubic surface `s` (sufficient, not necessary: `false` means "not shown").
pub fn jacobian_positive(s: &Surface<2>, cells: &[(usize, usize)]) -> bool {
    let (ku, kv) = (s.knots_u().knots(), s.knots_v().knots());
    // Bernstein values at t = 0, ⅓, ⅔, 1, inverted: polynomial values → Bézier coefficients.
    let t = [0.0, 1.0 / 3.0, 2.0 / 3.0, 1.0];
    let bern = |t: f64, j: usize| {
        let c = [1.0, 3.0, 3.0, 1.0][j];
        c * t.powi(j as i32) * (1.0 - t).powi(3 - j as i32)
    };
    let m = Matrix4::from_fn(|i, j| bern(t[i], j))
        .try_inverse()
        .expect("Bernstein collocation matrix is invertible");
    cells.iter().all(|&(su, sv)| {
        let (u0, u1, v0, v1) = (ku[su], ku[su + 1], kv[sv], kv[sv + 1]);
        let values = |c: usize| {
            Matrix4::from_fn(|i, j| s.eval(u0 + t[i] * (u1 - u0), v0 + t[j] * (v1 - v0))[c])
        };
        let (x, y) = (m * values(0) * m.transpose(), m * values(1) * m.transpose());
        let patch: Patch = std::array::from_fn(|i| {
            std::array::from_fn(|j| Vector::<2>::new(x[(i, j)], y[(i, j)]))
        });
        patch_positive(&patch, MAX_DEPTH)
    })
}

/// The hull test on `p`, splitting into quarters up to `depth` more times.
fn patch_positive(p: &Patch, depth: usize) -> bool {
    let det = |a: Vector<2>, b: Vector<2>| a.x * b.y - a.y * b.x;
    let a: Vec<Vector<2>> = (0..3)
        .flat_map(|i| (0..4).map(move |j| p[i + 1][j] - p[i][j]))
        .collect();
    let b: Vec<Vector<2>> = (0..4)
        .flat_map(|i| (0..3).map(move |j| p[i][j + 1] - p[i][j]))
        .collect();
    // A margin of rounding size: the Bézier points come from a 4 × 4 solve.
    let ok = |a: &Vector<2>, b: &Vector<2>| det(*a, *b) > 1e-12 * a.norm() * b.norm();
    if a.iter().all(|a| b.iter().all(|b| ok(a, b))) {
        return true;
    }
    // At a corner the determinant is exactly det(a, b) of the corner's vectors: a fold there
    // cannot be split away.
    if depth == 0 || det(a[0], b[0]) <= 0.0 {
        return false;
    }
    let (lo, hi) = split_u(p);
    [lo, hi].iter().all(|h| {
        let (l, r) = split_v(h);
        patch_positive(&l, depth - 1) && patch_positive(&r, depth - 1)
    })
}

/// De Casteljau at ½ of the cubic `c`: the control points of its two halves.
fn halve(c: [Vector<2>; 4]) -> ([Vector<2>; 4], [Vector<2>; 4]) {
    let m = |a: Vector<2>, b: Vector<2>| 0.5 * (a + b);
    let (p01, p12, p23) = (m(c[0], c[1]), m(c[1], c[2]), m(c[2], c[3]));
    let (p012, p123) = (m(p01, p12), m(p12, p23));
    let mid = m(p012, p123);
    ([c[0], p01, p012, mid], [mid, p123, p23, c[3]])
}

fn split_u(p: &Patch) -> (Patch, Patch) {
    let (mut lo, mut hi) = (*p, *p);
    for j in 0..4 {
        let (l, h) = halve([p[0][j], p[1][j], p[2][j], p[3][j]]);
        for i in 0..4 {
            (lo[i][j], hi[i][j]) = (l[i], h[i]);
        }
    }
    (lo, hi)
}

fn split_v(p: &Patch) -> (Patch, Patch) {
    let (mut lo, mut hi) = (*p, *p);
    for i in 0..4 {
        (lo[i], hi[i]) = halve(p[i]);
    }
    (lo, hi)
}

#[cfg(test)]
mod tests {
    use super::*;
    use ffdkit_spline::KnotVector;

    fn all_cells(s: &Surface<2>) -> Vec<(usize, usize)> {
        let spans = |k: &KnotVector| (k.degree()..k.num_basis()).collect::<Vec<_>>();
        let (su, sv) = (spans(s.knots_u()), spans(s.knots_v()));
        su.iter()
            .flat_map(|&i| sv.iter().map(move |&j| (i, j)))
            .collect()
    }

    /// The 8 × 8 identity surface with its control points moved by `f`.
    fn warped(f: impl Fn(Vector<2>) -> Vector<2>) -> Surface<2> {
        let k = KnotVector::clamped(3, 8).unwrap();
        let id = Surface::<2>::identity(k.clone(), k.clone());
        let ctrl = id.control_points().iter().map(|&p| f(p)).collect();
        Surface::new(k.clone(), k, ctrl).unwrap()
    }

    #[test]
    fn agrees_with_dense_sampling() {
        // A swirl of growing strength: while the densely sampled Jacobian stays clearly positive
        // the proof succeeds; once the sample finds det ≤ 0 it fails.
        let c = Vector::<2>::new(0.5, 0.5);
        let mut proven_any = false;
        let mut refused_any = false;
        for k in 0..12 {
            let strength = 0.6 * k as f64;
            let s = warped(|p| {
                let d = p - c;
                let a = strength * (-8.0 * d.norm_squared()).exp();
                c + nalgebra::Rotation2::new(a) * d
            });
            let sampled = s.min_jacobian_det(301).0;
            let proven = jacobian_positive(&s, &all_cells(&s));
            if proven {
                assert!(
                    sampled > 0.0,
                    "strength {strength}: proven, but sampled {sampled}"
                );
                proven_any = true;
            }
            if sampled <= 0.0 {
                assert!(!proven);
                refused_any = true;
            }
        }
        assert!(proven_any && refused_any);
        // The identity map: det 1 everywhere, shown without subdivision.
        let id = warped(|p| p);
        assert!(jacobian_positive(&id, &all_cells(&id)));
    }

    #[test]
    fn a_mirror_is_never_shown_fold_free() {
        let s = warped(|p| Vector::<2>::new(1.0 - p.x, p.y));
        assert!(!jacobian_positive(&s, &all_cells(&s)));
    }
}
