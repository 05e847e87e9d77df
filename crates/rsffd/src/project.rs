//! The assembly project file (TOML): parameters, components, correspondences, the sweep grid.
//!
//! ```toml
//! [parameters]            # every key optional; defaults = Table 1 and Sect. 5.3
//! degree = 3
//! control_points = 4
//! discrete_points = 100
//! anisotropy = [1.0, 5.0, 10.0]
//! lambda = 0.5            # neighbourhood radius for overlap detection, input units
//! penalty = 5.0
//! total_elasticity = 0.005
//! uniform_elasticity = 0.05
//! uniform_form = "relative"   # or "absolute" (the paper's literal Δζ); an ffdkit extension
//! bending = 0.05          # radians
//! sigmoid_a = 100.0
//! total_sigmoid_a = 10000.0  # the total term's own steepness (an ffdkit extension; the
//!                            # paper's literal form: the same value as sigmoid_a)
//! weights = { total = 1.0, uniform = 1.0, bending = 1.0 }
//! max_iterations = 10000
//! constraints = true
//! twist = true
//! overlap = true
//!
//! [[component]]
//! name = "p01"
//! points = "components/p01.ply"   # relative to the project file
//! fixed = false                   # optional; the first component's group is fixed if none is
//! group = "bottom"                # optional; a group deforms and moves as one piece
//! rest = "flat/p01.ply"           # optional rest state for the constraints
//!
//! [[correspondence]]
//! a = "p01"
//! b = "p02"
//! pairs = "pairs/p01-p02.csv"     # header ax,ay,az,bx,by,bz; or inline [[ax, ay, az, bx, by, bz], …]
//!
//! [[correspondence]]              # landmarks picked in CloudCompare, matched row by row
//! a = "p02"
//! b = "p03"
//! picks_a = "picks/p02.txt"       # its point-list export: x,y,z, [local/global] index,x,y,z or label,x,y,z
//! picks_b = "picks/p03.txt"
//! ```
//!
//! A pairs CSV may also give point indices, header `ia,ib` (0-based, into the clouds of `a` and
//! `b`); a CSV without a header whose rows are six numbers is read as `ax,ay,az,bx,by,bz` with a
//! warning ([`Project::warnings`]).
//!
//! Groups and gauge: `fixed = true` on any member fixes its whole group (a group moves as one
//! piece); `fixed = true` and `fixed = false` in one group is an error. Without any fixed
//! component the first component's group is fixed, so the assembly cannot drift rigidly.
//!
//! [`Project::load`] (in `project/load.rs`) parses and validates everything before anything
//! runs; each problem is a typed [`RsffdError`](crate::RsffdError) printing as one line that
//! names the file and line or the component. Point clouds are not read here (their paths are kept and checked to exist), except those of
//! components that pairs name by point index, which are read to resolve the indices.
//!
//! References: "[RS-FFD, Eq. N]" is "Virtual Restoration of Ancient Wooden Ships Through
//! Non-rigid 3D Shape Assembly with Ruled-Surface FFD" (docs/design.md lists both papers).

use std::path::{Path, PathBuf};

use ffdkit_geom::Vec3;
use serde::{Deserialize, Serialize};

use crate::constraints::{ConstraintParams, ConstraintWeights, UniformForm};
use crate::ranges::{self, OutOfRange};

mod file;
mod load;
mod pairs;
pub mod sweep;

pub use file::{ComponentEntry, CorrespondenceEntry, ProjectFile};
pub use pairs::{PairRows, PairsCsv, Pick, read_pairs_csv, read_pick_list, write_pairs_csv};

/// Default `a_tel` of the total-elasticity term, `total_sigmoid_a` (`a_tel ξ_th = 50` at
/// `ξ_th = 0.005`: `ς < 10⁻⁴` below 80 % of the threshold). On the synthetic boats it is what
/// makes Exp. 1 approach the truth: on the full 26 × 30 k boat RMS to truth 0.042 → 0.036 m,
/// where Table 1's literal `a = 100` gives 0.042 → 0.168 m (lengths held at their scanned
/// values, stretches never undone; [`ConstraintParams::total_a`]).
pub const DEFAULT_TOTAL_SIGMOID_A: f64 = 10_000.0;

/// The `[parameters]` table: the values in force for a run. Every key is optional; the defaults
/// are the paper's [RS-FFD, Table 1 and Sect. 5.3], except the ffdkit extensions
/// `uniform_form` and `total_sigmoid_a` ([`DEFAULT_TOTAL_SIGMOID_A`]). Serialises (serde) as
/// written in the project file, for the run report.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct Parameters {
    /// Degree of the directrix B-spline (3, a clamped cubic; docs/design.md "Spline order").
    pub degree: usize,
    /// Control points of the directrix (4).
    pub control_points: usize,
    /// Discrete points `n_d` on the directrix (100).
    pub discrete_points: usize,
    /// Anisotropy ratios `r1 : r2 : r3` (fibre, radial, tangential; `[1, 5, 10]`, Eq. 11).
    pub anisotropy: [f64; 3],
    /// `λ`, neighbourhood radius for plane fitting and overlap detection (0.5, input units).
    pub lambda: f64,
    /// `p`, distance penalty where overlap is detected (5, Eq. 12).
    pub penalty: f64,
    /// `ξ_th`, total elasticity threshold (0.005, Eq. 19).
    pub total_elasticity: f64,
    /// `ζ_th`, uniform elasticity threshold (0.05, Eq. 20).
    pub uniform_elasticity: f64,
    /// How `Δζ_j` is measured (relative by default; `"absolute"` is the paper's literal form).
    pub uniform_form: UniformForm,
    /// `θ_th`, bending threshold in radians (0.05, Eq. 21).
    pub bending: f64,
    /// `a`, sigmoid steepness (100).
    pub sigmoid_a: f64,
    /// `a_tel`, the total-elasticity term's own steepness ([`DEFAULT_TOTAL_SIGMOID_A`]; the
    /// same value as `sigmoid_a` is the paper's literal form; see
    /// [`ConstraintParams::total_a`] for why they differ by default).
    pub total_sigmoid_a: f64,
    /// Constraint weights `w_tel, w_uel, w_bnd` (1, 1, 1; Eq. 18).
    pub weights: ConstraintWeights,
    /// Maximum Levenberg–Marquardt iterations (10 000).
    pub max_iterations: usize,
    /// Whether the constraint terms are in the objective.
    pub constraints: bool,
    /// Whether twist angles are optimised.
    pub twist: bool,
    /// Whether overlaps are detected and penalised.
    pub overlap: bool,
}

impl Default for Parameters {
    fn default() -> Self {
        let c = ConstraintParams::default();
        Self {
            degree: 3,
            control_points: 4,
            discrete_points: 100,
            anisotropy: [1.0, 5.0, 10.0],
            lambda: 0.5,
            penalty: 5.0,
            total_elasticity: c.total_threshold,
            uniform_elasticity: c.uniform_threshold,
            uniform_form: c.uniform_form,
            bending: c.bending_threshold,
            sigmoid_a: c.sigmoid_a,
            total_sigmoid_a: DEFAULT_TOTAL_SIGMOID_A,
            weights: c.weights,
            max_iterations: 10_000,
            constraints: true,
            twist: true,
            overlap: true,
        }
    }
}

impl Parameters {
    /// The constraint thresholds, steepness and weights of these parameters.
    pub fn constraint_params(&self) -> ConstraintParams {
        ConstraintParams {
            total_threshold: self.total_elasticity,
            uniform_threshold: self.uniform_elasticity,
            bending_threshold: self.bending,
            sigmoid_a: self.sigmoid_a,
            total_sigmoid_a: Some(self.total_sigmoid_a),
            weights: self.weights,
            uniform_form: self.uniform_form,
        }
    }

    /// Checks every value against its range in [`ranges`]; the first offender.
    ///
    /// # Errors
    /// [`OutOfRange`] naming the key, the value and the range.
    pub fn check(&self) -> Result<(), OutOfRange> {
        ranges::DEGREE.check(self.degree)?;
        ranges::CONTROL_POINTS.check(self.control_points)?;
        if self.control_points <= self.degree {
            return Err(OutOfRange {
                key: "control_points",
                value: self.control_points.to_string(),
                expected: format!("an integer greater than degree ({})", self.degree),
            });
        }
        ranges::DISCRETE_POINTS.check(self.discrete_points)?;
        ranges::MAX_ITERATIONS.check(self.max_iterations)?;
        for r in self.anisotropy {
            ranges::ANISOTROPY.check(r)?;
        }
        ranges::LAMBDA.check(self.lambda)?;
        ranges::PENALTY.check(self.penalty)?;
        ranges::TOTAL_ELASTICITY.check(self.total_elasticity)?;
        ranges::UNIFORM_ELASTICITY.check(self.uniform_elasticity)?;
        ranges::BENDING.check(self.bending)?;
        ranges::SIGMOID_A.check(self.sigmoid_a)?;
        ranges::TOTAL_SIGMOID_A.check(self.total_sigmoid_a)?;
        let w = self.weights;
        for (key, v) in [
            ("weights.total", w.total),
            ("weights.uniform", w.uniform),
            ("weights.bending", w.bending),
        ] {
            ranges::WEIGHT
                .check(v)
                .map_err(|e| OutOfRange { key, ..e })?;
        }
        Ok(())
    }
}

/// One `[[component]]`: a timber (or any deformable piece).
#[derive(Debug, Clone, PartialEq)]
pub struct Component {
    /// Unique name (letters, digits, `_`, `-`, `.`; used for output file names).
    pub name: String,
    /// The cloud file, resolved against the project file's directory.
    pub points: PathBuf,
    /// The optional rest-state cloud (same points, same order), resolved likewise.
    pub rest: Option<PathBuf>,
    /// Whether the component stays where it is (its group's setting).
    pub fixed: bool,
    /// Index into [`Project::groups`].
    pub group: usize,
}

/// Components that deform and move as one piece. A component without `group` is a group of its
/// own, named after it.
#[derive(Debug, Clone, PartialEq)]
pub struct Group {
    /// The group's name.
    pub name: String,
    /// Indices into [`Project::components`], in file order.
    pub members: Vec<usize>,
    /// Whether the group is fixed (the gauge).
    pub fixed: bool,
}

/// One `[[correspondence]]`: pairs of points, the first on component `a`, the second on `b`.
#[derive(Debug, Clone, PartialEq)]
pub struct Correspondence {
    /// Index of component `a` in [`Project::components`].
    pub a: usize,
    /// Index of component `b`.
    pub b: usize,
    /// `(x_a, x_b)` pairs, input units (at least one; none in a [`Project::load_layout`]).
    pub pairs: Vec<(Vec3, Vec3)>,
    /// The CSV file the pairs came from (the `picks_a` list for picking lists), or `None` when
    /// inline.
    pub source: Option<PathBuf>,
    /// The `picks_b` list, when the pairs come from two picking lists.
    pub source_b: Option<PathBuf>,
}

/// A validated project: parameters, components with resolved groups and gauge, correspondences.
#[derive(Debug, Clone, PartialEq)]
pub struct Project {
    /// The project file.
    pub path: PathBuf,
    /// The parameters in force.
    pub parameters: Parameters,
    /// The components in file order.
    pub components: Vec<Component>,
    /// The groups, in order of their first member.
    pub groups: Vec<Group>,
    /// The correspondences in file order.
    pub correspondences: Vec<Correspondence>,
    /// The `[sweep]` table, when given (checked: [`sweep::SweepGrid::check`]).
    pub sweep: Option<sweep::SweepGrid>,
    /// What reading the project guessed (one line each, without the `warning:` prefix); the
    /// caller prints them.
    pub warnings: Vec<String>,
}

impl Project {
    /// Every file the project reads: the project file itself, every component's cloud and
    /// rest cloud, and every pairs file.
    pub fn inputs(&self) -> Vec<&Path> {
        let mut inputs = vec![self.path.as_path()];
        for c in &self.components {
            inputs.push(&c.points);
            inputs.extend(c.rest.as_deref());
        }
        for c in &self.correspondences {
            inputs.extend(c.source.as_deref());
            inputs.extend(c.source_b.as_deref());
        }
        inputs
    }

    /// The index of the component called `name`.
    pub fn component_index(&self, name: &str) -> Option<usize> {
        self.components.iter().position(|c| c.name == name)
    }
}
