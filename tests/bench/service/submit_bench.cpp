// Cost of the submit path's CPU work before the store: a job document through the validation
// bridge (scene::parse_job_document) and into the job row (indexed fields, body hash), as
// POST /v1/jobs does it. The store's commit is not in it (the service bench measures that).
// The bench program may read the source tree; sim_core itself does no file I/O.
#include "api/job_group.hpp"
#include "app/service.hpp"

#include <benchmark/benchmark.h>

#include <fstream>
#include <sstream>
#include <string>

namespace {

const char* const kExamples[] = {"cell_wheel_ginseng", "horizontal_disc_maize_self",
                                 "finger_spoon_maize", "pickup_finger_potato"};

std::string example_document(const char* name) {
    std::ifstream in(std::string(SOWSIM_SOURCE_DIR) + "/schemas/examples/" + name + ".json");
    std::stringstream text;
    text << in.rdbuf();
    return text.str();
}

void validate_and_job_row(benchmark::State& state) {
    const char* name = kExamples[state.range(0)];
    const std::string document = example_document(name);
    const sowsim::api::Bridges bridges = sowsim::app::sim_core_bridges();
    for (auto _ : state) {
        auto validated = bridges.validate_job(document);
        if (!validated) {
            state.SkipWithError(validated.error().message.c_str());
            break;
        }
        sowsim::db::NewJob row = sowsim::api::job_row(std::move(*validated), 3);
        benchmark::DoNotOptimize(row);
    }
    state.SetLabel(name);
}
BENCHMARK(validate_and_job_row)
    ->DenseRange(0, 3)
    ->Unit(benchmark::kMicrosecond)
    ->MeasureProcessCPUTime();

} // namespace

BENCHMARK_MAIN();
