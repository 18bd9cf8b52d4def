#!/usr/bin/env python3
"""Time tubesynth's epsilon-mRPI set against a plain NumPy/SciPy peer.

Every case is written to a temp dir as JSON, given to our Rust example binary

    target/release/examples/mrpi_timing INPUT.json --reps R

(one JSON line {"case", "median_s", "min_s", "s", "alpha", "generators", "box_radii",
"support"}) and then computed by the peers on the very same data in the same run.
Algorithm (Rakovic et al. 2005): F(alpha, s) = (1-alpha)^-1 sum_{i<s} A^i W with the
smallest s such that A^s W in alpha W and alpha/(1-alpha) max_j h_{F_s}(+-e_j) <= eps.

Usage:
    python3 tools/compare_mrpi.py [--no-build] [--quick] [--reps 3] [--ours-reps 101]
                                  [--json OUT] [--timeout 60] [--only SUBSTR] [--bin PATH]

Peers (the whole computation is timed, from G on; median of R runs):
  explicit  vertices of W = G[-1,1]^m and its facets by scipy ConvexHull; s and alpha_s =
            max_i h_W((A^s)' a_i)/b_i with h from the vertices; then F_s as a V-polytope by
            repeated Minkowski sums (all pairwise vertex sums, pruned by ConvexHull after
            each sum), scaled by 1/(1-alpha), and its H-representation (ConvexHull).
  implicit  the same s and alpha, then h_{F(alpha,s)}(d) = sum_{i<s} h_W((A^i)' d)/(1-alpha)
            in the test directions only (no polytope; the fastest Python route).
The peers use the exact alpha_s; ours enlarges it by a relative 4e-9 (ALPHA_MARGIN).
Each peer runs in a forked child with a time limit (--timeout, the whole child) and an
address-space limit (--peer-mem-gb); after a run longer than --max-peer-s no more
repetitions are done. Agreement: max_d |h_ours(d) - h_peer(d)| / h_ours(d) <= 1e-6.
"""

import os

for _v in ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ.setdefault(_v, "1")

import argparse
import glob
import itertools
import json
import multiprocessing as mp
import resource
import statistics
import subprocess
import sys
import tempfile
import time
import traceback

import numpy as np
from scipy.spatial import ConvexHull

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from compare_polytope import fmt_ms, fmt_ratio, print_aligned, run_ours  # noqa: E402  (same JSON-line protocol)

ROOT = os.path.abspath(os.path.join(os.path.dirname(os.path.abspath(__file__)), ".."))
DEFAULT_BIN = os.path.join(ROOT, "target", "release", "examples", "mrpi_timing")
REL_TOL = 1e-6


def make_cases(quick):
    cases = []
    for path in sorted(glob.glob(os.path.join(ROOT, "tests", "fixtures", "mrpi", "*.json"))):
        d = json.load(open(path))
        for eps in (1e-2, 1e-4):
            cases.append({"case": f"{d['name']}_eps{eps:g}", "a": d["a"], "w_generators": d["w_generators"],
                          "epsilon": eps, "directions": d["directions"][:20], "dim": len(d["a"])})
    t = json.load(open(os.path.join(ROOT, "sets", "gao2014.tube.json")))
    idx = [0, 2, 3, 4]  # lateral error states; their rows of A_K and G do not touch states 1, 5
    if "matrices" in t:  # older set files store A_K = A_d + B_d K
        ak = np.asarray(t["matrices"]["ak"])
    else:
        ak = np.asarray(t["model"]["ad"]) + np.asarray(t["model"]["bd"]) @ np.asarray(t["gain"]["k"])
    a = ak[np.ix_(idx, idx)]
    g = np.asarray(t["disturbance"]["generators"])[np.ix_(idx, idx)]
    rng = np.random.default_rng(20240601)
    dirs = np.vstack([np.eye(4), -np.eye(4), rng.normal(size=(12, 4))])
    dirs /= np.linalg.norm(dirs, axis=1)[:, None]
    for eps in (1e-3, 1e-4):
        cases.append({"case": f"gao2014_lateral_eps{eps:g}", "a": a.tolist(), "w_generators": g.tolist(),
                      "epsilon": eps, "directions": dirs.tolist(), "dim": 4})
    if quick:  # the 2-D cases and one 4-D case
        cases = [c for c in cases if c["dim"] == 2 or c["case"] == "gao2014_lateral_eps0.001"]
    return cases


# ----------------------------------------------------------------------------
# peers


def find_s_alpha(a, g, eps, dirs=None, max_terms=100000):
    """Step 1: W's vertices/facets by Qhull, then s, alpha (and optionally sum_{i<s} h_W((A^i)'d))."""
    xi = np.array(list(itertools.product((-1.0, 1.0), repeat=g.shape[1])))
    hw = ConvexHull(xi @ g.T)
    v = hw.points[hw.vertices]  # vertices of W (rows)
    fa, fb = hw.equations[:, :-1], -hw.equations[:, -1]  # fa x <= fb
    n = a.shape[0]
    power = np.eye(n)
    h_axes = np.zeros(2 * n)  # h_{F_s}(e_j), h_{F_s}(-e_j)
    h_dirs = None if dirs is None else np.zeros(len(dirs))
    for s in range(1, max_terms + 1):
        p = power @ v.T  # A^{s-1} v for every vertex v (columns)
        h_axes += np.concatenate([p.max(axis=1), (-p).max(axis=1)])
        if dirs is not None:
            h_dirs += (dirs @ p).max(axis=1)
        power = a @ power
        alpha = float(np.max((fa @ power @ v.T).max(axis=1) / fb))
        if alpha < 1.0 and alpha / (1.0 - alpha) * h_axes.max() <= eps:
            return s, alpha, v, h_dirs
    raise RuntimeError(f"no s up to {max_terms}")


def peer_explicit(a, g, eps, progress):
    s, alpha, v, _ = find_s_alpha(a, g, eps)
    f = v
    term = np.eye(a.shape[0])
    for i in range(1, s):
        term = a @ term
        pts = (f[:, None, :] + (v @ term.T)[None, :, :]).reshape(-1, f.shape[1])
        f = pts[ConvexHull(pts).vertices]
        progress[0], progress[1] = i, len(f)
    h = ConvexHull(f / (1.0 - alpha))
    return {"s": s, "alpha": alpha, "vertices": h.points[h.vertices], "equations": h.equations}


def peer_implicit(a, g, eps, dirs):
    s, alpha, _, h_dirs = find_s_alpha(a, g, eps, dirs)
    return {"s": s, "alpha": alpha, "support": h_dirs / (1.0 - alpha)}


def _child(conn, which, case, reps, max_s, mem_gb, progress):
    try:
        if mem_gb > 0:
            lim = int(mem_gb * 2**30)
            resource.setrlimit(resource.RLIMIT_AS, (lim, lim))
        a, g = np.asarray(case["a"], dtype=float), np.asarray(case["w_generators"], dtype=float)
        dirs = np.asarray(case["directions"], dtype=float)
        times, res = [], None
        for _ in range(reps):
            t0 = time.perf_counter()
            if which == "explicit":
                res = peer_explicit(a, g, case["epsilon"], progress)
            else:
                res = peer_implicit(a, g, case["epsilon"], dirs)
            times.append(time.perf_counter() - t0)
            if times[-1] > max_s:
                break
        out = {"ok": True, "times": times, "s": res["s"], "alpha": res["alpha"]}
        if which == "explicit":  # support of the polytope, outside the timing
            out["support"] = (dirs @ res["vertices"].T).max(axis=1).tolist()
            out["n_vertices"], out["n_facets"] = len(res["vertices"]), len(res["equations"])
        else:
            out["support"] = res["support"].tolist()
        conn.send(out)
    except BaseException as e:  # MemoryError included
        conn.send({"ok": False, "error": f"{type(e).__name__}: {e}", "tb": traceback.format_exc()})
    conn.close()


def time_peer(which, case, reps, max_s, timeout, mem_gb):
    ctx = mp.get_context("fork")
    progress = ctx.Array("q", 2, lock=False)  # explicit: Minkowski sums done, vertices of F_i
    parent, child = ctx.Pipe(duplex=False)
    p = ctx.Process(target=_child, args=(child, which, case, reps, max_s, mem_gb, progress))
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
            return {"ok": False, "timeout": True, "error": f"timed out after {timeout:.0f} s "
                    f"(at Minkowski sum {progress[0]}, F has {progress[1]} vertices)"}
    if msg is None:
        return {"ok": False, "error": f"child died (exit code {p.exitcode})"}
    if msg["ok"]:
        msg["median_s"], msg["min_s"], msg["reps"] = statistics.median(msg["times"]), min(msg["times"]), len(msg["times"])
    return msg


def build():
    cmd = ["cargo", "build", "--release", "--example", "mrpi_timing"]
    print("$", " ".join(cmd), flush=True)
    try:
        if subprocess.run(cmd, cwd=ROOT).returncode != 0:
            print("cargo build failed; continuing with the existing binary (if any)", flush=True)
    except FileNotFoundError:
        print("cargo not found; continuing with the existing binary (if any)", flush=True)


# ----------------------------------------------------------------------------
# table


def rel_diff(o, p):
    if o is None or p is None or not o.get("ok") or not p.get("ok") or not o.get("support"):
        return None
    ho, hp = np.asarray(o["support"]), np.asarray(p["support"])
    return float(np.max(np.abs(ho - hp) / np.abs(ho)))


def print_table(rows):
    hdr = ["case", "eps", "s ours/expl/impl", "ours ms", "explicit ms", "expl/ours", "implicit ms",
           "impl/ours", "reldiff expl", "reldiff impl", "V expl"]
    table = [hdr]
    for r in rows:
        o, e, i = r["ours"], r["explicit"], r["implicit"]
        rd = [("-" if x is None else f"{x:.1e}" + ("" if x <= REL_TOL else " NO")) for x in (r["reldiff_explicit"], r["reldiff_implicit"])]
        table.append([r["case"], f"{r['epsilon']:g}", "/".join(str(x["s"]) if x and x.get("ok") else "-" for x in (o, e, i)), fmt_ms(o, ".3g"), fmt_ms(e, ".3g"),
                      fmt_ratio(e, o), fmt_ms(i, ".3g"), fmt_ratio(i, o), rd[0], rd[1],
                      str(e["n_vertices"]) if e and e.get("ok") else "-"])
    print_aligned(table)


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--reps", type=int, default=3, help="repetitions per peer measurement (median reported)")
    ap.add_argument("--ours-reps", type=int, default=101, help="repetitions inside our binary (it takes < 1 ms)")
    ap.add_argument("--no-build", action="store_true", help="do not run cargo build first")
    ap.add_argument("--quick", action="store_true", help="only the 2-D cases and one 4-D case, --timeout 20")
    ap.add_argument("--json", metavar="OUT", help="write all results to this JSON file")
    ap.add_argument("--only", metavar="SUBSTR", help="only cases whose name contains SUBSTR")
    ap.add_argument("--bin", default=DEFAULT_BIN, help="our timing binary")
    ap.add_argument("--timeout", type=float, default=None, help="give up on a peer after this many s (60; --quick 20)")
    ap.add_argument("--max-peer-s", type=float, default=10.0, help="stop repeating a peer after a run this long")
    ap.add_argument("--peer-mem-gb", type=float, default=8.0, help="address-space limit of a peer child (0: none)")
    ap.add_argument("--ours-timeout", type=float, default=300.0, help="give up on our binary after this many s")
    args = ap.parse_args()
    timeout = args.timeout if args.timeout is not None else (20.0 if args.quick else 60.0)

    t_start = time.perf_counter()
    cases = make_cases(args.quick)
    if args.only:
        cases = [c for c in cases if args.only in c["case"]]
    if not args.no_build:
        build()
    stamp = lambda: os.stat(args.bin).st_mtime_ns if os.path.exists(args.bin) else None  # noqa: E731
    stamp0, rows = stamp(), []
    with tempfile.TemporaryDirectory(prefix="mrpi_cmp_") as indir:
        for case in cases:
            path = os.path.join(indir, case["case"] + ".json")
            with open(path, "w") as f:
                json.dump({k: case[k] for k in ("case", "a", "w_generators", "epsilon", "directions")}, f)
            print(f"[{case['case']}] ours ...", end="", flush=True)
            ours = run_ours(args.bin, path, args.ours_reps, args.ours_timeout)
            print(" implicit ...", end="", flush=True)
            imp = time_peer("implicit", case, args.reps, args.max_peer_s, timeout, args.peer_mem_gb)
            print(" explicit ...", end="", flush=True)
            exp = time_peer("explicit", case, args.reps, args.max_peer_s, timeout, args.peer_mem_gb)
            print(" done", flush=True)
            for who, r in (("ours", ours), ("explicit", exp), ("implicit", imp)):
                if r is not None and not r.get("ok"):
                    print(f"    {who} failed: {r.get('error')}", flush=True)
                if r is not None:
                    r.pop("tb", None)
            rows.append({"case": case["case"], "dim": case["dim"], "epsilon": case["epsilon"], "ours": ours,
                         "explicit": exp, "implicit": imp, "reldiff_explicit": rel_diff(ours, exp),
                         "reldiff_implicit": rel_diff(ours, imp)})

    print()
    print(f"times: ours median of {args.ours_reps}, peers median of up to {args.reps} runs, in ms; ratio = peer/ours "
          f"(> 1: ours is faster); reldiff = max relative support difference to ours (tolerance {REL_TOL:g}); "
          f"peer timeout {timeout:g} s")
    print_table(rows)
    for r in rows:
        ss = {k: r[k]["s"] for k in ("ours", "explicit", "implicit") if r[k] and r[k].get("ok")}
        if len(set(ss.values())) > 1:
            print(f"WARNING: {r['case']}: s differs: {ss}")
        for k in ("explicit", "implicit"):
            x = r["reldiff_" + k]
            if x is not None and x > REL_TOL:
                print(f"WARNING: {r['case']}: {k} support differs from ours by {x:.2e} (relative)")
    if stamp() != stamp0:
        print(f"WARNING: {args.bin} changed during the run (rebuilt?): 'ours' times may mix two builds")
    print(f"total run time {time.perf_counter() - t_start:.1f} s")
    if args.json:
        with open(args.json, "w") as f:
            json.dump({"reps": args.reps, "ours_reps": args.ours_reps, "timeout_s": timeout, "results": rows}, f, indent=1)
        print(f"wrote {args.json}")


if __name__ == "__main__":
    main()
