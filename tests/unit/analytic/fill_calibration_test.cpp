// The fill calibration recovers a known log-linear surface from synthetic cell counts drawn from
// the model itself, its expected rates agree with the simulated cells, and bad inputs are refused
// naming the field.
#include "sowsim/analytic/calibration.hpp"
#include "sowsim/analytic/simulate.hpp"

#include <gtest/gtest.h>

#include <cmath>

using namespace sowsim::analytic;

namespace {

// Disc scenes over cell length (moves the room for a second seed) and planter speed (moves the
// fill time); 2^2 points plus the centre.
struct DiscPoint {
    double cell_length_mm, speed_kmh;
};
const DiscPoint kPoints[] = {{12.5, 4.0}, {14.5, 4.0}, {12.5, 8.0}, {14.5, 8.0}, {13.5, 6.0}};

std::vector<CalibrationFactor> disc_factors() {
    return {{"/scene/geometry/cell_length_mm", 13.5, 1.0},
            {"/scene/operating/planter_speed_kmh", 6.0, 2.0}};
}

DeviceScene disc_scene(const DiscPoint& p) {
    DeviceScene s = default_scene(Device::horizontal_disc);
    s.horizontal_disc.geometry.cell_length_mm = p.cell_length_mm;
    s.horizontal_disc.operating.point = {p.speed_kmh, std::nullopt, 0.12};
    return s;
}

FillSurface true_surface() {
    FillSurface s;
    s.device = Device::horizontal_disc;
    s.factors = disc_factors();
    // entry efficiency 0.12 at the centre, rising with cell length, falling with speed; the
    // extra share 0.08, rising steeply with cell length.
    s.parameters = {{"entry_efficiency", std::log(0.12), {0.25, -0.3}, {}},
                    {"extra_entry_share", std::log(0.08), {0.6, 0.0}, {}}};
    return s;
}

std::vector<FillObservation> synthetic(const FillSurface& truth, double cells) {
    std::vector<FillObservation> out;
    for (const DiscPoint& p : kPoints) {
        FillObservation o;
        o.scene = disc_scene(p);
        o.factor_values = {p.cell_length_mm, p.speed_kmh};
        DeviceScene s = o.scene;
        EXPECT_TRUE(apply_fill_surface(truth, o.factor_values, s).ok());
        const FillRates r = expected_fill_rates(s);
        o.n_empty = std::llround(cells * r.empty);
        o.n_multiple = std::llround(cells * r.multiple);
        o.n_single = std::llround(cells * r.single);
        out.push_back(o);
    }
    return out;
}

} // namespace

TEST(FillCalibration, ExpectedRatesMatchTheSimulatedCells) {
    DeviceScene s = disc_scene({14.5, 8.0});
    s.horizontal_disc.fill.extra_entry_share = 0.2; // some multiples to compare
    s.sample.spacings_per_replicate = 2000;
    const FillRates r = expected_fill_rates(s, 2048);
    auto out = simulate_replicate(s, 11, 0);
    ASSERT_TRUE(out.ok());
    const auto& f = out->fill;
    ASSERT_GT(f.n_cells, 1000);
    // Binomial sd at n ~ 2000 is about 1 point; 4 points is well outside chance.
    EXPECT_NEAR(f.missing_fill_pct, 100.0 * r.empty, 4.0);
    EXPECT_NEAR(f.multiple_fill_pct, 100.0 * r.multiple, 4.0);
    EXPECT_GT(r.empty, 0.02);
    EXPECT_GT(r.multiple, 0.02);
}

TEST(FillCalibration, RecoversAKnownSurface) {
    const FillSurface truth = true_surface();
    const auto obs = synthetic(truth, 200000.0);
    auto fit = fit_fill_surface(Device::horizontal_disc, disc_factors(), obs, FitOptions{});
    ASSERT_TRUE(fit.ok()) << fit.error().message;
    ASSERT_EQ(fit->surface.parameters.size(), 2u);
    for (std::size_t j = 0; j < 2; ++j) {
        const auto& got = fit->surface.parameters[j];
        const auto& want = truth.parameters[j];
        EXPECT_EQ(got.name, want.name);
        EXPECT_NEAR(got.log_intercept, want.log_intercept, 0.03) << got.name;
        ASSERT_EQ(got.log_slopes.size(), 2u);
        for (std::size_t i = 0; i < 2; ++i)
            EXPECT_NEAR(got.log_slopes[i], want.log_slopes[i], 0.05) << got.name << " slope " << i;
        ASSERT_EQ(got.standard_errors.size(), 3u);
        EXPECT_TRUE(std::isfinite(got.standard_errors[0])) << got.name;
        EXPECT_LT(got.standard_errors[0], 0.05) << got.name;
    }
    // Counts rounded from the model's own rates: the deviance is that of rounding only.
    EXPECT_LT(fit->deviance, 1.0);
    EXPECT_EQ(fit->degrees_of_freedom, 2 * 5 - 6);
    for (std::size_t i = 0; i < obs.size(); ++i) {
        const double n = static_cast<double>(obs[i].n_empty + obs[i].n_single + obs[i].n_multiple);
        EXPECT_NEAR(fit->predicted[i].empty, static_cast<double>(obs[i].n_empty) / n, 1e-3);
    }
}

TEST(FillCalibration, HeldBackIntervalCoversTheTruthAndNarrowsWithData) {
    const FillSurface truth = true_surface();
    const DiscPoint held{13.0, 5.0};
    FillObservation h;
    h.scene = disc_scene(held);
    h.factor_values = {held.cell_length_mm, held.speed_kmh};
    DeviceScene t = h.scene;
    ASSERT_TRUE(apply_fill_surface(truth, h.factor_values, t).ok());
    const FillRates want = expected_fill_rates(t);
    double width[2] = {};
    int k = 0;
    for (double cells : {400.0, 40000.0}) {
        auto fit = fit_fill_surface(Device::horizontal_disc, disc_factors(),
                                    synthetic(truth, cells), FitOptions{});
        ASSERT_TRUE(fit.ok());
        auto p = predict_fill_rates(*fit, h, 300, 5);
        ASSERT_TRUE(p.ok());
        EXPECT_LE(p->low.empty, want.empty + 1e-3) << cells;
        EXPECT_GE(p->high.empty, want.empty - 1e-3) << cells;
        EXPECT_LE(p->low.empty, p->mean.empty);
        EXPECT_GE(p->high.empty, p->mean.empty);
        width[k++] = p->high.empty - p->low.empty;
    }
    EXPECT_GT(width[0], 0.0);
    EXPECT_LT(width[1], 0.3 * width[0]);
}

TEST(FillCalibration, ConstantSurfaceIgnoresTheFactors) {
    const auto obs = synthetic(true_surface(), 5000.0);
    FitOptions o;
    o.linear = false;
    auto fit = fit_fill_surface(Device::horizontal_disc, disc_factors(), obs, o);
    ASSERT_TRUE(fit.ok());
    for (const auto& p : fit->surface.parameters)
        EXPECT_TRUE(p.log_slopes.empty());
    EXPECT_EQ(fit->degrees_of_freedom, 2 * 5 - 2);
    // The truth has slopes: a constant surface must fit worse than the linear one.
    auto linear = fit_fill_surface(Device::horizontal_disc, disc_factors(), obs, FitOptions{});
    ASSERT_TRUE(linear.ok());
    EXPECT_GT(fit->deviance, linear->deviance + 10.0);
}

TEST(FillCalibration, RefusesWhatItCannotFit) {
    const auto obs = synthetic(true_surface(), 1000.0);
    auto spoon = fit_fill_surface(Device::finger_spoon, {}, obs, FitOptions{});
    ASSERT_FALSE(spoon.ok());
    EXPECT_EQ(spoon.error().fields.at(0).path, "/device");

    std::vector<FillObservation> two(obs.begin(), obs.begin() + 2);
    auto few = fit_fill_surface(Device::horizontal_disc, disc_factors(), two, FitOptions{});
    ASSERT_FALSE(few.ok());
    EXPECT_EQ(few.error().fields.at(0).path, "/design");

    auto empty_cells = obs;
    empty_cells[3].n_empty = empty_cells[3].n_single = empty_cells[3].n_multiple = 0;
    auto none =
        fit_fill_surface(Device::horizontal_disc, disc_factors(), empty_cells, FitOptions{});
    ASSERT_FALSE(none.ok());
    EXPECT_EQ(none.error().fields.at(0).path, "/points/3");

    auto flat = disc_factors();
    flat[1].half_range = 0.0;
    auto bad = fit_fill_surface(Device::horizontal_disc, flat, obs, FitOptions{});
    ASSERT_FALSE(bad.ok());
    EXPECT_EQ(bad.error().fields.at(0).path, "/design/factors/1");

    DeviceScene s = default_scene(Device::cell_wheel);
    auto unknown = set_fill_parameter(s, "entry_efficiency", 0.2);
    ASSERT_FALSE(unknown.ok());
    EXPECT_EQ(unknown.error().fields.at(0).path, "/scene/fill/entry_efficiency");
}
