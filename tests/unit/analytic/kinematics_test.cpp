// Closed forms of spec/devices.md against the studies' printed figures and hand computations.
#include "sowsim/analytic/kinematics.hpp"
#include "sowsim/analytic/pickup_finger.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

using namespace sowsim::analytic;

namespace {
constexpr double deg = std::numbers::pi / 180.0;
}

TEST(CellWheel, LimitSpeedWithTheStudysOpening) {
    // D_n = 8.1 mm (the study's figure), d0 = (W + H) / 2 = (4.7 + 3.0) / 2 mm, R = 60 mm.
    const double n = edge_drop_limit_rpm(0.060, 8.1e-3, 3.85e-3);
    EXPECT_NEAR(n, 49.6, 0.05);
    // v_r = (D_n - d0/2) sqrt(g/d0) = 6.175 mm * 50.478 1/s
    EXPECT_NEAR(edge_drop_limit_speed_m_s(8.1e-3, 3.85e-3), 0.31170, 1e-4);
}

TEST(CellWheel, CellsNeeded) {
    // S = 0.04 m, v_w = 0.3 m/s, v_m = 2 km/h, d1 = 120 mm: z >= 17.45.
    EXPECT_NEAR(cells_needed(0.120, 2.0 / 3.6, 0.04, 0.3), 17.45, 0.005);
}

TEST(CellWheel, SlotStorageDepthOpeningAndHulls) {
    const double a1 = guide_slot_length_mm(3.8, 6.2, 35.0 * deg);
    EXPECT_NEAR(a1, 2.327, 0.001);                                    // the study prints 2.3
    EXPECT_NEAR(storage_depth_mm(3.8, a1, 35.0 * deg), 2.171, 0.001); // printed 2.4, formula 2.2
    EXPECT_NEAR(6.2 + a1, 8.527, 0.001);                              // B + A1 (the study uses 8.1)
    // r^2 = (r - h)^2 + d^2/4 with d = 3.2, h = 0.43 d = 1.376: r = 1.6182
    const double r = hull_sphere_radius_mm(3.2, 0.43 * 3.2);
    EXPECT_NEAR(r, 1.61823, 1e-5);
    EXPECT_NEAR(r * r, (r - 1.376) * (r - 1.376) + 3.2 * 3.2 / 4.0, 1e-12);
    EXPECT_TRUE(hull_friction_ok(0.43, 24.6 * deg)); // 0.86 > tan 24.6 = 0.458
    EXPECT_TRUE(hull_friction_ok(0.24, 24.6 * deg)); // the studied minimum still holds
    EXPECT_FALSE(hull_friction_ok(0.20, 24.6 * deg));
    EXPECT_NEAR(fill_time_s(std::numbers::pi / 3.0, 2.0 * std::numbers::pi * 29.75 / 60.0), 0.33613,
                1e-5);
}

TEST(CellWheel, DerivedKinematicsOfTheDefaultScene) {
    const auto k = derived_kinematics(default_scene(Device::cell_wheel));
    ASSERT_TRUE(k.ok());
    auto value = [&](const char* name) {
        for (const auto& v : k->values)
            if (v.name == name)
                return v.value;
        ADD_FAILURE() << name;
        return 0.0;
    };
    EXPECT_NEAR(value("limit_speed_rpm"), 49.6, 0.05);
    EXPECT_NEAR(value("opening_used_mm"), 8.1, 1e-12);
    EXPECT_NEAR(k->theoretical_spacing_m, 0.04, 1e-12);
    // v_m = S z n / 60 = 0.04 * 20 * 29.75 / 60 = 0.39667 m/s (about 1.43 km/h)
    EXPECT_NEAR(k->planter_speed_m_s, 0.396667, 1e-6);
    EXPECT_TRUE(k->warnings.empty());
}

TEST(FingerSpoon, ClampingLimitIs33_8DegOverTheStudiedSpeeds) {
    const ClampingParams p;
    const double m = 0.30287e-3; // round large, 1000-seed mass 302.87 g
    const double hi = clamping_limit_angle_rad(5.3, 0.185, m, p) / deg;
    const double lo = clamping_limit_angle_rad(1.5, 0.185, m, p) / deg;
    EXPECT_NEAR(hi, 33.8, 0.05);
    EXPECT_GT(lo, hi); // the limit falls with omega, so 5.3 rad/s binds
    EXPECT_TRUE(clamping_stable(30.0 * deg, 5.3, 0.185, m, p));
    EXPECT_FALSE(clamping_stable(34.5 * deg, 5.3, 0.185, m, p));
    // Hand check of the two-face wedge at the limit, omega = 5.3: P = m (w^2 R + g), N_f = F_s -
    // m_f w^2 R; along the clamp P + N_s sin a = mu N_f + mu N_s cos a, across it N_f = N_s
    // (cos a + mu sin a).
    const double a = hi * deg, w2r = 5.3 * 5.3 * 0.185, load = m * (w2r + 9.81);
    const double nf = p.spring_force_n - p.finger_mass_kg * w2r;
    const double ns = nf / (std::cos(a) + p.friction_coefficient * std::sin(a));
    const double mu = p.friction_coefficient;
    EXPECT_NEAR(load + ns * std::sin(a), mu * nf + mu * ns * std::cos(a), 1e-9);
}

// The balance is not atan(mu): two friction faces lock up to 2 atan(mu) when the spring wins,
// and the load (centrifugal force and gravity, on the seed and the finger) takes a real share.
TEST(FingerSpoon, ClampingLimitFollowsTheForceBalanceNotAtanMu) {
    ClampingParams p;
    p.finger_mass_kg = 0.0;
    const double m = 0.30287e-3;
    // A stiff spring: the load vanishes against it and the limit tends to 2 phi.
    p.spring_force_n = 1e6;
    EXPECT_NEAR(clamping_limit_angle_rad(5.3, 0.185, m, p), 2.0 * std::atan(p.friction_coefficient),
                1e-6);
    // A spring as weak as the load: the limit is phi + atan(mu - P / F) well below 2 phi.
    const double load = m * (5.3 * 5.3 * 0.185 + 9.81);
    p.spring_force_n = 4.0 * load;
    const double phi = std::atan(p.friction_coefficient);
    EXPECT_NEAR(clamping_limit_angle_rad(5.3, 0.185, m, p),
                phi + std::atan(p.friction_coefficient - 0.25), 1e-12);
    // Heavier seeds, faster plates and a heavier finger all loosen the clamp.
    const ClampingParams d;
    EXPECT_LT(clamping_limit_angle_rad(5.3, 0.185, 3.0 * m, d),
              clamping_limit_angle_rad(5.3, 0.185, m, d));
    ClampingParams heavy = d;
    heavy.finger_mass_kg = 0.02;
    EXPECT_LT(clamping_limit_angle_rad(5.3, 0.185, m, heavy) + 0.5 * deg,
              clamping_limit_angle_rad(5.3, 0.185, m, d));
    // A finger thrown open by its own centrifugal force clamps nothing.
    heavy.finger_mass_kg = 1.0;
    EXPECT_EQ(clamping_limit_angle_rad(5.3, 0.185, m, heavy), 0.0);
}

TEST(FingerSpoon, DesignRules) {
    // Round large 11.03 x 10.45 x 5.43: 1.2 l = 13.24 < L = 13.5 (the spoon is 0.26 mm too deep).
    const SpoonDesignCheck rl = spoon_design_check(13.5, 7.2, 30.0 * deg, 11.03, 10.45, 5.43);
    EXPECT_NEAR(rl.depth_max_mm, 13.236, 1e-9);
    EXPECT_NEAR(rl.depth_min_mm, 5.515, 1e-9);
    EXPECT_FALSE(rl.depth_ok);
    EXPECT_NEAR(rl.width_min_mm, 6.516, 1e-9);
    EXPECT_NEAR(rl.width_max_mm, 15.675, 1e-9);
    EXPECT_TRUE(rl.width_ok);
    // Flat large 12.35 x 9.24 x 4.70 satisfies both.
    const SpoonDesignCheck fl = spoon_design_check(13.5, 7.2, 30.0 * deg, 12.35, 9.24, 4.70);
    EXPECT_TRUE(fl.depth_ok);
    EXPECT_TRUE(fl.width_ok);
}

TEST(FingerSpoon, CamGrooveSegments) {
    const FingerSpoonGeometry g;
    EXPECT_DOUBLE_EQ(cam_travel_mm(g.cam_segments, 10.0), 8.0);   // filling far dwell h1
    EXPECT_DOUBLE_EQ(cam_travel_mm(g.cam_segments, 85.0), 11.0);  // halfway up the linear rise
    EXPECT_DOUBLE_EQ(cam_travel_mm(g.cam_segments, 150.0), 14.0); // clearing dwell h2
    // Cycloidal return S = h2 [1 - u + sin(2 pi u) / (2 pi)]: at u = 0.25, 14 (0.75 + 1/(2 pi)).
    EXPECT_NEAR(cam_travel_mm(g.cam_segments, 272.5 + 13.75),
                14.0 * (0.75 + 1.0 / (2.0 * std::numbers::pi)), 1e-12);
    // Harmonic rise at its midpoint: half of 8.
    EXPECT_NEAR(cam_travel_mm(g.cam_segments, 327.5 + 16.25), 4.0, 1e-12);
    EXPECT_NEAR(cam_travel_mm(g.cam_segments, 360.0 + 10.0), 8.0, 1e-12); // wraps
}

TEST(HorizontalDisc, SpeedBoostAndInterval) {
    // n = 1000 v_m / (1080 L): 15 cm at 3 km/h gives 18.52 r/min, n_b = 37.0 r/min.
    const double n = disc_speed_rpm(3.0, 0.15);
    EXPECT_NEAR(n, 1000.0 * 3.0 / (1080.0 * 0.15), 1e-12);
    EXPECT_NEAR(n, 18.52, 0.005);
    EXPECT_NEAR(2.0 * n, 37.0, 0.05);
    EXPECT_NEAR(3.0 * n, 55.56, 0.005);
    EXPECT_NEAR(cell_interval_s(n, 18), 0.18, 1e-12); // dt = L / v_m = 0.15 / (3 / 3.6)
    const auto k = derived_kinematics([] {
        auto s = default_scene(Device::horizontal_disc);
        s.horizontal_disc.operating.point = {3.0, std::nullopt, 0.15};
        return s;
    }());
    ASSERT_TRUE(k.ok());
    EXPECT_NEAR(k->meter_speed_rpm, 18.5185, 1e-4);
}

TEST(PickupFinger, LimitSpeedsReproduceThePrintedValues) {
    // D = 2 pi R / Z = 157.08 mm, d = 49.5 mm (whole tuber, largest size).
    const double d_splint = 2.0 * std::numbers::pi * 0.25 / 10.0;
    const double v_g = pickup_limit_speed_m_s(d_splint, 0.0495);
    EXPECT_NEAR(v_g, 1.6, 0.02);
    EXPECT_NEAR(v_g, 1.61332, 1e-5);
    const double v_m = pickup_limit_planter_speed_m_s(0.200, 10, v_g, 0.25);
    EXPECT_NEAR(v_m * 3.6, 7.4, 0.02);
}

TEST(PickupFinger, ClearingTrajectoryPassesBelowTheGuardUpTo50Deg) {
    const double v0 = 1.31, R = 0.25, xa = -0.130, ya = 0.110;
    for (double theta = 0.5; theta <= 50.0; theta += 0.5) {
        EXPECT_TRUE(clearing_passes_below_guard(theta * deg, v0, R, xa, ya)) << theta;
    }
    // Hand check at 50 deg: t = (R cos 50 + 0.13) / (v0 sin 50) = 0.28963 s,
    // y = R sin 50 + v0 t cos 50 - g t^2 / 2 = 0.02329 m < 0.110 m.
    EXPECT_FALSE(clearing_passes_below_guard(70.0 * deg, v0, R, xa, ya));
    const double limit = clearing_limit_angle_rad(v0, R, xa, ya) / deg;
    EXPECT_GE(limit, 50.0);
    EXPECT_LT(limit, 62.0); // our trajectory's boundary lies at about 59 deg (the study: 50)
}

TEST(PickupFinger, ThrownExtraClearsTheClampBehindAfterThetaBehind) {
    // Default geometry at the optimum 6 km/h, 200 mm spacing, 10 clamps: omega = 6 / 3.6 / (0.2 *
    // 10) * 2 pi = 5.23599 rad/s. The clamp behind: splint 214..286 mm from the shaft, 17.5 mm
    // either side of its centre line, one pitch (36 deg) behind. Independent hand computation (a
    // separate script, same flight x = r cos(theta) - v0 t sin(theta), y = r sin(theta) + v0 t
    // cos(theta) - g t^2 / 2, least distance to that rectangle while it turns two pitches): let go
    // at 272 mm the gap is 0.0 / 17.6 / 52.9 mm at 20 / 30 / 40 deg, at 250 mm 2.9 / 31.1 / 59.1.
    const double omega = 6.0 / 3.6 / 2.0 * 2.0 * std::numbers::pi;
    const double pitch = 36.0 * deg;
    const ClampOutline behind{0.214, 0.286, 0.0175};
    const auto gap_mm = [&](double r, double theta_deg) {
        return 1e3 *
               thrown_extra_gap_to_clamp_behind_m(theta_deg * deg, omega * r, r, pitch, behind);
    };
    EXPECT_NEAR(gap_mm(0.272, 20.0), 0.0, 0.1);
    EXPECT_NEAR(gap_mm(0.272, 30.0), 17.6, 0.1);
    EXPECT_NEAR(gap_mm(0.272, 40.0), 52.9, 0.1);
    EXPECT_NEAR(gap_mm(0.250, 20.0), 2.9, 0.1);
    EXPECT_NEAR(gap_mm(0.250, 30.0), 31.1, 0.1);
    EXPECT_NEAR(gap_mm(0.250, 40.0), 59.1, 0.1);
    // theta_behind for the largest default tuber (49.5 mm) let go at the outer end, 286 mm: 33.80
    // deg (the script's bisection); the gap there is the tuber's radius.
    const double behind_deg =
        clamp_behind_clear_angle_rad(omega * 0.286, 0.286, pitch, behind, 0.02475) / deg;
    EXPECT_NEAR(behind_deg, 33.80, 0.05);
    EXPECT_NEAR(gap_mm(0.286, behind_deg), 24.75, 0.05);
    // The window [theta_behind, theta_A] at 6 km/h: theta_A from the disc radius at omega R.
    const double limit_deg = clearing_limit_angle_rad(omega * 0.25, 0.25, -0.130, 0.110) / deg;
    EXPECT_NEAR(limit_deg, 59.16, 0.05);
    // The default rollers (the schema's middle 46 deg and the spacing either side) lie inside it.
    const PickupFingerGeometry g;
    EXPECT_GE(g.clearing_release_angle_deg - pickup_clearing_roller_spacing_deg, behind_deg);
    EXPECT_LE(g.clearing_release_angle_deg + pickup_clearing_roller_spacing_deg, limit_deg);
    EXPECT_NEAR(g.clearing_release_angle_deg, std::round(0.5 * (behind_deg + limit_deg)), 1e-12);
}

TEST(PickupFinger, LeafSpring) {
    // E = 206 GPa, I = 32 * 0.5^3 / 12 mm^4, b = 200 mm, k = 80 / 200 = 0.4, F = 1 N:
    // z = F b^3 k / (E I) (k^2/3 - k + 1) = 30.447 mm, theta1 = F b^2 k / (E I) (1 - k/2) = 0.18641
    // rad.
    const LeafSpringResponse r = leaf_spring(1.0, 0.200, 0.080, 206e9, 0.032, 0.0005);
    EXPECT_NEAR(r.tip_displacement_m, 0.0304466, 1e-6);
    EXPECT_NEAR(r.tip_rotation_rad, 0.186408, 1e-5);
    const LeafSpringResponse r2 = leaf_spring(2.0, 0.200, 0.080, 206e9, 0.032, 0.0005);
    EXPECT_NEAR(r2.tip_displacement_m, 2.0 * r.tip_displacement_m, 1e-12); // linear in F
}

TEST(OperatingPoint, TwoOfThree) {
    const OperatingValues a = operating_values({6.0, std::nullopt, 0.2}, 10);
    ASSERT_TRUE(a.ok);
    EXPECT_NEAR(a.meter_speed_rpm, 50.0, 1e-12); // 6 km/h, 0.2 m, 10 clamps
    const OperatingValues b = operating_values({std::nullopt, 50.0, 0.2}, 10);
    EXPECT_NEAR(b.planter_speed_m_s * 3.6, 6.0, 1e-12);
    EXPECT_FALSE(operating_values({6.0, std::nullopt, std::nullopt}, 10).ok);
    EXPECT_FALSE(operating_values({6.0, 55.0, 0.2}, 10).ok); // disagree by 10 %
    EXPECT_TRUE(operating_values({6.0, 50.2, 0.2}, 10).ok);  // within 1 %
    EXPECT_FALSE(operating_values({-1.0, 50.0, std::nullopt}, 10).ok);
}

TEST(SceneCheck, ReportsPathsOfBadValues) {
    auto s = default_scene(Device::pickup_finger);
    s.pickup_finger.geometry.splint_length_mm = -1.0;
    s.pickup_finger.operating.point = {6.0, std::nullopt, std::nullopt};
    const auto errors = check_scene(s);
    ASSERT_EQ(errors.size(), 2u);
    EXPECT_EQ(errors[0].path, "/pickup_finger/geometry/splint_length_mm");
    EXPECT_EQ(errors[1].path, "/pickup_finger/operating/point");
    for (Device d : sowsim::k_all_devices) {
        EXPECT_TRUE(check_scene(default_scene(d)).empty()) << device_name(d);
    }
}
