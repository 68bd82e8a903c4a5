// /v1/schedules: cron-style re-submission of a sweep template. Each schedule has a cron
// expression evaluated in an IANA time zone, a sweep template (a POST /v1/sweeps body), the
// overlap policy "skip" (no new sweep while the previous one of this schedule is running) and an
// enabled flag. Missed-fire policy: after downtime, a schedule whose fire times passed fires once
// (for the latest missed time) and continues with the next time after now; several missed times
// never produce several sweeps. Firings are idempotent per (schedule, scheduled time), so a crash
// between creating the sweep and recording the firing does not create it twice.
#include "api/routes.hpp"
#include "api/sweeps.hpp"

#include <httplib.h>

#include <algorithm>
#include <mutex>

namespace sowsim::api {
namespace {

json schedule_json(const db::ScheduleRecord& s) {
    json tmpl = json::parse(s.template_json, nullptr, false);
    return {{"id", s.id},
            {"name", s.name ? json(*s.name) : json(nullptr)},
            {"cron", s.cron},
            {"timezone", s.timezone},
            {"overlap", s.overlap},
            {"enabled", s.enabled},
            {"sweep", tmpl.is_discarded() ? json(nullptr) : tmpl},
            {"next_fire_at", s.next_fire_at ? json(rfc3339(*s.next_fire_at)) : json(nullptr)},
            {"last_fire_at", s.last_fire_at ? json(rfc3339(*s.last_fire_at)) : json(nullptr)},
            {"created_at", rfc3339(s.created_at)},
            {"updated_at", rfc3339(s.updated_at)},
            {"links",
             {{"self", "/v1/schedules/" + s.id}, {"sweeps", "/v1/sweeps?schedule_id=" + s.id}}}};
}

void create(const httplib::Request& req, httplib::Response& res, ApiContext& ctx) {
    if (!ctx.bridges.next_fire)
        return send_problem(
            res, Problem::of(ProblemCode::unsupported, "schedules need the cron module"));
    auto body = parse_json_body(req, res);
    if (!body)
        return;
    ObjectReader r(*body, "");
    db::ScheduleRecord s;
    s.name = r.str("name", false, 200);
    s.cron = r.str("cron", true, 200).value_or("");
    s.timezone = r.str("timezone", false, 64).value_or("UTC");
    s.overlap = r.str("overlap", false, 16).value_or("skip");
    if (s.overlap != "skip")
        r.add_error("/overlap", "the only overlap policy is \"skip\"");
    s.enabled = r.boolean("enabled", false).value_or(true);
    const json* sweep = r.object("sweep", true);
    if (!r.finish(res))
        return;
    s.template_json = sweep->dump();
    auto next = ctx.bridges.next_fire(s.cron, s.timezone, ctx.store.now());
    if (!next) {
        Error e = next.take_error();
        for (auto& f : e.fields) {
            if (f.path == "timezone") {
                f.path = "/timezone";
            } else {
                if (!f.path.empty() && f.path != "expression")
                    f.message = f.path + " field: " + f.message;
                f.path = "/cron";
            }
        }
        if (e.fields.empty())
            e.fields.push_back({"/cron", e.message});
        if (e.code == ErrorCode::not_found)
            e.code = ErrorCode::invalid_value; // unknown zone is bad input
        return send_error(res, e);
    }
    if (auto ok = check_sweep_body(ctx, s.template_json); !ok) {
        Error e = ok.take_error();
        for (auto& f : e.fields)
            f.path = "/sweep" + f.path;
        return send_error(res, e);
    }
    s.next_fire_at = *next;
    auto rec = ctx.store.create_schedule(s);
    if (!rec)
        return send_error(res, rec.error());
    res.set_header("Location", "/v1/schedules/" + rec->id);
    send_json(res, 201, schedule_json(*rec));
}

void list(const httplib::Request&, httplib::Response& res, ApiContext& ctx) {
    auto all = ctx.store.list_schedules();
    if (!all)
        return send_error(res, all.error());
    json items = json::array();
    for (const auto& s : *all)
        items.push_back(schedule_json(s));
    send_json(res, 200, {{"items", items}, {"next_cursor", nullptr}});
}

void get_one(const httplib::Request& req, httplib::Response& res, ApiContext& ctx) {
    auto s = ctx.store.get_schedule(req.matches[1].str());
    if (!s)
        return send_error(res, s.error());
    json body = schedule_json(*s);
    auto history = ctx.store.schedule_history(s->id, 100);
    json h = json::array();
    if (history)
        for (const auto& run : *history) {
            json detail = json::parse(run.detail_json, nullptr, false);
            h.push_back({{"scheduled_for", rfc3339(run.scheduled_for)},
                         {"fired_at", rfc3339(run.fired_at)},
                         {"outcome", run.outcome},
                         {"sweep_id", run.sweep_id ? json(*run.sweep_id) : json(nullptr)},
                         {"detail", detail.is_discarded() ? json::object() : detail}});
        }
    body["history"] = h;
    send_json(res, 200, body);
}

void remove(const httplib::Request& req, httplib::Response& res, ApiContext& ctx) {
    auto r = ctx.store.delete_schedule(req.matches[1].str());
    if (!r)
        return send_error(res, r.error());
    res.status = 204;
}

} // namespace

void run_due_schedules(ApiContext& ctx) {
    if (!ctx.bridges.next_fire)
        return;
    // One firing pass at a time, whoever calls (the scheduler thread, a test).
    static std::mutex pass;
    std::lock_guard lock(pass);
    const db::Millis now = ctx.store.now();
    auto due = ctx.store.due_schedules(now);
    if (!due)
        return;
    for (const auto& s : *due) {
        const db::Millis scheduled_for = *s.next_fire_at;
        db::ScheduleRun run;
        run.scheduled_for = scheduled_for;
        run.fired_at = now;
        run.detail_json = "{}";
        bool overlap = false;
        if (auto last = ctx.store.latest_sweep_of_schedule(s.id); last && *last) {
            // The overlap is a design run still unfinished, read from the runs themselves: a
            // sweep whose runs all ended but whose settle has not happened yet (or failed) does
            // not hold the schedule back.
            const db::SweepRecord& sweep = **last;
            overlap = sweep.state == "running" &&
                      std::any_of(sweep.runs_by_state.begin(), sweep.runs_by_state.end(),
                                  [](const auto& row) {
                                      return !db::is_terminal(row.first) && row.second > 0;
                                  });
            if (overlap)
                run.detail_json = json{{"running_sweep_id", sweep.id}}.dump();
        }
        if (overlap) {
            run.outcome = "skipped_overlap";
        } else {
            auto created = create_sweep_from_body(
                ctx, s.template_json, "schedule:" + s.id + ":" + std::to_string(scheduled_for),
                s.id);
            if (created) {
                run.outcome = "created";
                run.sweep_id = created->sweep.id;
            } else {
                run.outcome = "error";
                run.detail_json = Problem::from(created.error()).to_json();
            }
        }
        // Next time strictly after now (not after scheduled_for): missed times collapse into this
        // one.
        auto next = ctx.bridges.next_fire(s.cron, s.timezone, std::max(now, scheduled_for));
        (void)ctx.store.record_schedule_fire(
            s.id, run, next ? std::optional<db::Millis>(*next) : std::nullopt);
    }
}

void add_schedule_routes(std::vector<Route>& t) {
    t.push_back({"POST", "/v1/schedules", Auth::client, BodyKind::json_doc,
                 "service/schedule_request", "service/schedule",
                 "Create a schedule: cron + timezone + sweep template; overlap policy skip; "
                 "missed fires after downtime collapse into one.",
                 "application/json", "", create, Success::created});
    t.push_back({"GET", "/v1/schedules", Auth::none, BodyKind::none, "", "service/schedule_list",
                 "List schedules.", "application/json", "", list});
    t.push_back({"GET", "/v1/schedules/{id}", Auth::none, BodyKind::none, "", "service/schedule",
                 "A schedule with its next fire time and its firing history.", "application/json",
                 "", get_one});
    t.push_back({"DELETE", "/v1/schedules/{id}", Auth::client, BodyKind::none, "", "",
                 "Delete a schedule (its sweeps stay).", "text/plain", "", remove,
                 Success::no_content});
}

} // namespace sowsim::api
