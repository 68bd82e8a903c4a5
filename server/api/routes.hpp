// sowsim::api — the HTTP layer: the route table and the handlers behind it.
//
// Every route is one row of the table returned by route_table(): method, path template, auth
// kind, body kind, request and response schema names, summary and handler. Both the cpp-httplib
// registration (register_routes) and the OpenAPI 3.1 document (openapi_json) are generated from
// that table, so they cannot drift. Path templates use OpenAPI's {name} syntax; a parameter may
// carry its own regex ("{path:.+}"); the default is one URL segment. Each REST resource lives in
// its own *_resource.cpp that contributes its rows. Handlers get the shared ApiContext (store,
// settings, metrics) and answer JSON or problem details; they never throw across this layer.
#pragma once

#include <functional>
#include <string>
#include <vector>

namespace httplib {
struct Request;
struct Response;
class Server;
} // namespace httplib

namespace sowsim::api {

class ApiContext;

// none: anyone (GETs of /v1 data still need a read token unless --public-read; see
// route_table.cpp); client: the submit scope; worker: the worker scope; admin: the admin scope.
enum class Auth { none, client, worker, admin };
enum class BodyKind { none, json_doc, multipart };
// The success answers a route declares: ok 200; created 201; created_or_replayed 201 for a new
// resource and 200 when an Idempotency-Key replays an earlier one; no_content 204.
enum class Success { ok, created, created_or_replayed, no_content };

using Handler = std::function<void(const httplib::Request&, httplib::Response&, ApiContext&)>;

struct Route {
    const char* method; // "GET", "POST", "DELETE"
    const char* path;   // OpenAPI template, e.g. "/v1/jobs/{id}"
    Auth auth = Auth::none;
    BodyKind body = BodyKind::none;
    // The body's and the success answer's schema: "<file>" for schemas/<file>.schema.json, or
    // "<file>/<def>" for one of its $defs (service/job_list); "" when the route has none.
    const char* request_schema;
    const char* response_schema;
    const char* summary;
    const char* produces; // success content type
    const char* query;    // documented query parameters, comma-separated ("" when none)
    Handler handler;
    Success success = Success::ok;
};

// The one table. Order matters only where templates overlap (first match wins in httplib).
const std::vector<Route>& route_table();

// Each resource file contributes its rows.
void add_job_routes(std::vector<Route>& table);
void add_worker_routes(std::vector<Route>& table);
void add_result_routes(std::vector<Route>& table);
void add_trace_routes(std::vector<Route>& table);
void add_geometry_routes(std::vector<Route>& table);
void add_system_routes(std::vector<Route>& table);
void add_static_routes(std::vector<Route>& table);
void add_sweep_routes(std::vector<Route>& table);
void add_analysis_routes(std::vector<Route>& table);
void add_schedule_routes(std::vector<Route>& table);
void add_token_routes(std::vector<Route>& table);
void add_checkpoint_routes(std::vector<Route>& table);
void add_trade_study_routes(std::vector<Route>& table);
void add_calibration_routes(std::vector<Route>& table);

// "/v1/jobs/{id}" -> "/v1/jobs/([^/]+)"; "{path:.+}" -> "(.+)"; literal parts regex-escaped.
std::string path_regex(const std::string& path_template);
// "/static/{path:.+}" -> "/static/{path}"; names of the parameters in order.
std::string openapi_path(const std::string& path_template);
std::vector<std::string> path_parameters(const std::string& path_template);

// Registers every row on the server, wrapping each handler with auth, body limits, latency
// metrics and exception-to-problem translation; also sets the 404/413 error handler.
void register_routes(httplib::Server& server, ApiContext& context);

// A GET of /v1 data (everything under /v1 but the API description and the schemas) needs the
// read scope unless the server runs with --public-read; /healthz, /readyz, /metrics and the
// dashboard's files stay open.
bool needs_read_scope(const Route& route);

// The OpenAPI 3.1 document generated from the table.
std::string openapi_json(const std::string& server_url);

} // namespace sowsim::api
