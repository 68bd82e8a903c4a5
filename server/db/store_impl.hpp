// sowsim::db internal — what the store's .cpp files share: the connections and the transaction
// helpers. Not included outside server/db.
#pragma once

#include "db/sqlite.hpp"
#include "db/store.hpp"
#include "db/wal_checkpointer.hpp"

#include <atomic>
#include <condition_variable>
#include <exception>
#include <functional>
#include <mutex>
#include <optional>
#include <vector>

namespace sowsim::db {

class Store::Impl {
public:
    Impl(sql::Connection writer, std::vector<sql::Connection> readers)
        : writer_(std::move(writer)), readers_(std::move(readers)) {
        for (auto& r : readers_)
            free_readers_.push_back(&r);
    }

    // Runs fn(conn) on the writer connection inside BEGIN IMMEDIATE ... COMMIT; an error (from fn
    // or from COMMIT) undoes fn's changes, so a failed request changes nothing.
    //
    // Group commit: calls that arrive while a transaction is being written queue up, and the
    // next caller to find the writer free runs every queued fn in one transaction, each inside
    // its own SAVEPOINT (a failing fn rolls back to it and leaves the others' work in place).
    // Every caller returns only after that shared COMMIT, so a success still means committed,
    // with exactly the durability the store was opened with (synchronous NORMAL or FULL); what
    // is shared is the WAL append of the pages they all touch (and with FULL, the fsync). An
    // idle store runs one fn per transaction, as before: no caller ever waits for company.
    template <class Fn> auto write(Fn&& fn) -> decltype(fn(std::declval<sql::Connection&>())) {
        using R = decltype(fn(std::declval<sql::Connection&>()));
        std::optional<R> result;
        WriteTask task;
        task.run = [&](sql::Connection& c) -> bool {
            try {
                result.emplace(fn(c));
            } catch (const std::exception& e) {
                // An exception must not leave the shared transaction open for the rest.
                result.emplace(
                    Error{ErrorCode::internal, std::string("store write failed: ") + e.what(), {}});
            }
            return static_cast<bool>(*result);
        };
        task.fail = [&](const Error& e) { result.emplace(e); };
        submit_write(task);
        return std::move(*result);
    }

    // How many write() calls were committed and in how many transactions (a test and the
    // bench read the ratio).
    std::uint64_t writes_committed() const { return writes_committed_.load(); }
    std::uint64_t write_groups() const { return write_groups_.load(); }
    // Calls waiting for the transaction in progress to end (they will share the next one).
    std::size_t queued_writes() {
        std::lock_guard lock(queue_mu_);
        return pending_.size();
    }

    // Runs fn(conn) on a pooled read connection inside one read transaction (a consistent view).
    template <class Fn> auto read(Fn&& fn) -> decltype(fn(std::declval<sql::Connection&>())) {
        sql::Connection* conn = acquire_reader();
        struct Release {
            Impl* self;
            sql::Connection* c;
            ~Release() { self->release_reader(c); }
        } release{this, conn};
        if (auto r = conn->exec("BEGIN"); !r)
            return r.take_error();
        auto result = fn(*conn);
        (void)conn->exec("COMMIT");
        return result;
    }

    // The WAL's copy into the database file, off the commit path (see wal_checkpointer.hpp).
    Result<void> start_wal_checkpointer(const std::string& path, bool synchronous_full) {
        WalCheckpointOptions o;
        o.synchronous_full = synchronous_full;
        auto ck = WalCheckpointer::start(path, writer_.handle(), o);
        if (!ck)
            return ck.take_error();
        wal_checkpointer_ = std::move(*ck);
        return {};
    }
    // Stops the background copy (before a final checkpoint of the writer's own).
    void stop_wal_checkpointer() {
        std::lock_guard lock(write_mu_); // the writer's commit hook may be running
        wal_checkpointer_.reset();
    }

    template <class Fn> auto with_writer(Fn&& fn) {
        std::lock_guard lock(write_mu_);
        return fn(writer_);
    }

private:
    // One queued write() call: run() executes it (true: it succeeded), fail() records an error
    // that ended its transaction (BEGIN or COMMIT failed).
    struct WriteTask {
        std::function<bool(sql::Connection&)> run;
        std::function<void(const Error&)> fail;
        bool done = false;
    };

    // Queues the task and returns once it is committed or has failed; the caller that finds no
    // group in progress leads: it takes every queued task (its own included) and commits them.
    void submit_write(WriteTask& task) {
        std::unique_lock lock(queue_mu_);
        pending_.push_back(&task);
        while (!task.done) {
            if (group_running_) {
                queue_cv_.wait(lock);
                continue;
            }
            group_running_ = true;
            std::vector<WriteTask*> group;
            group.swap(pending_);
            lock.unlock();
            run_group(group);
            lock.lock();
            for (WriteTask* t : group)
                t->done = true;
            group_running_ = false;
            queue_cv_.notify_all();
        }
    }

    void run_group(const std::vector<WriteTask*>& group) {
        std::lock_guard lock(write_mu_);
        std::size_t next = 0;
        while (next < group.size())
            next = run_transaction(group, next);
    }

    // Runs group[first...] in one transaction; returns the index after the last task it settled
    // (group.size() unless SQLite itself rolled the transaction back part way).
    std::size_t run_transaction(const std::vector<WriteTask*>& group, std::size_t first) {
        if (auto r = writer_.exec("BEGIN IMMEDIATE"); !r) {
            for (std::size_t i = first; i < group.size(); ++i)
                group[i]->fail(r.error());
            return group.size();
        }
        std::vector<WriteTask*> kept;
        const bool alone = group.size() - first == 1;
        std::size_t i = first;
        for (; i < group.size(); ++i) {
            WriteTask* t = group[i];
            if (alone) {
                if (t->run(writer_))
                    kept.push_back(t);
                continue;
            }
            if (auto r = exec_cached("SAVEPOINT group_member"); !r) {
                t->fail(r.error());
                continue;
            }
            if (t->run(writer_)) {
                kept.push_back(t);
                (void)exec_cached("RELEASE group_member");
                continue;
            }
            if (!writer_.in_transaction()) {
                // Some errors (disk full, I/O) make SQLite roll the whole transaction back: the
                // work of the calls before this one is gone too, and a SAVEPOINT now would
                // open (and RELEASE commit) a transaction of its own. Those calls fail; the
                // ones after it start a fresh transaction.
                for (WriteTask* k : kept)
                    k->fail(Error{ErrorCode::io_error,
                                  "the write was rolled back with a concurrent request that "
                                  "failed in the same transaction; retry",
                                  {}});
                return i + 1;
            }
            (void)exec_cached("ROLLBACK TO group_member");
            (void)exec_cached("RELEASE group_member");
        }
        if (kept.empty()) {
            (void)writer_.exec("ROLLBACK");
            return i;
        }
        if (auto r = writer_.exec("COMMIT"); !r) {
            (void)writer_.exec("ROLLBACK");
            for (WriteTask* k : kept)
                k->fail(r.error());
            return i;
        }
        writes_committed_.fetch_add(kept.size());
        write_groups_.fetch_add(1);
        return i;
    }

    // Savepoint statements run once per grouped call: prepared once, not parsed each time.
    Result<void> exec_cached(const char* text) {
        auto st = writer_.prepare(text);
        if (!st)
            return st.take_error();
        return st->run();
    }

    sql::Connection* acquire_reader() {
        std::unique_lock lock(reader_mu_);
        reader_cv_.wait(lock, [&] { return !free_readers_.empty(); });
        sql::Connection* c = free_readers_.back();
        free_readers_.pop_back();
        return c;
    }
    void release_reader(sql::Connection* c) {
        {
            std::lock_guard lock(reader_mu_);
            free_readers_.push_back(c);
        }
        reader_cv_.notify_one();
    }

    std::mutex queue_mu_;
    std::condition_variable queue_cv_;
    std::vector<WriteTask*> pending_;
    bool group_running_ = false;
    std::atomic<std::uint64_t> writes_committed_{0};
    std::atomic<std::uint64_t> write_groups_{0};
    std::mutex write_mu_;
    sql::Connection writer_;
    std::mutex reader_mu_;
    std::condition_variable reader_cv_;
    std::vector<sql::Connection> readers_;
    std::vector<sql::Connection*> free_readers_;
    // Last: it hooks into writer_ and must go before it.
    std::unique_ptr<WalCheckpointer> wal_checkpointer_;
};

// WHERE clauses of a list assembled from optional query parameters, with their values in order.
struct Filters {
    std::string sql;
    std::vector<sql::Value> args;
    void add(bool on, const char* clause, sql::Value value) {
        if (!on)
            return;
        sql += clause;
        args.push_back(std::move(value));
    }
};

// One page of a newest-first list keyed by seq (jobs, sweeps, trade studies): `select_from` is
// "SELECT <columns> FROM <table>"; the filters, the cursor (rows strictly older than
// before_seq), the order and the limit are added here. One row more than the page is read, so a
// full page knows whether another follows (next_before_seq). row(stmt) makes an item with .seq.
template <class Page, class Row>
Result<Page> keyset_page(sql::Connection& c, const std::string& select_from, Filters filters,
                         std::optional<std::int64_t> before_seq, int limit, Row&& row) {
    filters.add(before_seq.has_value(), " AND seq < ?", before_seq.value_or(0));
    const std::string text =
        select_from + " WHERE 1 = 1" + filters.sql + " ORDER BY seq DESC LIMIT ?";
    filters.args.emplace_back(static_cast<std::int64_t>(limit) + 1);
    Page page;
    if (auto r = c.each(
            text, [&](const sql::Statement& st) { page.items.push_back(row(st)); }, filters.args);
        !r)
        return r.take_error();
    if (static_cast<int>(page.items.size()) > limit) {
        page.items.pop_back();
        page.next_before_seq = page.items.back().seq;
    }
    return page;
}

// Rows of (state, count) from `sql_text` as one count per JobState (zero where none), in
// kAllJobStates order: the per-state tallies of the job queue, a sweep's runs and a study's rungs.
template <class... Args>
Result<std::vector<std::pair<JobState, std::int64_t>>>
count_states(sql::Connection& c, std::string_view sql_text, const Args&... args) {
    std::vector<std::pair<JobState, std::int64_t>> counts;
    for (JobState s : kAllJobStates)
        counts.emplace_back(s, 0);
    auto r = c.each(
        sql_text,
        [&](const sql::Statement& st) {
            if (auto s = parse_job_state(st.text(0)))
                counts[static_cast<size_t>(*s)].second = st.int64(1);
        },
        args...);
    if (!r)
        return r.take_error();
    return counts;
}

// Numbered migrations (migrations.cpp): brings the database to the newest schema version.
Result<int> migrate(sql::Connection& conn, Millis now);

// Columns of jobs in the order read_job() expects, with and without the document.
extern const char* const kJobColumns;
JobRecord read_job(const sql::Statement& stmt, bool with_document);

// Shared steps of the write paths (store_jobs.cpp, store_workers.cpp); call inside write().
Result<void> add_event(sql::Connection& c, std::int64_t job_seq, Millis at, const char* kind,
                       const std::string& detail_json);
Result<SubmitOutcome> insert_job(sql::Connection& c, const NewJob& job, Millis now);
// "<prefix>" + 13 Crockford base32 digits of (ms << 16 | counter): short, URL-safe, sortable.
std::string next_id(const char* prefix, Millis now);
// The id of the group (sweep, trade study, calibration) created earlier under this
// Idempotency-Key, nothing when the key is new, a conflict when that one came with another body.
// `table` is the group's table name, a constant of the caller's.
Result<std::optional<std::string>> earlier_group_id(sql::Connection& c, const char* table,
                                                    const std::string& idempotency_key,
                                                    const std::string& body_hash);
std::string json_quote(std::string_view s);

// The job-end tests of each group kind, inside the caller's transaction (Store::groups_to_settle):
// the running sweep job_id is a design run of when none of its design runs is unfinished
// (store_sweeps.cpp); the unsettled study (running, or cancelled without its analysis) it is a
// rung of (store_trade_studies.cpp); the running calibration it is a run of
// (store_calibrations.cpp).
Result<std::optional<std::string>> finished_running_sweep_of_job(sql::Connection& c,
                                                                 std::string_view job_id);
Result<std::optional<std::string>> unsettled_trade_study_of_job(sql::Connection& c,
                                                                std::string_view job_id);
Result<std::optional<std::string>> running_calibration_of_job(sql::Connection& c,
                                                              std::string_view job_id);

// The statement Store::query_results runs and its arguments in order (tests ask SQLite for its
// plan).
std::string results_sql(const ResultsQuery& query, std::vector<SqlValue>& args);

} // namespace sowsim::db
