#!/usr/bin/env python3
"""PLY fixtures for ffdkit-geom's reader, written by plyfile (an independent PLY implementation).

Writes crates/geom/tests/fixtures/ply/plyfile_{ascii,binary_little_endian,binary_big_endian}.ply:
7 vertices with x (float32), y (float64), z (float32), red (uint8), nx (float32), intensity
(uint16); an unknown element `material` with a float list (to be skipped); faces given as a
quad, a triangle and a pentagon (uchar count, int32 indices). The values follow closed formulas
that crates/geom/tests/io_ply.rs recomputes:

    x = float32(i) * float32(0.1)     y = -i / 3 (float64)     z = float32(i * i) / 1024
    red = 30 i     nx = (i - 3) / 4     intensity = 1000 i + 7

Usage (from the repository root):
    pip install plyfile numpy
    python3 scripts/ply_fixtures.py
"""

import pathlib

import numpy as np
from plyfile import PlyData, PlyElement

N = 7
OUT = pathlib.Path("crates/geom/tests/fixtures/ply")


def main():
    i = np.arange(N)
    vertex = np.empty(
        N,
        dtype=[("x", "f4"), ("y", "f8"), ("z", "f4"), ("red", "u1"), ("nx", "f4"), ("intensity", "u2")],
    )
    vertex["x"] = i.astype(np.float32) * np.float32(0.1)
    vertex["y"] = -i / 3.0
    vertex["z"] = (i * i).astype(np.float32) / np.float32(1024)
    vertex["red"] = 30 * i
    vertex["nx"] = (i - 3) / 4.0
    vertex["intensity"] = 1000 * i + 7
    material = np.empty(1, dtype=[("coeffs", "O")])
    material["coeffs"][0] = np.array([0.5, 0.25], dtype=np.float32)
    faces = np.empty(3, dtype=[("vertex_indices", "O")])
    for k, f in enumerate([[0, 1, 2, 3], [2, 3, 4], [4, 5, 6, 0, 1]]):
        faces["vertex_indices"][k] = np.array(f, dtype=np.int32)
    elements = [
        PlyElement.describe(vertex, "vertex"),
        PlyElement.describe(material, "material", val_types={"coeffs": "f4"}),
        PlyElement.describe(faces, "face", val_types={"vertex_indices": "i4"}),
    ]
    OUT.mkdir(parents=True, exist_ok=True)
    for name, text, byte_order in [
        ("ascii", True, "="),
        ("binary_little_endian", False, "<"),
        ("binary_big_endian", False, ">"),
    ]:
        PlyData(elements, text=text, byte_order=byte_order, comments=["made by scripts/ply_fixtures.py"]).write(
            str(OUT / f"plyfile_{name}.ply")
        )


if __name__ == "__main__":
    main()
