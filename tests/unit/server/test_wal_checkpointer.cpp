// The WAL checkpoint off the commit path: the copy happens on the checkpointer's thread once the
// WAL passes its threshold, a committing writer copies only past the limit, and the WAL file
// stays bounded either way.
#include "db/wal_checkpointer.hpp"
#include "test_support.hpp"

#include <gtest/gtest.h>
#include <sqlite3.h>

#include <chrono>
#include <filesystem>
#include <string>
#include <thread>

namespace sowsim::db {
namespace {

struct WalDb {
    test::TempDir dir;
    std::string path = (dir.path / "wal.db").string();
    sqlite3* db = nullptr;
    WalDb() {
        EXPECT_EQ(sqlite3_open(path.c_str(), &db), SQLITE_OK);
        sqlite3_busy_timeout(db, 5000); // as the store's writer: the tail copy holds it briefly
        exec("PRAGMA journal_mode = WAL");
        exec("PRAGMA synchronous = NORMAL");
        exec("CREATE TABLE t (k INTEGER PRIMARY KEY, v BLOB)");
    }
    ~WalDb() { sqlite3_close(db); }
    void exec(const char* sql) {
        char* err = nullptr;
        ASSERT_EQ(sqlite3_exec(db, sql, nullptr, nullptr, &err), SQLITE_OK) << (err ? err : "");
    }
    // n transactions of one ~8 KiB row each (three new pages per commit).
    void write_rows(int n) {
        for (int i = 0; i < n; ++i)
            exec("INSERT INTO t (v) VALUES (randomblob(8000))");
    }
    std::uintmax_t wal_bytes() const {
        std::error_code ec;
        const auto n = std::filesystem::file_size(path + "-wal", ec);
        return ec ? 0 : n;
    }
};

constexpr std::uintmax_t kPage = 4096;

TEST(WalCheckpointer, CopiesOnItsOwnThreadAndKeepsTheWalBounded) {
    WalDb w;
    WalCheckpointOptions o;
    o.background_pages = 60;
    o.limit_pages = 600;
    auto ck = WalCheckpointer::start(w.path, w.db, o);
    ASSERT_TRUE(ck) << ck.error().message;
    w.write_rows(600); // ~1800 WAL pages written in all: 3 times the limit
    // Let the thread finish a copy it was asked for; the writer never waited on it.
    for (int i = 0; i < 200 && (*ck)->background_checkpoints() == 0; ++i)
        std::this_thread::sleep_for(std::chrono::milliseconds(10));
    EXPECT_GT((*ck)->background_checkpoints(), 0u);
    // Without any checkpoint the WAL would hold every page written (~1800); it restarts after
    // each copy, and a starved thread is covered by the committing writer at the limit.
    EXPECT_LT(w.wal_bytes(), static_cast<std::uintmax_t>(o.limit_pages + 10) * kPage);
    sqlite3_stmt* st = nullptr;
    ASSERT_EQ(sqlite3_prepare_v2(w.db, "SELECT COUNT(*) FROM t", -1, &st, nullptr), SQLITE_OK);
    ASSERT_EQ(sqlite3_step(st), SQLITE_ROW);
    EXPECT_EQ(sqlite3_column_int(st, 0), 600);
    sqlite3_finalize(st);
}

TEST(WalCheckpointer, ACommitPastTheLimitCheckpointsItself) {
    WalDb w;
    WalCheckpointOptions o;
    o.background_pages = 30; // equal: every commit past it is already at the limit
    o.limit_pages = 30;
    auto ck = WalCheckpointer::start(w.path, w.db, o);
    ASSERT_TRUE(ck) << ck.error().message;
    w.write_rows(200);
    EXPECT_GT((*ck)->inline_checkpoints(), 0u);
    EXPECT_EQ((*ck)->background_checkpoints(), 0u);
    EXPECT_LT(w.wal_bytes(), 60 * kPage);
}

TEST(WalCheckpointer, RefusesALimitBelowTheThreshold) {
    WalDb w;
    WalCheckpointOptions o;
    o.background_pages = 100;
    o.limit_pages = 50;
    auto ck = WalCheckpointer::start(w.path, w.db, o);
    ASSERT_FALSE(ck);
    EXPECT_NE(ck.error().message.find("limit_pages"), std::string::npos) << ck.error().message;
}

} // namespace
} // namespace sowsim::db
