#!/usr/bin/env python3
"""lateral.py RUN...: how far a run's crack reaches sideways, and how close it comes to the edge of
the fine region (docs/fracture.md section 21). RUN is a folder with out/result.json and
out/cracks.h5. Prints, per run, the share of crack triangles beyond 0.9 and 1.0 of the fine radius
(measured from the impact point) and, in the slab 3 um inside the chipping wall, the range of
x - X/2 that the crack spans at each depth band below the top face."""
import json
import sys

import h5py
import numpy as np

for run in sys.argv[1:]:
    r = json.load(open(f"{run}/out/result.json"))
    sc = r["scene"]
    X, Y, Z = sc["plate"]["size"]
    d, h, R = sc["impactor"]["edge_distance"], sc["mesh"]["fine_spacing"], sc["mesh"]["fine_radius"]
    with h5py.File(f"{run}/out/cracks.h5") as f:
        c = f["points"][:][f["triangles"][:]].mean(axis=1) * 1e6  # triangle centroids, um
    impact = np.array([X / 2, Y, Z - d]) * 1e6
    rad = np.linalg.norm(c - impact, axis=1)
    print(f"{run}: fine radius {R * 1e6:.0f} um, h {h * 1e6:.2f} um; triangles beyond 0.9 R: "
          f"{np.mean(rad > 0.9 * R * 1e6):.3f}, beyond R: {np.mean(rad > R * 1e6):.3f}")
    slab = c[np.abs(c[:, 2] - (impact[2] - 3)) < 0.5 * h * 1e6]
    dx, depth = slab[:, 0] - impact[0], impact[1] - slab[:, 1]
    bands = []
    for lo, hi in ((0, 10), (10, 20), (20, 40), (40, 80)):
        s = (depth >= lo) & (depth < hi)
        bands.append(f"depth {lo}-{hi} um: x - X/2 from {dx[s].min():+.0f} to {dx[s].max():+.0f} um ({s.sum()} triangles)"
                     if s.any() else f"depth {lo}-{hi} um: none")
    print("   " + "; ".join(bands))
