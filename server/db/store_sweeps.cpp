// Sweeps: a designed set of jobs created in one transaction, their progress, the analysis stored
// once when every run is terminal, cancellation of all runs.
#include "db/store_impl.hpp"

namespace sowsim::db {
namespace {

const char* const kSweepColumns =
    "seq, id, name, state, base, spec, design, n_runs, analysis, analysis_error,"
    " verification_job_id, schedule_id, created_at, updated_at, finished_at";

SweepRecord read_sweep(const sql::Statement& st) {
    SweepRecord s;
    s.seq = st.int64(0);
    s.id = st.text(1);
    s.name = st.opt_text(2);
    s.state = st.text(3);
    s.base_json = st.text(4);
    s.spec_json = st.text(5);
    s.design_json = st.text(6);
    s.n_runs = static_cast<int>(st.int64(7));
    s.analysis_json = st.opt_text(8);
    s.analysis_error_json = st.opt_text(9);
    s.verification_job_id = st.opt_text(10);
    s.schedule_id = st.opt_text(11);
    s.created_at = st.int64(12);
    s.updated_at = st.int64(13);
    s.finished_at = st.opt_int64(14);
    return s;
}

Result<void> load_run_counts(sql::Connection& c, SweepRecord& s) {
    auto counts = count_states(
        c, "SELECT state, COUNT(*) FROM jobs WHERE sweep_id = ? AND sweep_run >= 1 GROUP BY state",
        s.id);
    if (!counts)
        return counts.take_error();
    s.runs_by_state = std::move(*counts);
    return {};
}

Result<std::optional<SweepRecord>> load_sweep(sql::Connection& c, std::string_view id) {
    static const std::string q =
        std::string("SELECT ") + kSweepColumns + " FROM sweeps WHERE id = ?";
    auto s = c.first(q, read_sweep, id);
    if (!s || !*s)
        return s;
    if (auto r = load_run_counts(c, **s); !r)
        return r.take_error();
    return s;
}

Error sweep_not_found(std::string_view id) {
    return Error{ErrorCode::not_found, "no sweep with id '" + std::string(id) + "'", {}};
}

} // namespace

Result<SweepRecord> Store::create_sweep(const NewSweep& sweep, std::vector<NewJob> jobs,
                                        bool& created) {
    const Millis now = options_.clock();
    created = false;
    auto out = impl_->write([&](sql::Connection& c) -> Result<SweepRecord> {
        if (sweep.idempotency_key) {
            auto earlier = earlier_group_id(c, "sweeps", *sweep.idempotency_key, sweep.body_hash);
            if (!earlier)
                return earlier.take_error();
            if (*earlier) {
                auto existing = load_sweep(c, **earlier);
                if (!existing)
                    return existing.take_error();
                if (!*existing)
                    return sweep_not_found(**earlier);
                return std::move(**existing);
            }
        }
        const std::string id = next_id("s_", now);
        if (auto r = c.run("INSERT INTO sweeps (id, name, state, base, spec, design, n_runs,"
                           " schedule_id, idempotency_key, body_hash, created_at, updated_at)"
                           " VALUES (?, ?, 'running', ?, ?, ?, ?, ?, ?, ?, ?, ?)",
                           id, sweep.name, sweep.base_json, sweep.spec_json, sweep.design_json,
                           static_cast<std::int64_t>(jobs.size()), sweep.schedule_id,
                           sweep.idempotency_key, sweep.body_hash, now, now);
            !r)
            return r.take_error();
        for (size_t i = 0; i < jobs.size(); ++i) {
            jobs[i].sweep_id = id;
            jobs[i].sweep_run = static_cast<std::int64_t>(i + 1);
            jobs[i].idempotency_key.reset();
            auto r = insert_job(c, jobs[i], now);
            if (!r)
                return r.take_error();
        }
        created = true;
        auto rec = load_sweep(c, id);
        if (!rec)
            return rec.take_error();
        return std::move(**rec);
    });
    if (out && created)
        bump_queue();
    return out;
}

Result<SweepRecord> Store::get_sweep(std::string_view id) {
    return impl_->read([&](sql::Connection& c) -> Result<SweepRecord> {
        auto s = load_sweep(c, id);
        if (!s)
            return s.take_error();
        if (!*s)
            return sweep_not_found(id);
        return std::move(**s);
    });
}

Result<SweepPage> Store::list_sweeps(std::optional<std::string> state,
                                     std::optional<std::string> schedule_id, int limit,
                                     std::optional<std::int64_t> before_seq) {
    Filters f;
    f.add(state.has_value(), " AND state = ?", state.value_or(""));
    f.add(schedule_id.has_value(), " AND schedule_id = ?", schedule_id.value_or(""));
    static const std::string select = std::string("SELECT ") + kSweepColumns + " FROM sweeps";
    return impl_->read([&](sql::Connection& c) -> Result<SweepPage> {
        auto page = keyset_page<SweepPage>(c, select, std::move(f), before_seq, limit, read_sweep);
        if (!page)
            return page;
        for (auto& s : page->items)
            if (auto r = load_run_counts(c, s); !r)
                return r.take_error();
        return page;
    });
}

Result<std::vector<SweepRun>> Store::sweep_runs(std::string_view id) {
    return impl_->read([&](sql::Connection& c) -> Result<std::vector<SweepRun>> {
        auto s = load_sweep(c, id);
        if (!s)
            return s.take_error();
        if (!*s)
            return sweep_not_found(id);
        std::vector<SweepRun> runs;
        auto r = c.each(
            "SELECT j.sweep_run, j.id, j.state, json_extract(r.result, '$.metrics')"
            " FROM jobs j LEFT JOIN results r ON r.job_seq = j.seq"
            " WHERE j.sweep_id = ? ORDER BY j.sweep_run",
            [&](const sql::Statement& st) {
                runs.push_back({st.int64(0), st.text(1),
                                parse_job_state(st.text(2)).value_or(JobState::queued),
                                st.opt_text(3)});
            },
            id);
        if (!r)
            return r.take_error();
        return runs;
    });
}

Result<SweepRecord> Store::complete_sweep(std::string_view id,
                                          std::optional<std::string> analysis_json,
                                          std::optional<std::string> analysis_error_json,
                                          std::optional<NewJob> verification) {
    const Millis now = options_.clock();
    bool queued = false;
    auto out = impl_->write([&](sql::Connection& c) -> Result<SweepRecord> {
        auto s = load_sweep(c, id);
        if (!s)
            return s.take_error();
        if (!*s)
            return sweep_not_found(id);
        if ((*s)->state != "running")
            return std::move(**s); // computed once
        std::optional<std::string> verification_id;
        if (verification) {
            verification->sweep_id = std::string(id);
            verification->sweep_run = 0;
            auto r = insert_job(c, *verification, now);
            if (!r)
                return r.take_error();
            verification_id = r->job.id;
            queued = true;
        }
        if (auto r = c.run("UPDATE sweeps SET state = 'completed', analysis = ?,"
                           " analysis_error = ?, verification_job_id = ?, finished_at = ?,"
                           " updated_at = ? WHERE id = ?",
                           analysis_json, analysis_error_json, verification_id, now, now, id);
            !r)
            return r.take_error();
        auto rec = load_sweep(c, id);
        if (!rec)
            return rec.take_error();
        return std::move(**rec);
    });
    if (out && queued)
        bump_queue();
    return out;
}

Result<SweepRecord> Store::cancel_sweep(std::string_view id) {
    const Millis now = options_.clock();
    return impl_->write([&](sql::Connection& c) -> Result<SweepRecord> {
        auto s = load_sweep(c, id);
        if (!s)
            return s.take_error();
        if (!*s)
            return sweep_not_found(id);
        if ((*s)->state != "running")
            return Error{ErrorCode::conflict, "sweep is already " + (*s)->state, {}};
        if (auto r = c.run("UPDATE jobs SET state = 'cancelled', finished_at = ?, updated_at = ?"
                           " WHERE sweep_id = ? AND state = 'queued'",
                           now, now, id);
            !r)
            return r.take_error();
        if (auto r = c.run("UPDATE jobs SET cancel_requested = 1, updated_at = ?"
                           " WHERE sweep_id = ? AND state IN ('leased','running')",
                           now, id);
            !r)
            return r.take_error();
        if (auto r = c.run("UPDATE sweeps SET state = 'cancelled', finished_at = ?, updated_at = ?"
                           " WHERE id = ?",
                           now, now, id);
            !r)
            return r.take_error();
        auto rec = load_sweep(c, id);
        if (!rec)
            return rec.take_error();
        return std::move(**rec);
    });
}

Result<std::optional<SweepRecord>> Store::latest_sweep_of_schedule(std::string_view schedule_id) {
    return impl_->read([&](sql::Connection& c) -> Result<std::optional<SweepRecord>> {
        auto id = c.first(
            "SELECT id FROM sweeps WHERE schedule_id = ? ORDER BY seq DESC LIMIT 1",
            [](const sql::Statement& st) { return st.text(0); }, schedule_id);
        if (!id)
            return id.take_error();
        if (!*id)
            return std::optional<SweepRecord>();
        return load_sweep(c, **id);
    });
}

Result<std::optional<std::string>> finished_running_sweep_of_job(sql::Connection& c,
                                                                 std::string_view job_id) {
    return c.first(
        "SELECT s.id FROM jobs j JOIN sweeps s ON s.id = j.sweep_id"
        " WHERE j.id = ? AND j.sweep_run >= 1 AND s.state = 'running' AND NOT EXISTS"
        " (SELECT 1 FROM jobs k WHERE k.sweep_id = s.id AND k.sweep_run >= 1"
        " AND k.state IN ('queued','leased','running'))",
        [](const sql::Statement& st) { return st.text(0); }, job_id);
}

} // namespace sowsim::db
