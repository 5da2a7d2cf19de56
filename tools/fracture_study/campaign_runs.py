"""The finished runs of one campaign in a daemon's data folder, shared by the fracture study's
readers (rule_table.py, convergence_targets.py, compare_campaigns.py)."""
import glob
import json
import os


def campaign_results(data, name):
    """Yields (path of result.json, its document) for every finished attempt of campaign NAME."""
    for path in sorted(glob.glob(os.path.join(data, "jobs", "*", "attempt-*", "result.json"))):
        with open(path) as f:
            r = json.load(f)
        if r["scene"]["name"] == name:
            yield path, r
