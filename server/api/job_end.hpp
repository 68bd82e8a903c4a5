// sowsim::api internal — what waits on jobs ending. Sweeps, trade studies and calibrations are
// each finished by the end of their last job; every path that ends a job calls job_ended, so a
// new kind of job group is one line in job_end.cpp, not one more call at each ending path.
#pragma once

#include "api/context.hpp"

#include <string>
#include <vector>

namespace sowsim::api {

// job_id has just reached (or may have reached) a terminal state: settles the sweep, trade study
// or calibration whose last unfinished job it was. Cheap when it was not: one read transaction
// with one indexed lookup per group kind.
void job_ended(ApiContext& ctx, const std::string& job_id);
// job_ended for several jobs (a batch of completions): one read transaction for all of them,
// and a group two of them ended is settled once.
void jobs_ended(ApiContext& ctx, const std::vector<std::string>& job_ids);

// Settles every running group whose jobs all ended: at start-up (jobs that ended while the
// server was down, or whose settle failed) and after leases lapsed (jobs ended without a report).
void settle_running_groups(ApiContext& ctx);

} // namespace sowsim::api
