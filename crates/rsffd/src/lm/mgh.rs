//! The eighteen least-squares test problems of MINPACK's test driver [Moré, Garbow & Hillstrom
//! 1981] with their analytic Jacobians, standard starting points and the driver's 53 starts.
//!
//! Each problem minimises `F(x) = Σ_i f_i(x)²` (the form [`super::minimize`] solves). The
//! numbering is MINPACK's (`ssqfcn`, `ssqjac`, `initpt`): 1 linear full rank, 2 linear rank 1,
//! 3 linear rank 1 with zero columns and rows, 4 Rosenbrock, 5 helical valley, 6 Powell singular,
//! 7 Freudenstein–Roth, 8 Bard, 9 Kowalik–Osborne, 10 Meyer, 11 Watson, 12 Box 3-D,
//! 13 Jennrich–Sampson, 14 Brown–Dennis, 15 Chebyquad, 16 Brown almost-linear, 17 Osborne 1,
//! 18 Osborne 2. They serve to test and benchmark the solver; the assembly does not use them.
//!
//! Reference: Moré, Garbow & Hillstrom, "Testing unconstrained optimization software",
//! ACM TOMS 7(1), 1981; MINPACK-1 test driver `lmddrv` (Argonne, 1980).

mod functions;

use nalgebra::DMatrix;

use super::{LeastSquaresProblem, LmOptions, SparseJacobian};

/// `(problem, n, m, tries)` of the MINPACK driver's data file: each problem is started from
/// `x0`, then `10·x0`, `100·x0` for as many tries as listed (53 starts in all).
const DRIVER_DATA: [(usize, usize, usize, u32); 28] = [
    (1, 5, 10, 1),
    (1, 5, 50, 1),
    (2, 5, 10, 1),
    (2, 5, 50, 1),
    (3, 5, 10, 1),
    (3, 5, 50, 1),
    (4, 2, 2, 3),
    (5, 3, 3, 3),
    (6, 4, 4, 3),
    (7, 2, 2, 3),
    (8, 3, 15, 3),
    (9, 4, 11, 3),
    (10, 3, 16, 2),
    (11, 6, 31, 3),
    (11, 9, 31, 3),
    (11, 12, 31, 3),
    (12, 3, 10, 1),
    (13, 2, 10, 1),
    (14, 4, 20, 3),
    (15, 1, 8, 3),
    (15, 8, 8, 1),
    (15, 9, 9, 1),
    (15, 10, 10, 1),
    (16, 10, 10, 3),
    (16, 30, 30, 1),
    (16, 40, 40, 1),
    (17, 5, 33, 1),
    (18, 11, 65, 1),
];

/// One problem of the set at given dimensions.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct MghProblem {
    /// MINPACK's problem number, 1–18.
    pub problem: usize,
    /// Number of parameters.
    pub n: usize,
    /// Number of residuals.
    pub m: usize,
}

/// One start of the driver: a problem and the factor (1, 10 or 100) applied to its standard
/// starting point.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MghStart {
    /// The problem.
    pub problem: MghProblem,
    /// The multiple of the standard starting point.
    pub factor: f64,
}

impl MghStart {
    /// The starting point: `factor · x0`, except Watson (`x0 = 0`) which starts at
    /// `x_j = factor` when `factor ≠ 1` (as MINPACK's `initpt`).
    pub fn x0(&self) -> Vec<f64> {
        let mut x = self.problem.standard_start();
        if self.factor != 1.0 {
            for v in &mut x {
                *v = if self.problem.problem == 11 {
                    self.factor
                } else {
                    *v * self.factor
                };
            }
        }
        x
    }
}

/// The driver's 53 starts, in its order.
pub fn driver_starts() -> Vec<MghStart> {
    DRIVER_DATA
        .iter()
        .flat_map(|&(problem, n, m, tries)| {
            (0..tries).map(move |k| MghStart {
                problem: MghProblem { problem, n, m },
                factor: 10f64.powi(k as i32),
            })
        })
        .collect()
}

impl MghProblem {
    /// The problem's standard starting point `x0` [Moré et al. 1981, §3].
    pub fn standard_start(&self) -> Vec<f64> {
        let n = self.n;
        match self.problem {
            1..=3 => vec![1.0; n],
            4 => vec![-1.2, 1.0],
            5 => vec![-1.0, 0.0, 0.0],
            6 => vec![3.0, -1.0, 0.0, 1.0],
            7 => vec![0.5, -2.0],
            8 => vec![1.0; 3],
            9 => vec![0.25, 0.39, 0.415, 0.39],
            10 => vec![0.02, 4000.0, 250.0],
            11 => vec![0.0; n],
            12 => vec![0.0, 10.0, 20.0],
            13 => vec![0.3, 0.4],
            14 => vec![25.0, 5.0, -5.0, -1.0],
            15 => (1..=n).map(|j| j as f64 / (n + 1) as f64).collect(),
            16 => vec![0.5; n],
            17 => vec![0.5, 1.5, -1.0, 0.01, 0.02],
            18 => vec![1.3, 0.65, 0.65, 0.7, 0.6, 3.0, 5.0, 7.0, 2.0, 4.5, 5.5],
            p => unreachable!("MINPACK problem numbers are 1–18, not {p}"),
        }
    }
}

impl MghStart {
    /// The options of MINPACK's driver (`lmder1`): tolerances `sqrt(ε)` (the defaults) and at
    /// most `100 (n + 1)` residual evaluations, the start's included.
    pub fn driver_options(&self) -> LmOptions {
        LmOptions {
            max_iterations: 100 * (self.problem.n + 1) - 1,
            ..LmOptions::default()
        }
    }
}

impl LeastSquaresProblem for MghProblem {
    fn num_params(&self) -> usize {
        self.n
    }

    fn num_residuals(&self) -> usize {
        self.m
    }

    fn residuals(&mut self, x: &[f64], r: &mut [f64]) {
        functions::residuals(self.problem, x, r);
    }

    fn jacobian(&mut self, x: &[f64], jac: &mut SparseJacobian) {
        let mut dense = DMatrix::zeros(self.m, self.n);
        functions::jacobian(self.problem, x, &mut dense);
        for (i, row) in jac.rows_mut().iter_mut().enumerate() {
            row.extend(
                (0..self.n)
                    .map(|k| (k, dense[(i, k)]))
                    .filter(|(_, v)| *v != 0.0),
            );
        }
    }
}
