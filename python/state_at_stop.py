#!/usr/bin/python3
"""The state of each arrested packing when it stopped (t_stop) beside its state at the paper's t_c.

The paper's criterion fires t_c - t_stop after the packing stopped: the time its cell drag takes
to bring the mean gamma_dot below 1e-9 (thousands of tau0 at mu_s = 1, docs/arrest.md). What the
packing does in that time moves the values "at arrest" that the paper reports. This script reads
each arrested run's time series and takes phi, z, mu, a_c, a_n, a_t at t_stop and at t_c, for
flowarrest's ensembles and for LAMMPS' runs (python/lammps_arrest.py's series), and writes:

- DIR/state_at_stop.csv: one row per arrested run (t_stop, t_c, each quantity at both times);
- DIR/state_at_stop.md: per quantity, the mean and standard deviation at each time, the mean
  change from t_stop to t_c with its standard error (paired over the runs), and the Spearman
  correlation of that change with the delay t_c - t_stop.

The run directories (time series) are not committed; the two files are.

Usage: /usr/bin/python3 python/state_at_stop.py DIR... [--lammps OUT]
  DIR: an ensemble's directory (flowarrest ensemble --out DIR);
  --lammps OUT: also LAMMPS' runs, OUT/mu_s=*/seed=*/ (series.txt, start.data, summary.json),
                written to OUT/state_at_stop_mu<mu_s>.{csv,md}.
"""

import argparse
import csv
import glob
import io
import json
import math
import os
import sys

import numpy as np
from scipy import stats

import lammps_arrest
from study_output import row_at, write_atomically

QUANTITIES = ["phi", "z", "mu", "a_c", "a_n", "a_t"]


def flowarrest_run(run_dir):
    """(t_stop, t_c, {quantity: (at t_stop, at t_c)}) of an arrested run, or why it has none."""
    with open(os.path.join(run_dir, "summary.json")) as f:
        summary = json.load(f)
    arrest = summary.get("arrest") or {}
    t_stop, t_c = arrest.get("t_stop"), arrest.get("t_c")
    if summary.get("outcome") != "arrested":
        return "runs not arrested"
    if t_stop is None or t_c is None:
        return "arrested runs without the paper's t_c" if t_stop is not None else "arrested runs without t_stop"
    series_path = os.path.join(run_dir, "timeseries.csv")
    if not os.path.exists(series_path):
        sys.exit(f"state_at_stop.py: {series_path} is missing (the run directories are not "
                 "committed: rerun the ensemble to get them)")
    with open(series_path) as f:
        rows = list(csv.DictReader(f))
    times = [float(r["t"]) for r in rows]
    at_stop, at_c = rows[row_at(times, t_stop)], rows[row_at(times, t_c)]
    return t_stop, t_c, {q: (float(at_stop[q]), float(at_c[q])) for q in QUANTITIES}


def lammps_run(run_dir):
    """The same for a LAMMPS run of examples/reproduction/lammps/run.sh."""
    with open(os.path.join(run_dir, "summary.json")) as f:
        summary = json.load(f)
    t_stop, t_c = summary.get("t_stop"), summary.get("t_c")
    if t_stop is None or t_c is None:
        return "runs not arrested"
    rows = lammps_arrest.read_series(os.path.join(run_dir, "series.txt"))
    volume_solid = lammps_arrest.solid_volume(os.path.join(run_dir, "start.data"))
    n, dt = summary["n"], summary["dt"]
    times = [(r[0] + 1) * dt for r in rows]

    def state(row):
        pressure = lammps_arrest.symmetric(row[7:13])
        p = np.trace(pressure) / 3.0
        s = pressure - p * np.eye(3)
        return {
            "phi": volume_solid / (row[1] * row[2] * row[3]),
            "z": row[25] / n,
            "mu": math.sqrt(np.tensordot(s, s) / 2.0) / p,
            "a_c": lammps_arrest.invariant(lammps_arrest.symmetric(row[13:19]), s),
            "a_n": lammps_arrest.invariant(lammps_arrest.symmetric(row[19:25]), s),
            # compute fabric's tangential tensor is not the paper's (docs/reproduction.md)
            "a_t": float("nan"),
        }

    at_stop, at_c = state(rows[row_at(times, t_stop)]), state(rows[row_at(times, t_c)])
    return t_stop, t_c, {q: (at_stop[q], at_c[q]) for q in QUANTITIES}


def table(runs):
    """The CSV text of the runs' rows."""
    out = io.StringIO()
    w = csv.writer(out, lineterminator="\n")
    w.writerow(["run", "t_stop", "t_c"] + [f"{q}_{when}" for q in QUANTITIES for when in ("stop", "c")])
    for name, (t_stop, t_c, values) in runs:
        w.writerow([name, t_stop, t_c] + [f"{v:.10g}" for q in QUANTITIES for v in values[q]])
    return out.getvalue()


def summary(title, runs, skipped):
    """The markdown summary of the runs: each quantity at both times and the paired change."""
    delays = np.array([t_c - t_stop for _, (t_stop, t_c, _) in runs])
    left_out = "".join(f" {count} {why}, left out." for why, count in sorted(skipped.items()) if count)
    lines = [
        f"# {title}: the state at t_stop and at t_c",
        "",
        f"{len(runs)} arrested runs; t_c - t_stop: median {np.median(delays):.0f}, "
        f"range {delays.min():.0f} - {delays.max():.0f} tau0.{left_out} Written by python/state_at_stop.py.",
        "",
        "| quantity | at t_stop: mean | sd | at t_c: mean | sd | change t_stop -> t_c: mean | se "
        "| Spearman r of the change with t_c - t_stop | p |",
        "| --- | --- | --- | --- | --- | --- | --- | --- | --- |",
    ]
    for q in QUANTITIES:
        stop = np.array([values[q][0] for _, (_, _, values) in runs])
        at_c = np.array([values[q][1] for _, (_, _, values) in runs])
        if len(runs) < 3:
            lines.append(f"| {q} | {len(runs)} runs: too few for the table |  |  |  |  |  |  |  |")
            continue
        if np.isnan(stop).all() and np.isnan(at_c).all():
            continue  # not measured by this engine (LAMMPS' a_t)
        if np.isnan(stop).any() or np.isnan(at_c).any():
            lines.append(f"| {q} | not a number in some run |  |  |  |  |  |  |  |")
            continue
        change = at_c - stop
        r, p = stats.spearmanr(change, delays)
        lines.append(
            f"| {q} | {stop.mean():.4g} | {stop.std(ddof=1):.3g} | {at_c.mean():.4g} | "
            f"{at_c.std(ddof=1):.3g} | {change.mean():+.3g} | {change.std(ddof=1) / math.sqrt(len(runs)):.2g} "
            f"| {r:.2f} | {p:.2g} |")
    return "\n".join(lines) + "\n"


def write(directory, stem, title, runs, skipped):
    if not runs:
        sys.exit(f"state_at_stop.py: {directory}: no arrested run with both t_stop and t_c "
                 f"({', '.join(f'{k}: {v}' for k, v in sorted(skipped.items()))})")
    write_atomically(os.path.join(directory, f"{stem}.csv"), table(runs))
    text = summary(title, runs, skipped)
    write_atomically(os.path.join(directory, f"{stem}.md"), text)
    print(text)


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("dirs", nargs="*", help="ensemble directories")
    parser.add_argument("--lammps", help="LAMMPS' runs (OUT/mu_s=*/seed=*/)")
    args = parser.parse_args()
    if not args.dirs and not args.lammps:
        parser.error("give an ensemble directory or --lammps OUT")
    for directory in args.dirs:
        summaries = sorted(glob.glob(os.path.join(directory, "**", "summary.json"), recursive=True))
        if not summaries:
            sys.exit(f"state_at_stop.py: {directory} has no run (no summary.json under it)")
        runs, skipped = [], {}
        for path in summaries:
            run_dir = os.path.dirname(path)
            result = flowarrest_run(run_dir)
            if isinstance(result, str):
                skipped[result] = skipped.get(result, 0) + 1
            else:
                runs.append((os.path.relpath(run_dir, directory), result))
        write(directory, "state_at_stop", os.path.basename(os.path.normpath(directory)), runs, skipped)
    if args.lammps:
        for mu_dir in sorted(glob.glob(os.path.join(args.lammps, "mu_s=*"))):
            mu = os.path.basename(mu_dir).split("=", 1)[1]
            runs, skipped = [], {}
            for path in sorted(glob.glob(os.path.join(mu_dir, "seed=*", "summary.json"))):
                result = lammps_run(os.path.dirname(path))
                if isinstance(result, str):
                    skipped[result] = skipped.get(result, 0) + 1
                else:
                    runs.append((os.path.basename(os.path.dirname(path)), result))
            write(args.lammps, f"state_at_stop_mu{mu}", f"LAMMPS, mu_s = {mu}", runs, skipped)


if __name__ == "__main__":
    main()
