// Engine developer's benchmark: the LIGGGHTS "settle" scene (bench/liggghts/in.settle) with the
// same physics, timed per phase. Not VERIFY's comparison benchmark (tests/bench/dem/); this one
// prints the engine's own time split to guide optimisation.
//   dem_engine_settle [csv] [threads] [n1] [n2] [ly] [dt] [removal regions]
#include "sowsim/dem/simulation.hpp"

#include <chrono>
#include <ctime>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

using namespace sowsim;
using namespace sowsim::dem;

int main(int argc, char** argv) {
    const std::string csv =
        argc > 1 ? argv[1] : std::string(SOWSIM_LIGGGHTS_DATA_DIR) + "/settle_mono_5000.csv";
    const int threads = argc > 2 ? std::atoi(argv[2]) : 1;
    const long n1 = argc > 3 ? std::atol(argv[3]) : 17113;
    const long n2 = argc > 4 ? std::atol(argv[4]) : 20000;
    const double ly = argc > 5 ? std::atof(argv[5]) : 0.084;
    const double dt = argc > 6 ? std::atof(argv[6]) : 1.1687e-5;

    std::ifstream in(csv);
    if (!in) {
        std::fprintf(stderr, "cannot read %s\n", csv.c_str());
        return 1;
    }
    struct P {
        double d, rho, x, y, z;
    };
    std::vector<P> ps;
    std::string line;
    std::getline(in, line);
    double zmax = 0;
    while (std::getline(in, line)) {
        for (char& c : line)
            if (c == ',')
                c = ' ';
        std::istringstream ss(line);
        long id;
        P p;
        ss >> id >> p.d >> p.rho >> p.x >> p.y >> p.z;
        ps.push_back(p);
        zmax = std::max(zmax, p.z);
    }
    const double w = 0.084;
    MaterialTable mats;
    const auto seed = mats.add({"ginseng", 972.0, 1.28e7, 0.37});
    const auto abs = mats.add({"abs", 1250.0, 3.0e9, 0.34});
    mats.set_pair(seed, seed, {0.431, 0.613, 0.087});
    mats.set_pair(seed, abs, {0.321, 0.457, 0.060});
    mats.set_pair(abs, abs, {0.321, 0.457, 0.060});
    SimulationConfig cfg;
    cfg.dt_s = dt;
    cfg.domain = {Vec3(-0.001, -0.001, -0.001), Vec3(w + 0.001, ly + 0.001, zmax + 0.010)};
    cfg.skin_m = 0.001;
    cfg.contact = ContactOptions::liggghts();
    cfg.threads = threads;
    cfg.sample_every = 10000;
    auto sim = Simulation::create(cfg, mats);
    if (!sim) {
        std::fprintf(stderr, "%s\n", sim.error().message.c_str());
        return 1;
    }
    WallOptions wo;
    wo.material = abs;
    (void)sim->add_plane(*geometry::Plane::create(Vec3(0, 0, 0), Vec3(0, 0, 1)), wo);
    (void)sim->add_plane(*geometry::Plane::create(Vec3(0, 0, 0), Vec3(1, 0, 0)), wo);
    (void)sim->add_plane(*geometry::Plane::create(Vec3(w, 0, 0), Vec3(-1, 0, 0)), wo);
    (void)sim->add_plane(*geometry::Plane::create(Vec3(0, 0, 0), Vec3(0, 1, 0)), wo);
    (void)sim->add_plane(*geometry::Plane::create(Vec3(0, ly, 0), Vec3(0, -1, 0)), wo);
    // optional 8th argument: that many removal regions no sphere enters (the per-step test's cost)
    const int regions = argc > 7 ? std::atoi(argv[7]) : 0;
    for (int k = 0; k < regions; ++k)
        (void)sim->add_removal_region({Box{Vec3(-1.0, -1.0, 0.5 + k), Vec3(1.0, 1.0, 0.9 + k)}});
    for (const auto& p : ps) {
        auto r =
            sim->add_sphere({0.5 * p.d, seed, Vec3(p.x, p.y, p.z), Vec3::Zero(), Vec3::Zero()});
        if (!r) {
            std::fprintf(stderr, "%s\n", r.error().message.c_str());
            return 1;
        }
    }
    const auto rep = sim->time_step_report();
    std::printf("N=%zu threads=%d dt=%.5g T_R=%.5g (%.3f) t_c=%.4g s (%.1f steps at %.2f m/s)\n",
                ps.size(), threads, dt, rep.rayleigh_time_s, rep.rayleigh_fraction,
                rep.hertz_contact_time_s, rep.steps_per_contact, rep.impact_speed_m_s);
    for (int phase = 1; phase <= 2; ++phase) {
        const long n = phase == 1 ? n1 : n2;
        if (n <= 0)
            continue;
        sim->reset_timings();
        const auto t0 = std::chrono::steady_clock::now();
        const std::clock_t c0 = std::clock();
        auto r = sim->run(n);
        const double wall =
            std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
        const double cpu = static_cast<double>(std::clock() - c0) / CLOCKS_PER_SEC;
        if (!r) {
            std::fprintf(stderr, "phase %d failed: %s\n", phase, r.error().message.c_str());
            return 2;
        }
        const auto& t = sim->timings();
        const auto e = sim->energies();
        double ztop = 0;
        for (auto id : sim->body_ids())
            ztop = std::max(ztop, sim->position(id).z());
        std::printf("phase %d: %ld steps wall %.3f s cpu %.3f s  PTPS(wall) %.4g PTPS(cpu/threads) "
                    "%.4g | bin %.3f nbr %.3f pair %.3f wall %.3f int %.3f other %.3f"
                    " | rebuilds %lld contacts %zu KE %.3g J zmax %.4f m\n",
                    phase, n, wall, cpu,
                    static_cast<double>(ps.size()) * static_cast<double>(n) / wall,
                    static_cast<double>(ps.size()) * static_cast<double>(n) / (cpu / threads),
                    t.binning_s, t.neighbour_s, t.pair_force_s, t.wall_force_s, t.integration_s,
                    t.total_s - t.binning_s - t.neighbour_s - t.pair_force_s - t.wall_force_s -
                        t.integration_s,
                    static_cast<long long>(t.rebuilds), sim->contact_count(), e.kinetic_j(), ztop);
    }
    return 0;
}
