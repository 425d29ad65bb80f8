#!/usr/bin/env bash
# ab.sh BIN_DIR VIEWS RUNS OUT VARIANT...: alternate scratch shader variants (spv/<variant>;
# "main" = the embedded shaders) in one window, VIEWS local views each.
set -uo pipefail
bin=$1 views=$2 runs=$3 out=$4; shift 4
mkdir -p "$out"
for n in $(seq 1 "$runs"); do
  for v in "$@"; do
    echo "$v run$n $(cut -d' ' -f1-3 /proc/loadavg)" >> "$out/load.txt"
    if [[ $v == main ]]; then
      LANTERN_BENCH_VIEWS=$views "$bin/lantern" bench --game --json --frames 16 > "$out/$v-run$n.json" 2>/dev/null
    else
      ( [[ -f /tmp/cpuhost3/spv/$v/env ]] && source /tmp/cpuhost3/spv/$v/env
      LANTERN_SPV_DIR=/tmp/cpuhost3/spv/$v LANTERN_BENCH_VIEWS=$views "$bin/lantern" bench --game --json --frames 16 > "$out/$v-run$n.json" 2>"$out/$v-run$n.err" )
    fi
  done
done
