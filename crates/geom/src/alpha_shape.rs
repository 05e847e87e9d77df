//! Boundary loops of the alpha shape (concave hull) of a 2D point set.
//!
//! Following the overlap test of [RS-FFD, Sect. 4.1.1], the shape is the union
//! of the Delaunay triangles [Edelsbrunner et al. 1983] whose circumradius is at most `α`:
//!
//! ```text
//! keep(T) ⇔ R(T) ≤ α,   R(T) = |ab| |bc| |ca| / (4 · area(T))
//! ```
//!
//! Its boundary consists of the edges of exactly one kept triangle. Each is directed with its
//! kept triangle on the left, and the edges are chained into closed loops: outer loops run
//! counter-clockwise, hole loops clockwise, so the sum of [`crate::polygon::winding_number`]
//! over all loops is 1 inside the shape and 0 outside. Where two loops (or two parts of one)
//! touch at a vertex, the chain leaves the vertex through the boundary edge reached first when
//! turning clockwise about it through kept triangles, which keeps each fan of triangles at the
//! vertex on its own loop. `α = ∞` keeps every triangle: the boundary is the convex hull.
//!
//! The triangulation is `spade`'s robust Delaunay triangulation.

use spade::{DelaunayTriangulation, HasPosition, Point2, PositionInTriangulation, Triangulation};

use crate::{GeomError, Vec2};

/// A triangulation vertex remembering the index of the input point it came from.
struct Site {
    position: Point2<f64>,
    index: usize,
}

impl HasPosition for Site {
    type Scalar = f64;
    fn position(&self) -> Point2<f64> {
        self.position
    }
}

/// Boundary loops of the alpha shape of `points`, as indices into `points`.
///
/// - Outer loops are counter-clockwise, hole loops clockwise (see the [module docs](self)).
/// - Exact duplicate points count once, under their lowest index.
/// - A vertex where the shape pinches may appear on two loops, or twice on one loop.
/// - Deterministic order: each loop starts at its lowest index, loops are sorted
///   lexicographically.
/// - Fewer than 3 distinct points, collinear points, or an `α` smaller than every triangle's
///   circumradius give no loops (an empty vector).
///
/// `alpha` is a length in the units of `points`; `f64::INFINITY` gives the convex hull.
///
/// ```
/// use ffdkit_geom::{Vec2, alpha_shape::alpha_shape_boundaries};
/// let square = [Vec2::new(0.0, 0.0), Vec2::new(1.0, 0.0), Vec2::new(1.0, 1.0), Vec2::new(0.0, 1.0)];
/// let loops = alpha_shape_boundaries(&square, 1.0).unwrap();
/// assert_eq!(loops, vec![vec![0, 1, 2, 3]]);
/// assert!(alpha_shape_boundaries(&square, 0.5).unwrap().is_empty()); // R = √2/2 > 0.5
/// ```
///
/// # Errors
/// [`GeomError::NonFinite`] for a NaN or infinite coordinate, [`GeomError::Degenerate`] for
/// `alpha` not positive (or NaN) and for a coordinate outside the range the robust predicates
/// accept (`spade::MIN_ALLOWED_VALUE ≤ |x| ≤ spade::MAX_ALLOWED_VALUE` or `x = 0`; rescale the
/// points).
pub fn alpha_shape_boundaries(points: &[Vec2], alpha: f64) -> Result<Vec<Vec<usize>>, GeomError> {
    Ok(AlphaShape::new(points, alpha)?.boundaries())
}

/// The alpha shape of a 2D point set: its Delaunay triangulation with the triangles of
/// circumradius at most `α` marked kept (see the [module docs](self)), for boundary loops
/// ([`AlphaShape::boundaries`]) and point queries ([`AlphaShape::contains`]).
pub struct AlphaShape {
    tri: DelaunayTriangulation<Site>,
    /// `kept[f]` for every face index (the outer face, index 0, is never kept).
    kept: Vec<bool>,
}

impl AlphaShape {
    /// Triangulates `points` (exact duplicates once, under their lowest index) and marks the
    /// kept triangles. Fewer than 3 distinct points or collinear points give a shape with no
    /// triangle.
    ///
    /// # Errors
    /// As [`alpha_shape_boundaries`].
    pub fn new(points: &[Vec2], alpha: f64) -> Result<AlphaShape, GeomError> {
        if alpha.is_nan() || alpha <= 0.0 {
            return Err(GeomError::Degenerate {
                what: "alpha shape".into(),
                message: format!("alpha = {alpha} must be a positive length (or infinity)"),
            });
        }
        let sites = distinct_sites(points)?;
        let tri: DelaunayTriangulation<Site> = if sites.len() < 3 {
            DelaunayTriangulation::new()
        } else {
            DelaunayTriangulation::bulk_load(sites).map_err(|e| GeomError::Degenerate {
                what: "alpha shape".into(),
                message: format!("Delaunay triangulation failed: {e}"),
            })?
        };
        let mut kept = vec![false; tri.num_all_faces()];
        for face in tri.inner_faces() {
            let [a, b, c] = face.positions().map(|p| Vec2::new(p.x, p.y));
            kept[face.fix().index()] = circumradius_at_most(&a, &b, &c, alpha);
        }
        Ok(AlphaShape { tri, kept })
    }

    /// Whether `p` lies in a kept triangle (closed: a point on a kept triangle's edge or
    /// vertex is inside). Away from the boundary this is the loops' total winding number
    /// ([`crate::polygon::loops_winding_number`] of [`AlphaShape::boundaries`]) being 1; on it
    /// the two may differ. A NaN coordinate is outside.
    ///
    /// ```
    /// use ffdkit_geom::{Vec2, alpha_shape::AlphaShape};
    /// let square = [Vec2::new(0.0, 0.0), Vec2::new(1.0, 0.0), Vec2::new(1.0, 1.0), Vec2::new(0.0, 1.0)];
    /// let shape = AlphaShape::new(&square, 1.0).unwrap();
    /// assert!(shape.contains(&Vec2::new(0.3, 0.6)));
    /// assert!(!shape.contains(&Vec2::new(1.3, 0.6)));
    /// assert!(!AlphaShape::new(&square, 0.5).unwrap().contains(&Vec2::new(0.3, 0.6)));
    /// ```
    pub fn contains(&self, p: &Vec2) -> bool {
        if !(p.x.is_finite() && p.y.is_finite()) || self.tri.num_inner_faces() == 0 {
            return false;
        }
        let kept = |f: spade::handles::FixedFaceHandle<spade::handles::PossiblyOuterTag>| {
            self.kept[f.index()]
        };
        match self.tri.locate(Point2::new(p.x, p.y)) {
            PositionInTriangulation::OnFace(f) => self.kept[f.index()],
            PositionInTriangulation::OnEdge(e) => {
                let e = self.tri.directed_edge(e);
                kept(e.face().fix()) || kept(e.rev().face().fix())
            }
            PositionInTriangulation::OnVertex(v) => {
                self.tri.vertex(v).out_edges().any(|e| kept(e.face().fix()))
            }
            PositionInTriangulation::OutsideOfConvexHull(_)
            | PositionInTriangulation::NoTriangulation => false,
        }
    }

    /// The boundary loops, as [`alpha_shape_boundaries`] returns them.
    pub fn boundaries(&self) -> Vec<Vec<usize>> {
        let tri = &self.tri;
        let is_kept = |e: spade::handles::DirectedEdgeHandle<'_, Site, (), (), ()>| {
            self.kept[e.face().fix().index()]
        };
        let is_boundary = |e| is_kept(e) && !is_kept(e.rev());

        let mut visited = vec![false; tri.num_directed_edges()];
        let mut loops = Vec::new();
        for start in tri.directed_edges() {
            if visited[start.fix().index()] || !is_boundary(start) {
                continue;
            }
            let mut ring = Vec::new();
            let mut e = start;
            while !visited[e.fix().index()] {
                visited[e.fix().index()] = true;
                ring.push(e.from().data().index);
                // Turn clockwise about e.to() through kept triangles to the next boundary edge.
                let mut next = e.next();
                while is_kept(next.rev()) {
                    next = next.cw();
                }
                e = next;
            }
            debug_assert!(e == start, "boundary chain must close on its start edge");
            loops.push(canonical_rotation(ring));
        }
        loops.sort();
        loops
    }
}

/// The loops of [`alpha_shape_boundaries`] as coordinates, in the same order.
///
/// # Errors
/// As [`alpha_shape_boundaries`].
pub fn alpha_shape_polygons(points: &[Vec2], alpha: f64) -> Result<Vec<Vec<Vec2>>, GeomError> {
    let loops = alpha_shape_boundaries(points, alpha)?;
    Ok(loops
        .into_iter()
        .map(|l| l.into_iter().map(|i| points[i]).collect())
        .collect())
}

/// Validates `points` and keeps one [`Site`] per distinct position, with its lowest index.
fn distinct_sites(points: &[Vec2]) -> Result<Vec<Site>, GeomError> {
    for (index, p) in points.iter().enumerate() {
        for &value in p.iter() {
            if !value.is_finite() {
                return Err(GeomError::NonFinite {
                    what: "alpha shape".into(),
                    index,
                    value,
                });
            }
            if spade::validate_coordinate(value).is_err() {
                return Err(GeomError::Degenerate {
                    what: "alpha shape".into(),
                    message: format!(
                        "point {index} has coordinate {value:e}, outside the range the Delaunay \
                         predicates accept; translate or rescale the points"
                    ),
                });
            }
        }
    }
    // Sort by position (−0 taken as +0) then index, so each run of equal positions starts with
    // its lowest index, and keep the first of each run.
    let key = |i: usize| (points[i].x + 0.0, points[i].y + 0.0);
    let mut order: Vec<usize> = (0..points.len()).collect();
    order.sort_by(|&i, &j| {
        let ((xi, yi), (xj, yj)) = (key(i), key(j));
        xi.total_cmp(&xj).then(yi.total_cmp(&yj)).then(i.cmp(&j))
    });
    order.dedup_by(|later, first| key(*later) == key(*first));
    Ok(order
        .into_iter()
        .map(|index| Site {
            position: Point2::new(points[index].x, points[index].y),
            index,
        })
        .collect())
}

/// Whether the circumradius of triangle `(a, b, c)` is at most `alpha`, without roots:
/// `R² = |ab|²|bc|²|ca|² / (4 · ((b − a) × (c − a))²) ≤ α²`.
fn circumradius_at_most(a: &Vec2, b: &Vec2, c: &Vec2, alpha: f64) -> bool {
    if alpha == f64::INFINITY {
        return true;
    }
    let cross = (b - a).perp(&(c - a));
    let lengths2 = (b - a).norm_squared() * (c - b).norm_squared() * (a - c).norm_squared();
    lengths2 <= 4.0 * alpha * alpha * cross * cross
}

/// `ring` rotated to start at (the first occurrence of) its smallest index.
fn canonical_rotation(mut ring: Vec<usize>) -> Vec<usize> {
    let start = (0..ring.len()).min_by_key(|&i| (ring[i], i)).unwrap_or(0);
    ring.rotate_left(start);
    ring
}
