#include "sowsim/analytic/simulate.hpp"

#include <gtest/gtest.h>

#include <cstring>

using namespace sowsim::analytic;

namespace {
bool same_bits(const std::vector<double>& a, const std::vector<double>& b) {
    return a.size() == b.size() &&
           (a.empty() || std::memcmp(a.data(), b.data(), a.size() * sizeof(double)) == 0);
}
const auto& all_devices = sowsim::k_all_devices;
} // namespace

TEST(Simulate, BitIdenticalForTheSameSeedDifferentForAnother) {
    for (Device d : all_devices) {
        const DeviceScene s = default_scene(d);
        const auto a = simulate_replicate(s, 42, 3);
        const auto b = simulate_replicate(s, 42, 3);
        const auto c = simulate_replicate(s, 43, 3);
        const auto e = simulate_replicate(s, 42, 4);
        ASSERT_TRUE(a.ok() && b.ok() && c.ok() && e.ok());
        EXPECT_TRUE(same_bits(a->spacings_m, b->spacings_m)) << device_name(d);
        EXPECT_EQ(a->fill_counts, b->fill_counts);
        EXPECT_FALSE(same_bits(a->spacings_m, c->spacings_m)) << device_name(d);
        EXPECT_FALSE(same_bits(a->spacings_m, e->spacings_m)) << device_name(d);
    }
}

TEST(Simulate, SampleSizeIndicesAndOutputsAreConsistent) {
    for (Device d : all_devices) {
        const auto r = simulate_replicate(default_scene(d), 1, 0);
        ASSERT_TRUE(r.ok());
        EXPECT_EQ(r->spacings_m.size(), 250u) << device_name(d);
        EXPECT_EQ(r->landings.size(), 251u);
        EXPECT_EQ(r->indices.n_spacings, 250);
        EXPECT_EQ(r->indices.multiple_pct + r->indices.qualified_pct + r->indices.miss_pct, 100.0);
        for (std::size_t i = 1; i < r->landings.size(); ++i) {
            EXPECT_LE(r->landings[i - 1].landing_x_m, r->landings[i].landing_x_m);
            EXPECT_DOUBLE_EQ(r->spacings_m[i - 1],
                             r->landings[i].landing_x_m - r->landings[i - 1].landing_x_m);
        }
        std::int64_t released = 0;
        for (const auto& e : r->releases)
            released += e.seeds;
        std::int64_t filled = 0;
        for (auto c : r->fill_counts)
            filled += c;
        EXPECT_EQ(released, filled); // every seed a cell carried is released once
        EXPECT_GE(released, 251);
        EXPECT_FALSE(r->compensation.enabled);
    }
}

TEST(Simulate, RejectsAnInvalidScene) {
    auto s = default_scene(Device::finger_spoon);
    s.finger_spoon.operating.point = {std::nullopt, 30.5, std::nullopt};
    const auto r = simulate_replicate(s, 1, 0);
    ASSERT_FALSE(r.ok());
    EXPECT_EQ(r.error().code, sowsim::ErrorCode::invalid_value);
    ASSERT_FALSE(r.error().fields.empty());
    EXPECT_EQ(r.error().fields[0].path, "/finger_spoon/operating/point");
}

TEST(Simulate, FlatMetricsCarryTheContractNames) {
    const auto r = simulate_replicate(default_scene(Device::cell_wheel), 1, 0);
    ASSERT_TRUE(r.ok());
    std::vector<MetricValue> m;
    flat_metrics(*r, m);
    ASSERT_GE(m.size(), 15u);
    EXPECT_STREQ(m[0].name, "qualified_pct");
    EXPECT_EQ(m[0].value, r->indices.qualified_pct);
    bool has_seeds_per_m = false;
    for (const auto& v : m)
        has_seeds_per_m |= std::strcmp(v.name, "seeds_per_m") == 0;
    EXPECT_TRUE(has_seeds_per_m);
}

TEST(Simulate, SeedsPerMetreOfTheGinsengRowNear25) {
    // 4 cm spacing: 25 seeds expected per 1 m section (the ginseng bench's count).
    const auto r = simulate_replicate(default_scene(Device::cell_wheel), 5, 0);
    ASSERT_TRUE(r.ok());
    // 250 spacings of about 4 cm: a row of about 10 m, 9 or 10 complete metres.
    EXPECT_GE(r->density.n_sections, 9);
    EXPECT_LE(r->density.n_sections, 10);
    EXPECT_NEAR(r->density.seeds_per_m, 25.0, 1.0);
}
