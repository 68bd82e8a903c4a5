// sowsim::analytic — closed-form kinematics and limits of the four devices (spec/devices.md).
// Inputs in the units of their names; every function is pure.
#pragma once

#include "sowsim/analytic/scene.hpp"

#include <cmath>
#include <string>
#include <string_view>
#include <vector>

namespace sowsim::analytic {

// --- ginseng cell wheel ---------------------------------------------------------------------
double fill_time_s(double fill_angle_rad, double omega_rad_s); // T = gamma / omega
// z = pi d1 v_m / (S v_w)
double cells_needed(double wheel_diameter_m, double planter_speed_m_s, double spacing_m,
                    double rim_speed_m_s);
// v_r = (D_n - d0 / 2) sqrt(g / d0). Inline: the cell wheel's and the disc's kinematics and fill
// models (each in its own device file) all inline the same expression.
inline double edge_drop_limit_speed_m_s(double opening_m, double equivalent_diameter_m) {
    return (opening_m - 0.5 * equivalent_diameter_m) *
           std::sqrt(gravity_m_s2 / equivalent_diameter_m);
}
// n <= 30 / (pi R) (D_n - d0/2) sqrt(g / d0)
double edge_drop_limit_rpm(double wheel_radius_m, double opening_m, double equivalent_diameter_m);
double guide_slot_length_mm(double depth_mm, double width_mm,
                            double slot_angle_rad); // A1 = C/tan - B/2
double storage_depth_mm(double depth_mm, double slot_length_mm,
                        double slot_angle_rad); // B1 = C - A1 tan
// Design rule B1 > 2C/3 (devices.md §1): a shallower store lets the brush lift the seed out.
bool storage_depth_ok(double storage_depth_mm, double depth_mm);
// Cap base-sphere radius from r^2 = (r - h)^2 + d^2 / 4: r = (h^2 + d^2/4) / (2 h).
double hull_sphere_radius_mm(double base_diameter_mm, double height_mm);
bool hull_friction_ok(double height_ratio, double friction_angle_rad); // 2h/d > tan(phi)

// --- finger spoon ------------------------------------------------------------------------------
// Largest tilt alpha for which the wedge force balance of ClampingParams holds at omega.
double clamping_limit_angle_rad(double omega_rad_s, double radius_m, double seed_mass_kg,
                                const ClampingParams& p);
bool clamping_stable(double alpha_rad, double omega_rad_s, double radius_m, double seed_mass_kg,
                     const ClampingParams& p);
struct SpoonDesignCheck {
    bool depth_ok = false; // 1.2 l >= L >= l sin(alpha)
    bool width_ok = false; // 1.5 w >= W >= 1.2 t
    double depth_min_mm = 0.0, depth_max_mm = 0.0, width_min_mm = 0.0, width_max_mm = 0.0;
};
SpoonDesignCheck spoon_design_check(double depth_mm, double width_mm, double tilt_rad,
                                    double seed_l_mm, double seed_w_mm, double seed_t_mm);
// Cam groove follower travel at angle (deg from the filling-zone start), piecewise standard laws.
double cam_travel_mm(const std::vector<CamSegment>& segments, double angle_deg);
// The groove with the arc arm moved: segment ends inside the filling zone lowered by shift_mm.
std::vector<CamSegment> arc_arm_groove(const std::vector<CamSegment>& segments,
                                       double filling_zone_deg, double shift_mm);
// Spoon opening S_close - S(phase) of the arm-shifted groove (finger_spoon.hpp), mm, >= 0.
double spoon_opening_mm(const FingerSpoonGeometry& g, double arm_shift_mm, double phase_deg);
// Its mean over the filling zone (what the fill model's extra-seed factor uses).
double mean_filling_opening_mm(const FingerSpoonGeometry& g, double arm_shift_mm);

// --- horizontal disc ---------------------------------------------------------------------------
double disc_speed_rpm(double planter_speed_kmh, double spacing_m,
                      int cells = 18);                     // 1000 v/(1080 L) for 18
double cell_interval_s(double meter_speed_rpm, int cells); // dt = 60 / (n z)

// --- pickup finger -----------------------------------------------------------------------------
double pickup_limit_speed_m_s(double splint_distance_m, double tuber_size_m); // v_g
double pickup_limit_planter_speed_m_s(double spacing_m, int clamps, double limit_speed_m_s,
                                      double disc_radius_m); // S Z v_g / (2 pi R)
// Clearing trajectory from angle theta at v0: true when it passes below the guard top A (or never
// reaches x_A, falling outside it).
bool clearing_passes_below_guard(double theta_rad, double v0_m_s, double radius_m, double guard_x_m,
                                 double guard_y_m);
// Largest theta in (0, 90 deg) up to which every release angle passes (bisection on the boundary).
double clearing_limit_angle_rad(double v0_m_s, double radius_m, double guard_x_m, double guard_y_m);
// The clamp behind a clearing one, in the disc's plane: its splint's outline, a rectangle from the
// inner to the outer end along its radial centre line and half its width either side of it.
struct ClampOutline {
    double inner_radius_m = 0.0;
    double outer_radius_m = 0.0;
    double half_width_m = 0.0;
};
// Least distance from the centre of an extra let go at theta, radius r with the clamp's speed v0
// (flying the study's clearing trajectory) to the outline of the clamp one pitch behind, which
// turns on at v0 / r, over the time that clamp takes to turn two pitches (past the point of
// release and one pitch beyond, where the flight has fallen far below it).
double thrown_extra_gap_to_clamp_behind_m(double theta_rad, double v0_m_s, double radius_m,
                                          double pitch_rad, const ClampOutline& behind);
// theta_behind: the smallest release angle in (0, 90 deg) after which the extra clears the clamp
// behind, i.e. its gap exceeds the tuber's radius, so the tuber never touches that splint
// (bisection on the boundary; the gap grows with theta there).
double clamp_behind_clear_angle_rad(double v0_m_s, double radius_m, double pitch_rad,
                                    const ClampOutline& behind, double tuber_radius_m);
struct LeafSpringResponse {
    double tip_displacement_m = 0.0; // z = F b^3 k / (E I) (k^2/3 - k + 1)
    double tip_rotation_rad = 0.0;   // theta1 = F b^2 k / (E I) (1 - k/2)
};
LeafSpringResponse leaf_spring(double force_n, double clamp_length_m, double spring_length_m,
                               double modulus_pa, double width_m, double thickness_m);

// --- all devices -------------------------------------------------------------------------------
struct KinematicValue {
    std::string name; // flat snake_case with unit suffix, e.g. "limit_speed_rpm"
    double value = 0.0;
};
struct DerivedKinematics {
    double theoretical_spacing_m = 0.0;
    double planter_speed_m_s = 0.0;
    double meter_speed_rpm = 0.0;
    double cell_interval_s = 0.0;
    std::vector<KinematicValue> values; // device-specific (what the result's "kinematics" holds)
    std::vector<std::string> warnings;  // e.g. operating above the limit speed
};
Result<DerivedKinematics> derived_kinematics(const DeviceScene& scene);

} // namespace sowsim::analytic
