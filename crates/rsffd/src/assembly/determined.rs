//! What the data do not determine: the directions of the parameters that neither the
//! correspondences nor the constraints hold, read off the solution's normal equations.
//!
//! At the solution `x*` of `min ½‖r(x)‖²` [RS-FFD, Eq. 22] the cost changes to second order by
//! `½ δᵀ JᵀJ δ`, so a direction `δ` with `‖J δ‖ ≪ ‖J‖ ‖δ‖` moves the restoration without the data
//! noticing: the solution is not unique along it (the paper notes the non-uniqueness of Exp. 1).
//! With `J` column-scaled to unit column norms (`J_s = J D⁻¹`, the parameters' units drop out:
//! control points in lengths, twists in radians), the free directions are the right singular
//! vectors of `J_s` whose singular values `σ_k` are below [`UNDETERMINED_RATIO`] `σ_max`, found as
//! the eigenpairs of `J_sᵀ J_s` over the free pieces' parameters.
//!
//! The overlap weights `w_sk ∈ {1, p}` [RS-FFD, Eq. 12] scale rows by positive factors, which
//! leaves the null space of `J` unchanged; the rows are taken with weight 1.
//!
//! Each direction is named by where its weight lies: per piece, its control points' moves along
//! the piece's own axes (`l1` along the timber, `l2` across its width, `l3` through its thickness,
//! the rest frames of [RS-FFD, Eq. 6] at the control points' parameters) and its twist angles; the
//! largest shares are described by their shape over the control points: equal moves are a
//! *shift*, moves linear in the control-point index a *turn*, otherwise a *bend*.

use std::sync::Mutex;

use nalgebra::{DMatrix, SymmetricEigen, Vector3};
use serde::{Deserialize, Serialize};

use super::Assembly;
use super::problem::{AssemblyProblem, Evaluation};
use super::solve::SolveSettings;
use crate::RsffdError;
use crate::deform::Params;
use crate::lm::{LeastSquaresProblem, SparseJacobian};

/// A direction is undetermined when its singular value is below this fraction of the largest
/// (`JᵀJ`'s condition number beyond 10⁸ along it).
pub const UNDETERMINED_RATIO: f64 = 1e-4;

/// Most free parameters analysed; beyond it the dense eigen-decomposition (`O(n³)`) is skipped
/// and the report says so.
pub const MAX_ANALYSED_PARAMETERS: usize = 2400;

/// Most directions listed.
pub const MAX_DIRECTIONS: usize = 10;

/// One part of a free direction: a piece's moves of one kind.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct DirectionPart {
    /// The piece (component or group).
    pub piece: String,
    /// `shift`, `turn` or `bend` followed by `along its length`, `across its width` or
    /// `through its thickness`; or `twist`.
    pub motion: String,
    /// Fraction of the direction's (scaled) weight in this part, `(0, 1]`.
    pub share: f64,
}

/// One direction the data leave free.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct FreeDirection {
    /// `σ_k / σ_max` of this direction.
    pub singular_value_ratio: f64,
    /// Its largest parts, together at least 80 % of its weight (at most four).
    pub parts: Vec<DirectionPart>,
    /// In words: `the bend of p07 through its thickness (92 %)`.
    pub description: String,
}

/// The analysis as the report stores it.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct Determinacy {
    /// Free parameters analysed (0 when skipped).
    pub parameters: usize,
    /// `σ_min / σ_max` over all directions.
    pub smallest_ratio: f64,
    /// The directions below [`UNDETERMINED_RATIO`], smallest first (at most
    /// [`MAX_DIRECTIONS`]).
    pub undetermined: Vec<FreeDirection>,
    /// Why the analysis was skipped, if it was.
    pub skipped: Option<String>,
}

/// The undetermined directions of `assembly` at `params` under `settings` (module
/// documentation).
///
/// # Errors
/// None today beyond those of evaluating the residuals ([`RsffdError`] from the deformation).
pub fn determinacy(
    assembly: &Assembly,
    params: &[Params],
    settings: &SolveSettings,
) -> Result<Determinacy, RsffdError> {
    let stats = Mutex::new(Evaluation::default());
    let mut problem =
        AssemblyProblem::unweighted(&assembly.pieces, &assembly.sets, settings, &stats);
    let free = problem.free_parameters();
    let n = free.len();
    if n == 0 {
        return Ok(Determinacy::default());
    }
    if n > MAX_ANALYSED_PARAMETERS {
        return Ok(Determinacy {
            skipped: Some(format!(
                "{n} free parameters (more than {MAX_ANALYSED_PARAMETERS}): not analysed"
            )),
            ..Determinacy::default()
        });
    }
    let x = problem.layout(params);
    let mut r = vec![0.0; problem.num_residuals()];
    problem.residuals(&x, &mut r);
    let mut jac = SparseJacobian::new(problem.num_residuals(), problem.num_params());
    problem.jacobian(&x, &mut jac);

    // Column-scaled normal equations over the free columns.
    let mut col = vec![usize::MAX; problem.num_params()];
    for (k, &f) in free.iter().enumerate() {
        col[f] = k;
    }
    let mut jtj = DMatrix::<f64>::zeros(n, n);
    let mut entries = Vec::new();
    for i in 0..jac.num_rows() {
        entries.clear();
        entries.extend(
            jac.row(i)
                .iter()
                .filter(|(c, _)| col[*c] != usize::MAX)
                .map(|&(c, v)| (col[c], v)),
        );
        for &(a, va) in &entries {
            for &(b, vb) in &entries {
                jtj[(a, b)] += va * vb;
            }
        }
    }
    let scale: Vec<f64> = (0..n)
        .map(|k| {
            let d = jtj[(k, k)].sqrt();
            if d > 0.0 { d } else { 1.0 }
        })
        .collect();
    for a in 0..n {
        for b in 0..n {
            jtj[(a, b)] /= scale[a] * scale[b];
        }
    }
    let eigen = SymmetricEigen::new(jtj);
    let largest = eigen.eigenvalues.iter().fold(0.0_f64, |m, &v| m.max(v));
    let ratio = |v: f64| (v.max(0.0) / largest.max(f64::MIN_POSITIVE)).sqrt();
    let mut order: Vec<usize> = (0..n).collect();
    order.sort_by(|&a, &b| eigen.eigenvalues[a].total_cmp(&eigen.eigenvalues[b]));
    let smallest_ratio = ratio(eigen.eigenvalues[order[0]]);
    let undetermined = order
        .iter()
        .take_while(|&&k| ratio(eigen.eigenvalues[k]) < UNDETERMINED_RATIO)
        .take(MAX_DIRECTIONS)
        .map(|&k| {
            let v: Vec<f64> = eigen.eigenvectors.column(k).iter().copied().collect();
            describe(
                assembly,
                &problem,
                &free,
                &v,
                &scale,
                ratio(eigen.eigenvalues[k]),
            )
        })
        .collect();
    Ok(Determinacy {
        parameters: n,
        smallest_ratio,
        undetermined,
        skipped: None,
    })
}

/// The axes' names, in the order of the rest frame's rows.
const AXES: [&str; 3] = [
    "along its length",
    "across its width",
    "through its thickness",
];

/// Names the direction `v` (over the free parameters `free`, scaled by `scale`). The shares
/// are unit-free (scaled weights: a piece's control points together against its twists); the
/// control points' weight is split between the piece's axes, and named by shape, by the
/// geometric moves `δ = D⁻¹ v`.
fn describe(
    assembly: &Assembly,
    problem: &AssemblyProblem,
    free: &[usize],
    v: &[f64],
    scale: &[f64],
    singular_value_ratio: f64,
) -> FreeDirection {
    // The direction in the full layout (zero on fixed parameters): scaled weights and moves.
    let mut weight = vec![0.0; problem.num_params()];
    let mut delta = vec![0.0; problem.num_params()];
    for ((&f, &x), &d) in free.iter().zip(v).zip(scale) {
        weight[f] = x * x;
        delta[f] = x / d;
    }
    let weights = problem.split(&weight);
    let blocks = problem.split(&delta);
    let total: f64 = v.iter().map(|x| x * x).sum::<f64>().max(f64::MIN_POSITIVE);
    let mut parts = Vec::new();
    for ((piece, block), w) in assembly.pieces.iter().zip(&blocks).zip(&weights) {
        if piece.fixed {
            continue;
        }
        let n_c = block.control_points.len();
        let cp_weight: f64 = w.control_points.iter().map(|c| c.x + c.y + c.z).sum();
        // Control-point moves in the piece's own axes at each control point.
        let mut along = [vec![0.0; n_c], vec![0.0; n_c], vec![0.0; n_c]];
        for (k, dp) in block.control_points.iter().enumerate() {
            let beta = if n_c > 1 {
                k as f64 / (n_c - 1) as f64
            } else {
                0.5
            };
            let (_, frame) = piece.ruled.frame_at(beta);
            for (axis, moves) in along.iter_mut().enumerate() {
                let l: Vector3<f64> = frame.row(axis).transpose();
                moves[k] = l.dot(dp);
            }
        }
        let energy: Vec<f64> = along
            .iter()
            .map(|moves| moves.iter().map(|m| m * m).sum())
            .collect();
        let geometric: f64 = energy.iter().sum();
        for (axis, moves) in along.iter().enumerate() {
            if energy[axis] > 0.0 {
                parts.push(DirectionPart {
                    piece: piece.name.clone(),
                    motion: format!("{} {}", shape_of(moves), AXES[axis]),
                    share: cp_weight * energy[axis] / geometric / total,
                });
            }
        }
        let twist_weight: f64 = w.twist.iter().sum();
        if twist_weight > 0.0 {
            parts.push(DirectionPart {
                piece: piece.name.clone(),
                motion: "twist".into(),
                share: twist_weight / total,
            });
        }
    }
    parts.sort_by(|a, b| b.share.total_cmp(&a.share));
    let mut kept = Vec::new();
    let mut covered = 0.0;
    for p in parts {
        if covered >= 0.8 || kept.len() == 4 {
            break;
        }
        covered += p.share;
        kept.push(p);
    }
    let description = kept
        .iter()
        .map(|p| {
            let what = if p.motion == "twist" {
                format!("the twist of {}", p.piece)
            } else {
                let (shape, axis) = p.motion.split_once(' ').unwrap_or((&p.motion, ""));
                format!("a {shape} of {} {axis}", p.piece)
            };
            format!("{what} ({:.0} %)", 100.0 * p.share)
        })
        .collect::<Vec<_>>()
        .join(" with ");
    FreeDirection {
        singular_value_ratio,
        parts: kept,
        description,
    }
}

/// `shift` when the moves are nearly equal, `turn` when nearly linear in the control-point
/// index, `bend` otherwise (least-squares fits of degree 0 and 1 explaining ≥ 90 % of the
/// moves' energy).
fn shape_of(moves: &[f64]) -> &'static str {
    let n = moves.len() as f64;
    let energy: f64 = moves.iter().map(|m| m * m).sum();
    let mean = moves.iter().sum::<f64>() / n;
    if n * mean * mean >= 0.9 * energy {
        return "shift";
    }
    let ks: Vec<f64> = (0..moves.len()).map(|k| k as f64).collect();
    let kbar = ks.iter().sum::<f64>() / n;
    let sxx: f64 = ks.iter().map(|k| (k - kbar).powi(2)).sum();
    let sxy: f64 = ks.iter().zip(moves).map(|(k, m)| (k - kbar) * m).sum();
    let explained = n * mean * mean + if sxx > 0.0 { sxy * sxy / sxx } else { 0.0 };
    if explained >= 0.9 * energy {
        "turn"
    } else {
        "bend"
    }
}

#[cfg(test)]
mod tests {
    use super::shape_of;

    #[test]
    fn moves_are_named_by_their_shape() {
        assert_eq!(shape_of(&[1.0, 1.0, 1.02, 0.98]), "shift");
        assert_eq!(shape_of(&[-1.5, -0.5, 0.5, 1.5]), "turn");
        assert_eq!(shape_of(&[1.0, -1.0, -1.0, 1.0]), "bend");
        assert_eq!(shape_of(&[0.0, 0.0, 0.0, 1.0]), "bend");
    }
}
