"""Helpers shared by the fixture generators: warnings collected for the final report, matrices
as lists of rows at full precision, and compact deterministic JSON output."""

import json
import os
import re
import sys

import numpy as np

WARNINGS = []


def warn(msg):
    WARNINGS.append(msg)
    print("WARNING: " + msg, file=sys.stderr)


def exit_status():
    """Print the warnings collected so far; 1 if there were any (the generator's exit status)."""
    if not WARNINGS:
        return 0
    print("%d WARNING(s):" % len(WARNINGS))
    for w in WARNINGS:
        print("  " + w)
    return 1


def mat(x):
    """numpy 2-D array -> list of rows of Python floats (full precision)."""
    x = np.asarray(x, dtype=float)
    assert x.ndim == 2 and np.all(np.isfinite(x))
    return [[float(v) for v in row] for row in x]


def write(path, obj):
    os.makedirs(os.path.dirname(path), exist_ok=True)
    with open(path, "w") as f:
        json.dump(obj, f, separators=(",", ":"))
        f.write("\n")
    print("wrote %s (%d bytes)" % (path, os.path.getsize(path)))


def qhull_version():
    """Qhull's version string as compiled into SciPy (read from the extension)."""
    try:
        import scipy.spatial._qhull as q

        with open(q.__file__, "rb") as f:
            m = re.search(rb"qhull_r [0-9.]+ \(([0-9.]+r?) [0-9/]+\)", f.read())
        if m:
            return "Qhull " + m.group(1).decode()
    except Exception:  # pragma: no cover - best effort only
        pass
    return "Qhull bundled with SciPy"


def in_ball(rng, m, n):
    """m points uniform in the unit ball of R^n."""
    g = rng.normal(size=(m, n))
    g /= np.linalg.norm(g, axis=1)[:, None]
    return g * (rng.random(m) ** (1.0 / n))[:, None]


def on_sphere(rng, m, n):
    """m points uniform on the unit sphere of R^n."""
    g = rng.normal(size=(m, n))
    return g / np.linalg.norm(g, axis=1)[:, None]
