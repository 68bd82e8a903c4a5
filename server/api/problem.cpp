#include "api/problem.hpp"

#include <nlohmann/json.hpp>

namespace sowsim::api {

namespace {
constexpr ProblemKind k_kinds[] = {
#define SOWSIM_PROBLEM_ROW(code, status, title) {ProblemCode::code, #code, status, title},
    SOWSIM_PROBLEMS(SOWSIM_PROBLEM_ROW)
#undef SOWSIM_PROBLEM_ROW
};
} // namespace

std::span<const ProblemKind> problem_kinds() {
    return k_kinds;
}

const ProblemKind& problem_kind(ProblemCode code) {
    return k_kinds[static_cast<std::size_t>(code)];
}

std::optional<ProblemCode> problem_code_named(std::string_view name) {
    for (const ProblemKind& k : k_kinds)
        if (name == k.name)
            return k.code;
    return std::nullopt;
}

Problem Problem::from(const Error& error) {
    Problem p;
    p.code = problem_code(error.code);
    p.detail = error.message;
    p.errors = error.fields;
    return p;
}

Problem Problem::of(ProblemCode code, std::string detail, std::vector<FieldError> errors) {
    Problem p;
    p.code = code;
    p.detail = std::move(detail);
    p.errors = std::move(errors);
    return p;
}

Problem Problem::at(ProblemCode code, std::string path, std::string message) {
    Problem p;
    p.code = code;
    p.detail = message;
    p.errors.push_back({std::move(path), std::move(message)});
    return p;
}

std::string Problem::to_json() const {
    const ProblemKind& kind = problem_kind(code);
    nlohmann::json j;
    j["type"] = std::string("urn:sowsim:problem:") + kind.name;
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
