// /v1/trade-studies: create (every rung job queued in one transaction), list, get (progress, the
// rungs, and the analysis once the last rung finished; ?format=csv: the trade table), cancel.
// The analysis is computed by settle_trade_study, which job_ended calls on the paths that end a
// job, never by a read.
#include "api/job_group.hpp"
#include "api/routes.hpp"
#include "api/trade_studies.hpp"

#include <httplib.h>

namespace sowsim::api {
namespace {

struct Expanded {
    json request; // defaults filled, base canonical
    std::vector<db::NewJob> jobs;
    std::vector<std::string> rung_specs;
};

Result<Expanded> expand(ApiContext& ctx, const std::string& body) {
    if (!ctx.bridges.validate_job || !ctx.bridges.validate_trade_study)
        return Error{ErrorCode::unsupported,
                     "trade studies need the scene and schema modules, absent from this build",
                     {}};
    auto checked = ctx.bridges.validate_trade_study(body);
    if (!checked)
        return checked.take_error();
    Expanded out;
    out.request = json::parse(*checked, nullptr, false);
    // Each rung sets its own level, so a calibration id in the base is resolved whatever the
    // base's fidelity, and carried by the analytic rung only (below).
    auto base = group_base(ctx, out.request["base"], BaseLevel::runs_decide);
    if (!base)
        return base.take_error();
    out.request["base"] = json::parse(*base);
    auto plan = plan_trade_study(out.request);
    if (!plan)
        return plan.take_error();
    for (const TradeRungPlan& rung : *plan) {
        const std::string name = rung.document.value("name", std::string());
        json document = rung.document;
        // The calibration sets the analytic level's fill model; a DEM rung has none to set.
        if (document.value("fidelity", std::string("analytic")) != "analytic")
            document.erase("calibration");
        auto job = group_job(ctx, document.dump());
        if (!job) {
            // A rung the job schema or the scene checks refuse: name the request field that
            // made it (the ladder value or the level) and the rung.
            const std::string at = rung.spec.contains("request_path")
                                       ? rung.spec["request_path"].get<std::string>()
                                       : "/levels";
            Error e = job.take_error();
            std::string detail = e.message;
            if (!e.fields.empty())
                detail = e.fields.front().path + ": " + e.fields.front().message;
            return Error::at(ErrorCode::invalid_value, at,
                             "rung '" + name + "' is not a valid job: " + detail);
        }
        out.jobs.push_back(std::move(*job));
        out.rung_specs.push_back(rung.spec.dump());
    }
    return out;
}

json study_json(const db::TradeStudyRecord& s, bool full) {
    json o;
    o["id"] = s.id;
    o["name"] = s.name ? json(*s.name) : json(nullptr);
    o["state"] = s.state;
    o["n_rungs"] = s.n_rungs;
    o["progress"] = progress_json(s.rungs_by_state, s.n_rungs);
    o["created_at"] = rfc3339(s.created_at);
    o["updated_at"] = rfc3339(s.updated_at);
    o["finished_at"] = s.finished_at ? json(rfc3339(*s.finished_at)) : json(nullptr);
    if (full) {
        const json spec = json::parse(s.spec_json, nullptr, false);
        o["spec"] = spec.is_discarded() ? json(nullptr) : spec;
        const json a =
            s.analysis_json ? json::parse(*s.analysis_json, nullptr, false) : json(nullptr);
        o["analysis"] = a.is_discarded() ? json(nullptr) : a;
        const json e = s.analysis_error_json ? json::parse(*s.analysis_error_json, nullptr, false)
                                             : json(nullptr);
        o["analysis_error"] = e.is_discarded() ? json(nullptr) : e;
    }
    const std::string base = "/v1/trade-studies/" + s.id;
    o["links"] = {{"self", base}, {"csv", base + "?format=csv"}, {"cancel", base + "/cancel"}};
    return o;
}

std::vector<TradeRungOutcome> outcomes(const std::vector<db::TradeRungRow>& rows) {
    std::vector<TradeRungOutcome> out;
    for (const auto& r : rows) {
        TradeRungOutcome o;
        o.spec = json::parse(r.spec_json, nullptr, false);
        o.job_id = r.job_id;
        o.state = db::to_string(r.state);
        o.result = r.result_json ? json::parse(*r.result_json, nullptr, false) : json(nullptr);
        if (o.result.is_discarded())
            o.result = nullptr;
        o.error = r.error_json ? json::parse(*r.error_json, nullptr, false) : json(nullptr);
        if (o.error.is_discarded())
            o.error = nullptr;
        out.push_back(std::move(o));
    }
    return out;
}

void create(const httplib::Request& req, httplib::Response& res, ApiContext& ctx) {
    const IdempotencyHeader key = read_idempotency_key(req, res);
    if (!key.ok)
        return;
    auto e = expand(ctx, req.body);
    if (!e)
        return send_error(res, e.error());
    db::NewTradeStudy s;
    if (e->request.contains("name") && e->request["name"].is_string())
        s.name = e->request["name"].get<std::string>();
    s.spec_json = e->request.dump();
    s.idempotency_key = key.key;
    s.body_hash = sha256_hex(json::parse(req.body).dump()); // canonical: sorted keys
    bool created = false;
    const std::size_t n = e->jobs.size();
    auto rec = ctx.store.create_trade_study(s, std::move(e->jobs), e->rung_specs, created);
    if (!rec)
        return send_group_create_error(res, rec.error(), key.key);
    if (created)
        ctx.metrics.jobs_submitted.fetch_add(n);
    send_group_created(res, created, "/v1/trade-studies/" + rec->id, study_json(*rec, true));
}

void get_one(const httplib::Request& req, httplib::Response& res, ApiContext& ctx) {
    if (!reject_unknown_params(req, res, {"format"}))
        return;
    const std::string format = query(req, "format").value_or("json");
    if (format != "json" && format != "csv")
        return send_problem(res, Problem::at(ProblemCode::bad_request, "/query/format",
                                             "format must be json or csv"));
    auto s = ctx.store.get_trade_study(req.matches[1].str());
    if (!s)
        return send_error(res, s.error());
    if (format == "csv") {
        if (!s->analysis_json)
            return send_problem(res, Problem::of(ProblemCode::not_found,
                                                 "no trade table yet: the study is " + s->state));
        res.status = 200;
        res.set_content(trade_table_csv(json::parse(*s->analysis_json)), "text/csv; charset=utf-8");
        return;
    }
    json body = study_json(*s, true);
    auto rows = ctx.store.trade_study_rungs(s->id);
    if (!rows)
        return send_error(res, rows.error());
    json rungs = json::array();
    for (const auto& r : *rows)
        rungs.push_back({{"rung", r.rung},
                         {"job_id", r.job_id},
                         {"state", db::to_string(r.state)},
                         {"spec", json::parse(r.spec_json, nullptr, false)}});
    body["rungs"] = rungs;
    send_json(res, 200, body);
}

void list(const httplib::Request& req, httplib::Response& res, ApiContext& ctx) {
    auto q =
        read_group_list_query(req, res, "trade-studies", {"running", "completed", "cancelled"}, {});
    if (!q)
        return;
    auto page = ctx.store.list_trade_studies(q->state, q->limit, q->before_seq);
    if (!page)
        return send_error(res, page.error());
    json items = json::array();
    for (const auto& s : page->items)
        items.push_back(study_json(s, false));
    send_json(res, 200, group_page_json(std::move(items), page->next_before_seq, "trade-studies"));
}

void cancel(const httplib::Request& req, httplib::Response& res, ApiContext& ctx) {
    auto s = ctx.store.cancel_trade_study(req.matches[1].str());
    if (!s)
        return send_error(res, s.error());
    // Queued rungs are cancelled now; when no rung is still running no worker report will come
    // to settle the study, so its partial analysis is stored here.
    settle_trade_study(ctx, s->id);
    if (auto settled = ctx.store.get_trade_study(s->id))
        s = std::move(settled);
    send_json(res, 200, study_json(*s, true));
}

} // namespace

void settle_trade_study(ApiContext& ctx, const std::string& study_id) {
    auto study = ctx.store.get_trade_study(study_id);
    if (!study || study->analysis_json || study->analysis_error_json)
        return;
    for (const auto& [state, n] : study->rungs_by_state)
        if (!db::is_terminal(state) && n > 0)
            return;
    auto rows = ctx.store.trade_study_rungs(study->id);
    if (!rows)
        return;
    std::optional<std::string> analysis, error;
    // The caller is a worker's completion that is already recorded: nothing here may turn it
    // into a failure, so a broken analysis is stored as the study's analysis_error.
    try {
        const json request = json::parse(study->spec_json);
        analysis =
            analyze_trade_study(request, outcomes(*rows), study->state == "cancelled").dump();
    } catch (const std::exception& ex) {
        error = Problem::of(ProblemCode::internal,
                            std::string("trade-study analysis failed: ") + ex.what())
                    .to_json();
    }
    (void)ctx.store.complete_trade_study(study->id, analysis, error);
}

void settle_running_trade_studies(ApiContext& ctx) {
    auto ids = ctx.store.unsettled_trade_studies();
    if (!ids)
        return;
    for (const auto& id : *ids)
        settle_trade_study(ctx, id);
}

void add_trade_study_routes(std::vector<Route>& t) {
    t.push_back({"POST", "/v1/trade-studies", Auth::client, BodyKind::json_doc, "trade_study",
                 "service/trade_study_state",
                 "Create a trade study: one scene at each fidelity level and along ladders of "
                 "time-step fraction, shear-modulus scale, spheres per seed, seeds released and "
                 "replicates; every rung is a job, all queued at once. Idempotency-Key honoured.",
                 "application/json", "", create, Success::created_or_replayed});
    t.push_back({"GET", "/v1/trade-studies", Auth::none, BodyKind::none, "",
                 "service/trade_study_list", "List trade studies, newest first.",
                 "application/json", "state,limit,cursor", list});
    t.push_back({"GET", "/v1/trade-studies/{id}", Auth::none, BodyKind::none, "",
                 "service/trade_study_state",
                 "A trade study: progress, rungs, and once the last rung finished the analysis "
                 "(indices with 95 % intervals, error against the reference, cost, Pareto fronts, "
                 "convergence per ladder); format=csv gives the trade table.",
                 "application/json", "format", get_one});
    t.push_back({"POST", "/v1/trade-studies/{id}/cancel", Auth::client, BodyKind::json_doc,
                 "service/cancel_request", "service/trade_study_state",
                 "Cancel every unfinished rung of the study.", "application/json", "", cancel});
}

} // namespace sowsim::api
