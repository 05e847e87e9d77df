//! The L1-medial skeleton [Huang et al. 2013, "L1-medial skeleton of point cloud", ACM TOG
//! 32(4)], reduced to one branch.

use std::collections::VecDeque;

use nalgebra::{Matrix3, SymmetricEigen};
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rayon::prelude::*;

use super::{Skeleton, chord_tangent, dominant_axis, finish_branch};
use crate::knn::KdTree3;
use crate::pca::Pca;
use crate::thin::PrincipalCloud;
use crate::{GeomError, Vec3};

/// Parameters of [`l1_medial_skeleton`]. The defaults follow [Huang et al. 2013] where the paper
/// gives a value; the rest are sized for ≤ 0.5 s on a 30 k-point plank on one core.
#[derive(Debug, Clone, PartialEq)]
pub struct L1Options {
    /// Number of skeleton samples `|X|`, drawn at random from the (sub-sampled) input
    /// (default 200, at least 10).
    pub sample_count: usize,
    /// At most this many input points `Q` enter the L1-medians: larger clouds are thinned first,
    /// one point per cell of a grid in their principal frame ([`crate::thin::voxel_thin`];
    /// default 4 000, at least `sample_count`).
    pub max_input_points: usize,
    /// At most this many input points (a grid thinning like `Q`'s, together with `Q`) enter the
    /// re-centring (step 5) and the extension of the ends (default 50 000, at least
    /// `max_input_points`): a cross-section mean over tens of thousands of points is as good as
    /// over millions, and costs a fraction.
    pub max_recentre_points: usize,
    /// Initial neighbourhood radius `h₀`; `None` (default) for the paper's
    /// `h₀ = 2 d_bb / ∛|Q|`, `d_bb` the diagonal of the bounding box of the (sub-sampled) input
    /// in its principal axes (so that a rotated cloud gets the same radius).
    pub initial_radius: Option<f64>,
    /// Radius growth per round as a fraction of `h₀`: `h ← h + growth·h₀` (default 0.5, the
    /// paper's `Δh = h₀/2`).
    pub radius_growth: f64,
    /// Repulsion weight `μ ∈ [0, 1/2)` (default 0.35, the paper's).
    pub repulsion: f64,
    /// A sample whose directionality `σ` reaches this becomes a branch point (default 0.9;
    /// in `(1/3, 1]`).
    pub branch_sigma: f64,
    /// Fixed-point iterations per radius at most (default 10).
    pub max_iterations: usize,
    /// The iterations at one radius stop when no sample moves more than `tolerance · h`
    /// (default 1e-3).
    pub tolerance: f64,
    /// Radius rounds at most (default 8).
    pub max_rounds: usize,
    /// Re-centre each branch point on its cross-section at the end (default `true`; beyond the
    /// paper, see [`l1_medial_skeleton`] step 5).
    pub recentre: bool,
    /// Seed of the draw of `X` from `Q` (`ChaCha8Rng::seed_from_u64`, default 0).
    pub seed: u64,
}

impl Default for L1Options {
    fn default() -> Self {
        L1Options {
            sample_count: 200,
            max_input_points: 4000,
            max_recentre_points: 50_000,
            initial_radius: None,
            radius_growth: 0.5,
            repulsion: 0.35,
            branch_sigma: 0.9,
            max_iterations: 10,
            tolerance: 1e-3,
            max_rounds: 8,
            recentre: true,
            seed: 0,
        }
    }
}

impl L1Options {
    fn validate(&self) -> Result<(), GeomError> {
        let bad = |field: &str, message: String| {
            Err(GeomError::Degenerate {
                what: format!("L1Options.{field}"),
                message,
            })
        };
        if self.sample_count < 10 {
            return bad(
                "sample_count",
                format!("{} is fewer than 10", self.sample_count),
            );
        }
        if self.max_input_points < self.sample_count {
            return bad(
                "max_input_points",
                format!(
                    "{} is below sample_count {}",
                    self.max_input_points, self.sample_count
                ),
            );
        }
        if self.max_recentre_points < self.max_input_points {
            return bad(
                "max_recentre_points",
                format!(
                    "{} is below max_input_points {}",
                    self.max_recentre_points, self.max_input_points
                ),
            );
        }
        if let Some(h) = self.initial_radius
            && !(h.is_finite() && h > 0.0)
        {
            return bad(
                "initial_radius",
                format!("{h} is not a positive finite radius"),
            );
        }
        if !(self.radius_growth.is_finite() && self.radius_growth > 0.0) {
            return bad(
                "radius_growth",
                format!("{} is not positive", self.radius_growth),
            );
        }
        if !(0.0..0.5).contains(&self.repulsion) {
            return bad(
                "repulsion",
                format!("μ = {} is outside [0, 0.5)", self.repulsion),
            );
        }
        if !(self.branch_sigma > 1.0 / 3.0 && self.branch_sigma <= 1.0) {
            return bad(
                "branch_sigma",
                format!("{} is outside (1/3, 1]", self.branch_sigma),
            );
        }
        if self.max_iterations == 0 || self.max_rounds == 0 {
            return bad(
                "max_iterations",
                "max_iterations and max_rounds must be ≥ 1".into(),
            );
        }
        if !(self.tolerance.is_finite() && self.tolerance > 0.0) {
            return bad("tolerance", format!("{} is not positive", self.tolerance));
        }
        Ok(())
    }
}

/// Cosine of the half-angle of the cone, about a branch end's direction, in which tracing looks
/// for the next branch point (60°).
const TRACE_CONE_COS: f64 = 0.5;

/// Distances below `COINCIDENT · h` count as zero (the point is skipped, as in the modified
/// Weiszfeld iteration).
const COINCIDENT: f64 = 1e-9;

/// The weight `θ(r) = exp(−r² / (h/2)²)` [Huang et al. 2013, Eq. 2].
fn theta(r: f64, h: f64) -> f64 {
    (-4.0 * r * r / (h * h)).exp()
}

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum State {
    /// Still contracting.
    Free,
    /// On the branch: fixed.
    Branch,
    /// Absorbed by the branch: out of the computation.
    Removed,
}

/// Directionality of one sample among the other samples within `h`.
#[derive(Debug, Clone, Copy)]
struct Local {
    /// `σ = λ_max / (λ₀ + λ₁ + λ₂)` of `C = Σ θ(‖x_i − x_i'‖) (x_i − x_i')(x_i − x_i')ᵀ`
    /// [Huang et al. 2013, Eq. 4]; 0 with fewer than 2 neighbours.
    sigma: f64,
    /// Unit eigenvector of `λ_max` (zero with fewer than 2 neighbours).
    dir: Vec3,
    /// `Σ (x_i − x_i') β_ii' / Σ β_ii'`, `β = θ(r)/r²` (zero without neighbours).
    repulsion: Vec3,
}

/// The samples that are not removed, in a kd-tree, with the tree-index → sample-index map.
struct Samples {
    tree: KdTree3,
    ids: Vec<usize>,
}

impl Samples {
    fn new(x: &[Vec3], state: &[State]) -> Samples {
        let ids: Vec<usize> = (0..x.len())
            .filter(|&i| state[i] != State::Removed)
            .collect();
        let pts: Vec<Vec3> = ids.iter().map(|&i| x[i]).collect();
        Samples {
            tree: KdTree3::new(&pts),
            ids,
        }
    }

    /// `(sample index, distance)` of the other samples within `h` of sample `i`, nearest first.
    fn around(&self, x: &[Vec3], i: usize, h: f64) -> impl Iterator<Item = (usize, f64)> {
        self.tree
            .within(&x[i], h)
            .into_iter()
            .map(|(k, d)| (self.ids[k], d))
            .filter(move |&(j, d)| j != i && d > COINCIDENT * h)
    }

    fn local(&self, x: &[Vec3], i: usize, h: f64) -> Local {
        let (mut cov, mut num, mut den, mut count) = (Matrix3::zeros(), Vec3::zeros(), 0.0, 0);
        for (j, d) in self.around(x, i, h) {
            let diff = x[i] - x[j];
            let th = theta(d, h);
            cov += th * diff * diff.transpose();
            num += diff * (th / (d * d));
            den += th / (d * d);
            count += 1;
        }
        let repulsion = if den > 0.0 { num / den } else { Vec3::zeros() };
        let eig = SymmetricEigen::new(cov);
        let trace: f64 = eig.eigenvalues.sum();
        let k = eig.eigenvalues.imax();
        if count < 2 || trace.is_nan() || trace <= 0.0 {
            return Local {
                sigma: 0.0,
                dir: Vec3::zeros(),
                repulsion,
            };
        }
        Local {
            sigma: eig.eigenvalues[k] / trace,
            dir: eig.eigenvectors.column(k).normalize(),
            repulsion,
        }
    }
}

/// L1-medial skeleton of `points`, one branch, ordered end to end [Huang et al. 2013].
///
/// 1. Thin the input to `Q` (at most [`L1Options::max_input_points`], one point per cell of a grid
///    in the cloud's principal frame: [`crate::thin::voxel_thin`]) and draw the
///    samples `X ⊂ Q` ([`L1Options::sample_count`]); `h = h₀`.
/// 2. Contract: iterate the localised L1-median with repulsion [Huang et al. 2013, Eq. 3] on the
///    free samples until they stop moving (Jacobi updates, kd-tree neighbourhoods within `h`):
///    ```text
///    x_i ← Σ_j q_j α_ij / Σ_j α_ij  +  μ σ_i Σ_i' (x_i − x_i') β_ii' / Σ_i' β_ii'
///    α_ij = θ(‖x_i − q_j‖) / ‖x_i − q_j‖,   β_ii' = θ(‖x_i − x_i'‖) / ‖x_i − x_i'‖²
///    θ(r) = exp(−r² / (h/2)²),   σ_i = λ_max / (λ₀ + λ₁ + λ₂) of the samples' local covariance
///    ```
/// 3. Trace: the free sample of largest `σ ≥ branch_sigma` seeds the branch, which then grows
///    at both ends along the ends' principal directions: the nearest free sample with
///    `σ ≥ branch_sigma` within `h`, inside a 60° cone, joins it. Branch samples are fixed; free
///    samples within `h/2` of a branch sample are absorbed.
/// 4. While free samples remain: `h ← h + Δh`, back to 2 (at most [`L1Options::max_rounds`]).
/// 5. Re-centre, two passes (if [`L1Options::recentre`]; beyond the paper): each branch point
///    `x_k` with branch tangent `t_k` (the chord over `±h/2` along the branch) moves to the
///    centroid of the input points within `h` (all of them up to
///    [`L1Options::max_recentre_points`], else a grid thinning to that many, together with
///    `Q`), weighted by their distance along the branch only:
///    ```text
///    x_k ← Σ_j w_j q_j / Σ_j w_j,   w_j = θ((q_j − x_k)·t_k)
///    ```
///    The localised L1-median's weights grow towards the nearer side of a cross-section, so
///    with `h` a few cross-section radii its minimum is shallow across the branch and the
///    samples settle up to ~15 % of the radius off-centre; this cross-section mean is exact for
///    symmetric sections and stays within a few per cent.
/// 6. Orient and extend the ends to the extremes of the cloud re-centring saw (see the
///    [module](super) docs).
///
/// Steps 2 and 5 run in parallel (rayon) over the samples and the branch points.
///
/// The repulsion acts along each sample's principal direction only (`(e·r) e` for the
/// repulsion vector `r` of the formula above; beyond the paper): the full vector lets samples
/// bunched across the branch push each other sideways, and the branch zig-zags.
///
/// For a cloud with several branches the one through the most linear sample is returned; samples
/// left free after the last round are dropped.
///
/// # Errors
/// [`GeomError::Degenerate`] for fewer than [`super::MIN_POINTS`] points, a cloud with no
/// dominant direction (naming the variance ratio), an option out of range (naming it), or no
/// branch found; [`GeomError::NonFinite`] naming the first non-finite point.
pub fn l1_medial_skeleton(points: &[Vec3], opts: &L1Options) -> Result<Skeleton, GeomError> {
    const WHAT: &str = "L1-medial skeleton";
    opts.validate()?;
    let pca = dominant_axis(WHAT, points)?;

    // Q and the re-centring subset are thinned by a grid in the cloud's principal frame and X is
    // drawn from Q in its canonical order (`crate::thin`), so the samples do not depend on the
    // order or the numbers the cloud is written in.
    let m = points.len().min(opts.max_input_points);
    let big = points.len() > opts.max_recentre_points;
    let principal = PrincipalCloud::new(points, &pca);
    // A large cloud is thinned to the re-centring subset first and Q is thinned from that (a
    // grid thinning of a grid thinning is as free of the input's order, and Q ⊂ subset).
    let subset = big.then(|| principal.voxel_thin(opts.max_recentre_points));
    let mut order = match &subset {
        Some(sub) => {
            let sub_points: Vec<Vec3> = sub.iter().map(|&i| points[i]).collect();
            let within = PrincipalCloud::new(&sub_points, &pca).voxel_thin(m);
            within.into_iter().map(|k| sub[k]).collect()
        }
        None => principal.voxel_thin(m),
    };
    let mut rng = ChaCha8Rng::seed_from_u64(opts.seed);
    for k in 0..order.len() {
        let j = rng.random_range(k..order.len());
        order.swap(k, j);
    }
    // Everything is computed about the centroid: at a georeferenced offset (10⁶ m) the
    // coordinates' rounding (10⁻⁹ m) would otherwise move where the fixed-point iterations stop.
    let c = pca.centroid;
    let centred = |idx: &[usize]| -> Vec<Vec3> { idx.par_iter().map(|&i| points[i] - c).collect() };
    let q = centred(&order);
    let m = q.len();
    let around: Vec<Vec3> = match &subset {
        Some(sub) => centred(sub),
        None => points.par_iter().map(|p| p - c).collect(),
    };
    drop(order);
    drop(principal);
    let pca = Pca {
        centroid: Vec3::zeros(),
        ..pca
    };
    let q_tree = KdTree3::new(&q);
    let mut x: Vec<Vec3> = q[..opts.sample_count.min(m)].to_vec();
    let mut state = vec![State::Free; x.len()];

    let principal = |p: &Vec3| Vec3::from(pca.axes.map(|a| p.dot(&a)));
    let (lo, hi) = q.iter().map(principal).fold(
        (Vec3::repeat(f64::INFINITY), Vec3::repeat(f64::NEG_INFINITY)),
        |(lo, hi), p| (lo.inf(&p), hi.sup(&p)),
    );
    let h0 = opts
        .initial_radius
        .unwrap_or(2.0 * (hi - lo).norm() / (m as f64).cbrt());
    let mut h = h0;
    let mut branch: VecDeque<usize> = VecDeque::new();
    let mut max_sigma = 0.0_f64;
    for round in 0..opts.max_rounds {
        if round > 0 {
            h += opts.radius_growth * h0;
        }
        contract(&q, &q_tree, &mut x, &state, h, opts);
        let samples = Samples::new(&x, &state);
        let locals: Vec<Local> = (0..x.len()).map(|i| samples.local(&x, i, h)).collect();
        max_sigma = max_sigma.max(locals.iter().map(|l| l.sigma).fold(0.0, f64::max));
        trace(
            &mut branch,
            &x,
            &locals,
            &mut state,
            &samples,
            h,
            opts.branch_sigma,
        );
        absorb(&branch, &x, &mut state, h);
        if !state.contains(&State::Free) {
            break;
        }
    }
    if branch.len() < 2 {
        return Err(GeomError::Degenerate {
            what: WHAT.into(),
            message: format!(
                "no branch found: the samples' directionality peaked at σ = {max_sigma:.3}, \
                 below branch_sigma = {} (not an elongated cloud?)",
                opts.branch_sigma
            ),
        });
    }
    let mut pts: Vec<Vec3> = branch.iter().map(|&i| x[i]).collect();
    if opts.recentre {
        // Twice: the first pass's tangents come from the off-centre samples, the second's from
        // re-centred points.
        let tree = KdTree3::new(&around);
        for _ in 0..2 {
            pts = recentre(&pts, &around, &tree, h);
        }
    }
    let mut skeleton = finish_branch(pts, &around, &pca, h);
    for p in &mut skeleton.points {
        *p += c;
    }
    Ok(skeleton)
}

/// Step 2: fixed-point iterations of the free samples at radius `h`.
fn contract(
    q: &[Vec3],
    q_tree: &KdTree3,
    x: &mut Vec<Vec3>,
    state: &[State],
    h: f64,
    opts: &L1Options,
) {
    for _ in 0..opts.max_iterations {
        let samples = Samples::new(x, state);
        let moved: Vec<(Vec3, f64)> = (0..x.len())
            .into_par_iter()
            .map(|i| {
                if state[i] != State::Free {
                    return (x[i], 0.0);
                }
                let (mut num, mut den) = (Vec3::zeros(), 0.0);
                for (j, d) in q_tree.within_unsorted(&x[i], h) {
                    if d > COINCIDENT * h {
                        let a = theta(d, h) / d;
                        num += q[j] * a;
                        den += a;
                    }
                }
                if den == 0.0 {
                    return (x[i], 0.0);
                }
                let local = samples.local(x, i, h);
                let rep = local.dir * local.dir.dot(&local.repulsion);
                let new = num / den + opts.repulsion * local.sigma * rep;
                (new, (new - x[i]).norm())
            })
            .collect();
        let max_move = moved.iter().map(|m| m.1).fold(0.0_f64, f64::max);
        *x = moved.into_iter().map(|m| m.0).collect();
        if max_move <= opts.tolerance * h {
            break;
        }
    }
}

/// Step 3: seed the branch if it is empty, then grow it at both ends.
fn trace(
    branch: &mut VecDeque<usize>,
    x: &[Vec3],
    locals: &[Local],
    state: &mut [State],
    samples: &Samples,
    h: f64,
    sigma_min: f64,
) {
    let eligible =
        |state: &[State], j: usize| state[j] == State::Free && locals[j].sigma >= sigma_min;
    if branch.is_empty() {
        let seed = (0..x.len())
            .filter(|&j| eligible(state, j))
            .max_by(|&a, &b| locals[a].sigma.total_cmp(&locals[b].sigma).then(b.cmp(&a)));
        let Some(seed) = seed else { return };
        state[seed] = State::Branch;
        branch.push_back(seed);
    }
    for back in [true, false] {
        let n = branch.len();
        let (cur0, prev) = if back {
            (branch[n - 1], n.checked_sub(2).map(|k| branch[k]))
        } else {
            (branch[0], branch.get(1).copied())
        };
        let mut cur = cur0;
        let mut dir = match prev {
            Some(prev) => oriented(locals[cur].dir, x[cur] - x[prev]),
            None if back => locals[cur].dir,
            None => -locals[cur].dir,
        };
        loop {
            let found = samples.around(x, cur, h).find(|&(j, d)| {
                eligible(state, j) && (x[j] - x[cur]).dot(&dir) >= TRACE_CONE_COS * d
            });
            let Some((next, _)) = found else { break };
            state[next] = State::Branch;
            if back {
                branch.push_back(next);
            } else {
                branch.push_front(next);
            }
            dir = oriented(locals[next].dir, x[next] - x[cur]);
            cur = next;
        }
    }
}

/// `dir` (a unit principal direction, or zero) signed to agree with `step`; `step` normalised
/// when `dir` is zero.
fn oriented(dir: Vec3, step: Vec3) -> Vec3 {
    if dir == Vec3::zeros() {
        step.normalize()
    } else if dir.dot(&step) < 0.0 {
        -dir
    } else {
        dir
    }
}

/// Free samples within `h/2` of a branch sample leave the computation.
fn absorb(branch: &VecDeque<usize>, x: &[Vec3], state: &mut [State], h: f64) {
    if branch.is_empty() {
        return;
    }
    let on: Vec<Vec3> = branch.iter().map(|&i| x[i]).collect();
    let tree = KdTree3::new(&on);
    for (i, s) in state.iter_mut().enumerate() {
        if *s == State::Free && tree.nearest(&x[i]).1 <= 0.5 * h {
            *s = State::Removed;
        }
    }
}

/// Step 5: each branch point to the centroid of the input points within `h`, weighted by
/// `θ` of their offset along the branch tangent.
fn recentre(branch: &[Vec3], q: &[Vec3], q_tree: &KdTree3, h: f64) -> Vec<Vec3> {
    (0..branch.len())
        .into_par_iter()
        .map(|k| {
            let t = chord_tangent(branch, k, 0.5 * h);
            let (mut num, mut den) = (Vec3::zeros(), 0.0);
            for (j, _) in q_tree.within_unsorted(&branch[k], h) {
                let w = theta((q[j] - branch[k]).dot(&t), h);
                num += q[j] * w;
                den += w;
            }
            if den > 0.0 && t.iter().all(|c| c.is_finite()) {
                num / den
            } else {
                branch[k]
            }
        })
        .collect()
}
