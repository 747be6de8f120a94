#!/usr/bin/python3
"""facet study: run one scene across a grid of method settings and replicate seeds, measure
each run's error, and chart error against wall time.

    scripts/study.py scenes/studies/drop_sphere_dt.toml [--out DIR] [--jobs N]

(Debian's /usr/bin/python3 with python3-matplotlib, which scripts/install-deps.sh installs.)

A study file (TOML) names the scene, the seeds, the metric and the settings; each setting is a
list of `facet run --set` overrides. Metrics:
  measured   the scene's [measure] against its expected value (a closed form or an input)
  discharge  against the reference setting run with the same seed: the largest difference in
             fraction discharged over time, the flow rate and the packing height; the spread
             of the reference over the seeds says how large run-to-run noise is
Writes DIR/runs.csv (one row per run), DIR/settings.csv (means over seeds), DIR/*.png (error
against wall time) and keeps each run's outputs in DIR/runs/.
"""
import argparse
import concurrent.futures
import csv
import json
import math
import os
import re
import statistics
import subprocess
import sys
import tomllib

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402


def fail(msg):
    sys.exit(f"study: error: {msg}")


def load(path):
    try:
        with open(path, "rb") as f:
            spec = tomllib.load(f)
    except (OSError, tomllib.TOMLDecodeError) as e:
        fail(f"{path}: {e}")
    known = {"name", "scene", "facet", "seeds", "metric", "reference", "setting", "notes", "cost"}
    for k in spec:
        if k not in known:
            fail(f"{path}: unknown key '{k}' (known: {', '.join(sorted(known))})")
    for k in ("scene", "setting"):
        if k not in spec:
            fail(f"{path}: missing '{k}'")
    if spec.get("cost", "wall_time") not in ("wall_time", "steps"):
        fail(f"{path}: cost = '{spec['cost']}': expected \"wall_time\" or \"steps\"")
    if spec.get("metric", "measured") not in ("measured", "discharge"):
        fail(f"{path}: metric = '{spec['metric']}': expected \"measured\" or \"discharge\"")
    here = os.path.dirname(os.path.abspath(path))
    spec["scene"] = os.path.normpath(os.path.join(here, spec["scene"]))
    if not os.path.exists(spec["scene"]):
        fail(f"{path}: scene {spec['scene']}: no such file")
    labels = set()
    for s in spec["setting"]:
        for k in s:
            if k not in ("label", "set", "group", "x"):
                fail(f"{path}: [[setting]] unknown key '{k}' (known: label, set, group, x)")
        if "label" not in s or s["label"] in labels:
            fail(f"{path}: every [[setting]] needs a unique label")
        labels.add(s["label"])
    if spec.get("metric") == "discharge" and spec.get("reference") not in labels:
        fail(f"{path}: metric \"discharge\" needs reference = the label of a [[setting]]")
    return spec


def slug(text):
    return re.sub(r"[^A-Za-z0-9]+", "_", text).strip("_")


def run_one(facet, scene, out, sets, seed, reuse=False):
    if reuse and os.path.exists(os.path.join(out, "summary.json")):
        return read_run(out)
    cmd = [facet, "run", scene, "--quiet", "--out", out, "--set", f"scene.seed={seed}",
           "--set", "output.snapshot_interval=0", "--set", "output.vtk=false",
           "--set", "render.fps=0"]
    for s in sets:
        cmd += ["--set", s]
    p = subprocess.run(cmd, capture_output=True, text=True)
    if not os.path.exists(os.path.join(out, "summary.json")):
        return {"status": "error", "message": (p.stderr or p.stdout).strip().splitlines()[-1:]}
    return read_run(out)


def read_run(out):
    with open(os.path.join(out, "summary.json")) as f:
        j = json.load(f)
    curve = []
    path = os.path.join(out, "discharge.csv")
    if os.path.exists(path):
        with open(path) as f:
            for row in csv.DictReader(f):
                curve.append((float(row["time_since_open_s"]), float(row["fraction_discharged"])))
    j["curve"] = curve
    return j


def curve_gap(a, b):
    """Largest difference in fraction discharged between two curves, over the union of times."""
    if not a or not b:
        return math.nan

    def at(c, t):
        if t <= c[0][0]:
            return c[0][1]
        for (t0, f0), (t1, f1) in zip(c, c[1:]):
            if t <= t1:
                return f0 + (f1 - f0) * (t - t0) / (t1 - t0) if t1 > t0 else f1
        return c[-1][1]

    times = sorted({t for t, _ in a} | {t for t, _ in b})
    return max(abs(at(a, t) - at(b, t)) for t in times)


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawTextHelpFormatter)
    ap.add_argument("spec")
    ap.add_argument("--out")
    ap.add_argument("--jobs", type=int, default=os.cpu_count() or 1)
    ap.add_argument("--facet", default=None)
    ap.add_argument("--reuse", action="store_true",
                    help="keep runs whose outputs exist in DIR/runs (re-chart without rerunning)")
    args = ap.parse_args()
    spec = load(args.spec)
    name = spec.get("name", slug(os.path.splitext(os.path.basename(args.spec))[0]))
    out = args.out or os.path.join("out", "study_" + name)
    facet = args.facet or spec.get("facet") or os.path.join(
        os.path.dirname(os.path.abspath(__file__)), "..", "build", "facet")
    if not os.path.exists(facet):
        fail(f"{facet}: no facet program (build it first: cmake --build build)")
    seeds = spec.get("seeds", [1])
    metric = spec.get("metric", "measured")
    os.makedirs(os.path.join(out, "runs"), exist_ok=True)
    jobs = [(s, seed) for s in spec["setting"] for seed in seeds]
    print(f"study {name}: {len(spec['setting'])} settings x {len(seeds)} seeds = {len(jobs)} runs "
          f"of {spec['scene']}, {args.jobs} at a time", file=sys.stderr)
    results = {}
    with concurrent.futures.ThreadPoolExecutor(max_workers=args.jobs) as ex:
        futs = {ex.submit(run_one, facet, spec["scene"],
                          os.path.join(out, "runs", f"{slug(s['label'])}_seed{seed}"),
                          s.get("set", []), seed, args.reuse): (s["label"], seed)
                for s, seed in jobs}
        for n, fut in enumerate(concurrent.futures.as_completed(futs), 1):
            key = futs[fut]
            results[key] = fut.result()
            r = results[key]
            print(f"  [{n}/{len(jobs)}] {key[0]}, seed {key[1]}: {r.get('status')} "
                  f"({r.get('wall_time_s', 0):.1f} s)", file=sys.stderr)

    rows = []
    for s in spec["setting"]:
        for seed in seeds:
            r = results[(s["label"], seed)]
            row = {"label": s["label"], "group": s.get("group", ""), "x": s.get("x", ""),
                   "seed": seed, "status": r.get("status"), "message": r.get("message", ""),
                   "wall_time_s": r.get("wall_time_s", math.nan), "steps": r.get("steps", math.nan),
                   "dt_s": r.get("dt_s", math.nan)}
            if metric == "measured":
                m = r.get("measured") or {}
                v, e = m.get("value"), m.get("expected")
                row["value"] = v if v is not None else math.nan
                row["expected"] = e if e is not None else math.nan
                row["error"] = abs(v - e) / e if v is not None and e else math.nan
            else:
                ref = results[(spec["reference"], seed)]
                row["fraction"] = r.get("fraction_discharged", math.nan)
                row["flow_kg_s"] = r.get("flow_rate_kg_per_s", math.nan)
                row["packing_m"] = r.get("packing_height_m") or math.nan
                row["curve_gap"] = curve_gap(r.get("curve"), ref.get("curve"))
                rf = ref.get("flow_rate_kg_per_s") or math.nan
                row["flow_error"] = abs(row["flow_kg_s"] - rf) / rf if rf else math.nan
                rp = ref.get("packing_height_m") or math.nan
                row["packing_error"] = abs(row["packing_m"] - rp) / rp if rp else math.nan
                row["error"] = row["curve_gap"]
            rows.append(row)
    with open(os.path.join(out, "runs.csv"), "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=list(rows[0].keys()))
        w.writeheader()
        w.writerows(rows)

    def mean(vals):
        vals = [v for v in vals if isinstance(v, (int, float)) and not math.isnan(v)]
        return statistics.fmean(vals) if vals else math.nan

    def spread(vals):
        vals = [v for v in vals if isinstance(v, (int, float)) and not math.isnan(v)]
        return statistics.stdev(vals) if len(vals) > 1 else 0.0

    settings = []
    noise = {}
    if metric == "discharge":
        refs = [results[(spec["reference"], seed)] for seed in seeds]
        # Noise: how much the reference itself differs between seeds.
        gaps = [curve_gap(a.get("curve"), b.get("curve")) for i, a in enumerate(refs)
                for b in refs[i + 1:]]
        flows = [r.get("flow_rate_kg_per_s") for r in refs]
        noise = {"curve_gap": mean(gaps), "flow_rel_spread": spread(flows) / mean(flows)
                 if mean(flows) else math.nan}
    for s in spec["setting"]:
        mine = [r for r in rows if r["label"] == s["label"]]
        row = {"label": s["label"], "group": s.get("group", ""), "x": s.get("x", ""),
               "runs": len(mine), "ok": sum(r["status"] in ("complete", "blocked", "stopped")
                                              for r in mine),
               "statuses": " ".join(sorted({str(r["status"]) for r in mine})),
               "wall_time_s": mean([r["wall_time_s"] for r in mine]),
               "steps": mean([r["steps"] for r in mine]),
               "error": mean([r["error"] for r in mine]),
               "error_spread": spread([r["error"] for r in mine])}
        if metric == "discharge":
            row["flow_error"] = mean([r["flow_error"] for r in mine])
            row["packing_error"] = mean([r["packing_error"] for r in mine])
            row["fraction"] = mean([r["fraction"] for r in mine])
        else:
            row["value"] = mean([r["value"] for r in mine])
        settings.append(row)
    with open(os.path.join(out, "settings.csv"), "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=list(settings[0].keys()))
        w.writeheader()
        w.writerows(settings)

    # Chart: error against cost, one point per setting (mean over seeds, bars = spread).
    cost = spec.get("cost", "wall_time")
    ckey = "wall_time_s" if cost == "wall_time" else "steps"
    fig, ax = plt.subplots(figsize=(7, 4.5), dpi=120)
    groups = sorted({s["group"] for s in settings})
    ok = [s for s in settings if s["ok"] == s["runs"] and s["label"] != spec.get("reference")]
    for g in groups:
        pts = [s for s in ok if s["group"] == g and not math.isnan(s["error"])]
        if not pts:
            continue
        ax.errorbar([p[ckey] for p in pts], [max(p["error"], 1e-6) for p in pts],
                    yerr=[p["error_spread"] for p in pts], fmt="o", capsize=3, label=g or None)
        for p in pts:
            ax.annotate(p["label"], (p[ckey], max(p["error"], 1e-6)), fontsize=7,
                        xytext=(4, 3), textcoords="offset points")
    failed = [s for s in settings if s["ok"] < s["runs"]]
    ax.set_xscale("log")
    ax.set_yscale("log")
    ax.set_xlabel("wall time per run (s)" if cost == "wall_time" else "steps per run")
    ax.set_ylabel("relative error of the measurement" if metric == "measured"
                  else "largest difference in fraction discharged")
    if noise:
        ax.axhline(max(noise["curve_gap"], 1e-6), color="grey", ls="--", lw=1,
                   label="seed-to-seed noise of the reference")
    ax.axhline(0.02, color="red", ls=":", lw=1, label="2 %")
    ax.set_title(f"{name}: error against cost" +
                 (f" (reference: {spec['reference']})" if spec.get("reference") else ""), fontsize=9)
    if failed:
        fig.text(0.01, 0.01, "stopped by a guard in some or all runs, not shown: " +
                 "; ".join(f"{s['label']} ({s['statuses']})" for s in failed), fontsize=7)
    ax.legend(fontsize=7)
    fig.tight_layout(rect=(0, 0.04, 1, 1))
    chart = os.path.join(out, f"{name}.png")
    fig.savefig(chart)
    print(f"wrote {out}/runs.csv, {out}/settings.csv and {chart}", file=sys.stderr)
    for s in settings:
        extra = (f", flow {s['flow_error']:.3%}, packing {s['packing_error']:.3%}"
                 if metric == "discharge" else f", value {s['value']:.5g}")
        print(f"  {s['label']:<28} {s['statuses']:<20} wall {s['wall_time_s']:8.2f} s  "
              f"error {s['error']:.3e} +- {s['error_spread']:.1e}{extra}")
    if noise:
        print(f"  noise (reference over seeds): curve {noise['curve_gap']:.3e}, flow "
              f"{noise['flow_rel_spread']:.2%}")


if __name__ == "__main__":
    main()
