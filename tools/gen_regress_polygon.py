#!/usr/bin/env python3
"""Regression fixture tests/fixtures/regress/polygon_near_parallel_edges.json: the paper car's
2-D longitudinal tube Z (from sets/gao2014.tube.json), with its area computed by Qhull (SciPy
ConvexHull of the exact polygon, whose edges are the generators sorted by angle) and by the
zonotope formula 4 Σ_{i<j} |det(g_i, g_j)|. Needs numpy and scipy.

    python3 tools/gen_regress_polygon.py
"""
import json

import numpy as np
from scipy.spatial import ConvexHull

SET = "sets/gao2014.tube.json"
OUT = "tests/fixtures/regress/polygon_near_parallel_edges.json"


def main():
    d = json.load(open(SET))
    g_all = np.array(d["tube"]["blocks"][1]["generators"], float)
    g = g_all.copy()
    g[:, g[1] < 0] *= -1
    g = g[:, np.argsort(np.arctan2(g[1], g[0]))]
    pts = [-g.sum(1)]
    for c in g.T:
        pts.append(pts[-1] + 2 * c)
    for c in g.T[:-1]:
        pts.append(pts[-1] - 2 * c)
    hull = ConvexHull(np.array(pts))
    m = g_all.shape[1]
    det_sum = 4 * sum(
        np.abs(g_all[0, i] * g_all[1, i + 1 :] - g_all[1, i] * g_all[0, i + 1 :]).sum() for i in range(m)
    )
    out = {
        "source": f"the 2-D longitudinal tube Z of {SET} ({m} generators, centre 0); area by SciPy "
        "ConvexHull (Qhull) of the polygon's vertices, and 4 Σ_{i<j}|det(g_i, g_j)|. The first "
        "Polytope::volume skipped edges whose line a neighbouring vertex came within its incidence "
        "tolerance of and gave 0.016429 (12 % low).",
        "generators": g_all.tolist(),
        "qhull_area": hull.volume,
        "det_sum_area": float(det_sum),
        "qhull_vertices": len(hull.vertices),
    }
    json.dump(out, open(OUT, "w"))
    print(OUT, out["qhull_area"], out["det_sum_area"], out["qhull_vertices"])


if __name__ == "__main__":
    main()
