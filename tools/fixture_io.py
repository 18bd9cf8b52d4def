"""Helpers shared by the fixture generators: warnings collected for the final report, matrices
as lists of rows at full precision, and compact deterministic JSON output."""

import json
import os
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
