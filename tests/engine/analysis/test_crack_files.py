#!/usr/bin/python3
"""The crack surface files read by real readers, and the renderer on good and bad run folders.

    test_crack_files.py WRITE_CRACK_FIXTURE RENDER_RUN_PY

1. A synthetic cone crack: cracks.xdmf opens with meshio (XDMF reader) and cracks.h5 with h5py;
   both give the triangle and point counts the writer reported, valid indices and depths >= 0.
2. An empty crack set: both readers see an empty surface, not an error.
3. The renderer writes all six pictures (valid PNGs) for the cone and the empty folder.
4. The renderer on a missing folder, a folder without files, a corrupt cracks.h5 and a corrupt
   force.csv exits non-zero with a "render_run:" message naming the file, and no traceback.
"""
import json
import os
import subprocess
import sys
import tempfile

import h5py
import meshio
import numpy as np

PICTURES = ["crack_perspective.png", "crack_front.png", "crack_side.png", "crack_top.png", "force.png", "energy.png"]
failures = []


def check(condition, what):
    if not condition:
        failures.append(what)
        print("FAIL: " + what)


def fixture(writer, folder, kind):
    out = subprocess.run([writer, folder, kind], check=True, capture_output=True, text=True).stdout
    return json.loads(out)


def read_back(folder, expected):
    mesh = meshio.read(os.path.join(folder, "cracks.xdmf"))
    triangles = [c.data for c in mesh.cells if c.type == "triangle"]
    tris = np.concatenate(triangles) if triangles else np.zeros((0, 3), dtype=int)
    check(len(tris) == expected["triangles"], "meshio triangles %d == %d" % (len(tris), expected["triangles"]))
    check(len(mesh.points) == expected["points"], "meshio points %d == %d" % (len(mesh.points), expected["points"]))
    if len(tris):
        check(tris.min() >= 0 and tris.max() < len(mesh.points), "meshio triangle indices inside the points")
        depth = np.concatenate(mesh.cell_data["depth"])
        check(len(depth) == len(tris) and depth.min() >= 0, "meshio depth per triangle, >= 0")
    with h5py.File(os.path.join(folder, "cracks.h5"), "r") as f:
        check(f["triangles"].shape == (expected["triangles"], 3), "h5py /triangles shape %s" % (f["triangles"].shape,))
        check(f["points"].shape == (expected["points"], 3), "h5py /points shape %s" % (f["points"].shape,))
        check(f["depth"].shape == (expected["triangles"],), "h5py /depth shape")
        check(f["edge"].shape == (expected["triangles"],), "h5py /edge shape")
        check(int(f.attrs["broken_boundaries"]) == expected["broken"], "h5py broken_boundaries attribute")
        check(int(f.attrs["format_version"]) == 1, "h5py format_version 1")
        if expected["triangles"]:
            pts = np.array(f["points"])
            box = np.array(f.attrs["box"])
            check(np.all(pts >= -1e-12) and np.all(pts <= box + 1e-12), "h5py points inside the plate box")
            y = pts[np.array(f["triangles"])][:, :, 1].mean(axis=1)
            check(np.allclose(np.array(f["depth"]), box[1] - y), "h5py depth = Y - y of the triangle centroid")


def render(script, folder):
    return subprocess.run([sys.executable, script, folder], capture_output=True, text=True, timeout=500)


def check_pictures(folder):
    for name in PICTURES:
        path = os.path.join(folder, "pictures", name)
        ok = os.path.exists(path)
        if ok:
            with open(path, "rb") as f:
                ok = f.read(8) == b"\x89PNG\r\n\x1a\n" and os.path.getsize(path) > 10000
        check(ok, "picture %s written as a PNG" % path)


def check_refused(script, folder, needle, what):
    r = render(script, folder)
    out = r.stderr + r.stdout
    check(r.returncode != 0, "%s: exit status %d != 0" % (what, r.returncode))
    check("render_run:" in out and needle in out, "%s: message names %r: %s" % (what, needle, out.strip()[:300]))
    check("Traceback" not in out, "%s: no traceback" % what)


def main():
    writer, script = sys.argv[1], sys.argv[2]
    with tempfile.TemporaryDirectory() as tmp:
        cone, empty = os.path.join(tmp, "cone"), os.path.join(tmp, "empty")
        expected = fixture(writer, cone, "cone")
        check(expected["triangles"] > 1000 and expected["class"] == "cone", "fixture: a cone of many triangles")
        read_back(cone, expected)
        expected_empty = fixture(writer, empty, "empty")
        check(expected_empty["triangles"] == 0, "fixture: the empty set has no triangles")
        read_back(empty, expected_empty)

        for folder in (cone, empty):
            r = render(script, folder)
            check(r.returncode == 0, "render %s: exit 0 (%s)" % (folder, r.stderr.strip()[:500]))
            check_pictures(folder)

        check_refused(script, os.path.join(tmp, "no_such_run"), "does not exist", "missing folder")
        bare = os.path.join(tmp, "bare")
        os.makedirs(bare)
        check_refused(script, bare, "cracks.h5 is missing", "folder without files")
        corrupt = os.path.join(tmp, "corrupt")
        fixture(writer, corrupt, "cone")
        with open(os.path.join(corrupt, "cracks.h5"), "r+b") as f:
            f.write(b"this is not HDF5 at all")
        with open(os.path.join(corrupt, "force.csv"), "a") as f:
            f.write("1e-9,garbage,,\n")
        check_refused(script, corrupt, "cracks.h5", "corrupt cracks.h5")
        check_refused(script, corrupt, "force.csv line", "corrupt force.csv")
    if failures:
        print("%d checks failed" % len(failures))
        return 1
    print("all crack file and renderer checks passed")
    return 0


if __name__ == "__main__":
    sys.exit(main())
