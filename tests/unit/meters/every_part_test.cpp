// GeometryOptions::every_part (the maximal scene) for the cell wheel, the finger spoon and the
// pickup finger: each builder appends the parts its minimal scene leaves out because no seed
// reaches them, changes none of the others (parts, pockets, zones, regions), keeps the new parts
// clear of where seeds are, and stops listing them as left out. The disc's is in dem_fall_test.
#include "sowsim/meters/meter_geometry.hpp"
#include "sowsim/scene/job.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <set>
#include <string>
#include <vector>

namespace {

using sowsim::meters::MeterGeometry;
using sowsim::meters::MeterPart;
using sowsim::meters::Vec3;

struct Built {
    MeterGeometry minimal, every;
};

Built build(const std::string& device, int spheres_per_seed) {
    auto spec = sowsim::scene::parse_job_document(
        R"({"fidelity": "dem_coarse", "scene": {"device": ")" + device + R"("}})");
    EXPECT_TRUE(spec.ok()) << (spec.ok() ? "" : spec.error().message);
    auto a =
        sowsim::meters::build_geometry(spec.value().scene, {.spheres_per_seed = spheres_per_seed});
    auto b = sowsim::meters::build_geometry(
        spec.value().scene, {.spheres_per_seed = spheres_per_seed, .every_part = true});
    EXPECT_TRUE(a.ok()) << (a.ok() ? "" : a.error().message);
    EXPECT_TRUE(b.ok()) << (b.ok() ? "" : b.error().message);
    return {std::move(a.value()), std::move(b.value())};
}

bool lists(const MeterGeometry& g, const std::string& what) {
    return std::any_of(g.left_out.begin(), g.left_out.end(),
                       [&](const std::string& l) { return l.find(what) != std::string::npos; });
}

bool inside(const sowsim::dem::Box& box, const Vec3& p, double margin) {
    return (p.array() > box.min.array() - margin).all() &&
           (p.array() < box.max.array() + margin).all();
}

double dimension(const MeterGeometry& g, const std::string& name) {
    for (const auto& [n, v] : g.dimensions)
        if (n == name)
            return v;
    ADD_FAILURE() << "no dimension " << name;
    return std::nan("");
}

// Distance of p from the rotor axis and its coordinate along it.
double radial(const MeterGeometry& g, const Vec3& p) {
    const Vec3 d = p - g.rotor.point_m;
    return (d - d.dot(g.rotor.dir) * g.rotor.dir).norm();
}
double axial(const MeterGeometry& g, const Vec3& p) {
    return (p - g.rotor.point_m).dot(g.rotor.dir);
}

// What every builder must keep: the minimal parts first and unchanged, then exactly `added`;
// pockets and regions as in the minimal scene; no new vertex where seeds are inserted or kept,
// nor in the outlet. (The maximal run's domain is the full box round every part's vertices:
// dem_fall.cpp.)
void expect_additive(const Built& b, const std::vector<std::string>& added) {
    const auto& a = b.minimal;
    const auto& e = b.every;
    ASSERT_EQ(e.parts.size(), a.parts.size() + added.size());
    for (std::size_t i = 0; i < a.parts.size(); ++i) {
        EXPECT_EQ(a.parts[i].name, e.parts[i].name);
        EXPECT_EQ(a.parts[i].mesh.triangles().size(), e.parts[i].mesh.triangles().size())
            << a.parts[i].name;
        EXPECT_EQ(a.parts[i].mesh.vertices(), e.parts[i].mesh.vertices()) << a.parts[i].name;
    }
    for (std::size_t k = 0; k < added.size(); ++k) {
        const MeterPart& p = e.parts[a.parts.size() + k];
        EXPECT_EQ(p.name, added[k]);
        EXPECT_GT(p.mesh.triangles().size(), 0u) << p.name;
        EXPECT_FALSE(p.spring.has_value()) << p.name;
        for (const Vec3& v : p.mesh.vertices()) {
            ASSERT_FALSE(inside(e.seed_source, v, 0.5e-3)) << p.name << " in the insertion box";
            ASSERT_FALSE(inside(e.seed_region, v, 0.5e-3)) << p.name << " in the seed region";
            ASSERT_FALSE(inside(e.outlet, v, 0.5e-3)) << p.name << " in the outlet";
        }
    }
    ASSERT_EQ(a.pockets.size(), e.pockets.size());
    for (std::size_t i = 0; i < a.pockets.size(); ++i) {
        EXPECT_EQ(a.pockets[i].centre_m, e.pockets[i].centre_m);
        EXPECT_EQ(a.pockets[i].capture_radius_m, e.pockets[i].capture_radius_m);
    }
    EXPECT_EQ(a.outlet.min, e.outlet.min);
    EXPECT_EQ(a.outlet.max, e.outlet.max);
    EXPECT_EQ(a.seeds_to_keep, e.seeds_to_keep);
    EXPECT_EQ(a.readout_rad, e.readout_rad);
    EXPECT_EQ(a.discard_regions.size(), e.discard_regions.size());
}

TEST(EveryPart, CellWheelBuildsTheShaftsAndTheBrushCleaningPlate) {
    for (int spheres : {1, 12}) {
        const Built b = build("cell_wheel", spheres);
        expect_additive(b, {"wheel_shaft", "brush_axle", "brush_cleaning_plate"});
        const MeterGeometry& e = b.every;
        const std::size_t n0 = b.minimal.parts.size();
        const MeterPart& shaft = e.parts[n0];
        const MeterPart& axle = e.parts[n0 + 1];
        const MeterPart& plate = e.parts[n0 + 2];
        // The shaft turns with the wheel, the axle with the brush; the plate stands still.
        const MeterPart& wheel = e.parts[static_cast<std::size_t>(e.rotor_part)];
        EXPECT_EQ(shaft.motion.rotation_angle_rad(0.25), wheel.motion.rotation_angle_rad(0.25));
        EXPECT_EQ(axle.motion.rotation_angle_rad(0.25), e.parts[1].motion.rotation_angle_rad(0.25))
            << e.parts[1].name;
        EXPECT_EQ(plate.motion.rotation_angle_rad(0.25), 0.0);
        // The shaft lies inside the wheel's cell floors and reaches past both side faces.
        const double r_shaft = dimension(e, "every_part_wheel_shaft_radius_mm") * 1e-3;
        double y_lo = 1e9, y_hi = -1e9, wy_lo = 1e9, wy_hi = -1e9;
        for (const Vec3& v : shaft.mesh.vertices()) {
            EXPECT_LE(radial(e, v), r_shaft + 1e-9);
            y_lo = std::min(y_lo, v.y());
            y_hi = std::max(y_hi, v.y());
        }
        for (const Vec3& v : wheel.mesh.vertices()) {
            wy_lo = std::min(wy_lo, v.y());
            wy_hi = std::max(wy_hi, v.y());
        }
        EXPECT_LT(y_lo, wy_lo - 10e-3);
        EXPECT_GT(y_hi, wy_hi + 10e-3);
        for (const auto& pk : e.pockets)
            EXPECT_GT(radial(e, pk.centre_m) - pk.capture_radius_m, r_shaft + 20e-3);
        // The plate is on the brush's far side: farther from the wheel axis than any bristle tip.
        double tips_far = 0.0;
        for (const MeterPart& p : e.parts)
            if (p.name.rfind("bristle_tips_", 0) == 0 || p.name.rfind("brush_", 0) == 0)
                if (p.name != "brush_axle" && p.name != "brush_cleaning_plate")
                    for (const Vec3& v : p.mesh.vertices())
                        tips_far = std::max(tips_far, radial(e, v));
        for (const Vec3& v : plate.mesh.vertices())
            EXPECT_GT(radial(e, v), tips_far) << "the plate faces the brush away from the wheel";
        EXPECT_TRUE(lists(b.minimal, "wheel hub and shaft"));
        EXPECT_FALSE(lists(e, "wheel hub and shaft"));
        EXPECT_TRUE(lists(e, "wheel hub: inside the wheel"));
        EXPECT_TRUE(lists(b.minimal, "toothed plate that cleans the brush"));
        EXPECT_FALSE(lists(e, "toothed plate that cleans the brush"));
        EXPECT_TRUE(lists(e, "frame and drive chain")) << "still left out";
    }
}

// The spoon's and the pickup's extra parts sit behind the rotor plate: beyond the axial extent of
// every minimal part, on the side the rotor bounds, while every pocket lies within it; so no seed
// between the plate and the cover reaches them.
void expect_behind_rotor(const Built& b, const std::vector<std::string>& added) {
    const MeterGeometry& e = b.every;
    double lo = 1e9, hi = -1e9, rotor_lo = 1e9, rotor_hi = -1e9;
    for (std::size_t i = 0; i < b.minimal.parts.size(); ++i)
        for (const Vec3& v : e.parts[i].mesh.vertices()) {
            lo = std::min(lo, axial(e, v));
            hi = std::max(hi, axial(e, v));
            if (static_cast<int>(i) == e.rotor_part) {
                rotor_lo = std::min(rotor_lo, axial(e, v));
                rotor_hi = std::max(rotor_hi, axial(e, v));
            }
        }
    for (const auto& pk : e.pockets) {
        ASSERT_GT(axial(e, pk.centre_m), lo);
        ASSERT_LT(axial(e, pk.centre_m), hi);
    }
    int below = 0, above = 0;
    for (std::size_t k = 0; k < added.size(); ++k) {
        const MeterPart& p = e.parts[b.minimal.parts.size() + k];
        for (const Vec3& v : p.mesh.vertices()) {
            below += axial(e, v) < lo;
            above += axial(e, v) > hi;
            ASSERT_TRUE(axial(e, v) < lo || axial(e, v) > hi) << p.name << " beside the seeds";
        }
    }
    ASSERT_TRUE(below == 0 || above == 0) << "behind the rotor on one side";
    EXPECT_EQ(below > 0 ? rotor_lo : rotor_hi, below > 0 ? lo : hi) << "the side the rotor bounds";
}

TEST(EveryPart, FingerSpoonBuildsTheDriveShaftAndTheCamGrooveBehindThePlate) {
    for (int spheres : {1, 5}) {
        const Built b = build("finger_spoon", spheres);
        const std::vector<std::string> added{"drive_shaft", "cam_housing", "cam_groove_inner",
                                             "cam_groove_outer"};
        expect_additive(b, added);
        expect_behind_rotor(b, added);
        const MeterGeometry& e = b.every;
        const std::size_t n0 = b.minimal.parts.size();
        // The groove's walls enclose the rollers' path: base circle to base circle + travel.
        const double inner = radial(e, e.parts[n0 + 2].mesh.vertices().front());
        const double outer = radial(e, e.parts[n0 + 3].mesh.vertices().front());
        const double roller = dimension(e, "every_part_roller_radius_mm") * 1e-3;
        auto spec = sowsim::scene::parse_job_document(
            R"({"fidelity": "dem_coarse", "scene": {"device": "finger_spoon"}})");
        ASSERT_TRUE(spec.ok());
        const double r0 = spec.value().scene.analytic.finger_spoon.geometry.cam_base_radius_mm;
        EXPECT_NEAR(inner, r0 * 1e-3 - roller, 1e-9);
        EXPECT_NEAR(outer, dimension(e, "groove_outer_radius_mm") * 1e-3 + roller, 1e-9);
        EXPECT_EQ(e.parts[n0].motion.rotation_angle_rad(0.5),
                  e.parts[static_cast<std::size_t>(e.rotor_part)].motion.rotation_angle_rad(0.5));
        EXPECT_TRUE(lists(b.minimal, "cam groove and rollers"));
        EXPECT_FALSE(lists(e, "cam groove and rollers"));
        EXPECT_TRUE(lists(e, "cam rollers"));
        EXPECT_TRUE(lists(b.minimal, "drive shaft, bearings, frame"));
        EXPECT_TRUE(lists(e, "bearings, frame: carry no seed (the drive shaft is built)"));
    }
}

TEST(EveryPart, PickupFingerBuildsTheDriveShaftAndTheFramePlateBehindTheDisc) {
    const Built b = build("pickup_finger", 1);
    const std::vector<std::string> added{"drive_shaft", "frame_plate"};
    expect_additive(b, added);
    expect_behind_rotor(b, added);
    const MeterGeometry& e = b.every;
    const std::size_t n0 = b.minimal.parts.size();
    const MeterPart& disc = e.parts[static_cast<std::size_t>(e.rotor_part)];
    double r_disc = 0.0, r_frame = 0.0;
    for (const Vec3& v : disc.mesh.vertices())
        r_disc = std::max(r_disc, radial(e, v));
    for (const Vec3& v : e.parts[n0 + 1].mesh.vertices())
        r_frame = std::max(r_frame, radial(e, v));
    EXPECT_NEAR(r_frame, r_disc, 1e-9) << "the frame plate is as large as the disc";
    EXPECT_TRUE(lists(b.minimal, "frame, drive, shaft"));
    EXPECT_FALSE(lists(e, "frame, drive, shaft"));
}

} // namespace
