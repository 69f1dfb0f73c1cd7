#!/usr/bin/python3
"""Statistics and figures of a flowarrest ensemble (the directory ``flowarrest ensemble`` writes).

Usage: ensemble_stats.py DIR [--out OUTDIR] [--no-figures] [--fig5-group LABEL]

Reads DIR/ensemble.csv (one row per run; the time series of a run at DIR/<run>/timeseries.csv)
and writes, in OUTDIR (default DIR), each file atomically:
  stats.json                 per group of runs (the parameters except the seed): counts, the
                             arrest fraction with its Wilson interval, the state at arrest (mean,
                             std, se), the a_n - a_c fit, correlations of t_c and t_stop with a_c,
                             Kaplan-Meier curves of the arrest time and their medians;
  stats.md, stats.csv        a table of the same, one row per group;
  fig5_arrest_histories.png  gamma_dot and a_c*, a_n*, a_t* of 3 seeds with the most different
                             t_c (the paper's Fig. 5);
  fig6_fabric_at_arrest.png  a_n against a_c, and t_c against a_c, at arrest (Fig. 6);
  survival.png               the Kaplan-Meier curves with their 95% bands;
  arrest_fraction.png        the arrest fraction against tau_a/p_a (when a line has 2 points).
docs/statistics.md defines every statistic and every output column.

Needs numpy, scipy, pandas, statsmodels and matplotlib (Debian: python3-numpy, python3-scipy,
python3-pandas, python3-statsmodels, python3-matplotlib; /usr/bin/python3).
"""
import argparse
import json
import math
import os
import sys
import warnings

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import pandas as pd  # noqa: E402
from scipy import stats as scipy_stats  # noqa: E402
from statsmodels.duration.survfunc import SurvfuncRight  # noqa: E402
from statsmodels.stats.proportion import proportion_confint  # noqa: E402

PROGRAM = "ensemble_stats.py"

# The columns this script reads; the others of the contract (index, t_arrest, t_max, criterion,
# coax_*, cost, error) may be absent without harm.
REQUIRED = ["run", "group", "seed", "n", "mu_s", "tau_ratio", "p_a", "shear_drag",
            "volumetric_drag", "status", "outcome", "t_c", "t_stop", "t_end", "values_at",
            "phi", "z", "z_nr", "mu", "a_c", "a_n", "a_t", "a_star_sum"]
NUMERIC = ["index", "seed", "n", "mu_s", "tau_ratio", "p_a", "shear_drag", "volumetric_drag",
           "t_c", "t_arrest", "t_stop", "t_max", "t_end", "phi", "z", "z_nr", "mu", "a_c", "a_n",
           "a_t", "a_star_sum", "coax_c", "coax_n", "coax_t", "wall_seconds",
           "ns_per_particle_step"]
PARAMETERS = ["n", "mu_s", "tau_ratio", "p_a", "shear_drag", "volumetric_drag"]
STATE = ["phi", "z", "z_nr", "mu", "a_c", "a_n", "a_t", "a_star_sum"]
STATUSES = ["finished", "failed", "pending", "running", "interrupted"]
OUTCOMES = ["arrested", "flowing", "undecided"]
ARREST_TIMES = ["t_c", "t_stop"]
# At least 3 points: a line through 2 points has no residual, a correlation of 2 is +-1.
MIN_POINTS = 3
BAND = ("pointwise 95% interval of S(t) on the log(-log) scale from Greenwood's standard error "
        "(the transform SurvfuncRight.quantile_ci inverts for the median's interval)")


# ---------------------------------------------------------------------------------------------
# Input


def read_ensemble(path):
    """ensemble.csv as a DataFrame: text columns as written, numeric ones as floats (empty: NaN)."""
    if not os.path.exists(path):
        sys.exit(f"{PROGRAM}: {path} not found")
    # Read everything as text first, so that a label such as "NA" is not taken for a missing value.
    try:
        table = pd.read_csv(path, dtype=str, keep_default_na=False)
    except pd.errors.EmptyDataError:
        sys.exit(f"{PROGRAM}: {path} is empty (not even a header)")
    missing = [c for c in REQUIRED if c not in table.columns]
    if missing:
        sys.exit(f"{PROGRAM}: {path} lacks the required column(s): {', '.join(missing)}")
    for column in NUMERIC:
        if column not in table.columns:
            continue
        try:
            table[column] = pd.to_numeric(table[column].str.strip().replace("", np.nan))
        except ValueError as error:
            sys.exit(f"{PROGRAM}: {path}: column {column} is not numeric ({error})")
    warn_unknown(path, table)
    return table


def warn_unknown(path, table):
    """A status or outcome outside the contract is counted nowhere but in runs (or censored): say so."""
    finished = table[table["status"] == "finished"]
    for column, known, rows in (("status", STATUSES, table),
                                ("outcome", OUTCOMES, finished)):
        unknown = sorted(set(rows[column]) - set(known))
        if unknown:
            print(f"{PROGRAM}: {path}: unexpected {column} value(s) {', '.join(map(repr, unknown))}",
                  file=sys.stderr)


def read_timeseries(directory, run):
    path = os.path.join(directory, run, "timeseries.csv")
    if not os.path.exists(path):
        print(f"{PROGRAM}: {path} not found; run left out of the figure", file=sys.stderr)
        return None
    return pd.read_csv(path)


# ---------------------------------------------------------------------------------------------
# Statistics of numbers (each returns plain floats, NaN where undefined; clean() makes it null)


def describe(values):
    """Mean, sample std (ddof = 1), standard error of the mean and count of the finite values."""
    x = np.asarray(values, dtype=float)
    x = x[np.isfinite(x)]
    n = x.size
    mean = x.mean() if n else math.nan
    std = x.std(ddof=1) if n > 1 else math.nan
    return {"mean": mean, "std": std, "se": std / math.sqrt(n) if n > 1 else math.nan, "n": n}


def finite_pairs(x, y):
    x, y = np.asarray(x, dtype=float), np.asarray(y, dtype=float)
    keep = np.isfinite(x) & np.isfinite(y)
    return x[keep], y[keep]


def linear_fit(x, y):
    """Least-squares line y = intercept + slope x (scipy.stats.linregress); None if undefined."""
    x, y = finite_pairs(x, y)
    if x.size < MIN_POINTS or np.ptp(x) == 0:
        return None
    fit = scipy_stats.linregress(x, y)
    return {"slope": fit.slope, "slope_stderr": fit.stderr, "intercept": fit.intercept,
            "intercept_stderr": fit.intercept_stderr, "r": fit.rvalue, "p": fit.pvalue,
            "n": int(x.size)}


def correlations(x, y):
    """Pearson and Spearman r with their two-sided p-values (NaN for fewer than 3 pairs)."""
    x, y = finite_pairs(x, y)
    result = {"n": int(x.size), "pearson": {"r": math.nan, "p": math.nan},
              "spearman": {"r": math.nan, "p": math.nan}}
    if x.size < MIN_POINTS:
        return result
    # A constant input has no correlation: scipy warns and returns NaN, reported as null.
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        for method, test in (("pearson", scipy_stats.pearsonr), ("spearman", scipy_stats.spearmanr)):
            r, p = test(x, y)
            result[method] = {"r": float(r), "p": float(p)}
    return result


def arrest_fraction(arrested, finished):
    """arrested / finished with the 95% Wilson score interval."""
    if finished == 0:
        return {"arrested": arrested, "finished": 0, "fraction": math.nan,
                "wilson95": [math.nan, math.nan]}
    lower, upper = proportion_confint(arrested, finished, alpha=0.05, method="wilson")
    return {"arrested": arrested, "finished": finished, "fraction": arrested / finished,
            "wilson95": [float(lower), float(upper)]}


def spread(times):
    """min, max and max/min of the finite positive times (the paper: > an order of magnitude)."""
    t = np.asarray(times, dtype=float)
    t = t[np.isfinite(t) & (t > 0)]
    if t.size < 2:
        return {"n": int(t.size), "min": math.nan, "max": math.nan, "ratio": math.nan}
    return {"n": int(t.size), "min": t.min(), "max": t.max(), "ratio": t.max() / t.min()}


# ---------------------------------------------------------------------------------------------
# Kaplan-Meier survival of the arrest time


def arrest_times(finished, column):
    """(time, event) of each finished run for the arrest time in `column` (t_c or t_stop).

    The event is an arrest (outcome arrested) with that time known; every other run, including
    an arrested one whose time is empty (the net-strain criterion arrested it but the paper's
    gamma_dot criterion never fired, for t_c), is right-censored at t_end: it had not arrested
    by that measure when the run ended.
    """
    event = (finished["outcome"] == "arrested").to_numpy() & np.isfinite(finished[column].to_numpy())
    time = np.where(event, finished[column].to_numpy(), finished["t_end"].to_numpy())
    return time.astype(float), event


def loglog_band(surv, se, z):
    """Pointwise interval of S on the log(-log S) scale: S^exp(+-z se / (S |log S|))."""
    lower = np.full(surv.shape, math.nan)
    upper = np.full(surv.shape, math.nan)
    # Undefined where S = 0 (Greenwood's se is 0/0 there) and where S = 1 (no event yet).
    ok = (surv > 0) & (surv < 1) & np.isfinite(se)
    w = z * se[ok] / (surv[ok] * np.abs(np.log(surv[ok])))
    lower[ok] = surv[ok] ** np.exp(w)
    upper[ok] = surv[ok] ** np.exp(-w)
    return lower, upper


def survival(time, event):
    """Kaplan-Meier estimate (SurvfuncRight) of the survival of the arrest time, its band and median.

    Runs without a time (t_end empty) are left out and counted as `dropped`. The median is
    statsmodels' quantile(0.5): the first event time with S < 0.5 (strictly, as SAS); NaN when S
    never falls below 0.5. Its interval is quantile_ci(0.5) (log-log), whose upper end is inf when
    the band still holds 0.5 at the last event time.
    """
    keep = np.isfinite(time)
    time, event = time[keep], event[keep]
    result = {"n": int(time.size), "events": int(event.sum()),
              "censored": int(time.size - event.sum()), "dropped": int((~keep).sum()),
              "times": [], "survival": [], "se": [], "lower": [], "upper": [],
              "median": math.nan, "median_ci": [math.nan, math.nan]}
    if time.size == 0 or not event.any():
        return result
    fit = SurvfuncRight(time, event.astype(int))
    lower, upper = loglog_band(fit.surv_prob, fit.surv_prob_se, scipy_stats.norm.ppf(0.975))
    with np.errstate(divide="ignore", invalid="ignore"):
        ci = fit.quantile_ci(0.5, alpha=0.05, method="cloglog")
    result.update(times=list(fit.surv_times), survival=list(fit.surv_prob),
                  se=list(fit.surv_prob_se), lower=list(lower), upper=list(upper),
                  median=float(fit.quantile(0.5)), median_ci=[float(ci[0]), float(ci[1])])
    return result


# ---------------------------------------------------------------------------------------------
# Per group


def subsets(rows):
    """The finished runs, the arrested ones, and those of them whose values are the state at arrest."""
    finished = rows[rows["status"] == "finished"]
    arrested = finished[finished["outcome"] == "arrested"]
    at_arrest = arrested[arrested["values_at"] == "arrest"]
    return finished, arrested, at_arrest


def parameters(label, rows):
    values = {}
    for column in PARAMETERS:
        distinct = rows[column].dropna().unique()
        if len(distinct) > 1:
            print(f"{PROGRAM}: group {label} has several values of {column}: "
                  f"{', '.join(f'{v:g}' for v in distinct)}; the first is reported", file=sys.stderr)
        values[column] = float(distinct[0]) if len(distinct) else math.nan
    if math.isfinite(values["n"]):
        values["n"] = int(values["n"])  # a count of spheres
    return values


def counts(rows, finished, arrested):
    result = {"runs": len(rows)}
    for status in STATUSES:
        result[status] = int((rows["status"] == status).sum())
    for outcome in OUTCOMES:
        result[outcome] = int((finished["outcome"] == outcome).sum())
    result["censored"] = len(finished) - len(arrested)
    return result


def group_stats(label, rows):
    finished, arrested, at_arrest = subsets(rows)
    c = counts(rows, finished, arrested)
    return {
        "parameters": parameters(label, rows),
        "counts": c,
        "arrest_fraction": arrest_fraction(c["arrested"], c["finished"]),
        "at_arrest": {q: describe(at_arrest[q]) for q in STATE},
        "fit_a_n_vs_a_c": linear_fit(at_arrest["a_c"], at_arrest["a_n"]),
        "correlations": {f"{t}_vs_a_c": correlations(at_arrest["a_c"], at_arrest[t])
                         for t in ARREST_TIMES},
        "t_c_spread": spread(arrested["t_c"]),
        "survival": {t: survival(*arrest_times(finished, t)) for t in ARREST_TIMES},
    }


def ensemble_stats(table):
    """{group label: statistics}, groups in the order of their first run in ensemble.csv."""
    return {label: group_stats(label, rows)
            for label, rows in table.groupby("group", sort=False)}


def clean(value):
    """The statistics as JSON: numpy scalars as Python numbers, NaN and inf as null."""
    if isinstance(value, dict):
        return {k: clean(v) for k, v in value.items()}
    if isinstance(value, (list, tuple, np.ndarray)):
        return [clean(v) for v in value]
    if isinstance(value, (np.integer, int)) and not isinstance(value, bool):
        return int(value)
    if isinstance(value, (np.floating, float)):
        return float(value) if math.isfinite(value) else None
    return value


# ---------------------------------------------------------------------------------------------
# Tables


def flat_row(label, g):
    """One group's statistics as the flat columns of stats.csv (docs/statistics.md lists them)."""
    row = {"group": label}
    row.update(g["parameters"])
    row.update(g["counts"])
    af = g["arrest_fraction"]
    row.update(arrest_fraction=af["fraction"], wilson_lower=af["wilson95"][0],
               wilson_upper=af["wilson95"][1])
    for t in ARREST_TIMES:
        s = g["survival"][t]
        row.update({f"median_{t}": s["median"], f"median_{t}_lower": s["median_ci"][0],
                    f"median_{t}_upper": s["median_ci"][1]})
    for q in STATE:
        for key, value in g["at_arrest"][q].items():
            row[f"{q}_{key}"] = value
    fit = g["fit_a_n_vs_a_c"] or {}
    for key in ["slope", "slope_stderr", "intercept", "intercept_stderr", "r", "p", "n"]:
        row[f"fit_{key}"] = fit.get(key, math.nan)
    for t in ARREST_TIMES:
        corr = g["correlations"][f"{t}_vs_a_c"]
        row[f"{t}_a_c_n"] = corr["n"]
        for method in ["pearson", "spearman"]:
            row[f"{t}_a_c_{method}_r"] = corr[method]["r"]
            row[f"{t}_a_c_{method}_p"] = corr[method]["p"]
    row.update({f"t_c_{key}": value for key, value in g["t_c_spread"].items()})
    return row


def number(x, spec=".4g"):
    if x is None or math.isnan(x):
        return "-"
    return format(x, spec) if math.isfinite(x) else "inf"


def mean_std_se(d):
    if d["n"] == 0:
        return "-"
    return f"{number(d['mean'])} ± {number(d['std'])} ({number(d['se'])})"


def markdown(stats):
    header = ["group", "runs", "arrested / finished", "median t_c [95% CI]", "phi", "z", "a_c",
              "a_n", "a_t", "a_n-a_c slope ± se", "Spearman r (p), t_c vs a_c"]
    lines = ["| " + " | ".join(header) + " |", "|" + " --- |" * len(header)]
    for label, g in stats.items():
        af, s = g["arrest_fraction"], g["survival"]["t_c"]
        fit = g["fit_a_n_vs_a_c"]
        corr = g["correlations"]["t_c_vs_a_c"]
        cells = [label, str(g["counts"]["runs"]),
                 f"{af['arrested']} / {af['finished']} = {number(af['fraction'], '.2f')} "
                 f"[{number(af['wilson95'][0], '.2f')}, {number(af['wilson95'][1], '.2f')}]",
                 f"{number(s['median'])} [{number(s['median_ci'][0])}, {number(s['median_ci'][1])}]"]
        cells += [mean_std_se(g["at_arrest"][q]) for q in ["phi", "z", "a_c", "a_n", "a_t"]]
        cells.append(f"{number(fit['slope'])} ± {number(fit['slope_stderr'])}" if fit else "-")
        cells.append(f"{number(corr['spearman']['r'], '.3f')} ({number(corr['spearman']['p'], '.2g')})"
                     if math.isfinite(corr["spearman"]["r"]) else "-")
        lines.append("| " + " | ".join(cells) + " |")
    legend = ("phi ... a_t: mean ± std (standard error) over the arrested runs, at arrest; "
              "median t_c: Kaplan-Meier, inf = unbounded; see docs/statistics.md.")
    return "\n".join(lines) + "\n\n" + legend + "\n"


# ---------------------------------------------------------------------------------------------
# Atomic writes


def temporary(path):
    """A temporary name next to `path` (same file system, so os.replace is atomic), unique per process."""
    directory, base = os.path.split(os.path.abspath(path))
    return os.path.join(directory, f".{base}.{os.getpid()}.tmp")


def write_text(path, text):
    """Writes in a temporary file of the same directory, then renames: readers never see half a file."""
    name = temporary(path)
    try:
        with open(name, "w", encoding="utf-8") as f:
            f.write(text)
        os.replace(name, path)
    except BaseException:
        if os.path.exists(name):
            os.unlink(name)
        raise


def save_figure(fig, path):
    name = temporary(path)
    try:
        fig.savefig(name, dpi=130, format="png")
        os.replace(name, path)
    except BaseException:
        if os.path.exists(name):
            os.unlink(name)
        raise
    finally:
        plt.close(fig)


# ---------------------------------------------------------------------------------------------
# Figures


MARKERS = ["o", "s", "^", "v", "D", "P", "X", "<", ">", "*"]


def pick_fig5_group(table, wanted):
    """The requested group, or the one with the most arrested runs that have a t_c."""
    if wanted is not None:
        if wanted not in set(table["group"]):
            sys.exit(f"{PROGRAM}: --fig5-group {wanted}: no such group in ensemble.csv")
        return wanted
    best, most = None, 0
    for label, rows in table.groupby("group", sort=False):
        arrested = subsets(rows)[1]
        count = int(np.isfinite(arrested["t_c"]).sum())
        if count > most:
            best, most = label, count
    return best


def extreme_runs(arrested):
    """Up to 3 arrested runs: the smallest, the median and the largest t_c."""
    runs = arrested[np.isfinite(arrested["t_c"])].sort_values("t_c")
    if runs.empty:
        return runs
    picks = sorted({0, (len(runs) - 1) // 2, len(runs) - 1})
    return runs.iloc[picks]


def figure_histories(directory, table, label, out):
    rows = table[table["group"] == label]
    picked = extreme_runs(subsets(rows)[1])
    series = [(run, read_timeseries(directory, run["run"])) for _, run in picked.iterrows()]
    series = [(run, ts) for run, ts in series if ts is not None]
    if not series:
        print(f"{PROGRAM}: no time series of arrested runs with a t_c; "
              f"fig5_arrest_histories.png not drawn", file=sys.stderr)
        return False
    fig, axes = plt.subplots(2, 1, sharex=True, figsize=(6.4, 6.4))
    for k, (run, ts) in enumerate(series):
        colour = f"C{k}"
        t = ts["t"].to_numpy(float)
        g = ts["gamma_dot"].to_numpy(float)
        keep = (t > 0) & np.isfinite(g) & (g > 0)
        axes[0].loglog(t[keep], g[keep], color=colour, lw=0.8,
                       label=f"seed {run['seed']:g}: $t_c$ = {run['t_c']:.4g}")
        # The anisotropies of a few contacts are noise (as plot_run.py): from z >= 1 on.
        fabric = t > 0
        if "z" in ts:
            fabric &= ts["z"].to_numpy(float) >= 1.0
        for name, style in (("a_c_star", "-"), ("a_n_star", "--"), ("a_t_star", ":")):
            axes[1].semilogx(t[fabric], ts[name].to_numpy(float)[fabric], color=colour, ls=style,
                             lw=0.9)
        for ax in axes:
            ax.axvline(run["t_c"], color=colour, ls="--", lw=0.8, alpha=0.7)
    axes[0].set_ylabel(r"$\dot\gamma$ ($\tau_0^{-1}$)")
    axes[0].legend(fontsize=8, loc="lower left")
    for name, style in ((r"$a_c^*$", "-"), (r"$a_n^*$", "--"), (r"$a_t^*$", ":")):
        axes[1].plot([], [], color="k", ls=style, label=name)
    axes[1].legend(fontsize=8, ncol=3, loc="upper left")
    axes[1].set_ylabel("scaled anisotropy")
    axes[1].set_xlabel(r"$t$ ($\tau_0$)")
    axes[0].set_title(f"{label}: arrest histories, vertical lines at $t_c$", fontsize=9)
    fig.tight_layout()
    save_figure(fig, out)
    return True


def size_colours(table):
    sizes = sorted(table["n"].dropna().unique())
    return {n: f"C{k % 10}" for k, n in enumerate(sizes)}


def figure_fabric(table, stats, out):
    if subsets(table)[2].empty:
        print(f"{PROGRAM}: no state at arrest; fig6_fabric_at_arrest.png not drawn", file=sys.stderr)
        return False
    colours = size_colours(table)
    fig, axes = plt.subplots(1, 2, figsize=(10.0, 4.2))
    for k, (label, rows) in enumerate(table.groupby("group", sort=False)):
        at_arrest = subsets(rows)[2]
        if at_arrest.empty:
            continue
        marker = MARKERS[k % len(MARKERS)]
        colour = [colours.get(n, "k") for n in at_arrest["n"]]
        axes[0].scatter(at_arrest["a_c"], at_arrest["a_n"], c=colour, marker=marker, s=22)
        axes[1].scatter(at_arrest["a_c"], at_arrest["t_c"], c=colour, marker=marker, s=22)
        fit = stats[label]["fit_a_n_vs_a_c"]
        if fit:
            x = np.array([at_arrest["a_c"].min(), at_arrest["a_c"].max()])
            axes[0].plot(x, fit["intercept"] + fit["slope"] * x, color=colour[0], lw=0.9)
        axes[0].scatter([], [], color="0.4", marker=marker, label=label)
    for n, colour in colours.items():
        axes[1].scatter([], [], color=colour, marker="o", label=f"N = {n:g}")
    axes[0].set_xlabel(r"$a_c$ at arrest")
    axes[0].set_ylabel(r"$a_n$ at arrest")
    axes[0].legend(fontsize=7, title="group (lines: fits)", title_fontsize=7)
    axes[1].set_xlabel(r"$a_c$ at arrest")
    axes[1].set_ylabel(r"$t_c$ ($\tau_0$)")
    axes[1].set_yscale("log")
    axes[1].legend(fontsize=7)
    fig.suptitle("fabric at arrest: colours by system size, markers by group", fontsize=9)
    fig.tight_layout()
    save_figure(fig, out)
    return True


def draw_survival(ax, time, event, s, colour, label, t_left):
    if time.size == 0:
        return
    t_right = max(np.nanmax(time), t_left)
    steps_t = np.concatenate([[t_left], s["times"], [t_right]])
    steps_s = np.concatenate([[1.0], s["survival"], [s["survival"][-1] if s["survival"] else 1.0]])
    ax.step(steps_t, steps_s, where="post", color=colour, lw=1.0,
            label=f"{label} ({s['events']} of {s['n']})")
    if s["times"]:
        band_t = np.concatenate([s["times"], [t_right]])
        lower = np.concatenate([s["lower"], [s["lower"][-1]]])
        upper = np.concatenate([s["upper"], [s["upper"][-1]]])
        ax.fill_between(band_t, lower, upper, step="post", color=colour, alpha=0.12, lw=0)
    # Censored runs: a tick on the curve at their t_end, as is usual for Kaplan-Meier plots.
    censored = time[~event]
    if censored.size:
        idx = np.searchsorted(steps_t, censored, side="right") - 1
        ax.plot(censored, steps_s[np.clip(idx, 0, None)], "+", color=colour, ms=6)


def figure_survival(table, stats, out):
    groups = list(table.groupby("group", sort=False))
    times = np.concatenate([arrest_times(subsets(rows)[0], column)[0]
                            for _, rows in groups for column in ARREST_TIMES] + [[]])
    times = times[np.isfinite(times) & (times > 0)]
    if times.size == 0:
        print(f"{PROGRAM}: no arrest or end times; survival.png not drawn", file=sys.stderr)
        return False
    # On a log axis the curves start (S = 1) a little before the earliest time of any run.
    t_left = 0.8 * times.min()
    fig, axes = plt.subplots(1, 2, sharey=True, figsize=(10.0, 4.2))
    for ax, column in zip(axes, ARREST_TIMES):
        for k, (label, rows) in enumerate(groups):
            time, event = arrest_times(subsets(rows)[0], column)
            keep = np.isfinite(time)
            draw_survival(ax, time[keep], event[keep], stats[label]["survival"][column],
                          f"C{k % 10}", label, t_left)
        ax.axhline(0.5, color="0.6", ls=":", lw=0.8)
        ax.set_xscale("log")
        ax.set_xlabel(fr"${column[0]}_{{{column[2:]}}}$ ($\tau_0$)")
        ax.set_title(f"Kaplan-Meier, arrest time {column}; band: pointwise 95%", fontsize=9)
    axes[0].set_ylabel("fraction not yet arrested S(t)")
    axes[0].set_ylim(-0.02, 1.02)
    axes[0].legend(fontsize=7, title="group (arrests of runs)", title_fontsize=7)
    fig.tight_layout()
    save_figure(fig, out)
    return True


def figure_arrest_fraction(stats, out):
    lines = {}
    for label, g in stats.items():
        p = g["parameters"]
        key = (p["mu_s"], p["shear_drag"], p["n"])
        lines.setdefault(key, []).append((p["tau_ratio"], g["arrest_fraction"]))
    if not any(len({t for t, _ in points}) >= 2 for points in lines.values()):
        print(f"{PROGRAM}: no (mu_s, shear_drag, n) with 2 values of tau_ratio; "
              f"arrest_fraction.png not drawn", file=sys.stderr)
        return False
    fig, ax = plt.subplots(figsize=(6.4, 4.2))
    for k, (key, points) in enumerate(sorted(lines.items())):
        points = sorted(((t, a) for t, a in points if a["finished"] > 0), key=lambda p: p[0])
        if not points:
            continue
        x = np.array([t for t, _ in points])
        y = np.array([a["fraction"] for _, a in points])
        low = np.array([a["wilson95"][0] for _, a in points])
        high = np.array([a["wilson95"][1] for _, a in points])
        # Clipped at 0: at a fraction of 1 the upper limit is 1 - 1e-16.
        error = [np.clip(y - low, 0, None), np.clip(high - y, 0, None)]
        ax.errorbar(x, y, yerr=error, marker=MARKERS[k % len(MARKERS)], capsize=3, lw=1.0,
                    label=fr"$\mu_s$ = {key[0]:g}, shear drag {key[1]:g}, N = {key[2]:g}")
    ax.set_xlabel(r"$\tau_a / p_a$")
    ax.set_ylabel("arrest fraction (95% Wilson)")
    ax.set_ylim(-0.02, 1.02)
    ax.legend(fontsize=7)
    fig.tight_layout()
    save_figure(fig, out)
    return True


def figures(directory, out, table, stats, fig5_group):
    written = []
    label = pick_fig5_group(table, fig5_group)
    path = os.path.join(out, "fig5_arrest_histories.png")
    if label is None:
        print(f"{PROGRAM}: no arrested run with a t_c; fig5_arrest_histories.png not drawn",
              file=sys.stderr)
    elif figure_histories(directory, table, label, path):
        written.append(path)
    for name, draw in (("fig6_fabric_at_arrest.png", lambda p: figure_fabric(table, stats, p)),
                       ("survival.png", lambda p: figure_survival(table, stats, p)),
                       ("arrest_fraction.png", lambda p: figure_arrest_fraction(stats, p))):
        path = os.path.join(out, name)
        if draw(path):
            written.append(path)
    return written


# ---------------------------------------------------------------------------------------------


def print_summary(stats):
    for label, g in stats.items():
        c, af = g["counts"], g["arrest_fraction"]
        others = ", ".join(f"{c[s]} {s}" for s in STATUSES[1:] if c[s])
        line = (f"{label}: {c['runs']} runs, {c['finished']} finished"
                + (f" ({others})" if others else "")
                + f"; arrested {af['arrested']} = {number(af['fraction'], '.2f')} "
                  f"[{number(af['wilson95'][0], '.2f')}, {number(af['wilson95'][1], '.2f')}]"
                + f"; median t_c {number(g['survival']['t_c']['median'])}")
        if math.isfinite(g["t_c_spread"]["ratio"]):
            line += f"; t_c max/min {number(g['t_c_spread']['ratio'], '.3g')}"
        print(line)


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__,
                                     formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("directory", help="the ensemble directory, holding ensemble.csv")
    parser.add_argument("--out", help="where to write (default: the ensemble directory)")
    parser.add_argument("--no-figures", action="store_true", help="write the statistics only")
    parser.add_argument("--fig5-group", help="group label for fig5 (default: most arrests)")
    args = parser.parse_args(argv)
    source = os.path.join(args.directory, "ensemble.csv")
    table = read_ensemble(source)
    out = args.out or args.directory
    os.makedirs(out, exist_ok=True)
    stats = ensemble_stats(table)
    document = {"source": os.path.abspath(source), "runs": len(table), "survival_band": BAND,
                "groups": stats}
    written = [os.path.join(out, name) for name in ("stats.json", "stats.md", "stats.csv")]
    write_text(written[0], json.dumps(clean(document), indent=1, allow_nan=False) + "\n")
    write_text(written[1], markdown(stats))
    # The columns come from an empty group, so that a table without groups still has its header.
    columns = list(flat_row("", group_stats("", table.iloc[:0])).keys())
    rows = [flat_row(label, g) for label, g in stats.items()]
    write_text(written[2], pd.DataFrame(rows, columns=columns).to_csv(index=False))
    if not args.no_figures:
        written += figures(args.directory, out, table, stats, args.fig5_group)
    if not stats:
        print(f"{PROGRAM}: {source} has no runs", file=sys.stderr)
    print_summary(stats)
    for path in written:
        print("wrote", path)


if __name__ == "__main__":
    main()
