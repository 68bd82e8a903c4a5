#include "sowsim/metrics/proportion.hpp"

#include <gtest/gtest.h>

#include <vector>

using namespace sowsim::metrics;

TEST(WilsonInterval, PublishedValues) {
    // 8 of 10 by hand: centre (0.8 + z^2/20) / (1 + z^2/10) = 0.716740, half
    // z / (1 + z^2/10) sqrt(0.016 + z^2/400) = 0.226578.
    const ProportionInterval a = wilson_interval(8, 10);
    EXPECT_DOUBLE_EQ(a.p, 0.8);
    EXPECT_NEAR(a.low, 0.490162, 1e-6);
    EXPECT_NEAR(a.high, 0.943318, 1e-6);
    // 0 of 28: the lower bound is 0 and the upper z^2 / (n + z^2) = 3.8415 / 31.8415.
    const ProportionInterval none = wilson_interval(0, 28);
    EXPECT_EQ(none.low, 0.0);
    EXPECT_NEAR(none.high, 0.120643, 1e-6);
    // All of them: mirrored.
    const ProportionInterval all = wilson_interval(28, 28);
    EXPECT_EQ(all.high, 1.0);
    EXPECT_NEAR(all.low, 1.0 - 0.120643, 1e-6);
}

TEST(PooledProportion, ReplicatesThatAgreePoolTheirCounts) {
    // 30/40 and 32/40: X^2 = (1 + 1) / (40 * 0.775 * 0.225) = 0.287 < 1, so no widening: the
    // Wilson interval of 62 of 80.
    const std::vector<double> k{30, 32}, n{40, 40};
    const ProportionInterval p = pooled_proportion(k, n);
    EXPECT_DOUBLE_EQ(p.p, 0.775);
    EXPECT_DOUBLE_EQ(p.overdispersion, 1.0);
    EXPECT_NEAR(p.low, 0.672132, 1e-6);
    EXPECT_NEAR(p.high, 0.852668, 1e-6);
    EXPECT_DOUBLE_EQ(p.n, 80.0);
}

TEST(PooledProportion, ReplicatesThatDisagreeWidenTheInterval) {
    // 10/40 and 30/40 around p = 0.5: X^2 = (100 + 100) / (40 * 0.25) = 20 on one degree of
    // freedom, so the 80 trials count as 4: the Wilson interval of 2 of 4.
    const std::vector<double> k{10, 30}, n{40, 40};
    const ProportionInterval p = pooled_proportion(k, n);
    EXPECT_DOUBLE_EQ(p.overdispersion, 20.0);
    EXPECT_DOUBLE_EQ(p.n_effective, 4.0);
    EXPECT_NEAR(p.low, 0.150039, 1e-6);
    EXPECT_NEAR(p.high, 0.849961, 1e-6);
}

TEST(PooledProportion, EmptyReplicatesAreSkippedAndNoTrialsIsNoInterval) {
    const std::vector<double> k{0, 8}, n{0, 10};
    const ProportionInterval p = pooled_proportion(k, n);
    EXPECT_DOUBLE_EQ(p.n, 10.0);
    EXPECT_NEAR(p.low, 0.490162, 1e-6);
    const std::vector<double> z{0, 0};
    EXPECT_EQ(pooled_proportion(z, z).n, 0.0);
}
