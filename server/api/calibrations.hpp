// sowsim::api internal — calibrations of the analytic fill model: a designed DEM sweep of one
// device queued as ordinary jobs, fitted (through Bridges::fit_calibration) when its last run is
// terminal, stored versioned per device, and named by analytic jobs (resolve_job_calibration).
#pragma once

#include "api/context.hpp"

#include <string>

namespace sowsim::api {

// A running calibration one of whose runs just ended (job_ended found it): when no run is left
// unfinished, the fit is computed and stored (once; a concurrent caller finds it done).
void settle_calibration(ApiContext& ctx, const std::string& calibration_id);

// The same for every running calibration: the paths that end runs without a worker's report (a
// lease lapsed past its attempts).
void settle_running_calibrations(ApiContext& ctx);

// Which fidelity a document naming a calibration must have.
enum class CalibrationLevel {
    document_fidelity, // the document's own fidelity must be analytic (a job, a sweep's base)
    any,               // the runs made from it set their own (a trade study's base)
};

// A job document -> the same with a stored calibration's id in "calibration" replaced by the
// calibration's coefficients (id, version, device, level, source, surface), so the canonical
// document carries everything a worker needs. Unchanged when it names none, "default" or
// "none". Errors (422 naming /calibration): an unknown id, a calibration without a fit (running,
// failed, cancelled), another device, and with document_fidelity a document that does not run at
// the analytic level.
Result<json> resolve_calibration_in(ApiContext& ctx, json doc, CalibrationLevel level);

// The same on a submitted body (POST /v1/jobs); a body that is not a JSON object is returned as
// it is, for the schema to judge.
Result<std::string> resolve_job_calibration(ApiContext& ctx, const std::string& body);

} // namespace sowsim::api
