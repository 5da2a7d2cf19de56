#!/bin/bash
# tests/bench/render_all.sh DATA [RENDER_RUN_PY] [SLOTS]: draws the pictures of every run folder of a
# daemon's DATA (DATA/jobs/*/attempt-*) again, SLOTS at a time (default 2, the daemon's two job slots),
# into a scratch folder (the runs' own pictures are left alone), and prints the elapsed seconds.
# Compare two renderers by passing each as RENDER_RUN_PY in turn on the same DATA.
set -e
DATA=$1; SCRIPT=${2:-$(dirname "$0")/../../engine/scripts/render_run.py}; SLOTS=${3:-2}
[ -d "$DATA/jobs" ] || { echo "render_all.sh: $DATA/jobs is not a folder (a daemon's --data)" >&2; exit 2; }
OUT=$(mktemp -d)
trap 'rm -rf "$OUT"' EXIT
runs=$(ls -d "$DATA"/jobs/*/attempt-* | wc -l)
t0=$(date +%s.%N)
ls -d "$DATA"/jobs/*/attempt-* | xargs -P "$SLOTS" -I{} sh -c \
  'out="$2/$(echo "$1" | md5sum | cut -c1-12)"; /usr/bin/python3 "$0" "$1" --out "$out" >/dev/null 2>&1 || { echo "render_all.sh: drawing $1 failed" >&2; touch "$out.failed"; }' \
  "$SCRIPT" {} "$OUT" || true
t1=$(date +%s.%N)
failed=$(ls "$OUT" | grep -c '\.failed$' || true)
/usr/bin/python3 -c "print('%s: %d run folders drawn in %.1f s, %d at a time; %d failed (a failed one is no timing)' % ('$SCRIPT', $runs, $t1 - $t0, $SLOTS, $failed))"
[ "$failed" = 0 ]
