#!/usr/bin/env python3
"""Medians over the A/B runs of ab.sh: 640x360 overhead, ratio and parts, per variant."""
import json, statistics, sys, pathlib

results = pathlib.Path(sys.argv[1])
size = (int(sys.argv[2]), int(sys.argv[3])) if len(sys.argv) > 3 else (640, 360)
rows = {}
for f in sorted(results.glob("*-*.json")):
    variant = f.stem.rsplit("-", 1)[0]
    try:
        doc = json.loads(f.read_text())
    except json.JSONDecodeError:
        print(f"{f.name}: no JSON"); continue
    for mode in ("parallel", "serial"):
        ratio = next((r for r in doc["ratio"] if (r["width"], r["height"]) == size and r["mode"] == mode), None)
        pipe = next((p for p in doc["pipeline"] if (p["width"], p["height"]) == size and p.get("mode") == mode), None)
        if not ratio or not pipe:
            continue
        row = {"floor": ratio["floor_ms_p50"], "p50": ratio["overhead_ms_p50"], "p95": ratio["overhead_ms_p95"],
               "ratio50": ratio["ratio_p50"], "ratio95": ratio["ratio_p95"], "fps": pipe["fps"], "q": ratio["quality"]}
        for k, v in pipe["parts_ms"].items():
            row[k.replace("_ms", "")] = v["p50"]
        rows.setdefault((variant, mode), []).append(row)
        print(f"{f.name:14s} {mode:8s} " + " ".join(f"{k} {v:.2f}" for k, v in row.items()))
print()
for (variant, mode), rs in sorted(rows.items()):
    keys = rs[0].keys()
    med = {k: statistics.median(r.get(k, 0.0) for r in rs) for k in keys}
    print(f"median {variant:6s} {mode:8s} n={len(rs)} " + " ".join(f"{k} {v:.2f}" for k, v in med.items()))
