#!/bin/bash
# GPU run 2026-12-24 session 10: main after the gpuclusters + cpuhost3 + restir10 merges.
# 1 game bench with the CPU / compute cluster build side by side (640x360, 1280x720, twice);
# 2 tiers bench (restir-di 4 views 1080p, relmse at equal rays) of this build twice and of the
#   session's start (before/) once, alternated; 3 restir-di and restir-gi images by RT pipeline.
set -u
out=$1
N=.gl/s10/bundle/lantern
B=.gl/s10/before/lantern
mkdir -p $out/r/img
nvidia-smi --query-gpu=name,driver_version --format=csv,noheader > $out/r/gpu.txt 2>&1
nproc >> $out/r/gpu.txt
t0=$(date +%s)
for i in 1 2; do
  for size in 640x360 1280x720; do
    for c in cpu gpu; do
      timeout 90 $N bench --game --json --frames 60 --sizes $size --clusters $c \
        > $out/r/bench-game-$size-$c-$i.json 2>>$out/r/log.txt
      echo "game $size $c $i rc $? t $(( $(date +%s) - t0 ))" >> $out/r/log.txt
    done
  done
done
timeout 100 $N bench --tiers --json --frames 30 --sizes 1920x1080 > $out/r/bench-tiers-1080p-new-1.json 2>>$out/r/log.txt
echo "tiers new 1 rc $? t $(( $(date +%s) - t0 ))" >> $out/r/log.txt
timeout 100 $B bench --tiers --json --frames 30 --sizes 1920x1080 > $out/r/bench-tiers-1080p-before-1.json 2>>$out/r/log.txt
echo "tiers before 1 rc $? t $(( $(date +%s) - t0 ))" >> $out/r/log.txt
timeout 100 $N bench --tiers --json --frames 30 --sizes 1920x1080 > $out/r/bench-tiers-1080p-new-2.json 2>>$out/r/log.txt
echo "tiers new 2 rc $? t $(( $(date +%s) - t0 ))" >> $out/r/log.txt
timeout 60 $N render --tier restir-di --views 4 --size 960x540 --frames 20 --out $out/r/img >> $out/r/log.txt 2>&1
echo "render restir-di rc $? t $(( $(date +%s) - t0 ))" >> $out/r/log.txt
timeout 60 $N render --tier restir-gi --primary rt --lens fisheye:180 --views 1 --size 1080x1080 --frames 20 --out $out/r/img >> $out/r/log.txt 2>&1
echo "render fisheye gi rc $? t $(( $(date +%s) - t0 ))" >> $out/r/log.txt
cd $out && tar czf results.tgz r && rm -rf r
