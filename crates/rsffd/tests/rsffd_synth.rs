//! RS-FFD on synthetic planks with ground truth: the fitted directrix and
//! generator against the truth over curved, twisted, noisy, holed planks of 2 k to 30 k points;
//! flattening straight to 1e-9 and length-keeping to 1e-6; and a flattened bent plank against the
//! same points placed on the truly straight plank.

use ffdkit_geom::Vec3;
use ffdkit_geom::skeleton::Skeleton;
use ffdkit_rsffd::carry::carry_rotation;
use ffdkit_rsffd::deform::DeformedModel;
use ffdkit_rsffd::embed::embed;
use ffdkit_rsffd::fit::FitSettings;
use ffdkit_rsffd::flatten::{FlattenMode, flatten};
use ffdkit_rsffd::ruled::{RuledSurface, SkeletonMethod};
use ffdkit_synth::{
    Bend, Faces, PlankDims, PlankShape, SampleOptions, SyntheticPlank, Twist, sample_plank,
};

struct Case {
    dims: PlankDims,
    bend: Bend,
    twist: Twist,
    sample: SampleOptions,
}

fn cases() -> Vec<Case> {
    let d = |length, width, thickness| PlankDims {
        length,
        width,
        thickness,
    };
    vec![
        // 2 k points, all faces, S-curved, noisy.
        Case {
            dims: d(6.0, 0.3, 0.05),
            bend: Bend::SCurve { sagitta: 0.15 },
            twist: Twist::None,
            sample: SampleOptions {
                faces: Faces::All,
                density: 500.0,
                noise: 0.002,
                seed: 11,
                ..SampleOptions::default()
            },
        },
        // 30 k points, outer face, strongly bent, twisted, holes.
        Case {
            dims: d(12.0, 0.5, 0.06),
            bend: Bend::Arc { sagitta: 0.6 },
            twist: Twist::Linear { total: 0.3 },
            sample: SampleOptions {
                density: 5000.0,
                noise: 0.003,
                holes: 8,
                hole_radius: 0.1,
                seed: 12,
                ..SampleOptions::default()
            },
        },
        // 10 k points, gently bent the other way, twisted both ways, holes.
        Case {
            dims: d(9.0, 0.45, 0.05),
            bend: Bend::Arc { sagitta: -0.25 },
            twist: Twist::Profile(std::sync::Arc::new(|x: f64| 0.2 * (x / 3.0).sin())),
            sample: SampleOptions {
                density: 2500.0,
                noise: 0.002,
                holes: 5,
                seed: 13,
                ..SampleOptions::default()
            },
        },
    ]
}

fn sample(c: &Case) -> SyntheticPlank {
    sample_plank(
        PlankShape::new(c.dims, c.bend.clone(), c.twist.clone()).unwrap(),
        &c.sample,
    )
    .unwrap()
}

#[test]
fn fitted_directrix_and_generator_match_the_truth() {
    for (k, c) in cases().iter().enumerate() {
        let plank = sample(c);
        assert!(
            (2000..=30_000).contains(&plank.points.len()),
            "case {k}: {}",
            plank.points.len()
        );
        for method in [SkeletonMethod::L1, SkeletonMethod::Slices] {
            let r = RuledSurface::fit(
                &plank.points,
                &FitSettings {
                    skeleton: method,
                    ..FitSettings::default()
                },
            )
            .unwrap();
            let fitted = Skeleton {
                points: r.directrix().sample(400),
            };
            let truth = Skeleton {
                points: plank.shape.directrix(400),
            };
            let h = fitted.hausdorff(&truth);
            assert!(
                h < 0.01 * c.dims.length,
                "case {k} {method:?}: Hausdorff {h}"
            );
            // The truth for a single v along a twisted plank: the mean of the true widths.
            let w = plank.shape.generators(200).iter().sum::<Vec3>().normalize();
            let angle = r.generator().dot(&w).abs().min(1.0).acos().to_degrees();
            eprintln!("case {k} {method:?}: Hausdorff {h:.4} m, generator {angle:.3}°");
            assert!(
                angle < 2.0,
                "case {k} {method:?}: generator off by {angle}°"
            );
        }
    }
}

#[test]
fn flattening_is_straight_and_keeps_the_length() {
    for (k, c) in cases().iter().enumerate() {
        let plank = sample(c);
        let r = RuledSurface::fit(&plank.points, &FitSettings::default()).unwrap();
        for mode in [FlattenMode::KeepLength, FlattenMode::Projection] {
            let f = flatten(&r, mode).unwrap();
            let model = DeformedModel::new(&r, &f.params).unwrap();
            let pts: Vec<Vec3> = model.discrete_frames().iter().map(|(c, _)| *c).collect();
            let (a, b) = (pts[0], pts[pts.len() - 1]);
            let e = (b - a).normalize();
            let off = pts
                .iter()
                .map(|p| ((p - a) - e * (p - a).dot(&e)).norm())
                .fold(0.0, f64::max);
            assert!(
                off < 1e-9 * r.length(),
                "case {k} {mode:?}: {off} off the line"
            );
            assert_eq!(f.length_after, model.length());
            if mode == FlattenMode::KeepLength {
                assert!(
                    f.length_change().abs() < 1e-6,
                    "case {k}: {}",
                    f.length_change()
                );
            } else if !matches!(c.bend, Bend::Straight) {
                assert!(
                    f.length_change() < 0.0,
                    "case {k}: projection lengthened ({})",
                    f.length_change()
                );
            }
        }
    }
}

#[test]
fn a_flattened_bent_plank_is_the_straight_plank() {
    // Same flat local coordinates placed on the bent plank and on the straight one: flattening the
    // bent cloud must give the straight cloud up to a rigid motion.
    let dims = PlankDims {
        length: 12.0,
        width: 0.5,
        thickness: 0.06,
    };
    let bent = PlankShape::new(dims, Bend::Arc { sagitta: 0.6 }, Twist::None).unwrap();
    let plank = sample_plank(
        bent,
        &SampleOptions {
            density: 2000.0,
            seed: 21,
            ..SampleOptions::default()
        },
    )
    .unwrap();
    let straight = PlankShape::new(dims, Bend::Straight, Twist::None)
        .unwrap()
        .place(&plank.local);
    let r = RuledSurface::fit(&plank.points, &FitSettings::default()).unwrap();
    let f = flatten(&r, FlattenMode::KeepLength).unwrap();
    let flat = DeformedModel::new(&r, &f.params)
        .unwrap()
        .deform(&embed(&r, &plank.points));
    let centroid = |p: &[Vec3]| p.iter().sum::<Vec3>() / p.len() as f64;
    let (cs, cf) = (centroid(&straight), centroid(&flat));
    let rot = carry_rotation(&straight, &flat, 0.0);
    let rms = (straight
        .iter()
        .zip(&flat)
        .map(|(s, x)| (rot * (s - cs) + cf - x).norm_squared())
        .sum::<f64>()
        / flat.len() as f64)
        .sqrt();
    // Before flattening the same comparison is off by the bend.
    let rot0 = carry_rotation(&straight, &plank.points, 0.0);
    let c0 = centroid(&plank.points);
    let rms0 = (straight
        .iter()
        .zip(&plank.points)
        .map(|(s, x)| (rot0 * (s - cs) + c0 - x).norm_squared())
        .sum::<f64>()
        / flat.len() as f64)
        .sqrt();
    eprintln!("flattened vs straight: RMS {rms} m (bent: {rms0} m)");
    assert!(
        rms < 0.02,
        "flattened vs straight: RMS {rms} m (bent: {rms0} m)"
    );
    assert!(rms < 0.1 * rms0, "{rms} vs {rms0}");
}
