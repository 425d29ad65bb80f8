#!/usr/bin/env python3
"""sum.py OUT: medians per variant over the runs of ab.sh."""
import glob, json, re, statistics, sys
out = sys.argv[1]
names = sorted({re.sub(r"-run\d+\.json$", "", f.split("/")[-1]) for f in glob.glob(f"{out}/*-run*.json")})
for variant in ["all_lights", "no_point_lights"]:
    print(f"## {variant}")
    for name in names:
        rows = []
        for f in sorted(glob.glob(f"{out}/{name}-run*.json")):
            try:
                d = json.load(open(f))
            except Exception:
                continue
            for r in d["local_views"]:
                rows.append(r[variant])
        if not rows:
            continue
        med = lambda k: statistics.median(x[k] for x in rows)
        gp = lambda k: statistics.median(x["gpu_pass_ms_median"][k] for x in rows)
        pv = [statistics.median(x["per_view"][v]["gbuffer_ms_median"] for x in rows) for v in range(len(rows[0]["per_view"]))]
        pvv = [statistics.median(x["per_view"][v]["view_ms_median"] for x in rows) for v in range(len(rows[0]["per_view"]))]
        print(f"{name:12s} n={len(rows)} host {med('host_frame_ms_median'):6.1f} (runs {' '.join('%.1f' % x['host_frame_ms_median'] for x in rows)}) "
              f"gpu {med('gpu_frame_ms_median'):6.1f} gbuf {gp('gbuffer_all'):5.1f} views {gp('views_all'):6.1f} tonemap {gp('tonemap_all'):4.2f} "
              f"| per view gbuf {' '.join('%.1f' % g for g in pv)} view {' '.join('%.1f' % g for g in pvv)}")
