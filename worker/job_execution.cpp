#include "job_execution.hpp"

#include "sowsim/runner/runner.hpp"
#include "sowsim/scene/job.hpp"
#include "sowsim/trace/trace.hpp"

#include <algorithm>
#include <chrono>
#include <optional>
#include <thread>

namespace sowsim::worker {
namespace {

// The server refuses a heartbeat whose stage is longer than this (and the lease would lapse),
// so a level's label is cut here, at a UTF-8 character boundary.
constexpr std::size_t kMaxStageBytes = 64;

// How long a SIGTERM waits for the running DEM job's checkpoint. A chunk is at most a hundredth
// of a simulated second (the series interval): under a second of CPU even for the slowest level
// measured (cell wheel dem_fine, ~79 CPU s per simulated second), so this bound is for a stalled
// machine; it stays well inside the deploy files' stop timeouts (deploy/).
constexpr std::chrono::seconds kDrainLimit{20};

std::string stage_label(std::string_view stage) {
    if (stage.size() <= kMaxStageBytes)
        return std::string(stage);
    std::size_t n = kMaxStageBytes;
    while (n > 0 && (static_cast<unsigned char>(stage[n]) & 0xC0) == 0x80)
        --n; // stage[n] continues a character: cut before that character starts
    return std::string(stage.substr(0, n));
}

// The runner's progress, mapped into [offset, offset + scale] of the job's progress. Both calls
// come from the simulating thread between chunks of steps; cancelled() only reads the atomic
// flags the heartbeat thread raised from the last heartbeat answer, so it never waits on the
// network.
class ControlBridge final : public runner::RunControl {
public:
    ControlBridge(JobControl& control, double offset, double scale)
        : control_(control), offset_(offset), scale_(scale) {}
    void progress(double fraction, std::string_view stage) override {
        if (!(fraction >= 0.0))
            fraction = 0.0; // NaN or negative: keep the bar where it is rather than poison it
        fraction = std::min(fraction, 1.0);
        // Progress never moves backwards on the dashboard even if a level restarts a stage.
        const double value = std::max(last_, offset_ + scale_ * fraction);
        last_ = value;
        control_.report(value, stage_label(stage));
    }
    // SIGTERM stops the run at once unless the job checkpoints: then it runs on to its next
    // chunk boundary (a hundredth of a simulated second at most), hands over a checkpoint there
    // and stops, so the job goes back with no work lost. A drain that has not brought one within
    // kDrainLimit stops anyway; the job then resumes from its last scheduled checkpoint.
    bool cancelled() const override {
        if (control_.cancel || control_.lost)
            return true;
        return control_.shutting_down() && !draining();
    }
    bool checkpoint_wanted() const override { return control_.shutting_down() && draining(); }
    std::span<const std::uint8_t> resume_checkpoint() const override {
        return control_.resume_checkpoint;
    }
    void resumed(const runner::CheckpointInfo& info) override {
        if (control_.on_resumed)
            control_.on_resumed({info.replicate, info.replicates_finished, info.simulated_s, 0.0});
    }
    void checkpoint(std::vector<std::uint8_t> bytes, const runner::CheckpointInfo& info) override {
        if (control_.shutting_down())
            drained_ = true; // this one holds the run's state at the stop (or a replicate's end)
        if (control_.on_checkpoint)
            control_.on_checkpoint(std::move(bytes), {info.replicate, info.replicates_finished,
                                                      info.simulated_s, info.save_wall_s});
    }

private:
    // Polled on the simulating thread only (cancelled() and checkpoint_wanted() are const for the
    // runner, hence mutable).
    bool draining() const {
        if (drained_ || !control_.on_checkpoint)
            return false;
        const auto now = std::chrono::steady_clock::now();
        if (!drain_started_)
            drain_started_ = now;
        return now - *drain_started_ < kDrainLimit;
    }

    JobControl& control_;
    double offset_;
    double scale_;
    double last_ = 0.0;
    mutable bool drained_ = false;
    mutable std::optional<std::chrono::steady_clock::time_point> drain_started_;
};

bool retryable(ErrorCode code) {
    return code == ErrorCode::io_error || code == ErrorCode::internal;
}

// The server keeps error messages up to 4000 bytes and refuses longer ones (the job would then
// wait for its lease to lapse instead of failing with its diagnosis).
constexpr std::size_t kMaxMessageBytes = 3900;

Execution failed(Error error) {
    if (error.message.size() > kMaxMessageBytes) {
        std::size_t n = kMaxMessageBytes;
        while (n > 0 && (static_cast<unsigned char>(error.message[n]) & 0xC0) == 0x80)
            --n;
        error.message.resize(n);
        error.message += " ...";
    }
    Execution e;
    e.outcome = Outcome::failed;
    e.retryable = retryable(error.code);
    e.error = std::move(error);
    return e;
}

Execution stopped() {
    return Execution{};
}

} // namespace

std::vector<std::string> runnable_fidelities() {
    std::vector<std::string> out;
    for (std::string_view name : scene::fidelity_names())
        out.emplace_back(name);
    return out;
}

Execution execute_job(const std::string& document, JobControl& control) {
    auto spec = scene::parse_job_document(document);
    if (!spec)
        return failed(spec.take_error());

    // debug.sleep_s (tests only) takes the first 90 % of the progress bar, the run the rest, so
    // the bar never moves backwards.
    double offset = 0.0;
    if (spec->debug_sleep_s > 0.0) {
        using clock = std::chrono::steady_clock;
        const auto start = clock::now();
        const auto length = std::chrono::duration<double>(spec->debug_sleep_s);
        while (clock::now() - start < length) {
            if (control.should_stop())
                return stopped();
            const double done = std::chrono::duration<double>(clock::now() - start) / length;
            control.report(0.9 * done, "debug_sleep");
            std::this_thread::sleep_for(std::chrono::milliseconds(50));
        }
        offset = 0.9;
    }
    control.report(offset, "simulating");
    ControlBridge bridge(control, offset, 1.0 - offset);
    auto output = runner::run_job(*spec, bridge);
    if (!output) {
        if (control.should_stop())
            return stopped();
        return failed(output.take_error());
    }
    control.report(1.0, "writing_trace");
    Execution done;
    done.result_json = runner::result_json(*output);
    auto trace = trace::write_trace(*spec, *output, done.result_json);
    if (!trace)
        return failed(trace.take_error());
    done.trace = std::move(*trace);
    done.outcome = Outcome::succeeded;
    return done;
}

} // namespace sowsim::worker
