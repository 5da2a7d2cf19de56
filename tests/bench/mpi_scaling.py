"""Strong scaling of pdsfem-mpi on this machine, and what a rank sends and holds.

Runs one fracture-free scene threaded (1 and 2 threads) and over MPI (1 and 2 ranks of 1 thread),
alternating, REPEATS times each, and prints for each the median stepping time (wall_time -
setup_time from result.json), node-steps per second, its speed-up over 1 thread, the peak
resident memory per process (/usr/bin/time), and, for 2 ranks, the halo, contact-share,
whole-array gather and fracture-stage traffic per step and per node with the seconds each took.
Every run must end on the same state hash; the script stops if one does not.

usage: mpi_scaling.py PDSFEM PDSFEM_MPI WORKDIR [--spacing 1.2e-6] [--size 80e-6 60e-6 60e-6]
                      [--end-time 2e-8] [--repeats 3] [--scene SCENE.json]

--scene runs that scene instead (pictures off), e.g. a cracking Table 2 cell.
"""

import argparse
import json
import os
import platform
import re
import statistics
import subprocess

from plate_scene import uniform_plate_scene

ENV = dict(os.environ, OMPI_ALLOW_RUN_AS_ROOT="1", OMPI_ALLOW_RUN_AS_ROOT_CONFIRM="1",
           OMPI_MCA_rmaps_base_oversubscribe="1")


def cpu_model():
    with open("/proc/cpuinfo") as f:
        for line in f:
            if line.startswith("model name"):
                return line.split(":", 1)[1].strip()
    return platform.processor()


def run(command, out):
    # Each process's peak RSS (kB) comes from its own /usr/bin/time line.
    p = subprocess.run(command, capture_output=True, text=True, env=ENV)
    if p.returncode != 0:
        raise SystemExit(f"{' '.join(command)} failed:\n{p.stderr}")
    rss = [int(x) for x in re.findall(r"^maxrss_kB=(\d+)$", p.stderr, re.M)]
    with open(os.path.join(out, "result.json")) as f:
        return json.load(f), rss


def main():
    a = argparse.ArgumentParser()
    a.add_argument("pdsfem")
    a.add_argument("pdsfem_mpi")
    a.add_argument("workdir")
    a.add_argument("--spacing", type=float, default=1.2e-6)
    a.add_argument("--size", type=float, nargs=3, default=[80e-6, 60e-6, 60e-6])
    a.add_argument("--end-time", type=float, default=2e-8)
    a.add_argument("--repeats", type=int, default=3)
    a.add_argument("--scene", help="a scene file to run instead of the generated fracture-free plate")
    args = a.parse_args()
    os.makedirs(args.workdir, exist_ok=True)
    scene = uniform_plate_scene("mpi-scaling", args.size, args.spacing, False, args.end_time)
    if args.scene:
        with open(args.scene) as f:
            scene = json.load(f)
        scene.setdefault("output", {})["pictures"] = False
    scene_path = os.path.join(args.workdir, "scene.json")
    with open(scene_path, "w") as f:
        json.dump(scene, f)
    timer = ["/usr/bin/time", "-f", "maxrss_kB=%M"]
    configs = {
        "threaded, 1 thread": lambda out: timer + [args.pdsfem, "run", scene_path, "--out", out, "--threads", "1"],
        "threaded, 2 threads": lambda out: timer + [args.pdsfem, "run", scene_path, "--out", out, "--threads", "2"],
        "MPI, 1 rank x 1 thread": lambda out: ["mpirun", "-np", "1"] + timer +
        [args.pdsfem_mpi, "run", scene_path, "--out", out, "--threads", "1"],
        "MPI, 2 ranks x 1 thread": lambda out: ["mpirun", "-np", "2"] + timer +
        [args.pdsfem_mpi, "run", scene_path, "--out", out, "--threads", "1"],
    }
    seconds = {name: [] for name in configs}
    rss = {}
    last = {}
    hashes = set()
    for k in range(args.repeats):
        for i, (name, command) in enumerate(configs.items()):
            out = os.path.join(args.workdir, f"run-{i}-{k}")
            result, peak = run(command(out), out)
            seconds[name].append(result["wall_time"] - result["setup_time"])
            rss[name] = peak
            last[name] = result
            hashes.add(result["state_hash"])
    if len(hashes) != 1:
        raise SystemExit(f"the runs disagree: state hashes {sorted(hashes)}")
    r = last["threaded, 1 thread"]
    node_steps = r["nodes"] * r["steps"]
    stages = {name: {k: round(v, 2) for k, v in res["stage_seconds"].items() if v > 0} for name, res in last.items()}
    print(f"machine: {cpu_model()}, {os.cpu_count()} cores")
    print(f"scene: {r['nodes']} nodes, {r['tets']} tets, {r['steps']} steps, state hash {hashes.pop()}")
    base = statistics.median(seconds["threaded, 1 thread"])
    print(f"{'configuration':26s} {'median s':>9s} {'runs':>22s} {'Mnode-steps/s':>14s} {'speed-up':>9s} {'peak RSS MB':>14s}")
    for name, s in seconds.items():
        m = statistics.median(s)
        runs = " ".join(f"{x:.2f}" for x in s)
        mem = "/".join(f"{x / 1024:.0f}" for x in rss[name])
        print(f"{name:26s} {m:9.2f} {runs:>22s} {node_steps / m / 1e6:14.2f} {base / m:9.2f} {mem:>14s}")
    print(f"broken boundaries: {r['broken_facets']}")
    for name, st in stages.items():
        print(f"  stage seconds, {name} (last run): {st}")
    d = last["MPI, 2 ranks x 1 thread"]["decomposition"]
    steps = r["steps"]
    print("2 ranks: per rank", ", ".join(f"{k} {d[k]}" for k in ("owned_nodes", "ghost_nodes", "swept_tets")))
    for kind, count in (("halo", "halo_exchanges"), ("share", "shares"), ("gather", "gathers"),
                        ("fracture", "fracture_exchanges")):
        sent = d[f"{kind}_doubles_sent"]
        per_step = [8 * x / steps for x in sent]
        per_node = [8 * x / steps / n for x, n in zip(sent, d["owned_nodes"])]
        print(f"  {kind:8s}: {d[count]} calls; bytes sent a step per rank " + "/".join(f"{x:.0f}" for x in per_step) +
              "; a step per owned node " + "/".join(f"{x:.2f}" for x in per_node) +
              "; seconds " + "/".join(f"{x:.3f}" for x in d[f"{kind}_seconds"]))


if __name__ == "__main__":
    main()
