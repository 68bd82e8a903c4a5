// The cell wheel (devices.md §1): its scene parts and its semantic checks.
#include "device_hooks.hpp"

#include "sowsim/analytic/kinematics.hpp"

#include <algorithm>
#include <cmath>

namespace sowsim::scene::detail {
namespace {

void check_cell_wheel(const CheckContext& c) {
    const auto& p = c.spec.scene.analytic.cell_wheel;
    const auto& g = p.geometry;
    const auto v = resolve(c, p.operating.point, g.cells_per_row);

    if (g.guide_slot_angle_deg <= g.seed_wheel_friction_deg)
        c.error("/scene/geometry/guide_slot_angle_deg",
                "guide slot angle " + fmt(g.guide_slot_angle_deg) +
                    " deg must exceed the seed-wheel friction angle " +
                    fmt(g.seed_wheel_friction_deg) + " deg, or seeds do not slide into the cell");
    const double pitch_mm = k_pi * g.wheel_diameter_mm / g.cells_per_row;
    if (pitch_mm <= g.cell_width_mm)
        c.error("/scene/geometry/cells_per_row",
                std::to_string(g.cells_per_row) + " cells of width " + fmt(g.cell_width_mm) +
                    " mm do not fit on a " + fmt(g.wheel_diameter_mm) + " mm wheel");
    else if (pitch_mm - g.cell_width_mm < 7.5)
        c.warn("cells are " + fmt(pitch_mm - g.cell_width_mm) +
               " mm apart, less than the 7.5 mm of the design study");
    if (g.hull_height_ratio > 0.0 &&
        !an::hull_friction_ok(g.hull_height_ratio, rad(g.seed_wheel_friction_deg)))
        c.warn("convex hulls with xi = " + fmt(g.hull_height_ratio) +
               " do not satisfy 2h/d > tan(friction angle) and barely agitate the seed");

    // Storage depth B1 > 2C/3 (devices.md §1): a shallower store lets the brush lift the seed
    // out again. The study's own design breaks it (B1 = 2.2 by the formula, 2.4 printed, against
    // 2C/3 = 2.53) and passed its bench test, so the published cell is not flagged (kinematics
    // reports storage_depth_ok for every scene); a cell the job changed is warned about with the
    // figures, never refused.
    const an::CellWheelGeometry published;
    if (g.cell_depth_mm != published.cell_depth_mm || g.cell_width_mm != published.cell_width_mm ||
        g.guide_slot_angle_deg != published.guide_slot_angle_deg) {
        const double slot =
            an::guide_slot_length_mm(g.cell_depth_mm, g.cell_width_mm, rad(g.guide_slot_angle_deg));
        const double b1 = an::storage_depth_mm(g.cell_depth_mm, slot, rad(g.guide_slot_angle_deg));
        if (!an::storage_depth_ok(b1, g.cell_depth_mm))
            c.warn("/scene/geometry/guide_slot_angle_deg: storage depth B1 = C - A1 tan(theta) = " +
                   fmt(b1) + " mm does not exceed 2C/3 = " + fmt(2.0 * g.cell_depth_mm / 3.0) +
                   " mm (design rule B1 > 2C/3; cell_depth_mm " + fmt(g.cell_depth_mm) +
                   ", guide_slot_angle_deg " + fmt(g.guide_slot_angle_deg) +
                   "): the brush may lift seeds out of the cell");
    }
    double d0_max_mm = 0.0;
    for (std::size_t i = 0; i < p.seeds.classes.size(); ++i) {
        const auto& s = p.seeds.classes[i];
        const std::string cls = class_path(i);
        // Design rules L_max < A, W_max < B, H_max < C (devices.md §1): a smaller cell cannot hold
        // the seed.
        if (g.cell_length_mm <= upper(s.length_mm))
            c.error("/scene/geometry/cell_length_mm",
                    "cell length A = " + fmt(g.cell_length_mm) +
                        " mm must exceed the seed's largest length L_max = " +
                        fmt(upper(s.length_mm)) + " mm (mean + 2 sd of " + cls + ")");
        if (g.cell_width_mm <= upper(s.width_mm))
            c.error("/scene/geometry/cell_width_mm",
                    "cell width B = " + fmt(g.cell_width_mm) +
                        " mm must exceed the seed's largest width W_max = " +
                        fmt(upper(s.width_mm)) + " mm (mean + 2 sd of " + cls + ")");
        if (g.cell_depth_mm <= upper(s.thickness_mm))
            c.error("/scene/geometry/cell_depth_mm",
                    "cell depth C = " + fmt(g.cell_depth_mm) +
                        " mm must exceed the seed's largest thickness H_max = " +
                        fmt(upper(s.thickness_mm)) + " mm (mean + 2 sd of " + cls + ")");
        // Upper design rules keep a second seed out; breaking them only makes multiples likelier.
        if (g.cell_length_mm >= s.length_mm.mean + lower(s.thickness_mm))
            c.warn("cell length A breaks the design rule A < L + H_min: multiples become likelier");
        d0_max_mm = std::max(d0_max_mm, 0.5 * (s.width_mm.mean + s.thickness_mm.mean));
    }
    if (!v.ok || d0_max_mm <= 0.0)
        return;
    const double opening_mm =
        g.opening_override_mm
            ? *g.opening_override_mm
            : g.cell_width_mm +
                  std::max(0.0, an::guide_slot_length_mm(g.cell_depth_mm, g.cell_width_mm,
                                                         rad(g.guide_slot_angle_deg)));
    const double limit =
        an::edge_drop_limit_rpm(0.5e-3 * g.wheel_diameter_mm, 1e-3 * opening_mm, 1e-3 * d0_max_mm);
    check_limit(c, p.operating.point, v.meter_speed_rpm, limit,
                "the edge-drop fill limit n <= 30/(pi R) (D_n - d0/2) sqrt(g/d0) =");
}

} // namespace

// Damage threshold: not published for the ginseng seed; stated in every DEM result.
const DeviceHooks cell_wheel_hooks = {read_common_device<&an::DeviceScene::cell_wheel>,
                                      write_common_device<&an::DeviceScene::cell_wheel>,
                                      check_cell_wheel, 10.0};

} // namespace sowsim::scene::detail
