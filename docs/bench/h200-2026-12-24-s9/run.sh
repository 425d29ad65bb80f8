#!/bin/bash
# GPU run 2026-12-24 session 9: main after the rtprimary / restirq / cpuhost merges —
# tiers at 1920x1080 (restir-di's per-pass times, relmse after the shadow-ray fix), twice;
# the game bench at 640x360 and 1280x720; restir-di images with RT primary and a fisheye.
set -u
out=$1
b=.gl/bundle
mkdir -p $out/r/img $out/r/fish
nvidia-smi --query-gpu=name,driver_version --format=csv,noheader > $out/r/gpu.txt 2>&1
nproc >> $out/r/gpu.txt
L=$b/lantern
for i in 1 2; do
  timeout 200 $L bench --tiers --json --frames 30 --sizes 1920x1080 > $out/r/bench-tiers-1080p-$i.json 2>>$out/r/log.txt
  echo "tiers $i rc $?" >> $out/r/log.txt
done
timeout 120 $L bench --game --json --frames 60 > $out/r/bench-game-360p.json 2>>$out/r/log.txt; echo "game360 rc $?" >> $out/r/log.txt
timeout 120 $L bench --game --json --frames 60 --sizes 1280x720 > $out/r/bench-game-720p.json 2>>$out/r/log.txt; echo "game720 rc $?" >> $out/r/log.txt
timeout 150 $L bench --render --json --frames 60 --sizes 1280x720,1920x1080 > $out/r/bench-render.json 2>>$out/r/log.txt; echo "render rc $?" >> $out/r/log.txt
if $L render --help 2>&1 | grep -q -- '--primary'; then
  timeout 120 $L render --tier restir-di --primary rt --views 4 --size 960x540 --frames 20 --out $out/r/img >> $out/r/log.txt 2>&1
  echo "render rt-primary rc $?" >> $out/r/log.txt
  timeout 120 $L render --tier restir-di --primary rt --lens fisheye:180 --views 1 --size 1080x1080 --frames 20 --out $out/r/fish >> $out/r/log.txt 2>&1
  echo "render fisheye rc $?" >> $out/r/log.txt
fi
cd $out && tar czf results.tgz r && rm -rf r
