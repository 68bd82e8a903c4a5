// One angle-of-repose run per command line, printed as one key=value line (the sweep script
// tabulates them). Arguments are key=value pairs over the scene's fields:
//   mu_ss mu_sw mu_rss mu_rsw e_ss  seed-seed and seed-wall (plate and tube) friction / restitution
//   seeds spheres variants spread tube_mm lift_m_s g_scale dt_frac seed threads max_rest_s
//   rest_m_s (the heap is read once no seed moves faster, or after max_rest_s)
//   bin_d (radial bin width in diameters), profile=1 (surface points and sector fits on stderr)
//   rolling (index into dem::rolling_model_names: 0 none, 1 cdt, 2 cdt_liggghts, 3 rvd, 4 epsd)
// Unset keys keep run_angle_of_repose's defaults (the dem_coarse one-sphere seed, published
// ginseng Table 1 interactions, steel plate and tube).
#include "sowsim/meters/angle_of_repose.hpp"

#include <cstdio>
#include <cstdlib>
#include <map>
#include <string>

int main(int argc, char** argv) {
    using namespace sowsim::meters;
    std::map<std::string, double> kv;
    for (int i = 1; i < argc; ++i) {
        const std::string a = argv[i];
        const auto eq = a.find('=');
        if (eq == std::string::npos) {
            std::fprintf(stderr, "argument '%s' is not key=value\n", argv[i]);
            return 2;
        }
        char* end = nullptr;
        const double v = std::strtod(a.c_str() + eq + 1, &end);
        if (!end || *end != '\0') {
            std::fprintf(stderr, "argument '%s': value is not a number\n", argv[i]);
            return 2;
        }
        kv[a.substr(0, eq)] = v;
    }
    ReposeScene s;
    auto take = [&](const char* key, auto& field) {
        if (auto it = kv.find(key); it != kv.end()) {
            field = static_cast<std::remove_reference_t<decltype(field)>>(it->second);
            kv.erase(it);
        }
    };
    double mu_sw = s.plate.with_seed.static_friction, mu_rsw = s.plate.with_seed.rolling_friction;
    take("mu_ss", s.seed_seed.static_friction);
    take("mu_rss", s.seed_seed.rolling_friction);
    take("e_ss", s.seed_seed.restitution);
    take("mu_sw", mu_sw);
    take("mu_rsw", mu_rsw);
    s.plate.with_seed.static_friction = s.tube.with_seed.static_friction = mu_sw;
    s.plate.with_seed.rolling_friction = s.tube.with_seed.rolling_friction = mu_rsw;
    take("seeds", s.seed_count);
    take("spheres", s.seed.spheres_per_seed);
    take("variants", s.seed.variants);
    take("spread", s.seed.size_spread);
    double tube_mm = s.tube_diameter_m * 1e3;
    take("tube_mm", tube_mm);
    s.tube_diameter_m = tube_mm * 1e-3;
    take("lift_m_s", s.lift_speed_m_s);
    take("g_scale", s.shear_modulus_scale);
    take("dt_frac", s.time_step_fraction);
    take("seed", s.random_seed);
    take("threads", s.threads);
    take("max_rest_s", s.max_rest_s);
    take("rest_m_s", s.rest_speed_m_s);
    double bin_d = s.fit.bin_width_d, profile = 0.0;
    take("bin_d", bin_d);
    s.fit.bin_width_d = bin_d;
    take("profile", profile);
    double rolling = static_cast<double>(s.rolling);
    take("rolling", rolling);
    if (!(rolling >= 0.0 &&
          rolling < static_cast<double>(sowsim::dem::rolling_model_names.size()))) {
        std::fprintf(stderr, "rolling must index the engine's rolling models (0..%zu)\n",
                     sowsim::dem::rolling_model_names.size() - 1);
        return 2;
    }
    s.rolling = static_cast<sowsim::dem::RollingModel>(static_cast<int>(rolling));
    if (!kv.empty()) {
        std::fprintf(stderr, "unknown key '%s'\n", kv.begin()->first.c_str());
        return 2;
    }
    auto r = run_angle_of_repose(s);
    if (!r) {
        std::fprintf(stderr, "repose failed: %s\n", r.error().message.c_str());
        return 1;
    }
    const ReposeFit& f = r->fit;
    std::printf(
        "repose rolling=%s mu_ss=%g mu_sw=%g mu_rss=%g mu_rsw=%g seeds=%d spheres=%d seed=%llu "
        "angle_deg=%s sector_mean_deg=%.3f sd_deg=%.3f points=%d sectors=%zu unfitted=%d "
        "height_angle_deg=%.3f "
        "heap_height_mm=%.2f foot_mm=%.2f in_heap=%d at_rest=%d vmax=%.4f dt_s=%.3e "
        "dt_frac=%.3f column_mm=%.2f sim_s=%.3f steps=%lld cpu_s=%.2f\n",
        std::string(sowsim::dem::to_string(s.rolling)).c_str(), s.seed_seed.static_friction, mu_sw,
        s.seed_seed.rolling_friction, mu_rsw, s.seed_count, s.seed.spheres_per_seed,
        static_cast<unsigned long long>(s.random_seed),
        f.angle_deg ? std::to_string(*f.angle_deg).c_str() : "none", f.sector_mean_angle_deg,
        f.angle_sd_deg, f.pooled_points, f.sectors.size(), f.sectors_not_fitted,
        f.height_angle_deg.value_or(0.0), f.heap_height_m * 1e3, f.foot_radius_m * 1e3,
        r->seeds_in_heap, r->at_rest ? 1 : 0, r->max_speed_at_readout_m_s, r->dt_s,
        r->rayleigh_fraction, r->column_height_m * 1e3, r->simulated_s,
        static_cast<long long>(r->steps), r->cpu_s);
    if (profile != 0.0) {
        for (const auto& p : f.surface)
            std::fprintf(stderr, "surface sector=%d r_mm=%.2f z_mm=%.2f\n", p.sector, p.r_m * 1e3,
                         p.z_m * 1e3);
        for (const auto& sf : f.sectors)
            std::fprintf(stderr,
                         "sector az=%.1f angle=%.2f points=%d r=[%.1f, %.1f] mm foot=%.1f mm "
                         "rms=%.2f mm\n",
                         sf.azimuth_deg, sf.angle_deg, sf.points, sf.r_from_m * 1e3,
                         sf.r_to_m * 1e3, sf.foot_radius_m * 1e3, sf.rms_residual_m * 1e3);
    }
    if (!r->at_rest)
        std::fprintf(stderr, "not at rest: fastest seed %.4f m/s at (%.1f, %.1f, %.1f) mm\n",
                     r->max_speed_at_readout_m_s, r->fastest_seed_m.x() * 1e3,
                     r->fastest_seed_m.y() * 1e3, r->fastest_seed_m.z() * 1e3);
    if (!f.note.empty())
        std::fprintf(stderr, "note: %s\n", f.note.c_str());
    return 0;
}
