#!/usr/bin/env python3
"""Plot the fix nph/sphere parity curves written by tests/barostat/nph_sphere_parity_test.cpp.

Usage: python3 plot_stress_control_parity.py [CSV] [PNG]
(defaults: docs/figures/stress_control_parity.csv -> docs/figures/stress_control_parity.png).
Needs numpy and matplotlib (on Debian: /usr/bin/python3 with python3-matplotlib).
"""
import sys
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np

root = Path(__file__).resolve().parent.parent
csv = Path(sys.argv[1]) if len(sys.argv) > 1 else root / "docs/figures/stress_control_parity.csv"
png = Path(sys.argv[2]) if len(sys.argv) > 2 else csv.with_suffix(".png")

d = np.genfromtxt(csv, delimiter=",", names=True, skip_header=1)
t = d["t"]
fig, ax = plt.subplots(3, 1, figsize=(7, 9), sharex=True)

ax[0].plot(t, d["phi_l"], "k-", lw=2.5, alpha=0.4, label="LAMMPS fix nph/sphere")
ax[0].plot(t, d["phi_f"], "r--", lw=1.2, label="flowarrest")
ax[0].axhline(0.5, color="grey", lw=0.6, ls=":")
ax[0].set_ylabel(r"volume fraction $\phi$")
ax[0].legend(loc="lower right")
ax[0].set_title(r"compaction from $\phi = 0.05$: $N = 1000$, $\mu_s = 1$, $p_a = 10^{-4}$, "
                r"$\tau_a/p_a = 0.3$", fontsize=10)

for name, label in (("lx", "lx, ly, lz"), ("ly", None), ("lz", None), ("xy", "xy")):
    ax[1].plot(t, d[name + "_l"], "k-", lw=2.5, alpha=0.4)
    ax[1].plot(t, d[name + "_f"], "r--", lw=1.2)
    if label:
        ax[1].annotate(label, (t[len(t) // 2], d[name + "_f"][len(t) // 2]), fontsize=8,
                       xytext=(0, 6), textcoords="offset points")
ax[1].set_ylabel("cell matrix entries")

floor = 1e-16
ax[2].semilogy(t, np.maximum(d["rel_phi"], floor), "b-", lw=1, label=r"$|\Delta\phi|/\phi$")
ax[2].semilogy(t, np.maximum(d["rel_cell"], floor), "g-", lw=1,
               label=r"$\max|\Delta H| / \max|H|$")
ax[2].axhline(0.01, color="grey", lw=0.6, ls="--")
crossing = t[np.argmax((d["phi_l"] >= 0.5) | (d["phi_f"] >= 0.5))]
for a in ax:
    a.axvline(crossing, color="grey", lw=0.6, ls=":")
ax[2].text(crossing, 1e-3, r" $\phi = 0.5$", fontsize=8)
ax[2].set_ylabel("relative difference")
ax[2].set_xlabel(r"time $t$ ($\tau_0$)")
ax[2].legend(loc="upper left")
fig.tight_layout()
fig.savefig(png, dpi=120)
print("wrote", png)
