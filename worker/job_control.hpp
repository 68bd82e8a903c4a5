// worker — what the lease loop and a running job share: flags the heartbeat thread raises
// (cancel, lost), the process's shutdown flag (SIGTERM), and the progress the job reports.
#pragma once

#include "sowsim/common/result.hpp"

#include <atomic>
#include <cstdint>
#include <functional>
#include <mutex>
#include <string>
#include <vector>

namespace sowsim::worker {

// Where a DEM job stood at a checkpoint (runner::CheckpointInfo without the runner's header).
struct CheckpointPoint {
    int replicate = 0; // 0-based, running
    int replicates_finished = 0;
    double simulated_s = 0.0;
    double save_wall_s = 0.0; // what taking it cost the simulation
};

class JobControl {
public:
    // Long DEM jobs: the checkpoint fetched for this lease (empty: none) ...
    std::vector<std::uint8_t> resume_checkpoint;
    // ... told when the run resumed from it, and handed each new checkpoint. Both are called on
    // the simulating thread and must return quickly (the lease loop queues the upload).
    std::function<void(const CheckpointPoint&)> on_resumed;
    std::function<void(std::vector<std::uint8_t>, const CheckpointPoint&)> on_checkpoint;

    std::atomic<bool> cancel{false}; // the user cancelled: stop, the server already knows
    std::atomic<bool> lost{false};   // the lease is no longer ours: stop, upload nothing
    // The worker is shutting down (SIGTERM): stop, and the lease loop hands the job back. Read
    // straight from the signal's flag, so the run stops at its next poll, not at a heartbeat.
    const std::atomic<bool>* shutdown = nullptr;

    bool shutting_down() const { return shutdown && shutdown->load(); }
    bool should_stop() const { return cancel || lost || shutting_down(); }

    void report(double progress, std::string stage) {
        std::lock_guard lock(mutex_);
        progress_ = progress;
        stage_ = std::move(stage);
    }
    void report_progress(double progress) {
        std::lock_guard lock(mutex_);
        progress_ = progress;
    }
    std::pair<double, std::string> snapshot() const {
        std::lock_guard lock(mutex_);
        return {progress_, stage_};
    }

private:
    mutable std::mutex mutex_;
    double progress_ = 0.0;
    std::string stage_ = "leased";
};

enum class Outcome { succeeded, failed, stopped };

struct Execution {
    Outcome outcome = Outcome::stopped;
    std::string result_json; // succeeded
    std::string trace;       // succeeded: HDF5 file image
    Error error;             // failed
    bool retryable = false;  // failed
};

} // namespace sowsim::worker
