"""Tests of python/ensemble_stats.py on small synthetic ensembles.

Run from the repository root: /usr/bin/python3 -m unittest discover -s python/tests -v
Every expected value is computed here from its textbook formula (sums of squares, ranks, the
product-limit, Greenwood, the Wilson score), not by the library calls the script makes. Each
ensemble also holds runs that must be left out (flowing, failed, pending), so that a statistic
that took them in would fail.
"""
import contextlib
import csv
import io
import json
import math
import os
import shutil
import statistics
import subprocess
import sys
import tempfile
import unittest

import numpy as np

PYTHON_DIR = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
sys.path.insert(0, PYTHON_DIR)
import ensemble_stats  # noqa: E402

SCRIPT = os.path.join(PYTHON_DIR, "ensemble_stats.py")
COLUMNS = ["run", "index", "group", "seed", "n", "mu_s", "tau_ratio", "p_a", "shear_drag",
           "volumetric_drag", "criterion", "status", "outcome", "t_c", "t_arrest", "t_stop",
           "t_max", "t_end", "values_at", "phi", "z", "z_nr", "mu", "a_c", "a_n", "a_t",
           "a_star_sum", "coax_c", "coax_n", "coax_t", "wall_seconds", "ns_per_particle_step",
           "error"]
Z95 = statistics.NormalDist().inv_cdf(0.975)


def run_row(group="mu_s=1,tau_ratio=0.3", seed=0, status="finished", outcome="arrested", **fields):
    """One ensemble.csv row; the state columns are filled for finished runs unless given."""
    row = {"run": f"{group}/seed={seed:04d}", "index": seed, "group": group, "seed": seed,
           "n": 1000, "mu_s": 1.0, "tau_ratio": 0.3, "p_a": 1e-4, "shear_drag": 2e-3,
           "volumetric_drag": 2e-3, "criterion": "gamma_dot", "status": status,
           "outcome": outcome if status == "finished" else ("failed" if status == "failed" else ""),
           "t_max": 1e5}
    if status == "finished":
        row.update(values_at="arrest" if outcome == "arrested" else "late", phi=0.58, z=3.6,
                   z_nr=4.3, mu=0.3, a_c=0.2, a_n=0.5, a_t=0.1, a_star_sum=1.0, t_end=1e5)
    row.update(fields)
    return row


def write_ensemble(directory, rows, columns=COLUMNS):
    with open(os.path.join(directory, "ensemble.csv"), "w", newline="") as f:
        writer = csv.writer(f)
        writer.writerow(columns)
        for row in rows:
            writer.writerow(["" if row.get(c) is None else repr(row[c]) if isinstance(row[c], float)
                             else row[c] for c in columns])


def write_timeseries(directory, run, t_c, seed):
    """A tiny time series: gamma_dot decays through 1e-9 at t_c; the fabric relaxes."""
    path = os.path.join(directory, run)
    os.makedirs(path, exist_ok=True)
    t = np.concatenate([[0.0], np.geomspace(1.0, 3.0 * t_c, 40)])
    with np.errstate(divide="ignore"):
        gamma_dot = np.where(t > 0, 1e-3 * (t / t_c) ** -3 * 1e-6, np.nan)
    z = np.where(t > 0, 3.6, 0.0)
    with open(os.path.join(path, "timeseries.csv"), "w") as f:
        f.write("t,step,gamma_dot,phi,z,z_nr,mu,a_c,a_n,a_t,a_c_star,a_n_star,a_t_star,a_star_sum\n")
        for k in range(t.size):
            a_c = 0.2 + 0.01 * seed * math.exp(-t[k] / t_c)
            f.write(f"{t[k]},{k},{gamma_dot[k]},0.58,{z[k]},4.3,0.3,{a_c},0.5,0.1,"
                    f"{a_c / 0.75},{0.5 / 0.75},{0.1 / 0.5},1.0\n")


class EnsembleTest(unittest.TestCase):
    def setUp(self):
        self.dir = tempfile.mkdtemp(prefix="ensemble_stats_test_")
        self.addCleanup(shutil.rmtree, self.dir)

    def analyse(self, rows, *options):
        """Writes the ensemble, runs the script in-process, returns stats.json's groups."""
        write_ensemble(self.dir, rows)
        with contextlib.redirect_stdout(io.StringIO()), contextlib.redirect_stderr(io.StringIO()):
            ensemble_stats.main([self.dir, "--no-figures", *options])
        with open(os.path.join(self.dir, "stats.json")) as f:
            return json.load(f)["groups"]


# Runs a statistic of the state at arrest must ignore: late-time values, a failed and a pending run.
def spoilers(group):
    return [run_row(group, 90, outcome="flowing", a_c=0.9, a_n=0.9, phi=0.5, t_c=5.0),
            run_row(group, 91, status="failed", a_c=0.5, a_n=2.0, phi=0.7, t_c=7.0),
            run_row(group, 92, status="pending")]


class LinearFitTest(EnsembleTest):
    def test_slope_and_stderr_match_the_sums_of_squares(self):
        a_c = np.array([0.10, 0.15, 0.20, 0.25, 0.30, 0.35])
        residual = np.array([0.004, -0.006, 0.002, 0.005, -0.003, -0.001])
        a_n = 0.7 - 0.6 * a_c + residual
        rows = [run_row("g", k, a_c=float(x), a_n=float(y), t_c=100.0 * (k + 1))
                for k, (x, y) in enumerate(zip(a_c, a_n))] + spoilers("g")
        fit = self.analyse(rows)["g"]["fit_a_n_vs_a_c"]
        sxx = np.sum((a_c - a_c.mean()) ** 2)
        sxy = np.sum((a_c - a_c.mean()) * (a_n - a_n.mean()))
        syy = np.sum((a_n - a_n.mean()) ** 2)
        slope = sxy / sxx
        intercept = a_n.mean() - slope * a_c.mean()
        sse = np.sum((a_n - intercept - slope * a_c) ** 2)
        self.assertEqual(fit["n"], 6)
        self.assertAlmostEqual(fit["slope"], slope, places=12)
        self.assertAlmostEqual(fit["slope_stderr"], math.sqrt(sse / (6 - 2) / sxx), places=12)
        self.assertAlmostEqual(fit["intercept"], intercept, places=12)
        self.assertAlmostEqual(fit["r"], sxy / math.sqrt(sxx * syy), places=12)
        self.assertLess(abs(fit["slope"] + 0.6), 0.05)  # the residuals are small

    def test_fewer_than_three_points_give_no_fit(self):
        rows = [run_row("g", 0, a_c=0.1, a_n=0.6, t_c=10.0),
                run_row("g", 1, a_c=0.2, a_n=0.5, t_c=20.0)] + spoilers("g")
        g = self.analyse(rows)["g"]
        self.assertIsNone(g["fit_a_n_vs_a_c"])
        corr = g["correlations"]["t_c_vs_a_c"]
        self.assertEqual(corr["n"], 2)
        self.assertIsNone(corr["pearson"]["r"])  # 2 points: r = +-1 says nothing


class CorrelationTest(EnsembleTest):
    def test_pearson_and_spearman_by_their_formulas(self):
        a_c = np.array([0.1, 0.2, 0.3, 0.4, 0.5])
        t_c = np.array([100.0, 300.0, 200.0, 600.0, 500.0])
        rows = [run_row("g", k, a_c=float(x), t_c=float(t), t_stop=float(t) / 2)
                for k, (x, t) in enumerate(zip(a_c, t_c))] + spoilers("g")
        corr = self.analyse(rows)["g"]["correlations"]
        dx, dt = a_c - a_c.mean(), t_c - t_c.mean()
        r = np.sum(dx * dt) / math.sqrt(np.sum(dx ** 2) * np.sum(dt ** 2))
        self.assertEqual(corr["t_c_vs_a_c"]["n"], 5)
        self.assertAlmostEqual(corr["t_c_vs_a_c"]["pearson"]["r"], r, places=12)
        # Two-sided p of r from Student's t with n - 2 degrees of freedom, for n = 5 (3 dof):
        # the t distribution with 3 dof has a closed-form cdf.
        t = r * math.sqrt(3 / (1 - r * r))
        cdf = 0.5 + (math.atan(t / math.sqrt(3)) + (t / math.sqrt(3)) / (1 + t * t / 3)) / math.pi
        self.assertAlmostEqual(corr["t_c_vs_a_c"]["pearson"]["p"], 2 * (1 - cdf), places=10)
        # Ranks of t_c: 1, 3, 2, 5, 4; rho = 1 - 6 sum d^2 / (n (n^2 - 1)) = 0.8.
        self.assertAlmostEqual(corr["t_c_vs_a_c"]["spearman"]["r"], 1 - 6 * 4 / (5 * 24), places=12)
        # t_stop is t_c / 2: the same correlations.
        self.assertAlmostEqual(corr["t_stop_vs_a_c"]["pearson"]["r"], r, places=12)

    def test_monotone_nonlinear_data_have_spearman_one(self):
        a_c = np.array([0.10, 0.12, 0.15, 0.21, 0.30, 0.42])
        rows = [run_row("g", k, a_c=float(x), t_c=float(10 ** (1 + 10 * x)))
                for k, x in enumerate(a_c)] + spoilers("g")
        corr = self.analyse(rows)["g"]["correlations"]["t_c_vs_a_c"]
        self.assertEqual(corr["spearman"]["r"], 1.0)
        self.assertLess(corr["pearson"]["r"], 0.95)  # not a line


class SurvivalTest(EnsembleTest):
    def km_rows(self):
        """Times 1..5 with events 1, 0, 1, 1, 0 for t_c; t_stop = t_c / 2 for the arrested runs."""
        return [run_row("g", 0, t_c=1.0, t_stop=0.5, t_end=1.5),
                run_row("g", 1, outcome="flowing", t_end=2.0),
                run_row("g", 2, t_c=3.0, t_stop=1.5, t_end=3.5),
                run_row("g", 3, t_c=4.0, t_stop=2.0, t_end=4.5),
                run_row("g", 4, outcome="undecided", t_end=5.0),
                run_row("g", 5, status="pending"), run_row("g", 6, status="failed", t_c=0.1)]

    def test_product_limit_with_censored_runs(self):
        s = self.analyse(self.km_rows())["g"]["survival"]["t_c"]
        # At risk / arrests: t = 1: 5 / 1; t = 3: 3 / 1 (2 censored); t = 4: 2 / 1.
        at_risk, events = np.array([5, 3, 2]), np.array([1, 1, 1])
        expected = np.cumprod(1 - events / at_risk)
        np.testing.assert_allclose(expected, [4 / 5, 4 / 5 * 2 / 3, 4 / 5 * 2 / 3 / 2])
        self.assertEqual(s["times"], [1.0, 3.0, 4.0])
        np.testing.assert_allclose(s["survival"], expected, rtol=1e-12)
        self.assertEqual((s["n"], s["events"], s["censored"]), (5, 3, 2))
        # S first falls below 0.5 at t = 4.
        self.assertEqual(s["median"], 4.0)
        self.assertLessEqual(s["median_ci"][0], 4.0)
        # The pointwise log(-log) band from Greenwood's variance.
        greenwood = expected * np.sqrt(np.cumsum(events / (at_risk * (at_risk - events))))
        w = Z95 * greenwood / (expected * np.abs(np.log(expected)))
        np.testing.assert_allclose(s["lower"], expected ** np.exp(w), rtol=1e-10)
        np.testing.assert_allclose(s["upper"], expected ** np.exp(-w), rtol=1e-10)
        self.assertTrue(all(lo < x < hi for lo, x, hi in zip(s["lower"], expected, s["upper"])))

    def test_a_censoring_at_an_arrest_time_stays_at_risk(self):
        # t_stop: arrests at 0.5, 1.5, 2; the flowing run is censored at 2 too, and is counted at
        # risk at 2 (censorings after events at a tie): 4/5, then *3/4, then *2/3.
        s = self.analyse(self.km_rows())["g"]["survival"]["t_stop"]
        self.assertEqual(s["times"], [0.5, 1.5, 2.0])
        np.testing.assert_allclose(s["survival"], [4 / 5, 3 / 5, 2 / 5], rtol=1e-12)
        self.assertEqual(s["median"], 2.0)

    def test_arrested_without_t_c_is_censored_for_the_t_c_curve(self):
        rows = [run_row("g", 0, t_c=3.0, t_stop=1.0, t_end=3.5),
                run_row("g", 1, criterion="net_strain", t_c=None, t_stop=2.0, t_end=7.0),
                run_row("g", 2, t_c=5.0, t_stop=4.0, t_end=5.5)] + spoilers("g")[1:]
        g = self.analyse(rows)["g"]
        self.assertEqual(g["counts"]["arrested"], 3)
        self.assertEqual(g["counts"]["censored"], 0)
        t_c = g["survival"]["t_c"]
        self.assertEqual((t_c["events"], t_c["censored"]), (2, 1))
        self.assertEqual(t_c["times"], [3.0, 5.0])
        np.testing.assert_allclose(t_c["survival"], [2 / 3, 1 / 3], rtol=1e-12)
        t_stop = g["survival"]["t_stop"]
        self.assertEqual(t_stop["times"], [1.0, 2.0, 4.0])
        np.testing.assert_allclose(t_stop["survival"], [2 / 3, 1 / 3, 0.0], atol=1e-12)
        self.assertIsNone(t_stop["lower"][-1])  # the band is undefined where S = 0
        self.assertEqual(g["t_c_spread"]["n"], 2)
        self.assertAlmostEqual(g["t_c_spread"]["ratio"], 5 / 3, places=12)

    def test_no_median_when_survival_stays_above_half(self):
        rows = [run_row("g", 0, t_c=2.0, t_end=2.5)] + [
            run_row("g", k, outcome="flowing", t_end=10.0) for k in (1, 2, 3)]
        s = self.analyse(rows)["g"]["survival"]["t_c"]
        np.testing.assert_allclose(s["survival"], [3 / 4])
        self.assertIsNone(s["median"])


class CountsTest(EnsembleTest):
    def test_wilson_interval_and_counts(self):
        rows = ([run_row("g", k, t_c=100.0 + k) for k in range(3)]
                + [run_row("g", k, outcome="flowing") for k in range(3, 10)]
                + [run_row("g", 10, status="pending"), run_row("g", 11, status="pending"),
                   run_row("g", 12, status="failed"), run_row("g", 13, status="running")])
        g = self.analyse(rows)["g"]
        c = g["counts"]
        self.assertEqual((c["runs"], c["finished"], c["pending"], c["failed"], c["running"]),
                         (14, 10, 2, 1, 1))
        self.assertEqual((c["arrested"], c["flowing"], c["undecided"], c["censored"]), (3, 7, 0, 7))
        k, n = 3, 10
        p = k / n
        centre = (p + Z95 ** 2 / (2 * n)) / (1 + Z95 ** 2 / n)
        half = Z95 * math.sqrt(p * (1 - p) / n + Z95 ** 2 / (4 * n * n)) / (1 + Z95 ** 2 / n)
        af = g["arrest_fraction"]
        self.assertEqual(af["fraction"], 0.3)
        self.assertAlmostEqual(af["wilson95"][0], centre - half, places=12)
        self.assertAlmostEqual(af["wilson95"][1], centre + half, places=12)

    def test_state_at_arrest_mean_std_se(self):
        phi = np.array([0.58, 0.585, 0.59, 0.583])
        rows = [run_row("g", k, phi=float(x), t_c=10.0 * (k + 1)) for k, x in enumerate(phi)]
        rows += spoilers("g")
        d = self.analyse(rows)["g"]["at_arrest"]["phi"]
        std = math.sqrt(np.sum((phi - phi.mean()) ** 2) / 3)
        self.assertEqual(d["n"], 4)
        self.assertAlmostEqual(d["mean"], phi.mean(), places=14)
        self.assertAlmostEqual(d["std"], std, places=14)
        self.assertAlmostEqual(d["se"], std / 2, places=14)

    def test_tables_have_a_row_per_group(self):
        rows = [run_row("a", k, tau_ratio=0.2, a_c=0.1 * (k + 1), a_n=0.6 - 0.06 * k,
                        t_c=10.0 ** (k + 1)) for k in range(3)] + spoilers("b")
        groups = self.analyse(rows)
        with open(os.path.join(self.dir, "stats.csv")) as f:
            table = list(csv.DictReader(f))
        self.assertEqual([r["group"] for r in table], ["a", "b"])
        self.assertAlmostEqual(float(table[0]["fit_slope"]), groups["a"]["fit_a_n_vs_a_c"]["slope"])
        self.assertAlmostEqual(float(table[0]["t_c_ratio"]), 100.0)
        self.assertEqual(table[1]["fit_slope"], "")  # no arrests in b: missing, not 0
        with open(os.path.join(self.dir, "stats.md")) as f:
            lines = [line for line in f if line.startswith("| ") and "---" not in line]
        self.assertEqual(len(lines), 3)  # header, a, b
        self.assertIn("3 / 3 = 1.00", lines[1])


class CommandLineTest(EnsembleTest):
    def run_script(self, *options):
        return subprocess.run([sys.executable, SCRIPT, self.dir, *options], capture_output=True,
                              text=True, timeout=120)

    def test_missing_column_is_an_error_naming_it(self):
        columns = [c for c in COLUMNS if c != "t_stop"]
        write_ensemble(self.dir, [run_row("g", 0, t_c=1.0)], columns)
        result = self.run_script("--no-figures")
        self.assertNotEqual(result.returncode, 0)
        self.assertIn("t_stop", result.stderr)
        self.assertIn("ensemble.csv", result.stderr)
        self.assertFalse(os.path.exists(os.path.join(self.dir, "stats.json")))

    def test_missing_ensemble_is_an_error_naming_it(self):
        result = self.run_script()
        self.assertNotEqual(result.returncode, 0)
        self.assertIn(os.path.join(self.dir, "ensemble.csv"), result.stderr)

    def test_figures_are_written(self):
        rows = []
        # All 4 runs of tau=0.2 arrest: a Wilson interval that ends at 1.
        for group, tau, arrests in (("tau=0.2", 0.2, 4), ("tau=0.3", 0.3, 1)):
            for k in range(4):
                if k < arrests:
                    t_c = 100.0 * 3 ** k
                    rows.append(run_row(group, k, tau_ratio=tau, t_c=t_c, t_stop=t_c / 2,
                                        t_end=t_c + 200, a_c=0.1 + 0.05 * k, a_n=0.6 - 0.04 * k))
                    write_timeseries(self.dir, rows[-1]["run"], t_c, k)
                else:
                    rows.append(run_row(group, k, tau_ratio=tau, outcome="flowing", t_end=5e3))
        rows.append(run_row("tau=0.3", 9, status="pending", tau_ratio=0.3))
        write_ensemble(self.dir, rows)
        out = os.path.join(self.dir, "out")
        result = self.run_script("--out", out)
        self.assertEqual(result.returncode, 0, result.stderr)
        names = ["fig5_arrest_histories.png", "fig6_fabric_at_arrest.png", "survival.png",
                 "arrest_fraction.png"]
        for name in names:
            with open(os.path.join(out, name), "rb") as f:
                self.assertEqual(f.read(8), b"\x89PNG\r\n\x1a\n", name)
            self.assertGreater(os.path.getsize(os.path.join(out, name)), 1000, name)
        # Atomic writes leave no temporary files behind.
        self.assertEqual(sorted(os.listdir(out)), sorted(names + ["stats.json", "stats.md",
                                                                  "stats.csv"]))
        self.assertIn("tau=0.2: 4 runs", result.stdout)

    def test_unknown_fig5_group_is_an_error(self):
        write_ensemble(self.dir, [run_row("g", k, t_c=10.0 * (k + 1)) for k in range(3)])
        result = self.run_script("--fig5-group", "nonesuch")
        self.assertNotEqual(result.returncode, 0)
        self.assertIn("nonesuch", result.stderr)

    def test_no_figures(self):
        write_ensemble(self.dir, [run_row("g", k, t_c=10.0 * (k + 1)) for k in range(3)])
        result = self.run_script("--no-figures")
        self.assertEqual(result.returncode, 0, result.stderr)
        self.assertEqual(sorted(os.listdir(self.dir)),
                         ["ensemble.csv", "stats.csv", "stats.json", "stats.md"])


if __name__ == "__main__":
    unittest.main()
