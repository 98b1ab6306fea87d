# Cost of the explicit mechanics on AM-Bench case A (recipes/amb2018-02/case-a-mechanics.amr):
# a copy of the recipe with `finest` and `until` replaced is run with `hotm run --profile`;
# reports per run the wall time, the CPU time (user + sys of the child), the substeps, wall and
# CPU milliseconds per substep, the per-phase profile line of the last thermal step
# (`Mechanics::advance`), and the results (max surface rise, max von Mises, substeps), and the
# median over the runs. Several binaries are interleaved (A, B, A, B, ...) so that they see the
# same machine load; the results of all binaries are compared digit for digit.
#
# Run from the repository root after `cargo build --release`:
#     python3 benches/mechanics_case_a.py [--finest 30] [--until '0.4 ms'] [--reps 3]
#         [--threads 2] [--bin ./target/release/hotm --bin /tmp/hotm-old] [--thermal-only]
# `--until full` keeps the recipe's `scan_end + 0.5 ms`. `--thermal-only` drops the fixed
# bottom face, so `physics = auto` runs heat only (the mechanics' share of the run time).
import argparse, json, os, re, resource, statistics, subprocess, tempfile, time

ap = argparse.ArgumentParser()
ap.add_argument('--finest', type=float, default=30.0, help='finest spacing, um')
ap.add_argument('--until', default='0.4 ms', help="end time, e.g. '0.4 ms', or 'full'")
ap.add_argument('--reps', type=int, default=3)
ap.add_argument('--threads', type=int, default=2)
ap.add_argument('--bin', action='append', help='hotm binaries to compare (repeatable)')
ap.add_argument('--thermal-only', action='store_true')
args = ap.parse_args()
bins = args.bin or ['./target/release/hotm']

text = open('recipes/amb2018-02/case-a-mechanics.amr').read()
text = re.sub(r'finest = [0-9.]+ um', f'finest = {args.finest:g} um', text)
if args.until != 'full':
    text = text.replace('until = scan_end + 0.5 ms', f'until = {args.until}')
if args.thermal_only:
    text = text.replace('boundary bottom { mechanics = fixed }', '')
recipe = os.path.join(tempfile.mkdtemp(), 'case-a-mechanics.amr')
open(recipe, 'w').write(text)


def run(binary):
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    t = time.time()
    out = subprocess.run([binary, 'run', recipe, '--json', '--profile',
                          '--threads', str(args.threads)],
                         capture_output=True, text=True)
    wall = time.time() - t
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    cpu = (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)
    profile = [l for l in out.stderr.splitlines() if l.startswith('mechanics profile')]
    if out.returncode != 0:
        print(f'{binary}: exit {out.returncode}: {out.stderr.strip().splitlines()[-3:]}')
    d = json.loads(out.stdout) if out.stdout.strip() else {}
    m = d.get('mechanics') or {}
    n = m.get('substeps', 0)
    r = dict(wall=wall, cpu=cpu, substeps=n, rise_um=1e6 * m.get('max_surface_rise_m', 0.0),
             von_mises_gpa=1e-9 * m.get('max_von_mises_pa', 0.0),
             end_s=d.get('end_time_s'), exit=out.returncode,
             profile=profile[-1] if profile else '')
    per = f', {1e3 * wall / n:.2f} ms wall / {1e3 * cpu / n:.2f} ms CPU per substep' if n else ''
    print(f'{binary}: wall {wall:.1f} s, CPU {cpu:.1f} s, substeps {n}{per}, '
          f'rise {r["rise_um"]:.6g} um, von Mises {r["von_mises_gpa"]:.6g} GPa', flush=True)
    if r['profile']:
        print('    ' + r['profile'], flush=True)
    return r


print(f'finest {args.finest:g} um, until {args.until}, {args.threads} thread(s), load {os.getloadavg()}')
results = {b: [] for b in bins}
for _ in range(args.reps):
    for b in bins:
        results[b].append(run(b))
print(f'load after {os.getloadavg()}')
print()
print('| binary | median wall s | median CPU s | substeps | ms wall / substep | ms CPU / substep | rise um | von Mises GPa |')
print('|---|---|---|---|---|---|---|---|')
for b, rs in results.items():
    wall = statistics.median(r['wall'] for r in rs)
    cpu = statistics.median(r['cpu'] for r in rs)
    n = rs[0]['substeps']
    print(f'| {b} | {wall:.1f} | {cpu:.1f} | {n} | {1e3 * wall / max(n, 1):.2f} | '
          f'{1e3 * cpu / max(n, 1):.2f} | {rs[0]["rise_um"]:.6g} | {rs[0]["von_mises_gpa"]:.6g} |')
keys = ['substeps', 'rise_um', 'von_mises_gpa']
first = results[bins[0]][0]
same = all(r[k] == first[k] for rs in results.values() for r in rs for k in keys)
print('results identical across binaries and runs' if same else 'RESULTS DIFFER (see above)')
