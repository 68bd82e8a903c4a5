// Two sources of defaults must agree: the schema's "default" values (what users read and what the
// validator fills) and the analytic structs' member initialisers (the published values). Also every
// struct member must be a schema field, and the writer's output must parse back to the same scene.
#include "test_files.hpp"

#include "fields.hpp" // the module's one field list per struct (sim_core/src/scene)
#include "sowsim/scene/job.hpp"
#include "sowsim/schema/validator.hpp"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <filesystem>
#include <cstddef>
#include <utility>

using nlohmann::json;
using namespace sowsim::scene;

namespace {
Scene struct_defaults(Device device, const MaterialRecord* material) {
    Scene s;
    s.device = device;
    s.analytic.device = static_cast<sowsim::analytic::Device>(static_cast<int>(device));
    s.seed_material = material;
    return s;
}
// Leaf paths where two documents differ, for a failure message that says which default drifted.
void diff(const json& a, const json& b, const std::string& path, std::string& out) {
    if (a.is_object() && b.is_object()) {
        for (const auto& [k, v] : a.items())
            diff(v, b.contains(k) ? b.at(k) : json(), path + "/" + k, out);
        for (const auto& [k, v] : b.items())
            if (!a.contains(k))
                out += path + "/" + k + ": missing in the schema defaults\n";
    } else if (a != b) {
        out += path + ": schema " + a.dump() + ", struct " + b.dump() + "\n";
    }
}

// Members of an aggregate: the largest N for which T{x1, ..., xN} compiles, with x converting to
// any member type. A member added to a struct without a field in fields.hpp (and so without a
// schema property, which EveryStructFieldIsASchemaField and the defaults diff check) changes N.
} // namespace
// Outside the anonymous namespace: the conversion is declared only (used in unevaluated operands),
// which clang's -Wundefined-internal refuses for a type of internal linkage.
namespace aggregate_arity {
struct AnyMember {
    template <class U> operator U() const;
};
} // namespace aggregate_arity
namespace {
template <class T, std::size_t... I> constexpr bool brace_init_with(std::index_sequence<I...>) {
    return requires {
        T{(static_cast<void>(I), aggregate_arity::AnyMember{})...};
    };
}
template <class T, std::size_t N = 0> constexpr std::size_t member_count() {
    if constexpr (N > 40) {
        return N;
    } else if constexpr (!brace_init_with<T>(std::make_index_sequence<N + 1>{})) {
        return N;
    } else {
        return member_count<T, N + 1>();
    }
}
struct FieldCounter {
    std::size_t n = 0;
    template <class T> void operator()(const char*, T&) { ++n; }
};
template <class T> std::size_t mapped_fields() {
    T t{};
    FieldCounter c;
    sowsim::scene::detail::visit(c, t);
    return c.n;
}

std::string minimal_job(std::string_view device) {
    return R"({"scene": {"device": ")" + std::string(device) + R"("}})";
}
} // namespace

TEST(SceneDefaults, SchemaDefaultsEqualStructDefaults) {
    for (auto name : device_names()) {
        auto spec = parse_job_document(minimal_job(name));
        ASSERT_TRUE(spec.ok()) << name << ": " << spec.error().message;
        ASSERT_NE(spec->scene.seed_material, nullptr);
        const Scene expected = struct_defaults(spec->device, spec->scene.seed_material);
        std::string differences;
        diff(json::parse(scene_json(spec->scene)), json::parse(scene_json(expected)), "/scene",
             differences);
        EXPECT_TRUE(differences.empty())
            << name << ": schemas/scene.schema.json defaults differ from the analytic structs:\n"
            << differences;
        EXPECT_EQ(spec->fidelity_name, "analytic");
        EXPECT_EQ(spec->replicates, 3);
        EXPECT_EQ(spec->seed, 1u);
    }
}

TEST(SceneDefaults, EveryStructFieldIsASchemaField) {
    for (auto name : device_names()) {
        auto device = *device_from_string(name);
        const Scene s = struct_defaults(device, find_material("ABS"));
        auto v = sowsim::schema::embedded_validator(sowsim::schema::SchemaId::scene)
                     .validate(scene_json(s));
        EXPECT_TRUE(v.ok()) << name << ": "
                            << (v.errors.empty() ? v.json_error
                                                 : v.errors[0].path + " " + v.errors[0].message);
    }
}

TEST(SceneDefaults, WrittenSceneParsesBackToTheSameScene) {
    for (const char* ex : scene_test::k_examples) {
        auto spec = parse_job_document(scene_test::example(ex));
        ASSERT_TRUE(spec.ok()) << ex << ": " << spec.error().message;
        const std::string written = scene_json(spec->scene);
        auto again = parse_job_document(R"({"scene": )" + written + "}");
        ASSERT_TRUE(again.ok()) << ex << ": " << again.error().message;
        EXPECT_EQ(scene_json(again->scene), written) << ex;
    }
}

// Every member of the parameter structs has a JSON field (and so a schema property: the written
// scene validates with additionalProperties false, and the schema-filled defaults equal the struct
// defaults field by field). The operating structs flatten their OperatingPoint (1 member, 3
// fields).
TEST(SceneDefaults, EveryStructMemberHasAField) {
    namespace an = sowsim::analytic;
    static_assert(member_count<an::OperatingPoint>() == 3);
#define SOWSIM_EXPECT_ALL_MAPPED(T, flattened)                                                     \
    EXPECT_EQ(member_count<an::T>() + (flattened), mapped_fields<an::T>())                         \
        << #T ": a struct member has no field in sim_core/src/scene/fields.hpp / the schema"
    SOWSIM_EXPECT_ALL_MAPPED(CellWheelGeometry, 0);
    SOWSIM_EXPECT_ALL_MAPPED(CellWheelFillModel, 0);
    SOWSIM_EXPECT_ALL_MAPPED(CellWheelOperating, 2);
    SOWSIM_EXPECT_ALL_MAPPED(CamSegment, 0);
    SOWSIM_EXPECT_ALL_MAPPED(FingerSpoonGeometry, 0);
    SOWSIM_EXPECT_ALL_MAPPED(FingerSpoonOperating, 2);
    SOWSIM_EXPECT_ALL_MAPPED(ClampingParams, 0);
    SOWSIM_EXPECT_ALL_MAPPED(FingerSpoonFillModel, 0);
    SOWSIM_EXPECT_ALL_MAPPED(HorizontalDiscGeometry, 0);
    SOWSIM_EXPECT_ALL_MAPPED(HorizontalDiscOperating, 2);
    SOWSIM_EXPECT_ALL_MAPPED(HorizontalDiscFillModel, 0);
    SOWSIM_EXPECT_ALL_MAPPED(PickupFingerGeometry, 0);
    SOWSIM_EXPECT_ALL_MAPPED(PickupFingerOperating, 2);
    SOWSIM_EXPECT_ALL_MAPPED(PickupFingerFillModel, 0);
    SOWSIM_EXPECT_ALL_MAPPED(ReleaseParams, 0);
    SOWSIM_EXPECT_ALL_MAPPED(SelfCompensationParams, 0);
    SOWSIM_EXPECT_ALL_MAPPED(AuxiliaryCompensationParams, 0);
    SOWSIM_EXPECT_ALL_MAPPED(CompensationParams, 0);
    SOWSIM_EXPECT_ALL_MAPPED(SampleParams, 0);
#undef SOWSIM_EXPECT_ALL_MAPPED
}

// The two members the schema once lacked can be set from a document.
TEST(SceneDefaults, CompensationScatterAndDelayAreSettable) {
    auto spec = parse_job_document(R"({"scene": {"device": "horizontal_disc", "compensation": {
        "mode": "self", "self": {"boost_landing_scatter_m": 0.01},
        "auxiliary": {"detection_delay_intervals": 0.25}}}})");
    ASSERT_TRUE(spec.ok()) << spec.error().message;
    EXPECT_DOUBLE_EQ(spec->scene.analytic.compensation.self.boost_landing_scatter_m, 0.01);
    EXPECT_DOUBLE_EQ(spec->scene.analytic.compensation.auxiliary.detection_delay_intervals, 0.25);
    auto bad = parse_job_document(R"({"scene": {"device": "horizontal_disc", "compensation": {
        "auxiliary": {"detection_delay_intervals": -1}}}})");
    EXPECT_FALSE(bad.ok());
}

// Warnings that are meant: the published finger-spoon design (depth 13.5 mm) breaks its own rule
// 1.2 l >= L for the round large class and the smaller ones; the fill model's extra-seed term says
// the same, so the warning is true and stays. The study's self-compensation boosts to n_b = 3 n,
// above the assumed disc cells' edge-drop limit (46 r/min at 13.5 mm): also true, and worth saying.
const std::vector<std::pair<std::string, std::string>> k_meant_warnings = {
    {"horizontal_disc_maize_self", "the boost speed n_b = 3 n exceeds the edge-drop limit"},
    {"finger_spoon_maize", "clamping depth L exceeds 1.2 x the seed length"},
    // The example gives the measured seed widths the DEM levels use; the analytic level says so.
    {"finger_spoon_maize", "width_mm is set but not modelled at the analytic level"},
    {"finger_spoon", "clamping depth L exceeds 1.2 x the seed length"}};

// Every warning of `spec` is meant for `name`, and every warning meant for `name` is given.
void expect_only_meant_warnings(const std::string& name, const JobSpec& spec) {
    for (const auto& w : spec.warnings) {
        const bool meant =
            std::any_of(k_meant_warnings.begin(), k_meant_warnings.end(), [&](const auto& m) {
                return m.first == name && w.find(m.second) != std::string::npos;
            });
        EXPECT_TRUE(meant) << name << " warns: " << w;
    }
    for (const auto& meant_warning : k_meant_warnings) {
        // Named references, not a structured binding: clang before 16 cannot capture bindings.
        const auto& who = meant_warning.first;
        const auto& text = meant_warning.second;
        if (who != name)
            continue;
        EXPECT_TRUE(
            std::any_of(spec.warnings.begin(), spec.warnings.end(),
                        [&](const std::string& w) { return w.find(text) != std::string::npos; }))
            << name << " no longer warns \"" << text << "\": drop it from k_meant_warnings";
    }
}

// Examples are what users copy: every file in schemas/examples parses without warnings other than
// the meant ones.
TEST(SceneDefaults, ExamplesParseWithoutSpuriousWarnings) {
    int files = 0;
    for (const auto& entry :
         std::filesystem::directory_iterator(scene_test::source_dir() / "schemas" / "examples")) {
        if (entry.path().extension() != ".json")
            continue;
        ++files;
        const std::string ex = entry.path().stem().string();
        auto spec = parse_job_document(scene_test::read_file(entry.path()));
        ASSERT_TRUE(spec.ok()) << ex << ": " << spec.error().message;
        expect_only_meant_warnings(ex, *spec);
    }
    EXPECT_GE(files, 5);
}

// Every device's default scene (the published design) parses without warnings other than the meant
// ones; with the horizontal disc's former 12 mm cells it warned that the largest seeds do not fit.
TEST(SceneDefaults, DefaultScenesParseWithoutSpuriousWarnings) {
    for (auto name : device_names()) {
        auto spec = parse_job_document(minimal_job(name));
        ASSERT_TRUE(spec.ok()) << name << ": " << spec.error().message;
        expect_only_meant_warnings(std::string(name), *spec);
    }
}
