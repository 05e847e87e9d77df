//! Silhouettes: orthographic coverage raster of a mesh, its outer boundary, and the periodic
//! B-spline outline [VDM 2007, Sect. 4.1].
//!
//! The paper renders the model without shading, runs a Sobel filter and walks the edge pixels.
//! Here the coverage raster (pixel centres inside projected triangles) is traced by marching
//! squares, which gives the ordered boundary directly: the largest outer boundary (CCW) is the
//! silhouette; further components and holes are counted and reported, not used.

use ffdkit_geom::cloud::bounds_of;
use ffdkit_geom::contour::{resample_closed, trace_contours};
use ffdkit_geom::hull::convex_hull;
use ffdkit_geom::polygon::signed_area;
use ffdkit_geom::raster::Mask;
use ffdkit_geom::{TriMesh, Vec2};
use ffdkit_spline::Curve2;
use ffdkit_spline::fit_periodic;

use crate::error::VdmError;
use crate::view::ViewFrame;

/// Smallest supported raster resolution (pixels per side).
pub const MIN_RESOLUTION: usize = 64;
/// Largest supported raster resolution (pixels per side).
pub const MAX_RESOLUTION: usize = 16384;
/// Empty pixels kept on each side of the framed box.
pub const MARGIN_PIXELS: f64 = 2.0;

/// A square pixel grid placed on an image plane: pixel coordinates
/// `x_px = (q − origin) · scale`, `size × size` pixels.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Framing {
    /// Image-plane point at pixel coordinates `(0, 0)`.
    pub origin: Vec2,
    /// Pixels per image-plane unit (the same on both axes).
    pub scale: f64,
    /// Pixels per side.
    pub size: usize,
}

impl Framing {
    /// The grid of `size²` pixels centred on the box `[lo, hi]`, its longer side spanning
    /// `size − 2·MARGIN_PIXELS` pixels. The box must have a positive extent.
    pub fn around(lo: Vec2, hi: Vec2, size: usize) -> Self {
        let extent = (hi - lo).max();
        let scale = (size as f64 - 2.0 * MARGIN_PIXELS) / extent;
        let centre = 0.5 * (lo + hi);
        Framing {
            origin: centre - Vec2::repeat(0.5 * size as f64 / scale),
            scale,
            size,
        }
    }

    /// Image-plane point → pixel coordinates.
    pub fn to_pixel(&self, q: Vec2) -> Vec2 {
        (q - self.origin) * self.scale
    }

    /// Pixel coordinates → image-plane point.
    pub fn to_plane(&self, px: Vec2) -> Vec2 {
        px / self.scale + self.origin
    }

    /// Coverage of the mesh `triangles` over the projected vertices `points` (image plane).
    pub fn rasterize(&self, points: &[Vec2], triangles: &[[u32; 3]]) -> Mask {
        let px: Vec<Vec2> = points.iter().map(|&q| self.to_pixel(q)).collect();
        Mask::of_triangles(
            self.size,
            self.size,
            triangles.iter().map(|t| t.map(|i| px[i as usize])),
        )
    }
}

/// The silhouette of a mesh seen from one view.
#[derive(Debug, Clone)]
pub struct Silhouette {
    /// Where the raster sits on the image plane.
    pub framing: Framing,
    /// Coverage raster.
    pub mask: Mask,
    /// The largest outer boundary, counter-clockwise, in image-plane coordinates.
    pub outline: Vec<Vec2>,
    /// Bounding box `(lo, hi)` of `outline`.
    pub bounds: (Vec2, Vec2),
    /// Covered area in image-plane units² (pixel count / scale²).
    pub area: f64,
    /// Number of holes (clockwise boundaries) in the raster; the outline ignores them.
    pub holes: usize,
    /// Number of separate outer boundaries; only the largest is the outline.
    pub components: usize,
}

/// Extracts the silhouette of `mesh` seen from `view` on a `resolution²` raster. `what` names the
/// mesh in errors. The mesh must be valid ([`TriMesh::validate`]).
///
/// ```
/// use ffdkit_geom::Vec3;
/// use ffdkit_geom::primitives::Primitive;
/// use ffdkit_vdm::ViewFrame;
/// use ffdkit_vdm::silhouette::extract;
///
/// // The cube [-1, 1]³ seen from +z: one square of area 4 without holes, its outline's box
/// // the square's within two pixels.
/// let cube = Primitive::Cube.mesh(4).unwrap();
/// let s = extract(&cube, &ViewFrame::new(Vec3::z(), "view1")?, 512, "cube")?;
/// assert!((s.area - 4.0).abs() < 0.05, "{}", s.area);
/// assert_eq!((s.holes, s.components), (0, 1));
/// let (lo, hi) = s.bounds;
/// assert!((hi - lo - ffdkit_geom::Vec2::new(2.0, 2.0)).norm() < 0.02);
/// # Ok::<(), ffdkit_vdm::VdmError>(())
/// ```
pub fn extract(
    mesh: &TriMesh,
    view: &ViewFrame,
    resolution: usize,
    what: &str,
) -> Result<Silhouette, VdmError> {
    let zero = || VdmError::ZeroArea {
        what: what.to_string(),
        view: view.to_string(),
    };
    let points: Vec<Vec2> = mesh.vertices.iter().map(|p| view.project(p)).collect();
    let used: Vec<Vec2> = mesh
        .triangles
        .iter()
        .flat_map(|t| t.map(|i| points[i as usize]))
        .collect();
    let (lo, hi) = bounds_of(&used).ok_or_else(zero)?;
    let ext = hi - lo;
    if ext.min() <= 1e-12 * ext.max() {
        return Err(zero());
    }
    let framing = Framing::around(lo, hi, resolution);
    let mask = framing.rasterize(&points, &mesh.triangles);
    from_mask(mask, framing).ok_or_else(zero)
}

/// The outer boundary of a raster, in image-plane coordinates.
#[derive(Debug, Clone, PartialEq)]
pub struct Outline {
    /// The largest outer boundary, counter-clockwise.
    pub points: Vec<Vec2>,
    /// Its bounding box `(lo, hi)`.
    pub bounds: (Vec2, Vec2),
    /// Number of holes (clockwise boundaries) in the raster.
    pub holes: usize,
    /// Number of separate outer boundaries.
    pub components: usize,
}

/// The largest outer boundary of `mask` placed by `framing`; `None` when it encloses no area.
pub fn outline_of(mask: &Mask, framing: &Framing) -> Option<Outline> {
    let contours = trace_contours(mask);
    let holes = contours.iter().filter(|c| c.is_hole()).count();
    let components = contours.len() - holes;
    let outer = contours
        .into_iter()
        .filter(|c| !c.is_hole())
        .max_by(|a, b| a.area.total_cmp(&b.area))?;
    let points: Vec<Vec2> = outer.points.iter().map(|&p| framing.to_plane(p)).collect();
    let bounds = bounds_of(&points)?;
    let ext = bounds.1 - bounds.0;
    if ext.min() <= 0.0 {
        return None;
    }
    Some(Outline {
        points,
        bounds,
        holes,
        components,
    })
}

/// The silhouette of an already rasterised `mask` placed by `framing`; `None` when the mask's
/// largest boundary encloses no area.
pub fn from_mask(mask: Mask, framing: Framing) -> Option<Silhouette> {
    let Outline {
        points,
        bounds,
        holes,
        components,
    } = outline_of(&mask, &framing)?;
    let area = mask.count() as f64 / (framing.scale * framing.scale);
    Some(Silhouette {
        framing,
        mask,
        outline: points,
        bounds,
        area,
        holes,
        components,
    })
}

/// The periodic cubic B-spline with `n_ctrl` control points fitted by least squares to `outline`
/// resampled by arc length at `8·n_ctrl` points [VDM 2007, Sect. 4.1]. Its parameter is the
/// arc-length fraction of the polyline, so `C(0)` is `outline[0]`'s neighbourhood.
pub fn fit_outline(outline: &[Vec2], n_ctrl: usize) -> Result<Curve2, VdmError> {
    let samples = resample_closed(outline, 8 * n_ctrl);
    Ok(fit_periodic(&samples, 3, n_ctrl)?)
}

/// Whether `mesh` seen from `view` covers no area: the convex hull of its projected vertices has
/// at most `10⁻⁹` of their box's squared diagonal (a flat mesh seen edge-on). Cheaper than
/// [`extract`] (no raster), for refusing such a view before any work.
pub fn seen_flat(mesh: &TriMesh, view: &ViewFrame) -> bool {
    let points: Vec<Vec2> = mesh.vertices.iter().map(|p| view.project(p)).collect();
    let hull: Vec<Vec2> = convex_hull(&points).iter().map(|&i| points[i]).collect();
    let Some((lo, hi)) = bounds_of(&points) else {
        return true;
    };
    signed_area(&hull).abs() <= 1e-9 * (hi - lo).norm_squared()
}

#[cfg(test)]
mod tests {
    use super::*;
    use ffdkit_geom::Vec3;
    use ffdkit_geom::polygon::signed_area;
    use ffdkit_geom::primitives::Primitive;
    use std::f64::consts::PI;

    fn view(d: Vec3) -> ViewFrame {
        ViewFrame::new(d, "view").unwrap()
    }

    #[test]
    fn cube_outline_is_its_square() {
        // The cube [-1, 1]³ seen along any axis is the square [-1, 1]²: area 4, perimeter 8.
        let cube = Primitive::Cube.mesh(8).unwrap();
        for d in [Vec3::z(), -Vec3::x(), Vec3::y()] {
            let s = extract(&cube, &view(d), 512, "cube").unwrap();
            let px = 1.0 / s.framing.scale;
            assert!((s.area - 4.0).abs() < 8.0 * px, "area {}", s.area);
            assert!(signed_area(&s.outline) > 0.0, "outline is CCW");
            assert!((signed_area(&s.outline) - 4.0).abs() < 8.0 * px);
            // Every outline point is within one pixel of the square's boundary.
            for p in &s.outline {
                let d = (1.0 - p.x.abs()).min(1.0 - p.y.abs());
                assert!(d.abs() < px && p.abs().max() < 1.0 + px, "{p:?}");
            }
            assert_eq!((s.holes, s.components), (0, 1));
        }
    }

    #[test]
    fn sphere_outline_is_its_polygon() {
        // A UV sphere with 64 segments seen along z is the regular 64-gon of radius 1.
        let n = 64;
        let sphere = Primitive::Sphere.mesh(n).unwrap();
        let s = extract(&sphere, &view(Vec3::z()), 1024, "sphere").unwrap();
        let px = 1.0 / s.framing.scale;
        let exact = 0.5 * n as f64 * (2.0 * PI / n as f64).sin();
        assert!(
            (s.area - exact).abs() < 2.0 * PI * px,
            "area {} vs {exact}",
            s.area
        );
        let apothem = (PI / n as f64).cos();
        for p in &s.outline {
            let r = p.norm();
            assert!(r > apothem - px && r < 1.0 + px, "radius {r}");
        }
        let curve = fit_outline(&s.outline, 64).unwrap();
        for p in curve.sample(500) {
            assert!((p.norm() - 1.0).abs() < 0.01, "fitted radius {}", p.norm());
        }
    }

    #[test]
    fn torus_from_above_reports_its_hole() {
        let torus = Primitive::Torus.mesh(48).unwrap();
        let s = extract(&torus, &view(Vec3::z()), 256, "torus").unwrap();
        assert_eq!((s.holes, s.components), (1, 1));
        let side = extract(&torus, &view(Vec3::x()), 256, "torus").unwrap();
        assert_eq!(side.holes, 0);
    }

    #[test]
    fn flat_mesh_edge_on_has_zero_area() {
        let flat = TriMesh::new(
            vec![
                Vec3::new(0.0, 0.0, 0.0),
                Vec3::new(1.0, 0.0, 0.0),
                Vec3::new(0.0, 1.0, 0.0),
            ],
            vec![[0, 1, 2]],
        );
        assert!(matches!(
            extract(&flat, &view(Vec3::x()), 128, "flat"),
            Err(VdmError::ZeroArea { .. })
        ));
        assert!(extract(&flat, &view(Vec3::z()), 128, "flat").is_ok());
        assert!(seen_flat(&flat, &view(Vec3::x())));
        assert!(!seen_flat(&flat, &view(Vec3::z())));
        // Tilted by 10⁻³ out of the view's line of sight it covers area, and is not flat.
        let tilted = TriMesh::new(
            flat.vertices
                .iter()
                .map(|p| Vec3::new(p.x, p.y, 1e-3 * p.x))
                .collect(),
            flat.triangles.clone(),
        );
        assert!(!seen_flat(&tilted, &view(Vec3::x())));
    }
}
