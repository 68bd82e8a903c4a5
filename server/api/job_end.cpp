#include "api/job_end.hpp"

#include "api/calibrations.hpp"
#include "api/sweeps.hpp"
#include "api/trade_studies.hpp"

#include <set>

namespace sowsim::api {

void job_ended(ApiContext& ctx, const std::string& job_id) {
    jobs_ended(ctx, {job_id});
}

void jobs_ended(ApiContext& ctx, const std::vector<std::string>& job_ids) {
    if (job_ids.empty())
        return;
    auto groups = ctx.store.groups_to_settle(job_ids);
    if (!groups)
        return; // the store is failing: the start-up settle finds these groups again
    // Two jobs of one batch may have ended the same group: it is settled once.
    std::set<std::string> sweeps, studies, calibrations;
    for (const auto& g : *groups) {
        if (g.sweep_id && sweeps.insert(*g.sweep_id).second)
            settle_sweep(ctx, *g.sweep_id);
        if (g.trade_study_id && studies.insert(*g.trade_study_id).second)
            settle_trade_study(ctx, *g.trade_study_id);
        if (g.calibration_id && calibrations.insert(*g.calibration_id).second)
            settle_calibration(ctx, *g.calibration_id);
    }
}

void settle_running_groups(ApiContext& ctx) {
    settle_running_sweeps(ctx);
    settle_running_trade_studies(ctx);
    settle_running_calibrations(ctx);
}

} // namespace sowsim::api
