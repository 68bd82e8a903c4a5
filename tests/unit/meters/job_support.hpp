// What the DEM job tests share: a job document run through the runner as a worker would run it
// (parsed, then run_job without cancellation), and a level setting of the result by name.
#pragma once

#include "sowsim/runner/runner.hpp"
#include "sowsim/scene/job.hpp"

#include <string>

namespace sowsim::test {

inline Result<runner::JobOutput> run(const std::string& doc) {
    auto spec = scene::parse_job_document(doc);
    if (!spec.ok())
        return spec.take_error();
    runner::NullControl control;
    return runner::run_job(spec.value(), control);
}

// The text of the result's level setting `name`; empty when the result has none.
inline std::string setting(const runner::JobOutput& out, const std::string& name) {
    for (const auto& s : out.level_settings)
        if (s.name == name)
            return s.text;
    return "";
}

} // namespace sowsim::test
