#include "bench_examples.hpp"

#include <fstream>
#include <map>
#include <sstream>

namespace sowsim::bench {

std::optional<nlohmann::json> example_job(const std::string& device) {
    // One example per device; the disc's is the self-compensation scene (the bench and probes
    // drop its compensation block to run the meter alone).
    static const std::map<std::string, std::string> examples = {
        {"cell_wheel", "cell_wheel_ginseng.json"},
        {"finger_spoon", "finger_spoon_maize.json"},
        {"horizontal_disc", "horizontal_disc_maize_self.json"},
        {"pickup_finger", "pickup_finger_potato.json"},
    };
    const auto it = examples.find(device);
    if (it == examples.end())
        return std::nullopt;
    std::ifstream in(std::string(SOWSIM_SOURCE_DIR) + "/schemas/examples/" + it->second);
    if (!in)
        return std::nullopt;
    std::stringstream text;
    text << in.rdbuf();
    auto doc = nlohmann::json::parse(text.str(), nullptr, false);
    if (doc.is_discarded())
        return std::nullopt;
    return doc;
}

} // namespace sowsim::bench
