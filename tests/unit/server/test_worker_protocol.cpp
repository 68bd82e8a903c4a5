// The worker protocol over real HTTP: lease (batch, long-poll), heartbeat, complete (multipart,
// first wins, trace written and served), fail (retry, then failed), lease expiry.
#include "live_server.hpp"

#include <gtest/gtest.h>

#include <chrono>
#include <filesystem>
#include <future>
#include <set>

#if SOWSIM_TEST_HAVE_TRACE
#include "sowsim/trace/image.hpp"
#endif

using namespace sowsim;
using namespace sowsim::test;
using nlohmann::json;

namespace {

api::Bridges bridges_without_result_schema() {
    api::Bridges b = app::sim_core_bridges();
    b.validate_result = nullptr; // these tests post small result documents
    return b;
}

httplib::Result post_json(httplib::Client& c, const char* path, const json& body) {
    return c.Post(path, LiveServer::bearer(kWorkerToken), body.dump(), "application/json");
}

json lease(httplib::Client& c, const std::string& worker, int max_jobs, int wait_ms = 0) {
    auto r = post_json(c, "/v1/workers/lease",
                       {{"worker_id", worker},
                        {"max_jobs", max_jobs},
                        {"fidelities", {"analytic"}},
                        {"wait_ms", wait_ms}});
    EXPECT_TRUE(r);
    EXPECT_EQ(r->status, 200) << r->body;
    return body_json(r);
}

httplib::Result complete(httplib::Client& c, const std::string& id, int attempt,
                         const std::string& worker, const std::string& result,
                         const std::string* trace, const std::string& token) {
    httplib::MultipartFormDataItems items = {
        {"job_id", id, "", ""},
        {"attempt", std::to_string(attempt), "", ""},
        {"worker_id", worker, "", ""},
        {"lease_token", token, "", ""},
        {"result", result, "result.json", "application/json"},
    };
    if (trace)
        items.push_back({"trace", *trace, "trace.h5", "application/x-hdf5"});
    return c.Post("/v1/workers/complete", LiveServer::bearer(kWorkerToken), items);
}

TEST(WorkerProtocol, LeaseHeartbeatCompleteAndTraceDownload) {
    LiveServer s(bridges_without_result_schema());
    const auto job = s.store().submit_job(new_job("cell_wheel", 6.5)).value().job;
    auto c = s.client();
    json got = lease(c, "w1", 4);
    ASSERT_EQ(got["jobs"].size(), 1u);
    EXPECT_EQ(got["jobs"][0]["id"], job.id);
    EXPECT_EQ(got["jobs"][0]["attempt"], 1);
    EXPECT_EQ(got["jobs"][0]["document"]["scene"]["device"], "cell_wheel");
    EXPECT_TRUE(got["jobs"][0]["lease_expires_at"].is_string());
    const std::string token = got["jobs"][0]["lease_token"];
    EXPECT_EQ(token.size(), 32u);

    auto hb = post_json(c, "/v1/workers/heartbeat",
                        {{"worker_id", "w1"},
                         {"jobs",
                          {{{"id", job.id},
                            {"attempt", 1},
                            {"lease_token", token},
                            {"progress", 0.4},
                            {"stage", "filling"}}}}});
    ASSERT_EQ(hb->status, 200) << hb->body;
    EXPECT_EQ(body_json(hb)["jobs"][0]["action"], "continue");
    auto mid = body_json(c.Get(("/v1/jobs/" + job.id).c_str()));
    EXPECT_EQ(mid["state"], "running");
    EXPECT_DOUBLE_EQ(mid["progress"].get<double>(), 0.4);
    EXPECT_EQ(mid["worker_id"], "w1");

    std::string trace = "\x89HDF\r\n\x1a\n";
    trace += std::string(100000, '\x07');
    const std::string result = "{\"metrics\":{\"qualified_pct\":93.5,\"miss_pct\":2.5}}";
    auto done = complete(c, job.id, 1, "w1", result, &trace, token);
    ASSERT_EQ(done->status, 200) << done->body;
    EXPECT_EQ(body_json(done)["status"], "recorded");
    // The same lease retrying (its answer lost) gets its original success back.
    auto retry = complete(c, job.id, 1, "w1", result, &trace, token);
    ASSERT_EQ(retry->status, 200) << retry->body;
    EXPECT_EQ(body_json(retry)["status"], "recorded");
    // Anyone else is told the job is done.
    auto dup = complete(c, job.id, 1, "w1", result, &trace, std::string(32, 'f'));
    ASSERT_EQ(dup->status, 409);
    EXPECT_EQ(body_json(dup)["type"], "urn:sowsim:problem:already_completed");

    auto final_job = body_json(c.Get(("/v1/jobs/" + job.id).c_str()));
    EXPECT_EQ(final_job["state"], "succeeded");
    EXPECT_EQ(final_job["links"]["result"], "/v1/jobs/" + job.id + "/result");
    auto res = c.Get(("/v1/jobs/" + job.id + "/result").c_str());
    ASSERT_EQ(res->status, 200);
    EXPECT_DOUBLE_EQ(body_json(res)["metrics"]["qualified_pct"].get<double>(), 93.5);
    auto file = c.Get(("/v1/jobs/" + job.id + "/trace").c_str());
    ASSERT_EQ(file->status, 200);
    EXPECT_EQ(file->get_header_value("Content-Type"), "application/x-hdf5");
    EXPECT_EQ(file->body, trace);
    EXPECT_EQ(file->get_header_value("ETag"), "\"" + api::sha256_hex(trace) + "\"");
    // Nothing left behind in the temporary folder (the duplicate's upload was removed).
    const auto tmp = std::filesystem::path(s.dir.path) / "data" / "traces" / ".tmp";
    EXPECT_TRUE(std::filesystem::is_empty(tmp));

    auto results = body_json(
        c.Get("/v1/results?metric.qualified_pct.gte=90&scene.operating.planter_speed_kmh.gt=6"));
    ASSERT_EQ(results["items"].size(), 1u);
    EXPECT_EQ(results["items"][0]["job_id"], job.id);
    EXPECT_DOUBLE_EQ(results["items"][0]["scene"]["operating"]["planter_speed_kmh"].get<double>(),
                     6.5);
    EXPECT_EQ(
        body_json(c.Get("/v1/results?scene.operating.planter_speed_kmh.gt=7"))["items"].size(), 0u);
    auto csv = c.Get("/v1/results?format=csv");
    ASSERT_EQ(csv->status, 200);
    EXPECT_EQ(csv->get_header_value("Content-Type"), "text/csv; charset=utf-8");
    EXPECT_EQ(
        csv->body.substr(0, csv->body.find("\r\n")),
        "job_id,device,fidelity,finished_at,sweep_id,tags,miss_pct,qualified_pct,scene.device,"
        "scene.operating.planter_speed_kmh");
    EXPECT_NE(csv->body.find(job.id + ",cell_wheel,analytic,"), std::string::npos);
    auto metrics = c.Get("/metrics");
    EXPECT_NE(metrics->body.find("sowsim_jobs{state=\"succeeded\"} 1"), std::string::npos);
    EXPECT_NE(metrics->body.find("sowsim_duplicate_completions_total 1"), std::string::npos);
}

TEST(WorkerProtocol, LongPollWakesOnSubmit) {
    LiveServer s(bridges_without_result_schema());
    auto c = s.client();
    const auto t0 = std::chrono::steady_clock::now();
    json empty = lease(c, "w1", 1, 300);
    const double waited =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    EXPECT_EQ(empty["jobs"].size(), 0u);
    EXPECT_GE(waited, 0.28);
    auto pending = std::async(std::launch::async, [&] {
        auto c2 = s.client();
        return lease(c2, "w2", 1, 5000);
    });
    std::this_thread::sleep_for(std::chrono::milliseconds(200));
    const auto t1 = std::chrono::steady_clock::now();
    s.store().submit_job(new_job("cell_wheel", 5.0)).value();
    json got = pending.get();
    const double latency =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - t1).count();
    EXPECT_EQ(got["jobs"].size(), 1u);
    EXPECT_LT(latency, 1.0); // woken by the submit, not by the 5 s timeout
}

TEST(WorkerProtocol, RetryableFailureThenFinalFailure) {
    LiveServer s(bridges_without_result_schema(), [](app::Options& o) { o.max_attempts = 2; });
    const auto job = s.store()
                         .submit_job([] {
                             auto j = new_job("cell_wheel", 5.0);
                             j.max_attempts = 2;
                             return j;
                         }())
                         .value()
                         .job;
    auto c = s.client();
    std::string token;
    for (int attempt = 1; attempt <= 2; ++attempt) {
        json got = lease(c, "w1", 1);
        ASSERT_EQ(got["jobs"].size(), 1u) << attempt;
        token = got["jobs"][0]["lease_token"];
        auto r = post_json(
            c, "/v1/workers/fail",
            {{"worker_id", "w1"},
             {"job_id", job.id},
             {"attempt", attempt},
             {"lease_token", token},
             {"retryable", true},
             {"error",
              {{"code", "io_error"}, {"message", "disk hiccup"}, {"errors", json::array()}}}});
        ASSERT_EQ(r->status, 200) << r->body;
        EXPECT_EQ(body_json(r)["status"], attempt == 1 ? "requeued" : "failed");
    }
    auto j = body_json(c.Get(("/v1/jobs/" + job.id).c_str()));
    EXPECT_EQ(j["state"], "failed");
    EXPECT_EQ(j["attempts"], 2);
    EXPECT_EQ(j["error"]["type"], "urn:sowsim:problem:io_error");
    EXPECT_EQ(j["error"]["detail"], "disk hiccup");
    auto late = complete(c, job.id, 2, "w1", "{}", nullptr, token);
    EXPECT_EQ(late->status, 409);
}

TEST(WorkerProtocol, LapsedLeaseIsRequeuedAndTheOldWorkerHearsLost) {
    LiveServer s(bridges_without_result_schema(), [](app::Options& o) { o.lease_seconds = 2; });
    const auto job = s.store().submit_job(new_job("cell_wheel", 5.0)).value().job;
    auto c = s.client();
    json first = lease(c, "dead", 1);
    ASSERT_EQ(first["jobs"].size(), 1u);
    const std::string dead_token = first["jobs"][0]["lease_token"];
    s.clock.advance(2500);
    json again = lease(c, "alive", 1);
    ASSERT_EQ(again["jobs"].size(), 1u);
    EXPECT_EQ(again["jobs"][0]["attempt"], 2);
    auto hb =
        post_json(c, "/v1/workers/heartbeat",
                  {{"worker_id", "dead"},
                   {"jobs", {{{"id", job.id}, {"attempt", 1}, {"lease_token", dead_token}}}}});
    EXPECT_EQ(body_json(hb)["jobs"][0]["action"], "lost");
    // Its late result is fenced off (409 naming the lease token); the new lease's is taken.
    auto stale = complete(c, job.id, 1, "dead", "{}", nullptr, dead_token);
    ASSERT_EQ(stale->status, 409) << stale->body;
    EXPECT_EQ(body_json(stale)["type"], "urn:sowsim:problem:lease_expired");
    EXPECT_EQ(body_json(stale)["errors"][0]["path"], "/lease_token");
    auto rightful = complete(c, job.id, 2, "alive", "{}", nullptr,
                             again["jobs"][0]["lease_token"].get<std::string>());
    EXPECT_EQ(rightful->status, 200) << rightful->body;
    auto m = c.Get("/metrics");
    EXPECT_NE(m->body.find("sowsim_lease_expiries_total 1"), std::string::npos);
}

TEST(WorkerProtocol, MalformedRequestsNameTheField) {
    LiveServer s(bridges_without_result_schema());
    auto c = s.client();
    auto r =
        post_json(c, "/v1/workers/lease", {{"worker_id", "w"}, {"max_jobs", 0}, {"colour", 1}});
    ASSERT_EQ(r->status, 422);
    const json p = body_json(r);
    std::set<std::string> paths;
    for (auto& e : p["errors"])
        paths.insert(e["path"]);
    EXPECT_TRUE(paths.count("/max_jobs"));
    EXPECT_TRUE(paths.count("/colour"));
    auto hb = post_json(
        c, "/v1/workers/heartbeat",
        {{"worker_id", "w"}, {"jobs", {{{"id", "x"}, {"attempt", "1"}, {"lease_token", "t"}}}}});
    ASSERT_EQ(hb->status, 422);
    EXPECT_EQ(body_json(hb)["errors"][0]["path"], "/jobs/0/attempt");
    auto bad =
        c.Post("/v1/workers/heartbeat", LiveServer::bearer(kWorkerToken), "{", "application/json");
    EXPECT_EQ(bad->status, 400);
    auto missing = complete(c, "", 1, "w", "{}", nullptr, "t");
    ASSERT_EQ(missing->status, 422);
    EXPECT_EQ(body_json(missing)["errors"][0]["path"], "/job_id");
    auto unknown = complete(c, "j_0000000000000", 1, "w", "{}", nullptr, "t");
    EXPECT_EQ(unknown->status, 404);
    auto no_token = complete(c, "j_0000000000000", 1, "w", "{}", nullptr, "");
    ASSERT_EQ(no_token->status, 422);
    EXPECT_EQ(body_json(no_token)["errors"][0]["path"], "/lease_token");
}

httplib::Result complete_batch(httplib::Client& c, const std::string& worker, const json& jobs,
                               const std::vector<std::string>& results,
                               const std::vector<std::string>& traces) {
    httplib::MultipartFormDataItems items = {{"worker_id", worker, "", ""},
                                             {"jobs", jobs.dump(), "", ""}};
    for (const auto& r : results)
        items.push_back({"result", r, "result.json", "application/json"});
    for (const auto& t : traces)
        items.push_back({"trace", t, "trace.h5", "application/x-hdf5"});
    return c.Post("/v1/workers/complete-batch", LiveServer::bearer(kWorkerToken), items);
}

// One request records several jobs, each result and trace under its own job (the parts are
// matched by position), a job the batch may not complete is refused alone, and a retry of the
// batch gets the recorded ones back as recorded, not stored twice.
TEST(WorkerProtocol, BatchCompleteRecordsEachJobAndRefusesOnlyTheStaleOne) {
    LiveServer s(bridges_without_result_schema());
    std::vector<std::string> ids;
    for (double speed : {5.0, 6.0, 7.0})
        ids.push_back(s.store().submit_job(new_job("cell_wheel", speed)).value().job.id);
    auto c = s.client();
    const json leased = lease(c, "w1", 3);
    ASSERT_EQ(leased["jobs"].size(), 3u);
    json jobs = json::array();
    std::vector<std::string> results, traces;
    for (std::size_t i = 0; i < 3; ++i) {
        const auto& j = leased["jobs"][i];
        // The third carries a token that was never issued: only it may be refused.
        jobs.push_back(
            {{"job_id", j["id"]},
             {"attempt", j["attempt"]},
             {"lease_token", i == 2 ? std::string(32, 'e') : j["lease_token"].get<std::string>()}});
        results.push_back("{\"metrics\":{\"qualified_pct\":" + std::to_string(90 + i) + "}}");
        traces.push_back("\x89HDF\r\n\x1a\n" +
                         std::string(1000 + 100 * i, static_cast<char>('a' + i)));
    }
    auto r = complete_batch(c, "w1", jobs, results, traces);
    ASSERT_TRUE(r);
    ASSERT_EQ(r->status, 200) << r->body;
    const json answer = body_json(r);
    ASSERT_EQ(answer["jobs"].size(), 3u);
    for (std::size_t i = 0; i < 2; ++i) {
        const std::string id = jobs[i]["job_id"];
        EXPECT_EQ(answer["jobs"][i]["job_id"], id);
        EXPECT_EQ(answer["jobs"][i]["status"], "recorded");
        EXPECT_EQ(answer["jobs"][i]["state"], "succeeded");
        auto trace = c.Get(("/v1/jobs/" + id + "/trace").c_str());
        ASSERT_EQ(trace->status, 200);
        EXPECT_EQ(trace->body, traces[i]);
        auto res = body_json(c.Get(("/v1/jobs/" + id + "/result").c_str()));
        EXPECT_DOUBLE_EQ(res["metrics"]["qualified_pct"].get<double>(),
                         90.0 + static_cast<double>(i));
    }
    EXPECT_EQ(answer["jobs"][2]["status"], "refused");
    EXPECT_EQ(answer["jobs"][2]["problem"]["type"], "urn:sowsim:problem:lease_expired");
    EXPECT_EQ(answer["jobs"][2]["problem"]["status"], 409);
    EXPECT_EQ(s.store().get_job(jobs[2]["job_id"].get<std::string>())->state, db::JobState::leased);

    auto retry = complete_batch(c, "w1", jobs, results, traces);
    ASSERT_EQ(retry->status, 200) << retry->body;
    EXPECT_EQ(body_json(retry)["jobs"][0]["status"], "recorded");
    EXPECT_EQ(body_json(retry)["jobs"][1]["status"], "recorded");
    EXPECT_EQ(body_json(retry)["jobs"][2]["status"], "refused");
    auto metrics = c.Get("/metrics");
    EXPECT_NE(metrics->body.find("sowsim_jobs{state=\"succeeded\"} 2"), std::string::npos);
    EXPECT_NE(metrics->body.find("sowsim_jobs_completed_total 2"), std::string::npos)
        << "a replayed completion was counted again";
    const auto tmp = std::filesystem::path(s.dir.path) / "data" / "traces" / ".tmp";
    EXPECT_TRUE(std::filesystem::is_empty(tmp));
}

TEST(WorkerProtocol, MalformedBatchCompletesNameTheField) {
    LiveServer s(bridges_without_result_schema());
    const auto job = s.store().submit_job(new_job("cell_wheel", 5.0)).value().job;
    auto c = s.client();
    const json j = lease(c, "w1", 1)["jobs"][0];
    const json one = json::array(
        {{{"job_id", j["id"]}, {"attempt", j["attempt"]}, {"lease_token", j["lease_token"]}}});
    auto first_path = [](const httplib::Result& r) {
        return body_json(r)["errors"][0]["path"].get<std::string>();
    };
    auto no_result = complete_batch(c, "w1", one, {}, {});
    ASSERT_EQ(no_result->status, 422);
    EXPECT_EQ(first_path(no_result), "/result");
    auto not_array = complete_batch(c, "w1", json::object(), {"{}"}, {});
    ASSERT_EQ(not_array->status, 422);
    EXPECT_EQ(first_path(not_array), "/jobs");
    json no_token = one;
    no_token[0].erase("lease_token");
    auto missing = complete_batch(c, "w1", no_token, {"{}"}, {});
    ASSERT_EQ(missing->status, 422);
    EXPECT_EQ(first_path(missing), "/jobs/0/lease_token");
    json extra = one;
    extra[0]["colour"] = 1;
    auto unknown = complete_batch(c, "w1", extra, {"{}"}, {});
    ASSERT_EQ(unknown->status, 422);
    EXPECT_EQ(first_path(unknown), "/jobs/0/colour");
    auto traces = complete_batch(c, "w1", one, {"{}"}, {"a", "b"});
    ASSERT_EQ(traces->status, 422);
    EXPECT_EQ(first_path(traces), "/trace");
    // Nothing was recorded by any of them.
    EXPECT_EQ(s.store().get_job(job.id)->state, db::JobState::leased);
}

TEST(WorkerProtocol, ResultDocumentsAreCheckedAgainstTheSchema) {
    LiveServer s; // with the real result schema
    if (!s.service->context().bridges.validate_result)
        GTEST_SKIP() << "schema module not in this build";
    const auto job = s.store().submit_job(new_job("cell_wheel", 5.0)).value().job;
    auto c = s.client();
    const std::string token = lease(c, "w1", 1)["jobs"][0]["lease_token"];
    auto r =
        complete(c, job.id, 1, "w1", "{\"metrics\":{\"qualified_pct\":\"high\"}}", nullptr, token);
    ASSERT_EQ(r->status, 422) << r->body;
    EXPECT_EQ(body_json(r)["errors"][0]["path"].get<std::string>().rfind("/result", 0), 0u);
    EXPECT_EQ(s.store().get_job(job.id)->state, db::JobState::leased);
}

#if SOWSIM_TEST_HAVE_TRACE
TEST(WorkerProtocol, TraceDatasetsAndSlicesAsJson) {
    LiveServer s(bridges_without_result_schema());
    const auto job = s.store().submit_job(new_job("cell_wheel", 5.0)).value().job;
    std::vector<double> spacing(2500);
    for (size_t i = 0; i < spacing.size(); ++i)
        spacing[i] = 0.04 + 1e-5 * static_cast<double>(i);
    trace::TraceContent content;
    content.datasets.push_back(
        trace::DatasetSpec::f64("/spacings/spacing_m", spacing, "m", "spacings"));
    auto image = trace::write_image(content);
    ASSERT_TRUE(image.ok());
    // The image must read back through the trace module itself before the server is blamed.
    auto direct = trace::list_datasets(*image);
    ASSERT_TRUE(direct.ok()) << direct.error().message << " (image of " << image->size()
                             << " bytes)";
    auto c = s.client();
    const std::string token = lease(c, "w1", 1)["jobs"][0]["lease_token"];
    ASSERT_EQ(complete(c, job.id, 1, "w1", "{\"metrics\":{}}", &*image, token)->status, 200);
    auto list = c.Get(("/v1/jobs/" + job.id + "/trace/datasets").c_str());
    ASSERT_EQ(list->status, 200) << list->body;
    const json ds = body_json(list);
    ASSERT_EQ(ds["datasets"].size(), 1u);
    EXPECT_EQ(ds["datasets"][0]["path"], "/spacings/spacing_m");
    EXPECT_EQ(ds["datasets"][0]["shape"][0], 2500);
    auto slice =
        c.Get(("/v1/jobs/" + job.id + "/trace/data?path=/spacings/spacing_m&start=2000&count=1000")
                  .c_str());
    ASSERT_EQ(slice->status, 200) << slice->body;
    const json sl = body_json(slice);
    EXPECT_EQ(sl["count"], 500); // clamped to what exists
    EXPECT_NEAR(sl["data"][0].get<double>(), 0.04 + 1e-5 * 2000, 1e-12);
    auto missing = c.Get(("/v1/jobs/" + job.id + "/trace/data?path=/nope").c_str());
    EXPECT_EQ(missing->status, 404);
    auto bad =
        c.Get(("/v1/jobs/" + job.id + "/trace/data?path=/spacings/spacing_m&start=-1").c_str());
    EXPECT_EQ(bad->status, 400);
}
#endif

} // namespace
