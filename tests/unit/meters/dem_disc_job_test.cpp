// The horizontal disc at dem_coarse through runner::run_job: a bounded job that fills and
// releases seeds, conserves them, repeats bit-identically at a fixed thread count and gives
// finite indices from the DEM releases.
#include "sowsim/runner/runner.hpp"
#include "sowsim/scene/job.hpp"

#include <gtest/gtest.h>
#include <omp.h>

#include <chrono>
#include <cstdlib>
#include <cmath>
#include <cstdio>
#include <string>

namespace {

std::string disc_job(const std::string& fidelity, int spacings, int replicates) {
    return R"({"fidelity": ")" + fidelity + R"(", "seed": 7, "replicates": )" +
           std::to_string(replicates) +
           R"(, "scene": {"device": "horizontal_disc",
               "operating": {"planter_speed_kmh": 7.0, "spacing_m": 0.15},
               "seeds": {"mixture": [{"class": "maize_dan_yu_508"}]},
               "sample": {"spacings_per_replicate": )" +
           std::to_string(spacings) + "}}}";
}

sowsim::runner::JobOutput run(const std::string& doc) {
    auto spec = sowsim::scene::parse_job_document(doc);
    EXPECT_TRUE(spec.ok()) << (spec.ok() ? "" : spec.error().message);
    if (!spec.ok())
        return {};
    sowsim::runner::NullControl control;
    auto out = sowsim::runner::run_job(spec.value(), control);
    EXPECT_TRUE(out.ok()) << (out.ok() ? "" : out.error().message);
    return out.ok() ? std::move(out.value()) : sowsim::runner::JobOutput{};
}

double metric(const sowsim::runner::JobOutput& out, const std::string& name) {
    for (const auto& m : out.metrics)
        if (m.name == name)
            return m.stats.mean;
    ADD_FAILURE() << "no metric " << name;
    return std::nan("");
}

} // namespace

TEST(DemDiscJob, CoarseFillsReleasesConservesAndRepeats) {
    omp_set_num_threads(2);
    const auto t0 = std::chrono::steady_clock::now();
    const auto a = run(disc_job("dem_coarse", 20, 1));
    const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    ASSERT_EQ(a.replicate_results.size(), 1u);
    const auto& rep = a.replicate_results[0];
    ASSERT_TRUE(rep.dem.has_value());
    const auto& d = *rep.dem;
    std::printf("inserted %lld released %lld (counted %lld) removed %lld in box %lld, %g s "
                "simulated, %lld steps, %g s wall, %g s cpu, dt %g (%g T_R)\n",
                static_cast<long long>(d.seeds_inserted), static_cast<long long>(d.seeds_released),
                static_cast<long long>(d.seeds_released_counted),
                static_cast<long long>(d.seeds_removed),
                static_cast<long long>(d.seeds_in_box_at_end), d.simulated_s,
                static_cast<long long>(d.steps), wall, d.cpu_s, d.dt_s, d.dt_s / d.rayleigh_time_s);
    for (const auto& s : a.level_settings)
        std::printf("  %s = %s %g\n", s.name.c_str(), s.text.c_str(), s.value);
    for (const auto& m : a.metrics)
        std::printf("  metric %s = %g\n", m.name.c_str(), m.stats.mean);
    EXPECT_GE(d.seeds_released_counted, 20);
    EXPECT_EQ(d.seeds_inserted, d.seeds_in_box_at_end + d.seeds_released + d.seeds_removed);
    EXPECT_GE(rep.output.fill_counts.size(), 20u);
    EXPECT_EQ(rep.output.spacings_m.size(), 20u);
    for (const char* name : {"qualified_pct", "multiple_pct", "miss_pct", "single_fill_pct",
                             "cv_all_pct", "shaft_torque_mean_nm"})
        EXPECT_TRUE(std::isfinite(metric(a, name))) << name;
    EXPECT_NEAR(metric(a, "qualified_pct") + metric(a, "multiple_pct") + metric(a, "miss_pct"),
                100.0, 1e-9);

}

// Two replicates of the same short run (the fill of the hopper and the first cells, 0.6 s) give
// bit-identical particle states, events and readings; a different replicate index does not.
TEST(DemDiscJob, CoarseRepeatsBitIdentically) {
    auto spec = sowsim::scene::parse_job_document(disc_job("dem_coarse", 20, 1));
    ASSERT_TRUE(spec.ok());
    sowsim::meters::MeterRunSettings s;
    s.shear_modulus_scale = 0.05;
    s.rayleigh_fraction = 0.35;
    s.max_simulated_s = 0.6;
    s.settle_s = 0.1;
    s.releases_wanted = 1000;
    s.snapshot_every_steps = 4000;
    auto a = sowsim::meters::run_meter(spec.value().scene, s, 7, 0);
    auto b = sowsim::meters::run_meter(spec.value().scene, s, 7, 0);
    auto c = sowsim::meters::run_meter(spec.value().scene, s, 7, 1);
    ASSERT_TRUE(a.ok()) << a.error().message;
    ASSERT_TRUE(b.ok() && c.ok());
    ASSERT_FALSE(a.value().frames.empty());
    ASSERT_EQ(a.value().frames.size(), b.value().frames.size());
    const auto& fa = a.value().frames.back();
    const auto& fb = b.value().frames.back();
    EXPECT_GT(fa.x.size(), 50u);
    EXPECT_EQ(fa.x, fb.x);
    EXPECT_EQ(fa.z, fb.z);
    EXPECT_EQ(fa.vz, fb.vz);
    EXPECT_EQ(fa.qw, fb.qw);
    ASSERT_EQ(a.value().readings.size(), b.value().readings.size());
    for (std::size_t i = 0; i < a.value().readings.size(); ++i)
        EXPECT_EQ(a.value().readings[i].seeds, b.value().readings[i].seeds);
    EXPECT_EQ(a.value().seeds_inserted, b.value().seeds_inserted);
    EXPECT_NE(c.value().frames.back().x, fa.x); // replicate 1 draws other seeds
}

// Not in the default run: prints the engine's stage timings of a short coarse disc replicate.
TEST(DemDiscJob, DISABLED_Profile) {
    auto spec = sowsim::scene::parse_job_document(disc_job("dem_coarse", 20, 1));
    ASSERT_TRUE(spec.ok());
    sowsim::meters::MeterRunSettings s;
    s.shear_modulus_scale = 0.01;
    s.rayleigh_fraction = 0.35;
    s.max_simulated_s = std::getenv("SIM_S") ? std::atof(std::getenv("SIM_S")) : 0.5;
    s.releases_wanted = 1000;
    auto rec = sowsim::meters::run_meter(spec.value().scene, s, 7, 0);
    ASSERT_TRUE(rec.ok()) << rec.error().message;
    for (const auto& [k, v] : rec.value().settings)
        if (k.rfind("pair", 0) != 0)
            std::printf("%s = %s\n", k.c_str(), v.c_str());
}
