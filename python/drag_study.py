#!/usr/bin/python3
"""Tabulates the runs of examples/studies/drag_study.sh as CSV on stdout (see that script)."""
import glob
import os
import re
import sys

import numpy as np


def summarise(run_dir):
    config = open(os.path.join(run_dir, "config.toml")).read()

    def key(name):
        return float(re.search(name + r" = ([0-9.e+-]+)", config).group(1))

    data = np.genfromtxt(os.path.join(run_dir, "timeseries.csv"), delimiter=",", names=True)
    t, phi = data["t"], data["phi"]
    reached = np.flatnonzero(phi >= 0.55)
    late = t > 2000
    ratio = key("tau_ratio")
    return [key("volumetric_drag"), key("shear_drag"), ratio,
            float(np.max(np.maximum.accumulate(phi) - phi)),
            float(t[reached[0]]) if reached.size else float("nan"),
            float(phi[late].mean()), float(data["mu"][late].mean()),
            float(data["mu"][late].mean() / ratio - 1),
            float(data["drag_xy"][late].mean()), float(data["gamma_dot"][late].mean())]


def main():
    out = sys.argv[1]
    print("volumetric_drag,shear_drag,tau_ratio,max_phi_drop,t_phi_0.55,phi_late,mu_late,"
          "mu_late_over_tau_ratio_minus_1,drag_xy_late,gamma_dot_late")
    for run_dir in sorted(glob.glob(os.path.join(out, "v*_s*_t*"))):
        print(",".join(f"{x:.4g}" for x in summarise(run_dir)))


if __name__ == "__main__":
    main()
