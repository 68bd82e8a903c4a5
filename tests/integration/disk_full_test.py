#!/usr/bin/python3
"""The data directory on a small filesystem that fills up (a tmpfs of a few MB, mounted by the test):

1. jobs run and are stored while there is room; their results and trace bytes are recorded;
   two more are running in the worker when
2. a filler file takes every free byte (those two finish while the disk is full: they stay
   unrecorded, neither succeeded without a trace nor lost); jobs are then submitted until the server refuses one: the
   refusal is a 507 storage_full problem document that names the disk (the data directory's path and "no space"),
   every job the server accepted (2xx) stays readable, nothing stored before is lost (results and
   traces byte-identical), /healthz and /readyz answer and reads go on being served;
3. the filler is removed: new submissions are accepted again and every accepted job, the two in
   flight and any submitted while the disk was full included, runs to success with its trace; the database passes
   PRAGMA integrity_check; no temporary trace file is left behind.

Needs root to mount the tmpfs; where mounting is refused the test exits 77 (CTest: skipped) and
says why."""

import hashlib
import json
import os
import shutil
import sqlite3
import subprocess
import sys
import tempfile
import time

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import harness  # noqa: E402

SKIP = 77
FS_SIZE = "6m"
MAX_SUBMITS_WHILE_FULL = 400


def skip(why):
    print("SKIP disk_full: " + why, flush=True)
    sys.exit(SKIP)


def job_doc(i):
    doc = harness.example_document("horizontal_disc")
    doc["replicates"] = 1
    doc["seed"] = 1000 + i
    doc["name"] = "disk full probe %d" % i
    return doc


def free_bytes(path):
    st = os.statvfs(path)
    return st.f_bavail * st.f_frsize


def fill(mount):
    """Writes a filler file until the filesystem has no byte left; returns its path."""
    path = os.path.join(mount, "filler")
    chunk = b"\0" * 65536
    with open(path, "wb", buffering=0) as f:
        while True:
            try:
                f.write(chunk)
            except OSError:
                break
        for size in (4096, 512, 1):
            while True:
                try:
                    f.write(b"\0" * size)
                except OSError:
                    break
    return path


def fetch(s, jid):
    """(result JSON bytes, trace sha256) of a succeeded job."""
    r = s.get("/v1/jobs/%s/result" % jid)
    assert r.status == 200, (jid, r.status, r.body[:300])
    t = s.get("/v1/jobs/%s/trace" % jid, validate=False)
    assert t.status == 200, (jid, t.status, t.body[:300])
    return r.body, hashlib.sha256(t.body).hexdigest()


def check_trace(s, jid):
    """The trace a job serves is the whole HDF5 file: its ETag is the SHA-256 recorded at upload
    and h5py opens it."""
    t = s.get("/v1/jobs/%s/trace" % jid, validate=False)
    assert t.status == 200, (jid, t.status)
    assert t.headers.get("etag", "").strip('"') == hashlib.sha256(t.body).hexdigest(), (jid, t.headers.get("etag"))
    import h5py
    import io
    with h5py.File(io.BytesIO(t.body), "r") as f:
        assert len(f.keys()) > 0, jid


def main():
    if os.geteuid() != 0:
        skip("needs root to mount a small tmpfs for the data directory")
    mount = tempfile.mkdtemp(prefix="sowsim-diskfull-")
    r = subprocess.run(["mount", "-t", "tmpfs", "-o", "size=%s,mode=0755" % FS_SIZE, "tmpfs", mount],
                       capture_output=True, text=True)
    if r.returncode != 0:
        os.rmdir(mount)
        skip("mount -t tmpfs refused: %s" % r.stderr.strip())
    data = os.path.join(mount, "data")
    os.mkdir(data)
    s = harness.Server(workers=1, lease_seconds=5, data_dir=data)
    failed = False
    filler = None
    try:
        s.start()
        # 1. room: a few jobs run and are stored.
        before = []
        for i in range(4):
            r = s.submit(job_doc(i))
            assert r.status == 201, (r.status, r.body)
            before.append(r.json()["id"])
        done = s.wait_jobs(before, timeout_s=60)
        assert all(j["state"] == "succeeded" for j in done.values()), [j["state"] for j in done.values()]
        stored = {jid: fetch(s, jid) for jid in before}
        print("stored %d jobs; %d bytes free of %s" % (len(before), free_bytes(mount), FS_SIZE), flush=True)

        # Two jobs in the worker's hands when the disk fills: they finish while it is full, so
        # their completion (trace file and result row) meets the full disk.
        in_flight = []
        for i in range(2):
            doc = job_doc(50 + i)
            doc["debug"] = {"sleep_s": 3}
            r = s.submit(doc)
            assert r.status == 201, (r.status, r.body)
            in_flight.append(r.json()["id"])
        s.wait_jobs(in_flight, timeout_s=30, states=("running",))

        # 2. full.
        filler = fill(mount)
        print("filled: %d bytes free" % free_bytes(mount), flush=True)
        accepted = []
        refusal = None
        for i in range(MAX_SUBMITS_WHILE_FULL):
            r = s.submit(job_doc(100 + i))
            if r.status == 201:
                accepted.append(r.json()["id"])
                continue
            refusal = r
            break
        assert refusal is not None, "%d submissions accepted on a full disk" % MAX_SUBMITS_WHILE_FULL
        problem = refusal.json()
        print("refused after %d accepted: HTTP %d %s" % (len(accepted), refusal.status, json.dumps(problem)), flush=True)
        # 507 Insufficient Storage with its own code: a client can tell "free space and retry"
        # from a storage fault (500).
        assert refusal.status == 507, (refusal.status, problem)
        assert problem.get("type") == "urn:sowsim:problem:storage_full", problem.get("type")
        assert problem.get("status") == 507, problem.get("status")
        detail = problem.get("detail", "")
        assert "no space" in detail.lower() and data in detail, \
            "the refusal does not name the disk (data directory %s): %r" % (data, detail)
        assert refusal.content_type == "application/problem+json", refusal.content_type

        # Reads go on: everything stored, and every accepted job, is there.
        for path in ("/healthz", "/readyz"):
            r = s.get(path, token=None)
            assert r.status == 200, (path, r.status, r.body)
        for jid, (result, trace_sha) in stored.items():
            assert fetch(s, jid) == (result, trace_sha), "job %s changed while the disk was full" % jid
        for jid in accepted:
            r = s.get("/v1/jobs/" + jid)
            assert r.status == 200, (jid, r.status)
        r = s.get("/v1/results?limit=50")
        assert r.status == 200, (r.status, r.body[:300])
        # The in-flight jobs finish their run while the disk is full. A completion is recorded
        # only whole: either it is refused (the job stays the worker's, or is leased again) or
        # the few pages it needed were free at that moment (a refused write gives its pages
        # back) and the job has its result and an intact trace.
        time.sleep(6)
        while_full = {}
        for jid in in_flight:
            j = s.get("/v1/jobs/" + jid).json()
            while_full[j["state"]] = while_full.get(j["state"], 0) + 1
            assert j["state"] in ("leased", "running", "queued", "succeeded"), (jid, j["state"], j.get("error"))
            if j["state"] == "succeeded":
                check_trace(s, jid)
        print("in flight while full: %s" % while_full, flush=True)
        assert s.proc.poll() is None, "server exited on the full disk:\n" + s.tail_log()

        # 3. space returns.
        os.unlink(filler)
        filler = None
        t_free = time.time()
        after = []
        for i in range(3):
            r = s.submit(job_doc(900 + i))
            assert r.status == 201, ("after space returned", r.status, r.body)
            after.append(r.json()["id"])
        done = s.wait_jobs(in_flight + accepted + after, timeout_s=120)
        states = {}
        for j in done.values():
            states[j["state"]] = states.get(j["state"], 0) + 1
        assert states == {"succeeded": len(in_flight) + len(accepted) + len(after)}, states
        for jid in in_flight + accepted + after:
            fetch(s, jid)
            check_trace(s, jid)
        for jid, (result, trace_sha) in stored.items():
            assert fetch(s, jid) == (result, trace_sha), "job %s changed after recovery" % jid
        attempts = {jid: done[jid]["attempts"] for jid in in_flight}
        print("recovered: %d in flight (attempts %s), %d accepted while full and %d after: all succeeded"
              " %.1f s after space returned" % (len(in_flight), sorted(attempts.values()), len(accepted),
                                                len(after), time.time() - t_free), flush=True)
        assert s.count_jobs() == len(before) + len(in_flight) + len(accepted) + len(after)
        s.stop()
        with sqlite3.connect(os.path.join(data, "sowsim.db")) as c:
            integrity = c.execute("PRAGMA integrity_check").fetchall()
        assert integrity == [("ok",)], integrity
        leftovers = os.listdir(os.path.join(data, "traces", ".tmp")) if os.path.isdir(os.path.join(data, "traces", ".tmp")) else []
        assert not leftovers, "temporary trace files left: %s" % leftovers[:5]
        print("PASS disk_full", flush=True)
    except Exception as e:  # noqa: BLE001 - print the failure in the FAIL form CTest looks for
        import traceback
        traceback.print_exc()
        print("server log tail:\n" + s.tail_log(3000))
        print("FAIL disk_full %s" % e, flush=True)
        failed = True
    finally:
        if filler and os.path.exists(filler):
            os.unlink(filler)
        s.cleanup()
        if getattr(s, "log", None):
            s.log.close()  # the harness keeps the server log (on the mount) open
        # The server's workers may still be exiting: retry, then detach the mount lazily rather
        # than leave it mounted.
        for _ in range(50):
            if subprocess.run(["umount", mount], capture_output=True).returncode == 0:
                break
            time.sleep(0.2)
        else:
            subprocess.run(["umount", "-l", mount], capture_output=True)
        os.rmdir(mount)
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main())
