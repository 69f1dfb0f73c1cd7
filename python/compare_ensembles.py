#!/usr/bin/python3
"""Two ensembles of one condition side by side: is what they give the same distribution?

For two `flowarrest ensemble` directories (say N = 1000 against N = 3000, or the paper's cell
drags against the engine's defaults) this writes what differs between them and how surely:
- the arrested fraction of the finished runs, with Fisher's exact test;
- the arrest times over every finished run, a run that did not arrest censored at its end
  (t_end): Kaplan-Meier medians and the log-rank test, for t_stop (both criteria give it) and
  for the paper's t_c where both ensembles have it;
- the state at arrest (phi, z, mu, a_c, a_n, a_t) over the arrested runs: medians and the
  two-sided Mann-Whitney U test;
and draws both Kaplan-Meier curves of t_stop on one figure.

Usage: /usr/bin/python3 python/compare_ensembles.py A B --out OUT [--labels LA LB]
  writes OUT.md and OUT.png (OUT without extension; its directory must exist).
"""

import argparse
import math
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
from scipy import stats  # noqa: E402
from statsmodels.duration.survfunc import SurvfuncRight, survdiff  # noqa: E402

from ensemble_stats import read_ensemble  # noqa: E402
from study_output import write_atomically  # noqa: E402

STATE = ["phi", "z", "mu", "a_c", "a_n", "a_t"]


def arrest_time_comparison(first, second):
    """Kaplan-Meier median of each sample of (time, arrested) pairs, and the log-rank p-value.

    A run that did not arrest is censored at its time (its end). A median not reached is inf.
    """
    medians = []
    for sample in (first, second):
        time = np.array([t for t, _ in sample], dtype=float)
        event = np.array([1 if a else 0 for _, a in sample])
        median = SurvfuncRight(time, event).quantile(0.5) if event.any() else math.nan
        medians.append(math.inf if math.isnan(median) else float(median))
    time = np.array([t for t, _ in first + second], dtype=float)
    event = np.array([1 if a else 0 for _, a in first + second])
    group = np.array([0] * len(first) + [1] * len(second))
    if not event.any():
        return medians[0], medians[1], math.nan
    _, p = survdiff(time, event, group)
    return medians[0], medians[1], float(p)


def times(table, column):
    """(time, arrested) of every finished run: the column's value if it arrested, else t_end."""
    out = []
    for _, r in table.iterrows():
        arrested = r["outcome"] == "arrested" and not math.isnan(r[column])
        out.append((r[column] if arrested else r["t_end"], arrested))
    return out


def show(x, digits=4):
    if x is None or (isinstance(x, float) and math.isnan(x)):
        return "-"
    return "not reached" if x == math.inf else f"{x:.{digits}g}"


def compare(a, b, labels):
    fa, fb = (t[t["status"] == "finished"] for t in (a, b))
    arrested = [t[t["outcome"] == "arrested"] for t in (fa, fb)]
    counts = [[len(arrested[0]), len(fa) - len(arrested[0])], [len(arrested[1]), len(fb) - len(arrested[1])]]
    _, p_fisher = stats.fisher_exact(counts)
    lines = [
        f"# {labels[0]} against {labels[1]}", "",
        "Written by python/compare_ensembles.py.", "",
        f"Arrested: {counts[0][0]} of {len(fa)} against {counts[1][0]} of {len(fb)} finished runs "
        f"(Fisher's exact test p = {show(p_fisher, 2)}).", "",
        "Arrest times over every finished run, a run that did not arrest censored at its end:", "",
        f"| time | {labels[0]}: Kaplan-Meier median | {labels[1]} | log-rank p |", "| --- | --- | --- | --- |",
    ]
    for column in ("t_stop", "t_c"):
        if column == "t_c" and not all(t["t_c"].notna().any() for t in arrested):
            continue
        ma, mb, p = arrest_time_comparison(times(fa, column), times(fb, column))
        lines.append(f"| {column} | {show(ma)} | {show(mb)} | {show(p, 2)} |")
    lines += ["", "The state at arrest over the arrested runs (medians, and the two-sided Mann-Whitney U "
              "test's p-value):", "", f"| quantity | {labels[0]} | {labels[1]} | p |", "| --- | --- | --- | --- |"]
    for q in STATE:
        x, y = (t[q].dropna().to_numpy() for t in arrested)
        p = stats.mannwhitneyu(x, y).pvalue if len(x) and len(y) else math.nan
        lines.append(f"| {q} | {show(np.median(x) if len(x) else math.nan)} ({len(x)}) | "
                     f"{show(np.median(y) if len(y) else math.nan)} ({len(y)}) | {show(p, 2)} |")
    return "\n".join(lines) + "\n", (fa, fb)


def figure(finished, labels, path):
    fig, ax = plt.subplots(figsize=(6, 4))
    for table, label in zip(finished, labels):
        sample = times(table, "t_stop")
        time = np.array([t for t, _ in sample], dtype=float)
        event = np.array([1 if a else 0 for _, a in sample])
        if not event.any():
            ax.plot([0, time.max()], [1, 1], label=f"{label}: none arrested ({len(time)} runs)")
            continue
        s = SurvfuncRight(time, event)
        ax.step(np.r_[0, s.surv_times], np.r_[1, s.surv_prob], where="post",
                label=f"{label}: {event.sum()} of {len(time)} arrested")
    ax.set_xlabel("t_stop / tau0")
    ax.set_ylabel("fraction not yet arrested")
    ax.set_ylim(0, 1.05)
    ax.legend(fontsize=8)
    fig.tight_layout()
    tmp = f"{path}.tmp.{os.getpid()}.png"
    fig.savefig(tmp, dpi=110)
    os.replace(tmp, path)


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("a")
    parser.add_argument("b")
    parser.add_argument("--out", required=True, help="OUT: writes OUT.md and OUT.png")
    parser.add_argument("--labels", nargs=2, help="the two ensembles' names (default: their directories)")
    args = parser.parse_args()
    labels = args.labels or [os.path.basename(os.path.normpath(d)) for d in (args.a, args.b)]
    tables = [read_ensemble(os.path.join(d, "ensemble.csv")) for d in (args.a, args.b)]
    for d, t in zip((args.a, args.b), tables):
        if not (t["status"] == "finished").any():
            sys.exit(f"compare_ensembles.py: {d} has no finished run")
    text, finished = compare(*tables, labels)
    write_atomically(f"{args.out}.md", text)
    figure(finished, labels, f"{args.out}.png")
    print(text)


if __name__ == "__main__":
    main()
