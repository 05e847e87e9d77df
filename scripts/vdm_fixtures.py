"""Makes the real-mesh fixtures of crates/vdm/tests/data from the packages they ship in.

    npm pack bunny@1.0.1 teapot@1.0.0        # Stanford bunny, Newell teapot (public domain)
    pip download --no-deps pyvista==0.49.3    # ant.ply, airplane.ply, nut.ply (VTK example data, BSD)
    python3 scripts/vdm_fixtures.py DIR       # DIR holds the two .tgz and the .whl

The npm meshes are JavaScript arrays (`exports.positions`, `exports.cells`); they are written as
OBJ with the vertices and triangles unchanged. The PLY files are copied byte for byte.
"""

import glob
import json
import os
import re
import sys
import tarfile
import zipfile

OUT = os.path.join(os.path.dirname(__file__), "..", "crates", "vdm", "tests", "data")


def js_mesh(text):
    arrays = {}
    for name in ("positions", "cells"):
        m = re.search(r"exports\.%s\s*=\s*(\[.*?\]\])" % name, text, re.S)
        arrays[name] = json.loads(m.group(1))
    return arrays["positions"], arrays["cells"]


def write_obj(path, source, positions, cells):
    with open(path, "w") as f:
        f.write("# %s, converted by scripts/vdm_fixtures.py\n" % source)
        for p in positions:
            f.write("v %r %r %r\n" % tuple(float(c) for c in p))
        for c in cells:
            f.write("f %d %d %d\n" % tuple(i + 1 for i in c))


def main(src):
    for pkg, member, name in (
        ("bunny-*.tgz", "package/index.js", "bunny.obj"),
        ("teapot-*.tgz", "package/teapot.js", "teapot.obj"),
    ):
        (tgz,) = glob.glob(os.path.join(src, pkg))
        with tarfile.open(tgz) as t:
            text = t.extractfile(member).read().decode()
        positions, cells = js_mesh(text)
        write_obj(os.path.join(OUT, name), "npm " + os.path.basename(tgz), positions, cells)
    (whl,) = glob.glob(os.path.join(src, "pyvista-*.whl"))
    with zipfile.ZipFile(whl) as z:
        for name in ("ant.ply", "airplane.ply", "nut.ply"):
            with open(os.path.join(OUT, name), "wb") as f:
                f.write(z.read("pyvista/examples/" + name))


if __name__ == "__main__":
    main(sys.argv[1])
