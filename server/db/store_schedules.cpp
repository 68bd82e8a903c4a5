// Schedules: cron + time zone + sweep template, their next fire time and their history.
#include "db/store_impl.hpp"

namespace sowsim::db {
namespace {

const char* const kScheduleColumns =
    "seq, id, name, cron, timezone, template, overlap, enabled, next_fire_at, last_fire_at,"
    " created_at, updated_at";

ScheduleRecord read_schedule(const sql::Statement& st) {
    ScheduleRecord s;
    s.seq = st.int64(0);
    s.id = st.text(1);
    s.name = st.opt_text(2);
    s.cron = st.text(3);
    s.timezone = st.text(4);
    s.template_json = st.text(5);
    s.overlap = st.text(6);
    s.enabled = st.int64(7) != 0;
    s.next_fire_at = st.opt_int64(8);
    s.last_fire_at = st.opt_int64(9);
    s.created_at = st.int64(10);
    s.updated_at = st.int64(11);
    return s;
}

Result<std::optional<ScheduleRecord>> load(sql::Connection& c, std::string_view id) {
    static const std::string q =
        std::string("SELECT ") + kScheduleColumns + " FROM schedules WHERE id = ?";
    return c.first(q, read_schedule, id);
}

Error schedule_not_found(std::string_view id) {
    return Error{ErrorCode::not_found, "no schedule with id '" + std::string(id) + "'", {}};
}

} // namespace

Result<ScheduleRecord> Store::create_schedule(ScheduleRecord s) {
    const Millis now = options_.clock();
    return impl_->write([&](sql::Connection& c) -> Result<ScheduleRecord> {
        s.id = next_id("c_", now);
        s.created_at = s.updated_at = now;
        if (auto r = c.run(
                "INSERT INTO schedules (id, name, cron, timezone, template, overlap, enabled,"
                " next_fire_at, created_at, updated_at) VALUES (?, ?, ?, ?, ?, ?, ?, ?, ?, ?)",
                s.id, s.name, s.cron, s.timezone, s.template_json, s.overlap, s.enabled ? 1 : 0,
                s.next_fire_at, now, now);
            !r)
            return r.take_error();
        s.seq = c.last_insert_rowid();
        return s;
    });
}

Result<ScheduleRecord> Store::get_schedule(std::string_view id) {
    return impl_->read([&](sql::Connection& c) -> Result<ScheduleRecord> {
        auto s = load(c, id);
        if (!s)
            return s.take_error();
        if (!*s)
            return schedule_not_found(id);
        return std::move(**s);
    });
}

Result<std::vector<ScheduleRecord>> Store::list_schedules() {
    return impl_->read([&](sql::Connection& c) -> Result<std::vector<ScheduleRecord>> {
        static const std::string q =
            std::string("SELECT ") + kScheduleColumns + " FROM schedules ORDER BY seq DESC";
        std::vector<ScheduleRecord> out;
        auto r = c.each(q, [&](const sql::Statement& st) { out.push_back(read_schedule(st)); });
        if (!r)
            return r.take_error();
        return out;
    });
}

Result<void> Store::delete_schedule(std::string_view id) {
    return impl_->write([&](sql::Connection& c) -> Result<void> {
        if (auto r = c.run("DELETE FROM schedules WHERE id = ?", id); !r)
            return r;
        if (c.changes() == 0)
            return schedule_not_found(id);
        return {};
    });
}

Result<std::vector<ScheduleRun>> Store::schedule_history(std::string_view id, int limit) {
    return impl_->read([&](sql::Connection& c) -> Result<std::vector<ScheduleRun>> {
        auto s = load(c, id);
        if (!s)
            return s.take_error();
        if (!*s)
            return schedule_not_found(id);
        std::vector<ScheduleRun> out;
        auto r = c.each(
            "SELECT scheduled_for, fired_at, outcome, sweep_id, detail FROM schedule_runs"
            " WHERE schedule_seq = ? ORDER BY id DESC LIMIT ?",
            [&](const sql::Statement& st) {
                out.push_back({st.int64(0), st.int64(1), st.text(2), st.opt_text(3), st.text(4)});
            },
            (*s)->seq, limit);
        if (!r)
            return r.take_error();
        return out;
    });
}

Result<std::vector<ScheduleRecord>> Store::due_schedules(Millis now) {
    return impl_->read([&](sql::Connection& c) -> Result<std::vector<ScheduleRecord>> {
        static const std::string q =
            std::string("SELECT ") + kScheduleColumns +
            " FROM schedules WHERE enabled = 1 AND next_fire_at <= ? ORDER BY next_fire_at";
        std::vector<ScheduleRecord> out;
        auto r = c.each(
            q, [&](const sql::Statement& st) { out.push_back(read_schedule(st)); }, now);
        if (!r)
            return r.take_error();
        return out;
    });
}

Result<void> Store::record_schedule_fire(std::string_view id, const ScheduleRun& run,
                                         std::optional<Millis> next_fire_at) {
    const Millis now = options_.clock();
    return impl_->write([&](sql::Connection& c) -> Result<void> {
        auto s = load(c, id);
        if (!s)
            return s.take_error();
        if (!*s)
            return schedule_not_found(id);
        if (auto r = c.run("INSERT INTO schedule_runs (schedule_seq, scheduled_for, fired_at,"
                           " outcome, sweep_id, detail) VALUES (?, ?, ?, ?, ?, ?)",
                           (*s)->seq, run.scheduled_for, run.fired_at, run.outcome, run.sweep_id,
                           run.detail_json);
            !r)
            return r;
        return c.run("UPDATE schedules SET next_fire_at = ?, last_fire_at = ?, updated_at = ?"
                     " WHERE seq = ?",
                     next_fire_at, run.scheduled_for, now, (*s)->seq);
    });
}

} // namespace sowsim::db
