"""Tests of the statistics of python/arrest_study.py: the Clopper-Pearson interval and the exact
test of one drag's arrests against another's, stratified by stress ratio.

Run from the repository root: /usr/bin/python3 -m unittest discover -s python/tests -v
"""
import itertools
import math
import os
import sys
import unittest

from scipy import stats

PYTHON_DIR = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
sys.path.insert(0, PYTHON_DIR)
import arrest_study  # noqa: E402


def brute_force_p(strata):
    """The stratified exact test by enumerating every set of tables with the strata's margins."""
    supports, pmfs = [], []
    for k_a, n_a, k_b, n_b in strata:
        k = k_a + k_b
        support = range(max(0, k - n_b), min(n_a, k) + 1)
        supports.append(list(support))
        pmfs.append({x: stats.hypergeom.pmf(x, n_a + n_b, k, n_a) for x in support})
    totals = {}
    for choice in itertools.product(*supports):
        probability = math.prod(pmfs[i][x] for i, x in enumerate(choice))
        totals[sum(choice)] = totals.get(sum(choice), 0.0) + probability
    observed = sum(s[0] for s in strata)
    return sum(p for p in totals.values() if p <= totals[observed] * (1 + 1e-7))


class ClopperPearson(unittest.TestCase):
    def test_the_ends_have_closed_forms(self):
        # 0 of n: the upper end solves (1 - p)^n = 0.025; n of n: the lower end p^n = 0.025.
        low, high = arrest_study.clopper_pearson(0, 8)
        self.assertEqual(low, 0.0)
        self.assertAlmostEqual(high, 1 - 0.025 ** (1 / 8), places=10)
        low, high = arrest_study.clopper_pearson(8, 8)
        self.assertAlmostEqual(low, 0.025 ** (1 / 8), places=10)
        self.assertEqual(high, 1.0)

    def test_the_interval_is_symmetric_in_successes_and_failures(self):
        low, high = arrest_study.clopper_pearson(3, 8)
        low_c, high_c = arrest_study.clopper_pearson(5, 8)
        self.assertAlmostEqual(low, 1 - high_c, places=12)
        self.assertAlmostEqual(high, 1 - low_c, places=12)
        self.assertLess(low, 3 / 8)
        self.assertGreater(high, 3 / 8)

    def test_no_runs_give_no_interval(self):
        self.assertTrue(all(math.isnan(x) for x in arrest_study.clopper_pearson(0, 0)))


class StratifiedExactTest(unittest.TestCase):
    def test_one_stratum_is_fishers_test(self):
        for table in [(7, 8, 1, 8), (4, 8, 4, 8), (0, 8, 6, 8), (2, 5, 6, 7)]:
            k_a, n_a, k_b, n_b = table
            _, fisher_p = stats.fisher_exact([[k_a, n_a - k_a], [k_b, n_b - k_b]])
            self.assertAlmostEqual(arrest_study.stratified_exact_test([table])[2], fisher_p,
                                   places=10, msg=str(table))

    def test_several_strata_equal_the_enumeration_of_their_tables(self):
        strata = [(6, 8, 2, 8), (3, 8, 1, 8), (8, 8, 5, 8), (1, 8, 0, 8)]
        observed, expected, p = arrest_study.stratified_exact_test(strata)
        self.assertEqual(observed, 18)
        self.assertAlmostEqual(expected, (8 + 4 + 13 + 1) / 2)
        self.assertAlmostEqual(p, brute_force_p(strata), places=12)
        self.assertLess(p, 0.01)

    def test_strata_without_variation_change_nothing(self):
        strata = [(6, 8, 2, 8), (3, 8, 1, 8)]
        p = arrest_study.stratified_exact_test(strata)[2]
        self.assertAlmostEqual(
            arrest_study.stratified_exact_test(strata + [(0, 8, 0, 8), (8, 8, 8, 8)])[2], p,
            places=12)

    def test_equal_groups_give_p_one(self):
        self.assertAlmostEqual(
            arrest_study.stratified_exact_test([(4, 8, 4, 8), (2, 8, 2, 8)])[2], 1.0, places=12)


if __name__ == "__main__":
    unittest.main()
