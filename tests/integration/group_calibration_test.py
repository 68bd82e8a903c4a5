#!/usr/bin/python3
"""A stored calibration named in the base of a sweep or a trade study is resolved as POST /v1/jobs
resolves it (issue 8): the server replaces the id with the calibration's coefficients in every
generated job's canonical document, so the workers run them and the results name the
calibration. Before, only POST /v1/jobs resolved it: a sweep was accepted with the bare id in its
runs and every run failed on the worker ("was not resolved"). Refusals name /base/calibration.
Bounded: a two-run pickup dem_coarse calibration (constant surface, 30 spacings) and a
two-run analytic sweep."""

import os
import sys
import time

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import harness  # noqa: E402

cases = harness.Cases()
SPLINT = "/scene/geometry/splint_length_mm"
SPEED = "/scene/operating/planter_speed_kmh"


def pickup_base():
    doc = harness.example_document("pickup_finger")
    doc["scene"].setdefault("sample", {})["spacings_per_replicate"] = 30
    doc["seed"] = 7
    doc["name"] = "group calibration it"
    doc.pop("fidelity", None)
    doc.pop("replicates", None)
    return doc


def completed_calibration(s):
    body = {"name": "constant pickup fill (it)", "base": pickup_base(),
            "factors": [{"name": "splint", "pointer": SPLINT, "low": 62, "high": 82}],
            "design": {"type": "full_factorial_2"}, "terms": "constant", "held_back": []}
    r = s.post("/v1/calibrations", body)
    assert r.status == 201, (r.status, r.body)
    cid = r.json()["id"]
    deadline = time.time() + 150
    while time.time() < deadline:
        cal = s.get("/v1/calibrations/" + cid).json()
        if cal["state"] != "running":
            assert cal["state"] == "completed", cal
            return cal
        time.sleep(0.3)
    raise AssertionError("calibration %s still running" % cid)


def problem_path(r):
    return r.json()["errors"][0]["path"]


@cases.case
def sweep_and_trade_study_bases_resolve_a_stored_calibration():
    s = harness.Server(workers=2, lease_seconds=30).start()
    try:
        cal = completed_calibration(s)
        cid = cal["id"]
        base = pickup_base()
        base["fidelity"] = "analytic"
        base["calibration"] = cid
        sweep = {"name": "calibrated sweep (it)", "base": base,
                 "factors": [{"name": "speed", "pointer": SPEED, "low": 4.6, "high": 7.4}],
                 "design": {"type": "one_factor", "levels": 2}}
        r = s.post("/v1/sweeps", sweep)
        assert r.status == 201, (r.status, r.body)
        sid = r.json()["id"]
        runs = s.get("/v1/sweeps/%s/runs" % sid).json()["runs"]
        assert len(runs) == 2, runs
        ids = [x["job_id"] for x in runs]
        for jid in ids:
            carried = s.get("/v1/jobs/" + jid).json()["document"]["calibration"]
            assert isinstance(carried, dict), carried
            assert carried["id"] == cid and carried["version"] == cal["version"], carried
            assert carried["surface"] == cal["fit"]["surface"], carried
        done = s.wait_jobs(ids, timeout_s=90)
        for jid in ids:
            assert done[jid]["state"] == "succeeded", done[jid]
            ls = s.get("/v1/jobs/%s/result" % jid).json()["level_settings"]
            assert ls["calibration_id"] == cid, ls

        # A trade study's rungs set their own level: the analytic rung carries the calibration,
        # a DEM rung has no analytic fill model to give it to.
        study = {"name": "calibrated trade (it)", "base": dict(base, fidelity="dem_coarse"),
                 "levels": ["analytic", "dem_coarse"]}
        r = s.post("/v1/trade-studies", study)
        assert r.status == 201, (r.status, r.body)
        tid = r.json()["id"]
        rungs = s.get("/v1/trade-studies/" + tid).json()["rungs"]
        by_level = {}
        for rung in rungs:
            doc = s.get("/v1/jobs/" + rung["job_id"]).json()["document"]
            by_level[doc["fidelity"]] = doc
        assert set(by_level) == {"analytic", "dem_coarse"}, by_level.keys()
        assert by_level["analytic"]["calibration"]["id"] == cid, by_level["analytic"]
        assert "calibration" not in by_level["dem_coarse"], by_level["dem_coarse"]
        # Two quick rungs may both have finished already (then the study is not cancellable).
        assert s.post("/v1/trade-studies/%s/cancel" % tid, {}).status in (200, 409)

        # Refusals name the base's field, as a job's name /calibration.
        unknown = dict(sweep, base=dict(base, calibration="c_0000000000000"))
        r = s.post("/v1/sweeps", unknown)
        assert r.status == 422 and problem_path(r) == "/base/calibration", (r.status, r.body)
        dem = dict(sweep, base=dict(base, fidelity="dem_coarse"))
        r = s.post("/v1/sweeps", dem)
        assert r.status == 422 and problem_path(r) == "/base/calibration", (r.status, r.body)
        disc = harness.example_document("horizontal_disc")
        disc["calibration"] = cid
        r = s.post("/v1/trade-studies", {"base": disc, "levels": ["analytic"]})
        assert r.status == 422 and problem_path(r) == "/base/calibration", (r.status, r.body)
        assert "pickup_finger" in r.body.decode(), r.body
        # Nothing of the refused requests was stored.
        assert len(s.get("/v1/sweeps").json()["items"]) == 1
        assert len(s.get("/v1/trade-studies").json()["items"]) == 1
    finally:
        s.cleanup()


if __name__ == "__main__":
    sys.exit(cases.run(sys.argv))
