#!/usr/bin/env python3
"""light.py OUT A B: per run, the lighting passes (views_all - gbuffer_all, all views) of A and B and B/A."""
import glob, json, sys, statistics
out, a, b = sys.argv[1:4]
for variant in ["all_lights", "no_point_lights"]:
    rat = []
    for n in range(1, 20):
        try:
            da = json.load(open(f"{out}/{a}-run{n}.json"))["local_views"]
            db = json.load(open(f"{out}/{b}-run{n}.json"))["local_views"]
        except Exception:
            continue
        for la, lb in zip(da, db):
            ga, gb = la[variant]["gpu_pass_ms_median"], lb[variant]["gpu_pass_ms_median"]
            xa, xb = ga["views_all"] - ga["gbuffer_all"], gb["views_all"] - gb["gbuffer_all"]
            pva = [v["view_ms_median"] - v["gbuffer_ms_median"] for v in la[variant]["per_view"]]
            pvb = [v["view_ms_median"] - v["gbuffer_ms_median"] for v in lb[variant]["per_view"]]
            rat.append(xb / xa)
            print(f"{variant:16s} views {la['views']} run{n}: lighting {a} {xa:6.1f} {b} {xb:6.1f} ({xb/xa:.2f}) per view "
                  f"{' '.join('%.1f' % x for x in pva)} -> {' '.join('%.1f' % x for x in pvb)}; host {la[variant]['host_frame_ms_median']:.1f} -> {lb[variant]['host_frame_ms_median']:.1f}")
    if rat: print(f"{variant}: median ratio {statistics.median(rat):.2f}")
