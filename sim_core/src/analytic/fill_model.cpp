#include "fill_model.hpp"

#include "sowsim/analytic/kinematics.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

namespace sowsim::analytic {
namespace {
constexpr double pi = std::numbers::pi;
constexpr double deg = pi / 180.0;

double logistic(double x) {
    return 1.0 / (1.0 + std::exp(-x));
}
double clamp01(double x) {
    return std::clamp(x, 0.0, 1.0);
}
// Janssen: the vertical stress under a seed column h high saturates as 1 - exp(-h / h_J); the
// ratio to the stress at the reference height.
double janssen_ratio(double h_mm, double h_ref_mm, double h_j_mm) {
    if (!(h_j_mm > 0.0))
        return h_mm / h_ref_mm; // no wall friction: hydrostatic
    return (1.0 - std::exp(-h_mm / h_j_mm)) / (1.0 - std::exp(-h_ref_mm / h_j_mm));
}
// exp(-(v / v_lim)^m): entry gets harder toward the limit speed and fails well above it.
double speed_factor(double v, double v_lim, double m) {
    if (!(v_lim > 0.0))
        return 0.0;
    const double x = v / v_lim;
    // Integer exponents without pow (the hot path of every cell).
    if (m == 2.0)
        return std::exp(-x * x);
    if (m == 4.0)
        return std::exp(-(x * x) * (x * x));
    return std::exp(-std::pow(x, m));
}
} // namespace

void FillModel::init(const CellWheelParams& p) {
    const CellWheelGeometry& g = p.geometry;
    const CellWheelFillModel& f = p.fill;
    cells_ = g.cells_per_row;
    fill_angle_rad_ = f.fill_angle_deg * deg;
    drop_radius_m_ = 0.5e-3 * g.wheel_diameter_mm;
    const double slot =
        guide_slot_length_mm(g.cell_depth_mm, g.cell_width_mm, g.guide_slot_angle_deg * deg);
    opening_m_ = 1e-3 * g.opening_override_mm.value_or(g.cell_width_mm + slot);
    // Caps agitate only when the seed cannot slide over them (2h/d > tan phi).
    const bool hulls = g.hull_height_ratio > 0.0 &&
                       hull_friction_ok(g.hull_height_ratio, g.seed_wheel_friction_deg * deg);
    const double dxi = (g.hull_height_ratio - f.xi_optimum) / 0.1;
    const double agitation = hulls ? std::exp(-f.xi_sensitivity * dxi * dxi) : f.no_hull_factor;
    const double layer =
        janssen_ratio(p.operating.seed_layer_height_mm, f.layer_optimum_mm, f.janssen_length_mm);
    agitation_ = agitation * layer;
    pressure_ = layer;
    cell_length_mm_ = g.cell_length_mm;
    cell_width_mm_ = g.cell_width_mm;
    cell_depth_mm_ = g.cell_depth_mm;
    const double ratio = std::max(g.brush_speed_ratio, 1e-6);
    brush_keep_ = clamp01((1.0 - f.brush_removal_ref) *
                          std::pow(f.brush_ratio_ref / ratio, f.brush_exponent));
}

void FillModel::init(const FingerSpoonParams& p) {
    cells_ = p.geometry.spoons;
    fill_angle_rad_ = p.geometry.filling_zone_deg * deg;
    drop_radius_m_ = 1e-3 * p.geometry.rotation_radius_mm;
    const double shift = p.fill.gap_per_adjust * (p.operating.arc_arm_adjustment_mm - 12.0);
    // Midpoint samples of the opening along the filling zone (the seed may enter anywhere).
    double sum = 0.0;
    for (int i = 0; i < k_gap_samples; ++i) {
        const double phase = p.geometry.filling_zone_deg * (i + 0.5) / k_gap_samples;
        gaps_mm_[i] = spoon_opening_mm(p.geometry, shift, phase);
        sum += gaps_mm_[i];
    }
    gap_mm_ = sum / k_gap_samples;
    gap_factor_ = std::pow(p.fill.gap_gain, gap_mm_ - p.fill.gap_ref_mm);
}

void FillModel::init(const HorizontalDiscParams& p) {
    cells_ = p.geometry.cells;
    fill_angle_rad_ = p.geometry.fill_zone_deg * deg;
    drop_radius_m_ = 1e-3 * p.geometry.cell_radius_mm;
    opening_m_ = 1e-3 * p.geometry.cell_length_mm;
    cell_length_mm_ = p.geometry.cell_length_mm;
}

void FillModel::init(const PickupFingerParams& p) {
    const PickupFingerGeometry& g = p.geometry;
    cells_ = g.clamps;
    fill_angle_rad_ = p.fill.fill_angle_deg * deg;
    drop_radius_m_ = 0.5e-3 * g.disc_diameter_mm;
    splint_m_ =
        g.splint_distance_mm ? 1e-3 * *g.splint_distance_mm : 2.0 * pi * drop_radius_m_ / g.clamps;
    const OperatingValues ov = operating_values(p.operating.point, g.clamps);
    const double v0 = 2.0 * pi * ov.meter_speed_rpm / 60.0 * drop_radius_m_;
    extra_returns_ =
        clearing_passes_below_guard(g.clearing_release_angle_deg * deg, v0, drop_radius_m_,
                                    1e-3 * g.guard_top_x_mm, 1e-3 * g.guard_top_y_mm)
            ? 0.0
            : 1.0;
}

FillModel::FillModel(const DeviceScene& scene) : scene_(&scene) {
    visit_params(scene, [this](const auto& p) { init(p); });
    cells_ = std::max(cells_, 1);
}

FillProbabilities FillModel::device_at(const CellWheelParams& p, const SeedSample& seed,
                                       double t_fill, double omega) const {
    FillProbabilities r;
    const CellWheelFillModel& f = p.fill;
    const double d0 = 0.5e-3 * (seed.width_mm + seed.thickness_mm);
    const double v_r = edge_drop_limit_speed_m_s(opening_m_, d0);
    const double lambda = f.entry_rate_1_s * t_fill *
                          speed_factor(omega * drop_radius_m_, v_r, f.speed_exponent) * agitation_;
    r.p_empty = std::exp(-lambda);
    // The free room beside the seated seed, in units of the second seed's thickness.
    const double room_mm =
        std::max({cell_length_mm_ - seed.length_mm, cell_width_mm_ - seed.width_mm,
                  cell_depth_mm_ - seed.thickness_mm});
    const double lodge = clamp01(room_mm / std::max(seed.thickness_mm, 1e-6));
    r.p_extra = (1.0 - std::exp(-f.extra_rate_1_s * t_fill * pressure_ * lodge)) * brush_keep_;
    return r;
}

FillProbabilities FillModel::device_at(const FingerSpoonParams& p, const SeedSample& seed,
                                       double t_fill, double omega) const {
    FillProbabilities r;
    const FingerSpoonFillModel& f = p.fill;
    double enter = 0.0;
    for (double gap : gaps_mm_)
        enter += logistic((gap - seed.thickness_mm) / f.softness_mm);
    enter /= k_gap_samples;
    const double lambda = f.capture_rate_1_s * t_fill * enter;
    double p_empty = std::exp(-lambda);
    const double alpha_lim =
        clamping_limit_angle_rad(omega, drop_radius_m_, 1e-3 * seed.mass_g, p.clamping);
    if (p.geometry.spoon_tilt_deg * deg > alpha_lim)
        p_empty = 1.0 - (1.0 - p_empty) * (1.0 - f.unstable_loss);
    r.p_empty = p_empty;
    const double room = p.geometry.clamping_depth_mm / std::max(seed.length_mm, 1e-6) - 1.2;
    r.p_extra = clamp01(f.extra_base * std::exp(f.room_gain * room) * gap_factor_);
    return r;
}

FillProbabilities FillModel::device_at(const HorizontalDiscParams& p, const SeedSample& seed,
                                       double t_fill, double omega) const {
    FillProbabilities r;
    const HorizontalDiscFillModel& f = p.fill;
    const double d0 = 0.5e-3 * (seed.width_mm + seed.thickness_mm);
    const double v_r = edge_drop_limit_speed_m_s(opening_m_, d0);
    const double t_entry = std::sqrt(d0 / gravity_m_s2);
    const double lambda = f.entry_efficiency * (t_fill / t_entry) *
                          speed_factor(omega * drop_radius_m_, v_r, f.speed_exponent);
    r.p_empty = std::exp(-lambda);
    const double lodge =
        clamp01((cell_length_mm_ - seed.length_mm) / std::max(seed.thickness_mm, 1e-6));
    r.p_extra = 1.0 - std::exp(-f.extra_entry_share * lambda * lodge);
    return r;
}

FillProbabilities FillModel::device_at(const PickupFingerParams& p, const SeedSample& seed,
                                       double t_fill, double omega) const {
    FillProbabilities r;
    const PickupFingerFillModel& f = p.fill;
    const double d = 1e-3 * seed.length_mm;
    const double v_g = pickup_limit_speed_m_s(splint_m_, d);
    const double lambda =
        f.capture_rate_1_s * t_fill * speed_factor(omega * drop_radius_m_, v_g, f.speed_exponent);
    const double hold =
        logistic((p.geometry.splint_length_mm - f.hold_length_per_size * seed.length_mm) /
                 f.hold_softness_mm);
    const double shift = p.geometry.clearing_shift_mm / 9.5;
    const double knock = clamp01(f.knock_coeff * shift * shift);
    r.p_empty = 1.0 - (1.0 - std::exp(-lambda)) * hold * (1.0 - knock);
    const double lodge =
        clamp01((p.geometry.splint_length_mm - seed.length_mm) / std::max(seed.thickness_mm, 1e-6));
    const double stay = 1.0 - std::exp(-f.extra_entry_share * lambda * lodge);
    const double cleared = (1.0 - std::exp(-f.clear_coeff * shift)) * (1.0 - extra_returns_);
    r.p_extra = clamp01(stay * (1.0 - cleared));
    return r;
}

FillProbabilities FillModel::at(const SeedSample& seed, double fill_time_s) const {
    const double t_fill = std::max(fill_time_s, 1e-9);
    const double omega = fill_angle_rad_ / t_fill; // mean angular speed through the fill zone
    FillProbabilities r =
        visit_params(*scene_, [&](const auto& p) { return device_at(p, seed, t_fill, omega); });
    r.p_empty = clamp01(r.p_empty);
    r.p_extra = std::min(clamp01(r.p_extra), 0.95);
    return r;
}

CountUniforms draw_count_uniforms(RandomStream& rng) {
    CountUniforms c;
    for (double& u : c.u)
        u = rng.uniform();
    return c;
}

int cell_count(const FillProbabilities& p, const CountUniforms& c) {
    if (c.u[0] < p.p_empty)
        return 0;
    for (int k = 1; k < 4; ++k)
        if (c.u[k] >= p.p_extra)
            return k;
    return 4;
}

} // namespace sowsim::analytic
