#!/usr/bin/python3
"""The paper's ensemble numbers next to flowarrest's (docs/reproduction.md).

Reads the stats.json of the Fig. 6 ensembles (examples/reproduction/run.sh writes them in
studies/reproduction/<ensemble>/) and prints a markdown table: one row per number of the
paper (Srivastava, Lechman, Grest, Silbert, Granular Matter; N = 1e4, standard deviations over
500+ states) with flowarrest's mean, standard deviation and standard error over the arrested runs,
and whether the means agree within twice their combined standard error (the paper's standard error
taken as its standard deviation over sqrt(500)). The standard deviation is also shown scaled to
N = 1e4 (times sqrt(N / 1e4)), as fluctuations of a bulk mean fall as 1/sqrt(N).

Then a second table: the machine time of each ensemble under DIR (every directory with an
ensemble.csv): its finished runs, their wall time in all (each run's `wall_seconds`, summed over
the invocations that made it: a run continued to a raised t_max counts both), the median per run
and the median cost per particle-step (wall clock, on whatever machine and load ran it).

Usage: /usr/bin/python3 python/reproduction_report.py [DIR]  (default studies/reproduction)
"""

import csv
import json
import math
import os
import statistics
import sys

# (quantity, stats key, {mu_s: (value, standard deviation)}); None: no error given.
PAPER = [
    ("phi at arrest", "phi", {0.001: (0.64, None), 1.0: (0.59, None)}),
    ("z at arrest", "z", {0.001: (5.98, 0.01), 1.0: (3.63, 0.04)}),
    ("a_c at arrest", "a_c", {0.001: (0.154, 0.005), 1.0: (0.456, 0.009)}),
    ("a_n at arrest", "a_n", {0.001: (0.150, 0.005), 1.0: (0.426, 0.007)}),
    ("a_t at arrest", "a_t", {0.001: (6.9e-5, 4e-6), 1.0: (0.060, 0.003)}),
]
PAPER_SLOPE = {0.001: -0.92, 1.0: -0.61}
PAPER_STATES = 500
PAPER_N = 1e4


def fmt(x, digits=4):
    if x is None or (isinstance(x, float) and math.isnan(x)):
        return "-"
    return f"{x:.{digits}g}"


def groups(directory):
    for name in sorted(os.listdir(directory)):
        path = os.path.join(directory, name, "stats.json")
        if not os.path.exists(path):
            continue
        with open(path) as f:
            stats = json.load(f)
        for label, g in stats["groups"].items():
            yield name, label, g


def main():
    directory = sys.argv[1] if len(sys.argv) > 1 else "studies/reproduction"
    rows = [
        "| ensemble | quantity | paper (N = 1e4) | flowarrest mean | sd | se | runs | sd scaled to "
        "N = 1e4 | agree (2 combined se) |",
        "| --- | --- | --- | --- | --- | --- | --- | --- | --- |",
    ]
    for name, label, g in groups(directory):
        p = g["parameters"]
        mu, n = float(p["mu_s"]), float(p["n"])
        counts = g["counts"]
        for quantity, key, paper in PAPER:
            value, sd = paper.get(mu, (None, None))
            s = g["at_arrest"].get(key, {})
            mean, our_sd, se, runs = s.get("mean"), s.get("std"), s.get("se"), s.get("n", 0)
            agree = "-"
            if mean is not None and se is not None and sd is not None:
                combined = math.hypot(se, sd / math.sqrt(PAPER_STATES))
                agree = "yes" if abs(mean - value) <= 2 * combined else "no"
            elif mean is not None and value is not None:
                agree = f"{abs(mean - value) / value:.1%} off"
            scaled = our_sd * math.sqrt(n / PAPER_N) if our_sd is not None else None
            paper_text = fmt(value) + (f" +- {fmt(sd)}" if sd is not None else "")
            rows.append(f"| {name} | {quantity} | {paper_text} | {fmt(mean)} | {fmt(our_sd)} | "
                        f"{fmt(se)} | {runs} of {counts['finished']} | {fmt(scaled)} | {agree} |")
        fit = g.get("fit_a_n_vs_a_c")
        slope = fit["slope"] if fit else None
        slope_se = fit["slope_stderr"] if fit else None
        agree = "-"
        if slope is not None and slope_se is not None:
            agree = "yes" if abs(slope - PAPER_SLOPE[mu]) <= 2 * slope_se else "no"
        rows.append(f"| {name} | slope of a_n vs a_c | {PAPER_SLOPE.get(mu)} | {fmt(slope)} | - | "
                    f"{fmt(slope_se)} | {fit['n'] if fit else 0} | - | {agree} |")
        corr = g.get("correlations", {}).get("t_c_vs_a_c", {})
        sp = corr.get("spearman") or {}
        rows.append(f"| {name} | Spearman r of t_c with a_c | none | {fmt(sp.get('r'))} | - | "
                    f"p = {fmt(sp.get('p'), 2)} | {corr.get('n', 0)} | - | "
                    f"{'yes' if sp.get('p') is not None and sp['p'] > 0.05 else '-'} |")
    print("\n".join(rows))
    print()
    print("\n".join(machine_time(directory)))


def machine_time(directory):
    rows = ["| ensemble | finished runs | wall time in all (core-hours) | median per run (s) | "
            "median ns per particle-step |", "| --- | --- | --- | --- | --- |"]
    for name in sorted(os.listdir(directory)):
        path = os.path.join(directory, name, "ensemble.csv")
        if not os.path.exists(path):
            continue
        with open(path) as f:
            finished = [r for r in csv.DictReader(f) if r["status"] == "finished"]
        walls = [float(r["wall_seconds"]) for r in finished if r.get("wall_seconds")]
        costs = [float(r["ns_per_particle_step"]) for r in finished if r.get("ns_per_particle_step")]
        if not walls:
            continue
        rows.append(f"| {name} | {len(finished)} | {sum(walls) / 3600:.1f} | {statistics.median(walls):.0f} | "
                    f"{statistics.median(costs):.0f} |" if costs else f"| {name} | {len(finished)} | "
                    f"{sum(walls) / 3600:.1f} | {statistics.median(walls):.0f} | - |")
    return rows


if __name__ == "__main__":
    main()
