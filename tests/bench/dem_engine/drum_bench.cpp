// Engine developer's timing program for the LIGGGHTS "drum" scene (bench/liggghts/in.drum):
// settled bed in a 480-triangle STL drum rotating at pi rad/s about +y through (42, *, 42) mm.
//   dem_engine_drum [csv] [stl] [threads] [steps]
#include "sowsim/dem/simulation.hpp"
#include "sowsim/geometry/stl.hpp"

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <ctime>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

using namespace sowsim;
using namespace sowsim::dem;

int main(int argc, char** argv) {
    const std::string dir = std::string(SOWSIM_LIGGGHTS_DATA_DIR) + "/";
    const std::string csv = argc > 1 ? argv[1] : dir + "drum_5000.csv";
    const std::string stl = argc > 2 ? argv[2] : dir + "drum_5000.stl";
    const int threads = argc > 3 ? std::atoi(argv[3]) : 1;
    const long steps = argc > 4 ? std::atol(argv[4]) : 5000;
    std::ifstream fs(stl, std::ios::binary);
    std::stringstream buf;
    buf << fs.rdbuf();
    auto mesh = geometry::parse_stl(buf.str());
    if (!mesh) {
        std::fprintf(stderr, "stl: %s\n", mesh.error().message.c_str());
        return 1;
    }
    const auto bounds = mesh->bounds();
    MaterialTable mats;
    const auto seed = mats.add({"ginseng", 972.0, 1.28e7, 0.37});
    const auto abs = mats.add({"abs", 1250.0, 3.0e9, 0.34});
    mats.set_pair(seed, seed, {0.431, 0.613, 0.087});
    mats.set_pair(seed, abs, {0.321, 0.457, 0.060});
    mats.set_pair(abs, abs, {0.321, 0.457, 0.060});
    SimulationConfig cfg;
    cfg.dt_s = 1.1687e-5;
    cfg.domain = {bounds.lo - Vec3::Constant(0.002), bounds.hi + Vec3::Constant(0.002)};
    cfg.contact = ContactOptions::liggghts();
    cfg.threads = threads;
    auto sim = Simulation::create(cfg, mats);
    if (!sim)
        return 1;
    WallOptions wo;
    wo.material = abs;
    wo.motion = *geometry::RigidMotion::rotating(Vec3(0.042, 0, 0.042), Vec3::UnitY(),
                                                 3.14159265358979323846);
    wo.torque_reference_m = Vec3(0.042, 0, 0.042);
    auto drum = sim->add_mesh(std::move(*mesh), wo);
    if (!drum) {
        std::fprintf(stderr, "%s\n", drum.error().message.c_str());
        return 1;
    }
    std::ifstream in(csv);
    std::string line;
    std::getline(in, line);
    std::size_t n = 0;
    while (std::getline(in, line)) {
        for (char& c : line)
            if (c == ',')
                c = ' ';
        std::istringstream ss(line);
        long id;
        double d, rho, x, y, z;
        ss >> id >> d >> rho >> x >> y >> z;
        if (!sim->add_sphere({0.5 * d, seed, Vec3(x, y, z)}))
            return 1;
        ++n;
    }
    const auto t0 = std::chrono::steady_clock::now();
    const std::clock_t c0 = std::clock();
    auto r = sim->run(steps);
    const double wall =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    const double cpu = static_cast<double>(std::clock() - c0) / CLOCKS_PER_SEC;
    if (!r) {
        std::fprintf(stderr, "run failed: %s\n", r.error().message.c_str());
        return 2;
    }
    const auto& t = sim->timings();
    const auto l = sim->wall_load(*drum);
    std::printf(
        "drum N=%zu threads=%d steps=%ld wall %.2f s cpu %.2f s PTPS(cpu/threads) %.4g | pair %.2f "
        "wall %.2f nbr %.2f"
        " int %.2f rebuilds %lld | drum torque_y %.4g N m power %.4g W contacts %d KE %.3g J\n",
        n, threads, steps, wall, cpu,
        static_cast<double>(n) * static_cast<double>(steps) / (cpu / threads), t.pair_force_s,
        t.wall_force_s, t.neighbour_s + t.binning_s, t.integration_s,
        static_cast<long long>(t.rebuilds), l.torque_nm.y(), l.power_w, l.contacts,
        sim->energies().kinetic_j());
    return 0;
}
