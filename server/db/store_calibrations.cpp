// Calibrations: the calibration (next version of its device) and its run jobs created in one
// transaction, the runs with the parts of their results the fit reads, the fit stored once,
// cancellation of every run.
#include "db/store_impl.hpp"

namespace sowsim::db {
namespace {

const char* const kCalibrationColumns =
    "seq, id, name, device, version, state, spec, n_runs, fit, fit_error, created_at, updated_at,"
    " finished_at";

CalibrationRecord read_calibration(const sql::Statement& st) {
    CalibrationRecord s;
    s.seq = st.int64(0);
    s.id = st.text(1);
    s.name = st.opt_text(2);
    s.device = st.text(3);
    s.version = static_cast<int>(st.int64(4));
    s.state = st.text(5);
    s.spec_json = st.text(6);
    s.n_runs = static_cast<int>(st.int64(7));
    s.fit_json = st.opt_text(8);
    s.fit_error_json = st.opt_text(9);
    s.created_at = st.int64(10);
    s.updated_at = st.int64(11);
    s.finished_at = st.opt_int64(12);
    return s;
}

Result<void> load_run_counts(sql::Connection& c, CalibrationRecord& s) {
    auto counts = count_states(c,
                               "SELECT j.state, COUNT(*) FROM calibration_runs r"
                               " JOIN jobs j ON j.seq = r.job_seq WHERE r.calibration_seq = ?"
                               " GROUP BY j.state",
                               s.seq);
    if (!counts)
        return counts.take_error();
    s.runs_by_state = std::move(*counts);
    return {};
}

Result<std::optional<CalibrationRecord>> load(sql::Connection& c, std::string_view id) {
    static const std::string q =
        std::string("SELECT ") + kCalibrationColumns + " FROM calibrations WHERE id = ?";
    auto rec = c.first(q, read_calibration, id);
    if (!rec)
        return rec.take_error();
    if (*rec)
        if (auto r = load_run_counts(c, **rec); !r)
            return r.take_error();
    return rec;
}

template <class Fn>
auto with_calibration(sql::Connection& c, std::string_view id, Fn&& fn)
    -> Result<CalibrationRecord> {
    auto s = load(c, id);
    if (!s)
        return s.take_error();
    if (!*s)
        return Error{ErrorCode::not_found, "no calibration with id '" + std::string(id) + "'", {}};
    return fn(**s);
}

Result<CalibrationRecord> reload(sql::Connection& c, std::string_view id) {
    return with_calibration(
        c, id, [](CalibrationRecord& s) -> Result<CalibrationRecord> { return std::move(s); });
}

} // namespace

Result<CalibrationRecord> Store::create_calibration(const NewCalibration& cal,
                                                    std::vector<NewJob> jobs,
                                                    const std::vector<std::string>& run_specs,
                                                    bool& created) {
    const Millis now = options_.clock();
    created = false;
    if (run_specs.size() != jobs.size())
        return Error{ErrorCode::internal, "calibration: one run description per job", {}};
    auto out = impl_->write([&](sql::Connection& c) -> Result<CalibrationRecord> {
        if (cal.idempotency_key) {
            auto earlier = earlier_group_id(c, "calibrations", *cal.idempotency_key, cal.body_hash);
            if (!earlier)
                return earlier.take_error();
            if (*earlier)
                return reload(c, **earlier);
        }
        // The version is the device's next one, taken inside the write transaction.
        auto version = c.first(
            "SELECT COALESCE(MAX(version), 0) + 1 FROM calibrations WHERE device = ?",
            [](const sql::Statement& st) { return st.int64(0); }, cal.device);
        if (!version)
            return version.take_error();
        const std::string id = next_id("c_", now);
        if (auto r = c.run("INSERT INTO calibrations (id, name, device, version, state, spec,"
                           " n_runs, idempotency_key, body_hash, created_at, updated_at)"
                           " VALUES (?, ?, ?, ?, 'running', ?, ?, ?, ?, ?, ?)",
                           id, cal.name, cal.device, version->value_or(1), cal.spec_json,
                           static_cast<std::int64_t>(jobs.size()), cal.idempotency_key,
                           cal.body_hash, now, now);
            !r)
            return r.take_error();
        const std::int64_t cal_seq = c.last_insert_rowid();
        for (size_t i = 0; i < jobs.size(); ++i) {
            jobs[i].idempotency_key.reset();
            auto job = insert_job(c, jobs[i], now);
            if (!job)
                return job.take_error();
            if (auto r = c.run("INSERT INTO calibration_runs (calibration_seq, run, job_seq, spec)"
                               " VALUES (?, ?, ?, ?)",
                               cal_seq, static_cast<std::int64_t>(i), job->job.seq, run_specs[i]);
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

Result<CalibrationRecord> Store::get_calibration(std::string_view id) {
    return impl_->read([&](sql::Connection& c) { return reload(c, id); });
}

Result<CalibrationPage> Store::list_calibrations(std::optional<std::string> state,
                                                 std::optional<std::string> device, int limit,
                                                 std::optional<std::int64_t> before_seq) {
    Filters f;
    f.add(state.has_value(), " AND state = ?", state.value_or(""));
    f.add(device.has_value(), " AND device = ?", device.value_or(""));
    static const std::string select =
        std::string("SELECT ") + kCalibrationColumns + " FROM calibrations";
    return impl_->read([&](sql::Connection& c) -> Result<CalibrationPage> {
        auto page = keyset_page<CalibrationPage>(c, select, std::move(f), before_seq, limit,
                                                 read_calibration);
        if (!page)
            return page;
        for (auto& s : page->items)
            if (auto r = load_run_counts(c, s); !r)
                return r.take_error();
        return page;
    });
}

Result<std::vector<CalibrationRunRow>> Store::calibration_runs(std::string_view id) {
    return impl_->read([&](sql::Connection& c) -> Result<std::vector<CalibrationRunRow>> {
        auto s = load(c, id);
        if (!s)
            return s.take_error();
        if (!*s)
            return Error{
                ErrorCode::not_found, "no calibration with id '" + std::string(id) + "'", {}};
        // Only the parts the fit reads: a DEM result's histogram and series stay in SQLite.
        std::vector<CalibrationRunRow> rows;
        auto r = c.each(
            "SELECT r.run, j.id, j.state, r.spec, j.document,"
            " CASE WHEN res.result IS NULL THEN NULL ELSE json_object("
            "  'metric_stats', json_extract(res.result, '$.metric_stats'),"
            "  'level_settings', json_extract(res.result, '$.level_settings')) END"
            " FROM calibration_runs r JOIN jobs j ON j.seq = r.job_seq"
            " LEFT JOIN results res ON res.job_seq = j.seq"
            " WHERE r.calibration_seq = ? ORDER BY r.run",
            [&](const sql::Statement& st) {
                rows.push_back({st.int64(0), st.text(1),
                                parse_job_state(st.text(2)).value_or(JobState::queued), st.text(3),
                                st.text(4), st.opt_text(5)});
            },
            (*s)->seq);
        if (!r)
            return r.take_error();
        return rows;
    });
}

Result<std::optional<std::string>> running_calibration_of_job(sql::Connection& c,
                                                              std::string_view job_id) {
    return c.first(
        "SELECT k.id FROM jobs j JOIN calibration_runs r ON r.job_seq = j.seq"
        " JOIN calibrations k ON k.seq = r.calibration_seq"
        " WHERE j.id = ? AND k.state = 'running' LIMIT 1",
        [](const sql::Statement& st) { return st.text(0); }, job_id);
}

Result<CalibrationRecord> Store::finish_calibration(std::string_view id,
                                                    std::optional<std::string> fit_json,
                                                    std::optional<std::string> fit_error_json) {
    const Millis now = options_.clock();
    return impl_->write([&](sql::Connection& c) {
        return with_calibration(c, id, [&](CalibrationRecord& s) -> Result<CalibrationRecord> {
            if (s.state != "running")
                return std::move(s); // fitted once
            const std::string state = fit_json ? "completed" : "failed";
            if (auto r = c.run("UPDATE calibrations SET state = ?, fit = ?, fit_error = ?,"
                               " finished_at = ?, updated_at = ? WHERE seq = ?",
                               state, fit_json, fit_error_json, now, now, s.seq);
                !r)
                return r.take_error();
            return reload(c, id);
        });
    });
}

Result<CalibrationRecord> Store::cancel_calibration(std::string_view id) {
    const Millis now = options_.clock();
    auto out = impl_->write([&](sql::Connection& c) {
        return with_calibration(c, id, [&](CalibrationRecord& s) -> Result<CalibrationRecord> {
            if (s.state != "running")
                return Error{ErrorCode::conflict, "calibration is already " + s.state, {}};
            if (auto r = c.run("UPDATE jobs SET state = 'cancelled', finished_at = ?,"
                               " updated_at = ? WHERE state = 'queued' AND seq IN"
                               " (SELECT job_seq FROM calibration_runs WHERE calibration_seq = ?)",
                               now, now, s.seq);
                !r)
                return r.take_error();
            if (auto r = c.run("UPDATE jobs SET cancel_requested = 1, updated_at = ?"
                               " WHERE state IN ('leased','running') AND seq IN"
                               " (SELECT job_seq FROM calibration_runs WHERE calibration_seq = ?)",
                               now, s.seq);
                !r)
                return r.take_error();
            if (auto r = c.run("UPDATE calibrations SET state = 'cancelled', finished_at = ?,"
                               " updated_at = ? WHERE seq = ?",
                               now, now, s.seq);
                !r)
                return r.take_error();
            return reload(c, id);
        });
    });
    if (out)
        bump_control();
    return out;
}

} // namespace sowsim::db
