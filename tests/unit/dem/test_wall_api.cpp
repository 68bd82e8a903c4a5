// Engine APIs the DEM meters build on: sprung walls, replacing a wall's motion between runs,
// removal regions tested at every step, the per-body peak contact force.
#include "test_helpers.hpp"

#include "sowsim/geometry/mesh_generators.hpp"
#include "sowsim/geometry/primitives.hpp"

#include <cmath>
#include <limits>
#include <vector>

using namespace dem_test;

namespace {
constexpr double kPi = 3.14159265358979323846;

struct Recorder : Observer {
    std::vector<BodyRemoved> removed;
    void on_sample(const Sample&) override {}
    void on_removed(const BodyRemoved& e) override { removed.push_back(e); }
};

double sphere_mass(const Setup& s, double r) {
    return s.mats.material(s.grain).density_kg_m3 * 4.0 / 3.0 * kPi * r * r * r;
}

// Hertz peak force of an undamped head-on impact: delta_max = (15 m* v^2 / (16 E* sqrt(R*)))^0.4,
// F_max = 4/3 E* sqrt(R*) delta_max^1.5 (Johnson, Contact Mechanics, 11.2).
double hertz_peak_force_n(double e_eff, double r_eff, double m_eff, double v) {
    const double d = std::pow(15.0 * m_eff * v * v / (16.0 * e_eff * std::sqrt(r_eff)), 0.4);
    return 4.0 / 3.0 * e_eff * std::sqrt(r_eff) * std::pow(d, 1.5);
}
} // namespace

// A sphere resting on a horizontal sprung plate (opening downwards) settles where the spring
// carries its weight: s = (m g - preload) / k.
TEST(SprungWall, RestingSphereSettlesAtTheSpringDeflection) {
    auto s = materials(0.3, 0.5, 0.3, 0.5);
    auto c = config(2e-5, Vec3(0, 0, -9.81));
    auto sim = make(c, s);
    WallOptions wo;
    wo.name = "plate";
    wo.material = s.wall;
    WallSpring sp;
    sp.direction = -Vec3::UnitZ();
    sp.mass_kg = 0.01;
    sp.preload_n = 0.005;
    sp.stiffness_n_m = 10.0;
    sp.damping_n_s_m = 0.4;
    wo.spring = sp;
    auto plate = sim.add_plane(*geometry::Plane::create(Vec3::Zero(), Vec3::UnitZ()), wo);
    ASSERT_TRUE(plate.ok());
    const double r = 0.005;
    auto id = sim.add_sphere({r, s.grain, Vec3(0, 0, r)});
    ASSERT_TRUE(id.ok());
    ASSERT_TRUE(sim.run(75000).ok()); // 1.5 s, seven periods of the damped slider
    const double w = sim.mass(*id) * 9.81;
    const double s_expect = (w - sp.preload_n) / sp.stiffness_n_m;
    EXPECT_NEAR(sim.wall_opening_m(*plate), s_expect, 2e-3 * s_expect);
    EXPECT_NEAR(sim.wall_pose(*plate).translation.z(), -sim.wall_opening_m(*plate), 1e-15);
    EXPECT_NEAR(sim.wall_load(*plate).force_n.z(), -w, 2e-3 * w);
    // the sphere rides on the displaced plate
    EXPECT_LT(sim.position(*id).z(), r - 0.99 * s_expect);
    EXPECT_GT(sim.position(*id).z(), r - s_expect - 0.01 * r);
}

// A seed squeezed between a fixed wall and a sprung mesh wall (no stiffness) feels the preload.
TEST(SprungWall, SqueezedSeedFeelsThePreload) {
    auto s = materials(0.3, 0.5, 0.3, 0.5);
    auto sim = make(config(2e-5, Vec3::Zero()), s);
    const double r = 0.004;
    WallOptions fixed;
    fixed.name = "fixed";
    fixed.material = s.wall;
    ASSERT_TRUE(sim.add_plane(*geometry::Plane::create(Vec3::Zero(), Vec3::UnitX()), fixed).ok());
    // a square plate in the plane x = 2r touching the seed, normal -x (contacts are two-sided);
    // its groove lets it close by up to 1 mm (s_cam = -1 mm), so the preload squeezes the seed
    const double stop = -1e-3;
    auto mesh = geometry::make_rect_mesh(Vec3(2 * r, -0.02, -0.02), Vec3(0, 0, 0.04),
                                         Vec3(0, 0.04, 0), 2, 2);
    ASSERT_TRUE(mesh.ok()) << mesh.error().message;
    WallOptions wo;
    wo.name = "finger";
    wo.material = s.wall;
    WallSpring sp;
    sp.direction = Vec3::UnitX();
    sp.mass_kg = 0.005;
    sp.preload_n = 0.05;
    sp.damping_n_s_m = 0.5;
    auto groove =
        geometry::CamLaw::create({{geometry::CamSegmentKind::dwell, 0.0, 360.0, 0.0}}, stop);
    ASSERT_TRUE(groove.ok()) << groove.error().message;
    sp.cam = *groove;
    wo.spring = sp;
    auto finger = sim.add_mesh(std::move(*mesh), wo);
    ASSERT_TRUE(finger.ok()) << finger.error().message;
    auto id = sim.add_sphere({r, s.grain, Vec3(r, 0.001, 0.002)});
    ASSERT_TRUE(id.ok());
    auto run = sim.run(50000);
    ASSERT_TRUE(run.ok()) << run.error().message;
    const auto contacts = sim.contacts();
    ASSERT_EQ(contacts.size(), 2u);
    for (const auto& ci : contacts)
        EXPECT_NEAR(ci.normal_force_n, sp.preload_n, 0.01 * sp.preload_n)
            << "wall " << ci.wall.value;
    EXPECT_NEAR(sim.wall_load(*finger).force_n.x(), sp.preload_n, 0.01 * sp.preload_n);
    // closed until each Hertz contact carries the preload: s = -2 delta_eq
    const Material& g = s.mats.material(s.grain);
    const Material& w = s.mats.material(s.wall);
    const double e_eff = 1.0 / ((1.0 - g.poisson * g.poisson) / g.youngs_modulus_pa() +
                                (1.0 - w.poisson * w.poisson) / w.youngs_modulus_pa());
    const double delta_eq = std::pow(sp.preload_n / (4.0 / 3.0 * e_eff * std::sqrt(r)), 2.0 / 3.0);
    EXPECT_NEAR(sim.wall_opening_m(*finger), -2.0 * delta_eq, 0.02 * delta_eq);
}

// Without a seed a preloaded follower rides the cam exactly, on a rotating carrier.
TEST(SprungWall, FollowerWithoutSeedTracksTheCam) {
    auto s = materials(0.3, 0.5, 0.3, 0.5);
    auto c = config(2e-5, Vec3::Zero());
    c.force_time_step = true;
    auto sim = make(c, s);
    auto cam = geometry::finger_spoon_cam();
    ASSERT_TRUE(cam.ok());
    const double omega = 20.0;
    auto motion = geometry::RigidMotion::rotating(Vec3::Zero(), Vec3::UnitZ(), omega);
    ASSERT_TRUE(motion.ok());
    auto mesh =
        geometry::make_rect_mesh(Vec3(0.05, -0.005, -0.005), Vec3(0, 0.01, 0), Vec3(0, 0, 0.01));
    ASSERT_TRUE(mesh.ok());
    WallOptions wo;
    wo.name = "spoon";
    wo.material = s.wall;
    wo.motion = *motion;
    WallSpring sp;
    sp.direction = Vec3::UnitX(); // radial in the t = 0 frame
    sp.mass_kg = 0.01;
    sp.preload_n = 1.0; // 100 m/s^2, above the cam's largest 38 m/s^2 at 20 rad/s
    sp.stiffness_n_m = 50.0;
    sp.phase_offset_rad = 0.3;
    sp.cam = *cam;
    wo.spring = sp;
    auto spoon = sim.add_mesh(std::move(*mesh), wo);
    ASSERT_TRUE(spoon.ok());
    ASSERT_TRUE(sim.add_sphere({0.002, s.grain, Vec3(-0.3, 0.3, 0.3)}).ok());
    double worst = 0.0, lo = 1.0, hi = -1.0;
    for (int k = 0; k < 330; ++k) { // a little more than one revolution
        ASSERT_TRUE(sim.run(50).ok());
        const double phase = omega * sim.time_s() + sp.phase_offset_rad;
        const double expect = cam->displacement_m(phase);
        worst = std::max(worst, std::abs(sim.wall_opening_m(*spoon) - expect));
        lo = std::min(lo, expect);
        hi = std::max(hi, expect);
        // the plate's centre follows R(theta) (c0 + s d)
        const double th = omega * sim.time_s();
        const Vec3 c0(0.05 + sim.wall_opening_m(*spoon), 0.0, 0.0);
        const Vec3 want(std::cos(th) * c0.x(), std::sin(th) * c0.x(), 0.0);
        EXPECT_LT((sim.wall_pose(*spoon).apply(Vec3(0.05, 0, 0)) - want).norm(), 1e-9);
    }
    EXPECT_LT(worst, 1e-12);
    EXPECT_NEAR(lo, 0.0, 1e-6); // the revolution covered the whole groove
    EXPECT_NEAR(hi, 0.014, 1e-6);
}

TEST(SprungWall, RejectsBadSpring) {
    auto s = materials(0.3, 0.5, 0.3, 0.5);
    auto sim = make(config(2e-5, Vec3::Zero()), s);
    WallOptions wo;
    wo.name = "bad";
    wo.material = s.wall;
    WallSpring sp;
    sp.mass_kg = 0.0;
    wo.spring = sp;
    auto r = sim.add_plane(*geometry::Plane::create(Vec3::Zero(), Vec3::UnitZ()), wo);
    ASSERT_FALSE(r.ok());
    EXPECT_EQ(r.error().code, ErrorCode::invalid_value);
    EXPECT_NE(r.error().message.find("mass_kg"), std::string::npos) << r.error().message;
    EXPECT_NE(r.error().message.find("bad"), std::string::npos);
}

// A motor profile whose past is unchanged replaces the motion; contacts and their history stay.
TEST(SetWallMotion, ContinuousProfileReplacesTheMotion) {
    auto s = materials(0.3, 0.5, 0.3, 0.5);
    auto sim = make(config(2e-5, Vec3(0, 0, -9.81)), s);
    WallOptions wo;
    wo.name = "disc";
    wo.material = s.wall;
    wo.motion = *geometry::RigidMotion::rotating(Vec3::Zero(), Vec3::UnitZ(), 1.0);
    auto disc = sim.add_plane(*geometry::Plane::create(Vec3::Zero(), Vec3::UnitZ()), wo);
    ASSERT_TRUE(disc.ok());
    const double r = 0.004;
    auto id = sim.add_sphere({r, s.grain, Vec3(0.05, 0, r)});
    ASSERT_TRUE(id.ok());
    ASSERT_TRUE(sim.run(5000).ok()); // t1 = 0.1 s
    const double t1 = sim.time_s();
    const auto before = sim.contacts();
    ASSERT_EQ(before.size(), 1u);
    ASSERT_GT(before[0].tangential_displacement_m.norm(), 0.0);

    // omega = 3 rad/s from t = 0: the pose at t1 differs by 0.2 rad
    geometry::RotationSpec bad;
    bad.omega_rad_s = geometry::AngularProfile::constant(3.0);
    auto jump = sim.set_wall_motion(*disc, *geometry::RigidMotion::create(bad, std::nullopt));
    ASSERT_FALSE(jump.ok());
    EXPECT_EQ(jump.error().code, ErrorCode::invalid_value);
    EXPECT_NE(jump.error().message.find("disc"), std::string::npos) << jump.error().message;
    EXPECT_EQ(sim.wall_pose(*disc).rotation.angularDistance(
                  Quat(Eigen::AngleAxisd(t1, Vec3::UnitZ()))) < 1e-12,
              true);

    // the motor ramps 1 -> 3 rad/s over 0.05 s from t1
    geometry::RotationSpec ramp;
    ramp.omega_rad_s =
        *geometry::PiecewiseLinearProfile::create({{0.0, 1.0}, {t1, 1.0}, {t1 + 0.05, 3.0}});
    ASSERT_TRUE(
        sim.set_wall_motion(*disc, *geometry::RigidMotion::create(ramp, std::nullopt)).ok());
    const auto after = sim.contacts();
    ASSERT_EQ(after.size(), 1u);
    EXPECT_EQ(after[0].tangential_displacement_m, before[0].tangential_displacement_m);
    ASSERT_TRUE(sim.run(10000).ok()); // to t1 + 0.2 s
    const double t2 = sim.time_s();
    const double angle = t1 + 0.05 * 2.0 + 3.0 * (t2 - t1 - 0.05); // integral of the ramp
    EXPECT_NEAR(sim.wall_pose(*disc).rotation.angularDistance(
                    Quat(Eigen::AngleAxisd(angle, Vec3::UnitZ()))),
                0.0, 1e-9);
    EXPECT_EQ(sim.contacts().size(), 1u);
}

// A ball falling into a removal box is reported at the step its centre crosses the face, with that
// step's state, even when no neighbour rebuild falls on that step (large skin).
TEST(RemovalRegion, ReportedAtTheCrossingStep) {
    auto s = materials(0.3, 0.5, 0.3, 0.5);
    auto c = config(5e-5, Vec3(0, 0, -9.81));
    c.skin_m = 0.08;
    auto sim = make(c, s);
    const double z0 = 0.1, face = 0.05;
    auto id = sim.add_sphere({0.005, s.grain, Vec3(0, 0, z0)});
    ASSERT_TRUE(id.ok());
    RemovalRegionConfig rc;
    rc.region = {Vec3(-0.1, -0.1, -0.4), Vec3(0.1, 0.1, face)};
    auto reg = sim.add_removal_region(rc);
    ASSERT_TRUE(reg.ok());
    Recorder rec;
    auto run = sim.run(6000, &rec);
    ASSERT_TRUE(run.ok()) << run.error().message;
    ASSERT_EQ(rec.removed.size(), 1u);
    const auto& e = rec.removed[0];
    const double t_cross = std::sqrt(2.0 * (z0 - face) / 9.81);
    EXPECT_GE(e.time_s, t_cross - 1e-12);
    EXPECT_LT(e.time_s, t_cross + c.dt_s);
    EXPECT_LE(e.position_m.z(), face);
    EXPECT_NEAR(e.position_m.z(), z0 - 0.5 * 9.81 * e.time_s * e.time_s, 1e-12);
    EXPECT_NEAR(e.velocity_m_s.z(), -9.81 * e.time_s, 1e-12);
    EXPECT_EQ(e.region.value, reg->value);
    EXPECT_FALSE(sim.alive(*id));
    EXPECT_EQ(sim.removal_status(*reg).removed, 1);
    EXPECT_EQ(sim.body_count(), 0u);
}

// Peak contact force: an undamped head-on collision reaches the Hertz peak; the body that moves on
// into a removal box reports the same peak in its BodyRemoved event.
TEST(PeakContactForce, HeadOnCollisionReachesTheHertzPeak) {
    auto s = materials(1.0, 0.0, 1.0, 0.0);
    auto sim = make(config(1e-6, Vec3::Zero()), s);
    const double r = 0.005, v = 1.0;
    auto a = sim.add_sphere({r, s.grain, Vec3(-0.006, 0, 0), Vec3(v, 0, 0)});
    auto b = sim.add_sphere({r, s.grain, Vec3(0.006, 0, 0)});
    ASSERT_TRUE(a.ok() && b.ok());
    RemovalRegionConfig rc;
    rc.region = {Vec3(0.02, -0.1, -0.1), Vec3(0.1, 0.1, 0.1)};
    ASSERT_TRUE(sim.add_removal_region(rc).ok());
    EXPECT_EQ(sim.peak_contact_force_n(*a), 0.0);
    Recorder rec;
    ASSERT_TRUE(sim.run(30000, &rec).ok()); // b travels 0.014 m + in 0.03 s
    const Material& g = s.mats.material(s.grain);
    const double e_eff = g.youngs_modulus_pa() / (2.0 * (1.0 - g.poisson * g.poisson));
    const double m = sphere_mass(s, r);
    const double f_max = hertz_peak_force_n(e_eff, 0.5 * r, 0.5 * m, v);
    ASSERT_TRUE(sim.alive(*a));
    EXPECT_NEAR(sim.peak_contact_force_n(*a), f_max, 2e-3 * f_max);
    ASSERT_EQ(rec.removed.size(), 1u);
    EXPECT_EQ(rec.removed[0].id, *b);
    EXPECT_NEAR(rec.removed[0].peak_contact_force_n, f_max, 2e-3 * f_max);
    EXPECT_EQ(rec.removed[0].peak_contact_force_n, sim.peak_contact_force_n(*a));
}

TEST(PeakContactForce, WallImpactReachesTheHertzPeak) {
    auto s = materials(1.0, 0.0, 1.0, 0.0);
    auto sim = make(config(1e-6, Vec3::Zero()), s);
    WallOptions wo;
    wo.material = s.wall;
    ASSERT_TRUE(sim.add_plane(*geometry::Plane::create(Vec3::Zero(), Vec3::UnitZ()), wo).ok());
    const double r = 0.005, v = 0.8;
    auto a = sim.add_sphere({r, s.grain, Vec3(0, 0, 0.0055), Vec3(0, 0, -v)});
    ASSERT_TRUE(a.ok());
    ASSERT_TRUE(sim.run(5000).ok());
    EXPECT_GT(sim.velocity(*a).z(), 0.99 * v); // bounced
    const Material& g = s.mats.material(s.grain);
    const Material& w = s.mats.material(s.wall);
    const double e_eff = 1.0 / ((1.0 - g.poisson * g.poisson) / g.youngs_modulus_pa() +
                                (1.0 - w.poisson * w.poisson) / w.youngs_modulus_pa());
    const double f_max = hertz_peak_force_n(e_eff, r, sphere_mass(s, r), v);
    EXPECT_NEAR(sim.peak_contact_force_n(*a), f_max, 2e-3 * f_max);
}

// A bad scalar of a spring or a rocking block is refused with its own field's path and a message
// that names the wall, the block, the field and its rule (the checks are one table per block).
TEST(WallOptionChecks, EachBadFieldIsNamed) {
    auto s = materials(0.3, 0.5, 0.3, 0.5);
    auto sim = make(config(2e-5, Vec3(0, 0, -9.81)), s);
    const auto plane = *geometry::Plane::create(Vec3::Zero(), Vec3::UnitZ());
    auto refused = [&](const WallOptions& wo, const std::string& path, const std::string& text) {
        auto added = sim.add_plane(plane, wo);
        ASSERT_FALSE(added.ok()) << path;
        EXPECT_EQ(added.error().code, ErrorCode::invalid_value);
        ASSERT_EQ(added.error().fields.size(), 1u);
        EXPECT_EQ(added.error().fields[0].path, path);
        EXPECT_NE(added.error().message.find(text), std::string::npos) << added.error().message;
    };
    const double nan = std::nan(""), inf = std::numeric_limits<double>::infinity();
    WallOptions base;
    base.name = "w";
    base.material = s.wall;
    auto spring = [&](auto edit) {
        WallOptions wo = base;
        wo.spring = WallSpring{};
        edit(*wo.spring);
        return wo;
    };
    refused(spring([](WallSpring& p) { p.mass_kg = 0.0; }), "/wall/spring/mass_kg",
            "wall 'w': spring mass_kg must be positive");
    refused(spring([&](WallSpring& p) { p.preload_n = nan; }), "/wall/spring/preload_n",
            "wall 'w': spring preload_n must be finite");
    refused(spring([](WallSpring& p) { p.stiffness_n_m = -1.0; }), "/wall/spring/stiffness_n_m",
            "wall 'w': spring stiffness_n_m must be >= 0");
    refused(spring([&](WallSpring& p) { p.damping_n_s_m = nan; }), "/wall/spring/damping_n_s_m",
            "wall 'w': spring damping_n_s_m must be >= 0");
    refused(spring([&](WallSpring& p) { p.max_opening_m = inf; }), "/wall/spring/max_opening_m",
            "wall 'w': spring max_opening_m must be positive");
    refused(spring([&](WallSpring& p) { p.phase_offset_rad = -inf; }),
            "/wall/spring/phase_offset_rad", "wall 'w': spring phase_offset_rad must be finite");
    auto rocking = [&](auto edit) {
        WallOptions wo = base;
        wo.rocking = WallRocking{};
        edit(*wo.rocking);
        return wo;
    };
    refused(rocking([](WallRocking& r) { r.inertia_kg_m2 = -1e-6; }), "/wall/rocking/inertia_kg_m2",
            "wall 'w': rocking inertia_kg_m2 must be positive");
    refused(rocking([](WallRocking& r) { r.stiffness_nm_rad = -2.0; }),
            "/wall/rocking/stiffness_nm_rad", "wall 'w': rocking stiffness_nm_rad must be >= 0");
    refused(rocking([&](WallRocking& r) { r.damping_nm_s_rad = nan; }),
            "/wall/rocking/damping_nm_s_rad", "wall 'w': rocking damping_nm_s_rad must be >= 0");
    // The first bad field of a block is the one named.
    refused(spring([](WallSpring& p) {
                p.stiffness_n_m = -1.0;
                p.max_opening_m = 0.0;
            }),
            "/wall/spring/stiffness_n_m", "stiffness_n_m must be >= 0");
    EXPECT_TRUE(sim.add_plane(plane, spring([](WallSpring&) {})).ok());
    EXPECT_TRUE(sim.add_plane(plane, rocking([](WallRocking&) {})).ok());
}

// A material pair the bodies or walls meet without coefficients stops the run before its first
// step, naming the pair (particle-particle first, then particle-wall).
TEST(PairCheck, AnUndefinedPairIsNamed) {
    auto run_error = [](bool rubber_sphere, bool glass_wall) {
        auto s = materials(0.3, 0.5, 0.3, 0.5);
        const MaterialIdx rubber = s.mats.add({"rubber", 1100.0, 1.0e6, 0.45});
        const MaterialIdx glass = s.mats.add({"glass", 2500.0, 2.6e10, 0.22});
        s.mats.set_pair(rubber, rubber, {0.5, 0.5, 0.0});
        s.mats.set_pair(rubber, s.wall, {0.5, 0.5, 0.0});
        auto sim = make(config(1e-5, Vec3(0, 0, -9.81)), s);
        EXPECT_TRUE(sim.add_sphere({0.002, s.grain, Vec3(0, 0, 0.01)}).ok());
        if (rubber_sphere) {
            EXPECT_TRUE(sim.add_sphere({0.002, rubber, Vec3(0.02, 0, 0.01)}).ok());
        }
        WallOptions wo;
        wo.material = glass_wall ? glass : s.wall;
        EXPECT_TRUE(sim.add_plane(*geometry::Plane::create(Vec3::Zero(), Vec3::UnitZ()), wo).ok());
        auto ran = sim.run(1);
        return ran.ok() ? std::string("ran")
                        : ran.error().fields.at(0).path + " " + ran.error().message;
    };
    EXPECT_EQ(run_error(false, false), "ran");
    EXPECT_EQ(run_error(true, false),
              "/pairs no interaction coefficients for the material pair grain - rubber");
    EXPECT_EQ(run_error(false, true),
              "/pairs no interaction coefficients for the particle-wall pair grain - glass");
    EXPECT_EQ(run_error(true, true),
              "/pairs no interaction coefficients for the material pair grain - rubber");
}
