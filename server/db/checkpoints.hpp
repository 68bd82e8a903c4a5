// sowsim::db — checkpoints of long DEM jobs (store_checkpoints.cpp, migration 7): the latest one
// per job, written by the worker that holds the job's lease, read back by the next holder.
#pragma once

#include <cstdint>
#include <string>

namespace sowsim::db {

using Millis = std::int64_t;

struct NewCheckpoint {
    std::string job_id;
    std::string lease_token; // must be the job's current lease (else conflict)
    std::string worker_id;
    double simulated_s = 0.0;    // of the replicate running (0 between replicates)
    int replicate = 0;           // 0-based replicate running
    int replicates_finished = 0; // kept in the checkpoint
    std::string bytes;           // the runner's checkpoint, opaque to the server
    std::string sha256;          // hex of bytes
};

struct CheckpointRecord {
    std::string job_id;
    int attempt = 0; // the job's attempt that saved it
    std::string worker_id;
    double simulated_s = 0.0;
    int replicate = 0;
    int replicates_finished = 0;
    std::int64_t size_bytes = 0;
    std::string sha256;
    Millis saved_at = 0;
    std::string bytes; // filled only when asked for
};

struct CheckpointResume {
    std::string job_id;
    std::string lease_token;
    std::string worker_id;
    double simulated_s = 0.0;
    int replicates_finished = 0;
};

} // namespace sowsim::db
