# Convergence of the Eagar-Tsai verification recipe on the octree/LME kernel, exactly as
# `hotm run` runs it: `--set finest=H` refines the finest spacing, and the recipe ties the step
# to it (beam travel 1.275 h per step) and keeps the refined band fixed (0.82 spot radii);
# LME gamma 10. Errors against the quasi-steady Eagar-Tsai reference (L 186.918, W 129.543,
# D 28.980 um; shared/peers/fem/et_ref.py, `hotm::study::eagar_tsai`).
#
# Run from the repository root after `cargo build --release`:
#     python3 benches/eagar_tsai_convergence.py [--reps 3] [--threads 1] [--peer VENV_PYTHON]
# --peer runs shared/peers/fem/run_skfem.py (Q1, dt = 2h/v) with that interpreter at h = 20
# and 10 um, interleaved with the hotm runs, so both see the same machine load; --ngsolve runs
# run_ngsolve.py (P2, dt = h/v, sparse Cholesky) at h = 28 um beside hotm's 14 um level and at
# h = 20 um beside its 10 um level.
# Prints one line per run and a markdown table of medians (about 2 minutes without --peer).
import argparse, json, math, os, statistics, subprocess, time

REF = dict(L=186.918, W=129.543, D=28.980)
ap = argparse.ArgumentParser()
ap.add_argument('--reps', type=int, default=3)
ap.add_argument('--threads', type=int, default=1)
ap.add_argument('--peer', default=None, help='python of a venv with scikit-fem')
ap.add_argument('--ngsolve', default=None, help='python of a venv with ngsolve (P2, dt = h/v)')
ap.add_argument('--levels', default='40,28,20,14,10')
args = ap.parse_args()
levels = [float(h) for h in args.levels.split(',')]
RECIPE = 'recipes/verify/eagar-tsai.amr'
PEERS = '/work/shared/peers/fem'


def run_hotm(h):
    t = time.time()
    out = subprocess.run(['./target/release/hotm', 'run', RECIPE, '--json', '--threads',
                          str(args.threads), '--set', f'finest={h:g}um'],
                         capture_output=True, text=True, check=True)
    wall = time.time() - t
    d = json.loads(out.stdout)
    m = d['melt_pool']
    e = {k: 100 * (m[f'{n}_m'] * 1e6 / REF[k] - 1)
         for k, n in [('L', 'length'), ('W', 'width'), ('D', 'depth')]}
    return wall, e, d


def run_peer(h_mm, ngsolve=False):
    env = dict(os.environ, OMP_NUM_THREADS='1', OPENBLAS_NUM_THREADS='1')
    t = time.time()
    cmd = ([args.ngsolve, f'{PEERS}/run_ngsolve.py', '--h', str(h_mm), '--order', '2', '--dtfac',
            '1', '--solver', 'direct', '--threads', '1'] if ngsolve else
           [args.peer, f'{PEERS}/run_skfem.py', '--h', str(h_mm), '--order', '1', '--dtfac', '2'])
    out = subprocess.run(cmd, capture_output=True, text=True, cwd=PEERS, env=env)
    wall = time.time() - t
    line = [l for l in out.stdout.splitlines() if l.startswith('RESULT')]
    return wall, (json.loads(line[-1][len('RESULT'):]) if line else None)


rows, peer_rows, ng_rows = [], {}, {}
for h in levels:
    walls, peer_walls = [], []
    for rep in range(args.reps if h >= 14 else 1):
        wall, e, d = run_hotm(h)
        walls.append(wall)
        c = d['counts']
        print(f'hotm h {h:g} um rep {rep}: wall {wall:.2f} s, L {e["L"]:+.2f} W {e["W"]:+.2f} '
              f'D {e["D"]:+.2f} %, nodes {c["nodes"]} steps {c["steps"]} cg {c["cg_iterations"]} '
              f'entries {c.get("matrix_entries")} balance {d["energy"]["balance_error"]:.1e}',
              flush=True)
        ng_h = {14: 28, 10: 20}.get(h)
        if args.ngsolve and ng_h:
            pw, pr = run_peer(ng_h / 1000, ngsolve=True)
            ng_rows.setdefault(ng_h, [[], None])
            ng_rows[ng_h][0].append(pw)
            ng_rows[ng_h][1] = pr
            print(f'  NGSolve P2 h {ng_h} um: wall {pw:.2f} s, {pr and {k: pr.get(k) for k in pr if "err" in k}}',
                  flush=True)
        if args.peer and h in (20, 10):
            pw, pr = run_peer(h / 1000)
            peer_walls.append(pw)
            peer_rows[h] = pr
            print(f'  skfem Q1 h {h:g} um: wall {pw:.2f} s, {pr and {k: pr.get(k) for k in pr if "err" in k}}',
                  flush=True)
    rows.append((h, e, max(abs(v) for v in e.values()), statistics.median(walls), c))
    if peer_walls:
        peer_rows[h] = (peer_rows[h], statistics.median(peer_walls))

print()
print('| finest um | travel radii | err L % | err W % | err D % | max % | observed order | '
      f'wall s ({args.threads} thread, median) | nodes | steps | CG iterations | matrix entries |')
print('|---|---|---|---|---|---|---|---|---|---|---|---|')
prev = None
for h, e, mx, wall, c in rows:
    order = '' if prev is None else f'{math.log(prev[2] / mx) / math.log(prev[0] / h):.2f}'
    print(f'| {h:g} | {1.275 * h / 85:.3f} | {e["L"]:+.2f} | {e["W"]:+.2f} | {e["D"]:+.2f} | '
          f'{mx:.2f} | {order} | {wall:.2f} | {c["nodes"]} | {c["steps"]} | '
          f'{c["cg_iterations"]} | {c.get("matrix_entries")} |')
    prev = (h, e, mx)
for h, (pr, wall) in peer_rows.items():
    print(f'peer skfem Q1 h = {h:g} um: median wall {wall:.2f} s, result {pr}')
for h, (walls, pr) in ng_rows.items():
    print(f'peer NGSolve P2 h = {h:g} um: median wall {statistics.median(walls):.2f} s over '
          f'{len(walls)}, result {pr}')
