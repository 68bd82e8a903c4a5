// Hardening of the store against requests an attacker or a confused worker can send: the
// prepared-statement cache under many query shapes, fenced completions, ids in paths.
#include "db/sqlite.hpp"
#include "db/store.hpp"
#include "db/store_impl.hpp"
#include "test_support.hpp"

#include <gtest/gtest.h>

#include <cstdio>
#include <set>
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

// Keyset pagination of GET /v1/results by finished_at (the default sort): every row exactly
// once in (finished_at, seq) order across pages, and SQLite reads the page from the
// jobs_finished index instead of sorting every succeeded row per page (the query before this
// change planned "USE TEMP B-TREE FOR ORDER BY").
TEST(ResultsKeyset, PagesFollowTheIndexWithoutASort) {
    TempDir dir;
    FakeClock clock;
    auto store = open_store(dir, clock);
    constexpr int kJobs = 150;
    for (int i = 0; i < kJobs; ++i)
        ASSERT_TRUE(store->submit_job(new_job("cell_wheel", 4.0 + 0.01 * i)).ok());
    for (;;) {
        db::LeaseRequest req;
        req.worker_id = "w";
        req.max_jobs = 64;
        auto got = store->lease_jobs(req);
        ASSERT_TRUE(got.ok());
        if (got->empty())
            break;
        for (size_t k = 0; k < got->size(); ++k) {
            // Pairs of jobs finish in the same millisecond: the seq tie-break must hold.
            if (k % 2 == 0)
                clock.advance(5);
            db::Completion c;
            c.job_id = (*got)[k].id;
            c.attempt = 1;
            c.worker_id = "w";
            c.lease_token = (*got)[k].lease_token;
            c.result_json = "{\"metrics\":{}}";
            auto r = store->complete_job(c, [] { return Result<std::string>(std::string()); });
            ASSERT_TRUE(r.ok());
            ASSERT_EQ(r->outcome, db::CompleteOutcome::recorded);
        }
    }
    for (bool descending : {true, false}) {
        db::ResultsQuery q;
        q.limit = 7;
        q.sort.descending = descending;
        std::set<std::string> seen;
        std::pair<db::Millis, std::int64_t> last{descending ? INT64_MAX : INT64_MIN, 0};
        int pages = 0;
        for (;;) {
            auto page = store->query_results(q);
            ASSERT_TRUE(page.ok()) << page.error().message;
            ++pages;
            for (const auto& row : page->items) {
                const std::pair<db::Millis, std::int64_t> key{row.finished_at, row.seq};
                EXPECT_TRUE(descending ? key < last : key > last) << row.job_id;
                last = key;
                EXPECT_TRUE(seen.insert(row.job_id).second) << row.job_id;
            }
            if (!page->next)
                break;
            q.after = page->next;
        }
        EXPECT_EQ(seen.size(), static_cast<size_t>(kJobs));
        EXPECT_EQ(pages, (kJobs + 6) / 7);
    }
    // The plan of a mid-listing page.
    db::ResultsQuery mid;
    mid.limit = 50;
    mid.after.emplace(std::int64_t{clock.now->load()}, std::int64_t{100});
    std::vector<db::SqlValue> args;
    const std::string sql = db::results_sql(mid, args);
    auto c = db::sql::Connection::open((dir.path / "t.db").string(), true);
    ASSERT_TRUE(c.ok());
    auto plan = c->prepare("EXPLAIN QUERY PLAN " + sql);
    ASSERT_TRUE(plan.ok()) << plan.error().message;
    for (size_t i = 0; i < args.size(); ++i) {
        const int at = static_cast<int>(i + 1);
        if (auto* v = std::get_if<std::int64_t>(&args[i]))
            plan->bind(at, *v);
        else if (auto* d = std::get_if<double>(&args[i]))
            plan->bind(at, *d);
        else if (auto* t = std::get_if<std::string>(&args[i]))
            plan->bind(at, *t);
    }
    std::string steps;
    while (plan->step())
        steps += plan->text(3) + "\n";
    EXPECT_NE(steps.find("jobs_finished"), std::string::npos) << steps;
    EXPECT_EQ(steps.find("TEMP B-TREE"), std::string::npos) << steps;
}

} // namespace
