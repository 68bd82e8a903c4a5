// Client-facing routes over real HTTP: auth, problem JSON for bad input, limits, lists, static
// files, health, metrics, OpenAPI.
#include "live_server.hpp"

#include <gtest/gtest.h>

#include <fstream>

using namespace sowsim;
using namespace sowsim::test;
using nlohmann::json;

namespace {

std::string example_job(const char* name) {
    std::ifstream in(std::string(SOWSIM_SERVER_SOURCE_DIR) + "/schemas/examples/" + name);
    return std::string(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
}

void expect_problem(const httplib::Result& r, int status, const std::string& code,
                    const std::string& path) {
    ASSERT_TRUE(r) << "no response";
    EXPECT_EQ(r->status, status) << r->body;
    EXPECT_EQ(r->get_header_value("Content-Type"), "application/problem+json");
    const json j = body_json(r);
    ASSERT_TRUE(j.is_object()) << r->body;
    EXPECT_EQ(j["type"], "urn:sowsim:problem:" + code) << r->body;
    EXPECT_EQ(j["status"], status);
    EXPECT_TRUE(j["title"].is_string());
    EXPECT_TRUE(j["detail"].is_string());
    ASSERT_TRUE(j["errors"].is_array());
    if (!path.empty()) {
        bool found = false;
        for (const auto& e : j["errors"])
            found = found || e["path"] == path;
        EXPECT_TRUE(found) << "no error at " << path << " in " << r->body;
    }
}

TEST(Http, HealthReadyAndMetrics) {
    LiveServer s;
    auto c = s.client();
    auto h = c.Get("/healthz");
    ASSERT_TRUE(h);
    EXPECT_EQ(h->status, 200);
    auto r = c.Get("/readyz");
    EXPECT_EQ(r->status, 200);
    EXPECT_EQ(body_json(r)["schema_version"], 8);
    s.store().submit_job(new_job("cell_wheel", 5.0)).value();
    auto m = c.Get("/metrics");
    ASSERT_EQ(m->status, 200);
    EXPECT_NE(m->body.find("sowsim_jobs{state=\"queued\"} 1"), std::string::npos)
        << m->body.substr(0, 400);
    EXPECT_NE(m->body.find("sowsim_lease_expiries_total 0"), std::string::npos);
    EXPECT_NE(m->body.find("sowsim_job_duration_seconds_bucket{le=\"+Inf\"}"), std::string::npos);
    EXPECT_NE(m->body.find(
                  "sowsim_http_request_duration_seconds_count{method=\"GET\",route=\"/readyz\"} 1"),
              std::string::npos);
}

TEST(Http, OpenApiIsServedAndSchemasResolve) {
    LiveServer s;
    auto c = s.client();
    auto r = c.Get("/v1/openapi.json");
    ASSERT_EQ(r->status, 200);
    const json doc = body_json(r);
    EXPECT_EQ(doc["openapi"], "3.1.0");
    EXPECT_TRUE(doc["paths"].contains("/v1/jobs/{id}"));
    EXPECT_EQ(doc["servers"][0]["url"], "http://127.0.0.1:" + std::to_string(s.port));
    const std::string ref = doc["paths"]["/v1/jobs"]["post"]["requestBody"]["content"]
                               ["application/json"]["schema"]["$ref"];
    EXPECT_EQ(ref, "#/components/schemas/job");
    // The component is the served file less the keywords that would rebase its references.
    auto schema = c.Get("/v1/schemas/job.schema.json");
    ASSERT_EQ(schema->status, 200);
    json served = body_json(schema);
    EXPECT_EQ(served["$id"], "job.schema.json");
    const json& component = doc["components"]["schemas"]["job"];
    EXPECT_EQ(component["properties"].size(), served["properties"].size());
    EXPECT_EQ(component["properties"]["scene"]["$ref"], "#/components/schemas/scene");
    expect_problem(c.Get("/v1/schemas/nope.schema.json"), 404, "not_found", "");
}

TEST(Http, WritesNeedTheClientToken) {
    LiveServer s;
    auto c = s.client();
    const std::string doc = "{}";
    expect_problem(c.Post("/v1/jobs", doc, "application/json"), 401, "unauthorized",
                   "/header/Authorization");
    expect_problem(c.Post("/v1/jobs", LiveServer::bearer("wrong-token-0123456789abcdef"), doc,
                          "application/json"),
                   401, "unauthorized", "/header/Authorization");
    expect_problem(c.Post("/v1/jobs", LiveServer::bearer(kWorkerToken), doc, "application/json"),
                   403, "forbidden", "/header/Authorization");
    expect_problem(c.Post("/v1/workers/lease", LiveServer::bearer(kClientToken),
                          "{\"worker_id\":\"w\"}", "application/json"),
                   403, "forbidden", "/header/Authorization");
    EXPECT_EQ(s.store().list_jobs({})->items.size(), 0u);
}

TEST(Http, SubmitValidatesAndIsIdempotent) {
    LiveServer s;
    if (!s.service->context().bridges.validate_job)
        GTEST_SKIP() << "scene module not in this build";
    auto c = s.client();
    const std::string doc = example_job("cell_wheel_ginseng.json");
    ASSERT_FALSE(doc.empty());
    auto headers = LiveServer::bearer(kClientToken);
    headers.emplace("Idempotency-Key", "abc-1");
    auto first = c.Post("/v1/jobs", headers, doc, "application/json");
    ASSERT_EQ(first->status, 201) << first->body;
    const json job = body_json(first);
    EXPECT_EQ(job["state"], "queued");
    EXPECT_EQ(job["device"], "cell_wheel");
    EXPECT_EQ(job["fidelity"], "analytic");
    EXPECT_TRUE(job["document"]["scene"].is_object());
    EXPECT_EQ(first->get_header_value("Location"), "/v1/jobs/" + job["id"].get<std::string>());
    auto again = c.Post("/v1/jobs", headers, doc, "application/json");
    ASSERT_EQ(again->status, 200);
    EXPECT_EQ(body_json(again)["id"], job["id"]);
    json other = json::parse(doc);
    other["priority"] = 5;
    expect_problem(c.Post("/v1/jobs", headers, other.dump(), "application/json"), 409,
                   "idempotency_conflict", "/header/Idempotency-Key");
    auto got = c.Get(("/v1/jobs/" + job["id"].get<std::string>()).c_str());
    ASSERT_EQ(got->status, 200);
    EXPECT_EQ(body_json(got)["document"], job["document"]);
    EXPECT_EQ(s.store().list_jobs({})->items.size(), 1u);
}

TEST(Http, SubmitKeepsTheIndexedFieldsTheValidatorRead) {
    LiveServer s;
    if (!s.service->context().bridges.validate_job)
        GTEST_SKIP() << "scene module not in this build";
    auto c = s.client();
    const auto h = LiveServer::bearer(kClientToken);
    json doc = json::parse(example_job("cell_wheel_ginseng.json"));
    doc.erase("name");
    doc["tags"] = {"a", "b"};
    doc["priority"] = -4;
    doc["fidelity"] = "dem_coarse";
    auto unnamed = c.Post("/v1/jobs", h, doc.dump(), "application/json");
    ASSERT_EQ(unnamed->status, 201) << unnamed->body;
    const json first = body_json(unnamed);
    EXPECT_TRUE(first["name"].is_null()); // no name, not an empty one
    EXPECT_EQ(first["tags"], json({"a", "b"}));
    EXPECT_EQ(first["priority"], -4);
    EXPECT_EQ(first["fidelity"], "dem_coarse");
    EXPECT_EQ(first["device"], "cell_wheel");
    doc["name"] = "";
    auto named = c.Post("/v1/jobs", h, doc.dump(), "application/json");
    ASSERT_EQ(named->status, 201) << named->body;
    EXPECT_EQ(body_json(named)["name"], "");
}

TEST(Http, BadSubmissionsAreProblemsAndChangeNothing) {
    LiveServer s;
    if (!s.service->context().bridges.validate_job)
        GTEST_SKIP() << "scene module not in this build";
    auto c = s.client();
    auto h = LiveServer::bearer(kClientToken);
    expect_problem(c.Post("/v1/jobs", h, "{\"scene\": ", "application/json"), 400, "invalid_json",
                   "");
    json doc = json::parse(example_job("cell_wheel_ginseng.json"));
    json unknown = doc;
    unknown["colour"] = "red";
    expect_problem(c.Post("/v1/jobs", h, unknown.dump(), "application/json"), 422,
                   "schema_violation", "/colour");
    json wrong_type = doc;
    wrong_type["replicates"] = "three";
    expect_problem(c.Post("/v1/jobs", h, wrong_type.dump(), "application/json"), 422,
                   "schema_violation", "/replicates");
    json negative = doc;
    negative["scene"]["operating"]["planter_speed_kmh"] = -3.0;
    auto r = c.Post("/v1/jobs", h, negative.dump(), "application/json");
    ASSERT_TRUE(r);
    EXPECT_EQ(r->status, 422) << r->body;
    EXPECT_NE(r->body.find("/scene/operating/planter_speed_kmh"), std::string::npos) << r->body;
    expect_problem(
        c.Post("/v1/jobs",
               {{"Authorization", "Bearer " + kClientToken}, {"Idempotency-Key", "has space"}},
               doc.dump(), "application/json"),
        400, "bad_request", "/header/Idempotency-Key");
    EXPECT_EQ(s.store().list_jobs({})->items.size(), 0u);
}

TEST(Http, OversizedBodiesGet413) {
    LiveServer s;
    auto c = s.client();
    const std::string big(2u << 20, ' ');
    expect_problem(
        c.Post("/v1/jobs", LiveServer::bearer(kClientToken), "{}" + big, "application/json"), 413,
        "payload_too_large", "");
    const std::string huge(65u << 20, 'x');
    auto r = c.Post("/v1/workers/complete", LiveServer::bearer(kWorkerToken), huge,
                    "multipart/form-data; boundary=x");
    ASSERT_TRUE(r);
    EXPECT_EQ(r->status, 413);
    EXPECT_EQ(body_json(r)["type"], "urn:sowsim:problem:payload_too_large");
}

TEST(Http, ListFiltersCursorAndBadParameters) {
    LiveServer s;
    for (int i = 0; i < 5; ++i)
        s.store().submit_job(new_job(i % 2 ? "finger_spoon" : "cell_wheel", 5.0)).value();
    auto c = s.client();
    auto r = c.Get("/v1/jobs?limit=2");
    ASSERT_EQ(r->status, 200);
    json page = body_json(r);
    ASSERT_EQ(page["items"].size(), 2u);
    EXPECT_FALSE(page["items"][0].contains("document"));
    std::vector<std::string> ids;
    for (auto& j : page["items"])
        ids.push_back(j["id"]);
    while (!page["next_cursor"].is_null()) {
        auto next =
            c.Get(("/v1/jobs?limit=2&cursor=" + page["next_cursor"].get<std::string>()).c_str());
        ASSERT_EQ(next->status, 200);
        page = body_json(next);
        for (auto& j : page["items"])
            ids.push_back(j["id"]);
    }
    EXPECT_EQ(ids.size(), 5u);
    EXPECT_EQ(body_json(c.Get("/v1/jobs?device=finger_spoon"))["items"].size(), 2u);
    expect_problem(c.Get("/v1/jobs?cursor=zzzz"), 400, "bad_request", "/query/cursor");
    expect_problem(c.Get("/v1/jobs?state=dancing"), 400, "bad_request", "/query/state");
    expect_problem(c.Get("/v1/jobs?limit=501"), 400, "bad_request", "/query/limit");
    expect_problem(c.Get("/v1/jobs?colour=red"), 400, "bad_request", "/query/colour");
    expect_problem(c.Get("/v1/jobs/j_doesnotexist"), 404, "not_found", "");
    expect_problem(c.Get("/v1/results?metric.qualified_pct.about=3"), 400, "bad_request",
                   "/query/metric.qualified_pct.about");
    expect_problem(c.Get("/v1/results?metric.qualified_pct.gt=abc"), 400, "bad_request",
                   "/query/metric.qualified_pct.gt");
    expect_problem(c.Get("/v1/results?scene.a$b.eq=1"), 400, "bad_request", "/query/scene.a$b.eq");
    expect_problem(c.Get("/v1/results?sort=colour"), 400, "bad_request", "/query/sort");
    expect_problem(c.Get("/v1/nothing-here"), 404, "not_found", "");
}

TEST(Http, CancelQueuedJobAndConflictWhenTerminal) {
    LiveServer s;
    const auto job = s.store().submit_job(new_job("cell_wheel", 5.0)).value().job;
    auto c = s.client();
    const std::string path = "/v1/jobs/" + job.id + "/cancel";
    expect_problem(c.Post(path.c_str(), "", "application/json"), 401, "unauthorized", "");
    auto r = c.Post(path.c_str(), LiveServer::bearer(kClientToken), "", "application/json");
    ASSERT_EQ(r->status, 200) << r->body;
    EXPECT_EQ(body_json(r)["state"], "cancelled");
    expect_problem(c.Post(path.c_str(), LiveServer::bearer(kClientToken), "", "application/json"),
                   409, "conflict", "");
    auto events = c.Get(("/v1/jobs/" + job.id + "/events").c_str());
    ASSERT_EQ(events->status, 200);
    EXPECT_EQ(body_json(events)["events"].size(), 2u);
}

TEST(Http, DashboardFilesWithTypesAndNoTraversal) {
    LiveServer s;
    auto c = s.client();
    auto index = c.Get("/");
    ASSERT_EQ(index->status, 200);
    EXPECT_EQ(index->get_header_value("Content-Type"), "text/html; charset=utf-8");
    EXPECT_NE(index->body.find("<"), std::string::npos);
    auto css = c.Get("/style.css");
    ASSERT_EQ(css->status, 200);
    EXPECT_EQ(css->get_header_value("Content-Type"), "text/css; charset=utf-8");
    auto js = c.Get("/static/app.js");
    ASSERT_EQ(js->status, 200);
    EXPECT_EQ(js->get_header_value("Content-Type"), "text/javascript; charset=utf-8");
    for (const char* bad :
         {"/static/../server/CMakeLists.txt", "/static/%2e%2e/server/CMakeLists.txt",
          "/static/..%2f..%2fCMakeLists.txt", "/static/.hidden", "/static//etc/passwd"}) {
        auto r = c.Get(bad);
        ASSERT_TRUE(r) << bad;
        EXPECT_EQ(r->status, 404) << bad << " -> " << r->body.substr(0, 80);
    }
}

} // namespace
