// Cost of one analytic replicate (250 spacings) per device: the service's 200 jobs/s target on two
// cores leaves a few hundred microseconds per job for parse, run, result and trace together.
#include "sowsim/analytic/simulate.hpp"
#include "sowsim/runner/runner.hpp"
#include "sowsim/scene/job.hpp"

#include <benchmark/benchmark.h>

#include <fstream>
#include <sstream>
#include <string>

using namespace sowsim::analytic;

static void replicate_of_250_spacings(benchmark::State& state) {
    const auto device = static_cast<Device>(state.range(0));
    const DeviceScene scene = default_scene(device);
    ReplicateOutput out;
    int replicate = 0;
    for (auto _ : state) {
        if (!simulate_replicate_into(scene, 11, replicate++, out).ok()) {
            state.SkipWithError("simulate_replicate_into failed");
            break;
        }
        benchmark::DoNotOptimize(out);
    }
    state.SetLabel(std::string(device_name(device)));
}
BENCHMARK(replicate_of_250_spacings)
    ->DenseRange(0, 3)
    ->Unit(benchmark::kMicrosecond)
    ->MeasureProcessCPUTime();

// A whole job as the worker runs it: the example document (horizontal disc, self-compensation, 100
// induced misses, 3 replicates) parsed once, run_job per iteration (the result document is not
// built). The bench program may read the source tree; sim_core itself does no file I/O.
static void disc_self_compensation_job(benchmark::State& state) {
    std::ifstream in(std::string(SOWSIM_SOURCE_DIR) +
                     "/schemas/examples/horizontal_disc_maize_self.json");
    std::stringstream text;
    text << in.rdbuf();
    auto spec = sowsim::scene::parse_job_document(text.str());
    if (!spec.ok()) {
        state.SkipWithError(spec.error().message.c_str());
        return;
    }
    sowsim::runner::NullControl control;
    for (auto _ : state) {
        auto out = sowsim::runner::run_job(*spec, control);
        if (!out.ok()) {
            state.SkipWithError("run_job failed");
            break;
        }
        benchmark::DoNotOptimize(out);
    }
}
BENCHMARK(disc_self_compensation_job)->Unit(benchmark::kMicrosecond)->MeasureProcessCPUTime();

BENCHMARK_MAIN();
