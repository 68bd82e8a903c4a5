// The route matcher (api/route_match.hpp) against the plain rule it short-cuts: the first route
// in table order whose regex matches the path, for the request's method; the methods the path
// has when none. Every route's own path is tried, and paths that match none or only under a
// prefix.
#include "api/route_match.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <map>
#include <regex>

using namespace sowsim;

namespace {

// A value each parameter regex of the table accepts (a new kind of parameter adds one here).
const std::map<std::string, std::string> kSamples = {
    {"[^/]+", "j_0a1b"},
    {".+", "css/app.css"},
    {"[a-z_]+\\.schema\\.json", "job.schema.json"},
    {"tk_[0-9a-f]+", "tk_0a9f"},
    {"[A-Za-z0-9_-]+\\.(?:html|js|mjs|css|svg|png|ico|json|map|txt|woff2)", "index.html"},
};

std::string sample_path(const std::string& path_template) {
    std::string out;
    std::size_t i = 0;
    while (i < path_template.size()) {
        const std::size_t open = path_template.find('{', i);
        out += path_template.substr(i, open - i);
        if (open == std::string::npos)
            break;
        const std::size_t close = path_template.find('}', open);
        const std::string inner = path_template.substr(open + 1, close - open - 1);
        const std::size_t colon = inner.find(':');
        const std::string regex = colon == std::string::npos ? "[^/]+" : inner.substr(colon + 1);
        const auto sample = kSamples.find(regex);
        EXPECT_NE(sample, kSamples.end()) << "no sample value for {" << inner << "}";
        out += sample == kSamples.end() ? "x" : sample->second;
        i = close + 1;
    }
    return out;
}

struct Reference {
    const api::Route* found = nullptr;
    std::vector<std::string> allowed;
};

// What the gate did before the prefix check: every route's regex in turn.
Reference by_regex_alone(const std::string& method, const std::string& path) {
    Reference out;
    for (const api::Route& r : api::route_table()) {
        if (!std::regex_match(path, std::regex(api::path_regex(r.path))))
            continue;
        if (method == r.method) {
            out.found = &r;
            return out;
        }
        if (std::find(out.allowed.begin(), out.allowed.end(), r.method) == out.allowed.end())
            out.allowed.emplace_back(r.method);
    }
    return out;
}

} // namespace

TEST(RouteMatch, AgreesWithTheRegexOfEveryRouteInTurn) {
    const auto routes = api::compile_routes(api::route_table());
    std::vector<std::string> paths = {"/",
                                      "/v1",
                                      "/v1/",
                                      "/v1/jobs/",
                                      "/v1/jobsx",
                                      "/v1/job",
                                      "/v1/jobs/a/b",
                                      "/v1/jobs/a/cancel/x",
                                      "/nothing/here",
                                      "/v1/tokens/tk_zz/revoke",
                                      "/v1/schemas/Job.schema.json",
                                      "/static/",
                                      "/index.htm",
                                      "/healthzz"};
    for (const api::Route& r : api::route_table())
        paths.push_back(sample_path(r.path));
    int found = 0;
    for (const std::string& path : paths)
        for (const char* method : {"GET", "POST", "PUT", "DELETE", "PATCH"}) {
            const Reference want = by_regex_alone(method, path);
            const api::RouteMatch got = api::match_route(routes, method, path);
            ASSERT_EQ(got.found ? got.found->route : nullptr, want.found) << method << " " << path;
            if (got.found) {
                EXPECT_EQ(got.found->index,
                          static_cast<std::size_t>(want.found - api::route_table().data()));
                ++found;
            } else {
                EXPECT_EQ(got.allowed, want.allowed) << method << " " << path;
            }
        }
    EXPECT_GE(found, static_cast<int>(api::route_table().size()));
    // Every route is reached by its own sample path (none is hidden by an earlier one).
    for (const api::Route& r : api::route_table()) {
        const api::RouteMatch got = api::match_route(routes, r.method, sample_path(r.path));
        ASSERT_NE(got.found, nullptr) << r.method << " " << r.path;
        EXPECT_EQ(got.found->route, &r) << r.method << " " << r.path;
    }
}

TEST(RouteMatch, APathWithoutParametersMatchesOnlyItself) {
    const auto routes = api::compile_routes(api::route_table());
    EXPECT_NE(api::match_route(routes, "GET", "/healthz").found, nullptr);
    EXPECT_EQ(api::match_route(routes, "GET", "/healthz/").found, nullptr);
    EXPECT_EQ(api::match_route(routes, "GET", "/health").found, nullptr);
    const api::RouteMatch post = api::match_route(routes, "POST", "/healthz");
    EXPECT_EQ(post.found, nullptr);
    EXPECT_EQ(post.allowed, std::vector<std::string>{"GET"});
}
