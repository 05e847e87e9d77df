//! Cutting a mesh along the edges of a planar triangulation, so that a map that is affine on each
//! triangle of it is affine on each triangle of the cut mesh (`docs/design.md`, "Cut along the
//! kinks").
//!
//! Free mode moves `(x, y, z)` (V1 = z) to `(f(x, y), z)` [VDM 2007, Sect. 4.4]; with a
//! piecewise-linear `f` that map of space is injective and affine on every prism over a triangle
//! of `f`'s triangulation, so on every piece of a base triangle inside one such prism the
//! vertex-mapped output is the exact image. Each mesh vertex has plane coordinates `uv` (its
//! projection); every mesh edge `a b` is split where it crosses an edge of the triangulation or
//! passes through one of its vertices (split points closer than `tol` merged, so both faces of an
//! edge share them and a watertight mesh stays watertight), and every face `T` is cut into the
//! convex polygons `T ∩ M` for the triangulation's triangles `M` (the face's boundary points and
//! the triangulation's vertices inside it that lie in `M`), each fanned into triangles. The new
//! points lie on the face (barycentric in it), so the surface is kept. A face whose projection
//! is thinner than `tol` (seen edge-on), or whose pieces do not tile it (outside the
//! triangulation, or a near-degenerate meeting), is triangulated on its split boundary alone,
//! monotone along its longest projected edge: still watertight, no longer exactly affine inside.

use std::collections::HashMap;

use ffdkit_geom::{TriMesh, Vec2, Vec3};
use rayon::prelude::*;

use crate::untangle::cross;

/// A planar triangulation: the cells on which a map is affine.
#[derive(Clone, Copy)]
pub struct Cells<'a> {
    /// Vertex positions.
    pub points: &'a [Vec2],
    /// Triangles (vertex indices, either orientation).
    pub triangles: &'a [[u32; 3]],
}

/// A cut mesh and the plane coordinates of its vertices.
pub struct Cut {
    /// The cut mesh (the input's vertices first, in order).
    pub mesh: TriMesh,
    /// Plane coordinates of every vertex.
    pub uv: Vec<Vec2>,
    /// Faces triangulated on their split boundary alone (see the module doc).
    pub boundary_only: usize,
}

/// A uniform grid of the cells' bounding boxes.
struct Grid {
    lo: Vec2,
    cell: f64,
    n: [usize; 2],
    buckets: Vec<Vec<u32>>,
}

impl Grid {
    fn new(cells: Cells) -> Self {
        let (mut lo, mut hi) = (Vec2::repeat(f64::INFINITY), Vec2::repeat(f64::NEG_INFINITY));
        for p in cells.points {
            lo = lo.inf(p);
            hi = hi.sup(p);
        }
        let size = hi - lo;
        let side = (cells.triangles.len() as f64)
            .sqrt()
            .ceil()
            .clamp(1.0, 2048.0);
        let cell = (size.x.max(size.y) / side).max(f64::MIN_POSITIVE);
        let n = [
            ((size.x / cell).floor() as usize + 1).min(4096),
            ((size.y / cell).floor() as usize + 1).min(4096),
        ];
        let mut grid = Grid {
            lo,
            cell,
            n,
            buckets: vec![Vec::new(); n[0] * n[1]],
        };
        for (t, tri) in cells.triangles.iter().enumerate() {
            let p = tri.map(|i| cells.points[i as usize]);
            let (a, b) = (p[0].inf(&p[1]).inf(&p[2]), p[0].sup(&p[1]).sup(&p[2]));
            let ([i0, j0], [i1, j1]) = (grid.index(a), grid.index(b));
            for j in j0..=j1 {
                for i in i0..=i1 {
                    grid.buckets[j * n[0] + i].push(t as u32);
                }
            }
        }
        grid
    }

    fn index(&self, p: Vec2) -> [usize; 2] {
        let q = (p - self.lo) / self.cell;
        [
            (q.x.floor().max(0.0) as usize).min(self.n[0] - 1),
            (q.y.floor().max(0.0) as usize).min(self.n[1] - 1),
        ]
    }

    /// The cells whose boxes may meet the box of `points` grown by `pad` (sorted, each once).
    fn near(&self, points: &[Vec2], pad: f64) -> Vec<u32> {
        let mut a = Vec2::repeat(f64::INFINITY);
        let mut b = Vec2::repeat(f64::NEG_INFINITY);
        for p in points {
            a = a.inf(p);
            b = b.sup(p);
        }
        let ([i0, j0], [i1, j1]) = (
            self.index(a - Vec2::repeat(pad)),
            self.index(b + Vec2::repeat(pad)),
        );
        let mut out = Vec::new();
        for j in j0..=j1 {
            for i in i0..=i1 {
                out.extend_from_slice(&self.buckets[j * self.n[0] + i]);
            }
        }
        out.sort_unstable();
        out.dedup();
        out
    }
}

/// Signed distance of `p` from the line through `a` and `b` (positive on its left).
fn side(a: Vec2, b: Vec2, p: Vec2) -> f64 {
    cross(a, b, p) / (b - a).norm()
}

/// Parameters `t ∈ (0, 1)` along `a → b` where the segment crosses an edge of `cells` or passes
/// within `tol` of one of its vertices, sorted, closer than `tol` merged, none within `tol` of
/// either end.
fn edge_splits(a: Vec2, b: Vec2, cells: Cells, grid: &Grid, tol: f64) -> Vec<f64> {
    let len = (b - a).norm();
    let gap = tol / len;
    if len <= 2.0 * tol {
        return Vec::new();
    }
    let dir = (b - a) / len;
    let mut ts = Vec::new();
    for t in grid.near(&[a, b], tol) {
        let tri = cells.triangles[t as usize].map(|i| cells.points[i as usize]);
        for k in 0..3 {
            let (p, q) = (tri[k], tri[(k + 1) % 3]);
            let (dp, dq) = (side(a, b, p), side(a, b, q));
            if dp.abs() <= tol {
                ts.push((p - a).dot(&dir) / len);
            }
            if (dp > tol && dq < -tol) || (dp < -tol && dq > tol) {
                let (da, db) = (side(p, q, a), side(p, q, b));
                if (da > 0.0) != (db > 0.0) && da != 0.0 && db != 0.0 {
                    ts.push(da / (da - db));
                }
            }
        }
    }
    ts.retain(|&s| s > gap && s < 1.0 - gap);
    ts.sort_by(f64::total_cmp);
    ts.dedup_by(|x, y| *x - *y <= gap);
    ts
}

/// A point of the cut mesh: an input vertex or a new one (position and plane coordinates).
#[derive(Clone, Copy)]
enum Point {
    Old(u32),
    New(Vec3, Vec2),
}

/// Cuts `mesh` (plane coordinates `uv` per vertex) along the edges of `cells`; `None` when the
/// cut mesh would have more than `max_triangles` triangles.
pub fn cut_along(
    mesh: &TriMesh,
    uv: &[Vec2],
    cells: Cells,
    tol: f64,
    max_triangles: usize,
) -> Option<Cut> {
    let grid = Grid::new(cells);
    let mut edges: Vec<(u32, u32)> = mesh
        .triangles
        .iter()
        .flat_map(|t| (0..3).map(move |k| (t[k].min(t[(k + 1) % 3]), t[k].max(t[(k + 1) % 3]))))
        .collect();
    edges.sort_unstable();
    edges.dedup();
    let splits: Vec<Vec<f64>> = edges
        .par_iter()
        .map(|&(a, b)| edge_splits(uv[a as usize], uv[b as usize], cells, &grid, tol))
        .collect();
    // New vertices on edges, numbered after the input's.
    let mut vertices = mesh.vertices.clone();
    let mut coords = uv.to_vec();
    let mut first: HashMap<(u32, u32), (u32, usize)> = HashMap::with_capacity(edges.len());
    for (&(a, b), ts) in edges.iter().zip(&splits) {
        if ts.is_empty() {
            continue;
        }
        first.insert((a, b), (vertices.len() as u32, ts.len()));
        let (pa, pb) = (mesh.vertices[a as usize], mesh.vertices[b as usize]);
        let (qa, qb) = (uv[a as usize], uv[b as usize]);
        for &t in ts {
            vertices.push(pa + t * (pb - pa));
            coords.push(qa + t * (qb - qa));
        }
    }
    // The boundary of a face, in its order: corners and the split points of each edge.
    // With the face's edges each point lies on (bit k: edge k from corner k).
    let boundary = |t: &[u32; 3]| {
        let (mut out, mut on) = (Vec::new(), Vec::new());
        for k in 0..3 {
            let (a, b) = (t[k], t[(k + 1) % 3]);
            out.push(a);
            on.push((1 << k) | (1 << ((k + 2) % 3)));
            if let Some(&(start, n)) = first.get(&(a.min(b), a.max(b))) {
                let ids = (0..n as u32).map(|i| start + i);
                if a < b {
                    out.extend(ids);
                } else {
                    out.extend(ids.rev());
                }
                on.resize(out.len(), 1 << k);
            }
        }
        (out, on)
    };
    let pieces: Vec<(Vec<[Point; 3]>, bool)> = mesh
        .triangles
        .par_iter()
        .map(|t| {
            let (ring, on) = boundary(t);
            face_pieces(t, &ring, &on, &coords, &vertices, cells, &grid, tol)
        })
        .collect();
    let total: usize = pieces.iter().map(|p| p.0.len()).sum();
    if total > max_triangles {
        return None;
    }
    let mut triangles = Vec::with_capacity(total);
    let mut boundary_only = 0;
    for (tris, fallback) in pieces {
        boundary_only += usize::from(fallback);
        let mut local: Vec<(Vec3, u32)> = Vec::new();
        for tri in tris {
            triangles.push(tri.map(|p| match p {
                Point::Old(i) => i,
                Point::New(x, q) => {
                    if let Some(&(_, i)) = local.iter().find(|(y, _)| *y == x) {
                        return i;
                    }
                    vertices.push(x);
                    coords.push(q);
                    local.push((x, (vertices.len() - 1) as u32));
                    (vertices.len() - 1) as u32
                }
            }));
        }
    }
    Some(Cut {
        mesh: TriMesh::new(vertices, triangles),
        uv: coords,
        boundary_only,
    })
}

/// The triangles face `t` (boundary `ring`: vertex ids into `vertices` / `uv`, on its edges `on`)
/// is cut into, and whether it was triangulated on its boundary alone.
#[allow(clippy::too_many_arguments)]
fn face_pieces(
    t: &[u32; 3],
    ring: &[u32],
    on: &[u8],
    uv: &[Vec2],
    vertices: &[Vec3],
    cells: Cells,
    grid: &Grid,
    tol: f64,
) -> (Vec<[Point; 3]>, bool) {
    let corners = t.map(|i| uv[i as usize]);
    let area = cross(corners[0], corners[1], corners[2]);
    let longest = (0..3)
        .map(|k| (corners[(k + 1) % 3] - corners[k]).norm())
        .fold(0.0, f64::max);
    if ring.len() == 3 {
        // No split point: inside one cell unless a cell vertex lies inside the face.
        let inner = area.abs() > tol * longest
            && grid.near(&corners, 0.0).iter().any(|&m| {
                cells.triangles[m as usize]
                    .iter()
                    .any(|&i| strictly_inside(corners, area, cells.points[i as usize], tol))
            });
        if !inner {
            return (vec![t.map(Point::Old)], false);
        }
    }
    if area.abs() <= tol * longest {
        return (monotone(ring, on, uv, vertices), true);
    }
    match overlay(t, ring, uv, vertices, cells, grid, tol) {
        Some(tris) => (tris, false),
        None => (monotone(ring, on, uv, vertices), true),
    }
}

/// Whether `p` is inside the triangle `c` (twice-signed area `area`) by more than `tol`.
fn strictly_inside(c: [Vec2; 3], area: f64, p: Vec2, tol: f64) -> bool {
    (0..3).all(|k| area.signum() * side(c[k], c[(k + 1) % 3], p) > tol)
}

/// The face cut into `T ∩ M` for the cells `M`, each fanned; `None` if the pieces do not tile
/// the face (relative area `1e-6`).
fn overlay(
    t: &[u32; 3],
    ring: &[u32],
    uv: &[Vec2],
    vertices: &[Vec3],
    cells: Cells,
    grid: &Grid,
    tol: f64,
) -> Option<Vec<[Point; 3]>> {
    let corners = t.map(|i| uv[i as usize]);
    let [p0, p1, p2] = t.map(|i| vertices[i as usize]);
    let area = cross(corners[0], corners[1], corners[2]);
    let near = grid.near(&corners, tol);
    // Candidate points: the boundary, then the cell vertices strictly inside.
    let mut points: Vec<(Point, Vec2, Vec3)> = ring
        .iter()
        .map(|&i| (Point::Old(i), uv[i as usize], vertices[i as usize]))
        .collect();
    let mut inner: Vec<u32> = near
        .iter()
        .flat_map(|&m| cells.triangles[m as usize])
        .filter(|&i| strictly_inside(corners, area, cells.points[i as usize], tol))
        .collect();
    inner.sort_unstable();
    inner.dedup();
    for i in inner {
        let q = cells.points[i as usize];
        let l1 = cross(corners[0], q, corners[2]) / area;
        let l2 = cross(corners[0], corners[1], q) / area;
        let x = p0 + l1 * (p1 - p0) + l2 * (p2 - p0);
        points.push((Point::New(x, q), q, x));
    }
    let mut out = Vec::new();
    let mut covered = 0.0;
    for m in near {
        let c = cells.triangles[m as usize].map(|i| cells.points[i as usize]);
        let cm = cross(c[0], c[1], c[2]);
        if cm == 0.0 {
            continue;
        }
        let mut piece: Vec<(Point, Vec2, Vec3)> = points
            .iter()
            .filter(|(_, q, _)| {
                (0..3).all(|k| cm.signum() * side(c[k], c[(k + 1) % 3], *q) >= -tol)
            })
            .copied()
            .collect();
        if piece.len() < 3 {
            continue;
        }
        let centre = piece.iter().map(|p| p.1).sum::<Vec2>() / piece.len() as f64;
        let angle = |q: Vec2| (q.y - centre.y).atan2(q.x - centre.x);
        piece.sort_by(|a, b| angle(a.1).total_cmp(&angle(b.1)));
        if area < 0.0 {
            piece.reverse();
        }
        let diameter = piece
            .iter()
            .map(|p| (p.1 - piece[0].1).norm())
            .fold(0.0, f64::max);
        let a: f64 = (1..piece.len() - 1)
            .map(|k| cross(piece[0].1, piece[k].1, piece[k + 1].1))
            .sum();
        if a.abs() <= 2.0 * tol * diameter {
            continue;
        }
        covered += a;
        fan(&piece, tol, &mut out);
    }
    ((covered - area).abs() <= 1e-6 * area.abs() && closes(ring, &out)).then_some(out)
}

/// Whether `triangles` tile the polygon `ring` as a manifold patch: each of its directed edges
/// once, the reverse of each inner edge once, and the ring's edges as the only unpaired ones.
fn closes(ring: &[u32], triangles: &[[Point; 3]]) -> bool {
    let key = |p: &Point| match p {
        Point::Old(i) => (0, [u64::from(*i), 0, 0]),
        Point::New(x, _) => (1, [x.x.to_bits(), x.y.to_bits(), x.z.to_bits()]),
    };
    let mut directed: HashMap<_, u32> = HashMap::with_capacity(3 * triangles.len());
    for t in triangles {
        for k in 0..3 {
            *directed
                .entry((key(&t[k]), key(&t[(k + 1) % 3])))
                .or_insert(0) += 1;
        }
    }
    let n = ring.len();
    let outer: std::collections::HashSet<_> = (0..n)
        .map(|k| {
            (
                key(&Point::Old(ring[k])),
                key(&Point::Old(ring[(k + 1) % n])),
            )
        })
        .collect();
    outer.iter().all(|e| directed.get(e) == Some(&1))
        && directed
            .iter()
            .all(|(e, &c)| c == 1 && (outer.contains(e) || directed.get(&(e.1, e.0)) == Some(&1)))
}

/// Triangulates the convex polygon `piece` (points, plane coordinates and positions, in the
/// face's orientation): a fan from a corner whose two fan triangles next to it are not flat, or
/// else from the centroid (a new point of the face).
fn fan(piece: &[(Point, Vec2, Vec3)], tol: f64, out: &mut Vec<[Point; 3]>) {
    let n = piece.len();
    let q = |k: usize| piece[k % n].1;
    let flat = |a: Vec2, b: Vec2, c: Vec2| side(a, b, c).abs() <= tol;
    let apex = (0..n)
        .find(|&i| !flat(q(i), q(i + 1), q(i + 2)) && !flat(q(i + n - 2), q(i + n - 1), q(i)));
    if let Some(apex) = apex {
        for k in 1..n - 1 {
            out.push([
                piece[apex].0,
                piece[(apex + k) % n].0,
                piece[(apex + k + 1) % n].0,
            ]);
        }
        return;
    }
    let centre = Point::New(
        piece.iter().map(|p| p.2).sum::<Vec3>() / n as f64,
        piece.iter().map(|p| p.1).sum::<Vec2>() / n as f64,
    );
    for k in 0..n {
        out.push([centre, piece[k].0, piece[(k + 1) % n].0]);
    }
}

/// The polygon `ring` (ids, in the face's orientation; `on[k]` the face's edges point `k` lies
/// on, one bit each) triangulated between its two chains from the point of least to the point of
/// most `s`, `s` the plane coordinate along its longest edge, advancing the chain whose next point
/// has the smaller `s` unless that makes a flat triangle (three points on one edge of the face):
/// triangles that do not cross a level of `s` at a boundary point when both chains have points
/// there. Where neither chain can advance, a fan from the face's centroid instead.
fn monotone(ring: &[u32], on: &[u8], uv: &[Vec2], vertices: &[Vec3]) -> Vec<[Point; 3]> {
    let n = ring.len();
    let q = |k: usize| uv[ring[k % n] as usize];
    let dir = (0..n)
        .map(|k| q(k + 1) - q(k))
        .max_by(|a, b| a.norm().total_cmp(&b.norm()))
        .expect("a face has corners");
    let s = |k: usize| q(k).dot(&dir);
    let lo = (0..n)
        .min_by(|&a, &b| s(a).total_cmp(&s(b)))
        .expect("corners");
    let hi = (0..n)
        .max_by(|&a, &b| s(a).total_cmp(&s(b)))
        .expect("corners");
    // A face seen as a point: any two distinct ends make monotone chains.
    let hi = if hi == lo { (lo + n / 2) % n } else { hi };
    let fwd: Vec<usize> = (0..=(hi + n - lo) % n).map(|k| (lo + k) % n).collect();
    let back: Vec<usize> = (0..=(lo + n - hi) % n).map(|k| (lo + n - k) % n).collect();
    let flat = |t: [usize; 3]| on[t[0]] & on[t[1]] & on[t[2]] != 0;
    let (mut i, mut j) = (0, 0);
    let mut out = Vec::new();
    while i + 1 < fwd.len() || j + 1 < back.len() {
        let by_fwd = (i + 1 < fwd.len()).then(|| [fwd[i], fwd[i + 1], back[j]]);
        let by_back = (j + 1 < back.len()).then(|| [back[j + 1], back[j], fwd[i]]);
        let usable =
            |t: Option<[usize; 3]>| t.filter(|t| t[0] == t[2] || t[1] == t[2] || !flat(*t));
        let prefer_fwd = match (by_fwd, by_back) {
            (Some(_), Some(_)) => s(fwd[i + 1]) <= s(back[j + 1]),
            (f, _) => f.is_some(),
        };
        let (first, second) = if prefer_fwd {
            (by_fwd, by_back)
        } else {
            (by_back, by_fwd)
        };
        let Some(tri) = usable(first).or(usable(second)) else {
            return centroid_fan(ring, uv, vertices);
        };
        if Some(tri) == by_fwd {
            i += 1;
        } else {
            j += 1;
        }
        if tri[0] != tri[2] && tri[1] != tri[2] {
            out.push(tri.map(|k| Point::Old(ring[k])));
        }
    }
    out
}

/// The polygon `ring` fanned from its centroid (a new point of the face).
fn centroid_fan(ring: &[u32], uv: &[Vec2], vertices: &[Vec3]) -> Vec<[Point; 3]> {
    let n = ring.len() as f64;
    let centre = Point::New(
        ring.iter().map(|&i| vertices[i as usize]).sum::<Vec3>() / n,
        ring.iter().map(|&i| uv[i as usize]).sum::<Vec2>() / n,
    );
    (0..ring.len())
        .map(|k| {
            [
                centre,
                Point::Old(ring[k]),
                Point::Old(ring[(k + 1) % ring.len()]),
            ]
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use ffdkit_geom::primitives::{Primitive, is_watertight, signed_volume};

    /// A jittered, rotated `n × n` grid of triangles over a square wider than `[−1, 1]²`.
    fn cells(n: usize) -> (Vec<Vec2>, Vec<[u32; 3]>) {
        let (c, s) = (0.3f64.cos(), 0.3f64.sin());
        let mut points = Vec::new();
        for j in 0..=n {
            for i in 0..=n {
                let inner = i > 0 && j > 0 && i < n && j < n;
                let jitter = if inner { 0.3 / n as f64 } else { 0.0 };
                let x = -1.8 + 3.6 * i as f64 / n as f64 + jitter * (7.0 * j as f64).sin();
                let y = -1.8 + 3.6 * j as f64 / n as f64 + jitter * (5.0 * i as f64).cos();
                points.push(Vec2::new(c * x - s * y, s * x + c * y));
            }
        }
        let id = |i: usize, j: usize| (j * (n + 1) + i) as u32;
        let mut triangles = Vec::new();
        for j in 0..n {
            for i in 0..n {
                triangles.push([id(i, j), id(i + 1, j), id(i + 1, j + 1)]);
                triangles.push([id(i, j), id(i + 1, j + 1), id(i, j + 1)]);
            }
        }
        (points, triangles)
    }

    /// Whether some cell holds all of `q` (to within `tol`).
    fn in_one_cell(cells: Cells, q: &[Vec2], tol: f64) -> bool {
        cells.triangles.iter().any(|t| {
            let c = t.map(|i| cells.points[i as usize]);
            q.iter()
                .all(|&p| (0..3).all(|k| side(c[k], c[(k + 1) % 3], p) >= -tol))
        })
    }

    #[test]
    fn every_piece_of_a_cut_sphere_lies_in_one_cell_and_the_sphere_stays_closed() {
        // The sphere seen from +z (front and back sheets, rim faces seen nearly edge-on) cut by a
        // triangulation whose edges run in general directions: watertight, same volume, same
        // orientation, and every face that is not flat in the plane inside one cell.
        let m = Primitive::Sphere.mesh(16).unwrap();
        let uv: Vec<Vec2> = m.vertices.iter().map(|p| Vec2::new(p.x, p.y)).collect();
        let (points, triangles) = cells(9);
        let c = Cells {
            points: &points,
            triangles: &triangles,
        };
        let outside = m
            .triangles
            .iter()
            .filter(|t| !in_one_cell(c, &t.map(|i| uv[i as usize]), 1e-9))
            .count();
        assert!(
            outside > 100,
            "the input is not already inside the cells: {outside}"
        );
        let cut = cut_along(&m, &uv, c, 1e-9, usize::MAX).unwrap();
        assert!(cut.mesh.triangles.len() > m.triangles.len());
        assert!(is_watertight(&cut.mesh));
        assert!((signed_volume(&cut.mesh) - signed_volume(&m)).abs() < 1e-12);
        for (p, q) in cut.mesh.vertices.iter().zip(&cut.uv) {
            assert!((Vec2::new(p.x, p.y) - q).norm() < 1e-12);
        }
        let mut straddling = 0;
        for t in &cut.mesh.triangles {
            let q = t.map(|i| cut.uv[i as usize]);
            let longest = (0..3)
                .map(|k| (q[k] - q[(k + 1) % 3]).norm())
                .fold(0.0, f64::max);
            if cross(q[0], q[1], q[2]).abs() > 1e-6 * longest && !in_one_cell(c, &q, 1e-9) {
                straddling += 1;
            }
        }
        assert!(
            straddling <= cut.boundary_only,
            "{straddling} faces straddle a cell edge ({} cut on their boundary only)",
            cut.boundary_only
        );
        assert!(
            cut.boundary_only * 50 < m.triangles.len(),
            "{}",
            cut.boundary_only
        );
    }

    #[test]
    fn a_face_inside_one_cell_is_kept_and_the_budget_is_kept() {
        let m = Primitive::Sphere.mesh(16).unwrap();
        let uv: Vec<Vec2> = m
            .vertices
            .iter()
            .map(|p| 0.1 * Vec2::new(p.x, p.y))
            .collect();
        let (points, triangles) = cells(1);
        let c = Cells {
            points: &points,
            triangles: &triangles,
        };
        // The sphere, scaled by 1/10, lies in one of the two cells (away from the diagonal).
        let shifted: Vec<Vec2> = uv.iter().map(|q| q + Vec2::new(0.9, -0.6)).collect();
        let cut = cut_along(&m, &shifted, c, 1e-9, usize::MAX).unwrap();
        assert_eq!(cut.mesh.triangles, m.triangles);
        let (points, triangles) = cells(9);
        let c = Cells {
            points: &points,
            triangles: &triangles,
        };
        let full = cut_along(&m, &uv, c, 1e-9, usize::MAX).unwrap();
        let n = full.mesh.triangles.len();
        assert!(cut_along(&m, &uv, c, 1e-9, n).is_some());
        assert!(cut_along(&m, &uv, c, 1e-9, n - 1).is_none());
    }
}
