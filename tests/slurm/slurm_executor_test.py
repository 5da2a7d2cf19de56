"""The Slurm executor against a real single-node Slurm (Debian's slurm-wlm and munge).

tests/slurm/local_slurm.sh starts munged, slurmctld and slurmd on localhost (installing them where
missing) with everything under a temporary folder, and stops them at the end. Where they cannot
start here the whole class is skipped with the harness's reason; ctest reports the skip (exit 77).

Each case runs the real engine under `pdsfem serve --executor slurm`:
- the smoke campaign completes, every job once, as Slurm batch jobs;
- kill -9 of the daemon mid-campaign, then a restart: the new daemon adopts the Slurm jobs that
  went on running, and every job completes exactly once (one attempt, one Slurm job each);
- scancel from outside is noticed and recorded as a cancel from outside, and not retried;
- a job requeued mid-run (scontrol requeue, as preemption or a node's drain does) resumes from its
  checkpoint under the same Slurm job and ends with the state_hash of an uninterrupted run;
- a run over two ranks (--ranks-per-job 2) is one job of two tasks started by srun, and requeued
  mid-run it resumes over two ranks to the threaded run's state_hash;
- a run at its time limit is told to checkpoint (SIGUSR1 before the limit), requeues itself and
  ends with the same state_hash;
- a run that never gets past its set-up before the signal (the fake engine's "stall") is requeued
  from the same step three times, not a fourth: the job fails with the reason and is not retried.

usage: slurm_executor_test.py PDSFEM SOURCE_DIR FAKE_ENGINE [CASE ...]
"""
import json
import os
import shutil
import sqlite3
import subprocess
import sys
import tempfile
import time
import unittest

import jsonschema

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "service"))
from daemon_harness import Daemon  # noqa: E402

BINARY = os.path.abspath(sys.argv[1]) if len(sys.argv) > 1 else "build/bin/pdsfem"
SOURCE = os.path.abspath(sys.argv[2]) if len(sys.argv) > 2 else "."
FAKE = os.path.abspath(sys.argv[3]) if len(sys.argv) > 3 else "build/bin/fake_engine"
MPI_ENGINE = BINARY + "-mpi"  # pdsfem-mpi, built beside pdsfem with -DPDSFEM_MPI=ON
HARNESS = os.path.join(SOURCE, "tests", "slurm", "local_slurm.sh")
SKIP = 77
skipped_because = []  # the harness's reason, when Slurm cannot start here


def smoke():
    with open(os.path.join(SOURCE, "campaigns", "smoke.json")) as f:
        return json.load(f)


def long_campaign(name, velocities, spacing=1.0e-6, end_time=1.2e-7):
    """Real runs of about ten seconds on one thread (4 s of set-up, 7 s of steps) that checkpoint
    every 0.2 s of wall time: the cases act on a run after its first checkpoint, and it must still
    be running then (at 6e-8 s it had 3.5 s left on an idle machine)."""
    c = smoke()
    c["name"] = name
    c["base"]["name"] = name
    c["base"]["mesh"] = {"fine_spacing": spacing, "coarse_spacing": spacing}
    c["base"]["time"]["end_time"] = end_time
    c["base"]["time"]["quiet_time"] = 1e-2  # to end_time: long enough to be interrupted
    c["base"]["output"] = {"checkpoint_interval": 0.2, "pictures": False}
    c["groups"][0]["grid"]["impactor.velocity"] = velocities
    return c


class SlurmExecutorTest(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.root = tempfile.mkdtemp(prefix="pdsfem-slurm-")
        cls.slurm_dir = os.path.join(cls.root, "slurm")
        r = subprocess.run(["bash", HARNESS, "start", cls.slurm_dir], capture_output=True, text=True, timeout=600)
        if r.returncode == SKIP:
            skipped_because.append(r.stderr.strip())
            raise unittest.SkipTest(r.stderr.strip())
        if r.returncode != 0:
            raise RuntimeError(f"local_slurm.sh start failed ({r.returncode}): {r.stderr}")
        cls.env = dict(os.environ, SLURM_CONF=os.path.join(cls.slurm_dir, "slurm.conf"))

    @classmethod
    def tearDownClass(cls):
        subprocess.run(["bash", HARNESS, "stop", cls.slurm_dir], timeout=120)
        if not os.environ.get("PDSFEM_KEEP_TEST_DATA"):
            shutil.rmtree(cls.root, ignore_errors=True)

    def setUp(self):
        self.data = tempfile.mkdtemp(prefix="data-", dir=self.root)
        self.daemons = []

    def tearDown(self):
        for d in self.daemons:
            if d.proc and d.proc.poll() is None:
                d.stop()
            d.close()
        # No job of this case is left to disturb the next.
        subprocess.run(["scancel", "--full", "--user", str(os.getuid())], env=self.env, timeout=60)

    def daemon(self, extra=(), engine=None):
        d = Daemon(BINARY, self.data, engine=engine, jobs=3, env=self.env,
                   extra=["--executor", "slurm", "--watch-seconds", "0.3", "--threads-per-job", "1"] + list(extra))
        self.daemons.append(d)
        return d.start()

    def slurm(self, *args):
        r = subprocess.run(list(args), env=self.env, capture_output=True, text=True, timeout=60)
        self.assertEqual(r.returncode, 0, f"{' '.join(args)}: {r.stderr}")
        return r.stdout

    def slurm_field(self, job_id, key):
        value = (self.slurm_fields(job_id, [key]) or {}).get(key)
        self.assertIsNotNone(value, f"no {key} for Slurm job {job_id}")
        return value

    def slurm_fields(self, job_id, keys):
        """{key: value} from `scontrol show job`, None for a job the controller no longer holds."""
        r = subprocess.run(["scontrol", "show", "job", "-o", job_id], env=self.env, capture_output=True, text=True,
                           timeout=60)
        if r.returncode != 0:
            return None
        fields = dict(f.split("=", 1) for f in r.stdout.split() if "=" in f)
        return {k: fields.get(k) for k in keys}

    def let_requeues_go(self, d, job_id, released):
        """Slurm holds a requeued job back (BeginTime, two minutes) so that the node has let go of it;
        here each is let go after five seconds (at once, slurmd refuses it: "Job credential revoked"),
        once per requeue: RELEASED holds the (handle, Restarts) pairs let go. Every attempt's Slurm
        job is looked at, so that a second attempt, which the assertions refuse, cannot hang a case."""
        for a in self.attempts(d, job_id):
            if not a["handle"]:
                continue
            f = self.slurm_fields(a["handle"], ["JobState", "Reason", "Restarts"])
            key = (a["handle"], f and f["Restarts"])
            if f and f["JobState"] == "PENDING" and f["Reason"] == "BeginTime" and key not in released:
                self.slurm("scontrol", "update", f"jobid={a['handle']}", "StartTime=now+5")
                released.add(key)

    def wait_through_requeues(self, d, cid, job_id, timeout, what):
        """The campaign once it has finished, each requeue of its job let go on the way."""
        released = set()

        def finished():
            self.let_requeues_go(d, job_id, released)
            time.sleep(0.5)
            return d.get(f"/api/v1/campaigns/{cid}").json()["finished"]
        d.wait_until(finished, timeout=timeout, what=what, describe=lambda: self.what_was_seen(d, job_id))
        return d.get(f"/api/v1/campaigns/{cid}").json()

    def what_was_seen(self, d, job_id):
        """For a timeout's message: the attempts, their Slurm jobs and the run's events but progress."""
        attempts = self.attempts(d, job_id)
        lines = [f"attempts {[(a['state'], a['handle'], a['reason']) for a in attempts]}"]
        for a in attempts:
            if a["handle"]:
                lines.append(f"Slurm job {a['handle']}: " + str(self.slurm_fields(
                    a["handle"], ["JobState", "Reason", "Restarts", "RunTime", "StartTime", "ExitCode"])))
        text = d.get(f"/api/v1/jobs/{job_id}/artifacts/progress.jsonl").text
        events = []
        for line in text.splitlines():
            try:
                e = json.loads(line) if line.startswith("{") else {"text": line}
            except json.JSONDecodeError:  # a line being written
                e = {"text": line}
            if e.get("event") not in ("progress", "checkpoint"):
                events.append({k: v for k, v in e.items() if k != "path"})
        lines.append(f"events {events[-20:]}")
        with open(self.data + ".log") as log:
            lines.append("daemon log tail: " + log.read()[-2000:])
        return "\n".join(lines)

    def attempts(self, d, job_id):
        return d.get(f"/api/v1/jobs/{job_id}").json()["attempts"]

    def start_direct_run(self, scene):
        """An uninterrupted run of SCENE on one thread, beside the case's own: (process, folder)."""
        path = os.path.join(self.root, f"direct-{time.monotonic_ns()}")
        with open(path + ".json", "w") as f:
            json.dump(scene, f)
        proc = subprocess.Popen([BINARY, "run", path + ".json", "--out", path, "--progress", "none", "--threads", "1"],
                                stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)
        self.addCleanup(proc.kill)  # a case that fails first leaves no run to load the next ones
        return proc, path

    def direct_run_hash(self, proc, path):
        _, err = proc.communicate(timeout=900)
        self.assertEqual(proc.returncode, 0, err)
        with open(os.path.join(path, "result.json")) as f:
            return json.load(f)["state_hash"]

    def direct_state_hash(self, scene):
        return self.direct_run_hash(*self.start_direct_run(scene))

    def progress_events(self, d, job_id, kind):
        """The job's progress lines of one kind; every line, the batch script's too, must fit the schema."""
        return self.events_of(d.get(f"/api/v1/jobs/{job_id}/artifacts/progress.jsonl").text, kind)

    def events_of(self, text, kind):
        lines = [json.loads(line) for line in text.splitlines() if line.startswith("{")]
        with open(os.path.join(SOURCE, "schemas", "progress.schema.json")) as f:
            schema = json.load(f)
        for line in lines:
            errors = [e.message for e in jsonschema.Draft202012Validator(schema).iter_errors(line)]
            self.assertEqual(errors, [], line)
        return [e for e in lines if e.get("event") == kind]

    def wait_checkpoint(self, d, cid):
        """The first job whose running attempt has reported a checkpoint: (job, its Slurm job id)."""
        def checkpointed():
            for job in d.jobs(cid):
                a = self.attempts(d, job["id"])
                if a and a[-1]["state"] == "RUNNING" and a[-1]["last_checkpoint"]:
                    return job, a[-1]["handle"]
            return None
        return d.wait_until(checkpointed, timeout=120, what="a run's first checkpoint")

    def test_the_smoke_campaign_completes_as_slurm_jobs(self):
        d = self.daemon()
        cid = d.submit(smoke())["campaign"]["id"]
        c = d.wait_campaign(cid, timeout=180)
        self.assertEqual(c["counts"]["COMPLETE"], 3, d.jobs(cid))
        handles = set()
        for job in d.jobs(cid):
            full = d.get(f"/api/v1/jobs/{job['id']}").json()
            self.assertEqual(len(full["attempts"]), 1, full["attempts"])
            a = full["attempts"][0]
            self.assertEqual((a["executor"], a["state"], a["executor_state"]), ("slurm", "SUCCEEDED", "COMPLETED"))
            handles.add(a["handle"])
            self.assertEqual(self.slurm_field(a["handle"], "JobState"), "COMPLETED")
            # pdsfem-<key>-<data folder digest>-a<attempt id>: unique across stores, found again after a crash
            self.assertRegex(self.slurm_field(a["handle"], "JobName"),
                             rf"^pdsfem-{full['key'][:8]}-[0-9a-f]{{6}}-a{self.attempt_id(a)}$")
            self.assertTrue(full["result"]["state_hash"])
        self.assertEqual(len(handles), 3)

    def attempt_id(self, attempt):
        """The store's id of an attempt, which names its Slurm job (pdsfem-<key>-a<id>)."""
        db = sqlite3.connect(os.path.join(self.data, "pdsfem.sqlite"))
        row = db.execute("SELECT id FROM attempts WHERE executor='slurm' AND handle=?", (attempt["handle"],)).fetchone()
        db.close()
        return row[0]

    def test_kill9_of_the_daemon_then_a_restart_adopts_the_jobs_and_each_completes_once(self):
        d = self.daemon()
        cid = d.submit(long_campaign("adopt", [100, 300, 500]))["campaign"]["id"]
        d.wait_until(lambda: sum(a["state"] == "RUNNING" for j in d.jobs(cid) for a in self.attempts(d, j["id"])) >= 1,
                     timeout=120, what="a running Slurm job")
        before = {j["id"]: [a["handle"] for a in self.attempts(d, j["id"])] for j in d.jobs(cid)}
        d.kill9()
        # The Slurm jobs are not the daemon's children: they go on while it is down.
        running = self.slurm("squeue", "--noheader", "--states=RUNNING,PENDING", "--format=%i").split()
        self.assertTrue(running, "no Slurm job outlived the daemon")
        d2 = self.daemon()
        c = d2.wait_campaign(cid, timeout=240)
        self.assertEqual(c["counts"]["COMPLETE"], 3, d2.jobs(cid))
        for job in d2.jobs(cid):
            attempts = self.attempts(d2, job["id"])
            self.assertEqual([a["state"] for a in attempts], ["SUCCEEDED"], attempts)
            if before.get(job["id"]):
                self.assertEqual([a["handle"] for a in attempts], before[job["id"]], "a job was submitted twice")
        keys = [d2.get(f"/api/v1/jobs/{j['id']}").json()["key"][:8] for j in d2.jobs(cid)]
        names = self.slurm("squeue", "--noheader", "--states=all", "--format=%j").split()
        ours = [n for n in names if n.split("-")[1:2] and n.split("-")[1] in keys]
        self.assertEqual(len(ours), len(set(ours)), ours)
        self.assertEqual(len(ours), 3, ours)
        with open(self.data + ".log") as log:
            self.assertIn("adopted", log.read())

    def test_scancel_from_outside_is_recorded_as_a_cancel_and_not_retried(self):
        d = self.daemon()
        cid = d.submit(long_campaign("outside", [300]))["campaign"]["id"]
        job, handle = self.wait_checkpoint(d, cid)
        self.slurm("scancel", handle)
        d.wait_until(lambda: d.get(f"/api/v1/jobs/{job['id']}").json()["state"] == "CANCELED", timeout=60,
                     what="the job to be CANCELED")
        time.sleep(2)  # room for a wrong retry to show
        full = d.get(f"/api/v1/jobs/{job['id']}").json()
        self.assertEqual([a["state"] for a in full["attempts"]], ["CANCELED"], full["attempts"])
        self.assertIn("canceled outside the daemon", full["attempts"][0]["reason"])
        self.assertEqual(full["attempts"][0]["executor_state"], "CANCELLED")
        self.assertIsNone(full["result"])

    def test_a_job_requeued_mid_run_resumes_and_ends_with_the_uninterrupted_state_hash(self):
        d = self.daemon()
        cid = d.submit(long_campaign("requeue", [300]))["campaign"]["id"]
        job, handle = self.wait_checkpoint(d, cid)
        self.slurm("scontrol", "requeue", handle)
        full = self.requeued_run_resumed_once(d, cid, job, handle, 180)
        self.assertEqual(full["result"]["state_hash"], self.direct_state_hash(full["scene"]))

    def requeued_run_resumed_once(self, d, cid, job, handle, timeout):
        """The job of a run requeued mid-run, once it has completed: in its one attempt and Slurm job,
        having resumed once from a checkpoint past step 0."""
        c = self.wait_through_requeues(d, cid, job["id"], timeout, "the requeued run to end")
        self.assertEqual(c["counts"]["COMPLETE"], 1, self.what_was_seen(d, job["id"]))
        full = d.get(f"/api/v1/jobs/{job['id']}").json()
        self.assertEqual([(a["state"], a["handle"]) for a in full["attempts"]], [("SUCCEEDED", handle)],
                         full["attempts"])
        self.assertGreaterEqual(int(self.slurm_field(handle, "Restarts")), 1)
        resumed = self.progress_events(d, job["id"], "resumed")
        self.assertEqual(len(resumed), 1, resumed)
        self.assertGreater(resumed[0]["step"], 0)
        return full

    @unittest.skipUnless(os.access(MPI_ENGINE, os.X_OK), "no pdsfem-mpi beside pdsfem (built without -DPDSFEM_MPI)")
    def test_a_run_over_two_ranks_is_one_srun_step_that_resumes_from_a_requeue_to_the_threaded_state_hash(self):
        # --ranks-per-job 2: one Slurm job of two tasks, each rank a task of one thread, started by
        # the batch script's srun. The requeue's SIGTERM reaches both ranks (from slurmd and through
        # srun), they checkpoint together, and the requeued job resumes over two ranks again.
        d = self.daemon(extra=["--ranks-per-job", "2", "--mpi-engine", MPI_ENGINE])
        cid = d.submit(long_campaign("ranks", [300]))["campaign"]["id"]
        job, handle = self.wait_checkpoint(d, cid)
        self.assertEqual(self.slurm_field(handle, "NumTasks"), "2")
        self.slurm("scontrol", "requeue", handle)
        full = self.requeued_run_resumed_once(d, cid, job, handle, 240)
        result = json.loads(d.get(f"/api/v1/jobs/{job['id']}/artifacts/result.json").text)
        self.assertEqual(result["decomposition"]["ranks"], 2)
        self.assertEqual(result["state_hash"], self.direct_state_hash(full["scene"]))

    def test_a_run_at_its_time_limit_checkpoints_requeues_itself_and_ends_with_the_same_state_hash(self):
        # Slurm sends the limit's signal at a check of its own, every half minute or so, and up to a
        # minute earlier than asked (sbatch(1), --signal). Told 90 s before a three-minute limit, a
        # run is stopped 30-120 s after it starts; with two minutes and 95 s the case timed out in CI,
        # and here eight resumes in a row were stopped within 9 s, before their 8 s set-up was over. The run (about 150 s on
        # one idle thread) outlasts the longest window, and each resume's set-up fits the shortest.
        d = self.daemon(extra=["--time-limit", "3", "--signal-lead", "90"])
        # Undamped (time.damping 0), as the run's length was measured: under engine 0.8.0's default
        # damping this block breaks 16 boundaries instead of 20,573 and ends in about half the time,
        # inside the shortest window.
        campaign = long_campaign("limit", [300], spacing=0.8e-6, end_time=6.0e-7)
        campaign["base"]["time"]["damping"] = 0
        cid = d.submit(campaign)["campaign"]["id"]

        def submitted():
            job = d.jobs(cid)[0]
            attempts = self.attempts(d, job["id"])
            return (job, attempts[-1]["handle"]) if attempts and attempts[-1]["handle"] else None
        # Not waiting for a checkpoint here: on a loaded machine the signal may come during the
        # set-up, and the run then stops at step 0 with its checkpoint, which is also this path.
        job, handle = d.wait_until(submitted, timeout=60, what="the Slurm job")
        direct = self.start_direct_run(d.get(f"/api/v1/jobs/{job['id']}").json()["scene"])

        c = self.wait_through_requeues(d, cid, job["id"], 900, "the run to end through its requeues at the time limit")
        self.assertEqual(c["counts"]["COMPLETE"], 1, self.what_was_seen(d, job["id"]))
        self.assertGreaterEqual(int(self.slurm_field(handle, "Restarts")), 1)
        full = d.get(f"/api/v1/jobs/{job['id']}").json()
        self.assertEqual([(a["state"], a["handle"]) for a in full["attempts"]], [("SUCCEEDED", handle)],
                         full["attempts"])
        self.assertTrue(self.progress_events(d, job["id"], "requeue"), "the script did not requeue at the limit")
        self.assertTrue(self.progress_events(d, job["id"], "resumed"), "the requeued run did not resume")
        self.assertEqual(full["result"]["state_hash"], self.direct_run_hash(*direct))

    def test_a_run_that_never_gets_past_its_set_up_before_the_limit_fails_saying_so(self):
        # The fake engine's "stall" run checkpoints step 1 and then waits for the signal, as a run
        # whose set-up outlasts the time before the limit's signal does. Requeued for ever, it would
        # hold its allocation and never end: after two resumes that got no further than step 1, the
        # third is not requeued, and the job ends without a retry (a retry would stall the same way).
        # A 2-minute limit and a 50 s lead: Slurm signals up to a minute early, so never sooner than
        # 10 s after a start (with a 1-minute limit it once came before the script's first line).
        d = self.daemon(extra=["--time-limit", "2", "--signal-lead", "50"], engine=FAKE)
        cid = d.submit({"name": "stall",
                        "base": {"name": "stall", "plate": {"size": [4e-5, 3e-5, 2e-5]},
                                 "mesh": {"fine_spacing": 2e-6, "coarse_spacing": 2e-6}},
                        "groups": [{"grid": {"impactor.velocity": [100]}}]})["campaign"]["id"]
        job = d.jobs(cid)[0]
        c = self.wait_through_requeues(d, cid, job["id"], 600, "the stalled job to end")
        self.assertEqual(c["counts"]["EXECUTOR_ERROR"], 1, self.what_was_seen(d, job["id"]))
        full = d.get(f"/api/v1/jobs/{job['id']}").json()
        self.assertEqual([a["state"] for a in full["attempts"]], ["FAILED"], full["attempts"])
        reason = full["attempts"][0]["reason"]
        self.assertIn("exit code 4", reason)
        self.assertIn("three resumes in a row", reason)
        self.assertIn("past step 1", reason)
        self.assertIn("not requeued", reason)
        requeues = self.progress_events(d, job["id"], "requeue")
        self.assertEqual([e.get("step") for e in requeues], [1, 1, 1], requeues)
        self.assertEqual(int(self.slurm_field(full["attempts"][0]["handle"], "Restarts")), 3)


if __name__ == "__main__":
    outcome = unittest.main(argv=sys.argv[:1] + sys.argv[4:], verbosity=2, exit=False).result
    if skipped_because and outcome.wasSuccessful():
        print("skipped:", skipped_because[0], file=sys.stderr)
        sys.exit(SKIP)  # ctest: SKIP_RETURN_CODE
    sys.exit(0 if outcome.wasSuccessful() else 1)
