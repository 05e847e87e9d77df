//! Fold-free planar triangle maps with a fixed boundary: the Tutte embedding and foldover-free
//! untangling.
//!
//! **Tutte.** Every free vertex at the mean of its neighbours (uniform weights),
//! `Σ_{j∼i} (x_j − x_i) = 0`, a symmetric positive definite system in the free vertices solved by
//! Jacobi-preconditioned conjugate gradients. By Tutte's theorem the map is injective when the
//! fixed boundary is a convex polygon.
//!
//! **Untangling** (Garanzha, Kaporin, Kudryavtseva, Protais, Ray, Sokolov, "Foldover-free maps in
//! 50 lines of code", ACM TOG 40(4), 2021). With `J_t` the Jacobian of triangle `t` against its
//! reference shape, `D = det J_t`, the regularised
//!
//! ```text
//! χ(D, ε) = (D + √(ε² + D²)) / 2,
//! F_ε = Σ_t A_t · [ tr(J_tᵀ J_t) + λ (D² + 1) ] / χ(D, ε)
//! ```
//!
//! is finite for every configuration and, as `ε → 0`, infinite on folded triangles. It is
//! minimised over the free vertices by L-BFGS for a decreasing sequence of `ε` (the paper's
//! continuation: `σ = max(1 − F/F_prev, 1/10)`, `μ = (1 − σ) χ(D_min, ε)`,
//! `ε ← 2√(μ(μ − D_min))` while `D_min < μ`), until every triangle has positive area and the
//! energy stops decreasing.
//!
//! No crate offers these on a plain triangle list (the untangling energy is specific), hence the
//! few lines here; the conjugate gradients are `ffdkit_geom::cg`'s.

use ffdkit_geom::Vec2;
use ffdkit_geom::cg::conjugate_gradients;
use nalgebra::{Matrix2, Matrix3x2};

/// Conjugate-gradient iterations at most, per coordinate.
const CG_ITERATIONS: usize = 4000;
/// L-BFGS iterations per `ε` step.
const LBFGS_ITERATIONS: usize = 300;
/// `ε` steps at most, by default.
pub const OUTER_STEPS: usize = 60;
/// Weight λ of the area term against the shape term.
const LAMBDA: f64 = 1.0;
/// L-BFGS memory.
const MEMORY: usize = 8;

/// Twice the signed area of the triangle `(a, b, c)`.
pub fn cross(a: Vec2, b: Vec2, c: Vec2) -> f64 {
    (b - a).perp(&(c - a))
}

/// Smallest twice-signed area over `triangles` at `points` (`+∞` without triangles).
pub fn min_cross(points: &[Vec2], triangles: &[[u32; 3]]) -> f64 {
    triangles
        .iter()
        .map(|t| {
            let [a, b, c] = t.map(|i| points[i as usize]);
            cross(a, b, c)
        })
        .fold(f64::INFINITY, f64::min)
}

/// Moves the vertices not `fixed` to the uniform-weight Tutte embedding (module documentation).
pub fn tutte(points: &mut [Vec2], triangles: &[[u32; 3]], fixed: &[bool]) {
    let n = points.len();
    let mut nbrs: Vec<Vec<u32>> = vec![Vec::new(); n];
    for t in triangles {
        for k in 0..3 {
            let (a, b) = (t[k], t[(k + 1) % 3]);
            nbrs[a as usize].push(b);
            nbrs[b as usize].push(a);
        }
    }
    for l in &mut nbrs {
        l.sort_unstable();
        l.dedup();
    }
    // A x = b on the free vertices: (A x)_i = deg_i x_i − Σ_{free j∼i} x_j, b_i = Σ_{fixed j∼i} x_j.
    let free: Vec<usize> = (0..n).filter(|&i| !fixed[i]).collect();
    let mut slot = vec![usize::MAX; n];
    for (k, &i) in free.iter().enumerate() {
        slot[i] = k;
    }
    let apply = |x: &[f64], out: &mut [f64]| {
        for (k, &i) in free.iter().enumerate() {
            let s: f64 = nbrs[i]
                .iter()
                .filter(|&&j| slot[j as usize] != usize::MAX)
                .map(|&j| x[slot[j as usize]])
                .sum();
            out[k] = nbrs[i].len() as f64 * x[k] - s;
        }
    };
    for c in [0, 1] {
        let b: Vec<f64> = free
            .iter()
            .map(|&i| {
                nbrs[i]
                    .iter()
                    .filter(|&&j| fixed[j as usize])
                    .map(|&j| points[j as usize][c])
                    .sum()
            })
            .collect();
        let diag: Vec<f64> = free.iter().map(|&i| nbrs[i].len() as f64).collect();
        let mut x: Vec<f64> = free.iter().map(|&i| points[i][c]).collect();
        conjugate_gradients(&apply, &b, &diag, &mut x, CG_ITERATIONS);
        for (k, &i) in free.iter().enumerate() {
            points[i][c] = x[k];
        }
    }
}

/// `χ(D, ε)` and `∂χ/∂D`, written so that neither cancels for `D ≪ 0`.
fn chi(d: f64, eps: f64) -> (f64, f64) {
    let s = (eps * eps + d * d).sqrt();
    let chi = if d > 0.0 {
        0.5 * (d + s)
    } else {
        0.5 * eps * eps / (s - d)
    };
    (chi, 0.5 + 0.5 * d / s)
}

/// The untangling problem: triangles, their reference shape gradients and weights, and which
/// vertices are free.
struct Problem<'a> {
    triangles: &'a [[u32; 3]],
    /// Rows: gradients of the three barycentric coordinates in the reference triangle.
    grads: Vec<Matrix3x2<f64>>,
    /// Reference areas (normalised to mean 1).
    weights: Vec<f64>,
    fixed: &'a [bool],
}

impl Problem<'_> {
    /// `J_t` at `x` (flattened `[x0, y0, x1, y1, …]`).
    fn jacobian(&self, t: usize, x: &[f64]) -> Matrix2<f64> {
        let tri = self.triangles[t];
        let g = &self.grads[t];
        let mut j = Matrix2::zeros();
        for k in 0..3 {
            let v = tri[k] as usize;
            for r in 0..2 {
                j[(r, 0)] += x[2 * v + r] * g[(k, 0)];
                j[(r, 1)] += x[2 * v + r] * g[(k, 1)];
            }
        }
        j
    }

    /// `F_ε(x)`, its gradient (zero on fixed vertices) and `min_t det J_t`.
    fn eval(&self, x: &[f64], eps: f64, grad: &mut [f64]) -> (f64, f64) {
        grad.iter_mut().for_each(|g| *g = 0.0);
        let mut energy = 0.0;
        let mut min_det = f64::INFINITY;
        for t in 0..self.triangles.len() {
            let j = self.jacobian(t, x);
            let d = j.determinant();
            min_det = min_det.min(d);
            let (c, dc) = chi(d, eps);
            let tr = j.norm_squared();
            let num = tr + LAMBDA * (d * d + 1.0);
            let w = self.weights[t];
            energy += w * num / c;
            // ∂/∂J: 2J/χ + (2λD/χ − num χ'/χ²) cof J.
            let cof = Matrix2::new(j[(1, 1)], -j[(1, 0)], -j[(0, 1)], j[(0, 0)]);
            let de = (2.0 / c) * j + (2.0 * LAMBDA * d / c - num * dc / (c * c)) * cof;
            let g = &self.grads[t];
            for k in 0..3 {
                let v = self.triangles[t][k] as usize;
                if self.fixed[v] {
                    continue;
                }
                for r in 0..2 {
                    grad[2 * v + r] += w * (de[(r, 0)] * g[(k, 0)] + de[(r, 1)] * g[(k, 1)]);
                }
            }
        }
        (energy, min_det)
    }
}

/// What [`untangle`] did.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Untangled {
    /// Smallest `det J_t` at the end (positive: every triangle is positively oriented).
    pub min_det: f64,
    /// `ε` steps taken.
    pub steps: usize,
}

/// Moves the vertices not `fixed` so that every triangle has positive area, minimising the
/// foldover-free energy against the `reference` shapes (module documentation; each reference
/// triangle counter-clockwise with positive area), in at most `max_steps` `ε` steps.
pub fn untangle(
    points: &mut [Vec2],
    triangles: &[[u32; 3]],
    reference: &[[Vec2; 3]],
    fixed: &[bool],
    max_steps: usize,
) -> Untangled {
    // The energy prefers det J = 1: scale the references to the current total area.
    let ref_area: f64 = reference.iter().map(|r| cross(r[0], r[1], r[2])).sum();
    let cur_area: f64 = triangles
        .iter()
        .map(|t| {
            let [a, b, c] = t.map(|i| points[i as usize]);
            cross(a, b, c)
        })
        .sum();
    let scale = (cur_area.abs() / ref_area).sqrt();
    let mean = ref_area / reference.len().max(1) as f64;
    let (grads, weights) = reference
        .iter()
        .map(|r| {
            let [a, b, c] = r.map(|p| p * scale);
            // Barycentric gradients: ∇λ_k = perp(opposite edge) / (2A), rotated inward.
            let two_a = cross(a, b, c);
            let g = |p: Vec2, q: Vec2| {
                let e = q - p;
                Vec2::new(-e.y, e.x) / two_a
            };
            let (g0, g1, g2) = (g(b, c), g(c, a), g(a, b));
            (
                Matrix3x2::new(g0.x, g0.y, g1.x, g1.y, g2.x, g2.y),
                cross(r[0], r[1], r[2]) / mean,
            )
        })
        .unzip();
    let problem = Problem {
        triangles,
        grads,
        weights,
        fixed,
    };
    let mut x: Vec<f64> = points.iter().flat_map(|p| [p.x, p.y]).collect();
    let mut grad = vec![0.0; x.len()];
    let (_, mut min_det) = problem.eval(&x, 1.0, &mut grad);
    let mut eps = (1e-12 + 0.04 * min_det.min(0.0).powi(2)).sqrt();
    let mut prev = f64::INFINITY;
    let mut steps = 0;
    while steps < max_steps {
        steps += 1;
        let energy = lbfgs(&problem, &mut x, eps);
        min_det = problem.eval(&x, eps, &mut grad).1;
        let sigma = if prev.is_finite() {
            (1.0 - energy / prev).max(0.1)
        } else {
            0.1
        };
        let mu = (1.0 - sigma) * chi(min_det, eps).0;
        let converged = min_det > 0.0 && prev.is_finite() && (prev - energy).abs() < 1e-5 * prev;
        if converged {
            break;
        }
        eps = if min_det < mu {
            2.0 * (mu * (mu - min_det)).sqrt()
        } else {
            1e-10
        };
        prev = energy;
    }
    for (i, p) in points.iter_mut().enumerate() {
        *p = Vec2::new(x[2 * i], x[2 * i + 1]);
    }
    Untangled { min_det, steps }
}

/// Minimises `F_ε` from `x` by L-BFGS with Armijo backtracking; returns the final energy.
fn lbfgs(problem: &Problem<'_>, x: &mut [f64], eps: f64) -> f64 {
    let n = x.len();
    let dot = |a: &[f64], b: &[f64]| a.iter().zip(b).map(|(a, b)| a * b).sum::<f64>();
    let mut g = vec![0.0; n];
    let mut f = problem.eval(x, eps, &mut g).0;
    let mut memory: Vec<(Vec<f64>, Vec<f64>, f64)> = Vec::new();
    let mut trial = vec![0.0; n];
    let mut g_new = vec![0.0; n];
    let gnorm0 = dot(&g, &g).sqrt();
    for _ in 0..LBFGS_ITERATIONS {
        // Two-loop recursion: d = −H g.
        let mut q = g.clone();
        let mut alphas = Vec::with_capacity(memory.len());
        for (s, y, rho) in memory.iter().rev() {
            let a = rho * dot(s, &q);
            q.iter_mut().zip(y).for_each(|(q, y)| *q -= a * y);
            alphas.push(a);
        }
        let gamma = memory
            .last()
            .map_or(1.0 / gnorm0.max(1e-300), |(s, y, _)| dot(s, y) / dot(y, y));
        q.iter_mut().for_each(|q| *q *= gamma);
        for ((s, y, rho), a) in memory.iter().zip(alphas.iter().rev()) {
            let b = rho * dot(y, &q);
            q.iter_mut().zip(s).for_each(|(q, s)| *q += (a - b) * s);
        }
        let mut slope = -dot(&g, &q);
        if slope >= 0.0 {
            // Not a descent direction: restart from steepest descent.
            memory.clear();
            q = g.iter().map(|g| g / gnorm0.max(1e-300)).collect();
            slope = -dot(&g, &q);
        }
        let mut step = 1.0;
        let mut f_new = f;
        let mut accepted = false;
        for _ in 0..40 {
            for k in 0..n {
                trial[k] = x[k] - step * q[k];
            }
            f_new = problem.eval(&trial, eps, &mut g_new).0;
            if f_new.is_finite() && f_new <= f + 1e-4 * step * slope {
                accepted = true;
                break;
            }
            step *= 0.5;
        }
        if !accepted {
            break;
        }
        let s: Vec<f64> = (0..n).map(|k| trial[k] - x[k]).collect();
        let y: Vec<f64> = (0..n).map(|k| g_new[k] - g[k]).collect();
        let sy = dot(&s, &y);
        x.copy_from_slice(&trial);
        std::mem::swap(&mut g, &mut g_new);
        let decrease = f - f_new;
        f = f_new;
        if sy > 1e-300 {
            if memory.len() == MEMORY {
                memory.remove(0);
            }
            memory.push((s, y, 1.0 / sy));
        }
        if decrease <= 1e-12 * f.abs() || dot(&g, &g).sqrt() <= 1e-9 * gnorm0 {
            break;
        }
    }
    f
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A `k × k` grid of the unit square, triangles counter-clockwise, boundary flags.
    fn grid(k: usize) -> (Vec<Vec2>, Vec<[u32; 3]>, Vec<bool>) {
        let mut p = Vec::new();
        let mut fixed = Vec::new();
        for j in 0..=k {
            for i in 0..=k {
                p.push(Vec2::new(i as f64 / k as f64, j as f64 / k as f64));
                fixed.push(i == 0 || j == 0 || i == k || j == k);
            }
        }
        let id = |i: usize, j: usize| (j * (k + 1) + i) as u32;
        let mut t = Vec::new();
        for j in 0..k {
            for i in 0..k {
                t.push([id(i, j), id(i + 1, j), id(i + 1, j + 1)]);
                t.push([id(i, j), id(i + 1, j + 1), id(i, j + 1)]);
            }
        }
        (p, t, fixed)
    }

    #[test]
    fn tutte_recovers_an_affine_grid() {
        // Boundary moved by an affine map: the uniform Tutte embedding of a regular grid is that
        // affine map inside too (each vertex is the mean of its six neighbours).
        let (p, t, fixed) = grid(12);
        let a = |q: Vec2| Vec2::new(2.0 * q.x + 0.5 * q.y + 1.0, -0.3 * q.x + q.y);
        let mut moved: Vec<Vec2> = p
            .iter()
            .zip(&fixed)
            .map(|(&q, &f)| if f { a(q) } else { Vec2::new(0.5, 0.5) })
            .collect();
        tutte(&mut moved, &t, &fixed);
        for (q, m) in p.iter().zip(&moved) {
            assert!((a(*q) - m).norm() < 1e-8, "{q:?} → {m:?}");
        }
    }

    #[test]
    fn untangles_a_star_shaped_non_convex_boundary() {
        // The square's boundary wrapped onto a non-convex five-pointed star (monotone in angle):
        // Tutte folds there, untangling leaves every triangle positive and the boundary in place.
        let k = 16;
        let (p, t, fixed) = grid(k);
        let star = |q: Vec2| {
            let d = q - Vec2::new(0.5, 0.5);
            let a = d.y.atan2(d.x);
            let r = 0.5 + 0.35 * (5.0 * a).cos();
            Vec2::new(r * a.cos(), r * a.sin())
        };
        let mut moved: Vec<Vec2> = p
            .iter()
            .zip(&fixed)
            .map(|(&q, &f)| if f { star(q) } else { Vec2::zeros() })
            .collect();
        tutte(&mut moved, &t, &fixed);
        assert!(min_cross(&moved, &t) < 0.0, "Tutte folds on this boundary");
        let reference: Vec<[Vec2; 3]> = t.iter().map(|tr| tr.map(|i| p[i as usize])).collect();
        let before = moved.clone();
        let r = untangle(&mut moved, &t, &reference, &fixed, OUTER_STEPS);
        assert!(r.min_det > 0.0, "{r:?}");
        assert!(min_cross(&moved, &t) > 0.0);
        for i in 0..p.len() {
            if fixed[i] {
                assert_eq!(moved[i], before[i]);
            }
        }
    }

    #[test]
    fn gradient_matches_finite_differences() {
        let (p, t, _) = grid(3);
        let reference: Vec<[Vec2; 3]> = t.iter().map(|tr| tr.map(|i| p[i as usize])).collect();
        let grads = reference
            .iter()
            .map(|r| {
                let [a, b, c] = *r;
                let two_a = cross(a, b, c);
                let g = |p: Vec2, q: Vec2| Vec2::new(-(q - p).y, (q - p).x) / two_a;
                let (g0, g1, g2) = (g(b, c), g(c, a), g(a, b));
                Matrix3x2::new(g0.x, g0.y, g1.x, g1.y, g2.x, g2.y)
            })
            .collect();
        let free = vec![false; p.len()];
        let problem = Problem {
            triangles: &t,
            grads,
            weights: vec![1.0; t.len()],
            fixed: &free,
        };
        // A folded configuration: vertex 5 pushed across its neighbours.
        let mut x: Vec<f64> = p.iter().flat_map(|q| [q.x, q.y]).collect();
        x[10] += 0.5;
        x[11] -= 0.2;
        let eps = 0.05;
        let mut g = vec![0.0; x.len()];
        problem.eval(&x, eps, &mut g);
        let mut scratch = vec![0.0; x.len()];
        for k in 0..x.len() {
            let h = 1e-6;
            let (mut xp, mut xm) = (x.clone(), x.clone());
            xp[k] += h;
            xm[k] -= h;
            let fd = (problem.eval(&xp, eps, &mut scratch).0
                - problem.eval(&xm, eps, &mut scratch).0)
                / (2.0 * h);
            assert!(
                (fd - g[k]).abs() < 1e-5 * (1.0 + fd.abs()),
                "{k}: {fd} vs {}",
                g[k]
            );
        }
    }
}
