// Jobs from the client's side: submit (idempotent), get, list with keyset pagination, cancel.
#include "db/store_impl.hpp"

#include <mutex>

namespace sowsim::db {

const char* const kJobColumns =
    "seq, id, state, device, fidelity, name, tags, priority, attempts, max_attempts, worker_id,"
    " lease_expires_at, progress, stage, error, created_at, updated_at, started_at, finished_at,"
    " sweep_id, sweep_run, cancel_requested,"
    " EXISTS (SELECT 1 FROM traces t WHERE t.job_seq = jobs.seq), document";

JobRecord read_job(const sql::Statement& st, bool with_document) {
    JobRecord j;
    j.seq = st.int64(0);
    j.id = st.text(1);
    j.state = parse_job_state(st.text(2)).value_or(JobState::queued);
    j.device = st.text(3);
    j.fidelity = st.text(4);
    j.name = st.opt_text(5);
    j.tags_json = st.text(6);
    j.priority = static_cast<int>(st.int64(7));
    j.attempts = static_cast<int>(st.int64(8));
    j.max_attempts = static_cast<int>(st.int64(9));
    j.worker_id = st.opt_text(10);
    j.lease_expires_at = st.opt_int64(11);
    j.progress = st.real(12);
    j.stage = st.opt_text(13);
    j.error_json = st.opt_text(14);
    j.created_at = st.int64(15);
    j.updated_at = st.int64(16);
    j.started_at = st.opt_int64(17);
    j.finished_at = st.opt_int64(18);
    j.sweep_id = st.opt_text(19);
    j.sweep_run = st.opt_int64(20);
    j.cancel_requested = st.int64(21) != 0;
    j.has_trace = st.int64(22) != 0;
    if (with_document)
        j.document = st.text(23);
    return j;
}

namespace {

std::string next_job_id(Millis now) {
    return next_id("j_", now);
}

Result<std::optional<JobRecord>> load_job(sql::Connection& c, std::string_view id,
                                          bool with_document) {
    static const std::string q = std::string("SELECT ") + kJobColumns + " FROM jobs WHERE id = ?";
    return c.first(
        q, [&](const sql::Statement& st) { return read_job(st, with_document); }, id);
}

Error job_not_found(std::string_view id) {
    return Error{ErrorCode::not_found, "no job with id '" + std::string(id) + "'", {}};
}

} // namespace

Result<std::optional<std::string>> earlier_group_id(sql::Connection& c, const char* table,
                                                    const std::string& idempotency_key,
                                                    const std::string& body_hash) {
    auto earlier = c.first(
        std::string("SELECT id, body_hash FROM ") + table + " WHERE idempotency_key = ?",
        [](const sql::Statement& st) {
            return std::make_pair(st.text(0), st.opt_text(1).value_or(""));
        },
        idempotency_key);
    if (!earlier)
        return earlier.take_error();
    if (!*earlier)
        return std::optional<std::string>();
    if ((*earlier)->second != body_hash)
        return Error::at(ErrorCode::conflict, "/header/Idempotency-Key",
                         "this Idempotency-Key was used before with a different body");
    return std::optional<std::string>((*earlier)->first);
}

std::string next_id(const char* prefix, Millis now) {
    static std::mutex mu;
    static std::uint64_t last = 0;
    std::uint64_t value = static_cast<std::uint64_t>(now) << 16;
    {
        std::lock_guard lock(mu);
        if (value <= last)
            value = last + 1;
        last = value;
    }
    static constexpr char kDigits[] = "0123456789abcdefghjkmnpqrstvwxyz";
    std::string out = prefix;
    const size_t base = out.size();
    out.resize(base + 13);
    for (int i = 12; i >= 0; --i) {
        out[base + static_cast<size_t>(i)] = kDigits[value & 31u];
        value >>= 5;
    }
    return out;
}

std::string json_quote(std::string_view s) {
    std::string out = "\"";
    for (char ch : s) {
        switch (ch) {
        case '"':
            out += "\\\"";
            break;
        case '\\':
            out += "\\\\";
            break;
        case '\n':
            out += "\\n";
            break;
        case '\t':
            out += "\\t";
            break;
        default:
            if (static_cast<unsigned char>(ch) < 0x20) {
                static constexpr char hex[] = "0123456789abcdef";
                out += "\\u00";
                out += hex[(ch >> 4) & 0xf];
                out += hex[ch & 0xf];
            } else {
                out += ch;
            }
        }
    }
    return out + "\"";
}

Result<void> add_event(sql::Connection& c, std::int64_t job_seq, Millis at, const char* kind,
                       const std::string& detail_json) {
    return c.run("INSERT INTO job_events (job_seq, at, kind, detail) VALUES (?, ?, ?, ?)", job_seq,
                 at, kind, detail_json);
}

Result<SubmitOutcome> insert_job(sql::Connection& c, const NewJob& job, Millis now) {
    if (job.idempotency_key) {
        static const std::string q = std::string("SELECT ") + kJobColumns +
                                     ", body_hash FROM jobs WHERE idempotency_key = ?";
        auto earlier = c.first(
            q,
            [](const sql::Statement& st) {
                return std::make_pair(read_job(st, true), st.text(24));
            },
            *job.idempotency_key);
        if (!earlier)
            return earlier.take_error();
        if (*earlier) {
            if ((*earlier)->second != job.body_hash)
                return Error::at(ErrorCode::conflict, "/header/Idempotency-Key",
                                 "this Idempotency-Key was used before with a different body");
            return SubmitOutcome{std::move((*earlier)->first), false};
        }
    }
    JobRecord rec;
    rec.id = next_job_id(now);
    rec.state = JobState::queued;
    rec.device = job.device;
    rec.fidelity = job.fidelity;
    rec.name = job.name;
    rec.priority = job.priority;
    rec.max_attempts = job.max_attempts;
    rec.created_at = rec.updated_at = now;
    rec.sweep_id = job.sweep_id;
    rec.sweep_run = job.sweep_run;
    rec.document = job.document;
    {
        std::string tags = "[";
        for (size_t i = 0; i < job.tags.size(); ++i) {
            if (i)
                tags += ',';
            tags += '"';
            for (char ch : job.tags[i]) {
                // Tags are validated by the job schema; escape anyway so the column stays JSON.
                if (ch == '"' || ch == '\\')
                    tags += '\\';
                tags += ch;
            }
            tags += '"';
        }
        tags += "]";
        rec.tags_json = tags;
    }
    if (auto r = c.run(
            "INSERT INTO jobs (id, state, device, fidelity, name, tags, priority, max_attempts,"
            " created_at, updated_at, idempotency_key, body_hash, sweep_id, sweep_run, document)"
            " VALUES (?, 'queued', ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?)",
            rec.id, rec.device, rec.fidelity, rec.name, rec.tags_json, rec.priority,
            rec.max_attempts, now, now, job.idempotency_key, job.body_hash, rec.sweep_id,
            rec.sweep_run, rec.document);
        !r)
        return r.take_error();
    rec.seq = c.last_insert_rowid();
    for (const auto& tag : job.tags) {
        if (auto r =
                c.run("INSERT OR IGNORE INTO job_tags (tag, job_seq) VALUES (?, ?)", tag, rec.seq);
            !r)
            return r.take_error();
    }
    if (auto r = add_event(c, rec.seq, now, "submitted", "{}"); !r)
        return r.take_error();
    return SubmitOutcome{std::move(rec), true};
}

Result<SubmitOutcome> Store::submit_job(const NewJob& job) {
    const Millis now = options_.clock();
    auto out = impl_->write([&](sql::Connection& c) { return insert_job(c, job, now); });
    if (out && out->created)
        bump_queue();
    return out;
}

Result<std::vector<JobRecord>> Store::submit_jobs(const std::vector<NewJob>& jobs) {
    const Millis now = options_.clock();
    auto out = impl_->write([&](sql::Connection& c) -> Result<std::vector<JobRecord>> {
        std::vector<JobRecord> records;
        records.reserve(jobs.size());
        for (const NewJob& job : jobs) {
            auto r = insert_job(c, job, now);
            if (!r)
                return r.take_error();
            records.push_back(std::move(r->job));
        }
        return records;
    });
    if (out)
        bump_queue();
    return out;
}

Result<JobRecord> Store::get_job(std::string_view id, bool with_document) {
    return impl_->read([&](sql::Connection& c) -> Result<JobRecord> {
        auto job = load_job(c, id, with_document);
        if (!job)
            return job.take_error();
        if (!*job)
            return job_not_found(id);
        return std::move(**job);
    });
}

namespace {

Result<std::optional<JobIdentity>> read_job_identity(sql::Connection& c, std::string_view id) {
    return c.first(
        "SELECT device, fidelity, COALESCE(json_extract(document, '$.replicates'), 3)"
        " FROM jobs WHERE id = ?",
        [](const sql::Statement& st) {
            return JobIdentity{st.text(0), st.text(1), st.int64(2)};
        },
        id);
}

} // namespace

Result<std::optional<JobIdentity>> Store::job_identity(std::string_view id) {
    return impl_->read([&](sql::Connection& c) { return read_job_identity(c, id); });
}

Result<std::vector<std::optional<JobIdentity>>>
Store::job_identities(const std::vector<std::string>& ids) {
    return impl_->read([&](sql::Connection& c) -> Result<std::vector<std::optional<JobIdentity>>> {
        std::vector<std::optional<JobIdentity>> out;
        out.reserve(ids.size());
        for (const auto& id : ids) {
            auto one = read_job_identity(c, id);
            if (!one)
                return one.take_error();
            out.push_back(std::move(*one));
        }
        return out;
    });
}

Result<std::vector<GroupsToSettle>>
Store::groups_to_settle(const std::vector<std::string>& job_ids) {
    return impl_->read([&](sql::Connection& c) -> Result<std::vector<GroupsToSettle>> {
        std::vector<GroupsToSettle> out;
        out.reserve(job_ids.size());
        for (const auto& id : job_ids) {
            auto sweep = finished_running_sweep_of_job(c, id);
            if (!sweep)
                return sweep.take_error();
            auto study = unsettled_trade_study_of_job(c, id);
            if (!study)
                return study.take_error();
            auto calibration = running_calibration_of_job(c, id);
            if (!calibration)
                return calibration.take_error();
            out.push_back({std::move(*sweep), std::move(*study), std::move(*calibration)});
        }
        return out;
    });
}

Result<JobPage> Store::list_jobs(const JobQuery& q) {
    Filters f;
    f.add(q.state.has_value(), " AND state = ?",
          q.state ? std::string(to_string(*q.state)) : std::string());
    f.add(q.device.has_value(), " AND device = ?", q.device.value_or(""));
    f.add(q.fidelity.has_value(), " AND fidelity = ?", q.fidelity.value_or(""));
    f.add(q.sweep_id.has_value(), " AND sweep_id = ?", q.sweep_id.value_or(""));
    f.add(q.tag.has_value(), " AND seq IN (SELECT job_seq FROM job_tags WHERE tag = ?)",
          q.tag.value_or(""));
    static const std::string select = std::string("SELECT ") + kJobColumns + " FROM jobs";
    return impl_->read([&](sql::Connection& c) {
        return keyset_page<JobPage>(c, select, std::move(f), q.before_seq, q.limit,
                                    [](const sql::Statement& st) { return read_job(st, false); });
    });
}

Result<JobRecord> Store::cancel_job(std::string_view id) {
    const Millis now = options_.clock();
    auto out = impl_->write([&](sql::Connection& c) -> Result<JobRecord> {
        auto job = load_job(c, id, true);
        if (!job)
            return job.take_error();
        if (!*job)
            return job_not_found(id);
        JobRecord rec = std::move(**job);
        if (is_terminal(rec.state)) {
            return Error{
                ErrorCode::conflict, std::string("job is already ") + to_string(rec.state), {}};
        }
        if (rec.state == JobState::queued) {
            if (auto r = c.run("UPDATE jobs SET state = 'cancelled', finished_at = ?,"
                               " updated_at = ? WHERE seq = ?",
                               now, now, rec.seq);
                !r)
                return r.take_error();
            rec.state = JobState::cancelled;
            rec.finished_at = now;
        } else {
            if (auto r = c.run("UPDATE jobs SET cancel_requested = 1, updated_at = ? WHERE seq = ?",
                               now, rec.seq);
                !r)
                return r.take_error();
            rec.cancel_requested = true;
        }
        rec.updated_at = now;
        if (auto r = add_event(c, rec.seq, now, "cancel_requested", "{}"); !r)
            return r.take_error();
        return rec;
    });
    if (out && out->cancel_requested)
        bump_control(); // a held heartbeat of its worker answers "cancel" now
    return out;
}

Result<std::vector<JobEvent>> Store::job_events(std::string_view id) {
    return impl_->read([&](sql::Connection& c) -> Result<std::vector<JobEvent>> {
        std::vector<JobEvent> events;
        if (auto r = c.each(
                "SELECT e.at, e.kind, e.detail FROM job_events e JOIN jobs j"
                " ON j.seq = e.job_seq WHERE j.id = ? ORDER BY e.id",
                [&](const sql::Statement& st) {
                    events.push_back({st.int64(0), st.text(1), st.text(2)});
                },
                id);
            !r)
            return r.take_error();
        if (events.empty()) {
            auto job = load_job(c, id, false);
            if (!job)
                return job.take_error();
            if (!*job)
                return job_not_found(id);
        }
        return events;
    });
}

} // namespace sowsim::db
