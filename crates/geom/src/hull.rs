//! The convex hull of a 2D point set, and a point test against it with a margin.
//!
//! Andrew's monotone chain [Andrew 1979]: the points sorted by `(x, y)`, the lower and the
//! upper chain each kept turning left,
//!
//! ```text
//! pop the chain's last point while (h_{m−1} − h_{m−2}) × (p − h_{m−2}) ≤ 0
//! ```
//!
//! so the hull is counter-clockwise, without collinear points. Hand-written: a few lines, where
//! the crates that have it bring a whole geometry library.

use crate::Vec2;

/// Indices of the convex hull's vertices of `points`, counter-clockwise, starting at the
/// lowest `(x, y)`; collinear boundary points and duplicates are left out. One or two indices
/// when the points are all equal or all collinear, none for no points. Points must be finite.
///
/// ```
/// use ffdkit_geom::{Vec2, hull::convex_hull};
/// let pts = [Vec2::new(1.0, 1.0), Vec2::new(0.0, 0.0), Vec2::new(2.0, 0.0), Vec2::new(1.0, 0.2),
///            Vec2::new(0.0, 2.0), Vec2::new(2.0, 2.0), Vec2::new(1.0, 0.0)];
/// assert_eq!(convex_hull(&pts), vec![1, 2, 5, 4]);
/// ```
pub fn convex_hull(points: &[Vec2]) -> Vec<usize> {
    let mut order: Vec<usize> = (0..points.len()).collect();
    // Equal keys are equal points: an unstable sort gives the same hull.
    order.sort_unstable_by(|&a, &b| {
        let (p, q) = (&points[a], &points[b]);
        p.x.total_cmp(&q.x).then(p.y.total_cmp(&q.y))
    });
    order.dedup_by(|later, first| points[*later] == points[*first]);
    if order.len() < 3 {
        return order;
    }
    let cross =
        |o: usize, a: usize, b: usize| (points[a] - points[o]).perp(&(points[b] - points[o]));
    let mut hull: Vec<usize> = Vec::with_capacity(order.len() + 1);
    for pass in 0..2 {
        let base = hull.len();
        let mut push = |i: usize| {
            while hull.len() >= base + 2
                && cross(hull[hull.len() - 2], hull[hull.len() - 1], i) <= 0.0
            {
                hull.pop();
            }
            hull.push(i);
        };
        if pass == 0 {
            order.iter().for_each(|&i| push(i));
        } else {
            order.iter().rev().for_each(|&i| push(i));
        }
        // The chain's last point is the next chain's first.
        hull.pop();
    }
    if hull.len() < 3 {
        // All collinear: the two chains met at the ends only.
        hull.truncate(2);
    }
    hull
}

/// A convex hull's vertices, counter-clockwise ([`convex_hull`]).
#[derive(Debug, Clone, PartialEq)]
pub struct ConvexHull {
    vertices: Vec<Vec2>,
}

impl ConvexHull {
    /// The hull of `points` (finite).
    pub fn of(points: &[Vec2]) -> ConvexHull {
        ConvexHull {
            vertices: convex_hull(points).into_iter().map(|i| points[i]).collect(),
        }
    }

    /// The vertices, counter-clockwise.
    pub fn vertices(&self) -> &[Vec2] {
        &self.vertices
    }

    /// Whether `p` lies in the hull grown by `margin ≥ 0`: on the inner side of every edge's
    /// line moved outward by `margin` (a superset of the points within `margin` of the hull).
    /// A hull of one or two vertices (coincident or collinear points) is grown to the points
    /// within `margin` of its segment; an empty one contains nothing.
    ///
    /// ```
    /// use ffdkit_geom::{Vec2, hull::ConvexHull};
    /// let hull = ConvexHull::of(&[Vec2::new(0.0, 0.0), Vec2::new(1.0, 0.0), Vec2::new(0.0, 1.0)]);
    /// assert!(hull.contains_within(&Vec2::new(0.2, 0.2), 0.0));
    /// assert!(!hull.contains_within(&Vec2::new(0.2, -0.1), 0.05));
    /// assert!(hull.contains_within(&Vec2::new(0.2, -0.1), 0.2));
    /// ```
    pub fn contains_within(&self, p: &Vec2, margin: f64) -> bool {
        let v = &self.vertices;
        match v.len() {
            0 => false,
            1 | 2 => {
                let (a, b) = (v[0], v[v.len() - 1]);
                let d = b - a;
                let t = if d.norm_squared() > 0.0 {
                    ((p - a).dot(&d) / d.norm_squared()).clamp(0.0, 1.0)
                } else {
                    0.0
                };
                (p - (a + t * d)).norm() <= margin
            }
            n => (0..n).all(|i| {
                let (a, b) = (&v[i], &v[(i + 1) % n]);
                let edge = b - a;
                edge.perp(&(p - a)) >= -margin * edge.norm()
            }),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn collinear_and_coincident_points_give_the_segment_or_the_point() {
        let line: Vec<Vec2> = (0..5)
            .map(|i| Vec2::new(i as f64, 2.0 * i as f64))
            .collect();
        assert_eq!(convex_hull(&line), vec![0, 4]);
        let same = [Vec2::new(1.0, 1.0); 3];
        assert_eq!(convex_hull(&same), vec![0]);
        assert!(convex_hull(&[]).is_empty());
        let hull = ConvexHull::of(&line);
        // Beside the segment's middle by 0.5 (the segment has direction (1, 2)/√5).
        let beside = Vec2::new(2.0, 4.0) + 0.5 * Vec2::new(2.0, -1.0) / 5f64.sqrt();
        assert!(hull.contains_within(&beside, 0.51));
        assert!(!hull.contains_within(&beside, 0.49));
        // Past the end.
        assert!(!hull.contains_within(&Vec2::new(4.5, 9.0), 0.5));
    }

    #[test]
    fn the_margin_grows_the_hull_by_its_distance() {
        // The unit square with interior and edge points.
        let mut pts = vec![
            Vec2::new(0.0, 0.0),
            Vec2::new(1.0, 0.0),
            Vec2::new(1.0, 1.0),
            Vec2::new(0.0, 1.0),
        ];
        pts.extend((1..10).map(|i| Vec2::new(0.1 * i as f64, 0.0)));
        pts.extend((1..10).map(|i| Vec2::new(0.1 * i as f64, 0.37)));
        let hull = ConvexHull::of(&pts);
        assert_eq!(hull.vertices().len(), 4);
        for (p, inside) in [
            (Vec2::new(0.5, 0.5), true),
            (Vec2::new(1.0, 0.5), true),
            (Vec2::new(1.001, 0.5), false),
            (Vec2::new(0.5, -0.001), false),
        ] {
            assert_eq!(hull.contains_within(&p, 0.0), inside, "{p:?}");
            assert!(hull.contains_within(&p, 0.002), "{p:?}");
        }
    }
}
