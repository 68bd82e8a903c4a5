// Cost of the DEM meter levels: one replicate of a device's example scene at a level, with the
// sample cut to a given number of spacings, run through runner::run_job exactly as a worker runs
// it. Prints one `meter ...` line per run (seconds per 100 released seeds, particles,
// particle-steps/s, the indices) for tests/bench/meters/run_meter_bench.sh to tabulate.
// The bench program reads the example documents from the source tree; sim_core does no I/O.
#include "bench_examples.hpp"

#include "sowsim/meters/meter_geometry.hpp"
#include "sowsim/runner/runner.hpp"
#include "sowsim/scene/job.hpp"

#include <nlohmann/json.hpp>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <ctime>
#include <string>

namespace {

using json = nlohmann::json;

double process_cpu_s() {
    timespec ts{};
    clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
    return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

double metric(const sowsim::runner::JobOutput& out, const std::string& name) {
    for (const auto& m : out.metrics)
        if (m.name == name && m.stats.n > 0)
            return m.stats.mean;
    return std::nan("");
}

int usage() {
    std::fprintf(stderr, "usage: sowsim_bench_meters DEVICE LEVEL SPACINGS [SEED [DEM]]\n"
                         "  DEVICE cell_wheel|finger_spoon|horizontal_disc|pickup_finger\n"
                         "  LEVEL  a fidelity level (dem_coarse, dem_fine, analytic)\n"
                         "  SEED   the job's seed, or - for the example's\n"
                         "  DEM    the job's \"dem\" override block as JSON, e.g. "
                         "'{\"shear_modulus_scale\": 0.05}'\n");
    return 2;
}

} // namespace

int main(int argc, char** argv) {
    if (argc < 4)
        return usage();
    const std::string device = argv[1], level = argv[2];
    const int spacings = std::atoi(argv[3]);
    auto example = sowsim::bench::example_job(device);
    if (!example || spacings < 1)
        return usage();
    json doc = std::move(*example);
    doc["fidelity"] = level;
    doc["replicates"] = 1;
    if (argc > 4 && std::string(argv[4]) != "-") // "-": the example's seed (a DEM block alone)
        doc["seed"] = std::stoull(argv[4]);
    if (argc > 5)
        doc["dem"] = json::parse(argv[5]);
    doc["scene"]["sample"]["spacings_per_replicate"] = spacings;
    doc["scene"].erase("compensation");

    auto spec = sowsim::scene::parse_job_document(doc.dump());
    // A device whose pockets refuse the level's one-sphere seed (the finger spoon at dem_coarse)
    // runs in its coarse configuration: the fewest clump spheres its builder names as the remedy.
    int spheres_override = 0;
    if (spec.ok() && level == "dem_coarse" &&
        !(doc.contains("dem") && doc["dem"].contains("spheres_per_seed")))
        if (auto g = sowsim::meters::build_geometry(spec->scene);
            g.ok() && !g->one_sphere_refusal.empty())
            for (const auto& [name, value] : g->dimensions)
                if (name == "fewest_clump_spheres_per_seed" && value > 0.0) {
                    spheres_override = static_cast<int>(value);
                    doc["dem"]["spheres_per_seed"] = spheres_override;
                    spec = sowsim::scene::parse_job_document(doc.dump());
                }
    if (!spec.ok()) {
        std::fprintf(stderr, "%s %s: %s\n", device.c_str(), level.c_str(),
                     spec.error().message.c_str());
        return 1;
    }
    sowsim::runner::NullControl control;
    const double cpu0 = process_cpu_s();
    const auto t0 = std::chrono::steady_clock::now();
    auto out = sowsim::runner::run_job(*spec, control);
    const double wall_s =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    const double cpu_s = process_cpu_s() - cpu0;
    if (!out.ok()) {
        std::fprintf(stderr, "%s %s: %s\n", device.c_str(), level.c_str(),
                     out.error().message.c_str());
        return 1;
    }
    long long released = 0, particles = 0, particle_steps = 0, steps = 0;
    // Pocket read-outs pooled over the replicates (a binomial interval per fill class).
    long long readings = 0, single = 0, multiple = 0, empty = 0;
    for (const auto& rep : out->replicate_results)
        for (int n : rep.output.fill_counts) {
            ++readings;
            single += n == 1;
            multiple += n > 1;
            empty += n == 0;
        }
    double simulated_s = 0.0;
    for (const auto& rep : out->replicate_results) {
        if (rep.dem) {
            released += rep.dem->seeds_released;
            particles = std::max<long long>(particles, rep.dem->max_particles);
            particle_steps += rep.dem->particle_steps;
            steps += rep.dem->steps;
            simulated_s += rep.dem->simulated_s;
        } else {
            released += static_cast<long long>(rep.output.landings.size());
        }
    }
    const double per100 = released > 0 ? 100.0 / static_cast<double>(released) : std::nan("");
    std::printf("meter device=%s level=%s released=%lld wall_s=%.2f cpu_s=%.2f "
                "wall_s_per_100=%.2f cpu_s_per_100=%.2f particles=%lld steps=%lld "
                "simulated_s=%.3f ptps=%.3g qualified_pct=%.2f multiple_pct=%.2f miss_pct=%.2f "
                "single_fill_pct=%.2f readings=%lld single=%lld multiple=%lld empty=%lld "
                "dem_spheres_per_seed=%s\n",
                device.c_str(), level.c_str(), released, wall_s, cpu_s, wall_s * per100,
                cpu_s * per100, particles, steps, simulated_s,
                wall_s > 0 ? static_cast<double>(particle_steps) / wall_s : 0.0,
                metric(*out, "qualified_pct"), metric(*out, "multiple_pct"),
                metric(*out, "miss_pct"), metric(*out, "single_fill_pct"), readings, single,
                multiple, empty,
                spheres_override > 0 ? std::to_string(spheres_override).c_str() : "level");
    return 0;
}
