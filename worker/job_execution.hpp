// worker — one job from its document to result + trace: parse (the same code the server
// validated with), the test-only debug sleep, runner::run_job, result_json, write_trace.
#pragma once

#include "job_control.hpp"

#include <string>
#include <vector>

namespace sowsim::worker {

// Never throws. A document the parser refuses, or a run that fails on its input or diverges,
// is a non-retryable failure; internal and I/O errors are retryable (another worker may do
// better). A stop requested through `control` gives Outcome::stopped.
Execution execute_job(const std::string& document, JobControl& control);

// The fidelity levels this build's runner has (the registry's names): what a lease asks for, so
// DEM jobs go only to workers that can run them.
std::vector<std::string> runnable_fidelities();

} // namespace sowsim::worker
