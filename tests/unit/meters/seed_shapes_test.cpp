// Seed clumps fitted to every preset class: extents, union volume against the analytic shape's
// (checked here by an independent quadrature of each shape), mass through the density, principal
// inertia against the shape's, the kidney's concave flank, the cut tuber's flat face, the dent
// kernel's wedge, and a clump settling on a plane in the DEM engine.
#include "sowsim/analytic/seeds.hpp"
#include "sowsim/dem/simulation.hpp"
#include "sowsim/geometry/primitives.hpp"
#include "sowsim/meters/seed_shapes.hpp"

#include <Eigen/Eigenvalues>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

namespace {

using namespace sowsim;
using meters::SeedShape;
using meters::SeedSize;
namespace an = sowsim::analytic;
constexpr double kPi = 3.14159265358979323846;

struct Preset {
    std::string wire;
    an::SeedClass cls;
};

std::vector<Preset> presets() {
    auto one = [](const char* wire, an::SeedPopulation p) { return Preset{wire, p.classes[0]}; };
    return {one("ginseng_stratified", an::ginseng_population()),
            one("maize_flat_large", an::maize_population(an::MaizeClass::flat_large)),
            one("maize_flat_small", an::maize_population(an::MaizeClass::flat_small)),
            one("maize_round_large", an::maize_population(an::MaizeClass::round_large)),
            one("maize_round_small", an::maize_population(an::MaizeClass::round_small)),
            one("maize_dan_yu_508", an::maize_danyu508_population()),
            one("potato_whole", an::potato_population(an::PotatoCut::whole)),
            one("potato_cut_in_2", an::potato_population(an::PotatoCut::cut_in_2)),
            one("potato_cut_in_3", an::potato_population(an::PotatoCut::cut_in_3))};
}

SeedSize mean_size(const an::SeedClass& c) {
    return {c.length_mm.mean * 1e-3, c.width_mm.mean * 1e-3, c.thickness_mm.mean * 1e-3};
}

// max over u of (1 + beta u) sqrt(1 - u^2), by search (the library solves it in closed form)
double wedge_peak_by_search(double beta) {
    static double cached_beta = -1.0, cached_peak = 0.0;
    if (beta != cached_beta) {
        cached_peak = 0.0;
        for (int i = 0; i <= 20000; ++i) {
            const double q = -1.0 + i / 10000.0;
            cached_peak =
                std::max(cached_peak, (1 + beta * q) * std::sqrt(std::max(0.0, 1 - q * q)));
        }
        cached_beta = beta;
    }
    return cached_peak;
}

// The kidney as kidney_clump.hpp defines it: the ellipsoid a x b x c with its +y flank pressed in
// by delta (1 - xi^2)^2, xi = u / 0.35, the box L x W and the shoulders' chord W / 9 over the
// dent's bottom; b and delta found here by search.
double dent(double xi) {
    return std::abs(xi) < 1 ? (1 - xi * xi) * (1 - xi * xi) : 0.0;
}
struct KidneyReading {
    double b = 0, dent = 0;
};
KidneyReading kidney_reading(const SeedSize& s) {
    static double cached_w = -1;
    static double ratio_m = 0, ratio_k = 0; // shoulder height / b, delta / b
    if (cached_w != s.width_m) {
        auto shoulder = [](double k) {
            double m = 0;
            for (int i = 0; i <= 20000; ++i) {
                const double u = i / 20000.0;
                m = std::max(m, std::sqrt(1 - u * u) - k * dent(u / 0.35));
            }
            return m;
        };
        double lo = 0, hi = 0.9;
        for (int it = 0; it < 40; ++it) {
            const double k = 0.5 * (lo + hi), m = shoulder(k);
            ((m - 1 + k) / (1 + m) < 1.0 / 9.0 ? lo : hi) = k;
        }
        ratio_k = 0.5 * (lo + hi);
        ratio_m = shoulder(ratio_k);
        cached_w = s.width_m;
    }
    const double b = s.width_m / (1 + ratio_m);
    return {b, ratio_k * b};
}

// The shapes as the header of seed_shapes.cpp defines them, written out again here so that the
// volumes and moments are checked against an independent reading.
bool inside(SeedShape shape, const SeedSize& s, double x, double y, double z) {
    const double a = s.length_m / 2, b = s.width_m / 2, c = s.thickness_m / 2;
    const double u = x / a;
    switch (shape) {
    case SeedShape::kidney: {
        const KidneyReading k = kidney_reading(s);
        const double q = 1 - u * u;
        if (q <= 0)
            return false;
        const double half =
            y >= 0 ? k.b * std::sqrt(q) - k.dent * dent(u / 0.35) : k.b * std::sqrt(q);
        if (half <= 0 || std::abs(y) > half)
            return false;
        const double v = y / half;
        return z * z <= c * c * q * (1 - v * v);
    }
    case SeedShape::flat_kernel:
    case SeedShape::round_kernel: {
        const double beta = shape == SeedShape::flat_kernel ? 0.5 : 0.25;
        const double peak = wedge_peak_by_search(beta);
        const double v = y / b, r = 1 - u * u - v * v;
        return r >= 0 && std::abs(z) <= c / peak * (1 + beta * u) * std::sqrt(r);
    }
    case SeedShape::tuber_cut: {
        const double v = y / b, r = 1 - u * u - v * v;
        return r >= 0 && z >= 0 && z <= s.thickness_m * std::sqrt(r);
    }
    case SeedShape::ellipsoid:
    case SeedShape::tuber_whole:
        break;
    }
    return u * u + (y / b) * (y / b) + (z / c) * (z / c) <= 1.0;
}

struct ShapeMoments {
    double volume = 0.0;
    Eigen::Vector3d gyration = Eigen::Vector3d::Zero(); // principal inertia / mass, ascending
};

ShapeMoments quadrature(SeedShape shape, const SeedSize& s, int n = 120) {
    const Eigen::Vector3d lo(-s.length_m / 2, -s.width_m, -s.thickness_m);
    const Eigen::Vector3d hi(s.length_m / 2, s.width_m, s.thickness_m);
    const Eigen::Vector3d h = (hi - lo) / n;
    double v = 0;
    Eigen::Vector3d first = Eigen::Vector3d::Zero();
    Eigen::Matrix3d second = Eigen::Matrix3d::Zero();
    for (int i = 0; i < n; ++i)
        for (int j = 0; j < n; ++j)
            for (int k = 0; k < n; ++k) {
                const Eigen::Vector3d p =
                    lo + Eigen::Vector3d(i + 0.5, j + 0.5, k + 0.5).cwiseProduct(h);
                if (!inside(shape, s, p.x(), p.y(), p.z()))
                    continue;
                v += 1;
                first += p;
                second += p * p.transpose();
            }
    const double dv = h.prod();
    ShapeMoments m;
    m.volume = v * dv;
    const Eigen::Vector3d com = first / v;
    const Eigen::Matrix3d c = second / v - com * com.transpose();
    const Eigen::Matrix3d inertia = Eigen::Matrix3d::Identity() * c.trace() - c;
    m.gyration = Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(inertia).eigenvalues();
    return m;
}

Eigen::Vector3d extents(const std::vector<dem::ClumpSphere>& spheres) {
    Eigen::Vector3d lo = Eigen::Vector3d::Constant(1e9), hi = -lo;
    for (const auto& s : spheres) {
        lo = lo.cwiseMin(s.offset_m - Eigen::Vector3d::Constant(s.radius_m));
        hi = hi.cwiseMax(s.offset_m + Eigen::Vector3d::Constant(s.radius_m));
    }
    return hi - lo;
}

bool in_union(const std::vector<dem::ClumpSphere>& spheres, const Eigen::Vector3d& p) {
    for (const auto& s : spheres)
        if ((p - s.offset_m).norm() <= s.radius_m)
            return true;
    return false;
}

const std::vector<int>& counts() {
    static const std::vector<int> c = {1, 6, 8, 12};
    return c;
}

} // namespace

TEST(SeedShapes, ClassNamesMapToShapes) {
    EXPECT_EQ(meters::shape_of_class("ginseng_stratified"), SeedShape::kidney);
    EXPECT_EQ(meters::shape_of_class("ginseng stratified"), SeedShape::kidney);
    EXPECT_EQ(meters::shape_of_class("maize_flat_large"), SeedShape::flat_kernel);
    EXPECT_EQ(meters::shape_of_class("flat small"), SeedShape::flat_kernel);
    EXPECT_EQ(meters::shape_of_class("maize_round_large"), SeedShape::round_kernel);
    EXPECT_EQ(meters::shape_of_class("round small"), SeedShape::round_kernel);
    EXPECT_EQ(meters::shape_of_class("maize_dan_yu_508"), SeedShape::flat_kernel);
    EXPECT_EQ(meters::shape_of_class("Dan Yu 508"), SeedShape::flat_kernel);
    EXPECT_EQ(meters::shape_of_class("potato_whole"), SeedShape::tuber_whole);
    EXPECT_EQ(meters::shape_of_class("whole tuber"), SeedShape::tuber_whole);
    EXPECT_EQ(meters::shape_of_class("potato_cut_in_2"), SeedShape::tuber_cut);
    EXPECT_EQ(meters::shape_of_class("cut in 3"), SeedShape::tuber_cut);
    EXPECT_EQ(meters::shape_of_class("custom"), SeedShape::ellipsoid);
    EXPECT_EQ(meters::shape_of_class("lentil"), SeedShape::ellipsoid);
    EXPECT_STREQ(meters::to_string(SeedShape::kidney), "kidney");
}

TEST(SeedShapes, RefusesBadSizesAndCounts) {
    const SeedSize ok{0.01, 0.008, 0.005};
    EXPECT_FALSE(meters::fit_seed_clump(SeedShape::ellipsoid, {0.008, 0.01, 0.005}, 6).ok());
    EXPECT_FALSE(meters::fit_seed_clump(SeedShape::ellipsoid, {0.01, 0.008, 0.0}, 6).ok());
    EXPECT_FALSE(meters::fit_seed_clump(SeedShape::ellipsoid, {NAN, 0.008, 0.005}, 6).ok());
    auto zero = meters::fit_seed_clump(SeedShape::ellipsoid, ok, 0);
    ASSERT_FALSE(zero.ok());
    EXPECT_EQ(zero.error().code, ErrorCode::invalid_value);
    EXPECT_NE(zero.error().message.find("spheres"), std::string::npos);
    // Four spheres no larger than T/2 cannot hold a long flat kernel's volume: the error says
    // how many can (5 by the fit; the bound 4 (4/3 pi c^3) < 4/3 pi a b c_w already fails).
    const auto flat_small = presets()[2];
    auto four = meters::fit_seed_clump(SeedShape::flat_kernel, mean_size(flat_small.cls), 4);
    ASSERT_FALSE(four.ok());
    EXPECT_NE(four.error().message.find("at least 5"), std::string::npos) << four.error().message;
}

// The coarse clump that keeps the seed's thickness (fit_thickness_clump): three equal spheres of
// diameter T in the seed's L-W plane bound L x W x T exactly, two at the crown (+x) across the
// width and one at the tip; its volume is the spheres' union (the crown pair overlaps in a lens
// pi (4r + d)(2r - d)^2 / 12, d their distance; the tip sphere is clear of both), below the
// shape's, for a seed where fit_seed_clump refuses three spheres (it needs five to hold the
// volume, so three would have to be thicker than T). Two spheres span the length only; a seed
// no wider than thick gets a row; counts other than 2 and 3 and unordered sizes are refused.
TEST(SeedShapes, ThicknessClumpIsTheSeedsThicknessSpanningItsOutline) {
    const SeedSize s{12.35e-3, 9.24e-3, 4.70e-3}; // maize flat large at its mean size
    const double r = 0.5 * s.thickness_m;
    auto fit = meters::fit_thickness_clump(SeedShape::flat_kernel, s, 3);
    ASSERT_TRUE(fit.ok()) << fit.error().message;
    const auto extents = [](const std::vector<dem::ClumpSphere>& spheres) {
        dem::Vec3 lo = dem::Vec3::Constant(1e9), hi = dem::Vec3::Constant(-1e9);
        for (const auto& x : spheres) {
            lo = lo.cwiseMin(x.offset_m - dem::Vec3::Constant(x.radius_m));
            hi = hi.cwiseMax(x.offset_m + dem::Vec3::Constant(x.radius_m));
        }
        return dem::Vec3(hi - lo);
    };
    const auto& sp = fit.value().spheres;
    ASSERT_EQ(sp.size(), 3u);
    int crown = 0;
    for (const auto& x : sp) {
        EXPECT_DOUBLE_EQ(x.radius_m, r);
        EXPECT_DOUBLE_EQ(x.offset_m.z(), 0.0);
        crown += x.offset_m.x() > 0.0 ? 1 : 0;
    }
    EXPECT_EQ(crown, 2);
    const dem::Vec3 e = extents(sp);
    EXPECT_NEAR(e.x(), s.length_m, 1e-12);
    EXPECT_NEAR(e.y(), s.width_m, 1e-12);
    EXPECT_NEAR(e.z(), s.thickness_m, 1e-12);
    const double d = s.width_m - s.thickness_m; // the crown pair's centres, 2 (W/2 - r) apart
    ASSERT_LT(d, 2.0 * r);
    const double lens = kPi * (4.0 * r + d) * (2.0 * r - d) * (2.0 * r - d) / 12.0;
    const double union_volume = 3.0 * 4.0 / 3.0 * kPi * r * r * r - lens;
    EXPECT_NEAR(fit.value().clump_volume_m3 / union_volume, 1.0, 0.01);
    const double ratio = fit.value().clump_volume_m3 / fit.value().shape_volume_m3;
    std::printf("flat large thickness clump: %.1f mm3 of the shape's %.1f mm3 (%.1f %%)\n",
                1e9 * fit.value().clump_volume_m3, 1e9 * fit.value().shape_volume_m3,
                100.0 * ratio);
    EXPECT_GT(ratio, 0.6);
    EXPECT_LT(ratio, 0.7);
    EXPECT_FALSE(meters::fit_seed_clump(SeedShape::flat_kernel, s, 3).ok());

    auto two = meters::fit_thickness_clump(SeedShape::flat_kernel, s, 2);
    ASSERT_TRUE(two.ok());
    ASSERT_EQ(two.value().spheres.size(), 2u);
    EXPECT_NEAR(extents(two.value().spheres).x(), s.length_m, 1e-12);
    EXPECT_NEAR(extents(two.value().spheres).y(), s.thickness_m, 1e-12);

    auto row = meters::fit_thickness_clump(SeedShape::ellipsoid, {9e-3, 4e-3, 4e-3}, 3);
    ASSERT_TRUE(row.ok());
    ASSERT_EQ(row.value().spheres.size(), 3u);
    EXPECT_NEAR(extents(row.value().spheres).x(), 9e-3, 1e-12);
    EXPECT_NEAR(extents(row.value().spheres).y(), 4e-3, 1e-12);

    for (int bad : {1, 4}) {
        auto f = meters::fit_thickness_clump(SeedShape::flat_kernel, s, bad);
        ASSERT_FALSE(f.ok());
        EXPECT_EQ(f.error().fields.front().path, "/spheres") << f.error().message;
    }
    auto unordered = meters::fit_thickness_clump(SeedShape::flat_kernel, {4e-3, 9e-3, 12e-3}, 3);
    ASSERT_FALSE(unordered.ok());
    EXPECT_EQ(unordered.error().fields.front().path, "/size");
}

// A seed drawn thin from its class (flat large, W and T 2.5 sd from the mean) cannot hold its
// volume in 8 spheres no larger than T/2; the near fit takes the nearest count that can.
TEST(SeedShapes, ThinDrawnSeedTakesTheNearestCountThatFits) {
    const SeedSize thin{10.28e-3, 6.94e-3, 2.53e-3};
    auto eight = meters::fit_seed_clump(SeedShape::flat_kernel, thin, 8);
    ASSERT_FALSE(eight.ok());
    EXPECT_NE(eight.error().message.find("use at least 12"), std::string::npos)
        << eight.error().message;
    auto near = meters::fit_seed_clump_near(SeedShape::flat_kernel, thin, 8);
    ASSERT_TRUE(near.ok()) << near.error().message;
    EXPECT_GE(near->spheres.size(), 12u);
    EXPECT_NEAR(near->clump_volume_m3 / near->shape_volume_m3, 1.0, 0.03);
    const Eigen::Vector3d e = extents(near->spheres);
    EXPECT_NEAR(e.x() / thin.length_m, 1.0, 0.02);
    EXPECT_NEAR(e.y() / thin.width_m, 1.0, 0.02);
    EXPECT_NEAR(e.z() / thin.thickness_m, 1.0, 0.02);
    // a count that fits is kept as asked
    auto mean = meters::fit_seed_clump_near(SeedShape::flat_kernel, mean_size(presets()[1].cls), 8);
    ASSERT_TRUE(mean.ok());
    EXPECT_EQ(mean->spheres.size(), 8u);
    // sizes out of order are still refused, not searched
    EXPECT_FALSE(
        meters::fit_seed_clump_near(SeedShape::flat_kernel, {0.005, 0.006, 0.004}, 8).ok());
    // a cap below the count the seed needs gives the count error; at the count it fits
    const int need = static_cast<int>(near->spheres.size());
    auto capped = meters::fit_seed_clump_near(SeedShape::flat_kernel, thin, 8, need - 1);
    ASSERT_FALSE(capped.ok());
    EXPECT_EQ(capped.error().fields.front().path, "/spheres");
    auto at_cap = meters::fit_seed_clump_near(SeedShape::flat_kernel, thin, 8, need);
    ASSERT_TRUE(at_cap.ok()) << at_cap.error().message;
    EXPECT_EQ(static_cast<int>(at_cap->spheres.size()), need);
}

// Volume, extents, mass and inertia for every preset class at its mean size.
TEST(SeedShapes, EveryPresetClassFitsVolumeExtentsMassAndInertia) {
    for (const auto& p : presets()) {
        const SeedShape shape = meters::shape_of_class(p.wire);
        const SeedSize size = mean_size(p.cls);
        const ShapeMoments shape_m = quadrature(shape, size);
        for (int n : counts()) {
            SCOPED_TRACE(p.wire + " n=" + std::to_string(n));
            auto fit = meters::fit_seed_clump(shape, size, n);
            ASSERT_TRUE(fit.ok()) << fit.error().message;
            ASSERT_EQ(static_cast<int>(fit->spheres.size()), n);
            // the stated shape volume agrees with the quadrature of the shape itself
            EXPECT_NEAR(fit->shape_volume_m3 / shape_m.volume, 1.0, 0.01);
            auto t = dem::ClumpTemplate::create(fit->spheres, 1.0, 400);
            ASSERT_TRUE(t.ok());
            EXPECT_NEAR(t->volume_m3() / fit->clump_volume_m3, 1.0, 1e-9);
            EXPECT_NEAR(fit->clump_volume_m3 / fit->shape_volume_m3, 1.0, 0.03);
            const Eigen::Vector3d e = extents(fit->spheres);
            if (n == 1) {
                const double d = std::cbrt(6.0 * fit->shape_volume_m3 / kPi);
                EXPECT_NEAR(e.x() / d, 1.0, 1e-12);
            } else {
                EXPECT_NEAR(e.x() / size.length_m, 1.0, 0.02);
                EXPECT_NEAR(e.y() / size.width_m, 1.0, 0.02);
                EXPECT_NEAR(e.z() / size.thickness_m, 1.0, 0.02);
            }
            // mass through the density: the 1000-seed mass / 1000
            const double mass_kg = p.cls.mass_g.mean * 1e-3;
            const double rho = meters::seed_density_kg_m3(*fit, mass_kg);
            auto massive = dem::ClumpTemplate::create(fit->spheres, rho, 400);
            ASSERT_TRUE(massive.ok());
            EXPECT_NEAR(massive->mass_kg() / mass_kg, 1.0, 1e-9);
            // a density, not a unit slip (the printed mass and sizes of maize round small give
            // 3340 kg/m^3)
            EXPECT_GT(rho, 300.0);
            EXPECT_LT(rho, 4000.0);
            // principal radii of gyration^2 against the shape's; one sphere only matches the
            // mean (trace), the clumps each axis within 12 %
            const Eigen::Vector3d g = t->principal_inertia_kg_m2() / t->mass_kg();
            std::printf(
                "%-19s n=%2d volume %+6.2f %% extents %+6.3f %+6.3f %+6.3f %% "
                "gyration %+5.1f %+5.1f %+5.1f %%\n",
                p.wire.c_str(), n, 100 * (fit->clump_volume_m3 / fit->shape_volume_m3 - 1),
                100 * (e.x() / size.length_m - 1), 100 * (e.y() / size.width_m - 1),
                100 * (e.z() / size.thickness_m - 1), 100 * (g[0] / shape_m.gyration[0] - 1),
                100 * (g[1] / shape_m.gyration[1] - 1), 100 * (g[2] / shape_m.gyration[2] - 1));
            if (n == 1) { // the volume-equivalent sphere: 2/5 r^2 about every axis
                const double r = fit->spheres[0].radius_m;
                for (int k = 0; k < 3; ++k)
                    EXPECT_NEAR(g[k] / (0.4 * r * r), 1.0, 1e-3);
            } else {
                // Two rows of spheres no larger than T/2 put a flat kernel's mass towards its
                // rim: the maize clumps are up to 55 % harder to turn than the shape at n = 6 and
                // up to 32 % at n >= 8; kidney within 13 %, tubers within 8 % (measured).
                const bool tuber = shape == SeedShape::tuber_whole || shape == SeedShape::tuber_cut;
                const double tol = tuber ? 0.08 : (n < 8 ? 0.60 : 0.35);
                for (int k = 0; k < 3; ++k)
                    EXPECT_NEAR(g[k] / shape_m.gyration[k], 1.0, tol) << "axis " << k;
            }
        }
    }
}

// The analytic ellipsoid's inertia m (b^2 + c^2) / 5 etc. for the whole tuber, checked in closed
// form (and so the quadrature above is checked too).
TEST(SeedShapes, WholeTuberInertiaMatchesTheEllipsoid) {
    const SeedSize s = mean_size(presets()[6].cls);
    const double a = s.length_m / 2, b = s.width_m / 2, c = s.thickness_m / 2;
    const Eigen::Vector3d expect((b * b + c * c) / 5, (a * a + c * c) / 5, (a * a + b * b) / 5);
    const ShapeMoments q = quadrature(SeedShape::tuber_whole, s);
    for (int k = 0; k < 3; ++k)
        EXPECT_NEAR(q.gyration[k] / expect[k], 1.0, 0.01);
    auto fit = meters::fit_seed_clump(SeedShape::tuber_whole, s, 8);
    ASSERT_TRUE(fit.ok());
    auto t = dem::ClumpTemplate::create(fit->spheres, 1.0, 400);
    ASSERT_TRUE(t.ok());
    const Eigen::Vector3d g = t->principal_inertia_kg_m2() / t->mass_kg();
    for (int k = 0; k < 3; ++k)
        EXPECT_NEAR(g[k] / expect[k], 1.0, 0.08) << "axis " << k;
}

// A point of the convex hull outside the clump: the chord between the highest points (+y) of the
// two halves passes over the bay at x = 0, deeper than the scallops between spheres. The analytic
// kidney's bay is W / 9 = 0.52 mm deep on the mean seed; the plain ellipsoid's clump has none.
// flank -1 reads the other (convex) flank, the clump mirrored across y = 0.
double bay_depth_m(SeedShape shape, const SeedSize& s, double flank = 1.0) {
    auto fit = meters::fit_seed_clump(shape, s, 8);
    EXPECT_TRUE(fit.ok());
    if (!fit.ok())
        return 0.0;
    for (auto& sp : fit->spheres)
        sp.offset_m.y() *= flank;
    Eigen::Vector3d left(0, -1e9, 0), right(0, -1e9, 0);
    double top_at_middle = -1e9; // the union's highest point on the line x = 0, z = 0
    for (const auto& sp : fit->spheres) {
        const Eigen::Vector3d top = sp.offset_m + Eigen::Vector3d(0, sp.radius_m, 0);
        Eigen::Vector3d& side = sp.offset_m.x() < 0 ? left : right;
        if (top.y() > side.y())
            side = top;
        const double h2 = sp.radius_m * sp.radius_m - sp.offset_m.x() * sp.offset_m.x() -
                          sp.offset_m.z() * sp.offset_m.z();
        if (h2 > 0)
            top_at_middle = std::max(top_at_middle, sp.offset_m.y() + std::sqrt(h2));
    }
    const double w = -left.x() / (right.x() - left.x()); // the chord's point at x = 0
    const Eigen::Vector3d chord = left + w * (right - left);
    EXPECT_FALSE(in_union(fit->spheres, chord) && shape == SeedShape::kidney && flank > 0);
    return chord.y() - top_at_middle;
}

TEST(SeedShapes, KidneyHasAConcaveFlank) {
    const SeedSize s = mean_size(presets()[0].cls);
    const double kidney = bay_depth_m(SeedShape::kidney, s);
    const double convex = bay_depth_m(SeedShape::kidney, s, -1.0);
    const double plain = bay_depth_m(SeedShape::ellipsoid, s);
    std::printf("bay depth at x = 0: kidney %.3f mm (its other flank %.3f), ellipsoid %.3f mm\n",
                kidney * 1e3, convex * 1e3, plain * 1e3);
    EXPECT_GT(kidney, 0.45e-3);
    EXPECT_LT(convex, 0.2e-3); // one concave flank: the other is convex, as the ellipsoid's
    EXPECT_LT(plain, 0.2e-3);
}

// A ginseng draw barely wider than thick (W/T = 1.05; the cell wheel's dem_fine job drew it at
// seed 0): spheres of radius T/2 leave little room for the dent (with the old bent kidney every
// count from 5 to 24 was refused). Its clump keeps the volume and extents and a shallower bay,
// its spine as near the mid-line as the convex flank allows.
TEST(SeedShapes, NearRoundKidneyDrawFitsWithAShallowerBay) {
    const SeedSize s{5.43e-3, 3.48e-3, 3.30e-3};
    auto fit = meters::fit_seed_clump(SeedShape::kidney, s, 8);
    ASSERT_TRUE(fit.ok()) << fit.error().message;
    EXPECT_NEAR(fit->clump_volume_m3 / fit->shape_volume_m3, 1.0, 0.03);
    const Eigen::Vector3d e = extents(fit->spheres);
    EXPECT_NEAR(e.x() / s.length_m, 1.0, 0.02);
    EXPECT_NEAR(e.y() / s.width_m, 1.0, 0.02);
    EXPECT_NEAR(e.z() / s.thickness_m, 1.0, 0.02);
    const double bay = bay_depth_m(SeedShape::kidney, s);
    std::printf("near-round kidney: bay depth %.3f mm (mean-size kidney > 0.45)\n", bay * 1e3);
    EXPECT_GT(bay, 0.0);
    EXPECT_LT(bay, 0.45e-3);
    auto near = meters::fit_seed_clump_near(SeedShape::kidney, s, 8, 24);
    ASSERT_TRUE(near.ok()) << near.error().message;
    EXPECT_EQ(near->spheres.size(), 8u);
}

// The cut tuber's spheres share the tangent plane z = -T/2 (the cut face); the dent kernel is
// thicker at the crown (+x) than at the tip.
TEST(SeedShapes, CutFaceIsFlatAndDentKernelIsAWedge) {
    auto cut = meters::fit_seed_clump(SeedShape::tuber_cut, mean_size(presets()[7].cls), 8);
    ASSERT_TRUE(cut.ok());
    const double face = -0.5 * presets()[7].cls.thickness_mm.mean * 1e-3;
    for (const auto& sp : cut->spheres)
        EXPECT_NEAR(sp.offset_m.z() - sp.radius_m, face, 1e-12);
    auto whole = meters::fit_seed_clump(SeedShape::tuber_whole, mean_size(presets()[7].cls), 8);
    ASSERT_TRUE(whole.ok());
    int on_face = 0;
    for (const auto& sp : whole->spheres)
        on_face += std::abs(sp.offset_m.z() - sp.radius_m - face) < 1e-9;
    EXPECT_LT(on_face, 8);

    auto wedge = meters::fit_seed_clump(SeedShape::flat_kernel, mean_size(presets()[1].cls), 8);
    ASSERT_TRUE(wedge.ok());
    double crown = 0, tip = 0;
    for (const auto& sp : wedge->spheres)
        (sp.offset_m.x() > 0 ? crown : tip) += sp.radius_m * sp.radius_m * sp.radius_m;
    EXPECT_GT(crown, 1.2 * tip);
}

// A clump dropped onto a plane comes to rest on it: kinetic energy -> 0, the plane carries the
// weight, and the lowest sphere point sits below the plane by no more than the Hertz overlap of
// the whole weight on the smallest sphere.
TEST(SeedShapes, ClumpSettlesOnAPlane) {
    for (int pick : {0, 1, 4, 7}) {
        const Preset p = presets()[pick];
        SCOPED_TRACE(p.wire);
        const SeedSize size = mean_size(p.cls);
        auto fit = meters::fit_seed_clump(meters::shape_of_class(p.wire), size, 8);
        ASSERT_TRUE(fit.ok()) << fit.error().message;
        const double mass_kg = p.cls.mass_g.mean * 1e-3;
        const double rho = meters::seed_density_kg_m3(*fit, mass_kg);
        auto t = dem::ClumpTemplate::create(fit->spheres, rho, 400);
        ASSERT_TRUE(t.ok());

        dem::MaterialTable mats;
        const dem::Material seed_mat{"seed", rho, 1.0e7, 0.3};
        const dem::Material steel{"steel", 7800.0, 7.0e10, 0.3};
        auto seed = mats.add(seed_mat);
        auto wall = mats.add(steel);
        mats.set_pair(seed, seed, {0.3, 0.5, 0.05});
        mats.set_pair(seed, wall, {0.3, 0.5, 0.05});
        mats.set_pair(wall, wall, {0.3, 0.5, 0.05});

        const double r_min = t->min_radius_m();
        dem::SimulationConfig cfg;
        cfg.dt_s = 0.2 * dem::rayleigh_time_s(r_min, seed_mat);
        cfg.domain = {dem::Vec3::Constant(-4 * size.length_m),
                      dem::Vec3::Constant(4 * size.length_m)};
        cfg.skin_m = 0.2 * r_min;
        cfg.threads = 1;
        cfg.sample_every = 0;
        cfg.time_step_limits.max_impact_speed_m_s = 0.5; // dropped from 2 % of T
        auto sim = dem::Simulation::create(cfg, mats);
        ASSERT_TRUE(sim.ok()) << sim.error().message;
        dem::WallOptions wo;
        wo.material = wall;
        auto floor =
            sim->add_plane(*geometry::Plane::create(dem::Vec3::Zero(), dem::Vec3::UnitZ()), wo);
        ASSERT_TRUE(floor.ok());
        auto ti = sim->add_template(*t);
        ASSERT_TRUE(ti.ok());
        // lying on its flat side, tilted a little, lowest point 2 % of T above the plane
        const dem::Quat tilt(Eigen::AngleAxisd(0.15, dem::Vec3(1, 1, 0).normalized()));
        double lowest = 1e9;
        for (const auto& sp : fit->spheres)
            lowest =
                std::min(lowest, (tilt * (sp.offset_m - t->centre_of_mass_m())).z() - sp.radius_m);
        dem::ClumpSpec spec;
        spec.clump = *ti;
        spec.material = seed;
        spec.orientation = tilt;
        spec.position_m = dem::Vec3(0, 0, -lowest + 0.02 * size.thickness_m);
        auto id = sim->add_clump(spec);
        ASSERT_TRUE(id.ok()) << id.error().message;
        EXPECT_NEAR(sim->mass(*id) / mass_kg, 1.0, 1e-9);

        const double weight = mass_kg * 9.81;
        const double ke_scale = weight * size.thickness_m;
        const std::int64_t chunk =
            std::max<std::int64_t>(1000, static_cast<std::int64_t>(0.01 / cfg.dt_s));
        bool rest = false;
        for (int k = 0; k < 200 && !rest; ++k) {
            auto run = sim->run(chunk);
            ASSERT_TRUE(run.ok()) << run.error().message;
            rest = sim->energies().kinetic_j() < 1e-9 * ke_scale && sim->time_s() > 0.1;
        }
        ASSERT_TRUE(rest) << "kinetic energy " << sim->energies().kinetic_j() << " J after "
                          << sim->time_s() << " s";
        const auto load = sim->wall_load(*floor);
        EXPECT_NEAR(-load.force_n.z() / weight, 1.0, 0.01);
        EXPECT_GE(load.contacts, 2);

        const dem::Quat q = sim->orientation(*id);
        const dem::Vec3 c = sim->position(*id);
        double z_low = 1e9;
        for (const auto& sp : t->spheres())
            z_low = std::min(z_low, (c + q * sp.offset_m).z() - sp.radius_m);
        const double e1 = seed_mat.youngs_modulus_pa(), e2 = steel.youngs_modulus_pa();
        const double e_star = 1.0 / ((1 - 0.09) / e1 + (1 - 0.09) / e2);
        const double overlap_max =
            std::pow(3.0 * weight / (4.0 * e_star * std::sqrt(r_min)), 2.0 / 3.0);
        EXPECT_LT(z_low, 0.0);
        EXPECT_GT(z_low, -overlap_max);
    }
}
