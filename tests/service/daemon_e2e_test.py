#!/usr/bin/python3
"""End-to-end tests of `pdsfem serve`: the real daemon on a free loopback port, a real HTTP client.

Runs that must be timed or crashed at a chosen moment use the fake_engine fixture (--engine), which
keeps the `pdsfem run` contract; the submit-complete-query test uses the real engine.

usage: daemon_e2e_test.py PDSFEM_BINARY FAKE_ENGINE SOURCE_DIR [unittest args]
"""
import concurrent.futures
import json
import os
import shutil
import signal
import sqlite3
import subprocess
import sys
import tempfile
import time
import unittest
from urllib.parse import quote

from daemon_harness import Daemon

BINARY = FAKE = SOURCE = None


def fake_campaign(name, velocities, scene_name="quick"):
    return {"name": name,
            "base": {"name": scene_name, "plate": {"size": [4e-5, 3e-5, 2e-5]},
                     "mesh": {"fine_spacing": 2e-6, "coarse_spacing": 2e-6}},
            "groups": [{"grid": {"impactor.velocity": velocities}}]}


def pids_of(data):
    """The pids of the live runs the database knows, read straight from SQLite."""
    db = sqlite3.connect(os.path.join(data, "pdsfem.sqlite"))
    rows = db.execute("SELECT handle FROM attempts WHERE state='RUNNING' AND executor='local'"
                      " AND handle IS NOT NULL").fetchall()
    db.close()
    pids = [int(r[0].split(":")[0]) for r in rows]  # a local run's handle is PID:START
    return [p for p in pids if os.path.exists(f"/proc/{p}")]


def pictures_pending(d):
    """The daemon's count of finished runs whose pictures wait, from /metrics."""
    for line in d.get("/metrics").text.splitlines():
        if line.startswith("pdsfem_pictures_pending "):
            return int(line.split()[1])
    raise AssertionError("no pdsfem_pictures_pending in /metrics")


def alive(pid):
    try:
        with open(f"/proc/{pid}/stat") as f:
            return f.read().split(") ")[1][0] != "Z"
    except FileNotFoundError:
        return False


class DaemonTest(unittest.TestCase):
    def setUp(self):
        self.tmp = tempfile.mkdtemp(prefix="pdsfem-e2e-")
        self.data = os.path.join(self.tmp, "data")
        self.daemons = []

    def tearDown(self):
        for d in self.daemons:
            if d.proc and d.proc.poll() is None:
                d.kill9()
            d.close()
        shutil.rmtree(self.tmp, ignore_errors=True)

    def daemon(self, engine="fake", **kw):
        d = Daemon(BINARY, self.data, engine=FAKE if engine == "fake" else None, **kw)
        self.daemons.append(d)
        return d.start()

    def result_folder(self, job):
        """The folder of the attempt that produced a job's result (DATA/jobs/KEY/attempt-N)."""
        number = [a["number"] for a in job["attempts"] if a["state"] == "SUCCEEDED"][0]
        return os.path.join(self.data, "jobs", job["key"], f"attempt-{number}")

    def assert_no_overlap(self):
        for root, _, files in os.walk(os.path.join(self.data, "jobs")):
            self.assertNotIn("overlap", files, f"two runs of one job at once in {root}")

    def test_submit_run_query_results_equal_the_runs_result_json(self):
        d = self.daemon(engine="real")
        with open(os.path.join(SOURCE, "tests", "service", "e2e_tiny.json")) as f:
            campaign = json.load(f)
        out = d.submit(campaign)
        self.assertEqual(out["campaign"]["jobs"], 2)
        c = d.wait_campaign(out["campaign"]["id"], timeout=100)
        self.assertEqual(c["counts"]["COMPLETE"], 2, d.jobs(out["campaign"]["id"]))
        rows = d.get(f"/api/v1/results?campaign={c['id']}").json()["results"]
        self.assertEqual(len(rows), 2)
        for row in rows:
            job = d.get(f"/api/v1/jobs/{row['job_id']}").json()
            names = [a["name"] for a in job["artifacts"]]
            self.assertIn("result.json", names)
            on_disk = json.loads(d.get(f"/api/v1/jobs/{row['job_id']}/artifacts/result.json").text)
            self.assertEqual(row["result"], on_disk)
            self.assertEqual(job["result"], on_disk)
        csv = d.get(f"/api/v1/results?campaign={c['id']}&format=csv").text.splitlines()
        self.assertEqual(len(csv), 3)
        fast = d.get("/api/v1/results", params={"filter": "impactor.velocity>=200"}).json()["results"]
        self.assertEqual([r["impactor.velocity"] for r in fast], [300.0])
        # The two velocities are one mesh: the runs share one entry of DATA/cache, each saying so.
        entries = os.listdir(os.path.join(self.data, "cache"))
        self.assertEqual(len(entries), 1, entries)
        for row in rows:
            log = d.get(f"/api/v1/jobs/{row['job_id']}/artifacts/progress.jsonl").text
            events = [json.loads(line) for line in log.splitlines() if line.startswith("{")]
            paths = [os.path.basename(e["path"]) for e in events if e["event"] in ("mass_split_stored", "mass_split_cached")]
            self.assertEqual(paths, entries, log[-2000:])

    def test_kill9_of_the_daemon_then_restart_completes_every_job_exactly_once(self):
        d = self.daemon(jobs=2)
        cid = d.submit(fake_campaign("crash", [100, 200, 300], "held"))["campaign"]["id"]
        d.wait_until(lambda: len(pids_of(self.data)) == 2, what="two runs")
        # Both runs past their first checkpoint (every 2 of 10 steps), so both can resume.
        d.wait_until(lambda: sorted(j["progress"]["fraction"] for j in d.jobs(cid))[1:] >= [0.3, 0.3],
                     what="progress")
        children = pids_of(self.data)
        d.kill9()
        # PR_SET_PDEATHSIG: the runs die with the daemon, so a restart cannot run a job twice.
        d.wait_until(lambda: not any(alive(p) for p in children), timeout=5, what="orphans to die")
        d2 = self.daemon(jobs=2)
        d2.release_held_runs()
        c = d2.wait_campaign(cid, timeout=60)
        self.assertEqual(c["counts"]["COMPLETE"], 3)
        resumed = 0
        for job in d2.jobs(cid):
            full = d2.get(f"/api/v1/jobs/{job['id']}").json()
            self.assertEqual([a["state"] for a in full["attempts"]].count("SUCCEEDED"), 1)
            if full["attempts"][0]["state"] == "LOST":
                self.assertEqual(full["attempts"][1]["mode"], "resume")
                self.assertGreater(full["result"]["resumed_from"], 0)
                resumed += 1
        self.assertEqual(resumed, 2)
        db = sqlite3.connect(os.path.join(self.data, "pdsfem.sqlite"))
        self.assertEqual(db.execute("SELECT count(*) FROM results").fetchone()[0], 3)
        self.assert_no_overlap()

    def test_kill9_of_the_daemon_running_the_real_engine_resumes_from_the_checkpoint_to_the_uninterrupted_state_hash(
            self):
        with open(os.path.join(SOURCE, "campaigns", "smoke.json")) as f:
            campaign = json.load(f)
        campaign["base"]["output"] = {"checkpoint_interval": 0.2, "pictures": False}
        campaign["base"]["time"]["quiet_time"] = 1e-2  # run to end_time: long enough to be killed mid-run
        # Ten times smoke's (some 1200 steps, seconds of wall time), so that a run outlives its first
        # checkpoints by far: at three times, a loaded machine once let the only checkpointed run
        # end before the kill.
        campaign["base"]["time"]["end_time"] = 2e-7
        d = self.daemon(engine="real", jobs=2)
        cid = d.submit(campaign)["campaign"]["id"]

        def checkpointed():
            """{job id: step of the newest checkpoint its running attempt reported}, once one of them
            is less than half way, so that the kill comes long before that run could end"""
            out, early = {}, False
            for job in d.jobs(cid):
                attempts = d.get(f"/api/v1/jobs/{job['id']}").json()["attempts"]
                if attempts and attempts[-1]["state"] == "RUNNING" and attempts[-1]["last_checkpoint"]:
                    name = os.path.basename(attempts[-1]["last_checkpoint"])
                    out[job["id"]] = int(name[len("ckpt-"):-len(".h5")])
                    early = early or job["progress"]["fraction"] < 0.5
            return out if early else None

        # Killed once a run has a checkpoint, so the restart has something to resume from: a fresh
        # restart would give the same state_hash, so the hash alone cannot tell a resume happened.
        before = d.wait_until(checkpointed, timeout=120, what="a real run's first checkpoint, half way or less",
                              describe=lambda: str(d.jobs(cid)))
        d.kill9()
        d2 = self.daemon(engine="real", jobs=2)
        c = d2.wait_campaign(cid, timeout=240)
        self.assertEqual(c["counts"]["COMPLETE"], 3, d2.jobs(cid))
        resumed_jobs = 0
        for job in d2.jobs(cid):
            full = d2.get(f"/api/v1/jobs/{job['id']}").json()
            self.assertEqual([a["state"] for a in full["attempts"]].count("SUCCEEDED"), 1)
            # A run may finish between its checkpoint and the kill; every one the kill caught
            # after a checkpoint must resume from it.
            if job["id"] in before and full["attempts"][0]["state"] == "LOST":
                resumed_jobs += 1
                # The retried attempt resumed (its own progress.jsonl, not the lost attempt's) at or
                # after the checkpoint the lost attempt had reported.
                self.assertEqual(full["attempts"][1]["mode"], "resume", full["attempts"])
                log = d2.get(f"/api/v1/jobs/{job['id']}/artifacts/progress.jsonl")
                self.assertEqual(log.status_code, 200, log.text)
                events = [json.loads(line) for line in log.text.splitlines() if line.startswith("{")]
                resumed = [e for e in events if e.get("event") == "resumed"]
                self.assertEqual(len(resumed), 1, log.text[-2000:])
                self.assertGreaterEqual(resumed[0]["step"], before[job["id"]])
                self.assertGreater(resumed[0]["step"], 0)
            scene = os.path.join(self.tmp, f"scene-{job['id']}.json")
            with open(scene, "w") as f:
                json.dump(full["scene"], f)
            out = os.path.join(self.tmp, f"direct-{job['id']}")
            run = subprocess.run([BINARY, "run", scene, "--out", out, "--progress", "none"], capture_output=True,
                                 timeout=120)
            self.assertEqual(run.returncode, 0, run.stderr)
            with open(os.path.join(out, "result.json")) as f:
                self.assertEqual(full["result"]["state_hash"], json.load(f)["state_hash"])
        self.assertGreater(resumed_jobs, 0, f"no run was killed after its checkpoint {before}")

    def test_kill9_of_a_run_is_retried_from_its_checkpoint(self):
        d = self.daemon(jobs=1)
        cid = d.submit(fake_campaign("child", [100], "held"))["campaign"]["id"]
        d.wait_until(lambda: d.jobs(cid)[0]["progress"]["fraction"] >= 0.3, what="progress")
        os.kill(pids_of(self.data)[0], signal.SIGKILL)
        d.release_held_runs()
        c = d.wait_campaign(cid, timeout=30)
        self.assertEqual(c["counts"]["COMPLETE"], 1)
        job = d.get(f"/api/v1/jobs/{d.jobs(cid)[0]['id']}").json()
        self.assertEqual([a["state"] for a in job["attempts"]], ["FAILED", "SUCCEEDED"])
        self.assertIn("signal 9", job["attempts"][0]["reason"])
        self.assertEqual(job["attempts"][1]["mode"], "resume")
        self.assertGreaterEqual(job["result"]["resumed_from"], 2)

    def test_a_run_that_keeps_failing_ends_in_executor_error_with_the_reason(self):
        d = self.daemon(jobs=1, extra=["--max-attempts", "2"])
        cid = d.submit(fake_campaign("fail", [100], "fail"))["campaign"]["id"]
        c = d.wait_campaign(cid, timeout=20)
        self.assertEqual(c["counts"]["EXECUTOR_ERROR"], 1)
        job = d.get(f"/api/v1/jobs/{d.jobs(cid)[0]['id']}").json()
        self.assertEqual(len(job["attempts"]), 2)
        self.assertIn("failing as asked", job["reason"])

    def test_duplicate_and_concurrent_submissions_make_no_duplicate_jobs(self):
        d = self.daemon(jobs=1)
        campaign = fake_campaign("dupes", [100, 200, 300, 400], "slow")
        with concurrent.futures.ThreadPoolExecutor(8) as pool:
            outs = list(pool.map(lambda i: d.submit(campaign), range(8)))
        self.assertEqual(sum(o["jobs_new"] for o in outs), 4)
        keyed = [d.submit(campaign, key="same-key") for _ in range(3)]
        self.assertEqual(len({o["campaign"]["id"] for o in keyed}), 1)
        self.assertEqual([o["replayed"] for o in keyed], [False, True, True])
        conflict = d.post("/api/v1/campaigns", fake_campaign("other", [500]), headers={"Idempotency-Key": "same-key"})
        self.assertEqual(conflict.status_code, 409)
        self.assertEqual(len(d.get("/api/v1/jobs?limit=1000").json()["jobs"]), 4)

    def test_cancel_while_queued_running_and_after_completion_is_idempotent(self):
        d = self.daemon(jobs=1)
        done = d.submit(fake_campaign("done", [900]))["campaign"]["id"]
        d.wait_campaign(done)
        cid = d.submit(fake_campaign("cancel", [100, 200], "held"))["campaign"]["id"]
        running, queued = d.jobs(cid)
        d.wait_until(lambda: d.get(f"/api/v1/jobs/{running['id']}").json()["state"] == "RUNNING", what="running")
        self.assertEqual(d.post(f"/api/v1/jobs/{queued['id']}/cancel").json()["state"], "CANCELED")
        self.assertEqual(d.post(f"/api/v1/jobs/{queued['id']}/cancel").json()["state"], "CANCELED")
        self.assertIn(d.post(f"/api/v1/jobs/{running['id']}/cancel").json()["state"], ("CANCELING", "CANCELED"))
        d.wait_until(lambda: d.get(f"/api/v1/jobs/{running['id']}").json()["state"] == "CANCELED", what="canceled")
        job = d.get(f"/api/v1/jobs/{running['id']}").json()
        self.assertEqual(job["attempts"][-1]["state"], "CANCELED")
        self.assertEqual(job["attempts"][-1]["exit_status"], 3)  # SIGTERM: checkpoint, then exit 3
        done_job = d.jobs(done)[0]["id"]
        for _ in range(2):
            self.assertEqual(d.post(f"/api/v1/jobs/{done_job}/cancel").json()["state"], "COMPLETE")
        self.assertEqual(d.post(f"/api/v1/campaigns/{done}/cancel").json()["counts"]["COMPLETE"], 1)
        self.assertEqual(d.post("/api/v1/jobs/999/cancel").status_code, 404)

    def test_bad_input_gets_the_right_4xx_and_the_daemon_keeps_serving(self):
        d = self.daemon(jobs=1)
        good = fake_campaign("ok", [100])
        huge = fake_campaign("huge", list(range(1, 101)))
        huge["groups"][0]["grid"]["mesh.seed"] = list(range(1, 101))
        huge["groups"][0]["grid"]["glass.density"] = list(range(1000, 1002))
        deep = "[" * 10000 + "]" * 10000
        cases = [
            ("POST", "/api/v1/campaigns", "{not json", 400, "malformed_json", None),
            ("POST", "/api/v1/campaigns", deep, 400, "too_deep", None),
            ("POST", "/api/v1/campaigns", json.dumps({**good, "name": 3}), 422, "invalid_campaign", "/name"),
            ("POST", "/api/v1/campaigns", json.dumps({**good, "colour": "red"}), 422, "invalid_campaign", "/colour"),
            ("POST", "/api/v1/campaigns", json.dumps(fake_campaign("neg", [100, -5])), 422, "invalid_campaign",
             "/groups/0/grid/impactor.velocity/1"),
            ("POST", "/api/v1/campaigns", json.dumps(huge), 422, "invalid_campaign", "/groups/0"),
            ("POST", "/api/v1/campaigns", "x" * (5 << 20), 413, "body_too_large", None),
            ("GET", "/api/v1/results?filter=" + quote("impactor.velocity>=1;DROP TABLE jobs"), None, 400, "bad_filter",
             "filter"),
            ("GET", "/api/v1/results?filter=" + quote("result.morphology=x' OR '1'='1"), None, 200, None, None),
            ("GET", "/api/v1/results?filter=" + quote("name=1) OR (1=1"), None, 400, "bad_filter", "filter"),
            ("GET", "/api/v1/results?filter=" + quote("impactor.velocity>=1 UNION SELECT * FROM leases"), None, 400,
             "bad_filter", "filter"),
            ("GET", "/api/v1/jobs?limit=0", None, 400, "bad_parameter", "limit"),
            ("GET", "/api/v1/jobs?state=DONE", None, 400, "bad_parameter", "state"),
            ("GET", "/api/v1/jobs/1/artifacts/..%2F..%2Fpdsfem.sqlite", None, 404, "not_found", "name"),
            ("GET", "/api/v1/jobs/1/artifacts/../../pdsfem.sqlite", None, 404, "not_found", None),
            ("GET", "/api/v1/jobs/1/artifacts/%2Fetc%2Fpasswd", None, 404, "not_found", "name"),
            ("GET", "/api/v1/jobs/1/artifacts/checkpoint-2", None, 404, "not_found", "name"),
            ("GET", "/api/v1/jobs/99999", None, 404, "not_found", None),
            ("GET", "/api/v1/campaigns/abc", None, 404, "not_found", None),
            ("GET", "/api/v1/nothing", None, 404, "not_found", None),
        ]
        cid = d.submit(good)["campaign"]["id"]
        d.wait_campaign(cid)
        for method, path, body, status, code, field in cases:
            r = d.session.request(method, d.url + path, data=body, timeout=30)
            self.assertEqual(r.status_code, status, f"{method} {path[:60]}: {r.text[:200]}")
            if code:
                error = r.json()["error"]
                self.assertEqual(error["code"], code, path[:60])
                self.assertTrue(error["message"])
                if field:
                    self.assertEqual(error["field"], field, path[:60])
            self.assertEqual(d.get("/health").status_code, 200)
        self.assertEqual(len(d.get("/api/v1/jobs").json()["jobs"]), 1)  # the injection dropped nothing
        metrics = d.get("/metrics").text
        self.assertIn('pdsfem_jobs{state="COMPLETE"} 1', metrics)
        self.assertIn('pdsfem_http_responses_total{code="422"}', metrics)

    def test_a_token_guards_the_api_when_one_is_set(self):
        token = os.path.join(self.tmp, "token")
        with open(token, "w") as f:
            f.write("s3cret-token\n")
        d = self.daemon(extra=["--token-file", token])
        self.assertEqual(d.get("/api/v1/campaigns").status_code, 401)
        self.assertEqual(d.get("/api/v1/campaigns", headers={"Authorization": "Bearer wrong"}).status_code, 401)
        self.assertEqual(d.get("/api/v1/campaigns", headers={"Authorization": "Bearer s3cret-token"}).status_code, 200)
        self.assertEqual(d.get("/health").status_code, 200)
        self.assertNotIn("s3cret", open(self.data + ".log").read())
        other = Daemon(BINARY, os.path.join(self.tmp, "other"), extra=["--bind", "0.0.0.0"],
                       env={k: v for k, v in os.environ.items() if k != "PDSFEM_TOKEN"})
        with self.assertRaises(RuntimeError):
            other.start(timeout=5)

    def test_clean_stop_requeues_running_jobs_and_clients_work(self):
        d = self.daemon(jobs=1)
        path = os.path.join(self.tmp, "c.json")
        with open(path, "w") as f:
            json.dump(fake_campaign("cli", [100, 200], "held"), f)
        import subprocess
        server = {"url": d.url}
        run = lambda *a: subprocess.run([BINARY, *a, "--server", server["url"]], capture_output=True, text=True,
                                        timeout=60)
        out = run("submit", path)
        self.assertEqual(out.returncode, 0, out.stderr)
        self.assertIn("2 new", out.stdout)
        d.wait_until(lambda: pids_of(self.data), what="a run")
        self.assertIn("cli", run("status").stdout)
        self.assertIn("job", run("status", "1").stdout)
        self.assertEqual(d.stop(), 0)
        # A clean stop puts the interrupted run's job back in the queue (not CANCELED), so that a
        # restart runs it without anything submitted again.
        db = sqlite3.connect(os.path.join(self.data, "pdsfem.sqlite"))
        states = [r[0] for r in db.execute("SELECT state FROM jobs ORDER BY id")]
        attempts = [r[0] for r in db.execute("SELECT state FROM attempts ORDER BY id")]
        db.close()
        self.assertEqual(states, ["QUEUED", "QUEUED"], attempts)
        self.assertEqual(attempts, ["INTERRUPTED"])
        d.release_held_runs()
        server["url"] = self.daemon(jobs=2).url
        out = run("submit", path, "--wait")
        self.assertEqual(out.returncode, 0, out.stderr)
        table = run("results", "impactor.velocity>=150")
        self.assertEqual(len(table.stdout.strip().splitlines()), 2, table.stdout)
        self.assertEqual(len(run("results", "--csv").stdout.strip().splitlines()), 3)
        self.assertEqual(run("results", "bogus>1").returncode, 2)
        self.assertEqual(run("cancel", "1").returncode, 0)
        self.assert_no_overlap()

    def test_pictures_are_drawn_after_the_runs_once_each_and_never_while_a_run_waits(self):
        d = self.daemon(jobs=1)
        cid = d.submit(fake_campaign("pictures", [100, 200, 300, 400]))["campaign"]["id"]
        c = d.wait_campaign(cid, timeout=60)
        self.assertEqual(c["counts"]["COMPLETE"], 4)
        d.wait_until(lambda: pictures_pending(d) == 0, what="pictures drawn")
        run_ends, render_starts = [], []
        for job in d.jobs(cid):
            full = d.get(f"/api/v1/jobs/{job['id']}").json()
            self.assertEqual(full["result"]["pictures"]["status"], "written", full["result"]["pictures"])
            folder = self.result_folder(full)
            with open(os.path.join(folder, "renders")) as f:
                self.assertEqual(len(f.read().split()), 1, "drawn once")
            on_disk = json.loads(d.get(f"/api/v1/jobs/{job['id']}/artifacts/result.json").text)
            self.assertEqual(full["result"], on_disk)
            with open(os.path.join(folder, "run-times")) as f:
                run_ends += [float(line.split()[1]) for line in f]
            with open(os.path.join(folder, "render-times")) as f:
                render_starts += [float(line.split()[0]) for line in f]
        # One slot and four queued runs: every run ends before the first picture is drawn.
        self.assertLessEqual(max(run_ends), min(render_starts))
        # A restart draws nothing again.
        self.assertEqual(d.stop(), 0)
        d2 = self.daemon(jobs=1)
        time.sleep(1.0)
        self.assertEqual(pictures_pending(d2), 0)
        for job in d2.jobs(cid):
            full = d2.get(f"/api/v1/jobs/{job['id']}").json()
            with open(os.path.join(self.result_folder(full), "renders")) as f:
                self.assertEqual(len(f.read().split()), 1, "drawn once, also after a restart")

    def test_a_render_stopped_with_the_daemon_is_drawn_once_after_the_restart(self):
        d = self.daemon(jobs=1)
        cid = d.submit(fake_campaign("slow-pictures", [100], "slowrender"))["campaign"]["id"]
        d.wait_campaign(cid, timeout=60)
        db = os.path.join(self.data, "pdsfem.sqlite")
        state = lambda: sqlite3.connect(db).execute("SELECT pictures_state, pictures_tries FROM results").fetchone()
        d.wait_until(lambda: state()[0] == "RENDERING", what="a render")
        self.assertEqual(d.stop(), 0)
        self.assertEqual(state(), ("PENDING", 0), "stopped with the daemon: pending again, the try not counted")
        d2 = self.daemon(jobs=1)
        d2.release_held_runs()
        d2.wait_until(lambda: pictures_pending(d2) == 0, what="pictures drawn after the restart")
        self.assertEqual(state(), ("DONE", 1))
        full = d2.get(f"/api/v1/jobs/{d2.jobs(cid)[0]['id']}").json()
        self.assertEqual(full["result"]["pictures"]["status"], "written")
        with open(os.path.join(self.result_folder(full), "renders")) as f:
            self.assertEqual(len(f.read().split()), 1, "drawn once")


if __name__ == "__main__":
    BINARY, FAKE, SOURCE = sys.argv[1:4]
    unittest.main(argv=[sys.argv[0]] + sys.argv[4:], verbosity=2)
