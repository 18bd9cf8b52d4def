#!/usr/bin/env bash
# The C ABI's speed against the Rust API's: examples/c/controller.c (linked to the static
# library) and `mpc_timing --closed-loop` run the same closed loop (same settings, obstacles,
# disturbances; the final states agree to the last digit). They are run alternately, PAIRS
# times each, and the per-step medians each prints are compared: the ratio C / Rust.
# Both run pinned to the same core (taskset, when present), so neither gets a faster one.
# Usage: tools/c_timing.sh [PAIRS] [STEPS]   (defaults 10 and 400)
set -euo pipefail
cd "$(dirname "$0")/.."
pairs=${1:-10}
steps=${2:-400}
cargo build --release -q -p tubesynth-runtime-c --lib
cargo build --release -q --example mpc_timing
exe=$(mktemp -d)/controller
cc -std=c99 -O2 -Iruntime-c/include examples/c/controller.c \
    target/release/libtubesynth_runtime_c.a -lpthread -ldl -lm -o "$exe"
median() { sort -g | awk '{a[NR]=$1} END {print (NR % 2) ? a[(NR+1)/2] : (a[NR/2]+a[NR/2+1])/2}'; }
pin=(); command -v taskset >/dev/null && pin=(taskset -c 1)
c_times=() rust_times=()
for _ in $(seq "$pairs"); do
    c_line=$("${pin[@]}" "$exe" sets/gao2014.tube.ron --steps "$steps" | head -1)
    r_line=$("${pin[@]}" target/release/examples/mpc_timing --closed-loop sets/gao2014.tube.ron --steps "$steps" | head -1)
    c_times+=("$(sed -E 's/.*step median ([0-9.]+) ms.*/\1/' <<<"$c_line")")
    rust_times+=("$(sed -E 's/.*step median ([0-9.]+) ms.*/\1/' <<<"$r_line")")
done
c_fin=$("$exe" sets/gao2014.tube.ron --steps "$steps" --print-final-state | tail -1 | cut -d' ' -f2-)
r_fin=$(target/release/examples/mpc_timing --closed-loop sets/gao2014.tube.ron --steps "$steps" --print-final-state | tail -1 | cut -d' ' -f2-)
same=$(python3 - "$c_fin" "$r_fin" 2>/dev/null <<'PY' || echo "not compared (no python3)"
import sys
a = [float(x) for x in sys.argv[1].split()]
b = [float(x) for x in sys.argv[2].split()]
print("identical" if a == b else "differ: %r %r" % (a, b))
PY
)
c_med=$(printf '%s\n' "${c_times[@]}" | median)
r_med=$(printf '%s\n' "${rust_times[@]}" | median)
echo "per-step median over $pairs runs of $steps steps: C ABI $c_med ms, Rust API $r_med ms," \
    "ratio C/Rust $(awk -v a="$c_med" -v b="$r_med" 'BEGIN {printf "%.3f", a / b}')"
echo "runs (C):    ${c_times[*]}"
echo "runs (Rust): ${rust_times[*]}"
echo "final states of the two loops: $same"
