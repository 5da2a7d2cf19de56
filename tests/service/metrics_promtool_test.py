"""The daemon's /metrics is accepted by a real Prometheus: `promtool check metrics` (Debian's
prometheus package) parses it and finds no problem, with jobs in several states, a finished run
whose pictures wait, and HTTP responses of several codes counted.

promtool is installed where missing (as root, with apt-get, as the README's commands do); where it
cannot be, the test exits 77 with the reason and ctest reports a skip.

usage: metrics_promtool_test.py PDSFEM FAKE_ENGINE
"""
import os
import shutil
import subprocess
import sys
import tempfile
import unittest

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from daemon_harness import Daemon  # noqa: E402

BINARY = os.path.abspath(sys.argv[1]) if len(sys.argv) > 1 else "build/bin/pdsfem"
FAKE = os.path.abspath(sys.argv[2]) if len(sys.argv) > 2 else "build/bin/fake_engine"
SKIP = 77


def promtool():
    """The promtool executable, installed where missing; None and a reason where it cannot be."""
    found = shutil.which("promtool")
    if found:
        return found, ""
    if os.getuid() != 0 or not shutil.which("apt-get"):
        return None, "promtool is not installed and cannot be (not root or no apt-get)"
    r = subprocess.run(["apt-get", "install", "-y", "--no-install-recommends", "prometheus"],
                       env=dict(os.environ, DEBIAN_FRONTEND="noninteractive"), capture_output=True, text=True,
                       timeout=900)
    if r.returncode != 0 or not shutil.which("promtool"):
        return None, "apt-get install prometheus failed: " + r.stderr.strip()[-300:]
    return shutil.which("promtool"), ""


class Metrics(unittest.TestCase):
    def test_promtool_accepts_the_metrics(self):
        tool = TOOL
        data = tempfile.mkdtemp(prefix="pdsfem-metrics-")
        d = Daemon(BINARY, os.path.join(data, "d"), engine=FAKE, jobs=1).start()
        try:
            campaign = {"name": "metrics", "base": {"name": "quick", "plate": {"size": [4e-5, 3e-5, 2e-5]},
                                                     "mesh": {"fine_spacing": 2e-6, "coarse_spacing": 2e-6}},
                        "groups": [{"grid": {"impactor.velocity": [100, 200]}}]}
            cid = d.submit(campaign)["campaign"]["id"]
            d.wait_campaign(cid, timeout=60)
            slow = dict(campaign, name="metrics-slow", base=dict(campaign["base"], name="slow"))
            d.submit(slow)  # runs while the metrics are read: RUNNING and QUEUED jobs
            self.assertEqual(d.get("/api/v1/jobs/999999").status_code, 404)  # a 4xx counted
            text = d.get("/metrics").text
            for name in ("pdsfem_jobs", "pdsfem_pictures_pending"):
                self.assertIn(name, text)
            r = subprocess.run([tool, "check", "metrics"], input=text, capture_output=True, text=True, timeout=60)
            self.assertEqual(r.returncode, 0, f"promtool: {r.stdout}{r.stderr}\n{text}")
            self.assertEqual((r.stdout + r.stderr).strip(), "", "promtool found problems")
            # promtool can fail: a metric of a wrong type line makes it refuse.
            bad = subprocess.run([tool, "check", "metrics"], input="# TYPE x counter\nx{a=\"1\" 2\n",
                                 capture_output=True, text=True, timeout=60)
            self.assertNotEqual(bad.returncode, 0)
        finally:
            d.stop()
            d.close()
            shutil.rmtree(data, ignore_errors=True)


if __name__ == "__main__":
    TOOL, why = promtool()
    if not TOOL:
        print(f"skipped: {why}", file=sys.stderr)
        sys.exit(SKIP)  # ctest: SKIP_RETURN_CODE
    unittest.main(argv=sys.argv[:1], verbosity=2)
