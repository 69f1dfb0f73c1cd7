#!/usr/bin/python3
"""Two ensembles of one condition side by side: is what they give the same distribution?

For two `flowarrest ensemble` directories (say N = 1000 against N = 3000, or the paper's cell
drags against the engine's defaults) this writes what differs between them and how surely:
- the arrested fraction of the finished runs, with Fisher's exact test;
- the arrest times over every finished run, a run that did not arrest censored at its end
  (t_end): Kaplan-Meier medians and the log-rank test, for each arrest time that both ensembles
  observe up to t_end: the paper's t_c (confirmed by its hold, 200 tau0, before t_end) where
  both have it, the net-strain t_arrest where both use that criterion; t_stop, which both give
  but back-dated (a run that did not arrest by t_end may have stopped long before it, and
  censoring it at t_end would bias its ensemble late), only when neither has a censored run;
- the state at arrest (phi, z, mu, a_c, a_n, a_t) over the arrested runs: medians and the
  two-sided Mann-Whitney U test (taken at t_c or at t_arrest as each ensemble's criterion says:
  the table says so when the two differ);
and draws both Kaplan-Meier curves of the first of those arrest times on one figure.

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


def comparable_times(fa, fb):
    """The arrest times both ensembles observe up to their runs' ends, and those left out (why)."""
    columns, left_out = [], []
    arrested = [t[t["outcome"] == "arrested"] for t in (fa, fb)]
    if all(len(a) and a["t_c"].notna().all() for a in arrested):
        columns.append("t_c")
    if all("criterion" in t.columns and (t["criterion"] == "net_strain").all() for t in (fa, fb)):
        columns.append("t_arrest")
    censored = sum(int((t["outcome"] != "arrested").sum()) for t in (fa, fb))
    if censored == 0:
        columns.append("t_stop")
    else:
        left_out.append(f"t_stop, back-dated, is not compared: {censored} runs did not arrest, and "
                        "each may have stopped before its end")
    return columns, left_out


def show(x, digits=4):
    if x is None or (isinstance(x, float) and math.isnan(x)):
        return "-"
    return "not reached" if x == math.inf else f"{x:.{digits}g}"


def compare(a, b, labels):
    fa, fb = (t[t["status"] == "finished"] for t in (a, b))
    arrested = [t[t["outcome"] == "arrested"] for t in (fa, fb)]
    counts = [[len(arrested[0]), len(fa) - len(arrested[0])], [len(arrested[1]), len(fb) - len(arrested[1])]]
    _, p_fisher = stats.fisher_exact(counts)
    columns, left_out = comparable_times(fa, fb)
    lines = [
        f"# {labels[0]} against {labels[1]}", "",
        "Written by python/compare_ensembles.py.", "",
        f"Arrested: {counts[0][0]} of {len(fa)} against {counts[1][0]} of {len(fb)} finished runs "
        f"(Fisher's exact test p = {show(p_fisher, 2)}).", "",
        "Arrest times over every finished run, a run that did not arrest censored at its end:", "",
        f"| time | {labels[0]}: Kaplan-Meier median | {labels[1]} | log-rank p |", "| --- | --- | --- | --- |",
    ]
    for column in columns:
        ma, mb, p = arrest_time_comparison(times(fa, column), times(fb, column))
        lines.append(f"| {column} | {show(ma)} | {show(mb)} | {show(p, 2)} |")
    if not columns:
        lines.append("| - | no arrest time that both ensembles observe | | |")
    lines += [""] + [f"({why}.)" for why in left_out] + ([""] if left_out else [])
    lines += ["The state at arrest over the arrested runs (medians, and the two-sided Mann-Whitney U "
              "test's p-value):", ""]
    criteria = [sorted(set(t["criterion"])) if "criterion" in t.columns else ["?"] for t in (fa, fb)]
    if criteria[0] != criteria[1]:
        lines += [f"(Taken at each criterion's arrest: {', '.join(criteria[0])} in {labels[0]}, "
                  f"{', '.join(criteria[1])} in {labels[1]}; t_c and t_arrest are thousands of tau0 "
                  "apart where the cell's drag is weak, and the packing changes in between.)", ""]
    lines += [f"| quantity | {labels[0]} | {labels[1]} | p |", "| --- | --- | --- | --- |"]
    for q in STATE:
        x, y = (t[q].dropna().to_numpy() for t in arrested)
        p = stats.mannwhitneyu(x, y).pvalue if len(x) and len(y) else math.nan
        lines.append(f"| {q} | {show(np.median(x) if len(x) else math.nan)} ({len(x)}) | "
                     f"{show(np.median(y) if len(y) else math.nan)} ({len(y)}) | {show(p, 2)} |")
    return "\n".join(lines) + "\n", (fa, fb), columns[0] if columns else None


def figure(finished, labels, column, path):
    fig, ax = plt.subplots(figsize=(6, 4))
    for table, label in zip(finished, labels):
        if column is None:
            break
        sample = times(table, column)
        time = np.array([t for t, _ in sample], dtype=float)
        event = np.array([1 if a else 0 for _, a in sample])
        if not event.any():
            ax.plot([0, time.max()], [1, 1], label=f"{label}: none arrested ({len(time)} runs)")
            continue
        s = SurvfuncRight(time, event)
        # The curve goes on flat to the last run's end, censored or not.
        ax.step(np.r_[0, s.surv_times, time.max()], np.r_[1, s.surv_prob, s.surv_prob[-1]], where="post",
                label=f"{label}: {event.sum()} of {len(time)} arrested")
    if column is None:
        ax.text(0.5, 0.5, "no arrest time that both ensembles observe", ha="center", transform=ax.transAxes)
    ax.set_xlabel(f"{column or 'arrest time'} / tau0")
    ax.set_ylabel("fraction not yet arrested")
    ax.set_ylim(0, 1.05)
    if column is not None:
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
    text, finished, column = compare(*tables, labels)
    write_atomically(f"{args.out}.md", text)
    figure(finished, labels, column, f"{args.out}.png")
    print(text)


if __name__ == "__main__":
    main()
