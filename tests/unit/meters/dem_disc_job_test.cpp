// The horizontal disc at dem_coarse and dem_fine through runner::run_job: bounded jobs that fill
// and release seeds, conserve them, repeat bit-identically at a fixed thread count and give
// finite indices from the DEM releases. (Cost figures: tests/bench/meters.)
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
#include <map>
#include <string>
#include <vector>

namespace {

std::string disc_job(const std::string& fidelity, int spacings, int replicates) {
    return R"({"fidelity": ")" + fidelity + R"(", "seed": 7, "replicates": )" +
           std::to_string(replicates) +
           R"(, "scene": {"device": "horizontal_disc",
               "operating": {"planter_speed_kmh": 7.0, "spacing_m": 0.15},
               "seeds": {"mixture": [{"class": "maize_dan_yu_508"}]},
               "sample": {"spacings_per_replicate": )" +
           std::to_string(spacings) + "}}}";
}

sowsim::runner::JobOutput run(const std::string& doc) {
    auto spec = sowsim::scene::parse_job_document(doc);
    EXPECT_TRUE(spec.ok()) << (spec.ok() ? "" : spec.error().message);
    if (!spec.ok())
        return {};
    sowsim::runner::NullControl control;
    auto out = sowsim::runner::run_job(spec.value(), control);
    EXPECT_TRUE(out.ok()) << (out.ok() ? "" : out.error().message);
    return out.ok() ? std::move(out.value()) : sowsim::runner::JobOutput{};
}

double metric(const sowsim::runner::JobOutput& out, const std::string& name) {
    for (const auto& m : out.metrics)
        if (m.name == name)
            return m.stats.mean;
    ADD_FAILURE() << "no metric " << name;
    return std::nan("");
}

// The disc's dem_coarse run settings for its first 0.6 s (the hopper's fill and the first cells),
// a particle frame every `frame_every_steps`.
sowsim::meters::MeterRunSettings short_coarse_run(std::int64_t frame_every_steps) {
    sowsim::meters::MeterRunSettings s;
    s.shear_modulus_scale = 0.05;
    s.rayleigh_fraction = 0.35;
    s.max_simulated_s = 0.6;
    s.settle_s = 0.1;
    s.releases_wanted = 1000;
    s.snapshot_every_steps = frame_every_steps;
    return s;
}

} // namespace

TEST(DemDiscJob, CoarseFillsReleasesConservesAndRepeats) {
    omp_set_num_threads(2);
    const auto t0 = std::chrono::steady_clock::now();
    const auto a = run(disc_job("dem_coarse", 20, 1));
    const double wall =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    ASSERT_EQ(a.replicate_results.size(), 1u);
    const auto& rep = a.replicate_results[0];
    ASSERT_TRUE(rep.dem.has_value());
    const auto& d = *rep.dem;
    std::printf("inserted %lld released %lld (counted %lld) removed %lld in box %lld, %g s "
                "simulated, %lld steps, %g s wall, %g s cpu, dt %g (%g T_R)\n",
                static_cast<long long>(d.seeds_inserted), static_cast<long long>(d.seeds_released),
                static_cast<long long>(d.seeds_released_counted),
                static_cast<long long>(d.seeds_removed),
                static_cast<long long>(d.seeds_in_box_at_end), d.simulated_s,
                static_cast<long long>(d.steps), wall, d.cpu_s, d.dt_s, d.dt_s / d.rayleigh_time_s);
    for (const auto& s : a.level_settings)
        std::printf("  %s = %s %g\n", s.name.c_str(), s.text.c_str(), s.value);
    for (const auto& m : a.metrics)
        std::printf("  metric %s = %g\n", m.name.c_str(), m.stats.mean);
    EXPECT_GE(d.seeds_released_counted, 20);
    EXPECT_EQ(d.seeds_inserted, d.seeds_in_box_at_end + d.seeds_released + d.seeds_removed);
    EXPECT_GE(rep.output.fill_counts.size(), 20u);
    EXPECT_EQ(rep.output.spacings_m.size(), 20u);
    for (const char* name : {"qualified_pct", "multiple_pct", "miss_pct", "single_fill_pct",
                             "cv_all_pct", "shaft_torque_mean_nm"})
        EXPECT_TRUE(std::isfinite(metric(a, name))) << name;
    EXPECT_NEAR(metric(a, "qualified_pct") + metric(a, "multiple_pct") + metric(a, "miss_pct"),
                100.0, 1e-9);
    // One seed per cell as the meter does it (cell cross-section from the seed, the cutoff
    // striking the second seed off, guard rings round the disc): before, with a disc one largest
    // seed deep and a soft-sprung 45 deg ramp, 45-95 % of the cells carried several seeds and the
    // extras fell off the open disc (682 removed in a 100-seed run). Bounds: at most 2 seeds
    // leave the meter other than through the outlet, at most 30 % multiple fill, at least 60 %
    // single fill over the 20 read-outs (one multiple read-out is 5 %).
    EXPECT_LE(d.seeds_removed, 2);
    EXPECT_LE(metric(a, "multiple_fill_pct"), 30.0);
    EXPECT_GE(metric(a, "single_fill_pct"), 60.0);
}

// Two replicates of the same short run (the fill of the hopper and the first cells, 0.6 s) give
// bit-identical particle states, events and readings; a different replicate index does not.
TEST(DemDiscJob, CoarseRepeatsBitIdentically) {
    auto spec = sowsim::scene::parse_job_document(disc_job("dem_coarse", 20, 1));
    ASSERT_TRUE(spec.ok());
    const auto s = short_coarse_run(4000);
    auto a = sowsim::meters::run_meter(spec.value().scene, s, 7, 0);
    auto b = sowsim::meters::run_meter(spec.value().scene, s, 7, 0);
    auto c = sowsim::meters::run_meter(spec.value().scene, s, 7, 1);
    ASSERT_TRUE(a.ok()) << a.error().message;
    ASSERT_TRUE(b.ok() && c.ok());
    ASSERT_FALSE(a.value().frames.empty());
    ASSERT_EQ(a.value().frames.size(), b.value().frames.size());
    const auto& fa = a.value().frames.back();
    const auto& fb = b.value().frames.back();
    EXPECT_GT(fa.x.size(), 50u);
    EXPECT_EQ(fa.x, fb.x);
    EXPECT_EQ(fa.z, fb.z);
    EXPECT_EQ(fa.vz, fb.vz);
    EXPECT_EQ(fa.qw, fb.qw);
    ASSERT_EQ(a.value().readings.size(), b.value().readings.size());
    for (std::size_t i = 0; i < a.value().readings.size(); ++i)
        EXPECT_EQ(a.value().readings[i].seeds, b.value().readings[i].seeds);
    EXPECT_EQ(a.value().seeds_inserted, b.value().seeds_inserted);
    EXPECT_NE(c.value().frames.back().x, fa.x); // replicate 1 draws other seeds
}

// The hopper holds the seed sizes in the shares they are drawn with (eight equally likely sizes at
// dem_coarse). Every seed seen in the frames of the first 0.8 s is counted once. Under a fair
// feed the counts are multinomial(n, 1/8): Pearson's chi-square over the eight sizes (7 degrees of
// freedom) stays under 24.32 with probability 0.999, and each share within 4 binomial sds of 1/8
// (sqrt(p (1 - p) / n), 2.4 points at n = 185) with probability 0.9995 over the eight. Fails
// before the fix (a size drawn afresh after every overlapping try): 21.1 and 21.7 % for the two
// smallest sizes, 2.2 % for 7.692 mm, of 180 seeds.
TEST(DemDiscJob, InsertedSeedSizesKeepTheirDrawnShares) {
    auto spec = sowsim::scene::parse_job_document(disc_job("dem_coarse", 20, 1));
    ASSERT_TRUE(spec.ok());
    auto s = short_coarse_run(500);
    s.max_simulated_s = 0.8;
    s.threads = 1;
    auto rec = sowsim::meters::run_meter(spec.value().scene, s, 7, 0);
    ASSERT_TRUE(rec.ok()) << rec.error().message;
    std::map<std::uint32_t, long> size_um_of_body;
    for (const auto& f : rec.value().frames)
        for (std::size_t i = 0; i < f.body.size(); ++i)
            size_um_of_body[f.body[i]] = std::lround(2e6 * f.radius_m[i]);
    std::map<long, int> seeds_of_size;
    for (const auto& [body, size_um] : size_um_of_body)
        ++seeds_of_size[size_um];
    const double n = static_cast<double>(size_um_of_body.size());
    ASSERT_GE(n, 150.0);
    ASSERT_EQ(seeds_of_size.size(), 8u); // dem_coarse draws eight sizes per class
    const double p = 0.125, expected = p * n, sd = std::sqrt(p * (1.0 - p) / n);
    double chi2 = 0.0;
    for (const auto& [size_um, count] : seeds_of_size) {
        const double size_mm = static_cast<double>(size_um) * 1e-3;
        std::printf("size %.3f mm: %d of %.0f seeds (%.1f %%)\n", size_mm, count, n,
                    100.0 * count / n);
        chi2 += (count - expected) * (count - expected) / expected;
        EXPECT_NEAR(count / n, p, 4.0 * sd) << "size " << size_mm << " mm";
    }
    std::printf("chi-square %.2f (7 dof; 24.32 at p = 0.001)\n", chi2);
    EXPECT_LT(chi2, 24.32);
}

// The hopper holds its layer by the time the level starts counting cells (dem_coarse's settle_s,
// 0.3 s, dem_level.cpp): at least 90 % of the layer's seeds_to_keep lie in the seed region below
// the insertion box (landed, not falling). The seed column stands over the whole fill arc, so the
// top-up feeds it there. Fails before (one insertion rectangle at the arc's middle): 99 of 163 at
// 0.3 s (130 seeds in the scene); after, 152 (180 in the scene).
TEST(DemDiscJob, CoarseHopperHoldsItsLayerByTheSettleTime) {
    auto spec = sowsim::scene::parse_job_document(disc_job("dem_coarse", 20, 1));
    ASSERT_TRUE(spec.ok());
    auto geo = sowsim::meters::build_geometry(spec.value().scene);
    ASSERT_TRUE(geo.ok()) << geo.error().message;
    const auto& g = geo.value();
    auto s = short_coarse_run(1); // a frame at every chunk's end (0.01 s)
    s.max_simulated_s = 0.3;
    s.threads = 1;
    auto rec = sowsim::meters::run_meter(spec.value().scene, s, 7, 0);
    ASSERT_TRUE(rec.ok()) << rec.error().message;
    ASSERT_FALSE(rec.value().frames.empty());
    const auto& f = rec.value().frames.back();
    ASSERT_GT(f.time_s, 0.28);
    int landed = 0;
    for (std::size_t i = 0; i < f.body.size(); ++i) {
        const sowsim::meters::Vec3 p(f.x[i], f.y[i], f.z[i]);
        if (g.seed_region.contains(p) && p.z() < g.seed_source.min.z())
            ++landed;
    }
    std::printf("at %.3f s: %d of the layer's %d seeds landed in the seed region, %zu in the "
                "scene\n",
                f.time_s, landed, g.seeds_to_keep, f.body.size());
    EXPECT_GE(landed, 0.9 * g.seeds_to_keep);
}

// dem_coarse cell entry at the calibration's 12.5 mm, 4 km/h design point (its DEM run's seed):
// the empty cells come one by one, not in runs. If each cell stayed empty on its own with the
// run's empty share p, runs of L or more empty cells among n read-outs would number about
// n (1 - p) p^L; the longest run seen must not be one that would occur less than once in 100
// such runs. It failed on the defect (issue 7): with the hopper's inner side a vertical ring
// 6 mm inside the cell band (a86ec26 + the feed over the whole fill arc, 45.97 CPU s): 109
// counted read-outs, 27 empty (p 0.248), longest run 12 ending at 13.77 s: n (1 - p) p^12 =
// 4.4e-6. sowsim_probe_meters disc-frames over that run (s13/discfill): the fill zone's bed
// stood still on the moving disc (its bottom seeds over the cell track at -0.01 of the disc's
// speed); of the seeds over the track 3 lay on the disc and 10 were held 0.6..1.2 d up, wedged
// between the two rows lying beside the track in the 21.6 mm = 2.8 d annulus, the rings their
// abutments (rings 31.6 mm apart did not cure it: another seed gave a run of 71). With the
// inner side a floor sloping 45 deg (horizontal_disc_geometry.cpp, k_funnel_slope_deg; 41.3
// CPU s): 83 read-outs, none empty (seed 2380789666132630: 83, none empty; before 133, 50
// empty, longest run 16).
TEST(DemDiscJob, CoarseCellsAt12_5mmAnd4KmhEmptyOneByOneNotInRuns) {
    const std::string doc =
        R"({"fidelity": "dem_coarse", "seed": 4457928867550175, "replicates": 1,
            "scene": {"device": "horizontal_disc", "geometry": {"cell_length_mm": 12.5},
            "operating": {"planter_speed_kmh": 4.0, "spacing_m": 0.2},
            "seeds": {"mixture": [{"class": "maize_dan_yu_508"}]},
            "sample": {"spacings_per_replicate": 80}}})";
    const auto out = run(doc);
    ASSERT_EQ(out.replicate_results.size(), 1u);
    ASSERT_TRUE(out.replicate_results[0].dem.has_value());
    auto readings = out.replicate_results[0].dem->readings;
    std::erase_if(readings, [](const auto& r) { return !r.counted; });
    std::sort(readings.begin(), readings.end(),
              [](const auto& a, const auto& b) { return a.time_s < b.time_s; });
    int empty = 0, run_now = 0, longest = 0;
    double longest_end_s = 0.0;
    for (const auto& r : readings) {
        run_now = r.seeds == 0 ? run_now + 1 : 0;
        empty += r.seeds == 0 ? 1 : 0;
        if (run_now > longest) {
            longest = run_now;
            longest_end_s = r.time_s;
        }
    }
    const double n = static_cast<double>(readings.size());
    ASSERT_GE(n, 60.0);
    const double p = empty / n;
    const double expected_runs = n * (1.0 - p) * std::pow(p, longest);
    std::printf("%zu counted read-outs, %d empty (p %.3f); longest run of empty cells %d, ending "
                "at %.2f s: %.3g such runs expected if cells emptied one by one\n",
                readings.size(), empty, p, longest, longest_end_s, expected_runs);
    EXPECT_GE(expected_runs, 0.01);
}

// Self-compensation coupled to the DEM run: plugged cells never fill, the sensor at the read-out
// sees each as a miss, the motor doubles the disc speed inside the simulation (the pockets follow
// the same rotation), and the cell after the plug is released as a reseed.
TEST(DemDiscJob, SelfCompensationReseedsAfterABlockedCell) {
    auto spec = sowsim::scene::parse_job_document(
        R"({"fidelity": "dem_coarse", "seed": 7, "replicates": 1,
            "scene": {"device": "horizontal_disc",
              "operating": {"planter_speed_kmh": 7.0, "spacing_m": 0.15},
              "seeds": {"mixture": [{"class": "maize_dan_yu_508"}]},
              "compensation": {"mode": "self", "induced_misses": 2, "block_every_cells": 9,
                               "block_first_cell": 4,
                               "self": {"motor_acceleration_rad_s2": 25.0}},
              "sample": {"spacings_per_replicate": 20}}})");
    ASSERT_TRUE(spec.ok()) << spec.error().message;
    sowsim::runner::NullControl control;
    auto out = sowsim::runner::run_job(spec.value(), control);
    ASSERT_TRUE(out.ok()) << out.error().message;
    const auto& rep = out.value().replicate_results[0];
    const auto& d = *rep.dem;
    ASSERT_EQ(d.blocked_pockets, (std::vector<std::int32_t>{4, 13}));
    for (const auto& r : d.readings) {
        if (r.pocket == 4 || r.pocket == 13) {
            EXPECT_EQ(r.seeds, 0) << "plugged pocket " << r.pocket << " filled";
        }
    }
    const auto& cs = rep.output.compensation;
    ASSERT_TRUE(cs.enabled);
    int blocked_events = 0, reseeded = 0;
    for (const auto& e : cs.events) {
        blocked_events += e.blocked ? 1 : 0;
        reseeded += e.reseed_release_time_s > e.detected_time_s ? 1 : 0;
    }
    std::printf("misses detected %d, blocked %d, reseeds attempted %d, released %d, qualified %d\n",
                cs.misses_detected, blocked_events, cs.reseeds_attempted, reseeded,
                cs.reseeds_qualified);
    EXPECT_GE(blocked_events, 1);
    EXPECT_GE(reseeded, 1);
    double top_rpm = 0.0;
    for (const auto& m : cs.motor_profile)
        top_rpm = std::max(top_rpm, m.speed_rpm);
    const double n = out.value().kinematics.meter_speed_rpm;
    // The command n_b = 2 n lasts one cell interval dt = 60 / (n z); rate-limited at a, the shaft
    // peaks at min(2 n, n + a dt) when boosts do not overlap.
    const double dt_cell = 60.0 / (n * 18.0);
    const double expected = std::min(2.0 * n, n + 25.0 * dt_cell * 60.0 / (2.0 * 3.14159265358979));
    EXPECT_NEAR(top_rpm, expected, 1e-6 * expected);
    EXPECT_EQ(d.seeds_inserted, d.seeds_in_box_at_end + d.seeds_released + d.seeds_removed);
}

// dem_fine repeats bit-identically at a fixed thread count (a short run: the hopper filling; three
// size variants at 8 spheres instead of the level's eight variants of up to 24 keep the clump
// fitting short) and states what made the number. The level's 20-spacing job is
// test_meters_dem_disc_fine_job (label bench).
TEST(DemDiscJob, FineRepeatsBitIdentically) {
    auto spec = sowsim::scene::parse_job_document(disc_job("dem_fine", 20, 1));
    ASSERT_TRUE(spec.ok());
    auto settings = sowsim::runner::dem_run_settings(spec.value());
    ASSERT_TRUE(settings.ok()) << settings.error().message;
    sowsim::meters::MeterRunSettings s = settings.value();
    s.max_simulated_s = 0.12;
    s.settle_s = 0.05;
    s.releases_wanted = 1000;
    s.seed_size_variants = 3;
    s.max_spheres_per_seed = s.spheres_per_seed; // the fitting dominates this short run's cost
    s.snapshot_every_steps = 10000;
    s.threads = 2;
    auto a = sowsim::meters::run_meter(spec.value().scene, s, 7, 0);
    auto b = sowsim::meters::run_meter(spec.value().scene, s, 7, 0);
    ASSERT_TRUE(a.ok()) << a.error().message;
    ASSERT_TRUE(b.ok()) << b.error().message;
    ASSERT_FALSE(a.value().frames.empty());
    ASSERT_EQ(a.value().frames.size(), b.value().frames.size());
    const auto& fa = a.value().frames.back();
    const auto& fb = b.value().frames.back();
    EXPECT_GE(fa.x.size(), 4u);
    EXPECT_EQ(fa.x, fb.x);
    EXPECT_EQ(fa.z, fb.z);
    EXPECT_EQ(fa.vz, fb.vz);
    EXPECT_EQ(fa.qw, fb.qw);
    EXPECT_EQ(a.value().steps, b.value().steps);
    EXPECT_EQ(a.value().seeds_inserted, b.value().seeds_inserted);
    EXPECT_EQ(a.value().seeds_inserted,
              a.value().seeds_in_box_at_end + a.value().seeds_released + a.value().seeds_removed);
    EXPECT_LE(a.value().dt_s / a.value().rayleigh_time_s, 0.2 + 1e-12); // issue 7: <= 0.2 T_R
    // What made the number: the clump counts used, the cell sized for the clump, the density the
    // published mass implies.
    auto text = [&](const std::string& name) {
        for (const auto& [k, v] : a.value().settings)
            if (k == name)
                return v;
        return std::string();
    };
    EXPECT_EQ(text("shear_modulus_scale"), "0.2");
    EXPECT_NE(text("spheres_per_seed").find("over the size variants"), std::string::npos)
        << text("spheres_per_seed");
    EXPECT_EQ(text("dimension_cell_sized_for_clump"), "1");
    bool density = false;
    for (const auto& [k, v] : a.value().settings)
        density |= k.rfind("assumption_", 0) == 0 && v.find("seed density") != std::string::npos &&
                   v.find("1000-seed mass") != std::string::npos;
    EXPECT_TRUE(density);
}
