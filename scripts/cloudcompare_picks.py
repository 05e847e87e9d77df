#!/usr/bin/env python3
"""Picking lists in CloudCompare's point-list picking export format, for ffdkit-rsffd's reader.

The format is CloudCompare's own (github.com/CloudCompare/CloudCompare, qCC/ccPointListPickingDlg.cpp,
ccPointListPickingDlg::exportToASCII, at commit 0d385434ebbe2c61f23aee20a03c39ebc6e8d9ff): no
header; one picked point a line; fields separated by ','; a QTextStream with
setRealNumberPrecision(12) (Qt's SmartNotation: C's "%.12g"); lines ended by Qt::endl ("\n").
The point is its float (CCVector3) coordinates cast to double, the cloud's global shift and scale
undone (`P / scale - shift`, when the user answers Yes to "apply global shift/scale"). The four
menu entries write, before x,y,z:

    x,y,z                (nothing)
    local index,x,y,z    i + start index (the row's place in the list; start index set to 1 here)
    global index,x,y,z   the point's index in the cloud
    label name,x,y,z     the label's name, "Point #" + (i + start index) by default

Writes crates/rsffd/tests/data/cloudcompare/picks_{xyz,ixyz,gxyz,lxyz}.txt: four points of a scan
at a georeferenced origin (global shift (-500000, -4649000, 0), scale 1), the first three
labelled by default and the fourth renamed "rope hole, aft" (a comma inside a label).
crates/rsffd/src/project/pairs.rs reads them and checks the points against POINTS below
within the float precision of the shifted coordinates.

Usage (from the repository root):
    python3 scripts/cloudcompare_picks.py
"""

import pathlib
import struct

OUT = pathlib.Path("crates/rsffd/tests/data/cloudcompare")
SHIFT = (-500000.0, -4649000.0, 0.0)
START = 1
# (global point index, original x, y, z, label)
POINTS = [
    (17, 500123.2468, 4649876.5123, 102.3391, None),
    (4, 500124.0071, 4649877.7502, 101.9688, None),
    (2305, 500119.5013, 4649871.1249, 0.00001234, None),
    (981, 500120.6251, 4649880.0037, -3.4999, "rope hole, aft"),
]


def f32(x):
    """Round to the nearest float (CloudCompare stores coordinates as float)."""
    return struct.unpack("<f", struct.pack("<f", x))[0]


def main():
    OUT.mkdir(parents=True, exist_ok=True)
    rows = {"xyz": [], "ixyz": [], "gxyz": [], "lxyz": []}
    for i, (index, *xyz, label) in enumerate(POINTS):
        local = [f32(v + s) for v, s in zip(xyz, SHIFT)]
        coords = ",".join("%.12g" % (v / 1.0 - s) for v, s in zip(local, SHIFT))
        rows["xyz"].append(coords)
        rows["ixyz"].append(f"{i + START},{coords}")
        rows["gxyz"].append(f"{index},{coords}")
        rows["lxyz"].append(f"{label or 'Point #' + str(i + START)},{coords}")
    for form, lines in rows.items():
        (OUT / f"picks_{form}.txt").write_text("".join(line + "\n" for line in lines))


if __name__ == "__main__":
    main()
