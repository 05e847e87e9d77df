//! Indexed triangle meshes.

use crate::Vec3;
use crate::cloud::bounds_of;
use crate::error::GeomError;

/// An indexed triangle mesh. Triangles are counter-clockwise seen from outside for closed meshes.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct TriMesh {
    /// Vertex positions.
    pub vertices: Vec<Vec3>,
    /// Vertex indices of each triangle.
    pub triangles: Vec<[u32; 3]>,
}

impl TriMesh {
    /// A mesh from its parts (not validated; see [`TriMesh::validate`]).
    pub fn new(vertices: Vec<Vec3>, triangles: Vec<[u32; 3]>) -> Self {
        TriMesh {
            vertices,
            triangles,
        }
    }

    /// Checks: at least one triangle, finite vertices, indices in range. `what` names the data.
    pub fn validate(&self, what: &str) -> Result<(), GeomError> {
        if self.triangles.is_empty() {
            return Err(GeomError::Degenerate {
                what: what.into(),
                message: "the mesh has no triangles".into(),
            });
        }
        for (index, p) in self.vertices.iter().enumerate() {
            if let Some(&value) = p.iter().find(|c| !c.is_finite()) {
                return Err(GeomError::NonFinite {
                    what: what.into(),
                    index,
                    value,
                });
            }
        }
        let n = self.vertices.len();
        if let Some((t, tri)) = self
            .triangles
            .iter()
            .enumerate()
            .find(|(_, tri)| tri.iter().any(|&i| i as usize >= n))
        {
            return Err(GeomError::Degenerate {
                what: what.into(),
                message: format!(
                    "triangle {t} refers to vertex {tri:?}, but there are only {n} vertices"
                ),
            });
        }
        Ok(())
    }

    /// The three corner positions of triangle `t`.
    pub fn corners(&self, t: usize) -> [Vec3; 3] {
        self.triangles[t].map(|i| self.vertices[i as usize])
    }

    /// Axis-aligned bounding box `(min, max)`, or `None` for a mesh with no vertices.
    pub fn bounds(&self) -> Option<(Vec3, Vec3)> {
        bounds_of(&self.vertices)
    }
}
