#!/usr/bin/env bash
# ab.sh BIN VIEWS RUNS OUT VARIANT...: alternate variants in one window, VIEWS local views each.
# A variant is spv/<name> (scratch shaders, LANTERN_SPV_DIR) with an optional env file;
# "main" = the embedded shaders, no switch.
set -uo pipefail
bin=$1 views=$2 runs=$3 out=$4; shift 4
mkdir -p "$out"
for n in $(seq 1 "$runs"); do
  for v in "$@"; do
    echo "$v run$n $(cut -d' ' -f1-3 /proc/loadavg)" >> "$out/load.txt"
    ( if [[ $v != main ]]; then
        [[ -f /tmp/cpuhost4/spv/$v/env ]] && source /tmp/cpuhost4/spv/$v/env
        export LANTERN_SPV_DIR=/tmp/cpuhost4/spv/$v
      fi
      LANTERN_BENCH_VIEWS=$views "$bin" bench --game --json --frames 16 > "$out/$v-run$n.json" 2>"$out/$v-run$n.err" )
  done
done
