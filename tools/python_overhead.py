#!/usr/bin/env python3
"""The Python package's overhead over the Rust API, measured in one run.

For each case of python/tests/fixtures/mpc_rti.json, examples/mpc_timing (the Rust API)
reports the median time of loading the set file (read, parse, the whole check), of a cold
step (fresh controller) and of a warm step (the same controller stepping again). This script
then times the same three from Python with tubesynth.load_set and tubesynth.Mpc, around the
call as a user's loop sees it (argument conversion, numpy arrays out, the GIL released and
taken back). Rust and Python alternate ROUNDS times; the medians are compared.

Usage: python tools/python_overhead.py [--reps 201] [--rounds 3] [--no-build]
Needs the tubesynth package installed (pip install ./python).
"""

import argparse
import json
import os
import pathlib
import statistics
import subprocess
import time

import tubesynth

ROOT = pathlib.Path(__file__).resolve().parents[1]
CASES = ROOT / "python" / "tests" / "fixtures" / "mpc_rti.json"
BIN = ROOT / "target" / "release" / "examples" / "mpc_timing"


def rust(reps):
    out = subprocess.run([str(BIN), str(CASES), "--reps", str(reps)], capture_output=True, text=True, check=True, cwd=ROOT)
    return {d["name"]: d for d in map(json.loads, out.stdout.splitlines())}


def python(spec, reps):
    path = str(ROOT / spec["set"])
    loads = []
    for _ in range(reps):
        t = time.perf_counter()
        tubesynth.load_set(path)
        loads.append(time.perf_counter() - t)
    ts = tubesynth.load_set(path)
    settings = dict(hp=spec["hp"], hc=spec["hc"], hi=spec["hi"], mode=spec["mode"])
    res = {}
    for c in spec["cases"]:
        args = (c["xi0"], c["u_prev"])
        kw = dict(obstacles=c["obstacles"], preview=c["preview"] or None)
        cold, warm = [], []
        for _ in range(reps):
            mpc = tubesynth.Mpc(ts, "table1", **settings)
            t = time.perf_counter()
            mpc.step(*args, **kw)
            cold.append(time.perf_counter() - t)
        for _ in range(reps):
            t = time.perf_counter()
            mpc.step(*args, **kw)
            warm.append(time.perf_counter() - t)
        res[c["name"]] = {"load": statistics.median(loads), "cold": statistics.median(cold), "warm": statistics.median(warm)}
    return res


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--reps", type=int, default=201)
    ap.add_argument("--rounds", type=int, default=3)
    ap.add_argument("--no-build", action="store_true")
    a = ap.parse_args()
    if not a.no_build:
        subprocess.run(["cargo", "build", "--release", "-q", "--example", "mpc_timing"], cwd=ROOT, check=True)
    spec = json.loads(CASES.read_text())
    r_all, p_all = [], []
    for _ in range(a.rounds):
        r_all.append(rust(a.reps))
        p_all.append(python(spec, a.reps))
    print(f"medians over {a.rounds} rounds of {a.reps} repetitions; ratio = Python / Rust "
          f"(pid {os.getpid()}, tubesynth {tubesynth.__version__})")
    print(f"{'case':<18} {'what':<6} {'Rust ms':>9} {'Python ms':>10} {'ratio':>7}")
    for name in r_all[0]:
        for what, key in (("load", "load_median_s"), ("cold", "median_s"), ("warm", "warm_median_s")):
            r = statistics.median(x[name][key] for x in r_all)
            p = statistics.median(x[name][what] for x in p_all)
            print(f"{name:<18} {what:<6} {1e3 * r:>9.4f} {1e3 * p:>10.4f} {p / r:>7.3f}")


if __name__ == "__main__":
    main()
