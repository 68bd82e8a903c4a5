// Whole-meter DEM jobs of the finger-spoon and pickup-finger meters through runner::run_job.
//
// Finger spoon, dem_coarse: refused (unsupported). The spoon's filling slot is sized to a maize
// seed's thickness (6 mm between the cup's ends and the opened finger, 9.6 mm at the cup's deepest
// point; round large 11.03 x 10.45 x 5.43 mm enters edge-on), the volume-equivalent sphere
// (8.554 mm) only fits through the spoon's open top, which faces along the horizontal axis: a
// whole-meter run with it filled no spoon in 3 s (the spoons paddled the seed mass up to the
// brush). A zero fill rate from that would be a silent wrong number.
//
// Pickup finger, dem_coarse (whole tubers, 20 spacings, 1 replicate): the tubers fill the open
// clamps in the seed box, the splints close on them, the clearing strokes and the guard act, the
// clamps carry them over the top and drop them into the outlet: >= 20 counted releases, tubers
// conserved, finite indices, the same run twice at 2 threads gives identical events.
#include "sowsim/runner/runner.hpp"
#include "sowsim/scene/job.hpp"

#include <gtest/gtest.h>
#include <omp.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <string>

namespace {

std::string job(const std::string& device, const std::string& fidelity, int spacings) {
    return R"({"fidelity": ")" + fidelity + R"(", "seed": 7, "replicates": 1,
        "scene": {"device": ")" +
           device + R"(", "sample": {"spacings_per_replicate": )" + std::to_string(spacings) +
           "}}}";
}

sowsim::Result<sowsim::runner::JobOutput> run(const std::string& doc) {
    auto spec = sowsim::scene::parse_job_document(doc);
    if (!spec.ok())
        return spec.take_error();
    sowsim::runner::NullControl control;
    return sowsim::runner::run_job(spec.value(), control);
}

} // namespace

TEST(DemSpoonJobs, FingerSpoonCoarseIsRefusedNamingTheFillingSlot) {
    const auto t0 = std::chrono::steady_clock::now();
    auto out = run(job("finger_spoon", "dem_coarse", 20));
    const double wall =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    ASSERT_FALSE(out.ok()) << "the one-sphere finger-spoon job ran";
    EXPECT_EQ(out.error().code, sowsim::ErrorCode::unsupported) << out.error().message;
    const std::string& m = out.error().message;
    EXPECT_NE(m.find("filling slot"), std::string::npos) << m;
    EXPECT_NE(m.find("6 mm wide"), std::string::npos) << m;
    EXPECT_NE(m.find("8.554 mm"), std::string::npos) << m;
    EXPECT_NE(m.find("dem_fine"), std::string::npos) << m;
    EXPECT_LT(wall, 5.0); // refused before any simulation
}

TEST(DemSpoonJobs, PickupFingerCoarseFillsClampsCarriesAndDropsTubers) {
    omp_set_num_threads(2);
    const std::string doc = job("pickup_finger", "dem_coarse", 20);
    const auto t0 = std::chrono::steady_clock::now();
    auto a_r = run(doc);
    const double wall =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    ASSERT_TRUE(a_r.ok()) << a_r.error().message;
    const auto& a = a_r.value();
    ASSERT_EQ(a.replicate_results.size(), 1u);
    const auto& rep = a.replicate_results[0];
    ASSERT_TRUE(rep.dem.has_value());
    const auto& d = *rep.dem;
    int singles = 0, extras = 0, empty = 0;
    for (const auto& r : d.readings) {
        singles += r.seeds == 1 ? 1 : 0;
        extras += r.seeds > 1 ? 1 : 0;
        empty += r.seeds == 0 ? 1 : 0;
    }
    std::printf("pickup finger dem_coarse: inserted %lld released %lld (counted %lld) removed %lld "
                "in box %lld, %.3f s simulated, %lld steps, dt %.3g s (%.3g T_R), %.2f s wall, "
                "%.2f s cpu; clamps read %zu: %d single, %d multiple, %d empty\n",
                static_cast<long long>(d.seeds_inserted), static_cast<long long>(d.seeds_released),
                static_cast<long long>(d.seeds_released_counted),
                static_cast<long long>(d.seeds_removed),
                static_cast<long long>(d.seeds_in_box_at_end), d.simulated_s,
                static_cast<long long>(d.steps), d.dt_s, d.dt_s / d.rayleigh_time_s, wall, d.cpu_s,
                d.readings.size(), singles, extras, empty);
    for (const auto& m : a.metrics)
        std::printf("  metric %s = %g\n", m.name.c_str(), m.stats.mean);
    EXPECT_GE(d.seeds_released_counted, 20);
    EXPECT_EQ(d.seeds_inserted, d.seeds_in_box_at_end + d.seeds_released + d.seeds_removed);
    EXPECT_GT(singles, 0); // a clamp closed on one tuber and carried it to the readout
    EXPECT_EQ(rep.output.spacings_m.size(), 20u);
    EXPECT_FALSE(rep.output.fill_counts.empty());
    const auto& s = rep.output.indices;
    EXPECT_TRUE(std::isfinite(s.qualified_pct) && std::isfinite(s.multiple_pct) &&
                std::isfinite(s.miss_pct) && std::isfinite(s.cv_all_pct));
    EXPECT_NEAR(s.qualified_pct + s.multiple_pct + s.miss_pct, 100.0, 1e-9);
    EXPECT_LT(wall, 60.0);

    // The same job again at the same thread count: the same run, step for step.
    auto b_r = run(doc);
    ASSERT_TRUE(b_r.ok()) << b_r.error().message;
    const auto& e = *b_r.value().replicate_results.at(0).dem;
    EXPECT_EQ(e.steps, d.steps);
    EXPECT_EQ(e.seeds_inserted, d.seeds_inserted);
    ASSERT_EQ(e.events.size(), d.events.size());
    for (std::size_t i = 0; i < d.events.size(); ++i) {
        EXPECT_EQ(e.events[i].time_s, d.events[i].time_s);
        EXPECT_EQ(e.events[i].position_m, d.events[i].position_m);
        EXPECT_EQ(e.events[i].velocity_m_s, d.events[i].velocity_m_s);
    }
    EXPECT_EQ(b_r.value().replicate_results[0].output.spacings_m, rep.output.spacings_m);
}
