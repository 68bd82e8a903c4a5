// /v1/calibrations: create (every DEM run queued in one transaction, versioned per device), list,
// get (progress, runs, and once the last run ended the fit with its held-back errors), cancel.
// The fit is computed by settle_calibration, which job_ended calls on the paths that end a job,
// never by a read.
#include "api/calibrations.hpp"
#include "api/job_group.hpp"
#include "api/routes.hpp"

#include <httplib.h>

namespace sowsim::api {
namespace {

struct Planned {
    json spec;
    std::vector<db::NewJob> jobs;
    std::vector<std::string> run_specs;
};

Result<Planned> plan(ApiContext& ctx, const json& request) {
    if (!ctx.bridges.validate_job || !ctx.bridges.plan_calibration || !ctx.bridges.fit_calibration)
        return Error{ErrorCode::unsupported,
                     "calibrations need the scene, doe and runner modules, absent from this build",
                     {}};
    if (request.contains("base") && request["base"].is_object()) {
        // The base as a job first, so its own problems come back under /base.
        if (auto base = ctx.bridges.validate_job(request["base"].dump()); !base)
            return under(base.take_error(), "/base", "base");
    }
    auto planned = ctx.bridges.plan_calibration(request.dump());
    if (!planned)
        return planned.take_error();
    const json p = json::parse(*planned);
    Planned out;
    out.spec = p["spec"];
    for (const json& run : p["runs"]) {
        const std::string role = run["role"];
        const int point = run["point"];
        auto job = group_job(ctx, run["document"].dump());
        if (!job) {
            // A design or held-back point that makes the scene invalid: say which and why.
            Error e = job.take_error();
            std::string detail = e.message;
            if (!e.fields.empty())
                detail = e.fields.front().path + ": " + e.fields.front().message;
            const std::string at =
                role == "held_back" ? "/held_back/" + std::to_string(point) : "/design";
            return Error::at(ErrorCode::invalid_value, at,
                             role + " point " + std::to_string(point + 1) + " " +
                                 run["set"].dump() + " is not a valid job: " + detail);
        }
        out.jobs.push_back(std::move(*job));
        out.run_specs.push_back(json{{"role", role}, {"point", point}, {"set", run["set"]}}.dump());
    }
    return out;
}

json calibration_json(const db::CalibrationRecord& s, bool full) {
    json o;
    o["id"] = s.id;
    o["name"] = s.name ? json(*s.name) : json(nullptr);
    o["device"] = s.device;
    o["version"] = s.version;
    o["state"] = s.state;
    o["n_runs"] = s.n_runs;
    o["progress"] = progress_json(s.runs_by_state, s.n_runs);
    o["created_at"] = rfc3339(s.created_at);
    o["updated_at"] = rfc3339(s.updated_at);
    o["finished_at"] = s.finished_at ? json(rfc3339(*s.finished_at)) : json(nullptr);
    auto parsed = [](const std::optional<std::string>& t) {
        const json j = t ? json::parse(*t, nullptr, false) : json(nullptr);
        return j.is_discarded() ? json(nullptr) : j;
    };
    if (full) {
        o["spec"] = parsed(s.spec_json);
        o["fit"] = parsed(s.fit_json);
        o["fit_error"] = parsed(s.fit_error_json);
    } else {
        const json fit = parsed(s.fit_json);
        o["held_back_summary"] =
            fit.is_object() ? fit.value("held_back_summary", json(nullptr)) : json(nullptr);
    }
    const std::string base = "/v1/calibrations/" + s.id;
    o["links"] = {{"self", base}, {"cancel", base + "/cancel"}};
    return o;
}

void create(const httplib::Request& req, httplib::Response& res, ApiContext& ctx) {
    const IdempotencyHeader key = read_idempotency_key(req, res);
    if (!key.ok)
        return;
    auto body = parse_json_body(req, res);
    if (!body)
        return;
    auto p = plan(ctx, *body);
    if (!p)
        return send_error(res, p.error());
    db::NewCalibration c;
    if (p->spec.contains("name") && p->spec["name"].is_string())
        c.name = p->spec["name"].get<std::string>();
    c.device = p->spec["base"]["scene"].value("device", std::string());
    c.spec_json = p->spec.dump();
    c.idempotency_key = key.key;
    c.body_hash = sha256_hex(body->dump()); // canonical: sorted keys
    bool created = false;
    const std::size_t n = p->jobs.size();
    auto rec = ctx.store.create_calibration(c, std::move(p->jobs), p->run_specs, created);
    if (!rec)
        return send_group_create_error(res, rec.error(), key.key);
    if (created)
        ctx.metrics.jobs_submitted.fetch_add(n);
    send_group_created(res, created, "/v1/calibrations/" + rec->id, calibration_json(*rec, true));
}

void get_one(const httplib::Request& req, httplib::Response& res, ApiContext& ctx) {
    if (!reject_unknown_params(req, res, {}))
        return;
    auto s = ctx.store.get_calibration(req.matches[1].str());
    if (!s)
        return send_error(res, s.error());
    json body = calibration_json(*s, true);
    auto rows = ctx.store.calibration_runs(s->id);
    if (!rows)
        return send_error(res, rows.error());
    json runs = json::array();
    for (const auto& r : *rows)
        runs.push_back({{"run", r.run},
                        {"job_id", r.job_id},
                        {"state", db::to_string(r.state)},
                        {"spec", json::parse(r.spec_json, nullptr, false)}});
    body["runs"] = runs;
    send_json(res, 200, body);
}

void list(const httplib::Request& req, httplib::Response& res, ApiContext& ctx) {
    auto q = read_group_list_query(req, res, "calibrations",
                                   {"running", "completed", "failed", "cancelled"}, {"device"});
    if (!q)
        return;
    auto page =
        ctx.store.list_calibrations(q->state, query(req, "device"), q->limit, q->before_seq);
    if (!page)
        return send_error(res, page.error());
    json items = json::array();
    for (const auto& s : page->items)
        items.push_back(calibration_json(s, false));
    send_json(res, 200, group_page_json(std::move(items), page->next_before_seq, "calibrations"));
}

void cancel(const httplib::Request& req, httplib::Response& res, ApiContext& ctx) {
    auto s = ctx.store.cancel_calibration(req.matches[1].str());
    if (!s)
        return send_error(res, s.error());
    send_json(res, 200, calibration_json(*s, true));
}

} // namespace

void settle_calibration(ApiContext& ctx, const std::string& id) {
    auto cal = ctx.store.get_calibration(id);
    if (!cal || cal->state != "running")
        return;
    for (const auto& [state, n] : cal->runs_by_state)
        if (!db::is_terminal(state) && n > 0)
            return;
    auto rows = ctx.store.calibration_runs(cal->id);
    if (!rows || !ctx.bridges.fit_calibration)
        return;
    std::optional<std::string> fit, error;
    // The caller is a completion that is already recorded: nothing here may turn it into a
    // failure, so a fit that cannot be made is stored as the calibration's fit_error.
    try {
        json runs = json::array();
        for (const auto& r : *rows) {
            const json spec = json::parse(r.spec_json);
            json result = r.result_json ? json::parse(*r.result_json, nullptr, false) : json();
            if (result.is_discarded())
                result = nullptr;
            runs.push_back({{"job_id", r.job_id},
                            {"role", spec.value("role", std::string("fit"))},
                            {"point", spec.value("point", 0)},
                            {"state", db::to_string(r.state)},
                            {"document", json::parse(r.document_json)},
                            {"result", result}});
        }
        auto fitted = ctx.bridges.fit_calibration(cal->spec_json, runs.dump());
        if (fitted) {
            json doc = {{"id", cal->id}, {"version", cal->version}, {"device", cal->device}};
            const json f = json::parse(*fitted);
            doc["level"] = f.value("level", std::string());
            doc["source"] = "POST /v1/calibrations: fitted to " +
                            std::to_string(f["fit"]["points"].size()) + " " +
                            doc["level"].get<std::string>() + " design points (" +
                            std::to_string(rows->size()) + " DEM jobs)";
            for (const auto& [k, v] : f.items())
                if (!doc.contains(k))
                    doc[k] = v;
            fit = doc.dump();
        } else {
            error = Problem::from(fitted.error()).to_json();
        }
    } catch (const std::exception& ex) {
        error =
            Problem::of(ProblemCode::internal, std::string("calibration fit failed: ") + ex.what())
                .to_json();
    }
    (void)ctx.store.finish_calibration(cal->id, fit, error);
}

void settle_running_calibrations(ApiContext& ctx) {
    std::optional<std::int64_t> before;
    do {
        auto page = ctx.store.list_calibrations(std::string("running"), std::nullopt, 100, before);
        if (!page)
            return;
        for (const auto& c : page->items)
            settle_calibration(ctx, c.id);
        before = page->next_before_seq;
    } while (before);
}

Result<json> resolve_calibration_in(ApiContext& ctx, json doc, CalibrationLevel level) {
    if (!doc.is_object() || !doc.contains("calibration") || !doc["calibration"].is_string())
        return doc; // nothing to resolve; the schema judges everything else
    const std::string id = doc["calibration"];
    const std::string fidelity = doc.value("fidelity", std::string("analytic"));
    if (level == CalibrationLevel::document_fidelity && fidelity != "analytic")
        return Error::at(ErrorCode::invalid_value, "/calibration",
                         "a calibration sets the analytic level's fill model; this job runs at " +
                             fidelity);
    if (id == "default" || id == "none")
        return doc;
    auto cal = ctx.store.get_calibration(id);
    if (!cal) {
        if (cal.error().code == ErrorCode::not_found)
            return Error::at(ErrorCode::invalid_value, "/calibration",
                             "no stored calibration '" + id +
                                 "' (GET /v1/calibrations lists them; \"default\" is the "
                                 "device's shipped one)");
        return cal.take_error();
    }
    if (cal->state != "completed" || !cal->fit_json)
        return Error::at(ErrorCode::invalid_value, "/calibration",
                         "calibration '" + id + "' is " + cal->state + " and has no fit to use");
    const std::string device = doc.contains("scene") && doc["scene"].is_object()
                                   ? doc["scene"].value("device", std::string())
                                   : std::string();
    if (device != cal->device)
        return Error::at(ErrorCode::invalid_value, "/calibration",
                         "calibration '" + id + "' is for the " + cal->device +
                             ", this job's scene is a " + device);
    const json fit = json::parse(*cal->fit_json);
    json carried = json::object();
    for (const char* k : {"id", "version", "device", "level", "source", "surface"})
        carried[k] = fit.at(k);
    doc["calibration"] = std::move(carried);
    return doc;
}

Result<std::string> resolve_job_calibration(ApiContext& ctx, const std::string& body) {
    json doc = json::parse(body, nullptr, false);
    if (doc.is_discarded() || !doc.is_object() || !doc.contains("calibration") ||
        !doc["calibration"].is_string())
        return body; // unchanged bytes: the validator reports their own offsets
    auto resolved =
        resolve_calibration_in(ctx, std::move(doc), CalibrationLevel::document_fidelity);
    if (!resolved)
        return resolved.take_error();
    return resolved->dump();
}

void add_calibration_routes(std::vector<Route>& t) {
    // The request is described by schemas/calibration.schema.json; checked field by field by
    // runner::plan_calibration_json (the schema module does not embed it yet).
    t.push_back({"POST", "/v1/calibrations", Auth::client, BodyKind::json_doc, "calibration",
                 "service/calibration_state",
                 "Create a calibration of the analytic fill model: a designed DEM sweep of one "
                 "device over geometry and operating factors (plus held-back points), every run "
                 "a job queued at once; when the last ends the fill model's rates are fitted "
                 "and stored with their error against DEM at the held-back points. Versioned per "
                 "device. Idempotency-Key honoured.",
                 "application/json", "", create, Success::created_or_replayed});
    t.push_back({"GET", "/v1/calibrations", Auth::none, BodyKind::none, "",
                 "service/calibration_list", "List calibrations, newest first.", "application/json",
                 "state,device,limit,cursor", list});
    t.push_back({"GET", "/v1/calibrations/{id}", Auth::none, BodyKind::none, "",
                 "service/calibration_state",
                 "A calibration: progress, runs, and once the last run ended the fit (surface "
                 "coefficients with standard errors, fit points, held-back errors with 95 % "
                 "intervals). Jobs name it with \"calibration\": \"<id>\".",
                 "application/json", "", get_one});
    t.push_back({"POST", "/v1/calibrations/{id}/cancel", Auth::client, BodyKind::json_doc,
                 "service/cancel_request", "service/calibration_state",
                 "Cancel every unfinished run of the calibration.", "application/json", "",
                 cancel});
}

} // namespace sowsim::api
