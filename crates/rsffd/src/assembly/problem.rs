//! The assembly as one least-squares problem [RS-FFD, Sect. 4.4, Eq. 22].
//!
//! Parameters: per piece `P` (component or group) its block of `4 n_c` values, the `n_c`
//! control points then the `n_c` twist angles ([`super::component::params_to_block`]), blocks in
//! piece order. Fixed pieces and, with `twist = false`, the twist angles are held out of the
//! solver with [`crate::lm::ParamSubset`].
//!
//! Residuals, in this order ([RS-FFD, Eq. 12–13, 22]; docs/design.md, "Alignment", "Constraints"):
//!
//! ```text
//! alignment, per correspondence set s (n_p sets) and pair k (n_s pairs), 3 rows:
//!     r = w_sk (x̂_a,k − x̂_b,k) · c_s,   w_sk = p where overlap was flagged, else 1,
//!     c_s = 1 (default) or 1/sqrt(n_p n_s) ([`AlignmentScale`])
//! constraints, per free piece, 1 + 4 (n_d − 1) rows:
//!     [`crate::constraints::TimberConstraints::residuals`]                        [Eq. 19–21]
//! ```
//!
//! so `Σ r² = Σ_s c_s² Σ_k w_sk² ‖x̂_a,k − x̂_b,k‖² + ε_cons − floor`. A residual touches one
//! or two pieces; the Jacobian is formed piece by piece on that piece's own `≤ 4 n_c`
//! parameters, exactly ([`JacobianMode::Analytic`]: [`crate::derivative`] for the points and
//! discrete frames, [`crate::constraints::TimberConstraints::jacobian`] for the constraints) or
//! by central differences ([`JacobianMode::Fd`]), never over the whole parameter vector.

use std::sync::Mutex;
use std::time::{Duration, Instant};

use ffdkit_geom::Vec3;
use rayon::prelude::*;

use nalgebra::DMatrix;

use super::component::{Piece, block_to_params};
use crate::constraints::ConstraintParams;
use crate::deform::DeformedModel;
use crate::derivative::ModelDerivative;
use crate::embed::{EmbeddedPoint, embed_point};
use crate::lm::{LeastSquaresProblem, SparseJacobian};

/// Relative central-difference step: `h = FD_STEP · max(1, |x_k|)`.
pub const FD_STEP: f64 = 1e-6;

/// How [`AssemblyProblem`] forms its Jacobian.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum JacobianMode {
    /// Exactly, by the chain rule through the RS-FFD ([`crate::derivative`],
    /// [`crate::constraints::TimberConstraints::jacobian`]). The default.
    #[default]
    Analytic,
    /// By central differences on each piece's own parameters (`2 · 4 n_c` deformations of its
    /// correspondence points and discrete frames): a check of the analytic one.
    Fd,
}

/// How the alignment residuals are scaled.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum AlignmentScale {
    /// `r = w (x̂_a − x̂_b)`: the alignment cost is the sum of squared pair distances over all
    /// pairs (input units²). The default. Even so, with Table 1's literal total-elasticity term
    /// (`total_sigmoid_a = sigmoid_a = 100`) the constrained lengths move by ≤ 0.01 % on the
    /// synthetic boats, where the paper's Table 2 has up to ±0.43 %: the term's slope inside the
    /// band outweighs cm-sized gaps measured in metres (hence the steep default `a_tel`,
    /// [`crate::project::DEFAULT_TOTAL_SIGMOID_A`]: lengths then move by up to 0.27 %). The mean
    /// form below is ~`1/(n_p n_s)` weaker, far below the
    /// constraints' slope where they hold (`a ς(1 − ς)` at `Δ = 0`): on the 6-plank synthetic
    /// boat (seed 1) it took 6 918 iterations (42 s) and moved the planks away from the truth
    /// (RMS 0.044 → 0.086 m), where the sum form took 18 iterations (0.1 s) and came closer
    /// (0.044 → 0.029 m), both with ε_reg down by > 80 %.
    #[default]
    Sum,
    /// `r = w (x̂_a − x̂_b) / sqrt(n_p n_s)`: the cost is the mean over sets of the mean squared
    /// distance, a literal reading of [RS-FFD, Eq. 13].
    Mean,
}

/// One correspondence between two pieces: its pairs embedded in each side's ruled surface.
#[derive(Debug, Clone)]
pub struct PairSet {
    /// Index of the correspondence in the project.
    pub correspondence: usize,
    /// Piece holding the `a` points.
    pub a: usize,
    /// Piece holding the `b` points.
    pub b: usize,
    /// The `a` points embedded in piece `a`, `n_s`.
    pub ea: Vec<EmbeddedPoint>,
    /// The `b` points embedded in piece `b`, `n_s`.
    pub eb: Vec<EmbeddedPoint>,
}

impl PairSet {
    /// Embeds the pairs `(x_a, x_b)` of correspondence `correspondence` in pieces `a` and `b`.
    pub fn new(
        correspondence: usize,
        pieces: &[Piece],
        a: usize,
        b: usize,
        pairs: &[(Vec3, Vec3)],
    ) -> PairSet {
        PairSet {
            correspondence,
            a,
            b,
            ea: pairs
                .iter()
                .map(|(x, _)| embed_point(&pieces[a].ruled, x))
                .collect(),
            eb: pairs
                .iter()
                .map(|(_, y)| embed_point(&pieces[b].ruled, y))
                .collect(),
        }
    }

    /// Number of pairs `n_s`.
    pub fn len(&self) -> usize {
        self.ea.len()
    }

    /// Whether the set has no pairs.
    pub fn is_empty(&self) -> bool {
        self.ea.is_empty()
    }
}

/// The measures of the last residual evaluation.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Evaluation {
    /// `ε_reg` of Eq. 13 without the penalty: `(1/n_p) Σ_s (1/n_s) Σ_k ‖x̂_a,k − x̂_b,k‖`.
    pub mean_distance: f64,
    /// `ε_cons` of Eq. 18 over the free pieces above its floor: `Σ r²` of the constraint
    /// residuals, `ε_cons − Σ_terms w ς(−θ_th)`, so 0 for undeformed timbers, small while
    /// every deviation is within its threshold and steep beyond (0 without constraints). The
    /// floor is a constant of the project (how many terms it has), which Eq. 18 carries along.
    pub constraint_cost: f64,
}

/// Wall-clock time an [`AssemblyProblem`] spent in its residual and Jacobian evaluations.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct CallTimes {
    /// Time in [`LeastSquaresProblem::residuals`].
    pub residuals: Duration,
    /// Residual evaluations.
    pub residual_calls: usize,
    /// Time in [`LeastSquaresProblem::jacobian`].
    pub jacobian: Duration,
    /// Jacobian evaluations.
    pub jacobian_calls: usize,
}

impl std::ops::AddAssign for CallTimes {
    fn add_assign(&mut self, other: CallTimes) {
        self.residuals += other.residuals;
        self.residual_calls += other.residual_calls;
        self.jacobian += other.jacobian;
        self.jacobian_calls += other.jacobian_calls;
    }
}

/// Deformed correspondence points of one piece (per touching set side) and its constraint
/// residuals.
#[derive(Debug, Clone, Default)]
struct PieceEval {
    points: Vec<Vec<Vec3>>,
    constraints: Vec<f64>,
}

/// One derivative column of a piece: its global column and the derivatives of the piece's
/// points (per touching set side) and constraint residuals.
type Column = (usize, PieceEval);

/// Which side of a set a piece holds.
#[derive(Debug, Clone, Copy)]
enum Side {
    A,
    B,
}

/// The assembly residuals for fixed overlap weights (module documentation).
pub struct AssemblyProblem<'a> {
    pieces: &'a [Piece],
    sets: &'a [PairSet],
    /// Per set, per pair: `w_sk` (1 or the penalty `p`).
    weights: Vec<Vec<f64>>,
    constraints: Option<ConstraintParams>,
    twist: bool,
    alignment: AlignmentScale,
    jacobian: JacobianMode,
    /// Per piece: the set sides it holds, `(set, side)`.
    touches: Vec<Vec<(usize, Side)>>,
    /// Per set: the slot of its `a` and `b` side in their pieces' `touches`.
    slots: Vec<(usize, usize)>,
    /// First parameter of each piece's block.
    col0: Vec<usize>,
    /// First alignment row (divided by 3) of each set.
    pair0: Vec<usize>,
    /// First constraint row of each piece (free pieces with constraints only).
    row0: Vec<Option<usize>>,
    num_params: usize,
    num_residuals: usize,
    last: Vec<PieceEval>,
    stats: &'a Mutex<Evaluation>,
    times: CallTimes,
}

impl<'a> AssemblyProblem<'a> {
    /// The problem over `pieces` and `sets` with overlap weights `weights` (per set, per pair),
    /// constraint terms `constraints` (`None`: left out), alignment scaling `alignment` and twist
    /// on or off. Each residual
    /// evaluation stores its [`Evaluation`] in `stats`.
    ///
    /// # Panics
    /// If `weights` does not match `sets` or a set names a piece out of range (bugs in the
    /// caller).
    pub fn new(
        pieces: &'a [Piece],
        sets: &'a [PairSet],
        weights: Vec<Vec<f64>>,
        constraints: Option<ConstraintParams>,
        alignment: AlignmentScale,
        twist: bool,
        stats: &'a Mutex<Evaluation>,
    ) -> Self {
        assert_eq!(weights.len(), sets.len(), "one weight list per set");
        let mut touches = vec![Vec::new(); pieces.len()];
        let mut slots = Vec::with_capacity(sets.len());
        let mut pair0 = Vec::with_capacity(sets.len());
        let mut pairs = 0;
        for (s, set) in sets.iter().enumerate() {
            assert_eq!(weights[s].len(), set.len(), "one weight per pair");
            touches[set.a].push((s, Side::A));
            let sa = touches[set.a].len() - 1;
            touches[set.b].push((s, Side::B));
            let sb = touches[set.b].len() - 1;
            slots.push((sa, sb));
            pair0.push(pairs);
            pairs += set.len();
        }
        let mut col0 = Vec::with_capacity(pieces.len());
        let mut num_params = 0;
        let mut row0 = Vec::with_capacity(pieces.len());
        let mut rows = 3 * pairs;
        for p in pieces {
            col0.push(num_params);
            num_params += 4 * p.num_control_points();
            if constraints.is_some() && !p.fixed {
                row0.push(Some(rows));
                rows += p.constraints.num_residuals();
            } else {
                row0.push(None);
            }
        }
        AssemblyProblem {
            pieces,
            sets,
            weights,
            constraints,
            twist,
            alignment,
            jacobian: JacobianMode::default(),
            touches,
            slots,
            col0,
            pair0,
            row0,
            num_params,
            num_residuals: rows,
            last: vec![PieceEval::default(); pieces.len()],
            stats,
            times: CallTimes::default(),
        }
    }

    /// [`AssemblyProblem::new`] with every overlap weight 1 and the terms `settings` asks for.
    pub fn unweighted(
        pieces: &'a [Piece],
        sets: &'a [PairSet],
        settings: &super::SolveSettings,
        stats: &'a Mutex<Evaluation>,
    ) -> Self {
        let weights = sets.iter().map(|s| vec![1.0; s.len()]).collect();
        let s = settings;
        Self::new(
            pieces,
            sets,
            weights,
            s.constraints,
            s.alignment,
            s.twist,
            stats,
        )
    }

    /// The same problem forming its Jacobian by `mode` (default [`JacobianMode::Analytic`]).
    pub fn with_jacobian(self, mode: JacobianMode) -> Self {
        AssemblyProblem {
            jacobian: mode,
            ..self
        }
    }

    /// The time spent in residual and Jacobian evaluations so far.
    pub fn call_times(&self) -> CallTimes {
        self.times
    }

    /// The full parameter vector of `params` (one block per piece).
    pub fn layout(&self, params: &[crate::deform::Params]) -> Vec<f64> {
        params
            .iter()
            .flat_map(super::component::params_to_block)
            .collect()
    }

    /// The per-piece parameters of the full parameter vector `x` (inverse of
    /// [`AssemblyProblem::layout`]).
    pub fn split(&self, x: &[f64]) -> Vec<crate::deform::Params> {
        (0..self.pieces.len())
            .map(|c| block_to_params(self.block(x, c)))
            .collect()
    }

    /// The indices of the parameters the solver varies: the blocks of free pieces, without
    /// their twist angles when twist is off.
    pub fn free_parameters(&self) -> Vec<usize> {
        let mut free = Vec::new();
        for (c, p) in self.pieces.iter().enumerate() {
            if p.fixed {
                continue;
            }
            let n_c = p.num_control_points();
            let width = if self.twist { 4 * n_c } else { 3 * n_c };
            free.extend(self.col0[c]..self.col0[c] + width);
        }
        free
    }

    fn record(&self, e: Evaluation) {
        *self.stats.lock().unwrap_or_else(|p| p.into_inner()) = e;
    }

    /// The block of piece `c` in `x`.
    fn block<'x>(&self, x: &'x [f64], c: usize) -> &'x [f64] {
        &x[self.col0[c]..self.col0[c] + 4 * self.pieces[c].num_control_points()]
    }

    /// Deforms piece `c`'s correspondence points and measures its constraints at `block`;
    /// `None` where the parameters are invalid (a twist beyond ±π, a degenerate frame).
    fn eval_piece(&self, c: usize, block: &[f64]) -> Option<PieceEval> {
        let piece = &self.pieces[c];
        let model = DeformedModel::new(&piece.ruled, &block_to_params(block)).ok()?;
        let points = self.touches[c]
            .iter()
            .map(|&(s, side)| {
                let set = &self.sets[s];
                let e = match side {
                    Side::A => &set.ea,
                    Side::B => &set.eb,
                };
                e.iter().map(|e| model.point(e)).collect()
            })
            .collect();
        // The residuals' constant floor is left out of the reported cost too (Evaluation).
        let constraints = match (&self.constraints, self.row0[c]) {
            (Some(cp), Some(_)) => {
                let mut r = vec![0.0; piece.constraints.num_residuals()];
                piece
                    .constraints
                    .residuals(&model.discrete_frames(), cp, &mut r);
                r
            }
            _ => Vec::new(),
        };
        Some(PieceEval {
            points,
            constraints,
        })
    }

    /// Number of free columns of piece `c`: `4 n_c`, or `3 n_c` with twist off (0 if fixed).
    fn width(&self, c: usize) -> usize {
        let p = &self.pieces[c];
        match (p.fixed, self.twist) {
            (true, _) => 0,
            (false, true) => 4 * p.num_control_points(),
            (false, false) => 3 * p.num_control_points(),
        }
    }

    /// The derivative columns of piece `c`'s free parameters at `block`, exactly (module
    /// documentation); none where the parameters are invalid.
    fn analytic_columns(&self, c: usize, block: &[f64]) -> Vec<Column> {
        let piece = &self.pieces[c];
        let width = self.width(c);
        if width == 0 {
            return Vec::new();
        }
        let Ok(model) = DeformedModel::new(&piece.ruled, &block_to_params(block)) else {
            return Vec::new();
        };
        let deriv = ModelDerivative::new(&model);
        let mut out: Vec<PieceEval> = vec![PieceEval::default(); width];
        let mut buffer = vec![Vec3::zeros(); deriv.num_columns()];
        for &(s, side) in &self.touches[c] {
            let set = &self.sets[s];
            let e = match side {
                Side::A => &set.ea,
                Side::B => &set.eb,
            };
            out.iter_mut()
                .for_each(|o| o.points.push(Vec::with_capacity(e.len())));
            for ep in e {
                deriv.point(ep, &mut buffer);
                for (o, d) in out.iter_mut().zip(&buffer) {
                    o.points.last_mut().expect("pushed above").push(*d);
                }
            }
        }
        if let (Some(cp), Some(_)) = (&self.constraints, self.row0[c]) {
            let tangents = deriv.discrete_frames();
            let mut dr = DMatrix::zeros(piece.constraints.num_residuals(), width);
            piece
                .constraints
                .jacobian(&model.discrete_frames(), cp, &tangents[..width], &mut dr);
            for (o, col) in out.iter_mut().zip(dr.column_iter()) {
                o.constraints = col.iter().copied().collect();
            }
        }
        out.into_iter()
            .enumerate()
            .map(|(j, e)| (self.col0[c] + j, e))
            .collect()
    }

    /// The derivative columns of piece `c`'s free parameters at `block` by central differences
    /// (one-sided at the edge of the valid region).
    fn fd_columns(&self, c: usize, block: &[f64]) -> Vec<Column> {
        let mut block = block.to_vec();
        (0..self.width(c))
            .filter_map(|j| {
                let v = block[j];
                let h = FD_STEP * v.abs().max(1.0);
                block[j] = v + h;
                let plus = self.eval_piece(c, &block);
                block[j] = v - h;
                let minus = self.eval_piece(c, &block);
                block[j] = v;
                // One-sided at the edge of the valid region (a twist at ±π).
                let base = &self.last[c];
                let (hi, lo, span) = match (plus, minus) {
                    (Some(p), Some(m)) => (p, m, 2.0 * h),
                    (Some(p), None) => (p, base.clone(), h),
                    (None, Some(m)) => (base.clone(), m, h),
                    (None, None) => return None,
                };
                let points = hi
                    .points
                    .iter()
                    .zip(&lo.points)
                    .map(|(a, b)| a.iter().zip(b).map(|(p, q)| (p - q) / span).collect())
                    .collect();
                let constraints = hi
                    .constraints
                    .iter()
                    .zip(&lo.constraints)
                    .map(|(p, q)| (p - q) / span)
                    .collect();
                Some((
                    self.col0[c] + j,
                    PieceEval {
                        points,
                        constraints,
                    },
                ))
            })
            .collect()
    }

    /// The deformed `(a, b)` points of pair `k` of set `s`.
    fn pair_points<'e>(&self, evals: &'e [PieceEval], s: usize, k: usize) -> (&'e Vec3, &'e Vec3) {
        let set = &self.sets[s];
        let (sa, sb) = self.slots[s];
        (&evals[set.a].points[sa][k], &evals[set.b].points[sb][k])
    }

    /// The alignment scale of set `s`: 1, or `1/sqrt(n_p n_s)` ([`AlignmentScale`]).
    fn set_scale(&self, s: usize) -> f64 {
        match self.alignment {
            AlignmentScale::Sum => 1.0,
            AlignmentScale::Mean => 1.0 / ((self.sets.len() * self.sets[s].len()) as f64).sqrt(),
        }
    }
}

impl LeastSquaresProblem for AssemblyProblem<'_> {
    fn num_params(&self) -> usize {
        self.num_params
    }

    fn num_residuals(&self) -> usize {
        self.num_residuals
    }

    fn residuals(&mut self, x: &[f64], r: &mut [f64]) {
        let start = Instant::now();
        self.evaluate(x, r);
        self.times.residuals += start.elapsed();
        self.times.residual_calls += 1;
    }

    fn jacobian(&mut self, x: &[f64], jac: &mut SparseJacobian) {
        let start = Instant::now();
        self.differentiate(x, jac);
        self.times.jacobian += start.elapsed();
        self.times.jacobian_calls += 1;
    }
}

impl AssemblyProblem<'_> {
    /// The residuals at `x` ([`LeastSquaresProblem::residuals`], module documentation).
    fn evaluate(&mut self, x: &[f64], r: &mut [f64]) {
        let evals: Option<Vec<PieceEval>> = (0..self.pieces.len())
            .into_par_iter()
            .map(|c| self.eval_piece(c, self.block(x, c)))
            .collect();
        let Some(evals) = evals else {
            r.fill(f64::NAN);
            self.record(Evaluation {
                mean_distance: f64::NAN,
                constraint_cost: f64::NAN,
            });
            return;
        };
        let mut mean_distance = 0.0;
        for (s, set) in self.sets.iter().enumerate() {
            let scale = self.set_scale(s);
            let mut sum = 0.0;
            for k in 0..set.len() {
                let (xa, xb) = self.pair_points(&evals, s, k);
                let d = xa - xb;
                sum += d.norm();
                let row = 3 * (self.pair0[s] + k);
                let w = self.weights[s][k] * scale;
                r[row..row + 3].copy_from_slice((d * w).as_slice());
            }
            mean_distance += sum / set.len() as f64;
        }
        let mut constraint_cost = 0.0;
        for (c, e) in evals.iter().enumerate() {
            if let Some(row) = self.row0[c] {
                r[row..row + e.constraints.len()].copy_from_slice(&e.constraints);
                constraint_cost += e.constraints.iter().map(|v| v * v).sum::<f64>();
            }
        }
        self.record(Evaluation {
            mean_distance: mean_distance / self.sets.len() as f64,
            constraint_cost,
        });
        self.last = evals;
    }

    /// The Jacobian at `x` ([`LeastSquaresProblem::jacobian`]), piece by piece.
    fn differentiate(&self, x: &[f64], jac: &mut SparseJacobian) {
        let columns: Vec<Vec<Column>> = (0..self.pieces.len())
            .into_par_iter()
            .map(|c| match self.jacobian {
                JacobianMode::Analytic => self.analytic_columns(c, self.block(x, c)),
                JacobianMode::Fd => self.fd_columns(c, self.block(x, c)),
            })
            .collect();
        for (s, set) in self.sets.iter().enumerate() {
            let scale = self.set_scale(s);
            let (sa, sb) = self.slots[s];
            for k in 0..set.len() {
                let w = self.weights[s][k] * scale;
                let row = 3 * (self.pair0[s] + k);
                for d in 0..3 {
                    let entries = jac.row_mut(row + d);
                    for (col, de) in &columns[set.a] {
                        entries.push((*col, w * de.points[sa][k][d]));
                    }
                    for (col, de) in &columns[set.b] {
                        entries.push((*col, -w * de.points[sb][k][d]));
                    }
                }
            }
        }
        for (c, cols) in columns.iter().enumerate() {
            let Some(row) = self.row0[c] else { continue };
            for (col, de) in cols {
                for (i, v) in de.constraints.iter().enumerate() {
                    if *v != 0.0 {
                        jac.push(row + i, *col, *v);
                    }
                }
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::assembly::component::fixtures::side_plank;
    use crate::constraints::sigmoid;
    use crate::lm::central_difference_jacobian;
    use ffdkit_synth::SampleOptions;
    use rand::{RngExt, SeedableRng};
    use rand_chacha::ChaCha8Rng;

    fn piece(name: &str, dy: f64, fixed: bool) -> Piece {
        side_plank(
            name,
            3.0,
            0.1,
            1000.0,
            SampleOptions::default().seed,
            dy,
            fixed,
        )
    }

    /// A group of two side-by-side planks (merged into one piece) shifted by `dy`.
    fn group(dy: f64) -> Piece {
        let members = [("g1", dy), ("g2", dy + 0.4)]
            .iter()
            .map(|&(name, y)| crate::assembly::component::MemberCloud {
                name: name.into(),
                points: piece(name, y, false).points,
                rest: None,
            })
            .collect();
        Piece::new("g", members, false, &crate::fit::FitSettings::default()).unwrap()
    }

    /// Pairs along the seam between a piece at `y0` and the next (0.05 m apart).
    fn seam(y0: f64, n: usize) -> Vec<(Vec3, Vec3)> {
        (0..n)
            .map(|i| {
                let x = -1.2 + 2.4 * i as f64 / (n - 1) as f64;
                (Vec3::new(x, y0, 0.05), Vec3::new(x, y0 + 0.05, 0.06))
            })
            .collect()
    }

    /// Compares the run code's Jacobian (in `mode`) with central differences of the whole
    /// residual vector at a random state away from the rest kink, over the free columns.
    fn check_jacobian(mode: JacobianMode, twist: bool, seed: u64) {
        // A fixed plank, a free one and a free group: sets a–b, b–g and a–g.
        let pieces = vec![piece("a", 0.0, true), piece("b", 0.45, false), group(0.9)];
        let sets = vec![
            PairSet::new(0, &pieces, 0, 1, &seam(0.2, 5)),
            PairSet::new(1, &pieces, 1, 2, &seam(0.65, 6)),
            PairSet::new(2, &pieces, 0, 2, &seam(0.2, 4)),
        ];
        let stats = Mutex::new(Evaluation::default());
        let mut problem = AssemblyProblem::new(
            &pieces,
            &sets,
            vec![vec![1.0, 5.0, 1.0, 5.0, 1.0], vec![1.0; 6], vec![5.0; 4]],
            Some(ConstraintParams::default()),
            AlignmentScale::Mean,
            twist,
            &stats,
        )
        .with_jacobian(mode);
        // Away from the rest state (where |Δ| has its rounded kink) by a random perturbation.
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let rest: Vec<_> = pieces.iter().map(|p| p.ruled.rest_params()).collect();
        let x: Vec<f64> = problem
            .layout(&rest)
            .iter()
            .map(|v| v + rng.random_range(-0.01..0.01))
            .collect();
        let mut r = vec![0.0; problem.num_residuals()];
        problem.residuals(&x, &mut r);
        let mut jac = SparseJacobian::new(problem.num_residuals(), problem.num_params());
        problem.jacobian(&x, &mut jac);
        let run = jac.to_dense();
        let dense = central_difference_jacobian(&mut problem, &x, FD_STEP);
        let free = problem.free_parameters();
        assert_eq!(free.len(), if twist { 32 } else { 24 });
        let mut diff: f64 = 0.0;
        for c in 0..problem.num_params() {
            let column = (run.column(c) - dense.column(c)).amax();
            if free.contains(&c) {
                diff = diff.max(column);
            } else {
                assert_eq!(run.column(c).amax(), 0.0, "column {c} is held fixed");
            }
        }
        let scale = dense.amax();
        assert!(
            diff <= 1e-6 * scale,
            "{mode:?}, twist {twist}: run vs central differences {diff} (scale {scale})"
        );
        // The constraint rows are exercised (not only the alignment).
        let first_constraint = 3 * sets.iter().map(PairSet::len).sum::<usize>();
        let constraint_rows = run.rows(first_constraint, run.nrows() - first_constraint);
        assert!(constraint_rows.amax() > 0.1, "{}", constraint_rows.amax());
    }

    #[test]
    fn analytic_jacobian_matches_central_differences_with_twist() {
        check_jacobian(JacobianMode::Analytic, true, 7);
        check_jacobian(JacobianMode::Analytic, true, 8);
    }

    #[test]
    fn analytic_jacobian_matches_central_differences_without_twist() {
        check_jacobian(JacobianMode::Analytic, false, 9);
    }

    #[test]
    fn blockwise_fd_jacobian_matches_central_differences_of_the_whole_problem() {
        check_jacobian(JacobianMode::Fd, true, 7);
    }

    #[test]
    fn constraint_cost_is_eq18_above_its_floor() {
        // Σ r² = ε_cons − floor, ε_cons of Eq. 18 with the smoothed deviations |Δ|_ε and the
        // floor its value at zero deviation, both summed independently here.
        let pieces = vec![piece("a", 0.0, false), group(0.45)];
        let sets = vec![PairSet::new(0, &pieces, 0, 1, &seam(0.2, 5))];
        let stats = Mutex::new(Evaluation::default());
        let cp = ConstraintParams::default();
        let mut problem = AssemblyProblem::new(
            &pieces,
            &sets,
            vec![vec![1.0; 5]],
            Some(cp),
            AlignmentScale::Sum,
            true,
            &stats,
        );
        let mut rng = ChaCha8Rng::seed_from_u64(3);
        let rest: Vec<_> = pieces.iter().map(|p| p.ruled.rest_params()).collect();
        let x: Vec<f64> = problem
            .layout(&rest)
            .iter()
            .map(|v| v + rng.random_range(-0.05..0.05))
            .collect();
        let mut r = vec![0.0; problem.num_residuals()];
        problem.residuals(&x, &mut r);
        let cost = stats.lock().unwrap().constraint_cost;
        let smooth = |d: f64, th: f64| {
            let eps = crate::constraints::KINK_FRACTION * th;
            (d * d + eps * eps).sqrt() - eps
        };
        let mut expected = 0.0;
        let mut floor = 0.0;
        let mut violated = 0;
        for (p, params) in pieces.iter().zip(problem.split(&x)) {
            let model = DeformedModel::new(&p.ruled, &params).unwrap();
            let dev = p
                .constraints
                .deviations(&model.discrete_frames(), cp.uniform_form);
            let w = &cp.weights;
            let a = cp.sigmoid_a;
            expected += w.total
                * sigmoid(
                    cp.total_a(),
                    smooth(dev.total, cp.total_threshold) - cp.total_threshold,
                );
            floor += w.total * sigmoid(cp.total_a(), -cp.total_threshold);
            violated += usize::from(dev.total > cp.total_threshold);
            for d in &dev.uniform {
                expected +=
                    w.uniform * sigmoid(a, smooth(*d, cp.uniform_threshold) - cp.uniform_threshold);
                floor += w.uniform * sigmoid(a, -cp.uniform_threshold);
                violated += usize::from(*d > cp.uniform_threshold);
            }
            for d in dev.bending.iter().flatten() {
                expected +=
                    w.bending * sigmoid(a, smooth(*d, cp.bending_threshold) - cp.bending_threshold);
                floor += w.bending * sigmoid(a, -cp.bending_threshold);
                violated += usize::from(*d > cp.bending_threshold);
            }
        }
        assert!(violated > 0, "the state must break some thresholds");
        assert!(floor > 0.0 && cost > 0.0);
        assert!(
            (cost - (expected - floor)).abs() <= 1e-12 * expected,
            "Σ r² = {cost}, ε_cons − floor = {}",
            expected - floor
        );
    }
}
