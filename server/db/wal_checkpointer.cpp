#include "db/wal_checkpointer.hpp"

#include "db/sqlite.hpp"

#include <utility>

namespace sowsim::db {

Result<std::unique_ptr<WalCheckpointer>>
WalCheckpointer::start(const std::string& path, sqlite3* writer, WalCheckpointOptions options) {
    if (options.background_pages < 1 || options.limit_pages < options.background_pages)
        return Error{ErrorCode::invalid_value,
                     "WAL checkpoint pages: background_pages must be >= 1 and limit_pages >= "
                     "background_pages",
                     {}};
    sqlite3* own = nullptr;
    const int rc =
        sqlite3_open_v2(path.c_str(), &own, SQLITE_OPEN_READWRITE | SQLITE_OPEN_NOMUTEX, nullptr);
    if (rc != SQLITE_OK) {
        Error e = sql::sqlite_error(own, rc, "cannot open database " + path + " for checkpoints");
        sqlite3_close(own);
        return e;
    }
    // RESTART waits for the writer's transaction and for readers of old snapshots to end.
    sqlite3_busy_timeout(own, 5000);
    // The copy's syncs follow the store's durability setting (FULL also syncs the WAL header).
    const char* sync =
        options.synchronous_full ? "PRAGMA synchronous = FULL" : "PRAGMA synchronous = NORMAL";
    if (const int s = sqlite3_exec(own, sync, nullptr, nullptr, nullptr); s != SQLITE_OK) {
        Error e =
            sql::sqlite_error(own, s, "cannot set the checkpoint connection's synchronous mode");
        sqlite3_close(own);
        return e;
    }
    return std::unique_ptr<WalCheckpointer>(new WalCheckpointer(own, writer, options));
}

WalCheckpointer::WalCheckpointer(sqlite3* own, sqlite3* writer, WalCheckpointOptions options)
    : own_(own), writer_(writer), options_(options) {
    // Replaces SQLite's automatic checkpoint on the writer (sqlite3_wal_autocheckpoint is
    // itself a WAL hook).
    sqlite3_wal_hook(writer_, &WalCheckpointer::on_commit, this);
    thread_ = std::thread([this] { run(); });
}

WalCheckpointer::~WalCheckpointer() {
    sqlite3_wal_hook(writer_, nullptr, nullptr);
    {
        std::lock_guard lock(mu_);
        stop_ = true;
    }
    cv_.notify_one();
    thread_.join();
    sqlite3_close(own_);
}

// Runs in the writer's thread right after each commit, with the WAL's size in pages.
int WalCheckpointer::on_commit(void* self_ptr, sqlite3* db, const char* schema, int wal_pages) {
    auto* self = static_cast<WalCheckpointer*>(self_ptr);
    if (wal_pages >= self->options_.limit_pages) {
        // The background copy fell behind: the bound wins over this commit's latency (the
        // commit is done; the writer lock is free again while this waits).
        std::lock_guard copy(self->copy_mu_);
        sqlite3_wal_checkpoint_v2(db, schema, SQLITE_CHECKPOINT_RESTART, nullptr, nullptr);
        self->inline_.fetch_add(1);
        return SQLITE_OK;
    }
    if (wal_pages >= self->options_.background_pages) {
        {
            std::lock_guard lock(self->mu_);
            self->wanted_ = true;
        }
        self->cv_.notify_one();
    }
    return SQLITE_OK;
}

void WalCheckpointer::run() {
    std::unique_lock lock(mu_);
    for (;;) {
        cv_.wait(lock, [&] { return wanted_ || stop_; });
        if (stop_)
            return;
        wanted_ = false;
        lock.unlock();
        // The bulk without holding anyone up, then the short tail with writers held, which
        // also makes the next commit restart the WAL. A copy that could not finish (busy) is
        // asked for again by the next commit past the threshold.
        {
            std::lock_guard copy(copy_mu_);
            sqlite3_wal_checkpoint_v2(own_, nullptr, SQLITE_CHECKPOINT_PASSIVE, nullptr, nullptr);
            sqlite3_wal_checkpoint_v2(own_, nullptr, SQLITE_CHECKPOINT_RESTART, nullptr, nullptr);
        }
        background_.fetch_add(1);
        lock.lock();
    }
}

} // namespace sowsim::db
