#!/usr/bin/python3
"""The dice hopper's friction sweep against mu (scenes/studies/friction_60_dice.toml): from
the runs.csv that `scripts/study.py SPEC --merge-only --out DIR` writes, the flow rate of the
runs that emptied (mean and standard error), the share blocked (Wilson 95 %) and the packing
height, each against the friction coefficient; with --table, the report's markdown table
(besides, the flow rate against the study's mu = 0.28, how much had left when the blocked
runs arched, and the runs whose flow ended with dice left on the wedge).

    /usr/bin/python3 scripts/friction_60_dice.py DIR/runs.csv --out CHART.png [--table]
"""
import argparse
import collections
import csv
import math
import statistics

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

from study import wilson  # noqa: E402  (scripts/study.py, beside this file)


def msem(v):
    return (statistics.fmean(v), statistics.stdev(v) / math.sqrt(len(v)) if len(v) > 1
            else math.nan)


def percent_range(values):
    lo, hi = 100 * min(values), 100 * max(values)
    d = 1 if hi < 10 else 0
    return f"{lo:.{d}f} %" if round(lo, d) == round(hi, d) else f"{lo:.{d}f}-{hi:.{d}f} %"


def print_table(by, mus, flow, blocked, packing, reference=0.28):
    """The report's table: one row per friction; errors are one standard error, the ratio
    against the reference carries both settings' errors (first order)."""
    rf, ef = flow[mus.index(reference)]
    print("| mu | packing height | flow rate of the runs that emptied | against mu = 0.28 | "
          "blocked (Wilson 95 %) | flow ended, dice left on the wedge |")
    print("|---|---|---|---|---|---|")
    for mu, (f, e), (_, lo, hi, n), (h, eh) in zip(mus, flow, blocked, packing):
        rs = by[mu]
        done = sum(r["status"] in ("complete", "stopped") for r in rs)
        if mu == reference:
            against = "reference"
        else:
            q = f / rf
            eq = q * math.hypot(e / f, ef / rf)
            against = f"{100 * (q - 1):+.1f} % +- {100 * eq:.1f} %"
        arched = [float(r["fraction"]) for r in rs if r["status"] == "blocked"]
        left = [1 - float(r["fraction"]) for r in rs if r["status"] == "stopped"]
        b = f"{len(arched)} of {n} ({lo:.2f}-{hi:.2f})"
        if arched:
            b += f", after {percent_range(arched)}"
        w = f"{len(left)} ({percent_range(left)})" if left else "0"
        name = f"{mu:g} (the study's)" if mu == reference else f"{mu:g}"
        print(f"| {name} | {h:.4f} +- {eh:.4f} m | {f:.3f} +- {e:.3f} kg/s ({done}) | "
              f"{against} | {b} | {w} |")


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("runs")
    ap.add_argument("--out", required=True)
    ap.add_argument("--table", action="store_true", help="print the report's markdown table")
    a = ap.parse_args()
    by = collections.defaultdict(list)
    with open(a.runs) as f:
        for r in csv.DictReader(f):
            by[float(r["label"].split()[-1])].append(r)
    mus = sorted(by)
    flow, blocked, packing = [], [], []
    for mu in mus:
        rs = by[mu]
        done = [float(r["flow_kg_s"]) for r in rs if r["status"] in ("complete", "stopped")]
        flow.append(msem(done) if done else (math.nan, math.nan))
        k = sum(r["status"] == "blocked" for r in rs)
        blocked.append((k / len(rs), *wilson(k, len(rs)), len(rs)))
        packing.append(msem([float(r["packing_m"]) for r in rs]))
        print(f"mu {mu:g}: {len(rs)} runs, flow {flow[-1][0]:.4g} +- {flow[-1][1]:.2g} kg/s "
              f"({len(done)} emptied), blocked {k} [{blocked[-1][1]:.2f}, "
              f"{blocked[-1][2]:.2f}], packing {packing[-1][0]:.4f} +- {packing[-1][1]:.4f} m")
    if a.table:
        print_table(by, mus, flow, blocked, packing)
    fig, ax = plt.subplots(1, 3, figsize=(12, 3.8), dpi=120)
    ax[0].errorbar(mus, [f[0] for f in flow], yerr=[f[1] for f in flow], fmt="o-", capsize=4)
    ax[0].set_ylabel("flow rate of the runs that emptied (kg/s)")
    ax[1].errorbar(mus, [b[0] for b in blocked],
                   yerr=[[b[0] - b[1] for b in blocked], [b[2] - b[0] for b in blocked]],
                   fmt="o-", capsize=4, color="C3")
    ax[1].set_ylabel("share of runs blocked")
    ax[1].set_ylim(-0.05, 1.05)
    ax[2].errorbar(mus, [100 * p[0] for p in packing], yerr=[100 * p[1] for p in packing],
                   fmt="o-", capsize=4, color="C2")
    ax[2].set_ylabel("packing height (cm)")
    n = min(b[3] for b in blocked)
    for x in ax:
        x.set_xlabel("sliding friction mu (dice and walls)")
        x.axvline(0.28, color="grey", lw=0.8, ls=":")
        x.grid(alpha=0.3)
    fig.suptitle(f"322 rounded dice, 60-degree slice hopper, 12 cm orifice: {n} independent "
                 "runs per friction (dotted: the study's 0.28)", fontsize=10)
    fig.text(0.01, 0.01, "bars: standard errors (left, right); 95 % Wilson intervals (middle)",
             fontsize=7)
    fig.tight_layout(rect=(0, 0.04, 1, 0.95))
    fig.savefig(a.out)
    print(f"wrote {a.out}")


if __name__ == "__main__":
    main()
