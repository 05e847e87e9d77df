//! Input meshes as the commands name them: a mesh file, or a built-in shape
//! `builtin:NAME[?res=N]` (sphere, cube, cylinder, cone, torus, tri-prism).
//!
//! A name is resolved once ([`MeshSource::parse`]) into a [`MeshSource`] (the file's absolute path, or the shape and
//! its resolution), which is what a run records: `ffdkit report` loads the same source and so
//! rebuilds exactly the mesh that ran.

use std::path::{Path, PathBuf};

use anyhow::{Context, Result, bail};
use ffdkit_geom::TriMesh;
use ffdkit_geom::io;
use ffdkit_geom::primitives::Primitive;
use ffdkit_rsffd::ranges::BUILTIN_RESOLUTION;
use serde::{Deserialize, Serialize};

/// Where a mesh comes from, resolved.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case", tag = "kind")]
pub enum MeshSource {
    /// A mesh file (absolute when it could be resolved).
    File {
        /// The file.
        path: PathBuf,
    },
    /// A built-in shape.
    Builtin {
        /// The shape's name (`sphere`, `cube`, …).
        shape: String,
        /// Its resolution (segments around; [`Primitive::mesh`]).
        resolution: usize,
    },
}

impl MeshSource {
    /// Resolves `spec`: `builtin:NAME[?res=N]` (at `default_res` without `?res=N`) or a file.
    ///
    /// # Errors
    /// An unknown shape, or a `?res=` that is not a resolution in [3, 1024].
    pub fn parse(spec: &str, default_res: usize) -> Result<MeshSource> {
        let Some(rest) = spec.strip_prefix("builtin:") else {
            let path = Path::new(spec);
            return Ok(MeshSource::File {
                path: std::fs::canonicalize(path).unwrap_or_else(|_| path.to_path_buf()),
            });
        };
        let (name, res) = match rest.split_once('?') {
            None => (rest, default_res),
            Some((name, query)) => {
                let Some(value) = query.strip_prefix("res=") else {
                    bail!(
                        "{spec}: cannot read {query:?}; write builtin:{name}?res=N with N a whole number"
                    );
                };
                (
                    name,
                    BUILTIN_RESOLUTION.parse(value).with_context(|| {
                        format!("{spec}: cannot use res={value}; write builtin:{name}?res=N")
                    })?,
                )
            }
        };
        let shape: Primitive = name.parse()?;
        Ok(MeshSource::Builtin {
            shape: shape.name().to_string(),
            resolution: res,
        })
    }

    /// The mesh: the file read, or the shape built at its resolution.
    ///
    /// # Errors
    /// An unreadable file, one without triangles, or an unknown shape.
    pub fn load(&self) -> Result<TriMesh> {
        match self {
            MeshSource::File { path } => Ok(io::read(path)?.into_mesh(path)?),
            MeshSource::Builtin { shape, resolution } => {
                Ok(shape.parse::<Primitive>()?.mesh(*resolution)?)
            }
        }
    }

    /// The file, when the source is one.
    pub fn path(&self) -> Option<&Path> {
        match self {
            MeshSource::File { path } => Some(path),
            MeshSource::Builtin { .. } => None,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn builtin_names_resolve_to_shape_and_resolution() {
        assert_eq!(
            MeshSource::parse("builtin:sphere", 24).unwrap(),
            MeshSource::Builtin {
                shape: "sphere".into(),
                resolution: 24
            }
        );
        let source = MeshSource::parse("builtin:cube?res=5", 24).unwrap();
        assert_eq!(
            source,
            MeshSource::Builtin {
                shape: "cube".into(),
                resolution: 5
            }
        );
        assert_eq!(source.load().unwrap(), Primitive::Cube.mesh(5).unwrap());
        for bad in ["builtin:sphere?n=3", "builtin:sphere?res=2", "builtin:blob"] {
            assert!(MeshSource::parse(bad, 24).is_err(), "{bad}");
        }
    }

    #[test]
    fn a_recorded_source_loads_the_same_mesh() {
        let dir = tempfile::tempdir().unwrap();
        let file = dir.path().join("m.ply");
        io::write_mesh(&file, &Primitive::Torus.mesh(8).unwrap()).unwrap();
        let source = MeshSource::parse(file.to_str().unwrap(), 24).unwrap();
        let m = source.load().unwrap();
        let json = serde_json::to_string(&source).unwrap();
        assert!(json.contains("\"kind\":\"file\""), "{json}");
        let back: MeshSource = serde_json::from_str(&json).unwrap();
        assert_eq!(back.load().unwrap().vertices, m.vertices);
        assert!(back.path().unwrap().is_absolute());
        let b = MeshSource::parse("builtin:cone", 9).unwrap();
        let again: MeshSource = serde_json::from_str(&serde_json::to_string(&b).unwrap()).unwrap();
        assert_eq!(again.load().unwrap(), Primitive::Cone.mesh(9).unwrap());
    }
}
