#!/usr/bin/env python3
"""docs/study.md section 6.1's table: each case with the linear (first folder) and the
tensionless ballast (second folder), and the tensionless PPV's change at 10 m.
Usage: table.py LINEAR_SWEEP TENSIONLESS_SWEEP"""
import csv, json, os, sys

P0 = 2 * 9.81 * (60.0 * 0.6 + 150.0)  # self-weight on one sleeper's ballast, both rails (N)


def case_row(d):
    ts = json.load(open(os.path.join(d, "track_summary.json")))
    w = ts["wheels"][0]
    with open(os.path.join(d, "sleeper_loads.csv")) as f:
        r = csv.reader(f)
        head = next(r)
        rows = [[float(v) for v in row] for row in r]
    dt = rows[1][0] - rows[0][0]
    longest, unloaded = 0, 0
    for k in range(1, len(head)):
        run, hit = 0, False
        for row in rows:
            if row[k] + P0 < 1e-6 * P0:  # total force <= 0
                run, hit = run + 1, True
                longest = max(longest, run)
            else:
                run = 0
        unloaded += hit
    ind = {x["receiver"]: x for x in csv.DictReader(open(os.path.join(d, "indicators.csv")))}
    return {
        "peak": w["max_force_n"] / 1e3,
        "x": w["max_force_n"] / w["static_force_n"],
        "air": 1e3 * w["time_without_contact_s"],
        "max": max(max(x[1:]) for x in rows) / 1e3,
        "min": min(min(x[1:]) for x in rows) / 1e3,
        "unloaded": unloaded,
        "longest": 1e3 * longest * dt,
        "ppv": {r: (1e3 * float(ind[r]["ppv_m_s"]), 1e3 * float(ind[r]["ppv_vector_m_s"])) for r in ("r08", "r10", "r16")},
        "cal": (float(ind["r10"]["a_rms_m_s2"]), float(ind["r10"]["kb_f_max"]), 1e3 * float(ind["r10"]["ppv_m_s"]), float(ind["r10"]["overall_vdb_re_5e-8_m_s"])),
    }


lin, tl = sys.argv[1], sys.argv[2]
for case in sorted(os.listdir(os.path.join(lin, "cases"))):
    pair = []
    for sweep in (lin, tl):
        d = os.path.join(sweep, "cases", case, "defect")
        pair.append(case_row(d) if os.path.exists(os.path.join(d, "indicators.csv")) else None)
    for law, c in zip(("linear", "tensionless"), pair):
        if c is None:
            print("| %s | %s | not run |  |  |  |  |" % (case, law))
            continue
        ppv = " / ".join("%.2f (%.2f)" % c["ppv"][r] for r in ("r08", "r10", "r16"))
        if law == "tensionless" and pair[0]:
            ppv += "; %+.0f / %+.0f / %+.0f %%" % tuple(
                100 * (c["ppv"][r][0] / pair[0]["ppv"][r][0] - 1) for r in ("r08", "r10", "r16"))
        print("| %s | %s | %.0f kN (x%.1f) | %.1f ms | %.0f / %.0f kN | %d, %.1f ms | %s |" % (
            case.replace("-120kmh", "").replace("kmh", " km/h"), law, c["peak"], c["x"], c["air"],
            c["max"], c["min"], c["unloaded"], c["longest"], ppv))
        if case.startswith("ramp"):
            print("|  | calibration at 10 m | a_rms %.3f m/s² | KB_F,max %.2f mm/s | PPV %.2f mm/s | VdB %.1f dB | |" % c["cal"])
