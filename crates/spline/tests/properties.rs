//! Property tests: partition of unity, linear precision, derivatives against finite
//! differences, and `basis_weights` against `eval`, over random knot vectors and curves.
//! Seeded (fixed proptest RNG seed) and without failure files in the source tree.

use ffdkit_spline::{Curve3, KnotVector, Vector};
use proptest::prelude::*;
use proptest::test_runner::{Config, RngSeed};

fn config() -> Config {
    Config {
        cases: 200,
        rng_seed: RngSeed::Fixed(20261213),
        failure_persistence: None,
        ..Config::default()
    }
}

/// A clamped knot vector on `[0, 1]` of degree 1–5 with up to 8 random interior knots.
fn knot_vector() -> impl Strategy<Value = KnotVector> {
    (1usize..=5, proptest::collection::vec(0.01f64..0.99, 0..8)).prop_map(|(p, mut inner)| {
        inner.sort_by(f64::total_cmp);
        let mut k = vec![0.0; p + 1];
        k.extend(inner);
        k.extend(std::iter::repeat_n(1.0, p + 1));
        KnotVector::new(p, k).expect("valid clamped knots")
    })
}

/// A random curve in R³ on a random clamped knot vector.
fn curve() -> impl Strategy<Value = Curve3> {
    knot_vector().prop_flat_map(|k| {
        let n = k.num_basis();
        proptest::collection::vec(proptest::array::uniform3(-5.0f64..5.0), n).prop_map(move |c| {
            Curve3::new(k.clone(), c.into_iter().map(Vector::<3>::from).collect()).unwrap()
        })
    })
}

/// Distance from `t` to the nearest knot strictly inside the domain.
fn knot_gap(k: &KnotVector, t: f64) -> f64 {
    k.knots()
        .iter()
        .filter(|&&x| x > 0.0 && x < 1.0)
        .map(|x| (x - t).abs())
        .fold(f64::INFINITY, f64::min)
}

proptest! {
    #![proptest_config(config())]

    #[test]
    fn basis_is_a_nonnegative_partition_of_unity(k in knot_vector(), t in 0.0f64..=1.0) {
        let (_, ders) = k.basis_derivs(t, 2);
        prop_assert!((ders[0].iter().sum::<f64>() - 1.0).abs() < 1e-14);
        prop_assert!(ders[0].iter().all(|&v| v >= -1e-15));
        // Derivatives of Σ N_i = 1 vanish.
        let scale: f64 = ders[1].iter().map(|v| v.abs()).sum::<f64>() + 1.0;
        prop_assert!(ders[1].iter().sum::<f64>().abs() < 1e-12 * scale);
    }

    #[test]
    fn greville_abscissae_reproduce_the_parameter(k in knot_vector(), t in 0.0f64..=1.0) {
        let g = k.greville();
        let (first, n) = k.basis(t);
        let s: f64 = n.iter().enumerate().map(|(j, w)| w * g[first + j]).sum();
        prop_assert!((s - t).abs() < 1e-14);
    }

    #[test]
    fn derivatives_match_central_differences(c in curve(), t in 0.02f64..0.98) {
        let h = 1e-6;
        // Derivatives jump at knots for low degrees: keep the stencil inside one span.
        prop_assume!(knot_gap(c.knots(), t) > 2.0 * h);
        let [_, d1, d2] = c.derivs(t);
        let fd1 = (c.eval(t + h) - c.eval(t - h)) / (2.0 * h);
        let fd2 = (c.derivs(t + h)[1] - c.derivs(t - h)[1]) / (2.0 * h);
        // Central differences: error O(h²·|C'''|) + O(ε|C|/h).
        let tol1 = 1e-6 * (1.0 + d1.norm() + d2.norm());
        prop_assert!((d1 - fd1).norm() < tol1, "{d1:?} vs {fd1:?}");
        let tol2 = 1e-6 * (1.0 + d2.norm() + c.derivative(t, 3).norm());
        prop_assert!((d2 - fd2).norm() < tol2, "{d2:?} vs {fd2:?}");
        prop_assert_eq!(c.derivative(t, 1), d1);
    }

    #[test]
    fn basis_weights_reproduce_eval(c in curve(), t in 0.0f64..=1.0) {
        let s = c.basis_weights(t).iter().fold(Vector::<3>::zeros(), |a, &(i, w)| a + c.control_points()[i] * w);
        prop_assert!((s - c.eval(t)).norm() < 1e-13 * (1.0 + s.norm()));
    }

    #[test]
    fn periodic_basis_weights_reproduce_eval_and_wrap(
        p in 1usize..=4,
        ctrl in proptest::collection::vec(proptest::array::uniform3(-5.0f64..5.0), 6..12),
        t in -3.0f64..3.0,
    ) {
        let c = Curve3::periodic(p, ctrl.into_iter().map(Vector::<3>::from).collect()).unwrap();
        let w = c.basis_weights(t);
        prop_assert!((w.iter().map(|x| x.1).sum::<f64>() - 1.0).abs() < 1e-14);
        let s = w.iter().fold(Vector::<3>::zeros(), |a, &(i, x)| a + c.control_points()[i] * x);
        prop_assert!((s - c.eval(t)).norm() < 1e-13 * (1.0 + s.norm()));
        prop_assert!((c.eval(t) - c.eval(t + 1.0)).norm() < 1e-12 * (1.0 + s.norm()));
    }
}
