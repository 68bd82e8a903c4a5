// sowsim::api internal — what the job-group resources (sweeps, trade studies, calibrations) share:
// the Idempotency-Key header, the base document (a stored calibration's id resolved as
// POST /v1/jobs resolves it, then validated), one job row per generated document, the create's
// answer, and the keyset list's query and page. Each resource keeps only what is its own: how
// its request expands into documents, its store calls and its JSON view.
#pragma once

#include "api/context.hpp"

#include <initializer_list>
#include <optional>
#include <string>
#include <string_view>

namespace sowsim::api {

// The Idempotency-Key header: {ok, nullopt} when absent; ok false when it is malformed and a 400
// problem naming /header/Idempotency-Key was sent.
struct IdempotencyHeader {
    bool ok = true;
    std::optional<std::string> key;
};
IdempotencyHeader read_idempotency_key(const httplib::Request& req, httplib::Response& res);

// An error of a nested document moved under `prefix` ("/base"): its paths, and its message led
// by `what` when given; an error with no field gets one at the prefix.
Error under(Error e, const std::string& prefix, const std::string& what = {});

// How a group's base names the fidelity its runs use.
enum class BaseLevel {
    base_decides, // every run keeps the base's fidelity (sweeps): a calibration needs analytic
    runs_decide,  // each run sets its own fidelity (trade studies): the runs' plan decides
};

// The base document of a group: a stored calibration's id in "calibration" replaced by its
// coefficients (resolve_calibration_in), then scene::parse_job_document through the validate
// bridge. Returns the canonical document; errors are placed under /base.
Result<std::string> group_base(ApiContext& ctx, const json& base, BaseLevel level);

// One job row of a generated document: validated and canonicalised, indexed fields kept.
// Errors are the validator's, unprefixed (the caller knows which run it was).
Result<db::NewJob> group_job(ApiContext& ctx, const std::string& document);

// The job row of a validated document: its canonical text, the indexed fields the validator
// read, and the body hash; POST /v1/jobs and the groups alike.
db::NewJob job_row(ValidatedJob validated, int max_attempts);

// The create's answer: 201 (new) or 200 (an earlier request with the same key) with Location and
// the rendered record. A store conflict on a keyed request is 409 idempotency_conflict.
void send_group_created(httplib::Response& res, bool created, const std::string& location,
                        const json& body);
void send_group_create_error(httplib::Response& res, const Error& error,
                             const std::optional<std::string>& key);

// A group list's query: ?state (one of `states`), ?limit (1..500, default 50), ?cursor (issued by
// this list, tagged with `cursor_tag`) and the resource's own filters (`filters`); anything else
// is a 400. nullopt when a problem was sent.
struct GroupListQuery {
    std::optional<std::string> state;
    int limit = 50;
    std::optional<std::int64_t> before_seq;
};
std::optional<GroupListQuery> read_group_list_query(const httplib::Request& req,
                                                    httplib::Response& res,
                                                    std::string_view cursor_tag,
                                                    std::initializer_list<const char*> states,
                                                    std::initializer_list<const char*> filters);
// {"items": items, "next_cursor": cursor or null}
json group_page_json(json items, const std::optional<std::int64_t>& next_before_seq,
                     std::string_view cursor_tag);

} // namespace sowsim::api
