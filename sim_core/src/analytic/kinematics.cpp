#include "sowsim/analytic/kinematics.hpp"

#include "device_model.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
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
    const auto in_filling = [&](double angle_deg) {
        double a = std::fmod(angle_deg, 360.0);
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

double thrown_extra_gap_to_clamp_behind_m(double theta_rad, double v0_m_s, double radius_m,
                                          double pitch_rad, const ClampOutline& behind) {
    const double omega = v0_m_s / radius_m;
    const auto gap_at = [&](double t) {
        const double x = radius_m * std::cos(theta_rad) - v0_m_s * t * std::sin(theta_rad);
        const double y = radius_m * std::sin(theta_rad) + v0_m_s * t * std::cos(theta_rad) -
                         0.5 * gravity_m_s2 * t * t;
        const double phi = theta_rad - pitch_rad + omega * t; // the clamp behind's centre line
        const double along = x * std::cos(phi) + y * std::sin(phi);
        const double across = -x * std::sin(phi) + y * std::cos(phi);
        const double d_along =
            std::max({behind.inner_radius_m - along, 0.0, along - behind.outer_radius_m});
        const double d_across = std::max(std::abs(across) - behind.half_width_m, 0.0);
        return std::hypot(d_along, d_across);
    };
    // Coarse samples (the gap changes by < 4 mm between two at the optimum), then a golden-section
    // search about the least one: the scene check runs this in every parse.
    const double span_s = 2.0 * pitch_rad / omega;
    constexpr int steps = 300;
    const double dt = span_s / steps;
    int best = 0;
    double least = std::numeric_limits<double>::infinity();
    for (int i = 0; i <= steps; ++i)
        if (const double d = gap_at(dt * i); d < least)
            least = d, best = i;
    double lo = std::max(0.0, dt * (best - 1)), hi = std::min(span_s, dt * (best + 1));
    constexpr double golden = 0.6180339887498949;
    for (int i = 0; i < 30; ++i) {
        const double a = hi - golden * (hi - lo), b = lo + golden * (hi - lo);
        if (gap_at(a) < gap_at(b))
            hi = b;
        else
            lo = a;
    }
    return std::min(least, gap_at(0.5 * (lo + hi)));
}

double clamp_behind_clear_angle_rad(double v0_m_s, double radius_m, double pitch_rad,
                                    const ClampOutline& behind, double tuber_radius_m) {
    const auto clears = [&](double theta) {
        return thrown_extra_gap_to_clamp_behind_m(theta, v0_m_s, radius_m, pitch_rad, behind) >
               tuber_radius_m;
    };
    double lo = 1e-6, hi = 0.5 * pi - 1e-9;
    if (clears(lo))
        return 0.0;
    if (!clears(hi))
        return 0.5 * pi;
    for (int i = 0; i < 20; ++i) { // 1.5e-6 rad
        const double mid = 0.5 * (lo + hi);
        (clears(mid) ? hi : lo) = mid;
    }
    return hi;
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

namespace device_model {

void KinematicsBuilder::flight(const ReleaseParams& rel, double planter_speed_m_s,
                               double surface_speed_m_s) {
    const double v = rel.release_speed_m_s ? *rel.release_speed_m_s
                                           : rel.release_speed_factor * surface_speed_m_s;
    const Flight f =
        free_flight(planter_speed_m_s, v, rel.release_angle_deg * deg, rel.drop_height_m);
    add("release_speed_m_s", v);
    add("flight_time_s", f.tau_s);
    add("landing_offset_m", f.dx_m);
    nominal_dx_m = f.dx_m;
    drop_height_m = rel.drop_height_m;
}

void KinematicsBuilder::operating(const OperatingValues& ov) {
    k.theoretical_spacing_m = ov.spacing_m;
    k.planter_speed_m_s = ov.planter_speed_m_s;
    k.meter_speed_rpm = ov.meter_speed_rpm;
    k.cell_interval_s = ov.cell_interval_s;
    add("theoretical_spacing_m", ov.spacing_m);
    add("planter_speed_kmh", ov.planter_speed_m_s * 3.6);
    add("meter_speed_rpm", ov.meter_speed_rpm);
    add("cell_interval_s", ov.cell_interval_s);
}

} // namespace device_model

Result<DerivedKinematics> derived_kinematics(const DeviceScene& scene) {
    const auto errors = check_scene(scene);
    if (!errors.empty()) {
        Error e{ErrorCode::invalid_value, errors.front().message, errors};
        return e;
    }
    device_model::KinematicsBuilder b;
    visit_params(scene, [&b](const auto& p) { device_model::device_kinematics(b, p); });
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
