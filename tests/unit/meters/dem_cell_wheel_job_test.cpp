// The ginseng cell wheel at dem_coarse through runner::run_job on the default scene
// (schemas/examples/cell_wheel_ginseng.json, 20 spacings, one replicate): it fills and releases
// >= 20 seeds, conserves them (inserted = in box + released + removed), states the wheel's
// reading of the brush and guard in level_settings, gives finite indices, and repeats
// bit-identically at a fixed thread count.
#include "sowsim/runner/runner.hpp"
#include "sowsim/scene/job.hpp"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

namespace {

std::string cell_wheel_job(int spacings) {
    std::ifstream in(std::filesystem::path(SOWSIM_SOURCE_DIR) / "schemas" / "examples" /
                     "cell_wheel_ginseng.json");
    std::stringstream ss;
    ss << in.rdbuf();
    auto doc = nlohmann::json::parse(ss.str());
    doc["fidelity"] = "dem_coarse";
    doc["replicates"] = 1;
    doc["scene"]["sample"]["spacings_per_replicate"] = spacings;
    return doc.dump();
}

sowsim::runner::JobOutput run(const std::string& doc) {
    auto spec = sowsim::scene::parse_job_document(doc);
    EXPECT_TRUE(spec.ok()) << spec.error().message;
    sowsim::runner::NullControl control;
    auto out = sowsim::runner::run_job(spec.value(), control);
    EXPECT_TRUE(out.ok()) << (out.ok() ? "" : out.error().message);
    return out.ok() ? std::move(out.value()) : sowsim::runner::JobOutput{};
}

TEST(DemCellWheelJob, CoarseFillsReleasesConservesAndRepeats) {
    const std::string doc = cell_wheel_job(20);
    const auto t0 = std::chrono::steady_clock::now();
    const auto a = run(doc);
    const double wall =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    ASSERT_EQ(a.replicate_results.size(), 1u);
    const auto& rep = a.replicate_results[0];
    ASSERT_TRUE(rep.dem.has_value());
    const auto& d = *rep.dem;
    std::printf(
        "cell wheel dem_coarse: inserted %lld released %lld (counted %lld) removed %lld "
        "in box %lld, max particles %lld, %.2f s simulated, %lld steps, %.1f s cpu, "
        "%.1f s wall\n",
        static_cast<long long>(d.seeds_inserted), static_cast<long long>(d.seeds_released),
        static_cast<long long>(d.seeds_released_counted), static_cast<long long>(d.seeds_removed),
        static_cast<long long>(d.seeds_in_box_at_end), static_cast<long long>(d.max_particles),
        d.simulated_s, static_cast<long long>(d.steps), d.cpu_s, wall);
    for (const auto& m : a.metrics)
        std::printf("  %s = %g\n", m.name.c_str(), m.stats.mean);
    EXPECT_GE(d.seeds_released_counted, 20);
    EXPECT_EQ(d.seeds_inserted, d.seeds_in_box_at_end + d.seeds_released + d.seeds_removed);
    EXPECT_EQ(rep.output.spacings_m.size(), 20u);
    EXPECT_FALSE(rep.output.fill_counts.empty());
    const auto& s = rep.output.indices;
    EXPECT_TRUE(std::isfinite(s.qualified_pct) && std::isfinite(s.cv_all_pct));
    EXPECT_NEAR(s.qualified_pct + s.multiple_pct + s.miss_pct, 100.0, 1e-9);
    bool wiper = false, guard = false;
    for (const auto& [k, v] : d.settings) {
        wiper |= v.find("sprung wiper") != std::string::npos;
        guard |= v.find("guard plate flex") != std::string::npos;
    }
    EXPECT_TRUE(wiper && guard) << "the brush and guard readings are stated";

    // Bit-identical at the same (fixed, one) thread count.
    const auto b = run(doc);
    ASSERT_EQ(b.replicate_results.size(), 1u);
    const auto& e = *b.replicate_results[0].dem;
    EXPECT_EQ(e.seeds_inserted, d.seeds_inserted);
    ASSERT_EQ(e.events.size(), d.events.size());
    for (std::size_t i = 0; i < d.events.size(); ++i) {
        EXPECT_EQ(e.events[i].time_s, d.events[i].time_s);
        EXPECT_EQ(e.events[i].position_m, d.events[i].position_m);
    }
    EXPECT_EQ(b.replicate_results[0].output.spacings_m, rep.output.spacings_m);
}

} // namespace
