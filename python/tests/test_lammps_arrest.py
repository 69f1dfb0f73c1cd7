"""Tests of python/lammps_arrest.py on synthetic LAMMPS series.

Run from the repository root: /usr/bin/python3 -m unittest discover -s python/tests -v
The series are written here line by line in in.arrest's format (step, the cell, the virial
pressure, compute fabric's two tensors, the contact count, the interval's mean gamma_dot), with
an arrest placed at a known interval and tensors whose invariants are known in closed form.
"""
import json
import math
import os
import shutil
import subprocess
import sys
import tempfile
import unittest

import numpy as np

PYTHON_DIR = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
sys.path.insert(0, PYTHON_DIR)
import lammps_arrest  # noqa: E402

SCRIPT = os.path.join(PYTHON_DIR, "lammps_arrest.py")
DATA = """LAMMPS data file for the test

2 atoms
1 atom types

0 10 xlo xhi
0 10 ylo yhi
0 10 zlo zhi
0 0 0 xy xz yz

Atoms # sphere

1 1 1.0 1.909859317102744 1 1 1 0 0 0
2 1 2.0 1.909859317102744 5 5 5 0 0 0

Velocities

1 0 0 0 0 0 0
2 0 0 0 0 0 0
"""


def line(step, rate, shear=0.5e-4, contacts=3.0, tilt=0.0):
    # Pressure 1e-4 with a shear stress in xy; A^c = diag(0.3, -0.3, 0) + xy 0.4; A^n = its half.
    cell = [10, 10, 10, tilt, 0, 0]
    pressure = [1e-4, 1e-4, 1e-4, shear, 0, 0]
    contact = [0.3, -0.3, 0, 0.4, 0, 0]
    normal = [x / 2 for x in contact]
    values = [step] + cell + pressure + contact + normal + [contacts, rate]
    return " ".join(f"{v:.17g}" for v in values)


class StrainTest(unittest.TestCase):
    def test_the_velocity_gradient_of_a_simple_shear_and_a_dilation(self):
        before = [10, 10, 10, 0, 0, 0]
        l = lammps_arrest.velocity_gradient(before, [10, 10, 10, 0.5, 0, 0], 5.0)
        self.assertAlmostEqual(l[0, 1], 0.5 / 10 / 5, places=15)  # d(xy)/dt / ly
        self.assertAlmostEqual(lammps_arrest.shear_of(l * 5.0), 0.5 * 0.05, places=14)
        l = lammps_arrest.velocity_gradient(before, [11, 11, 11, 0, 0, 0], 1.0)
        self.assertAlmostEqual(np.trace(l), 3 / 11, places=14)
        self.assertAlmostEqual(lammps_arrest.shear_of(l), 0.0, places=14)

    def test_the_plateau_starts_where_the_strain_stops_changing(self):
        times = [0, 5, 10, 15, 20]
        shear = [np.zeros((3, 3)) for _ in times]
        for k, amount in enumerate([0, 1e-3, 2e-3, 2e-3 + 1e-6, 2e-3]):
            shear[k][0, 1] = amount
        self.assertEqual(lammps_arrest.plateau_start(times, shear, 2e-5), 10)
        self.assertEqual(lammps_arrest.plateau_start(times, shear, 1e-9), 20)


class CrossingTest(unittest.TestCase):
    def test_the_first_crossing_that_holds(self):
        rates = [1e-5, 5e-10, 2e-9, 1e-10, 1e-10, 1e-10, 1e-10, 3e-9]
        # interval 1 is rejected by interval 2; interval 3 holds for the next 3 (hold_blocks = 3)
        self.assertEqual(lammps_arrest.first_confirmed_crossing(rates, 1e-9, 3), 3)
        self.assertIsNone(lammps_arrest.first_confirmed_crossing(rates, 1e-9, 4))
        self.assertEqual(lammps_arrest.first_confirmed_crossing([1e-10], 1e-9, 0), 0)

    def test_the_invariant_takes_the_sign_of_the_projection_on_the_stress(self):
        a = lammps_arrest.symmetric([0.3, -0.3, 0, 0.4, 0, 0])
        s = lammps_arrest.symmetric([0, 0, 0, 1, 0, 0])
        magnitude = math.sqrt((0.09 + 0.09 + 2 * 0.16) / 2)
        self.assertAlmostEqual(lammps_arrest.invariant(a, s), magnitude, places=14)
        self.assertAlmostEqual(lammps_arrest.invariant(a, -s), -magnitude, places=14)


class ArrestTimeComparisonTest(unittest.TestCase):
    def test_kaplan_meier_medians_count_the_censored_runs(self):
        every = [(t, True) for t in (1.0, 2.0, 3.0, 4.0, 5.0)]
        # Censored at 3: S = 0.8, 0.6 after 1 and 2, then 0.6 * 1/2 = 0.3 at 4, so the median is 4.
        censored = [(1.0, True), (2.0, True), (3.0, False), (4.0, True), (5.0, True)]
        m_every, m_censored, _ = lammps_arrest.arrest_time_comparison(every, censored)
        self.assertEqual(m_every, 3.0)
        self.assertEqual(m_censored, 4.0)
        # Fewer than half arrested by the end: the median is not reached.
        mostly_flowing = [(1.0, True), (9.0, False), (9.0, False)]
        self.assertEqual(lammps_arrest.arrest_time_comparison(mostly_flowing, every)[0], math.inf)

    def test_the_log_rank_test_tells_apart_what_differs(self):
        rng = np.random.default_rng(1)
        a = [(t, True) for t in rng.exponential(1.0, 60)]
        same = lammps_arrest.arrest_time_comparison(a, list(a))[2]
        self.assertAlmostEqual(same, 1.0, places=12)
        later = [(t, True) for t in rng.exponential(3.0, 60)]
        self.assertLess(lammps_arrest.arrest_time_comparison(a, later)[2], 1e-3)
        # Half of one sample still flowing at t_max = 1 against every run arrested by 1: apart,
        # though the arrested runs alone (below 1 in both) would look alike.
        arrested_early = [(0.1 * k, True) for k in range(1, 10)]
        half_flowing = arrested_early + [(1.0, False)] * 9
        self.assertLess(lammps_arrest.arrest_time_comparison(arrested_early, half_flowing)[2], 0.01)


class RunTest(unittest.TestCase):
    def run_script(self, rates, hold, t_max, tilts=None):
        tmp = tempfile.mkdtemp(prefix="lammps-arrest-test-")
        with open(os.path.join(tmp, "start.data"), "w") as f:
            f.write(DATA)
        with open(os.path.join(tmp, "series.txt"), "w") as f:
            f.write("# Fix print output for fix series\n")
            tilts = tilts or [0.0] * (len(rates) + 1)
            f.write(line(0, 0.0, tilt=tilts[0]) + "\n")  # the set-up's line: no interval, rate 0
            for k, rate in enumerate(rates, 1):
                f.write(line(250 * k, rate, tilt=tilts[k]) + "\n")
        subprocess.run([sys.executable, SCRIPT, "run", tmp, "--mu-s", "1", "--tau-ratio", "0.5",
                        "--seed", "7", "--interval", "5", "--hold", str(hold), "--threshold",
                        "1e-9", "--dt", "0.02", "--t-max", str(t_max), "--wall-seconds", "2"],
                       check=True, capture_output=True)
        with open(os.path.join(tmp, "summary.json")) as f:
            return json.load(f)

    def test_an_arrest_gives_t_c_on_flowarrests_clock_and_the_values_there(self):
        # The cell shears by 0.01 d in each of the first two intervals, then stays.
        s = self.run_script([1e-4, 1e-6, 1e-10, 1e-10, 1e-10], hold=10, t_max=25,
                            tilts=[0.0, 0.01, 0.02, 0.02, 0.02, 0.02])
        self.assertEqual(s["outcome"], "arrested")
        # The strain stops changing at the end of interval 2 (step 500): t_stop, back-dated.
        self.assertAlmostEqual(s["t_stop"], 501 * 0.02, places=12)
        # interval 3 ends at step 750, i.e. (750 + 1) * 0.02 on flowarrest's clock
        self.assertAlmostEqual(s["t_c"], 751 * 0.02, places=12)
        self.assertAlmostEqual(s["phi"], math.pi / 6 * (1 + 8) / 1000, places=14)
        self.assertAlmostEqual(s["z"], 1.5, places=14)  # contact/atom sum 3 over 2 atoms
        self.assertAlmostEqual(s["mu"], 0.5, places=12)  # tau = 0.5e-4 at p = 1e-4
        self.assertAlmostEqual(s["a_c"], math.sqrt(0.25), places=12)
        self.assertAlmostEqual(s["a_n"], math.sqrt(0.25) / 2, places=12)

    def test_a_flow_is_not_arrested_and_no_step_zero_line_counts(self):
        # The set-up line (rate 0) must not start a crossing; one slow interval is not an arrest.
        s = self.run_script([1e-4, 1e-10, 1e-4], hold=5, t_max=15)
        self.assertEqual(s["outcome"], "not arrested by t_max")
        self.assertIsNone(s["t_c"])
        self.assertIsNone(s["t_stop"])
        self.assertEqual(s["values_at"], "end")


class TableTest(unittest.TestCase):
    def test_runs_that_arrest_after_the_shorter_t_max_are_left_out_of_the_samples(self):
        # LAMMPS ran to t_max 40, flowarrest to 100: flowarrest's run arrested at 70 could not
        # have arrested as a LAMMPS run, so the samples' medians stop at 40.
        tmp = tempfile.mkdtemp(prefix="lammps-arrest-test-")
        self.addCleanup(shutil.rmtree, tmp)
        out, ours = os.path.join(tmp, "lammps"), os.path.join(tmp, "studies")
        for seed, t_c in [(1, 10.0), (2, 20.0), (3, 30.0)]:
            d = os.path.join(out, "mu_s=1", f"seed={seed:04d}")
            os.makedirs(d)
            summary = {"engine": "lammps", "seed": seed, "n": 2, "mu_s": 1.0, "tau_ratio": 0.5,
                       "outcome": "arrested", "t_c": t_c, "t_stop": t_c - 5, "t_end": t_c + 1,
                       "t_max": 40.0, "values_at": "arrest", "phi": 0.58, "z": 3.7, "mu": 0.5,
                       "a_c": 0.46, "a_n": 0.42, "wall_seconds": 1.0, "ns_per_particle_step": 9.0}
            with open(os.path.join(d, "summary.json"), "w") as f:
                json.dump(summary, f)
        os.makedirs(os.path.join(ours, "fig6_paper_mu1"))
        columns = "seed,status,outcome,t_c,t_stop,t_end,t_max,phi,z,a_c,a_n"
        rows = [f"{seed},finished,arrested,{t_c},{t_c - 5},{t_c + 1},100,0.58,3.7,0.46,0.42"
                for seed, t_c in [(1, 12.0), (2, 22.0), (3, 70.0)]]
        with open(os.path.join(ours, "fig6_paper_mu1", "ensemble.csv"), "w") as f:
            f.write(columns + "\n" + "\n".join(rows) + "\n")
        subprocess.run([sys.executable, SCRIPT, "table", out, "--flowarrest", ours], check=True,
                       capture_output=True)
        with open(os.path.join(out, "table.md")) as f:
            table = f.read()
        # flowarrest's median over its two runs up to t = 40 (12 and 22), not over all three
        self.assertIn("| 1 | t_c | 20 (3) | 17 (2) |", table)
        self.assertIn("0 LAMMPS and 1 flowarrest runs arrested after t = 40", table)


if __name__ == "__main__":
    unittest.main()
