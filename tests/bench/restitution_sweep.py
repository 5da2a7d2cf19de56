#!/usr/bin/env python3
"""Sensitivity of the impact to the restitution coefficients, which the study does not state.

e_ipt (sphere-particle) is swept on the fracture-free Hertz scene of
tests/engine/simulation/test_simulation.cpp; e_gls (crack faces) on a cracking 300 m/s impact.
Writes docs/figures/restitution.csv, docs/figures/restitution.png and prints a markdown table.
Usage: /usr/bin/python3 tests/bench/restitution_sweep.py [build/bin/pdsfem]
"""
import csv
import json
import os
import subprocess
import sys
import tempfile

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
PDSFEM = sys.argv[1] if len(sys.argv) > 1 else os.path.join(ROOT, "build", "bin", "pdsfem")

HERTZ = {"plate": {"size": [120e-6, 80e-6, 120e-6]}, "impactor": {"edge_distance": 60e-6},
         "mesh": {"fine_spacing": 1.4e-6, "coarse_spacing": 10e-6, "fine_radius": 6e-6, "grading": 0.3},
         "fracture": {"enabled": False}, "time": {"end_time": 60e-9}, "output": {"pictures": False}}
CRACKING = {"plate": {"size": [60e-6, 40e-6, 40e-6]}, "impactor": {"edge_distance": 10e-6, "velocity": 300},
            "mesh": {"fine_spacing": 1.5e-6, "coarse_spacing": 6e-6, "fine_radius": 8e-6, "grading": 0.4},
            "time": {"end_time": 40e-9}, "output": {"pictures": False}}


def run(scene):
    with tempfile.TemporaryDirectory() as tmp:
        path = os.path.join(tmp, "scene.json")
        with open(path, "w") as f:
            json.dump(scene, f)
        subprocess.run([PDSFEM, "run", path, "--out", tmp, "--progress", "none"], check=True,
                       stdout=subprocess.DEVNULL)
        with open(os.path.join(tmp, "result.json")) as f:
            return json.load(f)


def with_value(base, section, key, value):
    scene = json.loads(json.dumps(base))
    scene.setdefault(section, {})[key] = value
    return scene


def main():
    rows = []
    for e in [0.0, 0.25, 0.5, 0.75, 1.0]:
        r = run(with_value(HERTZ, "impactor", "restitution", e))
        rows.append(("e_ipt", e, r["peak_force"] / r["hertz_peak_force"], r["contact_time"] / r["hertz_contact_time"],
                     r["rebound_velocity"] / r["scene"]["impactor"]["velocity"], r["energy"]["contact_loss"] / r["energy"]["initial"],
                     r["broken_facets"], r["energy"]["relative_error"]))
    for e in [0.0, 0.5, 1.0]:
        r = run(with_value(CRACKING, "contact", "glass_restitution", e))
        rows.append(("e_gls", e, r["peak_force"] / r["hertz_peak_force"], r["contact_time"] / r["hertz_contact_time"],
                     r["rebound_velocity"] / r["scene"]["impactor"]["velocity"], r["energy"]["contact_loss"] / r["energy"]["initial"],
                     r["broken_facets"], r["energy"]["relative_error"]))
    header = ["parameter", "value", "peak_over_hertz", "contact_time_over_hertz", "rebound_over_v0",
              "contact_loss_over_initial", "broken_facets", "energy_error"]
    os.makedirs(os.path.join(ROOT, "docs", "figures"), exist_ok=True)
    with open(os.path.join(ROOT, "docs", "figures", "restitution.csv"), "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(header)
        w.writerows(rows)
    fig, ax = plt.subplots(1, 2, figsize=(9, 3.6))
    ipt = [r for r in rows if r[0] == "e_ipt"]
    ax[0].plot([r[1] for r in ipt], [r[2] for r in ipt], "o-", label="peak force / Hertz")
    ax[0].plot([r[1] for r in ipt], [r[3] for r in ipt], "s-", label="contact time / Hertz")
    ax[0].plot([r[1] for r in ipt], [r[5] for r in ipt], "^-", label="contact loss / initial energy")
    ax[0].axhline(1.0, color="gray", lw=0.8)
    ax[0].set_xlabel("sphere-particle restitution e_ipt")
    ax[0].set_title("Hertz scene, 25 um sphere, 100 m/s, no fracture", fontsize=9)
    ax[0].legend(fontsize=8)
    gls = [r for r in rows if r[0] == "e_gls"]
    ax[1].plot([r[1] for r in gls], [r[2] for r in gls], "o-", label="peak force / Hertz")
    ax[1].plot([r[1] for r in gls], [r[6] / max(1, gls[-1][6]) for r in gls], "s-", label="broken facets (rel. to e=1)")
    ax[1].set_xlabel("crack-face restitution e_gls")
    ax[1].set_title("cracking scene, 25 um sphere, 300 m/s", fontsize=9)
    ax[1].legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(os.path.join(ROOT, "docs", "figures", "restitution.png"), dpi=110)
    print("| " + " | ".join(header) + " |")
    print("|" + "---|" * len(header))
    for r in rows:
        print("| " + " | ".join(f"{x:.4g}" if isinstance(x, float) else str(x) for x in r) + " |")


if __name__ == "__main__":
    main()
