// Test-side access to tests/data/dem_verification_cases.json: the inputs, expected values
// and tolerances of every DEM physics test come from this one file, never from the test source.
#pragma once

#include <nlohmann/json.hpp>

#include <string>
#include <string_view>

namespace sowsim::test {

// Parsed once per process; a missing or malformed file throws with the path.
const nlohmann::json& verification_cases();

// The case object whose "name" equals `name`; throws (GoogleTest reports it as a failure) when
// there is none.
const nlohmann::json& verification_case(std::string_view name);

// Number at a '/'-separated path inside a case, e.g. number(c, "tolerance/max_overlap_rel").
double number(const nlohmann::json& node, std::string_view pointer);

std::string cases_path();

} // namespace sowsim::test
