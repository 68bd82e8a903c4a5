// Mechanisms of the analytic fill models that review found missing or invented (issue 8 item 3),
// each checked as a trend or a limit that the former model could not show. Common random
// numbers (same seed and replicates) make small differences meaningful.
#include "sowsim/analytic/calibration.hpp"
#include "sowsim/analytic/kinematics.hpp"
#include "sowsim/analytic/simulate.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

using namespace sowsim::analytic;

namespace {

struct Fill {
    double missing = 0, multiple = 0, single = 0;
    // Multiple cells among the filled ones: the extra-seed probability itself, free of misses.
    double multiple_given_filled() const { return 100.0 * multiple / (100.0 - missing); }
};

Fill fill_of(const DeviceScene& s, int replicates = 8) {
    Fill f;
    ReplicateOutput o;
    for (int r = 0; r < replicates; ++r) {
        EXPECT_TRUE(simulate_replicate_into(s, 4242, r, o).ok());
        f.missing += o.fill.missing_fill_pct / replicates;
        f.multiple += o.fill.multiple_fill_pct / replicates;
        f.single += o.fill.single_fill_pct / replicates;
    }
    return f;
}

DeviceScene disc(double planter_kmh, double spacing_m) {
    DeviceScene s = default_scene(Device::horizontal_disc);
    s.horizontal_disc.operating.point = {planter_kmh, std::nullopt, spacing_m};
    return s;
}

double kinematic(const DeviceScene& s, const std::string& name) {
    const auto k = derived_kinematics(s);
    EXPECT_TRUE(k.ok());
    for (const auto& v : k->values)
        if (v.name == name)
            return v.value;
    return std::nan("");
}

} // namespace

// The study's meter alone misses more as the planter speed rises: the fill time per cell falls as
// 1 / n against the seed's fixed entry time sqrt(d0 / g). Before, P(0) was about 1e-6 over the
// whole studied range (no natural misses, no trend).
TEST(Mechanisms, DiscMeterAloneMissesMoreWithSpeedAndSmallerSpacing) {
    const Fill slow = fill_of(disc(3.0, 0.20));
    const Fill mid = fill_of(disc(5.0, 0.20));
    const Fill fast = fill_of(disc(7.0, 0.20));
    EXPECT_GT(mid.missing, slow.missing);
    EXPECT_GT(fast.missing, mid.missing + 2.0);
    EXPECT_GT(fast.missing, 2.0); // natural misses in the studied range
    const Fill wide = fill_of(disc(5.0, 0.25));
    const Fill narrow = fill_of(disc(5.0, 0.15));
    EXPECT_GT(narrow.missing, wide.missing + 2.0);
    // Entry time against fill time, by hand at 7 km/h, 15 cm, the mean seed: n = 43.2 r/min.
    const double omega = 2.0 * 3.14159265358979 * (7.0 / 3.6 * 60.0 / (0.15 * 18)) / 60.0;
    const double t_fill = 120.0 * 3.14159265358979 / 180.0 / omega;
    const double d0 = 0.5e-3 * (8.5 + 5.0);
    const double v_r = edge_drop_limit_speed_m_s(13.5e-3, d0);
    const double lambda =
        0.2 * t_fill / std::sqrt(d0 / 9.81) * std::exp(-std::pow(omega * 0.080 / v_r, 2.0));
    const Fill top = fill_of(disc(7.0, 0.15), 16);
    EXPECT_NEAR(top.missing, 100.0 * std::exp(-lambda), 8.0); // seeds vary about the mean one
}

// Cell and seed size set the multiple probability: a second seed must find room in the cell.
TEST(Mechanisms, CellAndSeedSizeChangeTheMultipleProbability) {
    DeviceScene s = default_scene(Device::cell_wheel);
    const Fill base = fill_of(s, 40); // about 2 % multiples: 40 x 250 cells for a 0.4 pp trend
    s.cell_wheel.geometry.cell_length_mm = 8.2; // 2.4 mm of room beside a 5.8 mm seed
    EXPECT_GT(fill_of(s, 40).multiple_given_filled(), base.multiple_given_filled() + 1.0);
    s = default_scene(Device::cell_wheel);
    for (auto& c : s.cell_wheel.seeds.classes) { // a slightly larger ginseng seed
        c.length_mm.mean += 0.3;
        c.width_mm.mean += 0.3;
        c.thickness_mm.mean += 0.2;
    }
    EXPECT_LT(fill_of(s, 40).multiple_given_filled(), base.multiple_given_filled() - 0.3);

    DeviceScene d = disc(5.0, 0.20);
    const Fill d_base = fill_of(d);
    d.horizontal_disc.geometry.cell_length_mm = 15.5;
    EXPECT_GT(fill_of(d).multiple_given_filled(), d_base.multiple_given_filled() + 1.0);

    DeviceScene p = default_scene(Device::pickup_finger);
    const Fill p_base = fill_of(p);
    p.pickup_finger.seeds = potato_population(PotatoCut::cut_in_3); // 59.6 mm, not 49.5 mm
    EXPECT_LT(fill_of(p).multiple_given_filled(), p_base.multiple_given_filled() - 1.0);
}

// A second tuber enters like the first: a fast disc takes fewer extras. Before, P(extra) did not
// depend on the speed at all (the same share of the filled clamps held two).
TEST(Mechanisms, PotatoMultiplesFallWithSpeed) {
    DeviceScene s = default_scene(Device::pickup_finger);
    s.pickup_finger.operating.point.planter_speed_kmh = 4.6;
    const Fill slow = fill_of(s);
    s.pickup_finger.operating.point.planter_speed_kmh = 7.4;
    const Fill fast = fill_of(s);
    EXPECT_GT(slow.multiple_given_filled(), 1.5 * fast.multiple_given_filled());
    EXPECT_GT(fast.missing, slow.missing); // and fewer firsts
}

// The seed layer presses by its Janssen pressure, which saturates: a layer above the optimum
// fills no worse (before: penalised symmetrically, 80 mm missed more than 54 mm); its cost is
// the multiples.
TEST(Mechanisms, SeedLayerAboveTheOptimumFillsNoWorseButDoublesMore) {
    DeviceScene s = default_scene(Device::cell_wheel);
    s.cell_wheel.operating.seed_layer_height_mm = 30.0;
    const Fill low = fill_of(s);
    s.cell_wheel.operating.seed_layer_height_mm = 54.0;
    const Fill opt = fill_of(s);
    s.cell_wheel.operating.seed_layer_height_mm = 80.0;
    const Fill high = fill_of(s);
    EXPECT_GT(low.missing, opt.missing + 1.0);
    EXPECT_LE(high.missing, opt.missing);
    EXPECT_GT(high.multiple, opt.multiple + 0.3);
    EXPECT_GT(opt.multiple, low.multiple);
}

// The spoon opening follows the groove: S_close - S(phase) with the arc arm moving the filling
// zone's segment ends (the DEM builder's reading). Before, the gap was 4 + 0.25 a, whatever the
// cam.
TEST(Mechanisms, FingerSpoonOpeningFollowsTheCamGroove) {
    DeviceScene s = default_scene(Device::finger_spoon);
    EXPECT_NEAR(kinematic(s, "spoon_gap_dwell_mm"), 6.0, 1e-12); // h2 - h1 = 14 - 8
    s.finger_spoon.operating.arc_arm_adjustment_mm = 0.0;
    EXPECT_NEAR(kinematic(s, "spoon_gap_dwell_mm"), 3.0, 1e-12);
    s.finger_spoon.operating.arc_arm_adjustment_mm = 24.0;
    EXPECT_NEAR(kinematic(s, "spoon_gap_dwell_mm"), 9.0, 1e-12);
    // A groove with a 9 mm filling dwell (h1 = 9): the opening closes to 5 mm and thick seeds miss.
    s = default_scene(Device::finger_spoon);
    const Fill base = fill_of(s);
    auto& seg = s.finger_spoon.geometry.cam_segments;
    seg[0].from_mm = seg[0].to_mm = 9.0;
    seg[1].from_mm = 9.0;
    seg[4].to_mm = 9.0;
    EXPECT_NEAR(kinematic(s, "spoon_gap_dwell_mm"), 5.0, 1e-12);
    EXPECT_GT(fill_of(s).missing, base.missing + 5.0);
    // The ramp out of the filling zone narrows the opening at its end: the mean is below 6 mm.
    EXPECT_LT(kinematic(default_scene(Device::finger_spoon), "spoon_gap_mm"), 6.0 - 0.05);
}

// B1 > 2C/3 is reported for every cell; the study's own cell breaks it (2.17 mm against 2.53).
TEST(Mechanisms, StorageDepthRuleIsReported) {
    DeviceScene s = default_scene(Device::cell_wheel);
    EXPECT_EQ(kinematic(s, "storage_depth_ok"), 0.0);
    EXPECT_NEAR(kinematic(s, "storage_depth_min_mm"), 2.0 * 3.8 / 3.0, 1e-12);
    s.cell_wheel.geometry.guide_slot_angle_deg = 45.0; // A1 = 0.7, B1 = 3.1
    EXPECT_EQ(kinematic(s, "storage_depth_ok"), 1.0);
    EXPECT_FALSE(storage_depth_ok(2.53, 3.8));
    EXPECT_TRUE(storage_depth_ok(2.54, 3.8));
}

// The disc keeps a second seed only where the cell holds the pair under the disc top, as the
// dem_coarse disc does (0 % multiples at a 12.5 mm cell, 37-44 % at 13.5-14.5 mm; calibration
// v2's design). For Dan Yu 508's volume-equivalent seeds (7.6 mm, in a cell 9.6 mm wide and
// 5.7 mm deep) about 2 % of random pairs fit at 12.5 mm and 44 % at 14.5 mm: at a candidate rate
// that keeps 40 % of the long cells doubled, the short ones keep a few percent. Before, the room
// was (cell - L) / T of the kernel, 0.2 at 12.5 mm against 0.6 at 14.5 mm, a third as many. With
// candidates far faster than cells fill, a cell doubles wherever the smallest seeds fit beside
// its first one; the smaller sizes a DEM run happened to draw double more (the 13.5 mm centre
// point drew 8 variants of mean 7.14 mm, d 6.34-7.81 mm, and read 37 % multiples).
TEST(Mechanisms, DiscKeepsASecondSeedOnlyWhereThePairFits) {
    DeviceScene s = disc(6.0, 0.20);
    s.horizontal_disc.fill.entry_efficiency = 0.5; // every cell takes a first seed
    auto multiple_at = [&](double cell_mm, double share, const SeedPopulation* present = nullptr) {
        s.horizontal_disc.geometry.cell_length_mm = cell_mm;
        s.horizontal_disc.fill.extra_entry_share = share;
        const FillRates r =
            present ? expected_fill_rates(s, *present, 512) : expected_fill_rates(s, 512);
        EXPECT_LT(r.empty, 1e-3);
        return 100.0 * r.multiple;
    };
    // the share at which 40 % of the 14.5 mm cells hold two
    double lo = 1e-4, hi = 100.0;
    for (int i = 0; i < 60; ++i) {
        const double mid = std::sqrt(lo * hi);
        (multiple_at(14.5, mid) < 40.0 ? lo : hi) = mid;
    }
    const double share = std::sqrt(lo * hi);
    const double short_cell = multiple_at(12.5, share);
    EXPECT_LT(short_cell, 0.1 * 40.0) << "share " << share;

    const double sat_short = multiple_at(12.5, 1e3), sat_mid = multiple_at(13.5, 1e3),
                 sat_long = multiple_at(14.5, 1e3);
    EXPECT_LT(sat_short, 15.0);
    EXPECT_GT(sat_mid, sat_short + 25.0);
    EXPECT_GT(sat_long, 85.0);

    // The DEM point's drawn variants (one class each, no spread), sized as the Dan Yu 508 mean
    // kernel scaled to each sphere diameter.
    SeedPopulation drawn;
    const SeedClass mean = s.horizontal_disc.seeds.classes.front();
    const double d_mean = equivalent_sphere_diameter_mm(
        mean.length_mm.mean, mean.width_mm.mean, mean.thickness_mm.mean, mean.shape_volume_ratio);
    for (double d : {6.342, 6.778, 6.974, 6.981, 7.141, 7.549, 7.572, 7.810}) {
        SeedClass c = mean;
        const double k = d / d_mean;
        c.length_mm = {k * mean.length_mm.mean, 0.0};
        c.width_mm = {k * mean.width_mm.mean, 0.0};
        c.thickness_mm = {k * mean.thickness_mm.mean, 0.0};
        drawn.classes.push_back(c);
    }
    const double mid = multiple_at(13.5, share), mid_drawn = multiple_at(13.5, share, &drawn);
    EXPECT_GT(mid_drawn, 2.0 * mid);
    std::printf("disc multiples at the share %.4g that doubles 40 %% of 14.5 mm cells: 12.5 mm "
                "%.1f %%, 13.5 mm %.1f %% (the DEM point's drawn sizes %.1f %%); saturating: "
                "%.1f / %.1f / %.1f %%\n",
                share, short_cell, mid, mid_drawn, sat_short, sat_mid, sat_long);
}
