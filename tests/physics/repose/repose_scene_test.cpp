// The lifted-cylinder scene (run_angle_of_repose) with the dem_coarse one-sphere ginseng seed:
// the angle must rise with seed-seed static friction and with rolling friction
// (dem_verification.md, "Angle of repose"), and frictionless spheres must not stand in a heap.
//
// Theory for the frictionless case: with no tangential force and no rolling torque, nothing but
// the packing's geometry resists shear; on a frictionless plate the base slides freely, so the
// heap must spread out to a layer one seed deep (a smooth frictionless pile has ~0 deg,
// dem_verification.md). Bulk frictionless bead packs do show a small macroscopic friction in
// quasi-static shear (tan phi ~ 0.1, Peyneau & Roux 2008, from memory, not re-read), but that
// needs a base that holds; here the plate gives none.
//
// Heaps of 800 seeds keep each run at a few CPU seconds; the friction values are far enough
// apart that the heap-to-heap scatter (~2 deg at this size) is unlikely to reorder them.
#include "sowsim/meters/angle_of_repose.hpp"

#include <gtest/gtest.h>

#include <array>

using namespace sowsim::meters;

namespace {

ReposeScene base_scene() {
    ReposeScene s;
    s.seed_count = 800;
    s.max_rest_s = 1.0;
    s.threads = 1;
    return s;
}

double angle_of(const ReposeScene& s) {
    auto r = run_angle_of_repose(s);
    EXPECT_TRUE(r) << (r ? "" : r.error().message);
    if (!r)
        return -1.0;
    EXPECT_EQ(r->seeds_inserted, s.seed_count);
    EXPECT_TRUE(r->fit.angle_deg.has_value()) << r->fit.note;
    return r->fit.angle_deg.value_or(-1.0);
}

} // namespace

TEST(ReposeScene, AngleRisesWithSeedSeedStaticFriction) {
    std::array<double, 3> angle{};
    // For one-sphere seeds the heap is held by rolling friction: the angle climbs steeply up to
    // mu_s ~ 0.2-0.3 and then only slowly (0.05 leaves a layer too flat to fit, 0.3 gave 14.1 and
    // 0.9 15.8 deg), so the top value is taken far out.
    const std::array<double, 3> mu{0.1, 0.2, 0.9};
    for (std::size_t i = 0; i < mu.size(); ++i) {
        ReposeScene s = base_scene();
        s.seed_seed.static_friction = mu[i];
        angle[i] = angle_of(s);
        std::printf("mu_s seed-seed %.2f: %.2f deg\n", mu[i], angle[i]);
    }
    EXPECT_LT(angle[0], angle[1]);
    EXPECT_LT(angle[1], angle[2]);
}

TEST(ReposeScene, AngleRisesWithRollingFriction) {
    std::array<double, 3> angle{};
    const std::array<double, 3> mu_r{0.02, 0.087, 0.25};
    for (std::size_t i = 0; i < mu_r.size(); ++i) {
        ReposeScene s = base_scene();
        s.seed_seed.rolling_friction = s.plate.with_seed.rolling_friction =
            s.tube.with_seed.rolling_friction = mu_r[i];
        angle[i] = angle_of(s);
        std::printf("mu_r %.3f: %.2f deg\n", mu_r[i], angle[i]);
    }
    EXPECT_LT(angle[0], angle[1]);
    EXPECT_LT(angle[1], angle[2]);
}

TEST(ReposeScene, FrictionlessSpheresSpreadToOneLayer) {
    ReposeScene s = base_scene();
    s.seed_seed.static_friction = s.seed_seed.rolling_friction = 0.0;
    for (ReposeWall* w : {&s.plate, &s.tube})
        w->with_seed.static_friction = w->with_seed.rolling_friction = 0.0;
    s.max_rest_s = 0.5;
    auto r = run_angle_of_repose(s);
    ASSERT_TRUE(r) << r.error().message;
    EXPECT_FALSE(r->fit.angle_deg.has_value()) << *r->fit.angle_deg;
    // one layer: the highest top is one seed (the largest of the +/- 5 % spread) over the plate
    EXPECT_LT(r->fit.heap_height_m, 1.2 * r->seed_diameter_m);
    EXPECT_FALSE(r->at_rest); // nothing stops a frictionless seed on a frictionless plate
}

TEST(ReposeScene, RepeatsBitIdenticallyAndRefusesBadFields) {
    ReposeScene s = base_scene();
    s.seed_count = 300;
    auto a = run_angle_of_repose(s), b = run_angle_of_repose(s);
    ASSERT_TRUE(a && b);
    EXPECT_EQ(a->fit.heap_height_m, b->fit.heap_height_m);
    EXPECT_EQ(a->steps, b->steps);
    ASSERT_EQ(a->fit.surface.size(), b->fit.surface.size());
    for (std::size_t i = 0; i < a->fit.surface.size(); ++i)
        EXPECT_EQ(a->fit.surface[i].z_m, b->fit.surface[i].z_m);

    ReposeScene bad = base_scene();
    bad.tube_diameter_m = 0.006;
    auto e = run_angle_of_repose(bad);
    ASSERT_FALSE(e);
    EXPECT_EQ(e.error().fields.at(0).path, "/repose/tube_diameter_m");
    bad = base_scene();
    bad.lift_speed_m_s = 0.0;
    e = run_angle_of_repose(bad);
    ASSERT_FALSE(e);
    EXPECT_EQ(e.error().fields.at(0).path, "/repose/lift_speed_m_s");
    bad = base_scene();
    bad.seed_seed.static_friction = -0.1;
    e = run_angle_of_repose(bad);
    ASSERT_FALSE(e);
    EXPECT_EQ(e.error().fields.at(0).path, "/repose/seed_seed");
}

// A heap read before it comes to rest says so: the read-out is the slope of a heap still
// slumping, steeper than it will stand (2000 seeds in 50.4 mm: 28.8 deg at 1.5 s, 25.3 at rest).
TEST(ReposeScene, AHeapReadWhileMovingSaysSo) {
    ReposeScene s = base_scene();
    s.seed_count = 300;
    s.max_rest_s = 0.01;
    auto moving = run_angle_of_repose(s);
    ASSERT_TRUE(moving) << moving.error().message;
    EXPECT_FALSE(moving->at_rest);
    EXPECT_NE(moving->fit.note.find("heap still moving at the read-out"), std::string::npos)
        << moving->fit.note;
    s.max_rest_s = 8.0;
    auto rested = run_angle_of_repose(s);
    ASSERT_TRUE(rested) << rested.error().message;
    EXPECT_TRUE(rested->at_rest) << rested->max_speed_at_readout_m_s;
    EXPECT_EQ(rested->fit.note.find("still moving"), std::string::npos) << rested->fit.note;
}
