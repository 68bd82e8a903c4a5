// sowsim_bench_dem: the LIGGGHTS anchor scenes (tests/bench/dem/liggghts) run in sowsim with the
// same physics, initial states, time step and step counts; prints PTPS per phase, the engine's time
// split, bulk state (bed top, centre of mass, kinetic energy) and peak RSS.
//
//   sowsim_bench_dem --scene drum_5000 [--threads 2] [--data-dir DIR] [--steps1 N] [--steps2 N]
//                    [--spec-physics]
// One RESULT line per phase (key=value) is what run_vs_liggghts.sh parses.
#include "bench_scenes.hpp"

#include "sowsim/dem/simulation.hpp"
#include "sowsim/geometry/stl.hpp"

#include <sys/resource.h>

#include <algorithm>
#include <chrono>
#include <cstring>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <numbers>
#include <string>

namespace {

using sowsim::bench::SceneKind;
using sowsim::bench::SceneSpec;
namespace dem = sowsim::dem;
namespace geo = sowsim::geometry;
namespace phys = sowsim::bench::physics;

struct Args {
    std::string scene;
    std::string data_dir = SOWSIM_LIGGGHTS_DATA_DIR;
    int threads = 1;
    long steps1 = -1;
    long steps2 = -1;
    bool spec_physics = false; // spec defaults instead of LIGGGHTS 3.8 conventions
};

[[noreturn]] void usage(const char* msg) {
    std::fprintf(stderr,
                 "error: %s\nusage: sowsim_bench_dem --scene NAME [--threads N] [--data-dir DIR] "
                 "[--steps1 N] [--steps2 N] [--spec-physics]\nscenes:",
                 msg);
    for (const auto& s : sowsim::bench::scene_table())
        std::fprintf(stderr, " %s", s.name.c_str());
    std::fprintf(stderr, "\n");
    std::exit(2);
}

Args parse_args(int argc, char** argv) {
    Args a;
    for (int i = 1; i < argc; ++i) {
        const std::string k = argv[i];
        auto next = [&]() -> std::string {
            if (i + 1 >= argc)
                usage(("missing value after " + k).c_str());
            return argv[++i];
        };
        if (k == "--scene")
            a.scene = next();
        else if (k == "--data-dir")
            a.data_dir = next();
        else if (k == "--threads")
            a.threads = std::stoi(next());
        else if (k == "--steps1")
            a.steps1 = std::stol(next());
        else if (k == "--steps2")
            a.steps2 = std::stol(next());
        else if (k == "--spec-physics")
            a.spec_physics = true;
        else
            usage(("unknown argument " + k).c_str());
    }
    if (a.scene.empty())
        usage("--scene is required");
    return a;
}

double peak_rss_mib() {
    rusage u{};
    getrusage(RUSAGE_SELF, &u);
    return static_cast<double>(u.ru_maxrss) / 1024.0; // Linux: KiB
}

struct Bulk {
    double zmax_m = 0.0, comx_m = 0.0, comz_m = 0.0;
};

Bulk bulk_state(const dem::Simulation& sim) {
    const auto snap = sim.snapshot();
    Bulk b;
    b.zmax_m = -1e300;
    double mass = 0.0;
    for (std::size_t i = 0; i < snap.size(); ++i) {
        const double m = sim.mass(dem::BodyId(snap.id[i]));
        b.zmax_m = std::max(b.zmax_m, snap.z[i]);
        b.comx_m += m * snap.x[i];
        b.comz_m += m * snap.z[i];
        mass += m;
    }
    b.comx_m /= mass;
    b.comz_m /= mass;
    return b;
}

// FNV-1a over the bit patterns of every body's position, velocity and spin in id order: two
// kernels that are meant to be bit-identical give the same digest, any last-bit difference a
// different one (the bulk figures above print 6 digits, far too few to show it).
std::uint64_t state_digest(const dem::Simulation& sim) {
    const auto snap = sim.snapshot();
    std::vector<std::size_t> order(snap.size());
    for (std::size_t k = 0; k < order.size(); ++k)
        order[k] = k;
    std::sort(order.begin(), order.end(),
              [&](std::size_t a, std::size_t b) { return snap.id[a] < snap.id[b]; });
    std::uint64_t h = 1469598103934665603ull;
    auto mix = [&h](double v) {
        std::uint64_t bits = 0;
        std::memcpy(&bits, &v, sizeof bits);
        for (int k = 0; k < 8; ++k) {
            h ^= (bits >> (8 * k)) & 0xffu;
            h *= 1099511628211ull;
        }
    };
    for (std::size_t k : order)
        for (const auto* v : {&snap.x, &snap.y, &snap.z, &snap.vx, &snap.vy, &snap.vz, &snap.wx,
                              &snap.wy, &snap.wz})
            mix((*v)[k]);
    return h;
}

int fail(const char* what, const sowsim::Error& e) {
    std::fprintf(stderr, "error: %s: [%s] %s\n", what, sowsim::to_string(e.code),
                 e.message.c_str());
    return 1;
}

} // namespace

int main(int argc, char** argv) {
    const Args args = parse_args(argc, argv);
    const auto spec_opt = sowsim::bench::find_scene(args.scene);
    if (!spec_opt)
        usage(("unknown scene " + args.scene).c_str());
    const SceneSpec spec = *spec_opt;
    const long steps1 = args.steps1 >= 0 ? args.steps1 : spec.steps1;
    const long steps2 = args.steps2 >= 0 ? args.steps2 : spec.steps2;

    std::string csv_text, error;
    std::vector<sowsim::bench::InitialParticle> particles;
    if (!sowsim::bench::read_file(args.data_dir + "/" + spec.csv, csv_text)) {
        std::fprintf(stderr, "error: cannot read %s/%s\n", args.data_dir.c_str(), spec.csv.c_str());
        return 1;
    }
    if (!sowsim::bench::parse_initial_csv(csv_text, particles, error)) {
        std::fprintf(stderr, "error: %s: %s\n", spec.csv.c_str(), error.c_str());
        return 1;
    }

    // Materials and pair coefficients of RESULTS.md "Common physics".
    dem::MaterialTable mats;
    const auto seed =
        mats.add({"ginseng seed", phys::seed_density, phys::seed_shear_pa, phys::seed_poisson});
    const auto abs = mats.add({"ABS", phys::wall_density, phys::wall_shear_pa, phys::wall_poisson});
    mats.set_pair(seed, seed, {phys::pp_restitution, phys::pp_friction, phys::pp_rolling});
    mats.set_pair(seed, abs, {phys::pw_restitution, phys::pw_friction, phys::pw_rolling});
    mats.set_pair(abs, abs, {phys::pw_restitution, phys::pw_friction, phys::pw_rolling});

    dem::SimulationConfig cfg;
    cfg.dt_s = spec.dt_s;
    cfg.gravity_m_s2 = dem::Vec3(0.0, 0.0, -phys::gravity_m_s2);
    cfg.skin_m = phys::skin_m;
    cfg.contact = args.spec_physics ? dem::ContactOptions{} : dem::ContactOptions::liggghts();
    cfg.threads = args.threads;
    cfg.sample_every = 0;
    if (spec.kind == SceneKind::settle) {
        // LIGGGHTS domain of gen_settle.py: 1 mm beyond the walls, top 10 mm above the highest
        // sphere.
        double ztop = 0.0;
        for (const auto& p : particles)
            ztop = std::max(ztop, p.z + 0.5 * p.diameter_m);
        cfg.domain = {dem::Vec3(-0.001, -0.001, -0.001),
                      dem::Vec3(spec.width_m + 0.001, spec.length_m + 0.001, ztop + 0.010)};
    } else {
        const double m = 0.002, r = phys::drum_radius_m; // gen_drum.py
        cfg.domain = {
            dem::Vec3(phys::drum_axis_x - r - m, -m, phys::drum_axis_z - r - m),
            dem::Vec3(phys::drum_axis_x + r + m, spec.length_m + m, phys::drum_axis_z + r + m)};
    }

    auto created = dem::Simulation::create(cfg, mats);
    if (!created)
        return fail("create", created.error());
    dem::Simulation sim = std::move(created.value());

    if (spec.kind == SceneKind::settle) {
        const double w = spec.width_m, ly = spec.length_m;
        const std::pair<dem::Vec3, dem::Vec3> planes[] = {{{0, 0, 0}, {0, 0, 1}},
                                                          {{0, 0, 0}, {1, 0, 0}},
                                                          {{w, 0, 0}, {-1, 0, 0}},
                                                          {{0, 0, 0}, {0, 1, 0}},
                                                          {{0, ly, 0}, {0, -1, 0}}};
        for (const auto& [pt, n] : planes) {
            auto plane = geo::Plane::create(pt, n);
            if (!plane)
                return fail("plane", plane.error());
            dem::WallOptions wo;
            wo.material = abs;
            if (auto r = sim.add_plane(*plane, wo); !r)
                return fail("add_plane", r.error());
        }
    } else {
        std::string stl;
        if (!sowsim::bench::read_file(args.data_dir + "/" + spec.stl, stl)) {
            std::fprintf(stderr, "error: cannot read %s/%s\n", args.data_dir.c_str(),
                         spec.stl.c_str());
            return 1;
        }
        auto mesh = geo::parse_stl(stl);
        if (!mesh)
            return fail("parse_stl", mesh.error());
        std::printf("drum mesh: %zu triangles\n", mesh->triangle_count());
        // fix move/mesh rotate origin (0.042, 0, 0.042) axis (0, 1, 0) period 2 s
        auto motion = geo::RigidMotion::rotating(
            geo::Vec3(phys::drum_axis_x, 0.0, phys::drum_axis_z), geo::Vec3::UnitY(),
            2.0 * std::numbers::pi / phys::drum_period_s);
        if (!motion)
            return fail("motion", motion.error());
        dem::WallOptions wo;
        wo.name = "drum";
        wo.material = abs;
        wo.motion = *motion;
        wo.torque_reference_m = dem::Vec3(phys::drum_axis_x, 0.0, phys::drum_axis_z);
        if (auto r = sim.add_mesh(std::move(mesh.value()), wo); !r)
            return fail("add_mesh", r.error());
    }

    dem::TemplateIdx clump{};
    if (spec.spheres_per_body == 4) {
        // a regular tetrahedron of spheres: centre of mass at the body centre by symmetry
        const double a = sowsim::bench::clump_centre_offset_m / std::sqrt(3.0);
        std::vector<dem::ClumpSphere> spheres;
        for (const auto& d :
             {dem::Vec3(1, 1, 1), dem::Vec3(1, -1, -1), dem::Vec3(-1, 1, -1), dem::Vec3(-1, -1, 1)})
            spheres.push_back({a * d, sowsim::bench::clump_sphere_radius_m});
        auto t = dem::ClumpTemplate::create(spheres, phys::seed_density);
        if (!t)
            return fail("clump template", t.error());
        auto idx = sim.add_template(std::move(t.value()));
        if (!idx)
            return fail("add_template", idx.error());
        clump = *idx;
    }
    for (const auto& p : particles) {
        if (spec.spheres_per_body == 4) {
            // orientation from the id (deterministic, spread over all directions)
            const double u = std::fmod(0.6180339887 * static_cast<double>(p.id), 1.0);
            const double v = std::fmod(0.7548776662 * static_cast<double>(p.id), 1.0);
            const double w = std::fmod(0.5698402910 * static_cast<double>(p.id), 1.0);
            const double tau = 2.0 * std::numbers::pi;
            dem::ClumpSpec c;
            c.clump = clump;
            c.material = seed;
            c.position_m = dem::Vec3(p.x, p.y, p.z);
            c.orientation = dem::Quat(
                std::sqrt(1 - u) * std::sin(tau * v), std::sqrt(1 - u) * std::cos(tau * v),
                std::sqrt(u) * std::sin(tau * w), std::sqrt(u) * std::cos(tau * w));
            if (auto r = sim.add_clump(c); !r)
                return fail("add_clump", r.error());
            continue;
        }
        dem::SphereSpec s;
        s.radius_m = 0.5 * p.diameter_m;
        s.material = seed;
        s.position_m = dem::Vec3(p.x, p.y, p.z);
        if (auto r = sim.add_sphere(s); !r)
            return fail("add_sphere", r.error());
    }
    const auto report = sim.time_step_report();
    std::printf("scene %s: %zu spheres, dt %.6g s = %.3f T_R, %.1f steps per contact at %.2f m/s, "
                "threads %d, physics %s\n",
                spec.name.c_str(), sim.body_count(), report.dt_s, report.rayleigh_fraction,
                report.steps_per_contact, report.impact_speed_m_s, args.threads,
                args.spec_physics ? "spec" : "liggghts");
    if (auto r = sim.check_time_step(); !r)
        return fail("check_time_step", r.error());

    const long steps[2] = {steps1, steps2};
    for (int phase = 1; phase <= 2; ++phase) {
        sim.reset_timings();
        const auto t0 = std::chrono::steady_clock::now();
        auto r = sim.run(steps[phase - 1]);
        const double seconds =
            std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
        if (!r)
            return fail("run", r.error());
        const auto& t = sim.timings();
        const auto e = sim.energies();
        const Bulk b = bulk_state(sim);
        const double n = static_cast<double>(sim.body_count());
        const double ptps = seconds > 0 ? n * static_cast<double>(steps[phase - 1]) / seconds : 0.0;
        const double spheres = n * spec.spheres_per_body;
        const double sphere_ptps = ptps * spec.spheres_per_body;
        std::printf("phase %d: %ld steps in %.3f s, PTPS %.4g; split binning %.2f neighbour %.2f "
                    "pair %.2f walls %.2f "
                    "integration %.2f other %.2f s; %lld rebuilds; zmax %.2f mm, com (x, z) (%.2f, "
                    "%.2f) mm, "
                    "KE %.4g J + rot %.4g J, %zu contacts\n",
                    phase, steps[phase - 1], seconds, ptps, t.binning_s, t.neighbour_s,
                    t.pair_force_s, t.wall_force_s, t.integration_s, t.other_s,
                    static_cast<long long>(t.rebuilds), b.zmax_m * 1e3, b.comx_m * 1e3,
                    b.comz_m * 1e3, e.translational_j, e.rotational_j, sim.contact_count());
        std::printf("RESULT scene=%s threads=%d phase=%d atoms=%zu steps=%ld dt_s=%.6g "
                    "seconds=%.6f ptps=%.6g "
                    "binning_s=%.6f contacts_s=%.6f forces_s=%.6f walls_s=%.6f integration_s=%.6f "
                    "other_s=%.6f "
                    "rebuilds=%lld zmax_m=%.6g comx_m=%.6g comz_m=%.6g ke_j=%.6g rke_j=%.6g "
                    "contacts=%zu rss_mib=%.1f spheres=%.0f sphere_ptps=%.6g digest=%016llx\n",
                    spec.name.c_str(), args.threads, phase, sim.body_count(), steps[phase - 1],
                    spec.dt_s, seconds, ptps, t.binning_s, t.neighbour_s, t.pair_force_s,
                    t.wall_force_s, t.integration_s, t.other_s, static_cast<long long>(t.rebuilds),
                    b.zmax_m, b.comx_m, b.comz_m, e.translational_j, e.rotational_j,
                    sim.contact_count(), peak_rss_mib(), spheres, sphere_ptps,
                    static_cast<unsigned long long>(state_digest(sim)));
        std::fflush(stdout);
    }
    return 0;
}
