#!/usr/bin/env python3
"""branch_refusals.py LOG SCENE OUT.png [--early STEPS] [--beside RUN_DIR]

Reads the refusal log that prototypes/branch_refusal_log.patch makes the engine write
(PDSFEM_BRANCH_LOG=LOG; one line per refused break: step, edge, ratio, midpoint x y z in m,
nucleating 0/1, and the steps at which the two broken edges of the face it would have closed
broke, -1 under "no_shattered_tets") and prints what docs/fracture.md section 42 quotes: how many
refusals and boundaries, where the boundaries first refused before step STEPS (default 300) lie,
how old the face's two broken edges were, and the share of refusals at ratios of 2, 4 and 10 or
more. Draws OUT.png: each refused boundary at its first refusal, by distance from the load axis
and depth, coloured by step, over the crack of RUN_DIR (its cracks.h5, grey) when given."""
import argparse
import json

import h5py
import matplotlib
import numpy as np

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402


def main():
    p = argparse.ArgumentParser()
    p.add_argument("log")
    p.add_argument("scene")
    p.add_argument("out")
    p.add_argument("--early", type=int, default=300)
    p.add_argument("--beside")
    a = p.parse_args()
    scene = json.load(open(a.scene))
    X, Y, Z = scene["plate"]["size"]
    d = scene["impactor"]["edge_distance"]
    log = np.loadtxt(a.log, ndmin=2)
    step, ratio = log[:, 0], log[:, 2]
    _, first = np.unique(log[:, 1], return_index=True)
    f = log[first]
    fs = f[:, 0]
    r = np.hypot(f[:, 3] - X / 2, f[:, 5] - (Z - d)) * 1e6
    depth = (Y - f[:, 4]) * 1e6
    print(f"{len(log)} refusals of {len(f)} boundaries, steps {int(step.min())}-{int(step.max())}")
    early = fs < a.early
    print(f"first refused before step {a.early}: {early.sum()} boundaries; r {np.percentile(r[early], [10, 50, 90]).round(1)} um, "
          f"depth {np.percentile(depth[early], [10, 50, 90]).round(1)} um (10/50/90%)")
    if (f[:, 7] >= 0).any():
        older = fs - np.minimum(f[:, 7], f[:, 8])
        younger = fs - np.maximum(f[:, 7], f[:, 8])
        apart = np.abs(f[:, 7] - f[:, 8])
        for name, m in (("before", early), ("from", ~early)):
            if m.any():
                print(f"  {name} step {a.early}: the face's broken edges broke a median {np.median(younger[m]):.0f} and "
                      f"{np.median(older[m]):.0f} steps before, {np.median(apart[m]):.0f} apart; older than 100 steps "
                      f"{np.mean(older[m] > 100):.2f}")
    for q in (2, 4, 10):
        print(f"refusals at a ratio of {q} or more: {np.mean(ratio >= q):.2f}")
    fig, ax = plt.subplots(1, 2, figsize=(11, 4.2), gridspec_kw={"width_ratios": [1.6, 1]})
    if a.beside:
        c = h5py.File(f"{a.beside}/cracks.h5")
        pts = c["points"][:][c["triangles"][:]].mean(axis=1)
        cr = np.hypot(pts[:, 0] - X / 2, pts[:, 2] - (Z - d)) * 1e6
        ax[0].scatter(cr, -(Y - pts[:, 1]) * 1e6, s=0.3, c="0.8", label="the default's crack (free)")
    sc = ax[0].scatter(r, -depth, s=2, c=fs, cmap="viridis", label="boundaries refused (first refusal)")
    ax[0].set_xlabel("distance from the load axis (um)")
    ax[0].set_ylabel("-depth below the top face (um)")
    ax[0].set_xlim(0, 30)
    ax[0].set_ylim(-25, 1)
    ax[0].legend(loc="lower left", fontsize=8, markerscale=5)
    fig.colorbar(sc, ax=ax[0], label="step of the first refusal")
    ax[1].hist(np.log10(ratio), bins=50, color="0.3")
    ax[1].set_xlabel("log10 of the refused breaks' ratio")
    ax[1].set_ylabel("refusals")
    fig.suptitle("no_junctions: where the rule refused breaks (d = 5 um, 300 m/s, 0.75 um)", fontsize=10)
    fig.tight_layout()
    fig.savefig(a.out, dpi=100)


if __name__ == "__main__":
    main()
