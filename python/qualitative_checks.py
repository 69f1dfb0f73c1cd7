#!/usr/bin/python3
"""The paper's qualitative statements (its Figs. 2-6) checked against the runs' time series.

Srivastava, Lechman, Grest, Silbert (Granular Matter) state, for the flows that arrest at fixed
stress: (1) z fluctuates in the transient flow around a mean that is larger for lower tau_a and
lower mu_s, and at arrest jumps to a value that does not depend on the shear stress; (2) early in
the flow a_c dominates and the force network is nearly isotropic, later a_c* and a_n* approach
each other, and at arrest a_c* ~ a_n* ~ 0.5 whatever the arrest time; (3) the sum of the a* is
~1 except in early transients, and the fabric is co-axial with the stress; (4) arrest times at
one stress ratio vary by more than an order of magnitude between starting states, the fabric at
arrest does not; (5) the arrested fabric does not change after t_c.

Each statement is measured here on the Fig. 6 ensembles (the paper's set-up, N = 1000, one
stress ratio per friction) and on the arrest study's sweeps (docs/arrest.md: several stress
ratios and shear drags, every run to t = 2e4 whether it arrested or not, so that the arrested
state is followed for thousands of tau0), with the criterion that decides "holds" written next
to each number. Windows of a run: "early flow" 1000 <= t < 2000 (after the compaction, phi within
2% of its final value), "flow" 2000 <= t < t_stop - 500 (t_end for a run that did not stop),
"late flow" t_stop - 2000 <= t < t_stop - 500; "at arrest" is the output row at t_c in the Fig. 6
ensembles (the paper's criterion) and at t_arrest in the arrest study (which every arrested run
of it has; its t_c is missing where the paper's criterion never fired). A verdict is "holds",
"does not hold", or "undetermined" where the runs cannot decide (too few, or no arrest). The
absence of a correlation holds when p >= 0.05 and the 95% interval of Spearman's r (Fisher's z,
standard error 1.06 / sqrt(n - 3)) lies within +-0.5; p < 0.05 does not hold; anything else is
undetermined.

Writes OUT/qualitative.md (the table), OUT/qualitative.json (its numbers) and OUT/qualitative.png
(ensemble medians of z and of the a* against t, the quartiles of t_c marked). The run
directories are read (their time series are not committed); the three files are.

Usage: /usr/bin/python3 python/qualitative_checks.py --fig6 DIR [DIR] [--study DIR [DIR]] --out OUT
"""

import argparse
import glob
import json
import math
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import pandas as pd  # noqa: E402
from scipy import stats  # noqa: E402

from study_output import row_at, write_atomically  # noqa: E402

COLUMNS = ["t", "phi", "z", "a_c", "a_n", "a_t", "a_c_star", "a_n_star", "a_t_star", "a_star_sum",
           "coax_c", "coax_n", "coax_t"]
EARLY = (1000.0, 2000.0)


def load_runs(directory):
    """The finished runs under an ensemble directory (parameters, arrest times, time series), and
    how many runs were left out for not being finished."""
    runs, unfinished = [], 0
    for path in sorted(glob.glob(os.path.join(directory, "**", "summary.json"), recursive=True)):
        with open(path) as f:
            summary = json.load(f)
        if summary.get("status") != "finished":
            unfinished += 1
            continue
        series = os.path.join(os.path.dirname(path), "timeseries.csv")
        if not os.path.exists(series):
            sys.exit(f"qualitative_checks.py: {series} is missing (the run directories are not "
                     "committed: rerun the ensemble to get them)")
        config, arrest = summary["config"], summary.get("arrest") or {}
        runs.append({
            "path": series,
            "n": int(config["system"]["n"]),
            "mu_s": float(config["contact"]["mu_s"]),
            "tau_ratio": float(config["stress"]["tau_ratio"]),
            "shear_drag": float(config["cell"]["shear_drag"]),
            "outcome": summary["outcome"],
            "t_c": arrest.get("t_c"),
            "t_stop": arrest.get("t_stop"),
            "t_arrest": arrest.get("t_arrest"),
            "series": pd.read_csv(series, usecols=COLUMNS),
        })
    if not runs:
        sys.exit(f"qualitative_checks.py: {directory} has no finished run")
    return runs, unfinished


def window_mean(run, quantity, begin, end):
    ts = run["series"]
    values = ts[quantity][(ts.t >= begin) & (ts.t < end)]
    return float(values.mean()) if len(values) else math.nan


def value_at(run, quantity, t):
    """The quantity in the output row at time t (t_c, t_stop, t_arrest and t_end are row times)."""
    try:
        k = row_at(run["series"].t.to_numpy(), t)
    except ValueError as error:
        sys.exit(f"qualitative_checks.py: {run['path']}: {error}")
    return float(run["series"][quantity].iloc[k])


def flow_window(run):
    t_end = float(run["series"].t.iloc[-1])
    end = run["t_stop"] - 500.0 if run["t_stop"] is not None else t_end
    return (2000.0, end) if end - 2000.0 >= 1000.0 else None


def arrested(runs):
    return [r for r in runs if r["outcome"] == "arrested" and r["t_c"] is not None]


def median(values):
    values = [v for v in values if not math.isnan(v)]
    return float(np.median(values)) if values else math.nan


def spearman(x, y):
    """Spearman's r and p; NaN for fewer than 3 runs or a constant (no correlation is defined)."""
    if len(x) < 3 or np.ptp(x) == 0 or np.ptp(y) == 0:
        return math.nan, math.nan
    r, p = stats.spearmanr(x, y)
    return float(r), float(p)


def no_correlation(r, p, runs):
    """The verdict of "does not depend on": True, False or None (undetermined), and its interval."""
    if math.isnan(p) or runs < 4:
        return None, (math.nan, math.nan)
    half = 1.96 * 1.06 / math.sqrt(runs - 3)
    z = math.atanh(max(-0.999999, min(0.999999, r)))
    interval = (math.tanh(z - half), math.tanh(z + half))
    if p < 0.05:
        return False, interval
    return (True if -0.5 < interval[0] and interval[1] < 0.5 else None), interval


def late_flow_noise(run):
    """z's standard deviation in time over the late flow about its linear trend (z rises through
    the flow; the trend is not a fluctuation)."""
    ts = run["series"]
    window = ts[(ts.t >= run["t_stop"] - 2000.0) & (ts.t < run["t_stop"] - 500.0)]
    t, z = window.t.to_numpy(), window.z.to_numpy()
    residual = z - np.polyval(np.polyfit(t, z, 1), t)
    return float(residual.std(ddof=2))


def fmt(x, digits=3):
    return "-" if x is None or (isinstance(x, float) and math.isnan(x)) else f"{x:.{digits}g}"


def interval_text(interval):
    return "" if math.isnan(interval[0]) else f", 95% interval of r [{interval[0]:.2f}, {interval[1]:.2f}]"


def clean(value):
    """NaN as null, so that the JSON file is standard JSON."""
    if isinstance(value, dict):
        return {str(k): clean(v) for k, v in value.items()}
    if isinstance(value, float) and math.isnan(value):
        return None
    return value


class Checks:
    def __init__(self):
        self.rows, self.numbers = [], {}

    def add(self, statement, where, measured, criterion, holds, key, numbers):
        verdict = {True: "holds", False: "does not hold", None: "undetermined"}[holds]
        self.rows.append(f"| {statement} | {where} | {measured} | {criterion} | {verdict} |")
        self.numbers[key] = clean(dict(numbers, verdict=verdict))


def check_z(checks, fig6, study):
    flow_z = {mu: median([window_mean(r, "z", *flow_window(r)) for r in runs if flow_window(r)])
              for mu, runs in fig6.items()}
    if len(flow_z) >= 2:
        low, high = min(flow_z), max(flow_z)
        checks.add("z in the flow is larger for lower mu_s", "Fig. 6 ensembles",
                   f"median z over the flow window: {fmt(flow_z[low], 4)} (mu_s = {low:g}) against "
                   f"{fmt(flow_z[high], 4)} (mu_s = {high:g})", "larger at the lower mu_s",
                   None if math.isnan(flow_z[low] + flow_z[high]) else bool(flow_z[low] > flow_z[high]),
                   "z_flow_by_friction", {"median_z_flow": flow_z})
    for mu, runs in study.items():
        for drag in sorted({r["shear_drag"] for r in runs}):
            group = [r for r in runs if r["shear_drag"] == drag and flow_window(r)]
            x = [r["tau_ratio"] for r in group]
            y = [window_mean(r, "z", *flow_window(r)) for r in group]
            rho, p = spearman(x, y)
            checks.add("z in the flow is larger for lower tau_a", f"arrest study, mu_s = {mu:g}, shear drag {drag:g}",
                       f"Spearman r of the flow window's z with tau_a/p_a over {len(group)} runs: "
                       f"{fmt(rho)} (p = {fmt(p, 2)})", "r < 0 with p < 0.05",
                       None if math.isnan(p) else bool(rho < 0 and p < 0.05),
                       f"z_flow_vs_tau_mu{mu:g}_drag{drag:g}", {"r": rho, "p": p, "runs": len(group)})
    for mu, runs in fig6.items():
        group = [r for r in arrested(runs) if flow_window(r) and r["t_stop"] - 2000.0 >= 2000.0]
        if not group:
            checks.add("z jumps at arrest", f"Fig. 6, mu_s = {mu:g}", "no arrested run with a late flow",
                       "-", None, f"z_jump_mu{mu:g}", {})
            continue
        n = group[0]["n"]
        flow = np.array([window_mean(r, "z", *flow_window(r)) for r in group])
        late = np.array([window_mean(r, "z", r["t_stop"] - 2000.0, r["t_stop"] - 500.0) for r in group])
        at_c = np.array([value_at(r, "z", r["t_c"]) for r in group])
        noise = np.array([late_flow_noise(r) for r in group])
        jump = at_c - late
        # Fluctuations of a bulk mean fall as 1/sqrt(N): what the same noise would be at N = 10^4.
        scaled = noise * math.sqrt(n / 1e4)
        checks.add("z jumps at arrest", f"Fig. 6, mu_s = {mu:g}",
                   f"z over the flow window {fmt(median(list(flow)), 4)}, over the late flow (the "
                   f"last 2000 tau0 before t_stop) {fmt(median(list(late)), 4)}, at t_c "
                   f"{fmt(median(list(at_c)), 4)} (medians, {len(group)} runs): the rise from the late "
                   f"flow {fmt(median(list(jump)))} against the late flow's own fluctuation in time "
                   f"about its trend, standard deviation {fmt(median(list(noise)))} (N = {n}; scaled "
                   f"to N = 10^4: {fmt(median(list(scaled)))}); above twice it in "
                   f"{np.mean(jump > 2 * noise):.0%} of the runs ({np.mean(jump > 2 * scaled):.0%} with "
                   "the scaled one)",
                   "the rise above twice the late flow's fluctuation in at least 90% of the runs",
                   bool(np.mean(jump > 2 * noise) >= 0.9), f"z_jump_mu{mu:g}",
                   {"n": n, "median_z_flow": median(list(flow)), "median_z_late_flow": median(list(late)),
                    "median_z_at_t_c": median(list(at_c)), "median_rise": median(list(jump)),
                    "median_late_flow_sd": median(list(noise)),
                    "fraction_above_2sd": float(np.mean(jump > 2 * noise)),
                    "fraction_above_2sd_scaled_to_1e4": float(np.mean(jump > 2 * scaled))})
    for mu, runs in study.items():
        for drag in sorted({r["shear_drag"] for r in runs}):
            group = [r for r in runs if r["shear_drag"] == drag and r["outcome"] == "arrested"
                     and r["t_arrest"] is not None]
            ratios = sorted({r["tau_ratio"] for r in group})
            if len(ratios) < 2:
                continue
            x = [r["tau_ratio"] for r in group]
            y = [value_at(r, "z", r["t_arrest"]) for r in group]
            rho, p = spearman(x, y)
            holds, interval = no_correlation(rho, p, len(group))
            medians = {f"{t:g}": median([yy for xx, yy in zip(x, y) if xx == t]) for t in ratios}
            shown = ", ".join(f"{fmt(v, 4)} at {t}" for t, v in medians.items())
            checks.add("z at arrest does not depend on tau_a", f"arrest study, mu_s = {mu:g}, shear drag {drag:g}",
                       f"median z at t_arrest {shown}; Spearman r {fmt(rho)} (p = {fmt(p, 2)}, "
                       f"{len(group)} runs{interval_text(interval)})", "no correlation (see above)", holds,
                       f"z_arrest_vs_tau_mu{mu:g}_drag{drag:g}",
                       {"r": rho, "p": p, "runs": len(group), "medians": medians, "interval": list(interval)})


def check_fabric(checks, fig6):
    for mu, runs in fig6.items():
        group = arrested(runs)
        if not group:
            checks.add("the fabric's course and its state at arrest", f"Fig. 6, mu_s = {mu:g}",
                       "no arrested run", "-", None, f"fabric_at_arrest_mu{mu:g}", {})
            continue
        early = {q: median([window_mean(r, q, *EARLY) for r in group])
                 for q in ("a_c_star", "a_n_star", "a_c", "a_n")}
        at_c = {q: median([value_at(r, q, r["t_c"]) for r in group]) for q in ("a_c_star", "a_n_star", "a_c", "a_n")}
        checks.add("early in the flow a_c dominates; the force network is nearly isotropic",
                   f"Fig. 6, mu_s = {mu:g}",
                   f"medians over 1000 <= t < 2000: a_c* {fmt(early['a_c_star'])}, a_n* "
                   f"{fmt(early['a_n_star'])}; a_n {fmt(early['a_n'])} there, {fmt(at_c['a_n'])} at arrest",
                   "a_c* > a_n*, and a_n at most half its value at arrest",
                   bool(early["a_c_star"] > early["a_n_star"] and early["a_n"] <= 0.5 * at_c["a_n"]),
                   f"early_fabric_mu{mu:g}", {"early": early, "at_arrest": at_c})
        t_c = [r["t_c"] for r in group]
        early_gap = median([window_mean(r, "a_c_star", *EARLY) - window_mean(r, "a_n_star", *EARLY) for r in group])
        gap = median([value_at(r, "a_c_star", r["t_c"]) - value_at(r, "a_n_star", r["t_c"]) for r in group])
        rho_c, p_c = spearman(t_c, [value_at(r, "a_c_star", r["t_c"]) for r in group])
        rho_n, p_n = spearman(t_c, [value_at(r, "a_n_star", r["t_c"]) for r in group])
        holds_c, interval_c = no_correlation(rho_c, p_c, len(group))
        holds_n, interval_n = no_correlation(rho_n, p_n, len(group))
        near = abs(at_c["a_c_star"] - 0.5) <= 0.1 and abs(at_c["a_n_star"] - 0.5) <= 0.1
        if not (gap < early_gap and near) or holds_c is False or holds_n is False:
            holds = False
        else:
            holds = True if holds_c and holds_n else None
        checks.add("later a_c* and a_n* approach each other; at arrest both ~0.5, whatever t_c",
                   f"Fig. 6, mu_s = {mu:g}",
                   f"a_c* - a_n*: {fmt(early_gap)} early, {fmt(gap)} at t_c (medians over the runs); a_c* "
                   f"{fmt(at_c['a_c_star'])}, a_n* {fmt(at_c['a_n_star'])} at t_c; Spearman r with "
                   f"t_c {fmt(rho_c)} (p = {fmt(p_c, 2)}{interval_text(interval_c)}) and {fmt(rho_n)} "
                   f"(p = {fmt(p_n, 2)}{interval_text(interval_n)})",
                   "the gap smaller at t_c than early, both within 0.1 of 0.5, no correlation with t_c",
                   holds, f"fabric_at_arrest_mu{mu:g}",
                   {"gap_early": early_gap, "gap_at_arrest": gap, "a_c_star": at_c["a_c_star"],
                    "a_n_star": at_c["a_n_star"], "r_a_c_star_t_c": rho_c, "p_a_c_star_t_c": p_c,
                    "r_a_n_star_t_c": rho_n, "p_a_n_star_t_c": p_n})


def check_sum_and_coaxiality(checks, fig6):
    for mu, runs in fig6.items():
        group = [r for r in arrested(runs) if flow_window(r)]
        if not group:
            continue
        flow_sum = [window_mean(r, "a_star_sum", *flow_window(r)) for r in group]
        early_sum = [window_mean(r, "a_star_sum", 0.0, EARLY[0]) for r in group]
        at_c = [value_at(r, "a_star_sum", r["t_c"]) for r in group]
        checks.add("the sum of the a* is ~1 except in early transients", f"Fig. 6, mu_s = {mu:g}",
                   f"medians: {fmt(median(early_sum))} for t < 1000 (shown, not judged), "
                   f"{fmt(median(flow_sum))} over the flow window, {fmt(median(at_c))} at t_c "
                   f"({len(group)} runs; the paper's own means at arrest give 1.02 and 1.11)",
                   "within 0.15 of 1 in the flow and at t_c",
                   bool(abs(median(flow_sum) - 1) <= 0.15 and abs(median(at_c) - 1) <= 0.15),
                   f"sum_mu{mu:g}", {"early": median(early_sum), "flow": median(flow_sum),
                                     "at_arrest": median(at_c)})
        angles = {q: median([window_mean(r, q, *flow_window(r)) for r in group])
                  for q in ("coax_c", "coax_n", "coax_t")}
        checks.add("the fabric is co-axial with the stress in the flow", f"Fig. 6, mu_s = {mu:g}",
                   f"median angle between major directions over the flow window: contacts "
                   f"{fmt(angles['coax_c'])} deg, normal forces {fmt(angles['coax_n'])} deg, "
                   f"tangential forces {fmt(angles['coax_t'])} deg",
                   "contacts and normal forces within 10 degrees",
                   bool(angles["coax_c"] <= 10 and angles["coax_n"] <= 10), f"coaxiality_mu{mu:g}", angles)


def check_arrest_times(checks, fig6):
    for mu, runs in fig6.items():
        group = arrested(runs)
        if len(group) < 2:
            checks.add("arrest times vary by more than an order of magnitude", f"Fig. 6, mu_s = {mu:g}",
                       f"{len(group)} of {len(runs)} runs arrested", "-", None, f"t_c_spread_mu{mu:g}", {})
            continue
        t_c = np.array([r["t_c"] for r in group])
        t_stop = np.array([r["t_stop"] for r in group])
        tail = np.percentile(t_c, 95) / np.percentile(t_c, 5)
        censored = len(runs) - len(group)
        checks.add("arrest times vary by more than an order of magnitude", f"Fig. 6, mu_s = {mu:g}",
                   f"t_c {fmt(t_c.min(), 4)} - {fmt(t_c.max(), 4)} over {len(group)} of {len(runs)} "
                   f"runs: max / min {fmt(t_c.max() / t_c.min())}, 95th / 5th percentile "
                   f"{fmt(tail)}; t_stop max / min {fmt(t_stop.max() / t_stop.min())}",
                   "t_c max / min above 10 (undetermined below 10 while runs are censored)",
                   True if t_c.max() / t_c.min() > 10 else (None if censored else False),
                   f"t_c_spread_mu{mu:g}",
                   {"t_c_min": float(t_c.min()), "t_c_max": float(t_c.max()), "censored": censored,
                    "ratio_95_5": float(tail), "t_stop_ratio": float(t_stop.max() / t_stop.min())})
        rho, p = spearman(t_c, [value_at(r, "a_c", r["t_c"]) for r in group])
        rho_n, p_n = spearman(t_c, [value_at(r, "a_n", r["t_c"]) for r in group])
        holds_c, interval_c = no_correlation(rho, p, len(group))
        holds_n, interval_n = no_correlation(rho_n, p_n, len(group))
        holds = False if False in (holds_c, holds_n) else (True if holds_c and holds_n else None)
        checks.add("the fabric at arrest does not depend on t_c", f"Fig. 6, mu_s = {mu:g}",
                   f"Spearman r of a_c at t_c with t_c {fmt(rho)} (p = {fmt(p, 2)}{interval_text(interval_c)}), "
                   f"of a_n {fmt(rho_n)} (p = {fmt(p_n, 2)}{interval_text(interval_n)})",
                   "no correlation for both (see above)", holds,
                   f"fabric_vs_t_c_mu{mu:g}", {"r_a_c": rho, "p_a_c": p, "r_a_n": rho_n, "p_a_n": p_n})


def pooled_within_sd(values_by_group):
    """The standard deviation within groups, pooled: sqrt(sum (n_g - 1) s_g^2 / sum (n_g - 1))."""
    num = den = 0.0
    for values in values_by_group.values():
        if len(values) >= 2:
            num += (len(values) - 1) * np.var(values, ddof=1)
            den += len(values) - 1
    return math.sqrt(num / den) if den else math.nan


def check_after_arrest(checks, study):
    """From t_c (the paper's statement) in the runs where the paper's criterion fired, and from
    t_arrest in the arrested runs where it never did (no or a weak shear drag)."""
    for mu, runs in study.items():
        for start_name in ("t_c", "t_arrest"):
            group = []
            for r in runs:
                if r["outcome"] != "arrested" or (start_name == "t_arrest" and r["t_c"] is not None):
                    continue
                start, t_end = r[start_name], float(r["series"].t.iloc[-1])
                if start is not None and t_end - start >= 1000.0:
                    group.append((r, start, t_end))
            if len(group) < 3:
                continue
            numbers, parts = {}, []
            for q in ("a_c", "a_n", "a_t", "z"):
                change = np.array([value_at(r, q, t_end) - value_at(r, q, start) for r, start, t_end in group])
                # The spread between runs of one (shear drag, stress ratio): the fabric at arrest
                # moves with tau_a, so the spread over all groups would be too lenient a yardstick.
                by_group = {}
                for r, start, _ in group:
                    by_group.setdefault((r["shear_drag"], r["tau_ratio"]), []).append(value_at(r, q, start))
                between = pooled_within_sd(by_group)
                numbers[q] = {"median_abs_change": float(np.median(np.abs(change))),
                              "max_abs_change": float(np.max(np.abs(change))), "between_runs_sd": between}
                parts.append(f"{q} {fmt(numbers[q]['median_abs_change'], 2)} (max "
                             f"{fmt(numbers[q]['max_abs_change'], 2)}; spread between runs {fmt(between, 2)})")
            held = np.median([t_end - start for _, start, t_end in group])
            # Judged on a_c and a_n; a_t (zero within its noise at mu_s = 0.001) and z are shown.
            def relative(q):
                change, spread = numbers[q]["median_abs_change"], numbers[q]["between_runs_sd"]
                if spread > 0 or math.isnan(spread):
                    return change / spread
                return 0.0 if change == 0 else math.inf

            judged = [relative(q) for q in ("a_c", "a_n")]
            holds = None if any(math.isnan(x) for x in judged) else all(x <= 0.1 for x in judged)
            where = "with the paper's t_c" if start_name == "t_c" else "without a t_c (from t_arrest)"
            checks.add("the arrested fabric does not change after arrest",
                       f"arrest study, mu_s = {mu:g}, arrested runs {where}",
                       f"{len(group)} runs followed a median {fmt(held, 4)} tau0 after {start_name}: "
                       f"median absolute change {', '.join(parts)}",
                       "median absolute change of a_c and a_n within a tenth of their spread between the "
                       "runs of one shear drag and stress ratio (pooled)",
                       holds, f"after_{start_name}_mu{mu:g}",
                       dict(numbers, runs=len(group), median_followed=float(held)))


def figure(fig6, path):
    grid = np.logspace(2, 5, 61)
    fig, axes = plt.subplots(len(fig6), 2, figsize=(11, 3.6 * len(fig6)), squeeze=False)
    for row, (mu, runs) in enumerate(sorted(fig6.items(), reverse=True)):
        t_c = [r["t_c"] for r in arrested(runs)]
        for col, quantities in enumerate((["z"], ["a_c_star", "a_n_star", "a_t_star", "a_star_sum"])):
            ax = axes[row][col]
            for q in quantities:
                values = np.full((len(runs), len(grid)), np.nan)
                for k, r in enumerate(runs):
                    ts = r["series"]
                    alive = grid <= ts.t.iloc[-1]
                    values[k, alive] = np.interp(grid[alive], ts.t.to_numpy(), ts[q].to_numpy())
                count = np.sum(~np.isnan(values), axis=0)
                keep = count >= max(3, len(runs) // 4)
                with np.errstate(all="ignore"):
                    mid = np.nanmedian(values[:, keep], axis=0)
                    lo, hi = np.nanpercentile(values[:, keep], [25, 75], axis=0)
                line, = ax.plot(grid[keep], mid, label=q)
                ax.fill_between(grid[keep], lo, hi, color=line.get_color(), alpha=0.2)
            if t_c:
                ax.axvspan(*np.percentile(t_c, [25, 75]), color="grey", alpha=0.15, label="t_c quartiles")
            ax.set_xscale("log")
            ax.set_xlabel("t / tau0")
            ax.set_title(f"mu_s = {mu:g}: {'z' if col == 0 else 'a* and their sum'} "
                         f"(median and quartiles over the runs still going)", fontsize=9)
            if col == 1:
                ax.set_ylim(-0.1, 1.6)
            ax.legend(fontsize=7)
    fig.tight_layout()
    tmp = f"{path}.tmp.{os.getpid()}.png"
    fig.savefig(tmp, dpi=110)
    os.replace(tmp, path)


def by_friction(directories, one_size):
    """The runs of the directories by friction; with one_size, one system size per friction."""
    runs, unfinished = {}, {}
    for directory in directories:
        found, left_out = load_runs(directory)
        unfinished[directory] = left_out
        for r in found:
            runs.setdefault(r["mu_s"], []).append(r)
    if one_size:
        for mu, rs in runs.items():
            sizes = sorted({r["n"] for r in rs})
            if len(sizes) > 1:
                sys.exit(f"qualitative_checks.py: --fig6 has N = {sizes} at mu_s = {mu:g}: give one "
                         "ensemble per friction (its checks are per system size)")
    return runs, unfinished


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--fig6", nargs="+", required=True, help="the Fig. 6 ensembles' directories")
    parser.add_argument("--study", nargs="+", default=[],
                        help="the arrest study's directories (without: its checks are left out)")
    parser.add_argument("--out", required=True)
    args = parser.parse_args()
    (fig6, unfinished), (study, unfinished_study) = by_friction(args.fig6, True), by_friction(args.study, False)
    unfinished.update(unfinished_study)
    checks = Checks()
    check_z(checks, fig6, study)
    check_fabric(checks, fig6)
    check_sum_and_coaxiality(checks, fig6)
    check_arrest_times(checks, fig6)
    check_after_arrest(checks, study)
    os.makedirs(args.out, exist_ok=True)
    figure(fig6, os.path.join(args.out, "qualitative.png"))
    used = ", ".join(f"{os.path.basename(os.path.normpath(d))} ({k} not finished, left out)" if k else
                     os.path.basename(os.path.normpath(d)) for d, k in unfinished.items())
    text = "\n".join([
        "# The paper's qualitative statements, checked (python/qualitative_checks.py)", "",
        f"Finished runs of: {used}.", "",
        "| statement | runs | measured | holds if | |", "| --- | --- | --- | --- | --- |",
        *checks.rows, ""])
    write_atomically(os.path.join(args.out, "qualitative.md"), text)
    write_atomically(os.path.join(args.out, "qualitative.json"), json.dumps(checks.numbers, indent=1) + "\n")
    print(text)


if __name__ == "__main__":
    main()
