//! Every bad input of the issue is a typed error naming the value, before any work is done.

use ffdkit_geom::primitives::Primitive;
use ffdkit_geom::{GeomError, TriMesh, Vec3};
use ffdkit_vdm::{Mode, VdmError, VdmOptions, build};

fn run(base: &TriMesh, target: &TriMesh, v1: Vec3, v2: Vec3, opts: VdmOptions) -> VdmError {
    build(base, target, v1, v2, &opts).unwrap_err()
}

#[test]
fn bad_inputs_are_typed_errors() {
    let sphere = Primitive::Sphere.mesh(16).unwrap();
    let cube = Primitive::Cube.mesh(4).unwrap();
    let d = || VdmOptions {
        resolution: 128,
        ..VdmOptions::default()
    };
    let (z, x) = (Vec3::z(), Vec3::x());

    let e = run(&sphere, &cube, Vec3::zeros(), x, d());
    assert!(
        matches!(e, VdmError::ZeroView { which: "view1", .. }),
        "{e}"
    );
    let e = run(&sphere, &cube, z, Vec3::new(1.0, 0.0, 0.3), d());
    assert!(matches!(e, VdmError::NotOrthogonal { .. }), "{e}");
    for max_triangles in [20_000_001, usize::MAX] {
        let e = run(
            &sphere,
            &cube,
            z,
            x,
            VdmOptions {
                max_triangles,
                ..d()
            },
        );
        assert!(
            matches!(e, VdmError::MaxTriangles { value, .. } if value == max_triangles),
            "{e}"
        );
    }
    for resolution in [63, 16385] {
        let e = run(&sphere, &cube, z, x, VdmOptions { resolution, ..d() });
        assert!(
            matches!(e, VdmError::Resolution { value, .. } if value == resolution),
            "{e}"
        );
    }
    let e = run(
        &sphere,
        &cube,
        z,
        x,
        VdmOptions {
            samples: 300,
            ..d()
        },
    );
    assert!(
        matches!(
            e,
            VdmError::TooManySamples {
                samples: 300,
                grid: 16,
                capacity: 256,
                suggested_grid: 18
            }
        ),
        "{e}"
    );
    let e = run(&sphere, &cube, z, x, VdmOptions { samples: 3, ..d() });
    assert!(matches!(e, VdmError::TooFewSamples { value: 3, .. }), "{e}");

    let empty = TriMesh::new(vec![Vec3::zeros(); 3], vec![]);
    let e = run(&empty, &cube, z, x, d());
    assert!(
        matches!(e, VdmError::Geom(GeomError::Degenerate { .. })),
        "{e}"
    );
    let mut nan = sphere.clone();
    nan.vertices[5].y = f64::NAN;
    let e = run(&sphere, &nan, z, x, d());
    assert!(
        matches!(e, VdmError::Geom(GeomError::NonFinite { index: 5, .. })),
        "{e}"
    );
    // A square in the xy plane as the target, seen along V2 = x (V1 = y), has no area.
    let flat = TriMesh::new(
        vec![
            Vec3::new(0.0, 0.0, 0.0),
            Vec3::new(1.0, 0.0, 0.0),
            Vec3::new(1.0, 1.0, 0.0),
            Vec3::new(0.0, 1.0, 0.0),
        ],
        vec![[0, 1, 2], [0, 2, 3]],
    );
    let e = run(&sphere, &flat, Vec3::y(), x, d());
    assert!(matches!(e, VdmError::ZeroArea { .. }), "{e}");
    // The same square as the base, seen from V1 = z, covers area there but none from V2 = x,
    // against which the output's view from V2 is measured: refused under the base's name, in
    // either mode (it was refused after the map, as the output's).
    for mode in [Mode::Free, Mode::Axis] {
        let e = run(&flat, &sphere, Vec3::z(), x, VdmOptions { mode, ..d() });
        assert!(
            matches!(&e, VdmError::ZeroArea { what, view } if what == "base mesh" && view == "+x"),
            "{e}"
        );
    }
}
