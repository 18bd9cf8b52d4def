#!/usr/bin/env python3
"""Time tubesynth's polytope operations against SciPy (Qhull) and pycddlib.

Every case is generated with a seeded numpy rng, written to a temp dir as JSON,
given to our Rust example binary

    target/release/examples/polytope_timing INPUT.json --reps R

(which prints one JSON line {"case", "median_s", "min_s", "n_vertices", "n_facets"})
and then timed with the peers on the very same data in the same run.

Usage:
    python3 tools/compare_polytope.py [--no-build] [--quick] [--reps 5] [--json OUT]
                                      [--only SUBSTR] [--bin PATH] [--keep-inputs DIR]

Peers per operation (median of R runs, time.perf_counter):
  hull         Qhull: scipy.spatial.ConvexHull(points); cdd: V -> H with
               cdd.Polyhedron(...).get_inequalities() (float), only up to 1000 points
  vertex_enum  Qhull: HalfspaceIntersection(halfspaces, interior point 0);
               cdd: get_generators() (float)
  minkowski    Qhull: ConvexHull of all pairwise sums (the sums are part of the timing)
  pontryagin   Qhull: HalfspaceIntersection on b' = b - |A| w (vertices);
               cdd: b' = b - |A| w, then canonicalize (redundancy removal; facets)
  rounded_*    fixtures of tests/fixtures/rounded/ (9-digit Qhull facets and their
               17-digit "clean" controls): vertex enumeration (rounded_ve_<fixture>) and
               the difference by a small box (rounded_pd_<fixture>); Qhull only,
               HalfspaceIntersection given the Chebyshev centre, computed outside the
               timing (ours finds its interior point inside the timing). Printed in a
               table of their own, with Qhull's raw and deduplicated intersection counts
               and the fixture's exact (cdd rational) vertex count. --only rounded runs
               only these; --quick takes fewer of them.
Facet counts of Qhull are of MERGED facets (triangulated coplanar pieces counted once).
Each peer runs in a child process with a time limit (--peer-timeout); when a run is
longer than --max-peer-s the remaining repetitions are skipped (the "reps" column
says how many were done). cdd is slow on the 6-D hulls (about 8 minutes for 1000
points in a 6-D ball), hence its shorter default limit --cdd-timeout 120.
"""

import os

# one BLAS thread: the machine is small; Qhull and cdd are single-threaded anyway
for _v in ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ.setdefault(_v, "1")

import argparse
import json
import multiprocessing as mp
import statistics
import subprocess
import sys
import tempfile
import time
import traceback
import zlib

import glob

import numpy as np
from scipy.optimize import linprog
from scipy.sparse import coo_matrix
from scipy.sparse.csgraph import connected_components
from scipy.spatial import ConvexHull, HalfspaceIntersection, cKDTree

from fixture_io import in_ball, on_sphere  # noqa: E402  (tools/ is on the path)

try:
    import cdd
except ImportError:  # cdd columns become "n/a"
    cdd = None

ROOT = os.path.abspath(os.path.join(os.path.dirname(os.path.abspath(__file__)), ".."))
DEFAULT_BIN = os.path.join(ROOT, "target", "release", "examples", "polytope_timing")
ROUNDED_DIR = os.path.join(ROOT, "tests", "fixtures", "rounded")
# rounded fixtures per dimension: the most vertices (n_vertices) among the 9-digit ones, and
# clean (17-digit) controls, each with the 9-digit fixture of the same seed; (full, --quick)
ROUNDED_TOP = (3, 1)
ROUNDED_CLEAN = (3, 1)
ROUNDED_DIMS = (3, 4, 5, 6)


# ----------------------------------------------------------------------------
# inputs


def tangent_planes(rng, m, n):
    """m random unit normals, b = 1; resampled until bounded (checked by LP)."""
    for _ in range(1000):
        a = on_sphere(rng, m, n)
        ok = True
        for k in range(n):
            for s in (1.0, -1.0):
                r = linprog(-s * np.eye(n)[k], A_ub=a, b_ub=np.ones(m), bounds=[(None, None)] * n, method="highs")
                ok = ok and r.status == 0
        if ok:
            return a, np.ones(m)
    raise RuntimeError("no bounded tangent-plane polytope")


def case_rng(seed, name):
    return np.random.default_rng([seed, zlib.crc32(name.encode())])


def chebyshev(a, b):
    """Chebyshev centre and radius of {x : a x <= b} (one LP)."""
    m, n = a.shape
    nrm = np.linalg.norm(a, axis=1)
    c = np.zeros(n + 1)
    c[-1] = -1.0
    r = linprog(c, A_ub=np.hstack([a, nrm[:, None]]), b_ub=b, bounds=[(None, None)] * n + [(0, None)], method="highs")
    if r.status != 0:
        raise RuntimeError(f"Chebyshev LP failed: {r.message}")
    return r.x[:n], float(r.x[n])


def cluster_count(x, tol):
    """Number of classes of the points x under 'max-norm distance <= tol' (transitively)."""
    x = np.asarray(x, dtype=float)
    if len(x) == 0:
        return 0
    pairs = cKDTree(x).query_pairs(tol, p=np.inf, output_type="ndarray")
    g = coo_matrix((np.ones(len(pairs)), (pairs[:, 0], pairs[:, 1])), shape=(len(x), len(x)))
    return int(connected_components(g, directed=False)[0])


def select_rounded(quick):
    """Fixture names: per dimension the ROUNDED_TOP 9-digit fixtures with the most vertices,
    then ROUNDED_CLEAN clean controls (most vertices first), each after the 9-digit fixture of
    its seed."""
    fx = {}
    for f in sorted(glob.glob(os.path.join(ROUNDED_DIR, "*.json"))):
        with open(f) as fh:
            d = json.load(fh)
        fx[d["name"]] = d
    k = 1 if quick else 0
    out = []
    for n in ROUNDED_DIMS:
        key = lambda d: (-d["n_vertices"], d["name"])
        rnd = sorted((d for d in fx.values() if d["dim"] == n and d["digits"] == 9), key=key)
        cln = sorted((d for d in fx.values() if d["dim"] == n and d["digits"] == 17), key=key)
        names = [d["name"] for d in rnd[: ROUNDED_TOP[k]]]
        for d in cln[: ROUNDED_CLEAN[k]]:
            names += ["rounded_" + d["name"][len("clean_") :], d["name"]]
        for name in names:
            if name in fx and name not in out:
                out.append(name)
    return [fx[name] for name in out]


def make_rounded_cases(quick):
    """rounded_ve_<fixture> (vertex enumeration) and rounded_pd_<fixture> (minus the box
    |x_j| <= w, w = min(0.01 extent, 0.25 r / sqrt(n)), r the Chebyshev radius: the centre
    stays at least 0.75 r inside). Keys starting with '_' are for the peer and the table only
    (not written to the binary's input)."""
    cases = []
    for d in select_rounded(quick):
        n = d["dim"]
        a = np.asarray(d["h"]["a"], dtype=float)
        b = np.asarray(d["h"]["b"], dtype=float)
        xc, r = chebyshev(a, b)
        verts = np.asarray(d["vertices"], dtype=float)
        info = {
            "fixture": d["name"],
            "digits": d["digits"],
            "n_rows": len(b),
            "cheb_r": r,
            "ref_vertices": d["n_vertices"],
            "ref_vertices_1e9": cluster_count(verts, 1e-9 * d["scale"]),
        }
        cases.append({"case": "rounded_ve_" + d["name"], "op": "vertex_enum", "dim": n, "h": d["h"], "_interior": xc.tolist(), "_info": info})
        w = min(0.01 * d["extent"], 0.25 * r / np.sqrt(n))
        bb = b - np.abs(a) @ np.full(n, w)
        xw, rw = chebyshev(a, bb)
        if rw <= 0:
            raise RuntimeError(f"{d['name']}: the difference by the box {w:.3g} is empty")
        info = dict(info, ref_vertices=None, ref_vertices_1e9=None, box=w, box_rel=w / d["extent"], cheb_r=rw)
        cases.append({"case": "rounded_pd_" + d["name"], "op": "pontryagin", "dim": n, "h": d["h"], "box": [w] * n, "_interior": xw.tolist(), "_info": info})
    return cases


def make_cases(seed, quick):
    cases = []
    for n in (2, 3, 4, 6):
        for m in (1000, 10000):
            for kind, gen in (("ball", in_ball), ("sphere", on_sphere)):
                name = f"hull_{kind}_{n}d_{m}"
                if quick and n == 6 and m == 10000 and kind == "sphere":
                    continue
                pts = gen(case_rng(seed, name), m, n)
                cases.append({"case": name, "op": "hull", "dim": n, "points": pts.tolist()})
    for m in (20, 100, 400):
        name = f"venum_tangent_4d_{m}"
        a, b = tangent_planes(case_rng(seed, name), m, 4)
        cases.append({"case": name, "op": "vertex_enum", "dim": 4, "h": {"a": a.tolist(), "b": b.tolist()}})
    name = "minkowski_sphere_4d_50x50"
    rng = case_rng(seed, name)
    cases.append(
        {"case": name, "op": "minkowski", "dim": 4, "p": on_sphere(rng, 50, 4).tolist(), "q": on_sphere(rng, 50, 4).tolist()}
    )
    name = "pontryagin_tangent_4d_100_box0.05"
    a, b = tangent_planes(case_rng(seed, name), 100, 4)
    cases.append(
        {"case": name, "op": "pontryagin", "dim": 4, "h": {"a": a.tolist(), "b": b.tolist()}, "box": [0.05] * 4}
    )
    return cases + make_rounded_cases(quick)


# ----------------------------------------------------------------------------
# peers: each returns (callable that does the timed work, function computing counts
# from the callable's result)


def merged_facet_count(hull):
    eq = hull.equations
    scale = max(1.0, float(np.max(np.abs(hull.points))))
    key = np.hstack([eq[:, :-1], eq[:, -1:] / scale])
    return int(len(np.unique(np.round(key * 1e9), axis=0)))


def hs_vertex_count(hs):
    x = hs.intersections
    scale = max(1.0, float(np.max(np.abs(x))))
    return int(len(np.unique(np.round(x / scale * 1e9), axis=0)))


def hs_facet_count(hs):
    """Halfspaces that are vertices of the dual hull. Not hs.dual_vertices: in SciPy 1.17 that
    is np.unique(dual_facets) and raises ValueError when Qhull merged dual facets (ragged lists)."""
    return len({i for f in hs.dual_facets for i in f})


def cdd_matrix(rows, rep):
    m = cdd.Matrix(rows, number_type="float")
    m.rep_type = rep
    return m


def peer_qhull(case):
    op = case["op"]
    if op == "hull":
        pts = np.asarray(case["points"], dtype=float)

        def work():
            return ConvexHull(pts)

        def counts(h):
            return len(h.vertices), merged_facet_count(h)

        return work, counts
    if op == "minkowski":
        p = np.asarray(case["p"], dtype=float)
        q = np.asarray(case["q"], dtype=float)

        def work():
            s = (p[:, None, :] + q[None, :, :]).reshape(-1, p.shape[1])
            return ConvexHull(s)

        def counts(h):
            return len(h.vertices), merged_facet_count(h)

        return work, counts
    if op in ("vertex_enum", "pontryagin"):
        a = np.asarray(case["h"]["a"], dtype=float)
        b = np.asarray(case["h"]["b"], dtype=float)
        if op == "pontryagin":
            w = np.asarray(case["box"], dtype=float)
        # rounded cases: the Chebyshev centre, computed when the case was made (not timed)
        interior = np.asarray(case.get("_interior", np.zeros(a.shape[1])), dtype=float)

        def work():
            bb = b - np.abs(a) @ w if op == "pontryagin" else b
            return HalfspaceIntersection(np.hstack([a, -bb[:, None]]), interior)

        def counts(hs):
            if "_info" not in case:
                return hs_vertex_count(hs), hs_facet_count(hs)
            # rounded: classes at max-norm distance 1e-9 * max|x| (and the raw count)
            x = hs.intersections
            nv = cluster_count(x, 1e-9 * float(np.max(np.abs(x))))
            return nv, hs_facet_count(hs), {"n_intersections": int(len(x))}

        return work, counts
    return None


def peer_cdd(case):
    if cdd is None or "_info" in case:  # not on the rounded fixtures (Qhull only)
        return None
    op = case["op"]
    if op == "hull":
        pts = case["points"]
        if len(pts) > 1000:
            return None
        rows = [[1.0] + p for p in pts]

        def work():
            return cdd.Polyhedron(cdd_matrix(rows, cdd.RepType.GENERATOR)).get_inequalities()

        def counts(h):
            # DD output rows are the facets; the vertices are the points on >= n of them
            # with full rank (counted outside the timing)
            H = np.array([[float(x) for x in h[i]] for i in range(h.row_size)])
            P = np.asarray(pts, dtype=float)
            A, bb = -H[:, 1:], H[:, 0]
            nrm = np.linalg.norm(A, axis=1)
            A, bb = A / nrm[:, None], bb / nrm
            tight = np.abs(bb[:, None] - A @ P.T) <= 1e-9 * max(1.0, float(np.max(np.abs(P))))
            n = P.shape[1]
            nv = sum(1 for k in range(len(P)) if np.linalg.matrix_rank(A[tight[:, k]], tol=1e-7) == n)
            return nv, h.row_size - len(h.lin_set)

        return work, counts
    if op == "vertex_enum":
        a, b = case["h"]["a"], case["h"]["b"]
        rows = [[bi] + [-x for x in ai] for ai, bi in zip(a, b)]

        def work():
            return cdd.Polyhedron(cdd_matrix(rows, cdd.RepType.INEQUALITY)).get_generators()

        def counts(g):
            m = cdd_matrix(rows, cdd.RepType.INEQUALITY)
            _, red = m.canonicalize()  # facet count, outside the timing
            return g.row_size, len(rows) - len(red)

        return work, counts
    if op == "pontryagin":
        a = np.asarray(case["h"]["a"], dtype=float)
        b = np.asarray(case["h"]["b"], dtype=float)
        w = np.asarray(case["box"], dtype=float)

        def work():
            bb = b - np.abs(a) @ w
            m = cdd_matrix(np.hstack([bb[:, None], -a]).tolist(), cdd.RepType.INEQUALITY)
            m.canonicalize()
            return m

        def counts(m):
            g = cdd.Polyhedron(m).get_generators()  # vertex count, outside the timing
            return g.row_size, m.row_size - len(m.lin_set)

        return work, counts
    return None


def _child(conn, which, case, reps, max_s):
    try:
        work, counts = (peer_qhull if which == "qhull" else peer_cdd)(case)
        times = []
        res = None
        for _ in range(reps):
            t0 = time.perf_counter()
            res = work()
            times.append(time.perf_counter() - t0)
            if times[-1] > max_s:
                break
        c = counts(res)
        msg = {"ok": True, "times": times, "n_vertices": int(c[0]), "n_facets": int(c[1])}
        if len(c) > 2:
            msg.update(c[2])
        conn.send(msg)
    except Exception as e:
        conn.send({"ok": False, "error": f"{type(e).__name__}: {e}", "tb": traceback.format_exc()})
    conn.close()


def time_peer(which, case, reps, max_s, timeout):
    """Run the peer in a forked child (so a runaway Qhull/cdd can be stopped)."""
    getter = peer_qhull if which == "qhull" else peer_cdd
    if getter(case) is None:
        return None
    ctx = mp.get_context("fork")
    parent, child = ctx.Pipe(duplex=False)
    p = ctx.Process(target=_child, args=(child, which, case, reps, max_s))
    p.start()
    child.close()
    msg = None
    if parent.poll(timeout):
        try:
            msg = parent.recv()
        except EOFError:
            msg = None
    p.join(5)
    if p.is_alive():
        p.kill()
        p.join()
        if msg is None:
            return {"ok": False, "timeout": True, "error": f"timed out after {timeout:.0f} s"}
    if msg is None:
        return {"ok": False, "error": f"child died (exit code {p.exitcode})"}
    if msg["ok"]:
        msg["median_s"] = statistics.median(msg["times"])
        msg["min_s"] = min(msg["times"])
        msg["reps"] = len(msg["times"])
    return msg


# ----------------------------------------------------------------------------
# ours


def build(args):
    cmd = ["cargo", "build", "--release", "--example", "polytope_timing"]
    print("$", " ".join(cmd), flush=True)
    try:
        r = subprocess.run(cmd, cwd=ROOT)
        if r.returncode != 0:
            print(f"cargo build failed (exit {r.returncode}); continuing with the peers only", flush=True)
    except FileNotFoundError:
        print("cargo not found; continuing with the peers only", flush=True)


def run_ours(binary, path, reps, timeout):
    if not os.path.exists(binary):
        return {"ok": False, "error": f"binary missing: {binary}"}
    try:
        r = subprocess.run([binary, path, "--reps", str(reps)], capture_output=True, text=True, timeout=timeout)
    except subprocess.TimeoutExpired:
        return {"ok": False, "timeout": True, "error": f"timed out after {timeout:.0f} s"}
    except OSError as e:
        return {"ok": False, "error": str(e)}
    if r.returncode != 0:
        tail = (r.stderr or r.stdout).strip().splitlines()[-1:] or [""]
        return {"ok": False, "error": f"exit {r.returncode}: {tail[0][:200]}"}
    for line in reversed(r.stdout.strip().splitlines()):
        line = line.strip()
        if line.startswith("{"):
            try:
                d = json.loads(line)
                d["ok"] = True
                return d
            except json.JSONDecodeError:
                break
    return {"ok": False, "error": f"no JSON line in output: {r.stdout.strip()[:200]!r}"}


# ----------------------------------------------------------------------------
# table


def fmt_ms(r, spec=".2f"):
    """A result's median in ms, or why there is none (also used by compare_mrpi.py)."""
    if r is None:
        return "-"
    if not r.get("ok"):
        return "timeout" if r.get("timeout") else "FAIL"
    return format(1e3 * r["median_s"], spec)


def fmt_ratio(num, den):
    """median(num) / median(den), or "-" when either is missing (also used by compare_mrpi.py)."""
    if num is None or den is None or not num.get("ok") or not den.get("ok") or den["median_s"] <= 0:
        return "-"
    return f"{num['median_s'] / den['median_s']:.3g}"


def counts_str(r):
    if r is None or not r.get("ok"):
        return "-"
    return f"{r['n_vertices']}/{r['n_facets']}"


def same_counts(o, peers):
    """'yes'/'NO' per peer (Qhull/cdd), '-' where there is nothing to compare."""
    out = []
    for p in peers:
        if o is None or not o.get("ok") or p is None or not p.get("ok"):
            out.append("-")
        else:
            out.append("yes" if (o["n_vertices"], o["n_facets"]) == (p["n_vertices"], p["n_facets"]) else "NO")
    return "/".join(out)


def print_aligned(table, left=(0,)):
    """Print rows of strings as columns (the columns in `left` left-aligned), the first row a header."""
    w = [max(len(row[i]) for row in table) for i in range(len(table[0]))]
    for k, row in enumerate(table):
        print(" | ".join(x.ljust(w[i]) if i in left else x.rjust(w[i]) for i, x in enumerate(row)))
        if k == 0:
            print("-+-".join("-" * x for x in w))


def print_table(rows):
    hdr = ["case", "ours ms", "Qhull ms", "ours/Qhull", "cdd ms", "ours/cdd", "V/F ours", "V/F Qhull", "V/F cdd", "same Q/c", "reps Q/c"]
    table = [hdr]
    for r in rows:
        o, q, c = r["ours"], r["qhull"], r["cdd"]
        reps = f"{q.get('reps', '-') if q else '-'}/{c.get('reps', '-') if c else '-'}"
        table.append(
            [
                r["case"],
                fmt_ms(o),
                fmt_ms(q),
                fmt_ratio(o, q),
                fmt_ms(c),
                fmt_ratio(o, c),
                counts_str(o),
                counts_str(q),
                counts_str(c),
                same_counts(o, [q, c]),
                reps,
            ]
        )
    print_aligned(table)


def print_rounded_table(rows):
    """The rounded_* cases: Qhull's raw and deduplicated intersections, the fixture's exact count."""

    def get(r, k):
        return "-" if r is None or not r.get("ok") or r.get(k) is None else str(r[k])

    hdr = ["case", "dig", "rows", "box/ext", "ours ms", "Qhull ms", "ours/Qhull", "V ours", "V Qh raw", "V Qh 1e-9", "V exact", "V ex 1e-9", "F ours", "F Qhull", "reps"]
    table = [hdr]
    for r in rows:
        o, q, i = r["ours"], r["qhull"], r["info"]
        table.append(
            [
                r["case"],
                str(i["digits"]),
                str(i["n_rows"]),
                "-" if i.get("box") is None else f"{i['box_rel']:.2g}",
                fmt_ms(o, ".3f"),
                fmt_ms(q, ".3f"),
                fmt_ratio(o, q),
                get(o, "n_vertices"),
                get(q, "n_intersections"),
                get(q, "n_vertices"),
                "-" if i["ref_vertices"] is None else str(i["ref_vertices"]),
                "-" if i["ref_vertices_1e9"] is None else str(i["ref_vertices_1e9"]),
                get(o, "n_facets"),
                get(q, "n_facets"),
                str(q.get("reps", "-")) if q else "-",
            ]
        )
    print_aligned(table)


def group_name(r):
    if "info" in r:
        op = "vertex_enum" if r["op"] == "vertex_enum" else "pontryagin"
        return f"rounded {op}, {'9-digit' if r['info']['digits'] == 9 else 'clean (17-digit)'}"
    return r["op"]


def print_ratio_summary(rows):
    """ours/Qhull per group of cases: min, median, max."""
    groups = {}
    for r in rows:
        o, q = r["ours"], r["qhull"]
        if o and q and o.get("ok") and q.get("ok") and q["median_s"] > 0:
            groups.setdefault(group_name(r), []).append(o["median_s"] / q["median_s"])
    if not groups:
        return
    print("ours/Qhull by group: min .. max (median, cases)")
    w = max(len(g) for g in groups)
    for g, v in groups.items():
        print(f"  {g.ljust(w)}  {min(v):.3g} .. {max(v):.3g} (median {statistics.median(v):.3g}, {len(v)})")


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--reps", type=int, default=5, help="repetitions per measurement (median is reported)")
    ap.add_argument("--no-build", action="store_true", help="do not run cargo build first")
    ap.add_argument("--quick", action="store_true", help="skip the 6-D 10000-point sphere hull; fewer rounded fixtures")
    ap.add_argument("--json", metavar="OUT", help="write all results to this JSON file")
    ap.add_argument("--only", metavar="SUBSTR", help="only cases whose name contains SUBSTR")
    ap.add_argument("--bin", default=DEFAULT_BIN, help="our timing binary")
    ap.add_argument("--seed", type=int, default=20240601)
    ap.add_argument("--no-ours", action="store_true", help="time the peers only")
    ap.add_argument("--no-cdd", action="store_true", help="skip pycddlib")
    ap.add_argument("--max-peer-s", type=float, default=20.0, help="stop repeating a peer after a run this long")
    ap.add_argument("--peer-timeout", type=float, default=900.0, help="give up on Qhull after this many seconds")
    ap.add_argument("--cdd-timeout", type=float, default=120.0, help="give up on cdd after this many seconds")
    ap.add_argument("--ours-timeout", type=float, default=900.0, help="give up on our binary after this many seconds")
    ap.add_argument("--keep-inputs", metavar="DIR", help="write the input JSON files here (kept) instead of a temp dir")
    args = ap.parse_args()

    print(f"generating cases (seed {args.seed}) ...", flush=True)
    cases = make_cases(args.seed, args.quick)
    if args.only:
        cases = [c for c in cases if args.only in c["case"]]
    if not args.no_build and not args.no_ours:
        build(args)

    def bin_stamp():
        try:
            st = os.stat(args.bin)
            return (st.st_mtime_ns, st.st_size)
        except OSError:
            return None

    stamp0 = bin_stamp()
    tmp = None
    if args.keep_inputs:
        indir = args.keep_inputs
        os.makedirs(indir, exist_ok=True)
    else:
        tmp = tempfile.TemporaryDirectory(prefix="polytope_cmp_")
        indir = tmp.name
    rows = []
    try:
        for case in cases:
            path = os.path.join(indir, case["case"] + ".json")
            with open(path, "w") as f:
                json.dump({k: v for k, v in case.items() if not k.startswith("_")}, f)
            print(f"[{case['case']}] ours ...", end="", flush=True)
            ours = None if args.no_ours else run_ours(args.bin, path, args.reps, args.ours_timeout)
            print(" Qhull ...", end="", flush=True)
            q = time_peer("qhull", case, args.reps, args.max_peer_s, args.peer_timeout)
            print(" cdd ...", end="", flush=True)
            c = None if args.no_cdd else time_peer("cdd", case, args.reps, args.max_peer_s, args.cdd_timeout)
            print(" done", flush=True)
            for who, r in (("ours", ours), ("Qhull", q), ("cdd", c)):
                if r is not None and not r.get("ok"):
                    print(f"    {who} failed: {r.get('error')}", flush=True)
            row = {"case": case["case"], "op": case["op"], "dim": case["dim"], "ours": ours, "qhull": q, "cdd": c}
            if "_info" in case:
                row["info"] = case["_info"]
            rows.append(row)
    finally:
        if tmp is not None:
            tmp.cleanup()

    plain = [r for r in rows if "info" not in r]
    rounded = [r for r in rows if "info" in r]
    if plain:
        print()
        print(f"times: median of {args.reps} runs in ms; V/F = vertices/facets (Qhull facets merged); ratio < 1 means ours is faster")
        print_table(plain)
    if rounded:
        print()
        print(
            f"rounded fixtures (tests/fixtures/rounded/): median of {args.reps} runs in ms, ratio < 1 means ours is faster;\n"
            "rounded_ve = vertex enumeration, rounded_pd = minus the box |x_j| <= w (box/ext = w / extent);\n"
            "Qhull (HalfspaceIntersection) is GIVEN the Chebyshev centre (computed outside the timing), ours finds\n"
            "its interior point inside the timing; V Qh raw = Qhull's intersections, V Qh 1e-9 = those merged at\n"
            "max-norm distance 1e-9 * max|x|; V exact = the fixture's exact (cdd rational) vertices, V ex 1e-9 merged\n"
            "the same way; F Qhull = halfspaces that are dual vertices; cdd not run on these"
        )
        print_rounded_table(rounded)
    print()
    print_ratio_summary(rows)
    if not args.no_ours and stamp0 != bin_stamp():
        print(f"WARNING: {args.bin} changed during the run (rebuilt?): 'ours' times may mix two builds")
    if args.json:
        for r in rows:
            for k in ("qhull", "cdd"):
                if r[k] is not None:
                    r[k].pop("tb", None)
        with open(args.json, "w") as f:
            json.dump({"seed": args.seed, "reps": args.reps, "results": rows}, f, indent=1)
        print(f"wrote {args.json}")


if __name__ == "__main__":
    main()
