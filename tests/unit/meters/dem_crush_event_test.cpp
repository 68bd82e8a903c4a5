// A crushed seed's event names what crushed it. The pickup finger's dem_coarse job at the level's
// softening floor (G x 0.05) runs tubers into each other and the splints past the 0.25 r overlap
// guard within its first simulated second and the job fails on the fourth crush (the crush limit
// is 3). With the seed mass kept above the open splints and the top-up keeping the drawn sizes'
// shares: crushed at 0.384 and 0.431 s, a third after 0.50 s, the fourth at 0.536 s (seed mass
// above the splints, old top-up: 0.432, 0.464, 0.593, fourth at 0.692 s; mass to the splints'
// inner ends: 3 by 0.75 s). With the seed-box wall leaning with the drop's flight and the wider
// carrying channel: crushed at 0.263, 0.286 and 0.330 s (zones 258-286 deg, seed on seed), the
// fourth at 0.387 s. Run here to 0.30 s, each crushed event must name either a part of the
// built meter or another seed, with the overlap at the trip at least the guard's limit, and the
// zone angle of its position about the rotor axis. The crush times above were measured with the
// clearing rollers at 20/30/40 deg, so the scene keeps them there: at the default 36/46/56 deg the
// run, chaotic at this softness, reaches the fourth crush at 0.467 s (the job then fails), and what
// is tested here is the crush event's naming, not where the rollers stand.
#include "sowsim/dem/config.hpp"
#include "sowsim/meters/meter_geometry.hpp"
#include "sowsim/meters/meter_run.hpp"
#include "sowsim/runner/runner.hpp"
#include "sowsim/scene/job.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <numbers>
#include <string>

namespace {

constexpr double pi = std::numbers::pi;

TEST(DemCrushEvent, CrushedSeedNamesThePartOrSeedItWasPressedInto) {
    auto spec = sowsim::scene::parse_job_document(
        R"({"fidelity": "dem_coarse", "seed": 7, "replicates": 1, "dem": {"shear_modulus_scale": 0.05},
            "scene": {"device": "pickup_finger", "geometry": {"clearing_release_angle_deg": 30},
                      "sample": {"spacings_per_replicate": 20}}})");
    ASSERT_TRUE(spec.ok()) << spec.error().message;
    auto settings = sowsim::runner::dem_run_settings(spec.value());
    ASSERT_TRUE(settings.ok()) << settings.error().message;
    sowsim::meters::MeterRunSettings s = settings.value();
    s.max_simulated_s = 0.30;
    s.releases_wanted = 1000;
    s.threads = 2;
    auto run = sowsim::meters::run_meter(spec.value().scene, s, spec.value().seed, 0);
    ASSERT_TRUE(run.ok()) << run.error().message;
    auto geo = sowsim::meters::build_geometry(spec.value().scene, {});
    ASSERT_TRUE(geo.ok()) << geo.error().message;
    const auto& parts = geo.value().parts;
    const auto& axis = geo.value().rotor;
    const double limit = sowsim::dem::GuardOptions{}.max_overlap_fraction;

    int crushed = 0;
    for (const auto& e : run.value().events) {
        // Every event's zone angle is its position's angle about the rotor axis.
        const sowsim::meters::Vec3 v = e.position_m - axis.point_m;
        double a = std::atan2(v.dot(axis.dir.cross(axis.angle_reference_dir)),
                              v.dot(axis.angle_reference_dir));
        a = a < 0.0 ? a + 2.0 * pi : a;
        EXPECT_NEAR(e.zone_angle_rad, a, 1e-12) << "body " << e.body;
        if (e.kind != sowsim::meters::SeedEventKind::crushed) {
            EXPECT_EQ(e.partner_part, -1);
            EXPECT_EQ(e.partner_body, -1);
            continue;
        }
        ++crushed;
        std::printf("crushed body %u at t %.4f s, zone %.1f deg: against %s, overlap %.4f r\n",
                    e.body, e.time_s, e.zone_angle_rad * 180.0 / pi,
                    e.partner_part < 0
                        ? ("body " + std::to_string(e.partner_body)).c_str()
                        : ("part " + parts[static_cast<std::size_t>(e.partner_part)].name).c_str(),
                    e.partner_overlap);
        EXPECT_NE(e.partner_part >= 0, e.partner_body >= 0) << "one partner, part or seed";
        if (e.partner_part >= 0)
            EXPECT_LT(e.partner_part, static_cast<std::int32_t>(parts.size()));
        else
            EXPECT_NE(e.partner_body, static_cast<std::int64_t>(e.body));
        EXPECT_GE(e.partner_overlap, limit);
        EXPECT_LT(e.partner_overlap, 1.0);
    }
    EXPECT_EQ(crushed, run.value().seeds_crushed);
    EXPECT_GE(crushed, 1) << "the floor's softening no longer crushes tubers here: pick a scene "
                             "that does";
}

} // namespace
