//! Gauss–Legendre quadrature rules.

/// Nodes and weights of the `n`-point Gauss–Legendre rule on `[−1, 1]`, exact for polynomials of
/// degree `≤ 2n − 1`. Nodes are the roots of the Legendre polynomial `P_n`, found by Newton's
/// method; weights `w_i = 2 / ((1 − x_i²) P_n'(x_i)²)`. Nodes ascend.
pub(crate) fn gauss_legendre(n: usize) -> (Vec<f64>, Vec<f64>) {
    let mut nodes = vec![0.0; n];
    let mut weights = vec![0.0; n];
    for i in 0..n.div_ceil(2) {
        let mut x = (std::f64::consts::PI * (i as f64 + 0.75) / (n as f64 + 0.5)).cos();
        let mut dp = 1.0;
        for _ in 0..100 {
            let (mut p0, mut p1) = (1.0, x);
            for k in 2..=n {
                let kf = k as f64;
                let p2 = ((2.0 * kf - 1.0) * x * p1 - (kf - 1.0) * p0) / kf;
                p0 = p1;
                p1 = p2;
            }
            dp = n as f64 * (x * p1 - p0) / (x * x - 1.0);
            let dx = p1 / dp;
            x -= dx;
            if dx.abs() <= 1e-16 {
                break;
            }
        }
        let w = 2.0 / ((1.0 - x * x) * dp * dp);
        nodes[i] = -x;
        nodes[n - 1 - i] = x;
        weights[i] = w;
        weights[n - 1 - i] = w;
    }
    (nodes, weights)
}

/// `∫_a^b f` by the rule `(nodes, weights)` mapped from `[−1, 1]` to `[a, b]`.
pub(crate) fn integrate(
    rule: &(Vec<f64>, Vec<f64>),
    a: f64,
    b: f64,
    mut f: impl FnMut(f64) -> f64,
) -> f64 {
    let (half, mid) = (0.5 * (b - a), 0.5 * (a + b));
    rule.0
        .iter()
        .zip(&rule.1)
        .map(|(x, w)| w * f(mid + half * x))
        .sum::<f64>()
        * half
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

    #[test]
    fn two_point_rule_is_known() {
        let (x, w) = gauss_legendre(2);
        assert_relative_eq!(x[1], 1.0 / 3f64.sqrt(), epsilon = 1e-15);
        assert_relative_eq!(x[0], -x[1]);
        assert_relative_eq!(w[0], 1.0, epsilon = 1e-15);
    }

    #[test]
    fn rules_integrate_polynomials_of_degree_2n_minus_1_exactly() {
        for n in 1..=12 {
            let rule = gauss_legendre(n);
            for deg in 0..2 * n {
                // ∫_0^2 x^deg dx = 2^(deg+1) / (deg + 1)
                let exact = 2f64.powi(deg as i32 + 1) / (deg as f64 + 1.0);
                let got = integrate(&rule, 0.0, 2.0, |x| x.powi(deg as i32));
                assert_relative_eq!(got, exact, max_relative = 1e-13);
            }
        }
    }
}
