#!/usr/bin/env python3
"""slab_grid.py [--window UM] OUT.png ROW_LABEL=RUN,RUN,... [ROW_LABEL=RUN,...]: a grid of crack
views, one row per variant and one column per run. A run is a folder holding result.json and
cracks.h5 directly: a daemon's attempt folder, or the --out folder of `pdsfem run` (slices.py
takes the folder above it). Each view is the slab |x - X/2| < h/2 through the impact point seen as
y-z, the chipping wall dashed and the impact point marked, titled by the run's class, fine spacing,
broken boundaries and crack area. --window sets how deep and how wide the views reach (um; default
25). Used for docs/figures/crack_slices_d5_convergence.png (docs/fracture.md section 36)."""
import json
import sys

import h5py
import matplotlib
import numpy as np

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402


def main():
    args = sys.argv[1:]
    window = 25.0
    if args[:1] == ["--window"]:
        if len(args) < 2:
            sys.exit(__doc__)
        window, args = float(args[1]), args[2:]
    if len(args) < 2:
        sys.exit(__doc__)
    out_png = args[0]
    rows = [(label, runs.split(",")) for label, _, runs in (a.partition("=") for a in args[1:])]
    cols = max(len(r) for _, r in rows)
    fig, axes = plt.subplots(len(rows), cols, figsize=(3.3 * cols, 2.9 * len(rows)), squeeze=False)
    for i, (label, runs) in enumerate(rows):
        for j in range(cols):
            ax = axes[i][j]
            if j >= len(runs):
                ax.axis("off")
                continue
            with open(f"{runs[j]}/result.json") as f:
                r = json.load(f)
            sc = r["scene"]
            X, Y, Z = sc["plate"]["size"]
            h = sc["mesh"]["fine_spacing"]
            with h5py.File(f"{runs[j]}/cracks.h5") as f:
                P, T = f["points"][:], f["triangles"][:]
            c = P[T].mean(axis=1) * 1e6 if len(T) else np.zeros((0, 3))
            a = c[np.abs(c[:, 0] - X / 2 * 1e6) < 0.5 * h * 1e6]
            ax.scatter(a[:, 2], a[:, 1], s=1, c="k")
            ax.set_xlim(Z * 1e6 - 1.2 * window, Z * 1e6 + 1)
            ax.set_ylim(Y * 1e6 - window, Y * 1e6 + 1)
            ax.axvline(Z * 1e6, color="0.5", ls="--", lw=0.8)
            ax.plot([(Z - sc["impactor"]["edge_distance"]) * 1e6], [Y * 1e6], "rv", ms=5)
            ax.set_aspect("equal")
            ax.set_title(f"{r['morphology']['class']}, {h * 1e6:g} um: {r['broken_facets']:,} broken, "
                         f"{r['crack_area'] * 1e12:,.0f} um^2", fontsize=8)
            if j == 0:
                ax.set_ylabel(f"{label}\ny (um)", fontsize=8)
            if i == len(rows) - 1:
                ax.set_xlabel("z (um); wall dashed, impact point red", fontsize=8)
            ax.tick_params(labelsize=7)
    fig.tight_layout()
    fig.savefig(out_png, dpi=80)


if __name__ == "__main__":
    main()
