// Finger-spoon DEM geometry (sim_core/src/meters/finger_spoon_geometry.cpp): every geometry field
// reaches the built walls, pockets sit where the spoons are, the fingers carry the groove and the
// spring, the STL export reads back, and impossible geometries are refused with their path.
#include "engine_probe.hpp"

#include "sowsim/analytic/kinematics.hpp"
#include "sowsim/dem/simulation.hpp"
#include "sowsim/geometry/stl.hpp"
#include "sowsim/meters/meter_geometry.hpp"
#include "sowsim/meters/one_sphere_seed.hpp"
#include "sowsim/meters/seed_shapes.hpp"
#include "sowsim/scene/job.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <string>
#include <vector>

namespace {

using namespace sowsim;
constexpr double kPi = 3.14159265358979323846;
constexpr double kDeg = kPi / 180.0;

scene::Scene default_scene() {
    auto job = scene::parse_job_document(
        R"({"name": "fs", "fidelity": "analytic", "scene": {"device": "finger_spoon"}})");
    EXPECT_TRUE(job.ok()) << (job.ok() ? "" : job.error().message);
    return job.value().scene;
}

meters::MeterGeometry build(const scene::Scene& s) {
    auto g = meters::build_finger_spoon_geometry(s);
    EXPECT_TRUE(g.ok()) << (g.ok() ? "" : g.error().message);
    return g.ok() ? std::move(g.value()) : meters::MeterGeometry{};
}

const meters::MeterPart* part(const meters::MeterGeometry& g, const std::string& name) {
    for (const auto& p : g.parts)
        if (p.name == name)
            return &p;
    return nullptr;
}

// Everything a DEM run sees: vertices, poses, spring parameters and groove, pockets, regions.
std::vector<double> fingerprint(const meters::MeterGeometry& g) {
    std::vector<double> f;
    for (const auto& p : g.parts) {
        for (const auto& v : p.mesh.vertices())
            f.insert(f.end(), {v.x(), v.y(), v.z()});
        const auto pose = p.motion.pose(0.37);
        f.insert(f.end(), {pose.translation.x(), pose.translation.z(), pose.rotation.w(),
                           pose.rotation.y()});
        if (p.spring) {
            const auto& s = *p.spring;
            f.insert(f.end(), {s.direction.x(), s.direction.z(), s.mass_kg, s.preload_n,
                               s.stiffness_n_m, s.phase_offset_rad, s.max_opening_m});
            for (int deg = 0; deg < 360; deg += 5)
                f.push_back(s.cam.displacement_m(deg * kDeg));
        }
    }
    for (const auto& k : g.pockets)
        f.insert(f.end(), {k.centre_m.x(), k.centre_m.z(), k.capture_radius_m, k.phase0_rad});
    f.insert(f.end(), {g.fill_start_rad, g.fill_end_rad, g.readout_rad, g.release_rad,
                       double(g.seeds_to_keep), g.outlet.min.x(), g.outlet.max.z(),
                       g.seed_source.min.x(), g.seed_source.max.z()});
    return f;
}

TEST(FingerSpoonGeometry, DefaultPartsPocketsAndMaterials) {
    const scene::Scene s = default_scene();
    const auto g = build(s);
    // plate + 18 fingers + seed chamber + housing + cover + brush
    ASSERT_EQ(g.parts.size(), 23u);
    EXPECT_EQ(g.parts[g.rotor_part].name, "plate");
    EXPECT_EQ(g.parts[g.rotor_part].role, meters::PartRole::rotor);
    for (const char* name : {"seed_chamber", "housing", "cover"}) {
        const auto* p = part(g, name);
        ASSERT_NE(p, nullptr) << name;
        EXPECT_EQ(p->role, meters::PartRole::stationary);
        EXPECT_TRUE(p->motion.is_stationary());
    }
    std::size_t total = 0;
    for (const auto& p : g.parts) {
        const auto* m = scene::find_material(p.material);
        ASSERT_NE(m, nullptr) << p.name << ": " << p.material;
        EXPECT_EQ(m->kind, scene::MaterialKind::wall);
        EXPECT_GT(p.mesh.triangle_count(), 0u);
        EXPECT_LE(p.mesh.triangle_count(), 400u) << p.name; // DEM cost per triangle
        total += p.mesh.triangle_count();
        std::printf("part %-14s %4zu triangles\n", p.name.c_str(), p.mesh.triangle_count());
    }
    std::printf("total %zu triangles, seeds_to_keep %d\n", total, g.seeds_to_keep);
    for (const auto& d : g.dimensions)
        std::printf("  %-28s %.4g\n", d.first.c_str(), d.second);

    // 18 pockets at R2 = 185 mm, half a pitch apart from the zone boundaries, reaching the drop
    // point in index order.
    ASSERT_EQ(g.pockets.size(), 18u);
    const double omega = 2.0 * kPi * 30.5 / 60.0;
    EXPECT_NEAR(g.rotor.omega_rad_s, omega, 1e-12);
    double previous_time = -1.0;
    for (const auto& k : g.pockets) {
        const Eigen::Vector3d c = k.centre_m;
        EXPECT_NEAR(std::hypot(c.x(), c.z()), 0.185, 1e-12);
        EXPECT_NEAR(std::atan2(-c.x(), -c.z()), std::remainder(k.phase0_rad, 2.0 * kPi), 1e-12);
        // The moving spoon's end at the 6 mm filling opening, from the cup's centroid (4 b / 3 pi
        // behind the major axis).
        EXPECT_NEAR(k.capture_radius_m, std::hypot(6.75e-3, 6e-3 + 4.0 * 3.6e-3 / (3.0 * kPi)),
                    1e-15);
        const double to_release = std::fmod(g.release_rad - k.phase0_rad + 4.0 * kPi, 2.0 * kPi);
        EXPECT_GT(to_release, previous_time);
        previous_time = to_release;
    }
    EXPECT_NEAR(std::fmod(g.release_rad - g.pockets[0].phase0_rad, 2.0 * kPi), 10.0 * kDeg,
                1e-12); // half of the 20 deg pitch
    // Zones: filling 85 centred at the bottom, then clearing 120, guiding 100.
    EXPECT_NEAR(g.fill_start_rad, -42.5 * kDeg, 1e-12);
    EXPECT_NEAR(g.fill_end_rad, 42.5 * kDeg, 1e-12);
    EXPECT_NEAR(g.readout_rad, 162.5 * kDeg, 1e-12);
    EXPECT_NEAR(g.release_rad, 262.5 * kDeg, 1e-12);

    // Regions: the seed source and the seed mass in the chamber at the bottom, clear of the
    // spoon track; the outlet below the dropping zone, outside the housing.
    EXPECT_TRUE(g.seed_source.valid());
    EXPECT_TRUE(g.seed_region.valid());
    EXPECT_TRUE(g.outlet.valid());
    EXPECT_GT(g.seeds_to_keep, 50);
    EXPECT_LT(g.seeds_to_keep, 1000);
    for (double x : {g.seed_source.min.x(), g.seed_source.max.x()})
        for (double z : {g.seed_source.min.z(), g.seed_source.max.z()}) {
            EXPECT_LT(std::hypot(x, z), 0.185 - 0.5 * 13.5e-3);
            EXPECT_LT(std::abs(std::atan2(-x, -z)), 42.5 * kDeg);
            EXPECT_LT(z, 0.0);
        }
    EXPECT_TRUE(g.domain.contains(g.seed_source.min) && g.domain.contains(g.seed_source.max));
    EXPECT_TRUE(g.domain.contains(g.outlet.min) && g.domain.contains(g.outlet.max));
    const Eigen::Vector3d release(-0.185 * std::sin(262.5 * kDeg), 0.0,
                                  -0.185 * std::cos(262.5 * kDeg));
    EXPECT_LT(g.outlet.min.x(), release.x());
    EXPECT_GT(g.outlet.max.x(), release.x());
    EXPECT_LT(g.outlet.max.z(), release.z());
    EXPECT_NEAR(g.drop_point_m.z(), g.outlet.max.z(), 1e-15);
    double housing_radius = 0.0;
    for (const auto& d : g.dimensions)
        if (d.first == "housing_radius_mm")
            housing_radius = 1e-3 * d.second;
    ASSERT_GT(housing_radius, 0.185);
    for (double x : {g.outlet.min.x(), g.outlet.max.x()})
        EXPECT_GT(std::hypot(x, g.outlet.max.z()), housing_radius);
    EXPECT_FALSE(g.left_out.empty());
}

TEST(FingerSpoonGeometry, NoDegenerateTriangles) {
    const auto g = build(default_scene());
    for (const auto& p : g.parts)
        for (std::size_t t = 0; t < p.mesh.triangle_count(); ++t) {
            const auto& a = p.mesh.corner(t, 0);
            const auto& b = p.mesh.corner(t, 1);
            const auto& c = p.mesh.corner(t, 2);
            const double area2 = (b - a).cross(c - a).norm();
            const double longest =
                std::max({(b - a).squaredNorm(), (c - b).squaredNorm(), (a - c).squaredNorm()});
            EXPECT_GT(area2, 1e-4 * longest) << p.name << " triangle " << t;
        }
}

TEST(FingerSpoonGeometry, StlExportRoundTrips) {
    const auto g = build(default_scene());
    for (double t : {0.0, 0.4}) {
        const auto stls = meters::export_stl(g, t);
        ASSERT_EQ(stls.size(), g.parts.size());
        for (std::size_t i = 0; i < stls.size(); ++i) {
            EXPECT_EQ(stls[i].name, g.parts[i].name);
            auto mesh = geometry::parse_stl(stls[i].stl);
            ASSERT_TRUE(mesh.ok()) << stls[i].name << ": " << mesh.error().message;
            EXPECT_EQ(mesh->triangle_count(), g.parts[i].mesh.triangle_count()) << stls[i].name;
            const auto placed = g.parts[i].mesh.transformed(g.parts[i].motion.pose(t));
            const auto b0 = placed.bounds(), b1 = mesh->bounds();
            EXPECT_LT((b0.lo - b1.lo).norm(), 1e-6) << stls[i].name;
            EXPECT_LT((b0.hi - b1.hi).norm(), 1e-6) << stls[i].name;
        }
    }
}

TEST(FingerSpoonGeometry, FingersAreSprungWithThePreloadAndTheAnalyticGroove) {
    scene::Scene s = default_scene();
    const auto g = build(s);
    const auto& segments = s.analytic.finger_spoon.geometry.cam_segments;
    int sprung = 0;
    for (const auto& p : g.parts) {
        if (p.role != meters::PartRole::sprung) {
            EXPECT_FALSE(p.spring.has_value()) << p.name;
            continue;
        }
        if (p.name == "brush")
            continue; // FingerSpoonGeometry.BrushGivesWayAlongTheSpoonPath
        ++sprung;
        ASSERT_TRUE(p.spring.has_value()) << p.name;
        const auto& sp = *p.spring;
        EXPECT_DOUBLE_EQ(sp.preload_n, 0.25);
        EXPECT_GT(sp.stiffness_n_m, 0.0);
        EXPECT_GT(sp.mass_kg, 0.0);
        EXPECT_NEAR(sp.direction.norm(), 1.0, 1e-12);
        EXPECT_NEAR(sp.direction.y(), 0.0, 1e-12); // opens in the plate plane
        EXPECT_NEAR(sp.max_opening_m, 14e-3 + 3.6e-3, 1e-12);
        // Opening bound = closed travel h2 (14 mm) - the analytic travel, at the optimum arm.
        for (double deg : {0.0, 40.0, 74.0, 80.0, 85.0, 94.0, 150.0, 272.5, 290.0, 300.0, 320.0,
                           327.5, 340.0, 359.0})
            EXPECT_NEAR(sp.cam.displacement_m(deg * kDeg),
                        1e-3 * (14.0 - analytic::cam_travel_mm(segments, deg)), 1e-12)
                << p.name << " at " << deg << " deg";
        // The phase is the finger's angle from the start of the filling zone.
        EXPECT_EQ(p.motion.rotation_angle_rad(0.0), 0.0);
        EXPECT_NEAR(p.motion.angular_velocity(0.0).y(), g.rotor.omega_rad_s, 1e-12);
    }
    EXPECT_EQ(sprung, 18);
    for (std::size_t k = 0; k < g.pockets.size(); ++k) {
        const auto& sp = *g.parts[1 + k].spring;
        EXPECT_NEAR(sp.phase_offset_rad, g.pockets[k].phase0_rad - g.fill_start_rad, 1e-12);
    }

    s.analytic.finger_spoon.clamping.spring_force_n = 0.4;
    const auto g2 = build(s);
    EXPECT_DOUBLE_EQ(part(g2, "finger_05")->spring->preload_n, 0.4);
}

// The brush is a stationary comb that gives way along the spoons' path at its angle (fixed in
// the world), soft and light next to the finger spring, by at most one seed length.
TEST(FingerSpoonGeometry, BrushGivesWayAlongTheSpoonPath) {
    const auto g = build(default_scene());
    const auto* brush = part(g, "brush");
    ASSERT_NE(brush, nullptr);
    EXPECT_EQ(brush->role, meters::PartRole::sprung);
    EXPECT_TRUE(brush->motion.is_stationary());
    ASSERT_TRUE(brush->spring.has_value());
    const auto& sp = *brush->spring;
    EXPECT_TRUE(sp.direction_in_world);
    const double a = 72.5 * kDeg; // a quarter into the 120 deg clearing zone
    // frame tangent at angle a (angle 0 at -z turning towards -x): (-cos a, 0, sin a)
    EXPECT_NEAR(sp.direction.x(), -std::cos(a), 1e-12);
    EXPECT_NEAR(sp.direction.y(), 0.0, 1e-12);
    EXPECT_NEAR(sp.direction.z(), std::sin(a), 1e-12);
    EXPECT_GT(sp.preload_n, 0.0);
    EXPECT_LT(sp.preload_n, 0.25); // softer than the finger spring that holds the seed
    EXPECT_GT(sp.damping_n_s_m, 0.0);
    EXPECT_NEAR(sp.max_opening_m, 1e-3 * (11.03 + 2.0 * 0.73), 0.2e-3); // the longest seed
    EXPECT_FALSE(g.assumptions.empty());
}

// Seed room: the clearing zone is open inwards (no hub there: seeds the spoons lift out of the
// mass fall back), the hub closes the guiding and dropping zones, and the chamber floor beyond
// the spoon tops slopes down to the plate at 45 deg.
TEST(FingerSpoonGeometry, ClearingZoneOpenInwardsAndChamberFloorSlopesToThePlate) {
    const auto g = build(default_scene());
    double hub = std::nan(""), chamber = std::nan(""), floor_at_cover = std::nan(""),
           spoon_top = std::nan(""), cover = std::nan("");
    for (const auto& [n, v] : g.dimensions) {
        hub = n == "hub_radius_mm" ? 1e-3 * v : hub;
        chamber = n == "chamber_outer_radius_mm" ? 1e-3 * v : chamber;
        floor_at_cover = n == "chamber_floor_radius_at_cover_mm" ? 1e-3 * v : floor_at_cover;
        spoon_top = n == "spoon_height_mm" ? 1e-3 * v : spoon_top;
        cover = n == "cover_gap_mm" ? 1e-3 * v : cover;
    }
    ASSERT_TRUE(std::isfinite(hub) && std::isfinite(floor_at_cover) && std::isfinite(cover));
    EXPECT_NEAR(chamber - floor_at_cover, cover - spoon_top, 1e-12); // 45 deg
    int hub_vertices_clearing = 0, hub_vertices_guiding = 0;
    for (const auto& v : part(g, "housing")->mesh.vertices()) {
        if (std::abs(std::hypot(v.x(), v.z()) - hub) > 1e-9)
            continue;
        const double deg = std::atan2(-v.x(), -v.z()) / kDeg;
        hub_vertices_clearing += deg > 43.0 && deg < 162.0;
        hub_vertices_guiding += deg > 163.0 || deg < -43.0;
    }
    EXPECT_EQ(hub_vertices_clearing, 0);
    EXPECT_GT(hub_vertices_guiding, 0);
    int cone = 0;
    for (const auto& v : part(g, "seed_chamber")->mesh.vertices()) {
        const double r = std::hypot(v.x(), v.z());
        if (std::abs(v.y() - cover) < 1e-12 && std::abs(r - floor_at_cover) < 1e-9)
            ++cone;
        if (v.y() > spoon_top + 1e-9 && std::abs(std::atan2(-v.x(), -v.z())) < 42.0 * kDeg) {
            EXPECT_LE(r, chamber - (v.y() - spoon_top) + 1e-9); // nothing outside the slope
        }
    }
    EXPECT_GT(cone, 10);
}

TEST(FingerSpoonGeometry, ArcArmChangesTheGrooveOnlyAroundTheFillingZone) {
    scene::Scene s = default_scene();
    const auto base = build(s);
    s.analytic.finger_spoon.operating.arc_arm_adjustment_mm = 24.0;
    const auto wide = build(s);
    s.analytic.finger_spoon.operating.arc_arm_adjustment_mm = 0.0;
    const auto narrow = build(s);
    const auto& c0 = part(base, "finger_00")->spring->cam;
    const auto& c24 = part(wide, "finger_00")->spring->cam;
    const auto& c00 = part(narrow, "finger_00")->spring->cam;
    // 0.25 mm of opening per mm of adjustment over the filling dwell (0..75 deg).
    for (double deg : {0.0, 30.0, 60.0, 74.0}) {
        EXPECT_NEAR(c24.displacement_m(deg * kDeg) - c0.displacement_m(deg * kDeg), 3e-3, 1e-12);
        EXPECT_NEAR(c00.displacement_m(deg * kDeg) - c0.displacement_m(deg * kDeg), -3e-3, 1e-12);
    }
    EXPECT_NEAR(c0.displacement_m(40.0 * kDeg), 6e-3, 1e-12);
    // Clearing, guiding and the cycloidal return (the drop) are untouched.
    for (double deg : {95.0, 150.0, 250.0, 272.5, 300.0, 327.5})
        EXPECT_NEAR(c24.displacement_m(deg * kDeg), c0.displacement_m(deg * kDeg), 1e-12) << deg;
    // The ramps that meet the arm change (linear rise 75..95, harmonic rise 327.5..360).
    EXPECT_GT(std::abs(c24.displacement_m(85.0 * kDeg) - c0.displacement_m(85.0 * kDeg)), 1e-4);
    EXPECT_GT(std::abs(c24.displacement_m(350.0 * kDeg) - c0.displacement_m(350.0 * kDeg)), 1e-4);
}

TEST(FingerSpoonGeometry, EveryGeometryFieldChangesTheBuiltGeometry) {
    // No field of $defs/finger_spoon/properties/geometry (nor arc_arm_adjustment_mm) is
    // legitimately without effect: each is listed here and must move the fingerprint.
    const scene::Scene base_scene = default_scene();
    const std::vector<double> base = fingerprint(build(base_scene));
    using Edit = std::function<void(analytic::FingerSpoonParams&)>;
    const std::vector<std::pair<std::string, Edit>> edits = {
        {"spoons", [](auto& p) { p.geometry.spoons = 16; }},
        {"rotation_radius_mm", [](auto& p) { p.geometry.rotation_radius_mm = 190.0; }},
        {"filling_zone_deg", [](auto& p) { p.geometry.filling_zone_deg = 80.0; }},
        {"clearing_zone_deg", [](auto& p) { p.geometry.clearing_zone_deg = 115.0; }},
        {"guiding_zone_deg", [](auto& p) { p.geometry.guiding_zone_deg = 95.0; }},
        {"dropping_zone_deg", [](auto& p) { p.geometry.dropping_zone_deg = 50.0; }},
        {"spoon_tilt_deg", [](auto& p) { p.geometry.spoon_tilt_deg = 25.0; }},
        {"clamping_depth_mm", [](auto& p) { p.geometry.clamping_depth_mm = 14.0; }},
        {"clamping_width_mm", [](auto& p) { p.geometry.clamping_width_mm = 7.6; }},
        {"cam_base_radius_mm", [](auto& p) { p.geometry.cam_base_radius_mm = 45.0; }},
        {"cam_segments",
         [](auto& p) {
             auto& c = p.geometry.cam_segments; // far dwell h1 8 -> 9 mm
             c[0].from_mm = c[0].to_mm = 9.0;
             c[1].from_mm = 9.0;
             c[4].to_mm = 9.0;
         }},
        {"arc_arm_adjustment_mm", [](auto& p) { p.operating.arc_arm_adjustment_mm = 16.0; }},
    };
    for (const auto& [field, edit] : edits) {
        scene::Scene s = base_scene;
        edit(s.analytic.finger_spoon);
        auto g = meters::build_finger_spoon_geometry(s);
        ASSERT_TRUE(g.ok()) << field << ": " << g.error().message;
        EXPECT_NE(fingerprint(g.value()), base) << field << " does not reach the geometry";
    }
}

TEST(FingerSpoonGeometry, RefusesGeometriesThatCannotBeBuilt) {
    const auto expect_error = [](const scene::Scene& s, const std::string& path) {
        auto g = meters::build_finger_spoon_geometry(s);
        ASSERT_FALSE(g.ok()) << path;
        EXPECT_EQ(g.error().code, ErrorCode::invalid_value);
        bool found = false;
        for (const auto& f : g.error().fields)
            found = found || f.path == path;
        EXPECT_TRUE(found) << path << " not named in: " << g.error().message;
    };
    const scene::Scene base = default_scene();
    {
        scene::Scene s = base; // 60 pairs at R2 = 185: 6 deg pitch, a pair spans more
        s.analytic.finger_spoon.geometry.spoons = 60;
        expect_error(s, "/scene/geometry/spoons");
    }
    {
        scene::Scene s = base; // a 70 mm spoon tilted 80 deg is longer than the pitch
        s.analytic.finger_spoon.geometry.clamping_depth_mm = 70.0;
        s.analytic.finger_spoon.geometry.spoon_tilt_deg = 80.0;
        expect_error(s, "/scene/geometry/spoon_tilt_deg");
    }
    {
        scene::Scene s = base;
        s.analytic.finger_spoon.geometry.clearing_zone_deg = 130.0; // 370 deg in all
        expect_error(s, "/scene/geometry/clearing_zone_deg");
    }
    {
        scene::Scene s = base;
        s.analytic.finger_spoon.geometry.cam_segments[3].from_mm = 13.0; // jump 14 -> 13
        expect_error(s, "/scene/geometry/cam_segments/3/from_mm");
    }
    {
        scene::Scene s = base;
        s.analytic.finger_spoon.geometry.cam_segments[2].start_deg = 80.0; // overlaps segment 1
        expect_error(s, "/scene/geometry/cam_segments/2/start_deg");
    }
    {
        scene::Scene s = base; // groove beyond the hub wall
        s.analytic.finger_spoon.geometry.cam_base_radius_mm = 150.0;
        expect_error(s, "/scene/geometry/cam_base_radius_mm");
    }
}

} // namespace

namespace {

double dimension(const meters::MeterGeometry& g, const std::string& name);

// One spoon of the plate in DEM: the plate (all its fixed spoons), optionally the stationary
// walls, and spoon k's finger on its groove and spring, maize spheres (shear modulus x 0.01 as
// dem_coarse) of the radius given.
struct OneSpoon {
    dem::Simulation sim;
    dem::WallIdx finger;
    dem::MaterialIdx seed_material;
};

Result<OneSpoon> one_spoon(const meters::MeterGeometry& g, std::size_t k, double radius,
                           bool stationary_walls = false, double shear_scale = 0.01) {
    const auto& finger = g.parts[1 + k];
    const scene::MaterialRecord* maize =
        scene::find_material("maize (dent, generic Chinese hybrid, e.g. Zhengdan 958 class)");
    const scene::MaterialRecord* steel = scene::find_material(finger.material);
    if (maize == nullptr || steel == nullptr || !finger.spring)
        return Error{ErrorCode::invalid_value, "no maize/steel material or no finger spring", {}};
    dem::MaterialTable mats;
    const auto ms = mats.add(
        {"maize", maize->density_kg_m3, shear_scale * maize->shear_modulus_pa, maize->poisson});
    const auto mw =
        mats.add({"steel", steel->density_kg_m3, steel->shear_modulus_pa, steel->poisson});
    mats.set_pair(ms, mw, {0.5, 0.4, 0.01});
    mats.set_pair(ms, ms, {0.5, 0.4, 0.01});
    // Impact speed bound 1 m/s: the spoon runs at 0.6 m/s.
    const dem::SimulationConfig cfg =
        meters::test::probe_config(g, 0.15 * dem::rayleigh_time_s(radius, mats.material(ms)), 1.0);
    auto sim = dem::Simulation::create(cfg, mats);
    if (!sim.ok())
        return sim.take_error();
    dem::WallOptions plate;
    plate.name = "plate";
    plate.material = mw;
    plate.motion = g.parts[g.rotor_part].motion;
    if (auto w = sim->add_mesh(g.parts[g.rotor_part].mesh, plate); !w.ok())
        return w.take_error();
    // The chamber's outer wall and the housing close the cup's outer end (a seed thinner than the
    // opened slot would roll out of it); all walls steel, as the plate.
    for (const auto& p : g.parts) {
        if (!stationary_walls || p.role != meters::PartRole::stationary)
            continue;
        dem::WallOptions so;
        so.name = p.name;
        so.material = mw;
        if (auto w = sim->add_mesh(p.mesh, so); !w.ok())
            return w.take_error();
    }
    dem::WallOptions fo;
    fo.name = finger.name;
    fo.material = mw;
    fo.motion = finger.motion;
    const auto& sp = *finger.spring;
    fo.spring = meters::test::critically_damped_spring(sp);
    auto fw = sim->add_mesh(finger.mesh, fo);
    if (!fw.ok())
        return fw.take_error();
    return OneSpoon{std::move(sim.value()), fw.value(), ms};
}

// The seeds' contact force on a moving spoon along its opening direction at t: what its spring
// balances at rest.
double opening_force(const dem::Simulation& sim, dem::WallIdx wall, const meters::MeterPart& part,
                     double t) {
    const Eigen::Vector3d d = part.motion.pose(t).rotation * part.spring->direction;
    double f = 0.0;
    for (const auto& c : sim.contacts())
        if (c.wall.valid() && c.wall.value == wall.value)
            f -= c.force_on_a_n.dot(d);
    return f;
}

// The clamping balance comes from DEM contacts: one seed (the volume-equivalent sphere of the
// round-large class, 8.6 mm) lies in a spoon in the filling zone while the finger stands open
// on the groove; the groove lets the finger close on it, the spring holds it through clearing and
// guiding (the finger rests on the seed, not on the groove, so its opening is the seed's and the
// seed-finger contact carries preload + stiffness x opening), and the finger opens in the
// dropping zone and lets it fall. Shear modulus x 0.01 as dem_coarse; contact
// parameters assumed (maize on steel e 0.5, mu 0.4, rolling 0.01: materials.json gives no row
// for this pair); only the plate and the finger of that spoon are walls.
TEST(FingerSpoonGeometry, DemFingerClampsASeedAndReleasesItAtTheDrop) {
    const scene::Scene s = default_scene();
    const auto g = build(s);
    const double mm = 1e-3;
    // Spoon 13 starts 35 deg into the filling zone (finger 6 mm open).
    const std::size_t k = 13;
    const auto& pocket = g.pockets[k];
    const double phase0 = pocket.phase0_rad - g.fill_start_rad;
    ASSERT_NEAR(phase0, 35.0 * kDeg, 1e-9);
    const auto& finger = g.parts[1 + k];
    ASSERT_TRUE(finger.spring.has_value());
    ASSERT_NEAR(finger.spring->cam.displacement_m(phase0), 6 * mm, 1e-12);

    const double radius = 0.5 * std::cbrt(11.03 * 10.45 * 5.43) * mm;
    auto one = one_spoon(g, k, radius);
    ASSERT_TRUE(one.ok()) << one.error().message;
    dem::Simulation* sim = &one->sim;
    const dem::WallIdx* fw = &one->finger;
    const auto ms = one->seed_material;
    const auto& sp = *finger.spring;

    // The seed against the bottom of the cup (cup depth W / 2 = 3.6 mm behind the major axis).
    const Eigen::Vector3d v = sp.direction;
    // The ellipse centre, on the plate face: the spoon stands one seed width (8.1 mm) out of the
    // plate, less than this sphere, so the sphere rests against the plate, its centre below the
    // finger's top edge.
    Eigen::Vector3d axis_centre = pocket.centre_m + 4.0 * 3.6 * mm / (3.0 * kPi) * v;
    axis_centre.y() = radius + 0.05 * mm;
    auto seed = sim->add_sphere({radius, ms, axis_centre + (radius - 3.6 * mm + 0.05 * mm) * v,
                                 Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero()});
    ASSERT_TRUE(seed.ok());

    const double omega = g.rotor.omega_rad_s;
    const auto time_at_phase = [&](double deg) { return (deg * kDeg - phase0) / omega; };
    const auto distance_to_pocket = [&](double t) {
        const Eigen::Vector3d c = g.parts[g.rotor_part].motion.pose(t).apply(pocket.centre_m);
        return (sim->position(*seed) - c).norm();
    };
    // Carried through clearing and guiding: in the pocket, the finger resting on the seed.
    for (double deg : {120.0, 200.0, 265.0}) {
        auto run = sim->run_for(time_at_phase(deg) - sim->time_s());
        ASSERT_TRUE(run.ok()) << run.error().message;
        ASSERT_TRUE(sim->alive(*seed)) << "lost at " << deg << " deg";
        const double opening = sim->wall_opening_m(*fw);
        std::printf("phase %5.1f deg: seed %.2f mm from the pocket centre, finger open %.2f mm "
                    "(groove bound %.2f mm)\n",
                    deg, distance_to_pocket(sim->time_s()) / mm, opening / mm,
                    sp.cam.displacement_m(deg * kDeg) / mm);
        EXPECT_LT(distance_to_pocket(sim->time_s()), pocket.capture_radius_m) << deg;
        EXPECT_NEAR(sp.cam.displacement_m(deg * kDeg), 0.0, 1e-12);
        // The sphere holds the finger open by about its diameter less the cup depth.
        EXPECT_NEAR(opening, 2.0 * radius - 3.6 * mm, 1.0 * mm) << deg;
        EXPECT_LT(sim->velocity(*seed).norm(), 1.2 * omega * 0.185 + 0.05) << deg;
        // The clamping force is the spring's, carried by the seed-finger contact.
        double finger_force = 0.0;
        for (const auto& c : sim->contacts())
            if (c.wall.valid() && c.wall.value == fw->value)
                finger_force += c.normal_force_n;
        EXPECT_NEAR(finger_force, sp.preload_n + sp.stiffness_n_m * opening, 0.05 * sp.preload_n)
            << deg;
        std::printf("  finger contact force %.4f N (spring %.4f N)\n", finger_force,
                    sp.preload_n + sp.stiffness_n_m * opening);
    }
    // Dropping zone: the groove opens the finger to 14 mm (bottom of the cycloidal return at
    // 327.5 deg) and the seed leaves the spoon.
    auto run = sim->run_for(time_at_phase(327.0) - sim->time_s());
    ASSERT_TRUE(run.ok()) << run.error().message;
    EXPECT_GT(sim->wall_opening_m(*fw), 13.0 * mm);
    run = sim->run_for(time_at_phase(355.0) - sim->time_s());
    ASSERT_TRUE(run.ok()) << run.error().message;
    const bool gone =
        !sim->alive(*seed) || distance_to_pocket(sim->time_s()) > 3.0 * pocket.capture_radius_m;
    EXPECT_TRUE(gone) << "the seed is still in the spoon after the drop";
}

// The clearing zone's mechanism: the finger clamps one seed against the spoon, a seed lying over
// it is not clamped and falls back. The spoon stands one seed width (8.1 mm) out of the plate, so
// a second seed stacked axially over a clamped one (both the round-large volume-equivalent sphere,
// 8.6 mm) has its centre above the finger's top edge: the finger does not reach it and gravity
// takes it off the lower seed as the spoon rises through the clearing zone. With the spoon
// L = 13.5 mm tall (the reading before) the finger, held open by the lower seed, pressed the upper
// one against the cup too and carried both to the read-out.
TEST(FingerSpoonGeometry, DemSeedStackedOverTheClampedOneIsNotClampedAndFallsBack) {
    const scene::Scene s = default_scene();
    const auto g = build(s);
    const double mm = 1e-3;
    const std::size_t k = 13; // 35 deg into the filling zone, finger 6 mm open
    const auto& pocket = g.pockets[k];
    const double phase0 = pocket.phase0_rad - g.fill_start_rad;
    const double radius = 0.5 * std::cbrt(11.03 * 10.45 * 5.43) * mm;
    const double spoon_height = dimension(g, "spoon_height_mm") * mm;
    ASSERT_LT(spoon_height, 3.0 * radius); // the upper seed's centre stands above the finger
    ASSERT_GT(spoon_height, radius);       // the lower seed's centre lies below its top edge
    auto one = one_spoon(g, k, radius);
    ASSERT_TRUE(one.ok()) << one.error().message;
    dem::Simulation& sim = one->sim;
    const Eigen::Vector3d v = g.parts[1 + k].spring->direction;
    Eigen::Vector3d at = pocket.centre_m + (4.0 * 3.6 * mm / (3.0 * kPi) + radius - 3.55 * mm) * v;
    at.y() = radius + 0.05 * mm;
    auto lower = sim.add_sphere(
        {radius, one->seed_material, at, Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero()});
    at.y() = 3.0 * radius + 0.1 * mm;
    auto upper = sim.add_sphere(
        {radius, one->seed_material, at, Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero()});
    ASSERT_TRUE(lower.ok() && upper.ok());

    // Distance from the pocket in the plate plane: a seed over the pocket is still in it.
    const auto off_pocket = [&](dem::BodyId id) {
        const Eigen::Vector3d c =
            g.parts[g.rotor_part].motion.pose(sim.time_s()).apply(pocket.centre_m);
        Eigen::Vector3d d = sim.position(id) - c;
        d.y() = 0.0;
        return d.norm();
    };
    // To 200 deg past the start of the filling zone, 5 deg before the read-out.
    const double t_read = (200.0 * kDeg - phase0) / g.rotor.omega_rad_s;
    auto run = sim.run_for(t_read);
    ASSERT_TRUE(run.ok()) << run.error().message;
    ASSERT_TRUE(sim.alive(*lower));
    std::printf("at 200 deg: lower seed %.2f mm off the pocket, upper seed %s %.2f mm, finger "
                "open %.2f mm\n",
                off_pocket(*lower) / mm, sim.alive(*upper) ? "alive" : "gone",
                sim.alive(*upper) ? off_pocket(*upper) / mm : 0.0,
                sim.wall_opening_m(one->finger) / mm);
    EXPECT_LT(off_pocket(*lower), pocket.capture_radius_m);
    EXPECT_TRUE(!sim.alive(*upper) || off_pocket(*upper) > 2.0 * pocket.capture_radius_m)
        << "the stacked seed rode to the read-out " << off_pocket(*upper) / mm
        << " mm off the pocket";
}

// The moving spoon closes onto a seed thinner than the cup's depth: a 3.0 mm sphere (the round-
// small class's thickness, 3.52 mm, less 0.7 sd) at the bottom of the cup is clamped by the
// spring through DEM contacts in the clearing zone (the moving spoon rests on it, not on the
// groove: its opening is the seed's thickness less the closed gap, and the seed carries preload +
// stiffness x opening) and is in the pocket at the read-out. A second such sphere stacked over it,
// clear of the spoon's top edge, is not held and falls back.
// The flat finger closed on the cup's major axis (the one-sphere geometry, and before this the
// clumps' too) leaves 3.6 mm at the cup's deepest point: it rests on its groove and never touches
// the thin seed.
TEST(FingerSpoonGeometry, DemMovingSpoonClampsASeedThinnerThanTheCupDepth) {
    // The geometry clump seeds get (5 spheres: the mixture's fewest); the crescent between the
    // spoons is the 6 mm filling opening plus the closed gap, at the ends as in the middle.
    auto built = meters::build_finger_spoon_geometry(
        default_scene(), meters::GeometryOptions{.spheres_per_seed = 5});
    ASSERT_TRUE(built.ok()) << built.error().message;
    const meters::MeterGeometry& g = built.value();
    const double mm = 1e-3;
    EXPECT_DOUBLE_EQ(dimension(g, "finger_face_follows_cup"), 1.0);
    const double closed_gap = dimension(g, "finger_closed_gap_mm") * mm;
    EXPECT_NEAR(closed_gap, 0.3 * mm, 1e-15);
    EXPECT_NEAR(dimension(g, "filling_slot_end_mm"), 6.3, 1e-9);
    EXPECT_NEAR(dimension(g, "filling_slot_centre_mm"), 6.3, 1e-9);
    EXPECT_GT(g.parts[1].mesh.triangle_count(), 2u); // not the flat finger's quad
    EXPECT_DOUBLE_EQ(dimension(build(default_scene()), "finger_face_follows_cup"), 0.0);
    const std::size_t k = 13; // 35 deg into the filling zone, moving spoon 6 mm open
    const auto& pocket = g.pockets[k];
    const double phase0 = pocket.phase0_rad - g.fill_start_rad;
    const double radius = 1.5 * mm;
    auto one = one_spoon(g, k, radius, true);
    ASSERT_TRUE(one.ok()) << one.error().message;
    dem::Simulation& sim = one->sim;
    const auto& sp = *g.parts[1 + k].spring;
    const double omega = g.rotor.omega_rad_s;
    // The seeds go in as the groove lets the moving spoon close (84 deg: 3.3 mm open, the end of
    // the filling zone's ramp): an empty spoon pair has no seed mass around it to keep a seed
    // this thin in the crescent while it stands 6 mm open.
    const double put_deg = 84.0;
    ASSERT_GT(sp.cam.displacement_m(put_deg * kDeg), 2.0 * radius + 0.2 * mm);
    ASSERT_LT(sp.cam.displacement_m(put_deg * kDeg), 4.0 * mm);
    auto put = sim.run_for((put_deg * kDeg - phase0) / omega);
    ASSERT_TRUE(put.ok()) << put.error().message;
    const auto pose = g.parts[g.rotor_part].motion.pose(sim.time_s());
    const Eigen::Vector3d v = pose.rotation * sp.direction;
    const Eigen::Vector3d ellipse_centre =
        pose.apply(pocket.centre_m) + 4.0 * 3.6 * mm / (3.0 * kPi) * v;
    Eigen::Vector3d at = ellipse_centre + (radius - 3.6 * mm + 0.05 * mm) * v;
    at.y() = radius + 0.05 * mm;
    const Eigen::Vector3d carried = omega * Eigen::Vector3d::UnitY().cross(at);
    auto thin = sim.add_sphere({radius, one->seed_material, at, carried, Eigen::Vector3d::Zero()});
    // A second one over it, clear of the spoon's top edge.
    Eigen::Vector3d over = at;
    over.y() = dimension(g, "spoon_height_mm") * mm + radius + 0.1 * mm;
    auto rider =
        sim.add_sphere({radius, one->seed_material, over, carried, Eigen::Vector3d::Zero()});
    ASSERT_TRUE(thin.ok() && rider.ok());

    const auto off_pocket = [&](dem::BodyId id) {
        const Eigen::Vector3d c =
            g.parts[g.rotor_part].motion.pose(sim.time_s()).apply(pocket.centre_m);
        Eigen::Vector3d d = sim.position(id) - c;
        d.y() = 0.0;
        return d.norm();
    };
    for (double deg : {120.0, 200.0}) { // clearing; 5 deg before the read-out
        auto run = sim.run_for((deg * kDeg - phase0) / omega - sim.time_s());
        ASSERT_TRUE(run.ok()) << run.error().message;
        ASSERT_TRUE(sim.alive(*thin)) << "lost at " << deg << " deg";
        const double opening = sim.wall_opening_m(one->finger);
        const double force = opening_force(sim, one->finger, g.parts[1 + k], sim.time_s());
        std::printf("phase %5.1f deg: thin seed %.2f mm off the pocket, moving spoon open %.3f mm, "
                    "contact force %.4f N (spring %.4f N); rider %s\n",
                    deg, off_pocket(*thin) / mm, opening / mm, force,
                    sp.preload_n + sp.stiffness_n_m * opening,
                    sim.alive(*rider) ? "alive" : "gone");
        EXPECT_LT(off_pocket(*thin), pocket.capture_radius_m) << deg;
        EXPECT_NEAR(sp.cam.displacement_m(deg * kDeg), 0.0, 1e-12);
        EXPECT_NEAR(opening, 2.0 * radius - closed_gap, 0.3 * mm) << deg;
        EXPECT_NEAR(force, sp.preload_n + sp.stiffness_n_m * opening, 0.05 * sp.preload_n) << deg;
    }
    EXPECT_TRUE(!sim.alive(*rider) || off_pocket(*rider) > 2.0 * pocket.capture_radius_m)
        << "the seed on the moving spoon's back rode to the read-out " << off_pocket(*rider) / mm
        << " mm off the pocket";
}

// The few-sphere seed of dem_coarse on this meter (the job's dem.spheres_per_seed 3: the
// builder selects one_sphere_seed.hpp's thickness_clump, spheres of the seed's thickness T
// spanning L x W): a round-small kernel (7.29 x 6.31 x 3.52 mm) held edge-on just outside the
// inner end of an opened spoon pair (its length along the cup, its thickness across the gap
// between the spoons, its width along the axis) where gravity points along the cup's length
// drops into the gap tip first, and the spring clamps it there through the clearing zone: at 120
// and 200 deg it is in the pocket, the moving spoon rests on it (open by more than T less the
// closed gap, less than the groove's filling opening), and the contact force is the spring's.
// Since the pair's outer end has its end plate the kernel slides along the crescent to it and is
// clamped there tilted across the gap: 5.75 mm open, 0.353 N = the spring's (3.67 mm open at
// 0.311 N lying along the cup before, when the outer end was open to the housing). The
// one-sphere seed of the same kernel (its arithmetic mean diameter, 5.71 mm, what the default
// coarse level uses) let go over the same mouth does not enter and is not in the pocket.
// Why not the flat-large kernel (T 4.70 mm): the moving spoon's face is the cup's arc moved
// 6.3 mm along the opening, so near the cup's ends, where the arc runs along the opening, the
// gap across the arc is narrower than 6.3 mm: the inner end's throat (from the cup's end to the
// moving face) is about 4.2 mm, and that kernel, let go the same way, slides off behind the cup.
TEST(FingerSpoonGeometry, DemThicknessClumpEntersTheGapEdgeOnAndIsClamped) {
    auto built = meters::build_finger_spoon_geometry(
        default_scene(), meters::GeometryOptions{.spheres_per_seed = 3});
    ASSERT_TRUE(built.ok()) << built.error().message;
    const meters::MeterGeometry& g = built.value();
    EXPECT_EQ(g.one_sphere_rule, meters::OneSphereRule::thickness_clump);
    EXPECT_DOUBLE_EQ(dimension(g, "finger_face_follows_cup"), 1.0);
    const double mm = 1e-3, gap = dimension(g, "filling_slot_end_mm") * mm;
    EXPECT_NEAR(gap, 6.3 * mm, 1e-12);
    const meters::SeedSize size{7.29 * mm, 6.31 * mm, 3.52 * mm};
    auto fit = meters::fit_thickness_clump(meters::SeedShape::round_kernel, size, 3);
    ASSERT_TRUE(fit.ok()) << fit.error().message;
    const double mass = 0.27523e-3; // the class's 1000-seed mass / 1000
    auto clump =
        dem::ClumpTemplate::create(fit.value().spheres, mass / fit.value().clump_volume_m3);
    ASSERT_TRUE(clump.ok()) << clump.error().message;
    const double sphere_d = meters::one_sphere_diameter_m(
        meters::OneSphereRule::arithmetic_mean_diameter, meters::SeedShape::round_kernel, size);
    ASSERT_GT(sphere_d, 1.5 * size.thickness_m);
    ASSERT_LT(size.thickness_m, gap);

    const std::size_t k = 15; // 5 deg before the filling zone
    const auto& pocket = g.pockets[k];
    const double phase0 = std::remainder(pocket.phase0_rad - g.fill_start_rad, 2.0 * kPi);
    ASSERT_NEAR(phase0, -5.0 * kDeg, 1e-9);
    const auto& sp = *g.parts[1 + k].spring;
    const double omega = g.rotor.omega_rad_s;
    // Where the cup's length u = cos(30 deg) e_r + sin(30 deg) e_t points straight down.
    const double drop_deg = (-30.0 * kDeg - g.fill_start_rad) / kDeg;
    ASSERT_NEAR(sp.cam.displacement_m(drop_deg * kDeg), 6.0 * mm, 1e-12);

    // Runs one seed (the clump, or the sphere) from the drop to 200 deg; returns whether it was
    // clamped in the pocket at 120 and 200 deg, printing what it saw.
    const auto run_seed = [&](bool as_clump) -> bool {
        // Shear modulus x 0.05 as dem_coarse's clumps (at x 0.01 the entering clump rang past
        // the engine's overlap guard).
        auto one = one_spoon(g, k, 0.5 * size.thickness_m, true, 0.05);
        EXPECT_TRUE(one.ok()) << one.error().message;
        if (!one.ok())
            return false;
        dem::Simulation& sim = one->sim;
        auto put = sim.run_for((drop_deg * kDeg - phase0) / omega);
        EXPECT_TRUE(put.ok()) << put.error().message;
        const auto pose = g.parts[g.rotor_part].motion.pose(sim.time_s());
        const Eigen::Vector3d v = pose.rotation * sp.direction;
        const Eigen::Vector3d axis = Eigen::Vector3d::UnitY();
        const Eigen::Vector3d u = v.cross(axis); // along the cup, towards its outer end
        const Eigen::Vector3d ellipse_centre =
            pose.apply(pocket.centre_m) + 4.0 * 3.6 * mm / (3.0 * kPi) * v;
        // Edge-on at the inner end: the tip sphere (the clump's -x end) just outside the gap,
        // midway across it, its length along the cup; the pair stands where gravity is along the
        // cup's length (30 deg before the bottom of the plate), so gravity draws the seed in if
        // it fits.
        Eigen::Matrix3d shape_to_world;
        shape_to_world.col(0) = -u;
        shape_to_world.col(1) = axis;
        shape_to_world.col(2) = v;
        const double half_len = 0.5 * 13.5 * mm;
        const double r_tip = 0.5 * size.thickness_m, u_tip = -half_len - r_tip - 0.1 * mm;
        Eigen::Vector3d at =
            ellipse_centre + (u_tip - (0.5 * size.length_m - r_tip)) * u + 0.5 * gap * v;
        at.y() = 0.5 * size.width_m + 0.1 * mm;
        Result<dem::BodyId> seed = Error{ErrorCode::internal, "no seed", {}};
        if (as_clump) {
            auto tmpl = sim.add_template(clump.value());
            EXPECT_TRUE(tmpl.ok());
            if (!tmpl.ok())
                return false;
            dem::ClumpSpec cs;
            cs.clump = tmpl.value();
            cs.material = one->seed_material;
            cs.position_m = at + shape_to_world * clump.value().centre_of_mass_m();
            cs.orientation = dem::Quat(shape_to_world); // from the frame the spheres were given in
            cs.velocity_m_s = omega * axis.cross(cs.position_m);
            cs.angular_velocity_rad_s = omega * axis;
            seed = sim.add_clump(cs);
        } else {
            // Over the same mouth, clear of both spoons' ends (it is wider than the gap).
            at = ellipse_centre + (-half_len - 0.5 * sphere_d - 0.1 * mm) * u + 0.5 * gap * v;
            at.y() = 0.5 * sphere_d + 0.1 * mm;
            seed = sim.add_sphere({.radius_m = 0.5 * sphere_d,
                                   .material = one->seed_material,
                                   .position_m = at,
                                   .velocity_m_s = omega * axis.cross(at),
                                   .angular_velocity_rad_s = omega * axis});
        }
        EXPECT_TRUE(seed.ok());
        if (!seed.ok())
            return false;
        const auto off_pocket = [&] {
            const Eigen::Vector3d c =
                g.parts[g.rotor_part].motion.pose(sim.time_s()).apply(pocket.centre_m);
            Eigen::Vector3d d = sim.position(*seed) - c;
            d.y() = 0.0;
            return d.norm();
        };
        bool clamped = true;
        for (double deg : {120.0, 200.0}) {
            auto run = sim.run_for((deg * kDeg - phase0) / omega - sim.time_s());
            EXPECT_TRUE(run.ok()) << run.error().message;
            if (!run.ok() || !sim.alive(*seed)) {
                std::printf("%s: gone by %.0f deg\n", as_clump ? "clump" : "sphere", deg);
                return false;
            }
            const double opening = sim.wall_opening_m(one->finger);
            const double force = opening_force(sim, one->finger, g.parts[1 + k], sim.time_s());
            std::printf("%s at %5.1f deg: %.2f mm off the pocket, moving spoon open %.3f mm, "
                        "contact force %.4f N (spring %.4f N)\n",
                        as_clump ? "clump" : "sphere", deg, off_pocket() / mm, opening / mm, force,
                        sp.preload_n + sp.stiffness_n_m * opening);
            clamped =
                clamped && off_pocket() < pocket.capture_radius_m &&
                opening > size.thickness_m - dimension(g, "finger_closed_gap_mm") * mm - 0.3 * mm &&
                opening < sp.cam.displacement_m(drop_deg * kDeg) &&
                std::abs(force - (sp.preload_n + sp.stiffness_n_m * opening)) < 0.05 * sp.preload_n;
        }
        return clamped;
    };
    EXPECT_TRUE(run_seed(true)) << "the thickness clump was not clamped in the gap";
    EXPECT_FALSE(run_seed(false)) << "the one-sphere seed was clamped in a gap narrower than it";
}

} // namespace

namespace {

double dimension(const meters::MeterGeometry& g, const std::string& name) {
    for (const auto& [n, v] : g.dimensions)
        if (n == name)
            return v;
    ADD_FAILURE() << "no dimension " << name;
    return std::nan("");
}

// The filling slot and the open top against the one-sphere seed, sized by the builder's rule
// (one_sphere_seed.hpp: the arithmetic mean diameter (L + W + T) / 3, the seed's extent in the
// pocket rather than its volume). The slot between the cup's ends and the opened finger is the
// 6 mm filling opening (9.6 mm at the cup's deepest point), sized to a maize seed's thickness:
// the 8.97 mm sphere of the round-large class does not fit it, but it fits the spoon's open top
// (the opened pocket's outline, 13.5 x 9.6 mm, 13.5 mm deep), onto which the sloping chamber
// floor feeds the seed mass. So dem_coarse runs the example
// (tests/unit/meters/dem_spoon_jobs_test.cpp). With the arc arm at 0 the finger opens 3 mm and
// the top 6.6 mm: the sphere fits neither, and the level is refused with the remedy (the fewest
// clump spheres that carry the seed's thickness).
TEST(FingerSpoonGeometry, OneSphereSeedEntersThroughTheOpenTopOrIsRefused) {
    const auto g = build(default_scene());
    EXPECT_DOUBLE_EQ(dimension(g, "filling_slot_end_mm"), 6.0);
    EXPECT_NEAR(dimension(g, "filling_slot_centre_mm"), 6.0 + 0.5 * 7.2, 1e-12);
    EXPECT_NEAR(dimension(g, "open_top_entry_mm"), 6.0 + 0.5 * 7.2, 1e-12);
    EXPECT_DOUBLE_EQ(dimension(g, "seed_thickness_of_largest_sphere_mm"), 5.43);
    EXPECT_EQ(g.one_sphere_rule, meters::OneSphereRule::arithmetic_mean_diameter);
    const double d_eq = (11.03 + 10.45 + 5.43) / 3.0;
    EXPECT_NEAR(dimension(g, "one_sphere_seed_diameter_max_mm"), d_eq, 1e-9);
    EXPECT_GT(d_eq, dimension(g, "filling_slot_end_mm"));
    EXPECT_LT(d_eq, dimension(g, "open_top_entry_mm"));
    EXPECT_TRUE(g.one_sphere_refusal.empty()) << g.one_sphere_refusal;
    // round large at its mean size needs 4 spheres (3 fill 79 % of its volume)
    EXPECT_DOUBLE_EQ(dimension(g, "fewest_clump_spheres_per_seed"), 4.0);

    scene::Scene narrow = default_scene();
    narrow.analytic.finger_spoon.operating.arc_arm_adjustment_mm = 0.0;
    const auto n = build(narrow);
    EXPECT_NEAR(dimension(n, "filling_slot_end_mm"), 3.0, 1e-9);
    EXPECT_NEAR(dimension(n, "open_top_entry_mm"), 3.0 + 3.6, 1e-9);
    ASSERT_FALSE(n.one_sphere_refusal.empty());
    EXPECT_NE(n.one_sphere_refusal.find("3 mm wide"), std::string::npos) << n.one_sphere_refusal;
    EXPECT_NE(n.one_sphere_refusal.find("8.97 mm"), std::string::npos) << n.one_sphere_refusal;
    EXPECT_NE(n.one_sphere_refusal.find("arithmetic mean diameter"), std::string::npos)
        << n.one_sphere_refusal;
    EXPECT_NE(n.one_sphere_refusal.find("open top (6.6 mm"), std::string::npos)
        << n.one_sphere_refusal;
    EXPECT_NE(n.one_sphere_refusal.find("dem_fine"), std::string::npos);
    EXPECT_NE(n.one_sphere_refusal.find("set dem.spheres_per_seed >= 4"), std::string::npos)
        << n.one_sphere_refusal;

    // Round small maize: 7.29 x 6.31 x 3.52 mm, sphere 5.71 mm: fits even the 3 mm slot's top.
    auto job = scene::parse_job_document(
        R"({"fidelity": "analytic", "scene": {"device": "finger_spoon",
            "seeds": {"mixture": [{"class": "maize_round_small"}]}}})");
    ASSERT_TRUE(job.ok()) << job.error().message;
    job.value().scene.analytic.finger_spoon.operating.arc_arm_adjustment_mm = 0.0;
    const auto small = build(job.value().scene);
    EXPECT_NEAR(dimension(small, "one_sphere_seed_diameter_max_mm"), (7.29 + 6.31 + 3.52) / 3.0,
                1e-9);
    EXPECT_TRUE(small.one_sphere_refusal.empty()) << small.one_sphere_refusal;

    // A mixture at the narrow arm: the refusal names the class with the largest sphere; the flat
    // classes need 5 spheres at their mean sizes (4 fill 85-93 % of their volume).
    job = scene::parse_job_document(
        R"({"fidelity": "analytic", "scene": {"device": "finger_spoon",
            "seeds": {"mixture": [{"class": "maize_round_small"}, {"class": "maize_flat_small"},
                                  {"class": "maize_flat_large"}]}}})");
    ASSERT_TRUE(job.ok()) << job.error().message;
    job.value().scene.analytic.finger_spoon.operating.arc_arm_adjustment_mm = 0.0;
    const auto mix = build(job.value().scene);
    EXPECT_NEAR(dimension(mix, "one_sphere_seed_diameter_max_mm"), (12.35 + 9.24 + 4.70) / 3.0,
                1e-9);
    EXPECT_NE(mix.one_sphere_refusal.find("flat large"), std::string::npos)
        << mix.one_sphere_refusal;
    EXPECT_DOUBLE_EQ(dimension(mix, "fewest_clump_spheres_per_seed"), 5.0);
    EXPECT_NE(mix.one_sphere_refusal.find("set dem.spheres_per_seed >= 5"), std::string::npos)
        << mix.one_sphere_refusal;
}

// The one-sphere rules: the volume-equivalent sphere holds the shape's volume (round kernel: an
// ellipsoid 11.03 x 10.45 x 5.43 mm whose thickest section is T, V = pi/6 L W T / M(0.25)), the
// arithmetic mean diameter is the mean of the three axes; unordered sizes give 0, not a number.
TEST(FingerSpoonGeometry, OneSphereRulesSizeTheSphere) {
    const meters::SeedSize s{11.03e-3, 10.45e-3, 5.43e-3};
    const double u = (-1.0 + std::sqrt(1.0 + 8.0 * 0.25 * 0.25)) / (4.0 * 0.25);
    const double m = (1.0 + 0.25 * u) * std::sqrt(1.0 - u * u);
    const double v = kPi / 6.0 * s.length_m * s.width_m * s.thickness_m / m;
    EXPECT_NEAR(meters::one_sphere_diameter_m(meters::OneSphereRule::volume_equivalent,
                                              meters::SeedShape::round_kernel, s),
                std::cbrt(6.0 * v / kPi), 1e-9);
    EXPECT_NEAR(meters::one_sphere_diameter_m(meters::OneSphereRule::arithmetic_mean_diameter,
                                              meters::SeedShape::round_kernel, s),
                (11.03e-3 + 10.45e-3 + 5.43e-3) / 3.0, 1e-15);
    EXPECT_EQ(meters::one_sphere_diameter_m(meters::OneSphereRule::arithmetic_mean_diameter,
                                            meters::SeedShape::round_kernel,
                                            {5.43e-3, 10.45e-3, 11.03e-3}),
              0.0);
    EXPECT_STREQ(meters::to_string(meters::OneSphereRule::arithmetic_mean_diameter),
                 "arithmetic_mean_diameter");
    EXPECT_EQ(meters::describe(meters::OneSphereRule::volume_equivalent),
              "volume-equivalent sphere");
}

// The one-sphere seed of dem_coarse (the arithmetic mean diameter of each class's mean kernel:
// 5.71, 7.03, 8.76 and 8.97 mm) lying in the opened pocket when the groove closes the finger is
// clamped wherever along the cup it lies, as the real seed is: put against the cup's wall at
// u = -4 .. +4 mm from the ellipse centre (the cup ends at 6.75 mm) 35 deg into the filling zone
// (finger 6 mm open), with the stationary walls of the meter (housing, chamber), it is in the
// pocket at 120 deg (the middle of the clearing zone), the finger resting on it (the 5.71 mm
// sphere put off the cup's middle rolls to the pair's outer end and is gripped there, 8.5 mm from
// the pocket's centre, the finger 5.5 mm open). This rules the lone seed's clamp out of the
// dem_coarse job's poor fill (tests/unit/meters/dem_spoon_jobs_test.cpp: the pockets hold 0.86
// seeds at the filling zone's end, but only 0.16 within 0.3 mm of the finger, which is what the
// clearing keeps). Session 14, a86ec26: 20 of 20 clamped, 1.5 CPU s.
TEST(FingerSpoonGeometry, DemOneSphereSeedInTheCupIsClampedWhereverItLies) {
    const auto g = build(default_scene());
    const double mm = 1e-3;
    const std::size_t k = 13; // 35 deg into the filling zone, finger 6 mm open
    const auto& pocket = g.pockets[k];
    const double phase0 = pocket.phase0_rad - g.fill_start_rad;
    const auto& sp = *g.parts[1 + k].spring;
    const double a = 0.5 * 13.5 * mm, b = 3.6 * mm;
    const Eigen::Vector3d v = sp.direction;
    Eigen::Vector3d er = pocket.centre_m;
    er.y() = 0.0;
    er.normalize();
    const Eigen::Vector3d u = (er - er.dot(v) * v).normalized();
    const Eigen::Vector3d centre = pocket.centre_m + 4.0 * b / (3.0 * kPi) * v;
    int held = 0, tried = 0;
    for (const double d_mm : {5.71, 7.03, 8.76, 8.97})
        for (const double u_mm : {-4.0, -2.0, 0.0, 2.0, 4.0}) {
            const double radius = 0.5 * d_mm * mm;
            auto one = one_spoon(g, k, radius, true, 0.05);
            ASSERT_TRUE(one.ok()) << one.error().message;
            dem::Simulation& sim = one->sim;
            // The wall point at u and its inward normal (the cup is the v <= 0 half ellipse).
            const double c = u_mm * mm / a, sn = -std::sqrt(1.0 - c * c);
            const Eigen::Vector3d wall = centre + a * c * u + b * sn * v;
            const Eigen::Vector3d n = -(c / a * u + sn / b * v).normalized();
            Eigen::Vector3d at = wall + (radius + 0.05 * mm) * n;
            at.y() = radius + 0.05 * mm;
            auto seed = sim.add_sphere(
                {radius, one->seed_material, at, Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero()});
            ASSERT_TRUE(seed.ok());
            auto run = sim.run_for((120.0 * kDeg - phase0) / g.rotor.omega_rad_s);
            ASSERT_TRUE(run.ok()) << run.error().message;
            double off = 1e9;
            if (sim.alive(*seed)) {
                Eigen::Vector3d dd =
                    sim.position(*seed) -
                    g.parts[g.rotor_part].motion.pose(sim.time_s()).apply(pocket.centre_m);
                dd.y() = 0.0;
                off = dd.norm();
            }
            const double opening = sim.wall_opening_m(one->finger);
            const bool in = off < pocket.capture_radius_m && opening > 0.5 * mm;
            std::printf("d %.2f mm at u %+.1f mm: %.2f mm off the pocket at 120 deg, finger open "
                        "%.2f mm: %s\n",
                        d_mm, u_mm, off / mm, opening / mm, in ? "clamped" : "lost");
            held += in ? 1 : 0;
            ++tried;
            EXPECT_TRUE(in) << d_mm << " mm at u " << u_mm;
        }
    std::printf("%d of %d clamped\n", held, tried);
}

} // namespace
