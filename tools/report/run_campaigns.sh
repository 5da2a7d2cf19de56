#!/bin/sh
# Runs the report's campaigns through the daemon, one after the other, and prints each campaign's
# wall time. Usage: [JOBS=N] tools/report/run_campaigns.sh DATA_DIR PORT CAMPAIGN.json ...
# The daemon runs N jobs at once (default 1), one thread each, on 127.0.0.1:PORT with DATA_DIR
# (kept, so results accumulate and a rerun reuses finished jobs). The daemon draws the runs'
# pictures in slots no queued run can take, so most wait for the last campaign to end: the script
# waits until none is pending (/metrics pdsfem_pictures_pending), then SIGTERM stops the daemon.
set -e
cd "$(dirname "$0")/../.."
BIN=${PDSFEM:-build-report/bin/pdsfem}
DATA=$1; PORT=$2; shift 2
mkdir -p "$DATA"
"$BIN" serve --data "$DATA" --port "$PORT" --jobs "${JOBS:-1}" --threads-per-job 1 >>"$DATA/serve.log" 2>&1 &
SERVE=$!
trap 'kill -TERM $SERVE 2>/dev/null; wait $SERVE 2>/dev/null || true' EXIT
trap 'exit 1' INT TERM
for i in 1 2 3 4 5 6 7 8 9 10; do
  "$BIN" status --server "http://127.0.0.1:$PORT" >/dev/null 2>&1 && break
  sleep 1
done
for c in "$@"; do
  t0=$(date +%s)
  "$BIN" submit "$c" --wait --server "http://127.0.0.1:$PORT" | tail -3
  echo "campaign $c: $(( $(date +%s) - t0 )) s wall"
done
t0=$(date +%s)
while :; do
  pending=$(python3 -c "import sys, urllib.request
for line in urllib.request.urlopen('http://127.0.0.1:$PORT/metrics').read().decode().splitlines():
    if line.startswith('pdsfem_pictures_pending '): print(int(float(line.split()[1])))" 2>/dev/null || echo 0)
  [ "$pending" -gt 0 ] || break
  sleep 2
done
echo "pictures: $(( $(date +%s) - t0 )) s wall after the last campaign"
