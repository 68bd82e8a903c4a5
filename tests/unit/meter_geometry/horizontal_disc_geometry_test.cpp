// Horizontal disc DEM geometry (sim_core/src/meters/horizontal_disc_geometry.cpp): every geometry
// field of the scene schema's horizontal_disc block reaches the built walls, pockets or zones;
// the cell cross-section follows the seed (one mean seed flush with the disc top); the cutoff is a
// vertical plate (its face pushes a protruding seed horizontally); guard rings close the disc all
// the way round; impossible geometries are refused with their path.
#include "sowsim/meters/meter_geometry.hpp"
#include "sowsim/meters/seed_shapes.hpp"
#include "sowsim/scene/job.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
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
