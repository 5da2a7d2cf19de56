#!/usr/bin/python3
"""Pictures of a pdsfem run, drawn from the files in its run folder.

    render_run.py RUN_DIR [--out DIR] [--dpi N]

Reads RUN_DIR/cracks.h5 (the crack surface, see docs/morphology.md), RUN_DIR/force.csv,
RUN_DIR/energy.csv and, when present, RUN_DIR/result.json (for the captions), and writes into
RUN_DIR/pictures (or --out):

    crack_perspective.png  crack_front.png (looking at the chipping wall z = Z)
    crack_side.png         crack_top.png
    force.png              (contact force, raw and smoothed, with the Hertz prediction)
    energy.png             (the energy ledger)

Crack surfaces are coloured by depth below the impact surface and lit by their orientation; the
plate outline, the impact point and a scale bar in micrometres are drawn in every crack view.

Exit status: 0 every picture written; 1 some picture could not be drawn (each reason printed);
2 bad usage or no such run folder; 3 a needed Python package (numpy, matplotlib, h5py) is missing.
Messages go to stderr as "render_run: ..." lines; no traceback unless --debug.
"""

import argparse
import json
import math
import os
import sys

EXIT_OK, EXIT_FAILED, EXIT_USAGE, EXIT_MISSING_PACKAGE = 0, 1, 2, 3
UM = 1e6  # metres to micrometres
MICRO = "\u00b5m"
MAX_TRIANGLES = 600000  # more are drawn in a view as a regular subsample, said on the picture


HALO = []  # white outline behind labels drawn over cracks; filled once matplotlib is imported


class RunDataError(Exception):
    """A run-folder file that is missing or cannot be read; the message says which and why."""


def say(message):
    print("render_run: " + message, file=sys.stderr)


def import_packages():
    try:
        import numpy  # noqa: F401
        import matplotlib
        matplotlib.use("Agg")
        import matplotlib.pyplot  # noqa: F401
        import h5py  # noqa: F401
        from matplotlib import patheffects
        HALO.append(patheffects.withStroke(linewidth=3, foreground="white"))
    except ImportError as e:
        say("error: missing Python package: %s (Debian: python3-numpy python3-matplotlib python3-h5py)" % e.name)
        sys.exit(EXIT_MISSING_PACKAGE)


# ---------------------------------------------------------------------------------------------
# Reading the run folder

def read_cracks(run_dir):
    import h5py
    import numpy as np
    path = os.path.join(run_dir, "cracks.h5")
    if not os.path.exists(path):
        raise RunDataError("%s is missing (the run wrote no crack surface)" % path)
    try:
        with h5py.File(path, "r") as f:
            for name in ("points", "triangles", "depth"):
                if name not in f:
                    raise RunDataError("%s has no /%s dataset" % (path, name))
            points = np.array(f["points"], dtype=float).reshape(-1, 3)
            tris = np.array(f["triangles"], dtype=np.int64).reshape(-1, 3)
            depth = np.array(f["depth"], dtype=float).reshape(-1)
            attrs = {k: np.array(f.attrs[k]) for k in f.attrs}
    except RunDataError:
        raise
    except (OSError, KeyError, ValueError, TypeError) as e:
        raise RunDataError("cannot read %s: %s" % (path, e))
    for key in ("box", "impact_point", "sphere_radius"):
        if key not in attrs:
            raise RunDataError("%s lacks the attribute %s" % (path, key))
    if len(depth) != len(tris) or (len(tris) and (tris.min() < 0 or tris.max() >= len(points))):
        raise RunDataError("%s is inconsistent: triangles index outside the points or depth length differs" % path)
    return {"points": points * UM, "triangles": tris, "depth": depth * UM,
            "box": np.asarray(attrs["box"], dtype=float).reshape(3) * UM,
            "impact": np.asarray(attrs["impact_point"], dtype=float).reshape(3) * UM,
            "radius": float(attrs["sphere_radius"]) * UM}


def read_csv(run_dir, name, columns):
    """{column: floats} of a CSV whose header holds at least `columns` (extra columns are kept);
    errors name the file and the line."""
    path = os.path.join(run_dir, name)
    if not os.path.exists(path):
        raise RunDataError("%s is missing" % path)
    try:
        with open(path, encoding="utf-8") as f:
            lines = f.read().splitlines()
    except (OSError, UnicodeDecodeError) as e:
        raise RunDataError("cannot read %s: %s" % (path, e))
    header = lines[0].strip().split(",") if lines else []
    missing = [c for c in columns if c not in header]
    if missing:
        raise RunDataError("%s: header lacks %s (expected %s)" % (path, ",".join(missing), ",".join(columns)))
    data = [[] for _ in header]
    for number, line in enumerate(lines[1:], start=2):
        if not line.strip():
            continue
        fields = line.split(",")
        try:
            values = [float(v) for v in fields]
        except ValueError:
            values = []
        if len(values) != len(header) or not all(math.isfinite(v) for v in values):
            raise RunDataError("%s line %d: expected %d numbers, got %r" % (path, number, len(header), line[:80]))
        for column, value in zip(data, values):
            column.append(value)
    return dict(zip(header, data))


def read_result(run_dir):
    """result.json when it exists and parses, else {} (captions only; never required)."""
    path = os.path.join(run_dir, "result.json")
    try:
        with open(path, encoding="utf-8") as f:
            doc = json.load(f)
        return doc if isinstance(doc, dict) else {}
    except (OSError, ValueError):
        return {}


# ---------------------------------------------------------------------------------------------
# Crack views

def nice_length(span):
    """A round scale-bar length (um) of about a fifth of the view."""
    target = span / 5.0
    for v in (0.1, 0.2, 0.5, 1, 2, 5, 10, 20, 50, 100, 200, 500, 1000, 2000, 5000):
        if v >= target * 0.7:
            return v
    return 10000.0


def view_region(cr):
    """The box (lo, hi) in um the crack views show: the cracks and the impact point with a margin."""
    import numpy as np
    box, p = cr["box"], cr["impact"]
    if len(cr["triangles"]):
        lo, hi = cr["points"].min(axis=0), cr["points"].max(axis=0)
        lo, hi = np.minimum(lo, p), np.maximum(hi, p)
    else:
        lo, hi = p - cr["radius"], p + cr["radius"]
    half = 0.5 * max(float((hi - lo).max()), 1.2 * cr["radius"])  # never tighter than the sphere
    centre = 0.5 * (lo + hi)
    lo, hi = np.minimum(lo, centre - half), np.maximum(hi, centre + half)
    margin = 0.1 * float((hi - lo).max())
    # A little past the plate's faces, so that its outline shows as a line.
    return np.maximum(lo - margin, -0.03 * box.max()), np.minimum(hi + margin, box + 0.03 * box.max())


def caption(result):
    m = result.get("morphology") if isinstance(result.get("morphology"), dict) else {}
    parts = []
    if m:
        parts.append("class: %s" % m.get("class", "?"))
        flags = [k for k, v in (m.get("flags") or {}).items() if v]
        if flags:
            parts.append("flags: " + ", ".join(flags))
        ring, cone, chip = m.get("ring") or {}, m.get("cone") or {}, m.get("chip") or {}
        if ring.get("exists"):
            parts.append("ring r = %.1f %s" % (ring.get("radius", 0) * UM, MICRO))
        if cone.get("exists"):
            parts.append("cone %.0f\u00b0, %.1f %s deep" % (cone.get("angle_deg", 0), cone.get("depth", 0) * UM, MICRO))
        if chip.get("exists"):
            parts.append("chip W/d = %.2f, H/d = %.2f" % (chip.get("W_over_d", 0), chip.get("H_over_d", 0)))
    scene = result.get("scene") if isinstance(result.get("scene"), dict) else {}
    imp = scene.get("impactor") if isinstance(scene.get("impactor"), dict) else {}
    head = ""
    if imp:
        try:
            head = "sphere \u00f8 %.0f %s, %.0f m/s, d = %.1f %s" % (imp["diameter"] * UM, MICRO, imp["velocity"],
                                                                   imp["edge_distance"] * UM, MICRO)
        except (KeyError, TypeError):
            head = ""
    return head, "   ".join(parts)


def title_block(view_title, result):
    head, sub = caption(result)
    return "\n".join(x for x in (head, view_title, sub) if x)


def shaded_colours(cr, view_dir):
    """Face colours: depth through a colour map, darkened where a face is seen edge-on."""
    import numpy as np
    import matplotlib.pyplot as plt
    pts, tris, depth = cr["points"], cr["triangles"], cr["depth"]
    top = max(float(depth.max()) if len(depth) else 1.0, 1e-6)
    rgba = plt.get_cmap("viridis")(np.clip(depth / top, 0, 1))
    a, b, c = pts[tris[:, 0]], pts[tris[:, 1]], pts[tris[:, 2]]
    n = np.cross(b - a, c - a)
    norm = np.linalg.norm(n, axis=1)
    norm[norm == 0] = 1
    light = np.abs(n @ np.asarray(view_dir, dtype=float)) / norm
    rgba[:, :3] *= (0.45 + 0.55 * light)[:, None]
    return rgba, top


def flat_triangles(verts, rgba, projected=False):
    """An artist drawing triangles of one colour each, in the order given (painter's order), through the
    renderer's Gouraud-triangle call with the face colour at all three corners: one call into Agg for all
    of them. A PolyCollection builds a Path object a triangle (more than half of a render's time at two
    million triangles, and mplot3d's sort of them a third more). `projected`: verts are 3D (N, 3, 3) in an
    Axes3D, projected and sorted far to near when the axes draw."""
    import numpy as np
    from matplotlib.collections import Collection

    class FlatTriangles(Collection):
        def __init__(self):
            super().__init__()
            self._paths = []  # no Path objects: the base class' extent and picking see an empty collection
            self.set_in_layout(False)  # the view's limits, not the faces, decide the tight bounding box
            self._rgba3 = np.repeat(np.asarray(rgba, dtype=float)[:, None, :], 3, axis=1)
            self._xyz = np.asarray(verts, dtype=float) if projected else None
            self._xy = None if projected else np.ascontiguousarray(verts, dtype=float)
            self._colours = self._rgba3

        def do_3d_projection(self):  # called by Axes3D.draw with the axes' projection matrix
            from mpl_toolkits.mplot3d import proj3d
            if self._xyz is None:
                return np.nan
            n = len(self._xyz)
            xs, ys, zs = proj3d.proj_transform(*self._xyz.reshape(-1, 3).T, self.axes.M)
            order = np.argsort(-zs.reshape(n, 3).mean(axis=1), kind="stable")  # far first, as mplot3d sorts
            self._xy = np.ascontiguousarray(np.stack([xs, ys], axis=1).reshape(n, 3, 2)[order])
            self._colours = np.ascontiguousarray(self._rgba3[order])
            return float(zs.min()) if n else np.nan

        def draw(self, renderer):
            if not self.get_visible() or self._xy is None or not len(self._xy):
                return
            gc = renderer.new_gc()
            self._set_gc_clip(gc)
            renderer.draw_gouraud_triangles(gc, self._xy, self._colours, self.get_transform().frozen())
            gc.restore()
            self.stale = False

    return FlatTriangles()


def subsample(cr, ax):
    """cr with every stride-th triangle where there are more than MAX_TRIANGLES, said on the picture."""
    tris = cr["triangles"]
    stride = max(1, -(-len(tris) // MAX_TRIANGLES))
    if stride == 1:
        return cr
    note = "every %d-th of %d triangles drawn" % (stride, len(tris))
    if hasattr(ax, "text2D"):  # an Axes3D: its lower right holds the z axis' labels
        ax.text2D(0.0, 1.0, note, transform=ax.transAxes, ha="left", va="top", fontsize=8, color="0.3")
    else:
        ax.text(0.99, 0.01, note, transform=ax.transAxes, ha="right", va="bottom", fontsize=8, color="0.3")
    return {**cr, "triangles": tris[::stride], "depth": cr["depth"][::stride]}


def add_colorbar(fig, ax, top, pad=0.02):
    import matplotlib.pyplot as plt
    from matplotlib.cm import ScalarMappable
    from matplotlib.colors import Normalize
    sm = ScalarMappable(norm=Normalize(0, top), cmap=plt.get_cmap("viridis"))
    bar = fig.colorbar(sm, ax=ax, shrink=0.7, pad=pad)
    bar.set_label("depth below the impact surface (" + MICRO + ")")


# Orthographic views: screen axes (u, v) and the direction towards the viewer, as coordinate
# indices and signs; painter's order draws the far faces first.
VIEWS = {
    "front": {"u": 0, "v": 1, "toward": (0, 0, 1), "title": "front view, looking at the chipping wall z = Z",
              "labels": ("x (" + MICRO + ")", "y (" + MICRO + ")"), "invert_v": False},
    "side": {"u": 2, "v": 1, "toward": (-1, 0, 0), "title": "side view, chipping wall on the right",
             "labels": ("z (" + MICRO + ")", "y (" + MICRO + ")"), "invert_v": False},
    "top": {"u": 0, "v": 2, "toward": (0, 1, 0), "title": "top view, looking down on the impact surface",
            "labels": ("x (" + MICRO + ")", "z (" + MICRO + ")"), "invert_v": True},
}


def draw_plate_2d(ax, cr, view):
    import matplotlib.patches as patches
    box, p, u, v = cr["box"], cr["impact"], view["u"], view["v"]
    ax.add_patch(patches.Rectangle((0, 0), box[u], box[v], facecolor="#eef3f8", edgecolor="black", linewidth=1.5, zorder=0))
    if view["u"] != 0 or view["v"] != 2:  # front and side: the sphere touching the top at first contact
        centre = (p[u], box[1] + cr["radius"])
        ax.add_patch(patches.Circle(centre, cr["radius"], fill=False, linestyle="--", edgecolor="0.45", linewidth=1, zorder=3))
        ax.annotate("impact", xy=(p[u], box[1]), xytext=(p[u], box[1] + 0.3 * cr["radius"]), ha="center", color="red",
                    arrowprops={"arrowstyle": "->", "color": "red"}, zorder=5, path_effects=HALO)
        if u == 2:
            ax.annotate("chipping wall z = Z", xy=(box[2], 0.5), xycoords=("data", "axes fraction"), xytext=(3, 0),
                        textcoords="offset points", rotation=90, ha="left", va="center", fontsize=9, zorder=5,
                        annotation_clip=False)
    else:
        ax.plot([p[u]], [p[v]], marker="+", color="red", markersize=14, mew=2, zorder=5)
        ax.annotate("impact", xy=(p[u], p[v]), xytext=(8, -8), textcoords="offset points", color="red", zorder=5,
                    path_effects=HALO)
        ax.annotate("chipping wall z = Z", xy=(0.5, box[2]), xycoords=("axes fraction", "data"), xytext=(0, -3),
                    textcoords="offset points", ha="center", va="top", fontsize=9, annotation_clip=False)


def add_scale_bar(ax, span, where="lower left"):
    from mpl_toolkits.axes_grid1.anchored_artists import AnchoredSizeBar
    length = nice_length(span)
    label = "%g %s" % (length, MICRO)
    ax.add_artist(AnchoredSizeBar(ax.transData, length, label, where, pad=0.4, borderpad=0.6, sep=4,
                                  frameon=True, size_vertical=span / 150.0))


def render_ortho(cr, result, name, out_path, dpi):
    import numpy as np
    import matplotlib.pyplot as plt
    view = VIEWS[name]
    u, v = view["u"], view["v"]
    lo, hi = view_region(cr)
    if name != "top":  # show the sphere above the surface too
        hi = hi.copy()
        hi[1] = cr["box"][1] + min(cr["radius"], 0.4 * float((hi - lo).max()))
    fig, ax = plt.subplots(figsize=(8, 6))
    draw_plate_2d(ax, cr, view)
    if len(cr["triangles"]):
        cr = subsample(cr, ax)
        tris = cr["triangles"]
        colours, top = shaded_colours(cr, view["toward"])
        pts = cr["points"]
        order = np.argsort((pts[tris] @ np.asarray(view["toward"], dtype=float)).mean(axis=1), kind="stable")
        faces = flat_triangles(pts[tris[order]][:, :, [u, v]], colours[order])
        faces.set_zorder(2)
        ax.add_collection(faces, autolim=False)
        add_colorbar(fig, ax, top)
    else:
        ax.text(0.5, 0.5, "no broken boundaries", transform=ax.transAxes, ha="center", fontsize=14, color="0.3")
    ax.set_xlim(lo[u], hi[u])
    ax.set_ylim((hi[v], lo[v]) if view["invert_v"] else (lo[v], hi[v]))
    ax.set_aspect("equal")
    ax.set_xlabel(view["labels"][0])
    ax.set_ylabel(view["labels"][1])
    add_scale_bar(ax, float(hi[u] - lo[u]), "upper left" if name == "top" else "lower left")
    ax.set_title(title_block(view["title"], result), fontsize=10)
    save(fig, out_path, dpi)


def render_perspective(cr, result, out_path, dpi):
    import matplotlib.pyplot as plt
    lo, hi = view_region(cr)
    box, p = cr["box"], cr["impact"]
    # Plot axes: X = x (along the edge), Y = z (towards the chipping wall), Z = y (up).
    fig = plt.figure(figsize=(8, 6.5))
    ax = fig.add_subplot(projection="3d", proj_type="persp")
    if len(cr["triangles"]):
        sub = subsample(cr, ax)
        colours, top = shaded_colours(sub, (0.5, 0.6, 0.62))
        ax.add_collection(flat_triangles(sub["points"][sub["triangles"]][:, :, [0, 2, 1]], colours, projected=True),
                          autolim=False)
        add_colorbar(fig, ax, top, pad=0.12)
    else:
        ax.text2D(0.5, 0.5, "no broken boundaries", transform=ax.transAxes, ha="center", fontsize=14, color="0.3")
    # Plate outline within the view: the top face and the chipping wall.
    x0, x1, z0, z1, y0 = lo[0], hi[0], lo[2], hi[2], lo[1]
    Y, Z = box[1], box[2]
    ax.plot([x0, x1, x1, x0, x0], [z0, z0, min(z1, Z), min(z1, Z), z0], [Y] * 5, color="black", linewidth=1.2)
    if hi[2] >= Z - 1e-9:
        ax.plot([x0, x1, x1, x0, x0], [Z] * 5, [Y, Y, y0, y0, Y], color="black", linewidth=1.2)
    ax.plot([p[0]], [p[2]], [p[1]], marker="v", color="red", markersize=10)
    ax.text(p[0], p[2], p[1] + 0.08 * (hi - lo).max(), "impact", color="red", ha="center")
    length = nice_length(float(x1 - x0))
    ax.plot([x0, x0 + length], [z0, z0], [Y, Y], color="black", linewidth=4)
    ax.text(x0 + 0.5 * length, z0, Y + 0.05 * (hi - lo).max(), "%g %s" % (length, MICRO), ha="center")
    ax.set_xlim(x0, x1)
    ax.set_ylim(z0, z1)
    ax.set_zlim(y0, Y)
    ax.set_box_aspect((x1 - x0, z1 - z0, Y - y0))
    ax.view_init(elev=30, azim=118)
    ax.set_xlabel("x (" + MICRO + ")")
    ax.set_ylabel("z (" + MICRO + ")")
    ax.set_zlabel("y (" + MICRO + ")")
    ax.set_title(title_block("perspective view from above the chipping wall", result), fontsize=10)
    save(fig, out_path, dpi)


# ---------------------------------------------------------------------------------------------
# Histories

def render_force(run_dir, result, out_path, dpi):
    import matplotlib.pyplot as plt
    cols = ["time_s", "force_raw_N", "force_smoothed_N", "hertz_force_N"]
    t, raw, smooth, hertz = (read_csv(run_dir, "force.csv", cols)[c] for c in cols)
    if not t:
        raise RunDataError("%s has no samples" % os.path.join(run_dir, "force.csv"))
    ns = [x * 1e9 for x in t]
    fig, ax = plt.subplots(figsize=(8, 5))
    ax.plot(ns, raw, color="0.75", linewidth=0.6, label="raw (sphere momentum change per step)")
    window = result.get("peak_force_window")
    label = "smoothed" + (" (%.2g ns window)" % (window * 1e9) if isinstance(window, (int, float)) else "")
    ax.plot(ns, smooth, color="tab:blue", linewidth=2, label=label)
    ax.plot(ns, hertz, color="tab:red", linestyle="--", linewidth=1.5, label="Hertz (Eq. 16, quasi-static)")
    ax.set_xlabel("time (ns)")
    ax.set_ylabel("contact force on the glass (N)")
    ax.grid(alpha=0.3)
    ax.legend(loc="upper right")
    peak, hertz_peak = max(smooth), max(hertz)
    head, _ = caption(result)
    ax.set_title((head + "\n" if head else "") + "contact force: peak %.3g N smoothed, Hertz %.3g N" % (peak, hertz_peak),
                 fontsize=11)
    save(fig, out_path, dpi)


def render_energy(run_dir, result, out_path, dpi):
    import matplotlib.pyplot as plt
    cols = ["time_s", "kinetic_glass_J", "kinetic_sphere_J", "strain_J", "fracture_J", "contact_loss_J"]
    table = read_csv(run_dir, "energy.csv", cols)
    if not table["time_s"]:
        raise RunDataError("%s has no samples" % os.path.join(run_dir, "energy.csv"))
    accounts = [c for c in table if c.endswith("_J")]  # the documented ones and any added later
    total = [sum(v) for v in zip(*(table[c] for c in accounts))]
    peak = max(max(total), 1e-300)
    scale, unit = next(((s, u) for s, u in ((1, "J"), (1e-3, "mJ"), (1e-6, "\u00b5J"), (1e-9, "nJ"), (1e-12, "pJ"), (1e-15, "fJ"))
                        if peak >= s), (1e-15, "fJ"))
    ns = [x * 1e9 for x in table["time_s"]]
    fig, ax = plt.subplots(figsize=(8, 5))
    names = {"kinetic_glass_J": "kinetic, glass", "kinetic_sphere_J": "kinetic, sphere", "strain_J": "strain",
             "fracture_J": "fracture (G_c A)", "contact_loss_J": "contact loss", "break_loss_J": "break loss (release beyond G_c A)",
             "damping_loss_J": "damping loss (time.damping)"}
    for column in accounts:
        label = names.get(column, column[:-2].replace("_", " "))
        ax.plot(ns, [v / scale for v in table[column]], label=label, linewidth=1.6)
    ax.plot(ns, [v / scale for v in total], label="total", color="black", linestyle="--", linewidth=1.2)
    ax.set_xlabel("time (ns)")
    ax.set_ylabel("energy (%s)" % unit)
    ax.grid(alpha=0.3)
    ax.legend(loc="center right")
    drift = (max(total) - min(total)) / peak
    head, _ = caption(result)
    ax.set_title((head + "\n" if head else "") + "energy ledger: the total varies by %.2g%% over the run" % (100 * drift),
                 fontsize=11)
    save(fig, out_path, dpi)


def save(fig, path, dpi):
    import matplotlib.pyplot as plt
    tmp = path + ".tmp.png"
    fig.savefig(tmp, dpi=dpi, bbox_inches="tight")
    plt.close(fig)
    os.replace(tmp, path)


# ---------------------------------------------------------------------------------------------

def main(argv):
    parser = argparse.ArgumentParser(prog="render_run.py", description="Pictures of a pdsfem run folder.")
    parser.add_argument("run_dir", help="the run folder (holds cracks.h5, force.csv, energy.csv)")
    parser.add_argument("--out", help="where the pictures go (default RUN_DIR/pictures)")
    parser.add_argument("--dpi", type=int, default=130)
    parser.add_argument("--debug", action="store_true", help="show tracebacks of unexpected errors")
    args = parser.parse_args(argv)
    if not os.path.isdir(args.run_dir):
        say("error: run folder %s does not exist or is not a folder" % args.run_dir)
        return EXIT_USAGE
    import_packages()
    out = args.out or os.path.join(args.run_dir, "pictures")
    try:
        os.makedirs(out, exist_ok=True)
    except OSError as e:
        say("error: cannot create %s: %s" % (out, e))
        return EXIT_FAILED
    result = read_result(args.run_dir)
    failures = []

    def attempt(what, draw):
        try:
            draw()
        except RunDataError as e:
            failures.append(what)
            say("cannot draw %s: %s" % (what, e))
        except Exception as e:  # noqa: BLE001 - reported in one line; --debug re-raises
            if args.debug:
                raise
            failures.append(what)
            say("cannot draw %s: unexpected %s: %s" % (what, type(e).__name__, e))

    cracks = {}

    def load():
        cracks.update(read_cracks(args.run_dir))
    attempt("the crack pictures", load)
    if cracks:
        attempt("crack_perspective.png", lambda: render_perspective(cracks, result, os.path.join(out, "crack_perspective.png"), args.dpi))
        for name in ("front", "side", "top"):
            attempt("crack_%s.png" % name,
                    lambda name=name: render_ortho(cracks, result, name, os.path.join(out, "crack_%s.png" % name), args.dpi))
    attempt("force.png", lambda: render_force(args.run_dir, result, os.path.join(out, "force.png"), args.dpi))
    attempt("energy.png", lambda: render_energy(args.run_dir, result, os.path.join(out, "energy.png"), args.dpi))
    if failures:
        say("error: %d of the pictures could not be drawn (%s)" % (len(failures), ", ".join(failures)))
        return EXIT_FAILED
    print("render_run: pictures written to %s" % out)
    return EXIT_OK


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
