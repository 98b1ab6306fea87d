# Convergence of the Eagar-Tsai verification recipe on the octree/LME kernel: finest spacing
# and step refined together (travel per step proportional to h), refined band fixed at 100 um,
# LME gamma 5; errors against the quasi-steady Eagar-Tsai reference (L 186.918, W 129.543,
# D 28.980 um; shared/peers/fem/et_ref.py). Run from the repository root after
# `cargo build --release`:  python3 benches/eagar_tsai_convergence.py  (about 3 minutes).
# Writes its recipe variants to /tmp/conv/.
import os; os.makedirs("/tmp/conv", exist_ok=True)
import json, subprocess, re, time, sys, statistics
REF = dict(L=186.918, W=129.543, D=28.980)
base = open('recipes/verify/eagar-tsai.amr').read()
rows = []
for h in [40, 28, 20, 14, 10]:
    travel = 0.6 * h / 20
    txt = base.replace('resolution { finest = finest  coarsest = 160 um  refine_within = 2 * finest  gamma = 5 }',
                       f'resolution {{ finest = {h} um  coarsest = 160 um  refine_within = 100 um  gamma = 5 }}')
    txt = re.sub(r'step \{ max_travel = 0\.6', f'step {{ max_travel = {travel:.4f}', txt)
    assert f'finest = {h} um' in txt and f'max_travel = {travel:.4f}' in txt
    p = f'/tmp/conv/et{h}.amr'; open(p,'w').write(txt)
    walls = []
    for rep in range(3 if h >= 14 else 1):
        t = time.time()
        out = subprocess.run(['./target/release/hotm','run',p,'--json','--threads','1'], capture_output=True, text=True)
        walls.append(time.time()-t)
        d = json.loads(out.stdout)
    m = d['melt_pool']
    e = {k: 100*(m[f'{n}_m']*1e6/REF[k]-1) for k,n in [('L','length'),('W','width'),('D','depth')]}
    rows.append((h, travel, e, max(abs(v) for v in e.values()), statistics.median(walls), d['counts']['nodes'], d['counts']['steps']))
    print(rows[-1], flush=True)
import math
print('| finest um | travel radii | err L % | err W % | err D % | max % | observed order | wall s (1 thread, median) | nodes | steps |')
print('|---|---|---|---|---|---|---|---|---|---|')
prev = None
for r in rows:
    order = '' if prev is None else f'{math.log(prev[3]/r[3])/math.log(prev[0]/r[0]):.2f}'
    print(f'| {r[0]} | {r[1]:.2f} | {r[2]["L"]:+.2f} | {r[2]["W"]:+.2f} | {r[2]["D"]:+.2f} | {r[3]:.2f} | {order} | {r[4]:.2f} | {r[5]} | {r[6]} |')
    prev = r
