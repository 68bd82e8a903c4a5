// /v1/jobs: submit (idempotent with Idempotency-Key), get, list, cancel, events.
#include "api/calibrations.hpp"
#include "api/job_group.hpp"
#include "api/context.hpp"
#include "api/job_end.hpp"
#include "api/routes.hpp"

#include <httplib.h>

namespace sowsim::api {
namespace {

void submit_job(const httplib::Request& req, httplib::Response& res, ApiContext& ctx) {
    const IdempotencyHeader header = read_idempotency_key(req, res);
    if (!header.ok)
        return;
    const std::optional<std::string>& key = header.key;
    if (!ctx.bridges.validate_job) {
        send_problem(res, Problem::of(ProblemCode::not_ready,
                                      "job validation is not available in this build"));
        return;
    }
    // Only a document naming a calibration is rewritten, and finding out costs a whole JSON
    // parse before the validator's own. Without a \u escape anywhere, such a document has the
    // key spelled out, so a body without it goes to the validator as it came.
    const bool may_name_calibration = req.body.find("\"calibration\"") != std::string::npos ||
                                      req.body.find("\\u") != std::string::npos;
    auto resolved = may_name_calibration ? resolve_job_calibration(ctx, req.body)
                                         : Result<std::string>(req.body);
    if (!resolved)
        return send_error(res, resolved.error());
    auto validated = ctx.bridges.validate_job(*resolved);
    if (!validated) {
        send_error(res, validated.error());
        return;
    }
    db::NewJob job = job_row(std::move(*validated), ctx.settings.max_attempts);
    job.idempotency_key = key;
    auto out = ctx.store.submit_job(job);
    if (!out) {
        if (out.error().code == ErrorCode::conflict && key) {
            send_problem(res, Problem::at(ProblemCode::idempotency_conflict,
                                          "/header/Idempotency-Key", out.error().message));
        } else {
            send_error(res, out.error());
        }
        return;
    }
    if (out->created)
        ctx.metrics.jobs_submitted.fetch_add(1);
    res.set_header("Location", "/v1/jobs/" + out->job.id);
    send_json_text(res, out->created ? 201 : 200, job_json_text(out->job, true));
}

void get_job(const httplib::Request& req, httplib::Response& res, ApiContext& ctx) {
    auto job = ctx.store.get_job(req.matches[1].str());
    if (!job)
        return send_error(res, job.error());
    send_json_text(res, 200, job_json_text(*job, true));
}

// Only these parameters exist; anything else is a typo the caller should hear about.
bool only_known_params(const httplib::Request& req, httplib::Response& res,
                       std::initializer_list<const char*> known) {
    for (const auto& [name, value] : req.params) {
        bool ok = false;
        for (const char* k : known)
            ok = ok || name == k;
        if (!ok) {
            send_problem(res, Problem::at(ProblemCode::bad_request, "/query/" + name,
                                          "unknown query parameter"));
            return false;
        }
    }
    return true;
}

void list_jobs(const httplib::Request& req, httplib::Response& res, ApiContext& ctx) {
    if (!only_known_params(req, res,
                           {"state", "device", "fidelity", "tag", "sweep_id", "limit", "cursor"}))
        return;
    db::JobQuery q;
    if (auto s = query(req, "state")) {
        q.state = db::parse_job_state(*s);
        if (!q.state) {
            send_problem(
                res,
                Problem::at(
                    ProblemCode::bad_request, "/query/state",
                    "state must be one of queued, leased, running, succeeded, failed, cancelled"));
            return;
        }
    }
    q.device = query(req, "device");
    q.fidelity = query(req, "fidelity");
    q.tag = query(req, "tag");
    q.sweep_id = query(req, "sweep_id");
    auto limit = parse_limit(req, res, 50, 500);
    if (!limit)
        return;
    q.limit = *limit;
    if (auto c = query(req, "cursor")) {
        auto v = decode_cursor(*c);
        if (!v || v->size() != 2 || (*v)[0] != "jobs" || !(*v)[1].is_number_integer()) {
            send_problem(res, Problem::at(ProblemCode::bad_request, "/query/cursor",
                                          "not a cursor this list issued"));
            return;
        }
        q.before_seq = (*v)[1].get<std::int64_t>();
    }
    auto page = ctx.store.list_jobs(q);
    if (!page)
        return send_error(res, page.error());
    json items = json::array();
    for (const auto& j : page->items)
        items.push_back(job_json(j, false));
    json body = {{"items", std::move(items)}, {"next_cursor", nullptr}};
    if (page->next_before_seq)
        body["next_cursor"] = encode_cursor(json::array({"jobs", *page->next_before_seq}));
    send_json(res, 200, body);
}

void cancel_job(const httplib::Request& req, httplib::Response& res, ApiContext& ctx) {
    if (!req.body.empty()) {
        auto body = parse_json_body(req, res);
        if (!body)
            return;
        ObjectReader r(*body, "");
        if (!r.finish(res))
            return; // an empty object is the only body accepted
    }
    auto job = ctx.store.cancel_job(req.matches[1].str());
    if (!job)
        return send_error(res, job.error());
    job_ended(ctx, req.matches[1].str());
    send_json_text(res, 200, job_json_text(*job, true));
}

void job_events(const httplib::Request& req, httplib::Response& res, ApiContext& ctx) {
    auto events = ctx.store.job_events(req.matches[1].str());
    if (!events)
        return send_error(res, events.error());
    json items = json::array();
    for (const auto& e : *events) {
        json detail = json::parse(e.detail_json, nullptr, false);
        items.push_back({{"at", rfc3339(e.at)},
                         {"kind", e.kind},
                         {"detail", detail.is_discarded() ? json::object() : detail}});
    }
    send_json(res, 200, {{"events", std::move(items)}});
}

} // namespace

bool reject_unknown_params(const httplib::Request& req, httplib::Response& res,
                           std::initializer_list<const char*> known) {
    return only_known_params(req, res, known);
}

void add_job_routes(std::vector<Route>& t) {
    t.push_back({"POST", "/v1/jobs", Auth::client, BodyKind::json_doc, "job",
                 "service/job_with_document",
                 "Submit a job document; Idempotency-Key makes retries safe.", "application/json",
                 "", submit_job, Success::created_or_replayed});
    t.push_back({"GET", "/v1/jobs", Auth::none, BodyKind::none, "", "service/job_list",
                 "List jobs, newest first, with filters and cursor pagination.", "application/json",
                 "state,device,fidelity,tag,sweep_id,limit,cursor", list_jobs});
    t.push_back({"GET", "/v1/jobs/{id}", Auth::none, BodyKind::none, "",
                 "service/job_with_document", "One job with its canonical document.",
                 "application/json", "", get_job});
    t.push_back({"POST", "/v1/jobs/{id}/cancel", Auth::client, BodyKind::json_doc,
                 "service/cancel_request", "service/job",
                 "Cancel a job (queued: at once; leased/running: at the next heartbeat).",
                 "application/json", "", cancel_job});
    t.push_back({"GET", "/v1/jobs/{id}/events", Auth::none, BodyKind::none, "",
                 "service/job_events",
                 "The job's history: submitted, leased, lease_expired, retry_scheduled, ...",
                 "application/json", "", job_events});
}

} // namespace sowsim::api
