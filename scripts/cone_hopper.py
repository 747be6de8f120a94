#!/usr/bin/python3
"""What seeds.md study 4 reported, measured on a run of scenes/cone_hopper_spheres.toml: the
mass flow rate, the distributions of particle diameter and of velocity over time during the
discharge (of the particles leaving and of those still in the hopper), the velocities at
the exit zone, and whether the flow is mass flow or funnel flow.

    scripts/cone_hopper.py RUN_DIR --out PREFIX [--windows 4] [--label TEXT] [--charts DIR]
    scripts/cone_hopper.py --study SPEC.toml --out PREFIX [--charts DIR]

With --study (scenes/studies/cone_hopper_modulus.toml or _tessellation.toml): the runs in the
study's archive (summary.json, cpu_time_s, bodies.csv), per setting over its seeds: the flow
rate (mean and standard error), the mean diameter of the particles leaving in each quarter
of those that left, their mean speed crossing the orifice plane, the blocked runs, and the
CPU time and steps; each against the reference setting where its runs are done, with a
verdict (within 2 % of it, more than 2 % off, or not shown: two one-sided tests at 5 %)
and the recommendation: the cheapest setting shown within 2 %, or none. A run's flow rate
counts only if at least `min_particles_out` particles (the spec's key, default 20) left
before it ended: a run that blocked after a handful has no rate (the 20-80 % slope of five
points is not one); the csv's `flow_runs` says how many rates each mean has. Writes
PREFIX.csv and PREFIX.png (the flow rate's difference from the reference against CPU time).

RUN_DIR is a `facet run` output folder of the scene (summary.json, discharge.csv,
bodies.csv, and snapshots/ for the in-hopper measures: the scene's snapshot_interval).
Writes PREFIX.csv (one row per time window), PREFIX_summary.json, and the charts
PREFIX_diameters.png, PREFIX_velocities.png (in DIR with --charts).

Time windows: the discharge from opening to the last particle out, cut into --windows
parts of equal time. In each:
  leaving      the particles that crossed the orifice plane in it (bodies.csv: their
               diameters, and their velocities as they crossed it)
  in hopper    the particles above the orifice plane in the snapshots taken in it (their
               diameters; their speeds)
  exit zone    the particles of those snapshots within one orifice diameter above the
               orifice, inside the cone (their speeds)
Mass or funnel flow, two indicators, both taken in the snapshots from 30 to 70 % of the time
from opening to the last particle out (the flowing part, also of a run that blocked): the wall band's mean speed (centres within 1.5 mean diameters of the cone's
surface) against the axis band's (within 1.5 mean diameters of the axis), at the same
heights; and the stagnant share, the particles in the hopper slower than 5 % of the axis
band's mean speed. Mass flow: every particle moves, the wall band too (called mass flow
here when the wall band moves at a fifth of the axis band's speed or more); funnel flow: a
channel over the orifice, the wall band nearly at rest. Also the order of
leaving: the rank correlation of the height at opening with the time out (mass flow comes
down in layers: close to 1).
(Debian's /usr/bin/python3 with python3-numpy and python3-matplotlib.)"""
import argparse
import csv
import glob
import json
import math
import os
import re
import sys
import tomllib

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import matplotlib.ticker  # noqa: E402
import numpy as np  # noqa: E402

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from velocity_field import read_snapshot  # noqa: E402

# The hopper of the scene (scripts/cone_hopper_mesh.py): orifice, inner diameter, half-angle.
ORIFICE, DIAMETER, HALF_ANGLE = 0.04, 0.17, math.radians(30)
CONE_TOP = (DIAMETER - ORIFICE) / 2 / math.tan(HALF_ANGLE)


def fail(msg):
    sys.exit(f"cone_hopper: error: {msg}")


def wall_radius(z):
    """The hopper's inner radius at height z (m)."""
    return np.where(z < CONE_TOP, ORIFICE / 2 + z * math.tan(HALF_ANGLE), DIAMETER / 2)


def read_bodies(run):
    path = os.path.join(run, "bodies.csv")
    if not os.path.exists(path):
        fail(f"{path}: missing (a run of facet older than bodies.csv?)")
    with open(path) as f:
        rows = list(csv.DictReader(f))
    num = lambda r, k: float(r[k]) if r[k] != "" else math.nan  # noqa: E731
    return {
        "body": np.array([int(r["body"]) for r in rows]),
        "d": np.array([float(r["equivalent_diameter_m"]) for r in rows]),
        "z0": np.array([num(r, "z_at_open_m") for r in rows]),
        "t": np.array([num(r, "crossed_orifice_s") for r in rows]),
        "v": np.array([[num(r, k) for k in ("vx_crossing_m_s", "vy_crossing_m_s",
                                            "vz_crossing_m_s")] for r in rows]),
    }


def rank(a):
    r = np.empty(len(a))
    r[np.argsort(a, kind="stable")] = np.arange(len(a))
    return r


def slug(text):
    return re.sub(r"[^A-Za-z0-9]+", "_", text).strip("_")


def mean_se(vals):
    vals = [v for v in vals if v is not None and math.isfinite(v)]
    if not vals:
        return None, None
    m = float(np.mean(vals))
    return m, (float(np.std(vals, ddof=1) / math.sqrt(len(vals))) if len(vals) > 1 else None)


def verdict(r, ref):
    """A setting's flow rate against the reference's, by two one-sided tests at 5 % each
    (the 90 % interval of the difference): within 2 % when the whole interval is, more than
    2 % off when none of it is, else not shown."""
    if r is ref:
        return "reference"
    d, se = r["flow_vs_reference"], r["flow_vs_reference_se"]
    if d is None:
        return "no rate yet"
    if se is None:
        return "no error yet (fewer than two rates a side)"
    if abs(d) + 1.645 * se <= 0.02:
        return "within 2 %"
    if abs(d) - 1.645 * se > 0.02:
        return "more than 2 % off"
    return f"not shown: {100 * d:+.1f} % with a 90 % interval of +-{164.5 * se:.1f} %"


def study(spec_path, out, chart):
    with open(spec_path, "rb") as f:
        spec = tomllib.load(f)
    archive = os.path.join(os.path.dirname(os.path.abspath(spec_path)), spec["archive"])
    seeds = spec["seeds"] if isinstance(spec["seeds"], list) else list(range(1, spec["seeds"] + 1))
    min_out = spec.get("min_particles_out", 20)
    if not isinstance(min_out, int) or min_out < 2:
        fail(f"{spec_path}: min_particles_out = {min_out!r}: expected a whole number of 2 or more")
    rows = []
    for s in spec["setting"]:
        runs = []
        for seed in seeds:
            d = os.path.join(archive, f"{slug(s['label'])}_seed{seed}")
            if not os.path.exists(os.path.join(d, "summary.json")):
                continue
            with open(os.path.join(d, "summary.json")) as f:
                sm = json.load(f)
            with open(os.path.join(d, "cpu_time_s")) as f:
                cpu = float(f.read())
            B = read_bodies(d) if os.path.exists(os.path.join(d, "bodies.csv")) else None
            quarters, speed = [None] * 4, None
            if B is not None:
                left = np.isfinite(B["t"])
                order = np.argsort(B["t"][left])
                d_left = B["d"][left][order]
                for k, part in enumerate(np.array_split(d_left, 4)):
                    quarters[k] = 1e3 * float(np.mean(part)) if len(part) else None
                speed = float(np.mean(np.linalg.norm(B["v"][left], axis=1)))
            out_count = sm.get("particles_discharged", 0)
            flow = sm.get("flow_rate_kg_per_s") if out_count >= min_out else None
            runs.append({"seed": seed, "flow": flow, "cpu": cpu, "out": out_count,
                         "blocked": sm.get("status") == "blocked",
                         "fraction": sm.get("fraction_discharged"), "quarters": quarters,
                         "speed": speed, "dt": sm.get("dt_s"), "steps": sm.get("steps")})
        row = {"label": s["label"], "x": s.get("x", ""), "runs": len(runs),
               "blocked": sum(r["blocked"] for r in runs),
               "flow_runs": sum(r["flow"] is not None for r in runs)}
        row["flow_kg_s"], row["flow_se_kg_s"] = mean_se([r["flow"] for r in runs])
        row["fraction_out"], _ = mean_se([r["fraction"] for r in runs])
        row["crossing_speed_m_s"], row["crossing_speed_se_m_s"] = mean_se([r["speed"] for r in runs])
        for k in range(4):
            row[f"leaving_diameter_q{k + 1}_mm"], _ = mean_se([r["quarters"][k] for r in runs])
        row["cpu_s_per_run"], _ = mean_se([r["cpu"] for r in runs])
        row["steps_per_run"], _ = mean_se([r["steps"] for r in runs])  # the machine-free cost
        row["dt_s"] = runs[0]["dt"] if runs else None
        row["_flows"] = [r["flow"] for r in runs if r["flow"] is not None]
        rows.append(row)
    ref = next((r for r in rows if r["label"] == spec["reference"]), None)
    for r in rows:
        ok = ref and ref["flow_kg_s"] and r["flow_kg_s"] is not None
        r["flow_vs_reference"] = r["flow_kg_s"] / ref["flow_kg_s"] - 1 if ok else None
        # No error without a spread on both sides (a setting with one rate has none).
        known = ok and r["flow_se_kg_s"] is not None and ref["flow_se_kg_s"] is not None
        r["flow_vs_reference_se"] = (
            math.hypot(r["flow_se_kg_s"], ref["flow_se_kg_s"] * r["flow_kg_s"] / ref["flow_kg_s"])
            / ref["flow_kg_s"] if known else None)
        r["verdict_2pct"] = verdict(r, ref)
    # The recommendation the modulus study asks for: the cheapest setting (fewest steps a run)
    # whose flow rate is shown within 2 % of the reference's.
    cheaper = [r for r in rows if r["verdict_2pct"] == "within 2 %" and r["steps_per_run"]
               and ref and ref["steps_per_run"] and r["steps_per_run"] < ref["steps_per_run"]]
    best = min(cheaper, key=lambda r: r["steps_per_run"]) if cheaper else None
    os.makedirs(os.path.dirname(os.path.abspath(out)), exist_ok=True)
    keys = [k for k in rows[0] if not k.startswith("_")]
    with open(out + ".csv.partial", "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=keys)
        w.writeheader()
        for r in rows:
            w.writerow({k: ("" if r[k] is None else r[k]) for k in keys})
    os.replace(out + ".csv.partial", out + ".csv")
    fig, ax = plt.subplots(1, 2, figsize=(11, 4.2))
    for i, r in enumerate(rows):
        if r["cpu_s_per_run"] is None:
            continue
        colour = f"C{i}"  # one colour per setting, in both panels
        ax[0].errorbar(r["cpu_s_per_run"] / 3600, r["flow_kg_s"], yerr=r["flow_se_kg_s"] or 0,
                       fmt="o", capsize=3, color=colour, label=f"{r['label']} ({r['runs']} run{'s' if r['runs'] != 1 else ''}, "
                       f"{r['blocked']} blocked"
                       + (f", {r['runs'] - r['flow_runs']} with under {min_out} out: no rate"
                          if r["flow_runs"] < r["runs"] else "") + ")")
        ax[0].plot([r["cpu_s_per_run"] / 3600] * len(r["_flows"]), r["_flows"], ".", color="0.5")
        if r["flow_vs_reference"] is not None and r is not ref:
            se = r["flow_vs_reference_se"]
            ax[1].errorbar(r["cpu_s_per_run"] / 3600, 100 * r["flow_vs_reference"],
                           yerr=100 * se if se is not None else None,
                           fmt="o" if se is not None else "x", capsize=3,
                           color=colour,
                           label=r["label"] + ("" if se is not None else
                                                " (no error bar: the reference has one rate)"
                                                if ref["flow_se_kg_s"] is None else
                                                " (no error bar: one rate)"))
    costs = [r["cpu_s_per_run"] for r in rows if r["cpu_s_per_run"]]
    if costs and max(costs) > 5 * min(costs):  # a log axis only over a wide range of costs
        hours = matplotlib.ticker.FuncFormatter(lambda v, _: f"{v:g}")
        for a in ax:  # every decade's 2 and 5 labelled too: the costs span one or two decades
            a.set_xscale("log")
            a.xaxis.set_major_formatter(hours)
            a.xaxis.set_minor_locator(matplotlib.ticker.LogLocator(subs=(2, 5)))
            a.xaxis.set_minor_formatter(hours)
    ax[0].set_xlabel("CPU time per run (h)")
    ax[0].set_ylabel("flow rate (kg/s): mean +- standard error, and each run")
    ax[0].legend(fontsize=8)
    ax[1].axhspan(-2, 2, color="0.9")
    ax[1].set_xlabel("CPU time per run (h)")
    ax[1].set_ylabel(f"flow rate against '{spec['reference']}' (%)")
    if ref is None or ref["flow_kg_s"] is None:
        ax[1].text(0.5, 0.5, f"the reference '{spec['reference']}'\nhas no runs yet",
                   ha="center", va="center", transform=ax[1].transAxes)
    else:
        ax[1].legend(fontsize=8)
    fig.suptitle(f"{spec.get('name', '')}: flow rate against cost (grey band: 2 %)", fontsize=10)
    fig.tight_layout()
    fig.savefig(chart + ".png", dpi=110)
    plt.close(fig)
    for r in rows:
        print(f"  {r['label']:<22} {r['runs']} runs ({r['blocked']} blocked, {r['flow_runs']} with a rate): flow "
              f"{r['flow_kg_s']} +- {r['flow_se_kg_s']} kg/s, vs reference "
              f"{r['flow_vs_reference']}, CPU {r['cpu_s_per_run']} s a run")
        print(f"    against the reference: {r['verdict_2pct']}")
    if best:
        print(f"recommendation: '{best['label']}', the cheapest setting shown within 2 % of "
              f"'{spec['reference']}' ({best['steps_per_run']:.3g} steps a run against "
              f"{ref['steps_per_run']:.3g})")
    else:
        print(f"recommendation: none; no cheaper setting is shown within 2 % of "
              f"'{spec['reference']}' (see each setting's verdict)")
    print(f"cone_hopper: wrote {out}.csv and {chart}.png")


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("run", nargs="?")
    ap.add_argument("--study", metavar="SPEC.toml")
    ap.add_argument("--out", required=True)
    ap.add_argument("--windows", type=int, default=4)
    ap.add_argument("--label", default="")
    ap.add_argument("--charts", metavar="DIR", help="write the charts here (default: beside --out)")
    a = ap.parse_args()
    chart = (os.path.join(a.charts, os.path.basename(a.out)) if a.charts else a.out)
    if a.charts:
        os.makedirs(a.charts, exist_ok=True)
    if a.study:
        return study(a.study, a.out, chart)
    if not a.run:
        fail("give a RUN_DIR or --study SPEC.toml")
    with open(os.path.join(a.run, "summary.json")) as f:
        summary = json.load(f)
    if summary.get("open_time_s") is None:
        fail(f"{a.run}: the run never opened the gate")
    t_open = summary["open_time_s"]
    B = read_bodies(a.run)
    left = np.isfinite(B["t"])
    if left.sum() < 10:
        fail(f"{a.run}: only {left.sum()} particles left; nothing to measure")
    d_of = dict(zip(B["body"], B["d"]))
    mean_d = float(np.mean(B["d"]))
    t_end = float(np.max(B["t"][left]))
    edges = np.linspace(0, t_end, a.windows + 1)
    sizes = np.unique(np.round(B["d"], 9))

    # Snapshots after opening: time since opening, and (body, position, velocity) of those in.
    snaps = []
    for p in sorted(glob.glob(os.path.join(a.run, "snapshots", "*.facet"))):
        t, rows = read_snapshot(p)
        if t < t_open - 1e-9:
            continue
        ids = rows[:, 0].astype(int)
        keep = (rows[:, 1] > 0) & np.isin(ids, B["body"]) & (rows[:, 4] > 0)
        snaps.append((t - t_open, ids[keep], rows[keep, 2:5], rows[keep, 9:12]))

    windows = []
    for k in range(a.windows):
        lo, hi = edges[k], edges[k + 1]
        out = left & (B["t"] >= lo) & ((B["t"] < hi) | (k == a.windows - 1))
        vcross = np.linalg.norm(B["v"][out], axis=1)
        in_d, in_speed, exit_speed = [], [], []
        for t, ids, x, v in snaps:
            if not (lo <= t < hi):
                continue
            sp = np.linalg.norm(v, axis=1)
            in_d += [d_of[i] for i in ids]
            in_speed += list(sp)
            r = np.hypot(x[:, 0], x[:, 1])
            zone = (x[:, 2] < ORIFICE) & (r < wall_radius(x[:, 2]))
            exit_speed += list(sp[zone])
        row = {"window": k + 1, "from_s": lo, "to_s": hi, "leaving": int(out.sum()),
               "leaving_mean_diameter_mm": 1e3 * float(np.mean(B["d"][out])) if out.any() else None,
               "leaving_speed_mean_m_s": float(np.mean(vcross)) if out.any() else None,
               "leaving_speed_p90_m_s": float(np.percentile(vcross, 90)) if out.any() else None,
               "in_hopper_samples": len(in_d),
               "in_hopper_mean_diameter_mm": 1e3 * float(np.mean(in_d)) if in_d else None,
               "in_hopper_speed_mean_m_s": float(np.mean(in_speed)) if in_speed else None,
               "exit_zone_speed_mean_m_s": float(np.mean(exit_speed)) if exit_speed else None}
        for s in sizes:
            row[f"leaving_share_d{1e3 * s:.1f}mm"] = (
                float(np.mean(np.isclose(B["d"][out], s))) if out.any() else None)
            row[f"in_hopper_share_d{1e3 * s:.1f}mm"] = (
                float(np.mean(np.isclose(in_d, s))) if in_d else None)
        row["_leaving_speeds"], row["_in_speeds"], row["_exit_speeds"] = vcross, in_speed, exit_speed
        windows.append(row)

    # Mass or funnel flow, from 30 to 70 % of the flowing time.
    wall_s, axis_s, stagnant, samples = [], [], 0, 0
    mid = [(t, ids, x, v) for t, ids, x, v in snaps if 0.3 * t_end <= t <= 0.7 * t_end]
    for t, ids, x, v in mid:
        sp = np.linalg.norm(v, axis=1)
        r = np.hypot(x[:, 0], x[:, 1])
        z = x[:, 2]
        # The wall's distance along its normal (the cone's: (R(z) - r) cos(alpha)).
        to_wall = np.where(z < CONE_TOP, (wall_radius(z) - r) * math.cos(HALF_ANGLE),
                           DIAMETER / 2 - r)
        band = (z > ORIFICE) & (z < CONE_TOP)
        wall = band & (to_wall < 1.5 * mean_d)
        axis = band & (r < 1.5 * mean_d)
        wall_s += list(sp[wall])
        axis_s += list(sp[axis])
        if axis.any():
            stagnant += int(np.sum(sp < 0.05 * np.mean(sp[axis])))
            samples += len(sp)
    leave_order = left & np.isfinite(B["z0"])
    rho = float(np.corrcoef(rank(B["z0"][leave_order]), rank(B["t"][leave_order]))[0, 1])
    ratio = float(np.mean(wall_s) / np.mean(axis_s)) if wall_s and axis_s else None
    stag = stagnant / samples if samples else None
    verdict = None
    if ratio is not None:
        verdict = "mass flow" if ratio >= 0.2 else "funnel flow"
    result = {
        "run": a.run, "label": a.label,
        "flow_rate_kg_per_s": summary.get("flow_rate_kg_per_s"),
        "flow_rate_past_orifice_kg_per_s": summary.get("flow_rate_past_orifice_kg_per_s"),
        "status": summary.get("status"), "particles_out": int(left.sum()),
        "discharge_time_s": t_end, "snapshots_after_opening": len(snaps),
        "mean_diameter_mm": 1e3 * mean_d,
        "wall_band_speed_m_s": float(np.mean(wall_s)) if wall_s else None,
        "axis_band_speed_m_s": float(np.mean(axis_s)) if axis_s else None,
        "wall_to_axis_speed_ratio": ratio, "stagnant_share": stag,
        "mid_discharge_snapshots": len(mid),
        "rank_correlation_height_vs_time_out": rho, "flow_pattern": verdict,
        "windows": [{k: v for k, v in w.items() if not k.startswith("_")} for w in windows],
    }
    os.makedirs(os.path.dirname(os.path.abspath(a.out)), exist_ok=True)
    with open(a.out + "_summary.json.partial", "w") as f:
        json.dump(result, f, indent=2)
    os.replace(a.out + "_summary.json.partial", a.out + "_summary.json")
    keys = [k for k in windows[0] if not k.startswith("_")]
    with open(a.out + ".csv.partial", "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=keys)
        w.writeheader()
        for row in windows:
            w.writerow({k: ("" if row[k] is None else row[k]) for k in keys})
    os.replace(a.out + ".csv.partial", a.out + ".csv")

    title = a.label or summary.get("scene", "")
    # Diameters: the share of each size among the particles leaving, and among those in.
    fig, axes = plt.subplots(1, 2, figsize=(11, 4.2), sharey=True)
    mids = 0.5 * (edges[:-1] + edges[1:])
    for ax, kind in zip(axes, ("leaving", "in_hopper")):
        for s in sizes:
            ys = [w[f"{kind}_share_d{1e3 * s:.1f}mm"] for w in windows]
            ax.plot(mids, [np.nan if y is None else y for y in ys], "o-",
                    label=f"d = {1e3 * s:.0f} mm")
        ax.axhline(1 / len(sizes), color="0.6", lw=0.8, ls="--")
        ax.set_xlabel("time since opening (s), window centres")
        ax.set_title("leaving through the orifice" if kind == "leaving" else "still in the hopper")
    axes[0].set_ylabel("share by number")
    axes[1].legend(fontsize=8)
    fig.suptitle(f"{title}: particle diameters during discharge (dashed: the fill's equal shares)",
                 fontsize=10)
    fig.tight_layout()
    fig.savefig(chart + "_diameters.png", dpi=110)
    plt.close(fig)
    # Velocities: histograms per window, of the particles in, at the exit zone, crossing.
    fig, axes = plt.subplots(1, 3, figsize=(13, 4.2))
    for ax, key, name in zip(axes, ("_in_speeds", "_exit_speeds", "_leaving_speeds"),
                             ("in the hopper", "in the exit zone (< 4 cm above the orifice)",
                              "crossing the orifice plane")):
        top = max([np.percentile(w[key], 99) for w in windows if len(w[key])] + [0.1])
        bins = np.linspace(0, top, 30)
        for w in windows:
            if len(w[key]):
                ax.hist(w[key], bins=bins, histtype="step", density=True,
                        label=f"{w['from_s']:.2f}-{w['to_s']:.2f} s")
        ax.set_xlabel("speed (m/s)")
        ax.set_title(name, fontsize=10)
    axes[0].set_ylabel("probability density (1/(m/s))")
    axes[0].set_yscale("log")
    axes[2].legend(fontsize=8, title="since opening", loc="upper left")  # clear of the bars
    fig.suptitle(f"{title}: speed distributions over time", fontsize=10)
    fig.tight_layout()
    fig.savefig(chart + "_velocities.png", dpi=110)
    plt.close(fig)
    print(f"cone_hopper: {left.sum()} out in {t_end:.3f} s, flow {result['flow_rate_kg_per_s']} "
          f"kg/s; wall/axis speed {ratio}, stagnant {stag}, rank correlation {rho:.3f}: "
          f"{verdict}; wrote {a.out}.csv, _summary.json, {chart}_diameters.png, _velocities.png")


if __name__ == "__main__":
    main()
