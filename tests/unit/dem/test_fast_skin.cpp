// FastSkin (SimulationConfig::fast_skin): one fast sphere ploughing through a bed gets its own,
// larger skin. The pair list must still hold every touching pair at every step, forces must be
// those of the one-skin run up to summation order, and the fast sphere must no longer set the
// rebuild rate.
#include "test_helpers.hpp"

#include <cmath>
#include <cstdint>
#include <vector>

namespace {
using namespace dem_test;

constexpr double kR = 0.002;

SimulationConfig bed_config(bool fast_skin, int threads) {
    SimulationConfig c = config(1e-5, Vec3(0.0, 0.0, -9.81), 0.06);
    c.skin_m = 0.0004;
    c.threads = threads;
    c.resort_every = 0; // one element order for both runs: only the pair rows differ
    c.fast_skin.enabled = fast_skin;
    c.time_step_limits.max_impact_speed_m_s = 1.5;
    return c;
}

// An 8 x 8 x 2 lattice of touching 2 mm spheres on a floor and one sphere launched at 1.2 m/s
// across it, 3.8 mm above the top centres: it grazes the top spheres one after another.
struct Bed {
    dem_test::Setup s = materials(0.5, 0.2, 0.5, 0.2);
    Simulation sim;
    BodyId fast;
    std::vector<BodyId> ids;

    explicit Bed(bool fast_skin, int threads = 1) : sim(make(bed_config(fast_skin, threads), s)) {
        WallOptions floor;
        floor.material = s.wall;
        EXPECT_TRUE(sim.add_plane({Vec3::Zero(), Vec3::UnitZ()}, floor).ok());
        for (int k = 0; k < 2; ++k)
            for (int j = 0; j < 8; ++j)
                for (int i = 0; i < 8; ++i) {
                    SphereSpec sp;
                    sp.radius_m = kR;
                    sp.material = s.grain;
                    sp.position_m = Vec3(2 * kR * i, 2 * kR * j, kR + 2 * kR * k);
                    ids.push_back(*sim.add_sphere(sp));
                }
        SphereSpec f;
        f.radius_m = kR;
        f.material = s.grain;
        f.position_m = Vec3(-3 * kR, 7 * kR, 3 * kR + 1.9 * kR);
        f.velocity_m_s = Vec3(1.2, 0.0, 0.0);
        fast = *sim.add_sphere(f);
        ids.push_back(fast);
    }
};

// Touching sphere pairs by brute force from the positions.
std::size_t touching_pairs(const Simulation& sim) {
    const ParticleSnapshot p = sim.snapshot();
    std::size_t n = 0;
    for (std::size_t a = 0; a < p.size(); ++a)
        for (std::size_t b = a + 1; b < p.size(); ++b) {
            const double dx = p.x[a] - p.x[b], dy = p.y[a] - p.y[b], dz = p.z[a] - p.z[b];
            const double rs = p.radius_m[a] + p.radius_m[b];
            n += dx * dx + dy * dy + dz * dz < rs * rs;
        }
    return n;
}

std::size_t listed_pairs(const Simulation& sim) {
    std::size_t n = 0;
    for (const ContactInfo& c : sim.contacts())
        n += !c.wall.valid();
    return n;
}

TEST(FastSkin, EveryTouchingPairIsListedWhileAFastSphereCrossesABed) {
    Bed b(true);
    int fast_contacts = 0;
    for (int s = 0; s < 4000; ++s) {
        ASSERT_TRUE(b.sim.run(1).ok()) << "step " << s;
        const std::size_t truth = touching_pairs(b.sim);
        ASSERT_EQ(listed_pairs(b.sim), truth) << "step " << b.sim.step();
        for (const ContactInfo& c : b.sim.contacts())
            fast_contacts += !c.wall.valid() && (c.a == b.fast || c.b == b.fast);
    }
    // it did plough through: a pair with the fast sphere at many steps, and it crossed the bed
    EXPECT_GT(fast_contacts, 100);
    EXPECT_GT(b.sim.position(b.fast).x(), 16 * kR);
}

TEST(FastSkin, ForcesEqualTheOneSkinRunAndTheFastSphereNoLongerSetsTheRebuilds) {
    Bed a(true), o(false);
    ASSERT_TRUE(a.sim.run(1500).ok());
    ASSERT_TRUE(o.sim.run(1500).ok());
    // same contacts, same forces up to summation order (rows differ, so does the order)
    const auto ca = a.sim.contacts(), co = o.sim.contacts();
    ASSERT_EQ(ca.size(), co.size());
    ASSERT_GT(ca.size(), 100u);
    double fmax = 0.0;
    for (const auto& c : co)
        fmax = std::max(fmax, c.force_on_a_n.norm());
    for (std::size_t k = 0; k < a.ids.size(); ++k) {
        const Vec3 pa = a.sim.position(a.ids[k]), po = o.sim.position(o.ids[k]);
        EXPECT_LT((pa - po).norm(), 1e-12) << "body " << k;
        EXPECT_LT((a.sim.velocity(a.ids[k]) - o.sim.velocity(o.ids[k])).norm(), 1e-9)
            << "body " << k;
    }
    double total_a = 0.0, total_o = 0.0;
    for (const auto& c : ca)
        total_a += std::abs(c.normal_force_n);
    for (const auto& c : co)
        total_o += std::abs(c.normal_force_n);
    EXPECT_NEAR(total_a, total_o, 1e-9 * total_o + 1e-12 * fmax);
    // with one skin the fast sphere forces a rebuild every 0.2 mm / 1.2 m/s = 17 steps; with
    // max_ratio 3 its own skin lasts about three times as long
    EXPECT_LT(2 * a.sim.timings().rebuilds, o.sim.timings().rebuilds)
        << a.sim.timings().rebuilds << " vs " << o.sim.timings().rebuilds;
}

TEST(FastSkin, RunsAreBitIdenticalAtAFixedThreadCount) {
    for (int threads : {1, 2}) {
        Bed a(true, threads), b(true, threads);
        ASSERT_TRUE(a.sim.run(1200).ok());
        ASSERT_TRUE(b.sim.run(1200).ok());
        for (std::size_t k = 0; k < a.ids.size(); ++k) {
            const Vec3 pa = a.sim.position(a.ids[k]), pb = b.sim.position(b.ids[k]);
            const Vec3 va = a.sim.velocity(a.ids[k]), vb = b.sim.velocity(b.ids[k]);
            for (int q = 0; q < 3; ++q) {
                EXPECT_EQ(pa[q], pb[q]) << threads << " threads, body " << k;
                EXPECT_EQ(va[q], vb[q]) << threads << " threads, body " << k;
            }
        }
    }
}

TEST(FastSkin, ACheckpointResumesBitIdentically) {
    Bed whole(true), first(true), resumed(true);
    ASSERT_TRUE(whole.sim.run(1400).ok());
    ASSERT_TRUE(first.sim.run(700).ok());
    auto state = first.sim.export_state();
    ASSERT_TRUE(state.ok());
    ASSERT_TRUE(resumed.sim.import_state(*state).ok());
    ASSERT_TRUE(resumed.sim.run(700).ok());
    ASSERT_EQ(resumed.sim.step(), whole.sim.step());
    for (std::size_t k = 0; k < whole.ids.size(); ++k) {
        const Vec3 pw = whole.sim.position(whole.ids[k]), pr = resumed.sim.position(resumed.ids[k]);
        for (int q = 0; q < 3; ++q)
            EXPECT_EQ(pw[q], pr[q]) << "body " << k;
    }
    // a simulation without FastSkin refuses it, naming the setting
    Bed other(false);
    auto r = other.sim.import_state(*state);
    ASSERT_FALSE(r.ok());
    EXPECT_NE(r.error().message.find("fast_skin"), std::string::npos) << r.error().message;
}

TEST(FastSkin, BadSettingsAreRefusedNamingTheField) {
    dem_test::Setup s = materials(0.5, 0.5, 0.5, 0.5);
    SimulationConfig c = config(1e-5, Vec3(0.0, 0.0, -9.81));
    c.fast_skin.speed_quantile = 0.0;
    auto r = Simulation::create(c, s.mats);
    ASSERT_FALSE(r.ok());
    EXPECT_NE(r.error().message.find("fast_skin.speed_quantile"), std::string::npos);
    c.fast_skin.speed_quantile = 0.9;
    c.fast_skin.max_ratio = 0.5;
    r = Simulation::create(c, s.mats);
    ASSERT_FALSE(r.ok());
    EXPECT_NE(r.error().message.find("fast_skin.max_ratio"), std::string::npos);
}

} // namespace
