//! A simple polygon's region triangulated by spade's constrained Delaunay triangulation with
//! refinement (its boundary edges kept whole, so the boundary vertices are the polygon's), and
//! point location in it.

use ffdkit_geom::Vec2;
use ffdkit_geom::knn::KdTree2;
use spade::{
    AngleLimit, ConstrainedDelaunayTriangulation, Point2, PositionInTriangulation,
    RefinementParameters, Triangulation,
};

use crate::untangle::{cross, min_cross, tutte, untangle};

/// Largest triangle area of the refinement, in normalised units (`1/48` squared).
const MAX_TRIANGLE_AREA: f64 = 1.0 / (48.0 * 48.0);
/// Smallest angle the refinement aims for, in degrees.
const MIN_ANGLE_DEG: f64 = 25.0;
/// Steiner points the refinement may add at most.
const MAX_STEINER: usize = 40_000;
/// Nearest triangle centroids examined for a point outside the region.
const NEAREST_CANDIDATES: usize = 12;

/// The triangulated region of a counter-clockwise simple polygon.
pub struct Region {
    cdt: ConstrainedDelaunayTriangulation<Point2<f64>>,
    /// Position of every triangulation vertex.
    pub points: Vec<Vec2>,
    /// Triangles inside the polygon (counter-clockwise), vertex indices.
    pub triangles: Vec<[u32; 3]>,
    /// Vertex index of each vertex of the outer polygon, in its order.
    pub boundary: Vec<usize>,
    /// Spade face index → triangle index (`u32::MAX` for faces outside the region).
    face_to_triangle: Vec<u32>,
    centroids: KdTree2,
}

impl Region {
    /// Triangulates the region bounded by `polygon` (counter-clockwise, distinct vertices).
    /// `None` if an edge cannot be inserted (the polygon crosses itself) or nothing is inside.
    pub fn new(polygon: &[Vec2]) -> Option<Self> {
        Self::with_holes(polygon, &[]).map(|(region, _)| region)
    }

    /// Triangulates the region bounded by `outer` (counter-clockwise) minus the `holes` (each
    /// clockwise, inside `outer`, disjoint), and returns it with the vertex index of every hole
    /// vertex. `None` if a loop crosses itself or another, or nothing is inside.
    pub fn with_holes(outer: &[Vec2], holes: &[Vec<Vec2>]) -> Option<(Self, Vec<Vec<usize>>)> {
        let refined = RefinementParameters::new()
            .with_max_allowed_area(MAX_TRIANGLE_AREA)
            .with_angle_limit(AngleLimit::from_deg(MIN_ANGLE_DEG))
            .with_max_additional_vertices(MAX_STEINER);
        Self::triangulated(outer, holes, refined)
    }

    /// Triangulates the region bounded by `polygon` (as [`Region::new`]) without refinement:
    /// the constrained Delaunay triangulation of its vertices alone, decided by their positions
    /// and not by where the refinement's Steiner points fall (which moves with the rounding).
    pub fn coarse(polygon: &[Vec2]) -> Option<Self> {
        let none = RefinementParameters::new()
            .with_angle_limit(AngleLimit::from_deg(0.0))
            .with_max_additional_vertices(0);
        Self::triangulated(polygon, &[], none).map(|(region, _)| region)
    }

    /// [`Region::with_holes`] with the refinement `refinement` (its outer faces excluded, its
    /// constraint edges kept whole).
    fn triangulated(
        outer: &[Vec2],
        holes: &[Vec<Vec2>],
        refinement: RefinementParameters<f64>,
    ) -> Option<(Self, Vec<Vec<usize>>)> {
        let mut cdt = ConstrainedDelaunayTriangulation::<Point2<f64>>::new();
        let mut loops = Vec::with_capacity(1 + holes.len());
        for (k, l) in std::iter::once(outer)
            .chain(holes.iter().map(|h| h.as_slice()))
            .enumerate()
        {
            let before = cdt.num_vertices();
            let handles: Vec<_> = l
                .iter()
                .map(|p| cdt.insert(Point2::new(p.x, p.y)).ok())
                .collect::<Option<_>>()?;
            // A hole's vertex shared with an earlier loop (or repeated) would make them touch.
            if k > 0 && cdt.num_vertices() != before + l.len() {
                return None;
            }
            loops.push(handles);
        }
        for (l, handles) in loops.iter().enumerate() {
            for k in 0..handles.len() {
                let (a, b) = (handles[k], handles[(k + 1) % handles.len()]);
                let before = cdt.num_constraints();
                if a == b || cdt.try_add_constraint(a, b).is_empty() {
                    return None;
                }
                // A hole's edge through another vertex, or along an edge already inserted,
                // touches another loop.
                if l > 0 && cdt.num_constraints() != before + 1 {
                    return None;
                }
            }
        }
        let result = cdt.refine(refinement.exclude_outer_faces(true).keep_constraint_edges());
        let mut outer = vec![false; cdt.num_all_faces()];
        for f in &result.excluded_faces {
            outer[f.index()] = true;
        }
        let points: Vec<Vec2> = cdt
            .vertices()
            .map(|v| Vec2::new(v.position().x, v.position().y))
            .collect();
        let mut face_to_triangle = vec![u32::MAX; cdt.num_all_faces()];
        let mut triangles = Vec::new();
        for f in cdt.inner_faces() {
            if outer[f.fix().index()] {
                continue;
            }
            face_to_triangle[f.fix().index()] = triangles.len() as u32;
            triangles.push(f.vertices().map(|v| v.fix().index() as u32));
        }
        if triangles.is_empty() {
            return None;
        }
        let centroids = KdTree2::new(
            &triangles
                .iter()
                .map(|t| t.iter().map(|&i| points[i as usize]).sum::<Vec2>() / 3.0)
                .collect::<Vec<_>>(),
        );
        let mut indices = loops
            .into_iter()
            .map(|l| l.iter().map(|h| h.index()).collect::<Vec<usize>>());
        let boundary = indices.next().expect("the outer loop");
        Some((
            Region {
                cdt,
                points,
                triangles,
                boundary,
                face_to_triangle,
                centroids,
            },
            indices.collect(),
        ))
    }

    /// Which vertices are on the polygon.
    pub fn on_boundary(&self) -> Vec<bool> {
        let mut b = vec![false; self.points.len()];
        for &i in &self.boundary {
            b[i] = true;
        }
        b
    }

    /// The triangles as reference shapes (for the untangling).
    pub fn shapes(&self) -> Vec<[Vec2; 3]> {
        self.triangles
            .iter()
            .map(|t| t.map(|i| self.points[i as usize]))
            .collect()
    }

    /// `min_t` of the area of triangle `t` at `image` (a position per vertex) over its area in the
    /// region: positive when every image triangle is positively oriented.
    pub fn min_det(&self, image: &[Vec2]) -> f64 {
        self.triangles
            .iter()
            .map(|t| {
                let [a, b, c] = t.map(|i| image[i as usize]);
                let [p, q, r] = t.map(|i| self.points[i as usize]);
                cross(a, b, c) / cross(p, q, r)
            })
            .fold(f64::INFINITY, f64::min)
    }

    /// Places the vertices of `image` (a position per vertex) that are not `fixed` by the Tutte
    /// embedding, untangled in at most `max_steps` `ε` steps where that folds
    /// ([`crate::untangle`]); returns the untangling's steps (0 when the Tutte embedding was
    /// fold-free) and [`Region::min_det`] of the result.
    pub fn embed(&self, image: &mut [Vec2], fixed: &[bool], max_steps: usize) -> (usize, f64) {
        tutte(image, &self.triangles, fixed);
        let mut steps = 0;
        if min_cross(image, &self.triangles) <= 0.0 {
            steps = untangle(image, &self.triangles, &self.shapes(), fixed, max_steps).steps;
        }
        (steps, self.min_det(image))
    }

    /// Barycentric coordinates of `p` in triangle `t` (unclamped).
    pub fn barycentric(&self, t: usize, p: Vec2) -> [f64; 3] {
        barycentric(self.triangles[t].map(|i| self.points[i as usize]), p)
    }

    /// The triangle containing `p` and `p` itself, or, for `p` outside the region, the nearest
    /// triangle and the nearest point of it.
    pub fn locate(&self, p: Vec2) -> (usize, Vec2) {
        let inner = |f: spade::handles::FixedFaceHandle<spade::handles::InnerTag>| {
            let t = self.face_to_triangle[f.index()];
            (t != u32::MAX).then_some(t as usize)
        };
        let found = match self.cdt.locate(Point2::new(p.x, p.y)) {
            PositionInTriangulation::OnFace(f) => inner(f),
            // On an edge or a vertex: any triangle of the region next to it.
            PositionInTriangulation::OnEdge(e) => {
                let e = self.cdt.directed_edge(e);
                [e, e.rev()]
                    .into_iter()
                    .find_map(|d| d.face().as_inner().and_then(|f| inner(f.fix())))
            }
            PositionInTriangulation::OnVertex(v) => self
                .cdt
                .vertex(v)
                .out_edges()
                .find_map(|d| d.face().as_inner().and_then(|f| inner(f.fix()))),
            _ => None,
        };
        if let Some(t) = found {
            return (t, p);
        }
        self.centroids
            .knn(&p, NEAREST_CANDIDATES)
            .into_iter()
            .map(|(t, _)| {
                let tri = self.triangles[t].map(|i| self.points[i as usize]);
                let q = if barycentric(tri, p).iter().all(|&l| l >= 0.0) {
                    p
                } else {
                    nearest_on_triangle(tri, p)
                };
                (t, q)
            })
            .min_by(|x, y| (p - x.1).norm().total_cmp(&(p - y.1).norm()))
            .expect("the region has triangles")
    }
}

/// Barycentric coordinates of `p` in the triangle `[a, b, c]` (unclamped).
pub fn barycentric([a, b, c]: [Vec2; 3], p: Vec2) -> [f64; 3] {
    let d = cross(a, b, c);
    let l1 = cross(a, p, c) / d;
    let l2 = cross(a, b, p) / d;
    [1.0 - l1 - l2, l1, l2]
}

/// The point of the boundary of triangle `[a, b, c]` nearest to `p`.
fn nearest_on_triangle([a, b, c]: [Vec2; 3], p: Vec2) -> Vec2 {
    let nearest = |u: Vec2, v: Vec2| {
        let e = v - u;
        let s = ((p - u).dot(&e) / e.norm_squared()).clamp(0.0, 1.0);
        u + s * e
    };
    [nearest(a, b), nearest(b, c), nearest(c, a)]
        .into_iter()
        .min_by(|x, y| (p - x).norm().total_cmp(&(p - y).norm()))
        .expect("three edges")
}
