#!/usr/bin/python3
"""Load benchmark of `pdsfem serve` on loopback: many concurrent clients polling campaigns, jobs
and results while runs are in progress; bounded in clients, requests and time. Prints the machine,
the request count, errors and latency percentiles. Not a ctest: run it by hand.

usage: service_load.py PDSFEM_BINARY [FAKE_ENGINE] [--clients 32] [--requests 200] [--seconds 60]
With FAKE_ENGINE (build-*/bin/fake_engine) the runs are the test fixture's (cheap, so that the
figure is the daemon's); without, real tiny runs of tests/service/e2e_tiny.json.
"""
import argparse
import concurrent.futures
import json
import os
import platform
import shutil
import statistics
import sys
import tempfile
import time

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "service"))
from daemon_harness import Daemon  # noqa: E402


def percentile(values, p):
    values = sorted(values)
    return values[min(len(values) - 1, int(p / 100 * len(values)))]


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("binary")
    ap.add_argument("engine", nargs="?")
    ap.add_argument("--clients", type=int, default=32)
    ap.add_argument("--requests", type=int, default=200, help="per client")
    ap.add_argument("--seconds", type=float, default=60)
    a = ap.parse_args()
    tmp = tempfile.mkdtemp(prefix="pdsfem-load-")
    d = Daemon(a.binary, os.path.join(tmp, "data"), engine=a.engine, jobs=2).start()
    try:
        campaign = {"name": "load", "base": {"name": "slow", "plate": {"size": [4e-5, 3e-5, 2e-5]},
                                             "mesh": {"fine_spacing": 2e-6, "coarse_spacing": 2e-6}},
                    "groups": [{"grid": {"impactor.velocity": list(range(100, 2100, 100))}}]}
        cid = d.submit(campaign)["campaign"]["id"]
        paths = [f"/api/v1/campaigns/{cid}", "/api/v1/campaigns", f"/api/v1/jobs?campaign={cid}&limit=50",
                 "/api/v1/jobs/1", "/api/v1/results?filter=impactor.velocity%3E%3D500", "/metrics", "/health"]
        deadline = time.time() + a.seconds

        def client(i):
            import requests
            s = requests.Session()
            lat, errors = [], 0
            for n in range(a.requests):
                if time.time() > deadline:
                    break
                t = time.perf_counter()
                r = s.get(d.url + paths[(i + n) % len(paths)], timeout=30)
                lat.append(time.perf_counter() - t)
                errors += r.status_code != 200
            return lat, errors

        t0 = time.time()
        with concurrent.futures.ThreadPoolExecutor(a.clients) as pool:
            out = list(pool.map(client, range(a.clients)))
        wall = time.time() - t0
        lat = [x for l, _ in out for x in l]
        errors = sum(e for _, e in out)
        print(f"machine: {platform.node()} {platform.machine()} {os.cpu_count()} cpus, python {platform.python_version()}")
        print(f"{a.clients} clients, {len(lat)} requests in {wall:.1f} s ({len(lat) / wall:.0f}/s), {errors} errors")
        print("latency ms: p50 {:.1f}  p90 {:.1f}  p99 {:.1f}  max {:.1f}  mean {:.1f}".format(
            *(1000 * percentile(lat, p) for p in (50, 90, 99)), 1000 * max(lat), 1000 * statistics.mean(lat)))
        state = d.get(f"/api/v1/campaigns/{cid}").json()
        print("campaign during the test:", json.dumps(state["counts"]))
        return 1 if errors else 0
    finally:
        d.stop()
        d.close()
        shutil.rmtree(tmp, ignore_errors=True)


if __name__ == "__main__":
    sys.exit(main())
