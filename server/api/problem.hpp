// sowsim::api — problem details (RFC 9457) for every error the HTTP layer sends.
//
// SOWSIM_PROBLEMS is the one table of problem codes: every sowsim::ErrorCode (a missing row does
// not compile, see problem_code(ErrorCode)) plus the codes that exist only at the HTTP level.
// Handlers name a code by its ProblemCode enumerator, so a misspelt code is a compile error, not
// a 500 at run time; problem.cpp renders the bodies and openapi.cpp lists the table. Bodies are
// application/problem+json:
//   {"type": "urn:sowsim:problem:<code>", "title", "status", "detail", "errors": [{path, message}]}
#pragma once

#include "sowsim/common/result.hpp"

#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

namespace sowsim::api {

// X(code, HTTP status, title). 400 = the request cannot be read; 422 = it was read and is invalid.
// The ErrorCode rows come first, in ErrorCode order.
#define SOWSIM_PROBLEMS(X)                                                                         \
    X(invalid_json, 400, "Malformed JSON")                                                         \
    X(schema_violation, 422, "Document does not match its schema")                                 \
    X(invalid_value, 422, "Invalid value")                                                         \
    X(unstable_time_step, 422, "Time step above the stability limit")                              \
    X(unsupported, 422, "Not supported")                                                           \
    X(simulation_diverged, 422, "Simulation diverged")                                             \
    X(cancelled, 409, "Cancelled")                                                                 \
    X(not_found, 404, "Not found")                                                                 \
    X(conflict, 409, "Conflict")                                                                   \
    X(io_error, 500, "Storage error")                                                              \
    X(storage_full, 507, "Insufficient storage")                                                   \
    X(internal, 500, "Internal error")                                                             \
    X(bad_request, 400, "Bad request parameter")                                                   \
    X(unauthorized, 401, "Missing or invalid bearer token")                                        \
    X(forbidden, 403, "Token not valid for this route")                                            \
    X(payload_too_large, 413, "Request body too large")                                            \
    X(unsupported_media_type, 415, "Unsupported content type")                                     \
    X(method_not_allowed, 405, "Method not allowed")                                               \
    X(already_completed, 409, "Job already completed")                                             \
    X(idempotency_conflict, 409, "Idempotency-Key reused with a different body")                   \
    X(not_ready, 503, "Service not ready")                                                         \
    X(lease_expired, 409, "Lease expired")                                                         \
    X(length_required, 411, "Content-Length required")                                             \
    X(too_many_connections, 503, "Too many connections")                                           \
    X(uri_too_long, 414, "Request line too long")                                                  \
    X(range_not_satisfiable, 416, "Range not satisfiable")

enum class ProblemCode {
#define SOWSIM_PROBLEM_ENUM(code, status, title) code,
    SOWSIM_PROBLEMS(SOWSIM_PROBLEM_ENUM)
#undef SOWSIM_PROBLEM_ENUM
};

struct ProblemKind {
    ProblemCode code;
    const char* name; // the code as it appears in the type URN
    int status;
    const char* title;
};

// The whole table in enum order, for tests and for the OpenAPI document.
std::span<const ProblemKind> problem_kinds();
const ProblemKind& problem_kind(ProblemCode code);
// The code named in a stored error document (a worker's failure report); nullopt if unknown.
std::optional<ProblemCode> problem_code_named(std::string_view name);

// Each ErrorCode has the problem code of the same name; a code added to SOWSIM_ERROR_CODES
// without a row in SOWSIM_PROBLEMS fails to compile here.
constexpr ProblemCode problem_code(ErrorCode code) {
    switch (code) {
#define SOWSIM_PROBLEM_OF_ERROR(id)                                                                \
    case ErrorCode::id:                                                                            \
        return ProblemCode::id;
        SOWSIM_ERROR_CODES(SOWSIM_PROBLEM_OF_ERROR)
#undef SOWSIM_PROBLEM_OF_ERROR
    }
    return ProblemCode::internal;
}

struct Problem {
    ProblemCode code = ProblemCode::internal;
    std::string detail;
    std::vector<FieldError> errors;
    int status_override = 0; // an HTTP status the table has no row for (httplib's own errors)

    static Problem from(const Error& error);
    static Problem of(ProblemCode code, std::string detail, std::vector<FieldError> errors = {});
    static Problem at(ProblemCode code, std::string path, std::string message);
    int status() const { return status_override ? status_override : problem_kind(code).status; }
    std::string to_json() const;
};

} // namespace sowsim::api
