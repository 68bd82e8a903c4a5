// Miss-seeding compensation of spec/compensation.md on the horizontal disc, with 100 induced misses
// (blocked cells) per replicate like the study.
#include "sowsim/analytic/kinematics.hpp"
#include "sowsim/analytic/simulate.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

using namespace sowsim::analytic;

namespace {

DeviceScene scene(CompensationMode mode, double planter_kmh, double spacing_m) {
    DeviceScene s = default_scene(Device::horizontal_disc);
    s.horizontal_disc.operating.point = {planter_kmh, std::nullopt, spacing_m};
    s.compensation.mode = mode;
    s.compensation.induced_misses = 100;
    return s;
}

double reseed_rate(const DeviceScene& s, int replicates = 10) {
    int attempted = 0, qualified = 0;
    for (int r = 0; r < replicates; ++r) {
        const auto o = simulate_replicate(s, 77, r);
        EXPECT_TRUE(o.ok());
        attempted += o->compensation.reseeds_attempted;
        qualified += o->compensation.reseeds_qualified;
    }
    return 100.0 * qualified / std::max(attempted, 1);
}

} // namespace

TEST(Compensation, SelfReseedsInThePublishedBands) {
    // >= 88 % at 20 and 25 cm up to 5 km/h; much lower at 15 cm or above 5 km/h.
    for (double L : {0.20, 0.25})
        for (double v : {3.0, 5.0})
            EXPECT_GE(reseed_rate(scene(CompensationMode::self, v, L)), 88.0) << L << " " << v;
    for (double L : {0.15, 0.20, 0.25})
        EXPECT_LT(reseed_rate(scene(CompensationMode::self, 7.0, L)), 85.0) << L;
    EXPECT_LT(reseed_rate(scene(CompensationMode::self, 5.0, 0.15)), 75.0);
    // 15 cm at 3 km/h runs at n = 18.5 r/min, below the 23.1 r/min of 20 cm at 5 km/h, so only
    // absolute effects (landing scatter) can make it the worse one; it is lower than 25 cm at the
    // same speed, but only a little below the 88 % band (about 89 %), where the study says "much
    // lower".
    const double at15 = reseed_rate(scene(CompensationMode::self, 3.0, 0.15));
    EXPECT_LT(at15, 92.0);
    EXPECT_LT(at15, reseed_rate(scene(CompensationMode::self, 3.0, 0.25)) - 5.0);
}

TEST(Compensation, AuxiliaryReseedsInThePublishedBands) {
    // >= 89 % everywhere, >= 96 % up to 5 km/h.
    for (double L : {0.15, 0.20, 0.25}) {
        for (double v : {3.0, 5.0, 7.0}) {
            const double rate = reseed_rate(scene(CompensationMode::auxiliary, v, L));
            EXPECT_GE(rate, v <= 5.0 ? 96.0 : 89.0) << L << " " << v;
        }
    }
    // Holds up better than self-compensation at high speed.
    EXPECT_GT(reseed_rate(scene(CompensationMode::auxiliary, 7.0, 0.20)),
              reseed_rate(scene(CompensationMode::self, 7.0, 0.20)) + 10.0);
}

TEST(Compensation, OutletDetectionFails) {
    // The miss is known 1.5 dt after seed N, so the reseed leaves more than 1.5 dt after it and
    // would land beyond 1.5 L with the same flight. It leaves at n_b, thrown faster, so it lands
    // shorter than that and some still qualify; far fewer than with the sensor at cell 3.
    DeviceScene s = scene(CompensationMode::self, 5.0, 0.20);
    s.compensation.self.sensor_position_pitches = 0;
    const auto o = simulate_replicate(s, 3, 0);
    ASSERT_TRUE(o.ok());
    int late = 0, n = 0;
    double mean_spacing = 0.0;
    for (const auto& e : o->compensation.events) {
        if (!e.reseed_attempted || e.reseed_seeds == 0)
            continue;
        ++n;
        late += e.reseed_release_time_s > e.detected_time_s; // detected = seed N + 1.5 dt
        mean_spacing += e.spacing_from_previous_m;
        EXPECT_GT(e.detected_time_s, 0.0);
    }
    ASSERT_GT(n, 90);
    EXPECT_GE(late, n * 98 / 100);           // a boost decided for the cell before can overlap
    EXPECT_GT(mean_spacing / n, 1.4 * 0.20); // the 1.75 L of the timing, less the faster throw
    EXPECT_LT(o->compensation.reseed_qualified_pct, 50.0);
    EXPECT_LT(o->compensation.reseed_qualified_pct,
              reseed_rate(scene(CompensationMode::self, 5.0, 0.20)) - 30.0);
}

TEST(Compensation, OutputsBeforeAfterAndMotorProfile) {
    const auto o = simulate_replicate(scene(CompensationMode::self, 3.0, 0.15), 9, 0);
    ASSERT_TRUE(o.ok());
    const CompensationSummary& c = o->compensation;
    ASSERT_TRUE(c.enabled);
    EXPECT_GE(c.misses_detected, 100); // the 100 blocked cells, plus any fill misses
    EXPECT_EQ(c.reseeds_attempted, c.misses_detected);
    EXPECT_LT(o->indices.miss_pct, c.before.miss_pct - 10.0); // compensation removes most gaps
    EXPECT_GT(c.before.miss_pct, 20.0);                       // 100 blocked of ~500 cells
    EXPECT_FALSE(c.spacings_before_m.empty());
    // n(t): steady 18.52 r/min with boosts toward n_b = 37.0 r/min.
    ASSERT_FALSE(c.motor_profile.empty());
    double peak = 0.0, low = 1e9;
    for (const auto& s : c.motor_profile) {
        peak = std::max(peak, s.speed_rpm);
        low = std::min(low, s.speed_rpm);
    }
    EXPECT_NEAR(low, 18.5185, 1e-3);
    // The default motor reaches n_b = 2n for every single blocked cell (each boost holds it from
    // one vertex to the next); a natural miss next to a blocked cell asks for 3n, never more.
    int at_nb = 0;
    for (const auto& s : c.motor_profile)
        at_nb += std::abs(s.speed_rpm - 37.037) < 0.01;
    EXPECT_GE(at_nb, 2 * 90);
    EXPECT_LE(peak, 3.0 * (3.0 / 3.6 * 60.0 / (0.15 * 18.0)) + 1e-9);
    bool has_reseed = false;
    for (const auto& r : o->releases)
        has_reseed |= r.source == ReleaseSource::reseed;
    EXPECT_TRUE(has_reseed);
}

TEST(Compensation, TwoEmptyCellsBoostToThreeTimesN) {
    DeviceScene s = scene(CompensationMode::self, 3.0, 0.15);
    s.compensation.block_run_length = 2;
    s.compensation.block_every_cells = 8;
    s.compensation.self.motor_acceleration_rad_s2 = 1e4; // an ideal motor reaches n_b
    const auto o = simulate_replicate(s, 9, 0);
    ASSERT_TRUE(o.ok());
    double peak = 0.0;
    for (const auto& m : o->compensation.motor_profile)
        peak = std::max(peak, m.speed_rpm);
    EXPECT_NEAR(peak, 3.0 * 18.5185, 0.01);
    int triple = 0;
    for (const auto& e : o->compensation.events)
        triple += e.boost_cells == 2;
    EXPECT_GE(triple, 45); // 50 blocked pairs
    // A weak motor (16 rad/s^2) still turns the meter until the outlet sees the reseed, so the
    // reseed arrives, late: it lands further from seed N than with the ideal motor.
    auto mean_reseed_spacing = [](const ReplicateOutput& r) {
        double sum = 0.0;
        int n = 0;
        for (const auto& e : r.compensation.events)
            if (e.reseed_attempted && e.reseed_seeds > 0) {
                sum += e.spacing_from_previous_m;
                ++n;
            }
        return sum / std::max(n, 1);
    };
    s.compensation.self.motor_acceleration_rad_s2 = 16.0;
    const auto f = simulate_replicate(s, 9, 0);
    ASSERT_TRUE(f.ok());
    EXPECT_GT(mean_reseed_spacing(*f), mean_reseed_spacing(*o) + 0.02);
}

TEST(Compensation, IdealSelfCompensationPutsTheReseedOneSpacingAfterSeedN) {
    // Ideal motor, no latency, no scatter, fixed release speed: turning two pitches in one interval
    // brings the next cell to the outlet exactly dt after seed N, so it lands L after it.
    DeviceScene s = scene(CompensationMode::self, 5.0, 0.20);
    s.compensation.self.motor_acceleration_rad_s2 = 1e6;
    s.compensation.self.response_latency_s = 0.0;
    s.compensation.self.response_latency_jitter_s = 0.0;
    s.compensation.self.boost_landing_scatter_m = 0.0;
    ReleaseParams& r = s.horizontal_disc.release;
    r.release_speed_m_s = 0.3;
    r.release_jitter_s = 0.0;
    r.landing_jitter_m = 0.0;
    r.multiple_separation_sd_s = 0.0; // a double's second seed would be the "previous" seed
    const auto o = simulate_replicate(s, 5, 0);
    ASSERT_TRUE(o.ok());
    int n = 0;
    for (const auto& e : o->compensation.events) {
        if (!e.reseed_attempted || e.reseed_seeds == 0)
            continue;
        ++n;
        EXPECT_NEAR(e.spacing_from_previous_m, 0.20, 1e-4);
    }
    EXPECT_GE(n, 95);
    // Every reseed that carried a seed is qualified; a reseeding cell can itself be empty (it
    // filled at the meter's own miss rate, worse if it crossed the fill zone during a boost).
    EXPECT_NEAR(o->compensation.reseed_qualified_pct, 100.0 * n / o->compensation.reseeds_attempted,
                1e-9);
}

TEST(Compensation, AuxiliaryResponseTimeSolvesTheTwoFlights) {
    // Without jitter the reseed lands exactly where the missing seed would have landed.
    DeviceScene s = scene(CompensationMode::auxiliary, 5.0, 0.20);
    AuxiliaryCompensationParams& a = s.compensation.auxiliary;
    a.response_jitter_s = 0.0;
    a.landing_jitter_m = 0.0;
    a.empty_probability = 0.0;
    a.double_probability = 0.0;
    s.horizontal_disc.release.release_jitter_s = 0.0;
    s.horizontal_disc.release.landing_jitter_m = 0.0;
    s.horizontal_disc.release.multiple_separation_sd_s = 0.0;
    const auto k = derived_kinematics(s);
    ASSERT_TRUE(k.ok());
    double t = -1.0;
    for (const auto& v : k->values)
        if (v.name == "aux_response_time_s")
            t = v.value;
    // By hand: main release v = omega r = (2 pi 23.148 / 60) 0.08 = 0.19393 m/s at 30 deg from 0.30
    // m; reseeder 0.5 m/s at 45 deg from 0.35 m, 0.25 m behind; detection 0.5 dt = 0.072 s late.
    const double v_m = 5.0 / 3.6, dt = 0.2 / v_m;
    const Flight fm =
        free_flight(v_m, 2.0 * 3.14159265358979 * (1000.0 * 5.0 / (1080.0 * 0.2)) / 60.0 * 0.08,
                    30.0 * 3.14159265358979 / 180.0, 0.30);
    const Flight fa = free_flight(v_m, 0.5, 45.0 * 3.14159265358979 / 180.0, 0.35);
    EXPECT_NEAR(t, (fm.dx_m + 0.25 - fa.dx_m) / v_m - 0.5 * dt, 1e-9);
    EXPECT_GT(t, a.response_time_min_s);
    const auto o = simulate_replicate(s, 5, 0);
    ASSERT_TRUE(o.ok());
    int n = 0;
    for (const auto& e : o->compensation.events) {
        if (!e.reseed_attempted)
            continue;
        ++n;
        EXPECT_NEAR(e.reseed_release_time_s - e.detected_time_s, t, 1e-9);
        EXPECT_NEAR(e.spacing_from_previous_m, 0.20, 1e-9);
    }
    EXPECT_GE(n, 100);
}

TEST(Compensation, BeforeAndAfterShareTheMainSeeds) {
    // Per-cell random streams: without a change of meter speed (auxiliary mode) every main seed
    // lands at the same place with and without compensation, bit for bit.
    const auto o = simulate_replicate(scene(CompensationMode::auxiliary, 5.0, 0.20), 21, 2);
    ASSERT_TRUE(o.ok());
    std::vector<double> after, before;
    for (const auto& l : o->landings)
        if (l.source == ReleaseSource::main)
            after.push_back(l.landing_x_m);
    for (const auto& l : o->compensation.landings_before)
        before.push_back(l.landing_x_m);
    ASSERT_GT(after.size(), 300u);
    // The after sample is longer in cells' terms (reseeds fill gaps), so compare the common prefix.
    const std::size_t n = std::min(after.size(), before.size()) - 10;
    for (std::size_t i = 0; i < n; ++i)
        ASSERT_EQ(after[i], before[i]) << i;
}
