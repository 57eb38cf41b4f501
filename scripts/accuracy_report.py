#!/usr/bin/env python3
"""Writes ACCURACY.md and docs/images/accuracy_<case>.png from the study's runs kept in
docs/accuracy/study_<backend>.jsonl (scripts/accuracy_study.sh): per case, the error against the
wall time on log-log axes, one series per backend and CFL factor, with the convergence order
fitted to error ~ dx^p in the legend, and the table of every run.

    /usr/bin/python3 scripts/accuracy_report.py      (Debian's python3-matplotlib)
"""
import glob
import json
import math
import os

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import matplotlib.ticker  # noqa: E402

ROOT = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..")

# What each case measures against, in the order the report shows them.
CASES = {
    "hydrostatic": ("Hydrostatic tank", "the pressure rho0 g (H - y), 0.3 s settled, averaged over 0.2 s"),
    "dam_break": ("Dam-break front", "Martin & Moyce (1952), n^2 = 2, six points up to Z = 5"),
    "cantilever": ("Cantilever period", "Euler-Bernoulli's first bending mode, a 2 cm beam 10 times as long"),
    "rotating_cube": ("Rotating elastic cube (paper figure 3)",
                      "its own rigid motion (Kabsch): a 10 cm cube spun at 2 turns a second, after 3 turns"),
    "column_a0.9": ("Granular column collapse, a = 0.9",
                    "Lube et al. (2004): run-out 1.24 a, the scene's column and E, at rest at 0.8 s"),
    "column_a2.0": ("Granular column collapse, a = 2.0",
                    "Lube et al. (2004): run-out 1.6 a^(1/2), the scene's column and E, at 1.2 s"),
    "conduction": ("Conduction across a jump in conductivity",
                   "two semi-infinite media (Carslaw & Jaeger 1959, 2.15) at 0.1 s, a bar 0.14 m across"),
    "stefan": ("Stefan front of a melting slab",
               "one-phase Stefan problem, St = 0.5 (Alexiades & Solomon 1993), a bar 0.14 m across"),
    "cahn_hilliard": ("Cahn-Hilliard decay of a mode",
                      "the linearised rate L k^2 (chi / 2 - 1 - xi^2 k^2 / 2) of one mode, its box's core, 0.1 s"),
}

# What a reader needs beside a case's numbers.
NOTES = {
    "dam_break": "The front moves away from the experiment as the spacing shrinks, towards the lead of a "
                 "free-slip floor (README, Validation).",
    "column_a0.9": "A granular front amplifies rounding: a run's run-out differs by about 5 % between the "
                   "backends at 8 mm (README, Validation), so an order fitted over three spacings is loose; "
                   "at CFL 0.2 the column runs out shorter than at 0.4 on both backends.",
    "column_a2.0": "As for a = 0.9: orders fitted over three spacings are loose.",
}


def load():
    runs = []
    for path in sorted(glob.glob(os.path.join(ROOT, "docs/accuracy/study_*.jsonl"))):
        with open(path) as f:
            runs += [json.loads(line) for line in f if line.strip()]
    return runs


def fitted_order(points):
    """Least-squares slope of log(error) against log(dx): the p of error ~ dx^p."""
    pts = [(math.log(r["dx"]), math.log(r["error"])) for r in points if r["error"] > 0]
    if len(pts) < 2:
        return None
    mx = sum(x for x, _ in pts) / len(pts)
    my = sum(y for _, y in pts) / len(pts)
    sxx = sum((x - mx) ** 2 for x, _ in pts)
    return sum((x - mx) * (y - my) for x, y in pts) / sxx if sxx > 0 else None


def series_of(runs):
    series = {}
    for r in runs:
        series.setdefault((r["backend"], r["device"], r["cfl"]), []).append(r)
    for points in series.values():
        points.sort(key=lambda r: -r["dx"])
    return series


def plot(case, title, series):
    fig, ax = plt.subplots(figsize=(6.4, 4.4), dpi=100)
    for (backend, device, cfl), points in sorted(series.items()):
        p = fitted_order(points)
        order = f", order {p:.2f}" if p is not None else ""
        ax.loglog([r["wall_s"] for r in points], [r["error"] for r in points],
                  "o-" if backend == "cuda" else "s--", label=f"{backend} ({device}), CFL {cfl:g}{order}")
        for r in points:
            ax.annotate(f"{r['dx'] * 1000:g} mm", (r["wall_s"], r["error"]), fontsize=7,
                        textcoords="offset points", xytext=(4, 4))
    unit = points[0]["unit"]
    ax.set_xlabel("wall time (s)")
    ax.set_ylabel(f"error ({unit})" if unit != "1" else "relative error")
    ax.set_title(title)
    for axis in (ax.xaxis, ax.yaxis):
        axis.set_major_formatter(matplotlib.ticker.FormatStrFormatter("%g"))
        axis.set_minor_formatter(matplotlib.ticker.NullFormatter())
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(fontsize=7)
    fig.tight_layout()
    path = f"docs/images/accuracy_{case}.png"
    fig.savefig(os.path.join(ROOT, path))
    plt.close(fig)
    return path


def what_halving_buys(points):
    """From the finest two runs of a series: the factor the error falls by, and the time's."""
    if len(points) < 2 or points[-1]["error"] <= 0:
        return None
    a, b = points[-2], points[-1]
    return a["error"] / b["error"], b["wall_s"] / max(a["wall_s"], 1e-9), b


def sweep_section():
    """The stability sweep's table (scripts/stability_sweep.sh), one row per case and backend."""
    rows = []
    for path in sorted(glob.glob(os.path.join(ROOT, "docs/accuracy/sweep_*.jsonl"))):
        with open(path) as f:
            rows += [json.loads(line) for line in f if line.strip()]
    if not rows:
        return []
    out = ["## Stability sweep", "",
           "Written from `docs/accuracy/sweep_<backend>.jsonl` (`scripts/stability_sweep.sh`): small scenes at",
           "the ends of each parameter's range. A run passes when it ends with its energy never more than",
           "5 % above where it started (the walls do no work), no particle centre below the floor's face and",
           "finite positions, or when it stops with exit 70 naming the cause; a time limit is a hang.", "",
           "| case | scene | settings | backend | exit | steps | wall (s) | energy gain / start | lowest centre (mm) | verdict | date | commit |",
           "|---|---|---|---|---|---|---|---|---|---|---|---|"]
    for r in rows:
        gain = (f"{r['energy_gain'] / r['energy_start_J']:.2%}" if r.get("energy_start_J") else "-")
        low = f"{r['lowest_m'] * 1000:.2f}" if r.get("lowest_m") is not None else "-"
        steps = f"{r['steps']:,}" if r.get("steps") is not None else "-"
        out.append(f"| {r['case']} | {r['scene']} | `{r['set'] or 'base'}` | {r['backend']} | {r['exit']} | {steps} | "
                   f"{r['wall_s']:g} | {gain} | {low} | {r['verdict']} | {r['date']} | {r['commit']} |")
    return out + [""]


def main():
    runs = load()
    out = ["# Accuracy: error against run time", "",
           "Written by `scripts/accuracy_report.py` from the runs that `scripts/accuracy_study.sh` keeps in",
           "`docs/accuracy/` (each run dated, with its commit and device); do not edit by hand. Each case",
           "runs on a ladder of spacings, each half the last (the CPU leaves out the finest), and, where",
           "the CFL condition sets the step, at CFL 0.4 (the default) and 0.2. The order in each legend",
           "is p of error ~ dx^p, fitted over the series.", ""]
    for case, (title, reference) in CASES.items():
        mine = [r for r in runs if r["case"] == case]
        if not mine:
            out += [f"## {title}", "", f"Against {reference}: not run yet.", ""]
            continue
        series = series_of(mine)
        image = plot(case, title, series)
        out += [f"## {title}", "", f"Against {reference}. Error: {mine[0]['error_name']}"
                f"{'' if mine[0]['unit'] == '1' else ' (' + mine[0]['unit'] + ')'}.", "",
                *([NOTES[case], ""] if case in NOTES else []),
                f"![{title}]({image})", ""]
        for (backend, device, cfl), points in sorted(series.items(), key=lambda kv: (kv[0][0], kv[0][1], -kv[0][2])):
            bought = what_halving_buys(points)
            if bought:
                err, cost, finest = bought
                gain = (f"divides the error by {err:.2f}" if err >= 1.0 else
                        f"does not lower the error (it grows {1.0 / err:.2f} times)")
                out.append(f"- {backend} ({device}), CFL {cfl:g}: halving the spacing to "
                           f"{finest['dx'] * 1000:g} mm {gain} for {cost:.1f} times "
                           f"the wall time ({finest['error']:.3g} in {finest['wall_s']:.3g} s).")
        out += ["", "| backend | device | dx (mm) | CFL | particles | steps | wall (s) | error | date | commit |",
                "|---|---|---|---|---|---|---|---|---|---|"]
        for (backend, device, cfl), points in sorted(series.items()):
            for r in points:
                out.append(f"| {backend} | {device} | {r['dx'] * 1000:g} | {cfl:g} | {r['particles']:,} | "
                           f"{r['steps']:,} | {r['wall_s']:.3g} | {r['error']:.3g} | {r['date']} | {r['commit']} |")
        out.append("")
    out += sweep_section()
    with open(os.path.join(ROOT, "ACCURACY.md"), "w") as f:
        f.write("\n".join(out))
    print("wrote ACCURACY.md and", len({r["case"] for r in runs}), "plots")


main()
