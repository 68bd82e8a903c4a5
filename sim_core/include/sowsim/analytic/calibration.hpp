// sowsim::analytic — calibrating the per-cell fill model from DEM fill counts (spec/fidelity.md:
// "its fill probabilities are calibrated from DEM runs of the same device").
//
// A calibration fits the free parameters of the device's fill model that set how often a cell
// takes its first seed and how often it keeps a second (the names below), each as a
// log-linear response surface over the design's factors:
//   log p_j(x) = c_j0 + sum_i c_ji z_i,   z_i = (x_i - centre_i) / half_range_i,
// so the mechanism (fill time, edge-drop limit speed, room beside the seated seed ...) stays the
// analytic model's, and a factor the mechanism ignores (a hull distance, a brush diameter) moves
// the calibrated answer as much as it moved the DEM one. The fit maximises the multinomial
// likelihood of the DEM (empty, single, multiple) cell counts under the model's expected rates,
// with a weak normal prior (sd slope_prior_sd) on the slopes only, so a factor the data cannot
// resolve stays near zero instead of drifting; standard errors come from the curvature at the
// optimum. No I/O: the runner's JSON glue (sowsim/runner/calibration.hpp) reads and writes it.
#pragma once

#include "sowsim/analytic/scene.hpp"
#include "sowsim/common/result.hpp"

#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

namespace sowsim::analytic {

// The fill parameters a calibration fits for a device: {first-seed rate, extra-seed rate ...}
// (horizontal disc: entry_efficiency, extra_entry_share; cell wheel: entry_rate_1_s,
// extra_rate_1_s; pickup finger: capture_rate_1_s, extra_entry_share, clear_coeff). Empty for the
// finger spoon, whose DEM does not complete yet: its knobs stay the published-point fit.
std::vector<std::string> calibrated_fill_parameters(Device device);
// Read or set one of them by name (the member name of the device's *FillModel); invalid_value
// naming /scene/fill/<name> for a name the device's calibration does not fit.
Result<double> fill_parameter(const DeviceScene& scene, std::string_view name);
Result<void> set_fill_parameter(DeviceScene& scene, std::string_view name, double value);

// Share of cells that leave the fill zone empty, with one seed, with two or more, at the scene's
// steady operating point, averaged over `seeds` seeds drawn from the scene's population (a fixed
// stream, so the average is a smooth function of the fill parameters).
struct FillRates {
    double empty = 0.0, single = 0.0, multiple = 0.0;
};
FillRates expected_fill_rates(const DeviceScene& scene, int seeds = 256);
// The same over seeds drawn from `present` (a DEM run's drawn sizes) in the scene's meter.
FillRates expected_fill_rates(const DeviceScene& scene, const SeedPopulation& present,
                              int seeds = 256);

struct CalibrationFactor {
    std::string pointer; // JSON pointer into the job document ("/scene/geometry/cell_length_mm")
    double centre = 0.0;
    double half_range = 1.0; // > 0
};

struct CalibratedParameter {
    std::string name;                    // fill parameter
    double log_intercept = 0.0;          // c_j0
    std::vector<double> log_slopes;      // c_ji, one per factor (empty: constant surface)
    std::vector<double> standard_errors; // of {c_j0, c_j1 ...}; NaN where not identified
};

struct FillSurface {
    Device device = Device::horizontal_disc;
    std::vector<CalibrationFactor> factors;
    std::vector<CalibratedParameter> parameters;
};

// The fill parameters at factor values x (actual units, one per factor), written into scene.
// Errors: a factor count that does not match, a non-finite value.
Result<void> apply_fill_surface(const FillSurface& surface, const std::vector<double>& x,
                                DeviceScene& scene);

// One DEM design point: its scene as the analytic level reads it, its factor values (actual) and
// the DEM cell counts pooled over its replicates.
struct FillObservation {
    DeviceScene scene;
    std::vector<double> factor_values;
    std::int64_t n_empty = 0, n_single = 0, n_multiple = 0;
    // The seed sizes the DEM run drew (its size variants, one class each with sd 0); empty: the
    // scene's population. A DEM run fills from a handful of drawn sizes, and at a cell length
    // where only small pairs fit its multiples follow that draw (the disc's 13.5 mm centre point
    // drew 8 variants of mean 7.14 mm against the population's 7.60 mm), so the model is
    // compared with the DEM at the seeds the DEM had.
    SeedPopulation drawn_seeds;
};

struct FitOptions {
    bool linear = true;          // false: constant surface (no slopes)
    int seeds_per_point = 256;   // seeds in each expected-rate average
    double slope_prior_sd = 3.0; // on the log scale per unit coded factor
    int max_evaluations = 6000;
};

struct FillFit {
    FillSurface surface;
    double neg_log_likelihood = 0.0; // at the optimum, prior included
    double deviance = 0.0;           // 2 (log L_saturated - log L), prior excluded
    int degrees_of_freedom = 0;      // 2 n_points - coefficients
    int evaluations = 0;
    bool converged = false;
    std::vector<FillRates> predicted; // per observation
    // Covariance of the coefficients in the order (parameter 0: c_0, slopes; parameter 1: ...);
    // empty when the curvature matrix is singular.
    std::vector<std::vector<double>> covariance;
};

// Errors (invalid_value): a device without calibrated parameters, no observations, an
// observation with no counted cells or the wrong factor count, more coefficients than the data
// have degrees of freedom.
Result<FillFit> fit_fill_surface(Device device, std::vector<CalibrationFactor> factors,
                                 const std::vector<FillObservation>& points,
                                 const FitOptions& options);

// The calibrated model's rates at a point with 95 % intervals from the coefficients' uncertainty
// (draws from their normal approximation; the point value when the covariance is unknown).
struct RatesWithInterval {
    FillRates mean, low, high;
};
Result<RatesWithInterval> predict_fill_rates(const FillFit& fit, const FillObservation& point,
                                             int draws = 200, std::uint64_t seed = 1);

} // namespace sowsim::analytic
