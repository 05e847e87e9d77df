//! The two skeletons of `ffdkit-geom` on synthetic curved planks: the L1-medial skeleton and the
//! slice skeleton agree with each other and with the ground truth (the slice fast path is only
//! acceptable because this test compares it with the L1 skeleton on curved planks).

use ffdkit_geom::Vec3;
use ffdkit_geom::skeleton::{L1Options, Skeleton, l1_medial_skeleton, slice_skeleton};
use ffdkit_synth::{
    Bend, Faces, PlankDims, PlankShape, SampleOptions, SyntheticPlank, Twist, sample_plank,
};

const DIMS: PlankDims = PlankDims {
    length: 12.0,
    width: 0.5,
    thickness: 0.06,
};

/// Planks with 2 mm noise and four small holes (radius 0.05 m = W/10: a slice centroid moves
/// towards the points a hole leaves, so large holes are the L1 skeleton's job, not the slices').
fn plank(bend: Bend, faces: Faces, density: f64, seed: u64) -> SyntheticPlank {
    let shape = PlankShape::new(DIMS, bend, Twist::Linear { total: 0.3 }).unwrap();
    let opts = SampleOptions {
        faces,
        density,
        noise: 0.002,
        holes: 4,
        hole_radius: 0.05,
        seed,
    };
    sample_plank(shape, &opts).unwrap()
}

/// The line the skeleton should follow: the centreline for a plank sampled all round, the
/// middle of the outer face (`y = 0, z = T/2`) when only that face is sampled.
fn truth(p: &SyntheticPlank, faces: Faces) -> Skeleton {
    let z = if faces == Faces::Outer {
        0.5 * DIMS.thickness
    } else {
        0.0
    };
    let local: Vec<Vec3> = (0..=2000)
        .map(|k| Vec3::new(DIMS.length * k as f64 / 2000.0, 0.0, z))
        .collect();
    Skeleton {
        points: p.shape.place(&local),
    }
}

#[test]
fn l1_and_slice_skeletons_agree_on_curved_planks() {
    let w = DIMS.width;
    for (bend, faces, density) in [
        (Bend::Arc { sagitta: 0.6 }, Faces::Outer, 3000.0),
        (Bend::Arc { sagitta: 0.6 }, Faces::All, 1500.0),
        (Bend::SCurve { sagitta: 0.3 }, Faces::Outer, 3000.0),
        (Bend::SCurve { sagitta: 0.3 }, Faces::All, 1500.0),
    ] {
        let p = plank(bend.clone(), faces, density, 9);
        let l1 = l1_medial_skeleton(&p.points, &L1Options::default()).unwrap();
        let slices = slice_skeleton(&p.points, 60).unwrap();
        let truth = truth(&p, faces);
        let case = format!("{bend:?} {faces:?} ({} points)", p.points.len());
        let between = l1.hausdorff(&slices);
        assert!(
            between < 0.1 * w,
            "{case}: L1 vs slices Hausdorff {between}"
        );
        for (name, skel) in [("L1", &l1), ("slices", &slices)] {
            let off = skel.hausdorff(&truth);
            assert!(off < 0.1 * w, "{case}: {name} vs truth Hausdorff {off}");
            let len = skel.length() / DIMS.length - 1.0;
            assert!(len.abs() < 0.01, "{case}: {name} length off by {len}");
        }
    }
}

#[test]
fn l1_skeleton_follows_a_half_circle_plank() {
    // Beyond the slices' range: slices across the chord of a half circle meet the plank's ends
    // edge-on, and the end slices' centroids fall inside the bend (~0.2 m off here).
    let sagitta = DIMS.length / std::f64::consts::PI;
    for faces in [Faces::Outer, Faces::All] {
        let p = plank(Bend::Arc { sagitta }, faces, 2000.0, 4);
        let l1 = l1_medial_skeleton(&p.points, &L1Options::default()).unwrap();
        let off = l1.hausdorff(&truth(&p, faces));
        assert!(
            off < 0.1 * DIMS.width,
            "{faces:?}: L1 vs truth Hausdorff {off}"
        );
        let len = l1.length() / DIMS.length - 1.0;
        assert!(len.abs() < 0.01, "{faces:?}: length off by {len}");
    }
}

#[test]
fn the_l1_skeleton_of_a_cloud_in_another_order_or_orientation_is_the_same() {
    use nalgebra::{Rotation3, Unit};
    // Large enough that the input is sub-sampled (Q).
    let p = plank(Bend::SCurve { sagitta: 0.3 }, Faces::All, 3000.0, 4);
    let opts = L1Options::default();
    assert!(p.points.len() > opts.max_input_points);
    let base = l1_medial_skeleton(&p.points, &opts).unwrap();
    let reversed: Vec<Vec3> = p.points.iter().rev().copied().collect();
    let rot = Rotation3::from_axis_angle(&Unit::new_normalize(Vec3::new(0.3, -0.5, 0.8)), 2.1);
    let utm = Vec3::new(5e5, 4.1e6, 50.0);
    // (name, rotation, offset, tolerance in metres)
    for (name, r, t, tolerance) in [
        ("reversed", Rotation3::identity(), Vec3::zeros(), 1e-12),
        ("reversed and rotated", rot, Vec3::zeros(), 1e-9),
        // The offset rounds every coordinate to ~10⁻⁹ m, which the grid thinning does not see
        // (measured 2·10⁻¹⁰; a draw by sorted keys moved the skeleton by 10⁻⁵ m there).
        ("reversed, rotated, at a UTM offset", rot, utm, 1e-8),
    ] {
        let cloud: Vec<Vec3> = reversed.iter().map(|x| r * x + t).collect();
        let s = l1_medial_skeleton(&cloud, &opts).unwrap();
        let back = Skeleton {
            points: s.points.iter().map(|x| r.inverse() * (x - t)).collect(),
        };
        let off = back.hausdorff(&base);
        assert!(
            off < tolerance,
            "{name}: Hausdorff {off:e} to the skeleton of the original"
        );
    }
}
