#include "api/route_match.hpp"

#include <algorithm>

namespace sowsim::api {

std::vector<CompiledRoute> compile_routes(const std::vector<Route>& table) {
    std::vector<CompiledRoute> out;
    out.reserve(table.size());
    for (std::size_t index = 0; index < table.size(); ++index) {
        const std::string path = table[index].path;
        const std::size_t open = path.find('{');
        out.push_back({&table[index], index, path.substr(0, open), open != std::string::npos,
                       std::regex(path_regex(path))});
    }
    return out;
}

namespace {

bool path_matches(const CompiledRoute& r, const std::string& path) {
    // The prefix is literal text at the start of the route's (anchored) regex: a path without it
    // cannot match, and a route without parameters is its prefix alone.
    if (path.compare(0, r.prefix.size(), r.prefix) != 0)
        return false;
    if (!r.has_params)
        return path.size() == r.prefix.size();
    return std::regex_match(path, r.pattern);
}

} // namespace

RouteMatch match_route(const std::vector<CompiledRoute>& routes, std::string_view method,
                       const std::string& path) {
    RouteMatch out;
    for (const CompiledRoute& r : routes) {
        if (!path_matches(r, path))
            continue;
        if (method == r.route->method) {
            out.found = &r;
            return out;
        }
        if (std::find(out.allowed.begin(), out.allowed.end(), r.route->method) == out.allowed.end())
            out.allowed.emplace_back(r.route->method);
    }
    return out;
}

} // namespace sowsim::api
