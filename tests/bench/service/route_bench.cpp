// Cost of finding a request's route in the gate: api::match_route (each route's literal prefix
// before its regex) against the rule it replaced, every route's regex in table order until one
// matches (kept here as the reference). Paths: a worker route near the end of the table, a job
// route near the start, and /healthz (no parameters).
#include "api/route_match.hpp"

#include <benchmark/benchmark.h>

#include <regex>
#include <string>
#include <vector>

namespace {

struct Request {
    const char* method;
    const char* path;
};
const Request kRequests[] = {
    {"POST", "/v1/workers/lease"}, {"GET", "/v1/jobs/j_0123456789abcdef"}, {"GET", "/healthz"}};

void match_route(benchmark::State& state) {
    const Request& r = kRequests[state.range(0)];
    const auto routes = sowsim::api::compile_routes(sowsim::api::route_table());
    const std::string path = r.path;
    for (auto _ : state) {
        auto m = sowsim::api::match_route(routes, r.method, path);
        if (!m.found) {
            state.SkipWithError("no route");
            break;
        }
        benchmark::DoNotOptimize(m);
    }
    state.SetLabel(std::string(r.method) + " " + r.path);
}
BENCHMARK(match_route)->DenseRange(0, 2)->MeasureProcessCPUTime();

void every_regex_in_turn(benchmark::State& state) {
    const Request& r = kRequests[state.range(0)];
    std::vector<std::pair<std::regex, const sowsim::api::Route*>> routes;
    for (const auto& route : sowsim::api::route_table())
        routes.emplace_back(std::regex(sowsim::api::path_regex(route.path)), &route);
    const std::string path = r.path, method = r.method;
    for (auto _ : state) {
        const sowsim::api::Route* found = nullptr;
        for (const auto& [pattern, route] : routes)
            if (std::regex_match(path, pattern) && method == route->method) {
                found = route;
                break;
            }
        if (!found) {
            state.SkipWithError("no route");
            break;
        }
        benchmark::DoNotOptimize(found);
    }
    state.SetLabel(std::string(r.method) + " " + r.path);
}
BENCHMARK(every_regex_in_turn)->DenseRange(0, 2)->MeasureProcessCPUTime();

} // namespace

BENCHMARK_MAIN();
