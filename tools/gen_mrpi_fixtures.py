#!/usr/bin/env python3
"""Generate reference bounds on the support function of minimal RPI sets.

For a Schur-stable e+ = A e + w, w in W = {G xi : |xi|_inf <= 1} (a zonotope,
centre 0, generators = columns of G), the minimal robust positively invariant
set is F_inf = sum_{i>=0} A^i W (Minkowski sum), with support function

    h_F(d) = sum_{i>=0} h_{A^i W}(d) = sum_{i>=0} |G' (A')^i d|_1.

Writes tests/fixtures/mrpi/<name>.json with, per direction d,
  lower[d] = sum_{i<N} |G'(A')^i d|_1             (every term >= 0)
  upper[d] = lower[d] + a rigorous bound on the tail sum_{i>=N},
then lower is widened down and upper up by a relative 1e-13 for rounding.
The reference is independent of the Rust code: it uses no set algebra (no
polytopes, no LPs), only the closed-form support function of a zonotope and
a geometric tail bound, and it is cross-checked here (failures -> WARNING):
  * the float64 sums (math.fsum of the terms) agree with a recomputation in
    numpy.longdouble (x86 80-bit) to 1e-14 relative, so the 1e-13 widening
    covers the rounding with a factor-10 margin;
  * a witness point x = sum_{i<N} A^i G sign(G'(A')^i d) of F_N (a subset of
    F_inf), built by a Horner recursion on the primal side, has d'x = lower;
  * the terms N..2N-1 added to lower stay below upper (the tail bound holds);
  * upper - lower <= 1e-10 * lower in every direction.
Deterministic: fixed seeds (numpy.random.default_rng), full-precision floats.

Usage:  python3 tools/gen_mrpi_fixtures.py [--out tests/fixtures/mrpi]
"""

import os

for _v in ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ.setdefault(_v, "1")

import argparse
import json
import math
import sys
import time

import numpy as np
import scipy.linalg as sla

FORMAT = {"format": "tubesynth-fixture", "version": 1}
TAIL_REL = 1e-12   # target: tail bound <= TAIL_REL * lower in every direction
WIDEN = 1e-13      # relative widening of lower/upper for float rounding
BETA_MARGIN = 1e-9  # added to computed contraction factors (rounding in A^s)
from fixture_io import exit_status, mat, warn, write  # noqa: E402  (tools/ is on the path)


def spectral_radius(a):
    return float(np.max(np.abs(np.linalg.eigvals(a))))


def rot(th):
    return np.array([[np.cos(th), -np.sin(th)], [np.sin(th), np.cos(th)]])


# ---------------------------------------------------------------------------
# examples: (name, description, A, G, direction seed)


def examples():
    out = []
    # 1. double integrator, exact ZOH with Ts = 0.1, LQR gain (Q = I, R = 1)
    ts = 0.1
    ad = np.array([[1.0, ts], [0.0, 1.0]])
    bd = np.array([[ts * ts / 2], [ts]])
    q, r = np.eye(2), np.array([[1.0]])
    x = sla.solve_discrete_are(ad, bd, q, r)
    k = -np.linalg.solve(r + bd.T @ x @ bd, bd.T @ x @ ad)
    out.append(("double_integrator",
                "Double integrator, ZOH Ts=0.1: Ad=[[1,0.1],[0,1]], Bd=[[0.005],[0.1]]; "
                "A = Ad + Bd K with the LQR gain K = -(R+Bd'X Bd)^-1 Bd'X Ad (X from "
                "scipy.linalg.solve_discrete_are, Q=I, R=1), K=%s. W = box of radii [0.01, 0.05] "
                "(G = diag)." % np.array2string(k[0], precision=6),
                ad + bd @ k, np.diag([0.01, 0.05]), 4001))
    # 2. lightly damped oscillator, non-axis-aligned parallelotope W
    out.append(("oscillator",
                "Lightly damped oscillator: A = 0.97 * [[cos 0.3, -sin 0.3], [sin 0.3, cos 0.3]] "
                "(spectral radius 0.97). W = parallelotope with G = [[0.02, 0.01], [-0.005, 0.03]].",
                0.97 * rot(0.3), np.array([[0.02, 0.01], [-0.005, 0.03]]), 4002))
    # 3. 4-D non-normal: A = T J T^-1, J with a Jordan-like 2x2 block and a complex pair
    rng = np.random.default_rng(4103)
    t = np.eye(4) + 0.4 * rng.standard_normal((4, 4))
    j = np.zeros((4, 4))
    j[:2, :2] = [[0.9, 0.5], [0.0, 0.9]]
    j[2:, 2:] = 0.7 * rot(0.8)
    out.append(("system4d",
                "4-D non-normal system: A = T J T^-1, J = blockdiag([[0.9, 0.5], [0, 0.9]], "
                "0.7 * rotation(0.8 rad)), T = I + 0.4 * standard_normal((4,4)) from "
                "numpy default_rng(4103); eigenvalue 0.9 is (numerically) defective. "
                "W = box of radii [0.1, 0.05, 0.02, 0.01].",
                t @ j @ np.linalg.inv(t), np.diag([0.1, 0.05, 0.02, 0.01]), 4003))
    # 4. 3-D, W a zonotope with 5 generators (non-square G)
    rng = np.random.default_rng(4104)
    a = rng.standard_normal((3, 3))
    a *= 0.8 / spectral_radius(a)
    g = 0.05 * rng.standard_normal((3, 5))
    out.append(("zonotope_w",
                "3-D system: A = standard_normal((3,3)) from numpy default_rng(4104), rescaled to "
                "spectral radius 0.8; W = zonotope with 5 generators, G = 0.05 * "
                "standard_normal((3,5)) drawn next from the same generator.", a, g, 4004))
    return out


def directions(n, seed):
    d = [np.eye(n), -np.eye(n)]
    z = np.random.default_rng(seed).standard_normal((300, n))
    d.append(z / np.linalg.norm(z, axis=1, keepdims=True))
    if n == 2:
        th = 2 * np.pi * np.arange(64) / 64
        d.append(np.column_stack([np.cos(th), np.sin(th)]))
    return np.vstack(d)


# ---------------------------------------------------------------------------
# support-function terms and tail bounds


def terms(a, g, d, count, dtype=float):
    """t[i, k] = |G'(A')^i d_k|_1 and u[i, k] = |(A')^i d_k|_inf for i < count.
    Row vectors: v_i' = d' A^i, so v_{i+1}' = v_i' A."""
    a, g, v = a.astype(dtype), g.astype(dtype), d.astype(dtype)
    t, u = np.empty((count, d.shape[0]), dtype=dtype), np.empty((count, d.shape[0]), dtype=dtype)
    for i in range(count):
        t[i] = np.abs(v @ g).sum(axis=1)
        u[i] = np.abs(v).max(axis=1)
        v = v @ a
    return t, u


def contraction(a, g):
    """Smallest s with contraction factor <= 0.5, and the factor (+ margin).

    Square invertible G (parallelotope): A^s W is contained in beta W with
    beta = |G^-1 A^s G|_inf, since A^s G xi = G (G^-1 A^s G xi) and
    |G^-1 A^s G xi|_inf <= beta |xi|_inf. Then A^(ks+r) W is in beta^k A^r W, so
    with N = K s:  tail <= beta^K / (1 - beta) * sum_{r<s} h_{A^r W}(d).

    Otherwise (zonotope): |G'v|_1 = sum_j |g_j'v| <= gamma |v|_inf with
    gamma = sum_j |g_j|_1, and |(A')^(ks+r) d|_inf <= c^k |(A')^r d|_inf with
    c = |(A')^s|_inf (induced inf-norm, = max column sum of A^s), so
    tail <= c^K / (1 - c) * gamma * sum_{r<s} |(A')^r d|_inf."""
    square = g.shape[0] == g.shape[1]
    for s in range(1, 10000):
        p = np.linalg.matrix_power(a, s)
        if square:
            beta = np.abs(np.linalg.solve(g, p @ g)).sum(axis=1).max()
        else:
            beta = np.abs(p.T).sum(axis=1).max()
        if beta <= 0.5:
            return s, float(beta) + BETA_MARGIN, square
    raise ValueError("no contraction found")


def witness_dot(a, g, d, n_terms):
    """d'x for x = sum_{i<N} A^i G sign(G'(A')^i d) (a point of F_N), with x
    built by Horner on the primal side: x = w_0 + A (w_1 + A (w_2 + ...))."""
    v, signs = d.copy(), []
    for _ in range(n_terms):
        signs.append(np.sign(v @ g))
        v = v @ a
    x = np.zeros_like(d)
    for sg in reversed(signs):
        x = sg @ g.T + x @ a.T
    return (x * d).sum(axis=1)


def reference(name, a, g, d):
    s, beta, square = contraction(a, g)
    gamma = 1.0 if square else float(np.abs(g).sum())
    t, u = terms(a, g, d, s)
    s_sum = t.sum(axis=0)  # sum_{r<s} h_{A^r W}(d) <= lower; phi: the sum in the tail bound
    phi = s_sum if square else gamma * u.sum(axis=0)
    ratio = max(1.0, float((phi / s_sum).max()))
    kk = max(1, math.ceil(math.log(TAIL_REL * (1 - beta) / ratio) / math.log(beta)))
    n_terms = kk * s
    tail = beta ** kk / (1 - beta) * phi
    t, _ = terms(a, g, d, 2 * n_terms)
    lower = np.array([math.fsum(t[:n_terms, k]) for k in range(d.shape[0])])
    upper = lower + tail
    # cross-checks
    tl, _ = terms(a, g, d, n_terms, np.longdouble)
    err = float((np.abs(tl.sum(axis=0) - lower.astype(np.longdouble)) / lower).max())
    if err > 0.1 * WIDEN:
        warn("%s: float64 vs longdouble rel diff %.3g" % (name, err))
    wit = float((np.abs(witness_dot(a, g, d, n_terms) - lower) / lower).max())
    if wit > 1e-13:
        warn("%s: witness point d'x differs from lower by %.3g (rel)" % (name, wit))
    if any(math.fsum(t[:, k]) > upper[k] for k in range(d.shape[0])):
        warn("%s: sum of 2N terms exceeds upper" % name)
    lo, hi = lower * (1 - WIDEN), upper * (1 + WIDEN)
    if not (gap := float(((hi - lo) / lo).max())) <= 1e-10:
        warn("%s: (upper-lower)/lower = %.3g > 1e-10" % (name, gap))
    return lo, hi, dict(s=s, beta=beta, n_terms=n_terms, gap=gap, err=err, wit=wit,
                        kind="parallelotope" if square else "zonotope")


def main():
    here = os.path.dirname(os.path.abspath(__file__))
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--out", default=os.path.join(here, "..", "tests", "fixtures", "mrpi"))
    args = ap.parse_args()
    outdir = os.path.normpath(args.out)
    t0 = time.time()
    for name, desc, a, g, seed in examples():
        (n, m), rho, d = g.shape, spectral_radius(a), directions(g.shape[0], seed)
        if not rho < 1:
            warn("%s: spectral radius %.6g >= 1, skipped" % (name, rho))
            continue
        lo, hi, info = reference(name, a, g, d)
        print("%-18s n=%d m=%d rho=%.6f s=%d %s-bound factor=%.4f N=%d max gap=%.2e "
              "longdouble diff=%.1e witness diff=%.1e"
              % (name, n, m, rho, info["s"], info["kind"], info["beta"], info["n_terms"],
                 info["gap"], info["err"], info["wit"]))
        tail_desc = (" Directions: +e_i, then -e_i, then 300 Gaussian unit vectors from "
                     "default_rng(%d)%s. lower = sum of the first N=%d terms |G'(A')^i d|_1; "
                     "upper adds a %s tail bound with s'=%d, factor %.6g; then lower*(1-1e-13), "
                     "upper*(1+1e-13)."
                     % (seed, ", then 64 angles 2*pi*k/64" if n == 2 else "", info["n_terms"],
                        info["kind"], info["s"], info["beta"]))
        obj = dict(FORMAT, kind="mrpi_support", name=name, description=desc + tail_desc,
                   generator="tools/gen_mrpi_fixtures.py", a=mat(a), w_generators=mat(g),
                   spectral_radius=rho, n_terms=info["n_terms"], directions=mat(d),
                   lower=[float(v) for v in lo], upper=[float(v) for v in hi],
                   box_radius_lower=[float(v) for v in lo[:n]],
                   box_radius_upper=[float(v) for v in hi[:n]])
        write(os.path.join(outdir, name + ".json"), obj)
    print("done in %.1f s" % (time.time() - t0))
    return exit_status()


if __name__ == "__main__":
    sys.exit(main())
