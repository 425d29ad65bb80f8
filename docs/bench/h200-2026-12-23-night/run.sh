#!/bin/bash
# GPU run 2026-12-23 session 6 (2): stream bench with one frame's rows on several encoder workers and 4 decode threads, parallel vs serial side by side.
set -u
out=$1
b=.gl/bundle
mkdir -p $out/r
nvidia-smi --query-gpu=name,driver_version --format=csv,noheader > $out/r/gpu.txt 2>&1
nproc >> $out/r/gpu.txt
L=$b/lantern
$L bench --stream --json > $out/r/bench-stream-a.json 2>>$out/r/log.txt
$L bench --stream --json > $out/r/bench-stream-b.json 2>>$out/r/log.txt
$L bench --tiers --json --frames 20 --sizes 640x360 > $out/r/bench-tiers.json 2>>$out/r/log.txt
echo done >> $out/r/log.txt
cd $out && tar czf results.tgz r && rm -rf r
