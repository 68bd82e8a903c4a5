#include "api/job_end.hpp"

#include "api/calibrations.hpp"
#include "api/sweeps.hpp"
#include "api/trade_studies.hpp"

namespace sowsim::api {

void job_ended(ApiContext& ctx, const std::string& job_id) {
    sweep_job_finished(ctx, job_id);
    trade_study_job_finished(ctx, job_id);
    calibration_job_finished(ctx, job_id);
}

void settle_running_groups(ApiContext& ctx) {
    settle_running_sweeps(ctx);
    settle_running_trade_studies(ctx);
    settle_running_calibrations(ctx);
}

} // namespace sowsim::api
