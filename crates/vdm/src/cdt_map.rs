//! A fold-free piecewise-linear planar map that carries the base's silhouette region onto the
//! target's exactly: a constrained Delaunay triangulation of the region, its boundary placed on
//! the target outline by the curve matching, its interior by a Tutte embedding untangled where the
//! target is not convex ([`crate::untangle`]).
//!
//! With `φ` the matching's monotone re-parametrisation from arc fraction on C1 to arc fraction on
//! C2 [VDM 2007, Sect. 4.2], made strictly increasing by blending in a tenth of the uniform one,
//! `φ_ε(s) = (1 − ε) φ(s) + ε (φ(0) + s)`, the boundary vertices are C1's vertices (arc
//! fractions `s_i`) together with the pre-images `φ_ε⁻¹(t_j)` of C2's vertices, and each is placed
//! at `C2(φ_ε(s))`. Between two consecutive boundary vertices both images lie on one segment of C2,
//! so the image of the triangulation's boundary *is* C2. The piecewise-linear map is injective
//! when every image triangle is positively oriented, which is checked, not assumed.
//!
//! The map's domain is the largest component of C1's region, holes filled; its image the largest
//! component of C2's, holes filled (warnings say so). Points outside the domain follow the affine
//! map of the nearest triangle.

use ffdkit_geom::Vec2;
use ffdkit_geom::knn::KdTree2;
use ffdkit_geom::polygon::signed_area;
use spade::{
    AngleLimit, ConstrainedDelaunayTriangulation, Point2, PositionInTriangulation,
    RefinementParameters, Triangulation,
};

use crate::exact::Shapes;
use crate::matching::{ArcPolyline, MatchOptions, Normalisation, match_curves};
use crate::untangle::{cross, min_cross, tutte, untangle};

/// Blend `ε` of the uniform parametrisation that makes `φ_ε` strictly increasing.
const PHI_BLEND: f64 = 0.1;
/// Largest triangle area of the domain's triangulation, in normalised units (`1/48` squared).
const MAX_TRIANGLE_AREA: f64 = 1.0 / (48.0 * 48.0);
/// Smallest angle the refinement aims for, in degrees.
const MIN_ANGLE_DEG: f64 = 25.0;
/// Steiner points the refinement may add at most.
const MAX_STEINER: usize = 40_000;
/// Spacing of the boundary sample behind [`CdtMap::boundary_distance`] (normalised units).
const BOUNDARY_SPACING: f64 = 1.0 / 512.0;
/// Nearest triangle centroids examined for a point outside the domain.
const NEAREST_CANDIDATES: usize = 12;

/// The map, its triangulation and how it was made.
pub struct CdtMap {
    cdt: ConstrainedDelaunayTriangulation<Point2<f64>>,
    /// Domain position of every triangulation vertex (normalised C1 coordinates).
    domain: Vec<Vec2>,
    /// Image of every vertex (normalised C2 coordinates).
    image: Vec<Vec2>,
    /// Domain triangles (counter-clockwise), vertex indices.
    triangles: Vec<[u32; 3]>,
    /// Spade face index → triangle index (`u32::MAX` for faces outside the domain).
    face_to_triangle: Vec<u32>,
    centroids: KdTree2,
    /// The domain's boundary sampled every [`BOUNDARY_SPACING`].
    outline: KdTree2,
    /// `min_t det J_t` of the image triangles against the domain triangles.
    pub min_det: f64,
    /// `ε` steps of the untangling (0 when the Tutte embedding was already fold-free).
    pub untangle_steps: usize,
    /// Boundary vertices and their images `(P1, P2)` (the domain polygon after simplification
    /// and insertion of C2's vertices' pre-images).
    pub boundary: Vec<(Vec2, Vec2)>,
    /// What was done about components and holes, as `warning:` lines.
    pub warnings: Vec<String>,
}

/// The largest part's outer contour of `shapes` normalised by `norm`, counter-clockwise, and the
/// numbers of parts and holes.
fn main_contour(shapes: &Shapes, norm: &Normalisation) -> Option<(Vec<Vec2>, usize, usize)> {
    let contour = |c: &Vec<[f64; 2]>| -> Vec<Vec2> {
        c.iter()
            .map(|p| norm.apply(Vec2::new(p[0], p[1])))
            .collect()
    };
    let outer = shapes
        .iter()
        .filter_map(|s| s.first())
        .map(contour)
        .max_by(|a, b| signed_area(a).abs().total_cmp(&signed_area(b).abs()))?;
    let holes = shapes.iter().map(|s| s.len().saturating_sub(1)).sum();
    let mut outer = outer;
    if signed_area(&outer) < 0.0 {
        outer.reverse();
    }
    Some((outer, shapes.len(), holes))
}

/// Douglas–Peucker simplification of the closed polygon `p` to tolerance `tol` (split at the
/// vertex farthest from `p[0]`).
fn simplify_closed(p: &[Vec2], tol: f64) -> Vec<Vec2> {
    if p.len() <= 4 {
        return p.to_vec();
    }
    let far = (1..p.len())
        .max_by(|&a, &b| (p[a] - p[0]).norm().total_cmp(&(p[b] - p[0]).norm()))
        .expect("more than one vertex");
    let mut keep = vec![false; p.len()];
    keep[0] = true;
    keep[far] = true;
    let mut stack = vec![(0, far), (far, p.len())];
    while let Some((i, j)) = stack.pop() {
        let (a, b) = (p[i], p[j % p.len()]);
        let d = |q: Vec2| {
            let e = b - a;
            let l = e.norm_squared();
            let t = if l > 0.0 {
                ((q - a).dot(&e) / l).clamp(0.0, 1.0)
            } else {
                0.0
            };
            (q - a - t * e).norm()
        };
        if let Some((k, dk)) = (i + 1..j)
            .map(|k| (k, d(p[k])))
            .max_by(|x, y| x.1.total_cmp(&y.1))
            && dk > tol
        {
            keep[k] = true;
            stack.push((i, k));
            stack.push((k, j));
        }
    }
    p.iter()
        .zip(&keep)
        .filter(|(_, k)| **k)
        .map(|(q, _)| *q)
        .collect()
}

/// Arc fractions of the vertices of the closed polyline `c` (`c[0]` at 0).
fn vertex_fractions(c: &ArcPolyline) -> Vec<f64> {
    let p = c.points();
    let mut acc = 0.0;
    let mut out = Vec::with_capacity(p.len());
    for k in 0..p.len() {
        out.push(acc / c.length());
        acc += (p[(k + 1) % p.len()] - p[k]).norm();
    }
    out
}

impl CdtMap {
    /// The map of C1's region (`base`, in V1's image plane, normalised by `n1`) onto C2's
    /// (`target`, normalised by `n2`), the outlines simplified to `tol` (normalised units). `None`
    /// if either region is empty or the outline cannot be triangulated.
    pub fn new(
        base: &Shapes,
        n1: &Normalisation,
        target: &Shapes,
        n2: &Normalisation,
        tol: f64,
        matching: &MatchOptions,
    ) -> Option<Self> {
        let (c1, parts1, holes1) = main_contour(base, n1)?;
        let (c2, parts2, holes2) = main_contour(target, n2)?;
        let mut warnings = Vec::new();
        if parts1 > 1 || parts2 > 1 {
            warnings.push(format!(
                "warning: the base's silhouette from V1 has {parts1} parts and the target's {parts2}; \
                 the largest base part was mapped onto the largest target part, the rest follows \
                 the nearest mapped triangle (use meshes with one-part silhouettes for an exact outline)"
            ));
        }
        if holes1 > 0 || holes2 > 0 {
            warnings.push(format!(
                "warning: holes filled in the map ({holes1} in the base's silhouette, {holes2} in \
                 the target's); the output does not show the target's holes"
            ));
        }
        let c1 = ArcPolyline::ccw(&simplify_closed(&c1, tol));
        let c2 = ArcPolyline::ccw(&simplify_closed(&c2, tol));
        let m = match_curves(&c1, &c2, matching);
        let shift = m.eval(0.0);
        let phi = |s: f64| (1.0 - PHI_BLEND) * m.eval(s) + PHI_BLEND * (shift + s);
        // Boundary arc fractions on C1: its vertices and the pre-images of C2's vertices.
        let mut fractions = vertex_fractions(&c1);
        for t in vertex_fractions(&c2) {
            let t = shift + (t - shift).rem_euclid(1.0);
            let (mut lo, mut hi) = (0.0, 1.0);
            for _ in 0..60 {
                let mid = 0.5 * (lo + hi);
                if phi(mid) < t {
                    lo = mid;
                } else {
                    hi = mid;
                }
            }
            fractions.push(0.5 * (lo + hi));
        }
        fractions.sort_by(f64::total_cmp);
        fractions.dedup_by(|a, b| (*a - *b).abs() < 1e-12);
        let min_gap = 1e-9 * c1.length();
        let mut boundary: Vec<(Vec2, Vec2)> = Vec::with_capacity(fractions.len());
        for &s in &fractions {
            let p = c1.at(s);
            if boundary.last().is_none_or(|b| (b.0 - p).norm() > min_gap) {
                boundary.push((p, c2.at(phi(s))));
            }
        }
        if boundary.len() > 3 && (boundary[0].0 - boundary[boundary.len() - 1].0).norm() <= min_gap
        {
            boundary.pop();
        }

        let mut cdt = ConstrainedDelaunayTriangulation::<Point2<f64>>::new();
        let handles: Vec<_> = boundary
            .iter()
            .map(|(p, _)| cdt.insert(Point2::new(p.x, p.y)).ok())
            .collect::<Option<_>>()?;
        for k in 0..handles.len() {
            let (a, b) = (handles[k], handles[(k + 1) % handles.len()]);
            if a != b && cdt.try_add_constraint(a, b).is_empty() {
                return None;
            }
        }
        let result = cdt.refine(
            RefinementParameters::new()
                .exclude_outer_faces(true)
                .keep_constraint_edges()
                .with_max_allowed_area(MAX_TRIANGLE_AREA)
                .with_angle_limit(AngleLimit::from_deg(MIN_ANGLE_DEG))
                .with_max_additional_vertices(MAX_STEINER),
        );
        let mut outer = vec![false; cdt.num_all_faces()];
        for f in &result.excluded_faces {
            outer[f.index()] = true;
        }
        let n = cdt.num_vertices();
        let domain: Vec<Vec2> = cdt
            .vertices()
            .map(|v| Vec2::new(v.position().x, v.position().y))
            .collect();
        let mut image = domain.clone();
        let mut fixed = vec![true; n];
        let mut face_to_triangle = vec![u32::MAX; cdt.num_all_faces()];
        let mut triangles = Vec::new();
        for f in cdt.inner_faces() {
            if outer[f.fix().index()] {
                continue;
            }
            let t = f.vertices().map(|v| v.fix().index() as u32);
            face_to_triangle[f.fix().index()] = triangles.len() as u32;
            triangles.push(t);
            for &v in &t {
                fixed[v as usize] = false;
            }
        }
        if triangles.is_empty() {
            return None;
        }
        for (h, (_, q)) in handles.iter().zip(&boundary) {
            fixed[h.index()] = true;
            image[h.index()] = *q;
        }
        // Start the interior at the image's centre; Tutte, then untangle if folded.
        let centre = boundary.iter().map(|b| b.1).sum::<Vec2>() / boundary.len() as f64;
        for (p, f) in image.iter_mut().zip(&fixed) {
            if !f {
                *p = centre;
            }
        }
        tutte(&mut image, &triangles, &fixed);
        let mut untangle_steps = 0;
        if min_cross(&image, &triangles) <= 0.0 {
            let reference: Vec<[Vec2; 3]> = triangles
                .iter()
                .map(|t| t.map(|i| domain[i as usize]))
                .collect();
            untangle_steps = untangle(&mut image, &triangles, &reference, &fixed).steps;
        }
        let min_det = triangles
            .iter()
            .map(|t| {
                let [a, b, c] = t.map(|i| image[i as usize]);
                let [p, q, r] = t.map(|i| domain[i as usize]);
                cross(a, b, c) / cross(p, q, r)
            })
            .fold(f64::INFINITY, f64::min);
        let centroids = KdTree2::new(
            &triangles
                .iter()
                .map(|t| t.iter().map(|&i| domain[i as usize]).sum::<Vec2>() / 3.0)
                .collect::<Vec<_>>(),
        );
        let mut outline = Vec::new();
        for k in 0..boundary.len() {
            let (a, b) = (boundary[k].0, boundary[(k + 1) % boundary.len()].0);
            let n = ((b - a).norm() / BOUNDARY_SPACING).ceil().max(1.0) as usize;
            outline.extend((0..n).map(|j| a + (b - a) * (j as f64 / n as f64)));
        }
        Some(CdtMap {
            outline: KdTree2::new(&outline),
            cdt,
            domain,
            image,
            triangles,
            face_to_triangle,
            centroids,
            min_det,
            untangle_steps,
            boundary,
            warnings,
        })
    }

    /// Whether every image triangle is positively oriented: the piecewise-linear map is then
    /// injective on the domain (a proof, not a sample).
    pub fn fold_free(&self) -> bool {
        self.min_det > 0.0
    }

    /// Distance from `p` to the domain's boundary, within `BOUNDARY_SPACING`.
    pub fn boundary_distance(&self, p: Vec2) -> f64 {
        self.outline.nearest(&p).1
    }

    /// Triangles of the domain's triangulation.
    pub fn triangle_count(&self) -> usize {
        self.triangles.len()
    }

    /// Barycentric coordinates of `p` in triangle `t` (unclamped).
    fn barycentric(&self, t: usize, p: Vec2) -> [f64; 3] {
        let [a, b, c] = self.triangles[t].map(|i| self.domain[i as usize]);
        let d = cross(a, b, c);
        let l1 = cross(a, p, c) / d;
        let l2 = cross(a, b, p) / d;
        [1.0 - l1 - l2, l1, l2]
    }

    /// The triangle containing `p`, or the nearest one.
    fn locate(&self, p: Vec2) -> usize {
        if let PositionInTriangulation::OnFace(f) = self.cdt.locate(Point2::new(p.x, p.y)) {
            let t = self.face_to_triangle[f.index()];
            if t != u32::MAX {
                return t as usize;
            }
        }
        // Distance outside: the most negative barycentric coordinate's deficit, scaled by size.
        self.centroids
            .knn(&p, NEAREST_CANDIDATES)
            .into_iter()
            .map(|(t, _)| {
                let [a, b, c] = self.triangles[t].map(|i| self.domain[i as usize]);
                let seg = |a: Vec2, b: Vec2| {
                    let e = b - a;
                    let s = ((p - a).dot(&e) / e.norm_squared()).clamp(0.0, 1.0);
                    (p - a - s * e).norm()
                };
                let inside = self.barycentric(t, p).iter().all(|&l| l >= 0.0);
                let d = if inside {
                    0.0
                } else {
                    seg(a, b).min(seg(b, c)).min(seg(c, a))
                };
                (t, d)
            })
            .min_by(|x, y| x.1.total_cmp(&y.1))
            .map(|(t, _)| t)
            .expect("the domain has triangles")
    }

    /// The image of `p` (normalised C1 coordinates) in normalised C2 coordinates. Outside the
    /// domain: the image of the nearest point `q` of the nearest triangle, plus `p − q` (bounded,
    /// unlike the affine extrapolation, for parts of the base the map does not cover).
    pub fn map(&self, p: Vec2) -> Vec2 {
        let t = self.locate(p);
        let l = self.barycentric(t, p);
        let [a, b, c] = self.triangles[t].map(|i| self.image[i as usize]);
        if l.iter().all(|&x| x >= 0.0) {
            return l[0] * a + l[1] * b + l[2] * c;
        }
        let [pa, pb, pc] = self.triangles[t].map(|i| self.domain[i as usize]);
        let nearest = |u: Vec2, v: Vec2| {
            let e = v - u;
            let s = ((p - u).dot(&e) / e.norm_squared()).clamp(0.0, 1.0);
            u + s * e
        };
        let q = [nearest(pa, pb), nearest(pb, pc), nearest(pc, pa)]
            .into_iter()
            .min_by(|x, y| (p - x).norm().total_cmp(&(p - y).norm()))
            .expect("three edges");
        let l = self.barycentric(t, q);
        l[0] * a + l[1] * b + l[2] * c + (p - q)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::exact::silhouette;
    use std::f64::consts::TAU;

    fn polygon_shapes(p: &[Vec2]) -> Shapes {
        // A fan of triangles from the centroid: the union is the (star-shaped) polygon.
        let c = p.iter().sum::<Vec2>() / p.len() as f64;
        let mut pts = vec![c];
        pts.extend_from_slice(p);
        let n = p.len() as u32;
        let tris: Vec<[u32; 3]> = (0..n).map(|k| [0, 1 + k, 1 + (k + 1) % n]).collect();
        silhouette(&pts, &tris)
    }

    #[test]
    fn disc_onto_a_star_is_fold_free_and_its_boundary_is_the_star() {
        let disc: Vec<Vec2> = (0..200)
            .map(|k| {
                let a = TAU * k as f64 / 200.0;
                Vec2::new(a.cos(), a.sin())
            })
            .collect();
        let star: Vec<Vec2> = (0..10)
            .map(|k| {
                let a = TAU * k as f64 / 10.0;
                let r = if k % 2 == 0 { 1.0 } else { 0.4 };
                Vec2::new(r * a.cos(), r * a.sin())
            })
            .collect();
        let box_of = |p: &[Vec2]| {
            let (lo, hi) = ffdkit_geom::cloud::bounds_of(p).unwrap();
            Normalisation::of_box(lo, hi)
        };
        let (n1, n2) = (box_of(&disc), box_of(&star));
        let m = CdtMap::new(
            &polygon_shapes(&disc),
            &n1,
            &polygon_shapes(&star),
            &n2,
            1e-4,
            &MatchOptions::default(),
        )
        .unwrap();
        assert!(m.fold_free(), "min det {}", m.min_det);
        assert!(m.warnings.is_empty());
        // Every star corner is the image of a boundary vertex.
        let star_n: Vec<Vec2> = star.iter().map(|&p| n2.apply(p)).collect();
        for q in &star_n {
            let d = m
                .image
                .iter()
                .map(|p| (p - q).norm())
                .fold(f64::INFINITY, f64::min);
            assert!(d < 1e-9, "corner {q:?} missed by {d}");
        }
        // The images of the disc's boundary points lie on the star's outline, and the image of
        // the region has the star's area (sum of image triangle areas).
        let on_star = |q: Vec2| {
            (0..star_n.len())
                .map(|k| {
                    let (a, b) = (star_n[k], star_n[(k + 1) % star_n.len()]);
                    let e = b - a;
                    let s = ((q - a).dot(&e) / e.norm_squared()).clamp(0.0, 1.0);
                    (q - a - s * e).norm()
                })
                .fold(f64::INFINITY, f64::min)
        };
        for p in &disc {
            let q = m.map(n1.apply(*p));
            assert!(on_star(q) < 1e-3, "{p:?} ↦ {q:?}: {} off", on_star(q));
        }
        let image_area: f64 = m
            .triangles
            .iter()
            .map(|t| {
                let [a, b, c] = t.map(|i| m.image[i as usize]);
                0.5 * cross(a, b, c)
            })
            .sum();
        assert!(
            (image_area - signed_area(&star_n)).abs() < 1e-9,
            "{image_area} vs {}",
            signed_area(&star_n)
        );
    }

    #[test]
    fn simplification_keeps_corners_and_drops_collinear_points() {
        let mut sq = Vec::new();
        for k in 0..40 {
            let t = k as f64 / 10.0;
            sq.push(match k / 10 {
                0 => Vec2::new(t, 0.0),
                1 => Vec2::new(1.0, t - 1.0),
                2 => Vec2::new(3.0 - t, 1.0),
                _ => Vec2::new(0.0, 4.0 - t),
            });
        }
        let s = simplify_closed(&sq, 1e-6);
        assert_eq!(s.len(), 4, "{s:?}");
        assert!((signed_area(&s) - 1.0).abs() < 1e-12);
    }
}
