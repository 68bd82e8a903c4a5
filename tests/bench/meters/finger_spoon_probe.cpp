// Diagnosis of a finger-spoon DEM run (not a test): runs one replicate of the example scene with
// the job's "dem" block for a bounded simulated time, with particle snapshots, and prints where
// the seeds are (plate angle x radius band), what every pocket held at the read-out, and the
// events. Used to see where seeds jam, which zones the spoons paddle them through and whether
// the spoons fill.
//   sowsim_probe_finger_spoon SIM_S [DEM_JSON [SEED [ONE_SPHERE_RULE [JOB_JSON]]]]
// ONE_SPHERE_RULE (volume_equivalent | arithmetic_mean_diameter) overrides the builder's rule.
#include "sowsim/meters/meter_geometry.hpp"
#include "sowsim/meters/meter_run.hpp"
#include "sowsim/runner/runner.hpp"
#include "sowsim/scene/job.hpp"

#include <nlohmann/json.hpp>

#include <cmath>
#include <cstdio>
#include <fstream>
#include <array>
#include <map>
#include <sstream>
#include <string>

namespace {

constexpr double kPi = 3.14159265358979323846;

double dim(const sowsim::meters::MeterGeometry& g, const std::string& name) {
    for (const auto& [n, v] : g.dimensions)
        if (n == name)
            return v;
    return std::nan("");
}

} // namespace

int main(int argc, char** argv) {
    if (argc < 2) {
        std::fprintf(stderr,
                     "usage: sowsim_probe_finger_spoon SIM_S [DEM_JSON [SEED [RULE [JOB]]]]\n");
        return 2;
    }
    const double sim_s = std::atof(argv[1]);
    // A sixth argument names another job document (a single class, another operating point).
    std::ifstream in(argc > 5 ? std::string(argv[5])
                              : std::string(SOWSIM_SOURCE_DIR) +
                                    "/schemas/examples/finger_spoon_maize.json");
    std::stringstream text;
    text << in.rdbuf();
    nlohmann::json doc = nlohmann::json::parse(text.str());
    doc["fidelity"] = "dem_coarse";
    doc["replicates"] = 1;
    doc["scene"]["sample"]["spacings_per_replicate"] = 1000;
    doc["dem"] =
        argc > 2 ? nlohmann::json::parse(argv[2]) : nlohmann::json{{"spheres_per_seed", 4}};
    if (!doc["dem"].contains("snapshot_every_steps"))
        doc["dem"]["snapshot_every_steps"] = 4000;
    if (argc > 3)
        doc["seed"] = std::stoull(argv[3]);
    auto spec = sowsim::scene::parse_job_document(doc.dump());
    if (!spec.ok()) {
        std::fprintf(stderr, "job: %s\n", spec.error().message.c_str());
        return 1;
    }
    auto settings = sowsim::runner::dem_run_settings(*spec);
    if (!settings.ok()) {
        std::fprintf(stderr, "settings: %s\n", settings.error().message.c_str());
        return 1;
    }
    settings->max_simulated_s = sim_s;
    if (argc > 4) {
        const std::string rule = argv[4];
        if (rule == "volume_equivalent")
            settings->one_sphere_rule = sowsim::meters::OneSphereRule::volume_equivalent;
        else if (rule == "arithmetic_mean_diameter")
            settings->one_sphere_rule = sowsim::meters::OneSphereRule::arithmetic_mean_diameter;
        else {
            std::fprintf(stderr, "unknown one-sphere rule %s\n", rule.c_str());
            return 2;
        }
    }
    auto geo = sowsim::meters::build_geometry(
        spec->scene, sowsim::meters::GeometryOptions{settings->spheres_per_seed});
    if (!geo.ok()) {
        std::fprintf(stderr, "geometry: %s\n", geo.error().message.c_str());
        return 1;
    }
    for (const auto& [n, v] : geo->dimensions)
        std::printf("dim %s=%.4g\n", n.c_str(), v);
    const double r_in = 1e-3 * dim(*geo, "spoon_inner_radius_mm");
    const double r_out = 1e-3 * dim(*geo, "spoon_outer_radius_mm");

    auto rec = sowsim::meters::run_meter(spec->scene, *settings, spec->seed, 0);
    if (!rec.ok()) {
        std::printf("run failed: %s\n", rec.error().message.c_str());
        return 1;
    }
    std::printf(
        "inserted=%lld released=%lld removed=%lld crushed=%lld in_box=%lld sim=%.3f "
        "steps=%lld particles=%lld cpu=%.1f dt=%.3g\n",
        static_cast<long long>(rec->seeds_inserted), static_cast<long long>(rec->seeds_released),
        static_cast<long long>(rec->seeds_removed), static_cast<long long>(rec->seeds_crushed),
        static_cast<long long>(rec->seeds_in_box_at_end), rec->simulated_s,
        static_cast<long long>(rec->steps), static_cast<long long>(rec->max_particles), rec->cpu_s,
        rec->dt_s);
    for (const auto& r : rec->readings)
        std::printf("reading t=%.3f pocket=%d pass=%lld seeds=%d counted=%d\n", r.time_s, r.pocket,
                    static_cast<long long>(r.pass), r.seeds, r.counted ? 1 : 0);
    for (const auto& e : rec->events)
        std::printf("event t=%.3f kind=%d pocket=%d pos=(%.1f %.1f %.1f) mm\n", e.time_s,
                    static_cast<int>(e.kind), e.pocket, 1e3 * e.position_m.x(),
                    1e3 * e.position_m.y(), 1e3 * e.position_m.z());
    // Where the releases come from: the pocket read-outs they were attributed to (a pocket
    // that held n at the read-out and released m), and releases no read-out carried (riders).
    {
        std::map<std::pair<int, long long>, int> released_from;
        int unattributed = 0, released = 0;
        for (const auto& e : rec->events) {
            if (e.kind != sowsim::meters::SeedEventKind::released || !e.counted)
                continue;
            ++released;
            if (e.pocket < 0)
                ++unattributed;
            else
                ++released_from[{e.pocket, static_cast<long long>(e.pocket_pass)}];
        }
        std::map<std::pair<int, int>, int> held_released; // (held, released) -> read-outs
        for (const auto& r : rec->readings)
            if (r.counted) {
                const auto it = released_from.find({r.pocket, static_cast<long long>(r.pass)});
                ++held_released[{r.seeds, it == released_from.end() ? 0 : it->second}];
            }
        std::printf("counted releases %d, unattributed %d\n", released, unattributed);
        for (const auto& [k, n] : held_released)
            std::printf("read-outs holding %d that released %d: %d\n", k.first, k.second, n);
    }
    // Seed centres by angle (frame: axis +y, angle 0 at -z turning to -x; 20 deg bins) and band:
    // inside the spoon track (i), on it (t), outside it (o).
    for (const auto& f : rec->frames) {
        std::map<int, std::array<int, 3>> bins;
        for (std::size_t k = 0; k < f.x.size(); ++k) {
            const double x = f.x[k], z = f.z[k];
            const double r = std::hypot(x, z);
            const double ang = std::atan2(-x, -z) * 180.0 / kPi;
            const int bin = static_cast<int>(std::floor(ang / 20.0));
            const int band = r < r_in ? 0 : (r <= r_out ? 1 : 2);
            bins[bin][static_cast<std::size_t>(band)] += 1;
        }
        std::printf("frame t=%.2f n=%zu:", f.time_s, f.x.size());
        for (const auto& [b, c] : bins)
            std::printf(" [%d:%d/%d/%d]", 20 * b, c[0], c[1], c[2]);
        std::printf("\n");
    }
    return 0;
}
