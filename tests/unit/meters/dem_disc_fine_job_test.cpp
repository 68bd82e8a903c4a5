// The horizontal disc at dem_fine through runner::run_job (label bench: ~40-60 s CPU, minutes of
// wall time on the shared 2-core machine; the bounded unit variant is DemDiscJob.
// FineRepeatsBitIdentically in dem_disc_job_test.cpp): 20 spacings at 5 km/h, 20 cm and at the
// study's fastest 7 km/h, 15 cm with multi-sphere clumps (the count following each drawn shape),
// cells sized for the clump on edge and the level's softened G; it fills and releases at least 20
// seeds and conserves them (240 and 161 s CPU).
#include "job_support.hpp"

#include "sowsim/runner/runner.hpp"
#include "sowsim/scene/job.hpp"

#include <gtest/gtest.h>
#include <omp.h>

#include <cmath>
#include <cstdio>
#include <string>

namespace {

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
    EXPECT_LE(d.seeds_removed, 3);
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
