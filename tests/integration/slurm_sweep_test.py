#!/usr/bin/python3
"""The worker array of deploy/slurm/ under a real Slurm: deploy/slurm/local_slurm.sh starts munged,
slurmctld and slurmd on this machine (Debian slurm-wlm, no systemd, root), a real sowsim-server
with no local workers takes a small designed sweep, `sbatch --array` starts
deploy/slurm/sowsim-workers.sbatch, and the sweep must complete with every run done by a worker of
that array. Then scancel ends the array: the workers get SIGTERM and exit, and nothing is left
leased. Prints the time from sbatch to the sweep's analysis, the jobs and the array tasks.

Needs root (munged, slurmd): without it, or without slurm-wlm and a way to install it, the test
exits 77 (CTest: skipped) and says why."""

import json
import os
import shutil
import socket
import subprocess
import sys
import tempfile
import time

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import harness  # noqa: E402

SKIP = 77
LOCAL_SLURM = os.path.join(harness.SOURCE_DIR, "deploy", "slurm", "local_slurm.sh")
SBATCH_SCRIPT = os.path.join(harness.SOURCE_DIR, "deploy", "slurm", "sowsim-workers.sbatch")
ARRAY_TASKS = 2
SWEEP_TIMEOUT_S = 180


def skip(why):
    print("SKIP slurm_sweep: " + why, flush=True)
    sys.exit(SKIP)


def free_port_pair():
    """A port p with p and p + 1 free (slurmctld and slurmd), so a Slurm already on this host
    on the default 6817/6818 is not disturbed."""
    for _ in range(50):
        with socket.socket() as a:
            a.bind(("127.0.0.1", 0))
            p = a.getsockname()[1]
            if p > 65000:
                continue
            with socket.socket() as b:
                try:
                    b.bind(("127.0.0.1", p + 1))
                except OSError:
                    continue
            return p
    raise RuntimeError("no free pair of ports")


def sweep_body():
    with open(os.path.join(harness.SOURCE_DIR, "schemas", "examples", "cell_wheel_ginseng.json")) as f:
        base = json.load(f)
    base.pop("debug", None)
    base["replicates"] = 1
    factors = [
        {"name": "meter_speed_rpm", "pointer": "/scene/operating/meter_speed_rpm", "low": 20, "high": 40},
        {"name": "hull_height_ratio", "pointer": "/scene/geometry/hull_height_ratio", "low": 0.30, "high": 0.46},
    ]
    # 2-factor rotatable CCD with 3 centre points: 11 analytic runs.
    return {"name": "slurm array sweep", "base": base, "factors": factors,
            "design": {"type": "ccd", "variant": "rotatable", "center_points": 3, "limits": "axial"},
            "responses": ["qualified_pct"], "model": "quadratic"}


def main():
    if os.geteuid() != 0:
        skip("needs root to run munged and slurmd (run as root, as CI does)")
    have = all(shutil.which(b) for b in ("slurmctld", "slurmd", "sbatch", "munged"))
    if not have and not shutil.which("apt-get"):
        skip("slurm-wlm/munge are not installed and there is no apt-get to install them")

    slurm_dir = tempfile.mkdtemp(prefix="sowsim-slurm-", dir="/run" if os.access("/run", os.W_OK) else None)
    env = dict(os.environ, SOWSIM_SLURM_DIR=slurm_dir, SOWSIM_SLURM_PORT=str(free_port_pair()),
               SLURM_CONF=os.path.join(slurm_dir, "slurm.conf"))
    out_dir = tempfile.mkdtemp(prefix="sowsim-slurm-out-")
    server = harness.Server(workers=0, lease_seconds=10)
    failed = False
    try:
        t0 = time.time()
        r = subprocess.run(["bash", LOCAL_SLURM, "start"], env=env, capture_output=True, text=True, timeout=300)
        if r.returncode != 0:
            raise AssertionError("local_slurm.sh start failed (%d):\n%s" % (r.returncode, r.stderr[-3000:]))
        print("slurm up in %.1f s:\n%s" % (time.time() - t0, r.stderr.strip()), flush=True)

        server.start()
        r = server.post("/v1/sweeps", sweep_body())
        assert r.status == 201, (r.status, r.body)
        sweep_id = r.json()["id"]
        jobs = server.get("/v1/jobs?limit=500&sweep_id=" + sweep_id).json()["items"]
        assert len(jobs) == 11, len(jobs)
        assert all(j["state"] == "queued" for j in jobs), [j["state"] for j in jobs]

        worker_env = dict(env, SOWSIM_WORKER_BIN=os.path.abspath(os.path.join(harness.BIN_DIR, "sowsim-worker")),
                          SOWSIM_TOKEN_FILE=server.token_file)
        t_submit = time.time()
        r = subprocess.run(["sbatch", "--parsable", "--array=1-%d" % ARRAY_TASKS, "--cpus-per-task=1",
                            "--time=00:10:00", "-o", os.path.join(out_dir, "worker-%A_%a.out"),
                            SBATCH_SCRIPT, server.url],
                           env=worker_env, cwd=out_dir, capture_output=True, text=True, timeout=60)
        assert r.returncode == 0, "sbatch failed: %s" % r.stderr
        array_id = r.stdout.strip().split(";")[0]
        assert array_id.isdigit(), r.stdout

        # The sweep is done when its analysis is stored (every run terminal).
        deadline = t_submit + SWEEP_TIMEOUT_S
        sweep = None
        seen_running = set()
        while time.time() < deadline:
            # Not `squeue -j`: it fails once a finished array is purged (MinJobAge).
            q = subprocess.run(["squeue", "-h", "-o", "%i %T"], env=env,
                               capture_output=True, text=True, timeout=30)
            listed = 0
            for line in q.stdout.split("\n"):
                parts = line.split()
                if len(parts) != 2 or not parts[0].startswith(array_id + "_"):
                    continue
                listed += 1
                if parts[1] == "RUNNING":
                    seen_running.add(parts[0])
            sweep = server.get("/v1/sweeps/" + sweep_id).json()
            if sweep["state"] != "running":
                break
            # Tasks run until cancelled: an array gone from the queue while the sweep runs failed.
            if q.returncode == 0 and listed == 0 and time.time() > t_submit + 5:
                raise AssertionError("every array task ended before the sweep completed; worker logs:\n"
                                     + worker_logs(out_dir))
            time.sleep(0.2)
        t_done = time.time()
        assert sweep and sweep["state"] == "completed", "sweep not completed in %d s: %s; worker logs:\n%s" % (
            SWEEP_TIMEOUT_S, sweep and sweep.get("progress"), worker_logs(out_dir))
        assert sweep["analysis"] and "qualified_pct" in sweep["analysis"]["responses"], sweep["analysis"]

        jobs = server.get("/v1/jobs?limit=500&sweep_id=" + sweep_id).json()["items"]
        states = sorted({j["state"] for j in jobs})
        assert states == ["succeeded"], states
        prefix = "slurm-%s-" % array_id
        by_worker = {}
        for j in jobs:
            assert (j["worker_id"] or "").startswith(prefix), (j["id"], j["worker_id"])
            by_worker[j["worker_id"]] = by_worker.get(j["worker_id"], 0) + 1
        tasks = {w[len(prefix):] for w in by_worker}
        assert tasks <= {str(i) for i in range(1, ARRAY_TASKS + 1)}, tasks
        first = min(j["started_at"] or "" for j in jobs)
        print("slurm: sweep of %d jobs done %.2f s after sbatch (array %s, %d tasks; tasks seen running: %d;"
              " jobs per worker %s; first job started %s)"
              % (len(jobs), t_done - t_submit, array_id, ARRAY_TASKS, len(seen_running),
                 json.dumps(by_worker, sort_keys=True), first), flush=True)

        # scancel ends the tasks with SIGTERM: the workers stop and Slurm records the tasks ended.
        t_cancel = time.time()
        subprocess.run(["scancel", array_id], env=env, check=True, timeout=30)
        while time.time() < t_cancel + 60:
            q = subprocess.run(["squeue", "-h", "-o", "%i"], env=env,
                               capture_output=True, text=True, timeout=30)
            if q.returncode == 0 and not any(l.startswith(array_id + "_") or l == array_id
                                             for l in q.stdout.split()):
                break
            time.sleep(0.2)
        else:
            raise AssertionError("array %s still listed 60 s after scancel" % array_id)
        print("slurm: array gone %.2f s after scancel" % (time.time() - t_cancel), flush=True)
        with open(os.path.join(slurm_dir, "jobcomp.log")) as f:
            ended = [line for line in f if "JobId=" in line and "Name=sowsim-worker" in line]
        assert len(ended) == ARRAY_TASKS, "jobcomp lists %d worker tasks, not %d:\n%s" % (
            len(ended), ARRAY_TASKS, "".join(ended))
        leased = [j for j in server.get("/v1/jobs?limit=500").json()["items"] if j["state"] in ("leased", "running")]
        assert not leased, leased
        print("PASS slurm_sweep %.1fs" % (time.time() - t0), flush=True)
    except Exception as e:  # noqa: BLE001 - print the failure in the FAIL form CTest looks for
        import traceback
        traceback.print_exc()
        print("FAIL slurm_sweep %s" % e, flush=True)
        failed = True
    finally:
        server.cleanup()
        r = subprocess.run(["bash", LOCAL_SLURM, "stop"], env=env, capture_output=True, text=True, timeout=120)
        if r.returncode != 0:
            print("FAIL slurm_sweep: local_slurm.sh stop failed: %s" % r.stderr, flush=True)
            failed = True
        shutil.rmtree(slurm_dir, ignore_errors=True)
        shutil.rmtree(out_dir, ignore_errors=True)
    return 1 if failed else 0


def worker_logs(out_dir):
    text = []
    for name in sorted(os.listdir(out_dir)):
        with open(os.path.join(out_dir, name), errors="replace") as f:
            text.append("== %s\n%s" % (name, f.read()[-2000:]))
    return "\n".join(text)


if __name__ == "__main__":
    sys.exit(main())
