//! The whole view-dependent-model construction [VDM 2007, Sect. 4] with its options, checks and
//! metrics.

use std::collections::BTreeSet;
use std::fmt;
use std::str::FromStr;
use std::time::Instant;

use ffdkit_geom::primitives::signed_volume;
use ffdkit_geom::raster::Mask;
use ffdkit_geom::self_intersection::self_intersecting_faces;
use ffdkit_geom::{TriMesh, Vec2, Vec3};
use ffdkit_spline::SolvePath;
use serde::{Deserialize, Serialize};

use crate::axis::AxisMap;
use crate::cdt_map::CdtMap;
use crate::cells::cut_along_cells;
use crate::certificate::Printability;
use crate::error::VdmError;
use crate::exact::{Projected, silhouette};
use crate::extrude::{extrude, extrude_each, output_box, subdivide_long_edges};
use crate::fairmap::{FairMap, MAX_GRID, MIN_GRID, Unfolded, capacity};
use crate::follow::follow_map;
use crate::matching::{
    ArcPolyline, MatchOptions, Normalisation, Pair, constraint_pairs, match_curves,
};
use crate::metrics::{Metrics, Seconds, compare};
use crate::silhouette::{
    MAX_RESOLUTION, MIN_RESOLUTION, Silhouette, extract, fit_outline, seen_flat,
};
use crate::view::{Shear, ViewFrame, ViewPair};

/// How vertices may move.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Mode {
    /// The paper's fair planar map: vertices move anywhere in V1's image plane.
    Free,
    /// Vertices move only along V2, keeping V2's silhouette exactly ([`crate::axis`]).
    Axis,
}

impl fmt::Display for Mode {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            Mode::Free => "free",
            Mode::Axis => "axis",
        })
    }
}

impl FromStr for Mode {
    type Err = String;

    fn from_str(s: &str) -> Result<Self, String> {
        match s {
            "free" => Ok(Mode::Free),
            "axis" => Ok(Mode::Axis),
            _ => Err(format!("unknown mode {s:?}; use free or axis")),
        }
    }
}

/// Which planar map free mode uses.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum MapKind {
    /// A triangulation of the base's silhouette region whose boundary lands on the target's
    /// outline, untangled to be fold-free ([`crate::cdt_map`]).
    Cdt,
    /// The paper's fair B-spline map interpolating sampled constraint pairs [VDM 2007, Eq. 4–5].
    Bspline,
}

impl fmt::Display for MapKind {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            MapKind::Cdt => "cdt",
            MapKind::Bspline => "bspline",
        })
    }
}

impl FromStr for MapKind {
    type Err = String;

    fn from_str(s: &str) -> Result<Self, String> {
        match s {
            "cdt" => Ok(MapKind::Cdt),
            "bspline" => Ok(MapKind::Bspline),
            _ => Err(format!("unknown map {s:?}; use cdt or bspline")),
        }
    }
}

/// Triangle budget of the cut along the triangulated map's kinks, or the axis map's cells, when
/// [`VdmOptions::max_triangles`] is 0. Through the disc the cut is then kept only where its trial
/// (the self-intersections of the cut base and of its image, and of the uncut base and its image)
/// finds no more of the base's faces intersecting than uncut. Tried within 250 000 triangles until
/// this round, the Stanford dragon's cuts (434 k triangles onto the jeep, 488 k onto the
/// knight) and a 50 k-triangle sphere's (514 k onto the ant, 576 k onto the bunny) were never
/// tried and the outputs stayed uncut (IoU from V1 0.854, 0.977, 0.932, 0.994); now they are
/// kept (1.000, 0.999, 1.000, 1.000, with fewer of the base's faces intersecting), in 7–17 s a
/// run on the 2-core machine.
pub const DEFAULT_CUT_BUDGET: usize = 1_000_000;

/// Accepted range of [`VdmOptions::max_triangles`].
pub const MAX_TRIANGLES_RANGE: (usize, usize) = (0, 20_000_000);

/// Smallest number of constraint samples.
pub const MIN_SAMPLES: usize = 8;

/// Parameters of [`build`].
#[derive(Debug, Clone, PartialEq)]
pub struct VdmOptions {
    /// Raster resolution, pixels per side (`[64, 16384]`, default 1024).
    pub resolution: usize,
    /// Fair-map control grid per side (default 16).
    pub grid: usize,
    /// Constraint samples `f` along the outlines (default 200).
    pub samples: usize,
    /// Free or axis-restricted.
    pub mode: Mode,
    /// The planar map of free mode (default [`MapKind::Cdt`]).
    pub map: MapKind,
    /// Triangle budget ([`MAX_TRIANGLES_RANGE`]) of the cut along the triangulated map's kinks
    /// ([`CdtMap::cut_along_kinks`]; 0, the default: [`DEFAULT_CUT_BUDGET`], and through the
    /// disc the cut kept only where no more of the base's faces intersect than uncut) or along the
    /// axis map's cells ([`cut_along_cells`]; 0: [`DEFAULT_CUT_BUDGET`]), or of the fair map's
    /// error-driven refinement ([`follow_map`]; 0: none).
    pub max_triangles: usize,
    /// Split edges longer than `1/N` of the base's bounding-box diagonal first.
    pub subdivide: Option<usize>,
    /// Accept views that are not orthogonal (sheared to orthogonal ones and back).
    pub allow_oblique: bool,
    /// Thin-plate weights `(ν1, ν2, ν3)` (default `(1, 2, 1)`).
    pub nu: [f64; 3],
    /// Control points of the periodic outline splines (default 128).
    pub outline_ctrl: usize,
    /// Curve-matching parameters.
    pub matching: MatchOptions,
}

impl Default for VdmOptions {
    fn default() -> Self {
        VdmOptions {
            resolution: 1024,
            grid: 16,
            samples: 200,
            mode: Mode::Free,
            map: MapKind::Cdt,
            max_triangles: 0,
            subdivide: None,
            allow_oblique: false,
            nu: [1.0, 2.0, 1.0],
            outline_ctrl: 128,
            matching: MatchOptions::default(),
        }
    }
}

impl VdmOptions {
    /// Checks the ranges of the numeric options (before any work is done).
    pub fn validate(&self) -> Result<(), VdmError> {
        if !(MIN_RESOLUTION..=MAX_RESOLUTION).contains(&self.resolution) {
            return Err(VdmError::Resolution {
                value: self.resolution,
                min: MIN_RESOLUTION,
                max: MAX_RESOLUTION,
            });
        }
        if !(MIN_GRID..=MAX_GRID).contains(&self.grid) {
            return Err(VdmError::Grid {
                value: self.grid,
                min: MIN_GRID,
                max: MAX_GRID,
            });
        }
        if self.samples < MIN_SAMPLES {
            return Err(VdmError::TooFewSamples {
                value: self.samples,
                min: MIN_SAMPLES,
            });
        }
        let cells = self.grid * self.grid;
        if self.samples > cells {
            let suggested_grid = (self.samples as f64).sqrt().ceil() as usize;
            return Err(VdmError::TooManySamples {
                samples: self.samples,
                grid: self.grid,
                capacity: cells,
                suggested_grid,
            });
        }
        let (lo, hi) = MAX_TRIANGLES_RANGE;
        if !(lo..=hi).contains(&self.max_triangles) {
            return Err(VdmError::MaxTriangles {
                value: self.max_triangles,
                min: lo,
                max: hi,
            });
        }
        if self.subdivide == Some(0) {
            return Err(VdmError::Subdivide { value: 0 });
        }
        Ok(())
    }
}

/// The silhouettes of a run, as coverage rasters (for pictures).
#[derive(Debug, Clone)]
pub struct SilhouetteImages {
    /// The base seen from V1.
    pub base_view1: Mask,
    /// The target seen from V2.
    pub target_view2: Mask,
    /// The output seen from V1 (on the grid it was compared with the target on).
    pub output_view1: Mask,
    /// The output seen from V2 (on the grid it was compared with the original on).
    pub output_view2: Mask,
}

/// What [`build`] returns.
#[derive(Debug, Clone)]
pub struct VdmResult {
    /// The view-dependent model.
    pub mesh: TriMesh,
    /// Its measurements.
    pub metrics: Metrics,
    /// Constraint pairs `(P1_k, P2_k)` in normalised coordinates (free mode: the fair map's
    /// samples, or the triangulated map's boundary vertices; empty in axis mode).
    pub constraints: Vec<Pair>,
    /// What was done about parts and holes the map could not carry, as `warning:` lines.
    pub warnings: Vec<String>,
    /// The four silhouettes.
    pub images: SilhouetteImages,
}

/// Builds the view-dependent model of `base` seen from `view1` looking like `target` seen from
/// `view2` (while `base` still looks like itself from `view2`): silhouettes, then the planar map —
/// the triangulated fold-free map or the fair B-spline map (free mode), or the row map (axis mode)
/// — extruded along V1, the mesh first cut along the triangulated map's kinks (or refined where
/// the fair map bends its edges), and metrics.
/// Oblique views are first sheared to orthogonal ones ([`Shear`]) and the result sheared back.
pub fn build(
    base: &TriMesh,
    target: &TriMesh,
    view1: Vec3,
    view2: Vec3,
    opts: &VdmOptions,
) -> Result<VdmResult, VdmError> {
    // Both meshes about their boxes' centres, the output moved back: at a georeferenced origin
    // (5·10⁸ mm) a view not along an axis rounds projected coordinates by ~10⁻⁹ of the model, the
    // cut's tolerance, and the result drifted (bunny → teapot rotated 30°: Hausdorff 10⁻⁴ → 0.013).
    let centre = |m: &TriMesh| m.bounds().map_or(Vec3::zeros(), |(lo, hi)| 0.5 * (lo + hi));
    let about = |m: &TriMesh, c: Vec3| {
        TriMesh::new(
            m.vertices.iter().map(|p| p - c).collect(),
            m.triangles.clone(),
        )
    };
    let c = centre(base);
    let mut result = build_centred(
        &about(base, c),
        &about(target, centre(target)),
        view1,
        view2,
        opts,
    )?;
    result.mesh.vertices.iter_mut().for_each(|p| *p += c);
    Ok(result)
}

/// [`build`] of meshes near the origin.
fn build_centred(
    base: &TriMesh,
    target: &TriMesh,
    view1: Vec3,
    view2: Vec3,
    opts: &VdmOptions,
) -> Result<VdmResult, VdmError> {
    let start = Instant::now();
    let mut seconds = Seconds::default();
    opts.validate()?;
    base.validate("base mesh")?;
    target.validate("target mesh")?;
    let pair = ViewPair::new(view1, view2, opts.allow_oblique)?;
    let shear = Shear::between(&pair);
    // Work on orthogonal views: V1 and V2's component orthogonal to V1.
    let work = ViewPair::new(view1, shear.orthogonal_view2(), false)?;
    let (v1, v2) = (work.v1, work.v2);
    let (base, target_w) = (shear.apply(base), shear.apply(target));
    if seen_flat(&base, &v2) {
        // The output's view from V2 is measured against the base's: refused before any work,
        // under the base's name (it was the output's, after the map).
        return Err(VdmError::ZeroArea {
            what: "base mesh".to_string(),
            view: v2.to_string(),
        });
    }
    let mut warnings = Vec::new();

    let t = Instant::now();
    let base = match opts.subdivide {
        Some(n) => {
            let (lo, hi) = base.bounds().expect("validated mesh has vertices");
            subdivide_long_edges(&base, (hi - lo).norm() / n as f64)
        }
        None => base,
    };
    seconds.subdivide = t.elapsed().as_secs_f64();

    let t = Instant::now();
    let s1 = extract(&base, &v1, opts.resolution, "base mesh")?;
    let s2 = extract(&target_w, &v2, opts.resolution, "target mesh")?;
    let (n1, n2) = (
        Normalisation::of_box(s1.bounds.0, s1.bounds.1),
        Normalisation::of_box(s2.bounds.0, s2.bounds.1),
    );
    // The target as seen from the given V2 (the shear stretches its image horizontally): its
    // aspect ratio sets the output box, its box the normalisation of the metrics.
    let s2_given = if pair.is_orthogonal() {
        None
    } else {
        Some(extract(target, &pair.v2, opts.resolution, "target mesh")?)
    };
    let given = s2_given.as_ref().unwrap_or(&s2);
    let out_box = output_box(s1.bounds, given.bounds);
    let n2_given = Normalisation::of_box(given.bounds.0, given.bounds.1);
    seconds.silhouettes = t.elapsed().as_secs_f64();
    let exact = |m: &TriMesh, v: &ViewFrame| {
        let points: Vec<Vec2> = m.vertices.iter().map(|p| v.project(p)).collect();
        silhouette(&points, &m.triangles)
    };

    // The cut base's pieces' faces, and whether the map was exact on them from V1, for the metrics' unions.
    // Self-intersecting faces of the (cut) base and the output where the cut's trial found them.
    let mut counted: Option<(Vec<usize>, Vec<usize>)> = None;
    let (mesh, base, planar, pieces) = match (opts.mode, opts.map) {
        (Mode::Free, MapKind::Cdt) => {
            let t = Instant::now();
            let cm = CdtMap::new(
                &exact(&base, &v1),
                &n1,
                &exact(&target_w, &v2),
                &n2,
                OUTLINE_TOLERANCE,
                &opts.matching,
            )
            .ok_or_else(|| VdmError::MapDomain {
                what: "base mesh".to_string(),
            })?;
            warnings.extend(cm.warnings.iter().cloned());
            if !cm.fold_free() {
                warnings.push(format!(
                    "warning: the untangling left folded map triangles (min det {:.3e}); the \
                     output may fold over near the outline: try --map bspline or --mode axis",
                    cm.min_det
                ));
            }
            seconds.fair_map = t.elapsed().as_secs_f64();
            let t = Instant::now();
            // Cut the mesh along the map's kinks, so that the output is the exact image: by
            // default for the direct map. Through the disc the cut still adds self-intersections
            // on some meshes (README, "Results on real meshes"), so by default it is kept only
            // where it leaves no more of the base's faces intersecting than the uncut output
            // does; `--max-triangles` keeps it in any case.
            let on_trial = opts.max_triangles == 0 && cm.is_composite();
            let budget = match opts.max_triangles {
                0 => DEFAULT_CUT_BUDGET,
                n => n,
            };
            let uv: Vec<Vec2> = base
                .vertices
                .iter()
                .map(|p| n1.apply(v1.project(p)))
                .collect();
            // The cut mesh's vertices each by the map that carries it, where the cut located it
            // (`CdtMap::map_cut`); the uncut mesh's at their own places.
            let cut_out = |cut: &crate::cut::Cut| {
                extrude_each(&cut.mesh, &v1, |k, _| {
                    out_box.invert(cm.map_cut(cut.part_of(k), cut.uv[k]))
                })
            };
            let uncut_out = |m: &TriMesh| extrude(m, &v1, |p| out_box.invert(cm.map(n1.apply(p))));
            // The trial: the base's faces that intersect only after the map, cut (a face counts
            // when one of its pieces does) and uncut; the output kept and both meshes' counts.
            let trial = |cut: &crate::cut::Cut| {
                let added = |before: &[usize], after: &[usize], face: &dyn Fn(usize) -> u32| {
                    let before: BTreeSet<u32> = before.iter().map(|&t| face(t)).collect();
                    let after: BTreeSet<u32> = after.iter().map(|&t| face(t)).collect();
                    after.difference(&before).count()
                };
                let cut_moved = cut_out(cut);
                let (cut_before, cut_after) = (
                    self_intersecting_faces(&cut.mesh),
                    self_intersecting_faces(&cut_moved),
                );
                let uncut_moved = uncut_out(&base);
                let (before, after) = (
                    self_intersecting_faces(&base),
                    self_intersecting_faces(&uncut_moved),
                );
                let piece_of = |t: usize| cut.faces[t];
                let itself = |t: usize| t as u32;
                if added(&cut_before, &cut_after, &piece_of) <= added(&before, &after, &itself) {
                    Ok((cut_moved, (cut_before, cut_after)))
                } else {
                    Err((uncut_moved, (before, after)))
                }
            };
            let mut moved = None;
            let (base, pieces) = match cm.cut_along_kinks(&base, &uv, budget) {
                Some(cut) if !on_trial => {
                    moved = Some(cut_out(&cut));
                    (cut.mesh, Some(cut.faces))
                }
                Some(cut) => match trial(&cut) {
                    Ok((mesh, counts)) => {
                        (moved, counted) = (Some(mesh), Some(counts));
                        (cut.mesh, Some(cut.faces))
                    }
                    Err((mesh, counts)) => {
                        (moved, counted) = (Some(mesh), Some(counts));
                        (base, None)
                    }
                },
                None if !on_trial => {
                    warnings.push(format!(
                        "warning: cutting the mesh along the map's kinks needs more than {budget} \
                         triangles, so it was not cut and the output may intersect itself: raise \
                         --max-triangles"
                    ));
                    (base, None)
                }
                _ => (base, None),
            };
            seconds.subdivide += t.elapsed().as_secs_f64();
            let t = Instant::now();
            let mesh = moved.unwrap_or_else(|| uncut_out(&base));
            seconds.deform = t.elapsed().as_secs_f64();

            let residual = cm
                .boundary()
                .iter()
                .map(|(p, q)| (cm.map(*p) - q).norm())
                .fold(0.0, f64::max);
            let planar = Planar {
                constraints: cm.boundary().to_vec(),
                residual,
                folds: !cm.fold_free(),
                min_det: cm.min_det,
                min_det_domain: cm.min_det,
                solver: format!(
                    "cdt: {} triangles, {} untangling steps{}{}{}",
                    cm.triangle_count(),
                    cm.untangle_steps(),
                    if cm.is_composite() {
                        ", through the disc"
                    } else {
                        ""
                    },
                    match cm.holes_closed() {
                        0 => String::new(),
                        1 => ", 1 hole closed".to_string(),
                        n => format!(", {n} holes closed"),
                    },
                    match cm.parts_apart() {
                        0 => String::new(),
                        n => format!(", {n} parts mapped apart"),
                    }
                ),
                capacity: cm.boundary().len(),
                split_rows: Vec::new(),
            };
            // The map is affine on the pieces and injective, directly or through the disc (both
            // embeddings' triangles positive): their images tile each face's image from V1, and
            // a face whose pieces' outer edges make no single loop is united instead (README).
            let exact_v1 = cm.fold_free();
            (mesh, base, planar, pieces.map(|f| (f, exact_v1)))
        }
        (Mode::Free, MapKind::Bspline) => {
            let t = Instant::now();
            let c1 = dense_outline(&s1, &n1, opts.outline_ctrl)?;
            let c2 = dense_outline(&s2, &n2, opts.outline_ctrl)?;
            let m = match_curves(&c1, &c2, &opts.matching);
            let pairs = constraint_pairs(&c1, &c2, &m, opts.samples);
            seconds.matching = t.elapsed().as_secs_f64();
            let t = Instant::now();
            let capacity = capacity(opts.grid, &pairs.iter().map(|p| p.0).collect::<Vec<_>>())?;
            let interior = interior_sample(&s1, &n1);
            let Unfolded {
                map: fm,
                pairs: used,
                min_det,
            } = FairMap::solve_without_folds(&pairs, opts.grid, opts.nu, &interior)?;
            // Measured on every requested pair, also those the thinning left out.
            let mut where_mesh = interior.clone();
            where_mesh.extend(base.vertices.iter().map(|p| n1.apply(v1.project(p))));
            let proven = fm.proven_fold_free(&where_mesh);
            let residual = pairs
                .iter()
                .map(|(p, q)| (fm.map(*p) - q).norm())
                .fold(0.0, f64::max);
            seconds.fair_map = t.elapsed().as_secs_f64();
            let t = Instant::now();
            // Split edges whose image deviates from the map's by more than half a pixel (a
            // pixel-scale tolerance in normalised units), anywhere on the mesh ([`follow_map`];
            // none at the default budget).
            let base = follow_map(
                &base,
                opts.max_triangles.max(base.triangles.len()),
                0.5 / opts.resolution as f64,
                |p| n1.apply(v1.project(p)),
                |p| fm.map(p),
            );
            seconds.subdivide += t.elapsed().as_secs_f64();
            let t = Instant::now();
            let mesh = extrude(&base, &v1, |p| out_box.invert(fm.map(n1.apply(p))));
            seconds.deform = t.elapsed().as_secs_f64();
            let solver = match &fm.path {
                SolvePath::Kkt => "kkt".to_string(),
                SolvePath::LeastSquares { reason, .. } => format!("least-squares: {reason}"),
            };
            let planar = Planar {
                constraints: used,
                residual,
                folds: !proven,
                min_det,
                min_det_domain: fm.min_jacobian.0,
                solver,
                capacity,
                split_rows: Vec::new(),
            };
            (mesh, base, planar, None)
        }
        (Mode::Axis, _) => {
            let t = Instant::now();
            let map = AxisMap::new(
                (&exact(&base, &v1), n1),
                (&exact(&target_w, &v2), n2),
                out_box,
                opts.resolution,
            );
            seconds.matching = t.elapsed().as_secs_f64();
            let t = Instant::now();
            // Split the triangles along the map's cells: the output is then the exact image.
            let budget = match opts.max_triangles {
                0 => DEFAULT_CUT_BUDGET,
                n => n,
            };
            let (base, pieces) =
                match cut_along_cells(&base, |p| v1.project(p), &map.cells(), budget) {
                    Some((cut, faces)) => (cut, Some((faces, true))),
                    None => {
                        warnings.push(format!(
                            "warning: cutting the mesh along the axis map's cells needs more than \
                         {budget} triangles, so it was not cut and the output may intersect \
                         itself: raise --max-triangles"
                        ));
                        (base, None)
                    }
                };
            seconds.subdivide += t.elapsed().as_secs_f64();
            let t = Instant::now();
            let mesh = extrude(&base, &v1, |p| map.map(p));
            seconds.deform = t.elapsed().as_secs_f64();
            let min_det = map.slopes().into_iter().fold(f64::INFINITY, f64::min);
            let planar = Planar {
                constraints: Vec::new(),
                residual: map.max_residual(),
                folds: min_det <= 0.0,
                min_det,
                min_det_domain: min_det,
                solver: "rows".to_string(),
                capacity: 0,
                split_rows: map.split_rows(),
            };
            (mesh, base, planar, pieces)
        }
    };
    // Back from the orthogonal work views to the given ones.
    let (mesh, base) = (shear.invert(&mesh), shear.invert(&base));
    let (v1, v2) = (pair.v1, pair.v2);
    let n2 = n2_given;

    let t = Instant::now();
    let project =
        |m: &TriMesh, v: &ViewFrame| m.vertices.iter().map(|p| v.project(p)).collect::<Vec<_>>();
    let target_in_out: Vec<Vec2> = project(target, &v2)
        .into_iter()
        .map(|p| out_box.invert(n2.apply(p)))
        .collect();
    let zero = |what: &str, v: &ViewFrame| VdmError::ZeroArea {
        what: what.to_string(),
        view: v.to_string(),
    };
    // The output and the cut base share their triangles. A face's pieces tile its image where
    // the map carried them exactly and injectively as seen (`tile`, exact::Projected): the cut
    // base's planar faces in any view; the output from V1 where the map was exact on the pieces
    // (axis mode, the triangulated map directly or through the disc); the output from V2 in axis mode with orthogonal
    // views, whose map moves points along V2's line of sight (free mode's moves them across it).
    let (exact_v1, faces) = match &pieces {
        Some((faces, exact)) => (*exact, Some(faces.as_slice())),
        None => (false, None),
    };
    let exact_v2 = opts.mode == Mode::Axis && pair.is_orthogonal();
    let cut = |points, tile| Projected {
        points,
        triangles: &mesh.triangles,
        faces,
        tile,
    };
    let (out1, out2, base2) = (
        project(&mesh, &v1),
        project(&mesh, &v2),
        project(&base, &v2),
    );
    let cmp1 = compare(
        cut(&out1, exact_v1),
        Projected::new(&target_in_out, &target.triangles),
        opts.resolution,
    )
    .ok_or_else(|| zero("output mesh", &v1))?;
    let cmp2 = compare(cut(&out2, exact_v2), cut(&base2, true), opts.resolution)
        .ok_or_else(|| zero("output mesh", &v2))?;
    // The trial found the meshes' self-intersecting faces as they are here unless a shear has
    // moved them since.
    let (before, after) = counted.filter(|_| pair.is_orthogonal()).unwrap_or_else(|| {
        (
            self_intersecting_faces(&base),
            self_intersecting_faces(&mesh),
        )
    });
    let input = Printability::counted(&base, before.len());
    let output = Printability {
        self_intersecting_faces: after.len(),
        ..input
    };
    let (input, output) = match faces {
        Some(f) => (input.with_pieces(&before, f), output.with_pieces(&after, f)),
        None => (input, output),
    };
    let metrics = Metrics {
        mode: opts.mode,
        map: opts.map,
        view1: v1.toward.into(),
        view2: v2.toward.into(),
        resolution: opts.resolution,
        grid: opts.grid,
        samples: opts.samples,
        samples_used: planar.constraints.len(),
        iou_view1: cmp1.iou,
        iou_view2: cmp2.iou,
        hausdorff_view1: cmp1.hausdorff,
        hausdorff_view2: cmp2.hausdorff,
        max_constraint_residual: planar.residual,
        min_jacobian_det: planar.min_det,
        min_jacobian_det_domain: planar.min_det_domain,
        folds: planar.folds,
        solver: planar.solver,
        outline_control_points: planar.capacity,
        split_rows: planar.split_rows,
        base_holes: s1.holes,
        target_holes: s2.holes,
        base_components: s1.components,
        target_components: s2.components,
        volume_ratio: signed_volume(&mesh) / signed_volume(&base),
        output,
        input,
        vertices: mesh.vertices.len(),
        triangles: mesh.triangles.len(),
        seconds,
    };
    let mut result = VdmResult {
        mesh,
        metrics,
        constraints: planar.constraints,
        warnings,
        images: SilhouetteImages {
            base_view1: s1.mask,
            target_view2: s2_given.unwrap_or(s2).mask,
            output_view1: cmp1.a,
            output_view2: cmp2.a,
        },
    };
    result.metrics.seconds.metrics = t.elapsed().as_secs_f64();
    result.metrics.seconds.total = start.elapsed().as_secs_f64();
    Ok(result)
}

/// What the planar-map stage reports, in either mode.
struct Planar {
    constraints: Vec<Pair>,
    residual: f64,
    folds: bool,
    min_det: f64,
    min_det_domain: f64,
    solver: String,
    capacity: usize,
    split_rows: Vec<f64>,
}

/// Simplification tolerance of the outlines for the triangulated map (normalised units): drops
/// (nearly) collinear vertices only, so that every mesh vertex seen from V1 lies in the map's
/// domain — outside it the nearest triangle's affine map extrapolates, which need not be injective.
pub const OUTLINE_TOLERANCE: f64 = 1e-7;

/// Pixels per side of the interior sample for the fold-over check.
const FOLD_CHECK_PIXELS: usize = 192;

/// Normalised centres of a `FOLD_CHECK_PIXELS²`-ish subsample of the covered pixels of `s`.
fn interior_sample(s: &Silhouette, norm: &Normalisation) -> Vec<Vec2> {
    let step = (s.mask.width / FOLD_CHECK_PIXELS).max(1);
    let mut out = Vec::new();
    for j in (0..s.mask.height).step_by(step) {
        for i in (0..s.mask.width).step_by(step) {
            if s.mask.data[j * s.mask.width + i] {
                let c = Vec2::new(i as f64 + 0.5, j as f64 + 0.5);
                out.push(norm.apply(s.framing.to_plane(c)));
            }
        }
    }
    out
}

/// The silhouette's outline normalised by `norm`, fitted by the periodic cubic spline, sampled
/// densely (8 points per control point) as an arc-length polyline.
fn dense_outline(
    s: &Silhouette,
    norm: &Normalisation,
    n_ctrl: usize,
) -> Result<ArcPolyline, VdmError> {
    let normalised: Vec<Vec2> = s.outline.iter().map(|&p| norm.apply(p)).collect();
    let curve = fit_outline(&normalised, n_ctrl)?;
    Ok(ArcPolyline::ccw(&curve.sample(8 * n_ctrl)))
}
