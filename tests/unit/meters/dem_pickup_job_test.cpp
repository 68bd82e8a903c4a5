// The pickup-finger potato meter at dem_coarse through runner::run_job (whole tubers, 20 spacings,
// 1 replicate, 2 threads): the tubers fill the open clamps in the seed box, the splints close on
// them, the clearing strokes tilt the splints, the clamps carry them over the top and drop them
// into the outlet: >= 20 counted releases, tubers conserved, finite indices, the same run twice
// gives identical events. The tilt's shedding is tested on a two-tuber rig
// (pickup_finger_geometry_test); in the whole meter it does not yet lower the multiples
// measurably (seeds 1-3, 50 spacings), so no fill-quality bound is asserted here.
#include "sowsim/meters/meter_run.hpp"
#include "sowsim/runner/runner.hpp"
#include "sowsim/scene/job.hpp"

#include <gtest/gtest.h>
#include <omp.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

namespace {

std::string pickup_job(int spacings, const std::string& extra = "") {
    return R"({"fidelity": "dem_coarse", "seed": 7, "replicates": 1)" + extra +
           R"(, "scene": {"device": "pickup_finger", "sample": {"spacings_per_replicate": )" +
           std::to_string(spacings) + "}}}";
}

sowsim::Result<sowsim::runner::JobOutput> run(const std::string& doc) {
    auto spec = sowsim::scene::parse_job_document(doc);
    if (!spec.ok())
        return spec.take_error();
    sowsim::runner::NullControl control;
    return sowsim::runner::run_job(spec.value(), control);
}

} // namespace

TEST(DemPickupJob, CoarseFillsClampsCarriesAndDropsTubers) {
    omp_set_num_threads(2);
    const std::string doc = pickup_job(20);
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
    int counted = 0, singles = 0, doubles = 0, more = 0, empty = 0;
    for (const auto& r : d.readings) {
        if (!r.counted)
            continue;
        ++counted;
        singles += r.seeds == 1 ? 1 : 0;
        doubles += r.seeds == 2 ? 1 : 0;
        more += r.seeds > 2 ? 1 : 0;
        empty += r.seeds == 0 ? 1 : 0;
    }
    std::printf("pickup finger dem_coarse: inserted %lld released %lld (counted %lld) removed %lld "
                "(crushed %lld) in box %lld, %.3f s simulated, %lld steps, %.2f s wall, %.2f s "
                "cpu; counted read-outs %d: %d empty, %d single, %d double, %d more\n",
                static_cast<long long>(d.seeds_inserted), static_cast<long long>(d.seeds_released),
                static_cast<long long>(d.seeds_released_counted),
                static_cast<long long>(d.seeds_removed), static_cast<long long>(d.seeds_crushed),
                static_cast<long long>(d.seeds_in_box_at_end), d.simulated_s,
                static_cast<long long>(d.steps), wall, d.cpu_s, counted, empty, singles, doubles,
                more);
    EXPECT_GE(d.seeds_released_counted, 20);
    EXPECT_EQ(d.seeds_inserted, d.seeds_in_box_at_end + d.seeds_released + d.seeds_removed);
    EXPECT_GT(singles, 0);
    EXPECT_EQ(rep.output.spacings_m.size(), 20u);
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

// dem_coarse's softening rule (runner/dem_level.cpp): a whole tuber (G 2 MPa, 52 g) struck at the
// time step's highest impact speed must peak under 0.2 r, which needs about x 0.48 of its G. At the
// level's floor x 0.05 tubers run into each other past the 0.25 r overlap guard: over these 20
// spacings the job fails on the guard once a fourth tuber would be taken out as crushed (with the
// clearing tilt; 3 crushed and a finished job before it), at the rule's scale at most one is. The
// rule and both of its figures are stated in level_settings.
TEST(DemPickupJob, CoarseSofteningRuleKeepsTubersOffTheOverlapGuard) {
    omp_set_num_threads(2);
    auto ruled = run(pickup_job(20));
    ASSERT_TRUE(ruled.ok()) << ruled.error().message;
    double scale = 0.0;
    std::string rule;
    for (const auto& s : ruled.value().level_settings) {
        if (s.name == "shear_modulus_scale")
            scale = std::atof(s.text.c_str());
        if (s.name == "shear_modulus_scale_rule")
            rule = s.text;
    }
    std::printf("rule: %s\n", rule.c_str());
    EXPECT_GT(scale, 0.3);
    EXPECT_LE(scale, 1.0);
    EXPECT_NE(rule.find("held"), std::string::npos) << rule;
    EXPECT_NE(rule.find("struck"), std::string::npos) << rule;
    EXPECT_NE(rule.find("splint_"), std::string::npos) << "names the sprung part: " << rule;

    const long long crushed_ruled = ruled.value().replicate_results.at(0).dem->seeds_crushed;
    auto floor = run(pickup_job(20, R"(, "dem": {"shear_modulus_scale": 0.05})"));
    // At the floor the tubers either fail the job on the overlap guard (named) or at least two
    // are taken out as crushed.
    const long long crushed_floor =
        floor.ok() ? floor.value().replicate_results.at(0).dem->seeds_crushed : -1;
    std::printf("crushed: %lld at x %g; at x 0.05 %s\n", crushed_ruled, scale,
                floor.ok() ? ("finished, " + std::to_string(crushed_floor) + " crushed").c_str()
                           : floor.error().message.c_str());
    if (floor.ok()) {
        EXPECT_GE(crushed_floor, 2);
        EXPECT_LT(crushed_ruled, crushed_floor);
    } else {
        EXPECT_NE(floor.error().message.find("overlap"), std::string::npos)
            << floor.error().message;
        EXPECT_LE(crushed_ruled, 1);
    }
}
