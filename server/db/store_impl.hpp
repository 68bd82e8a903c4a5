// sowsim::db internal — what the store's .cpp files share: the connections and the transaction
// helpers. Not included outside server/db.
#pragma once

#include "db/sqlite.hpp"
#include "db/store.hpp"

#include <condition_variable>
#include <mutex>
#include <vector>

namespace sowsim::db {

class Store::Impl {
public:
    Impl(sql::Connection writer, std::vector<sql::Connection> readers)
        : writer_(std::move(writer)), readers_(std::move(readers)) {
        for (auto& r : readers_)
            free_readers_.push_back(&r);
    }

    // Runs fn(conn) in BEGIN IMMEDIATE on the writer connection; an error (from fn or from COMMIT)
    // rolls everything back, so a failed request changes nothing.
    template <class Fn> auto write(Fn&& fn) -> decltype(fn(std::declval<sql::Connection&>())) {
        std::lock_guard lock(write_mu_);
        if (auto r = writer_.exec("BEGIN IMMEDIATE"); !r)
            return r.take_error();
        auto result = fn(writer_);
        if (!result) {
            (void)writer_.exec("ROLLBACK");
            return result;
        }
        if (auto r = writer_.exec("COMMIT"); !r) {
            (void)writer_.exec("ROLLBACK");
            return r.take_error();
        }
        return result;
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

    template <class Fn> auto with_writer(Fn&& fn) {
        std::lock_guard lock(write_mu_);
        return fn(writer_);
    }

private:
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

    std::mutex write_mu_;
    sql::Connection writer_;
    std::mutex reader_mu_;
    std::condition_variable reader_cv_;
    std::vector<sql::Connection> readers_;
    std::vector<sql::Connection*> free_readers_;
};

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
std::string json_quote(std::string_view s);

// The statement Store::query_results runs and its arguments in order (tests ask SQLite for its
// plan).
std::string results_sql(const ResultsQuery& query, std::vector<SqlValue>& args);

} // namespace sowsim::db
