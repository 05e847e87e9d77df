//! Tolerances used crate-wide. Every numerical threshold of the crate lives here.

/// Relative parameter step below which Newton iterations (closest-point projection) stop:
/// `|Δt| ≤ PARAM_EPSILON · (1 + |t|)`.
pub const PARAM_EPSILON: f64 = 1e-13;

/// Maximum number of safeguarded Newton steps in a closest-point projection.
pub const NEWTON_MAX_ITERATIONS: usize = 100;

/// Coarse samples per knot span used to seed closest-point projection.
pub const PROJECTION_SAMPLES_PER_SPAN: usize = 8;

/// Relative accuracy of adaptive Gauss–Legendre arc-length integration.
pub const ARC_LENGTH_RELATIVE: f64 = 1e-13;

/// Maximum bisection depth of adaptive arc-length integration.
pub const ARC_LENGTH_MAX_DEPTH: usize = 24;

/// Relative rank tolerance: a singular value (or pivot) `σ` counts as zero when
/// `σ ≤ RANK_RELATIVE · σ_max`.
pub const RANK_RELATIVE: f64 = 1e-10;

/// Relative rank tolerance of the fairing constraint matrix `C`: constraints whose matrix has a
/// singular value `≤ CONSTRAINT_RANK_RELATIVE · σ_max` count as dependent and send
/// [`crate::Fairing::solve`] to its least-squares fallback. Looser than [`RANK_RELATIVE`] because
/// exact interpolation amplifies data inconsistencies by `σ_max/σ_min`. On a 16×16 cubic grid:
/// 100 samples of a circle mapped onto a square give `σ_min/σ_max ≈ 1.3e-6` and a KKT map with
/// 70× the energy of the fallback's, and folds (falls back); 200 constraints jittered one per cell
/// of a 20×10 grid under a smooth warp give `≈ 4.4e-5` and a fine KKT map (stays exact).
pub const CONSTRAINT_RANK_RELATIVE: f64 = 1e-5;

/// Points count as coincident when all lie within `COINCIDENT_RELATIVE · (1 + max‖p‖)` of the first.
pub const COINCIDENT_RELATIVE: f64 = 1e-12;

/// Relative data weight of the least-squares-plus-fairing fallback of [`crate::Fairing::solve`]:
/// the data term is weighted by `FALLBACK_DATA_WEIGHT · trace(G) / trace(CᵀC)` against the fairing
/// energy `G`, so the fit dominates and fairing only fills the under-constrained directions.
pub const FALLBACK_DATA_WEIGHT: f64 = 1e4;
