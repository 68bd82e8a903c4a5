// Engine defects of issue 7 item 9, each with a test that failed before its fix: contact history
// across a rebuild after an insertion (9a), rolling resistance against a moving wall (9c), wall
// contacts beyond the slot limit (9d); plus rolling resistance (RVD, EPSD) and clump contact.
#include "test_helpers.hpp"

#include "sowsim/geometry/mesh_generators.hpp"
#include "sowsim/geometry/primitives.hpp"

#include <cmath>
#include <map>
#include <tuple>
#include <vector>

using namespace dem_test;

namespace {
constexpr double kPi = 3.14159265358979323846;

// Spring history of every touching contact, keyed by (a, b, wall, contact point x in 0.1 mm):
// a clump's spheres on one wall are told apart by where they touch.
using ContactKey = std::tuple<std::uint32_t, std::uint32_t, std::uint32_t, long long>;
std::map<ContactKey, Vec3> spring_history(const Simulation& sim) {
    std::map<ContactKey, Vec3> out;
    for (const auto& c : sim.contacts())
        out.emplace(
            ContactKey{c.a.value, c.b.value, c.wall.value, std::llround(c.point_m.x() * 1e4)},
            c.tangential_displacement_m);
    return out;
}

// A 2-sphere clump (dumbbell) along x: spheres of radius r at x = -+half.
ClumpTemplate dumbbell(double r, double half, double rho) {
    auto t = ClumpTemplate::create({{Vec3(-half, 0, 0), r}, {Vec3(half, 0, 0), r}}, rho);
    EXPECT_TRUE(t.ok());
    return *t;
}
} // namespace

// 9a: a dumbbell held on a 20 deg incline by static friction keeps its tangential springs when a
// body inserted elsewhere forces a neighbour rebuild, and does not slip.
TEST(HistoryAcrossInsertion, IncLineStaysStuckAndSpringsAreKept) {
    auto s = materials(0.3, 0.6, 0.3, 0.6);
    const double th = 20.0 * kPi / 180.0; // tan 20 deg = 0.36 < mu
    auto c = config(2e-5, Vec3(9.81 * std::sin(th), 0, -9.81 * std::cos(th)));
    auto sim = make(c, s);
    WallOptions wo;
    wo.material = s.wall;
    ASSERT_TRUE(sim.add_plane(*geometry::Plane::create(Vec3::Zero(), Vec3::UnitZ()), wo).ok());
    const double r = 0.004;
    auto tmpl = sim.add_template(dumbbell(r, 0.005, 2600.0));
    ASSERT_TRUE(tmpl.ok());
    ClumpSpec cs;
    cs.clump = *tmpl;
    cs.material = s.grain;
    cs.position_m = Vec3(0, 0, r);
    auto id = sim.add_clump(cs);
    ASSERT_TRUE(id.ok());
    ASSERT_TRUE(sim.run(20000).ok()); // settle: the springs carry the slope load
    const auto h0 = spring_history(sim);
    ASSERT_EQ(h0.size(), 2u);
    for (const auto& [k, v] : h0)
        ASSERT_GT(v.norm(), 1e-8);
    const Vec3 p0 = sim.position(*id);

    // insertion far away, then a rebuild at the next run
    ASSERT_TRUE(sim.add_sphere({0.003, s.grain, Vec3(0.3, 0.3, 0.3)}).ok());
    ASSERT_TRUE(sim.run(0).ok());
    const auto h1 = spring_history(sim);
    ASSERT_EQ(h1.size(), 2u);
    for (const auto& [k, v] : h0)
        EXPECT_EQ(h1.at(k), v) << "wall contact of body " << std::get<0>(k);
    auto run = sim.run(5000);
    ASSERT_TRUE(run.ok()) << run.error().message;
    // without its springs it re-loads them by sliding ~ mu F_n / k_t, micrometres
    EXPECT_LT((sim.position(*id) - p0).norm(), 1e-9);
}

// 9a for pair history: a settled heap keeps every pair and wall spring across an insertion and
// the rebuild it forces.
TEST(HistoryAcrossInsertion, SettledHeapKeepsPairAndWallSprings) {
    auto s = materials(0.3, 0.5, 0.3, 0.5, 0.05);
    auto c = config(2e-5, Vec3(0, 0, -9.81));
    c.contact.rolling = RollingModel::epsd;
    auto sim = make(c, s);
    WallOptions wo;
    wo.material = s.wall;
    ASSERT_TRUE(sim.add_plane(*geometry::Plane::create(Vec3::Zero(), Vec3::UnitZ()), wo).ok());
    const double r = 0.003;
    for (int i = 0; i < 4; ++i)
        for (int j = 0; j < 4; ++j)
            for (int k = 0; k < 2; ++k)
                ASSERT_TRUE(sim.add_sphere({r, s.grain,
                                            Vec3(i * 2.05 * r + k * r, j * 2.05 * r + k * r,
                                                 r + k * 1.9 * r)})
                                .ok());
    ASSERT_TRUE(sim.run(15000).ok());
    const auto h0 = spring_history(sim);
    std::size_t pairs = 0, loaded = 0;
    for (const auto& [k, v] : h0) {
        pairs += std::get<1>(k) != 0xffffffffu;
        loaded += v.norm() > 0.0;
    }
    ASSERT_GT(pairs, 10u);
    ASSERT_GT(loaded, h0.size() / 2);
    ASSERT_TRUE(sim.add_sphere({r, s.grain, Vec3(-0.3, 0.3, 0.3)}).ok());
    ASSERT_TRUE(sim.run(0).ok()); // rebuild
    const auto h1 = spring_history(sim);
    ASSERT_EQ(h1.size(), h0.size());
    for (const auto& [k, v] : h0)
        EXPECT_EQ(h1.at(k), v) << std::get<0>(k) << "-" << std::get<1>(k);
}

// 9c: a sphere co-rotating with a rotating drum (no gravity, held on the shell by its centripetal
// load, zero velocity relative to the wall) keeps co-rotating with rolling resistance on.
class CoRotating : public ::testing::TestWithParam<RollingModel> {};

TEST_P(CoRotating, NoBrakingTorqueFromARotatingWall) {
    auto s = materials(0.5, 0.5, 0.5, 0.5, 0.2);
    auto c = config(1e-5, Vec3::Zero());
    c.contact.rolling = GetParam();
    auto sim = make(c, s);
    const double omega = 10.0, rc = 0.05, r = 0.005;
    WallOptions wo;
    wo.name = "drum";
    wo.material = s.wall;
    wo.motion = *geometry::RigidMotion::rotating(Vec3::Zero(), Vec3::UnitY(), omega);
    auto cyl = geometry::Cylinder::create(Vec3::Zero(), Vec3::UnitY(), rc, -0.02, 0.02,
                                          geometry::CylinderSide::inside, false);
    ASSERT_TRUE(cyl.ok());
    ASSERT_TRUE(sim.add_cylinder(*cyl, wo).ok());
    // centripetal load m omega^2 (rc - r) carried by the overlap: start at it
    const double m = 2600.0 * 4.0 / 3.0 * kPi * r * r * r;
    const Material& g = s.mats.material(s.grain);
    const Material& w = s.mats.material(s.wall);
    const double e_eff = 1.0 / ((1.0 - g.poisson * g.poisson) / g.youngs_modulus_pa() +
                                (1.0 - w.poisson * w.poisson) / w.youngs_modulus_pa());
    const double fn = m * omega * omega * (rc - r);
    const double d = std::pow(fn / (4.0 / 3.0 * e_eff * std::sqrt(r)), 2.0 / 3.0);
    const double x0 = rc - r + d;
    const Vec3 wv = Vec3::UnitY() * omega;
    auto id = sim.add_sphere({r, s.grain, Vec3(x0, 0, 0), wv.cross(Vec3(x0, 0, 0)), wv});
    ASSERT_TRUE(id.ok());
    ASSERT_TRUE(sim.run(20000).ok()); // 0.2 s, a third of a turn
    const double t = sim.time_s();
    EXPECT_NEAR(sim.angular_velocity(*id).y(), omega, 1e-4 * omega);
    // still at the wall point it started on
    const Vec3 p = sim.position(*id);
    const double angle = std::atan2(-p.z(), p.x()); // rotation about +y takes x towards -z
    EXPECT_NEAR(angle, omega * t, 1e-4);
}

INSTANTIATE_TEST_SUITE_P(RollingModels, CoRotating,
                         ::testing::Values(RollingModel::rvd, RollingModel::cdt,
                                           RollingModel::cdt_liggghts, RollingModel::epsd),
                         [](const auto& p) { return std::string(to_string(p.param)); });

// 9d: a sphere wedged in a regular octagonal pocket touches all eight faces; every contact is
// kept (the slot limit was six, and the two beyond it were dropped silently).
TEST(WallSlots, OctagonalPocketKeepsAllEightContacts) {
    auto s = materials(0.5, 0.3, 0.5, 0.3);
    auto sim = make(config(1e-6, Vec3::Zero()), s);
    const double r = 0.001;
    geometry::CylinderMeshSpec spec;
    spec.base_center = Vec3(0, 0, -0.002);
    spec.axis_dir = Vec3::UnitZ();
    spec.radius_m = 0.995 * r / std::cos(kPi / 8.0); // apothem 0.995 r
    spec.length_m = 0.004;
    spec.segments = 8;
    spec.cap_low = spec.cap_high = false;
    auto mesh = geometry::make_cylinder_mesh(spec);
    ASSERT_TRUE(mesh.ok()) << mesh.error().message;
    WallOptions wo;
    wo.material = s.wall;
    auto pocket = sim.add_mesh(std::move(*mesh), wo);
    ASSERT_TRUE(pocket.ok());
    const Vec3 p0(0, 0, -0.0008); // off the quads' diagonals: one face contact each
    auto id = sim.add_sphere({r, s.grain, p0});
    ASSERT_TRUE(id.ok());
    ASSERT_TRUE(sim.run(200).ok());
    EXPECT_EQ(sim.wall_load(*pocket).contacts, 8);
    EXPECT_EQ(sim.contacts().size(), 8u);
    // symmetric: no net force, the sphere stays put
    EXPECT_LT(sim.wall_load(*pocket).force_n.norm(), 1e-9);
    EXPECT_LT((sim.position(*id) - p0).norm(), 1e-12);
}

// Rolling resistance with a constant limit torque mu_r R F_n (RVD, and EPSD once its spring is
// fully mobilised): a rolling sphere decelerates at a = 5/7 mu_r g.
class RollingDeceleration : public ::testing::TestWithParam<RollingModel> {};

TEST_P(RollingDeceleration, FiveSeventhsMuRG) {
    const double mur = 0.05;
    auto s = materials(0.3, 0.5, 0.3, 0.5, mur);
    auto c = config(2e-5, Vec3(0, 0, -9.81));
    c.contact.rolling = GetParam();
    c.guards.energy_check_every = 0; // set_velocity below gives it its energy
    auto sim = make(c, s);
    WallOptions wo;
    wo.material = s.wall;
    ASSERT_TRUE(sim.add_plane(*geometry::Plane::create(Vec3::Zero(), Vec3::UnitZ()), wo).ok());
    const double r = 0.005, v0 = 0.3;
    auto id = sim.add_sphere({r, s.grain, Vec3(-0.2, 0, r), Vec3::Zero()});
    ASSERT_TRUE(id.ok());
    ASSERT_TRUE(sim.run(5000).ok()); // rest on the plane
    sim.set_velocity(*id, Vec3(v0, 0, 0));
    sim.set_angular_velocity(*id, Vec3(0, v0 / r, 0));
    ASSERT_TRUE(sim.run(2500).ok()); // spring mobilised
    const double t1 = sim.time_s(), v1 = sim.velocity(*id).x();
    ASSERT_TRUE(sim.run(10000).ok());
    const double t2 = sim.time_s(), v2 = sim.velocity(*id).x();
    ASSERT_GT(v2, 0.05);
    const double a = (v1 - v2) / (t2 - t1);
    EXPECT_NEAR(a, 5.0 / 7.0 * mur * 9.81, 0.01 * 5.0 / 7.0 * mur * 9.81);
    // it rolls: contact point at rest
    EXPECT_NEAR(sim.velocity(*id).x() - sim.angular_velocity(*id).y() * r, 0.0, 1e-4);
}

INSTANTIATE_TEST_SUITE_P(RollingModels, RollingDeceleration,
                         ::testing::Values(RollingModel::rvd, RollingModel::epsd),
                         [](const auto& p) { return std::string(to_string(p.param)); });

// A dumbbell resting on a plane: the plane carries its weight, split between the two spheres by
// the lever rule (centre of mass off-centre: unequal spheres).
TEST(ClumpContact, DumbbellOnAPlaneLoadsBothSpheresByTheLeverRule) {
    auto s = materials(0.3, 0.5, 0.3, 0.5);
    auto sim = make(config(2e-5, Vec3(0, 0, -9.81)), s);
    WallOptions wo;
    wo.material = s.wall;
    auto floor = sim.add_plane(*geometry::Plane::create(Vec3::Zero(), Vec3::UnitZ()), wo);
    ASSERT_TRUE(floor.ok());
    // two equal-radius spheres but a third sphere on top of one end shifts the centre of mass
    const double r = 0.004;
    auto t = ClumpTemplate::create(
        {{Vec3(-0.005, 0, 0), r}, {Vec3(0.005, 0, 0), r}, {Vec3(0.005, 0, 0.006), 0.003}}, 2600.0);
    ASSERT_TRUE(t.ok());
    auto ti = sim.add_template(*t);
    ASSERT_TRUE(ti.ok());
    ClumpSpec cs;
    cs.clump = *ti;
    cs.material = s.grain;
    // the ClumpSpec position is the centre of mass: put the two bottom spheres at z = r
    const Vec3 com = t->centre_of_mass_m();
    cs.position_m = Vec3(0, 0, r) + com;
    auto id = sim.add_clump(cs);
    ASSERT_TRUE(id.ok());
    ASSERT_TRUE(sim.run(40000).ok());
    const double wgt = sim.mass(*id) * 9.81;
    EXPECT_NEAR(sim.wall_load(*floor).force_n.z(), -wgt, 1e-6 * wgt);
    const auto cts = sim.contacts();
    ASSERT_EQ(cts.size(), 2u);
    // lever rule about the centre of mass x_c: F_left (x_c - x_l) = F_right (x_r - x_c)
    const double xc = sim.position(*id).x();
    double fl = 0, fr = 0, xl = 0, xr = 0;
    for (const auto& ci : cts) {
        if (ci.point_m.x() < xc) {
            fl = ci.normal_force_n;
            xl = ci.point_m.x();
        } else {
            fr = ci.normal_force_n;
            xr = ci.point_m.x();
        }
    }
    EXPECT_NEAR(fl + fr, wgt, 1e-6 * wgt);
    EXPECT_NEAR(fl, wgt * (xr - xc) / (xr - xl), 1e-4 * wgt);
    EXPECT_NEAR(fr, wgt * (xc - xl) / (xr - xl), 1e-4 * wgt);
    EXPECT_GT(fr, 1.2 * fl); // the loaded end carries more
}

// Two clumps colliding in free space: linear and angular momentum are conserved and they do touch.
TEST(ClumpContact, TwoClumpsCollidingConserveMomentum) {
    auto s = materials(0.6, 0.4, 0.6, 0.4);
    auto sim = make(config(5e-6, Vec3::Zero()), s);
    auto ti = sim.add_template(dumbbell(0.003, 0.0035, 2600.0));
    ASSERT_TRUE(ti.ok());
    ClumpSpec a, b;
    a.clump = b.clump = *ti;
    a.material = b.material = s.grain;
    a.position_m = Vec3(-0.008, 0.001, 0);
    a.velocity_m_s = Vec3(0.5, 0, 0);
    a.angular_velocity_rad_s = Vec3(0, 0, 20);
    b.position_m = Vec3(0.008, -0.001, 0.0005);
    b.orientation = Quat(Eigen::AngleAxisd(kPi / 2, Vec3::UnitZ()));
    b.velocity_m_s = Vec3(-0.3, 0.05, 0);
    auto ia = sim.add_clump(a), ib = sim.add_clump(b);
    ASSERT_TRUE(ia.ok() && ib.ok());
    auto momentum = [&] {
        Vec3 p = Vec3::Zero(), l = Vec3::Zero();
        for (BodyId id : {*ia, *ib}) {
            p += sim.mass(id) * sim.velocity(id);
            l += sim.position(id).cross(sim.mass(id) * sim.velocity(id)) + sim.angular_momentum(id);
        }
        return std::pair{p, l};
    };
    const auto [p0, l0] = momentum();
    const Vec3 va0 = sim.velocity(*ia);
    bool touched = false;
    for (int k = 0; k < 60 && !touched; ++k) {
        ASSERT_TRUE(sim.run(100).ok());
        touched = sim.contact_count() > 0;
    }
    ASSERT_TRUE(touched);
    ASSERT_TRUE(sim.run(6000).ok());
    const auto [p1, l1] = momentum();
    EXPECT_LT((p1 - p0).norm(), 1e-12 * p0.norm() + 1e-15);
    EXPECT_LT((l1 - l0).norm(), 1e-10 * l0.norm() + 1e-15);
    EXPECT_GT((sim.velocity(*ia) - va0).norm(), 0.1); // the collision changed it
}
