// Determinism as simulation.hpp states it: bit-identical when repeated with the same thread count
// (1 and 2 threads); an isolated pair is identical at any thread count; a dense bed at 1 vs 2
// threads agrees in bulk (the header promises no more than that).
#include "bed_builder.hpp"

#include <gtest/gtest.h>

#include <cstring>

namespace sowsim::test {
namespace {

bool bit_identical(const std::vector<double>& a, const std::vector<double>& b) {
    return a.size() == b.size() && std::memcmp(a.data(), b.data(), a.size() * sizeof(double)) == 0;
}

void expect_identical(const dem::ParticleSnapshot& a, const dem::ParticleSnapshot& b) {
    ASSERT_EQ(a.size(), b.size());
    EXPECT_EQ(a.id, b.id);
    EXPECT_TRUE(bit_identical(a.x, b.x) && bit_identical(a.y, b.y) && bit_identical(a.z, b.z))
        << "positions";
    EXPECT_TRUE(bit_identical(a.vx, b.vx) && bit_identical(a.vy, b.vy) && bit_identical(a.vz, b.vz))
        << "velocities";
    EXPECT_TRUE(bit_identical(a.wx, b.wx) && bit_identical(a.wy, b.wy) && bit_identical(a.wz, b.wz))
        << "spins";
}

BedSpec dense_bed(int threads) {
    BedSpec s;
    s.per_side = 6;
    s.layers = 6; // 216 spheres
    s.rolling = 0.05;
    s.rolling_model = dem::RollingModel::cdt;
    s.threads = threads;
    return s;
}

dem::ParticleSnapshot run_bed(int threads, std::int64_t steps) {
    auto bed = make_bed(dense_bed(threads));
    EXPECT_TRUE(run_ok(bed.sim, steps));
    return bed.sim.snapshot();
}

TEST(DemDeterminism, RepeatedRunsBitIdenticalOneThread) {
    expect_identical(run_bed(1, 4000), run_bed(1, 4000));
}

TEST(DemDeterminism, RepeatedRunsBitIdenticalTwoThreads) {
    expect_identical(run_bed(2, 4000), run_bed(2, 4000));
}

// Forty isolated colliding pairs spread along x: the static split gives each thread its own rows,
// and every sphere's force comes from one contact, so 1 and 2 threads agree bit for bit (the
// header's promise for spheres whose contacts do not straddle two threads).
TEST(DemDeterminism, IsolatedPairsIdenticalAcrossThreadCounts) {
    dem::ParticleSnapshot snaps[2];
    for (int t = 1; t <= 2; ++t) {
        dem::MaterialTable mats;
        const auto m = mats.add({"seed", 972.0, 1.28e7, 0.37});
        mats.set_pair(m, m, {0.4, 0.6, 0.1});
        auto cfg = quiet_config(1e-5, 1.0);
        cfg.threads = t;
        cfg.contact.rolling = dem::RollingModel::cdt;
        auto sim = make_simulation(cfg, mats);
        for (int p = 0; p < 40; ++p) {
            const double x = -0.4 + 0.02 * p;
            add_sphere(sim, 0.002, m, Vec3(x - 0.0025, 0, 0), Vec3(0.5, 0.1 * (p % 3), 0),
                       Vec3(0, 30, 5));
            add_sphere(sim, 0.002, m, Vec3(x + 0.0025, 0.001, 0), Vec3(-0.5, 0, 0.05),
                       Vec3(10, 0, 0));
        }
        ASSERT_TRUE(run_ok(sim, 3000));
        EXPECT_EQ(sim.timings().rebuilds > 0, true);
        snaps[t - 1] = sim.snapshot();
    }
    expect_identical(snaps[0], snaps[1]);
    // they did collide: the pairs separated with changed velocities
    ASSERT_EQ(snaps[0].size(), 80u);
    EXPECT_LT(snaps[0].vx[0], 0.45);
}

TEST(DemDeterminism, DenseBedBulkAgreesAcrossThreadCounts) {
    // trajectories may differ at rounding level and grow apart; bulk state must not
    auto b1 = make_bed(dense_bed(1));
    auto b2 = make_bed(dense_bed(2));
    ASSERT_TRUE(run_ok(b1.sim, 10000));
    ASSERT_TRUE(run_ok(b2.sim, 10000));
    auto com_z = [](const dem::Simulation& sim) {
        double z = 0;
        for (auto id : sim.body_ids())
            z += sim.position(id).z();
        return z / static_cast<double>(sim.body_count());
    };
    const double z1 = com_z(b1.sim), z2 = com_z(b2.sim);
    EXPECT_NEAR(z1, z2, 0.01 * z1) << "mean height of the settled bed";
    const auto e1 = b1.sim.energies(), e2 = b2.sim.energies();
    EXPECT_NEAR(e1.gravitational_j, e2.gravitational_j, 0.01 * std::abs(e1.gravitational_j));
    EXPECT_EQ(b1.sim.body_count(), b2.sim.body_count());
}

} // namespace
} // namespace sowsim::test
