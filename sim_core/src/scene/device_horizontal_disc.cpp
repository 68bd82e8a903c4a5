// The horizontal disc (devices.md §3): its scene parts and its semantic checks.
#include "device_hooks.hpp"

#include "sowsim/analytic/kinematics.hpp"

#include <algorithm>
#include <cmath>

namespace sowsim::scene::detail {
namespace {

void check_horizontal_disc(const CheckContext& c) {
    const auto& p = c.spec.scene.analytic.horizontal_disc;
    const auto& g = p.geometry;
    const auto v = resolve(c, p.operating.point, g.cells);
    double d0_max_mm = 0.0;
    for (std::size_t i = 0; i < p.seeds.classes.size(); ++i) {
        const auto& s = p.seeds.classes[i];
        // The disc's cells are not printed in the study (no design rule either), so only a cell
        // shorter than the mean seed is refused; the fill model degrades for the larger seeds.
        if (g.cell_length_mm <= s.length_mm.mean)
            c.error("/scene/geometry/cell_length_mm",
                    "cell length " + fmt(g.cell_length_mm) +
                        " mm must exceed the seed's mean length " + fmt(s.length_mm.mean) +
                        " mm (" + class_path(i) + ")");
        else if (g.cell_length_mm <= upper(s.length_mm))
            c.warn("cells of " + fmt(g.cell_length_mm) +
                   " mm are shorter than the largest seeds (" + fmt(upper(s.length_mm)) +
                   " mm, mean + 2 sd of " + class_path(i) + ")");
        d0_max_mm = std::max(d0_max_mm, 0.5 * (s.width_mm.mean + s.thickness_mm.mean));
    }
    if (!v.ok || d0_max_mm <= 0.0)
        return;
    // The disc's cell geometry is not printed in the study, so its edge-drop limit is no published
    // limit: warn, never refuse (the study's own 15 cm / 7 km/h point lies above it).
    const double limit =
        an::edge_drop_limit_rpm(1e-3 * g.cell_radius_mm, 1e-3 * g.cell_length_mm, 1e-3 * d0_max_mm);
    if (v.meter_speed_rpm > limit * (1.0 + k_limit_tolerance))
        c.warn("disc speed " + fmt(v.meter_speed_rpm, 4) + " r/min is above the edge-drop limit " +
               fmt(limit, 4) + " r/min of the assumed cell geometry: expect misses");
    const auto& comp = c.spec.scene.analytic.compensation;
    if (comp.mode == an::CompensationMode::self &&
        v.meter_speed_rpm * (1 + comp.self.max_cells_per_boost) > limit)
        c.warn("the boost speed n_b = " + std::to_string(1 + comp.self.max_cells_per_boost) +
               " n exceeds the edge-drop limit: reseeding cells fill worse");
}

} // namespace

// Damage threshold: not published for the maize kernel; stated in every DEM result.
const DeviceHooks horizontal_disc_hooks = {read_common_device<&an::DeviceScene::horizontal_disc>,
                                           write_common_device<&an::DeviceScene::horizontal_disc>,
                                           check_horizontal_disc, 50.0};

} // namespace sowsim::scene::detail
