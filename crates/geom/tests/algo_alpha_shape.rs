//! Alpha-shape boundary loops: closed forms (grids, bowtie), the monotone-chain convex hull as
//! the oracle of `α = ∞` (and the other way round), and the winding number of the loops and
//! `AlphaShape::contains` against a direct point-in-kept-triangle oracle.

use std::f64::consts::PI;

use ffdkit_geom::alpha_shape::{AlphaShape, alpha_shape_boundaries, alpha_shape_polygons};
use ffdkit_geom::hull::convex_hull;
use ffdkit_geom::polygon::{loops_winding_number, signed_area};
use ffdkit_geom::{GeomError, Vec2};
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use spade::{DelaunayTriangulation, Point2, Triangulation};

/// Grid points `(x, y)` for `x < nx`, `y < ny`, spacing `h`, index `y * nx + x`, except those
/// for which `skip(x, y)` holds (which are left out of the vector, shifting later indices).
fn grid(
    nx: usize,
    ny: usize,
    h: f64,
    skip: impl Fn(usize, usize) -> bool,
) -> (Vec<Vec2>, Vec<(usize, usize)>) {
    let mut pts = Vec::new();
    let mut cells = Vec::new();
    for y in 0..ny {
        for x in 0..nx {
            if !skip(x, y) {
                pts.push(Vec2::new(x as f64 * h, y as f64 * h));
                cells.push((x, y));
            }
        }
    }
    (pts, cells)
}

/// The ring of grid cells on the border of the rectangle `[x0, x1] × [y0, y1]`, counter-clockwise
/// from `(x0, y0)`.
fn ring_ccw(x0: usize, y0: usize, x1: usize, y1: usize) -> Vec<(usize, usize)> {
    let mut r = Vec::new();
    r.extend((x0..x1).map(|x| (x, y0)));
    r.extend((y0..y1).map(|y| (x1, y)));
    r.extend((x0 + 1..=x1).rev().map(|x| (x, y1)));
    r.extend((y0 + 1..=y1).rev().map(|y| (x0, y)));
    r
}

fn indices_of(ring: &[(usize, usize)], cells: &[(usize, usize)]) -> Vec<usize> {
    ring.iter()
        .map(|c| cells.iter().position(|d| d == c).unwrap())
        .collect()
}

/// `ring` rotated to start at its smallest entry (the canonical form the function returns).
fn rotated_to_min(mut ring: Vec<usize>) -> Vec<usize> {
    let k = (0..ring.len()).min_by_key(|&i| ring[i]).unwrap();
    ring.rotate_left(k);
    ring
}

#[test]
fn square_grid_gives_its_square_boundary() {
    let (pts, cells) = grid(7, 5, 0.5, |_, _| false);
    // Every Delaunay triangle of the grid is right-isosceles with R = h/√2 ≈ 0.354.
    let loops = alpha_shape_boundaries(&pts, 0.36).unwrap();
    let expected = indices_of(&ring_ccw(0, 0, 6, 4), &cells);
    assert_eq!(loops, vec![expected]);
    assert!(signed_area(&alpha_shape_polygons(&pts, 0.36).unwrap()[0]) > 0.0);
    approx::assert_relative_eq!(
        signed_area(&alpha_shape_polygons(&pts, 0.36).unwrap()[0]),
        3.0 * 2.0
    );
    // Below h/√2 nothing is kept.
    assert!(alpha_shape_boundaries(&pts, 0.35).unwrap().is_empty());
}

#[test]
fn grid_with_a_gap_has_a_clockwise_hole() {
    // 9 × 9 unit grid without the central 3 × 3 block. The hole is bounded by the ring around
    // the block, x, y ∈ [2, 6], with its four corners cut off: e.g. the triangle (2,2), (3,2),
    // (2,3) has an empty circumcircle (its fourth cell corner is missing) and R = 1/√2 ≤ α.
    // Every triangle reaching into the gap has R ≥ √10/2 > α.
    let (pts, cells) = grid(9, 9, 1.0, |x, y| {
        (3..=5).contains(&x) && (3..=5).contains(&y)
    });
    let loops = alpha_shape_boundaries(&pts, 1.0).unwrap();
    assert_eq!(loops.len(), 2);
    let outer = indices_of(&ring_ccw(0, 0, 8, 8), &cells);
    let corners = [(2, 2), (6, 2), (6, 6), (2, 6)];
    let ring: Vec<_> = ring_ccw(2, 2, 6, 6)
        .into_iter()
        .filter(|c| !corners.contains(c))
        .collect();
    let mut hole = indices_of(&ring, &cells);
    hole.reverse();
    let hole = rotated_to_min(hole);
    assert_eq!(loops, vec![outer, hole]);
    let polys = alpha_shape_polygons(&pts, 1.0).unwrap();
    approx::assert_relative_eq!(signed_area(&polys[0]), 64.0);
    approx::assert_relative_eq!(signed_area(&polys[1]), -(16.0 - 4.0 * 0.5));
    assert_eq!(loops_winding_number(&Vec2::new(4.0, 4.0), &polys), 0);
    assert_eq!(loops_winding_number(&Vec2::new(2.2, 2.2), &polys), 1);
    assert_eq!(loops_winding_number(&Vec2::new(2.9, 2.9), &polys), 0);
    assert_eq!(loops_winding_number(&Vec2::new(1.5, 4.0), &polys), 1);
    assert_eq!(loops_winding_number(&Vec2::new(9.5, 4.0), &polys), 0);
}

#[test]
fn annulus_gives_one_ccw_outer_loop_and_one_cw_hole() {
    let mut rng = ChaCha8Rng::seed_from_u64(99);
    // Uniform in the annulus 1 ≤ r ≤ 2 (area 3π): mean spacing ≈ 0.056, largest empty circle
    // ≈ 0.1, while triangles across the hole have R ≥ 1.
    let pts: Vec<Vec2> = (0..3000)
        .map(|_| {
            let r = (1.0 + 3.0 * rng.random::<f64>()).sqrt();
            let t = 2.0 * PI * rng.random::<f64>();
            Vec2::new(r * t.cos(), r * t.sin())
        })
        .collect();
    let polys = alpha_shape_polygons(&pts, 0.25).unwrap();
    assert_eq!(
        polys.len(),
        2,
        "loop sizes {:?}",
        polys.iter().map(Vec::len).collect::<Vec<_>>()
    );
    let mut areas: Vec<f64> = polys.iter().map(|p| signed_area(p)).collect();
    areas.sort_by(f64::total_cmp);
    // The hole polygon's vertices lie near r = 1 (chords cut in, points at r > 1 bulge out);
    // the outer polygon's vertices lie in the convex disc r ≤ 2, so it does too.
    assert!(
        areas[0] < -0.9 * PI && areas[0] > -1.3 * PI,
        "hole area {}",
        areas[0]
    );
    assert!(
        areas[1] < 4.0 * PI && areas[1] > 0.95 * 4.0 * PI,
        "outer area {}",
        areas[1]
    );
    for (r, expected) in [(0.0, 0), (0.5, 0), (1.5, 1), (2.5, 0)] {
        for k in 0..16 {
            let t = k as f64 * PI / 8.0;
            assert_eq!(
                loops_winding_number(&Vec2::new(r * t.cos(), r * t.sin()), &polys),
                expected,
                "r = {r}"
            );
        }
    }
}

#[test]
fn infinite_alpha_gives_the_convex_hull() {
    let mut rng = ChaCha8Rng::seed_from_u64(4);
    for n in [3, 10, 100, 2000] {
        let pts: Vec<Vec2> = (0..n)
            .map(|_| Vec2::new(rng.random(), rng.random()) * 5.0)
            .collect();
        let loops = alpha_shape_boundaries(&pts, f64::INFINITY).unwrap();
        assert_eq!(loops, vec![rotated_to_min(convex_hull(&pts))], "n = {n}");
    }
}

#[test]
fn duplicates_count_once_under_their_lowest_index() {
    let (mut pts, cells) = grid(4, 4, 1.0, |_, _| false);
    let originals = pts.len();
    pts.extend_from_within(..);
    pts.push(Vec2::new(-0.0, 0.0)); // −0 is the same position as +0
    let loops = alpha_shape_boundaries(&pts, 1.0).unwrap();
    let expected = indices_of(&ring_ccw(0, 0, 3, 3), &cells);
    assert_eq!(loops, vec![expected]);
    assert!(loops[0].iter().all(|&i| i < originals));
}

#[test]
fn bowtie_pinch_vertex_lies_on_two_loops() {
    // Delaunay: two side triangles (R = 1.25) and top/bottom triangles (R = 2.5) around (0, 0).
    let pts = [
        Vec2::new(-2.0, -1.0),
        Vec2::new(-2.0, 1.0),
        Vec2::new(0.0, 0.0),
        Vec2::new(2.0, -1.0),
        Vec2::new(2.0, 1.0),
    ];
    let loops = alpha_shape_boundaries(&pts, 1.5).unwrap();
    assert_eq!(loops, vec![vec![0, 2, 1], vec![2, 3, 4]]);
    let all = alpha_shape_boundaries(&pts, 3.0).unwrap();
    assert_eq!(all, vec![vec![0, 3, 4, 1]]);
}

#[test]
fn loops_wind_once_exactly_over_kept_triangles() {
    // Oracle: a point is in the shape iff it lies in a Delaunay triangle whose circumcircle
    // (spade's circumcentre) has radius ≤ α; then the loops' total winding number is 1, else 0,
    // and `AlphaShape::contains` says so.
    let mut rng = ChaCha8Rng::seed_from_u64(8);
    let (mut holes, mut pinches) = (0, 0);
    for round in 0..6 {
        // Clustered points so that every α cuts out pinches, islands and holes.
        let centres: Vec<Vec2> = (0..6)
            .map(|_| Vec2::new(rng.random(), rng.random()) * 4.0)
            .collect();
        let pts: Vec<Vec2> = (0..400)
            .map(|i| {
                centres[i % 6]
                    + Vec2::new(rng.random::<f64>() - 0.5, rng.random::<f64>() - 0.5)
                        * (0.5 + round as f64 * 0.3)
            })
            .collect();
        let tri: DelaunayTriangulation<Point2<f64>> =
            DelaunayTriangulation::bulk_load(pts.iter().map(|p| Point2::new(p.x, p.y)).collect())
                .unwrap();
        for alpha in [0.05, 0.1, 0.2, 0.4] {
            let polys = alpha_shape_polygons(&pts, alpha).unwrap();
            let shape = AlphaShape::new(&pts, alpha).unwrap();
            // Tally holes and pinch vertices (on two loops, or twice on one) to show they occur.
            let mut on_loops = alpha_shape_boundaries(&pts, alpha).unwrap().concat();
            let visits = on_loops.len();
            on_loops.sort_unstable();
            on_loops.dedup();
            pinches += visits - on_loops.len();
            holes += polys.iter().filter(|p| signed_area(p) < 0.0).count();
            let kept: Vec<[Vec2; 3]> = tri
                .inner_faces()
                .filter(|f| f.circumcircle().1 <= alpha * alpha)
                .map(|f| f.positions().map(|p| Vec2::new(p.x, p.y)))
                .collect();
            for _ in 0..300 {
                let q = Vec2::new(
                    rng.random::<f64>() * 5.0 - 0.5,
                    rng.random::<f64>() * 5.0 - 0.5,
                );
                let inside = kept.iter().any(|[a, b, c]| {
                    (b - a).perp(&(q - a)) > 0.0
                        && (c - b).perp(&(q - b)) > 0.0
                        && (a - c).perp(&(q - c)) > 0.0
                });
                assert_eq!(
                    loops_winding_number(&q, &polys),
                    i32::from(inside),
                    "round {round}, α = {alpha}, q = {q:?}"
                );
                assert_eq!(
                    shape.contains(&q),
                    inside,
                    "round {round}, α = {alpha}, q = {q:?}"
                );
            }
        }
    }
    assert!(
        holes >= 5 && pinches >= 100,
        "{holes} holes, {pinches} pinch visits"
    );
}

#[test]
fn bad_alpha_and_coordinates_are_errors() {
    let pts = [
        Vec2::new(0.0, 0.0),
        Vec2::new(1.0, 0.0),
        Vec2::new(0.0, 1.0),
    ];
    for alpha in [0.0, -1.0, f64::NAN] {
        assert!(matches!(
            alpha_shape_boundaries(&pts, alpha),
            Err(GeomError::Degenerate { .. })
        ));
    }
    let bad = [
        Vec2::new(0.0, 0.0),
        Vec2::new(f64::INFINITY, 0.0),
        Vec2::new(0.0, 1.0),
    ];
    assert!(matches!(
        alpha_shape_boundaries(&bad, 1.0),
        Err(GeomError::NonFinite { index: 1, .. })
    ));
    let tiny = [
        Vec2::new(0.0, 0.0),
        Vec2::new(1e-300, 0.0),
        Vec2::new(0.0, 1.0),
    ];
    assert!(matches!(
        alpha_shape_boundaries(&tiny, 1.0),
        Err(GeomError::Degenerate { .. })
    ));
    // Too few or collinear points enclose nothing.
    assert!(alpha_shape_boundaries(&pts[..2], 1.0).unwrap().is_empty());
    let line: Vec<Vec2> = (0..5)
        .map(|i| Vec2::new(i as f64, 2.0 * i as f64))
        .collect();
    assert!(
        alpha_shape_boundaries(&line, f64::INFINITY)
            .unwrap()
            .is_empty()
    );
}

#[test]
fn loops_do_not_depend_on_input_order() {
    // Shuffling the points and mapping the loops back gives the same loops: the result is a
    // function of the point set, not of the triangulation's insertion order.
    let mut rng = ChaCha8Rng::seed_from_u64(12);
    let pts: Vec<Vec2> = (0..500)
        .map(|_| Vec2::new(rng.random(), rng.random()) * 3.0)
        .collect();
    let mut perm: Vec<usize> = (0..pts.len()).collect();
    for i in (1..perm.len()).rev() {
        perm.swap(i, rng.random_range(0..=i));
    }
    let shuffled: Vec<Vec2> = perm.iter().map(|&i| pts[i]).collect();
    for alpha in [0.08, 0.15, f64::INFINITY] {
        let want = alpha_shape_boundaries(&pts, alpha).unwrap();
        let mut got: Vec<Vec<usize>> = alpha_shape_boundaries(&shuffled, alpha)
            .unwrap()
            .into_iter()
            .map(|l| rotated_to_min(l.into_iter().map(|i| perm[i]).collect()))
            .collect();
        got.sort();
        assert_eq!(got, want, "alpha = {alpha}");
    }
}
