//! Exact self-intersection test of a triangle mesh: a bounding-volume hierarchy finds the pairs of
//! faces whose boxes overlap, and exact orientation predicates (Shewchuk's, from the `robust`
//! crate) decide whether the closed triangles meet anywhere they should not.
//!
//! Two faces intersect when their closed triangles share a point other than through the mesh's
//! connectivity:
//!
//! - no shared vertex: any common point (touching counts). For triangles not in one plane the
//!   intersection is a segment whose end points lie on edges, so "some edge of one meets the other
//!   triangle" decides it (six segment–triangle tests, as in Möller 1997's edge formulation);
//!   coplanar pairs reduce to the same tests in the plane.
//! - one shared vertex `v`: a common point other than `v`. The line through `v` common to both
//!   planes leaves each triangle through its edge opposite `v`, so this holds exactly when the
//!   opposite edge of one meets the other triangle.
//! - a shared edge: the two triangles lie in one plane on the same side of the edge (a fold-back).
//! - three shared vertices: a duplicated face.
//!
//! Degenerate (collinear) faces are skipped: they cover no area to intersect with.
//!
//! Written here rather than taken from a crate: the collision crates (parry3d) bring their own
//! linear algebra and floating-point tolerances; this needs only exact predicates and a box tree.

use std::collections::{HashMap, HashSet};

use rayon::prelude::*;
use robust::{Coord, Coord3D, orient2d, orient3d};

use crate::{TriMesh, Vec3};

/// Faces per leaf of the box tree.
const LEAF: usize = 4;

/// Indices of the faces of `mesh` that intersect another face (sorted, each once). Vertices at
/// the same position count as one (unwelded seams are connectivity, not intersections).
pub fn self_intersecting_faces(mesh: &TriMesh) -> Vec<usize> {
    let mesh = &welded(mesh);
    let faces: Vec<usize> = (0..mesh.triangles.len())
        .filter(|&t| !is_degenerate(&mesh.corners(t)))
        .collect();
    let boxes: Vec<(Vec3, Vec3)> = faces.iter().map(|&t| face_box(mesh, t)).collect();
    let tree = Bvh::new(&boxes);
    let hits: HashSet<usize> = (0..faces.len())
        .into_par_iter()
        .flat_map_iter(|i| {
            let mut found = Vec::new();
            tree.query(&boxes[i], |j| {
                if j > i && faces_intersect(mesh, faces[i], faces[j]) {
                    found.extend([faces[i], faces[j]]);
                }
            });
            found
        })
        .collect();
    let mut out: Vec<usize> = hits.into_iter().collect();
    out.sort_unstable();
    out
}

/// `mesh` with each triangle's vertex indices replaced by the first vertex at the same position.
fn welded(mesh: &TriMesh) -> TriMesh {
    let mut first: HashMap<[u64; 3], u32> = HashMap::with_capacity(mesh.vertices.len());
    let canon: Vec<u32> = (0..mesh.vertices.len() as u32)
        .map(|i| {
            let p = mesh.vertices[i as usize];
            *first.entry([p.x, p.y, p.z].map(f64::to_bits)).or_insert(i)
        })
        .collect();
    let triangles = mesh
        .triangles
        .iter()
        .map(|t| t.map(|i| canon[i as usize]))
        .collect();
    TriMesh::new(mesh.vertices.clone(), triangles)
}

/// Whether the faces `a` and `b` of `mesh` intersect in the sense of the module doc.
pub fn faces_intersect(mesh: &TriMesh, a: usize, b: usize) -> bool {
    let (ta, tb) = (mesh.triangles[a], mesh.triangles[b]);
    let shared: Vec<(usize, usize)> = (0..3)
        .flat_map(|i| (0..3).map(move |j| (i, j)))
        .filter(|&(i, j)| ta[i] == tb[j])
        .collect();
    let (pa, pb) = (mesh.corners(a), mesh.corners(b));
    match shared[..] {
        [] if one_side(&pa, &pb, None) || one_side(&pb, &pa, None) => false,
        [] => (0..3).any(|k| {
            segment_meets_triangle(pa[k], pa[(k + 1) % 3], &pb)
                || segment_meets_triangle(pb[k], pb[(k + 1) % 3], &pa)
        }),
        // B meets A's plane only at the shared vertex when its other two are strictly on one side
        // (and the other way round): nothing else in common.
        [(i, j)] if one_side(&pa, &pb, Some(j)) || one_side(&pb, &pa, Some(i)) => false,
        [(i, j)] => {
            let opposite = |p: &[Vec3; 3], k: usize| (p[(k + 1) % 3], p[(k + 2) % 3]);
            let (a0, a1) = opposite(&pa, i);
            let (b0, b1) = opposite(&pb, j);
            segment_meets_triangle(a0, a1, &pb) || segment_meets_triangle(b0, b1, &pa)
        }
        [(i0, _), (i1, _)] => {
            let apex_a = pa[3 - i0 - i1];
            let j_apex = (0..3)
                .find(|&j| !ta.contains(&tb[j]))
                .expect("one unshared");
            let apex_b = pb[j_apex];
            let (e0, e1) = (pa[i0], pa[i1]);
            if orient3d(c3(e0), c3(e1), c3(apex_a), c3(apex_b)) != 0.0 {
                return false;
            }
            // Coplanar: the apexes on the same side of the shared edge means overlap.
            let drop = dominant_axis(&pa);
            let side = |p: Vec3| orient2d(c2(e0, drop), c2(e1, drop), c2(p, drop)).signum();
            side(apex_a) == side(apex_b)
        }
        _ => true,
    }
}

/// Whether the vertices of `b` other than `shared` (a vertex of `a`, so on its plane) lie
/// strictly on one side of the plane of `a` (Möller's first rejection). The shared vertex is not
/// evaluated: an exact zero is the predicates' slowest case.
fn one_side(a: &[Vec3; 3], b: &[Vec3; 3], shared: Option<usize>) -> bool {
    let [p, q, r] = a.map(c3);
    let s: Vec<f64> = (0..3)
        .filter(|&k| Some(k) != shared)
        .map(|k| orient3d(p, q, r, c3(b[k])))
        .collect();
    s.iter().all(|&x| x > 0.0) || s.iter().all(|&x| x < 0.0)
}

/// Whether the closed segment `[a, b]` and the closed triangle `t` share a point (exact).
fn segment_meets_triangle(a: Vec3, b: Vec3, t: &[Vec3; 3]) -> bool {
    let [p, q, r] = t.map(c3);
    let (oa, ob) = (orient3d(p, q, r, c3(a)), orient3d(p, q, r, c3(b)));
    if oa * ob > 0.0 {
        return false;
    }
    if oa == 0.0 && ob == 0.0 {
        let drop = dominant_axis(t);
        let t2 = t.map(|v| c2(v, drop));
        return segment_meets_triangle_2d(c2(a, drop), c2(b, drop), &t2);
    }
    // The line ab crosses the plane once, at a point of the segment: inside the triangle when
    // it passes all three edges on one side.
    let s = [
        orient3d(c3(a), c3(b), p, q),
        orient3d(c3(a), c3(b), q, r),
        orient3d(c3(a), c3(b), r, p),
    ];
    !(s.iter().any(|&x| x > 0.0) && s.iter().any(|&x| x < 0.0))
}

/// Closed segment against closed triangle in the plane.
fn segment_meets_triangle_2d(a: Coord<f64>, b: Coord<f64>, t: &[Coord<f64>; 3]) -> bool {
    let inside = |p: Coord<f64>| {
        let s = [
            orient2d(t[0], t[1], p),
            orient2d(t[1], t[2], p),
            orient2d(t[2], t[0], p),
        ];
        !(s.iter().any(|&x| x > 0.0) && s.iter().any(|&x| x < 0.0))
    };
    inside(a) || inside(b) || (0..3).any(|k| segments_meet_2d(a, b, t[k], t[(k + 1) % 3]))
}

/// Closed segments `[a, b]` and `[c, d]` share a point (exact).
fn segments_meet_2d(a: Coord<f64>, b: Coord<f64>, c: Coord<f64>, d: Coord<f64>) -> bool {
    let (d1, d2) = (orient2d(c, d, a), orient2d(c, d, b));
    let (d3, d4) = (orient2d(a, b, c), orient2d(a, b, d));
    if d1 * d2 < 0.0 && d3 * d4 < 0.0 {
        return true;
    }
    // On the segment's line and within its box.
    let on = |p: Coord<f64>, q: Coord<f64>, x: Coord<f64>| {
        x.x >= p.x.min(q.x) && x.x <= p.x.max(q.x) && x.y >= p.y.min(q.y) && x.y <= p.y.max(q.y)
    };
    (d1 == 0.0 && on(c, d, a))
        || (d2 == 0.0 && on(c, d, b))
        || (d3 == 0.0 && on(a, b, c))
        || (d4 == 0.0 && on(a, b, d))
}

/// Whether the three points are collinear (every coordinate-plane projection has zero area).
fn is_degenerate(t: &[Vec3; 3]) -> bool {
    (0..3).all(|drop| orient2d(c2(t[0], drop), c2(t[1], drop), c2(t[2], drop)) == 0.0)
}

/// The coordinate axis along which the triangle's normal is largest: dropping it projects the
/// triangle's plane one-to-one onto a coordinate plane.
fn dominant_axis(t: &[Vec3; 3]) -> usize {
    let n = (t[1] - t[0]).cross(&(t[2] - t[0])).abs();
    (0..3)
        .max_by(|&i, &j| n[i].total_cmp(&n[j]))
        .expect("three axes")
}

fn c3(p: Vec3) -> Coord3D<f64> {
    Coord3D {
        x: p.x,
        y: p.y,
        z: p.z,
    }
}

/// `p` with coordinate `drop` left out.
fn c2(p: Vec3, drop: usize) -> Coord<f64> {
    let (i, j) = ((drop + 1) % 3, (drop + 2) % 3);
    Coord { x: p[i], y: p[j] }
}

fn face_box(mesh: &TriMesh, t: usize) -> (Vec3, Vec3) {
    let [a, b, c] = mesh.corners(t);
    (a.inf(&b).inf(&c), a.sup(&b).sup(&c))
}

/// A binary tree of axis-aligned boxes, split at the median of the longest axis of the box
/// centres.
struct Bvh<'a> {
    /// The items' boxes.
    boxes: &'a [(Vec3, Vec3)],
    /// Nodes; node 0 is the root.
    nodes: Vec<Node>,
    /// Item indices, each leaf a contiguous range.
    items: Vec<usize>,
}

struct Node {
    lo: Vec3,
    hi: Vec3,
    /// Leaf: `items[start..end]`; inner: children `start` and `end` (node indices).
    start: usize,
    end: usize,
    leaf: bool,
}

impl<'a> Bvh<'a> {
    fn new(boxes: &'a [(Vec3, Vec3)]) -> Self {
        let mut bvh = Bvh {
            boxes,
            nodes: Vec::with_capacity(2 * boxes.len() / LEAF + 1),
            items: (0..boxes.len()).collect(),
        };
        if !boxes.is_empty() {
            bvh.build(0, boxes.len());
        }
        bvh
    }

    /// Builds the node over `items[start..end]` and returns its index.
    fn build(&mut self, start: usize, end: usize) -> usize {
        let boxes = self.boxes;
        let slice = &self.items[start..end];
        let (lo, hi) = slice.iter().fold(
            (Vec3::repeat(f64::INFINITY), Vec3::repeat(f64::NEG_INFINITY)),
            |(lo, hi), &i| (lo.inf(&boxes[i].0), hi.sup(&boxes[i].1)),
        );
        let index = self.nodes.len();
        self.nodes.push(Node {
            lo,
            hi,
            start,
            end,
            leaf: true,
        });
        if end - start <= LEAF {
            return index;
        }
        let axis = (hi - lo).imax();
        let mid = start + (end - start) / 2;
        let centre = |i: &usize| boxes[*i].0[axis] + boxes[*i].1[axis];
        self.items[start..end]
            .select_nth_unstable_by(mid - start, |a, b| centre(a).total_cmp(&centre(b)));
        let left = self.build(start, mid);
        let right = self.build(mid, end);
        let node = &mut self.nodes[index];
        (node.start, node.end, node.leaf) = (left, right, false);
        index
    }

    /// Calls `hit` with every item whose box overlaps `b` (closed boxes): a leaf's items are
    /// tested one by one, as the exact tests behind `hit` cost far more than a box test (passing
    /// every item of an overlapping leaf took 32.6 s instead of 13.2 s on a 309 k-triangle mesh,
    /// the dragon scan deformed in axis mode, and 2.7 s instead of 1.3 s before the map).
    fn query(&self, b: &(Vec3, Vec3), mut hit: impl FnMut(usize)) {
        if self.nodes.is_empty() {
            return;
        }
        let overlaps = |lo: &Vec3, hi: &Vec3| (0..3).all(|k| lo[k] <= b.1[k] && b.0[k] <= hi[k]);
        let mut stack = vec![0];
        while let Some(n) = stack.pop() {
            let node = &self.nodes[n];
            if !overlaps(&node.lo, &node.hi) {
                continue;
            }
            if node.leaf {
                self.items[node.start..node.end]
                    .iter()
                    .filter(|&&i| overlaps(&self.boxes[i].0, &self.boxes[i].1))
                    .for_each(|&i| hit(i));
            } else {
                stack.extend([node.start, node.end]);
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::primitives::Primitive;
    use rand::{RngExt, SeedableRng};
    use rand_chacha::ChaCha8Rng;

    fn two(a: [Vec3; 3], b: [Vec3; 3]) -> TriMesh {
        TriMesh::new([a, b].concat(), vec![[0, 1, 2], [3, 4, 5]])
    }

    fn v(x: f64, y: f64, z: f64) -> Vec3 {
        Vec3::new(x, y, z)
    }

    #[test]
    fn closed_primitives_do_not_intersect_themselves() {
        for p in Primitive::ALL {
            let m = p.mesh(24).unwrap();
            assert!(self_intersecting_faces(&m).is_empty(), "{p:?}");
        }
    }

    #[test]
    fn two_spheres_overlapping_intersect_along_a_circle() {
        let s = Primitive::Sphere.mesh(24).unwrap();
        let n = s.vertices.len() as u32;
        let mut vertices = s.vertices.clone();
        vertices.extend(s.vertices.iter().map(|p| p + Vec3::new(1.0, 0.0, 0.0)));
        let mut triangles = s.triangles.clone();
        triangles.extend(s.triangles.iter().map(|t| t.map(|i| i + n)));
        let m = TriMesh::new(vertices, triangles);
        let hit = self_intersecting_faces(&m);
        // Only faces crossing the plane x = ½ (where the spheres meet) can be hit, and some of
        // both spheres are.
        let nt = s.triangles.len();
        assert!(hit.iter().any(|&t| t < nt) && hit.iter().any(|&t| t >= nt));
        for &t in &hit {
            let xs = m.corners(t).map(|p| p.x);
            let (lo, hi) = (
                xs.iter().copied().fold(9.0, f64::min),
                xs.iter().copied().fold(-9.0, f64::max),
            );
            assert!(lo <= 0.5 && hi >= 0.5, "face {t} spans x {lo}..{hi}");
        }
        // Apart, they do not meet.
        let apart = TriMesh::new(
            m.vertices
                .iter()
                .enumerate()
                .map(|(i, p)| {
                    if i >= n as usize {
                        p + Vec3::new(1.5, 0.0, 0.0)
                    } else {
                        *p
                    }
                })
                .collect(),
            m.triangles.clone(),
        );
        assert!(self_intersecting_faces(&apart).is_empty());
    }

    #[test]
    fn pair_cases_in_closed_form() {
        let t = [v(0.0, 0.0, 0.0), v(1.0, 0.0, 0.0), v(0.0, 1.0, 0.0)];
        // Piercing, touching at a point, and just missing.
        let pierce = [v(0.2, 0.2, -1.0), v(0.2, 0.2, 1.0), v(3.0, 3.0, 0.5)];
        assert!(faces_intersect(&two(t, pierce), 0, 1));
        let touch = [v(0.5, 0.5, 0.0), v(2.0, 2.0, 1.0), v(2.0, 2.0, -1.0)];
        assert!(faces_intersect(&two(t, touch), 0, 1));
        let miss = [
            v(0.5 + 1e-12, 0.5, 0.0),
            v(2.0, 2.0, 1.0),
            v(2.0, 2.0, -1.0),
        ];
        assert!(!faces_intersect(&two(t, miss), 0, 1));
        // Coplanar: one inside the other, and disjoint.
        let inner = [v(0.1, 0.1, 0.0), v(0.3, 0.1, 0.0), v(0.1, 0.3, 0.0)];
        assert!(faces_intersect(&two(t, inner), 0, 1));
        let beside = [v(1.0, 1.0, 0.0), v(2.0, 1.0, 0.0), v(1.0, 2.0, 0.0)];
        assert!(!faces_intersect(&two(t, beside), 0, 1));
        // Shared edge: a hinge is fine, a fold-back onto the other face is not.
        let hinge = TriMesh::new(
            vec![t[0], t[1], t[2], v(0.5, -1.0, 0.3)],
            vec![[0, 1, 2], [1, 0, 3]],
        );
        assert!(!faces_intersect(&hinge, 0, 1));
        let fold = TriMesh::new(
            vec![t[0], t[1], t[2], v(0.2, 0.5, 0.0)],
            vec![[0, 1, 2], [1, 0, 3]],
        );
        assert!(faces_intersect(&fold, 0, 1));
        // Shared vertex: a fan is fine; a face cutting through its neighbour is not.
        let fan = TriMesh::new(
            vec![t[0], t[1], t[2], v(-1.0, 0.0, 0.0), v(0.0, -1.0, 0.0)],
            vec![[0, 1, 2], [0, 3, 4]],
        );
        assert!(!faces_intersect(&fan, 0, 1));
        let cut = TriMesh::new(
            vec![t[0], t[1], t[2], v(0.5, 0.5, -1.0), v(0.5, 0.5, 1.0)],
            vec![[0, 1, 2], [0, 3, 4]],
        );
        assert!(faces_intersect(&cut, 0, 1));
    }

    #[test]
    fn bvh_finds_what_brute_force_finds() {
        // Random triangles in a box: the tree must find exactly the pairs that all-pairs testing
        // finds.
        let mut rng = ChaCha8Rng::seed_from_u64(7);
        let mut vertices = Vec::new();
        for _ in 0..150 {
            let c = v(rng.random(), rng.random(), rng.random()) * 4.0;
            for _ in 0..3 {
                vertices.push(c + v(rng.random(), rng.random(), rng.random()) * 0.6);
            }
        }
        let triangles = (0..150u32).map(|k| [3 * k, 3 * k + 1, 3 * k + 2]).collect();
        let m = TriMesh::new(vertices, triangles);
        let mut brute = HashSet::new();
        for a in 0..150 {
            for b in a + 1..150 {
                if faces_intersect(&m, a, b) {
                    brute.extend([a, b]);
                }
            }
        }
        let mut brute: Vec<usize> = brute.into_iter().collect();
        brute.sort_unstable();
        assert!(!brute.is_empty() && brute.len() < 150);
        assert_eq!(self_intersecting_faces(&m), brute);
    }
}
