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


def write_run(directory, mu_s, tau_ratio, t_stop, t_c, t_end, z_flow, drag=0.002, wobble=0.0):
    """A run that flows with z = z_flow (+ a wobble of amplitude `wobble`), rises to z_flow + 0.5
    at t_stop and stays; its a_c* falls from 0.8 to 0.52 and a_n* rises from 0.2 to 0.48 by t_stop."""
    os.makedirs(directory)
    arrested = t_c is not None
    summary = {
        "status": "finished",
        "outcome": "arrested" if arrested else "flowing",
        "config": {"system": {"n": 1000}, "contact": {"mu_s": mu_s}, "stress": {"tau_ratio": tau_ratio},
                   "cell": {"shear_drag": drag}},
        "arrest": {"t_c": t_c, "t_stop": t_stop, "t_arrest": None},
    }
    with open(os.path.join(directory, "summary.json"), "w") as f:
        json.dump(summary, f)
    with open(os.path.join(directory, "timeseries.csv"), "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(qualitative_checks.COLUMNS)
        steps = int(t_end / 5)
        for k in range(steps + 1):
            t = 5.0 * k
            stopped = arrested and t >= t_stop
            progress = min(1.0, t / t_stop) if arrested else min(1.0, t / t_end)
            z = z_flow + 0.5 if stopped else z_flow + wobble * math.sin(t / 50.0)
            a_c_star, a_n_star = 0.8 - 0.28 * progress, 0.2 + 0.28 * progress
            w.writerow([t, 0.6, z, 0.46, 0.43, 0.05, a_c_star, a_n_star, 0.05, a_c_star + a_n_star + 0.05,
                        3.0, 4.0, 20.0])


class QualitativeChecks(unittest.TestCase):
    def run_checks(self, tmp):
        out = os.path.join(tmp, "out")
        subprocess.run([sys.executable, SCRIPT, "--fig6", os.path.join(tmp, "fig6"), "--study",
                        os.path.join(tmp, "study"), "--out", out], check=True, capture_output=True)
        with open(os.path.join(out, "qualitative.json")) as f:
            return json.load(f), out

    def test_numbers_and_verdicts_of_known_series(self):
        with tempfile.TemporaryDirectory() as tmp:
            # mu_s = 1: arrest times 5000 - 60000 (a ratio of 12); mu_s = 0.001: 5000 - 15000 (3).
            for seed, t_stop in enumerate([5000, 8000, 20000, 60000], 1):
                write_run(os.path.join(tmp, "fig6", "mu1", f"seed={seed}"), 1.0, 0.351, t_stop - 1000,
                          t_stop, t_stop + 200, z_flow=3.1)
            for seed, t_stop in enumerate([5000, 7000, 10000, 15000], 1):
                write_run(os.path.join(tmp, "fig6", "mu0.001", f"seed={seed}"), 0.001, 0.119, t_stop - 1000,
                          t_stop, t_stop + 200, z_flow=5.5, wobble=0.5)
            # The study: z in the flow falls with tau_a; the arrested runs keep their fabric.
            for seed, (ratio, z) in enumerate([(0.30, 3.4), (0.33, 3.3), (0.37, 3.2), (0.40, 3.1)], 1):
                write_run(os.path.join(tmp, "study", f"seed={seed}"), 1.0, ratio, None, None, 6000, z_flow=z)
            for seed, ratio in enumerate([0.30, 0.33, 0.37], 5):
                write_run(os.path.join(tmp, "study", f"seed={seed}"), 1.0, ratio, 3000, 4000, 8000, z_flow=3.4)
            numbers, out = self.run_checks(tmp)

            spread = numbers["t_c_spread_mu1"]
            self.assertEqual((spread["t_c_min"], spread["t_c_max"]), (5000.0, 60000.0))
            self.assertTrue(spread["holds"])
            self.assertAlmostEqual(numbers["t_c_spread_mu0.001"]["t_c_max"] / numbers["t_c_spread_mu0.001"]["t_c_min"], 3.0)
            self.assertFalse(numbers["t_c_spread_mu0.001"]["holds"])

            self.assertAlmostEqual(numbers["z_flow_by_friction"]["median_z_flow"]["1.0"], 3.1)
            trend = numbers["z_flow_vs_tau_mu1_drag0.002"]
            self.assertAlmostEqual(trend["r"], -1.0)
            self.assertTrue(trend["holds"])

            # mu_s = 1 rises by 0.5 from a flat late flow: a jump; mu_s = 0.001 wobbles by +-0.5
            # (a standard deviation of 0.35) and rises by 0.5 above its late mean: not one.
            self.assertAlmostEqual(numbers["z_jump_mu1"]["median_rise"], 0.5)
            self.assertTrue(numbers["z_jump_mu1"]["holds"])
            self.assertFalse(numbers["z_jump_mu0.001"]["holds"])

            self.assertAlmostEqual(numbers["fabric_at_arrest_mu1"]["a_c_star"], 0.52, places=6)
            self.assertTrue(numbers["fabric_at_arrest_mu1"]["holds"])
            self.assertAlmostEqual(numbers["sum_mu1"]["at_arrest"], 1.05, places=6)
            self.assertTrue(numbers["coaxiality_mu1"]["holds"])

            after = numbers["after_arrest_mu1"]
            self.assertEqual(after["runs"], 3)
            self.assertEqual(after["a_c"]["median_abs_change"], 0.0)
            self.assertTrue(after["holds"])
            self.assertTrue(os.path.exists(os.path.join(out, "qualitative.png")))
            with open(os.path.join(out, "qualitative.md")) as f:
                self.assertIn("| arrest times vary by more than an order of magnitude | Fig. 6, mu_s = 0.001 |", f.read())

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
