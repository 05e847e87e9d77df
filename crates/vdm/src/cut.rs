//! Cutting a mesh along the edges of a planar triangulation, so that a map that is affine on each
//! triangle of it is affine on each triangle of the cut mesh (`docs/design.md`, "Cut along the
//! kinks").
//!
//! Free mode moves `(x, y, z)` (V1 = z) to `(f(x, y), z)` [VDM 2007, Sect. 4.4]; with a
//! piecewise-linear `f` that map of space is injective and affine on every prism over a triangle
//! of `f`'s triangulation, so on every piece of a base triangle inside one such prism the
//! vertex-mapped output is the exact image. Each mesh vertex has plane coordinates `uv` (its
//! projection) and a location among the triangulation's cells, to within `tol`: at a vertex, on
//! an edge, inside a cell or outside. Every mesh edge `a b` is split where it crosses an edge of
//! the triangulation or passes through one of its vertices, each split point located on what it
//! crossed (one per edge, vertex and crossing, none at what its ends are located on, so both
//! faces of an edge share them and a watertight mesh stays watertight), and every face `T` is cut
//! into the convex polygons `T ∩ M` for the triangulation's triangles `M`: the face's boundary
//! points located in (closed) `M` and the triangulation's vertices strictly inside the face,
//! each polygon fanned into triangles. Membership is decided by the locations, not by testing
//! points against `M`'s edges, so a thin piece is kept rather than dropped and the pieces tile
//! the face by construction (`1e-6`-thin pieces dropped as slivers left holes next to the
//! outline, and those faces straddled the kinks). The new points lie on the face (barycentric in
//! it), so the surface is kept. A face whose pieces so made do not tile it (seen edge-on, its
//! projected points too close to a line to sort and measure, as at the outline) is cut along
//! chords instead: each joins two of its boundary points located on one cell edge or vertex, and
//! each region between them must have all its points in one cell by their locations (jeep →
//! bunny: 5 166 faces cut on their boundary alone without the chords, 131 with). A face that
//! neither way tiles (outside the triangulation, or a near-degenerate meeting) is triangulated on
//! its split boundary alone, monotone along its longest projected edge: still watertight, no
//! longer exactly affine inside.

use std::collections::HashMap;

use ffdkit_geom::polygon::segment_distance;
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
    /// The input face each triangle is a piece of (a face's pieces consecutive).
    pub faces: Vec<u32>,
    /// Faces triangulated on their split boundary alone (see the module doc).
    pub boundary_only: usize,
    /// Which of several maps carries each vertex, where the caller cut the mesh piece by piece
    /// ([`crate::cdt_map::CdtMap::cut_along_kinks`], the parts mapped apart); empty when one map
    /// carries them all.
    pub part: Vec<u32>,
}

impl Cut {
    /// The map that carries vertex `k` ([`Cut::part`]; 0 where one map carries them all).
    pub fn part_of(&self, k: usize) -> usize {
        self.part.get(k).map_or(0, |&p| p as usize)
    }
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

/// Where a point lies among the cells, to within a tolerance: at a vertex, on an edge (its ends,
/// smaller id first), inside a cell, or outside them all. A point belongs to the closed cells
/// its location is part of, so two faces that share a point agree on its cells, and the pieces
/// of a face tile it by construction (no test of points against cells near their edges).
#[derive(Clone, Copy, PartialEq, Eq, Debug)]
enum Loc {
    Vertex(u32),
    Edge(u32, u32),
    Cell(u32),
    Outside,
}

impl Loc {
    fn edge(p: u32, q: u32) -> Loc {
        Loc::Edge(p.min(q), p.max(q))
    }

    /// Whether the closed cell `m` (vertex ids `tri`) holds the point.
    fn in_cell(self, m: u32, tri: &[u32; 3]) -> bool {
        match self {
            Loc::Vertex(v) => tri.contains(&v),
            Loc::Edge(p, q) => tri.contains(&p) && tri.contains(&q),
            Loc::Cell(c) => c == m,
            Loc::Outside => false,
        }
    }

    /// Where this location puts a point `p` of it: the cell vertex, the nearest point of the
    /// cell edge, else `p` itself.
    fn point(self, p: Vec2, cells: Cells) -> Vec2 {
        let at = |i: u32| cells.points[i as usize];
        match self {
            Loc::Vertex(v) => at(v),
            Loc::Edge(a, b) => {
                let (a, b) = (at(a), at(b));
                let e = b - a;
                a + e * ((p - a).dot(&e) / e.norm_squared()).clamp(0.0, 1.0)
            }
            Loc::Cell(_) | Loc::Outside => p,
        }
    }

    /// Whether a split point at `other` on a mesh edge from this point is this point itself: a
    /// line through it meets the cell edges through its vertex, or its edge, only there.
    fn absorbs(self, other: Loc) -> bool {
        match (self, other) {
            (Loc::Vertex(v), Loc::Vertex(w)) => v == w,
            (Loc::Vertex(v), Loc::Edge(p, q)) => v == p || v == q,
            (Loc::Edge(..), Loc::Edge(..)) => self == other,
            _ => false,
        }
    }
}

/// Whether `d` is less than the best distance so far.
fn better<T>(best: &Option<(f64, T)>, d: f64) -> bool {
    best.as_ref().is_none_or(|b| d < b.0)
}

/// The location of `p`: the nearest cell vertex within `2 tol` (the split rule below treats a
/// vertex within `tol` of an edge's line and within `tol` along it from the end as the end), else
/// the nearest cell edge within `tol` (also from outside every cell, so that a face poking out of
/// them by that much is still covered), else the cell holding it, else outside.
fn locate(p: Vec2, cells: Cells, grid: &Grid, tol: f64) -> Loc {
    let mut vertex: Option<(f64, u32)> = None;
    let mut edge: Option<(f64, Loc)> = None;
    let mut cell: Option<(f64, u32)> = None;
    for m in grid.near(&[p], 2.0 * tol) {
        let tri = cells.triangles[m as usize];
        let c = tri.map(|i| cells.points[i as usize]);
        let cm = cross(c[0], c[1], c[2]);
        if cm == 0.0 {
            continue;
        }
        for k in 0..3 {
            let d = (c[k] - p).norm();
            if d <= 2.0 * tol && better(&vertex, d) {
                vertex = Some((d, tri[k]));
            }
            let d = segment_distance(p, c[k], c[(k + 1) % 3]);
            if d <= tol && better(&edge, d) {
                edge = Some((d, Loc::edge(tri[k], tri[(k + 1) % 3])));
            }
        }
        let depth = (0..3)
            .map(|k| cm.signum() * side(c[k], c[(k + 1) % 3], p))
            .fold(f64::INFINITY, f64::min);
        if depth >= 0.0 && better(&cell, -depth) {
            cell = Some((-depth, m));
        }
    }
    match (vertex, edge, cell) {
        (Some((_, v)), _, _) => Loc::Vertex(v),
        (None, Some((_, e)), _) => e,
        (None, None, Some((_, m))) => Loc::Cell(m),
        _ => Loc::Outside,
    }
}

/// Split points along `a → b` (locations `la`, `lb`): parameters `t ∈ (0, 1)` where the segment
/// crosses an edge of `cells` (both its ends farther than `tol` from the segment's line) or passes
/// within `tol` of one of its vertices, with their locations, sorted, each location once, none
/// that either end absorbs ([`Loc::absorbs`]).
fn edge_splits(
    (a, la): (Vec2, Loc),
    (b, lb): (Vec2, Loc),
    cells: Cells,
    grid: &Grid,
    tol: f64,
) -> Vec<(f64, Loc)> {
    let len = (b - a).norm();
    if len == 0.0 {
        return Vec::new();
    }
    let dir = (b - a) / len;
    let mut ts = Vec::new();
    for t in grid.near(&[a, b], tol) {
        let ids = cells.triangles[t as usize];
        let tri = ids.map(|i| cells.points[i as usize]);
        for k in 0..3 {
            let (p, q) = (tri[k], tri[(k + 1) % 3]);
            let (dp, dq) = (side(a, b, p), side(a, b, q));
            if dp.abs() <= tol {
                ts.push(((p - a).dot(&dir) / len, Loc::Vertex(ids[k])));
            }
            if (dp > tol && dq < -tol) || (dp < -tol && dq > tol) {
                let (da, db) = (side(p, q, a), side(p, q, b));
                if (da > 0.0) != (db > 0.0) && da != 0.0 && db != 0.0 {
                    ts.push((da / (da - db), Loc::edge(ids[k], ids[(k + 1) % 3])));
                }
            }
        }
    }
    ts.retain(|&(s, l)| s > 0.0 && s < 1.0 && !la.absorbs(l) && !lb.absorbs(l));
    ts.sort_by(|x, y| x.0.total_cmp(&y.0));
    let mut out: Vec<(f64, Loc)> = Vec::with_capacity(ts.len());
    for x in ts {
        if out.iter().all(|y| y.1 != x.1) {
            out.push(x);
        }
    }
    out
}

/// A point of the cut mesh: an input vertex or a new one (position and plane coordinates).
#[derive(Clone, Copy)]
enum Point {
    Old(u32),
    New(Vec3, Vec2),
}

/// Cuts `mesh` (plane coordinates `uv` per vertex) along the edges of `cells`, points within
/// `tol` of a cell vertex or edge taken as on it; `None` when the cut mesh would have more than
/// `max_triangles` triangles. The cut's plane coordinates of a point taken as on a cell vertex
/// or edge are that vertex or the edge's nearest point where that is at most `snap` away (then
/// every piece made of such points lies in its closed cell, and a map affine on the cells is
/// affine on it evaluated there); else the point's own.
pub fn cut_along(
    mesh: &TriMesh,
    uv: &[Vec2],
    cells: Cells,
    (tol, snap): (f64, f64),
    max_triangles: usize,
) -> Option<Cut> {
    let grid = Grid::new(cells);
    let edges = mesh.unique_edges();
    let mut locs: Vec<Loc> = uv
        .par_iter()
        .map(|&p| locate(p, cells, &grid, tol))
        .collect();
    let end = |i: u32| (uv[i as usize], locs[i as usize]);
    let splits: Vec<Vec<(f64, Loc)>> = edges
        .par_iter()
        .map(|&(a, b)| edge_splits(end(a), end(b), cells, &grid, tol))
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
        for &(t, l) in ts {
            vertices.push(pa + t * (pb - pa));
            coords.push(qa + t * (qb - qa));
            locs.push(l);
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
            face_pieces(
                t,
                &ring,
                &on,
                (&coords, &locs),
                &vertices,
                cells,
                &grid,
                tol,
            )
        })
        .collect();
    let total: usize = pieces.iter().map(|p| p.0.len()).sum();
    if total > max_triangles {
        return None;
    }
    let mut triangles = Vec::with_capacity(total);
    let mut faces = Vec::with_capacity(total);
    let mut boundary_only = 0;
    for (face, (tris, fallback)) in pieces.into_iter().enumerate() {
        boundary_only += usize::from(fallback);
        faces.resize(faces.len() + tris.len(), face as u32);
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
    // Each point where its location puts it, if that is within `snap`.
    for (q, &l) in coords.iter_mut().zip(&locs) {
        let to = l.point(*q, cells);
        if (to - *q).norm() <= snap {
            *q = to;
        }
    }
    Some(Cut {
        mesh: TriMesh::new(vertices, triangles),
        uv: coords,
        faces,
        boundary_only,
        part: Vec::new(),
    })
}

/// The triangles face `t` (boundary `ring`: vertex ids into `vertices` / `uv` and `locs`, on its
/// edges `on`) is cut into, and whether it was triangulated on its boundary alone.
#[allow(clippy::too_many_arguments)]
fn face_pieces(
    t: &[u32; 3],
    ring: &[u32],
    on: &[u8],
    (uv, locs): (&[Vec2], &[Loc]),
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
    let pieces = (area != 0.0)
        .then(|| overlay(t, ring, (uv, locs), vertices, cells, grid, tol))
        .flatten();
    match pieces.or_else(|| chords(ring, (uv, locs), vertices, cells, grid, tol)) {
        Some(tris) => (tris, false),
        None => (monotone(ring, on, uv, vertices), true),
    }
}

/// The face cut along chords and each region between them fanned, for a face the overlay could
/// not tile: a thin face seen nearly edge-on, at the outline, whose points' locations are exact
/// where the projected polygons are too thin to sort and measure. A chord joins two boundary
/// points, not neighbours on `ring`, whose locations lie on one cell edge or vertex
/// ([`Loc::absorbs`]), taken in turn (those between points at one location first) unless they
/// cross one taken already; every region must have all its points in one closed cell (by their
/// locations), so that the map is affine on each piece, as for the overlay. `None` otherwise, or
/// when the pieces do not tile the face.
fn chords(
    ring: &[u32],
    (uv, locs): (&[Vec2], &[Loc]),
    vertices: &[Vec3],
    cells: Cells,
    grid: &Grid,
    tol: f64,
) -> Option<Vec<[Point; 3]>> {
    let n = ring.len();
    let loc = |k: usize| locs[ring[k] as usize];
    // Candidates, those between points at one location first: on a face seen exactly edge-on
    // along a cell edge every point lies on that edge, and a chord from a point on it to the
    // edge's end crosses the chord between the two points at that end, which is the cut the map
    // needs (the knight's base ring standing on the dragon's outline: 64 faces cut on their
    // boundary alone while any two crossing chords refused them all).
    let mut candidates: Vec<(bool, usize, usize)> = Vec::new();
    for i in 0..n {
        for j in i + 2..n {
            let (a, b) = (loc(i), loc(j));
            if !(i == 0 && j == n - 1) && (a.absorbs(b) || b.absorbs(a)) {
                candidates.push((a != b, i, j));
            }
        }
    }
    // More than two chords a point: many points at one location, not a face this mends (and the
    // splitting below would be quadratic in the chords).
    if candidates.len() > 2 * n {
        return None;
    }
    candidates.sort_unstable();
    let crossing = |(a, b): (usize, usize), (c, d): (usize, usize)| {
        (a < c && c < b && b < d) || (c < a && a < d && d < b)
    };
    let mut cuts: Vec<(usize, usize)> = Vec::with_capacity(candidates.len());
    for (_, i, j) in candidates {
        if cuts.iter().all(|&x| !crossing(x, (i, j))) {
            cuts.push((i, j));
        }
    }
    // Split the ring along each chord in turn; the regions left are the pieces.
    let mut regions: Vec<Vec<usize>> = vec![(0..n).collect()];
    for &(i, j) in &cuts {
        // The region holding both ends, not neighbours there (else a chord already cut), and
        // the ends' places in it.
        let Some((r, a, b)) = regions.iter().enumerate().find_map(|(r, region)| {
            let a = region.iter().position(|&k| k == i)?;
            let b = region.iter().position(|&k| k == j)?;
            let m = region.len();
            ((a + 1) % m != b && (b + 1) % m != a).then_some((r, a, b))
        }) else {
            continue;
        };
        let region = regions.swap_remove(r);
        let m = region.len();
        // The two arcs of the cyclic region between the chord's ends, each with both ends.
        let arc = |from: usize, to: usize| {
            (0..=(to + m - from) % m)
                .map(|d| region[(from + d) % m])
                .collect::<Vec<usize>>()
        };
        regions.push(arc(a, b));
        regions.push(arc(b, a));
    }
    let mut out = Vec::new();
    for region in regions {
        let seen: Vec<Vec2> = region.iter().map(|&k| uv[ring[k] as usize]).collect();
        let in_one = grid.near(&seen, tol).into_iter().any(|m| {
            let tri = &cells.triangles[m as usize];
            region.iter().all(|&k| loc(k).in_cell(m, tri))
        });
        if !in_one {
            return None;
        }
        let piece: Vec<(Point, Vec2, Vec3)> = region
            .iter()
            .map(|&k| {
                let i = ring[k] as usize;
                (Point::Old(ring[k]), uv[i], vertices[i])
            })
            .collect();
        fan(&piece, tol, &mut out);
    }
    closes(ring, &out).then_some(out)
}

/// Whether `p` is inside the triangle `c` (twice-signed area `area`) by more than `tol`.
fn strictly_inside(c: [Vec2; 3], area: f64, p: Vec2, tol: f64) -> bool {
    (0..3).all(|k| area.signum() * side(c[k], c[(k + 1) % 3], p) > tol)
}

/// The face cut into `T ∩ M` for the cells `M`, each fanned: the points of `M` are the boundary
/// points whose location `M` holds and the cell vertices strictly inside the face; `None` if the
/// pieces do not tile the face (relative area `1e-6`, or not as a manifold patch).
fn overlay(
    t: &[u32; 3],
    ring: &[u32],
    (uv, locs): (&[Vec2], &[Loc]),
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
    let mut points: Vec<(Point, Vec2, Vec3, Loc)> = ring
        .iter()
        .map(|&i| {
            let i = i as usize;
            (Point::Old(i as u32), uv[i], vertices[i], locs[i])
        })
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
        points.push((Point::New(x, q), q, x, Loc::Vertex(i)));
    }
    let mut out = Vec::new();
    let mut covered = 0.0;
    for m in near {
        let tri = &cells.triangles[m as usize];
        let mut piece: Vec<(Point, Vec2, Vec3)> = points
            .iter()
            .filter(|p| p.3.in_cell(m, tri))
            .map(|p| (p.0, p.1, p.2))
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
        let a: f64 = (1..piece.len() - 1)
            .map(|k| cross(piece[0].1, piece[k].1, piece[k + 1].1))
            .sum();
        // A cell that only touches the face (its points on one line): no piece.
        if a * area.signum() <= 0.0 {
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
        let cut = cut_along(&m, &uv, c, (1e-9, 2e-9), usize::MAX).unwrap();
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
    fn points_taken_as_on_a_cell_vertex_or_edge_are_put_there_within_the_snap() {
        // The unit square in two cells along its diagonal; a face with one corner 1e-10 from the
        // cell vertex (1, 1) and one 3e-10 off the diagonal, the third well inside a cell.
        let points = [
            Vec2::new(0.0, 0.0),
            Vec2::new(1.0, 0.0),
            Vec2::new(1.0, 1.0),
            Vec2::new(0.0, 1.0),
        ];
        let triangles = [[0, 1, 2], [0, 2, 3]];
        let c = Cells {
            points: &points,
            triangles: &triangles,
        };
        let uv = vec![
            Vec2::new(1.0 - 1e-10, 1.0 - 0.5e-10),
            Vec2::new(0.5 + 3e-10, 0.5),
            Vec2::new(0.2, 0.7),
        ];
        let m = TriMesh::new(
            uv.iter().map(|q| Vec3::new(q.x, q.y, 0.0)).collect(),
            vec![[0, 1, 2]],
        );
        let snapped = cut_along(&m, &uv, c, (1e-9, 2e-9), usize::MAX).unwrap();
        assert_eq!(snapped.uv[0], points[2]);
        assert!((snapped.uv[1].x - snapped.uv[1].y).abs() < 1e-16);
        assert_eq!(snapped.uv[2], uv[2]);
        // The same cut, each point mapped at its own place: none moved.
        let kept = cut_along(&m, &uv, c, (1e-9, 0.0), usize::MAX).unwrap();
        assert_eq!(&kept.uv[..3], &uv[..]);
        assert_eq!(kept.mesh.triangles, snapped.mesh.triangles);
        // A snap below the distances (1.1e-10 and 2.1e-10) leaves the points where they are;
        // one between them moves the first only.
        let short = cut_along(&m, &uv, c, (1e-9, 1e-10), usize::MAX).unwrap();
        assert_eq!(&short.uv[..3], &uv[..]);
        let between = cut_along(&m, &uv, c, (1e-9, 1.5e-10), usize::MAX).unwrap();
        assert_eq!(between.uv[0], points[2]);
        assert_eq!(between.uv[1], uv[1]);
    }

    #[test]
    fn faces_seen_edge_on_at_the_outline_are_cut_along_chords() {
        // A closed prism over a regular 12-gon seen along its axis: its side faces are edge-on,
        // their corners at the outline's vertices, which also has a vertex in the middle of each
        // side (as the real outline has other faces' vertices). The overlay cannot sort such a
        // face's points (all on one segment); cut along the chord between the two points at the
        // middle vertex, each side face is two pieces, each in one cell (until this round: all 24
        // triangulated on their boundary alone).
        let n = 12;
        let corner = |k: usize| {
            let a = std::f64::consts::TAU * k as f64 / n as f64;
            Vec2::new(a.cos(), a.sin())
        };
        let mut vertices: Vec<Vec3> = Vec::new();
        for z in [1.0, -1.0] {
            vertices.extend((0..n).map(|k| Vec3::new(corner(k).x, corner(k).y, z)));
        }
        vertices.extend([Vec3::new(0.0, 0.0, 1.0), Vec3::new(0.0, 0.0, -1.0)]);
        let (top, bottom) = (|k: usize| (k % n) as u32, |k: usize| (n + k % n) as u32);
        let mut triangles = Vec::new();
        for k in 0..n {
            triangles.push([2 * n as u32, top(k), top(k + 1)]);
            triangles.push([2 * n as u32 + 1, bottom(k + 1), bottom(k)]);
            triangles.push([top(k), bottom(k), bottom(k + 1)]);
            triangles.push([top(k), bottom(k + 1), top(k + 1)]);
        }
        let m = TriMesh::new(vertices, triangles);
        assert!(is_watertight(&m));
        let uv: Vec<Vec2> = m.vertices.iter().map(|p| Vec2::new(p.x, p.y)).collect();
        // The cells: the 24-gon of corners and side midpoints, fanned from the centre.
        let mut points = vec![Vec2::zeros()];
        for k in 0..n {
            points.push(corner(k));
            points.push(0.5 * (corner(k) + corner(k + 1)));
        }
        let cells_triangles: Vec<[u32; 3]> = (0..2 * n as u32)
            .map(|k| [0, 1 + k, 1 + (k + 1) % (2 * n as u32)])
            .collect();
        let c = Cells {
            points: &points,
            triangles: &cells_triangles,
        };
        let cut = cut_along(&m, &uv, c, (1e-9, 2e-9), usize::MAX).unwrap();
        assert_eq!(cut.boundary_only, 0);
        assert!(is_watertight(&cut.mesh));
        assert!((signed_volume(&cut.mesh) - signed_volume(&m)).abs() < 1e-12);
        // Every piece, edge-on ones too, in one closed cell; each side face in two pieces.
        for t in &cut.mesh.triangles {
            let q = t.map(|i| cut.uv[i as usize]);
            assert!(in_one_cell(c, &q, 1e-9), "{q:?}");
        }
        let sides = (0..m.triangles.len()).filter(|f| f % 4 >= 2);
        for f in sides {
            let pieces = cut.faces.iter().filter(|&&g| g as usize == f).count();
            assert!(pieces >= 2, "side face {f}: {pieces} pieces");
        }
    }

    #[test]
    fn a_wall_standing_on_a_cell_edge_across_a_cell_vertex_is_cut_there() {
        // A wall seen exactly edge-on along the cells' edge y = 0, from x = 0.5 to 1.5 across the
        // cell vertex (1, 0): its vertical edges lie on cell edges, and a chord from one of them
        // to the vertex crosses the chord between the wall's two points at the vertex, which is
        // the cut it needs. Taken in turn, those at one location first, every piece lies in one
        // cell (with any crossing refusing them all, both faces were cut on their boundary
        // alone).
        let vertices = vec![
            Vec3::new(0.5, 0.0, 1.0),
            Vec3::new(0.5, 0.0, -1.0),
            Vec3::new(1.5, 0.0, -1.0),
            Vec3::new(1.5, 0.0, 1.0),
        ];
        let m = TriMesh::new(vertices, vec![[0, 1, 2], [0, 2, 3]]);
        let uv: Vec<Vec2> = m.vertices.iter().map(|p| Vec2::new(p.x, p.y)).collect();
        let points: Vec<Vec2> = [
            (0.0, 0.0),
            (1.0, 0.0),
            (2.0, 0.0),
            (0.0, 1.0),
            (1.0, 1.0),
            (2.0, 1.0),
        ]
        .iter()
        .map(|&(x, y)| Vec2::new(x, y))
        .collect();
        let triangles = [[0, 1, 4], [0, 4, 3], [1, 2, 5], [1, 5, 4]];
        let c = Cells {
            points: &points,
            triangles: &triangles,
        };
        let cut = cut_along(&m, &uv, c, (1e-9, 2e-9), usize::MAX).unwrap();
        assert_eq!(cut.boundary_only, 0);
        for f in 0..2 {
            assert!(
                cut.faces.iter().filter(|&&g| g == f).count() >= 2,
                "face {f}"
            );
        }
        for t in &cut.mesh.triangles {
            // In one cell by its x (the wall's uv are all on y = 0): on one side of x = 1.
            let x = t.map(|i| cut.uv[i as usize].x);
            assert!(
                x.iter().all(|&v| v <= 1.0 + 1e-12) || x.iter().all(|&v| v >= 1.0 - 1e-12),
                "{x:?}"
            );
        }
        // The pieces' areas (in 3D) add up to the wall's.
        let area = |mesh: &TriMesh| -> f64 {
            (0..mesh.triangles.len())
                .map(|t| {
                    let c = mesh.corners(t);
                    0.5 * (c[1] - c[0]).cross(&(c[2] - c[0])).norm()
                })
                .sum()
        };
        assert!((area(&cut.mesh) - area(&m)).abs() < 1e-12);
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
        let cut = cut_along(&m, &shifted, c, (1e-9, 2e-9), usize::MAX).unwrap();
        assert_eq!(cut.mesh.triangles, m.triangles);
        let (points, triangles) = cells(9);
        let c = Cells {
            points: &points,
            triangles: &triangles,
        };
        let full = cut_along(&m, &uv, c, (1e-9, 2e-9), usize::MAX).unwrap();
        let n = full.mesh.triangles.len();
        assert!(cut_along(&m, &uv, c, (1e-9, 2e-9), n).is_some());
        assert!(cut_along(&m, &uv, c, (1e-9, 2e-9), n - 1).is_none());
    }
}
