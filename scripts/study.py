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

Ensembles: `[grid]` gives lists of values for `--set` keys (e.g. hopper.orifice = [0.06,
0.07]); every combination, with the overrides in `set` and each [[setting]] if any, is run for
every seed (`seeds = 20` means 1 to 20); each [[extra_grid]] table (the same keys) adds its
combinations, e.g. larger orifices at one half-angle only. Every run is independent, and each
finished run keeps its summary and the overrides it ran with in DIR/runs/: rerunning the
command skips those (`--fresh` reruns them), so a grid can be run in pieces, over days. The
outputs are merged in the spec's order, whatever order the runs finished in. Runs go one per
core (--jobs), over the ranks of an MPI job (`mpirun -np N /usr/bin/python3 scripts/study.py
SPEC --mpi`: Debian's OpenMPI and python3-mpi4py; DIR on a filesystem every rank sees), or in
shards for a batch scheduler's job array (`--shard K/N`: runs K, K + N, K + 2N, ... of the
grid; a last call without --shard, or the shard that finds every run done, writes the merged
outputs).
`archive = DIR` also keeps each finished run's summary, discharge curve and CPU time (and
with `archive_bodies = true` its bodies.csv) in DIR (in the repository): a run found there is
not run again on another checkout or machine.
Metric `clogging` classifies each run (complete: the silo emptied, or only dead zones beside
the orifice were left; blocked: particles rest over the orifice; out of time) and writes,
per grid point, the probability of a complete discharge with its 95 % Wilson interval, B0 and
B100 and a logistic fit of that probability against the orifice (see clogging()).
"""
import argparse
import bisect
import collections
import concurrent.futures
import csv
import importlib.util
import itertools
import json
import math
import os
import re
import shutil
import statistics
import subprocess
import sys
import time
import tomllib

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import charts  # noqa: E402


def fail(msg):
    sys.exit(f"study: error: {msg}")


def load(path):
    try:
        with open(path, "rb") as f:
            spec = tomllib.load(f)
    except (OSError, tomllib.TOMLDecodeError) as e:
        fail(f"{path}: {e}")
    known = {"name", "scene", "facet", "seeds", "metric", "reference", "setting", "notes", "cost",
             "prepare", "grid", "set", "particles", "results", "compare_with", "archive",
             "archive_bodies", "group_by", "extra_grid", "bootstrap"}
    for k in spec:
        if k not in known:
            fail(f"{path}: unknown key '{k}' (known: {', '.join(sorted(known))})")
    if "scene" not in spec:
        fail(f"{path}: missing 'scene'")
    if "setting" not in spec and "grid" not in spec:
        fail(f"{path}: missing [[setting]] or [grid]: nothing to run")
    seeds = spec.get("seeds", [1])
    if isinstance(seeds, int) and not isinstance(seeds, bool):
        if seeds < 1:
            fail(f"{path}: seeds = {seeds}: expected a number of seeds >= 1 or a list of seeds")
        seeds = list(range(1, seeds + 1))
    if (not isinstance(seeds, list) or not seeds or
            not all(isinstance(x, int) and not isinstance(x, bool) for x in seeds) or
            len(set(seeds)) != len(seeds)):
        fail(f"{path}: seeds = {spec.get('seeds')!r}: expected a list of distinct integers or "
             "a count")
    spec["seeds"] = seeds
    if not isinstance(spec.get("set", []), list):
        fail(f"{path}: set must be a list of --set overrides, e.g. ['open.gate=\"slide\"']")
    grid = spec.get("grid", {})
    if not isinstance(grid, dict):
        fail(f"{path}: [grid] must be a table of key = [values]")
    # [[extra_grid]]: more points where the [grid]'s product is not enough, each table crossed
    # the same way and with the same keys (e.g. larger orifices at one half-angle only).
    extra = spec.get("extra_grid", [])
    if not isinstance(extra, list) or not all(isinstance(g, dict) for g in extra):
        fail(f"{path}: extra_grid must be [[extra_grid]] tables of key = [values], like [grid]")
    for i, g in enumerate(extra):
        if set(g) != set(grid):
            fail(f"{path}: [[extra_grid]] {i + 1} has the keys {sorted(g)}: expected the "
                 f"[grid]'s, {sorted(grid)}")
        extra[i] = {k: g[k] for k in grid}  # the [grid]'s order: the labels name them so
    for where, g in [("[grid]", grid)] + [(f"[[extra_grid]] {i + 1}", g)
                                           for i, g in enumerate(extra)]:
        for k, vals in g.items():
            if "." not in k:
                fail(f"{path}: {where} key '{k}': expected a scene key path such as "
                     "hopper.orifice")
            if (not isinstance(vals, list) or not vals or
                    not all(isinstance(v, (int, float, str, bool)) for v in vals)):
                fail(f"{path}: {where} {k} = {vals!r}: expected a non-empty list of numbers or "
                     "strings")
            if len(set(map(repr, vals))) != len(vals):
                fail(f"{path}: {where} {k} lists a value twice")
    if spec.get("metric") == "clogging" and "hopper.orifice" not in grid:
        fail(f"{path}: metric \"clogging\" needs hopper.orifice in [grid]")
    settings = spec.get("setting", [{"label": ""}])
    spec["setting"] = [s for g in [grid] + extra
                       for s in expand(settings, g, spec.get("set", []))]
    if spec.get("cost", "wall_time") not in ("wall_time", "cpu_time", "steps"):
        fail(f"{path}: cost = '{spec['cost']}': expected \"wall_time\", \"cpu_time\" or "
             "\"steps\"")
    if spec.get("bootstrap", "runs") not in ("runs", "seeds"):
        fail(f"{path}: bootstrap = {spec.get('bootstrap')!r}: expected \"runs\" (resample the "
             "runs at each orifice apart) or \"seeds\" (resample the seeds, each with its runs "
             "at every orifice)")
    if spec.get("metric", "measured") not in ("measured", "discharge", "clogging"):
        fail(f"{path}: metric = '{spec['metric']}': expected \"measured\", \"discharge\" or "
             "\"clogging\"")
    here = os.path.dirname(os.path.abspath(path))
    spec["scene"] = os.path.normpath(os.path.join(here, spec["scene"]))
    if not os.path.exists(spec["scene"]):
        fail(f"{path}: scene {spec['scene']}: no such file")
    labels = set()
    for s in spec["setting"]:
        for k in s:
            if k not in ("label", "set", "group", "x", "against", "values", "setting_label"):
                fail(f"{path}: [[setting]] unknown key '{k}' (known: label, set, group, x, "
                     "against)")
        if "label" not in s or not s["label"]:
            fail(f"{path}: every [[setting]] needs a label")
        if s["label"] in labels:
            fail(f"{path}: two settings (or grid points) are both '{s['label']}': each must "
                 "be run once (does an [[extra_grid]] repeat a [grid] point?)")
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
    if "archive" in spec:
        if "prepare" in spec:
            fail(f"{path}: archive and prepare: an archived run must not depend on a packing "
                 "kept only on one machine")
        spec["archive"] = os.path.normpath(os.path.join(here, spec["archive"]))
    return spec


def load_vocabulary():
    """python/facet/vocabulary.py, the module's and this tool's one description of a run
    (scene, overrides, seed), read without the compiled module."""
    path = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "python", "facet",
                        "vocabulary.py")
    spec = importlib.util.spec_from_file_location("facet_vocabulary", path)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


vocabulary = load_vocabulary()
toml_value = vocabulary.toml_value


def expand(settings, grid, common):
    """Every [[setting]] (or one unnamed one) crossed with every combination of the grid's
    values; each gets the common overrides, its own, then the grid's, and a label naming
    its grid values (e.g. "half_angle=60 orifice=0.12")."""
    out = []
    for s in settings:
        for combo in itertools.product(*grid.values()):
            values = dict(zip(grid.keys(), combo))
            words = [s["label"]] if s.get("label") else []
            words += [f"{k.split('.')[-1]}={v:g}" if isinstance(v, float) else
                      f"{k.split('.')[-1]}={v}" for k, v in values.items()]
            sets = list(common) + list(s.get("set", [])) + [f"{k}={toml_value(v)}"
                                                          for k, v in values.items()]
            out.append({**s, "label": " ".join(words), "set": sets, "values": values,
                        "setting_label": s.get("label", "")})
    return out


def slug(text):
    return re.sub(r"[^A-Za-z0-9]+", "_", text).strip("_")


# Threads per run: one when several runs share the machine (--jobs > 1), else every core.
RUN_THREADS = 0


# --fresh: rerun every run; --reuse: also keep finished runs made before runs recorded the
# overrides they ran with (older studies).
FRESH = False
REUSE_UNRECORDED = False


def run_record(scene, sets, seed, start):
    return {"scene": scene, "seed": seed, "set": list(sets), "from": start}


# A study's archive (`archive = DIR` in the spec, kept in the repository): each finished run's
# summary, discharge curve, CPU time and record, under the run's name. A run found there is
# not run again on any machine or checkout, so a grid of many CPU hours can be run over
# several sessions and machines. The record's scene is kept relative to the archive.
ARCHIVE = None
ARCHIVED = ("summary.json", "discharge.csv", "cpu_time_s")


def portable(record):
    return {**record, "scene": os.path.relpath(record["scene"], ARCHIVE)}


def archive_run(out, record):
    dest = os.path.join(ARCHIVE, os.path.basename(out))
    os.makedirs(dest, exist_ok=True)
    for name in ARCHIVED:
        if os.path.exists(os.path.join(out, name)):
            shutil.copyfile(os.path.join(out, name), os.path.join(dest, name + ".partial"))
            os.replace(os.path.join(dest, name + ".partial"), os.path.join(dest, name))
    with open(os.path.join(dest, "run.json.partial"), "w") as f:
        json.dump(portable(record), f, indent=1)
    os.replace(os.path.join(dest, "run.json.partial"), os.path.join(dest, "run.json"))


def restore_run(out, record):
    """Whether the archive holds this run; if so, its files are copied into `out`."""
    src = os.path.join(ARCHIVE, os.path.basename(out))
    try:
        with open(os.path.join(src, "run.json")) as f:
            if json.load(f) != portable(record):
                return False
        with open(os.path.join(src, "summary.json")) as f:
            if json.load(f).get("status") == "interrupted":  # archived before that was refused
                return False
    except (OSError, ValueError):
        return False
    os.makedirs(out, exist_ok=True)
    for name in ARCHIVED:
        if os.path.exists(os.path.join(src, name)):
            shutil.copyfile(os.path.join(src, name), os.path.join(out, name))
    with open(os.path.join(out, "run.json"), "w") as f:
        json.dump(record, f)
    return True


# An unfinished run's checkpoint (facet's OUT/checkpoint/) is copied into the archive too,
# each time facet writes a newer one, so that a run longer than a session goes on from it
# on another checkout or machine; the copy goes once the run is archived.
def archive_checkpoint(out, record):
    src = os.path.join(out, "checkpoint")
    dest = os.path.join(ARCHIVE, os.path.basename(out), "checkpoint")
    try:
        with open(os.path.join(src, "progress.json")) as f:
            progress = json.load(f)
        snap = progress["snapshot"]
        os.makedirs(dest, exist_ok=True)
        # The state first, then the progress file that names it (as facet writes them): a
        # copy cut short leaves the last whole one. facet may have moved on to a newer
        # snapshot meanwhile (the copy fails): the next one is copied then.
        shutil.copyfile(os.path.join(src, snap), os.path.join(dest, snap + ".partial"))
        os.replace(os.path.join(dest, snap + ".partial"), os.path.join(dest, snap))
        for name, value in (("progress.json", progress), ("started.json", portable(record))):
            with open(os.path.join(dest, name + ".partial"), "w") as f:
                json.dump(value, f)
            os.replace(os.path.join(dest, name + ".partial"), os.path.join(dest, name))
        for name in os.listdir(dest):
            if name.endswith(".facet") and name != snap:
                os.remove(os.path.join(dest, name))
    except (OSError, ValueError, KeyError):
        pass


def restore_checkpoint(out, record):
    """Copies the archive's checkpoint of this run into `out`, if there is one."""
    src = os.path.join(ARCHIVE, os.path.basename(out), "checkpoint")
    try:
        with open(os.path.join(src, "started.json")) as f:
            if json.load(f) != portable(record):
                return
        with open(os.path.join(src, "progress.json")) as f:
            snap = json.load(f)["snapshot"]
        dest = os.path.join(out, "checkpoint")
        shutil.rmtree(dest, ignore_errors=True)
        os.makedirs(dest)
        for name in (snap, "progress.json"):
            shutil.copyfile(os.path.join(src, name), os.path.join(dest, name))
        with open(os.path.join(out, "started.json"), "w") as f:
            json.dump(record, f)
    except (OSError, ValueError, KeyError):
        pass


def finished(out, record):
    """Whether `out` holds a finished run of exactly this record (an interrupted one is not)."""
    path = os.path.join(out, "summary.json")
    if FRESH or not os.path.exists(path):
        return False
    try:
        with open(path) as f:
            if json.load(f).get("status") == "interrupted":
                return False
    except (OSError, ValueError):
        return False
    rec = os.path.join(out, "run.json")
    if not os.path.exists(rec):
        return REUSE_UNRECORDED
    with open(rec) as f:
        return json.load(f) == record


def done_before(out, record):
    """Whether this run is done, here or in the study's archive (then restored here)."""
    if finished(out, record):
        if ARCHIVE and not FRESH and not os.path.exists(
                os.path.join(ARCHIVE, os.path.basename(out), "run.json")):
            archive_run(out, record)
        return True
    return bool(ARCHIVE) and not FRESH and restore_run(out, record)


def resumable(out, record):
    """The CPU time (s) that the checkpoint in `out` carries, if it is of this run; else None."""
    if FRESH:
        return None
    try:
        with open(os.path.join(out, "started.json")) as f:
            if json.load(f) != record:
                return None
        with open(os.path.join(out, "checkpoint", "progress.json")) as f:
            return float(json.load(f)["cpu_time_s"])
    except (OSError, ValueError, KeyError):
        return None


def run_one(facet, scene, out, sets, seed, start=None, anew=False):
    record = run_record(scene, sets, seed, start)
    if done_before(out, record):
        return read_run(out)
    # A run that did not finish before starts again from nothing (--replace), or, stopped
    # after writing a checkpoint (facet writes one every [output] checkpoint_interval of wall
    # time and when it is stopped by a signal), goes on from it (--resume): a run longer than
    # a session is made in pieces, the same bits as in one. Its CPU time is that of the
    # pieces up to the checkpoint (the checkpoint says) and of the last piece: what the run
    # costs, not the work lost after a checkpoint to a kill.
    # The run as the Python module describes it (facet.Run(scene, set, seed, threads,
    # start_from)), with no snapshots, ParaView files or frames.
    prior = None if anew else resumable(out, record)
    if prior is None and ARCHIVE and not FRESH and not anew:
        restore_checkpoint(out, record)
        prior = resumable(out, record)
    cmd = [facet, "run", scene, "--quiet", "--resume" if prior is not None else "--replace",
           "--out", out, "--set", "output.snapshot_interval=0", "--set", "output.vtk=false",
           "--set", "render.fps=0"]
    if start:
        cmd += ["--from", start]
    for s in vocabulary.overrides(sets, seed=seed, threads=RUN_THREADS):
        cmd += ["--set", s]
    os.makedirs(out, exist_ok=True)
    ckpt = os.path.join(out, "checkpoint", "progress.json")
    # What the run is, for a later piece to check before it resumes (facet checks too).
    with open(os.path.join(out, "started.json.partial"), "w") as f:
        json.dump(record, f)
    os.replace(os.path.join(out, "started.json.partial"), os.path.join(out, "started.json"))
    with open(os.path.join(out, "stderr.txt"), "a" if prior is not None else "w") as err:
        p = subprocess.Popen(cmd, stdout=subprocess.DEVNULL, stderr=err)
        # The run's own CPU time: a cost that other work on the machine does not inflate.
        # With an archive, each newer checkpoint is copied there while it runs.
        if ARCHIVE:
            seen, nap = None, 0.01
            while True:
                pid, _, usage = os.wait4(p.pid, os.WNOHANG)
                if pid:
                    break
                try:
                    stamp = os.stat(ckpt).st_mtime_ns
                except OSError:
                    stamp = None
                if stamp is not None and stamp != seen:
                    archive_checkpoint(out, record)
                    seen = stamp
                time.sleep(nap)
                nap = min(1.0, nap * 1.5)
        else:
            _, _, usage = os.wait4(p.pid, 0)
    cpu = usage.ru_utime + usage.ru_stime + (prior or 0.0)
    if ARCHIVE and os.path.exists(ckpt):  # stopped after a checkpoint: the last one
        archive_checkpoint(out, record)
    if not os.path.exists(os.path.join(out, "summary.json")):
        with open(os.path.join(out, "stderr.txt")) as f:
            lines = f.read().strip().splitlines()
        return {"status": "error", "message": lines[-1:] or ["no output"]}
    with open(os.path.join(out, "cpu_time_s"), "w") as f:
        f.write(f"{cpu}\n")
    # What it ran with, written last and whole (renamed into place): the mark of a finished run.
    with open(os.path.join(out, "run.json.partial"), "w") as f:
        json.dump(record, f)
    os.replace(os.path.join(out, "run.json.partial"), os.path.join(out, "run.json"))
    run = read_run(out)
    if prior is not None and run.get("status") == "error":
        # facet refused the checkpoint (a scene edited since, a damaged file): made anew.
        print(f"  {os.path.basename(out)}: not resumed ({run.get('message')}); made anew",
              file=sys.stderr, flush=True)
        return run_one(facet, scene, out, sets, seed, start, anew=True)
    # A run stopped by a signal (its summary says interrupted) is done again on a rerun, here
    # or on another checkout: it is not archived.
    if ARCHIVE and run.get("status") != "interrupted":
        archive_run(out, record)
        shutil.rmtree(os.path.join(ARCHIVE, os.path.basename(out), "checkpoint"),
                      ignore_errors=True)
    return run


def read_run(out):
    with open(os.path.join(out, "summary.json")) as f:
        j = json.load(f)
    cpu = os.path.join(out, "cpu_time_s")
    j["cpu_time_s"] = float(open(cpu).read()) if os.path.exists(cpu) else j.get("wall_time_s")
    curve, past = [], []
    path = os.path.join(out, "discharge.csv")
    if os.path.exists(path):
        with open(path) as f:
            for row in csv.DictReader(f):
                t = float(row["time_since_open_s"])
                curve.append((t, float(row["fraction_discharged"])))
                if "fraction_past_orifice" in row:
                    past.append((t, float(row["fraction_past_orifice"])))
    j["curve"] = curve
    j["curve_past_orifice"] = past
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


def first_time(c, level):
    """When a curve [(time, fraction)] first reaches level, linear between samples; None if
    it never does."""
    for (t0, f0), (t1, f1) in zip(c, c[1:]):
        if f1 >= level:
            return t1 if f1 == f0 else t0 + (level - f0) * (t1 - t0) / (f1 - f0)
    return None


def curve_gap(a, b):
    """Largest difference in fraction discharged between two curves, over the union of times."""
    if not a or not b:
        return math.nan
    times = sorted({t for t, _ in a} | {t for t, _ in b})
    return max(abs(at_time(a, t) - at_time(b, t)) for t in times)


def wilson(k, n, z=1.96):
    """95 % Wilson score interval of a proportion k / n."""
    if n == 0:
        return math.nan, math.nan
    p = k / n
    c = (p + z * z / (2 * n)) / (1 + z * z / n)
    h = z * math.sqrt(p * (1 - p) / n + z * z / (4 * n * n)) / (1 + z * z / n)
    # At k = 0 the lower end is 0 and at k = n the upper 1 exactly; in floating point c - h
    # and c + h miss them by a rounding for some n (at 6 of 6, c + h = 1 - 1e-16; at 0 of 11,
    # c - h = 3e-17), which put the interval's end on the wrong side of p.
    return (0.0 if k == 0 else max(0.0, c - h)), (1.0 if k == n else min(1.0, c + h))


def logistic_fit(xs, ks, ns, ridge=1e-3):
    """p(x) = 1 / (1 + exp(-(a + b x))) by maximum likelihood over binomial counts k of n at
    each x (Newton's method), with a weak ridge on the slope in units of the x range, so that
    data that separate perfectly (no overlap between failures and successes) still give a
    finite, steep curve at the gap. Returns (a, b) or None."""
    if len(xs) < 2 or sum(ks) in (0, sum(ns)):
        return None
    x0, span = statistics.fmean(xs), (max(xs) - min(xs)) or 1.0
    u = [(x - x0) / span for x in xs]
    a, b = 0.0, 0.0
    for _ in range(100):
        g0 = g1 = h00 = h01 = h11 = 0.0
        for ui, k, n in zip(u, ks, ns):
            p = 1 / (1 + math.exp(-max(-700, min(700, a + b * ui))))
            g0 += k - n * p
            g1 += (k - n * p) * ui
            w = n * p * (1 - p)
            h00 += w
            h01 += w * ui
            h11 += w * ui * ui
        g1 -= ridge * b
        h11 += ridge
        det = h00 * h11 - h01 * h01
        if det <= 0:
            return None
        da, db = (h11 * g0 - h01 * g1) / det, (h00 * g1 - h01 * g0) / det
        a, b = a + da, b + db
        if abs(da) + abs(db) < 1e-10:
            break
    return a - b * x0 / span, b / span


def at_probability(fit, p):
    a, b = fit
    return (math.log(p / (1 - p)) - a) / b if b else math.nan


# The clogging merge (metric "clogging"): clogging() below, in the steps it takes.
CLASSIFIED = ("complete", "stopped", "blocked", "time limit")  # a run's verdicts; else failed


class Curves:
    """What the clogging curves are per: the half-angle (the default), a [grid] key
    (`group_by = "KEY"`) or the [[setting]] (`group_by = "setting"`, e.g. one per particle
    shape); the CSVs' column for it is half_angle_deg, the key's last word, or "setting"."""

    def __init__(self, spec, name):
        self.particles = spec.get("particles", name)
        with open(spec["scene"], "rb") as f:
            self.scene = tomllib.load(f)
        self.key = spec.get("group_by", "hopper.half_angle")
        self.col = ("half_angle_deg" if self.key == "hopper.half_angle" else
                    "setting" if self.key == "setting" else self.key.split(".")[-1])
        self.order = {st.get("setting_label", ""): i for i, st in enumerate(spec["setting"])}

    def of(self, st):
        """The curve a setting (a grid point) belongs to."""
        if self.key == "setting":
            return st.get("setting_label", "")
        v = st.get("values", {})
        if self.key == "hopper.half_angle":
            return v.get("hopper.half_angle", self.scene.get("hopper", {}).get("half_angle"))
        return v.get(self.key, "")

    def text(self, h):
        return f"half-angle {h} deg" if self.key == "hopper.half_angle" else str(h)

    def sort_key(self, h):
        if self.key == "setting":
            return (0, float(self.order.get(h, 0)), "")
        return (0, float(h), "") if isinstance(h, (int, float)) else (1, 0.0, str(h))


def runs_of(st, seeds, results):
    """A grid point's finished runs, with their seeds, in the seeds' order."""
    return [(sd, results[(st["label"], sd)]) for sd in seeds if (st["label"], sd) in results]


def point_rows(spec, curves, seeds, results, name):
    """Per grid point: the runs classified, the probability of a complete discharge with its
    Wilson interval, the flow rate of the complete runs and the CPU time."""
    rows = []
    for st in spec["setting"]:
        runs = runs_of(st, seeds, results)
        if not runs:
            continue
        status = [r.get("status") for _, r in runs]
        flows = [r.get("flow_rate_kg_per_s") for _, r in runs
                 if r.get("status") in ("complete", "stopped") and r.get("flow_rate_kg_per_s")]
        complete = sum(x in ("complete", "stopped") for x in status)
        # A failed run (a guard stopped it, or an error) says nothing about the discharge: it
        # is counted apart and left out of `runs` and of the probability.
        failed = [(sd, r.get("message", "")) for sd, r in runs
                  if r.get("status") not in CLASSIFIED]
        for sd, msg in failed:
            print(f"study {name}: {st['label']}, seed {sd} failed and is left out of the "
                  f"statistics: {msg}", file=sys.stderr)
        classified = len(runs) - len(failed)
        if not classified:
            continue
        lo, hi = wilson(complete, classified)
        rows.append({
            "particles": curves.particles, curves.col: curves.of(st),
            "orifice_m": st.get("values", {})["hopper.orifice"],
            "runs": classified, "complete": complete,
            "blocked": sum(x == "blocked" for x in status),
            "out_of_time": sum(x == "time limit" for x in status),
            "failed": len(failed),
            "p_complete": complete / classified, "ci_low": lo, "ci_high": hi,
            "flow_mean_kg_s": statistics.fmean(flows) if flows else math.nan,
            "flow_sem_kg_s": statistics.stdev(flows) / math.sqrt(len(flows))
            if len(flows) > 1 else math.nan,
            "cpu_time_s": sum(r.get("cpu_time_s") or 0 for _, r in runs)})
    rows.sort(key=lambda r: (curves.sort_key(r[curves.col]), r["orifice_m"]))
    return rows


def seed_outcomes(spec, curves, seeds, results):
    """Per (curve, orifice): {seed: 1 if the run was complete, 0 if not}, over the classified
    runs, for the bootstrap over seeds."""
    out = {}
    for st in spec["setting"]:
        for sd, r in runs_of(st, seeds, results):
            if r.get("status") in CLASSIFIED:
                key = (curves.of(st), st.get("values", {})["hopper.orifice"])
                out.setdefault(key, {})[sd] = int(r.get("status") in ("complete", "stopped"))
    return out


def curve_fits(rows, curves, by_seed=None):
    """Per curve: B0, B100 and the logistic fit with its 5 %, 50 % and 95 % orifices and their
    intervals. The intervals resample the runs at each orifice apart, or, given by_seed (from
    seed_outcomes), the seeds: a resample draws the seeds with replacement and counts each
    drawn seed's runs at every orifice. A seed draws the same pouring order, orientations and
    drop positions at every grid point (scene.seed), so its runs at neighbouring orifices may
    agree more often than independent runs would; resampling seeds keeps that."""
    import random
    fits = []
    rng = random.Random(12345)  # the bootstrap's own seed: the same intervals every time
    for half in sorted({r[curves.col] for r in rows}, key=curves.sort_key):
        pts = [r for r in rows if r[curves.col] == half]
        none = [r["orifice_m"] for r in pts if r["complete"] == 0]
        every = [r["orifice_m"] for r in pts if r["complete"] == r["runs"]]
        # B0: the largest orifice up to which no run emptied (at it and every smaller one);
        # B100: the smallest from which on every run emptied (at it and every larger one).
        # Where the outcomes are not monotone (a block at 10 cm after all emptied at 9 cm)
        # these, not the single points, are what "surely fails" and "surely succeeds" mean.
        b0 = b100 = math.nan
        for r in pts:  # by orifice, ascending
            if r["complete"] != 0:
                break
            b0 = r["orifice_m"]
        for r in reversed(pts):
            if r["complete"] != r["runs"]:
                break
            b100 = r["orifice_m"]
        xs, ks, ns = ([r["orifice_m"] for r in pts], [r["complete"] for r in pts],
                      [r["runs"] for r in pts])
        fit = logistic_fit(xs, ks, ns)
        d5 = at_probability(fit, 0.05) if fit else math.nan
        d95 = at_probability(fit, 0.95) if fit else math.nan
        d50 = at_probability(fit, 0.5) if fit else math.nan
        boot5, boot95, boot50 = [], [], []
        if fit:
            if by_seed is None:
                outcomes = {r["orifice_m"]: [1] * r["complete"] + [0] * (r["runs"] - r["complete"])
                            for r in pts}
            else:
                pool = sorted({sd for x in xs for sd in by_seed[(half, x)]})
            for _ in range(1000):
                if by_seed is None:
                    xb, nb = xs, ns
                    kb = [sum(rng.choice(outcomes[x]) for _ in range(n)) for x, n in zip(xs, ns)]
                else:
                    drawn = [rng.choice(pool) for _ in pool]
                    xb, kb, nb = [], [], []
                    for x in xs:
                        got = [by_seed[(half, x)][sd] for sd in drawn if sd in by_seed[(half, x)]]
                        if got:
                            xb.append(x)
                            kb.append(sum(got))
                            nb.append(len(got))
                fb = logistic_fit(xb, kb, nb)
                if fb and fb[1] > 0:
                    boot5.append(at_probability(fb, 0.05))
                    boot95.append(at_probability(fb, 0.95))
                    boot50.append(at_probability(fb, 0.5))

        # Perfect separation (no orifice with some runs complete and some not): the data say
        # only that the change lies between B0 and B100, which become the intervals.
        separated = bool(none and every and max(none) < min(every) and
                         all(r["complete"] in (0, r["runs"]) for r in pts))

        def pct(v, q):
            v = sorted(v)
            return v[min(len(v) - 1, int(q * len(v)))] if len(v) >= 100 else math.nan
        fits.append({"particles": curves.particles, curves.col: half,
                     "orifices_m": " ".join(f"{x:g}" for x in xs),
                     "runs": sum(ns), "B0_m": b0, "B100_m": b100,
                     "logistic_a": fit[0] if fit else math.nan,
                     "logistic_b_per_m": fit[1] if fit else math.nan,
                     "separated": separated,
                     "p05_orifice_m": d5,
                     "p05_ci_low_m": max(none) if separated else pct(boot5, 0.025),
                     "p05_ci_high_m": min(every) if separated else pct(boot5, 0.975),
                     "p95_orifice_m": d95,
                     "p95_ci_low_m": max(none) if separated else pct(boot95, 0.025),
                     "p95_ci_high_m": min(every) if separated else pct(boot95, 0.975),
                     "p50_orifice_m": d50,
                     "p50_ci_low_m": max(none) if separated else pct(boot50, 0.025),
                     "p50_ci_high_m": min(every) if separated else pct(boot50, 0.975),
                     "bootstrap_fits": len(boot5),
                     "bootstrap_over": "runs" if by_seed is None else "seeds"})
    return fits


def present(vals):
    return [v for v in vals if v is not None and not math.isnan(v)]


def mean_sem(vals):
    vals = present(vals)
    if not vals:
        return math.nan, math.nan
    return statistics.fmean(vals), (statistics.stdev(vals) / math.sqrt(len(vals))
                                    if len(vals) > 1 else math.nan)


def spread(vals):
    vals = present(vals)
    return statistics.stdev(vals) if len(vals) > 1 else math.nan


def comparison_rows(spec, curves, seeds, results):
    """The same runs, for the study's other comparisons: per grid point the packing before
    opening (height, free surface, how the dice lie), the flow pattern at half the mass out,
    and the discharge curve on the experiment's clock (past the orifice) as a mean with its
    spread and the times to 10 % and 50 %. Over the classified runs, as the probabilities
    are: a run a guard stopped has no discharge to compare. Returns the rows of
    packing_and_flow.csv, discharge_curves.csv and free_surface.csv."""
    extra, mean_curves, surfaces = [], [], []
    for st in spec["setting"]:
        orifice = st.get("values", {})["hopper.orifice"]
        runs = [r for _, r in runs_of(st, seeds, results) if r.get("status") in CLASSIFIED]
        if not runs:
            continue
        half = curves.of(st)
        row = {"particles": curves.particles, curves.col: half, "orifice_m": orifice,
               "runs": len(runs)}
        row["packing_height_m"], row["packing_height_sem_m"] = mean_sem(
            [r.get("packing_height_m") for r in runs])
        packings = [r.get("packing") or {} for r in runs]
        sets = sorted({o["set"] for p in packings for o in p.get("orientation", [])})
        for key, name_ in (("flat_on_a_face", "flat"), ("a_face_to_the_plates", "to_plates")):
            allv = []
            for p in packings:
                o = p.get("orientation", [])
                n = sum(e["particles"] for e in o)
                allv.append(sum(e[key] for e in o) / n if n else math.nan)
            row[f"{name_}_fraction"], row[f"{name_}_fraction_sem"] = mean_sem(allv)
            for set_ in sets:
                vals = [e[key] / e["particles"] for p in packings
                        for e in p.get("orientation", []) if e["set"] == set_ and e["particles"]]
                row[f"{name_}_{set_}"], row[f"{name_}_{set_}_sem"] = mean_sem(vals)
        fp = [r.get("flow_pattern_at_half") or {} for r in runs]
        speeds = present([f.get("wall_to_centre_speed") for f in fp if f])
        row["wall_to_centre_speed"], row["wall_to_centre_speed_sem"] = mean_sem(speeds)
        row["wall_to_centre_runs"] = len(speeds)  # the runs that got to half the mass out
        row["first_through_s"], _ = mean_sem([r.get("first_through_orifice_after_opening_s")
                                              for r in runs])
        cs = [r.get("curve_past_orifice") or r.get("curve") for r in runs]
        cs = [c for c in cs if c]
        for level in (0.1, 0.5):
            ts = present([first_time(c, level) for c in cs])
            col = f"t{round(100 * level)}"
            row[f"{col}_runs"] = len(ts)
            row[f"{col}_mean_s"] = statistics.fmean(ts) if ts else math.nan
            row[f"{col}_sd_s"] = spread(ts)
        row["final_fraction_mean"] = mean_sem([c[-1][1] for c in cs])[0]
        extra.append(row)
        profile = collections.defaultdict(list)
        for p in packings:
            for x, z in p.get("free_surface_x_z_m", []):
                profile[round(x, 6)].append(z)
        for x in sorted(profile):
            surfaces.append({"particles": curves.particles, curves.col: half,
                             "orifice_m": orifice, "x_m": x, "runs": len(profile[x]),
                             "surface_z_mean_m": statistics.fmean(profile[x]),
                             "surface_z_sd_m": spread(profile[x])})
        if cs:
            t_end = max(c[-1][0] for c in cs)
            for i in range(int(t_end / 0.02) + 1):
                t = 0.02 * i
                vals = [at_time(c, t) for c in cs]
                mean_curves.append({"particles": curves.particles, curves.col: half,
                                    "orifice_m": orifice, "time_since_open_s": t,
                                    "runs": len(vals), "mean_fraction_past_orifice":
                                    statistics.fmean(vals),
                                    "sd": statistics.stdev(vals) if len(vals) > 1 else 0.0})
    return extra, mean_curves, surfaces


def write_merged(path, new_rows, curves):
    """Writes new_rows into the CSV at path, replacing the rows of the same particle set
    (another study may hold the others), whole: written beside it, then renamed. The file's
    columns keep their order, new ones appended, so merging one study again does not reorder
    what another wrote."""
    old, fields = [], []
    if os.path.exists(path):
        with open(path) as f:
            reader = csv.DictReader(f)
            old = [r for r in reader if r.get("particles") != str(curves.particles)]
            fields = list(reader.fieldnames or [])
    for r in new_rows:
        fields += [k for k in r if k not in fields]
    merged = old + [{k: (f"{v:.6g}" if isinstance(v, float) else v) for k, v in r.items()}
                    for r in new_rows]

    def number(v):
        try:
            return float(v)
        except (TypeError, ValueError):
            return math.inf
    merged.sort(key=lambda r: (str(r["particles"]), number(r.get(curves.col)),
                               str(r.get(curves.col)), number(r.get("orifice_m"))))
    os.makedirs(os.path.dirname(os.path.abspath(path)), exist_ok=True)
    with open(path + ".partial", "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=fields, extrasaction="ignore")
        w.writeheader()
        w.writerows(merged)
    os.replace(path + ".partial", path)


def beside(path, what):
    """critical_orifice.csv's companion files are packing_and_flow.csv, discharge_curves.csv
    and free_surface.csv; another results name NAME.csv gets NAME_<what>.csv."""
    if "critical_orifice" in os.path.basename(path):
        return path.replace("critical_orifice", what)
    return path[:-len(".csv")] + "_" + what + ".csv" if path.endswith(".csv") else \
        path + "_" + what


def flow_ratios(path, rows, curves, other):
    """Against another particle set in the same results file (the dice study's spheres): the
    ratio of the flow rates of the complete runs at each curve and orifice both have, with
    its standard error (first order: the two relative errors added in quadrature), written to
    PARTICLES_vs_OTHER.csv beside it."""
    with open(path) as f:
        theirs = {(r[curves.col], float(r["orifice_m"])): r for r in csv.DictReader(f)
                  if r["particles"] == other}
    ratios = []
    for r in rows:
        o = theirs.get((str(r[curves.col]), r["orifice_m"]))
        if not o or r["complete"] < 2 or int(o["complete"]) < 2:
            continue
        fa, sa = r["flow_mean_kg_s"], r["flow_sem_kg_s"]
        fb, sb = float(o["flow_mean_kg_s"]), float(o["flow_sem_kg_s"])
        q = fa / fb
        e = q * math.hypot(sa / fa, sb / fb)
        mine = curves.particles
        ratios.append({curves.col: r[curves.col], "orifice_m": r["orifice_m"],
                       f"{mine}_complete": r["complete"], f"{other}_complete":
                       int(o["complete"]), f"{mine}_flow_kg_s": fa,
                       f"{other}_flow_kg_s": fb, "flow_ratio": q, "flow_ratio_sem": e,
                       "ci95_low": q - 1.96 * e, "ci95_high": q + 1.96 * e})
    if not ratios:
        return
    out_path = os.path.join(os.path.dirname(path), f"{curves.particles}_vs_{other}.csv")
    with open(out_path + ".partial", "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=list(ratios[0].keys()))
        w.writeheader()
        w.writerows([{k: (f"{v:.6g}" if isinstance(v, float) else v) for k, v in x.items()}
                     for x in ratios])
    os.replace(out_path + ".partial", out_path)
    print(f"wrote {out_path}: the flow rate of {curves.particles} against {other}",
          file=sys.stderr)


def probability_chart(rows, fits, curves, chart):
    """p_complete against the orifice, one curve per half-angle, Wilson intervals as bars,
    the logistic fit dashed."""
    def runs_text(pts):
        lo, hi = min(r["runs"] for r in pts), max(r["runs"] for r in pts)
        return f"{lo}" if lo == hi else f"{lo} to {hi}"

    fig, ax = plt.subplots(figsize=(7.5, 4.8), dpi=120)
    for k, f in enumerate(fits):
        pts = [r for r in rows if r[curves.col] == f[curves.col]]
        x = [100 * r["orifice_m"] for r in pts]
        y = [r["p_complete"] for r in pts]
        err = [[r["p_complete"] - r["ci_low"] for r in pts], [r["ci_high"] - r["p_complete"]
                                                            for r in pts]]
        line = ax.errorbar([v + 0.12 * (k - 1) for v in x], y, yerr=err, fmt="o", capsize=3,
                           label=f"{curves.text(f[curves.col])} "
                                 f"({runs_text(pts)} runs a point)")
        if not math.isnan(f["logistic_a"]):
            lo_x, hi_x = min(x), max(x)
            grid = [lo_x + (hi_x - lo_x) * i / 100 for i in range(101)]
            ax.plot(grid, [1 / (1 + math.exp(-max(-700, min(700, f["logistic_a"] +
                                                            f["logistic_b_per_m"] * g / 100))))
                           for g in grid], "--", color=line[0].get_color(), lw=1)
    ax.set_xlabel("orifice length B (cm)")
    ax.set_ylabel("probability of a complete discharge")
    ax.set_ylim(-0.05, 1.05)
    ax.set_title(f"{curves.particles}: complete discharges against the orifice", fontsize=10)
    ax.legend(fontsize=8, loc="lower right")
    fig.text(0.01, 0.01, "bars: 95 % Wilson intervals; dashed: logistic fit (maximum "
             "likelihood; where no orifice has both outcomes,\nits steepness is a weak "
             "prior's); the points of one orifice are spread apart to be seen", fontsize=7)
    fig.tight_layout(rect=(0, 0.06, 1, 1))
    fig.savefig(chart)


def print_clogging(rows, fits, curves):
    """The fits, the points, and the counts as the report's markdown table (complete/runs,
    one row per curve)."""
    col = curves.col
    for f in fits:
        print(f"  {curves.particles}, {curves.text(f[col])}: B0 {f['B0_m']} m, B100 "
              f"{f['B100_m']} m; logistic 5 % at {f['p05_orifice_m']:.4g} m "
              f"[{f['p05_ci_low_m']:.4g}, {f['p05_ci_high_m']:.4g}], 95 % at "
              f"{f['p95_orifice_m']:.4g} m [{f['p95_ci_low_m']:.4g}, {f['p95_ci_high_m']:.4g}]")
    for r in rows:
        print(f"  {curves.text(r[col])}, orifice {r['orifice_m']:g} m: "
              f"{r['complete']}/{r['runs']} complete, {r['blocked']} blocked, "
              f"{r['out_of_time']} out of time, {r['failed']} failed; p = {r['p_complete']:.2f} "
              f"[{r['ci_low']:.2f}, {r['ci_high']:.2f}]")
    angles = curves.key == "hopper.half_angle"
    orifices = sorted({r["orifice_m"] for r in rows})
    print("  | " + ("half-angle" if angles else col) + " | " +
          " | ".join(f"{100 * o:g} cm" for o in orifices) + " |", file=sys.stderr)
    print("  |---|" + "---|" * len(orifices), file=sys.stderr)
    for f in fits:
        cells = {r["orifice_m"]: f"{r['complete']}/{r['runs']}" for r in rows
                 if r[col] == f[col]}
        head = f"{f[col]} deg" if angles else str(f[col])
        print(f"  | {head} | " + " | ".join(cells.get(o, "-") for o in orifices) + " |",
              file=sys.stderr)
    # And the fits as the report's second table: B0 "below" the smallest orifice where some
    # run emptied through every one, B100 "above" the largest where some blocked at it.
    def cm(x, ci=None):
        text = f"{100 * x:.1f} cm"
        return text + (f" [{100 * ci[0]:.1f}, {100 * ci[1]:.1f}]" if ci else "")
    print("  | " + ("half-angle" if angles else col) + " | runs | B0 | B100 | logistic 5 % | "
          "logistic 50 % | logistic 95 % |", file=sys.stderr)
    print("  |---|---|---|---|---|---|---|", file=sys.stderr)
    for f in fits:
        pts = [r["orifice_m"] for r in rows if r[col] == f[col]]
        b0 = f"below {100 * min(pts):g} cm" if math.isnan(f["B0_m"]) else cm(f["B0_m"])
        b100 = f"above {100 * max(pts):g} cm" if math.isnan(f["B100_m"]) else cm(f["B100_m"])
        q = [cm(f[f"p{k}_orifice_m"], (f[f"p{k}_ci_low_m"], f[f"p{k}_ci_high_m"]))
             if not math.isnan(f[f"p{k}_orifice_m"]) else "-" for k in ("05", "50", "95")]
        head = f"{f[col]} deg" if angles else str(f[col])
        print(f"  | {head} | {f['runs']} | {b0} | {b100} | " + " | ".join(q) + " |",
              file=sys.stderr)


def clogging(spec, name, out, seeds, results, spec_dir):
    """Blocking statistics over the grid. Each run is complete (the silo emptied, or the flow
    ended with only dead zones beside the orifice: no particle centre within half the orifice
    of its middle), blocked (no particle left for [discharge] blocked_after with particles
    resting over the orifice: an arch) or out of time ([discharge] max_time); anything else
    (a guard, an error) is counted as failed, shown, and left out of the runs the
    probability is over. Per grid point: the probability of a complete discharge with its
    95 % Wilson interval and the flow rate of the complete runs. Per particle set and
    half-angle: B0 (the largest orifice with no complete discharge), B100 (the smallest with
    every discharge complete; both by the definition of seeds.md study 1), and a logistic fit
    of the probability against the orifice with its 5 % and 95 % orifices and their 95 %
    intervals (bootstrap, 1000 resamples, over the runs at each orifice or, with `bootstrap =
    "seeds"`, over the seeds (curve_fits says why); where no orifice has both outcomes, the
    data place the change only between B0 and B100, and those are the intervals). Also the
    comparisons' tables (comparison_rows) and, with `compare_with`, the flow-rate ratio
    against another particle set (flow_ratios)."""
    curves = Curves(spec, name)
    rows = point_rows(spec, curves, seeds, results, name)
    if not rows:
        print(f"{name}: no finished runs to merge yet", file=sys.stderr)
        return
    fits = curve_fits(rows, curves, seed_outcomes(spec, curves, seeds, results)
                      if spec.get("bootstrap") == "seeds" else None)
    extra, mean_curves, surfaces = comparison_rows(spec, curves, seeds, results)
    targets = [os.path.join(out, "critical_orifice.csv")]
    if spec.get("results"):
        targets.append(os.path.normpath(os.path.join(spec_dir, spec["results"])))
    for path in targets:
        write_merged(path, rows, curves)
        write_merged(path.replace(".csv", "_fit.csv"), fits, curves)
        for what, these in (("packing_and_flow", extra), ("discharge_curves", mean_curves),
                            ("free_surface", surfaces)):
            if these:
                write_merged(beside(path, what), these, curves)
    if spec.get("compare_with") and spec.get("results"):
        flow_ratios(targets[-1], rows, curves, spec["compare_with"])
    chart = os.path.join(out, f"{name}.png")
    probability_chart(rows, fits, curves, chart)
    print(f"wrote {', '.join(targets)} (and *_fit.csv) and {chart}", file=sys.stderr)
    print_clogging(rows, fits, curves)


class Progress:
    """Runs done, running and left, and the time left at the CPU time per run so far. Runs
    found done before (`to_make` leaves them out) count as done, never as left."""

    def __init__(self, total, workers, prefix=""):
        self.total, self.workers, self.prefix = total, max(1, workers), prefix
        self.done = 0
        self.to_make = total  # runs this call makes: set by run_jobs once it knows
        self.cpu = []  # of the runs made by this call (not those found done)

    def report(self, key, r, reused):
        self.done += 1
        if not reused:
            self.cpu.append(r.get("cpu_time_s") or r.get("wall_time_s") or 0)
        left = self.to_make - len(self.cpu)
        running = min(self.workers, left)
        eta = ""
        if self.cpu and left:
            sec = statistics.fmean(self.cpu) * left / min(self.workers, left)
            eta = f", about {sec / 60:.0f} min left" if sec >= 90 else f", about {sec:.0f} s left"
        how = "done before" if reused else f"{r.get('cpu_time_s') or 0:.1f} s CPU"
        if not reused and (r.get("pieces") or 1) > 1:
            how += f" in {r['pieces']} pieces, resumed from checkpoints"
        print(f"  {self.prefix}[{self.done}/{self.total}] {key[0]}, seed {key[1]}: "
              f"{r.get('status')} ({how}); {running} running, {left - running} waiting{eta}",
              file=sys.stderr, flush=True)


def chart_data(spec, name, settings, noise):
    return {"name": name, "metric": spec.get("metric", "measured"),
            "cost": spec.get("cost", "wall_time"), "reference": spec.get("reference"),
            "paired": "prepare" in spec, "noise": noise, "settings": settings}


def chart_from(spec, name, path):
    """Redraws a study's chart from its settings table (a copy of settings.csv, e.g. in
    scenes/studies/charts/) and, for the flow rate's noise, the runs table beside it
    (NAME_runs.csv): NAME.png next to them."""
    def value(k, v):
        if k in ("label", "group", "statuses", "verdict", "against", "x"):
            return v
        try:
            return int(v) if k in ("runs", "ok", "pairs", "emptied", "blocked") else float(v)
        except ValueError:
            return v
    with open(path) as f:
        settings = [{k: value(k, v) for k, v in r.items()} for r in csv.DictReader(f)]
    noise = {}
    if spec.get("metric") == "discharge":
        runs = path[:-len(".csv")] + "_runs.csv"
        if os.path.exists(runs):
            with open(runs) as f:
                flows = [float(r["flow_kg_s"]) for r in csv.DictReader(f)
                         if r["label"] == spec["reference"] and r["status"] in
                         ("complete", "stopped") and r["flow_kg_s"] not in ("", "nan")]
            if len(flows) > 1:
                noise["flow_rel_spread"] = statistics.stdev(flows) / statistics.fmean(flows)
        gaps = [s.get("noise_curve_gap") for s in settings
                if isinstance(s.get("noise_curve_gap"), float)]
        noise["curve_gap"] = gaps[0] if gaps else math.nan
    for s in settings:
        for k in ("cpu_time_s", "wall_time_s", "steps"):
            s.setdefault(k, math.nan)
    chart = path[:-len(".csv")] + ".png"
    charts.error_cost(chart_data(spec, name, settings, noise), chart)
    print(f"wrote {chart}", file=sys.stderr)


def parse_shard(text):
    m = re.fullmatch(r"(\d+)/(\d+)", text or "")
    if not m or not 0 <= int(m.group(1)) < int(m.group(2)):
        fail(f"--shard {text}: expected K/N with 0 <= K < N, e.g. --shard 0/4")
    return int(m.group(1)), int(m.group(2))


def run_jobs(jobs, workers, progress):
    """Runs jobs [(key, run_one args)] `workers` at a time; {key: result}."""
    results = {}
    with concurrent.futures.ThreadPoolExecutor(max_workers=workers) as ex:
        futs = {}
        reused = [done_before(a[2], run_record(a[1], a[3], a[4], a[5])) for _, a in jobs]
        progress.to_make = len(jobs) - sum(reused)
        if sum(reused):
            print(f"  {progress.prefix}{sum(reused)} of {len(jobs)} runs finished already; "
                  f"{progress.to_make} to make", file=sys.stderr, flush=True)
        for (key, a), was in zip(jobs, reused):
            futs[ex.submit(run_one, *a)] = (key, was)
        for fut in concurrent.futures.as_completed(futs):
            key, was = futs[fut]
            results[key] = fut.result()
            progress.report(key, results[key], was)
    return results


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawTextHelpFormatter)
    ap.add_argument("spec")
    ap.add_argument("--out")
    ap.add_argument("--jobs", type=int, default=os.cpu_count() or 1,
                    help="runs at a time on this machine (default: one per core)")
    ap.add_argument("--facet", default=None)
    ap.add_argument("--fresh", action="store_true", help="rerun the runs already done")
    ap.add_argument("--reuse", action="store_true",
                    help="also keep finished runs that do not record their overrides (made "
                         "before runs did)")
    ap.add_argument("--shard", help="K/N: run only runs K, K + N, ... of the grid")
    ap.add_argument("--mpi", action="store_true",
                    help="spread the runs over the ranks of an MPI job (under mpirun)")
    ap.add_argument("--chart-from", metavar="SETTINGS.csv",
                    help="only redraw the chart from a copy of the study's settings.csv (and "
                         "the NAME_runs.csv beside it), e.g. in scenes/studies/charts/")
    ap.add_argument("--merge-only", action="store_true",
                    help="run nothing; merge the runs done so far (clogging: the points "
                         "count the runs they have)")
    args = ap.parse_args()
    global RUN_THREADS, FRESH, REUSE_UNRECORDED, ARCHIVE, ARCHIVED
    FRESH, REUSE_UNRECORDED = args.fresh, args.reuse
    comm, rank, size = None, 0, 1
    if args.mpi:
        if args.shard:
            fail("--mpi and --shard: choose one (under MPI each rank is a shard)")
        try:
            from mpi4py import MPI
        except ImportError:
            fail("--mpi needs mpi4py (Debian's python3-mpi4py, which scripts/install-deps.sh "
                 "installs) and Debian's python3 (/usr/bin/python3)")
        comm = MPI.COMM_WORLD
        rank, size = comm.Get_rank(), comm.Get_size()
        args.jobs = 1  # one run per rank: mpirun places the ranks on the cores
    shard = (rank, size) if args.mpi else parse_shard(args.shard) if args.shard else (0, 1)
    RUN_THREADS = 1 if args.jobs > 1 or shard[1] > 1 else 0
    spec = load(args.spec)
    ARCHIVE = spec.get("archive")
    if spec.get("archive_bodies"):  # each run's bodies.csv too (~0.1 kB a particle)
        ARCHIVED = ARCHIVED + ("bodies.csv",)
    name = spec.get("name", slug(os.path.splitext(os.path.basename(args.spec))[0]))
    if args.chart_from:
        return chart_from(spec, name, args.chart_from)
    out = args.out or os.path.join("out", "study_" + name)
    facet = args.facet or spec.get("facet") or os.path.join(
        os.path.dirname(os.path.abspath(__file__)), "..", "build", "facet")
    if not os.path.exists(facet):
        fail(f"{facet}: no facet program (build it first: cmake --build build)")
    seeds = spec["seeds"]
    metric = spec.get("metric", "measured")
    os.makedirs(os.path.join(out, "runs"), exist_ok=True)
    # Run a copy of the program, so that rebuilding it during a long study changes nothing
    # (one copy per shard or rank: they may start at once).
    copy = os.path.join(out, "facet" if shard[1] == 1 else f"facet.{shard[0]}")
    shutil.copy2(facet, copy + ".partial")
    os.replace(copy + ".partial", copy)
    facet = copy
    mine = lambda i: i % shard[1] == shard[0]  # noqa: E731
    tag = f"rank {rank}: " if args.mpi else f"shard {shard[0]}/{shard[1]}: " if shard[1] > 1 else ""
    starts = {seed: None for seed in seeds}
    if "prepare" in spec:
        # One packing per seed, made once (e.g. fill and settle); every setting starts from it,
        # so the settings are compared on the same packing.
        dirs = {seed: os.path.join(out, "runs", f"prepare_seed{seed}") for seed in seeds}
        jobs = [(("packing", seed), (facet, spec["scene"], dirs[seed], spec["prepare"], seed,
                                     None)) for i, seed in enumerate(seeds) if mine(i)]
        print(f"study {name}: {tag}preparing {len(jobs)} packings ({' '.join(spec['prepare'])})",
              file=sys.stderr)
        done = run_jobs(jobs, args.jobs, Progress(len(jobs), args.jobs, tag))
        if comm:
            comm.barrier()  # every rank's packings on disk before any rank starts from them
        for i, seed in enumerate(seeds):
            snap = os.path.join(dirs[seed], "settled.facet")
            if not os.path.exists(snap) and not mine(i):
                print(f"study {name}: {tag}the packing of seed {seed} is made by shard "
                      f"{i % shard[1]}; rerun this shard once every shard has made its "
                      "packings", file=sys.stderr)
                return
            if not os.path.exists(snap):
                r = done.get(("packing", seed), {})
                fail(f"preparing seed {seed}: no {snap} ({r.get('status')}: "
                     f"{r.get('message')}); does the prepare run include a settle stage?")
            starts[seed] = snap
    # Seed by seed across the grid: a grid stopped part way has about as many runs at every
    # point.
    every = [((s["label"], seed), (facet, spec["scene"],
                                   os.path.join(out, "runs", f"{slug(s['label'])}_seed{seed}"),
                                   s.get("set", []), seed, starts[seed]))
             for seed in seeds for s in spec["setting"]]
    jobs = [j for i, j in enumerate(every) if mine(i) and not args.merge_only]
    print(f"study {name}: {len(spec['setting'])} settings x {len(seeds)} seeds = {len(every)} "
          f"runs of {spec['scene']}; {tag}{len(jobs)} of them, {args.jobs} at a time",
          file=sys.stderr)
    results = run_jobs(jobs, args.jobs, Progress(len(jobs), args.jobs, tag))
    if comm:
        gathered = comm.gather(results, root=0)
        if rank != 0:
            return
        for part in gathered:
            results.update(part)
    # The other shards' runs, where they are done.
    missing = 0
    for key, a in every:
        if key not in results:
            if done_before(a[2], run_record(a[1], a[3], a[4], a[5])) or (
                    REUSE_UNRECORDED and os.path.exists(os.path.join(a[2], "summary.json"))):
                results[key] = read_run(a[2])
            else:
                missing += 1
    if missing and not (args.merge_only and metric == "clogging"):
        print(f"study {name}: {tag}{missing} of {len(every)} runs are not done yet (other "
              "shards); the merged outputs are written once every run is", file=sys.stderr)
        return
    if metric == "clogging":
        if missing:
            print(f"study {name}: merging the {len(every) - missing} of {len(every)} runs done "
                  "so far", file=sys.stderr)
        clogging(spec, name, out, seeds, results, os.path.dirname(os.path.abspath(args.spec)))
        return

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
            row["noise_curve_gap"] = noise["curve_gap"]
        else:
            row["value"] = mean([r["value"] for r in mine])
        settings.append(row)
    with open(os.path.join(out, "settings.csv"), "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=list(settings[0].keys()))
        w.writeheader()
        w.writerows(settings)

    # Chart: error against cost, one numbered point per setting (scripts/charts.py); its
    # data also in chart.json, to redraw it (--chart-from).
    chart = os.path.join(out, f"{name}.png")
    ckey = {"wall_time": "wall_time_s", "cpu_time": "cpu_time_s",
            "steps": "steps"}[spec.get("cost", "wall_time")]
    data = chart_data(spec, name, settings, noise)
    with open(os.path.join(out, "chart.json"), "w") as f:
        json.dump(data, f, indent=1, default=str)
    charts.error_cost(data, chart)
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
