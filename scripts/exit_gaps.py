#!/usr/bin/python3
"""How long the flow of a discharge pauses: for each study archive given, the longest time
between two particles leaving (from each run's discharge.csv, sampled every 0.01 s), among
the runs that did not block and among those that did (before their last particle). A run is
called blocked when no particle has left for `[discharge] blocked_after` (default 1 s): a
pause longer than that in a flowing run would have been called an arch, and the longest
pause measured says how much shorter the wait could be without changing a verdict.

    scripts/exit_gaps.py scenes/studies/results/critical_orifice_dice_runs [ARCHIVE ...]
"""
import csv
import glob
import json
import os
import sys


def longest_gap(run):
    with open(os.path.join(run, "discharge.csv")) as f:
        rows = list(csv.DictReader(f))
    t = [float(r["time_since_open_s"]) for r in rows]
    n = [int(r["particles_discharged"]) for r in rows]
    exits = [t[i] for i in range(1, len(n)) if n[i] > n[i - 1]]
    return max((b - a for a, b in zip(exits, exits[1:])), default=0.0)


def main():
    if len(sys.argv) < 2:
        sys.exit(__doc__)
    for archive in sys.argv[1:]:
        if not os.path.isdir(archive):
            sys.exit(f"exit_gaps: {archive}: no such folder (a study's archive of runs)")
        runs = []
        for run in sorted(glob.glob(os.path.join(archive, "*", "summary.json"))):
            d = os.path.dirname(run)
            if not os.path.exists(os.path.join(d, "discharge.csv")):
                continue
            with open(run) as f:
                status = json.load(f).get("status")
            runs.append((os.path.basename(d), status, longest_gap(d)))
        print(f"{archive}: {len(runs)} runs")
        for blocked in (False, True):
            part = [r for r in runs if (r[1] == "blocked") == blocked]
            if not part:
                continue
            worst = sorted(part, key=lambda r: -r[2])[:3]
            print(f"  {'blocked' if blocked else 'not blocked'} ({len(part)}): longest pause "
                  f"between exits {worst[0][2]:.2f} s ("
                  + ", ".join(f"{name} {status} {gap:.2f} s" for name, status, gap in worst) + ")")


if __name__ == "__main__":
    main()
