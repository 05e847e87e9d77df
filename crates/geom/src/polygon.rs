//! Closed 2D polygons: winding number, signed area, point inclusion.
//!
//! A polygon is a slice of vertices `b_0 … b_{m-1}` closed implicitly by the edge
//! `b_{m-1} → b_0` (the first vertex is not repeated). It may be non-convex and may cross
//! itself; the winding number then counts how often the boundary turns around a point, as in
//! the overlap test of [RS-FFD, Sect. 4.1.1, Fig. 8]
//! ("Virtual Restoration of Ancient Wooden Ships Through Non-rigid 3D Shape Assembly
//! with Ruled-Surface FFD").

use crate::Vec2;

/// Twice the signed area of the triangle `(a, b, p)`: `> 0` if `p` lies left of the line
/// `a → b`, `< 0` right of it, `0` on it.
///
/// ```text
/// is_left(a, b, p) = (b − a) × (p − a) = (b.x − a.x)(p.y − a.y) − (p.x − a.x)(b.y − a.y)
/// ```
fn is_left(a: &Vec2, b: &Vec2, p: &Vec2) -> f64 {
    (b.x - a.x) * (p.y - a.y) - (p.x - a.x) * (b.y - a.y)
}

/// Winding number of the closed `polygon` around `p` [Sunday 2001; Sunday 2021, cited by RS-FFD Sect. 4.1.1].
///
/// Counts the signed crossings of the boundary with the horizontal ray from `p` to `+x`:
/// an upward edge (`b_i.y ≤ p.y < b_{i+1}.y`) with `p` strictly to its left adds 1, a downward
/// edge (`b_{i+1}.y ≤ p.y < b_i.y`) with `p` strictly to its right subtracts 1:
///
/// ```text
/// n_w(p) = Σ_i [upward_i ∧ is_left(b_i, b_{i+1}, p) > 0] − [downward_i ∧ is_left(b_i, b_{i+1}, p) < 0]
/// ```
///
/// `n_w` is `+1` inside a counter-clockwise simple polygon, `−1` inside a clockwise one, `0`
/// outside, and e.g. `2` in the centre of a pentagram. The half-open edge rule counts every
/// crossing once, also where the ray passes through a vertex; a point exactly on the boundary
/// gets the value of one of the two sides. Fewer than 3 vertices enclose nothing (`0`).
///
/// ```
/// use ffdkit_geom::{Vec2, polygon::winding_number};
/// let square = [Vec2::new(0.0, 0.0), Vec2::new(1.0, 0.0), Vec2::new(1.0, 1.0), Vec2::new(0.0, 1.0)];
/// assert_eq!(winding_number(&Vec2::new(0.5, 0.5), &square), 1);
/// let clockwise: Vec<Vec2> = square.iter().rev().copied().collect();
/// assert_eq!(winding_number(&Vec2::new(0.5, 0.5), &clockwise), -1);
/// assert_eq!(winding_number(&Vec2::new(1.5, 0.5), &square), 0);
/// ```
pub fn winding_number(p: &Vec2, polygon: &[Vec2]) -> i32 {
    if polygon.len() < 3 {
        return 0;
    }
    let mut wn = 0;
    for (i, a) in polygon.iter().enumerate() {
        let b = &polygon[(i + 1) % polygon.len()];
        if a.y <= p.y {
            if b.y > p.y && is_left(a, b, p) > 0.0 {
                wn += 1;
            }
        } else if b.y <= p.y && is_left(a, b, p) < 0.0 {
            wn -= 1;
        }
    }
    wn
}

/// Total winding number of several closed loops around `p`: `Σ_j n_w(p, loop_j)`.
///
/// For the loops of [`crate::alpha_shape::alpha_shape_boundaries`] (outer loops
/// counter-clockwise, holes clockwise) this is 1 inside the shape and 0 outside or in a hole.
///
/// ```
/// use ffdkit_geom::{Vec2, polygon::loops_winding_number};
/// let square = |h: f64| vec![Vec2::new(-h, -h), Vec2::new(h, -h), Vec2::new(h, h), Vec2::new(-h, h)];
/// let mut hole = square(1.0);
/// hole.reverse();
/// let loops = [square(2.0), hole];
/// assert_eq!(loops_winding_number(&Vec2::new(1.5, 0.0), &loops), 1);
/// assert_eq!(loops_winding_number(&Vec2::new(0.5, 0.0), &loops), 0);
/// ```
pub fn loops_winding_number(p: &Vec2, loops: &[Vec<Vec2>]) -> i32 {
    loops.iter().map(|l| winding_number(p, l)).sum()
}

/// Signed area of the closed `polygon` by the shoelace formula, `> 0` for counter-clockwise:
///
/// ```text
/// A = ½ Σ_i (b_i × b_{i+1}) = ½ Σ_i (x_i y_{i+1} − x_{i+1} y_i)
/// ```
///
/// For a self-crossing polygon this is `∫ n_w(p) dp`, each region weighted by its winding
/// number. Coordinates are taken relative to `b_0` so large offsets lose no precision.
///
/// ```
/// use ffdkit_geom::{Vec2, polygon::signed_area};
/// let tri = [Vec2::new(0.0, 0.0), Vec2::new(2.0, 0.0), Vec2::new(0.0, 1.0)];
/// assert_eq!(signed_area(&tri), 1.0);
/// ```
pub fn signed_area(polygon: &[Vec2]) -> f64 {
    let Some(origin) = polygon.first() else {
        return 0.0;
    };
    let twice: f64 = polygon
        .windows(2)
        .map(|w| is_left(origin, &w[0], &w[1]))
        .sum();
    0.5 * twice
}

/// Whether `p` is enclosed by `polygon`: [`winding_number`] `≠ 0` (the non-zero rule, so the
/// doubly covered centre of a pentagram is inside and a clockwise polygon contains its interior).
pub fn point_in_polygon(p: &Vec2, polygon: &[Vec2]) -> bool {
    winding_number(p, polygon) != 0
}

/// Distance from `p` to the segment `a b` (to `a` when the segment is a point).
pub fn segment_distance(p: Vec2, a: Vec2, b: Vec2) -> f64 {
    let e = b - a;
    let l = e.norm_squared();
    let s = if l > 0.0 {
        ((p - a).dot(&e) / l).clamp(0.0, 1.0)
    } else {
        0.0
    };
    (p - a - s * e).norm()
}

/// Distance from `p` to the boundary of the closed `polygon` (`+∞` without vertices).
pub fn boundary_distance(p: Vec2, polygon: &[Vec2]) -> f64 {
    (0..polygon.len())
        .map(|k| segment_distance(p, polygon[k], polygon[(k + 1) % polygon.len()]))
        .fold(f64::INFINITY, f64::min)
}

#[cfg(test)]
mod tests {
    use std::f64::consts::PI;

    use super::*;

    /// The pentagram {5/2}: vertices of a regular pentagon visited every second one, CCW.
    fn pentagram() -> Vec<Vec2> {
        (0..5)
            .map(|k| {
                let t = PI / 2.0 + k as f64 * 4.0 * PI / 5.0;
                Vec2::new(t.cos(), t.sin())
            })
            .collect()
    }

    #[test]
    fn pentagram_centre_is_wound_twice() {
        // By hand: the star's boundary turns twice around its centre (the vertex sequence
        // advances 144° per step, 5 × 144° = 720°), once around each tip, never around points
        // beyond the circumcircle.
        let star = pentagram();
        assert_eq!(winding_number(&Vec2::zeros(), &star), 2);
        // A tip: on the axis through vertex 0 at (0, 1), above the inner pentagon's edge
        // (which crosses the axis at y = ρ sin 54° ≈ 0.31, ρ its circumradius ≈ 0.38).
        assert_eq!(winding_number(&Vec2::new(0.0, 0.8), &star), 1);
        assert_eq!(winding_number(&Vec2::new(0.0, 1.2), &star), 0);
        assert_eq!(winding_number(&Vec2::new(0.0, -0.9), &star), 0);
        let reversed: Vec<Vec2> = star.iter().rev().copied().collect();
        assert_eq!(winding_number(&Vec2::zeros(), &reversed), -2);
        assert!(point_in_polygon(&Vec2::zeros(), &star));
    }

    #[test]
    fn pentagram_area_weights_regions_by_winding_number() {
        // Inner pentagon (winding 2) has circumradius ρ = sin 18° / sin 126°; the five tips
        // (winding 1) fill the rest of the star. The star's area is the outer-pentagon-like
        // region = pentagon(ρ) + 5 tips; signed area = 2·pentagon(ρ) + 5 tips.
        let rho = (PI / 10.0).sin() / (7.0 * PI / 10.0).sin();
        let pentagon_area = |r: f64| 2.5 * r * r * (2.0 * PI / 5.0).sin();
        // One tip: triangle with apex (0, 1) and base an inner-pentagon edge.
        let inner: Vec<Vec2> = (0..5)
            .map(|k| {
                let t = -PI / 2.0 + k as f64 * 2.0 * PI / 5.0;
                Vec2::new(rho * t.cos(), rho * t.sin())
            })
            .collect();
        // The inner vertex opposite the apex (0, −ρ) is index 0; the base under vertex (0, 1) is
        // the edge between inner vertices 2 and 3.
        let tip = [inner[2], inner[3], Vec2::new(0.0, 1.0)];
        let tip_area = signed_area(&tip).abs();
        let expected = 2.0 * pentagon_area(rho) + 5.0 * tip_area;
        approx::assert_relative_eq!(signed_area(&pentagram()), expected, max_relative = 1e-12);
    }

    #[test]
    fn signed_area_sign_follows_orientation_and_ignores_offsets() {
        let sq = [
            Vec2::new(1e7, 1e7),
            Vec2::new(1e7 + 2.0, 1e7),
            Vec2::new(1e7 + 2.0, 1e7 + 3.0),
            Vec2::new(1e7, 1e7 + 3.0),
        ];
        assert_eq!(signed_area(&sq), 6.0);
        let rev: Vec<Vec2> = sq.iter().rev().copied().collect();
        assert_eq!(signed_area(&rev), -6.0);
        assert_eq!(signed_area(&sq[..2]), 0.0);
        assert_eq!(winding_number(&Vec2::zeros(), &sq[..2]), 0);
    }

    #[test]
    fn ray_through_vertices_counts_once() {
        // A diamond whose left and right vertices lie on the query's horizontal line.
        let diamond = [
            Vec2::new(0.0, -1.0),
            Vec2::new(1.0, 0.0),
            Vec2::new(0.0, 1.0),
            Vec2::new(-1.0, 0.0),
        ];
        assert_eq!(winding_number(&Vec2::new(0.0, 0.0), &diamond), 1);
        assert_eq!(winding_number(&Vec2::new(-2.0, 0.0), &diamond), 0);
        assert_eq!(winding_number(&Vec2::new(2.0, 0.0), &diamond), 0);
        // A horizontal edge at the query's height.
        let notch = [
            Vec2::new(0.0, 0.0),
            Vec2::new(4.0, 0.0),
            Vec2::new(4.0, 2.0),
            Vec2::new(3.0, 2.0),
            Vec2::new(3.0, 1.0),
            Vec2::new(1.0, 1.0),
            Vec2::new(1.0, 2.0),
            Vec2::new(0.0, 2.0),
        ];
        assert_eq!(winding_number(&Vec2::new(0.5, 1.0), &notch), 1);
        assert_eq!(winding_number(&Vec2::new(2.0, 1.5), &notch), 0);
        assert_eq!(winding_number(&Vec2::new(-1.0, 1.0), &notch), 0);
    }

    #[test]
    fn distances_to_a_segment_and_to_a_polygon_boundary() {
        let (a, b) = (Vec2::new(0.0, 0.0), Vec2::new(2.0, 0.0));
        // Beside the segment, beyond either end, and on a segment that is a point.
        assert!((segment_distance(Vec2::new(1.0, 3.0), a, b) - 3.0).abs() < 1e-15);
        assert!((segment_distance(Vec2::new(5.0, 4.0), a, b) - 5.0).abs() < 1e-15);
        assert!((segment_distance(Vec2::new(-3.0, -4.0), a, b) - 5.0).abs() < 1e-15);
        assert!((segment_distance(Vec2::new(3.0, 4.0), a, a) - 5.0).abs() < 1e-15);
        // Inside a unit square, nearer its left side; outside, nearer its corner.
        let square = [
            Vec2::new(0.0, 0.0),
            Vec2::new(1.0, 0.0),
            Vec2::new(1.0, 1.0),
            Vec2::new(0.0, 1.0),
        ];
        assert!((boundary_distance(Vec2::new(0.2, 0.6), &square) - 0.2).abs() < 1e-15);
        assert!((boundary_distance(Vec2::new(4.0, 5.0), &square) - 5.0).abs() < 1e-15);
        assert_eq!(boundary_distance(Vec2::zeros(), &[]), f64::INFINITY);
    }
}
