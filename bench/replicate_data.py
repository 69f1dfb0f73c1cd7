#!/usr/bin/python3
"""Replicate an orthogonal LAMMPS data file (atom_style sphere) KX x KY x KZ times: the large
packings of the benchmark (N = 8e5 and 1e6 from the N = 1e5 packing) without a compaction of that
many spheres, which takes hours here.
Usage: bench/replicate_data.py IN OUT [KX [KY KZ]]   (default 2 2 2; one K means K K K)."""
import os
import sys


def main(argv):
    if len(argv) not in (3, 4, 6):
        sys.exit(__doc__)
    source, target = argv[1], argv[2]
    counts = [int(w) for w in argv[3:]] or [2]
    k = counts * 3 if len(counts) == 1 else counts
    if min(k) < 1:
        sys.exit(f"replicate_data.py: the copies per direction must be at least 1, got {k}")
    lines = open(source).read().split("\n")
    length = [None, None, None]
    atoms, velocities = [], []
    section = None
    for line in lines:
        words = line.split()
        if len(words) == 4 and words[2].endswith("lo") and words[3].endswith("hi"):
            axis = "xyz".index(words[2][0])
            if float(words[0]) != 0.0:
                sys.exit(f"replicate_data.py: {source}: {words[2]} = {words[0]}, expected 0")
            length[axis] = float(words[1])
        elif len(words) == 6 and words[3:] == ["xy", "xz", "yz"]:
            if any(float(w) != 0.0 for w in words[:3]):
                sys.exit(f"replicate_data.py: {source}: a tilted cell, only orthogonal ones")
        elif words[:1] in (["Atoms"], ["Velocities"]):
            section = words[0]
        elif section and len(words) >= 7:
            (atoms if section == "Atoms" else velocities).append(words)
    if None in length or not atoms:
        sys.exit(f"replicate_data.py: {source}: no box or no atoms")
    n = len(atoms)
    # Each copy's ids follow the previous copy's largest (ids need not be 1 ... n).
    id_step = max(int(w[0]) for w in atoms)
    copies = [(i, j, l) for i in range(k[0]) for j in range(k[1]) for l in range(k[2])]
    out = [f"{lines[0]}; replicated {k[0]}x{k[1]}x{k[2]} by bench/replicate_data.py", "",
           f"{n * len(copies)} atoms", "1 atom types", ""]
    out += [f"0 {k[a] * length[a]!r} {'xyz'[a]}lo {'xyz'[a]}hi" for a in range(3)]
    out += ["0 0 0 xy xz yz", "", "Atoms # sphere", ""]
    for c, shift in enumerate(copies):
        for w in atoms:
            r = [float(w[4 + a]) + shift[a] * length[a] for a in range(3)]
            out.append(" ".join([str(int(w[0]) + c * id_step), w[1], w[2], w[3]] + [repr(x) for x in r] +
                                ["0", "0", "0"]))
    if velocities:
        out += ["", "Velocities", ""]
    for c in range(len(copies)):
        for w in velocities:
            out.append(" ".join([str(int(w[0]) + c * id_step)] + w[1:7]))
    temporary = f"{target}.tmp.{os.getpid()}"
    with open(temporary, "w") as f:
        f.write("\n".join(out) + "\n")
    os.replace(temporary, target)


if __name__ == "__main__":
    main(sys.argv)
