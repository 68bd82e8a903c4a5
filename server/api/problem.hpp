// sowsim::api — problem details (RFC 9457) for every error the HTTP layer sends.
//
// One table (problem.cpp) maps each problem code — every sowsim::ErrorCode plus the few codes
// that exist only at the HTTP level (unauthorized, payload_too_large, ...) — to its HTTP status
// and title. Bodies are application/problem+json:
//   {"type": "urn:sowsim:problem:<code>", "title", "status", "detail", "errors": [{path, message}]}
#pragma once

#include "sowsim/common/result.hpp"

#include <string>
#include <string_view>
#include <vector>

namespace sowsim::api {

struct ProblemKind {
    const char* code;
    int status;
    const char* title;
};

// The whole table, for tests and for the OpenAPI document.
const std::vector<ProblemKind>& problem_kinds();
const ProblemKind& problem_kind(std::string_view code); // unknown codes map to "internal"
const ProblemKind& problem_kind(ErrorCode code);

struct Problem {
    std::string code = "internal";
    std::string detail;
    std::vector<FieldError> errors;
    int status_override = 0; // an HTTP status the table has no row for (httplib's own errors)

    static Problem from(const Error& error);
    static Problem of(std::string code, std::string detail, std::vector<FieldError> errors = {});
    static Problem at(std::string code, std::string path, std::string message);
    int status() const { return status_override ? status_override : problem_kind(code).status; }
    std::string to_json() const;
};

} // namespace sowsim::api
