"""Tests of python/fabric_definitions.py on contact sets whose anisotropies are known in closed form.

Run from the repository root: /usr/bin/python3 -m unittest discover -s python/tests -v
"""
import json
import math
import os
import subprocess
import sys
import tempfile
import unittest

import numpy as np

PYTHON_DIR = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
sys.path.insert(0, PYTHON_DIR)
import fabric_definitions  # noqa: E402

SCRIPT = os.path.join(PYTHON_DIR, "fabric_definitions.py")
AXES = [np.array(v, dtype=float) for v in ((1, 0, 0), (-1, 0, 0), (0, 1, 0), (0, -1, 0), (0, 0, 1), (0, 0, -1))]


def six_contacts(normal_x=2.0, tangential=0.0):
    """One contact along each of +-x, +-y, +-z: normal force normal_x along x and 1 along y and z;
    the contacts along +-y carry a tangential force `tangential` along +-x (a shear in xy)."""
    fn = np.array([normal_x, normal_x, 1.0, 1.0, 1.0, 1.0])
    force = np.array([f * n for f, n in zip(fn, AXES)])
    force[2] += [tangential, 0, 0]
    force[3] -= [tangential, 0, 0]
    return fn, force, np.array(AXES)


class FabricDefinitions(unittest.TestCase):
    def test_normal_force_anisotropy_of_an_axial_set(self):
        # R = I/3: no contact anisotropy. H^n = diag(2, 1, 1)/3, f0 = 4/3, A^n = (15/2) dev(H^n)/f0
        # = diag(5/4, -5/8, -5/8), whose invariant sqrt(A:A/2) is sqrt(75/64); the stress is
        # largest along x, so the sign is +.
        a_c, a_n, a_t = fabric_definitions.anisotropies(*six_contacts())
        self.assertAlmostEqual(a_c, 0.0, places=14)
        self.assertAlmostEqual(a_n, math.sqrt(75.0 / 64.0), places=14)
        self.assertAlmostEqual(a_t, 0.0, places=14)
        # With equal forces everywhere there is no anisotropy at all.
        self.assertAlmostEqual(fabric_definitions.anisotropies(*six_contacts(normal_x=1.0))[1], 0.0, places=14)

    def test_the_weights_of_an_anisotropic_contact_set(self):
        # Two contacts along each of +-x, one along each of +-y, +-z, all with normal force 1:
        # R = diag(1/2, 1/4, 1/4), A^c = diag(5/4, -5/8, -5/8); the weights 1 / (1 + A^c:nn) are
        # 4/9 along x and 8/3 along y, z, so H^n = diag(2/9, 2/3, 2/3), f0 = 14/9 and
        # A^n = (15/2) dev(H^n) / f0 = diag(-10/7, 5/7, 5/7): invariant sqrt(75/49), against the
        # stress (largest along x): negative. Unweighted, A^n would be A^c: +sqrt(75/64).
        normals = [AXES[0], AXES[0], AXES[1], AXES[1], AXES[2], AXES[3], AXES[4], AXES[5]]
        fn, branch = np.ones(8), np.array(normals)
        a_c, a_n, _ = fabric_definitions.anisotropies(fn, branch.copy(), branch)
        self.assertAlmostEqual(a_c, math.sqrt(75.0 / 64.0), places=13)
        self.assertAlmostEqual(a_n, -math.sqrt(75.0 / 49.0), places=13)
        self.assertAlmostEqual(fabric_definitions.anisotropies(fn, branch.copy(), branch, weighted=False)[1],
                               math.sqrt(75.0 / 64.0), places=13)
        # f0 = <f^n> = 1 instead of 14/9: A^n larger by 14/9.
        self.assertAlmostEqual(fabric_definitions.anisotropies(fn, branch.copy(), branch, f0_mean=True)[1],
                               -14.0 / 9.0 * math.sqrt(75.0 / 49.0), places=13)

    def test_rattlers_cascade(self):
        # A triangle 1-2-3 with a tail 3-4-5: with k = 2 the tail goes (5 first, then 4), the
        # triangle stays; with k = 3 everything goes.
        pairs = [(1, 2), (2, 3), (1, 3), (3, 4), (4, 5)]
        self.assertEqual(fabric_definitions.rattlers(pairs, 2), {4, 5})
        self.assertEqual(fabric_definitions.rattlers(pairs, 3), {1, 2, 3, 4, 5})

    def test_tangential_anisotropy_of_a_shear(self):
        # Equal normal forces (f0 = 1) and tangential forces t x along +-y: H^t = (t/3) x y
        # (from the two contacts, each t/6), sym(H^t) has t/6 in xy and yx, A^t = 5 sym(H^t) has
        # A:A/2 = (5 t/6)^2, so a_t = 5 t / 6, its sign that of the stress's xy part (+).
        t = 0.3
        _, a_n, a_t = fabric_definitions.anisotropies(*six_contacts(normal_x=1.0, tangential=t))
        self.assertAlmostEqual(a_n, 0.0, places=14)
        self.assertAlmostEqual(a_t, 5.0 * t / 6.0, places=14)

    def test_a_run_directory_gives_its_table(self):
        with tempfile.TemporaryDirectory() as tmp:
            run = os.path.join(tmp, "seed=0001")
            os.makedirs(os.path.join(run, "snapshots"))
            with open(os.path.join(run, "summary.json"), "w") as f:
                json.dump({"outcome": "arrested", "config": {"measure": {"rattler_min_contacts": 2}}}, f)
            fn, force, branch = six_contacts()
            lines = ["ITEM: TIMESTEP", "100", "ITEM: NUMBER OF ENTRIES", "6",
                     "ITEM: BOX BOUNDS xy xz yz pp pp pp", "0 10 0", "0 10 0", "0 10 0",
                     "ITEM: ENTRIES id1 id2 fn ft fx fy fz bx by bz x1 y1 z1"]
            for k in range(6):
                # Spheres 1-6 each touch the centre sphere 7 (ids as the engine writes them).
                lines.append(" ".join(str(v) for v in [k + 1, 7, fn[k], 0.0, *force[k], *branch[k], 0, 0, 0]))
            with open(os.path.join(run, "snapshots", "contacts.0000000100.dump"), "w") as f:
                f.write("\n".join(lines) + "\n")
            with open(os.path.join(run, "timeseries.csv"), "w") as f:
                f.write(f"t,a_c,a_n,a_t\n0,0,0,0\n5,0,{math.sqrt(75.0 / 64.0) + 1e-3},0\n")
            # A time series that does not match the dump is an error, not a table.
            result = subprocess.run([sys.executable, SCRIPT, tmp], capture_output=True, text=True)
            self.assertNotEqual(result.returncode, 0)
            self.assertIn("a_n recomputed from contacts.0000000100.dump", result.stderr)
            with open(os.path.join(run, "timeseries.csv"), "w") as f:
                f.write(f"t,a_c,a_n,a_t\n0,0,0,0\n5,0,{math.sqrt(75.0 / 64.0)},0\n")
            subprocess.run([sys.executable, SCRIPT, tmp], check=True, capture_output=True)
            with open(os.path.join(tmp, "fabric_definitions.md")) as f:
                text = f.read()
            self.assertIn("differ from the runs' own time series by at most", text)
            self.assertRegex(text, rf"\| engine \| -?0 \| - \| {math.sqrt(75.0 / 64.0):.4g} \| - \|")
            # Spheres 1-6 have one contact each: rattlers, so without them nothing is left.
            self.assertIn("| no rattlers | nan |", text)
            self.assertTrue(os.path.exists(os.path.join(tmp, "fabric_definitions.csv")))


if __name__ == "__main__":
    unittest.main()
