// The analytic level's not_modelled list is what the numbers show: every numeric scene field of
// every device is changed in the job document, the job run, and its metrics compared. A field
// whose change leaves every metric unchanged must be listed; a listed field must leave them
// unchanged. Also: the result carries both lists, the parser warns about a set field, and the
// assumptions name the knobs with the values used.
#include "sowsim/runner/runner.hpp"
#include "sowsim/scene/job.hpp"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <fstream>
#include <map>
#include <set>
#include <string>
#include <vector>

using nlohmann::json;
using namespace sowsim;

namespace {

// The device's scene with every field explicit; operating allow_beyond_limit so that fields acting
// only past a limit (spoon tilt, clearing angle) can show it.
json full_scene(const std::string& device) {
    auto spec = scene::parse_job_document(R"({"scene": {"device": ")" + device + R"("}})");
    EXPECT_TRUE(spec.ok());
    json s = json::parse(scene::scene_json(spec->scene));
    s["operating"]["allow_beyond_limit"] = true;
    return s;
}

std::string job(const json& scene) {
    json j = {{"scene", scene}, {"replicates", 1}, {"seed", 11}};
    // Enough cells that a field moving a probability by a few per cent flips some cell's count.
    j["scene"]["sample"]["spacings_per_replicate"] = 1500;
    return j.dump();
}

// The metrics of one run, or empty when the document is refused.
std::vector<double> metrics_of(const json& scene) {
    auto spec = scene::parse_job_document(job(scene));
    if (!spec.ok())
        return {};
    runner::NullControl control;
    auto out = runner::run_job(*spec, control);
    if (!out.ok())
        return {};
    std::vector<double> v;
    for (const auto& m : out->metrics)
        v.push_back(m.per_replicate.front());
    for (const auto& k : out->kinematics.values)
        if (k.name == "meter_speed_rpm")
            v.push_back(k.value);
    return v;
}

bool same(const std::vector<double>& a, const std::vector<double>& b) {
    if (a.size() != b.size())
        return false;
    for (std::size_t i = 0; i < a.size(); ++i)
        if (!(a[i] == b[i]) && !(a[i] != a[i] && b[i] != b[i])) // NaN equals NaN here
            return false;
    return true;
}

struct Leaf {
    std::string pointer; // in the document, from /scene
    json::json_pointer at;
};

// Numeric leaves of the parts a user sets (not the compensation or sample blocks, which have no
// effect with mode none, and not the cam segments, checked by mechanisms_test).
void leaves(const json& j, const std::string& path, std::vector<Leaf>& out) {
    if (j.is_object()) {
        for (const auto& [k, v] : j.items())
            if (k != "cam_segments")
                leaves(v, path + "/" + k, out);
    } else if (j.is_array()) {
        for (std::size_t i = 0; i < j.size(); ++i)
            leaves(j[i], path + "/" + std::to_string(i), out);
    } else if (j.is_number()) {
        out.push_back({path, json::json_pointer(path)});
    }
}

// Mixture class fields are listed once for every class ("/scene/seeds/mixture/*/mass_g").
std::string listed_name(const std::string& pointer) {
    const std::string pre = "/seeds/mixture/";
    if (pointer.rfind(pre, 0) == 0) {
        const auto slash = pointer.find('/', pre.size());
        const auto next = pointer.find('/', slash + 1);
        return "/scene" + pre + "*" + pointer.substr(slash, next - slash);
    }
    return "/scene" + pointer;
}

struct Finding {
    std::set<std::string> unchanged; // accepted changes, none of which moved a metric
    std::set<std::string> untested;  // every change refused
};

// Bases besides the default scene: some fields act only past a threshold (an unstable clamp, hulls
// that stop agitating, a clearing angle at the guard) or away from an optimum (xi, the arc arm,
// the brush ratio), which the default scene sits exactly on. A field is modelled when it moves a
// metric from any base.
std::vector<json> bases(const std::string& device) {
    std::vector<json> out{full_scene(device)};
    json b = out.front();
    if (device == "cell_wheel") {
        b["geometry"]["hull_height_ratio"] = 0.2; // 2h/d = 0.4 < tan 24.6 deg: no agitation
        b["geometry"]["brush_speed_ratio"] = 1.4;
        b["operating"]["seed_layer_height_mm"] = 40.0;
        out.push_back(b);
        b = out.front();
        b["geometry"]["hull_height_ratio"] = 0.35; // hulls work, off the optimum 0.43
        out.push_back(b);
    } else if (device == "finger_spoon") {
        b["clamping"]["finger_mass_kg"] = 0.12; // the finger opens at 30.5 r/min: unstable clamp
        b["operating"]["arc_arm_adjustment_mm"] = 6.0;
        out.push_back(b);
    } else if (device == "pickup_finger") {
        // The first roller just inside the clearing limit angle, where the guard top decides.
        auto spec = scene::parse_job_document(job(b));
        EXPECT_TRUE(spec.ok());
        auto k = analytic::derived_kinematics(spec->scene.analytic);
        EXPECT_TRUE(k.ok());
        for (const auto& v : k->values)
            if (v.name == "clearing_limit_angle_deg")
                b["geometry"]["clearing_release_angle_deg"] =
                    v.value - 0.3 + analytic::pickup_clearing_roller_spacing_deg;
        out.push_back(b);
    }
    return out;
}

Finding probe(const std::string& device) {
    std::map<std::string, int> moved; // per listed name: leaves that moved a metric
    std::map<std::string, int> accepted;
    for (const json& base : bases(device)) {
        const std::vector<double> ref = metrics_of(base);
        EXPECT_FALSE(ref.empty()) << device << " " << base.dump();
        std::vector<Leaf> all;
        for (const char* part : {"geometry", "operating", "fill", "release", "clamping", "seeds"})
            if (base.contains(part))
                leaves(base.at(part), std::string("/") + part, all);
        const bool one_class = base["seeds"]["mixture"].size() == 1;
        for (const Leaf& leaf : all) {
            if (leaf.pointer.find("/sd") != std::string::npos)
                continue; // spreads change the draws themselves: tested by the fill tests
            if (one_class && leaf.pointer.find("/weight") != std::string::npos)
                continue; // weights are normalised: one class has none to speak of
            const double v = base.at(leaf.at).get<double>();
            const bool integer = base.at(leaf.at).is_number_integer();
            bool any_accepted = false, any_moved = false;
            for (double factor : {1.07, 0.93, 1.15, 0.5, 1.5, 2.0}) {
                json changed = base;
                if (integer)
                    changed.at(leaf.at) = static_cast<long long>(v) + (factor > 1.0 ? 1 : -1);
                else
                    changed.at(leaf.at) = v == 0.0 ? (factor > 1.0 ? 0.1 : -0.1) : v * factor;
                const std::vector<double> got = metrics_of(changed);
                if (got.empty())
                    continue;
                any_accepted = true;
                if (!same(got, ref)) {
                    any_moved = true;
                    break;
                }
            }
            const std::string name = listed_name(leaf.pointer);
            accepted[name] += any_accepted;
            moved[name] += any_moved;
        }
    }
    Finding f;
    for (const auto& [name, n] : accepted) {
        if (n == 0)
            f.untested.insert(name);
        else if (moved[name] == 0)
            f.unchanged.insert(name);
    }
    return f;
}

std::set<std::string> listed(const std::string& device) {
    auto spec = scene::parse_job_document(R"({"scene": {"device": ")" + device + R"("}})");
    std::set<std::string> s;
    for (const auto& n : analytic::analytic_not_modelled(spec->scene.analytic))
        s.insert(n.field);
    return s;
}

std::string join(const std::set<std::string>& s) {
    std::string out;
    for (const auto& x : s)
        out += x + " ";
    return out;
}

} // namespace

TEST(NotModelled, EveryDeviceListsExactlyTheFieldsThatMoveNoMetric) {
    for (const std::string device :
         {"cell_wheel", "finger_spoon", "horizontal_disc", "pickup_finger"}) {
        const Finding f = probe(device);
        std::set<std::string> want = listed(device);
        want.erase("/scene/seeds/material"); // a string: no numeric probe
        std::set<std::string> missing, extra;
        for (const auto& x : f.unchanged)
            if (!want.count(x))
                missing.insert(x);
        for (const auto& x : want)
            if (!f.unchanged.count(x) && !f.untested.count(x))
                extra.insert(x);
        EXPECT_TRUE(missing.empty())
            << device << ": moves no metric but is not listed: " << join(missing);
        EXPECT_TRUE(extra.empty()) << device << ": listed but moves a metric: " << join(extra);
        // Every numeric field was probed with at least one accepted change, except the listed ones.
        for (const auto& x : f.untested)
            EXPECT_TRUE(want.count(x)) << device << ": no accepted change of " << x;
    }
}

TEST(NotModelled, ResultListsThemAndTheParserWarnsWhenSet) {
    json s = full_scene("cell_wheel");
    s["geometry"]["hull_distance_mm"] = 20.0;
    auto spec = scene::parse_job_document(job(s));
    ASSERT_TRUE(spec.ok());
    const auto w = std::find_if(spec->warnings.begin(), spec->warnings.end(), [](const auto& x) {
        return x.rfind("/scene/geometry/hull_distance_mm is set but not modelled", 0) == 0;
    });
    EXPECT_NE(w, spec->warnings.end());
    runner::NullControl control;
    auto out = runner::run_job(*spec, control);
    ASSERT_TRUE(out.ok());
    const json doc = json::parse(runner::result_json(*out));
    ASSERT_TRUE(doc.contains("not_modelled"));
    bool found = false;
    for (const auto& n : doc["not_modelled"])
        if (n["field"] == "/scene/geometry/hull_distance_mm") {
            found = true;
            EXPECT_TRUE(n["set_by_job"].get<bool>());
        }
    EXPECT_TRUE(found);
    // The default scene warns about nothing it does not model.
    auto plain = scene::parse_job_document(job(full_scene("cell_wheel")));
    ASSERT_TRUE(plain.ok());
    for (const auto& x : plain->warnings)
        EXPECT_EQ(x.find("not modelled"), std::string::npos) << x;
}

TEST(Assumptions, NameTheKnobsWithTheValuesUsed) {
    json s = full_scene("horizontal_disc");
    s["fill"]["entry_efficiency"] = 0.3;
    s["compensation"]["mode"] = "self";
    auto spec = scene::parse_job_document(job(s));
    ASSERT_TRUE(spec.ok());
    runner::NullControl control;
    auto out = runner::run_job(*spec, control);
    ASSERT_TRUE(out.ok());
    const json doc = json::parse(runner::result_json(*out));
    std::map<std::string, json> by_name;
    for (const auto& a : doc["assumptions"]) {
        EXPECT_FALSE(a["basis"].get<std::string>().empty()) << a.dump();
        by_name[a["name"].get<std::string>()] = a["value"];
    }
    EXPECT_EQ(by_name["/scene/fill/entry_efficiency"], 0.3);
    EXPECT_EQ(by_name["/scene/compensation/self/motor_acceleration_rad_s2"], 200.0);
    EXPECT_TRUE(by_name.count("/scene/compensation/self/boost_landing_scatter_m"));
    EXPECT_TRUE(by_name.count("/scene/release/landing_jitter_m"));
    // Each named knob is a field of the document (or a reading with a text value).
    for (const auto& [name, value] : by_name) {
        if (name.rfind("/scene/", 0) == 0) {
            EXPECT_NO_THROW(json::parse(job(s)).at(json::json_pointer(name))) << name;
        }
    }
}

// Every knob of a device's fill block (scene.schema.json) is unpublished except the study's own
// optima, so each must be named as an assumption with its value; the disc's fill-zone position
// drives the answer only under self-compensation and is an assumption exactly then. Before, the
// spoon's gap_ref_mm and the disc's fill_zone_centre_pitches drove results unnamed.
TEST(Assumptions, EveryUnpublishedFillKnobIsNamed) {
    std::ifstream in(std::string(SOWSIM_SOURCE_DIR) + "/schemas/scene.schema.json");
    const json schema = json::parse(in);
    // Published in spec/devices.md §1: the hull height optimum, the seed-layer optimum and the
    // brush speed ratio the brush share refers to.
    const std::set<std::string> published = {"xi_optimum", "layer_optimum_mm", "brush_ratio_ref"};
    auto named = [](const json& scene) {
        auto spec = scene::parse_job_document(job(scene));
        EXPECT_TRUE(spec.ok()) << (spec.ok() ? "" : spec.error().message);
        std::set<std::string> names;
        if (!spec.ok())
            return names;
        runner::NullControl control;
        auto out = runner::run_job(*spec, control);
        EXPECT_TRUE(out.ok());
        if (out.ok())
            for (const auto& a : out->assumptions)
                names.insert(a.name);
        return names;
    };
    for (const std::string_view name : k_device_names) {
        const std::string device(name);
        json s = full_scene(device);
        if (device == "horizontal_disc")
            s["compensation"] = {{"mode", "self"}};
        const std::set<std::string> names = named(s);
        const json& fill = schema.at("$defs").at(device).at("properties").at("fill");
        int knobs = 0;
        for (const auto& [field, _] : fill.at("properties").items()) {
            if (published.count(field))
                continue;
            ++knobs;
            EXPECT_TRUE(names.count("/scene/fill/" + field)) << device << " fill/" << field;
        }
        EXPECT_GE(knobs, 3) << device;
    }
    const std::string position = "/scene/geometry/fill_zone_centre_pitches";
    json self = full_scene("horizontal_disc");
    self["compensation"] = {{"mode", "self"}};
    EXPECT_TRUE(named(self).count(position));
    EXPECT_FALSE(named(full_scene("horizontal_disc")).count(position));
}
