//! View-dependent models of real public meshes (`tests/data/README.md` says where each is from):
//! the exact silhouette metric against a fine raster, and the pipeline's reported IoU against an
//! independent exact evaluation.

use std::path::Path;

use ffdkit_geom::io::read_mesh;
use ffdkit_geom::raster::Mask;
use ffdkit_geom::{TriMesh, Vec2, Vec3};
use ffdkit_vdm::exact::compare_exact;
use ffdkit_vdm::silhouette::Framing;
use ffdkit_vdm::view::ViewFrame;

fn mesh(name: &str) -> TriMesh {
    read_mesh(
        &Path::new(env!("CARGO_MANIFEST_DIR"))
            .join("tests/data")
            .join(name),
    )
    .unwrap()
}

fn project(m: &TriMesh, d: Vec3) -> Vec<Vec2> {
    let v = ViewFrame::new(d, "view").unwrap();
    m.vertices.iter().map(|p| v.project(p)).collect()
}

#[test]
fn exact_iou_agrees_with_a_fine_raster_on_real_meshes() {
    // Two different meshes seen from different views, placed over each other by their boxes: the
    // exact IoU and an 8192² raster IoU (a second, independent method) agree to 0.005.
    for (a, da, b, db) in [
        ("bunny.obj", Vec3::z(), "teapot.obj", Vec3::x()),
        ("ant.ply", Vec3::y(), "airplane.ply", Vec3::z()),
    ] {
        let (ma, mb) = (mesh(a), mesh(b));
        let (pa, mut pb) = (project(&ma, da), project(&mb, db));
        let bounds = |p: &[Vec2]| ffdkit_geom::cloud::bounds_of(p).unwrap();
        let ((alo, ahi), (blo, bhi)) = (bounds(&pa), bounds(&pb));
        let s = (ahi - alo).component_div(&(bhi - blo));
        pb.iter_mut()
            .for_each(|q| *q = alo + (*q - blo).component_mul(&s));
        let exact = compare_exact(&pa, &ma.triangles, &pb, &mb.triangles).unwrap();
        let framing = Framing::around(alo, ahi, 8192);
        let (ra, rb): (Mask, Mask) = (
            framing.rasterize(&pa, &ma.triangles),
            framing.rasterize(&pb, &mb.triangles),
        );
        let raster = ra.iou(&rb);
        assert!(
            (exact.iou - raster).abs() < 0.005,
            "{a} vs {b}: exact {} raster {raster}",
            exact.iou
        );
        assert!(
            exact.iou > 0.2 && exact.iou < 0.95,
            "{a} vs {b}: {}",
            exact.iou
        );
    }
}

#[test]
fn reported_iou_matches_an_independent_raster_and_axis_mode_stays_in_the_target_box() {
    // Bunny shown from +z as the teapot's side from +x, axis mode: the view from V2 is kept
    // exactly, and the reported IoU from V1 agrees with an 8192² raster of the output against the
    // target placed in the output box.
    use ffdkit_vdm::extrude::output_box;
    use ffdkit_vdm::silhouette::extract;
    use ffdkit_vdm::{Mode, VdmOptions, ViewPair, build};
    let (base, target) = (mesh("bunny.obj"), mesh("teapot.obj"));
    let opts = VdmOptions {
        mode: Mode::Axis,
        ..VdmOptions::default()
    };
    let r = build(&base, &target, Vec3::z(), Vec3::x(), &opts).unwrap();
    let m = &r.metrics;
    assert!(m.iou_view2 > 1.0 - 1e-9, "kept view {}", m.iou_view2);
    assert!(!m.folds && m.min_jacobian_det > 0.0);
    let pair = ViewPair::new(Vec3::z(), Vec3::x(), false).unwrap();
    let s1 = extract(&base, &pair.v1, opts.resolution, "base").unwrap();
    let s2 = extract(&target, &pair.v2, opts.resolution, "target").unwrap();
    let out = output_box(s1.bounds, s2.bounds);
    let n2 = ffdkit_vdm::matching::Normalisation::of_box(s2.bounds.0, s2.bounds.1);
    let proj =
        |m: &TriMesh, v: &ViewFrame| m.vertices.iter().map(|p| v.project(p)).collect::<Vec<_>>();
    let placed: Vec<Vec2> = proj(&target, &pair.v2)
        .into_iter()
        .map(|p| out.invert(n2.apply(p)))
        .collect();
    let seen = proj(&r.mesh, &pair.v1);
    // No spikes: every vertex within two raster pixels of the output box across.
    let px = s1.bounds.1.y - s1.bounds.0.y;
    let slack = 2.0 * px / opts.resolution as f64;
    for q in &seen {
        assert!(
            q.x >= out.lo.x - slack && q.x <= out.lo.x + out.size.x + slack,
            "vertex at {} outside [{}, {}]",
            q.x,
            out.lo.x,
            out.lo.x + out.size.x
        );
    }
    let (lo, hi) = ffdkit_geom::cloud::bounds_of(&[seen.clone(), placed.clone()].concat()).unwrap();
    let framing = Framing::around(lo, hi, 8192);
    let raster = framing
        .rasterize(&seen, &r.mesh.triangles)
        .iou(&framing.rasterize(&placed, &target.triangles));
    assert!(
        (m.iou_view1 - raster).abs() < 0.005,
        "reported {} raster {raster}",
        m.iou_view1
    );
}

/// The output seen from V1 against the target seen from V2 placed in the output box, compared
/// exactly, independently of the pipeline's own measurement.
fn exact_iou_from_view1(
    r: &ffdkit_vdm::VdmResult,
    base: &TriMesh,
    target: &TriMesh,
    d1: Vec3,
    d2: Vec3,
    resolution: usize,
) -> f64 {
    use ffdkit_vdm::ViewPair;
    use ffdkit_vdm::extrude::output_box;
    use ffdkit_vdm::matching::Normalisation;
    use ffdkit_vdm::silhouette::extract;
    let pair = ViewPair::new(d1, d2, true).unwrap();
    let s1 = extract(base, &pair.v1, resolution, "base").unwrap();
    let s2 = extract(target, &pair.v2, resolution, "target").unwrap();
    let out = output_box(s1.bounds, s2.bounds);
    let n2 = Normalisation::of_box(s2.bounds.0, s2.bounds.1);
    let proj =
        |m: &TriMesh, v: &ViewFrame| m.vertices.iter().map(|p| v.project(p)).collect::<Vec<_>>();
    let placed: Vec<Vec2> = proj(target, &pair.v2)
        .into_iter()
        .map(|p| out.invert(n2.apply(p)))
        .collect();
    compare_exact(
        &proj(&r.mesh, &pair.v1),
        &r.mesh.triangles,
        &placed,
        &target.triangles,
    )
    .unwrap()
    .iou
}

#[test]
fn triangulated_map_carries_a_real_silhouette_without_folds() {
    // The bunny from +z shown as the teapot's side from +x with the default (triangulated) map:
    // fold-free, and the mesh cut along the map's kinks, so the output is the exact image of the
    // base: IoU ≥ 0.999 by an independent exact evaluation (0.996 uncut), no new
    // self-intersections, still watertight. Within a budget too small for the cut it is not cut,
    // with a warning that names the option.
    use ffdkit_geom::primitives::is_watertight;
    use ffdkit_vdm::{VdmOptions, build};
    let (base, target) = (mesh("bunny.obj"), mesh("teapot.obj"));
    let (da, db) = (Vec3::z(), Vec3::x());
    let opts = VdmOptions::default();
    let r = build(&base, &target, da, db, &opts).unwrap();
    let m = &r.metrics;
    let independent = exact_iou_from_view1(&r, &base, &target, da, db, opts.resolution);
    assert!((m.iou_view1 - independent).abs() < 0.01);
    assert!(!m.folds && m.min_jacobian_det > 0.0);
    assert!(independent >= 0.999, "{independent}");
    assert!(r.mesh.triangles.len() > base.triangles.len());
    assert!(is_watertight(&r.mesh));
    assert_eq!(m.output.self_intersecting_faces, 0);
    assert_eq!(m.input.self_intersecting_faces, 0);
    assert!(r.warnings.is_empty(), "{:?}", r.warnings);
    let small = VdmOptions {
        max_triangles: 20_000,
        ..VdmOptions::default()
    };
    let rs = build(&base, &target, da, db, &small).unwrap();
    assert_eq!(rs.mesh.triangles, base.triangles);
    assert!(
        rs.warnings
            .iter()
            .any(|w| w.starts_with("warning:") && w.contains("--max-triangles")),
        "{:?}",
        rs.warnings
    );
}

#[test]
fn the_cut_along_the_kinks_shows_the_airplane_exactly_without_new_self_intersections() {
    // The bunny from +z shown as the airplane from +x (a direct, untangled map): cut along the
    // map's kinks, the output is the exact image of the base, so its outline from V1 is the
    // target's (IoU 0.9954 uncut, ≥ 0.999 now, by the independent exact evaluation) and it adds
    // no self-intersection.
    use ffdkit_vdm::{VdmOptions, build};
    let (base, target) = (mesh("bunny.obj"), mesh("airplane.ply"));
    let (da, db) = (Vec3::z(), Vec3::x());
    let opts = VdmOptions::default();
    let r = build(&base, &target, da, db, &opts).unwrap();
    let independent = exact_iou_from_view1(&r, &base, &target, da, db, opts.resolution);
    assert!((r.metrics.iou_view1 - independent).abs() < 0.01);
    assert!(independent >= 0.999, "{independent}");
    assert_eq!(r.metrics.output.self_intersecting_faces, 0);
    assert!(r.metrics.output.watertight && r.metrics.output.manifold);
}

#[test]
fn oblique_views_at_sixty_degrees_are_sheared_to_orthogonal_ones() {
    // V1 = +z, V2 60° from it. Free mode: the target's outline from V1 (independent exact
    // evaluation). Axis mode: the view from V2 is kept exactly, through the shear and back.
    use ffdkit_vdm::{Mode, VdmOptions, build};
    let (base, target) = (mesh("bunny.obj"), mesh("teapot.obj"));
    let (da, db) = (Vec3::z(), Vec3::new(3f64.sqrt() / 2.0, 0.0, 0.5));
    let free = VdmOptions {
        allow_oblique: true,
        ..VdmOptions::default()
    };
    let r = build(&base, &target, da, db, &free).unwrap();
    let independent = exact_iou_from_view1(&r, &base, &target, da, db, free.resolution);
    assert!((r.metrics.iou_view1 - independent).abs() < 0.01);
    assert!(independent >= 0.99 && !r.metrics.folds, "{independent}");
    let axis = VdmOptions {
        mode: Mode::Axis,
        ..free
    };
    let r = build(&base, &target, da, db, &axis).unwrap();
    let kept = compare_exact(
        &project(&r.mesh, db),
        &r.mesh.triangles,
        &project(&base, db),
        &base.triangles,
    )
    .unwrap();
    assert!(kept.iou > 0.995, "kept view {}", kept.iou);
}

#[test]
fn every_part_and_hole_is_mapped_and_thin_targets_stay_inside() {
    // The airplane from +z has five parts (fuselage, wings, tailplanes): all of them mapped onto
    // the bunny (the largest part alone reached IoU 0.40), each onto its own piece. The nut from +x (a mesh no other test
    // uses) has a hole: the output shows it. The ant's thin legs need the map through the disc:
    // fold-free, and every output vertex inside the ant's silhouette to within a pixel.
    use ffdkit_geom::polygon::loops_winding_number;
    use ffdkit_vdm::extrude::output_box;
    use ffdkit_vdm::matching::Normalisation;
    use ffdkit_vdm::silhouette::extract;
    use ffdkit_vdm::{VdmOptions, ViewPair, build};
    let (da, db) = (Vec3::z(), Vec3::x());
    let opts = VdmOptions::default();
    for (b, t, least) in [
        ("airplane.ply", "bunny.obj", 0.9999),
        ("bunny.obj", "nut.ply", 0.99),
        ("bunny.obj", "ant.ply", 0.75),
    ] {
        let (base, target) = (mesh(b), mesh(t));
        let r = build(&base, &target, da, db, &opts).unwrap();
        let m = &r.metrics;
        let independent = exact_iou_from_view1(&r, &base, &target, da, db, opts.resolution);
        assert!(
            (m.iou_view1 - independent).abs() < 0.01,
            "{b} → {t}: {} vs {independent}",
            m.iou_view1
        );
        assert!(independent >= least, "{b} → {t}: {independent}");
        assert!(!m.folds && m.min_jacobian_det > 0.0, "{b} → {t}");
        assert!(
            r.warnings
                .iter()
                .all(|w| !w.contains("could not be joined")),
            "{b} → {t}: {:?}",
            r.warnings
        );
        // Every vertex seen from V1 inside the target's exact silhouette placed in the output
        // box, or within a pixel of its outline.
        let pair = ViewPair::new(da, db, false).unwrap();
        let s1 = extract(&base, &pair.v1, opts.resolution, "base").unwrap();
        let s2 = extract(&target, &pair.v2, opts.resolution, "target").unwrap();
        let out = output_box(s1.bounds, s2.bounds);
        let n2 = Normalisation::of_box(s2.bounds.0, s2.bounds.1);
        let seen = |m: &TriMesh, v: &ViewFrame| {
            m.vertices.iter().map(|p| v.project(p)).collect::<Vec<_>>()
        };
        let placed: Vec<Vec2> = seen(&target, &pair.v2)
            .into_iter()
            .map(|p| out.invert(n2.apply(p)))
            .collect();
        let loops: Vec<Vec<Vec2>> = ffdkit_vdm::exact::silhouette(&placed, &target.triangles)
            .iter()
            .flatten()
            .map(|c| c.iter().map(|p| Vec2::new(p[0], p[1])).collect())
            .collect();
        let pixel = out.size.max() / opts.resolution as f64;
        let to_outline = |q: Vec2| {
            loops
                .iter()
                .flat_map(|l| (0..l.len()).map(move |k| (l[k], l[(k + 1) % l.len()])))
                .map(|(a, c)| {
                    let e = c - a;
                    let s = ((q - a).dot(&e) / e.norm_squared()).clamp(0.0, 1.0);
                    (q - a - s * e).norm()
                })
                .fold(f64::INFINITY, f64::min)
        };
        let outside = seen(&r.mesh, &pair.v1)
            .into_iter()
            .filter(|q| loops_winding_number(q, &loops) == 0 && to_outline(*q) > pixel)
            .count();
        // (The airplane's corridors left 6 of 1 335 vertices up to 19 px outside.)
        assert_eq!(outside, 0, "{b} → {t}: vertices outside the target");
        if t == "nut.ply" {
            assert!(
                m.output.self_intersecting_faces <= m.input.self_intersecting_faces,
                "{b} → {t}: {} → {}",
                m.input.self_intersecting_faces,
                m.output.self_intersecting_faces
            );
        }
    }
}

#[test]
fn axis_mode_adds_no_self_intersections_on_real_meshes() {
    // Cut along the axis map's cells, the output is the exact image of the base under an
    // injective map of space: it intersects itself exactly where the (cut) base does — nowhere
    // for the bunny (interpolated row maps added 47 faces on bunny → teapot), on the airplane's
    // and the ant's own crossings for them; onto an open mesh (the jeep) alike. The view from V2
    // stays exact. Rows with gaps (the bunny's ears, the airplane's wings and tail, the ant's
    // legs) are mapped gap onto gap: IoU from V1 with one affine map per row was 0.979, 0.975,
    // 0.953, 0.428, 0.700; the reported IoU agrees with an independent exact evaluation.
    use ffdkit_vdm::{Mode, VdmOptions, build};
    let opts = VdmOptions {
        mode: Mode::Axis,
        ..VdmOptions::default()
    };
    // With the least IoU from V1 each should reach (the jeep's gaps between its wheels cannot be
    // shown by a bunny's rows, each one interval there, nor the ant's between its legs: a base
    // row goes onto only the stretch of target intervals that outweigh the gaps between them,
    // which took bunny → jeep from 0.735 to 0.848, bunny → ant from 0.576 to 0.818 and teapot →
    // bunny, whose rows at the bunny's ears are one, from 0.978 to 0.981).
    for (a, b, iou) in [
        ("bunny.obj", "teapot.obj", 0.99),
        ("airplane.ply", "bunny.obj", 0.985),
        ("bunny.obj", "airplane.ply", 0.99),
        ("ant.ply", "airplane.ply", 0.975),
        ("bunny.obj", "jeep.ply", 0.84),
        ("bunny.obj", "ant.ply", 0.81),
        ("teapot.obj", "bunny.obj", 0.98),
    ] {
        let base = mesh(a);
        let r = build(&base, &mesh(b), Vec3::z(), Vec3::x(), &opts).unwrap();
        let m = &r.metrics;
        assert_eq!(
            m.output.self_intersecting_faces, m.input.self_intersecting_faces,
            "{a} → {b}"
        );
        assert!(
            m.iou_view2 > 1.0 - 1e-9,
            "{a} → {b}: kept view {}",
            m.iou_view2
        );
        assert!(m.iou_view1 > iou, "{a} → {b}: {}", m.iou_view1);
        let (z, x) = (Vec3::z(), Vec3::x());
        let independent = exact_iou_from_view1(&r, &base, &mesh(b), z, x, opts.resolution);
        assert!(
            (m.iou_view1 - independent).abs() < 1e-6,
            "{a} → {b}: reported {} independent {independent}",
            m.iou_view1
        );
        assert!(!m.folds);
        let watertight = ffdkit_geom::primitives::is_watertight;
        assert_eq!(
            watertight(&r.mesh),
            watertight(&base),
            "{a} → {b}: the cut is closed"
        );
    }
}

#[test]
fn the_cut_leaves_the_map_affine_on_every_piece_through_the_disc_and_directly() {
    // The triangulated map cut along its kinks: on every triangle of the cut bunny the map, taken
    // where the cut put each point (on the cell vertex or edge it was located on), is affine, so
    // the map at its centroid is the mean of its corners' images. Through the disc (bunny → ant,
    // g⁻¹ ∘ f) pieces straddled a kink before the pieces were made by the points' locations (26
    // faces cut on their boundary alone, centroids off by up to 1.1e-2). With each point mapped at
    // its own position, the worst was 1.2e-6, 5e-5 from the outline: points taken onto the
    // domain's boundary from up to 1e-6 away, and onto the target embedding's edges from up to
    // 1e-8 away in the disc, where `g⁻¹` stretches by up to 4 000. Mapped where the cut put them
    // it is the rounding's: 5e-13. The direct map (bunny → teapot) alike, to 1.2e-15, each point
    // at most the snap (1e-8) from its own place; with the base's hole closed first (teapot →
    // bunny: `G`, then through the disc), to 2.6e-14; with the base's five parts mapped apart,
    // each through the disc (airplane → bunny, each point by its part's map), to 1.6e-12 (was
    // 1.7e-6).
    use ffdkit_vdm::ViewPair;
    use ffdkit_vdm::cdt_map::CdtMap;
    use ffdkit_vdm::matching::{MatchOptions, Normalisation};
    use ffdkit_vdm::pipeline::{DEFAULT_CUT_BUDGET, OUTLINE_TOLERANCE};
    use ffdkit_vdm::silhouette::extract;
    let pair = ViewPair::new(Vec3::z(), Vec3::x(), false).unwrap();
    let seen =
        |m: &TriMesh, v: &ViewFrame| m.vertices.iter().map(|p| v.project(p)).collect::<Vec<_>>();
    for (b, t, composite, bound) in [
        ("bunny.obj", "ant.ply", true, 5e-12),
        ("bunny.obj", "teapot.obj", false, 1e-14),
        ("teapot.obj", "bunny.obj", true, 5e-13),
        ("airplane.ply", "bunny.obj", true, 1e-11),
    ] {
        let (base, target) = (mesh(b), mesh(t));
        let s1 = extract(&base, &pair.v1, 1024, "base").unwrap();
        let s2 = extract(&target, &pair.v2, 1024, "target").unwrap();
        let n1 = Normalisation::of_box(s1.bounds.0, s1.bounds.1);
        let n2 = Normalisation::of_box(s2.bounds.0, s2.bounds.1);
        let cm = CdtMap::new(
            &ffdkit_vdm::exact::silhouette(&seen(&base, &pair.v1), &base.triangles),
            &n1,
            &ffdkit_vdm::exact::silhouette(&seen(&target, &pair.v2), &target.triangles),
            &n2,
            OUTLINE_TOLERANCE,
            &MatchOptions::default(),
        )
        .unwrap();
        assert_eq!(cm.is_composite(), composite, "{b} → {t}");
        let uv: Vec<Vec2> = seen(&base, &pair.v1).iter().map(|&p| n1.apply(p)).collect();
        let cut = cm.cut_along_kinks(&base, &uv, DEFAULT_CUT_BUDGET).unwrap();
        assert_eq!(cut.boundary_only, 0, "{b} → {t}");
        assert!(
            cut.mesh.triangles.len() > 10 * base.triangles.len(),
            "{b} → {t}"
        );
        // Each vertex, and each piece's centre, by the map of the part it was cut from, where
        // the cut put it in the last cut's plane (as the pipeline maps them).
        let image: Vec<Vec2> = (0..cut.mesh.vertices.len())
            .map(|k| cm.map_cut(cut.part_of(k), cut.uv[k]))
            .collect();
        let worst = cut
            .mesh
            .triangles
            .iter()
            .map(|tr| {
                let centre = tr.iter().map(|&i| cut.uv[i as usize]).sum::<Vec2>() / 3.0;
                let mean = tr.iter().map(|&i| image[i as usize]).sum::<Vec2>() / 3.0;
                (cm.map_cut(cut.part_of(tr[0] as usize), centre) - mean).norm()
            })
            .fold(0.0, f64::max);
        // Without the parts' or the disc's plane, the cut's plane is the base's as seen, each
        // point moved at most by the snap onto the cell vertex or edge it was taken as on.
        if !composite {
            let moved = seen(&cut.mesh, &pair.v1)
                .iter()
                .zip(&cut.uv)
                .map(|(&p, q)| (n1.apply(p) - q).norm())
                .fold(0.0, f64::max);
            assert!(moved <= 1.01e-8, "{b} → {t}: {moved:e}");
        }
        assert!(worst < bound, "{b} → {t}: {worst:e}");
    }
}

#[test]
fn through_the_disc_the_cut_is_kept_where_it_leaves_fewer_faces_intersecting() {
    // Nut → bunny goes through the disc (its hole); cut along the map's kinks its output adds no
    // self-intersection, so the cut is kept by default and the bunny is shown exactly (uncut
    // 0.944). Bunny → ant's cut adds some (0 → 202 pieces, pieces of 44 faces), but fewer than
    // the uncut output does (273 faces), so it is kept too: IoU 0.797 → 1.000.
    use ffdkit_vdm::{VdmOptions, build};
    let opts = VdmOptions::default();
    let (z, x) = (Vec3::z(), Vec3::x());
    let (nut, bunny, ant) = (mesh("nut.ply"), mesh("bunny.obj"), mesh("ant.ply"));
    let r = build(&nut, &bunny, z, x, &opts).unwrap();
    let m = &r.metrics;
    assert!(m.solver.contains("through the disc"), "{}", m.solver);
    assert!(
        m.triangles > 10 * nut.triangles.len(),
        "{} triangles",
        m.triangles
    );
    assert!(m.iou_view1 >= 0.99, "{}", m.iou_view1);
    let independent = exact_iou_from_view1(&r, &nut, &bunny, z, x, opts.resolution);
    assert!(
        (m.iou_view1 - independent).abs() < 1e-6,
        "{} {independent}",
        m.iou_view1
    );
    assert!(m.output.self_intersecting_faces <= m.input.self_intersecting_faces);
    assert!(!m.folds);
    // Bunny → ant, cut and (a budget of one triangle) uncut.
    let cut = build(&bunny, &ant, z, x, &opts).unwrap();
    let uncut = build(
        &bunny,
        &ant,
        z,
        x,
        &VdmOptions {
            max_triangles: 1,
            ..opts.clone()
        },
    )
    .unwrap();
    for r in [&cut, &uncut] {
        assert!(r.metrics.solver.contains("through the disc"));
    }
    assert_eq!(uncut.metrics.triangles, bunny.triangles.len());
    assert!(cut.metrics.triangles > 10 * bunny.triangles.len());
    let independent = exact_iou_from_view1(&cut, &bunny, &ant, z, x, opts.resolution);
    assert!(
        independent >= 0.99 && (cut.metrics.iou_view1 - independent).abs() < 1e-6,
        "{} {independent}",
        cut.metrics.iou_view1
    );
    assert!(uncut.metrics.iou_view1 < 0.9, "{}", uncut.metrics.iou_view1);
    // Counted as the base's faces (a face when one of its pieces intersects): fewer than the
    // uncut output's, and no more than the pieces.
    let (i, o) = (&cut.metrics.input, &cut.metrics.output);
    let (bi, bo) = (
        i.self_intersecting_base_faces.unwrap(),
        o.self_intersecting_base_faces.unwrap(),
    );
    assert!(bi <= i.self_intersecting_faces && bo <= o.self_intersecting_faces);
    assert_eq!(uncut.metrics.output.self_intersecting_base_faces, None);
    let added_uncut = uncut
        .metrics
        .output
        .self_intersecting_faces
        .saturating_sub(uncut.metrics.input.self_intersecting_faces);
    assert!(bo < bi + added_uncut, "{bi} → {bo} against {added_uncut}");
    // …and none at all: the cut in disc coordinates no longer leaves slivers that cross their
    // neighbours (202 pieces of 44 faces with the tolerance inside the rounding).
    assert_eq!((bi, bo), (0, 0));
    assert_eq!(o.self_intersecting_faces, i.self_intersecting_faces);
}

#[test]
fn a_model_in_millimetres_at_a_georeferenced_origin_rotated_gives_the_same_result() {
    // Bunny → teapot, both in millimetres at (5.1e8, 4.2e9, 3e5) mm and turned 30° about z, the
    // second view turned with them: both modes measure as on the meshes as shipped (at that
    // origin the projections onto a turned view were rounded by ~1e-9 of the model, the cuts'
    // tolerance, before the meshes were centred: Hausdorff 1e-4 → 0.013). And bunny → ant in
    // free mode, through the disc: its self-intersecting pieces were 198–311 with the writing
    // (the cut in disc coordinates decided within the rounding), now none in any. And the
    // teapot, whose hole is closed first: the same disc, the same counts.
    use ffdkit_vdm::{Mode, VdmOptions, build};
    let (c, s) = (30f64.to_radians().cos(), 30f64.to_radians().sin());
    let placed = |m: &TriMesh| {
        let mut m = m.clone();
        for p in &mut m.vertices {
            let (x, y) = (c * p.x - s * p.y, s * p.x + c * p.y);
            *p = 1000.0 * Vec3::new(x, y, p.z) + Vec3::new(5.1e8, 4.2e9, 3e5);
        }
        m
    };
    // IoU from V2, which free mode does not keep, follows the map's interior: through the disc
    // spade's refinement of the region differs with the rounding (4 004 against 3 970 map
    // triangles here), moving it by 2·10⁻⁴ on the ant. So does the Hausdorff distance from V1
    // where the base's hole is closed: it is the distance of the hole's disc, carried by the
    // interior, to the outline (0.0607 against 0.0616), while the disc's area, sized on the map,
    // keeps IoU from V1 to 10⁻⁶. The airplane's five parts are each mapped through the disc
    // (IoU from V2 0.8606 against 0.8633). Before the cut's points were mapped where the cut put
    // them, the airplane far from the origin had a cleft along a chord between two parts
    // (Hausdorff from V1 0.006 against 0.0001) and 17 faces intersecting against 15.
    for (b, t, mode, v2, h1) in [
        ("bunny.obj", "teapot.obj", Mode::Free, 1e-4, 1e-4),
        ("bunny.obj", "teapot.obj", Mode::Axis, 1e-4, 1e-4),
        ("bunny.obj", "ant.ply", Mode::Free, 1e-3, 1e-4),
        ("teapot.obj", "bunny.obj", Mode::Free, 1e-3, 2e-3),
        ("airplane.ply", "bunny.obj", Mode::Free, 5e-3, 1e-5),
    ] {
        let (base, target) = (mesh(b), mesh(t));
        let (far_base, far_target) = (placed(&base), placed(&target));
        let opts = VdmOptions {
            mode,
            ..VdmOptions::default()
        };
        let near = build(&base, &target, Vec3::z(), Vec3::x(), &opts)
            .unwrap()
            .metrics;
        let far = build(
            &far_base,
            &far_target,
            Vec3::z(),
            Vec3::new(c, s, 0.0),
            &opts,
        )
        .unwrap()
        .metrics;
        assert!(
            (near.iou_view1 - far.iou_view1).abs() < 1e-6,
            "{mode:?}: {near:?} {far:?}"
        );
        assert!(
            (near.iou_view2 - far.iou_view2).abs() < v2,
            "{b} → {t} {mode:?}: {} {}",
            near.iou_view2,
            far.iou_view2
        );
        assert!(
            (near.hausdorff_view1 - far.hausdorff_view1).abs() < h1,
            "{mode:?}: {} {}",
            near.hausdorff_view1,
            far.hausdorff_view1
        );
        let teapot = b == "teapot.obj";
        if b != "bunny.obj" {
            // The teapot and the airplane intersect themselves, and the teapot's pieces that do
            // depend on the cut (1 631 and 1 603 pieces, of 61 and 59 faces): in either writing
            // the output adds none.
            for m in [&near, &far] {
                let (bi, bo) = (
                    m.input.self_intersecting_base_faces.unwrap(),
                    m.output.self_intersecting_base_faces.unwrap(),
                );
                assert!(bo <= bi, "{b} → {t}: {bi} → {bo}");
            }
        } else {
            assert_eq!(
                near.output.self_intersecting_faces,
                far.output.self_intersecting_faces
            );
            assert_eq!(far.output.self_intersecting_faces, 0, "{b} → {t}");
        }
        let closed = |m: &ffdkit_vdm::Metrics| m.solver.contains("1 hole closed");
        assert_eq!((closed(&near), closed(&far)), (teapot, teapot), "{b} → {t}");
        let apart = |m: &ffdkit_vdm::Metrics| m.solver.contains("5 parts mapped apart");
        let airplane = b == "airplane.ply";
        assert_eq!(
            (apart(&near), apart(&far)),
            (airplane, airplane),
            "{b} → {t}"
        );
        assert!(!far.folds);
    }
}

#[test]
fn a_base_whose_silhouette_has_a_hole_is_closed_continuously_without_curtains() {
    // The teapot from +z has a hole (inside its handle). Joined to the outline by a corridor
    // until this round, the map was torn across it: the faces straddling it became curtains
    // across the output (65 → 71 self-intersecting faces onto the bunny, 63 → 79 onto the
    // airplane). Closed by a continuous map first (`fill`), the output adds none (65 → 59 and
    // 59 → 53 measured), shows the target to within the hole's small disc, and the reported IoU
    // is the independent one's.
    let teapot = mesh("teapot.obj");
    for t in ["bunny.obj", "airplane.ply"] {
        let (r, independent) = mapped_exactly(&teapot, &mesh(t), "1 hole closed", 0.999, t);
        // The hole's disc is what is missing: well under its area budget.
        assert!(independent < 1.0 - 1e-6, "{t}: {independent}");
        assert!(
            r.warnings.iter().all(|w| !w.contains("intersect")),
            "{t}: {:?}",
            r.warnings
        );
    }
}

/// `base` from +z shown as `target` (named `t`) from +x with the default options: the solver
/// says `solver`, the map is shown fold-free, IoU from V1 is at least `least` and within 10⁻⁶
/// of the independent evaluation, and no more of the base's faces intersect than did. The run
/// and the independent IoU.
fn mapped_exactly(
    base: &TriMesh,
    target: &TriMesh,
    solver: &str,
    least: f64,
    t: &str,
) -> (ffdkit_vdm::VdmResult, f64) {
    use ffdkit_vdm::{VdmOptions, build};
    let opts = VdmOptions::default();
    let (z, x) = (Vec3::z(), Vec3::x());
    let r = build(base, target, z, x, &opts).unwrap();
    let m = &r.metrics;
    assert!(m.solver.contains(solver), "{t}: {}", m.solver);
    assert!(!m.folds && m.min_jacobian_det > 0.0, "{t}");
    let independent = exact_iou_from_view1(&r, base, target, z, x, opts.resolution);
    assert!(
        independent >= least && (m.iou_view1 - independent).abs() < 1e-6,
        "{t}: {} {independent}",
        m.iou_view1
    );
    let (bi, bo) = (
        m.input.self_intersecting_base_faces.unwrap(),
        m.output.self_intersecting_base_faces.unwrap(),
    );
    assert!(bo <= bi, "{t}: {bi} → {bo}");
    (r, independent)
}

#[test]
fn a_base_of_several_parts_is_mapped_part_by_part_without_a_crack() {
    // The airplane from +z has five parts (fuselage, wings, tailplanes). Joined by corridors
    // until this round, each corridor's image was a crack across the target (Hausdorff from V1
    // 0.116 onto the bunny, 0.062 onto the ant) and the faces at its ends were carried off the
    // map (15 → 33 and 15 → 39 self-intersecting faces; IoU 0.991 and 0.981). Each part onto
    // its own piece of the target (`partition`): the target exactly, nothing added.
    let airplane = mesh("airplane.ply");
    for t in ["bunny.obj", "ant.ply"] {
        let (r, _) = mapped_exactly(&airplane, &mesh(t), "5 parts mapped apart", 0.9999, t);
        let h = r.metrics.hausdorff_view1;
        assert!(h < 0.005, "{t}: {h}");
        assert!(r.warnings.is_empty(), "{t}: {:?}", r.warnings);
    }
}

#[test]
fn a_dense_base_is_cut_through_the_disc_by_default() {
    // A 50 k-triangle sphere onto the bunny goes through the disc, and its cut (576 k triangles)
    // is tried and kept by default: the bunny's outline exactly, nothing intersecting. With the
    // trial's budget at 250 000 until this round it was never tried: uncut, IoU 0.994.
    use ffdkit_geom::primitives::Primitive;
    use ffdkit_vdm::{VdmOptions, build};
    let (sphere, bunny) = (Primitive::Sphere.mesh(226).unwrap(), mesh("bunny.obj"));
    assert!(sphere.triangles.len() > 50_000);
    let r = build(
        &sphere,
        &bunny,
        Vec3::z(),
        Vec3::x(),
        &VdmOptions::default(),
    )
    .unwrap();
    let m = &r.metrics;
    assert!(m.solver.contains("through the disc"), "{}", m.solver);
    assert!(m.triangles > 10 * sphere.triangles.len(), "{}", m.triangles);
    assert!(m.iou_view1 > 0.9999, "{}", m.iou_view1);
    assert_eq!(
        (
            m.input.self_intersecting_faces,
            m.output.self_intersecting_faces
        ),
        (0, 0)
    );
    assert!(!m.folds);
}
