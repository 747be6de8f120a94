#!/usr/bin/python3
"""Do a seed's runs block together? In a clogging grid each seed draws the same pouring
order, orientations and drop positions at every grid point (scene.seed), so its runs at
different orifices and angles are not drawn independently. For each study archive given:
over the grid points in the transition (10 to 90 % of the runs blocked, every seed run
there), each seed's count of blocked runs, and how often the seeds' counts spread as widely
as measured (their variance) when the outcomes at each point are dealt to the seeds at
random (a permutation test, 2000 deals, its own fixed seed). A small p says that a seed's
runs agree more than chance would have them; either way the fits' intervals can resample
seeds (`bootstrap = "seeds"` in the spec), which keeps whatever agreement there is.

    scripts/seed_agreement.py scenes/studies/results/critical_orifice_dice_runs [ARCHIVE ...]
"""
import glob
import json
import os
import random
import statistics
import sys


def outcomes(archive):
    """{grid point (its overrides, the seed's own left out): {seed: blocked}}."""
    points = {}
    for run in sorted(glob.glob(os.path.join(archive, "*", "run.json"))):
        d = os.path.dirname(run)
        with open(run) as f:
            spec = json.load(f)
        with open(os.path.join(d, "summary.json")) as f:
            status = json.load(f).get("status")
        if status not in ("complete", "stopped", "blocked", "time limit"):
            continue  # a failed run says nothing about blocking
        key = tuple(spec.get("set", []))
        points.setdefault(key, {})[spec["seed"]] = status == "blocked"
    return points


def main():
    if len(sys.argv) < 2:
        sys.exit(__doc__)
    for archive in sys.argv[1:]:
        if not os.path.isdir(archive):
            sys.exit(f"seed_agreement: {archive}: no such folder (a study's archive of runs)")
        points = outcomes(archive)
        seeds = sorted({sd for runs in points.values() for sd in runs})
        trans = [runs for runs in points.values() if len(runs) == len(seeds) and
                 0.1 <= sum(runs.values()) / len(runs) <= 0.9]
        if len(trans) < 2 or len(seeds) < 3:
            print(f"{archive}: too few transition points or seeds to compare")
            continue

        def spread(table):
            return statistics.variance([sum(t[sd] for t in table) for sd in seeds])
        measured = spread(trans)
        rng = random.Random(1)
        deals, wider = 2000, 0
        for _ in range(deals):
            dealt = []
            for runs in trans:
                vals = [runs[sd] for sd in seeds]
                rng.shuffle(vals)
                dealt.append(dict(zip(seeds, vals)))
            wider += spread(dealt) >= measured
        counts = [sum(t[sd] for t in trans) for sd in seeds]
        print(f"{archive}: {len(seeds)} seeds, {len(trans)} transition points; blocked per "
              f"seed {min(counts)} to {max(counts)} (variance {measured:.2f}); permutation "
              f"p = {wider / deals:.3f}")


if __name__ == "__main__":
    main()
