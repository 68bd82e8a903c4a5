// The route table, its registration on cpp-httplib, and the wrapper every request goes through:
// auth (the scope each route needs, api/access.hpp), body-size and content-type checks, latency
// metrics, and the translation of anything thrown into a 500 problem. A gate runs the same checks
// once the headers are in and before the body is read, so an unauthenticated or oversized request
// costs no memory.
#include "api/context.hpp"
#include "api/route_match.hpp"
#include "api/routes.hpp"

#include <httplib.h>

#include <algorithm>
#include <cctype>
#include <chrono>
#include <memory>

namespace sowsim::api {

const std::vector<Route>& route_table() {
    static const std::vector<Route> table = [] {
        std::vector<Route> t;
        add_system_routes(t);
        add_job_routes(t);
        add_result_routes(t);
        add_trace_routes(t);
        add_geometry_routes(t);
        add_worker_routes(t);
        add_sweep_routes(t);
        add_analysis_routes(t);
        add_schedule_routes(t);
        add_token_routes(t);
        add_trade_study_routes(t);
        add_calibration_routes(t);
        add_checkpoint_routes(t);
        add_static_routes(t);
        return t;
    }();
    return table;
}

namespace {

struct Segment {
    bool param;
    std::string text;  // literal text, or the parameter name
    std::string regex; // the parameter's regex
};

std::vector<Segment> parse_template(const std::string& t) {
    std::vector<Segment> out;
    size_t i = 0;
    while (i < t.size()) {
        const size_t open = t.find('{', i);
        if (open == std::string::npos) {
            out.push_back({false, t.substr(i), ""});
            break;
        }
        if (open > i)
            out.push_back({false, t.substr(i, open - i), ""});
        const size_t close = t.find('}', open);
        std::string inner = t.substr(open + 1, close - open - 1);
        const size_t colon = inner.find(':');
        if (colon == std::string::npos)
            out.push_back({true, inner, "[^/]+"});
        else
            out.push_back({true, inner.substr(0, colon), inner.substr(colon + 1)});
        i = close + 1;
    }
    return out;
}

} // namespace

std::string path_regex(const std::string& path_template) {
    std::string out;
    for (const Segment& s : parse_template(path_template)) {
        if (s.param) {
            out += "(" + s.regex + ")";
            continue;
        }
        for (char ch : s.text) {
            if (std::strchr(".^$|()[]*+?\\", ch))
                out += '\\';
            out += ch;
        }
    }
    return out;
}

std::string openapi_path(const std::string& path_template) {
    std::string out;
    for (const Segment& s : parse_template(path_template))
        out += s.param ? "{" + s.text + "}" : s.text;
    return out;
}

std::vector<std::string> path_parameters(const std::string& path_template) {
    std::vector<std::string> names;
    for (const Segment& s : parse_template(path_template))
        if (s.param)
            names.push_back(s.text);
    return names;
}

bool needs_read_scope(const Route& route) {
    const std::string_view path = route.path;
    return route.auth == Auth::none && std::string_view(route.method) == "GET" &&
           path.rfind("/v1/", 0) == 0 && path != "/v1/openapi.json" &&
           path.rfind("/v1/schemas/", 0) != 0;
}

namespace {

// The scope a request needs; nullopt: none (see needs_read_scope for the GETs of /v1 data).
std::optional<Scope> needed_scope(const Route& route, const ApiContext& ctx) {
    switch (route.auth) {
    case Auth::client:
        return Scope::submit;
    case Auth::worker:
        return Scope::worker;
    case Auth::admin:
        return Scope::admin;
    case Auth::none:
        break;
    }
    if (ctx.settings.public_read || !needs_read_scope(route))
        return std::nullopt;
    return Scope::read;
}

bool authorized(const Route& route, const httplib::Request& req, httplib::Response& res,
                ApiContext& ctx) {
    const std::optional<Scope> need = needed_scope(route, ctx);
    if (!need)
        return true;
    const std::string header = req.get_header_value("Authorization");
    const std::string prefix = "Bearer ";
    if (header.size() <= prefix.size() || header.compare(0, prefix.size(), prefix) != 0) {
        res.set_header("WWW-Authenticate", "Bearer");
        send_problem(res, Problem::at(ProblemCode::unauthorized, "/header/Authorization",
                                      std::string("an Authorization: Bearer <token> header with "
                                                  "the ") +
                                          to_string(*need) + " scope is required"));
        return false;
    }
    const std::string_view token = std::string_view(header).substr(prefix.size());
    const std::optional<Scopes> have = ctx.tokens.scopes_of(token);
    if (!have) {
        res.set_header("WWW-Authenticate", "Bearer error=\"invalid_token\"");
        send_problem(res, Problem::at(ProblemCode::unauthorized, "/header/Authorization",
                                      "the bearer token is not valid (unknown or revoked)"));
        return false;
    }
    if (grants(*have, *need))
        return true;
    res.set_header("WWW-Authenticate", "Bearer error=\"insufficient_scope\", scope=\"" +
                                           std::string(to_string(*need)) + "\"");
    send_problem(res,
                 Problem::at(ProblemCode::forbidden, "/header/Authorization",
                             std::string("this route needs a token with the ") + to_string(*need) +
                                 " scope; this one has " + scopes_text(*have)));
    return false;
}

// application/json or application/<anything>+json, parameters (charset) allowed.
bool is_json_media_type(std::string_view type) {
    std::string media(type.substr(0, type.find(';')));
    while (!media.empty() && std::isspace(static_cast<unsigned char>(media.back())))
        media.pop_back();
    size_t start = 0;
    while (start < media.size() && std::isspace(static_cast<unsigned char>(media[start])))
        ++start;
    media = media.substr(start);
    for (char& ch : media)
        ch = static_cast<char>(std::tolower(static_cast<unsigned char>(ch)));
    constexpr std::string_view app = "application/", suffix = "+json";
    if (media == "application/json")
        return true;
    return media.size() > app.size() + suffix.size() && media.compare(0, app.size(), app) == 0 &&
           media.compare(media.size() - suffix.size(), suffix.size(), suffix) == 0 &&
           media.find('/', app.size()) == std::string::npos;
}

bool body_acceptable(const Route& route, const httplib::Request& req, httplib::Response& res,
                     const ApiContext& ctx) {
    if (route.body == BodyKind::json_doc) {
        if (req.body.size() > ctx.settings.json_body_limit) {
            send_problem(res,
                         Problem::at(ProblemCode::payload_too_large, "",
                                     "JSON bodies are limited to " +
                                         std::to_string(ctx.settings.json_body_limit) + " bytes"));
            return false;
        }
        const std::string type = req.get_header_value("Content-Type");
        if ((!req.body.empty() || !type.empty()) && !is_json_media_type(type)) {
            send_problem(res,
                         Problem::at(ProblemCode::unsupported_media_type, "/header/Content-Type",
                                     "expected application/json or application/*+json"));
            return false;
        }
    } else if (route.body == BodyKind::multipart && !req.is_multipart_form_data()) {
        send_problem(res, Problem::at(ProblemCode::unsupported_media_type, "/header/Content-Type",
                                      "expected multipart/form-data"));
        return false;
    }
    return true;
}

void count_status(ApiContext& ctx, int status) {
    const int cls = status / 100;
    if (cls >= 1 && cls <= 5)
        ctx.metrics.http_status_class[static_cast<size_t>(cls)].fetch_add(1);
}

// Runs when the headers are in, before httplib reads the body: the route (404, or 405 with Allow
// when the path exists under other methods), the token, the body's declared size against its
// route's limit, and the content type. Anything refused here is answered without reading the
// body, and the connection then closes (the unread body is not a request).
httplib::Server::HandlerResponse gate(const std::vector<CompiledRoute>& routes,
                                      const httplib::Request& req, httplib::Response& res,
                                      ApiContext& ctx) {
    const RouteMatch match =
        match_route(routes, req.method == "HEAD" ? std::string_view("GET") : req.method, req.path);
    const CompiledRoute* found = match.found;
    const std::vector<std::string>& allowed = match.allowed;
    std::string encoding = req.get_header_value("Transfer-Encoding");
    for (char& ch : encoding)
        ch = static_cast<char>(std::tolower(static_cast<unsigned char>(ch)));
    const bool chunked = encoding.find("chunked") != std::string::npos;
    const std::string length_text = req.get_header_value("Content-Length");
    char* end = nullptr;
    const unsigned long long length = std::strtoull(length_text.c_str(), &end, 10);
    const bool length_ok = length_text.empty() || (end && *end == '\0');
    const bool has_body = chunked || !length_ok || length > 0;
    auto refuse = [&](const Problem& p) {
        send_problem(res, p);
        if (has_body) {
            res.set_header("Connection", "close");
            request_connection_close();
        }
        if (found)
            ctx.metrics.http(found->index).observe(0.0);
        else
            ctx.metrics.http_unmatched().observe(0.0);
        count_status(ctx, res.status);
        return httplib::Server::HandlerResponse::Handled;
    };
    if (!found && allowed.empty())
        return refuse(
            Problem::at(ProblemCode::not_found, "", "no route for " + req.method + " " + req.path));
    if (!found) {
        std::string allow;
        for (const auto& m : allowed)
            allow += (allow.empty() ? "" : ", ") + m + (m == "GET" ? ", HEAD" : "");
        res.set_header("Allow", allow);
        return refuse(
            Problem::at(ProblemCode::method_not_allowed, "",
                        req.method + " is not allowed on " + req.path + "; allowed: " + allow));
    }
    const Route& route = *found->route;
    if (!authorized(route, req, res, ctx)) {
        // authorized() wrote the problem; keep it and only add the close.
        if (has_body) {
            res.set_header("Connection", "close");
            request_connection_close();
        }
        ctx.metrics.http(found->index).observe(0.0);
        count_status(ctx, res.status);
        return httplib::Server::HandlerResponse::Handled;
    }
    const bool multipart = route.body == BodyKind::multipart;
    const std::size_t limit =
        multipart ? ctx.settings.upload_body_limit : ctx.settings.json_body_limit;
    if (chunked && !multipart)
        return refuse(Problem::at(ProblemCode::length_required, "/header/Content-Length",
                                  "this route takes a body with a Content-Length, not chunked"));
    if (!length_ok)
        return refuse(Problem::at(ProblemCode::bad_request, "/header/Content-Length",
                                  "Content-Length must be a decimal byte count"));
    if (length > limit)
        return refuse(Problem::at(ProblemCode::payload_too_large, "",
                                  std::string(multipart ? "uploads" : "JSON bodies") +
                                      " are limited to " + std::to_string(limit) +
                                      " bytes; this one declares " + std::to_string(length)));
    const std::string type = req.get_header_value("Content-Type");
    if (route.body == BodyKind::json_doc && (has_body || !type.empty()) &&
        !is_json_media_type(type))
        return refuse(Problem::at(ProblemCode::unsupported_media_type, "/header/Content-Type",
                                  "expected application/json or application/*+json"));
    if (multipart && type.rfind("multipart/form-data", 0) != 0)
        return refuse(Problem::at(ProblemCode::unsupported_media_type, "/header/Content-Type",
                                  "expected multipart/form-data"));
    return httplib::Server::HandlerResponse::Unhandled;
}

// httplib's own statuses (a request line over its limit, a bad range, ...) as problem codes.
ProblemCode code_for_status(int status) {
    switch (status) {
    case 413:
        return ProblemCode::payload_too_large;
    case 414:
        return ProblemCode::uri_too_long;
    case 416:
        return ProblemCode::range_not_satisfiable;
    default:
        return status >= 500 ? ProblemCode::internal : ProblemCode::bad_request;
    }
}

} // namespace

void register_routes(httplib::Server& server, ApiContext& ctx) {
    const auto& table = route_table();
    auto compiled = std::make_shared<const std::vector<CompiledRoute>>(compile_routes(table));
    server.set_pre_routing_handler(httplib::Server::HandlerWithResponse(
        [compiled, &ctx](const httplib::Request& req, httplib::Response& res) {
            return gate(*compiled, req, res, ctx);
        }));
    for (size_t index = 0; index < table.size(); ++index) {
        const Route& route = table[index];
        auto wrapped = [&route, &ctx, index](const httplib::Request& req, httplib::Response& res) {
            const auto t0 = std::chrono::steady_clock::now();
            try {
                if (authorized(route, req, res, ctx) && body_acceptable(route, req, res, ctx))
                    route.handler(req, res, ctx);
            } catch (const std::exception& e) {
                // Handlers report errors as problems; reaching here is a bug, not user input.
                send_problem(res, Problem::of(ProblemCode::internal,
                                              std::string("unexpected: ") + e.what()));
            }
            const double dt =
                std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
            ctx.metrics.http(index).observe(dt);
            count_status(ctx, res.status);
        };
        const std::string pattern = path_regex(route.path);
        const std::string method = route.method;
        if (method == "GET")
            server.Get(pattern, wrapped);
        else if (method == "POST")
            server.Post(pattern, wrapped);
        else if (method == "PUT")
            server.Put(pattern, wrapped);
        else if (method == "DELETE")
            server.Delete(pattern, wrapped);
        else if (method == "PATCH")
            server.Patch(pattern, wrapped);
    }
    // Requests no route took (404), bodies over the payload limit (413) and httplib's own 400s
    // get the same problem JSON as everything else.
    server.set_error_handler(httplib::Server::HandlerWithResponse(
        [&ctx](const httplib::Request& req, httplib::Response& res) {
            if (!res.body.empty())
                return httplib::Server::HandlerResponse::Unhandled;
            if (res.status == 404) {
                send_problem(res, Problem::at(ProblemCode::not_found, "",
                                              "no route for " + req.method + " " + req.path));
            } else if (res.status == 413) {
                send_problem(res, Problem::at(ProblemCode::payload_too_large, "",
                                              "request bodies are limited to " +
                                                  std::to_string(ctx.settings.upload_body_limit) +
                                                  " bytes"));
            } else {
                // The body's status is the one on the wire, whatever httplib chose.
                const int status = res.status;
                Problem p = Problem::of(code_for_status(status), "HTTP " + std::to_string(status) +
                                                                     " from the request parser");
                p.status_override = status;
                send_problem(res, p);
            }
            ctx.metrics.http_unmatched().observe(0.0);
            count_status(ctx, res.status);
            return httplib::Server::HandlerResponse::Handled;
        }));
    server.set_exception_handler(
        [](const httplib::Request&, httplib::Response& res, std::exception_ptr) {
            send_problem(res, Problem::of(ProblemCode::internal, "unexpected server error"));
        });
}

} // namespace sowsim::api
