// The pickup-finger potato meter at dem_coarse through runner::run_job (whole tubers, 20 spacings,
// 1 replicate, 2 threads): the tubers fill the open clamps in the seed box, the splints close on
// them, the clearing strokes tilt the splints, the clamps carry them over the top and drop them
// into the outlet: >= 20 counted releases, tubers conserved, finite indices, the same run twice
// gives identical events, and at most a quarter of the read-outs hold more than one tuber. The
// tilt's shedding is tested on a two-tuber rig (pickup_finger_geometry_test).
#include "job_support.hpp"

#include "sowsim/meters/meter_geometry.hpp"
#include "sowsim/meters/meter_run.hpp"
#include "sowsim/runner/runner.hpp"
#include "sowsim/scene/job.hpp"

#include <gtest/gtest.h>
#include <omp.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <map>
#include <string>
#include <vector>

namespace {

std::string pickup_job(int spacings, const std::string& extra = "") {
    return R"({"fidelity": "dem_coarse", "seed": 7, "replicates": 1)" + extra +
           R"(, "scene": {"device": "pickup_finger", "sample": {"spacings_per_replicate": )" +
           std::to_string(spacings) + "}}}";
}

using sowsim::test::run;

} // namespace

TEST(DemPickupJob, CoarseFillsClampsCarriesAndDropsTubers) {
    omp_set_num_threads(2);
    const std::string doc = pickup_job(20);
    const auto t0 = std::chrono::steady_clock::now();
    auto a_r = run(doc);
    const double wall =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    ASSERT_TRUE(a_r.ok()) << a_r.error().message;
    const auto& a = a_r.value();
    ASSERT_EQ(a.replicate_results.size(), 1u);
    const auto& rep = a.replicate_results[0];
    ASSERT_TRUE(rep.dem.has_value());
    const auto& d = *rep.dem;
    int counted = 0, singles = 0, doubles = 0, more = 0, empty = 0;
    for (const auto& r : d.readings) {
        if (!r.counted)
            continue;
        ++counted;
        singles += r.seeds == 1 ? 1 : 0;
        doubles += r.seeds == 2 ? 1 : 0;
        more += r.seeds > 2 ? 1 : 0;
        empty += r.seeds == 0 ? 1 : 0;
    }
    std::printf("pickup finger dem_coarse: inserted %lld released %lld (counted %lld) removed %lld "
                "(crushed %lld) in box %lld, %.3f s simulated, %lld steps, %.2f s wall, %.2f s "
                "cpu; counted read-outs %d: %d empty, %d single, %d double, %d more\n",
                static_cast<long long>(d.seeds_inserted), static_cast<long long>(d.seeds_released),
                static_cast<long long>(d.seeds_released_counted),
                static_cast<long long>(d.seeds_removed), static_cast<long long>(d.seeds_crushed),
                static_cast<long long>(d.seeds_in_box_at_end), d.simulated_s,
                static_cast<long long>(d.steps), wall, d.cpu_s, counted, empty, singles, doubles,
                more);
    EXPECT_GE(d.seeds_released_counted, 20);
    // Extras do not ride the housing over the top: at most a quarter of the counted read-outs
    // hold two or more tubers (8 of 20 with the shell 5 mm outside the splints' ends on the
    // rising side, where a tuber lying on it rode a splint's leading edge; 50 spacings, seeds 1-4:
    // 8.6-17.9 % with the stand-off, 35.6-37.5 % over seeds 1-2 before).
    EXPECT_LE(4 * (doubles + more), counted) << doubles << " double, " << more << " more";
    EXPECT_EQ(d.seeds_inserted, d.seeds_in_box_at_end + d.seeds_released + d.seeds_removed);
    EXPECT_GT(singles, 0);
    EXPECT_EQ(rep.output.spacings_m.size(), 20u);
    const auto& s = rep.output.indices;
    EXPECT_TRUE(std::isfinite(s.qualified_pct) && std::isfinite(s.multiple_pct) &&
                std::isfinite(s.miss_pct) && std::isfinite(s.cv_all_pct));
    EXPECT_NEAR(s.qualified_pct + s.multiple_pct + s.miss_pct, 100.0, 1e-9);
    EXPECT_LT(wall, 60.0);

    // The same job again at the same thread count: the same run, step for step.
    auto b_r = run(doc);
    ASSERT_TRUE(b_r.ok()) << b_r.error().message;
    const auto& e = *b_r.value().replicate_results.at(0).dem;
    EXPECT_EQ(e.steps, d.steps);
    EXPECT_EQ(e.seeds_inserted, d.seeds_inserted);
    ASSERT_EQ(e.events.size(), d.events.size());
    for (std::size_t i = 0; i < d.events.size(); ++i) {
        EXPECT_EQ(e.events[i].time_s, d.events[i].time_s);
        EXPECT_EQ(e.events[i].position_m, d.events[i].position_m);
        EXPECT_EQ(e.events[i].velocity_m_s, d.events[i].velocity_m_s);
    }
    EXPECT_EQ(b_r.value().replicate_results[0].output.spacings_m, rep.output.spacings_m);
}

// dem_coarse's softening rule (runner/dem_level.cpp): a whole tuber (G 2 MPa, 52 g) struck at the
// time step's highest impact speed must peak under 0.2 r, which needs about x 0.48 of its G. At the
// level's floor x 0.05 tubers run into each other past the 0.25 r overlap guard: over these 20
// spacings the job fails on the guard once a fourth tuber would be taken out as crushed (with the
// clearing tilt; 3 crushed and a finished job before it), at the rule's scale at most one is. The
// rule and both of its figures are stated in level_settings.
TEST(DemPickupJob, CoarseSofteningRuleKeepsTubersOffTheOverlapGuard) {
    omp_set_num_threads(2);
    auto ruled = run(pickup_job(20));
    ASSERT_TRUE(ruled.ok()) << ruled.error().message;
    double scale = 0.0;
    std::string rule;
    for (const auto& s : ruled.value().level_settings) {
        if (s.name == "shear_modulus_scale")
            scale = std::atof(s.text.c_str());
        if (s.name == "shear_modulus_scale_rule")
            rule = s.text;
    }
    std::printf("rule: %s\n", rule.c_str());
    EXPECT_GT(scale, 0.3);
    EXPECT_LE(scale, 1.0);
    EXPECT_NE(rule.find("held"), std::string::npos) << rule;
    EXPECT_NE(rule.find("struck"), std::string::npos) << rule;
    EXPECT_NE(rule.find("splint_"), std::string::npos) << "names the sprung part: " << rule;

    const long long crushed_ruled = ruled.value().replicate_results.at(0).dem->seeds_crushed;
    auto floor = run(pickup_job(20, R"(, "dem": {"shear_modulus_scale": 0.05})"));
    // At the floor the tubers either fail the job on the overlap guard (named) or at least two
    // are taken out as crushed.
    const long long crushed_floor =
        floor.ok() ? floor.value().replicate_results.at(0).dem->seeds_crushed : -1;
    std::printf("crushed: %lld at x %g; at x 0.05 %s\n", crushed_ruled, scale,
                floor.ok() ? ("finished, " + std::to_string(crushed_floor) + " crushed").c_str()
                           : floor.error().message.c_str());
    if (floor.ok()) {
        EXPECT_GE(crushed_floor, 2);
        EXPECT_LT(crushed_ruled, crushed_floor);
    } else {
        EXPECT_NE(floor.error().message.find("overlap"), std::string::npos)
            << floor.error().message;
        EXPECT_LE(crushed_ruled, 1);
    }
}

// The clearing strokes and the read-out in whole jobs at the study's slowest and a fast belt speed
// (4.6 and 7.0 km/h, several clamp passes each): the switch climbs each roller over a fixed disc
// angle and comes back in the leaf spring's fixed time, so at 4.6 km/h the three strokes are
// apart and at 7.0 km/h the splint stays tilted from the first roller to the last; every read-out
// of the job happens where a tuber let go at the last roller has flown the study's clearing
// trajectory out of the pocket's reach (at the end of the last stroke, where it was read before,
// that tuber is still within half the reach), and the job states the timing as an assumption.
TEST(DemPickupJob, ClearingStrokesAndReadOutFollowTheBeltSpeed) {
    omp_set_num_threads(2);
    constexpr double kPi = 3.14159265358979323846, kDeg = kPi / 180.0;
    struct Pass {
        double omega = 0.0, return_deg = 0.0, return_ms = 0.0;
        bool held = false;
    };
    std::vector<Pass> passes;
    for (const char* kmh : {"4.6", "7.0"}) {
        const std::string doc =
            R"({"fidelity": "dem_coarse", "seed": 11, "replicates": 1, "scene": {"device": )"
            R"("pickup_finger", "operating": {"planter_speed_kmh": )" +
            std::string(kmh) + R"(, "spacing_m": 0.2}, "sample": {"spacings_per_replicate": 12}}})";
        auto spec = sowsim::scene::parse_job_document(doc);
        ASSERT_TRUE(spec.ok()) << spec.error().message;
        auto geo = sowsim::meters::build_geometry(spec.value().scene);
        ASSERT_TRUE(geo.ok()) << geo.error().message;
        const auto& g = geo.value();
        std::map<std::string, double> dim(g.dimensions.begin(), g.dimensions.end());
        Pass p;
        p.omega = g.rotor.omega_rad_s;
        p.return_deg = dim.at("clearing_stroke_return_deg");
        p.return_ms = dim.at("clearing_spring_return_ms");
        p.held = dim.at("clearing_switch_held_between_rollers") == 1.0;
        passes.push_back(p);

        // The let-go tuber's flight (the study's trajectory) against the splint centre.
        const double R = 1e-3 * dim.at("clearing_switch_radius_mm");
        const double th0 = dim.at("clearing_roller_angles_deg_last") * kDeg;
        const auto apart = [&](double theta_deg) {
            const double t = (theta_deg * kDeg - th0) / p.omega, v0 = p.omega * R;
            const double x = R * std::cos(th0) - v0 * t * std::sin(th0);
            const double y = R * std::sin(th0) + v0 * t * std::cos(th0) - 4.905 * t * t;
            return std::hypot(x - R * std::cos(th0 + p.omega * t),
                              y - R * std::sin(th0 + p.omega * t));
        };
        const double reach = g.pockets.at(0).capture_radius_m;
        const double readout_deg = dim.at("readout_deg");
        EXPECT_GE(apart(readout_deg), reach) << kmh;
        EXPECT_LT(apart(readout_deg - 0.1), reach) << kmh;
        EXPECT_LT(apart(dim.at("clearing_end_deg")), 0.5 * reach) << kmh;

        sowsim::runner::NullControl control;
        auto out = sowsim::runner::run_job(spec.value(), control);
        ASSERT_TRUE(out.ok()) << out.error().message;
        const auto& rec = *out.value().replicate_results.at(0).dem;
        ASSERT_GE(rec.readings.size(), 10u) << kmh;
        EXPECT_EQ(rec.seeds_inserted,
                  rec.seeds_in_box_at_end + rec.seeds_released + rec.seeds_removed);
        // Each read-out where its clamp stands at the read-out angle (to one time step's turn).
        for (const auto& r : rec.readings) {
            const double theta =
                g.pockets.at(static_cast<std::size_t>(r.pocket)).phase0_rad + p.omega * r.time_s;
            const double off = std::remainder(theta - readout_deg * kDeg, 2.0 * kPi);
            EXPECT_LT(std::fabs(off), p.omega * rec.dt_s * 1.001) << kmh << " t " << r.time_s;
        }
        bool stated = false;
        for (const auto& a : out.value().assumptions)
            stated = stated || (a.text.find("clearing rollers") != std::string::npos &&
                                a.text.find("read-out") == std::string::npos);
        EXPECT_TRUE(stated) << kmh;
    }
    EXPECT_FALSE(passes[0].held);
    EXPECT_TRUE(passes[1].held);
    EXPECT_NEAR(passes[0].return_ms, passes[1].return_ms, 1e-9);
    EXPECT_NEAR(passes[1].return_deg / passes[0].return_deg, passes[1].omega / passes[0].omega,
                1e-9);
}

// The pickup calibration's first design point (tests/bench/calibration/pickup_finger.request.json:
// 62 mm splints, 5 mm clearing shift, 4.6 km/h, the calibration's seed): with the front cover 80
// mm off the disc face (the splint's widest gap and 10 mm) loose tubers rode on the cover and the
// housing, and a tuber the disc or a splint carried came under one of them: with less than two
// tubers' room the pair wedges, both walls' friction lock it and the disc crushes the lower
// tuber. The job failed at 3.49 s on the overlap guard with 3 tubers already crushed. The cover
// now stands two of the largest tubers behind the splint at its filling gap; the design point
// runs its 30 spacings with at most one tuber crushed.
TEST(DemPickupJob, CalibrationCornerRunsWithoutJammingTubersAgainstTheCover) {
    omp_set_num_threads(2);
    const std::string doc =
        R"({"fidelity": "dem_coarse", "seed": 4683913034585344, "replicates": 1, "scene": )"
        R"({"device": "pickup_finger", "operating": {"planter_speed_kmh": 4.6, "spacing_m": 0.2},)"
        R"( "geometry": {"splint_length_mm": 62, "clearing_shift_mm": 5}, "seeds": {"material":)"
        R"( "potato cut seed tuber", "mixture": [{"class": "potato_whole"}]}, "sample":)"
        R"( {"spacings_per_replicate": 30}}})";
    auto spec = sowsim::scene::parse_job_document(doc);
    ASSERT_TRUE(spec.ok()) << spec.error().message;
    auto geo = sowsim::meters::build_geometry(spec.value().scene);
    ASSERT_TRUE(geo.ok()) << geo.error().message;
    std::map<std::string, double> dim(geo->dimensions.begin(), geo->dimensions.end());
    const auto& seeds = spec.value().scene.analytic.pickup_finger.seeds.classes;
    ASSERT_EQ(seeds.size(), 1u);
    const double largest_mm = seeds[0].length_mm.mean + 2.0 * seeds[0].length_mm.sd;
    EXPECT_GE(dim.at("box_depth_mm"),
              spec.value().scene.splint_gaps.fill_mm + 2.0 * largest_mm - 1e-9);
    // The cover's face lies at that depth.
    for (const auto& part : geo->parts)
        if (part.name == "cover") {
            const auto b = part.mesh.bounds();
            EXPECT_NEAR(-1e3 * b.lo.y(), dim.at("box_depth_mm"), 1e-6);
        }

    sowsim::runner::NullControl control;
    auto out = sowsim::runner::run_job(spec.value(), control);
    ASSERT_TRUE(out.ok()) << out.error().message;
    const auto& rec = *out.value().replicate_results.at(0).dem;
    std::printf("design point 0: inserted %lld released %lld crushed %lld, %.3f s simulated, "
                "%.2f CPU s\n",
                static_cast<long long>(rec.seeds_inserted),
                static_cast<long long>(rec.seeds_released),
                static_cast<long long>(rec.seeds_crushed), rec.simulated_s, rec.cpu_s);
    EXPECT_GT(rec.simulated_s, 3.5); // past where it jammed
    EXPECT_LE(rec.seeds_crushed, 1);
    EXPECT_GE(rec.seeds_released, 30);
    EXPECT_EQ(rec.seeds_inserted, rec.seeds_in_box_at_end + rec.seeds_released + rec.seeds_removed);
}

// The read-out counts what the clamps carry to the drop, and only that. A clamped tuber lies
// between the disc face and its splint, over the splint's outline or touching the splint (pressed
// by its edge); a tuber counted by a clamp is not counted again by the clamps behind it before
// that clamp reaches the drop. So (a) the tubers the counted read-outs hold reach the drop
// attributed to their clamp: when the whole capture sphere counted, a shed tuber lodged by the
// housing's step was counted by each clamp passing it (seed 7: five clamps) and released once
// (50 spacings, seed 1: at least 60 tubers counted, 48 attributed releases); (b) the read-out does
// not miss what a clamp holds: its empty share stays within 10 points of the belt's misses (the
// outline alone, without the touching tubers, read 38-49 % of the clamps empty against the belt's
// 18-24 % over seeds 1-4). The releases no clamp held at the read-out are extras carried outside
// the clamps (seeds 1-4: 9-13 of 52-53 releases), most of the belt's multiples.
TEST(DemPickupJob, ReadOutCountsTheTubersTheClampsCarryToTheDrop) {
    omp_set_num_threads(2);
    auto spec = sowsim::scene::parse_job_document(pickup_job(30));
    ASSERT_TRUE(spec.ok()) << spec.error().message;
    auto geo = sowsim::meters::build_geometry(spec.value().scene);
    ASSERT_TRUE(geo.ok()) << geo.error().message;
    const auto& g = spec.value().scene.analytic.pickup_finger.geometry;
    const double half_diagonal_m = 0.5e-3 * std::hypot(g.splint_length_mm, g.splint_width_mm);
    EXPECT_GT(geo->pockets.at(0).capture_radius_m, half_diagonal_m + 0.02);
    ASSERT_TRUE(geo->pockets.at(0).hold.has_value());

    sowsim::runner::NullControl control;
    auto out = sowsim::runner::run_job(spec.value(), control);
    ASSERT_TRUE(out.ok()) << out.error().message;
    const auto& rep = out.value().replicate_results.at(0);
    const auto& rec = *rep.dem;
    int released = 0, attributed = 0, counted_readouts = 0, counted_tubers = 0, empty = 0;
    for (const auto& e : rec.events)
        if (e.kind == sowsim::meters::SeedEventKind::released) {
            ++released;
            attributed += e.pocket >= 0 && e.counted ? 1 : 0;
        }
    // A clamp read less than its carry to the drop before the run's end still holds its tubers.
    const double carry_s = std::fmod(geo->release_rad - geo->readout_rad + 4.0 * M_PI, 2.0 * M_PI) /
                           std::fabs(geo->rotor.omega_rad_s);
    for (const auto& r : rec.readings)
        if (r.counted && r.time_s + carry_s < rec.simulated_s) {
            ++counted_readouts;
            counted_tubers += r.seeds;
            empty += r.seeds == 0 ? 1 : 0;
        }
    const double empty_pct = 100.0 * empty / std::max(counted_readouts, 1);
    std::printf("releases %d, attributed to a counted clamp %d; counted read-outs %d holding %d "
                "tubers, %d empty (%.1f %%); belt miss %.1f %%\n",
                released, attributed, counted_readouts, counted_tubers, empty, empty_pct,
                rep.output.indices.miss_pct);
    ASSERT_GE(released, 30);
    ASSERT_GE(counted_readouts, 20);
    EXPECT_GE(attributed, 0.9 * counted_tubers);
    EXPECT_LE(empty_pct, rep.output.indices.miss_pct + 10.0);
}

// The convergence ladder's spheres_per_seed = 5 rung (schemas/examples/trade_studies/
// pickup_finger_convergence.json at 4 spacings, seed 7): 5-sphere tubers touch through spheres
// of 17.3 mm radius with the whole 52 g tuber behind them, so the softening rule bounds the
// struck overlap of the clump's smallest sphere (x 0.98 here). At the level's floor x 0.05, which
// clumps kept before, the rung failed on the overlap guard against splint_03 at 1.85 s with 3
// tubers already crushed. The rule is stated in level_settings with the clump's sphere.
TEST(DemPickupJob, FiveSphereTubersKeepOffTheOverlapGuard) {
    omp_set_num_threads(2);
    const std::string doc =
        R"({"fidelity": "dem_coarse", "seed": 7, "replicates": 1, "dem": {"spheres_per_seed": 5},
            "scene": {"device": "pickup_finger", "operating": {"planter_speed_kmh": 6.0,
            "spacing_m": 0.2}, "sample": {"spacings_per_replicate": 4}}})";
    auto out = run(doc);
    ASSERT_TRUE(out.ok()) << out.error().message;
    double scale = 0.0;
    std::string rule;
    for (const auto& s : out.value().level_settings) {
        if (s.name == "shear_modulus_scale")
            scale = std::atof(s.text.c_str());
        if (s.name == "shear_modulus_scale_rule")
            rule = s.text;
    }
    const auto& d = *out.value().replicate_results.at(0).dem;
    std::printf("rule: %s\nx %g: %lld released (%lld counted), %lld crushed, %.3f s simulated, "
                "%lld steps, %.2f s cpu\n",
                rule.c_str(), scale, static_cast<long long>(d.seeds_released),
                static_cast<long long>(d.seeds_released_counted),
                static_cast<long long>(d.seeds_crushed), d.simulated_s,
                static_cast<long long>(d.steps), d.cpu_s);
    EXPECT_GT(scale, 0.3);
    EXPECT_NE(rule.find("5-sphere"), std::string::npos) << rule;
    EXPECT_EQ(d.seeds_crushed, 0);
    EXPECT_GE(d.seeds_released_counted, 4);
    EXPECT_EQ(d.seeds_inserted, d.seeds_in_box_at_end + d.seeds_released + d.seeds_removed);
}
