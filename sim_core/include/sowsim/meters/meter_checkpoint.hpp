// sowsim::meters — checkpoints of DEM jobs: a job's progress as bytes (the records of the
// replicates it finished, the state of the one running) and the codec of MeterRunRecord they
// share with run_meter's own state (meter_run.cpp). sim_core does no I/O: the worker stores and
// fetches the bytes.
#pragma once

#include "sowsim/common/result.hpp"
#include "sowsim/dem/checkpoint_codec.hpp"
#include "sowsim/meters/meter_run.hpp"

#include <cstdint>
#include <span>
#include <string>
#include <vector>

namespace sowsim::meters {

// A DEM job's progress at a checkpoint. `key` names what the job is (level, seed, replicates and
// the runner's settings) so a checkpoint of another job, or of the same job at other settings,
// is refused instead of resumed.
struct DemJobProgress {
    std::string key;
    // OpenMP threads of the process that wrote it (process_threads()): bit-identity with an
    // uninterrupted run is promised only where the resumed engine runs on as many.
    int threads = 0;
    std::vector<MeterRunRecord> finished; // replicates 0 .. finished.size() - 1, complete
    std::vector<std::uint8_t> running;    // run_meter state of replicate finished.size() (empty:
                                          // none started)
    double running_simulated_s = 0.0;     // where that replicate stood
};

std::vector<std::uint8_t> encode_job_progress(const DemJobProgress& progress);
// Error{invalid_value, "/checkpoint"} naming the defect for a corrupt or foreign buffer, and
// for one whose key differs from expected_key.
Result<DemJobProgress> decode_job_progress(std::span<const std::uint8_t> bytes,
                                           const std::string& expected_key);

// OpenMP threads this process runs (what sowsim-worker --threads set).
int process_threads();

// The threads a replicate's engine ran on in a process of `process_threads`: its record's
// "threads" setting is either a fixed count (one below 1500 seeds, or the caller's) or
// "all (OpenMP)". 0 when the record names neither.
int engine_threads(const MeterRunRecord& record, int process_threads);

// What a result says about a replicate resumed from a checkpoint written by a process of
// `written_threads` threads into one of `resumed_threads`; empty when the counts agree. The note
// says whether this replicate's engine ran on the same count either way (then it is bit-identical
// to an uninterrupted run) or not (then it agrees to rounding only); `differs` is set in the
// latter case.
std::string thread_resume_note(const MeterRunRecord& resumed_replicate, int replicate,
                               int written_threads, int resumed_threads, bool& differs);

void encode_record(dem::ByteWriter& w, const MeterRunRecord& record);
bool decode_record(dem::ByteReader& r, MeterRunRecord& record);

} // namespace sowsim::meters
