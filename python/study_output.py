"""What the study scripts (fig2_panels.py, lammps_arrest.py, state_at_stop.py, ...) share to
write their tables: CSV fields read as numbers, numbers shown with a few significant digits ("-"
for what is missing), the output row at a given time, and files written atomically."""
import os

import numpy as np


def number(x):
    """A CSV field (or JSON value) as a float; None when empty or not a number."""
    try:
        return float(x)
    except (TypeError, ValueError):
        return None


def show(x, digits=4):
    x = number(x)
    return "-" if x is None else f"{x:.{digits}g}"


def write_atomically(path, text):
    """Writes to a temporary name beside `path`, syncs, and renames it into place."""
    tmp = f"{path}.tmp.{os.getpid()}"
    with open(tmp, "w") as out:
        out.write(text)
        out.flush()
        os.fsync(out.fileno())
    os.replace(tmp, path)


def row_at(times, t):
    """Index of the output row at time t (t_stop, t_c, t_arrest and t_end are row times, to
    round-off); ValueError when there is none."""
    k = int(np.argmin(np.abs(np.asarray(times) - t)))
    if abs(times[k] - t) > 1e-6 * max(1.0, abs(t)):
        raise ValueError(f"no output row at t = {t} (nearest {times[k]})")
    return k
