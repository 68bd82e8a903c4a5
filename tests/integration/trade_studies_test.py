#!/usr/bin/python3
"""Trade studies end to end with real processes: the horizontal disc at the analytic level and
dem_coarse plus a two-rung dem_coarse time-step ladder, run by two local workers. The study
completes by itself when its last rung is done (the test reads it only through the list until
then), its analysis holds per rung the indices with intervals, the error against the reference
(dem_coarse here) with its interval and the DEM cost figures, a Pareto front per index and a
verdict for the ladder; the CSV trade table has one row per rung; cancel stops a running study.
Bounded: about 40 s of DEM on two cores."""

import csv
import io
import json
import os
import sys
import time

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import harness  # noqa: E402

cases = harness.Cases()
SPACINGS = int(os.environ.get("SOWSIM_TRADE_TEST_SPACINGS", "12"))


def disc_base():
    doc = harness.example_document("horizontal_disc")
    doc["scene"].pop("compensation", None)  # the DEM levels do not model it
    doc["scene"].setdefault("sample", {})["spacings_per_replicate"] = SPACINGS
    doc["replicates"] = 1
    doc["seed"] = 7
    doc["name"] = "disc trade it"
    return doc


def study_body():
    return {"name": "disc trade study (it)", "base": disc_base(),
            "levels": ["analytic", "dem_coarse"],
            "ladders": [{"setting": "time_step_fraction", "level": "dem_coarse", "values": [0.12, 0.18]}],
            "indices": ["qualified_pct", "multiple_pct", "miss_pct", "precision_iso_pct", "single_fill_pct"]}


def wait_listed_state(s, sid, timeout_s):
    """Polls the list (never the study itself) until the study leaves 'running'."""
    deadline = time.time() + timeout_s
    while time.time() < deadline:
        items = s.get("/v1/trade-studies?limit=50").json()["items"]
        mine = [x for x in items if x["id"] == sid]
        assert mine, items
        if mine[0]["state"] != "running":
            return mine[0]
        time.sleep(0.3)
    raise AssertionError("trade study %s still running after %ss" % (sid, timeout_s))


@cases.case
def small_disc_study_completes_with_its_trade_table():
    s = harness.Server(workers=2, lease_seconds=30).start()
    try:
        t0 = time.time()
        r = s.post("/v1/trade-studies", study_body())
        assert r.status == 201, (r.status, r.body)
        st = r.json()
        sid = st["id"]
        assert st["n_rungs"] == 4 and st["state"] == "running", st
        # A hang guard, not a speed claim (the machine may be loaded): speed is the benches' job.
        listed = wait_listed_state(s, sid, 150)
        wall = time.time() - t0
        assert listed["state"] == "completed", listed
        st = s.get("/v1/trade-studies/" + sid).json()
        a = st["analysis"]
        assert a is not None, st
        rungs = a["rungs"]
        assert [r["spec"]["kind"] for r in rungs] == ["level", "level", "ladder", "ladder"], rungs
        assert [r["spec"].get("value") for r in rungs[2:]] == [0.18, 0.12], "coarse to fine"
        assert a["reference"]["level"] == "dem_coarse" and a["reference"]["rung"] == 1, a["reference"]
        for row in rungs:
            assert row["status"] == "ok", (row["spec"], row.get("problem"))
            q = row["indices"]["qualified_pct"]
            assert 0 <= q["mean"] <= 100, q
            # A share's interval is the Wilson interval of its pooled spacing counts, inside 0..100.
            assert q["method"] == "wilson_pooled_counts", q
            # (a share of 0 or 100 % is its interval's own end)
            assert 0 <= q["ci95_low"] <= q["mean"] <= q["ci95_high"] <= 100, q
            assert q["ci95_low"] < q["ci95_high"], q
            assert q["n"] >= SPACINGS - 1, q
            e = row["error"]["qualified_pct"]
            ref_q = rungs[1]["indices"]["qualified_pct"]["mean"]
            assert abs(e["value"] - (q["mean"] - ref_q)) < 1e-9, (e, q, ref_q)
            assert row["cost"]["cost_s"] is not None and row["cost"]["cost_s"] >= 0, row["cost"]
        for row in rungs[1:]:
            c = row["cost"]
            assert c["cost_source"] == "cpu_s" and c["cpu_s"] > 0 and c["wall_s"] > 0, c
            assert c["particle_steps_per_s"] > 1e4, c
        assert rungs[0]["cost"]["cost_source"] == "wall_s", rungs[0]["cost"]
        assert rungs[0]["effective"] is None, "the analytic level runs no DEM"
        # Below the Hertz cap (0.19 T_R for this disc) the fractions set the time step.
        assert rungs[2]["effective"]["dt_s"] > rungs[3]["effective"]["dt_s"], (rungs[2]["effective"], rungs[3]["effective"])
        assert abs(rungs[3]["effective"]["dt_fraction_of_rayleigh"] - 0.12) < 1e-6, rungs[3]["effective"]
        for row in rungs[1:]:
            eff = row["effective"]
            assert eff["dt_s"] > 0 and eff["dt_fraction_of_rayleigh"] <= 0.35 + 1e-9, eff
            assert eff["shear_modulus_scale"] == 0.05, eff
        assert rungs[0]["cost"]["cost_s"] < rungs[1]["cost"]["cost_s"], "analytic is cheaper than DEM"
        # Each front starts at the cheapest rung, gets dearer and strictly closer, and ends at
        # the smallest error any rung has (the reference's 0 or a cheaper tie).
        for name, front in a["pareto"].items():
            pts = [(r["cost"]["cost_s"], r["error"][name]["abs"]) for r in rungs if r["error"][name]]
            if not pts:
                assert front == [], (name, front)
                continue
            on = [(rungs[i]["cost"]["cost_s"], rungs[i]["error"][name]["abs"]) for i in front]
            assert on[0][0] == min(p[0] for p in pts), (name, on, pts)
            assert on[-1][1] == min(p[1] for p in pts) == 0, (name, on, pts)
            assert all(a[0] <= b[0] and a[1] > b[1] for a, b in zip(on, on[1:])), (name, on)
        ladder = a["ladders"][0]
        assert ladder["setting"] == "time_step_fraction" and ladder["rungs"] == [2, 3], ladder
        assert ladder["verdict"] in ("converged", "not_converged", "inconclusive") and ladder["note"] is None, ladder
        assert ladder["per_index"]["qualified_pct"]["verdict"] != "undetermined", ladder
        # Rung jobs are ordinary jobs, named by their level and setting.
        job = s.get("/v1/jobs/" + rungs[3]["job_id"]).json()
        assert job["name"] == "disc trade study (it) | dem_coarse | time_step_fraction=0.12", job["name"]
        assert job["document"]["dem"]["time_step_fraction"] == 0.12, job["document"].get("dem")
        res = s.get("/v1/jobs/%s/result" % rungs[3]["job_id"]).json()
        assert "time_step_fraction" in res["level_settings"]["overridden_by_job"], res["level_settings"]

        r = s.get("/v1/trade-studies/%s?format=csv" % sid, validate=False)
        assert r.status == 200 and r.content_type == "text/csv", (r.status, r.content_type)
        rows = list(csv.DictReader(io.StringIO(r.body.decode())))
        assert len(rows) == 4, rows
        assert rows[1]["is_reference"] == "true" and rows[1]["level"] == "dem_coarse", rows[1]
        assert float(rows[3]["value"]) == 0.12 and rows[3]["setting"] == "time_step_fraction", rows[3]
        assert abs(float(rows[0]["qualified_pct"]) - rungs[0]["indices"]["qualified_pct"]["mean"]) < 1e-4
        print("  study of 4 rungs completed in %.1f s wall; ladder %s%s" % (
            wall, ladder["verdict"], " (%s)" % ladder["note"] if ladder["note"] else ""))
        for row in rungs[1:]:
            print("  %s: dt %.3g s = %.3g T_R (%s)" % (row["spec"].get("value", "level"), row["effective"]["dt_s"],
                  row["effective"]["dt_fraction_of_rayleigh"], row["effective"]["dt_limited_by"]))
        for row in rungs:
            q = row["indices"]["qualified_pct"]
            e = row["error"]["qualified_pct"]
            print("  %-40s cost %8.3f s (%s)  qualified %6.2f [%6.2f, %6.2f]  error %+6.2f [%s]" % (
                row["spec"].get("level") + (" %s=%s" % (row["spec"]["setting"], row["spec"]["value"])
                                            if row["spec"]["kind"] == "ladder" else ""),
                row["cost"]["cost_s"], row["cost"]["cost_source"], q["mean"], q["ci95_low"],
                q["ci95_high"], e["value"],
                "%.2f, %.2f" % (e["ci95_low"], e["ci95_high"]) if e["ci95_low"] is not None else "-"))
    finally:
        s.cleanup()


@cases.case
def bad_study_is_refused_and_cancel_stops_a_running_one():
    s = harness.Server(workers=0, lease_seconds=30).start()
    try:
        bad = study_body()
        bad["ladders"][0]["level"] = "analytic"
        r = s.post("/v1/trade-studies", bad)
        assert r.status == 422 and r.json()["errors"][0]["path"] == "/ladders/0/level", (r.status, r.body)
        assert s.count_jobs() == 0
        r = s.post("/v1/trade-studies", study_body())
        assert r.status == 201, (r.status, r.body)
        sid = r.json()["id"]
        r = s.post("/v1/trade-studies/%s/cancel" % sid, {})
        assert r.status == 200 and r.json()["state"] == "cancelled", (r.status, r.body)
        assert r.json()["progress"]["by_state"]["cancelled"] == 4, r.json()["progress"]
        r = s.post("/v1/trade-studies/%s/cancel" % sid, {})
        assert r.status == 409, (r.status, r.body)
        assert s.get("/v1/trade-studies/t_0000000000000").status == 404
    finally:
        s.cleanup()


@cases.case
def a_cancelled_study_keeps_the_analysis_of_its_finished_rungs():
    """One worker runs the rungs one at a time; the user cancels the study while a DEM rung
    runs. Once that rung has ended (the worker hears of the cancel within a round trip) the study
    stays cancelled and holds the analysis of the rungs that finished, marked partial and naming
    the cancelled ones; its CSV trade table is served."""
    s = harness.Server(workers=1, lease_seconds=30, extra_args=("--worker-max-jobs", "1")).start()
    try:
        r = s.post("/v1/trade-studies", study_body())
        assert r.status == 201, (r.status, r.body)
        sid = r.json()["id"]
        deadline = time.time() + 60
        while True:
            st = s.get("/v1/trade-studies/" + sid).json()
            now = [x["state"] for x in st["rungs"]]
            if now[0] == "succeeded" and now[1] == "running":  # the dem_coarse rung runs
                break
            assert st["state"] == "running" and time.time() < deadline, st
            time.sleep(0.1)
        r = s.post("/v1/trade-studies/%s/cancel" % sid, {})
        assert r.status == 200 and r.json()["state"] == "cancelled", (r.status, r.body)
        deadline = time.time() + 30
        while True:
            st = s.get("/v1/trade-studies/" + sid).json()
            if st["progress"]["terminal"] == st["n_rungs"] and st["analysis"] is not None:
                break
            assert time.time() < deadline, "no analysis %.0f s after the cancel: %s" % (30, st)
            time.sleep(0.2)
        assert st["state"] == "cancelled" and st["analysis_error"] is None, st
        a = st["analysis"]
        states = {x["rung"]: x["state"] for x in st["rungs"]}
        cancelled = sorted(k for k, v in states.items() if v == "cancelled")
        finished = sorted(k for k, v in states.items() if v == "succeeded")
        assert cancelled and finished and 0 in finished, states
        assert 2 in cancelled and 3 in cancelled, "the queued ladder rungs were cancelled: %s" % states
        p = a["partial"]
        assert p["study_cancelled"] is True and p["cancelled_rungs"] == cancelled, (p, states)
        assert len(p["cancelled"]) == len(cancelled) and ("%d of 4 rungs that finished" % len(finished)) in p["note"], p
        for row in a["rungs"]:
            if row["rung"] in finished:
                assert row["status"] == "ok" and row["indices"]["qualified_pct"]["ci95_low"] is not None, row
            else:
                assert row["status"] == "cancelled" and row["error"]["qualified_pct"] is None, row
        want = "dem_coarse" if 1 in finished else "analytic"
        assert a["reference"]["level"] == want, (a["reference"], states)
        assert a["ladders"][0]["rungs_cancelled"] == [2, 3], a["ladders"][0]
        r = s.get("/v1/trade-studies/%s?format=csv" % sid, validate=False)
        assert r.status == 200 and len(list(csv.DictReader(io.StringIO(r.body.decode())))) == 4, (r.status, r.body)
        print("  cancelled with rungs %s finished, %s cancelled: %s" % (finished, cancelled, p["note"]))
    finally:
        s.cleanup()


@cases.case
def a_rung_cancelled_on_its_own_settles_the_study():
    """The study's analysis is stored by whatever ends its last rung, here the user's cancel of
    that rung's job (no worker ever reports it)."""
    s = harness.Server(workers=0, lease_seconds=30).start()
    try:
        body = study_body()
        body["levels"], body["ladders"] = ["analytic"], []
        r = s.post("/v1/trade-studies", body)
        assert r.status == 201, (r.status, r.body)
        sid = r.json()["id"]
        rungs = s.get("/v1/trade-studies/" + sid).json()["rungs"]
        assert len(rungs) == 1, rungs
        r = s.post("/v1/jobs/%s/cancel" % rungs[0]["job_id"], {})
        assert r.status == 200, (r.status, r.body)
        listed = wait_listed_state(s, sid, 5)
        assert listed["state"] != "cancelled", listed  # the study itself was not cancelled
        study = s.get("/v1/trade-studies/" + sid).json()
        assert study["analysis"] is not None or study["analysis_error"] is not None, study
    finally:
        s.cleanup()


if __name__ == "__main__":
    sys.exit(cases.run(sys.argv))
