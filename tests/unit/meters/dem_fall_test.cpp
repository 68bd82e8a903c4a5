// The maximal scene's DEM fall (meters/dem_fall.hpp): (1) a seed released at a known velocity
// falls in the engine onto the landing slab and touch_belt() puts its first touch of the belt
// where drag-free free flight (analytic::free_flight, the minimal scene's stage) says; (2) a whole
// pickup-finger job with "scene_extent": "maximal" conserves its tubers with the fall stage on,
// lands every release on the belt plane, states the extent and is refused for a belt that cuts
// the meter.
#include "job_support.hpp"

#include "sowsim/analytic/operating.hpp"
#include "sowsim/dem/simulation.hpp"
#include "sowsim/meters/dem_fall.hpp"
#include "sowsim/meters/impact_speed.hpp"
#include "sowsim/meters/meter_geometry.hpp"
#include "sowsim/meters/meter_run.hpp"
#include "sowsim/runner/runner.hpp"
#include "sowsim/scene/job.hpp"

#include <gtest/gtest.h>
#include <omp.h>

#include <algorithm>
#include <cmath>
#include <string>

namespace {

using sowsim::dem::Vec3;
namespace dem = sowsim::dem;

struct Landing {
    double time_s = 0.0;
    double x_m = 0.0;
};

class RemovalLog final : public dem::Observer {
public:
    std::vector<dem::BodyRemoved> removed;
    void on_sample(const dem::Sample&) override {}
    void on_removed(const dem::BodyRemoved& e) override { removed.push_back(e); }
};

// One sphere from height_m above the belt (z = 0) with velocity (u, 0, w) in an empty box, the
// belt's landing slab as the run's removal region, as run_meter sets it up.
Landing fall_in_dem(double height_m, double u, double w, double radius_m, double dt_s) {
    dem::MaterialTable mats;
    const auto m = mats.add({"maize", 1200.0, 1e7, 0.3});
    mats.set_pair(m, m, {0.5, 0.3, 0.0, 0.3});
    dem::SimulationConfig cfg;
    cfg.dt_s = dt_s;
    cfg.domain = {Vec3(-1.0, -0.2, -2.0 * radius_m), Vec3(1.0, 0.2, height_m + 0.1)};
    cfg.force_time_step = true;
    cfg.threads = 1;
    auto sim = dem::Simulation::create(cfg, mats);
    EXPECT_TRUE(sim.ok()) << sim.error().message;
    const double slab = 1.5 * radius_m; // "the largest seed's radius" above the belt
    auto region = sim->add_removal_region({{Vec3(-1.0, -0.2, -radius_m), Vec3(1.0, 0.2, slab)}});
    EXPECT_TRUE(region.ok());
    auto id = sim->add_sphere({radius_m, m, Vec3(0.0, 0.0, height_m), Vec3(u, 0.0, w)});
    EXPECT_TRUE(id.ok());
    RemovalLog log;
    for (int chunk = 0; chunk < 1000 && log.removed.empty(); ++chunk)
        EXPECT_TRUE(sim->run(200, &log).ok());
    EXPECT_EQ(log.removed.size(), 1u);
    if (log.removed.empty())
        return {};
    const dem::BodyRemoved& e = log.removed[0];
    EXPECT_TRUE(e.region == region.value());
    const auto touch = sowsim::meters::touch_belt(e.time_s, e.position_m, e.velocity_m_s, radius_m,
                                                  0.0, -cfg.gravity_m_s2.z());
    EXPECT_NEAR(touch.position_m.z(), radius_m, 1e-12);
    return {touch.time_s, touch.position_m.x()};
}

TEST(DemFall, SeedReleasedAtAKnownVelocityLandsWhereDragFreeFreeFlightSays) {
    const double r = 0.004, dt = 2e-5;
    struct Case {
        double height, u, w;
    } cases[] = {{0.12, 0.0, 0.0}, {0.12, -0.7, -0.3}, {0.25, 1.2, 0.4}, {0.05, 0.3, -1.5}};
    for (const Case& c : cases) {
        const Landing got = fall_in_dem(c.height, c.u, c.w, r, dt);
        // The centre reaches the touch r above the belt: free flight over height - r. The
        // analytic stage's beta is below the horizontal, pointing backward.
        const double speed = std::hypot(c.u, c.w);
        const double beta = speed > 0.0 ? std::atan2(-c.w, -c.u) : 0.0;
        const auto f = sowsim::analytic::free_flight(0.0, speed, beta, c.height - r);
        // Tolerance: one step's travel (contact/step tolerance); velocity Verlet under constant
        // gravity is exact at the steps, so the agreement is far closer.
        const double step_travel = dt * std::hypot(speed, 9.81 * f.tau_s) + 1e-12;
        EXPECT_NEAR(got.x_m, f.dx_m, step_travel) << "h " << c.height << " u " << c.u;
        EXPECT_NEAR(got.time_s, f.tau_s, dt) << "h " << c.height << " u " << c.u;
        EXPECT_NEAR(got.x_m, f.dx_m, 1e-9) << "h " << c.height << " u " << c.u;
    }
}

TEST(DemFall, TouchBeltGoesBackForASeedAlreadyPastTheTouchAndLeavesARisingOneAlone) {
    // 1 mm below the touch height, falling at 2 m/s: the touch was ~0.5 ms ago.
    const auto back = sowsim::meters::touch_belt(1.0, Vec3(0.0, 0.0, 0.004), Vec3(0.5, 0.0, -2.0),
                                                 0.005, 0.0, 9.81);
    EXPECT_LT(back.time_s, 1.0);
    EXPECT_NEAR(back.time_s, 1.0 - 0.001 / 2.0, 2e-6);
    EXPECT_NEAR(back.position_m.x(), 0.5 * (back.time_s - 1.0), 1e-12);
    EXPECT_DOUBLE_EQ(back.position_m.z(), 0.005);
    const auto rising = sowsim::meters::touch_belt(1.0, Vec3(0.0, 0.0, 0.004), Vec3(0.0, 0.0, 1.0),
                                                   0.005, 0.0, 9.81);
    EXPECT_DOUBLE_EQ(rising.time_s, 1.0);
}

// The maximal scene's time step: a falling seed strikes parts down to the lowest one over the fall
// column, never the belt (the landing slab takes it out first), so the impact speed must not grow
// with the belt's depth. Before, the slab stood in for the outlet and a 300 mm drop set the step.
TEST(DemFall, MaximalImpactSpeedFallsToTheLowestPartNotToTheBelt) {
    for (const char* device : {"horizontal_disc", "cell_wheel", "finger_spoon", "pickup_finger"}) {
        auto spec = sowsim::scene::parse_job_document(
            std::string(R"({"fidelity": "dem_coarse", "scene": {"device": ")") + device + R"("}})");
        ASSERT_TRUE(spec.ok()) << device << ": " << spec.error().message;
        auto geo_r = sowsim::meters::build_geometry(spec.value().scene);
        ASSERT_TRUE(geo_r.ok()) << device << ": " << geo_r.error().message;
        const auto& geo = geo_r.value();
        double lowest_part_m = 1e30;
        for (const auto& p : geo.parts)
            for (const Vec3& v : p.mesh.vertices())
                lowest_part_m = std::min(lowest_part_m, v.z());
        const double drop_near = geo.drop_point_m.z() - lowest_part_m + 0.05;
        const double r = 0.004;
        auto near = sowsim::meters::plan_fall_stage(geo, drop_near, r, "/d");
        auto far = sowsim::meters::plan_fall_stage(geo, drop_near + 0.4, r, "/d");
        ASSERT_TRUE(near.ok() && far.ok()) << device;
        const auto minimal = sowsim::meters::highest_impact_speed(geo);
        const auto a = sowsim::meters::highest_impact_speed(geo, near.value().landing_region);
        const auto b = sowsim::meters::highest_impact_speed(geo, far.value().landing_region);
        EXPECT_DOUBLE_EQ(a.free_fall_m, b.free_fall_m) << device << ": the belt's depth moved it";
        EXPECT_DOUBLE_EQ(a.speed_m_s, b.speed_m_s) << device;
        EXPECT_GE(a.free_fall_m, minimal.free_fall_m) << device;
        // The column (drift bound over the fall) covers every part here, so the lowest part
        // vertex sets the fall unless a pocket or the outlet plane is lower.
        const double lowest_m =
            std::min(lowest_part_m, geo.seed_source.max.z() - minimal.free_fall_m);
        EXPECT_NEAR(a.free_fall_m, geo.seed_source.max.z() - lowest_m, 1e-12) << device;
        // The old rule (the slab in the outlet's place, and no builder's own longest fall)
        // charged the fall to the belt.
        auto slab_as_outlet = geo;
        slab_as_outlet.outlet = far.value().landing_region;
        slab_as_outlet.highest_free_fall_m.reset();
        EXPECT_GT(sowsim::meters::highest_impact_speed(slab_as_outlet).free_fall_m,
                  a.free_fall_m + 0.4)
            << device;
    }
}

// "Every part" (GeometryOptions::every_part, the maximal scene): the disc builder adds the disc's
// bottom face, hub and rim and the hopper lid, and stops listing them as left out.
TEST(DemFall, EveryPartDiscBuildsTheBottomFaceRimAndLid) {
    auto spec = sowsim::scene::parse_job_document(
        R"({"fidelity": "dem_coarse", "scene": {"device": "horizontal_disc"}})");
    ASSERT_TRUE(spec.ok()) << spec.error().message;
    auto minimal = sowsim::meters::build_geometry(spec.value().scene);
    auto every = sowsim::meters::build_geometry(spec.value().scene, {.every_part = true});
    ASSERT_TRUE(minimal.ok() && every.ok());
    ASSERT_EQ(minimal.value().parts.size(), every.value().parts.size());
    // Triangles of a part lying flat at height z (all three corners there).
    auto flat_at = [](const sowsim::meters::MeterPart& p, double z) {
        const auto& v = p.mesh.vertices();
        int n = 0;
        for (const auto& t : p.mesh.triangles())
            n += std::fabs(v[t[0]].z() - z) < 1e-12 && std::fabs(v[t[1]].z() - z) < 1e-12 &&
                 std::fabs(v[t[2]].z() - z) < 1e-12;
        return n;
    };
    auto top_z = [](const sowsim::meters::MeterPart& p) {
        double z = -1e30;
        for (const Vec3& v : p.mesh.vertices())
            z = std::max(z, v.z());
        return z;
    };
    for (std::size_t i = 0; i < every.value().parts.size(); ++i) {
        const auto& a = minimal.value().parts[i];
        const auto& b = every.value().parts[i];
        if (a.name == "disc") {
            EXPECT_EQ(flat_at(a, 0.0), 0) << "the minimal disc has no bottom face";
            EXPECT_GT(flat_at(b, 0.0), 100) << "the bottom face, cells open through it";
            EXPECT_GT(b.mesh.triangles().size(), a.mesh.triangles().size() + 200);
        } else if (a.name == "hopper") {
            EXPECT_EQ(flat_at(a, top_z(a)), 0);
            EXPECT_GT(flat_at(b, top_z(b)), 10) << "the lid";
            EXPECT_GE(top_z(b), every.value().seed_source.max.z());
        } else {
            EXPECT_EQ(a.mesh.triangles().size(), b.mesh.triangles().size()) << a.name;
        }
    }
    auto lists = [](const sowsim::meters::MeterGeometry& g, const std::string& what) {
        for (const auto& l : g.left_out)
            if (l.find(what) != std::string::npos)
                return true;
        return false;
    };
    EXPECT_TRUE(lists(minimal.value(), "disc rim, hub and bottom face"));
    EXPECT_FALSE(lists(every.value(), "disc rim, hub and bottom face"));
    EXPECT_TRUE(lists(every.value(), "frame, drive shaft")) << "still left out: unpublished";
}

using sowsim::test::run;

std::string pickup_job(const std::string& dem, const std::string& release = "") {
    return R"({"fidelity": "dem_coarse", "seed": 7, "replicates": 1, "dem": {)" + dem +
           R"(}, "scene": {"device": "pickup_finger", )" + release +
           R"("sample": {"spacings_per_replicate": 12}}})";
}

using sowsim::test::setting;

TEST(DemFall, MaximalPickupJobConservesTubersAndLandsEveryReleaseOnTheBelt) {
    omp_set_num_threads(1);
    const std::string doc = pickup_job(R"("scene_extent": "maximal")");
    auto spec = sowsim::scene::parse_job_document(doc);
    ASSERT_TRUE(spec.ok()) << spec.error().message;
    const double drop_height_m = spec.value().scene.analytic.pickup_finger.release.drop_height_m;
    auto out_r = run(doc);
    ASSERT_TRUE(out_r.ok()) << out_r.error().message;
    const auto& out = out_r.value();
    ASSERT_EQ(out.replicate_results.size(), 1u);
    const auto& rep = out.replicate_results[0];
    ASSERT_TRUE(rep.dem.has_value());
    const auto& d = *rep.dem;
    EXPECT_TRUE(d.fall_in_dem);
    EXPECT_EQ(d.seeds_inserted, d.seeds_in_box_at_end + d.seeds_released + d.seeds_removed);
    EXPECT_GE(d.seeds_released_counted, 13);
    // The belt lies drop_height_m (the scene's default) below the drop point, and a landing is
    // its first touch: a tuber's centre one radius above it.
    EXPECT_GT(drop_height_m, 0.05);
    EXPECT_NEAR(d.belt_z_m, d.drop_point_m.z() - drop_height_m, 1e-12);
    int landings = 0;
    for (const auto& e : d.events) {
        if (e.kind != sowsim::meters::SeedEventKind::released)
            continue;
        ++landings;
        const double above = e.position_m.z() - d.belt_z_m;
        EXPECT_GT(above, 0.012) << "body " << e.body; // tubers are 25-35 mm across
        EXPECT_LT(above, 0.035) << "body " << e.body;
        EXPECT_LT(e.velocity_m_s.z(), -std::sqrt(2.0 * 9.81 * 0.5 * drop_height_m))
            << "a seed falling the drop height lands faster than half that fall gives";
    }
    EXPECT_EQ(landings, d.seeds_released);
    EXPECT_EQ(setting(out, "overridden_by_job"), "scene_extent");
    EXPECT_EQ(setting(out, "scene_extent").rfind("maximal", 0), 0u) << setting(out, "scene_extent");
    EXPECT_NE(setting(out, "fall_stage").find("belt plane"), std::string::npos);
    EXPECT_NE(setting(out, "impact_speed_m_s").find("lowest point of a part over the fall column"),
              std::string::npos)
        << setting(out, "impact_speed_m_s");
    ASSERT_EQ(rep.output.spacings_m.size(), 12u);
    for (double s : rep.output.spacings_m)
        EXPECT_TRUE(std::isfinite(s) && s >= 0.0);
    EXPECT_TRUE(std::isfinite(rep.output.indices.qualified_pct));
}

TEST(DemFall, MaximalSceneRefusesABeltThatCutsTheMeterNamingTheDropHeight) {
    auto out_r =
        run(pickup_job(R"("scene_extent": "maximal")", R"("release": {"drop_height_m": 0.01}, )"));
    ASSERT_FALSE(out_r.ok());
    ASSERT_FALSE(out_r.error().fields.empty()) << out_r.error().message;
    EXPECT_EQ(out_r.error().fields[0].path, "/scene/release/drop_height_m");
    EXPECT_NE(out_r.error().message.find("maximal scene's belt plane"), std::string::npos)
        << out_r.error().message;
}

} // namespace
