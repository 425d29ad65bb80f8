#!/usr/bin/env python3
"""Medians over the runs of ab.sh: summary.py OUT_DIR. Per side (a, b) and view count:
host frame, G-buffer and whole view pass (all views), the CPU's cluster build, and per
view its G-buffer and opaque triangles (all_lights and no_point_lights)."""
import glob, json, statistics, sys

out = sys.argv[1]
for variant in ["all_lights", "no_point_lights"]:
    print(f"## {variant}")
    for views in [1, 2, 4]:
        for side in ["a", "b"]:
            rows = []
            for f in sorted(glob.glob(f"{out}/{side}-run*.json")):
                d = json.load(open(f))
                r = next(x for x in d["local_views"] if x["views"] == views)
                rows.append(r[variant])
            if not rows:
                continue
            med = lambda key: statistics.median(x[key] for x in rows)
            gp = lambda key: statistics.median(x["gpu_pass_ms_median"][key] for x in rows)
            line = (f"{side} {views} view(s): host {med('host_frame_ms_median'):6.1f} "
                    f"(runs {', '.join('%.1f' % x['host_frame_ms_median'] for x in rows)}) "
                    f"gbuffer {gp('gbuffer_all'):5.1f} views {gp('views_all'):6.1f}")
            if "cpu_clusters_ms_median" in rows[0]:
                line += f" cpu_clusters {med('cpu_clusters_ms_median'):.2f}"
                pv = []
                for v in range(views):
                    g = statistics.median(x["per_view"][v]["gbuffer_ms_median"] for x in rows)
                    pv_last = rows[-1]["per_view"][v]
                    # triangles_median (later builds) or the last frame's (earlier ones)
                    t = pv_last.get("triangles_median", pv_last.get("triangles"))["opaque"]
                    pv.append(f"v{v} {g:.1f} ms/{t / 1000:.1f}k tri")
                line += " | " + ", ".join(pv)
            print(line)
