"""A checkpoint is readable by h5py and h5dump, holds the datasets and attributes that
engine/src/io/checkpoint_format.md documents with the documented shapes, and its per-dataset CRC-32
attributes and whole-file trailer check out with Python's zlib: the spec is enough to read the file.

Usage: test_checkpoint_h5py.py PDSFEM_BINARY
"""
import json
import os
import struct
import subprocess
import sys
import tempfile
import zlib

import h5py
import numpy as np

SCENE = {
    "name": "h5py",
    "plate": {"size": [40e-6, 30e-6, 30e-6]},
    "mesh": {"fine_spacing": 2e-6, "coarse_spacing": 6e-6, "fine_radius": 10e-6},
    "fracture": {"enabled": True},
    "time": {"end_time": 10e-9},
    "output": {"checkpoint_interval": 0, "keep_checkpoints": 2},
}


def main():
    binary = sys.argv[1]
    with tempfile.TemporaryDirectory() as tmp:
        scene = os.path.join(tmp, "scene_in.json")
        with open(scene, "w") as f:
            json.dump(SCENE, f)
        run = os.path.join(tmp, "run")
        subprocess.run([binary, "run", scene, "--out", run, "--progress", "none",
                        "--checkpoint-every-steps", "10"], check=True, capture_output=True)
        files = sorted((int(n[5:-3]), n) for n in os.listdir(run) if n.startswith("ckpt-") and n.endswith(".h5"))
        assert len(files) == 2, files  # keep_checkpoints
        step, name = files[-1]
        path = os.path.join(run, name)
        check_trailer(path)
        check_contents(path, step)
        dump = subprocess.run(["h5dump", "-H", path], capture_output=True, text=True)
        assert dump.returncode == 0, dump.stderr
        for token in ('DATASET "u"', 'DATASET "scene"', 'GROUP "mesh"', 'ATTRIBUTE "format_version"'):
            assert token in dump.stdout, token
        # An undamped run (time.damping 0) keeps no damping datasets.
        undamped = dict(SCENE, time=dict(SCENE["time"], damping=0))
        with open(scene, "w") as f:
            json.dump(undamped, f)
        run0 = os.path.join(tmp, "run0")
        subprocess.run([binary, "run", scene, "--out", run0, "--progress", "none",
                        "--checkpoint-every-steps", "10"], check=True, capture_output=True)
        name0 = max((int(n[5:-3]), n) for n in os.listdir(run0) if n.startswith("ckpt-") and n.endswith(".h5"))[1]
        with h5py.File(os.path.join(run0, name0), "r") as f:
            assert "damping_force" not in f["state"] and "damping_work" not in f["state"], list(f["state"])
    print("ok")


def check_trailer(path):
    data = open(path, "rb").read()
    body, trailer = data[:-32], data[-32:]
    assert trailer[:16] == b"pdsfem-ckpt-end\n"
    n, crc, self_crc = struct.unpack("<QII", trailer[16:])
    assert n == len(body)
    assert crc == zlib.crc32(body)
    assert self_crc == zlib.crc32(trailer[:28])


def check_crc(dataset):
    raw = dataset[()]
    raw = raw if isinstance(raw, bytes) else np.ascontiguousarray(raw).tobytes()
    assert int(dataset.attrs["crc32"]) == zlib.crc32(raw), dataset.name


def check_contents(path, step):
    with h5py.File(path, "r") as f:
        assert f.attrs["format"] == b"pdsfem-checkpoint" or f.attrs["format"] == "pdsfem-checkpoint"
        assert int(f.attrs["format_version"]) == 4
        assert int(f.attrs["step"]) == step
        assert float(f.attrs["dt"]) > 0
        scene = json.loads(f["scene"][()])
        assert scene["plate"]["size"] == SCENE["plate"]["size"]
        nodes, edges = int(f["mesh"].attrs["nodes"]), int(f["mesh"].attrs["edges"])
        assert int(f["mesh"].attrs["tets"]) > nodes
        assert f["mesh"].attrs["content_crc32"].shape == (4,)
        shapes = {
            "state/u": (nodes, 3), "state/v": (nodes, 3), "state/f": (nodes, 3), "state/broken": (edges,),
            "state/sphere_position": (3,), "state/sphere_velocity": (3,), "state/force_history": (step,),
            "model/patched_tets": None, "model/patched_grad": None, "state/energy_history": None,
            "state/break_step": None, "state/break_edge": None,
        }
        for name, shape in shapes.items():
            d = f[name]
            if shape is not None:
                assert d.shape == shape, (name, d.shape, shape)
            check_crc(d)
        check_crc(f["scene"])
        assert f["state/energy_history"].shape[1] == 8
        # time.damping "auto" damps a cracking leapfrog run (0.1), so its checkpoint keeps the damping
        # force of the last sweep and each dof's booked work.
        for name in ("state/damping_force", "state/damping_work"):
            assert f[name].shape == (nodes, 3) and f[name].dtype == np.float64, (name, f[name].shape)
            check_crc(f[name])
        assert np.abs(f["state/damping_force"][()]).max() > 0
        assert f["model/patched_grad"].shape == (f["model/patched_tets"].shape[0], 10)
        assert f["state/u"].dtype == np.float64 and f["state/broken"].dtype == np.uint8
        for key in ("forces_valid", "step", "time", "broken_count", "broken_area", "last_break_time", "initial_energy",
                    "fracture_energy", "break_loss", "contact_loss", "first_contact_time", "last_contact_time", "separation_time",
                    "next_sample_time"):
            assert key in f["state"].attrs, key
        assert int(f["state"].attrs["step"]) == step
        assert np.abs(f["state/u"][()]).max() > 0  # the sphere has pressed in
        stages = f["wall/stage_seconds"].attrs  # one attribute a stage, by name (format 3)
        assert sorted(stages) == sorted(["forces", "integrate", "contact", "fracture", "observe", "output"]), list(stages)
        assert all(np.asarray(stages[k]).shape == () and float(stages[k]) >= 0 for k in stages)


if __name__ == "__main__":
    main()
