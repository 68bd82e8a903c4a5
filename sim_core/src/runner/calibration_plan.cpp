// A calibration request -> the DEM job documents of its design points and held-back points,
// through the sweeps' own design expansion (doe::expand_design_json / apply_factors_json).
#include "sowsim/runner/calibration.hpp"

#include "sowsim/analytic/calibration.hpp"
#include "sowsim/common/random.hpp"
#include "sowsim/doe/json_api.hpp"
#include "sowsim/scene/job.hpp"

#include <nlohmann/json.hpp>

namespace sowsim::runner {
namespace {

using json = nlohmann::json;
namespace an = sowsim::analytic;

constexpr std::size_t kMaxRuns = 200;

Error field(const std::string& path, const std::string& message) {
    return Error::at(ErrorCode::invalid_value, path, message);
}

Error prefixed(Error e, const std::string& prefix) {
    for (auto& f : e.fields)
        f.path = prefix + f.path;
    if (e.fields.empty())
        e.fields.push_back({prefix, e.message});
    return e;
}

std::string value_text(const json& v) {
    if (v.is_number_float()) {
        char buf[32];
        std::snprintf(buf, sizeof buf, "%g", v.get<double>());
        return buf;
    }
    return v.dump();
}

std::string run_name(const std::string& prefix, const char* role, int point, const json& set) {
    std::string s = prefix + (role[0] == 'f' ? " fit point " : " held-back point ") +
                    std::to_string(point + 1) + " (";
    bool first = true;
    for (const auto& [k, v] : set.items()) {
        const auto slash = k.rfind('/');
        s += (first ? "" : ", ") + k.substr(slash == std::string::npos ? 0 : slash + 1) + " " +
             value_text(v);
        first = false;
    }
    s += ")";
    return s.size() > 200 ? s.substr(0, 200) : s;
}

} // namespace

Result<std::string> plan_calibration_json(std::string_view text) {
    json req = json::parse(text, nullptr, false);
    if (req.is_discarded())
        return Error{ErrorCode::invalid_json, "the calibration request is not JSON", {}};
    if (!req.is_object())
        return field("", "the calibration request must be an object");
    static const char* known[] = {"name",  "base",       "factors",   "design",
                                  "level", "replicates", "held_back", "terms"};
    for (const auto& [k, v] : req.items()) {
        bool ok = false;
        for (const char* n : known)
            ok = ok || k == n;
        if (!ok)
            return Error::at(ErrorCode::schema_violation, "/" + k, "unknown field");
    }
    if (req.contains("name") &&
        (!req["name"].is_string() || req["name"].get<std::string>().size() > 200))
        return field("/name", "must be a string of at most 200 characters");
    if (!req.contains("base") || !req["base"].is_object())
        return field("/base", "required: the job document the design varies");
    json& base = req["base"];
    if (!base.contains("scene") || !base["scene"].is_object() ||
        !base["scene"].contains("device") || !base["scene"]["device"].is_string())
        return field("/base/scene/device", "required: the device to calibrate");
    const std::string device = base["scene"]["device"].get<std::string>();
    bool has_params = false;
    if (const auto k = scene::device_from_string(device))
        has_params = !an::calibrated_fill_parameters(*k).empty();
    if (!has_params)
        return field("/base/scene/device",
                     "the " + device +
                         " has no calibrated fill parameters (the finger spoon's DEM does not "
                         "complete yet; its analytic level keeps the published-point fit)");
    if (base.contains("calibration"))
        return field("/base/calibration", "a calibration's DEM runs take no calibration");

    const std::string level = req.value("level", std::string("dem_coarse"));
    if (level != "dem_coarse" && level != "dem_fine")
        return field("/level", "must be dem_coarse or dem_fine (the DEM level fitted to)");
    req["level"] = level;
    if (!req.contains("replicates"))
        req["replicates"] = 1;
    if (!req["replicates"].is_number_integer() || req["replicates"].get<int>() < 1 ||
        req["replicates"].get<int>() > 10)
        return field("/replicates", "must be an integer from 1 to 10");
    const std::string terms = req.value("terms", std::string("linear"));
    if (terms != "linear" && terms != "constant")
        return field("/terms", "must be linear or constant");
    req["terms"] = terms;
    if (!req.contains("held_back"))
        req["held_back"] = json::array();
    if (!req["held_back"].is_array() || req["held_back"].size() > 20)
        return field("/held_back", "must be an array of at most 20 points");
    if (!req.contains("factors") || !req["factors"].is_array() || req["factors"].empty() ||
        req["factors"].size() > 6)
        return field("/factors", "required: 1 to 6 factors (name, pointer, low/high or levels)");
    if (!req.contains("design") || !req["design"].is_object())
        return field("/design", "required: a design (type full_factorial_2, ccd, ...)");
    if (req["design"].contains("replicates"))
        return field("/design/replicates",
                     "use the request's replicates (replicates of each DEM job)");

    auto expanded = doe::expand_design_json(
        json{{"factors", req["factors"]}, {"design", req["design"]}}.dump());
    if (!expanded)
        return expanded.take_error(); // its paths (/factors/..., /design/...) are the request's
    const json design = json::parse(*expanded);
    const json& runs = design["runs"];
    if (runs.size() + req["held_back"].size() > kMaxRuns)
        return field("/design", "this design has " + std::to_string(runs.size()) +
                                    " points; a calibration is limited to " +
                                    std::to_string(kMaxRuns) + " runs with its held-back points");

    // The design's pointers address the canonical document (defaults filled), as for sweeps.
    json doc_base = base;
    doc_base["fidelity"] = level;
    auto canonical = scene::parse_job_document(doc_base.dump());
    if (!canonical)
        return prefixed(canonical.take_error(), "/base");
    doc_base = json::parse(canonical->canonical_json);
    doc_base["replicates"] = req["replicates"];
    const std::uint64_t seed0 = base.value("seed", std::uint64_t{1});
    const std::string prefix = req.value("name", base.value("name", std::string("calibration")));
    const std::string short_prefix = prefix.size() > 120 ? prefix.substr(0, 120) : prefix;
    json plan_runs = json::array();
    int index = 0;
    auto add = [&](const char* role, int point, const json& set,
                   const std::string& at) -> Result<void> {
        auto doc = doe::apply_factors_json(doc_base.dump(), set.dump());
        if (!doc)
            return prefixed(doc.take_error(), at);
        json d = json::parse(*doc);
        // Each run its own seed: points are independent samples, as the likelihood assumes.
        d["seed"] = mix64(seed0 ^ mix64(static_cast<std::uint64_t>(++index))) >> 11;
        d["name"] = run_name(short_prefix, role, point, set);
        plan_runs.push_back({{"role", role}, {"point", point}, {"set", set}, {"document", d}});
        return {};
    };
    for (std::size_t i = 0; i < runs.size(); ++i)
        if (auto ok = add("fit", static_cast<int>(i), runs[i]["set"], "/base"); !ok)
            return ok.take_error();
    for (std::size_t i = 0; i < req["held_back"].size(); ++i) {
        const json& h = req["held_back"][i];
        const std::string at = "/held_back/" + std::to_string(i);
        if (!h.is_object() || h.empty())
            return field(at, "a held-back point is an object {pointer: value}");
        for (const auto& [k, v] : h.items()) {
            bool known_factor = false;
            for (const auto& f : req["factors"])
                known_factor = known_factor || f.value("pointer", std::string()) == k;
            if (!known_factor || !v.is_number())
                return field(at + "/" + k,
                             "a held-back point sets design factors (their pointers) to numbers");
        }
        if (auto ok = add("held_back", static_cast<int>(i), h, at); !ok)
            return ok.take_error();
    }
    return json{{"spec", req}, {"design", design["design"]}, {"runs", std::move(plan_runs)}}.dump();
}

} // namespace sowsim::runner
