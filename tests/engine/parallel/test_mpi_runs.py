"""pdsfem-mpi against the threaded engine: the same scene over 1 to 4 ranks (oversubscribed on this
machine) ends on the threaded run's state hash, force history and energy history; a run resumed
from a 2-rank checkpoint on 3 ranks ends there too; a cut runs through the sphere's contact zone,
under momentum exchange and under the penalty contact; a damped fracture-free run (time.damping 0.1) ends there too, also resumed from a 2-rank checkpoint on 3 ranks; and three cracking runs (one undamped, two under the default damping), whose cuts run through the crack, end on the threaded run's bits too, one
of them also resumed from a 2-rank checkpoint on 3 ranks; and a cache of the dt bound's split
written by a 2-rank run serves a 3-rank run, with the same bits.

usage: test_mpi_runs.py PDSFEM PDSFEM_MPI SOURCE
"""

import json
import os
import shutil
import subprocess
import sys
import tempfile
import unittest

PDSFEM, PDSFEM_MPI, SOURCE = (os.path.abspath(a) for a in sys.argv[1:4])
sys.path.insert(0, os.path.join(SOURCE, "tests", "service"))
import result_schemas_test  # noqa: E402

result_schemas_test.SOURCE = SOURCE  # it reads its own argv otherwise

# Open MPI refuses root without these, and a container runs tests as root.
ENV = dict(os.environ, OMPI_ALLOW_RUN_AS_ROOT="1", OMPI_ALLOW_RUN_AS_ROOT_CONFIRM="1", OMPI_MCA_rmaps_base_oversubscribe="1")

# A fracture-free impact (25 um sphere, 100 m/s) on a 40 x 30 x 30 um plate of uniform 1.2 um
# spacing: 22,307 nodes, so that each of 4 ranks owns thousands and the threaded reference runs its
# sweep, stepper and sums in parallel (tests/engine/parallel_paths.h). 10 ns: the contact has begun
# and its waves have crossed several cuts.
SCENE = {
    "name": "mpi-elastic",
    "plate": {"size": [4e-5, 3e-5, 3e-5]},
    "impactor": {"edge_distance": 1.5e-5},
    "mesh": {"fine_spacing": 1.2e-6, "coarse_spacing": 1.2e-6},
    "fracture": {"enabled": False},
    "time": {"end_time": 1e-8},
    "output": {"pictures": False, "keep_checkpoints": 100},
}


def mpirun(ranks, *args, threads=1):
    return subprocess.run(["mpirun", "-np", str(ranks), "--bind-to", "none", PDSFEM_MPI, "run", *args, "--threads",
                           str(threads)], capture_output=True, text=True, timeout=600, env=ENV)


class MpiRuns(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.tmp = tempfile.mkdtemp(prefix="pdsfem-mpi-")
        cls.scene = os.path.join(cls.tmp, "scene.json")
        with open(cls.scene, "w") as f:
            json.dump(SCENE, f)
        cls.reference = os.path.join(cls.tmp, "threaded")
        p = subprocess.run([PDSFEM, "run", cls.scene, "--out", cls.reference, "--threads", "2"],
                           capture_output=True, text=True, timeout=600)
        assert p.returncode == 0, p.stderr
        cls.expected = cls.read(cls.reference)
        cls.result_v = result_schemas_test.validator("result.schema.json")

    @classmethod
    def tearDownClass(cls):
        shutil.rmtree(cls.tmp, ignore_errors=True)

    @staticmethod
    def read(folder):
        with open(os.path.join(folder, "result.json")) as f:
            result = json.load(f)
        histories = {}
        for name in ("force.csv", "energy.csv"):
            with open(os.path.join(folder, name)) as f:
                histories[name] = f.read()
        return result, histories

    def assert_same_run(self, folder, what, expected=None):
        result, histories = self.read(folder)
        expected, expected_histories = expected or self.expected
        self.assertEqual(result["state_hash"], expected["state_hash"], what)
        self.assertEqual(result["steps"], expected["steps"], what)
        self.assertEqual(result["energy"], expected["energy"], what)
        for name, text in histories.items():
            self.assertEqual(text, expected_histories[name], f"{what}: {name}")
        errors = [e.message for e in self.result_v.iter_errors(result)]
        self.assertEqual(errors, [], what)
        return result

    def test_one_to_four_ranks_end_on_the_threaded_runs_bits(self):
        for ranks in (1, 2, 3, 4):
            with self.subTest(ranks=ranks):
                out = os.path.join(self.tmp, f"ranks-{ranks}")
                p = mpirun(ranks, self.scene, "--out", out)
                self.assertEqual(p.returncode, 0, p.stderr)
                result = self.assert_same_run(out, f"{ranks} ranks")
                if ranks == 1:
                    self.assertNotIn("decomposition", result)  # one rank runs the scene whole
                    continue
                d = result["decomposition"]
                self.assertEqual(d["ranks"], ranks)
                self.assertEqual(sum(d["owned_nodes"]), result["nodes"])
                # Every rank has a cut, so ghosts, and its sweep repeats the tets on it.
                self.assertTrue(all(g > 0 for g in d["ghost_nodes"]), d["ghost_nodes"])
                self.assertGreater(sum(d["swept_tets"]), result["tets"])
                self.assertTrue(all(h > 0 for h in d["halo_doubles_sent"]), d["halo_doubles_sent"])
                if ranks == 2:
                    # Threads inside the ranks: the sweep's blocks and the stepper in parallel.
                    out2 = os.path.join(self.tmp, "ranks-2-threads-2")
                    p = mpirun(2, self.scene, "--out", out2, threads=2)
                    self.assertEqual(p.returncode, 0, p.stderr)
                    self.assert_same_run(out2, "2 ranks x 2 threads")
                if ranks == 4:
                    # The sphere's candidates lie on both sides of a cut: two ranks or more own
                    # some of them and send them to the rest each step.
                    owners = [r for r, s in enumerate(d["share_doubles_sent"]) if s > 0]
                    self.assertGreaterEqual(len(owners), 2, d["share_doubles_sent"])

    def test_ranks_store_the_dt_bounds_split_once_and_the_next_run_reads_it(self):
        # --cache over ranks: every rank balances the split when the entry is missing and rank 0
        # alone stores it; a later run on another rank count reads it on every rank, proves it a
        # bound of its model, and ends on the threaded run's bits (the split is the balancing's).
        cache = os.path.join(self.tmp, "mpi-cache")
        runs = (("stored", 2, "mass_split_stored"), ("read", 3, "mass_split_cached"))
        for name, ranks, event in runs:
            with self.subTest(run=name):
                out = os.path.join(self.tmp, "cache-" + name)
                p = mpirun(ranks, self.scene, "--out", out, "--cache", cache, "--progress", "json")
                self.assertEqual(p.returncode, 0, p.stderr)
                events = [json.loads(line).get("event") for line in p.stdout.splitlines() if line.startswith("{")]
                self.assertEqual(events.count(event), 1, events)  # rank 0 speaks for the run, once
                self.assertNotIn("mass_split_not_stored", events)
                self.assertNotIn("mass_split_rejected", events)
                self.assertEqual(len(os.listdir(cache)), 1, os.listdir(cache))  # one entry, no temporary left
                self.assert_same_run(out, f"{ranks} ranks, cache {name}")

    def threaded_reference(self, scene, name):
        """Writes `scene` as NAME.json, runs it threaded on 2 threads; returns its path and read run."""
        path = os.path.join(self.tmp, name + ".json")
        with open(path, "w") as f:
            json.dump(scene, f)
        reference = os.path.join(self.tmp, name + "-threaded")
        p = subprocess.run([PDSFEM, "run", path, "--out", reference, "--threads", "2"],
                           capture_output=True, text=True, timeout=600)
        self.assertEqual(p.returncode, 0, p.stderr)
        return path, self.read(reference)

    def test_the_penalty_contact_over_ranks_ends_on_the_threaded_runs_bits(self):
        # The penalty pushes every candidate inside the sphere, on both sides of the cuts.
        scene = dict(SCENE, name="mpi-penalty", impactor={"edge_distance": 1.5e-5, "contact_law": "penalty"})
        path, expected = self.threaded_reference(scene, "penalty")
        self.assertEqual(expected[0]["contact_law"], "penalty")
        self.assertNotEqual(expected[0]["state_hash"], self.expected[0]["state_hash"])  # not the exchange's run
        out = os.path.join(self.tmp, "penalty-4")
        p = mpirun(4, path, "--out", out)
        self.assertEqual(p.returncode, 0, p.stderr)
        d = self.assert_same_run(out, "penalty, 4 ranks", expected)["decomposition"]
        owners = [r for r, s in enumerate(d["share_doubles_sent"]) if s > 0]
        self.assertGreaterEqual(len(owners), 2, d["share_doubles_sent"])

    def test_a_damped_run_over_ranks_ends_on_the_threaded_runs_bits(self):
        # time.damping takes K v from the change of each rank's swept K u and books each
        # dof's work on its owner; 3 ranks must end on the threaded run's bits, damping loss included.
        scene = dict(SCENE, name="mpi-damped", time={"end_time": 1e-8, "damping": 0.1})
        path, expected = self.threaded_reference(scene, "damped")
        self.assertGreater(expected[0]["energy"]["damping_loss"], 0)
        out = os.path.join(self.tmp, "damped-3")
        p = mpirun(3, path, "--out", out)
        self.assertEqual(p.returncode, 0, p.stderr)
        self.assert_same_run(out, "damped, 3 ranks", expected)
        # The damping force of the last sweep and each dof's booked work travel in the checkpoint
        # (gathered from the ranks that own them): a 2-rank checkpoint resumed on 3 ranks ends there too.
        resumed = os.path.join(self.tmp, "damped-resumed")
        first = self.resume_two_rank_run_on_three(path, resumed)
        self.assert_same_run(resumed, "damped, resumed from " + first + " on 3 ranks", expected)

    def resume_two_rank_run_on_three(self, scene, out):
        """Runs `scene` on 2 ranks with checkpoints, keeps only the first checkpoint (so the resumed
        run has most of the run left to do, on another rank count), resumes it on 3 ranks; returns
        the first checkpoint's name."""
        p = mpirun(2, scene, "--out", out, "--checkpoint-every-steps", "40")
        self.assertEqual(p.returncode, 0, p.stderr)
        checkpoints = sorted((f for f in os.listdir(out) if f.startswith("ckpt-") and f.endswith(".h5")),
                             key=lambda f: int(f[5:-3]))
        self.assertGreaterEqual(len(checkpoints), 2, checkpoints)
        for f in checkpoints[1:] + ["result.json", "force.csv", "energy.csv"]:
            os.remove(os.path.join(out, f))
        p = mpirun(3, "--resume", out)
        self.assertEqual(p.returncode, 0, p.stderr)
        return checkpoints[0]

    def test_a_two_rank_checkpoint_resumes_on_three_ranks(self):
        out = os.path.join(self.tmp, "resumed")
        first = self.resume_two_rank_run_on_three(self.scene, out)
        result = self.assert_same_run(out, "resumed from " + first + " on 3 ranks")
        self.assertEqual(result["decomposition"]["ranks"], 3)

    def test_cracking_runs_end_on_the_threaded_runs_bits(self):
        # tests/engine/parallel_paths.h's cracking impact (300 m/s, 5 um from the wall, graded from
        # 0.8 um; 15,500 nodes): by the energy condition alone it breaks thousands of boundaries in
        # 5 ns, so the cuts run through the crack. Both treatments of closed faces: "carry" adds
        # closure springs in the sweep, "collide" exchanges momentum across faces after the sphere.
        # And the default criterion (principal release, tensile strength, the nucleation filter and
        # its stress pass) to 10 ns. Each rank evaluates the boundaries it owns; only the passing
        # ones, their tets' nodes and the closed faces' gaps travel, except under "collide", whose
        # collisions read the whole u and v every step. "carry" runs undamped (time.damping 0), the
        # other two under the default damping of a cracking run ("auto", 0.1).
        base = {
            "plate": {"size": [4e-5, 3e-5, 3e-5]},
            "impactor": {"velocity": 300, "edge_distance": 5e-6},
            "mesh": {"fine_spacing": 8e-7, "coarse_spacing": 2e-6, "fine_radius": 1e-5, "grading": 0.3},
            "output": {"pictures": False},
        }
        variants = {
            "carry": {"glass": {"tensile_strength": 0}, "time": {"end_time": 5e-9, "damping": 0},
                      "fracture": {"release": "total", "compression_test": "opening", "closed_faces": "carry"}},
            "collide": {"glass": {"tensile_strength": 0}, "time": {"end_time": 5e-9},
                        "fracture": {"release": "total", "compression_test": "opening", "closed_faces": "collide"}},
            "default": {"time": {"end_time": 1e-8}},
        }
        for closed, extra in variants.items():
            scene = dict(base, name=f"mpi-fracture-{closed}", **extra)
            path = os.path.join(self.tmp, f"fracture-{closed}.json")
            with open(path, "w") as f:
                json.dump(scene, f)
            reference = os.path.join(self.tmp, f"fracture-{closed}-threaded")
            p = subprocess.run([PDSFEM, "run", path, "--out", reference, "--threads", "2"],
                               capture_output=True, text=True, timeout=600)
            self.assertEqual(p.returncode, 0, p.stderr)
            expected = self.read(reference)
            self.assertGreater(expected[0]["broken_facets"], 500 if closed == "default" else 1000, closed)
            for ranks, threads in ((2, 1), (3, 1), (2, 2)):
                with self.subTest(closed=closed, ranks=ranks, threads=threads):
                    out = os.path.join(self.tmp, f"fracture-{closed}-{ranks}-{threads}")
                    p = mpirun(ranks, path, "--out", out, threads=threads)
                    self.assertEqual(p.returncode, 0, p.stderr)
                    result = self.assert_same_run(out, f"{closed}, {ranks} ranks x {threads} threads", expected)
                    d = result["decomposition"]
                    # The crack runs through a cut: boundaries broke whose particles two ranks own.
                    self.assertGreater(d["cut_breaks"], 0)
                    # Every rank sent its part of the stage: passing boundaries, their nodes, gaps.
                    self.assertTrue(all(x > 0 for x in d["fracture_doubles_sent"]), d["fracture_doubles_sent"])
                    if closed == "collide":
                        self.assertGreaterEqual(d["gathers"], result["steps"])
                    else:
                        self.assertLess(d["gathers"], result["steps"] // 2)  # no whole u a step
                    with open(os.path.join(out, "cracks.xdmf")) as a, open(os.path.join(reference, "cracks.xdmf")) as b:
                        self.assertEqual(a.read(), b.read())
            if closed == "default":
                # The broken set, the front, the faces and their ready steps rebuilt from a 2-rank
                # checkpoint mid-crack, on 3 ranks.
                with self.subTest(closed=closed, resumed=True):
                    resumed = os.path.join(self.tmp, f"fracture-{closed}-resumed")
                    first = self.resume_two_rank_run_on_three(path, resumed)
                    self.assert_same_run(resumed, f"{closed}, resumed from {first} on 3 ranks", expected)

if __name__ == "__main__":
    unittest.main(argv=sys.argv[:1], verbosity=2)
