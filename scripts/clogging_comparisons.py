#!/usr/bin/python3
"""The dice study's other comparisons (seeds.md study 1), from the critical-orifice grids'
archived runs (scenes/studies/critical_orifice_dice.toml and _spheres.toml): every run is an
independent fill, settle and discharge, so each grid point adds seeds to these.

- The discharge curve at each half-angle: the fraction of the mass past the orifice against
  the time since the gate began to open (the experiment's clock), mean and standard
  deviation over the runs at one orifice (12 cm, the study's), and the times to 10 % and 50 %.
- The static packing before opening, per half-angle at the same orifice: the height,
  the free surface (the highest particle top per column) and, per die kind, the share resting
  flat on a face and the share turning a face to the plates.
- The flow pattern at half the mass out: the mean speed within 1.5 diameters of the wedge
  walls against that near the centre line (about 0 for core flow, of order 1 for mass flow),
  per half-angle and orifice.
- The dice's flow rate against the spheres' (results/dice_vs_spheres.csv, which
  `scripts/study.py critical_orifice_dice.toml --merge-only` writes), per orifice.

Writes results/comparisons_discharge_times.csv, _packing.csv, _free_surface.csv and
_flow_pattern.csv, and charts/comparisons_discharge_curves.png, _packing.png,
_flow_pattern.png and dice_vs_spheres.png under scenes/studies/; prints the report's tables.

    /usr/bin/python3 scripts/clogging_comparisons.py
"""
import argparse
import collections
import csv
import glob
import json
import math
import os
import statistics

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

from study import at_time  # noqa: E402  (scripts/study.py, beside this file)

HERE = os.path.dirname(os.path.abspath(__file__))
STUDIES = os.path.join(HERE, "..", "scenes", "studies")
KINDS = ["d4", "d6", "d8", "d10", "d20"]


def load(archive, particles):
    """The finished runs of one grid archive (a directory with a summary.json), with their
    half-angle (deg) and orifice (m) from the run's own record."""
    runs = []
    for d in sorted(glob.glob(os.path.join(archive, "*"))):
        if not os.path.exists(os.path.join(d, "run.json")):
            continue  # not finished (or not a run): the archive writes run.json last
        with open(os.path.join(d, "run.json")) as f:
            rec = json.load(f)
        with open(os.path.join(d, "summary.json")) as f:
            s = json.load(f)
        if s["status"] not in ("complete", "stopped", "blocked", "time limit"):
            print(f"{d}: {s['status']}, left out: {s.get('message', '')}")
            continue  # a guard stopped it: no discharge to compare
        keys = dict(x.split("=", 1) for x in rec["set"])
        with open(os.path.join(d, "discharge.csv")) as f:
            rows = list(csv.DictReader(f))
        curve = [(float(r["time_since_open_s"]), float(r["fraction_past_orifice"]))
                 for r in rows]
        runs.append({"particles": particles, "angle": int(float(keys["hopper.half_angle"])),
                     "orifice": float(keys["hopper.orifice"]), "seed": rec["seed"],
                     "status": s["status"], "summary": s, "curve": curve})
    return runs


def first_time(curve, level):
    """When the curve first reaches level (linear between samples); None if it never does."""
    for (t0, f0), (t1, f1) in zip(curve, curve[1:]):
        if f1 >= level:
            return t1 if f1 == f0 else t0 + (level - f0) * (t1 - t0) / (f1 - f0)
    return None


def msem(v):
    v = [x for x in v if x is not None and not math.isnan(x)]
    if not v:
        return math.nan, math.nan, 0
    return (statistics.fmean(v), statistics.stdev(v) / math.sqrt(len(v)) if len(v) > 1
            else math.nan, len(v))


def span(ns):
    return f"{min(ns)}" if min(ns) == max(ns) else f"{min(ns)}-{max(ns)}"


def write(path, rows):
    with open(path + ".partial", "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=list(rows[0].keys()))
        w.writeheader()
        w.writerows([{k: (f"{v:.6g}" if isinstance(v, float) else v) for k, v in r.items()}
                     for r in rows])
    os.replace(path + ".partial", path)


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    res = os.path.join(STUDIES, "results")
    ap.add_argument("--dice", default=os.path.join(res, "critical_orifice_dice_runs"))
    ap.add_argument("--spheres", default=os.path.join(res, "critical_orifice_spheres_runs"))
    ap.add_argument("--orifice", type=float, default=0.12,
                    help="the orifice (m) of the discharge curves (default the study's 0.12)")
    ap.add_argument("--results", default=res)
    ap.add_argument("--charts", default=os.path.join(STUDIES, "charts"))
    a = ap.parse_args()
    runs = load(a.dice, "dice") + load(a.spheres, "spheres")
    sets = ["dice", "spheres"]
    angles = sorted({r["angle"] for r in runs})
    by = collections.defaultdict(list)
    for r in runs:
        by[(r["particles"], r["angle"])].append(r)
    print(f"{sum(r['particles'] == 'dice' for r in runs)} dice runs, "
          f"{sum(r['particles'] == 'spheres' for r in runs)} sphere runs")

    # The discharge curves at one orifice.
    times, curves = [], {}
    grid = [0.01 * i for i in range(401)]
    for p in sets:
        for h in angles:
            rs = [r for r in by[(p, h)] if abs(r["orifice"] - a.orifice) < 1e-9]
            if not rs:
                continue
            vals = [[at_time(r["curve"], t) for r in rs] for t in grid]
            curves[(p, h)] = ([statistics.fmean(v) for v in vals],
                              [statistics.stdev(v) if len(v) > 1 else 0.0 for v in vals], rs)
            row = {"particles": p, "half_angle_deg": h, "orifice_m": a.orifice, "runs": len(rs),
                   "blocked": sum(r["status"] == "blocked" for r in rs)}
            for lv in (0.1, 0.5):
                ts = [first_time(r["curve"], lv) for r in rs]
                got = [t for t in ts if t is not None]
                m, _, n = msem(got)
                row[f"t{int(100 * lv)}_runs"] = n
                row[f"t{int(100 * lv)}_mean_s"] = m
                row[f"t{int(100 * lv)}_sd_s"] = statistics.stdev(got) if n > 1 else math.nan
            row["final_fraction_mean"], _, _ = msem([r["curve"][-1][1] for r in rs])
            times.append(row)
    write(os.path.join(a.results, "comparisons_discharge_times.csv"), times)
    fig, ax = plt.subplots(1, len(angles), figsize=(4 * len(angles), 3.6), dpi=120,
                           sharey=True)
    for i, h in enumerate(angles):
        for p, c in (("dice", "C0"), ("spheres", "C1")):
            if (p, h) not in curves:
                continue
            m, sd, rs = curves[(p, h)]
            blocked = sum(r["status"] == "blocked" for r in rs)
            ax[i].plot(grid, m, color=c, label=f"{p} ({len(rs)} runs, {blocked} blocked)")
            ax[i].fill_between(grid, [x - s for x, s in zip(m, sd)],
                               [x + s for x, s in zip(m, sd)], color=c, alpha=0.25, lw=0)
        ax[i].set_title(f"half-angle {h} deg, orifice {100 * a.orifice:g} cm", fontsize=9)
        ax[i].set_xlabel("time since the gate began to open (s)")
        ax[i].grid(alpha=0.3)
        ax[i].legend(fontsize=7, loc="lower right")
    ax[0].set_ylabel("fraction of the mass past the orifice")
    fig.text(0.01, 0.01, "lines: mean over the runs; bands: +- one standard deviation across "
             "seeds (a blocked run holds its last value)", fontsize=7)
    fig.tight_layout(rect=(0, 0.04, 1, 1))
    fig.savefig(os.path.join(a.charts, "comparisons_discharge_curves.png"))

    # The packing before opening, per half-angle, at the same orifice: the wedge's walls
    # stand farther apart at a larger orifice, so the height depends on it (at 30 degrees
    # the packing over every orifice's runs stands 1.2 cm taller than at 12 cm).
    packing, surfaces = [], []
    for p in sets:
        for h in angles:
            rs = [r for r in by[(p, h)] if abs(r["orifice"] - a.orifice) < 1e-9]
            hm, hs, n = msem([r["summary"].get("packing_height_m") for r in rs])
            row = {"particles": p, "half_angle_deg": h, "runs": n, "packing_height_m": hm,
                   "packing_height_sem_m": hs}
            for key, name in (("flat_on_a_face", "flat"), ("a_face_to_the_plates", "to_plates")):
                for kind in KINDS if p == "dice" else []:
                    share = []
                    for r in rs:
                        for e in r["summary"]["packing"].get("orientation", []):
                            if e["set"] == kind and e["particles"]:
                                share.append(e[key] / e["particles"])
                    m, s, _ = msem(share)
                    row[f"{name}_{kind}"], row[f"{name}_{kind}_sem"] = m, s
            packing.append(row)
            prof = collections.defaultdict(list)
            for r in rs:
                for x, z in r["summary"]["packing"].get("free_surface_x_z_m", []):
                    prof[round(x, 6)].append(z)
            for x in sorted(prof):
                m, s, n = msem(prof[x])
                surfaces.append({"particles": p, "half_angle_deg": h, "x_m": x, "runs": n,
                                 "surface_z_mean_m": m,
                                 "surface_z_sd_m": statistics.stdev(prof[x]) if n > 1
                                 else math.nan})
    dice_rows = [r for r in packing if r["particles"] == "dice"]
    # The dice's columns first: a sphere row has none of the orientation columns.
    write(os.path.join(a.results, "comparisons_packing.csv"),
          dice_rows + [{k: r.get(k, "") for k in dice_rows[0]} for r in packing
                       if r["particles"] != "dice"])
    write(os.path.join(a.results, "comparisons_free_surface.csv"), surfaces)
    fig, ax = plt.subplots(1, 3, figsize=(13, 3.8), dpi=120)
    for p, c, off in (("dice", "C0", -1), ("spheres", "C1", 1)):
        rows = [r for r in packing if r["particles"] == p]
        ax[0].errorbar([r["half_angle_deg"] + off for r in rows],
                       [100 * r["packing_height_m"] for r in rows],
                       yerr=[100 * r["packing_height_sem_m"] for r in rows], fmt="o-", color=c,
                       capsize=3, label=f"{p} ({span([r['runs'] for r in rows])} runs an angle)")
        for h, ls in zip(angles, ("-", "--", ":")):
            s = [r for r in surfaces if r["particles"] == p and r["half_angle_deg"] == h]
            ax[1].plot([100 * r["x_m"] for r in s], [100 * r["surface_z_mean_m"] for r in s],
                       ls, color=c, label=f"{p}, {h} deg")
    ax[0].set_xlabel("half-angle (deg)")
    ax[0].set_ylabel("packing height (cm)")
    ax[0].legend(fontsize=7)
    ax[1].set_xlabel("x across the silo (cm)")
    ax[1].set_ylabel("free surface, mean over runs (cm)")
    lo = min(r["surface_z_mean_m"] for r in surfaces)
    ax[1].set_ylim(100 * lo - 6, None)
    ax[1].legend(fontsize=6, ncol=2, loc="lower center")
    width = 0.8 / len(angles)
    for j, h in enumerate(angles):
        r = next(x for x in dice_rows if x["half_angle_deg"] == h)
        ax[2].bar([k + (j - 1) * width for k in range(len(KINDS))],
                  [r[f"flat_{k}"] for k in KINDS], width,
                  yerr=[r[f"flat_{k}_sem"] for k in KINDS], capsize=2, label=f"{h} deg")
    ax[2].set_xticks(range(len(KINDS)), KINDS)
    ax[2].set_ylabel("share of the dice resting flat on a face")
    ax[2].legend(fontsize=7)
    for x in ax:
        x.grid(alpha=0.3)
    fig.text(0.01, 0.01, f"before the gate opens, orifice {100 * a.orifice:g} cm (bars: "
             "standard errors over the runs); flat: the face turned most nearly down within 10 "
             "degrees of straight down", fontsize=7)
    fig.tight_layout(rect=(0, 0.04, 1, 1))
    fig.savefig(os.path.join(a.charts, "comparisons_packing.png"))

    # The flow pattern at half the mass out, per half-angle and orifice.
    pattern = []
    for p in sets:
        for h in angles:
            for o in sorted({r["orifice"] for r in by[(p, h)]}):
                fp = [r["summary"].get("flow_pattern_at_half") for r in by[(p, h)]
                      if abs(r["orifice"] - o) < 1e-9]
                m, s, n = msem([f["wall_to_centre_speed"] for f in fp if f])
                if n:
                    pattern.append({"particles": p, "half_angle_deg": h, "orifice_m": o,
                                    "runs": n, "wall_to_centre_speed": m,
                                    "wall_to_centre_speed_sem": s})
    write(os.path.join(a.results, "comparisons_flow_pattern.csv"), pattern)
    fig, ax = plt.subplots(figsize=(6.5, 4), dpi=120)
    for j, h in enumerate(angles):
        for p, ls in (("dice", "o-"), ("spheres", "s--")):
            rows = [r for r in pattern if r["particles"] == p and r["half_angle_deg"] == h
                    and r["runs"] >= 3]
            ax.errorbar([100 * r["orifice_m"] for r in rows],
                        [r["wall_to_centre_speed"] for r in rows],
                        yerr=[r["wall_to_centre_speed_sem"] for r in rows], fmt=ls,
                        color=f"C{j}", capsize=3, label=f"{p}, {h} deg")
    ax.set_xlabel("orifice (cm)")
    ax.set_ylabel("wall band speed / centre band speed")
    ax.set_title("flow pattern at half the mass out (about 0: core flow; about 1: mass flow)",
                 fontsize=9)
    ax.grid(alpha=0.3)
    ax.legend(fontsize=7, ncol=3, loc="center")
    fig.text(0.01, 0.01, "over the runs that reached half the mass out, where at least three "
             "did (the CSV has every point); bars: standard errors", fontsize=7)
    fig.tight_layout(rect=(0, 0.04, 1, 1))
    fig.savefig(os.path.join(a.charts, "comparisons_flow_pattern.png"))

    # Dice against spheres, where both emptied at least twice.
    ratio_path = os.path.join(a.results, "dice_vs_spheres.csv")
    with open(ratio_path) as f:
        ratios = list(csv.DictReader(f))
    fig, ax = plt.subplots(figsize=(6.5, 4), dpi=120)
    for j, h in enumerate(angles):
        rows = [r for r in ratios if int(float(r["half_angle_deg"])) == h]
        q = [float(r["flow_ratio"]) for r in rows]
        ax.errorbar([100 * float(r["orifice_m"]) + 0.08 * (j - 1) for r in rows], q,
                    yerr=[[x - float(r["ci95_low"]) for x, r in zip(q, rows)],
                          [float(r["ci95_high"]) - x for x, r in zip(q, rows)]], fmt="o-",
                    capsize=3, color=f"C{j}", label=f"{h} deg")
    ax.axhline(1, color="grey", lw=0.8, ls=":")
    ax.set_xlabel("orifice (cm)")
    ax.set_ylabel("flow rate, dice / spheres")
    ax.set_title("322 rounded dice against the study's 322 spheres: complete runs", fontsize=9)
    ax.grid(alpha=0.3)
    ax.legend(fontsize=7)
    fig.text(0.01, 0.01, "bars: 95 % intervals (the two standard errors in quadrature); only "
             "orifices where both emptied at least twice", fontsize=7)
    fig.tight_layout(rect=(0, 0.04, 1, 1))
    fig.savefig(os.path.join(a.charts, "dice_vs_spheres.png"))

    # The report's tables.
    print(f"\n| half-angle | particles | runs (blocked) | t10 | t50 | past the orifice at the end |")
    print("|---|---|---|---|---|---|")
    for r in times:
        def t(k):
            n = r[f"{k}_runs"]
            return (f"{r[f'{k}_mean_s']:.3f} +- {r[f'{k}_sd_s']:.3f} s" if n > 1 else "-") + (
                f" ({n})" if n != r["runs"] else "")
        print(f"| {r['half_angle_deg']} deg | {r['particles']} | {r['runs']} ({r['blocked']}) | "
              f"{t('t10')} | {t('t50')} | {100 * r['final_fraction_mean']:.1f} % |")
    print("\n| half-angle | particles | runs | packing height | " +
          " | ".join(f"{k} flat (to the plates)" for k in KINDS) + " |")
    print("|---|---|---|---|" + "---|" * len(KINDS))
    for r in packing:
        cells = [f"{100 * r[f'flat_{k}']:.0f} % ({100 * r[f'to_plates_{k}']:.0f} %)"
                 if f"flat_{k}" in r else "-" for k in KINDS]
        print(f"| {r['half_angle_deg']} deg | {r['particles']} | {r['runs']} | "
              f"{r['packing_height_m']:.4f} +- {r['packing_height_sem_m']:.4f} m | " +
              " | ".join(cells) + " |")
    print("\nflow pattern (wall / centre speed at half out), per orifice:")
    for p in sets:
        for h in angles:
            rows = [r for r in pattern if r["particles"] == p and r["half_angle_deg"] == h]
            print(f"  {p}, {h} deg: " + ", ".join(
                f"{100 * r['orifice_m']:g} cm {r['wall_to_centre_speed']:.2f}"
                f"+-{r['wall_to_centre_speed_sem']:.2f} ({r['runs']})" for r in rows))
    print(f"\nwrote the comparisons_*.csv under {a.results} and the charts under {a.charts}")


if __name__ == "__main__":
    main()
