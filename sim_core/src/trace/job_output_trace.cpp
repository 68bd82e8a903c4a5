// write_trace for the runner's JobOutput: pointers into it, no copies of the event vectors.
#include "sowsim/runner/runner.hpp"
#include "sowsim/trace/trace.hpp"

#include <nlohmann/json.hpp>

namespace sowsim::trace {

Result<std::string> write_trace(const scene::JobSpec& spec, const runner::JobOutput& output,
                                std::string_view result_json) {
    TraceInput in;
    in.spec = &spec;
    in.replicates.reserve(output.replicate_results.size());
    bool dem = false;
    for (const auto& r : output.replicate_results) {
        in.replicates.push_back(&r.output);
        dem = dem || r.dem.has_value();
    }
    if (dem)
        for (const auto& r : output.replicate_results)
            in.dem.push_back(r.dem ? &*r.dem : nullptr);
    in.metrics.reserve(output.metrics.size());
    for (const auto& m : output.metrics)
        in.metrics.push_back({m.name, m.per_replicate, m.stats});
    nlohmann::json settings = nlohmann::json::object();
    for (const auto& s : output.level_settings) {
        if (s.text.empty())
            settings[s.name] = s.value;
        else
            settings[s.name] = s.text;
    }
    in.level_settings_json = settings.dump();
    in.result_json = result_json.empty() ? std::string_view("{}") : result_json;
    return write_trace(in);
}

} // namespace sowsim::trace
