// sowsim::api internal — designed sweeps, shared by the sweep routes and the schedules that
// create sweeps: expansion of a sweep request into validated job documents, the one-time
// analysis when the last run ends, and the JSON views.
#pragma once

#include "api/context.hpp"

namespace sowsim::api {

struct CreatedSweep {
    db::SweepRecord sweep;
    bool created = true;
};

// body: a POST /v1/sweeps document. Errors carry JSON pointers into it.
Result<CreatedSweep> create_sweep_from_body(ApiContext& ctx, const std::string& body,
                                            std::optional<std::string> idempotency_key,
                                            std::optional<std::string> schedule_id);
// Validates a sweep document without storing anything (schedule templates).
Result<void> check_sweep_body(ApiContext& ctx, const std::string& body);
// A running sweep whose design runs all ended (job_ended found it): the analysis is computed and
// stored once (and the verification job queued if the spec asks); anything else is left as it is.
void settle_sweep(ApiContext& ctx, const std::string& sweep_id);
// The same for every running sweep: at start-up (runs that ended while the server was down, or
// whose settle failed) and for the paths that end runs without naming them (reaped leases).
void settle_running_sweeps(ApiContext& ctx);
json sweep_json(const db::SweepRecord& sweep, bool full);

// Fires every due schedule once (overlap policy skip); called by the scheduler thread.
void run_due_schedules(ApiContext& ctx);

} // namespace sowsim::api
