// The meter geometry of a job for GET /v1/jobs/{id}/geometry[.stl]: meters::build_geometry on the
// job's canonical document, rendered as the parts list (JSON) or STL. Filled into api::Bridges by
// app/bridges.cpp so the api layer stays free of sim_core.
#pragma once

#include "sowsim/common/result.hpp"

#include <string>
#include <string_view>

namespace sowsim::app {

// format: "json" (the parts list), "stl_binary" (the part named `part`; binary STL),
// "stl_ascii" (the named part, or every part when `part` is empty, as one multi-solid ASCII STL
// with "solid <name>" ... "endsolid <name>" per part). Parts are placed at time t_s (>= 0).
// Errors: the document's own (invalid_value ...), unsupported for a device whose DEM builder is
// not there yet, not_found (path "/query/part") for an unknown part.
Result<std::string> job_geometry(std::string_view document, std::string_view format,
                                 std::string_view part, double t_s);

} // namespace sowsim::app
