"""Tests of python/compare_ensembles.py on synthetic ensemble.csv files.

Run from the repository root: /usr/bin/python3 -m unittest discover -s python/tests -v
"""
import csv
import os
import subprocess
import sys
import tempfile
import unittest

import numpy as np
from scipy import stats
from statsmodels.duration.survfunc import survdiff

PYTHON_DIR = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
SCRIPT = os.path.join(PYTHON_DIR, "compare_ensembles.py")
COLUMNS = ["run", "group", "seed", "n", "mu_s", "tau_ratio", "p_a", "shear_drag", "volumetric_drag",
           "criterion", "status", "outcome", "t_c", "t_arrest", "t_stop", "t_end", "values_at", "phi", "z",
           "z_nr", "mu", "a_c", "a_n", "a_t", "a_star_sum"]


def write_ensemble(directory, runs, criterion="gamma_dot"):
    """runs: (outcome, t_stop, z) per run; a flowing run ends at 40000 and has no t_stop. An
    arrested run's t_c is t_stop + 800 (criterion gamma_dot) or its t_arrest t_stop + 1000."""
    os.makedirs(directory)
    with open(os.path.join(directory, "ensemble.csv"), "w", newline="") as f:
        w = csv.DictWriter(f, COLUMNS)
        w.writeheader()
        for seed, (outcome, t_stop, z) in enumerate(runs, 1):
            arrested = outcome == "arrested"
            w.writerow({"run": f"seed={seed}", "group": "n=1000", "seed": seed, "n": 1000, "mu_s": 1,
                        "tau_ratio": 0.351, "p_a": 1e-4, "shear_drag": 0, "volumetric_drag": 0.002,
                        "criterion": criterion, "status": "finished", "outcome": outcome,
                        "t_c": t_stop + 800 if arrested and criterion == "gamma_dot" else "",
                        "t_arrest": t_stop + 1000 if arrested and criterion == "net_strain" else "",
                        "t_stop": t_stop if arrested else "", "t_end": t_stop + 1000 if arrested else 40000,
                        "values_at": "arrest" if arrested else "late", "phi": 0.588, "z": z, "z_nr": 4.2,
                        "mu": 0.351, "a_c": 0.46, "a_n": 0.43, "a_t": 0.05, "a_star_sum": 1.1})


class CompareEnsembles(unittest.TestCase):
    def test_fractions_times_and_state(self):
        with tempfile.TemporaryDirectory() as tmp:
            early = [("arrested", 1000.0 * k, 3.6 + 0.01 * k) for k in range(1, 11)]
            late = [("arrested", 20000.0 + 1000.0 * k, 3.7 + 0.01 * k) for k in range(1, 4)] + \
                   [("flowing", None, 2.6)] * 7
            write_ensemble(os.path.join(tmp, "a"), early)
            write_ensemble(os.path.join(tmp, "b"), late)
            out = os.path.join(tmp, "cmp")
            result = subprocess.run([sys.executable, SCRIPT, os.path.join(tmp, "a"), os.path.join(tmp, "b"),
                                     "--out", out, "--labels", "early", "late"],
                                    check=True, capture_output=True, text=True)
            with open(f"{out}.md") as f:
                text = f.read()
            self.assertEqual(text, result.stdout.rstrip("\n") + "\n")
            p_fisher = stats.fisher_exact([[10, 0], [3, 7]])[1]
            self.assertIn(f"Arrested: 10 of 10 against 3 of 10 finished runs (Fisher's exact test p = {p_fisher:.2g})", text)
            # A's t_c median is the first time the survival falls below 1/2 (statsmodels' quantile):
            # 6800; B's is not reached: 7 of its 10 runs were still flowing at their end, censored
            # there (40000), as the log-rank test here.
            time = np.array([1000.0 * k + 800 for k in range(1, 11)] + [20800.0 + 1000 * k for k in range(1, 4)] + [40000.0] * 7)
            event = np.array([1] * 13 + [0] * 7)
            p_logrank = survdiff(time, event, np.array([0] * 10 + [1] * 10))[1]
            self.assertIn(f"| t_c | 6800 | not reached | {p_logrank:.2g} |", text)
            self.assertNotIn("| t_stop |", text)  # back-dated, and 7 runs are censored
            self.assertIn("t_stop, back-dated, is not compared: 7 runs did not arrest", text)
            self.assertNotIn("| t_arrest |", text)
            p_z = stats.mannwhitneyu([3.6 + 0.01 * k for k in range(1, 11)], [3.7 + 0.01 * k for k in range(1, 4)]).pvalue
            self.assertIn(f"| z | 3.655 (10) | 3.72 (3) | {p_z:.2g} |", text)
            self.assertTrue(os.path.exists(f"{out}.png"))

    def test_t_stop_without_censoring_and_two_criteria(self):
        with tempfile.TemporaryDirectory() as tmp:
            write_ensemble(os.path.join(tmp, "a"), [("arrested", 1000.0 * k, 3.6) for k in range(1, 6)])
            write_ensemble(os.path.join(tmp, "b"), [("arrested", 2000.0 * k, 3.6) for k in range(1, 6)],
                           criterion="net_strain")
            out = os.path.join(tmp, "cmp")
            subprocess.run([sys.executable, SCRIPT, os.path.join(tmp, "a"), os.path.join(tmp, "b"), "--out", out],
                           check=True, capture_output=True)
            with open(f"{out}.md") as f:
                text = f.read()
            self.assertIn("| t_stop | 3000 | 6000 |", text)  # nothing censored: t_stop is exact
            self.assertNotIn("| t_c |", text)  # b has none
            self.assertNotIn("| t_arrest |", text)  # a has none
            self.assertIn("Taken at each criterion's arrest: gamma_dot in a, net_strain in b", text)

    def test_an_ensemble_without_finished_runs_is_an_error(self):
        with tempfile.TemporaryDirectory() as tmp:
            write_ensemble(os.path.join(tmp, "a"), [("arrested", 1000.0, 3.6)])
            os.makedirs(os.path.join(tmp, "b"))
            with open(os.path.join(tmp, "b", "ensemble.csv"), "w") as f:
                f.write(",".join(COLUMNS) + "\n")
            result = subprocess.run([sys.executable, SCRIPT, os.path.join(tmp, "a"), os.path.join(tmp, "b"),
                                     "--out", os.path.join(tmp, "cmp")], capture_output=True, text=True)
            self.assertNotEqual(result.returncode, 0)
            self.assertIn("has no finished run", result.stderr)
            self.assertFalse(os.path.exists(os.path.join(tmp, "cmp.md")))


if __name__ == "__main__":
    unittest.main()
