// sowsim::api internal — trade studies: one scene at each fidelity level and along ladders of one
// setting at a time. The expansion of a request into rung job documents and the analysis of the
// finished rungs are plain functions of JSON (no store, no server), so they are unit-tested on
// constructed results; trade_studies_resource.cpp stores and serves them.
#pragma once

#include "api/context.hpp"

#include <string>
#include <vector>

namespace sowsim::api {

// One rung before job validation: what it is (kind "level" or "ladder", level, and for a ladder
// rung its ladder index, setting, value and step from coarse 0) and its job document.
struct TradeRungPlan {
    json spec;
    json document;
};

// request: a trade-study request already checked against schemas/trade_study.schema.json with
// its defaults filled, its "base" the canonical job document. Rungs come level rungs first (in
// the order analytic, dem_coarse, dem_fine), then each ladder coarse to fine. Errors name the
// request's field (/ladders/0/values/2, /reference_level, ...).
Result<std::vector<TradeRungPlan>> plan_trade_study(const json& request);

// The level whose rung is the reference: reference_level, or the finest listed level.
std::string trade_reference_level(const json& request);

// A finished rung as the analysis sees it. state: the job's state name; result: an object with
// metric_stats, sample, level_settings and timing (null when the job has no result); error: the
// job's error object (null when none).
struct TradeRungOutcome {
    json spec;
    std::string job_id;
    std::string state;
    json result;
    json error;
};

// Per rung: the indices with 95 % intervals, the error against the reference with its interval,
// the cost; per index the Pareto front of |error| against cost; per ladder a convergence verdict.
// A study with cancelled rungs (study_cancelled: the user cancelled the whole study) gets an
// analysis of the rungs that finished, its "partial" member naming the cancelled ones.
json analyze_trade_study(const json& request, const std::vector<TradeRungOutcome>& rungs,
                         bool study_cancelled = false);

// The trade table of an analysis as CSV (one row per rung).
std::string trade_table_csv(const json& analysis);

// An unsettled study whose last unfinished rung just ended (job_ended found it), or one cancelled
// with no rung left running: the study's analysis is computed and stored (once; a concurrent
// caller finds it done); a study with rungs still unfinished is left as it is.
void settle_trade_study(ApiContext& ctx, const std::string& study_id);

// The same for every running study and every cancelled one without its analysis: for the paths
// that end rungs without a worker's report (a lease lapsed past its attempts, a rung cancelled on
// its own through /v1/jobs/{id}/cancel, a server stopped before a cancelled rung's worker
// reported).
void settle_running_trade_studies(ApiContext& ctx);

} // namespace sowsim::api
