"""Peak resident memory of one run, per node: how large a mesh this machine holds.

Writes a uniform plate (80 x 60 x 60 um by default) at the given spacing, runs it with `pdsfem run`
for a few steps (time.end_time 20 ps) under /usr/bin/time -v and prints its nodes, tets, set-up
time, peak resident memory and that memory per node. The peak comes at the end of the set-up
(docs/parallel.md, "What is not split yet"), so a few steps measure a whole run's.

usage: peak_memory.py PDSFEM WORKDIR [--spacing 6.7e-7] [--size 80e-6 60e-6 60e-6] [--fracture]
                      [--threads 2]
"""

import argparse
import json
import os
import re
import subprocess
import sys

from plate_scene import uniform_plate_scene


def main():
    a = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    a.add_argument("pdsfem")
    a.add_argument("workdir")
    a.add_argument("--spacing", type=float, default=6.7e-7)
    a.add_argument("--size", type=float, nargs=3, default=[80e-6, 60e-6, 60e-6])
    a.add_argument("--fracture", action="store_true", help="fracture on (the default criterion)")
    a.add_argument("--threads", type=int, default=2)
    args = a.parse_args()
    os.makedirs(args.workdir, exist_ok=True)
    scene = uniform_plate_scene("peak-memory", args.size, args.spacing, args.fracture, 2e-11)
    scene_path = os.path.join(args.workdir, "scene.json")
    with open(scene_path, "w") as f:
        json.dump(scene, f)
    out = os.path.join(args.workdir, "run")
    p = subprocess.run(["/usr/bin/time", "-v", args.pdsfem, "run", scene_path, "--out", out,
                        "--threads", str(args.threads), "--progress", "none"],
                       capture_output=True, text=True)
    if p.returncode != 0:
        sys.exit(f"pdsfem run failed ({p.returncode}): {p.stderr[-2000:]}")
    peak_kb = int(re.search(r"Maximum resident set size \(kbytes\): (\d+)", p.stderr).group(1))
    with open(os.path.join(out, "result.json")) as f:
        r = json.load(f)
    print(f"spacing {args.spacing:g} m, fracture {'on' if args.fracture else 'off'}, {args.threads} threads")
    print(f"nodes {r['nodes']}, tets {r['tets']}, set-up {r['setup_time']:.1f} s")
    print(f"peak resident memory {peak_kb / 1e6:.2f} GB, {peak_kb * 1e3 / r['nodes'] / 1e3:.2f} kB a node")


if __name__ == "__main__":
    main()
