#!/usr/bin/python3
"""Dice as sharp and as smoothed polyhedra, and the study's spheres (seeds.md study 5; issue 14):
from the archives of scenes/studies/sharp_vs_rounded_dice.toml and _spheres.toml, per
representation and half-angle: the runs' outcomes, the flow rate of the runs that were not
blocked (mean and standard error), the packing height, the pile-up left at rest in the hopper
and in the layer on its bottom walls when the discharge ended, and the CPU time per run;
a table (printed, and a CSV), a chart of those against the angle and of each representation's
cost against its flow rate, and a chart of the discharge curves and the pile-up over time.

    /usr/bin/python3 scripts/sharp_vs_rounded.py [--archives DIR ...] [--charts DIR] [--csv F]
        [--frames LABEL=FRAME.png ...]

--frames sets rendered frames side by side (sharp_vs_rounded_frames.png), for example the
final states of one seed at 90 degrees drawn by `facet render` (REPORT, *Sharp against
rounded*).
"""
import argparse
import collections
import csv
import math
import os
import statistics

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

import study  # noqa: E402  (scripts/study.py, beside this file: read_run)

HERE = os.path.dirname(os.path.abspath(__file__))
RESULTS = os.path.join(HERE, "..", "scenes", "studies", "results")
CHARTS = os.path.join(HERE, "..", "scenes", "studies", "charts")
KINDS = ("sharp", "rounded", "spheres")  # from the run's label, "sharp 60" etc.
COLOURS = {"sharp": "C3", "rounded": "C0", "spheres": "C2"}
NAMES = {"sharp": "sharp dice (volume law)", "rounded": "rounded dice (1 mm, default)",
         "spheres": "the study's spheres (r = 1 cm)"}


def msem(v):
    v = [x for x in v if x is not None and math.isfinite(x)]
    if not v:
        return math.nan, math.nan, 0
    return (statistics.fmean(v), statistics.stdev(v) / math.sqrt(len(v)) if len(v) > 1
            else math.nan, len(v))


def bar(x):
    """An error bar's half-length: none where one run gives no spread."""
    return x if math.isfinite(x) else 0.0


def read_run(d):
    """study.py's reading of a finished run (summary, CPU time), with every column of its
    discharge curve (the pile-up's too) in place of the fractions alone."""
    s = study.read_run(d)
    curve = []
    path = os.path.join(d, "discharge.csv")
    if os.path.exists(path):
        with open(path) as f:
            for row in csv.DictReader(f):
                curve.append({k: float(v) for k, v in row.items()})
    s["curve"] = curve
    return s


def collect(archives):
    """{(kind, angle): [run, ...]} from the archives' run folders ("sharp_60_seed3")."""
    by = collections.defaultdict(list)
    for a in archives:
        if not os.path.isdir(a):
            continue
        for name in sorted(os.listdir(a)):
            parts = name.split("_")
            if len(parts) != 3 or parts[0] not in KINDS or not parts[2].startswith("seed"):
                continue
            d = os.path.join(a, name)
            if not os.path.exists(os.path.join(d, "run.json")):
                continue
            by[(parts[0], int(parts[1]))].append(read_run(d))
    return by


def at_half(run, column):
    """A curve column (kg) as a share of all the mass when half the mass has passed the
    orifice (linear between samples; NaN if half never passed)."""
    cv = run["curve"]
    if not cv or cv[-1]["fraction_discharged"] <= 0:
        return math.nan
    total = cv[-1]["mass_discharged_kg"] / cv[-1]["fraction_discharged"]
    for p, q in zip(cv, cv[1:]):
        if p["fraction_past_orifice"] < 0.5 <= q["fraction_past_orifice"]:
            w = (0.5 - p["fraction_past_orifice"]) / (
                q["fraction_past_orifice"] - p["fraction_past_orifice"])
            return ((1 - w) * p[column] + w * q[column]) / total
    return math.nan


def summarise(runs):
    row = {"runs": len(runs)}
    outcomes = collections.Counter(r["status"] for r in runs)
    row["complete"] = outcomes.get("complete", 0)
    row["blocked"] = outcomes.get("blocked", 0)
    row["stopped"] = outcomes.get("stopped", 0)
    row["other"] = len(runs) - row["complete"] - row["blocked"] - row["stopped"]
    flowing = [r for r in runs if r["status"] in ("complete", "stopped")]
    for key, vals in (
            ("flow_kg_s", [r.get("flow_rate_kg_per_s") for r in flowing]),
            ("flow_past_orifice_kg_s", [r.get("flow_rate_past_orifice_kg_per_s")
                                        for r in flowing]),
            ("packing_m", [r.get("packing_height_m") for r in runs]),
            ("resting_at_end", [(r.get("resting_at_end") or {}).get("fraction_of_all")
                                for r in flowing]),
            ("wall_layer_at_end", [(r.get("resting_at_end") or {}).get(
                "wall_layer_fraction_of_all") for r in flowing]),
            ("resting_at_half", [at_half(r, "resting_mass_kg") for r in runs]),
            ("wall_layer_at_half", [at_half(r, "wall_layer_resting_mass_kg") for r in runs]),
            ("cpu_min", [r["cpu_time_s"] / 60 for r in runs if r.get("cpu_time_s")])):
        row[key], row[key + "_sem"], _ = msem(vals)
    return row


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--archives", nargs="+",
                    default=[os.path.join(RESULTS, "sharp_vs_rounded_dice_runs"),
                             os.path.join(RESULTS, "sharp_vs_rounded_spheres_runs")])
    ap.add_argument("--charts", default=CHARTS)
    ap.add_argument("--csv", default=os.path.join(RESULTS, "sharp_vs_rounded.csv"))
    ap.add_argument("--stiff", default=os.path.join(RESULTS, "sharp_vs_rounded_stiff_runs"),
                    help="the archive of sharp_vs_rounded_stiff.toml (kn x 4 at 60 degrees)")
    ap.add_argument("--frames", nargs="*", default=[], metavar="LABEL=FRAME.png")
    a = ap.parse_args()
    if a.frames:
        tile(a.frames, os.path.join(a.charts, "sharp_vs_rounded_frames.png"))
    by = collect(a.archives)
    if not by:
        raise SystemExit("sharp_vs_rounded: error: no finished runs in " + ", ".join(a.archives))
    angles = sorted({k[1] for k in by})
    rows = []
    print("| angle | representation | runs | complete / stopped / blocked / other | flow rate "
          "(kg/s, not blocked) | packing (m) | at rest at half out (% of all) | of it on the "
          "bottom walls' layer (%) | at rest at the end (%) | of it on the layer (%) | CPU per "
          "run (min) |")
    print("|---|---|---|---|---|---|---|---|---|---|---|")
    for ang in angles:
        for kind in KINDS:
            runs = by.get((kind, ang))
            if not runs:
                continue
            r = summarise(runs)
            r["half_angle_deg"], r["representation"] = ang, kind
            rows.append(r)
            print(f"| {ang} | {kind} | {r['runs']} | {r['complete']} / {r['stopped']} / "
                  f"{r['blocked']} / {r['other']} | {r['flow_kg_s']:.3f} +- "
                  f"{r['flow_kg_s_sem']:.3f} | {r['packing_m']:.4f} +- {r['packing_m_sem']:.4f} "
                  f"| {100 * r['resting_at_half']:.1f} +- {100 * r['resting_at_half_sem']:.1f} | "
                  f"{100 * r['wall_layer_at_half']:.1f} +- "
                  f"{100 * r['wall_layer_at_half_sem']:.1f} "
                  f"| {100 * r['resting_at_end']:.1f} +- {100 * r['resting_at_end_sem']:.1f} | "
                  f"{100 * r['wall_layer_at_end']:.1f} +- {100 * r['wall_layer_at_end_sem']:.1f} "
                  f"| {r['cpu_min']:.2f} |")
    # Flow-rate ratios to the spheres at each angle (the runs not blocked), with the standard
    # error of the ratio from the two means' (first order).
    print("\n| angle | sharp / spheres | rounded / spheres | sharp / rounded |")
    print("|---|---|---|---|")
    ratios = []
    for ang in angles:
        row = {r["representation"]: r for r in rows if r["half_angle_deg"] == ang}
        cells = []
        for num, den in (("sharp", "spheres"), ("rounded", "spheres"), ("sharp", "rounded")):
            if num in row and den in row:
                m1, e1 = row[num]["flow_kg_s"], row[num]["flow_kg_s_sem"]
                m2, e2 = row[den]["flow_kg_s"], row[den]["flow_kg_s_sem"]
                q = m1 / m2
                e = q * math.hypot(e1 / m1, e2 / m2)
                cells.append(f"{q:.3f} +- {e:.3f}")
                ratios.append({"half_angle_deg": ang, "ratio": f"{num}/{den}", "value": q,
                               "sem": e})
            else:
                cells.append("-")
        print(f"| {ang} | " + " | ".join(cells) + " |")
    # The stiffness check: the same at 60 degrees with kn x 4 (sharp_vs_rounded_stiff.toml).
    stiff = collections.defaultdict(list)
    if os.path.isdir(a.stiff):
        for name in sorted(os.listdir(a.stiff)):
            kind = name.split("_")[0]
            if kind in KINDS and os.path.exists(os.path.join(a.stiff, name, "run.json")):
                stiff[kind].append(read_run(os.path.join(a.stiff, name)))
    if stiff:
        print("\nkn x 4 at 60 degrees (sharp_vs_rounded_stiff.toml), runs not blocked:")
        flows = {}
        for kind, runs in sorted(stiff.items()):
            r = summarise(runs)
            flows[kind] = (r["flow_kg_s"], r["flow_kg_s_sem"])
            print(f"  {kind}: {r['runs']} runs ({r['complete']} complete, {r['stopped']} stopped, "
                  f"{r['blocked']} blocked), flow {r['flow_kg_s']:.3f} +- "
                  f"{r['flow_kg_s_sem']:.3f} kg/s, packing {r['packing_m']:.4f} m, "
                  f"CPU {r['cpu_min']:.1f} min a run")
        if "sharp" in flows and "rounded" in flows:
            (m1, e1), (m2, e2) = flows["sharp"], flows["rounded"]
            print(f"  sharp / rounded: {m1 / m2:.3f} +- {m1 / m2 * math.hypot(e1 / m1, e2 / m2):.3f}")
    cpu_h = sum(r["cpu_time_s"] for runs in by.values() for r in runs if r.get("cpu_time_s")) / 3600
    print(f"\n{sum(len(v) for v in by.values())} runs, {cpu_h:.2f} CPU hours")
    keys = ["half_angle_deg", "representation"] + [k for k in rows[0] if k not in (
        "half_angle_deg", "representation")]
    os.makedirs(os.path.dirname(os.path.abspath(a.csv)), exist_ok=True)
    with open(a.csv + ".partial", "w", newline="") as f:
        w = csv.DictWriter(f, keys)
        w.writeheader()
        for r in rows:
            w.writerow({k: (f"{v:.6g}" if isinstance(v, float) else v) for k, v in r.items()})
    os.replace(a.csv + ".partial", a.csv)
    ratio_csv = a.csv.replace(".csv", "_flow_ratios.csv")
    with open(ratio_csv + ".partial", "w", newline="") as f:
        w = csv.DictWriter(f, ["half_angle_deg", "ratio", "value", "sem"])
        w.writeheader()
        for r in ratios:
            w.writerow({k: (f"{v:.6g}" if isinstance(v, float) else v) for k, v in r.items()})
    os.replace(ratio_csv + ".partial", ratio_csv)

    # The measures against the angle, and each representation's cost against its flow rate.
    fig, axes = plt.subplots(2, 3, figsize=(15, 8), dpi=110)
    panels = [("flow_kg_s", 1, "flow rate, runs not blocked (kg/s)"),
              ("packing_m", 100, "packing height before opening (cm)"),
              None,
              ("resting_at_end", 100, "left at rest in the hopper at the end (% of the mass)"),
              ("resting_at_half", 100, "at rest in the hopper at half out (% of the mass)"),
              ("wall_layer_at_half", 100, "of it on the bottom walls' layer (% of the mass)")]
    for j, kind in enumerate(KINDS):
        rs = [r for r in rows if r["representation"] == kind]
        if not rs:
            continue
        x = [r["half_angle_deg"] + (j - 1) * 1.5 for r in rs]
        for ax, panel in zip(axes.flat, panels):
            if panel is None:
                continue
            key, scale, _ = panel
            ax.errorbar(x, [scale * r[key] for r in rs],
                        yerr=[scale * bar(r[key + "_sem"]) for r in rs], fmt="o-", capsize=4,
                        color=COLOURS[kind], label=NAMES[kind])
        for r in rs:
            axes[0][2].errorbar(r["cpu_min"], r["flow_kg_s"], yerr=bar(r["flow_kg_s_sem"]),
                                linestyle="none", capsize=3, color=COLOURS[kind],
                                marker={30: "v", 60: "o", 90: "s"}.get(r["half_angle_deg"], "o"))
            axes[0][2].annotate(f"{r['half_angle_deg']}", (r["cpu_min"], r["flow_kg_s"]),
                                textcoords="offset points", xytext=(5, 3), fontsize=8)
    for ax, panel in zip(axes.flat, panels):
        if panel is None:
            continue
        ax.set_ylabel(panel[2], fontsize=9)
        ax.set_xlabel("hopper half-angle (deg)")
        ax.set_xticks(angles)
    axes[0][0].legend(fontsize=8)
    axes[0][2].set_xscale("log")
    axes[0][2].set_xlabel("CPU time per run (min, one thread; log)")
    axes[0][2].set_ylabel("flow rate (kg/s); labels: half-angle", fontsize=9)
    axes[0][2].set_title("cost against answer", fontsize=9)
    n = min(r["runs"] for r in rows)
    fig.suptitle("322 dice sharp and rounded, and 322 spheres, slice hopper, 12 cm orifice: "
                 f"mean and standard error over {n} or more seeds", fontsize=10)
    fig.tight_layout()
    out = os.path.join(a.charts, "sharp_vs_rounded.png")
    fig.savefig(out + ".partial.png")
    os.replace(out + ".partial.png", out)

    # The discharge curves (mean and spread over the seeds) and the pile-up on the bottom
    # walls over time, per angle.
    fig, ax = plt.subplots(2, len(angles), figsize=(5 * len(angles), 7), dpi=110, squeeze=False)
    for c, ang in enumerate(angles):
        for kind in KINDS:
            runs = [r for r in by.get((kind, ang), []) if r["curve"]]
            if not runs:
                continue
            t_end = max(r["curve"][-1]["time_since_open_s"] for r in runs)
            grid = [k * 0.01 for k in range(int(t_end / 0.01) + 1)]
            past, layer = [], []
            for r in runs:
                cv = r["curve"]
                e = cv[-1]
                total = (e["mass_discharged_kg"] / e["fraction_discharged"]
                         if e["fraction_discharged"] > 0 else math.nan)
                t = [p["time_since_open_s"] for p in cv]
                past.append(hold(t, [p["fraction_past_orifice"] for p in cv], grid))
                layer.append(hold(t, [100 * p["wall_layer_resting_mass_kg"] / total for p in cv],
                                  grid))
            for row, ys in ((0, past), (1, layer)):
                mean = [statistics.fmean(v) for v in zip(*ys)]
                sd = [statistics.stdev(v) if len(v) > 1 else 0.0 for v in zip(*ys)]
                ax[row][c].plot(grid, mean, color=COLOURS[kind], lw=1.2,
                                label=f"{NAMES[kind]}, {len(runs)} runs")
                ax[row][c].fill_between(grid, [m - d for m, d in zip(mean, sd)],
                                        [m + d for m, d in zip(mean, sd)], color=COLOURS[kind],
                                        alpha=0.2, lw=0)
        ax[0][c].set_title(f"half-angle {ang} deg", fontsize=10)
        ax[0][c].set_ylabel("fraction past the orifice")
        ax[1][c].set_ylabel("at rest on the bottom walls' layer (% of the mass)")
        ax[1][c].set_xlabel("time since the gate began to open (s)")
        ax[1][c].set_ylim(bottom=0)
    ax[0][0].legend(fontsize=8)
    fig.suptitle("Discharge curves and the pile-up on the bottom walls: mean over the seeds, band "
                 "+- one standard deviation (a run that ended holds its last value)", fontsize=10)
    fig.tight_layout()
    out = os.path.join(a.charts, "sharp_vs_rounded_curves.png")
    fig.savefig(out + ".partial.png")
    os.replace(out + ".partial.png", out)


def tile(frames, out):
    """Frames side by side, each titled with its label."""
    pairs = []
    for f in frames:
        if "=" not in f:
            raise SystemExit(f"sharp_vs_rounded: error: --frames {f!r}: expected LABEL=FRAME.png")
        label, path = f.split("=", 1)
        try:
            pairs.append((label, plt.imread(path)))
        except (OSError, SyntaxError, ValueError) as e:
            raise SystemExit(f"sharp_vs_rounded: error: --frames {path}: {e}")
    fig, ax = plt.subplots(1, len(pairs), figsize=(4.2 * len(pairs), 5.6), dpi=120,
                           squeeze=False)
    for k, (label, img) in enumerate(pairs):
        ax[0][k].imshow(img)
        ax[0][k].set_title(label, fontsize=9)
        ax[0][k].axis("off")
    fig.tight_layout()
    fig.savefig(out + ".partial.png")
    os.replace(out + ".partial.png", out)


def hold(t, y, grid):
    """y(t) on the grid: linear between samples, held past the ends."""
    out, k = [], 0
    for g in grid:
        while k + 1 < len(t) and t[k + 1] <= g:
            k += 1
        if g <= t[0]:
            out.append(y[0])
        elif k + 1 >= len(t):
            out.append(y[-1])
        else:
            w = (g - t[k]) / (t[k + 1] - t[k]) if t[k + 1] > t[k] else 0
            out.append((1 - w) * y[k] + w * y[k + 1])
    return out


if __name__ == "__main__":
    main()
