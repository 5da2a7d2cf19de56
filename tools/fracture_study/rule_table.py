#!/usr/bin/env python3
"""A campaign's runs side by side over its fracture.branching rules, from one daemon's data folder.

Usage: rule_table.py DATA CAMPAIGN [--rules RULE,RULE,...] [--lines]

A rule is fracture.branching's value, with " r<ratio>" appended under fracture.branch_ratio
(for example "no_junctions r4") and " inside<Pa>" under glass.interior_strength (for example
"no_shattered_tets inside1e+12"). Prints a Markdown table, one row per edge distance, velocity,
mesh seed and fine spacing, each cell "a / b / c" over the rules given (default: every rule the
campaign ran, sorted): class (with the morphology's flags), breaks, crack area, fragments, debris
volume, crushed zone volume, deepest break and sheet measure; then, for the d = 1 um row, how
many cells agree with the study on each seed (the report's mapping of the study's words,
tools/report/make_report.py). --lines prints one line per run instead, with its state hash, wall
time, simulated time and the times (ns) at which its broken count reached 50%, 95% and 100% of
its end (from its progress lines). docs/fracture.md section 42 quotes both.
"""
import argparse
import collections
import json
import os

from campaign_runs import campaign_results

# The study's phi 25 um, d = 1 um row in the analysis' classes (make_report.py); 400-500 m/s also
# need a radial crack.
STUDY_ROW = {100: {"surface", "ring"}, 200: {"cone"}, 300: {"chip"}, 400: {"chip"}, 500: {"chip"}}


def rule_of(scene):
    f = scene["fracture"]
    inside = scene["glass"].get("interior_strength")
    return (f["branching"] + ("" if f["branch_ratio"] is None else " r%g" % f["branch_ratio"]) +
            ("" if inside is None else " inside%g" % inside))


def growth_times(folder, end):
    events = [json.loads(line) for line in open(os.path.join(folder, "progress.jsonl"))]
    samples = [(e["simulated_time"] * 1e9, e["broken_facets"]) for e in events if e.get("event") == "progress"]
    return [next((t for t, b in samples if b >= share * end), float("nan")) for share in (0.5, 0.95, 1.0)]


def read_runs(data, name):
    runs = collections.defaultdict(dict)
    for path, r in campaign_results(data, name):
        s = r["scene"]
        m, i = r["morphology"], s["impactor"]
        key = (round(i["edge_distance"] * 1e6, 2), round(i["velocity"]), s["mesh"]["seed"],
               round(s["mesh"]["fine_spacing"] * 1e6, 2))
        flags = [k for k, v in m.get("flags", {}).items() if v is True]
        agree = None
        if key[0] == 1.0 and round(i["diameter"] * 1e6) == 25:
            agree = m["class"] in STUDY_ROW.get(key[1], set()) and (key[1] < 400 or "radial" in flags)
        runs[rule_of(s)][key] = {
            "class": m["class"] + ("(%s)" % ",".join(flags) if flags else ""),
            "breaks": m["broken_boundaries"], "area": m["broken_area"] * 1e12,
            "fragments": m["fragments"]["count"], "debris": m["debris"]["volume"] * 1e18,
            "crushed": m["crushed_zone"]["volume"] * 1e18, "depth": m["max_depth"] * 1e6,
            "sheet": m["sheet_dimension"], "hash": r["state_hash"], "wall": r["wall_time"],
            "time": r["simulated_time"] * 1e9, "agree": agree, "folder": os.path.dirname(path)}
    return runs


def shown(value, column):
    if column in ("breaks", "fragments"):
        return "{:,}".format(value)
    if column == "area":
        return "{:,.0f}".format(value)
    if column in ("debris", "crushed"):
        return "{:,.1f}".format(value) if value < 10 else "{:,.0f}".format(value)
    if column == "depth":
        return "%.1f" % value
    if column == "sheet":
        return "%.2f" % value
    return str(value)


def main():
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("data")
    p.add_argument("campaign")
    p.add_argument("--rules", help="comma-separated, in the order of each cell's values")
    p.add_argument("--lines", action="store_true")
    a = p.parse_args()
    runs = read_runs(a.data, a.campaign)
    if not runs:
        raise SystemExit(f"no runs of {a.campaign} in {a.data}")
    rules = a.rules.split(",") if a.rules else sorted(runs)
    for rule in rules:
        if rule not in runs:
            raise SystemExit(f"{a.campaign} has no runs under rule {rule!r}; it has {sorted(runs)}")
    if a.lines:
        for rule in rules:
            for key, x in sorted(runs[rule].items()):
                t50, t95, t100 = growth_times(x["folder"], x["breaks"])
                print("%-18s d %g V %d seed %d h %g: %s, %d breaks, %s, %.0f s, %.0f ns; 50/95/100%% of the breaks "
                      "by %.1f / %.1f / %.1f ns" % (rule, *key, x["class"], x["breaks"], x["hash"], x["wall"],
                                                   x["time"], t50, t95, t100))
        return
    columns = ["class", "breaks", "area", "fragments", "debris", "crushed", "depth", "sheet"]
    print("| d (um) | V0 (m/s) | seed | h (um) | class | breaks | crack area um^2 | fragments | debris um^3 | "
          "crushed zone um^3 | deepest um | sheet |")
    print("|---" * 12 + "|")
    for key in sorted({k for rule in rules for k in runs[rule]}):
        cells = [" / ".join(shown(runs[r][key][c], c) if key in runs[r] else "-" for r in rules) for c in columns]
        print("| %g | %d | %d | %g | %s |" % (*key, " | ".join(cells)))
    for rule in rules:
        agree, cells = collections.Counter(), collections.Counter()
        for key, x in runs[rule].items():
            if x["agree"] is not None:
                agree[key[2]] += x["agree"]
                cells[key[2]] += 1
        if cells:
            print("%s: the d = 1 um row agrees with the study in %s" % (
                rule, ", ".join("%d of %d cells on seed %d" % (agree[s], n, s) for s, n in sorted(cells.items()))))


if __name__ == "__main__":
    main()
