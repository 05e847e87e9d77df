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
//! ([`ConstraintParams::total_a`], an ffdkit extension). Each sigmoid term is one residual `sqrt(w ς_a(Δ − th))`, so
//! the sum of squared residuals is `ε_cons` (DESIGN.md, "Constraints").
//!
//! Bending: Eq. 17 writes `(L_j)ᵀ L_{j+1}`. With `L`'s rows being the basis vectors (Eq. 6), the
//! rotation of Eq. 16 about frame `j`'s own axes is `L_j L_{j+1}ᵀ` (entry `(a, b) = l_{j,a}·l_{j+1,b}`)
//! — the paper's formula read with the basis vectors as columns. Unlike the world-frame product
//! `L_jᵀ L_{j+1}`, it does not change when the whole timber moves rigidly, so a rigid move costs
//! nothing (`tests/constraints.rs`). Angle differences are wrapped to `(−π, π]`.
//!
//! References: "[RS-FFD, Eq. N]" is seed 000, "Virtual Restoration of Ancient Wooden Ships Through
//! Non-rigid 3D Shape Assembly with Ruled-Surface FFD" (`shared/seeds/000_*.txt`).

use ffdkit_geom::Vec3;
use nalgebra::Matrix3;

use crate::RsffdError;

/// A discrete directrix point `c_j` and its frame `L_j`, whose ROWS are `l1` (tangent), `l2`
/// (generator), `l3 = l1 × l2` [RS-FFD, Eq. 6].
pub type FramePoint = (Vec3, Matrix3<f64>);

/// Number of state entries per discrete point in [`TimberConstraints::jacobian`]'s columns: the
/// point `c_j` (3) then the frame `L_j` row-major (9). Column `12 j + k` is `c_j[k]` for `k < 3`
/// and `L_j[(k − 3) / 3][(k − 3) % 3]` otherwise.
pub const STATE_PER_POINT: usize = 12;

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
    /// `Δζ_j = |ζ_j/ζ̃_j − 1|`, a relative change (DESIGN.md; the default, as the 5 % threshold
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

/// The residual `sqrt(w · ς_a(x))` and its derivative `d/dx = sqrt(w) · a · sqrt(ς)(1 − ς) / 2`,
/// finite for every finite or infinite `a·x` (`sqrt(ς)` is formed directly, so it does not
/// underflow before `ς` does).
pub fn sigmoid_residual(w: f64, a: f64, x: f64) -> (f64, f64) {
    let z = a * x;
    let sqrt_sig = if z >= 0.0 {
        1.0 / (1.0 + (-z).exp()).sqrt()
    } else {
        (0.5 * z).exp() / (1.0 + z.exp()).sqrt()
    };
    let one_minus = sigmoid(a, -x);
    let sw = w.sqrt();
    (sw * sqrt_sig, sw * a * sqrt_sig * one_minus / 2.0)
}

/// The 3-2-1 Euler angles `[θ1, θ2, θ3]` of a rotation `m = R_3(θ3) R_2(θ2) R_1(θ1)`, where
/// `R_k(θ)` turns by `θ` about the `k`-th coordinate axis [RS-FFD, Eq. 16]:
/// ```text
/// θ1 = atan2(m21, m22) ∈ (−π, π]     θ2 = −asin(m20) ∈ [−π/2, π/2]     θ3 = atan2(m10, m00) ∈ (−π, π]
/// ```
pub fn euler_321(m: &Matrix3<f64>) -> [f64; 3] {
    [
        m[(2, 1)].atan2(m[(2, 2)]),
        -m[(2, 0)].clamp(-1.0, 1.0).asin(),
        m[(1, 0)].atan2(m[(0, 0)]),
    ]
}

/// The rotation `R_3(θ3) R_2(θ2) R_1(θ1)` of the angles `[θ1, θ2, θ3]` (inverse of [`euler_321`]
/// for `θ2 ∈ (−π/2, π/2)`).
pub fn rotation_321(theta: [f64; 3]) -> Matrix3<f64> {
    let (s1, c1) = theta[0].sin_cos();
    let (s2, c2) = theta[1].sin_cos();
    let (s3, c3) = theta[2].sin_cos();
    let r1 = Matrix3::new(1.0, 0.0, 0.0, 0.0, c1, -s1, 0.0, s1, c1);
    let r2 = Matrix3::new(c2, 0.0, s2, 0.0, 1.0, 0.0, -s2, 0.0, c2);
    let r3 = Matrix3::new(c3, -s3, 0.0, s3, c3, 0.0, 0.0, 0.0, 1.0);
    r3 * r2 * r1
}

/// `x` wrapped to `(−π, π]`.
fn wrap_angle(x: f64) -> f64 {
    let tau = std::f64::consts::TAU;
    let w = x - tau * (x / tau).round();
    if w <= -std::f64::consts::PI {
        w + tau
    } else {
        w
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
    /// `ε_cons = w_tel f_tel + w_uel f_uel + w_bnd f_bnd` (Eq. 18), the sum of the squared
    /// residuals.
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
/// use ffdkit_rsffd::constraints::{ConstraintParams, TimberConstraints, sigmoid};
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
/// let mut r = vec![0.0; tc.num_residuals()];
/// tc.residuals(&stretched, &p, &mut r);
/// assert!((r.iter().map(|v| v * v).sum::<f64>() - s.cost).abs() < 1e-12);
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

    /// Writes the `1 + 4 (n_d − 1)` residuals `sqrt(w ς_a(Δ − th))` of `current` into `out`.
    ///
    /// # Panics
    /// If `current` or `out` has the wrong length (bugs in the caller).
    pub fn residuals(&self, current: &[FramePoint], params: &ConstraintParams, out: &mut [f64]) {
        assert_eq!(
            out.len(),
            self.num_residuals(),
            "residual slice has the wrong length"
        );
        let dev = self.deviations(current, params.uniform_form);
        let (a, w) = (params.sigmoid_a, &params.weights);
        out[0] = sigmoid_residual(
            w.total,
            params.total_a(),
            dev.total - params.total_threshold,
        )
        .0;
        let n = self.rest_fractions.len();
        for (o, d) in out[1..=n].iter_mut().zip(&dev.uniform) {
            *o = sigmoid_residual(w.uniform, a, d - params.uniform_threshold).0;
        }
        for (o, d) in out[1 + n..].iter_mut().zip(dev.bending.iter().flatten()) {
            *o = sigmoid_residual(w.bending, a, d - params.bending_threshold).0;
        }
    }

    /// The Jacobian of [`TimberConstraints::residuals`] with respect to the state: `rows` (one per
    /// residual, cleared first) receive `(column, ∂r/∂state)` with columns as in
    /// [`STATE_PER_POINT`]. A `|·|` at exactly zero has derivative 0.
    ///
    /// The elasticity rows depend on the points only (the uniform rows on all of them, through
    /// `ξ`); each bending row on the frames `L_j`, `L_{j+1}` only.
    ///
    /// # Panics
    /// If `current` or `rows` has the wrong length (bugs in the caller).
    pub fn jacobian(
        &self,
        current: &[FramePoint],
        params: &ConstraintParams,
        rows: &mut [Vec<(usize, f64)>],
    ) {
        assert_eq!(
            rows.len(),
            self.num_residuals(),
            "row slice has the wrong length"
        );
        rows.iter_mut().for_each(Vec::clear);
        let (total, uniform, bending) = self.signed(current, params.uniform_form);
        let (e, s, xi) = segments(current);
        let (a, w) = (params.sigmoid_a, &params.weights);
        let n = s.len();
        let units: Vec<Vec3> = e.iter().zip(&s).map(|(ej, sj)| ej / *sj).collect();
        // dξ/dc_j = u_{j−1} − u_j (terms that exist).
        let dxi: Vec<Vec3> = (0..=n)
            .map(|j| {
                let before = if j > 0 { units[j - 1] } else { Vec3::zeros() };
                let after = if j < n { units[j] } else { Vec3::zeros() };
                before - after
            })
            .collect();
        let push_point = |row: &mut Vec<(usize, f64)>, j: usize, g: Vec3| {
            row.extend((0..3).map(|k| (STATE_PER_POINT * j + k, g[k])));
        };

        // Total: r = ρ(|ξ/ξ̃ − 1| − ξ_th), d/dc_j = ρ' sgn / ξ̃ · dξ/dc_j.
        let dr = sigmoid_residual(
            w.total,
            params.total_a(),
            total.abs() - params.total_threshold,
        )
        .1;
        let coef = dr * sign(total) / self.rest_length;
        for (j, g) in dxi.iter().enumerate() {
            push_point(&mut rows[0], j, g * coef);
        }

        // Uniform: ζ_j = s_j / ξ, dζ_j/dc = (ds_j/dc)/ξ − s_j/ξ² dξ/dc; relative divides by ζ̃_j.
        for j in 0..n {
            let dr = sigmoid_residual(w.uniform, a, uniform[j].abs() - params.uniform_threshold).1;
            let scale = match params.uniform_form {
                UniformForm::Relative => 1.0 / self.rest_fractions[j],
                UniformForm::Absolute => 1.0,
            };
            let coef = dr * sign(uniform[j]) * scale;
            let row = &mut rows[1 + j];
            for (i, g) in dxi.iter().enumerate() {
                let mut d = -s[j] / (xi * xi) * g;
                if i == j {
                    d -= units[j] / xi;
                } else if i == j + 1 {
                    d += units[j] / xi;
                }
                push_point(row, i, d * coef);
            }
        }

        // Bending: θ(M), M = L_j L_{j+1}ᵀ, M_ab = Σ_c L_j[a][c] L_{j+1}[b][c].
        for j in 0..n {
            let (lj, lk) = (&current[j].1, &current[j + 1].1);
            let m = relative_rotation(lj, lk);
            for l in 0..3 {
                let dr =
                    sigmoid_residual(w.bending, a, bending[j][l].abs() - params.bending_threshold)
                        .1;
                let coef = dr * sign(bending[j][l]);
                let row = &mut rows[1 + n + 3 * j + l];
                for ((ra, rb), dm) in euler_gradient(&m, l) {
                    for c in 0..3 {
                        row.push((
                            STATE_PER_POINT * j + 3 + 3 * ra + c,
                            coef * dm * lk[(rb, c)],
                        ));
                        row.push((
                            STATE_PER_POINT * (j + 1) + 3 + 3 * rb + c,
                            coef * dm * lj[(ra, c)],
                        ));
                    }
                }
            }
        }
    }

    /// The Jacobian of [`TimberConstraints::residuals`] with respect to the timber's parameters
    /// (control points, twist angles), by the chain rule through the state:
    /// ```text
    /// ∂r_i/∂q_k = Σ_s ∂r_i/∂state_s · dstate[(s, k)]
    /// ```
    /// `dstate` is `12 n_d × p` (rows as in [`STATE_PER_POINT`], e.g. from differencing the
    /// deformed discrete frames), `columns[k]` the global column of parameter `k`; `rows` (one per
    /// residual, cleared first) receive `(columns[k], ∂r_i/∂q_k)` for the non-zero entries.
    ///
    /// # Panics
    /// If the shapes disagree (bugs in the caller).
    pub fn param_jacobian(
        &self,
        current: &[FramePoint],
        params: &ConstraintParams,
        dstate: &nalgebra::DMatrix<f64>,
        columns: &[usize],
        rows: &mut [Vec<(usize, f64)>],
    ) {
        assert_eq!(
            dstate.nrows(),
            STATE_PER_POINT * self.num_points(),
            "dstate must have 12 rows per point"
        );
        assert_eq!(
            dstate.ncols(),
            columns.len(),
            "one global column per parameter"
        );
        self.jacobian(current, params, rows);
        let mut acc = vec![0.0; columns.len()];
        for row in rows.iter_mut() {
            acc.iter_mut().for_each(|v| *v = 0.0);
            for &(s, v) in row.iter() {
                for (a, d) in acc.iter_mut().zip(dstate.row(s).iter()) {
                    *a += v * d;
                }
            }
            row.clear();
            row.extend(
                columns
                    .iter()
                    .zip(&acc)
                    .filter(|(_, v)| **v != 0.0)
                    .map(|(&c, &v)| (c, v)),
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

/// `sgn(x)` with `sgn(0) = 0` (the subgradient the Jacobian uses at a kink).
fn sign(x: f64) -> f64 {
    if x > 0.0 {
        1.0
    } else if x < 0.0 {
        -1.0
    } else {
        0.0
    }
}

/// The non-zero partial derivatives `((a, b), ∂θ_l/∂M_ab)` of angle `l` (0-based) of
/// [`euler_321`].
fn euler_gradient(m: &Matrix3<f64>, l: usize) -> Vec<((usize, usize), f64)> {
    match l {
        0 => {
            let q = m[(2, 1)].powi(2) + m[(2, 2)].powi(2);
            vec![((2, 1), m[(2, 2)] / q), ((2, 2), -m[(2, 1)] / q)]
        }
        1 => {
            let c = 1.0 - m[(2, 0)].powi(2);
            if c > 0.0 {
                vec![((2, 0), -1.0 / c.sqrt())]
            } else {
                Vec::new()
            }
        }
        _ => {
            let q = m[(0, 0)].powi(2) + m[(1, 0)].powi(2);
            vec![((1, 0), m[(0, 0)] / q), ((0, 0), -m[(1, 0)] / q)]
        }
    }
}
