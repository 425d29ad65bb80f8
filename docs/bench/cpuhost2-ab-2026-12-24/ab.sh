#!/usr/bin/env bash
# A/B of two lantern builds, alternated in one window: ab.sh DIR_A DIR_B RUNS OUT_DIR.
# Each DIR holds a `lantern` binary and its content/default (copied from a build dir), so
# both read the content they were built with. Writes OUT_DIR/{a,b}-runN.json and the
# load average before each run (load.txt).
set -euo pipefail
a=$1 b=$2 runs=$3 out=$4
mkdir -p "$out"
for n in $(seq 1 "$runs"); do
  for side in a b; do
    dir=$a; [[ $side == b ]] && dir=$b
    echo "$side run$n $(cut -d' ' -f1-3 /proc/loadavg)" >> "$out/load.txt"
    "$dir/lantern" bench --game --json --frames 16 > "$out/$side-run$n.json" 2>/dev/null
  done
done
