#!/usr/bin/python3
"""Service throughput benchmark: sowsim-server + 2 workers on 127.0.0.1 with a temporary data dir.

Burst: submits N analytic jobs (the cell_wheel example document, traces included) from a few
threads, each on its own keep-alive connection, waits until all are done and prints jobs/s
sustained (first created_at to last finished_at, from the job timestamps), p50/p99
submit-to-done latency, the peak RSS and CPU per job of the server, the workers and this client,
and the target line `service_throughput jobs_per_s=<x> target=1000`.

Steady (--steady-rate R): submits at a fixed R jobs/s for --steady-seconds (open loop: each
submit is due at t0 + i/R whether or not the service kept up) and prints
`service_steady rate=R p99_ms=... target_p99_ms=100`; latency runs from the moment a submit was
due to its finished_at, so a client held up by a slow server counts against the service.

Side by side (--baseline-build DIR, a build of the old binaries): each measurement runs for the
baseline and this build alternately (--rounds times), so both see the same machine load; the
ratio lines compare the medians.

--durability normal|full is passed to the server and named in every figure line."""

import argparse
import datetime
import http.client
import json
import os
import statistics
import sys
import threading
import time

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, os.path.join(HERE, "..", "..", "integration"))
import harness  # noqa: E402

TARGET_JOBS_PER_S = 1000
TARGET_P99_MS = 100


def parse_time(text):
    return datetime.datetime.fromisoformat(text.replace("Z", "+00:00")).timestamp()


def vm_hwm_kib(pid):
    try:
        with open("/proc/%d/status" % pid) as f:
            for line in f:
                if line.startswith("VmHWM:"):
                    return int(line.split()[1])
    except OSError:
        pass
    return 0


def cpu_s(pid):
    """User + system CPU seconds of a process so far (/proc/PID/stat fields 14 and 15)."""
    try:
        with open("/proc/%d/stat" % pid) as f:
            fields = f.read().rsplit(")", 1)[1].split()
        return (int(fields[11]) + int(fields[12])) / os.sysconf("SC_CLK_TCK")
    except (OSError, IndexError, ValueError):
        return 0.0


def percentile(sorted_values, p):
    if not sorted_values:
        return float("nan")
    k = min(len(sorted_values) - 1, max(0, int(round(p / 100.0 * (len(sorted_values) - 1)))))
    return sorted_values[k]


def submitter(server, docs, ids, errors, due=None):
    """Posts docs in order; with due (epoch seconds per doc) waits for each one's time first.
    ids gets (job id, due or send time) pairs."""
    conn = http.client.HTTPConnection("127.0.0.1", server.port, timeout=30)
    headers = {"Authorization": "Bearer " + server.client_token, "Content-Type": "application/json"}
    for k, body in enumerate(docs):
        if due is not None:
            wait = due[k] - time.time()
            if wait > 0:
                time.sleep(wait)
        sent = due[k] if due is not None else time.time()
        try:
            conn.request("POST", "/v1/jobs", body=body, headers=headers)
            r = conn.getresponse()
            data = r.read()
        except (OSError, http.client.HTTPException) as e:
            errors.append(str(e))
            conn.close()
            conn = http.client.HTTPConnection("127.0.0.1", server.port, timeout=30)
            continue
        if r.status != 201:
            errors.append("%d %s" % (r.status, data[:200]))
        else:
            ids.append((json.loads(data)["id"], sent))
    conn.close()


def count_done(server):
    text = server.get("/metrics", validate=False).body.decode()
    done = 0
    for state in ("succeeded", "failed", "cancelled"):
        key = 'sowsim_jobs{state="%s"} ' % state
        for line in text.splitlines():
            if line.startswith(key):
                done += int(float(line.split()[-1]))
    return done


def all_jobs(server):
    out = []
    cursor = None
    while True:
        q = "/v1/jobs?limit=500" + ("&cursor=" + cursor if cursor else "")
        page = server.get(q, validate=False).json()
        out += page["items"]
        cursor = page.get("next_cursor")
        if not cursor:
            return out


def make_docs(n, first_seed):
    base = harness.example_document("cell_wheel")
    return [json.dumps(dict(base, seed=first_seed + i, tags=["bench"])) for i in range(n)]


def run_once(build_dir, args, docs, rate=None):
    """One server + workers from build_dir; rate None: burst, else paced at rate jobs/s."""
    harness.BIN_DIR = os.path.join(build_dir, "bin")
    extra = args.server_args.split() + ["--durability", args.durability]
    server = harness.Server(workers=args.workers, lease_seconds=30, extra_args=extra).start()
    try:
        ids, errors = [], []
        threads_n = args.submit_threads
        t0 = time.time()
        due = None
        if rate:
            start = t0 + 0.2  # every thread is running before the first submit is due
            due = [start + i / rate for i in range(len(docs))]
        threads = []
        for k in range(threads_n):
            chunk = docs[k::threads_n]
            chunk_due = due[k::threads_n] if due else None
            threads.append(threading.Thread(target=submitter,
                                            args=(server, chunk, ids, errors, chunk_due)))
        for t in threads:
            t.start()
        for t in threads:
            t.join()
        t_submitted = time.time()
        deadline = t0 + args.timeout_s
        # The figures come from the jobs' own timestamps, so this poll only decides when to
        # stop; every 0.25 s keeps its /metrics renders out of the server's CPU per job.
        while time.time() < deadline:
            if count_done(server) >= len(ids):
                break
            time.sleep(0.25)
        t_done = time.time()
        out = {
            "server_hwm": vm_hwm_kib(server.proc.pid),
            "server_cpu": cpu_s(server.proc.pid),
            "workers_cpu": sum(cpu_s(p) for p in server.worker_pids()),
            "worker_hwm": max([vm_hwm_kib(p) for p in server.worker_pids()] or [0]),
            "submit_s": t_submitted - t0,
            "wall_s": t_done - t0,
            "errors": errors,
            "submitted": len(ids),
            "load": os.getloadavg()[0],
        }
        sent_at = dict(ids)
        jobs = [j for j in all_jobs(server) if j["id"] in sent_at]
        states = {}
        for j in jobs:
            states[j["state"]] = states.get(j["state"], 0) + 1
        finished = [j for j in jobs if j["state"] == "succeeded" and j.get("finished_at")]
        out["states"] = states
        out["finished"] = len(finished)
        # Burst: from the server's own created_at. Steady: from when the submit was due.
        if rate:
            lat = [parse_time(j["finished_at"]) - sent_at[j["id"]] for j in finished]
        else:
            lat = [parse_time(j["finished_at"]) - parse_time(j["created_at"]) for j in finished]
        out["latencies"] = sorted(lat)
        if finished:
            first = min(parse_time(j["created_at"]) for j in jobs)
            last = max(parse_time(j["finished_at"]) for j in finished)
            out["rate"] = len(finished) / max(last - first, 1e-9)
        else:
            out["rate"] = 0.0
        return out
    finally:
        server.cleanup()


def report_burst(label, r, args, self_cpu):
    lat = r["latencies"]
    n_done = max(r["finished"], 1)
    print("service_bench build=%s durability=%s jobs=%d submitted=%d submit_errors=%d states=%s" %
          (label, args.durability, args.jobs, r["submitted"], len(r["errors"]),
           json.dumps(r["states"], sort_keys=True)))
    if r["errors"]:
        print("  first submit error: %s" % r["errors"][0])
    print("  submit phase %.2fs (%.0f submits/s), all done after %.2fs wall" %
          (r["submit_s"], r["submitted"] / max(r["submit_s"], 1e-9), r["wall_s"]))
    print("  latency submit->done p50 %.3fs p99 %.3fs max %.3fs" %
          (percentile(lat, 50), percentile(lat, 99), lat[-1] if lat else float("nan")))
    print("  peak RSS (VmHWM): server %.1f MiB, largest worker %.1f MiB" %
          (r["server_hwm"] / 1024.0, r["worker_hwm"] / 1024.0))
    print("  CPU per job: server %.2f ms, workers %.2f ms, this client %.2f ms (load avg %.1f)" %
          (1e3 * r["server_cpu"] / n_done, 1e3 * r["workers_cpu"] / n_done,
           1e3 * self_cpu / n_done, r["load"]))
    print("service_throughput build=%s durability=%s jobs_per_s=%.1f target=%d" %
          (label, args.durability, r["rate"], TARGET_JOBS_PER_S))


def report_steady(label, r, args, rate):
    lat = r["latencies"]
    print("service_steady build=%s durability=%s rate=%g seconds=%g jobs=%d done=%d "
          "p50_ms=%.1f p99_ms=%.1f max_ms=%.1f target_p99_ms=%d (load avg %.1f)" %
          (label, args.durability, rate, args.steady_seconds, r["submitted"], r["finished"],
           1e3 * percentile(lat, 50), 1e3 * percentile(lat, 99),
           1e3 * (lat[-1] if lat else float("nan")), TARGET_P99_MS, r["load"]))


def ok(r, expected):
    return not r["errors"] and r["states"].get("succeeded", 0) == expected


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawTextHelpFormatter)
    ap.add_argument("--jobs", type=int, default=5000)
    ap.add_argument("--submit-threads", type=int, default=4)
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--timeout-s", type=float, default=600)
    ap.add_argument("--min-rate", type=float, default=0.0,
                    help="fail (exit 1) below this many jobs/s (the CTest form uses a floor)")
    ap.add_argument("--server-args", default="", help="extra sowsim-server arguments")
    ap.add_argument("--durability", choices=("normal", "full"), default="normal")
    ap.add_argument("--steady-rate", type=float, default=0.0,
                    help="also run at this steady submit rate (jobs/s) and report its p99")
    ap.add_argument("--steady-seconds", type=float, default=10.0)
    ap.add_argument("--no-burst", action="store_true", help="only the steady run")
    ap.add_argument("--baseline-build", default=os.environ.get("BASELINE_BUILD_DIR", ""),
                    help="a build of the old binaries to measure alternately with this one")
    ap.add_argument("--rounds", type=int, default=1,
                    help="measurements per build (alternating when --baseline-build is set)")
    args = ap.parse_args()

    builds = [("head", os.environ["BUILD_DIR"])]
    if args.baseline_build:
        builds = [("base", args.baseline_build)] + builds
    status = 0
    rates = {label: [] for label, _ in builds}
    p99s = {label: [] for label, _ in builds}
    for rnd in range(args.rounds):
        for label, build_dir in builds:
            if not args.no_burst:
                docs = make_docs(args.jobs, 100000)
                c0 = sum(os.times()[:2])
                r = run_once(build_dir, args, docs)
                report_burst(label, r, args, sum(os.times()[:2]) - c0)
                rates[label].append(r["rate"])
                if not ok(r, args.jobs) or r["rate"] < args.min_rate:
                    status = 1
            if args.steady_rate > 0:
                n = int(round(args.steady_rate * args.steady_seconds))
                r = run_once(build_dir, args, make_docs(n, 500000), rate=args.steady_rate)
                report_steady(label, r, args, args.steady_rate)
                p99s[label].append(percentile(r["latencies"], 99))
                if not ok(r, n):
                    status = 1
    if args.baseline_build:
        if not args.no_burst:
            b, h = statistics.median(rates["base"]), statistics.median(rates["head"])
            print("service_ratio durability=%s jobs_per_s head/base=%.2f (medians %.1f / %.1f "
                  "over %d rounds)" % (args.durability, h / max(b, 1e-9), h, b, args.rounds))
        if args.steady_rate > 0:
            b, h = statistics.median(p99s["base"]), statistics.median(p99s["head"])
            print("service_ratio durability=%s steady_p99 base/head=%.2f (medians %.1f / %.1f ms)"
                  % (args.durability, b / max(h, 1e-9), 1e3 * b, 1e3 * h))
    return status


if __name__ == "__main__":
    sys.exit(main())
