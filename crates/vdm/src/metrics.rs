//! How well a view-dependent model does what it should, as numbers: silhouette IoU and contour
//! Hausdorff distance from both views, constraint residual, fold-over, volume, watertightness and
//! time per stage. Serialised as the run's JSON, and read back from it: a record written before
//! free mode had a choice of map reads as the B-spline map, the only one there was.

use ffdkit_geom::Vec2;
use ffdkit_geom::cloud::bounds_of;
use ffdkit_geom::knn::KdTree2;
use ffdkit_geom::raster::Mask;
use serde::{Deserialize, Serialize};

use crate::certificate::Printability;
use crate::exact::{Projected, compare_projected};
use crate::pipeline::{MapKind, Mode};
use crate::silhouette::Framing;

/// Two silhouettes compared exactly ([`crate::exact`]), and rasterised on one common grid for
/// pictures.
#[derive(Debug, Clone)]
pub struct Comparison {
    /// `|A ∩ B| / |A ∪ B|` of the exact silhouettes.
    pub iou: f64,
    /// Symmetric Hausdorff distance between the two exact silhouette boundaries divided by the
    /// diagonal of B's bounding box (dimensionless).
    pub hausdorff: f64,
    /// The common grid of the pictures.
    pub framing: Framing,
    /// Coverage of A.
    pub a: Mask,
    /// Coverage of B.
    pub b: Mask,
}

/// Compares the projected meshes A and B exactly ([`compare_projected`]) and rasterises both on
/// one `resolution²` grid framing both. `None` if either covers no area.
pub fn compare(a: Projected, b: Projected, resolution: usize) -> Option<Comparison> {
    let exact = compare_projected(a, b)?;
    let (alo, ahi) = bounds_of(a.points)?;
    let (blo, bhi) = bounds_of(b.points)?;
    let framing = Framing::around(alo.inf(&blo), ahi.sup(&bhi), resolution);
    Some(Comparison {
        iou: exact.iou,
        hausdorff: exact.hausdorff,
        framing,
        a: framing.rasterize(a.points, a.triangles),
        b: framing.rasterize(b.points, b.triangles),
    })
}

/// Symmetric Hausdorff distance `max(max_{p∈A} d(p, B), max_{q∈B} d(q, A))` between two point
/// sets (here: densely sampled boundaries, so the distance to the polyline is this within half a
/// spacing). Both must be non-empty.
pub fn hausdorff(a: &[Vec2], b: &[Vec2]) -> f64 {
    one_way(a, b).max(one_way(b, a))
}

/// Directed Hausdorff distance `max_{p∈from} d(p, to)` (0 for an empty `from`; `to` must be
/// non-empty).
pub fn one_way(from: &[Vec2], to: &[Vec2]) -> f64 {
    let tree = KdTree2::new(to);
    from.iter().map(|p| tree.nearest(p).1).fold(0.0, f64::max)
}

/// Wall-clock seconds per pipeline stage.
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize, Deserialize)]
pub struct Seconds {
    /// Long-edge subdivision of the base mesh.
    pub subdivide: f64,
    /// Rasterising and tracing the two input silhouettes, fitting their splines.
    pub silhouettes: f64,
    /// Curve matching and constraint sampling (free mode) or row tables (axis mode).
    pub matching: f64,
    /// Solving the fair map and its fold-over check (free mode).
    pub fair_map: f64,
    /// Applying the extruded FFD to the vertices.
    pub deform: f64,
    /// Computing these metrics.
    pub metrics: f64,
    /// Everything.
    pub total: f64,
}

/// Everything measured about one view-dependent model.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Metrics {
    /// Free (paper) or axis-restricted mode.
    pub mode: Mode,
    /// The planar map of free mode (records without it: [`MapKind::Bspline`]).
    #[serde(default = "bspline")]
    pub map: MapKind,
    /// Unit view V1.
    pub view1: [f64; 3],
    /// Unit view V2.
    pub view2: [f64; 3],
    /// Raster resolution (pixels per side).
    pub resolution: usize,
    /// Fair-map grid (control points per side; unused in axis mode).
    pub grid: usize,
    /// Constraint samples `f` asked for (unused in axis mode).
    pub samples: usize,
    /// Constraint pairs the fair map interpolates: fewer than `samples` when all of them made the
    /// map fold over (see `FairMap::solve_without_folds`); 0 in axis mode.
    pub samples_used: usize,
    /// IoU of the output seen from V1 against the target's silhouette from V2, normalised into
    /// the output's box as the output is.
    pub iou_view1: f64,
    /// IoU of the output seen from V2 against the base's original silhouette from V2.
    pub iou_view2: f64,
    /// Symmetric Hausdorff distance of the V1 contours, relative to the target box diagonal.
    pub hausdorff_view1: f64,
    /// Symmetric Hausdorff distance of the V2 contours, relative to the original box diagonal.
    pub hausdorff_view2: f64,
    /// Largest distance between a mapped constraint point and its target (normalised units),
    /// over all `samples` pairs, also those left out by the thinning (free mode); over the row
    /// ends in axis mode.
    pub max_constraint_residual: f64,
    /// Smallest Jacobian determinant of the planar map over the base silhouette, where the mesh
    /// is (≤ 0: the mesh folds over).
    pub min_jacobian_det: f64,
    /// Smallest Jacobian determinant over the map's whole domain (folds outside the silhouette
    /// move no vertex).
    pub min_jacobian_det_domain: f64,
    /// Whether the planar map may fold over where the mesh is: `false` only when it is shown not
    /// to (free mode: [`crate::fairmap::FairMap::proven_fold_free`] on every knot cell holding a
    /// vertex or a silhouette pixel; axis mode: every row map increasing).
    pub folds: bool,
    /// `"kkt"`, `"least-squares: REASON"` (free mode) or `"rows"` (axis mode).
    pub solver: String,
    /// Control points of the fair map that act on the constraint positions (free mode): with
    /// more samples than this the KKT system cannot interpolate them all and least squares is
    /// used.
    pub outline_control_points: usize,
    /// Raster rows (normalised heights) where a silhouette is not one interval (axis mode).
    pub split_rows: Vec<f64>,
    /// Holes in the base silhouette from V1 (ignored by the outline).
    pub base_holes: usize,
    /// Holes in the target silhouette from V2 (ignored by the outline).
    pub target_holes: usize,
    /// Separate parts of the base silhouette from V1 (only the largest is matched).
    pub base_components: usize,
    /// Separate parts of the target silhouette from V2 (only the largest is matched).
    pub target_components: usize,
    /// Enclosed volume of the output over the base's.
    pub volume_ratio: f64,
    /// The base mesh (after subdivision, the same surface) as measured.
    pub input: Printability,
    /// The output as measured: self-intersections are what the deformation can add.
    pub output: Printability,
    /// Output vertex count.
    pub vertices: usize,
    /// Output triangle count.
    pub triangles: usize,
    /// Time per stage.
    pub seconds: Seconds,
}

/// The map of records written before the choice existed.
fn bspline() -> MapKind {
    MapKind::Bspline
}

#[cfg(test)]
mod tests {
    use super::*;

    fn square(lo: Vec2, side: f64) -> (Vec<Vec2>, Vec<[u32; 3]>) {
        let p = vec![
            lo,
            lo + Vec2::new(side, 0.0),
            lo + Vec2::new(side, side),
            lo + Vec2::new(0.0, side),
        ];
        (p, vec![[0, 1, 2], [0, 2, 3]])
    }

    #[test]
    fn pictures_agree_with_the_exact_numbers() {
        // Raster IoU of the pictures, a second method, within a few pixels' worth of the exact.
        let (a, ta) = square(Vec2::new(0.0, 0.0), 1.0);
        let (b, tb) = square(Vec2::new(0.5, 0.0), 1.0);
        let c = compare(Projected::new(&a, &ta), Projected::new(&b, &tb), 1024).unwrap();
        assert!((c.iou - 1.0 / 3.0).abs() < 1e-9, "{}", c.iou);
        assert!((c.a.iou(&c.b) - c.iou).abs() < 0.005, "{}", c.a.iou(&c.b));
        let same = compare(Projected::new(&a, &ta), Projected::new(&a, &ta), 256).unwrap();
        assert!((same.iou - 1.0).abs() < 1e-12 && same.hausdorff < 1e-12);
    }

    #[test]
    fn metrics_read_back_as_written_and_older_records_take_the_bspline_map() {
        use crate::pipeline::{VdmOptions, build};
        use ffdkit_geom::Vec3;
        use ffdkit_geom::primitives::Primitive;
        let sphere = Primitive::Sphere.mesh(16).unwrap();
        let cube = Primitive::Cube.mesh(4).unwrap();
        let run = |mode, map| {
            let opts = VdmOptions {
                resolution: 128,
                mode,
                map,
                ..VdmOptions::default()
            };
            build(&sphere, &cube, Vec3::z(), Vec3::x(), &opts)
                .unwrap()
                .metrics
        };
        for (mode, map) in [(Mode::Axis, MapKind::Cdt), (Mode::Free, MapKind::Bspline)] {
            let m = run(mode, map);
            let back: Metrics = serde_json::from_str(&serde_json::to_string(&m).unwrap()).unwrap();
            assert_eq!(back, m, "{mode} {map}");
        }
        let m = run(Mode::Free, MapKind::Cdt);
        let json = serde_json::to_value(&m).unwrap();
        let back: Metrics = serde_json::from_value(json.clone()).unwrap();
        assert_eq!(back, m);
        let mut old = json;
        old.as_object_mut().unwrap().remove("map");
        let old: Metrics = serde_json::from_value(old).unwrap();
        assert_eq!(old.map, MapKind::Bspline);
        assert_eq!(Metrics { map: m.map, ..old }, m);
    }

    #[test]
    fn hausdorff_against_brute_force() {
        let a: Vec<Vec2> = (0..50)
            .map(|k| Vec2::new((k as f64 * 0.37).sin(), (k as f64 * 0.91).cos()))
            .collect();
        let b: Vec<Vec2> = (0..70)
            .map(|k| Vec2::new((k as f64 * 0.53).cos() * 1.3, (k as f64 * 0.29).sin()))
            .collect();
        let d = |p: &Vec2, s: &[Vec2]| {
            s.iter()
                .map(|q| (p - q).norm())
                .fold(f64::INFINITY, f64::min)
        };
        let brute = a
            .iter()
            .map(|p| d(p, &b))
            .fold(0.0, f64::max)
            .max(b.iter().map(|q| d(q, &a)).fold(0.0, f64::max));
        assert!((hausdorff(&a, &b) - brute).abs() < 1e-12);
    }
}
