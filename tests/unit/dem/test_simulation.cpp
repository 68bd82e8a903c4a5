// Engine unit tests: time-step refusal, guards, a bouncing sphere, an elastic collision, wall
// loads and moving-wall work, the symmetric top, the contact-model registry and inserters.
#include "test_helpers.hpp"

#include "sowsim/geometry/primitives.hpp"

#include <cmath>
#include <set>

using namespace dem_test;

namespace {
constexpr double kPi = 3.14159265358979323846;
}

TEST(Registry, NamesRoundTrip) {
    for (auto name : rolling_model_names) {
        auto m = rolling_model_from_string(name);
        ASSERT_TRUE(m.has_value());
        EXPECT_EQ(to_string(*m), name);
    }
    EXPECT_FALSE(rolling_model_from_string("hooke").has_value());
    EXPECT_EQ(ContactOptions::liggghts().rolling, RollingModel::cdt_liggghts);
}

TEST(TimeStep, RefusesLargeStepNamingRayleighTime) {
    auto s = materials(0.5, 0.3, 0.5, 0.3);
    const double r = 0.005;
    const double tr = rayleigh_time_s(r, s.mats.material(s.grain));
    // T_R = pi R sqrt(rho/G) / (0.1631 nu + 0.8766)
    EXPECT_NEAR(tr, kPi * r * std::sqrt(2600.0 / 1e7) / (0.1631 * 0.3 + 0.8766), 1e-15);
    auto sim = make(config(0.6 * tr, Vec3(0, 0, -9.81)), s);
    ASSERT_TRUE(sim.add_sphere({r, s.grain, Vec3(0, 0, 0.1)}).ok());
    auto check = sim.check_time_step();
    ASSERT_FALSE(check.ok());
    EXPECT_EQ(check.error().code, sowsim::ErrorCode::unstable_time_step);
    EXPECT_NE(check.error().message.find("Rayleigh time"), std::string::npos)
        << check.error().message;
    EXPECT_NE(check.error().message.find("force_time_step"), std::string::npos);
    auto run = sim.run(10);
    ASSERT_FALSE(run.ok());
    EXPECT_EQ(run.error().code, sowsim::ErrorCode::unstable_time_step);
    EXPECT_EQ(sim.step(), 0);
    const auto rep = sim.time_step_report();
    EXPECT_NEAR(rep.rayleigh_fraction, 0.6, 1e-12);
}

TEST(TimeStep, RefusesTooFewStepsPerContact) {
    auto s = materials(0.5, 0.3, 0.5, 0.3);
    const double r = 0.005;
    const double tr = rayleigh_time_s(r, s.mats.material(s.grain));
    auto c = config(0.2 * tr, Vec3::Zero());
    c.time_step_limits.max_impact_speed_m_s = 200.0; // very fast impacts shorten t_c
    auto sim = make(c, s);
    ASSERT_TRUE(sim.add_sphere({r, s.grain, Vec3(0, 0, 0.1)}).ok());
    auto check = sim.check_time_step();
    ASSERT_FALSE(check.ok());
    EXPECT_NE(check.error().message.find("Hertz contact duration"), std::string::npos)
        << check.error().message;
    c.time_step_limits.max_impact_speed_m_s = 1.0;
    auto ok = make(c, s);
    ASSERT_TRUE(ok.add_sphere({r, s.grain, Vec3(0, 0, 0.1)}).ok());
    EXPECT_TRUE(ok.check_time_step().ok());
}

TEST(Guards, ForcedUnstableStepTripsWithDiagnosis) {
    auto s = materials(0.5, 0.3, 0.5, 0.3);
    auto c = config(1e-3, Vec3::Zero()); // ~2 T_R for R = 1 cm
    c.force_time_step = true;
    auto sim = make(c, s);
    auto a = sim.add_sphere({0.01, s.grain, Vec3(-0.05, 0, 0), Vec3(5, 0, 0)});
    auto b = sim.add_sphere({0.01, s.grain, Vec3(0.05, 0, 0), Vec3(-5, 0, 0)});
    ASSERT_TRUE(a.ok() && b.ok());
    EXPECT_FALSE(sim.check_time_step().ok());
    auto r = sim.run(1000);
    ASSERT_FALSE(r.ok());
    EXPECT_EQ(r.error().code, sowsim::ErrorCode::simulation_diverged);
    EXPECT_NE(r.error().message.find("step "), std::string::npos) << r.error().message;
    EXPECT_NE(r.error().message.find("body "), std::string::npos) << r.error().message;
    EXPECT_NE(r.error().message.find("overlap"), std::string::npos) << r.error().message;
    EXPECT_LT(sim.step(), 1000);
}

TEST(Guards, EscapingBodyIsReported) {
    auto s = materials(0.5, 0.3, 0.5, 0.3);
    auto c = config(1e-5, Vec3::Zero(), 0.05);
    auto sim = make(c, s);
    ASSERT_TRUE(sim.add_sphere({0.005, s.grain, Vec3(0.04, 0, 0), Vec3(10, 0, 0)}).ok());
    auto r = sim.run(2000);
    ASSERT_FALSE(r.ok());
    EXPECT_EQ(r.error().code, sowsim::ErrorCode::simulation_diverged);
    EXPECT_NE(r.error().message.find("left the domain"), std::string::npos) << r.error().message;
}

// MFiX DEM02: apex heights h_k = (h0 - R) e^(2k) + R (tension allowed, so the realised e is the
// input).
TEST(Walls, BouncingSphereApexHeight) {
    const double e = 0.8, R = 0.01, h0 = 0.1;
    auto s = materials(e, 0.0, e, 0.0);
    auto sim = make(config(1e-5, Vec3(0, 0, -9.81)), s);
    WallOptions wo;
    wo.material = s.wall;
    ASSERT_TRUE(sim.add_plane(*geometry::Plane::create(Vec3::Zero(), Vec3::UnitZ()), wo).ok());
    auto id = sim.add_sphere({R, s.grain, Vec3(0, 0, h0)});
    ASSERT_TRUE(id.ok());
    double apex = 0.0;
    bool bounced = false;
    for (int k = 0; k < 3000; ++k) {
        ASSERT_TRUE(sim.run(10).ok());
        const Vec3 v = sim.velocity(*id);
        if (!bounced && v.z() > 0.0)
            bounced = true;
        if (bounced)
            apex = std::max(apex, sim.position(*id).z());
        if (bounced && v.z() < 0.0)
            break;
    }
    ASSERT_TRUE(bounced);
    const double expect = (h0 - R) * e * e + R;
    EXPECT_NEAR(apex - R, expect - R, 0.01 * (expect - R));
}

TEST(Contacts, FrictionlessElasticCollisionKeepsEnergyAndMomentum) {
    auto s = materials(1.0, 0.0, 1.0, 0.0);
    auto sim = make(config(2e-6, Vec3::Zero()), s);
    // oblique: impact parameter 0.6 of the contact distance, unequal sizes
    auto a = sim.add_sphere({0.004, s.grain, Vec3(-0.02, 0.0, 0), Vec3(1.0, 0, 0)});
    auto b = sim.add_sphere({0.006, s.grain, Vec3(0.02, 0.006, 0), Vec3(-0.5, 0, 0)});
    ASSERT_TRUE(a.ok() && b.ok());
    const auto e0 = sim.energies();
    const Vec3 p0 = sim.mass(*a) * sim.velocity(*a) + sim.mass(*b) * sim.velocity(*b);
    ASSERT_TRUE(sim.run(40000).ok());
    EXPECT_EQ(sim.contact_count(), 0u);
    const auto e1 = sim.energies();
    const Vec3 p1 = sim.mass(*a) * sim.velocity(*a) + sim.mass(*b) * sim.velocity(*b);
    EXPECT_NEAR(e1.kinetic_j() / e0.kinetic_j(), 1.0, 1e-4);
    EXPECT_LT((p1 - p0).norm(), 1e-12 * p0.norm() + 1e-15);
    // the collision happened: a was deflected
    EXPECT_GT(std::abs(sim.velocity(*a).y()), 0.05);
    EXPECT_NEAR(e1.rotational_j, 0.0, 1e-15); // frictionless: no spin
}

TEST(Walls, RestingSphereLoadsThePlaneWithItsWeight) {
    auto s = materials(0.3, 0.5, 0.3, 0.5);
    auto sim = make(config(1e-5, Vec3(0, 0, -9.81)), s);
    WallOptions wo;
    wo.material = s.wall;
    auto floor = sim.add_plane(*geometry::Plane::create(Vec3::Zero(), Vec3::UnitZ()), wo);
    ASSERT_TRUE(floor.ok());
    auto id = sim.add_sphere({0.005, s.grain, Vec3(0, 0, 0.006)});
    ASSERT_TRUE(id.ok());
    ASSERT_TRUE(sim.run(60000).ok());
    const double w = sim.mass(*id) * 9.81;
    const auto load = sim.wall_load(*floor);
    EXPECT_NEAR(load.force_n.z(), -w, 1e-6 * w);
    EXPECT_EQ(load.contacts, 1);
    EXPECT_NEAR(sim.velocity(*id).norm(), 0.0, 1e-6);
}

// Torque-free symmetric top (a dumbbell: I_1 < I_2 = I_3): the symmetry axis precesses about the
// fixed angular momentum L at |L| / I_2 keeping its angle to L (Landau & Lifshitz, Mechanics, 33).
// The integrator's orientation is compared with that closed form, which an error in the rotor
// splitting, the inertia or the frame conventions would miss.
TEST(Clumps, SymmetricTopPrecessesAtLOverI) {
    auto s = materials(0.5, 0.3, 0.5, 0.3);
    auto sim = make(config(1e-5, Vec3::Zero()), s);
    auto t =
        ClumpTemplate::create({{Vec3(-0.003, 0, 0), 0.002}, {Vec3(0.003, 0, 0), 0.002}}, 2600.0);
    ASSERT_TRUE(t.ok());
    const Vec3 inertia = t->principal_inertia_kg_m2();
    // the odd moment out is the symmetry axis
    int sym = 0;
    for (int k = 0; k < 3; ++k)
        if (std::abs(inertia[k] - inertia[(k + 1) % 3]) > 1e-3 * inertia[k] &&
            std::abs(inertia[k] - inertia[(k + 2) % 3]) > 1e-3 * inertia[k])
            sym = k;
    const double i_t = inertia[(sym + 1) % 3];
    ASSERT_NEAR(inertia[(sym + 2) % 3], i_t, 1e-9 * i_t);
    auto ti = sim.add_template(*t);
    ASSERT_TRUE(ti.ok());
    ClumpSpec spec;
    spec.clump = *ti;
    spec.material = s.grain;
    spec.angular_velocity_rad_s = Vec3(160.0, 100.0, -40.0);
    auto id = sim.add_clump(spec);
    ASSERT_TRUE(id.ok());
    const Vec3 l = sim.angular_momentum(*id);
    auto axis = [&] { return Vec3(sim.orientation(*id).toRotationMatrix().col(sym)); };
    const Vec3 e0 = axis();
    ASSERT_GT(e0.cross(l.normalized()).norm(), 0.3); // a real precession cone
    double worst = 0.0;
    for (int k = 0; k < 20; ++k) {
        ASSERT_TRUE(sim.run(1000).ok());
        const Vec3 want = Eigen::AngleAxisd(l.norm() / i_t * sim.time_s(), l.normalized()) * e0;
        worst = std::max(worst, std::acos(std::min(1.0, axis().dot(want))));
    }
    EXPECT_LT(worst, 1e-5); // rad, after 0.2 s (three and a half precession turns)
    EXPECT_GT(l.norm() / i_t * sim.time_s(), 2.0 * kPi * 3.0);
}

// Work of a moving wall: a frictionless plane advancing at u hits a resting sphere elastically
// (e = 1) and sends it off at 2 u; the wall's work equals the sphere's kinetic energy 2 m u^2.
TEST(Walls, MovingWallWorkEqualsTheKineticEnergyItGives) {
    auto s = materials(1.0, 0.0, 1.0, 0.0);
    auto sim = make(config(2e-6, Vec3::Zero()), s);
    const double u = 0.4;
    geometry::TranslationSpec tr = geometry::TranslationSpec::constant(Vec3(0, 0, u));
    WallOptions wo;
    wo.material = s.wall;
    wo.motion = *geometry::RigidMotion::create(std::nullopt, tr);
    auto piston = sim.add_plane(*geometry::Plane::create(Vec3(0, 0, -0.001), Vec3::UnitZ()), wo);
    ASSERT_TRUE(piston.ok());
    const double r = 0.005;
    auto id = sim.add_sphere({r, s.grain, Vec3(0, 0, r)});
    ASSERT_TRUE(id.ok());
    ASSERT_TRUE(sim.run(20000).ok()); // 0.04 s: contact and separation
    ASSERT_EQ(sim.contact_count(), 0u);
    const double m = sim.mass(*id);
    EXPECT_NEAR(sim.velocity(*id).z(), 2.0 * u, 1e-3 * u);
    EXPECT_NEAR(sim.wall_work_j(*piston), 2.0 * m * u * u, 2e-3 * 2.0 * m * u * u);
    EXPECT_NEAR(sim.energies().kinetic_j(), sim.wall_work_j(*piston), 2e-3 * 2.0 * m * u * u);
}

TEST(Insertion, PolydisperseInserterIsSeededAndNonOverlapping) {
    auto s = materials(0.5, 0.3, 0.5, 0.3);
    auto positions = [&](std::uint64_t seed) {
        auto sim = make(config(1e-5, Vec3::Zero()), s);
        InserterConfig ic;
        ic.region = {Vec3(-0.05, -0.05, 0.0), Vec3(0.05, 0.05, 0.1)};
        ic.rate = 1e6;
        ic.max_count = 300;
        ic.material = s.grain;
        ic.diameters = SizeDistribution::uniform(0.004, 0.006);
        ic.seed = seed;
        auto ins = sim.add_inserter(ic);
        EXPECT_TRUE(ins.ok());
        // one body at start_s, the rest owed by the rate at the next batch (interval 5 ms)
        EXPECT_TRUE(sim.run(1).ok());
        EXPECT_EQ(sim.inserter_status(*ins).inserted, 1);
        EXPECT_TRUE(sim.run(600).ok());
        EXPECT_EQ(sim.inserter_status(*ins).inserted, 300);
        std::vector<Vec3> out;
        std::vector<double> rad;
        for (auto id : sim.body_ids()) {
            out.push_back(sim.position(id));
            rad.push_back(sim.radius(id));
        }
        double mean = 0.0;
        for (std::size_t i = 0; i < out.size(); ++i) {
            EXPECT_GE(rad[i], 0.002);
            EXPECT_LE(rad[i], 0.003);
            mean += rad[i] / static_cast<double>(out.size());
            for (std::size_t j = i + 1; j < out.size(); ++j)
                EXPECT_GE((out[i] - out[j]).norm(), rad[i] + rad[j] - 1e-6);
        }
        EXPECT_NEAR(mean, 0.0025, 0.0001);
        return out;
    };
    const auto a = positions(7), b = positions(7), c = positions(8);
    ASSERT_EQ(a.size(), b.size());
    for (std::size_t i = 0; i < a.size(); ++i)
        EXPECT_EQ(a[i], b[i]);
    EXPECT_NE(a[0], c[0]);
}
