// The analytic model of the maize finger-spoon meter (spec/devices.md §2): its per-spoon fill,
// derived kinematics, semantic checks and what the level does not model or assumes (one set per
// device, declared in device_model.hpp). The formulas are documented at FingerSpoonFillModel and
// ClampingParams; the closed forms the DEM builder shares are in kinematics.cpp.
#include "device_model.hpp"

#include <algorithm>
#include <cmath>

namespace sowsim::analytic::device_model {
namespace {

class FingerSpoonFill final : public DeviceFill {
public:
    explicit FingerSpoonFill(const FingerSpoonParams& p);
    FillProbabilities at(const SeedSample& seed, double t_fill, double omega) const override;

private:
    const FingerSpoonParams& p_;
    static constexpr int k_gap_samples = 24;
    double gaps_mm_[k_gap_samples] = {}; // opening along the filling zone
    double gap_mm_ = 6.0;                // mean opening over the filling zone
    double gap_factor_ = 1.0;            // gap_gain^(gap - gap_ref)
};

FingerSpoonFill::FingerSpoonFill(const FingerSpoonParams& p) : p_(p) {
    cells = p.geometry.spoons;
    fill_angle_rad = p.geometry.filling_zone_deg * deg;
    drop_radius_m = 1e-3 * p.geometry.rotation_radius_mm;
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

FillProbabilities FingerSpoonFill::at(const SeedSample& seed, double t_fill, double omega) const {
    const FingerSpoonParams& p = p_;
    FillProbabilities r;
    const FingerSpoonFillModel& f = p.fill;
    double enter = 0.0;
    for (double gap : gaps_mm_)
        enter += logistic((gap - seed.thickness_mm) / f.softness_mm);
    enter /= k_gap_samples;
    const double lambda = f.capture_rate_1_s * t_fill * enter;
    double p_empty = std::exp(-lambda);
    const double alpha_lim =
        clamping_limit_angle_rad(omega, drop_radius_m, 1e-3 * seed.mass_g, p.clamping);
    if (p.geometry.spoon_tilt_deg * deg > alpha_lim)
        p_empty = 1.0 - (1.0 - p_empty) * (1.0 - f.unstable_loss);
    r.p_empty = p_empty;
    const double room = p.geometry.clamping_depth_mm / std::max(seed.length_mm, 1e-6) - 1.2;
    r.p_extra = clamp01(f.extra_base * std::exp(f.room_gain * room) * gap_factor_);
    return r;
}

} // namespace

std::unique_ptr<const DeviceFill> make_fill(const FingerSpoonParams& p, const SeedPopulation&) {
    return std::make_unique<FingerSpoonFill>(p);
}

void device_kinematics(KinematicsBuilder& b, const FingerSpoonParams& p) {
    const FingerSpoonGeometry& g = p.geometry;
    const OperatingValues ov = operating_values(p.operating.point, g.spoons);
    b.operating(ov);
    const double radius_m = 1e-3 * g.rotation_radius_mm;
    const double omega = 2.0 * pi * ov.meter_speed_rpm / 60.0;
    const MeanSizes s = mean_sizes(p.seeds);
    const double mass_kg = 1e-3 * s.mass_g;
    const double limit_range =
        clamping_limit_angle_rad(p.clamping.omega_max_rad_s, radius_m, mass_kg, p.clamping);
    const double limit_here = clamping_limit_angle_rad(omega, radius_m, mass_kg, p.clamping);
    const SpoonDesignCheck dc =
        spoon_design_check(g.clamping_depth_mm, g.clamping_width_mm, g.spoon_tilt_deg * deg,
                           s.length_mm, s.width_mm, s.thickness_mm);
    b.add("fill_time_s", fill_time_s(g.filling_zone_deg * deg, omega));
    b.add("omega_rad_s", omega);
    b.add("spoon_speed_m_s", omega * radius_m);
    b.add("clamping_limit_angle_deg",
          std::min(limit_range, clamping_limit_angle_rad(p.clamping.omega_min_rad_s, radius_m,
                                                         mass_kg, p.clamping)) /
              deg);
    b.add("clamping_limit_angle_here_deg", limit_here / deg);
    b.add("clamping_stable", g.spoon_tilt_deg * deg <= limit_here ? 1.0 : 0.0);
    b.add("spoon_depth_ok", dc.depth_ok ? 1.0 : 0.0);
    b.add("spoon_width_ok", dc.width_ok ? 1.0 : 0.0);
    b.add("spoon_depth_min_mm", dc.depth_min_mm);
    b.add("spoon_depth_max_mm", dc.depth_max_mm);
    b.add("spoon_width_min_mm", dc.width_min_mm);
    b.add("spoon_width_max_mm", dc.width_max_mm);
    const double shift = p.fill.gap_per_adjust * (p.operating.arc_arm_adjustment_mm - 12.0);
    b.add("spoon_gap_mm", mean_filling_opening_mm(g, shift));
    b.add("spoon_gap_dwell_mm", spoon_opening_mm(g, shift, 0.0));
    if (g.spoon_tilt_deg * deg > limit_here)
        b.k.warnings.push_back("spoon tilt above the clamping limit angle");
    b.flight(p.release, ov.planter_speed_m_s, omega * radius_m);
}

void check_device(Checker& c, const FingerSpoonParams& p, const DeviceScene&) {
    const std::string b = "/finger_spoon";
    c.range(b + "/geometry/spoons", p.geometry.spoons, 1, 200);
    c.positive(b + "/geometry/rotation_radius_mm", p.geometry.rotation_radius_mm);
    c.positive(b + "/geometry/filling_zone_deg", p.geometry.filling_zone_deg);
    c.positive(b + "/geometry/clamping_depth_mm", p.geometry.clamping_depth_mm);
    c.range(b + "/geometry/spoon_tilt_deg", p.geometry.spoon_tilt_deg, 0.0, 90.0);
    c.non_negative(b + "/operating/arc_arm_adjustment_mm", p.operating.arc_arm_adjustment_mm);
    {
        // The opening comes from the groove: one that never opens in the filling zone would
        // report every spoon empty as a result.
        const double shift = p.fill.gap_per_adjust * (p.operating.arc_arm_adjustment_mm - 12.0);
        if (!(mean_filling_opening_mm(p.geometry, shift) > 0.0))
            c.fail(b + "/geometry/cam_segments",
                   "the cam groove (with the arc arm at " +
                       Checker::fmt(p.operating.arc_arm_adjustment_mm) +
                       " mm) leaves the spoon closed over the whole filling zone");
    }
    c.non_negative(b + "/clamping/finger_mass_kg", p.clamping.finger_mass_kg);
    c.positive(b + "/fill/softness_mm", p.fill.softness_mm);
    c.positive(b + "/fill/gap_gain", p.fill.gap_gain);
    c.range(b + "/fill/unstable_loss", p.fill.unstable_loss, 0.0, 1.0);
    c.non_negative(b + "/clamping/spring_force_n", p.clamping.spring_force_n);
    c.non_negative(b + "/clamping/friction_coefficient", p.clamping.friction_coefficient);
    c.operating(b, p.operating.point, std::max(p.geometry.spoons, 1));
    c.seeds(b, p.seeds);
    c.release(b, p.release);
}

bool boost_clear_of_fill(const FingerSpoonParams& p) {
    return fill_zone_clear_of_boost(p.fill_centre_pitches(), p.geometry.filling_zone_deg,
                                    p.cells());
}

void device_not_modelled(NotModelledList& l, const FingerSpoonParams& p, const DeviceScene&) {
    const FingerSpoonParams& d = published_defaults().finger_spoon;
    const FingerSpoonGeometry& g = p.geometry;
    const FingerSpoonGeometry& dg = d.geometry;
    const char* stages = "only the filling zone sets the fill time and the clamp's entry; the "
                         "brush clearing, guiding and dropping are no stages of the analytic "
                         "level (an extra that entered stays)";
    l.add("/scene/geometry/clearing_zone_deg", stages,
          differs(g.clearing_zone_deg, dg.clearing_zone_deg));
    l.add("/scene/geometry/guiding_zone_deg", stages,
          differs(g.guiding_zone_deg, dg.guiding_zone_deg));
    l.add("/scene/geometry/dropping_zone_deg", stages,
          differs(g.dropping_zone_deg, dg.dropping_zone_deg));
    l.add("/scene/geometry/clamping_width_mm",
          "W enters the design-rule checks only; the fill model uses the depth L and the "
          "opening of the groove",
          differs(g.clamping_width_mm, dg.clamping_width_mm));
    l.add("/scene/geometry/cam_base_radius_mm",
          "the groove's travels (cam_segments) set the opening; the base circle radius does "
          "not change a travel",
          differs(g.cam_base_radius_mm, dg.cam_base_radius_mm));
    const ClampingParams& c = p.clamping;
    const ClampingParams& dc = d.clamping;
    const char* range = "the design speed range of the reported clamping limit; the fill "
                        "uses the clamp at the scene's own omega";
    l.add("/scene/clamping/omega_min_rad_s", range, differs(c.omega_min_rad_s, dc.omega_min_rad_s));
    l.add("/scene/clamping/omega_max_rad_s", range, differs(c.omega_max_rad_s, dc.omega_max_rad_s));
    bool width_changed = p.seeds.classes.size() != d.seeds.classes.size();
    for (std::size_t i = 0; !width_changed && i < p.seeds.classes.size(); ++i)
        width_changed = differs(p.seeds.classes[i].width_mm.mean, d.seeds.classes[i].width_mm.mean);
    l.add("/scene/seeds/mixture/*/width_mm",
          "the seed enters the opening with its thickness and fills the spoon with its "
          "length; its width enters only the design-rule check 1.5 w >= W",
          width_changed);
}

void device_assumptions(Assumptions& a, const FingerSpoonParams& p, const DeviceScene&) {
    const FingerSpoonFillModel& f = p.fill;
    const ClampingParams& c = p.clamping;
    a.add("/scene/fill/capture_rate_1_s", f.capture_rate_1_s,
          "calibrated to the study's round-large point (88.41 %) and mixture (87.11 %)");
    a.add("/scene/fill/gap_per_adjust", f.gap_per_adjust,
          "not printed: how far the arc arm lowers the filling-zone groove per mm");
    a.add("/scene/fill/softness_mm", f.softness_mm, "not printed");
    a.add("/scene/fill/extra_base", f.extra_base, "calibrated with capture_rate_1_s");
    a.add("/scene/fill/room_gain", f.room_gain, "not printed");
    a.add("/scene/fill/gap_gain", f.gap_gain, "not printed");
    a.add("/scene/fill/gap_ref_mm", f.gap_ref_mm,
          "our reading: the default groove's filling-dwell opening at the optimum 12 mm, where "
          "the extra-seed rate is extra_base");
    a.add("/scene/fill/unstable_loss", f.unstable_loss, "not printed");
    a.add("/scene/clamping/spring_force_n", c.spring_force_n, "not printed");
    a.add("/scene/clamping/friction_coefficient", c.friction_coefficient,
          "not printed: taken so that round large seed gives the study's 33.8 deg at 5.3 "
          "rad/s");
    a.add("/scene/clamping/finger_mass_kg", c.finger_mass_kg, "not printed");
    a.text("spoon opening", "S_close - S(phase) of the groove, the roller's travel 1:1",
           "the study gives the travels, not the linkage (the DEM builder reads it alike)");
    a.text("cam segments", "standard laws placed at the zone boundaries",
           "the study's phases and motion angles disagree");
    a.text("seed mass spread", "sd 10 % of the 1000-seed mass / 1000", "not printed");
    a.release(p.release, "our reading: about the spoon speed");
}

} // namespace sowsim::analytic::device_model
