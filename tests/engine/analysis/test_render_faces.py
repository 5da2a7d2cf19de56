#!/usr/bin/python3
"""The renderer's fast triangle artist draws what matplotlib's own collections draw.

    test_render_faces.py RENDER_RUN_PY

render_run.py draws crack faces through one Gouraud-triangle call (flat_triangles) instead of a
PolyCollection or, in the perspective view, a Poly3DCollection. On random overlapping triangles with
random colours, in painter's order, each picture must match the one matplotlib's collection draws
inside the faces (edge pixels are antialiased otherwise), and must differ from a blank axes and from
the faces drawn in the reverse order (so the order and the colours count; the comparison with
Poly3DCollection checks the projection and its sort).
The artist must stay out of the tight bounding box and report an empty extent: a collection without
Path objects once crashed savefig(bbox_inches="tight") where the clip box and the axes' box differed
in their last bits, so that the layout asked it for its extent (get_window_extent, called here).
"""
import importlib.util
import io
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
from matplotlib.collections import PolyCollection  # noqa: E402
from mpl_toolkits.mplot3d.art3d import Poly3DCollection  # noqa: E402

failures = []


def check(condition, what):
    print(("ok: " if condition else "FAIL: ") + what)
    if not condition:
        failures.append(what)


def pixels(fig):
    buf = io.BytesIO()
    fig.savefig(buf, format="png", dpi=150)  # not "tight": a PolyCollection's faces past the limits would move it
    plt.close(fig)
    buf.seek(0)
    return plt.imread(buf)[:, :, :3]


def near_an_edge(x):
    """Pixels within one pixel of a change of colour."""
    padded = np.pad(x, ((1, 1), (1, 1), (0, 0)), mode="edge")
    edge = np.zeros(x.shape[:2], dtype=bool)
    for dy in (0, 1, 2):
        for dx in (0, 1, 2):
            edge |= np.any(np.abs(x - padded[dy:dy + x.shape[0], dx:dx + x.shape[1]]) > 2.0 / 255, axis=2)
    return edge


def differing(a, b):
    """The share of the pixels inside faces (away from every edge in either picture) whose colours differ.
    Agg fills the edge pixels of a Gouraud triangle (antialiased) otherwise than a path's; inside a face
    the colour is the face's, so a wrong colour, order or projection shows there."""
    if a.shape != b.shape:
        return 1.0
    inside = ~(near_an_edge(a) | near_an_edge(b))
    return float(np.mean(np.any(np.abs(a - b) > 2.0 / 255, axis=2) & inside) / max(np.mean(inside), 1e-9))


def picture_2d(add_faces):
    fig, ax = plt.subplots(figsize=(4, 4))
    add_faces(ax)
    ax.set_xlim(-0.1, 1.1)  # faces reach past the limits: clipped as a collection is
    ax.set_ylim(-0.1, 1.0)
    return pixels(fig)


def picture_3d(add_faces):
    fig = plt.figure(figsize=(4, 4))
    ax = fig.add_subplot(projection="3d", proj_type="persp")
    add_faces(ax)
    ax.set_xlim(0, 1), ax.set_ylim(0, 1), ax.set_zlim(0, 1)
    ax.view_init(elev=30, azim=118)
    return pixels(fig)


def main():
    spec = importlib.util.spec_from_file_location("render_run", sys.argv[1])
    render_run = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(render_run)
    rng = np.random.default_rng(7)
    n = 60  # large faces: edge pixels, which Agg fills otherwise for the two, stay few
    centres = rng.uniform(0, 1, (n, 1, 3))
    tris3 = centres + rng.uniform(-0.25, 0.25, (n, 3, 3))
    rgba = np.concatenate([rng.uniform(0, 1, (n, 3)), np.ones((n, 1))], axis=1)
    tris2 = tris3[:, :, :2]

    def ours_2d(order):
        return lambda ax: ax.add_collection(render_run.flat_triangles(tris2[order], rgba[order]), autolim=False)

    forward, backward = np.arange(n), np.arange(n)[::-1]
    ours = picture_2d(ours_2d(forward))
    theirs = picture_2d(lambda ax: ax.add_collection(
        PolyCollection(tris2, facecolors=rgba, edgecolors="none", antialiaseds=True)))
    blank = picture_2d(lambda ax: None)
    reversed_ = picture_2d(ours_2d(backward))
    d = differing(ours, theirs)
    check(d < 0.002, "2D: %.4f of the pixels inside faces differ from PolyCollection's (at most 0.002)" % d)
    d = differing(ours, blank)
    check(d > 0.2, "2D: the faces are drawn (%.3f of the pixels differ from a blank axes)" % d)
    d = differing(ours, reversed_)
    check(d > 0.05, "2D: painter's order counts (%.3f differ in the reverse order)" % d)

    def ours_3d(ax):
        ax.add_collection(render_run.flat_triangles(tris3, rgba, projected=True), autolim=False)

    ours = picture_3d(ours_3d)
    theirs = picture_3d(lambda ax: ax.add_collection3d(
        Poly3DCollection(tris3, facecolors=rgba, edgecolors="none", antialiaseds=True)))
    d = differing(ours, theirs)
    check(d < 0.002, "3D: %.4f of the pixels inside faces differ from Poly3DCollection's (at most 0.002)" % d)

    fig, ax = plt.subplots()
    faces = render_run.flat_triangles(tris2, rgba)
    ax.add_collection(faces, autolim=False)
    fig.canvas.draw()
    renderer = fig.canvas.get_renderer()
    check(not faces.get_in_layout(), "the artist stays out of the tight bounding box")
    extent = faces.get_window_extent(renderer)
    check(extent.width <= 0 or not np.isfinite(extent.width), "the artist's extent is empty: %s" % (extent,))
    fig.savefig(io.BytesIO(), format="png", bbox_inches="tight")  # the renderer's own save, as it is called
    plt.close(fig)
    if failures:
        print("%d checks failed" % len(failures))
        return 1
    print("the fast triangle artist draws what matplotlib's collections draw")
    return 0


if __name__ == "__main__":
    sys.exit(main())
