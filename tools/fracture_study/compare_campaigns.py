"""Two campaigns of the same cases, cell by cell, from one daemon's data folder: class, breaks,
fragments, debris, crack area, sheet measure, wall time and damping, and what they sum to.

Usage: compare_campaigns.py DATA CAMPAIGN_A CAMPAIGN_B [--row PHI_UM D_UM]

Cases are matched by sphere diameter, edge distance and velocity (the Table 2 grid). Sums are
printed with A/B; per-case ratios as said. Debris is the morphology's detached pieces below the chip
size, all of it and the part in fine cells (volume less coarse_volume). docs/fracture.md section 35 compares table2-reduced (A, engine 0.8.0's default damping)
with table2-reduced-undamped (B) this way.
"""
import argparse
import collections

from campaign_runs import campaign_results
import statistics


def read_runs(data, name):
    runs = {}
    for path, r in campaign_results(data, name):
        i, m = r["scene"]["impactor"], r["morphology"]
        key = (round(i["diameter"] * 1e6, 2), round(i["edge_distance"] * 1e6, 2), round(i["velocity"]))
        if key in runs:  # a rerun, or another engine's run of the campaign in the same folder
            raise SystemExit(f"{name}: two runs of case {key} in {data} ({path}); compare one of each")
        runs[key] = {
            "class": m["class"], "breaks": r["broken_facets"], "fragments": m["fragments"]["count"],
            "debris": m["debris"]["volume"] * 1e18,
            "fine_debris": (m["debris"]["volume"] - m["debris"]["coarse_volume"]) * 1e18,
            "area": r["crack_area"] * 1e12, "quiet": r["stop_reason"] != "end_time",
            "sheet": m["sheet_dimension"], "wall": r["wall_time"], "steps": r["steps"],
            "ratio": r["damping"]["ratio"], "damped": r["energy"]["damping_loss"] / r["energy"]["initial"],
            "coarse": r["resolution"]["coarse_crack_share"],
        }
    return runs


def main():
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("data")
    p.add_argument("a")
    p.add_argument("b")
    p.add_argument("--row", nargs=2, type=float, metavar=("PHI_UM", "D_UM"), help="print this row's cells")
    args = p.parse_args()
    a, b = read_runs(args.data, args.a), read_runs(args.data, args.b)
    keys = sorted(set(a) & set(b))
    print(f"{len(keys)} cases in both ({len(a)} in {args.a}, {len(b)} in {args.b})")
    if not keys:
        return
    print("damping ratio used: A", sorted({a[k]["ratio"] for k in keys}), "B", sorted({b[k]["ratio"] for k in keys}))
    print(f"same class: {sum(a[k]['class'] == b[k]['class'] for k in keys)} of {len(keys)}")
    print("classes A", dict(collections.Counter(a[k]["class"] for k in keys)))
    print("classes B", dict(collections.Counter(b[k]["class"] for k in keys)))
    for q in ("breaks", "fragments", "debris", "fine_debris", "area", "steps", "wall"):
        sa, sb = sum(a[k][q] for k in keys), sum(b[k][q] for k in keys)
        print(f"sum of {q}: A {sa:,.1f}, B {sb:,.1f}, A/B {sa / sb if sb else float('nan'):.3f}")
    print(f"runs ended before end_time (quiet): A {sum(a[k]['quiet'] for k in keys)}, B {sum(b[k]['quiet'] for k in keys)}")
    full = [k for k in keys if not a[k]["quiet"] and not b[k]["quiet"]]
    if full:
        r = [a[k]["steps"] / b[k]["steps"] for k in full]
        print(f"steps A/B where both ran to end_time ({len(full)} cases): {min(r):.3f}-{max(r):.3f}")
    more_debris = [k for k in keys if a[k]["debris"] > b[k]["debris"]]
    print("cases where A leaves more debris than B:", more_debris)
    more = [(b[k]["fragments"] + 1) / (a[k]["fragments"] + 1) for k in keys]
    print(f"(fragments + 1), B/A per case: median {statistics.median(more):.2f}, range {min(more):.2f}-{max(more):.2f}")
    fewer = sum(a[k]["fragments"] < b[k]["fragments"] for k in keys)
    print(f"cases where A leaves fewer fragments than B: {fewer}; as many: "
          f"{sum(a[k]['fragments'] == b[k]['fragments'] for k in keys)}")
    both = [k for k in keys if b[k]["debris"] > 1]
    if both:
        d = [b[k]["debris"] / max(a[k]["debris"], 1e-3) for k in both]
        print(f"debris B/A where B > 1 um^3 ({len(both)} cases; A's floored at 1e-3 um^3, so a case where A "
              f"leaves none reads as B x 1000): median {statistics.median(d):.1f}, range {min(d):.2f}-{max(d):.1f}")
    sheets = [k for k in keys if a[k]["sheet"] and b[k]["sheet"]]
    for tag, runs in (("A", a), ("B", b)) if sheets else ():
        s = [runs[k]["sheet"] for k in sheets]
        print(f"sheet measure {tag}: median {statistics.median(s):.2f}, max {max(s):.2f}, "
              f"<= 2.3 in {sum(x <= 2.3 for x in s)} of {len(s)}")
    damped = [a[k]["damped"] for k in keys]
    print(f"energy damped in A: median {100 * statistics.median(damped):.2f}%, max {100 * max(damped):.2f}%")
    if args.row:
        print(f"| V0 (m/s) | {args.b}: class / breaks / fragments / debris um^3 (in fine cells) / sheet | "
              f"{args.a}: the same |")
        print("|---|---|---|")
        for k in keys:
            if k[0] == args.row[0] and k[1] == args.row[1]:
                f = lambda x: (f"{x['class']} / {x['breaks']:,} / {x['fragments']:,} / {x['debris']:,.0f} "
                               f"({x['fine_debris']:,.0f}) / {x['sheet'] or 0:.2f}")
                print(f"| {k[2]} | {f(b[k])} | {f(a[k])} |")


if __name__ == "__main__":
    main()
