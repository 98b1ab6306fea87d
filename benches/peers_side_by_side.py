#!/usr/bin/env python3
"""hotm and the FE peers on the Eagar-Tsai verification case, measured in one run of this script on the
same machine: error of the melt pool (largest of length, width, depth against the quasi-steady
Eagar-Tsai solution) against wall time, one thread each.

Run from the repository root:

    python3 benches/peers_side_by_side.py            # about 5 minutes on the 2-core machine
    python3 benches/peers_side_by_side.py --full     # the peers' whole final list (~20 min)

What it does:
  1. makes a Python venv OUTSIDE the repository if missing ($HOTM_PEERS_VENV, default
     ~/.cache/hotm-peers-venv) with scikit-fem, numpy, scipy and matplotlib from PyPI, and
     NGSolve when pip can install it (it is skipped with a note when it cannot);
  2. copies the peers' scripts ($HOTM_PEERS_DIR, default ../shared/peers/fem beside the
     repository, else /work/shared/peers/fem) to a scratch folder ($HOTM_PEERS_WORK, default
     /tmp/hotm-peers-side-by-side) and runs their driver `bench.py` on each case (process wall
     time under /usr/bin/time, median of three runs below 60 s; it records the load of other
     processes on the machine);
  3. runs `hotm study convergence recipes/verify/eagar-tsai.amr --threads 1` (4 levels: one
     finer than the recipe; 3 runs per level, median) in the same run of this script, timing the whole
     process and the machine's background load the same way;
  4. writes docs/peers.md (the combined table, with the date, the commit measured and the
     load) and docs/img/peers-error-vs-time.png (log-log, hotm and the peers on the same axes).

hotm's per-level wall time is measured inside the process (octree, shape functions, time loop
and measurement; the recipe is compiled once for all levels, a few ms); the peers' is their
process wall time (Python start-up 0.3-0.8 s, meshing and post-processing included), as in
shared/peers/README.md. Both are reported; neither is adjusted.
"""
import argparse
import csv
import datetime
import json
import os
import shutil
import statistics
import subprocess
import sys
import time

REPO = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))

# (peer script, label, h in mm, extra args): the quick list covers each peer's sweet spot and
# its neighbours; --full runs the peers' own final list (shared/peers/fem/final_runs.sh).
QUICK = [
    ("run_skfem.py", "scikit-fem Q1", h, ["--order", "1", "--dtfac", "2", "--solver", "cg"])
    for h in ["0.04", "0.02", "0.01"]
] + [
    ("run_skfem.py", "scikit-fem Q2", h, ["--order", "2", "--dtfac", "1", "--solver", "cg"])
    for h in ["0.04", "0.028"]
] + [
    ("run_ngsolve.py", "NGSolve P2", h, ["--order", "2", "--dtfac", "1", "--solver", "direct"])
    for h in ["0.04", "0.028", "0.02"]
] + [
    ("run_ngsolve.py", "NGSolve P1", h, ["--order", "1", "--dtfac", "2", "--solver", "direct"])
    for h in ["0.02", "0.01"]
]
FULL = [
    ("run_ngsolve.py", "NGSolve P1", h, ["--order", "1", "--dtfac", "2", "--solver", "direct"])
    for h in ["0.04", "0.02", "0.01", "0.007", "0.005"]
] + [
    ("run_ngsolve.py", "NGSolve P2", h, ["--order", "2", "--dtfac", "1", "--solver", "direct"])
    for h in ["0.04", "0.028", "0.02", "0.014", "0.01"]
] + [
    ("run_skfem.py", "scikit-fem Q1", h, ["--order", "1", "--dtfac", "2", "--solver", "cg"])
    for h in ["0.04", "0.02", "0.01", "0.007", "0.005"]
] + [
    ("run_skfem.py", "scikit-fem Q2", h, ["--order", "2", "--dtfac", "1", "--solver", "cg"])
    for h in ["0.04", "0.028", "0.02", "0.014"]
]


def log(msg):
    print(msg, file=sys.stderr, flush=True)


def peers_dir():
    for d in [os.environ.get("HOTM_PEERS_DIR"),
              os.path.join(REPO, "..", "shared", "peers", "fem"),
              os.path.join(REPO, "..", "..", "shared", "peers", "fem"),
              "/work/shared/peers/fem"]:
        if d and os.path.exists(os.path.join(d, "bench.py")):
            return os.path.abspath(d)
    raise SystemExit("cannot find the peers' scripts (bench.py); set HOTM_PEERS_DIR")


def ensure_venv(venv):
    py = os.path.join(venv, "bin", "python")
    if not os.path.exists(py):
        log(f"creating the venv {venv}")
        subprocess.run([sys.executable, "-m", "venv", venv], check=True)
    pip = [py, "-m", "pip", "install", "--quiet"]
    have = lambda mod: subprocess.run([py, "-c", f"import {mod}"], capture_output=True).returncode == 0
    if not all(have(m) for m in ["skfem", "numpy", "scipy", "matplotlib"]):
        log("installing scikit-fem, numpy, scipy, matplotlib")
        subprocess.run(pip + ["scikit-fem", "numpy", "scipy", "matplotlib"], check=True)
    if not have("ngsolve"):
        log("installing ngsolve (optional)")
        if subprocess.run(pip + ["ngsolve"]).returncode != 0:
            log("ngsolve cannot be installed here: its cases are skipped")
    return py, have("ngsolve")


def versions(py):
    code = ("import importlib.metadata as m\n"
            "for p in ['scikit-fem','ngsolve','numpy','scipy']:\n"
            "    try: print(p, m.version(p))\n"
            "    except Exception: pass\n")
    out = subprocess.run([py, "-c", code], capture_output=True, text=True).stdout.split("\n")
    return ", ".join(line for line in out if line)


def busy_jiffies():
    with open("/proc/stat") as f:
        v = [int(t) for t in f.readline().split()[1:]]
    return v[0] + v[1] + v[2] + v[5] + v[6] + v[7]


def run_peers(py, work, cases):
    out_csv = os.path.join(work, "side_by_side.csv")
    if os.path.exists(out_csv):
        os.remove(out_csv)
    env = dict(os.environ, PEER_PY=py)
    for script, label, h, extra in cases:
        log(f"peer {label} h = {float(h) * 1e3:.0f} um")
        cmd = [py, os.path.join(work, "bench.py"), out_csv, script, "--h", h] + extra + ["--threads", "1"]
        p = subprocess.run(cmd, cwd=work, env=env, capture_output=True, text=True)
        if p.returncode != 0:
            log(f"  failed: {p.stderr[-500:]}")
            continue
        log("  " + p.stdout.strip().splitlines()[-1])
    rows = []
    with open(out_csv) as f:
        for r in csv.DictReader(f):
            label = {("skfem", "1"): "scikit-fem Q1 hex", ("skfem", "2"): "scikit-fem Q2 hex",
                     ("ngsolve", "1"): "NGSolve P1 tet", ("ngsolve", "2"): "NGSolve P2 tet"}[
                (r["peer"], r["order"])]
            rows.append(dict(code=label, h_um=float(r["h_um"]), steps=int(r["nsteps"]),
                             size=f"{int(r['ndof'])} DOFs", wall_s=float(r["wall_s"]),
                             wall_runs=r["wall_runs"], bg=float(r["bg_load_cores"]),
                             errL=float(r["errL"]), errW=float(r["errW"]), errD=float(r["errD"])))
    return rows


def run_hotm(work, args):
    exe = os.path.join(REPO, "target", "release", "hotm")
    log("building hotm (cargo build --release)")
    subprocess.run(["cargo", "build", "--release", "--quiet"], cwd=REPO, check=True)
    out = os.path.join(work, "hotm")
    cmd = [exe, "study", "convergence", "recipes/verify/eagar-tsai.amr", "--threads", "1",
           "--json", "--out", out] + args
    log("hotm: " + " ".join(cmd[1:]))
    b0 = busy_jiffies()
    t0 = time.perf_counter()
    p = subprocess.run(["/usr/bin/time", "-v"] + cmd, cwd=REPO, capture_output=True, text=True)
    wall = time.perf_counter() - t0
    b1 = busy_jiffies()
    if p.returncode != 0:
        raise SystemExit("hotm failed:\n" + p.stderr[-3000:])
    import re
    user = float(re.search(r"User time \(seconds\): ([\d.]+)", p.stderr).group(1))
    system = float(re.search(r"System time \(seconds\): ([\d.]+)", p.stderr).group(1))
    rss = int(re.search(r"Maximum resident set size \(kbytes\): (\d+)", p.stderr).group(1)) / 1024
    bg = max(((b1 - b0) / os.sysconf("SC_CLK_TCK") - user - system) / wall, 0.0)
    doc = json.loads(p.stdout)
    rows = []
    for level in doc["levels"]:
        e = level["errors"]
        rows.append(dict(code="hotm (octree + LME)", h_um=level["spacing_m"] * 1e6,
                         steps=level["counts"]["steps"],
                         size=f"{level['counts']['nodes']} nodes",
                         wall_s=level["wall_time_s"],
                         wall_runs=";".join(f"{w:.2f}" for w in level["wall_times_s"]),
                         bg=bg, errL=100 * e["length"], errW=100 * e["width"],
                         errD=100 * e["depth"], errT=100 * e.get("peak_temperature", float("nan")),
                         travel=level["max_travel_per_step_radii"]))
    return rows, dict(wall=wall, rss=rss, bg=bg, cmd=" ".join(["hotm"] + cmd[1:]).replace(out, "OUT"))


def maxerr(r):
    return max(abs(r["errL"]), abs(r["errW"]), abs(r["errD"]))


def plot(rows, py, path):
    data = json.dumps([dict(code=r["code"], wall=r["wall_s"], err=maxerr(r), h=r["h_um"]) for r in rows])
    script = r'''
import json, sys
import matplotlib
matplotlib.use("Agg")
import matplotlib.pyplot as plt
rows = json.loads(sys.argv[1])
fig, ax = plt.subplots(figsize=(9, 6), dpi=110)
styles = {"hotm (octree + LME)": ("k", "o", 2.5)}
colours = ["tab:blue", "tab:orange", "tab:green", "tab:red"]
codes = []
for r in rows:
    if r["code"] not in codes:
        codes.append(r["code"])
for i, code in enumerate(codes):
    pts = sorted([r for r in rows if r["code"] == code], key=lambda r: r["wall"])
    c, m, w = styles.get(code, (colours[i % 4], "s", 1.5))
    ax.plot([p["wall"] for p in pts], [p["err"] for p in pts], marker=m, color=c, lw=w, label=code)
    for p in pts:
        ax.annotate(f'{p["h"]:.0f}', (p["wall"], p["err"]), textcoords="offset points",
                    xytext=(4, 4), fontsize=7, color=c)
ax.axhline(3, color="grey", ls="--", lw=1)
ax.axhline(1, color="grey", ls=":", lw=1)
ax.set_xscale("log"); ax.set_yscale("log")
ax.set_xlabel("wall time, one thread (s)")
ax.set_ylabel("largest error of melt-pool length, width, depth (%)")
ax.set_title("Eagar-Tsai verification case: error against wall time (labels: finest h in um)")
ax.grid(True, which="both", alpha=0.3)
ax.legend()
fig.tight_layout()
fig.savefig(sys.argv[2])
'''
    subprocess.run([py, "-c", script, data, path], check=True)


def fastest_within(rows, goal):
    ok = [r for r in rows if maxerr(r) <= goal]
    return min(ok, key=lambda r: r["wall_s"]) if ok else None


def write_markdown(rows, hotm_info, meta, path):
    lines = []
    w = lines.append
    w("# hotm and the FE peers, side by side (Eagar-Tsai verification case)")
    w("")
    w("Generated by `python3 benches/peers_side_by_side.py` (do not edit by hand; rerun it).")
    w(f"Measured {meta['date']} on commit `{meta['commit']}` (branch `{meta['branch']}`), on the")
    w("project's 2-core machine shared with other jobs, all in one run of this script, one thread each.")
    w(f"Peers: {meta['versions']}; their scripts from `shared/peers/fem/` run by their own")
    w("driver `bench.py` (process wall time, median of three runs).")
    w(f"hotm: `{hotm_info['cmd']}`; per-level wall time measured inside the process (median")
    w(f"of the runs listed), the whole study took {hotm_info['wall']:.1f} s of process wall time,")
    w(f"peak memory {hotm_info['rss']:.0f} MB. Background load of other processes during the hotm")
    w(f"study: {hotm_info['bg']:.2f} cores (of 2).")
    w("")
    w("Errors against the quasi-steady Eagar-Tsai solution (L 186.918, W 129.543, D 28.980 um;")
    w("`src/study/eagar_tsai.rs` and the peers' `et_ref.py` agree to 1.5 nm). \"max\" is the")
    w("largest of the three, the peers' measure.")
    w("")
    w("![error against wall time](img/peers-error-vs-time.png)")
    w("")
    w("| code | finest h (um) | steps | size | wall (s) | runs (s) | bg load | err L % | err W % | err D % | max % |")
    w("|---|---|---|---|---|---|---|---|---|---|---|")
    for r in sorted(rows, key=lambda r: (r["code"], -r["h_um"])):
        w(f"| {r['code']} | {r['h_um']:.1f} | {r['steps']} | {r['size']} | {r['wall_s']:.2f} | "
          f"{r['wall_runs']} | {r['bg']:.2f} | {r['errL']:+.2f} | {r['errW']:+.2f} | "
          f"{r['errD']:+.2f} | {maxerr(r):.2f} |")
    w("")
    w("Fastest run within each accuracy goal (this measurement):")
    w("")
    w("| goal | hotm | best peer |")
    w("|---|---|---|")
    hotm_rows = [r for r in rows if r["code"].startswith("hotm")]
    peer_rows = [r for r in rows if not r["code"].startswith("hotm")]
    for goal in [3.0, 1.0, 0.5]:
        cell = lambda r: "none" if r is None else (
            f"{r['code']} h = {r['h_um']:.0f} um: {maxerr(r):.2f} % in {r['wall_s']:.2f} s")
        w(f"| max <= {goal:g} % | {cell(fastest_within(hotm_rows, goal))} | "
          f"{cell(fastest_within(peer_rows, goal))} |")
    if any("errT" in r for r in hotm_rows):
        w("")
        w("hotm's peak temperature against the Eagar-Tsai maximum (3405.8 K), not in \"max\" "
          "(the peers do not report it): " + ", ".join(
              f"{r['h_um']:.0f} um {r['errT']:+.1f} %" for r in hotm_rows) + ".")
    w("")
    open(path, "w").write("\n".join(lines))


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--full", action="store_true", help="the peers' whole final list")
    ap.add_argument("--setup-only", action="store_true", help="make the venv, then stop")
    ap.add_argument("--hotm-args", default="--levels 4 --finer 1 --ratio 2 --repeat 3",
                    help="extra arguments of hotm study convergence")
    args = ap.parse_args()
    venv = os.path.expanduser(os.environ.get("HOTM_PEERS_VENV", "~/.cache/hotm-peers-venv"))
    work = os.environ.get("HOTM_PEERS_WORK", "/tmp/hotm-peers-side-by-side")
    os.makedirs(work, exist_ok=True)
    py, have_ngsolve = ensure_venv(venv)
    if args.setup_only:
        log(f"venv ready: {venv} ({versions(py)}; ngsolve {'yes' if have_ngsolve else 'no'})")
        return
    src = peers_dir()
    for name in os.listdir(src):
        if name.endswith(".py"):
            shutil.copy(os.path.join(src, name), work)
    cases = FULL if args.full else QUICK
    if not have_ngsolve:
        cases = [c for c in cases if c[0] != "run_ngsolve.py"]
    git = lambda *a: subprocess.run(["git"] + list(a), cwd=REPO, capture_output=True, text=True).stdout.strip()
    meta = dict(date=datetime.datetime.now(datetime.timezone.utc).strftime("%Y-%m-%d %H:%M UTC"),
                commit=git("rev-parse", "--short", "HEAD") + (" + uncommitted changes" if git("status", "--porcelain", "--untracked-files=no") else ""),
                branch=git("rev-parse", "--abbrev-ref", "HEAD"), versions=versions(py))
    hotm_rows, hotm_info = run_hotm(work, args.hotm_args.split())
    peer_rows = run_peers(py, work, cases)
    rows = hotm_rows + peer_rows
    os.makedirs(os.path.join(REPO, "docs", "img"), exist_ok=True)
    plot(rows, py, os.path.join(REPO, "docs", "img", "peers-error-vs-time.png"))
    write_markdown(rows, hotm_info, meta, os.path.join(REPO, "docs", "peers.md"))
    with open(os.path.join(work, "side_by_side.json"), "w") as f:
        json.dump(dict(meta=meta, hotm=hotm_info, rows=rows), f, indent=1)
    log("wrote docs/peers.md and docs/img/peers-error-vs-time.png")


if __name__ == "__main__":
    main()
