#!/usr/bin/python3
"""Nucleation sites of probe_nucleation runs (tests/bench/probe_nucleation.cpp) against Hertz.

  analyse_nucleation.py [--fig FIG.png] LABEL=RUNDIR (split at the last =) ...

Per run: nucleation shares per region (rim / under the contact / chipping wall / other) and time
window (loading to max penetration, unloading to separation, after separation); sigma_1 / sigma_3 of
the nucleating boundaries' tets (pre-break, GPa) against Huber's Hertz field at the site (a from the
sphere's penetration, a = sqrt(R pen), p0 = 2 E* a / (pi R)); and the particle-scale oscillation of
the surface tets under the sphere (zig-zag share of sigma_yy step to step, sigma_1 > 0 there).
Regions use a(t) while in contact and the largest a after separation. Depth = Y - y.
"""
import json
import sys

import numpy as np

DEPTH_SHALLOW = 2e-6  # m
WALL_BAND = 2e-6  # m from z = Z
ISOLATED = 2e-6  # m: a nucleation farther than this from every earlier break starts a new crack


def huber(r, z, a, p0, nu):
    """Johnson (1985) eq. 3.44: sigma_r, sigma_theta, sigma_z, tau_rz (Pa) at radius r, depth z > 0."""
    r = np.maximum(np.asarray(r, float), 1e-3 * a)
    z = np.maximum(np.asarray(z, float), 1e-4 * a)
    q = r * r + z * z - a * a
    u = 0.5 * (q + np.sqrt(q * q + 4 * a * a * z * z))
    su = np.sqrt(u)
    zu = z / su
    k = (1 - 2 * nu) / 3 * (a * a / (r * r)) * (1 - zu**3)
    at = (1 + nu) * (su / a) * np.arctan(a / su)
    sr = k + zu**3 * a * a * u / (u * u + a * a * z * z) + zu * (u * (1 - nu) / (a * a + u) + at - 2)
    st = -k + zu * (2 * nu + u * (1 - nu) / (a * a + u) - at)
    sz = -(zu**3) * a * a * u / (u * u + a * a * z * z)
    trz = -(r * z * z / (u * u + a * a * z * z)) * (a * a * su / (a * a + u))
    return p0 * sr, p0 * st, p0 * sz, p0 * trz


def huber_principal(r, z, a, p0, nu):
    sr, st, sz, trz = huber(r, z, a, p0, nu)
    m = 0.5 * (sr + sz)
    h = np.sqrt(0.25 * (sr - sz) ** 2 + trz**2)
    s = np.stack([m + h, m - h, st])
    return s.max(0), s.min(0)


def check_huber():
    nu, a, p0 = 0.23, 1.0, 1.0
    sr, _, _, _ = huber(1.5, 1e-9, a, p0, nu)  # surface outside: (1-2nu)/3 (a/r)^2
    assert abs(sr - (1 - 2 * nu) / 3 / 2.25) < 1e-4, sr
    z = 0.7
    sr, _, sz, _ = huber(1e-4, z, a, p0, nu)  # axis
    ref = -(1 + nu) * (1 - z * np.arctan(1 / z)) + 0.5 / (1 + z * z)
    assert abs(sr - ref) < 1e-4 and abs(sz + 1 / (1 + z * z)) < 1e-6, (sr, ref, sz)


def load(run):
    s = json.load(open(f"{run}/summary.json"))
    b = np.genfromtxt(f"{run}/breaks.csv", delimiter=",", names=True)
    st = np.genfromtxt(f"{run}/steps.csv", delimiter=",", names=True)
    mon = np.genfromtxt(f"{run}/monitor.csv", delimiter=",", names=True)
    series = np.fromfile(f"{run}/monitor.f32", dtype=np.float32).reshape(len(st), len(mon), 3)
    return s, b, st, mon, series


def analyse(label, run):
    s, b, st, mon, series = load(run)
    R, nu, E = s["radius"], s["poisson_ratio"], s["young_modulus"]
    Es = E / (1 - nu * nu)
    Z = s["box"][2]
    t_peak = st["time"][np.argmax(st["penetration"])]
    a_max = st["a"].max()
    t_sep = s["separation_time"]
    nuc = np.where(b["front"] == 0)[0]
    xyz = np.stack([b["x"], b["y"], b["z"]], 1)
    # Distance from each nucleation to the nearest boundary broken before it (log order).
    dmin = np.array([np.sqrt(((xyz[:i] - xyz[i]) ** 2).sum(1)).min() if i else np.inf for i in nuc])
    n = b[nuc]
    isolated = dmin > ISOLATED
    a_ref = np.where(n["a"] > 0, n["a"], a_max)
    r, depth, wall = n["r"], n["depth"], Z - n["z"]
    under = r < a_ref
    rim = (~under) & (r < 1.5 * a_ref) & (depth <= DEPTH_SHALLOW)
    near_wall = wall <= WALL_BAND
    regions = {
        "rim a<=r<1.5a, depth<=2um": rim,
        "under r<a, depth<=2um": under & (depth <= DEPTH_SHALLOW),
        "under r<a, depth>2um": under & (depth > DEPTH_SHALLOW),
        "wall band (z>=Z-2um), other": near_wall & ~rim & ~under,
        "elsewhere": ~near_wall & ~rim & ~under,
    }
    sep = t_sep if t_sep > 0 else np.inf
    windows = {
        "load": n["time"] <= t_peak,
        "unload": (n["time"] > t_peak) & (n["time"] <= sep),
        "after sep": n["time"] > sep,
    }
    # Hertz at the site: a(t) in contact; p0 = 2 E* a / (pi R).
    a_h = n["a"]
    p0 = 2 * Es * a_h / (np.pi * R)
    h1 = np.full(len(n), np.nan)
    h3 = np.full(len(n), np.nan)
    ok = a_h > 0
    h1[ok], h3[ok] = huber_principal(r[ok], np.maximum(depth[ok], 0.25e-6), a_h[ok], p0[ok], nu)
    print(f"\n=== {label} ({run}): {s['contact_model']}, d = {(Z - s['impact_point'][2]) * 1e6:.0f} um")
    print(f"breaks {s['breaks']}, nucleations {len(n)} ({len(n) / max(1, s['breaks']):.0%}); first contact "
          f"{s['first_contact_time'] * 1e9:.2f} ns, max pen {st['penetration'].max() * 1e6:.2f} um at "
          f"{t_peak * 1e9:.1f} ns, a_max {a_max * 1e6:.2f} um, separation {t_sep * 1e9:.1f} ns, F_peak "
          f"{s['force_peak']:.2f} N (raw per-step); first nucleation {n['time'].min() * 1e9:.2f} ns")
    print(f"distance to the nearest earlier break (um): median {np.median(dmin[np.isfinite(dmin)]) * 1e6:.2f}, "
          f"<= 2 um {np.mean(dmin <= ISOLATED):.0%}; isolated (> 2 um) {int(isolated.sum())}")
    hdr = f"{'region':32s}" + "".join(f"{w:>11s}" for w in windows) + f"{'all':>11s}{'share':>7s}{'isolated':>9s}"
    print(hdr)
    rows = {}
    for rn, rm in regions.items():
        cnt = [int((rm & wm).sum()) for wm in windows.values()]
        rows[rn] = cnt + [int(rm.sum())]
        print(f"{rn:32s}" + "".join(f"{c:11d}" for c in cnt) + f"{int(rm.sum()):11d}{rm.mean():7.0%}{int((rm & isolated).sum()):9d}")
    for rn, rm in regions.items():
        j = rm & isolated
        if j.any():
            print(f"    isolated in {rn:28s}: n {int(j.sum()):3d}, t {n['time'][j].min() * 1e9:5.1f}-{n['time'][j].max() * 1e9:5.1f} "
                  f"ns (load/unload/after {int((j & windows['load']).sum())}/{int((j & windows['unload']).sum())}/"
                  f"{int((j & windows['after sep']).sum())}), r/a med {np.median(r[j] / a_ref[j]):.2f}, depth med "
                  f"{np.median(depth[j]) * 1e6:.2f} um, s1max med {np.median(n['s1_max'][j]) * 1e-9:.2f}, s3min med "
                  f"{np.median(n['s3_min'][j]) * 1e-9:.2f} GPa, Hertz s1 med {np.nanmedian(h1[j]) * 1e-9 if np.isfinite(h1[j]).any() else np.nan:.2f} GPa")
    print(f"{'(any region) within 2um of wall':32s}" + "".join(f"{int((near_wall & w).sum()):11d}"
          for w in windows.values()) + f"{int(near_wall.sum()):11d}{near_wall.mean():7.0%}")
    print(f"{'all':32s}" + "".join(f"{int(w.sum()):11d}" for w in windows.values()) + f"{len(n):11d}")
    G = 1e-9
    print("stress at nucleating boundaries (GPa; median [10%, 90%]); Hertz = Huber at (r, max(depth,0.25um)), a(t)")
    for rn, rm in regions.items():
        if rm.sum() == 0:
            continue
        def q(x):
            x = x[np.isfinite(x)]
            return "   n/a" if len(x) == 0 else f"{np.median(x) * G:6.2f} [{np.percentile(x, 10) * G:6.2f},{np.percentile(x, 90) * G:6.2f}]"
        hpos = np.isfinite(h1[rm]) & (h1[rm] > 0)
        print(f"  {rn:30s} n={int(rm.sum()):5d} sig_n {q(n['sigma_n_avg'][rm])} s1max {q(n['s1_max'][rm])} "
              f"s3min {q(n['s3_min'][rm])} avg-tensor s1 {q(n['avg_s1'][rm])} s3 {q(n['avg_s3'][rm])} | Hertz s1 "
              f"{q(h1[rm])} s3 {q(h3[rm])}, Hertz s1>1.2GPa {np.mean(h1[rm][np.isfinite(h1[rm])] > 1.2e9) if np.isfinite(h1[rm]).any() else np.nan:.0%}"
              f" Hertz s1>0 {hpos.sum()}/{np.isfinite(h1[rm]).sum()}")

    # Oscillation of the monitored surface tets (a corner on y = Y) under the sphere.
    a_t = st["a"]
    mr = mon["r"]
    syy = series[:, :, 2].astype(float)
    s1 = series[:, :, 0].astype(float)
    inside = mr[None, :] < 0.8 * a_t[:, None]
    ring = (mr[None, :] >= a_t[:, None]) & (mr[None, :] < 1.5 * a_t[:, None])
    d1 = syy[1:-1] - syy[:-2]
    d2 = syy[2:] - syy[1:-1]
    zig = (d1 * d2 < 0)
    hf = np.abs(syy[2:] - 2 * syy[1:-1] + syy[:-2]) / 4
    ins = inside[1:-1]
    rng = ring[1:-1]
    far = (mr[None, :] > 1.5 * a_t[:, None])[1:-1] & (a_t[1:-1, None] > 0)
    ratio = hf[ins].mean() / max(1.0, np.abs(syy[1:-1][ins]).mean()) if ins.any() else np.nan
    # Hertz sigma_1 of those tets (centroid depth ~ spacing/4) for comparison
    print("surface tets (a corner on y = Y), per tet-step:")
    for nm, msk in [("under r<0.8a", ins), ("rim a..1.5a", rng), ("outside r>1.5a", far)]:
        if msk.sum() == 0:
            continue
        print(f"  {nm:16s} tet-steps {int(msk.sum()):7d}: zig-zag share of syy {zig[msk].mean():.2f}; "
              f"|2nd diff|/4 of syy {np.median(hf[msk]) * G:.3f} GPa (median), |syy| {np.median(np.abs(syy[1:-1][msk])) * G:.2f}; "
              f"s1>0 {np.mean(s1[1:-1][msk] > 0):.2f}, s1>1.2GPa {np.mean(s1[1:-1][msk] > 1.2e9):.3f}, "
              f"s1 median {np.median(s1[1:-1][msk]) * G:.2f} 99% {np.percentile(s1[1:-1][msk], 99) * G:.2f} GPa")
    incontact = st["contacts"] > 0
    c = st["contacts"][incontact]
    f = st["force"][incontact]
    dc = np.diff(c)
    print(f"contact exchanges per step (in contact): mean {c.mean():.1f}, std {c.std():.1f}, zig-zag share "
          f"{np.mean(dc[1:] * dc[:-1] < 0):.2f}; raw force std/mean {f.std() / f.mean():.2f}; steps with 0 "
          f"exchanges between first and last contact {int((st['contacts'][(st['time'] >= s['first_contact_time']) & (st['time'] <= s['last_contact_time'])] == 0).sum())}")
    sm = st["surf_in_a"] > 3
    print(f"surface particles r<a: vy std / |sphere vy| median {np.median(st['surf_vy_std'][sm] / np.maximum(1, np.abs(st['sphere_vy'][sm]))):.2f}, "
          f"|mean vy - sphere vy| / |sphere vy| median "
          f"{np.median(np.abs(st['surf_vy_mean'][sm] - st['sphere_vy'][sm]) / np.maximum(1, np.abs(st['sphere_vy'][sm]))):.2f}")
    print(f"max s1 of surface tets under contact (r<a, per step) median {np.median(st['s1max_under'][st['a'] > 1e-6]) * G:.2f} GPa;"
          f" rim {np.median(st['s1max_rim'][st['a'] > 1e-6]) * G:.2f} GPa; Hertz rim (1-2nu)/3 p0 at a_max "
          f"{(1 - 2 * nu) / 3 * 2 * Es * a_max / (np.pi * R) * G:.2f} GPa")
    return dict(n=n, iso=isolated, a_max=a_max, t_sep=t_sep, Z=Z, P=s["impact_point"], box=s["box"], label=label)


def figure(res, path):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    fig, ax = plt.subplots(len(res), 3, figsize=(16, 4.6 * len(res)), squeeze=False, layout="constrained")
    for i, d in enumerate(res):
        n, P, Z, am = d["n"], d["P"], d["Z"], d["a_max"]
        t = n["time"] * 1e9
        kw = dict(c=t, s=6, cmap="viridis", vmin=0, vmax=60)
        um = 1e6
        # y-z (section through the load axis), depth down
        a0 = ax[i, 0]
        sc = a0.scatter((n["z"] - P[2]) * um, -n["depth"] * um, **kw)
        a0.axvline((Z - P[2]) * um, color="k", lw=2)
        a0.text((Z - P[2]) * um, -13, "wall z=Z ", ha="right", va="bottom")
        a0.plot([-am * um, am * um], [0, 0], color="r", lw=4, label=f"contact 2a_max ({2 * am * um:.1f} um)")
        a0.set_xlabel("z - z_load (um)"); a0.set_ylabel("-(depth) = y - Y (um)")
        a0.set_xlim(-20, max(5, (Z - P[2]) * um + 2)); a0.set_ylim(-14, 1)
        a0.set_title(f"{d['label']}: y-z view (all x)"); a0.legend(loc="lower left", fontsize=8)
        # x-y
        a1 = ax[i, 1]
        a1.scatter((n["x"] - P[0]) * um, -n["depth"] * um, **kw)
        a1.plot([-am * um, am * um], [0, 0], color="r", lw=4)
        a1.set_xlabel("x - x_load (um)"); a1.set_ylabel("y - Y (um)"); a1.set_xlim(-20, 20); a1.set_ylim(-14, 1)
        a1.set_title("x-y view (all z)")
        # top view x-z, shallow ones
        a2 = ax[i, 2]
        sh = n["depth"] <= DEPTH_SHALLOW
        kw2 = dict(kw, c=t[sh])
        a2.scatter((n["x"][sh] - P[0]) * um, (n["z"][sh] - P[2]) * um, **kw2)
        iso = d["iso"]
        for a_, xx, yy in [(a0, n["z"] - P[2], -n["depth"]), (a1, n["x"] - P[0], -n["depth"]),
                           (a2, n["x"] - P[0], n["z"] - P[2])]:
            m_ = iso & (sh if a_ is a2 else True)
            a_.scatter(xx[m_] * um, yy[m_] * um, s=90, facecolors="none", edgecolors="m", lw=1.5,
                       label="isolated (> 2 um from any earlier break)")
        th = np.linspace(0, 2 * np.pi, 200)
        a2.plot(am * um * np.cos(th), am * um * np.sin(th), "r-", lw=1.5, label="r = a_max")
        a2.plot(1.5 * am * um * np.cos(th), 1.5 * am * um * np.sin(th), "r--", lw=1, label="r = 1.5 a_max")
        a2.axhline((Z - P[2]) * um, color="k", lw=2)
        a2.set_aspect("equal"); a2.set_xlim(-20, 20); a2.set_ylim(-20, max(5, (Z - P[2]) * um + 2))
        a2.set_xlabel("x - x_load (um)"); a2.set_ylabel("z - z_load (um)")
        a2.set_title("top view x-z (depth <= 2 um); wall = black line"); a2.legend(loc="lower left", fontsize=8)
        fig.colorbar(sc, ax=ax[i, :].tolist(), label="time of nucleation (ns)", shrink=0.9)
    fig.savefig(path, dpi=110)


def main():
    args = sys.argv[1:]
    fig = None
    if args and args[0] == "--fig":
        fig, args = args[1], args[2:]
    check_huber()
    res = [analyse(*a.rsplit("=", 1)) for a in args]
    if fig:
        figure(res, fig)


if __name__ == "__main__":
    main()
