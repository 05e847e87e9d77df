//! The holes of the base's silhouette closed continuously: a piecewise-linear map `G` of the base
//! region with its holes (the annulus of a teapot's handle) onto the same region with each hole
//! shrunk to a small disc, the identity on the outer outline. The map onto the target is then
//! `F ∘ G`, with `F` the map of the filled region ([`crate::cdt_map`]).
//!
//! Joining a hole to the outline by a corridor instead ([`crate::bridge`]) makes the map
//! discontinuous across the corridor: a face of the mesh that straddles it is torn across the
//! target, and its pieces become curtains that cross the rest of the output (the self-
//! intersections the teapot and the jeep added as bases until this round). `G` is continuous, so
//! `F ∘ G` is too; the price is the image of each hole, a small disc that the output's silhouette
//! from V1 keeps (sized by the caller: [`crate::cdt_map`] gives the holes' images together
//! [`DISC_AREA_SHARE`] of the target's area).
//!
//! **The map.** The region minus the holes is triangulated ([`Region::with_holes`]). Its outer
//! vertices are fixed where they are; the vertices of hole `h` are fixed on the circle of centre
//! `c_h` (the hole's deepest point, at depth `d_h`) and radius `ρ_h ≤ d_h / 2`, hole vertex `k` at
//! angle `θ_0 − 2π a_k` with `a_k` its arc fraction along the hole's (clockwise) rim; the interior
//! vertices go to the Tutte embedding, untangled where it folds ([`crate::untangle`]). Every image
//! triangle positively oriented and the boundary carried onto the outline and the circles'
//! polygons, the number of pre-images of a point is the winding number of the image boundary
//! about it (the degree of the map), 1 in the region minus the discs and 0 in them: `G` is then
//! injective, which is checked (`min_det > 0`), not assumed.

use std::f64::consts::TAU;

use ffdkit_geom::Vec2;
use ffdkit_geom::polygon::{boundary_distance, point_in_polygon};

use crate::cut::Cells;
use crate::region::Region;
use crate::untangle::OUTER_STEPS;

/// Share of the target's area the images of the base's closed holes take together (each hole's
/// disc at most half its own depth in radius): what they cost the IoU from V1 at most, to first
/// order.
pub const DISC_AREA_SHARE: f64 = 2e-4;

/// Grid points per side of each of the three grids that find a hole's deepest point.
const DEPTH_GRID: usize = 32;

/// Longest edge of a loop given to the triangulation (normalised units; about the refinement's
/// triangle size).
const MAX_EDGE: f64 = 1.0 / 48.0;

/// The map `G` and what it is made of.
pub struct HoleFill {
    /// The region minus the holes, triangulated (normalised C1 coordinates).
    region: Region,
    /// `G` at every vertex of `region`.
    image: Vec<Vec2>,
    /// `min_t det J_t` of the image triangles against the region's (positive: injective).
    pub min_det: f64,
    /// Centre and radius of every hole's disc.
    pub discs: Vec<(Vec2, f64)>,
}

impl HoleFill {
    /// The map of the region inside `outer` (counter-clockwise) minus `holes` (each clockwise,
    /// inside `outer`, disjoint) that closes each hole to a disc about its deepest point `c`, of
    /// radius `radius(c, d / 2)` (at most `d / 2`, with `d` the depth of `c` in the hole). `None`
    /// when the loops cannot be triangulated (they touch or cross), a hole has no depth, or the
    /// map is not shown injective.
    pub fn new(
        outer: &[Vec2],
        holes: &[Vec<Vec2>],
        radius: impl Fn(Vec2, f64) -> f64,
    ) -> Option<Self> {
        if holes.is_empty() {
            return None;
        }
        // The refinement keeps the loops' edges whole, so long edges would leave it no room.
        let outer = densify(outer);
        let holes: Vec<Vec<Vec2>> = holes.iter().map(|h| densify(h)).collect();
        let (region, rims) = Region::with_holes(&outer, &holes)?;
        let mut image = region.points.clone();
        let mut fixed = region.on_boundary();
        let mut discs = Vec::with_capacity(holes.len());
        for (hole, rim) in holes.iter().zip(&rims) {
            let (centre, depth) = deepest_point(hole)?;
            let radius = radius(centre, 0.5 * depth).min(0.5 * depth);
            if radius.is_nan() || radius <= 0.0 {
                return None;
            }
            let arc: Vec<f64> = std::iter::once(0.0)
                .chain(hole.iter().zip(hole.iter().skip(1)).scan(0.0, |s, (a, b)| {
                    *s += (b - a).norm();
                    Some(*s)
                }))
                .collect();
            let total = arc[arc.len() - 1] + (hole[0] - hole[hole.len() - 1]).norm();
            let d0 = hole[0] - centre;
            let theta0 = d0.y.atan2(d0.x);
            for (&i, a) in rim.iter().zip(&arc) {
                let theta = theta0 - TAU * a / total;
                image[i] = centre + radius * Vec2::new(theta.cos(), theta.sin());
                fixed[i] = true;
            }
            discs.push((centre, radius));
        }
        let (_, min_det) = region.embed(&mut image, &fixed, OUTER_STEPS);
        (min_det > 0.0).then_some(HoleFill {
            region,
            image,
            min_det,
            discs,
        })
    }

    /// The cells on which `G` is affine: the region's triangles.
    pub fn cells(&self) -> Cells<'_> {
        Cells {
            points: &self.region.points,
            triangles: &self.region.triangles,
        }
    }

    /// The region minus the holes, triangulated: `G`'s domain.
    pub fn region(&self) -> &Region {
        &self.region
    }

    /// Triangles of the region's triangulation.
    pub fn triangle_count(&self) -> usize {
        self.region.triangles.len()
    }

    /// `G(p)`; outside the region (within a hole, or beyond the outline), the image of the
    /// nearest point `q` of the nearest triangle plus `p − q`.
    pub fn map(&self, p: Vec2) -> Vec2 {
        let (t, q) = self.region.locate(p);
        let l = self.region.barycentric(t, q);
        let [a, b, c] = self.region.triangles[t].map(|i| self.image[i as usize]);
        l[0] * a + l[1] * b + l[2] * c + (p - q)
    }
}

/// The closed polygon `p` with every edge longer than [`MAX_EDGE`] divided evenly.
fn densify(p: &[Vec2]) -> Vec<Vec2> {
    let mut out = Vec::with_capacity(p.len());
    for (k, &a) in p.iter().enumerate() {
        let b = p[(k + 1) % p.len()];
        let n = ((b - a).norm() / MAX_EDGE).ceil().max(1.0) as usize;
        out.extend((0..n).map(|j| a + (b - a) * (j as f64 / n as f64)));
    }
    out
}

/// The point inside the clockwise polygon `hole` farthest from its rim, to within a
/// `DEPTH_GRID`⁻³ of its box, and that distance; `None` if no grid point is inside. Found on a
/// grid over the hole's box and then on finer grids about the best point so far, not among a
/// triangulation's points: the refinement of a triangulation moves with the rounding of the
/// input, and `c_h` with it (the map's discs 3·10⁻³ apart on a teapot in millimetres at a
/// georeferenced origin).
fn deepest_point(hole: &[Vec2]) -> Option<(Vec2, f64)> {
    let (lo, hi) = ffdkit_geom::cloud::bounds_of(hole)?;
    let depth = |p: Vec2| {
        if !point_in_polygon(&p, hole) {
            return f64::NEG_INFINITY;
        }
        boundary_distance(p, hole)
    };
    let n = DEPTH_GRID as f64;
    let (mut centre, mut half) = ((lo + hi) / 2.0, (hi - lo) / 2.0);
    let mut best = (centre, f64::NEG_INFINITY);
    for _ in 0..3 {
        for i in 0..=DEPTH_GRID {
            for j in 0..=DEPTH_GRID {
                let step = Vec2::new(2.0 * i as f64 / n - 1.0, 2.0 * j as f64 / n - 1.0);
                let p = centre + half.component_mul(&step);
                let d = depth(p);
                if d > best.1 {
                    best = (p, d);
                }
            }
        }
        centre = best.0;
        half *= 2.0 / n;
    }
    (best.1 > 0.0).then_some(best)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::untangle::cross;
    use ffdkit_geom::polygon::signed_area;
    use std::f64::consts::PI;

    fn square(x: f64, y: f64, s: f64, ccw: bool) -> Vec<Vec2> {
        let mut p = vec![
            Vec2::new(x, y),
            Vec2::new(x + s, y),
            Vec2::new(x + s, y + s),
            Vec2::new(x, y + s),
        ];
        if !ccw {
            p.reverse();
        }
        p
    }

    #[test]
    fn a_square_annulus_closes_onto_small_discs_injectively() {
        // A unit square with two holes, one elongated and finely divided along one side: G is
        // fold-free and the identity on the outline, each hole's rim lands on its disc's circle,
        // the image triangles' unsigned areas sum to the square minus the discs' polygons (as
        // they do only when no triangle folds over another), and interior points land inside
        // the square and outside every disc.
        let outer = square(0.0, 0.0, 1.0, true);
        let mut long: Vec<Vec2> = Vec::new();
        for k in 0..12 {
            long.push(Vec2::new(0.15 + 0.5 * k as f64 / 12.0, 0.1));
        }
        long.extend([Vec2::new(0.65, 0.3), Vec2::new(0.15, 0.3)]);
        long.reverse();
        let holes = vec![long, square(0.6, 0.6, 0.25, false)];
        let budget = (DISC_AREA_SHARE / (2.0 * PI)).sqrt();
        let g = HoleFill::new(&outer, &holes, |_, _| budget).expect("fold-free");
        assert!(g.min_det > 0.0);
        for p in &outer {
            assert!((g.map(*p) - p).norm() < 1e-12);
        }
        let mut disc_polygons = Vec::new();
        for (hole, &(c, r)) in holes.iter().zip(&g.discs) {
            assert!(r > 0.0 && r <= budget + 1e-15, "{r} vs {budget}");
            let images: Vec<Vec2> = densify(hole).iter().map(|p| g.map(*p)).collect();
            for q in &images {
                assert!(((q - c).norm() - r).abs() < 1e-12);
            }
            disc_polygons.push(images);
        }
        let expected = 1.0 + disc_polygons.iter().map(|d| signed_area(d)).sum::<f64>();
        let unsigned: f64 = g
            .region
            .triangles
            .iter()
            .map(|t| {
                let [a, b, c] = t.map(|i| g.image[i as usize]);
                0.5 * cross(a, b, c).abs()
            })
            .sum();
        assert!(
            (unsigned - expected).abs() < 1e-12,
            "{unsigned} vs {expected}"
        );
        let in_a_hole = |p: &Vec2| {
            holes
                .iter()
                .any(|h| point_in_polygon(p, &h.iter().rev().copied().collect::<Vec<_>>()))
        };
        for i in 0..40 {
            for j in 0..40 {
                let p = Vec2::new((i as f64 + 0.5) / 40.0, (j as f64 + 0.5) / 40.0);
                if in_a_hole(&p) {
                    continue;
                }
                let q = g.map(p);
                assert!(point_in_polygon(&q, &outer), "{p:?} -> {q:?}");
                assert!(
                    disc_polygons.iter().all(|d| !point_in_polygon(&q, d)),
                    "{p:?} -> {q:?} inside a disc"
                );
            }
        }
        // Holes that touch the outline are refused.
        assert!(HoleFill::new(&outer, &[square(0.0, 0.2, 0.3, false)], |_, _| budget).is_none());
    }
}
