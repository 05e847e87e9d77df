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
//! [`Project::load`] parses and validates everything before anything runs; each problem is a
//! typed [`RsffdError`] printing as one line that names the file and line or the component.
//! Point clouds are not read here (their paths are kept and checked to exist), except those of
//! components that pairs name by point index, which are read to resolve the indices.
//!
//! References: "[RS-FFD, Eq. N]" is "Virtual Restoration of Ancient Wooden Ships Through
//! Non-rigid 3D Shape Assembly with Ruled-Surface FFD" (docs/design.md lists both papers).

use std::collections::HashMap;
use std::path::{Path, PathBuf};

use ffdkit_geom::Vec3;
use serde::{Deserialize, Serialize};
use toml::Spanned;

use crate::RsffdError;
use crate::constraints::{ConstraintParams, ConstraintWeights, UniformForm};
use crate::ranges::{self, OutOfRange};

mod file;
mod pairs;
pub mod sweep;

pub use file::{ComponentEntry, CorrespondenceEntry, ProjectFile};
use pairs::inline_pairs;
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

/// Command-line overrides of the project's parameters (`--max-iterations`, `--no-constraints`,
/// `--no-twist`, `--no-overlap`).
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct Overrides {
    /// Replaces `max_iterations` when given.
    pub max_iterations: Option<usize>,
    /// Turns the constraint terms off.
    pub no_constraints: bool,
    /// Turns twist off.
    pub no_twist: bool,
    /// Turns overlap detection off.
    pub no_overlap: bool,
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
    /// The parameters in force (after [`Project::override_with`]).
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

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawProject {
    #[serde(default)]
    parameters: Parameters,
    #[serde(default, rename = "component")]
    components: Vec<RawComponent>,
    #[serde(default, rename = "correspondence")]
    correspondences: Vec<RawCorrespondence>,
    sweep: Option<sweep::SweepGrid>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawComponent {
    name: Spanned<String>,
    points: Spanned<PathBuf>,
    fixed: Option<bool>,
    group: Option<String>,
    rest: Option<Spanned<PathBuf>>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawCorrespondence {
    a: Spanned<String>,
    b: Spanned<String>,
    pairs: Option<Spanned<toml::Value>>,
    picks_a: Option<Spanned<String>>,
    picks_b: Option<Spanned<String>>,
}

/// The clouds of the components that pairs name by point index, read once each when first
/// needed (point indices can only be resolved against the clouds).
struct CloudCache(Vec<Option<Vec<Vec3>>>);

impl CloudCache {
    fn new(n: usize) -> CloudCache {
        CloudCache(vec![None; n])
    }

    /// `pick` on component `i` as a point; `file` and `line` name the row for errors.
    fn pick(
        &mut self,
        components: &[Component],
        i: usize,
        pick: Pick,
        file: &Path,
        line: usize,
    ) -> Result<Vec3, RsffdError> {
        let k = match pick {
            Pick::Point(p) => return Ok(p),
            Pick::Index(k) => k,
        };
        let c = &components[i];
        if self.0[i].is_none() {
            let cloud =
                ffdkit_geom::io::read_cloud(&c.points).map_err(|e| RsffdError::ComponentSetup {
                    component: c.name.clone(),
                    source: Box::new(e.into()),
                })?;
            self.0[i] = Some(cloud.positions);
        }
        let points = self.0[i].as_deref().unwrap_or_default();
        points.get(k).copied().ok_or_else(|| RsffdError::PairsFile {
            file: file.to_path_buf(),
            line,
            message: format!(
                "point index {k} is out of range: component {} ({}) has {} points, indices 0 to {}",
                c.name,
                c.points.display(),
                points.len(),
                points.len().saturating_sub(1)
            ),
        })
    }
}

/// 1-based line of byte offset `at` in `text`.
/// `Ok` while a project's pairs so far, `total`, are within [`ranges::MAX_PAIRS`]; else the
/// error naming `file` and the `line` of the correspondence that passed it.
fn within_pair_limit(total: usize, file: &Path, line: usize) -> Result<(), RsffdError> {
    if total > ranges::MAX_PAIRS {
        return Err(RsffdError::InlinePairs {
            file: file.to_path_buf(),
            line,
            message: format!(
                "{total} pairs so far; a project holds at most {} pairs in all",
                ranges::MAX_PAIRS
            ),
        });
    }
    Ok(())
}

fn line_of(text: &str, at: usize) -> usize {
    text[..at.min(text.len())]
        .bytes()
        .filter(|&b| b == b'\n')
        .count()
        + 1
}

/// Whether `name` is safe as a file name on every platform we write to.
fn valid_name(name: &str) -> bool {
    !name.is_empty()
        && !name.starts_with('.')
        && name
            .chars()
            .all(|c| c.is_ascii_alphanumeric() || matches!(c, '_' | '-' | '.'))
}

impl Project {
    /// Reads and validates the project file at `path`.
    ///
    /// # Errors
    /// [`RsffdError::ProjectRead`] if it cannot be read; otherwise as [`Project::parse`].
    pub fn load(path: impl AsRef<Path>) -> Result<Project, RsffdError> {
        let path = path.as_ref();
        let text = std::fs::read_to_string(path).map_err(|source| RsffdError::ProjectRead {
            file: path.to_path_buf(),
            source,
        })?;
        Self::parse(&text, path)
    }

    /// Parses and validates project `text` as if read from `path` (relative paths inside resolve
    /// against `path`'s directory; errors name `path`). Reads the pairs CSV files and checks that
    /// every cloud file exists.
    ///
    /// # Errors
    /// [`RsffdError::ProjectSyntax`] (TOML or type error, unknown key),
    /// [`RsffdError::ProjectParameter`], [`RsffdError::NoComponents`],
    /// [`RsffdError::InvalidComponentName`], [`RsffdError::DuplicateComponent`],
    /// [`RsffdError::MissingFile`], [`RsffdError::MixedGroup`], [`RsffdError::NoCorrespondences`],
    /// [`RsffdError::UnknownComponent`], [`RsffdError::SelfCorrespondence`],
    /// [`RsffdError::InlinePairs`], [`RsffdError::PairsFile`].
    pub fn parse(text: &str, path: &Path) -> Result<Project, RsffdError> {
        Self::parse_with(text, path, false)
    }

    /// Reads a project whose correspondences may lack `pairs` (or be absent): the layout that
    /// `ffdkit pairs propose` fills in. Correspondences without pairs have empty `pairs`.
    ///
    /// # Errors
    /// As [`Project::load`], except for [`RsffdError::NoCorrespondences`] and missing `pairs`.
    pub fn load_layout(path: impl AsRef<Path>) -> Result<Project, RsffdError> {
        let path = path.as_ref();
        let text = std::fs::read_to_string(path).map_err(|source| RsffdError::ProjectRead {
            file: path.to_path_buf(),
            source,
        })?;
        Self::parse_with(&text, path, true)
    }

    /// [`Project::parse`]; `layout` allows correspondences without pairs, and none at all.
    fn parse_with(text: &str, path: &Path, layout: bool) -> Result<Project, RsffdError> {
        let file = path.to_path_buf();
        let raw: RawProject = toml::from_str(text).map_err(|e| RsffdError::ProjectSyntax {
            file: file.clone(),
            line: e.span().map(|s| line_of(text, s.start)),
            message: e.message().trim().to_string(),
        })?;
        raw.parameters
            .check()
            .map_err(|e| RsffdError::ProjectParameter {
                file: file.clone(),
                key: e.key,
                value: e.value,
                expected: e.expected,
            })?;
        if let Some(grid) = &raw.sweep {
            grid.check().map_err(|e| RsffdError::ProjectSweep {
                file: file.clone(),
                key: e.key,
                value: e.value,
                expected: e.expected,
            })?;
        }
        let dir = path.parent().unwrap_or(Path::new(""));
        let line = |span: std::ops::Range<usize>| line_of(text, span.start);

        if raw.components.is_empty() {
            return Err(RsffdError::NoComponents { file });
        }
        let mut index: HashMap<&str, usize> = HashMap::new();
        let mut components = Vec::with_capacity(raw.components.len());
        let mut groups: Vec<Group> = Vec::new();
        let mut group_index: HashMap<&str, usize> = HashMap::new();
        // Per group: the first component that says fixed = true / fixed = false.
        let mut said: Vec<[Option<usize>; 2]> = Vec::new();
        for (i, c) in raw.components.iter().enumerate() {
            let name = c.name.get_ref().as_str();
            let at = line(c.name.span());
            if !valid_name(name) {
                return Err(RsffdError::InvalidComponentName {
                    file,
                    line: at,
                    name: name.into(),
                });
            }
            if index.insert(name, i).is_some() {
                return Err(RsffdError::DuplicateComponent {
                    file,
                    line: at,
                    name: name.into(),
                });
            }
            let resolve = |p: &Spanned<PathBuf>, what: &'static str| {
                let full = dir.join(p.get_ref());
                if full.is_file() {
                    Ok(full)
                } else {
                    Err(RsffdError::MissingFile {
                        file: file.clone(),
                        line: line(p.span()),
                        component: name.into(),
                        what,
                        path: full,
                    })
                }
            };
            let points = resolve(&c.points, "points")?;
            let rest = c.rest.as_ref().map(|r| resolve(r, "rest")).transpose()?;
            let g = match &c.group {
                Some(gname) => *group_index.entry(gname.as_str()).or_insert_with(|| {
                    groups.push(Group {
                        name: gname.clone(),
                        members: Vec::new(),
                        fixed: false,
                    });
                    said.push([None; 2]);
                    groups.len() - 1
                }),
                None => {
                    groups.push(Group {
                        name: name.into(),
                        members: Vec::new(),
                        fixed: false,
                    });
                    said.push([None; 2]);
                    groups.len() - 1
                }
            };
            groups[g].members.push(i);
            if let Some(fixed) = c.fixed {
                said[g][usize::from(fixed)].get_or_insert(i);
            }
            components.push(Component {
                name: name.into(),
                points,
                rest,
                fixed: false,
                group: g,
            });
        }

        for (g, group) in groups.iter_mut().enumerate() {
            if let [Some(free), Some(fixed)] = said[g] {
                return Err(RsffdError::MixedGroup {
                    file,
                    group: group.name.clone(),
                    fixed: components[fixed].name.clone(),
                    free: components[free].name.clone(),
                });
            }
            group.fixed = said[g][1].is_some();
        }
        // Gauge: without any fixed group the first component's group stays put.
        if !groups.iter().any(|g| g.fixed) {
            groups[components[0].group].fixed = true;
        }
        for c in &mut components {
            c.fixed = groups[c.group].fixed;
        }

        if raw.correspondences.is_empty() && !layout {
            return Err(RsffdError::NoCorrespondences { file });
        }
        let known = || {
            components
                .iter()
                .map(|c| c.name.as_str())
                .collect::<Vec<_>>()
                .join(", ")
        };
        let mut correspondences = Vec::with_capacity(raw.correspondences.len());
        let mut total_pairs = 0;
        let mut warnings = Vec::new();
        let mut clouds = CloudCache::new(components.len());
        for corr in &raw.correspondences {
            let find = |n: &Spanned<String>| {
                index.get(n.get_ref().as_str()).copied().ok_or_else(|| {
                    RsffdError::UnknownComponent {
                        file: file.clone(),
                        line: line(n.span()),
                        name: n.get_ref().clone(),
                        known: known(),
                    }
                })
            };
            let (a, b) = (find(&corr.a)?, find(&corr.b)?);
            if a == b {
                return Err(RsffdError::SelfCorrespondence {
                    file,
                    line: line(corr.a.span()),
                    name: components[a].name.clone(),
                });
            }
            if let (Some(picks_a), Some(picks_b)) = (&corr.picks_a, &corr.picks_b) {
                if corr.pairs.is_some() {
                    return Err(RsffdError::InlinePairs {
                        file,
                        line: line(picks_a.span()),
                        message: "give pairs, or picks_a and picks_b, not both".into(),
                    });
                }
                let (fa, fb) = (dir.join(picks_a.get_ref()), dir.join(picks_b.get_ref()));
                let (la, lb) = (read_pick_list(&fa)?, read_pick_list(&fb)?);
                if la.len() != lb.len() {
                    return Err(RsffdError::InlinePairs {
                        file,
                        line: line(picks_b.span()),
                        message: format!(
                            "picks_a {} has {} points, picks_b {} has {}; the lists are matched \
                             row by row",
                            fa.display(),
                            la.len(),
                            fb.display(),
                            lb.len()
                        ),
                    });
                }
                total_pairs += la.len();
                within_pair_limit(total_pairs, &file, line(picks_a.span()))?;
                let mut pairs = Vec::with_capacity(la.len());
                for ((na, pa), (nb, pb)) in la.into_iter().zip(lb) {
                    pairs.push((
                        clouds.pick(&components, a, pa, &fa, na)?,
                        clouds.pick(&components, b, pb, &fb, nb)?,
                    ));
                }
                correspondences.push(Correspondence {
                    a,
                    b,
                    pairs,
                    source: Some(fa),
                    source_b: Some(fb),
                });
                continue;
            }
            if let Some(one) = corr.picks_a.as_ref().or(corr.picks_b.as_ref()) {
                return Err(RsffdError::InlinePairs {
                    file,
                    line: line(one.span()),
                    message: "picks_a and picks_b go together (two picking lists matched row \
                              by row)"
                        .into(),
                });
            }
            let Some(given) = &corr.pairs else {
                if layout {
                    correspondences.push(Correspondence {
                        a,
                        b,
                        pairs: Vec::new(),
                        source: None,
                        source_b: None,
                    });
                    continue;
                }
                return Err(RsffdError::InlinePairs {
                    file,
                    line: line(corr.a.span()),
                    message: "correspondence has no pairs; give a CSV path or rows, or let \
                              `ffdkit pairs propose` write them"
                        .into(),
                });
            };
            let at = line(given.span());
            let (pairs, source) = match given.get_ref() {
                toml::Value::String(p) => {
                    let csv = dir.join(p);
                    if !csv.is_file() {
                        return Err(RsffdError::InlinePairs {
                            file,
                            line: at,
                            message: format!(
                                "pairs file {} not found",
                                crate::error::escaped(&csv)
                            ),
                        });
                    }
                    let read = read_pairs_csv(&csv)?;
                    warnings.extend(read.warning);
                    let pairs = match read.rows {
                        PairRows::Points(pairs) => pairs,
                        PairRows::Indices(rows) => rows
                            .into_iter()
                            .map(|(n, ia, ib)| {
                                Ok((
                                    clouds.pick(&components, a, Pick::Index(ia), &csv, n)?,
                                    clouds.pick(&components, b, Pick::Index(ib), &csv, n)?,
                                ))
                            })
                            .collect::<Result<_, RsffdError>>()?,
                    };
                    (pairs, Some(csv))
                }
                toml::Value::Array(rows) => (inline_pairs(rows, &file, at)?, None),
                other => {
                    return Err(RsffdError::InlinePairs {
                        file,
                        line: at,
                        message: format!(
                            "pairs must be a CSV path or an array of [ax, ay, az, bx, by, bz] rows (found {})",
                            other.type_str()
                        ),
                    });
                }
            };
            total_pairs += pairs.len();
            within_pair_limit(total_pairs, &file, at)?;
            correspondences.push(Correspondence {
                a,
                b,
                pairs,
                source,
                source_b: None,
            });
        }

        Ok(Project {
            path: file,
            parameters: raw.parameters,
            components,
            groups,
            correspondences,
            sweep: raw.sweep,
            warnings,
        })
    }

    /// Applies command-line overrides: `max_iterations` when given; the `no_*` flags switch the
    /// corresponding feature off (they never switch one on).
    pub fn override_with(&mut self, overrides: &Overrides) {
        let p = &mut self.parameters;
        if let Some(n) = overrides.max_iterations {
            p.max_iterations = n;
        }
        p.constraints &= !overrides.no_constraints;
        p.twist &= !overrides.no_twist;
        p.overlap &= !overrides.no_overlap;
    }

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
