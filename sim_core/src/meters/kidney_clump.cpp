#include "kidney_clump.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

namespace sowsim::meters::detail {
namespace {

constexpr double kPi = std::numbers::pi;
constexpr int kOutlineSamples = 2000;  // u samples for the shoulders' height
constexpr double kRingRadiusMin = 0.4; // ring radius / (T/2) at knob 0
constexpr double kSpineReachMin = 0.2; // spine reach / (a - T/2) at knob 0

double dent_profile(double xi) {
    const double q = 1.0 - xi * xi;
    return q > 0.0 ? q * q : 0.0;
}

// max over u of sqrt(1 - u^2) - k g(u / w): the shoulders' height over b for a dent k = delta / b
double shoulder_of(double k, double w) {
    double best = 0.0;
    for (int i = 0; i <= kOutlineSamples; ++i) {
        const double u = static_cast<double>(i) / kOutlineSamples;
        best = std::max(best, std::sqrt(1.0 - u * u) - k * dent_profile(u / w));
    }
    return best;
}

// k = delta / b that gives the bay kKidneyBayOfWidth W: (M - 1 + k) / (1 + M) = bay / W
double dent_ratio(double w) {
    double lo = 0.0, hi = 0.9;
    for (int it = 0; it < 50; ++it) {
        const double k = 0.5 * (lo + hi), m = shoulder_of(k, w);
        ((m - 1.0 + k) / (1.0 + m) < kKidneyBayOfWidth ? lo : hi) = k;
    }
    return 0.5 * (lo + hi);
}

struct Plan {
    double x = 0.0, y = 0.0;
};

Plan outline_point(const KidneyOutline& o, double theta) {
    const double u = std::cos(theta), s = std::sin(theta);
    return {o.a * u, s >= 0.0 ? o.plus(u) : -o.minus(u)};
}

std::vector<dem::ClumpSphere> place(const KidneyOutline& o, int spheres, double t) {
    // An odd ring: a sphere in the middle of the convex flank (-y) and none at the dent's bottom.
    int spine = std::max(1, spheres / 4);
    if ((spheres - spine) % 2 == 0)
        ++spine;
    const int ring = spheres - spine;
    std::vector<dem::ClumpSphere> out;
    out.reserve(static_cast<std::size_t>(spheres));
    const double reach = (kSpineReachMin + (1.0 - kSpineReachMin) * t) * std::max(0.0, o.a - o.c);
    // The spine on the undented ellipse's axis, lowered where its spheres would fill the dent
    // (c > b - delta: a draw barely wider than thick), as far as the convex flank leaves room.
    const double y_spine = -std::min(std::max(0.0, o.c - (o.b - o.dent)), std::max(0.0, o.b - o.c));
    for (int k = 0; k < spine; ++k) {
        const double x = spine == 1 ? 0.0 : reach * (-1.0 + 2.0 * k / (spine - 1));
        out.push_back({dem::Vec3(x, y_spine, 0.0), o.c});
    }
    const double r = o.c * (kRingRadiusMin + (1.0 - kRingRadiusMin) * t), h = 1e-6;
    for (int j = 0; j < ring; ++j) { // evenly in theta from the convex flank's middle
        const double theta = -0.5 * kPi + 2.0 * kPi * j / ring;
        const Plan p = outline_point(o, theta), p0 = outline_point(o, theta - h),
                   p1 = outline_point(o, theta + h);
        const double tx = p1.x - p0.x, ty = p1.y - p0.y, tn = std::hypot(tx, ty);
        const double nx = ty / tn, ny = -tx / tn; // outward: the counter-clockwise tangent turned
        out.push_back({dem::Vec3(p.x - r * nx, p.y - r * ny, 0.0), r});
    }
    return out;
}

} // namespace

double KidneyOutline::plus(double u) const {
    const double s = std::max(0.0, 1.0 - u * u);
    return std::max(0.0, b * std::sqrt(s) - dent * dent_profile(u / half_width_u));
}

double KidneyOutline::minus(double u) const {
    return b * std::sqrt(std::max(0.0, 1.0 - u * u));
}

KidneyOutline kidney_outline(const SeedSize& size) {
    static const double k = dent_ratio(kKidneyBayHalfWidth);
    static const double m = shoulder_of(k, kKidneyBayHalfWidth);
    KidneyOutline o;
    o.a = 0.5 * size.length_m;
    o.b = size.width_m / (1.0 + m);
    o.c = 0.5 * size.thickness_m;
    o.dent = k * o.b;
    return o;
}

double kidney_volume_m3(const SeedSize& size) {
    const KidneyOutline o = kidney_outline(size);
    // V = pi/2 a c [8/3 b - delta w int_-1^1 sqrt(1 - w^2 xi^2) (1 - xi^2)^2 dxi] (Simpson)
    const int n = 2000;
    const double w = o.half_width_u;
    double sum = 0.0;
    for (int i = 0; i <= n; ++i) {
        const double xi = -1.0 + 2.0 * i / n;
        const double f = std::sqrt(1.0 - w * w * xi * xi) * dent_profile(xi);
        sum += f * (i == 0 || i == n ? 1.0 : (i % 2 ? 4.0 : 2.0));
    }
    const double dent_integral = sum * (2.0 / n) / 3.0;
    return 0.5 * kPi * o.a * o.c * (8.0 / 3.0 * o.b - o.dent * w * dent_integral);
}

double kidney_bay_m(const SeedSize& size) {
    return kKidneyBayOfWidth * size.width_m;
}

std::vector<dem::ClumpSphere> kidney_clump(const SeedSize& size, int spheres, double t) {
    if (spheres < 6)
        return {};
    const KidneyOutline target = kidney_outline(size);
    KidneyOutline nominal = target;
    std::vector<dem::ClumpSphere> out;
    for (int it = 0; it < 100; ++it) {
        out = place(nominal, spheres, t);
        dem::Vec3 lo = dem::Vec3::Constant(1e300), hi = -lo;
        for (const auto& s : out) {
            lo = lo.cwiseMin(s.offset_m - dem::Vec3::Constant(s.radius_m));
            hi = hi.cwiseMax(s.offset_m + dem::Vec3::Constant(s.radius_m));
        }
        const double rx = size.length_m / (hi.x() - lo.x()), ry = size.width_m / (hi.y() - lo.y());
        if (std::abs(rx - 1.0) < 1e-12 && std::abs(ry - 1.0) < 1e-12) {
            const dem::Vec3 centre = 0.5 * (lo + hi);
            for (auto& s : out)
                s.offset_m -= centre;
            return out;
        }
        nominal.a *= rx;
        nominal.b *= ry;
        nominal.dent *= ry;
    }
    return out; // not converged: the caller's extents check refuses it
}

} // namespace sowsim::meters::detail
