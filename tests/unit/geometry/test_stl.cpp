#include <gtest/gtest.h>

#include <cstring>
#include <fstream>
#include <sstream>

#include "sowsim/geometry/mesh_generators.hpp"
#include "sowsim/geometry/stl.hpp"

using namespace sowsim::geometry;

namespace {

std::string read_file(const std::string& path) {
    std::ifstream f(path, std::ios::binary);
    std::stringstream ss;
    ss << f.rdbuf();
    return ss.str();
}

CylinderMeshSpec drum_spec() {
    CylinderMeshSpec s;
    s.base_center = {0.042, 0.0, 0.042};
    s.axis_dir = Vec3::UnitY();
    s.radius_m = 0.060;
    s.length_m = 0.084;
    s.radial_ref = Vec3::UnitX();
    return s;
}

std::string message_of(std::string_view bytes) {
    auto r = parse_stl(bytes);
    return r.ok() ? std::string("<parsed>") : r.error().message;
}

void expect_contains(const std::string& text, const std::string& part) {
    EXPECT_NE(text.find(part), std::string::npos) << "'" << text << "' lacks '" << part << "'";
}

} // namespace

TEST(Stl, LiggghtsDrumHas480TrianglesMatchingTheGenerator) {
    const std::string bytes = read_file(std::string(SOWSIM_LIGGGHTS_DATA_DIR) + "/drum_5000.stl");
    ASSERT_FALSE(bytes.empty());
    auto parsed = parse_stl(bytes);
    ASSERT_TRUE(parsed.ok()) << parsed.error().message;
    const TriangleMesh& m = parsed.value();
    EXPECT_EQ(m.triangle_count(), 480u);
    EXPECT_EQ(m.vertex_count(), 242u);
    const TriangleMesh g = make_cylinder_mesh(drum_spec()).value();
    ASSERT_EQ(g.triangle_count(), 480u);
    double worst = 0.0;
    for (std::size_t t = 0; t < 480; ++t)
        for (int k = 0; k < 3; ++k)
            worst = std::max(worst, (m.corner(t, k) - g.corner(t, k)).norm());
    EXPECT_LT(worst, 1e-10) << "generator reproduces gen_drum.py triangle by triangle";
}

TEST(Stl, AsciiRoundTripIsExact) {
    const TriangleMesh g = make_cylinder_mesh(drum_spec()).value();
    const std::string text = write_stl_ascii(g, "drum");
    EXPECT_EQ(text.rfind("solid drum", 0), 0u);
    const TriangleMesh back = parse_stl(text).value();
    ASSERT_EQ(back.triangle_count(), g.triangle_count());
    EXPECT_EQ(back.triangles(), g.triangles());
    EXPECT_EQ(back.vertices(), g.vertices());
}

TEST(Stl, BinaryRoundTripToFloatPrecision) {
    const TriangleMesh g = make_box_mesh({-0.01, 0.0, 0.02}, {0.03, 0.05, 0.07}).value();
    const std::string bin = write_stl_binary(g, "solid but binary"); // header starts with "solid"
    EXPECT_EQ(bin.size(), 84u + 50u * 12u);
    auto back = parse_stl(bin);
    ASSERT_TRUE(back.ok()) << back.error().message;
    ASSERT_EQ(back->triangle_count(), 12u);
    EXPECT_EQ(back->triangles(), g.triangles());
    for (std::size_t v = 0; v < g.vertex_count(); ++v)
        EXPECT_LT((back->vertices()[v] - g.vertices()[v]).norm(), 1e-8);
}

TEST(Stl, MalformedInputsGiveClearErrors) {
    const TriangleMesh g = make_box_mesh({0, 0, 0}, {1, 1, 1}).value();
    const std::string bin = write_stl_binary(g);
    expect_contains(message_of(bin.substr(0, bin.size() - 10)), "truncated");
    expect_contains(message_of(bin.substr(0, bin.size() - 10)), "12 triangles");
    expect_contains(message_of(bin + "xx"), "trailing");
    std::string bad_nan = bin;
    const float nan = std::numeric_limits<float>::quiet_NaN();
    std::memcpy(bad_nan.data() + 84 + 50 * 3 + 12 + 4, &nan, 4);
    expect_contains(message_of(bad_nan), "triangle 3 has a non-finite");
    expect_contains(message_of(""), "empty");
    expect_contains(message_of("hello"), "neither ASCII");

    const std::string text = write_stl_ascii(g);
    const std::string half = text.substr(0, text.rfind('\n', text.size() / 2) + 1);
    expect_contains(message_of(half), "truncated");
    expect_contains(message_of(half), "at line");
    const std::string facet = "solid x\nfacet normal 0 0 1\n outer loop\n  vertex 0 0 0\n  vertex "
                              "1 0 0\n  vertex 0 1 0\n";
    expect_contains(message_of(facet + "  vertex 1 1 0\n endloop\nendfacet\nendsolid x\n"),
                    "4 vertices");
    expect_contains(
        message_of("solid x\nfacet normal 0 0 1\n outer loop\n  vertex 0 0 0\n  vertex nan 0 0\n"
                   "  vertex 0 1 0\n endloop\nendfacet\nendsolid x\n"),
        "non-finite");
    expect_contains(
        message_of("solid x\nfacet normal 0 0 1\n outer loop\n  vertex 0 0 0\n  vertex 1e 0 0\n"),
        "bad vertex coordinate at line 5");
    expect_contains(message_of("solid x\nendsolid x\n"), "no facets");
    expect_contains(
        message_of(facet + " endloop\nendfacet\nfacet normal 0 0 1\n outer loop\n  vertex 0 0 0\n"
                           "  vertex 1 0 0\n  vertex 2 0 0\n endloop\nendfacet\nendsolid x\n"),
        "triangle 1 is degenerate");
}

TEST(Stl, AsciiAcceptsSeveralSolidsAndNamesWithSpaces) {
    const std::string one =
        "solid part one\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\nvertex 1 0 0\nvertex 0 1 0\n"
        "endloop\nendfacet\nendsolid part one\n";
    const std::string two =
        "solid b\n  FACET NORMAL 0 0 1\nOUTER LOOP\nvertex 1 0 0\nvertex 1 1 0\nvertex 0 1 0\n"
        "ENDLOOP\nendfacet\nendsolid\n";
    auto r = parse_stl(one + two);
    ASSERT_TRUE(r.ok()) << r.error().message;
    EXPECT_EQ(r->triangle_count(), 2u);
    EXPECT_EQ(r->vertex_count(), 4u);
}
