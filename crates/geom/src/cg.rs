//! Jacobi-preconditioned conjugate gradients for a symmetric positive (semi-)definite operator
//! given as a function, the sparse solves of the view-dependent maps (Tutte embeddings) and of
//! the assembly's seam slides.
//!
//! nalgebra has no iterative sparse solver and these systems are graph Laplacians applied
//! matrix-free, hence the few lines here. From `x₀ = 0` with the identity preconditioner on a
//! consistent singular system (`b` in the range of `A`) the iterates stay in that range, so they
//! converge to the least-norm solution.

/// Solves `A x = b` by conjugate gradients preconditioned with `diag` (`A`'s diagonal, or ones),
/// from the `x` given, until the residual is below `10⁻¹²` of `‖b‖` or after `max_iterations`.
///
/// ```
/// use ffdkit_geom::cg::conjugate_gradients;
///
/// // The path Laplacian 1 — 2 — 3 with x₃ = 0 pinned: 2x₁ − x₂ = 1, −x₁ + 2x₂ = 0.
/// let apply = |x: &[f64], out: &mut [f64]| {
///     out[0] = 2.0 * x[0] - x[1];
///     out[1] = -x[0] + 2.0 * x[1];
/// };
/// let mut x = vec![0.0; 2];
/// conjugate_gradients(&apply, &[1.0, 0.0], &[2.0, 2.0], &mut x, 10);
/// assert!((x[0] - 2.0 / 3.0).abs() < 1e-12 && (x[1] - 1.0 / 3.0).abs() < 1e-12);
/// ```
pub fn conjugate_gradients(
    apply: &impl Fn(&[f64], &mut [f64]),
    b: &[f64],
    diag: &[f64],
    x: &mut [f64],
    max_iterations: usize,
) {
    let n = b.len();
    let dot = |a: &[f64], b: &[f64]| a.iter().zip(b).map(|(a, b)| a * b).sum::<f64>();
    let mut ax = vec![0.0; n];
    apply(x, &mut ax);
    let mut r: Vec<f64> = b.iter().zip(&ax).map(|(b, a)| b - a).collect();
    let mut z: Vec<f64> = r.iter().zip(diag).map(|(r, d)| r / d).collect();
    let mut p = z.clone();
    let mut rz = dot(&r, &z);
    let stop = 1e-24 * dot(b, b).max(1e-300);
    for _ in 0..max_iterations {
        if dot(&r, &r) <= stop {
            break;
        }
        apply(&p, &mut ax);
        let alpha = rz / dot(&p, &ax);
        for k in 0..n {
            x[k] += alpha * p[k];
            r[k] -= alpha * ax[k];
        }
        z = r.iter().zip(diag).map(|(r, d)| r / d).collect();
        let rz_new = dot(&r, &z);
        let beta = rz_new / rz;
        rz = rz_new;
        for k in 0..n {
            p[k] = z[k] + beta * p[k];
        }
    }
}
