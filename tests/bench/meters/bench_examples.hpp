// The example job document of each device (schemas/examples in the source tree), as the meter
// bench and probe programs run it. Bench programs only: sim_core does no I/O.
#pragma once

#include <nlohmann/json.hpp>

#include <optional>
#include <string>

namespace sowsim::bench {

// The device's example document, or nullopt for a device without one (or an unreadable file).
std::optional<nlohmann::json> example_job(const std::string& device);

} // namespace sowsim::bench
