// The clump geometry behind the time-step rule (clump_contact.hpp): the inertia a contact on a
// clump sphere meets, the sphere pairs touching at once, and the damped leapfrog limit.
#include "test_helpers.hpp"

#include "sowsim/dem/clump_contact.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <random>

using namespace dem_test;

namespace {
constexpr double kPi = 3.14159265358979323846;

// Eight equal spheres on the corners of a box (a, b, c half-sides): four on each face.
ClumpTemplate corner_clump(double a, double b, double c, double r) {
    std::vector<ClumpSphere> s;
    for (int k = 0; k < 8; ++k)
        s.push_back({Vec3((k & 1) ? a : -a, (k & 2) ? b : -b, (k & 4) ? c : -c), r});
    auto t = ClumpTemplate::create(s, 1080.0, 200);
    EXPECT_TRUE(t.ok());
    return *t;
}

// Leapfrog (velocity Verlet, damping on the half-step velocity as the engine's force stage) of
// m x'' = -N S x - N c v: does |x| stay bounded over 2000 steps?
bool leapfrog_bounded(double m, double s, double c, int n, double dt) {
    double x = 1.0, v = 0.0;
    double f = -n * s * x;
    for (int k = 0; k < 2000; ++k) {
        v += 0.5 * dt * f / m;
        x += dt * v;
        f = -n * s * x - n * c * v;
        v += 0.5 * dt * f / m;
        if (!(std::abs(x) < 1e6))
            return false;
    }
    return true;
}
// An 8-sphere whole tuber about 45 x 44 x 54 mm: a ring of six round its middle, one at each end.
ClumpTemplate tuber() {
    std::vector<ClumpSphere> s;
    for (int k = 0; k < 6; ++k) {
        const double a = k * kPi / 3.0;
        s.push_back({Vec3(0.008 * std::cos(a), 0.0075 * std::sin(a), 0.0), 0.0145});
    }
    s.push_back({Vec3(0.0, 0.0, 0.0115), 0.0125});
    s.push_back({Vec3(0.0, 0.0, -0.0115), 0.0125});
    auto t = ClumpTemplate::create(s, 1080.0, 200);
    EXPECT_TRUE(t.ok());
    return *t;
}

struct Strike {
    double fastest_m_s = 0.0, kinetic_before_j = 0.0, kinetic_after_j = 0.0;
    bool failed = false;
};

// Clump b struck onto clump a at 1 m/s with a spin, both in seeded random orientations, in
// free space for 40 ms.
Strike strike(const MaterialTable& mats, MaterialIdx seed, const ClumpTemplate& t, double dt,
              unsigned rng_seed) {
    std::mt19937_64 rng(rng_seed);
    std::normal_distribution<double> nd(0.0, 1.0);
    std::uniform_real_distribution<double> ud(-1.0, 1.0);
    SimulationConfig cfg = config(dt, Vec3::Zero());
    cfg.force_time_step = true;
    auto sim = Simulation::create(cfg, mats);
    EXPECT_TRUE(sim.ok());
    auto ti = sim->add_template(t);
    auto rq = [&] { return Quat(nd(rng), nd(rng), nd(rng), nd(rng)).normalized(); };
    ClumpSpec a, b;
    a.clump = b.clump = *ti;
    a.material = b.material = seed;
    a.orientation = rq();
    b.orientation = rq();
    const double rb = t.bounding_radius_m();
    b.position_m = Vec3(2.05 * rb, 0.6 * rb * ud(rng), 0.6 * rb * ud(rng));
    b.velocity_m_s = Vec3(-1.0, 0, 0);
    b.angular_velocity_rad_s = Vec3(20 * ud(rng), 20 * ud(rng), 20 * ud(rng));
    const BodyId ia = *sim->add_clump(a);
    const BodyId ib = *sim->add_clump(b);
    Strike out;
    out.kinetic_before_j = sim->energies().kinetic_j();
    const auto steps = static_cast<int>(std::ceil(0.04 / dt));
    for (int k = 0; k < steps && !out.failed; ++k) {
        out.failed = !sim->run(1);
        out.fastest_m_s =
            std::max({out.fastest_m_s, sim->velocity(ia).norm(), sim->velocity(ib).norm()});
    }
    out.kinetic_after_j = sim->energies().kinetic_j();
    return out;
}
} // namespace

// A dumbbell of two spheres far apart: a normal across its axis through an end sphere's centre
// meets 1/m_c = 1/m + h^2 / I with I = m h^2 + 0.4 m r^2 (two spheres of m/2 at +-h).
TEST(ClumpContactMass, DumbbellEndMeetsTheLeverRuleInertia) {
    const double r = 0.002, h = 0.01;
    auto t = ClumpTemplate::create({{Vec3(-h, 0, 0), r}, {Vec3(h, 0, 0), r}}, 1000.0);
    ASSERT_TRUE(t.ok());
    const double expect = 1.0 / (1.0 + h * h / (h * h + 0.4 * r * r));
    EXPECT_NEAR(contact_mass_fraction(*t), expect, 1e-9);
    // a single sphere: every normal passes through the centre of mass
    auto one = ClumpTemplate::create({{Vec3::Zero(), r}}, 1000.0);
    ASSERT_TRUE(one.ok());
    EXPECT_DOUBLE_EQ(contact_mass_fraction(*one), 1.0);
}

TEST(ClumpContactCount, CornerClumpMeetsAWallWithAFaceOfFourAndAClumpWithFourPairs) {
    const ClumpTemplate t = corner_clump(0.009, 0.008, 0.0065, 0.015);
    EXPECT_EQ(plane_contacts(t, 1e-4), 4);
    // pressed deeper than the face's spheres reach past the next ones, it stays four
    EXPECT_EQ(plane_contacts(t, 1e-3), 4);
    const int pairs = pair_contacts(t, t, 1e-4);
    // face on face (an axis-aligned relative rotation along a principal axis) gives four pairs
    EXPECT_GE(pairs, 4);
    EXPECT_LE(pairs, 16);
    auto dumbbell =
        ClumpTemplate::create({{Vec3(-0.01, 0, 0), 0.004}, {Vec3(0.01, 0, 0), 0.004}}, 1000.0);
    ASSERT_TRUE(dumbbell.ok());
    EXPECT_EQ(plane_contacts(*dumbbell, 1e-4), 2);
    EXPECT_EQ(pair_contacts(*dumbbell, *dumbbell, 1e-4), 2); // side by side, both pairs
}

// The limit is the leapfrog's own stability edge: just below it a linear oscillator with N
// springs and dashpots stays bounded, just above it it grows.
TEST(DampedContactLimit, IsTheLeapfrogStabilityEdgeOfNDampedSprings) {
    // undamped, one contact: w dt < 2 with w = 4.03 / t_c
    const double tc = 1e-4;
    const double w = std::sqrt(1.875) * 2.868 / std::pow(15.0 / 16.0, 0.4);
    EXPECT_NEAR(damped_contacts_dt_s(tc, 1.0, 1, 1.0), 2.0 * tc / w, 1e-15);
    for (int n : {1, 4, 8})
        for (double ratio : {1.0, 2.0}) {
            const double e = 0.3;
            const double dt = damped_contacts_dt_s(tc, e, n, ratio);
            // m_c = 1, S = (w / t_c)^2, c = damp sqrt(S m*) with m* = ratio m_c
            const double s = (w / tc) * (w / tc);
            const double le = std::log(e);
            const double damp = 2.0 * std::sqrt(5.0 / 6.0) * -le / std::sqrt(le * le + kPi * kPi);
            const double c = damp * std::sqrt(s * ratio);
            EXPECT_TRUE(leapfrog_bounded(1.0, s, c, n, 0.99 * dt)) << n << " " << ratio;
            EXPECT_FALSE(leapfrog_bounded(1.0, s, c, n, 1.01 * dt)) << n << " " << ratio;
        }
}

// Potato at shear_modulus_scale 1 (G 2 MPa, nu 0.45, 1080 kg/m3, seed-seed e 0.3): two 8-sphere
// tubers struck together at 1 m/s at the damped limit (over 1.05, the meter margin) stay bounded
// and no strike creates kinetic energy.
TEST(DampedContactLimit, TubersStruckAtTheLimitStayBoundedAndCreateNoEnergy) {
    MaterialTable mats;
    const MaterialIdx seed = mats.add({"potato", 1080.0, 2.0e6, 0.45});
    mats.set_pair(seed, seed, {0.3, 0.453, 0.024});
    const ClumpTemplate t = tuber();
    const double m = 1080.0 * t.volume_m3();
    const Material& pm = mats.material(seed);
    const DampedLimit lim = damped_pair_limit(t, m, pm, t, m, pm, 0.3, 1.0);
    std::printf("tuber %.4g kg, m_c/m %.3f: %d sphere pairs, m*/m_c %.3f, t_c %.4g s, "
                "limit %.4g s\n",
                m, contact_mass_fraction(t), lim.contacts, lim.mass_ratio, lim.contact_time_s,
                lim.dt_s);
    ASSERT_GT(lim.contacts, 1);
    ASSERT_LT(lim.dt_s, lim.contact_time_s / 10.0);
    for (unsigned rng_seed = 1; rng_seed <= 12; ++rng_seed) {
        const Strike st = strike(mats, seed, t, lim.dt_s / 1.05, rng_seed);
        EXPECT_FALSE(st.failed) << rng_seed;
        EXPECT_LT(st.fastest_m_s, 1.5) << rng_seed; // the probe's divergence mark
        EXPECT_LE(st.kinetic_after_j, st.kinetic_before_j * (1.0 + 1e-9)) << rng_seed;
    }
}
