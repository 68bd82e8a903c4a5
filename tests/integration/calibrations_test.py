#!/usr/bin/python3
"""Calibrations end to end with real processes: a small pickup-finger dem_coarse design (2^2
plus a centre point over splint length and planter speed, one held-back point) queued as ordinary
jobs, run by two local workers, fitted by the server when its last run ends (read only through
the list until then), stored versioned with the job ids it came from and its held-back error
against DEM with intervals; an analytic job that names it gets the coefficients carried in its
canonical document and its result names the calibration (id, version, level, source); the
calibrated analytic fill follows the DEM's trend over the splint length; refusals name the field;
cancel stops a running calibration. Bounded: six pickup dem_coarse jobs of 30 spacings (~0.3 s
CPU each on the quiet machine)."""

import math
import os
import sys
import time

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import harness  # noqa: E402

cases = harness.Cases()
SPACINGS = int(os.environ.get("SOWSIM_CALIBRATION_TEST_SPACINGS", "60"))
SPLINT = "/scene/geometry/splint_length_mm"
SPEED = "/scene/operating/planter_speed_kmh"


def pickup_base():
    doc = harness.example_document("pickup_finger")
    doc["scene"].setdefault("sample", {})["spacings_per_replicate"] = SPACINGS
    doc["scene"].setdefault("geometry", {})["clearing_shift_mm"] = 5.0
    doc["seed"] = 5
    doc["name"] = "pickup calibration it"
    doc.pop("fidelity", None)
    doc.pop("replicates", None)
    return doc


def calibration_body():
    return {"name": "pickup calibration (it)", "base": pickup_base(),
            "factors": [{"name": "splint", "pointer": SPLINT, "low": 62, "high": 82},
                        {"name": "speed", "pointer": SPEED, "low": 4.6, "high": 7.4}],
            "design": {"type": "full_factorial_2", "center_points": 1},
            "held_back": [{SPLINT: 70, SPEED: 5.5}]}


def wait_listed_state(s, cid, timeout_s):
    deadline = time.time() + timeout_s
    while time.time() < deadline:
        items = s.get("/v1/calibrations?limit=50").json()["items"]
        mine = [x for x in items if x["id"] == cid]
        assert mine, items
        if mine[0]["state"] != "running":
            return mine[0]
        time.sleep(0.3)
    raise AssertionError("calibration %s still running after %ss" % (cid, timeout_s))


def analytic_job(s, calibration, splint=72.0):
    doc = pickup_base()
    doc["fidelity"] = "analytic"
    doc["replicates"] = 2
    doc["scene"]["geometry"]["splint_length_mm"] = splint
    doc["scene"]["sample"]["spacings_per_replicate"] = 250
    if calibration is not None:
        doc["calibration"] = calibration
    r = s.submit(doc)
    assert r.status == 201, (r.status, r.body)
    job = r.json()
    done = s.wait_jobs([job["id"]], timeout_s=60)
    assert done[job["id"]]["state"] == "succeeded", done
    res = s.get("/v1/jobs/%s/result" % job["id"])
    assert res.status == 200, (res.status, res.body)
    return job, res.json()


@cases.case
def fit_store_use_and_name():
    s = harness.Server(workers=2, lease_seconds=30).start()
    try:
        t0 = time.time()
        r = s.post("/v1/calibrations", calibration_body())
        assert r.status == 201, (r.status, r.body)
        cal = r.json()
        cid = cal["id"]
        assert cal["state"] == "running" and cal["n_runs"] == 6 and cal["device"] == "pickup_finger", cal
        assert cal["version"] == 1, cal
        assert cal["spec"]["level"] == "dem_coarse" and cal["spec"]["replicates"] == 1, cal["spec"]
        runs = s.get("/v1/calibrations/" + cid).json()["runs"]
        assert [x["spec"]["role"] for x in runs] == ["fit"] * 5 + ["held_back"], runs
        # Each run is an ordinary DEM job, named by its factor values.
        job = s.get("/v1/jobs/" + runs[0]["job_id"]).json()
        assert job["document"]["fidelity"] == "dem_coarse", job["document"]
        assert "splint_length_mm" in job["name"], job["name"]

        listed = wait_listed_state(s, cid, 150)
        print("  calibration of %d DEM jobs completed in %.1f s" % (len(runs), time.time() - t0))
        assert listed["state"] == "completed", s.get("/v1/calibrations/" + cid).json()
        assert listed["held_back_summary"]["points"] == 1, listed
        cal = s.get("/v1/calibrations/" + cid).json()
        fit = cal["fit"]
        assert fit["id"] == cid and fit["version"] == 1 and fit["level"] == "dem_coarse", fit
        assert sorted(fit["jobs"]) == sorted(x["job_id"] for x in runs), (fit["jobs"], runs)
        params = {p["name"]: p for p in fit["surface"]["parameters"]}
        assert set(params) == {"capture_rate_1_s", "extra_entry_share", "clear_coeff"}, params
        for p in params.values():
            assert len(p["log_slopes"]) == 2 and len(p["standard_errors"]) == 3, p
        assert [f["pointer"] for f in fit["surface"]["factors"]] == [SPLINT, SPEED], fit["surface"]
        assert fit["surface"]["factors"][0]["centre"] == 72 and fit["surface"]["factors"][0]["half_range"] == 10
        assert len(fit["fit"]["points"]) == 5 and fit["fit"]["degrees_of_freedom"] == 10 - 9, fit["fit"]
        for p in fit["fit"]["points"]:
            d = p["dem"]
            assert d["cells"] > 10, p
            total = d["empty_pct"]["value"] + d["single_pct"]["value"] + d["multiple_pct"]["value"]
            assert abs(total - 100) < 1e-6, p
            a = p["analytic"]
            assert abs(a["empty_pct"] + a["single_pct"] + a["multiple_pct"] - 100) < 1e-6, a
        held = fit["held_back"][0]
        assert held["factors"] == {SPLINT: 70, SPEED: 5.5}, held
        for rate in ("empty_pct", "single_pct", "multiple_pct"):
            e, a, d = held["error"][rate], held["analytic"][rate], held["dem"][rate]
            assert abs(e["value"] - (a["value"] - d["value"])) < 1e-9, (rate, held)
            assert e["ci95_low"] < e["value"] < e["ci95_high"], (rate, e)
            assert d["ci95_low"] <= d["value"] <= d["ci95_high"], (rate, d)

        # Use it: the server carries the coefficients in the canonical document; the result names it.
        job, res = analytic_job(s, cid)
        carried = job["document"]["calibration"]
        assert carried["id"] == cid and carried["version"] == 1, carried
        assert carried["surface"] == fit["surface"], carried
        ls = res["level_settings"]
        assert ls["calibration_id"] == cid and ls["calibration_version"] == 1, ls
        assert ls["calibration_level"] == "dem_coarse", ls
        assert "POST /v1/calibrations" in ls["calibration_source"], ls
        assert ls["calibration_factors"] == SPLINT + ", " + SPEED, ls
        basis = {a["name"]: a["basis"] for a in res["assumptions"]}
        assert ("calibration %s v1" % cid) in basis["/scene/fill/capture_rate_1_s"], basis
        # The same job without a calibration runs the scene's own fill block and says so.
        _, plain = analytic_job(s, "none")
        assert plain["level_settings"]["calibration_id"] == "none", plain["level_settings"]
        assert plain["metrics"]["multiple_fill_pct"] != res["metrics"]["multiple_fill_pct"], (plain["metrics"], res["metrics"])

        # The splint length moves the calibrated analytic multiples, and as far as the DEM does
        # within the DEM's own 95 % uncertainty (the design points' intervals, combined for the
        # mean of each end and their difference); where the DEM's rise is resolved, the same way.
        # A fixed threshold on the DEM's rise was not resolved by these few cells: +4.0 to +4.5
        # points against a difference interval of about +-10.
        ends = {62: [], 82: []}
        for p in fit["fit"]["points"]:
            if p["factors"][SPLINT] in (62, 82):
                ends[int(p["factors"][SPLINT])].append(p["dem"]["multiple_pct"])

        def mean_and_half_width(rates):
            mean = sum(r["value"] for r in rates) / len(rates)
            half = math.sqrt(sum(((r["ci95_high"] - r["ci95_low"]) / 2) ** 2 for r in rates)) / len(rates)
            return mean, half

        (m62, h62), (m82, h82) = mean_and_half_width(ends[62]), mean_and_half_width(ends[82])
        dem_trend, dem_half = m82 - m62, math.hypot(h62, h82)
        _, short = analytic_job(s, cid, splint=62)
        _, long_ = analytic_job(s, cid, splint=82)
        analytic_trend = long_["metrics"]["multiple_fill_pct"] - short["metrics"]["multiple_fill_pct"]
        print("  splint 62 -> 82 mm: DEM multiple fill %+.1f +- %.1f points, calibrated analytic %+.1f"
              % (dem_trend, dem_half, analytic_trend))
        assert abs(analytic_trend) > 0.5, (dem_trend, analytic_trend)
        assert abs(analytic_trend - dem_trend) <= dem_half, (dem_trend, dem_half, analytic_trend)
        if abs(dem_trend) > dem_half:
            assert analytic_trend * dem_trend > 0, (dem_trend, analytic_trend)

        # Refusals name the field.
        bad = pickup_base()
        bad["calibration"] = "c_0000000000000"
        r = s.submit(bad)
        assert r.status == 422 and r.json()["errors"][0]["path"] == "/calibration", (r.status, r.body)
        dem_job = pickup_base()
        dem_job["fidelity"] = "dem_coarse"
        dem_job["calibration"] = cid
        r = s.submit(dem_job)
        assert r.status == 422 and r.json()["errors"][0]["path"] == "/calibration", (r.status, r.body)
        disc = harness.example_document("horizontal_disc")
        disc["calibration"] = cid
        r = s.submit(disc)
        assert r.status == 422 and "pickup_finger" in r.body.decode(), (r.status, r.body)

        # A second calibration of the device is version 2 (constant surface over a two-level design).
        body = calibration_body()
        body["factors"] = body["factors"][:1]
        body["design"] = {"type": "full_factorial_2"}
        body["terms"] = "constant"
        body["held_back"] = []
        r = s.post("/v1/calibrations", body)
        assert r.status == 201, (r.status, r.body)
        second = r.json()
        assert second["version"] == 2 and second["n_runs"] == 2, second
        assert wait_listed_state(s, second["id"], 60)["state"] == "completed"
        fit2 = s.get("/v1/calibrations/" + second["id"]).json()["fit"]
        assert all(p["log_slopes"] == [] for p in fit2["surface"]["parameters"]), fit2["surface"]
        assert s.get("/v1/calibrations?device=pickup_finger").json()["items"][0]["id"] == second["id"]
        assert s.get("/v1/calibrations?device=cell_wheel").json()["items"] == []
    finally:
        s.cleanup()


@cases.case
def refusals_and_cancel():
    s = harness.Server(workers=0, lease_seconds=30).start()
    try:
        body = calibration_body()
        spoon = harness.example_document("finger_spoon")
        body["base"] = spoon
        r = s.post("/v1/calibrations", body)
        assert r.status == 422, (r.status, r.body)
        assert r.json()["errors"][0]["path"] == "/base/scene/device", r.body
        body = calibration_body()
        body["held_back"] = [{"/scene/geometry/splint_width_mm": 30}]
        r = s.post("/v1/calibrations", body)
        assert r.status == 422, (r.status, r.body)
        assert r.json()["errors"][0]["path"] == "/held_back/0//scene/geometry/splint_width_mm", r.body
        body = calibration_body()
        body["level"] = "analytic"
        r = s.post("/v1/calibrations", body)
        assert r.status == 422 and r.json()["errors"][0]["path"] == "/level", (r.status, r.body)
        body = calibration_body()
        body["factors"][0]["high"] = 62  # no range to fit over
        r = s.post("/v1/calibrations", body)
        assert r.status == 422, (r.status, r.body)
        assert r.json()["errors"][0]["path"].startswith("/factors/0"), r.body
        body = calibration_body()
        body["surprise"] = 1
        r = s.post("/v1/calibrations", body)
        assert r.status in (400, 422) and r.json()["errors"][0]["path"] == "/surprise", (r.status, r.body)
        # No fit yet: a job cannot use it; cancel stops every run.
        r = s.post("/v1/calibrations", calibration_body())
        assert r.status == 201, (r.status, r.body)
        cid = r.json()["id"]
        doc = pickup_base()
        doc["calibration"] = cid
        r = s.submit(doc)
        assert r.status == 422 and "running" in r.body.decode(), (r.status, r.body)
        r = s.post("/v1/calibrations/%s/cancel" % cid, {})
        assert r.status == 200 and r.json()["state"] == "cancelled", (r.status, r.body)
        runs = s.get("/v1/calibrations/" + cid).json()["runs"]
        assert all(x["state"] == "cancelled" for x in runs), runs
        assert s.post("/v1/calibrations/%s/cancel" % cid, {}).status == 409
        assert s.get("/v1/calibrations/c_0000000000000").status == 404
    finally:
        s.cleanup()


if __name__ == "__main__":
    sys.exit(cases.run(sys.argv))
