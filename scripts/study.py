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
With `prepare = [overrides]`, each seed's starting state (e.g. its settled packing) is made
once and every setting starts from it (`facet run --from`), so settings are compared on the
same packing. `cost` is "wall_time" (default), "cpu_time" (the run's own CPU time, which other
work on the machine does not inflate) or "steps".
Writes DIR/runs.csv (one row per run), DIR/settings.csv (means over seeds, and for discharge
studies the verdict against 2 % of the reference's flow rate), DIR/*.png (error against cost)
and keeps each run's outputs in DIR/runs/.
"""
import argparse
import bisect
import concurrent.futures
import csv
import json
import math
import os
import re
import shutil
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
    known = {"name", "scene", "facet", "seeds", "metric", "reference", "setting", "notes", "cost",
             "prepare"}
    for k in spec:
        if k not in known:
            fail(f"{path}: unknown key '{k}' (known: {', '.join(sorted(known))})")
    for k in ("scene", "setting"):
        if k not in spec:
            fail(f"{path}: missing '{k}'")
    if spec.get("cost", "wall_time") not in ("wall_time", "cpu_time", "steps"):
        fail(f"{path}: cost = '{spec['cost']}': expected \"wall_time\", \"cpu_time\" or "
             "\"steps\"")
    if spec.get("metric", "measured") not in ("measured", "discharge"):
        fail(f"{path}: metric = '{spec['metric']}': expected \"measured\" or \"discharge\"")
    here = os.path.dirname(os.path.abspath(path))
    spec["scene"] = os.path.normpath(os.path.join(here, spec["scene"]))
    if not os.path.exists(spec["scene"]):
        fail(f"{path}: scene {spec['scene']}: no such file")
    labels = set()
    for s in spec["setting"]:
        for k in s:
            if k not in ("label", "set", "group", "x", "against"):
                fail(f"{path}: [[setting]] unknown key '{k}' (known: label, set, group, x, "
                     "against)")
        if "label" not in s or s["label"] in labels:
            fail(f"{path}: every [[setting]] needs a unique label")
        labels.add(s["label"])
    if spec.get("metric") == "discharge" and spec.get("reference") not in labels:
        fail(f"{path}: metric \"discharge\" needs reference = the label of a [[setting]]")
    for s in spec["setting"]:
        if "against" in s and s["against"] not in labels:
            fail(f"{path}: [[setting]] '{s['label']}': against = '{s['against']}' is not the "
                 "label of a [[setting]]")
    if "prepare" in spec and not isinstance(spec["prepare"], list):
        fail(f"{path}: prepare must be a list of --set overrides, e.g. "
             "['scene.stages=[\"fill\",\"settle\"]']")
    return spec


def slug(text):
    return re.sub(r"[^A-Za-z0-9]+", "_", text).strip("_")


# Threads per run: one when several runs share the machine (--jobs > 1), else every core.
RUN_THREADS = 0


def run_one(facet, scene, out, sets, seed, reuse=False, start=None):
    if reuse and os.path.exists(os.path.join(out, "summary.json")):
        return read_run(out)
    # --replace: a run that did not finish before (no summary) starts again from nothing.
    cmd = [facet, "run", scene, "--quiet", "--replace", "--out", out, "--threads",
           str(RUN_THREADS),
           "--set", f"scene.seed={seed}",
           "--set", "output.snapshot_interval=0", "--set", "output.vtk=false",
           "--set", "render.fps=0"]
    if start:
        cmd += ["--from", start]
    for s in sets:
        cmd += ["--set", s]
    os.makedirs(out, exist_ok=True)
    with open(os.path.join(out, "stderr.txt"), "w") as err:
        p = subprocess.Popen(cmd, stdout=subprocess.DEVNULL, stderr=err)
        # The run's own CPU time: a cost that other work on the machine does not inflate.
        _, _, usage = os.wait4(p.pid, 0)
    cpu = usage.ru_utime + usage.ru_stime
    if not os.path.exists(os.path.join(out, "summary.json")):
        with open(os.path.join(out, "stderr.txt")) as f:
            lines = f.read().strip().splitlines()
        return {"status": "error", "message": lines[-1:] or ["no output"]}
    with open(os.path.join(out, "cpu_time_s"), "w") as f:
        f.write(f"{cpu}\n")
    return read_run(out)


def read_run(out):
    with open(os.path.join(out, "summary.json")) as f:
        j = json.load(f)
    cpu = os.path.join(out, "cpu_time_s")
    j["cpu_time_s"] = float(open(cpu).read()) if os.path.exists(cpu) else j.get("wall_time_s")
    curve = []
    path = os.path.join(out, "discharge.csv")
    if os.path.exists(path):
        with open(path) as f:
            for row in csv.DictReader(f):
                curve.append((float(row["time_since_open_s"]), float(row["fraction_discharged"])))
    j["curve"] = curve
    return j


def at_time(c, t):
    """A curve [(time, fraction)] at time t, linear between samples, held past its ends."""
    if t <= c[0][0]:
        return c[0][1]
    i = bisect.bisect_left(c, (t, -math.inf))
    if i >= len(c):
        return c[-1][1]
    (t0, f0), (t1, f1) = c[i - 1], c[i]
    return f0 + (f1 - f0) * (t - t0) / (t1 - t0) if t1 > t0 else f1


def curve_gap(a, b):
    """Largest difference in fraction discharged between two curves, over the union of times."""
    if not a or not b:
        return math.nan
    times = sorted({t for t, _ in a} | {t for t, _ in b})
    return max(abs(at_time(a, t) - at_time(b, t)) for t in times)


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawTextHelpFormatter)
    ap.add_argument("spec")
    ap.add_argument("--out")
    ap.add_argument("--jobs", type=int, default=os.cpu_count() or 1)
    ap.add_argument("--facet", default=None)
    ap.add_argument("--reuse", action="store_true",
                    help="keep runs whose outputs exist in DIR/runs (re-chart without rerunning)")
    args = ap.parse_args()
    global RUN_THREADS
    RUN_THREADS = 1 if args.jobs > 1 else 0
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
    # Run a copy of the program, so that rebuilding it during a long study changes nothing.
    copy = os.path.join(out, "facet")
    shutil.copy2(facet, copy)
    facet = copy
    starts = {seed: None for seed in seeds}
    if "prepare" in spec:
        # One packing per seed, made once (e.g. fill and settle); every setting starts from it,
        # so the settings are compared on the same packing.
        print(f"study {name}: preparing {len(seeds)} packings ({' '.join(spec['prepare'])})",
              file=sys.stderr)
        with concurrent.futures.ThreadPoolExecutor(max_workers=args.jobs) as ex:
            dirs = {seed: os.path.join(out, "runs", f"prepare_seed{seed}") for seed in seeds}
            futs = {ex.submit(run_one, facet, spec["scene"], dirs[seed], spec["prepare"], seed,
                              args.reuse): seed for seed in seeds}
            for fut in concurrent.futures.as_completed(futs):
                seed = futs[fut]
                r = fut.result()
                snap = os.path.join(dirs[seed], "settled.facet")
                if not os.path.exists(snap):
                    fail(f"preparing seed {seed}: no {snap} ({r.get('status')}: "
                         f"{r.get('message')}); does the prepare run include a settle stage?")
                print(f"  packing for seed {seed}: {r.get('status')} "
                      f"({r.get('wall_time_s', 0):.1f} s)", file=sys.stderr)
                starts[seed] = snap
    jobs = [(s, seed) for s in spec["setting"] for seed in seeds]
    print(f"study {name}: {len(spec['setting'])} settings x {len(seeds)} seeds = {len(jobs)} runs "
          f"of {spec['scene']}, {args.jobs} at a time", file=sys.stderr)
    results = {}
    with concurrent.futures.ThreadPoolExecutor(max_workers=args.jobs) as ex:
        futs = {ex.submit(run_one, facet, spec["scene"],
                          os.path.join(out, "runs", f"{slug(s['label'])}_seed{seed}"),
                          s.get("set", []), seed, args.reuse, starts[seed]): (s["label"], seed)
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
                   "wall_time_s": r.get("wall_time_s", math.nan),
                   "cpu_time_s": r.get("cpu_time_s", math.nan), "steps": r.get("steps", math.nan),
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

    def sem(vals):
        vals = [v for v in vals if not math.isnan(v)]
        return statistics.stdev(vals) / math.sqrt(len(vals)) if len(vals) > 1 else math.nan

    def wilson(k, n, z=1.96):
        """95 % Wilson score interval of a proportion k / n."""
        if n == 0:
            return math.nan, math.nan
        p = k / n
        c = (p + z * z / (2 * n)) / (1 + z * z / n)
        h = z * math.sqrt(p * (1 - p) / n + z * z / (4 * n * n)) / (1 + z * z / n)
        return max(0.0, c - h), min(1.0, c + h)

    def sign_test(a, b):
        """Exact two-sided binomial test of a against b discordant pairs (McNemar)."""
        n = a + b
        if n == 0:
            return 1.0
        k = min(a, b)
        p = sum(math.comb(n, i) for i in range(k + 1)) / 2 ** n
        return min(1.0, 2 * p)

    def mean_curve(runs):
        """The fraction discharged against time, averaged over runs (a run that ended holds
        its last value)."""
        curves = [r.get("curve") for r in runs if r.get("curve")]
        if not curves:
            return []
        times = sorted({t for c in curves for t, _ in c})
        return [(t, statistics.fmean(at_time(c, t) for c in curves)) for t in times]

    by_seed = {(r["label"], r["seed"]): r for r in rows}
    # With a prepared packing per seed, settings are compared pair by pair on the same
    # packing; otherwise each run poured its own, and the means are compared.
    paired = "prepare" in spec
    ref_label = spec.get("reference")

    def ensemble(label, mine, against):
        """What the seeds say together: the flow rate over the runs that emptied the silo (or
        flowed until only dead zones were left), its difference from the reference's (paired
        by seed on the same packing where the study prepares one, else mean against mean),
        how many runs blocked, and the gap between the seed-averaged curves.
        The verdict against the 2 % target: 'within' if the difference and twice its standard
        error are inside 2 %, 'differs' if the difference less twice its error is outside it,
        'likely within' if the difference is inside 2 % and its standard error under 2 %, else
        'undecided' (the noise is larger than the question). A setting with `against`
        is paired with that setting instead: a control (the same method, perturbed by a
        negligible amount) measures how far chaos alone moves one packing's flow rate."""
        flowed = ("complete", "stopped")  # emptied, or ran until only dead zones were left
        done = [r for r in mine if r["status"] in flowed]
        flows = [r["flow_kg_s"] for r in done]
        pairs = []
        for r in done:
            ref = by_seed.get((against, r["seed"]))
            if ref and ref["status"] in flowed and ref["flow_kg_s"] > 0:
                pairs.append(r["flow_kg_s"] / ref["flow_kg_s"] - 1)
        d = mean(pairs)
        e = sem(pairs)
        if not paired:
            # Independent packings (each setting pours its own): the two means and their
            # standard errors, not pairs.
            theirs = [by_seed[(against, sd)]["flow_kg_s"] for sd in seeds
                      if by_seed[(against, sd)]["status"] in flowed]
            mt, m0 = mean(flows), mean(theirs)
            d = mt / m0 - 1 if m0 else math.nan
            e = math.hypot(sem(flows), sem(theirs)) / m0 if m0 else math.nan
        failed = sorted({r["status"] for r in mine} - {"complete", "stopped", "blocked"})
        packs = [r["packing_m"] for r in mine if not math.isnan(r["packing_m"])]
        if label == ref_label:
            verdict = "reference"
            d, e = 0.0, math.nan
        elif failed:
            verdict = "failed (" + ", ".join(failed) + f" in {sum(r['status'] in failed for r in mine)}"
            verdict += f" of {len(mine)} runs)"
        elif (len(pairs) if paired else min(len(flows), len(theirs))) < 2:
            verdict = "undecided (fewer than 2 runs that flowed)"
        elif abs(d) + 2 * e <= 0.02:
            verdict = "within 2 %"
        elif abs(d) - 2 * e > 0.02:
            verdict = "differs"
        elif abs(d) <= 0.02 and e <= 0.02:
            verdict = "likely within 2 %"  # the mean is inside, its error not yet small enough
        else:
            verdict = "undecided"
        gap = curve_gap(mean_curve([results[(label, sd)] for sd in seeds]),
                        mean_curve([results[(ref_label, sd)] for sd in seeds]))
        # Blocking: the fraction with its 95 % Wilson interval; paired by seed on the same
        # packing, the discordant pairs (blocked here and not in the reference, and the
        # reverse) and the exact two-sided McNemar (sign) test on them.
        nb = sum(r["status"] == "blocked" for r in mine)
        lo, hi = wilson(nb, len(mine))
        only_here = only_ref = 0
        if paired:
            for r in mine:
                ref = by_seed.get((against, r["seed"]))
                if ref:
                    here_b, ref_b = r["status"] == "blocked", ref["status"] == "blocked"
                    only_here += here_b and not ref_b
                    only_ref += ref_b and not here_b
        block = {"blocked_fraction": nb / len(mine) if mine else math.nan,
                 "blocked_ci95_low": lo, "blocked_ci95_high": hi,
                 "blocked_only_here": only_here, "blocked_only_reference": only_ref,
                 "blocked_mcnemar_p": sign_test(only_here, only_ref)}
        return {**block, "emptied": len(done), "blocked": nb,
                "flow_mean_kg_s": mean(flows), "flow_sem_kg_s": sem(flows),
                "flow_paired_diff": d, "flow_paired_sem": e, "pairs": len(pairs),
                "mean_curve_gap": gap, "verdict": verdict,
                "packing_mean_m": mean(packs), "packing_sem_m": sem(packs)}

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
               "cpu_time_s": mean([r["cpu_time_s"] for r in mine]),
               "steps": mean([r["steps"] for r in mine]),
               "error": mean([r["error"] for r in mine]),
               "error_spread": spread([r["error"] for r in mine])}
        if metric == "discharge":
            row["flow_error"] = mean([r["flow_error"] for r in mine])
            row["packing_error"] = mean([r["packing_error"] for r in mine])
            row["fraction"] = mean([r["fraction"] for r in mine])
            row.update(ensemble(s["label"], mine, s.get("against", spec["reference"])))
            row["against"] = s.get("against", spec["reference"])
        else:
            row["value"] = mean([r["value"] for r in mine])
        settings.append(row)
    with open(os.path.join(out, "settings.csv"), "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=list(settings[0].keys()))
        w.writeheader()
        w.writerows(settings)

    # Chart: error against cost, one point per setting (mean over seeds, bars = spread).
    cost = spec.get("cost", "wall_time")
    ckey = {"wall_time": "wall_time_s", "cpu_time": "cpu_time_s", "steps": "steps"}[cost]
    if metric == "discharge":
        fig, (ax, ax2) = plt.subplots(1, 2, figsize=(12.5, 4.8), dpi=110)
    else:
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
    ax.set_xlabel({"wall_time": "wall time per run (s)", "cpu_time": "CPU time per run (s)",
                   "steps": "steps per run"}[cost])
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
    if metric == "discharge":
        # The seeds together: the flow rate's difference from the reference, paired by seed,
        # with twice its standard error; inside the band is within 2 %.
        for g in groups:
            pts = [s for s in settings if s["group"] == g and s["label"] != spec["reference"]
                   and s["pairs"] > 0]
            if not pts:
                continue
            ax2.errorbar([p[ckey] for p in pts], [100 * p["flow_paired_diff"] for p in pts],
                         yerr=[200 * p["flow_paired_sem"] if not math.isnan(p["flow_paired_sem"])
                               else 0 for p in pts], fmt="o", capsize=3, label=g or None)
            for p in pts:
                vs = "" if p["against"] == spec["reference"] else f", against {p['against']}"
                ax2.annotate(f"{p['label']} ({p['pairs']}{vs})",
                             (p[ckey], 100 * p["flow_paired_diff"]),
                             fontsize=7, xytext=(4, 3), textcoords="offset points")
        ax2.axhspan(-2, 2, color="green", alpha=0.12, label="within 2 %")
        ax2.axhline(0, color="grey", lw=0.8)
        ax2.set_xscale("log")
        ax2.set_xlabel(ax.get_xlabel())
        ax2.set_ylabel("flow rate against the reference (%), +- 2 standard errors")
        ax2.set_title("paired by seed on the same packing (number of pairs)" if paired else
                      "mean over independent packings (number of pairs of seeds that flowed)",
                      fontsize=9)
        ax2.legend(fontsize=7)
    fig.tight_layout(rect=(0, 0.04, 1, 1))
    chart = os.path.join(out, f"{name}.png")
    fig.savefig(chart)
    print(f"wrote {out}/runs.csv, {out}/settings.csv and {chart}", file=sys.stderr)
    for s in settings:
        extra = (f", flow {s['flow_error']:.3%}, packing {s['packing_error']:.3%}"
                 if metric == "discharge" else f", value {s['value']:.5g}")
        print(f"  {s['label']:<28} {s['statuses']:<20} wall {s['wall_time_s']:8.2f} s, CPU "
              f"{s['cpu_time_s']:8.2f} s  "
              f"error {s['error']:.3e} +- {s['error_spread']:.1e}{extra}")
    if noise:
        print(f"  noise (reference over seeds): curve {noise['curve_gap']:.3e}, flow "
              f"{noise['flow_rel_spread']:.2%}")
        print("  the seeds together (flow over the runs that emptied; difference " +
              ("paired by seed, on the same packing):" if paired else
               "of the means over independent packings):"))
        for s in settings:
            other = "the reference" if s["against"] == spec["reference"] else s["against"]
            count = f"{s['pairs']} pairs" if paired else f"{s['emptied']} runs"
            if not math.isnan(s["packing_mean_m"]):
                print(f"  {s['label']:<28} packing height {s['packing_mean_m']:.4f} +- "
                      f"{s['packing_sem_m']:.4f} m")
            print(f"  {s['label']:<28} emptied {s['emptied']}/{s['runs']}, flow "
                  f"{s['flow_mean_kg_s']:.4g} +- {s['flow_sem_kg_s']:.2g} kg/s, against {other} "
                  f"{s['flow_paired_diff']:+.2%} +- {s['flow_paired_sem']:.2%} ({count}), "
                  f"seed-averaged curves {s['mean_curve_gap']:.3f}: {s['verdict']}")
        mains = [s for s in settings if s["against"] == spec["reference"] and
                 s["group"] != "control"]
        within = [s for s in mains if s["verdict"] == "within 2 %"]
        likely = [s for s in mains if s["verdict"] == "likely within 2 %"]
        open_ = [s for s in mains if s["verdict"].startswith("undecided")]
        if within:
            best = min(within, key=lambda s: s[ckey])
            print(f"  recommended: {best['label']} (the cheapest shown within 2 % of the "
                  f"reference's flow rate)")
        elif likely:
            best = min(likely, key=lambda s: s[ckey])
            print(f"  recommended: {best['label']} (the cheapest whose mean is within 2 % of the "
                  f"reference's flow rate, with a standard error under 2 %; not yet shown)")
        elif open_:
            best = min(open_, key=lambda s: s[ckey])
            print(f"  recommended: none shown within 2 %; the cheapest not shown to differ is "
                  f"{best['label']} (more seeds would decide)")


if __name__ == "__main__":
    main()
