#!/usr/bin/env python3
"""small_scenes.py [--long] [--pdsfem BIN]: what the default damping of cracking runs
(time.damping "auto", engine 0.8.0) does on the small, coarse scenes the tests and the main job use,
each run undamped (time.damping 0) and at the default, on one thread (docs/fracture.md section 35).

- campaigns/smoke.json's three cases (2 um cells, 20 ns);
- tests/service/e2e_tiny.json's block (4 um cells) at 300 and 500 m/s, to 20 ns;
- with --long, the Slurm time-limit test's block (smoke's, 0.8 um cells, 300 m/s, 600 ns; about
  three minutes undamped).

Prints per run: breaks, fragments, debris volume and its share of the block, wall time.
"""
import argparse
import copy
import json
import os
import subprocess
import tempfile

HERE = os.path.dirname(os.path.abspath(__file__))
SOURCE = os.path.normpath(os.path.join(HERE, "..", ".."))


def base(path):
    with open(os.path.join(SOURCE, path)) as f:
        return json.load(f)["base"]


def scenes(long):
    smoke = base("campaigns/smoke.json")
    for v in (100, 300, 500):
        s = copy.deepcopy(smoke)
        s["impactor"]["velocity"] = v
        yield f"smoke {v} m/s", s
    tiny = base("tests/service/e2e_tiny.json")
    for v in (300, 500):
        s = copy.deepcopy(tiny)
        s["impactor"]["velocity"] = v
        s["time"].update(end_time=2e-8, quiet_time=1e-2)
        yield f"e2e_tiny {v} m/s, 20 ns", s
    if long:
        s = copy.deepcopy(smoke)
        s["mesh"] = {"fine_spacing": 0.8e-6, "coarse_spacing": 0.8e-6}
        s["impactor"]["velocity"] = 300
        s["time"].update(end_time=6e-7, quiet_time=1e-2)
        yield "Slurm limit block 300 m/s, 600 ns", s


def main():
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--long", action="store_true")
    p.add_argument("--pdsfem", default=os.path.join(SOURCE, "build", "bin", "pdsfem"))
    args = p.parse_args()
    with tempfile.TemporaryDirectory() as tmp:
        for i, (name, scene) in enumerate(scenes(args.long)):
            for damping in (0, "auto"):
                s = copy.deepcopy(scene)
                s["time"]["damping"] = damping
                s["output"] = {"pictures": False, "checkpoint_interval": 0}
                path = os.path.join(tmp, f"{i}-{damping}.json")
                with open(path, "w") as f:
                    json.dump(s, f)
                out = path[:-5]
                subprocess.run([args.pdsfem, "run", path, "--out", out, "--threads", "1", "--progress", "none"],
                               check=True, capture_output=True)
                with open(os.path.join(out, "result.json")) as f:
                    r = json.load(f)
                m, size = r["morphology"], s["plate"]["size"]
                debris = m["debris"]["volume"]
                print(f"{name}, time.damping {damping} (ratio {r['damping']['ratio']:g}): {r['broken_facets']} breaks, "
                      f"{m['fragments']['count']} fragments, debris {debris * 1e18:.1f} um^3 = "
                      f"{100 * debris / (size[0] * size[1] * size[2]):.2f}% of the block, {r['wall_time']:.1f} s",
                      flush=True)


if __name__ == "__main__":
    main()
