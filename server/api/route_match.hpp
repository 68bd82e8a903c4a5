// sowsim::api internal — finding a request's route in the table. Each route's literal text before
// its first parameter (its whole path when it has none) is compared before any regex runs, so a
// request costs one regex match (its own route's) rather than one per route ahead of it.
#pragma once

#include "api/routes.hpp"

#include <cstddef>
#include <regex>
#include <string>
#include <string_view>
#include <vector>

namespace sowsim::api {

struct CompiledRoute {
    const Route* route = nullptr;
    std::size_t index = 0;   // in route_table(): the route's metrics slot
    std::string prefix;      // the template's literal text before its first parameter
    bool has_params = false; // false: the path is `prefix` exactly, no regex needed
    std::regex pattern;      // path_regex(route->path)
};

std::vector<CompiledRoute> compile_routes(const std::vector<Route>& table);

// The first route in table order whose path matches and whose method is `method` (callers map
// HEAD to GET); when none, `found` is null and `allowed` lists the methods the path has (each
// once, in table order).
struct RouteMatch {
    const CompiledRoute* found = nullptr;
    std::vector<std::string> allowed;
};
RouteMatch match_route(const std::vector<CompiledRoute>& routes, std::string_view method,
                       const std::string& path);

} // namespace sowsim::api
