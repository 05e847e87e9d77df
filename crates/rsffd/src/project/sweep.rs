//! The `[sweep]` table: a small grid of constraint settings whose assemblies are shown side by
//! side (`ffdkit sweep`).
//!
//! The paper runs its Exp. 1 "to examine the possibility that alternative solutions to the overall
//! shape of the boat can be obtained" and notes that the solution is not unique [RS-FFD, Sect. 5].
//! A sweep makes that family visible: every combination of the listed thresholds of total
//! elasticity `ξ_th` [RS-FFD, Eq. 14], uniform elasticity `ζ_th` [Eq. 15] and bending `θ_th`
//! [Eq. 16–17], with and without twist [Eq. 8], is one alternative; an axis left empty keeps the
//! project's own value.
//!
//! ```toml
//! [sweep]
//! total_elasticity = [0.0025, 0.005, 0.01]
//! twist = [true, false]
//! ```
//!
//! ```
//! use ffdkit_rsffd::project::Parameters;
//! use ffdkit_rsffd::project::sweep::SweepGrid;
//!
//! let grid = SweepGrid { total_elasticity: vec![0.0025, 0.01], twist: vec![true, false], ..SweepGrid::default() };
//! let runs = grid.alternatives(&Parameters::default())?;
//! assert_eq!(runs.len(), 4);
//! assert_eq!(runs[0].name, "01-total0.0025");
//! assert_eq!(runs[3].name, "04-total0.01-notwist");
//! assert!(!runs[3].parameters.twist);
//! # Ok::<(), ffdkit_rsffd::ranges::OutOfRange>(())
//! ```

use serde::{Deserialize, Serialize};

use crate::project::Parameters;
use crate::ranges::{self, OutOfRange};

/// Most alternatives in one sweep: each is a whole assembly with its own run folder.
pub const MAX_ALTERNATIVES: usize = 64;

/// The grid: per axis the values to try; an empty axis keeps the project's value.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SweepGrid {
    /// Thresholds `ξ_th` of the total elasticity [RS-FFD, Eq. 14] (relative length change).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub total_elasticity: Vec<f64>,
    /// Thresholds `ζ_th` of the uniform elasticity [RS-FFD, Eq. 15].
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub uniform_elasticity: Vec<f64>,
    /// Thresholds `θ_th` of the bending [RS-FFD, Eq. 16–17] (radians).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub bending: Vec<f64>,
    /// With (`true`) and/or without (`false`) twist [RS-FFD, Eq. 8].
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub twist: Vec<bool>,
}

/// One alternative of a sweep: the project's parameters with one grid point applied.
#[derive(Debug, Clone, PartialEq)]
pub struct Alternative {
    /// A file-name-safe name, numbered in grid order: `01-total0.0025-notwist`.
    pub name: String,
    /// What differs from the project, in words: `total_elasticity 0.0025, no twist`.
    pub label: String,
    /// The parameters of this run.
    pub parameters: Parameters,
}

impl SweepGrid {
    /// The grid used when neither the project nor the command line gives one: the total
    /// elasticity threshold halved, as given and doubled, each with and without twist (six
    /// runs: the two settings the paper itself contrasts, [RS-FFD, Table 2, Fig. 18]).
    pub fn default_for(parameters: &Parameters) -> SweepGrid {
        let t = parameters.total_elasticity;
        SweepGrid {
            total_elasticity: vec![0.5 * t, t, 2.0 * t],
            twist: vec![true, false],
            ..SweepGrid::default()
        }
    }

    /// Whether no axis lists a value.
    pub fn is_empty(&self) -> bool {
        self.total_elasticity.is_empty()
            && self.uniform_elasticity.is_empty()
            && self.bending.is_empty()
            && self.twist.is_empty()
    }

    /// `self` with every non-empty axis of `other` in place of its own.
    pub fn overridden_by(&self, other: &SweepGrid) -> SweepGrid {
        let pick = |a: &Vec<f64>, b: &Vec<f64>| if b.is_empty() { a.clone() } else { b.clone() };
        SweepGrid {
            total_elasticity: pick(&self.total_elasticity, &other.total_elasticity),
            uniform_elasticity: pick(&self.uniform_elasticity, &other.uniform_elasticity),
            bending: pick(&self.bending, &other.bending),
            twist: if other.twist.is_empty() {
                self.twist.clone()
            } else {
                other.twist.clone()
            },
        }
    }

    /// Checks every value against its parameter's range, that no axis repeats a value, and
    /// that the grid has at most [`MAX_ALTERNATIVES`] points.
    ///
    /// # Errors
    /// [`OutOfRange`] naming the axis (`total_elasticity`, …, or `alternatives` for the grid's
    /// size), the value and the range.
    pub fn check(&self) -> Result<(), OutOfRange> {
        let axes = [
            (
                "total_elasticity",
                &self.total_elasticity,
                ranges::TOTAL_ELASTICITY,
            ),
            (
                "uniform_elasticity",
                &self.uniform_elasticity,
                ranges::UNIFORM_ELASTICITY,
            ),
            ("bending", &self.bending, ranges::BENDING),
        ];
        for (key, values, range) in axes {
            for (i, &v) in values.iter().enumerate() {
                range.check(v).map_err(|e| OutOfRange { key, ..e })?;
                if values[..i].contains(&v) {
                    return Err(OutOfRange {
                        key,
                        value: v.to_string(),
                        expected: "each value once".into(),
                    });
                }
            }
        }
        if self.twist.len() == 2 && self.twist[0] == self.twist[1] || self.twist.len() > 2 {
            return Err(OutOfRange {
                key: "twist",
                value: format!("{:?}", self.twist),
                expected: "[true], [false] or [true, false]".into(),
            });
        }
        let count = self.count();
        if count > MAX_ALTERNATIVES {
            return Err(OutOfRange {
                key: "alternatives",
                value: count.to_string(),
                expected: format!("at most {MAX_ALTERNATIVES} (the product of the axes' lengths)"),
            });
        }
        Ok(())
    }

    /// The number of grid points (an empty axis counts as one).
    pub fn count(&self) -> usize {
        [
            self.total_elasticity.len(),
            self.uniform_elasticity.len(),
            self.bending.len(),
            self.twist.len(),
        ]
        .iter()
        .map(|&n| n.max(1))
        .product()
    }

    /// Every grid point applied to `base`, in grid order (total elasticity slowest, twist
    /// fastest).
    ///
    /// # Errors
    /// As [`SweepGrid::check`].
    pub fn alternatives(&self, base: &Parameters) -> Result<Vec<Alternative>, OutOfRange> {
        self.check()?;
        let axis = |values: &[f64]| -> Vec<Option<f64>> {
            if values.is_empty() {
                vec![None]
            } else {
                values.iter().copied().map(Some).collect()
            }
        };
        let twists: Vec<Option<bool>> = if self.twist.is_empty() {
            vec![None]
        } else {
            self.twist.iter().copied().map(Some).collect()
        };
        let mut out = Vec::with_capacity(self.count());
        for total in axis(&self.total_elasticity) {
            for uniform in axis(&self.uniform_elasticity) {
                for bending in axis(&self.bending) {
                    for &twist in &twists {
                        let mut parameters = base.clone();
                        let (mut tags, mut words) = (Vec::new(), Vec::new());
                        let mut set = |v: Option<f64>, tag: &str, key: &str, slot: &mut f64| {
                            if let Some(v) = v {
                                *slot = v;
                                tags.push(format!("{tag}{v}"));
                                words.push(format!("{key} {v}"));
                            }
                        };
                        set(
                            total,
                            "total",
                            "total_elasticity",
                            &mut parameters.total_elasticity,
                        );
                        set(
                            uniform,
                            "uniform",
                            "uniform_elasticity",
                            &mut parameters.uniform_elasticity,
                        );
                        set(bending, "bending", "bending", &mut parameters.bending);
                        if let Some(t) = twist {
                            parameters.twist = t;
                            if !t {
                                tags.push("notwist".into());
                                words.push("no twist".into());
                            } else if self.twist.len() == 1 {
                                words.push("twist".into());
                            }
                        }
                        let n = out.len() + 1;
                        let name = if tags.is_empty() {
                            format!("{n:02}")
                        } else {
                            format!("{n:02}-{}", tags.join("-"))
                        };
                        let label = if words.is_empty() {
                            "the project's settings".to_string()
                        } else {
                            words.join(", ")
                        };
                        out.push(Alternative {
                            name,
                            label,
                            parameters,
                        });
                    }
                }
            }
        }
        Ok(out)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_grid_is_the_product_of_its_axes_in_order() {
        let grid = SweepGrid {
            total_elasticity: vec![0.002, 0.004],
            bending: vec![0.02, 0.05, 0.1],
            twist: vec![false],
            ..SweepGrid::default()
        };
        let base = Parameters::default();
        let runs = grid.alternatives(&base).unwrap();
        assert_eq!(runs.len(), 6);
        assert_eq!(grid.count(), 6);
        let got: Vec<(f64, f64, bool)> = runs
            .iter()
            .map(|r| {
                (
                    r.parameters.total_elasticity,
                    r.parameters.bending,
                    r.parameters.twist,
                )
            })
            .collect();
        assert_eq!(got[0], (0.002, 0.02, false));
        assert_eq!(got[2], (0.002, 0.1, false));
        assert_eq!(got[3], (0.004, 0.02, false));
        // Axes not in the grid keep the project's values.
        assert!(
            runs.iter()
                .all(|r| r.parameters.uniform_elasticity == base.uniform_elasticity)
        );
        assert_eq!(runs[4].name, "05-total0.004-bending0.05-notwist");
        assert_eq!(
            runs[4].label,
            "total_elasticity 0.004, bending 0.05, no twist"
        );
        let mut names: Vec<&str> = runs.iter().map(|r| r.name.as_str()).collect();
        names.dedup();
        assert_eq!(names.len(), 6);
    }

    #[test]
    fn the_default_grid_brackets_the_projects_threshold() {
        let base = Parameters::default();
        let runs = SweepGrid::default_for(&base).alternatives(&base).unwrap();
        assert_eq!(runs.len(), 6);
        assert!(runs.iter().any(|r| r.parameters == base));
        assert_eq!(runs.iter().filter(|r| !r.parameters.twist).count(), 3);
    }

    #[test]
    fn bad_grids_are_refused_with_their_key() {
        let neg = SweepGrid {
            bending: vec![-1.0],
            ..SweepGrid::default()
        };
        assert_eq!(neg.check().unwrap_err().key, "bending");
        let twice = SweepGrid {
            total_elasticity: vec![0.01, 0.01],
            ..SweepGrid::default()
        };
        assert_eq!(twice.check().unwrap_err().key, "total_elasticity");
        let twist = SweepGrid {
            twist: vec![true, true],
            ..SweepGrid::default()
        };
        assert_eq!(twist.check().unwrap_err().key, "twist");
        let big = SweepGrid {
            total_elasticity: (1..=9).map(|i| i as f64 * 1e-3).collect(),
            uniform_elasticity: (1..=9).map(|i| i as f64 * 1e-2).collect(),
            ..SweepGrid::default()
        };
        let e = big.check().unwrap_err();
        assert_eq!((e.key, e.value.as_str()), ("alternatives", "81"));
    }

    #[test]
    fn flags_replace_the_tables_axes_one_by_one() {
        let table = SweepGrid {
            total_elasticity: vec![0.01],
            twist: vec![true, false],
            ..SweepGrid::default()
        };
        let flags = SweepGrid {
            total_elasticity: vec![0.02, 0.03],
            ..SweepGrid::default()
        };
        let g = table.overridden_by(&flags);
        assert_eq!(g.total_elasticity, vec![0.02, 0.03]);
        assert_eq!(g.twist, vec![true, false]);
        assert!(SweepGrid::default().is_empty() && !g.is_empty());
    }
}
