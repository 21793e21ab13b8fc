#!/usr/bin/env python3
"""scripts/filter-tables.py [DIR]: point against filtered from the quality benchmark's CSVs.

Reads DIR/<scene>.csv (default target/quality, written by `cargo bench --bench quality`) and
prints, per scene, uniform N×N point and filtered side by side (RMSE, 99.9th percentile, worst
pixel, seconds, filtered/point time), and the adaptive points at threshold 0.02: the tables
docs/texture-filtering.md quotes.
"""
import csv
import sys
from pathlib import Path

root = Path(sys.argv[1] if len(sys.argv) > 1 else "target/quality")
for path in sorted(root.glob("*.csv")):
    rows = list(csv.DictReader(path.open()))
    by = {(r["mode"], r["param"], r["n"]): r for r in rows}
    print(f"\n{path.stem}\n")
    print("| N×N | point RMSE | filtered RMSE | point p99.9 | filtered p99.9 | point max | filtered max | point s | filtered s | filtered/point |")
    print("|---|---|---|---|---|---|---|---|---|---|")
    for n in ["1", "2", "3", "4", "6", "8"]:
        p, f = by.get(("uniform", "", n)), by.get(("uniform-filtered", "", n))
        if not (p and f):
            continue
        print(f"| {n}×{n} | {float(p['rmse']):.5f} | {float(f['rmse']):.5f} | {float(p['p999_err']):.4f} | "
              f"{float(f['p999_err']):.4f} | {float(p['max_err']):.4f} | {float(f['max_err']):.4f} | "
              f"{float(p['seconds']):.3f} | {float(f['seconds']):.3f} | {float(f['seconds']) / float(p['seconds']):.2f} |")
    print("\n| adaptive at 0.02, finest | point RMSE | filtered RMSE | point spp | filtered spp | point s | filtered s | filtered/point |")
    print("|---|---|---|---|---|---|---|---|")
    for n in ["2", "4", "8"]:
        p, f = by.get(("adaptive", "0.02", n)), by.get(("adaptive-filtered", "0.02", n))
        if not (p and f):
            continue
        print(f"| {n}×{n} | {float(p['rmse']):.5f} | {float(f['rmse']):.5f} | {float(p['samples_per_pixel']):.2f} | "
              f"{float(f['samples_per_pixel']):.2f} | {float(p['seconds']):.3f} | {float(f['seconds']):.3f} | "
              f"{float(f['seconds']) / float(p['seconds']):.2f} |")
