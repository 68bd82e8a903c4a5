// The finger spoon (devices.md §2): its scene parts and its semantic checks.
#include "device_hooks.hpp"

#include "sowsim/analytic/kinematics.hpp"

#include <algorithm>
#include <cmath>

namespace sowsim::scene::detail {
namespace {

void read(const json& s, Scene& scene, std::vector<FieldError>& errors) {
    read_common_parts(s, scene.analytic.finger_spoon, errors);
    read_part(s, "clamping", scene.analytic.finger_spoon.clamping);
}

void write(json& s, const Scene& scene) {
    write_common_parts(s, scene.analytic.finger_spoon);
    s["clamping"] = write_part(scene.analytic.finger_spoon.clamping);
}

void check_finger_spoon(const CheckContext& c) {
    const auto& p = c.spec.scene.analytic.finger_spoon;
    const auto& g = p.geometry;
    const auto v = resolve(c, p.operating.point, g.spoons);
    const double zones =
        g.filling_zone_deg + g.clearing_zone_deg + g.guiding_zone_deg + g.dropping_zone_deg;
    if (std::abs(zones - 360.0) > 1e-6)
        c.warn("the four zones add up to " + fmt(zones) + " deg, not 360");
    if (p.clamping.omega_min_rad_s > p.clamping.omega_max_rad_s)
        c.error("/scene/clamping/omega_min_rad_s", "must not exceed omega_max_rad_s");

    double mass_max_kg = 0.0;
    std::string loose, deep; // classes that break the upper design rules (warnings)
    for (std::size_t i = 0; i < p.seeds.classes.size(); ++i) {
        const auto& s = p.seeds.classes[i];
        const auto check =
            an::spoon_design_check(g.clamping_depth_mm, g.clamping_width_mm, rad(g.spoon_tilt_deg),
                                   s.length_mm.mean, s.width_mm.mean, s.thickness_mm.mean);
        // W >= 1.2 t (devices.md §2): a narrower clamp cannot take the seed.
        if (g.clamping_width_mm < check.width_min_mm)
            c.error("/scene/geometry/clamping_width_mm",
                    "clamping width W = " + fmt(g.clamping_width_mm) +
                        " mm is below 1.2 x the seed thickness = " + fmt(check.width_min_mm) +
                        " mm (" + class_path(i) + "): the spoon cannot clamp the seed");
        else if (g.clamping_width_mm > check.width_max_mm)
            loose += (loose.empty() ? "" : ", ") + class_path(i);
        if (g.clamping_depth_mm < check.depth_min_mm)
            c.error("/scene/geometry/clamping_depth_mm",
                    "clamping depth L = " + fmt(g.clamping_depth_mm) +
                        " mm is below l sin(alpha) = " + fmt(check.depth_min_mm) + " mm (" +
                        class_path(i) + "): the spoon cannot hold the seed");
        else if (g.clamping_depth_mm > check.depth_max_mm)
            deep += (deep.empty() ? "" : ", ") + class_path(i);
        mass_max_kg = std::max(mass_max_kg, 1e-3 * s.mass_g.mean);
    }
    if (!loose.empty())
        c.warn("clamping width W exceeds 1.5 x the seed width (" + loose +
               "): the seed sits loosely");
    if (!deep.empty())
        c.warn("clamping depth L exceeds 1.2 x the seed length (" + deep +
               "): a second seed fits more often");
    if (!v.ok || mass_max_kg <= 0.0)
        return;
    // The heaviest seed leaves the clamp first: the limit is the omega at which the tilt alpha
    // stops being self-locking (bisection; the load grows monotonically with omega).
    const double r_m = 1e-3 * g.rotation_radius_mm;
    const double alpha = rad(g.spoon_tilt_deg);
    auto stable = [&](double omega) {
        return an::clamping_stable(alpha, omega, r_m, mass_max_kg, p.clamping);
    };
    double lo = 1e-3, hi = 200.0;
    if (!stable(lo)) {
        c.error("/scene/geometry/spoon_tilt_deg",
                "spoon tilt " + fmt(g.spoon_tilt_deg) +
                    " deg does not clamp the seed at any speed (wedge force balance)");
        return;
    }
    if (stable(hi))
        return;
    for (int it = 0; it < 60; ++it) {
        const double mid = 0.5 * (lo + hi);
        (stable(mid) ? lo : hi) = mid;
    }
    check_limit(c, p.operating.point, v.meter_speed_rpm, lo * 30.0 / k_pi,
                "the clamping limit (spoon tilt " + fmt(g.spoon_tilt_deg) + " deg) of");
}

} // namespace

// Damage threshold: not published for the maize kernel; stated in every DEM result.
const DeviceHooks finger_spoon_hooks = {read, write, check_finger_spoon, 50.0};

} // namespace sowsim::scene::detail
