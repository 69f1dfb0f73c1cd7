"""Tests of python/state_at_stop.py on a synthetic ensemble directory.

Run from the repository root: /usr/bin/python3 -m unittest discover -s python/tests -v
Each run's time series is written here with values that are known functions of t, so that the
values the script picks at t_stop and t_c, and their paired change, are known exactly.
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
import state_at_stop  # noqa: E402

SCRIPT = os.path.join(PYTHON_DIR, "state_at_stop.py")


def write_run(directory, t_stop, t_c, z_rise):
    """A run whose z is 3.6 up to t_stop and rises linearly by z_rise until t_c."""
    os.makedirs(directory)
    arrest = {"t_stop": t_stop, "t_c": t_c} if t_c is not None else {"t_stop": None, "t_c": None}
    with open(os.path.join(directory, "summary.json"), "w") as f:
        json.dump({"outcome": "arrested" if t_c is not None else "flowing", "arrest": arrest}, f)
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
            z_row = [c.strip() for c in next(line for line in text.splitlines() if line.startswith("| z |")).split("|")]
            # The changes 0.02, 0.04, 0.03 against delays 400, 600, 300: mean 0.03, se 0.01/sqrt(3);
            # ranks (1, 3, 2) against (2, 3, 1): Spearman r = 1 - 6 * 2 / (3 * 8) = 0.5.
            self.assertEqual(z_row[6], "+0.03")
            self.assertEqual(z_row[7], f"{0.01 / math.sqrt(3):.2g}")
            self.assertEqual(z_row[8], "0.50")
            self.assertIn("3 arrested runs", text)
            self.assertIn("1 runs not arrested, left out.", text)

    def test_lammps_runs_on_flowarrest_clock(self):
        import test_lammps_arrest as lt
        with tempfile.TemporaryDirectory() as tmp:
            run = os.path.join(tmp, "mu_s=1", "seed=0001")
            os.makedirs(run)
            with open(os.path.join(run, "start.data"), "w") as f:
                f.write(lt.DATA)
            # LAMMPS' step s is flowarrest's time (s + 1) dt: steps 249 and 499 are t = 5 and 10.
            with open(os.path.join(run, "series.txt"), "w") as f:
                f.write("# fix print\n")
                for step, contacts in ((-1, 2.0), (249, 3.0), (499, 4.0)):
                    f.write(lt.line(step, 1e-10, contacts=contacts) + "\n")
            with open(os.path.join(run, "summary.json"), "w") as f:
                json.dump({"t_stop": 5.0, "t_c": 10.0, "n": 2, "dt": 0.02}, f)
            subprocess.run([sys.executable, SCRIPT, "--lammps", tmp], check=True, capture_output=True)
            with open(os.path.join(tmp, "state_at_stop_mu1.csv")) as f:
                row = next(csv.DictReader(f))
            self.assertEqual((float(row["z_stop"]), float(row["z_c"])), (1.5, 2.0))
            self.assertEqual(row["a_t_stop"], "nan")  # compute fabric's tangential tensor is not the paper's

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
