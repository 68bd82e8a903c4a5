// Designed sweeps, analyses and schedules over real HTTP, with the real scene and doe modules:
// a rotatable CCD whose "simulated" responses are a known quadratic must come back as exactly
// that quadratic; schedules fire on the fake clock with overlap skipping and one catch-up.
#include "live_server.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <thread>

using namespace sowsim;
using namespace sowsim::test;
using nlohmann::json;

namespace {

json example(const char* name) {
    std::ifstream in(std::string(SOWSIM_SERVER_SOURCE_DIR) + "/schemas/examples/" + name);
    return json::parse(in);
}

api::Bridges test_bridges() {
    api::Bridges b = app::sim_core_bridges();
    b.validate_result = nullptr; // the fake worker below posts metrics only
    return b;
}

bool have_sweeps(LiveServer& s) {
    const auto& b = s.service->context().bridges;
    return b.validate_job && b.expand_design && b.analyze_sweep;
}

json ccd_request() {
    json base = example("finger_spoon_maize.json");
    base["replicates"] = 1;
    base["scene"]["sample"]["spacings_per_replicate"] = 50;
    return {{"name", "finger spoon CCD"},
            {"base", base},
            // The study's actual levels at -alpha and +alpha: 15..45 r/min, 0..24 mm.
            {"factors",
             {{{"name", "speed"},
               {"pointer", "/scene/operating/meter_speed_rpm"},
               {"low", 15.0},
               {"high", 45.0}},
              {{"name", "adjust"},
               {"pointer", "/scene/operating/arc_arm_adjustment_mm"},
               {"low", 0.0},
               {"high", 24.0}}}},
            {"design",
             {{"type", "ccd"},
              {"variant", "rotatable"},
              {"limits", "axial"},
              {"center_points", 3},
              {"randomize", false}}},
            {"responses", {"qualified_pct"}},
            {"model", "quadratic"},
            {"goals", {{{"name", "qualified_pct"}, {"goal", "maximize"}}}},
            {"verification", {{"replicates", 2}}}};
}

// The published qualified-index surface of the maize study (doe.md), in coded units.
double surface(double x1, double x2) {
    return 88.93 - 2.69 * x1 + 0.41 * x2 + 0.31 * x1 * x1 - 1.62 * x2 * x2 - 0.27 * x1 * x2;
}

httplib::Result post(httplib::Client& c, const char* path, const json& body,
                     const std::string& token = kClientToken, const std::string& key = "") {
    auto h = LiveServer::bearer(token);
    if (!key.empty())
        h.emplace("Idempotency-Key", key);
    return c.Post(path, h, body.dump(), "application/json");
}

// The surface evaluated at a leased run's factor values (the CCD's coded box: 30 +- 15/alpha
// r/min, 12 +- 12/alpha mm).
double surface_at(const json& document) {
    const double speed = document["scene"]["operating"]["meter_speed_rpm"];
    const double adjust = document["scene"]["operating"]["arc_arm_adjustment_mm"];
    const double alpha = std::sqrt(2.0); // rotatable, k = 2: (2^k)^(1/4)
    return surface((speed - 30.0) / (15.0 / alpha), (adjust - 12.0) / (12.0 / alpha));
}

json lease_all(httplib::Client& c) {
    return body_json(post(c, "/v1/workers/lease", {{"worker_id", "fake"}, {"max_jobs", 64}},
                          kWorkerToken))["jobs"];
}

void complete_leased(httplib::Client& c, const json& j) {
    httplib::MultipartFormDataItems items = {
        {"job_id", j["id"], "", ""},
        {"attempt", std::to_string(j["attempt"].get<int>()), "", ""},
        {"worker_id", "fake", "", ""},
        {"lease_token", j["lease_token"], "", ""},
        {"result", json{{"metrics", {{"qualified_pct", surface_at(j["document"])}}}}.dump(),
         "r.json", "application/json"}};
    auto up = c.Post("/v1/workers/complete", LiveServer::bearer(kWorkerToken), items);
    EXPECT_EQ(up->status, 200) << up->body;
}

// Leases everything queued and completes it with the surface evaluated at the run's factors.
int run_all(httplib::Client& c) {
    int done = 0;
    for (json jobs = lease_all(c); !jobs.empty(); jobs = lease_all(c))
        for (const auto& j : jobs) {
            complete_leased(c, j);
            ++done;
        }
    return done;
}

// The same through the store alone, as if the runs had ended while no server was running: no
// job-end hook sees them.
int run_all_behind_the_server(db::Store& store) {
    int done = 0;
    for (;;) {
        db::LeaseRequest req;
        req.worker_id = "offline";
        req.max_jobs = 64;
        auto leased = store.lease_jobs(req);
        EXPECT_TRUE(leased.ok());
        if (!leased || leased->empty())
            return done;
        for (const auto& j : *leased) {
            db::Completion done_run;
            done_run.job_id = j.id;
            done_run.attempt = j.attempt;
            done_run.worker_id = req.worker_id;
            done_run.lease_token = j.lease_token;
            const double q = surface_at(json::parse(j.document));
            done_run.result_json = json{{"metrics", {{"qualified_pct", q}}}}.dump();
            done_run.metrics = {{"qualified_pct", q}};
            auto r = store.complete_job(done_run, [] { return Result<std::string>(""); });
            EXPECT_TRUE(r.ok() && r->outcome == db::CompleteOutcome::recorded);
            ++done;
        }
    }
}

TEST(Sweeps, CcdSweepRecoversTheSurfaceAndQueuesVerification) {
    LiveServer s(test_bridges());
    if (!have_sweeps(s))
        GTEST_SKIP() << "scene/doe modules not in this build";
    auto c = s.client();
    auto r = post(c, "/v1/sweeps", ccd_request(), kClientToken, "sweep-1");
    ASSERT_EQ(r->status, 201) << r->body;
    const json sweep = body_json(r);
    const std::string id = sweep["id"];
    EXPECT_EQ(sweep["n_runs"], 11); // 4 factorial + 4 axial + 3 centre
    EXPECT_EQ(sweep["state"], "running");
    EXPECT_EQ(body_json(c.Get(("/v1/jobs?sweep_id=" + id + "&limit=100").c_str()))["items"].size(),
              11u);
    auto again = post(c, "/v1/sweeps", ccd_request(), kClientToken, "sweep-1");
    ASSERT_EQ(again->status, 200);
    EXPECT_EQ(body_json(again)["id"], id);
    EXPECT_EQ(body_json(c.Get(("/v1/jobs?sweep_id=" + id + "&limit=100").c_str()))["items"].size(),
              11u);
    auto no_analysis = c.Get(("/v1/sweeps/" + id + "/analysis").c_str());
    EXPECT_EQ(no_analysis->status, 404);

    // 11 design runs, then the verification job queued as the 11th completed (no GET between).
    EXPECT_EQ(run_all(c), 12);
    auto done = c.Get(("/v1/sweeps/" + id).c_str());
    ASSERT_EQ(done->status, 200);
    const json d = body_json(done);
    EXPECT_EQ(d["state"], "completed") << d.dump().substr(0, 400);
    EXPECT_EQ(d["progress"]["terminal"], 11);
    EXPECT_EQ(d["failed_runs"].size(), 0u);
    const json coef = d["analysis"]["responses"]["qualified_pct"]["coefficients"];
    EXPECT_NEAR(coef["intercept"].get<double>(), 88.93, 1e-6);
    EXPECT_NEAR(coef["speed"].get<double>(), -2.69, 1e-6);
    EXPECT_NEAR(coef["adjust"].get<double>(), 0.41, 1e-6);
    EXPECT_NEAR(coef["speed^2"].get<double>(), 0.31, 1e-6);
    EXPECT_NEAR(coef["adjust^2"].get<double>(), -1.62, 1e-6);
    EXPECT_NEAR(coef["speed*adjust"].get<double>(), -0.27, 1e-6);
    ASSERT_TRUE(d["verification_job_id"].is_string());
    auto v = body_json(c.Get(("/v1/jobs/" + d["verification_job_id"].get<std::string>()).c_str()));
    EXPECT_EQ(v["document"]["replicates"], 2);
    EXPECT_EQ(v["sweep_id"], id);
    // The surface's maximum on the coded box lies at low speed: the verification run is there.
    EXPECT_LT(v["document"]["scene"]["operating"]["meter_speed_rpm"].get<double>(), 30.0);

    auto runs_csv = c.Get(("/v1/sweeps/" + id + "/runs?format=csv").c_str());
    ASSERT_EQ(runs_csv->status, 200);
    EXPECT_EQ(runs_csv->body.substr(0, runs_csv->body.find("\r\n")),
              "run,std_order,point_type,job_id,state,coded.speed,coded.adjust,actual.speed,actual."
              "adjust,qualified_pct");
    auto analysis_csv = c.Get(("/v1/sweeps/" + id + "/analysis?format=csv").c_str());
    ASSERT_EQ(analysis_csv->status, 200);
    EXPECT_NE(analysis_csv->body.find("qualified_pct,speed,-2.69"), std::string::npos)
        << analysis_csv->body;
    auto listed = body_json(c.Get("/v1/sweeps"));
    ASSERT_EQ(listed["items"].size(), 1u);
    EXPECT_EQ(listed["items"][0]["state"], "completed");
}

TEST(Sweeps, TheLastRunEndingFinishesTheSweepWithNoRead) {
    LiveServer s(test_bridges());
    if (!have_sweeps(s))
        GTEST_SKIP() << "scene/doe modules not in this build";
    auto c = s.client();
    const std::string id = body_json(post(c, "/v1/sweeps", ccd_request()))["id"];
    const json jobs = lease_all(c);
    ASSERT_EQ(jobs.size(), 11u);
    for (size_t i = 0; i + 1 < jobs.size(); ++i)
        complete_leased(c, jobs[i]);
    EXPECT_EQ(s.store().get_sweep(id)->state, "running");
    // The last run is cancelled while it runs: it ends at its worker's next heartbeat, and
    // that beat is what finishes the sweep. No GET of the sweep is made before the checks.
    const json& last = jobs[10];
    ASSERT_EQ(
        post(c, ("/v1/jobs/" + last["id"].get<std::string>() + "/cancel").c_str(), json::object())
            ->status,
        200);
    EXPECT_EQ(s.store().get_sweep(id)->state, "running");
    auto beat = post(c, "/v1/workers/heartbeat",
                     {{"worker_id", "fake"},
                      {"jobs",
                       {{{"id", last["id"]},
                         {"attempt", last["attempt"]},
                         {"lease_token", last["lease_token"]}}}}},
                     kWorkerToken);
    ASSERT_EQ(body_json(beat)["jobs"][0]["action"], "cancel") << beat->body;
    const auto sweep = s.store().get_sweep(id);
    ASSERT_TRUE(sweep.ok());
    EXPECT_EQ(sweep->state, "completed");
    ASSERT_TRUE(sweep->analysis_json.has_value());
    // Ten exact points of the quadratic (one axial point missing) still give it exactly.
    const json coef =
        json::parse(*sweep->analysis_json)["responses"]["qualified_pct"]["coefficients"];
    EXPECT_NEAR(coef["intercept"].get<double>(), 88.93, 1e-6);
    EXPECT_NEAR(coef["speed*adjust"].get<double>(), -0.27, 1e-6);
    ASSERT_TRUE(sweep->verification_job_id.has_value());
    EXPECT_EQ(s.store().get_job(*sweep->verification_job_id)->state, db::JobState::queued);
}

TEST(Sweeps, AReadChangesNothingAndARestartSettlesRunsThatEndedWhileDown) {
    TempDir shared;
    const auto same_data = [&](app::Options& o) { o.data_dir = (shared.path / "data").string(); };
    std::string id;
    {
        LiveServer s(test_bridges(), same_data);
        if (!have_sweeps(s))
            GTEST_SKIP() << "scene/doe modules not in this build";
        auto c = s.client();
        id = body_json(post(c, "/v1/sweeps", ccd_request()))["id"];
        EXPECT_EQ(run_all_behind_the_server(s.store()), 11);
        const auto before = s.store().get_sweep(id);
        ASSERT_TRUE(before.ok());
        // Every run is terminal, but reading the sweep and its analysis must not finish it.
        s.clock.advance(5000);
        const json got = body_json(c.Get(("/v1/sweeps/" + id).c_str()));
        EXPECT_EQ(got["state"], "running");
        EXPECT_EQ(got["progress"]["terminal"], 11);
        EXPECT_EQ(c.Get(("/v1/sweeps/" + id + "/analysis").c_str())->status, 404);
        const auto after = s.store().get_sweep(id);
        ASSERT_TRUE(after.ok());
        EXPECT_EQ(after->state, "running");
        EXPECT_FALSE(after->analysis_json.has_value());
        EXPECT_FALSE(after->verification_job_id.has_value());
        EXPECT_EQ(after->updated_at, before->updated_at);
        db::JobQuery q;
        q.sweep_id = id;
        EXPECT_EQ(s.store().list_jobs(q)->items.size(), 11u);
    }
    // The next server settles what ended while it was away, before anyone asks.
    LiveServer again(test_bridges(), same_data);
    const auto sweep = again.store().get_sweep(id);
    ASSERT_TRUE(sweep.ok());
    EXPECT_EQ(sweep->state, "completed");
    ASSERT_TRUE(sweep->analysis_json.has_value());
    const json coef =
        json::parse(*sweep->analysis_json)["responses"]["qualified_pct"]["coefficients"];
    EXPECT_NEAR(coef["intercept"].get<double>(), 88.93, 1e-6);
    EXPECT_NEAR(coef["speed"].get<double>(), -2.69, 1e-6);
    EXPECT_TRUE(sweep->verification_job_id.has_value());
}

TEST(Sweeps, BadSweepsNameTheFieldAndCreateNothing) {
    LiveServer s(test_bridges());
    if (!have_sweeps(s))
        GTEST_SKIP() << "scene/doe modules not in this build";
    auto c = s.client();
    json bad_pointer = ccd_request();
    bad_pointer["factors"][0]["pointer"] = "/scene/operating/warp_factor";
    auto r = post(c, "/v1/sweeps", bad_pointer);
    EXPECT_EQ(r->status, 422) << r->body;
    EXPECT_NE(r->body.find("warp_factor"), std::string::npos) << r->body;
    json negative = ccd_request();
    negative["factors"][0]["low"] = -50; // axial points below zero speed: the scene check refuses
    negative["factors"][0]["high"] = -10;
    auto n = post(c, "/v1/sweeps", negative);
    EXPECT_EQ(n->status, 422) << n->body;
    EXPECT_NE(n->body.find("/base/scene/operating/meter_speed_rpm"), std::string::npos) << n->body;
    json unknown = ccd_request();
    unknown["colour"] = 1;
    auto u = post(c, "/v1/sweeps", unknown);
    EXPECT_EQ(u->status, 422);
    EXPECT_EQ(body_json(u)["errors"][0]["path"], "/colour");
    EXPECT_EQ(body_json(c.Get("/v1/sweeps"))["items"].size(), 0u);
    EXPECT_EQ(s.store().list_jobs({})->items.size(), 0u);
}

TEST(Sweeps, CancelStopsEveryRun) {
    LiveServer s(test_bridges());
    if (!have_sweeps(s))
        GTEST_SKIP() << "scene/doe modules not in this build";
    auto c = s.client();
    const json sweep = body_json(post(c, "/v1/sweeps", ccd_request()));
    const std::string id = sweep["id"];
    post(c, "/v1/workers/lease", {{"worker_id", "w"}, {"max_jobs", 2}}, kWorkerToken);
    auto r = post(c, ("/v1/sweeps/" + id + "/cancel").c_str(), json::object());
    ASSERT_EQ(r->status, 200) << r->body;
    EXPECT_EQ(body_json(r)["state"], "cancelled");
    const json jobs =
        body_json(c.Get(("/v1/jobs?sweep_id=" + id + "&state=cancelled&limit=100").c_str()));
    EXPECT_EQ(jobs["items"].size(), 9u); // the two leased ones end at their next heartbeat
    EXPECT_EQ(post(c, ("/v1/sweeps/" + id + "/cancel").c_str(), json::object())->status, 409);
}

TEST(Analyses, TableAnalysisReproducesThePublishedFit) {
    LiveServer s(test_bridges());
    if (!s.service->context().bridges.analyze_table)
        GTEST_SKIP() << "doe module not in this build";
    auto c = s.client();
    // doe.md's maize table (S only).
    const double a = 1.414;
    const std::vector<std::array<double, 3>> rows = {
        {-1, -1, 88.98}, {1, -1, 85.78}, {-1, 1, 90.79}, {1, 1, 86.50},
        {-a, 0, 94.12},  {a, 0, 84.21},  {0, -a, 85.04}, {0, a, 85.56},
        {0, 0, 88.81},   {0, 0, 89.02},  {0, 0, 87.23},  {0, 0, 88.38},
        {0, 0, 89.18},   {0, 0, 87.48},  {0, 0, 90.39},  {0, 0, 90.98}};
    json runs = json::array();
    for (const auto& r : rows)
        runs.push_back({{"A", r[0]}, {"B", r[1]}, {"S", r[2]}});
    auto r =
        post(c, "/v1/analyses", {{"factors", {"A", "B"}}, {"runs", runs}, {"responses", {"S"}}});
    ASSERT_EQ(r->status, 200) << r->body;
    const json coef = body_json(r)["responses"]["S"]["coefficients"];
    EXPECT_NEAR(coef["intercept"].get<double>(), 88.93, 0.005);
    EXPECT_NEAR(coef["A"].get<double>(), -2.69, 0.005);
    EXPECT_NEAR(coef["B^2"].get<double>(), -1.62, 0.005);
    auto bad = post(c, "/v1/analyses",
                    {{"factors", {"A"}}, {"runs", json::array()}, {"responses", {"S"}}});
    EXPECT_GE(bad->status, 400);
    EXPECT_LT(bad->status, 500);
}

json small_sweep() {
    json base = example("finger_spoon_maize.json");
    base["replicates"] = 1;
    return {{"base", base},
            {"factors",
             {{{"name", "speed"},
               {"pointer", "/scene/operating/meter_speed_rpm"},
               {"levels", {25, 35}}}}},
            {"design", {{"type", "one_factor"}}}};
}

json wait_for_history(httplib::Client& c, const std::string& id, size_t n) {
    for (int i = 0; i < 60; ++i) {
        json s = body_json(c.Get(("/v1/schedules/" + id).c_str()));
        if (s["history"].size() >= n)
            return s;
        std::this_thread::sleep_for(std::chrono::milliseconds(100));
    }
    return body_json(c.Get(("/v1/schedules/" + id).c_str()));
}

TEST(Schedules, FireOnTheClockSkipOverlapsAndCatchUpOnce) {
    LiveServer s(test_bridges());
    if (!have_sweeps(s) || !s.service->context().bridges.next_fire)
        GTEST_SKIP() << "modules not in this build";
    auto c = s.client();
    // Fake now: 2027-01-15T08:00:00Z. 02:00 in Berlin (CET, UTC+1) is 01:00Z.
    auto r = post(c, "/v1/schedules",
                  {{"name", "nightly"},
                   {"cron", "0 2 * * *"},
                   {"timezone", "Europe/Berlin"},
                   {"sweep", small_sweep()}});
    ASSERT_EQ(r->status, 201) << r->body;
    const json sched = body_json(r);
    const std::string id = sched["id"];
    EXPECT_EQ(sched["next_fire_at"], "2027-01-16T01:00:00.000Z");
    EXPECT_EQ(sched["overlap"], "skip");

    s.clock.advance(18 * 3600 * 1000); // 2027-01-16T02:00Z: fired once
    json h = wait_for_history(c, id, 1);
    ASSERT_EQ(h["history"].size(), 1u) << h.dump();
    EXPECT_EQ(h["history"][0]["outcome"], "created");
    EXPECT_EQ(h["history"][0]["scheduled_for"], "2027-01-16T01:00:00.000Z");
    EXPECT_EQ(h["next_fire_at"], "2027-01-17T01:00:00.000Z");
    const std::string first_sweep = h["history"][0]["sweep_id"];
    EXPECT_EQ(body_json(c.Get(("/v1/sweeps/" + first_sweep).c_str()))["schedule_id"], id);

    s.clock.advance(24 * 3600 * 1000); // the first sweep is still running: skipped
    h = wait_for_history(c, id, 2);
    ASSERT_EQ(h["history"].size(), 2u);
    EXPECT_EQ(h["history"][0]["outcome"], "skipped_overlap");

    ASSERT_EQ(post(c, ("/v1/sweeps/" + first_sweep + "/cancel").c_str(), json::object())->status,
              200);
    s.clock.advance(3 * 24 * 3600 * 1000); // three fire times passed while "down": one catch-up
    h = wait_for_history(c, id, 3);
    std::this_thread::sleep_for(std::chrono::milliseconds(1500));
    h = body_json(c.Get(("/v1/schedules/" + id).c_str()));
    ASSERT_EQ(h["history"].size(), 3u) << h.dump();
    EXPECT_EQ(h["history"][0]["outcome"], "created");
    EXPECT_EQ(h["next_fire_at"], "2027-01-21T01:00:00.000Z");
    EXPECT_EQ(body_json(c.Get(("/v1/sweeps?schedule_id=" + id).c_str()))["items"].size(), 2u);

    auto bad = post(c, "/v1/schedules", {{"cron", "61 * * * *"}, {"sweep", small_sweep()}});
    EXPECT_EQ(bad->status, 422);
    EXPECT_EQ(body_json(bad)["errors"][0]["path"], "/cron");
    auto bad_zone =
        post(c, "/v1/schedules",
             {{"cron", "0 2 * * *"}, {"timezone", "Mars/Olympus"}, {"sweep", small_sweep()}});
    EXPECT_EQ(bad_zone->status, 422);
    EXPECT_EQ(body_json(bad_zone)["errors"][0]["path"], "/timezone");
    auto del = c.Delete(("/v1/schedules/" + id).c_str(), LiveServer::bearer(kClientToken));
    EXPECT_EQ(del->status, 204);
    EXPECT_EQ(c.Get(("/v1/schedules/" + id).c_str())->status, 404);
}

} // namespace
