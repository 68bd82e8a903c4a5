// sowsim::db internal — the WAL checkpoint on a thread of its own.
//
// SQLite's automatic checkpoint runs inside the COMMIT that pushes the WAL past its threshold:
// that request, and every write queued behind the one writer, waits while the WAL's pages are
// copied into the database file and both are fsynced. Here the writer's commit only notes the
// WAL's size; once it holds `background_pages`, a second connection copies it PASSIVE (beside
// the writer and the readers, blocking neither), then RESTART copies the frames appended
// meanwhile (the writer waits only for that tail) and lets the next commit start the WAL
// again from its beginning, so the file does not keep growing under a steady stream of writes.
//
// Bounded: should the copy fall behind (a long reader pins the WAL, or the thread is starved),
// the commit that finds the WAL at `limit_pages` runs the RESTART checkpoint itself, waiting for
// it, so the WAL never grows much past limit_pages pages plus one transaction.
// Durability is unchanged: a commit is in the WAL (fsynced with synchronous=FULL) before it
// returns; the copy syncs the WAL before and the database after it, as SQLite's checkpoint does.
#pragma once

#include "sowsim/common/result.hpp"

#include <sqlite3.h>

#include <atomic>
#include <condition_variable>
#include <cstdint>
#include <memory>
#include <mutex>
#include <string>
#include <thread>

namespace sowsim::db {

struct WalCheckpointOptions {
    int background_pages = 4000; // 16 MiB of 4 KiB pages: the copy starts here
    int limit_pages = 20000;     // the committing writer checkpoints itself from here on
    bool synchronous_full = false;
};

class WalCheckpointer {
public:
    // Opens its own connection to `path` and installs the commit hook on `writer` (which must
    // outlive this object; the hook is removed again by the destructor).
    static Result<std::unique_ptr<WalCheckpointer>> start(const std::string& path, sqlite3* writer,
                                                          WalCheckpointOptions options);
    ~WalCheckpointer();
    WalCheckpointer(const WalCheckpointer&) = delete;
    WalCheckpointer& operator=(const WalCheckpointer&) = delete;

    // Copies done by the thread and by committing writers past the limit (tests read them).
    std::uint64_t background_checkpoints() const { return background_.load(); }
    std::uint64_t inline_checkpoints() const { return inline_.load(); }

private:
    WalCheckpointer(sqlite3* own, sqlite3* writer, WalCheckpointOptions options);
    static int on_commit(void* self, sqlite3* db, const char* schema, int wal_pages);
    void run();

    sqlite3* own_;
    sqlite3* writer_;
    WalCheckpointOptions options_;
    std::mutex mu_;
    std::condition_variable cv_;
    // Held by whichever copy runs: SQLite answers a second checkpointer SQLITE_BUSY at once,
    // without its busy handler, so the committing writer past the limit waits here instead.
    std::mutex copy_mu_;
    bool wanted_ = false;
    bool stop_ = false;
    std::atomic<std::uint64_t> background_{0};
    std::atomic<std::uint64_t> inline_{0};
    std::thread thread_;
};

} // namespace sowsim::db
