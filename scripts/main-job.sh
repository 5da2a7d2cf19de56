#!/usr/bin/env bash
# The README's main command: set up, build, start the daemon on its defaults (127.0.0.1:8737, data
# ./pdsfem-data), submit campaigns/smoke.json, wait with progress shown, print the results table
# and where each job's pictures are, and stop the daemon (also on failure or Ctrl-C).
set -euo pipefail
cd "$(dirname "$0")/.."

scripts/setup.sh
cmake -S . -B build -DCMAKE_BUILD_TYPE=Release
cmake --build build -j2

server=http://127.0.0.1:8737
build/bin/pdsfem serve --data ./pdsfem-data > pdsfem-data.log 2>&1 &
daemon=$!
stop_daemon() {
  if kill -0 "$daemon" 2>/dev/null; then
    kill -TERM "$daemon"   # clean stop: runs checkpoint, their jobs go back to the queue
    wait "$daemon" || true
  fi
}
trap stop_daemon EXIT

for _ in $(seq 100); do
  if curl -fsS "$server/health" > /dev/null 2>&1 || python3 -c "import urllib.request,sys; urllib.request.urlopen('$server/health')" 2>/dev/null; then
    break
  fi
  kill -0 "$daemon" 2>/dev/null || { echo "the daemon did not start:"; cat pdsfem-data.log; exit 1; }
  sleep 0.1
done

build/bin/pdsfem submit campaigns/smoke.json --wait --server "$server"
campaign=$(build/bin/pdsfem status --server "$server" | awk '$2 == "smoke" {print $1; exit}')
echo
build/bin/pdsfem results --campaign "$campaign" --server "$server"
echo
echo "pictures and other artifacts, by job:"
python3 - "$server" "$campaign" <<'PY'
import json, sys, time, urllib.request
server, campaign = sys.argv[1], sys.argv[2]
jobs = json.load(urllib.request.urlopen(f"{server}/api/v1/jobs?campaign={campaign}&limit=1000"))["jobs"]
# The daemon draws pictures after the runs, off their critical path: wait for the last ones.
def pending():
    for line in urllib.request.urlopen(f"{server}/metrics").read().decode().splitlines():
        if line.startswith("pdsfem_pictures_pending "):
            return int(line.split()[1])
    return 0
t0 = time.time()
while pending() > 0 and time.time() - t0 < 600:
    time.sleep(0.5)
print(f"  (pictures drawn {time.time() - t0:.0f} s after the last run)")
for job in jobs:
    detail = json.load(urllib.request.urlopen(f"{server}/api/v1/jobs/{job['id']}"))
    folder = next((a for a in reversed(detail["attempts"]) if a["state"] == "SUCCEEDED"), None)
    pictures = [a["name"] for a in detail["artifacts"] if a["name"].startswith("pictures/")]
    status = (detail.get("result") or {}).get("pictures", {}).get("status", "?")
    print(f"  job {job['id']} v={job['parameters'].get('impactor.velocity')} m/s: "
          f"pdsfem-data/jobs/{job['key']}/attempt-{folder['number'] if folder else '?'}/ "
          f"({len(pictures)} pictures, {status}; {server}/api/v1/jobs/{job['id']}/artifacts)")
PY
echo
echo "to browse these results in the dashboard: build/bin/pdsfem serve --data ./pdsfem-data, then open"
echo "  $server/#/campaigns/$campaign"
