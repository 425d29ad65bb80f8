#!/bin/bash
# GPU run 2026-12-24 session 9 (2): main after the rtpipe + restirerr merges — restir-gi and
# --primary rt by RT pipeline on NVIDIA, relmse after the spatial-weights fix.
set -u
out=$1
b=.gl/bundle
mkdir -p $out/r/img $out/r/fish $out/r/gi
nvidia-smi --query-gpu=name,driver_version --format=csv,noheader > $out/r/gpu.txt 2>&1
L=$b/lantern
for i in 1 2; do
  timeout 200 $L bench --tiers --json --frames 30 --sizes 1920x1080 > $out/r/bench-tiers-1080p-$i.json 2>>$out/r/log.txt
  echo "tiers $i rc $?" >> $out/r/log.txt
done
timeout 120 $L render --tier restir-di --primary rt --views 4 --size 960x540 --frames 20 --out $out/r/img >> $out/r/log.txt 2>&1
echo "render rt-primary rc $?" >> $out/r/log.txt
timeout 120 $L render --tier restir-gi --primary rt --lens fisheye:180 --views 1 --size 1080x1080 --frames 20 --out $out/r/fish >> $out/r/log.txt 2>&1
echo "render fisheye gi rc $?" >> $out/r/log.txt
timeout 120 $L render --tier restir-gi --views 4 --size 960x540 --frames 20 --out $out/r/gi >> $out/r/log.txt 2>&1
echo "render gi rc $?" >> $out/r/log.txt
timeout 120 $L render --tier restir-gi --views 4 --size 960x540 --frames 20 --validation --out $out/r/gi >> $out/r/validation.txt 2>&1
echo "render gi validation rc $?" >> $out/r/log.txt
timeout 120 $L bench --game --json --frames 60 > $out/r/bench-game-360p.json 2>>$out/r/log.txt; echo "game360 rc $?" >> $out/r/log.txt
timeout 120 $L bench --game --json --frames 60 --sizes 1280x720 > $out/r/bench-game-720p.json 2>>$out/r/log.txt; echo "game720 rc $?" >> $out/r/log.txt
cd $out && tar czf results.tgz r && rm -rf r
