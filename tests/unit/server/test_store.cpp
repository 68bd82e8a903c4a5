#include "db/store.hpp"
#include "test_support.hpp"

#include <gtest/gtest.h>

#include <map>
#include <optional>
#include <set>

using namespace sowsim;
using sowsim::test::FakeClock;
using sowsim::test::new_job;
using sowsim::test::TempDir;

namespace {

struct StoreTest : ::testing::Test {
    TempDir dir;
    FakeClock clock;
    std::unique_ptr<db::Store> store;
    void SetUp() override { store = open(); }
    std::unique_ptr<db::Store> open() {
        db::StoreOptions o;
        o.clock = clock.fn();
        o.retry_backoff_base_ms = 1000;
        auto s = db::Store::open((dir.path / "t.db").string(), o);
        EXPECT_TRUE(s.ok()) << (s.ok() ? "" : s.error().message);
        return std::move(*s);
    }
    db::JobRecord submit(const std::string& device = "cell_wheel", double speed = 5.0,
                         int priority = 0) {
        auto r = store->submit_job(new_job(device, speed, priority));
        EXPECT_TRUE(r.ok());
        return r->job;
    }
    std::vector<db::LeasedJob> lease(int n, const std::string& worker = "w1",
                                     db::Millis lease_ms = 10000) {
        db::LeaseRequest req;
        req.worker_id = worker;
        req.max_jobs = n;
        req.fidelities = {"analytic"};
        req.lease_ms = lease_ms;
        auto r = store->lease_jobs(req);
        EXPECT_TRUE(r.ok());
        for (const auto& j : *r)
            tokens[j.id] = j.lease_token;
        return *r;
    }
    std::map<std::string, std::string> tokens; // the newest lease token of each job
    db::HeartbeatItem beat(const std::string& id, int attempt, std::optional<double> progress = {},
                           std::optional<std::string> stage = {}) {
        return {id, attempt, progress, stage, tokens[id]};
    }
    db::CompleteResult complete(const std::string& id, int attempt, const std::string& worker,
                                double q, std::optional<std::string> token = {}) {
        db::Completion c;
        c.job_id = id;
        c.attempt = attempt;
        c.worker_id = worker;
        c.lease_token = token ? *token : tokens[id];
        c.result_json = "{\"metrics\":{\"qualified_pct\":" + std::to_string(q) + "}}";
        c.metrics = {{"qualified_pct", q}};
        auto r = store->complete_job(c, [] { return Result<std::string>(std::string("unused")); });
        EXPECT_TRUE(r.ok());
        return *r;
    }
};

TEST_F(StoreTest, MigratesOnceAndReopens) {
    EXPECT_EQ(store->schema_version(), 8);
    submit();
    store.reset();
    store = open();
    EXPECT_EQ(store->schema_version(), 8);
    auto page = store->list_jobs({});
    ASSERT_TRUE(page.ok());
    EXPECT_EQ(page->items.size(), 1u);
}

TEST_F(StoreTest, IdsAreUrlSafeSortableAndUnique) {
    std::vector<std::string> ids;
    for (int i = 0; i < 50; ++i)
        ids.push_back(submit().id);
    std::set<std::string> unique(ids.begin(), ids.end());
    EXPECT_EQ(unique.size(), ids.size());
    EXPECT_TRUE(std::is_sorted(ids.begin(), ids.end()));
    for (const auto& id : ids) {
        EXPECT_EQ(id.size(), 15u);
        EXPECT_EQ(id.find_first_not_of("j_0123456789abcdefghjkmnpqrstvwxyz"), std::string::npos)
            << id;
    }
}

TEST_F(StoreTest, IdempotencyKeyReturnsSameJobOrConflicts) {
    auto job = new_job("cell_wheel", 5.0);
    job.idempotency_key = "key-1";
    job.body_hash = "A";
    auto first = store->submit_job(job);
    ASSERT_TRUE(first.ok());
    EXPECT_TRUE(first->created);
    auto again = store->submit_job(job);
    ASSERT_TRUE(again.ok());
    EXPECT_FALSE(again->created);
    EXPECT_EQ(again->job.id, first->job.id);
    job.body_hash = "B";
    auto clash = store->submit_job(job);
    ASSERT_FALSE(clash.ok());
    EXPECT_EQ(clash.error().code, ErrorCode::conflict);
    ASSERT_EQ(clash.error().fields.size(), 1u);
    EXPECT_EQ(clash.error().fields[0].path, "/header/Idempotency-Key");
    EXPECT_EQ(store->list_jobs({})->items.size(), 1u); // the conflict changed nothing
}

TEST_F(StoreTest, CursorPaginationIsStableUnderInserts) {
    for (int i = 0; i < 7; ++i)
        submit();
    db::JobQuery q;
    q.limit = 3;
    std::vector<std::string> seen;
    auto page = store->list_jobs(q);
    ASSERT_TRUE(page.ok());
    for (auto& j : page->items)
        seen.push_back(j.id);
    for (int i = 0; i < 5; ++i)
        submit(); // newer jobs arrive while paging
    while (page->next_before_seq) {
        q.before_seq = page->next_before_seq;
        page = store->list_jobs(q);
        ASSERT_TRUE(page.ok());
        for (auto& j : page->items)
            seen.push_back(j.id);
    }
    EXPECT_EQ(seen.size(), 7u); // exactly the 7 that existed, newest first, none twice
    EXPECT_TRUE(std::is_sorted(seen.rbegin(), seen.rend()));
    EXPECT_EQ(std::set<std::string>(seen.begin(), seen.end()).size(), 7u);
}

TEST_F(StoreTest, ListFiltersByStateDeviceAndTag) {
    submit("cell_wheel");
    submit("finger_spoon");
    auto tagged = new_job("finger_spoon", 6.0, 0, {"night"});
    ASSERT_TRUE(store->submit_job(tagged).ok());
    db::JobQuery q;
    q.device = "finger_spoon";
    EXPECT_EQ(store->list_jobs(q)->items.size(), 2u);
    q.tag = "night";
    EXPECT_EQ(store->list_jobs(q)->items.size(), 1u);
    lease(1);
    db::JobQuery by_state;
    by_state.state = db::JobState::leased;
    EXPECT_EQ(store->list_jobs(by_state)->items.size(), 1u);
}

TEST_F(StoreTest, LeasesByPriorityThenAgeInBatches) {
    const auto low = submit("cell_wheel", 5, 0);
    const auto high = submit("cell_wheel", 5, 10);
    const auto low2 = submit("cell_wheel", 5, 0);
    auto got = lease(2);
    ASSERT_EQ(got.size(), 2u);
    EXPECT_EQ(got[0].id, high.id);
    EXPECT_EQ(got[1].id, low.id);
    EXPECT_EQ(got[0].attempt, 1);
    EXPECT_FALSE(got[0].document.empty());
    auto rest = lease(5);
    ASSERT_EQ(rest.size(), 1u);
    EXPECT_EQ(rest[0].id, low2.id);
    EXPECT_TRUE(lease(5).empty());
    db::LeaseRequest other;
    other.worker_id = "w9";
    other.fidelities = {"dem_coarse"};
    submit();
    EXPECT_TRUE(store->lease_jobs(other)->empty()); // it cannot run analytic jobs
}

TEST_F(StoreTest, HeartbeatRunsExtendsAndAnswersLost) {
    const auto job = submit();
    auto got = lease(1, "w1", 10000);
    ASSERT_EQ(got.size(), 1u);
    clock.advance(8000);
    auto hb = store->heartbeat("w1", {beat(job.id, 1, 0.5, std::string("filling"))}, 10000);
    ASSERT_TRUE(hb.ok());
    EXPECT_EQ((*hb)[0].action, db::HeartbeatAction::continue_running);
    auto rec = store->get_job(job.id);
    EXPECT_EQ(rec->state, db::JobState::running);
    EXPECT_DOUBLE_EQ(rec->progress, 0.5);
    EXPECT_EQ(rec->stage, "filling");
    clock.advance(8000); // 16 s after the lease, 8 s after the heartbeat: still held
    EXPECT_EQ(store->reap_expired_leases()->requeued, 0);
    auto wrong_attempt = store->heartbeat("w1", {beat(job.id, 2)}, 10000);
    EXPECT_EQ((*wrong_attempt)[0].action, db::HeartbeatAction::lost);
    auto wrong_worker = store->heartbeat("w2", {beat(job.id, 1)}, 10000);
    EXPECT_EQ((*wrong_worker)[0].action, db::HeartbeatAction::lost);
    auto wrong_token = store->heartbeat("w1", {{job.id, 1, {}, {}, "forged"}}, 10000);
    EXPECT_EQ((*wrong_token)[0].action, db::HeartbeatAction::lost);
}

TEST_F(StoreTest, LapsedLeaseRequeuesThenFailsAfterMaxAttempts) {
    const auto job = submit(); // max_attempts 3
    for (int attempt = 1; attempt <= 3; ++attempt) {
        const std::string worker = attempt == 1 ? "w1" : attempt == 2 ? "w2" : "w3";
        auto got = lease(1, worker, 1000);
        ASSERT_EQ(got.size(), 1u) << attempt;
        EXPECT_EQ(got[0].attempt, attempt);
        clock.advance(1001);
        auto reaped = store->reap_expired_leases();
        ASSERT_TRUE(reaped.ok());
        EXPECT_EQ(reaped->requeued + reaped->failed, 1);
    }
    auto rec = store->get_job(job.id);
    EXPECT_EQ(rec->state, db::JobState::failed);
    EXPECT_EQ(rec->attempts, 3);
    ASSERT_TRUE(rec->error_json.has_value());
    EXPECT_NE(rec->error_json->find("lease_expired"), std::string::npos);
    EXPECT_EQ(store->lease_expiries_total(), 3u);
    // A heartbeat from the worker that lost it is told so.
    EXPECT_EQ((*store->heartbeat("w3", {beat(job.id, 3)}, 1000))[0].action,
              db::HeartbeatAction::lost);
}

// Fencing (issue 9): once a lapsed lease went to another worker, only the new lease may record
// a result; the rightful worker's retry gets its original success; nobody completes a job
// that was never leased to them.
TEST_F(StoreTest, LapsedLeaseIsFencedAndTheRightfulRetryIsReplayed) {
    const auto job = submit();
    const auto first = lease(1, "slow", 1000);
    ASSERT_EQ(first.size(), 1u);
    clock.advance(1500);
    auto second = lease(1, "fast", 1000); // the lapsed lease went to another worker
    ASSERT_EQ(second.size(), 1u);
    EXPECT_EQ(second[0].attempt, 2);
    EXPECT_NE(second[0].lease_token, first[0].lease_token);
    EXPECT_EQ(second[0].lease_token.size(), 32u);
    // The first worker finishes first after all: fenced off.
    auto a = complete(job.id, 1, "slow", 91.0, first[0].lease_token);
    EXPECT_EQ(a.outcome, db::CompleteOutcome::stale_lease);
    EXPECT_EQ(store->get_job(job.id)->state, db::JobState::leased);
    auto b = complete(job.id, 2, "fast", 42.0);
    EXPECT_EQ(b.outcome, db::CompleteOutcome::recorded);
    auto retry = complete(job.id, 2, "fast", 42.0);
    EXPECT_EQ(retry.outcome, db::CompleteOutcome::replayed);
    auto late = complete(job.id, 1, "slow", 91.0, first[0].lease_token);
    EXPECT_EQ(late.outcome, db::CompleteOutcome::already_completed);
    auto result = store->get_result(job.id);
    ASSERT_TRUE(result.ok());
    EXPECT_NE(result->find("42"), std::string::npos); // exactly the current lease's result
    EXPECT_EQ(store->get_job(job.id)->state, db::JobState::succeeded);
    EXPECT_EQ((*store->heartbeat("fast", {beat(job.id, 2)}, 1000))[0].action,
              db::HeartbeatAction::lost);
}

TEST_F(StoreTest, NeverLeasedOrForgedTokenCannotComplete) {
    const auto queued = submit();
    EXPECT_EQ(complete(queued.id, 77, "nobody", 50.0, std::string(32, '0')).outcome,
              db::CompleteOutcome::stale_lease);
    EXPECT_EQ(complete(queued.id, 1, "nobody", 50.0, std::string()).outcome,
              db::CompleteOutcome::stale_lease);
    EXPECT_EQ(store->get_job(queued.id)->state, db::JobState::queued);
    lease(1);
    EXPECT_EQ(complete(queued.id, 1, "w1", 50.0, std::string("forged")).outcome,
              db::CompleteOutcome::stale_lease);
    EXPECT_EQ(complete(queued.id, 1, "w1", 50.0).outcome, db::CompleteOutcome::recorded);
}

TEST_F(StoreTest, FailedPublishRollsCompletionBack) {
    const auto job = submit();
    lease(1);
    db::Completion c;
    c.job_id = job.id;
    c.attempt = 1;
    c.worker_id = "w1";
    c.lease_token = tokens[job.id];
    c.result_json = "{}";
    c.trace_size = 10;
    auto r = store->complete_job(c, [] {
        return Result<std::string>(Error{ErrorCode::io_error, "disk full", {}});
    });
    ASSERT_FALSE(r.ok());
    EXPECT_EQ(store->get_job(job.id)->state, db::JobState::leased);
    EXPECT_FALSE(store->get_result(job.id).ok());
}

TEST_F(StoreTest, RetryableFailureBacksOffNonRetryableFailsAtOnce) {
    const auto job = submit();
    lease(1);
    db::Failure f{job.id, 1,
                  "w1",   "{\"code\":\"io_error\",\"message\":\"flaky\",\"errors\":[]}",
                  true,   tokens[job.id]};
    auto r = store->fail_job(f);
    ASSERT_TRUE(r.ok());
    EXPECT_EQ(r->state, db::JobState::queued);
    EXPECT_TRUE(lease(1).empty()); // backoff: 1 s after attempt 1
    clock.advance(1001);
    auto again = lease(1);
    ASSERT_EQ(again.size(), 1u);
    EXPECT_EQ(again[0].attempt, 2);
    // A stale report (attempt 1) changes nothing.
    auto stale = store->fail_job(f);
    ASSERT_FALSE(stale.ok());
    EXPECT_EQ(stale.error().code, ErrorCode::conflict);
    db::Failure forged{job.id, 2, "w1", "{}", false, "forged"};
    EXPECT_EQ(store->fail_job(forged).error().code, ErrorCode::conflict);
    db::Failure fatal{
        job.id, 2,
        "w1",   "{\"code\":\"simulation_diverged\",\"message\":\"NaN\",\"errors\":[]}",
        false,  tokens[job.id]};
    auto done = store->fail_job(fatal);
    ASSERT_TRUE(done.ok());
    EXPECT_EQ(done->state, db::JobState::failed);
    EXPECT_NE(done->error_json->find("simulation_diverged"), std::string::npos);
}

TEST_F(StoreTest, CancelQueuedAtOnceRunningAtNextHeartbeat) {
    const auto queued = submit();
    auto c = store->cancel_job(queued.id);
    ASSERT_TRUE(c.ok());
    EXPECT_EQ(c->state, db::JobState::cancelled);
    EXPECT_EQ(store->cancel_job(queued.id).error().code, ErrorCode::conflict);
    const auto running = submit();
    lease(1);
    auto flagged = store->cancel_job(running.id);
    ASSERT_TRUE(flagged.ok());
    EXPECT_EQ(flagged->state, db::JobState::leased);
    EXPECT_TRUE(flagged->cancel_requested);
    auto hb = store->heartbeat("w1", {beat(running.id, 1, 0.3)}, 10000);
    EXPECT_EQ((*hb)[0].action, db::HeartbeatAction::cancel);
    EXPECT_EQ(store->get_job(running.id)->state, db::JobState::cancelled);
    EXPECT_EQ(complete(running.id, 1, "w1", 50).outcome, db::CompleteOutcome::not_active);
    EXPECT_EQ(store->cancel_job("j_nope").error().code, ErrorCode::not_found);
}

TEST_F(StoreTest, ResultsQueryFiltersSortsAndPages) {
    // Five jobs at speeds 4..8 km/h with qualified 80..96.
    std::vector<std::string> ids;
    for (int i = 0; i < 5; ++i)
        ids.push_back(submit("cell_wheel", 4.0 + i).id);
    auto leased = lease(5);
    ASSERT_EQ(leased.size(), 5u);
    for (int i = 0; i < 5; ++i) {
        clock.advance(10);
        complete(ids[static_cast<size_t>(i)], 1, "w1", 80.0 + 4.0 * i);
    }
    db::ResultsQuery q;
    q.metric_filters.push_back({"qualified_pct", db::CompareOp::gt, 85.0});
    q.scene_filters.push_back({"$.scene.operating.planter_speed_kmh", db::CompareOp::gte, 6.0});
    auto page = store->query_results(q);
    ASSERT_TRUE(page.ok()) << page.error().message;
    ASSERT_EQ(page->items.size(), 3u);        // speeds 6, 7, 8 with qualified 88, 92, 96
    EXPECT_EQ(page->items[0].job_id, ids[4]); // newest first by default
    EXPECT_NE(page->items[0].scene_json.find("planter_speed_kmh"), std::string::npos);
    EXPECT_NE(page->items[0].metrics_json.find("96"), std::string::npos);

    db::ResultsQuery sorted;
    sorted.sort = {db::ResultsSort::Kind::metric, "qualified_pct", false};
    sorted.limit = 2;
    std::vector<std::string> order;
    for (;;) {
        auto p = store->query_results(sorted);
        ASSERT_TRUE(p.ok());
        for (auto& r : p->items)
            order.push_back(r.job_id);
        if (!p->next)
            break;
        sorted.after = p->next;
    }
    EXPECT_EQ(order, ids); // ascending qualified == submission order here
}

TEST_F(StoreTest, CountsByState) {
    submit();
    submit();
    lease(1);
    auto counts = store->count_by_state();
    ASSERT_TRUE(counts.ok());
    EXPECT_EQ((*counts)[static_cast<size_t>(db::JobState::queued)].second, 1);
    EXPECT_EQ((*counts)[static_cast<size_t>(db::JobState::leased)].second, 1);
    EXPECT_EQ((*counts)[static_cast<size_t>(db::JobState::failed)].second, 0);
}

// Every job group replays its first creation under a reused Idempotency-Key (same id, no new
// jobs) and refuses the key with another body, whatever its kind.
TEST_F(StoreTest, GroupsReplayOrRefuseAReusedIdempotencyKey) {
    bool created = false;
    auto jobs = [] { return std::vector<db::NewJob>{new_job("finger_spoon", 5.0, 0)}; };
    const std::vector<std::string> one_spec = {"{}"};

    db::NewSweep sweep{std::nullopt, "{}", "{}", "{\"runs\": []}", "sweep-key", "hash-a", {}};
    auto s1 = store->create_sweep(sweep, jobs(), created);
    ASSERT_TRUE(s1.ok() && created) << (s1.ok() ? "" : s1.error().message);
    auto s2 = store->create_sweep(sweep, jobs(), created);
    ASSERT_TRUE(s2.ok());
    EXPECT_FALSE(created);
    EXPECT_EQ(s2->id, s1->id);
    sweep.body_hash = "hash-b";
    auto s3 = store->create_sweep(sweep, jobs(), created);
    ASSERT_FALSE(s3.ok());
    EXPECT_EQ(s3.error().code, ErrorCode::conflict);

    db::NewTradeStudy study{std::nullopt, "{}", "study-key", "hash-a"};
    auto t1 = store->create_trade_study(study, jobs(), one_spec, created);
    ASSERT_TRUE(t1.ok() && created) << (t1.ok() ? "" : t1.error().message);
    auto t2 = store->create_trade_study(study, jobs(), one_spec, created);
    ASSERT_TRUE(t2.ok());
    EXPECT_FALSE(created);
    EXPECT_EQ(t2->id, t1->id);
    study.body_hash = "hash-b";
    auto t3 = store->create_trade_study(study, jobs(), one_spec, created);
    ASSERT_FALSE(t3.ok());
    EXPECT_EQ(t3.error().code, ErrorCode::conflict);

    db::NewCalibration cal{std::nullopt, "finger_spoon", "{}", "cal-key", "hash-a"};
    auto c1 = store->create_calibration(cal, jobs(), one_spec, created);
    ASSERT_TRUE(c1.ok() && created) << (c1.ok() ? "" : c1.error().message);
    auto c2 = store->create_calibration(cal, jobs(), one_spec, created);
    ASSERT_TRUE(c2.ok());
    EXPECT_FALSE(created);
    EXPECT_EQ(c2->id, c1->id);
    EXPECT_EQ(c2->version, 1);
    cal.body_hash = "hash-b";
    auto c3 = store->create_calibration(cal, jobs(), one_spec, created);
    ASSERT_FALSE(c3.ok());
    EXPECT_EQ(c3.error().code, ErrorCode::conflict);

    // One job per group, never one per retry.
    auto counts = store->count_by_state();
    ASSERT_TRUE(counts.ok());
    std::int64_t total = 0;
    for (const auto& [state, n] : *counts)
        total += n;
    EXPECT_EQ(total, 3);
}

} // namespace

// The job-end hooks' test in one call: a job names the group it was the last unfinished job of
// (a sweep only once all its design runs ended), its study and its calibration while those are
// unsettled, and nothing for a job of no group.
TEST_F(StoreTest, GroupsToSettleNameWhatEachEndedJobFinishes) {
    bool created = false;
    auto one = [] { return std::vector<db::NewJob>{new_job("finger_spoon", 5.0, 0)}; };
    const std::vector<std::string> one_spec = {"{}"};
    db::NewSweep sweep{std::nullopt, "{}", "{}", "{\"runs\": []}", std::nullopt, "h", {}};
    auto s = store->create_sweep(
        sweep, {new_job("finger_spoon", 5.0, 0), new_job("finger_spoon", 6.0, 0)}, created);
    ASSERT_TRUE(s.ok()) << s.error().message;
    auto t = store->create_trade_study({std::nullopt, "{}", std::nullopt, "h"}, one(), one_spec,
                                       created);
    ASSERT_TRUE(t.ok()) << t.error().message;
    auto c = store->create_calibration({std::nullopt, "finger_spoon", "{}", std::nullopt, "h"},
                                       one(), one_spec, created);
    ASSERT_TRUE(c.ok()) << c.error().message;
    const db::JobRecord lone = submit();

    auto leased = lease(5);
    ASSERT_EQ(leased.size(), 5u);
    std::vector<std::string> ids;
    for (const auto& j : leased)
        ids.push_back(j.id);
    // Before any ended: the study and calibration are unsettled, the sweep has runs left.
    auto before = store->groups_to_settle(ids);
    ASSERT_TRUE(before.ok()) << before.error().message;
    ASSERT_EQ(before->size(), 5u);
    int studies_before = 0, calibrations_before = 0;
    for (const auto& g : *before) {
        EXPECT_FALSE(g.sweep_id);
        studies_before += g.trade_study_id == t->id;
        calibrations_before += g.calibration_id == c->id;
    }
    EXPECT_EQ(studies_before, 1);
    EXPECT_EQ(calibrations_before, 1);

    std::map<std::string, db::GroupsToSettle> first_end;
    for (const auto& j : leased) {
        EXPECT_EQ(complete(j.id, 1, "w1", 50.0).outcome, db::CompleteOutcome::recorded);
        auto g = store->groups_to_settle({j.id});
        ASSERT_TRUE(g.ok()) << g.error().message;
        first_end[j.id] = g->at(0);
    }
    int sweep_ends = 0, study_ends = 0, calibration_ends = 0, none = 0;
    for (const auto& [id, g] : first_end) {
        sweep_ends += g.sweep_id == s->id;
        study_ends += g.trade_study_id == t->id;
        calibration_ends += g.calibration_id == c->id;
        none += !g.sweep_id && !g.trade_study_id && !g.calibration_id;
        EXPECT_FALSE(g.sweep_id && *g.sweep_id != s->id);
    }
    // Only the sweep's second run to end finishes it; the first left a run unfinished.
    EXPECT_EQ(sweep_ends, 1);
    EXPECT_EQ(study_ends, 1);
    EXPECT_EQ(calibration_ends, 1);
    EXPECT_EQ(none, 2); // the lone job and the sweep's first run to end
    EXPECT_FALSE(first_end.at(lone.id).sweep_id || first_end.at(lone.id).trade_study_id ||
                 first_end.at(lone.id).calibration_id);

    // Asked together once all ended, both sweep runs name it, in the order asked.
    auto all = store->groups_to_settle(ids);
    ASSERT_TRUE(all.ok());
    int naming_sweep = 0;
    for (std::size_t i = 0; i < ids.size(); ++i)
        naming_sweep += (*all)[i].sweep_id == s->id;
    EXPECT_EQ(naming_sweep, 2);
    auto unknown = store->groups_to_settle({"j_0000000000000"});
    ASSERT_TRUE(unknown.ok());
    EXPECT_FALSE(unknown->at(0).sweep_id || unknown->at(0).trade_study_id ||
                 unknown->at(0).calibration_id);
}
