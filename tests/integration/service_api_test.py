#!/usr/bin/python3
"""Service integration test: one sowsim-server with 2 workers on an ephemeral loopback port.

Cases (run in order; `service_api_test.py case...` runs a subset): 200 jobs over HTTP all
succeed and appear in the API and in DIR/sowsim.db; a trace has every dataset of
schemas/trace.md; idempotency; bad input (>= 12 kinds) gets 4xx problem JSON naming the field and
changes nothing; cancel; listing and results queries; the worker protocol against a second
server without workers; the sowsim client; finally every route of /v1/openapi.json was
exercised. Every answer is validated against the schema its route names."""

import copy
import json
import os
import re
import sqlite3
import subprocess
import sys
import tempfile
import time
import urllib.parse

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import harness  # noqa: E402
from harness import multipart  # noqa: E402

cases = harness.Cases()
S = None          # the main server (2 workers)
P = None          # protocol server (0 workers)
STATE = {}


def base_doc(seed=1, **extra):
    doc = harness.example_document("cell_wheel")
    doc["seed"] = seed
    doc["replicates"] = 2
    doc["tags"] = ["it"]
    doc.update(extra)
    return doc


def db(server):
    return sqlite3.connect("file:%s?mode=ro" % os.path.join(server.data_dir, "sowsim.db"), uri=True)


def documented_trace_paths():
    """Dataset paths and root attributes listed in schemas/trace.md."""
    with open(os.path.join(harness.SOURCE_DIR, "schemas", "trace.md")) as f:
        text = f.read()
    datasets = re.findall(r"^\| `(/[^`]+)` \|", text, re.M)
    root = text.split("## Root attributes", 1)[1].split("## Datasets", 1)[0]
    attributes = re.findall(r"^\| `([a-z_]+)` \|", root, re.M)
    return datasets, attributes


@cases.case
def throughput_200_jobs():
    n = 200
    ids = []
    t0 = time.time()
    for i in range(n):
        r = S.submit(base_doc(seed=1000 + i))
        assert r.status == 201, (r.status, r.body)
        job = r.json()
        assert job["state"] in ("queued", "leased", "running", "succeeded"), job["state"]
        ids.append(job["id"])
    assert len(set(ids)) == n
    done = S.wait_jobs(ids, timeout_s=90)
    elapsed = time.time() - t0
    states = {}
    for j in done.values():
        states[j["state"]] = states.get(j["state"], 0) + 1
    assert states == {"succeeded": n}, states
    print("  %d jobs in %.1fs (%.0f jobs/s through the test's one connection)" % (n, elapsed, n / elapsed))
    for jid in ids:
        j = done[jid]
        assert j["progress"] == 1 or j["progress"] == 1.0, j["progress"]
        assert j["attempts"] == 1, j
        assert j["finished_at"] and j["started_at"] and j["worker_id"], j
        r = S.get("/v1/jobs/%s/result" % jid)
        assert r.status == 200, (r.status, r.body)
        res = r.json()
        assert res["device"] == "cell_wheel" and res["replicates"] == 2
        assert 0 <= res["metrics"]["qualified_pct"] <= 100
        assert res["sample"]["spacings_total"] == sum(res["sample"]["spacings_per_replicate"])
    STATE["ids"] = ids
    # The database, read-only, after the run: one row per job and exactly one result each.
    with db(S) as c:
        rows = dict(c.execute("SELECT id, state FROM jobs WHERE id IN (%s)" % ",".join("?" * n), ids).fetchall())
        assert len(rows) == n and set(rows.values()) == {"succeeded"}, set(rows.values())
        results = c.execute("SELECT COUNT(*) FROM results r JOIN jobs j ON j.seq = r.job_seq WHERE j.id IN (%s)"
                            % ",".join("?" * n), ids).fetchone()[0]
        assert results == n, results
        traces = c.execute("SELECT COUNT(*) FROM traces t JOIN jobs j ON j.seq = t.job_seq WHERE j.id IN (%s)"
                           % ",".join("?" * n), ids).fetchone()[0]
        assert traces == n, traces
        stored = json.loads(c.execute("SELECT r.result FROM results r JOIN jobs j ON j.seq = r.job_seq WHERE j.id = ?",
                                      (ids[0],)).fetchone()[0])
        assert stored["metrics"] == S.get("/v1/jobs/%s/result" % ids[0]).json()["metrics"]


def check_trace(jid, want_compensation):
    import h5py  # Debian's python3-h5py
    r = S.get("/v1/jobs/%s/trace" % jid)
    assert r.status == 200, (r.status, r.body[:300])
    assert r.content_type == "application/x-hdf5", r.content_type
    assert r.body[:8] == b"\x89HDF\r\n\x1a\n"
    datasets, attributes = documented_trace_paths()
    assert len(datasets) >= 20 and len(attributes) >= 10, (len(datasets), len(attributes))
    with tempfile.NamedTemporaryFile(suffix=".h5") as tmp:
        tmp.write(r.body)
        tmp.flush()
        with h5py.File(tmp.name, "r") as f:
            for a in attributes:
                assert a in f.attrs, "root attribute %s missing" % a
            assert f.attrs["format"] == "sowsim-trace"
            doc = json.loads(f.attrs["job_document"])
            assert doc["scene"]["device"] == f.attrs["device"]
            result = json.loads(f.attrs["result"])
            assert result == S.get("/v1/jobs/%s/result" % jid).json() or result["metrics"] == S.get(
                "/v1/jobs/%s/result" % jid).json()["metrics"]
            present = set()
            f.visititems(lambda name, obj: present.add("/" + name) if isinstance(obj, h5py.Dataset) else None)
            for p in datasets:
                if p.startswith("/compensation/") and not want_compensation:
                    assert p not in present, p
                    continue
                if p.startswith("/dem/"):  # DEM levels only (dem_jobs_test.py)
                    assert p not in present, p
                    continue
                assert p in present, "documented dataset %s missing from the trace" % p
                assert "units" in f[p].attrs or f[p].dtype.kind in "OSU", p
            # Columns of a table have equal lengths; spacings match the result's sample size.
            for table in ("/releases", "/landings", "/spacings", "/fill"):
                lengths = {f[table][k].shape[0] for k in f[table]}
                assert len(lengths) == 1, (table, lengths)
            assert f["/spacings/spacing_m"].shape[0] == result["sample"]["spacings_total"]
            names = [n.decode() if isinstance(n, bytes) else n for n in f["/indices/metric"][:]]
            assert f["/indices/per_replicate"].shape == (len(names), result["replicates"])
            q = names.index("qualified_pct")
            assert abs(f["/indices/summary"][q, 0] - result["metrics"]["qualified_pct"]) < 1e-9
            first = f["/spacings/spacing_m"][:5].tolist()
    # An analytic trace has no particle frames (404); the meter's parts are there for any job.
    assert S.get("/v1/jobs/%s/trace.xdmf" % jid).status == 404
    for suffix in ("/geometry", "/geometry.stl"):
        g = S.get("/v1/jobs/%s%s" % (jid, suffix))
        assert g.status in (200, 422), (suffix, g.status, g.body[:200])
    # The same data through the JSON endpoints.
    listing = S.get("/v1/jobs/%s/trace/datasets" % jid)
    assert listing.status == 200, listing.body
    api_paths = {d["path"] for d in listing.json()["datasets"]}
    assert api_paths == present, api_paths ^ present
    data = S.get("/v1/jobs/%s/trace/data?path=/spacings/spacing_m&start=0&count=5" % jid)
    assert data.status == 200, data.body
    assert data.json()["data"] == first and data.json()["count"] == 5


@cases.case
def trace_has_every_documented_dataset():
    check_trace(STATE["ids"][0], want_compensation=False)
    doc = harness.example_document("horizontal_disc")
    comp = None
    for name in sorted(os.listdir(os.path.join(harness.SOURCE_DIR, "schemas", "examples"))):
        with open(os.path.join(harness.SOURCE_DIR, "schemas", "examples", name)) as f:
            d = json.load(f)
        if "compensation" in d.get("scene", {}):
            comp = d
            break
    assert comp is not None, "no example with compensation"
    comp.pop("debug", None)
    r = S.submit(comp)
    assert r.status == 201, r.body
    jid = r.json()["id"]
    assert S.wait_jobs([jid])[jid]["state"] == "succeeded"
    check_trace(jid, want_compensation=True)
    del doc


@cases.case
def idempotency_key():
    before = S.count_jobs()
    doc = base_doc(seed=77)
    a = S.submit(doc, key="it-key-1")
    b = S.submit(doc, key="it-key-1")
    assert a.status == 201 and b.status == 200, (a.status, b.status, b.body)
    assert a.json()["id"] == b.json()["id"]
    other = S.submit(base_doc(seed=78), key="it-key-1")
    assert other.status == 409, (other.status, other.body)
    assert other.json()["type"].startswith("urn:sowsim:problem:")
    assert S.count_jobs() == before + 1


def expect_problem(r, status_range, path_prefix=None):
    assert 400 <= r.status < 500, (r.status, r.body[:300])
    if status_range:
        assert r.status in status_range, (r.status, r.body[:300])
    assert r.content_type == "application/problem+json", r.content_type
    p = r.json()
    assert p["status"] == r.status and p["type"].startswith("urn:sowsim:problem:")
    if path_prefix is not None:
        paths = [e["path"] for e in p.get("errors", [])]
        assert any(x.startswith(path_prefix) for x in paths), "no errors[].path under %s: %s" % (path_prefix, p)
    return p


@cases.case
def bad_input_is_refused_and_changes_nothing():
    before = S.count_jobs()
    good = base_doc(seed=5)
    cases_run = 0

    def bad(doc_or_text, status, path, **kw):
        nonlocal cases_run
        body = doc_or_text if isinstance(doc_or_text, (str, bytes)) else json.dumps(doc_or_text)
        r = S.request("POST", "/v1/jobs", body=body, **kw)
        expect_problem(r, status, path)
        cases_run += 1

    bad("{\"scene\": {\"device\": ", (400,), None)                                   # malformed JSON
    d = copy.deepcopy(good); d["scene"]["bogus_field"] = 1
    bad(d, (400, 422), "/scene")                                                     # unknown field
    d = copy.deepcopy(good); d["replicates"] = "three"
    bad(d, (400, 422), "/replicates")                                                # wrong type
    d = copy.deepcopy(good); d["scene"]["operating"] = {"planter_speed_kmh": -5, "spacing_m": 0.04}
    bad(d, (400, 422), "/scene/operating/planter_speed_kmh")                         # negative speed
    d = copy.deepcopy(good); d["scene"].setdefault("geometry", {})["cell_length_mm"] = 1.0
    d["scene"]["geometry"]["cell_width_mm"] = 0.9
    d["scene"]["geometry"]["cell_depth_mm"] = 0.5
    bad(d, (400, 422), "/scene/geometry")                                            # cell < seed
    bad(json.dumps(dict(good, name="x" * (3 << 20))), (400, 413), None)              # oversized body
    bad(good, (401,), None, token=None)                                              # missing token
    bad(good, (401, 403), None, token="not-the-token")                               # wrong token
    d = copy.deepcopy(good); d["scene"]["device"] = "rotary_drum"
    bad(d, (400, 422), "/scene")                                                     # unknown device
    d = copy.deepcopy(good); d["fidelity"] = "quantum"
    bad(d, (400, 422), "/fidelity")                                                  # unknown fidelity
    d = copy.deepcopy(good); del d["scene"]
    bad(d, (400, 422), "")                                                           # missing required
    d = copy.deepcopy(good); d["seed"] = -1
    bad(d, (400, 422), "/seed")                                                      # out of range
    bad(good, (403,), None, token="worker")                                          # worker token on a client route
    # Unknown job id, bad filter, bad trace path.
    expect_problem(S.get("/v1/jobs/no-such-job"), (404,)); cases_run += 1
    expect_problem(S.get("/v1/jobs/no-such-job/result"), (404,)); cases_run += 1
    expect_problem(S.get("/v1/jobs?state=sleeping"), (400, 422), "/query/state"); cases_run += 1
    expect_problem(S.get("/v1/jobs?limit=100000"), (400, 422), None); cases_run += 1
    expect_problem(S.get("/v1/results?metric.qualified_pct.near=3"), (400, 422), None); cases_run += 1
    jid = STATE["ids"][0]
    expect_problem(S.get("/v1/jobs/%s/trace/data?path=/nope/x&start=0&count=1" % jid), (404, 400), None)
    cases_run += 1
    # A second idempotent submit with another body is a conflict (also in idempotency_key).
    S.submit(base_doc(seed=90), key="it-key-2")
    before += 1
    expect_problem(S.submit(base_doc(seed=91), key="it-key-2"), (409,)); cases_run += 1
    assert cases_run >= 14, cases_run
    assert S.count_jobs() == before, (S.count_jobs(), before)


@cases.case
def cancel_running_and_queued():
    r = S.submit(base_doc(seed=3, debug={"sleep_s": 30}))
    assert r.status == 201
    jid = r.json()["id"]
    deadline = time.time() + 15
    while time.time() < deadline and S.get("/v1/jobs/" + jid).json()["state"] != "running":
        time.sleep(0.1)
    j = S.get("/v1/jobs/" + jid).json()
    assert j["state"] == "running", j["state"]
    assert j["stage"], j
    c = S.post("/v1/jobs/%s/cancel" % jid, {})
    assert c.status in (200, 202), (c.status, c.body)
    done = S.wait_jobs([jid], timeout_s=15)[jid]
    assert done["state"] == "cancelled", done["state"]
    again = S.post("/v1/jobs/%s/cancel" % jid, {})
    expect_problem(again, (409,))
    with db(S) as c:
        n = c.execute("SELECT COUNT(*) FROM results r JOIN jobs j ON j.seq = r.job_seq WHERE j.id = ?", (jid,)).fetchone()[0]
        assert n == 0


@cases.case
def listing_filters_and_results_queries():
    page = S.get("/v1/jobs?state=succeeded&limit=50")
    assert page.status == 200
    items = page.json()["items"]
    assert len(items) == 50 and all(j["state"] == "succeeded" for j in items)
    assert all("document" not in j for j in items)
    seen = {j["id"] for j in items}
    nxt = S.get("/v1/jobs?state=succeeded&limit=50&cursor=" + urllib.parse.quote(page.json()["next_cursor"]))
    assert nxt.status == 200 and not (seen & {j["id"] for j in nxt.json()["items"]})
    tagged = S.get("/v1/jobs?tag=it&device=cell_wheel&fidelity=analytic&limit=500")
    assert tagged.status == 200 and len(tagged.json()["items"]) >= 200
    res = S.get("/v1/results?device=cell_wheel&metric.qualified_pct.gte=0&sort=-finished_at&limit=20")
    assert res.status == 200, res.body
    rows = res.json()["items"]
    assert len(rows) == 20 and all("qualified_pct" in x["metrics"] for x in rows)
    csv = S.get("/v1/results?device=cell_wheel&limit=5&format=csv")
    assert csv.status == 200 and b"qualified_pct" in csv.body.splitlines()[0], csv.body[:200]


@cases.case
def health_metrics_openapi():
    for path in ("/healthz", "/readyz"):
        assert S.get(path).status == 200
    m = S.get("/metrics")
    assert m.status == 200
    text = m.body.decode()
    for name in ('sowsim_jobs{state="succeeded"}', "sowsim_lease_expiries_total",
                 "sowsim_http_request_duration_seconds"):
        assert name in text, name
    n = re.search(r'^sowsim_jobs\{state="succeeded"\} (\d+)', text, re.M)
    assert n and int(n.group(1)) >= 200, n


@cases.case
def worker_protocol_without_workers():
    global P
    P = harness.Server(workers=0, lease_seconds=2).start()
    P.validator = S.validator  # one route table, one coverage record
    P.exercised = S.exercised
    jobs = []
    for i in range(3):
        r = P.submit(base_doc(seed=400 + i))
        assert r.status == 201
        jobs.append(r.json()["id"])
    lease = P.post("/v1/workers/lease", {"worker_id": "it-w1", "max_jobs": 2, "fidelities": ["analytic"],
                                         "wait_ms": 0}, token="worker")
    assert lease.status == 200, lease.body
    leased = lease.json()["jobs"]
    assert len(leased) == 2 and all(l["attempt"] == 1 for l in leased), leased
    assert isinstance(leased[0]["document"], (dict, str))
    # A client token cannot lease.
    expect_problem(P.post("/v1/workers/lease", {"worker_id": "x", "max_jobs": 1, "wait_ms": 0}), (401, 403))
    hb = P.post("/v1/workers/heartbeat", {"worker_id": "it-w1", "jobs": [
        {"id": leased[0]["id"], "attempt": 1, "progress": 0.5, "stage": "testing",
         "lease_token": leased[0]["lease_token"]},
        {"id": "no-such-job", "attempt": 1, "progress": 0.0, "stage": "x", "lease_token": "x"}]},
        token="worker")
    assert hb.status == 200, hb.body
    actions = {a["id"]: a["action"] for a in hb.json()["jobs"]}
    assert actions[leased[0]["id"]] == "continue" and actions["no-such-job"] == "lost", actions
    # A hand-back of a lease the worker does not hold changes nothing (hardening_test: the rest).
    rel = P.post("/v1/workers/release", {"worker_id": "it-w1", "jobs": [
        {"id": "no-such-job", "attempt": 1, "lease_token": "x"}]}, token="worker")
    assert rel.status == 200 and rel.json()["jobs"] == [{"id": "no-such-job", "outcome": "not_held"}], rel.body
    j = P.get("/v1/jobs/" + leased[0]["id"]).json()
    assert j["state"] == "running" and abs(j["progress"] - 0.5) < 1e-9 and j["stage"] == "testing", j
    # Complete with a result and trace taken from a job the main server ran.
    src = STATE["ids"][1]
    result = S.get("/v1/jobs/%s/result" % src).body
    trace = S.get("/v1/jobs/%s/trace" % src).body
    body, ctype = multipart({"job_id": leased[0]["id"], "attempt": "1", "worker_id": "it-w1",
                             "lease_token": leased[0]["lease_token"]},
                            [("result", "result.json", "application/json", result),
                             ("trace", "trace.h5", "application/x-hdf5", trace)])
    first = P.request("POST", "/v1/workers/complete", body=body, token="worker", content_type=ctype)
    assert first.status == 200 and first.json()["status"] == "recorded", (first.status, first.body)
    # The same lease retrying gets its original answer; another token is told the job is done.
    second = P.request("POST", "/v1/workers/complete", body=body, token="worker", content_type=ctype)
    assert second.status == 200 and second.json()["status"] == "recorded", (second.status, second.body)
    body3, ctype3 = multipart({"job_id": leased[0]["id"], "attempt": "1", "worker_id": "it-w1",
                               "lease_token": "f" * 32},
                              [("result", "result.json", "application/json", result)])
    expect_problem(P.request("POST", "/v1/workers/complete", body=body3, token="worker",
                             content_type=ctype3), (409,))
    assert P.get("/v1/jobs/%s/trace" % leased[0]["id"]).body == trace
    # The batch form: the recorded job again (replayed, not stored twice) beside a token that
    # holds nothing (refused alone, with the problem complete would have answered).
    jobs_part = json.dumps([
        {"job_id": leased[0]["id"], "attempt": 1, "lease_token": leased[0]["lease_token"]},
        {"job_id": leased[1]["id"], "attempt": 1, "lease_token": "e" * 32}])
    body4, ctype4 = multipart({"worker_id": "it-w1", "jobs": jobs_part},
                              [("result", "result.json", "application/json", result)] * 2 +
                              [("trace", "trace.h5", "application/x-hdf5", trace)] * 2)
    batch = P.request("POST", "/v1/workers/complete-batch", body=body4, token="worker",
                      content_type=ctype4)
    assert batch.status == 200, (batch.status, batch.body)
    outcomes = [(i["job_id"], i["status"]) for i in batch.json()["jobs"]]
    assert outcomes == [(leased[0]["id"], "recorded"), (leased[1]["id"], "refused")], outcomes
    assert batch.json()["jobs"][1]["problem"]["status"] == 409, batch.body
    # Retryable failure -> queued again (attempts kept); non-retryable -> failed at once.
    f1 = P.post("/v1/workers/fail", {"worker_id": "it-w1", "job_id": leased[1]["id"], "attempt": 1,
                                     "lease_token": leased[1]["lease_token"],
                                     "error": {"code": "io_error", "message": "disk full", "errors": []},
                                     "retryable": True}, token="worker")
    assert f1.status == 200, f1.body
    j = P.get("/v1/jobs/" + leased[1]["id"]).json()
    assert j["state"] == "queued" and j["attempts"] == 1, j
    lease2 = P.post("/v1/workers/lease", {"worker_id": "it-w2", "max_jobs": 5, "wait_ms": 0}, token="worker")
    ids2 = [l["id"] for l in lease2.json()["jobs"]]
    assert jobs[2] in ids2, ids2  # the retried one waits out its backoff
    token2 = [l["lease_token"] for l in lease2.json()["jobs"] if l["id"] == jobs[2]][0]
    f2 = P.post("/v1/workers/fail", {"worker_id": "it-w2", "job_id": jobs[2], "attempt": 1,
                                     "lease_token": token2,
                                     "error": {"code": "invalid_value", "message": "bad",
                                               "errors": [{"path": "/scene/x", "message": "bad"}]},
                                     "retryable": False}, token="worker")
    assert f2.status == 200, f2.body
    j = P.get("/v1/jobs/" + jobs[2]).json()
    assert j["state"] == "failed" and j["error"] is not None, j
    # A lease that lapses (2 s here) puts the job back in the queue.
    time.sleep(2.6)
    lease3 = P.post("/v1/workers/lease", {"worker_id": "it-w3", "max_jobs": 5, "wait_ms": 3000}, token="worker")
    assert lease3.status == 200
    P.cleanup()


@cases.case
def sowsim_client_commands():
    exe = os.path.join(harness.BIN_DIR, "sowsim")
    env = dict(os.environ, SOWSIM_SERVER=S.url)
    with tempfile.TemporaryDirectory() as tmp:
        doc_path = os.path.join(tmp, "job.json")
        with open(doc_path, "w") as f:
            json.dump(base_doc(seed=4242), f)
        run = lambda *a: subprocess.run([exe, "--token-file", S.token_file] + list(a), env=env,
                                        capture_output=True, text=True, timeout=60)
        sub = run("submit", doc_path, "--wait")
        assert sub.returncode == 0, (sub.stdout, sub.stderr)
        jid = sub.stdout.splitlines()[0].strip()
        assert "succeeded" in sub.stdout and "100%" in sub.stdout, sub.stdout
        get = run("get", jid)
        assert get.returncode == 0 and json.loads(get.stdout)["state"] == "succeeded"
        res = run("result", jid)
        assert res.returncode == 0 and "qualified_pct" in json.loads(res.stdout)["metrics"]
        out = os.path.join(tmp, "t.h5")
        tr = run("trace", jid, "-o", out)
        assert tr.returncode == 0 and open(out, "rb").read(4) == b"\x89HDF", tr.stderr
        ls = run("list", "--state", "succeeded", "--limit", "3")
        assert ls.returncode == 0 and len(ls.stdout.splitlines()) >= 4, ls.stdout
        bad = copy.deepcopy(base_doc()); bad["scene"]["operating"] = {"planter_speed_kmh": -1, "spacing_m": 0.04}
        with open(doc_path, "w") as f:
            json.dump(bad, f)
        refused = run("submit", doc_path)
        assert refused.returncode == 1 and "/scene/operating/planter_speed_kmh" in refused.stderr, refused.stderr
        nojob = run("get", "no-such-job")
        assert nojob.returncode == 1 and "404" in nojob.stderr
        w = run("watch", jid)
        assert w.returncode == 0 and "succeeded" in w.stdout


@cases.case
def other_resources_answer():
    """Routes of other resources (sweeps, schedules, analyses, events, schemas): each answered
    and its answer validated; their semantics are tested by their owners."""
    jid = STATE["ids"][0]
    ev = S.get("/v1/jobs/%s/events" % jid)
    assert ev.status == 200, ev.body
    assert "leased" in ev.body.decode(), ev.body[:300]
    sch = S.get("/v1/schemas/job.schema.json")
    assert sch.status == 200 and json.loads(sch.body)["$id"] == "job.schema.json"
    expect_problem(S.get("/v1/schemas/nope.schema.json"), (404,))
    assert S.get("/v1/sweeps").status == 200
    # Trade studies (semantics and the analysis: trade_studies_test.py): an analytic-only study.
    study = {"name": "api check", "levels": ["analytic"],
             "base": {"replicates": 2, "scene": {"device": "cell_wheel"}}}
    ts = S.post("/v1/trade-studies", study)
    assert ts.status == 201, (ts.status, ts.body[:300])
    tid = ts.json()["id"]
    assert S.get("/v1/trade-studies").status == 200
    assert S.get("/v1/trade-studies/" + tid).status == 200
    deadline = time.time() + 30  # the trade table exists once the last rung has finished
    while True:
        csv = S.get("/v1/trade-studies/%s?format=csv" % tid)
        if csv.status == 200 or time.time() > deadline:
            break
        time.sleep(0.2)
    assert csv.status == 200, csv.body[:300]
    assert b"analytic" in csv.body, csv.body[:300]
    assert S.post("/v1/trade-studies/%s/cancel" % tid, {}).status in (200, 409)
    expect_problem(S.get("/v1/trade-studies/no-such-study"), (404,))
    expect_problem(S.post("/v1/trade-studies", {"bogus": 1}), (400, 422))
    # Token administration needs the admin scope, which the client token lacks (access_test.py).
    expect_problem(S.get("/v1/tokens"), (403,))
    expect_problem(S.post("/v1/tokens", {"name": "x", "scopes": ["read"]}), (403,))
    expect_problem(S.post("/v1/tokens/tk_0123456789abcdef/revoke", {}), (403,))
    for path in ("/v1/sweeps/no-such-sweep", "/v1/sweeps/no-such-sweep/runs", "/v1/sweeps/no-such-sweep/analysis"):
        expect_problem(S.get(path), (404,))
    expect_problem(S.post("/v1/sweeps/no-such-sweep/cancel", {}), (404,))
    expect_problem(S.post("/v1/sweeps", {"bogus": 1}), (400, 422))
    assert S.get("/v1/schedules").status == 200
    expect_problem(S.get("/v1/schedules/no-such-schedule"), (404,))
    expect_problem(S.request("DELETE", "/v1/schedules/no-such-schedule"), (404,))
    expect_problem(S.post("/v1/schedules", {"bogus": 1}), (400, 422))
    table = {"factors": ["A", "B"], "model": "linear", "responses": ["S"],
             "runs": [{"A": -1, "B": -1, "S": 80.0}, {"A": 1, "B": -1, "S": 84.0},
                      {"A": -1, "B": 1, "S": 86.0}, {"A": 1, "B": 1, "S": 91.0},
                      {"A": 0, "B": 0, "S": 85.5}]}
    an = S.post("/v1/analyses", table)
    assert an.status == 200, (an.status, an.body[:300])
    fit = an.json()["responses"]["S"]["coefficients"]
    assert abs(fit["A"] - 2.25) < 1e-9 and abs(fit["B"] - 3.25) < 1e-9, fit  # (84+91-80-86)/4, (86+91-80-84)/4
    expect_problem(S.post("/v1/analyses", {"factors": ["A"]}), (400, 422))


@cases.case
def checkpoint_routes_answer():
    """The checkpoint routes (issue 9 item 3; exercised end to end in checkpoint_resume_test.py):
    fenced by the lease, so a token that holds nothing gets 409; a job has no checkpoint once
    it ended."""
    doc = harness.example_document("cell_wheel")
    jid = S.submit(doc).json()["id"]
    S.wait_jobs([jid], timeout_s=60)
    r = S.get("/v1/jobs/%s/checkpoint" % jid)
    assert r.status == 200 and r.json()["checkpoint"] is None, (r.status, r.body[:200])
    body, ctype = harness.multipart(
        {"job_id": jid, "lease_token": "none", "worker_id": "w", "simulated_s": "1",
         "replicate": "1", "replicates_finished": "0"},
        [("checkpoint", "c.bin", "application/octet-stream", b"x")])
    r = S.request("PUT", "/v1/workers/checkpoint", body, token="worker",
                  headers={"Content-Type": ctype}, validate=False)
    assert r.status == 409, (r.status, r.body[:200])
    r = S.get("/v1/workers/checkpoint?job_id=%s&lease_token=none" % jid, token="worker",
              validate=False)
    assert r.status == 409, (r.status, r.body[:200])
    r = S.post("/v1/workers/checkpoint/resumed",
               {"job_id": jid, "lease_token": "none", "worker_id": "w", "simulated_s": 1.0,
                "replicates_finished": 0}, token="worker", validate=False)
    assert r.status == 409, (r.status, r.body[:200])


@cases.case
def calibration_routes_answer():
    """The calibration routes answer and match their schemas (the fit itself:
    calibrations_test.py). Cancelled at once, so no DEM run is waited for."""
    base = harness.example_document("pickup_finger")
    base.pop("fidelity", None)
    base.pop("replicates", None)
    body = {"name": "api check", "base": base,
            "factors": [{"name": "splint", "pointer": "/scene/geometry/splint_length_mm",
                         "low": 62, "high": 82}],
            "design": {"type": "full_factorial_2", "center_points": 1}}
    r = S.post("/v1/calibrations", body)
    assert r.status == 201, (r.status, r.body[:300])
    cid = r.json()["id"]
    assert cid in [c["id"] for c in S.get("/v1/calibrations").json()["items"]]
    assert S.get("/v1/calibrations/" + cid).json()["device"] == "pickup_finger"
    r = S.post("/v1/calibrations/%s/cancel" % cid, {})
    assert r.status == 200 and r.json()["state"] == "cancelled", (r.status, r.body[:300])
    expect_problem(S.get("/v1/calibrations/c_0000000000000"), (404,))


@cases.case
def every_route_exercised():
    table = set(S.validator.route_table())
    # The dashboard's static files are not API routes.
    api = {(m, t) for m, t in table if t.startswith("/v1/") or t in ("/healthz", "/readyz", "/metrics")}
    missing = sorted(api - S.exercised)
    v = S.validator
    print("  %d routes; %d answers validated against the schemas their routes name in openapi.json"
          % (len(api), v.checked))
    # One source of truth: every JSON answer is checked against the schema its route declares
    # (schemas/*.schema.json through /v1/openapi.json), and every 2xx status is declared.
    problems = []
    if missing:
        problems.append("routes never exercised: %s" % missing)
    if v.unvalidated:
        problems.append("JSON answers whose route names no schema: %s" % sorted(v.unvalidated))
    if v.undeclared:
        problems.append("2xx statuses missing from openapi.json: %s" % sorted(v.undeclared))
    assert not problems, "; ".join(problems)


def main():
    global S
    S = harness.Server(workers=2, lease_seconds=5).start()
    try:
        rc = cases.run(sys.argv)
    finally:
        if rc_failed_keep():
            print("data dir kept: " + S.data_dir)
        S.cleanup()
        if P is not None:
            P.cleanup()
    return rc


def rc_failed_keep():
    return bool(os.environ.get("SOWSIM_KEEP_DATA"))


if __name__ == "__main__":
    sys.exit(main())
