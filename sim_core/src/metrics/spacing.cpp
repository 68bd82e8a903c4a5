#include "sowsim/metrics/spacing.hpp"

#include <algorithm>
#include <cmath>

namespace sowsim::metrics {
namespace {

// Welford: one pass, stable for spacings that are all close to L.
struct Moments {
    std::int64_t n = 0;
    double mean = 0.0;
    double m2 = 0.0;
    void add(double x) {
        ++n;
        const double d = x - mean;
        mean += d / static_cast<double>(n);
        m2 += d * (x - mean);
    }
    double sd() const { return n > 1 ? std::sqrt(m2 / static_cast<double>(n - 1)) : 0.0; }
};

double pct(std::int64_t part, std::int64_t whole) {
    return whole > 0 ? 100.0 * static_cast<double>(part) / static_cast<double>(whole) : 0.0;
}

} // namespace

SpacingIndices spacing_indices(std::span<const double> spacings_m, const SpacingOptions& options) {
    SpacingIndices r;
    const double L = options.theoretical_spacing_m;
    if (!(L > 0.0))
        return r;
    // The class bounds are closed (x <= 1.5 L is qualified). A spacing typed as exactly 1.5 L
    // (0.225 m at L = 0.15 m) is one rounding above 1.5 * L in floating point; a bound k L is
    // therefore widened by a few ulps of its own size so that such a spacing stays in its class.
    const auto bound = [L](double ratio) { return ratio * L * (1.0 + 8.0 * 0x1p-52); };
    const double lo = bound(options.multiple_limit_ratio);
    const double hi = bound(options.miss_limit_ratio);
    const double skip_single_hi = bound(2.5), skip_double_hi = bound(3.5);
    Moments qualified, all;
    for (const double x : spacings_m) {
        all.add(x);
        if (x <= lo) {
            ++r.n_multiple;
        } else if (x <= hi) {
            ++r.n_qualified;
            qualified.add(x);
        } else {
            ++r.n_miss;
            // Skip classes use the ISO bounds 2.5 L and 3.5 L irrespective of the miss limit
            // option.
            if (x <= skip_single_hi) {
                ++r.n_skip_single;
            } else if (x <= skip_double_hi) {
                ++r.n_skip_double;
            } else {
                ++r.n_skip_triple;
            }
            const auto positions = static_cast<std::int64_t>(std::llround(x / L)) - 1;
            r.missed_positions += std::max<std::int64_t>(positions, 0);
        }
    }
    r.n_spacings = all.n;
    // D and M from counts, A as the remainder, so that the three add up to 100 exactly in floating
    // point as well (a + b + (100 - a - b) == 100 holds for these magnitudes).
    r.multiple_pct = pct(r.n_multiple, r.n_spacings);
    r.miss_pct = pct(r.n_miss, r.n_spacings);
    r.qualified_pct = r.n_spacings > 0 ? 100.0 - r.multiple_pct - r.miss_pct : 0.0;
    r.skip_single_pct = pct(r.n_skip_single, r.n_spacings);
    r.skip_double_pct = pct(r.n_skip_double, r.n_spacings);
    r.skip_triple_pct = pct(r.n_skip_triple, r.n_spacings);
    r.missed_positions_pct = pct(r.missed_positions, r.n_spacings + r.missed_positions);
    // A spread needs two values: with fewer the sd, CV and precision are undefined (NaN, null in
    // the result), not a measured 0 that would read as perfect precision.
    const double undefined = std::nan("");
    r.mean_qualified_m = qualified.n > 0 ? qualified.mean : undefined;
    r.sd_qualified_m = qualified.n > 1 ? qualified.sd() : undefined;
    r.cv_qualified_pct = qualified.n > 1 && qualified.mean > 0.0
                             ? 100.0 * r.sd_qualified_m / qualified.mean
                             : undefined;
    r.precision_iso_pct = qualified.n > 1 ? 100.0 * r.sd_qualified_m / L : undefined;
    r.mean_all_m = all.n > 0 ? all.mean : undefined;
    r.sd_all_m = all.n > 1 ? all.sd() : undefined;
    r.cv_all_pct = all.n > 1 && all.mean > 0.0 ? 100.0 * r.sd_all_m / all.mean : undefined;
    return r;
}

void spacings_from_positions(std::span<const double> positions_m, std::vector<double>& out,
                             std::vector<double>& scratch) {
    scratch.assign(positions_m.begin(), positions_m.end());
    std::sort(scratch.begin(), scratch.end());
    out.clear();
    if (scratch.size() < 2)
        return;
    out.resize(scratch.size() - 1);
    for (std::size_t i = 1; i < scratch.size(); ++i)
        out[i - 1] = scratch[i] - scratch[i - 1];
}

std::vector<double> spacings_from_positions(std::span<const double> positions_m) {
    std::vector<double> out, scratch;
    spacings_from_positions(positions_m, out, scratch);
    return out;
}

} // namespace sowsim::metrics
