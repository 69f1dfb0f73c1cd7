"""Tests of bench/replicate_data.py, which makes the benchmark's largest packings.

Run from the repository root: /usr/bin/python3 -m unittest discover -s python/tests -v
A small data file is written here, replicated, and read back: every copy is the original shifted
by whole cell lengths, with ids of its own, its velocities, and the cell grown to match.
"""
import os
import subprocess
import sys
import tempfile
import unittest

SCRIPT = os.path.join(os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__)))),
                      "bench", "replicate_data.py")

ATOMS = [  # id type diameter density x y z
    (7, 1, 1.0, 1.9, 0.5, 0.25, 1.0),
    (3, 1, 0.95, 1.9, 1.5, 1.75, 0.5),
    (12, 1, 1.05, 1.9, 0.25, 1.25, 1.75),
]
LENGTHS = (2.0, 2.5, 3.0)


def write_source(path, with_velocities=True):
    lines = ["a test packing", "", f"{len(ATOMS)} atoms", "1 atom types", ""]
    lines += [f"0 {LENGTHS[a]} {'xyz'[a]}lo {'xyz'[a]}hi" for a in range(3)]
    lines += ["0 0 0 xy xz yz", "", "Atoms # sphere", ""]
    lines += [" ".join(str(v) for v in atom) + " 0 0 0" for atom in ATOMS]
    if with_velocities:
        lines += ["", "Velocities", ""]
        lines += [f"{atom[0]} {atom[0] * 0.1} 0.2 0.3 0.4 0.5 {atom[0] * 0.01}" for atom in ATOMS]
    with open(path, "w") as f:
        f.write("\n".join(lines) + "\n")


def read(path):
    box, atoms, velocities, section = {}, {}, {}, None
    for line in open(path):
        words = line.split()
        if len(words) == 4 and words[3].endswith("hi"):
            box[words[2][0]] = float(words[1])
        elif words[:1] in (["Atoms"], ["Velocities"]):
            section = words[0]
        elif section == "Atoms" and len(words) == 10:
            atoms[int(words[0])] = [float(w) for w in words[1:7]]
        elif section == "Velocities" and len(words) == 7:
            velocities[int(words[0])] = [float(w) for w in words[1:]]
    return box, atoms, velocities


class ReplicateData(unittest.TestCase):
    def replicate(self, *counts):
        with tempfile.TemporaryDirectory() as d:
            source, target = os.path.join(d, "in.data"), os.path.join(d, "out.data")
            write_source(source)
            run = subprocess.run([sys.executable, SCRIPT, source, target, *map(str, counts)],
                                 capture_output=True, text=True)
            self.assertEqual(run.returncode, 0, run.stderr)
            self.assertEqual(sorted(os.listdir(d)), ["in.data", "out.data"])  # no temporary left
            return read(target)

    def test_every_copy_is_the_original_shifted_by_whole_cells(self):
        counts = (3, 2, 1)
        box, atoms, velocities = self.replicate(*counts)
        for a, axis in enumerate("xyz"):
            self.assertAlmostEqual(box[axis], counts[a] * LENGTHS[a])
        copies = counts[0] * counts[1] * counts[2]
        self.assertEqual(len(atoms), copies * len(ATOMS))
        self.assertEqual(set(atoms), set(velocities))
        # Each original sphere appears once per cell of the grid of copies, with its own size,
        # density and velocity.
        for atom in ATOMS:
            shifts = set()
            for values in atoms.values():
                if values[1] != atom[2]:
                    continue
                self.assertEqual(values[2], atom[3])
                shift = tuple(round((values[3 + a] - atom[4 + a]) / LENGTHS[a], 9)
                              for a in range(3))
                shifts.add(shift)
            self.assertEqual(shifts, {(i, j, k) for i in range(counts[0])
                                      for j in range(counts[1]) for k in range(counts[2])})
        for id_, v in velocities.items():
            original = [a for a in ATOMS if a[2] == atoms[id_][1]][0][0]
            self.assertAlmostEqual(v[0], original * 0.1)

    def test_one_count_means_the_same_in_every_direction(self):
        box, atoms, _ = self.replicate(2)
        self.assertEqual(len(atoms), 8 * len(ATOMS))
        self.assertAlmostEqual(box["z"], 2 * LENGTHS[2])

    def test_a_file_without_velocities_gets_no_velocities_section(self):
        with tempfile.TemporaryDirectory() as d:
            source, target = os.path.join(d, "in.data"), os.path.join(d, "out.data")
            write_source(source, with_velocities=False)
            run = subprocess.run([sys.executable, SCRIPT, source, target],
                                 capture_output=True, text=True)
            self.assertEqual(run.returncode, 0, run.stderr)
            self.assertNotIn("Velocities", open(target).read())
            self.assertEqual(len(read(target)[1]), 8 * len(ATOMS))

    def test_bad_counts_are_refused(self):
        with tempfile.TemporaryDirectory() as d:
            source = os.path.join(d, "in.data")
            write_source(source)
            run = subprocess.run([sys.executable, SCRIPT, source, os.path.join(d, "out.data"),
                                  "0"], capture_output=True, text=True)
            self.assertNotEqual(run.returncode, 0)
            self.assertIn("at least 1", run.stderr)
            self.assertFalse(os.path.exists(os.path.join(d, "out.data")))


if __name__ == "__main__":
    unittest.main()
