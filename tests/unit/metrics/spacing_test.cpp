#include "sowsim/metrics/spacing.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

using namespace sowsim::metrics;

// metrics.md worked check: L = 20, spacings {3, 18, 21, 45, 19, 62, 20}.
TEST(SpacingIndices, WorkedCheckOfMetricsMd) {
    const std::vector<double> x{3, 18, 21, 45, 19, 62, 20};
    const SpacingIndices r = spacing_indices(x, {20.0});
    EXPECT_EQ(r.n_spacings, 7);
    EXPECT_EQ(r.n_multiple, 1);
    EXPECT_EQ(r.n_qualified, 4);
    EXPECT_EQ(r.n_miss, 2);
    EXPECT_NEAR(r.multiple_pct, 14.3, 0.05);
    EXPECT_NEAR(r.qualified_pct, 57.1, 0.05);
    EXPECT_NEAR(r.miss_pct, 28.6, 0.05);
    EXPECT_EQ(r.multiple_pct + r.qualified_pct + r.miss_pct, 100.0);
    // 45 = 2.25 L is a single skip, 62 = 3.1 L a double skip.
    EXPECT_EQ(r.n_skip_single, 1);
    EXPECT_EQ(r.n_skip_double, 1);
    EXPECT_EQ(r.n_skip_triple, 0);
    // Per-position: round(2.25) - 1 = 1, round(3.1) - 1 = 2 -> 3 missed of 7 + 3 positions.
    EXPECT_EQ(r.missed_positions, 3);
    EXPECT_NEAR(r.missed_positions_pct, 30.0, 1e-12);
    // Qualified {18, 21, 19, 20}: mean 19.5, s = sqrt(5/3).
    EXPECT_NEAR(r.mean_qualified_m, 19.5, 1e-12);
    EXPECT_NEAR(r.sd_qualified_m, std::sqrt(5.0 / 3.0), 1e-12);
    EXPECT_NEAR(r.cv_qualified_pct, 100.0 * std::sqrt(5.0 / 3.0) / 19.5, 1e-10);
    EXPECT_NEAR(r.precision_iso_pct, 100.0 * std::sqrt(5.0 / 3.0) / 20.0, 1e-10);
    // All: mean 188/7.
    EXPECT_NEAR(r.mean_all_m, 188.0 / 7.0, 1e-12);
}

TEST(SpacingIndices, ClassBoundsAreHalfOpenAsInIso) {
    // 0.5 L is a multiple, 1.5 L qualified, just above 1.5 L a miss; 2.5 L single, 3.5 L double.
    const std::vector<double> x{0.1, 0.3, 0.30000001, 0.2, 0.5, 0.7, 0.70001};
    const SpacingIndices r = spacing_indices(x, {0.2});
    EXPECT_EQ(r.n_multiple, 1);  // 0.1 <= 0.1
    EXPECT_EQ(r.n_qualified, 2); // 0.3 <= 0.3, 0.2
    EXPECT_EQ(r.n_miss, 4);
    EXPECT_EQ(r.n_skip_single, 2); // 0.30000001, 0.5 (= 2.5 L, inclusive)
    EXPECT_EQ(r.n_skip_double, 1); // 0.7 (= 3.5 L, inclusive)
    EXPECT_EQ(r.n_skip_triple, 1);
}

TEST(SpacingIndices, PercentagesSumToHundredExactly) {
    std::vector<double> x;
    for (int i = 0; i < 251; ++i)
        x.push_back(0.013 * (i % 13));
    const SpacingIndices r = spacing_indices(x, {0.047});
    EXPECT_EQ(r.n_multiple + r.n_qualified + r.n_miss, 251);
    EXPECT_EQ(r.multiple_pct + r.qualified_pct + r.miss_pct, 100.0);
}

TEST(SpacingIndices, EmptyAndInvalidInputGiveZeros) {
    const SpacingIndices e = spacing_indices({}, {0.2});
    EXPECT_EQ(e.n_spacings, 0);
    EXPECT_EQ(e.qualified_pct, 0.0);
    const std::vector<double> x{0.2};
    EXPECT_EQ(spacing_indices(x, {0.0}).n_spacings, 0);
}

TEST(SpacingIndices, SpacingsFromUnsortedPositions) {
    const std::vector<double> p{0.5, 0.1, 0.3, 0.32};
    const std::vector<double> s = spacings_from_positions(p);
    ASSERT_EQ(s.size(), 3u);
    EXPECT_NEAR(s[0], 0.2, 1e-15);
    EXPECT_NEAR(s[1], 0.02, 1e-15);
    EXPECT_NEAR(s[2], 0.18, 1e-15);
}

// Issue 8 known case: a spacing of exactly 1.5 L is qualified (closed bound), also where 1.5 * L
// rounds below the typed value (L = 0.15 m: 1.5 * 0.15 = 0.22499999999999998 < 0.225).
TEST(SpacingIndices, BoundsAreClosedAtTypedValues) {
    ASSERT_LT(1.5 * 0.15, 0.225);
    const std::vector<double> x{0.225, 0.075, 0.375, 0.525, 0.15};
    const SpacingIndices r = spacing_indices(x, {0.15});
    EXPECT_EQ(r.n_qualified, 2); // 0.225 and 0.15
    EXPECT_EQ(r.n_multiple, 1);  // 0.075 = 0.5 L
    EXPECT_EQ(r.n_miss, 2);
    EXPECT_EQ(r.n_skip_single, 1); // 0.375 = 2.5 L
    EXPECT_EQ(r.n_skip_double, 1); // 0.525 = 3.5 L
    // Just above the bound is a miss.
    const std::vector<double> y{0.2251, 0.15};
    EXPECT_EQ(spacing_indices(y, {0.15}).n_miss, 1);
}

// Issue 8 known case: with fewer than two qualified spacings the CV and the precision are
// undefined (NaN -> null in results), not 0.
TEST(SpacingIndices, SpreadOfFewerThanTwoIsUndefined) {
    const std::vector<double> one_qualified{20.0, 2.0, 90.0};
    const SpacingIndices r = spacing_indices(one_qualified, {20.0});
    EXPECT_EQ(r.n_qualified, 1);
    EXPECT_EQ(r.mean_qualified_m, 20.0);
    EXPECT_TRUE(std::isnan(r.cv_qualified_pct));
    EXPECT_TRUE(std::isnan(r.precision_iso_pct));
    EXPECT_TRUE(std::isnan(r.sd_qualified_m));
    EXPECT_FALSE(std::isnan(r.cv_all_pct)); // three spacings have a spread
    const SpacingIndices none = spacing_indices(std::vector<double>{}, {20.0});
    EXPECT_TRUE(std::isnan(none.cv_all_pct));
    EXPECT_TRUE(std::isnan(none.mean_all_m));
}
