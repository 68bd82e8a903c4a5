// /v1/sweeps: create (design expanded into jobs in one transaction), get (progress; the analysis
// once every run is terminal), list, cancel, runs and analysis as JSON or CSV. The analysis is
// computed by settle_sweep, which job_ended calls on the paths that end a job, never by a GET:
// reads do not write.
#include "api/job_group.hpp"
#include "api/routes.hpp"
#include "api/sweeps.hpp"

#include <httplib.h>

#include "sowsim/common/random.hpp"

#include <algorithm>
#include <cstdio>
#include <set>

namespace sowsim::api {
namespace {

constexpr const char* kSpecKeys[] = {"factors", "design", "responses",    "model",
                                     "reduce",  "goals",  "optimization", "verification"};

struct Expanded {
    std::string base_canonical;
    json spec;
    std::string design_text;
    std::vector<db::NewJob> jobs;
    std::optional<std::string> name;
};

constexpr std::uint64_t kMaxSweepRuns = 5000;

// "<base name> | run 3: speed=30, adjust=12": every run carried the base job's name, so the job
// list could not tell the runs apart. The factor values are the design's actual levels.
std::string run_name(const std::optional<std::string>& sweep_name, const json& base,
                     const json& design, size_t index) {
    std::string name = base.contains("name") && base["name"].is_string()
                           ? base["name"].get<std::string>()
                           : sweep_name.value_or("sweep");
    const json& run = design["runs"][index];
    std::string factors;
    for (const auto& f : design.value("factors", json::array())) {
        const std::string key = f.value("name", std::string());
        if (!run.contains("actual") || !run["actual"].contains(key))
            continue;
        const json& v = run["actual"][key];
        char value[32];
        if (v.is_number())
            std::snprintf(value, sizeof value, "%g", v.get<double>());
        else
            std::snprintf(value, sizeof value, "%.30s", v.dump().c_str());
        factors += (factors.empty() ? "" : ", ") + key + "=" + value;
    }
    std::string suffix = " | run " + std::to_string(index + 1) + (factors.empty() ? "" : ": ");
    suffix += factors;
    // The job schema limits a name to 200 characters: the factor values matter more.
    constexpr size_t kMax = 200;
    if (suffix.size() >= kMax)
        return suffix.substr(3, kMax);
    if (name.size() + suffix.size() > kMax)
        name.resize(kMax - suffix.size());
    return name + suffix;
}

// How many runs the design will have at least, computed from the request alone (never above
// the expansion's count; exact for the full factorials and one-factor series without centre
// points and for the Latin hypercube), so that a design over the cap is refused before anything
// is expanded: a 3^10 factorial would otherwise build 59,049 documents first. The count after
// expansion is checked again.
std::uint64_t design_runs_lower_bound(const json& factors, const json& design) {
    const std::uint64_t k = factors.is_array() ? factors.size() : 0;
    auto int_field = [&](const char* key, std::uint64_t dflt) -> std::uint64_t {
        auto it = design.find(key);
        return it != design.end() && it->is_number_unsigned() ? it->get<std::uint64_t>() : dflt;
    };
    auto power = [](std::uint64_t base, std::uint64_t exp) {
        std::uint64_t out = 1;
        for (std::uint64_t i = 0; i < exp && out <= (std::uint64_t{1} << 40); ++i)
            out *= base;
        return out;
    };
    const auto gens = design.find("generators");
    const std::uint64_t p = gens != design.end() && gens->is_array() && !gens->empty()
                                ? gens->size()
                                : int_field("p", 0);
    const std::uint64_t cube = power(2, k > p ? k - p : 0);
    const std::string type = design.value("type", std::string());
    std::uint64_t main = 0;
    if (type == "full_factorial_2")
        main = power(2, k);
    else if (type == "full_factorial_3")
        main = power(3, k);
    else if (type == "fractional_factorial")
        main = p > 0 ? cube : 0; // without generators the expansion reports the error
    else if (type == "ccd")
        main = cube + 2 * k;
    else if (type == "latin_hypercube")
        main = int_field("samples", 0);
    else if (type == "one_factor") {
        // doe's one-factor series: every level of every factor is a run (no shared base point).
        for (const auto& f : factors) {
            const auto levels = f.find("levels");
            main +=
                levels != f.end() && levels->is_array() ? levels->size() : int_field("levels", 2);
        }
    }
    return main * int_field("replicates", 1) + int_field("center_points", 0);
}

Result<Expanded> expand(ApiContext& ctx, const std::string& body) {
    if (!ctx.bridges.validate_job || !ctx.bridges.validate_sweep || !ctx.bridges.expand_design ||
        !ctx.bridges.apply_factors)
        return Error{ErrorCode::unsupported,
                     "sweeps need the scene and doe modules, absent from this build",
                     {}};
    // Structure (unknown fields, types, required keys) from schemas/sweep.schema.json, the same
    // contract the OpenAPI document names.
    if (auto checked = ctx.bridges.validate_sweep(body); !checked)
        return checked.take_error();
    json req = json::parse(body, nullptr, false);
    Expanded out;
    if (req.contains("name"))
        out.name = req["name"].get<std::string>();
    auto base = group_base(ctx, req["base"], BaseLevel::base_decides);
    if (!base)
        return base.take_error();
    out.base_canonical = *base;
    out.spec = json::object();
    for (const char* k : kSpecKeys)
        if (req.contains(k))
            out.spec[k] = req[k];
    if (const auto runs = design_runs_lower_bound(req["factors"], req["design"]);
        runs > kMaxSweepRuns)
        return Error::at(ErrorCode::invalid_value, "/design",
                         "this design has " + std::to_string(runs) +
                             " runs; a sweep is limited to " + std::to_string(kMaxSweepRuns) +
                             " runs");
    const json expand_req = {{"factors", req["factors"]}, {"design", req["design"]}};
    auto design = ctx.bridges.expand_design(expand_req.dump());
    if (!design)
        return design.take_error(); // its paths (/factors/..., /design/...) match ours
    out.design_text = *design;
    json d = json::parse(*design, nullptr, false);
    if (!d.contains("runs") || !d["runs"].is_array() || d["runs"].empty())
        return Error{ErrorCode::internal, "the design expansion returned no runs", {}};
    if (d["runs"].size() > kMaxSweepRuns)
        return Error::at(ErrorCode::invalid_value, "/design",
                         "this design has " + std::to_string(d["runs"].size()) +
                             " runs; a sweep is limited to " + std::to_string(kMaxSweepRuns) +
                             " runs");
    const std::uint64_t base_seed = json::parse(out.base_canonical).value("seed", std::uint64_t{0});
    for (size_t i = 0; i < d["runs"].size(); ++i) {
        auto doc = ctx.bridges.apply_factors(out.base_canonical, d["runs"][i].dump());
        if (!doc)
            return under(doc.take_error(), "/base");
        // Each run gets its own seed, so replicated design points are independent replicates
        // (pure error and lack of fit need that); 53 bits keep it exact in any JSON reader.
        json run_doc = json::parse(*doc);
        run_doc["seed"] = mix64(base_seed ^ mix64(i + 1)) >> 11;
        run_doc["name"] = run_name(out.name, run_doc, d, i);
        doc = run_doc.dump();
        auto job = group_job(ctx, *doc);
        if (!job) {
            // A factor level that makes the scene invalid: say which run and which field.
            Error e = job.take_error();
            e.message = "design run " + std::to_string(i + 1) + ": " + e.message;
            for (auto& f : e.fields)
                f.message = "run " + std::to_string(i + 1) + ": " + f.message;
            return under(std::move(e), "/base");
        }
        out.jobs.push_back(std::move(*job));
    }
    return out;
}

} // namespace

Result<void> check_sweep_body(ApiContext& ctx, const std::string& body) {
    auto e = expand(ctx, body);
    if (!e)
        return e.take_error();
    return {};
}

Result<CreatedSweep> create_sweep_from_body(ApiContext& ctx, const std::string& body,
                                            std::optional<std::string> idempotency_key,
                                            std::optional<std::string> schedule_id) {
    auto e = expand(ctx, body);
    if (!e)
        return e.take_error();
    db::NewSweep s;
    s.name = e->name;
    s.base_json = e->base_canonical;
    s.spec_json = e->spec.dump();
    s.design_json = e->design_text;
    s.idempotency_key = std::move(idempotency_key);
    s.body_hash = sha256_hex(json::parse(body).dump()); // canonical: sorted keys, no spacing
    s.schedule_id = std::move(schedule_id);
    bool created = false;
    const size_t n = e->jobs.size();
    auto rec = ctx.store.create_sweep(s, std::move(e->jobs), created);
    if (!rec)
        return rec.take_error();
    if (created)
        ctx.metrics.jobs_submitted.fetch_add(n);
    return CreatedSweep{std::move(*rec), created};
}

namespace {

// The run table doe::analyze_sweep_json reads: each design run's state and its numeric metrics
// (only the requested responses when the spec names some).
json analysis_table(const db::SweepRecord& sweep, const std::vector<db::SweepRun>& runs) {
    const json spec = json::parse(sweep.spec_json, nullptr, false);
    std::set<std::string> responses;
    if (spec.contains("responses") && spec["responses"].is_array())
        for (const auto& r : spec["responses"])
            if (r.is_string())
                responses.insert(r.get<std::string>());
    json table = json::array();
    for (const auto& r : runs) {
        if (r.run < 1)
            continue;
        json values = json::object();
        if (r.metrics_json) {
            json m = json::parse(*r.metrics_json, nullptr, false);
            if (m.is_object())
                for (auto it = m.begin(); it != m.end(); ++it)
                    if (it->is_number() && (responses.empty() || responses.count(it.key())))
                        values[it.key()] = *it;
        }
        table.push_back({{"run", r.run}, {"state", db::to_string(r.state)}, {"values", values}});
    }
    return table;
}

// The verification job at the analysis' optimum, when the sweep asked for one; otherwise no job.
// A document the optimum cannot make is the sweep's analysis_error.
void plan_verification(ApiContext& ctx, const db::SweepRecord& sweep, const json& analysis,
                       std::optional<db::NewJob>& job_out, std::optional<std::string>& error_out) {
    const bool wanted = json::parse(sweep.spec_json, nullptr, false).contains("verification");
    if (!wanted || !analysis.contains("verification") || !analysis["verification"].is_object() ||
        !analysis["verification"].contains("set"))
        return;
    auto doc = ctx.bridges.apply_factors(sweep.base_json,
                                         json{{"set", analysis["verification"]["set"]}}.dump());
    if (!doc) {
        error_out = Problem::from(doc.take_error()).to_json();
        return;
    }
    json d = json::parse(*doc, nullptr, false);
    if (analysis["verification"].contains("replicates"))
        d["replicates"] = analysis["verification"]["replicates"];
    json tags = d.contains("tags") && d["tags"].is_array() ? d["tags"] : json::array();
    if (std::find(tags.begin(), tags.end(), "verification") == tags.end())
        tags.push_back("verification");
    d["tags"] = tags;
    auto job = group_job(ctx, d.dump());
    if (job)
        job_out = std::move(*job);
    else
        error_out = Problem::from(under(job.take_error(), "/verification")).to_json();
}

} // namespace

// Computes and stores the analysis of a running sweep whose design runs are all terminal (and
// queues its verification job). complete_sweep stores once, so two callers racing on the last
// runs leave one analysis and at most one verification job.
void settle_sweep(ApiContext& ctx, const std::string& sweep_id) {
    if (!ctx.bridges.analyze_sweep)
        return;
    auto sweep = ctx.store.get_sweep(sweep_id);
    if (!sweep || sweep->state != "running")
        return;
    for (const auto& [state, n] : sweep->runs_by_state)
        if (!db::is_terminal(state) && n > 0)
            return;
    auto runs = ctx.store.sweep_runs(sweep_id);
    if (!runs)
        return; // the store is failing: the start-up settle retries
    std::optional<std::string> analysis_json, error_json;
    std::optional<db::NewJob> verification;
    // The caller is a job end that is already recorded: nothing here may turn it into a
    // failure, so an analysis that throws is stored as the sweep's analysis_error.
    try {
        auto analysis = ctx.bridges.analyze_sweep(
            sweep->spec_json, json{{"runs", analysis_table(*sweep, *runs)}}.dump());
        if (analysis) {
            analysis_json = *analysis;
            plan_verification(ctx, *sweep, json::parse(*analysis), verification, error_json);
        } else {
            error_json = Problem::from(analysis.error()).to_json();
        }
    } catch (const std::exception& ex) {
        analysis_json.reset();
        verification.reset();
        error_json =
            Problem::of(ProblemCode::internal, std::string("sweep analysis failed: ") + ex.what())
                .to_json();
    }
    (void)ctx.store.complete_sweep(sweep_id, analysis_json, error_json, std::move(verification));
}

void settle_running_sweeps(ApiContext& ctx) {
    std::optional<std::int64_t> before;
    do {
        auto page = ctx.store.list_sweeps(std::string("running"), std::nullopt, 100, before);
        if (!page)
            return;
        for (const auto& sweep : page->items)
            settle_sweep(ctx, sweep.id);
        before = page->next_before_seq;
    } while (before);
}

json sweep_json(const db::SweepRecord& s, bool full) {
    json o;
    o["id"] = s.id;
    o["name"] = s.name ? json(*s.name) : json(nullptr);
    o["state"] = s.state;
    o["n_runs"] = s.n_runs;
    o["progress"] = progress_json(s.runs_by_state, s.n_runs);
    o["schedule_id"] = s.schedule_id ? json(*s.schedule_id) : json(nullptr);
    o["created_at"] = rfc3339(s.created_at);
    o["updated_at"] = rfc3339(s.updated_at);
    o["finished_at"] = s.finished_at ? json(rfc3339(*s.finished_at)) : json(nullptr);
    o["verification_job_id"] = s.verification_job_id ? json(*s.verification_job_id) : json(nullptr);
    if (full) {
        json analysis =
            s.analysis_json ? json::parse(*s.analysis_json, nullptr, false) : json(nullptr);
        o["analysis"] = analysis.is_discarded() ? json(nullptr) : analysis;
        json err = s.analysis_error_json ? json::parse(*s.analysis_error_json, nullptr, false)
                                         : json(nullptr);
        o["analysis_error"] = err.is_discarded() ? json(nullptr) : err;
        json spec = json::parse(s.spec_json, nullptr, false);
        o["spec"] = spec.is_discarded() ? json(nullptr) : spec;
        json design = json::parse(s.design_json, nullptr, false);
        if (!design.is_discarded()) {
            o["design"] = design.value("design", json(nullptr));
            o["factors"] = design.value("factors", json::array());
        }
    }
    const std::string base = "/v1/sweeps/" + s.id;
    o["links"] = {{"self", base},
                  {"runs", base + "/runs"},
                  {"analysis", base + "/analysis"},
                  {"jobs", "/v1/jobs?sweep_id=" + s.id}};
    return o;
}

namespace {

void create(const httplib::Request& req, httplib::Response& res, ApiContext& ctx) {
    const IdempotencyHeader key = read_idempotency_key(req, res);
    if (!key.ok)
        return;
    auto out = create_sweep_from_body(ctx, req.body, key.key, std::nullopt);
    if (!out)
        return send_group_create_error(res, out.error(), key.key);
    send_group_created(res, out->created, "/v1/sweeps/" + out->sweep.id,
                       sweep_json(out->sweep, true));
}

void get_one(const httplib::Request& req, httplib::Response& res, ApiContext& ctx) {
    auto s = ctx.store.get_sweep(req.matches[1].str());
    if (!s)
        return send_error(res, s.error());
    json body = sweep_json(*s, true);
    auto runs = ctx.store.sweep_runs(s->id);
    if (runs) {
        json failed = json::array();
        for (const auto& r : *runs)
            if (r.run >= 1 &&
                (r.state == db::JobState::failed || r.state == db::JobState::cancelled))
                failed.push_back(
                    {{"run", r.run}, {"job_id", r.job_id}, {"state", db::to_string(r.state)}});
        body["failed_runs"] = failed;
    }
    send_json(res, 200, body);
}

void list(const httplib::Request& req, httplib::Response& res, ApiContext& ctx) {
    auto q = read_group_list_query(req, res, "sweeps", {"running", "completed", "cancelled"},
                                   {"schedule_id"});
    if (!q)
        return;
    auto page = ctx.store.list_sweeps(q->state, query(req, "schedule_id"), q->limit, q->before_seq);
    if (!page)
        return send_error(res, page.error());
    json items = json::array();
    for (const auto& s : page->items)
        items.push_back(sweep_json(s, false));
    send_json(res, 200, group_page_json(std::move(items), page->next_before_seq, "sweeps"));
}

void cancel(const httplib::Request& req, httplib::Response& res, ApiContext& ctx) {
    auto s = ctx.store.cancel_sweep(req.matches[1].str());
    if (!s)
        return send_error(res, s.error());
    send_json(res, 200, sweep_json(*s, true));
}

void runs(const httplib::Request& req, httplib::Response& res, ApiContext& ctx) {
    if (!reject_unknown_params(req, res, {"format"}))
        return;
    const std::string format = query(req, "format").value_or("json");
    if (format != "json" && format != "csv")
        return send_problem(res, Problem::at(ProblemCode::bad_request, "/query/format",
                                             "format must be json or csv"));
    auto s = ctx.store.get_sweep(req.matches[1].str());
    if (!s)
        return send_error(res, s.error());
    auto jobs = ctx.store.sweep_runs(s->id);
    if (!jobs)
        return send_error(res, jobs.error());
    const json design = json::parse(s->design_json, nullptr, false);
    std::vector<std::string> factor_names;
    for (const auto& f : design.value("factors", json::array()))
        factor_names.push_back(f.value("name", ""));
    json items = json::array();
    std::set<std::string> metric_names;
    for (const auto& j : *jobs) {
        json item;
        if (j.run >= 1 && design.contains("runs") &&
            static_cast<size_t>(j.run) <= design["runs"].size()) {
            const json& r = design["runs"][static_cast<size_t>(j.run - 1)];
            item = {{"run", j.run},
                    {"std_order", r.value("std_order", json(nullptr))},
                    {"point_type", r.value("point_type", json(nullptr))},
                    {"coded", r.value("coded", json::object())},
                    {"actual", r.value("actual", json::object())}};
        } else {
            item = {{"run", j.run}, {"point_type", "verification"}};
        }
        item["job_id"] = j.job_id;
        item["state"] = db::to_string(j.state);
        json m = j.metrics_json ? json::parse(*j.metrics_json, nullptr, false) : json(nullptr);
        item["metrics"] = m.is_object() ? m : json(nullptr);
        if (m.is_object())
            for (auto it = m.begin(); it != m.end(); ++it)
                metric_names.insert(it.key());
        items.push_back(std::move(item));
    }
    if (format == "json")
        return send_json(res, 200, {{"sweep_id", s->id}, {"runs", items}});
    std::string out = "run,std_order,point_type,job_id,state";
    for (const auto& f : factor_names)
        out += ",coded." + f;
    for (const auto& f : factor_names)
        out += ",actual." + f;
    for (const auto& m : metric_names)
        out += "," + m;
    out += "\r\n";
    for (const auto& it : items) {
        out += csv_cell(it["run"]) + "," + csv_cell(it.value("std_order", json(nullptr))) + "," +
               csv_cell(it["point_type"]) + "," + csv_cell(it["job_id"]) + "," +
               csv_cell(it["state"]);
        // Appending ',' then the cell (not "," + cell) also avoids g++ 12's false -Wrestrict.
        const auto cell = [&out](const json& object, const std::string& key) {
            out += ',';
            out += csv_cell(object.is_object() ? object.value(key, json(nullptr)) : json(nullptr));
        };
        const json none;
        for (const auto& f : factor_names)
            cell(it.contains("coded") ? it["coded"] : none, f);
        for (const auto& f : factor_names)
            cell(it.contains("actual") ? it["actual"] : none, f);
        for (const auto& m : metric_names)
            cell(it.contains("metrics") ? it["metrics"] : none, m);
        out += "\r\n";
    }
    res.status = 200;
    res.set_content(out, "text/csv; charset=utf-8");
}

void analysis(const httplib::Request& req, httplib::Response& res, ApiContext& ctx) {
    if (!reject_unknown_params(req, res, {"format"}))
        return;
    const std::string format = query(req, "format").value_or("json");
    if (format != "json" && format != "csv")
        return send_problem(res, Problem::at(ProblemCode::bad_request, "/query/format",
                                             "format must be json or csv"));
    auto s = ctx.store.get_sweep(req.matches[1].str());
    if (!s)
        return send_error(res, s.error());
    if (!s->analysis_json) {
        if (s->analysis_error_json) {
            json err = json::parse(*s->analysis_error_json, nullptr, false);
            return send_problem(
                res, Problem::of(ProblemCode::invalid_value,
                                 "the analysis failed: " + err.value("detail", std::string())));
        }
        return send_problem(
            res, Problem::of(ProblemCode::not_found, "no analysis yet: the sweep is " + s->state));
    }
    if (format == "json") {
        res.status = 200;
        res.set_content(*s->analysis_json, "application/json");
        return;
    }
    const json a = json::parse(*s->analysis_json, nullptr, false);
    std::string out =
        "response,term,coefficient,standard_error,coefficient_actual,ss,df,ms,f,p\r\n";
    if (a.contains("responses") && a["responses"].is_object()) {
        for (auto r = a["responses"].begin(); r != a["responses"].end(); ++r) {
            const json& fit = *r;
            for (const auto& term : fit.value("terms", json::array())) {
                const std::string t = term.get<std::string>();
                json anova = json(nullptr);
                if (fit.contains("anova") && fit["anova"].contains("terms") &&
                    fit["anova"]["terms"].contains(t))
                    anova = fit["anova"]["terms"][t];
                auto get = [&](const char* section, const std::string& key) -> json {
                    return fit.contains(section) && fit[section].is_object()
                               ? fit[section].value(key, json(nullptr))
                               : json(nullptr);
                };
                auto an = [&](const char* k) {
                    return anova.is_object() ? anova.value(k, json(nullptr)) : json(nullptr);
                };
                out += csv_cell(r.key()) + "," + csv_cell(t) + "," +
                       csv_cell(get("coefficients", t)) + "," +
                       csv_cell(get("standard_errors", t)) + "," +
                       csv_cell(get("coefficients_actual", t)) + "," + csv_cell(an("ss")) + "," +
                       csv_cell(an("df")) + "," + csv_cell(an("ms")) + "," + csv_cell(an("f")) +
                       "," + csv_cell(an("p")) + "\r\n";
            }
        }
    }
    res.status = 200;
    res.set_content(out, "text/csv; charset=utf-8");
}

} // namespace

void add_sweep_routes(std::vector<Route>& t) {
    t.push_back({"POST", "/v1/sweeps", Auth::client, BodyKind::json_doc, "sweep", "service/sweep",
                 "Create a designed sweep: base job document + factors (JSON pointers) + design; "
                 "all its jobs are queued at once. Idempotency-Key honoured.",
                 "application/json", "", create, Success::created_or_replayed});
    t.push_back({"GET", "/v1/sweeps", Auth::none, BodyKind::none, "", "service/sweep_list",
                 "List sweeps, newest first.", "application/json", "state,schedule_id,limit,cursor",
                 list});
    t.push_back({"GET", "/v1/sweeps/{id}", Auth::none, BodyKind::none, "", "service/sweep",
                 "A sweep: progress, failed runs, and the analysis once every run is terminal.",
                 "application/json", "", get_one});
    t.push_back({"POST", "/v1/sweeps/{id}/cancel", Auth::client, BodyKind::json_doc,
                 "service/cancel_request", "service/sweep",
                 "Cancel every unfinished run of the sweep.", "application/json", "", cancel});
    t.push_back({"GET", "/v1/sweeps/{id}/runs", Auth::none, BodyKind::none, "",
                 "service/sweep_runs",
                 "The design runs with their jobs, states and metrics (format=json|csv).",
                 "application/json", "format", runs});
    t.push_back({"GET", "/v1/sweeps/{id}/analysis", Auth::none, BodyKind::none, "",
                 "service/sweep_analysis",
                 "The stored analysis (format=json|csv: coefficients and ANOVA per term).",
                 "application/json", "format", analysis});
}

} // namespace sowsim::api
