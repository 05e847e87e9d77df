//! Boundaries of a binary grid as ordered closed polylines, and arc-length resampling.
//!
//! Marching squares on the lattice of pixel centres (a [`Mask`] padded with one empty pixel all
//! round), iso-level ½: contour points are the midpoints between a set and an unset pixel centre,
//! in the mask's pixel coordinates (pixel `(i, j)` has centre `(i + ½, j + ½)`, `y` up). Every
//! segment is directed with the set pixels on its left, so outer boundaries come out
//! counter-clockwise and holes clockwise. Diagonal neighbours are connected (8-connectivity of the
//! set pixels), so a saddle cell joins its two set corners.

use std::collections::HashMap;

use crate::Vec2;
use crate::polygon::signed_area;
use crate::raster::Mask;

/// One closed boundary of a mask.
#[derive(Debug, Clone, PartialEq)]
pub struct Contour {
    /// The polyline's points in order; the last connects back to the first (not repeated).
    pub points: Vec<Vec2>,
    /// Signed shoelace area: positive for an outer boundary (CCW), negative for a hole (CW).
    pub area: f64,
}

impl Contour {
    /// Whether this is a hole (clockwise) rather than an outer boundary.
    pub fn is_hole(&self) -> bool {
        self.area < 0.0
    }
}

/// All boundaries of `mask`: outer boundaries CCW, holes CW, in scan order of their first cell
/// (bottom row first), so the result is deterministic.
///
/// The area enclosed by the contours (outer minus holes) equals the pixel count up to the
/// corner cut-offs of marching squares (¼ pixel per convex corner, at most).
pub fn trace_contours(mask: &Mask) -> Vec<Contour> {
    // Lattice of pixel centres with one pixel of padding: cell (ci, cj), ci in 0..=w, has corners
    // at centres (ci-1, cj-1), (ci, cj-1), (ci, cj), (ci-1, cj) (counter-clockwise from bottom-left).
    let (w, h) = (mask.width as isize, mask.height as isize);
    // Edge ids: the lattice edge between centre (i, j) and its right (H) or upper (V) neighbour.
    let stride = (w + 2) as u64;
    let h_edge = |i: isize, j: isize| (((j + 1) as u64) * stride + (i + 1) as u64) << 1;
    let v_edge = |i: isize, j: isize| h_edge(i, j) | 1;
    let mut next: HashMap<u64, u64> = HashMap::new();
    let mut starts: Vec<u64> = Vec::new();
    for cj in 0..=h {
        for ci in 0..=w {
            let (i, j) = (ci - 1, cj - 1);
            let corners = [
                mask.get(i, j),
                mask.get(i + 1, j),
                mask.get(i + 1, j + 1),
                mask.get(i, j + 1),
            ];
            let case = corners.iter().filter(|&&c| c).count();
            if case == 0 || case == 4 {
                continue;
            }
            // Cell edges counter-clockwise: bottom, right, top, left.
            let edges = [
                h_edge(i, j),
                v_edge(i + 1, j),
                h_edge(i, j + 1),
                v_edge(i, j),
            ];
            // Walking the cell counter-clockwise, an edge from a set to an unset corner is where a
            // boundary enters (set on the left); from unset to set is where it leaves. Each entry
            // k connects to the first exit after it, which joins the set corners of a saddle.
            for k in 0..4 {
                if corners[k] && !corners[(k + 1) % 4] {
                    let exit = (1..4)
                        .map(|d| (k + d) % 4)
                        .find(|&e| !corners[e] && corners[(e + 1) % 4])
                        .expect("a cell with an entry has an exit");
                    next.insert(edges[k], edges[exit]);
                    starts.push(edges[k]);
                }
            }
        }
    }
    let point = |id: u64| {
        let cell = id >> 1;
        let (i, j) = ((cell % stride) as f64 - 1.0, (cell / stride) as f64 - 1.0);
        if id & 1 == 0 {
            Vec2::new(i + 1.0, j + 0.5)
        } else {
            Vec2::new(i + 0.5, j + 1.0)
        }
    };
    let mut contours = Vec::new();
    for start in starts {
        let Some(mut cur) = next.remove(&start) else {
            continue;
        };
        let mut points = vec![point(start)];
        while cur != start {
            points.push(point(cur));
            cur = next
                .remove(&cur)
                .expect("marching-squares segments form closed loops");
        }
        let area = signed_area(&points);
        contours.push(Contour { points, area });
    }
    contours
}

/// Total length of the closed polyline `points`.
pub fn closed_length(points: &[Vec2]) -> f64 {
    let n = points.len();
    (0..n)
        .map(|k| (points[(k + 1) % n] - points[k]).norm())
        .sum()
}

/// `n` points equally spaced by arc length along the closed polyline `points`, the first at
/// `points[0]`. Returns an empty vector when `points` is empty or has zero length.
pub fn resample_closed(points: &[Vec2], n: usize) -> Vec<Vec2> {
    let total = closed_length(points);
    if points.is_empty() || total <= 0.0 || n == 0 {
        return Vec::new();
    }
    let m = points.len();
    let mut out = Vec::with_capacity(n);
    let (mut seg, mut seg_start) = (0usize, 0.0f64);
    for k in 0..n {
        let s = total * k as f64 / n as f64;
        loop {
            let len = (points[(seg + 1) % m] - points[seg]).norm();
            if s <= seg_start + len || seg + 1 == m {
                let t = if len > 0.0 {
                    ((s - seg_start) / len).clamp(0.0, 1.0)
                } else {
                    0.0
                };
                out.push(points[seg] + t * (points[(seg + 1) % m] - points[seg]));
                break;
            }
            seg_start += len;
            seg += 1;
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

    fn mask_from(rows: &[&str]) -> Mask {
        // rows[0] is the top row of the picture.
        let h = rows.len();
        let w = rows[0].len();
        let mut m = Mask::new(w, h);
        for (r, row) in rows.iter().enumerate() {
            for (i, c) in row.chars().enumerate() {
                m.data[(h - 1 - r) * w + i] = c == '#';
            }
        }
        m
    }

    #[test]
    fn single_pixel_is_a_ccw_diamond() {
        let c = trace_contours(&mask_from(&["#"]));
        assert_eq!(c.len(), 1);
        assert_eq!(c[0].points.len(), 4);
        assert_relative_eq!(c[0].area, 0.5);
        for p in &c[0].points {
            assert_relative_eq!((p - Vec2::new(0.5, 0.5)).abs().sum(), 0.5);
        }
    }

    #[test]
    fn rectangle_area_and_orientation() {
        let m = mask_from(&["......", ".####.", ".####.", ".####.", "......"]);
        let c = trace_contours(&m);
        assert_eq!(c.len(), 1);
        // 4 × 3 pixels; marching squares cuts ¼·½ = ⅛ pixel at each of the 4 corners.
        assert_relative_eq!(c[0].area, 12.0 - 4.0 * 0.125);
        assert!(!c[0].is_hole());
    }

    #[test]
    fn ring_reports_its_hole_clockwise() {
        let m = mask_from(&["#####", "#...#", "#...#", "#...#", "#####"]);
        let c = trace_contours(&m);
        assert_eq!(c.len(), 2);
        let outer = c.iter().find(|c| !c.is_hole()).unwrap();
        let hole = c.iter().find(|c| c.is_hole()).unwrap();
        assert!(outer.area > 0.0 && hole.area < 0.0);
        // Enclosed area (outer + signed hole) ≈ 16 set pixels, up to corner cuts.
        assert!(
            (outer.area + hole.area - 16.0).abs() <= 1.0,
            "{}",
            outer.area + hole.area
        );
        // Every hole point lies inside the outer boundary's box.
        assert!(
            hole.points
                .iter()
                .all(|p| p.x > 0.5 && p.x < 4.5 && p.y > 0.5 && p.y < 4.5)
        );
    }

    #[test]
    fn diagonal_pixels_are_one_component() {
        let c = trace_contours(&mask_from(&["#.", ".#"]));
        assert_eq!(c.len(), 1, "8-connected pixels share one boundary");
        let c = trace_contours(&mask_from(&["#..", "...", "..#"]));
        assert_eq!(c.len(), 2);
    }

    #[test]
    fn consecutive_points_are_lattice_neighbours() {
        let m = mask_from(&["..##..", ".####.", "######", ".##.#.", "..#..."]);
        for c in trace_contours(&m) {
            let n = c.points.len();
            for k in 0..n {
                let d = c.points[(k + 1) % n] - c.points[k];
                assert!(d.abs().sum() <= 1.0 + 1e-12 && d.norm() > 0.0, "step {d:?}");
            }
        }
    }

    #[test]
    fn resample_square_by_arc_length() {
        let sq = [
            Vec2::new(0.0, 0.0),
            Vec2::new(1.0, 0.0),
            Vec2::new(1.0, 1.0),
            Vec2::new(0.0, 1.0),
        ];
        let r = resample_closed(&sq, 8);
        let expect = [
            (0.0, 0.0),
            (0.5, 0.0),
            (1.0, 0.0),
            (1.0, 0.5),
            (1.0, 1.0),
            (0.5, 1.0),
            (0.0, 1.0),
            (0.0, 0.5),
        ];
        assert_eq!(r.len(), 8);
        for (p, e) in r.iter().zip(expect) {
            assert!((p - Vec2::new(e.0, e.1)).norm() < 1e-12, "{p:?} vs {e:?}");
        }
        assert_relative_eq!(closed_length(&sq), 4.0);
        assert!(resample_closed(&[], 4).is_empty());
    }
}
