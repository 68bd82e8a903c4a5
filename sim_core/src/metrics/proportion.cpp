#include "sowsim/metrics/proportion.hpp"

#include <algorithm>
#include <cmath>

namespace sowsim::metrics {

ProportionInterval wilson_interval(double k, double n, double z) {
    ProportionInterval out;
    if (!(n > 0.0))
        return out;
    k = std::clamp(k, 0.0, n);
    const double p = k / n, z2 = z * z;
    const double denom = 1.0 + z2 / n;
    const double centre = (p + z2 / (2.0 * n)) / denom;
    const double half = z / denom * std::sqrt(p * (1.0 - p) / n + z2 / (4.0 * n * n));
    out.p = p;
    // The score interval contains p by construction; the clamp only absorbs rounding.
    out.low = std::clamp(centre - half, 0.0, p);
    out.high = std::clamp(centre + half, p, 1.0);
    out.n = n;
    out.n_effective = n;
    return out;
}

ProportionInterval pooled_proportion(std::span<const double> events, std::span<const double> trials,
                                     double z) {
    const std::size_t reps = std::min(events.size(), trials.size());
    double k = 0.0, n = 0.0;
    int used = 0;
    for (std::size_t r = 0; r < reps; ++r)
        if (trials[r] > 0.0) {
            k += std::clamp(events[r], 0.0, trials[r]);
            n += trials[r];
            ++used;
        }
    if (!(n > 0.0))
        return {};
    const double p = k / n;
    double phi = 1.0;
    if (used >= 2 && p > 0.0 && p < 1.0) {
        double x2 = 0.0;
        for (std::size_t r = 0; r < reps; ++r)
            if (trials[r] > 0.0) {
                const double d = std::clamp(events[r], 0.0, trials[r]) - trials[r] * p;
                x2 += d * d / (trials[r] * p * (1.0 - p));
            }
        phi = std::max(1.0, x2 / static_cast<double>(used - 1));
    }
    ProportionInterval out = wilson_interval(p * n / phi, n / phi, z);
    out.n = n;
    out.overdispersion = phi;
    return out;
}

} // namespace sowsim::metrics
