#!/usr/bin/env python3
"""Vertex enumeration of rounded facets: `tubesynth poly convert [--simplify TOL]` vs Qhull and cdd.

The issue: the hull of <= 120 random points in 6-D, its ~3650 facets rounded to 9 digits.  The
exact polytope of the rounded rows has a cluster of vertices near every original vertex
(~550 000 in all); `poly convert --simplify TOL` instead returns a few points whose hull is
within TOL * scale (two-sided Hausdorff) of the exact polytope and prints one JSON line
{"vertices", "distance", "scale", "tol", "rounds", "lps", "met"}.

Cases (seeded numpy.random.default_rng, the seed printed): Gaussian points (std 1 per axis),
6-D 120 (the headline), 6-D 60, 5-D 60, 4-D 40 (--quick: the 4-D and 5-D ones only; --sweep:
6-D with 7 to 15, 20, 25, 30, 40, 60, 90 and 120 points, the seed the point count but for 60 and 120).  Rows:
scipy.spatial.ConvexHull(points).equations [a, c] (a x + c <= 0), as a x <= b with b = -c,
every number of a and b rounded to 9 significant digits ('%.9g'), triangulated pieces kept
(not deduplicated).  Written as tubesynth-polytope JSON ({"dim", "h": {"a", "b"}}).

Timed on the same files in the same run (wall clock, time.perf_counter, median of --reps runs;
default 1 run for the 6-D 120-point case, 3 otherwise; a run longer than --max-rep-s stops the
repetitions):
  Qhull     scipy.spatial.HalfspaceIntersection(rows, interior point), in a forked child with
            a time limit (--peer-timeout, for all repetitions together).  The interior point is
            the Chebyshev centre (HiGHS LP), computed outside the timing.  Three option sets:
            SciPy's default (no option string: SciPy adds "Qx" for dim > 4), and the default
            plus "QJ" (joggle) and plus "Qt" (triangulated output); the strings passed are
            printed.  Counts: raw intersections, and classes at max-norm distance 1e-9 * scale
            (scale = max |coordinate| of the points).  Quality (outside the timing, as for every
            full enumeration): the worst row violation, and the original hull vertices' distance to
            the hull of the points (from the 5000 nearest points when there are more: an upper bound).
            "Qhull, first call" is the first repetition alone (default options), which meets the
            child's fresh heap as a process's one conversion does; /first = time over it.
  qhull H   Qhull's own program (`qhull H Qx Fp TO OUT < IN` for dim > 4, SciPy's options; `qhull H
            Fp` otherwise), as a process, like `poly convert`: it parses the rows (written with
            Python's shortest round-trip repr, so the same doubles) and the interior point from a
            text file and prints the intersections to a file (no fsync, which `poly convert`
            does).  Debian's qhull-bin (Qhull 2020.2, the version SciPy 1.17 bundles); skipped when
            `qhull` is not on PATH or with --no-qhull-cli.  /qhull H = time over it.
  cdd       pycddlib (float): cdd.Polyhedron(H-matrix).get_generators(), own time limit
            --cdd-timeout (it is very slow in 6-D: "timeout").  Float cdd loses most vertices on
            these rows (14 of 407 in 4-D): the quality columns show it.
  exact     `tubesynth poly convert IN -o OUT` (subprocess, so process start-up and file I/O are
            included); vertices = len(OUT["v"]).  --ours-timeout; --skip-exact.
  in-process  the same conversion timed inside `examples/polytope_timing` (--timing-bin, default
            target/release/examples/polytope_timing; `--reps` repetitions in one process, each from
            the raw rows to the minimal H and V, median), like Qhull's call inside its child: no
            start-up, parsing or output file.  Skipped when the binary is missing or with --skip-exact.
  simplify  `tubesynth poly convert --simplify TOL IN -o OUT` for TOL in --tols; the JSON line.
            A binary that does not know --simplify yet is reported ("unsupported").
The binaries are never built by this script (--bin, default target/release/tubesynth).

Checks of every simplify output, outside the timing, against the script's own data:
  viol    max over output points and rounded rows of (a x - b), must be <= 1e-9 * scale
          (the output lies in the exact polytope P, so its hull does);
  dorig   max over the original hull vertices of their Euclidean distance to conv(output), each
          must be <= distance + dP + 1e-9 * scale, where dP bounds the vertex's own distance to P (its
          distance to the hull of Qhull's or our exact points, the smaller; both lie in P up to
          ~1e-14): the vertices are up to ~5e-9 * scale outside P, more than the 1e-9 margin.
          "dorig lb" = max (distance - dP) is a lower bound of the true Hausdorff distance;
  dexact  the same over the vertices of our exact output, when it was run and has at most
          --check-exact-max vertices: with viol ~ 0 this IS the Hausdorff distance.
Distance to conv(V): nonnegative least squares on the translated points, min ||[(V - x)^T; w 1^T]
lam - [0; w]|| over lam >= 0 (scipy.optimize.nnls).  For any w > 0 the minimiser is a multiple of
the weights of the nearest point, so lam / sum(lam) gives a point of conv(V) whose distance to x
is an upper bound of the true distance, and equals it up to the solver's accuracy.

Usage:
    python3 tools/compare_simplify.py                     # all four cases (6d_120 alone: ~20 min)
    python3 tools/compare_simplify.py --quick --json /tmp/simplify.json
    python3 tools/compare_simplify.py --cases 6d_120 --skip-exact --tols 1e-6,1e-4,1e-3
    python3 tools/compare_simplify.py --quick --no-cdd --keep-inputs /tmp/simplify_inputs
"""

import os

# one BLAS thread: the machine is small; Qhull and cdd are single-threaded anyway
for _v in ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ.setdefault(_v, "1")

import argparse
import json
import multiprocessing as mp
import shutil
import statistics
import subprocess
import tempfile
import time

import numpy as np
from scipy.optimize import nnls
from scipy.spatial import ConvexHull, HalfspaceIntersection, cKDTree

# tools/ is on the path: Chebyshev LP, 1e-9 classes (cKDTree + components), table printing
from compare_polytope import chebyshev, cluster_count, print_aligned  # noqa: E402

try:
    import cdd
except ImportError:  # the cdd column becomes "n/a"
    cdd = None

ROOT = os.path.abspath(os.path.join(os.path.dirname(os.path.abspath(__file__)), ".."))
DEFAULT_BIN = os.path.join(ROOT, "target", "release", "tubesynth")
DEFAULT_TIMING_BIN = os.path.join(ROOT, "target", "release", "examples", "polytope_timing")
# name -> (dim, points, seed); seed 10 gives 3673 rows for the headline case (the issue: ~3650)
CASES = {"6d_120": (6, 120, 10), "6d_60": (6, 60, 1), "5d_60": (5, 60, 2), "4d_40": (4, 40, 3)}
# the 6-D sweep of docs/performance.md ("up to 120 points"), only with --cases or --sweep
SWEEP = {f"6d_{m}": (6, m, m) for m in (7, 8, 9, 10, 11, 12, 13, 14, 15, 20, 25, 30, 40, 90)}
QUICK = ("5d_60", "4d_40")
HEADLINE = "6d_120"
DIGITS = 9
PEER_NEAR = 5000  # dorig of a peer's points: from the 5000 nearest ones (an upper bound)
DEDUP_REL = 1e-9  # classes of intersections, and the margins of the checks, relative to scale


def round_sig(x):
    return np.vectorize(lambda v: float("%.*g" % (DIGITS, v)))(x)


def make_case(name, seed):
    n, m, s = CASES[name]
    s = s if seed is None else seed
    pts = np.random.default_rng(s).normal(size=(m, n))
    hull = ConvexHull(pts)
    a = round_sig(hull.equations[:, :-1])
    b = round_sig(-hull.equations[:, -1])
    xc, r = chebyshev(a, b)  # interior point for Qhull, outside all timings
    return {
        "case": name, "dim": n, "points": m, "seed": s, "a": a, "b": b,
        "hull_pts": pts[hull.vertices], "scale": float(np.max(np.abs(pts))), "interior": xc, "cheb_r": r,
    }


def max_violation(a, b, x, chunk=4000):
    """max over points x and rows of (a x - b); chunked (Qhull gives ~550 000 points in 6-D)."""
    worst = -np.inf
    for k in range(0, len(x), chunk):
        worst = max(worst, float(np.max(x[k : k + chunk] @ a.T - b)))
    return worst


def dist_to_hull(v, x, w=1.0):
    """Euclidean distance of x to conv(v) by NNLS on the translated points (see the docstring)."""
    u = v - x
    A = np.vstack([u.T, np.full(len(v), w)])
    lam, _ = nnls(A, np.r_[np.zeros(len(x)), w])
    lam /= lam.sum()
    return float(np.linalg.norm(lam @ u))


def max_dist_to_hull(v, xs, near=64):
    """max over the points xs of their distance to conv(v), exactly but fast: first upper bounds from
    the `near` nearest points of v, then full NNLS in decreasing order of the bound until no bound
    can beat the best full value (full <= bound)."""
    if len(v) <= near:
        return max(dist_to_hull(v, x) for x in xs)
    _, idx = cKDTree(v).query(xs, k=near)
    ub = np.array([dist_to_hull(v[i], x) for i, x in zip(idx, xs)])
    best = 0.0
    for j in np.argsort(-ub):
        if ub[j] <= best:
            break
        best = max(best, dist_to_hull(v, xs[j]))
    return best


def quality(c, x, near=PEER_NEAR):
    """viol/scale and dorig/scale (see the docstring) of a peer's (finite) points x, and each original
    vertex's distance (absolute).  With more than `near` points, the distances use the `near` points
    nearest to each original vertex: upper bounds."""
    if len(x) == 0:
        return {"viol": None, "dorig": None}
    if len(x) > near:
        _, idx = cKDTree(x).query(c["hull_pts"], k=near)
        each = [dist_to_hull(x[i], p) for i, p in zip(idx, c["hull_pts"])]
    else:
        each = [dist_to_hull(x, p) for p in c["hull_pts"]]
    return {"viol": max_violation(c["a"], c["b"], x) / c["scale"], "dorig": max(each) / c["scale"], "dorig_each": each}


# ----------------------------------------------------------------------------
# timing helpers


def in_child(fn, timeout):
    """fn() (returning a dict) in a forked child with a time limit; {"ok": False, ...} on failure."""
    ctx = mp.get_context("fork")
    parent, child = ctx.Pipe(duplex=False)

    def target():
        try:
            msg = dict(fn(), ok=True)
        except Exception as e:  # QhullError, cdd errors, ...
            msg = {"ok": False, "error": f"{type(e).__name__}: {' '.join(str(e).split())}"}
        child.send(msg)
        child.close()

    p = ctx.Process(target=target)
    p.start()
    child.close()
    msg, timed_out = None, not parent.poll(timeout)
    if not timed_out:
        try:
            msg = parent.recv()
        except EOFError:
            pass
    p.join(5)
    if p.is_alive():
        p.kill()
        p.join()
    if msg is None:
        return {"ok": False, "timeout": True, "error": f"timed out after {timeout:.0f} s"} if timed_out else {
            "ok": False, "error": f"child died (exit code {p.exitcode})"}
    return msg


def repeat(work, reps, max_s):
    """Run work() up to reps times (stop after a run longer than max_s); (last result, stats)."""
    times, res = [], None
    for _ in range(reps):
        t0 = time.perf_counter()
        res = work()
        times.append(time.perf_counter() - t0)
        if times[-1] > max_s:
            break
    return res, {"times": times, "median_s": statistics.median(times), "reps": len(times)}


def qhull_options(n, extra):
    """The option string passed: None = SciPy's default ("Qx" added by SciPy for n > 4)."""
    if extra is None:
        return None
    return ("Qx " if n > 4 else "") + extra


def peer_qhull(c, extra, reps, max_s, timeout):
    hs_rows = np.hstack([c["a"], -c["b"][:, None]])
    opts = qhull_options(c["dim"], extra)

    def fn():
        hs, st = repeat(lambda: HalfspaceIntersection(hs_rows, c["interior"], qhull_options=opts), reps, max_s)
        x = hs.intersections
        fin = np.all(np.isfinite(x), axis=1)
        st.update(raw=len(x), dedup=cluster_count(x[fin], DEDUP_REL * c["scale"]), nonfinite=int((~fin).sum()))
        return dict(st, **quality(c, x[fin]))

    return dict(in_child(fn, timeout), options=opts if opts is not None else "(default)")


def peer_qhull_cli(c, wdir, reps, max_s, timeout):
    """`qhull H [Qx] Fp` as a process, reps times, on the case's rows and interior point (see the docstring)."""
    exe = shutil.which("qhull")
    if exe is None:
        return {"ok": False, "skipped": True, "error": "qhull (the program) not on PATH"}
    n = c["dim"]
    inp, out = os.path.join(wdir, c["case"] + ".qhull_h.txt"), os.path.join(wdir, c["case"] + ".qhull_h.out")
    with open(inp, "w") as f:  # the feasible point, then a x + (-b) <= 0 row by row
        f.write(f"{n} 1\n" + " ".join(repr(float(x)) for x in c["interior"]) + "\n")
        f.write(f"{n + 1}\n{len(c['b'])}\n")
        for ai, bi in zip(c["a"], c["b"]):
            f.write(" ".join(repr(float(x)) for x in ai) + " " + repr(float(-bi)) + "\n")
    cmd = [exe, "H"] + (["Qx"] if n > 4 else []) + ["Fp", "TO", out]
    times = []
    for _ in range(reps):
        with open(inp) as fin:
            t0 = time.perf_counter()
            try:
                r = subprocess.run(cmd, stdin=fin, capture_output=True, text=True, timeout=timeout)
            except subprocess.TimeoutExpired:
                return {"ok": False, "timeout": True, "error": f"timed out after {timeout:.0f} s"}
            times.append(time.perf_counter() - t0)
        if r.returncode != 0:
            return {"ok": False, "error": f"exit {r.returncode}: {(r.stderr or r.stdout).strip()[:200]}"}
        if times[-1] > max_s:
            break
    x = np.loadtxt(out, skiprows=2, ndmin=2)
    fin = np.all(np.isfinite(x), axis=1)
    return {"ok": True, "times": times, "median_s": statistics.median(times), "reps": len(times), "raw": len(x),
            "dedup": cluster_count(x[fin], DEDUP_REL * c["scale"]), "options": " ".join(cmd[1:-2])}


def peer_cdd(c, reps, max_s, timeout):
    if cdd is None:
        return None
    rows = np.hstack([c["b"][:, None], -c["a"]]).tolist()  # b - a x >= 0

    def work():
        m = cdd.Matrix(rows, number_type="float")
        m.rep_type = cdd.RepType.INEQUALITY
        return cdd.Polyhedron(m).get_generators()

    def fn():
        g, st = repeat(work, reps, max_s)
        g = np.array([[float(t) for t in g[i]] for i in range(g.row_size)]).reshape(-1, c["dim"] + 1)
        x = g[g[:, 0] == 1.0, 1:]
        st.update(raw=len(x), dedup=cluster_count(x, DEDUP_REL * c["scale"]), rays=int(np.sum(g[:, 0] != 1.0)))
        return dict(st, **quality(c, x))

    return in_child(fn, timeout)


def run_ours(binary, args, reps, max_s, timeout):
    """`binary poly convert ARGS` reps times; the stats and the JSON line of the last run (if any)."""
    if not os.path.exists(binary):
        return {"ok": False, "error": f"binary missing: {binary}"}
    cmd = [binary, "poly", "convert"] + args
    times, r = [], None
    for _ in range(reps):
        t0 = time.perf_counter()
        try:
            r = subprocess.run(cmd, capture_output=True, text=True, timeout=timeout)
        except subprocess.TimeoutExpired:  # run() has killed the child
            return {"ok": False, "timeout": True, "error": f"timed out after {timeout:.0f} s"}
        times.append(time.perf_counter() - t0)
        if r.returncode != 0:
            err = (r.stderr or r.stdout).strip()
            out = {"ok": False, "error": f"exit {r.returncode}: {err.splitlines()[0][:200] if err else ''}"}
            if "unexpected argument" in err:
                out.update(unsupported=True, error="binary has no --simplify yet (unexpected argument)")
            return out
        if times[-1] > max_s:
            break
    out = {"ok": True, "times": times, "median_s": statistics.median(times), "reps": len(times),
           "bin_mtime": time.ctime(os.stat(binary).st_mtime)}  # the build (the tree is shared)
    for line in reversed(r.stdout.strip().splitlines()):
        if line.strip().startswith("{"):
            out["line"] = json.loads(line)
            break
    return out


def run_in_process(binary, c, inp_dir, reps, timeout):
    """`polytope_timing` on the case's rows: the conversion timed inside the process (median of reps)."""
    if not os.path.exists(binary):
        return {"ok": False, "skipped": True, "error": f"binary missing: {binary}"}
    inp = os.path.join(inp_dir, c["case"] + ".timing.json")
    with open(inp, "w") as f:
        json.dump({"case": c["case"], "op": "vertex_enum", "dim": c["dim"],
                   "h": {"a": c["a"].tolist(), "b": c["b"].tolist()}}, f)
    try:
        r = subprocess.run([binary, inp, "--reps", str(reps)], capture_output=True, text=True, timeout=timeout)
    except subprocess.TimeoutExpired:
        return {"ok": False, "timeout": True, "error": f"timed out after {timeout:.0f} s"}
    if r.returncode != 0:
        return {"ok": False, "error": f"exit {r.returncode}: {(r.stderr or r.stdout).strip()[:200]}"}
    line = json.loads(r.stdout.strip().splitlines()[-1])
    return {"ok": True, "median_s": line["median_s"], "min_s": line["min_s"], "raw": line["n_vertices"], "reps": reps}


def read_v(path):
    with open(path) as f:
        v = json.load(f).get("v")
    return np.asarray(v if v else [], dtype=float)


def check_simplify(c, v, line, exact_v, exact_max, d_p):
    """The independent checks of one simplify output (see the docstring).  d_p: an upper bound of each
    original vertex's distance to P (they are ~5e-9*scale outside it, more than the 1e-9 margin)."""
    s, d = c["scale"], line.get("distance", float("nan"))
    out = {"k_file": len(v), "k_line_ok": len(v) == line.get("vertices"),
           "viol": max_violation(c["a"], c["b"], v) / s if len(v) else None}
    tol_abs, fails = DEDUP_REL * s, []
    if not len(v) or out["viol"] * s > tol_abs:
        fails.append("viol")
    if len(v):
        each = np.array([dist_to_hull(v, x) for x in c["hull_pts"]])
        # dist(x, conv V) <= dist(x, P) + Hausdorff, so each - d_p is a lower bound of the true distance
        out.update(dorig=float(each.max()) / s, dorig_lb=float(np.max(each - d_p)) / s)
        if not np.all(each <= d + d_p + tol_abs):
            fails.append("dorig")
        if exact_v is not None and len(exact_v) <= exact_max:  # our exact vertices lie in P: no d_p
            out["dexact"] = max_dist_to_hull(v, exact_v) / s
            if out["dexact"] * s > d + tol_abs:
                fails.append("dexact")
    if not out["k_line_ok"]:
        fails.append("k")  # len(OUT["v"]) != the line's "vertices"
    if line.get("met") != (d <= line.get("tol", float("nan")) * line.get("scale", float("nan"))):
        fails.append("met")
    out.update(fails=fails, **{"pass": not fails})
    return out


# ----------------------------------------------------------------------------
# table


def secs(r):
    if r is None:
        return "n/a"
    if r.get("skipped"):
        return "skipped"
    if not r.get("ok"):
        return "unsupported" if r.get("unsupported") else "timeout" if r.get("timeout") else "FAIL"
    return f"{r['median_s']:.3g}"


def qhull_first(r):
    """The first of Qhull's repetitions (default options) alone: the call that meets a fresh heap in
    its child, as the one conversion of a `poly convert` process does."""
    if not r or not r.get("ok") or not r.get("times"):
        return None
    return {"ok": True, "median_s": r["times"][0], "options": r.get("options", "")}


def ratio(num, den):
    ok = num and den and num.get("ok") and den.get("ok") and den["median_s"] > 0
    return f"{num['median_s'] / den['median_s']:.3g}" if ok else "-"


def g(r, key, spec="d"):
    return format(r[key], spec) if r and r.get("ok") and r.get(key) is not None else "-"


def print_full(recs):
    """One row per (case, method): the full vertex enumerations."""
    t = [["case", "dim", "rows", "hull V", "method", "options", "s", "V raw", "V 1e-9", "viol/s", "dorig/s", "/Qhull",
          "/first", "/qhull H"]]
    for r in recs:
        head = [r["case"], str(r["dim"]), str(r["rows"]), str(r["hull_vertices"])]
        first = qhull_first(r.get("qhull"))
        for key, label in (("qhull", "Qhull"), ("qhull_first", "Qhull, first call"), ("qhull_QJ", "Qhull"),
                           ("qhull_Qt", "Qhull"), ("qhull_cli", "Qhull, qhull H (process)"), ("cdd", "cdd float"),
                           ("exact", "ours exact"),
                           ("in_process", "ours exact, in-process")):
            x = first if key == "qhull_first" else r.get(key)
            opts = x.get("options", "") if x else ""
            t.append(head + [label, opts, secs(x), g(x, "raw"), g(x, "dedup"), g(x, "viol", ".1e"), g(x, "dorig", ".1e"),
                             ratio(x, r["qhull"]), ratio(x, first), ratio(x, r.get("qhull_cli"))])
            head = ["", "", "", ""]
    print_aligned(t, left=(0, 4, 5))


def print_simplify(recs, tols):
    """One row per (case, TOL): --simplify and its checks."""
    t = [["case", "tol", "s", "V", "V/hullV", "V/Qh1e-9", "d/scale", "met", "rounds", "lps", "viol/s", "dorig/s",
          "dorig lb", "dexact/s", "checks", "/Qhull", "/exact"]]
    for r in recs:
        for tol in tols:
            sr = r["simplify"].get(tol)
            ln, ck = (sr or {}).get("line", {}), (sr or {}).get("check", {})
            k, d = ln.get("vertices"), ln.get("distance")
            qd = r["qhull"].get("dedup") if r["qhull"].get("ok") else None
            f = lambda key, spec=".1e": "-" if ck.get(key) is None else format(ck[key], spec)
            t.append([r["case"], tol, secs(sr), "-" if k is None else str(k),
                      "-" if k is None else f"{k / r['hull_vertices']:.3g}", "-" if k is None or not qd else f"{k / qd:.2g}",
                      "-" if d is None or not ln.get("scale") else f"{d / ln['scale']:.2e}", str(ln.get("met", "-")), str(ln.get("rounds", "-")),
                      str(ln.get("lps", "-")), f("viol"), f("dorig"), f("dorig_lb"), f("dexact"),
                      "-" if not ck else ("ok" if ck["pass"] else "FAIL:" + ",".join(ck["fails"])), ratio(sr, r["qhull"]), ratio(sr, r["exact"])])
    print_aligned(t, left=(0, 1))


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--quick", action="store_true", help=f"only the cases {', '.join(QUICK)}")
    ap.add_argument("--cases", help=f"comma-separated subset of {', '.join(list(CASES) + list(SWEEP))}")
    ap.add_argument("--sweep", action="store_true",
                    help="the 6-D hulls of 7 to 120 points (seed = the point count; 60 and 120 as in CASES)")
    ap.add_argument("--seed", type=int, help="one seed for every case instead of the fixed per-case seeds")
    ap.add_argument("--reps", type=int, help=f"repetitions (default 1 for {HEADLINE}, 3 otherwise)")
    ap.add_argument("--max-rep-s", type=float, default=60.0, help="stop repeating after a run this long")
    ap.add_argument("--tols", default="1e-6,1e-4", help="comma-separated --simplify tolerances")
    ap.add_argument("--bin", default=DEFAULT_BIN, help="our tubesynth binary (never built here)")
    ap.add_argument("--timing-bin", default=DEFAULT_TIMING_BIN,
                    help="examples/polytope_timing, for the in-process time (never built here)")
    ap.add_argument("--no-build", action="store_true", help="accepted for symmetry; this script never builds")
    ap.add_argument("--skip-exact", action="store_true", help="do not run the exact `poly convert`")
    ap.add_argument("--no-cdd", action="store_true", help="skip pycddlib")
    ap.add_argument("--no-qhull-cli", action="store_true", help="skip Qhull's own program (qhull H) as a process")
    ap.add_argument("--peer-timeout", type=float, default=600.0, help="time limit of each Qhull measurement")
    ap.add_argument("--cdd-timeout", type=float, default=120.0, help="time limit of the cdd measurement")
    ap.add_argument("--ours-timeout", type=float, default=900.0, help="time limit of each run of our binary")
    ap.add_argument("--check-exact-max", type=int, default=20000,
                    help="check distances from the exact vertices to the simplified hull up to this many")
    ap.add_argument("--keep-inputs", metavar="DIR", help="write inputs and outputs here (kept) instead of a temp dir")
    ap.add_argument("--json", metavar="OUT", help="write all records to this JSON file")
    args = ap.parse_args()

    if args.sweep:
        names = sorted(list(SWEEP) + ["6d_60", "6d_120"], key=lambda nm: int(nm.split("_")[1]))
    else:
        names = args.cases.split(",") if args.cases else list(QUICK if args.quick else CASES)
    CASES.update(SWEEP)
    for nm in names:
        if nm not in CASES:
            ap.error(f"unknown case {nm!r} (known: {', '.join(CASES)})")
    tols = [t.strip() for t in args.tols.split(",") if t.strip()]
    stamp = lambda: os.stat(args.bin).st_mtime_ns if os.path.exists(args.bin) else None
    stamp0 = stamp()
    startup = "-"
    if os.path.exists(args.bin):  # process start-up of the binary, to read the small cases' times against
        ts = []
        for _ in range(3):
            t0 = time.perf_counter()
            subprocess.run([args.bin, "--version"], capture_output=True)
            ts.append(time.perf_counter() - t0)
        startup = f"{1e3 * statistics.median(ts):.1f} ms"
    tmp = None if args.keep_inputs else tempfile.TemporaryDirectory(prefix="simplify_cmp_")
    wdir = args.keep_inputs or tmp.name
    os.makedirs(wdir, exist_ok=True)
    recs = []
    try:
        for nm in names:
            c = make_case(nm, args.seed)
            reps = args.reps or (1 if nm == HEADLINE else 3)
            rec = {k: c[k] for k in ("case", "dim", "points", "seed", "scale", "cheb_r")}
            rec.update(rows=len(c["b"]), hull_vertices=len(c["hull_pts"]), reps=reps)
            print(f"[{nm}] seed {c['seed']}: {c['points']} points in {c['dim']}-D, {rec['rows']} rows, "
                  f"{rec['hull_vertices']} hull vertices, scale {c['scale']:.4g}, Chebyshev r {c['cheb_r']:.4g}", flush=True)
            inp = os.path.join(wdir, nm + ".json")
            with open(inp, "w") as f:
                json.dump({"format": "tubesynth-polytope", "version": 1, "dim": c["dim"],
                           "h": {"a": c["a"].tolist(), "b": c["b"].tolist()}}, f)
            for key, extra in (("qhull", None), ("qhull_QJ", "QJ"), ("qhull_Qt", "Qt")):
                print(f"  Qhull {qhull_options(c['dim'], extra) or '(default)'} ...", flush=True)
                rec[key] = peer_qhull(c, extra, reps, args.max_rep_s, args.peer_timeout)
            print("  qhull H (a process) ...", flush=True)
            rec["qhull_cli"] = (None if args.no_qhull_cli
                                else peer_qhull_cli(c, wdir, reps, args.max_rep_s, args.peer_timeout))
            print("  cdd ...", flush=True)
            rec["cdd"] = None if args.no_cdd else peer_cdd(c, reps, args.max_rep_s, args.cdd_timeout)
            exact_v, rec["exact"] = None, {"ok": False, "skipped": True}
            if not args.skip_exact:
                print("  ours exact ...", flush=True)
                out = os.path.join(wdir, nm + ".exact.json")
                rec["exact"] = run_ours(args.bin, [inp, "-o", out], reps, args.max_rep_s, args.ours_timeout)
                if rec["exact"]["ok"]:
                    exact_v = read_v(out)
                    rec["exact"].update(raw=len(exact_v), dedup=cluster_count(exact_v, DEDUP_REL * c["scale"]),
                                        **quality(c, exact_v))
                print("  ours exact, in-process ...", flush=True)
                rec["in_process"] = run_in_process(args.timing_bin, c, wdir, reps, args.ours_timeout)
            # each original vertex's distance to P, bounded by its distance to conv(Qhull's / our exact points)
            # (both lie in P up to ~1e-14); 0 (the plain 1e-9 margin) when neither ran
            srcs = [np.array(r["dorig_each"]) for r in (rec["qhull"], rec["exact"]) if r and r.get("ok") and "dorig_each" in r]
            d_p = np.minimum.reduce(srcs) if srcs else np.zeros(len(c["hull_pts"]))
            rec["orig_to_P"] = float(d_p.max()) / c["scale"]
            print(f"  original hull vertices: up to {rec['orig_to_P']:.2g} * scale outside P", flush=True)
            rec["simplify"] = {}
            for tol in tols:
                print(f"  ours --simplify {tol} ...", flush=True)
                out = os.path.join(wdir, f"{nm}.simplify_{tol}.json")
                sr = run_ours(args.bin, ["--simplify", tol, inp, "-o", out], reps, args.max_rep_s, args.ours_timeout)
                if sr["ok"] and "line" not in sr:
                    sr = {"ok": False, "error": "no JSON line on stdout"}
                if sr["ok"]:
                    sr["check"] = check_simplify(c, read_v(out), sr["line"], exact_v, args.check_exact_max, d_p)
                rec["simplify"][tol] = sr
            for who in ["qhull", "qhull_QJ", "qhull_Qt", "qhull_cli", "cdd", "exact", "in_process"] + [f"simplify {t}" for t in tols]:
                r = rec["simplify"][who.split()[1]] if who.startswith("simplify") else rec.get(who)
                if r is not None and not r.get("ok") and not r.get("skipped"):
                    print(f"    {who}: {r['error'][:300]}", flush=True)
            recs.append(rec)
    finally:
        if tmp is not None:
            tmp.cleanup()

    print()
    print(f"s = wall-clock seconds, median of the reps (1 for {HEADLINE}, else 3, unless --reps); 'ours exact' runs as a\n"
          f"process (start-up and file I/O included; `--version` alone takes {startup}), 'in-process' inside polytope_timing\n"
          "(the conversion alone, as Qhull's call is timed); Qhull = HalfspaceIntersection given the\n"
          "Chebyshev centre, options as passed ('(default)': SciPy's, which adds Qx for dim > 4); V raw = points returned,\n"
          "V 1e-9 = their classes at max-norm distance 1e-9*scale (scale = max |coordinate| of the Gaussian points);\n"
          "viol/s = max (a x - b)/scale over the points and rounded rows; dorig/s = max distance/scale of the original hull\n"
          f"vertices to the hull of the points (NNLS; from the {PEER_NEAR} nearest points when there are more: an upper\n"
          "bound); /Qhull = time over Qhull's with default options (< 1: faster than Qhull); /first = over\n"
          "Qhull's first call alone (default options; a fresh heap in its child, as a process's one conversion);\n"
          "/qhull H = over Qhull's own program as a process (rows and intersections in text files, as ours in JSON)")
    print_full(recs)
    print()
    print("--simplify: s, V = vertices and d/scale = distance/scale as reported (the binary's scale), met as reported;\n"
          "V/hullV = over the Gaussian hull's vertex count, V/Qh1e-9 = over Qhull's 1e-9 classes; checks on the output file\n"
          "(over the script's scale): viol/s as above, dorig/s the original hull vertices' distance to conv(output),\n"
          "dorig lb = max of that minus each vertex's distance to P (a lower bound of the Hausdorff distance), dexact/s\n"
          "our exact vertices' distance to conv(output) (if run and <= --check-exact-max: the Hausdorff distance);\n"
          "checks ok = viol <= 1e-9, dorig <= distance + dist to P + 1e-9*scale, dexact <= distance + 1e-9*scale,\n"
          "k: len(v) = vertices, met = (distance <= tol*scale); FAIL: lists the failed ones; /Qhull, /exact = time ratios")
    if tols:
        print_simplify(recs, tols)
    if stamp0 != stamp():
        print(f"WARNING: {args.bin} changed during the run (rebuilt?): 'ours' times may mix two builds")
    if args.json:
        with open(args.json, "w") as f:
            json.dump({"bin": args.bin, "tols": tols, "startup": startup, "cases": recs}, f, indent=1)
        print(f"wrote {args.json}")


if __name__ == "__main__":
    main()
