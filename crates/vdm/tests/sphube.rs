//! The paper's sphube (Fig. 8): a sphere that looks like a cube from V1, from built-ins, at the
//! issue's 1024² resolution, in free and axis mode.

use ffdkit_geom::Vec3;
use ffdkit_geom::primitives::Primitive;
use ffdkit_vdm::pipeline::MapKind;
use ffdkit_vdm::{Mode, VdmOptions, build};

fn sphube(mode: Mode) -> ffdkit_vdm::VdmResult {
    sphube_with(mode, MapKind::Bspline)
}

fn sphube_with(mode: Mode, map: MapKind) -> ffdkit_vdm::VdmResult {
    let sphere = Primitive::Sphere.mesh(64).unwrap();
    let cube = Primitive::Cube.mesh(8).unwrap();
    let opts = VdmOptions {
        mode,
        map,
        ..VdmOptions::default()
    };
    build(&sphere, &cube, Vec3::z(), Vec3::x(), &opts).unwrap()
}

#[test]
fn free_mode_sphube_looks_like_a_cube_from_v1() {
    let r = sphube(Mode::Free);
    let m = &r.metrics;
    assert_eq!(m.resolution, 1024);
    assert!(m.iou_view1 >= 0.97, "IoU from V1 {}", m.iou_view1);
    assert!(
        !m.folds && m.min_jacobian_det > 0.0,
        "min det {}",
        m.min_jacobian_det
    );
    assert_eq!(m.solver, "kkt");
    // The interpolated pairs are met exactly; the ones left out to avoid folds nearly so.
    assert!(
        m.max_constraint_residual < 0.02,
        "{}",
        m.max_constraint_residual
    );
    assert!(m.samples_used >= 8 && m.samples_used <= 200);
    assert!(m.output.watertight && m.output.manifold);
    assert_eq!(m.output.self_intersecting_faces, 0);
}

#[test]
fn triangulated_map_sphube_shows_the_square_exactly() {
    // The default map: the disc's boundary lands on the square, corners included.
    let r = sphube_with(Mode::Free, MapKind::Cdt);
    let m = &r.metrics;
    assert!(m.iou_view1 >= 0.99, "IoU from V1 {}", m.iou_view1);
    // The outline is the square's, and the silhouette has no hole: the pieces of the mesh cut
    // along the map's kinks united per face on their own snap grids left sliver holes between
    // faces (Hausdorff 0.35).
    assert!(m.hausdorff_view1 < 0.005, "Hausdorff {}", m.hausdorff_view1);
    assert!(!m.folds && m.min_jacobian_det > 0.0);
    assert!(m.solver.starts_with("cdt"), "{}", m.solver);
    assert!(
        m.max_constraint_residual < 1e-9,
        "{}",
        m.max_constraint_residual
    );
    assert!(m.output.watertight && m.output.manifold);
    assert_eq!(m.output.self_intersecting_faces, 0);
    assert!(r.warnings.is_empty());
}

#[test]
fn axis_mode_sphube_keeps_the_side_view() {
    let r = sphube(Mode::Axis);
    let m = &r.metrics;
    assert!(m.iou_view1 >= 0.99, "IoU from V1 {}", m.iou_view1);
    // The cube's outline is the square's, to within the rows' widening: no hole in the output's
    // silhouette either (uniting the cut's pieces per face on their own grids left sliver holes
    // between faces, Hausdorff 0.35).
    assert!(m.hausdorff_view1 < 0.01, "Hausdorff {}", m.hausdorff_view1);
    assert!(
        m.iou_view2 >= 0.99,
        "IoU from V2 against the original {}",
        m.iou_view2
    );
    assert!(m.min_jacobian_det > 0.0 && !m.folds);
    assert!(m.split_rows.is_empty());
    assert!(m.output.watertight && m.output.manifold);
    assert_eq!(m.output.self_intersecting_faces, 0);
}

#[test]
fn same_inputs_give_identical_outputs() {
    let sphere = Primitive::Sphere.mesh(24).unwrap();
    let cube = Primitive::Cube.mesh(4).unwrap();
    for mode in [Mode::Free, Mode::Axis] {
        let opts = VdmOptions {
            mode,
            resolution: 256,
            ..VdmOptions::default()
        };
        let a = build(&sphere, &cube, Vec3::z(), Vec3::x(), &opts).unwrap();
        let b = build(&sphere, &cube, Vec3::z(), Vec3::x(), &opts).unwrap();
        assert_eq!(a.mesh, b.mesh, "{mode}");
        assert_eq!(a.images.output_view1, b.images.output_view1, "{mode}");
        let mut mb = b.metrics.clone();
        mb.seconds = a.metrics.seconds;
        assert_eq!(a.metrics, mb, "{mode}: metrics other than timings");
    }
}

#[test]
fn an_axis_cut_over_its_budget_is_left_out_with_a_warning() {
    // The cut along the axis map's cells makes several times the sphere's triangles; a budget of
    // one more than the sphere has leaves the mesh uncut (the map is still applied, and still
    // fold-free) and says so; a budget of 1 000 000 cuts it, silently.
    let base = Primitive::Sphere.mesh(16).unwrap();
    let target = Primitive::Cube.mesh(4).unwrap();
    let budget = base.triangles.len() + 1;
    let opts = VdmOptions {
        mode: Mode::Axis,
        max_triangles: budget,
        ..VdmOptions::default()
    };
    let r = build(&base, &target, Vec3::z(), Vec3::x(), &opts).unwrap();
    assert!(r.mesh.triangles == base.triangles, "uncut");
    assert!(!r.metrics.folds);
    let said = |w: &String| {
        w.starts_with("warning: cutting the mesh along the axis map's cells")
            && w.contains("--max-triangles")
    };
    assert!(r.warnings.iter().any(said), "{:?}", r.warnings);
    let opts = VdmOptions {
        max_triangles: 1_000_000,
        ..opts
    };
    let r = build(&base, &target, Vec3::z(), Vec3::x(), &opts).unwrap();
    assert!(
        r.mesh.triangles.len() > budget,
        "{}",
        r.mesh.triangles.len()
    );
    assert!(r.warnings.is_empty(), "{:?}", r.warnings);
}
