"""Tests of python/reproduction_report.py's machine-time table.

Run from the repository root: /usr/bin/python3 -m unittest discover -s python/tests -v
"""
import os
import sys
import tempfile
import unittest

PYTHON_DIR = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
sys.path.insert(0, PYTHON_DIR)
import reproduction_report  # noqa: E402


class MachineTime(unittest.TestCase):
    def test_finished_runs_are_summed_and_the_others_left_out(self):
        with tempfile.TemporaryDirectory() as tmp:
            os.makedirs(os.path.join(tmp, "a"))
            os.makedirs(os.path.join(tmp, "not_an_ensemble"))
            with open(os.path.join(tmp, "a", "ensemble.csv"), "w") as f:
                f.write("run,status,wall_seconds,ns_per_particle_step\n"
                        "s1,finished,3600,100\ns2,finished,7200,300\ns3,finished,1800,200\n"
                        "s4,interrupted,9999,1\n")
            rows = reproduction_report.machine_time(tmp)
            self.assertEqual(len(rows), 3)  # the header, its rule, one ensemble
            self.assertEqual(rows[2], "| a | 3 | 3.5 | 3600 | 200 |")


if __name__ == "__main__":
    unittest.main()
