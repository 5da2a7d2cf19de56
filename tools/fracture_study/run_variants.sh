#!/usr/bin/env bash
# run_variants.sh DIR NAME...: runs DIR/NAME/scene.json into DIR/NAME/out one after another, one
# thread each, and appends each run's one-line summary (summarize.py) to DIR/summary.txt.
# PDSFEM names the binary (default build/bin/pdsfem).
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
bin=${PDSFEM:-$here/../../build/bin/pdsfem}
dir=$1
shift
for name in "$@"; do
  "$bin" run "$dir/$name/scene.json" --out "$dir/$name/out" --threads 1 --progress none > "$dir/$name/log" 2>&1
  /usr/bin/python3 "$here/summarize.py" "$dir/$name" | tee -a "$dir/summary.txt"
done
