//! Reading a project: [`Project::load`] and [`Project::parse`] (the file as written, every
//! check before anything runs), [`Project::load_layout`] (correspondences still without pairs),
//! and the clouds read to resolve pairs given by point index.

use std::collections::HashMap;
use std::path::{Path, PathBuf};

use ffdkit_geom::Vec3;
use serde::Deserialize;
use toml::Spanned;

use super::pairs::inline_pairs;
use super::{
    Component, Correspondence, Group, PairRows, Parameters, Pick, Project, read_pairs_csv,
    read_pick_list, sweep,
};
use crate::RsffdError;
use crate::ranges;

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

/// 1-based line of byte offset `at` in `text`.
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
}
