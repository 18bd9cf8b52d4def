#!/usr/bin/env bash
# Run every shipped scenario (docs/results.md) into out/<scenario>/ and copy the figures that
# docs/results.md, docs/families.md and docs/identification.md show into docs/figures/results/.
# Takes about 1.5 min on a 2-core machine, most of it for §7.1 and the Pacejka speed sweep.
set -euo pipefail
cd "$(dirname "$0")/.."
cargo build --release --quiet
bin=target/release/tubesynth
for s in paper_7 paper_7_1 paper_7_1_model paper_7_2 paper_8_1_50 paper_8_1_80 paper_8_2 paper_8_3 \
         speed_sweep speed_sweep_pacejka paper_7_1_identified paper_7_2_identified; do
    /usr/bin/env time -f "[$s: %e s wall]" "$bin" simulate "examples/scenarios/$s.ron" -o "out/$s" | grep -v '^wrote'
done
mkdir -p docs/figures/results
for f in paper_7_1/trajectory paper_7_1/bundle paper_7_1/states paper_7_1/inputs paper_7_2/bundle \
         paper_8_1_50/trajectory paper_8_1_50/states paper_8_1_80/trajectory paper_8_2/trajectory \
         paper_8_3/trajectory speed_sweep/schedule speed_sweep/trajectory \
         speed_sweep_pacejka/schedule paper_7_1_identified/states; do
    cp "out/$f.svg" "docs/figures/results/${f/\//_}.svg"
done
