//! Winding number against shapely (fixture), a ray-cast parity oracle and an angle-sum oracle.

use std::f64::consts::PI;

use ffdkit_geom::Vec2;
use ffdkit_geom::polygon::{loops_winding_number, point_in_polygon, signed_area, winding_number};
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use serde_json::Value;

fn vec2(v: &Value) -> Vec2 {
    Vec2::new(v[0].as_f64().unwrap(), v[1].as_f64().unwrap())
}

/// Crossing-number (even–odd) ray cast, the classic PNPOLY loop: an independent oracle for
/// the parity of the winding number.
fn ray_cast_parity(p: &Vec2, poly: &[Vec2]) -> bool {
    let mut inside = false;
    let mut j = poly.len() - 1;
    for i in 0..poly.len() {
        let (a, b) = (poly[i], poly[j]);
        if (a.y > p.y) != (b.y > p.y) && p.x < (b.x - a.x) * (p.y - a.y) / (b.y - a.y) + a.x {
            inside = !inside;
        }
        j = i;
    }
    inside
}

/// Winding number as the total signed angle the boundary sweeps about `p`, over 2π.
fn angle_sum(p: &Vec2, poly: &[Vec2]) -> i32 {
    let total: f64 = (0..poly.len())
        .map(|i| {
            let (a, b) = (poly[i] - p, poly[(i + 1) % poly.len()] - p);
            a.perp(&b).atan2(a.dot(&b))
        })
        .sum();
    (total / (2.0 * PI)).round() as i32
}

#[test]
fn winding_number_matches_shapely_contains() {
    let text = include_str!("fixtures/polygon_contains.json");
    let doc: Value = serde_json::from_str(text).unwrap();
    let cases = doc["cases"].as_array().unwrap();
    assert_eq!(cases.len(), 24);
    let (mut checked, mut inside) = (0, 0);
    for case in cases {
        let rings: Vec<Vec<Vec2>> = case["rings"]
            .as_array()
            .unwrap()
            .iter()
            .map(|r| r.as_array().unwrap().iter().map(vec2).collect())
            .collect();
        let clockwise = case["clockwise"].as_bool().unwrap();
        assert_eq!(signed_area(&rings[0]) < 0.0, clockwise);
        // Holes run opposite to the exterior.
        for hole in &rings[1..] {
            assert_eq!(signed_area(hole) > 0.0, clockwise);
        }
        let sign = if clockwise { -1 } else { 1 };
        let points = case["points"].as_array().unwrap();
        let contains = case["contains"].as_array().unwrap();
        for (p, c) in points.iter().zip(contains) {
            let p = vec2(p);
            let c = c.as_bool().unwrap();
            let wn = loops_winding_number(&p, &rings);
            assert_eq!(
                wn,
                if c { sign } else { 0 },
                "point {p:?}, shapely contains = {c}"
            );
            if rings.len() == 1 {
                assert_eq!(point_in_polygon(&p, &rings[0]), c);
            }
            checked += 1;
            inside += usize::from(c);
        }
    }
    assert_eq!(checked, 3600);
    // Both answers are well represented.
    assert!(
        inside > 500 && checked - inside > 500,
        "{inside} of {checked} inside"
    );
}

#[test]
fn winding_number_matches_ray_cast_and_angle_sum_on_self_crossing_polygons() {
    let mut rng = ChaCha8Rng::seed_from_u64(17);
    let mut nonzero_even = 0;
    for _ in 0..50 {
        // Random vertices in the unit square: polygons that cross themselves many times.
        let n = rng.random_range(3..25);
        let poly: Vec<Vec2> = (0..n)
            .map(|_| Vec2::new(rng.random(), rng.random()))
            .collect();
        for _ in 0..40 {
            let p = Vec2::new(rng.random_range(-0.2..1.2), rng.random_range(-0.2..1.2));
            let wn = winding_number(&p, &poly);
            assert_eq!(wn, angle_sum(&p, &poly), "polygon {poly:?}, point {p:?}");
            assert_eq!(wn % 2 != 0, ray_cast_parity(&p, &poly));
            if wn != 0 && wn % 2 == 0 {
                nonzero_even += 1;
            }
        }
    }
    // The non-zero rule differs from even–odd on these points: they are exercised.
    assert!(nonzero_even > 20, "{nonzero_even}");
}
