#!/usr/bin/env python3
"""make_scene.py DIR NAME VELOCITY D FINE [JSON-OVERRIDES...]

Writes DIR/NAME/scene.json: the study's phi 25 um sphere on its 150 x 150 x 60 um plate, graded
from FINE (m) within 20 um of the impact point to 8 um, leapfrog, 60 ns, no checkpoints or
pictures; each JSON-OVERRIDES object is merged into the scene (for the variants of docs/fracture.md)."""
import json
import os
import sys


def merge(a, b):
    for k, x in b.items():
        if isinstance(x, dict):
            merge(a.setdefault(k, {}), x)
        else:
            a[k] = x


def main():
    if len(sys.argv) < 6:
        sys.exit(__doc__)
    root, name, v, d, fine = sys.argv[1], sys.argv[2], float(sys.argv[3]), float(sys.argv[4]), float(sys.argv[5])
    scene = {"name": name,
             "impactor": {"diameter": 25e-6, "velocity": v, "edge_distance": d},
             "plate": {"size": [150e-6, 150e-6, 60e-6]},
             "mesh": {"fine_spacing": fine, "coarse_spacing": 8e-6, "fine_radius": 20e-6, "grading": 0.3},
             "time": {"end_time": 60e-9, "scheme": "leapfrog"},
             "output": {"checkpoint_interval": 0, "pictures": False}}
    for text in sys.argv[6:]:
        merge(scene, json.loads(text))
    os.makedirs(os.path.join(root, name), exist_ok=True)
    with open(os.path.join(root, name, "scene.json"), "w") as f:
        json.dump(scene, f, indent=1)


if __name__ == "__main__":
    main()
