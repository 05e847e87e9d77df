//! Exact silhouettes: the union of a mesh's projected triangles as polygons, and the IoU and
//! boundary Hausdorff distance of two such silhouettes.
//!
//! The silhouette of a mesh seen from a view is the union `S = ⋃_t π(t)` of its projected
//! triangles (each oriented counter-clockwise, filled by the non-zero rule). The boolean operations
//! are i_overlay's (exact on its integer snap grid, `2⁻³⁰` of the extent), so
//!
//! ```text
//! IoU(A, B) = |A ∩ B| / (|A| + |B| − |A ∩ B|)
//! ```
//!
//! carries no raster error. This measures the results; the pipeline's silhouettes are rasters.

use ffdkit_geom::Vec2;
use ffdkit_geom::knn::KdTree2;
use i_overlay::core::fill_rule::FillRule;
use i_overlay::core::overlay_rule::OverlayRule;
use i_overlay::float::overlay::FloatOverlay;
use rayon::prelude::*;

use crate::metrics::one_way;

/// A polygon set as i_overlay returns it: shapes, each an outer contour (CCW) then holes (CW).
pub type Shapes = Vec<Vec<Vec<[f64; 2]>>>;

/// Boundary points per diagonal of the framing box when the Hausdorff distance is measured: the
/// distance to a densified polyline is within half a spacing (`1/8192` of the diagonal) of the
/// distance to the polyline.
const HAUSDORFF_SAMPLES_PER_DIAGONAL: f64 = 4096.0;

/// Exact comparison of two silhouettes.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ExactComparison {
    /// `|A ∩ B| / |A ∪ B|`.
    pub iou: f64,
    /// Symmetric Hausdorff distance between the whole boundaries (outer contours and holes of
    /// every part) of A and B, divided by the diagonal of B's bounding box.
    pub hausdorff: f64,
    /// `|A|`.
    pub area_a: f64,
    /// `|B|`.
    pub area_b: f64,
    /// `|A ∩ B|`.
    pub area_ab: f64,
}

/// Twice the area below which a projected triangle is left out, relative to the squared extent of
/// the points: such slivers (edge-on faces, squeezed ones) cover at most `10⁻¹⁰` of the box each,
/// and near-collinear edges by the thousand make i_overlay's segment splitting run away.
const SLIVER: f64 = 1e-10;

/// A projected mesh: plane points and triangles, and, for a mesh cut into pieces, the face of the
/// uncut mesh each triangle is a piece of (a face's pieces consecutive).
#[derive(Debug, Clone, Copy)]
pub struct Projected<'a> {
    /// Plane position of every vertex.
    pub points: &'a [Vec2],
    /// Triangles (either orientation).
    pub triangles: &'a [[u32; 3]],
    /// Per triangle, the face it is a piece of, or `None` for an uncut mesh.
    pub faces: Option<&'a [u32]>,
    /// Whether each face's pieces tile its projection (the images of a subdivision of the face
    /// under a map that is injective as seen): its outline is then the loop of the edges its
    /// pieces do not share (`face_loop`), taken as is; otherwise the pieces are united.
    pub tile: bool,
}

impl<'a> Projected<'a> {
    /// An uncut projected mesh.
    pub fn new(points: &'a [Vec2], triangles: &'a [[u32; 3]]) -> Self {
        Projected {
            points,
            triangles,
            faces: None,
            tile: false,
        }
    }
}

/// Twice the least area of a projected triangle kept, [`SLIVER`] of the points' squared extent.
fn sliver_area(points: &[Vec2]) -> f64 {
    ffdkit_geom::cloud::bounds_of(points).map_or(0.0, |(lo, hi)| SLIVER * (hi - lo).norm_squared())
}

/// The projected triangles `points[t]` as counter-clockwise contours; slivers (twice the area at
/// most `min_cross`, [`sliver_area`], edge-on faces included) are left out, as they cover (next
/// to) nothing.
fn ccw_triangles(points: &[Vec2], triangles: &[[u32; 3]], min_cross: f64) -> Vec<Vec<[f64; 2]>> {
    triangles
        .iter()
        .filter_map(|t| {
            let [a, b, c] = t.map(|i| points[i as usize]);
            let cross = (b - a).perp(&(c - a));
            let q = |p: Vec2| [p.x, p.y];
            if cross > min_cross {
                Some(vec![q(a), q(b), q(c)])
            } else if cross < -min_cross {
                Some(vec![q(a), q(c), q(b)])
            } else {
                None
            }
        })
        .collect()
}

/// Contours whose union (non-zero rule) is the union of the mesh's projected triangles: the
/// triangles, or for a cut mesh each face's outline ([`Projected::tile`], [`face_loop`]) or its
/// pieces united (i_overlay, in parallel), so that the union of all meets a few polygons per
/// face instead of its many pieces (outer contours counter-clockwise and holes clockwise: every
/// point's winding number is the number of faces covering it).
fn contours(mesh: Projected) -> Vec<Vec<[f64; 2]>> {
    let min_cross = sliver_area(mesh.points);
    let Some(faces) = mesh.faces else {
        return ccw_triangles(mesh.points, mesh.triangles, min_cross);
    };
    let groups: Vec<_> = (0..mesh.triangles.len())
        .collect::<Vec<usize>>()
        .chunk_by(|&x, &y| faces[x] == faces[y])
        .map(<[usize]>::to_vec)
        .collect();
    groups
        .par_iter()
        .flat_map_iter(|g| -> Vec<Vec<[f64; 2]>> {
            let pieces: Vec<[u32; 3]> = g.iter().map(|&t| mesh.triangles[t]).collect();
            if mesh.tile
                && let Some(outline) = face_loop(&pieces)
            {
                let c: Vec<Vec2> = outline.iter().map(|&v| mesh.points[v as usize]).collect();
                let twice = (0..c.len())
                    .map(|k| c[k].perp(&c[(k + 1) % c.len()]))
                    .sum::<f64>();
                let mut c: Vec<[f64; 2]> = c.iter().map(|p| [p.x, p.y]).collect();
                if twice < 0.0 {
                    c.reverse();
                }
                return if twice.abs() > min_cross {
                    vec![c]
                } else {
                    Vec::new()
                };
            }
            let triangles = ccw_triangles(mesh.points, &pieces, min_cross);
            if triangles.len() <= 1 {
                return triangles;
            }
            let subj: Vec<&[[f64; 2]]> = triangles.iter().map(Vec::as_slice).collect();
            let clip: Vec<&[[f64; 2]]> = Vec::new();
            FloatOverlay::with_subj_and_clip(&subj, &clip)
                .overlay(OverlayRule::Subject, FillRule::NonZero)
                .into_iter()
                .flatten()
                .collect()
        })
        .collect()
}

/// The outline of a face cut into `pieces` (triangles of the face's orientation whose edges
/// meet edge to edge): the loop of the directed edges whose reverse no other piece has, in order.
/// `None` when they do not make one closed loop (a piece missing, a vertex inside an edge).
fn face_loop(pieces: &[[u32; 3]]) -> Option<Vec<u32>> {
    let mut edges: Vec<(u32, u32)> = pieces
        .iter()
        .flat_map(|t| (0..3).map(move |k| (t[k], t[(k + 1) % 3])))
        .collect();
    edges.sort_unstable();
    let outer: Vec<(u32, u32)> = edges
        .iter()
        .filter(|&&(a, b)| edges.binary_search(&(b, a)).is_err())
        .copied()
        .collect();
    if outer.len() < 3 || outer.windows(2).any(|w| w[0].0 == w[1].0) {
        return None;
    }
    let start = outer[0].0;
    let mut outline = Vec::with_capacity(outer.len());
    let mut at = start;
    for step in 1..=outer.len() {
        outline.push(at);
        let k = outer.binary_search_by_key(&at, |e| e.0).ok()?;
        at = outer[k].1;
        if (at == start) != (step == outer.len()) {
            return None;
        }
    }
    Some(outline)
}

/// Signed area of one contour (counter-clockwise positive).
fn contour_area(c: &[[f64; 2]]) -> f64 {
    let n = c.len();
    0.5 * (0..n)
        .map(|k| {
            let (p, q) = (c[k], c[(k + 1) % n]);
            p[0] * q[1] - q[0] * p[1]
        })
        .sum::<f64>()
}

/// Area of a polygon set: outer contours count positive, holes (clockwise) negative.
fn area(shapes: &Shapes) -> f64 {
    shapes.iter().flatten().map(|c| contour_area(c)).sum()
}

/// Every boundary edge of `shapes` sampled at spacing at most `h` (vertices included), but of
/// contours (parts or holes) thinner than `least` (mean width `2 |area| / perimeter`) or smaller
/// than `least_area`: a pinhole or a crack the boolean operations leave where pieces of faces
/// meet (a few snap-grid units across) is no boundary of the silhouette, and its points, inside
/// the silhouette, would set the Hausdorff distance. With each sample, whether it lies where the
/// boundary runs back along itself less than `least` away: a slit open to the outline, which
/// faces that meet along a line without sharing vertices leave where the snap grid rounds them
/// apart (the parts mapped apart along the chords between their pieces, [`crate::partition`];
/// T-junctions of a mesh). Such a sample need not be near the other boundary, but may be what
/// the other boundary is near ([`compare_projected`]). Edges shorter than `least` (a slit's end)
/// are not sampled.
fn boundary_points(shapes: &Shapes, h: f64, (least, least_area): (f64, f64)) -> Vec<(Vec2, bool)> {
    let perimeter = |c: &[[f64; 2]]| {
        (0..c.len())
            .map(|k| {
                let (p, q) = (c[k], c[(k + 1) % c.len()]);
                (q[0] - p[0]).hypot(q[1] - p[1])
            })
            .sum::<f64>()
    };
    // Each sample with its edge's direction.
    let mut samples: Vec<(Vec2, Vec2)> = Vec::new();
    for c in shapes.iter().flatten().filter(|c| {
        let area = contour_area(c).abs();
        area >= least_area && 2.0 * area >= least * perimeter(c)
    }) {
        for k in 0..c.len() {
            let (p, q) = (c[k], c[(k + 1) % c.len()]);
            let (p, q) = (Vec2::new(p[0], p[1]), Vec2::new(q[0], q[1]));
            if (q - p).norm() < least {
                // Within a crack's width of its neighbours' samples (the end of a slit).
                continue;
            }
            let n = ((q - p).norm() / h).ceil().max(1.0) as usize;
            let d = (q - p) / (q - p).norm();
            samples.extend((0..n).map(|j| (p + (q - p) * (j as f64 / n as f64), d)));
        }
    }
    let points: Vec<Vec2> = samples.iter().map(|s| s.0).collect();
    let tree = KdTree2::new(&points);
    samples
        .par_iter()
        .map(|&(p, d)| {
            let slit = tree.within_unsorted(&p, h).iter().any(|&(j, _)| {
                let (q, e) = samples[j];
                d.dot(&e) < -SLIT_ANTIPARALLEL && d.perp(&(q - p)).abs() < least
            });
            (p, slit)
        })
        .collect()
}

/// `−cos` of the largest angle between two edges that run back along each other in a slit.
const SLIT_ANTIPARALLEL: f64 = 0.9;

/// Mean width, relative to the diagonal of B's box, below which a contour is a crack and not
/// outline ([`compare_projected`]'s Hausdorff distance): the cracks between faces united one at
/// a time are ~10⁻⁹ wide, a pixel at the largest `--resolution` 6·10⁻⁵. Contours smaller than a
/// sliver triangle ([`SLIVER`], relative to the squared diagonal) are pinholes alike.
const CRACK: f64 = 1e-6;

/// The exact silhouette of the projected mesh `(points, triangles)`: the union of its triangles.
pub fn silhouette(points: &[Vec2], triangles: &[[u32; 3]]) -> Shapes {
    let subj = contours(Projected::new(points, triangles));
    let clip: Vec<Vec<[f64; 2]>> = Vec::new();
    FloatOverlay::with_subj_and_clip(&subj, &clip).overlay(OverlayRule::Subject, FillRule::NonZero)
}

/// Compares the silhouettes of the projected meshes A (`a_points`, `a_triangles`) and B exactly.
/// `None` if either covers no area.
pub fn compare_exact(
    a_points: &[Vec2],
    a_triangles: &[[u32; 3]],
    b_points: &[Vec2],
    b_triangles: &[[u32; 3]],
) -> Option<ExactComparison> {
    compare_projected(
        Projected::new(a_points, a_triangles),
        Projected::new(b_points, b_triangles),
    )
}

/// Compares the silhouettes of the projected meshes A and B exactly (a cut mesh's pieces united
/// per face first, [`Projected::faces`]). `None` if either covers no area.
pub fn compare_projected(a: Projected, b: Projected) -> Option<ExactComparison> {
    let (a, b) = (contours(a), contours(b));
    let mut overlay = FloatOverlay::with_subj_and_clip(&a, &b);
    let graph = overlay.build_graph_view(FillRule::NonZero)?;
    let mut buffer = Default::default();
    let sa = graph.extract_shapes(OverlayRule::Subject, &mut buffer);
    let sb = graph.extract_shapes(OverlayRule::Clip, &mut buffer);
    let sab = graph.extract_shapes(OverlayRule::Intersect, &mut buffer);
    let (area_a, area_b, area_ab) = (area(&sa), area(&sb), area(&sab));
    if area_a <= 0.0 || area_b <= 0.0 {
        return None;
    }
    let corners = sb.iter().flatten().flatten();
    let (lo, hi) = corners.fold(
        (Vec2::repeat(f64::INFINITY), Vec2::repeat(f64::NEG_INFINITY)),
        |(lo, hi), p| {
            let p = Vec2::new(p[0], p[1]);
            (lo.inf(&p), hi.sup(&p))
        },
    );
    let diag = (hi - lo).norm();
    let h = diag / HAUSDORFF_SAMPLES_PER_DIAGONAL;
    let least = (CRACK * diag, 0.5 * SLIVER * diag * diag);
    let (pa, pb) = (
        boundary_points(&sa, h, least),
        boundary_points(&sb, h, least),
    );
    // Every sample near the other boundary, but those in slits ([`boundary_points`]).
    let all = |s: &[(Vec2, bool)]| s.iter().map(|x| x.0).collect::<Vec<_>>();
    let outline = |s: &[(Vec2, bool)]| s.iter().filter(|x| !x.1).map(|x| x.0).collect::<Vec<_>>();
    let (all_a, all_b) = (all(&pa), all(&pb));
    if all_a.is_empty() || all_b.is_empty() {
        return None;
    }
    let hausdorff = one_way(&outline(&pa), &all_b).max(one_way(&outline(&pb), &all_a));
    Some(ExactComparison {
        iou: area_ab / (area_a + area_b - area_ab),
        hausdorff: hausdorff / diag,
        area_a,
        area_b,
        area_ab,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use ffdkit_geom::Vec3;
    use ffdkit_geom::primitives::Primitive;
    use std::f64::consts::PI;

    fn square(lo: Vec2, side: f64) -> (Vec<Vec2>, Vec<[u32; 3]>) {
        let p = vec![
            lo,
            lo + Vec2::new(side, 0.0),
            lo + Vec2::new(side, side),
            lo + Vec2::new(0.0, side),
        ];
        // One triangle clockwise: orientation must not matter.
        (p, vec![[0, 1, 2], [0, 3, 2]])
    }

    #[test]
    fn shifted_squares_in_closed_form() {
        let (a, ta) = square(Vec2::new(0.0, 0.0), 1.0);
        let (b, tb) = square(Vec2::new(0.5, 0.25), 1.0);
        let c = compare_exact(&a, &ta, &b, &tb).unwrap();
        // Overlap ½ · ¾ = 3/8, union 2 − 3/8.
        assert!((c.iou - 0.375 / 1.625).abs() < 1e-7, "{}", c.iou);
        assert!((c.area_a - 1.0).abs() < 1e-7 && (c.area_ab - 0.375).abs() < 1e-7);
        // Farthest boundary point from the other boundary: A's corner (0, 0), nearest to B's
        // corner (½, ¼) (and B's corner (3/2, 5/4) to A's (1, 1)); B's diagonal is √2.
        let want = (0.5f64.powi(2) + 0.25f64.powi(2)).sqrt() / 2f64.sqrt();
        assert!(
            (c.hausdorff - want).abs() < 2e-4,
            "{} vs {want}",
            c.hausdorff
        );
    }

    #[test]
    fn overlapping_triangles_count_once_and_holes_count_negative() {
        // The same square twice over is still one square.
        let (a, ta) = square(Vec2::zeros(), 2.0);
        let doubled: Vec<[u32; 3]> = ta.iter().chain(ta.iter()).copied().collect();
        assert!((area(&silhouette(&a, &doubled)) - 4.0).abs() < 1e-7);
        // A torus seen along its axis: the annulus between the polygons of radius R ± r.
        let n = 48;
        let torus = Primitive::Torus.mesh(n).unwrap();
        let pts: Vec<Vec2> = torus.vertices.iter().map(|p| p.xy()).collect();
        let s = silhouette(&pts, &torus.triangles);
        assert_eq!(s.len(), 1, "one part");
        assert_eq!(s[0].len(), 2, "outer contour and one hole");
        let (rmax, rmin) = pts.iter().fold((0.0f64, f64::INFINITY), |(hi, lo), p| {
            (hi.max(p.norm()), lo.min(p.norm()))
        });
        let ngon = |r: f64| 0.5 * n as f64 * r * r * (2.0 * PI / n as f64).sin();
        let want = ngon(rmax) - ngon(rmin);
        assert!(
            (area(&s) - want).abs() < 1e-6 * want,
            "{} vs {want}",
            area(&s)
        );
    }

    #[test]
    fn sphere_against_cube_in_closed_form() {
        // A UV sphere (radius 1, n segments) seen along z is the regular n-gon of circumradius 1,
        // the cube [-1, 1]³ the square of side 2, which contains it: IoU = ngon / 4.
        let n = 64;
        let sphere = Primitive::Sphere.mesh(n).unwrap();
        let cube = Primitive::Cube.mesh(4).unwrap();
        let xy = |m: &ffdkit_geom::TriMesh| m.vertices.iter().map(Vec3::xy).collect::<Vec<_>>();
        let c =
            compare_exact(&xy(&sphere), &sphere.triangles, &xy(&cube), &cube.triangles).unwrap();
        let ngon = 0.5 * n as f64 * (2.0 * PI / n as f64).sin();
        assert!(
            (c.iou - ngon / 4.0).abs() < 1e-7,
            "{} vs {}",
            c.iou,
            ngon / 4.0
        );
        // The square's corner is √2 − 1 from the circle; the diagonal is 2√2.
        let want = (2f64.sqrt() - 1.0) / (2.0 * 2f64.sqrt());
        assert!(
            (c.hausdorff - want).abs() < 2e-4,
            "{} vs {want}",
            c.hausdorff
        );
    }

    /// `got` measures the same silhouette against the same B as `whole`: areas and IoU to
    /// 10⁻⁹, the boundary's Hausdorff distance to 10⁻⁶.
    fn assert_same(got: &ExactComparison, whole: &ExactComparison) {
        assert!((got.area_a - whole.area_a).abs() < 1e-9 * whole.area_a);
        assert!((got.area_ab - whole.area_ab).abs() < 1e-9 * whole.area_ab);
        assert!((got.iou - whole.iou).abs() < 1e-9, "{got:?} {whole:?}");
        assert!(
            (got.hausdorff - whole.hausdorff).abs() < 1e-6,
            "{got:?} {whole:?}"
        );
    }

    #[test]
    fn a_cut_mesh_united_per_face_first_has_the_same_silhouette() {
        // The sphere cut along a grid of cells, seen from +z (every face's pieces one way round)
        // and from +x (pieces of faces seen edge-on both ways round), its points moved by a
        // smooth map (so the pieces of a face are no longer one plane): the union of the pieces
        // united per face first is the union of all the triangles at once.
        use crate::cut::{Cells, cut_along};
        let sphere = Primitive::Sphere.mesh(16).unwrap();
        let uv: Vec<Vec2> = sphere.vertices.iter().map(Vec3::xy).collect();
        let n = 7;
        let points: Vec<Vec2> = (0..=n)
            .flat_map(|j| {
                (0..=n).map(move |i| {
                    Vec2::new(
                        -1.3 + 2.6 * i as f64 / n as f64,
                        -1.2 + 2.5 * j as f64 / n as f64,
                    )
                })
            })
            .collect();
        let id = |i: usize, j: usize| (j * (n + 1) + i) as u32;
        let triangles: Vec<[u32; 3]> = (0..n)
            .flat_map(|j| (0..n).map(move |i| (i, j)))
            .flat_map(|(i, j)| {
                [
                    [id(i, j), id(i + 1, j), id(i + 1, j + 1)],
                    [id(i, j), id(i + 1, j + 1), id(i, j + 1)],
                ]
            })
            .collect();
        let cells = Cells {
            points: &points,
            triangles: &triangles,
        };
        let cut = cut_along(&sphere, &uv, cells, (1e-9, 2e-9), usize::MAX).unwrap();
        assert!(cut.mesh.triangles.len() > 3 * sphere.triangles.len());
        let bent = |p: &Vec3| Vec3::new(p.x + 0.2 * (2.0 * p.y).sin(), p.y, p.z + 0.3 * p.x * p.y);
        for view in [Vec3::xy, Vec3::yz] {
            let seen: Vec<Vec2> = cut.mesh.vertices.iter().map(|p| view(&bent(p))).collect();
            let other: Vec<Vec2> = sphere.vertices.iter().map(|p| view(&(0.9 * p))).collect();
            let b = Projected::new(&other, &sphere.triangles);
            let whole = compare_projected(Projected::new(&seen, &cut.mesh.triangles), b).unwrap();
            let per_face = compare_projected(
                Projected {
                    faces: Some(&cut.faces),
                    ..Projected::new(&seen, &cut.mesh.triangles)
                },
                b,
            )
            .unwrap();
            assert_same(&per_face, &whole);
            assert!(whole.iou > 0.5 && whole.iou < 1.0, "{}", whole.iou);
        }
    }

    #[test]
    fn a_face_loop_is_the_outline_of_its_pieces_or_none() {
        // A quadrilateral face 0-1-2-3 cut at 4 (on edge 1-2) and 5 (inside): fans of the same
        // orientation.
        let pieces = [[0, 1, 5], [1, 4, 5], [4, 2, 5], [2, 3, 5], [3, 0, 5]];
        let outline = face_loop(&pieces).unwrap();
        let start = outline.iter().position(|&v| v == 0).unwrap();
        let turned: Vec<u32> = (0..outline.len())
            .map(|k| outline[(start + k) % outline.len()])
            .collect();
        assert_eq!(turned, [0, 1, 4, 2, 3]);
        // Without a piece the rest is still one polygon, notched: its loop passes the centre.
        let notched = face_loop(&pieces[..4]).unwrap();
        assert_eq!(notched.len(), 6);
        // Without two, the rest meet at the centre only: no single loop.
        assert_eq!(face_loop(&[pieces[0], pieces[2], pieces[4]]), None);
        // A vertex inside an edge (6 on 4-5, split on one side only) is no tiling either.
        assert_eq!(
            face_loop(&[[0, 1, 5], [1, 4, 6], [1, 6, 5], [4, 2, 5]]),
            None
        );
        // Two faces' pieces given as one: two loops, not one.
        assert_eq!(face_loop(&[[0, 1, 2], [3, 4, 5]]), None);
    }

    #[test]
    fn tiled_faces_give_the_union_of_their_pieces() {
        // The sphere cut along rows and fans (the axis map's cells), its points moved along x
        // only by an increasing map: from +z and from +x each face's loop is its pieces' union,
        // so the silhouettes agree with all the triangles united at once, boundary included.
        use crate::cells::{Cells, Segment, cut_along_cells};
        let sphere = Primitive::Sphere.mesh(16).unwrap();
        let rows: Vec<f64> = (0..13).map(|k| -0.9 + 0.15 * k as f64).collect();
        let strips = (1..rows.len())
            .map(|k| {
                vec![Segment {
                    from: Vec2::new(-1.5, rows[k - 1]),
                    to: Vec2::new(1.5, rows[k]),
                    knots: (2 * k - 2, 2 * k + 1),
                }]
            })
            .collect();
        let cells = Cells { rows, strips };
        let (cut, faces) = cut_along_cells(&sphere, |p| p.xy(), &cells, usize::MAX).unwrap();
        let moved = |p: &Vec3| {
            Vec3::new(
                1.5 * p.x + 0.2 * p.x.powi(3) + 0.3 * (3.0 * p.y).sin(),
                p.y,
                p.z,
            )
        };
        for view in [Vec3::xy, Vec3::yz] {
            let seen: Vec<Vec2> = cut.vertices.iter().map(|p| view(&moved(p))).collect();
            let other: Vec<Vec2> = sphere.vertices.iter().map(|p| view(&(0.9 * p))).collect();
            let b = Projected::new(&other, &sphere.triangles);
            let whole = compare_projected(Projected::new(&seen, &cut.triangles), b).unwrap();
            let tiled = Projected {
                faces: Some(&faces),
                tile: true,
                ..Projected::new(&seen, &cut.triangles)
            };
            assert!(contours(tiled).len() <= sphere.triangles.len());
            assert_same(&compare_projected(tiled, b).unwrap(), &whole);
            assert!(whole.iou > 0.3 && whole.iou < 1.0, "{}", whole.iou);
        }
    }

    #[test]
    fn a_pinhole_is_no_boundary() {
        // A unit square whose triangles leave a pinhole (a square 10⁻⁶ across, thinner than
        // CRACK) against the plain square: the same silhouette to the Hausdorff
        // distance, the pinhole's points (0.5 from the outline) left out; a hole 10⁻² across is
        // kept.
        let (b, tb) = square(Vec2::zeros(), 1.0);
        for (side, kept) in [(1e-6, false), (1e-2, true)] {
            let (lo, hi) = (0.5 - 0.5 * side, 0.5 + 0.5 * side);
            let mut a = b.clone();
            a.extend([
                Vec2::new(lo, lo),
                Vec2::new(hi, lo),
                Vec2::new(hi, hi),
                Vec2::new(lo, hi),
            ]);
            // The square around the hole: eight triangles between the outline and the hole.
            let ta: Vec<[u32; 3]> = (0..4u32)
                .flat_map(|k| {
                    let (o0, o1, i0, i1) = (k, (k + 1) % 4, 4 + k, 4 + (k + 1) % 4);
                    [[o0, o1, i1], [o0, i1, i0]]
                })
                .collect();
            let c = compare_exact(&a, &ta, &b, &tb).unwrap();
            assert!((c.iou - (1.0 - side * side)).abs() < 1e-6, "{}", c.iou);
            if kept {
                assert!((c.hausdorff - (0.5 - 0.5 * side) / 2f64.sqrt()).abs() < 1e-3);
            } else {
                assert!(c.hausdorff < 1e-6, "{}", c.hausdorff);
            }
        }
    }

    #[test]
    fn a_slit_open_to_the_outline_is_no_boundary_and_a_notch_is() {
        // Two pieces meeting along x = 1 from y = 0.6 up, `g` apart below: the union of their
        // triangles has a slit 0.6 deep (its outline runs up the slit and back), against the
        // plain rectangle [0, 2] × [0, 1]. A slit 10⁻⁸ wide (below CRACK) is no boundary: the
        // Hausdorff distance is that of the outline, 0; a notch 10⁻² wide is kept (its sides
        // reach 0.5 from the rectangle's outline).
        let rect = |x0: f64, y0: f64, x1: f64, y1: f64, base: u32| {
            (
                vec![
                    Vec2::new(x0, y0),
                    Vec2::new(x1, y0),
                    Vec2::new(x1, y1),
                    Vec2::new(x0, y1),
                ],
                vec![[base, base + 1, base + 2], [base, base + 2, base + 3]],
            )
        };
        let (b, tb) = rect(0.0, 0.0, 2.0, 1.0, 0);
        let diag = 5f64.sqrt();
        for (g, kept) in [(1e-8, false), (1e-2, true)] {
            let (mut a, mut ta) = (Vec::new(), Vec::new());
            for (k, r) in [
                (0.0, 0.0, 1.0, 1.0),
                (1.0 + g, 0.0, 2.0, 0.6),
                (1.0, 0.6, 2.0, 1.0),
            ]
            .into_iter()
            .enumerate()
            {
                let (p, t) = rect(r.0, r.1, r.2, r.3, 4 * k as u32);
                a.extend(p);
                ta.extend(t);
            }
            // The slit is in the union: its outline is longer than the rectangle's by twice
            // its depth.
            let union = silhouette(&a, &ta);
            let outer = &union[0][0];
            let perimeter: f64 = (0..outer.len())
                .map(|k| {
                    let (p, q) = (outer[k], outer[(k + 1) % outer.len()]);
                    (q[0] - p[0]).hypot(q[1] - p[1])
                })
                .sum();
            assert!((perimeter - 7.2).abs() < 0.03, "g = {g}: {perimeter}");
            let c = compare_exact(&a, &ta, &b, &tb).unwrap();
            assert!((c.iou - (1.0 - 0.6 * g / 2.0)).abs() < 1e-6, "{}", c.iou);
            if kept {
                assert!((c.hausdorff - 0.5 / diag).abs() < 1e-3, "{}", c.hausdorff);
            } else {
                assert!(c.hausdorff < 1e-6, "{}", c.hausdorff);
            }
        }
    }

    #[test]
    fn nothing_to_compare_is_none() {
        let (a, ta) = square(Vec2::zeros(), 1.0);
        let flat = vec![Vec2::zeros(), Vec2::new(1.0, 0.0), Vec2::new(2.0, 0.0)];
        assert!(compare_exact(&a, &ta, &flat, &[[0, 1, 2]]).is_none());
    }
}
