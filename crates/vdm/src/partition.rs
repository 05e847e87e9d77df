//! The target's region cut into one piece per part of the base, so that each part is mapped onto
//! its own piece and no corridor joins them ([`crate::cdt_map`]).
//!
//! The base's parts are first joined by corridors into one outline C1 ([`crate::bridge`]) and C1
//! is matched to the target's outline C2: boundary parameter `s` on C1 goes to `t = φ(s)` on C2.
//! A corridor runs from `p_a` on the polygon it was spliced into, through the loop it joins, back
//! to `p_b` beside `p_a`; its mouth `p_a p_b` separates the loop's side from the rest. Mapped as
//! one region, the corridor's image was a strip across the target between the images of its two
//! ends, where their 10⁻⁵ width was stretched about 10⁴ times: a crack in the output, and faces
//! carried off the map by the cut's snapping there. Here the target is cut instead along a chord
//! from `C2(φ(p_a))` to `C2(φ(p_b))`: the loop's piece is the arc of C2 between them (less the
//! pieces of the loops spliced into it) closed by the chord, and the rest keeps the chord in the
//! arc's place. The chord is straight where that lies inside the piece being cut, else a path
//! through its triangulation, from edge midpoint to edge midpoint. The corridors are cut
//! outermost first, each inside the piece that holds both its ends, so the chords do not cross
//! and the pieces tile the target.

use std::cmp::Reverse;
use std::collections::{BinaryHeap, HashMap};

use ffdkit_geom::Vec2;
use ffdkit_geom::polygon::{boundary_distance, point_in_polygon, segment_distance};

use crate::bridge::Bridged;
use crate::region::Region;
use crate::untangle::cross;

/// Least distance between the parts (normalised units, a hundredth of a pixel at 1024²) for
/// them to be mapped apart: each point of the base is then given to the part nearest it.
pub const PART_GAP: f64 = 1e-5;
/// Parts mapped apart at most; more are joined by corridors.
pub const MAX_PARTS: usize = 64;
/// Least distance (normalised units) between a chord and the outline's vertices, away from the
/// chord's ends.
const CHORD_CLEARANCE: f64 = 1e-6;
/// How far each piece keeps from the chord it was cut along (normalised units): the rims of two
/// parts are carried onto the same chord, and where they are at one depth there they would touch
/// (airplane → nut: 15 → 17 self-intersecting faces, two rims meeting on a chord). The vertices
/// are carried to within 4·10⁻⁸ of their piece (airplane onto the nut, teapot, jeep), so each
/// piece keeps `10⁻⁷` from the chord: a gap `2·10⁻⁷` wide in the output, below the Hausdorff
/// distance's crack width (`exact`), and `2·10⁻⁷` of area per unit of chord.
const CHORD_GAP: f64 = 1e-7;
/// Longest move of a chord's corner or end, in gaps ([`Loop::inset_chord`]).
const MITER_LIMIT: f64 = 10.0;
/// Points of a piece closer than this (normalised units) are merged.
const MERGE: f64 = 1e-12;

/// The pieces of the target's outline `b2`, one per part of the base's outline `b1` (its parts
/// spliced by [`crate::bridge::Join::Parts`]), given the boundary correspondence `st`: parameter
/// pairs `(s, t)` along `b1` and `b2`, `s` increasing in `[0, 1)` and `t = φ(s)` increasing over
/// less than one turn, every corridor corner of `b1` among the `s`. Each piece is returned with
/// its part (index into the base's shapes), counter-clockwise, its edges along `b2`'s corridors
/// flagged as such. `None` when there is no splice, the parts are too many or closer than
/// [`PART_GAP`], a corner is missing from `st`, or a chord cannot be drawn.
pub fn partition(b1: &Bridged, b2: &Bridged, st: &[(f64, f64)]) -> Option<Vec<(usize, Bridged)>> {
    let m = st.len();
    if b1.splices.is_empty()
        || b1.splices.len() >= MAX_PARTS
        || b1.splices.iter().any(|s| s.gap < PART_GAP)
        || m < 3
    {
        return None;
    }
    let p1: Vec<Vec2> = st.iter().map(|&(s, _)| b1.at(s)).collect();
    let index_of = |q: Vec2| {
        let (k, d) = p1
            .iter()
            .enumerate()
            .map(|(k, p)| (k, (p - q).norm()))
            .min_by(|a, b| a.1.total_cmp(&b.1))?;
        (d < 1e-9).then_some(k)
    };
    // The mouth of every corridor: the indices of `p_a` and `p_b`.
    let mouths: Vec<(usize, usize)> = b1
        .splices
        .iter()
        .map(|s| Some((index_of(s.corners[0])?, index_of(s.corners[3])?)))
        .collect::<Option<_>>()?;
    let mut ends: Vec<usize> = mouths.iter().flat_map(|&(a, b)| [a, b]).collect();
    ends.sort_unstable();
    ends.dedup();
    if ends.len() != 2 * mouths.len() {
        return None;
    }
    // The target's outline, its points at the mouths' ends marked with their indices.
    let mut outline = Loop::default();
    for (w, &i) in ends.iter().enumerate() {
        let j = ends[(w + 1) % ends.len()];
        let (t0, t1) = (st[i].1, st[j].1 + if j <= i { 1.0 } else { 0.0 });
        let (points, flags) = b2.arc(t0, t1);
        let n = points.len() - 1;
        outline.marks.push(Some(i));
        outline.marks.extend(std::iter::repeat_n(None, n - 1));
        outline.points.extend_from_slice(&points[..n]);
        outline.flags.extend(flags);
    }
    // Cut along each corridor's chord, the outermost first (a corridor's stretch holds those of
    // the loops spliced into its loop).
    let mut order: Vec<usize> = (0..mouths.len()).collect();
    order.sort_by_key(|&k| Reverse((mouths[k].1 + m - mouths[k].0) % m));
    let mut pieces = vec![(b1.root, outline)];
    for k in order {
        let (a, b) = mouths[k];
        let (p, (ia, ib)) = pieces.iter().enumerate().find_map(|(p, (_, l))| {
            let at = |i| l.marks.iter().position(|&x| x == Some(i));
            Some((p, (at(a)?, at(b)?)))
        })?;
        let (child, rest) = pieces[p].1.split(ia, ib)?;
        pieces[p].1 = rest;
        pieces.push((b1.splices[k].part, child));
    }
    pieces
        .into_iter()
        .map(|(part, l)| {
            let (points, flags) = merged(l.points, l.flags);
            (points.len() >= 3).then(|| (part, Bridged::from_loop(points, flags)))
        })
        .collect()
}

/// A closed polygon, counter-clockwise, with a flag for each edge (from point `k` to `k + 1`)
/// and, for some points, the index in the correspondence they stand at.
#[derive(Default)]
struct Loop {
    points: Vec<Vec2>,
    flags: Vec<bool>,
    marks: Vec<Option<usize>>,
}

impl Loop {
    /// The loop cut along a path inside it from point `ia` to point `ib`: the part from `ia`
    /// forward to `ib`, and the rest (from `ib` forward to `ia`), each closed by the path.
    /// `None` when no path is found.
    fn split(&self, ia: usize, ib: usize) -> Option<(Loop, Loop)> {
        let path = path_inside(&self.points, ia, ib)?;
        let n = self.points.len();
        let stretch = |from: usize, to: usize, chord: &mut dyn Iterator<Item = Vec2>| {
            let mut l = Loop::default();
            let mut k = from;
            loop {
                l.points.push(self.points[k]);
                l.marks.push(self.marks[k]);
                if k == to {
                    break;
                }
                l.flags.push(self.flags[k]);
                k = (k + 1) % n;
            }
            let arc_end = l.points.len() - 1;
            // The chord's edges, back to the start.
            for q in chord {
                l.points.push(q);
                l.marks.push(None);
                l.flags.push(false);
            }
            l.flags.push(false);
            l.inset_chord(arc_end);
            l
        };
        let child = stretch(ia, ib, &mut path.iter().rev().copied());
        let rest = stretch(ib, ia, &mut path.iter().copied());
        Some((child, rest))
    }
}

impl Loop {
    /// Moves the chord that closes this loop (from point `arc_end` through the points after it
    /// back to point 0) [`CHORD_GAP`] into the loop: its interior points along their normal, its
    /// ends along the arc, as far as takes them that far from the chord's line (at most
    /// [`MITER_LIMIT`] gaps, and a third of the arc's end edges).
    fn inset_chord(&mut self, arc_end: usize) {
        let n = self.points.len();
        let p = self.points.clone();
        // The end `from` moved toward `to` along the arc, the chord leaving it toward `chord`.
        let along = |from: Vec2, to: Vec2, chord: Vec2| {
            let (e, c) = (to - from, chord - from);
            if e.norm() == 0.0 || c.norm() == 0.0 {
                // A repeated point (merged later): no direction to move along.
                return from;
            }
            let sin = (e.perp(&c) / (e.norm() * c.norm())).abs();
            let reach = (1.0 / sin).min(MITER_LIMIT) * CHORD_GAP;
            from + e * (reach / e.norm()).min(1.0 / 3.0)
        };
        self.points[0] = along(p[0], p[1], p[n - 1]);
        self.points[arc_end] = along(p[arc_end], p[arc_end - 1], p[(arc_end + 1) % n]);
        // The loop is counter-clockwise: its inside is left of the chord's direction. Each
        // interior point goes where its two edges' lines, moved, meet (the miter, at most
        // [`MITER_LIMIT`] times the gap away).
        let left = |a: Vec2, b: Vec2| {
            let d = (b - a).try_normalize(0.0).unwrap_or_else(Vec2::zeros);
            Vec2::new(-d.y, d.x)
        };
        for k in arc_end + 1..n {
            let (n1, n2) = (left(p[k - 1], p[k]), left(p[k], p[(k + 1) % n]));
            let m = (n1 + n2).try_normalize(0.0).unwrap_or(n1);
            let reach = (1.0 / m.dot(&n1).max(1.0 / MITER_LIMIT)).min(MITER_LIMIT);
            self.points[k] = p[k] + CHORD_GAP * reach * m;
        }
    }
}

/// The points strictly between the ends of a path inside the closed polygon `poly` from its
/// vertex `ia` to its vertex `ib`, clear of its outline: none for the straight chord where it is
/// inside ([`chord_inside`]); else through the region's triangulation (unrefined, so that the path
/// does not move with the rounding of the input: [`Region::coarse`]), from the midpoint of each
/// edge it crosses to the next (each step inside one triangle) along the shortest chain of
/// triangles (Dijkstra between centroids), shortened where a straight step is inside.
fn path_inside(poly: &[Vec2], ia: usize, ib: usize) -> Option<Vec<Vec2>> {
    let (x, y) = (poly[ia], poly[ib]);
    if chord_inside(x, y, poly) {
        return Some(Vec::new());
    }
    let region = Region::coarse(poly)?;
    let (vx, vy) = (region.boundary[ia] as u32, region.boundary[ib] as u32);
    let tris = &region.triangles;
    let centroid = |t: usize| {
        tris[t]
            .iter()
            .map(|&i| region.points[i as usize])
            .sum::<Vec2>()
            / 3.0
    };
    let mut by_edge: HashMap<(u32, u32), Vec<usize>> = HashMap::new();
    for (t, tri) in tris.iter().enumerate() {
        for k in 0..3 {
            let (u, v) = (tri[k], tri[(k + 1) % 3]);
            by_edge.entry((u.min(v), u.max(v))).or_default().push(t);
        }
    }
    let mut dist = vec![f64::INFINITY; tris.len()];
    let mut from: Vec<Option<(usize, (u32, u32))>> = vec![None; tris.len()];
    let mut heap = BinaryHeap::new();
    for (t, tri) in tris.iter().enumerate() {
        if tri.contains(&vx) {
            dist[t] = (centroid(t) - x).norm();
            heap.push(Reverse((dist[t].to_bits(), t)));
        }
    }
    let mut end = None;
    while let Some(Reverse((d, t))) = heap.pop() {
        if f64::from_bits(d) > dist[t] {
            continue;
        }
        if tris[t].contains(&vy) {
            end = Some(t);
            break;
        }
        for k in 0..3 {
            let (u, v) = (tris[t][k], tris[t][(k + 1) % 3]);
            let e = (u.min(v), u.max(v));
            for &s in &by_edge[&e] {
                let ds = dist[t] + (centroid(s) - centroid(t)).norm();
                if ds < dist[s] {
                    dist[s] = ds;
                    from[s] = Some((t, e));
                    heap.push(Reverse((ds.to_bits(), s)));
                }
            }
        }
    }
    let mut t = end?;
    let mut chain = vec![y];
    while let Some((s, (u, v))) = from[t] {
        chain.push(0.5 * (region.points[u as usize] + region.points[v as usize]));
        t = s;
    }
    chain.push(x);
    chain.reverse();
    if chain.len() == 2 {
        // Both ends on one triangle (an edge of the outline between them): through its centroid.
        chain.insert(1, centroid(t));
    }
    // Shortened: from each point straight to a far later one it reaches inside, found by
    // doubling the step while the step stays inside, then halving between the last step inside
    // and the first outside (each candidate tested, so every step kept is inside; the chords
    // tested per point grow as the logarithm of the chain's length, each costing the outline's
    // length, where trying every later point cost its square).
    let mut path = Vec::new();
    let mut i = 0;
    let last = chain.len() - 1;
    let sees = |i: usize, j: usize| chord_inside(chain[i], chain[j], poly);
    while i < last {
        let (mut good, mut step) = (i + 1, 2);
        while i + step <= last && sees(i, i + step) {
            good = i + step;
            step *= 2;
        }
        let mut bad = (i + step).min(last + 1);
        while bad - good > 1 {
            let mid = good + (bad - good) / 2;
            if sees(i, mid) {
                good = mid;
            } else {
                bad = mid;
            }
        }
        if good < last {
            path.push(chain[good]);
        }
        i = good;
    }
    Some(path)
}

/// The closed polygon with consecutive points closer than [`MERGE`] merged (edge `k` from point
/// `k` to `k + 1` keeps its flag).
fn merged(points: Vec<Vec2>, flags: Vec<bool>) -> (Vec<Vec2>, Vec<bool>) {
    let mut p: Vec<Vec2> = Vec::with_capacity(points.len());
    let mut f: Vec<bool> = Vec::with_capacity(points.len());
    for (q, g) in points.into_iter().zip(flags) {
        match p.last() {
            Some(last) if (q - last).norm() < MERGE => *f.last_mut().expect("aligned") = g,
            _ => {
                p.push(q);
                f.push(g);
            }
        }
    }
    if p.len() > 1 && (p[p.len() - 1] - p[0]).norm() < MERGE {
        p.pop();
        f.pop();
    }
    (p, f)
}

/// Whether the open segment `x y` (both on the outline `polygon`) lies inside it: it crosses no
/// edge, passes no vertex closer than [`CHORD_CLEARANCE`] (away from its ends), and its middle is
/// inside.
fn chord_inside(x: Vec2, y: Vec2, polygon: &[Vec2]) -> bool {
    let len = (y - x).norm();
    if len < 4.0 * CHORD_CLEARANCE {
        return false;
    }
    let mid = 0.5 * (x + y);
    if !point_in_polygon(&mid, polygon) || boundary_distance(mid, polygon) < CHORD_CLEARANCE {
        return false;
    }
    let n = polygon.len();
    let eps = CHORD_CLEARANCE * len;
    let near_end = |q: Vec2| (q - x).norm() < CHORD_CLEARANCE || (q - y).norm() < CHORD_CLEARANCE;
    (0..n).all(|k| {
        let (u, v) = (polygon[k], polygon[(k + 1) % n]);
        if !near_end(u) && segment_distance(u, x, y) < CHORD_CLEARANCE {
            return false;
        }
        // A proper crossing: each segment's ends strictly on both sides of the other's line.
        let e = (v - u).norm().max(f64::MIN_POSITIVE);
        let (cx, cy) = (cross(u, v, x) / e, cross(u, v, y) / e);
        let (cu, cv) = (cross(x, y, u) / len, cross(x, y, v) / len);
        !(cx * cy < 0.0
            && cx.abs() > eps
            && cy.abs() > eps
            && cu * cv < 0.0
            && cu.abs() > eps
            && cv.abs() > eps)
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::bridge::{Join, bridge};
    use crate::cdt_map::correspondence;
    use crate::matching::{MatchOptions, Normalisation};
    use ffdkit_geom::polygon::signed_area;

    fn rect(x0: f64, y0: f64, x1: f64, y1: f64) -> Vec<[f64; 2]> {
        vec![[x0, y0], [x1, y0], [x1, y1], [x0, y1]]
    }

    /// A U, `[0, 3]²` less the notch `[1, 2] × [1, 3]`.
    fn u_shape() -> Vec<Vec2> {
        [
            (0.0, 0.0),
            (3.0, 0.0),
            (3.0, 3.0),
            (2.0, 3.0),
            (2.0, 1.0),
            (1.0, 1.0),
            (1.0, 3.0),
            (0.0, 3.0),
        ]
        .map(|(x, y)| Vec2::new(x, y))
        .to_vec()
    }

    /// The base's parts spliced and the U's outline, both in their own coordinates.
    fn onto_u(base: &crate::exact::Shapes) -> (Bridged, Bridged) {
        let target = vec![vec![u_shape().iter().map(|p| [p.x, p.y]).collect()]];
        let id = Normalisation {
            lo: Vec2::zeros(),
            size: Vec2::new(1.0, 1.0),
        };
        (
            bridge(base, &id, |l| l.to_vec(), Join::Parts).unwrap(),
            bridge(&target, &id, |l| l.to_vec(), Join::All).unwrap(),
        )
    }

    #[test]
    fn the_pieces_of_four_parts_tile_a_u() {
        // Four squares, one spliced into another (nested corridors), onto a U: one simple piece
        // per part, and every point of the U (away from the pieces' outlines) in exactly one; the
        // pieces apart by the gaps along the chords alone.
        let base = vec![
            vec![rect(0.0, 0.0, 1.0, 1.0)],
            vec![rect(1.3, 0.2, 1.6, 0.5)],
            vec![rect(0.2, 1.3, 0.5, 1.6)],
            vec![rect(1.9, 0.2, 2.1, 0.4)],
        ];
        let (b1, b2) = onto_u(&base);
        assert_eq!(b1.splices.len(), 3);
        let st = correspondence(&b1, &b2, &MatchOptions::default());
        let pieces = partition(&b1, &b2, &st).unwrap();
        let mut parts: Vec<usize> = pieces.iter().map(|p| p.0).collect();
        parts.sort_unstable();
        assert_eq!(parts, vec![0, 1, 2, 3]);
        let mut total = 0.0;
        for (_, piece) in &pieces {
            let area = signed_area(&piece.polygon);
            assert!(area > 0.0, "{area}");
            assert!(Region::new(&piece.polygon).is_some());
            total += area;
        }
        // The U less the gaps along the three chords (CHORD_GAP each side, chords under 4 long).
        assert!(
            total < 7.0 && 7.0 - total < 3.0 * 8.0 * CHORD_GAP,
            "{total}"
        );
        let u = u_shape();
        for i in 0..60 {
            for j in 0..60 {
                let p = Vec2::new(0.025 + 0.05 * i as f64, 0.025 + 0.05 * j as f64);
                if !point_in_polygon(&p, &u)
                    || pieces
                        .iter()
                        .any(|(_, q)| boundary_distance(p, &q.polygon) < 1e-6)
                {
                    continue;
                }
                let holding = pieces
                    .iter()
                    .filter(|(_, q)| point_in_polygon(&p, &q.polygon))
                    .count();
                assert_eq!(holding, 1, "{p:?}");
            }
        }
    }

    #[test]
    fn a_chord_end_on_a_repeated_point_stays_finite() {
        // The unit square closed by the chord from (1, 1) back to (0, 0), its first point
        // repeated: the end has no edge to move along, and stays put (it was NaN).
        let points = [(0.0, 0.0), (0.0, 0.0), (1.0, 0.0), (1.0, 1.0), (0.5, 0.5)]
            .map(|(x, y)| Vec2::new(x, y))
            .to_vec();
        let mut l = Loop {
            flags: vec![false; points.len()],
            marks: vec![None; points.len()],
            points,
        };
        l.inset_chord(3);
        assert!(l.points.iter().all(|p| p.x.is_finite() && p.y.is_finite()));
        assert_eq!(l.points[0], Vec2::zeros());
        // The chord's middle point moved into the loop (left of the chord's direction).
        let m = l.points[4];
        assert!(
            m.x > m.y && (m.x - m.y - 2f64.sqrt() * CHORD_GAP).abs() < 1e-15,
            "{m}"
        );
    }

    #[test]
    fn sixteen_parts_tile_a_u() {
        // A 4 × 4 grid of squares, spliced in chains, onto the U: sixteen simple pieces whose
        // areas add up to the U's but for the gaps along the fifteen chords.
        let base: Vec<Vec<Vec<[f64; 2]>>> = (0..16)
            .map(|k| {
                let (x, y) = ((k % 4) as f64, (k / 4) as f64);
                vec![rect(x, y, x + 0.7, y + 0.7 + 0.01 * k as f64)]
            })
            .collect();
        let (b1, b2) = onto_u(&base);
        let st = correspondence(&b1, &b2, &MatchOptions::default());
        let pieces = partition(&b1, &b2, &st).unwrap();
        assert_eq!(pieces.len(), 16);
        let mut total = 0.0;
        for (_, piece) in &pieces {
            assert!(Region::new(&piece.polygon).is_some());
            total += signed_area(&piece.polygon);
        }
        assert!(
            total < 7.0 && 7.0 - total < 15.0 * 8.0 * CHORD_GAP,
            "{total}"
        );
    }

    #[test]
    fn a_path_between_the_arms_of_a_u_goes_round_the_notch() {
        // From the top of one arm to the top of the other: the straight chord crosses the
        // notch, the path goes through the base and stays inside, clear of the outline.
        let mut u = u_shape();
        u.insert(3, Vec2::new(2.5, 3.0));
        u.insert(8, Vec2::new(0.5, 3.0));
        let (ia, ib) = (3, 8);
        let path = path_inside(&u, ia, ib).unwrap();
        assert!(!path.is_empty());
        let chain: Vec<Vec2> = std::iter::once(u[ia])
            .chain(path.iter().copied())
            .chain(std::iter::once(u[ib]))
            .collect();
        for w in chain.windows(2) {
            for k in 1..100 {
                let p = w[0] + (w[1] - w[0]) * (k as f64 / 100.0);
                assert!(point_in_polygon(&p, &u), "{p:?}");
            }
        }
        for p in &path {
            assert!(boundary_distance(*p, &u) > CHORD_CLEARANCE, "{p:?}");
        }
    }

    #[test]
    fn a_chord_across_a_notch_is_refused_and_one_through_the_middle_is_kept() {
        // A U: the chord across its gap lies outside, one across its base inside.
        let u = u_shape();
        assert!(!chord_inside(Vec2::new(1.0, 2.0), Vec2::new(2.0, 2.0), &u));
        assert!(chord_inside(Vec2::new(0.0, 0.5), Vec2::new(3.0, 0.5), &u));
        // From one arm to the other through the base: it crosses the notch's edges.
        assert!(!chord_inside(Vec2::new(0.0, 2.0), Vec2::new(3.0, 0.5), &u));
        // Touching the notch's corner.
        assert!(!chord_inside(Vec2::new(0.0, 1.0), Vec2::new(3.0, 1.0), &u));
    }
}
