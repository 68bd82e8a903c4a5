// The angle-of-repose read-out (fit_repose_angle) on synthetic heaps whose angle is known.
#include "sowsim/common/random.hpp"
#include "sowsim/meters/angle_of_repose.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <vector>

using namespace sowsim;
using namespace sowsim::meters;

namespace {

constexpr double kD = 0.0045; // seed diameter
constexpr double kR = 0.5 * kD;

struct Heap {
    std::vector<dem::Vec3> c;
    std::vector<double> r;
    void add(double rho, double phi, double z) {
        c.emplace_back(rho * std::cos(phi), rho * std::sin(phi), z);
        r.push_back(kR);
    }
};

// A cone of foot radius foot_m and angle theta: spheres whose centres lie on its surface, spheres
// inside it at least one radius below, and a ring of single seeds rolled out on the plate.
Heap cone(double theta_deg, double foot_m, std::uint64_t seed) {
    const double t = std::tan(theta_deg * std::numbers::pi / 180.0);
    RandomStream rng(seed, 1);
    Heap h;
    for (int i = 0; i < 30000; ++i) {
        const double rho = foot_m * std::sqrt(rng.uniform()), phi = rng.uniform(0.0, 6.283185);
        const double surface = kR + (foot_m - rho) * t;
        h.add(rho, phi, surface);
        if (i % 3 == 0 && surface > 3.0 * kR)
            h.add(rho, phi, rng.uniform(kR, surface - 2.0 * kR));
    }
    for (int i = 0; i < 400; ++i)
        h.add(foot_m + rng.uniform(0.0, 10.0 * kD), rng.uniform(0.0, 6.283185), kR);
    return h;
}

} // namespace

TEST(ReposeFit, RecoversTheAngleOfASyntheticConeExactly) {
    for (double theta : {12.0, 30.05, 42.0}) {
        const double foot = 0.060;
        Heap h = cone(theta, foot, 7);
        auto f = fit_repose_angle(h.c, h.r, dem::Vec3::Zero(), kD);
        ASSERT_TRUE(f) << f.error().message;
        ASSERT_EQ(f->sectors.size(), 8u) << f->note;
        ASSERT_TRUE(f->angle_deg.has_value());
        EXPECT_NEAR(*f->angle_deg, theta, 1e-9);
        EXPECT_NEAR(f->sector_mean_angle_deg, theta, 1e-9);
        EXPECT_LT(f->angle_sd_deg, 1e-9);
        EXPECT_GE(f->pooled_points, 3 * 8);
        for (const auto& s : f->sectors) {
            EXPECT_NEAR(s.angle_deg, theta, 1e-9) << "sector " << s.azimuth_deg;
            EXPECT_LT(s.rms_residual_m, 1e-12);
            EXPECT_GE(s.points, 3);
            // the fit stays between the exclusions: 2 d off the apex and off the foot
            EXPECT_GE(s.r_from_m, 2.0 * kD);
            EXPECT_LE(s.r_to_m, s.foot_radius_m - 2.0 * kD + 1e-12);
        }
        // The foot: where the surface top 2r + (foot - rho) tan(theta) falls under 1.5 d, within
        // a bin.
        const double t = std::tan(theta * std::numbers::pi / 180.0);
        const double expected_foot = foot - 0.5 * kD / t;
        EXPECT_NEAR(f->foot_radius_m, expected_foot, kD) << theta;
        EXPECT_NEAR(f->heap_height_m, 2.0 * kR + foot * t, 0.02 * foot * t);
    }
}

TEST(ReposeFit, ASpreadLayerHasNoAngle) {
    Heap h;
    RandomStream rng(3, 1);
    for (int i = 0; i < 3000; ++i)
        h.add(0.08 * std::sqrt(rng.uniform()), rng.uniform(0.0, 6.283185), kR);
    auto f = fit_repose_angle(h.c, h.r, dem::Vec3::Zero(), kD);
    ASSERT_TRUE(f) << f.error().message;
    EXPECT_FALSE(f->angle_deg.has_value());
    EXPECT_EQ(f->sectors_not_fitted, 8);
    EXPECT_NE(f->note.find("no heap"), std::string::npos) << f->note;
    EXPECT_NEAR(f->heap_height_m, kD, 1e-12);
    EXPECT_FALSE(f->height_angle_deg.has_value());
}

TEST(ReposeFit, RefusesBadInputNamingTheField) {
    const std::vector<dem::Vec3> c{dem::Vec3(0.0, 0.0, kR), dem::Vec3(0.01, 0.0, kR)};
    const std::vector<double> r{kR};
    auto a = fit_repose_angle(c, r, dem::Vec3::Zero(), kD);
    ASSERT_FALSE(a);
    EXPECT_EQ(a.error().code, ErrorCode::invalid_value);
    EXPECT_EQ(a.error().fields.at(0).path, "/fit/radii");

    const std::vector<double> r2{kR, kR};
    ReposeFitOptions o;
    o.azimuth_sectors = 0;
    auto b = fit_repose_angle(c, r2, dem::Vec3::Zero(), kD, o);
    ASSERT_FALSE(b);
    EXPECT_EQ(b.error().fields.at(0).path, "/fit/azimuth_sectors");

    auto e = fit_repose_angle({}, {}, dem::Vec3::Zero(), kD);
    ASSERT_FALSE(e);
    EXPECT_EQ(e.error().fields.at(0).path, "/fit/centres");

    auto d = fit_repose_angle(c, r2, dem::Vec3::Zero(), -1.0);
    ASSERT_FALSE(d);
    EXPECT_EQ(d.error().fields.at(0).path, "/fit/seed_diameter_m");
}
