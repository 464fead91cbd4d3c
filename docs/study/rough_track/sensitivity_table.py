# Partial table of a sensitivity study: every complete variant's indicators at 10 m (and
# the smooth PPV at 25 m), the decay exponent of the largest-component PPV over 5-25 m.
import csv, json, math, os, sys
out = sys.argv[1]
def ind(v, passage):
    p = f'{out}/variants/{v}/{passage}/indicators.csv'
    return {r['receiver']: r for r in csv.DictReader(open(p))}
def q(rows):
    pts = [(float(r['receiver'][1:]), float(r['ppv_m_s'])) for r in rows.values()]
    xs = [math.log(d) for d, _ in pts]; ys = [math.log(p) for _, p in pts]
    n = len(xs); mx = sum(xs)/n; my = sum(ys)/n
    return -sum((x-mx)*(y-my) for x, y in zip(xs, ys)) / sum((x-mx)**2 for x in xs)
vs = []
for v in sorted(os.listdir(f'{out}/variants'), key=lambda v: (v != 'base', v)):
    m = f'{out}/variants/{v}/manifest.json'
    if os.path.exists(m) and json.load(open(m)).get('status') == 'complete':
        vs.append(v)
base = None
print('| variant | ramp PPV 10 m [mm/s] | ramp KB_F,max | ramp a_rms [m/s²] | ramp q | smooth PPV 10 m | smooth PPV 25 m | smooth KB_F,max 10 m | smooth q |')
print('|---|---|---|---|---|---|---|---|---|')
for v in vs:
    d, r = ind(v, 'defect'), ind(v, 'reference')
    row = [float(d['r10']['ppv_m_s'])*1e3, float(d['r10']['kb_f_max']), float(d['r10']['a_rms_m_s2']), q(d),
           float(r['r10']['ppv_m_s'])*1e3, float(r['r25']['ppv_m_s'])*1e3, float(r['r10']['kb_f_max']), q(r)]
    if base is None: base = row
    def c(i, fmt):
        s = fmt.format(row[i])
        return s if v == 'base' or i in (3, 7) else s + f' ({100*(row[i]-base[i])/base[i]:+.0f} %)'
    print(f"| {v} | {c(0,'{:.2f}')} | {c(1,'{:.2f}')} | {c(2,'{:.3f}')} | {c(3,'{:.2f}')} | {c(4,'{:.3f}')} | {c(5,'{:.3f}')} | {c(6,'{:.3f}')} | {c(7,'{:.2f}')} |")
