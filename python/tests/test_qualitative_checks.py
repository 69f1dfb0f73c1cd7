"""Tests of python/qualitative_checks.py on synthetic ensembles.

Run from the repository root: /usr/bin/python3 -m unittest discover -s python/tests -v
The runs' time series are written here as known functions of t, built so that some of the
paper's statements hold and others do not; the tests check the numbers and the verdicts.
"""
import csv
import json
import math
import os
import subprocess
import sys
import tempfile
import unittest

PYTHON_DIR = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
sys.path.insert(0, PYTHON_DIR)
import qualitative_checks  # noqa: E402

SCRIPT = os.path.join(PYTHON_DIR, "qualitative_checks.py")


def write_run(directory, mu_s, tau_ratio, t_stop, t_c, t_end, z_flow, drag=0.002, wobble=0.0,
              a_c_arrest=0.46, status="finished"):
    """A run that flows with z = z_flow (+ a wobble of amplitude `wobble`) and rises to z_flow + 0.5
    at t_stop. Its a_c* falls from 0.8 to 0.52 and a_n* rises from 0.2 to 0.48 by t_stop. a_c is
    0.30 in the flow, moves from a_c_arrest + 0.05 at t_stop to a_c_arrest at t_c, and then by
    1e-4 per 1000 tau0. t_arrest (the net-strain criterion's) is t_stop + 1000."""
    os.makedirs(directory)
    arrested = t_stop is not None
    summary = {
        "status": status,
        "outcome": "arrested" if arrested else "flowing",
        "config": {"system": {"n": 1000}, "contact": {"mu_s": mu_s}, "stress": {"tau_ratio": tau_ratio},
                   "cell": {"shear_drag": drag}},
        "arrest": {"t_c": t_c, "t_stop": t_stop, "t_arrest": t_stop + 1000.0 if arrested else None},
    }
    with open(os.path.join(directory, "summary.json"), "w") as f:
        json.dump(summary, f)
    with open(os.path.join(directory, "timeseries.csv"), "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(qualitative_checks.COLUMNS)
        for k in range(int(t_end / 5) + 1):
            t = 5.0 * k
            stopped = arrested and t >= t_stop
            progress = min(1.0, t / t_stop) if arrested else min(1.0, t / t_end)
            z = z_flow + 0.5 if stopped else z_flow + wobble * math.sin(t / 50.0)
            a_c_star, a_n_star = 0.8 - 0.28 * progress, 0.2 + 0.28 * progress
            if not stopped:
                a_c = 0.30
            elif t_c is None or t >= t_c:
                a_c = a_c_arrest + 1e-7 * (t - (t_c if t_c is not None else t_stop))
            else:
                a_c = a_c_arrest + 0.05 * (t_c - t) / (t_c - t_stop)
            w.writerow([t, 0.6, z, a_c, 0.43, 0.05, a_c_star, a_n_star, 0.05, a_c_star + a_n_star + 0.05,
                        3.0, 4.0, 20.0])


class QualitativeChecks(unittest.TestCase):
    def run_checks(self, fig6, study, out):
        result = subprocess.run([sys.executable, SCRIPT, "--fig6", *fig6, "--study", *study, "--out", out],
                                capture_output=True, text=True)
        self.assertEqual(result.returncode, 0, result.stderr)
        with open(os.path.join(out, "qualitative.json")) as f:
            return json.load(f)

    def test_numbers_and_verdicts_of_known_series(self):
        with tempfile.TemporaryDirectory() as tmp:
            fig6, study = os.path.join(tmp, "fig6"), os.path.join(tmp, "study")
            # mu_s = 1: arrest times 5000 - 60000 (a ratio of 12); mu_s = 0.001: 5000 - 15000 (3).
            for seed, t_c in enumerate([5000, 8000, 20000, 60000], 1):
                write_run(os.path.join(fig6, "mu1", f"seed={seed}"), 1.0, 0.351, t_c - 1000, t_c, t_c + 200,
                          z_flow=3.1)
            for seed, t_c in enumerate([5000, 7000, 10000, 15000], 1):
                write_run(os.path.join(fig6, "mu0.001", f"seed={seed}"), 0.001, 0.119, t_c - 1000, t_c,
                          t_c + 200, z_flow=5.5, wobble=0.5)
            write_run(os.path.join(fig6, "mu1", "seed=9"), 1.0, 0.351, None, None, 3000, z_flow=3.1,
                      status="running")
            # The study: z in the flow falls with tau_a; four arrested runs at one stress ratio whose
            # fabric moves by 0.05 between t_stop and t_c and barely after t_c.
            for seed, (ratio, z) in enumerate([(0.30, 3.4), (0.33, 3.3), (0.37, 3.2), (0.40, 3.1)], 1):
                write_run(os.path.join(study, f"seed={seed}"), 1.0, ratio, None, None, 6000, z_flow=z)
            for seed, a_c in enumerate([0.40, 0.44, 0.48, 0.52], 5):
                write_run(os.path.join(study, f"seed={seed}"), 1.0, 0.30, 3000, 6000, 12000, z_flow=3.4,
                          a_c_arrest=a_c)
            out = os.path.join(tmp, "out")
            numbers = self.run_checks([fig6], [study], out)

            spread = numbers["t_c_spread_mu1"]
            self.assertEqual((spread["t_c_min"], spread["t_c_max"]), (5000.0, 60000.0))
            self.assertEqual(spread["verdict"], "holds")
            self.assertEqual(numbers["t_c_spread_mu0.001"]["verdict"], "does not hold")

            self.assertAlmostEqual(numbers["z_flow_by_friction"]["median_z_flow"]["1.0"], 3.1)
            trend = numbers["z_flow_vs_tau_mu1_drag0.002"]
            self.assertAlmostEqual(trend["r"], -1.0)
            self.assertEqual(trend["verdict"], "holds")

            # mu_s = 1 rises by 0.5 from a flat late flow: a jump; mu_s = 0.001 wobbles by +-0.5
            # (a standard deviation of 0.35 about its trend) and rises by 0.5: not one.
            self.assertAlmostEqual(numbers["z_jump_mu1"]["median_rise"], 0.5)
            self.assertEqual(numbers["z_jump_mu1"]["verdict"], "holds")
            self.assertEqual(numbers["z_jump_mu0.001"]["verdict"], "does not hold")
            self.assertGreater(numbers["z_jump_mu0.001"]["median_late_flow_sd"], 0.3)

            # Four runs cannot show that the fabric does not depend on t_c: undetermined.
            self.assertAlmostEqual(numbers["fabric_at_arrest_mu1"]["a_c_star"], 0.52, places=6)
            self.assertEqual(numbers["fabric_at_arrest_mu1"]["verdict"], "undetermined")
            self.assertEqual(numbers["fabric_vs_t_c_mu1"]["verdict"], "undetermined")
            self.assertAlmostEqual(numbers["sum_mu1"]["at_arrest"], 1.05, places=6)
            self.assertEqual(numbers["coaxiality_mu1"]["verdict"], "holds")

            # After t_c a_c moves by 6e-4 in 6000 tau0 against a spread of 0.052 between the runs:
            # holds (from t_stop, its change of 0.05 would not).
            after = numbers["after_t_c_mu1"]
            self.assertEqual(after["runs"], 4)
            self.assertAlmostEqual(after["a_c"]["median_abs_change"], 6e-4, places=9)
            self.assertAlmostEqual(after["a_c"]["between_runs_sd"], 0.0516398, places=6)
            self.assertEqual(after["verdict"], "holds")
            self.assertNotIn("after_t_arrest_mu1", numbers)  # every arrested run has its t_c

            with open(os.path.join(out, "qualitative.md")) as f:
                text = f.read()
            self.assertIn("| arrest times vary by more than an order of magnitude | Fig. 6, mu_s = 0.001 |", text)
            self.assertIn("fig6 (1 not finished, left out)", text)
            self.assertTrue(os.path.exists(os.path.join(out, "qualitative.png")))

    def test_an_ensemble_without_arrests_is_undetermined(self):
        with tempfile.TemporaryDirectory() as tmp:
            for seed in (1, 2, 3):
                write_run(os.path.join(tmp, "fig6", f"seed={seed}"), 1.0, 0.351, None, None, 5000, z_flow=3.1)
                write_run(os.path.join(tmp, "study", f"seed={seed}"), 1.0, 0.3 + 0.03 * seed, None, None,
                          5000, z_flow=3.4 - 0.1 * seed)
            numbers = self.run_checks([os.path.join(tmp, "fig6")], [os.path.join(tmp, "study")],
                                      os.path.join(tmp, "out"))
            self.assertEqual(numbers["t_c_spread_mu1"]["verdict"], "undetermined")
            self.assertEqual(numbers["z_jump_mu1"]["verdict"], "undetermined")

    def test_no_correlation_needs_a_narrow_interval(self):
        self.assertEqual(qualitative_checks.no_correlation(0.05, 0.7, 10)[0], None)  # too few runs
        verdict, interval = qualitative_checks.no_correlation(0.05, 0.7, 100)
        self.assertTrue(verdict)
        self.assertLess(interval[1], 0.5)
        self.assertFalse(qualitative_checks.no_correlation(0.4, 0.01, 100)[0])
        self.assertEqual(qualitative_checks.no_correlation(math.nan, math.nan, 100)[0], None)

    def test_a_missing_time_series_names_the_file(self):
        with tempfile.TemporaryDirectory() as tmp:
            write_run(os.path.join(tmp, "fig6", "seed=1"), 1.0, 0.351, 4000, 5000, 5200, z_flow=3.1)
            os.remove(os.path.join(tmp, "fig6", "seed=1", "timeseries.csv"))
            result = subprocess.run([sys.executable, SCRIPT, "--fig6", os.path.join(tmp, "fig6"), "--study",
                                     os.path.join(tmp, "fig6"), "--out", os.path.join(tmp, "out")],
                                    capture_output=True, text=True)
            self.assertNotEqual(result.returncode, 0)
            self.assertIn("timeseries.csv is missing", result.stderr)


if __name__ == "__main__":
    unittest.main()
