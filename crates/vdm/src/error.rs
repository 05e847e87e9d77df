//! The crate's one error type.

use ffdkit_geom::GeomError;
use ffdkit_spline::SplineError;

/// Everything that can go wrong when building a view-dependent model. Each message is one line
/// that names the offending value and says what to change.
#[derive(Debug, thiserror::Error)]
pub enum VdmError {
    /// A view direction that is not `±x ±y ±z` or three numbers.
    #[error(
        "{which}: cannot read view {text:?}; use +x, -x, +y, -y, +z, -z or three numbers a,b,c"
    )]
    ViewSyntax {
        /// Which view (`view1`, `view2`).
        which: &'static str,
        /// The text given.
        text: String,
    },
    /// A view vector of zero length or with non-finite components.
    #[error("{which}: view vector {value:?} cannot be normalised; give a non-zero finite vector")]
    ZeroView {
        /// Which view.
        which: &'static str,
        /// The vector given.
        value: [f64; 3],
    },
    /// The two views are not orthogonal (and oblique views were not allowed).
    #[error(
        "views are not orthogonal: V1·V2 = {dot:.6} ({angle_deg:.3}° apart); \
         choose orthogonal views or allow oblique views (--allow-oblique)"
    )]
    NotOrthogonal {
        /// Cosine of the angle between the unit views.
        dot: f64,
        /// The angle between them in degrees.
        angle_deg: f64,
    },
    /// The two views are parallel, so they share no image-plane axis.
    #[error(
        "views are parallel (V1·V2 = {dot:.6}); choose two different, ideally orthogonal, views"
    )]
    ParallelViews {
        /// Cosine of the angle between the unit views.
        dot: f64,
    },
    /// Raster resolution outside the supported range.
    #[error(
        "resolution {value} is outside [{min}, {max}]; choose a resolution in that range (default 1024)"
    )]
    Resolution {
        /// The resolution given.
        value: usize,
        /// Smallest allowed.
        min: usize,
        /// Largest allowed.
        max: usize,
    },
    /// Fair-map grid size outside the supported range.
    #[error(
        "grid {value} is outside [{min}, {max}] control points per side; choose one in that range (default 16)"
    )]
    Grid {
        /// The grid size given.
        value: usize,
        /// Smallest allowed (a cubic needs 4).
        min: usize,
        /// Largest allowed.
        max: usize,
    },
    /// Too few constraint samples to describe an outline.
    #[error("samples {value} is below {min}; use at least {min} samples (default 200)")]
    TooFewSamples {
        /// The number given.
        value: usize,
        /// Smallest allowed.
        min: usize,
    },
    /// More constraint samples than the fair-map grid has control points.
    #[error(
        "{samples} samples are more than the {grid}×{grid} grid can take ({capacity} control points); \
         use at most {capacity} samples or a grid of at least {suggested_grid}"
    )]
    TooManySamples {
        /// The number of samples asked for.
        samples: usize,
        /// Grid size (control points per side).
        grid: usize,
        /// Control points of the grid.
        capacity: usize,
        /// A grid size that would take the samples.
        suggested_grid: usize,
    },
    /// Subdivision length parameter of zero.
    #[error(
        "subdivide {value}: must be at least 1 (edges at most 1/N of the bounding-box diagonal)"
    )]
    Subdivide {
        /// The value given.
        value: usize,
    },
    /// Triangle budget outside the supported range.
    #[error(
        "max-triangles {value} is outside [{min}, {max}]; choose a budget in that range (default 0: the default budget)"
    )]
    MaxTriangles {
        /// The budget given.
        value: usize,
        /// Smallest allowed.
        min: usize,
        /// Largest allowed.
        max: usize,
    },
    /// The base's silhouette outline could not be triangulated for the map.
    #[error(
        "{what}: the silhouette outline from V1 could not be triangulated (it crosses itself after \
         simplification); use --map bspline or a higher --resolution"
    )]
    MapDomain {
        /// Which mesh.
        what: String,
    },
    /// A silhouette with no area (empty, flat or edge-on mesh).
    #[error(
        "{what}: silhouette seen from {view} has zero area; choose another view or a solid mesh"
    )]
    ZeroArea {
        /// Which mesh.
        what: String,
        /// The view, as text.
        view: String,
    },
    /// Invalid mesh (empty, NaN vertices, bad indices) or another geometry error.
    #[error(transparent)]
    Geom(#[from] GeomError),
    /// A spline construction or solve failed.
    #[error(transparent)]
    Spline(#[from] SplineError),
}
