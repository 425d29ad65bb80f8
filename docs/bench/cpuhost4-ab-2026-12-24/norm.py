#!/usr/bin/env python3
"""norm.py OUT VARIANT...: per run, the lighting passes over the G-buffer of the same frames
(the G-buffer's code is the same in every variant, so it stands for the load the run saw)."""
import glob, json, sys, statistics
out = sys.argv[1]
for variant in ["all_lights", "no_point_lights"]:
    for name in sys.argv[2:]:
        xs = []
        for f in sorted(glob.glob(f"{out}/{name}-run*.json")):
            try: lv = json.load(open(f))["local_views"]
            except Exception: continue
            for l in lv:
                g = l[variant]["gpu_pass_ms_median"]
                xs.append((g["views_all"] - g["gbuffer_all"]) / g["gbuffer_all"])
        if xs: print(f"{variant:16s} {name:8s} lighting/gbuffer per run {' '.join('%.2f' % x for x in xs)} median {statistics.median(xs):.2f}")
