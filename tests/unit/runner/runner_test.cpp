// run_job: replicates, random streams, progress, cancellation, statistics and histogram.
#include "runner_support.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <ctime>
#include <numeric>

namespace {
// CPU time of this thread: the build machine is shared, wall time measures the neighbours.
double thread_cpu_s() {
    timespec t{};
    clock_gettime(CLOCK_THREAD_CPUTIME_ID, &t);
    return static_cast<double>(t.tv_sec) + 1e-9 * static_cast<double>(t.tv_nsec);
}
} // namespace

using namespace runner_test;
using sowsim::runner::JobOutput;
using sowsim::runner::RunControl;

TEST(RunJob, EveryExampleRunsInMilliseconds) {
    for (const char* ex : k_examples) {
        const auto spec = parse(example(ex));
        run(spec); // warm
        constexpr int n = 50;
        const auto t0 = std::chrono::steady_clock::now();
        const double c0 = thread_cpu_s();
        for (int i = 0; i < n; ++i)
            run(spec);
        const double cpu_ms = 1e3 * (thread_cpu_s() - c0) / n;
        const double wall_ms =
            std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0)
                .count() /
            n;
        const JobOutput out = run(spec);
        std::printf("run_job(%s): %.3f ms CPU (%.3f ms wall), %d replicates x %zu spacings\n", ex,
                    cpu_ms, wall_ms, out.replicates,
                    out.replicate_results[0].output.spacings_m.size());
        EXPECT_LT(cpu_ms, 10.0) << ex;
        ASSERT_EQ(out.replicate_results.size(), static_cast<std::size_t>(spec.replicates));
        // At least the sample asked for; compensation scenes with induced misses run until every
        // blocked cell has passed, which can be more.
        for (const auto& rep : out.replicate_results)
            EXPECT_GE(static_cast<int>(rep.output.spacings_m.size()),
                      spec.scene.analytic.sample.spacings_per_replicate)
                << ex;
    }
}

TEST(RunJob, ReplicateStreamsDependOnSeedAndReplicateOnly) {
    auto three = parse(example("finger_spoon_maize"));
    three.replicates = 3;
    auto five = three;
    five.replicates = 5;
    const JobOutput a = run(three), b = run(five), c = run(three);
    for (int r = 0; r < 3; ++r) {
        EXPECT_EQ(a.replicate_results[r].output.spacings_m,
                  b.replicate_results[r].output.spacings_m);
        EXPECT_EQ(a.replicate_results[r].output.spacings_m,
                  c.replicate_results[r].output.spacings_m);
    }
    EXPECT_NE(a.replicate_results[0].output.spacings_m, a.replicate_results[1].output.spacings_m);
    auto other = three;
    other.seed += 1;
    EXPECT_NE(run(other).replicate_results[0].output.spacings_m,
              a.replicate_results[0].output.spacings_m);
}

namespace {
class Recorder final : public RunControl {
public:
    explicit Recorder(int cancel_after = -1) : cancel_after_(cancel_after) {}
    void progress(double fraction, std::string_view stage) override {
        fractions.push_back(fraction);
        stages.emplace_back(stage);
    }
    bool cancelled() const override {
        return cancel_after_ >= 0 && static_cast<int>(fractions.size()) > cancel_after_;
    }
    std::vector<double> fractions;
    std::vector<std::string> stages;

private:
    int cancel_after_;
};
} // namespace

TEST(RunJob, ProgressPerReplicateAndCancel) {
    auto spec = parse(example("pickup_finger_potato"));
    spec.replicates = 4;
    Recorder rec;
    auto out = sowsim::runner::run_job(spec, rec);
    ASSERT_TRUE(out.ok());
    // kinematics (0), one per replicate, done (1).
    ASSERT_EQ(rec.fractions.size(), 6u);
    EXPECT_DOUBLE_EQ(rec.fractions.front(), 0.0);
    EXPECT_DOUBLE_EQ(rec.fractions[2], 0.5);
    EXPECT_EQ(rec.stages[2], "replicate 2/4");
    EXPECT_DOUBLE_EQ(rec.fractions.back(), 1.0);
    EXPECT_TRUE(std::is_sorted(rec.fractions.begin(), rec.fractions.end()));

    Recorder cancel(1); // cancels once the first replicate has reported
    auto stopped = sowsim::runner::run_job(spec, cancel);
    ASSERT_FALSE(stopped.ok());
    EXPECT_EQ(stopped.error().code, sowsim::ErrorCode::cancelled);
    EXPECT_EQ(cancel.fractions.size(), 2u);
}

TEST(RunJob, StatisticsOverReplicates) {
    const JobOutput out = run(parse(example("cell_wheel_ginseng")));
    ASSERT_EQ(out.replicates, 3);
    const auto* q = metric(out, "qualified_pct");
    ASSERT_NE(q, nullptr);
    ASSERT_EQ(q->per_replicate.size(), 3u);
    for (std::size_t r = 0; r < 3; ++r)
        EXPECT_DOUBLE_EQ(q->per_replicate[r],
                         out.replicate_results[r].output.indices.qualified_pct);
    const double mean = std::accumulate(q->per_replicate.begin(), q->per_replicate.end(), 0.0) / 3;
    double ss = 0;
    for (double v : q->per_replicate)
        ss += (v - mean) * (v - mean);
    const double sd = std::sqrt(ss / 2);
    EXPECT_NEAR(q->stats.mean, mean, 1e-12);
    EXPECT_NEAR(q->stats.sd, sd, 1e-12);
    // 95 % interval by Student t with 2 degrees of freedom: t = 4.302653, clipped to the share's
    // possible 0..100 % (here the upper end reaches past 100).
    const double half = 4.302653 * sd / std::sqrt(3.0);
    EXPECT_NEAR(q->stats.ci95_high, std::min(mean + half, 100.0), 1e-5);
    EXPECT_NEAR(q->stats.ci95_low, std::max(mean - half, 0.0), 1e-5);
    // The runner's cached quantile gives what metrics::summarize gives (before the clip).
    const auto ref = sowsim::metrics::summarize(q->per_replicate);
    EXPECT_NEAR(q->stats.ci95_low, std::max(ref.ci95_low, 0.0), 1e-9);
    EXPECT_NEAR(q->stats.ci95_high, std::min(ref.ci95_high, 100.0), 1e-9);
    EXPECT_NEAR(q->stats.sd, ref.sd, 1e-12);
    // A + D + M = 100 in every replicate, so also in the mean.
    EXPECT_NEAR(metric(out, "qualified_pct")->stats.mean + metric(out, "multiple_pct")->stats.mean +
                    metric(out, "miss_pct")->stats.mean,
                100.0, 1e-9);
    EXPECT_NEAR(out.theoretical_spacing_m, 0.04, 1e-12);
}

TEST(RunJob, HistogramAgreesWithTheIndices) {
    const JobOutput out = run(parse(example("horizontal_disc_maize_self")));
    const auto& h = out.spacing_histogram;
    ASSERT_EQ(h.bin_edges_m.size(), 41u);
    ASSERT_EQ(h.counts.size(), 40u);
    EXPECT_NEAR(h.bin_edges_m[40], 4 * out.theoretical_spacing_m, 1e-12);
    std::int64_t multiple = 0, qualified = 0, miss = 0, all = 0;
    for (std::size_t i = 0; i < 40; ++i) {
        all += h.counts[i];
        (i < 5 ? multiple : i < 15 ? qualified : miss) += h.counts[i];
    }
    std::int64_t n = 0, nm = 0, nq = 0, nx = 0;
    for (const auto& rep : out.replicate_results) {
        n += rep.output.indices.n_spacings;
        nm += rep.output.indices.n_multiple;
        nq += rep.output.indices.n_qualified;
        nx += rep.output.indices.n_miss;
    }
    EXPECT_EQ(all, n);
    EXPECT_EQ(multiple, nm);
    EXPECT_EQ(qualified, nq);
    EXPECT_EQ(miss, nx);
}

TEST(RunJob, CompensationTotals) {
    const JobOutput out = run(parse(example("horizontal_disc_maize_auxiliary")));
    ASSERT_TRUE(out.compensation.enabled);
    EXPECT_EQ(out.compensation.mode, sowsim::analytic::CompensationMode::auxiliary);
    std::int64_t attempted = 0, qualified = 0;
    for (const auto& rep : out.replicate_results) {
        attempted += rep.output.compensation.reseeds_attempted;
        qualified += rep.output.compensation.reseeds_qualified;
    }
    EXPECT_EQ(out.compensation.reseeds_attempted, attempted);
    EXPECT_GT(attempted, 0);
    EXPECT_NEAR(out.compensation.reseed_qualified_pct,
                100.0 * static_cast<double>(qualified) / static_cast<double>(attempted), 1e-9);
    EXPECT_NE(metric(out, "reseed_qualified_pct"), nullptr);
    EXPECT_FALSE(run(parse(example("cell_wheel_ginseng"))).compensation.enabled);
}
