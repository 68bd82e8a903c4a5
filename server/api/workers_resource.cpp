// /v1/workers/*: the worker protocol (worker token). Lease in batches with long-poll, heartbeat
// (progress; answers continue / cancel / lost; may long-poll for a cancel), release (hand back
// unfinished at shutdown), complete (multipart result + trace; the first
// complete wins), fail (retry with backoff until max_attempts).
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
            json items = json::array();
            for (const auto& j : *jobs) {
                json doc = json::parse(j.document, nullptr, false);
                items.push_back({{"id", j.id},
                                 {"attempt", j.attempt},
                                 {"lease_token", j.lease_token},
                                 {"lease_expires_at", rfc3339(j.lease_expires_at)},
                                 {"document", doc.is_discarded() ? json(nullptr) : doc}});
            }
            send_json(res, 200,
                      {{"jobs", std::move(items)},
                       {"lease_seconds", static_cast<double>(ctx.settings.lease_ms) / 1000.0}});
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
    if (fd < 0)
        return Error{ErrorCode::io_error,
                     "cannot create trace file in " + dir.string() + ": " + std::strerror(errno),
                     {}};
    size_t done = 0;
    while (done < bytes.size()) {
        const ssize_t n = ::write(fd, bytes.data() + done, bytes.size() - done);
        if (n < 0) {
            if (errno == EINTR)
                continue;
            const int err = errno;
            ::close(fd);
            ::unlink(path.c_str());
            return Error{ErrorCode::io_error,
                         "cannot write trace file in " + dir.string() + ": " + std::strerror(err),
                         {}};
        }
        done += static_cast<size_t>(n);
    }
    if (ctx.settings.durable_traces && ::fsync(fd) != 0) {
        const int err = errno;
        ::close(fd);
        ::unlink(path.c_str());
        return Error{
            ErrorCode::io_error, std::string("cannot sync trace file: ") + std::strerror(err), {}};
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

std::optional<std::string> form_field(const httplib::Request& req, const char* name) {
    if (!req.has_file(name))
        return std::nullopt;
    return req.get_file_value(name).content;
}

void complete(const httplib::Request& req, httplib::Response& res, ApiContext& ctx) {
    std::vector<FieldError> errors;
    for (const auto& [name, part] : req.files) {
        if (name != "job_id" && name != "attempt" && name != "worker_id" && name != "result" &&
            name != "trace" && name != "lease_token")
            errors.push_back({"/" + name, "unknown form field"});
    }
    db::Completion done;
    auto need = [&](const char* name) -> std::string {
        auto v = form_field(req, name);
        if (!v || v->empty()) {
            errors.push_back({std::string("/") + name, "is required"});
            return {};
        }
        return *v;
    };
    done.job_id = need("job_id");
    // Checked before anything else uses it: the id names a trace file later.
    if (!done.job_id.empty() && !is_job_id(done.job_id))
        errors.push_back({"/job_id", "is not a job id (j_ and 13 base32 characters)"});
    done.worker_id = need("worker_id");
    done.lease_token = need("lease_token");
    if (done.lease_token.size() > kMaxLeaseTokenLength)
        errors.push_back({"/lease_token", "is longer than " + std::to_string(kMaxLeaseTokenLength) +
                                              " characters"});
    const std::string attempt = need("attempt");
    if (!attempt.empty()) {
        char* end = nullptr;
        const long a = std::strtol(attempt.c_str(), &end, 10);
        if (*end != '\0' || a < 1 || a > 1000000)
            errors.push_back({"/attempt", "must be a positive integer"});
        done.attempt = static_cast<int>(a);
    }
    std::string result_text = need("result");
    json result;
    if (!result_text.empty()) {
        // The validator hands back the document as the store keeps it (compact, its own key
        // order), so the result is parsed once more for its metrics and never re-serialised.
        bool valid = true;
        if (ctx.bridges.validate_result) {
            auto v = ctx.bridges.validate_result(result_text);
            if (!v) {
                valid = false;
                for (const auto& f : v.error().fields)
                    errors.push_back({"/result" + f.path, f.message});
                if (v.error().fields.empty())
                    errors.push_back({"/result", v.error().message});
            } else {
                done.result_json = std::move(*v);
            }
        }
        result = json::parse(valid && !done.result_json.empty() ? done.result_json : result_text,
                             nullptr, false);
        if (result.is_discarded() || !result.is_object()) {
            if (valid)
                errors.push_back({"/result", "must be a JSON object"});
        } else if (result.contains("metrics") && result["metrics"].is_object()) {
            for (auto it = result["metrics"].begin(); it != result["metrics"].end(); ++it)
                if (it->is_number())
                    done.metrics.emplace_back(it.key(), it->get<double>());
        }
    }
    if (!errors.empty()) {
        send_problem(res, Problem::of(ProblemCode::schema_violation,
                                      errors.front().path + ": " + errors.front().message, errors));
        return;
    }
    if (done.result_json.empty()) // no validator in this build: store what was parsed
        done.result_json = result.dump(-1, ' ', false, json::error_handler_t::replace);

    // The result must be of the job it is filed under: same device, fidelity and replicates.
    auto job = ctx.store.job_identity(done.job_id);
    if (!job)
        return send_error(res, job.error());
    if (!*job) {
        send_problem(res,
                     Problem::at(ProblemCode::not_found, "/job_id", "no job with id '" + done.job_id + "'"));
        return;
    }
    if (auto mismatch = result_mismatch(done.job_id, **job, result); !mismatch.empty()) {
        send_problem(res, Problem::of(ProblemCode::schema_violation,
                                      mismatch.front().path + ": " + mismatch.front().message,
                                      mismatch));
        return;
    }

    std::optional<std::string> temp_path;
    if (req.has_file("trace")) {
        const std::string& bytes = req.get_file_value("trace").content;
        auto written = write_temp_trace(ctx, bytes);
        if (!written)
            return send_error(res, written.error());
        temp_path = *written;
        done.trace_size = static_cast<std::int64_t>(bytes.size());
        done.trace_sha256 = sha256_hex(bytes);
    }
    const std::string final_name = done.job_id + ".h5";
    auto publish = [&]() -> Result<std::string> {
        const std::string target =
            (std::filesystem::path(ctx.settings.trace_dir) / final_name).string();
        if (::rename(temp_path->c_str(), target.c_str()) != 0)
            return Error{ErrorCode::io_error,
                         std::string("cannot publish trace: ") + std::strerror(errno),
                         {}};
        temp_path.reset();
        return final_name;
    };
    auto out = ctx.store.complete_job(done, publish);
    if (temp_path)
        ::unlink(temp_path->c_str()); // lost the race, or the store refused
    if (!out)
        return send_error(res, out.error());
    switch (out->outcome) {
    case db::CompleteOutcome::replayed:
        send_json(res, 200, {{"status", "recorded"}, {"job", job_json(out->job, false)}});
        return;
    case db::CompleteOutcome::stale_lease:
        send_problem(res, Problem::at(ProblemCode::lease_expired, "/lease_token",
                                      "this lease token does not hold job " + done.job_id +
                                          " (its lease lapsed and the job was leased again or "
                                          "requeued, or it was never leased with this token)"));
        return;
    case db::CompleteOutcome::recorded: {
        ctx.metrics.jobs_completed.fetch_add(1);
        job_ended(ctx, done.job_id);
        if (out->job.started_at && out->job.finished_at)
            ctx.metrics.job_duration_s.observe(
                static_cast<double>(*out->job.finished_at - *out->job.started_at) * 1e-3);
        send_json(res, 200, {{"status", "recorded"}, {"job", job_json(out->job, false)}});
        return;
    }
    case db::CompleteOutcome::already_completed:
        ctx.metrics.duplicate_completions.fetch_add(1);
        send_problem(res, Problem::at(ProblemCode::already_completed, "/job_id",
                                      "job " + done.job_id + " already has a recorded result"));
        return;
    case db::CompleteOutcome::not_active:
        job_ended(ctx, done.job_id); // the user's cancel may have just won over this result
        send_problem(res, Problem::at(ProblemCode::conflict, "/job_id",
                                      std::string("job ") + done.job_id + " is " +
                                          db::to_string(out->job.state)));
        return;
    case db::CompleteOutcome::not_found:
        send_problem(res,
                     Problem::at(ProblemCode::not_found, "/job_id", "no job with id '" + done.job_id + "'"));
        return;
    }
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
