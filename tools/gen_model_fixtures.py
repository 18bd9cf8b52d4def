#!/usr/bin/env python3
"""Generate reference fixtures for tubesynth's model code (matrix exponential, DARE).

Writes
  tests/fixtures/model/expm.json  (reference: scipy.linalg.expm)
  tests/fixtures/model/dare.json  (reference: scipy.linalg.solve_discrete_are)

Deterministic: every random case uses numpy.random.default_rng with its own
fixed seed. Floats are written with full (round-trip) precision.

Checks done here (failures are printed as WARNING):
  * expm: if mpmath is installed, every case is recomputed with mpmath.expm at
    60 digits; relative Frobenius error of SciPy's result must be <= 1e-11.
    Augmented zero-order-hold cases: the bottom rows must be exactly [0, I].
  * dare: residual |a'xa - x - a'xb (r + b'xb)^-1 b'xa + q|_F / |x|_F <= 1e-10
    (otherwise the case is skipped), x symmetric positive definite, and the
    spectral radius of a + b k < 1 with k = -(r + b'xb)^-1 b'xa (u = k e).

Usage:  python3 tools/gen_model_fixtures.py [--out tests/fixtures/model]
"""

import os

for _v in ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ.setdefault(_v, "1")

import argparse
import json
import sys

import numpy as np
import scipy
import scipy.linalg as sla
from scipy.signal import cont2discrete

FORMAT = {"format": "tubesynth-fixture", "version": 1}
from fixture_io import exit_status, mat, warn, write  # noqa: E402  (tools/ is on the path)


# ---------------------------------------------------------------------------
# shared model matrices


def vehicle6():
    """Vehicle-like 6x6 continuous A (for the expm fixture)."""
    a = np.zeros((6, 6))
    a[0, 2] = -13.89
    a[2, 0] = 17.3
    a[2, 2] = -51.0
    a[3, 2] = 1.0
    a[4, 0] = 1.0
    a[4, 3] = 13.89
    a[5, 1] = 1.0
    return a


def zoh_augmented(a, b, ts):
    """[[A Ts, B Ts], [0, 0]]; its expm is [[Ad, Bd], [0, I]]."""
    n, m = b.shape
    mm = np.zeros((n + m, n + m))
    mm[:n, :n] = a * ts
    mm[:n, n:] = b * ts
    return mm


def zoh(a, b, ts):
    """Zero-order-hold discretisation via expm of the augmented matrix,
    cross-checked with scipy.signal.cont2discrete."""
    n, m = b.shape
    e = sla.expm(zoh_augmented(a, b, ts))
    ad, bd = e[:n, :n], e[:n, n:]
    ad2, bd2, _, _, _ = cont2discrete((a, b, np.eye(n), np.zeros((n, m))), ts, method="zoh")
    err = max(np.abs(ad - ad2).max(), np.abs(bd - bd2).max())
    if err > 1e-12 * max(1.0, np.abs(ad).max()):
        warn("zoh: expm and cont2discrete differ by %.3g" % err)
    return ad, bd


# ---------------------------------------------------------------------------
# expm


def expm_cases():
    cases = []

    def add(name, a):
        cases.append((name, np.array(a, dtype=float)))

    # random Gaussian, scaled 0.1, 1, 10
    for seed, (scale, n) in enumerate(
        [(0.1, 2), (0.1, 5), (0.1, 8), (1.0, 1), (1.0, 3), (1.0, 4), (1.0, 6), (1.0, 7), (1.0, 8),
         (10.0, 2), (10.0, 3), (10.0, 4)]
    ):
        rng = np.random.default_rng(1000 + seed)
        add("gauss_s%g_n%d" % (scale, n), scale * rng.standard_normal((n, n)))

    add("scalar_negative_1x1", [[-2.5]])
    add("zero_3x3", np.zeros((3, 3)))
    add("jordan_exact_3x3", [[-1.0, 1.0, 0.0], [0.0, -1.0, 1.0], [0.0, 0.0, -1.0]])

    # nilpotent: strictly upper triangular (expm is a finite polynomial)
    rng = np.random.default_rng(2001)
    add("nilpotent_5x5", np.triu(rng.standard_normal((5, 5)), k=1))

    # skew-symmetric: plane rotation and a random 4x4 (expm orthogonal)
    th = 1.3
    add("rotation_2x2", [[0.0, -th], [th, 0.0]])
    rng = np.random.default_rng(2002)
    s = rng.standard_normal((4, 4))
    add("skew_4x4", s - s.T)

    # stiff, diagonalisable: eigenvalues -1e4 ... -1e-2
    rng = np.random.default_rng(2003)
    lam = -np.logspace(-2, 4, 5)
    q, _ = np.linalg.qr(rng.standard_normal((5, 5)))
    v = q @ np.diag([1.0, 1.5, 2.0, 0.7, 1.2]) @ q.T + np.triu(0.3 * np.ones((5, 5)), 1)
    add("stiff_diag_5x5", v @ np.diag(lam) @ np.linalg.inv(v))

    # near-singular / near-defective: Jordan block with a 1e-10 perturbation
    j = 0.5 * np.eye(4) + np.diag(np.ones(3), 1)
    j[3, 0] = 1e-10
    add("jordan_perturbed_4x4", j)

    # large norm (1-norm 50): exercises scaling and squaring
    rng = np.random.default_rng(2004)
    g = rng.standard_normal((6, 6))
    s = g - g.T + 0.2 * g  # mostly rotation, so the result stays moderate
    add("large_norm_6x6", 50.0 * s / np.linalg.norm(s, 1))

    # augmented zero-order-hold: [[A Ts, I Ts], [0, 0]]
    rng = np.random.default_rng(2005)
    a4 = rng.standard_normal((4, 4))
    for ts in (0.05, 0.1):
        add("zoh_random4_ts%g_8x8" % ts, zoh_augmented(a4, np.eye(4), ts))

    # vehicle-like 6x6, Ts = 0.05: A Ts and the augmented 12x12
    av = vehicle6()
    add("vehicle6_ts0.05_6x6", av * 0.05)
    add("zoh_vehicle6_ts0.05_12x12", zoh_augmented(av, np.eye(6), 0.05))
    return cases


def mp_expm(a):
    import mpmath

    with mpmath.workdps(60):
        e = mpmath.expm(mpmath.matrix(a.tolist()))
        return np.array([[float(e[i, j]) for j in range(e.cols)] for i in range(e.rows)])


def gen_expm(outdir):
    try:
        import mpmath  # noqa: F401

        have_mp = True
    except ImportError:
        have_mp = False
        print("note: mpmath not installed, expm cases are not cross-checked")
    out = []
    for name, a in expm_cases():
        e = sla.expm(a)
        msg = ""
        if have_mp:
            em = mp_expm(a)
            rel = np.linalg.norm(e - em) / max(np.linalg.norm(em), 1e-300)
            msg = "  mpmath rel err %.2e" % rel
            if rel > 1e-11:
                warn("expm %s: SciPy vs mpmath rel err %.3g" % (name, rel))
        if name.startswith("zoh_"):
            k = a.shape[0] // 2
            if not (np.all(e[k:, :k] == 0) and np.array_equal(e[k:, k:], np.eye(k))):
                warn("expm %s: bottom rows are not [0, I]" % name)
        print("expm %-28s n=%2d |a|_1=%9.3g |expm|_1=%9.3g%s"
              % (name, a.shape[0], np.linalg.norm(a, 1), np.linalg.norm(e, 1), msg))
        out.append({"name": name, "a": mat(a), "expm": mat(e)})
    obj = dict(FORMAT, kind="expm", source="scipy.linalg.expm (SciPy %s)" % scipy.__version__,
               cases=out)
    write(os.path.join(outdir, "expm.json"), obj)
    return len(out)


# ---------------------------------------------------------------------------
# DARE


def spectral_radius(a):
    return float(np.max(np.abs(np.linalg.eigvals(a)))) if a.size else 0.0


def spd_random(rng, n):
    l = rng.standard_normal((n, n))
    return l @ l.T + 0.1 * np.eye(n)


def dare_cases():
    cases = []

    def add(name, a, b, q, r):
        cases.append((name, *(np.atleast_2d(np.array(x, dtype=float)) for x in (a, b, q, r))))

    # random systems; a rescaled to a chosen spectral radius in [0.5, 1.5]
    specs = [  # (n, m, rho, q kind, r kind)
        (2, 1, 0.5, "I", "I"), (2, 1, 1.2, "spd", "I"), (2, 2, 1.5, "spd", "spd"),
        (3, 1, 0.8, "I", "I"), (3, 1, 1.1, "spd", "spd"), (3, 2, 1.3, "I", "spd"),
        (4, 1, 0.9, "spd", "I"), (4, 2, 1.4, "spd", "spd"), (4, 3, 1.0 + 1e-3, "I", "I"),
        (5, 2, 0.7, "spd", "spd"), (5, 3, 1.25, "I", "spd"),
        (6, 1, 1.05, "spd", "I"), (6, 2, 1.5, "spd", "spd"), (6, 3, 0.6, "I", "I"),
    ]
    for i, (n, m, rho, qk, rk) in enumerate(specs):
        rng = np.random.default_rng(3000 + i)
        a = rng.standard_normal((n, n))
        a *= rho / spectral_radius(a)
        b = rng.standard_normal((n, m))
        q = np.eye(n) if qk == "I" else spd_random(rng, n)
        r = np.eye(m) if rk == "I" else spd_random(rng, m)
        add("random_n%d_m%d_rho%g_q%s_r%s" % (n, m, rho, qk, rk), a, b, q, r)

    # scalar, unstable
    add("scalar_unstable_1x1", [[1.2]], [[1.0]], [[1.0]], [[1.0]])

    # lightly damped oscillators: eigenvalues 0.999 exp(+-0.1 i)
    c, s = np.cos(0.1), np.sin(0.1)
    osc = 0.999 * np.array([[c, -s], [s, c]])
    add("oscillator_r0.999_th0.1_2x2", osc, [[0.0], [1.0]], np.eye(2), [[1.0]])
    rng = np.random.default_rng(3100)
    c3, s3 = np.cos(0.3), np.sin(0.3)
    blk = sla.block_diag(osc, 0.999 * np.array([[c3, -s3], [s3, c3]]))
    t = rng.standard_normal((4, 4)) + 2 * np.eye(4)
    add("oscillators_two_modes_4x4", t @ blk @ np.linalg.inv(t), t @ np.array([[0.0], [1.0], [0.0], [1.0]]),
        spd_random(rng, 4), [[1.0]])

    # eigenvalues exactly on the unit circle
    th = 0.3
    rot = np.array([[np.cos(th), -np.sin(th)], [np.sin(th), np.cos(th)]])
    add("rotation_unit_circle_2x2", rot, [[0.0], [1.0]], np.eye(2), [[1.0]])
    add("double_integrator_ts0.05", [[1.0, 0.05], [0.0, 1.0]], [[0.00125], [0.05]], np.eye(2), [[1.0]])
    rng = np.random.default_rng(3101)
    add("rotation_plus_integrator_3x3", sla.block_diag(rot, [[1.0]]), rng.standard_normal((3, 1)),
        np.eye(3), [[1.0]])

    # ill-conditioned r (m = 2)
    for k, (tag, rd) in enumerate((("1e-6", [1.0, 1e-6]), ("1e6", [1.0, 1e6]))):
        rng = np.random.default_rng(3200 + k)
        a = rng.standard_normal((3, 3))
        a *= 1.2 / spectral_radius(a)
        add("ill_conditioned_r_%s_3x3" % tag, a, rng.standard_normal((3, 2)), spd_random(rng, 3), np.diag(rd))

    # vehicle-like blocks, zero-order hold, Ts = 0.05
    a_lat = np.array([[0.0, -13.89, 0.0, 0.0], [17.3, -51.0, 0.0, 0.0], [0.0, 1.0, 0.0, 0.0], [1.0, 0.0, 13.89, 0.0]])
    b_lat = np.array([[9.8], [6.0], [0.0], [0.0]])
    ad, bd = zoh(a_lat, b_lat, 0.05)
    add("vehicle_lateral_ts0.05", ad, bd, np.diag([1.0, 1.0, 10.0, 10.0]), [[1.0]])
    a_lon = np.array([[0.0, 0.0], [1.0, 0.0]])
    b_lon = np.array([[2.4, 2.5], [0.0, 0.0]])
    ad, bd = zoh(a_lon, b_lon, 0.05)
    add("vehicle_longitudinal_ts0.05", ad, bd, np.eye(2), np.eye(2))
    return cases


def unstabilisable_cases():
    return [
        ("diag_unstable_unreachable_2x2", [[1.5, 0.0], [0.0, 0.5]], [[0.0], [1.0]], np.eye(2), [[1.0]]),
        # Kalman form: the mode 1.3 (last state) is not reachable from b
        ("unstable_uncontrollable_block_3x3",
         [[0.9, 0.2, 0.5], [0.1, 0.7, 0.3], [0.0, 0.0, 1.3]], [[1.0], [0.5], [0.0]], np.eye(3), [[1.0]]),
        ("zero_b_unstable_2x2", [[1.1, 0.2], [0.0, 0.9]], [[0.0], [0.0]], np.eye(2), [[1.0]]),
    ]


def dare_gain(a, b, x, r):
    return -np.linalg.solve(r + b.T @ x @ b, b.T @ x @ a)


def dare_residual(a, b, q, r, x):
    axb = a.T @ x @ b
    res = a.T @ x @ a - x - axb @ np.linalg.solve(r + b.T @ x @ b, axb.T) + q
    return np.linalg.norm(res) / np.linalg.norm(x)


def gen_dare(outdir):
    out = []
    for name, a, b, q, r in dare_cases():
        try:
            x = sla.solve_discrete_are(a, b, q, r)
        except Exception as e:  # noqa: BLE001
            warn("dare %s: SciPy failed (%s), skipped" % (name, e))
            continue
        res = dare_residual(a, b, q, r, x)
        k = dare_gain(a, b, x, r)
        rho = spectral_radius(a + b @ k)
        sym = np.linalg.norm(x - x.T) / np.linalg.norm(x)
        mineig = float(np.min(np.linalg.eigvalsh((x + x.T) / 2)))
        print("dare %-36s n=%d m=%d rho(a)=%.4f rho(a+bk)=%.6f resid=%.1e |x|=%.3g"
              % (name, a.shape[0], b.shape[1], spectral_radius(a), rho, res, np.linalg.norm(x)))
        if not (res <= 1e-10):
            warn("dare %s: relative residual %.3g > 1e-10, skipped" % (name, res))
            continue
        if not (rho < 1.0) or sym > 1e-12 or mineig <= 0:
            warn("dare %s: rho=%.6g sym=%.3g mineig=%.3g, skipped" % (name, rho, sym, mineig))
            continue
        out.append({"name": name, "a": mat(a), "b": mat(b), "q": mat(q), "r": mat(r),
                    "x": mat(x), "k": mat(k), "rho_closed_loop": rho})
    uns = []
    for name, a, b, q, r in unstabilisable_cases():
        a, b, q, r = (np.atleast_2d(np.array(v, dtype=float)) for v in (a, b, q, r))
        try:
            x = sla.solve_discrete_are(a, b, q, r)
            what = "SciPy returned a result (residual %.2g)" % dare_residual(a, b, q, r, x)
        except Exception as e:  # noqa: BLE001
            what = "SciPy raised %s" % type(e).__name__
        print("unstabilisable %-34s n=%d m=%d: %s" % (name, a.shape[0], b.shape[1], what))
        uns.append({"name": name, "a": mat(a), "b": mat(b), "q": mat(q), "r": mat(r)})
    obj = dict(FORMAT, kind="dare",
               source="scipy.linalg.solve_discrete_are (SciPy %s)" % scipy.__version__,
               cases=out, unstabilisable=uns)
    write(os.path.join(outdir, "dare.json"), obj)
    return len(out), len(uns)


def main():
    here = os.path.dirname(os.path.abspath(__file__))
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--out", default=os.path.join(here, "..", "tests", "fixtures", "model"))
    args = ap.parse_args()
    outdir = os.path.normpath(args.out)
    print("SciPy %s, NumPy %s" % (scipy.__version__, np.__version__))
    ne = gen_expm(outdir)
    nd, nu = gen_dare(outdir)
    print("expm: %d cases, dare: %d cases + %d unstabilisable" % (ne, nd, nu))
    return exit_status()


if __name__ == "__main__":
    sys.exit(main())
