// Jobs from the worker's side: leasing in batches, heartbeats, completion (first one wins),
// failure with retry and backoff, and requeueing of lapsed leases.
#include "db/store_impl.hpp"

#include <algorithm>
#include <random>

namespace sowsim::db {
namespace {

// 128 random bits as 32 hex digits: unguessable, so only the worker that got the lease holds it.
std::string new_lease_token() {
    static std::mutex mu;
    static std::random_device rd;
    std::uint64_t words[2];
    {
        std::lock_guard lock(mu);
        for (auto& w : words)
            w = (static_cast<std::uint64_t>(rd()) << 32) ^ rd();
    }
    static constexpr char kHex[] = "0123456789abcdef";
    std::string out;
    out.reserve(32);
    for (std::uint64_t w : words)
        for (int shift = 60; shift >= 0; shift -= 4)
            out += kHex[(w >> shift) & 0xf];
    return out;
}

// Requeues (or fails, past max_attempts) every job whose lease lapsed before `now`.
Result<ReapResult> reap_in_txn(sql::Connection& c, Millis now) {
    struct Lapsed {
        std::int64_t seq;
        int attempts;
        int max_attempts;
        bool cancel;
        std::string worker;
    };
    std::vector<Lapsed> lapsed;
    if (auto r = c.each(
            "SELECT seq, attempts, max_attempts, cancel_requested, worker_id"
            " FROM jobs INDEXED BY jobs_active_lease WHERE state IN "
            "('leased','running') AND lease_expires_at < ?",
            [&](const sql::Statement& st) {
                lapsed.push_back({st.int64(0), static_cast<int>(st.int64(1)),
                                  static_cast<int>(st.int64(2)), st.int64(3) != 0, st.text(4)});
            },
            now);
        !r)
        return r.take_error();
    ReapResult out;
    for (const Lapsed& l : lapsed) {
        const std::string detail = "{\"worker_id\":" + json_quote(l.worker) +
                                   ",\"attempt\":" + std::to_string(l.attempts) + "}";
        if (l.cancel) {
            if (auto r = c.run(
                    "UPDATE jobs SET state = 'cancelled', worker_id = NULL, lease_token = NULL,"
                    " lease_expires_at = NULL, finished_at = ?, updated_at = ? WHERE seq = ?",
                    now, now, l.seq);
                !r)
                return r.take_error();
        } else if (l.attempts >= l.max_attempts) {
            const std::string error =
                "{\"code\":\"lease_expired\",\"message\":\"the worker's lease lapsed on attempt " +
                std::to_string(l.attempts) + " of " + std::to_string(l.max_attempts) +
                "; no attempts left\",\"errors\":[]}";
            if (auto r = c.run("UPDATE jobs SET state = 'failed', error = ?, worker_id = NULL,"
                               " lease_token = NULL, lease_expires_at = NULL, finished_at = ?,"
                               " updated_at = ? WHERE seq = ?",
                               error, now, now, l.seq);
                !r)
                return r.take_error();
            ++out.failed;
        } else {
            if (auto r = c.run("UPDATE jobs SET state = 'queued', worker_id = NULL,"
                               " lease_token = NULL, lease_expires_at = NULL, progress = 0,"
                               " stage = NULL, not_before = ?, updated_at = ? WHERE seq = ?",
                               now, now, l.seq);
                !r)
                return r.take_error();
            ++out.requeued;
        }
        if (auto r = add_event(c, l.seq, now, "lease_expired", detail); !r)
            return r.take_error();
    }
    return out;
}

struct ActiveJob {
    std::int64_t seq = 0;
    JobState state = JobState::queued;
    int attempts = 0;
    int max_attempts = 0;
    std::optional<std::string> worker_id;
    bool cancel = false;
    std::optional<Millis> started_at;
    std::optional<std::string> lease_token;
    std::optional<std::string> completed_token;
    // Whether `token` is the lease this job is held under now.
    bool held_by(const std::string& token) const {
        return (state == JobState::leased || state == JobState::running) && lease_token &&
               !token.empty() && *lease_token == token;
    }
};

Result<std::optional<ActiveJob>> load_active(sql::Connection& c, std::string_view id) {
    return c.first(
        "SELECT seq, state, attempts, worker_id, cancel_requested, started_at, max_attempts,"
        " lease_token, completed_token FROM jobs WHERE id = ?",
        [](const sql::Statement& st) {
            ActiveJob a;
            a.seq = st.int64(0);
            a.state = parse_job_state(st.text(1)).value_or(JobState::queued);
            a.attempts = static_cast<int>(st.int64(2));
            a.worker_id = st.opt_text(3);
            a.cancel = st.int64(4) != 0;
            a.started_at = st.opt_int64(5);
            a.max_attempts = static_cast<int>(st.int64(6));
            a.lease_token = st.opt_text(7);
            a.completed_token = st.opt_text(8);
            return a;
        },
        id);
}

Result<JobRecord> reload(sql::Connection& c, std::int64_t seq) {
    static const std::string q = std::string("SELECT ") + kJobColumns + " FROM jobs WHERE seq = ?";
    auto job = c.first(
        q, [](const sql::Statement& st) { return read_job(st, false); }, seq);
    if (!job)
        return job.take_error();
    if (!*job)
        return Error{ErrorCode::internal, "job vanished inside its transaction", {}};
    return std::move(**job);
}

Result<void> mark_cancelled(sql::Connection& c, std::int64_t seq, Millis now) {
    if (auto r = c.run("UPDATE jobs SET state = 'cancelled', worker_id = NULL, lease_token = NULL,"
                       " lease_expires_at = NULL, finished_at = ?, updated_at = ? WHERE seq = ?",
                       now, now, seq);
        !r)
        return r;
    return add_event(c, seq, now, "cancelled", "{}");
}

} // namespace

Result<ReapResult> Store::reap_expired_leases() {
    const Millis now = options_.clock();
    auto out = impl_->write([&](sql::Connection& c) { return reap_in_txn(c, now); });
    if (out)
        count_reaped(*out);
    return out;
}

void Store::count_reaped(const ReapResult& r) {
    lease_expiries_.fetch_add(static_cast<std::uint64_t>(r.requeued + r.failed));
    if (r.requeued > 0)
        bump_queue();
}

Result<std::vector<LeasedJob>> Store::lease_jobs(const LeaseRequest& req) {
    const Millis now = options_.clock();
    std::string fidelities = "[";
    for (size_t i = 0; i < req.fidelities.size(); ++i) {
        if (i)
            fidelities += ',';
        fidelities += json_quote(req.fidelities[i]);
    }
    fidelities += "]";
    ReapResult reaped;
    auto out = impl_->write([&](sql::Connection& c) -> Result<std::vector<LeasedJob>> {
        auto r = reap_in_txn(c, now);
        if (!r)
            return r.take_error();
        reaped = *r;
        std::vector<std::int64_t> picked;
        auto pick = [&](const sql::Statement& st) { picked.push_back(st.int64(0)); };
        // Without the hint SQLite picks jobs_state_seq and sorts the whole queue on every lease;
        // this index yields the rows already in lease order.
        auto listed =
            req.fidelities.empty()
                ? c.each("SELECT seq FROM jobs INDEXED BY jobs_queue_order WHERE state = 'queued'"
                         " AND not_before <= ? ORDER BY priority DESC, seq LIMIT ?",
                         pick, now, req.max_jobs)
                : c.each("SELECT seq FROM jobs INDEXED BY jobs_queue_order WHERE state = 'queued'"
                         " AND not_before <= ? AND fidelity IN (SELECT value FROM json_each(?))"
                         " ORDER BY priority DESC, seq LIMIT ?",
                         pick, now, fidelities, req.max_jobs);
        if (!listed)
            return listed.take_error();
        std::vector<LeasedJob> leased;
        const Millis expires = now + req.lease_ms;
        for (std::int64_t seq : picked) {
            const std::string token = new_lease_token();
            auto row = c.first(
                "UPDATE jobs SET state = 'leased', attempts = attempts + 1,"
                " worker_id = ?, lease_expires_at = ?, started_at = ?, updated_at = ?,"
                " progress = 0, stage = 'leased', lease_token = ? WHERE seq = ?"
                " RETURNING id, attempts, document",
                [&](const sql::Statement& st) {
                    return LeasedJob{st.text(0), static_cast<int>(st.int64(1)), expires, st.text(2),
                                     token};
                },
                req.worker_id, expires, now, now, token, seq);
            if (!row)
                return row.take_error();
            if (!*row)
                return Error{ErrorCode::internal, "a picked job vanished inside its lease", {}};
            LeasedJob job = std::move(**row);
            const std::string detail = "{\"worker_id\":" + json_quote(req.worker_id) +
                                       ",\"attempt\":" + std::to_string(job.attempt) + "}";
            if (auto e = add_event(c, seq, now, "leased", detail); !e)
                return e.take_error();
            leased.push_back(std::move(job));
        }
        return leased;
    });
    if (out)
        count_reaped(reaped);
    return out;
}

Result<std::vector<HeartbeatAnswer>> Store::heartbeat(const std::string& worker_id,
                                                      const std::vector<HeartbeatItem>& items,
                                                      Millis lease_ms) {
    const Millis now = options_.clock();
    ReapResult reaped;
    auto out = impl_->write([&](sql::Connection& c) -> Result<std::vector<HeartbeatAnswer>> {
        auto r = reap_in_txn(c, now);
        if (!r)
            return r.take_error();
        reaped = *r;
        std::vector<HeartbeatAnswer> answers;
        for (const HeartbeatItem& item : items) {
            auto a = load_active(c, item.id);
            if (!a)
                return a.take_error();
            HeartbeatAnswer answer{item.id, HeartbeatAction::lost};
            const bool ours = *a && (*a)->held_by(item.lease_token) &&
                              (*a)->attempts == item.attempt && (*a)->worker_id == worker_id;
            if (ours && (*a)->cancel) {
                if (auto e = mark_cancelled(c, (*a)->seq, now); !e)
                    return e.take_error();
                answer.action = HeartbeatAction::cancel;
            } else if (ours) {
                const std::optional<double> progress =
                    item.progress ? std::optional<double>(std::clamp(*item.progress, 0.0, 1.0))
                                  : std::nullopt;
                if (auto e = c.run("UPDATE jobs SET state = 'running', lease_expires_at = ?,"
                                   " progress = COALESCE(?, progress),"
                                   " stage = COALESCE(?, stage), updated_at = ? WHERE seq = ?",
                                   now + lease_ms, progress, item.stage, now, (*a)->seq);
                    !e)
                    return e.take_error();
                if ((*a)->state == JobState::leased) {
                    if (auto e = add_event(c, (*a)->seq, now, "running", "{}"); !e)
                        return e.take_error();
                }
                answer.action = HeartbeatAction::continue_running;
            }
            answers.push_back(std::move(answer));
        }
        return answers;
    });
    if (out)
        count_reaped(reaped);
    return out;
}

namespace {

// One completion inside the caller's write transaction (complete_job, complete_jobs). With
// whole_record false the answer's job holds only what this call knows (id, seq, state, timings)
// instead of the record read back.
Result<CompleteResult> complete_in_txn(sql::Connection& c, const Completion& done,
                                       const std::function<Result<std::string>()>& publish_trace,
                                       Millis now, bool whole_record) {
    auto a = load_active(c, done.job_id);
    if (!a)
        return a.take_error();
    CompleteResult out;
    if (!*a)
        return out; // not_found
    const ActiveJob job = **a;
    out.job.id = done.job_id;
    out.job.seq = job.seq;
    out.job.state = job.state;
    out.job.started_at = job.started_at;
    if (job.state == JobState::succeeded) {
        // The lease that recorded the result retrying (its answer was lost) gets its 200.
        const bool same = job.completed_token && !done.lease_token.empty() &&
                          *job.completed_token == done.lease_token;
        out.outcome = same ? CompleteOutcome::replayed : CompleteOutcome::already_completed;
    } else if (is_terminal(job.state)) {
        out.outcome = CompleteOutcome::not_active;
    } else if (!job.held_by(done.lease_token)) {
        // A lapsed lease whose job went to another worker, a requeued job, or a token that
        // was never issued for this job: only the current lease may record a result.
        out.outcome = CompleteOutcome::stale_lease;
    } else if (job.cancel) {
        // The user's cancel wins over a result that arrives before the worker heard of it.
        if (auto e = mark_cancelled(c, job.seq, now); !e)
            return e.take_error();
        out.outcome = CompleteOutcome::not_active;
        out.job.state = JobState::cancelled;
        out.job.finished_at = now;
    } else {
        std::optional<std::string> trace_path;
        if (done.trace_size) {
            auto path = publish_trace();
            if (!path)
                return path.take_error();
            trace_path = std::move(*path);
        }
        if (auto e = c.run("INSERT INTO results (job_seq, result, recorded_at) VALUES (?, ?, ?)",
                           job.seq, done.result_json, now);
            !e)
            return e.take_error();
        for (const auto& [name, value] : done.metrics) {
            if (auto e = c.run("INSERT OR REPLACE INTO result_metrics (job_seq, name, value)"
                               " VALUES (?, ?, ?)",
                               job.seq, name, value);
                !e)
                return e.take_error();
        }
        if (trace_path) {
            if (auto e = c.run("INSERT OR REPLACE INTO traces (job_seq, path, size, sha256)"
                               " VALUES (?, ?, ?, ?)",
                               job.seq, *trace_path, *done.trace_size, done.trace_sha256);
                !e)
                return e.take_error();
        }
        if (auto e = c.run("UPDATE jobs SET state = 'succeeded', progress = 1, stage = 'done',"
                           " error = NULL, lease_expires_at = NULL, worker_id = ?,"
                           " completed_token = lease_token, lease_token = NULL,"
                           " started_at = COALESCE(started_at, ?), finished_at = ?,"
                           " updated_at = ? WHERE seq = ?",
                           done.worker_id, now, now, now, job.seq);
            !e)
            return e.take_error();
        const std::string detail = "{\"worker_id\":" + json_quote(done.worker_id) +
                                   ",\"attempt\":" + std::to_string(done.attempt) + "}";
        if (auto e = add_event(c, job.seq, now, "succeeded", detail); !e)
            return e.take_error();
        out.outcome = CompleteOutcome::recorded;
        out.job.state = JobState::succeeded;
        out.job.started_at = job.started_at.value_or(now);
        out.job.finished_at = now;
    }
    if (!whole_record)
        return out;
    auto rec = reload(c, job.seq);
    if (!rec)
        return rec.take_error();
    out.job = std::move(*rec);
    return out;
}

} // namespace

Result<CompleteResult>
Store::complete_job(const Completion& done,
                    const std::function<Result<std::string>()>& publish_trace) {
    const Millis now = options_.clock();
    return impl_->write([&](sql::Connection& c) -> Result<CompleteResult> {
        return complete_in_txn(c, done, publish_trace, now, true);
    });
}

Result<std::vector<CompleteResult>>
Store::complete_jobs(const std::vector<Completion>& batch,
                     const std::function<Result<std::string>(std::size_t)>& publish_trace) {
    const Millis now = options_.clock();
    // One transaction for the batch: one WAL append and (with --durability full) one fsync for
    // all of them. A storage error undoes the whole batch, which the worker then sends again;
    // the completions it had already won are replayed (200), not recorded twice.
    return impl_->write([&](sql::Connection& c) -> Result<std::vector<CompleteResult>> {
        std::vector<CompleteResult> out;
        out.reserve(batch.size());
        for (std::size_t i = 0; i < batch.size(); ++i) {
            auto r = complete_in_txn(
                c, batch[i], [&] { return publish_trace(i); }, now, false);
            if (!r)
                return r.take_error();
            out.push_back(std::move(*r));
        }
        return out;
    });
}

Result<JobRecord> Store::fail_job(const Failure& f) {
    const Millis now = options_.clock();
    bool requeued = false;
    auto out = impl_->write([&](sql::Connection& c) -> Result<JobRecord> {
        auto a = load_active(c, f.job_id);
        if (!a)
            return a.take_error();
        if (!*a)
            return Error{ErrorCode::not_found, "no job with id '" + f.job_id + "'", {}};
        const ActiveJob job = **a;
        if (is_terminal(job.state))
            return Error{
                ErrorCode::conflict, std::string("job is already ") + to_string(job.state), {}};
        if (job.attempts != f.attempt || job.worker_id != f.worker_id ||
            !job.held_by(f.lease_token))
            return Error::at(ErrorCode::conflict, "/attempt",
                             "this attempt no longer holds the job's lease");
        const std::string detail = "{\"attempt\":" + std::to_string(f.attempt) +
                                   ",\"retryable\":" + (f.retryable ? "true" : "false") +
                                   ",\"error\":" + f.error_json + "}";
        if (job.cancel) {
            if (auto e = mark_cancelled(c, job.seq, now); !e)
                return e.take_error();
        } else if (f.retryable && job.attempts < job.max_attempts) {
            const int shift = std::min(job.attempts - 1, 20);
            const Millis backoff = std::min(options_.retry_backoff_base_ms << std::max(shift, 0),
                                            options_.retry_backoff_max_ms);
            if (auto e = c.run("UPDATE jobs SET state = 'queued', error = ?, worker_id = NULL,"
                               " lease_token = NULL, lease_expires_at = NULL, progress = 0,"
                               " stage = NULL, not_before = ?, updated_at = ? WHERE seq = ?",
                               f.error_json, now + backoff, now, job.seq);
                !e)
                return e.take_error();
            if (auto e = add_event(c, job.seq, now, "retry_scheduled", detail); !e)
                return e.take_error();
            requeued = true;
        } else {
            if (auto e =
                    c.run("UPDATE jobs SET state = 'failed', error = ?, lease_expires_at = NULL,"
                          " lease_token = NULL, finished_at = ?, updated_at = ? WHERE seq = ?",
                          f.error_json, now, now, job.seq);
                !e)
                return e.take_error();
            if (auto e = add_event(c, job.seq, now, "failed", detail); !e)
                return e.take_error();
        }
        return reload(c, job.seq);
    });
    if (out && requeued)
        bump_queue();
    return out;
}

const char* to_string(ReleaseOutcome outcome) {
    switch (outcome) {
    case ReleaseOutcome::released:
        return "released";
    case ReleaseOutcome::cancelled:
        return "cancelled";
    case ReleaseOutcome::not_held:
        return "not_held";
    }
    return "not_held";
}

Result<std::vector<ReleaseAnswer>> Store::release_jobs(const std::string& worker_id,
                                                       const std::vector<ReleaseItem>& items,
                                                       const std::string& reason) {
    const Millis now = options_.clock();
    bool requeued = false;
    auto out = impl_->write([&](sql::Connection& c) -> Result<std::vector<ReleaseAnswer>> {
        std::vector<ReleaseAnswer> answers;
        for (const ReleaseItem& item : items) {
            auto a = load_active(c, item.id);
            if (!a)
                return a.take_error();
            ReleaseAnswer answer{item.id, ReleaseOutcome::not_held};
            const bool ours = *a && (*a)->held_by(item.lease_token) &&
                              (*a)->attempts == item.attempt && (*a)->worker_id == worker_id;
            if (ours && (*a)->cancel) {
                if (auto e = mark_cancelled(c, (*a)->seq, now); !e)
                    return e.take_error();
                answer.outcome = ReleaseOutcome::cancelled;
            } else if (ours) {
                // The attempt is given back (attempts - 1): a worker that was told to stop did not
                // fail the job, so a hand-back must not bring it nearer to max_attempts. No
                // backoff either: another worker may start it at once.
                if (auto e = c.run("UPDATE jobs SET state = 'queued', attempts = attempts - 1,"
                                   " worker_id = NULL, lease_token = NULL, lease_expires_at = NULL,"
                                   " progress = 0, stage = NULL, not_before = ?, updated_at = ?"
                                   " WHERE seq = ?",
                                   now, now, (*a)->seq);
                    !e)
                    return e.take_error();
                const std::string detail = "{\"worker_id\":" + json_quote(worker_id) +
                                           ",\"attempt\":" + std::to_string(item.attempt) +
                                           ",\"reason\":" + json_quote(reason) + "}";
                if (auto e = add_event(c, (*a)->seq, now, "released", detail); !e)
                    return e.take_error();
                answer.outcome = ReleaseOutcome::released;
                requeued = true;
            }
            answers.push_back(std::move(answer));
        }
        return answers;
    });
    if (out && requeued) {
        bump_queue();
        bump_control(); // the worker's own held heartbeat answers "lost" for them now
    }
    return out;
}

void Store::bump_control() {
    {
        std::lock_guard lock(control_mu_);
        control_generation_.fetch_add(1);
    }
    control_cv_.notify_all();
}

void Store::wait_for_control_change(std::uint64_t seen, Millis timeout_ms) {
    std::unique_lock lock(control_mu_);
    control_cv_.wait_for(lock, std::chrono::milliseconds(timeout_ms),
                         [&] { return control_generation_.load() != seen; });
}

} // namespace sowsim::db
