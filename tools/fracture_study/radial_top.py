#!/usr/bin/env python3
"""radial_top.py OUT.png RUN=DESCRIBED.json...: the top face of runs with the rings and radial
cracks the morphology found (docs/fracture.md section 40). RUN is a run folder (result.json,
scene.json and cracks.h5 in it); DESCRIBED.json is what `pdsfem describe RUN` printed for it, the
run described under another engine's rules. Each panel shows the crack triangles that reach the top
face (grey), seen from above, the impact point, the ring the run
recorded (dashed) and the ring the description found (solid), and a green bar over each radial
crack the description found, at its azimuth from its inner end over its length. Five panels a row."""
import json
import math
import sys

import h5py
import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
from matplotlib.collections import PolyCollection  # noqa: E402


def panel(ax, run, described):
    r = json.load(open(f"{run}/result.json"))
    d = json.load(open(described))["morphology"]
    s = r["scene"]
    X, Y, Z = (v * 1e6 for v in s["plate"]["size"])
    px, pz = X / 2, Z - s["impactor"]["edge_distance"] * 1e6
    with h5py.File(f"{run}/cracks.h5") as f:
        corners = f["points"][:][f["triangles"][:]] * 1e6
        depth = f["depth"][:] * 1e6
    h = r["morphology"]["spacing"] * 1e6
    top = depth < 0.5 * h
    c = corners[top]
    ax.add_collection(PolyCollection(c[:, :, [0, 2]], facecolors="0.45", edgecolors="0.45", linewidths=0.4))
    ring_old = r["morphology"]["ring"]["radius"] * 1e6
    ring_new = d["ring"]["radius"] * 1e6
    t = np.linspace(0, 2 * math.pi, 400)
    ax.plot(px + ring_old * np.cos(t), pz + ring_old * np.sin(t), "k--", lw=0.8,
            label=f"ring recorded, {ring_old:.1f} um")
    ax.plot(px + ring_new * np.cos(t), pz + ring_new * np.sin(t), "k-", lw=0.8,
            label=f"ring described, {ring_new:.1f} um")
    for az, length, inner in zip(d["radial"]["azimuth_deg"], d["radial"]["length"], d["radial"]["inner_radius"]):
        a = math.radians(az)
        r0, r1 = inner * 1e6, (inner + length) * 1e6
        ax.plot([px + r0 * math.cos(a), px + r1 * math.cos(a)], [pz + r0 * math.sin(a), pz + r1 * math.sin(a)],
                color="green", lw=2.5, alpha=0.8)
    ax.plot(px, pz, "k+", ms=8)
    ax.axhline(Z, color="k", lw=1.5)
    ax.set_xlim(px - 30, px + 30)
    ax.set_ylim(pz - 35, Z + 1)
    ax.set_aspect("equal")
    ax.set_xlabel("x (um)")
    ax.set_title(f"{s['impactor']['velocity']:.0f} m/s, seed {s['mesh']['seed']}: "
                 f"{d['class']}, {d['radial']['count']} radial", fontsize=9)
    ax.legend(loc="lower left", fontsize=6)


def main():
    out, pairs = sys.argv[1], sys.argv[2:]
    cols = min(5, len(pairs))
    rows = math.ceil(len(pairs) / cols)
    fig, axs = plt.subplots(rows, cols, figsize=(3.4 * cols, 2.5 * rows), squeeze=False)
    for ax, pair in zip(axs.flat, pairs):
        run, described = pair.split("=", 1)
        panel(ax, run, described)
    for ax in axs.flat[len(pairs):]:
        ax.axis("off")
    for ax in axs[:, 0]:
        ax.set_ylabel("z (um)")
    fig.suptitle("The top face seen from above (cracks grey); the chipping wall is the black line at the top; "
                 "green: the radial cracks found", fontsize=10)
    fig.savefig(out, dpi=110, bbox_inches="tight")


if __name__ == "__main__":
    main()
