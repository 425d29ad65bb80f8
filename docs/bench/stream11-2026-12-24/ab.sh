#!/bin/bash
# A/B of `lantern bench --stream` (stream11): main's binary and this branch's, alternated,
# ROUNDS rounds, each from its own checkout (content/ is found from the working folder).
# Usage: ab.sh MAIN_CHECKOUT BRANCH_CHECKOUT RESULTS_DIR [ROUNDS]
set -u
main=$1 branch=$2 results=$3 rounds=${4:-3}
runs=${RUNS:-/tmp/stream11-runs}
mkdir -p "$results" "$runs"
for r in $(seq 1 "$rounds"); do
    for v in main branch; do
        dir=$main
        [ "$v" = branch ] && dir=$branch
        echo "$v-$r start $(date -u +%T) $(uptime | sed 's/.*load/load/')" | tee -a "$results/load.txt"
        (cd "$dir" && build/lantern bench --stream --json --out "$runs/$v-$r") \
            >"$results/$v-$r.json" 2>"$runs/$v-$r.log"
        echo "$v-$r end   $(date -u +%T) rc $? $(uptime | sed 's/.*load/load/')" | tee -a "$results/load.txt"
    done
done
