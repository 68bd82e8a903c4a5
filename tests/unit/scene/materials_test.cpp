// The material table in code is a copy of tests/data/materials.json: same names, kinds and values.
#include "test_files.hpp"

#include "sowsim/scene/materials.hpp"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <cmath>

using nlohmann::json;
using namespace sowsim::scene;

namespace {
void expect_same(const json& row, const char* key, double value, const std::string& name) {
    const json* v = row.contains(key) ? &row.at(key) : nullptr;
    if (!v || v->is_null())
        EXPECT_TRUE(std::isnan(value)) << name << " " << key;
    else
        EXPECT_DOUBLE_EQ(value, v->get<double>()) << name << " " << key;
}
} // namespace

TEST(Materials, TableEqualsTheDataFile) {
    const json data = json::parse(
        scene_test::read_file(std::filesystem::path(SOWSIM_DATA_DIR) / "materials.json"));
    const auto& rows = data.at("materials");
    ASSERT_EQ(rows.size(), materials().size());
    for (const auto& row : rows) {
        const std::string name = row.at("name");
        const MaterialRecord* m = find_material(name);
        ASSERT_NE(m, nullptr) << name;
        EXPECT_EQ(m->kind == MaterialKind::seed ? "seed" : "wall",
                  row.at("kind").get<std::string>());
        expect_same(row, "density", m->density_kg_m3, name);
        expect_same(row, "shear_modulus", m->shear_modulus_pa, name);
        expect_same(row, "poisson", m->poisson, name);
        expect_same(row, "thousand_seed_mass_g", m->thousand_seed_mass_g, name);
        const json dims = row.value("dims_mm", json());
        const json none = json::object();
        const json& d = dims.is_object() ? dims : none;
        expect_same(d, "l", m->length_mm, name);
        expect_same(d, "w", m->width_mm, name);
        expect_same(d, "t", m->thickness_mm, name);
    }
    EXPECT_EQ(find_material("ginseng"), nullptr); // exact names only
}
