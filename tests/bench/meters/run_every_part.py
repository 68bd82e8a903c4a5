#!/usr/bin/python3
"""Minimal against maximal scene per device (issue 8 item 6): what building every part costs and
whether it moves the answer.

  run_every_part.py [--devices D,D] [--level dem_coarse] [--spacings N] [--replicates R]
                    [--seed S] [--nice K] [--json-out FILE] [--baseline-build DIR]

Each device's default scene at the level is run twice by the same job document, with
"dem": {"scene_extent": "minimal"} and with "maximal" (GeometryOptions::every_part: also the
parts no seed reaches, the full box round every part, the fall from the outlet to the belt in
DEM), one after the other in this invocation through
BUILD_DIR/tests/bench/scene_extent/sowsim_run_job_document, so their CPU seconds (user + sys of
the child) compare on the same load; the load is printed at the start and the end.

Per device: the parts the maximal scene adds (name, role, triangles), CPU s of each extent and
their ratio, the run figures that explain a difference (time step, steps, seeds inserted /
released / removed), then per index the two values with 95 % Wilson intervals on the pooled
spacings or read-outs, the difference maximal - minimal with its interval (the halves in
quadrature) and "same" when zero is inside it, else "DIFFERS". With --baseline-build (a build
of a commit whose builders lack these parts, e.g. fef64bd) the maximal scene is also run by that
build's program, which separates what the added parts do from what the full box and the DEM fall
do: identical counts there mean the parts cost time and changed no seed's path.
Exit status 1 when a run fails. Standard library only."""

import argparse
import json
import math
import os
import re
import sys

HERE = os.path.dirname(os.path.abspath(__file__))
SOURCE_DIR = os.path.dirname(os.path.dirname(os.path.dirname(HERE)))
sys.path.insert(0, os.path.join(SOURCE_DIR, "tests", "bench", "scene_extent"))

import run_scene_extent as rse  # noqa: E402  (wilson, run_job, cpu_children, stat)

INDICES = rse.SPACING_SHARES + rse.FILL_SHARES


def parts_of(result):
    """{name: (role, triangles)} from level_settings.parts_modelled."""
    text = result.get("level_settings", {}).get("parts_modelled", "")
    out = {}
    # Materials hold commas and brackets ("steel (carbon, Q235/45#/65Mn)"): the lazy match runs
    # to the first triangle count.
    for m in re.finditer(r"([a-z0-9_]+) \((rotor|stationary|driven|sprung), .*?, (\d+) triangles\)",
                         text):
        out[m.group(1)] = (m.group(2), int(m.group(3)))
    return out


def compare(device, runs, args):
    a, b = runs["minimal"], runs["maximal"]
    ra, rb = a["result"], b["result"]
    pa, pb = parts_of(ra), parts_of(rb)
    added = {n: v for n, v in pb.items() if n not in pa}
    tri_a = sum(t for _, t in pa.values())
    tri_b = sum(t for _, t in pb.values())
    print("\n== %s (%s): CPU s minimal %.2f, maximal %.2f (x %.2f); wall s %.1f / %.1f" % (
        device, args.level, a["cpu_s"], b["cpu_s"], b["cpu_s"] / max(a["cpu_s"], 1e-9),
        a["wall_s"], b["wall_s"]))
    print("   parts: minimal %d (%d triangles), maximal %d (%d triangles); added: %s" % (
        len(pa), tri_a, len(pb), tri_b,
        ", ".join("%s (%s, %d)" % (n, r, t) for n, (r, t) in sorted(added.items())) or "none"))
    la, lb = ra["level_settings"], rb["level_settings"]
    for key in ("dt_s", "steps", "simulated_s", "seeds_inserted", "seeds_released",
                "seeds_removed", "max_particles"):
        print("   %-16s minimal %-14s maximal %s" % (key, la.get(key), lb.get(key)))
    print("   %-18s %-24s %-24s %-26s %s" % ("index", "minimal [95 %]", "maximal [95 %]",
                                              "max - min [95 %]", "verdict"))
    rows = []
    for name in INDICES:
        if name in rse.SPACING_SHARES:
            na, nb = ra["sample"]["spacings_total"], rb["sample"]["spacings_total"]
        else:
            na = (rse.stat(ra, "fill_cells_counted") or 0) * ra["replicates"]
            nb = (rse.stat(rb, "fill_cells_counted") or 0) * rb["replicates"]
        ma, mb = rse.stat(ra, name), rse.stat(rb, name)
        ia, ib = rse.wilson(ma, na), rse.wilson(mb, nb)
        if ma is None or mb is None or not ia or not ib:
            print("   %-18s %s / %s: no interval (n %s / %s)" % (name, ma, mb, na, nb))
            continue
        d = mb - ma
        h = math.hypot(max(ma - ia[0], ia[1] - ma), max(mb - ib[0], ib[1] - mb))
        same = abs(d) <= h
        rows.append({"index": name, "minimal": ma, "minimal_ci95": ia, "n_minimal": na,
                     "maximal": mb, "maximal_ci95": ib, "n_maximal": nb, "difference": d,
                     "difference_half_width": h, "inside": same})
        print("   %-18s %-24s %-24s %-26s %s" % (
            name, "%.1f [%.1f, %.1f] n=%d" % (ma, ia[0], ia[1], na),
            "%.1f [%.1f, %.1f] n=%d" % (mb, ib[0], ib[1], nb),
            "%+.1f [%+.1f, %+.1f]" % (d, d - h, d + h), "same" if same else "DIFFERS"))
    return {"minimal": {"cpu_s": a["cpu_s"], "wall_s": a["wall_s"], "parts": len(pa),
                        "triangles": tri_a},
            "maximal": {"cpu_s": b["cpu_s"], "wall_s": b["wall_s"], "parts": len(pb),
                        "triangles": tri_b, "added": sorted(added)},
            "indices": rows}


def baseline_lines(runs):
    """The maximal scene without the every_part parts (baseline build) against with them."""
    a, b = runs["baseline"], runs["maximal"]
    la, lb = a["result"]["level_settings"], b["result"]["level_settings"]
    keys = ("dt_s", "steps", "seeds_inserted", "seeds_released", "seeds_removed")
    same = all(la.get(k) == lb.get(k) for k in keys) and all(
        rse.stat(a["result"], n) == rse.stat(b["result"], n) for n in INDICES)
    print("   maximal without the added parts (baseline build): CPU s %.2f against %.2f (x %.2f); "
          "%s" % (a["cpu_s"], b["cpu_s"], b["cpu_s"] / max(a["cpu_s"], 1e-9),
                  "same steps, seeds and indices" if same else "DIFFERENT run:"))
    if not same:
        for k in keys:
            print("     %-16s baseline %-14s with parts %s" % (k, la.get(k), lb.get(k)))
        for n in INDICES:
            print("     %-16s baseline %-14s with parts %s" % (n, rse.stat(a["result"], n),
                                                              rse.stat(b["result"], n)))
    return {"cpu_s": a["cpu_s"], "same_run": same}


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--devices", default="pickup_finger,horizontal_disc,finger_spoon,cell_wheel")
    ap.add_argument("--level", default="dem_coarse")
    ap.add_argument("--spacings", type=int, default=30)
    ap.add_argument("--replicates", type=int, default=2)
    ap.add_argument("--seed", type=int, default=7)
    ap.add_argument("--nice", type=int, default=10)
    ap.add_argument("--json-out")
    ap.add_argument("--baseline-build")
    args = ap.parse_args()
    build = os.environ.get("BUILD_DIR", os.path.join(SOURCE_DIR, "build"))
    exe = os.path.join(build, "tests", "bench", "scene_extent", "sowsim_run_job_document")
    if not os.access(exe, os.X_OK):
        print("missing %s: build target sowsim_run_job_document" % exe, file=sys.stderr)
        return 2
    with open("/proc/loadavg") as f:
        print("# load at start %s, %d cores; level %s, %d replicates x %d spacings, seed %d, "
              "nice %d" % (" ".join(f.read().split()[:3]), os.cpu_count(), args.level,
                           args.replicates, args.spacings, args.seed, args.nice), flush=True)
    failed = False
    record = {}
    for device in [d for d in args.devices.split(",") if d]:
        runs = {}
        plan = [("minimal", exe), ("maximal", exe)]
        if args.baseline_build:
            plan.append(("maximal", os.path.join(args.baseline_build, "tests", "bench",
                                                  "scene_extent", "sowsim_run_job_document")))
        for k, (extent, program) in enumerate(plan):
            doc = {"name": "every part %s %s" % (device, extent), "fidelity": args.level,
                   "seed": args.seed, "replicates": args.replicates,
                   "dem": {"scene_extent": extent},
                   "scene": {"device": device,
                             "sample": {"spacings_per_replicate": args.spacings}}}
            cpu0 = rse.cpu_children()
            rc, out, err, wall = rse.run_job(program, doc, args.nice)
            cpu = rse.cpu_children() - cpu0
            key = "baseline" if k == 2 else extent
            if rc != 0:
                print("%s %s: FAILED (%d): %s" % (device, key, rc, err.strip()[:400]))
                failed = True
                break
            runs[key] = {"cpu_s": cpu, "wall_s": wall, "result": json.loads(out)}
        if "minimal" in runs and "maximal" in runs:
            record[device] = compare(device, runs, args)
        if "baseline" in runs and "maximal" in runs:
            record[device]["baseline_maximal"] = baseline_lines(runs)
        sys.stdout.flush()
    with open("/proc/loadavg") as f:
        print("\n# load at end %s" % " ".join(f.read().split()[:3]))
    if args.json_out:
        with open(args.json_out, "w") as f:
            json.dump(record, f, indent=1)
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main())
