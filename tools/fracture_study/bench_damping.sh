#!/usr/bin/env bash
# bench_damping.sh SCENE [REPS]: what time.damping 0.1 costs on SCENE, cracking and fracture-free,
# against the same scene undamped: the four variants run alternating, REPS times each (default 3),
# on 2 threads, and each run prints one line: variant, rep, wall s, set-up s, steps, fracture s,
# forces s, breaks. Release build in build/ (PDSFEM names another binary). Compare medians.
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
bin=${PDSFEM:-$here/../../build/bin/pdsfem}
scene=$1
reps=${2:-3}
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
/usr/bin/python3 - "$scene" "$work" <<'PY'
import json, os, sys
base = json.load(open(sys.argv[1]))
for name, damping, fracture in (("crack-undamped", 0, True), ("crack-damped", 0.1, True),
                                ("elastic-undamped", 0, False), ("elastic-damped", 0.1, False)):
    s = json.loads(json.dumps(base))
    s.setdefault("time", {})["damping"] = damping
    s.setdefault("fracture", {})["enabled"] = fracture
    s.setdefault("output", {}).update({"pictures": False, "checkpoint_interval": 0})
    os.makedirs(os.path.join(sys.argv[2], name))
    json.dump(s, open(os.path.join(sys.argv[2], name, "scene.json"), "w"))
PY
for rep in $(seq "$reps"); do
  for n in crack-undamped crack-damped elastic-undamped elastic-damped; do
    "$bin" run "$work/$n/scene.json" --out "$work/$n/out$rep" --threads 2 --progress none > /dev/null
    /usr/bin/python3 -c "
import json, sys
r = json.load(open(sys.argv[1])); s = r['stage_seconds']
print(sys.argv[2], sys.argv[3], round(r['wall_time'], 2), round(r['setup_time'], 2), r['steps'], round(s['fracture'], 2),
      round(s['forces'], 2), r['broken_facets'])" "$work/$n/out$rep/result.json" "$n" "$rep"
  done
done
