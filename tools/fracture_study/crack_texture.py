#!/usr/bin/env python3
"""crack_texture.py [--png OUT.png] [--top OUT.png] [--title TEXT] [--cell K] [--fine-only] [--lattice-turn DEG] RUN[=LABEL]...: whether a run's crack
follows the point set's lattice (docs/fracture.md section 38). The mesh is a jittered BCC lattice
whose axes are the plate's x, y and z, so a crack steered by the lattice would lie on its planes.
Of the six {110} planes, two are vertical and face the horizontal diagonals (x = +/-z), and four
are inclined 45 degrees to the top face, facing along x or z; the {111} planes are inclined 54.7
degrees, facing along a diagonal.

RUN is a run folder: result.json and cracks.h5 in it or in its out/ (a daemon job's attempt-N
folder is one). The crack's triangles are gathered into cubes of K fine spacings (default 3); in
each cube holding a sheet (at least 8 triangles; the smallest spread of their area-weighted
centroids under a fifth of the middle one; and the triangles facing that direction within 60
degrees on average) the sheet's normal is the direction of that smallest spread, so a staircase
of facets counts by its mean plane, not by its steps. Prints, per run:
- the sheet cubes' share of the crack area;
- the area-weighted share of sheet normals within 10 degrees of a <100>, <110> and <111> lattice
  direction, beside the same share for the crack turned about the vertical axis (averaged over
  turns of 0-89 degrees): the turn keeps every sheet's tilt and forgets where it faces, so an
  excess over it means sheets that face the lattice's directions (an isotropic spread of normals
  would give 4.6%, 9.1% and 6.1%, but a cone's are not spread so);
- the azimuth the near-vertical sheets face, as a circular mean with period 90 degrees in the
  plate's frame (45 plus the lattice's turn for sheets on the lattice's vertical {110} planes);
- for the flank (cubes deeper than 3 fine spacings, flank angle 20-80 degrees), the area-weighted
  median flank angle per band of azimuth folded onto the lattice's symmetry: 0 degrees faces a
  lattice axis (x or z), 45 a diagonal.
With --png, draws per run (three a row, under TEXT) the area share of the sheets by angle from
their normal to the nearest direction of each family, for the crack and for the crack turned.
With --top, draws per run (five a row) the crack near the top face seen from above, with the
lattice's vertical {110} planes through the impact point dashed.
--fine-only keeps only the triangles within the scene's fine radius of the impact point, where
cubes of K fine spacings hold the triangles they are sized for (in graded cells they hold few and
are skipped, so without it K changes which part of a crack is measured).
--lattice-turn DEG says that the runs named after it have their lattice turned by DEG about the
vertical axis through the impact point (x towards z), as tools/fracture_study/prototypes/
lattice_turn.patch makes it: their sheets are measured in that lattice's frame, and the view from
above, drawn in the plate's frame, dashes the turned lattice's diagonals."""
import json
import os
import sys

import h5py
import numpy as np

# The lattice's directions, one of each +/- pair: the isotropic share within 10 degrees of any of k
# such axes is k (1 - cos 10 deg), since the caps do not overlap.
FAMILIES = {
    "<100>": [(1, 0, 0), (0, 1, 0), (0, 0, 1)],
    "<110>": [(1, 1, 0), (1, -1, 0), (1, 0, 1), (1, 0, -1), (0, 1, 1), (0, 1, -1)],
    "<111>": [(1, 1, 1), (1, 1, -1), (1, -1, 1), (-1, 1, 1)],
}
CAP_DEG = 10.0
BANDS = ((0, 15), (15, 30), (30, 45.001))


def load(run, cell, turn=0.0, fine_only=False):
    if not os.path.exists(f"{run}/result.json"):
        run = f"{run}/out"
    r = json.load(open(f"{run}/result.json"))
    sc = r["scene"]
    X, Y, Z = (v * 1e6 for v in sc["plate"]["size"])
    h = sc["mesh"]["fine_spacing"] * 1e6
    with h5py.File(f"{run}/cracks.h5") as f:
        corners = f["points"][:][f["triangles"][:]] * 1e6  # (triangles, 3 corners, xyz), um
    centre = corners.mean(axis=1)
    cross = np.cross(corners[:, 1] - corners[:, 0], corners[:, 2] - corners[:, 0])
    area = 0.5 * np.linalg.norm(cross, axis=1)
    facing = cross / np.maximum(2 * area, 1e-300)[:, None]  # each triangle's unit normal (sign-free)
    impact = np.array([X / 2, Y, Z - sc["impactor"]["edge_distance"] * 1e6])
    if fine_only:  # the triangles inside the fine region, whose cells the cubes are sized for
        radius = sc["mesh"]["fine_radius"]
        radius = r["mesh_fine_radius"] if radius == "auto" else radius
        inside = np.linalg.norm(centre - impact, axis=1) <= radius * 1e6
        centre, area, facing = centre[inside], area[inside], facing[inside]
    offset = centre - impact  # the plate's frame, for the view from above
    if turn:  # measure in the turned lattice's frame, whose axes the families name
        centre = impact + offset @ about_y(np.radians(turn))
        facing = facing @ about_y(np.radians(turn))
    name = (f"{sc['impactor']['velocity']:g} m/s, d {sc['impactor']['edge_distance'] * 1e6:g} um, "
            f"{h:g} um, jitter {sc['mesh']['jitter']:g}, seed {sc['mesh']['seed']}")
    summary = (f"{r['broken_facets']} breaks, {r['crack_area'] * 1e12:,.0f} um^2, class {r['morphology']['class']}, "
               f"cone angle {r['morphology']['cone']['angle_deg']:.1f} deg")
    return {"name": name, "summary": summary, "sheets": sheets(centre, area, facing, cell * h, impact), "h": h,
            "area": area.sum(), "offset": offset, "turn": turn}


def sheets(centre, area, facing, size, impact):
    """Per cube of edge `size` that holds a sheet: its normal, area, centroid's depth and azimuth.
    A cube holds a sheet when its triangles' centroids spread over a plane (the least spread under
    a fifth of the middle one) and the triangles themselves face that plane's normal on average
    within 60 degrees (mean |cos| at least 0.5). The second test keeps a staircase of facets,
    whose steps face the plane's normal at about 45 degrees, and refuses a layer of short vertical
    cracks just under the top face, whose centroids spread over a horizontal plane."""
    cube = np.floor((centre - impact) / size).astype(np.int64)
    _, owner = np.unique(cube, axis=0, return_inverse=True)
    owner = owner.ravel()
    order = np.argsort(owner, kind="stable")
    starts = np.flatnonzero(np.r_[True, np.diff(owner[order]) != 0])
    out = {"normal": [], "area": [], "depth": [], "azimuth": []}
    for members in np.split(order, starts[1:]):
        if len(members) < 8:
            continue
        w = area[members]
        mean = (w[:, None] * centre[members]).sum(axis=0) / w.sum()
        d = centre[members] - mean
        spread, axes = np.linalg.eigh((w[:, None, None] * d[:, :, None] * d[:, None, :]).sum(axis=0) / w.sum())
        if spread[0] >= 0.2 * spread[1]:
            continue
        if (w * np.abs(facing[members] @ axes[:, 0])).sum() < 0.5 * w.sum():
            continue
        out["normal"].append(axes[:, 0])
        out["area"].append(w.sum())
        out["depth"].append(impact[1] - mean[1])
        out["azimuth"].append(np.degrees(np.arctan2(mean[2] - impact[2], mean[0] - impact[0])))
    return {k: np.array(v) for k, v in out.items()}


def angle_to(normals, dirs):
    """Degrees from each normal (sign-free) to the nearest of the directions."""
    u = np.array(dirs, dtype=float)
    u /= np.linalg.norm(u, axis=1)[:, None]
    return np.degrees(np.arccos(np.clip(np.abs(normals @ u.T).max(axis=1), 0, 1)))


def about_y(t):
    """Right-multiplying row vectors by this turns them by -t about the vertical (y) axis, which is
    the same as expressing them in a frame turned by +t (x towards z)."""
    c, s = np.cos(t), np.sin(t)
    return np.array([[c, 0, -s], [0, 1, 0], [s, 0, c]])


def turns(normals):
    """The normals turned about the vertical (y) axis by 0, 1, ... 89 degrees."""
    return [normals @ about_y(t) for t in np.radians(np.arange(90.0))]


def near_share(normals, weights, dirs):
    return weights[angle_to(normals, dirs) < CAP_DEG].sum() / weights.sum()


def family_shares(normals, weights):
    """Per family: the share of sheet area near its directions, and the same share averaged over
    the crack turned about the vertical axis by 90 evenly spaced angles in [0, 90) degrees. The
    second keeps each sheet's tilt and only forgets where it faces, so a crack that follows the
    lattice only in tilt (or not at all) scores the same in both."""
    shares = {}
    turned = turns(normals)
    for fam, dirs in FAMILIES.items():
        shares[fam] = (near_share(normals, weights, dirs), float(np.mean([near_share(n, weights, dirs) for n in turned])))
    return shares


def flank(s, h):
    """The flank's cubes: flank angle (to the top face) and azimuth folded onto [0, 45] degrees."""
    angle = np.degrees(np.arccos(np.clip(np.abs(s["normal"][:, 1]), 0, 1))) if len(s["area"]) else np.array([])
    keep = (s["depth"] > 3 * h) & (angle >= 20) & (angle <= 80) if len(s["area"]) else np.array([], bool)
    a = np.mod(s["azimuth"][keep], 90.0)
    return angle[keep], np.minimum(a, 90.0 - a), s["area"][keep]


def facing_azimuth(s, turn):
    """Near-vertical sheets (normal more than 60 degrees from y): the circular mean, with period 90
    degrees, of the azimuth they face (x towards z), in the plate's frame, and its resultant length
    (1 when all face one way, 0 when spread evenly). A lattice's diagonals lie at 45 + turn."""
    if not len(s["area"]):
        return float("nan"), 0.0
    n = s["normal"]
    vertical = np.degrees(np.arccos(np.clip(np.abs(n[:, 1]), 0, 1))) > 60
    w = s["area"][vertical]
    if not w.sum():
        return float("nan"), 0.0
    az = np.radians(4 * (np.degrees(np.arctan2(n[vertical, 2], n[vertical, 0])) + turn))
    c, sn = (w * np.cos(az)).sum(), (w * np.sin(az)).sum()
    return float(np.degrees(np.arctan2(sn, c)) / 4 % 90), float(np.hypot(c, sn) / w.sum())


def weighted_median(x, w):
    if not len(x):
        return float("nan")
    o = np.argsort(x)
    c = np.cumsum(w[o])
    return float(x[o][np.searchsorted(c, 0.5 * c[-1])])


def main():
    args = sys.argv[1:]
    png, top, title, cell, turn, fine_only = None, None, "", 3.0, 0.0, False
    runs = []  # (folder, label, the lattice turn in force where it was named)
    while args:
        if args[0] == "--fine-only":
            fine_only, args = True, args[1:]
            continue
        if args[0] in ("--png", "--top", "--title", "--cell", "--lattice-turn") and len(args) > 1:
            if args[0] == "--png":
                png = args[1]
            elif args[0] == "--top":
                top = args[1]
            elif args[0] == "--title":
                title = args[1] + "\n"
            elif args[0] == "--cell":
                cell = float(args[1])
            else:
                turn = float(args[1])
            args = args[2:]
            continue
        run, _, label = args[0].partition("=")
        runs.append((run, label, turn))
        args = args[1:]
    if not runs:
        sys.exit(__doc__)
    loaded = [load(run, cell, t, fine_only) for run, _, t in runs]
    for (_, label, _), c in zip(runs, loaded):
        s = c["sheets"]
        if not len(s["area"]):
            print(f"{label or c['name']}: {c['summary']}; no sheet cubes")
            continue
        shares = family_shares(s["normal"], s["area"])
        angle, folded, w = flank(s, c["h"])
        bands = [weighted_median(angle[(folded >= lo) & (folded < hi)], w[(folded >= lo) & (folded < hi)])
                 for lo, hi in BANDS]
        print(f"{label or c['name']}: {c['summary']}; sheet cubes {len(s['area'])}, "
              f"{100 * s['area'].sum() / c['area']:.0f}% of the area; normals within {CAP_DEG:g} deg of "
              + ", ".join(f"{f} {100 * o:.1f}% (turned {100 * e:.1f}%)" for f, (o, e) in shares.items())
              + "; near-vertical sheets face %.1f deg mod 90 in the plate's frame (resultant %.2f)"
              % facing_azimuth(s, c["turn"])
              + f"; flank {w.sum():,.0f} um^2, median angle by folded azimuth "
              + ", ".join(f"{lo:g}-{min(hi, 45):g} deg: {m:.1f}" for (lo, hi), m in zip(BANDS, bands)))
    if png:
        import matplotlib
        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
        columns = min(3, len(runs))
        rows = (len(runs) + columns - 1) // columns
        fig, axes = plt.subplots(rows, columns, figsize=(4.2 * columns, 3.4 * rows + 0.7), squeeze=False,
                                 sharey=True)
        for ax in axes.flat[len(runs):]:
            ax.axis("off")
        edges = np.arange(0.0, 36.0, 2.5)
        for ax, (_, label, _), c in zip(axes.flat, runs, loaded):
            s = c["sheets"]
            ax.set_title(label or c["name"], fontsize=9)
            if not len(s["area"]):
                ax.text(0.5, 0.5, "no sheet cubes", transform=ax.transAxes, ha="center")
                continue
            for (fam, dirs), colour in zip(FAMILIES.items(), ("tab:green", "tab:blue", "tab:red")):
                seen = np.histogram(angle_to(s["normal"], dirs), edges, weights=s["area"])[0] / s["area"].sum()
                turned = np.mean([np.histogram(angle_to(n, dirs), edges, weights=s["area"])[0] for n in turns(s["normal"])],
                                 axis=0) / s["area"].sum()
                mid = 0.5 * (edges[1:] + edges[:-1])
                ax.plot(mid, 100 * seen, "-", color=colour, label=f"{fam}, the crack")
                ax.plot(mid, 100 * turned, "--", color=colour, lw=1, label=f"{fam}, turned about y")
            ax.set_xlabel("angle from a sheet's normal to the nearest\nlattice direction of the family (deg)")
            ax.set_ylabel("share of the sheets' area per 2.5 deg (%)")
            ax.set_title(label or c["name"], fontsize=9)
            ax.set_xlim(0, 35)
        axes.flat[0].legend(fontsize=7, loc="upper center")
        fig.suptitle(title + "solid: the crack's sheets (cubes of %g fine spacings); dashed: the same sheets turned about "
                     "the vertical axis, averaged over turns of 0-89 deg" % cell, fontsize=10)
        fig.tight_layout()
        fig.savefig(png, dpi=110)
    if top:
        draw_top(top, title, runs, loaded)


def draw_top(path, title, runs, loaded):
    """The crack within 3 fine spacings of the top face, seen from above, with the lattice's vertical
    {110} planes through the impact point (the diagonals x = +/- z) dashed."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    columns = min(5, len(runs))
    rows = (len(runs) + columns - 1) // columns
    fig, axes = plt.subplots(rows, columns, figsize=(3.3 * columns, 3.4 * rows + 0.6), squeeze=False)
    for ax in axes.flat[len(runs):]:
        ax.axis("off")
    for ax, (_, label, _), c in zip(axes.flat, runs, loaded):
        o = c["offset"]
        near = -o[:, 1] < 3 * c["h"]
        reach = 1.1 * np.abs(o[near][:, [0, 2]]).max() if near.any() else 1.0
        for diagonal in (45.0, 135.0):  # the lattice's diagonals, turned with it (x towards z)
            t = np.radians(diagonal + c["turn"])
            ax.plot([-2 * reach * np.cos(t), 2 * reach * np.cos(t)], [-2 * reach * np.sin(t), 2 * reach * np.sin(t)],
                    "--", color="tab:blue", lw=0.8)
        ax.scatter(o[near, 0], o[near, 2], s=0.6, c="0.15", linewidths=0)
        ax.set_xlim(-reach, reach)
        ax.set_ylim(-reach, reach)
        ax.set_aspect("equal")
        ax.set_xlabel("x from the impact point (um)")
        ax.set_ylabel("z from the impact point (um)")
        ax.set_title(label or c["name"], fontsize=8)
    fig.suptitle(title + "the crack within 3 fine spacings of the top face, seen from above; dashed: the lattice's "
                 "vertical {110} planes through the impact point", fontsize=9)
    fig.tight_layout()
    fig.savefig(path, dpi=110)

if __name__ == "__main__":
    main()
