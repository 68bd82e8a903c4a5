// sowsim::trace — a job's trace: the layout of schemas/trace.md on top of image.hpp.
//
// write_trace() gathers the replicates' event vectors into pooled columns (with a replicate
// column), the per-replicate and summary metrics, and the run metadata (versions, seed, the
// canonical job document, the result document) and returns the bytes of the HDF5 file.
#pragma once

#include "sowsim/analytic/output.hpp"
#include "sowsim/common/result.hpp"
#include "sowsim/metrics/summary.hpp"
#include "sowsim/scene/job.hpp"
#include "sowsim/trace/image.hpp"

#include <cstdint>
#include <span>
#include <string>
#include <string_view>
#include <vector>

namespace sowsim::runner {
struct JobOutput;
}
namespace sowsim::meters {
struct MeterRunRecord;
}

namespace sowsim::trace {

// Raw bytes of particle frames a trace keeps at most (40 MiB; see TraceInput::frame_budget_bytes).
inline constexpr std::uint64_t kFrameBudgetBytes = 40ull << 20;

// One flat metric over the replicates, as the runner summarised it.
struct TraceMetric {
    std::string_view name;
    std::span<const double> per_replicate; // NaN where undefined
    metrics::SummaryStats stats;
};

// What a trace is made of, independent of how the runner packages it.
struct TraceInput {
    const scene::JobSpec* spec = nullptr;
    std::vector<const analytic::ReplicateOutput*> replicates;
    // Empty: computed here from the replicates (analytic::flat_metrics + metrics::summarize).
    std::vector<TraceMetric> metrics;
    std::string level_settings_json = "{}";
    std::string_view result_json = "{}"; // the result document, stored as an attribute
    // DEM levels: the run record of each replicate, parallel to `replicates` (nullptr where a
    // replicate has none). Any record present adds the /dem group of schemas/trace.md.
    std::vector<const meters::MeterRunRecord*> dem;
    // Particle frames are thinned to every n-th frame when their raw size would pass this
    // budget (the server's upload limit is 64 MiB); /dem/frames says the stride it used.
    std::uint64_t frame_budget_bytes = kFrameBudgetBytes;
};

Result<std::string> write_trace(const TraceInput& input);

// The service entry point: the runner's output of `spec`, with the result document that the
// worker uploads next to it (runner::result_json of the same output; empty: not stored).
Result<std::string> write_trace(const scene::JobSpec& spec, const runner::JobOutput& output,
                                std::string_view result_json = {});

} // namespace sowsim::trace
