// sowsim::db — the job store: the only code in the project that opens the SQLite database.
//
// The store owns one writer connection (serialised by a mutex, every read-then-write in a
// BEGIN IMMEDIATE transaction) and a small pool of read connections; the database runs in WAL
// mode so readers never block the writer. Every statement is prepared once per connection and
// cached. The schema evolves only through the numbered migrations in migrations.cpp, recorded in
// the schema_version table. Durability: WAL with synchronous=NORMAL by default, so a transaction
// that returned survives a crash of the server process; an OS crash or power loss may lose the
// last transactions (synchronous=FULL, StoreOptions::synchronous_full, closes that gap at the
// cost of one fsync per commit). Times are integer milliseconds since the Unix epoch (UTC),
// taken from an injectable clock so tests can move time.
#pragma once

#include "sowsim/common/result.hpp"
#include "db/checkpoints.hpp"
#include "db/calibrations.hpp"
#include "db/trade_studies.hpp"

#include <atomic>
#include <condition_variable>
#include <cstdint>
#include <functional>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <utility>
#include <variant>
#include <vector>

namespace sowsim::db {

using Millis = std::int64_t;
using Clock = std::function<Millis()>;
Millis system_clock_ms();

enum class JobState { queued, leased, running, succeeded, failed, cancelled };
const char* to_string(JobState state);
std::optional<JobState> parse_job_state(std::string_view text);
bool is_terminal(JobState state);
inline constexpr JobState kAllJobStates[] = {JobState::queued,  JobState::leased,
                                             JobState::running, JobState::succeeded,
                                             JobState::failed,  JobState::cancelled};

struct StoreOptions {
    bool synchronous_full = false;
    int read_connections = 4;
    Millis retry_backoff_base_ms = 1000; // retryable failure n waits base * 2^(n-1), capped
    Millis retry_backoff_max_ms = 60000;
    Clock clock = system_clock_ms;
};

struct JobRecord {
    std::int64_t seq = 0; // insertion order; the cursor key
    std::string id;
    JobState state = JobState::queued;
    std::string device;
    std::string fidelity;
    std::optional<std::string> name;
    std::string tags_json = "[]";
    int priority = 0;
    int attempts = 0;
    int max_attempts = 3;
    std::optional<std::string> worker_id;
    std::optional<Millis> lease_expires_at;
    double progress = 0.0;
    std::optional<std::string> stage;
    std::optional<std::string> error_json;
    Millis created_at = 0;
    Millis updated_at = 0;
    std::optional<Millis> started_at;
    std::optional<Millis> finished_at;
    std::optional<std::string> sweep_id;
    std::optional<std::int64_t> sweep_run;
    bool cancel_requested = false;
    bool has_trace = false;
    std::string document; // canonical job document; empty when the query did not load it
};

struct NewJob {
    std::string device;
    std::string fidelity;
    std::optional<std::string> name;
    std::vector<std::string> tags;
    int priority = 0;
    int max_attempts = 3;
    std::string document;
    std::optional<std::string> idempotency_key;
    std::string body_hash;
    std::optional<std::string> sweep_id;
    std::optional<std::int64_t> sweep_run;
};

struct SubmitOutcome {
    JobRecord job;
    bool created = true; // false: an earlier submission with the same idempotency key
};

struct JobQuery {
    std::optional<JobState> state;
    std::optional<std::string> device;
    std::optional<std::string> fidelity;
    std::optional<std::string> tag;
    std::optional<std::string> sweep_id;
    int limit = 50;
    std::optional<std::int64_t> before_seq; // cursor: items strictly older than this
};

struct JobPage {
    std::vector<JobRecord> items;
    std::optional<std::int64_t> next_before_seq;
};

struct LeaseRequest {
    std::string worker_id;
    int max_jobs = 1;
    std::vector<std::string> fidelities; // empty: any
    Millis lease_ms = 30000;
};

// Every lease issues a fresh random token, stored with the job: heartbeats, completions and
// failures must present it, so a worker whose lease lapsed (and whose job was leased again) is
// fenced off, and nobody completes a job that was never leased to them.
struct LeasedJob {
    std::string id;
    int attempt = 0;
    Millis lease_expires_at = 0;
    std::string document;
    std::string lease_token;
};

struct HeartbeatItem {
    std::string id;
    int attempt = 0;
    std::optional<double> progress;
    std::optional<std::string> stage;
    std::string lease_token;
};

enum class HeartbeatAction { continue_running, cancel, lost };
const char* to_string(HeartbeatAction action);

struct HeartbeatAnswer {
    std::string id;
    HeartbeatAction action = HeartbeatAction::lost;
};

// The job groups whose last unfinished job a job just was: the ones its end must settle (each
// empty when none).
struct GroupsToSettle {
    std::optional<std::string> sweep_id;       // a running sweep whose design runs all ended
    std::optional<std::string> trade_study_id; // an unsettled study it is a rung of
    std::optional<std::string> calibration_id; // a running calibration it is a run of
};

struct JobIdentity {
    std::string device;
    std::string fidelity;
    std::int64_t replicates = 3; // job.schema.json's default when the document leaves it out
};

struct Completion {
    std::string job_id;
    int attempt = 0;
    std::string worker_id;
    std::string lease_token;
    std::string result_json;
    std::vector<std::pair<std::string, double>> metrics;
    std::optional<std::int64_t> trace_size;
    std::optional<std::string> trace_sha256;
};

// recorded: this call stored the result; replayed: the same lease's earlier completion was
// recorded (a retry after a lost answer gets its original success); already_completed: another
// lease's result is recorded; stale_lease: the token does not hold the job (lapsed and leased
// again, requeued, or never leased with it); not_active: cancelled or failed.
enum class CompleteOutcome {
    recorded,
    replayed,
    already_completed,
    stale_lease,
    not_active,
    not_found
};

struct CompleteResult {
    CompleteOutcome outcome = CompleteOutcome::not_found;
    JobRecord job; // the job after the call (valid unless not_found)
};

struct Failure {
    std::string job_id;
    int attempt = 0;
    std::string worker_id;
    std::string error_json;
    bool retryable = false;
    std::string lease_token;
};

// A job a worker hands back unfinished (it is shutting down): the lease it holds, as for a
// heartbeat. released: queued again, the attempt not counted; cancelled: the user's cancel came
// first; not_held: the token no longer holds the job (lapsed, re-leased, finished).
struct ReleaseItem {
    std::string id;
    int attempt = 0;
    std::string lease_token;
};
enum class ReleaseOutcome { released, cancelled, not_held };
const char* to_string(ReleaseOutcome outcome);
struct ReleaseAnswer {
    std::string id;
    ReleaseOutcome outcome = ReleaseOutcome::not_held;
};

// A scoped API token as stored (migration 6): never the token itself, only its SHA-256.
// scopes: comma-separated, from read, submit, admin, worker.
struct ApiTokenRecord {
    std::string id;
    std::string name;
    std::string scopes;
    Millis created_at = 0;
    std::optional<Millis> revoked_at;
};

struct ReapResult {
    int requeued = 0;
    int failed = 0;
};

struct TraceRecord {
    std::string path; // relative to the trace directory
    std::int64_t size = 0;
    std::optional<std::string> sha256;
};

struct JobEvent {
    Millis at = 0;
    std::string kind;
    std::string detail_json;
};

// A value compared against in a results filter or carried by a results cursor.
using SqlValue = std::variant<std::monostate, std::int64_t, double, std::string>;

enum class CompareOp { eq, ne, lt, lte, gt, gte };
std::optional<CompareOp> parse_compare_op(std::string_view text);
const char* sql_operator(CompareOp op);

struct MetricFilter {
    std::string name;
    CompareOp op = CompareOp::eq;
    double value = 0.0;
};

struct SceneFilter {
    std::string json_path; // "$.scene.operating.planter_speed_kmh", validated by the caller
    CompareOp op = CompareOp::eq;
    SqlValue value;
};

struct ResultsSort {
    enum class Kind { finished_at, metric, scene } kind = Kind::finished_at;
    std::string key; // metric name or json path
    bool descending = true;
};

struct ResultsQuery {
    std::optional<std::string> device;
    std::optional<std::string> fidelity;
    std::optional<std::string> tag;
    std::optional<std::string> sweep_id;
    std::optional<Millis> finished_after;
    std::optional<Millis> finished_before;
    std::vector<MetricFilter> metric_filters;
    std::vector<SceneFilter> scene_filters;
    ResultsSort sort;
    int limit = 50;
    std::optional<std::pair<SqlValue, std::int64_t>> after; // cursor: (sort key, seq)
};

struct ResultRow {
    std::int64_t seq = 0;
    std::string job_id;
    std::string device;
    std::string fidelity;
    Millis finished_at = 0;
    std::string tags_json;
    std::string metrics_json; // the result's flat "metrics" object
    std::string scene_json;   // the canonical document's "scene"
    std::optional<std::string> sweep_id;
    SqlValue sort_key;
};

struct ResultsPage {
    std::vector<ResultRow> items;
    std::optional<std::pair<SqlValue, std::int64_t>> next;
};

// ---- sweeps (store_sweeps.cpp) ----
struct NewSweep {
    std::optional<std::string> name;
    std::string base_json;   // canonical base job document
    std::string spec_json;   // the design/analysis request (doe::analyze_sweep_json's sweep_spec)
    std::string design_json; // doe::expand_design_json's response
    std::optional<std::string> idempotency_key;
    std::string body_hash;
    std::optional<std::string> schedule_id;
};

struct SweepRecord {
    std::int64_t seq = 0;
    std::string id;
    std::optional<std::string> name;
    std::string state; // running | completed | cancelled
    std::string base_json;
    std::string spec_json;
    std::string design_json;
    int n_runs = 0;
    std::optional<std::string> analysis_json;
    std::optional<std::string> analysis_error_json;
    std::optional<std::string> verification_job_id;
    std::optional<std::string> schedule_id;
    Millis created_at = 0;
    Millis updated_at = 0;
    std::optional<Millis> finished_at;
    std::vector<std::pair<JobState, std::int64_t>> runs_by_state; // design runs only
};

struct SweepRun {
    std::int64_t run = 0; // 1-based run index of the design; 0 = verification
    std::string job_id;
    JobState state = JobState::queued;
    std::optional<std::string> metrics_json;
};

struct SweepPage {
    std::vector<SweepRecord> items;
    std::optional<std::int64_t> next_before_seq;
};

// ---- schedules (store_schedules.cpp) ----
struct ScheduleRecord {
    std::int64_t seq = 0;
    std::string id;
    std::optional<std::string> name;
    std::string cron;
    std::string timezone;
    std::string template_json; // a POST /v1/sweeps body
    std::string overlap = "skip";
    bool enabled = true;
    std::optional<Millis> next_fire_at;
    std::optional<Millis> last_fire_at;
    Millis created_at = 0;
    Millis updated_at = 0;
};

struct ScheduleRun {
    Millis scheduled_for = 0;
    Millis fired_at = 0;
    std::string outcome; // created | skipped_overlap | error
    std::optional<std::string> sweep_id;
    std::string detail_json;
};

class Store {
public:
    static Result<std::unique_ptr<Store>> open(const std::string& path, StoreOptions options);
    ~Store();
    Store(const Store&) = delete;
    Store& operator=(const Store&) = delete;

    int schema_version() const { return schema_version_; }
    Millis now() const { return options_.clock(); }

    // ---- jobs (client side) ----
    // Same idempotency key and body hash: the existing job (created=false). Same key, other body:
    // Error conflict naming the header.
    Result<SubmitOutcome> submit_job(const NewJob& job);
    // Several jobs in one transaction (sweeps): all or none.
    Result<std::vector<JobRecord>> submit_jobs(const std::vector<NewJob>& jobs);
    Result<JobRecord> get_job(std::string_view id, bool with_document = true);
    // What a worker's result must agree with (device, fidelity, replicates), read without
    // loading the document into the server; nullopt: no such job.
    Result<std::optional<JobIdentity>> job_identity(std::string_view id);
    // For each id, in order, the groups its end must settle: the job-end hooks' test, the three
    // indexed lookups (sweep, trade study, calibration) of every id in one read transaction.
    Result<std::vector<GroupsToSettle>> groups_to_settle(const std::vector<std::string>& job_ids);
    // job_identity of each id, in order, in one read transaction (a batch of completions).
    Result<std::vector<std::optional<JobIdentity>>>
    job_identities(const std::vector<std::string>& ids);
    Result<JobPage> list_jobs(const JobQuery& query);
    // queued: cancelled now; leased/running: flagged, the next heartbeat ends it; terminal:
    // conflict.
    Result<JobRecord> cancel_job(std::string_view id);
    Result<std::vector<JobEvent>> job_events(std::string_view id);

    // ---- worker protocol ----
    Result<std::vector<LeasedJob>> lease_jobs(const LeaseRequest& request);
    Result<std::vector<HeartbeatAnswer>> heartbeat(const std::string& worker_id,
                                                   const std::vector<HeartbeatItem>& items,
                                                   Millis lease_ms);
    // publish_trace runs inside the write transaction after the job was found active, so only the
    // winning completion moves its trace into place; its failure rolls the completion back.
    Result<CompleteResult> complete_job(const Completion& completion,
                                        const std::function<Result<std::string>()>& publish_trace);
    // Several completions in one write transaction (POST /v1/workers/complete-batch), answered
    // in order, each as complete_job would but for the record: each answer's job holds its id,
    // seq, state, started_at and finished_at only (the batch answer names the state; reading
    // every job back cost a query per job). publish_trace(i) publishes batch[i]'s trace. A
    // storage error fails the whole batch and changes nothing in the database.
    Result<std::vector<CompleteResult>>
    complete_jobs(const std::vector<Completion>& batch,
                  const std::function<Result<std::string>(std::size_t)>& publish_trace);
    Result<JobRecord> fail_job(const Failure& failure);
    // reason (the worker's words, e.g. "worker shutdown") goes into each job's released event.
    Result<std::vector<ReleaseAnswer>> release_jobs(const std::string& worker_id,
                                                    const std::vector<ReleaseItem>& items,
                                                    const std::string& reason);
    Result<ReapResult> reap_expired_leases();

    // ---- results and traces ----
    Result<std::string> get_result(std::string_view job_id);
    Result<TraceRecord> get_trace(std::string_view job_id);
    Result<ResultsPage> query_results(const ResultsQuery& query);

    // ---- sweeps ----
    // The sweep and all its jobs in one transaction (jobs get sweep_id and sweep_run = index+1).
    // Same idempotency key and body: the existing sweep (created = false).
    Result<SweepRecord> create_sweep(const NewSweep& sweep, std::vector<NewJob> jobs,
                                     bool& created);
    Result<SweepRecord> get_sweep(std::string_view id);
    Result<SweepPage> list_sweeps(std::optional<std::string> state,
                                  std::optional<std::string> schedule_id, int limit,
                                  std::optional<std::int64_t> before_seq);
    Result<std::vector<SweepRun>> sweep_runs(std::string_view id);
    // Stores the analysis (or its error) once: a sweep already completed is returned unchanged.
    // verification: a job to queue with the analysis (sweep_run 0).
    Result<SweepRecord> complete_sweep(std::string_view id,
                                       std::optional<std::string> analysis_json,
                                       std::optional<std::string> analysis_error_json,
                                       std::optional<NewJob> verification);
    Result<SweepRecord> cancel_sweep(std::string_view id);
    // The newest sweep a schedule created (overlap check).
    Result<std::optional<SweepRecord>> latest_sweep_of_schedule(std::string_view schedule_id);

    // ---- trade studies (store_trade_studies.cpp) ----
    // The study and its rung jobs in one transaction; same idempotency key and body: the existing
    // study (created = false). rung_specs[i] describes jobs[i].
    Result<TradeStudyRecord> create_trade_study(const NewTradeStudy& study,
                                                std::vector<NewJob> jobs,
                                                const std::vector<std::string>& rung_specs,
                                                bool& created);
    Result<TradeStudyRecord> get_trade_study(std::string_view id);
    Result<TradeStudyPage> list_trade_studies(std::optional<std::string> state, int limit,
                                              std::optional<std::int64_t> before_seq);
    Result<std::vector<TradeRungRow>> trade_study_rungs(std::string_view id);
    // Every unsettled study, oldest first.
    Result<std::vector<std::string>> unsettled_trade_studies();
    // Stores the analysis (or its error) once: a running study becomes completed, a cancelled
    // one stays cancelled; a study that has one already is returned unchanged.
    Result<TradeStudyRecord> complete_trade_study(std::string_view id,
                                                  std::optional<std::string> analysis_json,
                                                  std::optional<std::string> analysis_error_json);
    Result<TradeStudyRecord> cancel_trade_study(std::string_view id);

    // ---- checkpoints of long DEM jobs (store_checkpoints.cpp) ----
    // Replaces the job's checkpoint, in one transaction with the check that cp.lease_token holds
    // the job now (conflict otherwise), and records a checkpoint_saved event.
    Result<CheckpointRecord> save_job_checkpoint(const NewCheckpoint& cp);
    // The job's latest checkpoint (nullopt: none), bytes only when asked; not_found: no job;
    // given a lease token, conflict unless it holds the job now.
    Result<std::optional<CheckpointRecord>>
    job_checkpoint(std::string_view job_id, bool with_bytes,
                   std::optional<std::string_view> lease_token = std::nullopt);
    // The lease holder resumed from the checkpoint: a resumed_from_checkpoint event.
    Result<void> record_checkpoint_resume(const CheckpointResume& resume);

    // ---- calibrations (store_calibrations.cpp) ----
    // The calibration (next version of its device) and its run jobs in one transaction; same
    // idempotency key and body: the existing one (created = false). run_specs[i] describes jobs[i].
    Result<CalibrationRecord> create_calibration(const NewCalibration& calibration,
                                                 std::vector<NewJob> jobs,
                                                 const std::vector<std::string>& run_specs,
                                                 bool& created);
    Result<CalibrationRecord> get_calibration(std::string_view id);
    Result<CalibrationPage> list_calibrations(std::optional<std::string> state,
                                              std::optional<std::string> device, int limit,
                                              std::optional<std::int64_t> before_seq);
    Result<std::vector<CalibrationRunRow>> calibration_runs(std::string_view id);
    // Stores the fit (completed) or its error (failed) once; one no longer running is returned
    // unchanged.
    Result<CalibrationRecord> finish_calibration(std::string_view id,
                                                 std::optional<std::string> fit_json,
                                                 std::optional<std::string> fit_error_json);
    Result<CalibrationRecord> cancel_calibration(std::string_view id);

    // ---- schedules ----
    Result<ScheduleRecord> create_schedule(ScheduleRecord schedule);
    Result<ScheduleRecord> get_schedule(std::string_view id);
    Result<std::vector<ScheduleRecord>> list_schedules();
    Result<void> delete_schedule(std::string_view id);
    Result<std::vector<ScheduleRun>> schedule_history(std::string_view id, int limit);
    Result<std::vector<ScheduleRecord>> due_schedules(Millis now);
    // Records one firing (or skip) and moves next_fire_at, in one transaction.
    Result<void> record_schedule_fire(std::string_view id, const ScheduleRun& run,
                                      std::optional<Millis> next_fire_at);

    // ---- API tokens (store_tokens.cpp) ----
    Result<ApiTokenRecord> create_api_token(const std::string& id, const std::string& name,
                                            const std::string& scopes,
                                            const std::string& sha256_hex);
    // The active (not revoked) token with this digest, if any.
    Result<std::optional<ApiTokenRecord>> find_api_token(std::string_view sha256_hex);
    Result<std::vector<ApiTokenRecord>> list_api_tokens();
    // Revoking twice keeps the first revocation time; not_found for an unknown id.
    Result<ApiTokenRecord> revoke_api_token(std::string_view id);

    // ---- observability ----
    Result<std::vector<std::pair<JobState, std::int64_t>>> count_by_state();
    Result<void> ping();
    std::uint64_t lease_expiries_total() const { return lease_expiries_.load(); }

    // Long-poll support: a counter bumped whenever a job becomes leasable.
    std::uint64_t queue_generation() const { return queue_generation_.load(); }
    void wait_for_queue_change(std::uint64_t seen, Millis timeout_ms);
    void wake_all(); // shutdown: release every long-poll

    // Heartbeat long-poll: a counter bumped whenever a leased job's control changes (a cancel
    // request), so a held heartbeat answers "cancel" at once instead of at the next beat.
    std::uint64_t control_generation() const { return control_generation_.load(); }
    void wait_for_control_change(std::uint64_t seen, Millis timeout_ms);

    Result<void> checkpoint();

    class Impl; // db/store_impl.hpp; the member functions live in one .cpp per table group

private:
    Store(StoreOptions options, std::unique_ptr<Impl> impl);
    void bump_queue();
    void bump_control();
    StoreOptions options_;
    std::unique_ptr<Impl> impl_;
    int schema_version_ = 0;
    void count_reaped(const ReapResult& r);
    std::atomic<std::uint64_t> queue_generation_{0};
    std::atomic<std::uint64_t> lease_expiries_{0};
    std::mutex queue_mu_;
    std::condition_variable queue_cv_;
    std::atomic<std::uint64_t> control_generation_{0};
    std::mutex control_mu_;
    std::condition_variable control_cv_;
};

} // namespace sowsim::db
