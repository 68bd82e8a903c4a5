// The newcomer test: reads the one device list (SOWSIM_DEVICES, sowsim/common/devices.hpp) and
// checks that everything else that names devices agrees with it, so a device added as one row
// plus its files is complete, and a list kept by hand somewhere else fails here: every device enum
// in schemas/, the scene schema's oneOf and discriminator, one example per device that parses and
// writes back through the device's hooks, the per-device rows (scene hooks, damage threshold, the
// analytic model's calibrated fill coefficients, the analytic model in one file per device), the
// shipped calibrations named for devices, no source file in sim_core/, server/ or worker/ that
// spells out every device by hand, and a dashboard that names no device itself.
#include "device_hooks.hpp"
#include "test_files.hpp"

#include "sowsim/analytic/calibration.hpp"
#include "sowsim/analytic/kinematics.hpp"
#include "sowsim/common/devices.hpp"
#include "sowsim/scene/device_parts.hpp"
#include "sowsim/scene/job.hpp"
#include "sowsim/scene/registry.hpp"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <functional>
#include <set>

using nlohmann::json;
using namespace sowsim::scene;
namespace fs = std::filesystem;

namespace {

std::vector<std::string> registry_devices() {
    return {device_names().begin(), device_names().end()};
}

// Every "enum" array anywhere in `j` that holds at least one device name, with its JSON pointer.
void device_enums(const json& j, const std::string& at,
                  std::vector<std::pair<std::string, json>>& out) {
    const auto devices = registry_devices();
    if (j.is_object()) {
        for (const auto& [k, v] : j.items()) {
            if (k == "enum" && v.is_array() && std::any_of(v.begin(), v.end(), [&](const json& e) {
                    return e.is_string() && std::find(devices.begin(), devices.end(),
                                                      e.get<std::string>()) != devices.end();
                }))
                out.emplace_back(at + "/enum", v);
            device_enums(v, at + "/" + k, out);
        }
    } else if (j.is_array()) {
        for (std::size_t i = 0; i < j.size(); ++i)
            device_enums(j[i], at + "/" + std::to_string(i), out);
    }
}

} // namespace

TEST(DeviceList, EveryDeviceEnumInTheSchemasIsTheRegistryList) {
    int files = 0, lists = 0;
    for (const auto& entry : fs::directory_iterator(scene_test::source_dir() / "schemas")) {
        if (entry.path().extension() != ".json")
            continue;
        ++files;
        const json schema = json::parse(scene_test::read_file(entry.path()));
        std::vector<std::pair<std::string, json>> found;
        device_enums(schema, "", found);
        for (const auto& [at, values] : found) {
            ++lists;
            EXPECT_EQ(values.get<std::vector<std::string>>(), registry_devices())
                << entry.path().filename() << " " << at;
        }
    }
    EXPECT_GE(files, 5);
    // scene (device), job (calibration device), result (device), service (job list filter).
    EXPECT_GE(lists, 4);
}

TEST(DeviceList, SceneSchemaHasOneBranchPerDevice) {
    const json s = json::parse(
        scene_test::read_file(scene_test::source_dir() / "schemas" / "scene.schema.json"));
    std::set<std::string> refs;
    for (const auto& branch : s.at("oneOf"))
        refs.insert(branch.at("$ref").get<std::string>());
    std::set<std::string> expected;
    for (auto name : device_names()) {
        const std::string key(name);
        expected.insert("#/$defs/" + key);
        EXPECT_EQ(s.at("discriminator").at("mapping").at(key), "#/$defs/" + key);
        EXPECT_EQ(s.at("$defs").at(key).at("properties").at("device").at("const"), key);
    }
    EXPECT_EQ(refs, expected);
    EXPECT_EQ(s.at("discriminator").at("mapping").size(), device_names().size());
}

// Each device's read and write hooks agree: the scene written back from a parsed example parses
// to the same scene.
TEST(DeviceList, EveryDeviceHasAnExampleThatRoundTripsThroughItsHooks) {
    for (auto name : device_names()) {
        const std::string device(name);
        std::vector<fs::path> examples;
        for (const auto& entry :
             fs::directory_iterator(scene_test::source_dir() / "schemas" / "examples"))
            if (entry.path().filename().string().rfind(device + "_", 0) == 0 &&
                entry.path().extension() == ".json")
                examples.push_back(entry.path());
        ASSERT_FALSE(examples.empty()) << "no schemas/examples/" << device << "_*.json";
        for (const auto& path : examples) {
            auto first = parse_job_document(scene_test::read_file(path));
            ASSERT_TRUE(first.ok()) << path << ": " << first.error().message;
            EXPECT_EQ(to_string(first->device), device) << path;
            const std::string written = scene_json(first->scene);
            json doc = json::parse(scene_test::read_file(path));
            doc["scene"] = json::parse(written);
            auto second = parse_job_document(doc.dump());
            ASSERT_TRUE(second.ok()) << path << ": " << second.error().message;
            EXPECT_EQ(scene_json(second->scene), written) << path;
        }
    }
}

// The parts reached through the list are the device's own, as its scene document shows them.
TEST(DeviceList, SeedsAndReleaseAreTheDevicesOwn) {
    int seen = 0;
    for (const char* example : scene_test::k_examples) {
        auto parsed = parse_job_document(scene_test::example(example));
        ASSERT_TRUE(parsed.ok()) << example;
        const Scene& scene = parsed->scene;
        const json written = json::parse(scene_json(scene));
        EXPECT_EQ(seed_population(scene).classes.size(), written.at("seeds").at("mixture").size())
            << example;
        EXPECT_DOUBLE_EQ(release_params(scene).drop_height_m,
                         written.at("release").at("drop_height_m").get<double>())
            << example;
        ++seen;
    }
    EXPECT_EQ(seen, 5);
}

TEST(DeviceList, EveryDeviceHasItsHooks) {
    for (auto name : device_names()) {
        const auto device = device_from_string(name);
        ASSERT_TRUE(device.has_value());
        const detail::DeviceHooks& hooks = detail::device_hooks(*device);
        EXPECT_NE(hooks.read, nullptr) << name;
        EXPECT_NE(hooks.write, nullptr) << name;
        EXPECT_NE(hooks.check, nullptr) << name;
        EXPECT_TRUE(std::isfinite(hooks.default_damage_threshold_n) &&
                    hooks.default_damage_threshold_n > 0.0)
            << name << ": damage threshold " << hooks.default_damage_threshold_n;
    }
}

// The analytic level's rows: each device's published default scene passes its checks and yields
// derived kinematics, and each fill coefficient a calibration may fit is a field of the device's
// fill block in the scene schema, read and written where the parser puts it.
TEST(DeviceList, EveryDeviceHasItsAnalyticModel) {
    namespace an = sowsim::analytic;
    const json schema = json::parse(
        scene_test::read_file(scene_test::source_dir() / "schemas" / "scene.schema.json"));
    int calibrated = 0;
    for (sowsim::Device device : sowsim::k_all_devices) {
        const std::string name(sowsim::device_name(device));
        EXPECT_EQ(device_from_string(name), device);
        const an::DeviceScene scene = an::default_scene(device);
        EXPECT_EQ(scene.device, device);
        const auto errors = an::check_scene(scene);
        EXPECT_TRUE(errors.empty()) << name << ": " << (errors.empty() ? "" : errors[0].path);
        auto kin = an::derived_kinematics(scene);
        ASSERT_TRUE(kin.ok()) << name << ": " << kin.error().message;
        EXPECT_GT(kin->meter_speed_rpm, 0.0) << name;
        const json& fill = schema.at("$defs").at(name).at("properties").at("fill");
        for (const std::string& p : an::calibrated_fill_parameters(device)) {
            ++calibrated;
            EXPECT_TRUE(fill.at("properties").contains(p)) << name << " fill has no " << p;
            auto value = an::fill_parameter(scene, p);
            ASSERT_TRUE(value.ok()) << name << " " << p;
            an::DeviceScene moved = scene;
            ASSERT_TRUE(an::set_fill_parameter(moved, p, 2.0 * *value + 1.0).ok()) << name << p;
            EXPECT_EQ(an::fill_parameter(moved, p).value(), 2.0 * *value + 1.0) << name << p;
        }
        EXPECT_FALSE(an::fill_parameter(scene, "no_such_coefficient").ok()) << name;
    }
    EXPECT_GE(calibrated, 7); // disc 2, cell wheel 2, pickup 3
}

// Each device's analytic model is one file, sim_core/src/analytic/device_<id>.cpp (fill,
// derived kinematics, semantic checks, not-modelled list and assumptions; device_model.hpp
// declares them per row): its parameter struct, the list's third column, is named there and in
// no other source of the module, so nothing per device drifts back into the generic files.
TEST(DeviceList, EachDevicesAnalyticModelIsOneFile) {
    struct Row {
        std::string name, params;
    };
    const std::vector<Row> rows = {
#define SOWSIM_TEST_ROW(id, name, params) {name, #params},
        SOWSIM_DEVICES(SOWSIM_TEST_ROW)
#undef SOWSIM_TEST_ROW
    };
    const fs::path dir = scene_test::source_dir() / "sim_core" / "src" / "analytic";
    for (const Row& row : rows) {
        const fs::path own = dir / ("device_" + row.name + ".cpp");
        ASSERT_TRUE(fs::exists(own)) << own.filename() << " missing";
        const std::string text = scene_test::read_file(own);
        for (const std::string part :
             {"make_fill(const ", "device_kinematics(KinematicsBuilder& b, const ",
              "check_device(Checker& c, const ", "device_assumptions(Assumptions& a, const "})
            EXPECT_NE(text.find(part + row.params + "&"), std::string::npos)
                << own.filename() << " has no " << part << row.params;
        for (const auto& entry : fs::directory_iterator(dir)) {
            if (entry.path() == own || !entry.is_regular_file())
                continue;
            EXPECT_EQ(scene_test::read_file(entry.path()).find(row.params), std::string::npos)
                << entry.path().filename() << " has a part of " << row.name << "'s model";
        }
    }
}

// The shipped calibrations (schemas/calibrations/<device>.json, embedded by the runner's build)
// are found by their file names: each must name a device of the list.
TEST(DeviceList, ShippedCalibrationsAreNamedForDevices) {
    int files = 0;
    for (const auto& entry :
         fs::directory_iterator(scene_test::source_dir() / "schemas" / "calibrations")) {
        if (entry.path().extension() != ".json")
            continue;
        ++files;
        const std::string stem = entry.path().stem().string();
        EXPECT_TRUE(device_from_string(stem).has_value())
            << entry.path().filename() << " names no device";
        const json cal = json::parse(scene_test::read_file(entry.path()));
        if (cal.contains("device")) {
            EXPECT_EQ(cal.at("device").get<std::string>(), stem) << entry.path().filename();
        }
    }
    EXPECT_GE(files, 1);
}

// A switch or list over every device written by hand is the second list this test exists to
// prevent: outside the list itself, no library, server or worker source names them all (as enum
// values or as quoted wire names); per-device code goes in the device's own file or row.
TEST(DeviceList, NoSourceSpellsOutEveryDevice) {
    int files = 0;
    const fs::path root = scene_test::source_dir();
    for (const char* dir : {"sim_core", "server", "worker"}) {
        for (const auto& entry : fs::recursive_directory_iterator(root / dir)) {
            const auto ext = entry.path().extension();
            if (!entry.is_regular_file() ||
                (ext != ".cpp" && ext != ".hpp" && ext != ".txt" && ext != ".cmake"))
                continue;
            if (entry.path().filename() == "devices.hpp")
                continue; // the list
            ++files;
            const std::string text = scene_test::read_file(entry.path());
            std::size_t as_enum = 0, as_name = 0;
            for (auto name : device_names()) {
                std::string e = "Device::";
                e += name;
                std::string q(1, '"');
                q += name;
                q += '"';
                as_enum += text.find(e) != std::string::npos ? 1 : 0;
                as_name += text.find(q) != std::string::npos ? 1 : 0;
            }
            EXPECT_LT(as_enum, device_names().size())
                << fs::relative(entry.path(), root) << " names every device as an enum value";
            EXPECT_LT(as_name, device_names().size())
                << fs::relative(entry.path(), root) << " names every device's wire name";
        }
    }
    EXPECT_GE(files, 100);
}

// The dashboard reads the device names from the scene schema (Api.devices in api.js); a literal
// list in a page would miss the next device.
TEST(DeviceList, TheDashboardNamesNoDeviceItself) {
    int files = 0;
    for (const auto& entry : fs::directory_iterator(scene_test::source_dir() / "web_static")) {
        if (entry.path().extension() != ".js" && entry.path().extension() != ".html")
            continue;
        ++files;
        const std::string text = scene_test::read_file(entry.path());
        for (auto name : device_names()) {
            // Appended piecewise: "\"" + std::string(name) trips g++ 12's false -Wrestrict.
            std::string quoted(1, '"');
            quoted += name;
            quoted += '"';
            EXPECT_EQ(text.find(quoted), std::string::npos)
                << entry.path().filename() << " names " << name;
        }
    }
    EXPECT_GE(files, 3);
}
