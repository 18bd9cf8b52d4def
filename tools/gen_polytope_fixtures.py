#!/usr/bin/env python3
"""Generate reference fixtures for tubesynth's polytope code.

Writes tests/fixtures/hull_<name>.json (convex hulls, reference: SciPy's Qhull,
cross-checked with pycddlib) and tests/fixtures/venum_<name>.json (vertex
enumeration, reference: pycddlib in exact rational arithmetic, cross-checked
with SciPy's HalfspaceIntersection, cdd in floating point and an LP test).

Deterministic: every case uses numpy.random.default_rng with its own fixed seed.

Usage:  python3 tools/gen_polytope_fixtures.py [--out tests/fixtures] [--only SUBSTR]

Tolerances used throughout (written down because the Rust tests will want the
same ones):
  * coordinates are compared per axis, relative to that axis' scale
    (max |coordinate| over the reference vertices): |x_j - y_j| <= 1e-9 * s_j;
  * a point v is on the row a x <= b when |a v - b| <= 1e-9 * sum_j |a_j| s_j;
  * two (unit-normal) facets are the same when their normals agree to 1e-9 and
    their offsets to 1e-9 * scale (scale = max |coordinate| of the points).
"""

import os

# one thread: the machine is small and shared with cargo builds
for _v in ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ.setdefault(_v, "1")

import argparse
import json
import math
import sys
from fractions import Fraction

import numpy as np
import scipy
from scipy.optimize import linprog
from scipy.spatial import ConvexHull, HalfspaceIntersection, cKDTree

import cdd

from fixture_io import qhull_version  # noqa: E402  (tools/ is on the path)

TOL = 1e-9
FORMAT = {"format": "tubesynth-fixture", "version": 1}


QHULL = qhull_version()
HULL_SOURCE = f"scipy.spatial.ConvexHull ({QHULL}, SciPy {scipy.__version__})"
CDD = f"pycddlib {cdd.__version__ if hasattr(cdd, '__version__') else ''}".strip()
try:
    from importlib.metadata import version as _pkg_version

    CDD = f"pycddlib {_pkg_version('pycddlib')}"
except Exception:  # pragma: no cover
    pass
VENUM_SOURCE = (
    f"{CDD} (cddlib, exact rational arithmetic on the exact binary values of the input), "
    f"cross-checked with scipy HalfspaceIntersection ({QHULL}) and cdd floating point; "
    "irredundant_rows from the vertices on each row, cross-checked by cdd canonicalize and by LP"
)

WARNINGS = []


def warn(msg):
    WARNINGS.append(msg)
    print("WARNING:", msg, file=sys.stderr)


# ----------------------------------------------------------------------------
# small helpers


def clean(x):
    """numpy array -> nested python lists of floats, with -0.0 turned into 0.0."""
    return (np.asarray(x, dtype=float) + 0.0).tolist()


def lexsort_rows(m):
    m = np.asarray(m, dtype=float)
    if len(m) == 0:
        return m
    order = sorted(range(len(m)), key=lambda i: tuple(m[i]))
    return m[order]


def axis_scale(pts):
    s = np.max(np.abs(pts), axis=0)
    s[s == 0] = 1.0
    return s


def dedup_points(pts, scale=None):
    """Cluster points closer than TOL*scale_j on every axis; keep the first of each."""
    pts = np.asarray(pts, dtype=float)
    if len(pts) == 0:
        return pts
    if scale is None:
        scale = axis_scale(pts)
    label = cluster(pts / scale, TOL)
    keep = sorted(set(label))
    return pts[keep]


def cluster(z, tol):
    """Greedy clustering: label[i] = lowest index of a point within tol (inf-norm) of
    the cluster's first point. Memory stays linear even when thousands coincide."""
    tree = cKDTree(z)
    label = np.full(len(z), -1)
    for i in range(len(z)):
        if label[i] >= 0:
            continue
        nb = np.asarray(tree.query_ball_point(z[i], tol, p=np.inf), dtype=int)
        nb = nb[label[nb] < 0]
        label[nb] = i
        label[i] = i
    return label


def same_point_sets(p, q, scale):
    p = np.asarray(p, dtype=float)
    q = np.asarray(q, dtype=float)
    if p.shape != q.shape:
        return False, math.inf
    if len(p) == 0:
        return True, 0.0
    tree = cKDTree(q / scale)
    d, _ = tree.query(p / scale, p=np.inf)
    tree2 = cKDTree(p / scale)
    d2, _ = tree2.query(q / scale, p=np.inf)
    err = max(d.max(), d2.max())
    return err <= 1e3 * TOL, float(err)


def affine_rank(pts, scale):
    pts = np.asarray(pts, dtype=float)
    if len(pts) <= 1:
        return 0
    z = (pts - pts[0]) / scale
    return int(np.linalg.matrix_rank(z, tol=1e-7))


def tight_mask(a, b, pts, scale):
    """mask[i, k]: point k lies on row i (a_i x = b_i) within tolerance."""
    a = np.asarray(a, dtype=float)
    b = np.asarray(b, dtype=float)
    slack = b[:, None] - a @ np.asarray(pts, dtype=float).T
    tol = TOL * (np.abs(a) @ scale) + 1e-300
    return np.abs(slack) <= tol[:, None], slack, tol


def write_case(outdir, fname, obj):
    path = os.path.join(outdir, fname)
    with open(path, "w") as f:
        json.dump(obj, f, separators=(",", ":"))
        f.write("\n")
    return path


def frac_rows(rows):
    return [[Fraction(float(x)) for x in r] for r in rows]


# ----------------------------------------------------------------------------
# convex hull cases


def merge_facets(eq, scale):
    """Merge Qhull's triangulated equations (unit normals) into distinct facets.

    Returns (a, b, groups) with a x <= b, groups[i] = list of equation indices."""
    a = eq[:, :-1]
    b = -eq[:, -1]
    key = np.hstack([a, (b / scale)[:, None]])
    label = cluster(key, TOL)
    groups = {}
    for i in range(len(eq)):
        groups.setdefault(int(label[i]), []).append(i)
    reps = sorted(groups)
    spread = 0.0
    for r in reps:
        g = groups[r]
        spread = max(spread, float(np.max(np.abs(key[g] - key[r]))))
    return a[reps], b[reps], [groups[r] for r in reps], spread


def cdd_hull_counts(points, exact):
    """(n_vertices, n_facets, vertices) from cdd: V-rep -> H-rep.

    cdd's double description output lists each facet once (its output rays are
    extreme by construction), so no canonicalize is needed; the vertices are the
    input points lying on n linearly independent cdd facets."""
    rows = [[1.0] + list(p) for p in points]
    nt = "fraction" if exact else "float"
    if exact:
        rows = frac_rows(rows)
    vm = cdd.Matrix(rows, number_type=nt)
    vm.rep_type = cdd.RepType.GENERATOR
    hm = cdd.Polyhedron(vm).get_inequalities()
    if hm.lin_set:
        raise RuntimeError("cdd finds the points not full-dimensional")
    h = np.array([[float(x) for x in hm[i]] for i in range(hm.row_size)])
    b, a = h[:, 0], -h[:, 1:]
    nrm = np.linalg.norm(a, axis=1)
    a, b = a / nrm[:, None], b / nrm
    pts = dedup_points(points, np.full(points.shape[1], float(np.max(np.abs(points))) or 1.0))
    scale = np.full(points.shape[1], float(np.max(np.abs(points))) or 1.0)
    mask, _, _ = tight_mask(a, b, pts, scale)
    n = points.shape[1]
    keep = [k for k in range(len(pts)) if np.linalg.matrix_rank(a[mask[:, k]], tol=1e-7) == n]
    return len(keep), len(a), pts[keep]


def hull_case(outdir, name, points, note=None, skip_cdd=False, analytic=None):
    points = np.asarray(points, dtype=float)
    n = points.shape[1]
    hull = ConvexHull(points)
    pscale = float(np.max(np.abs(points))) or 1.0
    a, b, groups, spread = merge_facets(hull.equations, pscale)
    # every input point must be inside every merged facet
    viol = float(np.max(a @ points.T - b[:, None]))
    if viol > TOL * pscale:
        warn(f"hull_{name}: a point violates a merged facet by {viol:g}")
    cand = dedup_points(points[np.unique(hull.vertices)], np.full(n, pscale))
    # keep only true vertices: the merged facets through them must span R^n
    scale = np.full(n, pscale)
    mask, _, _ = tight_mask(a, b, cand, scale)
    keep = [k for k in range(len(cand)) if np.linalg.matrix_rank(a[mask[:, k]], tol=1e-7) == n]
    dropped = len(cand) - len(keep)
    verts = cand[keep]
    # every merged facet must be a real facet (n affinely independent vertices on it)
    mask, _, _ = tight_mask(a, b, verts, scale)
    for i in range(len(a)):
        if mask[i].sum() < n or affine_rank(verts[mask[i]], scale) != n - 1:
            warn(f"hull_{name}: merged facet {i} is not a facet of the vertex set")
    src = HULL_SOURCE + "; facets: triangulated equations merged (normals within 1e-9)"
    if dropped:
        src += (
            f"; {dropped} Qhull vertices that lie on fewer than n independent facets "
            "(points on edges/faces) were dropped from 'vertices'"
        )
    if analytic is not None:
        av, aa, ab = analytic
        ok_v, _ = same_point_sets(lexsort_rows(av), lexsort_rows(verts), scale)
        ok_f = len(aa) == len(a)
        if ok_f:
            key_q = np.hstack([a, b[:, None]])
            key_a = np.hstack([aa, np.asarray(ab)[:, None]])
            ok_f, _ = same_point_sets(key_a, key_q, np.ones(n + 1) * max(1.0, pscale))
        if ok_v and ok_f:
            src += "; agrees with the analytic reference"
        else:
            warn(f"hull_{name}: Qhull disagrees with the analytic reference; writing the analytic one")
            src += "; Qhull merged/changed facets, so vertices and facets are the ANALYTIC reference"
            verts, a, b = np.asarray(av, float), np.asarray(aa, float), np.asarray(ab, float)
    if note:
        src += "; " + note
    # pycddlib cross-check
    cdd_msg = "skipped"
    exact_cdd = True
    cdd_pts = points
    if len(points) > 400:
        # exact cdd on 2000 points is too slow: drop the points that are inside
        # every Qhull facet by a wide margin (1e-6 * scale) before handing them over
        inner = np.min(b[:, None] - a @ points.T, axis=0) > 1e-6 * pscale
        cdd_pts = points[~inner]
    if not skip_cdd:
        try:
            nv, nf, cverts = cdd_hull_counts(cdd_pts, exact_cdd)
            ok_v, err = same_point_sets(lexsort_rows(cverts), lexsort_rows(verts), scale)
            if nv == len(verts) and nf == len(a) and ok_v:
                cdd_msg = f"ok ({'exact' if exact_cdd else 'float'})"
            else:
                cdd_msg = f"DISAGREE: cdd {nv} vertices {nf} facets"
                warn(
                    f"hull_{name}: cdd ({'exact' if exact_cdd else 'float'}) finds {nv} vertices / {nf} facets, "
                    f"Qhull {len(verts)} / {len(a)} (vertex sets match: {ok_v}); keeping Qhull's answer"
                )
                src += f"; NOTE: pycddlib found {nv} vertices / {nf} facets"
            if cdd_msg.startswith("ok"):
                src += f"; cross-checked with {CDD} ({'exact' if exact_cdd else 'float'}): same vertices and facet count"
                if len(cdd_pts) < len(points):
                    src += f" (cdd was given the {len(cdd_pts)} points not deep inside Qhull's hull)"
        except Exception as e:  # cdd failing is not fatal
            cdd_msg = f"cdd failed: {e}"
            warn(f"hull_{name}: {cdd_msg}")
    fa = np.hstack([a, b[:, None]])
    fa = lexsort_rows(fa)
    obj = dict(FORMAT)
    obj.update(
        name=name,
        kind="hull",
        dim=n,
        source=src,
        points=clean(points),
        vertices=clean(lexsort_rows(verts)),
        facets={"a": clean(fa[:, :-1]), "b": clean(fa[:, -1])},
        volume=float(hull.volume),
    )
    path = write_case(outdir, f"hull_{name}.json", obj)
    print(
        f"hull_{name}: dim {n}, {len(points)} points, {len(verts)} vertices, {len(a)} facets "
        f"(from {len(hull.equations)} simplices, spread {spread:.1e}), cdd {cdd_msg}, {os.path.getsize(path)} B"
    )


def hull_case_1d(outdir, name, x):
    x = np.asarray(x, dtype=float).reshape(-1)
    lo, hi = float(x.min()), float(x.max())
    obj = dict(FORMAT)
    obj.update(
        name=name,
        kind="hull",
        dim=1,
        source="computed by hand (Qhull does not do 1-D): vertices min and max, facets -x <= -min, x <= max",
        points=clean(x[:, None]),
        vertices=[[lo], [hi]],
        facets={"a": [[-1.0], [1.0]], "b": [-lo + 0.0, hi]},
        volume=hi - lo,
    )
    path = write_case(outdir, f"hull_{name}.json", obj)
    print(f"hull_{name}: dim 1, {len(x)} points, 2 vertices, 2 facets, {os.path.getsize(path)} B")


def in_ball(rng, m, n):
    g = rng.normal(size=(m, n))
    g /= np.linalg.norm(g, axis=1)[:, None]
    r = rng.random(m) ** (1.0 / n)
    return g * r[:, None]


def on_sphere(rng, m, n):
    g = rng.normal(size=(m, n))
    return g / np.linalg.norm(g, axis=1)[:, None]


def cube_corners(n):
    return np.array(np.meshgrid(*[[-1.0, 1.0]] * n, indexing="ij")).reshape(n, -1).T


def cube_facets(n):
    a = np.vstack([np.eye(n), -np.eye(n)])
    return a, np.ones(2 * n)


def hull_cases(outdir, only):
    def want(name):
        return only is None or only in f"hull_{name}"

    random_cases = [
        # name, generator, points, dim, seed
        ("ball_2d_50", in_ball, 50, 2, 201),
        ("sphere_2d_100", on_sphere, 100, 2, 202),
        ("ball_3d_100", in_ball, 100, 3, 301),
        ("sphere_3d_150", on_sphere, 150, 3, 302),
        ("ball_4d_100", in_ball, 100, 4, 401),
        ("sphere_4d_60", on_sphere, 60, 4, 402),
        ("ball_4d_2000", in_ball, 2000, 4, 403),
        ("ball_5d_40", in_ball, 40, 5, 501),
        ("sphere_5d_30", on_sphere, 30, 5, 502),
        ("ball_6d_24", in_ball, 24, 6, 601),
        ("sphere_6d_20", on_sphere, 20, 6, 602),
    ]
    for name, gen, m, n, seed in random_cases:
        if want(name):
            rng = np.random.default_rng(seed)
            pts = gen(rng, m, n)
            note = f"{gen.__name__} points, numpy default_rng({seed})"
            if m > 1000:  # keep the file small: short decimals
                pts = np.round(pts, 6)
                note += ", coordinates rounded to 6 decimals"
            hull_case(outdir, name, pts, note=note)
    for name, m, n, seed in [("cube_uniform_3d_300", 300, 3, 311), ("cube_uniform_4d_100", 100, 4, 411)]:
        if want(name):
            rng = np.random.default_rng(seed)
            hull_case(outdir, name, rng.uniform(-1, 1, size=(m, n)), note=f"uniform in [-1,1]^{n}, default_rng({seed})")

    # cube corners + face centres + edge midpoints + centre: vertices = corners, 2n facets
    for n in (3, 4):
        name = f"cube_with_face_edge_points_{n}d"
        if not want(name):
            continue
        pts = set()
        for p in np.array(np.meshgrid(*[[-1.0, 0.0, 1.0]] * n, indexing="ij")).reshape(n, -1).T:
            k = int(np.sum(p == 0))
            # corners (k=0), edge midpoints (k=1), face centres (k=n-1 for facets, 2-faces k=2), centre (k=n)
            if k in (0, 1, 2, n - 1, n):
                pts.add(tuple(p))
        pts = np.array(sorted(pts))
        rng = np.random.default_rng(700 + n)
        pts = pts[rng.permutation(len(pts))]
        fa, fb = cube_facets(n)
        hull_case(
            outdir,
            name,
            pts,
            note="[-1,1]^n corners, edge midpoints, 2-face and facet centres and the centre (shuffled)",
            analytic=(cube_corners(n), fa, fb),
        )

    # exact duplicates: extreme points repeated 2-3 times plus interior points
    for n, m, seed in ((3, 40, 801), (5, 30, 802)):
        name = f"duplicates_{n}d"
        if not want(name):
            continue
        rng = np.random.default_rng(seed)
        base = on_sphere(rng, m, n)
        reps = rng.integers(2, 4, size=m)
        pts = np.vstack([np.repeat(base, reps, axis=0), 0.3 * in_ball(rng, 5, n)])
        pts = pts[rng.permutation(len(pts))]
        hull_case(outdir, name, pts, note=f"{m} sphere points each repeated 2-3 times plus 5 interior points, default_rng({seed})")

    # many points on one facet: tetrahedron with 200 points on its base triangle
    name = "many_points_on_base_3d"
    if want(name):
        rng = np.random.default_rng(803)
        # every coordinate is a multiple of 2^-10 (or 2^-13 for z), so the points
        # lie EXACTLY on the base plane z = x/4 + y/8 and on its edges
        q = 1024.0

        def lift(xy):
            return np.column_stack([xy, xy[:, 0] / 4 + xy[:, 1] / 8])

        tri = lift(np.array([[0.0, 0.0], [2.0, 0.0], [0.0, 2.0]]))
        apex = np.array([[0.5, 0.5, 2.0]])
        xy = np.floor(rng.dirichlet([1, 1, 1], size=170)[:, 1:] * 2 * q) / q  # x, y >= 0, x + y <= 2
        t = np.floor(rng.random(30) * 2 * q) / q
        e = rng.integers(0, 3, size=30)
        edge = np.where(
            (e == 0)[:, None],
            np.column_stack([t, 0 * t]),
            np.where((e == 1)[:, None], np.column_stack([0 * t, t]), np.column_stack([t, 2 - t])),
        )
        base = lift(np.vstack([xy, edge]))
        inner = np.round((0.15 * in_ball(rng, 5, 3) + [0.5, 0.5, 0.6]) * q) / q
        pts = np.vstack([tri, apex, base, inner])
        pts = pts[rng.permutation(len(pts))]
        hull_case(
            outdir,
            name,
            pts,
            note="tetrahedron with 200 points on its base triangle, plane z = x/4 + y/8 (170 inside, 30 on its edges, "
            "all exactly representable), 5 interior points",
        )

    # 2-D regular 1000-gon
    name = "regular_1000gon_2d"
    if want(name):
        k = np.arange(1000)
        pts = np.stack([np.cos(2 * np.pi * k / 1000), np.sin(2 * np.pi * k / 1000)], axis=1)
        hull_case(outdir, name, pts, note="vertices (cos 2 pi k/1000, sin 2 pi k/1000)")

    # 3-D: two facets at an angle of 1e-6 rad
    name = "two_facets_1e-6rad_3d"
    if want(name):
        t = 2.0**-20  # atan(2^-20) = 9.54e-7 rad; a power of two keeps the points exact
        verts = np.array(
            [[x, y, 0.0] for x in (-1.0, 1.0) for y in (-1.0, 1.0)]
            + [[-1.0, y, 1.0] for y in (-1.0, 1.0)]
            + [[0.0, y, 1.0] for y in (-1.0, 1.0)]
            + [[1.0, y, 1.0 - t] for y in (-1.0, 1.0)]
        )
        rng = np.random.default_rng(804)
        # extra points on the two top facets and inside
        u = np.round(rng.uniform(-1, 1, size=(20, 2)) * 1024) / 1024
        top = np.stack([u[:, 0], u[:, 1], np.where(u[:, 0] <= 0, 1.0, 1.0 - t * u[:, 0])], axis=1)
        pts = np.vstack([verts, top, 0.5 * in_ball(rng, 10, 3) + [0, 0, 0.5]])
        pts = pts[rng.permutation(len(pts))]
        c = 1 / math.sqrt(1 + t * t)
        s = t * c
        fa = np.array(
            [[0, 0, -1.0], [-1.0, 0, 0], [1.0, 0, 0], [0, -1.0, 0], [0, 1.0, 0], [0, 0, 1.0], [s, 0, c]]
        )
        fb = np.array([0.0, 1, 1, 1, 1, 1, c])  # t x + z <= 1 normalised: sin x + cos z <= cos
        hull_case(
            outdir,
            name,
            pts,
            note="box [-1,1]^2 x [0,1] whose top is split into z <= 1 (x <= 0) and 2^-20 x + z <= 1 (x >= 0), "
            "an angle of atan(2^-20) = 9.54e-7 rad; "
            "20 extra points on the top facets, 10 inside",
            analytic=(verts, fa, fb),
        )

    # 8-D cube corners and cross-polytope
    name = "cube_8d"
    if want(name):
        fa, fb = cube_facets(8)
        hull_case(outdir, name, cube_corners(8), note="the 256 corners of [-1,1]^8", analytic=(cube_corners(8), fa, fb))
    name = "cross_polytope_8d"
    if want(name):
        pts = np.vstack([np.eye(8), -np.eye(8)])
        s = cube_corners(8)
        hull_case(
            outdir, name, pts, note="+-e_i, i = 1..8", analytic=(pts, s / math.sqrt(8), np.full(256, 1 / math.sqrt(8)))
        )

    # 1-D
    name = "line_1d"
    if want(name):
        rng = np.random.default_rng(805)
        x = np.concatenate([rng.uniform(-2.0, 3.0, size=25), [-2.5, 3.25, 3.25]])
        hull_case_1d(outdir, name, rng.permutation(x))


# ----------------------------------------------------------------------------
# vertex enumeration cases


def cdd_vertices(A, b, exact):
    rows = [[bi] + list(-ai) for ai, bi in zip(A, b)]
    nt = "fraction" if exact else "float"
    if exact:
        rows = frac_rows(rows)
    m = cdd.Matrix(rows, number_type=nt)
    m.rep_type = cdd.RepType.INEQUALITY
    g = cdd.Polyhedron(m).get_generators()
    verts, rays = [], 0
    for i in range(g.row_size):
        r = g[i]
        if float(r[0]) == 0.0 or i in g.lin_set:
            rays += 1
        else:
            verts.append([float(x) for x in r[1:]])
    m2 = m.copy()
    _, red = m2.canonicalize()
    kept = sorted(set(range(len(b))) - set(red))
    return np.array(verts), rays, kept


def chebyshev_center(A, b):
    norms = np.linalg.norm(A, axis=1)
    n = A.shape[1]
    res = linprog(
        np.r_[np.zeros(n), -1.0],
        A_ub=np.hstack([A, norms[:, None]]),
        b_ub=b,
        bounds=[(None, None)] * n + [(0, None)],
        method="highs",
    )
    return res.x[:n], res.x[n]


def lp_irredundant(A, b, groups_of_row, scale):
    """Row i is irredundant iff max a_i x over the other rows (without i's duplicates) exceeds b_i."""
    out = []
    n = A.shape[1]
    for i in range(len(b)):
        others = [j for j in range(len(b)) if groups_of_row[j] != groups_of_row[i]]
        # bound the LP by a slightly relaxed row i so it can't be unbounded
        Ao = np.vstack([A[others], A[i]])
        bo = np.r_[b[others], b[i] + 1.0 * (np.abs(A[i]) @ scale + abs(b[i]))]
        res = linprog(-A[i], A_ub=Ao, b_ub=bo, bounds=[(None, None)] * n, method="highs")
        val = -res.fun if res.status == 0 else math.inf
        out.append(val > b[i] + 1e-7 * (np.abs(A[i]) @ scale + abs(b[i])))
    return out


def venum_case(outdir, name, A, b, note, exact=True):
    A = np.asarray(A, dtype=float)
    b = np.asarray(b, dtype=float)
    m, n = A.shape
    verts, rays, cdd_kept = cdd_vertices(A, b, exact)
    if rays:
        raise RuntimeError(f"venum_{name}: unbounded ({rays} rays/lines)")
    scale = axis_scale(verts)
    verts = lexsort_rows(dedup_points(verts, scale))
    src = VENUM_SOURCE if exact else VENUM_SOURCE.replace("exact rational", "floating-point")
    # cross-check 1: cdd float
    if exact:
        fverts, _, fkept = cdd_vertices(A, b, False)
        ok, err = same_point_sets(lexsort_rows(dedup_points(fverts, scale)), verts, scale)
        if not ok:
            warn(f"venum_{name}: cdd float disagrees with cdd exact ({len(dedup_points(fverts, scale))} vs {len(verts)} vertices, err {err:g})")
            src += f"; NOTE: cdd in floating point found {len(dedup_points(fverts, scale))} vertices"
    # cross-check 2: HalfspaceIntersection
    hs_msg = "n/a (1-D)"
    if n >= 2:
        c, r = chebyshev_center(A, b)
        try:
            hs = HalfspaceIntersection(np.hstack([A, -b[:, None]]), c)
            hv = dedup_points(hs.intersections, scale)
            ok, err = same_point_sets(lexsort_rows(hv), verts, scale)
            hs_msg = "ok" if ok else f"DISAGREE ({len(hv)} vertices, err {err:.1e})"
            if not ok:
                warn(f"venum_{name}: HalfspaceIntersection finds {len(hv)} vertices, cdd {len(verts)} (max err {err:g})")
                src += f"; NOTE: HalfspaceIntersection found {len(hv)} vertices"
        except Exception as e:
            hs_msg = f"failed: {e}"
            warn(f"venum_{name}: HalfspaceIntersection failed: {e}")
    # irredundant rows from the vertices on each row
    mask, slack, tol = tight_mask(A, b, verts, scale)
    if np.min(slack / tol[:, None]) < -1.0:
        warn(f"venum_{name}: a vertex violates a row")
    is_facet = [mask[i].sum() >= n and affine_rank(verts[mask[i]], scale) == n - 1 for i in range(m)]
    # duplicate rows: same tight vertex set (for facets that identifies the hyperplane)
    norms = np.linalg.norm(A, axis=1)
    an = np.hstack([A / norms[:, None], (b / norms)[:, None]])
    groups_of_row = list(range(m))
    for i in range(m):
        for j in range(i):
            if groups_of_row[j] == j and np.all(np.abs(an[i] - an[j]) <= TOL * np.r_[np.ones(n), np.abs(an[i, :n]) @ scale + 1e-300]):
                groups_of_row[i] = j
                break
    irr = [i for i in range(m) if is_facet[i] and groups_of_row[i] == i]
    # facets with different row but the same vertex set would be a bug
    sets = {}
    for i in irr:
        key = tuple(np.nonzero(mask[i])[0])
        if key in sets:
            warn(f"venum_{name}: rows {sets[key]} and {i} have the same vertices but were not grouped")
        sets[key] = i
    # cross-check: cdd canonicalize keeps one row per facet (maybe not the lowest index)
    cdd_groups = sorted({groups_of_row[i] for i in cdd_kept})
    if cdd_groups != irr or len(cdd_kept) != len(irr):
        warn(f"venum_{name}: cdd canonicalize keeps rows {cdd_kept}, vertex count says {irr}")
        src += f"; NOTE: cdd canonicalize kept rows {cdd_kept}"
    # cross-check: LP
    lp = lp_irredundant(A, b, groups_of_row, scale)
    lp_irr = [i for i in range(m) if lp[i] and groups_of_row[i] == i]
    if lp_irr != irr:
        warn(f"venum_{name}: LP says irredundant rows {lp_irr}, vertex count says {irr}")
        src += f"; NOTE: LP test gave irredundant rows {lp_irr}"
    if n == 1:
        vol = float(verts.max() - verts.min())
    else:
        vol = float(ConvexHull(verts / scale).volume * np.prod(scale))
    if note:
        src += "; " + note
    obj = dict(FORMAT)
    obj.update(
        name=name,
        kind="vertex_enum",
        dim=n,
        source=src,
        h={"a": clean(A), "b": clean(b)},
        vertices=clean(verts),
        irredundant_rows=irr,
        volume=vol,
    )
    path = write_case(outdir, f"venum_{name}.json", obj)
    print(
        f"venum_{name}: dim {n}, {m} rows, {len(verts)} vertices, {len(irr)} irredundant rows, "
        f"HalfspaceIntersection {hs_msg}, {os.path.getsize(path)} B"
    )


def tangent_planes(rng, m, n):
    """m random unit normals with b = 1, resampled until the polytope is bounded."""
    for _ in range(1000):
        a = on_sphere(rng, m, n)
        # bounded iff max a_i x <= 1 has no ray: check each +-e_k direction is bounded by LP
        bounded = True
        for k in range(n):
            for s in (1.0, -1.0):
                res = linprog(-s * np.eye(n)[k], A_ub=a, b_ub=np.ones(m), bounds=[(None, None)] * n, method="highs")
                if res.status != 0:
                    bounded = False
                    break
            if not bounded:
                break
        if bounded:
            return a, np.ones(m)
    raise RuntimeError("could not make a bounded tangent-plane polytope")


def rotation(rng, n):
    q, r = np.linalg.qr(rng.normal(size=(n, n)))
    return q * np.sign(np.diag(r))


def venum_cases(outdir, only):
    def want(name):
        return only is None or only in f"venum_{name}"

    for n, m, seed in ((2, 10, 1201), (3, 30, 1301), (3, 100, 1302), (4, 40, 1401), (5, 40, 1501), (6, 24, 1601)):
        name = f"tangent_{n}d_{m}"
        if want(name):
            rng = np.random.default_rng(seed)
            A, b = tangent_planes(rng, m, n)
            venum_case(outdir, name, A, b, f"random unit normals a_i, b_i = 1, default_rng({seed})")

    name = "tangent_4d_20_redundant_duplicates"
    if want(name):
        rng = np.random.default_rng(1402)
        A, b = tangent_planes(rng, 20, 4)
        # vertices of the base polytope to make certainly-redundant rows
        v, _, _ = cdd_vertices(A, b, False)
        red = on_sphere(rng, 10, 4) * rng.uniform(0.5, 2.0, size=(10, 1))
        red_b = (red @ v.T).max(axis=1) * rng.uniform(1.05, 1.5, size=10) + 0.01
        dup_idx = [3, 7, 12]
        dups = np.vstack([A[3], 2.0 * A[7], 0.5 * A[12]])
        dups_b = np.array([b[3], 2.0 * b[7], 0.5 * b[12]])
        AA = np.vstack([A, red, dups])
        bb = np.r_[b, red_b, dups_b]
        perm = rng.permutation(len(bb))
        pos = np.argsort(perm)  # pos[old index] = new index
        pairs = ", ".join(f"{min(pos[i], pos[20 + 10 + k])}/{max(pos[i], pos[20 + 10 + k])}" for k, i in enumerate(dup_idx))
        venum_case(
            outdir,
            name,
            AA[perm],
            bb[perm],
            "20 tangent planes + 10 redundant rows (b above the max over the polytope) + 3 duplicates of rows "
            f"{dup_idx} (scaled by 1, 2, 0.5), rows shuffled, default_rng(1402); after the shuffle the "
            f"duplicate pairs are rows {pairs}",
        )

    for n in (3, 4, 6):
        name = f"cube_{n}d"
        if want(name):
            A, b = cube_facets(n)
            venum_case(outdir, name, A, b, f"[-1,1]^{n}")

    name = "square_pyramid_3d"
    if want(name):
        A = np.array([[0, 0, -1.0], [1, 0, 1], [-1, 0, 1], [0, 1, 1], [0, -1, 1]])
        b = np.array([0.0, 1, 1, 1, 1])
        venum_case(outdir, name, A, b, "base [-1,1]^2 x {0}, apex (0,0,1) where 4 facets meet")

    name = "cross_polytope_4d"
    if want(name):
        A = cube_corners(4)
        venum_case(outdir, name, A, np.ones(16), "sum s_i x_i <= 1 for all sign vectors s: 16 facets, vertices +-e_i (each on 8 facets)")

    name = "cube_3d_touching_rows"
    if want(name):
        A, b = cube_facets(3)
        extra = np.array([[1, 1, 1.0], [1, 1, 0], [-1, 0, -1], [1, -1, 1], [2, 0, 0]])
        eb = np.array([3.0, 2, 2, 3, 2])
        A = np.vstack([A[:3], extra[:2], A[3:], extra[2:]])
        b = np.r_[b[:3], eb[:2], b[3:], eb[2:]]
        venum_case(
            outdir,
            name,
            A,
            b,
            "[-1,1]^3 plus redundant rows x+y+z <= 3 and x-y+z <= 3 (touch at a vertex), x+y <= 2 and -x-z <= 2 "
            "(touch along an edge), 2x <= 2 (scaled duplicate of x <= 1)",
        )

    name = "nearly_parallel_1e-6rad_3d"
    if want(name):
        t = math.tan(1e-6)
        A, b = cube_facets(3)
        A = np.vstack([A, [t, 0, 1.0]])
        b = np.r_[b, 1.0]
        rng = np.random.default_rng(1303)
        R = rotation(rng, 3)
        shift = np.array([0.3, -0.2, 0.1])
        # rotate and shift: x' = R x + shift  =>  a R^T x' <= b + a R^T shift
        A2 = A @ R.T
        b2 = b + A2 @ shift
        venum_case(
            outdir,
            name,
            A2,
            b2,
            "[-1,1]^3 with the extra row tan(1e-6) x + z <= 1 (1e-6 rad from z <= 1, both irredundant), "
            "then rotated by a random rotation (default_rng(1303)) and shifted",
        )

    name = "nearly_parallel_1e-6rad_2d"
    if want(name):
        t = math.tan(1e-6)
        A = np.array([[1.0, 0], [-1, 0], [0, -1], [0, 1], [t, 1]])
        b = np.array([1.0, 1, 1, 1, 1])
        venum_case(outdir, name, A, b, "[-1,1]^2 with the extra row tan(1e-6) x + y <= 1")

    # scaled 2-D problems
    def polygon_rows(rng, k, center, radii):
        th = np.sort(rng.uniform(0, 2 * np.pi, size=k))
        u = np.stack([np.cos(th), np.sin(th)], axis=1)
        a = u / np.asarray(radii)  # tangent to the ellipse with these semi-axes
        s = rng.uniform(0.2, 5.0, size=(k, 1))  # not normalised
        a = a * s
        return a, a @ np.asarray(center) + s[:, 0]

    for name, center, radii, seed in (
        ("scaled_2d_large", [1.0e4, -2.5e4], [50.0, 50.0], 1203),
        ("scaled_2d_small", [3.0e-4, 1.0e-4], [2.0e-4, 2.0e-4], 1204),
        ("scaled_2d_aniso", [0.0, 0.0], [1.0e4, 1.0e-4], 1205),
    ):
        if want(name):
            rng = np.random.default_rng(seed)
            for _ in range(100):
                A, b = polygon_rows(rng, 12, center, radii)
                th = np.arctan2(A[:, 1] * radii[1], A[:, 0] * radii[0])
                gaps = np.diff(np.r_[np.sort(th), np.sort(th)[0] + 2 * np.pi])
                if gaps.max() < 0.9 * np.pi:
                    break
            venum_case(
                outdir,
                name,
                A,
                b,
                f"12 tangent lines of the ellipse centred at {center} with semi-axes {radii}, rows scaled by "
                f"random factors in [0.2, 5], default_rng({seed})",
            )

    name = "interval_1d"
    if want(name):
        A = np.array([[1.0], [-2.0], [3.0], [-1.0], [1.0]])
        b = np.array([2.0, 1.0, 9.0, 0.5, 2.0])
        venum_case(outdir, name, A, b, "x <= 2, -2x <= 1, 3x <= 9 (redundant), -x <= 0.5 (duplicate of -2x <= 1), x <= 2 (duplicate)")


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    here = os.path.dirname(os.path.abspath(__file__))
    ap.add_argument("--out", default=os.path.join(here, "..", "tests", "fixtures"))
    ap.add_argument("--only", default=None, help="only cases whose file name contains this")
    args = ap.parse_args()
    os.makedirs(args.out, exist_ok=True)
    print(f"{HULL_SOURCE}; {CDD}; numpy {np.__version__}")
    hull_cases(args.out, args.only)
    venum_cases(args.out, args.only)
    total = sum(os.path.getsize(os.path.join(args.out, f)) for f in os.listdir(args.out) if f.endswith(".json"))
    print(f"total size of {args.out}/*.json: {total} B")
    if WARNINGS:
        print(f"{len(WARNINGS)} warning(s):")
        for w in WARNINGS:
            print("  -", w)


if __name__ == "__main__":
    main()
