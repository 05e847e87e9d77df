//! The extruded FFD `T(u, v, w) = (s_x(u, v), s_y(u, v), w)` applied to a mesh
//! [VDM 2007, Sect. 4.4], the output box that undoes the normalisation towards the target's
//! aspect ratio, and long-edge subdivision.

use ffdkit_geom::{TriMesh, Vec2};
use rayon::prelude::*;

use crate::matching::Normalisation;
use crate::refine::split_edges;
use crate::view::ViewFrame;

/// Applies `T(u, v, w) = (map(u, v), w)` in `view`'s frame (`u, v` image-plane coordinates, `w`
/// the depth along the view) to every vertex; triangles are kept.
pub fn extrude(mesh: &TriMesh, view: &ViewFrame, map: impl Fn(Vec2) -> Vec2 + Sync) -> TriMesh {
    extrude_each(mesh, view, |_, p| map(p))
}

/// [`extrude`] with the map told each vertex's index: `T_k(u, v, w) = (map(k, (u, v)), w)`.
pub fn extrude_each(
    mesh: &TriMesh,
    view: &ViewFrame,
    map: impl Fn(usize, Vec2) -> Vec2 + Sync,
) -> TriMesh {
    let vertices = mesh
        .vertices
        .par_iter()
        .enumerate()
        .map(|(k, p)| view.unproject(map(k, view.project(p)), view.depth(p)))
        .collect();
    TriMesh::new(vertices, mesh.triangles.clone())
}

/// Where the normalised `[0, 1]²` square lands in V1's image plane after the deformation: the
/// base outline's vertical extent and horizontal centre, and the width that gives the target
/// outline's aspect ratio, `width = height · (w_t / h_t)` [VDM 2007, Sect. 4.2, "compensated for,
/// and recovered"]. Keeping the vertical extent keeps the axis shared by both views unchanged.
pub fn output_box(base: (Vec2, Vec2), target: (Vec2, Vec2)) -> Normalisation {
    let (bs, ts) = (base.1 - base.0, target.1 - target.0);
    let width = bs.y * ts.x / ts.y;
    let centre = 0.5 * (base.0.x + base.1.x);
    Normalisation {
        lo: Vec2::new(centre - 0.5 * width, base.0.y),
        size: Vec2::new(width, bs.y),
    }
}

/// Splits edges longer than `max_len` at their midpoints, repeatedly, until none is (at most 32
/// rounds; [`crate::refine::split_edges`]).
pub fn subdivide_long_edges(mesh: &TriMesh, max_len: f64) -> TriMesh {
    split_edges(mesh, usize::MAX, |a, b| {
        let l = (a - b).norm();
        (l > max_len).then_some(l)
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use ffdkit_geom::Vec3;
    use ffdkit_geom::primitives::{Primitive, is_watertight, signed_volume};

    #[test]
    fn extrusion_keeps_depth_and_applies_the_map() {
        let cube = Primitive::Cube.mesh(4).unwrap();
        let view = ViewFrame::new(Vec3::x(), "v").unwrap();
        let out = extrude(&cube, &view, |p| Vec2::new(2.0 * p.x, p.y + 1.0));
        for (a, b) in cube.vertices.iter().zip(&out.vertices) {
            // View +x: right = y, up = z, depth = x.
            assert!((b - Vec3::new(a.x, 2.0 * a.y, a.z + 1.0)).norm() < 1e-12);
        }
        assert!((signed_volume(&out) - 2.0 * signed_volume(&cube)).abs() < 1e-9);
    }

    #[test]
    fn subdivision_bounds_edges_and_keeps_the_mesh_closed() {
        for p in [Primitive::Cube, Primitive::TriPrism, Primitive::Sphere] {
            let m = p.mesh(6).unwrap();
            let s = subdivide_long_edges(&m, 0.3);
            assert!(is_watertight(&s), "{p}");
            assert!(
                (signed_volume(&s) - signed_volume(&m)).abs() < 1e-9,
                "{p}: midpoints stay on the faces"
            );
            for t in 0..s.triangles.len() {
                let [a, b, c] = s.corners(t);
                assert!(
                    (a - b).norm() <= 0.3 && (b - c).norm() <= 0.3 && (c - a).norm() <= 0.3,
                    "{p}"
                );
            }
            assert!(s.triangles.len() > m.triangles.len());
        }
        let m = Primitive::Cube.mesh(4).unwrap();
        assert_eq!(subdivide_long_edges(&m, 100.0), m);
    }

    #[test]
    fn output_box_takes_the_target_aspect() {
        let b = output_box(
            (Vec2::new(-1.0, -2.0), Vec2::new(3.0, 2.0)),
            (Vec2::new(0.0, 0.0), Vec2::new(1.0, 2.0)),
        );
        assert_eq!(b.size, Vec2::new(2.0, 4.0));
        assert_eq!(b.lo, Vec2::new(0.0, -2.0));
    }
}
