#!/usr/bin/env bash
# The ensemble runner (scripts/study.py with a [grid]): the tiny hopper's 18-run grid
# (tests/data/ensemble_spec.toml) run on this machine two at a time, under `mpirun -np 2`,
# and as two shards must give the same merged results; the physics must hold (no sphere
# passes an orifice shorter than itself, all pass one of five diameters); a rerun skips
# what is done and redoes an interrupted run, which the archive does not keep; a run killed
# after it wrote a checkpoint goes on from it, here or, from the archive, on another checkout.
# Usage: tests/ensemble.sh FACET SOURCE_DIR SCRATCH_DIR
set -euo pipefail
facet=$1 src=$2 scratch=$3/ensemble
py=/usr/bin/python3
study="$py $src/scripts/study.py $src/tests/data/ensemble_spec.toml --facet $facet"
rm -rf "$scratch" && mkdir -p "$scratch"
fail() { echo "ensemble.sh: FAILED: $*" >&2; exit 1; }

$study --out "$scratch/local" --jobs 2 >"$scratch/local.out" 2>"$scratch/local.log" || fail "local run: $(tail -3 "$scratch/local.log")"
# mpirun refuses root unless told; a cluster's user needs neither setting.
OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1 \
  mpirun --oversubscribe -np 2 $study --out "$scratch/mpi" --mpi >"$scratch/mpi.out" 2>"$scratch/mpi.log" \
  || fail "mpirun: $(tail -3 "$scratch/mpi.log")"
for k in 0 1; do
  $study --out "$scratch/shard" --shard $k/2 >"$scratch/shard$k.out" 2>"$scratch/shard$k.log" || fail "shard $k/2"
done
grep -q "runs are not done yet" "$scratch/shard0.log" || fail "shard 0/2 wrote merged outputs before shard 1 ran"
grep -q "ranks\|rank 1:" "$scratch/mpi.log" || fail "no run on rank 1 in $scratch/mpi.log"

# The merged tables, without the CPU times, are the same whichever way the runs went.
strip() { $py - "$1" <<'PY'
import csv, sys
for r in csv.DictReader(open(sys.argv[1])):
    r.pop("cpu_time_s", None)
    print(r)
PY
}
merged="critical_orifice critical_orifice_fit packing_and_flow discharge_curves free_surface"
for t in $merged; do
  [ -s "$scratch/local/$t.csv" ] || fail "the local run wrote no $t.csv"
  for way in mpi shard; do
    diff <(strip "$scratch/local/$t.csv") <(strip "$scratch/$way/$t.csv") >/dev/null \
      || fail "$t.csv: $way differs from the local run"
  done
done

# The merge's 95 % Wilson interval holds p = k/n for every k <= n <= 40, ending at exactly 0
# for 0 of n and 1 for n of n (in floating point the closed form's end at 6 of 6 was
# 1 - 1e-16, below p, and the chart's error bar negative; it fails so without the fix).
$py - "$src/scripts" <<'PY' || fail "the Wilson interval"
import sys
sys.path.insert(0, sys.argv[1])
from study import wilson
for n in range(1, 41):
    assert wilson(0, n)[0] == 0.0 and wilson(n, n)[1] == 1.0, n
    for k in range(n + 1):
        lo, hi = wilson(k, n)
        assert 0.0 <= lo <= k / n <= hi <= 1.0, (k, n, lo, hi)
PY

# The bootstrap over seeds keeps a seed's runs together. Where every seed has its own
# threshold orifice (it blocks below, empties above: its runs at neighbouring orifices agree),
# the 50 % orifice moves with the mean threshold of the seeds drawn, so its interval is about
# sqrt(9 orifices / 2) = 2 times the one from resampling each orifice's runs apart (which
# treats them as independent); the fit itself is the same. Fails if the seeds' runs are drawn
# apart.
$py - "$src/scripts" <<'PY' || fail "the bootstrap over seeds"
import sys
sys.path.insert(0, sys.argv[1])
from study import curve_fits
class Curves:
    col, particles = "half_angle_deg", "t"
    def sort_key(self, h):
        return (0, float(h), "")
xs = [round(0.06 + 0.01 * j, 2) for j in range(9)]
by_seed = {(60, x): {sd: int(x > 0.055 + 0.01 * (sd % 9)) for sd in range(1, 21)} for x in xs}
rows = [{"half_angle_deg": 60, "orifice_m": x, "runs": 20,
         "complete": sum(by_seed[(60, x)].values())} for x in xs]
(s,), (r,) = curve_fits(rows, Curves(), by_seed), curve_fits(rows, Curves())
assert (s["bootstrap_over"], r["bootstrap_over"]) == ("seeds", "runs")
assert s["p50_orifice_m"] == r["p50_orifice_m"]
ratio = (s["p50_ci_high_m"] - s["p50_ci_low_m"]) / (r["p50_ci_high_m"] - r["p50_ci_low_m"])
assert 1.5 < ratio < 2.7, ratio
PY

# Physics: p_complete 0 below one diameter (0.8 cm), 1 at five diameters (5 cm).
$py - "$scratch/local/critical_orifice.csv" <<'PY' || fail "physics"
import csv, sys
rows = list(csv.DictReader(open(sys.argv[1])))
assert len(rows) == 6, rows
for r in rows:
    p, d = float(r["p_complete"]), float(r["orifice_m"])
    if d < 0.01:
        assert p == 0 and int(r["blocked"]) == int(r["runs"]), r
    if d >= 0.05:
        assert p == 1 and float(r["flow_mean_kg_s"]) > 0, r
PY

# A rerun skips all 18; a run whose summary says interrupted is run again.
$study --out "$scratch/local" >/dev/null 2>"$scratch/rerun.log"
[ "$(grep -c "done before" "$scratch/rerun.log")" = 18 ] || fail "the rerun did not skip the 18 finished runs"
summary=$(ls -d "$scratch"/local/runs/*seed2 | head -1)/summary.json
$py - "$summary" <<'PY'
import json, sys
j = json.load(open(sys.argv[1])); j["status"] = "interrupted"; json.dump(j, open(sys.argv[1], "w"))
PY
$study --out "$scratch/local" >/dev/null 2>"$scratch/rerun2.log"
[ "$(grep -c "done before" "$scratch/rerun2.log")" = 17 ] || fail "the interrupted run was not redone"
diff <(strip "$scratch/local/critical_orifice.csv") <(strip "$scratch/mpi/critical_orifice.csv") >/dev/null \
  || fail "the redone run changed the results"
# The same 18 points as a smaller [grid] and [[extra_grid]] tables (keys in another order):
# the same runs, found done, and the same merged tables.
sed "s|^scene = .*|scene = \"$src/tests/data/ensemble_hopper.toml\"|; s|^\"hopper.orifice\" = .*|\"hopper.orifice\" = [0.008, 0.02]|" \
  "$src/tests/data/ensemble_spec.toml" > "$scratch/spec_extra.toml"
printf '[[extra_grid]]\n"hopper.orifice" = [0.05]\n"hopper.half_angle" = [60]\n[[extra_grid]]\n"hopper.half_angle" = [30]\n"hopper.orifice" = [0.05]\n' \
  >> "$scratch/spec_extra.toml"
$py "$src/scripts/study.py" "$scratch/spec_extra.toml" --facet "$facet" --out "$scratch/local" >/dev/null 2>"$scratch/extra.log" \
  || fail "the study with [[extra_grid]]: $(tail -2 "$scratch/extra.log")"
[ "$(grep -c "done before" "$scratch/extra.log")" = 18 ] || fail "[[extra_grid]]: not the grid's 18 runs"
for t in $merged; do
  diff <(strip "$scratch/local/$t.csv") <(strip "$scratch/mpi/$t.csv") >/dev/null \
    || fail "$t.csv: the study with [[extra_grid]] differs from the local run"
done
# Two particle sets in one results file, one compared with the other (compare_with): the same
# runs under two names must give a flow-rate ratio of 1 (to the tables' 6 digits).
for p in b a; do
  sed "s|^particles = .*|particles = \"$p\"\nresults = \"$scratch/results/critical_orifice.csv\"$([ $p = a ] && echo '\ncompare_with = \"b\"')|; s|^scene = .*|scene = \"$src/tests/data/ensemble_hopper.toml\"|" \
    "$src/tests/data/ensemble_spec.toml" > "$scratch/spec_$p.toml"
  $py "$src/scripts/study.py" "$scratch/spec_$p.toml" --facet "$facet" --out "$scratch/local" >/dev/null 2>&1 \
    || fail "particle set $p"
done
$py - "$scratch/results/a_vs_b.csv" <<'PY' || fail "a_vs_b.csv"
import csv, sys
rows = list(csv.DictReader(open(sys.argv[1])))
assert len(rows) == 2, rows  # the 5 cm orifice at both angles: the only points that emptied
for r in rows:
    assert abs(float(r["flow_ratio"]) - 1) < 2e-5 and float(r["flow_ratio_sem"]) > 0, r
PY

# An archive (kept in the repository) carries finished runs to another checkout or machine:
# a first study writes it; a second, with another output directory and a copy of the scene
# elsewhere (another checkout), runs nothing and merges the same tables.
mkdir -p "$scratch/checkout2"
cp "$src/tests/data/ensemble_hopper.toml" "$scratch/checkout2/"
sed "s|^scene = .*|scene = \"ensemble_hopper.toml\"\narchive = \"archive\"|" \
  "$src/tests/data/ensemble_spec.toml" > "$scratch/checkout2/spec.toml"
mkdir -p "$scratch/checkout1" && cp "$scratch/checkout2/spec.toml" "$scratch/checkout2/ensemble_hopper.toml" "$scratch/checkout1/"
$py "$src/scripts/study.py" "$scratch/checkout1/spec.toml" --facet "$facet" --out "$scratch/arch1" --jobs 2 >/dev/null 2>&1 \
  || fail "the archived study"
[ "$(ls "$scratch/checkout1/archive" | wc -l)" = 18 ] || fail "the archive does not hold the 18 runs"
cp -r "$scratch/checkout1/archive" "$scratch/checkout2/"
$py "$src/scripts/study.py" "$scratch/checkout2/spec.toml" --facet "$facet" --out "$scratch/arch2" >/dev/null 2>"$scratch/arch2.log" \
  || fail "the study from the archive"
[ "$(grep -c "done before" "$scratch/arch2.log")" = 18 ] || fail "the archived runs were run again"
for t in $merged; do
  diff "$scratch/arch1/$t.csv" "$scratch/arch2/$t.csv" >/dev/null || fail "$t.csv: the archive's merge differs"
  diff <(strip "$scratch/arch1/$t.csv") <(strip "$scratch/mpi/$t.csv") >/dev/null || fail "$t.csv: the archived study differs from the local run"
done

# A run stopped by a signal (its summary says interrupted) is not archived, and is made again
# on another checkout; nor is one that an archive holds from before that rule. Here facet
# reports every seed-2 run interrupted.
cat > "$scratch/interrupted_facet" <<EOF
#!$py
import json, subprocess, sys
rc = subprocess.call(["$facet"] + sys.argv[1:])
out = sys.argv[sys.argv.index("--out") + 1] if "--out" in sys.argv else ""
if out.endswith("seed2"):
    j = json.load(open(out + "/summary.json"))
    j["status"] = "interrupted"
    json.dump(j, open(out + "/summary.json", "w"))
sys.exit(rc)
EOF
chmod +x "$scratch/interrupted_facet"
mkdir -p "$scratch/checkout3"
cp "$scratch/checkout2/spec.toml" "$scratch/checkout2/ensemble_hopper.toml" "$scratch/checkout3/"
$py "$src/scripts/study.py" "$scratch/checkout3/spec.toml" --facet "$scratch/interrupted_facet" \
  --out "$scratch/arch3" --jobs 2 >/dev/null 2>&1 || true
n2=$(ls -d "$scratch"/arch3/runs/*seed2 | wc -l)
[ "$n2" -gt 0 ] && [ "$(ls "$scratch/checkout3/archive" | wc -l)" = $((18 - n2)) ] \
  || fail "interrupted runs were archived ($(ls "$scratch/checkout3/archive" | wc -l) of 18, $n2 interrupted)"
$py "$src/scripts/study.py" "$scratch/checkout3/spec.toml" --facet "$facet" --out "$scratch/arch4" \
  >/dev/null 2>"$scratch/arch4.log" || fail "the study after interrupted runs"
[ "$(grep -c "done before" "$scratch/arch4.log")" = $((18 - n2)) ] || fail "interrupted runs not made again"
one=$(ls -d "$scratch"/checkout3/archive/*seed1 | head -1)/summary.json
$py - "$one" <<'PY'
import json, sys
j = json.load(open(sys.argv[1])); j["status"] = "interrupted"; json.dump(j, open(sys.argv[1], "w"))
PY
$py "$src/scripts/study.py" "$scratch/checkout3/spec.toml" --facet "$facet" --out "$scratch/arch5" \
  >/dev/null 2>"$scratch/arch5.log" || fail "the study with an archived interrupted run"
[ "$(grep -c "done before" "$scratch/arch5.log")" = 17 ] || fail "an archived interrupted run counted as done"
diff <(strip "$scratch/arch5/critical_orifice.csv") <(strip "$scratch/mpi/critical_orifice.csv") >/dev/null \
  || fail "critical_orifice.csv: the study after interrupted runs differs from the local run"

# A run killed (SIGKILL, as at a session's end) after it wrote a checkpoint goes on from it
# on the next call, and ends the same as the run made in one piece. Here facet writes a
# checkpoint every 0.05 s of wall time and is killed as soon as one is there; a third of
# the grid (--shard 0/3).
cat > "$scratch/killed_facet" <<EOF
#!$py
import os, signal, subprocess, sys, time
args = sys.argv[1:]
ck = os.path.join(args[args.index("--out") + 1], "checkpoint", "progress.json")
p = subprocess.Popen(["$facet"] + args + ["--set", "output.checkpoint_interval=0.05"])
while p.poll() is None:
    if os.path.exists(ck):
        p.send_signal(signal.SIGKILL)
        sys.exit(p.wait())
    time.sleep(0.002)
sys.exit(p.returncode)
EOF
chmod +x "$scratch/killed_facet"
$py "$src/scripts/study.py" "$src/tests/data/ensemble_spec.toml" --facet "$scratch/killed_facet" \
  --out "$scratch/killed" --shard 0/3 >/dev/null 2>&1 || true
$study --out "$scratch/killed" --shard 0/3 >/dev/null 2>"$scratch/killed.log" || fail "resuming the killed runs"
$py - "$scratch/killed/runs" "$scratch/local/runs" <<'PY' || fail "resumed runs differ from the local run"
import json, os, sys
resumed = 0
names = sorted(os.listdir(sys.argv[1]))
assert len(names) == 6, names
for name in names:
    a = json.load(open(os.path.join(sys.argv[1], name, "summary.json")))
    b = json.load(open(os.path.join(sys.argv[2], name, "summary.json")))
    resumed += a["pieces"] == 2
    for k in ("status", "message", "steps", "simulated_time_s", "flow_rate_kg_per_s",
              "flow_rate_past_orifice_kg_per_s", "packing_height_m", "particles_discharged"):
        assert k in b and a.get(k) == b.get(k), (name, k, a.get(k), b.get(k))
    assert not os.path.exists(os.path.join(sys.argv[1], name, "checkpoint")), name
assert resumed > 0, "no run was killed after a checkpoint"
print(f"{resumed} of {len(names)} runs resumed from a checkpoint, each the same as in one piece")
PY

# With an archive, the checkpoint of a run killed after it wrote one is kept there too, and
# another checkout (a fresh output folder, as on another machine) goes on from it.
mkdir -p "$scratch/checkout4"
cp "$scratch/checkout2/spec.toml" "$scratch/checkout2/ensemble_hopper.toml" "$scratch/checkout4/"
$py "$src/scripts/study.py" "$scratch/checkout4/spec.toml" --facet "$scratch/killed_facet" \
  --out "$scratch/arch6" --shard 0/3 >/dev/null 2>&1 || true
n_ck=$(ls -d "$scratch"/checkout4/archive/*/checkpoint 2>/dev/null | wc -l)
[ "$n_ck" -gt 0 ] || fail "no checkpoint of a killed run was archived"
$py "$src/scripts/study.py" "$scratch/checkout4/spec.toml" --facet "$facet" --out "$scratch/arch7" \
  --shard 0/3 >/dev/null 2>"$scratch/arch7.log" || fail "resuming from the archive's checkpoints"
$py - "$scratch/arch7/runs" "$scratch/local/runs" "$scratch/checkout4/archive" "$n_ck" <<'PY' \
  || fail "runs resumed from archived checkpoints differ from the local run"
import json, os, sys
resumed = 0
for name in sorted(os.listdir(sys.argv[1])):
    a = json.load(open(os.path.join(sys.argv[1], name, "summary.json")))
    b = json.load(open(os.path.join(sys.argv[2], name, "summary.json")))
    resumed += a["pieces"] == 2
    for k in ("status", "message", "steps", "simulated_time_s", "flow_rate_kg_per_s",
              "packing_height_m", "particles_discharged"):
        assert k in b and a.get(k) == b.get(k), (name, k, a.get(k), b.get(k))
    arch = os.path.join(sys.argv[3], name)
    assert os.path.exists(os.path.join(arch, "summary.json")), name
    assert not os.path.exists(os.path.join(arch, "checkpoint")), name
assert resumed == int(sys.argv[4]), (resumed, sys.argv[4])
print(f"{resumed} runs resumed on another checkout from the archive's checkpoints")
PY

echo "ensemble.sh: local, mpirun -np 2 and 2 shards agree on 18 runs; physics, resume, the archive, interrupted runs and runs resumed from checkpoints, here and on another checkout, hold"
