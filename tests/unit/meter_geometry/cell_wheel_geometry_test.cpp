// The ginseng cell wheel's DEM geometry (sim_core/src/meters/cell_wheel_geometry.cpp): every
// geometry field of the scene reaches the built meshes, motions or pockets in the expected
// direction; the closed forms (A1, B1, hull sphere radius, D_n) match devices.md §1; the wheel is
// a closed, outward-oriented, genus-0 mesh without degenerate triangles; the STL export reads
// back; the checks that refuse unbuildable geometry name their field; and a seed-sized sphere
// dropped over a cell of the stationary wheel comes to rest in that pocket (dem::Simulation).
#include "sowsim/analytic/scene.hpp"
#include "sowsim/dem/simulation.hpp"
#include "sowsim/geometry/stl.hpp"
#include "sowsim/meters/impact_speed.hpp"
#include "sowsim/meters/meter_geometry.hpp"
#include "sowsim/meters/seed_shapes.hpp"
#include "sowsim/scene/job.hpp"
#include "sowsim/scene/materials.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <functional>
#include <map>
#include <numbers>
#include <set>
#include <string>
#include <utility>

namespace sowsim::meters {
namespace {

constexpr double pi = std::numbers::pi;
constexpr double mm = 1e-3;
const char* const ginseng = "ginseng seed (stratified, 'Da Ma Ya' type)";

using Edit = std::function<void(analytic::CellWheelParams&)>;

scene::Scene make_scene(const Edit& edit = {}) {
    scene::Scene s;
    s.device = scene::Device::cell_wheel;
    s.analytic = analytic::default_scene(analytic::Device::cell_wheel);
    s.seed_material = scene::find_material(ginseng);
    if (edit)
        edit(s.analytic.cell_wheel);
    return s;
}

MeterGeometry build(const Edit& edit = {}) {
    auto g = build_cell_wheel_geometry(make_scene(edit));
    EXPECT_TRUE(g.ok()) << (g.ok() ? "" : g.error().message);
    if (!g.ok())
        return {};
    return std::move(g).value();
}

double dim(const MeterGeometry& g, const std::string& name) {
    for (const auto& [n, v] : g.dimensions)
        if (n == name)
            return v;
    ADD_FAILURE() << "no dimension " << name;
    return std::nan("");
}

const MeterPart& part(const MeterGeometry& g, const std::string& name) {
    for (const MeterPart& p : g.parts)
        if (p.name == name)
            return p;
    ADD_FAILURE() << "no part " << name;
    return g.parts.front();
}

// Depth of the storage floor as built (lowered below C for the one-sphere seed).
double floor_depth(const MeterGeometry& g) {
    return dim(g, "cell_floor_depth_mm") * mm;
}
// What the largest seed's volume-equivalent sphere (means + 2 sd: 6.5 x 5.8 x 3.6 mm) is thicker
// than the seed: the one-sphere level lowers the floor by this much.
const double sphere_excess_mm = std::cbrt(6.5 * 5.8 * 3.6) - 3.6;

// The brush envelope's tufts (brush_01, brush_02, ...), in order across the axle.
std::vector<const MeterPart*> brush_tufts(const MeterGeometry& g) {
    std::vector<const MeterPart*> out;
    for (const MeterPart& p : g.parts)
        if (p.name.rfind("brush_", 0) == 0)
            out.push_back(&p);
    return out;
}

double radius_xz(const Vec3& p) {
    return std::hypot(p.x(), p.z());
}

// Vertices of the wheel within `range` of a pocket centre.
std::vector<Vec3> near_pocket(const MeterGeometry& g, const Pocket& pk, double range) {
    std::vector<Vec3> out;
    for (const Vec3& v : part(g, "wheel").mesh.vertices())
        if ((v - pk.centre_m).norm() < range)
            out.push_back(v);
    return out;
}

// Rim coordinates of a wheel vertex relative to a pocket: (u along the motion, y from the row
// centre, depth below the rim).
struct Rim {
    double u, y, depth;
};
Rim rim_coords(const MeterGeometry& g, const Pocket& pk, const Vec3& v) {
    const double R = dim(g, "wheel_radius_mm") * mm;
    const double phi_p = std::atan2(pk.centre_m.x(), pk.centre_m.z());
    double da = std::atan2(v.x(), v.z()) - phi_p;
    while (da > pi)
        da -= 2 * pi;
    while (da < -pi)
        da += 2 * pi;
    return {R * da, v.y() - pk.centre_m.y(), R - radius_xz(v)};
}

// Floor vertices of a pocket: at depth C (the fan centre and the outline).
std::vector<Rim> floor_of(const MeterGeometry& g, const Pocket& pk, double depth) {
    std::vector<Rim> out;
    for (const Vec3& v : near_pocket(g, pk, 0.006)) {
        const Rim r = rim_coords(g, pk, v);
        if (std::abs(r.depth - depth) < 1e-9)
            out.push_back(r);
    }
    return out;
}

// Ramp triangles of the cell bands: normals tilted between 10 and 80 deg from the radial.
int ramp_triangles(const MeterGeometry& g, double cell_half_length) {
    const auto& mesh = part(g, "wheel").mesh;
    int n = 0;
    for (std::size_t t = 0; t < mesh.triangle_count(); ++t) {
        const Vec3 c = (mesh.corner(t, 0) + mesh.corner(t, 1) + mesh.corner(t, 2)) / 3.0;
        if (std::abs(c.y()) > cell_half_length + 0.5 * mm)
            continue;
        const Vec3 radial = Vec3(c.x(), 0.0, c.z()).normalized();
        const double ang = std::acos(std::clamp(mesh.normals()[t].dot(radial), -1.0, 1.0));
        if (ang > 10.0 * pi / 180 && ang < 80.0 * pi / 180)
            ++n;
    }
    return n;
}

double max_radius(const MeterGeometry& g) {
    double r = 0;
    for (const Vec3& v : part(g, "wheel").mesh.vertices())
        r = std::max(r, radius_xz(v));
    return r;
}

double signed_volume(const geometry::TriangleMesh& m) {
    double v = 0;
    for (std::size_t t = 0; t < m.triangle_count(); ++t)
        v += m.corner(t, 0).dot(m.corner(t, 1).cross(m.corner(t, 2))) / 6.0;
    return v;
}

bool same_vertices(const MeterGeometry& a, const MeterGeometry& b) {
    if (a.parts.size() != b.parts.size() || a.pockets.size() != b.pockets.size())
        return false;
    for (std::size_t i = 0; i < a.parts.size(); ++i)
        if (a.parts[i].mesh.vertices() != b.parts[i].mesh.vertices())
            return false;
    for (std::size_t i = 0; i < a.pockets.size(); ++i)
        if (a.pockets[i].centre_m != b.pockets[i].centre_m)
            return false;
    return true;
}

void expect_error(const Edit& edit, const std::string& path) {
    auto g = build_cell_wheel_geometry(make_scene(edit));
    ASSERT_FALSE(g.ok()) << "expected a refusal naming " << path;
    EXPECT_EQ(g.error().code, ErrorCode::invalid_value);
    ASSERT_FALSE(g.error().fields.empty());
    EXPECT_EQ(g.error().fields.front().path, path) << g.error().message;
}

// The bristle tips slide along a bent bristle's tip path: unit, in the brush's plane, 45 deg off
// the radius, in towards the axle and back against the brush's turn; at full opening they have
// drawn back radially by more than their reach past the envelope plus the tuft's full opening.
TEST(CellWheelGeometry, BristleTipsBendBackAndIn) {
    const MeterGeometry g = build();
    int n = 0;
    for (const MeterPart& p : g.parts) {
        if (p.name.rfind("bristle_tips_", 0) != 0)
            continue;
        ++n;
        ASSERT_TRUE(p.spring.has_value());
        EXPECT_FALSE(p.spring->direction_in_world);
        const Vec3 d = p.spring->direction;
        EXPECT_NEAR(d.norm(), 1.0, 1e-12);
        EXPECT_NEAR(d.y(), 0.0, 1e-12);
        // the bar centre's velocity under the brush's turn (about +y) gives the turn direction,
        // and the outward radius from the axle is turn x y
        const geometry::Aabb b = p.mesh.bounds();
        const Vec3 c = 0.5 * (b.lo + b.hi);
        EXPECT_GT(p.motion.angular_velocity(0.0).y(), 0.0);
        const Vec3 turn = p.motion.velocity_at(0.0, c).normalized();
        const Vec3 radial_out = turn.cross(Vec3::UnitY()).normalized();
        EXPECT_NEAR(d.dot(-radial_out), std::cos(pi / 4), 1e-9) << p.name;
        EXPECT_NEAR(d.dot(-turn), std::sin(pi / 4), 1e-9) << p.name;
        // in by more than the tip's reach past the envelope plus the tuft's full opening
        EXPECT_GT(p.spring->max_opening_m * std::cos(pi / 4),
                  (dim(g, "brush_tip_radius_mm") - dim(g, "brush_contact_radius_mm") +
                   dim(g, "brush_max_opening_mm")) *
                      mm);
    }
    EXPECT_EQ(n, 41);
    EXPECT_NEAR(dim(g, "brush_tip_bend_deg"), 45.0, 1e-12);
}

// The regions where a falling seed is removed hold no part, not the outlet and no point of the
// guard circle (fully open, with its lip) or the brush, and lie below the brush and the hopper.
TEST(CellWheelGeometry, DiscardRegionsAreClearOfEveryPart) {
    const MeterGeometry g = build();
    ASSERT_FALSE(g.discard_regions.empty());
    const double R = dim(g, "wheel_radius_mm") * mm;
    const double r_guard = R + (dim(g, "guard_gap_mm") + dim(g, "guard_max_opening_mm")) * mm;
    for (const dem::Box& box : g.discard_regions) {
        ASSERT_TRUE(box.valid());
        for (const MeterPart& p : g.parts)
            for (const Vec3& v : p.mesh.vertices())
                EXPECT_FALSE(box.contains(v)) << p.name;
        // the outlet and the discard boxes do not meet
        EXPECT_TRUE(box.max.x() < g.outlet.min.x() || box.min.x() > g.outlet.max.x());
        // every point of the box is outside the wheel rim; over the cell band outside the guard
        const double x_near = box.min.x() > 0.0 ? box.min.x() : -box.max.x();
        const double z_near = (box.min.z() <= 0.0 && box.max.z() >= 0.0)
                                  ? 0.0
                                  : std::min(std::fabs(box.min.z()), std::fabs(box.max.z()));
        const double r_min = std::hypot(x_near, z_near);
        EXPECT_GE(r_min, R - 1e-12);
        if (box.min.y() < 4.6 * mm && box.max.y() > -4.6 * mm) {
            EXPECT_GT(r_min, r_guard);
        }
        EXPECT_LT(box.max.z(), dim(g, "hopper_top_mm") * mm);
    }
}

// The time step's impact speed: the cells carry their seeds down, so the longest free fall onto
// a part is not to the lowest cell (2R + layer: 2.06 m/s at the example's layer) but an inserted
// seed's onto the floor of an empty cell under the insertion box (the example's 53.92 mm layer)
// or, under a 30 mm layer, that of a seed leaving the rim past the brush from a hull top down to
// the axle's height. Both are measured here on the meshes, not on the layout's figures.
TEST(CellWheelGeometry, ImpactSpeedIsTheLongestFallOntoAPartNotToTheLowestCell) {
    for (const double layer_mm : {53.92, 30.0}) {
        const MeterGeometry g = build(
            [&](analytic::CellWheelParams& p) { p.operating.seed_layer_height_mm = layer_mm; });
        const MeterPart& wheel = part(g, "wheel");
        const double R = dim(g, "wheel_radius_mm") * mm;
        const double half_row = 0.5 * dim(g, "row_width_mm") * mm;
        // the cell floors' circle: the rim's vertices nearest the axle (the side faces' centres
        // aside); the hull tops' circle: the farthest
        double r_floor = 1e30, r_top = 0.0;
        for (const Vec3& v : wheel.mesh.vertices()) {
            const double r = std::hypot(v.x(), v.z());
            if (std::fabs(v.y()) < half_row && r > 0.8 * R)
                r_floor = std::min(r_floor, r);
            r_top = std::max(r_top, r);
        }
        ASSERT_LT(r_floor, R - 1.0 * mm);
        ASSERT_GT(r_top, R + 1.0 * mm) << "hull tops";
        const double x_edge =
            std::max(std::fabs(g.seed_source.min.x()), std::fabs(g.seed_source.max.x()));
        const double fall_insert =
            g.seed_source.max.z() - std::sqrt(r_floor * r_floor - x_edge * x_edge);
        const double fall_side = (r_top + 0.5 * dim(g, "largest_seed_sphere_mm") * mm) *
                                 std::cos(0.5 * dim(g, "fill_angle_deg") * pi / 180.0);
        const ImpactSpeed speed = highest_impact_speed(g);
        EXPECT_NEAR(speed.free_fall_m, std::max(fall_insert, fall_side), 0.05 * mm) << layer_mm;
        if (layer_mm > 50.0)
            EXPECT_GT(fall_insert, fall_side + 5.0 * mm) << "the insertion fall binds";
        else
            EXPECT_GT(fall_side, fall_insert + 5.0 * mm) << "the fall past the brush binds";
        EXPECT_NEAR(speed.speed_m_s,
                    std::sqrt(2.0 * 9.81 * speed.free_fall_m) + speed.rotor_tip_m_s, 1e-12);
        // the old rule, the box top to the lowest cell, charged more than a wheel radius on top
        double lowest_pocket = 1e30;
        for (const Pocket& pk : g.pockets)
            lowest_pocket = std::min(lowest_pocket, -std::hypot(pk.centre_m.x(), pk.centre_m.z()));
        EXPECT_LT(speed.free_fall_m, g.seed_source.max.z() - lowest_pocket - R);
        EXPECT_FALSE(g.highest_free_fall_basis.empty());
    }
}

TEST(CellWheelGeometry, DefaultsGiveTheStudysClosedForms) {
    const MeterGeometry g = build();
    // wheel, the brush in 12 tufts (52 mm / 4.7 mm seed width, rounded up), hopper and the guard
    // plate in 10 sprung segments of 14.6 deg (30 .. 176 deg).
    // Over the cell band, 41 rows of bristle tips (2 pi 40 mm / 6.2 mm).
    ASSERT_EQ(g.parts.size(), 24u + 41u);
    EXPECT_NEAR(dim(g, "guard_segments"), 10.0, 0.0);
    EXPECT_NEAR(dim(g, "brush_tufts"), 12.0, 0.0);
    EXPECT_NEAR(dim(g, "brush_tuft_width_mm"), 52.0 / 12, 1e-12);
    const double theta = 35.0 * pi / 180;
    const double a1 = 3.8 / std::tan(theta) - 3.1; // devices.md: A1 = C/tan(theta) - B/2 (2.3)
    EXPECT_NEAR(dim(g, "guide_slot_length_mm"), a1, 1e-9);
    EXPECT_NEAR(a1, 2.33, 0.01);
    EXPECT_NEAR(dim(g, "guide_slot_length_closed_form_mm"), a1, 1e-9);
    EXPECT_NEAR(dim(g, "storage_depth_mm"), 3.8 - a1 * std::tan(theta), 1e-9); // 2.2
    EXPECT_NEAR(dim(g, "cell_opening_mm"), 6.2 + a1, 1e-9);                    // 8.5
    const double h = 0.43 * 3.2;
    EXPECT_NEAR(dim(g, "hull_height_mm"), h, 1e-12);
    const double r = dim(g, "hull_sphere_radius_mm");
    EXPECT_NEAR(r * r, (r - h) * (r - h) + 3.2 * 3.2 / 4, 1e-9); // r^2 = (r - h)^2 + d^2/4
    // seeds_to_keep: layer volume x 0.6 / (43.24 mg / 972 kg/m3).
    const double v_seed = 43.24e-6 / 972.0 / 1e-9;
    EXPECT_NEAR(dim(g, "seed_volume_mm3"), v_seed, 1e-9);
    EXPECT_EQ(g.seeds_to_keep, std::lround(0.6 * dim(g, "layer_volume_mm3") / v_seed));
    EXPECT_GT(g.seeds_to_keep, 100);
    // The layer cross-section is bounded by the 53.92 mm layer height over the 60 deg opening.
    // One row: the side plates stand just outside the hull bands (14.5 + 1.6 + 1 mm).
    EXPECT_NEAR(dim(g, "hopper_width_mm"), 2 * (14.5 + 1.6 + 1.0), 1e-9);
    const double area = dim(g, "layer_volume_mm3") / dim(g, "hopper_width_mm");
    EXPECT_GT(area, 0.6 * 53.92 * 41.0);
    EXPECT_LT(area, (53.92 + 60.0 - 52.0) * 60.0);

    EXPECT_EQ(part(g, "wheel").role, PartRole::rotor);
    // The brush turns and gives way along the wheel radius through its axle, fixed in the
    // world: the contact point stays at the fill end however far the brush has turned.
    const auto tufts = brush_tufts(g);
    ASSERT_EQ(tufts.size(), 12u);
    double y_covered = -0.5 * 52 * mm;
    for (const MeterPart* t : tufts) {
        // side by side across the wheel, each on its own spring: 0.1 N + 10 N/m, 1 g, 0.1 N s/m
        EXPECT_NEAR(t->mesh.bounds().lo.y(), y_covered, 1e-9) << t->name;
        y_covered = t->mesh.bounds().hi.y();
        ASSERT_TRUE(t->spring.has_value()) << t->name;
        EXPECT_NEAR(t->spring->preload_n, 0.1, 1e-12);
        EXPECT_NEAR(t->spring->stiffness_n_m, 10.0, 1e-12);
        EXPECT_NEAR(t->spring->mass_kg, 0.001, 1e-15);
        EXPECT_NEAR(t->spring->damping_n_s_m, 0.1, 1e-12);
        EXPECT_NEAR(t->motion.angular_velocity(0).y(), tufts[0]->motion.angular_velocity(0).y(),
                    0.0);
    }
    EXPECT_NEAR(y_covered, 0.5 * 52 * mm, 1e-9);
    for (const MeterPart* tuft : tufts) {
        const MeterPart& b = *tuft;
        EXPECT_EQ(b.role, PartRole::sprung);
        ASSERT_TRUE(b.spring.has_value());
        EXPECT_TRUE(b.spring->direction_in_world);
        const Vec3 radial(std::sin(pi / 6), 0, std::cos(pi / 6)); // fill end, 60 deg opening
        EXPECT_NEAR(b.spring->direction.dot(radial), 1.0, 1e-12);
        EXPECT_GT(b.spring->preload_n, 0.0);
        EXPECT_GT(b.spring->stiffness_n_m, 0.0);
        EXPECT_GT(b.spring->damping_n_s_m, 0.0);
        // it opens as far as the tallest thing a cell or a hull carries (a seed on a hull)
        EXPECT_NEAR(b.spring->max_opening_m,
                    (std::max(0.43 * 3.2,
                              dim(g, "largest_seed_sphere_mm") - dim(g, "cell_floor_depth_mm")) +
                     dim(g, "largest_seed_sphere_mm") + 0.3 + 1.0 - dim(g, "rim_clearance_mm")) *
                        mm,
                    1e-12);
        EXPECT_GT(b.motion.angular_velocity(0).y(), 0.0);
        EXPECT_NEAR(dim(g, "brush_preload_n"), b.spring->preload_n, 0.0);
        EXPECT_NEAR(dim(g, "brush_stiffness_n_m"), b.spring->stiffness_n_m, 0.0);
    }
    EXPECT_EQ(part(g, "hopper").role, PartRole::stationary);
    for (const MeterPart& p : g.parts)
        if (p.name.rfind("guard_", 0) == 0) {
            EXPECT_EQ(p.role, PartRole::sprung) << p.name;
            ASSERT_TRUE(p.spring.has_value()) << p.name;
            EXPECT_GT(p.spring->preload_n, 0.0);
            // Radial at the segment's middle: it lifts away from the rim.
            const Vec3 mid = 0.5 * (p.mesh.bounds().lo + p.mesh.bounds().hi);
            EXPECT_GT(p.spring->direction.dot(Vec3(mid.x(), 0, mid.z()).normalized()), 0.95)
                << p.name;
            // Over the cell band only.
            EXPECT_LT(p.mesh.bounds().hi.y(), 0.5 * 7.2 * mm + 1.01 * mm) << p.name;
        }
    EXPECT_EQ(part(g, "wheel").material, "ABS (cell wheel, brush bristles)");
    EXPECT_EQ(part(g, "brush_01").material, "ABS (cell wheel, brush bristles)");
    EXPECT_EQ(part(g, "hopper").material, "stainless steel (meter housing)");
    for (const MeterPart& p : g.parts)
        EXPECT_NE(scene::find_material(p.material), nullptr) << p.material;
    EXPECT_FALSE(g.left_out.empty());
    // 29.75 r/min.
    EXPECT_NEAR(g.rotor.omega_rad_s, 29.75 * 2 * pi / 60, 1e-12);
    EXPECT_NEAR(part(g, "wheel").motion.angular_velocity(0.3).y(), g.rotor.omega_rad_s, 1e-12);
    std::printf("cell wheel defaults: triangles wheel %.0f (pocket %.0f, hull %.0f, rim %.0f, "
                "sides), brush %.0f, hopper %.0f, guard %.0f, total %.0f; seeds_to_keep %d\n",
                dim(g, "triangles_wheel"), dim(g, "pocket_triangles"), dim(g, "hull_triangles"),
                dim(g, "rim_triangles"), dim(g, "triangles_brush"), dim(g, "triangles_hopper"),
                dim(g, "triangles_guard"), dim(g, "triangles_total"), g.seeds_to_keep);
}

// The seed as the level models it lies below the rim in its cell, as the study's rule H_max < C
// has the real seed: a multi-sphere clump keeps the flat shape (3.6 mm thick at most) and sits
// on the 3.8 mm floor; the one-sphere seed is the volume-equivalent sphere (5.14 mm for the
// largest), so its floor is lowered by the 1.54 mm the sphere is thicker, the opening and the
// slot unchanged. The brush and the guard then close to the 0.5 mm minimum over the rim web.
// A cell shallower than the seed is thick keeps them up by the excess + 0.3 mm.
TEST(CellWheelGeometry, TheLevelsSeedSitsBelowTheRimAndTheBrushClosesOverTheWeb) {
    const MeterGeometry g1 = build();
    auto clump = build_cell_wheel_geometry(make_scene(), GeometryOptions{8});
    ASSERT_TRUE(clump.ok()) << clump.error().message;
    const MeterGeometry& g8 = clump.value();
    const double sphere = std::cbrt(6.5 * 5.8 * 3.6);
    EXPECT_NEAR(dim(g1, "seated_seed_height_mm"), sphere, 1e-9);
    EXPECT_NEAR(dim(g8, "seated_seed_height_mm"), 3.6, 1e-9);
    EXPECT_NEAR(dim(g8, "largest_seed_thickness_mm"), 3.6, 1e-9);
    EXPECT_NEAR(dim(g1, "cell_floor_depth_mm"), 3.8 + sphere - 3.6, 1e-9);
    EXPECT_NEAR(dim(g8, "cell_floor_depth_mm"), 3.8, 1e-12);
    for (const MeterGeometry* g : {&g1, &g8}) {
        EXPECT_NEAR(dim(*g, "rim_clearance_mm"), 0.5, 1e-12);
        EXPECT_NEAR(dim(*g, "guard_gap_mm"), 0.5, 1e-12);
        // the slot and the opening are the scene's
        EXPECT_NEAR(dim(*g, "cell_opening_mm"), 6.2 + 3.8 / std::tan(35 * pi / 180) - 3.1, 1e-9);
        EXPECT_NEAR(dim(*g, "storage_depth_mm"),
                    3.8 - (3.8 / std::tan(35 * pi / 180) - 3.1) * std::tan(35 * pi / 180), 1e-9);
    }
    EXPECT_LT(signed_volume(part(g1, "wheel").mesh), signed_volume(part(g8, "wheel").mesh));
    for (const int spheres : {1, 8}) {
        auto shallow = build_cell_wheel_geometry(
            make_scene([](auto& p) { p.geometry.cell_depth_mm = 3.0; }), GeometryOptions{spheres});
        ASSERT_TRUE(shallow.ok()) << shallow.error().message;
        EXPECT_NEAR(dim(shallow.value(), "rim_clearance_mm"), 3.6 - 3.0 + 0.3, 1e-9) << spheres;
    }
    bool lowered = false, flat = false;
    for (const std::string& a : g1.assumptions)
        lowered |= a.find("storage floor 5.34 mm deep instead of 3.8 mm") != std::string::npos;
    for (const std::string& a : g8.assumptions) {
        flat |= a.find("lying flat, its thickness 3.6 mm") != std::string::npos;
        EXPECT_EQ(a.find("storage floor"), std::string::npos) << a;
    }
    EXPECT_TRUE(lowered && flat) << "the floor and the clearance state their basis";
}

TEST(CellWheelGeometry, WheelIsClosedOutwardGenusZeroWithoutDegenerateTriangles) {
    for (const double slot : {35.0, 90.0}) {
        for (const double xi : {0.43, 0.0}) {
            const MeterGeometry g = build([&](auto& p) {
                p.geometry.guide_slot_angle_deg = slot;
                p.geometry.hull_height_ratio = xi;
            });
            const auto& m = part(g, "wheel").mesh;
            std::map<geometry::EdgeKind, int> kinds;
            std::set<std::pair<std::uint32_t, std::uint32_t>> edges;
            double worst = 1.0;
            for (std::size_t t = 0; t < m.triangle_count(); ++t) {
                for (int k = 0; k < 3; ++k) {
                    ++kinds[m.edge_kinds()[t][k]];
                    auto a = m.triangles()[t][k], b = m.triangles()[t][(k + 1) % 3];
                    edges.insert({std::min(a, b), std::max(a, b)});
                }
                const Vec3 e1 = m.corner(t, 1) - m.corner(t, 0),
                           e2 = m.corner(t, 2) - m.corner(t, 0);
                const double longest = std::max({e1.norm(), e2.norm(), (e2 - e1).norm()});
                worst = std::min(worst, e1.cross(e2).norm() / (longest * longest));
            }
            EXPECT_EQ(kinds[geometry::EdgeKind::boundary], 0) << "slot " << slot << " xi " << xi;
            EXPECT_EQ(kinds[geometry::EdgeKind::non_manifold], 0);
            EXPECT_EQ(edges.size() * 2, m.triangle_count() * 3);
            // Euler characteristic of a sphere: the pockets are dents, the hulls bumps.
            EXPECT_EQ(long(m.vertex_count()) - long(edges.size()) + long(m.triangle_count()), 2);
            EXPECT_GT(worst, 1e-4) << "a near-degenerate triangle";
            // Outward orientation: the enclosed volume is positive, close to the cylinder's.
            const double R = 0.06, W = dim(g, "wheel_width_mm") * mm;
            const double v = signed_volume(m);
            EXPECT_GT(v, 0.98 * pi * R * R * W);
            EXPECT_LT(v, 1.001 * pi * R * R * W);
            EXPECT_EQ(ramp_triangles(g, 3.6 * mm) > 0, slot < 90.0);
        }
    }
}

TEST(CellWheelGeometry, PocketsSitInTheCellsInPassingOrder) {
    const MeterGeometry g = build([](auto& p) { p.geometry.rows = 2; });
    ASSERT_EQ(g.pockets.size(), 40u);
    const double R = 0.06, C = 3.8 * mm, T = 3.0 * mm;
    const double Cf = floor_depth(g);
    EXPECT_NEAR(Cf, C + sphere_excess_mm * mm, 1e-12);
    const auto& wheel = part(g, "wheel");
    for (const Pocket& pk : g.pockets) {
        EXPECT_EQ(pk.index, pk.row * 20 + (pk.index % 20));
        EXPECT_EQ(pk.part, 0);
        EXPECT_NEAR(radius_xz(pk.centre_m), R - Cf + 0.5 * T, 1e-12);
        EXPECT_NEAR(pk.centre_m.y(), (pk.row - 0.5) * 52 * mm, 1e-12);
        EXPECT_NEAR(pk.capture_radius_m, 0.5 * dim(g, "cell_opening_mm") * mm, 1e-15);
        // Pocket k reaches the release angle k-th: half a pitch before it at t = 0.
        const int k = pk.index % 20;
        double expect = g.release_rad - (k + 0.5) * 2 * pi / 20;
        expect = std::fmod(expect + 4 * pi, 2 * pi);
        EXPECT_NEAR(pk.phase0_rad, expect, 1e-12);
        // The phase is the angle of the centre about +y from the reference direction.
        const Vec3 ref = g.rotor.angle_reference_dir;
        const Vec3 side = g.rotor.dir.cross(ref);
        const Vec3 c(pk.centre_m.x(), 0, pk.centre_m.z());
        double a = std::atan2(c.dot(side), c.dot(ref));
        a = std::fmod(a + 2 * pi, 2 * pi);
        EXPECT_NEAR(a, pk.phase0_rad, 1e-12);
        // It moves with the wheel: at t the angle is phase0 + omega t.
        const double t = 0.37;
        const Vec3 ct = wheel.motion.pose(t).apply(pk.centre_m);
        double at = std::atan2(Vec3(ct.x(), 0, ct.z()).dot(side), Vec3(ct.x(), 0, ct.z()).dot(ref));
        double want = std::fmod(pk.phase0_rad + g.rotor.omega_rad_s * t, 2 * pi);
        EXPECT_NEAR(std::fmod(at + 2 * pi, 2 * pi), want, 1e-9);
        // A floor outline surrounds it: 32 outline points + the fan centre at the floor depth;
        // the slot's ramp ends at depth C at the cell's two ends across the axle.
        EXPECT_EQ(floor_of(g, pk, Cf).size(), 33u);
        EXPECT_EQ(floor_of(g, pk, C).size(), 2u);
    }
    // Zones in the order a pocket meets them; the drop point is the wheel bottom.
    EXPECT_EQ(g.fill_start_rad, 0.0);
    EXPECT_NEAR(g.fill_end_rad, 60 * pi / 180, 1e-12);
    EXPECT_GT(g.readout_rad, g.fill_end_rad);
    EXPECT_LT(g.readout_rad, g.release_rad);
    EXPECT_NEAR(g.release_rad, pi + 30 * pi / 180, 1e-12);
    EXPECT_NEAR(g.drop_point_m.z(), -R, 1e-12);
    EXPECT_LT(g.outlet.max.z(), -R);
    EXPECT_TRUE(g.outlet.contains(g.drop_point_m - Vec3(0, 0, 5 * mm)));
    // The insertion box fills the hopper from just above the hull tops to 2 mm over the counted
    // layer, inside the hopper opening.
    EXPECT_NEAR(g.seed_source.min.z(), R + 0.43 * 3.2 * mm + 0.5 * mm, 1e-12);
    EXPECT_NEAR(g.seed_source.max.z(), g.seed_region.max.z() + 2 * mm, 1e-12);
    EXPECT_NEAR(g.seed_region.max.z(), R + 53.92 * mm, 1e-12);
    EXPECT_GT(g.seed_source.min.x(), -R * std::sin(pi / 6));
    const auto hb = part(g, "hopper").mesh.bounds();
    EXPECT_LT(g.seed_source.max.z(), hb.hi.z());
    for (const MeterPart& p : g.parts) {
        const auto b = p.mesh.bounds();
        EXPECT_TRUE(g.domain.contains(b.lo) && g.domain.contains(b.hi)) << p.name;
    }
}

TEST(CellWheelGeometry, EveryGeometryFieldChangesTheBuiltGeometry) {
    const MeterGeometry base = build();
    const double R = 0.06;
    const Pocket& p0 = base.pockets[0];

    // wheel_diameter_mm: bigger wheel, rim and pockets further out.
    {
        const MeterGeometry g = build([](auto& p) { p.geometry.wheel_diameter_mm = 140; });
        EXPECT_NEAR(max_radius(g), 0.07 + 0.43 * 3.2 * mm, 1e-9);
        EXPECT_NEAR(max_radius(base), R + 0.43 * 3.2 * mm, 1e-9);
        EXPECT_GT(radius_xz(g.pockets[0].centre_m), radius_xz(p0.centre_m) + 9.9 * mm);
    }
    // cells_per_row: more pockets, one pitch apart.
    {
        const MeterGeometry g = build([](auto& p) { p.geometry.cells_per_row = 24; });
        ASSERT_EQ(g.pockets.size(), 24u);
        EXPECT_NEAR(std::fmod(g.pockets[0].phase0_rad - g.pockets[1].phase0_rad + 2 * pi, 2 * pi),
                    2 * pi / 24, 1e-12);
        EXPECT_GT(part(g, "wheel").mesh.triangle_count(),
                  part(base, "wheel").mesh.triangle_count());
    }
    // rows: side by side, the wheel twice as wide.
    {
        const MeterGeometry g = build([](auto& p) { p.geometry.rows = 2; });
        EXPECT_EQ(g.pockets.size(), 40u);
        const auto b = part(g, "wheel").mesh.bounds();
        EXPECT_NEAR(b.hi.y() - b.lo.y(), 2 * 52 * mm, 1e-12);
        EXPECT_GT(g.seeds_to_keep, 1.9 * base.seeds_to_keep);
    }
    // cell_length_mm (A along the axle), cell_width_mm (B along the rim), cell_depth_mm (C).
    auto extents = [&](const MeterGeometry& g, double depth) {
        double umin = 1, umax = -1, ymax = 0;
        for (const Rim& r : floor_of(g, g.pockets[0], depth)) {
            umin = std::min(umin, r.u);
            umax = std::max(umax, r.u);
            ymax = std::max(ymax, std::abs(r.y));
        }
        return std::array<double, 3>{umin, umax, ymax};
    };
    {
        const double Cf = floor_depth(base);
        const auto e = extents(base, Cf);
        EXPECT_NEAR(e[0], -3.1 * mm, 1e-9);
        EXPECT_NEAR(e[1], 3.1 * mm, 1e-9);
        EXPECT_NEAR(e[2], 3.6 * mm, 1e-9);
        const MeterGeometry gl = build([](auto& p) { p.geometry.cell_length_mm = 8.0; });
        EXPECT_NEAR(extents(gl, Cf)[2], 4.0 * mm, 1e-9);
        const MeterGeometry gw = build([](auto& p) { p.geometry.cell_width_mm = 5.8; });
        EXPECT_NEAR(extents(gw, Cf)[0], -2.9 * mm, 1e-9);
        const MeterGeometry gd = build([](auto& p) { p.geometry.cell_depth_mm = 4.2; });
        EXPECT_TRUE(floor_of(gd, gd.pockets[0], Cf).empty());
        EXPECT_EQ(floor_of(gd, gd.pockets[0], (4.2 + sphere_excess_mm) * mm).size(),
                  33u); // floor further from the rim
        EXPECT_LT(radius_xz(gd.pockets[0].centre_m), radius_xz(p0.centre_m));
        EXPECT_LT(signed_volume(part(gd, "wheel").mesh), signed_volume(part(base, "wheel").mesh));
    }
    // guide_slot_angle_deg: flatter slot, longer; 90 = no slot faces.
    auto slot_end = [&](const MeterGeometry& g) { // furthest ramp vertex ahead of the cell
        const auto& mesh = part(g, "wheel").mesh;
        double u = -1;
        for (std::size_t t = 0; t < mesh.triangle_count(); ++t) {
            const Vec3 c = (mesh.corner(t, 0) + mesh.corner(t, 1) + mesh.corner(t, 2)) / 3.0;
            if ((c - g.pockets[0].centre_m).norm() > 0.012)
                continue;
            const double ang = std::acos(
                std::clamp(mesh.normals()[t].dot(Vec3(c.x(), 0.0, c.z()).normalized()), -1.0, 1.0));
            if (ang < 10.0 * pi / 180 || ang > 80.0 * pi / 180)
                continue;
            // a ramp triangle reaches below the rim (a rim sliver between the pocket's outline
            // and the band's lines can lean 10 deg off radial across its 7 mm: not the ramp)
            double deepest = 0.0, far = -1.0;
            for (int k = 0; k < 3; ++k) {
                const Rim rc = rim_coords(g, g.pockets[0], mesh.corner(t, k));
                deepest = std::max(deepest, rc.depth);
                far = std::max(far, rc.u);
            }
            if (deepest > 0.1 * mm)
                u = std::max(u, far);
        }
        return u;
    };
    {
        EXPECT_NEAR(slot_end(base), 3.8 * mm / std::tan(35 * pi / 180), 1e-9);
        const MeterGeometry g25 = build([](auto& p) { p.geometry.guide_slot_angle_deg = 25; });
        EXPECT_NEAR(slot_end(g25), 3.8 * mm / std::tan(25 * pi / 180), 1e-9);
        const MeterGeometry g45 = build([](auto& p) { p.geometry.guide_slot_angle_deg = 45; });
        EXPECT_NEAR(slot_end(g45), 3.8 * mm, 1e-9);
        EXPECT_NEAR(dim(g45, "cell_opening_mm"), 3.1 + 3.8, 1e-9);
        const MeterGeometry g90 = build([](auto& p) { p.geometry.guide_slot_angle_deg = 90; });
        EXPECT_EQ(ramp_triangles(g90, 3.6 * mm), 0);
        EXPECT_EQ(ramp_triangles(base, 3.6 * mm), 20 * 32); // 16 ramp quads per cell
        EXPECT_EQ(slot_end(g90), -1);
        EXPECT_NEAR(dim(g90, "cell_opening_mm"), 6.2, 1e-12); // the opening is the ellipse
        EXPECT_LT(dim(g90, "pocket_triangles"), dim(base, "pocket_triangles"));
    }
    // hull_base_diameter_mm, hull_height_ratio, hull_distance_mm: the caps.
    auto apexes = [&](const MeterGeometry& g) {
        std::vector<Vec3> out;
        const double top = max_radius(g);
        for (const Vec3& v : part(g, "wheel").mesh.vertices())
            if (top > R + 1e-9 && std::abs(radius_xz(v) - top) < 1e-12)
                out.push_back(v);
        return out;
    };
    {
        ASSERT_EQ(apexes(base).size(), 20u);
        int plus = 0;
        for (const Vec3& a : apexes(base)) {
            EXPECT_NEAR(std::abs(a.y()), 14.5 * mm, 1e-12);
            plus += a.y() > 0;
        }
        EXPECT_EQ(plus, 10); // alternating sides
        const MeterGeometry gd = build([](auto& p) { p.geometry.hull_base_diameter_mm = 4.0; });
        EXPECT_NEAR(max_radius(gd), R + 0.43 * 4.0 * mm, 1e-9);
        EXPECT_GT(dim(gd, "hull_sphere_radius_mm"), dim(base, "hull_sphere_radius_mm"));
        const MeterGeometry gx = build([](auto& p) { p.geometry.hull_height_ratio = 0.3; });
        EXPECT_NEAR(max_radius(gx), R + 0.3 * 3.2 * mm, 1e-9);
        const MeterGeometry g0 = build([](auto& p) { p.geometry.hull_height_ratio = 0.0; });
        EXPECT_LT(max_radius(g0), R + 1e-9);
        EXPECT_EQ(dim(g0, "hulls"), 0.0);
        const MeterGeometry gs = build([](auto& p) { p.geometry.hull_distance_mm = 20.0; });
        for (const Vec3& a : apexes(gs))
            EXPECT_NEAR(std::abs(a.y()), 20.0 * mm, 1e-12);
        EXPECT_EQ(apexes(gs).size(), 20u);
    }
    // brush_diameter_mm: a bigger brush, further out, read out later; brush_speed_ratio: faster.
    {
        auto brush_radius = [&](const MeterGeometry& g) {
            const Vec3 a(std::sin(pi / 6), 0, std::cos(pi / 6));
            const double dist = dim(g, "brush_axis_distance_mm") * mm;
            double r = 0;
            for (const MeterPart* t : brush_tufts(g))
                for (const Vec3& v : t->mesh.vertices())
                    r = std::max(r, std::hypot(v.x() - dist * a.x(), v.z() - dist * a.z()));
            return r;
        };
        // The envelope (40 - 2.5 cut) stands the clearance above the rim when closed.
        EXPECT_NEAR(brush_radius(base), 37.5 * mm, 1e-9);
        double lowest = 1e9;
        for (const MeterPart* t : brush_tufts(base))
            for (const Vec3& v : t->mesh.vertices())
                lowest = std::min(lowest, std::hypot(v.x(), v.z()));
        EXPECT_NEAR(lowest, (60 + dim(base, "rim_clearance_mm")) * mm, 1e-5); // facets of 4 deg
        const MeterGeometry g = build([](auto& p) { p.geometry.brush_diameter_mm = 100; });
        EXPECT_NEAR(brush_radius(g), 47.5 * mm, 1e-9);
        EXPECT_NEAR(dim(g, "brush_axis_distance_mm"), 60 + dim(g, "rim_clearance_mm") + 47.5, 1e-9);
        // The largest seed's sphere seated on the lowered floor is below the rim: the brush
        // closes to the 0.5 mm minimum, below the thinnest seed (2.0 mm) on the rim web.
        EXPECT_NEAR(dim(base, "rim_clearance_mm"), 0.5, 1e-12);
        EXPECT_LT(dim(base, "rim_clearance_mm"), 2.0);
        EXPECT_NEAR(dim(base, "guard_gap_mm"), dim(base, "rim_clearance_mm"), 1e-12);
        EXPECT_GT(g.readout_rad, base.readout_rad);
        const double w = part(base, "brush_01").motion.angular_velocity(0).y();
        EXPECT_NEAR(w * 0.040, 1.7 * base.rotor.omega_rad_s * R, 1e-12); // surface speed ratio
        const MeterGeometry gr = build([](auto& p) { p.geometry.brush_speed_ratio = 2.0; });
        EXPECT_NEAR(part(gr, "brush_07").motion.angular_velocity(0).y(), w * 2.0 / 1.7, 1e-12);
        EXPECT_GT(w, 0.0); // same sense as the wheel: the brush surface runs back at the contact
    }
    // seed_layer_height_mm (operating block): a taller layer, taller hopper, more seeds.
    {
        const MeterGeometry g = build([](auto& p) { p.operating.seed_layer_height_mm = 70.0; });
        EXPECT_NEAR(part(g, "hopper").mesh.bounds().hi.z() -
                        part(base, "hopper").mesh.bounds().hi.z(),
                    (70.0 - 53.92) * mm, 1e-9);
        EXPECT_NEAR(g.seed_source.max.z() - base.seed_source.max.z(), (70.0 - 53.92) * mm, 1e-9);
        EXPECT_GT(g.seeds_to_keep, base.seeds_to_keep + 100);
    }
    // opening_override_mm and seed_wheel_friction_deg only feed the analytic edge-drop limit and
    // the slot-angle warning: the built geometry is the same.
    {
        EXPECT_TRUE(same_vertices(
            base, build([](auto& p) { p.geometry.opening_override_mm = std::nullopt; })));
        EXPECT_TRUE(
            same_vertices(base, build([](auto& p) { p.geometry.seed_wheel_friction_deg = 30.0; })));
        EXPECT_FALSE(same_vertices(
            base, build([](auto& p) { p.geometry.cell_depth_mm = 3.9; }))); // the check can fail
    }
}

TEST(CellWheelGeometry, UnbuildableGeometryIsRefusedNamingTheField) {
    expect_error([](auto& p) { p.geometry.cells_per_row = 80; }, "/scene/geometry/cells_per_row");
    expect_error([](auto& p) { p.geometry.hull_distance_mm = 5.0; },
                 "/scene/geometry/hull_distance_mm"); // (A + d)/2 = 5.2: overlaps the cell
    expect_error([](auto& p) { p.geometry.hull_distance_mm = 25.0; },
                 "/scene/geometry/hull_distance_mm"); // off the 52 mm row
    expect_error([](auto& p) { p.geometry.guide_slot_angle_deg = 60.0; },
                 "/scene/geometry/guide_slot_angle_deg"); // steeper than atan(2C/B) = 50.8
    expect_error([](auto& p) { p.geometry.cell_depth_mm = 40.0; }, "/scene/geometry/cell_depth_mm");
    expect_error([](auto& p) { p.geometry.cell_length_mm = 60.0; },
                 "/scene/geometry/cell_length_mm");
    expect_error([](auto& p) { p.geometry.brush_diameter_mm = 8.0; },
                 "/scene/geometry/brush_diameter_mm");
    expect_error([](auto& p) { p.geometry.brush_diameter_mm = 400.0; },
                 "/scene/geometry/brush_diameter_mm");
    expect_error([](auto& p) { p.fill.fill_angle_deg = 5.0; }, "/scene/fill/fill_angle_deg");
    // The studied extremes build: 24 cells, slots 25 and 45 deg, hulls at 6 and 23 mm.
    for (const Edit& e : std::vector<Edit>{
             [](auto& p) { p.geometry.cells_per_row = 24; },
             [](auto& p) { p.geometry.cells_per_row = 18; },
             [](auto& p) { p.geometry.guide_slot_angle_deg = 25; },
             [](auto& p) { p.geometry.guide_slot_angle_deg = 45; },
             [](auto& p) { p.geometry.hull_distance_mm = 6.0; },
             [](auto& p) { p.geometry.hull_distance_mm = 23.4; },
             [](auto& p) { p.geometry.hull_height_ratio = 0.5; },
             [](auto& p) { p.geometry.hull_height_ratio = 0.24; },
             [](auto& p) { p.operating.seed_layer_height_mm = 30; },
             [](auto& p) { p.operating.seed_layer_height_mm = 80; },
         }) {
        auto g = build_cell_wheel_geometry(make_scene(e));
        EXPECT_TRUE(g.ok()) << (g.ok() ? "" : g.error().message);
    }
}

// Across the schema's ranges every scene either builds a closed genus-0 wheel or is refused with
// invalid_value naming a field: the mesh code never fails on its own (internal error) and never
// leaves a crack. A fixed pseudo-random sweep (LCG) over all geometry fields at once.
TEST(CellWheelGeometry, SweepOfTheRangesBuildsClosedWheelsOrRefusesByField) {
    std::uint64_t state = 12345;
    auto uniform = [&](double lo, double hi) {
        state = state * 6364136223846793005ULL + 1442695040888963407ULL;
        return lo + (hi - lo) * double(state >> 11) / double(1ULL << 53);
    };
    int built = 0, refused = 0;
    for (int n = 0; n < 150; ++n) {
        const Edit e = [&](analytic::CellWheelParams& p) {
            auto& gm = p.geometry;
            gm.wheel_diameter_mm = uniform(60, 400);
            gm.cells_per_row = int(uniform(6, 48));
            gm.rows = int(uniform(1, 3.99));
            gm.cell_length_mm = uniform(4, 14);
            gm.cell_width_mm = uniform(3.5, 10);
            gm.cell_depth_mm = uniform(1.5, 7);
            gm.guide_slot_angle_deg = uniform(0, 1) < 0.2 ? 90.0 : uniform(15, 60);
            gm.hull_base_diameter_mm = uniform(0, 6);
            gm.hull_height_ratio = uniform(0, 1) < 0.2 ? 0.0 : uniform(0.05, 0.5);
            gm.hull_distance_mm = uniform(3, 26);
            gm.brush_diameter_mm = uniform(20, 160);
            gm.brush_speed_ratio = uniform(0.5, 3);
            p.operating.seed_layer_height_mm = uniform(10, 120);
        };
        auto g = build_cell_wheel_geometry(make_scene(e));
        if (!g.ok()) {
            ++refused;
            EXPECT_EQ(g.error().code, ErrorCode::invalid_value) << g.error().message;
            ASSERT_FALSE(g.error().fields.empty());
            EXPECT_EQ(g.error().fields.front().path.rfind("/scene/", 0), 0u);
            continue;
        }
        ++built;
        const auto& m = part(*g, "wheel").mesh;
        int bad = 0;
        for (const auto& k : m.edge_kinds())
            for (auto x : k)
                bad += x == geometry::EdgeKind::boundary || x == geometry::EdgeKind::non_manifold;
        EXPECT_EQ(bad, 0) << "case " << n;
        EXPECT_EQ(2 * long(m.vertex_count()) - long(m.triangle_count()), 4) << "case " << n;
        EXPECT_GT(signed_volume(m), 0.0);
        EXPECT_EQ(g->pockets.size(), std::size_t(g->pockets.back().index + 1));
        EXPECT_GT(g->seeds_to_keep, 0);
    }
    std::printf("sweep: %d built, %d refused\n", built, refused);
    EXPECT_GT(built, 30);
    EXPECT_GT(refused, 10);
}

TEST(CellWheelGeometry, StlExportReadsBack) {
    const MeterGeometry g = build();
    const auto stl = export_stl(g);
    ASSERT_EQ(stl.size(), g.parts.size());
    for (std::size_t i = 0; i < stl.size(); ++i) {
        EXPECT_EQ(stl[i].name, g.parts[i].name);
        auto back = geometry::parse_stl(stl[i].stl);
        ASSERT_TRUE(back.ok()) << back.error().message;
        const auto& m = g.parts[i].mesh;
        EXPECT_EQ(back->triangle_count(), m.triangle_count()) << stl[i].name;
        EXPECT_EQ(back->vertex_count(), m.vertex_count()) << stl[i].name;
        const auto b0 = m.bounds(), b1 = back->bounds();
        EXPECT_LT((b0.lo - b1.lo).norm() + (b0.hi - b1.hi).norm(), 1e-6) << stl[i].name;
    }
    auto wheel = geometry::parse_stl(stl[0].stl);
    ASSERT_TRUE(wheel.ok());
    int boundary = 0;
    for (const auto& k : wheel->edge_kinds())
        for (auto e : k)
            boundary += e == geometry::EdgeKind::boundary;
    EXPECT_EQ(boundary, 0);
    // At t the wheel is exported turned: the first pocket's floor centre moves by omega t.
    const double t = 0.2;
    auto turned = geometry::parse_stl(export_stl(g, t)[0].stl);
    ASSERT_TRUE(turned.ok());
    const Vec3 fc = part(g, "wheel").motion.pose(t).apply(g.pockets[0].centre_m);
    double nearest = 1;
    for (const Vec3& v : turned->vertices())
        nearest = std::min(nearest, (v - fc).norm());
    EXPECT_NEAR(nearest, 0.5 * 3.0 * mm, 1e-6); // the floor fan centre, T/2 below the pocket centre
}

TEST(CellWheelGeometry, SeedDroppedOverACellSettlesInItsPocket) {
    const MeterGeometry g = build();
    const MeterPart& wheel = part(g, "wheel");
    // The pocket nearest the top of the wheel.
    const Pocket* top = &g.pockets[0];
    for (const Pocket& p : g.pockets)
        if (p.centre_m.z() > top->centre_m.z())
            top = &p;

    const scene::MaterialRecord* seed = scene::find_material(ginseng);
    const scene::MaterialRecord* abs = scene::find_material(wheel.material);
    ASSERT_NE(seed, nullptr);
    ASSERT_NE(abs, nullptr);
    dem::MaterialTable mats;
    const auto ms =
        mats.add({"ginseng", seed->density_kg_m3, seed->shear_modulus_pa, seed->poisson});
    const auto mw = mats.add({"abs", abs->density_kg_m3, abs->shear_modulus_pa, abs->poisson});
    // shared/data/materials.json, ginseng study Table 1: seed-ABS e 0.321, mu 0.457, mu_r 0.06.
    mats.set_pair(ms, mw, {0.321, 0.457, 0.06});
    mats.set_pair(ms, ms, {0.431, 0.613, 0.087});
    // Volume-equivalent sphere of the mean seed 5.8 x 4.7 x 3.0 mm (4.33 mm).
    const double radius = 0.5 * std::cbrt(5.8 * 4.7 * 3.0) * mm;
    dem::SimulationConfig cfg;
    cfg.dt_s = 0.2 * dem::rayleigh_time_s(radius, mats.material(ms));
    cfg.domain = g.domain;
    cfg.threads = 1;
    cfg.sample_every = 0;
    auto sim = dem::Simulation::create(cfg, mats);
    ASSERT_TRUE(sim.ok()) << sim.error().message;
    dem::WallOptions wo;
    wo.name = "wheel";
    wo.material = mw; // stationary: the wheel does not turn in this test
    ASSERT_TRUE(sim->add_mesh(wheel.mesh, wo).ok());
    const Vec3 start = top->centre_m + Vec3(0, 0, 12 * mm);
    auto id = sim->add_sphere({radius, ms, start, Vec3::Zero(), Vec3::Zero()});
    ASSERT_TRUE(id.ok());
    auto run = sim->run_for(0.5);
    ASSERT_TRUE(run.ok()) << run.error().message;
    const Vec3 p = sim->position(*id);
    EXPECT_LT(sim->velocity(*id).norm(), 1e-3) << "at rest";
    EXPECT_LT((p - top->centre_m).norm(), top->capture_radius_m) << "in the pocket";
    // Below the rim, on the floor (lowered to 5.34 mm for the sphere, 4.33 mm across): its centre
    // about that depth - r below the rim.
    EXPECT_LT(radius_xz(p), 0.06 - 1.0 * mm);
    EXPECT_NEAR(radius_xz(p), 0.06 - floor_depth(g) + radius, 0.3 * mm);
    std::printf("seed settled %.3f mm from the pocket centre (capture radius %.2f mm), %.3f mm "
                "below the rim\n",
                (p - top->centre_m).norm() / mm, top->capture_radius_m / mm,
                (0.06 - radius_xz(p)) / mm);
}

// DEM set-up shared by the turning-wheel tests: ginseng spheres (volume-equivalent, 4.33 mm) with
// the seed shear modulus x `g_scale`, walls of the named parts at their materials and motions.
struct TurningScene {
    dem::Simulation sim;
    dem::MaterialIdx seed;
    double radius_m = 0.0;
};

Result<TurningScene> turning_scene(const MeterGeometry& g, const std::set<std::string>& parts,
                                   double g_scale, bool moving = true) {
    const scene::MaterialRecord* seed = scene::find_material(ginseng);
    dem::MaterialTable mats;
    const auto ms =
        mats.add({"ginseng", seed->density_kg_m3, g_scale * seed->shear_modulus_pa, seed->poisson});
    const auto mabs = mats.add({"abs", 1250.0, 3.0e9, 0.34});
    const auto msteel = mats.add({"steel", 7800.0, 7.0e10, 0.3});
    // shared/data/materials.json, ginseng study Table 1.
    mats.set_pair(ms, ms, {0.431, 0.613, 0.087});
    mats.set_pair(ms, mabs, {0.321, 0.457, 0.06});
    mats.set_pair(ms, msteel, {0.465, 0.414, 0.075});
    const double radius = 0.5 * std::cbrt(5.8 * 4.7 * 3.0) * mm;
    dem::SimulationConfig cfg;
    cfg.dt_s = 0.12 * dem::rayleigh_time_s(radius, mats.material(ms)); // >= 10 steps per impact
    cfg.domain = g.domain;
    cfg.threads = 1;
    cfg.sample_every = 0;
    cfg.guards.escape = dem::EscapePolicy::remove;
    cfg.time_step_limits.max_impact_speed_m_s = 1.5; // seeds drop < 60 mm onto the layer
    auto sim = dem::Simulation::create(cfg, mats);
    if (!sim)
        return sim.error();
    for (const MeterPart& p : g.parts) {
        // "guard" selects every sprung guard segment (guard_01, guard_02, ...), "brush" every
        // brush tuft (brush_01, ...), "bristle_tips" every tip bar (bristle_tips_01, ...).
        const bool guard = parts.count("guard") && p.name.rfind("guard_", 0) == 0;
        const bool brush = parts.count("brush") && p.name.rfind("brush_", 0) == 0;
        const bool tips = parts.count("bristle_tips") && p.name.rfind("bristle_tips_", 0) == 0;
        if (!parts.count(p.name) && !guard && !brush && !tips)
            continue;
        dem::WallOptions wo;
        wo.name = p.name;
        wo.material = p.material == "ABS (cell wheel, brush bristles)" ? mabs : msteel;
        wo.motion = moving ? p.motion : geometry::RigidMotion::stationary();
        if (p.spring) {
            dem::WallSpring w;
            w.direction = p.spring->direction;
            w.direction_in_world = p.spring->direction_in_world;
            w.mass_kg = p.spring->mass_kg;
            w.preload_n = p.spring->preload_n;
            w.stiffness_n_m = p.spring->stiffness_n_m;
            w.damping_n_s_m = p.spring->damping_n_s_m;
            w.max_opening_m = p.spring->max_opening_m;
            wo.spring = w;
        }
        if (auto w = sim->add_mesh(p.mesh, wo); !w)
            return w.error();
    }
    return TurningScene{std::move(*sim), ms, radius};
}

// Seeds inserted over the hopper (the insertion box of the geometry) settle into a layer that the
// hopper walls, the brush and the wheel hold (none escapes), and the cells under the hopper
// opening fill. The parts stand still here: with one rigid sphere per seed, a turning wheel
// pinches a sphere that stands half out of a cell under a neighbour against the rigid brush nip
// or the guard entry within a fraction of a second (a DEM-level question, not a geometry one).
TEST(CellWheelGeometry, HopperHoldsTheLayerAndTheCellsUnderItFill) {
    const MeterGeometry g = build();
    auto s = turning_scene(g, {"wheel", "hopper", "brush"}, 0.01, false);
    ASSERT_TRUE(s.ok()) << s.error().message;
    dem::InserterConfig ins;
    ins.region = g.seed_source;
    ins.rate = 1500;
    ins.max_count = 300;
    ins.material = s->seed;
    ins.diameters = dem::SizeDistribution::fixed(2 * s->radius_m);
    ins.velocity_m_s = Vec3(0, 0, -0.3);
    ASSERT_TRUE(s->sim.add_inserter(ins).ok());
    auto run = s->sim.run_for(1.0);
    ASSERT_TRUE(run.ok()) << run.error().message;
    int looked = 0, filled = 0, in_box = 0;
    double top = 0;
    for (auto id : s->sim.body_ids()) {
        in_box += g.seed_region.contains(s->sim.position(id));
        top = std::max(top, s->sim.position(id).z());
    }
    for (const Pocket& pk : g.pockets) {
        // Pockets wholly under the opening, away from the walls.
        if (pk.phase0_rad < 0.15 * g.fill_end_rad || pk.phase0_rad > 0.85 * g.fill_end_rad)
            continue;
        ++looked;
        int n = 0;
        for (auto id : s->sim.body_ids())
            n += (s->sim.position(id) - pk.centre_m).norm() < pk.capture_radius_m;
        filled += n >= 1;
    }
    std::printf("hopper: %d of %zu seeds in the layer region (bed top %.1f mm above the wheel), "
                "%d of %d pockets under the opening hold a seed\n",
                in_box, s->sim.body_count(), (top - 0.06) / mm, filled, looked);
    EXPECT_EQ(s->sim.body_count(), 300u); // none escaped the hopper
    EXPECT_GE(in_box, 295);
    EXPECT_GE(looked, 2);
    EXPECT_EQ(filled, looked);
}

// seeds_to_keep spheres poured into the hopper make a bed whose top is at the declared layer
// height (the packing fraction 0.6 of the reading).
TEST(CellWheelGeometry, SeedsToKeepFillTheHopperToTheLayerHeight) {
    const MeterGeometry g = build();
    auto s = turning_scene(g, {"wheel", "hopper", "brush"}, 0.01, false);
    ASSERT_TRUE(s.ok()) << s.error().message;
    dem::InserterConfig ins;
    // Poured from above the layer inside the hopper (the engine's inserter needs free room; the
    // run's top-up fills the whole insertion box).
    ins.region = g.seed_source;
    ins.region.min.z() = g.seed_region.max.z() + 1 * mm;
    ins.region.max.z() = part(g, "hopper").mesh.bounds().hi.z() - 1 * mm;
    ins.rate = 4000;
    ins.max_count = g.seeds_to_keep;
    ins.material = s->seed;
    ins.diameters = dem::SizeDistribution::fixed(2 * s->radius_m);
    ins.velocity_m_s = Vec3(0, 0, -0.5);
    ASSERT_TRUE(s->sim.add_inserter(ins).ok());
    auto run = s->sim.run_for(1.2);
    ASSERT_TRUE(run.ok()) << run.error().message;
    std::vector<double> z;
    int in_box = 0;
    for (auto id : s->sim.body_ids()) {
        z.push_back(s->sim.position(id).z());
        in_box += g.seed_region.contains(s->sim.position(id));
    }
    std::sort(z.begin(), z.end());
    const double layer = g.seed_region.max.z() - 0.06;
    std::printf("layer: %zu seeds inserted (%d), %d in the layer region; centre heights above the "
                "wheel: median %.1f, 90%% %.1f, 98%% %.1f, max %.1f mm; declared layer %.1f mm\n",
                z.size(), g.seeds_to_keep, in_box, (z[z.size() / 2] - 0.06) / mm,
                (z[z.size() * 9 / 10] - 0.06) / mm, (z[z.size() * 98 / 100] - 0.06) / mm,
                (z.back() - 0.06) / mm, layer / mm);
    EXPECT_EQ(z.size(), std::size_t(g.seeds_to_keep)); // all inserted, none escaped
    const double z98 = z[z.size() * 98 / 100] - 0.06;  // the top layer's centres
    EXPECT_GT(z98, 0.9 * layer);
    EXPECT_LT(z98, 1.15 * layer);
    EXPECT_GT(in_box, 0.9 * g.seeds_to_keep);
}

// A seed seated in a cell under the guard rides down with the wheel, stays in its cell under the
// guard shell, and falls into the outlet region below the drop point as its cell reaches the
// wheel bottom.
TEST(CellWheelGeometry, SeatedSeedRidesUnderTheGuardAndIsReleasedAtTheOutlet) {
    const MeterGeometry g = build();
    auto s = turning_scene(g, {"wheel", "guard"}, 1.0);
    ASSERT_TRUE(s.ok()) << s.error().message;
    auto out = s->sim.add_removal_region({g.outlet});
    ASSERT_TRUE(out.ok());
    // The first pocket past the readout angle at t = 0.
    const Pocket* pk = nullptr;
    for (const Pocket& p : g.pockets)
        if (p.phase0_rad > g.readout_rad && (!pk || p.phase0_rad < pk->phase0_rad))
            pk = &p;
    ASSERT_NE(pk, nullptr);
    const double R = 0.06, C = floor_depth(g);
    const Vec3 radial = Vec3(pk->centre_m.x(), 0, pk->centre_m.z()).normalized();
    const Vec3 start = radial * (R - C + s->radius_m + 0.05 * mm) + Vec3(0, pk->centre_m.y(), 0);
    const Vec3 v0 = part(g, "wheel").motion.velocity_at(0.0, start);
    auto id = s->sim.add_sphere({s->radius_m, s->seed, start, v0, Vec3::Zero()});
    ASSERT_TRUE(id.ok());
    const double omega = g.rotor.omega_rad_s;
    const double t_release = (g.release_rad - pk->phase0_rad) / omega; // cell centre at the bottom
    // Halfway there the seed is still in its pocket.
    auto half = s->sim.run_for(0.5 * t_release);
    ASSERT_TRUE(half.ok()) << half.error().message;
    const Vec3 c_half = part(g, "wheel").motion.pose(s->sim.time_s()).apply(pk->centre_m);
    EXPECT_LT((s->sim.position(*id) - c_half).norm(), pk->capture_radius_m);
    auto rest = s->sim.run_for(0.8 * t_release);
    ASSERT_TRUE(rest.ok()) << rest.error().message;
    EXPECT_EQ(s->sim.removal_status(*out).removed, 1) << "released into the outlet";
    EXPECT_EQ(s->sim.body_count(), 0u);
}

// What the scene's cell holds at dem_coarse: the one-sphere seed is the volume-equivalent
// sphere, 4.33 mm for the mean seed (5.8 x 4.7 x 3.0) and 5.14 mm for the largest (means + 2 sd),
// both thicker than the flat seed, so the floor is lowered by 1.54 mm (to 5.34 mm): seated on it
// they lie below the rim (1.0 and 0.2 mm, the latter the study's C - H_max), so a seated seed
// never pushes what rests on the rim web and a second seed on it (> 4 mm proud) meets the brush
// 0.5 mm above the rim.
TEST(CellWheelGeometry, SeatedSpheresLieBelowTheRimUnderTheClosedBrush) {
    const MeterGeometry g = build();
    const Pocket* top = &g.pockets[0];
    for (const Pocket& p : g.pockets)
        if (p.centre_m.z() > top->centre_m.z())
            top = &p;
    const double clearance = dim(g, "rim_clearance_mm") * mm;
    const double largest = 0.5 * dim(g, "largest_seed_sphere_mm") * mm;
    std::vector<double> proud;
    for (const double r : {0.5 * std::cbrt(5.8 * 4.7 * 3.0) * mm, largest}) {
        auto s = turning_scene(g, {"wheel"}, 1.0, false);
        ASSERT_TRUE(s.ok()) << s.error().message;
        auto id = s->sim.add_sphere({r, s->seed, top->centre_m + Vec3(0, 0, 8 * mm)});
        ASSERT_TRUE(id.ok());
        auto run = s->sim.run_for(0.5);
        ASSERT_TRUE(run.ok()) << run.error().message;
        const Vec3 p = s->sim.position(*id);
        EXPECT_LT(s->sim.velocity(*id).norm(), 1e-3) << "at rest";
        EXPECT_LT((p - top->centre_m).norm(), top->capture_radius_m) << "in the pocket";
        proud.push_back(radius_xz(p) + r - 0.06);
        std::printf("sphere %.2f mm seated: top %.2f mm above the rim (closed brush and guard "
                    "%.2f mm)\n",
                    2 * r / mm, proud.back() / mm, clearance / mm);
    }
    // on the floor: 2 r - C above the rim, less the Hertz overlap
    EXPECT_NEAR(proud[0], std::cbrt(5.8 * 4.7 * 3.0) * mm - floor_depth(g), 0.05 * mm);
    EXPECT_NEAR(proud[1], 2 * largest - floor_depth(g), 0.05 * mm);
    EXPECT_NEAR(proud[1], (3.6 - 3.8) * mm, 0.05 * mm); // the study's margin under the rim
    EXPECT_NEAR(clearance - proud[1], 0.7 * mm, 0.05 * mm);
}

// The multi-sphere (dem_fine) seed in the study's cell: the study sizes the cell for its largest
// seed (devices.md, W_max < B, L_max < A, H_max < C), so that seed, laid in flat with its length
// along the axle, should come to rest on the floor below the rim (C - H_max = 0.2 mm under it lying
// flat), where the layout keeps the brush, the guard and the bristle tips clear of it. Dropped from
// 5 mm over the top cell of the stationary wheel, its centre of mass over the cell's centre, with
// its bay towards either side (dem_fine's seed: 8..24 spheres, G x 0.2): the mean and the largest
// seed, and two draws of the fine job that stood over the rim. With the old kidney (a bent
// ellipsoid whose tips reached the corners of its L x W box) and its clump of columns filling that
// box, the largest, 6.5 x 5.8 x 3.6 mm, rested on the lip of the guide slot's step 0.59 / 1.19 mm
// OVER the rim, the draws 5.40 x 5.35 x 2.71 and 6.01 x 5.33 x 3.00 mm +0.57 and +0.81 mm both ways
// (the mean 5.8 x 4.7 x 3.0: 0.61 / 0.30 mm under it). Now the kidney is an ellipse in plan with a
// dent at its hilum and its clump a spine and a ring inside that outline (kidney_clump.hpp), and
// the pocket a 32-gon (0.5 % inside the ellipse at its chords' middles, 1.9 % at 16): the mean lies
// flat, 0.80 / 0.74 mm under the rim, the largest 0.14 / 0.07 mm under it (its clump's footprint
// reaches 1.01 of the cell's ellipse at its shoulders, so it lies a little tilted rather than
// flat).
TEST(CellWheelGeometry, TheLargestSeedAsAClumpLiesBelowTheRimInItsCell) {
    const MeterGeometry g = build_cell_wheel_geometry(make_scene(), GeometryOptions{8}).value();
    const Pocket* top = &g.pockets[0];
    for (const Pocket& p : g.pockets)
        if (p.centre_m.z() > top->centre_m.z())
            top = &p;
    const double R = dim(g, "wheel_radius_mm") * mm;
    for (const SeedSize size :
         {SeedSize{5.8 * mm, 4.7 * mm, 3.0 * mm}, SeedSize{6.5 * mm, 5.8 * mm, 3.6 * mm},
          SeedSize{5.40 * mm, 5.35 * mm, 2.71 * mm}, SeedSize{6.01 * mm, 5.33 * mm, 3.00 * mm}}) {
        auto fit = fit_seed_clump_near(SeedShape::kidney, size, 8, 24);
        ASSERT_TRUE(fit.ok()) << fit.error().message;
        auto tpl = dem::ClumpTemplate::create(fit->spheres, 972.0);
        ASSERT_TRUE(tpl.ok()) << tpl.error().message;
        double r_min = 1.0;
        for (const auto& c : tpl->spheres())
            r_min = std::min(r_min, c.radius_m);
        for (const double bay : {1.0, -1.0}) {
            dem::MaterialTable mats;
            const auto ms = mats.add({"ginseng", 972.0, 0.2 * 12.8e6, 0.37});
            const auto mw = mats.add({"abs", 1250.0, 3.0e9, 0.34});
            // materials.json, ginseng study Table 1
            mats.set_pair(ms, mw, {0.321, 0.457, 0.06});
            mats.set_pair(ms, ms, {0.431, 0.613, 0.087});
            dem::SimulationConfig cfg;
            cfg.dt_s = 0.15 * dem::rayleigh_time_s(r_min, mats.material(ms));
            cfg.domain = g.domain;
            cfg.threads = 1;
            cfg.sample_every = 0;
            cfg.time_step_limits.max_impact_speed_m_s = 0.5; // a 5 mm drop: 0.31 m/s
            auto sim = dem::Simulation::create(cfg, mats);
            ASSERT_TRUE(sim.ok()) << sim.error().message;
            dem::WallOptions wo;
            wo.name = "wheel";
            wo.material = mw;
            ASSERT_TRUE(sim->add_mesh(part(g, "wheel").mesh, wo).ok());
            auto ti = sim->add_template(*tpl);
            ASSERT_TRUE(ti.ok());
            // seed frame (length x, width y towards the bay's side, thickness z) -> world: length
            // along the axle, width along the rim (+x at the top: the direction of motion)
            Eigen::Matrix3d m;
            m << 0, bay, 0, 1, 0, 0, 0, 0, -bay;
            dem::ClumpSpec cs;
            cs.clump = *ti;
            cs.material = ms;
            cs.position_m = top->centre_m + Vec3(0, 0, 5 * mm);
            cs.orientation = (dem::Quat(m) * tpl->principal_rotation()).normalized();
            auto id = sim->add_clump(cs);
            ASSERT_TRUE(id.ok()) << id.error().message;
            auto run = sim->run_for(0.4);
            ASSERT_TRUE(run.ok()) << run.error().message;
            const Vec3 p = sim->position(*id);
            double top_over_rim = -1.0;
            for (const auto& c : tpl->spheres())
                top_over_rim =
                    std::max(top_over_rim,
                             radius_xz(p + sim->orientation(*id) * c.offset_m) + c.radius_m - R);
            std::printf("kidney %.1f x %.1f x %.1f mm, bay %+g: top %+.2f mm over the rim\n",
                        size.length_m / mm, size.width_m / mm, size.thickness_m / mm, bay,
                        top_over_rim / mm);
            EXPECT_LT(sim->velocity(*id).norm(), 1e-3) << "at rest";
            EXPECT_LT(top_over_rim, 0.0) << "the seed lies below the rim in its cell";
        }
    }
}

// Over the cell band the bristle tips are round bars on a tip circle that turns with the brush
// and gives way towards its axle. Free bristles spring cut - clearance (2.5 - 0.5 mm) below the
// rim into an empty mouth, and so do the bars for the one-sphere seed, whose second seed rests in
// the mouth with its centre at the rim. A rigid bar cannot bend round a seated flat seed: for the
// multi-sphere seed the circle reaches down to the top of the largest seed seated flat on the
// floor (the study's C - H_max = 3.8 - 3.6 = 0.2 mm below the rim at the contact): the dem_fine
// probe found the bars at 2 mm catching a flat kidney clump's top edge (0.2..0.8 mm below the
// rim) and levering it out of its cell.
TEST(CellWheelGeometry, BristleTipsReachDownToASeatedSeedsTopOverTheCellBand) {
    for (const int spheres : {1, 8}) {
        auto built = build_cell_wheel_geometry(make_scene(), GeometryOptions{spheres});
        ASSERT_TRUE(built.ok()) << built.error().message;
        const MeterGeometry& g = *built;
        std::vector<const MeterPart*> tips;
        for (const MeterPart& p : g.parts)
            if (p.name.rfind("bristle_tips_", 0) == 0)
                tips.push_back(&p);
        ASSERT_EQ(tips.size(), 41u);
        EXPECT_NEAR(dim(g, "brush_tip_rows"), 41.0, 0.0);
        const double seated_top_mm =
            dim(g, "cell_floor_depth_mm") - dim(g, "seated_seed_height_mm");
        EXPECT_NEAR(seated_top_mm, 3.8 - 3.6, 1e-9) << spheres << " spheres per seed";
        const double clearance = dim(g, "rim_clearance_mm") * mm;
        EXPECT_NEAR(clearance, 0.5 * mm, 1e-12);
        const double depth_mm = spheres > 1 ? seated_top_mm : 2.5 - 0.5;
        EXPECT_NEAR(dim(g, "brush_tip_depth_mm"), depth_mm, 1e-9);
        const double axis = dim(g, "brush_axis_distance_mm") * mm;
        const double tip_radius = axis - 0.06 + depth_mm * mm; // outer side, from the axle
        EXPECT_NEAR(dim(g, "brush_tip_radius_mm") * mm, tip_radius, 1e-12);
        EXPECT_GT(tip_radius, dim(g, "brush_contact_radius_mm") * mm) << "outside the envelope";
        EXPECT_LE(tip_radius, 0.04 + 1e-12) << "not past the nominal brush radius";
        const Vec3 radial(std::sin(pi / 6), 0, std::cos(pi / 6)); // fill end, 60 deg opening
        const Vec3 centre = axis * radial;
        double nearest = 1.0;
        for (const MeterPart* t : tips) {
            ASSERT_TRUE(t->spring.has_value()) << t->name;
            EXPECT_EQ(t->role, PartRole::sprung);
            EXPECT_FALSE(t->spring->direction_in_world);
            EXPECT_NEAR(t->spring->preload_n, 0.03, 1e-12);
            EXPECT_NEAR(t->motion.angular_velocity(0).y(),
                        part(g, "brush_01").motion.angular_velocity(0).y(), 0.0);
            // the bar's outer side on the tip circle; it slides in towards the brush axle
            const auto b = t->mesh.bounds();
            const Vec3 mid = 0.5 * (b.lo + b.hi);
            const Vec3 out = Vec3(mid.x() - centre.x(), 0, mid.z() - centre.z());
            EXPECT_NEAR(out.norm(), tip_radius - 1.0 * mm, 0.02 * mm) << t->name;
            EXPECT_NEAR(t->spring->direction.dot(out.normalized()), -std::cos(pi / 4), 1e-9)
                << t->name;
            // across the cell band only
            EXPECT_NEAR(b.lo.y(), -(3.6 + 1.0) * mm, 1e-9);
            EXPECT_NEAR(b.hi.y(), (3.6 + 1.0) * mm, 1e-9);
            for (const Vec3& v : t->mesh.vertices())
                nearest = std::min(nearest, radius_xz(v));
        }
        // the lowest tip (the bar nearest the contact line) dips below the rim by its reach,
        // not deeper
        EXPECT_LT(nearest, 0.06 - (depth_mm - 0.02) * mm) << spheres << " spheres per seed";
        EXPECT_GT(nearest, 0.06 - depth_mm * mm - 1e-9) << spheres << " spheres per seed";
    }
}

// A bristle has no stop a seed can meet: each tip bar at its full opening lies inside the brush
// envelope lifted to the tufts' full opening (every vertex within r_contact - s_max of the
// brush axle, so inside the lifted cylinder whichever way it moved), so nothing but a seed that
// lifted a tuft to the tuft's own stop touches a bar at its stop. The bars that stopped at the
// cut plus their radius (3.5 mm radially) were a prescribed motion there: the dem_fine probe found
// 9 of the first 12 bars at that stop and 3 clumps crushed under them in the cell mouth.
TEST(CellWheelGeometry, BristleTipsAtTheirStopLieInsideTheFullyLiftedEnvelope) {
    for (const int spheres : {1, 8}) {
        auto built = build_cell_wheel_geometry(make_scene(), GeometryOptions{spheres});
        ASSERT_TRUE(built.ok()) << built.error().message;
        const MeterGeometry& g = *built;
        const double axis_d = dim(g, "brush_axis_distance_mm") * mm;
        const Vec3 axis = axis_d * Vec3(std::sin(pi / 6), 0, std::cos(pi / 6));
        const double lifted_inner =
            (dim(g, "brush_contact_radius_mm") - dim(g, "brush_max_opening_mm")) * mm;
        ASSERT_GT(lifted_inner, 0.0);
        int n = 0;
        for (const MeterPart& p : g.parts) {
            if (p.name.rfind("bristle_tips_", 0) != 0)
                continue;
            ++n;
            ASSERT_TRUE(p.spring.has_value());
            const Vec3 slide = p.spring->max_opening_m * p.spring->direction; // t = 0 frame
            double farthest = 0.0;
            for (const Vec3& v : p.mesh.vertices()) {
                const Vec3 w = v + slide - axis;
                farthest = std::max(farthest, std::hypot(w.x(), w.z()));
            }
            EXPECT_LE(farthest, lifted_inner + 1e-9) << p.name << ", " << spheres << " spheres";
            // and it does not overshoot to the brush's far side: the slide is what the tufts give
            EXPECT_GT(farthest, lifted_inner - 0.05 * mm) << p.name;
        }
        EXPECT_EQ(n, 41);
    }
}

} // namespace
} // namespace sowsim::meters
