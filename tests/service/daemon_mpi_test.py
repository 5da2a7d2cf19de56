#!/usr/bin/python3
"""`pdsfem serve --ranks-per-job 2`: the daemon runs each job as `mpirun -np 2 pdsfem-mpi run`.
A campaign completes with the bits of the threaded engine, a cancel stops both ranks at a
checkpoint, a daemon killed with -9 leaves no rank behind and the next one resumes the run to the
same bits, and flags that cannot work are refused at start with the flag named (runs over ranks
under Slurm: tests/slurm).

usage: daemon_mpi_test.py PDSFEM PDSFEM_MPI SOURCE_DIR
"""
import json
import os
import shutil
import subprocess
import sys
import tempfile
import time
import unittest

from daemon_harness import Daemon

PDSFEM, PDSFEM_MPI, SOURCE = (os.path.abspath(a) for a in sys.argv[1:4])


def ranks_of(folder):
    """The pids of live pdsfem-mpi ranks working in FOLDER (from /proc)."""
    pids = []
    for pid in filter(str.isdigit, os.listdir("/proc")):
        try:
            with open(f"/proc/{pid}/cmdline", "rb") as f:
                argv = f.read().split(b"\0")
        except OSError:
            continue
        if argv and argv[0].endswith(b"pdsfem-mpi") and any(folder.encode() in a for a in argv):
            pids.append(int(pid))
    return pids


class DaemonOverRanks(unittest.TestCase):
    def setUp(self):
        self.tmp = tempfile.mkdtemp(prefix="pdsfem-daemon-mpi-")
        self.data = os.path.join(self.tmp, "data")
        self.daemons = []

    def tearDown(self):
        for d in self.daemons:
            d.stop()
            d.close()
        shutil.rmtree(self.tmp, ignore_errors=True)

    def daemon(self, *extra):
        # A cancel's grace of 30 s: two ranks finishing a step, checkpointing and exiting can take more
        # than the harness's 3 s on a loaded machine; a run that never checkpoints still shows (no 3).
        d = Daemon(PDSFEM, self.data, jobs=1, cancel_grace=30,
                   extra=["--ranks-per-job", "2", "--threads-per-job", "1", "--mpi-engine", PDSFEM_MPI, *extra])
        self.daemons.append(d)
        return d.start()

    def wait_for_checkpointed_run(self, d, cid):
        """The campaign's one job, once its running attempt has written a checkpoint."""
        def running_with_checkpoint():
            jobs = d.jobs(cid)
            job = d.get(f"/api/v1/jobs/{jobs[0]['id']}").json() if jobs else None
            a = job["attempts"][-1] if job and job["attempts"] else None
            return job if a and a["state"] == "RUNNING" and a["last_checkpoint"] else None

        return d.wait_until(running_with_checkpoint, timeout=120, what="a checkpointed run over 2 ranks")

    def folder_of(self, job):
        return os.path.join(self.data, "jobs", job["key"], f"attempt-{job['attempts'][-1]['number']}")

    def test_a_campaign_over_two_ranks_ends_on_the_threaded_bits(self):
        d = self.daemon()
        with open(os.path.join(SOURCE, "tests", "service", "e2e_tiny.json")) as f:
            campaign = json.load(f)
        # 100 and 500 m/s, fracture on: the 500 m/s run breaks (13 boundaries; under the default
        # damping of a cracking run, time.damping "auto", e2e_tiny's 300 m/s breaks none).
        campaign["groups"][0]["grid"]["impactor.velocity"] = [100, 500]
        out = d.submit(campaign)
        c = d.wait_campaign(out["campaign"]["id"], timeout=200)
        self.assertEqual(c["counts"]["COMPLETE"], 2, d.jobs(out["campaign"]["id"]))
        broke = []
        for row in d.jobs(out["campaign"]["id"]):
            job = d.get(f"/api/v1/jobs/{row['id']}").json()
            result = json.loads(d.get(f"/api/v1/jobs/{row['id']}/artifacts/result.json").text)
            self.assertEqual(result["decomposition"]["ranks"], 2)
            # The same scene, run by the threaded engine outside the daemon.
            direct = os.path.join(self.tmp, f"direct-{row['id']}")
            p = subprocess.run([PDSFEM, "run", os.path.join(self.folder_of(job), "scene.json"), "--out", direct,
                                "--threads", "2"], capture_output=True, text=True, timeout=300)
            self.assertEqual(p.returncode, 0, p.stderr)
            with open(os.path.join(direct, "result.json")) as f:
                expected = json.load(f)
            self.assertEqual(result["state_hash"], expected["state_hash"], job["key"])
            self.assertEqual(result["broken_facets"], expected["broken_facets"])
            broke.append(result["broken_facets"])
        self.assertGreater(max(broke), 0, "no run over two ranks broke a boundary")

    def test_a_cancel_stops_both_ranks_at_a_checkpoint(self):
        d = self.daemon()
        out = d.submit(self.long_campaign(1e-6))
        cid = out["campaign"]["id"]

        job = self.wait_for_checkpointed_run(d, cid)
        folder = self.folder_of(job)
        self.assertEqual(len(ranks_of(folder)), 2, "two pdsfem-mpi ranks")
        self.assertEqual(d.post(f"/api/v1/jobs/{job['id']}/cancel").json()["state"], "CANCELING")
        done = d.wait_until(lambda: (lambda j: j if j["state"] == "CANCELED" else None)(
            d.get(f"/api/v1/jobs/{job['id']}").json()), timeout=60, what="CANCELED",
            describe=lambda: f"job {d.get(f'/api/v1/jobs/{job[chr(105) + chr(100)]}').json()}, ranks {ranks_of(folder)}, "
                             f"stderr {open(os.path.join(folder, 'stderr.log')).read()[-2000:]}")
        attempt = done["attempts"][-1]
        self.assertEqual(attempt["state"], "CANCELED")
        # The ranks checkpointed and exited 3 (mpirun keeps their status), within the grace time.
        self.assertEqual(attempt["exit_status"], 3, attempt)
        with open(os.path.join(folder, "stderr.log")) as f:
            self.assertIn("stopped on request", f.read())
        d.wait_until(lambda: not ranks_of(folder), timeout=10, what="the ranks to exit")
        checkpoints = [f for f in os.listdir(folder) if f.startswith("ckpt-") and f.endswith(".h5")]
        self.assertTrue(checkpoints, os.listdir(folder))

    def long_campaign(self, end_time):
        with open(os.path.join(SOURCE, "tests", "service", "e2e_tiny.json")) as f:
            base = json.load(f)["base"]
        # Fracture-free on 22,307 nodes, a checkpoint every 2 s of wall time.
        base.update(name="long", plate={"size": [4e-5, 3e-5, 3e-5]}, fracture={"enabled": False})
        base["impactor"]["edge_distance"] = 1.5e-5
        base["mesh"] = {"fine_spacing": 1.2e-6, "coarse_spacing": 1.2e-6}
        base["time"] = {"end_time": end_time, "quiet_time": 1e-2}
        base["output"] = {"pictures": False, "checkpoint_interval": 2}
        return {"name": "long", "base": base, "groups": [{"grid": {"impactor.velocity": [100]}}]}

    def test_a_killed_daemon_leaves_no_rank_behind_and_the_next_one_resumes(self):
        d = self.daemon()
        cid = d.submit(self.long_campaign(3e-7))["campaign"]["id"]
        job = self.wait_for_checkpointed_run(d, cid)
        folder = self.folder_of(job)
        self.assertEqual(len(ranks_of(folder)), 2)
        d.kill9()
        # mpirun dies with the daemon (PR_SET_PDEATHSIG), and each rank with its mpirun.
        d.wait_until(lambda: not ranks_of(folder), timeout=15, what="the ranks to die with the daemon",
                     describe=lambda: f"ranks {ranks_of(folder)}")
        self.daemons.remove(d)
        d.close()
        d = self.daemon()
        c = d.wait_campaign(cid, timeout=200)
        self.assertEqual(c["counts"]["COMPLETE"], 1, d.jobs(cid))
        full = d.get(f"/api/v1/jobs/{job['id']}").json()
        self.assertEqual(full["attempts"][-1]["mode"], "resume", full["attempts"])
        result = json.loads(d.get(f"/api/v1/jobs/{job['id']}/artifacts/result.json").text)
        direct = os.path.join(self.tmp, "direct-long")
        p = subprocess.run([PDSFEM, "run", os.path.join(folder, "scene.json"), "--out", direct, "--threads", "2"],
                           capture_output=True, text=True, timeout=300)
        self.assertEqual(p.returncode, 0, p.stderr)
        with open(os.path.join(direct, "result.json")) as f:
            self.assertEqual(result["state_hash"], json.load(f)["state_hash"])

    def test_flags_that_cannot_work_are_refused_at_start(self):
        missing = os.path.join(self.tmp, "no-such-pdsfem-mpi")
        cases = [
            (["--mpi-engine", missing], "--ranks-per-job"),
            # Under Slurm too (srun starts the ranks there, from the same pdsfem-mpi).
            (["--mpi-engine", missing, "--executor", "slurm"], "--ranks-per-job"),
            (["--mpi-engine", PDSFEM_MPI, "--srun-mpi", "pmix"], "--srun-mpi need --executor slurm"),
            (["--mpi-engine", PDSFEM_MPI, "--executor", "slurm", "--srun-mpi", "pmix;rm"], "--srun-mpi"),
        ]
        for extra, named in cases:
            with self.subTest(extra=extra):
                p = subprocess.run([PDSFEM, "serve", "--data", self.data, "--port", "1", "--ranks-per-job", "2",
                                    *extra], capture_output=True, text=True, timeout=30)
                self.assertEqual(p.returncode, 2, p.stderr)
                self.assertIn(named, p.stderr)


if __name__ == "__main__":
    unittest.main(argv=sys.argv[:1], verbosity=2)
