// sowsim::runner — runs a parsed job at its fidelity level and builds the result document.
//
// run_job() dispatches on JobSpec::fidelity (one row of SOWSIM_FIDELITIES per level, each with its
// run_<level> function), runs the replicates with the random streams of (seed, replicate),
// reports progress per replicate and honours cancellation between replicates. JobOutput holds
// everything the trace needs (per replicate: release events, landings, spacings, fill counts,
// indices, compensation events and the motor speed profile n(t)) plus the summary over
// replicates; result_json() turns it into the result document of schemas/result.schema.json.
#pragma once

#include "sowsim/analytic/disclosure.hpp"
#include "sowsim/analytic/kinematics.hpp"
#include "sowsim/analytic/output.hpp"
#include "sowsim/analytic/simulate.hpp"
#include "sowsim/common/result.hpp"
#include "sowsim/meters/meter_run.hpp"
#include "sowsim/metrics/summary.hpp"
#include "sowsim/scene/job.hpp"

#include <cstdint>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

namespace sowsim::runner {

// Where a DEM job stands at a checkpoint.
struct CheckpointInfo {
    int replicate = 0;           // the replicate running (== replicates_finished between them)
    int replicates_finished = 0; // complete and kept in the checkpoint
    double simulated_s = 0.0;    // of the running replicate (0 between replicates)
    double save_wall_s = 0.0;    // exporting and encoding it took this long
};

// What the caller (the worker: heartbeats, cancel from the server) lends the run.
class RunControl {
public:
    virtual ~RunControl() = default;
    // fraction in [0, 1], non-decreasing; stage a short label ("replicate 2/3").
    virtual void progress(double fraction, std::string_view stage) = 0;
    // Polled between replicates; true ends the run with ErrorCode::cancelled.
    virtual bool cancelled() const = 0;
    // Long DEM jobs (the job's dem.checkpoint_every_s): a checkpoint the run resumes from (empty:
    // none) ...
    virtual std::span<const std::uint8_t> resume_checkpoint() const { return {}; }
    // ... told when the run accepted it (a refused one becomes a result warning and the run
    // starts over) ...
    virtual void resumed(const CheckpointInfo&) {}
    // ... and each new checkpoint, from the simulating thread between chunks: keep it short.
    virtual void checkpoint(std::vector<std::uint8_t>, const CheckpointInfo&) {}
    // ... and one now, off the schedule (the worker drains at SIGTERM: the job goes back with no
    // work lost): polled at each chunk boundary of a DEM replicate of a checkpointing job.
    virtual bool checkpoint_wanted() const { return false; }
};

// Reports nothing, never cancels (tests, command-line use).
class NullControl final : public RunControl {
public:
    void progress(double, std::string_view) override {}
    bool cancelled() const override { return false; }
};

struct ReplicateResult {
    analytic::ReplicateOutput output;           // events, landings, spacings, indices, compensation
    std::vector<analytic::MetricValue> metrics; // flat per-replicate metrics (result names)
    double wall_s = 0.0;
    // DEM levels only: the run's record (seed events, pocket readings, per-seed peak force, time
    // series, particle frames) that the trace writes next to the analytic-shaped output above.
    std::optional<meters::MeterRunRecord> dem;
};

// One flat metric over the replicates. Values that are undefined in a replicate (non-finite) are
// left out of the statistics; per_replicate keeps them as NaN (null in JSON).
struct MetricSummary {
    std::string name;
    std::vector<double> per_replicate;
    metrics::SummaryStats stats; // n = replicates in which the metric is defined
};

// Spacings of all replicates pooled, bins of 0.1 L from 0 to 4 L: counts[i] holds the spacings in
// (bin_edges_m[i], bin_edges_m[i + 1]]; the first bin also holds 0, the last everything above 4 L.
struct SpacingHistogram {
    std::vector<double> bin_edges_m;
    std::vector<std::int64_t> counts;
};

// Compensation summed (counts) or averaged (indices) over the replicates.
struct CompensationTotals {
    bool enabled = false;
    analytic::CompensationMode mode = analytic::CompensationMode::none;
    std::int64_t misses_detected = 0;
    std::int64_t reseeds_attempted = 0;
    std::int64_t reseeds_qualified = 0;
    double reseed_qualified_pct = 0.0; // pooled: reseeds_qualified / reseeds_attempted
    double qualified_before_pct = 0.0, multiple_before_pct = 0.0, miss_before_pct = 0.0;
    double qualified_after_pct = 0.0, multiple_after_pct = 0.0, miss_after_pct = 0.0;
};

struct LevelSetting {
    std::string name;
    std::string text; // used when not empty
    double value = 0.0;
};

struct JobOutput {
    scene::Device device = scene::Device::cell_wheel;
    scene::Fidelity fidelity = scene::Fidelity::analytic;
    std::string device_name;
    std::string fidelity_name;
    std::uint64_t seed = 1;
    int replicates = 0;
    double theoretical_spacing_m = 0.0;
    std::vector<LevelSetting> level_settings;
    analytic::DerivedKinematics kinematics; // values -> result "kinematics"
    std::vector<ReplicateResult> replicate_results;
    std::vector<MetricSummary> metrics; // in the order the level reports them
    SpacingHistogram spacing_histogram;
    CompensationTotals compensation;
    std::vector<std::string> warnings; // parse warnings + level warnings, no duplicates
    // What the level's numbers do not depend on, and the unpublished knobs they do depend on
    // (result "not_modelled" / "assumptions"); every level fills its own.
    std::vector<analytic::NotModelled> not_modelled;
    std::vector<analytic::Assumption> assumptions;
    double wall_s = 0.0;
};

// Errors: cancelled (RunControl said so), unsupported (no engine for the fidelity), and the
// level's own (invalid_value, simulation_diverged ...).
Result<JobOutput> run_job(const scene::JobSpec& spec, RunControl& control);

// The result document (schemas/result.schema.json), compact JSON.
std::string result_json(const JobOutput& output);

// What a DEM job's level (with the job's "dem" overrides) asks of each meters::run_meter; the
// geometry routes build the meter the level simulates from it. unsupported for the analytic level.
Result<meters::MeterRunSettings> dem_run_settings(const scene::JobSpec& spec);

} // namespace sowsim::runner
