// sowsim::metrics — seeding-quality indices from measured spacings (ISO 7256-1 / GB/T 6973).
//
// This layer knows nothing about devices: it takes spacings (or landing positions) and a
// theoretical spacing L and returns the indices of spec/metrics.md. The DEM levels reuse it
// unchanged. Class bounds: multiple x <= 0.5 L, qualified 0.5 L < x <= 1.5 L, miss x > 1.5 L; each
// spacing is counted once, so A + D + M = 100 % exactly.
#pragma once

#include <cstdint>
#include <span>
#include <vector>

namespace sowsim::metrics {

struct SpacingOptions {
    double theoretical_spacing_m = 0.0; // L (required, > 0)
    double multiple_limit_ratio = 0.5;  // x <= ratio * L is a multiple (ISO 7256-1)
    double miss_limit_ratio = 1.5;      // x > ratio * L is a miss
};

struct SpacingIndices {
    std::int64_t n_spacings = 0; // N
    std::int64_t n_multiple = 0;
    std::int64_t n_qualified = 0;
    std::int64_t n_miss = 0;
    double multiple_pct = 0.0;  // D
    double qualified_pct = 0.0; // A (quality of feed index)
    double miss_pct = 0.0;      // M;  D + A + M == 100 when N > 0
    // Skip sizes, as a share of all N spacings: 1.5..2.5 L single, 2.5..3.5 L double, > 3.5 L
    // triple+. Bounds: single (1.5, 2.5], double (2.5, 3.5], triple (3.5, inf).
    std::int64_t n_skip_single = 0, n_skip_double = 0, n_skip_triple = 0;
    double skip_single_pct = 0.0, skip_double_pct = 0.0, skip_triple_pct = 0.0;
    // Per-position convention (optional reading): a gap x counts round(x / L) - 1 missed positions
    // (only for x > miss limit); the rate is over the theoretical positions N + missed_positions.
    std::int64_t missed_positions = 0;
    double missed_positions_pct = 0.0;
    // Precision: CV_qualified = s / mean of qualified spacings (what the device studies print),
    // ISO / Kachman-Smith C = s / L with s of the qualified spacings, CV of all spacings.
    double mean_qualified_m = 0.0;
    double sd_qualified_m = 0.0;
    double cv_qualified_pct = 0.0;
    double precision_iso_pct = 0.0;
    double mean_all_m = 0.0;
    double sd_all_m = 0.0;
    double cv_all_pct = 0.0;
};

// Indices of a set of spacings (order does not matter). Sample sd (n - 1); means, sds, CVs and
// the precision are NaN (undefined) when fewer than one / two values enter them.
SpacingIndices spacing_indices(std::span<const double> spacings_m, const SpacingOptions& options);

// Spacings of landing positions: sorts a copy of the positions and takes consecutive differences.
// `out` is resized to max(0, n - 1); `scratch` avoids an allocation when reused.
void spacings_from_positions(std::span<const double> positions_m, std::vector<double>& out,
                             std::vector<double>& scratch);
std::vector<double> spacings_from_positions(std::span<const double> positions_m);

} // namespace sowsim::metrics
