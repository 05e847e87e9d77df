//! One simple polygon from a silhouette of several parts and holes: every loop (or every part's
//! outer contour, the holes kept apart, [`Join`]) is spliced into the outline of the largest part
//! by a corridor of width `w` between two nearest vertices.
//!
//! Loops are oriented with the region on their left (outer contours counter-clockwise, holes
//! clockwise) and joined in Prim's order: each time the loop nearest to the polygon built so far,
//! by the nearest pair of vertices `(p, q)`. At `p` the polygon runs `… p⁻, p_a, q_b, …, q_a, p_b,
//! p⁺ …`, with `p_a`, `p_b` on `p`'s edges and `q_a`, `q_b` on `q`'s, each at `w` from the corner
//! it replaces: a corridor through the exterior joins a part, one through the region cuts a hole
//! open. That the result is simple is left to the triangulation to check (it refuses crossing
//! edges).

use ffdkit_geom::Vec2;
use ffdkit_geom::polygon::signed_area;

use crate::exact::Shapes;
use crate::matching::{Normalisation, at_parameter};

/// Corridor width, normalised units (a hundredth of a pixel at 1024²).
const CORRIDOR_WIDTH: f64 = 1e-5;
/// Mean width (normalised units; the outline simplification's tolerance) below which a hole is
/// taken as a pinhole of the silhouette's union, not a hole, and filled: its area at most this
/// times half its perimeter. An open mesh leaves such slivers where its faces do not quite meet
/// (the brutalchess knight seen from +z: two triangles of area `10⁻¹⁶` and `7·10⁻¹⁵` at its
/// rim), and a corridor to each made the disc's embedding of the region degenerate there.
pub const PINHOLE_WIDTH: f64 = 1e-7;
/// Weight of a corridor side's length in the outline's parametrisation.
pub const CORRIDOR_WEIGHT: f64 = 1e-3;

/// Which loops [`bridge`] splices into the polygon.
#[derive(Clone, Copy, PartialEq, Eq, Debug)]
pub enum Join {
    /// Only the largest part's outer contour (its holes filled, the other parts left out).
    Largest,
    /// Every part's outer contour; the holes are returned apart ([`Bridged::holes_apart`]).
    Parts,
    /// Every loop, parts and holes.
    All,
}

/// A silhouette as one polygon.
pub struct Bridged {
    /// The polygon, counter-clockwise, normalised coordinates.
    pub polygon: Vec<Vec2>,
    /// Whether edge `k` (from vertex `k` to `k + 1`) is a side of a corridor.
    pub corridor: Vec<bool>,
    /// Parameter length before each vertex (and the total, last).
    cum: Vec<f64>,
    /// Parts of the silhouette.
    pub parts: usize,
    /// Holes of the silhouette (its pinholes, [`PINHOLE_WIDTH`], not counted).
    pub holes: usize,
    /// With [`Join::Parts`], the holes, each clockwise and simplified (empty otherwise).
    pub holes_apart: Vec<Vec<Vec2>>,
    /// The part (index into the shapes) whose outer contour the others were spliced into.
    pub root: usize,
    /// Every loop spliced in, in the order they were.
    pub splices: Vec<Splice>,
}

/// One loop spliced into the polygon by a corridor.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Splice {
    /// The part (index into the shapes) the loop belongs to.
    pub part: usize,
    /// The corridor's corners in the polygon's order: `p_a`, `q_b` (its first side), `q_a`,
    /// `p_b` (its second side, back). The polygon runs from `p_a` through the loop to `p_b`.
    pub corners: [Vec2; 4],
    /// Distance between the loop and the polygon it was spliced into.
    pub gap: f64,
}

/// Whether the loop `l` is thinner on average than [`PINHOLE_WIDTH`].
fn is_pinhole(l: &[Vec2]) -> bool {
    let perimeter: f64 = (0..l.len())
        .map(|k| (l[(k + 1) % l.len()] - l[k]).norm())
        .sum();
    signed_area(l).abs() <= 0.5 * PINHOLE_WIDTH * perimeter
}

/// The loops of `shapes` normalised by `norm`, each simplified by `simplify`, bridged into one
/// polygon: those `join` names (holes thinner than [`PINHOLE_WIDTH`] left out). `None` if there
/// is no part.
pub fn bridge(
    shapes: &Shapes,
    norm: &Normalisation,
    simplify: impl Fn(&[Vec2]) -> Vec<Vec2>,
    join: Join,
) -> Option<Bridged> {
    let parts = shapes.len();
    let mut holes = 0;
    let mut loops: Vec<(usize, Vec<Vec2>)> = Vec::new();
    let mut holes_apart: Vec<Vec<Vec2>> = Vec::new();
    for (part, shape) in shapes.iter().enumerate() {
        for (k, c) in shape.iter().enumerate() {
            let mut l: Vec<Vec2> = c
                .iter()
                .map(|p| norm.apply(Vec2::new(p[0], p[1])))
                .collect();
            if (signed_area(&l) < 0.0) == (k == 0) {
                l.reverse();
            }
            let l = simplify(&l);
            if l.len() < 3 || (k > 0 && is_pinhole(&l)) {
                continue;
            }
            holes += usize::from(k > 0);
            if k > 0 && join == Join::Parts {
                holes_apart.push(l);
            } else {
                loops.push((part, l));
            }
        }
    }
    let largest = (0..loops.len())
        .max_by(|&a, &b| signed_area(&loops[a].1).total_cmp(&signed_area(&loops[b].1)))?;
    let (root, mut polygon) = loops.swap_remove(largest);
    let mut corridor = vec![false; polygon.len()];
    let mut splices = Vec::new();
    if join == Join::Largest {
        loops.clear();
    }
    while !loops.is_empty() {
        // Nearest loop and pair of points, each made a vertex.
        let (l, (i, ti, j, tj, d2)) = loops
            .iter()
            .enumerate()
            .map(|(l, lp)| (l, nearest_pair(&polygon, &lp.1)))
            .min_by(|a, b| a.1.4.total_cmp(&b.1.4))
            .expect("a loop is left");
        let (part, mut q) = loops.swap_remove(l);
        let i = split_at(&mut polygon, Some(&mut corridor), i, ti);
        let j = split_at(&mut q, None, j, tj);
        let n = polygon.len();
        let toward = |a: Vec2, b: Vec2| {
            let e = b - a;
            a + e * (CORRIDOR_WIDTH / e.norm()).min(0.25)
        };
        let p = polygon[i];
        let (pa, pb) = (
            toward(p, polygon[(i + n - 1) % n]),
            toward(p, polygon[(i + 1) % n]),
        );
        let m = q.len();
        let qv = q[j];
        let (qa, qb) = (toward(qv, q[(j + m - 1) % m]), toward(qv, q[(j + 1) % m]));
        let mut next = Vec::with_capacity(n + m + 3);
        let mut flags = Vec::with_capacity(n + m + 3);
        // polygon[i+1 .. i+n-1] (skipping p), then p_a, q_b, q[j+1 .. j+m-1], q_a, p_b.
        for k in 1..n {
            next.push(polygon[(i + k) % n]);
            flags.push(corridor[(i + k) % n]);
        }
        // The edge polygon[i-1] → p_a keeps the flag of polygon[i-1] → p (already pushed).
        next.push(pa);
        flags.push(true);
        next.push(qb);
        flags.push(false);
        for k in 1..m {
            next.push(q[(j + k) % m]);
            flags.push(false);
        }
        next.push(qa);
        flags.push(true);
        next.push(pb);
        // The edge p_b → polygon[i+1] keeps the flag of p → polygon[i+1].
        flags.push(corridor[i]);
        splices.push(Splice {
            part,
            corners: [pa, qb, qa, pb],
            gap: d2.sqrt(),
        });
        polygon = next;
        corridor = flags;
    }
    Some(Bridged {
        parts,
        holes,
        holes_apart,
        root,
        splices,
        ..Bridged::from_loop(polygon, corridor)
    })
}

impl Bridged {
    /// The simple polygon `polygon` (counter-clockwise) as one part with no holes, edge `k` a
    /// corridor side where `corridor[k]`.
    pub fn from_loop(polygon: Vec<Vec2>, corridor: Vec<bool>) -> Self {
        let n = polygon.len();
        let mut cum = vec![0.0; n + 1];
        for k in 0..n {
            let w = if corridor[k] { CORRIDOR_WEIGHT } else { 1.0 };
            cum[k + 1] = cum[k] + w * (polygon[(k + 1) % n] - polygon[k]).norm();
        }
        Bridged {
            polygon,
            corridor,
            cum,
            parts: 1,
            holes: 0,
            holes_apart: Vec::new(),
            root: 0,
            splices: Vec::new(),
        }
    }

    /// The outline from parameter `t0` to `t1 ≥ t0` (not wrapped; at most once round): its
    /// points at both ends and its vertices between, and whether each of the edges between them
    /// is a corridor side.
    pub fn arc(&self, t0: f64, t1: f64) -> (Vec<Vec2>, Vec<bool>) {
        let f = self.vertex_fractions();
        let start = t0.floor() as i64;
        let mut inner: Vec<f64> = (start..start + 3)
            .flat_map(|w| f.iter().map(move |&x| x + w as f64))
            .filter(|&x| x > t0 && x < t1)
            .collect();
        inner.sort_by(f64::total_cmp);
        let ts: Vec<f64> = std::iter::once(t0)
            .chain(inner)
            .chain(std::iter::once(t1))
            .collect();
        let points = ts.iter().map(|&t| self.at(t)).collect();
        let flags = ts
            .windows(2)
            .map(|w| {
                let mid = (0.5 * (w[0] + w[1])).rem_euclid(1.0);
                let k = f.partition_point(|&x| x <= mid).max(1) - 1;
                self.corridor[k]
            })
            .collect();
        (points, flags)
    }

    /// Whether any loop was spliced in.
    pub fn has_corridors(&self) -> bool {
        self.corridor.iter().any(|&c| c)
    }

    /// The parameter of every vertex: the fraction of the outline's length before it, corridor
    /// sides counted at [`CORRIDOR_WEIGHT`] of theirs (so that little of the other outline is
    /// spent on them).
    pub fn vertex_fractions(&self) -> Vec<f64> {
        let total = self.cum[self.polygon.len()];
        self.cum[..self.polygon.len()]
            .iter()
            .map(|c| c / total)
            .collect()
    }

    /// The point at parameter `s` (wrapped modulo 1).
    pub fn at(&self, s: f64) -> Vec2 {
        at_parameter(&self.polygon, &self.cum, s)
    }
}

/// The nearest points of the closed polygons `a` and `b`, as `(i, s, j, t, d²)`: the point
/// `a_i + s (a_{i+1} − a_i)` and the point `b_j + t (b_{j+1} − b_j)`, `d` apart (one of them a
/// vertex: the nearest points of two disjoint polygons are a vertex and a point of an edge).
fn nearest_pair(a: &[Vec2], b: &[Vec2]) -> (usize, f64, usize, f64, f64) {
    let foot = |p: Vec2, poly: &[Vec2]| {
        (0..poly.len())
            .map(|k| {
                let (u, v) = (poly[k], poly[(k + 1) % poly.len()]);
                let e = v - u;
                let t = ((p - u).dot(&e) / e.norm_squared()).clamp(0.0, 1.0);
                (k, t, (u + t * e - p).norm_squared())
            })
            .min_by(|x, y| x.2.total_cmp(&y.2))
            .expect("a polygon has edges")
    };
    let from_a = (0..a.len())
        .map(|i| {
            let (j, t, d) = foot(a[i], b);
            (i, 0.0, j, t, d)
        })
        .min_by(|x, y| x.4.total_cmp(&y.4));
    let from_b = (0..b.len())
        .map(|j| {
            let (i, s, d) = foot(b[j], a);
            (i, s, j, 0.0, d)
        })
        .min_by(|x, y| x.4.total_cmp(&y.4));
    [from_a, from_b]
        .into_iter()
        .flatten()
        .min_by(|x, y| x.4.total_cmp(&y.4))
        .expect("polygons have vertices")
}

/// Makes the point at `t` along edge `k` of the closed polygon `p` a vertex (unless it is one
/// already, to within 10⁻⁹ of the edge) and returns its index; a split edge's corridor flag goes
/// to both halves.
fn split_at(p: &mut Vec<Vec2>, flags: Option<&mut Vec<bool>>, k: usize, t: f64) -> usize {
    let n = p.len();
    if t < 1e-9 {
        return k;
    }
    if t > 1.0 - 1e-9 {
        return (k + 1) % n;
    }
    let q = p[k] + t * (p[(k + 1) % n] - p[k]);
    p.insert(k + 1, q);
    if let Some(f) = flags {
        f.insert(k + 1, f[k]);
    }
    k + 1
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::region::Region;

    fn square(x: f64, y: f64, s: f64) -> Vec<[f64; 2]> {
        vec![[x, y], [x + s, y], [x + s, y + s], [x, y + s]]
    }

    #[test]
    fn parts_and_holes_become_one_simple_polygon_of_the_same_area() {
        // Three squares, the largest with a square hole: one polygon whose area is theirs minus
        // the hole's (the corridors add or remove ~ width × length), that triangulates, with two
        // corridor sides per loop joined.
        let mut hole = square(0.3, 0.3, 0.2);
        hole.reverse();
        let shapes: Shapes = vec![
            vec![square(0.0, 0.0, 1.0), hole],
            vec![square(1.5, 0.2, 0.4)],
            vec![square(0.1, 1.3, 0.3)],
        ];
        let norm = Normalisation {
            lo: Vec2::zeros(),
            size: Vec2::new(1.0, 1.0),
        };
        let b = bridge(&shapes, &norm, |l| l.to_vec(), Join::All).unwrap();
        assert_eq!((b.parts, b.holes), (3, 1));
        let expected = 1.0 - 0.04 + 0.16 + 0.09;
        let area = signed_area(&b.polygon);
        assert!((area - expected).abs() < 1e-4, "{area} vs {expected}");
        assert_eq!(b.corridor.iter().filter(|&&c| c).count(), 6);
        assert!(Region::new(&b.polygon).is_some());
        // The parameter spends little on the corridors: fractions increase, and the corridor
        // sides take less than 1 % of the outline.
        let f = b.vertex_fractions();
        assert!(f.windows(2).all(|w| w[1] > w[0]));
        let corridor_share: f64 = (0..f.len())
            .filter(|&k| b.corridor[k])
            .map(|k| f.get(k + 1).copied().unwrap_or(1.0) - f[k])
            .sum();
        assert!(corridor_share < 0.01, "{corridor_share}");
        // Only the largest part's outer contour when asked.
        let one = bridge(&shapes, &norm, |l| l.to_vec(), Join::Largest).unwrap();
        assert!((signed_area(&one.polygon) - 1.0).abs() < 1e-12 && !one.has_corridors());
        assert!(one.holes_apart.is_empty());
        // The parts alone: the hole comes apart, clockwise, and the polygon has the parts' area.
        let parts = bridge(&shapes, &norm, |l| l.to_vec(), Join::Parts).unwrap();
        assert_eq!(parts.holes_apart.len(), 1);
        assert!((signed_area(&parts.holes_apart[0]) + 0.04).abs() < 1e-12);
        let area = signed_area(&parts.polygon);
        assert!((area - (expected + 0.04)).abs() < 1e-4, "{area}");
        assert_eq!(parts.corridor.iter().filter(|&&c| c).count(), 4);
    }

    #[test]
    fn pinholes_of_the_union_are_filled_and_holes_kept() {
        // A square with the knight's kind of pinhole (a triangle of area 5·10⁻¹⁵ at the rim)
        // and a hole 10⁻⁶ wide: the pinhole gets no corridor and is not handed on apart; the
        // hole, thin as it is, is kept.
        let pinhole = vec![[0.4, 1e-4], [0.4 + 1e-7, 1e-4 + 1e-7], [0.4 + 1e-7, 1e-4]];
        let mut slot = vec![[0.2, 0.5], [0.8, 0.5], [0.8, 0.5 + 1e-6], [0.2, 0.5 + 1e-6]];
        slot.reverse();
        let norm = Normalisation {
            lo: Vec2::zeros(),
            size: Vec2::new(1.0, 1.0),
        };
        let shapes: Shapes = vec![vec![square(0.0, 0.0, 1.0), pinhole.clone()]];
        let b = bridge(&shapes, &norm, |l| l.to_vec(), Join::All).unwrap();
        assert!(!b.has_corridors() && b.polygon.len() == 4);
        // Nor is it counted as a hole (the map's warning of holes left out counts them).
        assert_eq!((b.parts, b.holes), (1, 0));
        let apart = bridge(&shapes, &norm, |l| l.to_vec(), Join::Parts).unwrap();
        assert!(apart.holes_apart.is_empty());
        let shapes: Shapes = vec![vec![square(0.0, 0.0, 1.0), pinhole, slot]];
        let apart = bridge(&shapes, &norm, |l| l.to_vec(), Join::Parts).unwrap();
        assert_eq!(apart.holes_apart.len(), 1);
        assert!((signed_area(&apart.holes_apart[0]) + 6e-7).abs() < 1e-15);
    }
}
