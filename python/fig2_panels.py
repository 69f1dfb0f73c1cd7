#!/usr/bin/python3
"""The paper's Fig. 2 and Figs. 3-4 from a Fig. 2 scenario ensemble (examples/reproduction/fig2.sh).

Reads ENSEMBLE/ensemble.csv and each finished run's timeseries.csv, and writes per system size
N in ENSEMBLE/:
  fig2_n<N>.png      gamma_dot (with the threshold and each run's t_c), phi, z and mu against
                     log t, one curve per tau_a/p_a, as the paper's Fig. 2;
  fig34_n<N>.png     a_c*, a_n*, a_t* and their sum against log t, one panel per tau_a/p_a, as the
                     paper's Figs. 3-4;
and scenarios.md: one row per run (outcome, t_c, the back-dated t_arrest, phi, z, mu at arrest or
at the end of a flowing run).

Usage: /usr/bin/python3 python/fig2_panels.py ENSEMBLE
"""
import csv
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from study_output import number, show, write_atomically  # noqa: E402


def finished_runs(directory):
    path = os.path.join(directory, "ensemble.csv")
    if not os.path.exists(path):
        sys.exit(f"fig2_panels.py: no {path} (run the ensemble first)")
    with open(path) as f:
        rows = [r for r in csv.DictReader(f) if r["status"] == "finished"]
    if not rows:
        sys.exit(f"fig2_panels.py: no finished run in {path}")
    return rows


def timeseries(directory, run):
    data = np.genfromtxt(os.path.join(directory, run["run"], "timeseries.csv"), delimiter=",",
                         names=True)
    return np.atleast_1d(data)


def bulk_figure(directory, n, runs, out):
    fig, axes = plt.subplots(4, 1, sharex=True, figsize=(6.4, 8.4))
    for k, run in enumerate(sorted(runs, key=lambda r: float(r["tau_ratio"]))):
        ts = timeseries(directory, run)
        keep = ts["t"] > 0
        t = ts["t"][keep]
        color = f"C{k}"
        label = rf"$\tau_a/p_a$ = {float(run['tau_ratio']):g} ({run['outcome']})"
        g = ts["gamma_dot"][keep]
        axes[0].loglog(t, np.where(g > 0, g, np.nan), color=color, lw=0.7, label=label)
        axes[1].semilogx(t, ts["phi"][keep], color=color, lw=0.7)
        axes[2].semilogx(t, ts["z"][keep], color=color, lw=0.7)
        mu = np.where(ts["z"] >= 0.5, ts["mu"], np.nan)[keep]
        axes[3].semilogx(t, mu, color=color, lw=0.7)
        axes[3].axhline(float(run["tau_ratio"]), color=color, ls=":", lw=0.8)
        t_c = number(run["t_c"])
        if t_c is not None:
            for ax in axes:
                ax.axvline(t_c, color=color, ls="--", lw=0.8)
    axes[0].axhline(1e-9, color="0.4", ls="--", lw=0.8)
    axes[0].set_ylabel(r"$\dot\gamma$ ($\tau_0^{-1}$)")
    axes[0].legend(fontsize=7, loc="lower left")
    axes[1].set_ylabel(r"$\phi$")
    axes[2].set_ylabel("z")
    axes[3].set_ylabel(r"$\mu$ (z $\geq$ 0.5)")
    axes[3].set_ylim(0.0, 0.6)
    axes[3].set_xlabel(r"$t$ ($\tau_0$)")
    axes[0].set_title(rf"N = {n}, $\mu_s$ = {float(runs[0]['mu_s']):g}, seed {runs[0]['seed']}; "
                      r"dashed: $t_c$", fontsize=9)
    fig.tight_layout()
    fig.savefig(out, dpi=130)
    plt.close(fig)


def fabric_figure(directory, n, runs, out):
    runs = sorted(runs, key=lambda r: float(r["tau_ratio"]))
    fig, axes = plt.subplots(len(runs), 1, sharex=True, figsize=(6.4, 2.6 * len(runs)),
                             squeeze=False)
    for ax, run in zip(axes[:, 0], runs):
        ts = timeseries(directory, run)
        keep = (ts["t"] > 0) & np.isfinite(ts["a_star_sum"]) & (ts["z"] >= 1.0)
        t = ts["t"][keep]
        for name, label in [("a_c_star", r"$a_c^*$"), ("a_n_star", r"$a_n^*$"),
                            ("a_t_star", r"$a_t^*$")]:
            ax.semilogx(t, ts[name][keep], lw=0.7, label=label)
        ax.semilogx(t, ts["a_star_sum"][keep], color="k", lw=0.9, label=r"$\sum a^*$")
        ax.axhline(1.0, color="0.5", ls=":", lw=0.8)
        ax.axhline(0.5, color="0.7", ls=":", lw=0.8)
        t_c = number(run["t_c"])
        if t_c is not None:
            ax.axvline(t_c, color="C3", ls="--", lw=0.8)
        ax.set_ylim(-0.3, 1.8)
        ax.set_ylabel("scaled anisotropy")
        ax.set_title(rf"N = {n}, $\mu_s$ = {float(run['mu_s']):g}, "
                     rf"$\tau_a/p_a$ = {float(run['tau_ratio']):g}: {run['outcome']}"
                     + (f", $t_c$ = {t_c:g}" if t_c is not None else ""), fontsize=9)
    axes[0, 0].legend(fontsize=7, ncol=4, loc="upper left")
    axes[-1, 0].set_xlabel(r"$t$ ($\tau_0$)")
    fig.tight_layout()
    fig.savefig(out, dpi=130)
    plt.close(fig)


def main():
    if len(sys.argv) != 2:
        sys.exit(__doc__)
    directory = sys.argv[1]
    runs = finished_runs(directory)
    lines = ["| N | mu_s | tau_a/p_a | seed | outcome | t_c | t_arrest | t_end | values at | phi | z "
             "| mu | a_c | a_n | a_t |",
             "| --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- "
             "| --- |"]
    for n in sorted({int(r["n"]) for r in runs}):
        group = [r for r in runs if int(r["n"]) == n]
        bulk_figure(directory, n, group, os.path.join(directory, f"fig2_n{n}.png"))
        fabric_figure(directory, n, group, os.path.join(directory, f"fig34_n{n}.png"))
        for r in sorted(group, key=lambda r: float(r["tau_ratio"])):
            lines.append(f"| {n} | {float(r['mu_s']):g} | {float(r['tau_ratio']):g} | {r['seed']} "
                         f"| {r['outcome']} | {show(r['t_c'], 5)} | {show(r['t_arrest'], 5)} "
                         f"| {show(r['t_end'], 5)} | {r['values_at']} | {show(r['phi'])} "
                         f"| {show(r['z'])} | {show(r['mu'])} | {show(r['a_c'], 3)} "
                         f"| {show(r['a_n'], 3)} | {show(r['a_t'], 3)} |")
    write_atomically(os.path.join(directory, "scenarios.md"), "\n".join(lines) + "\n")
    print("\n".join(lines))


if __name__ == "__main__":
    main()
