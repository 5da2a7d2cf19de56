"""A real `pdsfem serve` on a free loopback port, for the end-to-end tests and the load benchmark.

Daemon(binary, data, engine=None, ...) starts the daemon, waits until /health answers, and offers
the HTTP calls (requests, a real client) and the two ways to stop it: stop() (SIGTERM, clean) and
kill9() (SIGKILL, as a crash).
"""
import json
import os
import signal
import socket
import subprocess
import time

import requests


def free_port():
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


class Daemon:
    def __init__(self, binary, data, engine=None, jobs=2, extra=(), env=None, cancel_grace=3):
        self.binary, self.data, self.engine, self.concurrency, self.extra = binary, data, engine, jobs, list(extra)
        self.cancel_grace = cancel_grace
        self.env = env
        self.port = free_port()
        self.url = f"http://127.0.0.1:{self.port}"
        self.proc = None
        self.session = requests.Session()

    def start(self, timeout=20):
        cmd = [self.binary, "serve", "--data", self.data, "--port", str(self.port), "--jobs", str(self.concurrency),
               "--lease-seconds", "5", "--cancel-grace", str(self.cancel_grace)] + self.extra
        if self.engine:
            cmd += ["--engine", self.engine]
        self.log = open(self.data + ".log", "a")
        self.proc = subprocess.Popen(cmd, stdout=self.log, stderr=subprocess.STDOUT, env=self.env)
        deadline = time.time() + timeout
        while time.time() < deadline:
            if self.proc.poll() is not None:
                raise RuntimeError(f"daemon exited with {self.proc.returncode}: {open(self.data + '.log').read()}")
            try:
                if requests.get(self.url + "/health", timeout=1).status_code == 200:
                    return self
            except requests.RequestException:  # not listening yet, or (a loaded machine) slow to answer
                pass
            time.sleep(0.05)
        raise RuntimeError("daemon did not answer /health")

    def release_held_runs(self):
        """Lets fake_engine's "held" runs past step 3 and its "slowrender" draws start (fake_engine.cpp)."""
        open(os.path.join(self.data, "release"), "w").close()

    def stop(self, timeout=None):
        """SIGTERM and wait (by default 30 s, or the cancel grace and 15 s); one that outlasts it is killed."""
        if self.proc and self.proc.poll() is None:
            self.proc.send_signal(signal.SIGTERM)
            try:
                self.proc.wait(timeout=timeout if timeout is not None else max(30, self.cancel_grace + 15))
            except subprocess.TimeoutExpired:
                self.kill9()
                raise
        return self.proc.returncode

    def close(self):
        self.session.close()
        if getattr(self, "log", None):
            self.log.close()

    def kill9(self):
        self.proc.send_signal(signal.SIGKILL)
        self.proc.wait(timeout=10)

    def get(self, path, **kw):
        return self.session.get(self.url + path, timeout=30, **kw)

    def post(self, path, body=None, data=None, headers=None):
        if body is not None:
            data = json.dumps(body)
        return self.session.post(self.url + path, data=data, headers=headers or {}, timeout=60)

    def submit(self, campaign, key=None):
        r = self.post("/api/v1/campaigns", campaign, headers={"Idempotency-Key": key} if key else None)
        assert r.status_code in (200, 201), r.text
        return r.json()

    def wait_campaign(self, cid, timeout=60):
        deadline = time.time() + timeout
        while time.time() < deadline:
            c = self.get(f"/api/v1/campaigns/{cid}").json()
            if c["finished"]:
                return c
            time.sleep(0.1)
        raise AssertionError(f"campaign {cid} did not finish: {c}")

    def jobs(self, cid):
        return self.get(f"/api/v1/jobs?campaign={cid}&limit=1000").json()["jobs"]

    def wait_until(self, predicate, timeout=30, what="condition", describe=None):
        """PREDICATE's first true value; on a timeout, DESCRIBE() (where given) says what was seen."""
        deadline = time.time() + timeout
        while time.time() < deadline:
            value = predicate()
            if value:
                return value
            time.sleep(0.05)
        seen = f"; {describe()}" if describe else ""
        raise AssertionError(f"timed out waiting for {what}{seen}")
