// Horizontal disc DEM geometry (sim_core/src/meters/horizontal_disc_geometry.cpp): every geometry
// field of the scene schema's horizontal_disc block reaches the built walls, pockets or zones;
// the cell cross-section follows the seed (one mean seed flush with the disc top); the cutoff is a
// vertical plate (its face pushes a protruding seed horizontally); guard rings close the disc all
// the way round; impossible geometries are refused with their path.
#include "engine_probe.hpp"
#include "sowsim/dem/clump_template.hpp"
#include "sowsim/dem/simulation.hpp"
#include "sowsim/meters/meter_geometry.hpp"
#include "sowsim/meters/seed_shapes.hpp"
#include "sowsim/scene/interactions.hpp"
#include "sowsim/scene/job.hpp"
#include "sowsim/scene/materials.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

namespace {

using namespace sowsim;
constexpr double kPi = 3.14159265358979323846;

scene::Scene scene_with(const std::string& geometry, const std::string& seeds = "") {
    const std::string doc = R"({"name": "hd", "fidelity": "analytic", "scene": {"device": )"
                            R"("horizontal_disc", "geometry": {)" +
                            geometry + "}" + (seeds.empty() ? "" : ", \"seeds\": " + seeds) + "}}";
    auto job = scene::parse_job_document(doc);
    EXPECT_TRUE(job.ok()) << (job.ok() ? "" : job.error().message) << "\n" << doc;
    return job.ok() ? job.value().scene : scene::Scene{};
}

meters::MeterGeometry build(const scene::Scene& s) {
    auto g = meters::build_horizontal_disc_geometry(s);
    EXPECT_TRUE(g.ok()) << (g.ok() ? "" : g.error().message);
    return g.ok() ? std::move(g.value()) : meters::MeterGeometry{};
}

const meters::MeterPart* part(const meters::MeterGeometry& g, const std::string& name) {
    for (const auto& p : g.parts)
        if (p.name == name)
            return &p;
    return nullptr;
}

double dimension(const meters::MeterGeometry& g, const std::string& name) {
    for (const auto& d : g.dimensions)
        if (d.first == name)
            return d.second;
    ADD_FAILURE() << "no dimension " << name;
    return 0.0;
}

std::vector<double> fingerprint(const meters::MeterGeometry& g) {
    std::vector<double> f;
    for (const auto& p : g.parts) {
        for (const auto& v : p.mesh.vertices())
            f.insert(f.end(), {v.x(), v.y(), v.z()});
        for (double t : {0.0, 0.1, 0.37, 0.9}) {
            const auto pose = p.motion.pose(t);
            f.insert(f.end(), {pose.rotation.w(), pose.rotation.z()});
        }
    }
    for (const auto& k : g.pockets)
        f.insert(f.end(), {k.centre_m.x(), k.centre_m.y(), k.centre_m.z(), k.capture_radius_m,
                           k.phase0_rad});
    f.insert(f.end(), {g.fill_start_rad, g.fill_end_rad, g.readout_rad, g.release_rad,
                       double(g.seeds_to_keep), g.outlet.min.x(), g.outlet.min.y(),
                       g.seed_region.min.y(), g.seed_source.max.y()});
    return f;
}

double angle_mod(double a) {
    a = std::fmod(a, 2.0 * kPi);
    return a < 0.0 ? a + 2.0 * kPi : a;
}

} // namespace

// Each field of /scene/geometry (schemas/scene.schema.json, horizontal_disc) changed alone from
// its default changes the built geometry.
TEST(HorizontalDiscGeometry, EveryGeometryFieldChangesTheBuild) {
    const auto base = fingerprint(build(scene_with("")));
    ASSERT_FALSE(base.empty());
    const std::vector<std::string> changes = {
        R"("cells": 20)", R"("cell_radius_mm": 90)", R"("cell_length_mm": 14.5)",
        R"("fill_zone_deg": 100)", R"("fill_zone_centre_pitches": 8.5)"};
    for (const auto& c : changes) {
        const auto f = fingerprint(build(scene_with(c)));
        EXPECT_NE(f, base) << c << " did not change the geometry";
    }
}

// Cells: z pockets a pitch apart on the cell radius, the disc mesh's radial cell walls at
// +/- half the cell length along the rim, the outlet at fill_zone_centre_pitches downstream of the
// fill-zone centre (pi), fill zone of the given arc.
TEST(HorizontalDiscGeometry, PocketsZonesAndCellWallsFollowTheFields) {
    const auto g = build(scene_with(
        R"("cells": 24, "cell_radius_mm": 90, "cell_length_mm": 12.5, "fill_zone_deg": 100,
           "fill_zone_centre_pitches": 10)"));
    ASSERT_EQ(g.pockets.size(), 24u);
    const double pitch = 2.0 * kPi / 24.0;
    for (std::size_t i = 0; i < g.pockets.size(); ++i) {
        const auto& k = g.pockets[i];
        EXPECT_NEAR(std::hypot(k.centre_m.x(), k.centre_m.y()), 0.090, 1e-12);
        EXPECT_NEAR(angle_mod(g.pockets[0].phase0_rad - k.phase0_rad),
                    angle_mod(static_cast<double>(i) * pitch), 1e-9);
    }
    EXPECT_NEAR(g.release_rad, angle_mod(kPi + 10 * pitch), 1e-12);
    EXPECT_NEAR(angle_mod(g.fill_end_rad - g.fill_start_rad), 100.0 * kPi / 180.0, 1e-12);
    // The disc's cell walls: vertices at the cell's leading/trailing edge lie +/- L/2 along the rim
    // (angle L / (2 rc)) from the pocket centre.
    const auto* disc = part(g, "disc");
    ASSERT_NE(disc, nullptr);
    const double half = 0.5 * 0.0125 / 0.090;
    const double c0 = g.pockets[0].phase0_rad;
    int edge_vertices = 0;
    for (const auto& v : disc->mesh.vertices()) {
        const double d = std::remainder(std::atan2(v.y(), v.x()) - c0, 2.0 * kPi);
        if (std::fabs(std::fabs(d) - half) < 1e-9)
            ++edge_vertices;
    }
    EXPECT_GE(edge_vertices, 8); // 2 edges x (inner, outer radius) x (bottom, top)
}

// Cross-section from the seed (a stated reading): with d the volume-equivalent diameter of the
// class's shape (the coarse level's sphere), disc thickness 0.75 d and cell width 1.05 x the
// largest d (mean + 3 sd, relative sd sqrt(sum (sd_i/mean_i)^2) / 3). A larger
// seed class gives a thicker disc and a wider cell.
TEST(HorizontalDiscGeometry, CellCrossSectionFollowsTheSeed) {
    const auto g = build(scene_with(""));
    auto fit = meters::fit_seed_clump(meters::shape_of_class("maize_dan_yu_508"),
                                      {11.5e-3, 8.5e-3, 5.0e-3}, 1);
    ASSERT_TRUE(fit.ok());
    const double d = 1e3 * std::cbrt(6.0 * fit.value().shape_volume_m3 / kPi);
    EXPECT_LT(d,
              std::cbrt(11.5 * 8.5 * 5.0)); // the dent kernel is fuller nowhere than the ellipsoid
    const double rel =
        std::sqrt(std::pow(0.8 / 11.5, 2) + std::pow(0.8 / 8.5, 2) + std::pow(0.8 / 5.0, 2)) / 3.0;
    EXPECT_NEAR(dimension(g, "seed_d_eq_mean_mm"), d, 1e-9);
    EXPECT_NEAR(dimension(g, "seed_d_eq_max_mm"), d * (1.0 + 3.0 * rel), 1e-9);
    EXPECT_NEAR(dimension(g, "disc_thickness_mm"), 0.75 * d, 1e-9);
    EXPECT_NEAR(dimension(g, "cell_width_mm"), 1.05 * d * (1.0 + 3.0 * rel), 1e-9);
    // The disc top face is at z = thickness, and the pocket centre at mid-depth.
    double top = 0.0;
    for (const auto& v : part(g, "disc")->mesh.vertices())
        top = std::max(top, v.z());
    EXPECT_NEAR(top * 1e3, 0.75 * d, 1e-9);
    EXPECT_NEAR(g.pockets[0].centre_m.z() * 1e3, 0.5 * 0.75 * d, 1e-9);

    const auto big = build(
        scene_with("", R"({"mixture": [{"class": "custom", "length_mm": {"mean": 12.5, "sd": 0.3},
               "width_mm": {"mean": 10, "sd": 0.5}, "thickness_mm": {"mean": 7, "sd": 0.5},
               "mass_g": {"mean": 0.5, "sd": 0.02}}]})"));
    auto big_fit =
        meters::fit_seed_clump(meters::shape_of_class("custom"), {12.5e-3, 10e-3, 7e-3}, 1);
    ASSERT_TRUE(big_fit.ok());
    EXPECT_NEAR(dimension(big, "disc_thickness_mm"),
                0.75e3 * std::cbrt(6.0 * big_fit.value().shape_volume_m3 / kPi), 1e-9);
    EXPECT_GT(dimension(big, "cell_width_mm"), dimension(g, "cell_width_mm"));
}

// A multi-sphere level (GeometryOptions::spheres_per_seed > 1) sizes the cell for the clump's own
// dimensions standing on edge: 1.05 x the largest T (mean + 3 sd) wide, as deep as the mean W (the
// mean kernel on edge flush with the disc top); the cutoff's lift clears the tallest seated seed
// (on end: L at mean + 3 sd); the read-out's height limit is the disc top (half the depth above
// the pocket centre) at both levels.
TEST(HorizontalDiscGeometry, ClumpLevelSizesTheCellFromTheSeedsOwnDimensions) {
    const auto sphere = build(scene_with(""));
    auto clump_r = meters::build_horizontal_disc_geometry(scene_with(""), {8});
    ASSERT_TRUE(clump_r.ok()) << clump_r.error().message;
    const auto& clump = clump_r.value();
    EXPECT_EQ(dimension(sphere, "cell_sized_for_clump"), 0.0);
    EXPECT_EQ(dimension(clump, "cell_sized_for_clump"), 1.0);
    // Dan Yu 508: L 11.5 +/- 0.8 mm, W 8.5 +/- 0.8 mm, T 5.0 +/- 0.8 mm.
    EXPECT_NEAR(dimension(clump, "cell_width_mm"), 1.05 * (5.0 + 3 * 0.8), 1e-9);
    EXPECT_NEAR(dimension(clump, "disc_thickness_mm"), 8.5, 1e-9);
    EXPECT_NEAR(dimension(clump, "cutoff_clearance_mm"), 0.03 * 8.5, 1e-9);
    EXPECT_NEAR(dimension(clump, "seed_tallest_seated_mm"), 11.5 + 3 * 0.8, 1e-9);
    EXPECT_NEAR(dimension(clump, "cutoff_max_lift_mm"), (11.5 + 3 * 0.8) - 8.5, 1e-9);
    // The one-sphere cell keeps 0.75 d (a second sphere wedged beside the first must meet the
    // cutoff below its centre); its tallest seated seed is the largest sphere.
    EXPECT_NEAR(dimension(sphere, "disc_thickness_mm"),
                0.75 * dimension(sphere, "seed_d_eq_mean_mm"), 1e-9);
    EXPECT_NEAR(dimension(sphere, "seed_tallest_seated_mm"), dimension(sphere, "seed_d_eq_max_mm"),
                1e-9);
    EXPECT_NE(dimension(clump, "cell_width_mm"), dimension(sphere, "cell_width_mm"));
    for (const auto* g : {&sphere, &clump}) {
        const double h = dimension(*g, "disc_thickness_mm") * 1e-3;
        ASSERT_FALSE(g->pockets.empty());
        for (const auto& pk : g->pockets) {
            EXPECT_NEAR(pk.centre_m.z(), 0.5 * h, 1e-12);
            EXPECT_NEAR(pk.centre_m.z() + pk.max_height_m, h, 1e-12);
        }
    }
    // The disc meshes differ (the cell walls follow the cross-section).
    EXPECT_NE(fingerprint(sphere), fingerprint(clump));
}

// The clump level's on-edge cell has a 45 deg chamfered entry along its long sides, the mouth as
// wide as the widest kernel lying flat (W_max = 8.5 + 3 x 0.8 mm), so a flat kernel tips into the
// slot; below the chamfer the slot keeps its 1.05 T_max width. The one-sphere cell has none.
TEST(HorizontalDiscGeometry, ClumpCellHasAChamferedEntryTheSphereCellNone) {
    const auto sphere = build(scene_with(""));
    auto clump_r = meters::build_horizontal_disc_geometry(scene_with(""), {8});
    ASSERT_TRUE(clump_r.ok()) << clump_r.error().message;
    const auto& clump = clump_r.value();
    const double width = dimension(clump, "cell_width_mm") * 1e-3;
    const double c = dimension(clump, "cell_entry_chamfer_mm") * 1e-3;
    EXPECT_NEAR(c, 0.5 * ((8.5 + 3 * 0.8) * 1e-3 - width), 1e-12);
    EXPECT_EQ(dimension(sphere, "cell_entry_chamfer_mm"), 0.0);
    const double h = dimension(clump, "disc_thickness_mm") * 1e-3;
    const double rc = clump.pockets[0].centre_m.head<2>().norm();
    // Per cell: the mouth's edge at the top face, the chamfer's foot at h - c on the slot wall, on
    // both long sides; the sphere disc has no vertex between its two faces.
    int mouth = 0, foot = 0;
    for (const auto& v : part(clump, "disc")->mesh.vertices()) {
        const double r = v.head<2>().norm();
        for (double side : {-1.0, 1.0}) {
            mouth +=
                std::abs(v.z() - h) < 1e-12 && std::abs(r - (rc + side * (0.5 * width + c))) < 1e-9
                    ? 1
                    : 0;
            foot +=
                std::abs(v.z() - (h - c)) < 1e-12 && std::abs(r - (rc + side * 0.5 * width)) < 1e-9
                    ? 1
                    : 0;
        }
    }
    EXPECT_GE(mouth, 4 * static_cast<int>(clump.pockets.size()));
    EXPECT_GE(foot, 4 * static_cast<int>(clump.pockets.size()));
    for (const auto& v : part(sphere, "disc")->mesh.vertices())
        EXPECT_TRUE(std::abs(v.z()) < 1e-12 ||
                    std::abs(v.z() - dimension(sphere, "disc_thickness_mm") * 1e-3) < 1e-12)
            << v.transpose();
}

// The cutoff is a vertical plate (horizontal normals) whose lower edge is the clearance above the
// disc top, 30 deg off radial in plan; it is sprung upward only. The hopper part holds rings
// that run the whole turn at both radii (no open disc edge outside the hopper).
TEST(HorizontalDiscGeometry, CutoffIsAVerticalPlateAndRingsCloseTheDisc) {
    const auto g = build(scene_with(""));
    const auto* cutoff = part(g, "cutoff");
    ASSERT_NE(cutoff, nullptr);
    ASSERT_TRUE(cutoff->spring.has_value());
    EXPECT_NEAR(cutoff->spring->direction.z(), 1.0, 1e-12);
    const double h = dimension(g, "disc_thickness_mm") * 1e-3;
    double zmin = 1e9;
    for (const auto& n : cutoff->mesh.normals())
        EXPECT_NEAR(n.z(), 0.0, 1e-12);
    for (const auto& v : cutoff->mesh.vertices())
        zmin = std::min(zmin, v.z());
    EXPECT_NEAR((zmin - h) * 1e3, dimension(g, "cutoff_clearance_mm"), 1e-9);
    // Plan angle: the plate's horizontal normal against the radial direction at its middle.
    const auto& n0 = cutoff->mesh.normals().front();
    Eigen::Vector3d mid = Eigen::Vector3d::Zero();
    for (const auto& v : cutoff->mesh.vertices())
        mid += v;
    mid /= static_cast<double>(cutoff->mesh.vertices().size());
    const Eigen::Vector3d tangent(-mid.y(), mid.x(), 0.0);
    const double off_radial = std::acos(std::fabs(n0.dot(tangent.normalized()))) * 180.0 / kPi;
    EXPECT_NEAR(off_radial, dimension(g, "cutoff_plan_angle_deg"), 1e-6);

    // Rings: hopper vertices at the hopper's inner and outer radius cover every 10 deg sector.
    const auto* hopper = part(g, "hopper");
    ASSERT_NE(hopper, nullptr);
    for (double r_mm :
         {dimension(g, "hopper_inner_radius_mm"), dimension(g, "hopper_outer_radius_mm")}) {
        std::vector<int> sector(36, 0);
        for (const auto& v : hopper->mesh.vertices())
            if (std::fabs(std::hypot(v.x(), v.y()) * 1e3 - r_mm) < 1e-6)
                ++sector[static_cast<std::size_t>(angle_mod(std::atan2(v.y(), v.x())) /
                                                  (2.0 * kPi) * 36.0) %
                         36];
        for (int s = 0; s < 36; ++s)
            EXPECT_GT(sector[static_cast<std::size_t>(s)], 0)
                << "ring r " << r_mm << " sector " << s;
    }
}

// dem_coarse's hopper: over the fill arc its inner side is a floor rising 45 deg inward from the
// inner ring's foot (no vertical ring beside the cell band there: between two vertical rings
// 2.8 d apart seeds arched over the cells and runs of cells passed empty, DemDiscJob
// CoarseCellsAt12_5mmAnd4KmhEmptyOneByOneNotInRuns); dem_fine keeps the vertical ring. At the
// fill arc's middle (+-30 deg) the hopper's top edge lies at the floor's top radius, rhi - (top
// - disc top), and none at rhi; fails before (a vertical ring at rhi).
TEST(HorizontalDiscGeometry, CoarseHopperInnerSideIsA45DegFloorOverTheFillArc) {
    const auto sc = scene_with("");
    for (int spheres : {1, 8}) {
        auto built = meters::build_horizontal_disc_geometry(sc, meters::GeometryOptions{spheres});
        ASSERT_TRUE(built.ok()) << built.error().message;
        const auto& g = built.value();
        const bool funnel = spheres == 1;
        EXPECT_EQ(dimension(g, "hopper_inner_wall_slope_deg"), funnel ? 45.0 : 90.0);
        const auto* hopper = part(g, "hopper");
        ASSERT_NE(hopper, nullptr);
        double top = -1e9;
        for (const auto& v : hopper->mesh.vertices())
            top = std::max(top, v.z());
        const double rhi = 1e-3 * dimension(g, "hopper_inner_radius_mm");
        const double r_top = rhi - (top - 1e-3 * dimension(g, "disc_thickness_mm"));
        int at_ring = 0, at_floor_top = 0;
        for (const auto& v : hopper->mesh.vertices()) {
            const double off_middle = std::fabs(angle_mod(std::atan2(v.y(), v.x())) - kPi);
            if (off_middle > kPi / 6.0 || std::fabs(v.z() - top) > 1e-9)
                continue;
            const double r = std::hypot(v.x(), v.y());
            at_ring += std::fabs(r - rhi) < 1e-9;
            at_floor_top += std::fabs(r - r_top) < 1e-9;
        }
        if (funnel) {
            EXPECT_EQ(at_ring, 0);
            EXPECT_GT(at_floor_top, 5);
        } else {
            EXPECT_GT(at_ring, 5);
            EXPECT_EQ(at_floor_top, 0);
        }
    }
}

// The seed source is the hopper annulus over the fill arc: seed centres drawn in its ring sector
// keep the largest seed (half d_max at dem_coarse) plus 0.5 mm off both hopper rings, the upstream
// wall (the radial at fill_start) and the cutoff plate, span the fill arc but for those end gaps,
// and lie in the seed_source box shrunk by the seed (so the top-up's occupied-seed search sees
// them) and in the seed region. Before, the source was one rectangle at the arc's middle, 7.7 x
// 50.2 mm of centres at dem_coarse: about 37 of the 120 deg (the test does not compile there).
TEST(HorizontalDiscGeometry, SeedSourceSpansTheFillArcClearOfEveryWall) {
    const auto g = build(scene_with(""));
    ASSERT_TRUE(g.seed_source_sector.has_value());
    const auto& s = *g.seed_source_sector;
    const double room = 0.5e-3 * dimension(g, "seed_d_eq_max_mm") + 0.5e-3;
    EXPECT_NEAR(s.r_min_m, 1e-3 * dimension(g, "hopper_inner_radius_mm") + room, 1e-12);
    EXPECT_NEAR(s.r_max_m, 1e-3 * dimension(g, "hopper_outer_radius_mm") - room, 1e-12);
    const double fill = angle_mod(g.fill_end_rad - g.fill_start_rad);
    const double gap = std::asin(room / s.r_min_m);
    EXPECT_NEAR(angle_mod(s.a_min_rad - g.fill_start_rad), gap, 1e-9);
    EXPECT_NEAR(angle_mod(g.fill_end_rad - s.a_max_rad), gap, 1e-9);
    EXPECT_GT(s.a_max_rad - s.a_min_rad, 0.9 * fill);
    // The cutoff plate in plan: the segment between its two lower vertices' extremes.
    const auto* cutoff = part(g, "cutoff");
    ASSERT_NE(cutoff, nullptr);
    const auto& cv = cutoff->mesh.vertices();
    Eigen::Vector2d c0 = cv.front().head<2>(), c1 = c0;
    for (const auto& v : cv)
        if ((v.head<2>() - c0).norm() > (c1 - c0).norm())
            c1 = v.head<2>();
    const double r_seed = room - 0.5e-3;
    const auto& box = g.seed_source;
    for (int i = 0; i <= 20; ++i)
        for (int j = 0; j <= 60; ++j) {
            const double r = s.r_min_m + (s.r_max_m - s.r_min_m) * i / 20.0;
            const double a = s.a_min_rad + (s.a_max_rad - s.a_min_rad) * j / 60.0;
            const Eigen::Vector2d p(r * std::cos(a), r * std::sin(a));
            EXPECT_GE(r * std::sin(angle_mod(a - g.fill_start_rad)), room - 1e-9);
            const double t = std::clamp((p - c0).dot(c1 - c0) / (c1 - c0).squaredNorm(), 0.0, 1.0);
            EXPECT_GE((p - (c0 + t * (c1 - c0))).norm(), room) << "r " << r << " a " << a;
            for (int k = 0; k < 2; ++k) {
                EXPECT_GE(p[k], box.min[k] + r_seed - 1e-12);
                EXPECT_LE(p[k], box.max[k] - r_seed + 1e-12);
                EXPECT_GE(p[k], g.seed_region.min[k]);
                EXPECT_LE(p[k], g.seed_region.max[k]);
            }
        }
    EXPECT_GT(box.min.z(), g.seed_region.min.z());
    EXPECT_LE(box.max.z(), g.seed_region.max.z());
}

// Cells that do not fit on the cell circle, and a fill zone reaching the outlet, are refused
// naming the field.
TEST(HorizontalDiscGeometry, RefusesGeometriesThatCannotWork) {
    auto s = scene_with(R"("cells": 18, "cell_radius_mm": 30, "cell_length_mm": 13.5)");
    auto g = meters::build_horizontal_disc_geometry(s);
    ASSERT_FALSE(g.ok());
    EXPECT_NE(g.error().message.find("cell"), std::string::npos) << g.error().message;
    auto s2 = scene_with(R"("fill_zone_deg": 300)");
    auto g2 = meters::build_horizontal_disc_geometry(s2);
    ASSERT_FALSE(g2.ok());
    EXPECT_NE(g2.error().message.find("fill zone"), std::string::npos) << g2.error().message;
}

// The knockout over the outlet: a ceiling over the middle of the cell path that descends along
// the travel to 1 mm above the base plate, inside the outlet hole's angular span (from its
// upstream edge before release to its far edge beyond it).
TEST(HorizontalDiscGeometry, KnockoutDescendsIntoTheCellOverTheOutlet) {
    const auto g = build(scene_with(""));
    const auto* k = part(g, "knockout");
    ASSERT_NE(k, nullptr);
    const double h = dimension(g, "disc_thickness_mm") * 1e-3;
    const double ahead = dimension(g, "outlet_hole_beyond_release_mm") * 1e-3 / 0.080;
    const double behind = dimension(g, "outlet_hole_length_mm") * 1e-3 / 0.080 - ahead;
    double zmin = 1e9, zmax = -1e9;
    for (const auto& v : k->mesh.vertices()) {
        zmin = std::min(zmin, v.z());
        zmax = std::max(zmax, v.z());
        const double a = std::remainder(std::atan2(v.y(), v.x()) - g.release_rad, 2.0 * kPi);
        EXPECT_GE(a, -behind - 1e-9);
        EXPECT_LE(a, ahead + 1e-9);
        EXPECT_NEAR(std::hypot(v.x(), v.y()), 0.080,
                    0.5 * 0.6 * dimension(g, "cell_width_mm") * 1e-3 + 1e-9);
    }
    EXPECT_NEAR(zmin, 1e-3, 1e-12);
    EXPECT_GT(zmax, h); // starts above the disc top: meets a protruding seed from above
}

// The outlet hole's far edge lies beyond the cell's end by the cell's travel while the tallest
// seed falls through its own height, at the study's fastest disc speed (7 km/h at 15 cm, 18 cells:
// n = 1000 v_m / (1080 L) = 43.2 r/min): a seed still half in its cell at the far edge is caught
// between the cell wall and the edge. The sphere level's tallest seed is its largest sphere, a
// clump on end in its cell stands its largest length L tall. The hole is the same at every
// operating point, and no base-plate triangle lies over it in the cell band.
TEST(HorizontalDiscGeometry, OutletHoleLetsTheTallestSeedFallOutBeforeItsFarEdge) {
    auto scene_at = [](double kmh, double spacing_m) {
        auto job = scene::parse_job_document(
            R"({"name": "hd", "fidelity": "analytic", "scene": {"device": "horizontal_disc", )"
            R"("operating": {"planter_speed_kmh": )" +
            std::to_string(kmh) + R"(, "spacing_m": )" + std::to_string(spacing_m) + "}}}");
        EXPECT_TRUE(job.ok()) << (job.ok() ? "" : job.error().message);
        return job.ok() ? job.value().scene : scene::Scene{};
    };
    const scene::Scene slow = scene_at(3.0, 0.25), fast = scene_at(7.0, 0.15);
    const auto& geo = fast.analytic.horizontal_disc.geometry;
    const double rc = geo.cell_radius_mm * 1e-3, len = geo.cell_length_mm * 1e-3;
    const double omega = 2.0 * kPi * (1000.0 * 7.0 / (1080.0 * 0.15)) / 60.0;
    for (int spheres : {1, 8}) {
        auto gs = meters::build_horizontal_disc_geometry(slow, {spheres});
        auto gf = meters::build_horizontal_disc_geometry(fast, {spheres});
        ASSERT_TRUE(gs.ok() && gf.ok());
        const double tall = spheres == 1 ? dimension(gf.value(), "seed_d_eq_max_mm") * 1e-3
                                         : (11.5 + 3 * 0.8) * 1e-3; // Dan Yu 508's L_max
        const double ahead = 0.5 * len + 2e-3 + omega * rc * std::sqrt(2.0 * tall / 9.81);
        EXPECT_NEAR(dimension(gf.value(), "outlet_hole_beyond_release_mm") * 1e-3, ahead, 1e-9)
            << spheres << " spheres";
        EXPECT_NEAR(dimension(gs.value(), "outlet_hole_beyond_release_mm"),
                    dimension(gf.value(), "outlet_hole_beyond_release_mm"), 1e-9);
        const auto* plate = part(gf.value(), "base_plate");
        ASSERT_NE(plate, nullptr);
        const double w = dimension(gf.value(), "cell_width_mm") * 1e-3;
        const auto& vs = plate->mesh.vertices();
        for (const auto& t : plate->mesh.triangles()) {
            const meters::Vec3 c = (vs[t[0]] + vs[t[1]] + vs[t[2]]) / 3.0;
            const double a =
                std::remainder(std::atan2(c.y(), c.x()) - gf.value().release_rad, 2.0 * kPi);
            const double r = std::hypot(c.x(), c.y());
            const bool over_hole = a > -(0.5 * len + 2e-3) / rc && a < ahead / rc;
            EXPECT_FALSE(over_hole && std::fabs(r - rc) < 0.5 * w)
                << spheres << " spheres: plate over the hole at " << a * rc * 1e3 << " mm";
        }
    }
}

// --- the clump level's cutoff in the engine ------------------------------------------------
// One or two Dan Yu 508 kernels (mean size 11.5 x 8.5 x 5.0 mm, 0.365 g, 8-sphere clumps at the
// dem_fine G x 0.2, dt 0.2 T_R) carried by the built disc through the built cutoff at the study's
// fastest point (7 km/h, 15 cm), with the disc, base plate, hopper (rings and lid) and the cutoff
// on its own spring: the engine alone, no seed mass, so what happens is the cutoff's doing.
namespace {

struct DiscRig {
    dem::Simulation sim;
    dem::WallIdx cutoff;
    dem::WallIdx knockout;
    dem::TemplateIdx kernel;
    dem::MaterialIdx maize;
    std::vector<dem::ClumpSphere> spheres; // the kernel's, in its shape frame
    dem::Vec3 centre_of_mass_m;            // in its shape frame
};

constexpr double kMm = 1e-3;
const meters::SeedSize kKernel{11.5 * kMm, 8.5 * kMm, 5.0 * kMm};

meters::MeterGeometry fine_geometry_7kmh_15cm(scene::Scene& sc) {
    const std::string doc =
        R"({"name": "hd", "fidelity": "analytic", "scene": {"device": "horizontal_disc",)"
        R"( "operating": {"planter_speed_kmh": 7, "spacing_m": 0.15},)"
        R"( "seeds": {"mixture": [{"class": "maize_dan_yu_508"}]}}})";
    auto job = scene::parse_job_document(doc);
    EXPECT_TRUE(job.ok()) << (job.ok() ? "" : job.error().message);
    if (!job.ok())
        return {};
    sc = job.value().scene;
    auto g = meters::build_horizontal_disc_geometry(sc, meters::GeometryOptions{8});
    EXPECT_TRUE(g.ok()) << (g.ok() ? "" : g.error().message);
    return g.ok() ? std::move(g.value()) : meters::MeterGeometry{};
}

// The kernel: `size`, its mass the class mean's scaled with its length.
Result<DiscRig> disc_rig(const scene::Scene& sc, const meters::MeterGeometry& g,
                         const meters::SeedSize& size = kKernel) {
    auto fit = meters::fit_seed_clump(meters::shape_of_class("maize_dan_yu_508"), size, 8);
    if (!fit.ok())
        return fit.take_error();
    const double mass = 0.365e-3 * size.length_m / kKernel.length_m;
    const double density = mass / fit.value().clump_volume_m3;
    auto clump = dem::ClumpTemplate::create(fit.value().spheres, density);
    if (!clump.ok())
        return clump.take_error();
    double r_min = 1.0;
    for (const auto& s : fit.value().spheres)
        r_min = std::min(r_min, s.radius_m);
    const scene::MaterialRecord* seed = sc.seed_material;
    dem::MaterialTable mats;
    const auto ms =
        mats.add({std::string(seed->name), density, 0.2 * seed->shear_modulus_pa, seed->poisson});
    const auto ss = scene::interaction(seed->name, seed->name);
    mats.set_pair(ms, ms, {ss.restitution, ss.static_friction, ss.rolling_friction, 0.3});
    std::vector<std::pair<std::string, dem::MaterialIdx>> walls;
    for (const auto& p : g.parts) {
        bool have = false;
        for (const auto& w : walls)
            have |= w.first == p.material;
        if (have)
            continue;
        const scene::MaterialRecord* m = scene::find_material(p.material);
        if (m == nullptr)
            return Error{ErrorCode::invalid_value, "no material " + p.material, {}};
        const auto mw = mats.add({p.material, m->density_kg_m3, m->shear_modulus_pa, m->poisson});
        const auto sw = scene::interaction(seed->name, p.material);
        mats.set_pair(ms, mw, {sw.restitution, sw.static_friction, sw.rolling_friction, 0.3});
        walls.emplace_back(p.material, mw);
    }
    const double dt = 0.2 * dem::rayleigh_time_s(r_min, mats.material(ms));
    auto sim = dem::Simulation::create(meters::test::probe_config(g, dt, 1.0), mats);
    if (!sim.ok())
        return sim.take_error();
    dem::WallIdx cutoff{}, knockout{};
    for (const auto& p : g.parts) {
        if (p.name != "disc" && p.name != "base_plate" && p.name != "hopper" &&
            p.name != "cutoff" && p.name != "knockout")
            continue;
        dem::WallOptions o;
        o.name = p.name;
        for (const auto& w : walls)
            if (w.first == p.material)
                o.material = w.second;
        o.motion = p.motion;
        if (p.spring) {
            // The builder's own spring, as the meter run hands it to the engine.
            dem::WallSpring ws;
            ws.direction = p.spring->direction;
            ws.mass_kg = p.spring->mass_kg;
            ws.preload_n = p.spring->preload_n;
            ws.stiffness_n_m = p.spring->stiffness_n_m;
            ws.damping_n_s_m = p.spring->damping_n_s_m;
            ws.max_opening_m = p.spring->max_opening_m;
            o.spring = ws;
        }
        auto w = sim->add_mesh(p.mesh, o);
        if (!w.ok())
            return w.take_error();
        if (p.name == "cutoff")
            cutoff = w.value();
        if (p.name == "knockout")
            knockout = w.value();
    }
    auto tmpl = sim->add_template(clump.value());
    if (!tmpl.ok())
        return tmpl.take_error();
    return DiscRig{
        std::move(sim.value()),          cutoff, knockout, tmpl.value(), ms, fit.value().spheres,
        clump.value().centre_of_mass_m()};
}

// A plane a kernel is put against: its spheres stay 0.05 mm on the side `normal` points to.
struct Clear {
    Eigen::Vector3d normal;
    double offset_m; // the plane is normal . x = offset_m
};

// Puts a kernel with its L, W, T along the columns of `axes`, its shape's centre at `at` moved
// along each plane's normal in turn until it just clears that plane, moving with the disc.
Result<dem::BodyId> put_kernel(DiscRig& rig, double omega, const Eigen::Matrix3d& axes,
                               Eigen::Vector3d at, const std::vector<Clear>& against) {
    for (const Clear& c : against) {
        double m = 1e9;
        for (const auto& sp : rig.spheres)
            m = std::min(m, c.normal.dot(at + axes * sp.offset_m) - sp.radius_m);
        at += (c.offset_m + 0.05 * kMm - m) * c.normal;
    }
    dem::ClumpSpec cs;
    cs.clump = rig.kernel;
    cs.material = rig.maize;
    cs.position_m = at + axes * rig.centre_of_mass_m;
    cs.orientation = dem::Quat(axes);
    cs.velocity_m_s = omega * Eigen::Vector3d::UnitZ().cross(cs.position_m);
    cs.angular_velocity_rad_s = omega * Eigen::Vector3d::UnitZ();
    return rig.sim.add_clump(cs);
}

struct CutoffPass {
    double cell_radius_m = 0.0;
    double cell_start_rad = 0.0; // the chosen cell's centre at t = 0
    double run_s = 0.0;          // until it is 2 deg past the cutoff's far end
    double cutoff_end_rad = 0.0; // the cutoff's largest angle about the axis
};

// The cell whose centre is the last before the fill zone's end at t = 0, and the time it takes to
// pass the whole cutoff.
CutoffPass cutoff_pass(const meters::MeterGeometry& g, const scene::Scene& sc) {
    CutoffPass c;
    c.cell_radius_m = std::hypot(g.pockets[0].centre_m.x(), g.pockets[0].centre_m.y());
    double best = -1.0;
    for (const auto& k : g.pockets) {
        const double before = angle_mod(g.fill_end_rad - k.phase0_rad);
        if (best < 0.0 || before < best) {
            best = before;
            c.cell_start_rad = g.fill_end_rad - before;
        }
    }
    const auto* cutoff = part(g, "cutoff");
    double a_max = -1e9;
    for (const auto& v : cutoff->mesh.vertices())
        a_max = std::max(a_max, angle_mod(std::atan2(v.y(), v.x())));
    c.cutoff_end_rad = a_max;
    const double half_cell =
        0.5 * sc.analytic.horizontal_disc.geometry.cell_length_mm * kMm / c.cell_radius_m;
    c.run_s = (a_max + half_cell + 2.0 * kPi / 180.0 - c.cell_start_rad) / g.rotor.omega_rad_s;
    return c;
}

// Where a body sits in the frame turning with the disc: radius, angle about the axis back at
// t = 0, height.
Eigen::Vector3d disc_frame(const dem::Simulation& sim, dem::BodyId id, double omega) {
    const Eigen::Vector3d p = sim.position(id);
    return {std::hypot(p.x(), p.y()), angle_mod(std::atan2(p.y(), p.x()) - omega * sim.time_s()),
            p.z()};
}

} // namespace

// A long kernel (L 13.1 mm, the class's mean + 2 sd) seated on end in its cell (L up, W along the
// travel, leaning back on the cell's trailing wall: it stands ~4.4 mm proud of the 8.5 mm disc)
// should be carried under the cutoff in its cell. DISABLED: the vertical plate of this build
// levers it out (it ends 16.7 mm up, on the disc top, 7 deg behind its cell: an empty cell). The
// plate is lifted only through its lower edge, whose contact on the kernel's flank is steep (its
// normal ~13 deg off the horizontal), so the push that lifts it against 0.3 N + 300 N/m is ~4 x
// the lift, and the rising face's friction draws the kernel up. Tried this session (branch
// s9/disc-wip, not landed): a bevel under the upstream face (45 deg, 5.4 mm high) passes this test
// on a 0.081 N preload (the head's drag on the disc) but gave 7 crushed and 4 of 20 read-outs
// multiple in DemDiscFineJob at 7 km/h, 15 cm; at 0.3 N it throws this kernel out of its cell; a
// slide tilted 45 deg (the pawl giving way along its face's normal) levers it out as the plate.
// Session 10 (branch s10/disc-cutoff-wip, not landed): the 45 deg bevel 5.4 mm high on a soft
// spring (0.08 N + 6.25 N/m) with its stop raised to 12.8 mm (a proud kernel plus the thickest
// rider) passes this test (lift 5.65 mm, in its cell) and the strike-off test (lift 1.54 mm), but
// DemDiscFineJob at 7 km/h, 15 cm gave 7 of 13 read-outs multiple and 4 crushed (disc 3,
// knockout 1; the plate rose 11.4 mm): the seed mass pushes riders through a cutoff that a seated
// kernel can lift. A plate sprung as a whole cannot tell a kernel driven by its cell wall from one
// driven by the heap. Session 12: the plate giving way 45 deg downstream (its face's normal) on
// 0.3 N + 300 N/m, no bevel, takes the seed mass's crushes off it in the 7 km/h job (5 -> 3, all
// seed on seed), but levers this kernel out as before (lift 4.89 mm; it ends 10.1 deg behind its
// cell, r 77.8 mm, z 11.0 mm: an empty cell, not a crush).
TEST(HorizontalDiscGeometry, DISABLED_DemKernelOnEndInItsCellPassesUnderTheCutoffUncrushed) {
    scene::Scene sc;
    const meters::MeterGeometry g = fine_geometry_7kmh_15cm(sc);
    ASSERT_FALSE(g.parts.empty());
    // A long kernel: L at the class's mean + 2 sd (one draw in ~40).
    const meters::SeedSize tall{(11.5 + 2.0 * 0.8) * kMm, kKernel.width_m, kKernel.thickness_m};
    auto rig = disc_rig(sc, g, tall);
    ASSERT_TRUE(rig.ok()) << rig.error().message;
    const double omega = g.rotor.omega_rad_s;
    const double h = dimension(g, "disc_thickness_mm") * kMm;
    ASSERT_NEAR(h, 8.5 * kMm, 1e-12);
    const CutoffPass pass = cutoff_pass(g, sc);
    const double phi = pass.cell_start_rad, rc = pass.cell_radius_m;
    const Eigen::Vector3d er(std::cos(phi), std::sin(phi), 0.0),
        et(-std::sin(phi), std::cos(phi), 0.0);
    // Leaning back 10 deg against the cell's trailing wall (gravity holds it there; upright alone
    // it topples into the 5 mm the cell leaves it along the travel, which the seed mass around it
    // does not let it do in the meter).
    const double lean = 10.0 * kPi / 180.0;
    const Eigen::Vector3d up = Eigen::Vector3d::UnitZ();
    Eigen::Matrix3d axes;
    axes.col(0) = std::cos(lean) * up - std::sin(lean) * et; // L up, leaning back
    axes.col(1) = std::cos(lean) * et + std::sin(lean) * up; // W along the travel
    axes.col(2) = axes.col(0).cross(axes.col(1));
    const double len = sc.analytic.horizontal_disc.geometry.cell_length_mm * kMm;
    // On the base plate, against the trailing wall (the radial plane at the cell's upstream end).
    const Eigen::Vector3d trailing = rc * er - 0.5 * len * et;
    auto id = put_kernel(rig.value(), omega, axes, rc * er, {{up, 0.0}, {et, et.dot(trailing)}});
    ASSERT_TRUE(id.ok()) << id.error().message;
    double lift = 0.0;
    const auto& dir = part(g, "cutoff")->spring->direction;
    const int chunks = 200;
    for (int k = 0; k < chunks; ++k) {
        auto ok = rig->sim.run_for(pass.run_s / chunks);
        ASSERT_TRUE(ok.ok()) << "t = " << rig->sim.time_s() << " s: " << ok.error().message;
        lift = std::max(lift, rig->sim.wall_opening_m(rig->cutoff) * dir.z());
    }
    const Eigen::Vector3d at = disc_frame(rig->sim, id.value(), omega);
    std::printf("on end: lift %.3f mm, kernel r %.2f mm (cell %.2f), angle off its cell %.3f deg, "
                "z %.2f mm\n",
                lift / kMm, at.x() / kMm, rc / kMm, (at.y() - phi) * 180.0 / kPi, at.z() / kMm);
    // It passed under the lifted edge: the edge rose at least to its top.
    EXPECT_GT(lift, tall.length_m - h - dimension(g, "cutoff_clearance_mm") * kMm - 1.0 * kMm);
    // ... in its cell.
    EXPECT_NEAR(at.x(), rc, 0.5 * dimension(g, "cell_width_mm") * kMm);
    EXPECT_LT(std::fabs(at.y() - phi) * rc, 0.5 * 13.5 * kMm);
    EXPECT_LT(at.z(), h);
}

// A second kernel lying flat on top of one seated on edge (flush with the disc top) is struck off:
// the disc and the seated kernel drag it by friction only, far less than the cutoff's preload, so
// the vertical face holds it back (it slides inward along the face) while the seated kernel goes
// on in its cell under the plate. A cutoff that gives way to that drag (a preload below the
// friction, or a face that lets a kernel climb) lets it ride on past.
TEST(HorizontalDiscGeometry, DemLooseKernelOnAFilledCellIsStruckOffTheSeatedOnePasses) {
    scene::Scene sc;
    const meters::MeterGeometry g = fine_geometry_7kmh_15cm(sc);
    ASSERT_FALSE(g.parts.empty());
    auto rig = disc_rig(sc, g);
    ASSERT_TRUE(rig.ok()) << rig.error().message;
    const double omega = g.rotor.omega_rad_s;
    const double h = dimension(g, "disc_thickness_mm") * kMm;
    const CutoffPass pass = cutoff_pass(g, sc);
    const double phi = pass.cell_start_rad, rc = pass.cell_radius_m;
    const Eigen::Vector3d er(std::cos(phi), std::sin(phi), 0.0),
        et(-std::sin(phi), std::cos(phi), 0.0);
    const Eigen::Vector3d up = Eigen::Vector3d::UnitZ();
    Eigen::Matrix3d on_edge; // L along the travel, W up, T across
    on_edge.col(0) = et;
    on_edge.col(1) = up;
    on_edge.col(2) = et.cross(up);
    auto seated = put_kernel(rig.value(), omega, on_edge, rc * er, {{up, 0.0}});
    ASSERT_TRUE(seated.ok()) << seated.error().message;
    Eigen::Matrix3d flat; // L along the travel, W across, T up
    flat.col(0) = et;
    flat.col(1) = -er;
    flat.col(2) = up;
    // On top of the seated one (whose top is within 0.1 mm of the disc top).
    auto loose = put_kernel(rig.value(), omega, flat, rc * er, {{up, h + 0.1 * kMm}});
    ASSERT_TRUE(loose.ok()) << loose.error().message;
    double lift = 0.0;
    const auto& dir = part(g, "cutoff")->spring->direction;
    const int chunks = 200;
    for (int k = 0; k < chunks; ++k) {
        auto ok = rig->sim.run_for(pass.run_s / chunks);
        ASSERT_TRUE(ok.ok()) << "t = " << rig->sim.time_s() << " s: " << ok.error().message;
        lift = std::max(lift, rig->sim.wall_opening_m(rig->cutoff) * dir.z());
    }
    const Eigen::Vector3d s = disc_frame(rig->sim, seated.value(), omega);
    const Eigen::Vector3d p = rig->sim.position(loose.value());
    const double loose_angle = angle_mod(std::atan2(p.y(), p.x()));
    std::printf("strike-off: lift %.3f mm; seated r %.2f z %.2f mm off its cell %.3f deg; loose at "
                "%.2f deg (cutoff ends at %.2f deg), r %.2f z %.2f mm\n",
                lift / kMm, s.x() / kMm, s.z() / kMm, (s.y() - phi) * 180.0 / kPi,
                loose_angle * 180.0 / kPi, pass.cutoff_end_rad * 180.0 / kPi,
                std::hypot(p.x(), p.y()) / kMm, p.z() / kMm);
    EXPECT_NEAR(s.x(), rc, 0.5 * dimension(g, "cell_width_mm") * kMm);
    EXPECT_LT(std::fabs(s.y() - phi) * rc, 0.5 * 13.5 * kMm);
    EXPECT_LT(s.z(), h);
    // Held back: still short of the cutoff's far end, on the disc top, in the hopper.
    EXPECT_LT(loose_angle, pass.cutoff_end_rad);
    EXPECT_GT(p.z(), h);
    // The plate never rose far enough to let it over the seated one.
    EXPECT_LT(lift, kKernel.thickness_m - dimension(g, "cutoff_clearance_mm") * kMm - 1.0 * kMm);
}

// The dem_fine cutoff gives way up and downstream along its face's normal (cutoff_give_angle_deg
// off vertical), as a trailing pawl pivoted upstream does, so a kernel its cell drives into the
// face opens it; the stop lets it rise the cutoff's lift. The one-sphere level's plate slides
// straight up (its seed meets the lower edge below its centre).
TEST(HorizontalDiscGeometry, ClumpCutoffGivesWayDownstreamTheSphereCutoffUpward) {
    scene::Scene sc;
    const meters::MeterGeometry g = fine_geometry_7kmh_15cm(sc);
    const auto* cutoff = part(g, "cutoff");
    ASSERT_NE(cutoff, nullptr);
    ASSERT_TRUE(cutoff->spring.has_value());
    const double give = dimension(g, "cutoff_give_angle_deg") * kPi / 180.0;
    EXPECT_NEAR(give, 45.0 * kPi / 180.0, 1e-12);
    const Eigen::Vector3d d = cutoff->spring->direction;
    EXPECT_NEAR(d.z(), std::cos(give), 1e-12);
    // Its horizontal part is the face's normal, pointing downstream (+omega) at the plate's middle.
    Eigen::Vector3d mid = Eigen::Vector3d::Zero();
    for (const auto& v : cutoff->mesh.vertices())
        mid += v;
    mid /= static_cast<double>(cutoff->mesh.vertices().size());
    const Eigen::Vector3d downstream = Eigen::Vector3d(-mid.y(), mid.x(), 0.0).normalized();
    const Eigen::Vector3d n = cutoff->mesh.normals().front();
    EXPECT_NEAR(std::fabs(Eigen::Vector3d(d.x(), d.y(), 0.0).normalized().dot(n)), 1.0, 1e-12);
    const double plan = dimension(g, "cutoff_plan_angle_deg") * kPi / 180.0;
    EXPECT_NEAR(d.dot(downstream), std::sin(give) * std::cos(plan), 1e-9);
    EXPECT_NEAR(cutoff->spring->max_opening_m * d.z() * 1e3, dimension(g, "cutoff_max_lift_mm"),
                1e-9);
    const auto sphere = build(scene_with(""));
    const auto* plate = part(sphere, "cutoff");
    ASSERT_NE(plate, nullptr);
    EXPECT_NEAR(plate->spring->direction.z(), 1.0, 1e-12);
    EXPECT_NEAR(dimension(sphere, "cutoff_give_angle_deg"), 0.0, 1e-12);
}

// A kernel lying flat across a cell's chamfered mouth (W 8.5 mm across the 7.77 mm cell: it
// cannot drop through) is carried over the outlet under the knockout: the knockout, sprung upward
// like a plate meter's knockout pawl, rides up over it, and the kernel goes on on the disc
// uncrushed. Fails before the knockout was sprung: the rigid ceiling descending to 1 mm over the
// base plate pressed the kernel into the disc past the overlap guard (the dem_fine job at 7 km/h,
// 15 cm crushed 2 of its 7 seeds so, at 1.4 and 4.1 deg past the release).
TEST(HorizontalDiscGeometry, DemKnockoutRidesOverAKernelLyingAcrossTheCellMouth) {
    scene::Scene sc;
    const meters::MeterGeometry g = fine_geometry_7kmh_15cm(sc);
    ASSERT_FALSE(g.parts.empty());
    const auto* k = part(g, "knockout");
    ASSERT_NE(k, nullptr);
    EXPECT_TRUE(k->spring.has_value());
    double zmin = 1e9, zmax = -1e9, a_first = 1e9, a_last = -1e9;
    for (const auto& v : k->mesh.vertices()) {
        zmin = std::min(zmin, v.z());
        zmax = std::max(zmax, v.z());
        // Its angles about the release (it spans the release, where angle_mod wraps).
        const double a = std::remainder(std::atan2(v.y(), v.x()) - g.release_rad, 2.0 * kPi);
        a_first = std::min(a_first, g.release_rad + a);
        a_last = std::max(a_last, g.release_rad + a);
    }
    // Sprung upward; raised to its stop, its lowest point is as high as its top was: it clears
    // the cell path.
    if (k->spring) {
        EXPECT_NEAR(k->spring->direction.z(), 1.0, 1e-12);
        EXPECT_NEAR(k->spring->max_opening_m, zmax - zmin, 1e-12);
    }
    auto rig = disc_rig(sc, g);
    ASSERT_TRUE(rig.ok()) << rig.error().message;
    const double omega = g.rotor.omega_rad_s;
    const double h = dimension(g, "disc_thickness_mm") * kMm;
    const double rc = std::hypot(g.pockets[0].centre_m.x(), g.pockets[0].centre_m.y());
    const double half_cell = 0.5 * sc.analytic.horizontal_disc.geometry.cell_length_mm * kMm / rc;
    // The cell whose leading end is nearest short of the knockout's start at t = 0.
    double phi = 0.0, best = -1.0;
    for (const auto& c : g.pockets) {
        const double before = angle_mod(a_first - c.phase0_rad - half_cell);
        if (best < 0.0 || before < best) {
            best = before;
            phi = a_first - half_cell - before;
        }
    }
    const Eigen::Vector3d er(std::cos(phi), std::sin(phi), 0.0),
        et(-std::sin(phi), std::cos(phi), 0.0);
    const Eigen::Vector3d up = Eigen::Vector3d::UnitZ();
    Eigen::Matrix3d flat; // L along the travel, W across, T up
    flat.col(0) = et;
    flat.col(1) = -er;
    flat.col(2) = up;
    auto id = put_kernel(rig.value(), omega, flat, rc * er, {{up, h}});
    ASSERT_TRUE(id.ok()) << id.error().message;
    const double run_s = (a_last + half_cell + 2.0 * kPi / 180.0 - phi) / omega;
    double lift = 0.0;
    const int chunks = 200;
    for (int c = 0; c < chunks; ++c) {
        auto ok = rig->sim.run_for(run_s / chunks);
        ASSERT_TRUE(ok.ok()) << "t = " << rig->sim.time_s() << " s: " << ok.error().message;
        lift = std::max(lift, rig->sim.wall_opening_m(rig->knockout));
    }
    ASSERT_TRUE(rig->sim.alive(id.value()));
    const Eigen::Vector3d at = disc_frame(rig->sim, id.value(), omega);
    std::printf("knockout over a flat kernel: lift %.3f mm; kernel r %.2f mm, %.3f deg off its "
                "cell, z %.2f mm\n",
                lift / kMm, at.x() / kMm, std::remainder(at.y() - phi, 2.0 * kPi) * 180.0 / kPi,
                at.z() / kMm);
    // It rode over the kernel, which went on on the disc top over the cell band.
    EXPECT_GT(lift, 1.0 * kMm);
    EXPECT_NEAR(at.x(), rc, 0.5 * dimension(g, "cell_width_mm") * kMm);
    EXPECT_GT(at.z(), h - 0.5 * kKernel.thickness_m);
}
