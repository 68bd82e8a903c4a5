// Repeatability: the same thread count gives bit-identical trajectories; 1 vs 2 threads sum the
// per-thread force buffers in a different order, so they agree only to rounding that chaos grows.
#include "test_helpers.hpp"

#include "sowsim/geometry/primitives.hpp"

#include <cmath>
#include <cstdio>
#include <cstring>

using namespace dem_test;

namespace {

ParticleSnapshot run_bed(int threads, std::int64_t steps) {
    auto s = materials(0.5, 0.5, 0.4, 0.4, 0.05);
    auto c = config(1e-5, Vec3(0, 0, -9.81), 0.1);
    c.threads = threads;
    c.contact.rolling = RollingModel::epsd; // the model with the most history
    auto sim = make(c, s);
    add_box_planes(sim, Vec3(-0.02, -0.02, 0.0), Vec3(0.02, 0.02, 0.2), s.wall);
    InserterConfig ic;
    ic.region = {Vec3(-0.02, -0.02, 0.0), Vec3(0.02, 0.02, 0.05)};
    ic.rate = 1e7;
    ic.max_count = 400;
    ic.material = s.grain;
    ic.diameters = SizeDistribution::normal(0.004, 0.0004, 0.003, 0.005);
    ic.velocity_jitter_m_s = 0.5;
    ic.seed = 42;
    EXPECT_TRUE(sim.add_inserter(ic).ok());
    EXPECT_TRUE(sim.run(steps).ok());
    EXPECT_EQ(sim.body_count(), 400u);
    return sim.snapshot();
}

bool identical(const ParticleSnapshot& a, const ParticleSnapshot& b) {
    if (a.size() != b.size())
        return false;
    auto same = [](const std::vector<double>& x, const std::vector<double>& y) {
        return std::memcmp(x.data(), y.data(), x.size() * sizeof(double)) == 0;
    };
    return same(a.x, b.x) && same(a.y, b.y) && same(a.z, b.z) && same(a.vx, b.vx) &&
           same(a.vy, b.vy) && same(a.vz, b.vz) && same(a.wx, b.wx) && same(a.wy, b.wy) &&
           same(a.wz, b.wz);
}

double max_position_difference(const ParticleSnapshot& a, const ParticleSnapshot& b) {
    double d = 0.0;
    for (std::size_t i = 0; i < a.size(); ++i)
        d = std::max(d, std::hypot(a.x[i] - b.x[i], a.y[i] - b.y[i], a.z[i] - b.z[i]));
    return d;
}

} // namespace

TEST(Determinism, SameThreadCountIsBitIdentical) {
    const auto a1 = run_bed(1, 3000), b1 = run_bed(1, 3000);
    EXPECT_TRUE(identical(a1, b1));
    const auto a2 = run_bed(2, 3000), b2 = run_bed(2, 3000);
    EXPECT_TRUE(identical(a2, b2));
    // 1 vs 2 threads: the documented tolerance after 3000 steps of a colliding bed
    const double d = max_position_difference(a1, a2);
    std::printf("1 vs 2 threads after 3000 steps: max position difference %.3g m\n", d);
    EXPECT_LT(d, 1e-9);
}
