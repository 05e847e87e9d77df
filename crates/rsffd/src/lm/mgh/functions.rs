//! Residuals and Jacobians of the eighteen problems, as in MINPACK's `ssqfcn` and `ssqjac`
//! [Moré, Garbow & Hillstrom 1981, §3] (their numbering; `i`, `j` below count from 1).

use std::f64::consts::TAU;

use nalgebra::DMatrix;

/// Bard data `y_i`.
const BARD_Y: [f64; 15] = [
    0.14, 0.18, 0.22, 0.25, 0.29, 0.32, 0.35, 0.39, 0.37, 0.58, 0.73, 0.96, 1.34, 2.10, 4.39,
];
/// Kowalik–Osborne abscissae `u_i`.
const KO_U: [f64; 11] = [
    4.0, 2.0, 1.0, 0.5, 0.25, 0.167, 0.125, 0.1, 0.0833, 0.0714, 0.0625,
];
/// Kowalik–Osborne data `y_i`.
const KO_Y: [f64; 11] = [
    0.1957, 0.1947, 0.1735, 0.16, 0.0844, 0.0627, 0.0456, 0.0342, 0.0323, 0.0235, 0.0246,
];
/// Meyer data `y_i`.
const MEYER_Y: [f64; 16] = [
    34780.0, 28610.0, 23650.0, 19630.0, 16370.0, 13720.0, 11540.0, 9744.0, 8261.0, 7030.0, 6005.0,
    5147.0, 4427.0, 3820.0, 3307.0, 2872.0,
];
/// Osborne 1 data `y_i`.
const OSBORNE1_Y: [f64; 33] = [
    0.844, 0.908, 0.932, 0.936, 0.925, 0.908, 0.881, 0.85, 0.818, 0.784, 0.751, 0.718, 0.685,
    0.658, 0.628, 0.603, 0.58, 0.558, 0.538, 0.522, 0.506, 0.49, 0.478, 0.467, 0.457, 0.448, 0.438,
    0.431, 0.424, 0.42, 0.414, 0.411, 0.406,
];
/// Osborne 2 data `y_i`.
const OSBORNE2_Y: [f64; 65] = [
    1.366, 1.191, 1.112, 1.013, 0.991, 0.885, 0.831, 0.847, 0.786, 0.725, 0.746, 0.679, 0.608,
    0.655, 0.616, 0.606, 0.602, 0.626, 0.651, 0.724, 0.649, 0.649, 0.694, 0.644, 0.624, 0.661,
    0.612, 0.558, 0.533, 0.495, 0.5, 0.423, 0.395, 0.375, 0.372, 0.391, 0.396, 0.405, 0.428, 0.429,
    0.523, 0.562, 0.607, 0.653, 0.672, 0.708, 0.633, 0.668, 0.645, 0.632, 0.591, 0.559, 0.597,
    0.625, 0.739, 0.71, 0.729, 0.72, 0.636, 0.581, 0.428, 0.292, 0.162, 0.098, 0.054,
];

/// Bard's `(u_i, v_i, w_i) = (i, 16 − i, min(u_i, v_i))` for 0-based `i`.
fn bard_uvw(i: usize) -> (f64, f64, f64) {
    let u = (i + 1) as f64;
    let v = 16.0 - u;
    (u, v, u.min(v))
}

/// Watson's `t_i = i / 29` and the sums `s1 = Σ_{j≥2} (j − 1) x_j t^(j−2)`, `s2 = Σ_j x_j t^(j−1)`.
fn watson_sums(i: usize, x: &[f64]) -> (f64, f64, f64) {
    let t = (i + 1) as f64 / 29.0;
    let (mut s1, mut s2, mut p) = (0.0, 0.0, 1.0);
    for (j, &xj) in x.iter().enumerate() {
        s2 += p * xj;
        if j + 1 < x.len() {
            s1 += (j + 1) as f64 * p * x[j + 1];
        }
        p *= t;
    }
    (t, s1, s2)
}

/// Helical valley's angle `θ` with `2πθ = atan(x2/x1)` (+ π for `x1 < 0`).
fn helical_theta(x: &[f64]) -> f64 {
    if x[0] > 0.0 {
        (x[1] / x[0]).atan() / TAU
    } else if x[0] < 0.0 {
        (x[1] / x[0]).atan() / TAU + 0.5
    } else {
        0.25f64.copysign(x[1])
    }
}

/// Writes the residuals `f` (length `m`) of problem `nprob` at `x` (length `n`).
pub(super) fn residuals(nprob: usize, x: &[f64], f: &mut [f64]) {
    let (n, m) = (x.len(), f.len());
    match nprob {
        1 => {
            let t = 2.0 * x.iter().sum::<f64>() / m as f64 + 1.0;
            for (i, fi) in f.iter_mut().enumerate() {
                *fi = if i < n { x[i] - t } else { -t };
            }
        }
        2 => {
            let s: f64 = x.iter().enumerate().map(|(j, v)| (j + 1) as f64 * v).sum();
            for (i, fi) in f.iter_mut().enumerate() {
                *fi = (i + 1) as f64 * s - 1.0;
            }
        }
        3 => {
            let s: f64 = (1..n.saturating_sub(1))
                .map(|j| (j + 1) as f64 * x[j])
                .sum();
            for (i, fi) in f.iter_mut().enumerate() {
                *fi = i as f64 * s - 1.0;
            }
            f[m - 1] = -1.0;
        }
        4 => {
            f[0] = 10.0 * (x[1] - x[0] * x[0]);
            f[1] = 1.0 - x[0];
        }
        5 => {
            f[0] = 10.0 * (x[2] - 10.0 * helical_theta(x));
            f[1] = 10.0 * (x[0].hypot(x[1]) - 1.0);
            f[2] = x[2];
        }
        6 => {
            f[0] = x[0] + 10.0 * x[1];
            f[1] = 5f64.sqrt() * (x[2] - x[3]);
            f[2] = (x[1] - 2.0 * x[2]).powi(2);
            f[3] = 10f64.sqrt() * (x[0] - x[3]).powi(2);
        }
        7 => {
            f[0] = -13.0 + x[0] + ((5.0 - x[1]) * x[1] - 2.0) * x[1];
            f[1] = -29.0 + x[0] + ((1.0 + x[1]) * x[1] - 14.0) * x[1];
        }
        8 => {
            for (i, fi) in f.iter_mut().enumerate() {
                let (u, v, w) = bard_uvw(i);
                *fi = BARD_Y[i] - (x[0] + u / (v * x[1] + w * x[2]));
            }
        }
        9 => {
            for (i, fi) in f.iter_mut().enumerate() {
                let u = KO_U[i];
                *fi = KO_Y[i] - x[0] * u * (u + x[1]) / (u * (u + x[2]) + x[3]);
            }
        }
        10 => {
            for (i, fi) in f.iter_mut().enumerate() {
                let d = 5.0 * (i + 1) as f64 + 45.0 + x[2];
                *fi = x[0] * (x[1] / d).exp() - MEYER_Y[i];
            }
        }
        11 => {
            for (i, fi) in f.iter_mut().enumerate().take(29) {
                let (_, s1, s2) = watson_sums(i, x);
                *fi = s1 - s2 * s2 - 1.0;
            }
            f[29] = x[0];
            f[30] = x[1] - x[0] * x[0] - 1.0;
        }
        12 => {
            for (i, fi) in f.iter_mut().enumerate() {
                let s = (i + 1) as f64;
                let t = s / 10.0;
                *fi = (-t * x[0]).exp() - (-t * x[1]).exp() + ((-s).exp() - (-t).exp()) * x[2];
            }
        }
        13 => {
            for (i, fi) in f.iter_mut().enumerate() {
                let t = (i + 1) as f64;
                *fi = 2.0 + 2.0 * t - (t * x[0]).exp() - (t * x[1]).exp();
            }
        }
        14 => {
            for (i, fi) in f.iter_mut().enumerate() {
                let t = (i + 1) as f64 / 5.0;
                let a = x[0] + t * x[1] - t.exp();
                let b = x[2] + t.sin() * x[3] - t.cos();
                *fi = a * a + b * b;
            }
        }
        15 => {
            f.fill(0.0);
            for &xj in x {
                // Chebyshev polynomials T_i(2x − 1) by their recurrence.
                let (mut prev, mut cur) = (1.0, 2.0 * xj - 1.0);
                let two_y = 2.0 * cur;
                for fi in f.iter_mut() {
                    *fi += cur;
                    (prev, cur) = (cur, two_y * cur - prev);
                }
            }
            for (i, fi) in f.iter_mut().enumerate() {
                *fi /= n as f64;
                let k = (i + 1) as f64;
                if i % 2 == 1 {
                    *fi += 1.0 / (k * k - 1.0);
                }
            }
        }
        16 => {
            let s = x.iter().sum::<f64>() - (n + 1) as f64;
            for (fi, &xi) in f.iter_mut().zip(x) {
                *fi = xi + s;
            }
            f[n - 1] = x.iter().product::<f64>() - 1.0;
        }
        17 => {
            for (i, fi) in f.iter_mut().enumerate() {
                let t = 10.0 * i as f64;
                *fi = OSBORNE1_Y[i] - (x[0] + x[1] * (-x[3] * t).exp() + x[2] * (-x[4] * t).exp());
            }
        }
        18 => {
            for (i, fi) in f.iter_mut().enumerate() {
                let t = i as f64 / 10.0;
                let g = |a: f64, c: f64| (-a * (t - c).powi(2)).exp();
                *fi = OSBORNE2_Y[i]
                    - (x[0] * (-x[4] * t).exp()
                        + x[1] * g(x[5], x[8])
                        + x[2] * g(x[6], x[9])
                        + x[3] * g(x[7], x[10]));
            }
        }
        _ => unreachable!("MINPACK problem numbers are 1–18"),
    }
}

/// Writes the Jacobian `∂f_i/∂x_j` of problem `nprob` at `x` into `jac` (`m × n`, already
/// zeroed).
pub(super) fn jacobian(nprob: usize, x: &[f64], jac: &mut DMatrix<f64>) {
    let (m, n) = jac.shape();
    match nprob {
        1 => {
            for i in 0..m {
                let mut r = jac.row_mut(i);
                r.fill(-2.0 / m as f64);
                if i < n {
                    r[i] += 1.0;
                }
            }
        }
        2 => {
            for i in 0..m {
                for (j, v) in jac.row_mut(i).iter_mut().enumerate() {
                    *v = ((i + 1) * (j + 1)) as f64;
                }
            }
        }
        3 => {
            for i in 1..m - 1 {
                for j in 1..n - 1 {
                    jac[(i, j)] = (i * (j + 1)) as f64;
                }
            }
        }
        4 => {
            jac.row_mut(0).copy_from_slice(&[-20.0 * x[0], 10.0]);
            jac[(1, 0)] = -1.0;
        }
        5 => {
            let rr = x[0] * x[0] + x[1] * x[1];
            let (a, b) = (TAU * rr, rr.sqrt());
            jac.row_mut(0)
                .copy_from_slice(&[100.0 * x[1] / a, -100.0 * x[0] / a, 10.0]);
            jac.row_mut(1)
                .copy_from_slice(&[10.0 * x[0] / b, 10.0 * x[1] / b, 0.0]);
            jac[(2, 2)] = 1.0;
        }
        6 => {
            let (s5, s10) = (5f64.sqrt(), 10f64.sqrt());
            let (a, b) = (2.0 * (x[1] - 2.0 * x[2]), 2.0 * s10 * (x[0] - x[3]));
            jac.row_mut(0).copy_from_slice(&[1.0, 10.0, 0.0, 0.0]);
            jac.row_mut(1).copy_from_slice(&[0.0, 0.0, s5, -s5]);
            jac.row_mut(2).copy_from_slice(&[0.0, a, -2.0 * a, 0.0]);
            jac.row_mut(3).copy_from_slice(&[b, 0.0, 0.0, -b]);
        }
        7 => {
            jac.row_mut(0)
                .copy_from_slice(&[1.0, x[1] * (10.0 - 3.0 * x[1]) - 2.0]);
            jac.row_mut(1)
                .copy_from_slice(&[1.0, x[1] * (2.0 + 3.0 * x[1]) - 14.0]);
        }
        8 => {
            for i in 0..m {
                let (u, v, w) = bard_uvw(i);
                let d = (v * x[1] + w * x[2]).powi(2);
                jac.row_mut(i)
                    .copy_from_slice(&[-1.0, u * v / d, u * w / d]);
            }
        }
        9 => {
            for (i, &u) in KO_U.iter().enumerate().take(m) {
                let (a, b) = (u * (u + x[1]), u * (u + x[2]) + x[3]);
                let (j1, j2) = (-a / b, -u * x[0] / b);
                jac.row_mut(i)
                    .copy_from_slice(&[j1, j2, j1 * j2, j1 * j2 / u]);
            }
        }
        10 => {
            for i in 0..m {
                let d = 5.0 * (i + 1) as f64 + 45.0 + x[2];
                let e = (x[1] / d).exp();
                let j2 = x[0] * e / d;
                jac.row_mut(i).copy_from_slice(&[e, j2, -x[1] / d * j2]);
            }
        }
        11 => {
            for i in 0..29 {
                let (t, _, s2) = watson_sums(i, x);
                let mut p = 1.0 / t;
                for (j, v) in jac.row_mut(i).iter_mut().enumerate() {
                    *v = p * (j as f64 - 2.0 * t * s2);
                    p *= t;
                }
            }
            jac[(29, 0)] = 1.0;
            jac[(30, 0)] = -2.0 * x[0];
            jac[(30, 1)] = 1.0;
        }
        12 => {
            for i in 0..m {
                let s = (i + 1) as f64;
                let t = s / 10.0;
                jac.row_mut(i).copy_from_slice(&[
                    -t * (-t * x[0]).exp(),
                    t * (-t * x[1]).exp(),
                    (-s).exp() - (-t).exp(),
                ]);
            }
        }
        13 => {
            for i in 0..m {
                let t = (i + 1) as f64;
                jac.row_mut(i)
                    .copy_from_slice(&[-t * (t * x[0]).exp(), -t * (t * x[1]).exp()]);
            }
        }
        14 => {
            for i in 0..m {
                let t = (i + 1) as f64 / 5.0;
                let a = 2.0 * (x[0] + t * x[1] - t.exp());
                let b = 2.0 * (x[2] + t.sin() * x[3] - t.cos());
                jac.row_mut(i).copy_from_slice(&[a, t * a, b, t.sin() * b]);
            }
        }
        15 => {
            // d/dx T_i(2x − 1) = 2 U_{i−1}(2x − 1), U by the same recurrence.
            for (j, &xj) in x.iter().enumerate() {
                let (mut t_prev, mut t_cur) = (1.0, 2.0 * xj - 1.0);
                let two_y = 2.0 * t_cur;
                let (mut d_prev, mut d_cur) = (0.0, 2.0);
                for i in 0..m {
                    jac[(i, j)] = d_cur / n as f64;
                    (d_prev, d_cur) = (d_cur, 4.0 * t_cur + two_y * d_cur - d_prev);
                    (t_prev, t_cur) = (t_cur, two_y * t_cur - t_prev);
                }
            }
        }
        16 => {
            for i in 0..n - 1 {
                let mut r = jac.row_mut(i);
                r.fill(1.0);
                r[i] = 2.0;
            }
            for j in 0..n {
                let others: f64 = (0..n).filter(|&k| k != j).map(|k| x[k]).product();
                jac[(n - 1, j)] = others;
            }
        }
        17 => {
            for i in 0..m {
                let t = 10.0 * i as f64;
                let (a, b) = ((-x[3] * t).exp(), (-x[4] * t).exp());
                jac.row_mut(i)
                    .copy_from_slice(&[-1.0, -a, -b, t * x[1] * a, t * x[2] * b]);
            }
        }
        18 => {
            for i in 0..m {
                let t = i as f64 / 10.0;
                let e = (-x[4] * t).exp();
                let mut r = jac.row_mut(i);
                r[0] = -e;
                r[4] = t * x[0] * e;
                for k in 0..3 {
                    let (a, c) = (x[5 + k], x[8 + k]);
                    let d = t - c;
                    let g = (-a * d * d).exp();
                    r[1 + k] = -g;
                    r[5 + k] = x[1 + k] * d * d * g;
                    r[8 + k] = -2.0 * x[1 + k] * a * d * g;
                }
            }
        }
        _ => unreachable!("MINPACK problem numbers are 1–18"),
    }
}
