#!/usr/bin/env bash
# The Rust API's plans that python/tests/test_mpc.py compares tubesynth.Mpc with: runs
# examples/mpc_timing (the runtime crate's Mpc, a fresh controller per case) on the case files
# python/tests/fixtures/mpc_*.json and writes each one's output lines to mpc_*.plans.jsonl.
# runtime/tests/python_fixtures.rs checks that the committed plans are still the Rust API's.
set -euo pipefail
cd "$(dirname "$0")/.."
cargo build --release -q --example mpc_timing
for f in python/tests/fixtures/mpc_*.json; do
    out=${f%.json}.plans.jsonl
    target/release/examples/mpc_timing "$f" --reps 1 > "$out"
    echo "wrote $out ($(wc -l < "$out") plans)"
done
