import csv,sys,os
out=sys.argv[1]
def rows(p): return list(csv.DictReader(open(p)))
d=rows(f'{out}/tables/defect.csv'); r=rows(f'{out}/tables/reference.csv')
def vdir(f,v):
    return 'base' if f=='(base)' else f"{f.replace('[','_').replace(']','_')}={v}"
def ppv25(f,v):
    p=f'{out}/variants/{vdir(f,v)}/reference/indicators.csv'
    for x in csv.DictReader(open(p)):
        if x['receiver']=='r25': return float(x['ppv_m_s'])*1e3
b25=ppv25('(base)','')
print('| variant | ramp PPV 10 m [mm/s] | ramp KB_F,max | ramp a_rms [m/s²] | ramp VdB | ramp q | smooth PPV 10 m | smooth PPV 25 m | smooth q |')
print('|---|---|---|---|---|---|---|---|---|')
for a,b in zip(d,r):
    f,v=a['field'],a['value']
    name='base (default, h = 0.2 m)' if f=='(base)' else f'{f}={v}'
    def c(x,key,scale=1,fmt='{:.2f}'):
        val=float(x[key])*scale; ch=x[key+' change %']
        return fmt.format(val)+('' if ch=='' else f' ({float(ch):+.0f} %)')
    vdb=float(a['VdB re 5e-8 m/s [dB]']); vdb0=float(d[0]['VdB re 5e-8 m/s [dB]'])
    s25=ppv25(f,v)
    print(f"| {name} | {c(a,'PPV max component [mm/s]')} | {c(a,'KB_F,max [-]')} | {c(a,'a_rms unweighted [mm/s²]',1e-3,'{:.3f}')} | {vdb:.1f}" + ('' if f=='(base)' else f" ({vdb-vdb0:+.1f} dB)") + f" | {float(a['decay q (5-25 m)']):.2f} | {c(b,'PPV max component [mm/s]',1,'{:.3f}')} | {s25:.3f}" + ('' if f=='(base)' else f" ({100*(s25-b25)/b25:+.0f} %)") + f" | {float(b['decay q (5-25 m)']):.2f} |")
