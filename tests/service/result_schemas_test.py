"""schemas/result.schema.json and schemas/progress.schema.json against what the engine writes.

Real runs of the smallest scene (tests/service/e2e_tiny.json's base): one fracture-free, one
cracking that is stopped with SIGTERM after a checkpoint and resumed, so that the progress lines
hold every kind the engine writes (progress, checkpoint, resumed, done), runs sharing a --cache
(its four events), and one with pictures
deferred. Every result.json must be valid against the result schema (the scene within it against
scene.schema.json), and every JSON line of stdout against the progress schema. The schemas must
also reject a result with an unknown key, a missing key or a wrong enum, and a progress line of an
unknown event, so that the test can fail.

usage: result_schemas_test.py PDSFEM SOURCE_DIR
"""
import copy
import json
import os
import signal
import subprocess
import sys
import tempfile
import unittest

import jsonschema

BINARY = os.path.abspath(sys.argv[1]) if len(sys.argv) > 1 else "build/bin/pdsfem"
SOURCE = os.path.abspath(sys.argv[2]) if len(sys.argv) > 2 else "."


def load(name):
    with open(os.path.join(SOURCE, "schemas", name)) as f:
        return json.load(f)


def validator(name):
    store = {n: load(n) for n in ("scene.schema.json", "result.schema.json", "progress.schema.json")}
    schema = store[name]
    jsonschema.Draft202012Validator.check_schema(schema)
    # jsonschema 4.10 (Debian 12) predates the `referencing` package: a RefResolver with a local store.
    resolver = jsonschema.RefResolver(base_uri="", referrer=schema, store=store)
    return jsonschema.Draft202012Validator(schema, resolver=resolver)


def tiny_scene(name, velocity, **overrides):
    with open(os.path.join(SOURCE, "tests", "service", "e2e_tiny.json")) as f:
        scene = json.load(f)["base"]
    scene["name"] = name
    scene["impactor"]["velocity"] = velocity
    for key, value in overrides.items():
        scene[key] = value
    return scene


class Schemas(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.tmp = tempfile.mkdtemp(prefix="pdsfem-schemas-")
        cls.result_v = validator("result.schema.json")
        cls.progress_v = validator("progress.schema.json")
        cls.runs = {}  # name: (result, [progress lines])
        cls.run_scene("elastic", tiny_scene("elastic", 100.0, fracture={"enabled": False}))
        cls.run_scene("deferred", tiny_scene("deferred", 300.0, output={"pictures": True}), extra=["--defer-pictures"])
        # 500 m/s: time.damping "auto" (0.1 for a cracking leapfrog run) leaves this 4 um mesh unbroken at 300.
        cls.run_interrupted("resumed", tiny_scene("resumed", 500.0, time={"end_time": 2e-8, "quiet_time": 1e-2},
                                                   output={"pictures": False}))
        # Runs of one mesh sharing a cache: stored, read, refused once damaged, not storable.
        cache = os.path.join(cls.tmp, "cache")
        cls.run_scene("cache_stored", tiny_scene("cache_stored", 100.0), extra=["--cache", cache])
        cls.run_scene("cache_read", tiny_scene("cache_read", 300.0), extra=["--cache", cache])
        (entry,) = [os.path.join(cache, n) for n in os.listdir(cache)]
        with open(entry, "r+b") as f:
            f.seek(500)
            byte = f.read(1)
            f.seek(500)
            f.write(bytes([byte[0] ^ 1]))
        cls.run_scene("cache_damaged", tiny_scene("cache_damaged", 100.0), extra=["--cache", cache])
        blocked = os.path.join(cls.tmp, "not-a-folder")
        open(blocked, "w").close()
        cls.run_scene("cache_blocked", tiny_scene("cache_blocked", 100.0), extra=["--cache", os.path.join(blocked, "c")])

    @classmethod
    def run_scene(cls, name, scene, extra=()):
        folder = os.path.join(cls.tmp, name)
        path = folder + ".json"
        with open(path, "w") as f:
            json.dump(scene, f)
        p = subprocess.run([BINARY, "run", path, "--out", folder, "--progress", "json"] + list(extra),
                           capture_output=True, text=True, timeout=300)
        assert p.returncode == 0, p.stderr
        cls.record(name, folder, p.stdout)

    @classmethod
    def run_interrupted(cls, name, scene):
        folder = os.path.join(cls.tmp, name)
        path = folder + ".json"
        with open(path, "w") as f:
            json.dump(scene, f)
        first = subprocess.Popen([BINARY, "run", path, "--out", folder, "--progress", "json",
                                  "--checkpoint-every-steps", "5"], stdout=subprocess.PIPE, text=True)
        lines = []
        for line in first.stdout:
            lines.append(line)
            if '"event":"checkpoint"' in line.replace(" ", ""):
                first.send_signal(signal.SIGTERM)
                break
        rest, _ = first.communicate(timeout=120)
        assert first.returncode == 3, first.returncode
        second = subprocess.run([BINARY, "run", "--resume", folder, "--progress", "json"], capture_output=True,
                                text=True, timeout=300)
        assert second.returncode == 0, second.stderr
        cls.record(name, folder, "".join(lines) + rest + second.stdout)

    @classmethod
    def record(cls, name, folder, stdout):
        with open(os.path.join(folder, "result.json")) as f:
            result = json.load(f)
        cls.runs[name] = (result, [json.loads(line) for line in stdout.splitlines() if line.startswith("{")])

    def errors(self, v, doc):
        return [f"{'/'.join(map(str, e.absolute_path))}: {e.message}" for e in v.iter_errors(doc)]

    def test_every_result_is_valid(self):
        for name, (result, _) in self.runs.items():
            self.assertEqual(self.errors(self.result_v, result), [], name)
        self.assertEqual(self.runs["deferred"][0]["pictures"]["status"], "pending")
        resumed = self.runs["resumed"][0]
        self.assertGreater(resumed["broken_facets"], 0)
        self.assertEqual(resumed["damping"]["ratio"], 0.1)  # "auto", a cracking leapfrog run
        self.assertGreater(resumed["energy"]["damping_loss"], 0)
        self.assertEqual(self.runs["elastic"][0]["damping"]["ratio"], 0)  # "auto", fracture off

    def test_every_progress_line_is_valid_and_every_kind_occurs(self):
        kinds = set()
        for name, (_, lines) in self.runs.items():
            self.assertTrue(lines, name)
            for line in lines:
                self.assertEqual(self.errors(self.progress_v, line), [], f"{name}: {line}")
                kinds.add(line["event"])
        self.assertEqual(kinds, {"progress", "checkpoint", "resumed", "done", "mass_split_stored", "mass_split_cached",
                                 "mass_split_rejected", "mass_split_not_stored"})

    def test_the_schemas_reject_what_the_engine_does_not_write(self):
        good = self.runs["resumed"][0]
        for change in ("unknown key", "missing key", "bad enum", "nested unknown key"):
            bad = copy.deepcopy(good)
            if change == "unknown key":
                bad["peak_forse"] = 1.0
            elif change == "missing key":
                del bad["state_hash"]
            elif change == "bad enum":
                bad["morphology"]["class"] = "platelet"
            else:
                bad["morphology"]["chip"]["colour"] = "blue"
            self.assertTrue(self.errors(self.result_v, bad), change)
        line = dict(self.runs["resumed"][1][0])
        line["event"] = "progres"
        self.assertTrue(self.errors(self.progress_v, line))
        done = {"event": "done", "stop_reason": "end_time", "extra": 1}
        self.assertTrue(self.errors(self.progress_v, done))


if __name__ == "__main__":
    unittest.main(argv=sys.argv[:1], verbosity=2)
