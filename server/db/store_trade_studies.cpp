// Trade studies: the study and its rung jobs created in one transaction, the rungs with the parts
// of their results the analysis reads, the analysis stored once, cancellation of every rung.
#include "db/store_impl.hpp"

namespace sowsim::db {
namespace {

const char* const kStudyColumns = "seq, id, name, state, spec, n_rungs, analysis, analysis_error,"
                                  " created_at, updated_at, finished_at";
// A study is unsettled while it runs, and once cancelled until the rungs that were still
// running have ended and its partial analysis is stored.
const char* const kUnsettled =
    "(t.state = 'running' OR (t.state = 'cancelled' AND t.analysis IS NULL"
    " AND t.analysis_error IS NULL))";

TradeStudyRecord read_study(const sql::Statement& st) {
    TradeStudyRecord s;
    s.seq = st.int64(0);
    s.id = st.text(1);
    s.name = st.opt_text(2);
    s.state = st.text(3);
    s.spec_json = st.text(4);
    s.n_rungs = static_cast<int>(st.int64(5));
    s.analysis_json = st.opt_text(6);
    s.analysis_error_json = st.opt_text(7);
    s.created_at = st.int64(8);
    s.updated_at = st.int64(9);
    s.finished_at = st.opt_int64(10);
    return s;
}

Result<void> load_rung_counts(sql::Connection& c, TradeStudyRecord& s) {
    auto counts = count_states(c,
                               "SELECT j.state, COUNT(*) FROM trade_study_rungs r"
                               " JOIN jobs j ON j.seq = r.job_seq WHERE r.study_seq = ?"
                               " GROUP BY j.state",
                               s.seq);
    if (!counts)
        return counts.take_error();
    s.rungs_by_state = std::move(*counts);
    return {};
}

Result<std::optional<TradeStudyRecord>> load_study(sql::Connection& c, std::string_view id) {
    static const std::string q =
        std::string("SELECT ") + kStudyColumns + " FROM trade_studies WHERE id = ?";
    auto s = c.first(q, read_study, id);
    if (!s || !*s)
        return s;
    if (auto r = load_rung_counts(c, **s); !r)
        return r.take_error();
    return s;
}

Error study_not_found(std::string_view id) {
    return Error{ErrorCode::not_found, "no trade study with id '" + std::string(id) + "'", {}};
}

template <class Fn>
auto with_study(sql::Connection& c, std::string_view id, Fn&& fn) -> Result<TradeStudyRecord> {
    auto s = load_study(c, id);
    if (!s)
        return s.take_error();
    if (!*s)
        return study_not_found(id);
    return fn(**s);
}

Result<TradeStudyRecord> reload(sql::Connection& c, std::string_view id) {
    auto rec = load_study(c, id);
    if (!rec)
        return rec.take_error();
    if (!*rec)
        return study_not_found(id);
    return std::move(**rec);
}

} // namespace

Result<TradeStudyRecord> Store::create_trade_study(const NewTradeStudy& study,
                                                   std::vector<NewJob> jobs,
                                                   const std::vector<std::string>& rung_specs,
                                                   bool& created) {
    const Millis now = options_.clock();
    created = false;
    if (rung_specs.size() != jobs.size())
        return Error{ErrorCode::internal, "trade study: one rung description per job", {}};
    auto out = impl_->write([&](sql::Connection& c) -> Result<TradeStudyRecord> {
        if (study.idempotency_key) {
            auto earlier =
                earlier_group_id(c, "trade_studies", *study.idempotency_key, study.body_hash);
            if (!earlier)
                return earlier.take_error();
            if (*earlier)
                return reload(c, **earlier);
        }
        const std::string id = next_id("t_", now);
        if (auto r = c.run("INSERT INTO trade_studies (id, name, state, spec, n_rungs,"
                           " idempotency_key, body_hash, created_at, updated_at)"
                           " VALUES (?, ?, 'running', ?, ?, ?, ?, ?, ?)",
                           id, study.name, study.spec_json, static_cast<std::int64_t>(jobs.size()),
                           study.idempotency_key, study.body_hash, now, now);
            !r)
            return r.take_error();
        const std::int64_t study_seq = c.last_insert_rowid();
        for (size_t i = 0; i < jobs.size(); ++i) {
            jobs[i].idempotency_key.reset();
            auto job = insert_job(c, jobs[i], now);
            if (!job)
                return job.take_error();
            if (auto r =
                    c.run("INSERT INTO trade_study_rungs (study_seq, rung, job_seq, spec)"
                          " VALUES (?, ?, ?, ?)",
                          study_seq, static_cast<std::int64_t>(i), job->job.seq, rung_specs[i]);
                !r)
                return r.take_error();
        }
        created = true;
        return reload(c, id);
    });
    if (out && created)
        bump_queue();
    return out;
}

Result<TradeStudyRecord> Store::get_trade_study(std::string_view id) {
    return impl_->read([&](sql::Connection& c) {
        return with_study(
            c, id, [](TradeStudyRecord& s) -> Result<TradeStudyRecord> { return std::move(s); });
    });
}

Result<TradeStudyPage> Store::list_trade_studies(std::optional<std::string> state, int limit,
                                                 std::optional<std::int64_t> before_seq) {
    Filters f;
    f.add(state.has_value(), " AND state = ?", state.value_or(""));
    static const std::string select =
        std::string("SELECT ") + kStudyColumns + " FROM trade_studies";
    return impl_->read([&](sql::Connection& c) -> Result<TradeStudyPage> {
        auto page =
            keyset_page<TradeStudyPage>(c, select, std::move(f), before_seq, limit, read_study);
        if (!page)
            return page;
        for (auto& s : page->items)
            if (auto r = load_rung_counts(c, s); !r)
                return r.take_error();
        return page;
    });
}

Result<std::vector<TradeRungRow>> Store::trade_study_rungs(std::string_view id) {
    return impl_->read([&](sql::Connection& c) -> Result<std::vector<TradeRungRow>> {
        auto s = load_study(c, id);
        if (!s)
            return s.take_error();
        if (!*s)
            return study_not_found(id);
        // Only the parts the analysis reads: a DEM result's histogram and series stay in SQLite.
        std::vector<TradeRungRow> rows;
        auto r = c.each(
            "SELECT r.rung, j.id, j.state, r.spec,"
            " CASE WHEN res.result IS NULL THEN NULL ELSE json_object("
            "  'metric_stats', json_extract(res.result, '$.metric_stats'),"
            "  'sample', json_extract(res.result, '$.sample'),"
            "  'level_settings', json_extract(res.result, '$.level_settings'),"
            "  'timing', json_extract(res.result, '$.timing')) END,"
            " j.error"
            " FROM trade_study_rungs r JOIN jobs j ON j.seq = r.job_seq"
            " LEFT JOIN results res ON res.job_seq = j.seq"
            " WHERE r.study_seq = ? ORDER BY r.rung",
            [&](const sql::Statement& st) {
                rows.push_back({st.int64(0), st.text(1),
                                parse_job_state(st.text(2)).value_or(JobState::queued), st.text(3),
                                st.opt_text(4), st.opt_text(5)});
            },
            (*s)->seq);
        if (!r)
            return r.take_error();
        return rows;
    });
}

Result<std::optional<std::string>> unsettled_trade_study_of_job(sql::Connection& c,
                                                                std::string_view job_id) {
    static const std::string q =
        std::string("SELECT t.id FROM jobs j JOIN trade_study_rungs r ON r.job_seq = j.seq"
                    " JOIN trade_studies t ON t.seq = r.study_seq WHERE j.id = ? AND ") +
        kUnsettled + " LIMIT 1";
    return c.first(
        q, [](const sql::Statement& st) { return st.text(0); }, job_id);
}

Result<std::vector<std::string>> Store::unsettled_trade_studies() {
    static const std::string q =
        std::string("SELECT t.id FROM trade_studies t WHERE ") + kUnsettled + " ORDER BY t.seq";
    return impl_->read([&](sql::Connection& c) -> Result<std::vector<std::string>> {
        std::vector<std::string> ids;
        auto r = c.each(q, [&](const sql::Statement& st) { ids.push_back(st.text(0)); });
        if (!r)
            return r.take_error();
        return ids;
    });
}

Result<TradeStudyRecord>
Store::complete_trade_study(std::string_view id, std::optional<std::string> analysis_json,
                            std::optional<std::string> analysis_error_json) {
    const Millis now = options_.clock();
    return impl_->write([&](sql::Connection& c) {
        return with_study(c, id, [&](TradeStudyRecord& s) -> Result<TradeStudyRecord> {
            if (s.analysis_json || s.analysis_error_json || s.state == "completed")
                return std::move(s); // computed once
            // A cancelled study keeps its state and the time it was cancelled; its analysis
            // covers the rungs that finished (the analysis marks itself partial).
            auto r = s.state == "running"
                         ? c.run("UPDATE trade_studies SET state = 'completed', analysis = ?,"
                                 " analysis_error = ?, finished_at = ?, updated_at = ?"
                                 " WHERE seq = ?",
                                 analysis_json, analysis_error_json, now, now, s.seq)
                         : c.run("UPDATE trade_studies SET analysis = ?, analysis_error = ?,"
                                 " updated_at = ? WHERE seq = ?",
                                 analysis_json, analysis_error_json, now, s.seq);
            if (!r)
                return r.take_error();
            return reload(c, id);
        });
    });
}

Result<TradeStudyRecord> Store::cancel_trade_study(std::string_view id) {
    const Millis now = options_.clock();
    return impl_->write([&](sql::Connection& c) {
        return with_study(c, id, [&](TradeStudyRecord& s) -> Result<TradeStudyRecord> {
            if (s.state != "running")
                return Error{ErrorCode::conflict, "trade study is already " + s.state, {}};
            if (auto r = c.run("UPDATE jobs SET state = 'cancelled', finished_at = ?,"
                               " updated_at = ? WHERE state = 'queued' AND seq IN"
                               " (SELECT job_seq FROM trade_study_rungs WHERE study_seq = ?)",
                               now, now, s.seq);
                !r)
                return r.take_error();
            if (auto r = c.run("UPDATE jobs SET cancel_requested = 1, updated_at = ?"
                               " WHERE state IN ('leased','running') AND seq IN"
                               " (SELECT job_seq FROM trade_study_rungs WHERE study_seq = ?)",
                               now, s.seq);
                !r)
                return r.take_error();
            if (auto r = c.run("UPDATE trade_studies SET state = 'cancelled', finished_at = ?,"
                               " updated_at = ? WHERE seq = ?",
                               now, now, s.seq);
                !r)
                return r.take_error();
            return reload(c, id);
        });
    });
}

} // namespace sowsim::db
