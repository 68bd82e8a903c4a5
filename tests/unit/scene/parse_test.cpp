// parse_job_document on the examples and on structurally bad input (schema level).
#include "test_files.hpp"

#include "sowsim/scene/job.hpp"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

using nlohmann::json;
using sowsim::ErrorCode;
using namespace sowsim::scene;
namespace an = sowsim::analytic;

TEST(ParseJob, AllExamplesParse) {
    for (const char* ex : scene_test::k_examples) {
        auto spec = parse_job_document(scene_test::example(ex));
        ASSERT_TRUE(spec.ok()) << ex << ": " << spec.error().message;
        EXPECT_EQ(spec->fidelity, Fidelity::analytic);
        EXPECT_FALSE(spec->canonical_json.empty());
        // The canonical document is compact JSON with the defaults filled in.
        const json c = json::parse(spec->canonical_json);
        EXPECT_EQ(c.dump(), spec->canonical_json);
        EXPECT_TRUE(c.at("scene").contains("fill"));
        EXPECT_TRUE(c.at("scene").contains("sample"));
    }
}

TEST(ParseJob, CellWheelExampleMapsOntoTheParams) {
    auto spec = parse_job_document(scene_test::example("cell_wheel_ginseng"));
    ASSERT_TRUE(spec.ok());
    EXPECT_EQ(spec->device, Device::cell_wheel);
    EXPECT_EQ(spec->device_name, "cell_wheel");
    EXPECT_EQ(spec->seed, 20260101u);
    EXPECT_EQ(spec->replicates, 3);
    EXPECT_EQ(spec->tags, (std::vector<std::string>{"example", "ginseng", "calibration"}));
    const auto& p = spec->scene.analytic.cell_wheel;
    EXPECT_EQ(spec->scene.analytic.device, an::Device::cell_wheel);
    EXPECT_DOUBLE_EQ(*p.operating.point.meter_speed_rpm, 29.75);
    EXPECT_DOUBLE_EQ(*p.operating.point.spacing_m, 0.04);
    EXPECT_FALSE(p.operating.point.planter_speed_kmh.has_value());
    EXPECT_DOUBLE_EQ(p.operating.seed_layer_height_mm, 53.92);
    EXPECT_EQ(p.geometry.cells_per_row, 20);
    EXPECT_DOUBLE_EQ(*p.geometry.opening_override_mm, 8.1);
    EXPECT_EQ(spec->scene.analytic.sample.spacings_per_replicate, 100);
    EXPECT_EQ(spec->scene.analytic.compensation.mode, an::CompensationMode::none);
    ASSERT_EQ(p.seeds.classes.size(), 1u);
    EXPECT_DOUBLE_EQ(p.seeds.classes[0].length_mm.mean, 5.8);
    EXPECT_EQ(spec->scene.seed_material->name, "ginseng seed (stratified, 'Da Ma Ya' type)");
}

TEST(ParseJob, MixturesCompensationAndOverrides) {
    auto fs = parse_job_document(scene_test::example("finger_spoon_maize"));
    ASSERT_TRUE(fs.ok());
    const auto& classes = fs->scene.analytic.finger_spoon.seeds.classes;
    ASSERT_EQ(classes.size(), 4u);
    EXPECT_DOUBLE_EQ(classes[0].length_mm.mean, 12.35); // flat large, devices.md §2
    EXPECT_DOUBLE_EQ(classes[3].thickness_mm.sd, 0.78); // round small
    EXPECT_DOUBLE_EQ(fs->scene.analytic.finger_spoon.operating.arc_arm_adjustment_mm, 12.0);
    EXPECT_EQ(fs->scene.analytic.finger_spoon.geometry.cam_segments.size(), 5u);

    auto self = parse_job_document(scene_test::example("horizontal_disc_maize_self"));
    ASSERT_TRUE(self.ok());
    EXPECT_EQ(self->scene.analytic.compensation.mode, an::CompensationMode::self);
    EXPECT_EQ(self->scene.analytic.compensation.induced_misses, 100);
    auto aux = parse_job_document(scene_test::example("horizontal_disc_maize_auxiliary"));
    ASSERT_TRUE(aux.ok());
    EXPECT_EQ(aux->scene.analytic.compensation.mode, an::CompensationMode::auxiliary);
    EXPECT_EQ(aux->scene.analytic.compensation.auxiliary.solve_for, an::AuxSolveFor::response_time);

    // A preset's size can be overridden; the rest of the preset stays.
    auto custom = parse_job_document(R"({"scene": {"device": "finger_spoon", "seeds": {"mixture": [
        {"class": "maize_round_large", "weight": 2, "length_mm": {"mean": 11.5, "sd": 0.5}},
        {"class": "custom", "length_mm": {"mean": 9}, "width_mm": {"mean": 8},
         "thickness_mm": {"mean": 4.5}, "mass_g": {"mean": 0.3}}]}}})");
    ASSERT_TRUE(custom.ok()) << custom.error().message;
    const auto& c2 = custom->scene.analytic.finger_spoon.seeds.classes;
    ASSERT_EQ(c2.size(), 2u);
    EXPECT_DOUBLE_EQ(c2[0].weight, 2.0);
    EXPECT_DOUBLE_EQ(c2[0].length_mm.mean, 11.5);
    EXPECT_DOUBLE_EQ(c2[0].width_mm.mean, 10.45);
    EXPECT_DOUBLE_EQ(c2[1].thickness_mm.mean, 4.5);
    EXPECT_DOUBLE_EQ(c2[1].thickness_mm.sd, 0.0);
}

namespace {
sowsim::Error expect_error(const std::string& doc, ErrorCode code) {
    auto r = parse_job_document(doc);
    EXPECT_FALSE(r.ok()) << doc;
    if (r.ok())
        return {};
    EXPECT_EQ(r.error().code, code) << doc << " -> " << r.error().message;
    return r.error();
}
} // namespace

TEST(ParseJob, StructuralErrorsNameTheField) {
    auto e = expect_error(R"({"scene": {"device": "cell_wheel", "geometry": {"foo": 1}}})",
                          ErrorCode::schema_violation);
    ASSERT_EQ(e.fields.size(), 1u);
    EXPECT_EQ(e.fields[0].path, "/scene/geometry/foo");
    EXPECT_EQ(e.fields[0].message, "unknown field 'foo'");

    e = expect_error(R"({"scene": {"device": "horizontal_disc",
                         "operating": {"planter_speed_kmh": -3, "spacing_m": 0.2}}})",
                     ErrorCode::schema_violation);
    ASSERT_EQ(e.fields.size(), 1u);
    EXPECT_EQ(e.fields[0].path, "/scene/operating/planter_speed_kmh");
    EXPECT_EQ(e.fields[0].message, "must be > 0 (got -3)");

    e = expect_error(R"({"scene": {"device": "pickup_finger",
                         "operating": {"planter_speed_kmh": "fast", "spacing_m": 0.2}}})",
                     ErrorCode::schema_violation);
    ASSERT_EQ(e.fields.size(), 1u);
    EXPECT_EQ(e.fields[0].message, "expected number or null, got string");

    e = expect_error(R"({"scene": {"device": "drum"}})", ErrorCode::schema_violation);
    ASSERT_EQ(e.fields.size(), 1u);
    EXPECT_EQ(e.fields[0].path, "/scene/device");

    e = expect_error(R"({"fidelity": "dem-coarse", "scene": {"device": "cell_wheel"}})",
                     ErrorCode::schema_violation);
    ASSERT_EQ(e.fields.size(), 1u);
    EXPECT_EQ(e.fields[0].path, "/fidelity");
    EXPECT_EQ(e.fields[0].message,
              R"(must be one of "analytic", "dem_coarse", "dem_fine" (got "dem-coarse"))");

    e = expect_error(R"({"replicates": 0})", ErrorCode::schema_violation);
    ASSERT_EQ(e.fields.size(), 2u); // replicates >= 1 and scene missing
    EXPECT_EQ(e.fields[0].path, "/scene");
    EXPECT_EQ(e.fields[1].path, "/replicates");

    e = expect_error(R"({"seed": 18446744073709551616, "scene": {"device": "cell_wheel"}})",
                     ErrorCode::schema_violation);
    ASSERT_EQ(e.fields.size(), 1u);
    EXPECT_EQ(e.fields[0].path, "/seed");
    expect_error(R"({"scene": )", ErrorCode::invalid_json);
    expect_error(R"({"scene": {"device": "cell_wheel"}, "debug": {"sleep_s": 121}})",
                 ErrorCode::schema_violation);
}

TEST(ParseJob, JobFieldsAreRead) {
    auto spec = parse_job_document(R"({"name": "n", "seed": 18446744073709551615,
        "replicates": 7, "priority": -5, "debug": {"sleep_s": 2.5},
        "scene": {"device": "pickup_finger"}})");
    ASSERT_TRUE(spec.ok()) << spec.error().message;
    EXPECT_EQ(spec->name, "n");
    EXPECT_EQ(spec->seed, 18446744073709551615u);
    EXPECT_EQ(spec->replicates, 7);
    EXPECT_EQ(spec->priority, -5);
    EXPECT_DOUBLE_EQ(spec->debug_sleep_s, 2.5);
    EXPECT_EQ(spec->device, Device::pickup_finger);
}

TEST(ParseJob, AnEmptyNameIsANameAndNoNameIsNone) {
    // The server stores the name the validator read (null when absent), so "" and no name must
    // stay apart here.
    auto named = parse_job_document(R"({"name": "", "scene": {"device": "cell_wheel"}})");
    ASSERT_TRUE(named.ok()) << named.error().message;
    ASSERT_TRUE(named->name.has_value());
    EXPECT_EQ(*named->name, "");
    auto unnamed = parse_job_document(R"({"scene": {"device": "cell_wheel"}})");
    ASSERT_TRUE(unnamed.ok()) << unnamed.error().message;
    EXPECT_FALSE(unnamed->name.has_value());
}

TEST(ParseJob, CanonicalDocumentIsAFixedPoint) {
    // The server stores canonical_json and the worker parses it again: it must mean the same job
    // and canonicalise to itself (idempotency keys compare canonical bodies).
    for (const char* ex : scene_test::k_examples) {
        auto first = parse_job_document(scene_test::example(ex));
        ASSERT_TRUE(first.ok());
        auto second = parse_job_document(first->canonical_json);
        ASSERT_TRUE(second.ok()) << ex << ": " << second.error().message;
        EXPECT_EQ(second->canonical_json, first->canonical_json) << ex;
        EXPECT_EQ(scene_json(second->scene), scene_json(first->scene)) << ex;
    }
    // Key order and whitespace do not matter.
    auto a = parse_job_document(R"({"seed": 5, "scene": {"device": "cell_wheel"}})");
    auto b = parse_job_document("{\"scene\":{\"device\":\"cell_wheel\"},\n \"seed\":5}");
    ASSERT_TRUE(a.ok() && b.ok());
    EXPECT_EQ(a->canonical_json, b->canonical_json);
}

TEST(ParseJob, DemBlockOverridesTheLevelAndIsRefusedAtTheAnalyticLevel) {
    json doc = json::parse(scene_test::example("horizontal_disc_maize_self"));
    doc["fidelity"] = "dem_coarse";
    doc["dem"] = {
        {"time_step_fraction", 0.1}, {"spheres_per_seed", 4}, {"snapshot_every_steps", 500}};
    auto spec = parse_job_document(doc.dump());
    ASSERT_TRUE(spec.ok()) << spec.error().message;
    EXPECT_DOUBLE_EQ(*spec->dem.time_step_fraction, 0.1);
    EXPECT_EQ(*spec->dem.spheres_per_seed, 4);
    EXPECT_EQ(*spec->dem.snapshot_every_steps, 500);
    EXPECT_FALSE(spec->dem.shear_modulus_scale.has_value());

    doc["dem"]["shear_modulus_scale"] = 0.0;
    auto too_soft = parse_job_document(doc.dump());
    ASSERT_FALSE(too_soft.ok());
    EXPECT_EQ(too_soft.error().code, ErrorCode::schema_violation);
    EXPECT_NE(too_soft.error().message.find("/dem/shear_modulus_scale"), std::string::npos)
        << too_soft.error().message;

    doc["dem"] = {{"time_step_fraction", 0.1}};
    doc["fidelity"] = "analytic";
    auto analytic = parse_job_document(doc.dump());
    ASSERT_FALSE(analytic.ok());
    EXPECT_EQ(analytic.error().code, ErrorCode::invalid_value);
    ASSERT_EQ(analytic.error().fields.size(), 1u);
    EXPECT_EQ(analytic.error().fields[0].path, "/dem");
}
