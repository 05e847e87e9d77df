//! `vdm` of a ~100 k-triangle mesh at 1024² (target ≤ 1 s end to end), and each stage alone.
//!
//! Run: `cargo bench -p ffdkit-vdm --bench vdm`.

use divan::Bencher;
use ffdkit_geom::primitives::Primitive;
use ffdkit_geom::{TriMesh, Vec2, Vec3};
use ffdkit_vdm::extrude::{extrude, output_box};
use ffdkit_vdm::fairmap::FairMap;
use ffdkit_vdm::matching::{
    ArcPolyline, MatchOptions, Normalisation, constraint_pairs, match_curves,
};
use ffdkit_vdm::silhouette::{extract, fit_outline};
use ffdkit_vdm::{Mode, VdmOptions, ViewFrame, build};

fn main() {
    divan::main();
}

/// A UV sphere with 320 segments: 101 760 triangles.
fn base() -> TriMesh {
    Primitive::Sphere.mesh(320).unwrap()
}

fn target() -> TriMesh {
    Primitive::Cube.mesh(32).unwrap()
}

/// The whole pipeline, metrics included, at the default 1024².
#[divan::bench(args = [Mode::Free, Mode::Axis], sample_count = 10)]
fn end_to_end(bencher: Bencher, mode: Mode) {
    let (b, t) = (base(), target());
    let opts = VdmOptions {
        mode,
        ..VdmOptions::default()
    };
    bencher.bench(|| build(&b, &t, Vec3::z(), Vec3::x(), &opts).unwrap());
}

/// Rasterising and tracing the 100 k-triangle base from V1 at 1024².
#[divan::bench(sample_count = 10)]
fn silhouette(bencher: Bencher) {
    let b = base();
    let view = ViewFrame::new(Vec3::z(), "view1").unwrap();
    bencher.bench(|| extract(&b, &view, 1024, "base").unwrap());
}

/// Outline normalised, fitted and densely sampled, as the pipeline does.
fn outline(mesh: &TriMesh, dir: Vec3) -> ArcPolyline {
    let view = ViewFrame::new(dir, "view").unwrap();
    let s = extract(mesh, &view, 1024, "mesh").unwrap();
    let n = Normalisation::of_box(s.bounds.0, s.bounds.1);
    let pts: Vec<Vec2> = s.outline.iter().map(|&p| n.apply(p)).collect();
    ArcPolyline::ccw(&fit_outline(&pts, 128).unwrap().sample(1024))
}

/// Cyclic correlation seed plus DP alignment of 512-point outlines.
#[divan::bench(sample_count = 10)]
fn matching(bencher: Bencher) {
    let (c1, c2) = (outline(&base(), Vec3::z()), outline(&target(), Vec3::x()));
    bencher.bench(|| match_curves(&c1, &c2, &MatchOptions::default()));
}

/// One KKT fair-map solve (16 × 16 grid, 40 constraints) with its dense fold check.
#[divan::bench(sample_count = 10)]
fn fair_map(bencher: Bencher) {
    let (c1, c2) = (outline(&base(), Vec3::z()), outline(&target(), Vec3::x()));
    let pairs = constraint_pairs(
        &c1,
        &c2,
        &match_curves(&c1, &c2, &MatchOptions::default()),
        40,
    );
    bencher.bench(|| FairMap::solve(&pairs, 16, [1.0, 2.0, 1.0]).unwrap());
}

/// Applying an extruded FFD to the 100 k-triangle mesh's vertices.
#[divan::bench(sample_count = 10)]
fn deform(bencher: Bencher) {
    let (b, t) = (base(), target());
    let (c1, c2) = (outline(&b, Vec3::z()), outline(&t, Vec3::x()));
    let pairs = constraint_pairs(
        &c1,
        &c2,
        &match_curves(&c1, &c2, &MatchOptions::default()),
        40,
    );
    let fm = FairMap::solve(&pairs, 16, [1.0, 2.0, 1.0]).unwrap();
    let view = ViewFrame::new(Vec3::z(), "view1").unwrap();
    let out = output_box(
        (Vec2::new(-1.0, -1.0), Vec2::new(1.0, 1.0)),
        (Vec2::new(-1.0, -1.0), Vec2::new(1.0, 1.0)),
    );
    let n = Normalisation::of_box(Vec2::new(-1.0, -1.0), Vec2::new(1.0, 1.0));
    bencher.bench(|| extrude(&b, &view, |p| out.invert(fm.map(n.apply(p)))));
}

/// The exact silhouette of `mesh` from `dir` and its normalisation.
fn exact_region(mesh: &TriMesh, dir: Vec3) -> (ffdkit_vdm::exact::Shapes, Normalisation) {
    let view = ViewFrame::new(dir, "view").unwrap();
    let pts: Vec<Vec2> = mesh.vertices.iter().map(|p| view.project(p)).collect();
    let (lo, hi) = ffdkit_geom::cloud::bounds_of(&pts).unwrap();
    (
        ffdkit_vdm::exact::silhouette(&pts, &mesh.triangles),
        Normalisation::of_box(lo, hi),
    )
}

/// The triangulated map of the 100 k-triangle sphere's silhouette onto the cube's (direct Tutte
/// map, a convex target), and onto a five-pointed star's (thin arms: untangling, then the map
/// through the disc), then every base vertex mapped.
#[divan::bench(args = ["cube", "star"], sample_count = 5)]
fn cdt_map(bencher: Bencher, onto: &str) {
    use ffdkit_vdm::cdt_map::CdtMap;
    let b = base();
    let (s1, n1) = exact_region(&b, Vec3::z());
    let (s2, n2) = match onto {
        "cube" => exact_region(&target(), Vec3::x()),
        _ => {
            let mut pts = vec![Vec2::zeros()];
            pts.extend((0..10).map(|k| {
                let a = std::f64::consts::TAU * k as f64 / 10.0;
                let r = if k % 2 == 0 { 1.0 } else { 0.2 };
                Vec2::new(r * a.cos(), r * a.sin())
            }));
            let tris: Vec<[u32; 3]> = (0..10).map(|k| [0, 1 + k, 1 + (k + 1) % 10]).collect();
            let (lo, hi) = ffdkit_geom::cloud::bounds_of(&pts).unwrap();
            (
                ffdkit_vdm::exact::silhouette(&pts, &tris),
                Normalisation::of_box(lo, hi),
            )
        }
    };
    let view = ViewFrame::new(Vec3::z(), "view1").unwrap();
    let seen: Vec<Vec2> = b
        .vertices
        .iter()
        .map(|p| n1.apply(view.project(p)))
        .collect();
    bencher.bench(|| {
        let m = CdtMap::new(&s1, &n1, &s2, &n2, 1e-7, &MatchOptions::default()).unwrap();
        seen.iter().map(|&p| m.map(p)).fold(0.0, |a, q| a + q.x)
    });
}
