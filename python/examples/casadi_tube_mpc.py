"""A tube MPC in your own CasADi NLP, with the constraints of a tubesynth set file.

tubesynth certifies the tube Z and tightens the constraints; what you do with them is yours.
This script loads a set (the load runs the whole certificate check) and states the nominal
NMPC (37) of Gao et al. (2014) in CasADi, the way you would write it for your own controller:

    min   sum_k |xi_k - xi_ref|_Q^2 + |u_k|_R^2 + |u_k - u_{k-1}|_S^2 + lambda eps
    s.t.  xi_{k+1} = f_d(xi_k, u_k)                   the set's model: Ad, Bd, Gamma and g
          u_k in U_bar                                 the tightened inputs (input_lo, input_hi)
          u_k - u_{k-1} = dv_j on block j (Hi steps), 0 from Hc on; |dv_j| <= rate
          state_a xi_k <= state_b + sigma eps          the tightened state set, softened
          phi_o(s_k, e_y,k; s_Z, y_Z) >= 1 - eps       obstacles, grown by the tube (33)
          eps >= 0

It solves it with IPOPT and compares the first plan with tubesynth.Mpc's on the same case
(the runtime's SQP run to convergence): they agree to 1e-4. A controller of your own can then
change the cost, add constraints, or replace IPOPT, and keep the tube's guarantee, as long as
it keeps these constraints and applies u = u_bar + K (xi - xi_bar) (TubeSet.ancillary).

Usage: python python/examples/casadi_tube_mpc.py [SET]   (default: sets/gao2014.tube.json)
Needs casadi (pip install casadi).
"""

import pathlib
import sys

import casadi as ca
import numpy as np

import tubesynth

REPO = pathlib.Path(__file__).resolve().parents[2]
HP, HC, HI = 16, 16, 2  # the paper's Table 1
Q, R, S, LAMBDA = np.array([0, 0.1, 1, 1, 5, 0.0]), np.ones(3), np.ones(3), 1e4
XI0 = [0.0, 13.8889, 0.0, 0.0, 0.0, 0.0]  # the shared case: v_bar on the lane centre,
U_PREV = [0.0, 0.0, 0.0]
OBSTACLES = [(14.0, 0.5, 4.0, 1.5)]  # (s_o, y_o, a_o, b_o), 14 m ahead


def nonlinearity(ts, x):
    """g(xi) of the bicycle model around v_bar (SPEC's split f = A xi + B u + g(xi)),
    symbolic."""
    m = ts.raw["model"]
    vbar, b = m["v_nominal"], m["b"]
    p = m["yaw_inertia"] / (m["mass"] * b)
    c = 2 * b * m["cornering_stiffness"] / m["yaw_inertia"]
    vy, vx, r, epsi = x[0], x[1], x[2], x[3]
    dv = vx - vbar
    return ca.vertcat(
        -r * dv,
        r * vy - p * r * r,
        -c * (vy - (p + b) * r) * dv / (vbar * vx),
        0,
        dv * epsi,
        0,
    )


def row_scales(a, b):
    """The softening sigma_i of each state row: the half-width of its interval (the row and
    its opposite), as the runtime uses."""
    out = []
    for i in range(len(b)):
        j = next((j for j in range(len(b)) if np.array_equal(a[j], -a[i])), None)
        out.append(max(0.5 * (b[i] + b[j]) if j is not None else abs(b[i]), 1e-6))
    return np.array(out)


def phi(o, s, ey, s_z, y_z):
    """The obstacle function with the tube's margins: >= 1 outside the grown ellipse."""
    s_o, y_o, a_o, b_o = o
    return (ca.fmax(ca.fabs(s - s_o) - s_z, 0) / a_o) ** 2 + (ca.fmax(ca.fabs(ey - y_o) - y_z, 0) / b_o) ** 2


def solve_with_ipopt(ts, xi0, u_prev, obstacles):
    """The NLP over (dv: one increment per block, eps, xi_1..xi_Hp); returns (inputs, eps)."""
    nb = -(-HC // HI)
    ref = np.array([0, ts.v_nominal, 0, 0, 0, 0.0])
    ad, bd, gam = (ca.DM(m) for m in (ts.ad, ts.bd, ts.gamma))
    sigma = row_scales(ts.state_a, ts.state_b)
    dv, eps, X = ca.SX.sym("dv", 3, nb), ca.SX.sym("eps"), ca.SX.sym("x", 6, HP)
    xs = [ca.DM(xi0)] + [X[:, k] for k in range(HP)]
    us, u = [], ca.DM(u_prev)
    for k in range(HP):
        if k < HC:  # the increment is held over each block of Hi steps, zero from Hc on
            u = u + dv[:, k // HI]
        us.append(u)
    cost, g, lbg, ubg = LAMBDA * eps, [], [], []
    for k in range(HP):
        du = us[k] - (us[k - 1] if k else ca.DM(u_prev))
        cost += ca.dot(ca.DM(Q), (xs[k] - ref) ** 2) + ca.dot(ca.DM(R), us[k] ** 2) + ca.dot(ca.DM(S), du**2)
        g += [xs[k + 1] - (ad @ xs[k] + bd @ us[k] + gam @ nonlinearity(ts, xs[k])), us[k]]
        lbg += [0.0] * 6 + list(ts.input_lo)
        ubg += [0.0] * 6 + list(ts.input_hi)
    for k in range(1, HP + 1):
        g += [ca.DM(ts.state_a) @ xs[k] - ca.DM(sigma) * eps]
        lbg += [-np.inf] * len(ts.state_b)
        ubg += list(ts.state_b)
        for o in obstacles:
            g.append(phi(o, xs[k][5], xs[k][4], ts.s_z, ts.y_z) + eps)
            lbg.append(1.0)
            ubg.append(np.inf)
    w = ca.vertcat(ca.vec(dv), eps, ca.vec(X))
    nlp = {"x": w, "f": cost, "g": ca.vertcat(*g)}
    opts = {"ipopt.print_level": 0, "print_time": False, "ipopt.sb": "yes", "ipopt.tol": 1e-10,
            "ipopt.bound_relax_factor": 0.0, "ipopt.honor_original_bounds": "yes"}
    solver = ca.nlpsol("tube_mpc", "ipopt", nlp, opts)
    rate = np.tile(ts.rate, nb)
    x_guess, guess = np.asarray(xi0, float), []
    for _ in range(HP):  # the rollout with u held, like the runtime's cold start
        x_guess = ts.step_model(x_guess, u_prev)
        guess.append(x_guess)
    sol = solver(
        x0=np.concatenate([np.zeros(3 * nb + 1), np.ravel(guess)]),
        lbx=np.concatenate([-rate, [0.0], -np.inf * np.ones(6 * HP)]),
        ubx=np.concatenate([rate, [np.inf], np.inf * np.ones(6 * HP)]),
        lbg=np.array(lbg),
        ubg=np.array(ubg),
    )
    if not solver.stats()["success"]:
        raise RuntimeError(f"IPOPT: {solver.stats()['return_status']}")
    wv = np.asarray(sol["x"]).ravel()
    d = wv[: 3 * nb].reshape(nb, 3)
    steps = np.array([d[i // HI] for i in range(HC)])  # du_i
    inputs = np.array([np.asarray(u_prev) + steps[: min(k, HC - 1) + 1].sum(axis=0) for k in range(HP)])
    return inputs, max(float(wv[3 * nb]), 0.0)


def main(path=None):
    ts = tubesynth.load_set(str(path or REPO / "sets" / "gao2014.tube.json"))
    ours, eps = solve_with_ipopt(ts, XI0, U_PREV, OBSTACLES)
    mpc = tubesynth.Mpc(ts, "table1", hp=HP, hc=HC, hi=HI, mode="converged", sqp_tol=1e-9, max_sqp_iterations=50)
    plan = mpc.step(XI0, U_PREV, obstacles=OBSTACLES)
    diff = float(np.max(np.abs(ours - plan.inputs)))
    print(f"CasADi/IPOPT and tubesynth.Mpc ({plan.status}), first plan of {HP} steps: "
          f"max |u difference| {diff:.2e}, slack {eps:.2e} / {plan.slack:.2e}")
    u, clipped = ts.ancillary(ours[0], XI0, XI0)
    print(f"apply u = u_bar_0 + K (xi - xi_bar) = {np.round(u, 5)} (clipped {clipped})")
    return ours, plan, diff


if __name__ == "__main__":
    _, _, d = main(sys.argv[1] if len(sys.argv) > 1 else None)
    sys.exit(0 if d <= 1e-4 else 1)
