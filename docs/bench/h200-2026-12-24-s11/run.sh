#!/bin/bash
# GPU run 2026-12-24 session 11: main after the restir11 + stream11 merges (2fdf3e7).
# bench --tiers at 1920x1080 (restir-di 4 views, relmse at equal rays), twice.
set -u
out=$1
N=.gl/s11/bundle/lantern
mkdir -p $out/r
nvidia-smi --query-gpu=name,driver_version --format=csv,noheader > $out/r/gpu.txt 2>&1
nproc >> $out/r/gpu.txt
t0=$(date +%s)
for i in 1 2; do
  timeout 100 $N bench --tiers --json --frames 30 --sizes 1920x1080 > $out/r/bench-tiers-1080p-$i.json 2>>$out/r/log.txt
  echo "tiers $i rc $? t $(( $(date +%s) - t0 ))" >> $out/r/log.txt
done
cd $out && tar czf results.tgz r && rm -rf r
