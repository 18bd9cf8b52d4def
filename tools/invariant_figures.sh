#!/usr/bin/env bash
# Regenerate docs/figures/invariant_ci.svg and invariant_ci_not_converged.svg: C∞ of MPT3's
# double-integrator example (A = [[1,1],[0,1]], B = [[1],[0.5]], X = [-5,5]², U = [-1,1]), run
# to convergence and stopped after 3 iterations (the outer iterate and the certified inner set).
set -euo pipefail
cd "$(dirname "$0")/.."
cargo build --release --quiet
bin=$PWD/target/release/tubesynth
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
cd "$work"
echo '[[1,1],[0,1]]' > A.json
echo '[[1],[0.5]]' > B.json
box() { # box NAME HALF DIM
    local rows="" b="" sep=""
    for ((i = 0; i < $3; i++)); do
        for s in 1 -1; do
            local r=""
            for ((j = 0; j < $3; j++)); do
                r+="$([ $j -gt 0 ] && echo ,)$([ $i -eq $j ] && echo $s || echo 0)"
            done
            rows+="$sep[$r]"; b+="$sep$2"; sep=","
        done
    done
    echo "{\"format\": \"tubesynth-polytope\", \"version\": 1, \"dim\": $3, \"h\": {\"a\": [$rows], \"b\": [$b]}}" > "$1"
}
box X.json 5 2
box U.json 1 1
"$bin" invariant --a A.json --b B.json --x X.json --u U.json --kind ci -o ci.json
"$bin" invariant --a A.json --b B.json --x X.json --u U.json --kind ci --max-iterations 3 -o nc.json
# plotted from the work directory, so that the titles name ci.json and nc.json alone
"$bin" plot ci.json -o "$OLDPWD/docs/figures/invariant_ci.svg"
"$bin" plot nc.json -o "$OLDPWD/docs/figures/invariant_ci_not_converged.svg"
