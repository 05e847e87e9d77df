#!/usr/bin/env python3
"""Reads crates/geom/tests/fixtures/e57/ffdkit_written.e57 (written by ffdkit: run
`FFDKIT_REGENERATE_FIXTURES=1 cargo test --release -p ffdkit-geom --test io_e57` first) with
pye57, an independent reader over libE57Format, and writes what it reads to pye57_read.json:
cartesianX/Y/Z, intensity and colorRed/Green/Blue as stored (no intensity or colour scaling),
and the scan's intensityLimits. crates/geom/tests/io_e57.rs compares them with ffdkit's cloud.

Usage (from the repository root):
    pip install pye57
    python3 scripts/e57_fixtures.py
"""

import json
import pathlib

import pye57

DIR = pathlib.Path("crates/geom/tests/fixtures/e57")


def main():
    e57 = pye57.E57(str(DIR / "ffdkit_written.e57"))
    assert e57.scan_count == 1
    data = e57.read_scan_raw(0)
    header = e57.get_header(0)
    out = {
        name: data[name].tolist()
        for name in ("cartesianX", "cartesianY", "cartesianZ", "intensity", "colorRed", "colorGreen", "colorBlue")
    }
    limits = header.node["intensityLimits"]
    out["intensityLimits"] = [float(limits["intensityMinimum"].value()), float(limits["intensityMaximum"].value())]
    with open(DIR / "pye57_read.json", "w") as f:
        json.dump(out, f)


if __name__ == "__main__":
    main()
