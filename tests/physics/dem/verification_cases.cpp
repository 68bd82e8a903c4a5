#include "verification_cases.hpp"

#include <fstream>
#include <sstream>
#include <stdexcept>

namespace sowsim::test {

std::string cases_path() {
    return std::string(SOWSIM_DATA_DIR) + "/dem_verification_cases.json";
}

const nlohmann::json& verification_cases() {
    static const nlohmann::json doc = [] {
        std::ifstream in(cases_path());
        if (!in)
            throw std::runtime_error("cannot open " + cases_path());
        std::stringstream buf;
        buf << in.rdbuf();
        return nlohmann::json::parse(buf.str());
    }();
    return doc;
}

const nlohmann::json& verification_case(std::string_view name) {
    for (const auto& c : verification_cases().at("cases"))
        if (c.at("name").get<std::string>() == name)
            return c;
    throw std::runtime_error("no case named " + std::string(name) + " in " + cases_path());
}

double number(const nlohmann::json& node, std::string_view pointer) {
    const nlohmann::json* cur = &node;
    std::string_view rest = pointer;
    while (!rest.empty()) {
        const auto slash = rest.find('/');
        const std::string key(rest.substr(0, slash));
        if (!cur->contains(key))
            throw std::runtime_error("missing key '" + key + "' in " + std::string(pointer));
        cur = &cur->at(key);
        rest = slash == std::string_view::npos ? std::string_view{} : rest.substr(slash + 1);
    }
    return cur->get<double>();
}

} // namespace sowsim::test
