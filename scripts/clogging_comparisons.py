#!/usr/bin/python3
"""The dice study's other comparisons (seeds.md study 1), charted from the critical-orifice
grids' merged results (scenes/studies/critical_orifice_dice.toml and _spheres.toml): every run
is an independent fill, settle and discharge, so each grid point adds seeds to these. The
numbers are the merge's (`scripts/study.py SPEC --merge-only` writes them under
scenes/studies/results/, from the same runs as critical_orifice.csv); this script only reads
them, draws the charts and prints the report's tables, so a chart and a table can never be
of different runs.

- The discharge curve at each half-angle (discharge_curves.csv): the fraction of the mass
  past the orifice against the time since the gate began to open (the experiment's clock),
  mean and standard deviation over the runs at one orifice (12 cm, the study's), and the
  times to 10 % and 50 % (packing_and_flow.csv's t10_*, t50_*).
- The static packing before opening, per half-angle at the same orifice
  (packing_and_flow.csv, free_surface.csv): the height, the free surface (the highest
  particle top per column) and, per die kind, the share resting flat on a face and the share
  turning a face to the plates.
- The flow pattern at half the mass out (packing_and_flow.csv's wall_to_centre_speed): the
  mean speed within 1.5 diameters of the wedge walls against that near the centre line
  (about 0 for core flow, of order 1 for mass flow), per half-angle and orifice.
- The dice's flow rate against the spheres' (dice_vs_spheres.csv), per orifice.

Writes charts/comparisons_discharge_curves.png, _packing.png, _flow_pattern.png and
dice_vs_spheres.png under scenes/studies/; prints the report's tables.

    /usr/bin/python3 scripts/study.py scenes/studies/critical_orifice_dice.toml --merge-only
    /usr/bin/python3 scripts/study.py scenes/studies/critical_orifice_spheres.toml --merge-only
    /usr/bin/python3 scripts/clogging_comparisons.py
"""
import argparse
import collections
import csv
import math
import os

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

HERE = os.path.dirname(os.path.abspath(__file__))
STUDIES = os.path.join(HERE, "..", "scenes", "studies")
KINDS = ["d4", "d6", "d8", "d10", "d20"]
SETS = ["dice", "spheres"]


def read(path):
    """A merged CSV's rows, numbers as floats (an empty cell, a column another particle set
    has, as nan), the half-angle as an int."""
    if not os.path.exists(path):
        raise SystemExit(f"{path}: not there; merge the grids first (scripts/study.py "
                         "scenes/studies/critical_orifice_dice.toml --merge-only, and _spheres)")
    rows = []
    with open(path) as f:
        for r in csv.DictReader(f):
            row = {}
            for k, v in r.items():
                if k == "particles":
                    row[k] = v
                    continue
                try:
                    row[k] = float(v) if v != "" else math.nan
                except ValueError:
                    row[k] = v
            row["half_angle_deg"] = int(row["half_angle_deg"])
            rows.append(row)
    return rows


def span(ns):
    ns = [int(n) for n in ns]
    return f"{min(ns)}" if min(ns) == max(ns) else f"{min(ns)}-{max(ns)}"


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--results", default=os.path.join(STUDIES, "results"),
                    help="where the merged CSVs are (default scenes/studies/results)")
    ap.add_argument("--orifice", type=float, default=0.12,
                    help="the orifice (m) of the discharge curves and the packing (default the "
                         "study's 0.12)")
    ap.add_argument("--charts", default=os.path.join(STUDIES, "charts"))
    a = ap.parse_args()
    res = lambda name: read(os.path.join(a.results, name))  # noqa: E731
    at = lambda r: abs(r["orifice_m"] - a.orifice) < 1e-9  # noqa: E731
    points = {(r["particles"], r["half_angle_deg"], r["orifice_m"]): r
              for r in res("critical_orifice.csv") if r["particles"] in SETS}
    extra = [r for r in res("packing_and_flow.csv") if r["particles"] in SETS]
    for r in extra:
        r["blocked"] = points[(r["particles"], r["half_angle_deg"], r["orifice_m"])]["blocked"]
    angles = sorted({r["half_angle_deg"] for r in extra})
    here = {(r["particles"], r["half_angle_deg"]): r for r in extra if at(r)}
    for p in SETS:
        print(f"{p}: {sum(int(r['runs']) for r in extra if r['particles'] == p)} runs merged")

    # The discharge curves at one orifice.
    curves = collections.defaultdict(list)
    for r in res("discharge_curves.csv"):
        if r["particles"] in SETS and at(r):
            curves[(r["particles"], r["half_angle_deg"])].append(r)
    fig, ax = plt.subplots(1, len(angles), figsize=(4 * len(angles), 3.6), dpi=120,
                           sharey=True)
    for i, h in enumerate(angles):
        for p, c in (("dice", "C0"), ("spheres", "C1")):
            if (p, h) not in curves:
                continue
            cs, r = curves[(p, h)], here[(p, h)]
            t = [x["time_since_open_s"] for x in cs]
            m = [x["mean_fraction_past_orifice"] for x in cs]
            sd = [x["sd"] for x in cs]
            ax[i].plot(t, m, color=c, label=f"{p} ({int(r['runs'])} runs, "
                                            f"{int(r['blocked'])} blocked)")
            # The band is clipped to the fractions that can be: a mean near 1 with a few
            # blocked runs far below has a standard deviation that reaches past 1.
            ax[i].fill_between(t, [max(0.0, x - s) for x, s in zip(m, sd)],
                               [min(1.0, x + s) for x, s in zip(m, sd)], color=c, alpha=0.25,
                               lw=0)
        ax[i].set_title(f"half-angle {h} deg, orifice {100 * a.orifice:g} cm", fontsize=9)
        ax[i].set_xlabel("time since the gate began to open (s)")
        ax[i].grid(alpha=0.3)
        ax[i].legend(fontsize=7, loc="lower right")
    ax[0].set_ylabel("fraction of the mass past the orifice")
    fig.text(0.01, 0.01, "lines: mean over the runs; bands: +- one standard deviation across "
             "seeds, clipped to [0, 1] (a blocked run holds its last value)", fontsize=7)
    fig.tight_layout(rect=(0, 0.04, 1, 1))
    fig.savefig(os.path.join(a.charts, "comparisons_discharge_curves.png"))

    # The packing before opening, per half-angle, at the same orifice: the wedge's walls
    # stand farther apart at a larger orifice, so the height depends on it (at 30 degrees
    # the spheres' packing over every orifice's runs stands 1.2 cm taller than at 12 cm).
    surfaces = [r for r in res("free_surface.csv") if r["particles"] in SETS and at(r)]
    fig, ax = plt.subplots(1, 3, figsize=(13, 3.8), dpi=120)
    for p, c, off in (("dice", "C0", -1), ("spheres", "C1", 1)):
        rows = [here[(p, h)] for h in angles if (p, h) in here]
        ax[0].errorbar([r["half_angle_deg"] + off for r in rows],
                       [100 * r["packing_height_m"] for r in rows],
                       yerr=[100 * r["packing_height_sem_m"] for r in rows], fmt="o-", color=c,
                       capsize=3, label=f"{p} ({span([r['runs'] for r in rows])} runs an angle)")
        for h, ls in zip(angles, ("-", "--", ":")):
            sf = [r for r in surfaces if r["particles"] == p and r["half_angle_deg"] == h]
            ax[1].plot([100 * r["x_m"] for r in sf], [100 * r["surface_z_mean_m"] for r in sf],
                       ls, color=c, label=f"{p}, {h} deg")
    ax[0].set_xlabel("half-angle (deg)")
    ax[0].set_ylabel("packing height (cm)")
    ax[0].legend(fontsize=7)
    ax[1].set_xlabel("x across the silo (cm)")
    ax[1].set_ylabel("free surface, mean over runs (cm)")
    ax[1].set_ylim(100 * min(r["surface_z_mean_m"] for r in surfaces) - 6, None)
    ax[1].legend(fontsize=6, ncol=2, loc="lower center")
    width = 0.8 / len(angles)
    for j, h in enumerate(angles):
        r = here[("dice", h)]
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

    # The flow pattern at half the mass out, per half-angle and orifice, where at least three
    # runs got that far (the CSV has every point).
    fig, ax = plt.subplots(figsize=(6.5, 4), dpi=120)
    for j, h in enumerate(angles):
        for p, ls in (("dice", "o-"), ("spheres", "s--")):
            rows = [r for r in extra if r["particles"] == p and r["half_angle_deg"] == h
                    and r["wall_to_centre_runs"] >= 3]
            ax.errorbar([100 * r["orifice_m"] for r in rows],
                        [r["wall_to_centre_speed"] for r in rows],
                        yerr=[r["wall_to_centre_speed_sem"] for r in rows], fmt=ls,
                        color=f"C{j}", capsize=3, label=f"{p}, {h} deg")
    ax.set_xlabel("orifice (cm)")
    ax.set_ylabel("wall band speed / centre band speed")
    ax.set_title("flow pattern at half the mass out (about 0: core flow; about 1: mass flow)",
                 fontsize=9)
    ax.grid(alpha=0.3)
    lo, hi = ax.get_ylim()
    ax.set_ylim(lo, hi + 0.3 * (hi - lo))  # room above the curves for the legend
    ax.legend(fontsize=7, ncol=3, loc="upper center")
    fig.text(0.01, 0.01, "over the runs that reached half the mass out, where at least three "
             "did (packing_and_flow.csv has every point); bars: standard errors", fontsize=7)
    fig.tight_layout(rect=(0, 0.04, 1, 1))
    fig.savefig(os.path.join(a.charts, "comparisons_flow_pattern.png"))

    # Dice against spheres, where both emptied at least twice.
    ratios = res("dice_vs_spheres.csv")
    fig, ax = plt.subplots(figsize=(6.5, 4), dpi=120)
    for j, h in enumerate(angles):
        rows = [r for r in ratios if r["half_angle_deg"] == h]
        q = [r["flow_ratio"] for r in rows]
        ax.errorbar([100 * r["orifice_m"] + 0.08 * (j - 1) for r in rows], q,
                    yerr=[[x - r["ci95_low"] for x, r in zip(q, rows)],
                          [r["ci95_high"] - x for x, r in zip(q, rows)]], fmt="o-",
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
    order = [here[(p, h)] for p in SETS for h in angles if (p, h) in here]
    print("\n| half-angle | particles | runs (blocked) | t10 | t50 | past the orifice at the end |")
    print("|---|---|---|---|---|---|")
    for r in order:
        def t(k):
            n = int(r[f"{k}_runs"])
            return (f"{r[f'{k}_mean_s']:.3f} +- {r[f'{k}_sd_s']:.3f} s" if n > 1 else "-") + (
                f" ({n})" if n != r["runs"] else "")
        print(f"| {r['half_angle_deg']} deg | {r['particles']} | {int(r['runs'])} "
              f"({int(r['blocked'])}) | {t('t10')} | {t('t50')} | "
              f"{100 * r['final_fraction_mean']:.1f} % |")
    print("\n| half-angle | particles | runs | packing height | " +
          " | ".join(f"{k} flat (to the plates)" for k in KINDS) + " |")
    print("|---|---|---|---|" + "---|" * len(KINDS))
    for r in order:
        cells = [f"{100 * r[f'flat_{k}']:.0f} % ({100 * r[f'to_plates_{k}']:.0f} %)"
                 if not math.isnan(r.get(f"flat_{k}", math.nan)) else "-" for k in KINDS]
        print(f"| {r['half_angle_deg']} deg | {r['particles']} | {int(r['runs'])} | "
              f"{r['packing_height_m']:.4f} +- {r['packing_height_sem_m']:.4f} m | " +
              " | ".join(cells) + " |")
    print("\nflow pattern (wall / centre speed at half out), per orifice:")
    for p in SETS:
        for h in angles:
            rows = [r for r in extra if r["particles"] == p and r["half_angle_deg"] == h
                    and not math.isnan(r["wall_to_centre_speed"])]
            print(f"  {p}, {h} deg: " + ", ".join(
                f"{100 * r['orifice_m']:g} cm {r['wall_to_centre_speed']:.2f}"
                f"+-{r['wall_to_centre_speed_sem']:.2f} ({int(r['wall_to_centre_runs'])})"
                for r in rows))
    print(f"\nwrote the charts under {a.charts}")


if __name__ == "__main__":
    main()
