//! Skeleton tests on analytic clouds: a curved tube around a known helix, straight strips, a
//! sphere.

use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;

use super::*;

/// A helix of radius `R`, pitch parameter `P`, by arc length `s`: its point, tangent, normal and
/// binormal (the Frenet frame), exactly.
const R: f64 = 10.0;
const P: f64 = 2.0;

fn helix(s: f64) -> [Vec3; 4] {
    let rho = (R * R + P * P).sqrt();
    let a = s / rho;
    let p = Vec3::new(R * a.cos(), R * a.sin(), P * a);
    let t = Vec3::new(-R * a.sin(), R * a.cos(), P) / rho;
    let n = Vec3::new(-a.cos(), -a.sin(), 0.0);
    [p, t, n, t.cross(&n)]
}

/// `n` points uniformly (by area) on the tube of radius `r` around the helix, `s ∈ [0, len]`:
/// rejection sampling of the area element `(1 − κ r cos φ) ds dφ`.
fn tube(n: usize, r: f64, len: f64, seed: u64) -> Vec<Vec3> {
    let kappa = R / (R * R + P * P);
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let mut out = Vec::with_capacity(n);
    while out.len() < n {
        let s = rng.random::<f64>() * len;
        let phi = rng.random::<f64>() * std::f64::consts::TAU;
        if rng.random::<f64>() * (1.0 + kappa * r) <= 1.0 - kappa * r * phi.cos() {
            let [p, _, nn, b] = helix(s);
            out.push(p + r * (phi.cos() * nn + phi.sin() * b));
        }
    }
    out
}

fn centre_line(len: f64) -> Skeleton {
    Skeleton {
        points: (0..=20_000)
            .map(|k| helix(len * k as f64 / 20_000.0)[0])
            .collect(),
    }
}

#[test]
fn l1_skeleton_of_a_curved_tube_follows_its_centre_line() {
    let (r, len) = (0.1, 3.0);
    let truth = centre_line(len);
    let ends = [helix(0.0)[0], helix(len)[0]];
    for seed in 1..=4 {
        let cloud = tube(40_000, r, len, seed);
        let skel = l1_medial_skeleton(&cloud, &L1Options::default()).unwrap();
        let d: Vec<f64> = skel.points.iter().map(|p| truth.distance_to(p)).collect();
        // Every skeleton point — the re-centred L1 medians and the two ends extended to the
        // cloud's extremes — within 5 % of r of the true centre line.
        let worst = d.iter().copied().fold(0.0, f64::max);
        assert!(
            worst < 0.05 * r,
            "seed {seed}: worst distance {worst} ≥ 5 % of r = {r}"
        );
        let k = d.len();
        // Covers the length, end to end, in order along the helix.
        assert!(
            (skel.length() / len - 1.0).abs() < 0.03,
            "length {}",
            skel.length()
        );
        let gap = (skel.points[0] - ends[0])
            .norm()
            .max((skel.points[k - 1] - ends[1]).norm());
        assert!(
            gap < 0.03 * len,
            "seed {seed}: ends {gap} from the tube's ends"
        );
        let proj = |p: &Vec3| (p - ends[0]).dot(&(ends[1] - ends[0]));
        assert!(
            skel.points.windows(2).all(|w| proj(&w[1]) > proj(&w[0])),
            "not in order"
        );
    }
}

#[test]
fn l1_skeleton_is_deterministic_and_seed_dependent() {
    let cloud = tube(5000, 0.1, 3.0, 2);
    let a = l1_medial_skeleton(&cloud, &L1Options::default()).unwrap();
    let b = l1_medial_skeleton(&cloud, &L1Options::default()).unwrap();
    assert_eq!(a, b);
    let c = l1_medial_skeleton(
        &cloud,
        &L1Options {
            seed: 5,
            ..L1Options::default()
        },
    )
    .unwrap();
    assert_ne!(a, c);
}

#[test]
fn a_sphere_of_points_has_no_dominant_direction() {
    let mut rng = ChaCha8Rng::seed_from_u64(3);
    let sphere: Vec<Vec3> = (0..3000)
        .map(|_| {
            let v = Vec3::from_fn(|_, _| rng.random::<f64>() - 0.5);
            v.normalize()
        })
        .collect();
    for err in [
        l1_medial_skeleton(&sphere, &L1Options::default()).unwrap_err(),
        slice_skeleton(&sphere, 20).unwrap_err(),
    ] {
        let msg = err.to_string();
        assert!(
            msg.contains("no dominant direction") && msg.contains("λ1/λ0 = 0.9"),
            "{msg}"
        );
    }
}

#[test]
fn bad_input_is_refused_with_the_reason() {
    let few: Vec<Vec3> = (0..9).map(|i| Vec3::new(i as f64, 0.0, 0.0)).collect();
    let msg = slice_skeleton(&few, 4).unwrap_err().to_string();
    assert!(msg.contains("9 points given, at least 10"), "{msg}");
    let mut line: Vec<Vec3> = (0..100).map(|i| Vec3::new(i as f64, 0.0, 0.0)).collect();
    assert!(
        slice_skeleton(&line, 1)
            .unwrap_err()
            .to_string()
            .contains("at least 2")
    );
    line[17].y = f64::NAN;
    let err = l1_medial_skeleton(&line, &L1Options::default()).unwrap_err();
    assert!(
        matches!(err, GeomError::NonFinite { index: 17, .. }),
        "{err}"
    );
    let bad = L1Options {
        repulsion: 0.5,
        ..L1Options::default()
    };
    let msg = l1_medial_skeleton(&few, &bad).unwrap_err().to_string();
    assert!(
        msg.contains("L1Options.repulsion") && msg.contains("[0, 0.5)"),
        "{msg}"
    );
}

#[test]
fn slice_skeleton_of_a_straight_box_is_its_axis() {
    // Points on the surface of a 4 × 0.3 × 0.1 box along (1, 1, 0)/√2, symmetric in y and z
    // (pairs ±y and ±z at each sample), so every slice centroid lies on the axis.
    let mut rng = ChaCha8Rng::seed_from_u64(4);
    let (ax, wy, wz) = (
        Vec3::new(1.0, 1.0, 0.0).normalize(),
        Vec3::new(-1.0, 1.0, 0.0).normalize(),
        Vec3::z(),
    );
    let pts: Vec<Vec3> = (0..2000)
        .flat_map(|_| {
            let x = rng.random::<f64>() * 4.0;
            let y = (rng.random::<f64>() - 0.5) * 0.3;
            [1.0, -1.0].map(|s| x * ax + s * (y * wy + 0.05 * wz))
        })
        .collect();
    let skel = slice_skeleton(&pts, 40).unwrap();
    let (lo, hi) = pts.iter().fold((f64::MAX, f64::MIN), |(lo, hi), p| {
        (lo.min(p.dot(&ax)), hi.max(p.dot(&ax)))
    });
    let axis = Skeleton {
        points: vec![lo * ax, hi * ax],
    };
    assert!(skel.points.iter().all(|p| axis.distance_to(p) < 1e-12));
    assert!(skel.hausdorff(&axis) < 1e-12, "{}", skel.hausdorff(&axis));
    assert!(skel.points.windows(2).all(|w| (w[1] - w[0]).dot(&ax) > 0.0));
}

#[test]
fn skeleton_metrics_match_closed_forms() {
    let a = Skeleton {
        points: vec![
            Vec3::zeros(),
            Vec3::new(3.0, 0.0, 0.0),
            Vec3::new(3.0, 4.0, 0.0),
        ],
    };
    assert_eq!(a.length(), 7.0);
    assert_eq!(a.distance_to(&Vec3::new(1.0, 2.0, 0.0)), 2.0);
    assert_eq!(a.distance_to(&Vec3::new(-3.0, 4.0, 0.0)), 5.0);
    let b = Skeleton {
        points: vec![Vec3::new(0.0, 1.0, 0.0), Vec3::new(2.0, 1.0, 0.0)],
    };
    // From b: its vertices are 1 from a. From a: (3, 4) is √(1 + 9) from b's end (2, 1).
    assert_eq!(a.hausdorff(&b), 10f64.sqrt());
}
