// The fill-model defaults reproduce each device's calibration point of spec/devices.md within
// 3 percentage points, pooled over 20 replicates x 250 spacings; and the trends away from it.
#include "sowsim/analytic/simulate.hpp"

#include <gtest/gtest.h>

using namespace sowsim::analytic;

namespace {

struct Mean {
    double qualified = 0, multiple = 0, miss = 0, cv_qualified = 0, single_fill = 0,
           missing_fill = 0;
};

Mean run(const DeviceScene& s, int replicates = 20, std::uint64_t seed = 2024) {
    Mean m;
    ReplicateOutput o;
    for (int r = 0; r < replicates; ++r) {
        EXPECT_TRUE(simulate_replicate_into(s, seed, r, o).ok());
        m.qualified += o.indices.qualified_pct / replicates;
        m.multiple += o.indices.multiple_pct / replicates;
        m.miss += o.indices.miss_pct / replicates;
        m.cv_qualified += o.indices.cv_qualified_pct / replicates;
        m.single_fill += o.fill.single_fill_pct / replicates;
        m.missing_fill += o.fill.missing_fill_pct / replicates;
    }
    return m;
}

} // namespace

TEST(Calibration, GinsengCellWheel) {
    // 29.75 r/min, xi 0.43, seed layer 53.92 mm: qualified 95.59, multiple 2.97, miss 1.40.
    const Mean m = run(default_scene(Device::cell_wheel));
    EXPECT_NEAR(m.qualified, 95.59, 3.0);
    EXPECT_NEAR(m.multiple, 2.97, 3.0);
    EXPECT_NEAR(m.miss, 1.40, 3.0);
}

TEST(Calibration, FingerSpoonRoundLargeAndMixture) {
    // Round large at 30.5 r/min, 12 mm: 88.41 %, CV 12.32 %; ungraded mixture 87.11 %, 12.01 %.
    DeviceScene s = default_scene(Device::finger_spoon);
    const Mean rl = run(s);
    EXPECT_NEAR(rl.qualified, 88.41, 3.0);
    EXPECT_NEAR(rl.cv_qualified, 12.32, 3.0);
    s.finger_spoon.seeds = maize_ungraded_mixture();
    const Mean mix = run(s);
    EXPECT_NEAR(mix.qualified, 87.11, 3.0);
    EXPECT_NEAR(mix.cv_qualified, 12.01, 3.0);
    EXPECT_LT(mix.qualified, rl.qualified); // the ungraded mixture is the worse one in the study
}

TEST(Calibration, PotatoPickupFinger) {
    // 6 km/h, clearing shift 9.5, splint 72: qualified 90.3, multiple 6.1, miss 3.6.
    const Mean m = run(default_scene(Device::pickup_finger));
    EXPECT_NEAR(m.qualified, 90.3, 3.0);
    EXPECT_NEAR(m.multiple, 6.1, 3.0);
    EXPECT_NEAR(m.miss, 3.6, 3.0);
}

TEST(Trends, GinsengMissesRiseTowardTheLimitSpeedAndWithoutHulls) {
    DeviceScene s = default_scene(Device::cell_wheel);
    const Mean base = run(s, 8);
    s.cell_wheel.operating.point.meter_speed_rpm = 45.0;
    const Mean fast = run(s, 8);
    EXPECT_GT(fast.missing_fill, base.missing_fill + 2.0);
    s.cell_wheel.operating.point.meter_speed_rpm = 60.0; // above the 49.6 r/min limit
    const Mean over = run(s, 8);
    EXPECT_GT(over.missing_fill, fast.missing_fill);
    s = default_scene(Device::cell_wheel);
    s.cell_wheel.geometry.hull_height_ratio = 0.0;
    EXPECT_GT(run(s, 8).missing_fill, base.missing_fill + 1.0);
    s = default_scene(Device::cell_wheel);
    s.cell_wheel.operating.seed_layer_height_mm = 80.0; // more pressure: more doubles
    EXPECT_GT(run(s, 8).multiple, base.multiple);
}

TEST(Trends, FingerSpoonArcArmAndSpeed) {
    DeviceScene s = default_scene(Device::finger_spoon);
    const Mean base = run(s, 8);
    s.finger_spoon.operating.arc_arm_adjustment_mm = 0.0; // narrower opening: misses
    EXPECT_GT(run(s, 8).miss, base.miss + 2.0);
    s.finger_spoon.operating.arc_arm_adjustment_mm = 24.0; // wider: doubles
    EXPECT_GT(run(s, 8).multiple, base.multiple + 2.0);
    s = default_scene(Device::finger_spoon);
    s.finger_spoon.operating.point = {9.0, 45.0, std::nullopt}; // top of the studied range
    EXPECT_LT(run(s, 8).qualified, base.qualified);
}

TEST(Trends, PickupFingerSpeedShiftAndSplint) {
    DeviceScene s = default_scene(Device::pickup_finger);
    const Mean base = run(s, 8);
    s.pickup_finger.operating.point.planter_speed_kmh = 7.4; // the fill limit
    EXPECT_GT(run(s, 8).miss, base.miss + 2.0);
    s = default_scene(Device::pickup_finger);
    s.pickup_finger.geometry.clearing_shift_mm = 2.3; // weak clearing: doubles stay
    EXPECT_GT(run(s, 8).multiple, base.multiple + 2.0);
    s = default_scene(Device::pickup_finger);
    s.pickup_finger.geometry.splint_length_mm = 90.0; // long splint holds two
    EXPECT_GT(run(s, 8).multiple, base.multiple);
    s = default_scene(Device::pickup_finger);
    s.pickup_finger.geometry.clearing_release_angle_deg = 70.0; // extras hit the guard: stay
    EXPECT_GT(run(s, 8).multiple, base.multiple + 2.0);
}
