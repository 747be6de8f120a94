#!/usr/bin/env python3
"""The 2D discs of seeds.md study 3 against the Beverloo law: reads the archived runs of
scenes/studies/beverloo_2d.toml and writes the tables and charts of the REPORT's section
*2D discs against Beverloo*.

    /usr/bin/python3 scripts/beverloo.py [--runs DIR] [--out DIR] [--charts DIR]
        [--thickness-runs DIR]

Per run (results/beverloo_2d.csv): half-angle (deg), orifice (m), outcome, fraction
discharged, the steady flow rate W (kg/s per metre of depth: the discs are 1 m thick) and the
pulsation of the flow: the coefficient of variation of the rate over 0.05 s windows inside the
steady part (20-80 % of what left) and the strongest frequency of the rate there (Hz).

Fits (results/beverloo_2d_fit.csv), over the runs that flowed steadily with D/d >= 6:
- the 2D form W = C rho_b sqrt(g) (D - k d)^(3/2), C and k free, per half-angle;
- the exponent free, W = C rho_b sqrt(g) (D - k d)^n, one n for all angles (C and k per angle),
  with its 95 % interval from the profile of the residual (an F test);
- the study's 3D form, W = 35 rho_b sqrt(g) (D - 1.4 d)^(5/2) in g/min and cm, its value beside
  the measured rate.
rho_b = 1800 kg/m^3 throughout: 40 % voidage, as the study takes it.

Charts: W against D per half-angle with the 2D fits; W^(2/3) and W^(2/5) against D (the form
that fits is the one that comes out straight).

Replications (results/beverloo_2d_replicas.csv): at each point with more than one seed
(beverloo_2d_replicas.toml, beverloo_2d_blocking.toml) the mean steady rate, its standard
deviation over the seeds and their coefficient of variation; and the 45-degree fit's rms
residual against that scatter (a fit that is right leaves residuals no larger than the noise).

Thickness (results/beverloo_2d_thickness.csv, from beverloo_2d_thickness.toml's archive
results/beverloo_2d_thickness_runs/ if present): per setting the rate per metre of depth (kg/s
divided by the thickness), the packing height and the kinetic energy a disc at the end of
settling, as mean and standard error over the seeds.
"""
import argparse
import csv
import json
import math
import os
import sys

import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))
TOP = os.path.dirname(HERE)
D_DISC = 0.01      # m
RHO_B = 0.6 * 3000  # kg/m^3: 40 % voidage
G = 9.81           # m/s^2
MIN_RATIO = 6      # D/d of the fitted runs


def fail(msg):
    sys.exit(f"beverloo: error: {msg}")


def overrides(summary):
    out = {}
    for s in summary.get("overrides", []):
        k, _, v = s.partition("=")
        out[k.strip()] = v.strip()
    return out


def pulsation(curve_path):
    """(coefficient of variation of the rate over 0.05 s windows, strongest frequency in Hz)
    inside the 20-80 % part of the discharge curve; None where too short."""
    t, m = [], []
    with open(curve_path) as f:
        for row in csv.DictReader(f):
            t.append(float(row["time_since_open_s"]))
            m.append(float(row["mass_discharged_kg"]))
    t, m = np.array(t), np.array(m)
    if len(t) < 10 or m[-1] <= 0:
        return None, None
    keep = (m >= 0.2 * m[-1]) & (m <= 0.8 * m[-1])
    t, m = t[keep], m[keep]
    if len(t) < 12:
        return None, None
    dt = float(np.median(np.diff(t)))
    rate = np.diff(m) / np.diff(t)
    w = max(1, int(round(0.05 / dt)))
    windows = [rate[i:i + w].mean() for i in range(0, len(rate) - w + 1, w)]
    cv = float(np.std(windows) / np.mean(windows)) if len(windows) >= 3 and np.mean(windows) > 0 \
        else None
    r = rate - rate.mean()
    spec = np.abs(np.fft.rfft(r)) ** 2
    freq = np.fft.rfftfreq(len(r), dt)
    peak = float(freq[1 + int(np.argmax(spec[1:]))]) if len(spec) > 2 else None
    return cv, peak


def read_runs(runs_dir):
    rows = []
    for name in sorted(os.listdir(runs_dir)):
        d = os.path.join(runs_dir, name)
        sp = os.path.join(d, "summary.json")
        if not os.path.exists(sp):
            continue
        with open(sp) as f:
            s = json.load(f)
        o = overrides(s)
        try:
            angle = float(o["hopper.half_angle"])
            orifice = float(o["hopper.orifice"])
        except KeyError:
            fail(f"{sp}: the run's overrides name no hopper.half_angle and hopper.orifice")
        cv, peak = pulsation(os.path.join(d, "discharge.csv"))
        rows.append({"half_angle_deg": angle, "orifice_m": orifice, "seed": s.get("seed"),
                     "outcome": s["status"], "fraction": s["fraction_discharged"],
                     "flow_rate_kg_per_s_per_m": s["flow_rate_kg_per_s"], "pulsation_cv": cv,
                     "pulsation_peak_hz": peak})
    if not rows:
        fail(f"{runs_dir}: no finished runs")
    return rows


def steady(r):
    """A run whose rate is measured: it flowed (no arch before a fifth had left)."""
    return r["flow_rate_kg_per_s_per_m"] > 0 and (r["outcome"] != "blocked" or r["fraction"] >= 0.2)


def fit_fixed(D, W, n):
    """W = A (D - k d)^n: for the given n, the k (and A) of least squared error in W."""
    best = None
    for k in np.linspace(-2, min(D) / D_DISC - 0.05, 800):
        f = (D - k * D_DISC) ** n
        A = float(np.dot(W, f) / np.dot(f, f))
        sse = float(np.sum((W - A * f) ** 2))
        if best is None or sse < best[2]:
            best = (A, k, sse)
    return best


def mean_sd(v):
    m = sum(v) / len(v)
    sd = math.sqrt(sum((x - m) ** 2 for x in v) / (len(v) - 1)) if len(v) > 1 else float("nan")
    return m, sd


def replicas(rows, fits, out):
    """Points with more than one seed: the seeds' scatter of the steady rate."""
    points = {}
    for r in rows:
        if steady(r):
            points.setdefault((r["half_angle_deg"], r["orifice_m"]), []).append(
                r["flow_rate_kg_per_s_per_m"])
    reps = {k: v for k, v in sorted(points.items(), key=lambda kv: (kv[0][0], -kv[0][1]))
            if len(v) > 1}
    tmp = os.path.join(out, "beverloo_2d_replicas.csv.part")
    with open(tmp, "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(["half_angle_deg", "orifice_m", "seeds", "flow_rate_mean_kg_per_s_per_m",
                    "flow_rate_sd_kg_per_s_per_m", "cv"])
        for (ang, d), v in reps.items():
            m, sd = mean_sd(v)
            w.writerow([f"{ang:g}", f"{d:g}", len(v), f"{m:.5g}", f"{sd:.3g}", f"{sd / m:.3f}"])
    os.replace(tmp, os.path.join(out, "beverloo_2d_replicas.csv"))
    if not reps:
        return
    print("\nreplications (steady runs only):")
    print("| half-angle | orifice | seeds | W mean (kg/s per m) | sd | cv |")
    print("|---|---|---|---|---|---|")
    pooled_ss, pooled_dof = 0.0, 0
    for (ang, d), v in reps.items():
        m, sd = mean_sd(v)
        print(f"| {ang:g} | {100 * d:g} cm | {len(v)} | {m:.1f} | {sd:.2f} | {sd / m:.3f} |")
        if d / D_DISC >= MIN_RATIO - 1e-9 and ang in fits:
            pooled_ss += sum((x - m) ** 2 for x in v)
            pooled_dof += len(v) - 1
    for ang, fi in fits.items():
        if pooled_dof and any(a == ang for a, _ in reps):
            rms = math.sqrt(fi["sse"] / fi["n_points"])
            sd = math.sqrt(pooled_ss / pooled_dof)
            print(f"half-angle {ang:g}: fit rms residual {rms:.2f} kg/s per m over "
                  f"{fi['n_points']} runs; the seeds' pooled sd at D/d >= {MIN_RATIO}: "
                  f"{sd:.2f} ({pooled_dof} dof)")


def thickness(runs_dir, out):
    if not os.path.isdir(runs_dir):
        return
    groups = {}
    for name in sorted(os.listdir(runs_dir)):
        sp = os.path.join(runs_dir, name, "summary.json")
        if not os.path.exists(sp):
            continue
        with open(sp) as f:
            s = json.load(f)
        o = overrides(s)
        t = float(o.get("particles.disc.thickness", 1.0))
        label = name.rsplit("_seed", 1)[0]
        with open(os.path.join(runs_dir, name, "cpu_time_s")) as f:
            cpu = float(f.read())
        groups.setdefault(label, []).append({
            "t": t, "w": s["flow_rate_kg_per_s"] / t, "h": s["packing_height_m"],
            "ke": s["settle_kinetic_energy_per_particle_J"], "cpu": cpu,
            "ke_limit": float(o.get("settle.ke_per_particle", 1e-5))})
    if not groups:
        return
    tmp = os.path.join(out, "beverloo_2d_thickness.csv.part")
    print("\nthickness (flat bottom, 10 cm):")
    print("| discs | settled to | seeds | W (kg/s per m of depth) | packing height (m) | "
          "KE a disc at the end of settle (J) | CPU s a run |")
    print("|---|---|---|---|---|---|---|")
    with open(tmp, "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(["setting", "thickness_m", "settle_ke_per_particle_J", "seeds",
                    "flow_rate_kg_per_s_per_m", "flow_rate_sem", "packing_height_m",
                    "packing_height_sem_m", "settle_ke_mean_J", "cpu_time_mean_s"])
        for label, v in sorted(groups.items(), key=lambda kv: -kv[1][0]["t"]):
            wm, wsd = mean_sd([x["w"] for x in v])
            hm, hsd = mean_sd([x["h"] for x in v])
            ke = sum(x["ke"] for x in v) / len(v)
            cpu = sum(x["cpu"] for x in v) / len(v)
            n = len(v)
            w.writerow([label, f"{v[0]['t']:g}", f"{v[0]['ke_limit']:g}", n, f"{wm:.5g}",
                        f"{wsd / math.sqrt(n):.3g}", f"{hm:.5g}", f"{hsd / math.sqrt(n):.3g}",
                        f"{ke:.3g}", f"{cpu:.0f}"])
            print(f"| {v[0]['t']:g} m | {v[0]['ke_limit']:g} J | {n} | {wm:.1f} +- "
                  f"{wsd / math.sqrt(n):.1f} | {hm:.4f} +- {hsd / math.sqrt(n):.4f} | {ke:.2g} | "
                  f"{cpu:.0f} |")
    os.replace(tmp, os.path.join(out, "beverloo_2d_thickness.csv"))


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--runs", default=os.path.join(TOP, "scenes/studies/results/beverloo_2d_runs"))
    ap.add_argument("--out", default=os.path.join(TOP, "scenes/studies/results"))
    ap.add_argument("--charts", default=os.path.join(TOP, "scenes/studies/charts"))
    ap.add_argument("--thickness-runs", default=os.path.join(
        TOP, "scenes/studies/results/beverloo_2d_thickness_runs"))
    a = ap.parse_args()
    rows = read_runs(a.runs)
    rows.sort(key=lambda r: (r["half_angle_deg"], -r["orifice_m"]))
    os.makedirs(a.out, exist_ok=True)
    tmp = os.path.join(a.out, "beverloo_2d.csv.part")
    with open(tmp, "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(["half_angle_deg", "orifice_m", "seed", "outcome", "fraction_discharged",
                    "flow_rate_kg_per_s_per_m", "pulsation_cv", "pulsation_peak_hz"])
        for r in rows:
            w.writerow([f"{r['half_angle_deg']:g}", f"{r['orifice_m']:g}", r["seed"], r["outcome"],
                        f"{r['fraction']:.4f}", f"{r['flow_rate_kg_per_s_per_m']:.5g}",
                        "" if r["pulsation_cv"] is None else f"{r['pulsation_cv']:.3f}",
                        "" if r["pulsation_peak_hz"] is None else f"{r['pulsation_peak_hz']:.3g}"])
    os.replace(tmp, os.path.join(a.out, "beverloo_2d.csv"))

    scale = RHO_B * math.sqrt(G)
    angles = sorted({r["half_angle_deg"] for r in rows})
    fits = {}
    for ang in angles:
        pts = [r for r in rows if r["half_angle_deg"] == ang and steady(r)
               and r["orifice_m"] / D_DISC >= MIN_RATIO - 1e-9]
        if len(pts) < 3:
            continue
        D = np.array([r["orifice_m"] for r in pts])
        W = np.array([r["flow_rate_kg_per_s_per_m"] for r in pts])
        A, k, sse = fit_fixed(D, W, 1.5)
        fits[ang] = {"D": D, "W": W, "C": A / scale, "k": k, "sse": sse, "n_points": len(pts)}
    # One exponent for every angle: the profile of the pooled residual over n.
    ns = np.linspace(0.8, 3.2, 121)
    prof = []
    for n in ns:
        prof.append(sum(fit_fixed(f["D"], f["W"], n)[2] for f in fits.values()))
    prof = np.array(prof)
    npts = sum(f["n_points"] for f in fits.values())
    params = 2 * len(fits) + 1
    n_best = float(ns[int(np.argmin(prof))]) if fits else float("nan")
    interval = (float("nan"), float("nan"))
    if fits and npts > params:
        from_f = {1: 161.4, 2: 18.51, 3: 10.13, 4: 7.71, 5: 6.61, 6: 5.99, 7: 5.59, 8: 5.32,
                  9: 5.12, 10: 4.96, 12: 4.75, 15: 4.54, 20: 4.35, 30: 4.17}
        dof = npts - params
        fcrit = from_f[max(k for k in from_f if k <= dof)]  # F(1, dof) at 95 %, rounded up
        limit = prof.min() * (1 + fcrit / dof)
        inside = ns[prof <= limit]
        interval = (float(inside.min()), float(inside.max()))
    tmp = os.path.join(a.out, "beverloo_2d_fit.csv.part")
    with open(tmp, "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(["half_angle_deg", "points", "C_2d", "k_2d", "rms_residual_kg_per_s_per_m",
                    "n_free", "n_low", "n_high", "C_at_n_free", "k_at_n_free"])
        for ang, fi in fits.items():
            A, k, sse = fit_fixed(fi["D"], fi["W"], n_best)
            w.writerow([f"{ang:g}", fi["n_points"], f"{fi['C']:.4f}", f"{fi['k']:.3f}",
                        f"{math.sqrt(fi['sse'] / fi['n_points']):.4g}", f"{n_best:.3f}",
                        f"{interval[0]:.3f}", f"{interval[1]:.3f}", f"{A / scale:.4g}", f"{k:.3f}"])
    os.replace(tmp, os.path.join(a.out, "beverloo_2d_fit.csv"))

    print(f"{len(rows)} runs; {npts} fitted (D/d >= {MIN_RATIO}, steady flow)")
    print(f"{'half-angle':>10} {'C (2D)':>8} {'k (2D)':>7}")
    for ang, fi in fits.items():
        print(f"{ang:10g} {fi['C']:8.3f} {fi['k']:7.2f}")
    print(f"exponent free: n = {n_best:.2f}, 95 % interval [{interval[0]:.2f}, {interval[1]:.2f}]")
    replicas(rows, fits, a.out)
    thickness(a.thickness_runs, a.out)
    print("the study's 3D form (g/min, cm; rho_b 1.8 g/cm^3) against the measured rate per metre:")
    for r in rows:
        if r["half_angle_deg"] != 90 or not steady(r):
            continue
        Dcm = 100 * r["orifice_m"]
        pred = 35 * 1.8 * math.sqrt(981) * max(Dcm - 1.4, 0) ** 2.5 / 60000  # kg/s
        print(f"  D = {Dcm:5.1f} cm: 3D form {pred:8.3f} kg/s, measured "
              f"{r['flow_rate_kg_per_s_per_m']:8.2f} kg/s per m of depth")

    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    os.makedirs(a.charts, exist_ok=True)
    colours = plt.rcParams["axes.prop_cycle"].by_key()["color"]
    fig, ax = plt.subplots(figsize=(7.5, 5))
    for i, ang in enumerate(angles):
        c = colours[i % len(colours)]
        ok = [r for r in rows if r["half_angle_deg"] == ang and steady(r)]
        bad = [r for r in rows if r["half_angle_deg"] == ang and not steady(r)]
        ax.plot([100 * r["orifice_m"] for r in ok], [r["flow_rate_kg_per_s_per_m"] for r in ok],
                "o", color=c, label=f"half-angle {ang:g} deg ({2 * ang:g} included)")
        ax.plot([100 * r["orifice_m"] for r in bad], [0] * len(bad), "x", color=c)
        if ang in fits:
            fi = fits[ang]
            Ds = np.linspace(max(fi["k"] * D_DISC, 0.03), 0.2, 100)
            ax.plot(100 * Ds, fi["C"] * scale * (Ds - fi["k"] * D_DISC) ** 1.5, "-", color=c,
                    lw=1)
    ax.set_xlabel("orifice D (cm)")
    ax.set_ylabel("flow rate W (kg/s per m of depth)")
    ax.set_title("2D discs (study 3): flow rate against orifice; lines: W = C rho_b sqrt(g) "
                 "(D - k d)^1.5", fontsize=9)
    ax.legend(fontsize=8)
    ax.text(0.01, -0.16, "x: blocked before a fifth had left (no rate). Fits over D/d >= 6. "
            "rho_b = 1800 kg/m^3 (40 % voidage).", transform=ax.transAxes, fontsize=7)
    fig.tight_layout()
    fig.savefig(os.path.join(a.charts, "beverloo_2d_rate.png"), dpi=110)
    plt.close(fig)
    fig, axes = plt.subplots(1, 2, figsize=(10, 4.2))
    for ax, p, name in ((axes[0], 2 / 3, "W^(2/3), (kg/s/m)^(2/3): straight if the 2D form holds"),
                        (axes[1], 2 / 5, "W^(2/5), (kg/s/m)^(2/5): straight if the 3D form holds")):
        for i, ang in enumerate(angles):
            ok = [r for r in rows if r["half_angle_deg"] == ang and steady(r)]
            ax.plot([100 * r["orifice_m"] for r in ok],
                    [r["flow_rate_kg_per_s_per_m"] ** p for r in ok], "o-",
                    color=colours[i % len(colours)], label=f"{ang:g} deg", lw=0.8)
        ax.set_xlabel("orifice D (cm)")
        ax.set_ylabel(name, fontsize=8)
        ax.set_xlim(left=0)
        ax.set_ylim(bottom=0)
        ax.legend(fontsize=7, title="half-angle", title_fontsize=7)
    fig.suptitle("Which form straightens the data: W^(2/3) or W^(2/5) against D", fontsize=10)
    fig.tight_layout()
    fig.savefig(os.path.join(a.charts, "beverloo_2d_linearized.png"), dpi=110)
    plt.close(fig)


if __name__ == "__main__":
    main()
