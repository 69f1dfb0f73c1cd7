"""What the study scripts (fig2_panels.py, lammps_arrest.py) share to write their tables: CSV
fields read as numbers, numbers shown with a few significant digits ("-" for what is missing),
and files written atomically."""
import os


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
