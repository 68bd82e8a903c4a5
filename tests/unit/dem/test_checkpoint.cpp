// Simulation::export_state / import_state: a run saved at step k, restored into a fresh
// simulation built the same way and run on to step n is bit-identical to the uninterrupted run
// (positions, velocities, spins, contact history, wall loads, spring openings, rebuild count);
// a corrupt, truncated or foreign buffer is refused with an Error and changes nothing.
#include "test_helpers.hpp"

#include "sowsim/dem/checkpoint_codec.hpp"
#include "sowsim/geometry/mesh_generators.hpp"
#include "sowsim/geometry/motion.hpp"
#include "sowsim/geometry/primitives.hpp"

#include <cstring>
#include <functional>

using namespace dem_test;

namespace {

// Everything a step leaves behind that the test can see from outside, compared as raw bytes.
struct Observed {
    std::int64_t step = 0;
    std::int64_t rebuilds = 0;
    std::vector<double> values;       // per body state, wall loads, spring openings, energies
    std::vector<double> history;      // tangential spring of every touching contact
    std::vector<std::uint32_t> pairs; // who touches whom, in contact order
};

Observed observe(const Simulation& sim) {
    Observed o;
    o.step = sim.step();
    o.rebuilds = sim.timings().rebuilds;
    for (BodyId id : sim.body_ids()) {
        o.pairs.push_back(id.value);
        for (const Vec3& v : {sim.position(id), sim.velocity(id), sim.angular_velocity(id),
                              sim.angular_momentum(id)})
            o.values.insert(o.values.end(), {v.x(), v.y(), v.z()});
        const Quat q = sim.orientation(id);
        o.values.insert(o.values.end(), {q.w(), q.x(), q.y(), q.z()});
        o.values.push_back(sim.peak_contact_force_n(id));
    }
    for (std::uint32_t w = 0; w < sim.wall_count(); ++w) {
        const WallLoad l = sim.wall_load(WallIdx{w});
        o.values.insert(o.values.end(),
                        {l.force_n.x(), l.force_n.y(), l.force_n.z(), l.torque_nm.z(), l.power_w,
                         sim.wall_work_j(WallIdx{w}), sim.wall_opening_m(WallIdx{w})});
    }
    const Energies e = sim.energies();
    o.values.insert(o.values.end(), {e.translational_j, e.rotational_j, e.elastic_j});
    for (const ContactInfo& c : sim.contacts()) {
        o.pairs.insert(o.pairs.end(), {c.a.value, c.b.valid() ? c.b.value : 0xffffffffu,
                                       c.wall.valid() ? c.wall.value : 0xffffffffu});
        o.history.insert(o.history.end(),
                         {c.tangential_displacement_m.x(), c.tangential_displacement_m.y(),
                          c.tangential_displacement_m.z(), c.overlap_m});
    }
    return o;
}

bool same_bits(const std::vector<double>& a, const std::vector<double>& b) {
    return a.size() == b.size() && std::memcmp(a.data(), b.data(), a.size() * sizeof(double)) == 0;
}

void expect_identical(const Observed& a, const Observed& b) {
    EXPECT_EQ(a.step, b.step);
    EXPECT_EQ(a.rebuilds, b.rebuilds);
    EXPECT_EQ(a.pairs, b.pairs);
    EXPECT_EQ(a.values.size(), b.values.size());
    EXPECT_TRUE(same_bits(a.values, b.values)) << "body or wall state differs";
    EXPECT_EQ(a.history.size(), b.history.size());
    EXPECT_TRUE(same_bits(a.history, b.history)) << "contact history differs";
}

using Builder = std::function<Simulation(int threads)>;

// Spheres poured by an inserter into a box, stirred by a turning paddle mesh, one corner
// draining through a removal region, a sprung plate on one side.
Simulation sphere_scene(int threads) {
    auto s = materials(0.5, 0.5, 0.4, 0.4, 0.05);
    auto c = config(1e-5, Vec3(0, 0, -9.81), 0.1);
    c.threads = threads;
    c.contact.rolling = RollingModel::epsd; // the model with the most history
    c.guards.energy_check_every = 500;
    auto sim = make(c, s);
    add_box_planes(sim, Vec3(-0.02, -0.02, 0.0), Vec3(0.02, 0.02, 0.2), s.wall, 0, 4); // sides
    WallOptions wo;
    wo.material = s.wall;
    auto paddle = geometry::make_rect_mesh(Vec3(-0.012, 0.0, 0.001), Vec3(0.024, 0.0, 0.0),
                                           Vec3(0.0, 0.0, 0.012), 4, 2);
    EXPECT_TRUE(paddle.ok());
    WallOptions po = wo;
    po.name = "paddle";
    auto motion = geometry::RigidMotion::rotating(Vec3::Zero(), Vec3::UnitZ(), 20.0);
    EXPECT_TRUE(motion.ok());
    po.motion = *motion;
    EXPECT_TRUE(sim.add_mesh(std::move(*paddle), po).ok());
    auto floor = geometry::make_rect_mesh(Vec3(-0.02, -0.02, 0.0), Vec3(0.04, 0.0, 0.0),
                                          Vec3(0.0, 0.04, 0.0), 2, 2);
    EXPECT_TRUE(floor.ok());
    WallOptions fo = wo;
    fo.name = "sprung floor";
    WallSpring sp;
    sp.direction = Vec3(0, 0, -1);
    sp.mass_kg = 0.02;
    sp.preload_n = 0.05;
    sp.stiffness_n_m = 40.0;
    sp.damping_n_s_m = 0.5;
    sp.max_opening_m = 0.004;
    fo.spring = sp;
    EXPECT_TRUE(sim.add_mesh(std::move(*floor), fo).ok());
    InserterConfig ic;
    ic.region = {Vec3(-0.018, -0.018, 0.015), Vec3(0.018, 0.018, 0.06)};
    ic.rate = 20000;
    ic.interval_s = 0.002;
    ic.max_count = 160;
    ic.material = s.grain;
    ic.diameters = SizeDistribution::normal(0.004, 0.0004, 0.003, 0.005);
    ic.velocity_m_s = Vec3(0, 0, -0.5);
    ic.velocity_jitter_m_s = 0.3;
    ic.seed = 7;
    EXPECT_TRUE(sim.add_inserter(ic).ok());
    EXPECT_TRUE(
        sim.add_removal_region({{Vec3(0.012, 0.012, -0.01), Vec3(0.03, 0.03, 0.004)}}).ok());
    return sim;
}

// Two-sphere clumps poured into a box stirred by a turning bar mesh.
Simulation clump_scene(int threads) {
    auto s = materials(0.5, 0.5, 0.4, 0.4, 0.02);
    auto c = config(1e-5, Vec3(0, 0, -9.81), 0.1);
    c.threads = threads;
    auto sim = make(c, s);
    add_box_planes(sim, Vec3(-0.02, -0.02, 0.0), Vec3(0.02, 0.02, 0.2), s.wall);
    WallOptions wo;
    wo.material = s.wall;
    auto tmpl = ClumpTemplate::create({{Vec3(-0.0015, 0, 0), 0.002}, {Vec3(0.0015, 0, 0), 0.0018}},
                                      2600.0, 120);
    EXPECT_TRUE(tmpl.ok());
    auto t = sim.add_template(std::move(*tmpl));
    EXPECT_TRUE(t.ok());
    auto bar = geometry::make_box_mesh(Vec3(-0.012, -0.003, 0.002), Vec3(0.012, 0.003, 0.008));
    EXPECT_TRUE(bar.ok());
    WallOptions bo = wo;
    bo.name = "rocker";
    auto motion = geometry::RigidMotion::rotating(Vec3::Zero(), Vec3::UnitZ(), 10.0);
    EXPECT_TRUE(motion.ok());
    bo.motion = *motion;
    EXPECT_TRUE(sim.add_mesh(std::move(*bar), bo).ok());
    InserterConfig ic;
    ic.region = {Vec3(-0.017, -0.017, 0.02), Vec3(0.017, 0.017, 0.07)};
    ic.rate = 30000;
    ic.interval_s = 0.002;
    ic.max_count = 90;
    ic.material = s.grain;
    ic.clump = *t;
    ic.velocity_jitter_m_s = 0.3;
    ic.seed = 11;
    EXPECT_TRUE(sim.add_inserter(ic).ok());
    return sim;
}

void check_resume(const Builder& build, int threads, std::int64_t k, std::int64_t n) {
    // uninterrupted, in the same 500-step run() calls the resumed one makes
    Simulation whole = build(threads);
    for (std::int64_t done = 0; done < n; done += 500)
        ASSERT_TRUE(whole.run(std::min<std::int64_t>(500, n - done)).ok());
    const Observed ref = observe(whole);
    ASSERT_GT(ref.history.size(), 20u) << "the scene must have contacts with history";

    Simulation first = build(threads);
    for (std::int64_t done = 0; done < k; done += 500)
        ASSERT_TRUE(first.run(std::min<std::int64_t>(500, k - done)).ok());
    auto state = first.export_state();
    ASSERT_TRUE(state.ok()) << state.error().message;

    Simulation resumed = build(threads);
    auto imported = resumed.import_state(*state);
    ASSERT_TRUE(imported.ok()) << imported.error().message;
    EXPECT_EQ(resumed.step(), k);
    expect_identical(observe(resumed), observe(first));
    for (std::int64_t done = k; done < n; done += 500)
        ASSERT_TRUE(resumed.run(std::min<std::int64_t>(500, n - done)).ok());
    expect_identical(observe(resumed), ref);

    // exporting leaves the exporter's own path unchanged
    for (std::int64_t done = k; done < n; done += 500)
        ASSERT_TRUE(first.run(std::min<std::int64_t>(500, n - done)).ok());
    expect_identical(observe(first), ref);
}

} // namespace

TEST(Checkpoint, SphereSceneWithWallsMovingMeshAndSpringResumesBitIdentical) {
    check_resume(sphere_scene, 1, 7000, 12000);
}

// Two threads split pairs and walls by ranges that import recomputes; kept short because OpenMP
// barriers crawl on an oversubscribed machine.
TEST(Checkpoint, SphereSceneResumesBitIdenticalAtTwoThreads) {
    check_resume(sphere_scene, 2, 4500, 6000);
}

TEST(Checkpoint, ClumpSceneResumesBitIdentical) {
    check_resume(clump_scene, 1, 8000, 14000);
}

TEST(Checkpoint, CorruptTruncatedAndForeignStatesAreRefused) {
    Simulation a = sphere_scene(1);
    ASSERT_TRUE(a.run(3000).ok());
    auto state = a.export_state();
    ASSERT_TRUE(state.ok());
    const std::vector<std::uint8_t> good = *state;

    Simulation b = sphere_scene(1);
    ASSERT_TRUE(b.run(1000).ok());
    const Observed before = observe(b);
    auto refused = [&](std::vector<std::uint8_t> bytes, const std::string& phrase) {
        auto r = b.import_state(bytes);
        ASSERT_FALSE(r.ok()) << phrase;
        EXPECT_EQ(r.error().code, ErrorCode::invalid_value);
        EXPECT_NE(r.error().message.find(phrase), std::string::npos) << r.error().message;
        ASSERT_FALSE(r.error().fields.empty());
        EXPECT_EQ(r.error().fields[0].path, "/checkpoint");
    };
    auto flipped = good;
    flipped[flipped.size() / 2] ^= 0x10;
    refused(flipped, "digest");
    refused(std::vector<std::uint8_t>(good.begin(), good.begin() + good.size() / 3), "truncated");
    refused(std::vector<std::uint8_t>(good.begin(), good.begin() + 10), "shorter than");
    auto foreign = good;
    foreign[0] = 'X';
    refused(foreign, "wrong magic");
    auto version = good;
    version[8] = 99;
    refused(version, "format version 99");
    // a frame whose digest is right but whose payload lies about its sizes
    const auto payload = std::span<const std::uint8_t>(good).subspan(
        kFrameHeaderBytes, good.size() - kFrameHeaderBytes - 64);
    refused(frame("SOWDEMST", 1, payload), "");
    // a state of another set-up
    Simulation clumps = clump_scene(1);
    ASSERT_TRUE(clumps.run(500).ok());
    auto other = clumps.export_state();
    ASSERT_TRUE(other.ok());
    refused(*other, "not its set-up");
    // nothing changed, and the good state still imports
    expect_identical(observe(b), before);
    EXPECT_TRUE(b.import_state(good).ok());
    EXPECT_EQ(b.step(), 3000);
}
