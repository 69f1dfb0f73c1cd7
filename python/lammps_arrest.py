#!/usr/bin/python3
"""LAMMPS' arrest runs beside flowarrest's (examples/reproduction/lammps/run.sh, docs/reproduction.md).

`run DIR ...`: reads DIR/series.txt (one line per output interval, written by in.arrest: step,
the cell lx ly lz xy xz yz, the virial pressure tensor, compute fabric's contact and normal-force
tensors, the contact count, the interval's mean gamma_dot) and DIR/start.data, and writes
DIR/summary.json: the outcome, the paper's t_c (end of the first interval with mean gamma_dot
below the threshold that stays below for the hold, as flowarrest's arrest.criterion =
"gamma_dot"), t_stop (back-dated from t_c to the start of the final strain plateau, as
flowarrest's: the earliest time from which the strain, the integral of the intervals' mean
velocity gradients, stays within 2e-5 of its value at t_c), and phi, z, mu, a_c, a_n at t_c (or
at the end of a run that did not arrest).
LAMMPS counts steps from the start state, which flowarrest wrote after its first step: LAMMPS'
time is (step + 1) dt on flowarrest's clock.

`resummarise OUT`: the same for every run under OUT that has a summary.json, with the parameters
it records (after a change of this script).

`table OUT --flowarrest DIR`: collects OUT/mu_s=*/seed=*/summary.json into OUT/lammps.csv and
writes OUT/table.md: each seed's outcome, t_c and values at arrest from LAMMPS next to
flowarrest's run of the same seed and set-up (DIR/fig6_paper_mu<mu_s>/ensemble.csv), the
means over the seeds that both have, and each quantity's distribution over all of LAMMPS' arrested
runs against all of flowarrest's arrested runs of the ensemble (medians and the two-sided
Mann-Whitney U test's p-value: the same seed is not the same trajectory in two engines, whose
round-off differs, so the ensembles are compared as samples). The arrested runs alone leave out
the runs that had not arrested by t_max, the longest ones; so the arrest times are compared once
more over every finished run, each run that did not arrest counted as censored at its end:
Kaplan-Meier medians and the log-rank test (statsmodels' survdiff).
"""

import argparse
import csv
import glob
import json
import math
import os
import sys

import numpy as np
from scipy import stats

from compare_ensembles import arrest_time_comparison
from study_output import number, show, write_atomically


def solid_volume(data_path):
    """Sum of pi/6 d^3 over the Atoms section (atom_style sphere: id type diameter density x y z)."""
    total, in_atoms = 0.0, False
    with open(data_path) as f:
        for line in f:
            words = line.split()
            if not words:
                continue
            if words[0] == "Atoms":
                in_atoms = True
                continue
            if in_atoms:
                if not words[0].lstrip("-").isdigit():
                    break
                total += math.pi / 6.0 * float(words[2]) ** 3
    if total == 0.0:
        sys.exit(f"lammps_arrest.py: no atoms in {data_path}")
    return total


def symmetric(v):
    """LAMMPS order xx yy zz xy xz yz -> 3x3."""
    return np.array([[v[0], v[3], v[4]], [v[3], v[1], v[5]], [v[4], v[5], v[2]]])


def invariant(a, s):
    """flowarrest's scalar of an anisotropy tensor: sign(A:s) sqrt(A:A / 2)."""
    return math.copysign(math.sqrt(np.tensordot(a, a) / 2.0), np.tensordot(a, s))


def velocity_gradient(before, after, interval):
    """The interval's mean L = dH/dt H^-1 from the cell (lx ly lz xy xz yz) at its two ends."""
    def cell(v):
        lx, ly, lz, xy, xz, yz = v
        return np.array([[lx, xy, xz], [0.0, ly, yz], [0.0, 0.0, lz]])
    h0, h1 = cell(before), cell(after)
    return (h1 - h0) @ np.linalg.inv(h1) / interval


def shear_of(m):
    """gamma of sym(m): sqrt(dev:dev / 2), flowarrest's shear_rate() of a matrix."""
    d = 0.5 * (m + m.T)
    dev = d - np.trace(d) / 3.0 * np.eye(3)
    return math.sqrt(np.tensordot(dev, dev) / 2.0)


def plateau_start(times, integrals, tolerance):
    """flowarrest's plateau_start(): the earliest time from which the strain stays within
    `tolerance` of its last value, in shear and in volume."""
    last = integrals[-1]
    k = len(times) - 1
    while k > 0:
        d = integrals[k - 1] - last
        if max(shear_of(d), abs(np.trace(d))) > tolerance:
            break
        k -= 1
    return times[k]


def read_series(path):
    rows = []
    with open(path) as f:
        for number, line in enumerate(f, 1):
            if line.startswith("#"):
                continue
            values = [float(w) for w in line.split()]
            if len(values) != 27:
                sys.exit(f"lammps_arrest.py: {path}:{number}: {len(values)} values, expected 27")
            rows.append(values)
    if len(rows) < 2:
        sys.exit(f"lammps_arrest.py: {path} has no interval")
    return rows


def first_confirmed_crossing(rates, threshold, hold_blocks):
    """Index of the interval that gives t_c, or None: below the threshold with the next hold_blocks too."""
    run = 0
    for k, rate in enumerate(rates):
        run = run + 1 if rate < threshold else 0
        if run > hold_blocks:
            return k - hold_blocks
    return None


def analyse_run(args):
    # The first line is the set-up's (step 0): it closes no interval, but starts the strain.
    with_setup = read_series(os.path.join(args.dir, "series.txt"))
    rows = with_setup[1:]
    volume_solid = solid_volume(os.path.join(args.dir, "start.data"))
    with open(os.path.join(args.dir, "start.data")) as f:
        n = next(int(line.split()[0]) for line in f if line.strip().endswith("atoms"))
    hold_blocks = round(args.hold / args.interval)
    k = first_confirmed_crossing([r[26] for r in rows], args.threshold, hold_blocks)
    at = rows[k] if k is not None else rows[-1]
    time = lambda row: (row[0] + 1) * args.dt
    t_stop = None
    if k is not None:
        # The strain up to t_c, as flowarrest integrates it, and its arrest.plateau_tolerance
        # (2e-5, the default).
        times, integral = [time(with_setup[0])], [np.zeros((3, 3))]
        for before, after in zip(with_setup[: k + 1], with_setup[1 : k + 2]):
            interval = (after[0] - before[0]) * args.dt
            integral.append(integral[-1] + velocity_gradient(before[1:7], after[1:7], interval) * interval)
            times.append(time(after))
        t_stop = plateau_start(times, integral, 2e-5)
    lx, ly, lz = at[1], at[2], at[3]
    pressure = symmetric(at[7:13])
    p = np.trace(pressure) / 3.0
    s = pressure - p * np.eye(3)
    tau = math.sqrt(np.tensordot(s, s) / 2.0)
    summary = {
        "engine": "lammps",
        "seed": args.seed,
        "n": n,
        "mu_s": args.mu_s,
        "tau_ratio": args.tau_ratio,
        "outcome": "arrested" if k is not None else "not arrested by t_max",
        "t_c": time(at) if k is not None else None,
        "t_stop": t_stop,
        "t_end": time(rows[-1]),
        "t_max": args.t_max,
        "values_at": "arrest" if k is not None else "end",
        "phi": volume_solid / (lx * ly * lz),
        "z": at[25] / n,
        "mu": tau / p,
        "a_c": invariant(symmetric(at[13:19]), s),
        "a_n": invariant(symmetric(at[19:25]), s),
        "interval": args.interval,
        "hold": args.hold,
        "threshold": args.threshold,
        "dt": args.dt,
        "wall_seconds": args.wall_seconds,
        "ns_per_particle_step": 1e9 * args.wall_seconds / (n * rows[-1][0]) if rows[-1][0] else None,
    }
    write_atomically(os.path.join(args.dir, "summary.json"), json.dumps(summary, indent=2) + "\n")
    print(f"  {summary['outcome']}, t_c {summary['t_c']}, phi {summary['phi']:.4f}, "
          f"z {summary['z']:.3f}, a_c {summary['a_c']:.3f}, a_n {summary['a_n']:.3f}")


def resummarise(out):
    for path in sorted(glob.glob(os.path.join(out, "mu_s=*", "seed=*", "summary.json"))):
        with open(path) as f:
            s = json.load(f)
        args = argparse.Namespace(dir=os.path.dirname(path), mu_s=s["mu_s"], tau_ratio=s["tau_ratio"],
                                  seed=s["seed"], interval=s.get("interval", 5.0),
                                  hold=s.get("hold", 200.0), threshold=s.get("threshold", 1e-9),
                                  dt=s.get("dt", 0.02), t_max=s["t_max"],
                                  wall_seconds=s["wall_seconds"])
        print(path)
        analyse_run(args)


def flowarrest_rows(directory, mu_s):
    path = os.path.join(directory, f"fig6_paper_mu{mu_s:g}", "ensemble.csv")
    if not os.path.exists(path):
        return {}
    with open(path) as f:
        return {int(r["seed"]): r for r in csv.DictReader(f) if r["status"] == "finished"}


def mean_std(values):
    values = [v for v in values if v is not None]
    if not values:
        return "-"
    if len(values) == 1:
        return show(values[0])
    return f"{np.mean(values):.4g} ± {np.std(values, ddof=1):.2g}"


def table(args):
    summaries = []
    for path in sorted(glob.glob(os.path.join(args.out, "mu_s=*", "seed=*", "summary.json"))):
        with open(path) as f:
            summaries.append(json.load(f))
    if not summaries:
        sys.exit(f"lammps_arrest.py: no summary.json under {args.out}")
    fields = ["engine", "seed", "n", "mu_s", "tau_ratio", "outcome", "t_c", "t_stop", "t_end", "t_max",
              "values_at", "phi", "z", "mu", "a_c", "a_n", "wall_seconds", "ns_per_particle_step"]
    lines = [",".join(fields)]
    for s in summaries:
        lines.append(",".join("" if s[k] is None else str(s[k]) for k in fields))
    write_atomically(os.path.join(args.out, "lammps.csv"), "\n".join(lines) + "\n")

    md = ["| mu_s | tau_a/p_a | seed | engine | outcome | t_c | t_stop | phi | z | a_c | a_n |",
          "| --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- |"]
    means = []
    for mu_s in sorted({s["mu_s"] for s in summaries}, reverse=True):
        ours = flowarrest_rows(args.flowarrest, mu_s)
        group = [s for s in summaries if s["mu_s"] == mu_s]
        both = {"lammps": [], "flowarrest": []}
        for s in sorted(group, key=lambda s: s["seed"]):
            md.append(f"| {mu_s:g} | {s['tau_ratio']:g} | {s['seed']} | LAMMPS | {s['outcome']} | "
                      f"{show(s['t_c'], 5)} | {show(s.get('t_stop'), 5)} | {show(s['phi'])} | "
                      f"{show(s['z'])} | "
                      f"{show(s['a_c'], 3)} | {show(s['a_n'], 3)} |")
            r = ours.get(s["seed"])
            if r is None:
                md.append(f"| {mu_s:g} | {s['tau_ratio']:g} | {s['seed']} | flowarrest | "
                          "not run | - | - | - | - | - | - |")
                continue
            md.append(f"| {mu_s:g} | {s['tau_ratio']:g} | {s['seed']} | flowarrest | {r['outcome']} | "
                      f"{show(number(r['t_c']), 5)} | {show(number(r['t_stop']), 5)} | "
                      f"{show(number(r['phi']))} | "
                      f"{show(number(r['z']))} | {show(number(r['a_c']), 3)} | "
                      f"{show(number(r['a_n']), 3)} |")
            if s["outcome"] == "arrested" and r["outcome"] == "arrested":
                both["lammps"].append([s["t_c"], s.get("t_stop"), s["phi"], s["z"], s["a_c"], s["a_n"]])
                both["flowarrest"].append(
                    [number(r[k]) for k in ("t_c", "t_stop", "phi", "z", "a_c", "a_n")])
        for engine, rows in both.items():
            if rows:
                columns = list(zip(*rows))
                means.append(f"| {mu_s:g} | {engine} | {len(rows)} | "
                             + " | ".join(mean_std(list(c)) for c in columns) + " |")
    md += ["", "Means ± standard deviations over the seeds that arrested with both engines:", "",
           "| mu_s | engine | runs | t_c | t_stop | phi | z | a_c | a_n |",
           "| --- | --- | --- | --- | --- | --- | --- | --- | --- |"] + means
    md += ["", "All arrested runs of each engine as samples, up to the shorter of the two engines' "
           "t_max (a run can arrest later only in the engine that ran longer, so its runs that did "
           "would bias the comparison): median (runs), and the two-sided "
           "Mann-Whitney U and Kolmogorov-Smirnov tests' p-values for the same distribution "
           "(t_c - t_stop: the drag's delay of the paper's criterion):", "",
           "| mu_s | quantity | LAMMPS | flowarrest | Mann-Whitney p | Kolmogorov-Smirnov p |",
           "| --- | --- | --- | --- | --- | --- |"]
    later = []
    def delay(t_c, t_stop):
        return None if t_c is None or t_stop is None else t_c - t_stop

    crossed = []
    for mu_s in sorted({s["mu_s"] for s in summaries}, reverse=True):
        rows = flowarrest_rows(args.flowarrest, mu_s).values()
        group = [s for s in summaries if s["mu_s"] == mu_s]
        if not rows or not group:
            continue
        horizon = min(min(s["t_max"] for s in group), min(number(r["t_max"]) for r in rows))
        ours = [r for r in rows if r["outcome"] == "arrested" and number(r["t_c"]) <= horizon]
        theirs = [s for s in group if s["outcome"] == "arrested" and s["t_c"] <= horizon]
        left_out = (sum(r["outcome"] == "arrested" for r in rows) - len(ours),
                    sum(s["outcome"] == "arrested" for s in group) - len(theirs))
        if any(left_out):
            later.append(f"mu_s = {mu_s:g}: {left_out[1]} LAMMPS and {left_out[0]} flowarrest runs "
                         f"arrested after t = {horizon:g}")
        for key in ("t_c", "t_stop", "t_c - t_stop", "phi", "z", "a_c", "a_n"):
            if key == "t_c - t_stop":
                a = [delay(s["t_c"], s.get("t_stop")) for s in theirs]
                b = [delay(number(r["t_c"]), number(r["t_stop"])) for r in ours]
                a, b = [x for x in a if x is not None], [x for x in b if x is not None]
            else:
                a = [s[key] for s in theirs if s.get(key) is not None]
                b = [number(r[key]) for r in ours if number(r[key]) is not None]
            if not a or not b:
                continue
            p = stats.mannwhitneyu(a, b, alternative="two-sided").pvalue
            p_ks = stats.ks_2samp(a, b).pvalue
            md.append(f"| {mu_s:g} | {key} | {np.median(a):.4g} ({len(a)}) | "
                      f"{np.median(b):.4g} ({len(b)}) | {p:.2g} | {p_ks:.2g} |")
        by_seed = {r_seed: number(r["t_c"]) for r_seed, r in flowarrest_rows(args.flowarrest, mu_s).items()
                   if r["outcome"] == "arrested"}
        pairs = [(s["t_c"], by_seed[s["seed"]]) for s in theirs if s["seed"] in by_seed]
        if len(pairs) >= 3:
            r, p = stats.spearmanr(*zip(*pairs))
            crossed.append(f"mu_s = {mu_s:g}: Spearman r = {r:.2f} (p = {p:.2g}) over the {len(pairs)} seeds "
                           "that arrested with both")
    if later:
        md += ["", "Left out of the samples above: " + "; ".join(later) + "."]
    if crossed:
        md += ["", "A seed's t_c with LAMMPS against its t_c with flowarrest (the same starting state): "
               + "; ".join(crossed) + "."]
    md += ["", "Arrest times over every finished run, a run that did not arrest censored at its end: "
           "Kaplan-Meier median t_c (arrested / runs; statsmodels' quantile, the first time the "
           "survival falls below 1/2, which without censoring can differ from the median above) "
           "and the log-rank test's p-value for the same distribution:", "", "| mu_s | LAMMPS | flowarrest | p |", "| --- | --- | --- | --- |"]
    for mu_s in sorted({s["mu_s"] for s in summaries}, reverse=True):
        theirs = [(s["t_c"], True) if s["outcome"] == "arrested" else (s["t_end"], False)
                  for s in summaries if s["mu_s"] == mu_s]
        ours = [(number(r["t_c"]), True) if r["outcome"] == "arrested" else (number(r["t_end"]), False)
                for r in flowarrest_rows(args.flowarrest, mu_s).values()]
        if not theirs or not ours:
            continue
        m_theirs, m_ours, p = arrest_time_comparison(theirs, ours)
        md.append(f"| {mu_s:g} | {m_theirs:.4g} ({sum(a for _, a in theirs)} / {len(theirs)}) | "
                  f"{m_ours:.4g} ({sum(a for _, a in ours)} / {len(ours)}) | {p:.2g} |")
    walls = [s["wall_seconds"] for s in summaries]
    speeds = [s["ns_per_particle_step"] for s in summaries if s.get("ns_per_particle_step")]
    md += ["", f"LAMMPS' machine time: {sum(walls):.0f} s over {len(walls)} runs (median "
           f"{np.median(speeds):.0f} ns per particle-step as measured by wall clock, the machine "
           "shared with other runs)."]
    write_atomically(os.path.join(args.out, "table.md"), "\n".join(md) + "\n")
    print("\n".join(md))


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    sub = parser.add_subparsers(dest="command", required=True)
    run = sub.add_parser("run", help="summarise one LAMMPS run directory")
    run.add_argument("dir")
    for name, kind in [("--mu-s", float), ("--tau-ratio", float), ("--seed", int),
                       ("--interval", float), ("--hold", float), ("--threshold", float),
                       ("--dt", float), ("--t-max", float), ("--wall-seconds", float)]:
        run.add_argument(name, type=kind, required=True)
    again = sub.add_parser("resummarise", help="summarise every run under OUT again")
    again.add_argument("out")
    tab = sub.add_parser("table", help="LAMMPS' runs beside flowarrest's")
    tab.add_argument("out")
    tab.add_argument("--flowarrest", required=True, help="flowarrest's studies/reproduction")
    args = parser.parse_args()
    if args.command == "run":
        analyse_run(args)
    elif args.command == "resummarise":
        resummarise(args.out)
    else:
        table(args)


if __name__ == "__main__":
    main()
