#!/usr/bin/env python3
"""slices.py [--window UM] OUT.png RUN[=LABEL] [RUN[=LABEL]...]: crack triangles cut by thin slabs
through the impact point (the slab x = X/2 seen as y-z, and the slab z = Z - d - 3 um seen as x-y),
one row per run, titled by LABEL (default: the run folder's name). --window sets how deep and how
wide the views reach (um; default 25)."""
import json, sys, h5py, numpy as np, matplotlib
matplotlib.use("Agg")
import matplotlib.pyplot as plt
args = sys.argv[1:]
window = 25.0
if args[:1] == ["--window"]:
    window, args = float(args[1]), args[2:]
out_png, runs = args[0], args[1:]
fig, axes = plt.subplots(len(runs), 2, figsize=(10, 3.2 * len(runs)), squeeze=False)
for row, arg in zip(axes, runs):
    run, _, label = arg.partition("=")
    label = label or run.rstrip("/").split("/")[-1]
    r = json.load(open(f"{run}/out/result.json")); sc = r["scene"]
    X, Y, Z = sc["plate"]["size"]; d = sc["impactor"]["edge_distance"]; h = sc["mesh"]["fine_spacing"]
    f = h5py.File(f"{run}/out/cracks.h5"); P = f["points"][:]; T = f["triangles"][:]
    c = P[T].mean(axis=1) * 1e6
    w = 0.5 * h * 1e6
    a = c[np.abs(c[:, 0] - X / 2 * 1e6) < w]
    row[0].scatter(a[:, 2], a[:, 1], s=1, c="k"); row[0].set_xlim(Z * 1e6 - 1.2 * window, Z * 1e6 + 1); row[0].set_ylim(Y * 1e6 - window, Y * 1e6 + 1)
    row[0].axvline(Z * 1e6, color="0.5", ls="--", lw=0.8); row[0].text(Z * 1e6 - 1, Y * 1e6 - window + 1, "chipping wall", rotation=90, ha="right", va="bottom", fontsize=7, color="0.4")
    row[0].set_aspect("equal"); row[0].set_xlabel("z (um), slab |x - X/2| < h/2"); row[0].set_ylabel("y (um)")
    row[0].set_title(label, fontsize=9, loc="left")
    zc = (Z - d) * 1e6 - 3
    b = c[np.abs(c[:, 2] - zc) < w]
    row[1].scatter(b[:, 0], b[:, 1], s=1, c="k"); row[1].set_xlim(X / 2 * 1e6 - window, X / 2 * 1e6 + window); row[1].set_ylim(Y * 1e6 - window, Y * 1e6 + 1)
    row[1].set_aspect("equal"); row[1].set_xlabel("x (um), slab |z - (Z - d - 3 um)| < h/2")
fig.tight_layout(); fig.savefig(out_png, dpi=80)
