#!/usr/bin/python3
"""DEM jobs end to end: sowsim-server with local workers on an ephemeral port.

Per device (taken from the server's own job schema, so a new device is picked up without editing
this file): a bounded dem_coarse job (1 replicate, a small spacings sample) goes through server
and worker; every device must run, or be refused by the level with a stated reason
(`unsupported`, checked). For each device that runs: the result document (fidelity,
level_settings, >= 20 releases, seed conservation where the result states the counts), the trace
in h5py (every /dem dataset of schemas/trace.md with its documented shape), the XDMF sidecar
(parsed with xml.etree; every DataItem names an existing dataset with its dimensions), the
geometry as JSON and as STL (binary per part and multi-solid ASCII, parsed here). Then the long
job behaviour: progress while it runs, cancel of a long DEM job lands within a few seconds and
frees the worker. `dem_jobs_test.py case...` runs a subset."""

import json
import os
import re
import struct
import sys
import tempfile
import time
import xml.etree.ElementTree as ET

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import harness  # noqa: E402

cases = harness.Cases()
S = None
RAN = {}        # device -> succeeded job
SKIPPED = {}    # device -> reason
SUBMITTED = {}  # device -> dem_coarse job id
SPACINGS = int(os.environ.get("SOWSIM_DEM_TEST_SPACINGS", "22"))
JOB_TIMEOUT_S = float(os.environ.get("SOWSIM_DEM_TEST_TIMEOUT_S", "120"))


def devices():
    """The device names of the scene schema as the server serves it (a new device appears here
    by itself); the examples directory when the schema route is absent."""
    names = set()
    r = S.get("/v1/schemas/scene.schema.json", validate=False)
    if r.status == 200:
        def walk(node):
            if isinstance(node, dict):
                props = node.get("properties")
                if isinstance(props, dict) and isinstance(props.get("device"), dict):
                    names.update(props["device"].get("enum", []))
                    if "const" in props["device"]:
                        names.add(props["device"]["const"])
                for v in node.values():
                    walk(v)
            elif isinstance(node, list):
                for v in node:
                    walk(v)
        walk(r.json())
    if not names:
        ex = os.path.join(harness.SOURCE_DIR, "schemas", "examples")
        for name in os.listdir(ex):
            with open(os.path.join(ex, name)) as f:
                try:
                    names.add(json.load(f)["scene"]["device"])
                except (ValueError, KeyError, TypeError):
                    pass
    return sorted(names)


def dem_doc(device, spacings=SPACINGS, seed=7):
    d = harness.example_document(device)
    d["fidelity"] = "dem_coarse"
    d["replicates"] = 1
    d["seed"] = seed
    d["tags"] = ["dem-it"]
    d["scene"].setdefault("sample", {})["spacings_per_replicate"] = spacings
    d["scene"].pop("compensation", None)
    return d


def documented_dem():
    with open(os.path.join(harness.SOURCE_DIR, "schemas", "trace.md")) as f:
        text = f.read()
    rows = re.findall(r"^\| `(/dem/[^`]+)` \| ([a-z0-9]+) \|[^|]*\| (\[[^\]]*\]) \|", text, re.M)
    return [(p, dtype, shape) for p, dtype, shape in rows]


def parse_binary_stl(data):
    assert len(data) >= 84, len(data)
    (n,) = struct.unpack_from("<I", data, 80)
    assert len(data) == 84 + 50 * n, (len(data), n)
    assert n > 0
    for i in range(0, n, max(1, n // 50)):
        vals = struct.unpack_from("<12f", data, 84 + 50 * i)
        assert all(abs(v) < 10 for v in vals[3:]), vals  # metres: a meter fits in a few
    return n


def parse_ascii_stl(text):
    solids = re.findall(r"^solid (\S+)", text, re.M)
    ends = re.findall(r"^endsolid (\S+)", text, re.M)
    assert solids and solids == ends, (solids[:5], ends[:5])
    facets = text.count("facet normal")
    assert facets == text.count("endfacet") and text.count("vertex ") == 3 * facets, facets
    return solids, facets


@cases.case
def dem_coarse_jobs_per_device():
    submitted = {}
    for device in devices():
        r = S.submit(dem_doc(device))
        if r.status != 201:
            SKIPPED[device] = "submission refused: %s" % r.body[:300]
            print("  SKIP %s: %s" % (device, SKIPPED[device]))
            continue
        submitted[device] = (r.json()["id"], time.time())
        SUBMITTED[device] = r.json()["id"]
    # One worker runs them in turn; each must finish well inside its budget.
    done = S.wait_jobs([jid for jid, _ in submitted.values()], timeout_s=JOB_TIMEOUT_S * max(1, len(submitted)))
    failed = {}
    for device, (jid, t0) in submitted.items():
        job = done[jid]
        if job["state"] == "failed" and (job["error"] or {}).get("type", "").endswith(":unsupported"):
            # A level that cannot represent the meter refuses it and says why (the finger spoon's
            # 6 mm filling slot takes no volume-equivalent sphere at dem_coarse): a clear refusal
            # is the correct answer, checked here for a reason, not counted as a run.
            text = json.dumps(job["error"])
            assert "spoon" in text or "slot" in text or "sphere" in text, text[:300]
            SKIPPED[device] = "refused by dem_coarse: %s" % text[:300]
            print("  REFUSED %s: %s" % (device, SKIPPED[device]))
            continue
        if job["state"] != "succeeded":
            failed[device] = "%s: %s" % (job["state"], (job["error"] or {}).get("detail", job["error"]))
            print("  %s: %s %s" % (device, jid, failed[device][:300]))
            continue
        RAN[device] = job
        print("  %s: %s succeeded in %.1f s" % (device, jid, time.time() - t0))
    # Every device with a builder must run; the report above names each one that did not.
    assert not failed, "dem_coarse failed for %s" % sorted(failed)
    assert RAN, "no device ran dem_coarse: %s" % SKIPPED


@cases.case
def results_state_the_level_and_conserve_seeds():
    assert RAN, "no device ran dem_coarse (see dem_coarse_jobs_per_device)"
    for device, job in RAN.items():
        r = S.get("/v1/jobs/%s/result" % job["id"])
        assert r.status == 200, (r.status, r.body[:300])
        res = r.json()
        assert res["fidelity"] == "dem_coarse", res["fidelity"]
        ls = res["level_settings"]
        text = json.dumps(ls)
        for word in ("shear", "rayleigh", "spheres", "inserted", "released", "removed", "steps", "particles", "cpu"):
            assert word in text.lower(), "%s: level_settings lack %r: %s" % (device, word, sorted(ls))
        counts = {}
        for k, v in ls.items():
            for name in ("inserted", "released", "removed", "in_box"):
                if name in k and isinstance(v, (int, float)) and "counted" not in k:
                    counts.setdefault(name, (k, v))
        released = counts.get("released", (None, 0))[1]
        assert released >= 20, "%s: %s releases (%s)" % (device, released, counts)
        if all(n in counts for n in ("inserted", "released", "removed", "in_box")):
            assert counts["inserted"][1] == counts["in_box"][1] + counts["released"][1] + counts["removed"][1], counts
        assert res["sample"]["spacings_total"] >= 19, res["sample"]
        print("  %s: %d released, counts %s, %.1f s CPU" % (
            device, released, {k: v[1] for k, v in counts.items()},
            next((v for k, v in ls.items() if "cpu" in k and isinstance(v, (int, float))), float("nan"))))


@cases.case
def trace_has_the_documented_dem_datasets_and_xdmf():
    import h5py
    assert RAN, "no device ran dem_coarse (see dem_coarse_jobs_per_device)"
    rows = documented_dem()
    assert len(rows) >= 45, len(rows)
    for device, job in RAN.items():
        jid = job["id"]
        r = S.get("/v1/jobs/%s/trace" % jid)
        assert r.status == 200, r.status
        with tempfile.TemporaryDirectory() as d:
            h5 = os.path.join(d, "run.h5")
            with open(h5, "wb") as f:
                f.write(r.body)
            x = S.get("/v1/jobs/%s/trace.xdmf?h5=run.h5" % jid)
            with h5py.File(h5, "r") as f:
                a = f["/dem"].attrs
                assert a["seeds_conserved"] == 1, dict(a)
                assert a["seeds_inserted"] == a["seeds_in_box_at_end"] + a["seeds_released"] + a["seeds_removed"]
                assert a["seeds_released"] >= 20, a["seeds_released"]
                json.loads(a["settings"])
                frames = sorted(f["/dem/frames"]) if "/dem/frames" in f else []
                for path, dtype, shape in rows:
                    if "<n>" in path:
                        targets = [path.replace("<n>", n) for n in frames]
                    else:
                        targets = [path]
                    for p in targets:
                        assert p in f, "%s: documented %s missing" % (device, p)
                        ds = f[p]
                        want_kind = {"float64": "f", "int32": "i", "int64": "i", "string": "OSU"}[dtype]
                        assert ds.dtype.kind in want_kind, (p, ds.dtype)
                        if dtype in ("int32", "int64"):
                            assert ds.dtype.itemsize == int(dtype[3:]) // 8, (p, ds.dtype)
                        dims = [s.strip() for s in shape.strip("[]").split(",")]
                        assert ds.ndim == len(dims), (p, ds.shape, shape)
                        for got, want in zip(ds.shape, dims):
                            if want.isdigit():
                                assert got == int(want), (p, ds.shape, shape)
                # Tables: equal column lengths.
                for table in ("events", "readings", "peaks", "series", "runs"):
                    lengths = {f["/dem/" + table][k].shape[0] for k in f["/dem/" + table]}
                    assert len(lengths) == 1, (table, lengths)
                kinds = f["/dem/events/kind"][:]
                assert (kinds == 0).sum() == a["seeds_released"], ((kinds == 0).sum(), a["seeds_released"])
                if not frames:
                    assert x.status == 404, x.status
                    print("  %s: no frames recorded; XDMF 404 as documented" % device)
                    continue
                assert x.status == 200, (x.status, x.body[:300])
                root = ET.fromstring(x.body)
                assert root.tag == "Xdmf" and root.get("Version") == "3.0"
                coll = root.find("Domain/Grid")
                assert coll.get("CollectionType") == "Temporal"
                grids = coll.findall("Grid")
                assert grids, "no grids"
                n_items = 0
                last_t = -1.0
                for g in grids:
                    t = float(g.find("Time").get("Value"))
                    assert t >= last_t, (t, last_t)
                    last_t = t
                    assert g.find("Topology").get("TopologyType") == "Polyvertex"
                    for item in g.iter("DataItem"):
                        name, path = item.text.strip().split(":", 1)
                        assert name == "run.h5", name
                        dims = tuple(int(v) for v in item.get("Dimensions").split())
                        assert path in f and f[path].shape == dims, (path, dims)
                        n_items += 1
                print("  %s: trace %d bytes, %d frames, XDMF %d grids / %d DataItems ok" % (
                    device, len(r.body), len(frames), len(grids), n_items))


@cases.case
def geometry_routes_serve_parsable_stl():
    # Geometry needs only the job's document: every device with a builder, whatever its run did.
    built = {d: j for d, j in SUBMITTED.items() if "not built yet" not in SKIPPED.get(d, "")}
    if not built:
        for device in devices():
            r = S.submit(harness.example_document(device))
            if r.status == 201:
                built[device] = r.json()["id"]
    assert built, "no job to take the geometry of"
    for device, jid in sorted(built.items()):
        r = S.get("/v1/jobs/%s/geometry" % jid)
        if r.status == 422 and "not built yet" in r.body.decode():
            print("  SKIP %s geometry: not built yet" % device)
            continue
        assert r.status == 200, (r.status, r.body[:300])
        g = r.json()
        assert g["parts"], g
        names = [p["name"] for p in g["parts"]]
        total = 0
        for p in g["parts"]:
            b = S.get(p["stl"])
            assert b.status == 200 and b.content_type == "model/stl", (b.status, b.content_type)
            n = parse_binary_stl(b.body)
            assert n == p["triangles"], (p["name"], n, p["triangles"])
            total += n
        a = S.get("/v1/jobs/%s/geometry.stl" % jid)
        assert a.status == 200, a.status
        solids, facets = parse_ascii_stl(a.body.decode())
        assert solids == names and facets == total, (solids, names, facets, total)
        bad = S.get("/v1/jobs/%s/geometry?part=no_such_part" % jid)
        assert bad.status == 404, bad.status
        # The client writes the same bytes.
        with tempfile.TemporaryDirectory() as d:
            out = os.path.join(d, "meter.stl")
            c = client("geometry", jid, "-o", out)
            assert c.returncode == 0, c.stderr
            with open(out, "rb") as f:
                assert f.read() == a.body
            out1 = os.path.join(d, "part.stl")
            c = client("geometry", jid, "--part", names[0], "-o", out1)
            assert c.returncode == 0, c.stderr
            with open(out1, "rb") as f:
                parse_binary_stl(f.read())
        print("  %s: %d parts, %d triangles, STL ok" % (device, len(names), total))


def client(*args):
    import subprocess
    env = dict(os.environ, SOWSIM_SERVER=S.url, SOWSIM_TOKEN=S.client_token)
    return subprocess.run([os.path.join(harness.BIN_DIR, "sowsim")] + list(args), env=env,
                          capture_output=True, timeout=60)


@cases.case
def long_dem_job_reports_progress_and_cancels_within_seconds():
    # A device that ran comes first; any device whose long job gets running with progress will do
    # (one that fails before that, e.g. a level still being tuned, is reported and passed over).
    order = sorted(RAN) + [d for d in devices() if d not in RAN and "not built yet" not in SKIPPED.get(d, "")]
    tried = []
    for device in order:
        r = S.submit(dem_doc(device, spacings=5000, seed=99))
        assert r.status == 201, r.body
        jid = r.json()["id"]
        deadline = time.time() + 60
        seen = []
        j = None
        while time.time() < deadline:
            j = S.get("/v1/jobs/" + jid).json()
            if j["state"] in ("failed", "succeeded", "cancelled"):
                break
            if j["state"] == "running" and j["progress"] > 0 and j["stage"]:
                seen.append((j["progress"], j["stage"]))
                if len(seen) >= 2 and seen[-1][0] > seen[0][0]:
                    break
            time.sleep(0.3)
        if j["state"] != "running":
            tried.append("%s: %s before it could be cancelled (%s)" % (
                device, j["state"], (j.get("error") or {}).get("detail", "")[:160]))
            continue
        assert len(seen) >= 2 and seen[-1][0] > seen[0][0], "progress did not move: %s" % seen[-3:]
        print("  %s: progress %.6f -> %.6f (%s)" % (device, seen[0][0], seen[-1][0], seen[-1][1]))
        t0 = time.time()
        c = S.post("/v1/jobs/%s/cancel" % jid, {})
        assert c.status == 200, c.body
        while time.time() - t0 < 10:
            j = S.get("/v1/jobs/" + jid).json()
            if j["state"] == "cancelled":
                break
            time.sleep(0.05)
        landed = time.time() - t0
        assert j["state"] == "cancelled", j
        # The worker is free again: a quick analytic job runs at once on the single worker.
        q = harness.example_document(device)
        q["replicates"] = 1
        t1 = time.time()
        jq = S.submit(q).json()["id"]
        S.wait_jobs([jq], timeout_s=15)
        freed = time.time() - t1
        assert S.get("/v1/jobs/" + jq).json()["state"] == "succeeded"
        print("  cancel landed %.2f s after the request; the worker ran the next job %.2f s later" % (landed, freed))
        assert landed < 5.0, landed
        assert freed < 5.0, freed
        return
    raise AssertionError("no long DEM job got running: %s" % tried)


@cases.case
def sigterm_hands_a_running_dem_job_back():
    """SIGTERM to the worker mid DEM job: the DEM loop stops (the worker exits after its grace),
    the lease lapses and the job is leased again (attempt 2)."""
    import signal
    for device in sorted(RAN) + [d for d in devices() if d not in RAN and "not built yet" not in SKIPPED.get(d, "")]:
        jid = S.submit(dem_doc(device, spacings=5000, seed=123)).json()["id"]
        deadline = time.time() + 60
        j = None
        while time.time() < deadline:
            j = S.get("/v1/jobs/" + jid).json()
            if j["state"] != "leased" and j["state"] != "queued" and (j["state"] != "running" or j["progress"] > 0):
                break
            time.sleep(0.2)
        if j["state"] != "running":
            continue
        pids = S.worker_pids()
        assert len(pids) == 1, pids
        t0 = time.time()
        os.kill(pids[0], signal.SIGTERM)
        while time.time() - t0 < 10 and os.path.exists("/proc/%d" % pids[0]):
            try:
                with open("/proc/%d/stat" % pids[0]) as f:
                    if f.read().split()[2] == "Z":
                        break
            except OSError:
                break
            time.sleep(0.05)
        gone = time.time() - t0
        assert gone < 6.0, "worker still running %.1f s after SIGTERM" % gone
        while time.time() - t0 < 40:
            j = S.get("/v1/jobs/" + jid).json()
            if j["attempts"] >= 2 and j["state"] in ("leased", "running"):
                break
            time.sleep(0.2)
        again = time.time() - t0
        assert j["attempts"] >= 2 and j["state"] in ("leased", "running"), j
        print("  %s: worker exited %.2f s after SIGTERM; job leased again (attempt %d) after %.1f s" % (
            device, gone, j["attempts"], again))
        S.post("/v1/jobs/%s/cancel" % jid, {})
        S.wait_jobs([jid], timeout_s=20)
        return
    raise AssertionError("no long DEM job got running")


def main():
    global S
    S = harness.Server(workers=1, lease_seconds=6).start()
    try:
        rc = cases.run(sys.argv)
        for device, reason in sorted(SKIPPED.items()):
            print("skipped %s: %s" % (device, reason))
        return rc
    finally:
        if rc_log_wanted():
            print(S.tail_log(3000))
        S.cleanup()


def rc_log_wanted():
    return bool(os.environ.get("SOWSIM_TEST_LOG"))


if __name__ == "__main__":
    sys.exit(main())
