#include "api/problem.hpp"

#include <nlohmann/json.hpp>

namespace sowsim::api {

const std::vector<ProblemKind>& problem_kinds() {
    // The sowsim::ErrorCode rows first (a unit test checks that each code has one), then the
    // HTTP-only ones. 400 = the request cannot be read; 422 = it was read and is invalid.
    static const std::vector<ProblemKind> kinds = {
        {"invalid_json", 400, "Malformed JSON"},
        {"schema_violation", 422, "Document does not match its schema"},
        {"invalid_value", 422, "Invalid value"},
        {"unstable_time_step", 422, "Time step above the stability limit"},
        {"unsupported", 422, "Not supported"},
        {"simulation_diverged", 422, "Simulation diverged"},
        {"cancelled", 409, "Cancelled"},
        {"not_found", 404, "Not found"},
        {"conflict", 409, "Conflict"},
        {"io_error", 500, "Storage error"},
        {"internal", 500, "Internal error"},
        {"bad_request", 400, "Bad request parameter"},
        {"unauthorized", 401, "Missing or invalid bearer token"},
        {"forbidden", 403, "Token not valid for this route"},
        {"payload_too_large", 413, "Request body too large"},
        {"unsupported_media_type", 415, "Unsupported content type"},
        {"method_not_allowed", 405, "Method not allowed"},
        {"already_completed", 409, "Job already completed"},
        {"idempotency_conflict", 409, "Idempotency-Key reused with a different body"},
        {"not_ready", 503, "Service not ready"},
        {"lease_expired", 409, "Lease expired"},
        {"length_required", 411, "Content-Length required"},
        {"too_many_connections", 503, "Too many connections"},
        {"uri_too_long", 414, "Request line too long"},
        {"range_not_satisfiable", 416, "Range not satisfiable"},
    };
    return kinds;
}

const ProblemKind& problem_kind(std::string_view code) {
    for (const ProblemKind& k : problem_kinds())
        if (code == k.code)
            return k;
    for (const ProblemKind& k : problem_kinds())
        if (std::string_view(k.code) == "internal")
            return k;
    return problem_kinds().front();
}

const ProblemKind& problem_kind(ErrorCode code) {
    return problem_kind(to_string(code));
}

Problem Problem::from(const Error& error) {
    Problem p;
    p.code = to_string(error.code);
    p.detail = error.message;
    p.errors = error.fields;
    return p;
}

Problem Problem::of(std::string code, std::string detail, std::vector<FieldError> errors) {
    Problem p;
    p.code = std::move(code);
    p.detail = std::move(detail);
    p.errors = std::move(errors);
    return p;
}

Problem Problem::at(std::string code, std::string path, std::string message) {
    Problem p;
    p.code = std::move(code);
    p.detail = message;
    p.errors.push_back({std::move(path), std::move(message)});
    return p;
}

std::string Problem::to_json() const {
    const ProblemKind& kind = problem_kind(code);
    nlohmann::json j;
    j["type"] = std::string("urn:sowsim:problem:") + kind.code;
    j["title"] = kind.title;
    j["status"] = status();
    j["detail"] = detail.empty() ? std::string(kind.title) : detail;
    nlohmann::json errs = nlohmann::json::array();
    for (const FieldError& f : errors)
        errs.push_back({{"path", f.path}, {"message", f.message}});
    j["errors"] = std::move(errs);
    return j.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace);
}

} // namespace sowsim::api
