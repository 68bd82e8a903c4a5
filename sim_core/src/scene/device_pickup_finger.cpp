// The pickup finger (devices.md §4): its scene parts and its semantic checks.
#include "device_hooks.hpp"

#include "sowsim/analytic/kinematics.hpp"

#include <algorithm>
#include <cmath>

namespace sowsim::scene::detail {
namespace {

void read(const json& s, Scene& scene, std::vector<FieldError>& errors) {
    read_common_parts(s, scene.analytic.pickup_finger, errors);
    // The splint gaps are not in analytic::PickupFingerGeometry (its fill model has none).
    const json& g = member(s, "geometry");
    scene.splint_gaps.min_mm = g.value("splint_gap_min_mm", scene.splint_gaps.min_mm);
    scene.splint_gaps.fill_mm = g.value("splint_gap_fill_mm", scene.splint_gaps.fill_mm);
    scene.splint_gaps.drop_mm = g.value("splint_gap_drop_mm", scene.splint_gaps.drop_mm);
}

void write(json& s, const Scene& scene) {
    write_common_parts(s, scene.analytic.pickup_finger);
    s["geometry"]["splint_gap_min_mm"] = scene.splint_gaps.min_mm;
    s["geometry"]["splint_gap_fill_mm"] = scene.splint_gaps.fill_mm;
    s["geometry"]["splint_gap_drop_mm"] = scene.splint_gaps.drop_mm;
}

// An extra let go at the splint's outer end before theta_behind falls onto the clamp behind's
// leading edge and rides it as a double (DEM, issue 7): warn when the first roller lies before it.
void warn_clamp_behind(const CheckContext& c, const an::PickupFingerGeometry& g,
                       double meter_speed_rpm, double distance_m, double size_max_mm) {
    const double pitch = 2.0 * k_pi / g.clamps;
    const double r_pitch = distance_m / pitch; // the splints' centres
    const double half_length = 0.5e-3 * g.splint_length_mm;
    const an::ClampOutline behind{r_pitch - half_length, r_pitch + half_length,
                                  0.5e-3 * g.splint_width_mm};
    const double r_out = behind.outer_radius_m;
    const double v_out = 2.0 * k_pi * meter_speed_rpm / 60.0 * r_out;
    const double behind_deg =
        an::clamp_behind_clear_angle_rad(v_out, r_out, pitch, behind, 0.5e-3 * size_max_mm) *
        180.0 / k_pi;
    const double first_deg = an::first_clearing_roller_deg(g);
    if (first_deg < behind_deg)
        c.warn("/scene/geometry/clearing_release_angle_deg: the first clearing roller at " +
               fmt(first_deg) + " deg lies before " + fmt(behind_deg) + " deg, after which a " +
               fmt(size_max_mm) + " mm extra let go at the splint's outer end (" +
               fmt(1e3 * r_out) + " mm, " + fmt(v_out) +
               " m/s) clears the clamp behind: extras it throws off fall onto that clamp and "
               "ride it as multiples");
}

void check_pickup_finger(const CheckContext& c) {
    const auto& p = c.spec.scene.analytic.pickup_finger;
    const auto& g = p.geometry;
    const auto& gaps = c.spec.scene.splint_gaps;
    const auto v = resolve(c, p.operating.point, g.clamps);
    if (gaps.fill_mm <= gaps.min_mm)
        c.error("/scene/geometry/splint_gap_fill_mm",
                "the gap while filling must exceed the minimum gap " + fmt(gaps.min_mm) + " mm");
    if (gaps.drop_mm < gaps.fill_mm)
        c.error("/scene/geometry/splint_gap_drop_mm",
                "the gap while dropping must be at least the gap while filling " +
                    fmt(gaps.fill_mm) + " mm (the clamp opens for the drop)");
    double size_max_mm = 0.0;
    for (std::size_t i = 0; i < p.seeds.classes.size(); ++i) {
        const auto& s = p.seeds.classes[i];
        // The tuber enters the splint gap with its smallest size across it.
        if (gaps.fill_mm <= upper(s.thickness_mm))
            c.error("/scene/geometry/splint_gap_fill_mm",
                    "splint gap while filling " + fmt(gaps.fill_mm) +
                        " mm must exceed the tuber's largest smallest-size " +
                        fmt(upper(s.thickness_mm)) + " mm (mean + 2 sd of " + class_path(i) +
                        "): the tuber does not fit between splint and disc");
        if (gaps.min_mm >= lower(s.thickness_mm))
            c.error("/scene/geometry/splint_gap_min_mm",
                    "minimum splint gap " + fmt(gaps.min_mm) +
                        " mm must be below the tuber's smallest size " +
                        fmt(lower(s.thickness_mm)) + " mm (mean - 2 sd of " + class_path(i) +
                        "), or the clamp cannot grip it");
        size_max_mm = std::max(size_max_mm, s.length_mm.mean);
    }
    if (!v.ok || size_max_mm <= 0.0)
        return;
    const double radius_m = 0.5e-3 * g.disc_diameter_mm;
    const double distance_m =
        g.splint_distance_mm ? 1e-3 * *g.splint_distance_mm : 2.0 * k_pi * radius_m / g.clamps;
    if (distance_m <= 0.5e-3 * size_max_mm) {
        c.error("/scene/geometry/clamps", "splints " + fmt(1e3 * distance_m) +
                                              " mm apart leave no room for a " + fmt(size_max_mm) +
                                              " mm tuber (D/2 - d/4 must be positive)");
        return;
    }
    // Clearing (devices.md §4): an extra thrown off beyond the limit angle clears the guard top A
    // and falls back into the carrying channel, so the clearing no longer clears.
    {
        const double v0 = 2.0 * k_pi * v.meter_speed_rpm / 60.0 * radius_m;
        const double limit_deg = an::clearing_limit_angle_rad(v0, radius_m, 1e-3 * g.guard_top_x_mm,
                                                              1e-3 * g.guard_top_y_mm) *
                                 180.0 / k_pi;
        if (an::first_clearing_roller_deg(g) > limit_deg)
            c.warn("/scene/geometry/clearing_release_angle_deg: the first clearing roller at " +
                   fmt(an::first_clearing_roller_deg(g)) +
                   " deg exceeds the clearing limit angle " + fmt(limit_deg) + " deg at " +
                   fmt(v0) + " m/s (the thrown extra passes above the guard top A = (" +
                   fmt(g.guard_top_x_mm) + ", " + fmt(g.guard_top_y_mm) +
                   ") mm and falls back into the carrying channel): extras stay multiples");
        warn_clamp_behind(c, g, v.meter_speed_rpm, distance_m, size_max_mm);
    }
    const double vg = an::pickup_limit_speed_m_s(distance_m, 1e-3 * size_max_mm);
    check_limit(c, p.operating.point, v.meter_speed_rpm, vg * 60.0 / (2.0 * k_pi * radius_m),
                "the fill limit v_g = (D/2 - d/4) sqrt(3 g / d) =");
}

} // namespace

// Damage threshold: not published for the potato tuber; stated in every DEM result.
const DeviceHooks pickup_finger_hooks = {read, write, check_pickup_finger, 100.0};

} // namespace sowsim::scene::detail
