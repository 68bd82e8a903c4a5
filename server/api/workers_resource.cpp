// /v1/workers/*: the worker protocol (worker token). Lease in batches with long-poll, heartbeat
// (progress; answers continue / cancel / lost; may long-poll for a cancel), release (hand back
// unfinished at shutdown), complete (multipart result + trace; the first
// complete wins), complete-batch (several completions in one request and one transaction),
// fail (retry with backoff until max_attempts).
#include "api/context.hpp"
#include "api/routes.hpp"
#include "api/job_end.hpp"

#include <httplib.h>

#include <fcntl.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cerrno>
#include <cstring>
#include <filesystem>
#include <random>
#include <utility>

namespace sowsim::api {
namespace {

constexpr std::size_t kMaxLeaseTokenLength = 64;

void lease(const httplib::Request& req, httplib::Response& res, ApiContext& ctx) {
    auto body = parse_json_body(req, res);
    if (!body)
        return;
    ObjectReader r(*body, "");
    db::LeaseRequest lr;
    lr.worker_id = r.str("worker_id", true).value_or("");
    lr.max_jobs = static_cast<int>(r.integer("max_jobs", false, 1, 64).value_or(1));
    if (const json* f = r.array("fidelities", false, 16)) {
        for (size_t i = 0; i < f->size(); ++i) {
            if (!(*f)[i].is_string())
                r.add_error(r.path("fidelities") + "/" + std::to_string(i), "must be a string");
            else
                lr.fidelities.push_back((*f)[i].get<std::string>());
        }
    }
    const auto wait_ms = r.integer("wait_ms", false, 0, ctx.settings.max_lease_wait_ms).value_or(0);
    if (!r.finish(res))
        return;
    lr.lease_ms = ctx.settings.lease_ms;

    const auto deadline = std::chrono::steady_clock::now() + std::chrono::milliseconds(wait_ms);
    for (;;) {
        const std::uint64_t generation = ctx.store.queue_generation();
        auto jobs = ctx.store.lease_jobs(lr);
        if (!jobs)
            return send_error(res, jobs.error());
        const auto now = std::chrono::steady_clock::now();
        if (!jobs->empty() || now >= deadline || ctx.shutting_down.load()) {
            // The stored document is the canonical text the submit validated (compact JSON):
            // it goes into the answer as it is, not parsed and serialised again per lease.
            std::string answer = "{\"jobs\":[";
            for (std::size_t i = 0; i < jobs->size(); ++i) {
                const auto& j = (*jobs)[i];
                std::string head = json{{"id", j.id},
                                        {"attempt", j.attempt},
                                        {"lease_token", j.lease_token},
                                        {"lease_expires_at", rfc3339(j.lease_expires_at)}}
                                       .dump();
                head.back() = ','; // the object stays open for the document
                answer += (i ? "," : "") + head + "\"document\":" + j.document + "}";
            }
            answer += "],\"lease_seconds\":" +
                      json(static_cast<double>(ctx.settings.lease_ms) / 1000.0).dump() + "}";
            res.status = 200;
            res.set_content(answer, "application/json");
            return;
        }
        // Woken by a submit or requeue; the short cap also catches retries whose backoff ended.
        const auto left =
            std::chrono::duration_cast<std::chrono::milliseconds>(deadline - now).count();
        ctx.store.wait_for_queue_change(generation, std::min<std::int64_t>(left, 250));
    }
}

void heartbeat(const httplib::Request& req, httplib::Response& res, ApiContext& ctx) {
    auto body = parse_json_body(req, res);
    if (!body)
        return;
    ObjectReader r(*body, "");
    const std::string worker_id = r.str("worker_id", true).value_or("");
    std::vector<db::HeartbeatItem> items;
    if (const json* jobs = r.array("jobs", true, 256)) {
        for (size_t i = 0; i < jobs->size(); ++i) {
            ObjectReader jr((*jobs)[i], "/jobs/" + std::to_string(i));
            db::HeartbeatItem item;
            item.id = jr.str("id", true).value_or("");
            item.attempt = static_cast<int>(jr.integer("attempt", true, 1, 1000000).value_or(0));
            item.lease_token = jr.str("lease_token", true, kMaxLeaseTokenLength).value_or("");
            item.progress = jr.number("progress", false, 0.0, 1.0);
            item.stage = jr.str("stage", false, 64);
            jr.finish_into(r);
            items.push_back(std::move(item));
        }
    }
    // A worker may hold its heartbeat open (long-poll) so that a user's cancel reaches it at once
    // rather than at its next beat. The hold starts after the lease was extended and stays under
    // half the lease, so a held beat can never let the lease lapse.
    const auto wait_ms = r.integer("wait_ms", false, 0, ctx.settings.max_lease_wait_ms).value_or(0);
    if (!r.finish(res))
        return;
    const auto deadline = std::chrono::steady_clock::now() +
                          std::chrono::milliseconds(std::min<std::int64_t>(
                              wait_ms, static_cast<std::int64_t>(ctx.settings.lease_ms / 2)));
    auto settled = [](const std::vector<db::HeartbeatAnswer>& answers) {
        return std::any_of(answers.begin(), answers.end(), [](const db::HeartbeatAnswer& a) {
            return a.action != db::HeartbeatAction::continue_running;
        });
    };
    std::uint64_t generation = ctx.store.control_generation();
    auto answers = ctx.store.heartbeat(worker_id, items, ctx.settings.lease_ms);
    while (answers && !settled(*answers) && !ctx.shutting_down.load()) {
        const auto now = std::chrono::steady_clock::now();
        if (now >= deadline)
            break;
        // Capped so that a server shutdown (which does not signal this wait) ends it soon.
        const auto left =
            std::chrono::duration_cast<std::chrono::milliseconds>(deadline - now).count();
        ctx.store.wait_for_control_change(generation, std::min<std::int64_t>(left, 250));
        if (ctx.store.control_generation() == generation)
            continue;
        // Some job's control changed (perhaps another worker's): beat again to see whether it
        // is one of ours; the beat is idempotent apart from the lease it extends.
        generation = ctx.store.control_generation();
        answers = ctx.store.heartbeat(worker_id, items, ctx.settings.lease_ms);
    }
    if (!answers)
        return send_error(res, answers.error());
    json out = json::array();
    for (const auto& a : *answers) {
        // A cancel answer means this beat marked the job cancelled: it may have been its
        // group's last unfinished job.
        if (a.action == db::HeartbeatAction::cancel)
            job_ended(ctx, a.id);
        out.push_back({{"id", a.id}, {"action", db::to_string(a.action)}});
    }
    send_json(res, 200,
              {{"jobs", std::move(out)},
               {"lease_seconds", static_cast<double>(ctx.settings.lease_ms) / 1000.0}});
}

// ENOSPC/EDQUOT are a full disk (507: retry once space is freed), any other errno a storage
// fault (500).
ErrorCode write_error_code(int err) {
    return err == ENOSPC || err == EDQUOT ? ErrorCode::storage_full : ErrorCode::io_error;
}

// Writes the upload to a temporary file (fsync'd) in the trace directory's .tmp folder; the
// caller renames it into place only if its completion wins. The name holds no request text, so
// nothing a worker sends can steer where it lands.
Result<std::string> write_temp_trace(const ApiContext& ctx, const std::string& bytes) {
    static std::atomic<std::uint64_t> counter{0};
    const std::filesystem::path dir = std::filesystem::path(ctx.settings.trace_dir) / ".tmp";
    const std::string path = (dir / ("upload." + std::to_string(::getpid()) + "." +
                                     std::to_string(counter.fetch_add(1)) + ".h5.part"))
                                 .string();
    const int fd = ::open(path.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0644);
    if (fd < 0) {
        const int err = errno;
        return Error{write_error_code(err),
                     "cannot create trace file in " + dir.string() + ": " + std::strerror(err),
                     {}};
    }
    size_t done = 0;
    while (done < bytes.size()) {
        const ssize_t n = ::write(fd, bytes.data() + done, bytes.size() - done);
        if (n < 0) {
            if (errno == EINTR)
                continue;
            const int err = errno;
            ::close(fd);
            ::unlink(path.c_str());
            return Error{write_error_code(err),
                         "cannot write trace file in " + dir.string() + ": " + std::strerror(err),
                         {}};
        }
        done += static_cast<size_t>(n);
    }
    if (ctx.settings.durable_traces && ::fsync(fd) != 0) {
        const int err = errno;
        ::close(fd);
        ::unlink(path.c_str());
        return Error{write_error_code(err),
                     std::string("cannot sync trace file: ") + std::strerror(err),
                     {}};
    }
    ::close(fd);
    return path;
}

// Field errors when a result does not belong to its job (another device, fidelity or replicate
// count than the job document asked for); empty when it fits.
std::vector<FieldError> result_mismatch(const std::string& job_id, const db::JobIdentity& job,
                                        const json& result) {
    std::vector<FieldError> errors;
    auto check = [&](const char* key, const json& wanted) {
        if (!result.contains(key))
            return; // the result schema requires it; validate_result reported its absence
        if (result[key] != wanted)
            errors.push_back({std::string("/result/") + key, "is " + result[key].dump() +
                                                                 " but job " + job_id +
                                                                 " asked for " + wanted.dump()});
    };
    check("device", job.device);
    check("fidelity", job.fidelity);
    check("replicates", job.replicates);
    return errors;
}

// The checks of one completion's identity fields (shared by complete and complete-batch);
// `base` prefixes the paths ("" or "/jobs/3").
void check_completion_fields(const db::Completion& done, const std::string& base,
                             std::vector<FieldError>& errors) {
    // Checked before anything else uses it: the id names a trace file later.
    if (!done.job_id.empty() && !is_job_id(done.job_id))
        errors.push_back({base + "/job_id", "is not a job id (j_ and 13 base32 characters)"});
    if (done.lease_token.size() > kMaxLeaseTokenLength)
        errors.push_back(
            {base + "/lease_token",
             "is longer than " + std::to_string(kMaxLeaseTokenLength) + " characters"});
}

// Validates the result document into done.result_json and done.metrics; errors go under
// `base` + "/result".
void read_result(ApiContext& ctx, const std::string& result_text, const std::string& base,
                 db::Completion& done, json& result, std::vector<FieldError>& errors) {
    if (result_text.empty())
        return;
    // The bridge checks the document against the result schema and hands back the text to store
    // (as the worker sent it) and the tree it validated, which the metrics are read from: one
    // parse in all and no re-dump.
    if (ctx.bridges.validate_result) {
        auto v = ctx.bridges.validate_result(result_text, &result);
        if (!v) {
            for (const auto& f : v.error().fields)
                errors.push_back({base + "/result" + f.path, f.message});
            if (v.error().fields.empty())
                errors.push_back({base + "/result", v.error().message});
            return;
        }
        done.result_json = std::move(*v);
    } else {
        result = json::parse(result_text, nullptr, false);
    }
    if (result.is_discarded() || !result.is_object()) {
        errors.push_back({base + "/result", "must be a JSON object"});
        return;
    }
    if (result.contains("metrics") && result["metrics"].is_object()) {
        for (auto it = result["metrics"].begin(); it != result["metrics"].end(); ++it)
            if (it->is_number())
                done.metrics.emplace_back(it.key(), it->get<double>());
    }
    if (done.result_json.empty()) // no validator in this build: store what was parsed
        done.result_json = result.dump(-1, ' ', false, json::error_handler_t::replace);
}

// A completion whose fields were read: the checks that need the store (the result belongs to
// its job) and the trace staged in a temporary file. A refusal is a Problem; a storage
// failure an Error.
struct StagedCompletion {
    db::Completion done;
    std::optional<std::string> temp_path;
    std::optional<Problem> refused;
    ~StagedCompletion() {
        if (temp_path)
            ::unlink(temp_path->c_str()); // lost the race, or the store refused
    }
    StagedCompletion() = default;
    StagedCompletion(StagedCompletion&& o) noexcept
        : done(std::move(o.done)), temp_path(std::exchange(o.temp_path, std::nullopt)),
          refused(std::move(o.refused)) {}
    StagedCompletion& operator=(StagedCompletion&&) = delete;
};

// `job` is the identity of s.done.job_id as the store holds it (nullopt: no such job).
Result<void> stage(ApiContext& ctx, const std::optional<db::JobIdentity>& job, const json& result,
                   const std::string* trace, StagedCompletion& s) {
    if (!job) {
        s.refused = Problem::at(ProblemCode::not_found, "/job_id",
                                "no job with id '" + s.done.job_id + "'");
        return {};
    }
    // The result must be of the job it is filed under: same device, fidelity and replicates.
    if (auto mismatch = result_mismatch(s.done.job_id, *job, result); !mismatch.empty()) {
        s.refused = Problem::of(ProblemCode::schema_violation,
                                mismatch.front().path + ": " + mismatch.front().message, mismatch);
        return {};
    }
    if (trace) {
        auto written = write_temp_trace(ctx, *trace);
        if (!written)
            return written.take_error();
        s.temp_path = *written;
        s.done.trace_size = static_cast<std::int64_t>(trace->size());
        s.done.trace_sha256 = sha256_hex(*trace);
    }
    return {};
}

// Moves the staged trace to its published name; the store calls it inside the transaction
// that records the winning completion.
Result<std::string> publish(const ApiContext& ctx, StagedCompletion& s) {
    const std::string final_name = s.done.job_id + ".h5";
    const std::string target =
        (std::filesystem::path(ctx.settings.trace_dir) / final_name).string();
    if (::rename(s.temp_path->c_str(), target.c_str()) != 0)
        return Error{
            ErrorCode::io_error, std::string("cannot publish trace: ") + std::strerror(errno), {}};
    s.temp_path.reset();
    return final_name;
}

// What the store's outcome means for the caller: nothing when recorded (or replayed), else the
// problem; counts the metrics and adds the job to `ended` when its end may settle a job group
// (the caller runs the job-end hooks for all of them at once: jobs_ended).
std::optional<Problem> settle(ApiContext& ctx, const db::Completion& done,
                              const db::CompleteResult& out, std::vector<std::string>& ended) {
    switch (out.outcome) {
    case db::CompleteOutcome::replayed:
        return std::nullopt;
    case db::CompleteOutcome::stale_lease:
        return Problem::at(ProblemCode::lease_expired, "/lease_token",
                           "this lease token does not hold job " + done.job_id +
                               " (its lease lapsed and the job was leased again or "
                               "requeued, or it was never leased with this token)");
    case db::CompleteOutcome::recorded:
        ctx.metrics.jobs_completed.fetch_add(1);
        ended.push_back(done.job_id);
        if (out.job.started_at && out.job.finished_at)
            ctx.metrics.job_duration_s.observe(
                static_cast<double>(*out.job.finished_at - *out.job.started_at) * 1e-3);
        return std::nullopt;
    case db::CompleteOutcome::already_completed:
        ctx.metrics.duplicate_completions.fetch_add(1);
        return Problem::at(ProblemCode::already_completed, "/job_id",
                           "job " + done.job_id + " already has a recorded result");
    case db::CompleteOutcome::not_active:
        ended.push_back(done.job_id); // the user's cancel may have just won over this result
        return Problem::at(ProblemCode::conflict, "/job_id",
                           std::string("job ") + done.job_id + " is " +
                               db::to_string(out.job.state));
    case db::CompleteOutcome::not_found:
        break;
    }
    return Problem::at(ProblemCode::not_found, "/job_id", "no job with id '" + done.job_id + "'");
}

void complete(const httplib::Request& req, httplib::Response& res, ApiContext& ctx) {
    FormReader form(req, {"job_id", "attempt", "worker_id", "result", "trace", "lease_token"});
    StagedCompletion s;
    db::Completion& done = s.done;
    done.job_id = form.required("job_id");
    done.worker_id = form.required("worker_id");
    done.lease_token = form.required("lease_token");
    check_completion_fields(done, "", form.errors());
    if (auto a = form.integer("attempt", 1, 1000000, "a positive integer"))
        done.attempt = static_cast<int>(*a);
    json result;
    read_result(ctx, form.required("result"), "", done, result, form.errors());
    if (!form.finish(res))
        return;
    const std::string* trace = form.optional("trace");
    auto job = ctx.store.job_identity(done.job_id);
    if (!job)
        return send_error(res, job.error());
    if (auto staged = stage(ctx, *job, result, trace, s); !staged)
        return send_error(res, staged.error());
    if (s.refused)
        return send_problem(res, *s.refused);
    auto out = ctx.store.complete_job(done, [&] { return publish(ctx, s); });
    if (!out)
        return send_error(res, out.error());
    std::vector<std::string> ended;
    const auto problem = settle(ctx, done, *out, ended);
    jobs_ended(ctx, ended);
    if (problem)
        return send_problem(res, *problem);
    send_json(res, 200, {{"status", "recorded"}, {"job", job_json(out->job, false)}});
}

// Several completions of one worker in one request and one transaction: a worker that runs
// millisecond jobs would otherwise spend a request, a multipart parse and a commit on each.
// Parts: worker_id; jobs, a JSON array of {job_id, attempt, lease_token}; then one result and
// one trace part per job, in the order of jobs. The answer lists each job's outcome in order:
// recorded (its job) or refused (the problem the single complete would have answered); a
// malformed form is refused as a whole (422), a storage error fails it as a whole (5xx: send it
// again; completions already won are then replayed, not recorded twice).
constexpr std::size_t kMaxBatchCompletions = 64;

void complete_batch(const httplib::Request& req, httplib::Response& res, ApiContext& ctx) {
    FormReader form(req, {"worker_id", "jobs"}, {"result", "trace"});
    std::vector<FieldError>& errors = form.errors();
    const std::string worker_id = form.required("worker_id");
    const std::string* jobs_text = form.optional("jobs");
    const json jobs = json::parse(jobs_text ? *jobs_text : std::string(), nullptr, false);
    if (!jobs.is_array() || jobs.empty() || jobs.size() > kMaxBatchCompletions) {
        form.add_error("/jobs", "must be a JSON array of 1 to " +
                                    std::to_string(kMaxBatchCompletions) +
                                    " {job_id, attempt, lease_token} objects");
        form.finish(res);
        return;
    }
    const std::vector<const std::string*> results = form.all("result");
    const std::vector<const std::string*> traces = form.all("trace");
    if (results.size() != jobs.size())
        errors.push_back({"/result", "sent " + std::to_string(results.size()) + " times for " +
                                         std::to_string(jobs.size()) + " jobs; send one per job"});
    if (!traces.empty() && traces.size() != jobs.size())
        errors.push_back({"/trace", "sent " + std::to_string(traces.size()) + " times for " +
                                        std::to_string(jobs.size()) +
                                        " jobs; send one per job or none"});
    std::vector<StagedCompletion> staged(jobs.size());
    std::vector<json> parsed(jobs.size());
    const json none = json::object();
    ObjectReader collected(none, ""); // gathers every item's errors, unknown fields included
    for (std::size_t i = 0; i < jobs.size() && errors.empty(); ++i) {
        const std::string base = "/jobs/" + std::to_string(i);
        ObjectReader r(jobs[i], base);
        db::Completion& done = staged[i].done;
        done.worker_id = worker_id;
        done.job_id = r.str("job_id", true).value_or("");
        done.attempt = static_cast<int>(r.integer("attempt", true, 1, 1000000).value_or(0));
        done.lease_token = r.str("lease_token", true, kMaxLeaseTokenLength).value_or("");
        r.finish_into(collected);
        check_completion_fields(done, base, collected.errors());
        read_result(ctx, *results[i], base, done, parsed[i], collected.errors());
    }
    errors.insert(errors.end(), collected.errors().begin(), collected.errors().end());
    if (!form.finish(res))
        return;
    // Each job's own refusals (unknown job, a result of another job) leave the rest to go on.
    // The identities come from one read transaction for the whole batch, not one per job.
    std::vector<std::string> ids;
    ids.reserve(staged.size());
    for (const auto& s : staged)
        ids.push_back(s.done.job_id);
    auto identities = ctx.store.job_identities(ids);
    if (!identities)
        return send_error(res, identities.error());
    std::vector<db::Completion> batch;
    std::vector<std::size_t> index; // batch position -> staged position
    for (std::size_t i = 0; i < staged.size(); ++i) {
        if (auto s = stage(ctx, (*identities)[i], parsed[i], traces.empty() ? nullptr : traces[i],
                           staged[i]);
            !s)
            return send_error(res, s.error());
        if (staged[i].refused)
            continue;
        batch.push_back(staged[i].done);
        index.push_back(i);
    }
    std::vector<std::optional<db::CompleteResult>> outcomes(staged.size());
    if (!batch.empty()) {
        auto out = ctx.store.complete_jobs(
            batch, [&](std::size_t k) { return publish(ctx, staged[index[k]]); });
        if (!out)
            return send_error(res, out.error());
        for (std::size_t k = 0; k < index.size(); ++k)
            outcomes[index[k]] = std::move((*out)[k]);
    }
    json items = json::array();
    std::vector<std::string> ended;
    for (std::size_t i = 0; i < staged.size(); ++i) {
        std::optional<Problem> problem = staged[i].refused;
        if (!problem)
            problem = settle(ctx, staged[i].done, *outcomes[i], ended);
        if (problem)
            items.push_back({{"job_id", staged[i].done.job_id},
                             {"status", "refused"},
                             {"problem", json::parse(problem->to_json())}});
        else
            items.push_back({{"job_id", staged[i].done.job_id},
                             {"status", "recorded"},
                             {"state", db::to_string(outcomes[i]->job.state)}});
    }
    jobs_ended(ctx, ended);
    send_json(res, 200, {{"jobs", std::move(items)}});
}

void fail(const httplib::Request& req, httplib::Response& res, ApiContext& ctx) {
    auto body = parse_json_body(req, res);
    if (!body)
        return;
    ObjectReader r(*body, "");
    db::Failure f;
    f.worker_id = r.str("worker_id", true).value_or("");
    f.job_id = r.str("job_id", true).value_or("");
    f.attempt = static_cast<int>(r.integer("attempt", true, 1, 1000000).value_or(0));
    f.lease_token = r.str("lease_token", true, kMaxLeaseTokenLength).value_or("");
    f.retryable = r.boolean("retryable", false).value_or(false);
    if (const json* e = r.object("error", true)) {
        ObjectReader er(*e, "/error");
        const auto code = er.str("code", true, 64);
        const auto message = er.str("message", false, 4000);
        const json* errs = er.array("errors", false, 200);
        er.finish_into(r);
        json stored = {{"code", code.value_or("internal")},
                       {"message", message.value_or("")},
                       {"errors", errs ? *errs : json::array()}};
        f.error_json = stored.dump(-1, ' ', false, json::error_handler_t::replace);
    }
    if (!r.finish(res))
        return;
    auto job = ctx.store.fail_job(f);
    if (!job)
        return send_error(res, job.error());
    ctx.metrics.jobs_failed_attempts.fetch_add(1);
    if (db::is_terminal(job->state))
        job_ended(ctx, job->id);
    send_json(
        res, 200,
        {{"status", job->state == db::JobState::queued ? "requeued" : db::to_string(job->state)},
         {"job", job_json(*job, false)}});
}

// A worker that stops (SIGTERM) hands its unfinished jobs back: each goes back to the queue at
// once, without counting the attempt, instead of waiting for its lease to lapse.
void release(const httplib::Request& req, httplib::Response& res, ApiContext& ctx) {
    auto body = parse_json_body(req, res);
    if (!body)
        return;
    ObjectReader r(*body, "");
    const std::string worker_id = r.str("worker_id", true).value_or("");
    std::vector<db::ReleaseItem> items;
    if (const json* jobs = r.array("jobs", true, 256)) {
        for (size_t i = 0; i < jobs->size(); ++i) {
            ObjectReader jr((*jobs)[i], "/jobs/" + std::to_string(i));
            db::ReleaseItem item;
            item.id = jr.str("id", true).value_or("");
            item.attempt = static_cast<int>(jr.integer("attempt", true, 1, 1000000).value_or(0));
            item.lease_token = jr.str("lease_token", true, kMaxLeaseTokenLength).value_or("");
            jr.finish_into(r);
            items.push_back(std::move(item));
        }
    }
    const std::string reason = r.str("reason", false, 200).value_or("");
    if (!r.finish(res))
        return;
    auto answers = ctx.store.release_jobs(worker_id, items, reason);
    if (!answers)
        return send_error(res, answers.error());
    json out = json::array();
    for (const auto& a : *answers) {
        if (a.outcome == db::ReleaseOutcome::cancelled)
            job_ended(ctx, a.id);
        out.push_back({{"id", a.id}, {"outcome", db::to_string(a.outcome)}});
    }
    send_json(res, 200, {{"jobs", std::move(out)}});
}

} // namespace

void add_worker_routes(std::vector<Route>& t) {
    t.push_back({"POST", "/v1/workers/lease", Auth::worker, BodyKind::json_doc,
                 "service/lease_request", "service/lease",
                 "Lease up to max_jobs queued jobs; long-polls up to wait_ms when none is queued.",
                 "application/json", "", lease});
    t.push_back({"POST", "/v1/workers/heartbeat", Auth::worker, BodyKind::json_doc,
                 "service/heartbeat_request", "service/heartbeat",
                 "Extend leases and report progress; answers continue, cancel or lost per job.",
                 "application/json", "", heartbeat});
    t.push_back({"POST", "/v1/workers/complete", Auth::worker, BodyKind::multipart,
                 "service/complete_form", "service/completion",
                 "Record result (and trace) of a job; the first complete wins, later ones get 409.",
                 "application/json", "", complete});
    t.push_back({"POST", "/v1/workers/complete-batch", Auth::worker, BodyKind::multipart,
                 "service/complete_batch_form", "service/complete_batch",
                 "Record the results (and traces) of several jobs in one transaction; each job's "
                 "outcome is answered as complete would (recorded, or refused with its problem).",
                 "application/json", "", complete_batch});
    t.push_back({"POST", "/v1/workers/fail", Auth::worker, BodyKind::json_doc,
                 "service/fail_request", "service/completion",
                 "Report a failed attempt; retryable errors are requeued with backoff.",
                 "application/json", "", fail});
    t.push_back({"POST", "/v1/workers/release", Auth::worker, BodyKind::json_doc,
                 "service/release_request", "service/release",
                 "Hand leased jobs back unfinished (worker shutdown): queued again at once, the "
                 "attempt not counted; answers released, cancelled or not_held per job.",
                 "application/json", "", release});
}

} // namespace sowsim::api
