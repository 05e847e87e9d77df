//! Subdivision of a mesh where a criterion asks for it, within a triangle budget: the mesh's
//! surface is kept (new vertices are edge midpoints, nothing is smoothed), so that a planar map
//! applied at the vertices can bend its edges.
//!
//! Each round scores every edge (`None`: keep it), splits the highest-scoring ones at their
//! midpoints while the budget allows — a split edge adds one triangle to each of its (at most
//! two) faces — and retriangulates each face with 1, 2 or 3 split edges into 2, 3 or 4 triangles
//! of the same orientation. Both faces of an edge split it at the same new vertex, so a watertight
//! mesh stays watertight.

use std::collections::HashMap;

use ffdkit_geom::{TriMesh, Vec3};
use rayon::prelude::*;

/// Rounds of splitting at most.
pub const MAX_ROUNDS: usize = 32;

/// Splits the edges `score` asks for (highest score first) until none is asked for, the mesh has
/// `max_triangles` triangles, or [`MAX_ROUNDS`] rounds are done.
pub fn split_edges(
    mesh: &TriMesh,
    max_triangles: usize,
    score: impl Fn(&Vec3, &Vec3) -> Option<f64> + Sync,
) -> TriMesh {
    let mut out = mesh.clone();
    for _ in 0..MAX_ROUNDS {
        let edges = out.unique_edges();
        let wanted: Vec<((u32, u32), f64)> = edges
            .par_iter()
            .filter_map(|&(a, b)| {
                score(&out.vertices[a as usize], &out.vertices[b as usize]).map(|s| ((a, b), s))
            })
            .collect();
        let room = max_triangles.saturating_sub(out.triangles.len()) / 2;
        if wanted.is_empty() || room == 0 {
            break;
        }
        let mut order = wanted;
        order.sort_by(|x, y| y.1.total_cmp(&x.1).then(x.0.cmp(&y.0)));
        order.truncate(room);
        let mut vertices = out.vertices.clone();
        let mid: HashMap<(u32, u32), u32> = order
            .iter()
            .map(|&((a, b), _)| {
                vertices.push(0.5 * (out.vertices[a as usize] + out.vertices[b as usize]));
                ((a, b), (vertices.len() - 1) as u32)
            })
            .collect();
        let split = |a: u32, b: u32| mid.get(&(a.min(b), a.max(b))).copied();
        let mut triangles = Vec::with_capacity(out.triangles.len() + 2 * mid.len());
        for &t in &out.triangles {
            let m: [Option<u32>; 3] = std::array::from_fn(|k| split(t[k], t[(k + 1) % 3]));
            let n = m.iter().flatten().count();
            // Rotate so the pattern starts at edge 0: one split → on edge 0; two → edges 0, 1.
            let r = (0..3)
                .find(|&r| match n {
                    1 => m[r].is_some(),
                    2 => m[r].is_some() && m[(r + 1) % 3].is_some(),
                    _ => true,
                })
                .expect("some rotation matches");
            let [a, b, c] = [t[r], t[(r + 1) % 3], t[(r + 2) % 3]];
            match (m[r], m[(r + 1) % 3], m[(r + 2) % 3]) {
                (None, None, None) => triangles.push(t),
                (Some(m0), None, None) => triangles.extend([[a, m0, c], [m0, b, c]]),
                (Some(m0), Some(m1), None) => {
                    triangles.extend([[m0, b, m1], [a, m0, m1], [a, m1, c]])
                }
                (Some(m0), Some(m1), Some(m2)) => {
                    triangles.extend([[a, m0, m2], [m0, b, m1], [m2, m1, c], [m0, m1, m2]])
                }
                _ => unreachable!("rotation puts the split edges first"),
            }
        }
        out = TriMesh::new(vertices, triangles);
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use ffdkit_geom::primitives::{Primitive, is_watertight, signed_volume};

    #[test]
    fn splits_only_where_asked_within_the_budget_and_keeps_the_surface() {
        // Ask for every edge crossing the plane x = 0.3: refinement concentrates there.
        let m = Primitive::Sphere.mesh(12).unwrap();
        let ask = |a: &Vec3, b: &Vec3| {
            ((a.x - 0.3) * (b.x - 0.3) < 0.0 && (a - b).norm() > 1e-3).then(|| (a - b).norm())
        };
        let s = split_edges(&m, 4000, ask);
        assert!(s.triangles.len() > m.triangles.len() && s.triangles.len() <= 4000);
        assert!(is_watertight(&s));
        // Midpoints of flat faces: the volume (and every point of the surface) is unchanged.
        assert!((signed_volume(&s) - signed_volume(&m)).abs() < 1e-12);
        // Every new vertex lies on one of the original triangles.
        for p in &s.vertices[m.vertices.len()..] {
            let on = (0..m.triangles.len()).any(|t| {
                let [a, b, c] = m.corners(t);
                let n = (b - a).cross(&(c - a));
                let l = [
                    (c - b).cross(&(p - b)).dot(&n),
                    (a - c).cross(&(p - c)).dot(&n),
                    (b - a).cross(&(p - a)).dot(&n),
                ];
                (p - a).dot(&n).abs() < 1e-12 * n.norm() && l.iter().all(|&x| x >= -1e-12)
            });
            assert!(on, "{p:?} left the surface");
        }
        // Edges far from the plane were not touched: the triangles away from x = 0.3 are as before.
        let far = |t: &[u32; 3], v: &[Vec3]| t.iter().all(|&i| v[i as usize].x < 0.0);
        let count = |mm: &TriMesh| mm.triangles.iter().filter(|t| far(t, &mm.vertices)).count();
        assert_eq!(count(&s), count(&m));
        // A budget of the input's size splits nothing.
        assert_eq!(split_edges(&m, m.triangles.len(), ask), m);
    }
}
