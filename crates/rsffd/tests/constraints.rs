//! The constraint terms of Eq. 14–21 against closed forms, an independent rotation
//! construction (nalgebra's axis–angle), rigid-motion invariance and finite differences.

use std::f64::consts::{FRAC_PI_2, PI};

use approx::assert_relative_eq;
use ffdkit_geom::Vec3;
use ffdkit_rsffd::RsffdError;
use ffdkit_rsffd::constraints::{
    ConstraintParams, FramePoint, KINK_FRACTION, TimberConstraints, UniformForm, sigmoid,
};
use ffdkit_rsffd::euler::{euler_321, rotation_321};
use nalgebra::{Matrix3, Rotation3, Unit};
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;

/// A gently bent, twisted timber of length ≈ 6 along x with `n` discrete points: tangent rows
/// `l1`, generators `l2` Gram–Schmidt of a twisted up-vector, `l3 = l1 × l2`.
fn timber(n: usize, bend: f64, twist: f64) -> Vec<FramePoint> {
    (0..n)
        .map(|j| {
            let b = j as f64 / (n - 1) as f64;
            let c = Vec3::new(6.0 * b, bend * (PI * b).sin(), 0.3 * bend * b * b);
            let d = Vec3::new(6.0, bend * PI * (PI * b).cos(), 0.6 * bend * b);
            frame_point(c, d, twist * b)
        })
        .collect()
}

fn frame_point(c: Vec3, tangent: Vec3, alpha: f64) -> FramePoint {
    let l1 = tangent.normalize();
    let up = Vec3::new(0.0, alpha.cos(), alpha.sin());
    let l2 = (up - l1 * l1.dot(&up)).normalize();
    let l3 = l1.cross(&l2);
    (
        c,
        Matrix3::from_rows(&[l1.transpose(), l2.transpose(), l3.transpose()]),
    )
}

fn rigid(state: &[FramePoint], rot: &Rotation3<f64>, shift: Vec3) -> Vec<FramePoint> {
    // A frame's rows are world vectors: each turns with the rotation, L' = L Rᵀ.
    state
        .iter()
        .map(|(c, l)| (rot * c + shift, l * rot.matrix().transpose()))
        .collect()
}

fn residuals(tc: &TimberConstraints, state: &[FramePoint], p: &ConstraintParams) -> Vec<f64> {
    residuals_and_floor(tc, state, p).0
}

fn residuals_and_floor(
    tc: &TimberConstraints,
    state: &[FramePoint],
    p: &ConstraintParams,
) -> (Vec<f64>, f64) {
    let mut r = vec![0.0; tc.num_residuals()];
    let floor = tc.residuals(state, p, &mut r);
    (r, floor)
}

#[test]
fn rest_state_costs_the_floor_alone() {
    let rest = timber(20, 0.4, 0.2);
    let tc = TimberConstraints::new(&rest).unwrap();
    let p = ConstraintParams::default();
    assert_eq!(tc.num_residuals(), 1 + 4 * 19);
    let dev = tc.deviations(&rest, p.uniform_form);
    assert_eq!(dev.total, 0.0);
    assert!(dev.uniform.iter().all(|&d| d.abs() < 1e-14));
    assert!(dev.bending.iter().flatten().all(|&d| d < 1e-14));
    // Every residual vanishes; the floor is Σ w ς_a(−th), ε_cons of the rest state.
    let (r, floor) = residuals_and_floor(&tc, &rest, &p);
    assert!(r.iter().all(|v| v.abs() < 1e-5), "{r:?}");
    let a = p.sigmoid_a;
    let expected = sigmoid(p.total_a(), -p.total_threshold)
        + 19.0 * sigmoid(a, -p.uniform_threshold)
        + 57.0 * sigmoid(a, -p.bending_threshold);
    assert_relative_eq!(floor, expected, max_relative = 1e-14);
    let s = tc.summary(&rest, &p);
    assert!(!s.violated());
    assert_relative_eq!(
        s.cost,
        r.iter().map(|v| v * v).sum::<f64>() + floor,
        max_relative = 1e-9
    );
}

#[test]
fn squared_residuals_plus_floor_are_the_smoothed_cost() {
    // Σ r² + floor = Σ w ς_a(|Δ|_ε − th) (Eq. 18 with |Δ|_ε = sqrt(Δ² + ε²) − ε), for states on
    // both sides of the thresholds, against the deviations summed here.
    let rest = timber(10, 0.4, 0.2);
    let tc = TimberConstraints::new(&rest).unwrap();
    let p = ConstraintParams::default();
    let smooth = |d: f64, th: f64| {
        let eps = KINK_FRACTION * th;
        (d * d + eps * eps).sqrt() - eps
    };
    for (bend, twist, stretch) in [(0.42, 0.21, 1.001), (0.6, 0.5, 1.03), (0.4, 0.2, 0.99)] {
        let state: Vec<FramePoint> = timber(10, bend, twist)
            .iter()
            .map(|(c, l)| (c * stretch, *l))
            .collect();
        let dev = tc.deviations(&state, p.uniform_form);
        let w = &p.weights;
        let mut expected = w.total
            * sigmoid(
                p.total_a(),
                smooth(dev.total, p.total_threshold) - p.total_threshold,
            );
        for d in &dev.uniform {
            expected += w.uniform
                * sigmoid(
                    p.sigmoid_a,
                    smooth(*d, p.uniform_threshold) - p.uniform_threshold,
                );
        }
        for d in dev.bending.iter().flatten() {
            expected += w.bending
                * sigmoid(
                    p.sigmoid_a,
                    smooth(*d, p.bending_threshold) - p.bending_threshold,
                );
        }
        let (r, floor) = residuals_and_floor(&tc, &state, &p);
        let sum = r.iter().map(|v| v * v).sum::<f64>() + floor;
        assert_relative_eq!(sum, expected, max_relative = 1e-12);
        // |Δ|_ε ≤ |Δ| and ς_a rises: the literal cost is never below the smoothed one.
        assert!(tc.summary(&state, &p).cost >= sum);
    }
}

#[test]
fn rigid_motion_costs_nothing() {
    let rest = timber(15, 0.5, 0.3);
    let tc = TimberConstraints::new(&rest).unwrap();
    let p = ConstraintParams::default();
    let rot = Rotation3::from_axis_angle(&Unit::new_normalize(Vec3::new(0.3, -1.0, 0.7)), 2.1);
    let moved = rigid(&rest, &rot, Vec3::new(4.0, -2.0, 9.0));
    let dev = tc.deviations(&moved, p.uniform_form);
    assert!(dev.total < 1e-14);
    assert!(dev.uniform.iter().all(|&d| d < 1e-12));
    assert!(
        dev.bending.iter().flatten().all(|&d| d < 1e-12),
        "{:?}",
        dev.bending
    );
    let (r0, r1) = (residuals(&tc, &rest, &p), residuals(&tc, &moved, &p));
    assert_relative_eq!(r0.as_slice(), r1.as_slice(), max_relative = 1e-9);
}

#[test]
fn stretched_timber_violates_total_elasticity() {
    let rest = timber(30, 0.3, 0.1);
    let tc = TimberConstraints::new(&rest).unwrap();
    let p = ConstraintParams::default();
    // Scaling every point by 1.01 about the origin stretches every segment by 1 %.
    let stretched: Vec<FramePoint> = rest.iter().map(|(c, l)| (c * 1.01, *l)).collect();
    let dev = tc.deviations(&stretched, p.uniform_form);
    assert_relative_eq!(dev.total, 0.01, max_relative = 1e-10);
    assert!(
        dev.uniform.iter().all(|&d| d < 1e-12),
        "a uniform stretch keeps ζ_j"
    );
    let s = tc.summary(&stretched, &p);
    assert_eq!(
        (
            s.total_violations,
            s.uniform_violations,
            s.bending_violations
        ),
        (1, 0, 0)
    );
    assert_relative_eq!(
        s.f_tel,
        sigmoid(p.sigmoid_a, 0.01 - 0.005),
        max_relative = 1e-8
    );
    assert_relative_eq!(s.max_total, 0.01, max_relative = 1e-10);
}

#[test]
fn local_stretch_in_relative_and_absolute_form() {
    // A straight timber of 4 unit segments; the first is stretched to 1.2.
    let pt = |x: f64| (Vec3::new(x, 0.0, 0.0), Matrix3::identity());
    let rest: Vec<FramePoint> = [0.0, 1.0, 2.0, 3.0, 4.0].map(pt).to_vec();
    let current: Vec<FramePoint> = [0.0, 1.2, 2.2, 3.2, 4.2].map(pt).to_vec();
    let tc = TimberConstraints::new(&rest).unwrap();
    let rel = tc.deviations(&current, UniformForm::Relative);
    let abs = tc.deviations(&current, UniformForm::Absolute);
    // ζ = (1.2, 1, 1, 1)/4.2, ζ̃ = 1/4.
    assert_relative_eq!(rel.total, 0.05, max_relative = 1e-12);
    assert_relative_eq!(rel.uniform[0], 4.8 / 4.2 - 1.0, max_relative = 1e-12);
    assert_relative_eq!(rel.uniform[2], 1.0 - 4.0 / 4.2, max_relative = 1e-12);
    assert_relative_eq!(abs.uniform[0], 1.2 / 4.2 - 0.25, max_relative = 1e-12);
    assert_relative_eq!(abs.uniform[1], 0.25 - 1.0 / 4.2, max_relative = 1e-12);
}

#[test]
fn kink_at_one_joint_violates_bending_there_only() {
    let rest = timber(12, 0.0, 0.0);
    let tc = TimberConstraints::new(&rest).unwrap();
    let p = ConstraintParams::default();
    // Turn the frames after point 5 by 0.1 rad about their own l3 (an in-plane bend).
    let mut current = rest.clone();
    for (_, l) in current.iter_mut().skip(6) {
        let l3 = Unit::new_normalize(l.row(2).transpose());
        *l *= Rotation3::from_axis_angle(&l3, 0.1).matrix().transpose();
    }
    let dev = tc.deviations(&current, p.uniform_form);
    for (j, b) in dev.bending.iter().enumerate() {
        let expected = if j == 5 { [0.0, 0.0, 0.1] } else { [0.0; 3] };
        assert_relative_eq!(b.as_slice(), expected.as_slice(), epsilon = 1e-12);
    }
    assert_eq!(tc.summary(&current, &p).bending_violations, 1);
}

#[test]
fn angle_differences_wrap_across_pi() {
    let l0 = Matrix3::identity();
    let pair = |angle: f64| -> Vec<FramePoint> {
        // M = L_0 L_1ᵀ = R_1(angle) ⇒ L_1 = R_1(angle)ᵀ.
        let l1 = rotation_321([angle, 0.0, 0.0]).transpose();
        vec![(Vec3::zeros(), l0), (Vec3::new(1.0, 0.0, 0.0), l1)]
    };
    let tc = TimberConstraints::new(&pair(PI - 0.01)).unwrap();
    let dev = tc.deviations(&pair(-PI + 0.01), UniformForm::Relative);
    assert_relative_eq!(dev.bending[0][0], 0.02, max_relative = 1e-9);
}

#[test]
fn euler_321_round_trips_and_matches_eq_16() {
    let mut rng = ChaCha8Rng::seed_from_u64(21);
    for _ in 0..200 {
        let theta = [
            rng.random_range(-PI..PI),
            rng.random_range(-FRAC_PI_2 + 1e-3..FRAC_PI_2 - 1e-3),
            rng.random_range(-PI..PI),
        ];
        let m = rotation_321(theta);
        assert_relative_eq!(euler_321(&m).as_slice(), theta.as_slice(), epsilon = 1e-9);

        // Eq. 16 literally: a random frame L_j, its successor L_{j+1} = Mᵀ L_j (so that
        // L_j L_{j+1}ᵀ = M) must be L_j's axes turned by R(θ3, l3) R(θ2, l2) R(θ1, l1), the
        // rotations taken about L_j's axes in world space.
        let axis = Unit::new_normalize(Vec3::new(
            rng.random_range(-1.0..1.0),
            rng.random_range(-1.0..1.0),
            rng.random_range(-1.0..1.0),
        ));
        let lj = *Rotation3::from_axis_angle(&axis, rng.random_range(-PI..PI)).matrix();
        let lk = m.transpose() * lj;
        let about = |k: usize, t: f64| {
            Rotation3::from_axis_angle(&Unit::new_normalize(lj.row(k).transpose()), t)
        };
        let q = about(2, theta[2]) * about(1, theta[1]) * about(0, theta[0]);
        for k in 0..3 {
            let turned = q * lj.row(k).transpose();
            assert_relative_eq!(
                turned.as_slice(),
                lk.row(k).transpose().as_slice(),
                epsilon = 1e-12
            );
        }
    }
}

#[test]
fn sigmoid_and_residuals_are_finite_at_extremes() {
    assert_eq!(sigmoid(100.0, 1e308), 1.0);
    assert_eq!(sigmoid(100.0, -1e308), 0.0);
    assert_relative_eq!(
        sigmoid(100.0, 0.01),
        1.0 / (1.0 + (-1f64).exp()),
        max_relative = 1e-15
    );
    // A state stretched a hundredfold: every residual and derivative finite, none above √w.
    let rest = timber(6, 0.3, 0.2);
    let tc = TimberConstraints::new(&rest).unwrap();
    let p = ConstraintParams::default();
    for scale in [1e-6, 100.0, 1e150] {
        let state: Vec<FramePoint> = rest.iter().map(|(c, l)| (c * scale, *l)).collect();
        let r = residuals(&tc, &state, &p);
        assert!(
            r.iter().all(|v| v.is_finite() && (0.0..=1.0).contains(v)),
            "{r:?}"
        );
        let mut jac = nalgebra::DMatrix::zeros(tc.num_residuals(), 12 * 6);
        tc.jacobian(&state, &p, &unit_tangents(6), &mut jac);
        assert!(jac.iter().all(|v| v.is_finite()), "scale {scale}");
    }
}

/// The state as one flat vector, 12 entries per point: `c_j`, then `L_j` row-major.
fn flatten(state: &[FramePoint]) -> Vec<f64> {
    state
        .iter()
        .flat_map(|(c, l)| {
            let mut v = c.as_slice().to_vec();
            v.extend((0..3).flat_map(|a| (0..3).map(move |b| l[(a, b)])));
            v
        })
        .collect()
}

fn unflatten(v: &[f64]) -> Vec<FramePoint> {
    v.chunks(12)
        .map(|s| {
            (
                Vec3::new(s[0], s[1], s[2]),
                Matrix3::from_row_slice(&s[3..]),
            )
        })
        .collect()
}

/// One unit tangent per entry of [`flatten`]'s vector, for `n` points.
fn unit_tangents(n: usize) -> Vec<Vec<FramePoint>> {
    (0..12 * n)
        .map(|k| {
            let mut v = vec![0.0; 12 * n];
            v[k] = 1.0;
            unflatten(&v)
        })
        .collect()
}

fn check_jacobian(form: UniformForm) {
    let rest = timber(8, 0.4, 0.3);
    let tc = TimberConstraints::new(&rest).unwrap();
    // Soft sigmoid and thresholds near the deviations so every term is in its transition.
    let p = ConstraintParams {
        sigmoid_a: 20.0,
        total_threshold: 0.01,
        uniform_threshold: 0.02,
        bending_threshold: 0.02,
        uniform_form: form,
        ..ConstraintParams::default()
    };
    // A different bend and twist, stretched, plus noise: no deviation sits at a kink.
    let mut rng = ChaCha8Rng::seed_from_u64(5);
    let mut x = flatten(&timber(8, 0.55, 0.45));
    for v in &mut x {
        *v = *v * 1.02 + rng.random_range(-0.01..0.01);
    }
    let current = unflatten(&x);
    let mut analytic = nalgebra::DMatrix::<f64>::zeros(tc.num_residuals(), x.len());
    tc.jacobian(&current, &p, &unit_tangents(8), &mut analytic);
    let h = 1e-6;
    for k in 0..x.len() {
        let mut xp = x.clone();
        xp[k] += h;
        let rp = residuals(&tc, &unflatten(&xp), &p);
        xp[k] -= 2.0 * h;
        let rm = residuals(&tc, &unflatten(&xp), &p);
        for i in 0..rp.len() {
            let fd = (rp[i] - rm[i]) / (2.0 * h);
            let an: f64 = analytic[(i, k)];
            assert!(
                (fd - an).abs() <= 1e-6 * (1.0 + an.abs()),
                "row {i} col {k}: analytic {an}, fd {fd}"
            );
        }
    }
    assert!(
        analytic.amax() > 0.1,
        "the test state must exercise the derivatives"
    );
}

#[test]
fn jacobian_matches_finite_differences_relative_form() {
    check_jacobian(UniformForm::Relative);
}

#[test]
fn jacobian_matches_finite_differences_absolute_form() {
    check_jacobian(UniformForm::Absolute);
}

#[test]
fn degenerate_rest_states_are_errors() {
    let one = vec![(Vec3::zeros(), Matrix3::identity())];
    assert!(matches!(
        TimberConstraints::new(&one),
        Err(RsffdError::DegenerateRest { point: 1, .. })
    ));
    let mut twin = timber(5, 0.1, 0.0);
    twin[3].0 = twin[2].0;
    assert!(matches!(
        TimberConstraints::new(&twin),
        Err(RsffdError::DegenerateRest { point: 2, .. })
    ));
    let mut nan = timber(5, 0.1, 0.0);
    nan[4].1[(1, 1)] = f64::NAN;
    assert!(matches!(
        TimberConstraints::new(&nan),
        Err(RsffdError::DegenerateRest { point: 4, .. })
    ));
}

#[test]
fn jacobian_along_tangents_is_the_chain_rule_through_the_state() {
    // The state an affine function of 5 parameters: state(q) = s0 + A q; tangents = A's columns.
    let rest = timber(6, 0.3, 0.2);
    let tc = TimberConstraints::new(&rest).unwrap();
    let p = ConstraintParams {
        sigmoid_a: 20.0,
        ..ConstraintParams::default()
    };
    let mut rng = ChaCha8Rng::seed_from_u64(9);
    let s0 = flatten(&timber(6, 0.45, 0.35));
    let a = nalgebra::DMatrix::<f64>::from_fn(s0.len(), 5, |_, _| rng.random_range(-0.05..0.05));
    let q0 = [0.1, -0.2, 0.3, 0.05, -0.1];
    let state = |q: &[f64]| -> Vec<FramePoint> {
        let dq = nalgebra::DVector::from_column_slice(q);
        let s: Vec<f64> = (&a * dq).iter().zip(&s0).map(|(d, s)| s + d).collect();
        unflatten(&s)
    };
    let tangents: Vec<Vec<FramePoint>> = a.column_iter().map(|c| unflatten(c.as_slice())).collect();
    let mut jac = nalgebra::DMatrix::zeros(tc.num_residuals(), 5);
    tc.jacobian(&state(&q0), &p, &tangents, &mut jac);
    let h = 1e-6;
    let mut checked = 0;
    for k in 0..5 {
        let (mut qp, mut qm) = (q0, q0);
        qp[k] += h;
        qm[k] -= h;
        let (rp, rm) = (
            residuals(&tc, &state(&qp), &p),
            residuals(&tc, &state(&qm), &p),
        );
        for i in 0..tc.num_residuals() {
            let an = jac[(i, k)];
            let fd = (rp[i] - rm[i]) / (2.0 * h);
            assert!(
                (fd - an).abs() <= 1e-6 * (1.0 + an.abs()),
                "row {i} param {k}: analytic {an}, fd {fd}"
            );
            checked += usize::from(an.abs() > 1e-3);
        }
    }
    assert!(checked > 20, "too few non-trivial derivatives ({checked})");
}
