#!/usr/bin/python3
"""Model only what the scene requires, measured (issue 8 item 6; spec fidelity.md).

  run_scene_extent.py [--devices D,D] [--level dem_coarse] [--spacings N] [--replicates R]
                      [--seed S] [--nice K] [--json-out FILE]

For each device the same question (its default scene at the level: spacing and fill indices) is
answered twice by the same job document, once with "dem": {"scene_extent": "minimal"} (the
parts the question needs, seeds removed past the region of interest, the release taken at the
outlet and flown to the belt in closed form) and once with "maximal" (the full box round every
part, the fall from the outlet to the belt plane in DEM). Both run one after the other in this
invocation through BUILD_DIR/tests/bench/scene_extent/sowsim_run_job_document (no server), so
their CPU seconds (user + sys of the child, os.wait4) compare on the same load, printed with it.

Per device: CPU and wall seconds of each extent and their ratio, then per index the two values
with 95 % intervals (Wilson on the pooled spacings or read-outs), the difference maximal -
minimal with its interval (the two halves combined in quadrature), and whether the difference
is inside it ("same") or not ("DIFFERS": see the figures printed under it: time step, removed
seeds, particles). Exit status 1 when a run fails (run_meter itself fails a replicate whose seeds
are not conserved). Standard library only."""

import argparse
import json
import math
import os
import subprocess
import sys
import tempfile
import time

HERE = os.path.dirname(os.path.abspath(__file__))
SOURCE_DIR = os.path.dirname(os.path.dirname(os.path.dirname(HERE)))
Z95 = 1.959963984540054

SPACING_SHARES = ["qualified_pct", "multiple_pct", "miss_pct"]
FILL_SHARES = ["single_fill_pct", "missing_fill_pct", "multiple_fill_pct"]


def wilson(p_pct, n):
    if n <= 0 or p_pct is None:
        return None
    p, z2 = p_pct / 100.0, Z95 * Z95
    denom = 1.0 + z2 / n
    centre = (p + z2 / (2 * n)) / denom
    half = Z95 / denom * math.sqrt(p * (1 - p) / n + z2 / (4 * n * n))
    return 100 * (centre - half), 100 * (centre + half)


def run_job(exe, doc, nice):
    with tempfile.NamedTemporaryFile("w", suffix=".json", delete=False) as f:
        json.dump(doc, f)
        path = f.name
    try:
        t0 = time.time()
        p = subprocess.Popen(["nice", "-n", str(nice), exe, path], stdout=subprocess.PIPE,
                             stderr=subprocess.PIPE)
        out, err = p.communicate()
        # communicate() reaps the child; its rusage comes from the children's totals.
        wall = time.time() - t0
        return p.returncode, out.decode(), err.decode(), wall
    finally:
        os.unlink(path)


def cpu_children():
    r = os.times()
    return r.children_user + r.children_system


def stat(result, name):
    s = result.get("metric_stats", {}).get(name)
    return None if not s else s.get("mean")


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--devices", default="pickup_finger,horizontal_disc,finger_spoon,cell_wheel")
    ap.add_argument("--level", default="dem_coarse")
    ap.add_argument("--spacings", type=int, default=30)
    ap.add_argument("--replicates", type=int, default=2)
    ap.add_argument("--seed", type=int, default=7)
    ap.add_argument("--nice", type=int, default=5)
    ap.add_argument("--json-out")
    args = ap.parse_args()
    build = os.environ.get("BUILD_DIR", os.path.join(SOURCE_DIR, "build"))
    exe = os.path.join(build, "tests", "bench", "scene_extent", "sowsim_run_job_document")
    if not os.access(exe, os.X_OK):
        print("missing %s: build target sowsim_run_job_document" % exe, file=sys.stderr)
        return 2
    with open("/proc/loadavg") as f:
        load0 = " ".join(f.read().split()[:3])
    print("# load at start %s, %d cores; level %s, %d replicates x %d spacings, seed %d, nice %d" % (
        load0, os.cpu_count(), args.level, args.replicates, args.spacings, args.seed, args.nice))
    failed = False
    record = {}
    for device in [d for d in args.devices.split(",") if d]:
        runs = {}
        for extent in ("minimal", "maximal"):
            doc = {"name": "scene extent %s %s" % (device, extent), "fidelity": args.level,
                   "seed": args.seed, "replicates": args.replicates,
                   "dem": {"scene_extent": extent},
                   "scene": {"device": device,
                             "sample": {"spacings_per_replicate": args.spacings}}}
            cpu0 = cpu_children()
            rc, out, err, wall = run_job(exe, doc, args.nice)
            cpu = cpu_children() - cpu0
            if rc != 0:
                print("%s %s: FAILED (%d): %s" % (device, extent, rc, err.strip()[:400]))
                failed = True
                break
            runs[extent] = {"cpu_s": cpu, "wall_s": wall, "result": json.loads(out)}
        if len(runs) < 2:
            continue
        a, b = runs["minimal"], runs["maximal"]
        ra, rb = a["result"], b["result"]
        print("\n== %s (%s): CPU s minimal %.2f, maximal %.2f (x %.2f); wall s %.2f / %.2f" % (
            device, args.level, a["cpu_s"], b["cpu_s"], b["cpu_s"] / max(a["cpu_s"], 1e-9),
            a["wall_s"], b["wall_s"]))
        la, lb = ra["level_settings"], rb["level_settings"]
        for key in ("dt_s", "max_particles", "steps", "simulated_s", "seeds_inserted",
                    "seeds_released", "seeds_removed"):
            print("   %-16s minimal %-12s maximal %s" % (key, la.get(key), lb.get(key)))
        n_sp_a = ra["sample"]["spacings_total"]
        n_sp_b = rb["sample"]["spacings_total"]
        print("   %-18s %-26s %-26s %-26s %s" % ("index", "minimal [95 %]", "maximal [95 %]",
                                                  "max - min [95 %]", "verdict"))
        rows = []
        for name in SPACING_SHARES + FILL_SHARES:
            if name in SPACING_SHARES:
                na, nb = n_sp_a, n_sp_b
            else:
                na = (stat(ra, "fill_cells_counted") or 0) * ra["replicates"]
                nb = (stat(rb, "fill_cells_counted") or 0) * rb["replicates"]
            ma, mb = stat(ra, name), stat(rb, name)
            ia, ib = wilson(ma, na), wilson(mb, nb)
            if ma is None or mb is None or not ia or not ib:
                print("   %-18s %s / %s: no interval" % (name, ma, mb))
                continue
            d = mb - ma
            ha = max(ma - ia[0], ia[1] - ma)
            hb = max(mb - ib[0], ib[1] - mb)
            h = math.hypot(ha, hb)
            same = abs(d) <= h
            rows.append({"index": name, "minimal": ma, "minimal_ci95": ia, "maximal": mb,
                         "maximal_ci95": ib, "difference": d, "difference_half_width": h,
                         "inside": same})
            print("   %-18s %-26s %-26s %-26s %s" % (
                name, "%.1f [%.1f, %.1f]" % (ma, ia[0], ia[1]),
                "%.1f [%.1f, %.1f]" % (mb, ib[0], ib[1]),
                "%+.1f [%+.1f, %+.1f]" % (d, d - h, d + h), "same" if same else "DIFFERS"))
        cv_a, cv_b = stat(ra, "cv_qualified_pct"), stat(rb, "cv_qualified_pct")
        print("   %-18s %s / %s (no interval: a CV of the qualified spacings)" % (
            "cv_qualified_pct", cv_a, cv_b))
        print("   maximal fall stage: %s" % (lb.get("fall_stage") or "-"))
        record[device] = {"minimal": {"cpu_s": a["cpu_s"], "wall_s": a["wall_s"]},
                          "maximal": {"cpu_s": b["cpu_s"], "wall_s": b["wall_s"]},
                          "indices": rows}
    with open("/proc/loadavg") as f:
        print("\n# load at end %s" % " ".join(f.read().split()[:3]))
    if args.json_out:
        with open(args.json_out, "w") as f:
            json.dump(record, f, indent=1)
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main())
