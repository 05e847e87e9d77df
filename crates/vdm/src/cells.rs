//! Cutting a mesh along the cells of the axis map ([`crate::axis`]), so that the map is affine on
//! every triangle.
//!
//! The output of the extruded FFD [VDM 2007, Sect. 4.4] maps the vertices only; each triangle is
//! the linear interpolant of the exact image. The axis map is affine on each cell of the image
//! plane — the horizontal strips between consecutive rows, each split in two by a diagonal — so a
//! triangle lying in one cell is mapped exactly, and when every triangle does, the output is the
//! exact image of the base under the injective map of space `(a, b, w) ↦ (s_a(a, b), b, w)`: it
//! intersects itself exactly where the base does. [`cut_along_cells`] splits every triangle along
//! the row lines it crosses and each strip's part along the strip's diagonal (convex pieces,
//! fanned into triangles of the same orientation). New vertices lie on the base's edges, where
//! both faces of an edge create the same one: a watertight mesh stays watertight, and its surface
//! (so its silhouettes, from any view) is unchanged.

use std::collections::HashMap;

use ffdkit_geom::{TriMesh, Vec2, Vec3};

/// The cells: rows at heights `rows` (increasing, image-plane `b`) and, for the strip between rows
/// `k` and `k + 1`, its diagonal `diagonals[k]` from row `k` to row `k + 1`, each end beyond the
/// mesh's projection on its row (left below, right above, as the axis map's are): a piece lying
/// on a row line is then crossed by neither strip's diagonal, and the cut stays watertight.
#[derive(Debug, Clone, PartialEq)]
pub struct Cells {
    /// Heights of the row lines, increasing.
    pub rows: Vec<f64>,
    /// Each strip's diagonal.
    pub diagonals: Vec<(Vec2, Vec2)>,
}

/// Relative distance below which a vertex counts as lying on a cut line.
const ON_LINE: f64 = 1e-12;

impl Cells {
    /// Signed distance-like value of `p` from line `l` (rows first, then diagonals): positive
    /// above a row, left of a diagonal (looking from its lower end).
    fn side(&self, l: usize, p: Vec2) -> f64 {
        match l.checked_sub(self.rows.len()) {
            None => p.y - self.rows[l],
            Some(k) => {
                let (s, e) = self.diagonals[k];
                let d = e - s;
                (d.x * (p.y - s.y) - d.y * (p.x - s.x)) / d.norm()
            }
        }
    }
}

/// Splits the triangles of `mesh`, seen through `project`, along `cells` (module doc).
pub fn cut_along_cells(mesh: &TriMesh, project: impl Fn(&Vec3) -> Vec2, cells: &Cells) -> TriMesh {
    let mut cut = Cutter {
        vertices: mesh.vertices.clone(),
        points: mesh.vertices.iter().map(&project).collect(),
        made: HashMap::new(),
        triangles: Vec::with_capacity(mesh.triangles.len()),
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
    for t in &mesh.triangles {
        let ys = t.map(|i| cut.points[i as usize].y);
        let (ylo, yhi) = (ys[0].min(ys[1]).min(ys[2]), ys[0].max(ys[1]).max(ys[2]));
        let mut rest = t.to_vec();
        let first = rows.partition_point(|&r| r <= ylo + eps);
        for l in (first..rows.len()).take_while(|&l| rows[l] < yhi - eps) {
            let (below, above) = cut.split(&rest, l, cells, &project);
            cut.diagonal_cut(below, cells, &project);
            rest = above;
        }
        cut.diagonal_cut(rest, cells, &project);
    }
    TriMesh::new(cut.vertices, cut.triangles)
}

/// The growing output of [`cut_along_cells`].
struct Cutter {
    vertices: Vec<Vec3>,
    points: Vec<Vec2>,
    /// The vertex made on edge `(i, j)`, `i < j`, by line `l`.
    made: HashMap<(u32, u32, usize), u32>,
    triangles: Vec<[u32; 3]>,
    eps: f64,
}

impl Cutter {
    /// The convex polygon `poly` split by line `l` into its parts on the negative and the positive
    /// side (vertices on the line in both; a part without a vertex strictly on its side is empty).
    fn split(
        &mut self,
        poly: &[u32],
        l: usize,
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

    /// The vertex where line `l` crosses edge `(i, j)`, made once for both faces of the edge.
    fn vertex_on(
        &mut self,
        i: u32,
        j: u32,
        l: usize,
        cells: &Cells,
        project: &impl Fn(&Vec3) -> Vec2,
    ) -> u32 {
        let (i, j) = (i.min(j), i.max(j));
        if let Some(&v) = self.made.get(&(i, j, l)) {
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
        self.made.insert((i, j, l), v);
        v
    }

    /// Emits the part `poly` of one strip (or beyond the rows), split by the strip's diagonal.
    fn diagonal_cut(&mut self, poly: Vec<u32>, cells: &Cells, project: &impl Fn(&Vec3) -> Vec2) {
        if poly.len() < 3 {
            return;
        }
        let y = poly.iter().map(|&i| self.points[i as usize].y).sum::<f64>() / poly.len() as f64;
        let k = cells.rows.partition_point(|&r| r <= y);
        if k == 0 || k == cells.rows.len() {
            self.fan(&poly);
            return;
        }
        let (left, right) = self.split(&poly, cells.rows.len() + k - 1, cells, project);
        self.fan(&left);
        self.fan(&right);
    }

    /// Fans the convex polygon `poly` (at least three vertices, or none) into triangles.
    fn fan(&mut self, poly: &[u32]) {
        for k in 1..poly.len().saturating_sub(1) {
            self.triangles.push([poly[0], poly[k], poly[k + 1]]);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use ffdkit_geom::primitives::{Primitive, is_watertight, signed_volume};

    #[test]
    fn every_piece_lies_in_one_cell_and_the_surface_is_kept() {
        let sphere = Primitive::Sphere.mesh(12).unwrap();
        let project = |p: &Vec3| Vec2::new(p.x, p.y);
        let rows: Vec<f64> = (0..9).map(|k| -0.8 + 0.2 * k as f64).collect();
        let diagonals = rows
            .windows(2)
            .map(|w| (Vec2::new(-1.5, w[0]), Vec2::new(1.5, w[1])))
            .collect();
        let cells = Cells { rows, diagonals };
        let cut = cut_along_cells(&sphere, project, &cells);
        assert!(cut.triangles.len() > 2 * sphere.triangles.len());
        assert!(is_watertight(&cut), "both faces of an edge split it alike");
        assert!((signed_volume(&cut) - signed_volume(&sphere)).abs() < 1e-12);
        let n = cells.rows.len();
        for t in 0..cut.triangles.len() {
            let c = cut.corners(t).map(|p| project(&p));
            // No row line and no diagonal of its strip passes through the triangle.
            let mid = (c[0] + c[1] + c[2]) / 3.0;
            for l in 0..n {
                let s = c.map(|p| cells.side(l, p));
                assert!(s.iter().all(|&v| v >= -1e-12) || s.iter().all(|&v| v <= 1e-12));
            }
            let k = cells.rows.partition_point(|&r| r <= mid.y);
            if k > 0 && k < n {
                let s = c.map(|p| cells.side(n + k - 1, p));
                assert!(s.iter().all(|&v| v >= -1e-12) || s.iter().all(|&v| v <= 1e-12));
            }
        }
    }
}
