// The analytic model of the no-till maize horizontal disc (spec/devices.md §3; its compensation
// is device-generic, simulate.cpp): its per-cell fill, derived kinematics, semantic checks and
// what the level does not model or assumes (one set per device, declared in device_model.hpp).
// The formulas are documented at HorizontalDiscFillModel.
#include "device_model.hpp"

#include <algorithm>
#include <cmath>

namespace sowsim::analytic::device_model {
namespace {

class HorizontalDiscFill final : public DeviceFill {
public:
    explicit HorizontalDiscFill(const HorizontalDiscParams& p);
    FillProbabilities at(const SeedSample& seed, double t_fill, double omega) const override;

private:
    const HorizontalDiscParams& p_;
    double opening_m_ = 0.0;      // cell length: D_n of the edge-drop limit
    double cell_length_mm_ = 0.0; // room for a second seed
};

HorizontalDiscFill::HorizontalDiscFill(const HorizontalDiscParams& p) : p_(p) {
    cells = p.geometry.cells;
    fill_angle_rad = p.geometry.fill_zone_deg * deg;
    drop_radius_m = 1e-3 * p.geometry.cell_radius_mm;
    opening_m_ = 1e-3 * p.geometry.cell_length_mm;
    cell_length_mm_ = p.geometry.cell_length_mm;
}

FillProbabilities HorizontalDiscFill::at(const SeedSample& seed, double t_fill,
                                         double omega) const {
    const HorizontalDiscParams& p = p_;
    FillProbabilities r;
    const HorizontalDiscFillModel& f = p.fill;
    const double d0 = 0.5e-3 * (seed.width_mm + seed.thickness_mm);
    const double v_r = edge_drop_limit_speed_m_s(opening_m_, d0);
    const double t_entry = std::sqrt(d0 / gravity_m_s2);
    const double lambda = f.entry_efficiency * (t_fill / t_entry) *
                          speed_factor(omega * drop_radius_m, v_r, f.speed_exponent);
    r.p_empty = std::exp(-lambda);
    const double lodge =
        clamp01((cell_length_mm_ - seed.length_mm) / std::max(seed.thickness_mm, 1e-6));
    r.p_extra = 1.0 - std::exp(-f.extra_entry_share * lambda * lodge);
    return r;
}

} // namespace

std::unique_ptr<const DeviceFill> make_fill(const HorizontalDiscParams& p) {
    return std::make_unique<HorizontalDiscFill>(p);
}

void device_kinematics(KinematicsBuilder& b, const HorizontalDiscParams& p) {
    const HorizontalDiscGeometry& g = p.geometry;
    const OperatingValues ov = operating_values(p.operating.point, g.cells);
    b.operating(ov);
    const double omega = 2.0 * pi * ov.meter_speed_rpm / 60.0;
    const double radius_m = 1e-3 * g.cell_radius_mm;
    const MeanSizes s = mean_sizes(p.seeds);
    const double d0 = 0.5e-3 * (s.width_mm + s.thickness_mm);
    b.add("boost_speed_2_rpm", 2.0 * ov.meter_speed_rpm);
    b.add("boost_speed_3_rpm", 3.0 * ov.meter_speed_rpm);
    b.add("fill_time_s", fill_time_s(g.fill_zone_deg * deg, omega));
    b.add("rim_speed_m_s", omega * radius_m);
    b.add("limit_rim_speed_m_s", edge_drop_limit_speed_m_s(1e-3 * g.cell_length_mm, d0));
    b.flight(p.release, ov.planter_speed_m_s, omega * radius_m);
}

void check_device(Checker& c, const HorizontalDiscParams& p, const DeviceScene& scene) {
    const std::string b = "/horizontal_disc";
    c.range(b + "/geometry/cells", p.geometry.cells, 1, 200);
    c.positive(b + "/geometry/cell_radius_mm", p.geometry.cell_radius_mm);
    c.positive(b + "/geometry/cell_length_mm", p.geometry.cell_length_mm);
    c.range(b + "/geometry/fill_zone_deg", p.geometry.fill_zone_deg, 1.0, 300.0);
    if (scene.compensation.mode == CompensationMode::self &&
        !fill_zone_clear_of_boost(p.geometry.fill_zone_centre_pitches, p.geometry.fill_zone_deg,
                                  p.geometry.cells))
        c.fail(b + "/geometry/fill_zone_centre_pitches",
               "the fill zone must end at least 3 pitches before the outlet for "
               "self-compensation");
    c.operating(b, p.operating.point, std::max(p.geometry.cells, 1));
    c.seeds(b, p.seeds);
    c.release(b, p.release);
}

bool boost_clear_of_fill(const HorizontalDiscParams&) {
    return true; // checked with its geometry (check_device), where the path names the field
}

void device_not_modelled(NotModelledList& l, const HorizontalDiscParams& p,
                         const DeviceScene& scene) {
    const HorizontalDiscParams& d = published_defaults().horizontal_disc;
    const HorizontalDiscGeometry& g = p.geometry;
    if (scene.compensation.mode != CompensationMode::self)
        l.add("/scene/geometry/fill_zone_centre_pitches",
              "where the fill zone lies matters only while the meter speed changes "
              "(self-compensation); at a steady speed every cell fills alike",
              differs(g.fill_zone_centre_pitches, d.geometry.fill_zone_centre_pitches));
    seed_mass_not_modelled(l, p.seeds, d.seeds);
}

void device_assumptions(Assumptions& a, const HorizontalDiscParams& p, const DeviceScene& scene) {
    const HorizontalDiscGeometry& g = p.geometry;
    const HorizontalDiscFillModel& f = p.fill;
    a.add("/scene/geometry/cell_radius_mm", g.cell_radius_mm, "not printed: a common maize disc");
    a.add("/scene/geometry/cell_length_mm", g.cell_length_mm,
          "not printed: holds the largest seeds (mean + 2 sd) with a little play");
    a.add("/scene/geometry/fill_zone_deg", g.fill_zone_deg,
          "not printed: the arc under the seed mass");
    // Where the zone lies sets which cells cross it under a boost (at a steady speed it is
    // listed as not modelled instead).
    if (scene.compensation.mode == CompensationMode::self)
        a.add("/scene/geometry/fill_zone_centre_pitches", g.fill_zone_centre_pitches,
              "not printed: the seed mass half a turn upstream of the outlet");
    a.add("/scene/fill/entry_efficiency", f.entry_efficiency,
          "not printed: seed layer packing 0.6 x one orientation in three that fits the cell");
    a.add("/scene/fill/speed_exponent", f.speed_exponent, "our reading");
    a.add("/scene/fill/extra_entry_share", f.extra_entry_share,
          "not printed: the first seed covers most of the opening");
    a.text("Dan Yu 508 sizes", "11.5 x 8.5 x 5.0 mm, sd 0.8 mm",
           "only the 1000-seed mass is printed; sizes of the generic dent maize row");
    a.add("/scene/release/drop_height_m", p.release.drop_height_m,
          "not printed: the no-till unit's seed tube");
    a.add("/scene/release/release_angle_deg", p.release.release_angle_deg, "not printed");
    a.release(p.release, "our reading: the seed leaves at the cell speed");
}

} // namespace sowsim::analytic::device_model
