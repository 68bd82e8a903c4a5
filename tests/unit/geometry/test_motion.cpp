#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "sowsim/common/random.hpp"
#include "sowsim/geometry/motion.hpp"

using namespace sowsim::geometry;

namespace {
constexpr double kPi = std::numbers::pi;
constexpr double kDeg = kPi / 180.0;
} // namespace

TEST(Profile, PiecewiseLinearAngleEqualsTheAnalyticIntegral) {
    const auto p =
        PiecewiseLinearProfile::create({{0.0, 0.0}, {1.0, 2.0}, {3.0, 2.0}, {4.0, -1.0}}).value();
    EXPECT_DOUBLE_EQ(p.integral(0.5), 0.25); // omega = 2 t
    EXPECT_DOUBLE_EQ(p.integral(1.0), 1.0);
    EXPECT_DOUBLE_EQ(p.integral(3.0), 5.0);
    EXPECT_DOUBLE_EQ(p.integral(4.0), 5.0 + 0.5); // (2 + -1)/2 over 1 s
    EXPECT_DOUBLE_EQ(p.integral(6.0), 5.5 - 2.0); // constant -1 after the last point
    EXPECT_DOUBLE_EQ(p.integral(-1.0), 0.0);      // constant 0 before the first
    EXPECT_DOUBLE_EQ(p.value(3.5), 0.5);
    EXPECT_DOUBLE_EQ(p.slope(3.5), -3.0);
    // Against a fine midpoint rule at random times (the profile is exact, the rule converges).
    sowsim::RandomStream rng(1, 1);
    for (int i = 0; i < 20; ++i) {
        const double t = rng.uniform(0.0, 5.0);
        const int n = 200000;
        double sum = 0.0;
        for (int k = 0; k < n; ++k)
            sum += p.value((k + 0.5) * t / n) * t / n;
        EXPECT_NEAR(p.integral(t), sum, 1e-8);
    }
    // The integral starts at t = 0 even when the first point is later.
    const auto late = PiecewiseLinearProfile::create({{1.0, 3.0}, {2.0, 5.0}}).value();
    EXPECT_DOUBLE_EQ(late.integral(1.0), 3.0);
    EXPECT_DOUBLE_EQ(late.integral(2.0), 7.0);
    auto bad = PiecewiseLinearProfile::create({{0.0, 1.0}, {0.0, 2.0}});
    ASSERT_FALSE(bad.ok());
    EXPECT_NE(bad.error().message.find("point 1"), std::string::npos);
}

TEST(Profile, RateLimitedMotorRampsWithLatency) {
    // Miss-seeding compensation: n = 18.52 r/min doubled for one interval, alpha_max 40 rad/s^2.
    const double w = 18.52 * 2 * kPi / 60, alpha = 40.0, latency = 0.01;
    const auto p =
        PiecewiseLinearProfile::rate_limited(w, {{0.1, 2 * w}, {0.3, w}}, alpha, latency).value();
    EXPECT_DOUBLE_EQ(p.value(0.1 + latency), w);
    EXPECT_NEAR(p.value(0.1 + latency + 0.01), w + 0.4, 1e-12);
    EXPECT_NEAR(p.value(0.25), 2 * w, 1e-12);
    EXPECT_NEAR(p.value(0.3 + latency + 0.02), 2 * w - 0.8, 1e-12);
    EXPECT_NEAR(p.value(1.0), w, 1e-12);
    for (double t = 0.0; t < 1.0; t += 1e-3)
        EXPECT_LE(std::abs(p.slope(t)), alpha + 1e-9);
    // A command arriving mid-ramp redirects from the current value.
    const auto q =
        PiecewiseLinearProfile::rate_limited(0.0, {{0.0, 10.0}, {0.1, 0.0}}, 20.0).value();
    EXPECT_NEAR(q.value(0.1), 2.0, 1e-12);
    EXPECT_NEAR(q.value(0.15), 1.0, 1e-12);
    EXPECT_NEAR(q.value(0.2), 0.0, 1e-12);
    EXPECT_NEAR(q.integral(0.2), 0.2, 1e-12); // triangle of height 2 over 0.2 s
    EXPECT_FALSE(PiecewiseLinearProfile::rate_limited(0.0, {{0.0, 1.0}}, 0.0).ok());
}

TEST(RigidMotion, VelocityIsOmegaCrossRPlusV) {
    RotationSpec rot;
    rot.axis_point = {0.1, -0.2, 0.3};
    rot.axis_dir = {1, 2, 3};
    rot.omega_rad_s = PiecewiseLinearProfile::create({{0.0, 1.0}, {1.0, 3.0}}).value();
    const TranslationSpec tr{PiecewiseLinearProfile::constant(0.2),
                             PiecewiseLinearProfile::create({{0.0, 0.0}, {2.0, 1.0}}).value(),
                             PiecewiseLinearProfile::constant(-0.1)};
    const RigidMotion m = RigidMotion::create(rot, tr).value();
    const Vec3 axis = Vec3(1, 2, 3).normalized();
    sowsim::RandomStream rng(2, 2);
    for (int i = 0; i < 50; ++i) {
        const double t = rng.uniform(0.0, 1.5);
        const Vec3 x0(rng.uniform(-1, 1), rng.uniform(-1, 1), rng.uniform(-1, 1));
        const Vec3 x = m.pose(t).apply(x0);
        const double h = 1e-6;
        const Vec3 fd = (m.pose(t + h).apply(x0) - m.pose(t - h).apply(x0)) / (2 * h);
        const Vec3 v = m.velocity_at(t, x);
        EXPECT_LT((v - fd).norm(), 1e-7) << "t " << t;
        const Vec3 u(0.2 * t, t * t / 4, -0.1 * t);
        const Vec3 formula =
            m.angular_velocity(t).cross(x - rot.axis_point - u) + Vec3(0.2, t / 2, -0.1);
        EXPECT_LT((v - formula).norm(), 1e-12);
        EXPECT_LT((m.angular_velocity(t) - axis * rot.omega_rad_s.value(t)).norm(), 1e-15);
        // The rotation angle is the exact integral: t + t^2 up to 1 s, then 3 rad/s.
        EXPECT_NEAR(m.rotation_angle_rad(t), t <= 1.0 ? t + t * t : 2.0 + 3.0 * (t - 1.0), 1e-14);
    }
    // Axis point is fixed by a pure rotation.
    const RigidMotion spin = RigidMotion::rotating({1, 2, 3}, {0, 0, 1}, 2.0).value();
    EXPECT_LT((spin.pose(0.7).apply({1, 2, 3}) - Vec3(1, 2, 3)).norm(), 1e-15);
    EXPECT_LT((spin.pose(kPi / 4).apply({2, 2, 3}) - Vec3(1, 3, 3)).norm(), 1e-12); // quarter turn
    EXPECT_FALSE(RigidMotion::rotating({0, 0, 0}, {0, 0, 0}, 1.0).ok());
    EXPECT_TRUE(RigidMotion::stationary().is_stationary());
}

TEST(RigidMotion, FollowerOnARotatingPlate) {
    FollowerSpec f;
    f.law = finger_spoon_cam().value();
    f.direction = {1, 0, 0};
    RotationSpec rot;
    rot.axis_dir = {0, 0, 1};
    rot.omega_rad_s = AngularProfile::constant(30.5 * 2 * kPi / 60);
    const RigidMotion m = RigidMotion::create(rot, std::nullopt, f).value();
    for (double t = 0.0; t < 2.0; t += 0.0371) {
        const Vec3 x0(0.185, 0.0, 0.0);
        const Vec3 x = m.pose(t).apply(x0);
        const double h = 1e-6;
        const Vec3 fd = (m.pose(t + h).apply(x0) - m.pose(t - h).apply(x0)) / (2 * h);
        EXPECT_LT((m.velocity_at(t, x) - fd).norm(), 1e-6) << "t " << t;
        // Radius = 185 mm + cam displacement at the plate's own angle.
        EXPECT_NEAR(x.norm(), 0.185 + f.law.displacement_m(m.follower_phase_rad(t)), 1e-12);
    }
    FollowerSpec orphan;
    orphan.law = f.law;
    EXPECT_FALSE(RigidMotion::create(std::nullopt, std::nullopt, orphan).ok());
}

TEST(CamLaw, SegmentEndValuesAndContinuity) {
    const auto law = CamLaw::create({{CamSegmentKind::harmonic, 10, 40, 0.02},
                                     {CamSegmentKind::dwell, 60, 30, 0.0},
                                     {CamSegmentKind::cycloidal, 100, 60, -0.03},
                                     {CamSegmentKind::linear, 200, 100, 0.01}},
                                    0.005)
                         .value();
    auto at = [&](double deg) { return law.evaluate(deg * kDeg); };
    EXPECT_DOUBLE_EQ(at(10).s_m, 0.005);
    EXPECT_NEAR(at(50 - 1e-9).s_m, 0.025, 1e-12); // harmonic s(end) = rise
    EXPECT_NEAR(at(50 - 1e-9).ds_m_per_rad, 0.0, 1e-9);
    EXPECT_NEAR(at(30).ds_m_per_rad, 0.5 * 0.02 * kPi / (40 * kDeg), 1e-12);
    EXPECT_NEAR(at(100).ds_m_per_rad, 0.0, 1e-15);         // cycloidal s'(start) = 0
    EXPECT_NEAR(at(160 - 1e-9).ds_m_per_rad, 0.0, 1e-9);   // cycloidal s'(end) = 0
    EXPECT_NEAR(at(160 - 1e-9).d2s_m_per_rad2, 0.0, 1e-6); // and s''(end) = 0
    EXPECT_NEAR(at(160 - 1e-9).s_m, -0.005, 1e-12);
    EXPECT_NEAR(at(250).s_m, -0.0, 1e-12); // linear halfway: -0.005 + 0.005
    EXPECT_NEAR(at(250).ds_m_per_rad, 0.01 / (100 * kDeg), 1e-15);
    EXPECT_NEAR(at(370).s_m, 0.005, 1e-15); // periodic
    EXPECT_NEAR(at(-350).s_m, 0.005, 1e-15);
    // s continuous everywhere, ds its derivative (numerically) away from the linear ends.
    double prev = at(0).s_m;
    for (double d = 0.01; d < 360.0; d += 0.01) {
        const CamState s = at(d);
        EXPECT_LT(std::abs(s.s_m - prev), 1e-4 * 0.01 * 10) << d;
        prev = s.s_m;
        const double h = 1e-4;
        if (std::abs(d - 200) > 0.01 && std::abs(d - 300) > 0.01) {
            const double fd = (at(d + h).s_m - at(d - h).s_m) / (2 * h * kDeg);
            EXPECT_NEAR(s.ds_m_per_rad, fd, 1e-6) << d;
        }
    }
}

TEST(CamLaw, ValidationNamesTheSegment) {
    auto overlap = CamLaw::create(
        {{CamSegmentKind::harmonic, 0, 50, 0.01}, {CamSegmentKind::harmonic, 40, 10, -0.01}});
    ASSERT_FALSE(overlap.ok());
    EXPECT_NE(overlap.error().message.find("segment 1"), std::string::npos)
        << overlap.error().message;
    EXPECT_NE(overlap.error().message.find("overlaps"), std::string::npos);
    auto span = CamLaw::create(
        {{CamSegmentKind::harmonic, 0, 50, 0.01}, {CamSegmentKind::harmonic, 60, 0, -0.01}});
    ASSERT_FALSE(span.ok());
    EXPECT_NE(span.error().message.find("segment 1"), std::string::npos);
    auto open = CamLaw::create({{CamSegmentKind::linear, 0, 50, 0.01}});
    ASSERT_FALSE(open.ok());
    EXPECT_NE(open.error().message.find("does not close"), std::string::npos);
    auto dwell = CamLaw::create(
        {{CamSegmentKind::dwell, 0, 50, 0.01}, {CamSegmentKind::linear, 60, 10, -0.01}});
    ASSERT_FALSE(dwell.ok());
    EXPECT_NE(dwell.error().message.find("segment 0"), std::string::npos);
    auto wrap = CamLaw::create(
        {{CamSegmentKind::linear, 300, 50, 0.01}, {CamSegmentKind::linear, 340, 30, -0.01}});
    ASSERT_FALSE(wrap.ok());
    EXPECT_NE(wrap.error().message.find("segment 1"), std::string::npos);
    // Wrapping through 0 deg in travel order is fine.
    EXPECT_TRUE(CamLaw::create({{CamSegmentKind::linear, 340, 30, 0.01},
                                {CamSegmentKind::linear, 20, 30, -0.01}})
                    .ok());
}

TEST(CamLaw, PickupFingerSlidewayMatchesTheStudyFormulas) {
    const CamLaw law = pickup_finger_cam().value();
    // S1 = 70 (delta - 340)/10 mm over 340..350 deg.
    for (double d = 340.0; d < 350.0; d += 0.5)
        EXPECT_NEAR(law.displacement_m(d * kDeg), 0.070 * (d - 340) / 10, 1e-12);
    // S2 = 60 [1 - (delta-30)/15 + sin(2 pi (delta-30)/15)/(2 pi)] mm over 30..45 deg.
    for (double d = 30.0; d < 45.0; d += 0.5) {
        const double x = (d - 30) / 15;
        EXPECT_NEAR(law.displacement_m(d * kDeg),
                    0.060 * (1 - x + std::sin(2 * kPi * x) / (2 * kPi)), 1e-12)
            << d;
    }
    EXPECT_NEAR(law.displacement_m(355 * kDeg), 0.070, 1e-15); // drop gap
    EXPECT_NEAR(law.displacement_m(25 * kDeg), 0.060, 1e-15);  // fill gap
    EXPECT_NEAR(law.displacement_m(100 * kDeg), 0.0, 1e-15);   // clamped
}

TEST(CamLaw, FingerSpoonGrooveMatchesTheStudyFormulas) {
    const CamLaw law = finger_spoon_cam().value();
    EXPECT_NEAR(law.displacement_m(40 * kDeg), 0.008, 1e-15);  // filling: far dwell h1
    EXPECT_NEAR(law.displacement_m(120 * kDeg), 0.014, 1e-15); // clearing: h2
    // Cycloidal return S = h2 [1 - d/d2 + sin(2 pi d/d2)/(2 pi)], d2 = 55 deg, ending at 205 deg.
    for (double d = 0; d < 55; d += 1.0) {
        const double x = d / 55;
        EXPECT_NEAR(law.displacement_m((150 + d) * kDeg),
                    0.014 * (1 - x + std::sin(2 * kPi * x) / (2 * kPi)), 1e-12);
    }
    EXPECT_NEAR(law.displacement_m(250 * kDeg), 0.0, 1e-15); // guiding: clamped
    // Harmonic rise S = A [1 - cos(pi d/d3)]/2, d3 = 35 deg from 305 deg (A = h1, see motion.hpp).
    for (double d = 0; d < 35; d += 1.0)
        EXPECT_NEAR(law.displacement_m((305 + d) * kDeg), 0.008 * (1 - std::cos(kPi * d / 35)) / 2,
                    1e-12);
    // The study's printed amplitude r0 = 50 mm is expressible but cannot close the groove.
    FingerSpoonCamParams printed;
    printed.harmonic_rise_m = 0.050;
    EXPECT_FALSE(finger_spoon_cam(printed).ok());
    const auto harmonic_r0 = CamLaw::create(
        {{CamSegmentKind::harmonic, 0, 35, 0.050}, {CamSegmentKind::harmonic, 180, 35, -0.050}});
    ASSERT_TRUE(harmonic_r0.ok());
    EXPECT_NEAR(harmonic_r0->displacement_m(17.5 * kDeg), 0.025, 1e-12);
}

namespace {

// One clearing stroke: a harmonic rise of h over [30, 34] deg of phase and back over [34, 38].
CamLaw stroke_law(double h) {
    return CamLaw::create({{CamSegmentKind::harmonic, 30.0, 4.0, h},
                           {CamSegmentKind::harmonic, 34.0, 4.0, -h}},
                          0.0)
        .value();
}

} // namespace

// A part carried round the z axis at omega turns about its own (tangential) axis through q =
// (R, 0, 0), pushed by a lever of arm a: phi = asin(s / a). A point l along the radius from q is
// at ((R + l cos phi) cos theta, (R + l cos phi) sin theta, -l sin phi), theta = omega t; its
// velocity is that path's derivative and the angular velocity is omega e_z + phi' (-sin theta,
// cos theta, 0) with phi' = s' omega / sqrt(a^2 - s^2).
TEST(RigidMotion, BodyRotationAgainstItsClosedForm) {
    const double omega = 5.236, R = 0.25, a = 0.036, h = 0.00475, l = 0.03;
    RotationSpec rot;
    rot.axis_dir = {0, 0, 1};
    rot.omega_rad_s = AngularProfile::constant(omega);
    BodyRotationSpec b;
    b.axis_point = {R, 0, 0};
    b.axis_dir = {0, 2, 0}; // normalised by create
    b.law = stroke_law(h);
    b.lever_arm_m = a;
    const RigidMotion m = RigidMotion::create(rot, std::nullopt, std::nullopt, b).value();
    const double span = 4.0 * kDeg;
    int in_stroke = 0;
    for (double t = 0.0; t < 0.2; t += 0.00137) {
        const double theta = omega * t;
        double s = 0.0, ds = 0.0; // ds/dtheta
        if (theta > 30 * kDeg && theta < 38 * kDeg) {
            const bool rising = theta < 34 * kDeg;
            const double x = (theta - (rising ? 30 : 34) * kDeg) / span;
            s = rising ? 0.5 * h * (1 - std::cos(kPi * x)) : h - 0.5 * h * (1 - std::cos(kPi * x));
            ds = (rising ? 1 : -1) * 0.5 * h * kPi / span * std::sin(kPi * x);
            ++in_stroke;
        }
        const double phi = std::asin(s / a);
        const double phi_dot = ds * omega / std::sqrt(a * a - s * s);
        EXPECT_NEAR(m.rotation_angle_rad(t), theta, 1e-12);
        EXPECT_NEAR(m.rotation_rate_rad_s(t), omega, 1e-12);
        EXPECT_NEAR(m.body_rotation_angle_rad(t), phi, 1e-12) << "t " << t;
        EXPECT_NEAR(m.body_rotation_rate_rad_s(t), phi_dot, 1e-9) << "t " << t;

        const Vec3 x0(R + l, 0.0, 0.0);
        const double rr = R + l * std::cos(phi);
        const Vec3 x = m.pose(t).apply(x0);
        EXPECT_LT((x - Vec3(rr * std::cos(theta), rr * std::sin(theta), -l * std::sin(phi))).norm(),
                  1e-12)
            << "t " << t;
        const Vec3 v(-l * std::sin(phi) * phi_dot * std::cos(theta) - rr * omega * std::sin(theta),
                     -l * std::sin(phi) * phi_dot * std::sin(theta) + rr * omega * std::cos(theta),
                     -l * std::cos(phi) * phi_dot);
        EXPECT_LT((m.velocity_at(t, x) - v).norm(), 1e-9) << "t " << t;
        const Vec3 w(-phi_dot * std::sin(theta), phi_dot * std::cos(theta), omega);
        EXPECT_LT((m.angular_velocity(t) - w).norm(), 1e-9) << "t " << t;
        // The axis itself only rides on the carrier.
        EXPECT_LT(
            (m.pose(t).apply(b.axis_point) - R * Vec3(std::cos(theta), std::sin(theta), 0)).norm(),
            1e-12);
    }
    EXPECT_GT(in_stroke, 10);
    // At the top of the stroke the ends of a 72 mm part about its centre differ by 2 a sin(phi)
    // = 2 h in their distance to the carrier's plane.
    const double t_top = 34 * kDeg / omega;
    const Vec3 inner = m.pose(t_top).apply(Vec3(R - a, 0, 0));
    const Vec3 outer = m.pose(t_top).apply(Vec3(R + a, 0, 0));
    EXPECT_NEAR(inner.z() - outer.z(), 2 * h, 1e-12);
}

// Body rotation composed with a follower, a translation and a varying carrier speed: the velocity
// field and the angular velocity agree with finite differences of the pose.
TEST(RigidMotion, BodyRotationComposesWithFollowerAndTranslation) {
    RotationSpec rot;
    rot.axis_point = {0.01, -0.02, 0.0};
    rot.axis_dir = {0.2, 0.1, 1.0};
    rot.omega_rad_s = PiecewiseLinearProfile::create({{0.0, 3.0}, {0.3, 7.0}}).value();
    FollowerSpec f;
    f.law = stroke_law(0.004);
    f.direction = {1, 0, 0};
    f.phase_offset_rad = 0.2;
    BodyRotationSpec b;
    b.axis_point = {0.2, 0.01, 0.0};
    b.axis_dir = {0, 1, 0.3};
    b.law = stroke_law(0.006);
    b.lever_arm_m = 0.01;
    b.phase_offset_rad = 0.1;
    const RigidMotion m =
        RigidMotion::create(rot, TranslationSpec::constant({0.1, 0, -0.05}), f, b).value();
    const Vec3 x0(0.23, 0.02, 0.015);
    int turning = 0;
    for (double t = 0.0; t < 0.3; t += 0.0043) {
        const double hstep = 1e-6;
        const Pose p = m.pose(t), pa = m.pose(t + hstep), pb = m.pose(t - hstep);
        const Vec3 fd = (pa.apply(x0) - pb.apply(x0)) / (2 * hstep);
        EXPECT_LT((m.velocity_at(t, p.apply(x0)) - fd).norm(), 1e-6) << "t " << t;
        // omega from dq/dt = 0.5 (0, w) q.
        const Quat dq((pa.rotation.coeffs() - pb.rotation.coeffs()) / (2 * hstep));
        const Vec3 w_fd = 2.0 * (dq * p.rotation.conjugate()).vec();
        EXPECT_LT((m.angular_velocity(t) - w_fd).norm(), 1e-5) << "t " << t;
        turning += std::abs(m.body_rotation_rate_rad_s(t)) > 0.1 ? 1 : 0;
    }
    EXPECT_GT(turning, 3);
}

TEST(RigidMotion, BodyRotationRefusesWhatItCannotTurn) {
    RotationSpec rot;
    rot.omega_rad_s = AngularProfile::constant(1.0);
    BodyRotationSpec b;
    b.axis_dir = {0, 1, 0};
    b.law = stroke_law(0.005);
    b.lever_arm_m = 0.005; // s reaches the arm: the lever's dead point
    auto dead = RigidMotion::create(rot, std::nullopt, std::nullopt, b);
    ASSERT_FALSE(dead.ok());
    EXPECT_NE(dead.error().message.find("lever arm"), std::string::npos) << dead.error().message;
    b.lever_arm_m = 0.0;
    EXPECT_FALSE(RigidMotion::create(rot, std::nullopt, std::nullopt, b).ok());
    b.lever_arm_m = 0.02;
    b.axis_dir = Vec3::Zero();
    EXPECT_FALSE(RigidMotion::create(rot, std::nullopt, std::nullopt, b).ok());
    b.axis_dir = {0, 1, 0};
    EXPECT_FALSE(RigidMotion::create(std::nullopt, std::nullopt, std::nullopt, b).ok())
        << "no phase source";
    EXPECT_TRUE(RigidMotion::create(rot, std::nullopt, std::nullopt, b).ok());
    // A driver is a phase source of its own.
    b.driver_omega_rad_s = AngularProfile::constant(2.0);
    const RigidMotion driven =
        RigidMotion::create(std::nullopt, std::nullopt, std::nullopt, b).value();
    EXPECT_FALSE(driven.is_stationary());
    EXPECT_NEAR(driven.body_rotation_phase_rad(0.3), 0.6, 1e-15);
}
