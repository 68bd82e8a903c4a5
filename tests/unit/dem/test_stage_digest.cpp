// Digests of whole runs through every stage of the engine (neighbour rebuild, pair and wall
// contacts on planes, an analytic cylinder and meshes, a sprung rocking plate, clumps, insertion
// and removal, samples): a hash of the exported state (positions, velocities, angular momenta,
// contact history, neighbour lists, walls, counters) and of everything a caller can read back
// (the time-step report included).
// The test asserts run-to-run identity at one and two threads and that the two thread counts
// agree to rounding; it prints the digests so that a refactor of the engine can be checked
// bit-identical by comparing them before and after (a fixed hash here would break on any change
// of physics, which is not what the test is for).
#include "test_helpers.hpp"

#include "sowsim/geometry/mesh_generators.hpp"
#include "sowsim/geometry/primitives.hpp"

#include <cmath>
#include <cstdio>
#include <cstring>
#include <string>

using namespace dem_test;

namespace {

// FNV-1a, 64 bits, over raw bytes (doubles by their bit patterns: -0.0 and NaN payloads count).
struct Digest {
    std::uint64_t h = 1469598103934665603ull;
    void bytes(const void* p, std::size_t n) {
        const auto* c = static_cast<const unsigned char*>(p);
        for (std::size_t i = 0; i < n; ++i) {
            h ^= c[i];
            h *= 1099511628211ull;
        }
    }
    template <class T> void value(const T& v) { bytes(&v, sizeof v); }
    void vec(const Vec3& v) {
        value(v.x());
        value(v.y());
        value(v.z());
    }
};

// Hashes every event and sample the run reports.
class DigestObserver : public Observer {
public:
    Digest d;
    std::int64_t removed = 0, inserted = 0, samples = 0;
    void on_sample(const Sample& s) override {
        ++samples;
        d.value(s.step);
        d.value(s.bodies);
        d.value(s.contacts);
        d.value(s.energies.total_j());
        for (const auto& w : s.walls) {
            d.vec(w.force_n);
            d.vec(w.torque_nm);
        }
    }
    void on_removed(const BodyRemoved& r) override {
        ++removed;
        d.value(r.time_s);
        d.value(r.id.value);
        d.vec(r.position_m);
        d.vec(r.velocity_m_s);
        d.value(r.peak_contact_force_n);
    }
    void on_inserted(const BodyInserted& e) override {
        ++inserted;
        d.value(e.time_s);
        d.value(e.id.value);
    }
};

struct RunResult {
    std::uint64_t state = 0;    // export_state's bytes
    std::uint64_t readback = 0; // contacts(), loads, energies, statuses, observer events
    ParticleSnapshot particles;
    std::int64_t removed = 0, inserted = 0, contacts = 0;
};

RunResult finish(Simulation& sim, DigestObserver& obs, std::size_t inserters, std::size_t regions) {
    RunResult r;
    obs.d.value(sim.timings().rebuilds);
    obs.d.value(sim.timings().particle_steps);
    sim.reset_timings(); // the state carries the timings: keep the clock's readings out
    auto st = sim.export_state();
    EXPECT_TRUE(st.ok());
    Digest ds;
    if (st.ok())
        ds.bytes(st->data(), st->size());
    r.state = ds.h;
    Digest& d = obs.d;
    for (const auto& c : sim.contacts()) {
        d.value(c.a.value);
        d.value(c.b.value);
        d.value(c.wall.value);
        d.vec(c.point_m);
        d.vec(c.normal);
        d.value(c.overlap_m);
        d.value(c.normal_force_n);
        d.vec(c.force_on_a_n);
        d.vec(c.tangential_displacement_m);
    }
    for (const auto& w : sim.wall_loads()) {
        d.vec(w.force_n);
        d.vec(w.torque_nm);
        d.vec(w.rolling_torque_nm);
        d.value(w.power_w);
        d.value(w.contacts);
    }
    for (std::size_t k = 0; k < sim.wall_count(); ++k) {
        d.value(sim.wall_work_j(WallIdx{static_cast<std::uint32_t>(k)}));
        d.value(sim.wall_opening_m(WallIdx{static_cast<std::uint32_t>(k)}));
        d.value(sim.wall_rocking_angle_rad(WallIdx{static_cast<std::uint32_t>(k)}));
    }
    const auto e = sim.energies();
    d.value(e.translational_j);
    d.value(e.rotational_j);
    d.value(e.elastic_j);
    for (std::size_t k = 0; k < inserters; ++k) {
        const auto s = sim.inserter_status(InserterIdx{static_cast<std::uint32_t>(k)});
        d.value(s.inserted);
        d.value(s.deficit);
    }
    for (std::size_t k = 0; k < regions; ++k)
        d.value(sim.removal_status(RegionIdx{static_cast<std::uint32_t>(k)}).removed);
    for (const BodyId id : sim.body_ids())
        d.value(sim.peak_contact_force_n(id));
    d.value(sim.contact_count());
    const TimeStepReport ts = sim.time_step_report();
    for (const double v :
         {ts.dt_s, ts.rayleigh_time_s, ts.rayleigh_fraction, ts.hertz_contact_time_s,
          ts.impact_speed_m_s, ts.steps_per_contact, ts.smallest_radius_m})
        d.value(v);
    r.readback = d.h;
    r.particles = sim.snapshot();
    r.removed = obs.removed;
    r.inserted = obs.inserted;
    r.contacts = static_cast<std::int64_t>(sim.contact_count());
    return r;
}

// Polydisperse spheres poured into a box of planes; a removal region takes those reaching one
// bottom corner. Rolling: EPSD (the model with the most history).
RunResult plane_box(int threads) {
    auto s = materials(0.5, 0.5, 0.4, 0.4, 0.05);
    auto c = config(1e-5, Vec3(0, 0, -9.81), 0.1);
    c.threads = threads;
    c.sample_every = 500;
    c.contact.rolling = RollingModel::epsd;
    auto sim = make(c, s);
    add_box_planes(sim, Vec3(-0.02, -0.02, 0.0), Vec3(0.02, 0.02, 0.2), s.wall);
    InserterConfig ic;
    ic.region = {Vec3(-0.02, -0.02, 0.0), Vec3(0.02, 0.02, 0.05)};
    ic.rate = 1e5;
    ic.interval_s = 0.002;
    ic.max_count = 300;
    ic.material = s.grain;
    ic.diameters = SizeDistribution::normal(0.004, 0.0004, 0.003, 0.005);
    ic.velocity_m_s = Vec3(0.0, 0.0, -0.5);
    ic.velocity_jitter_m_s = 0.5;
    ic.seed = 42;
    EXPECT_TRUE(sim.add_inserter(ic).ok());
    EXPECT_TRUE(
        sim.add_removal_region({{Vec3(-0.02, -0.02, 0.0), Vec3(-0.008, -0.008, 0.006)}}).ok());
    DigestObserver obs;
    EXPECT_TRUE(sim.run(4000, &obs).ok());
    return finish(sim, obs, 1, 1);
}

// A capped cylinder mesh turning about its horizontal axis (the LIGGGHTS drum's construction)
// filled by an inserter. Rolling: CDT.
RunResult mesh_drum(int threads) {
    auto s = materials(0.43, 0.6, 0.32, 0.45, 0.08);
    auto c = config(1e-5, Vec3(0, 0, -9.81), 0.1);
    c.threads = threads;
    c.sample_every = 1000;
    c.contact.rolling = RollingModel::cdt;
    auto sim = make(c, s);
    geometry::CylinderMeshSpec spec;
    spec.base_center = Vec3(0.0, -0.01, 0.0);
    spec.axis_dir = Vec3::UnitY();
    spec.radius_m = 0.03;
    spec.length_m = 0.02;
    spec.segments = 48;
    spec.radial_ref = Vec3::UnitX();
    auto mesh = geometry::make_cylinder_mesh(spec);
    EXPECT_TRUE(mesh.ok());
    WallOptions wo;
    wo.name = "drum";
    wo.material = s.wall;
    auto motion = geometry::RigidMotion::rotating(Vec3::Zero(), Vec3::UnitY(), 6.0);
    EXPECT_TRUE(motion.ok());
    wo.motion = *motion;
    EXPECT_TRUE(sim.add_mesh(std::move(*mesh), wo).ok());
    InserterConfig ic;
    ic.region = {Vec3(-0.016, -0.007, -0.016), Vec3(0.016, 0.007, 0.016)};
    ic.rate = 1e5;
    ic.interval_s = 0.003;
    ic.max_count = 150;
    ic.material = s.grain;
    ic.diameters = SizeDistribution::uniform(0.003, 0.004);
    ic.velocity_m_s = Vec3(0.3, 0.0, -1.0);
    ic.seed = 7;
    EXPECT_TRUE(sim.add_inserter(ic).ok());
    DigestObserver obs;
    EXPECT_TRUE(sim.run(4000, &obs).ok());
    return finish(sim, obs, 1, 0);
}

// Three-sphere clumps dropped into a box of planes onto a sprung rocking mesh plate, around an
// analytic capped rod; a removal region takes those reaching one corner of the plate.
RunResult clump_plate(int threads) {
    auto s = materials(0.4, 0.5, 0.35, 0.45, 0.05);
    auto c = config(1e-5, Vec3(0, 0, -9.81), 0.1);
    c.threads = threads;
    c.sample_every = 1000;
    auto sim = make(c, s);
    // Planes 1-4: the x = +0.02 side, both y sides and a floor 10 mm below the plate; the
    // x = -0.02 side stays open (the scene as its digest was taken).
    add_box_planes(sim, Vec3(-0.02, -0.02, -0.01), Vec3(0.02, 0.02, 0.2), s.wall, 1, 5);
    WallOptions wo;
    wo.material = s.wall;
    auto plate = geometry::make_rect_mesh(Vec3(-0.02, -0.02, 0.0), Vec3(0.04, 0.0, 0.0),
                                          Vec3(0.0, 0.04, 0.0), 4, 4);
    EXPECT_TRUE(plate.ok());
    WallOptions po;
    po.name = "plate";
    po.material = s.wall;
    WallRocking rock;
    rock.axis = Vec3::UnitX();
    rock.inertia_kg_m2 = 2e-6;
    rock.stiffness_nm_rad = 0.02;
    rock.damping_nm_s_rad = 2e-4;
    rock.max_angle_rad = 0.2;
    po.rocking = rock;
    WallSpring sp;
    sp.direction = -Vec3::UnitZ();
    sp.mass_kg = 0.005;
    sp.preload_n = 0.002;
    sp.stiffness_n_m = 5.0;
    sp.damping_n_s_m = 0.2;
    sp.max_opening_m = 0.008;
    po.spring = sp;
    EXPECT_TRUE(sim.add_mesh(std::move(*plate), po).ok());
    auto rod = geometry::Cylinder::create(Vec3(0.006, 0.004, 0.0), Vec3::UnitZ(), 0.004, 0.0, 0.03,
                                          geometry::CylinderSide::outside, true);
    EXPECT_TRUE(rod.ok());
    EXPECT_TRUE(sim.add_cylinder(*rod, wo).ok());
    auto t = ClumpTemplate::create(
        {{Vec3(-0.0015, 0, 0), 0.0012}, {Vec3(0, 0.0008, 0), 0.0014}, {Vec3(0.0015, 0, 0), 0.0012}},
        2600.0);
    EXPECT_TRUE(t.ok());
    auto ti = sim.add_template(*t);
    EXPECT_TRUE(ti.ok());
    InserterConfig ic;
    ic.region = {Vec3(-0.02, -0.02, 0.005), Vec3(0.02, 0.02, 0.04)};
    ic.rate = 1e5;
    ic.interval_s = 0.004;
    ic.max_count = 120;
    ic.material = s.grain;
    ic.clump = *ti;
    ic.velocity_m_s = Vec3(0.0, 0.0, -1.0);
    ic.velocity_jitter_m_s = 0.3;
    ic.seed = 11;
    EXPECT_TRUE(sim.add_inserter(ic).ok());
    EXPECT_TRUE(sim.add_removal_region({{Vec3(0.01, 0.01, -0.01), Vec3(0.02, 0.02, 0.01)}}).ok());
    DigestObserver obs;
    EXPECT_TRUE(sim.run(4000, &obs).ok());
    return finish(sim, obs, 1, 1);
}

bool same_bits(const std::vector<double>& x, const std::vector<double>& y) {
    return x.size() == y.size() && std::memcmp(x.data(), y.data(), x.size() * sizeof(double)) == 0;
}

double max_position_difference(const ParticleSnapshot& a, const ParticleSnapshot& b) {
    if (a.size() != b.size())
        return INFINITY;
    double d = 0.0;
    for (std::size_t i = 0; i < a.size(); ++i)
        d = std::max(d, std::hypot(a.x[i] - b.x[i], a.y[i] - b.y[i], a.z[i] - b.z[i]));
    return d;
}

void check_scene(const char* name, RunResult (*scene)(int)) {
    const RunResult a1 = scene(1), b1 = scene(1), a2 = scene(2), b2 = scene(2);
    std::printf("digest %s threads 1 state %016llx readback %016llx | threads 2 state %016llx "
                "readback %016llx | inserted %lld removed %lld contacts %lld\n",
                name, static_cast<unsigned long long>(a1.state),
                static_cast<unsigned long long>(a1.readback),
                static_cast<unsigned long long>(a2.state),
                static_cast<unsigned long long>(a2.readback), static_cast<long long>(a1.inserted),
                static_cast<long long>(a1.removed), static_cast<long long>(a1.contacts));
    EXPECT_EQ(a1.state, b1.state) << name;
    EXPECT_EQ(a1.readback, b1.readback) << name;
    EXPECT_EQ(a2.state, b2.state) << name;
    EXPECT_EQ(a2.readback, b2.readback) << name;
    EXPECT_TRUE(same_bits(a1.particles.vx, b1.particles.vx)) << name;
    // the scenes are meant to exercise insertion, removal and contacts
    EXPECT_GT(a1.inserted, 0) << name;
    EXPECT_GT(a1.contacts, 0) << name;
    // 1 vs 2 threads: the same bodies, positions equal to rounding grown by the collisions (the
    // engine's documented contract, simulation.hpp "Threads")
    EXPECT_EQ(a1.inserted, a2.inserted) << name;
    EXPECT_EQ(a1.removed, a2.removed) << name;
    const double d = max_position_difference(a1.particles, a2.particles);
    std::printf("%s: 1 vs 2 threads max position difference %.3g m\n", name, d);
    EXPECT_LT(d, 1e-9) << name;
}

} // namespace

TEST(StageDigest, PlaneBoxWithInsertionAndRemoval) {
    check_scene("plane_box", plane_box);
}

TEST(StageDigest, RotatingMeshDrum) {
    check_scene("mesh_drum", mesh_drum);
}

TEST(StageDigest, ClumpsOnASprungRockingPlateAroundARod) {
    check_scene("clump_plate", clump_plate);
}
