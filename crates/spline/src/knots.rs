//! Knot vectors and B-spline basis functions (Cox–de Boor recursion).
//!
//! Degree and order: this crate speaks of the *degree* `p` of a spline. [RS-FFD, Eq. 3]
//! indexes the basis by its *order* `ρ = p + 1`: their `b_{i,ρ}` is our basis function
//! `i` of degree `p = ρ − 1`, and their `b_{i,1}` (the indicator of a knot span) is our degree-0
//! start of the recursion
//!
//! ```text
//! N_{i,0}(t) = 1 if τ_i ≤ t < τ_{i+1} else 0
//! N_{i,p}(t) = (t − τ_i)/(τ_{i+p} − τ_i) · N_{i,p−1}(t) + (τ_{i+p+1} − t)/(τ_{i+p+1} − τ_{i+1}) · N_{i+1,p−1}(t)
//! ```
//!
//! Evaluation uses the triangular scheme of Piegl & Tiller (The NURBS Book, A2.2/A2.3) on stack
//! buffers of [`MAX_ORDER`] entries, so it never allocates.

use crate::error::SplineError;

/// Largest supported spline degree (basis buffers are fixed-size stack arrays).
pub const MAX_DEGREE: usize = 9;

/// Largest supported order `ρ = p + 1`, the length of the fixed basis buffers.
pub const MAX_ORDER: usize = MAX_DEGREE + 1;

/// A validated, non-decreasing knot vector `τ_0 ≤ … ≤ τ_{m−1}` of degree `p`.
///
/// It carries `m − p − 1` basis functions; the parameter domain is `[τ_p, τ_{m−p−1}]`.
#[derive(Debug, Clone, PartialEq)]
pub struct KnotVector {
    degree: usize,
    knots: Vec<f64>,
}

fn check_degree(degree: usize) -> Result<(), SplineError> {
    if degree == 0 {
        return Err(SplineError::DegreeZero);
    }
    if degree > MAX_DEGREE {
        return Err(SplineError::DegreeTooHigh {
            degree,
            max: MAX_DEGREE,
        });
    }
    Ok(())
}

fn check_n_ctrl(degree: usize, n_ctrl: usize) -> Result<(), SplineError> {
    check_degree(degree)?;
    if n_ctrl < degree + 1 {
        return Err(SplineError::TooFewControlPoints {
            degree,
            n_ctrl,
            min: degree + 1,
        });
    }
    Ok(())
}

impl KnotVector {
    /// Open-uniform (clamped) knot vector on `[0, 1]` for `n_ctrl` control points:
    /// `p + 1` zeros, the uniform interior knots `i / (n_ctrl − p)` for `i = 1 … n_ctrl − p − 1`,
    /// and `p + 1` ones (`n_ctrl + p + 1` knots). A clamped curve interpolates its end control points.
    ///
    /// ```
    /// let k = ffdkit_spline::KnotVector::clamped(3, 4).unwrap();
    /// assert_eq!(k.knots(), &[0.0, 0.0, 0.0, 0.0, 1.0, 1.0, 1.0, 1.0]);
    /// ```
    pub fn clamped(degree: usize, n_ctrl: usize) -> Result<Self, SplineError> {
        check_n_ctrl(degree, n_ctrl)?;
        let spans = n_ctrl - degree;
        let mut knots = vec![0.0; degree + 1];
        knots.extend((1..spans).map(|i| i as f64 / spans as f64));
        knots.extend(std::iter::repeat_n(1.0, degree + 1));
        Ok(Self { degree, knots })
    }

    /// Uniform knot vector of a closed (periodic) spline with `n_ctrl` distinct control points:
    /// knots `τ_k = (k − p) / n_ctrl`, `k = 0 … n_ctrl + 2p`, domain `[0, 1]`. It carries
    /// `n_ctrl + p` basis functions; basis function `i` multiplies control point `i mod n_ctrl`.
    pub fn periodic(degree: usize, n_ctrl: usize) -> Result<Self, SplineError> {
        check_n_ctrl(degree, n_ctrl)?;
        let knots = (0..n_ctrl + 2 * degree + 1)
            .map(|k| (k as f64 - degree as f64) / n_ctrl as f64)
            .collect();
        Ok(Self { degree, knots })
    }

    /// A general knot vector, validated: degree in `1 ..= MAX_DEGREE`, finite, non-decreasing,
    /// at least `2(p + 1)` knots, no value repeated more than `p + 1` times, non-empty domain.
    pub fn new(degree: usize, knots: Vec<f64>) -> Result<Self, SplineError> {
        check_degree(degree)?;
        if let Some(index) = knots.iter().position(|k| !k.is_finite()) {
            return Err(SplineError::NonFinite {
                what: "knot",
                index,
            });
        }
        if let Some(i) = (1..knots.len()).find(|&i| knots[i] < knots[i - 1]) {
            return Err(SplineError::KnotsDecreasing {
                index: i,
                previous: knots[i - 1],
                value: knots[i],
            });
        }
        let min = 2 * (degree + 1);
        if knots.len() < min {
            return Err(SplineError::TooFewKnots {
                degree,
                len: knots.len(),
                min,
            });
        }
        if let Some(index) =
            (0..knots.len() - degree - 1).find(|&i| knots[i + degree + 1] <= knots[i])
        {
            return Err(SplineError::KnotMultiplicity {
                index,
                value: knots[index],
                max: degree + 1,
            });
        }
        let kv = Self { degree, knots };
        let (start, end) = kv.domain();
        if end <= start {
            return Err(SplineError::EmptyDomain { start, end });
        }
        Ok(kv)
    }

    /// Degree `p` of the basis functions.
    pub fn degree(&self) -> usize {
        self.degree
    }

    /// Order `ρ = p + 1` (the index used by [RS-FFD, Eq. 3]).
    pub fn order(&self) -> usize {
        self.degree + 1
    }

    /// The knot values `τ_0 … τ_{m−1}`.
    pub fn knots(&self) -> &[f64] {
        &self.knots
    }

    /// Number of basis functions (= control points of an open spline): `m − p − 1`.
    pub fn num_basis(&self) -> usize {
        self.knots.len() - self.degree - 1
    }

    /// Parameter domain `[τ_p, τ_{m−p−1}]`.
    pub fn domain(&self) -> (f64, f64) {
        (self.knots[self.degree], self.knots[self.num_basis()])
    }

    /// Number of non-empty knot spans in the domain.
    pub fn num_spans(&self) -> usize {
        self.knots[self.degree..=self.num_basis()]
            .windows(2)
            .filter(|w| w[1] > w[0])
            .count()
    }

    /// Distinct knot values inside the domain, including both ends (the span break points).
    pub fn breakpoints(&self) -> Vec<f64> {
        let (a, b) = self.domain();
        let mut out: Vec<f64> = Vec::new();
        for &k in &self.knots[self.degree..=self.num_basis()] {
            if out.last() != Some(&k) {
                out.push(k);
            }
        }
        debug_assert!(out[0] == a && out[out.len() - 1] == b);
        out
    }

    /// Index `s` of the knot span `[τ_s, τ_{s+1})` containing `t`, with `t` first clamped into the
    /// domain; at the right end of the domain the last non-empty span is returned.
    pub fn span(&self, t: f64) -> usize {
        self.locate(t).1
    }

    /// `t` clamped into the domain, and its span (see [`KnotVector::span`]).
    pub(crate) fn locate(&self, t: f64) -> (f64, usize) {
        let (a, b) = self.domain();
        let t = t.clamp(a, b);
        let n = self.num_basis();
        if t >= b {
            let mut s = n - 1;
            while self.knots[s] >= b {
                s -= 1;
            }
            return (t, s);
        }
        let (mut lo, mut hi) = (self.degree, n);
        while hi - lo > 1 {
            let mid = (lo + hi) / 2;
            if t < self.knots[mid] {
                hi = mid;
            } else {
                lo = mid;
            }
        }
        (t, lo)
    }

    /// Non-zero basis values `N_{s−p+j,p}(t)`, `j = 0 … p`, at `t` in span `s` (NURBS Book A2.2).
    pub(crate) fn basis_into(&self, span: usize, t: f64, out: &mut [f64; MAX_ORDER]) {
        let p = self.degree;
        let k = &self.knots;
        let mut left = [0.0; MAX_ORDER];
        let mut right = [0.0; MAX_ORDER];
        out[0] = 1.0;
        for j in 1..=p {
            left[j] = t - k[span + 1 - j];
            right[j] = k[span + j] - t;
            let mut saved = 0.0;
            for r in 0..j {
                let temp = out[r] / (right[r + 1] + left[j - r]);
                out[r] = saved + right[r + 1] * temp;
                saved = left[j - r] * temp;
            }
            out[j] = saved;
        }
    }

    /// Basis values and derivatives `ders[k][j] = dᵏ/dtᵏ N_{s−p+j,p}(t)` for `k = 0 … R − 1`,
    /// `j = 0 … p` (NURBS Book A2.3). Rows `k > p` are zero.
    pub(crate) fn ders_into<const R: usize>(
        &self,
        span: usize,
        t: f64,
        ders: &mut [[f64; MAX_ORDER]; R],
    ) {
        let p = self.degree;
        let k = &self.knots;
        let n = (R - 1).min(p);
        let mut ndu = [[0.0; MAX_ORDER]; MAX_ORDER];
        let mut left = [0.0; MAX_ORDER];
        let mut right = [0.0; MAX_ORDER];
        ndu[0][0] = 1.0;
        for j in 1..=p {
            left[j] = t - k[span + 1 - j];
            right[j] = k[span + j] - t;
            let mut saved = 0.0;
            for r in 0..j {
                ndu[j][r] = right[r + 1] + left[j - r];
                let temp = ndu[r][j - 1] / ndu[j][r];
                ndu[r][j] = saved + right[r + 1] * temp;
                saved = left[j - r] * temp;
            }
            ndu[j][j] = saved;
        }
        for row in ders.iter_mut() {
            *row = [0.0; MAX_ORDER];
        }
        for j in 0..=p {
            ders[0][j] = ndu[j][p];
        }
        let mut a = [[0.0; MAX_ORDER]; 2];
        for r in 0..=p {
            let (mut s1, mut s2) = (0, 1);
            a[0][0] = 1.0;
            for kk in 1..=n {
                let mut d = 0.0;
                let rk = r as isize - kk as isize;
                let pk = p - kk;
                if r >= kk {
                    let rk = rk as usize;
                    a[s2][0] = a[s1][0] / ndu[pk + 1][rk];
                    d = a[s2][0] * ndu[rk][pk];
                }
                let j1 = if rk >= -1 { 1 } else { (-rk) as usize };
                let j2 = if r as isize - 1 <= pk as isize {
                    kk - 1
                } else {
                    p - r
                };
                for j in j1..=j2 {
                    let idx = (rk + j as isize) as usize;
                    a[s2][j] = (a[s1][j] - a[s1][j - 1]) / ndu[pk + 1][idx];
                    d += a[s2][j] * ndu[idx][pk];
                }
                if r <= pk {
                    a[s2][kk] = -a[s1][kk - 1] / ndu[pk + 1][r];
                    d += a[s2][kk] * ndu[r][pk];
                }
                ders[kk][r] = d;
                std::mem::swap(&mut s1, &mut s2);
            }
        }
        let mut factor = p as f64;
        for (kk, row) in ders.iter_mut().enumerate().take(n + 1).skip(1) {
            for v in row.iter_mut().take(p + 1) {
                *v *= factor;
            }
            factor *= (p - kk) as f64;
        }
    }

    /// Basis functions at `t` (clamped into the domain): `(first, values)` with
    /// `values[j] = N_{first+j,p}(t)`, `j = 0 … p` (Cox–de Boor, [RS-FFD, Eq. 3] with order `p + 1`).
    /// Allocates; hot paths use the curve/surface evaluators instead.
    ///
    /// ```
    /// let k = ffdkit_spline::KnotVector::clamped(2, 5).unwrap();
    /// let (first, n) = k.basis(0.4);
    /// assert!((n.iter().sum::<f64>() - 1.0).abs() < 1e-15);
    /// assert_eq!(n.len(), 3);
    /// assert!(first <= 2);
    /// ```
    pub fn basis(&self, t: f64) -> (usize, Vec<f64>) {
        let (t, span) = self.locate(t);
        let mut out = [0.0; MAX_ORDER];
        self.basis_into(span, t, &mut out);
        (span - self.degree, out[..=self.degree].to_vec())
    }

    /// Basis functions and their derivatives up to order `n` at `t` (clamped into the domain):
    /// `(first, ders)` with `ders[k][j] = dᵏ/dtᵏ N_{first+j,p}(t)`, shape `(n + 1) × (p + 1)`;
    /// rows `k > p` are zero.
    /// Allocates; hot paths use [`KnotVector::basis_and_derivative`].
    pub fn basis_derivs(&self, t: f64, n: usize) -> (usize, Vec<Vec<f64>>) {
        let (t, span) = self.locate(t);
        let mut ders = [[0.0; MAX_ORDER]; MAX_ORDER];
        self.ders_into(span, t, &mut ders);
        let first = span - self.degree;
        let rows = (0..=n)
            .map(|k| {
                if k <= self.degree {
                    ders[k][..=self.degree].to_vec()
                } else {
                    vec![0.0; self.degree + 1]
                }
            })
            .collect();
        (first, rows)
    }

    /// The non-zero basis functions and their first derivatives at `t` (clamped into the
    /// domain), without allocating: `(first, n, dn)` with `n[j] = N_{first+j,p}(t)` and
    /// `dn[j] = N'_{first+j,p}(t)`, `j = 0 … p` (entries `j > p` are zero). One pass of the
    /// triangular scheme (NURBS Book A2.2): its last step divides each degree-`p − 1` value by
    /// `τ_{i+p} − τ_i`, and those quotients give the derivative
    ///
    /// ```text
    /// N'_{i,p} = p N_{i,p−1} / (τ_{i+p} − τ_i) − p N_{i+1,p−1} / (τ_{i+p+1} − τ_{i+1})
    /// ```
    ///
    /// ```
    /// let k = ffdkit_spline::KnotVector::clamped(3, 6).unwrap();
    /// let (first, n, dn) = k.basis_and_derivative(0.3);
    /// let (first2, rows) = k.basis_derivs(0.3, 1);
    /// assert_eq!(first, first2);
    /// for j in 0..4 {
    ///     assert!((n[j] - rows[0][j]).abs() < 1e-14 && (dn[j] - rows[1][j]).abs() < 1e-12);
    /// }
    /// ```
    pub fn basis_and_derivative(&self, t: f64) -> (usize, [f64; MAX_ORDER], [f64; MAX_ORDER]) {
        let (t, span) = self.locate(t);
        let p = self.degree;
        let k = &self.knots;
        let mut n = [0.0; MAX_ORDER];
        let mut dn = [0.0; MAX_ORDER];
        let mut left = [0.0; MAX_ORDER];
        let mut right = [0.0; MAX_ORDER];
        n[0] = 1.0;
        for j in 1..=p {
            left[j] = t - k[span + 1 - j];
            right[j] = k[span + j] - t;
            let mut saved = 0.0;
            let mut previous = 0.0;
            for r in 0..j {
                let temp = n[r] / (right[r + 1] + left[j - r]);
                if j == p {
                    dn[r] = p as f64 * (previous - temp);
                    previous = temp;
                }
                n[r] = saved + right[r + 1] * temp;
                saved = left[j - r] * temp;
            }
            n[j] = saved;
            if j == p {
                dn[j] = p as f64 * previous;
            }
        }
        (span - p, n, dn)
    }

    /// Greville abscissae `ξ_i = (τ_{i+1} + … + τ_{i+p}) / p`, one per basis function.
    /// Control points placed at `(ξ_i)` reproduce the identity: `Σ ξ_i N_{i,p}(t) = t`.
    pub fn greville(&self) -> Vec<f64> {
        let p = self.degree;
        (0..self.num_basis())
            .map(|i| self.knots[i + 1..=i + p].iter().sum::<f64>() / p as f64)
            .collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

    #[test]
    fn bad_knot_vectors_are_typed_errors() {
        assert_eq!(KnotVector::clamped(0, 4), Err(SplineError::DegreeZero));
        assert!(matches!(
            KnotVector::clamped(3, 3),
            Err(SplineError::TooFewControlPoints { min: 4, .. })
        ));
        assert!(matches!(
            KnotVector::new(1, vec![0.0, 0.0, 1.0, 0.5]),
            Err(SplineError::KnotsDecreasing { index: 3, .. })
        ));
        assert!(matches!(
            KnotVector::new(1, vec![0.0, 0.0, f64::NAN, 1.0]),
            Err(SplineError::NonFinite { index: 2, .. })
        ));
        assert!(matches!(
            KnotVector::new(2, vec![0.0, 0.0, 1.0, 1.0]),
            Err(SplineError::TooFewKnots { min: 6, .. })
        ));
        assert!(matches!(
            KnotVector::new(1, vec![0.0, 0.0, 0.0, 1.0]),
            Err(SplineError::KnotMultiplicity { index: 0, .. })
        ));
        assert!(matches!(
            KnotVector::new(1, vec![0.0, 1.0, 1.0, 2.0]),
            Err(SplineError::EmptyDomain { .. })
        ));
        assert!(matches!(
            KnotVector::clamped(MAX_DEGREE + 1, 20),
            Err(SplineError::DegreeTooHigh { .. })
        ));
    }

    #[test]
    fn clamped_layout_order_and_greville() {
        let k = KnotVector::clamped(2, 5).unwrap();
        assert_eq!(
            k.knots(),
            &[0.0, 0.0, 0.0, 1.0 / 3.0, 2.0 / 3.0, 1.0, 1.0, 1.0]
        );
        assert_eq!(k.order(), 3);
        assert_eq!(k.num_basis(), 5);
        assert_eq!(k.domain(), (0.0, 1.0));
        let g = k.greville();
        assert_relative_eq!(g[0], 0.0);
        assert_relative_eq!(g[1], 1.0 / 6.0);
        assert_relative_eq!(g[4], 1.0);
    }

    #[test]
    fn span_clamps_and_uses_last_span_at_the_end() {
        let k = KnotVector::new(2, vec![0.0, 0.0, 0.0, 0.5, 0.5, 1.0, 1.0, 1.0]).unwrap();
        assert_eq!(k.span(-3.0), 2);
        assert_eq!(k.span(0.25), 2);
        assert_eq!(k.span(0.5), 4);
        assert_eq!(k.span(1.0), 4);
        assert_eq!(k.span(7.0), 4);
    }

    #[test]
    fn periodic_knots_are_uniform_with_unit_domain() {
        let k = KnotVector::periodic(3, 6).unwrap();
        assert_eq!(k.num_basis(), 9);
        assert_eq!(k.domain(), (0.0, 1.0));
        assert_relative_eq!(k.knots()[0], -0.5);
        assert_eq!(k.breakpoints().len(), 7);
        assert_eq!(k.num_spans(), 6);
    }

    #[test]
    fn basis_and_derivative_match_the_general_recursion_and_finite_differences() {
        let mut rng_state = 0x2545_f491_4f6c_dd1d_u64;
        let mut next = || {
            rng_state ^= rng_state << 13;
            rng_state ^= rng_state >> 7;
            rng_state ^= rng_state << 17;
            (rng_state >> 11) as f64 / (1u64 << 53) as f64
        };
        let uneven = KnotVector::new(
            3,
            vec![0.0, 0.0, 0.0, 0.0, 0.2, 0.5, 0.5, 0.9, 1.0, 1.0, 1.0, 1.0],
        );
        let vectors = [
            KnotVector::clamped(2, 5).unwrap(),
            KnotVector::clamped(3, 9).unwrap(),
            KnotVector::clamped(MAX_DEGREE, 14).unwrap(),
            KnotVector::periodic(3, 6).unwrap(),
            uneven.unwrap(),
        ];
        for k in &vectors {
            let (a, b) = k.domain();
            for i in 0..200 {
                let t = if i == 0 { b } else { a + (b - a) * next() };
                let (first, n, dn) = k.basis_and_derivative(t);
                let (first2, rows) = k.basis_derivs(t, 1);
                assert_eq!(first, first2);
                for j in 0..=k.degree() {
                    assert_relative_eq!(n[j], rows[0][j], epsilon = 1e-14);
                    assert_relative_eq!(dn[j], rows[1][j], epsilon = 1e-11, max_relative = 1e-12);
                }
                assert!(
                    n[k.degree() + 1..]
                        .iter()
                        .chain(&dn[k.degree() + 1..])
                        .all(|&v| v == 0.0)
                );
                // Central differences of the values, inside the span (second-order accurate).
                let h = 1e-6;
                let (lo, hi) = (
                    k.knots()[first + k.degree()],
                    k.knots()[first + k.degree() + 1],
                );
                if t - h > lo && t + h < hi {
                    let (_, np, _) = k.basis_and_derivative(t + h);
                    let (_, nm, _) = k.basis_and_derivative(t - h);
                    for j in 0..=k.degree() {
                        let fd = (np[j] - nm[j]) / (2.0 * h);
                        assert!(
                            (fd - dn[j]).abs() <= 1e-5 * (1.0 + dn[j].abs()),
                            "{fd} vs {}",
                            dn[j]
                        );
                    }
                }
            }
        }
    }

    #[test]
    fn linear_basis_is_hat_function() {
        // Degree 1: N_{1,1} on knots 0,0,0.5,1,1 is the hat with peak at 0.5.
        let k = KnotVector::clamped(1, 3).unwrap();
        let (first, n) = k.basis(0.25);
        assert_eq!(first, 0);
        assert_relative_eq!(n[0], 0.5);
        assert_relative_eq!(n[1], 0.5);
        let (_, d) = k.basis_derivs(0.25, 2);
        assert_relative_eq!(d[1][0], -2.0);
        assert_relative_eq!(d[1][1], 2.0);
        assert_eq!(d[2], vec![0.0, 0.0]);
    }
}
