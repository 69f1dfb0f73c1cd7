#!/usr/bin/python3
"""How the fabric at arrest depends on the definitions of the anisotropies, from the contact dumps.

The paper (Srivastava et al., Granular Matter, Eqs. 3-4) defines a_n and a_t through the
second-order expansions of f^n(n) and f^t(n) about f0, "the mean normal contact force", without
saying how the tensors are estimated from the contacts. flowarrest estimates them as physics.md
says (docs/measurements.md): each contact weighted by 1 / (1 + A^c : n n), f0 = tr(H^n) of the
weighted sums. This script recomputes, from each arrested run's last contact dump (written at
its end, t_c plus the hold), the engine's a_c, a_n, a_t (and checks them against the run's last
time-series row) and a few other readings of the paper's words:

- "unweighted": the same sums without the 1 / (1 + A^c : n n) weights;
- "f0 = <f^n>": the tensors divided by the plain mean of the normal forces;
- "no rattlers": the contacts of the run's rattlers left out, found as the engine finds them
  (docs/measurements.md): spheres with fewer than the run's measure.rattler_min_contacts
  contacts with the remaining ones, removed repeatedly. (With k = 4 = d + 1 at mu_s = 1, whose
  packings have z ~ 3.7, the removal cascades through the whole packing: the frictional runs use
  k = 2.)

Writes DIR/fabric_definitions.csv (one row per run) and DIR/fabric_definitions.md (the means).

Usage: /usr/bin/python3 python/fabric_definitions.py DIR...
"""

import csv
import glob
import io
import json
import math
import os
import sys

import numpy as np

from study_output import write_atomically


def deviator(m):
    return m - np.trace(m) / 3.0 * np.eye(3)


def invariant(a, s):
    """sign(A : s) sqrt(A : A / 2), as the engine's (physics.md)."""
    return math.copysign(math.sqrt(np.tensordot(a, a) / 2.0), np.tensordot(a, s))


def read_contacts(path):
    """(id pairs, f^n, force on id1, branch r1 - r2) of a contacts.STEP.dump (docs/run.md)."""
    with open(path) as f:
        lines = f.read().splitlines()
    try:
        header = lines.index("ITEM: ENTRIES id1 id2 fn ft fx fy fz bx by bz x1 y1 z1")
    except ValueError:
        sys.exit(f"fabric_definitions.py: {path} is not a contacts dump (no ENTRIES line)")
    rows = np.array([[float(w) for w in line.split()] for line in lines[header + 1:] if line.strip()])
    if rows.size == 0:
        return None
    return rows[:, 0:2].astype(int), rows[:, 2], rows[:, 4:7], rows[:, 7:10]


def anisotropies(fn, force, branch, weighted=True, f0_mean=False):
    """a_c, a_n, a_t of the contacts: the engine's estimate, or a variant (NaN without contacts)."""
    if len(fn) == 0:
        return math.nan, math.nan, math.nan
    n = branch / np.linalg.norm(branch, axis=1)[:, None]
    ft = force - fn[:, None] * n
    stress = np.einsum("ki,kj->ij", branch, force)
    s = deviator(0.5 * (stress + stress.T))
    count = len(fn)
    a_c = 7.5 * deviator(np.einsum("ki,kj->ij", n, n) / count)
    w = 1.0 / (1.0 + np.einsum("ij,ki,kj->k", a_c, n, n)) if weighted else np.ones(count)
    h_n = np.einsum("k,ki,kj->ij", fn * w, n, n) / count
    h_t = np.einsum("k,ki,kj->ij", w, ft, n) / count
    f0 = fn.mean() if f0_mean else np.trace(h_n)
    a_n = 7.5 * deviator(h_n) / f0
    a_t = 5.0 * 0.5 * (h_t + h_t.T) / f0
    return invariant(a_c, s), invariant(a_n, s), invariant(a_t, s)


VARIANTS = {
    "engine": dict(),
    "unweighted": dict(weighted=False),
    "f0 = <f^n>": dict(f0_mean=True),
    "no rattlers": dict(),
}


def rattlers(ids, least):
    """The ids of the rattlers: repeatedly removed while they have fewer than `least` contacts with
    the spheres that remain."""
    neighbours = {}
    for a, b in ids:
        neighbours.setdefault(a, set()).add(b)
        neighbours.setdefault(b, set()).add(a)
    count = {k: len(v) for k, v in neighbours.items()}
    removed, queue = set(), [k for k, c in count.items() if c < least]
    while queue:
        k = queue.pop()
        if k in removed:
            continue
        removed.add(k)
        for other in neighbours[k]:
            if other not in removed:
                count[other] -= 1
                if count[other] < least:
                    queue.append(other)
    return removed


TOLERANCE = 1e-8  # the engine's definitions recomputed here against its own time series


def run_row(run_dir):
    with open(os.path.join(run_dir, "summary.json")) as f:
        summary = json.load(f)
    if summary.get("outcome") != "arrested":
        return None
    dumps = sorted(glob.glob(os.path.join(run_dir, "snapshots", "contacts.*.dump")))
    if not dumps:
        sys.exit(f"fabric_definitions.py: {run_dir} has no contact dump (run.snapshot_interval = 0?)")
    contacts = read_contacts(dumps[-1])
    if contacts is None:
        return None
    ids, fn, force, branch = contacts
    row = {}
    for name, options in VARIANTS.items():
        keep = np.ones(len(fn), dtype=bool)
        if name == "no rattlers":
            out = rattlers(ids, summary["config"]["measure"]["rattler_min_contacts"])
            keep = np.array([a not in out and b not in out for a, b in ids], dtype=bool)
        values = anisotropies(fn[keep], force[keep], branch[keep], **options)
        for q, v in zip(("a_c", "a_n", "a_t"), values):
            row[f"{q} ({name})"] = v
    series = os.path.join(run_dir, "timeseries.csv")
    if not os.path.exists(series):
        sys.exit(f"fabric_definitions.py: {series} is missing (the run directories are not committed)")
    with open(series) as f:
        rows = list(csv.DictReader(f))
    if not rows:
        sys.exit(f"fabric_definitions.py: {series} has no rows")
    for q in ("a_c", "a_n", "a_t"):
        row[f"{q} (time series)"] = float(rows[-1][q])
        difference = abs(row[f"{q} (engine)"] - row[f"{q} (time series)"])
        if not difference <= TOLERANCE:
            sys.exit(f"fabric_definitions.py: {run_dir}: {q} recomputed from {os.path.basename(dumps[-1])} "
                     f"is {row[f'{q} (engine)']:.10g}, the time series' last row {row[f'{q} (time series)']:.10g}: "
                     "is the dump of the last row's step?")
    return row


def write(directory, runs):
    names = list(runs[0][1])
    out = io.StringIO()
    w = csv.writer(out, lineterminator="\n")
    w.writerow(["run"] + names)
    for name, row in runs:
        w.writerow([name] + [f"{row[k]:.10g}" for k in names])
    write_atomically(os.path.join(directory, "fabric_definitions.csv"), out.getvalue())
    check = max(abs(row[f"{q} (engine)"] - row[f"{q} (time series)"]) for _, row in runs for q in ("a_c", "a_n", "a_t"))
    lines = [f"# {os.path.basename(os.path.normpath(directory))}: the fabric at the end of the arrested runs, by definition",
             "", f"{len(runs)} arrested runs, their last contact dump; written by python/fabric_definitions.py. "
             f"The engine's definitions recomputed here differ from the runs' own time series by at most "
             f"{check:.1g}.", "", "| definition | a_c: mean | sd | a_n: mean | sd | a_t: mean | sd |",
             "| --- | --- | --- | --- | --- | --- | --- |"]
    for variant in VARIANTS:
        cells = []
        for q in ("a_c", "a_n", "a_t"):
            v = np.array([row[f"{q} ({variant})"] for _, row in runs])
            cells += [f"{v.mean():.4g}", f"{v.std(ddof=1):.2g}" if len(v) > 1 else "-"]
        lines.append(f"| {variant} | " + " | ".join(cells) + " |")
    text = "\n".join(lines) + "\n"
    write_atomically(os.path.join(directory, "fabric_definitions.md"), text)
    print(text)


def main():
    if len(sys.argv) < 2 or sys.argv[1] in ("-h", "--help"):
        print(__doc__)
        sys.exit(0 if len(sys.argv) > 1 else 2)
    for directory in sys.argv[1:]:
        runs = []
        for path in sorted(glob.glob(os.path.join(directory, "**", "summary.json"), recursive=True)):
            row = run_row(os.path.dirname(path))
            if row is not None:
                runs.append((os.path.relpath(os.path.dirname(path), directory), row))
        if not runs:
            sys.exit(f"fabric_definitions.py: {directory} has no arrested run with contacts")
        write(directory, runs)


if __name__ == "__main__":
    main()
