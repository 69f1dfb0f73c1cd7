#!/usr/bin/python3
"""Figures of one flowarrest run directory (``flowarrest plot DIR`` runs this script).

Writes, in DIR:
  fig2_bulk.png      gamma_dot (with the arrest threshold and t_c), phi, z and mu against log t,
                     as the panels of the paper's Fig. 2;
  fig34_fabric.png   a_c*, a_n*, a_t* and their sum against t, as the paper's Figs. 3-4;
  force_network.png  the contact forces of a snapshot in a slab through the shear plane, as the
                     paper's Fig. 1b-c (from snapshots/contacts.STEP.dump).

Needs numpy and matplotlib (Debian: python3-numpy, python3-matplotlib; /usr/bin/python3).
"""
import argparse
import glob
import json
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
from matplotlib.collections import LineCollection  # noqa: E402


def read_timeseries(path):
    data = np.genfromtxt(path, delimiter=",", names=True)
    if data.size == 0:
        sys.exit(f"plot_run.py: {path} has no rows")
    return np.atleast_1d(data)


def read_summary(directory):
    path = os.path.join(directory, "summary.json")
    if not os.path.exists(path):
        return {}
    with open(path) as f:
        return json.load(f)


def run_label(summary):
    c = summary.get("config", {})
    parts = []
    if "particles" in summary:
        parts.append(f"N = {summary['particles']}")
    if "contact" in c:
        parts.append(f"$\\mu_s$ = {c['contact']['mu_s']:g}")
    stress = c.get("stress", {})
    if stress.get("applied") is None and "tau_ratio" in stress:
        parts.append(f"$\\tau_a/p_a$ = {stress['tau_ratio']:g}")
    if "outcome" in summary:
        parts.append(summary["outcome"])
    return ", ".join(parts)


def mark_arrest(ax, t_c):
    if t_c is not None:
        ax.axvline(t_c, color="C3", ls="--", lw=1)


def figure_bulk(ts, summary, out):
    t = ts["t"]
    keep = t > 0
    arrest = summary.get("arrest", {})
    t_c = arrest.get("t_c")
    threshold = arrest.get("threshold", 1e-9)
    fig, axes = plt.subplots(4, 1, sharex=True, figsize=(6.4, 8.4))
    ax = axes[0]
    g = ts["gamma_dot"][keep]
    ax.loglog(t[keep], np.where(g > 0, g, np.nan), color="k", lw=0.8)
    ax.axhline(threshold, color="C3", ls="--", lw=1, label=f"threshold {threshold:g}")
    mark_arrest(ax, t_c)
    ax.set_ylabel(r"$\dot\gamma$ ($\tau_0^{-1}$)")
    ax.legend(loc="lower left", fontsize=8)
    axes[1].semilogx(t[keep], ts["phi"][keep], color="k", lw=0.8)
    axes[1].set_ylabel(r"$\phi$")
    axes[2].semilogx(t[keep], ts["z"][keep], color="k", lw=0.8, label="z")
    axes[2].semilogx(t[keep], ts["z_nr"][keep], color="0.6", lw=0.8, label="z without rattlers")
    axes[2].set_ylabel("z")
    axes[2].legend(loc="lower right", fontsize=8)
    # mu of a gas with a handful of contacts is noise: drawn from z >= 0.5 on.
    mu = np.where(ts["z"] >= 0.5, ts["mu"], np.nan)
    axes[3].semilogx(t[keep], mu[keep], color="k", lw=0.8, label=r"$\mu$ (contacts, z $\geq$ 0.5)")
    stress = summary.get("config", {}).get("stress", {})
    if stress.get("applied") is None and "tau_ratio" in stress:
        axes[3].axhline(stress["tau_ratio"], color="C0", ls=":", lw=1, label=r"$\tau_a/p_a$")
    axes[3].set_ylabel(r"$\mu$")
    # A dilute gas has few contacts and a meaningless mu; show the range of a dense packing.
    axes[3].set_ylim(0.0, max(0.6, 2.0 * float(stress.get("tau_ratio", 0.0) or 0.0)))
    axes[3].legend(loc="lower right", fontsize=8)
    axes[3].set_xlabel(r"$t$ ($\tau_0$)")
    for a in axes[1:]:
        mark_arrest(a, t_c)
    title = run_label(summary)
    if t_c is not None:
        title += f", $t_c$ = {t_c:g}"
    axes[0].set_title(title, fontsize=9)
    fig.tight_layout()
    fig.savefig(out, dpi=130)
    plt.close(fig)


def figure_fabric(ts, summary, out):
    t = ts["t"]
    # The anisotropies of a few contacts are noise: from z >= 1 on (as the bulk panels show).
    keep = (t > 0) & np.isfinite(ts["a_star_sum"]) & (ts["z"] >= 1.0)
    t_c = summary.get("arrest", {}).get("t_c")
    fig, ax = plt.subplots(figsize=(6.4, 4.0))
    ax.semilogx(t[keep], ts["a_c_star"][keep], lw=0.8, label=r"$a_c^*$")
    ax.semilogx(t[keep], ts["a_n_star"][keep], lw=0.8, label=r"$a_n^*$")
    ax.semilogx(t[keep], ts["a_t_star"][keep], lw=0.8, label=r"$a_t^*$")
    ax.semilogx(t[keep], ts["a_star_sum"][keep], color="k", lw=1.0, label=r"$\sum a^*$")
    ax.axhline(1.0, color="0.5", ls=":", lw=1)
    mark_arrest(ax, t_c)
    ax.set_xlabel(r"$t$ ($\tau_0$)")
    ax.set_ylabel("scaled anisotropy")
    ax.set_ylim(-0.5, 2.0)
    ax.legend(fontsize=8, ncol=4, loc="upper left")
    ax.set_title(run_label(summary), fontsize=9)
    fig.tight_layout()
    fig.savefig(out, dpi=130)
    plt.close(fig)


def read_dump(path):
    """One frame of a flowarrest (LAMMPS-style) dump: (timestep, bounds rows, columns, data)."""
    with open(path) as f:
        lines = f.read().splitlines()
    step = int(lines[1])
    bounds = [list(map(float, lines[5 + k].split())) for k in range(3)]
    columns = lines[8].split()[2:]
    rows = np.loadtxt(lines[9:], ndmin=2) if len(lines) > 9 else np.zeros((0, len(columns)))
    return step, bounds, columns, rows


def cell_xy(bounds):
    """Origin, lx, ly, xy of the cell from the triclinic bounds."""
    (xlo_b, xhi_b, xy), (ylo_b, yhi_b, xz), (zlo, zhi, yz) = bounds
    xlo = xlo_b - min(0.0, xy, xz, xy + xz)
    xhi = xhi_b - max(0.0, xy, xz, xy + xz)
    ylo = ylo_b - min(0.0, yz)
    yhi = yhi_b - max(0.0, yz)
    return xlo, ylo, zlo, xhi - xlo, yhi - ylo, zhi - zlo, xy


def draw_network(ax, contacts_path, slab=2.0):
    step, bounds, columns, rows = read_dump(contacts_path)
    col = {c: k for k, c in enumerate(columns)}
    xlo, ylo, zlo, lx, ly, lz, xy = cell_xy(bounds)
    outline = np.array([[xlo, ylo], [xlo + lx, ylo], [xlo + lx + xy, ylo + ly], [xlo + xy, ylo + ly],
                        [xlo, ylo]])
    ax.plot(outline[:, 0], outline[:, 1], color="0.6", lw=0.8)
    ax.set_aspect("equal")
    ax.set_xticks([])
    ax.set_yticks([])
    if rows.shape[0] == 0:
        ax.set_title(f"step {step}: no contacts", fontsize=9)
        return None
    z_mid = zlo + 0.5 * lz
    z1 = rows[:, col["z1"]]
    z2 = z1 - rows[:, col["bz"]]
    inside = (np.abs(z1 - z_mid) < slab / 2) | (np.abs(z2 - z_mid) < slab / 2)
    fn = rows[inside, col["fn"]]
    x1, y1 = rows[inside, col["x1"]], rows[inside, col["y1"]]
    x2, y2 = x1 - rows[inside, col["bx"]], y1 - rows[inside, col["by"]]
    segments = np.stack([np.stack([x1, y1], 1), np.stack([x2, y2], 1)], 1)
    mean = np.mean(np.abs(rows[:, col["fn"]])) or 1.0
    widths = 0.3 + 2.5 * np.clip(fn / mean, 0, 4) / 4 * 2
    lines = LineCollection(segments, linewidths=widths, cmap="viridis_r",
                           norm=plt.Normalize(0, 3 * mean))
    lines.set_array(fn)
    ax.add_collection(lines)
    ax.set_title(f"step {step}: {rows.shape[0]} contacts, slab |z - z_mid| < {slab / 2:g}", fontsize=9)
    return lines


def figure_network(directory, summary, out, snapshot):
    files = sorted(glob.glob(os.path.join(directory, "snapshots", "contacts.*.dump")))
    if not files:
        print("plot_run.py: no contact snapshots; force_network.png not drawn", file=sys.stderr)
        return False
    if snapshot is not None:
        wanted = [f for f in files if int(f.rsplit(".", 2)[-2]) == int(snapshot)]
        if not wanted:
            sys.exit(f"plot_run.py: no snapshot at step {snapshot}")
        chosen = wanted
    else:
        # Early (the first snapshot of a packing: z >= 1) and late, as Fig. 1b-c.
        particles = int(summary.get("particles", 0)) or None
        early = None
        for f in files[:-1]:
            with open(f) as handle:
                handle.readline(), handle.readline(), handle.readline()
                entries = int(handle.readline())
            if particles and 2 * entries >= particles:
                early = f
                break
        chosen = [early, files[-1]] if early else [files[-1]]
    fig, axes = plt.subplots(1, len(chosen), figsize=(5.0 * len(chosen) + 1.2, 4.6), squeeze=False,
                             constrained_layout=True)
    lines = None
    for ax, path in zip(axes[0], chosen):
        lines = draw_network(ax, path) or lines
    if lines is not None:
        fig.colorbar(lines, ax=axes[0].tolist(), shrink=0.9, label=r"normal force $f^n$ ($k_n d$)")
    fig.suptitle("force network " + run_label(summary), fontsize=9)
    fig.savefig(out, dpi=130)
    plt.close(fig)
    return True


def main():
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("directory")
    parser.add_argument("--snapshot", help="step of the snapshot for force_network.png")
    args = parser.parse_args()
    ts_path = os.path.join(args.directory, "timeseries.csv")
    if not os.path.exists(ts_path):
        sys.exit(f"plot_run.py: {ts_path} not found")
    ts = read_timeseries(ts_path)
    summary = read_summary(args.directory)
    written = []
    for name, draw in (("fig2_bulk.png", figure_bulk), ("fig34_fabric.png", figure_fabric)):
        path = os.path.join(args.directory, name)
        draw(ts, summary, path)
        written.append(path)
    path = os.path.join(args.directory, "force_network.png")
    if figure_network(args.directory, summary, path, args.snapshot):
        written.append(path)
    for path in written:
        print("wrote", path)


if __name__ == "__main__":
    main()
