#!/usr/bin/env python3
"""B-spline fixture for ffdkit-spline's oracle tests, made by scipy.interpolate.BSpline.

Writes crates/spline/tests/fixtures/bspline.json:
  - "open": knot vectors of degree 1, 2, 3 and 5 (clamped, non-uniform with a double interior
    knot, and unclamped on a domain other than [0, 1]); at parameters that include the domain
    ends, interior knots and random values: every basis function and its first and second
    derivatives (BSpline with identity coefficients), and a random 3D curve with its first and
    second derivatives;
  - "periodic": uniform closed curves (control points not repeated) evaluated by scipy with the
    extended knot vector (k - p) / n and wrapped coefficients, at parameters inside and outside
    [0, 1) (extrapolate="periodic").

Usage (from the repository root):
    pip install scipy numpy
    python3 scripts/spline_fixtures.py
"""

import json
import pathlib

import numpy as np
import scipy
from scipy.interpolate import BSpline

SEED = 20261213
OUT = pathlib.Path(__file__).resolve().parent.parent / "crates/spline/tests/fixtures/bspline.json"


def clamped(p, n):
    """Open-uniform knots on [0, 1] for n control points (as ffdkit's KnotVector::clamped)."""
    inner = [i / (n - p) for i in range(1, n - p)]
    return [0.0] * (p + 1) + inner + [1.0] * (p + 1)


def open_case(rng, name, p, knots):
    t = np.array(knots, dtype=float)
    n = len(t) - p - 1
    a, b = t[p], t[n]
    params = [a, b] + [k for k in sorted(set(knots)) if a < k < b] + list(rng.uniform(a, b, 12))
    x = np.array(params)
    eye = BSpline(t, np.eye(n), p)
    basis = [eye(x, nu=k).tolist() for k in range(3)]
    ctrl = rng.uniform(-2.0, 2.0, (n, 3))
    curve = BSpline(t, ctrl, p)
    points = [curve(x, nu=k).tolist() for k in range(3)]
    return {
        "name": name,
        "degree": p,
        "knots": list(knots),
        "params": params,
        "basis": basis,
        "ctrl": ctrl.tolist(),
        "curve": points,
    }


def periodic_case(rng, name, p, n):
    t = (np.arange(n + 2 * p + 1) - p) / n
    ctrl = rng.uniform(-2.0, 2.0, (n, 3))
    wrapped = ctrl[np.arange(n + p) % n]
    curve = BSpline(t, wrapped, p, extrapolate="periodic")
    params = [0.0, 0.5, 1.0 / n, -0.25, 1.75, 3.1] + list(rng.uniform(0.0, 1.0, 10))
    x = np.array(params)
    return {
        "name": name,
        "degree": p,
        "ctrl": ctrl.tolist(),
        "params": params,
        "curve": [curve(x, nu=k).tolist() for k in range(3)],
    }


def main():
    rng = np.random.default_rng(SEED)
    cases = [
        open_case(rng, "clamped cubic, 7 control points", 3, clamped(3, 7)),
        open_case(
            rng,
            "cubic, non-uniform with a double knot",
            3,
            [0.0, 0.0, 0.0, 0.0, 0.2, 0.5, 0.5, 0.8, 1.0, 1.0, 1.0, 1.0],
        ),
        open_case(
            rng,
            "quadratic, unclamped, domain [0, 1.5]",
            2,
            [-1.0, -0.5, 0.0, 0.3, 1.1, 1.5, 2.4, 3.0],
        ),
        open_case(rng, "clamped linear, 5 control points", 1, clamped(1, 5)),
        open_case(rng, "clamped quintic, 9 control points", 5, clamped(5, 9)),
    ]
    periodic = [
        periodic_case(rng, "periodic cubic, 8 control points", 3, 8),
        periodic_case(rng, "periodic quadratic, 5 control points", 2, 5),
    ]
    fixture = {
        "generator": f"scripts/spline_fixtures.py (scipy {scipy.__version__}, numpy {np.__version__}, seed {SEED})",
        "open": cases,
        "periodic": periodic,
    }
    OUT.parent.mkdir(parents=True, exist_ok=True)
    OUT.write_text(json.dumps(fixture, indent=1) + "\n")
    print(f"wrote {OUT}")


if __name__ == "__main__":
    main()
