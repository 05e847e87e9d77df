//! Cutting a mesh along the cells of the axis map ([`crate::axis`]), so that the map is affine on
//! every triangle.
//!
//! The output of the extruded FFD [VDM 2007, Sect. 4.4] maps the vertices only; each triangle is
//! the linear interpolant of the exact image. The axis map is affine on each cell of the image
//! plane — the horizontal strips between consecutive rows, each cut into triangles by segments
//! joining the rows' knots — so a
//! triangle lying in one cell is mapped exactly, and when every triangle does, the output is the
//! exact image of the base under the injective map of space `(a, b, w) ↦ (s_a(a, b), b, w)`: it
//! intersects itself exactly where the base does. [`cut_along_cells`] splits every triangle along
//! the row lines it crosses and each strip's part along the strip's segments (convex pieces,
//! fanned into triangles of the same orientation). New vertices lie on the base's edges, where
//! both faces of an edge create the same one: a watertight mesh stays watertight, and its surface
//! (so its silhouettes, from any view) is unchanged.

use std::collections::HashMap;

use ffdkit_geom::{TriMesh, Vec2, Vec3};

/// A cut line inside one strip, from a point on its lower row to one on its upper row.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Segment {
    /// The end on the strip's lower row.
    pub from: Vec2,
    /// The end on the strip's upper row.
    pub to: Vec2,
    /// Ids of the two ends (knots), shared by every segment that meets one: an edge lying on a
    /// row line is split at a knot once, whichever strip's segment reaches it.
    pub knots: (usize, usize),
}

/// The cells: rows at heights `rows` (increasing, image-plane `b`) and, for the strip between rows
/// `k` and `k + 1`, its segments `strips[k]` from row `k` to row `k + 1`, left to right and not
/// crossing inside the strip (as the axis map's are). The strip is cut along each. A segment
/// meets a row inside the mesh's projection only at a knot that segments of the strips on both
/// sides of the row reach, so the first and last rows' knots lie beyond the mesh (as do both
/// ends of every row): the cut stays watertight.
#[derive(Debug, Clone, PartialEq)]
pub struct Cells {
    /// Heights of the row lines, increasing.
    pub rows: Vec<f64>,
    /// Each strip's segments.
    pub strips: Vec<Vec<Segment>>,
}

/// Relative distance below which a vertex counts as lying on a cut line.
const ON_LINE: f64 = 1e-12;

/// A cut line: a row (by index) or segment `j` of strip `k`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
enum Line {
    Row(usize),
    Segment(usize, usize),
}

impl Cells {
    /// Signed distance of `p` from `line`: positive above a row, left of a segment (looking from
    /// its lower end).
    fn side(&self, line: Line, p: Vec2) -> f64 {
        match line {
            Line::Row(l) => p.y - self.rows[l],
            Line::Segment(k, j) => {
                let Segment { from: s, to: e, .. } = self.strips[k][j];
                let d = e - s;
                (d.x * (p.y - s.y) - d.y * (p.x - s.x)) / d.norm()
            }
        }
    }
}

/// What a vertex made on an edge is keyed by: the line that crossed the edge, or, for an edge
/// lying on a row line, the knot where a segment reached it.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
enum Crossing {
    Line(Line),
    Knot(usize),
}

/// Splits the triangles of `mesh`, seen through `project`, along `cells` (module doc): the cut
/// mesh (the input's vertices first, in order) and, per triangle, the face of `mesh` it is a
/// piece of (a face's pieces consecutive, as the exact silhouettes unite them,
/// [`crate::exact::Projected`]); `None` once it would have more than `budget` triangles.
pub fn cut_along_cells(
    mesh: &TriMesh,
    project: impl Fn(&Vec3) -> Vec2,
    cells: &Cells,
    budget: usize,
) -> Option<(TriMesh, Vec<u32>)> {
    let mut cut = Cutter {
        vertices: mesh.vertices.clone(),
        points: mesh.vertices.iter().map(&project).collect(),
        made: HashMap::new(),
        triangles: Vec::with_capacity(mesh.triangles.len()),
        faces: Vec::with_capacity(mesh.triangles.len()),
        face: 0,
        eps: 0.0,
    };
    let (lo, hi) = cut
        .points
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), p| {
            (lo.min(p.x.min(p.y)), hi.max(p.x.max(p.y)))
        });
    let eps = ON_LINE * (hi - lo).max(f64::MIN_POSITIVE);
    cut.eps = eps;
    let rows = &cells.rows;
    for (f, t) in mesh.triangles.iter().enumerate() {
        cut.face = f as u32;
        let ys = t.map(|i| cut.points[i as usize].y);
        let (ylo, yhi) = (ys[0].min(ys[1]).min(ys[2]), ys[0].max(ys[1]).max(ys[2]));
        let mut rest = t.to_vec();
        let first = rows.partition_point(|&r| r <= ylo + eps);
        for l in (first..rows.len()).take_while(|&l| rows[l] < yhi - eps) {
            let (below, above) = cut.split(&rest, Line::Row(l), cells, &project);
            cut.strip_cut(below, cells, &project);
            rest = above;
            if cut.triangles.len() > budget {
                return None;
            }
        }
        cut.strip_cut(rest, cells, &project);
        if cut.triangles.len() > budget {
            return None;
        }
    }
    Some((TriMesh::new(cut.vertices, cut.triangles), cut.faces))
}

/// The growing output of [`cut_along_cells`].
struct Cutter {
    vertices: Vec<Vec3>,
    points: Vec<Vec2>,
    /// The vertex made on edge `(i, j)`, `i < j`, by a crossing.
    made: HashMap<(u32, u32, Crossing), u32>,
    triangles: Vec<[u32; 3]>,
    /// Per triangle, the input face it is a piece of.
    faces: Vec<u32>,
    /// The input face being cut.
    face: u32,
    eps: f64,
}

impl Cutter {
    /// The convex polygon `poly` split by `line` into its parts on the negative and the positive
    /// side (vertices on the line in both; a part without a vertex strictly on its side is empty).
    fn split(
        &mut self,
        poly: &[u32],
        l: Line,
        cells: &Cells,
        project: &impl Fn(&Vec3) -> Vec2,
    ) -> (Vec<u32>, Vec<u32>) {
        let s: Vec<f64> = poly
            .iter()
            .map(|&i| {
                let v = cells.side(l, self.points[i as usize]);
                if v.abs() <= self.eps { 0.0 } else { v }
            })
            .collect();
        let (mut neg, mut pos) = (Vec::new(), Vec::new());
        for k in 0..poly.len() {
            let m = (k + 1) % poly.len();
            if s[k] <= 0.0 {
                neg.push(poly[k]);
            }
            if s[k] >= 0.0 {
                pos.push(poly[k]);
            }
            if s[k] * s[m] < 0.0 {
                let v = self.vertex_on(poly[k], poly[m], l, cells, project);
                neg.push(v);
                pos.push(v);
            }
        }
        let strictly = |sign: f64| s.iter().any(|&v| v * sign > 0.0);
        (
            if strictly(-1.0) { neg } else { Vec::new() },
            if strictly(1.0) { pos } else { Vec::new() },
        )
    }

    /// The vertex where line `l` crosses edge `(i, j)`, made once for both faces of the edge (an
    /// edge on a row line is crossed by segments of the strips on both sides of it, which meet
    /// the row at shared knots).
    fn vertex_on(
        &mut self,
        i: u32,
        j: u32,
        l: Line,
        cells: &Cells,
        project: &impl Fn(&Vec3) -> Vec2,
    ) -> u32 {
        let (i, j) = (i.min(j), i.max(j));
        let key = match l {
            Line::Segment(k, s) => {
                let on = |r: usize| {
                    [i, j].iter().all(|&v| {
                        cells.side(Line::Row(r), self.points[v as usize]).abs() <= self.eps
                    })
                };
                let knots = cells.strips[k][s].knots;
                if on(k) {
                    Crossing::Knot(knots.0)
                } else if on(k + 1) {
                    Crossing::Knot(knots.1)
                } else {
                    Crossing::Line(l)
                }
            }
            Line::Row(_) => Crossing::Line(l),
        };
        if let Some(&v) = self.made.get(&(i, j, key)) {
            return v;
        }
        let (si, sj) = (
            cells.side(l, self.points[i as usize]),
            cells.side(l, self.points[j as usize]),
        );
        let t = si / (si - sj);
        let (a, b) = (self.vertices[i as usize], self.vertices[j as usize]);
        let p = a + t * (b - a);
        let v = self.vertices.len() as u32;
        self.vertices.push(p);
        self.points.push(project(&p));
        self.made.insert((i, j, key), v);
        v
    }

    /// Emits the part `poly` of one strip (or beyond the rows), split along the strip's segments
    /// left to right.
    fn strip_cut(&mut self, poly: Vec<u32>, cells: &Cells, project: &impl Fn(&Vec3) -> Vec2) {
        if poly.len() < 3 {
            return;
        }
        let y = poly.iter().map(|&i| self.points[i as usize].y).sum::<f64>() / poly.len() as f64;
        let k = cells.rows.partition_point(|&r| r <= y);
        let mut rest = poly;
        if k > 0 && k < cells.rows.len() {
            // Segments left of the piece leave it whole, and so do all before them; the first
            // right of it, all after it (the segments do not cross in the strip): only those
            // meeting the piece's extent are tried.
            let (lo, hi) = rest
                .iter()
                .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), &i| {
                    let x = self.points[i as usize].x;
                    (lo.min(x), hi.max(x))
                });
            let strip = &cells.strips[k - 1];
            let first = strip.partition_point(|g| g.from.x.max(g.to.x) < lo - self.eps);
            for (s, g) in strip.iter().enumerate().skip(first) {
                if g.from.x.min(g.to.x) > hi + self.eps {
                    break;
                }
                let (right, left) = self.split(&rest, Line::Segment(k - 1, s), cells, project);
                self.fan(&left);
                rest = right;
                if rest.is_empty() {
                    return;
                }
            }
        }
        self.fan(&rest);
    }

    /// Fans the convex polygon `poly` (at least three vertices, or none) into triangles.
    fn fan(&mut self, poly: &[u32]) {
        for k in 1..poly.len().saturating_sub(1) {
            self.triangles.push([poly[0], poly[k], poly[k + 1]]);
            self.faces.push(self.face);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use ffdkit_geom::primitives::{Primitive, is_watertight, signed_volume};

    /// Cells as the axis map makes them: knots beyond the mesh at both ends of every row, two
    /// inner knots on every row but the first and last, each strip cut by the inner segments of
    /// its zipper triangulation (fans where a row has more knots than the next).
    fn zipped(rows: Vec<f64>) -> Cells {
        let n = rows.len();
        let knots = |r: usize| -> Vec<f64> {
            if r == 0 || r + 1 == n {
                vec![-1.5, 1.5]
            } else {
                vec![-1.5, -0.3, 0.4 - 0.05 * r as f64, 1.5]
            }
        };
        let strips = (1..n)
            .map(|k| {
                let (lower, upper) = (knots(k - 1), knots(k));
                let z = crate::axis::zipper(&lower, &upper);
                z[1..z.len() - 1]
                    .iter()
                    .map(|&(i, j)| Segment {
                        from: Vec2::new(lower[i], rows[k - 1]),
                        to: Vec2::new(upper[j], rows[k]),
                        knots: (10 * (k - 1) + i, 10 * k + j),
                    })
                    .collect()
            })
            .collect();
        Cells { rows, strips }
    }

    /// The cut of `mesh` along `cells` keeps its surface, stays watertight, and no cut line
    /// passes through any of its triangles.
    fn assert_cut(mesh: &TriMesh, cells: &Cells) {
        let project = |p: &Vec3| Vec2::new(p.x, p.y);
        let (cut, faces) = cut_along_cells(mesh, project, cells, usize::MAX).unwrap();
        assert!(cut.triangles.len() > 2 * mesh.triangles.len());
        assert_eq!(faces.len(), cut.triangles.len());
        assert!(faces.windows(2).all(|w| w[1] == w[0] || w[1] == w[0] + 1));
        assert_eq!(cut.vertices[..mesh.vertices.len()], mesh.vertices[..]);
        assert!(is_watertight(&cut), "both faces of an edge split it alike");
        assert!((signed_volume(&cut) - signed_volume(mesh)).abs() < 1e-12);
        let n = cells.rows.len();
        let apart = |s: [f64; 3]| s.iter().all(|&v| v >= -1e-12) || s.iter().all(|&v| v <= 1e-12);
        for t in 0..cut.triangles.len() {
            let c = cut.corners(t).map(|p| project(&p));
            let mid = (c[0] + c[1] + c[2]) / 3.0;
            for l in 0..n {
                assert!(apart(c.map(|p| cells.side(Line::Row(l), p))));
            }
            let k = cells.rows.partition_point(|&r| r <= mid.y);
            if k > 0 && k < n {
                for s in 0..cells.strips[k - 1].len() {
                    assert!(apart(c.map(|p| cells.side(Line::Segment(k - 1, s), p))));
                }
            }
        }
    }

    #[test]
    fn every_piece_lies_in_one_cell_and_the_surface_is_kept() {
        let sphere = Primitive::Sphere.mesh(12).unwrap();
        assert_cut(
            &sphere,
            &zipped((0..9).map(|k| -0.8 + 0.2 * k as f64).collect()),
        );
    }

    #[test]
    fn edges_on_a_row_line_are_split_once_at_its_knots() {
        // The cube's edges at y = -0.5, 0 and 0.5 lie on the row lines, which segments of the
        // strips below and above reach at the same inner knots.
        let cube = Primitive::Cube.mesh(4).unwrap();
        assert!(cube.vertices.iter().any(|p| p.y == 0.0));
        assert_cut(&cube, &zipped(vec![-0.75, -0.5, 0.0, 0.5, 0.75]));
    }
}
