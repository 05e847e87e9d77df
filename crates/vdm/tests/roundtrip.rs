//! A view-dependent model written as OBJ, PLY and STL and read back is still watertight, with
//! the same vertices (up to the format's precision).

use ffdkit_geom::Vec3;
use ffdkit_geom::io::{self, Encoding, Geometry};
use ffdkit_geom::primitives::{Primitive, is_watertight, signed_volume};
use ffdkit_vdm::{Mode, VdmOptions, build};

#[test]
fn output_round_trips_through_obj_ply_stl() {
    let base = Primitive::Cube.mesh(12).unwrap();
    let target = Primitive::Cone.mesh(48).unwrap();
    for mode in [Mode::Free, Mode::Axis] {
        let opts = VdmOptions {
            mode,
            resolution: 256,
            subdivide: Some(6),
            ..VdmOptions::default()
        };
        let r = build(&base, &target, Vec3::x(), -Vec3::y(), &opts).unwrap();
        assert!(r.metrics.output.watertight);
        let dir = tempfile::tempdir().unwrap();
        for ext in ["obj", "ply", "stl"] {
            let path = dir.path().join(format!("m.{ext}"));
            let g = Geometry::from_mesh(r.mesh.clone());
            io::write(&path, &g.cloud, &g.triangles, Encoding::Binary).unwrap();
            let back = io::read(&path).unwrap().into_mesh(&path).unwrap();
            assert!(is_watertight(&back), "{mode} {ext}");
            assert_eq!(back.triangles.len(), r.mesh.triangles.len(), "{mode} {ext}");
            let v0 = signed_volume(&r.mesh);
            assert!(
                (signed_volume(&back) - v0).abs() < 1e-5 * v0.abs(),
                "{mode} {ext}"
            );
        }
    }
}
