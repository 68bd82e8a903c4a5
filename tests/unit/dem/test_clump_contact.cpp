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

// ---- the clump limit in the engine's time-step report -----------------------------------------
namespace {
// Hertz with the pair's m_c, R*, E*; the damping factor 2 sqrt(5/6) |beta|; the leapfrog edge
// N x^2 + 2 N b x = 4 at w t_c = 4.03 for N contacts sharing the load (t_c N^(1/10)): the formulas
// of clump_contact.hpp written out, not called.
double hand_limit_s(double m_body, double m_c, double r_eff, double e_star, double e, int n,
                    double v) {
    const double tc = 2.868 * std::pow(m_c * m_c / (r_eff * e_star * e_star * v), 0.2);
    const double le = std::log(e);
    const double damp = 2.0 * std::sqrt(5.0 / 6.0) * -le / std::sqrt(le * le + kPi * kPi);
    const double b = damp * std::sqrt(m_body / m_c);
    const double x = -b + std::sqrt(b * b + 4.0 / n);
    const double w_tc = std::sqrt(1.875) * 2.868 / std::pow(15.0 / 16.0, 0.4);
    return x * tc * std::pow(n, 0.1) / w_tc;
}

double e_star(const Material& a, const Material& b) {
    return 1.0 / ((1.0 - a.poisson * a.poisson) / a.youngs_modulus_pa() +
                  (1.0 - b.poisson * b.poisson) / b.youngs_modulus_pa());
}

// Two spheres of radius r at +-h on x (h > 2r: a sphere of another dumbbell can touch one of
// them only), dropped onto a floor plane.
struct DumbbellScene {
    Setup s = materials(0.5, 0.5, 0.4, 0.4);
    double r = 0.004, h = 0.01;
    ClumpTemplate t = *ClumpTemplate::create({{Vec3(-h, 0, 0), r}, {Vec3(h, 0, 0), r}}, 2600.0);
    Simulation sim;
    DumbbellScene(double dt, double impact_m_s)
        : sim(make(speed(config(dt, Vec3(0, 0, -9.81), 0.1), impact_m_s), s)) {
        WallOptions wo;
        wo.material = s.wall;
        EXPECT_TRUE(
            sim.add_plane(*geometry::Plane::create(Vec3(0, 0, -0.05), Vec3::UnitZ()), wo).ok());
        const TemplateIdx ti = *sim.add_template(t);
        EXPECT_TRUE(sim.add_clump({.clump = ti, .material = s.grain}).ok());
        EXPECT_TRUE(
            sim.add_clump({.clump = ti, .material = s.grain, .position_m = Vec3(0, 0, 0.03)}).ok());
    }
    static SimulationConfig speed(SimulationConfig c, double v) {
        c.time_step_limits.max_impact_speed_m_s = v;
        return c;
    }
};
} // namespace

// The report's clump limit for a two-sphere clump, by hand: m = rho 2 (4/3) pi r^3, the end
// sphere's contact meets f m with f = 1 / (1 + h^2 / (h^2 + 0.4 r^2)); two dumbbells side by side
// touch through 2 sphere pairs (m* = m/2, m_c = f m/2, R* = r/2), one on the floor through 2
// (m* = m, m_c = f m, R* = r, E* with steel: the tighter, the stiffer contact).
TEST(ClumpStepLimit, TwoSphereClumpReportCarriesTheHandComputedLimit) {
    const double v = 2.0, dt = 1e-6;
    DumbbellScene sc(dt, v);
    const double r = sc.r, h = sc.h;
    const double m = 2600.0 * 2.0 * 4.0 / 3.0 * kPi * r * r * r;
    const double f = 1.0 / (1.0 + h * h / (h * h + 0.4 * r * r));
    const Material& g = sc.s.mats.material(sc.s.grain);
    const Material& w = sc.s.mats.material(sc.s.wall);
    const double pair = hand_limit_s(0.5 * m, 0.5 * f * m, 0.5 * r, e_star(g, g), 0.5, 2, v);
    const double wall = hand_limit_s(m, f * m, r, e_star(g, w), 0.4, 2, v);
    ASSERT_LT(wall, pair);
    const TimeStepReport rep = sc.sim.time_step_report();
    std::printf("dumbbell: pair limit %.6g s, wall limit %.6g s, report %.6g s, %d pairs\n", pair,
                wall, rep.clump.dt_s, rep.clump.contacts);
    EXPECT_NEAR(rep.clump.dt_s, wall, 1e-9 * wall);
    EXPECT_EQ(rep.clump.contacts, 2);
    EXPECT_TRUE(rep.clump.against_wall);
    EXPECT_NEAR(rep.clump.mass_ratio, 1.0 / f, 1e-9);
    EXPECT_NEAR(rep.clump.dt_fraction, dt / wall, 1e-9 * dt / wall);
    // counted at the peak overlap of one floor contact at v: (15 m_c v^2 / (16 E* sqrt R*))^0.4
    const double delta = std::pow(15.0 * f * m * v * v / (16.0 * e_star(g, w) * std::sqrt(r)), 0.4);
    EXPECT_TRUE(rep.clump.counted_at_impact_speed);
    EXPECT_NEAR(rep.clump.counted_at_m, delta, 1e-9 * delta);
    // the sphere fields are as they were: the smallest sphere at its own volume's mass
    EXPECT_DOUBLE_EQ(rep.smallest_radius_m, r);
}

// With the impact speed estimated, the sphere pairs are counted at the overlap guard's limit of
// the smaller sphere (0.25 r = 1 mm: still 2 pairs), and the limit follows the estimated speed.
TEST(ClumpStepLimit, EstimatedSpeedCountsAtTheGuardOverlap) {
    DumbbellScene sc(1e-6, 0.0);
    const TimeStepReport rep = sc.sim.time_step_report();
    EXPECT_FALSE(rep.clump.counted_at_impact_speed);
    EXPECT_DOUBLE_EQ(rep.clump.counted_at_m, 0.25 * sc.r);
    EXPECT_EQ(rep.clump.contacts, 2);
    ASSERT_GT(rep.impact_speed_m_s, 0.0);
    const double m = 2600.0 * 2.0 * 4.0 / 3.0 * kPi * sc.r * sc.r * sc.r;
    const double f = 1.0 / (1.0 + sc.h * sc.h / (sc.h * sc.h + 0.4 * sc.r * sc.r));
    const double wall = hand_limit_s(
        m, f * m, sc.r, e_star(sc.s.mats.material(sc.s.grain), sc.s.mats.material(sc.s.wall)), 0.4,
        2, rep.impact_speed_m_s);
    EXPECT_NEAR(rep.clump.dt_s, wall, 1e-9 * wall);
}

namespace {
// A flat plate of 3 x 3 equal spheres (radius r, centres 1.2 r apart, overlapping).
ClumpTemplate plate(double r) {
    std::vector<ClumpSphere> s;
    for (int i = -1; i <= 1; ++i)
        for (int j = -1; j <= 1; ++j)
            s.push_back({Vec3(1.2 * r * i, 1.2 * r * j, 0.0), r});
    auto t = ClumpTemplate::create(s, 1080.0, 200);
    EXPECT_TRUE(t.ok());
    return *t;
}
} // namespace

// Two 5 mm plates of potato (G 2 MPa, 1 m/s) meet face on through 15 sphere pairs: their clump
// limit lies below the sphere limits (0.4 T_R and t_c / 10 of one sphere at its own volume's
// mass; an 8-sphere tuber's does not: 2.7e-4 s against 2.1e-4 s). A dt between them runs (the
// check does not change which runs run) and is reported above 1 x the clump limit; a dt above
// both is refused with the clump limit named and bounding the dt suggested.
TEST(ClumpStepLimit, CheckNamesTheClumpLimitOnlyBesideASphereRefusal) {
    MaterialTable mats;
    const MaterialIdx seed = mats.add({"potato", 1080.0, 2.0e6, 0.45});
    mats.set_pair(seed, seed, {0.3, 0.453, 0.024});
    auto scene = [&](double dt) {
        SimulationConfig cfg = config(dt, Vec3::Zero());
        cfg.time_step_limits.max_impact_speed_m_s = 1.0;
        auto sim = Simulation::create(cfg, mats);
        EXPECT_TRUE(sim.ok());
        const TemplateIdx ti = *sim->add_template(plate(0.005));
        EXPECT_TRUE(sim->add_clump({.clump = ti, .material = seed}).ok());
        return std::move(sim.value());
    };
    const TimeStepReport probe = scene(1e-7).time_step_report();
    const double sphere_dt =
        std::min(0.4 * probe.rayleigh_time_s, probe.hertz_contact_time_s / 10.0);
    const double clump_dt = probe.clump.dt_s;
    std::printf("plate: sphere limit %.4g s, clump limit %.4g s (%d pairs)\n", sphere_dt, clump_dt,
                probe.clump.contacts);
    // the same limit as damped_pair_limit gives for the pair on its own
    const ClumpTemplate t = plate(0.005);
    const double m = 1080.0 * t.volume_m3();
    const Material& pm = mats.material(seed);
    EXPECT_DOUBLE_EQ(clump_dt, damped_pair_limit(t, m, pm, t, m, pm, 0.3, 1.0).dt_s);
    ASSERT_LT(clump_dt, 0.9 * sphere_dt);

    const double between = 0.5 * (clump_dt + sphere_dt);
    const Simulation runs = scene(between);
    EXPECT_TRUE(runs.check_time_step().ok());
    EXPECT_NEAR(runs.time_step_report().clump.dt_fraction, between / clump_dt, 1e-12);

    const auto refused = scene(1.1 * sphere_dt).check_time_step();
    ASSERT_FALSE(refused.ok());
    const std::string& msg = refused.error().message;
    EXPECT_NE(msg.find("damped stability limit"), std::string::npos) << msg;
    char want[64];
    std::snprintf(want, sizeof want, "Use dt <= %.4g s", clump_dt);
    EXPECT_NE(msg.find(want), std::string::npos) << msg;
}
