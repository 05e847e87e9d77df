#!/usr/bin/env python3
"""Point-in-polygon fixture for ffdkit-geom's winding-number tests, made by shapely.

Writes crates/geom/tests/fixtures/polygon_contains.json: random non-convex simple polygons
(star-shaped: sorted random angles, random radii), some with one star-shaped hole, half of them
clockwise, each with random query points and shapely's `contains` result for every point.
Points closer than MARGIN to the boundary are skipped, so boundary conventions play no part.

Usage (from the repository root):
    pip install shapely numpy
    python3 scripts/polygon_fixtures.py
"""

import json
import pathlib

import numpy as np
import shapely
from shapely.geometry import Point, Polygon

SEED = 20261213
N_POLYGONS = 24
N_QUERIES = 150
MARGIN = 1e-6
OUT = pathlib.Path(__file__).resolve().parent.parent / "crates/geom/tests/fixtures/polygon_contains.json"


def star(rng, n, r_min, r_max, centre, scale):
    """A simple star-shaped polygon (CCW) with n vertices, rounded to 6 decimals."""
    angles = np.sort(rng.uniform(0.0, 2.0 * np.pi, n))
    radii = rng.uniform(r_min, r_max, n) * scale
    xy = np.column_stack([centre[0] + radii * np.cos(angles), centre[1] + radii * np.sin(angles)])
    return np.round(xy, 6)


def main():
    rng = np.random.default_rng(SEED)
    cases = []
    for k in range(N_POLYGONS):
        centre = rng.uniform(-10.0, 10.0, 2)
        scale = rng.uniform(0.5, 5.0)
        n = int(rng.integers(5, 60))
        exterior = star(rng, n, 0.5, 1.0, centre, scale)
        holes = []
        if k % 3 == 2:
            # A hole inside the largest disc about the centre that the exterior encloses.
            inner = Polygon(exterior).exterior.distance(Point(centre)) / scale
            holes.append(star(rng, int(rng.integers(4, 20)), 0.3 * inner, 0.9 * inner, centre, scale))
        clockwise = k % 2 == 1
        if clockwise:
            exterior = exterior[::-1]
        # Holes run opposite to the exterior, as alpha-shape boundaries do.
        holes = [h if clockwise else h[::-1] for h in holes]
        poly = Polygon(exterior, holes)
        assert poly.is_valid, f"polygon {k} is not simple"
        lo = exterior.min(axis=0) - 0.2 * scale
        hi = exterior.max(axis=0) + 0.2 * scale
        points, contains = [], []
        while len(points) < N_QUERIES:
            q = np.round(rng.uniform(lo, hi), 6)
            p = Point(q)
            if poly.boundary.distance(p) < MARGIN:
                continue
            points.append(q.tolist())
            contains.append(bool(poly.contains(p)))
        cases.append(
            {
                "rings": [exterior.tolist()] + [h.tolist() for h in holes],
                "clockwise": clockwise,
                "points": points,
                "contains": contains,
            }
        )
    doc = {
        "generator": "scripts/polygon_fixtures.py",
        "shapely": shapely.__version__,
        "seed": SEED,
        "cases": cases,
    }
    OUT.parent.mkdir(parents=True, exist_ok=True)
    OUT.write_text(json.dumps(doc, separators=(",", ":")) + "\n")
    print(f"wrote {OUT} ({len(cases)} polygons, {len(cases) * N_QUERIES} queries)")


if __name__ == "__main__":
    main()
