#!/usr/bin/env python3
"""Time tubesynth's nonlinear MPC step against CasADi + IPOPT on the same NLP, pair by pair.

Each case is written to a temp dir as a one-case JSON file per solver (and, for RTI, one file
per horizon) and given to

    target/release/examples/mpc_timing INPUT.json --reps R

(one JSON line per case: {"name", "median_s", "max_s", "built_median_s", "warm_median_s", "cost", "slack",
"status", "inputs", "states", ...}), in every round with "mode": "converged" (full SQP: the NLP
optimum our side finds; the cost is compared) and once with "mode": "rti" (its warm time is shown),
for each of our two QP solvers ("solver": "clarabel", the sparse interior-point solver, and
"dual_active_set", the condensed Goldfarb-Idnani solver and the runtime's default).
The peer states the same NLP (37) in CasADi (multiple shooting, states as variables) and solves
it with IPOPT from zero increments (dv = 0, eps = 0, states from the rollout with u = u_prev):
  min  sum_{k<Hp} |xi_k - xi_ref|_Q^2 + |u_k|_R^2 + |du_k|_S^2 + lambda eps
  s.t. xi_{k+1} = Ad xi_k + Bd u_k + Gamma (g(xi_k) + G(r_k)),  u_k = u_prev + sum_{i<=k} du_i,
       du_k = dv_{k // Hi} (k < Hc, else 0),  u_k in tightened U,  |dv_j| <= rate,  eps >= 0,
       a_i xi_k - sigma_i eps <= b_i and phi_o(s_k, e_y,k) >= 1 - eps  (k = 1..Hp).
All data come from sets/gao2014.tube.json (the .ron twin is what our binary reads).

Usage: python3 tools/compare_mpc.py [--no-build] [--quick] [--reps 5] [--ours-reps 21] [--rounds 3]
                                    [--json OUT] [--only SUBSTR] [--bin PATH] [--strict-bounds]
                                    [--solver clarabel|dual_active_set|both]
Times: ours = median of --ours-reps cold steps (fresh controller, solver setup included);
IPOPT = median of --reps solve calls of one nlpsol (its construction is not timed; wall
time of the call and IPOPT's own t_wall_total).
Pairing: the machine's speed drifts (up to 2x within seconds), so the two sides of a ratio
are timed back to back. Each of --rounds rounds walks the cases; per case it runs our binary
(converged, each solver) on that case alone and then IPOPT on it, and keeps both medians.
Reported: ours / built / IPOPT ms = median over rounds of the per-round medians; IPOPT/ours
(and IPOPT/built) = median over rounds of the per-round ratio, with the min-max of the
per-round IPOPT/ours ratios beside it. RTI is run once per horizon and solver, not paired.
Consistency: the cost of OUR inputs and slack under this script's cost must equal our
reported cost (relative 1e-9), else a WARNING; it and the cost comparison use the first
round (costs are deterministic; a round whose cost differs gets a WARNING).
"""

import os

for _v in ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ.setdefault(_v, "1")

import argparse
import json
import statistics
import subprocess
import sys
import tempfile
import time

import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from compare_polytope import print_aligned  # noqa: E402

try:
    import casadi as ca
except ImportError:
    sys.exit("casadi is missing: pip install casadi (or pip install -r tools/requirements.txt)")

ROOT = os.path.abspath(os.path.join(os.path.dirname(os.path.abspath(__file__)), ".."))
DEFAULT_BIN = os.path.join(ROOT, "target", "release", "examples", "mpc_timing")
SET_RON, SET_JSON = "sets/gao2014.tube.ron", os.path.join(ROOT, "sets", "gao2014.tube.json")
Q, R, S, LAMBDA, MAX_OBSTACLES = np.array([0, 0.1, 1, 1, 5, 0.0]), np.ones(3), np.ones(3), 1e4, 2
CHECK_TOL, COST_TOL = 1e-9, 1e-2  # consistency check; "costs agree" (relative to max(|cost|, 1))


class Problem:
    """The NLP data of a set file, with a NumPy rollout/cost for checks."""

    def __init__(self, path, hp, hc, hi):
        t = json.load(open(path))
        m = t["model"]
        self.ad, self.bd, self.gam = (np.array(m[k]) for k in ("ad", "bd", "gamma"))
        self.vbar, self.b, self.p = m["v_nominal"], m["b"], m["yaw_inertia"] / (m["mass"] * m["b"])
        self.c = 2 * m["b"] * m["cornering_stiffness"] / m["yaw_inertia"]
        self.sa, self.sb = np.array(t["tightened"]["state"]["a"]), np.array(t["tightened"]["state"]["b"])
        ia, ib = np.array(t["tightened"]["input"]["a"]), np.array(t["tightened"]["input"]["b"])
        assert np.allclose(ia, np.kron(np.eye(3), [[1.0], [-1.0]])), "input rows: +-u_j <= b"
        self.u_hi, self.u_lo = ib[0::2], -ib[1::2]
        self.rate = np.minimum(t["tightened"]["input_rate_hi"], -np.asarray(t["tightened"]["input_rate_lo"]))
        partner = [next(j for j in range(len(self.sb)) if np.array_equal(self.sa[j], -a)) for a in self.sa]
        self.sigma = np.maximum(0.5 * (self.sb + self.sb[partner]), 1e-6)  # every row has a partner here
        self.s_z, self.y_z = t["tube"]["s_z"], t["tube"]["y_z"]
        self.hp, self.hc, self.hi, self.nb, self.ref = hp, hc, hi, -(-hc // hi), np.array([0, self.vbar, 0, 0, 0, 0.0])
        # u_k = u_prev + sum_j M[k, j] dv_j, du_k = sum_j D[k, j] dv_j
        self.D = np.array([[1.0 if k < hc and k // hi == j else 0.0 for j in range(self.nb)] for k in range(hp)])
        self.M = np.cumsum(self.D, axis=0)

    def g(self, x, lib=np):
        vy, vx, r, epsi, dv = x[0], x[1], x[2], x[3], x[1] - self.vbar
        out = [-r * dv, r * vy - self.p * r * r, -self.c * (vy - (self.p + self.b) * r) * dv / (self.vbar * vx),
               0 * vy, dv * epsi, 0 * vy]
        return lib.vertcat(*out) if lib is ca else np.array(out)

    def f(self, x, u, r, lib=np):
        road = np.array([0, 0, 0, -r, 0, 0.0])
        if lib is ca:
            return ca.mtimes(ca.DM(self.ad), x) + ca.mtimes(ca.DM(self.bd), u) + ca.mtimes(ca.DM(self.gam), self.g(x, ca) + road)
        return self.ad @ x + self.bd @ u + self.gam @ (self.g(x) + road)

    def rollout(self, xi0, us, preview):
        xs = [np.asarray(xi0, float)]
        for k, u in enumerate(us):  # r_k = 0 past the preview
            xs.append(self.f(xs[-1], np.asarray(u), preview[k] if k < len(preview) else 0.0))
        return np.array(xs)

    def cost(self, xi0, u_prev, us, eps, preview):
        xs, us = self.rollout(xi0, us, preview), np.asarray(us)
        du = np.diff(np.vstack([u_prev, us]), axis=0)
        return float(np.sum(Q * (xs[:-1] - self.ref) ** 2) + np.sum(R * us**2) + np.sum(S * du**2) + LAMBDA * eps)

    def in_view(self, xi0, obstacles):  # as our controller: nearest not yet passed
        v = [o for o in obstacles if o[0] + o[2] + self.s_z >= xi0[5]]
        return sorted(v, key=lambda o: abs(o[0] - xi0[5]))[:MAX_OBSTACLES]


def phi(o, s, ey, sz, yz, lib=np):
    """(max(|s - s_o| - s_Z, 0)/a_o)^2 + (max(|e_y - y_o| - y_Z, 0)/b_o)^2 (C^1; fmax/fabs in CasADi)."""
    mx, ab = (ca.fmax, ca.fabs) if lib is ca else (max, abs)
    return (mx(ab(s - o[0]) - sz, 0) / o[2]) ** 2 + (mx(ab(ey - o[1]) - yz, 0) / o[3]) ** 2


def violation(pb, case, us, eps):
    """Largest violation of the hard and soft rows (with this eps) on the rollout of us."""
    us, obs = np.asarray(us), pb.in_view(case["xi0"], case.get("obstacles", []))
    xs = pb.rollout(case["xi0"], us, case.get("preview", []))
    dv = np.diff(np.vstack([case["u_prev"], us]), axis=0)[:: pb.hi][: pb.nb]
    v = [np.max(us - pb.u_hi), np.max(pb.u_lo - us), np.max(np.abs(dv) - pb.rate), -eps,
         np.max(xs[1:] @ pb.sa.T - pb.sb - pb.sigma * eps)]
    v += [1 - eps - phi(o, x[5], x[4], pb.s_z, pb.y_z) for o in obs for x in xs[1:]]
    return max(0.0, float(max(v)))


def build_ipopt(pb, case, strict=False):
    """nlpsol over w = (dv (3 nb), eps, x_1..x_Hp), its bounds and the initial guess."""
    hp, nb = pb.hp, pb.nb
    xi0, up = np.asarray(case["xi0"], float), np.asarray(case["u_prev"], float)
    pre = [case.get("preview", [])[k] if k < len(case.get("preview", [])) else 0.0 for k in range(hp)]
    obs = pb.in_view(xi0, case.get("obstacles", []))
    dv, eps, X = ca.SX.sym("dv", 3, nb), ca.SX.sym("eps"), ca.SX.sym("x", 6, hp)
    xs = [ca.DM(xi0)] + [X[:, k] for k in range(hp)]
    us = [ca.DM(up) + ca.mtimes(dv, ca.DM(pb.M[k])) for k in range(hp)]
    J, g, lbg, ubg = LAMBDA * eps, [], [], []
    for k in range(hp):
        du = us[k] - (us[k - 1] if k else up)
        J += ca.dot(ca.DM(Q), (xs[k] - pb.ref) ** 2) + ca.dot(ca.DM(R), us[k] ** 2) + ca.dot(ca.DM(S), du ** 2)
        g += [xs[k + 1] - pb.f(xs[k], us[k], pre[k], lib=ca), us[k]]
        lbg += [0.0] * 6 + list(pb.u_lo)
        ubg += [0.0] * 6 + list(pb.u_hi)
    for k in range(1, hp + 1):
        g += [ca.mtimes(ca.DM(pb.sa), xs[k]) - ca.DM(pb.sigma) * eps]
        g += [phi(o, xs[k][5], xs[k][4], pb.s_z, pb.y_z, lib=ca) + eps for o in obs]
        lbg += [-np.inf] * len(pb.sb) + [1.0] * len(obs)
        ubg += list(pb.sb) + [np.inf] * len(obs)
    w = ca.vertcat(ca.vec(dv), eps, ca.vec(X))
    opts = {"ipopt.print_level": 0, "print_time": False, "record_time": True, "ipopt.sb": "yes", "ipopt.tol": 1e-8,
            "ipopt.max_iter": 3000}
    if strict:  # IPOPT relaxes bounds by 1e-8 (relative); with lambda = 1e4 that shows in the cost
        opts.update({"ipopt.bound_relax_factor": 0.0, "ipopt.honor_original_bounds": "yes"})
    solver = ca.nlpsol("mpc", "ipopt", {"x": w, "f": J, "g": ca.vertcat(*g)}, opts)
    rb, inf = np.tile(pb.rate, nb), np.inf * np.ones(6 * hp)
    lbw, ubw = np.concatenate([-rb, [0.0], -inf]), np.concatenate([rb, [np.inf], inf])
    w0 = np.concatenate([np.zeros(3 * nb + 1), pb.rollout(xi0, [up] * hp, pre)[1:].ravel()])
    return solver, {"x0": w0, "lbx": lbw, "ubx": ubw, "lbg": np.array(lbg), "ubg": np.array(ubg)}


def run_ipopt(pb, case, reps, strict):
    t0 = time.perf_counter()
    solver, kw = build_ipopt(pb, case, strict)
    setup = time.perf_counter() - t0  # CasADi graph and nlpsol construction, not timed
    walls, ipopt_walls, evals = [], [], []
    for _ in range(max(reps, 1)):  # same x0 every time: no warm start
        t0, sol = time.perf_counter(), solver(**kw)
        walls.append(time.perf_counter() - t0)
        ipopt_walls.append((st := solver.stats()).get("t_wall_total", float("nan")))
        evals.append(sum(v for k, v in st.items() if k.startswith("t_wall_nlp_")))
    w = np.asarray(sol["x"]).ravel()
    dv, eps = w[: 3 * pb.nb].reshape(pb.nb, 3), max(float(w[3 * pb.nb]), 0.0)
    us = np.asarray(case["u_prev"]) + pb.M @ dv
    return {"ok": True, "median_s": statistics.median(walls), "ipopt_wall_s": statistics.median(ipopt_walls),
            "eval_wall_s": statistics.median(evals), "setup_s": setup, "status": st["return_status"], "success": bool(st["success"]),
            "iterations": st["iter_count"], "f": float(sol["f"]), "slack": eps, "inputs": us.tolist(),
            "cost": pb.cost(case["xi0"], case["u_prev"], us, eps, case.get("preview", [])),
            "violation": violation(pb, case, us, eps)}


def run_ours(binary, path, reps, timeout):
    """All JSON lines of one run of our binary, by case name (or {"error"})."""
    if not os.path.exists(binary):
        return {"error": f"binary missing: {binary}"}
    try:
        r = subprocess.run([binary, path, "--reps", str(reps)], capture_output=True, text=True, timeout=timeout, cwd=ROOT)
    except (subprocess.TimeoutExpired, OSError) as e:
        return {"error": str(e)}
    if r.returncode != 0:
        return {"error": f"exit {r.returncode}: {(r.stderr or r.stdout).strip()[-200:]}"}
    return {d["name"]: dict(d, ok=True) for d in (json.loads(x) for x in r.stdout.splitlines() if x.startswith("{"))}


def make_cases(vbar, quick):
    centre, zero = [0, vbar, 0, 0, 0, 0.0], [0, 0, 0.0]
    cases = [("straight", centre, zero, [], 0.0), ("offset", [0.1, 13.5, 0.05, 0.02, 1.0, 0.0], [0, 0.1, 0.0], [], 0.0),
             ("curve", centre, zero, [], 0.1), ("one_obstacle", centre, zero, [[14, 0.5, 4, 1.5]], 0.0),
             ("two_obstacles", centre, zero, [[14, 0.5, 4, 1.5], [40, -0.5, 4, 1.5]], 0.0),
             ("two_near", centre, zero, [[12, 0.6, 4, 1.5], [9, -2.5, 3, 1.0]], 0.0)]
    groups = [(16, 16, 2, ("straight", "offset", "one_obstacle", "two_near"))] if quick else \
        [(16, 16, 2, None), (32, 32, 2, ("straight", "one_obstacle"))]
    out = []
    for hp, hc, hi, names in groups:
        for name, xi0, up, obs, pre in cases:
            if names is None or name in names:
                out.append({"name": f"{name}_hp{hp}", "hp": hp, "hc": hc, "hi": hi, "xi0": xi0, "u_prev": up,
                            "obstacles": obs, "preview": [pre] * hp if pre else []})
    return out


def write_input(indir, solver, mode, cases, tag):
    """One input file of our binary: these cases (all of one Hp, Hc, Hi) in one mode, with one solver."""
    c0 = cases[0]
    path = os.path.join(indir, f"{solver}_{mode}_{tag}.json")
    with open(path, "w") as fh:
        json.dump({"set": SET_RON, "mode": mode, "hp": c0["hp"], "hc": c0["hc"], "hi": c0["hi"], "solver": solver,
                   "cases": [{k: c[k] for k in ("name", "xi0", "u_prev", "obstacles", "preview")} for c in cases]}, fh)
    return path


def ours_case(res, name):
    return res.get(name, {"ok": False, "error": res.get("error", "missing")})


def run_rti(args, indir, cases, solvers):
    """RTI warm times by (solver, case name): one call per horizon and solver; shown, not in a ratio, so not paired."""
    out = {}
    for h in sorted({(c["hp"], c["hc"], c["hi"]) for c in cases}):
        group = [c for c in cases if (c["hp"], c["hc"], c["hi"]) == h]
        for solver in solvers:
            print(f"[hp {h[0]}] ours ({solver}, rti) ...", flush=True)
            res = run_ours(args.bin, write_input(indir, solver, "rti", group, f"hp{h[0]}"), args.ours_reps,
                           args.ours_timeout)
            out.update({(solver, c["name"]): ours_case(res, c["name"]) for c in group})
    return out


def run_paired(args, indir, cases, solvers, problems):
    """rounds[r][case name] = {"ours": {solver: output}, "ipopt": output}. The machine's speed drifts within
    seconds, so in every round each case runs on our side alone and then at once on IPOPT's: the two times of
    one round's ratio are seconds apart, not a whole phase."""
    paths = {(s, c["name"]): write_input(indir, s, "converged", [c], c["name"]) for s in solvers for c in cases}
    rounds = []
    for r in range(args.rounds):
        rounds.append({})
        for c in cases:
            pb = problems.setdefault(c["hp"], Problem(SET_JSON, c["hp"], c["hc"], c["hi"]))
            print(f"[round {r + 1}/{args.rounds}] [{c['name']}] ours", end="", flush=True)
            ours = {}
            for s in solvers:
                ours[s] = ours_case(run_ours(args.bin, paths[(s, c["name"])], args.ours_reps, args.ours_timeout), c["name"])
                print(f" ({s}) {1e3 * ours[s]['median_s']:.3g} ms" if ours[s].get("ok") else f" ({s}) FAIL", end="",
                      flush=True)
            p = run_ipopt(pb, c, args.reps, args.strict_bounds)
            print(f", IPOPT {1e3 * p['median_s']:.3g} ms, {p['status']}, {p['iterations']} iterations", flush=True)
            rounds[-1][c["name"]] = {"ours": ours, "ipopt": p}
    return rounds


def median_of(xs):
    """Median of the rounds that have a value (None: our binary failed in that round)."""
    xs = [x for x in xs if x is not None]
    return statistics.median(xs) if xs else None


def spread(costs):
    """Largest relative difference of a case's cost over the rounds (0 if deterministic, as expected)."""
    costs = [x for x in costs if x is not None]
    return max(abs(x - costs[0]) / max(abs(costs[0]), 1.0) for x in costs) if costs else 0.0


def paired(outs, ipopt_s):
    """Per-round lists of one case and solver (None where our binary failed) and their medians over rounds;
    ratios are taken within a round, then the median over rounds."""
    ours_s = [o["median_s"] if o.get("ok") else None for o in outs]
    built_s = [o.get("built_median_s") if o.get("ok") else None for o in outs]
    ratio = [p / o if o else None for p, o in zip(ipopt_s, ours_s)]
    built_ratio = [p / b if b else None for p, b in zip(ipopt_s, built_s)]
    ok = [x for x in ratio if x is not None]
    return ({"ours_s": ours_s, "built_s": built_s, "ratio": ratio, "built_ratio": built_ratio},
            {"ours_s": median_of(ours_s), "built_s": median_of(built_s), "ratio": median_of(ratio),
             "ratio_min": min(ok, default=None), "ratio_max": max(ok, default=None),
             "built_ratio": median_of(built_ratio)})


def print_table(rows, solver):
    f = lambda x, s="{:.3g}": "-" if x is None else s.format(x)  # noqa: E731
    ms = lambda x: f(None if x is None else 1e3 * x)  # noqa: E731
    print(f"\n-- ours with solver = {solver}")
    hdr = ["case", "ours ms", "ours built ms", "RTI warm ms", "IPOPT ms", "IPOPT t_wall", "IPOPT/ours",
           "min–max", "IPOPT/built", "it", "cost ours", "cost IPOPT", "reldiff", "eps ours", "eps IPOPT",
           "status ours / IPOPT", "check"]
    table = [hdr]
    for row in rows:
        r = row["by_solver"][solver]
        o, ort, p, m, pm = r["ours"], r["ours_rti"], row["ipopt"], r["paired"], row["ipopt_paired"]
        span = None if m["ratio_min"] is None else f"{f(m['ratio_min'])}–{f(m['ratio_max'])}"
        table.append([row["case"], ms(m["ours_s"]), ms(m["built_s"]),
                      ms(ort["warm_median_s"] if ort.get("ok") else None),
                      ms(pm["median_s"]), ms(pm["ipopt_wall_s"]), f(m["ratio"]), f(span, "{}"), f(m["built_ratio"]),
                      str(p["iterations"]), f(o.get("cost"), "{:.6g}"), f(p["cost"], "{:.6g}"),
                      f(r["reldiff"], "{:.1e}"), f(o.get("slack"), "{:.2g}"), f(p["slack"], "{:.2g}"),
                      f"{o.get('status', 'FAIL')} / {p['status']}", f(r["check"], "{:.0e}")])
    print_aligned(table, left=(0, 15))


def make_row(c, pb, per_round, rti, solvers):
    """One case: paired times over the rounds; cost checks from one round (the first where ours ran)."""
    ps = [x["ipopt"] for x in per_round]
    p, ipopt_s = ps[0], [q["median_s"] for q in ps]
    row = {"case": c["name"], "input": c, "ipopt": p, "cost_spread": spread([q["cost"] for q in ps]),
           "ipopt_rounds": {"median_s": ipopt_s, "ipopt_wall_s": [q["ipopt_wall_s"] for q in ps]},
           "ipopt_paired": {"median_s": statistics.median(ipopt_s),
                            "ipopt_wall_s": statistics.median([q["ipopt_wall_s"] for q in ps])}, "by_solver": {}}
    for solver in solvers:
        outs = [x["ours"][solver] for x in per_round]
        o, check, reldiff = next((x for x in outs if x.get("ok")), outs[0]), None, None
        if o.get("ok"):  # consistency: our inputs and slack under this script's cost
            o["cost_here"] = pb.cost(c["xi0"], c["u_prev"], o["inputs"], o["slack"], c["preview"])
            check = abs(o["cost_here"] - o["cost"]) / max(abs(o["cost"]), 1.0)
            o["violation"] = violation(pb, c, o["inputs"], o["slack"])
            o["states_err"] = float(np.max(np.abs(pb.rollout(c["xi0"], o["inputs"], c["preview"]) - np.array(o["states"]))))
            reldiff = abs(o["cost"] - p["cost"]) / max(abs(o["cost"]), abs(p["cost"]), 1.0)
        rounds, summary = paired(outs, ipopt_s)
        row["by_solver"][solver] = {"ours": o, "ours_rti": rti[(solver, c["name"])], "check": check, "reldiff": reldiff,
                                    "cost_spread": spread([x.get("cost") for x in outs]), "rounds": rounds,
                                    "paired": summary}
    return row


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--reps", type=int, default=5, help="IPOPT solves per case and round (median reported)")
    ap.add_argument("--ours-reps", type=int, default=21, help="repetitions inside our binary, per case and round")
    ap.add_argument("--rounds", type=int, default=3, help="paired rounds (ours then IPOPT, per case; default 3)")
    ap.add_argument("--no-build", action="store_true", help="do not run cargo build first")
    ap.add_argument("--quick", action="store_true", help="four Hp = 16 cases only")
    ap.add_argument("--json", metavar="OUT", help="write all results to this JSON file")
    ap.add_argument("--only", metavar="SUBSTR", help="only cases whose name contains SUBSTR")
    ap.add_argument("--bin", default=DEFAULT_BIN, help="our timing binary")
    ap.add_argument("--strict-bounds", action="store_true", help="IPOPT bound_relax_factor 0 (default 1e-8)")
    ap.add_argument("--ours-timeout", type=float, default=300.0, help="give up on our binary after this many s")
    ap.add_argument("--solver", choices=("clarabel", "dual_active_set", "both"), default="both",
                    help="which of our QP solvers to time (default both)")
    args = ap.parse_args()
    args.rounds = max(args.rounds, 1)
    t_start = time.perf_counter()
    if not args.no_build:
        cmd = ["cargo", "build", "--release", "--example", "mpc_timing"]
        print("$", " ".join(cmd), flush=True)
        try:
            failed = subprocess.run(cmd, cwd=ROOT).returncode != 0
        except FileNotFoundError:
            failed = True
        if failed:
            print("cargo build failed or not found; continuing with the existing binary (if any)", flush=True)
    vbar = json.load(open(SET_JSON))["model"]["v_nominal"]
    cases = [c for c in make_cases(vbar, args.quick) if not args.only or args.only in c["name"]]
    stamp = lambda: os.stat(args.bin).st_mtime_ns if os.path.exists(args.bin) else None  # noqa: E731
    stamp0 = stamp()
    solvers = ("clarabel", "dual_active_set") if args.solver == "both" else (args.solver,)
    problems = {}
    with tempfile.TemporaryDirectory(prefix="mpc_cmp_") as indir:
        rti = run_rti(args, indir, cases, solvers)
        rounds = run_paired(args, indir, cases, solvers, problems)
    rows = [make_row(c, problems[c["hp"]], [rd[c["name"]] for rd in rounds], rti, solvers) for c in cases]
    print(f"\ntimes in ms, PAIRED: in each of {args.rounds} rounds every case runs on our binary alone and then at "
          f"once on IPOPT; a time is the median over rounds of the per-round medians, IPOPT/ours and IPOPT/built "
          f"the median over rounds of the per-round ratio (both sides of it seconds apart), min–max the smallest "
          f"and largest per-round IPOPT/ours. "
          f"ours = converged SQP, cold (fresh controller, setup included), median of {args.ours_reps}; "
          f"ours built = the same from zero increments on an already built controller (the QP structure exists, "
          f"as in a running loop; the start is the one IPOPT gets), from the same binary call; "
          f"RTI warm = one QP on a running controller, one run before the rounds, NOT paired; "
          f"IPOPT = solve call / IPOPT's t_wall_total, median of {args.reps}; "
          f"IPOPT/ours > 1: ours is faster; costs, it, eps and status from one round (the first where ours ran); "
          f"reldiff = |cost ours - cost IPOPT| / max(|costs|, 1); "
          f"check = |our cost re-evaluated here - our cost| / max(|cost|, 1)")
    for solver in solvers:
        print_table(rows, solver)
    for row in rows:
        p = row["ipopt"]
        if not p["success"]:
            print(f"WARNING: {row['case']}: IPOPT: {p['status']}")
        if row["cost_spread"] > CHECK_TOL:
            print(f"WARNING: {row['case']}: IPOPT's cost differs over the rounds by {row['cost_spread']:.1e}")
        for solver, r in row["by_solver"].items():
            o, name = r["ours"], f"{row['case']} ({solver})"
            if not o.get("ok"):
                print(f"WARNING: {name}: our binary failed: {o.get('error')}")
                continue
            if None in r["rounds"]["ours_s"]:
                print(f"WARNING: {name}: our binary failed in some rounds; their ratios are left out")
            if r["cost_spread"] > CHECK_TOL:
                print(f"WARNING: {name}: our cost differs over the rounds by {r['cost_spread']:.1e}")
            if r["check"] > CHECK_TOL or o["states_err"] > 1e-9:
                print(f"WARNING: {name}: our cost re-evaluated here differs by {r['check']:.1e} (states by "
                      f"{o['states_err']:.1e}): the NLP statements differ")
            if r["reldiff"] > COST_TOL:
                better = "ours" if o["cost"] < p["cost"] else "IPOPT"
                print(f"NOTE: {name}: costs differ by {100 * r['reldiff']:.2g} % ({better} lower; slack ours "
                      f"{o['slack']:.3g}, IPOPT {p['slack']:.3g}; violation ours {o['violation']:.1e}, "
                      f"IPOPT {p['violation']:.1e})")
    if stamp() != stamp0:
        print(f"WARNING: {args.bin} changed during the run (rebuilt?): the modes and rounds may come from two builds")
    print(f"total run time {time.perf_counter() - t_start:.1f} s")
    if args.json:
        with open(args.json, "w") as fh:
            json.dump({"reps": args.reps, "ours_reps": args.ours_reps, "rounds": args.rounds,
                       "strict_bounds": args.strict_bounds, "results": rows}, fh, indent=1)
        print(f"wrote {args.json}")


if __name__ == "__main__":
    main()
