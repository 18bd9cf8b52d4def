#!/usr/bin/env python3
"""Run tools/compare_polytope.py several times and aggregate the ratios ours/Qhull.

One run of compare_polytope.py takes a few repetitions per case, ours and then Qhull's; on a
shared machine a burst of load can move a single ratio by 1.5x. This runs the script N times
(each with --json), takes for every case the median of its N ratios, and for every group the
median of those case medians (with their min and max).

Usage:
    python3 tools/compare_polytope_runs.py --only rounded --runs 9 [--bin PATH] [-- extra args]

Groups: rounded 9-digit and clean (17-digit) vertex enumeration and Pontryagin difference
(the rounded fixtures), the tangent-plane vertex enumerations and their Pontryagin case, and
"other" for the remaining cases. Needs what compare_polytope.py needs (numpy, scipy).
"""

import argparse
import collections
import json
import os
import statistics
import subprocess
import sys
import tempfile

HERE = os.path.dirname(os.path.abspath(__file__))


def group(case):
    for key, name in (
        ("rounded_ve_rounded", "rounded vertex_enum, 9-digit"),
        ("rounded_pd_rounded", "rounded pontryagin, 9-digit"),
        ("rounded_ve_clean", "rounded vertex_enum, clean (17-digit)"),
        ("rounded_pd_clean", "rounded pontryagin, clean (17-digit)"),
        ("venum_tangent", "tangent vertex_enum"),
        ("pontryagin_tangent", "tangent pontryagin"),
    ):
        if key in case:
            return name
    return "other"


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--only", required=True, help="passed to compare_polytope.py --only")
    ap.add_argument("--runs", type=int, default=9)
    ap.add_argument("--bin", help="passed to compare_polytope.py --bin")
    ap.add_argument("extra", nargs="*", help="further arguments for compare_polytope.py (after --)")
    args = ap.parse_args()
    ratios = collections.defaultdict(list)
    with tempfile.TemporaryDirectory() as tmp:
        for i in range(args.runs):
            out = os.path.join(tmp, f"run{i}.json")
            cmd = [sys.executable, os.path.join(HERE, "compare_polytope.py"), "--no-build",
                   "--only", args.only, "--json", out] + (["--bin", args.bin] if args.bin else []) + args.extra
            subprocess.run(cmd, check=True, stdout=subprocess.DEVNULL)
            with open(out) as f:
                for r in json.load(f)["results"]:
                    if r.get("ours") and r.get("qhull") and r["qhull"].get("median_s"):
                        ratios[r["case"]].append(r["ours"]["median_s"] / r["qhull"]["median_s"])
            print(f"run {i + 1}/{args.runs} done", file=sys.stderr, flush=True)
    groups = collections.defaultdict(list)
    for case, rs in ratios.items():
        m = statistics.median(rs)
        groups[group(case)].append(m)
        print(f"{case:40s} median {m:.3f}   runs {' '.join(f'{x:.2f}' for x in rs)}")
    print()
    for name, ms in groups.items():
        print(f"{name:40s} median of the cases' medians {statistics.median(ms):.3f}"
              f"  (min {min(ms):.3f}, max {max(ms):.3f}, {len(ms)} cases)")


if __name__ == "__main__":
    main()
