// The analytic model of the ginseng cell wheel (spec/devices.md §1): its per-cell fill, derived
// kinematics, semantic checks and what the level does not model or assumes (one set per device,
// declared in device_model.hpp). The formulas are documented at CellWheelFillModel; the closed
// forms the DEM builder and the scene layer share are in kinematics.cpp.
#include "device_model.hpp"

#include <algorithm>
#include <cmath>

namespace sowsim::analytic::device_model {
namespace {

class CellWheelFill final : public DeviceFill {
public:
    explicit CellWheelFill(const CellWheelParams& p);
    FillProbabilities at(const SeedSample& seed, double t_fill, double omega) const override;

private:
    const CellWheelParams& p_;
    double opening_m_ = 0.0;      // D_n
    double agitation_ = 1.0;      // hull factor x layer factor
    double pressure_ = 1.0;       // h / h_opt
    double brush_keep_ = 0.3;     // share of extras the brush leaves
    double cell_length_mm_ = 0.0; // A: room for a second seed
    double cell_width_mm_ = 0.0;  // B
    double cell_depth_mm_ = 0.0;  // C
};

CellWheelFill::CellWheelFill(const CellWheelParams& p) : p_(p) {
    const CellWheelGeometry& g = p.geometry;
    const CellWheelFillModel& f = p.fill;
    cells = g.cells_per_row;
    fill_angle_rad = f.fill_angle_deg * deg;
    drop_radius_m = 0.5e-3 * g.wheel_diameter_mm;
    const double slot =
        guide_slot_length_mm(g.cell_depth_mm, g.cell_width_mm, g.guide_slot_angle_deg * deg);
    opening_m_ = 1e-3 * g.opening_override_mm.value_or(g.cell_width_mm + slot);
    // Caps agitate only when the seed cannot slide over them (2h/d > tan phi).
    const bool hulls = g.hull_height_ratio > 0.0 &&
                       hull_friction_ok(g.hull_height_ratio, g.seed_wheel_friction_deg * deg);
    const double dxi = (g.hull_height_ratio - f.xi_optimum) / 0.1;
    const double agitation = hulls ? std::exp(-f.xi_sensitivity * dxi * dxi) : f.no_hull_factor;
    const double layer =
        janssen_ratio(p.operating.seed_layer_height_mm, f.layer_optimum_mm, f.janssen_length_mm);
    agitation_ = agitation * layer;
    pressure_ = layer;
    cell_length_mm_ = g.cell_length_mm;
    cell_width_mm_ = g.cell_width_mm;
    cell_depth_mm_ = g.cell_depth_mm;
    const double ratio = std::max(g.brush_speed_ratio, 1e-6);
    brush_keep_ = clamp01((1.0 - f.brush_removal_ref) *
                          std::pow(f.brush_ratio_ref / ratio, f.brush_exponent));
}

FillProbabilities CellWheelFill::at(const SeedSample& seed, double t_fill, double omega) const {
    const CellWheelParams& p = p_;
    FillProbabilities r;
    const CellWheelFillModel& f = p.fill;
    const double d0 = 0.5e-3 * (seed.width_mm + seed.thickness_mm);
    const double v_r = edge_drop_limit_speed_m_s(opening_m_, d0);
    const double lambda = f.entry_rate_1_s * t_fill *
                          speed_factor(omega * drop_radius_m, v_r, f.speed_exponent) * agitation_;
    r.p_empty = std::exp(-lambda);
    // The free room beside the seated seed, in units of the second seed's thickness.
    const double room_mm =
        std::max({cell_length_mm_ - seed.length_mm, cell_width_mm_ - seed.width_mm,
                  cell_depth_mm_ - seed.thickness_mm});
    const double lodge = clamp01(room_mm / std::max(seed.thickness_mm, 1e-6));
    r.p_extra = (1.0 - std::exp(-f.extra_rate_1_s * t_fill * pressure_ * lodge)) * brush_keep_;
    return r;
}

} // namespace

std::unique_ptr<const DeviceFill> make_fill(const CellWheelParams& p, const SeedPopulation&) {
    return std::make_unique<CellWheelFill>(p);
}

// Each device's own derived values, one overload per device (dispatched by visit_params).
void device_kinematics(KinematicsBuilder& b, const CellWheelParams& p) {
    const CellWheelGeometry& g = p.geometry;
    const OperatingValues ov = operating_values(p.operating.point, g.cells_per_row);
    b.operating(ov);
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
    b.flight(p.release, ov.planter_speed_m_s, omega * radius_m);
}

// Each device's own checks, one overload per device (dispatched by visit_params).
void check_device(Checker& c, const CellWheelParams& p, const DeviceScene&) {
    const std::string b = "/cell_wheel";
    const CellWheelGeometry& g = p.geometry;
    c.range(b + "/geometry/cells_per_row", g.cells_per_row, 1, 200);
    c.positive(b + "/geometry/wheel_diameter_mm", g.wheel_diameter_mm);
    c.positive(b + "/geometry/cell_width_mm", g.cell_width_mm);
    c.positive(b + "/geometry/cell_depth_mm", g.cell_depth_mm);
    c.range(b + "/geometry/guide_slot_angle_deg", g.guide_slot_angle_deg, 1.0, 90.0);
    if (g.opening_override_mm)
        c.positive(b + "/geometry/opening_override_mm", *g.opening_override_mm);
    c.range(b + "/geometry/hull_height_ratio", g.hull_height_ratio, 0.0, 0.5);
    c.positive(b + "/geometry/brush_speed_ratio", g.brush_speed_ratio);
    c.positive(b + "/operating/seed_layer_height_mm", p.operating.seed_layer_height_mm);
    c.positive(b + "/fill/fill_angle_deg", p.fill.fill_angle_deg);
    c.non_negative(b + "/fill/entry_rate_1_s", p.fill.entry_rate_1_s);
    c.non_negative(b + "/fill/extra_rate_1_s", p.fill.extra_rate_1_s);
    c.operating(b, p.operating.point, std::max(g.cells_per_row, 1));
    c.seeds(b, p.seeds);
    c.release(b, p.release);
}

bool boost_clear_of_fill(const CellWheelParams& p) {
    return fill_zone_clear_of_boost(p.fill_centre_pitches(), p.fill.fill_angle_deg, p.cells());
}

// Each device's own entries, one overload per device (dispatched by visit_params); d is the
// device's published defaults.
void device_not_modelled(NotModelledList& l, const CellWheelParams& p, const DeviceScene&) {
    const CellWheelParams& d = published_defaults().cell_wheel;
    const CellWheelGeometry& g = p.geometry;
    const CellWheelGeometry& dg = d.geometry;
    l.add("/scene/geometry/rows",
          "one row is simulated: rows side by side do not interact in the analytic level",
          g.rows != dg.rows);
    l.add("/scene/geometry/hull_base_diameter_mm",
          "the fill model uses the height ratio xi = h/d only (agitation, the cap friction rule "
          "2h/d > tan phi); d itself only sets the reported hull_sphere_radius_mm",
          differs(g.hull_base_diameter_mm, dg.hull_base_diameter_mm));
    l.add("/scene/geometry/hull_distance_mm",
          "the study gives no closed form for the hulls' distance L_s from the cell: it is not "
          "in the fill model",
          differs(g.hull_distance_mm, dg.hull_distance_mm));
    l.add("/scene/geometry/brush_diameter_mm",
          "the brush acts through its surface-speed ratio only",
          differs(g.brush_diameter_mm, dg.brush_diameter_mm));
    if (g.opening_override_mm)
        l.add("/scene/geometry/guide_slot_angle_deg",
              "the opening D_n is opening_override_mm (the study's 8.1 mm), not B + A1, so the "
              "slot reaches only the reported slot length and storage depth; set "
              "opening_override_mm to null to derive D_n from the slot",
              differs(g.guide_slot_angle_deg, dg.guide_slot_angle_deg));
    seed_mass_not_modelled(l, p.seeds, d.seeds);
}

void device_assumptions(Assumptions& a, const CellWheelParams& p, const DeviceScene&) {
    const CellWheelFillModel& f = p.fill;
    a.add("/scene/fill/fill_angle_deg", f.fill_angle_deg,
          "not printed: our reading of the hopper opening");
    a.add("/scene/fill/entry_rate_1_s", f.entry_rate_1_s,
          "calibrated to the study's calibration point (29.75 r/min, xi 0.43, layer 53.92 mm)");
    a.add("/scene/fill/speed_exponent", f.speed_exponent,
          "our reading: how sharply entry fails toward the edge-drop limit speed");
    a.add("/scene/fill/xi_sensitivity", f.xi_sensitivity, "not printed");
    a.add("/scene/fill/no_hull_factor", f.no_hull_factor, "not printed");
    a.add("/scene/fill/janssen_length_mm", f.janssen_length_mm,
          "hopper width 60 mm (not printed) / (4 tan 24.6 deg (1 - sin 30.05 deg))");
    a.add("/scene/fill/extra_rate_1_s", f.extra_rate_1_s,
          "calibrated to the study's calibration point (multiple 2.97 %)");
    a.add("/scene/fill/brush_removal_ref", f.brush_removal_ref, "not printed");
    a.add("/scene/fill/brush_exponent", f.brush_exponent, "our reading");
    a.text("seed size spread", "printed maximum = mean + 2 sd; mass sd 10 % of the mean",
           "the study prints mean and maximum only");
    a.release(p.release, "our reading: the ejector throws the seed at about the rim speed");
}

} // namespace sowsim::analytic::device_model
