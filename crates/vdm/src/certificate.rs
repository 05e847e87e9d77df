//! Printability of a mesh as measured: exact self-intersections, watertightness and manifoldness.
//!
//! A model for a 3D printer must be a closed 2-manifold that does not pass through itself. The
//! FFD keeps the base's connectivity, so watertightness and manifoldness carry over from the base
//! (they are measured on both all the same); self-intersections are what a deformation can add.

use std::collections::HashMap;

use ffdkit_geom::TriMesh;
use ffdkit_geom::primitives::is_watertight;
use ffdkit_geom::self_intersection::self_intersecting_faces;
use serde::{Deserialize, Serialize};

/// What was measured of one mesh.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub struct Printability {
    /// Faces that meet another face away from their shared vertices and edges (exact test,
    /// [`self_intersecting_faces`]).
    pub self_intersecting_faces: usize,
    /// For a base cut into pieces (and its image): the base's faces of which some piece is
    /// among [`Printability::self_intersecting_faces`], comparable with an uncut mesh's count;
    /// absent for a mesh not cut.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub self_intersecting_base_faces: Option<usize>,
    /// Closed and consistently oriented ([`is_watertight`]).
    pub watertight: bool,
    /// Every edge in one or two faces (two with opposite directions), and the faces around every
    /// vertex one fan ([`is_manifold`]).
    pub manifold: bool,
}

impl Printability {
    /// Measures `mesh`.
    pub fn of(mesh: &TriMesh) -> Self {
        Self::counted(mesh, self_intersecting_faces(mesh).len())
    }

    /// Measures `mesh`, whose self-intersecting faces were already counted.
    pub fn counted(mesh: &TriMesh, self_intersecting_faces: usize) -> Self {
        Printability {
            self_intersecting_faces,
            self_intersecting_base_faces: None,
            watertight: is_watertight(mesh),
            manifold: is_manifold(mesh),
        }
    }

    /// The same, with its self-intersecting triangles `intersecting` (indices) counted as the
    /// faces `faces[t]` of the base they are pieces of.
    pub fn with_pieces(self, intersecting: &[usize], faces: &[u32]) -> Self {
        let base: std::collections::BTreeSet<u32> =
            intersecting.iter().map(|&t| faces[t]).collect();
        Printability {
            self_intersecting_base_faces: Some(base.len()),
            ..self
        }
    }
}

/// Whether `mesh` is an oriented 2-manifold, possibly with boundary: no face repeats a vertex,
/// every undirected edge lies in one or two faces and two faces traverse it in opposite
/// directions, and at every vertex the faces around it are connected through their shared edges
/// (one fan, not two cones touching at a point).
pub fn is_manifold(mesh: &TriMesh) -> bool {
    let mut directed: HashMap<(u32, u32), u32> = HashMap::with_capacity(3 * mesh.triangles.len());
    for t in &mesh.triangles {
        if t[0] == t[1] || t[1] == t[2] || t[0] == t[2] {
            return false;
        }
        for k in 0..3 {
            *directed.entry((t[k], t[(k + 1) % 3])).or_insert(0) += 1;
        }
    }
    if directed.values().any(|&n| n > 1) {
        return false;
    }
    // Around vertex v each face (v, a, b) links a → b; a fan is one chain or one cycle of links:
    // every neighbour starts and ends at most one link (given above), and following the links
    // from the chain's start (or anywhere on a cycle) visits every face.
    let mut links: HashMap<u32, Vec<(u32, u32)>> = HashMap::new();
    for t in &mesh.triangles {
        for k in 0..3 {
            links
                .entry(t[k])
                .or_default()
                .push((t[(k + 1) % 3], t[(k + 2) % 3]));
        }
    }
    links.values().all(|fan| {
        let next: HashMap<u32, u32> = fan.iter().copied().collect();
        let ends: std::collections::HashSet<u32> = fan.iter().map(|l| l.1).collect();
        let starts: Vec<u32> = fan
            .iter()
            .map(|l| l.0)
            .filter(|a| !ends.contains(a))
            .collect();
        let start = match starts[..] {
            [] => fan[0].0,
            [s] => s,
            _ => return false,
        };
        let mut at = start;
        let mut visited = 0;
        while let Some(&b) = next.get(&at) {
            visited += 1;
            at = b;
            if at == start || visited > fan.len() {
                break;
            }
        }
        visited == fan.len()
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use ffdkit_geom::Vec3;
    use ffdkit_geom::primitives::Primitive;

    #[test]
    fn primitives_are_printable() {
        for p in Primitive::ALL {
            let m = p.mesh(16).unwrap();
            let c = Printability::of(&m);
            assert_eq!(
                c,
                Printability {
                    self_intersecting_faces: 0,
                    self_intersecting_base_faces: None,
                    watertight: true,
                    manifold: true
                },
                "{p:?}"
            );
        }
    }

    #[test]
    fn pieces_count_as_the_faces_they_belong_to() {
        // Two crossing triangles, the first cut into three pieces and the second into two: all
        // five pieces' count is 5 triangles but 2 faces of the base.
        let v = Vec3::new;
        let crossing = TriMesh::new(
            vec![
                v(0.0, 0.0, 0.0),
                v(2.0, 0.0, 0.0),
                v(1.0, 2.0, 0.0),
                v(1.0, 1.0, -1.0),
                v(1.0, 1.0, 1.0),
                v(1.0, -1.0, 0.0),
            ],
            vec![[0, 1, 2], [3, 4, 5]],
        );
        let faces = [0, 0, 0, 1, 1];
        let c = Printability::of(&crossing);
        assert_eq!(c.self_intersecting_faces, 2);
        let cut = Printability {
            self_intersecting_faces: 5,
            ..c
        }
        .with_pieces(&[0, 1, 2, 3, 4], &faces);
        assert_eq!(cut.self_intersecting_base_faces, Some(2));
        assert_eq!(
            c.with_pieces(&[3], &faces).self_intersecting_base_faces,
            Some(1)
        );
        // Serialised only where counted.
        let json = serde_json::to_string(&c).unwrap();
        assert!(!json.contains("base_faces"), "{json}");
        assert!(
            serde_json::to_string(&cut)
                .unwrap()
                .contains("\"self_intersecting_base_faces\":2")
        );
    }

    #[test]
    fn manifold_cases() {
        let v = |x: f64, y: f64| Vec3::new(x, y, 0.0);
        // An open square of two faces: manifold with boundary, not watertight.
        let square = TriMesh::new(
            vec![v(0.0, 0.0), v(1.0, 0.0), v(1.0, 1.0), v(0.0, 1.0)],
            vec![[0, 1, 2], [0, 2, 3]],
        );
        assert!(is_manifold(&square) && !is_watertight(&square));
        // Two triangles touching at one vertex (a bow tie): not manifold.
        let bow = TriMesh::new(
            vec![
                v(0.0, 0.0),
                v(1.0, 1.0),
                v(1.0, -1.0),
                v(-1.0, 1.0),
                v(-1.0, -1.0),
            ],
            vec![[0, 2, 1], [0, 3, 4]],
        );
        assert!(!is_manifold(&bow));
        // A flipped face: its edge runs the same way as its neighbour's.
        let flipped = TriMesh::new(square.vertices.clone(), vec![[0, 1, 2], [0, 3, 2]]);
        assert!(!is_manifold(&flipped));
        // Three faces on one edge.
        let fin = TriMesh::new(
            vec![
                v(0.0, 0.0),
                v(1.0, 0.0),
                v(0.5, 1.0),
                v(0.5, -1.0),
                Vec3::new(0.5, 0.0, 1.0),
            ],
            vec![[0, 1, 2], [1, 0, 3], [0, 1, 4]],
        );
        assert!(!is_manifold(&fin));
    }
}
