#!/usr/bin/python3
"""The arrest study of docs/arrest.md, from its ensembles (examples/studies/arrest/run.sh).

For every run of the ensembles under RUNS_DIR (one subdirectory per friction, each with its
ensemble.csv) it reads the time series, rebuilds the integral of the cell's velocity gradient from
the rows' interval means l_*, and

- tabulates per (mu_s, shear drag, tau_a/p_a): runs, arrested by the net-strain criterion, by the
  paper's gamma_dot criterion, their arrest times (t_c, t_arrest, t_stop) and the state at arrest
  (transition.csv, transition.md);
- re-evaluates the net-strain criterion for a grid of windows and thresholds on the same
  histories (criterion_grid.csv): how many runs each setting calls arrested, how long after the
  strain stopped (t_arrest - t_stop), and false arrests (runs whose strain moves on by more than
  1e-3 after the criterion fired), and the delay after a common reference stop;
- for arrested runs without a shear drag, which cell mode carries the residual gamma_dot after the
  strain stopped (residual_modes.csv: the standard deviation of each component of L, the mean
  gamma_dot, rattler fraction, translational and rotational kinetic energy);
- tests, per friction and pair of shear drags, whether the drag changes the outcome at the same
  stress ratios (drag_effect.csv, drag_effect.md): the exact test conditional on each stress
  ratio's margins (a Fisher test stratified by tau_a/p_a), on the net-strain criterion's arrests;
- draws the arrest fraction against tau_a/p_a per drag, with 95% Clopper-Pearson intervals, and
  the back-dated arrest time against t_c (PNG).

Usage: /usr/bin/python3 python/arrest_study.py RUNS_DIR [--out DIR]
"""

import argparse
import math
import os
import sys
import tempfile

import numpy as np
import pandas as pd
from scipy import stats

L_COLUMNS = ["l_xx", "l_yy", "l_zz", "l_xy", "l_xz", "l_yz"]
WINDOWS = [500.0, 1000.0, 2000.0, 4000.0]
THRESHOLDS = [3e-9, 1e-8, 3e-8, 1e-7]
FALSE_ARREST_STRAIN = 1e-3
# The reference stop of a run: where its strain came within this of its value at t_max, if that
# was at least REFERENCE_QUIET before t_max.
REFERENCE_TOLERANCE = 2e-5
REFERENCE_QUIET = 2000.0


def write_atomically(path, write):
    directory = os.path.dirname(os.path.abspath(path))
    fd, tmp = tempfile.mkstemp(dir=directory, prefix=os.path.basename(path) + ".tmp.")
    os.close(fd)
    try:
        write(tmp)
        os.replace(tmp, path)
    except BaseException:
        if os.path.exists(tmp):
            os.remove(tmp)
        raise


def strain_history(ts):
    """Times and the six independent entries of int L dt at every row (L is upper triangular)."""
    t = ts["t"].to_numpy()
    rates = ts[L_COLUMNS].to_numpy(dtype=float)
    rates[0] = 0.0  # row 0 (t = 0) has no interval
    dt = np.diff(t, prepend=t[0])
    return t, np.cumsum(rates * dt[:, None], axis=0)


def shear_of(d):
    """gamma of a strain difference given as (xx, yy, zz, xy, xz, yz) of an upper-triangular
    tensor: sqrt(D_dev : D_dev / 2) of its symmetric part (off-diagonals halved)."""
    xx, yy, zz, xy, xz, yz = (d[..., k] for k in range(6))
    tr = xx + yy + zz
    dev2 = ((xx - tr / 3) ** 2 + (yy - tr / 3) ** 2 + (zz - tr / 3) ** 2
            + 2 * ((xy / 2) ** 2 + (xz / 2) ** 2 + (yz / 2) ** 2))
    return np.sqrt(dev2 / 2), np.abs(tr)


def net_arrest_time(t, integral, window, threshold):
    """The first row time whose window [t - W, t] has net shear and volumetric rates below the
    threshold (as measure/net_strain_arrest.cpp), or None."""
    base = np.searchsorted(t, t - window * (1 - 1e-9), side="right") - 1
    ok = base >= 0
    k = np.nonzero(ok)[0]
    if len(k) == 0:
        return None, None
    b = base[k]
    duration = t[k] - t[b]
    shear, vol = shear_of((integral[k] - integral[b]) / duration[:, None])
    hit = np.nonzero((shear < threshold) & (vol < threshold))[0]
    if len(hit) == 0:
        return None, None
    return t[k[hit[0]]], k[hit[0]]


def plateau_start(t, integral, end, tolerance):
    """The earliest row time from which the strain stays within tolerance of its value at row
    `end` (as measure/net_strain_arrest.cpp plateau_start)."""
    shear, vol = shear_of(integral[: end + 1] - integral[end])
    outside = np.nonzero(np.maximum(shear, vol) > tolerance)[0]
    return t[outside[-1] + 1] if len(outside) else t[0]


def load(runs_dir):
    frames = []
    for name in sorted(os.listdir(runs_dir)):
        csv = os.path.join(runs_dir, name, "ensemble.csv")
        if os.path.exists(csv):
            e = pd.read_csv(csv)
            e["ensemble"] = name
            e["path"] = [os.path.join(runs_dir, name, r) for r in e["run"]]
            frames.append(e)
    if not frames:
        sys.exit(f"arrest_study: no ensemble.csv under {runs_dir}")
    e = pd.concat(frames, ignore_index=True)
    return e[e["status"] == "finished"].reset_index(drop=True)


def paper_arrested(row):
    return not (isinstance(row["t_c"], float) and math.isnan(row["t_c"]))


def clopper_pearson(k, n, level=0.95):
    """The exact (Clopper-Pearson) interval of a binomial fraction k / n."""
    if n == 0:
        return math.nan, math.nan
    alpha = 1.0 - level
    low = 0.0 if k == 0 else stats.beta.ppf(alpha / 2, k, n - k + 1)
    high = 1.0 if k == n else stats.beta.ppf(1 - alpha / 2, k + 1, n - k)
    return float(low), float(high)


def stratified_exact_test(strata):
    """Two-sided exact test of one group's successes against another's, conditional on each
    stratum's margins. strata: (successes_a, runs_a, successes_b, runs_b) per stratum. Under the
    null hypothesis (the same success probability for both groups within each stratum) group a's
    successes in a stratum are hypergeometric given the stratum's totals; their sum over strata
    has the convolution of those distributions. The p-value sums the probabilities of the totals
    no more probable than the observed one (as Fisher's test; one stratum gives Fisher's p).
    Returns (observed total of a, its expectation, p)."""
    distribution = np.array([1.0])
    low = 0
    observed = expected = 0.0
    for k_a, n_a, k_b, n_b in strata:
        total, successes = n_a + n_b, k_a + k_b
        support = np.arange(max(0, successes - n_b), min(n_a, successes) + 1)
        pmf = stats.hypergeom.pmf(support, total, successes, n_a)
        distribution = np.convolve(distribution, pmf)
        low += int(support[0])
        observed += k_a
        expected += n_a * successes / total if total else 0.0
    p_observed = distribution[int(observed) - low]
    p = distribution[distribution <= p_observed * (1 + 1e-7)].sum()
    return observed, expected, float(min(1.0, p))


def drag_effect(e):
    rows = []
    for mu, g in e.groupby("mu_s"):
        drags = sorted(g["shear_drag"].unique())
        for i, a in enumerate(drags):
            for b in drags[i + 1:]:
                strata = []
                for _, s in g[g["shear_drag"].isin([a, b])].groupby("tau_ratio"):
                    ga, gb = s[s["shear_drag"] == a], s[s["shear_drag"] == b]
                    if len(ga) and len(gb):
                        strata.append((int((ga["outcome"] == "arrested").sum()), len(ga),
                                       int((gb["outcome"] == "arrested").sum()), len(gb)))
                observed, expected, p = stratified_exact_test(strata)
                rows.append({"mu_s": mu, "drag_a": a, "drag_b": b, "stress_ratios": len(strata),
                             "runs_a": sum(x[1] for x in strata),
                             "arrested_a": int(observed), "expected_a_if_no_effect": expected,
                             "runs_b": sum(x[3] for x in strata),
                             "arrested_b": sum(x[2] for x in strata), "p_exact": p})
    return pd.DataFrame(rows)


def transition_table(e):
    rows = []
    for (mu, drag, tau), g in e.groupby(["mu_s", "shear_drag", "tau_ratio"]):
        net = g[g["outcome"] == "arrested"]
        low, high = clopper_pearson(len(net), len(g))
        rows.append({
            "mu_s": mu, "shear_drag": drag, "tau_ratio": tau, "runs": len(g),
            "arrested_net": len(net), "fraction_low": low, "fraction_high": high,
            "arrested_paper": int(g["t_c"].notna().sum()),
            "flowing": int((g["outcome"] == "flowing").sum()),
            "undecided": int((g["outcome"] == "undecided").sum()),
            "t_stop_median": net["t_stop"].median(), "t_arrest_median": net["t_arrest"].median(),
            "t_c_median": g["t_c"].median(),
            "delay_t_c_minus_t_stop_median": (g["t_c"] - g["t_stop"]).median(),
            "phi": net["phi"].mean(), "z": net["z"].mean(), "a_c": net["a_c"].mean(),
            "a_n": net["a_n"].mean(), "a_t": net["a_t"].mean(), "mu": net["mu"].mean(),
            "t_max": g["t_max"].max(),
        })
    return pd.DataFrame(rows)


def criterion_grid(histories):
    """Each setting against one reference stop per run: where the strain came within
    REFERENCE_TOLERANCE of its value at the end of the run (t_max), for runs whose strain moved
    less than that over their last REFERENCE_QUIET tau0 (stopped by then). One block of rows per
    friction and one for all runs together (mu_s = "all")."""
    for h in histories:
        t, integral = h["t"], h["integral"]
        h["t_ref"] = plateau_start(t, integral, len(t) - 1, REFERENCE_TOLERANCE)
        h["stopped"] = h["t_ref"] <= t[-1] - REFERENCE_QUIET
    groups = [("all", histories)] + [
        (f"{mu:g}", [h for h in histories if h["mu_s"] == mu])
        for mu in sorted({h["mu_s"] for h in histories})]
    rows = []
    for label, group in groups:
        for window in WINDOWS:
            for threshold in THRESHOLDS:
                arrested, false, delays = 0, 0, []
                for h in group:
                    t, integral = h["t"], h["integral"]
                    t_a, k = net_arrest_time(t, integral, window, threshold)
                    if t_a is None:
                        continue
                    arrested += 1
                    later, _ = shear_of(integral[k:] - integral[k])
                    if later.max() > FALSE_ARREST_STRAIN:
                        false += 1
                        continue
                    if h["stopped"]:
                        delays.append(t_a - h["t_ref"])
                rows.append({"mu_s": label, "window": window, "threshold": threshold,
                             "runs": len(group),
                             "stopped_by_t_max": sum(h["stopped"] for h in group),
                             "arrested": arrested, "false_arrests": false,
                             "delay_median": float(np.median(delays)) if delays else math.nan,
                             "delay_max": float(np.max(delays)) if delays else math.nan})
    return pd.DataFrame(rows)


def residual_modes(e):
    rows = []
    for _, r in e[(e["shear_drag"] == 0) & (e["outcome"] == "arrested")].iterrows():
        ts = pd.read_csv(os.path.join(r["path"], "timeseries.csv"))
        late = ts[ts["t"] > r["t_stop"]]
        if len(late) < 10:
            continue
        row = {"run": r["run"], "mu_s": r["mu_s"], "tau_ratio": r["tau_ratio"],
               "t_stop": r["t_stop"], "rows": len(late),
               "gamma_dot_mean": late["gamma_dot"].mean()}
        for c in L_COLUMNS:
            row["std_" + c] = late[c].std()
        row["rattlers"] = late["rattlers"].mean()
        row["e_kin"] = late["e_kin"].mean()
        row["e_rot"] = late["e_rot"].mean()
        rows.append(row)
    return pd.DataFrame(rows)


def markdown_table(frame):
    def cell(v):
        if isinstance(v, float):
            return "" if math.isnan(v) else f"{v:.4g}"
        return str(v)
    lines = ["| " + " | ".join(frame.columns) + " |", "|" + " --- |" * len(frame.columns)]
    for _, r in frame.iterrows():
        lines.append("| " + " | ".join(cell(v) for v in r) + " |")
    return "\n".join(lines) + "\n"


def figures(table, e, out):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(1, 2, figsize=(10, 4))
    for ax, mu in zip(axes, sorted(table["mu_s"].unique())):
        for drag, g in table[table["mu_s"] == mu].groupby("shear_drag"):
            g = g.sort_values("tau_ratio")
            fraction = g["arrested_net"] / g["runs"]
            ax.errorbar(g["tau_ratio"], fraction,
                        yerr=[fraction - g["fraction_low"], g["fraction_high"] - fraction],
                        fmt="o-", capsize=3, label=f"shear drag {drag:g}, net-strain (95% CI)")
            ax.plot(g["tau_ratio"], g["arrested_paper"] / g["runs"], "x--",
                    label=f"shear drag {drag:g}, paper's t_c")
        ax.set_xlabel(r"$\tau_a/p_a$")
        ax.set_ylabel("fraction arrested by t_max")
        ax.set_title(f"$\\mu_s$ = {mu:g}, N = {int(e['n'].iloc[0])}")
        ax.set_ylim(-0.05, 1.05)
        ax.legend(fontsize=7)
    fig.tight_layout()
    write_atomically(os.path.join(out, "arrest_fraction.png"),
                     lambda p: fig.savefig(p, dpi=120, format="png"))
    plt.close(fig)

    both = e[e["t_c"].notna() & e["t_stop"].notna()]
    fig, ax = plt.subplots(figsize=(5, 4))
    for (mu, drag), g in both.groupby(["mu_s", "shear_drag"]):
        ax.plot(g["t_c"], g["t_stop"], "o", label=f"$\\mu_s$ = {mu:g}, shear drag {drag:g}")
    if len(both):
        hi = max(both["t_c"].max(), both["t_stop"].max())
        ax.plot([0, hi], [0, hi], "k:", lw=1)
    ax.set_xlabel("paper's $t_c$")
    ax.set_ylabel("back-dated $t_{stop}$")
    ax.legend(fontsize=7)
    fig.tight_layout()
    write_atomically(os.path.join(out, "t_stop_vs_t_c.png"),
                     lambda p: fig.savefig(p, dpi=120, format="png"))
    plt.close(fig)


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("runs_dir")
    parser.add_argument("--out", default=None)
    args = parser.parse_args()
    out = args.out or args.runs_dir
    os.makedirs(out, exist_ok=True)
    e = load(args.runs_dir)
    histories = []
    for _, r in e.iterrows():
        t, integral = strain_history(pd.read_csv(os.path.join(r["path"], "timeseries.csv")))
        histories.append({"t": t, "integral": integral, "mu_s": float(r["mu_s"])})
    table = transition_table(e)
    grid = criterion_grid(histories)
    modes = residual_modes(e)
    drag = drag_effect(e)
    for name, frame in [("transition", table), ("criterion_grid", grid),
                        ("residual_modes", modes), ("drag_effect", drag)]:
        write_atomically(os.path.join(out, name + ".csv"),
                         lambda p, f=frame: f.to_csv(p, index=False, float_format="%.6g"))
    for name, frame in [("transition", table), ("drag_effect", drag)]:
        write_atomically(os.path.join(out, name + ".md"),
                         lambda p, f=frame: open(p, "w").write(markdown_table(f)))
    e.drop(columns=["path"]).to_csv(os.path.join(out, "runs.csv"), index=False,
                                    float_format="%.8g")
    figures(table, e, out)
    print(table.to_string(index=False))
    print(grid.to_string(index=False))
    print(drag.to_string(index=False))


if __name__ == "__main__":
    main()
