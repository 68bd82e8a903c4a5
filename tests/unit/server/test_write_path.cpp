// The store's write path: the SQL statement helpers, group commit (concurrent writes share one
// transaction, each undone alone when it fails) and the trace digest.
#include "api/context.hpp"
#include "db/store_impl.hpp"
#include "test_support.hpp"

#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <stdexcept>
#include <thread>

using namespace sowsim;
using sowsim::test::TempDir;

namespace {

struct WritePath : ::testing::Test {
    TempDir dir;
    std::unique_ptr<db::Store::Impl> impl;
    void SetUp() override {
        const std::string path = (dir.path / "w.db").string();
        auto writer = db::sql::Connection::open(path, false);
        ASSERT_TRUE(writer.ok());
        ASSERT_TRUE(writer->exec("PRAGMA journal_mode = WAL").ok());
        ASSERT_TRUE(writer->exec("CREATE TABLE t (k INTEGER PRIMARY KEY, v TEXT, x REAL)").ok());
        std::vector<db::sql::Connection> readers;
        auto reader = db::sql::Connection::open(path, true);
        ASSERT_TRUE(reader.ok());
        readers.push_back(std::move(*reader));
        impl = std::make_unique<db::Store::Impl>(std::move(*writer), std::move(readers));
    }
    Result<void> insert(std::int64_t k, const std::string& v) {
        return impl->write([&](db::sql::Connection& c) {
            return c.run("INSERT INTO t (k, v) VALUES (?, ?)", k, v);
        });
    }
    std::vector<std::int64_t> keys() {
        auto r = impl->read([&](db::sql::Connection& c) -> Result<std::vector<std::int64_t>> {
            std::vector<std::int64_t> out;
            auto e = c.each("SELECT k FROM t ORDER BY k",
                            [&](const db::sql::Statement& st) { out.push_back(st.int64(0)); });
            if (!e)
                return e.take_error();
            return out;
        });
        EXPECT_TRUE(r.ok());
        return r.ok() ? *r : std::vector<std::int64_t>{};
    }
};

TEST_F(WritePath, HelpersBindInOrderAndReadRows) {
    auto w = impl->write([&](db::sql::Connection& c) -> Result<void> {
        if (auto r = c.run("INSERT INTO t (k, v, x) VALUES (?, ?, ?)", std::int64_t{7},
                           std::string("seven"), 7.5);
            !r)
            return r;
        return c.run("INSERT INTO t (k, v, x) VALUES (?, ?, ?)", 8, std::optional<std::string>(),
                     std::optional<double>());
    });
    ASSERT_TRUE(w.ok()) << w.error().message;
    auto got = impl->read([&](db::sql::Connection& c) {
        return c.first(
            "SELECT v, x FROM t WHERE k = ?",
            [](const db::sql::Statement& st) { return std::make_pair(st.text(0), st.real(1)); }, 7);
    });
    ASSERT_TRUE(got.ok());
    ASSERT_TRUE(got->has_value());
    EXPECT_EQ((*got)->first, "seven");
    EXPECT_DOUBLE_EQ((*got)->second, 7.5);
    auto nulls = impl->read([&](db::sql::Connection& c) {
        return c.first(
            "SELECT v IS NULL AND x IS NULL FROM t WHERE k = ?",
            [](const db::sql::Statement& st) { return st.int64(0); }, 8);
    });
    ASSERT_TRUE(nulls.ok() && nulls->has_value());
    EXPECT_EQ(**nulls, 1);
    auto none = impl->read([&](db::sql::Connection& c) {
        return c.first(
            "SELECT v FROM t WHERE k = ?", [](const db::sql::Statement& st) { return st.text(0); },
            99);
    });
    ASSERT_TRUE(none.ok());
    EXPECT_FALSE(none->has_value());
    EXPECT_EQ(keys(), (std::vector<std::int64_t>{7, 8}));
}

TEST_F(WritePath, HelperErrorsNameTheFailure) {
    auto bad =
        impl->write([&](db::sql::Connection& c) { return c.run("INSERT INTO nope VALUES (1)"); });
    ASSERT_FALSE(bad.ok());
    EXPECT_NE(bad.error().message.find("no such table"), std::string::npos) << bad.error().message;
    ASSERT_TRUE(insert(1, "a").ok());
    auto dup = insert(1, "again");
    ASSERT_FALSE(dup.ok());
    EXPECT_EQ(dup.error().code, ErrorCode::conflict); // a constraint, not an I/O failure
}

// Five writes: the first holds the writer until the other four are queued behind it; those four
// then share one transaction, in which the third fails (a duplicate key) and the fourth throws.
// Only those two are undone.
TEST_F(WritePath, QueuedWritesShareOneCommitAndFailAlone) {
    ASSERT_TRUE(insert(100, "existing").ok());
    const auto groups_before = impl->write_groups();
    const auto writes_before = impl->writes_committed();
    std::atomic<bool> leading{false};
    std::thread first([&] {
        auto r = impl->write([&](db::sql::Connection& c) -> Result<void> {
            leading = true;
            const auto until = std::chrono::steady_clock::now() + std::chrono::seconds(20);
            while (impl->queued_writes() < 4 && std::chrono::steady_clock::now() < until)
                std::this_thread::sleep_for(std::chrono::milliseconds(1));
            return c.run("INSERT INTO t (k, v) VALUES (1, 'first')");
        });
        EXPECT_TRUE(r.ok());
    });
    while (!leading)
        std::this_thread::sleep_for(std::chrono::milliseconds(1));
    std::vector<Result<void>> results(4, Result<void>{});
    std::vector<std::thread> others;
    // Started one by one so that the queue order (and so the group's order) is known.
    for (int i = 0; i < 4; ++i) {
        const std::size_t before = impl->queued_writes();
        others.emplace_back([&, i] {
            results[static_cast<size_t>(i)] = impl->write([&](db::sql::Connection& c) {
                if (i == 3)
                    throw std::runtime_error("boom");
                const std::int64_t k = i == 2 ? 100 : 10 + i; // 100 exists: constraint error
                return c.run("INSERT INTO t (k, v) VALUES (?, 'other')", k);
            });
        });
        while (impl->queued_writes() == before)
            std::this_thread::sleep_for(std::chrono::milliseconds(1));
    }
    first.join();
    for (auto& t : others)
        t.join();
    EXPECT_TRUE(results[0].ok());
    EXPECT_TRUE(results[1].ok());
    ASSERT_FALSE(results[2].ok());
    EXPECT_EQ(results[2].error().code, ErrorCode::conflict);
    ASSERT_FALSE(results[3].ok());
    EXPECT_EQ(results[3].error().code, ErrorCode::internal);
    EXPECT_NE(results[3].error().message.find("boom"), std::string::npos);
    EXPECT_EQ(keys(), (std::vector<std::int64_t>{1, 10, 11, 100}));
    EXPECT_EQ(impl->write_groups() - groups_before, 2u); // the first alone, then one group
    EXPECT_EQ(impl->writes_committed() - writes_before, 3u);
    // The writer is usable afterwards: no transaction or savepoint was left open.
    ASSERT_TRUE(insert(2, "after").ok());
    EXPECT_EQ(keys().front(), 1);
    EXPECT_EQ(keys().size(), 5u);
}

TEST_F(WritePath, AWriteAloneIsRolledBackWhole) {
    auto r = impl->write([&](db::sql::Connection& c) -> Result<void> {
        if (auto e = c.run("INSERT INTO t (k, v) VALUES (5, 'x')"); !e)
            return e;
        return Error{ErrorCode::conflict, "refused after the insert", {}};
    });
    ASSERT_FALSE(r.ok());
    EXPECT_TRUE(keys().empty());
}

// FIPS 180-2 appendix B vectors and the empty message.
TEST(TraceDigest, Sha256MatchesPublishedVectors) {
    EXPECT_EQ(api::sha256_hex(""),
              "e3b0c44298fc1c149afbf4c8996fb92427ae41e4649b934ca495991b7852b855");
    EXPECT_EQ(api::sha256_hex("abc"),
              "ba7816bf8f01cfea414140de5dae2223b00361a396177a9cb410ff61f20015ad");
    EXPECT_EQ(api::sha256_hex("abcdbcdecdefdefgefghfghighijhijkijkljklmklmnlmnomnopnopq"),
              "248d6a61d20638b8e5c026930c3e6039a33ce45964ff2167f6ecedd419db06c1");
    EXPECT_EQ(api::sha256_hex(std::string(1000000, 'a')),
              "cdc76e5c9914fb9281a1c7e284d73e67f1809a48a497200e046d39ccc7112cd0");
}

} // namespace
