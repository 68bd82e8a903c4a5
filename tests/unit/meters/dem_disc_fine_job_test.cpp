// The horizontal disc at dem_fine through runner::run_job (label slow, left out of the default
// run: 206-365 s each at the last CI on the shared 2-core machine; the bounded unit variant is
// DemDiscJob.FineRepeatsBitIdentically in dem_disc_job_test.cpp): 20 spacings at 5 km/h, 20 cm
// and at the study's fastest 7 km/h, 15 cm with multi-sphere clumps (the count following each
// drawn shape), cells sized for the clump on edge and the level's softened G; it fills and
// releases at least 20 seeds and conserves them (240 and 161 s CPU). Self-compensation coupled to
// the dem_fine run at 7 km/h, 15 cm reads its misses from the DEM cells.
#include "job_support.hpp"

#include "sowsim/runner/runner.hpp"
#include "sowsim/scene/job.hpp"

#include <gtest/gtest.h>
#include <omp.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numbers>
#include <string>
#include <vector>

namespace {

constexpr double kPi = std::numbers::pi;

std::string disc_job(const std::string& fidelity, int spacings, double kmh, double spacing_m) {
    return R"({"fidelity": ")" + fidelity + R"(", "seed": 7, "replicates": 1,
               "scene": {"device": "horizontal_disc",
               "operating": {"planter_speed_kmh": )" +
           std::to_string(kmh) + R"(, "spacing_m": )" + std::to_string(spacing_m) + R"(},
               "seeds": {"mixture": [{"class": "maize_dan_yu_508"}]},
               "sample": {"spacings_per_replicate": )" +
           std::to_string(spacings) + "}}}";
}

double metric(const sowsim::runner::JobOutput& out, const std::string& name) {
    for (const auto& m : out.metrics)
        if (m.name == name)
            return m.stats.mean;
    ADD_FAILURE() << "no metric " << name;
    return std::nan("");
}

using sowsim::test::setting;

bool any_setting_contains(const sowsim::runner::JobOutput& out, const std::string& prefix,
                          const std::string& text) {
    for (const auto& s : out.level_settings)
        if (s.name.rfind(prefix, 0) == 0 && s.text.find(text) != std::string::npos)
            return true;
    return false;
}

// dem_fine: multi-sphere clumps (the count following each drawn shape), cells sized for the clump
// on edge, the level's softened G, 20 spacings at an operating point of the study.
void fills_releases_and_conserves(double kmh, double spacing_m) {
    omp_set_num_threads(2);
    auto spec = sowsim::scene::parse_job_document(disc_job("dem_fine", 20, kmh, spacing_m));
    ASSERT_TRUE(spec.ok()) << spec.error().message;
    sowsim::runner::NullControl control;
    auto out = sowsim::runner::run_job(spec.value(), control);
    ASSERT_TRUE(out.ok()) << out.error().message;
    const auto& a = out.value();
    ASSERT_EQ(a.replicate_results.size(), 1u);
    const auto& rep = a.replicate_results[0];
    ASSERT_TRUE(rep.dem.has_value());
    const auto& d = *rep.dem;
    std::printf("dem_fine at %g km/h, %g m: inserted %lld released %lld (counted %lld) removed "
                "%lld (crushed %lld) "
                "in box %lld, %g s simulated, %lld steps, %g s cpu, dt %g (%g T_R)\n",
                kmh, spacing_m, static_cast<long long>(d.seeds_inserted),
                static_cast<long long>(d.seeds_released),
                static_cast<long long>(d.seeds_released_counted),
                static_cast<long long>(d.seeds_removed), static_cast<long long>(d.seeds_crushed),
                static_cast<long long>(d.seeds_in_box_at_end), d.simulated_s,
                static_cast<long long>(d.steps), d.cpu_s, d.dt_s, d.dt_s / d.rayleigh_time_s);
    std::printf("  fill single %g multiple %g empty %g %% over %zu read-outs\n",
                metric(a, "single_fill_pct"), metric(a, "multiple_fill_pct"),
                metric(a, "missing_fill_pct"), rep.output.fill_counts.size());
    for (const auto& s : a.level_settings)
        if (s.name.rfind("pair_", 0) != 0)
            std::printf("  %s = %s %g\n", s.name.c_str(), s.text.c_str(), s.value);
    EXPECT_GE(d.seeds_released_counted, 20);
    EXPECT_EQ(d.seeds_inserted, d.seeds_in_box_at_end + d.seeds_released + d.seeds_removed);
    EXPECT_GE(rep.output.fill_counts.size(), 20u);
    EXPECT_EQ(rep.output.spacings_m.size(), 20u);
    EXPECT_LE(d.dt_s / d.rayleigh_time_s, 0.2 + 1e-12); // issue 7: <= 0.2 T_R
    EXPECT_NEAR(metric(a, "qualified_pct") + metric(a, "multiple_pct") + metric(a, "miss_pct"),
                100.0, 1e-9);
    // The cell holds one clump on edge: no multiple fills beyond a few. (The fill itself is poor
    // yet: at 5 km/h, 20 cm, seed 42, 55 % of 29 cells came out empty at G x 0.2 and x 0.4; no
    // single-fill bound until the cell entry is understood.)
    EXPECT_LE(metric(a, "multiple_fill_pct"), 20.0);
    EXPECT_GT(metric(a, "single_fill_pct"), 0.0);
    // Seeds lost, nearly all crushed: softened clumps pressed by rigid parts (the cutoff and the
    // knockout give way on their springs, horizontal_disc_geometry.cpp). Bounded per inserted seed:
    // the fair top-up keeps the large kernels at their drawn share and fills the hopper to its
    // level, and the count of 3 measured under the biased feed became 3 of 252 (5 km/h) before the
    // cutoff and knockout gave way, then 4 of ~255 (5 km/h) and 3 of 259 (7 km/h): fewer than 2 in
    // 100 inserted.
    EXPECT_LT(50 * d.seeds_removed, d.seeds_inserted);
    // What made the number: the softened G, the clump counts used, the cell sized for the clump,
    // the density the published mass implies.
    EXPECT_EQ(setting(a, "shear_modulus_scale"), "0.2");
    EXPECT_NE(setting(a, "spheres_per_seed").find("over the size variants"), std::string::npos)
        << setting(a, "spheres_per_seed");
    EXPECT_EQ(setting(a, "dimension_cell_sized_for_clump"), "1");
    EXPECT_TRUE(any_setting_contains(a, "assumption_", "seed density"));
    EXPECT_TRUE(any_setting_contains(a, "assumption_", "1000-seed mass"));
}

} // namespace

// The example's operating point.
TEST(DemDiscFineJob, FillsReleasesAndConservesAt5KmhAnd20Cm) {
    fills_releases_and_conserves(5.0, 0.20);
}

// The study's fastest disc speed: the outlet hole is sized so that a clump standing up to 10.9 mm
// tall falls out of its cell before the hole's far edge (with the 17.5 mm hole of the cell length
// alone, seeds jammed at the edge and the job failed on the crushed-seed limit).
TEST(DemDiscFineJob, FillsReleasesAndConservesAt7KmhAnd15Cm) {
    fills_releases_and_conserves(7.0, 0.15);
}

// Self-compensation at dem_fine (issue 7 item 6), coupled to the DEM run at 7 km/h, 15 cm: every
// miss the sensor detects is a counted DEM read-out of an empty cell after a filled one, and
// every such read-out is detected; the plugged cells (4 and 13) never fill; the motor's command
// n_b = 2 n for one cell interval dt, rate-limited at a = 200 rad/s^2 (the default), peaks at
// min(2 n, n + a dt) = 2 n (a dt = 15 rad/s against n = 4.5 rad/s) and never above it.
TEST(DemDiscFineJob, SelfCompensationReadsTheDemCellsAt7KmhAnd15Cm) {
    omp_set_num_threads(2);
    auto spec = sowsim::scene::parse_job_document(
        R"({"fidelity": "dem_fine", "seed": 7, "replicates": 1,
            "scene": {"device": "horizontal_disc",
              "operating": {"planter_speed_kmh": 7.0, "spacing_m": 0.15},
              "seeds": {"mixture": [{"class": "maize_dan_yu_508"}]},
              "compensation": {"mode": "self", "induced_misses": 2, "block_every_cells": 9,
                               "block_first_cell": 4},
              "sample": {"spacings_per_replicate": 20}}})");
    ASSERT_TRUE(spec.ok()) << spec.error().message;
    sowsim::runner::NullControl control;
    auto out = sowsim::runner::run_job(spec.value(), control);
    ASSERT_TRUE(out.ok()) << out.error().message;
    const auto& rep = out.value().replicate_results[0];
    ASSERT_TRUE(rep.dem.has_value());
    const auto& d = *rep.dem;
    ASSERT_EQ(d.blocked_pockets, (std::vector<std::int32_t>{4, 13}));
    const auto& cs = rep.output.compensation;
    ASSERT_TRUE(cs.enabled);
    // The read-outs the sensor must report: counted, empty, the cell before filled.
    std::vector<std::int32_t> misses;
    int plugged_readouts = 0;
    for (std::size_t i = 0; i < d.readings.size(); ++i) {
        const auto& r = d.readings[i];
        if (r.pocket == 4 || r.pocket == 13) {
            ++plugged_readouts;
            EXPECT_EQ(r.seeds, 0) << "plugged pocket " << r.pocket << " filled at " << r.time_s;
        }
        if (r.counted && r.seeds == 0 && i >= 1 && d.readings[i - 1].seeds > 0)
            misses.push_back(static_cast<std::int32_t>(i));
    }
    std::vector<std::int32_t> detected;
    int blocked_events = 0, reseeded = 0;
    for (const auto& e : cs.events) {
        ASSERT_GE(e.cell_index, 0);
        ASSERT_LT(static_cast<std::size_t>(e.cell_index), d.readings.size());
        const auto& r = d.readings[static_cast<std::size_t>(e.cell_index)];
        EXPECT_EQ(r.seeds, 0) << "detection at read-out " << e.cell_index << " of a filled cell";
        EXPECT_EQ(e.blocked, r.pocket == 4 || r.pocket == 13) << "read-out " << e.cell_index;
        EXPECT_DOUBLE_EQ(e.detected_time_s, r.time_s);
        detected.push_back(e.cell_index);
        blocked_events += e.blocked ? 1 : 0;
        reseeded += e.reseed_release_time_s > e.detected_time_s ? 1 : 0;
    }
    EXPECT_EQ(detected, misses);
    double top_rpm = 0.0;
    for (const auto& m : cs.motor_profile)
        top_rpm = std::max(top_rpm, m.speed_rpm);
    const double n = out.value().kinematics.meter_speed_rpm;
    const double dt_cell = 60.0 / (n * 18.0);
    const double bound = std::min(2.0 * n, n + 200.0 * dt_cell * 60.0 / (2.0 * kPi));
    std::printf("dem_fine self-compensation: %zu read-outs (%d of plugged cells), misses detected "
                "%d (blocked %d), reseeds attempted %d, released %d, qualified %d; motor peak "
                "%.3f r/min (n %.3f, bound %.3f); inserted %lld released %lld removed %lld "
                "(crushed %lld), %g s cpu\n",
                d.readings.size(), plugged_readouts, cs.misses_detected, blocked_events,
                cs.reseeds_attempted, reseeded, cs.reseeds_qualified, top_rpm, n, bound,
                static_cast<long long>(d.seeds_inserted), static_cast<long long>(d.seeds_released),
                static_cast<long long>(d.seeds_removed), static_cast<long long>(d.seeds_crushed),
                d.cpu_s);
    EXPECT_GE(plugged_readouts, 2);
    EXPECT_GE(blocked_events, 1);
    EXPECT_GE(reseeded, 1);
    EXPECT_EQ(cs.misses_detected, static_cast<std::int32_t>(detected.size()));
    EXPECT_LE(top_rpm, bound * (1.0 + 1e-9));
    EXPECT_NEAR(top_rpm, bound, 1e-6 * bound); // at least one boost reached its command
    EXPECT_EQ(d.seeds_inserted, d.seeds_in_box_at_end + d.seeds_released + d.seeds_removed);
}
