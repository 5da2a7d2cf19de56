#!/usr/bin/env python3
"""wall_contact.py [--png OUT.png [--title TEXT]] RUN[=LABEL]...: where a run's crack meets the chipping wall
(docs/fracture.md section 37). A conchoidal platelet breaks off only where the crack, the top face
and the chipping wall enclose it: seen from the wall, the line where the crack meets the wall must
run round from the top face and back to it. RUN is a run folder: result.json and cracks.h5 in it or
in its out/ (`pdsfem run --out RUN/out`; a daemon job's attempt-N folder is one).

Prints, per run (labelled by LABEL or by its velocity, mesh seed, damping and release):
- its breaks, crack area and fragments (result.json);
- the deepest point of that line below the top face (the shell's return to the wall), and
- per depth band of 10 um, at each lateral edge of the crack (its outermost 5 um in x), the
  smallest distance from the wall of the crack's triangles: 0 where the side reaches the wall, the
  width of the ligament that holds the platelet on where it does not.
With --png, draws each run's crack as seen from the wall (grey) with the triangles that touch the
wall in red, three runs a row, under TEXT."""
import json
import os
import sys

import h5py
import numpy as np


def load(run):
    if not os.path.exists(f"{run}/result.json"):
        run = f"{run}/out"
    r = json.load(open(f"{run}/result.json"))
    X, Y, Z = (v * 1e6 for v in r["scene"]["plate"]["size"])
    with h5py.File(f"{run}/cracks.h5") as f:
        corners = f["points"][:][f["triangles"][:]] * 1e6  # (triangles, 3 corners, xyz), um
    centre = corners.mean(axis=1)
    sc = r["scene"]
    g2 = sc["glass"].get("shear_fracture_energy")
    name = (f"{sc['impactor']['velocity']:g} m/s, seed {sc['mesh']['seed']}, damping {sc['time']['damping']}, "
            f"{sc['fracture']['release']}" + (f", G_IIc {g2 / sc['glass']['fracture_energy']:g} G_c" if g2 else ""))
    summary = (f"{r['broken_facets']} breaks, {r['crack_area'] * 1e12:,.0f} um^2, "
               f"{r['morphology']['fragments']['count']} fragments, class {r['morphology']['class']}")
    gap = np.maximum(Z - corners[:, :, 2].max(axis=1), 0)
    return {"name": name, "summary": summary, "x": centre[:, 0] - X / 2, "depth": Y - centre[:, 1], "gap": gap,
            # a triangle touches the wall when a corner lies on it (wall nodes sit at z = Z exactly)
            "touch": gap < 1e-3, "h": sc["mesh"]["fine_spacing"] * 1e6}


def describe(c):
    below_top = c["touch"] & (c["depth"] > 2 * c["h"])
    deepest = c["depth"][below_top].max() if below_top.any() else 0.0
    bands = []
    for lo in (10, 20, 30, 40):
        s = (c["depth"] >= lo) & (c["depth"] < lo + 10) & (c["gap"] < 30)
        if not s.any():
            bands.append(f"{lo}-{lo + 10} um: no crack")
            continue
        left = s & (c["x"] < c["x"][s].min() + 5)
        right = s & (c["x"] > c["x"][s].max() - 5)
        bands.append(f"{lo}-{lo + 10} um: {c['gap'][left].min():.1f} / {c['gap'][right].min():.1f}")
    return deepest, bands


def main():
    args = sys.argv[1:]
    png, title = None, ""
    if args[:1] == ["--png"]:
        png, args = args[1], args[2:]
        if args[:1] == ["--title"]:
            title, args = args[1] + "\n", args[2:]
    if not args:
        sys.exit(__doc__)
    runs = [a.partition("=") for a in args]
    loaded = [load(run) for run, _, _ in runs]
    for (run, _, label), c in zip(runs, loaded):
        deepest, bands = describe(c)
        print(f"{label or c['name']}: {c['summary']}; meets the wall down to {deepest:.1f} um; "
              "side gaps left / right (um), by depth: " + "; ".join(bands))
    if png:
        import matplotlib
        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
        columns = min(3, len(runs))
        rows = (len(runs) + columns - 1) // columns
        fig, axes = plt.subplots(rows, columns, figsize=(4.2 * columns, 3.5 * rows + 0.6), squeeze=False)
        for ax in axes.flat[len(runs):]:
            ax.set_visible(False)
        for ax, (run, _, label), c in zip(axes.flat, runs, loaded):
            ax.scatter(c["x"], c["depth"], s=0.3, c="0.8", rasterized=True)
            ax.scatter(c["x"][c["touch"]], c["depth"][c["touch"]], s=0.6, c="r", rasterized=True)
            ax.set_title(label or c["name"], fontsize=8)
            ax.set_xlabel("x - X/2 (um), seen from the wall")
            ax.set_ylabel("depth below the top face (um)")
            ax.set_xlim(-55, 55)
            ax.set_ylim(75, -2)
            ax.set_aspect("equal")
        fig.suptitle(title + "grey: the crack seen from the chipping wall; red: where it meets the wall", fontsize=9)
        fig.tight_layout()
        fig.savefig(png, dpi=110)


if __name__ == "__main__":
    main()
