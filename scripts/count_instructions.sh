#!/usr/bin/env bash
# Instructions per step of the 60-degree dice scene's discharge, counted by valgrind's
# callgrind: the same count on every run, where wall time on a shared or virtual machine
# varies by 20 % and more (README, *Speed*). Compares facet builds on the same work.
#
#   scripts/count_instructions.sh [--packing SETTLED.facet] [--seconds S] FACET [FACET ...]
#
# Each FACET (a facet binary, for example build/facet and an older revision's) runs S
# simulated seconds (default 0.01) of discharge on one thread from the settled packing of
# scenes/slice_hopper_60_dice.toml (seed 1); without --packing the first binary makes one
# (fill and settle, a minute or two). Printed per binary: the instructions per step of the
# whole step and of its stages (collision, contact forces, drift), a digest of the final
# state (the same bits: the same answers), and the ratio of each to the first binary's.
# Needs valgrind (scripts/install-deps.sh installs it).
set -euo pipefail
cd "$(dirname "$0")/.."
packing="" seconds=0.01 bins=()
while [ $# -gt 0 ]; do
  case "$1" in
    --packing) packing="$2"; shift 2 ;;
    --seconds) seconds="$2"; shift 2 ;;
    -h|--help) sed -n '2,14p' "$0"; exit 0 ;;
    *) bins+=("$1"); shift ;;
  esac
done
[ ${#bins[@]} -gt 0 ] || { echo "count_instructions.sh: give at least one facet binary" >&2; exit 2; }
command -v valgrind > /dev/null || { echo "count_instructions.sh: valgrind is not installed (run scripts/install-deps.sh)" >&2; exit 2; }
work=$(mktemp -d /tmp/facet_counts.XXXXXX)
trap 'rm -rf "$work"' EXIT
scene=scenes/slice_hopper_60_dice.toml
if [ -z "$packing" ]; then
  echo "making the settled packing (fill and settle of $scene) ..."
  "${bins[0]}" run "$scene" --quiet --out "$work/pack" --set 'scene.stages=["fill", "settle"]' \
    --set output.vtk=false --set output.snapshot_interval=0 --set render.fps=0 > /dev/null
  packing="$work/pack/settled.facet"
fi
[ -f "$packing" ] || { echo "count_instructions.sh: $packing: no such packing" >&2; exit 2; }
i=0
for b in "${bins[@]}"; do
  out="$work/run$i"
  # GOMP_SPINCOUNT set: builds before 2026-12-23 (OpenMP) restart themselves to set it
  # otherwise, and valgrind would lose them.
  GOMP_SPINCOUNT=1000 OMP_NUM_THREADS=1 valgrind --tool=callgrind --callgrind-out-file="$work/cg$i" \
    --toggle-collect='facet::Simulator::step()' "$b" run "$scene" --from "$packing" --quiet \
    --threads 1 --out "$out" --set discharge.max_time="$seconds" --set output.vtk=false \
    --set output.snapshot_interval=0 --set render.fps=0 > /dev/null 2> "$work/err$i" ||
    { cat "$work/err$i" >&2; exit 1; }
  i=$((i + 1))
done
/usr/bin/env python3 - "$work" "${bins[@]}" << 'PY'
import hashlib, json, re, subprocess, sys
work, bins = sys.argv[1], sys.argv[2:]
stages = [("whole step", r"facet::Simulator::step\(\)"), ("collision", r"facet::collide\("),
          ("contact forces", r"facet::contactForces\("), ("drift", r"facet::drift\(")]
rows = []
for i, b in enumerate(bins):
    s = json.load(open(f"{work}/run{i}/summary.json"))
    steps = sum(st["steps"] for st in s["stages"] if st["stage"] in ("open", "discharge"))
    txt = subprocess.run(["callgrind_annotate", "--inclusive=yes", "--threshold=100", f"{work}/cg{i}"],
                         capture_output=True, text=True, check=True).stdout
    got = {}
    for name, pat in stages:
        for line in txt.splitlines():
            if re.search(pat, line):
                got[name] = int(line.split()[0].replace(",", "")) / steps
                break
    digest = hashlib.sha256(open(f"{work}/run{i}/final.facet", "rb").read()).hexdigest()[:16]
    rows.append((b, steps, got, digest))
base = rows[0][2]
for b, steps, got, h in rows:
    print(f"{b}: {steps} steps, final state sha256 {h}")
    for name, _ in stages:
        if name in got:
            r = got[name] / base[name] if base.get(name) else float("nan")
            print(f"  {name:15s} {got[name]:12.0f} instructions/step   ratio {r:.3f}")
PY
