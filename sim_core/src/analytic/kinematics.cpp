#include "sowsim/analytic/kinematics.hpp"

#include "seed_sampling.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

namespace sowsim::analytic {
namespace {
constexpr double pi = std::numbers::pi;
constexpr double deg = pi / 180.0;
} // namespace

// --- ginseng cell wheel (devices.md §1) ------------------------------------------------------

double fill_time_s(double fill_angle_rad, double omega_rad_s) {
    return fill_angle_rad / omega_rad_s;
}

double cells_needed(double wheel_diameter_m, double planter_speed_m_s, double spacing_m,
                    double rim_speed_m_s) {
    return pi * wheel_diameter_m * planter_speed_m_s / (spacing_m * rim_speed_m_s);
}

double edge_drop_limit_speed_m_s(double opening_m, double equivalent_diameter_m) {
    return (opening_m - 0.5 * equivalent_diameter_m) *
           std::sqrt(gravity_m_s2 / equivalent_diameter_m);
}

double edge_drop_limit_rpm(double wheel_radius_m, double opening_m, double equivalent_diameter_m) {
    return 30.0 / (pi * wheel_radius_m) *
           edge_drop_limit_speed_m_s(opening_m, equivalent_diameter_m);
}

// 90 deg is the study's "no slot"; a slot steeper than atan(2C/B) reaches the deepest point
// inside the cell opening and has no length either. Both give A1 = 0 (tan(90 deg) is finite in
// floating point and would give A1 = -B/2).
double guide_slot_length_mm(double depth_mm, double width_mm, double slot_angle_rad) {
    if (!(slot_angle_rad < 0.5 * pi))
        return 0.0;
    return std::max(0.0, depth_mm / std::tan(slot_angle_rad) - 0.5 * width_mm);
}

double storage_depth_mm(double depth_mm, double slot_length_mm, double slot_angle_rad) {
    if (!(slot_length_mm > 0.0))
        return depth_mm;
    return depth_mm - slot_length_mm * std::tan(slot_angle_rad);
}

bool storage_depth_ok(double storage_depth_mm, double depth_mm) {
    return storage_depth_mm > 2.0 * depth_mm / 3.0;
}

double hull_sphere_radius_mm(double base_diameter_mm, double height_mm) {
    // r^2 = (r - h)^2 + d^2/4  =>  0 = -2 r h + h^2 + d^2/4
    return (height_mm * height_mm + 0.25 * base_diameter_mm * base_diameter_mm) / (2.0 * height_mm);
}

bool hull_friction_ok(double height_ratio, double friction_angle_rad) {
    return 2.0 * height_ratio > std::tan(friction_angle_rad);
}

// --- finger spoon (devices.md §2) --------------------------------------------------------------

double clamping_limit_angle_rad(double omega_rad_s, double radius_m, double seed_mass_kg,
                                const ClampingParams& p) {
    // tan(alpha_max - phi) = mu - P / N_f, N_f = F_s - m_f omega^2 R (finger_spoon.hpp).
    const double w2r = omega_rad_s * omega_rad_s * radius_m;
    const double load = seed_mass_kg * (w2r + gravity_m_s2);
    const double mu = p.friction_coefficient;
    const double normal = p.spring_force_n - p.finger_mass_kg * w2r;
    if (!(normal > 0.0))
        return 0.0; // the finger flies open: nothing clamps the seed
    const double alpha = std::atan(mu) + std::atan(mu - load / normal);
    return std::clamp(alpha, 0.0, 0.5 * pi);
}

bool clamping_stable(double alpha_rad, double omega_rad_s, double radius_m, double seed_mass_kg,
                     const ClampingParams& p) {
    return alpha_rad <= clamping_limit_angle_rad(omega_rad_s, radius_m, seed_mass_kg, p);
}

SpoonDesignCheck spoon_design_check(double depth_mm, double width_mm, double tilt_rad,
                                    double seed_l_mm, double seed_w_mm, double seed_t_mm) {
    SpoonDesignCheck c;
    c.depth_min_mm = seed_l_mm * std::sin(tilt_rad);
    c.depth_max_mm = 1.2 * seed_l_mm;
    c.width_min_mm = 1.2 * seed_t_mm;
    c.width_max_mm = 1.5 * seed_w_mm;
    c.depth_ok = depth_mm >= c.depth_min_mm && depth_mm <= c.depth_max_mm;
    c.width_ok = width_mm >= c.width_min_mm && width_mm <= c.width_max_mm;
    return c;
}

double cam_travel_mm(const std::vector<CamSegment>& segments, double angle_deg) {
    double a = std::fmod(angle_deg, 360.0);
    if (a < 0.0)
        a += 360.0;
    for (const CamSegment& s : segments) {
        if (a < s.start_deg || a >= s.start_deg + s.span_deg || s.span_deg <= 0.0)
            continue;
        const double u = (a - s.start_deg) / s.span_deg;
        double shape = 0.0;
        switch (s.law) {
        case CamLaw::dwell:
            shape = 0.0;
            break;
        case CamLaw::linear:
            shape = u;
            break;
        case CamLaw::harmonic:
            shape = 0.5 * (1.0 - std::cos(pi * u));
            break;
        case CamLaw::cycloidal:
            shape = u - std::sin(2.0 * pi * u) / (2.0 * pi);
            break;
        }
        return s.from_mm + (s.to_mm - s.from_mm) * shape;
    }
    return segments.empty() ? 0.0 : segments.back().to_mm;
}

std::vector<CamSegment> arc_arm_groove(const std::vector<CamSegment>& segments,
                                       double filling_zone_deg, double shift_mm) {
    // Segment ends inside [0, filling] (360 is 0) move with the arm, as the DEM builder reads it.
    const auto in_filling = [&](double deg) {
        double a = std::fmod(deg, 360.0);
        if (a < 0.0)
            a += 360.0;
        return a <= filling_zone_deg + 1e-9 || a >= 360.0 - 1e-9;
    };
    std::vector<CamSegment> out = segments;
    for (CamSegment& s : out) {
        if (in_filling(s.start_deg))
            s.from_mm -= shift_mm;
        if (in_filling(s.start_deg + s.span_deg))
            s.to_mm -= shift_mm;
        if (s.law == CamLaw::dwell && s.from_mm != s.to_mm)
            s.law = CamLaw::linear; // a dwell half on the arm becomes its ramp
    }
    return out;
}

double spoon_opening_mm(const FingerSpoonGeometry& g, double arm_shift_mm, double phase_deg) {
    const std::vector<CamSegment> groove =
        arc_arm_groove(g.cam_segments, g.filling_zone_deg, arm_shift_mm);
    if (groove.empty())
        return 0.0;
    double closed = groove.front().from_mm;
    for (const CamSegment& s : groove)
        closed = std::max({closed, s.from_mm, s.to_mm});
    return std::max(0.0, closed - cam_travel_mm(groove, phase_deg));
}

double mean_filling_opening_mm(const FingerSpoonGeometry& g, double arm_shift_mm) {
    constexpr int samples = 24; // the fill model's midpoint samples
    double sum = 0.0;
    for (int i = 0; i < samples; ++i)
        sum += spoon_opening_mm(g, arm_shift_mm, g.filling_zone_deg * (i + 0.5) / samples);
    return sum / samples;
}

// --- horizontal disc (devices.md §3, compensation.md) ----------------------------------------

double disc_speed_rpm(double planter_speed_kmh, double spacing_m, int cells) {
    // n = v_m / L * 60 / z with v_m in m/s; for z = 18 this is 1000 v_m / (1080 L), v_m in km/h.
    return planter_speed_kmh / 3.6 * 60.0 / (spacing_m * cells);
}

double cell_interval_s(double meter_speed_rpm, int cells) {
    return 60.0 / (meter_speed_rpm * cells);
}

// --- pickup finger (devices.md §4) -------------------------------------------------------------

double pickup_limit_speed_m_s(double splint_distance_m, double tuber_size_m) {
    // The tuber fills when it falls 2/3 of its size while the splint edge passes (D/2 - d/4).
    return (0.5 * splint_distance_m - 0.25 * tuber_size_m) *
           std::sqrt(3.0 * gravity_m_s2 / tuber_size_m);
}

double pickup_limit_planter_speed_m_s(double spacing_m, int clamps, double limit_speed_m_s,
                                      double disc_radius_m) {
    return spacing_m * clamps * limit_speed_m_s / (2.0 * pi * disc_radius_m);
}

bool clearing_passes_below_guard(double theta_rad, double v0_m_s, double radius_m, double guard_x_m,
                                 double guard_y_m) {
    const double x0 = radius_m * std::cos(theta_rad);
    const double vx = -v0_m_s * std::sin(theta_rad);
    if (vx >= 0.0 || x0 <= guard_x_m)
        return x0 > guard_x_m; // never moves toward the plate
    const double t = (guard_x_m - x0) / vx;
    const double y = radius_m * std::sin(theta_rad) + v0_m_s * t * std::cos(theta_rad) -
                     0.5 * gravity_m_s2 * t * t;
    return y < guard_y_m;
}

double clearing_limit_angle_rad(double v0_m_s, double radius_m, double guard_x_m,
                                double guard_y_m) {
    // Passing holds from small theta (the tuber falls long before x_A) up to a boundary; bisect it.
    double lo = 1e-6, hi = 0.5 * pi - 1e-9;
    if (clearing_passes_below_guard(hi, v0_m_s, radius_m, guard_x_m, guard_y_m))
        return hi;
    if (!clearing_passes_below_guard(lo, v0_m_s, radius_m, guard_x_m, guard_y_m))
        return 0.0;
    for (int i = 0; i < 80; ++i) {
        const double mid = 0.5 * (lo + hi);
        (clearing_passes_below_guard(mid, v0_m_s, radius_m, guard_x_m, guard_y_m) ? lo : hi) = mid;
    }
    return lo;
}

LeafSpringResponse leaf_spring(double force_n, double clamp_length_m, double spring_length_m,
                               double modulus_pa, double width_m, double thickness_m) {
    const double ei = modulus_pa * width_m * thickness_m * thickness_m * thickness_m / 12.0;
    const double b = clamp_length_m;
    const double k = spring_length_m / b;
    LeafSpringResponse r;
    r.tip_displacement_m = force_n * b * b * b * k / ei * (k * k / 3.0 - k + 1.0);
    r.tip_rotation_rad = force_n * b * b * k / ei * (1.0 - 0.5 * k);
    return r;
}

// --- derived kinematics of a scene ---------------------------------------------------------------

namespace {

struct Builder {
    DerivedKinematics k;
    double nominal_dx_m = 0.0;
    double drop_height_m = 0.0;
    void add(const char* name, double value) { k.values.push_back({name, value}); }
};

void add_flight(Builder& b, const ReleaseParams& rel, double planter_speed_m_s,
                double surface_speed_m_s) {
    const double v = rel.release_speed_m_s ? *rel.release_speed_m_s
                                           : rel.release_speed_factor * surface_speed_m_s;
    const Flight f =
        free_flight(planter_speed_m_s, v, rel.release_angle_deg * deg, rel.drop_height_m);
    b.add("release_speed_m_s", v);
    b.add("flight_time_s", f.tau_s);
    b.add("landing_offset_m", f.dx_m);
    b.nominal_dx_m = f.dx_m;
    b.drop_height_m = rel.drop_height_m;
}

void set_operating(Builder& b, const OperatingValues& ov) {
    b.k.theoretical_spacing_m = ov.spacing_m;
    b.k.planter_speed_m_s = ov.planter_speed_m_s;
    b.k.meter_speed_rpm = ov.meter_speed_rpm;
    b.k.cell_interval_s = ov.cell_interval_s;
    b.add("theoretical_spacing_m", ov.spacing_m);
    b.add("planter_speed_kmh", ov.planter_speed_m_s * 3.6);
    b.add("meter_speed_rpm", ov.meter_speed_rpm);
    b.add("cell_interval_s", ov.cell_interval_s);
}

// Each device's own derived values, one overload per device (dispatched by visit_params).
void device_kinematics(Builder& b, const CellWheelParams& p) {
    const CellWheelGeometry& g = p.geometry;
    const OperatingValues ov = operating_values(p.operating.point, g.cells_per_row);
    set_operating(b, ov);
    const double radius_m = 0.5e-3 * g.wheel_diameter_mm;
    const double omega = 2.0 * pi * ov.meter_speed_rpm / 60.0;
    const double slot =
        guide_slot_length_mm(g.cell_depth_mm, g.cell_width_mm, g.guide_slot_angle_deg * deg);
    const double opening_derived = g.cell_width_mm + slot;
    const double opening = g.opening_override_mm.value_or(opening_derived);
    const MeanSizes s = mean_sizes(p.seeds);
    const double d0_mm = 0.5 * (s.width_mm + s.thickness_mm);
    const double v_r = edge_drop_limit_speed_m_s(1e-3 * opening, 1e-3 * d0_mm);
    const double n_lim = edge_drop_limit_rpm(radius_m, 1e-3 * opening, 1e-3 * d0_mm);
    const double h_mm = g.hull_height_ratio * g.hull_base_diameter_mm;
    b.add("fill_time_s", fill_time_s(p.fill.fill_angle_deg * deg, omega));
    b.add("rim_speed_m_s", omega * radius_m);
    b.add("equivalent_diameter_mm", d0_mm);
    b.add("guide_slot_length_mm", slot);
    const double b1 = storage_depth_mm(g.cell_depth_mm, slot, g.guide_slot_angle_deg * deg);
    b.add("storage_depth_mm", b1);
    b.add("storage_depth_min_mm", 2.0 * g.cell_depth_mm / 3.0);
    b.add("storage_depth_ok", storage_depth_ok(b1, g.cell_depth_mm) ? 1.0 : 0.0);
    b.add("opening_derived_mm", opening_derived);
    b.add("opening_used_mm", opening);
    b.add("limit_rim_speed_m_s", v_r);
    b.add("limit_speed_rpm", n_lim);
    b.add("cells_needed_at_limit",
          cells_needed(2.0 * radius_m, ov.planter_speed_m_s, ov.spacing_m, v_r));
    if (h_mm > 0.0)
        b.add("hull_sphere_radius_mm", hull_sphere_radius_mm(g.hull_base_diameter_mm, h_mm));
    b.add("hull_friction_ok",
          hull_friction_ok(g.hull_height_ratio, g.seed_wheel_friction_deg * deg) ? 1.0 : 0.0);
    b.add("slot_angle_ok", g.guide_slot_angle_deg > g.seed_wheel_friction_deg ? 1.0 : 0.0);
    if (ov.meter_speed_rpm > n_lim)
        b.k.warnings.push_back("meter speed above the edge-drop limit speed");
    if (g.guide_slot_angle_deg <= g.seed_wheel_friction_deg)
        b.k.warnings.push_back("guide slot angle does not exceed the seed-wheel friction angle");
    add_flight(b, p.release, ov.planter_speed_m_s, omega * radius_m);
}

void device_kinematics(Builder& b, const FingerSpoonParams& p) {
    const FingerSpoonGeometry& g = p.geometry;
    const OperatingValues ov = operating_values(p.operating.point, g.spoons);
    set_operating(b, ov);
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
    add_flight(b, p.release, ov.planter_speed_m_s, omega * radius_m);
}

void device_kinematics(Builder& b, const HorizontalDiscParams& p) {
    const HorizontalDiscGeometry& g = p.geometry;
    const OperatingValues ov = operating_values(p.operating.point, g.cells);
    set_operating(b, ov);
    const double omega = 2.0 * pi * ov.meter_speed_rpm / 60.0;
    const double radius_m = 1e-3 * g.cell_radius_mm;
    const MeanSizes s = mean_sizes(p.seeds);
    const double d0 = 0.5e-3 * (s.width_mm + s.thickness_mm);
    b.add("boost_speed_2_rpm", 2.0 * ov.meter_speed_rpm);
    b.add("boost_speed_3_rpm", 3.0 * ov.meter_speed_rpm);
    b.add("fill_time_s", fill_time_s(g.fill_zone_deg * deg, omega));
    b.add("rim_speed_m_s", omega * radius_m);
    b.add("limit_rim_speed_m_s", edge_drop_limit_speed_m_s(1e-3 * g.cell_length_mm, d0));
    add_flight(b, p.release, ov.planter_speed_m_s, omega * radius_m);
}

void device_kinematics(Builder& b, const PickupFingerParams& p) {
    const PickupFingerGeometry& g = p.geometry;
    const OperatingValues ov = operating_values(p.operating.point, g.clamps);
    set_operating(b, ov);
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
    b.add("clearing_passes", g.clearing_release_angle_deg * deg <= clear_lim ? 1.0 : 0.0);
    b.add("spring_compliance_mm_per_n", 1e3 * spring.tip_displacement_m);
    b.add("spring_rotation_rad_per_n", spring.tip_rotation_rad);
    if (v0 > v_g)
        b.k.warnings.push_back("disc speed above the fill limit speed");

    add_flight(b, p.release, ov.planter_speed_m_s, v0);
}

} // namespace

Result<DerivedKinematics> derived_kinematics(const DeviceScene& scene) {
    const auto errors = check_scene(scene);
    if (!errors.empty()) {
        Error e{ErrorCode::invalid_value, errors.front().message, errors};
        return e;
    }
    Builder b;
    visit_params(scene, [&b](const auto& p) { device_kinematics(b, p); });
    const CompensationParams& comp = scene.compensation;
    if (comp.mode == CompensationMode::self) {
        b.add("boost_speed_2_rpm", 2.0 * b.k.meter_speed_rpm);
        b.add("boost_speed_3_rpm", 3.0 * b.k.meter_speed_rpm);
        // Time the shaft needs to reach 2n from n at the acceleration limit, against dt.
        const double omega = 2.0 * pi * b.k.meter_speed_rpm / 60.0;
        b.add("boost_ramp_time_s", omega / comp.self.motor_acceleration_rad_s2);
        if (omega / comp.self.motor_acceleration_rad_s2 + comp.self.response_latency_s >
            b.k.cell_interval_s)
            b.k.warnings.push_back(
                "the motor cannot reach n_b within one cell interval: reseeds land late");
    } else if (comp.mode == CompensationMode::auxiliary) {
        // Response time that lands the reseed where the missing seed would have landed:
        // t = (dx_main - S1 - dx_aux) / v_m - delay dt (both flights closed-form).
        const AuxiliaryCompensationParams& a = comp.auxiliary;
        const Flight fa =
            free_flight(b.k.planter_speed_m_s, a.release_speed_m_s, a.release_angle_deg * deg,
                        b.drop_height_m + a.offset_height_m);
        const double t = (b.nominal_dx_m - a.offset_x_m - fa.dx_m) / b.k.planter_speed_m_s -
                         a.detection_delay_intervals * b.k.cell_interval_s;
        b.add("aux_response_time_s", t);
        b.add("aux_flight_time_s", fa.tau_s);
        if (t < a.response_time_min_s || t > a.response_time_max_s)
            b.k.warnings.push_back("the reseeder's required response time is outside its limits: "
                                   "reseeds land off target");
    }
    return b.k;
}

} // namespace sowsim::analytic
