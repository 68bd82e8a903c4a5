// Hardening of the store against requests an attacker or a confused worker can send: the
// prepared-statement cache under many query shapes, fenced completions, ids in paths.
#include "db/sqlite.hpp"
#include "db/store.hpp"
#include "test_support.hpp"

#include <gtest/gtest.h>

#include <cstdio>
#include <string>

using namespace sowsim;
using sowsim::test::FakeClock;
using sowsim::test::new_job;
using sowsim::test::TempDir;

namespace {

db::sql::Connection open_table(const TempDir& dir) {
    auto c = db::sql::Connection::open((dir.path / "c.db").string(), false);
    EXPECT_TRUE(c.ok());
    EXPECT_TRUE(c->exec("CREATE TABLE t (x INTEGER); INSERT INTO t VALUES (1), (2), (3)").ok());
    return std::move(*c);
}

// More distinct texts than the cache holds (512) while one statement is mid-step: the held one
// must keep stepping (before the fix the cache finalized it: a use after free).
TEST(StatementCache, HeldStatementSurvivesCacheFill) {
    TempDir dir;
    auto c = open_table(dir);
    auto held = c.prepare("SELECT x FROM t ORDER BY x");
    ASSERT_TRUE(held.ok());
    ASSERT_TRUE(held->step());
    EXPECT_EQ(held->int64(0), 1);
    for (int i = 0; i < 1200; ++i) {
        auto st = c.prepare("SELECT " + std::to_string(i) + " + ?");
        ASSERT_TRUE(st.ok());
        st->bind(1, 1);
        ASSERT_TRUE(st->step());
        EXPECT_EQ(st->int64(0), i + 1);
    }
    ASSERT_TRUE(held->step());
    EXPECT_EQ(held->int64(0), 2);
    ASSERT_TRUE(held->step());
    EXPECT_EQ(held->int64(0), 3);
    EXPECT_FALSE(held->step());
    EXPECT_FALSE(held->failed());
}

// The same text prepared while a handle to it is held gets its own statement, not the shared
// half-stepped one.
TEST(StatementCache, SameTextTwiceGivesIndependentStatements) {
    TempDir dir;
    auto c = open_table(dir);
    auto a = c.prepare("SELECT x FROM t ORDER BY x");
    ASSERT_TRUE(a.ok());
    ASSERT_TRUE(a->step());
    EXPECT_EQ(a->int64(0), 1);
    {
        auto b = c.prepare("SELECT x FROM t ORDER BY x");
        ASSERT_TRUE(b.ok());
        ASSERT_TRUE(b->step());
        EXPECT_EQ(b->int64(0), 1);
    }
    ASSERT_TRUE(a->step());
    EXPECT_EQ(a->int64(0), 2);
}

std::unique_ptr<db::Store> open_store(const TempDir& dir, const FakeClock& clock) {
    db::StoreOptions o;
    o.clock = clock.fn();
    o.read_connections = 1; // every read on one connection: one cache to fill
    auto s = db::Store::open((dir.path / "t.db").string(), o);
    EXPECT_TRUE(s.ok()) << s.error().message;
    return std::move(*s);
}

db::ResultsQuery query_shape(int shape) {
    db::ResultsQuery q;
    for (int k = 0; k < shape % 40; ++k) {
        db::MetricFilter f;
        char name[16];
        std::snprintf(name, sizeof name, "m%d", k); // (string + here trips g++ 12's -Wrestrict)
        f.name = std::string(name);
        f.op = db::CompareOp::gt;
        q.metric_filters.push_back(std::move(f));
    }
    for (int k = 0; k < shape / 40; ++k)
        q.scene_filters.push_back({"$.scene.device", db::CompareOp::ne, std::string("x")});
    return q;
}

// The HTTP reproduction in store terms: the events of a known job (caches the events statement),
// then ~512 distinct GET /v1/results filter shapes, then the events of an unknown job, whose
// lookup prepares a new statement while the events statement is held. Before the fix the cache
// overflowed at that prepare and finalized the held statement (a segfault). The exact overflow
// point depends on what else the connection cached, so a few fill counts around it are tried.
TEST(StatementCacheStore, JobEventsAfterManyResultQueryShapes) {
    for (int fill = 508; fill <= 516; ++fill) {
        TempDir dir;
        FakeClock clock;
        auto store = open_store(dir, clock);
        auto job = store->submit_job(new_job("cell_wheel", 5.0));
        ASSERT_TRUE(job.ok());
        ASSERT_TRUE(store->job_events(job->job.id).ok());
        for (int shape = 0; shape < fill; ++shape)
            ASSERT_TRUE(store->query_results(query_shape(shape)).ok());
        auto missing = store->job_events("j_0000000000000");
        ASSERT_FALSE(missing.ok());
        EXPECT_EQ(missing.error().code, ErrorCode::not_found);
        auto events = store->job_events(job->job.id);
        ASSERT_TRUE(events.ok());
        ASSERT_EQ(events->size(), 1u);
        EXPECT_EQ((*events)[0].kind, "submitted");
    }
}

} // namespace
