// Known silent wrong numbers of the analytic level (issue 8 item 4), each checked against the
// value the formulas mean.
#include "sowsim/analytic/kinematics.hpp"
#include "sowsim/analytic/simulate.hpp"

#include <gtest/gtest.h>

#include <cmath>

using namespace sowsim::analytic;

namespace {
constexpr double deg = 3.14159265358979323846 / 180.0;

double kinematic(const DerivedKinematics& k, const std::string& name) {
    for (const auto& v : k.values)
        if (v.name == name)
            return v.value;
    return std::nan("");
}
} // namespace

// theta = 90 deg is the study's "no slot": the slot has no length and the whole depth stores
// the seed. tan(90 deg) is 1.6e16 in floating point, which made A1 = -B/2 and B1 = 5e16 mm.
TEST(KnownCases, NoGuideSlotAtNinetyDegrees) {
    EXPECT_EQ(guide_slot_length_mm(3.8, 6.2, 90.0 * deg), 0.0);
    EXPECT_EQ(storage_depth_mm(3.8, 0.0, 90.0 * deg), 3.8);
    // A slot steeper than atan(2C/B) has no length either (C / tan < B / 2).
    EXPECT_EQ(guide_slot_length_mm(3.8, 6.2, 60.0 * deg), 0.0);
    // The study's 35 deg figures are unchanged: A1 = 2.3, B1 = 2.2 (devices.md).
    EXPECT_NEAR(guide_slot_length_mm(3.8, 6.2, 35.0 * deg), 2.327, 1e-3);
    EXPECT_NEAR(storage_depth_mm(3.8, guide_slot_length_mm(3.8, 6.2, 35.0 * deg), 35.0 * deg),
                2.170, 1e-3);

    DeviceScene scene = default_scene(Device::cell_wheel);
    scene.cell_wheel.geometry.guide_slot_angle_deg = 90.0;
    auto k = derived_kinematics(scene);
    ASSERT_TRUE(k.ok());
    EXPECT_EQ(kinematic(*k, "guide_slot_length_mm"), 0.0);
    EXPECT_EQ(kinematic(*k, "storage_depth_mm"), 3.8);
    auto r = simulate_replicate(scene, 5, 0);
    ASSERT_TRUE(r.ok());
    // Without a slot the cells still fill (the no-slot wheel of the study is worse, not empty).
    EXPECT_EQ(r->spacings_m.size(), 250u);
    EXPECT_GT(r->indices.qualified_pct, 50.0);
}
