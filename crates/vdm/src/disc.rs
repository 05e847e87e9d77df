//! A triangulated region embedded fold-free in the unit disc, for composite maps between two
//! regions through the disc (as in Weber & Zorin's bijective composite mappings, or libigl's
//! `bijective_composite_harmonic_mapping`).
//!
//! The region's boundary vertex `k` goes to `(cos 2πs_k, sin 2πs_k)` for increasing arc fractions
//! `s_k`: a strictly convex polygon, so the Tutte embedding of the interior is injective
//! [Tutte 1963; Floater 2003], and rounding is caught by checking every triangle's orientation
//! (and repaired by the foldover-free untangling, [`crate::untangle`]). Two regions embedded with
//! the same angles share the disc polygon, so `g⁻¹ ∘ f` maps one onto the other, boundary vertex
//! `k` onto boundary vertex `k`, and is injective when both embeddings are.
//!
//! Points of the disc are located by a uniform grid of the embedded triangles' bounding boxes: no
//! crate locates points in a triangulation that is not (constrained) Delaunay, as an embedding is
//! not.

use std::f64::consts::TAU;

use ffdkit_geom::Vec2;

use crate::region::{Region, barycentric};
use crate::untangle::OUTER_STEPS;

/// The region's vertices in the disc and a grid locating points among its triangles.
pub struct DiscEmbedding {
    /// Disc position of every vertex of the region.
    pub disc: Vec<Vec2>,
    /// `min_t` of the disc triangle's area over the region triangle's (positive: fold-free).
    pub min_det: f64,
    /// Cells per side of the grid over `[−1, 1]²`.
    cells: usize,
    /// Triangles overlapping each cell, row by row.
    buckets: Vec<Vec<u32>>,
    triangles: Vec<[u32; 3]>,
}

impl DiscEmbedding {
    /// Embeds `region` with its boundary vertex `k` at angle `2π fractions[k]` (increasing in
    /// `[0, 1)`, one per polygon vertex).
    pub fn new(region: &Region, fractions: &[f64]) -> Self {
        let mut disc = vec![Vec2::zeros(); region.points.len()];
        for (&i, s) in region.boundary.iter().zip(fractions) {
            disc[i] = Vec2::new((TAU * s).cos(), (TAU * s).sin());
        }
        let (_, min_det) = region.embed(&mut disc, &region.on_boundary(), OUTER_STEPS);
        let cells = ((region.triangles.len() as f64).sqrt().ceil() as usize).clamp(1, 1024);
        let cell =
            |x: f64| (((x + 1.0) * 0.5 * cells as f64).floor().max(0.0) as usize).min(cells - 1);
        let mut buckets = vec![Vec::new(); cells * cells];
        for (t, tri) in region.triangles.iter().enumerate() {
            let p = tri.map(|i| disc[i as usize]);
            let (x0, x1) = (
                p.iter().map(|q| q.x).fold(f64::INFINITY, f64::min),
                p.iter().map(|q| q.x).fold(f64::NEG_INFINITY, f64::max),
            );
            let (y0, y1) = (
                p.iter().map(|q| q.y).fold(f64::INFINITY, f64::min),
                p.iter().map(|q| q.y).fold(f64::NEG_INFINITY, f64::max),
            );
            for j in cell(y0)..=cell(y1) {
                for i in cell(x0)..=cell(x1) {
                    buckets[j * cells + i].push(t as u32);
                }
            }
        }
        DiscEmbedding {
            disc,
            min_det,
            cells,
            buckets,
            triangles: region.triangles.clone(),
        }
    }

    /// Whether every disc triangle is positively oriented.
    pub fn fold_free(&self) -> bool {
        self.min_det > 0.0
    }

    /// The triangle of the disc containing `d` and `d`'s barycentric coordinates in it (the
    /// triangle with the largest smallest coordinate among those near `d`, so a point a rounding
    /// error outside the disc polygon still finds its triangle).
    pub fn locate(&self, d: Vec2) -> (usize, [f64; 3]) {
        let cell = |x: f64| {
            (((x + 1.0) * 0.5 * self.cells as f64).floor().max(0.0) as usize).min(self.cells - 1)
        };
        let best = |ts: &mut dyn Iterator<Item = u32>| {
            ts.map(|t| {
                let l = barycentric(self.triangles[t as usize].map(|i| self.disc[i as usize]), d);
                (t as usize, l)
            })
            .max_by(|a, b| min3(a.1).total_cmp(&min3(b.1)))
        };
        let found = best(
            &mut self.buckets[cell(d.y) * self.cells + cell(d.x)]
                .iter()
                .copied(),
        );
        match found {
            Some(f) if min3(f.1) >= -1e-9 => f,
            _ => best(&mut (0..self.triangles.len() as u32)).expect("the region has triangles"),
        }
    }

    /// The point of the region at disc position `d` (barycentric in the located triangle).
    pub fn unembed(&self, region: &Region, d: Vec2) -> Vec2 {
        let (t, l) = self.locate(d);
        let [a, b, c] = self.triangles[t].map(|i| region.points[i as usize]);
        l[0] * a + l[1] * b + l[2] * c
    }

    /// The disc position of `p` in triangle `t` of the region with barycentric coordinates `l`.
    pub fn embed(&self, t: usize, l: [f64; 3]) -> Vec2 {
        let [a, b, c] = self.triangles[t].map(|i| self.disc[i as usize]);
        l[0] * a + l[1] * b + l[2] * c
    }
}

fn min3(l: [f64; 3]) -> f64 {
    l[0].min(l[1]).min(l[2])
}

#[cfg(test)]
mod tests {
    use super::*;
    use ffdkit_geom::polygon::point_in_polygon;

    #[test]
    fn a_square_through_the_disc_onto_a_star_is_injective_and_boundary_exact() {
        // Square → star with thin arms (where a direct Tutte map into the star folds): corner k of
        // the common parametrisation lands on star vertex k, every disc triangle is positive, and
        // the images of interior points lie inside the star.
        let n = 40;
        let fractions: Vec<f64> = (0..n).map(|k| k as f64 / n as f64).collect();
        let square: Vec<Vec2> = fractions
            .iter()
            .map(|&s| {
                let t = 4.0 * s;
                match t as usize {
                    0 => Vec2::new(t, 0.0),
                    1 => Vec2::new(1.0, t - 1.0),
                    2 => Vec2::new(3.0 - t, 1.0),
                    _ => Vec2::new(0.0, 4.0 - t),
                }
            })
            .collect();
        let star: Vec<Vec2> = fractions
            .iter()
            .enumerate()
            .map(|(k, &s)| {
                let r = if k % 2 == 0 { 1.0 } else { 0.15 };
                Vec2::new(r * (TAU * s).cos(), r * (TAU * s).sin())
            })
            .collect();
        let (a, b) = (Region::new(&square).unwrap(), Region::new(&star).unwrap());
        let (ea, eb) = (
            DiscEmbedding::new(&a, &fractions),
            DiscEmbedding::new(&b, &fractions),
        );
        assert!(
            ea.fold_free() && eb.fold_free(),
            "{} {}",
            ea.min_det,
            eb.min_det
        );
        let map = |p: Vec2| {
            let (t, q) = a.locate(p);
            eb.unembed(&b, ea.embed(t, a.barycentric(t, q)))
        };
        for (p, q) in square.iter().zip(&star) {
            assert!(
                (map(*p) - q).norm() < 1e-9,
                "{p:?} ↦ {:?}, not {q:?}",
                map(*p)
            );
        }
        for i in 1..20 {
            for j in 1..20 {
                let p = Vec2::new(i as f64 / 20.0, j as f64 / 20.0);
                assert!(point_in_polygon(&map(p), &star), "{p:?} ↦ {:?}", map(p));
            }
        }
    }
}
