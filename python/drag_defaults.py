#!/usr/bin/python3
"""Tabulates the runs of examples/studies/drag_defaults.sh (see that script and
docs/stress_control.md) as two CSV tables on stdout:

compaction: per run, the largest drop of phi below its running maximum (0 for a monotonic
compaction), the time phi first reaches 0.55 and phi at the end.

shear: per run, whether and when it arrested (t_c), and over the late window (the second half of
a run that did not arrest) the means of: gamma_dot; phi; the per-sample contact mu; the mu of the
mean contact stress tensor (tau/p of the time-averaged tensor, which fluctuations do not bias);
the shares of the applied shear stress tau_a carried by the contacts (-pxy / tau_a), the drag
(drag_xy / tau_a), the kinetic stress (-kin_xy / tau_a; runs written before that column existed
show nan) and the rest, which is the cell's inertia: the cell equation W dL/dt = V (P_int - P_a)
- drag makes the four add up to 1 on average, and a flow whose rate still changes leaves the
rest W dL_xy/dt / (V tau_a); inertia_from_rate estimates that from the change of gamma_dot over
the window (L_xy ~ 2 gamma_dot in simple shear), as a check of the balance.
Column affine: 1 for runs with contact.affine_velocity = true.
"""
import glob
import json
import math
import os
import sys

import numpy as np


def load(run_dir):
    data = np.genfromtxt(os.path.join(run_dir, "timeseries.csv"), delimiter=",", names=True)
    with open(os.path.join(run_dir, "summary.json")) as f:
        summary = json.load(f)
    return data, summary


def affine(summary):
    return int(summary["config"]["contact"].get("affine_velocity", False))


def compaction_row(run_dir):
    data, summary = load(run_dir)
    phi, t = data["phi"], data["t"]
    reached = np.flatnonzero(phi >= 0.55)
    cell = summary["config"]["cell"]
    return [affine(summary), summary["config"]["system"]["seed"], cell["volumetric_drag"],
            float(np.max(np.maximum.accumulate(phi) - phi)),
            float(t[reached[0]]) if reached.size else math.nan, float(phi[-1])]


def mean_tensor_mu(data, rows):
    p = np.zeros((3, 3))
    names = {(0, 0): "pxx", (1, 1): "pyy", (2, 2): "pzz", (0, 1): "pxy", (0, 2): "pxz",
             (1, 2): "pyz"}
    for (a, b), name in names.items():
        p[a, b] = p[b, a] = data[name][rows].mean()
    pressure = np.trace(p) / 3
    s = p - pressure * np.eye(3)
    return math.sqrt(np.sum(s * s) / 2) / pressure


def shear_row(run_dir):
    data, summary = load(run_dir)
    config = summary["config"]
    tau_a = config["stress"]["p_a"] * config["stress"]["tau_ratio"]
    t = data["t"]
    arrested = summary["outcome"] == "arrested"
    t_c = summary["arrest"]["t_c"]
    row = [affine(summary), config["system"]["seed"], config["cell"]["shear_drag"],
           config["stress"]["tau_ratio"],
           summary["outcome"], t_c if t_c is not None else math.nan]
    late = t >= 0.5 * t[-1]
    if arrested or not late.any():
        return row + [math.nan] * 10
    contact = -data["pxy"][late].mean() / tau_a
    drag = data["drag_xy"][late].mean() / tau_a
    names = data.dtype.names
    kinetic = -data["kin_xy"][late].mean() / tau_a if "kin_xy" in names else math.nan
    t0, t1 = t[late][0], t[-1]
    span = min(300.0, (t1 - t0) / 4)
    rate_change = (data["gamma_dot"][t > t1 - span].mean()
                   - data["gamma_dot"][late & (t < t0 + span)].mean())
    cell_mass = config["system"]["n"] / config["cell"]["omega_g"] ** 2
    volume = (data["lx"] * data["ly"] * data["lz"])[late].mean()
    inertia = cell_mass * 2 * rate_change / (volume * (t1 - t0 - span) * tau_a)
    return row + [data["gamma_dot"][late].mean(), data["phi"][late].mean(),
                  data["mu"][late].mean(), mean_tensor_mu(data, late), contact, drag, kinetic,
                  1 - contact - drag - (0 if math.isnan(kinetic) else kinetic), inertia,
                  float(t0)]


def main():
    out = sys.argv[1]
    print("# compaction (shear drag 2e-3, tau_a/p_a = 0.2)")
    print("affine,seed,volumetric_drag,max_phi_drop,t_phi_0.55,phi_end")
    for run_dir in sorted(glob.glob(os.path.join(out, "*compaction_*"))):
        if not os.path.exists(os.path.join(run_dir, "summary.json")):
            continue
        print(",".join(f"{x:.4g}" for x in compaction_row(run_dir)))
    print("# shear (volumetric drag 2e-3); late window: t >= half of the run")
    print("affine,seed,shear_drag,tau_ratio,outcome,t_c,gamma_dot_late,phi_late,mu_late,"
          "mu_of_mean_stress,contact_share,drag_share,kinetic_share,rest_share,inertia_from_rate,"
          "late_from")
    for run_dir in sorted(glob.glob(os.path.join(out, "*shear_*"))):
        if not os.path.exists(os.path.join(run_dir, "summary.json")):
            continue
        print(",".join(x if isinstance(x, str) else f"{x:.4g}" for x in shear_row(run_dir)))


if __name__ == "__main__":
    main()
