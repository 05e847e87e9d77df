//! Refinement that makes the piecewise-linear output follow a smooth planar map (`docs/design.md`,
//! "Refinement").
//!
//! Free mode moves a point `(x, y, z)` (V1 = z) to `(f(x, y), z)`. For an injective `f` that map
//! of space is injective, so the exact image of a base that does not intersect itself does not
//! either. The output maps only the vertices: each of its triangles is the linear interpolant of
//! the exact image, off it by the linearisation error, along an edge `a b`
//! `e(a, b) = max_t |f((1 − t) a + t b) − ((1 − t) f(a) + t f(b))|` (sampled at `t = ¼, ½, ¾`).
//! Where two sheets of the exact image are closer than that error the output can cross itself.
//! [`follow_map`] splits edges (at midpoints, [`split_edges`]: the surface is kept) while their
//! error exceeds a tolerance, most bent first, anywhere on the mesh — not only near the outline,
//! so that the front and back sheets meeting at the base's rim are refined alike.
//!
//! It serves the fair B-spline map (`--max-triangles`, off by default). The triangulated map is
//! cut along its kinks instead ([`crate::cut`]): a midpoint split of a triangle that straddles a
//! kink gives a smaller triangle with an error and a separation from its neighbours both
//! proportional to its size, so it never converges to the exact image there (bunny → ant at
//! 20 000 triangles: 0 → 1 508 self-intersecting faces; README, "Results on real meshes").

use ffdkit_geom::{TriMesh, Vec2, Vec3};

use crate::refine::split_edges;

/// The linearisation error `e(a, b)` of the module doc of `map` along the segment `pa pb`.
pub fn linearisation_error(map: &impl Fn(Vec2) -> Vec2, pa: Vec2, pb: Vec2) -> f64 {
    let (fa, fb) = (map(pa), map(pb));
    [0.25, 0.5, 0.75]
        .into_iter()
        .map(|t| (map(pa + t * (pb - pa)) - (fa + t * (fb - fa))).norm())
        .fold(0.0, f64::max)
}

/// Subdivides `mesh` until the linearisation error of `map` (seen through `project`) is at most
/// `tol` on every edge, or the mesh has `max_triangles` triangles ([`split_edges`]).
pub fn follow_map(
    mesh: &TriMesh,
    max_triangles: usize,
    tol: f64,
    project: impl Fn(&Vec3) -> Vec2 + Sync,
    map: impl Fn(Vec2) -> Vec2 + Sync,
) -> TriMesh {
    split_edges(mesh, max_triangles, |a, b| {
        let e = linearisation_error(&map, project(a), project(b));
        (e > tol).then_some(e)
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use ffdkit_geom::primitives::{Primitive, is_watertight, signed_volume};

    #[test]
    fn linearisation_error_is_zero_for_affine_maps_and_the_sagitta_otherwise() {
        let affine = |p: Vec2| Vec2::new(2.0 * p.x - p.y + 1.0, 0.5 * p.y);
        let (a, b) = (Vec2::new(0.0, 0.0), Vec2::new(1.0, 3.0));
        assert!(linearisation_error(&affine, a, b) < 1e-15);
        // (x, y) ↦ (x, x²) along [0, 1] × {0}: the chord from (0, 0) to (1, 1) misses the
        // parabola by t − t² at t, largest (¼) at the midpoint.
        let bend = |p: Vec2| Vec2::new(p.x, p.x * p.x);
        let e = linearisation_error(&bend, a, Vec2::new(1.0, 0.0));
        assert!((e - 0.25).abs() < 1e-15, "{e}");
    }

    #[test]
    fn splits_until_the_output_is_within_tolerance_of_the_exact_image() {
        // A bend in x only: z unchanged, (x, y) ↦ (x + 0.3 sin 3y, y). Every edge of the result
        // is within the tolerance; a coarser tolerance needs fewer triangles.
        let m = Primitive::Sphere.mesh(8).unwrap();
        let project = |p: &Vec3| Vec2::new(p.x, p.y);
        let map = |q: Vec2| Vec2::new(q.x + 0.3 * (3.0 * q.y).sin(), q.y);
        let run = |tol| follow_map(&m, 1_000_000, tol, project, map);
        let (fine, coarse) = (run(1e-3), run(1e-2));
        for r in [&fine, &coarse] {
            assert!(is_watertight(r));
            assert!((signed_volume(r) - signed_volume(&m)).abs() < 1e-12);
        }
        let worst = |base: &TriMesh| {
            base.triangles
                .iter()
                .flat_map(|t| (0..3).map(move |k| (t[k], t[(k + 1) % 3])))
                .map(|(a, b)| {
                    let v = &base.vertices;
                    linearisation_error(&map, project(&v[a as usize]), project(&v[b as usize]))
                })
                .fold(0.0, f64::max)
        };
        assert!(worst(&fine) <= 1e-3 && worst(&coarse) <= 1e-2);
        assert!(worst(&m) > 1e-2, "the input is not already fine");
        assert!(coarse.triangles.len() < fine.triangles.len());
    }
}
