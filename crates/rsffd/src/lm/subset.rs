//! Solving for a subset of a problem's parameters, the others held at given values.

use super::{LeastSquaresProblem, SparseJacobian};

/// A view of `inner` in which only the parameters listed in `free` vary; every other parameter
/// keeps its value in `full`. A fixed timber's control points are simply not in the problem.
///
/// The view's parameter `k` is `inner`'s parameter `free[k]`; Jacobian entries of fixed
/// parameters are dropped and the others renumbered.
#[derive(Debug)]
pub struct ParamSubset<'a, P> {
    inner: &'a mut P,
    full: Vec<f64>,
    /// `full` with the current free values scattered in, handed to `inner`.
    work: Vec<f64>,
    free: Vec<usize>,
    /// `column[j] = Some(k)` when `inner`'s parameter `j` is the view's parameter `k`.
    column: Vec<Option<usize>>,
    scratch: SparseJacobian,
}

impl<'a, P: LeastSquaresProblem> ParamSubset<'a, P> {
    /// The view of `inner` with parameters `free` varying and the rest fixed at `full`.
    ///
    /// # Panics
    /// If `full.len() != inner.num_params()`, or `free` repeats an index or holds one out of
    /// range (bugs in the caller).
    pub fn new(inner: &'a mut P, full: Vec<f64>, free: Vec<usize>) -> Self {
        let n = inner.num_params();
        assert_eq!(
            full.len(),
            n,
            "full parameter vector length differs from num_params"
        );
        let mut column = vec![None; n];
        for (k, &j) in free.iter().enumerate() {
            assert!(j < n, "free parameter {j} out of range 0..{n}");
            assert!(column[j].is_none(), "free parameter {j} listed twice");
            column[j] = Some(k);
        }
        let scratch = SparseJacobian::new(inner.num_residuals(), n);
        let work = full.clone();
        Self {
            inner,
            full,
            work,
            free,
            column,
            scratch,
        }
    }

    /// The view's starting point: the free parameters' values in `full`.
    pub fn initial(&self) -> Vec<f64> {
        self.free.iter().map(|&j| self.full[j]).collect()
    }

    /// The full parameter vector with the free parameters set to `x` (length `free.len()`).
    pub fn expand(&self, x: &[f64]) -> Vec<f64> {
        let mut full = self.full.clone();
        scatter(&self.free, x, &mut full);
        full
    }
}

fn scatter(free: &[usize], x: &[f64], full: &mut [f64]) {
    assert_eq!(
        x.len(),
        free.len(),
        "subset parameter vector has the wrong length"
    );
    for (&j, &v) in free.iter().zip(x) {
        full[j] = v;
    }
}

impl<P: LeastSquaresProblem> LeastSquaresProblem for ParamSubset<'_, P> {
    fn num_params(&self) -> usize {
        self.free.len()
    }

    fn num_residuals(&self) -> usize {
        self.inner.num_residuals()
    }

    fn residuals(&mut self, x: &[f64], r: &mut [f64]) {
        scatter(&self.free, x, &mut self.work);
        self.inner.residuals(&self.work, r);
    }

    fn jacobian(&mut self, x: &[f64], jac: &mut SparseJacobian) {
        scatter(&self.free, x, &mut self.work);
        self.scratch.clear();
        self.inner.jacobian(&self.work, &mut self.scratch);
        jac.clear();
        for (i, row) in jac.rows_mut().iter_mut().enumerate() {
            row.extend(
                self.scratch
                    .row(i)
                    .iter()
                    .filter_map(|&(j, v)| self.column[j].map(|k| (k, v))),
            );
        }
    }
}
