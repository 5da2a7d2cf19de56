#!/usr/bin/python3
"""Hardening tests of `pdsfem serve` (issue 13): the real daemon on a free loopback port.

A corpus of malformed requests (every answer a 4xx JSON error, the daemon alive and /health
answering throughout), slow and bursting clients, damaged databases refused at start, one daemon a
folder and a port, planted links never followed or served, byte ranges, a point resubmitted while
it is being canceled, and keep-alive latency. Every loop is bounded in count and time; only
127.0.0.1 is contacted.

usage: daemon_hardening_test.py PDSFEM_BINARY FAKE_ENGINE SOURCE_DIR [unittest args]
"""
import http.client
import json
import os
import re
import selectors
import shutil
import socket
import sqlite3
import statistics
import subprocess
import sys
import tempfile
import threading
import time
import unittest

from daemon_harness import Daemon, free_port

BINARY = FAKE = SOURCE = None


def fake_campaign(name, velocities, scene_name="quick"):
    return {"name": name,
            "base": {"name": scene_name, "plate": {"size": [4e-5, 3e-5, 2e-5]},
                     "mesh": {"fine_spacing": 2e-6, "coarse_spacing": 2e-6}},
            "groups": [{"grid": {"impactor.velocity": velocities}}]}


def raw_request(port, data, timeout=10):
    """Sends raw bytes, returns (status, headers, body) of the first response; status 0: none."""
    with socket.create_connection(("127.0.0.1", port), timeout=timeout) as s:
        try:
            s.sendall(data)
        except (BrokenPipeError, ConnectionResetError):
            pass
        out = b""
        deadline = time.time() + timeout
        try:
            while time.time() < deadline:
                chunk = s.recv(65536)
                if not chunk:
                    break
                out += chunk
                head, sep, body = out.partition(b"\r\n\r\n")
                if sep:
                    length = [int(l.split(b":", 1)[1]) for l in head.split(b"\r\n")
                              if l.lower().startswith(b"content-length:")]
                    if length and len(body) >= length[0]:
                        break
        except (socket.timeout, ConnectionResetError):
            pass
    head, _, body = out.partition(b"\r\n\r\n")
    lines = head.split(b"\r\n")
    try:
        status = int(lines[0].split()[1])
    except (IndexError, ValueError):
        return 0, {}, out
    headers = {}
    for l in lines[1:]:
        k, _, v = l.partition(b":")
        headers[k.strip().lower().decode()] = v.strip().decode("latin-1")
    return status, headers, body


def cmdline(pid):
    try:
        with open(f"/proc/{pid}/cmdline", "rb") as f:
            return f.read()
    except OSError:
        return b""


def get(path, extra=b""):
    return b"GET " + path + b" HTTP/1.1\r\nHost: 127.0.0.1\r\nConnection: close\r\n" + extra + b"\r\n"


def post(path, body, extra=b""):
    return (b"POST " + path + b" HTTP/1.1\r\nHost: 127.0.0.1\r\nConnection: close\r\nContent-Type: application/json\r\n"
            + b"Content-Length: " + str(len(body)).encode() + b"\r\n" + extra + b"\r\n" + body)


def chunked(path, chunks, extra=b""):
    body = b"".join(b"%x\r\n%s\r\n" % (len(c), c) for c in chunks) + b"0\r\n\r\n"
    return (b"POST " + path + b" HTTP/1.1\r\nHost: 127.0.0.1\r\nConnection: close\r\nTransfer-Encoding: chunked\r\n"
            + extra + b"\r\n" + body)


BAD_UTF8 = [b"%ff", b"%c0%ae", b"%ed%a0%80", b"%f8%88%80%80%80", b"%e2%82", b"%80"]
CONTROLS = [b"%00", b"%01", b"%1b%5b31m", b"%7f", b"%0d%0a"]


def bad_request_corpus():
    """(name, raw request bytes): each must get a 4xx JSON error."""
    good = json.dumps(fake_campaign("ok", [100])).encode()
    cases = []
    # The finds.
    for p in [b"/%ff", b"/health%ff", b"/api/v1/nosuch%c0%ae", b"/api/v1/results?filter=%ff%3D1",
              b"/api/v1/results?state=%ff", b"/api/v1/jobs?filter=%ff", b"/api/v1/jobs/1/artifacts/%c0%ae",
              b"/api/v1/results?impactor.velocity=1", b"/api/v1/results?filters=", b"/api/v1/results?Filter=",
              b"/api/v1/results?camapign=999", b"/api/v1/jobs?status=QUEUED", b"/api/v1/jobs?offset=2",
              b"/api/v1/jobs?limit=1&limit=abc", b"/api/v1/jobs?limit=%2B5", b"/api/v1/jobs?limit=0x64",
              b"/api/v1/jobs?after=99999999999999999999999", b"/api/v1/results?filter=impactor.velocity%3D200%00garbage",
              b"/health?x=1", b"/metrics?format=json", b"/api/v1/nothing", b"/api/v1/campaigns/abc"]:
        cases.append(("find " + p.decode(), get(p)))
    # dry_run is a parameter of the submission now (issue 15): its value is checked, and it is given once.
    for q in [b"dry_run=yes", b"dry_run=1", b"dry_run=", b"dry_run=true&dry_run=true", b"dry_run=TRUE"]:
        cases.append(("dry_run " + q.decode(), post(b"/api/v1/campaigns?" + q, good)))
    cases.append(("nul in Idempotency-Key", post(b"/api/v1/campaigns", good, b"Idempotency-Key: a\x00b\r\n")))
    cases.append(("folded header", get(b"/health", b"X-A: 1\r\n  folded\r\n")))
    # Invalid UTF-8 and control characters in every path segment.
    templates = [[b"api", b"v1", b"campaigns", b"1"], [b"api", b"v1", b"campaigns", b"1", b"cancel"],
                 [b"api", b"v1", b"jobs", b"1"], [b"api", b"v1", b"jobs", b"1", b"artifacts"],
                 [b"api", b"v1", b"jobs", b"1", b"artifacts", b"result.json"], [b"api", b"v1", b"results"],
                 [b"health"], [b"metrics"]]
    for t in templates:
        for i in range(len(t)):
            for bad in BAD_UTF8[:3] + CONTROLS[:2]:
                segs = list(t)
                segs[i] = segs[i] + bad
                cases.append((f"segment {i} of /{b'/'.join(t).decode()} + {bad.decode()}", get(b"/" + b"/".join(segs))))
    # Every query parameter of every listing: bad text, bad numbers, duplicates, unknown spellings.
    params = {b"/api/v1/jobs": [b"campaign", b"state", b"filter", b"limit", b"after"],
              b"/api/v1/results": [b"campaign", b"state", b"filter", b"limit", b"format"],
              b"/api/v1/campaigns": [b"limit", b"offset"]}
    numeric = {b"campaign", b"limit", b"after", b"offset"}
    for path, names in params.items():
        for name in names:
            values = BAD_UTF8 + CONTROLS
            if name in numeric:
                values += [b"%2B5", b"0x64", b"1e3", b"-1", b"%205", b"5%20", b"", b"1.0", b"99999999999999999999"]
            else:
                values += [b"x%00y"]
            for v in values:
                cases.append((f"{path.decode()}?{name.decode()}={v.decode()}", get(path + b"?" + name + b"=" + v)))
            cases.append((f"{path.decode()} duplicate {name.decode()}", get(path + b"?" + name + b"=1&" + name + b"=1")))
            cases.append((f"{path.decode()} {name.decode()} upper", get(path + b"?" + name.upper() + b"=1")))
            cases.append((f"{path.decode()} name with bad utf8", get(path + b"?" + name + b"%ff=1")))
    # Filter injection and malformed terms.
    for f in [b"impactor.velocity%3E%3D1%3BDROP%20TABLE%20jobs", b"name%3D1)%20OR%20(1%3D1",
              b"impactor.velocity%3E%3D1%20UNION%20SELECT%20*%20FROM%20leases", b"impactor.velocity%3Dinf",
              b"impactor.velocity%3Dnan", b"impactor.velocity%3D0x10", b"impactor.velocity%3D%201",
              b"impactor.velocity%3D%2B1", b"job.id%3D1.5", b"job.state%3DDONE", b"%2C", b"a", b"impactor.velocity",
              b"impactor.velocity%3D1%2C%2C", b"impactor.velocity%3D" + b"9" * 400,
              b"%2C".join([b"impactor.velocity%3D1"] * 40), b"x" * 5000]:
        cases.append(("filter " + f[:40].decode(), get(b"/api/v1/results?filter=" + f)))
        cases.append(("jobs filter " + f[:40].decode(), get(b"/api/v1/jobs?filter=" + f)))
    # Headers: control characters, bad UTF-8, names, framing.
    for h in [b"X-A: a\x00b", b"X-A: a\x01b", b"X-A: \x1b[31mred", b"X-A: a\x7f", b"X-A: \xff\xfe", b"X-A: \xc0\xae",
              b"X A: b", b"X-A : b", b": empty", b"X-A", b"Idempotency-Key: \xff", b"Authorization: Bearer \x00x",
              b"Host: a\r\nHost: b", b"Content-Length: 1\r\nContent-Length: 2", b"Content-Length: -1",
              b"Content-Length: 0x10", b"Content-Length: 1 1", b"Transfer-Encoding: gzip", b"Expect: magic",
              b"Transfer-Encoding: chunked\r\nContent-Length: 3"]:
        cases.append(("header " + repr(h[:30]), get(b"/health", h + b"\r\n")))
    cases.append(("bare LF", b"GET /health HTTP/1.1\nHost: x\n\n"))
    cases.append(("no version", b"GET /health\r\n\r\n"))
    cases.append(("HTTP/2.0", b"GET /health HTTP/2.0\r\nHost: x\r\n\r\n"))
    cases.append(("raw byte in target", b"GET /heal\xffth HTTP/1.1\r\nHost: x\r\n\r\n"))
    cases.append(("space in target", b"GET /he alth HTTP/1.1\r\nHost: x\r\n\r\n"))
    cases.append(("absolute-form", b"GET http://x/health HTTP/1.1\r\nHost: x\r\n\r\n"))
    cases.append(("nul in request line", b"GET /health\x00 HTTP/1.1\r\nHost: x\r\n\r\n"))
    cases.append(("method not a token", b"G(T /health HTTP/1.1\r\nHost: x\r\n\r\n"))
    cases.append(("head too large", get(b"/health", b"X-Big: " + b"a" * 20000 + b"\r\n")))
    cases.append(("too many headers", get(b"/health", b"".join(b"X-%d: 1\r\n" % i for i in range(150)))))
    # Wrong methods on known paths: 405.
    for method in [b"DELETE", b"PUT", b"PATCH", b"OPTIONS"]:
        for path in [b"/health", b"/api/v1/campaigns", b"/api/v1/jobs/1", b"/api/v1/results"]:
            cases.append((f"{method.decode()} {path.decode()}", method + b" " + path +
                          b" HTTP/1.1\r\nHost: x\r\nConnection: close\r\nContent-Length: 0\r\n\r\n"))
    cases.append(("POST to GET-only", post(b"/api/v1/results", b"{}")))
    # Bodies: depth and size bombs, chunked bombs and bad chunking.
    cases.append(("depth bomb", post(b"/api/v1/campaigns", b"[" * 100000 + b"]" * 100000)))
    cases.append(("object depth bomb", post(b"/api/v1/campaigns", b'{"a":' * 5000 + b"1" + b"}" * 5000)))
    cases.append(("size bomb", post(b"/api/v1/campaigns", b" " * (5 << 20))))
    cases.append(("declared size bomb", b"POST /api/v1/campaigns HTTP/1.1\r\nHost: x\r\nContent-Length: 99999999999\r\n\r\n"))
    cases.append(("chunked bomb", chunked(b"/api/v1/campaigns", [b"x" * 65536] * 80)))
    cases.append(("chunked depth bomb", chunked(b"/api/v1/campaigns", [b"[" * 50000, b"]" * 50000])))
    cases.append(("chunk size overflow", b"POST /api/v1/campaigns HTTP/1.1\r\nHost: x\r\nTransfer-Encoding: chunked\r\n\r\n"
                  b"ffffffffffffffff\r\n"))
    cases.append(("chunk size not hex", b"POST /api/v1/campaigns HTTP/1.1\r\nHost: x\r\nTransfer-Encoding: chunked\r\n\r\n"
                  b"zz\r\nab\r\n0\r\n\r\n"))
    cases.append(("chunk without CRLF", b"POST /api/v1/campaigns HTTP/1.1\r\nHost: x\r\nTransfer-Encoding: chunked\r\n\r\n"
                  b"2\r\nabcd\r\n0\r\n\r\n"))
    cases.append(("malformed json", post(b"/api/v1/campaigns", b"{not json")))
    cases.append(("invalid utf8 in json", post(b"/api/v1/campaigns", b'{"name": "\xff"}')))
    cases.append(("campaign too many points", post(b"/api/v1/campaigns", json.dumps(
        {"name": "big", "groups": [{"grid": {"impactor.velocity": list(range(1, 200)),
                                              "mesh.seed": list(range(1, 200))}}]}).encode())))
    cases.append(("escape in campaign name, bad value", post(b"/api/v1/campaigns", json.dumps(
        {**fake_campaign("\x1b[2J\x1b]0;pwned\x07", [-1])}).encode())))
    return cases


class HardeningTest(unittest.TestCase):
    def setUp(self):
        self.tmp = tempfile.mkdtemp(prefix="pdsfem-hard-")
        self.data = os.path.join(self.tmp, "data")
        self.daemons = []

    def tearDown(self):
        for d in self.daemons:
            if d.proc and d.proc.poll() is None:
                d.kill9()
            d.close()
        shutil.rmtree(self.tmp, ignore_errors=True)

    def daemon(self, data=None, **kw):
        d = Daemon(BINARY, data or self.data, engine=FAKE, **kw)
        self.daemons.append(d)
        return d.start()

    def refused_start(self, data, port=None, extra=()):
        """Runs `pdsfem serve` expecting it to refuse: (exit status, its output)."""
        cmd = [BINARY, "serve", "--data", data, "--port", str(port or free_port()), "--engine", FAKE, *extra]
        run = subprocess.run(cmd, capture_output=True, text=True, timeout=20)
        self.assertNotEqual(run.returncode, 0, f"started on {data}: {run.stdout}")
        return run.returncode, run.stdout + run.stderr

    def test_bad_request_corpus_gets_4xx_json_errors_and_the_daemon_keeps_serving(self):
        d = self.daemon(jobs=1)
        cid = d.submit(fake_campaign("ok", [100]))["campaign"]["id"]
        d.wait_campaign(cid)
        cases = bad_request_corpus()
        self.assertGreaterEqual(len(cases), 300)
        deadline = time.time() + 120
        for i, (name, data) in enumerate(cases):
            self.assertLess(time.time(), deadline, "the corpus took too long")
            status, headers, body = raw_request(d.port, data)
            self.assertTrue(400 <= status < 500, f"{name}: {status} {body[:200]!r}")
            self.assertIn("application/json", headers.get("content-type", ""), name)
            error = json.loads(body)["error"]  # well-formed JSON, whatever the request held
            self.assertTrue(error["code"] and error["message"], name)
            self.assertIsNone(d.proc.poll(), f"the daemon exited after {name}")
            if i % 20 == 0:
                self.assertEqual(raw_request(d.port, get(b"/health"))[0], 200, f"/health after {name}")
        self.assertEqual(d.get("/health").status_code, 200)
        self.assertEqual(len(d.get("/api/v1/jobs").json()["jobs"]), 1)  # nothing was dropped or added
        with open(d.data + ".log") as log:
            self.assertNotIn("terminate", log.read())
        # The escape sequences of a campaign name never reach a terminal raw.
        d.submit({**fake_campaign("\x1b[2Jred\x1b]0;t\x07", [150])})
        out = subprocess.run([BINARY, "status", "--server", d.url], capture_output=True, text=True, timeout=30)
        self.assertNotIn("\x1b", out.stdout)
        self.assertIn("\\x1b", out.stdout)

    def test_strict_numbers_bearer_scheme_and_idempotency_over_the_parsed_body(self):
        token = os.path.join(self.tmp, "token")
        with open(token, "w") as f:
            f.write("s3cret\n")
        d = self.daemon(extra=["--token-file", token])
        for scheme in ["Bearer", "bearer", "BEARER"]:
            r = d.get("/api/v1/campaigns", headers={"Authorization": f"{scheme} s3cret"})
            self.assertEqual(r.status_code, 200, scheme)
        self.assertEqual(d.get("/api/v1/campaigns", headers={"Authorization": "Basic s3cret"}).status_code, 401)
        auth = {"Authorization": "Bearer s3cret"}
        body = fake_campaign("idem", [100])
        first = d.post("/api/v1/campaigns", data=json.dumps(body), headers={**auth, "Idempotency-Key": "k1"})
        self.assertEqual(first.status_code, 201, first.text)
        again = d.post("/api/v1/campaigns", data=json.dumps(body, indent=3, sort_keys=True),
                       headers={**auth, "Idempotency-Key": "k1"})
        self.assertEqual(again.status_code, 200, again.text)  # same document, other whitespace: a replay
        self.assertTrue(again.json()["replayed"])
        self.assertEqual(d.get("/api/v1/jobs?limit=1000", headers=auth).status_code, 200)
        self.assertEqual(d.get("/api/v1/jobs?after=999999999999999999", headers=auth).status_code, 200)

    def test_slow_clients_do_not_starve_health_and_are_cut_at_the_deadline(self):
        d = self.daemon(extra=["--request-deadline", "8"])
        stop = time.time() + 20
        outcomes = []

        def trickle():
            s = socket.create_connection(("127.0.0.1", d.port), timeout=2)
            request = get(b"/health", b"X-Pad: " + b"a" * 400 + b"\r\n")
            got = b""
            try:
                for byte in request:
                    if time.time() > stop:
                        break
                    s.sendall(bytes([byte]))
                    time.sleep(0.25)
                    s.setblocking(False)
                    try:
                        got += s.recv(4096)
                    except BlockingIOError:
                        pass
                    s.setblocking(True)
                    if got:
                        break
            except (BrokenPipeError, ConnectionResetError):
                got = got or b"reset"
            s.close()
            outcomes.append(got)

        threads = [threading.Thread(target=trickle) for _ in range(64)]
        for t in threads:
            t.start()
        latencies = []
        while time.time() < stop:
            t0 = time.time()
            status = raw_request(d.port, get(b"/health"), timeout=5)[0]
            latencies.append(time.time() - t0)
            self.assertEqual(status, 200)
            time.sleep(0.2)
        for t in threads:
            t.join(timeout=10)
        # Starved, a probe waits for a slow client's 8 s deadline; a loaded machine (these probes share
        # the GIL with 64 trickling threads) can delay one probe by some 100 ms, never by seconds.
        self.assertLess(max(latencies), 3.0, f"/health took {max(latencies):.3f} s under 64 slow clients")
        self.assertLess(statistics.median(latencies), 0.1, "the median /health under 64 slow clients")
        self.assertEqual(len(outcomes), 64)
        cut = [o for o in outcomes if o.startswith(b"HTTP/1.1 408") or o == b"reset"]
        self.assertEqual(len(cut), 64, "every slow client is cut at the 8 s deadline")
        print(f"slow clients: {len(latencies)} /health probes, max {max(latencies) * 1000:.1f} ms, "
              f"p50 {statistics.median(latencies) * 1000:.1f} ms", file=sys.stderr)

    def test_a_burst_of_500_connections_is_answered_and_the_client_cap_holds(self):
        d = self.daemon()
        sel = selectors.DefaultSelector()
        socks = []
        for _ in range(500):
            s = socket.socket()
            s.setblocking(False)
            s.connect_ex(("127.0.0.1", d.port))
            socks.append(s)
        for s in socks:
            sel.register(s, selectors.EVENT_WRITE)
        pending, answers = set(socks), {}
        deadline = time.time() + 30
        while pending and time.time() < deadline:
            for key, ev in sel.select(timeout=1):
                s = key.fileobj
                if ev & selectors.EVENT_WRITE:
                    try:
                        s.send(get(b"/health"))
                    except OSError:
                        answers[s] = b"send failed"
                        pending.discard(s)
                        sel.unregister(s)
                        continue
                    sel.modify(s, selectors.EVENT_READ)
                else:
                    try:
                        chunk = s.recv(65536)
                    except OSError:
                        chunk = b""
                    answers[s] = answers.get(s, b"") + chunk
                    if not chunk or b"}" in answers[s]:
                        pending.discard(s)
                        sel.unregister(s)
        for s in socks:
            s.close()
        ok = sum(1 for a in answers.values() if a.startswith(b"HTTP/1.1 200"))
        self.assertEqual(len(pending), 0, f"{len(pending)} of 500 connections unanswered")
        self.assertEqual(ok, 500, f"{ok} of 500 answered 200")
        # The per-client cap: a daemon that takes 8 connections from one address answers a 9th 503.
        d2 = self.daemon(data=os.path.join(self.tmp, "capped"), extra=["--max-client-connections", "8"])
        # The daemon counts a connection when a worker takes it from the accept queue, so on a loaded
        # machine the 8 idle ones may not all be counted yet: a probe answered 200 until then is no
        # failure. Idle, they stay counted for the 30 s request deadline; without the cap the probe
        # never gets a 503 and the wait fails.
        idle = [socket.create_connection(("127.0.0.1", d2.port)) for _ in range(8)]
        seen = []

        def capped():
            seen.append(raw_request(d2.port, get(b"/health")))
            self.assertIn(seen[-1][0], (200, 503), seen[-1][2])
            return seen[-1][0] == 503

        d2.wait_until(capped, timeout=15, what="the 9th connection refused")
        status, headers, body = seen[-1]
        self.assertEqual(json.loads(body)["error"]["code"], "too_many_connections")
        for s in idle:
            s.close()
        d2.wait_until(lambda: raw_request(d2.port, get(b"/health"))[0] == 200, timeout=10, what="a free slot")

    def make_store(self):
        """A data folder with one completed job, stopped cleanly (its WAL checkpointed)."""
        d = self.daemon(jobs=1)
        cid = d.submit(fake_campaign("db", [123]))["campaign"]["id"]
        d.wait_campaign(cid)
        job = d.jobs(cid)[0]["id"]
        self.assertEqual(d.stop(), 0)
        return os.path.join(self.data, "pdsfem.sqlite"), job

    def test_damaged_or_foreign_databases_are_refused_at_start_and_a_flipped_result_is_detected(self):
        db, job = self.make_store()
        with open(db, "rb") as f:
            good = f.read()
        self.assertGreater(len(good), 4096 * 3)

        def variant(name, content=None, build=None):
            data = os.path.join(self.tmp, name)
            os.makedirs(data)
            path = os.path.join(data, "pdsfem.sqlite")
            if build:
                build(path)
            else:
                with open(path, "wb") as f:
                    f.write(content)
            return data

        page = 4096
        flipped = bytearray(good)
        flipped[page * 1: page * 2] = bytes((b ^ 0x5A) for b in flipped[page * 1: page * 2])

        def foreign(path):
            c = sqlite3.connect(path)
            c.execute("CREATE TABLE notes(x)")
            c.commit()
            c.close()

        def newer(path):
            with open(path, "wb") as f:
                f.write(good)
            c = sqlite3.connect(path)
            c.execute("PRAGMA user_version = 99")
            c.commit()
            c.close()

        expectations = [
            (variant("zero", b""), "empty (0 bytes)"),
            (variant("truncated", good[: len(good) // 2]), "malformed"),
            (variant("flipped", bytes(flipped)), "pdsfem.sqlite"),
            (variant("text", b"this is not a database at all, just text\n" * 10), "not an SQLite database"),
            (variant("foreign", build=foreign), "not a pdsfem store"),
            (variant("newer", build=newer), "newer than this build"),
        ]
        for data, message in expectations:
            size_before = os.path.getsize(os.path.join(data, "pdsfem.sqlite"))
            code, out = self.refused_start(data)
            self.assertEqual(code, 1, out)
            self.assertIn("refusing to start", out)
            self.assertIn(message, out)
            self.assertEqual(os.path.getsize(os.path.join(data, "pdsfem.sqlite")), size_before, "the file was changed")
        # A byte flipped inside a stored result keeps the file well-formed; its checksum catches it.
        at = good.find(b'"peak_force":')
        self.assertGreater(at, 0)
        digit = at + len(b'"peak_force":')
        damaged = bytearray(good)
        damaged[digit] = ord("7") if damaged[digit] != ord("7") else ord("8")
        with open(db, "wb") as f:
            f.write(bytes(damaged))
        d = self.daemon(jobs=1)
        for path in [f"/api/v1/jobs/{job}", "/api/v1/results"]:
            r = d.get(path)
            self.assertEqual(r.status_code, 500, r.text)
            self.assertEqual(r.json()["error"]["code"], "database_damaged")
            self.assertIn(f"job {job}", r.json()["error"]["message"])
        self.assertEqual(d.get("/health").status_code, 200)

    def test_one_daemon_a_folder_even_without_daemon_lock_and_one_a_port(self):
        d = self.daemon()
        code, out = self.refused_start(self.data)
        self.assertIn("another daemon uses", out)
        self.assertIn(f"pid {d.proc.pid}", out)
        os.remove(os.path.join(self.data, "daemon.lock"))
        code, out = self.refused_start(self.data)
        self.assertIn("another daemon uses", out)
        code, out = self.refused_start(os.path.join(self.tmp, "other"), port=d.port)
        self.assertIn("Address already in use", out)
        self.assertEqual(d.get("/health").status_code, 200)
        # --data that cannot be used says why, and never blames another daemon.
        a_file = os.path.join(self.tmp, "file")
        open(a_file, "w").close()
        for data, message in [(a_file, "is not a directory"), (os.path.join(a_file, "sub"), "cannot create")]:
            code, out = self.refused_start(data)
            self.assertIn(message, out)
            self.assertNotIn("another daemon", out)
        if os.geteuid() != 0:
            locked = os.path.join(self.tmp, "locked")
            os.makedirs(locked)
            os.chmod(locked, 0o500)
            code, out = self.refused_start(locked)
            self.assertIn("cannot use the data folder", out)
            os.chmod(locked, 0o700)

    def test_planted_links_are_never_followed_or_served_and_ranges_conform(self):
        secret_dir = os.path.join(self.tmp, "outside")
        os.makedirs(secret_dir)
        secret = os.path.join(secret_dir, "secret.json")
        with open(secret, "w") as f:
            f.write('{"secret": "outside the job folder"}')
        d = self.daemon(jobs=1)
        cid = d.submit(fake_campaign("links", [100], "held"))["campaign"]["id"]
        job = d.jobs(cid)[0]["id"]
        d.wait_until(lambda: d.get(f"/api/v1/jobs/{job}").json()["progress"]["fraction"] >= 0.3, what="progress")
        attempt = d.get(f"/api/v1/jobs/{job}").json()
        folder = [os.path.join(r, x) for r, dirs, _ in os.walk(os.path.join(self.data, "jobs"))
                  for x in dirs if x == "attempt-1"][0]
        os.symlink(secret, os.path.join(folder, "evil.json"))
        os.symlink(secret_dir, os.path.join(folder, "linkdir"))
        os.link(secret, os.path.join(folder, "hard.json"))
        os.makedirs(os.path.join(folder, "pictures"), exist_ok=True)
        os.symlink(secret, os.path.join(folder, "pictures", "evil.png"))
        # Kill the run: the next attempt carries the folder over (copies of regular files only).
        pid = [int(p) for p in os.listdir("/proc") if p.isdigit() and folder.encode() in cmdline(p)][0]
        os.kill(pid, 9)
        d.release_held_runs()
        c = d.wait_campaign(cid, timeout=60)
        self.assertEqual(c["counts"]["COMPLETE"], 1, attempt)
        second = folder.replace("attempt-1", "attempt-2")
        self.assertTrue(os.path.isdir(second))
        for name in ["evil.json", "linkdir", "hard.json", "pictures/evil.png"]:
            self.assertFalse(os.path.lexists(os.path.join(second, name)), f"{name} was carried over")
        listed = [a["name"] for a in d.get(f"/api/v1/jobs/{job}/artifacts").json()["artifacts"]]
        self.assertIn("result.json", listed)
        # Finished checkpoints are products (a user resumes or inspects a run elsewhere); partial ones never are.
        self.assertFalse([n for n in listed if ("checkpoint" in n or "ckpt" in n)
                          and not re.fullmatch(r"ckpt-\d{1,18}\.h5", n)], listed)
        # Plant the same links in the served folder: never listed, never served.
        for name, target in [("evil.json", secret), ("pictures/evil.png", secret)]:
            os.makedirs(os.path.dirname(os.path.join(second, name)), exist_ok=True)
            os.symlink(target, os.path.join(second, name))
        os.link(secret, os.path.join(second, "hard.json"))
        for partial in ["ckpt-7.h5.tmp", "ckpt-x.h5", "old-checkpoint.h5"]:
            with open(os.path.join(second, partial), "wb") as f:
                f.write(b"partial")
        with open(os.path.join(second, "ckpt-8.h5"), "wb") as f:
            f.write(b"whole")
        listed = [a["name"] for a in d.get(f"/api/v1/jobs/{job}/artifacts").json()["artifacts"]]
        self.assertIn("ckpt-8.h5", listed)
        self.assertEqual(d.get(f"/api/v1/jobs/{job}/artifacts/ckpt-8.h5").content, b"whole")
        for name in ["evil.json", "hard.json", "pictures/evil.png", "ckpt-7.h5.tmp", "ckpt-x.h5", "old-checkpoint.h5"]:
            self.assertNotIn(name, listed)
            r = d.get(f"/api/v1/jobs/{job}/artifacts/{name}")
            self.assertEqual(r.status_code, 404, name)
            self.assertNotIn("outside", r.text)
        # Byte ranges of result.json: one range served, beyond the end 416, several ignored.
        url = f"/api/v1/jobs/{job}/artifacts/result.json"
        whole = d.get(url).content
        r = d.get(url, headers={"Range": "bytes=0-9"})
        self.assertEqual((r.status_code, r.content), (206, whole[:10]))
        self.assertEqual(r.headers["Content-Range"], f"bytes 0-9/{len(whole)}")
        r = d.get(url, headers={"Range": "bytes=-5"})
        self.assertEqual((r.status_code, r.content), (206, whole[-5:]))
        r = d.get(url, headers={"Range": "bytes=99999-"})
        self.assertEqual(r.status_code, 416)
        self.assertEqual(r.headers["Content-Range"], f"bytes */{len(whole)}")
        self.assertLess(len(r.content), 500)
        r = d.get(url, headers={"Range": "bytes=" + ",".join(f"{i}-{i}" for i in range(1000))})
        self.assertEqual((r.status_code, r.content), (200, whole))  # several ranges: not offered
        r = d.get(url, headers={"Range": "bytes=" + ",".join(f"{i}-{i}" for i in range(2000))})
        self.assertEqual(r.status_code, 431)  # a head past 16 KiB
        r = d.get(url, headers={"Range": "bytes=zz"})
        self.assertEqual((r.status_code, r.content), (200, whole))
        r = d.get("/health", headers={"Range": "bytes=99999-"})
        self.assertEqual(r.status_code, 200)

    def test_a_point_resubmitted_while_canceling_runs_again(self):
        d = self.daemon(jobs=1)
        campaign = fake_campaign("again", [100], "held")
        cid = d.submit(campaign)["campaign"]["id"]
        job = d.jobs(cid)[0]["id"]
        d.wait_until(lambda: d.get(f"/api/v1/jobs/{job}").json()["state"] == "RUNNING", what="running")
        self.assertEqual(d.post(f"/api/v1/jobs/{job}/cancel").json()["state"], "CANCELING")
        out = d.submit(campaign)
        self.assertEqual(out["jobs_new"], 1, out)
        # The held run cannot end by itself before the release, so the cancel must end its attempt (a
        # checkpoint, exit 3) while the point is queued again; only then may the next attempt finish.
        d.wait_until(lambda: d.get(f"/api/v1/jobs/{job}").json()["attempts"][0]["state"] == "CANCELED", timeout=60,
                     what="the canceled attempt to end")
        d.release_held_runs()
        d.wait_until(lambda: d.get(f"/api/v1/jobs/{job}").json()["state"] in ("COMPLETE", "CANCELED"), timeout=60,
                     what="the job to end")
        full = d.get(f"/api/v1/jobs/{job}").json()
        self.assertEqual(full["state"], "COMPLETE", full)
        self.assertEqual([a["state"] for a in full["attempts"]], ["CANCELED", "SUCCEEDED"], full)
        self.assertEqual(full["attempts"][0]["exit_status"], 3, full)

    def test_keep_alive_requests_answer_without_a_nagle_stall(self):
        d = self.daemon()
        # A Nagle / delayed-ACK stall costs about 40 ms on every request of a round, however idle the
        # machine; load only slows some rounds. So: three rounds of 100, and the best round's median
        # must stay under 10 ms (0.1-0.2 ms idle).
        conn = http.client.HTTPConnection("127.0.0.1", d.port, timeout=5)
        medians, slowest = [], 0.0
        for _ in range(3):
            times = []
            for i in range(100):
                t0 = time.perf_counter()
                path = "/health" if i % 2 else "/api/v1/jobs?limit=5"
                conn.request("GET", path)
                r = conn.getresponse()
                r.read()
                times.append(time.perf_counter() - t0)
                self.assertEqual(r.status, 200)
            medians.append(statistics.median(times))
            slowest = max(slowest, max(times))
        conn.close()
        print(f"keep-alive GET: round medians {', '.join(f'{m * 1000:.2f}' for m in medians)} ms, "
              f"max {slowest * 1000:.2f} ms", file=sys.stderr)
        self.assertLess(min(medians), 0.010)


if __name__ == "__main__":
    BINARY, FAKE, SOURCE = sys.argv[1:4]
    unittest.main(argv=[sys.argv[0]] + sys.argv[4:], verbosity=2)
