// sowsim::api internal — what every handler shares: the store, the settings, the metrics, the
// bridges into sim_core (scene validation, trace reading) and the JSON/problem helpers.
#pragma once

#include "api/access.hpp"
#include "api/metrics.hpp"
#include "api/problem.hpp"
#include "db/store.hpp"

#include <atomic>
#include <cstdint>
#include <functional>
#include <initializer_list>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

namespace httplib {
struct Request;
struct Response;
} // namespace httplib

namespace sowsim::api {

using json = nlohmann::json;

struct ApiSettings {
    db::Millis lease_ms = 30000;
    int max_attempts = 3;
    std::string trace_dir;  // DATA/traces
    std::string static_dir; // the dashboard
    std::string schema_dir; // schemas/*.schema.json, served under /v1/schemas/
    std::size_t json_body_limit = 1u << 20;
    std::size_t upload_body_limit = 64u << 20;
    db::Millis max_lease_wait_ms = 30000;
    std::string client_token;   // the token file's: read + submit
    std::string worker_token;   // the token file's: worker
    bool public_read = false;   // --public-read: GETs of /v1 data need no token
    bool durable_traces = true; // fsync trace files before rename
};

// A job document as the validator accepted it: the canonical text (defaults filled, compact) and
// the fields a job row indexes, so the route does not parse the canonical text again.
struct ValidatedJob {
    std::string canonical;
    std::string device;
    std::string fidelity;
    std::optional<std::string> name; // nullopt: the document has no "name" ("" is a name)
    std::vector<std::string> tags;
    int priority = 0;
};

// Bridges into sim_core, injected by the process shell so that this layer compiles and is tested
// without them. Each returns a Result whose errors carry JSON-pointer paths.
struct Bridges {
    // Validates a job document (scene::parse_job_document): its canonical JSON and the fields
    // the store indexes, read in the validator's one parse.
    std::function<Result<ValidatedJob>(std::string_view)> validate_job;
    // Validates a result document against schemas/result.schema.json and returns the text to
    // store (as sent); the document as validated is moved into *parsed (so it is parsed once).
    // Empty: only parsed.
    std::function<Result<std::string>(std::string_view, json* parsed)> validate_result;
    // Trace reading on the file's bytes (sowsim::trace); empty when the module is absent.
    std::function<Result<std::string>(const std::string& bytes)> list_datasets;
    std::function<Result<std::string>(const std::string& bytes, const std::string& path,
                                      std::int64_t start, std::int64_t count)>
        read_dataset;
    // XDMF sidecar of a trace's particle frames (trace::write_xdmf): the HDF5 file's name beside
    // it and the replicate; not_found when the trace has no frames.
    std::function<Result<std::string>(const std::string& bytes, const std::string& h5_file,
                                      int replicate)>
        trace_xdmf;
    // The meter geometry of a job document (app/geometry_bridge.hpp): format "json",
    // "stl_binary" (one part) or "stl_ascii" (one part or all), parts placed at t_s.
    std::function<Result<std::string>(std::string_view document, std::string_view format,
                                      std::string_view part, double t_s)>
        job_geometry;
    // Validates a sweep request against schemas/sweep.schema.json (structure only; the base
    // document's semantics go through validate_job).
    std::function<Result<std::string>(std::string_view)> validate_sweep;
    // Validates a trade-study request against schemas/trade_study.schema.json and fills its
    // defaults (the base document's semantics go through validate_job).
    std::function<Result<std::string>(std::string_view)> validate_trade_study;
    // Designed sweeps (sowsim::doe JSON entry points); empty when the module is absent.
    std::function<Result<std::string>(std::string_view)> expand_design;
    std::function<Result<std::string>(std::string_view base, std::string_view run)> apply_factors;
    std::function<Result<std::string>(std::string_view spec, std::string_view run_table)>
        analyze_sweep;
    std::function<Result<std::string>(std::string_view)> analyze_table;
    // Calibrations (sowsim/runner/calibration.hpp): a request -> its DEM runs; the stored spec and
    // the finished runs -> the fitted calibration document.
    std::function<Result<std::string>(std::string_view)> plan_calibration;
    std::function<Result<std::string>(std::string_view spec, std::string_view runs)>
        fit_calibration;
    // Cron (server/cron.hpp): the first firing strictly after `after_ms`; errors name
    // "cron"/"timezone" fields.
    std::function<Result<db::Millis>(const std::string& cron, const std::string& timezone,
                                     db::Millis after_ms)>
        next_fire;
};

class ApiContext {
public:
    ApiContext(db::Store& store_ref, ApiSettings s, Bridges b);
    db::Store& store;
    ApiSettings settings;
    Bridges bridges;
    Metrics metrics;
    TokenRegistry tokens;
    std::atomic<bool> shutting_down{false};
    std::string public_url; // "http://127.0.0.1:8080", for the OpenAPI servers entry
};

// ---- replies ----
void send_json(httplib::Response& res, int status, const json& body);
// An answer whose JSON text is already rendered.
void send_json_text(httplib::Response& res, int status, std::string body);
void send_problem(httplib::Response& res, const Problem& problem);
void send_error(httplib::Response& res, const Error& error);

// ---- request bodies ----
// Parses the body as one JSON value; a problem naming the offset otherwise.
std::optional<json> parse_json_body(const httplib::Request& req, httplib::Response& res);

// Reads one JSON object field by field, collecting errors with JSON-pointer paths, and reports the
// fields it did not read as unknown. Use: r.str("worker_id", true) ...; if (!r.finish(res)) return;
class ObjectReader {
public:
    ObjectReader(const json& object, std::string base_path);
    std::optional<std::string> str(const char* key, bool required, std::size_t max_len = 256);
    std::optional<std::int64_t> integer(const char* key, bool required, std::int64_t min,
                                        std::int64_t max);
    std::optional<double> number(const char* key, bool required, double min, double max);
    std::optional<bool> boolean(const char* key, bool required);
    const json* array(const char* key, bool required, std::size_t max_items);
    const json* object(const char* key, bool required);
    const json* any(const char* key, bool required);
    std::string path(const char* key) const { return base_ + "/" + key; }
    void add_error(std::string path, std::string message) {
        errors_.push_back({std::move(path), std::move(message)});
    }
    std::vector<FieldError>& errors() { return errors_; }
    // Adds unknown-field errors; sends a 422 problem and returns false if anything was wrong.
    bool finish(httplib::Response& res);
    // For nested objects: adds unknown-field errors and hands all errors to the parent.
    void finish_into(ObjectReader& parent);

private:
    void add_unknown_fields();
    const json* field(const char* key, bool required);
    const json& object_;
    std::string base_;
    std::vector<std::string> seen_;
    std::vector<FieldError> errors_;
    bool not_object_ = false;
};

// Reads a multipart form (the worker protocol's uploads) field by field, collecting errors with
// "/<field>" paths: a part not in `fields` or `repeated` is unknown, a part of `fields` sent twice
// is refused (which copy would count is not the sender's to guess), a required one must be
// non-empty; the parts of `repeated` (one per item of a batch) come in the order sent.
// Use: FormReader f(req, {"job_id", ...}); auto id = f.required("job_id"); if (!f.finish(res))
// return;
class FormReader {
public:
    FormReader(const httplib::Request& req, std::initializer_list<const char*> fields,
               std::initializer_list<const char*> repeated = {});
    // The part's bytes; empty with an "is required" error when it is absent or empty.
    std::string required(const char* name);
    // The part's bytes when it was sent (it may be empty).
    const std::string* optional(const char* name) const;
    // Every copy of a repeated part, in the order sent.
    std::vector<const std::string*> all(const char* name) const;
    // A required decimal integer in [min, max] (no sign, space or other text around it); `what`
    // completes "must be ..." in its error.
    std::optional<std::int64_t> integer(const char* name, std::int64_t min, std::int64_t max,
                                        const char* what);
    // A required finite decimal number in [min, max].
    std::optional<double> number(const char* name, double min, double max, const char* what);
    void add_error(std::string path, std::string message) {
        errors_.push_back({std::move(path), std::move(message)});
    }
    bool ok() const { return errors_.empty(); }
    // For checks shared with the JSON readers, which collect into a vector of their own.
    std::vector<FieldError>& errors() { return errors_; }
    // Sends a 422 schema_violation naming every error and returns false if anything was wrong.
    bool finish(httplib::Response& res);

private:
    const httplib::Request& req_;
    std::vector<FieldError> errors_;
};

// ---- rendering ----
std::string rfc3339(db::Millis ms);
// One CSV cell (RFC 4180 quoting of any text with a comma, quote or line break, a dumped array
// or object included; null empty; doubles with `significant_digits`: 10 for the analysis tables,
// 17 where a value must read back exactly).
std::string csv_cell(const json& v, int significant_digits = 10);
std::optional<db::Millis> parse_rfc3339(std::string_view text);
json job_json(const db::JobRecord& job, bool with_document);
// job_json's text, with the stored document spliced in as it is: it is the canonical compact
// JSON the submit validated, so parsing and serialising it again per answer only reproduces it.
std::string job_json_text(const db::JobRecord& job, bool with_document);
// A job group's (sweep, trade study, calibration) progress: total, terminal, by_state, fraction.
json progress_json(const std::vector<std::pair<db::JobState, std::int64_t>>& by_state,
                   std::int64_t total);
json error_object_json(const std::optional<std::string>& error_json);

// ---- cursors: opaque base64url of a small JSON array ----
std::string encode_cursor(const json& values);
std::optional<json> decode_cursor(std::string_view cursor);

// ---- query strings ----
std::optional<int> parse_limit(const httplib::Request& req, httplib::Response& res, int dflt,
                               int max);
std::optional<std::string> query(const httplib::Request& req, const char* name);
// 400 problem naming the first query parameter not in `known`.
bool reject_unknown_params(const httplib::Request& req, httplib::Response& res,
                           std::initializer_list<const char*> known);

// Whether text has the shape of a job id ("j_" and 13 Crockford base32 digits, see db::next_id);
// checked before an id reaches a file name or a query.
bool is_job_id(std::string_view text);

// The request gate (route_table.cpp) answers some requests before their body is read (wrong
// token, body over its limit, no route): the bytes left on the connection are not a request, so
// the connection must close after the answer. The connection loop (app/http_server.cpp) takes
// the flag after each request; it is per thread, as httplib serves a request on one thread.
void request_connection_close();
bool take_connection_close();

// SHA-256 hex digest (idempotency body hashes, trace checksums).
std::string sha256_hex(std::string_view data);

} // namespace sowsim::api
