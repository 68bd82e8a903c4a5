// sowsim::metrics — 95 % intervals of a proportion that stay inside [0, 1]: the Wilson score
// interval (Wilson 1927) of k events in n trials, and the same on counts pooled over replicates
// with the trials' effective number lowered by the replicates' overdispersion (quasi-binomial:
// Pearson's X^2 / (R - 1), at least 1; McCullagh & Nelder 1989, sec. 4.5). A Student-t interval
// over two replicate shares spans +-12.7 sd and leaves [0, 100 %]; these do not.
#pragma once

#include <cstdint>
#include <span>

namespace sowsim::metrics {

struct ProportionInterval {
    double p = 0.0;   // k / n, the point estimate
    double low = 0.0; // 95 % bounds, 0 <= low <= p <= high <= 1
    double high = 0.0;
    double n = 0.0;           // trials pooled
    double n_effective = 0.0; // n / overdispersion: what the interval is built on
    double overdispersion = 1.0;
};

// k of n with 0 <= k <= n, n > 0 (n may be fractional: an effective count).
ProportionInterval wilson_interval(double k, double n, double z = 1.959963984540054);

// Replicate r had events[r] of trials[r]; replicates with no trials are skipped. n = 0 when no
// replicate had a trial (then the bounds are 0 and meaningless: check n).
ProportionInterval pooled_proportion(std::span<const double> events, std::span<const double> trials,
                                     double z = 1.959963984540054);

} // namespace sowsim::metrics
