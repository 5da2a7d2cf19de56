#!/bin/bash
# Two engine binaries alternating on one scene: each run's set-up, fracture and forces stages, and
# the time after the last step (the process's elapsed time less the result's wall_time: the
# result document, the crack files). One thread, as the daemon's jobs run. Prints one line a run.
#   tests/bench/run_phases_ab.sh BASE_PDSFEM NEW_PDSFEM SCENE.json CACHE_DIR [RUNS (3)]
# A copied binary finds its libpdsfem.so through LD_LIBRARY_PATH (its RUNPATH is its build's).
set -euo pipefail
base=$1 new=$2 scene=$3 cache=$4 runs=${5:-3}
out=$(mktemp -d)
trap 'rm -rf "$out"' EXIT
for i in $(seq "$runs"); do
  for which in base new; do
    bin=$base
    [[ $which == new ]] && bin=$new
    dir=$out/$which-$i
    t0=$(date +%s.%N)
    "$bin" run "$scene" --out "$dir" --threads 1 --cache "$cache" >/dev/null 2>&1
    t1=$(date +%s.%N)
    /usr/bin/python3 - "$dir/result.json" "$which" "$t0" "$t1" <<'PY'
import json, sys
r = json.load(open(sys.argv[1]))
s = r["stage_seconds"]
elapsed = float(sys.argv[4]) - float(sys.argv[3])
print(f"{sys.argv[2]} {r['state_hash']} elapsed {elapsed:.2f} setup {r['setup_time']:.2f} "
      f"fracture {s['fracture']:.2f} forces {s['forces']:.2f} after {elapsed - r['wall_time']:.2f}")
PY
  done
done
