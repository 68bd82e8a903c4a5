#include "api/job_group.hpp"
#include "api/calibrations.hpp"

#include <httplib.h>

#include <algorithm>
#include <cstring>
#include <vector>

namespace sowsim::api {

IdempotencyHeader read_idempotency_key(const httplib::Request& req, httplib::Response& res) {
    IdempotencyHeader out;
    if (!req.has_header("Idempotency-Key"))
        return out;
    std::string key = req.get_header_value("Idempotency-Key");
    // A key is compared byte for byte, so invisible characters would make two keys that look
    // alike different ones.
    const bool visible =
        std::all_of(key.begin(), key.end(), [](char ch) { return ch >= 0x21 && ch <= 0x7e; });
    if (key.empty() || key.size() > 200 || !visible) {
        send_problem(res, Problem::at(ProblemCode::bad_request, "/header/Idempotency-Key",
                                      "must be 1 to 200 visible ASCII characters"));
        out.ok = false;
        return out;
    }
    out.key = std::move(key);
    return out;
}

Error under(Error e, const std::string& prefix, const std::string& what) {
    if (!what.empty())
        e.message = what + ": " + e.message;
    for (auto& f : e.fields)
        f.path = prefix + f.path;
    if (e.fields.empty())
        e.fields.push_back({prefix, e.message});
    return e;
}

Result<std::string> group_base(ApiContext& ctx, const json& base, BaseLevel level) {
    if (!ctx.bridges.validate_job)
        return Error{ErrorCode::unsupported, "job validation is not in this build", {}};
    auto resolved = resolve_calibration_in(ctx, base,
                                           level == BaseLevel::base_decides
                                               ? CalibrationLevel::document_fidelity
                                               : CalibrationLevel::any);
    if (!resolved)
        return under(resolved.take_error(), "/base", "base");
    auto validated = ctx.bridges.validate_job(resolved->dump());
    if (!validated)
        return under(validated.take_error(), "/base", "base");
    return std::move(validated->canonical);
}

Result<db::NewJob> group_job(ApiContext& ctx, const std::string& document) {
    auto validated = ctx.bridges.validate_job(document);
    if (!validated)
        return validated.take_error();
    return job_row(std::move(*validated), ctx.settings.max_attempts);
}

db::NewJob job_row(ValidatedJob validated, int max_attempts) {
    db::NewJob job;
    job.device = std::move(validated.device);
    job.fidelity = std::move(validated.fidelity);
    job.name = std::move(validated.name);
    job.tags = std::move(validated.tags);
    job.priority = validated.priority;
    job.max_attempts = max_attempts;
    // The canonical document, not the bytes: key order, spacing and spelled-out defaults do not
    // make a retried submit a different one.
    job.body_hash = sha256_hex(validated.canonical);
    job.document = std::move(validated.canonical);
    return job;
}

void send_group_created(httplib::Response& res, bool created, const std::string& location,
                        const json& body) {
    res.set_header("Location", location);
    send_json(res, created ? 201 : 200, body);
}

void send_group_create_error(httplib::Response& res, const Error& error,
                             const std::optional<std::string>& key) {
    if (error.code == ErrorCode::conflict && key)
        return send_problem(res, Problem::at(ProblemCode::idempotency_conflict,
                                             "/header/Idempotency-Key", error.message));
    send_error(res, error);
}

std::optional<GroupListQuery> read_group_list_query(const httplib::Request& req,
                                                    httplib::Response& res,
                                                    std::string_view cursor_tag,
                                                    std::initializer_list<const char*> states,
                                                    std::initializer_list<const char*> filters) {
    std::vector<const char*> known = {"state", "limit", "cursor"};
    known.insert(known.end(), filters.begin(), filters.end());
    for (const auto& param : req.params) {
        // A named reference, not a structured binding: clang before 16 cannot capture a binding.
        const std::string& name = param.first;
        if (std::none_of(known.begin(), known.end(), [&](const char* k) { return name == k; })) {
            send_problem(res, Problem::at(ProblemCode::bad_request, "/query/" + name,
                                          "unknown query parameter '" + name + "'"));
            return std::nullopt;
        }
    }
    GroupListQuery out;
    auto limit = parse_limit(req, res, 50, 500);
    if (!limit)
        return std::nullopt;
    out.limit = *limit;
    if (auto c = query(req, "cursor")) {
        auto v = decode_cursor(*c);
        if (!v || v->size() != 2 || (*v)[0] != cursor_tag || !(*v)[1].is_number_integer()) {
            send_problem(res, Problem::at(ProblemCode::bad_request, "/query/cursor",
                                          "not a cursor this list issued"));
            return std::nullopt;
        }
        out.before_seq = (*v)[1].get<std::int64_t>();
    }
    out.state = query(req, "state");
    if (out.state && std::none_of(states.begin(), states.end(),
                                  [&](const char* s) { return *out.state == s; })) {
        std::string allowed;
        std::size_t i = 0;
        for (const char* s : states)
            allowed += std::string(i++ == 0 ? "" : i == states.size() ? " or " : ", ") + s;
        send_problem(
            res, Problem::at(ProblemCode::bad_request, "/query/state", "state must be " + allowed));
        return std::nullopt;
    }
    return out;
}

json group_page_json(json items, const std::optional<std::int64_t>& next_before_seq,
                     std::string_view cursor_tag) {
    return {{"items", std::move(items)},
            {"next_cursor",
             next_before_seq
                 ? json(encode_cursor(json::array({std::string(cursor_tag), *next_before_seq})))
                 : json(nullptr)}};
}

} // namespace sowsim::api
