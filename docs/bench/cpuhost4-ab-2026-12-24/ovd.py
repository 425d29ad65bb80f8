#!/usr/bin/env python3
"""ovd.py OUT: fragments shaded per pixel from the heavy-loop variants (medians over runs).
G-buffer delta (ovd0 - base) over the lighting pass's delta (ovl0 - base) = shaded fragment
vectors per screen pixel; ovd0 over ovd1 (the same loop behind the depth pre-pass) = per covered pixel."""
import glob, json, statistics, sys
out = sys.argv[1]
def rows(name, variant="all_lights"):
    r = []
    for f in sorted(glob.glob(f"{out}/{name}-run*.json")):
        try: d = json.load(open(f))
        except Exception: continue
        for lv in d["local_views"]: r.append(lv[variant])
    return r
def pv(name, key):
    rs = rows(name)
    if not rs: return None
    n = len(rs[0]["per_view"])
    return [statistics.median(x["per_view"][v][key] for x in rs) for v in range(n)]
g = {n: pv(n, "gbuffer_ms_median") for n in ["base", "pre", "ovd0", "ovd1", "ovl0"]}
t = {n: pv(n, "view_ms_median") for n in ["base", "pre", "ovd0", "ovd1", "ovl0"]}
for v in range(len(g["base"])):
    light = lambda n: t[n][v] - g[n][v]
    dg0 = g["ovd0"][v] - g["base"][v]
    dg1 = g["ovd1"][v] - g["pre"][v]
    dl = light("ovl0") - light("base")
    print(f"view {v}: gbuf base {g['base'][v]:.1f} pre {g['pre'][v]:.1f} ovd0 {g['ovd0'][v]:.1f} ovd1 {g['ovd1'][v]:.1f}; "
          f"light base {light('base'):.1f} ovl0 {light('ovl0'):.1f} | d_gbuf {dg0:.1f} d_gbuf_prepass {dg1:.1f} d_light {dl:.1f} "
          f"| shaded/screen px {dg0/dl:.2f}, covered/screen px {dg1/dl:.2f}, shaded/covered {dg0/dg1:.2f}")
