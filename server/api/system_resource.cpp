// Health, readiness, Prometheus metrics, the OpenAPI document and the JSON Schemas it points to.
#include "api/context.hpp"
#include "api/routes.hpp"

#include <httplib.h>

#include <filesystem>
#include <fstream>

namespace sowsim::api {
namespace {

void healthz(const httplib::Request&, httplib::Response& res, ApiContext&) {
    send_json(res, 200, {{"status", "ok"}});
}

void readyz(const httplib::Request&, httplib::Response& res, ApiContext& ctx) {
    if (ctx.shutting_down.load())
        return send_problem(res, Problem::of(ProblemCode::not_ready, "shutting down"));
    if (auto ping = ctx.store.ping(); !ping)
        return send_problem(
            res, Problem::of(ProblemCode::not_ready, "database: " + ping.error().message));
    send_json(res, 200, {{"status", "ready"}, {"schema_version", ctx.store.schema_version()}});
}

void metrics(const httplib::Request&, httplib::Response& res, ApiContext& ctx) {
    auto counts = ctx.store.count_by_state();
    if (!counts)
        return send_error(res, counts.error());
    std::vector<std::pair<std::string, std::int64_t>> by_state;
    for (const auto& [state, n] : *counts)
        by_state.emplace_back(db::to_string(state), n);
    ctx.metrics.lease_expiries.store(ctx.store.lease_expiries_total());
    res.status = 200;
    res.set_content(render_metrics(ctx.metrics, by_state),
                    "text/plain; version=0.0.4; charset=utf-8");
}

void openapi(const httplib::Request&, httplib::Response& res, ApiContext& ctx) {
    res.status = 200;
    res.set_content(openapi_json(ctx.public_url), "application/json");
}

void schema_file(const httplib::Request& req, httplib::Response& res, ApiContext& ctx) {
    const std::filesystem::path path =
        std::filesystem::path(ctx.settings.schema_dir) / req.matches[1].str();
    std::ifstream in(path, std::ios::binary);
    if (!in)
        return send_problem(
            res, Problem::at(ProblemCode::not_found, "", "no schema " + req.matches[1].str()));
    res.status = 200;
    res.set_content(
        std::string(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()),
        "application/schema+json");
}

} // namespace

void add_system_routes(std::vector<Route>& t) {
    t.push_back({"GET", "/healthz", Auth::none, BodyKind::none, "", "service/health",
                 "Liveness: the process answers.", "application/json", "", healthz});
    t.push_back({"GET", "/readyz", Auth::none, BodyKind::none, "", "service/health",
                 "Readiness: the database answers and the server is not shutting down.",
                 "application/json", "", readyz});
    t.push_back(
        {"GET", "/metrics", Auth::none, BodyKind::none, "", "",
         "Prometheus metrics: jobs by state, job durations, lease expiries, HTTP latencies.",
         "text/plain", "", metrics});
    t.push_back({"GET", "/v1/openapi.json", Auth::none, BodyKind::none, "", "",
                 "This API as OpenAPI 3.1, generated from the route table.", "application/json", "",
                 openapi});
    t.push_back({"GET", "/v1/schemas/{name:[a-z_]+\\.schema\\.json}", Auth::none, BodyKind::none,
                 "", "", "The JSON Schemas of the wire contract (schemas/*.schema.json).",
                 "application/schema+json", "", schema_file});
}

} // namespace sowsim::api
