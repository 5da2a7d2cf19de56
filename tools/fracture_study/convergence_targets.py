"""Issue 11's mesh-convergence targets, read off a campaign's runs in one daemon's data folder.

Usage: convergence_targets.py DATA [--campaign d5-convergence] [--tolerance 0.15]

The runs are grouped by velocity, fracture.front_reach, mesh.seed, glass.interior_strength and fracture.branching
with fracture.branch_ratio (not by time.damping: keep
damped and undamped runs in campaigns of their own names, as d5-convergence-undamped is); each
group is one impact on several fine spacings. For each group it prints every spacing's measures and then the issue's
targets between the two finest spacings:
  - the class is the same;
  - ring radius, cone angle, cone depth and crack area agree within the tolerance
    (|coarser - finer| / finer, where both runs have the feature; a feature one of them lacks is a
    failure, one both lack agrees);
  - at most 5 fragments besides the body and a chip, on every spacing;
  - the sheet measure (box-counting dimension of the crack facets) at most 2.3, on every spacing.
The crack-front target (no faster than c_R) is the engine's fracture.max_crack_speed, which holds
break by break by construction and is tested in FractureRuns.CrackFrontNeverRunsFasterThanTheRayleighWave;
the farthest-break speed printed here (crack_front.max_speed) is the measure that a late break or a
new nucleation moves by a whole link at once, so it is shown, not judged.
Then, at each spacing, how the mesh seeds of the one-tet front (front_reach "edge") compare: the classes and the spread of broken boundaries
and crack area, so that a difference between spacings can be set against one between meshes.
docs/fracture.md section 36 reads campaigns/d5-convergence.json this way.
"""
import argparse
import collections

from campaign_runs import campaign_results


def read_runs(data, name):
    groups = collections.defaultdict(dict)
    for path, r in campaign_results(data, name):
        s = r["scene"]
        m = r["morphology"]
        inside = s["glass"].get("interior_strength")  # absent before engine 0.10.0: one strength
        rule = "one strength" if inside is None else f"interior strength {inside:g} Pa"
        branching = s["fracture"].get("branching", "free")  # absent before engine 0.11.0: free
        if branching != "free":
            ratio = s["fracture"].get("branch_ratio")
            rule += f", branching {branching}" + ("" if ratio is None else f" below a ratio of {ratio:g}")
        key = (round(s["impactor"]["velocity"]), s["fracture"]["front_reach"], s["mesh"]["seed"], rule)
        h = round(s["mesh"]["fine_spacing"] * 1e6, 3)
        if h in groups[key]:
            raise SystemExit(f"{name}: two runs of {key} at {h} um in {data} ({path}); read one of each")
        # fragments.count counts every detached piece; one of them may be the chip (others that
        # qualify as chip pieces are still fragments besides it).
        chip = 1 if m["chip"]["exists"] else 0
        groups[key][h] = {
            "nodes": r["nodes"], "class": m["class"], "breaks": r["broken_facets"],
            "area": r["crack_area"] * 1e12, "depth": m["max_depth"] * 1e6,
            "ring": m["ring"]["radius"] * 1e6 if m["ring"]["exists"] else None,
            "cone_angle": m["cone"]["angle_deg"] if m["cone"]["exists"] else None,
            "cone_depth": m["cone"]["depth"] * 1e6 if m["cone"]["exists"] else None,
            "fragments": m["fragments"]["count"] - chip, "chip": m["chip"]["exists"],
            "debris": m["debris"]["volume"] * 1e18, "crushed": m["crushed_zone"]["volume"] * 1e18,
            "sheet": m["sheet_dimension"], "coarse": r["resolution"]["coarse_crack_share"],
            "front": r["crack_front"]["max_speed"], "wall": r["wall_time"],
        }
    return groups


def fmt(x, spec):
    return "-" if x is None else format(x, spec)


def agree(a, b, tolerance):
    """(text, ok) for a coarser value a against the finer b."""
    if a is None and b is None:
        return "neither", True
    if a is None or b is None:
        return "one only", False
    d = 0.0 if a == b else abs(a - b) / abs(b) if b else float("inf")
    return f"{d:.0%}", d <= tolerance


def main():
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("data")
    p.add_argument("--campaign", default="d5-convergence")
    p.add_argument("--tolerance", type=float, default=0.15)
    args = p.parse_args()
    groups = read_runs(args.data, args.campaign)
    if not groups:
        raise SystemExit(f"no runs of {args.campaign} in {args.data}")
    met = collections.Counter()
    for key in sorted(groups):
        runs = groups[key]
        v, reach, seed, strength = key
        print(f"\n{v} m/s, front_reach {reach}, seed {seed}, {strength}")
        print("  h um   nodes   class    breaks  area um2  depth um  ring um  cone deg  cone um  frag  chip  "
              "debris um3  crushed um3  sheet  coarse  front m/s  wall s")
        for h in sorted(runs, reverse=True):
            r = runs[h]
            print(f"  {h:<5} {r['nodes']:>7} {r['class']:<8} {r['breaks']:>7} {r['area']:>9.0f} {r['depth']:>9.1f} "
                  f"{fmt(r['ring'], '8.1f'):>8} {fmt(r['cone_angle'], '9.1f'):>9} {fmt(r['cone_depth'], '8.1f'):>8} "
                  f"{r['fragments']:>5} {'yes' if r['chip'] else 'no':>5} {r['debris']:>11.1f} {r['crushed']:>12.1f} "
                  f"{r['sheet']:>6.2f} {r['coarse']:>7.2f} {r['front']:>10.0f} {r['wall']:>7.0f}")
        if len(runs) < 2:
            print("  (one spacing only: no convergence to judge)")
            continue
        fine, finer = sorted(runs)[1], sorted(runs)[0]
        a, b = runs[fine], runs[finer]
        checks = [("class", a["class"] == b["class"], f"{a['class']} / {b['class']}")]
        for q in ("ring", "cone_angle", "cone_depth", "area"):
            text, ok = agree(a[q], b[q], args.tolerance)
            checks.append((q, ok, text))
        checks.append(("fragments <= 5", all(r["fragments"] <= 5 for r in runs.values()),
                       " / ".join(str(runs[h]["fragments"]) for h in sorted(runs, reverse=True))))
        checks.append(("sheet <= 2.3", all(r["sheet"] <= 2.3 for r in runs.values()),
                       " / ".join(f"{runs[h]['sheet']:.2f}" for h in sorted(runs, reverse=True))))
        print(f"  targets, {fine} um against {finer} um (tolerance {args.tolerance:.0%}):")
        for name, ok, text in checks:
            print(f"    {name:<15} {'met' if ok else 'NOT met':<8} {text}")
            met[(name, ok)] += 1
    print("\nacross mesh seeds, front_reach edge, one strength:")
    by_h = collections.defaultdict(list)
    for (v, reach, seed, strength), runs in groups.items():
        if reach == "edge" and strength == "one strength":
            for h, r in runs.items():
                by_h[(v, h)].append((seed, r))
    for (v, h) in sorted(by_h):
        rs = sorted(by_h[(v, h)], key=lambda x: x[0])
        if len(rs) < 2:
            continue
        breaks = [r["breaks"] for _, r in rs]
        area = [r["area"] for _, r in rs]
        print(f"  {v} m/s, {h} um: classes {', '.join(r['class'] for _, r in rs)}; breaks {min(breaks)}-{max(breaks)} "
              f"({max(breaks) / max(1, min(breaks)):.2f}x); area {min(area):.0f}-{max(area):.0f} um2 "
              f"({max(area) / max(1e-9, min(area)):.2f}x)")
    print("\ntargets met over all groups:")
    for name in dict.fromkeys(n for n, _ in met):
        print(f"  {name:<15} {met[(name, True)]} of {met[(name, True)] + met[(name, False)]}")


if __name__ == "__main__":
    main()
