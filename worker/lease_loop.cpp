#include "lease_loop.hpp"

#include "net/api_client.hpp"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <condition_variable>
#include <cstdio>
#include <ctime>
#include <deque>
#include <iterator>
#include <memory>
#include <mutex>
#include <thread>

namespace sowsim::worker {
namespace {

using Clock = std::chrono::steady_clock;
using std::chrono::milliseconds;
using json = nlohmann::json;

// Heartbeats come at a third of the lease (so two may be lost before it lapses), at most every
// 0.7 s. Each beat is held open by the server for that interval (long-poll) and answered at once
// when the user cancels, so a cancel reaches a DEM job within a round trip, not a beat interval
// (the run then stops at its next poll, every few hundred steps). A running job gets its first
// beat after half a second; analytic jobs end before that and send none.
constexpr milliseconds kMaxBeatInterval{700};
constexpr milliseconds kMinBeatInterval{200};
constexpr milliseconds kFirstBeatAfterStart{500};
constexpr milliseconds kBeatRetry{500};
constexpr milliseconds kMaxBackoff{5000};
constexpr milliseconds kDeliverPatience{120000};
// A release that cannot be delivered this long is given up: the lease then lapses as it would
// have for a killed worker.
constexpr milliseconds kReleasePatience{3000};
// A drained job's last checkpoint may take this long to go up before its job is handed back
// (a cell wheel checkpoint of 0.5 MB took 0.4-0.5 s); with the run's drain (job_execution.cpp,
// 20 s at most) and the release, within the deploy files' 60 s stop timeout.
constexpr milliseconds kUploadFlushPatience{15000};
// Results of short jobs go up together (POST /v1/workers/complete-batch: one request, one
// transaction): up to this many, held no longer than kMaxCompleteHold after the first finished,
// and never past the end of the leased batch or a job that ran long.
constexpr std::size_t kMaxCompleteBatch = 16;
constexpr milliseconds kMaxCompleteHold{20};

struct HeldJob {
    std::string id;
    int attempt = 0;
    std::string lease_token; // fences heartbeats, complete and fail to this lease
    std::string document;
    bool checkpoints = false; // a DEM level that asks for checkpoints (wants_checkpoints)
    // An analytic job without a debug sleep: milliseconds, so results of those before it may
    // wait for it and go up together.
    bool quick = false;
    milliseconds beat_interval{kMaxBeatInterval};
    Clock::time_point next_beat;
    std::shared_ptr<JobControl> control = std::make_shared<JobControl>();
};

void log(const WorkerOptions& o, const std::string& message) {
    std::fprintf(stderr, "sowsim-worker %s: %s\n", o.worker_id.c_str(), message.c_str());
}

// Seconds until an RFC 3339 UTC instant ("2026-12-13T14:05:00.123Z"); nullopt when unparsable.
std::optional<double> seconds_until(const std::string& rfc3339) {
    std::tm tm{};
    double seconds = 0;
    if (std::sscanf(rfc3339.c_str(), "%4d-%2d-%2dT%2d:%2d:%lf", &tm.tm_year, &tm.tm_mon,
                    &tm.tm_mday, &tm.tm_hour, &tm.tm_min, &seconds) != 6)
        return std::nullopt;
    tm.tm_year -= 1900;
    tm.tm_mon -= 1;
    tm.tm_sec = 0;
    const double at = static_cast<double>(timegm(&tm)) + seconds;
    const double now =
        std::chrono::duration<double>(std::chrono::system_clock::now().time_since_epoch()).count();
    return at - now;
}

// Whether a job document asks for checkpoints: a DEM level whose dem.checkpoint_every_s is not 0
// (absent means the runner's default, 10 simulated s). A document the worker cannot read asks for
// none; the run then fails on it the usual way.
bool wants_checkpoints(const json& doc) {
    if (!doc.is_object() || doc.value("fidelity", std::string()) == "analytic")
        return false;
    if (doc.contains("dem") && doc["dem"].is_object() && doc["dem"].contains("checkpoint_every_s"))
        return !(doc["dem"]["checkpoint_every_s"].is_number() &&
                 doc["dem"]["checkpoint_every_s"].get<double>() == 0.0);
    return true;
}

bool is_quick(const json& doc) {
    return doc.is_object() && doc.value("fidelity", std::string()) == "analytic" &&
           !doc.contains("debug");
}

std::string fmt(double v) {
    char buf[32];
    std::snprintf(buf, sizeof buf, "%.4g", v);
    return buf;
}

// Sleeps up to `duration`, waking early when stop is raised.
void nap(milliseconds duration, const std::atomic<bool>& stop) {
    const auto until = Clock::now() + duration;
    while (!stop && Clock::now() < until)
        std::this_thread::sleep_for(
            std::min<Clock::duration>(milliseconds(50), until - Clock::now()));
}

class Loop {
public:
    Loop(const WorkerOptions& options, const Executor& execute, const std::atomic<bool>& stop)
        : o_(options), execute_(execute), stop_(stop),
          api_(options.server_url, options.token,
               milliseconds(options.wait_ms) + std::chrono::seconds(15)),
          beat_api_(options.server_url, options.token, std::chrono::seconds(15)),
          upload_api_(options.server_url, options.token, std::chrono::seconds(60)) {}

    int run() {
        if (!api_.valid()) {
            log(o_, "cannot use server URL '" + o_.server_url + "'");
            return 2;
        }
        std::thread beats([this] { heartbeat_loop(); });
        std::thread uploads([this] { upload_loop(); });
        log(o_, "started, leasing from " + o_.server_url);
        milliseconds backoff{100};
        while (!stop_ && (o_.exit_after == 0 || done_ < o_.exit_after)) {
            auto batch = lease();
            if (!batch) {
                nap(backoff, stop_);
                backoff = std::min(backoff * 2, kMaxBackoff);
                continue;
            }
            backoff = milliseconds(100);
            run_batch();
        }
        flush_uploads();
        release_held();
        {
            std::lock_guard lock(mutex_);
            held_.clear();
            finished_ = true;
        }
        wake_.notify_all();
        beats.join();
        {
            std::lock_guard lock(upload_mu_);
            uploads_finished_ = true;
        }
        upload_cv_.notify_all();
        uploads.join();
        log(o_, "stopped after " + std::to_string(done_) + " job(s)");
        return 0;
    }

private:
    const WorkerOptions& o_;
    const Executor& execute_;
    const std::atomic<bool>& stop_;
    net::ApiClient api_;        // lease, complete, fail: the main thread only
    net::ApiClient beat_api_;   // heartbeats: the heartbeat thread only
    net::ApiClient upload_api_; // checkpoint uploads: the upload thread only

    // Checkpoints go up on their own thread so the simulation never waits on the network. Only
    // the newest checkpoint of a job matters: one not yet sent is replaced by the next (and
    // dropped once its job ended); resume reports are never dropped.
    struct Upload {
        bool resumed = false; // a resume report rather than a checkpoint
        std::string job_id;
        std::string lease_token;
        std::vector<std::uint8_t> bytes;
        CheckpointPoint point;
    };
    std::mutex upload_mu_;
    std::condition_variable upload_cv_;
    std::deque<Upload> uploads_;
    bool uploads_finished_ = false;
    bool uploading_ = false; // an upload is on the wire (upload_mu_)
    std::mutex mutex_;
    std::condition_variable wake_;
    std::vector<std::shared_ptr<HeldJob>> held_;
    bool finished_ = false;
    long done_ = 0;
    // Batches pay off for millisecond jobs; a worker busy with long jobs leases one at a time so
    // it does not sit on jobs another worker could start.
    bool last_job_long_ = false;
    // Succeeded jobs whose results wait to go up in one complete-batch request (main thread).
    struct Finished {
        std::string id;
        int attempt = 0;
        std::string lease_token;
        std::string result_json;
        std::string trace;
    };
    std::vector<Finished> finished_jobs_;
    Clock::time_point first_finished_at_;

    // Leases a batch into held_; false on a transport or server error (caller backs off).
    bool lease() {
        int want = last_job_long_ ? 1 : o_.max_jobs;
        if (o_.exit_after > 0)
            want = static_cast<int>(std::min<long>(want, o_.exit_after - done_));
        const json body{{"worker_id", o_.worker_id},
                        {"max_jobs", want},
                        {"fidelities", o_.fidelities},
                        {"wait_ms", o_.wait_ms}};
        auto r = api_.post_json("/v1/workers/lease", body.dump());
        if (!r.ok()) {
            log(o_, "lease failed: " + net::describe_problem(r));
            if (!r.answered())
                api_.reset_connection();
            return false;
        }
        auto doc = json::parse(r.body, nullptr, false);
        if (doc.is_discarded() || !doc.contains("jobs") || !doc["jobs"].is_array()) {
            log(o_, "lease answer is not the documented JSON");
            return false;
        }
        const auto now = Clock::now();
        std::lock_guard lock(mutex_);
        for (const auto& j : doc["jobs"]) {
            auto job = std::make_shared<HeldJob>();
            job->id = j.value("id", std::string());
            job->attempt = j.value("attempt", 0);
            job->lease_token = j.value("lease_token", std::string());
            // The document may arrive as an object or as its JSON text.
            const auto& d = j.contains("document") ? j["document"] : json();
            if (d.is_string()) {
                job->document = d.get<std::string>();
                const json parsed = json::parse(job->document, nullptr, false);
                job->checkpoints = wants_checkpoints(parsed);
                job->quick = is_quick(parsed);
            } else {
                job->document = d.dump();
                job->checkpoints = wants_checkpoints(d);
                job->quick = is_quick(d);
            }
            const auto left = seconds_until(j.value("lease_expires_at", std::string()));
            const auto lease = milliseconds(static_cast<long>(1000.0 * left.value_or(30.0)));
            job->beat_interval = std::clamp(lease / 3, kMinBeatInterval, kMaxBeatInterval);
            job->next_beat = now + job->beat_interval;
            job->control->shutdown = &stop_;
            held_.push_back(std::move(job));
        }
        wake_.notify_all();
        return true;
    }

    void run_batch() {
        while (true) {
            std::shared_ptr<HeldJob> job;
            bool over = false;
            {
                std::lock_guard lock(mutex_);
                over = held_.empty() || stop_; // stop: run() hands the rest back
                if (!over) {
                    job = held_.front();
                    job->next_beat = std::min(job->next_beat, Clock::now() + kFirstBeatAfterStart);
                }
            }
            if (over) {
                flush_completions(); // results already made go up before anything else
                return;
            }
            wake_.notify_all();
            if (!job->quick)
                flush_completions(); // a long job must not hold back results already made
            if (!job->control->should_stop()) {
                job->control->report(0.0, "starting");
                prepare_checkpoints(*job);
                const auto t0 = Clock::now();
                Execution result = execute_(job->document, *job->control);
                // Stopped by SIGTERM, the run's last checkpoint still goes up (run() waits for it
                // before handing the job back); otherwise the job is over and its last state is
                // the result.
                if (!(result.outcome == Outcome::stopped && job->control->shutting_down()))
                    drop_uploads(job->id);
                last_job_long_ = Clock::now() - t0 > milliseconds(500);
                if (result.outcome == Outcome::stopped && job->control->shutting_down() &&
                    !job->control->cancel && !job->control->lost) {
                    flush_completions();
                    return; // stopped by SIGTERM: still held, run() hands it back
                }
                deliver(*job, result);
            } else if (job->control->cancel) {
                log(o_, "job " + job->id + " cancelled before it started");
            }
            ++done_;
            {
                std::lock_guard lock(mutex_);
                held_.erase(std::remove(held_.begin(), held_.end(), job), held_.end());
            }
        }
    }

    void deliver(const HeldJob& job, const Execution& result) {
        const JobControl& c = *job.control;
        if (c.lost) {
            log(o_, "job " + job.id + " lost its lease; result dropped");
            return;
        }
        if (c.cancel) {
            log(o_, "job " + job.id + " cancelled");
            return;
        }
        if (result.outcome == Outcome::stopped) {
            log(o_, "job " + job.id + " stopped without a cause; its lease will lapse");
            return;
        }
        if (result.outcome == Outcome::succeeded) {
            job.control->report(1.0, "uploading");
            if (finished_jobs_.empty())
                first_finished_at_ = Clock::now();
            finished_jobs_.push_back(
                {job.id, job.attempt, job.lease_token, result.result_json, result.trace});
            bool batch_ends = false;
            {
                std::lock_guard lock(mutex_);
                batch_ends = held_.size() <= 1; // this job is the last one leased
            }
            if (batch_ends || last_job_long_ || finished_jobs_.size() >= kMaxCompleteBatch ||
                Clock::now() - first_finished_at_ >= kMaxCompleteHold)
                flush_completions();
            return;
        }
        flush_completions(); // keep the server's view in the order the jobs ended
        json errors = json::array();
        for (const auto& f : result.error.fields)
            errors.push_back({{"path", f.path}, {"message", f.message}});
        const json body{{"worker_id", o_.worker_id},
                        {"job_id", job.id},
                        {"attempt", job.attempt},
                        {"lease_token", job.lease_token},
                        {"error",
                         {{"code", to_string(result.error.code)},
                          {"message", result.error.message},
                          {"errors", errors}}},
                        {"retryable", result.retryable}};
        log(o_, "job " + job.id + " failed (" + to_string(result.error.code) +
                    (result.retryable ? ", retryable" : "") + "): " + result.error.message);
        const std::string text = body.dump();
        send_until_answered("fail of job " + job.id,
                            [&] { return api_.post_json("/v1/workers/fail", text); });
    }

    // Uploads the finished results: one job through complete (its answer as before), several
    // through complete-batch, whose answer says per job whether it was recorded or refused.
    void flush_completions() {
        if (finished_jobs_.empty())
            return;
        std::vector<Finished> batch;
        batch.swap(finished_jobs_);
        if (batch.size() == 1) {
            const Finished& f = batch.front();
            const std::vector<net::FormPart> parts{
                {"job_id", f.id, "", ""},
                {"attempt", std::to_string(f.attempt), "", ""},
                {"worker_id", o_.worker_id, "", ""},
                {"lease_token", f.lease_token, "", ""},
                {"result", {}, "result.json", "application/json", &f.result_json},
                {"trace", {}, "trace.h5", "application/x-hdf5", &f.trace}};
            send_until_answered("complete of job " + f.id,
                                [&] { return api_.post_form("/v1/workers/complete", parts); });
            return;
        }
        json jobs = json::array();
        std::vector<net::FormPart> parts{{"worker_id", o_.worker_id, "", ""}, {"jobs", "", "", ""}};
        for (const Finished& f : batch)
            jobs.push_back(
                {{"job_id", f.id}, {"attempt", f.attempt}, {"lease_token", f.lease_token}});
        parts[1].content = jobs.dump();
        // The results and traces are borrowed from `batch`, which outlives the request.
        for (const Finished& f : batch)
            parts.push_back({"result", {}, "result.json", "application/json", &f.result_json});
        for (const Finished& f : batch)
            parts.push_back({"trace", {}, "trace.h5", "application/x-hdf5", &f.trace});
        const std::string what = "complete of " + std::to_string(batch.size()) + " jobs";
        auto r = send_until_answered(
            what, [&] { return api_.post_form("/v1/workers/complete-batch", parts); });
        if (!r.ok())
            return;
        auto doc = json::parse(r.body, nullptr, false);
        if (doc.is_discarded() || !doc.contains("jobs") || !doc["jobs"].is_array()) {
            log(o_, what + ": the answer is not the documented JSON");
            return;
        }
        for (const auto& a : doc["jobs"]) {
            if (a.value("status", std::string()) == "recorded" || !a.contains("problem"))
                continue;
            const auto& p = a["problem"];
            log(o_, "complete of job " + a.value("job_id", std::string()) +
                        " refused: " + p.value("detail", std::string()));
        }
    }

    // Shutdown: every job still held (the one the signal stopped, and those of the batch not
    // started) goes back to the queue in one request, so another worker takes it at once instead
    // of after the lease lapses. A server that cannot be reached leaves them to lapse.
    void release_held() {
        json items = json::array();
        {
            std::lock_guard lock(mutex_);
            for (const auto& job : held_)
                items.push_back({{"id", job->id},
                                 {"attempt", job->attempt},
                                 {"lease_token", job->lease_token}});
        }
        if (items.empty())
            return;
        const std::string body =
            json{{"worker_id", o_.worker_id}, {"jobs", items}, {"reason", "worker shutdown"}}
                .dump();
        const auto give_up = Clock::now() + kReleasePatience;
        milliseconds backoff{100};
        while (true) {
            auto r = api_.post_json("/v1/workers/release", body);
            if (r.ok()) {
                auto doc = json::parse(r.body, nullptr, false);
                if (!doc.is_discarded() && doc.contains("jobs") && doc["jobs"].is_array())
                    for (const auto& a : doc["jobs"])
                        log(o_, "job " + a.value("id", std::string()) +
                                    " handed back: " + a.value("outcome", std::string()));
                return;
            }
            if ((r.answered() && r.status < 500 && r.status != 429) || Clock::now() > give_up) {
                log(o_, "release of " + std::to_string(items.size()) +
                            " job(s) failed, their leases will lapse: " + net::describe_problem(r));
                return;
            }
            if (!r.answered())
                api_.reset_connection();
            std::this_thread::sleep_for(backoff);
            backoff = std::min(backoff * 2, milliseconds(500));
        }
    }

    // Retries while the server cannot be reached or answers 5xx; a 4xx is final (409 on
    // complete means another attempt won, which is fine).
    template <class Send>
    net::Response send_until_answered(const std::string& what, const Send& send) {
        const auto give_up = Clock::now() + kDeliverPatience;
        milliseconds backoff{100};
        while (true) {
            auto r = send();
            if (r.ok())
                return r;
            if (r.status == 409) {
                log(o_, what + " refused (another lease holds or completed the job): " +
                            net::describe_problem(r));
                return r;
            }
            if (r.answered() && r.status < 500 && r.status != 429) {
                log(o_, what + " refused: " + net::describe_problem(r));
                return r;
            }
            if (Clock::now() > give_up) {
                log(o_, what + " given up: " + net::describe_problem(r));
                return r;
            }
            if (!r.answered())
                api_.reset_connection();
            std::this_thread::sleep_for(backoff);
            backoff = std::min(backoff * 2, kMaxBackoff);
        }
    }

    // Fetches the checkpoint a job left (a re-leased job whose last worker died) and routes the
    // run's checkpoints to the upload thread. A failed fetch is logged and the job starts over.
    void prepare_checkpoints(HeldJob& job) {
        if (!job.checkpoints)
            return;
        const std::string id = job.id, token = job.lease_token;
        job.control->on_checkpoint = [this, id, token](std::vector<std::uint8_t> bytes,
                                                       const CheckpointPoint& point) {
            {
                std::lock_guard lock(upload_mu_);
                for (auto it = uploads_.begin(); it != uploads_.end();)
                    it = !it->resumed && it->job_id == id ? uploads_.erase(it) : std::next(it);
                uploads_.push_back({false, id, token, std::move(bytes), point});
            }
            upload_cv_.notify_all();
        };
        job.control->on_resumed = [this, id, token](const CheckpointPoint& point) {
            {
                std::lock_guard lock(upload_mu_);
                uploads_.push_back({true, id, token, {}, point});
            }
            upload_cv_.notify_all();
        };
        const auto t0 = Clock::now();
        auto r = api_.get("/v1/workers/checkpoint?job_id=" + id + "&lease_token=" + token);
        if (r.status == 404)
            return; // none stored: a first start
        if (!r.ok()) {
            if (!r.answered())
                api_.reset_connection();
            log(o_, "checkpoint of job " + id +
                        " could not be fetched, starting over: " + net::describe_problem(r));
            return;
        }
        job.control->resume_checkpoint.assign(r.body.begin(), r.body.end());
        log(o_, "job " + id + ": fetched its checkpoint (" + std::to_string(r.body.size()) +
                    " bytes) in " + fmt(std::chrono::duration<double>(Clock::now() - t0).count()) +
                    " s");
    }

    // Shutdown: the checkpoints still queued or in flight (a drained job's last one) go up before
    // release_held() hands their jobs back, since the lease fences them and a released job's
    // would be refused.
    void flush_uploads() {
        std::unique_lock lock(upload_mu_);
        const bool flushed = upload_cv_.wait_for(lock, kUploadFlushPatience,
                                                 [&] { return uploads_.empty() && !uploading_; });
        if (!flushed)
            log(o_, "checkpoint upload still running at shutdown; the job resumes from an "
                    "earlier one");
    }

    void drop_uploads(const std::string& job_id) {
        std::lock_guard lock(upload_mu_);
        for (auto it = uploads_.begin(); it != uploads_.end();)
            it = !it->resumed && it->job_id == job_id ? uploads_.erase(it) : std::next(it);
    }

    void upload_loop() {
        std::unique_lock lock(upload_mu_);
        while (true) {
            upload_cv_.wait(lock, [&] { return uploads_finished_ || !uploads_.empty(); });
            if (uploads_.empty())
                return; // finished and nothing left
            Upload u = std::move(uploads_.front());
            uploads_.pop_front();
            uploading_ = true;
            lock.unlock();
            send_upload(u);
            lock.lock();
            uploading_ = false;
            upload_cv_.notify_all(); // flush_uploads() waits for the queue to empty
        }
    }

    // One try: a checkpoint that does not go up is logged and the run goes on (the next one
    // replaces it); a 409 means the lease is gone.
    void send_upload(const Upload& u) {
        const auto t0 = Clock::now();
        net::Response r;
        if (u.resumed) {
            const json body{{"job_id", u.job_id},
                            {"lease_token", u.lease_token},
                            {"worker_id", o_.worker_id},
                            {"simulated_s", u.point.simulated_s},
                            {"replicates_finished", u.point.replicates_finished}};
            r = upload_api_.post_json("/v1/workers/checkpoint/resumed", body.dump());
        } else {
            const std::vector<net::FormPart> parts{
                {"job_id", u.job_id, "", ""},
                {"lease_token", u.lease_token, "", ""},
                {"worker_id", o_.worker_id, "", ""},
                {"simulated_s", fmt(u.point.simulated_s), "", ""},
                {"replicate", std::to_string(u.point.replicate + 1), "", ""},
                {"replicates_finished", std::to_string(u.point.replicates_finished), "", ""},
                {"checkpoint", std::string(u.bytes.begin(), u.bytes.end()), "checkpoint.bin",
                 "application/octet-stream"}};
            r = upload_api_.put_form("/v1/workers/checkpoint", parts);
        }
        const double took = std::chrono::duration<double>(Clock::now() - t0).count();
        if (!r.ok()) {
            if (!r.answered())
                upload_api_.reset_connection();
            log(o_, std::string(u.resumed ? "resume report" : "checkpoint upload") + " of job " +
                        u.job_id + " failed (the run goes on): " + net::describe_problem(r));
            return;
        }
        if (u.resumed)
            log(o_, "job " + u.job_id +
                        " resumed from its checkpoint at t = " + fmt(u.point.simulated_s) + " s (" +
                        std::to_string(u.point.replicates_finished) + " replicates finished)");
        else
            log(o_, "job " + u.job_id + ": checkpoint at t = " + fmt(u.point.simulated_s) +
                        " s of replicate " + std::to_string(u.point.replicate + 1) + ", " +
                        std::to_string(u.bytes.size()) + " bytes, saved in " +
                        fmt(u.point.save_wall_s) + " s, uploaded in " + fmt(took) + " s" +
                        (stop_ ? " (at shutdown)" : ""));
    }

    void heartbeat_loop() {
        std::unique_lock lock(mutex_);
        while (!finished_) {
            // Sleeps until the first beat is due; lease() and run_batch() wake it when they add
            // a job or bring a first beat forward.
            auto due_at = Clock::now() + std::chrono::seconds(1);
            for (const auto& job : held_)
                due_at = std::min(due_at, job->next_beat);
            wake_.wait_until(lock, due_at);
            if (finished_)
                break;
            const auto now = Clock::now();
            const bool due = std::any_of(held_.begin(), held_.end(),
                                         [&](const auto& j) { return now >= j->next_beat; });
            if (!due)
                continue;
            // The server may hold the beat up to the shortest interval: the next beat is due
            // when it answers after a quiet hold. Not while stopping: run() releases the jobs.
            milliseconds hold = kMaxBeatInterval;
            json items = json::array();
            for (auto& job : held_) {
                hold = std::min(hold, job->beat_interval);
                const auto [progress, stage] = job->control->snapshot();
                items.push_back({{"id", job->id},
                                 {"attempt", job->attempt},
                                 {"lease_token", job->lease_token},
                                 {"progress", progress},
                                 {"stage", stage}});
                job->next_beat = now + job->beat_interval;
            }
            const std::string body = json{{"worker_id", o_.worker_id},
                                          {"jobs", std::move(items)},
                                          {"wait_ms", stop_ ? 0 : hold.count()}}
                                         .dump();
            lock.unlock();
            auto r = beat_api_.post_json("/v1/workers/heartbeat", body);
            lock.lock();
            if (!r.ok()) {
                if (!r.answered())
                    beat_api_.reset_connection();
                log(o_, "heartbeat failed: " + net::describe_problem(r));
                for (auto& job : held_)
                    job->next_beat = Clock::now() + kBeatRetry;
                continue;
            }
            apply_answers(r.body);
        }
    }

    void apply_answers(const std::string& body) {
        auto doc = json::parse(body, nullptr, false);
        if (doc.is_discarded() || !doc.contains("jobs") || !doc["jobs"].is_array())
            return;
        for (const auto& a : doc["jobs"]) {
            const std::string id = a.value("id", std::string());
            const std::string action = a.value("action", std::string());
            for (auto& job : held_) {
                if (job->id != id)
                    continue;
                if (action == "cancel")
                    job->control->cancel = true;
                else if (action == "lost")
                    job->control->lost = true;
            }
        }
    }
};

} // namespace

int run_lease_loop(const WorkerOptions& options, const Executor& execute,
                   const std::atomic<bool>& stop) {
    Loop loop(options, execute, stop);
    return loop.run();
}

} // namespace sowsim::worker
