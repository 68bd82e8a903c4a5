#!/usr/bin/env python3
"""Calibrates the ginseng seed's friction against its published angle of repose (30.05 deg,
devices.md sec. 1) with the lifted-cylinder scene (sowsim_repose_probe), and prints the tables.

1. Static friction: seed-seed mu_s x seed-wall mu_s over a 3 x 3 grid at the published rolling
   friction (one heap each): how strong a lever each is.
2. Rolling friction: both rolling coefficients scaled by k from the published pair
   (seed-seed 0.087, seed-wall 0.075), REPLICATES heaps (random seeds) per k.
3. The k giving the target from a least-squares line through the individual heaps around the
   bracketing pair of k values, and REPLICATES fresh heaps there (new random seeds) to show it
   lands within the run-to-run spread.
4. The angle against the heap size at that k, the tube scaled to keep the column's aspect (REPLICATES
   heaps each).

Environment: BUILD_DIR (default <repo>/build), SEEDS (heap size, default 1000), SPHERES (per
seed, default 1 = the dem_coarse sphere), REPLICATES (default 3), JOBS (parallel runs, default 2),
KS (rolling factors, default "1 1.5 2 2.5"), STAGES (default "1 2 3 4"), SIZES (stage 4's heap
sizes, default "1000 2000 4000"), EXTRA (more key=value
arguments for every run, e.g. "g_scale=0.2 dt_frac=0.2"), TARGET (default 30.05).
Runs are niced (10): the machine is shared.
"""
import concurrent.futures
import os
import statistics
import subprocess
import sys
import time

ROOT = os.path.abspath(os.path.join(os.path.dirname(__file__), "..", "..", ".."))
BUILD = os.environ.get("BUILD_DIR", os.path.join(ROOT, "build"))
PROBE = os.path.join(BUILD, "tests", "bench", "repose", "sowsim_repose_probe")
SEEDS = int(os.environ.get("SEEDS", "1000"))
SPHERES = int(os.environ.get("SPHERES", "1"))
REPLICATES = int(os.environ.get("REPLICATES", "3"))
JOBS = int(os.environ.get("JOBS", "2"))
KS = [float(k) for k in os.environ.get("KS", "1 1.5 2 2.5").split()]
STAGES = os.environ.get("STAGES", "1 2 3 4").split()
EXTRA = os.environ.get("EXTRA", "").split()
TARGET = float(os.environ.get("TARGET", "30.05"))
MU_SS, MU_SW, MU_RSS, MU_RSW = 0.613, 0.414, 0.087, 0.075  # ginseng Table 1


def run(args):
    cmd = ["nice", "-n", "10", PROBE, "threads=1"] + EXTRA + [f"{k}={v}" for k, v in args.items()]
    p = subprocess.run(cmd, capture_output=True, text=True)
    if p.returncode != 0:
        return {"error": (p.stderr or p.stdout).strip(), **{k: str(v) for k, v in args.items()}}
    line = next(l for l in p.stdout.splitlines() if l.startswith("repose "))
    out = dict(kv.split("=", 1) for kv in line.split()[1:])
    out["angle"] = None if out["angle_deg"] == "none" else float(out["angle_deg"])
    return out


def run_all(arg_list):
    with concurrent.futures.ThreadPoolExecutor(max_workers=JOBS) as pool:
        return list(pool.map(run, arg_list))


def row(r, extra=""):
    if "error" in r:
        return f"| failed: {r['error']} |"
    a = "none" if r["angle"] is None else f"{r['angle']:.2f}"
    return (f"| {float(r['mu_ss']):.3f} | {float(r['mu_sw']):.3f} | {float(r['mu_rss']):.4f} | "
            f"{float(r['mu_rsw']):.4f} | {r['seeds']} | {r['seed']} | {a} | {float(r['sd_deg']):.2f} | "
            f"{r['sectors']} | {float(r['height_angle_deg']):.2f} | {r['at_rest']} | "
            f"{float(r['cpu_s']):.1f} |{extra}")


HEADER = ("| mu_s ss | mu_s sw | mu_r ss | mu_r sw | seeds | rng | angle deg | sector sd | sectors "
          "| height angle | at rest | cpu s |\n|---|---|---|---|---|---|---|---|---|---|---|---|")


def mean_sd(rs):
    a = [r["angle"] for r in rs if "error" not in r and r["angle"] is not None]
    if not a:
        return None, None
    return statistics.mean(a), (statistics.stdev(a) if len(a) > 1 else 0.0)


def main():
    if not os.access(PROBE, os.X_OK):
        sys.exit(f"missing {PROBE}: build target sowsim_repose_probe")
    t0 = time.time()
    git = subprocess.run(["git", "-C", ROOT, "rev-parse", "--short", "HEAD"], capture_output=True,
                         text=True).stdout.strip()
    print(f"# angle-of-repose sweep, commit {git}, {SEEDS} seeds, {SPHERES} sphere(s) per seed, "
          f"extra {' '.join(EXTRA) or '-'}, load {open('/proc/loadavg').read().split()[0]}")
    base = {"seeds": SEEDS, "spheres": SPHERES}
    if "1" in STAGES:
        print("\n## 1. static friction (published rolling friction, one heap each)\n" + HEADER)
        grid = [dict(base, mu_ss=a, mu_sw=b, seed=1) for a in (0.4, MU_SS, 0.9)
                for b in (0.3, MU_SW, 0.6)]
        for r in run_all(grid):
            print(row(r))
    by_k = {}
    if "2" in STAGES or "3" in STAGES:
        print(f"\n## 2. rolling friction scaled by k ({REPLICATES} heaps each)\n" + HEADER)
        args = [dict(base, mu_rss=MU_RSS * k, mu_rsw=MU_RSW * k, seed=s + 1)
                for k in KS for s in range(REPLICATES)]
        res = run_all(args)
        for i, k in enumerate(KS):
            rs = res[i * REPLICATES:(i + 1) * REPLICATES]
            for r in rs:
                print(row(r))
            by_k[k] = mean_sd(rs)
        print("\n| k | mu_r ss | mu_r sw | mean angle deg | sd over heaps |\n|---|---|---|---|---|")
        for k, (m, s) in by_k.items():
            print(f"| {k:g} | {MU_RSS * k:.4f} | {MU_RSW * k:.4f} | "
                  f"{'none' if m is None else f'{m:.2f}'} | {'-' if s is None else f'{s:.2f}'} |")
    k_star = None
    if "3" in STAGES:
        # One heap scatters by ~1.5-2.5 deg, so two bracketing means can put k* off by a tenth:
        # k* comes from a least-squares line through every heap of the bracketing pair of k
        # values and of one more k on each side.
        ks = sorted(k for k, (m, _) in by_k.items() if m is not None)
        for i in range(len(ks) - 1):
            m0, m1 = by_k[ks[i]][0], by_k[ks[i + 1]][0]
            if (m0 - TARGET) * (m1 - TARGET) > 0:
                continue
            sel = ks[max(0, i - 1):i + 3]
            pts = [(k, r["angle"]) for j, k in enumerate(KS) if k in sel
                   for r in res[j * REPLICATES:(j + 1) * REPLICATES]
                   if "error" not in r and r["angle"] is not None]
            n = len(pts)
            mk = sum(p[0] for p in pts) / n
            ma = sum(p[1] for p in pts) / n
            sxx = sum((p[0] - mk) ** 2 for p in pts)
            slope = sum((p[0] - mk) * (p[1] - ma) for p in pts) / sxx
            if slope > 0:
                k_star = mk + (TARGET - ma) / slope
                resid = (sum((p[1] - ma - slope * (p[0] - mk)) ** 2 for p in pts) / max(1, n - 2)) ** 0.5
                print(f"\nline through {n} heaps at k = {', '.join(f'{k:g}' for k in sel)}: "
                      f"{slope:.2f} deg per unit k, heap scatter {resid:.2f} deg, k* = {k_star:.4f} "
                      f"+- {resid / (slope * sxx ** 0.5):.4f}")
            break
        if k_star is None:
            print(f"\nno pair of k values brackets {TARGET} deg: widen KS")
        else:
            print(f"\n## 3. k* = {k_star:.4f} (mu_r ss {MU_RSS * k_star:.4f}, sw "
                  f"{MU_RSW * k_star:.4f}): {REPLICATES} fresh heaps\n" + HEADER)
            rs = run_all([dict(base, mu_rss=MU_RSS * k_star, mu_rsw=MU_RSW * k_star,
                               seed=101 + s) for s in range(REPLICATES)])
            for r in rs:
                print(row(r))
            m, s = mean_sd(rs)
            if m is not None:
                verdict = "within" if abs(m - TARGET) <= max(s, 1.5) else "outside"
                print(f"\nverification: {m:.2f} +- {s:.2f} deg (sd over heaps) against {TARGET}: "
                      f"{verdict} the run-to-run spread (or the spec's 1.5 deg)")
    if "4" in STAGES:
        k = k_star if k_star is not None else float(os.environ.get("K4", "1"))
        # The tube grows with the cube root of the count, so every heap starts as the same column
        # (the calibration's 1000 seeds in 40 mm); REPLICATES heaps per size.
        print(f"\n## 4. heap size at k = {k:.4f}, tube 40 mm x (seeds / 1000)^(1/3)\n" + HEADER)
        sizes = [int(n) for n in os.environ.get("SIZES", "1000 2000 4000").split()]
        for r in run_all([dict(base, seeds=n, tube_mm=round(40.0 * (n / 1000.0) ** (1 / 3), 2),
                               mu_rss=MU_RSS * k, mu_rsw=MU_RSW * k, seed=s)
                          for n in sizes for s in range(1, REPLICATES + 1)]):
            print(row(r))
    print(f"\n# wall {time.time() - t0:.0f} s")


if __name__ == "__main__":
    main()
