// Rocking walls (WallOptions::rocking): a plate turning about a pivot axis under the particles'
// torque against a rotational spring and damper.
#include "test_helpers.hpp"

#include "sowsim/geometry/mesh_generators.hpp"

#include <cmath>
#include <numbers>
#include <vector>

using namespace dem_test;

namespace {

constexpr double kPi = std::numbers::pi;
constexpr double kG = 9.81;
constexpr double kR = 0.005;        // sphere radius
constexpr double kInertia = 1e-5;   // kg m^2
constexpr double kStiffness = 0.02; // N m / rad
constexpr double kZeta = 0.05;      // damping ratio of the free plate
constexpr double kDt = 2e-5;

double damping() {
    return 2.0 * kZeta * std::sqrt(kStiffness * kInertia);
}

// A 100 mm square plate in z = 0 (contacts are two-sided; the sphere rests on top), rocking about
// the x axis through the origin.
WallOptions plate_options(const Setup& s, double damping_nm_s_rad) {
    WallOptions wo;
    wo.name = "plate";
    wo.material = s.wall;
    WallRocking r;
    r.pivot_m = Vec3::Zero();
    r.axis = Vec3::UnitX();
    r.inertia_kg_m2 = kInertia;
    r.stiffness_nm_rad = kStiffness;
    r.damping_nm_s_rad = damping_nm_s_rad;
    r.max_angle_rad = 0.3;
    wo.rocking = r;
    return wo;
}

geometry::TriangleMesh plate_mesh() {
    auto mesh = geometry::make_rect_mesh(Vec3(-0.05, -0.05, 0.0), Vec3(0.1, 0.0, 0.0),
                                         Vec3(0.0, 0.1, 0.0), 4, 4);
    EXPECT_TRUE(mesh.ok());
    return std::move(*mesh);
}

Setup rolling_materials() {
    // rolling friction 0.1 holds the sphere on the plate tilted by ~1 deg
    return materials(0.3, 0.5, 0.3, 0.5, 0.1);
}

// Static balance of a sphere resting on the tilted plate: contact force, friction and the rolling
// couple that keeps it from rolling down together balance its weight, so their moment about the
// x axis is that of the weight at the centre, -m g y_centre.
double weight_moment(const Simulation& sim, BodyId id) {
    return -sim.mass(id) * kG * sim.position(id).y();
}

} // namespace

// An off-centre sphere turns the plate to psi = M / k; a centred one leaves it level.
TEST(RockingWall, OffCentreLoadReachesTheStaticAngle) {
    for (const double y0 : {0.03, 0.0}) {
        const auto s = rolling_materials();
        auto sim = make(config(kDt, Vec3(0, 0, -kG)), s);
        auto plate = sim.add_mesh(plate_mesh(), plate_options(s, damping()));
        ASSERT_TRUE(plate.ok()) << plate.error().message;
        auto id = sim.add_sphere({kR, s.grain, Vec3(0.0, y0, kR)});
        ASSERT_TRUE(id.ok());
        // 4 s: the loaded plate's oscillation (zeta ~ 0.05 at ~40 rad/s) decays to ~1e-3
        auto run = sim.run(200000);
        ASSERT_TRUE(run.ok()) << run.error().message;
        const double psi = sim.wall_rocking_angle_rad(*plate);
        const double expect = weight_moment(sim, *id) / kStiffness;
        if (y0 > 0.0) {
            EXPECT_NEAR(psi, -sim.mass(*id) * kG * y0 / kStiffness, 0.02 * std::abs(expect));
            EXPECT_NEAR(psi, expect, 2e-3 * std::abs(expect));
            EXPECT_LT(psi, -0.015); // it did turn (~1.1 deg), the loaded side down
            // the wall's pose is the rotation by psi about the axis
            const Vec3 edge = sim.wall_pose(*plate).apply(Vec3(0.0, 0.05, 0.0));
            EXPECT_NEAR(edge.z(), 0.05 * std::sin(psi), 1e-12);
        } else {
            EXPECT_LT(std::abs(psi), 1e-5);
        }
        // the sphere went with the plate
        EXPECT_NEAR(sim.position(*id).y() * std::sin(psi) + kR * std::cos(psi),
                    sim.position(*id).z(), 1e-3 * kR); // (the Hertz overlap is ~3 um)
    }
}

// With the load taken away the plate swings back freely: period 2 pi / (omega_n sqrt(1 -
// zeta^2)) with omega_n = sqrt(k / I), each swing smaller by exp(-2 pi zeta / sqrt(1 - zeta^2)).
TEST(RockingWall, FreeOscillationHasTheDampedPeriodAndDecay) {
    const auto s = rolling_materials();
    auto sim = make(config(kDt, Vec3(0, 0, -kG)), s);
    auto plate = sim.add_mesh(plate_mesh(), plate_options(s, damping()));
    ASSERT_TRUE(plate.ok());
    auto id = sim.add_sphere({kR, s.grain, Vec3(0.0, 0.03, kR)});
    ASSERT_TRUE(id.ok());
    ASSERT_TRUE(sim.run(200000).ok());
    const double psi0 = sim.wall_rocking_angle_rad(*plate);
    ASSERT_LT(psi0, -0.015);
    ASSERT_TRUE(sim.remove_body(*id));

    std::vector<double> t, psi;
    for (int k = 0; k < 5000; ++k) { // 1 s, seven periods
        ASSERT_TRUE(sim.run(10).ok());
        t.push_back(sim.time_s());
        psi.push_back(sim.wall_rocking_angle_rad(*plate));
    }
    // upward zero crossings (linear interpolation) and the peak after each
    std::vector<double> up, peak;
    for (std::size_t k = 1; k < psi.size(); ++k)
        if (psi[k - 1] < 0.0 && psi[k] >= 0.0)
            up.push_back(t[k - 1] + (t[k] - t[k - 1]) * (-psi[k - 1]) / (psi[k] - psi[k - 1]));
    ASSERT_GE(up.size(), 5u);
    for (std::size_t j = 0; j + 1 < up.size(); ++j) {
        double hi = 0.0;
        for (std::size_t k = 0; k < t.size(); ++k)
            if (t[k] > up[j] && t[k] < up[j + 1])
                hi = std::max(hi, psi[k]);
        peak.push_back(hi);
    }
    const double omega_n = std::sqrt(kStiffness / kInertia);
    const double root = std::sqrt(1.0 - kZeta * kZeta);
    const double period = 2.0 * kPi / (omega_n * root);
    const double measured = (up.back() - up.front()) / static_cast<double>(up.size() - 1);
    EXPECT_NEAR(measured, period, 2e-3 * period);
    const double decay = std::exp(-2.0 * kPi * kZeta / root);
    for (std::size_t j = 0; j + 1 < peak.size(); ++j)
        EXPECT_NEAR(peak[j + 1] / peak[j], decay, 5e-3) << "swing " << j;
    // the first swing starts from the loaded angle
    EXPECT_NEAR(peak.front(), -psi0 * std::exp(-kZeta * omega_n * 0.5 * period), 0.02 * -psi0);
}

// On a sprung slider the pivot moves with the opening: the plate sinks by (W - preload) / k_s
// and turns by M / k as if each carried the load alone.
TEST(RockingWall, RidesOnASprungSlider) {
    const auto s = rolling_materials();
    auto sim = make(config(kDt, Vec3(0, 0, -kG)), s);
    WallOptions wo = plate_options(s, damping());
    WallSpring sp;
    sp.direction = -Vec3::UnitZ();
    sp.mass_kg = 0.01;
    sp.preload_n = 0.005;
    sp.stiffness_n_m = 10.0;
    sp.damping_n_s_m = 0.4;
    wo.spring = sp;
    auto plate = sim.add_mesh(plate_mesh(), wo);
    ASSERT_TRUE(plate.ok()) << plate.error().message;
    auto id = sim.add_sphere({kR, s.grain, Vec3(0.0, 0.03, kR)});
    ASSERT_TRUE(id.ok());
    ASSERT_TRUE(sim.run(200000).ok());
    const double w = sim.mass(*id) * kG;
    const double s_expect = (w - sp.preload_n) / sp.stiffness_n_m;
    EXPECT_NEAR(sim.wall_opening_m(*plate), s_expect, 5e-3 * s_expect);
    const double psi = sim.wall_rocking_angle_rad(*plate);
    EXPECT_NEAR(psi, weight_moment(sim, *id) / kStiffness, 2e-3 * std::abs(psi));
    // the pivot (the origin at t = 0) went down by the opening and stayed on the axis
    const Vec3 pivot = sim.wall_pose(*plate).apply(Vec3::Zero());
    EXPECT_NEAR(pivot.z(), -sim.wall_opening_m(*plate), 1e-12);
    EXPECT_NEAR(pivot.y(), 0.0, 1e-12);
}

// A checkpoint carries the angle and its rate: the restored run goes on bit-identically.
TEST(RockingWall, CheckpointResumesBitIdentically) {
    const auto s = rolling_materials();
    auto build = [&](Simulation& sim) {
        ASSERT_TRUE(sim.add_mesh(plate_mesh(), plate_options(s, damping())).ok());
        ASSERT_TRUE(sim.add_sphere({kR, s.grain, Vec3(0.0, 0.03, kR)}).ok());
    };
    auto a = make(config(kDt, Vec3(0, 0, -kG)), s);
    build(a);
    ASSERT_TRUE(a.run(3000).ok()); // mid-swing
    auto bytes = a.export_state();
    ASSERT_TRUE(bytes.ok()) << bytes.error().message;
    auto b = make(config(kDt, Vec3(0, 0, -kG)), s);
    build(b);
    auto imported = b.import_state(*bytes);
    ASSERT_TRUE(imported.ok()) << imported.error().message;
    ASSERT_TRUE(a.run(3000).ok());
    ASSERT_TRUE(b.run(3000).ok());
    EXPECT_NE(a.wall_rocking_angle_rad(WallIdx{0}), 0.0);
    EXPECT_EQ(a.wall_rocking_angle_rad(WallIdx{0}), b.wall_rocking_angle_rad(WallIdx{0}));
    const BodyId id = a.body_ids().front();
    EXPECT_EQ(a.position(id), b.position(id));
    EXPECT_EQ(a.velocity(id), b.velocity(id));
}

TEST(RockingWall, RejectsBadRocking) {
    const auto s = rolling_materials();
    auto sim = make(config(kDt, Vec3::Zero()), s);
    WallOptions wo = plate_options(s, 0.0);
    wo.name = "bad";
    wo.rocking->inertia_kg_m2 = 0.0;
    auto r = sim.add_mesh(plate_mesh(), wo);
    ASSERT_FALSE(r.ok());
    EXPECT_EQ(r.error().code, ErrorCode::invalid_value);
    EXPECT_NE(r.error().message.find("inertia_kg_m2"), std::string::npos) << r.error().message;
    EXPECT_NE(r.error().message.find("bad"), std::string::npos);
    wo = plate_options(s, 0.0);
    WallSpring sp;
    sp.direction_in_world = true;
    wo.spring = sp;
    r = sim.add_mesh(plate_mesh(), wo);
    ASSERT_FALSE(r.ok());
    EXPECT_NE(r.error().message.find("direction_in_world"), std::string::npos);
}
