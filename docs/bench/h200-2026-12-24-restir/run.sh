#!/bin/bash
# GPU run 2026-12-23 session 7 (2): the tiers at 1920x1080 with restir-di by the RT pipeline
# (main at 0da4f1a: restirrt, restirlights, restirgi merged), the reference and relMSE at 160x90, a 4-view restir-di image.
set -u
out=$1
b=.gl/bundle
mkdir -p $out/r/img
nvidia-smi --query-gpu=name,driver_version --format=csv,noheader > $out/r/gpu.txt 2>&1
nproc >> $out/r/gpu.txt
L=$b/lantern
timeout 300 $L bench --tiers --json --frames 30 --sizes 1920x1080 > $out/r/bench-tiers-1080p.json 2>>$out/r/log.txt
echo "tiers rc $?" >> $out/r/log.txt
timeout 120 $L render --tier restir-di --views 4 --size 960x540 --frames 20 --out $out/r/img >> $out/r/log.txt 2>&1
echo "render rc $?" >> $out/r/log.txt
cd $out && tar czf results.tgz r && rm -rf r
