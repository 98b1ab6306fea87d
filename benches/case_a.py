# AM-Bench case A (recipes/amb2018-02/case-a.amr) at the recipe's finest spacing and at half
# of it, on 1 and 2 threads: median wall time, thread scaling, microseconds per node per step,
# peak memory, and the L, W, D differences of the default run against the half-spacing run
# (the goal: within 2 % in under 60 s on 2 threads and < 2 GiB).
#
# Run from the repository root after `cargo build --release`:
#     python3 benches/case_a.py [--reps 3] [--half-reps 1] [--threads 1,2] [--finest 15]
# Runs are interleaved (1 thread, 2 threads, 1 thread, ...) so both see the same machine load.
# The half-spacing runs take several minutes each on 1 thread; `--half-threads 2` runs them on
# 2 threads only.
import argparse, json, resource, statistics, subprocess, time

ap = argparse.ArgumentParser()
ap.add_argument('--reps', type=int, default=3)
ap.add_argument('--half-reps', type=int, default=1)
ap.add_argument('--threads', default='1,2')
ap.add_argument('--half-threads', default='1,2')
ap.add_argument('--finest', type=float, default=15.0, help='default finest spacing, um')
args = ap.parse_args()
RECIPE = 'recipes/amb2018-02/case-a.amr'


def run(h_um, threads):
    cmd = ['/usr/bin/time', '-f', 'MAXRSS_KB %M', './target/release/hotm', 'run', RECIPE,
           '--json', '--threads', str(threads), '--set', f'finest={h_um:g}um']
    t = time.time()
    out = subprocess.run(cmd, capture_output=True, text=True, check=True)
    wall = time.time() - t
    rss = [int(l.split()[1]) for l in out.stderr.splitlines() if l.startswith('MAXRSS_KB')]
    d = json.loads(out.stdout)
    c, m = d['counts'], d['melt_pool']
    us = 1e6 * d['timings']['steps_s'] / (c['nodes'] * c['steps'])
    print(f'h {h_um:g} um, {threads} thread(s): wall {wall:.2f} s (steps {d["timings"]["steps_s"]:.2f} s), '
          f'{us:.2f} us/node/step, peak RSS {rss[0] / 1024 if rss else float("nan"):.0f} MB, '
          f'L {m["length_m"] * 1e6:.2f} W {m["width_m"] * 1e6:.2f} D {m["depth_m"] * 1e6:.2f} um, '
          f'nodes {c["nodes"]} steps {c["steps"]} rejected {c["rejected_steps"]} '
          f'newton {c["newton_iterations"]} cg {c["cg_iterations"]} entries {c.get("matrix_entries")}',
          flush=True)
    return dict(wall=wall, us=us, rss_mb=(rss[0] / 1024 if rss else None), pool=m, counts=c)


def series(h_um, threads_list, reps):
    res = {t: [] for t in threads_list}
    for _ in range(reps):
        for t in threads_list:
            res[t].append(run(h_um, t))
    return res


threads = [int(t) for t in args.threads.split(',')]
half_threads = [int(t) for t in args.half_threads.split(',')]
h0, h1 = args.finest, args.finest / 2
default = series(h0, threads, args.reps)
half = series(h1, half_threads, args.half_reps)

print()
print('| finest um | threads | median wall s | runs | us / node / step | peak RSS MB | nodes | steps |')
print('|---|---|---|---|---|---|---|---|')
for h, res in [(h0, default), (h1, half)]:
    for t, rs in res.items():
        if not rs:
            continue
        print(f'| {h:g} | {t} | {statistics.median(r["wall"] for r in rs):.2f} | {len(rs)} | '
              f'{statistics.median(r["us"] for r in rs):.2f} | {max(r["rss_mb"] or 0 for r in rs):.0f} | '
              f'{rs[0]["counts"]["nodes"]} | {rs[0]["counts"]["steps"]} |')
for h, res in [(h0, default), (h1, half)]:
    if 1 in res and 2 in res and res[1] and res[2]:
        s = statistics.median(r['wall'] for r in res[1]) / statistics.median(r['wall'] for r in res[2])
        print(f'thread scaling at {h:g} um (1-thread / 2-thread median wall): {s:.2f}')
a = next(rs[0]['pool'] for rs in default.values() if rs)
b = next(rs[0]['pool'] for rs in half.values() if rs)
diff = {k: 100 * (a[f'{k}_m'] / b[f'{k}_m'] - 1) for k in ['length', 'width', 'depth']}
print(f'{h0:g} um against {h1:g} um: length {diff["length"]:+.2f} %, width {diff["width"]:+.2f} %, '
      f'depth {diff["depth"]:+.2f} % (goal: within 2 %)')
