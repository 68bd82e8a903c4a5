// Every key a calibration document carries is described by schemas/calibration.schema.json
// ($defs/calibration), down to the leaves: the shipped calibrations are walked beside the schema
// and each object key must meet a schema entry (a property, or the additionalProperties of a map
// keyed by JSON pointers) that has a description. A node that refers to another schema file
// (the request's base job document: job.schema.json) is that file's to describe. The shipped
// documents must also still validate against $defs/calibration, so the descriptions are
// annotations only.
#include "sowsim/runner/calibration.hpp"
#include "sowsim/schema/validator.hpp"

#include <nlohmann/json.hpp>

#include <gtest/gtest.h>

#include <string>
#include <vector>

using json = nlohmann::json;

namespace {

const json& calibration_schema() {
    static const json s =
        json::parse(sowsim::schema::embedded_schema_text(sowsim::schema::SchemaId::calibration));
    return s;
}

class KeyWalker {
public:
    std::vector<std::string> undescribed;

    void walk(const json& doc, const json& node, const std::string& path) {
        const json* target = &node;
        if (auto ref = node.find("$ref"); ref != node.end()) {
            const std::string r = ref->get<std::string>();
            if (r.empty() || r[0] != '#')
                return; // another schema file describes it
            target = &calibration_schema().at(json::json_pointer(r.substr(1)));
        }
        // The stored request follows this file's root schema (its description says so).
        if (path == "/provenance/request")
            target = &calibration_schema();
        if (doc.is_object()) {
            for (const auto& [key, value] : doc.items()) {
                const std::string at = path + "/" + key;
                const json* child = nullptr;
                if (auto p = target->find("properties"); p != target->end() && p->contains(key))
                    child = &(*p)[key];
                else if (auto a = target->find("additionalProperties");
                         a != target->end() && a->is_object())
                    child = &*a;
                if (!child) {
                    undescribed.push_back(at + ": no schema entry");
                    continue;
                }
                if (!child->contains("description"))
                    undescribed.push_back(at + ": no description");
                walk(value, *child, at);
            }
        } else if (doc.is_array()) {
            const auto items = target->find("items");
            for (std::size_t i = 0; i < doc.size(); ++i) {
                if (items != target->end())
                    walk(doc[i], *items, path + "[" + std::to_string(i) + "]");
                else if (doc[i].is_structured())
                    undescribed.push_back(path + "[" + std::to_string(i) + "]: no items schema");
            }
        }
    }
};

std::vector<std::string> undescribed_keys(const json& doc) {
    KeyWalker w;
    w.walk(doc, calibration_schema().at("/$defs/calibration"_json_pointer), "");
    return w.undescribed;
}

json shipped(const std::string& device) {
    const auto text = sowsim::runner::shipped_calibration(device);
    return text.empty() ? json() : json::parse(text);
}

std::string joined(const std::vector<std::string>& v) {
    std::string s;
    for (const auto& x : v)
        s += "\n  " + x;
    return s;
}

} // namespace

TEST(CalibrationSchema, EveryKeyOfTheShippedCalibrationsIsDescribed) {
    for (const char* device : {"horizontal_disc", "pickup_finger"}) {
        const json doc = shipped(device);
        ASSERT_TRUE(doc.is_object()) << device << " ships no calibration";
        const auto missing = undescribed_keys(doc);
        EXPECT_TRUE(missing.empty()) << device << ":" << joined(missing);
    }
}

// The walker finds what it must: a key the schema does not name, one nested in a design point,
// and one under the held-back rates.
TEST(CalibrationSchema, WalkerReportsUndescribedKeys) {
    json doc = shipped("horizontal_disc");
    ASSERT_TRUE(doc.is_object());
    doc["an_unnamed_key"] = 1;
    doc["fit"]["points"][0]["dem"]["an_unnamed_rate"] = {{"value", 0.0}};
    doc["held_back"][0]["analytic_at_population"]["an_unnamed_pct"] = 0.0;
    const auto missing = undescribed_keys(doc);
    ASSERT_EQ(missing.size(), 3u) << joined(missing);
    EXPECT_EQ(missing[0], "/an_unnamed_key: no schema entry");
    EXPECT_EQ(missing[1], "/fit/points[0]/dem/an_unnamed_rate: no schema entry");
    EXPECT_EQ(missing[2], "/held_back[0]/analytic_at_population/an_unnamed_pct: no schema entry");
}

TEST(CalibrationSchema, ShippedCalibrationsStillValidate) {
    std::vector<std::pair<std::string, std::string_view>> others;
#define SOWSIM_OTHER(id, file)                                                                     \
    others.emplace_back(file, sowsim::schema::embedded_schema_text(sowsim::schema::SchemaId::id));
    SOWSIM_SCHEMA_FILES(SOWSIM_OTHER)
#undef SOWSIM_OTHER
    auto v = sowsim::schema::Validator::compile(
        R"({"$ref": "calibration.schema.json#/$defs/calibration"})", others);
    ASSERT_TRUE(v.ok()) << v.error().message;
    for (const char* device : {"horizontal_disc", "pickup_finger"}) {
        const auto text = sowsim::runner::shipped_calibration(device);
        const auto r = v->validate(text);
        std::string errors;
        for (const auto& e : r.errors)
            errors += "\n  " + e.path + ": " + e.message;
        EXPECT_TRUE(r.ok()) << device << errors;
    }
}
