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
//! The outlines are each one polygon: the parts of a silhouette, and the target's holes, are
//! joined by thin corridors ([`crate::bridge`]), so every part is mapped and a hole of the target
//! stays a hole. The base's parts are then mapped apart: the target is cut into one piece per
//! part along chords between the images of each corridor's ends, and each part mapped onto its
//! piece ([`crate::partition`]; where a part's map is not fold-free, the joined outline is mapped
//! as one region). The base's holes are closed first by a continuous map `G` ([`crate::fill`]), so
//! the map is `F ∘ G` with `F` the map of the filled region: a corridor across the base's region
//! would tear the map there (the faces across it became curtains through the output). Each hole's
//! disc is sized so that its image under `F` takes [`DISC_AREA_SHARE`] of the target's area
//! (shared among the holes), by fixed-point steps on `F`'s area stretch over the disc. Where `G`
//! cannot be shown injective, the base's holes are joined by corridors as the target's are.
//! Where the untangling cannot make the direct map fold-free (thin features of the target), the
//! map goes through the unit disc instead, `g⁻¹ ∘ f` with `f` and `g` the Tutte embeddings of
//! both regions ([`crate::disc`]): injective by construction, and still boundary-exact. Points
//! outside the domain follow the nearest triangle.

use std::f64::consts::{PI, TAU};

use ffdkit_geom::polygon::{segment_distance, signed_area};
use ffdkit_geom::{TriMesh, Vec2};
use rayon::prelude::*;

use crate::bridge::{Bridged, Join, bridge};
use crate::cut::{Cells, Cut, cut_along};
use crate::disc::DiscEmbedding;
use crate::exact::Shapes;
use crate::fill::{DISC_AREA_SHARE, HoleFill};
use crate::matching::{ArcPolyline, MatchOptions, Normalisation, match_curves};
use crate::partition::{PART_GAP, partition};
use crate::region::Region;

/// Blend `ε` of the uniform parametrisation that makes `φ_ε` strictly increasing.
const PHI_BLEND: f64 = 0.1;
/// `ε` steps of the direct untangling before the map goes through the disc instead (the fold-free
/// direct maps of the real-mesh tests take at most 20).
const DIRECT_STEPS: usize = 24;
/// Distance (normalised units) within which a point is taken as on a vertex or edge of the
/// domain's triangulation in the cut: above the outline simplification (`1e-7`), so that a face
/// poking out of the domain by that much is still covered (with `1e-9`, 8 faces of bunny → ant
/// are cut on their boundary alone, none with this).
const DOMAIN_CUT_TOLERANCE: f64 = 1e-6;
/// The same in disc coordinates: between the rounding of the points' disc coordinates (about
/// `1e-12`: barycentric coordinates in domain triangles of `2.5·10⁻⁴` and more, through the base's
/// embedding) and the embeddings' triangles (longest edges `3.5·10⁻⁴` and more on bunny → ant).
/// Inside the rounding (`1e-14`, as until this round) a point on a cell edge was judged a hair off
/// it, leaving pieces `10⁻⁹` across and slivers `10⁻¹⁰` thin whose images crossed their
/// neighbours' (every one of bunny → ant's 202 new self-intersecting pieces; `1e-10` and `1e-9`
/// also left faces whose pieces did not tile them, cut on their boundary alone); with this none
/// (bunny → jeep 271 → 17 pieces, teapot → airplane 3 301 → 3 166).
const DISC_CUT_TOLERANCE: f64 = 1e-8;
/// How far a point the cut takes as on a vertex or edge of the domain's triangulation (or of
/// `G`'s) is moved onto it to be mapped ([`cut_along`]'s `snap`, normalised units): the rounding
/// of the base's silhouette (i_overlay's grid, `2⁻³⁰` of the extent, which depends on how the
/// mesh is written), not the cut's tolerance. Mapped where it is, a vertex of the airplane written
/// in millimetres at a georeferenced origin and turned, `3·10⁻⁹` from the domain's vertex that
/// is its rounded self, was carried `1.5·10⁻⁴` off the target by `g⁻¹` (a disc triangle
/// `6·10⁻⁷` thin): a cleft along a chord, Hausdorff from V1 0.006 against 0.0001 as shipped.
/// Moved from up to `2·10⁻⁶` (the whole tolerance) instead, vertices moved visibly where the map
/// stretches: knight → dragon 147 → 152 self-intersecting faces, the far teapot → bunny 57 → 63.
/// In the disc every point located is moved (the tolerance there is the rounding's).
const DOMAIN_SNAP: f64 = 1e-8;
/// The domain's (and `G`'s) cut: tolerance and snap.
const DOMAIN_CUT: (f64, f64) = (DOMAIN_CUT_TOLERANCE, DOMAIN_SNAP);

/// Distance (normalised units) within which a C1 vertex and the pre-image of a C2 vertex next to
/// it, on either outline, are taken as one boundary pair of the two vertices ([`correspondence`]),
/// ten times the domain cut's tolerance: kept apart, they left domain and target triangles
/// `2.5·10⁻⁷` across, below that tolerance, whose pieces the cut could not tell apart (the
/// brutalchess knight onto the dragon: 128 → 131 self-intersecting faces, 128 → 128 merged).
/// Both outlines keep every vertex; the correspondence moves by less than this there.
const BOUNDARY_MERGE: f64 = 1e-5;

/// Sides of the polygon whose image measures `F`'s area stretch on a closed hole's disc.
const AREA_RATIO_SIDES: usize = 64;
/// Fixed-point steps that size a closed hole's disc to its share of the target's area.
const DISC_RADIUS_STEPS: usize = 4;

/// The map, its triangulation and how it was made.
pub struct CdtMap {
    /// The map of every piece: one for the base's region (its parts joined by corridors), or
    /// one for each part of the base onto its piece of the target ([`crate::partition`]).
    parts: Vec<PartMap>,
    /// Boundary vertices and their images `(P1, P2)`, every piece's.
    boundary: Vec<(Vec2, Vec2)>,
    /// `min_t det J_t` of the image triangles against the domain triangles, or through the disc
    /// the smaller of both embeddings' (and of `G`'s, with the holes closed), the least over the
    /// pieces (positive: the map is injective).
    pub min_det: f64,
    /// What was done about components and holes, as `warning:` lines.
    pub warnings: Vec<String>,
}

/// The map of one region of the base (a part, or the parts joined) onto its piece of the target.
struct PartMap {
    /// The map `F` of the region, its holes filled, onto the piece.
    filled: Filled,
    /// The region's holes closed first, `G` ([`crate::fill`]; `None` without holes, or where
    /// they were joined by corridors instead): the map is `F ∘ G`.
    fill: Option<HoleFill>,
    /// The domain's bounding box, widened by half of [`PART_GAP`].
    lo: Vec2,
    hi: Vec2,
}

/// The map `F` of a region with no holes (one polygon) onto the target's.
struct Filled {
    /// The region triangulated (normalised C1 coordinates).
    region: Region,
    /// How its interior is mapped.
    how: How,
    /// `min_t det J_t` (as [`CdtMap::min_det`], without `G`).
    min_det: f64,
    /// `ε` steps of the direct untangling (0 when the Tutte embedding was already fold-free).
    untangle_steps: usize,
    /// Boundary vertices and their images `(P1, P2)`.
    boundary: Vec<(Vec2, Vec2)>,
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
        if let Some((k, dk)) = (i + 1..j)
            .map(|k| (k, segment_distance(p[k], a, b)))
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
        let simplify = |l: &[Vec2]| simplify_closed(l, tol);
        let mut b2 = bridge(target, n2, simplify, Join::All)?;
        if Region::new(&b2.polygon).is_none() {
            b2 = bridge(target, n2, simplify, Join::Largest)?;
        }
        // The base's parts each onto its own piece of the target where that is fold-free, else
        // joined by corridors and mapped as one region.
        let joined = bridge(base, n1, simplify, Join::Parts)?;
        let (b1s, parts) = match Self::apart(base, n1, &joined, &b2, &simplify, matching) {
            Some(apart) => apart,
            None => {
                let (b1, part) = PartMap::new(base, n1, &b2, &simplify, matching)?;
                (vec![b1], vec![part])
            }
        };
        let mut warnings = Vec::new();
        let sides = b1s
            .iter()
            .map(|b| (b, "base", "V1"))
            .chain(std::iter::once((&b2, "target", "V2")));
        for (b, what, view) in sides {
            let joined = b.has_corridors() || !b.holes_apart.is_empty();
            if !joined && (b.parts > 1 || b.holes > 0) {
                warnings.push(format!(
                    "warning: the {what}'s silhouette from {view} has {} parts and {} holes that \
                     could not be joined into one outline; only the largest part was mapped, its \
                     holes filled (use a {what} with a one-part silhouette)",
                    b.parts, b.holes
                ));
            }
        }
        let min_det = parts
            .iter()
            .map(PartMap::min_det)
            .fold(f64::INFINITY, f64::min);
        let boundary = parts
            .iter()
            .flat_map(|p| p.filled.boundary.iter().copied())
            .collect();
        Some(CdtMap {
            parts,
            boundary,
            min_det,
            warnings,
        })
    }

    /// Every part of the base (`joined`: its parts spliced by corridors) mapped onto its own
    /// piece of the target `b2` ([`crate::partition`]), with each part's outline; `None` unless
    /// the base has several parts and every part's map is fold-free.
    fn apart(
        base: &Shapes,
        n1: &Normalisation,
        joined: &Bridged,
        b2: &Bridged,
        simplify: &dyn Fn(&[Vec2]) -> Vec<Vec2>,
        matching: &MatchOptions,
    ) -> Option<(Vec<Bridged>, Vec<PartMap>)> {
        if joined.splices.is_empty() || Region::new(&joined.polygon).is_none() {
            return None;
        }
        let st = correspondence(joined, b2, matching);
        partition(joined, b2, &st)?
            .iter()
            .map(|(part, piece)| {
                let (b1, map) =
                    PartMap::new(&vec![base[*part].clone()], n1, piece, simplify, matching)?;
                (map.min_det() > 0.0).then_some((b1, map))
            })
            .collect::<Option<Vec<_>>>()
            .map(|v| v.into_iter().unzip())
    }

    /// Whether the map is injective on the domain (a proof, not a sample): every image triangle
    /// positively oriented, or, through the disc, every triangle of both embeddings (and, with
    /// the base's holes closed, every image triangle of `G`), on every piece.
    pub fn fold_free(&self) -> bool {
        self.min_det > 0.0
    }

    /// Whether the map goes through the disc (the direct untangling left folds), on any piece.
    pub fn is_composite(&self) -> bool {
        self.parts
            .iter()
            .any(|p| matches!(p.filled.how, How::Composite(_)))
    }

    /// `ε` steps of the direct untangling (0 when the Tutte embedding was already fold-free),
    /// the most any piece took.
    pub fn untangle_steps(&self) -> usize {
        self.parts
            .iter()
            .map(|p| p.filled.untangle_steps)
            .max()
            .unwrap_or(0)
    }

    /// Boundary vertices and their images `(P1, P2)` (the domain polygon after simplification
    /// and insertion of C2's vertices' pre-images), every piece's.
    pub fn boundary(&self) -> &[(Vec2, Vec2)] {
        &self.boundary
    }

    /// Holes of the base's silhouette closed by `G` ([`crate::fill`]).
    pub fn holes_closed(&self) -> usize {
        self.parts
            .iter()
            .map(|p| p.fill.as_ref().map_or(0, |g| g.discs.len()))
            .sum()
    }

    /// Parts of the base mapped each onto its own piece of the target (0 when the parts were
    /// joined by corridors, or there is one).
    pub fn parts_apart(&self) -> usize {
        match self.parts.len() {
            1 => 0,
            n => n,
        }
    }

    /// Triangles of the domain's triangulation (and of `G`'s, and of the target's through the
    /// disc), every piece's.
    pub fn triangle_count(&self) -> usize {
        self.parts.iter().map(PartMap::triangle_count).sum()
    }

    /// `mesh` (normalised C1 coordinates `uv` per vertex) cut along the map's kinks, so that the
    /// map is affine on each of its triangles ([`cut_along`]): with the base's holes closed,
    /// first along `G`'s triangulation ([`crate::fill`]); then along the domain's triangulation
    /// (in `G`'s image, where the first cut's pieces are affine images) and, through the disc,
    /// also along the pre-image of the target's embedded triangulation (cut in disc coordinates,
    /// likewise). With the parts mapped apart, each face is cut by the map of the part nearest
    /// its centroid, the new vertices follow the input's part by part, and the cut's `part` names
    /// the part that carries each vertex. The cut's `faces` name `mesh`'s faces, its
    /// `boundary_only` counts every cut's faces cut on their boundary alone, and its `uv` are the
    /// plane coordinates of the last cut, where [`CdtMap::map_cut`] maps them. `None` when the
    /// cut mesh would have more than `max_triangles` triangles.
    pub fn cut_along_kinks(
        &self,
        mesh: &TriMesh,
        uv: &[Vec2],
        max_triangles: usize,
    ) -> Option<Cut> {
        if let [part] = &self.parts[..] {
            return part.cut(mesh, uv, max_triangles);
        }
        let owner: Vec<usize> = mesh
            .triangles
            .par_iter()
            .map(|t| self.part_of(t.iter().map(|&i| uv[i as usize]).sum::<Vec2>() / 3.0))
            .collect();
        let n = mesh.vertices.len();
        let mut all = Cut {
            mesh: TriMesh::new(mesh.vertices.clone(), Vec::new()),
            uv: uv.to_vec(),
            faces: Vec::new(),
            boundary_only: 0,
            part: vec![u32::MAX; n],
        };
        for (k, part) in self.parts.iter().enumerate() {
            let faces: Vec<u32> = (0..mesh.triangles.len() as u32)
                .filter(|&f| owner[f as usize] == k)
                .collect();
            if faces.is_empty() {
                continue;
            }
            // The part's faces over the vertices they use only: each part's cut locates its own.
            let mut local = vec![u32::MAX; n];
            let mut used: Vec<u32> = Vec::new();
            let triangles = faces
                .iter()
                .map(|&f| {
                    mesh.triangles[f as usize].map(|v| {
                        if local[v as usize] == u32::MAX {
                            local[v as usize] = used.len() as u32;
                            used.push(v);
                        }
                        local[v as usize]
                    })
                })
                .collect();
            let vertices = used.iter().map(|&v| mesh.vertices[v as usize]).collect();
            let coords: Vec<Vec2> = used.iter().map(|&v| uv[v as usize]).collect();
            let budget = max_triangles.checked_sub(all.mesh.triangles.len())?;
            let cut = part.cut(&TriMesh::new(vertices, triangles), &coords, budget)?;
            let m = used.len();
            let first_new = all.mesh.vertices.len() as u32;
            let renumber = |v: u32| match used.get(v as usize) {
                Some(&global) => global,
                None => first_new + v - m as u32,
            };
            all.mesh.vertices.extend_from_slice(&cut.mesh.vertices[m..]);
            all.uv.extend_from_slice(&cut.uv[m..]);
            all.part
                .extend(std::iter::repeat_n(k as u32, cut.mesh.vertices.len() - m));
            for (j, &v) in used.iter().enumerate() {
                all.uv[v as usize] = cut.uv[j];
                all.part[v as usize] = k as u32;
            }
            all.mesh
                .triangles
                .extend(cut.mesh.triangles.iter().map(|t| t.map(renumber)));
            all.faces
                .extend(cut.faces.iter().map(|&f| faces[f as usize]));
            all.boundary_only += cut.boundary_only;
        }
        // The input's vertices that no face uses go by where they are.
        for ((q, part), &p) in all.uv.iter_mut().zip(&mut all.part).zip(uv) {
            if *part == u32::MAX {
                let k = self.part_of(p);
                *part = k as u32;
                *q = self.parts[k].cut_coords(p);
            }
        }
        Some(all)
    }

    /// The image of `p` (normalised C1 coordinates) in normalised C2 coordinates, by the map of
    /// the piece whose domain is nearest. Outside the domain: the image of the nearest point `q`
    /// of the nearest triangle, plus `p − q` (bounded, unlike the affine extrapolation, for parts
    /// of the base the map does not cover).
    pub fn map(&self, p: Vec2) -> Vec2 {
        self.parts[self.part_of(p)].map(p)
    }

    /// The image of the point at `d` in the plane of a cut mesh's last cut (its [`Cut::uv`], made
    /// by [`CdtMap::cut_along_kinks`]) by the map of part `part` ([`Cut::part_of`]). Each vertex
    /// is so mapped where the cut located it (on the cell vertex or edge it was taken as on,
    /// within the cut's `snap`), so that a piece, its points in one closed cell of each cut, is
    /// mapped by one affine map. At its own position instead, a point `10⁻⁸` from a vertex of the
    /// target's embedding in the disc was carried up to `1.5·10⁻⁴` off it where `g⁻¹` stretches
    /// most (airplane → bunny written in millimetres at a georeferenced origin, turned: a cleft
    /// along a chord, Hausdorff from V1 0.006); and one outside the domain by a rounding kept
    /// that offset outside the target.
    pub fn map_cut(&self, part: usize, d: Vec2) -> Vec2 {
        self.parts[part].map_cut(d)
    }

    /// The piece whose domain is nearest `p` (among those whose widened box holds it, if any).
    fn part_of(&self, p: Vec2) -> usize {
        if self.parts.len() == 1 {
            return 0;
        }
        let boxed: Vec<usize> = (0..self.parts.len())
            .filter(|&k| {
                let m = &self.parts[k];
                p.x >= m.lo.x && p.y >= m.lo.y && p.x <= m.hi.x && p.y <= m.hi.y
            })
            .collect();
        if let [k] = boxed[..] {
            return k;
        }
        let candidates = if boxed.is_empty() {
            (0..self.parts.len()).collect()
        } else {
            boxed
        };
        candidates
            .into_iter()
            .map(|k| (k, self.parts[k].distance(p)))
            .min_by(|a, b| a.1.total_cmp(&b.1))
            .map_or(0, |(k, _)| k)
    }
}

impl PartMap {
    /// The map of `base`'s region onto the target's outline `b2` (normalised), with the outline
    /// of the base it mapped: the base's parts joined and its holes closed by `G` where that is
    /// shown injective (each hole's disc sized so that its image under `F` takes its share of
    /// the target's area, [`DISC_AREA_SHARE`]); else every loop joined by corridors; else (the
    /// corridors cross an outline) the largest part alone.
    fn new(
        base: &Shapes,
        n1: &Normalisation,
        b2: &Bridged,
        simplify: &dyn Fn(&[Vec2]) -> Vec<Vec2>,
        matching: &MatchOptions,
    ) -> Option<(Bridged, Self)> {
        let triangulates = |b: &Bridged| Region::new(&b.polygon).is_some();
        let filled_of = |b1: &Bridged| Filled::new(b1, b2, &correspondence(b1, b2, matching));
        let (b1, filled, fill) = 'base: {
            let parts = bridge(base, n1, simplify, Join::Parts)?;
            if triangulates(&parts) {
                if parts.holes_apart.is_empty() {
                    let filled = filled_of(&parts)?;
                    break 'base (parts, filled, None);
                }
                if let Some(filled) = filled_of(&parts) {
                    let share =
                        DISC_AREA_SHARE * signed_area(&b2.polygon) / parts.holes_apart.len() as f64;
                    // Radius `r` with `π r² · stretch(r) = share`, by fixed-point steps.
                    let radius = |c: Vec2, most: f64| {
                        let mut r = most;
                        for _ in 0..DISC_RADIUS_STEPS {
                            let stretch = filled.area_ratio(c, r);
                            r = most.min((share / (PI * stretch)).sqrt());
                        }
                        r
                    };
                    if let Some(g) = HoleFill::new(&parts.polygon, &parts.holes_apart, radius) {
                        break 'base (parts, filled, Some(g));
                    }
                }
            }
            let all = bridge(base, n1, simplify, Join::All)?;
            let b1 = if triangulates(&all) {
                all
            } else {
                bridge(base, n1, simplify, Join::Largest)?
            };
            let filled = filled_of(&b1)?;
            (b1, filled, None)
        };
        let domain = fill.as_ref().map_or(&filled.region, HoleFill::region);
        let (lo, hi) = ffdkit_geom::cloud::bounds_of(&domain.points)?;
        let margin = Vec2::repeat(0.5 * PART_GAP);
        let part = PartMap {
            lo: lo - margin,
            hi: hi + margin,
            filled,
            fill,
        };
        Some((b1, part))
    }

    /// `min_t det J_t` of `F` (and of `G`, with the holes closed).
    fn min_det(&self) -> f64 {
        self.fill
            .as_ref()
            .map_or(self.filled.min_det, |g| self.filled.min_det.min(g.min_det))
    }

    /// Distance from `p` to the domain (`G`'s region with the holes closed, else `F`'s).
    fn distance(&self, p: Vec2) -> f64 {
        let domain = self
            .fill
            .as_ref()
            .map_or(&self.filled.region, HoleFill::region);
        (p - domain.locate(p).1).norm()
    }

    /// Triangles of the domain's triangulation (and of `G`'s, and of the target's through the
    /// disc).
    fn triangle_count(&self) -> usize {
        self.filled.region.triangles.len()
            + self.fill.as_ref().map_or(0, HoleFill::triangle_count)
            + match &self.filled.how {
                How::Direct(_) => 0,
                How::Composite(c) => c.target.triangles.len(),
            }
    }

    /// `F(G(p))` (as [`CdtMap::map`]).
    fn map(&self, p: Vec2) -> Vec2 {
        self.filled.map(self.fill.as_ref().map_or(p, |g| g.map(p)))
    }

    /// The coordinates of `p` (normalised C1) in the plane of this piece's last cut: `G(p)`
    /// with the base's holes closed, then, through the disc, its place in the disc.
    fn cut_coords(&self, p: Vec2) -> Vec2 {
        let p = self.fill.as_ref().map_or(p, |g| g.map(p));
        match &self.filled.how {
            How::Direct(_) => p,
            How::Composite(c) => self.filled.in_disc(c, p),
        }
    }

    /// The image of the point at `d` in the plane of this piece's last cut
    /// ([`PartMap::cut_coords`]).
    fn map_cut(&self, d: Vec2) -> Vec2 {
        match &self.filled.how {
            How::Direct(_) => self.filled.map(d),
            How::Composite(c) => c.target_disc.unembed(&c.target, d),
        }
    }

    /// `mesh` cut along this piece's kinks (as [`CdtMap::cut_along_kinks`]).
    fn cut(&self, mesh: &TriMesh, uv: &[Vec2], max_triangles: usize) -> Option<Cut> {
        let closed = match &self.fill {
            Some(g) => {
                let mut cut = cut_along(mesh, uv, g.cells(), DOMAIN_CUT, max_triangles)?;
                cut.uv = cut.uv.par_iter().map(|&p| g.map(p)).collect();
                Some(cut)
            }
            None => None,
        };
        let (mesh, uv) = closed.as_ref().map_or((mesh, uv), |c| (&c.mesh, &c.uv[..]));
        let domain = Cells {
            points: &self.filled.region.points,
            triangles: &self.filled.region.triangles,
        };
        let first = cut_along(mesh, uv, domain, DOMAIN_CUT, max_triangles)?;
        let first = then(closed, first);
        let How::Composite(c) = &self.filled.how else {
            return Some(first);
        };
        let disc: Vec<Vec2> = first
            .uv
            .par_iter()
            .map(|&p| self.filled.in_disc(c, p))
            .collect();
        let target = Cells {
            points: &c.target_disc.disc,
            triangles: &c.target.triangles,
        };
        let second = cut_along(
            &first.mesh,
            &disc,
            target,
            (DISC_CUT_TOLERANCE, 2.0 * DISC_CUT_TOLERANCE),
            max_triangles,
        )?;
        Some(then(Some(first), second))
    }
}

/// The boundary correspondence of `b1` onto `b2` (module documentation): parameter pairs
/// `(s, φ_ε(s))`, `s` increasing in `[0, 1)` over C1's vertices and the pre-images of C2's,
/// `φ_ε(s)` not wrapped; a C1 vertex and a C2 vertex's pre-image next to each other within
/// [`BOUNDARY_MERGE`] as one pair of the two vertices; those whose point on either outline is
/// within `10⁻⁹` of the outline's length of the last one's (or, last, of the first one's) left
/// out.
pub(crate) fn correspondence(
    b1: &Bridged,
    b2: &Bridged,
    matching: &MatchOptions,
) -> Vec<(f64, f64)> {
    let c1 = ArcPolyline::ccw(&b1.polygon);
    let c2 = ArcPolyline::ccw(&b2.polygon);
    let m = match_curves(&c1, &c2, matching);
    let shift = m.eval(0.0);
    let phi = |s: f64| (1.0 - PHI_BLEND) * m.eval(s) + PHI_BLEND * (shift + s);
    // Boundary parameters on C1, each with whether it is a C1 vertex and whether it is the
    // pre-image of a C2 vertex (both where they coincide).
    let mut fractions: Vec<(f64, bool, bool)> = b1
        .vertex_fractions()
        .into_iter()
        .map(|s| (s, true, false))
        .collect();
    for t in b2.vertex_fractions() {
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
        fractions.push((0.5 * (lo + hi), false, true));
    }
    fractions.sort_by(|a, b| a.0.total_cmp(&b.0));
    let mut events: Vec<(f64, bool, bool)> = Vec::with_capacity(fractions.len());
    for f in fractions {
        match events.last_mut() {
            Some(last) if (f.0 - last.0).abs() < 1e-12 => {
                last.1 |= f.1;
                last.2 |= f.2;
            }
            _ => events.push(f),
        }
    }
    // A C1 vertex and a C2 vertex's pre-image next to it (neither also the other kind), within
    // `BOUNDARY_MERGE` on either outline, become one pair of the two vertices.
    let near = |a: f64, b: f64| {
        (b1.at(a) - b1.at(b)).norm() < BOUNDARY_MERGE
            || (b2.at(phi(a)) - b2.at(phi(b))).norm() < BOUNDARY_MERGE
    };
    let mut pairs: Vec<(f64, f64)> = Vec::with_capacity(events.len());
    let mut k = 0;
    while k < events.len() {
        let (s, own, theirs) = events[k];
        match events.get(k + 1) {
            Some(&(s2, own2, theirs2))
                if own != theirs && own2 != theirs2 && own != own2 && near(s, s2) =>
            {
                pairs.push(if own { (s, phi(s2)) } else { (s2, phi(s)) });
                k += 2;
            }
            _ => {
                pairs.push((s, phi(s)));
                k += 1;
            }
        }
    }
    let min_gap = 1e-9 * c1.length().min(c2.length());
    // Both ends distinct, so that either region can be triangulated on its boundary pairs.
    let mut keep: Vec<((f64, f64), (Vec2, Vec2))> = Vec::with_capacity(events.len());
    for (s, t) in pairs {
        let b = (b1.at(s), b2.at(t));
        let distinct = |x: &((f64, f64), (Vec2, Vec2))| {
            (x.1.0 - b.0).norm() > min_gap && (x.1.1 - b.1).norm() > min_gap
        };
        if keep.last().is_none_or(distinct) && (keep.len() < 3 || distinct(&keep[0])) {
            keep.push(((s, t), b));
        }
    }
    keep.into_iter().map(|(st, _)| st).collect()
}

impl Filled {
    /// The map of `b1`'s region onto `b2`'s (module documentation) with the boundary
    /// correspondence `st` ([`correspondence`]). `None` if a region cannot be triangulated.
    fn new(b1: &Bridged, b2: &Bridged, st: &[(f64, f64)]) -> Option<Self> {
        let fractions: Vec<f64> = st.iter().map(|&(s, _)| s).collect();
        let boundary: Vec<(Vec2, Vec2)> = st.iter().map(|&(s, t)| (b1.at(s), b2.at(t))).collect();
        let region = Region::new(&boundary.iter().map(|b| b.0).collect::<Vec<_>>())?;
        let fixed = region.on_boundary();
        // Direct: Tutte from the image's centre, untangled if folded.
        let mut image = region.points.clone();
        let centre = boundary.iter().map(|b| b.1).sum::<Vec2>() / boundary.len() as f64;
        for (p, f) in image.iter_mut().zip(&fixed) {
            if !f {
                *p = centre;
            }
        }
        for (&i, b) in region.boundary.iter().zip(&boundary) {
            image[i] = b.1;
        }
        let (untangle_steps, min_det) = region.embed(&mut image, &fixed, DIRECT_STEPS);
        let (how, min_det) = if min_det > 0.0 {
            (How::Direct(image), min_det)
        } else {
            // Through the disc: both regions embedded with the same boundary angles.
            let target = Region::new(&boundary.iter().map(|b| b.1).collect::<Vec<_>>())?;
            let base_disc = DiscEmbedding::new(&region, &fractions);
            let target_disc = DiscEmbedding::new(&target, &fractions);
            let composite_det = base_disc.min_det.min(target_disc.min_det);
            if composite_det > 0.0 || composite_det > min_det {
                (
                    How::Composite(Box::new(Composite {
                        base_disc,
                        target,
                        target_disc,
                    })),
                    composite_det,
                )
            } else {
                (How::Direct(image), min_det)
            }
        };
        Some(Filled {
            region,
            how,
            min_det,
            untangle_steps,
            boundary,
        })
    }

    /// The place in the disc of `p` (the region's embedding `f`, at the nearest point of the
    /// region).
    fn in_disc(&self, c: &Composite, p: Vec2) -> Vec2 {
        let (t, q) = self.region.locate(p);
        c.base_disc.embed(t, self.region.barycentric(t, q))
    }

    /// `F(p)` (as [`CdtMap::map`], without `G`).
    fn map(&self, p: Vec2) -> Vec2 {
        let (t, q) = self.region.locate(p);
        let l = self.region.barycentric(t, q);
        let image = match &self.how {
            How::Direct(image) => {
                let [a, b, c] = self.region.triangles[t].map(|i| image[i as usize]);
                l[0] * a + l[1] * b + l[2] * c
            }
            How::Composite(c) => c.target_disc.unembed(&c.target, c.base_disc.embed(t, l)),
        };
        image + (p - q)
    }

    /// The area of the image of the circle of radius `r` about `p` over its own (both as
    /// polygons of [`AREA_RATIO_SIDES`] sides): `F`'s mean area stretch on that disc.
    fn area_ratio(&self, p: Vec2, r: f64) -> f64 {
        let circle: Vec<Vec2> = (0..AREA_RATIO_SIDES)
            .map(|k| {
                let a = TAU * k as f64 / AREA_RATIO_SIDES as f64;
                p + r * Vec2::new(a.cos(), a.sin())
            })
            .collect();
        let image: Vec<Vec2> = circle.iter().map(|&q| self.map(q)).collect();
        signed_area(&image) / signed_area(&circle)
    }
}

/// The cut `next` of the mesh `so_far` cut (when there is one), its faces named as `so_far`'s.
fn then(so_far: Option<Cut>, next: Cut) -> Cut {
    match so_far {
        None => next,
        Some(first) => Cut {
            faces: next
                .faces
                .iter()
                .map(|&f| first.faces[f as usize])
                .collect(),
            boundary_only: first.boundary_only + next.boundary_only,
            ..next
        },
    }
}

/// How the interior is mapped.
enum How {
    /// Image position of every vertex of the domain's triangulation.
    Direct(Vec<Vec2>),
    /// `g⁻¹ ∘ f` through the unit disc.
    Composite(Box<Composite>),
}

/// The map through the unit disc: `f` the base region's embedding, `g` the target's.
struct Composite {
    base_disc: DiscEmbedding,
    target: Region,
    target_disc: DiscEmbedding,
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::exact::silhouette;
    use crate::untangle::cross;
    use ffdkit_geom::polygon::signed_area;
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
    fn a_c2_vertex_next_to_a_c1_vertex_makes_one_pair_and_both_outlines_keep_their_vertices() {
        // The unit square with a vertex at the middle of its bottom edge onto the unit square
        // with one 3·10⁻⁶ to the right of it: that vertex goes with the middle vertex, not with
        // its own pre-image next to it, and every vertex of either outline is still a boundary
        // point.
        let norm = Normalisation {
            lo: Vec2::zeros(),
            size: Vec2::new(1.0, 1.0),
        };
        let square = |x: f64| vec![[0.0, 0.0], [x, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]];
        let b1 = bridge(&vec![vec![square(0.5)]], &norm, |l| l.to_vec(), Join::All).unwrap();
        let more = square(0.5 + 3e-6);
        let b2 = bridge(&vec![vec![more]], &norm, |l| l.to_vec(), Join::All).unwrap();
        let st = correspondence(&b1, &b2, &MatchOptions::default());
        let p1: Vec<Vec2> = st.iter().map(|&(s, _)| b1.at(s)).collect();
        let p2: Vec<Vec2> = st.iter().map(|&(_, t)| b2.at(t)).collect();
        let at = |ps: &[Vec2], v: Vec2| ps.iter().position(|p| (p - v).norm() < 1e-12);
        for v in &b1.polygon {
            assert!(at(&p1, *v).is_some(), "C1 vertex {v:?} lost");
        }
        for v in &b2.polygon {
            assert!(at(&p2, *v).is_some(), "C2 vertex {v:?} lost");
        }
        let k = at(&p2, Vec2::new(0.5 + 3e-6, 0.0)).unwrap();
        assert!((p1[k] - Vec2::new(0.5, 0.0)).norm() < 1e-12, "{:?}", p1[k]);
        // No other boundary point of the domain within the merge distance of it.
        let near = p1
            .iter()
            .filter(|p| (*p - p1[k]).norm() < BOUNDARY_MERGE)
            .count();
        assert_eq!(near, 1);
    }

    /// A five-pointed star, radii 1 and 0.4.
    fn star() -> Vec<Vec2> {
        (0..10)
            .map(|k| {
                let a = TAU * k as f64 / 10.0;
                let r = if k % 2 == 0 { 1.0 } else { 0.4 };
                Vec2::new(r * a.cos(), r * a.sin())
            })
            .collect()
    }

    /// The normalisation of `p`'s bounding box.
    fn box_of(p: &[Vec2]) -> Normalisation {
        let (lo, hi) = ffdkit_geom::cloud::bounds_of(p).unwrap();
        Normalisation::of_box(lo, hi)
    }

    #[test]
    fn disc_onto_a_star_is_fold_free_and_its_boundary_is_the_star() {
        let disc: Vec<Vec2> = (0..200)
            .map(|k| {
                let a = TAU * k as f64 / 200.0;
                Vec2::new(a.cos(), a.sin())
            })
            .collect();
        let star = star();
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
                .boundary()
                .iter()
                .map(|(_, p)| (p - q).norm())
                .fold(f64::INFINITY, f64::min);
            assert!(d < 1e-9, "corner {q:?} missed by {d}");
        }
        // The images of the disc's boundary points lie on the star's outline, and the image of
        // the region has the star's area (sum of image triangle areas).
        let on_star = |q: Vec2| ffdkit_geom::polygon::boundary_distance(q, &star_n);
        for p in &disc {
            let q = m.map(n1.apply(*p));
            assert!(on_star(q) < 1e-3, "{p:?} ↦ {q:?}: {} off", on_star(q));
        }
        let image_area: f64 = m.parts[0]
            .filled
            .region
            .triangles
            .iter()
            .map(|t| {
                let [a, b, c] = t.map(|i| m.map(m.parts[0].filled.region.points[i as usize]));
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
    fn two_discs_onto_a_star_are_mapped_apart_onto_pieces_that_tile_it() {
        // Two parts: each onto its own piece of the star, fold-free, the pieces' images adding
        // up to the star but for the gap along the chord between them, and no point of one part
        // carried into the other's piece.
        let circle = |c: Vec2, r: f64| -> Vec<Vec2> {
            (0..120)
                .map(|k| {
                    let a = TAU * k as f64 / 120.0;
                    c + r * Vec2::new(a.cos(), a.sin())
                })
                .collect()
        };
        let (da, db) = (circle(Vec2::zeros(), 1.0), circle(Vec2::new(2.5, 0.3), 0.6));
        let mut base = polygon_shapes(&da);
        base.extend(polygon_shapes(&db));
        let star = star();
        let all: Vec<Vec2> = da.iter().chain(&db).copied().collect();
        let (n1, n2) = (box_of(&all), box_of(&star));
        let m = CdtMap::new(
            &base,
            &n1,
            &polygon_shapes(&star),
            &n2,
            1e-6,
            &MatchOptions::default(),
        )
        .unwrap();
        assert_eq!(m.parts_apart(), 2);
        assert!(m.fold_free(), "min det {}", m.min_det);
        assert!(m.warnings.is_empty(), "{:?}", m.warnings);
        let star_n: Vec<Vec2> = star.iter().map(|&p| n2.apply(p)).collect();
        let image_area: f64 = m
            .parts
            .iter()
            .flat_map(|part| {
                part.filled.region.triangles.iter().map(|t| {
                    let [a, b, c] = t.map(|i| part.map(part.filled.region.points[i as usize]));
                    0.5 * cross(a, b, c)
                })
            })
            .sum();
        // Less the gap along the chord (`partition::CHORD_GAP` each side, a chord under 2 long).
        let gap = signed_area(&star_n) - image_area;
        assert!(
            gap > 0.0 && gap < 4e-7,
            "{image_area} vs {}",
            signed_area(&star_n)
        );
        // Points of each disc (the larger one the root, mapped first) are carried into its own
        // piece (the images of its boundary) and strictly into no other.
        use ffdkit_geom::polygon::{boundary_distance, point_in_polygon};
        let pieces: Vec<Vec<Vec2>> = m
            .parts
            .iter()
            .map(|p| p.filled.boundary.iter().map(|b| b.1).collect())
            .collect();
        for (own, c, r) in [(0, Vec2::zeros(), 1.0), (1, Vec2::new(2.5, 0.3), 0.6)] {
            for k in 0..200 {
                let (a, f) = (2.399 * k as f64, 0.98 * (k as f64 / 200.0).sqrt());
                let p = n1.apply(c + r * f * Vec2::new(a.cos(), a.sin()));
                let q = m.map(p);
                assert_eq!(m.part_of(p), own, "{p:?}");
                let inside = |piece: &[Vec2]| point_in_polygon(&q, piece);
                let on = |piece: &[Vec2]| boundary_distance(q, piece) < 1e-9;
                assert!(inside(&pieces[own]) || on(&pieces[own]), "{p:?} ↦ {q:?}");
                let other = &pieces[1 - own];
                assert!(!inside(other) || on(other), "{p:?} ↦ {q:?}");
            }
        }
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
