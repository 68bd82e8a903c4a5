#!/usr/bin/python3
"""What `--durability full` costs against `normal` on this machine's disk: a server with no
workers per setting, its data directory under DATA_PARENT (default: a temporary directory on the
disk that holds /var/tmp), N jobs submitted one after another (each a write transaction), then
one worker (one thread, one job per lease) runs them all: lease, heartbeat, complete with the
trace (transactions plus a trace file each). Prints, per setting, the submission latency (median,
p90, rate) and the jobs per second of the drain.

    BUILD_DIR=build python3 deploy/measure_durability.py [N]   (default N = 200)

The figures for deploy/README.md came from this script; numbers from a loaded machine are
upper bounds."""

import os
import shutil
import statistics
import subprocess
import sys
import tempfile
import time

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
sys.path.insert(0, os.path.join(ROOT, "tests", "integration"))
import harness  # noqa: E402


def percentile(values, q):
    s = sorted(values)
    return s[min(len(s) - 1, int(q * len(s)))]


def run(setting, n, parent):
    data = tempfile.mkdtemp(prefix="sowsim-durability-%s-" % setting, dir=parent)
    s = harness.Server(workers=0, lease_seconds=60, data_dir=data,
                       extra_args=["--durability", setting, "--quiet"])
    try:
        s.start()
        doc = harness.example_document("horizontal_disc")
        doc["replicates"] = 1
        submit = []
        ids = []
        for i in range(n):
            doc["seed"] = i + 1
            t = time.perf_counter()
            r = s.submit(doc)
            submit.append(time.perf_counter() - t)
            assert r.status == 201, (r.status, r.body)
            ids.append(r.json()["id"])
        # One worker drains the queue: lease, run (analytic: about a millisecond), complete
        # with its trace; --exit-after ends it at the last job.
        t = time.perf_counter()
        w = subprocess.run([os.path.join(harness.BIN_DIR, "sowsim-worker"), "--server", s.url,
                            "--token-file", s.token_file, "--threads", "1", "--max-jobs", "1",
                            "--exit-after", str(n)], capture_output=True, text=True, timeout=600)
        drain = time.perf_counter() - t
        assert w.returncode == 0, w.stderr[-2000:]
        done = s.wait_jobs(ids, timeout_s=60)
        assert all(j["state"] == "succeeded" for j in done.values())
        return submit, drain
    finally:
        s.cleanup()
        shutil.rmtree(data, ignore_errors=True)


def main():
    n = int(sys.argv[1]) if len(sys.argv) > 1 else 200
    parent = os.environ.get("DATA_PARENT", "/var/tmp")
    print("data under %s (%s)" % (parent, os.popen("df -h --output=source,fstype %s | tail -1" % parent).read().strip()))
    print("%-8s %-9s %10s %10s %10s" % ("setting", "what", "median ms", "p90 ms", "per s"))
    for setting in ("normal", "full"):
        submit, drain = run(setting, n, parent)
        print("%-8s %-9s %10.2f %10.2f %10.1f" % (setting, "submit", 1e3 * statistics.median(submit),
                                                1e3 * percentile(submit, 0.9), len(submit) / sum(submit)))
        print("%-8s %-9s %10s %10s %10.1f" % (setting, "job run", "", "", n / drain))


if __name__ == "__main__":
    main()
