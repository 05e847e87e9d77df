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
