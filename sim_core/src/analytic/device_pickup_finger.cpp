// The analytic model of the potato pickup-finger meter (spec/devices.md §4): its per-clamp fill,
// derived kinematics, semantic checks and what the level does not model or assumes (one set per
// device, declared in device_model.hpp). The formulas are documented at PickupFingerFillModel;
// the closed forms the DEM builder shares are in kinematics.cpp.
#include "device_model.hpp"

#include <algorithm>
#include <cmath>

namespace sowsim::analytic::device_model {
namespace {

class PickupFingerFill final : public DeviceFill {
public:
    explicit PickupFingerFill(const PickupFingerParams& p);
    FillProbabilities at(const SeedSample& seed, double t_fill, double omega) const override;

private:
    const PickupFingerParams& p_;
    double splint_m_ = 0.157;    // D
    double extra_returns_ = 0.0; // 1 when the clearing trajectory hits the guard
};

PickupFingerFill::PickupFingerFill(const PickupFingerParams& p) : p_(p) {
    const PickupFingerGeometry& g = p.geometry;
    cells = g.clamps;
    fill_angle_rad = p.fill.fill_angle_deg * deg;
    drop_radius_m = 0.5e-3 * g.disc_diameter_mm;
    splint_m_ =
        g.splint_distance_mm ? 1e-3 * *g.splint_distance_mm : 2.0 * pi * drop_radius_m / g.clamps;
    const OperatingValues ov = operating_values(p.operating.point, g.clamps);
    const double v0 = 2.0 * pi * ov.meter_speed_rpm / 60.0 * drop_radius_m;
    // The first roller's strike throws the extra off (the DEM sheds most extras there): the
    // later two strike a clamp already cleared.
    extra_returns_ =
        clearing_passes_below_guard(first_clearing_roller_deg(g) * deg, v0, drop_radius_m,
                                    1e-3 * g.guard_top_x_mm, 1e-3 * g.guard_top_y_mm)
            ? 0.0
            : 1.0;
}

FillProbabilities PickupFingerFill::at(const SeedSample& seed, double t_fill, double omega) const {
    const PickupFingerParams& p = p_;
    FillProbabilities r;
    const PickupFingerFillModel& f = p.fill;
    const double d = 1e-3 * seed.length_mm;
    const double v_g = pickup_limit_speed_m_s(splint_m_, d);
    const double lambda =
        f.capture_rate_1_s * t_fill * speed_factor(omega * drop_radius_m, v_g, f.speed_exponent);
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

} // namespace

std::unique_ptr<const DeviceFill> make_fill(const PickupFingerParams& p, const SeedPopulation&) {
    return std::make_unique<PickupFingerFill>(p);
}

void device_kinematics(KinematicsBuilder& b, const PickupFingerParams& p) {
    const PickupFingerGeometry& g = p.geometry;
    const OperatingValues ov = operating_values(p.operating.point, g.clamps);
    b.operating(ov);
    const double radius_m = 0.5e-3 * g.disc_diameter_mm;
    const double omega = 2.0 * pi * ov.meter_speed_rpm / 60.0;
    const double splint_m =
        g.splint_distance_mm ? 1e-3 * *g.splint_distance_mm : 2.0 * pi * radius_m / g.clamps;
    const MeanSizes s = mean_sizes(p.seeds);
    const double v_g = pickup_limit_speed_m_s(splint_m, 1e-3 * s.length_mm);
    const double v0 = omega * radius_m;
    const LeafSpringResponse spring =
        leaf_spring(1.0, 1e-3 * g.clamp_length_mm, 1e-3 * g.spring_length_mm, g.spring_modulus_pa,
                    1e-3 * g.spring_width_mm, 1e-3 * g.spring_thickness_mm);
    const double clear_lim =
        clearing_limit_angle_rad(v0, radius_m, 1e-3 * g.guard_top_x_mm, 1e-3 * g.guard_top_y_mm);
    b.add("splint_distance_mm", 1e3 * splint_m);
    b.add("disc_speed_m_s", v0);
    b.add("limit_disc_speed_m_s", v_g);
    b.add("limit_planter_speed_kmh",
          3.6 * pickup_limit_planter_speed_m_s(ov.spacing_m, g.clamps, v_g, radius_m));
    b.add("clearing_limit_angle_deg", clear_lim / deg);
    b.add("clearing_passes", first_clearing_roller_deg(g) * deg <= clear_lim ? 1.0 : 0.0);
    b.add("spring_compliance_mm_per_n", 1e3 * spring.tip_displacement_m);
    b.add("spring_rotation_rad_per_n", spring.tip_rotation_rad);
    if (v0 > v_g)
        b.k.warnings.push_back("disc speed above the fill limit speed");

    b.flight(p.release, ov.planter_speed_m_s, v0);
}

void check_device(Checker& c, const PickupFingerParams& p, const DeviceScene&) {
    const std::string b = "/pickup_finger";
    const PickupFingerGeometry& g = p.geometry;
    c.range(b + "/geometry/clamps", g.clamps, 1, 100);
    c.positive(b + "/geometry/disc_diameter_mm", g.disc_diameter_mm);
    if (g.splint_distance_mm)
        c.positive(b + "/geometry/splint_distance_mm", *g.splint_distance_mm);
    c.positive(b + "/geometry/splint_length_mm", g.splint_length_mm);
    c.non_negative(b + "/geometry/clearing_shift_mm", g.clearing_shift_mm);
    c.positive(b + "/geometry/spring_thickness_mm", g.spring_thickness_mm);
    c.positive(b + "/geometry/spring_width_mm", g.spring_width_mm);
    c.positive(b + "/geometry/clamp_length_mm", g.clamp_length_mm);
    c.positive(b + "/geometry/spring_modulus_pa", g.spring_modulus_pa);
    c.positive(b + "/fill/fill_angle_deg", p.fill.fill_angle_deg);
    c.positive(b + "/fill/hold_softness_mm", p.fill.hold_softness_mm);
    c.non_negative(b + "/fill/extra_entry_share", p.fill.extra_entry_share);
    c.operating(b, p.operating.point, std::max(g.clamps, 1));
    c.seeds(b, p.seeds);
    c.release(b, p.release);
}

bool boost_clear_of_fill(const PickupFingerParams& p) {
    return fill_zone_clear_of_boost(p.fill_centre_pitches(), p.fill.fill_angle_deg, p.cells());
}

void device_not_modelled(NotModelledList& l, const PickupFingerParams& p, const DeviceScene&) {
    const PickupFingerParams& d = published_defaults().pickup_finger;
    const PickupFingerGeometry& g = p.geometry;
    const PickupFingerGeometry& dg = d.geometry;
    l.add("/scene/geometry/splint_width_mm",
          "the tuber's entry depends on the splint distance and length; the width is in no "
          "formula of the study",
          differs(g.splint_width_mm, dg.splint_width_mm));
    const char* spring = "the leaf spring's compliance is reported (kinematics "
                         "spring_compliance_mm_per_n) but the clamp force enters neither the "
                         "fill nor the clearing model";
    l.add("/scene/geometry/spring_thickness_mm", spring,
          differs(g.spring_thickness_mm, dg.spring_thickness_mm));
    l.add("/scene/geometry/spring_width_mm", spring,
          differs(g.spring_width_mm, dg.spring_width_mm));
    l.add("/scene/geometry/spring_length_mm", spring,
          differs(g.spring_length_mm, dg.spring_length_mm));
    l.add("/scene/geometry/clamp_length_mm", spring,
          differs(g.clamp_length_mm, dg.clamp_length_mm));
    l.add("/scene/geometry/spring_modulus_pa", spring,
          differs(g.spring_modulus_pa, dg.spring_modulus_pa));
    // The gaps live in the scene layer (scene::SplintGaps), which knows whether they were set.
    const char* gaps = "the splint gaps are checked against the tuber sizes; the fill model "
                       "does not use them";
    l.add("/scene/geometry/splint_gap_min_mm", gaps, false);
    l.add("/scene/geometry/splint_gap_fill_mm", gaps, false);
    l.add("/scene/geometry/splint_gap_drop_mm", gaps, false);
    l.add("/scene/seeds/mixture/*/width_mm",
          "the tuber enters with its largest and leaves with its smallest size; the middle "
          "size (our reading W = (largest + smallest) / 2) is in no formula",
          false);
    seed_mass_not_modelled(l, p.seeds, d.seeds);
}

void device_assumptions(Assumptions& a, const PickupFingerParams& p, const DeviceScene&) {
    const PickupFingerFillModel& f = p.fill;
    a.add("/scene/fill/fill_angle_deg", f.fill_angle_deg, "not printed: our reading");
    a.add("/scene/fill/capture_rate_1_s", f.capture_rate_1_s,
          "calibrated to the study's calibration point (90.3 / 6.1 / 3.6 %)");
    a.add("/scene/fill/speed_exponent", f.speed_exponent, "our reading");
    a.add("/scene/fill/hold_length_per_size", f.hold_length_per_size, "not printed");
    a.add("/scene/fill/hold_softness_mm", f.hold_softness_mm, "not printed");
    a.add("/scene/fill/knock_coeff", f.knock_coeff, "not printed");
    a.add("/scene/fill/extra_entry_share", f.extra_entry_share,
          "calibrated to the study's multiple index 6.1 %");
    a.add("/scene/fill/clear_coeff", f.clear_coeff, "not printed");
    a.add("/scene/geometry/clearing_release_angle_deg", p.geometry.clearing_release_angle_deg,
          "not printed: where the clearing roller throws an extra off");
    a.text("tuber sample", "whole tubers", "the study does not say which sample it measured");
    a.release(p.release, "our reading: about the disc speed");
}

} // namespace sowsim::analytic::device_model
