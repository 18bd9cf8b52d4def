#!/usr/bin/env python3
"""Qhull's answer for tests/fixtures/regress/hull_lost_point_3d.json.

The 37 points were written by a development run of the (unreleased) `simplify` of the rounded
fixture tests/fixtures/rounded/rounded_3d_60pts_3000.json: its pulled LP maximisers in round 3,
with 5 pairs closer than 1e-9. This script recomputes the fixture's Qhull vertex count with SciPy's
ConvexHull and rewrites the `qhull_vertices` and `source` fields. Needs numpy and scipy.

    python3 tools/gen_regress_hull_3d.py
"""
import json

import numpy as np
from scipy.spatial import ConvexHull

PATH = "tests/fixtures/regress/hull_lost_point_3d.json"


def main():
    d = json.load(open(PATH))
    pts = np.array(d["points"], float)
    h = ConvexHull(pts)
    d["qhull_vertices"] = int(len(h.vertices))
    d["source"] = (
        "37 points in 3-D: the pulled LP maximisers of round 3 of a development `simplify` run on "
        "tests/fixtures/rounded/rounded_3d_60pts_3000.json (5 pairs closer than 1e-9). The default "
        "quickhull (dropped-orphan check only) lost a point 3.6e-3 outside a facet. Qhull (SciPy "
        "ConvexHull): %d vertices, %d triangulated facets." % (len(h.vertices), len(h.simplices))
    )
    json.dump(d, open(PATH, "w"))
    print(PATH, d["qhull_vertices"])


if __name__ == "__main__":
    main()
