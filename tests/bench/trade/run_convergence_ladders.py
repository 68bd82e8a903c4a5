#!/usr/bin/python3
"""Per-device convergence ladders (issue 8 items 1 and 5): each device's trade study over the
time-step fraction, the seed shear-modulus scale and the spheres per seed at dem_coarse
(schemas/examples/trade_studies/<device>_convergence.json), run one after the other on one
server, each printed as run_trade_study.py prints it (rungs with indices, intervals, errors
against the reference, cost) followed by one verdict line per ladder.

  run_convergence_ladders.py [--devices D,D] [--spacings N] [--replicates R] [--workers W]
                             [--level L] [--timeout S] [--json-dir DIR]

--spacings / --replicates replace the example's sample size (the bounded form: a few spacings
per rung; the verdicts then rest on wide intervals, which the analysis reports as
'undetermined' where an index cannot be told apart). Without --server the integration harness
starts sowsim-server from BUILD_DIR (default build/) with W local workers. --level runs every
ladder at that level instead of the example's (dem_fine: the same ladders on clump seeds).
Exit status 1 when a study does not finish with an analysis, when a rung does not succeed, or
when a ladder has no verdict. Standard library only."""

import argparse
import json
import os
import sys

HERE = os.path.dirname(os.path.abspath(__file__))
SOURCE_DIR = os.path.dirname(os.path.dirname(os.path.dirname(HERE)))
sys.path.insert(0, HERE)
sys.path.insert(0, os.path.join(SOURCE_DIR, "tests", "integration"))

import run_trade_study  # noqa: E402  (print_table, run_study)


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--devices", default="pickup_finger,horizontal_disc,finger_spoon,cell_wheel")
    ap.add_argument("--spacings", type=int)
    ap.add_argument("--replicates", type=int)
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--timeout", type=float, default=3600)
    ap.add_argument("--indices", default="qualified_pct,multiple_pct,single_fill_pct")
    ap.add_argument("--json-dir")
    ap.add_argument("--level", choices=["dem_coarse", "dem_fine"])
    args = ap.parse_args()

    import harness  # the integration harness starts and stops the server
    # One job per lease: see run_trade_study.py --worker-max-jobs.
    own = harness.Server(workers=args.workers, lease_seconds=30,
                         extra_args=("--worker-max-jobs", "1")).start()
    ok = True
    verdicts = []
    try:
        for device in [d for d in args.devices.split(",") if d]:
            path = os.path.join(SOURCE_DIR, "schemas", "examples", "trade_studies",
                                "%s_convergence.json" % device)
            with open(path) as f:
                body = json.load(f)
            if args.spacings:
                body["base"]["scene"].setdefault("sample", {})["spacings_per_replicate"] = args.spacings
            if args.replicates:
                body["base"]["replicates"] = args.replicates
            if args.level:
                body["levels"] = [args.level]
                for ladder in body["ladders"]:
                    ladder["level"] = args.level
            print("\n### %s (%s)" % (device, os.path.relpath(path, SOURCE_DIR)), flush=True)
            study, wall = run_trade_study.run_study(body, own.url, own.client_token, args.timeout)
            if study is None or not study.get("analysis"):
                print("%s: no analysis (%s)" % (device, None if study is None else
                                                 study.get("analysis_error")))
                ok = False
                continue
            if args.json_dir:
                with open(os.path.join(args.json_dir, "%s_convergence.json" % device), "w") as f:
                    json.dump(study, f, indent=1)
            run_trade_study.print_table(study, [n for n in args.indices.split(",") if n])
            print("study wall time: %.1f s" % wall)
            # A ladder whose rung failed still gets an analysis (the rung is reported with its
            # problem), so the bounded test would pass on a broken device without this.
            # (A level that refuses the scene is reported "unsupported" with its reason: an answer.)
            bad = [r for r in study["analysis"]["rungs"] if r["status"] not in ("ok", "unsupported")]
            for r in bad:
                print("%s: rung %d %s is %s: %s" % (device, r["rung"], run_trade_study.label(r["spec"]),
                                                   r["status"], (r.get("problem") or {}).get("message")))
            if bad or any(not l.get("verdict") for l in study["analysis"]["ladders"]):
                ok = False
            for l in study["analysis"]["ladders"]:
                verdicts.append("%-16s %-20s at %s: %s%s%s" % (
                    device, l["setting"], l["level"], l["verdict"],
                    "; still moving: " + ", ".join(l["not_converged"]) if l["not_converged"] else "",
                    "; undetermined: " + ", ".join(l["undetermined"]) if l["undetermined"] else ""))
                if l.get("note"):  # why a ladder shows nothing (not_refined: the limit that bound)
                    verdicts.append("%-16s   %s" % ("", l["note"]))
    finally:
        own.cleanup()
    print("\n### ladder verdicts")
    for v in verdicts:
        print(v)
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main())
