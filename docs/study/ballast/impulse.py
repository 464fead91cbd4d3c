#!/usr/bin/env python3
"""The first axle's impact in the sum of the exported sleeper loads (both rails), and at the
sleeper just past the joint (x = 0.3 m): extremes and impulse beyond the quasi-static level
over windows after the impact. Usage: impulse.py CASE_DIR... (a sweep case folder)."""
import csv, sys

for case in sys.argv[1:]:
    r = csv.reader(open(case + "/defect/sleeper_loads.csv"))
    head = next(r)
    rows = [[float(v) for v in row] for row in r]
    t = [row[0] for row in rows]
    dt = t[1] - t[0]
    near = head.index("sleeper_x=0.300")
    total = [sum(row[1:]) for row in rows]
    before = [s for ti, s in zip(t, total) if 0.60 <= ti < 0.68]
    base = sum(before) / len(before)
    near_base = sum(row[near] for row, ti in zip(rows, t) if 0.60 <= ti < 0.68) / len(before)
    out = []
    for w in (0.02, 0.05, 0.1):
        sel = [i for i, ti in enumerate(t) if 0.68 <= ti < 0.69 + w]
        out.append("impulse to +%d ms %.1f kN s (x=0.3: %.2f)" % (
            1e3 * w, sum(total[i] - base for i in sel) * dt / 1e3,
            sum(rows[i][near] - near_base for i in sel) * dt / 1e3))
    sel = [i for i, ti in enumerate(t) if 0.68 <= ti < 0.80]
    print("%s: sum max %.0f min %.0f kN (quasi-static %.0f); x=0.3 max %.0f min %.0f kN; %s" % (
        case.rstrip("/").split("/")[-3] + "/" + case.rstrip("/").split("/")[-1],
        max(total[i] for i in sel) / 1e3, min(total[i] for i in sel) / 1e3, base / 1e3,
        max(rows[i][near] for i in sel) / 1e3, min(rows[i][near] for i in sel) / 1e3,
        "; ".join(out)))
