#!/usr/bin/python3
"""Charts and tables of seeds.md study 2 (cohesive polygons in a 2D wedge hopper) from the
results that scripts/study.py wrote for scenes/studies/cohesive_2d_*.toml:

    /usr/bin/python3 scripts/cohesive_2d.py [--results scenes/studies/results]
        [--charts scenes/studies/charts]

- cohesive_2d_critical.csv / _fit.csv (cohesive_2d_shapes.toml, with the circles' smaller
  orifices from cohesive_2d_circles.csv / _fit.csv): B_c, the 50 % orifice of
  the logistic fit of the probability of a complete discharge, with its bootstrap interval,
  and B0 / B100, against the number of corners (circles drawn at the right), in cm and in
  circumdiameters d (1 cm). Chart cohesive_2d_shapes.png.
- cohesive_2d_mix.csv / _fit.csv (cohesive_2d_mix.toml), if present: B_c against the share
  of circles in a pentagon-circle mix, with a straight line fitted through the points (is
  it linear?). Chart cohesive_2d_mix.png.
- cohesive_2d_vibrator.csv (cohesive_2d_vibrator.toml), with the further seeds of
  cohesive_2d_vibrator_seeds.csv added to its counts: the complete discharges through 4 to 6
  cm with the vibrator at each height, amplitude and frequency and in the still hopper (the
  shape study's pentagons, with its 7 and 8 cm runs); B_c per setting from its own logistic
  fit and from curves with one slope shared by every setting, whose shifts from the still
  hopper (with 95 % intervals, delta method) say whether and where a vibrator lowers B_c.
  Chart cohesive_2d_vibrator.png (against the height at 20 Hz; against the frequency).
- cohesive_2d_bond.csv / _fit.csv (cohesive_2d_bond.toml), if present: the circles' B_c
  against the Bond number (0, 0.5, 2 and 4, with the scene's 1 from the circle runs above).
  Chart cohesive_2d_bond.png.
- cohesive_2d_scaling_runs/ (cohesive_2d_scaling.toml): the flow rate made dimensionless,
  W / (rho t sqrt(g) d^(3/2)), at full and half size.
Prints the tables (Markdown) that scenes/studies/REPORT.md quotes.
"""
import argparse
import csv
import json
import math
import os
import re
import statistics
import sys

import numpy as np
import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import study  # noqa: E402  (scripts/study.py, beside this file: slug, its run names)

D = 0.01  # the particles' circumdiameter in the full-size scene (m)
RHO = 2500.0  # kg/m^3
G = 9.81  # m/s^2


def read_csv(path):
    if not os.path.exists(path):
        return None
    with open(path) as f:
        return list(csv.DictReader(f))


def num(v):
    try:
        return float(v)
    except (TypeError, ValueError):
        return math.nan


def corners(label):
    m = re.match(r"(triangles|squares|pentagons|hexagons|heptagons|octagons|circles)", label)
    return {"triangles": 3, "squares": 4, "pentagons": 5, "hexagons": 6, "heptagons": 7,
            "octagons": 8, "circles": math.inf}.get(m.group(1) if m else "", math.nan)


def bc_cm(f):
    """A fit row's B_c (the logistic 50 % orifice) and its bootstrap interval, in cm."""
    return tuple(100 * num(f.get(k)) for k in ("p50_orifice_m", "p50_ci_low_m", "p50_ci_high_m"))


def shapes(results, charts):
    rows = read_csv(os.path.join(results, "cohesive_2d_critical.csv"))
    fits = read_csv(os.path.join(results, "cohesive_2d_critical_fit.csv"))
    if not rows or not fits:
        print("no cohesive_2d_critical.csv yet", file=sys.stderr)
        return None
    fits = [f for f in fits if f["particles"] == "cohesive_2d"]
    rows = [r for r in rows if r["particles"] == "cohesive_2d"]
    # The circles pass every orifice of the shape study: cohesive_2d_circles.toml takes them
    # through smaller ones, and its fit (over 2-4 cm; from 4 cm up every run emptied) is theirs.
    crows = read_csv(os.path.join(results, "cohesive_2d_circles.csv")) or []
    cfits = read_csv(os.path.join(results, "cohesive_2d_circles_fit.csv")) or []
    have = {(r["setting"], r["orifice_m"]) for r in rows}
    rows += [r for r in crows if (r["setting"], r["orifice_m"]) not in have]
    for cf in cfits:
        fits = [cf if f["setting"] == cf["setting"] else f for f in fits]
    fits.sort(key=lambda f: corners(f["setting"]))
    print("\n| particles | " + " | ".join(
        f"{100 * num(o):g} cm" for o in sorted({r["orifice_m"] for r in rows}, key=num)) +
        " | B0 | B100 | B_c (50 %) [95 %] |")
    orifices = sorted({r["orifice_m"] for r in rows}, key=num)
    print("|---|" + "---|" * (len(orifices) + 3))
    for f in fits:
        mine = {r["orifice_m"]: r for r in rows if r["setting"] == f["setting"]}
        cells = [f"{mine[o]['complete']}/{mine[o]['runs']}" if o in mine else "-"
                 for o in orifices]
        p50, lo, hi = bc_cm(f)
        bc = f"{p50:.2f} [{lo:.1f}, {hi:.1f}]" if not math.isnan(p50) else "-"
        print(f"| {f['setting']} | " + " | ".join(cells) +
              f" | {100 * num(f['B0_m']):g} | {100 * num(f['B100_m']):g} | {bc} |")
    fig, ax = plt.subplots(figsize=(6.5, 4.2), dpi=120)
    xs, ys, lo_e, hi_e, b0s, b100s = [], [], [], [], [], []
    for f in fits:
        n = corners(f["setting"])
        x = 10 if math.isinf(n) else n
        p50, lo, hi = bc_cm(f)
        xs.append(x)
        ys.append(p50)
        lo_e.append(p50 - lo if not math.isnan(lo) else 0)
        hi_e.append(hi - p50 if not math.isnan(hi) else 0)
        b0s.append(100 * num(f["B0_m"]))
        b100s.append(100 * num(f["B100_m"]))
    ax.errorbar(xs, ys, yerr=[lo_e, hi_e], fmt="o", capsize=4, color="C0",
                label="B_c: 50 % of a logistic fit, 95 % bootstrap interval")
    ax.plot(xs, b0s, "v", color="C3", label="B0: largest orifice with no complete discharge")
    ax.plot(xs, b100s, "^", color="C2", label="B100: smallest with every discharge complete")
    ax.set_xticks([3, 4, 5, 6, 7, 8, 10])
    ax.set_xticklabels(["3", "4", "5", "6", "7", "8", "circles"])
    ax.set_xlabel("corners of the regular polygon (all 1 cm across their corners)")
    ax.set_ylabel("orifice (cm = circumdiameters)")
    ax.set_title("Cohesive particles (Bo = 1) in a 2D wedge hopper: the critical orifice",
                 fontsize=10)
    ax.legend(fontsize=7, loc="upper right")
    ax.grid(alpha=0.3)
    fig.tight_layout()
    out = os.path.join(charts, "cohesive_2d_shapes.png")
    fig.savefig(out)
    print(f"wrote {out}", file=sys.stderr)


def mix(results, charts):
    fits = read_csv(os.path.join(results, "cohesive_2d_mix_fit.csv"))
    if not fits:
        return
    fits = [f for f in fits if f["particles"] == "cohesive_2d_mix"]
    # The circles' B_c from their own orifices (cohesive_2d_circles.toml), as in shapes().
    cfits = {f["setting"]: f for f in read_csv(os.path.join(
        results, "cohesive_2d_circles_fit.csv")) or []}
    fits = [cfits.get(f["setting"], f) for f in fits]
    pts = []
    for f in fits:
        m = re.search(r"(\d+) % circles", f["setting"])
        share = (float(m.group(1)) if m else 0.0 if f["setting"] == "pentagons" else
                 100.0 if f["setting"] == "circles" else math.nan)
        if not math.isnan(share) and not math.isnan(num(f["p50_orifice_m"])):
            pts.append((share, 100 * num(f["p50_orifice_m"]),
                        100 * num(f["p50_ci_low_m"]), 100 * num(f["p50_ci_high_m"])))
    pts.sort()
    if len(pts) < 2:
        return
    x = [p[0] for p in pts]
    y = [p[1] for p in pts]
    mx, my = statistics.fmean(x), statistics.fmean(y)
    b = sum((a - mx) * (c - my) for a, c in zip(x, y)) / sum((a - mx) ** 2 for a in x)
    a = my - b * mx
    res = [c - (a + b * xx) for xx, c in zip(x, y)]
    print("\n| circles in the mix | B_c (50 %) [95 %] |\n|---|---|")
    for p in pts:
        print(f"| {p[0]:g} % | {p[1]:.2f} [{p[2]:.1f}, {p[3]:.1f}] cm |")
    print(f"\nmix: B_c = {a:.2f} cm {b * 100:+.3f} cm per 100 % circles; residuals "
          + ", ".join(f"{r:+.2f}" for r in res) + " cm")
    fig, ax = plt.subplots(figsize=(6, 4), dpi=120)
    ax.errorbar(x, y, yerr=[[c - p[2] for c, p in zip(y, pts)], [p[3] - c for c, p in
                                                               zip(y, pts)]],
                fmt="o", capsize=4, label="B_c (50 %), 95 % bootstrap interval")
    ax.plot([0, 100], [a, a + 100 * b], "--", color="C1", label="straight line, least squares")
    ax.set_xlabel("circles in the mix (% by number), the rest pentagons")
    ax.set_ylabel("B_c (cm = circumdiameters)")
    ax.legend(fontsize=8)
    ax.grid(alpha=0.3)
    fig.tight_layout()
    out = os.path.join(charts, "cohesive_2d_mix.png")
    fig.savefig(out)
    print(f"wrote {out}", file=sys.stderr)


def shared_slope_fit(groups, ref):
    """Logistic curves with one slope for every group and a shift each: logit p = a_g + b D,
    by maximum likelihood over the binomial counts (damped Newton, a weak ridge on b).
    `groups` maps a label to [(D in m, complete, runs)]. Returns {label: (B_c, shift from
    `ref`, its 95 % half-width, B_c's 95 % half-width)} (B_c = -a_g / b, the 50 % orifice; the
    half-widths from the inverse of the information matrix by the delta method) and the slope
    b (1/m), or None where it does not converge. With one group it is that group's own fit."""
    labels = sorted(lab for lab, g in groups.items()
                    if 0 < sum(k for _, k, _ in g) < sum(n for _, _, n in g))
    if ref not in labels:
        return None
    m = len(labels)
    x0 = statistics.fmean(d for g in groups.values() for d, _, _ in g)
    ds = [d for g in groups.values() for d, _, _ in g]
    ridge = 1e-3 * (100 * (max(ds) - min(ds)) or 1.0) ** 2
    theta = np.zeros(m + 1)  # a_g (about x0, in cm), then b (per cm)
    for _ in range(200):
        grad = np.zeros(m + 1)
        hess = np.zeros((m + 1, m + 1))
        for i, lab in enumerate(labels):
            for d, k, n in groups[lab]:
                u = 100 * (d - x0)
                p = 1 / (1 + math.exp(-max(-700, min(700, theta[i] + theta[m] * u))))
                r, w = k - n * p, n * p * (1 - p)
                grad[i] += r
                grad[m] += r * u
                hess[i, i] += w
                hess[i, m] += w * u
                hess[m, i] += w * u
                hess[m, m] += w * u * u
        # study.py's weak ridge on the slope (1e-3 in units of the orifice range), so that
        # counts that separate all but perfectly still give a finite, steep curve.
        grad[m] -= ridge * theta[m]
        hess[m, m] += ridge
        try:
            step = np.linalg.solve(hess + 1e-9 * np.eye(m + 1), grad)
        except np.linalg.LinAlgError:
            return None
        big = float(np.max(np.abs(step)))
        if big > 2:  # damped: a steep curve's first steps overshoot
            step *= 2 / big
        theta += step
        if big < 1e-10:
            break
    else:
        return None
    cov = np.linalg.inv(hess)
    b = theta[m]
    if not b > 0 or np.max(np.abs(theta[:m])) > 50:
        return None
    r = labels.index(ref)

    def half(g):  # 95 % half-width (m) of a quantity in cm with gradient g
        return 1.96 * math.sqrt(max(float(g @ cov @ g), 0.0)) / 100

    out = {}
    for i, lab in enumerate(labels):
        bc = x0 + (-theta[i] / b) / 100
        grad_bc = np.zeros(m + 1)  # B_c = x0 - a_i / b, in cm
        grad_bc[i] = -1 / b
        grad_bc[m] = theta[i] / b ** 2
        grad_shift = np.zeros(m + 1)  # shift = -(a_i - a_r) / b, in cm
        grad_shift[i] -= 1 / b
        grad_shift[r] += 1 / b
        grad_shift[m] = (theta[i] - theta[r]) / b ** 2
        shift = -(theta[i] - theta[r]) / b / 100
        out[lab] = (bc, shift, half(grad_shift), half(grad_bc))
    return out, b


def vibrator(results, charts):
    rows = read_csv(os.path.join(results, "cohesive_2d_vibrator.csv"))
    if not rows:
        print("no cohesive_2d_vibrator.csv yet", file=sys.stderr)
        return
    still = "pentagons"  # the still hopper: the shape study's pentagons, the same runs
    # Its 7 and 8 cm runs (all complete) from the shape study, so that its curve is anchored;
    # the further seeds at 5 and 6 cm (cohesive_2d_vibrator_seeds.toml) added to the counts.
    have = {r["orifice_m"] for r in rows if r["setting"] == still}
    rows = rows + [r for r in read_csv(os.path.join(results, "cohesive_2d_critical.csv")) or []
                   if r["setting"] == still and r["orifice_m"] not in have]
    rows = rows + (read_csv(os.path.join(results, "cohesive_2d_vibrator_seeds.csv")) or [])
    counts = {}  # setting -> orifice (m) -> [complete, runs]
    for r in rows:
        c = counts.setdefault(r["setting"], {}).setdefault(num(r["orifice_m"]), [0, 0])
        c[0] += int(r["complete"])
        c[1] += int(r["runs"])
    groups = {lab: [(d, k, n) for d, (k, n) in sorted(c.items())] for lab, c in counts.items()}
    shared = shared_slope_fit(groups, still)
    if not shared:
        print("the shared-slope fit did not converge", file=sys.stderr)
        return
    orifices = sorted({d for c in counts.values() for d in c})

    def describe(label):  # (A in mm, h in cm, f in Hz) of a vibrator, None for the still one
        m = re.match(r"A ([\d.]+) mm, h ([\d.]+) cm(?:, ([\d.]+) Hz)?$", label)
        return (float(m.group(1)), float(m.group(2)), float(m.group(3) or 20)) if m else None

    def peak_g(a_mm, f_hz):  # the vibrator's peak acceleration A (2 pi f)^2 in g
        return a_mm * 1e-3 * (2 * math.pi * f_hz) ** 2 / G

    def rank(label):  # the still hopper, then 20 Hz by amplitude and height, then the rest
        d = describe(label)
        return (0,) if d is None else (1, d[2] != 20, d[0], d[1], d[2])

    order = sorted(groups, key=rank)
    print("\n| vibrator | " + " | ".join(f"{100 * o:g} cm" for o in orifices) +
          " | B_c (own fit) +- 95 % | B_c (shared slope) | shift from still [95 %] |")
    print("|---|" + "---|" * (len(orifices) + 3))
    for lab in order:
        mine = counts[lab]
        cells = [f"{mine[o][0]}/{mine[o][1]}" if o in mine else "-" for o in orifices]
        own = shared_slope_fit({lab: groups[lab]}, lab)  # "-" where it does not rise
        own = own and own[0][lab]
        own = f"{100 * own[0]:.2f} +- {100 * own[3]:.2f}" if own and \
            orifices[0] - 0.01 <= own[0] <= orifices[-1] + 0.01 else "-"
        if lab in shared[0]:
            bc, shift, half, _ = shared[0][lab]
            sh = (f"{100 * bc:.2f}", "reference" if lab == still else
                  f"{100 * shift:+.2f} [{100 * (shift - half):+.2f}, {100 * (shift + half):+.2f}]")
        else:
            sh = ("-", "-")
        d = describe(lab)
        name = "still" if lab == still else \
            f"A {d[0]:g} mm, f {d[2]:g} Hz ({peak_g(d[0], d[2]):.1f} g), h {d[1]:g} cm"
        print(f"| {name} | " + " | ".join(cells) + f" | {own} | {sh[0]} | {sh[1]} |")
    print(f"shared slope: {shared[1]:.2f} per cm of orifice (logit)")
    fig, (ax, bx) = plt.subplots(1, 2, figsize=(9.5, 4.2), dpi=120,
                                 gridspec_kw={"width_ratios": [2, 1]}, sharey=True)
    bc_still = shared[0][still][0]
    by_a, by_f = {}, {}
    for lab in order:
        d = describe(lab)
        if d and lab in shared[0]:
            if d[2] == 20:
                by_a.setdefault(d[0], []).append((d[1], shared[0][lab]))
            if d[0] == 2 and d[1] == 8:
                by_f[d[2]] = shared[0][lab]
    for k, (amp, pts) in enumerate(sorted(by_a.items())):
        h = [x + 0.3 * (k - 0.5) for x, _ in pts]
        y = [100 * (bc_still + v[1]) for _, v in pts]
        e = [100 * v[2] for _, v in pts]
        ax.errorbar(h, y, yerr=e, fmt="o-", capsize=3,
                    label=f"A = {amp:g} mm (peak {peak_g(amp, 20):.1f} g)")
    fs = sorted(by_f)
    bx.errorbar(fs, [100 * (bc_still + by_f[f][1]) for f in fs],
                yerr=[100 * by_f[f][2] for f in fs], fmt="s-", color="C1", capsize=3,
                label="A = 2 mm, h = 8 cm")
    for a in (ax, bx):
        a.axhline(100 * bc_still, color="grey", lw=1,
                  label=f"still hopper: B_c = {100 * bc_still:.2f} cm")
        a.grid(alpha=0.3)
        a.legend(fontsize=7)
    ax.set_xlabel("height of the vibrator's middle above the orifice (cm); f = 20 Hz")
    ax.set_ylabel("effective B_c: 50 % orifice (cm)")
    bx.set_xscale("log", base=2)
    bx.set_xticks(fs, [f"{f:g}\n({peak_g(2, f):.1f} g)" for f in fs])
    bx.set_xlabel("vibrator frequency (Hz), peak acceleration")
    fig.suptitle("Pentagons (Bo = 1), a vibrator on one wall: the critical orifice", fontsize=10)
    fig.text(0.01, 0.01, "logistic curves with one shared slope, a shift per setting; bars: "
             "95 % interval of the shift from the still hopper", fontsize=7)
    fig.tight_layout(rect=(0, 0.04, 1, 1))
    out = os.path.join(charts, "cohesive_2d_vibrator.png")
    fig.savefig(out)
    print(f"wrote {out}", file=sys.stderr)


def paired(results):
    """Settings whose runs share their packings (the vibrator starts at the gate's opening, so
    the fill and settle of one seed and orifice are the same bits at one vibrator height):
    per pair of settings, how often both complete, both block, or only one completes, from
    the archived runs, with a two-sided sign test over the discordant packings."""
    runs = os.path.join(results, "cohesive_2d_runs")
    if not os.path.isdir(runs):
        return

    def outcomes(label):  # (orifice slug, seed) -> complete (the flow ended or emptied)
        out = {}
        stem = study.slug(label) + "_orifice_"
        for name in os.listdir(runs):
            m = re.fullmatch(re.escape(stem) + r"(0_\d+)_seed(\d+)", name)
            if not m:
                continue
            with open(os.path.join(runs, name, "summary.json")) as f:
                st = json.load(f)["status"]
            if st in ("complete", "stopped", "blocked"):
                out[m.groups()] = st != "blocked"
        return out

    pairs = [(f"A 2 mm, h {h} cm", f"A 1 mm, h {h} cm") for h in ("1.5", "4", "8", "15")]
    pairs += [("A 2 mm, h 8 cm, 10 Hz", "A 2 mm, h 8 cm"), ("A 2 mm, h 8 cm, 40 Hz",
                                                           "A 2 mm, h 8 cm")]
    print("\n| on the same packings | packings | both complete | both blocked | only the "
          "first completes | only the second completes | sign test p |")
    print("|---|---|---|---|---|---|---|")
    for a, b in pairs:
        oa, ob = outcomes(a), outcomes(b)
        both = sorted(set(oa) & set(ob))
        if not both:
            continue
        n11 = sum(oa[k] and ob[k] for k in both)
        n00 = sum(not oa[k] and not ob[k] for k in both)
        n10 = sum(oa[k] and not ob[k] for k in both)
        n01 = sum(ob[k] and not oa[k] for k in both)
        n = n10 + n01
        p = min(1.0, 2 * sum(math.comb(n, k) for k in range(min(n10, n01) + 1)) / 2 ** n)
        print(f"| {a} against {b} | {len(both)} | {n11} | {n00} | {n10} | {n01} | {p:.2f} |")


def bond(results, charts):
    """B_c of the circles against the Bond number (cohesive_2d_bond.toml), with the scene's
    Bo = 1 from the shape and circle studies."""
    rows = read_csv(os.path.join(results, "cohesive_2d_bond.csv"))
    fits = read_csv(os.path.join(results, "cohesive_2d_bond_fit.csv"))
    if not rows or not fits:
        return
    # Bo = 1: the circles of cohesive_2d_shapes.toml (4-8 cm) and cohesive_2d_circles.toml
    # (2-4 cm), whose fit is the circles' B_c (as in shapes()).
    base = [r for r in (read_csv(os.path.join(results, "cohesive_2d_critical.csv")) or [])
            if r["setting"] == "circles"]
    crows = [r for r in (read_csv(os.path.join(results, "cohesive_2d_circles.csv")) or [])
             if r["setting"] == "circles"]
    have = {r["orifice_m"] for r in crows}
    one = crows + [r for r in base if r["orifice_m"] not in have]
    cfit = [f for f in (read_csv(os.path.join(results, "cohesive_2d_circles_fit.csv")) or [])
            if f["setting"] == "circles"]

    def bo(label):
        m = re.search(r"Bo ([\d.]+)", label)
        return float(m.group(1)) if m else math.nan
    table = {bo(f["setting"]): (f, [r for r in rows if r["setting"] == f["setting"]])
             for f in fits}
    if cfit and one:
        table[1.0] = (cfit[0], one)
    orifices = sorted({r["orifice_m"] for _, rs in table.values() for r in rs}, key=num)
    print("\n| circles | " + " | ".join(f"{100 * num(o):g} cm" for o in orifices) +
          " | B0 | B100 | B_c (50 %) [95 %] |")
    print("|---|" + "---|" * (len(orifices) + 3))
    xs, ys, lo_e, hi_e = [], [], [], []
    for b in sorted(table):
        f, rs = table[b]
        mine = {r["orifice_m"]: r for r in rs}
        cells = [f"{mine[o]['complete']}/{mine[o]['runs']}" if o in mine else "-"
                 for o in orifices]
        p50, lo, hi = bc_cm(f)
        bc = f"{p50:.2f} [{lo:.1f}, {hi:.1f}]" if not math.isnan(p50) else "-"
        # B0 and B100 as study.py has them, over the rows merged here (Bo 1 has two files):
        # the largest orifice with no complete run; the smallest from which on all were.
        pts = sorted((num(r["orifice_m"]), int(r["complete"]), int(r["runs"])) for r in rs)
        b0 = max((d for d, k, _ in pts if k == 0), default=math.nan)
        b100 = math.nan
        for d, k, n in reversed(pts):
            if k < n:
                break
            b100 = d
        print(f"| Bo {b:g} | " + " | ".join(cells) + f" | {100 * b0:g} | " +
              ("-" if math.isnan(b100) else f"{100 * b100:g}") + f" | {bc} |")
        if not math.isnan(p50):
            xs.append(b)
            ys.append(p50)
            lo_e.append(p50 - lo if not math.isnan(lo) else 0)
            hi_e.append(hi - p50 if not math.isnan(hi) else 0)
    fig, ax = plt.subplots(figsize=(6.5, 4.2), dpi=120)
    ax.errorbar(xs, ys, yerr=[lo_e, hi_e], fmt="o-", capsize=4,
                label="circles: B_c, 50 % of a logistic fit, 95 % bootstrap interval")
    ax.set_xlabel("Bond number Bo = F_c / (m g) per contact point")
    ax.set_ylabel("critical orifice B_c (cm = diameters)")
    ax.set_title("Cohesive circles in the 2D wedge hopper: B_c against the Bond number",
                 fontsize=10)
    ax.legend(fontsize=7, loc="upper left")
    ax.grid(alpha=0.3)
    fig.tight_layout()
    out = os.path.join(charts, "cohesive_2d_bond.png")
    fig.savefig(out)
    print(f"wrote {out}", file=sys.stderr)


def scaling(results):
    root = os.path.join(results, "cohesive_2d_scaling_runs")
    if not os.path.isdir(root):
        return
    groups = {}
    for run in sorted(os.listdir(root)):
        path = os.path.join(root, run, "summary.json")
        if not os.path.exists(path):
            continue
        with open(path) as f:
            s = json.load(f)
        half = "5_mm" in run
        kind = "circles" if run.startswith("circles") else "pentagons"
        d, t = (0.5 * D, 0.0025) if half else (D, 0.005)
        w = s.get("flow_rate_kg_per_s")
        status = s.get("outcome") or s.get("status")
        groups.setdefault((kind, half), []).append(
            (w / (RHO * t * math.sqrt(G) * d ** 1.5) if w else math.nan,
             (s.get("packing_height_m") or math.nan) / d, status))

    def ms(v):
        v = [x for x in v if not math.isnan(x)]
        if not v:
            return "-"
        se = statistics.stdev(v) / math.sqrt(len(v)) if len(v) > 1 else math.nan
        return f"{statistics.fmean(v):.2f} +- {se:.2f}"
    print("\n| particles | size | runs | W / (rho t sqrt(g) d^1.5) | packing height / d | "
          "outcomes |")
    print("|---|---|---|---|---|---|")
    for (kind, half), vals in sorted(groups.items(), key=lambda kv: (kv[0][0], kv[0][1])):
        outcomes = ", ".join(f"{k} {n}" for k, n in sorted(
            {st: sum(1 for *_, x in vals if x == st) for *_, st in vals}.items()))
        print(f"| {kind} | {'5 mm' if half else '1 cm'} | {len(vals)} | "
              f"{ms([x for x, _, _ in vals])} | {ms([h for _, h, _ in vals])} | {outcomes} |")


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    here = os.path.dirname(os.path.abspath(__file__))
    ap.add_argument("--results", default=os.path.join(here, "..", "scenes", "studies",
                                                      "results"))
    ap.add_argument("--charts", default=os.path.join(here, "..", "scenes", "studies",
                                                     "charts"))
    a = ap.parse_args()
    os.makedirs(a.charts, exist_ok=True)
    shapes(a.results, a.charts)
    mix(a.results, a.charts)
    vibrator(a.results, a.charts)
    paired(a.results)
    bond(a.results, a.charts)
    scaling(a.results)


if __name__ == "__main__":
    main()
