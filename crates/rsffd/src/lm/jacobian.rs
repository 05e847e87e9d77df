//! Sparse Jacobians given row by row, and the normal equations built from them.

use nalgebra::{DMatrix, DVector};

/// An `m × n` Jacobian `J[i][k] = ∂r_i/∂x_k` stored as sparse rows: row `i` is a list of
/// `(column, value)` entries. Repeated columns in one row are summed; missing columns are zero.
///
/// A residual of the assembly touches one or two timbers, so a row holds a few dozen entries out
/// of hundreds of parameters. Rows keep their allocations across [`SparseJacobian::clear`], and
/// [`SparseJacobian::rows_mut`] hands out all rows at once so they can be filled in parallel.
#[derive(Debug, Clone, PartialEq)]
pub struct SparseJacobian {
    num_cols: usize,
    rows: Vec<Vec<(usize, f64)>>,
}

impl SparseJacobian {
    /// An all-zero Jacobian with `num_rows` residuals and `num_cols` parameters.
    pub fn new(num_rows: usize, num_cols: usize) -> Self {
        Self {
            num_cols,
            rows: vec![Vec::new(); num_rows],
        }
    }

    /// The sparse form of a dense `m × n` matrix, keeping only non-zero entries.
    pub fn from_dense(dense: &DMatrix<f64>) -> Self {
        let mut jac = Self::new(dense.nrows(), dense.ncols());
        for (i, row) in jac.rows.iter_mut().enumerate() {
            row.extend(
                (0..dense.ncols())
                    .filter(|&k| dense[(i, k)] != 0.0)
                    .map(|k| (k, dense[(i, k)])),
            );
        }
        jac
    }

    /// Number of residuals `m`.
    pub fn num_rows(&self) -> usize {
        self.rows.len()
    }

    /// Number of parameters `n`.
    pub fn num_cols(&self) -> usize {
        self.num_cols
    }

    /// Number of stored entries (over all rows).
    pub fn num_entries(&self) -> usize {
        self.rows.iter().map(Vec::len).sum()
    }

    /// Empties every row (keeping allocations), ready to be filled again.
    pub fn clear(&mut self) {
        self.rows.iter_mut().for_each(Vec::clear);
    }

    /// The entries of row `i`.
    pub fn row(&self, i: usize) -> &[(usize, f64)] {
        &self.rows[i]
    }

    /// The entries of row `i`, to fill.
    pub fn row_mut(&mut self, i: usize) -> &mut Vec<(usize, f64)> {
        &mut self.rows[i]
    }

    /// All rows at once, e.g. to fill disjoint row ranges in parallel.
    pub fn rows_mut(&mut self) -> &mut [Vec<(usize, f64)>] {
        &mut self.rows
    }

    /// Adds `value` at `(row, col)`.
    pub fn push(&mut self, row: usize, col: usize, value: f64) {
        self.rows[row].push((col, value));
    }

    /// The dense `m × n` matrix.
    ///
    /// # Panics
    /// If an entry's column is `≥ n` (a bug in the problem that filled it).
    pub fn to_dense(&self) -> DMatrix<f64> {
        let mut dense = DMatrix::zeros(self.num_rows(), self.num_cols);
        for (i, row) in self.rows.iter().enumerate() {
            for &(k, v) in row {
                dense[(i, k)] += v;
            }
        }
        dense
    }

    /// The Euclidean norm of every column, `c_k = (Σ_i J[i][k]²)^½` (repeated entries of a row
    /// summed first), computed without overflow: each column is scaled by its largest entry.
    ///
    /// # Panics
    /// If an entry's column is `≥ n` (a bug in the problem that filled it).
    pub fn column_norms(&self) -> Vec<f64> {
        let merged = self.merged_entries();
        let mut largest = vec![0.0f64; self.num_cols];
        for &(k, v) in &merged {
            largest[k] = largest[k].max(v.abs());
        }
        let mut sums = vec![0.0; self.num_cols];
        for &(k, v) in &merged {
            if largest[k] > 0.0 {
                sums[k] += (v / largest[k]).powi(2);
            }
        }
        largest
            .iter()
            .zip(&sums)
            .map(|(l, s)| l * s.sqrt())
            .collect()
    }

    /// Every row's entries with repeated columns summed, all rows concatenated.
    fn merged_entries(&self) -> Vec<(usize, f64)> {
        let mut slot = vec![usize::MAX; self.num_cols];
        let mut merged: Vec<(usize, f64)> = Vec::with_capacity(self.num_entries());
        for row in &self.rows {
            let first = merged.len();
            for &(k, v) in row {
                if slot[k] != usize::MAX && slot[k] >= first {
                    merged[slot[k]].1 += v;
                } else {
                    slot[k] = merged.len();
                    merged.push((k, v));
                }
            }
        }
        merged
    }

    /// The normal equations of the column-scaled system `Ĵ = J D⁻¹`, `r̂ = r / ρ`:
    /// ```text
    /// Â = ĴᵀĴ,  Â[a][b] = Σ_i J[i][a] J[i][b] / (D_a D_b)      b̂ = Ĵᵀr̂,  b̂[a] = Σ_i J[i][a] r_i / (D_a ρ)
    /// ```
    /// an `n × n` symmetric matrix and an `n`-vector. With `D_k ≥ ‖column k‖` and `ρ = ‖r‖`
    /// every entry of both lies in `[−1, 1]`, so nothing overflows however large `J` and `r`
    /// are. Cost `Σ_i nnz(row i)²`: each row adds its own outer product.
    ///
    /// # Panics
    /// If `r.len() != m`, `col_scale.len() != n` or an entry's column is `≥ n` (bugs in the
    /// caller).
    pub fn scaled_normal_equations(
        &self,
        r: &[f64],
        col_scale: &[f64],
        r_scale: f64,
    ) -> (DMatrix<f64>, DVector<f64>) {
        assert_eq!(
            r.len(),
            self.num_rows(),
            "residual vector length differs from Jacobian rows"
        );
        let n = self.num_cols;
        assert_eq!(
            col_scale.len(),
            n,
            "column scale length differs from columns"
        );
        let mut jtj = DMatrix::zeros(n, n);
        let mut jtr = DVector::zeros(n);
        let mut scaled = Vec::new();
        for (row, &ri) in self.rows.iter().zip(r) {
            scaled.clear();
            scaled.extend(row.iter().map(|&(k, v)| (k, v / col_scale[k])));
            let ri = ri / r_scale;
            for &(a, va) in &scaled {
                jtr[a] += va * ri;
                for &(b, vb) in &scaled {
                    if b <= a {
                        jtj[(a, b)] += va * vb;
                    }
                }
            }
        }
        jtj.fill_upper_triangle_with_lower_triangle();
        (jtj, jtr)
    }
}

#[cfg(test)]
mod tests {
    use super::SparseJacobian;
    use approx::assert_relative_eq;
    use nalgebra::{DMatrix, DVector};
    use rand::{RngExt, SeedableRng};
    use rand_chacha::ChaCha8Rng;

    #[test]
    fn normal_equations_match_dense_products() {
        let mut rng = ChaCha8Rng::seed_from_u64(7);
        let (m, n) = (23, 9);
        let mut jac = SparseJacobian::new(m, n);
        for i in 0..m {
            for _ in 0..4 {
                // Repeated columns are allowed and must be summed.
                let k = rng.random_range(0..n / 2);
                jac.push(i, k, rng.random_range(-2.0..2.0));
            }
        }
        let r: Vec<f64> = (0..m).map(|_| rng.random_range(-1.0..1.0)).collect();
        let dense = jac.to_dense();
        let scale: Vec<f64> = (0..n).map(|k| 0.5 + k as f64).collect();
        let (jtj, jtr) = jac.scaled_normal_equations(&r, &scale, 3.0);
        let d_inv =
            DMatrix::from_diagonal(&DVector::from_iterator(n, scale.iter().map(|s| 1.0 / s)));
        let scaled = &dense * &d_inv;
        let expected_jtj = scaled.transpose() * &scaled;
        let expected_jtr = scaled.transpose() * DVector::from_vec(r) / 3.0;
        assert_relative_eq!(jtj.as_slice(), expected_jtj.as_slice(), epsilon = 1e-12);
        assert_relative_eq!(jtr.as_slice(), expected_jtr.as_slice(), epsilon = 1e-12);
        assert_eq!(SparseJacobian::from_dense(&dense).to_dense(), dense);
        let norms = jac.column_norms();
        for (k, c) in norms.iter().enumerate() {
            assert_relative_eq!(*c, dense.column(k).norm(), max_relative = 1e-14);
        }
    }

    #[test]
    fn huge_entries_do_not_overflow() {
        let mut jac = SparseJacobian::new(2, 1);
        jac.push(0, 0, 3e200);
        jac.push(1, 0, 4e200);
        let norms = jac.column_norms();
        assert_relative_eq!(norms[0], 5e200, max_relative = 1e-15);
        let (jtj, jtr) = jac.scaled_normal_equations(&[1e300, 0.0], &norms, 1e300);
        assert_relative_eq!(jtj[(0, 0)], 1.0, max_relative = 1e-15);
        assert_relative_eq!(jtr[0], 0.6, max_relative = 1e-15);
    }

    #[test]
    fn clear_empties_rows_but_keeps_shape() {
        let mut jac = SparseJacobian::from_dense(&DMatrix::from_element(3, 2, 1.0));
        assert_eq!(jac.num_entries(), 6);
        jac.clear();
        assert_eq!(
            (jac.num_rows(), jac.num_cols(), jac.num_entries()),
            (3, 2, 0)
        );
    }
}
