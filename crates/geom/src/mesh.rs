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

    /// Every edge once, as `(lower, higher)` vertex index, sorted.
    pub fn unique_edges(&self) -> Vec<(u32, u32)> {
        let mut edges: Vec<(u32, u32)> = self
            .triangles
            .iter()
            .flat_map(|t| (0..3).map(move |k| (t[k].min(t[(k + 1) % 3]), t[k].max(t[(k + 1) % 3]))))
            .collect();
        edges.sort_unstable();
        edges.dedup();
        edges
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

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn two_triangles_sharing_an_edge_have_five_edges_each_once() {
        let m = TriMesh::new(vec![Vec3::zeros(); 4], vec![[0, 1, 2], [2, 1, 3]]);
        assert_eq!(m.unique_edges(), [(0, 1), (0, 2), (1, 2), (1, 3), (2, 3)]);
    }
}
