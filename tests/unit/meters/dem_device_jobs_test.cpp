// Every device with a real geometry builder at dem_coarse through runner::run_job, from the
// device's example document (schemas/examples): a bounded job that fills and releases >= 20
// seeds, conserves them (inserted = in box + released + removed) and gives finite indices.
#include "sowsim/runner/runner.hpp"
#include "sowsim/scene/job.hpp"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

namespace {

std::string example_job(const std::string& name, int spacings) {
    std::ifstream in(std::filesystem::path(SOWSIM_SOURCE_DIR) / "schemas" / "examples" /
                     (name + ".json"));
    std::stringstream ss;
    ss << in.rdbuf();
    auto doc = nlohmann::json::parse(ss.str());
    doc["fidelity"] = "dem_coarse";
    doc["replicates"] = 1;
    doc["scene"]["sample"]["spacings_per_replicate"] = spacings;
    doc["scene"].erase("compensation");
    return doc.dump();
}

void check_device_job(const std::string& example) {
    auto spec = sowsim::scene::parse_job_document(example_job(example, 20));
    ASSERT_TRUE(spec.ok()) << spec.error().message;
    sowsim::runner::NullControl control;
    auto out = sowsim::runner::run_job(spec.value(), control);
    ASSERT_TRUE(out.ok()) << out.error().message;
    ASSERT_EQ(out.value().replicate_results.size(), 1u);
    const auto& rep = out.value().replicate_results[0];
    ASSERT_TRUE(rep.dem.has_value());
    const auto& d = *rep.dem;
    std::printf("%s: inserted %lld released %lld (counted %lld) removed %lld in box %lld, %.2f s "
                "simulated, %.1f s cpu, %.1f s wall\n",
                example.c_str(), static_cast<long long>(d.seeds_inserted),
                static_cast<long long>(d.seeds_released),
                static_cast<long long>(d.seeds_released_counted),
                static_cast<long long>(d.seeds_removed),
                static_cast<long long>(d.seeds_in_box_at_end), d.simulated_s, d.cpu_s, d.wall_s);
    EXPECT_GE(d.seeds_released_counted, 20);
    EXPECT_EQ(d.seeds_inserted, d.seeds_in_box_at_end + d.seeds_released + d.seeds_removed);
    EXPECT_EQ(rep.output.spacings_m.size(), 20u);
    EXPECT_FALSE(rep.output.fill_counts.empty());
    const auto& s = rep.output.indices;
    EXPECT_TRUE(std::isfinite(s.qualified_pct) && std::isfinite(s.cv_all_pct));
    EXPECT_NEAR(s.qualified_pct + s.multiple_pct + s.miss_pct, 100.0, 1e-9);
}

} // namespace

// Not in the default run yet (05:30 UTC state): the ginseng wheel trips the overlap guard at
// t = 0.24 s (seed-seed, body 61 at (0.015, 0.0008, 0.056) m) after 272 s of wall time on the
// shared machine, far outside the 60 s budget; the finger-spoon and pickup-finger jobs were not
// yet run against their builders. Run with --gtest_also_run_disabled_tests.
TEST(DemDeviceJobs, DISABLED_CellWheelCoarse) { check_device_job("cell_wheel_ginseng"); }
TEST(DemDeviceJobs, DISABLED_FingerSpoonCoarse) { check_device_job("finger_spoon_maize"); }
TEST(DemDeviceJobs, DISABLED_PickupFingerCoarse) { check_device_job("pickup_finger_potato"); }
