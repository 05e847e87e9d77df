//! Basis functions, curves and their derivatives against scipy.interpolate.BSpline.
//!
//! The fixture `tests/fixtures/bspline.json` is made by `scripts/spline_fixtures.py`.

use approx::assert_relative_eq;
use ffdkit_spline::{Curve3, KnotVector, Vector};
use serde_json::Value;

fn fixture() -> Value {
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/tests/fixtures/bspline.json");
    serde_json::from_str(&std::fs::read_to_string(path).expect("read fixture"))
        .expect("parse fixture")
}

fn floats(v: &Value) -> Vec<f64> {
    v.as_array()
        .expect("array")
        .iter()
        .map(|x| x.as_f64().expect("number"))
        .collect()
}

fn points(v: &Value) -> Vec<Vector<3>> {
    v.as_array()
        .expect("array")
        .iter()
        .map(|p| Vector::<3>::from_column_slice(&floats(p)))
        .collect()
}

/// Agreement to a few ulps of the value's magnitude (derivatives of quintics reach ~10³).
fn close(got: f64, want: f64) {
    assert_relative_eq!(got, want, epsilon = 1e-12, max_relative = 1e-12);
}

#[test]
fn basis_functions_and_derivatives_match_scipy() {
    let fx = fixture();
    for case in fx["open"].as_array().unwrap() {
        let degree = case["degree"].as_u64().unwrap() as usize;
        let knots = KnotVector::new(degree, floats(&case["knots"])).unwrap();
        let n = knots.num_basis();
        for (i, &t) in floats(&case["params"]).iter().enumerate() {
            let (first, ders) = knots.basis_derivs(t, 2);
            let (first0, values) = knots.basis(t);
            assert_eq!(first, first0);
            for (k, row) in ders.iter().enumerate() {
                let want = floats(&case["basis"][k][i]);
                assert_eq!(want.len(), n);
                for (b, &w) in want.iter().enumerate() {
                    let got = if (first..=first + degree).contains(&b) {
                        row[b - first]
                    } else {
                        0.0
                    };
                    close(got, w);
                    if k == 0 && (first..=first + degree).contains(&b) {
                        close(values[b - first], w);
                    }
                }
            }
        }
    }
}

#[test]
fn curve_points_and_derivatives_match_scipy() {
    let fx = fixture();
    for case in fx["open"].as_array().unwrap() {
        let degree = case["degree"].as_u64().unwrap() as usize;
        let knots = KnotVector::new(degree, floats(&case["knots"])).unwrap();
        let c = Curve3::new(knots, points(&case["ctrl"])).unwrap();
        check_curve(&c, case);
    }
}

#[test]
fn periodic_curves_match_scipy_with_wrapped_coefficients() {
    let fx = fixture();
    for case in fx["periodic"].as_array().unwrap() {
        let degree = case["degree"].as_u64().unwrap() as usize;
        let c = Curve3::periodic(degree, points(&case["ctrl"])).unwrap();
        check_curve(&c, case);
    }
}

fn check_curve(c: &Curve3, case: &Value) {
    let name = case["name"].as_str().unwrap();
    for (i, &t) in floats(&case["params"]).iter().enumerate() {
        let got = c.derivs(t);
        for (k, g) in got.iter().enumerate() {
            let want = floats(&case["curve"][k][i]);
            for d in 0..3 {
                assert!(
                    (g[d] - want[d]).abs() <= 1e-12 * (1.0 + want[d].abs()),
                    "{name}: t = {t}, derivative {k}, coordinate {d}: {} vs scipy {}",
                    g[d],
                    want[d]
                );
            }
            if k == 0 {
                assert_eq!(c.eval(t), *g, "{name}: eval and derivs disagree at t = {t}");
            }
            close(c.derivative(t, k)[0], want[0]);
        }
    }
}
