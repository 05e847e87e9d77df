//! The project file's written form: [`ProjectFile`] serialises (serde) to the TOML that
//! [`Project::parse`](super::Project::parse) reads, so a written project always parses.

use std::path::PathBuf;

use serde::Serialize;

use super::Parameters;
use crate::RsffdError;

/// A project file to write: parameters, components and correspondences, with paths relative to
/// the file's folder.
///
/// ```
/// use ffdkit_rsffd::project::{ComponentEntry, CorrespondenceEntry, Parameters, ProjectFile};
/// let file = ProjectFile {
///     parameters: Parameters::default(),
///     components: vec![
///         ComponentEntry::new("a", "a.ply").fixed(),
///         ComponentEntry::new("b", "b.ply"),
///     ],
///     correspondences: vec![CorrespondenceEntry {
///         a: "a".into(),
///         b: "b".into(),
///         pairs: "pairs/a-b.csv".into(),
///     }],
/// };
/// let text = file.to_toml()?;
/// assert!(text.contains("[[component]]\nname = \"a\"\npoints = \"a.ply\"\nfixed = true\n"));
/// # Ok::<(), ffdkit_rsffd::RsffdError>(())
/// ```
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ProjectFile {
    /// The `[parameters]` table, written in full.
    pub parameters: Parameters,
    /// The `[[component]]` entries, in order.
    #[serde(rename = "component")]
    pub components: Vec<ComponentEntry>,
    /// The `[[correspondence]]` entries, in order.
    #[serde(rename = "correspondence")]
    pub correspondences: Vec<CorrespondenceEntry>,
}

/// One `[[component]]` entry (the keys of the module documentation of [`super`]).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ComponentEntry {
    /// The component's name (a file-name-safe word).
    pub name: String,
    /// Its point cloud.
    pub points: PathBuf,
    /// Whether its group is fixed (omitted when `None`).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub fixed: Option<bool>,
    /// Its group (omitted when `None`).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub group: Option<String>,
    /// Its rest cloud (omitted when `None`).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub rest: Option<PathBuf>,
}

impl ComponentEntry {
    /// A free component `name` with cloud `points`, no group, no rest cloud.
    pub fn new(name: impl Into<String>, points: impl Into<PathBuf>) -> Self {
        Self {
            name: name.into(),
            points: points.into(),
            fixed: None,
            group: None,
            rest: None,
        }
    }

    /// The same entry with `fixed = true`.
    pub fn fixed(self) -> Self {
        Self {
            fixed: Some(true),
            ..self
        }
    }
}

/// One `[[correspondence]]` entry: the pairs between components `a` and `b` in a CSV file.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct CorrespondenceEntry {
    /// The first component's name.
    pub a: String,
    /// The second component's name.
    pub b: String,
    /// The pairs file (header `ax,ay,az,bx,by,bz`).
    pub pairs: PathBuf,
}

impl ProjectFile {
    /// The project as TOML text.
    ///
    /// # Errors
    /// [`RsffdError::ProjectWrite`] if a path is not valid UTF-8.
    pub fn to_toml(&self) -> Result<String, RsffdError> {
        toml::to_string(self).map_err(|e| RsffdError::ProjectWrite {
            message: e.to_string(),
        })
    }
}
