"""Tests of python/state_at_stop.py on a synthetic ensemble directory.

Run from the repository root: /usr/bin/python3 -m unittest discover -s python/tests -v
Each run's time series is written here with values that are known functions of t, so that the
values the script picks at t_stop and t_c, and their paired change, are known exactly.
"""
import csv
import json
import os
import subprocess
import sys
import tempfile
import unittest

PYTHON_DIR = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
sys.path.insert(0, PYTHON_DIR)
import state_at_stop  # noqa: E402

SCRIPT = os.path.join(PYTHON_DIR, "state_at_stop.py")


def write_run(directory, t_stop, t_c, z_rise):
    """A run whose z is 3.6 up to t_stop and rises linearly by z_rise until t_c."""
    os.makedirs(directory)
    arrest = {"t_stop": t_stop, "t_c": t_c} if t_c is not None else {"t_stop": None, "t_c": None}
    with open(os.path.join(directory, "summary.json"), "w") as f:
        json.dump({"arrest": arrest}, f)
    with open(os.path.join(directory, "timeseries.csv"), "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(["step", "t"] + state_at_stop.QUANTITIES)
        for k in range(0, 201):
            t = 5.0 * k
            ramp = 0.0 if t_stop is None or t <= t_stop else min(1.0, (t - t_stop) / (t_c - t_stop))
            w.writerow([250 * k, t, 0.588, 3.6 + z_rise * ramp, 0.351, 0.46 - 0.01 * ramp, 0.43, 0.05])


class StateAtStop(unittest.TestCase):
    def test_values_at_both_times_and_their_paired_change(self):
        with tempfile.TemporaryDirectory() as tmp:
            for seed, (t_stop, t_c, rise) in enumerate([(200, 600, 0.02), (300, 900, 0.04), (100, 400, 0.03)], 1):
                write_run(os.path.join(tmp, "n=1000", f"seed={seed:04d}"), t_stop, t_c, rise)
            write_run(os.path.join(tmp, "n=1000", "seed=0004"), None, None, 0.0)  # did not arrest
            subprocess.run([sys.executable, SCRIPT, tmp], check=True, capture_output=True)
            with open(os.path.join(tmp, "state_at_stop.csv")) as f:
                rows = list(csv.DictReader(f))
            self.assertEqual([r["run"] for r in rows], [f"n=1000/seed={s:04d}" for s in (1, 2, 3)])
            self.assertAlmostEqual(float(rows[1]["z_stop"]), 3.6)
            self.assertAlmostEqual(float(rows[1]["z_c"]), 3.64)
            self.assertAlmostEqual(float(rows[1]["a_c_c"]), 0.45)
            with open(os.path.join(tmp, "state_at_stop.md")) as f:
                text = f.read()
            z_row = next(line for line in text.splitlines() if line.startswith("| z |"))
            self.assertIn("| +0.03 |", z_row)  # the mean of 0.02, 0.04, 0.03
            self.assertIn("3 arrested runs", text)

    def test_a_time_without_an_output_row_is_an_error(self):
        with self.assertRaises(ValueError):
            state_at_stop.row_at([0.0, 5.0, 10.0], 40.0)
        self.assertEqual(state_at_stop.row_at([0.0, 5.0, 10.0], 5.0), 1)

    def test_a_missing_time_series_names_the_file(self):
        with tempfile.TemporaryDirectory() as tmp:
            write_run(os.path.join(tmp, "seed=0001"), 200, 600, 0.02)
            os.remove(os.path.join(tmp, "seed=0001", "timeseries.csv"))
            result = subprocess.run([sys.executable, SCRIPT, tmp], capture_output=True, text=True)
            self.assertNotEqual(result.returncode, 0)
            self.assertIn("timeseries.csv is missing", result.stderr)
            self.assertFalse(os.path.exists(os.path.join(tmp, "state_at_stop.csv")))


if __name__ == "__main__":
    unittest.main()
