#!/usr/bin/python3
"""The study-reproduction report (issue 7), generated from the runs' real outputs.

    make_report.py --data DATA_DIR [--data DATA_DIR2 ...] [--bench docs/report/data] [--out docs/report]

Reads the daemon's database DATA_DIR/pdsfem.sqlite (campaigns by name, their jobs, results and
attempt folders), the job folders it names (force.csv, cracks.h5, pictures/crack_front.png), and
the stability benchmark's CSV files (tests/bench/bench_stability), and writes OUT/report.md plus
its PNG figures. The only numbers not computed from those files are the study's quoted Hertz
forces and morphology notes, read from /work/shared/reference/paper.json (or --paper) and labelled
as the study's wherever they appear.

Campaigns it looks for (the newest campaign of each name): hertz-accuracy, hertz-velocity,
crack-accuracy, graded-vs-uniform, compression-test, mesh-dependency(-reduced),
table2-reduced / table2-coarse. A missing campaign or file
leaves its section saying what is missing, never a made-up value.
"""

import argparse
import csv
import json
import math
import os
import sqlite3
import sys

import numpy as np
import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

UM = 1e6
DPI = 80


# ---------------------------------------------------------------------------------------------
# Inputs

def read_csv(path):
    if not os.path.exists(path):
        return []
    with open(path, newline="") as f:
        return list(csv.DictReader(f))


def fnum(x):
    try:
        return float(x)
    except (TypeError, ValueError):
        return float("nan")


class Db:
    def __init__(self, data_dir):
        self.data_dir = data_dir
        path = os.path.join(data_dir, "pdsfem.sqlite")
        self.ok = os.path.exists(path)
        self.con = sqlite3.connect("file:%s?mode=ro" % path, uri=True) if self.ok else None

    def campaign(self, name):
        """Jobs of the newest campaign called `name`, in campaign order, as dicts."""
        if not self.ok:
            return None
        row = self.con.execute("SELECT id, document, created_at FROM campaigns WHERE name = ? ORDER BY id DESC LIMIT 1",
                               (name,)).fetchone()
        if row is None:
            return None
        cid = row[0]
        jobs = []
        q = """SELECT j.id, j.key, j.state, j.parameters, j.scene, r.json, a.folder, a.started_at, a.ended_at
               FROM campaign_jobs cj JOIN jobs j ON j.id = cj.job_id
               LEFT JOIN results r ON r.job_id = j.id
               LEFT JOIN attempts a ON a.id = r.attempt_id
               WHERE cj.campaign_id = ? ORDER BY cj.position"""
        for jid, key, state, params, scene, res, folder, t0, t1 in self.con.execute(q, (cid,)):
            folder_abs = None
            if folder:
                folder_abs = folder if os.path.isabs(folder) else os.path.join(self.data_dir, folder)
            jobs.append({"id": jid, "key": key, "state": state, "params": json.loads(params or "{}"),
                         "scene": json.loads(scene or "{}"), "result": json.loads(res) if res else None,
                         "folder": folder_abs, "started_at": t0, "ended_at": t1})
        return {"id": cid, "document": json.loads(row[1]), "created_at": row[2], "jobs": jobs}


class Dbs:
    """Several daemons' data folders read as one: each campaign name from the folder that holds its
    newest run (so a campaign run beside the others, by a second daemon, joins the report)."""

    def __init__(self, data_dirs):
        self.dbs = [Db(d) for d in data_dirs]
        self.ok = any(d.ok for d in self.dbs)

    def campaign(self, name):
        found = [c for c in (d.campaign(name) for d in self.dbs) if c is not None]
        return max(found, key=lambda c: c["created_at"]) if found else None


def done(camp):
    return [j for j in (camp or {}).get("jobs", []) if j["result"] is not None]


def get(d, path, default=float("nan")):
    for k in path.split("."):
        if not isinstance(d, dict) or k not in d:
            return default
        d = d[k]
    return d


def campaign_note(name, camp):
    if camp is None:
        return "_Campaign `%s` has not been run in this data folder; this section is empty._\n" % name
    states = {}
    for j in camp["jobs"]:
        states[j["state"]] = states.get(j["state"], 0) + 1
    return "Campaign `%s` (id %d): %s.\n" % (name, camp["id"], ", ".join("%d %s" % (v, k) for k, v in sorted(states.items())))


# ---------------------------------------------------------------------------------------------
# Helpers

def savefig(fig, out, name):
    path = os.path.join(out, name)
    fig.savefig(path, dpi=DPI, bbox_inches="tight")
    plt.close(fig)
    return name


def pareto(points):
    """Indices of the points not dominated in (x, y), both minimised."""
    idx = sorted(range(len(points)), key=lambda i: (points[i][0], points[i][1]))
    front, best = [], float("inf")
    for i in idx:
        if points[i][1] < best:
            front.append(i)
            best = points[i][1]
    return front


def md_table(header, rows):
    s = "| " + " | ".join(header) + " |\n|" + "|".join("---" for _ in header) + "|\n"
    for r in rows:
        s += "| " + " | ".join(str(c) for c in r) + " |\n"
    return s


def g(x, fmt="%.3g"):
    if x is None or (isinstance(x, float) and not math.isfinite(x)):
        return "–"
    return fmt % x


def run_label(j, keys):
    p = j["params"]
    parts = []
    for k in keys:
        v = p.get(k, get(j["scene"], k, None))
        if v is None:
            continue
        short = k.split(".")[-1]
        if k == "mesh.fine_spacing":
            parts.append("h%.2g" % (v * UM))
        elif k == "time.scheme":
            parts.append({"leapfrog": "LF", "forest_ruth": "FR", "pefrl": "PE", "bilateral": "BL"}.get(v, v))
        elif k == "time.safety":
            parts.append("s%.2g" % v)
        else:
            parts.append("%s=%s" % (short, v))
    return " ".join(parts)


# ---------------------------------------------------------------------------------------------
# 1. Stability

def section_stability(bench, out, db):
    md = "## 1. Stability: where the time schemes fail\n\n"
    rows = read_csv(os.path.join(bench, "stability_schemes.csv"))
    if not rows:
        return md + "_No stability benchmark output in `%s` (run tests/bench/bench_stability)._\n\n" % bench
    r0 = rows[0]
    md += ("Free vibration of a %s-node CGAL mesh (30 um cube, 2 um spacing, jitter 0.15, seed 1, min radius ratio %.3f) "
           "from a seeded random displacement, supports as in the impact scenes. The measured largest stable dt is found "
           "by bisection (to 2e-4 relative): a trial is unstable when the total energy exceeds 1e4 times its initial value "
           "within the trial's steps. Predicted limit = the scheme's stability_limit (omega dt, derived from its "
           "coefficients) / omega_max of the assembled M^-1 K (power iteration); the engine uses omega_max from its "
           "balanced mass-split element bound instead (guaranteed, larger; docs/stability.md).\n\n" % (r0["nodes"], fnum(r0["min_radius_ratio"])))
    md += md_table(
        ["scheme", "order", "force evals/step", "limit (omega dt)", "predicted dt (assembled)", "measured dt",
         "measured / predicted", "engine limit dt", "measured / engine limit", "measured dt per force eval"],
        [[r["scheme"], r["order"], r["force_evaluations"], g(fnum(r["stability_limit"]), "%.4f"),
          g(fnum(r["dt_predicted_assembled"]), "%.4e"), g(fnum(r["dt_measured"]), "%.4e"),
          g(fnum(r["measured_over_predicted"]), "%.4f"), g(fnum(r["dt_engine_limit"]), "%.4e"),
          g(fnum(r["measured_over_engine_limit"]), "%.3f"), g(fnum(r["measured_per_force_evaluation"]), "%.3e")]
         for r in rows])
    md += ("\nElement bound / assembled omega_max on this mesh: **%.3f** (power iteration: %.6e rad/s at full, %.6e at "
           "half the iterations). The engine's default dt (safety 0.9 x its element-bound limit) is therefore %.2f of the "
           "true limit for every scheme.\n\n" % (fnum(r0["element_over_assembled"]), fnum(r0["omega_assembled"]),
                                                fnum(r0["omega_assembled_half_iterations"]),
                                                0.9 / fnum(r0["measured_over_engine_limit"])))
    grow = read_csv(os.path.join(bench, "stability_growth.csv"))
    if grow:
        schemes = list(dict.fromkeys(r["scheme"] for r in grow))
        fig, axes = plt.subplots(1, len(schemes), figsize=(3.2 * len(schemes), 3.0), sharey=True)
        axes = np.atleast_1d(axes)
        for ax, sc in zip(axes, schemes):
            for fac in sorted(set(fnum(r["factor"]) for r in grow if r["scheme"] == sc)):
                pts = [(int(r["step"]), fnum(r["energy_ratio"])) for r in grow if r["scheme"] == sc and fnum(r["factor"]) == fac]
                ax.semilogy([p[0] for p in pts], [max(p[1], 1e-3) for p in pts], label="%.2f x measured" % fac)
            ax.set_title(sc, fontsize=9)
            ax.set_xlabel("step")
            ax.set_ylim(0.3, 1e30)
            ax.grid(alpha=0.3)
        axes[0].set_ylabel("E / E0")
        axes[0].legend(fontsize=7)
        md += "![energy growth](%s)\n\n" % savefig(fig, out, "stability_growth.png")
        md += ("Energy just above the measured limit (dt = 1.01, 1.05, 1.2 x it; 0.99 for reference). Growth per step "
               "of the unstable mode, fitted over the rise from E/E0 = 10 to 1e20:\n\n")
        trows = []
        for sc in schemes:
            cells = [sc]
            for fac in (1.01, 1.05, 1.2):
                pts = [(int(r["step"]), fnum(r["energy_ratio"])) for r in grow if r["scheme"] == sc and abs(fnum(r["factor"]) - fac) < 1e-9]
                seg = [(s, e) for s, e in pts if 10 < e < 1e20]
                if len(seg) >= 2:
                    rate = (math.log(seg[-1][1]) - math.log(seg[0][1])) / max(1, seg[-1][0] - seg[0][0])
                    cells.append("x%.3f/step (E > 10 at step %d)" % (math.exp(rate), seg[0][0]))
                else:
                    mx = max(e for _, e in pts) if pts else float("nan")
                    cells.append("max E/E0 %.3g" % mx)
            trows.append(cells)
        md += md_table(["scheme", "1.01 x", "1.05 x", "1.2 x"], trows) + "\n"
    jit = [r for r in read_csv(os.path.join(bench, "stability_jitter.csv")) if r.get("nodes")]
    if jit:
        md += "### Mesh quality (point-set jitter) and the stable dt (leapfrog)\n\n"
        md += md_table(["jitter", "seed", "nodes", "min radius ratio", "min dihedral (deg)", "max freq factor",
                        "repaired nodes", "element/assembled omega", "measured dt", "default dt / measured",
                        "lattice's default dt / measured"],
                       [[r["jitter"], r["seed"], r["nodes"], g(fnum(r["min_radius_ratio"])), g(fnum(r["min_dihedral_deg"])),
                         g(fnum(r["max_frequency_factor"])), r["repaired_nodes"], g(fnum(r["element_over_assembled"]), "%.3f"),
                         g(fnum(r["dt_measured_leapfrog"]), "%.4e"), g(fnum(r["default_over_measured"]), "%.3f"),
                         g(fnum(r["lattice_default_over_measured"]), "%.3f")] for r in jit])
        fig, ax = plt.subplots(figsize=(5, 3.2))
        rr = [fnum(r["min_radius_ratio"]) for r in jit]
        ax.plot(rr, [fnum(r["dt_measured_leapfrog"]) * 1e12 for r in jit], "o", label="measured stable dt")
        ax.plot(rr, [fnum(r["dt_engine_default"]) * 1e12 for r in jit], "s", mfc="none", label="engine default dt (0.9 x the mass-split bound)")
        for r in jit:
            ax.annotate("j%s" % r["jitter"], (fnum(r["min_radius_ratio"]), fnum(r["dt_measured_leapfrog"]) * 1e12), fontsize=6)
        ax.set_xlabel("min radius ratio of the mesh")
        ax.set_ylabel("dt (ps)")
        ax.grid(alpha=0.3)
        ax.legend(fontsize=7)
        md += "\n![jitter](%s)\n\n" % savefig(fig, out, "stability_jitter.png")
        bad = [r for r in jit if fnum(r["lattice_default_over_measured"]) > 1]
        md += ("A dt chosen once for the unjittered lattice (its default, 0.9 x its limit) is unstable on %s.\n\n"
               % (", ".join("jitter %s seed %s (%.2f x its limit)" % (r["jitter"], r["seed"], fnum(r["lattice_default_over_measured"]))
                            for r in bad) if bad else "none of these meshes: the mesher's sliver repair keeps every jittered mesh within the lattice's dt"))
    sl = read_csv(os.path.join(bench, "stability_sliver.csv"))
    if sl:
        md += "### Which sliver breaks the default dt\n\n"
        md += ("One interior node of the jitter-0.15 mesh pushed toward the opposite face of one of its tets (flatten = "
               "fraction of its height removed), undoing the mesher's repair by hand; the dt is the engine's default for the "
               "unperturbed mesh (a fixed dt, as a campaign with a set time.dt would use).\n\n")
        md += md_table(["flatten", "min radius ratio", "min dihedral (deg)", "max freq factor", "element omega (rad/s)",
                        "measured stable dt", "unperturbed default dt", "stable at that dt", "build_mesh refuses"],
                       [[r["flatten"], g(fnum(r["min_radius_ratio"]), "%.4f"), g(fnum(r["min_dihedral_deg"]), "%.2f"),
                         g(fnum(r["max_frequency_factor"]), "%.2f"), g(fnum(r["omega_element"]), "%.3e"),
                         g(fnum(r["dt_measured_leapfrog"]), "%.3e"), g(fnum(r["dt_engine_default_unperturbed"]), "%.3e"),
                         "yes" if r["default_dt_stable"] == "1" else "**no**", "yes" if r["engine_refuses_mesh"] == "1" else "no"]
                        for r in sl])
        first_bad = next((r for r in sl if r["default_dt_stable"] != "1"), None)
        if first_bad:
            md += ("\nThe default dt first fails at min radius ratio %.4f (max frequency factor %.2f); build_mesh's guard "
                   "(max frequency factor > 4) %s that mesh, and a scene with dt = null takes its dt from the perturbed "
                   "mesh's own mass-split bound, which stays below the measured limit (the bound >= assembled).\n\n"
                   % (fnum(first_bad["min_radius_ratio"]), fnum(first_bad["max_frequency_factor"]),
                      "refuses" if first_bad["engine_refuses_mesh"] == "1" else "would still accept"))
        else:
            md += "\nThe default dt stayed stable for every sliver tried.\n\n"
    # Fracture and contact steps.
    camp = db.campaign("crack-accuracy")
    md += "### Fracture and contact: energy injected at dt = safety x limit\n\n"
    rows = sorted([j for j in done(camp) if get(j["scene"], "time.scheme", "leapfrog") == "leapfrog"],
                  key=lambda j: (-get(j["scene"], "mesh.fine_spacing"), get(j["scene"], "time.safety")))
    if not rows:
        md += campaign_note("crack-accuracy", camp) + "\n"
    else:
        md += ("From campaign `crack-accuracy` (a cracking impact), leapfrog at each safety factor. The ledger's "
               "relative error is |kinetic + strain + fracture + contact loss + break loss + damping loss - initial| "
               "/ initial at the end (result.json energy.relative_error); the damping loss is what "
               "time.damping took (\"auto\" damps cracking leapfrog runs at 0.1 since engine 0.8.0).\n\n")
        md += md_table(["fine spacing (um)", "safety", "dt (ps)", "broken boundaries", "energy relative error",
                        "initial (J)", "fracture (J)", "break loss (J)", "contact loss (J)", "damping loss (J)"],
                       [[g(get(j["scene"], "mesh.fine_spacing") * UM), g(get(j["scene"], "time.safety")),
                         g(j["result"]["dt"] * 1e12, "%.4f"), j["result"].get("broken_facets"),
                         g(get(j["result"], "energy.relative_error"), "%.2e"), g(get(j["result"], "energy.initial"), "%.3e"),
                         g(get(j["result"], "energy.fracture"), "%.3e"), g(get(j["result"], "energy.break_loss"), "%.3e"),
                         g(get(j["result"], "energy.contact_loss"), "%.3e"),
                         g(get(j["result"], "energy.damping_loss"), "%.3e")] for j in rows]) + "\n"
        hz = done(db.campaign("hertz-accuracy"))
        lf = [j for j in hz if get(j["scene"], "time.scheme") == "leapfrog"]
        if lf:
            md += ("Without fracture (campaign `hertz-accuracy`, leapfrog, contact only), the ledger error ranges from "
                   "%.1e to %.1e over safety 0.5-1.0 and 3-0.5 um, so the sphere contact adds no measurable energy; "
                   "compare the cracking runs' errors above.\n\n"
                   % (min(abs(get(j["result"], "energy.relative_error")) for j in lf),
                      max(abs(get(j["result"], "energy.relative_error")) for j in lf)))
    return md


# ---------------------------------------------------------------------------------------------
# 2. Speed against accuracy

def scatter_pareto(ax, pts, labels, mark_default=None):
    xs = [p[0] for p in pts]
    ys = [max(p[1], 1e-7) for p in pts]
    ax.loglog(xs, ys, "o", ms=4, color="tab:blue", label="run (all listed in the table below)")
    front = pareto(list(zip(xs, ys)))
    # Only the front and the defaults are named: thirty labels on one plot cover each other.
    named = sorted(set(front) | set(mark_default or []), key=lambda i: xs[i])
    for n, i in enumerate(named):
        ax.annotate(labels[i], (xs[i], ys[i]), fontsize=7, xytext=(5, 6 if n % 2 == 0 else -11),
                    textcoords="offset points")
    fx = [xs[i] for i in front]
    fy = [ys[i] for i in front]
    ax.step(fx, fy, where="post", color="tab:red", lw=1, label="Pareto front")
    ax.plot(fx, fy, "o", ms=6, mfc="none", color="tab:red")
    if mark_default is not None:
        for n, i in enumerate(mark_default):
            ax.plot(xs[i], ys[i], "*", ms=10, color="tab:green",
                    label="project default (leapfrog, safety 0.9)" if n == 0 else None)
    ax.set_xlabel("wall time (s)")
    ax.grid(alpha=0.3, which="both")
    ax.legend(fontsize=6)
    return front


def section_speed(db, out):
    md = "## 2. Speed against accuracy\n\n### Hertz impact, fracture off\n\n"
    camp = db.campaign("hertz-accuracy")
    jobs = done(camp)
    md += campaign_note("hertz-accuracy", camp) + "\n"
    if jobs:
        keys = ["mesh.fine_spacing", "time.scheme", "time.safety"]
        labels = [run_label(j, keys) for j in jobs]
        wall = [j["result"]["wall_time"] for j in jobs]
        ferr = [abs(j["result"]["peak_force"] / j["result"]["hertz_peak_force"] - 1) for j in jobs]
        eerr = [abs(get(j["result"], "energy.relative_error")) for j in jobs]
        # The converged answer lies a little below Hertz (waves carry energy away), so also measure each
        # run against the finest one (smallest fine spacing, then smallest dt).
        ref = min(jobs, key=lambda j: (get(j["scene"], "mesh.fine_spacing"), j["result"]["dt"]))
        fref = ref["result"]["peak_force"]
        cerr = [abs(j["result"]["peak_force"] / fref - 1) for j in jobs]
        default = [i for i, j in enumerate(jobs) if get(j["scene"], "time.scheme") == "leapfrog"
                   and abs(get(j["scene"], "time.safety") - 0.9) < 1e-9]
        fronts = {}
        for name, err, title in (("hertz_force_pareto.png", ferr, "|F_peak / F_Hertz - 1|"),
                                 ("hertz_converged_pareto.png", cerr, "|F_peak / F_peak,finest - 1|"),
                                 ("hertz_energy_pareto.png", eerr, "|energy relative error|")):
            fig, ax = plt.subplots(figsize=(6, 4))
            pts = list(zip(wall, err))
            if name == "hertz_converged_pareto.png":  # the reference itself has zero change: leave it out
                keep = [i for i in range(len(jobs)) if jobs[i] is not ref]
                sub = scatter_pareto(ax, [pts[i] for i in keep], [labels[i] for i in keep],
                                     [keep.index(i) for i in default if i in keep])
                fronts[name] = [keep[i] for i in sub]
            else:
                fronts[name] = scatter_pareto(ax, pts, labels, default)
            ax.set_ylabel(title)
            ax.set_title("Hertz impact (fracture off): %s vs wall time" % title, fontsize=8)
            md += "![%s](%s)\n\n" % (title, savefig(fig, out, name))
        md += ("Labels: hN = fine spacing in um, LF/FR/PE/BL = leapfrog / Forest-Ruth / PEFRL / bilateral, sN = safety. "
               "Wall time on this 2-core machine shared with other work, 1 thread per run, so times carry noise of tens "
               "of per cent.\n\n")
        md += ("Hertz (Eq. 16) is the quasi-static bound: the converged dynamic peak lies below it (waves carry energy "
               "away), so |F/F_Hertz - 1| rewards coarse runs whose discretisation error happens to cancel that deficit; "
               "the change against the finest run is the meaningful accuracy measure. ")
        md += ("Reference for the convergence measure: %s (%d nodes, F/F_Hertz = %.4f). Wall time is the run's own "
               "wall_time (mesh, model, steps and output).\n\n" % (run_label(ref, keys), ref["result"]["nodes"],
                                                                    fref / ref["result"]["hertz_peak_force"]))
        md += md_table(["run", "nodes", "steps", "dt (ps)", "wall (s)", "F/F_Hertz", "F/F_finest", "t_c/t_c,Hertz",
                        "energy rel. error", "front: Hertz", "front: finest", "front: energy"],
                       [[labels[i], j["result"]["nodes"], j["result"]["steps"], g(j["result"]["dt"] * 1e12, "%.4f"),
                         g(wall[i], "%.2f"), g(j["result"]["peak_force"] / j["result"]["hertz_peak_force"], "%.4f"),
                         g(j["result"]["peak_force"] / fref, "%.4f"),
                         g(j["result"]["contact_time"] / j["result"]["hertz_contact_time"], "%.3f")
                         if j["result"].get("hertz_contact_time") else "–",
                         g(eerr[i], "%.2e"), "**yes**" if i in fronts["hertz_force_pareto.png"] else "",
                         "**yes**" if i in fronts["hertz_converged_pareto.png"] else "",
                         "**yes**" if i in fronts["hertz_energy_pareto.png"] else ""] for i, j in enumerate(jobs)])
        md += ("\nPareto fronts (no other run is both faster and more accurate): against Hertz: %s; against the finest "
               "run: %s; energy error: %s. The project's default is leapfrog at safety 0.9 (starred in the charts).\n\n"
               % (", ".join(labels[i] for i in fronts["hertz_force_pareto.png"]),
                  ", ".join(labels[i] for i in fronts["hertz_converged_pareto.png"]),
                  ", ".join(labels[i] for i in fronts["hertz_energy_pareto.png"])))
    md += "### One cracking impact\n\n"
    camp = db.campaign("crack-accuracy")
    jobs = done(camp)
    md += campaign_note("crack-accuracy", camp) + "\n"
    if jobs:
        ref = min(jobs, key=lambda j: (get(j["scene"], "mesh.fine_spacing"), get(j["scene"], "time.safety"),
                                       -j["result"]["wall_time"]))
        cell = 2e-6
        ref_cells = crack_cells(ref, cell)
        keys = ["mesh.fine_spacing", "time.scheme", "time.safety"]
        labels, wall, jac, area = [], [], [], []
        for j in jobs:
            if j is ref:
                continue
            labels.append(run_label(j, keys))
            wall.append(j["result"]["wall_time"])
            c = crack_cells(j, cell)
            if c is not None and ref_cells is not None and (c or ref_cells):
                jac.append(1 - len(c & ref_cells) / len(c | ref_cells))
            else:
                jac.append(float("nan"))
            ra = ref["result"].get("crack_area") or 0
            area.append(abs((j["result"].get("crack_area") or 0) - ra) / ra if ra > 0 else float("nan"))
        md += ("Reference (finest) run: %s, %d nodes, %.0f s, %s broken boundaries, crack area %.3e m^2. Crack-pattern "
               "change = Jaccard distance between the sets of %.0f um grid cells that hold a crack-surface triangle "
               "centroid (cracks.h5), and the relative difference of the broken area.\n\n"
               % (run_label(ref, keys), ref["result"]["nodes"], ref["result"]["wall_time"], ref["result"].get("broken_facets"),
                  ref["result"].get("crack_area") or 0, cell * UM))
        for name, err, title in (("crack_jaccard_pareto.png", jac, "Jaccard distance to the finest run"),
                                 ("crack_area_pareto.png", area, "|broken area / finest - 1|")):
            ok = [i for i, e in enumerate(err) if math.isfinite(e)]
            if not ok:
                md += "_No %s: crack surfaces missing._\n\n" % title
                continue
            fig, ax = plt.subplots(figsize=(6, 4))
            front = scatter_pareto(ax, [(wall[i], err[i]) for i in ok], [labels[i] for i in ok])
            ax.set_ylabel(title)
            ax.set_title("Cracking impact: %s vs wall time" % title, fontsize=8)
            md += "![%s](%s)\n\nOn the front: %s.\n\n" % (title, savefig(fig, out, name), ", ".join(labels[ok[i]] for i in front))
        md += md_table(["run", "nodes", "wall (s)", "broken", "crack area (m^2)", "Jaccard", "area diff", "morphology"],
                       [[labels[i], j["result"]["nodes"], g(wall[i], "%.1f"), j["result"].get("broken_facets"),
                         g(j["result"].get("crack_area") or 0, "%.3e"), g(jac[i], "%.3f"), g(area[i], "%.3f"),
                         morph_class(j["result"])]
                        for i, j in enumerate([x for x in jobs if x is not ref])]) + "\n"
    return md


def crack_cells(job, cell):
    if not job.get("folder"):
        return None
    path = os.path.join(job["folder"], "cracks.h5")
    if not os.path.exists(path):
        return None
    try:
        import h5py
        with h5py.File(path, "r") as f:
            pts = np.asarray(f["points"]).reshape(-1, 3)
            tri = np.asarray(f["triangles"]).reshape(-1, 3)
    except Exception:  # noqa: BLE001 - an unreadable file counts as missing
        return None
    if len(tri) == 0:
        return set()
    cen = pts[tri].mean(axis=1)
    return set(map(tuple, np.floor(cen / cell).astype(np.int64)))


def morph_class(result):
    m = (result or {}).get("morphology")
    if isinstance(m, dict):
        return m.get("class") or m.get("classification") or m.get("label") or "?"
    if isinstance(m, str):
        return m
    return "–"


def morph_flags(result):
    m = (result or {}).get("morphology")
    if not isinstance(m, dict):
        return ""
    flags = m.get("flags")
    if isinstance(flags, dict):
        return ", ".join(k for k, v in flags.items() if v is True)
    if isinstance(flags, list):
        return ", ".join(map(str, flags))
    return ", ".join(k for k, v in m.items() if v is True)


# ---------------------------------------------------------------------------------------------
# 3. Force against velocity

def hertz_force(diameter, velocity, paper):
    glass = paper["materials"]["soda_lime_glass"]
    e, nu = glass["young_modulus"], glass["poisson_ratio"]
    rho = paper["materials"]["steel_sphere"]["density"]
    r = diameter / 2
    m = rho * 4 / 3 * math.pi * r ** 3
    return (4 / 3 * e / (1 - nu ** 2) * math.sqrt(r)) ** 0.4 * (1.25 * velocity ** 2 * m) ** 0.6


def section_force_velocity(db, out, paper):
    md = "## 3. Impact force against velocity\n\n"
    camp = db.campaign("hertz-velocity")
    jobs = done(camp)
    md += campaign_note("hertz-velocity", camp) + "\n"
    quoted = paper.get("hertz_peak_force_N_quoted", {})
    fig, ax = plt.subplots(figsize=(6, 4))
    colors = {25: "tab:blue", 50: "tab:orange"}
    v = np.linspace(50, 850, 100)
    for dia in (25, 50):
        ax.plot(v, [hertz_force(dia * 1e-6, x, paper) for x in v], "-", color=colors[dia], lw=1,
                label="Hertz Eq. 16, phi %d um (computed)" % dia)
        q = quoted.get("%dum" % dia, {})
        if q:
            ax.plot([float(k) for k in q], list(q.values()), "kx" if dia == 25 else "k+", ms=7,
                    label="the study's quoted Hertz values, phi %d um" % dia)
        for frac, mk in ((False, "o"), (True, "^")):
            pts = sorted((get(j["scene"], "impactor.velocity"), j["result"]["peak_force"]) for j in jobs
                         if abs(get(j["scene"], "impactor.diameter") * UM - dia) < 0.5 and bool(get(j["scene"], "fracture.enabled")) == frac)
            if pts:
                ax.plot([p[0] for p in pts], [p[1] for p in pts], mk, color=colors[dia], mfc="none" if frac else colors[dia],
                        label="simulated peak, phi %d um, fracture %s" % (dia, "on" if frac else "off"))
    ax.set_xlabel("impact velocity V0 (m/s)")
    ax.set_ylabel("peak contact force (N)")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=6)
    md += "![force-velocity](%s)\n\n" % savefig(fig, out, "force_velocity.png")
    if jobs:
        rows = []
        for j in sorted(jobs, key=lambda j: (get(j["scene"], "impactor.diameter"), bool(get(j["scene"], "fracture.enabled")),
                                             get(j["scene"], "impactor.velocity"))):
            dia = get(j["scene"], "impactor.diameter") * UM
            vel = get(j["scene"], "impactor.velocity")
            qv = quoted.get("%dum" % round(dia), {}).get("%d" % vel)
            r = j["result"]
            glass = paper["materials"]["soda_lime_glass"]
            estar = glass["young_modulus"] / (1 - glass["poisson_ratio"] ** 2)
            a_hertz = (3 * r["hertz_peak_force"] * dia / 2e6 / (4 * estar)) ** (1 / 3)
            rows.append(["%.0f" % dia, "%.0f" % vel, "on" if get(j["scene"], "fracture.enabled") else "off", r["nodes"],
                         "%.1f / %.1f / %.1f" % (get(j["scene"], "mesh.fine_spacing") * UM, get(j["scene"], "mesh.fine_radius") * UM,
                                                 a_hertz * UM),
                         g(r["peak_force"], "%.4f"), g(r["hertz_peak_force"], "%.4f"), g(qv, "%.3f") if qv else "–",
                         g(r["peak_force"] / r["hertz_peak_force"], "%.3f"), r.get("broken_facets"), g(r["wall_time"], "%.1f")])
        md += ("Hertz contact radius a = (3 F R / 4 E*)^(1/3) at the Hertz peak is listed beside the mesh's fine spacing "
               "and fine radius: where a approaches or exceeds the fine radius the contact runs into the graded region "
               "and the simulated peak falls further below Hertz.\n\n")
        md += md_table(["phi (um)", "V0 (m/s)", "fracture", "nodes", "fine h / fine radius / a_Hertz (um)", "simulated peak (N)", "Hertz Eq. 16 (N, engine)",
                        "the study's quoted Hertz (N)", "simulated / Hertz", "broken", "wall (s)"], rows) + "\n"
    return md


# ---------------------------------------------------------------------------------------------
# 4. Table 2 and mesh dependency

def section_table2(db, out, paper):
    md = "## 4. Table 2 (reduced resolution) and mesh dependency\n\n"
    camp, name = None, None
    for n in ("table2-reduced", "table2-coarse"):
        c = db.campaign(n)
        if c is not None and done(c):
            camp, name = c, n
            break
    if camp is None:
        md += ("_Neither `table2-reduced` nor `table2-coarse` has results in this data folder; the Table 2 matrix is "
               "not shown._\n\n")
    else:
        jobs = done(camp)
        md += campaign_note(name, camp) + "\n"
        cells = {}
        for j in jobs:
            key = (round(get(j["scene"], "impactor.diameter") * UM), get(j["scene"], "impactor.edge_distance") * UM,
                   get(j["scene"], "impactor.velocity"))
            cells[key] = j
        dias = sorted(set(k[0] for k in cells))
        for dia in dias:
            ds = sorted(set(k[1] for k in cells if k[0] == dia))
            vs = sorted(set(k[2] for k in cells if k[0] == dia))
            rows = []
            for d in ds:
                row = ["%.1f" % d]
                for vv in vs:
                    j = cells.get((dia, d, vv))
                    row.append("%s%s" % (morph_class(j["result"]), (" (" + morph_flags(j["result"]) + ")") if j and morph_flags(j["result"]) else "") if j else "")
                rows.append(row)
            md += "**phi %d um** (rows d in um, columns V0 in m/s):\n\n" % dia
            md += md_table(["d \\ V0"] + ["%d" % vv for vv in vs], rows) + "\n"
            thumbs = [(d, vv, cells[(dia, d, vv)]) for d in ds for vv in vs if (dia, d, vv) in cells]
            fig, axes = plt.subplots(len(ds), len(vs), figsize=(2.0 * len(vs), 1.8 * len(ds)), squeeze=False)
            for ax in axes.flat:
                ax.axis("off")
            for d, vv, j in thumbs:
                ax = axes[ds.index(d)][vs.index(vv)]
                pic = os.path.join(j["folder"] or "", "pictures", "crack_front.png")
                if os.path.exists(pic):
                    ax.imshow(plt.imread(pic))
                ax.set_title("d%.1f V%d\n%s" % (d, vv, morph_class(j["result"])), fontsize=5)
            md += "![table2 phi%d](%s)\n\n" % (dia, savefig(fig, out, "table2_phi%d.png" % dia))
        nodes = [j["result"]["nodes"] for j in jobs]
        walls = [j["result"]["wall_time"] for j in jobs]
        md += ("Resolution: fine spacing %s um, coarse %s um; nodes %d to %d; wall time per run %.0f to %.0f s, %.0f s in "
               "all for %d runs.\n\n" % (g(get(jobs[0]["scene"], "mesh.fine_spacing") * UM),
                                        g(get(jobs[0]["scene"], "mesh.coarse_spacing") * UM), min(nodes), max(nodes),
                                        min(walls), max(walls), sum(walls), len(jobs)))
        pics = [get(j["result"], "pictures.seconds") for j in jobs]
        pics = [x for x in pics if isinstance(x, (int, float)) and math.isfinite(x)]
        if pics:
            md += ("Drawing each run's pictures (engine/scripts/render_run.py, a child process after the run) took %.0f to "
                   "%.0f s per run, %.0f s in all: %.0f %% of the simulations' own wall time.\n\n"
                   % (min(pics), max(pics), sum(pics), 100 * sum(pics) / sum(walls)))
        for note in paper.get("observed_morphology", []):
            md += "The study's observation (quoted): _%s_\n\n" % note
        # The study's phi 25 um, d = 1.0 um row in the analysis' classes (docs/morphology.md "Class" gives this
        # mapping of the study's words): the study's, not computed here.
        study = {100: ("surface or ring", {"surface", "ring"}), 200: ("cone (+ side)", {"cone"}),
                 300: ("chip", {"chip"}), 400: ("chip + radial", {"chip"}), 500: ("chip + radial", {"chip"})}
        rows, agree = [], 0
        for vv, (words, ok) in sorted(study.items()):
            j = cells.get((25, 1.0, vv))
            if j is None:
                continue
            ours = morph_class(j["result"])
            flags = morph_flags(j["result"])
            hit = ours in ok and (vv < 400 or "radial" in flags)
            agree += hit
            rows.append(["%d" % vv, words, ours + (" (" + flags + ")" if flags else ""), "yes" if hit else "**no**"])
        if rows:
            md += ("Comparison with the study for phi 25 um, d = 1.0 um (the study's words mapped to the analysis' classes "
                   "as docs/morphology.md states): %d of %d cells agree.\n\n" % (agree, len(rows)))
            md += md_table(["V0 (m/s)", "the study's morphology", "this run", "agree"], rows) + "\n"
    return md


def force_curve(job):
    rows = read_csv(os.path.join(job["folder"] or "", "force.csv"))
    t = np.array([fnum(r["time_s"]) for r in rows])
    f = np.array([fnum(r["force_smoothed_N"]) for r in rows])
    return t, f


def compare_runs(jobs, labels, out, stem, title):
    """Force-time overlay, crack thumbnails and the agreement figures of runs of one scene that differ
    only in the mesh; the last job in `jobs` is the reference (the finest or the uniform one)."""
    ref = jobs[-1]
    md = md_table(["run", "fine / coarse (um)", "nodes", "tets", "steps", "wall (s)", "peak force (N)", "F/F_Hertz",
                   "F/F_ref", "broken", "crack area (m^2)", "area/ref", "Jaccard to ref", "morphology"],
                  [[labels[i], "%s / %s" % (g(get(j["scene"], "mesh.fine_spacing") * UM), g(get(j["scene"], "mesh.coarse_spacing") * UM)),
                    j["result"]["nodes"], j["result"]["tets"], j["result"]["steps"], g(j["result"]["wall_time"], "%.1f"),
                    g(j["result"]["peak_force"], "%.4f"), g(j["result"]["peak_force"] / j["result"]["hertz_peak_force"], "%.3f"),
                    g(j["result"]["peak_force"] / ref["result"]["peak_force"], "%.3f"), j["result"].get("broken_facets"),
                    g(j["result"].get("crack_area") or 0, "%.3e"),
                    g((j["result"].get("crack_area") or 0) / ref["result"]["crack_area"], "%.2f") if ref["result"].get("crack_area") else "–",
                    g(jaccard(j, ref), "%.3f"),
                    morph_class(j["result"]) + (" (" + morph_flags(j["result"]) + ")" if morph_flags(j["result"]) else "")]
                   for i, j in enumerate(jobs)]) + "\n"
    fig, axes = plt.subplots(1, len(jobs) + 1, figsize=(4.2 * (len(jobs) + 1), 3.6), squeeze=False,
                             gridspec_kw={"width_ratios": [0.8] + [1] * len(jobs)})
    ax = axes[0][0]
    ends = []
    for j, lab in zip(jobs, labels):
        t, f = force_curve(j)
        if len(t):
            ax.plot(t * 1e9, f, lw=1, label=lab)
            loaded = np.nonzero(f > 0.02 * f.max())[0] if f.max() > 0 else []
            if len(loaded):
                ends.append(t[loaded[-1]])
    if ends:  # the contact, not the quiet time after it (nor a graze at 1 % of the peak)
        ax.set_xlim(0, 1.5e9 * max(ends))
    ax.set_xlabel("time (ns)")
    ax.set_ylabel("contact force, smoothed (N)")
    ax.legend(fontsize=6)
    ax.grid(alpha=0.3)
    for ax, j, lab in zip(axes[0][1:], jobs, labels):
        ax.axis("off")
        pic = os.path.join(j["folder"] or "", "pictures", "crack_front.png")
        if os.path.exists(pic):
            ax.imshow(plt.imread(pic))
        ax.set_title("%s: %s" % (lab, morph_class(j["result"])), fontsize=9)
    fig.suptitle(title, fontsize=10)
    md += "![%s](%s)\n\n" % (stem, savefig(fig, out, stem + ".png"))
    peaks = [j["result"]["peak_force"] for j in jobs]
    classes = [morph_class(j["result"]) for j in jobs]
    md += ("Peak force spread: %.1f %% of the reference's; morphology class %s.\n\n"
           % (100 * (max(peaks) - min(peaks)) / ref["result"]["peak_force"],
              "the same in every run (%s)" % classes[0] if len(set(classes)) == 1 else "differs: " + ", ".join(
                  "%s %s" % (lab, c) for lab, c in zip(labels, classes))))
    return md


def jaccard(a, b, cell=2e-6):
    ca, cb = crack_cells(a, cell), crack_cells(b, cell)
    if ca is None or cb is None or not (ca or cb):
        return float("nan")
    return 1 - len(ca & cb) / len(ca | cb)


def section_compression(db, out):
    md = "### Which boundaries count as in compression\n\n"
    camp = db.campaign("compression-test")
    md += campaign_note("compression-test", camp) + "\n"
    jobs = sorted(done(camp), key=lambda j: (get(j["scene"], "impactor.velocity"), get(j["scene"], "fracture.compression_test", "")))
    if not jobs:
        return md
    md += ("`fracture.compression_test`: `opening` lets a boundary break whenever its two particles move apart; "
           "`normal_stress` (the default) also refuses boundaries the stress presses shut, where the shear under "
           "the sphere alone releases more than G_c A.\n\n")
    md += md_table(["V0 (m/s)", "compression test", "nodes", "broken", "crack area (um^2)", "F/F_Hertz", "wall (s)", "morphology"],
                   [["%.0f" % get(j["scene"], "impactor.velocity"), get(j["scene"], "fracture.compression_test", "?"),
                     j["result"]["nodes"], j["result"].get("broken_facets"), g((j["result"].get("crack_area") or 0) * 1e12, "%.0f"),
                     g(j["result"]["peak_force"] / j["result"]["hertz_peak_force"], "%.3f"), g(j["result"]["wall_time"], "%.1f"),
                     morph_class(j["result"]) + (" (" + morph_flags(j["result"]) + ")" if morph_flags(j["result"]) else "")]
                    for j in jobs]) + "\n"
    fig, axes = plt.subplots(1, len(jobs), figsize=(3.6 * len(jobs), 3.2), squeeze=False)
    for ax, j in zip(axes[0], jobs):
        ax.axis("off")
        pic = os.path.join(j["folder"] or "", "pictures", "crack_front.png")
        if os.path.exists(pic):
            ax.imshow(plt.imread(pic))
        ax.set_title("V%.0f %s: %s" % (get(j["scene"], "impactor.velocity"), get(j["scene"], "fracture.compression_test", "?"),
                                        morph_class(j["result"])), fontsize=6)
    md += "![compression test](%s)\n\n" % savefig(fig, out, "compression_test.png")
    return md


def section_mesh(db, out, paper):
    md = "### Mesh dependency (the study's section 4.1)\n\n"
    study = paper.get("mesh_dependency", {})
    if study:
        md += ("The study's pair (quoted): a %.0f um sphere at %.0f m/s, d = %.0f um, uniform meshes of %s nodes "
               "(%.1f um) and %s nodes (%.1f um). `mesh-dependency-reduced` runs the same scene graded: fine spacing "
               "within 20 um of the impact, 8 um beyond.\n\n" % (study["impactor_diameter"] * UM, study["velocity"], study["d"] * UM,
                                 "{:,}".format(study["coarse"]["nodes"]), study["coarse"]["avg_nodal_distance"] * UM,
                                 "{:,}".format(study["fine"]["nodes"]), study["fine"]["avg_nodal_distance"] * UM))
    for name in ("mesh-dependency", "mesh-dependency-reduced"):
        camp = db.campaign(name)
        jobs = sorted(done(camp), key=lambda j: -get(j["scene"], "mesh.fine_spacing"))
        if camp is None and name == "mesh-dependency":
            continue  # the study's own uniform pair is for big machines; say nothing when not run
        md += campaign_note(name, camp) + "\n"
        if len(jobs) >= 2:
            md += compare_runs(jobs, ["h%.2g" % (get(j["scene"], "mesh.fine_spacing") * UM) for j in jobs], out,
                               "mesh_" + name.replace("-", "_"), "%s: force and crack pattern against fine spacing "
                               "(reference: the finest)" % name)
    camp = db.campaign("graded-vs-uniform")
    md += "### Graded versus uniform at the same fine spacing\n\n" + campaign_note("graded-vs-uniform", camp) + "\n"
    jobs = sorted(done(camp), key=lambda j: -get(j["scene"], "mesh.coarse_spacing"))
    if len(jobs) >= 2:
        labels = ["uniform" if get(j["scene"], "mesh.coarse_spacing") == get(j["scene"], "mesh.fine_spacing") else "graded"
                  for j in jobs]
        md += compare_runs(jobs, labels, out, "graded_vs_uniform", "graded against uniform (reference: uniform)")
        gr, un = jobs[0], jobs[-1]
        md += ("The graded mesh has %.1f %% of the uniform mesh's nodes and ran %.0f times faster.\n\n"
               % (100 * gr["result"]["nodes"] / un["result"]["nodes"], un["result"]["wall_time"] / gr["result"]["wall_time"]))
    return md


# ---------------------------------------------------------------------------------------------
# 5. Performance

STEP_STAGES = ("forces", "integrate", "contact", "fracture", "observe")


def concurrency(spans):
    """The most attempts that ran at once, from their start and end times."""
    events = sorted([(t0, 1) for t0, _ in spans] + [(t1, -1) for _, t1 in spans], key=lambda e: (e[0], e[1]))
    most = now = 0
    for _, d in events:
        now += d
        most = max(most, now)
    return most


def section_performance(db, out):
    md = "## 5. Performance\n\n"
    rows, allj, spans, rates = [], [], [], []
    for name in ("hertz-accuracy", "hertz-velocity", "crack-accuracy", "graded-vs-uniform", "compression-test",
                 "mesh-dependency-reduced",
                 "table2-reduced", "table2-coarse"):
        camp = db.campaign(name)
        jobs = done(camp)
        if not jobs:
            continue
        st = {}
        for j in jobs:
            for k, v in (j["result"].get("stage_seconds") or {}).items():
                st[k] = st.get(k, 0) + v
        tot = sum(st.values()) or float("nan")
        wall = sum(j["result"]["wall_time"] for j in jobs)
        ns = sum(j["result"]["nodes"] * j["result"]["steps"] for j in jobs)
        t0 = min(j["started_at"] for j in jobs if j["started_at"])
        t1 = max(j["ended_at"] for j in jobs if j["ended_at"])
        rows.append([name, len(jobs), g(wall, "%.0f"), g(t1 - t0, "%.0f"), g(ns / wall, "%.3e"),
                     g(100 * st.get("contact", 0) / tot, "%.1f"), g(100 * st.get("fracture", 0) / tot, "%.1f"),
                     g(100 * st.get("forces", 0) / tot, "%.1f"), g(100 * st.get("integrate", 0) / tot, "%.1f"),
                     g(100 * (st.get("mesh", 0)) / tot, "%.1f")])
        allj.append((name, st))
        rates.append([name] + [g(ns / st[k], "%.3g") if st.get(k) else "–" for k in STEP_STAGES])
        spans += [(j["started_at"], j["ended_at"]) for j in jobs if j["started_at"] and j["ended_at"]]
    if not rows:
        return md + "_No campaign results yet._\n\n"
    md += ("Per campaign: the sum of the runs' wall_time, the daemon's elapsed time from the first attempt's start to the "
           "last one's end (%s at a time, 1 thread each, so it adds process start, result recording and pictures), node-steps "
           "per second over all runs, and each stage's share of the summed stage_seconds.\n\n"
           % ("up to %d jobs" % concurrency(spans) if concurrency(spans) > 1 else "1 job"))
    md += md_table(["campaign", "runs", "sum of run wall (s)", "daemon elapsed (s)", "node-steps/s (all runs)", "contact %", "fracture %",
                    "forces %", "integrate %", "mesh %"], rows) + "\n"
    md += ("Node-steps per second of each stage of the time step (the campaign's summed nodes x steps over that stage's "
           "summed seconds; the whole step's rate r has 1/r = the sum of 1/r over the stages):\n\n")
    md += md_table(["campaign"] + ["%s (node-steps/s)" % k for k in STEP_STAGES], rates) + "\n"
    fig, ax = plt.subplots(figsize=(6, 2.8))
    stages = ["mesh", "forces", "integrate", "contact", "fracture", "observe", "output"]
    left = np.zeros(len(allj))
    for s in stages:
        vals = np.array([st.get(s, 0) / (sum(st.values()) or 1) for _, st in allj])
        ax.barh([n for n, _ in allj], vals, left=left, label=s)
        left += vals
    ax.set_xlabel("share of the campaign's stage time")
    ax.legend(fontsize=6, ncol=4, loc="lower center", bbox_to_anchor=(0.5, 1.0))
    md += "![stages](%s)\n\n" % savefig(fig, out, "performance_stages.png")
    return md


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--data", required=True, action="append",
                    help="daemon data folder (pdsfem.sqlite, jobs/); repeat to read several")
    here = os.path.dirname(os.path.abspath(__file__))
    root = os.path.dirname(os.path.dirname(here))
    ap.add_argument("--bench", default=os.path.join(root, "docs", "report", "data"))
    ap.add_argument("--out", default=os.path.join(root, "docs", "report"))
    ap.add_argument("--paper", default="/work/shared/reference/paper.json")
    args = ap.parse_args()
    os.makedirs(args.out, exist_ok=True)
    with open(args.paper) as f:
        paper = json.load(f)
    db = Dbs(args.data)
    md = ("# Reproducing the study: force, Table 2, speed against accuracy, stability\n\n"
          "Generated by `tools/report/make_report.py` from the daemon's database and job folders and the stability "
          "benchmark's CSV files; do not edit by hand (tools/report/README.md says how to regenerate it). Values marked "
          "\"the study's\" are quoted from %s (%s); every other number comes from a run.\n\n"
          % (os.path.basename(args.paper), paper.get("source", "")))
    if not db.ok:
        md += "_No database in %s: the campaign sections are empty._\n\n" % ", ".join(args.data)
    for part in (lambda: section_stability(args.bench, args.out, db), lambda: section_speed(db, args.out),
                 lambda: section_force_velocity(db, args.out, paper), lambda: section_table2(db, args.out, paper),
                 lambda: section_compression(db, args.out), lambda: section_mesh(db, args.out, paper),
                 lambda: section_performance(db, args.out)):
        md += part()
    with open(os.path.join(args.out, "report.md"), "w") as f:
        f.write(md)
    print(os.path.join(args.out, "report.md"))


if __name__ == "__main__":
    main()
