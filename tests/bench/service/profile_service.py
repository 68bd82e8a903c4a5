#!/usr/bin/python3
"""Where the service's CPU goes, per process: runs service_bench.py (a burst of --jobs analytic jobs)
under `perf record -g` (cpu-clock, DWARF unwinding, so it works in VMs without a PMU and on
binaries without frame pointers) and prints, for the server and for the workers, the share of
their samples in each cost (the first rule that matches a sample's call stack names it; samples
whose stack was cut short are named by their innermost function).

  BUILD_DIR=build tests/bench/service/profile_service.py [--jobs 3000] [--freq 250] [--keep DIR]

Needs perf (kernel.perf_event_paranoid <= 2 for one's own processes). The figures are shares of
each process's own CPU samples, so they hold on a loaded machine; CPU ms per job come from the
bench's own line printed first."""

import argparse
import collections
import os
import re
import subprocess
import sys
import tempfile

HERE = os.path.dirname(os.path.abspath(__file__))

SERVER_RULES = [
    ("completion: result parse + schema check (read_result)", r"read_result"),
    ("completion: store transaction (complete_jobs)", r"Store::complete_job"),
    ("completion: trace staging (temp file, SHA-256, publish)", r"\bstage\b|publish|[Ss]ha256"),
    ("completion: other of complete/complete-batch", r"complete_batch|api::.*complete\b"),
    ("submit: job document parse + schema check", r"parse_job_document|validate_job"),
    ("submit: store write (insert_job, commit)", r"submit_write|Store::submit_job"),
    ("submit: other of POST /v1/jobs", r"submit_job"),
    ("lease / heartbeat", r"lease|heartbeat"),
    ("sqlite other (commit, checkpoint)", r"sqlite3"),
    ("http: read and parse request", r"read_content|parse_request|read_line|read_headers"),
    ("http: write answer", r"write_response|write_data"),
    ("http: other", r"httplib|HttpServer"),
]

WORKER_RULES = [
    ("schema compile at start (once per process)", r"Validator::compile|embedded_validator"),
    ("job document parse + schema check (parse_job_document)", r"parse_job_document"),
    ("result JSON (runner::result_json)", r"result_json"),
    ("trace file (trace::write_trace)", r"write_trace"),
    ("analytic simulation (run_job)", r"runner::run_job|run_analytic|analytic::"),
    ("lease: request + parse answer", r"Loop::lease"),
    ("complete upload (form, HTTP)", r"flush_completions|post_form"),
    ("heartbeat", r"heartbeat"),
]


def stacks(script_text, comm):
    """Yields each sample's stack (innermost first) of processes named comm."""
    cur, stack = None, []
    for line in script_text.splitlines():
        if not line.strip():
            if cur == comm:
                yield stack
            cur, stack = None, []
        elif not line[0].isspace():
            cur, stack = line.split()[0], []
        else:
            parts = line.split(None, 1)
            if len(parts) == 2:
                stack.append(parts[1].strip())
    if cur == comm:
        yield stack


def table(script_text, comm, rules, top):
    counts = collections.Counter()
    for stack in stacks(script_text, comm):
        joined = " ".join(stack)
        for name, pattern in rules:
            if re.search(pattern, joined):
                counts[name] += 1
                break
        else:
            inner = re.sub(r"<.*", "<>", stack[0])[:70] if stack else "?"
            counts["(stack cut) " + inner] += 1
    total = sum(counts.values())
    print("%s: %d samples" % (comm, total))
    for name, n in counts.most_common(top):
        print("  %5.1f %%  %s" % (100.0 * n / max(total, 1), name))


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawTextHelpFormatter)
    ap.add_argument("--jobs", type=int, default=3000)
    ap.add_argument("--freq", type=int, default=250)
    ap.add_argument("--top", type=int, default=18)
    ap.add_argument("--stack", type=int, default=16384,
                    help="bytes of stack copied per sample (deeper stacks are cut)")
    ap.add_argument("--keep", default="", help="keep perf.data and the bench output here")
    args = ap.parse_args()
    work = args.keep or tempfile.mkdtemp(prefix="sowsim-profile-")
    os.makedirs(work, exist_ok=True)
    data = os.path.join(work, "perf.data")
    bench = [os.path.join(HERE, "run_service_bench.sh"), "--jobs", str(args.jobs)]
    perf = ["perf", "record", "-q", "-e", "cpu-clock", "-F", str(args.freq),
            "--call-graph", "dwarf,%d" % args.stack, "-o", data, "--"]
    run = subprocess.run(perf + bench, stdout=subprocess.PIPE, text=True)
    print(run.stdout, end="")
    if run.returncode != 0:
        return run.returncode
    script = subprocess.run(["perf", "script", "-i", data, "-F", "comm,ip,sym"],
                            stdout=subprocess.PIPE, stderr=subprocess.DEVNULL, text=True).stdout
    table(script, "sowsim-server", SERVER_RULES, args.top)
    table(script, "sowsim-worker", WORKER_RULES, args.top)
    if not args.keep:
        os.unlink(data)
    return 0


if __name__ == "__main__":
    sys.exit(main())
