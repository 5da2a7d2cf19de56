#!/usr/bin/python3
"""`pdsfem describe RUN_DIR` on a real cracking run and on folders it must refuse.

    test_describe_cli.py PDSFEM

1. A cracking impact (300 m/s, 5 um from the wall, graded from 0.8 um, 10 ns, hundreds of breaks)
   run by `pdsfem run`: describe rebuilds the scene's model, reads the broken set from cracks.h5 and
   gives exactly the morphology the run recorded, with this engine's version; result.json is not
   touched.
   Without result.json the recorded version is null; a folder name that is not UTF-8 prints.
2. Refused, with exit status and a reason naming the file, nothing on stdout and no HDF5 error
   stack: a folder without cracks.h5 or without scene.json (2); a cracks.h5 that is not HDF5, whose
   /edge is 2-D, of floats, a group, or claims 2^40 rows it does not store, or that lacks an
   attribute (1); one whose edge ids or count do not match (an id outside the mesh, a
   broken_boundaries other than its ids' count) (1); a scene.json whose mesh is not the run's
   (another mesh seed: the broken area differs; another plate: the box differs) (1); and a
   scene.json that is not a valid scene (2, naming the file and the field).
"""
import json
import os
import shutil
import subprocess
import sys
import tempfile
import unittest

import h5py
import numpy as np

PDSFEM = sys.argv.pop(1)

SCENE = {
    "name": "describe",
    "plate": {"size": [4e-5, 3e-5, 3e-5]},
    "impactor": {"velocity": 300, "edge_distance": 5e-6},
    "mesh": {"fine_spacing": 8e-7, "coarse_spacing": 2e-6, "fine_radius": 1e-5, "grading": 0.3},
    "output": {"pictures": False},
    "time": {"end_time": 1e-8},
}


def read_bytes(path):
    with open(path, "rb") as f:
        return f.read()


def describe(folder):
    return subprocess.run([PDSFEM, "describe", folder], capture_output=True, text=True, timeout=300)


class Describe(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.tmp = tempfile.mkdtemp(prefix="pdsfem-describe-")
        scene = os.path.join(cls.tmp, "scene.json")
        with open(scene, "w") as f:
            json.dump(SCENE, f)
        cls.run_dir = os.path.join(cls.tmp, "run")
        p = subprocess.run([PDSFEM, "run", scene, "--out", cls.run_dir, "--threads", "2", "--progress", "none"],
                           capture_output=True, text=True, timeout=600)
        assert p.returncode == 0, p.stderr
        with open(os.path.join(cls.run_dir, "result.json")) as f:
            cls.result = json.load(f)

    @classmethod
    def tearDownClass(cls):
        shutil.rmtree(cls.tmp, ignore_errors=True)

    def copy_of_run(self, name):
        folder = os.path.join(self.tmp, name)
        shutil.copytree(self.run_dir, folder)
        return folder

    def test_a_run_is_described_as_it_recorded_itself(self):
        self.assertGreater(self.result["morphology"]["broken_boundaries"], 300)
        before = read_bytes(os.path.join(self.run_dir, "result.json"))
        p = describe(self.run_dir)
        self.assertEqual(p.returncode, 0, p.stderr)
        d = json.loads(p.stdout)
        self.assertEqual(d["morphology"], self.result["morphology"])
        self.assertEqual(d["engine_version"], self.result["engine_version"])
        self.assertEqual(d["recorded_engine_version"], self.result["engine_version"])
        self.assertEqual(d["run"], self.run_dir)
        self.assertEqual(read_bytes(os.path.join(self.run_dir, "result.json")), before)

    def assert_refused(self, folder, status, *words):
        p = describe(folder)
        self.assertEqual(p.returncode, status, p.stdout + p.stderr)
        self.assertEqual(p.stdout, "")
        for w in words:
            self.assertIn(w, p.stderr)
        self.assertNotIn("HDF5-DIAG", p.stderr)

    def test_a_folder_without_cracks_is_not_a_finished_run(self):
        folder = self.copy_of_run("no-cracks")
        os.remove(os.path.join(folder, "cracks.h5"))
        self.assert_refused(folder, 2, "cracks.h5", "not a finished run")
        self.assert_refused(os.path.join(self.tmp, "missing"), 2, "cracks.h5")

    def test_a_cracks_file_that_is_not_hdf5_is_corrupt(self):
        folder = self.copy_of_run("garbage")
        with open(os.path.join(folder, "cracks.h5"), "wb") as f:
            f.write(b"not an HDF5 file at all\n" * 100)
        self.assert_refused(folder, 1, "cracks.h5", "as an HDF5 file")

    def edited_scene(self, name, edit):
        folder = self.copy_of_run(name)
        path = os.path.join(folder, "scene.json")
        with open(path) as f:
            scene = json.load(f)
        edit(scene)
        with open(path, "w") as f:
            json.dump(scene, f)
        return folder

    def test_a_scene_whose_mesh_is_not_the_runs_is_refused(self):
        def reseed(s):
            s["mesh"]["seed"] = s["mesh"]["seed"] + 1
        self.assert_refused(self.edited_scene("reseeded", reseed), 1, "cracks.h5", "does not belong")

        def widen(s):
            s["plate"]["size"][0] = 4.4e-5
        self.assert_refused(self.edited_scene("wider", widen), 1, "cracks.h5", "does not belong")

    def test_a_bad_scene_is_refused_naming_its_file_and_field(self):
        def bad(s):
            s["impactor"]["velocity"] = -1
        self.assert_refused(self.edited_scene("bad-scene", bad), 2, "scene.json", "/impactor/velocity")
        folder = self.copy_of_run("no-scene")
        os.remove(os.path.join(folder, "scene.json"))
        self.assert_refused(folder, 2, "scene.json", "not a finished run")

    def edited_cracks(self, name, edit):
        folder = self.copy_of_run(name)
        with h5py.File(os.path.join(folder, "cracks.h5"), "r+") as f:
            edit(f)
        return folder

    def test_a_cracks_file_not_of_this_format_is_corrupt(self):
        def replace_edge(data):
            def edit(f):
                del f["edge"]
                f["edge"] = data
            return edit
        edge = self.edges()
        cases = {
            "two-d": (replace_edge(np.stack([edge, edge], axis=1)), "not 1-D"),
            "floats": (replace_edge(edge.astype(np.float64) + 0.25), "signed integer"),
            "unsigned": (replace_edge(edge.astype(np.uint64)), "signed integer"),
            "no-attribute": (lambda f: f.attrs.__delitem__("broken_area"), "broken_area"),
        }

        def group(f):
            del f["edge"]
            f.create_group("edge")
        cases["group"] = (group, "not a dataset")

        def huge(f):
            del f["edge"]
            f.create_dataset("edge", shape=(2**40,), dtype=np.int64, chunks=(1024,))
        cases["huge"] = (huge, "claims")
        for name, (edit, words) in cases.items():
            with self.subTest(name=name):
                self.assert_refused(self.edited_cracks(name, edit), 1, "cracks.h5", words)

    def edges(self):
        with h5py.File(os.path.join(self.run_dir, "cracks.h5"), "r") as f:
            return np.array(f["edge"])

    def test_edge_ids_that_are_not_the_meshs_are_refused(self):
        edge = self.edges()

        def outside(f):
            data = edge.copy()
            data[data == data[0]] = 10**9  # every triangle of one boundary: the count stays
            del f["edge"]
            f["edge"] = data
        self.assert_refused(self.edited_cracks("outside", outside), 1, "does not belong", "outside the mesh")

        def miscounted(f):
            f.attrs["broken_boundaries"] = np.int64(len(np.unique(edge)) + 1)
        self.assert_refused(self.edited_cracks("miscounted", miscounted), 1, "does not belong", "broken_boundaries")

    def test_without_result_json_the_recorded_version_is_null_and_odd_names_print(self):
        folder = self.copy_of_run("no-result")
        os.remove(os.path.join(folder, "result.json"))
        p = describe(folder)
        self.assertEqual(p.returncode, 0, p.stderr)
        d = json.loads(p.stdout)
        self.assertIsNone(d["recorded_engine_version"])
        self.assertEqual(d["morphology"], self.result["morphology"])
        odd = os.fsencode(self.tmp) + b"/odd-\xff-name"
        shutil.copytree(os.fsencode(self.run_dir), odd)
        p = subprocess.run([os.fsencode(PDSFEM), b"describe", odd], capture_output=True, timeout=300)
        self.assertEqual(p.returncode, 0, p.stderr)
        d = json.loads(p.stdout.decode("utf-8"))
        self.assertIn("\ufffd", d["run"])
        self.assertEqual(d["morphology"], self.result["morphology"])


if __name__ == "__main__":
    unittest.main(verbosity=2)
