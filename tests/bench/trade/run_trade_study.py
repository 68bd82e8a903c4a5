#!/usr/bin/python3
"""Submits a trade study and prints its trade table when the last rung is done.

  run_trade_study.py [STUDY.json] [--server URL --token-file F] [--workers N]
                     [--worker-max-jobs K] [--timeout S] [--spacings N] [--replicates R]

STUDY.json defaults to schemas/examples/trade_studies/horizontal_disc_levels_dt_g.json (the disc
at analytic, dem_coarse and dem_fine, three time-step fractions and three shear-modulus scales at
dem_coarse). Without --server it starts its own sowsim-server from BUILD_DIR (default build/) with
N local workers (default 2), each leasing K jobs at a time (default 1), and a temporary data
directory. Prints per rung the level or setting, status, CPU and wall seconds, particle-steps/s,
each index with its 95 % interval and its error against the reference with its interval; then
the Pareto front per index, each ladder's verdict, and the study's own wall time. With
SOWSIM_KEEP_DATA=1 the own server's data directory is kept (its path is printed): a server
started on it later serves the study's page, #/trade-studies/<id>. Standard library only."""

import argparse
import json
import os
import sys
import time
import urllib.request

HERE = os.path.dirname(os.path.abspath(__file__))
SOURCE_DIR = os.path.dirname(os.path.dirname(os.path.dirname(HERE)))
sys.path.insert(0, os.path.join(SOURCE_DIR, "tests", "integration"))


def label(spec):
    if spec["kind"] == "level":
        return spec["level"]
    return "%s %s=%g" % (spec["level"], spec["setting"], spec["value"])


def fmt(v, digits=2):
    return "-" if v is None else ("%.*f" % (digits, v))


def interval(o):
    if not o:
        return "-"
    mean = o.get("mean", o.get("value"))
    if o.get("ci95_low") is None:
        return "%s" % fmt(mean)
    return "%s [%s, %s]" % (fmt(mean), fmt(o["ci95_low"]), fmt(o["ci95_high"]))


def print_table(study, indices_shown):
    a = study["analysis"]
    ref = a["reference"]
    print("trade study %s (%s): %d rungs, reference rung %s (%s)%s" % (
        study["id"], study.get("name") or "", study["n_rungs"], ref["rung"], ref["level"],
        " -- " + ref["note"] if ref.get("note") else ""))
    head = "%-4s %-36s %-9s %9s %9s %10s" % ("rung", "level / setting", "status", "cpu_s", "wall_s", "PTPS")
    for n in indices_shown:
        head += " | %-24s %-24s" % (n, "error vs ref")
    print(head)
    for r in a["rungs"]:
        c = r["cost"]
        line = "%-4d %-36s %-9s %9s %9s %10s" % (
            r["rung"], label(r["spec"]) + (" *" if r["is_reference"] else ""), r["status"],
            fmt(c["cpu_s"], 3), fmt(c["wall_s"], 3),
            "-" if c["particle_steps_per_s"] is None else "%.3g" % c["particle_steps_per_s"])
        for n in indices_shown:
            line += " | %-24s %-24s" % (interval(r["indices"].get(n)), interval(r["error"].get(n)))
        print(line)
        if r["status"] != "ok" and r.get("problem"):
            print("       %s: %s" % (r["problem"].get("code"), (r["problem"].get("message") or "")[:160]))
    cpu = [r["cost"]["cpu_s"] for r in a["rungs"] if r["cost"].get("cpu_s") is not None]
    wall = [r["cost"]["wall_s"] for r in a["rungs"] if r["cost"].get("wall_s") is not None]
    print("rungs' CPU s summed: %.1f (%.1f min); rungs' wall s summed: %.1f" % (
        sum(cpu), sum(cpu) / 60, sum(wall)))
    print("Pareto fronts (rungs by rising cost, each closer to the reference than every cheaper one):")
    for n, front in a["pareto"].items():
        print("  %-20s %s" % (n, " -> ".join(label(a["rungs"][i]["spec"]) for i in front)))
    conv = a.get("convergence") or {}
    print("ladders (convergence margin +-%s, %s):" % (conv.get("margin"), conv.get("margin_source")))
    for l in a["ladders"]:
        print("  %s at %s: %s%s%s%s" % (
            l["setting"], l["level"], l["verdict"],
            "; still moving: " + ", ".join(l["not_converged"]) if l["not_converged"] else "",
            "; inconclusive: " + ", ".join(l["inconclusive"]) if l.get("inconclusive") else "",
            "; undetermined: " + ", ".join(l["undetermined"]) if l["undetermined"] else ""))
        if l.get("note"):
            print("    note: %s" % l["note"])
        for n, p in l["per_index"].items():
            if p["verdict"] == "converged":
                print("    %-20s converged from %s" % (n, p["converged_from"]))


def run_study(body, url, token, timeout):
    """Submits one study, polls it to its end and returns (study, wall s); (None, wall) when it
    timed out (it is cancelled then)."""

    def call(method, path, payload=None):
        req = urllib.request.Request(url + path, method=method,
                                     data=None if payload is None else json.dumps(payload).encode())
        req.add_header("Accept", "application/json")
        # Reads need a token too unless the server runs with --public-read.
        req.add_header("Authorization", "Bearer " + token)
        if payload is not None:
            req.add_header("Content-Type", "application/json")
        with urllib.request.urlopen(req, timeout=60) as r:
            return json.loads(r.read())

    t0 = time.time()
    study = call("POST", "/v1/trade-studies", body)
    sid = study["id"]
    print("submitted %s: %d rungs" % (sid, study["n_rungs"]), flush=True)
    last = None
    reported = set()
    while True:
        study = call("GET", "/v1/trade-studies/" + sid)
        p = study["progress"]
        if p["terminal"] != last:
            print("  %6.0f s: %d/%d rungs terminal %s" % (time.time() - t0, p["terminal"], p["total"],
                                                         json.dumps(p["by_state"])), flush=True)
            last = p["terminal"]
            # Each rung's cost as it ends, so a study stopped early still says what it spent.
            for r in study.get("rungs") or []:
                if r["rung"] in reported or r.get("state") not in ("succeeded", "failed", "cancelled"):
                    continue
                reported.add(r["rung"])
                cpu = "-"
                if r["state"] == "succeeded":
                    try:
                        ls = call("GET", "/v1/jobs/%s/result" % r["job_id"]).get("level_settings", {})
                        cpu = "%.1f" % ls["cpu_s"] if isinstance(ls.get("cpu_s"), (int, float)) else "-"
                    except Exception as e:  # noqa: BLE001  a progress line must not end the run
                        cpu = "? (%s)" % e
                print("          rung %d %s: %s, CPU s %s" % (r["rung"], label(r["spec"]), r["state"], cpu),
                      flush=True)
        if study["state"] != "running":
            return study, time.time() - t0
        if time.time() - t0 > timeout:
            print("timed out after %.0f s; cancelling" % (time.time() - t0))
            call("POST", "/v1/trade-studies/%s/cancel" % sid, {})
            return None, time.time() - t0
        time.sleep(2)


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("study", nargs="?", default=os.path.join(
        SOURCE_DIR, "schemas", "examples", "trade_studies", "horizontal_disc_levels_dt_g.json"))
    ap.add_argument("--server")
    ap.add_argument("--token-file")
    ap.add_argument("--workers", type=int, default=2)
    # A worker leases a batch before it knows its jobs are long: with the default batch (4) the
    # first lease put the disc study's dt 0.18 rung behind dem_fine on one worker while the other
    # went idle, so the study's wall time was dem_fine's plus the rung queued behind it. DEM rungs
    # run for minutes, so one job per lease costs nothing here.
    ap.add_argument("--worker-max-jobs", type=int, default=1)
    ap.add_argument("--timeout", type=float, default=3600)
    ap.add_argument("--indices", default="qualified_pct,multiple_pct,miss_pct")
    ap.add_argument("--json-out", help="also write the finished study document here")
    # The study's size is its cost: dem_fine's rung is ~10 CPU s per released seed on the disc,
    # so these two set the wall time; the intervals (and so the verdicts) follow from them.
    ap.add_argument("--spacings", type=int, help="replace the base's spacings_per_replicate")
    ap.add_argument("--replicates", type=int, help="replace the base's replicates")
    args = ap.parse_args()
    with open(args.study) as f:
        body = json.load(f)
    if args.spacings:
        body["base"]["scene"].setdefault("sample", {})["spacings_per_replicate"] = args.spacings
    if args.replicates:
        body["base"]["replicates"] = args.replicates
    print("study %s: replicates %s, spacings_per_replicate %s" % (
        os.path.relpath(args.study, SOURCE_DIR), body["base"].get("replicates"),
        body["base"]["scene"].get("sample", {}).get("spacings_per_replicate")), flush=True)

    own = None
    if args.server:
        url = args.server.rstrip("/")
        token = ""
        with open(args.token_file) as f:
            for line in f:
                if line.startswith("client="):
                    token = line.strip()[len("client="):]
    else:
        import harness  # the integration harness starts and stops the server
        own = harness.Server(workers=args.workers, lease_seconds=30,
                             extra_args=("--worker-max-jobs", str(args.worker_max_jobs))).start()
        url, token = own.url, own.client_token
        if os.environ.get("SOWSIM_KEEP_DATA"):
            print("data directory (kept): %s" % own.data_dir, flush=True)

    try:
        study, wall = run_study(body, url, token, args.timeout)
        if study is None:
            return 1
        if args.json_out:
            with open(args.json_out, "w") as f:
                json.dump(study, f, indent=1)
        if not study.get("analysis"):
            print("study %s ended %s without an analysis: %s" % (study["id"], study["state"],
                                                                study.get("analysis_error")))
            return 1
        print_table(study, [n for n in args.indices.split(",") if n])
        print("study wall time: %.1f s (%.1f min)" % (wall, wall / 60))
        return 0
    finally:
        if own:
            own.cleanup()


if __name__ == "__main__":
    sys.exit(main())
