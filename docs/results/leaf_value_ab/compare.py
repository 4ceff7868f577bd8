# The leaf value before (tangent-point guide, guide.csv) and after (cost-to-go field,
# field.csv) issue 25, same worlds (seeds 1-30 on every map), RB-POMCPOW at 3,000 and
# POMCPOW at 8,000 iterations a plan, defaults otherwise: rbplan_planner_sweep --maps=all
# --episodes=30 --csv=... --config="rb:iterations=3000,pomcpow:algo=pomcpow;iterations=8000"
# from each build. Prints the paired table of docs/RESULTS.md, Part 1, "The leaf value".
import csv, math, collections
ren={}
tuning={'off-line','two-obstacles','east-start','sparse-landmarks','slit','two-landmarks-wide','long-wall-gap','gaps'}
def load(p):
    d={}
    for r in csv.DictReader(open(p)):
        d[(ren.get(r['map'],r['map']),r['config'],int(r['episode']))]=r
    return d
o=load('guide.csv'); n=load('field.csv')
maps=[]
for k in n:
    if k[0] not in maps: maps.append(k[0])
def ms(x):
    m=sum(x)/len(x); s=math.sqrt(sum((v-m)**2 for v in x)/(len(x)-1)/len(x)); return m,s
print("| map | set | RB-POMCPOW guide → field (paired) | POMCPOW guide → field (paired) | RB − POMCPOW, guide | RB − POMCPOW, field |")
print("|---|---|---|---|---|---|")
for m in maps:
    cells=[]
    for c in ['rb','pomcpow']:
        ks=[k for k in n if k[0]==m and k[1]==c]
        a=[float(o[k]['discounted_return']) for k in ks]; b=[float(n[k]['discounted_return']) for k in ks]
        d=ms([y-x for x,y in zip(a,b)])
        cells.append("%.1f → %.1f (%+.2f ± %.2f)"%(ms(a)[0],ms(b)[0],d[0],d[1]))
    for src in (o,n):
        ks=[k for k in src if k[0]==m and k[1]=='rb']
        dd=ms([float(src[k]['discounted_return'])-float(src[(m,'pomcpow',k[2])]['discounted_return']) for k in ks])
        cells.append("%+.2f ± %.2f"%dd)
    print("| %s | %s | %s |"%(m,"tuning" if m in tuning else "held out"," | ".join(cells)))
# pooled by set, clustered by episode seed
for which in ('held out','tuning'):
    for c in ['rb','pomcpow']:
        by=collections.defaultdict(list)
        for k in n:
            if k[1]!=c: continue
            if (k[0] in tuning)!=(which=='tuning'): continue
            by[k[2]].append(float(n[k]['discounted_return'])-float(o[k]['discounted_return']))
        x=[sum(v)/len(v) for v in by.values()]
        print(which,c,"field minus guide pooled: %+.2f ± %.2f (%d seeds)"%(ms(x)+(len(x),)))
for f,src in (('old',o),('new',n)):
    cnt=collections.Counter(r['outcome'] for r in src.values())
    print(f,dict(cnt))
