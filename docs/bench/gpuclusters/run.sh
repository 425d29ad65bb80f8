#!/bin/bash
# GPU run for the compute light-cluster build (issue 8; runtime/render/ClusterBuildPass.h):
# the game bench with each build forced (--clusters cpu / gpu), side by side, at 640x360 and
# 1280x720, each pair twice in alternation so drift lands on both; then the cluster, lighting
# and golden tests where the test binary was carried along (build/tests/lantern_tests, or $2).
#   docs/bench/gpuclusters/run.sh OUT_DIR [TEST_BINARY]
# Reads: per case all_lights.host_frame_ms_median, gpu_frame_ms_median,
# gpu_pass_ms_median.clusters (the compute build's GPU time, all views), cpu_clusters_ms_median
# (~0 with gpu), cluster_build (which ran), light_entries_median (equal for both builds).
set -u
out=$1
tests=${2:-build/tests/lantern_tests}
b=.gl/bundle
L=$b/lantern
mkdir -p $out/r
nvidia-smi --query-gpu=name,driver_version --format=csv,noheader > $out/r/gpu.txt 2>&1
nproc >> $out/r/gpu.txt
for i in 1 2; do
  for size in 640x360 1280x720; do
    for c in cpu gpu; do
      timeout 150 $L bench --game --json --frames 60 --sizes $size --clusters $c \
        > $out/r/bench-game-$size-$c-$i.json 2>>$out/r/log.txt
      echo "game $size $c $i rc $?" >> $out/r/log.txt
    done
  done
done
if [ -x "$tests" ]; then
  LANTERN_VALIDATION=1 timeout 400 "$tests" -tc='light clusters*,lighting*,golden*' \
    > $out/r/tests.txt 2>&1
  echo "tests rc $?" >> $out/r/log.txt
else
  echo "tests: $tests not found, not run" >> $out/r/log.txt
fi
cd $out && tar czf results.tgz r && rm -rf r
