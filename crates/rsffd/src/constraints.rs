//! The physical constraints on a timber's deformation [RS-FFD, Sect. 4.2–4.3,
//! Eq. 14–21]: total elasticity, uniform elasticity and bending, each turned into least-squares
//! residuals through a sigmoid.
//!
//! A timber's state is its `n_d` discrete directrix points `c_j` with their frames `L_j`
//! ([`FramePoint`]: the Matrix3's ROWS are `l1, l2, l3`, the paper's `L` of Eq. 6). The rest state
//! is measured once ([`TimberConstraints::new`]); every current state is compared with it:
//! ```text
//! ξ  = Σ_j ‖c_j − c_{j+1}‖                         Δξ   = |ξ/ξ̃ − 1|              (Eq. 14)
//! ζ_j = ‖c_j − c_{j+1}‖ / ξ                         Δζ_j = |ζ_j/ζ̃_j − 1|          (Eq. 15, relative)
//!                                                   Δζ_j = |ζ_j − ζ̃_j|            (paper, absolute)
//! L_j L_{j+1}ᵀ = R_3(θ_{j,3}) R_2(θ_{j,2}) R_1(θ_{j,1})   Δθ_{j,l} = |θ_{j,l} − θ̃_{j,l}|   (Eq. 16–17)
//! f_tel = ς_a(Δξ − ξ_th)   f_uel = Σ_j ς_a(Δζ_j − ζ_th)   f_bnd = Σ_{j,l} ς_a(Δθ_{j,l} − θ_th)
//! ε_cons = w_tel f_tel + w_uel f_uel + w_bnd f_bnd                                 (Eq. 18–21)
//! ```
//! with `ς_a(x) = 1/(1 + e^(−ax))`; `f_tel` may have its own steepness `a_tel`
//! ([`ConstraintParams::total_a`], an ffdkit extension). Each sigmoid term is one least-squares
//! residual, its constant floor `ς_a(−th)` left out and `|Δ|` rounded off at zero, so that the
//! sum of squared residuals plus the floor is `ε_cons` with smoothed deviations
//! ([`TimberConstraints::residuals`]); [`TimberConstraints::jacobian`] is its exact derivative.
//!
//! Bending: Eq. 17 writes `(L_j)ᵀ L_{j+1}`. With `L`'s rows being the basis vectors (Eq. 6), the
//! rotation of Eq. 16 about frame `j`'s own axes is `L_j L_{j+1}ᵀ` (entry `(a, b) = l_{j,a}·l_{j+1,b}`)
//! — the paper's formula read with the basis vectors as columns. Unlike the world-frame product
//! `L_jᵀ L_{j+1}`, it does not change when the whole timber moves rigidly, so a rigid move costs
//! nothing (`tests/constraints.rs`). Angle differences are wrapped to `(−π, π]`.
//!
//! References: "[RS-FFD, Eq. N]" is "Virtual Restoration of Ancient Wooden Ships Through
//! Non-rigid 3D Shape Assembly with Ruled-Surface FFD" (docs/design.md lists both papers).

use ffdkit_geom::Vec3;
use nalgebra::{DMatrix, Matrix3};

use crate::RsffdError;
use crate::euler::{euler_321, euler_derivative, wrap_angle};

/// A discrete directrix point `c_j` and its frame `L_j`, whose ROWS are `l1` (tangent), `l2`
/// (generator), `l3 = l1 × l2` [RS-FFD, Eq. 6].
pub type FramePoint = (Vec3, Matrix3<f64>);

/// Smoothing of the deviations' kink at zero, as a fraction of each threshold (see
/// [`TimberConstraints::residuals`]).
pub const KINK_FRACTION: f64 = 0.02;

/// The weights `w_tel, w_uel, w_bnd` of Eq. 18 (dimensionless; Table 1: all 1). In a project file:
/// `weights = { total = 1.0, uniform = 1.0, bending = 1.0 }`.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct ConstraintWeights {
    /// `w_tel`, total elasticity.
    pub total: f64,
    /// `w_uel`, uniform elasticity.
    pub uniform: f64,
    /// `w_bnd`, bending.
    pub bending: f64,
}

impl Default for ConstraintWeights {
    fn default() -> Self {
        Self {
            total: 1.0,
            uniform: 1.0,
            bending: 1.0,
        }
    }
}

/// How the local length change `Δζ_j` is measured.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum UniformForm {
    /// `Δζ_j = |ζ_j/ζ̃_j − 1|`, a relative change (docs/design.md; the default, as the 5 % threshold
    /// only makes sense relative to the segment).
    #[default]
    Relative,
    /// `Δζ_j = |ζ_j − ζ̃_j|`, the paper's literal difference of length fractions.
    Absolute,
}

/// Thresholds, sigmoid steepness and weights of the constraint terms (Table 1 defaults:
/// `ξ_th = 0.005`, `ζ_th = 0.05`, `θ_th = 0.05` rad, `a = 100`, weights 1).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ConstraintParams {
    /// `ξ_th`, allowed relative change of the directrix length (dimensionless).
    pub total_threshold: f64,
    /// `ζ_th`, allowed local length change (dimensionless).
    pub uniform_threshold: f64,
    /// `θ_th`, allowed change of each Euler angle between adjacent frames (radians).
    pub bending_threshold: f64,
    /// `a` in `ς_a(x) = 1/(1 + e^(−ax))`.
    pub sigmoid_a: f64,
    /// The steepness of the total-elasticity term alone, `a_tel` in `f_tel = ς_(a_tel)(Δξ − ξ_th)`
    /// (an ffdkit extension); `None` uses [`ConstraintParams::sigmoid_a`], the paper's literal
    /// form. See [`ConstraintParams::total_a`].
    pub total_sigmoid_a: Option<f64>,
    /// The weights of Eq. 18.
    pub weights: ConstraintWeights,
    /// How `Δζ_j` is measured.
    pub uniform_form: UniformForm,
}

impl Default for ConstraintParams {
    fn default() -> Self {
        Self {
            total_threshold: 0.005,
            uniform_threshold: 0.05,
            bending_threshold: 0.05,
            sigmoid_a: 100.0,
            total_sigmoid_a: None,
            weights: ConstraintWeights::default(),
            uniform_form: UniformForm::Relative,
        }
    }
}

impl ConstraintParams {
    /// The steepness of the total-elasticity term: `total_sigmoid_a`, else `sigmoid_a`.
    ///
    /// Why a separate one: with Table 1's `a = 100` and `ξ_th = 0.005`, `a ξ_th = 0.5`, so
    /// `ς_a(Δξ − ξ_th)` is no threshold but a nearly linear penalty inside the band (slope
    /// `a ς(1 − ς) ≈ 24` at `Δξ = 0.002`); in metres it outweighs the alignment and holds every
    /// length at its scanned value (≤ 0.01 % change on the synthetic boats), so stretches within
    /// the band are never undone. The uniform and bending terms have `a·th = 5` and stay as they
    /// are. A steep `a_tel` (e.g. 10 000: `a_tel ξ_th = 50`) makes the term flat
    /// (`ς < 10⁻⁴`) below 80 % of `ξ_th` and a wall above it.
    pub fn total_a(&self) -> f64 {
        self.total_sigmoid_a.unwrap_or(self.sigmoid_a)
    }
}

/// `ς_a(x) = 1/(1 + e^(−ax))` [RS-FFD, Sect. 4.3], evaluated without overflow for any
/// `a·x`.
pub fn sigmoid(a: f64, x: f64) -> f64 {
    let z = a * x;
    if z >= 0.0 {
        1.0 / (1.0 + (-z).exp())
    } else {
        let e = z.exp();
        e / (1.0 + e)
    }
}

/// The deviations of a current state from the rest state: `Δξ`, `Δζ_j` (`n_d − 1`) and
/// `Δθ_{j,l}` (`n_d − 1` triples, `l = 1, 2, 3`).
#[derive(Debug, Clone, PartialEq)]
pub struct Deviations {
    /// `Δξ` (Eq. 14).
    pub total: f64,
    /// `Δζ_j` per segment (Eq. 15).
    pub uniform: Vec<f64>,
    /// `Δθ_{j,l}` per pair of adjacent frames, radians (Eq. 16–17).
    pub bending: Vec<[f64; 3]>,
}

/// The constraint terms of one timber, summed over timbers with
/// [`ConstraintSummary::accumulate`].
#[derive(Debug, Clone, Copy, PartialEq, Default, serde::Serialize)]
pub struct ConstraintSummary {
    /// `f_tel` (Eq. 19), unweighted.
    pub f_tel: f64,
    /// `f_uel` (Eq. 20), unweighted.
    pub f_uel: f64,
    /// `f_bnd` (Eq. 21), unweighted.
    pub f_bnd: f64,
    /// `ε_cons = w_tel f_tel + w_uel f_uel + w_bnd f_bnd` (Eq. 18) of the literal deviations
    /// (the residuals' `Σ r² + floor` is the same with the smoothed `|Δ|_ε`).
    pub cost: f64,
    /// Largest `Δξ`.
    pub max_total: f64,
    /// Largest `Δζ_j`.
    pub max_uniform: f64,
    /// Largest `Δθ_{j,l}` (radians).
    pub max_bending: f64,
    /// Number of timbers with `Δξ > ξ_th`.
    pub total_violations: usize,
    /// Number of segments with `Δζ_j > ζ_th`.
    pub uniform_violations: usize,
    /// Number of angles with `Δθ_{j,l} > θ_th`.
    pub bending_violations: usize,
}

impl ConstraintSummary {
    /// Adds another timber's terms: sums the `f`s, costs and counts, keeps the largest deviations.
    pub fn accumulate(&mut self, other: &ConstraintSummary) {
        self.f_tel += other.f_tel;
        self.f_uel += other.f_uel;
        self.f_bnd += other.f_bnd;
        self.cost += other.cost;
        self.max_total = self.max_total.max(other.max_total);
        self.max_uniform = self.max_uniform.max(other.max_uniform);
        self.max_bending = self.max_bending.max(other.max_bending);
        self.total_violations += other.total_violations;
        self.uniform_violations += other.uniform_violations;
        self.bending_violations += other.bending_violations;
    }

    /// Whether any threshold is exceeded.
    pub fn violated(&self) -> bool {
        self.total_violations + self.uniform_violations + self.bending_violations > 0
    }
}

/// Segment vectors `e_j = c_{j+1} − c_j`, their lengths and the total length `ξ`.
fn segments(state: &[FramePoint]) -> (Vec<Vec3>, Vec<f64>, f64) {
    let e: Vec<Vec3> = state.windows(2).map(|w| w[1].0 - w[0].0).collect();
    let s: Vec<f64> = e.iter().map(|v| v.norm()).collect();
    let xi = s.iter().sum();
    (e, s, xi)
}

/// `L_j L_{j+1}ᵀ`, the rotation from frame `j` to frame `j + 1` in frame `j`'s coordinates.
fn relative_rotation(a: &Matrix3<f64>, b: &Matrix3<f64>) -> Matrix3<f64> {
    a * b.transpose()
}

/// The rest-state measures of one timber, precomputed once; compare current states with
/// [`TimberConstraints::residuals`], [`TimberConstraints::jacobian`],
/// [`TimberConstraints::summary`].
///
/// Residual layout (`1 + 4 (n_d − 1)` rows): the total-elasticity term, then the `n_d − 1`
/// uniform-elasticity terms, then for each segment `j` its three bending terms `l = 1, 2, 3`.
///
/// ```
/// use ffdkit_geom::Vec3;
/// use ffdkit_rsffd::constraints::{ConstraintParams, KINK_FRACTION, TimberConstraints, sigmoid};
/// use nalgebra::Matrix3;
///
/// // A straight timber of 4 m, stretched by 1 %: Δξ = 0.01 exceeds ξ_th = 0.005.
/// let rest: Vec<_> = (0..5).map(|j| (Vec3::new(j as f64, 0.0, 0.0), Matrix3::identity())).collect();
/// let stretched: Vec<_> = rest.iter().map(|(c, l)| (c * 1.01, *l)).collect();
/// let tc = TimberConstraints::new(&rest).unwrap();
/// let p = ConstraintParams::default();
/// let s = tc.summary(&stretched, &p);
/// assert_eq!(s.total_violations, 1);
/// assert!((s.f_tel - sigmoid(p.sigmoid_a, 0.01 - p.total_threshold)).abs() < 1e-9);
/// // The total residual: r² = ς_a(|Δξ|_ε − ξ_th) − ς_a(−ξ_th), |Δ|_ε = sqrt(Δ² + ε²) − ε.
/// let mut r = vec![0.0; tc.num_residuals()];
/// tc.residuals(&stretched, &p, &mut r);
/// let eps = KINK_FRACTION * p.total_threshold;
/// let q = (0.01f64.powi(2) + eps * eps).sqrt() - eps;
/// let (a, th) = (p.sigmoid_a, p.total_threshold);
/// assert!((r[0] * r[0] - (sigmoid(a, q - th) - sigmoid(a, -th))).abs() < 1e-9);
/// ```
#[derive(Debug, Clone, PartialEq)]
pub struct TimberConstraints {
    rest_length: f64,
    rest_fractions: Vec<f64>,
    rest_angles: Vec<[f64; 3]>,
}

impl TimberConstraints {
    /// Measures the rest state `rest` (`n_d ≥ 2` points and frames): `ξ̃`, `ζ̃_j`, `θ̃_{j,l}`.
    ///
    /// # Errors
    /// [`RsffdError::DegenerateRest`] if there are fewer than two points, a value is not finite,
    /// or two adjacent points coincide.
    pub fn new(rest: &[FramePoint]) -> Result<Self, RsffdError> {
        if rest.len() < 2 {
            return Err(RsffdError::DegenerateRest {
                point: rest.len(),
                message: "at least two discrete points are needed".into(),
            });
        }
        if let Some(j) = rest
            .iter()
            .position(|(c, l)| !c.iter().chain(l.iter()).all(|v| v.is_finite()))
        {
            return Err(RsffdError::DegenerateRest {
                point: j,
                message: "the point or its frame is not finite".into(),
            });
        }
        let (_, s, xi) = segments(rest);
        if let Some(j) = s.iter().position(|&sj| !sj.is_normal()) {
            return Err(RsffdError::DegenerateRest {
                point: j,
                message: "it coincides with the next discrete point".into(),
            });
        }
        Ok(Self {
            rest_length: xi,
            rest_fractions: s.iter().map(|sj| sj / xi).collect(),
            rest_angles: rest
                .windows(2)
                .map(|w| euler_321(&relative_rotation(&w[0].1, &w[1].1)))
                .collect(),
        })
    }

    /// Number of discrete points `n_d`.
    pub fn num_points(&self) -> usize {
        self.rest_fractions.len() + 1
    }

    /// Number of residuals, `1 + 4 (n_d − 1)`.
    pub fn num_residuals(&self) -> usize {
        1 + 4 * self.rest_fractions.len()
    }

    /// The rest length `ξ̃` (input units).
    pub fn rest_length(&self) -> f64 {
        self.rest_length
    }

    fn check_len(&self, current: &[FramePoint]) {
        assert_eq!(
            current.len(),
            self.num_points(),
            "current state has a different number of points"
        );
    }

    /// The signed quantities whose absolute values are the deviations: `ξ/ξ̃ − 1`, `ζ_j/ζ̃_j − 1`
    /// (or `ζ_j − ζ̃_j`) and the wrapped `θ − θ̃`.
    pub(crate) fn signed(
        &self,
        current: &[FramePoint],
        form: UniformForm,
    ) -> (f64, Vec<f64>, Vec<[f64; 3]>) {
        self.check_len(current);
        let (_, s, xi) = segments(current);
        let total = xi / self.rest_length - 1.0;
        let uniform = s
            .iter()
            .zip(&self.rest_fractions)
            .map(|(sj, rest)| match form {
                UniformForm::Relative => sj / xi / rest - 1.0,
                UniformForm::Absolute => sj / xi - rest,
            })
            .collect();
        let bending = current
            .windows(2)
            .zip(&self.rest_angles)
            .map(|(w, rest)| {
                let theta = euler_321(&relative_rotation(&w[0].1, &w[1].1));
                [0, 1, 2].map(|l| wrap_angle(theta[l] - rest[l]))
            })
            .collect();
        (total, uniform, bending)
    }

    /// `Δξ`, `Δζ_j`, `Δθ_{j,l}` of `current` (same number of points as the rest state).
    pub fn deviations(&self, current: &[FramePoint], form: UniformForm) -> Deviations {
        let (total, uniform, bending) = self.signed(current, form);
        Deviations {
            total: total.abs(),
            uniform: uniform.iter().map(|v| v.abs()).collect(),
            bending: bending.iter().map(|b| b.map(f64::abs)).collect(),
        }
    }

    /// The `1 + 4 (n_d − 1)` residuals of `current`, written to `out`, and the constant floor
    /// they leave out, so that `Σ r² + floor` is `ε_cons` of Eq. 18 with smoothed deviations:
    ///
    /// ```text
    /// q = |Δ|_ε = sqrt(Δ² + ε²) − ε,   ε = KINK_FRACTION · th
    /// r = sqrt(w (ς_a(q − th) − ς_a(−th))) = sqrt(w ς_a(q − th) ς_a(th) (1 − e^(−a q)))
    /// floor = Σ_terms w ς_a(−th)
    /// ```
    ///
    /// with `a = a_tel` ([`ConstraintParams::total_a`]) for the total term, `sigmoid_a`
    /// otherwise. Two departures from the literal `sqrt(w ς_a(Δ − th))`, neither of which moves
    /// the minimiser beyond the smoothing:
    /// - **The constant floor `ς_a(−th)` is left out of the residual.** It is large (0.38 for the
    ///   total term at Table 1's `a·th = 0.5`), so the literal residuals are far from zero where
    ///   the constraints hold; Gauss–Newton drops the `r ∇²r` curvature of such large residuals
    ///   and crawled (9 433 iterations on a 6-plank boat). Without the floor the residual is about
    ///   `sqrt(w ς' q)`, linear in `|Δ|` near zero, which Gauss–Newton models exactly.
    /// - **The kink of `|Δ|` at zero is rounded off.** The scanned state has every `Δ = 0`
    ///   exactly, where `|Δ|` has no derivative: a Gauss–Newton model sees no cost in any
    ///   non-rigid move, proposes one, and every such step is rejected by the first-order rise of
    ///   `|Δ|`, so the solver stalls at the start (found on a two-plank test). `|Δ|_ε` rises
    ///   quadratically within `ε` of zero and is `|Δ| − ε` to within `ε²/(2|Δ|)` beyond.
    ///
    /// # Panics
    /// If `current` or `out` has the wrong length (bugs in the caller).
    pub fn residuals(
        &self,
        current: &[FramePoint],
        params: &ConstraintParams,
        out: &mut [f64],
    ) -> f64 {
        assert_eq!(
            out.len(),
            self.num_residuals(),
            "residual slice has the wrong length"
        );
        let mut floor = 0.0;
        self.terms(current, params, |i, t| {
            out[i] = t.value;
            floor += t.floor;
        });
        floor
    }

    /// The derivatives of [`TimberConstraints::residuals`] along state tangents: column `k` of
    /// `out` (`num_residuals × tangents.len()`, overwritten) is `Σ_s ∂r/∂state_s · t_k[s]` for
    /// the tangent `t_k = tangents[k]` (per discrete point `(∂c_j, ∂L_j)`). Unit tangents give
    /// the Jacobian with respect to the points and frames themselves; a parameterisation's
    /// derivatives ([`crate::derivative::ModelDerivative::discrete_frames`]) give the chain rule:
    ///
    /// ```text
    /// ∂r/∂Δ                     from the residual's formula (0 at Δ = 0, the kink of |Δ|_ε's root)
    /// ∂ξ = Σ_j u_j · (∂c_{j+1} − ∂c_j),   ∂s_j = u_j · (∂c_{j+1} − ∂c_j)     [Eq. 14]
    /// ∂Δξ = ∂ξ / ξ̃,   ∂ζ_j = ∂s_j/ξ − s_j ∂ξ/ξ²  (relative form: ∂Δζ_j = ∂ζ_j / ζ̃_j)   [Eq. 15]
    /// ∂M = ∂L_j L_{j+1}ᵀ + L_j ∂L_{j+1}ᵀ,   ∂Δθ_{j,l} = Σ_ab ∂θ_l/∂M_ab ∂M_ab     [Eq. 16–17]
    /// ```
    ///
    /// # Panics
    /// If `current`, a tangent or `out` has the wrong shape (bugs in the caller).
    pub fn jacobian(
        &self,
        current: &[FramePoint],
        params: &ConstraintParams,
        tangents: &[Vec<FramePoint>],
        out: &mut DMatrix<f64>,
    ) {
        assert_eq!(
            out.shape(),
            (self.num_residuals(), tangents.len()),
            "one row per residual, one column per tangent"
        );
        let mut slope = vec![0.0; self.num_residuals()];
        self.terms(current, params, |i, t| slope[i] = t.slope);
        let (e, s, xi) = segments(current);
        let n = s.len();
        let units: Vec<Vec3> = e.iter().zip(&s).map(|(ej, sj)| ej / *sj).collect();
        let rotations: Vec<Matrix3<f64>> = current
            .windows(2)
            .map(|w| relative_rotation(&w[0].1, &w[1].1))
            .collect();
        for (k, t) in tangents.iter().enumerate() {
            assert_eq!(t.len(), n + 1, "one tangent entry per discrete point");
            let mut col = out.column_mut(k);
            let ds: Vec<f64> = (0..n)
                .map(|j| units[j].dot(&(t[j + 1].0 - t[j].0)))
                .collect();
            let dxi: f64 = ds.iter().sum();
            col[0] = slope[0] * dxi / self.rest_length;
            for j in 0..n {
                let dzeta = ds[j] / xi - s[j] * dxi / (xi * xi);
                let scale = match params.uniform_form {
                    UniformForm::Relative => 1.0 / self.rest_fractions[j],
                    UniformForm::Absolute => 1.0,
                };
                col[1 + j] = slope[1 + j] * dzeta * scale;
            }
            for j in 0..n {
                let (lj, lk) = (&current[j].1, &current[j + 1].1);
                let dm = t[j].1 * lk.transpose() + lj * t[j + 1].1.transpose();
                for l in 0..3 {
                    let i = 1 + n + 3 * j + l;
                    col[i] = slope[i] * euler_derivative(&rotations[j], &dm, l);
                }
            }
        }
    }

    /// Calls `f(row, term)` for every residual row of `current` (layout in the type's
    /// documentation).
    fn terms(
        &self,
        current: &[FramePoint],
        params: &ConstraintParams,
        mut f: impl FnMut(usize, Term),
    ) {
        let (total, uniform, bending) = self.signed(current, params.uniform_form);
        let (a, w) = (params.sigmoid_a, &params.weights);
        f(
            0,
            Term::new(w.total, params.total_a(), params.total_threshold, total),
        );
        let n = uniform.len();
        for (j, d) in uniform.iter().enumerate() {
            f(1 + j, Term::new(w.uniform, a, params.uniform_threshold, *d));
        }
        for (i, d) in bending.iter().flatten().enumerate() {
            f(
                1 + n + i,
                Term::new(w.bending, a, params.bending_threshold, *d),
            );
        }
    }

    /// The constraint terms of `current`: `f_tel`, `f_uel`, `f_bnd`, `ε_cons`, the largest
    /// deviations and the number of violated thresholds.
    pub fn summary(&self, current: &[FramePoint], params: &ConstraintParams) -> ConstraintSummary {
        let dev = self.deviations(current, params.uniform_form);
        let a = params.sigmoid_a;
        let term = |d: f64, th: f64| sigmoid(a, d - th);
        let angles = || dev.bending.iter().flatten().copied();
        let f_tel = sigmoid(params.total_a(), dev.total - params.total_threshold);
        let f_uel = dev
            .uniform
            .iter()
            .map(|&d| term(d, params.uniform_threshold))
            .sum();
        let f_bnd = angles().map(|d| term(d, params.bending_threshold)).sum();
        let w = &params.weights;
        ConstraintSummary {
            f_tel,
            f_uel,
            f_bnd,
            cost: w.total * f_tel + w.uniform * f_uel + w.bending * f_bnd,
            max_total: dev.total,
            max_uniform: dev.uniform.iter().copied().fold(0.0, f64::max),
            max_bending: angles().fold(0.0, f64::max),
            total_violations: usize::from(dev.total > params.total_threshold),
            uniform_violations: dev
                .uniform
                .iter()
                .filter(|&&d| d > params.uniform_threshold)
                .count(),
            bending_violations: angles().filter(|&d| d > params.bending_threshold).count(),
        }
    }
}

/// One constraint term as a least-squares residual ([`TimberConstraints::residuals`]).
#[derive(Debug, Clone, Copy)]
struct Term {
    /// `r = sqrt(w ς_a(q − th) ς_a(th) (1 − e^(−a q)))`.
    value: f64,
    /// `∂r/∂Δ`.
    slope: f64,
    /// `w ς_a(−th)`.
    floor: f64,
}

impl Term {
    /// The term of weight `w`, steepness `a` and threshold `th` at the signed deviation `delta`:
    ///
    /// ```text
    /// G(q) = ς_a(q − th) ς_a(th) (1 − e^(−a q)),   r = sqrt(w G)
    /// G'(q) = a ς_a(th) [ς_a(q − th) (1 − ς_a(q − th)) (1 − e^(−a q)) + ς_a(q − th) e^(−a q)]
    /// ∂r/∂Δ = sqrt(w) G'(q) q'(Δ) / (2 sqrt(G)),   q' = Δ / sqrt(Δ² + ε²)
    /// ```
    ///
    /// `r` behaves like `c |Δ|` at zero, so the slope there is the subgradient 0.
    fn new(w: f64, a: f64, th: f64, delta: f64) -> Term {
        let eps = KINK_FRACTION * th;
        let (q, dq) = if eps > 0.0 {
            let root = (delta * delta + eps * eps).sqrt();
            (root - eps, delta / root)
        } else {
            (delta.abs(), delta.signum())
        };
        let sig = sigmoid(a, q - th);
        let rise = -(-a * q).exp_m1();
        let g = sig * sigmoid(a, th) * rise;
        let value = (w * g).sqrt();
        let slope = if g > 0.0 {
            let dg = a * sigmoid(a, th) * sig * ((1.0 - sig) * rise + (-a * q).exp());
            w.sqrt() * dg * dq / (2.0 * g.sqrt())
        } else {
            0.0
        };
        Term {
            value,
            slope,
            floor: w * sigmoid(a, -th),
        }
    }
}
