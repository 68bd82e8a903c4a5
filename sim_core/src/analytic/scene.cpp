#include "sowsim/analytic/scene.hpp"

#include "sowsim/analytic/kinematics.hpp"

#include <algorithm>
#include <cmath>
#include <string>

namespace sowsim::analytic {

DeviceScene default_scene(Device device) {
    DeviceScene s;
    s.device = device;
    return s;
}

namespace {

// Self-compensation decides a boost from cells up to two pitches behind the outlet; the model needs
// those cells to have left the fill zone (ended at least 3 pitches before the outlet).
bool fill_zone_clear_of_boost(double centre_pitches, double zone_deg, int cells) {
    const double pitch_deg = 360.0 / std::max(cells, 1);
    return centre_pitches - 0.5 * zone_deg / pitch_deg >= 3.0 - 1e-9;
}

class Checker {
public:
    explicit Checker(std::vector<FieldError>& out) : out_(out) {}
    void positive(const std::string& path, double v) {
        if (!(v > 0.0) || !std::isfinite(v))
            out_.push_back({path, "must be a positive number"});
    }
    void non_negative(const std::string& path, double v) {
        if (!(v >= 0.0) || !std::isfinite(v))
            out_.push_back({path, "must not be negative"});
    }
    void range(const std::string& path, double v, double lo, double hi) {
        if (!(v >= lo && v <= hi)) {
            out_.push_back({path, "must be within " + fmt(lo) + " .. " + fmt(hi)});
        }
    }
    static std::string fmt(double v) {
        std::string s = std::to_string(v);
        while (s.size() > 1 && s.back() == '0')
            s.pop_back();
        if (!s.empty() && s.back() == '.')
            s.pop_back();
        return s;
    }
    void fail(const std::string& path, std::string message) {
        out_.push_back({path, std::move(message)});
    }

    void operating(const std::string& base, const OperatingPoint& op, int cells) {
        const OperatingValues ov = operating_values(op, cells);
        if (!ov.ok)
            fail(base + "/operating/point", ov.message);
    }
    void seeds(const std::string& base, const SeedPopulation& p) {
        if (p.classes.empty()) {
            fail(base + "/seeds/classes", "at least one seed class is needed");
            return;
        }
        double total = 0.0;
        for (std::size_t i = 0; i < p.classes.size(); ++i) {
            const std::string c = base + "/seeds/classes/" + std::to_string(i);
            const SeedClass& k = p.classes[i];
            non_negative(c + "/weight", k.weight);
            total += k.weight;
            positive(c + "/length_mm/mean", k.length_mm.mean);
            positive(c + "/width_mm/mean", k.width_mm.mean);
            positive(c + "/thickness_mm/mean", k.thickness_mm.mean);
            positive(c + "/mass_g/mean", k.mass_g.mean);
            non_negative(c + "/length_mm/sd", k.length_mm.sd);
            non_negative(c + "/width_mm/sd", k.width_mm.sd);
            non_negative(c + "/thickness_mm/sd", k.thickness_mm.sd);
            non_negative(c + "/mass_g/sd", k.mass_g.sd);
        }
        if (!(total > 0.0))
            fail(base + "/seeds/classes", "the class weights must not all be zero");
        if (p.classes.size() > 8)
            fail(base + "/seeds/classes", "at most 8 seed classes");
    }
    void release(const std::string& base, const ReleaseParams& r) {
        non_negative(base + "/release/drop_height_m", r.drop_height_m);
        range(base + "/release/release_angle_deg", r.release_angle_deg, -90.0, 90.0);
        if (r.release_speed_m_s)
            non_negative(base + "/release/release_speed_m_s", *r.release_speed_m_s);
        non_negative(base + "/release/release_speed_factor", r.release_speed_factor);
        non_negative(base + "/release/release_jitter_s", r.release_jitter_s);
        non_negative(base + "/release/landing_jitter_m", r.landing_jitter_m);
        non_negative(base + "/release/multiple_separation_sd_s", r.multiple_separation_sd_s);
    }

private:
    std::vector<FieldError>& out_;
};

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

void check_device(Checker& c, const FingerSpoonParams& p, const DeviceScene&) {
    const std::string b = "/finger_spoon";
    c.range(b + "/geometry/spoons", p.geometry.spoons, 1, 200);
    c.positive(b + "/geometry/rotation_radius_mm", p.geometry.rotation_radius_mm);
    c.positive(b + "/geometry/filling_zone_deg", p.geometry.filling_zone_deg);
    c.positive(b + "/geometry/clamping_depth_mm", p.geometry.clamping_depth_mm);
    c.range(b + "/geometry/spoon_tilt_deg", p.geometry.spoon_tilt_deg, 0.0, 90.0);
    c.non_negative(b + "/operating/arc_arm_adjustment_mm", p.operating.arc_arm_adjustment_mm);
    {
        // The opening comes from the groove: one that never opens in the filling zone would
        // report every spoon empty as a result.
        const double shift = p.fill.gap_per_adjust * (p.operating.arc_arm_adjustment_mm - 12.0);
        if (!(mean_filling_opening_mm(p.geometry, shift) > 0.0))
            c.fail(b + "/geometry/cam_segments",
                   "the cam groove (with the arc arm at " +
                       Checker::fmt(p.operating.arc_arm_adjustment_mm) +
                       " mm) leaves the spoon closed over the whole filling zone");
    }
    c.non_negative(b + "/clamping/finger_mass_kg", p.clamping.finger_mass_kg);
    c.positive(b + "/fill/softness_mm", p.fill.softness_mm);
    c.positive(b + "/fill/gap_gain", p.fill.gap_gain);
    c.range(b + "/fill/unstable_loss", p.fill.unstable_loss, 0.0, 1.0);
    c.non_negative(b + "/clamping/spring_force_n", p.clamping.spring_force_n);
    c.non_negative(b + "/clamping/friction_coefficient", p.clamping.friction_coefficient);
    c.operating(b, p.operating.point, std::max(p.geometry.spoons, 1));
    c.seeds(b, p.seeds);
    c.release(b, p.release);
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

// Self-compensation's boost cells must have left the fill zone; the devices other than the disc
// fill half a turn before the drop point.
bool boost_clear_of_fill(const CellWheelParams& p) {
    return fill_zone_clear_of_boost(p.fill_centre_pitches(), p.fill.fill_angle_deg, p.cells());
}
bool boost_clear_of_fill(const FingerSpoonParams& p) {
    return fill_zone_clear_of_boost(p.fill_centre_pitches(), p.geometry.filling_zone_deg,
                                    p.cells());
}
bool boost_clear_of_fill(const PickupFingerParams& p) {
    return fill_zone_clear_of_boost(p.fill_centre_pitches(), p.fill.fill_angle_deg, p.cells());
}
bool boost_clear_of_fill(const HorizontalDiscParams&) {
    return true; // checked with its geometry (check_device), where the path names the field
}

} // namespace

std::vector<FieldError> check_scene(const DeviceScene& scene) {
    std::vector<FieldError> errors;
    Checker c(errors);
    visit_params(scene, [&](const auto& p) { check_device(c, p, scene); });
    const CompensationParams& k = scene.compensation;
    const std::string cb = "/compensation";
    if (k.mode == CompensationMode::self) {
        const bool clear =
            visit_params(scene, [](const auto& p) { return boost_clear_of_fill(p); });
        if (!clear)
            c.fail(cb + "/mode", "self-compensation needs the fill zone to end 3 pitches before "
                                 "the drop point (too few cells)");
    }
    if (k.mode == CompensationMode::self) {
        c.range(cb + "/self/sensor_position_pitches", k.self.sensor_position_pitches, 0, 8);
        c.range(cb + "/self/max_cells_per_boost", k.self.max_cells_per_boost, 1, 4);
        c.positive(cb + "/self/motor_acceleration_rad_s2", k.self.motor_acceleration_rad_s2);
        c.non_negative(cb + "/self/response_latency_s", k.self.response_latency_s);
        c.non_negative(cb + "/self/response_latency_jitter_s", k.self.response_latency_jitter_s);
        c.non_negative(cb + "/self/outlet_timeout_intervals", k.self.outlet_timeout_intervals);
        c.non_negative(cb + "/self/boost_landing_scatter_m", k.self.boost_landing_scatter_m);
        c.range(cb + "/self/detection_probability", k.self.detection_probability, 0.0, 1.0);
    } else if (k.mode == CompensationMode::auxiliary) {
        const AuxiliaryCompensationParams& a = k.auxiliary;
        c.non_negative(cb + "/auxiliary/response_time_min_s", a.response_time_min_s);
        if (!(a.response_time_max_s >= a.response_time_min_s))
            c.fail(cb + "/auxiliary/response_time_max_s", "must not be below response_time_min_s");
        c.positive(cb + "/auxiliary/release_speed_min_m_s", a.release_speed_min_m_s);
        if (!(a.release_speed_max_m_s >= a.release_speed_min_m_s))
            c.fail(cb + "/auxiliary/release_speed_max_m_s",
                   "must not be below release_speed_min_m_s");
        c.non_negative(cb + "/auxiliary/release_speed_m_s", a.release_speed_m_s);
        c.range(cb + "/auxiliary/release_angle_deg", a.release_angle_deg, -90.0, 90.0);
        c.non_negative(cb + "/auxiliary/response_jitter_s", a.response_jitter_s);
        c.non_negative(cb + "/auxiliary/landing_jitter_m", a.landing_jitter_m);
        c.range(cb + "/auxiliary/empty_probability", a.empty_probability, 0.0, 1.0);
        c.range(cb + "/auxiliary/double_probability", a.double_probability, 0.0, 1.0);
        c.range(cb + "/auxiliary/detection_probability", a.detection_probability, 0.0, 1.0);
        c.non_negative(cb + "/auxiliary/detection_delay_intervals", a.detection_delay_intervals);
    }
    c.range(cb + "/induced_misses", k.induced_misses, 0, 10000);
    if (k.induced_misses > 0) {
        if (k.block_run_length < 1)
            c.fail(cb + "/block_run_length", "must be at least 1");
        if (k.block_every_cells < k.block_run_length + 1)
            c.fail(cb + "/block_every_cells",
                   "must exceed block_run_length (blocked runs must not merge)");
        if (k.block_first_cell < 1)
            c.fail(cb + "/block_first_cell", "must be at least 1");
    }
    c.range("/sample/spacings_per_replicate", scene.sample.spacings_per_replicate, 2, 100000);
    c.positive("/sample/section_length_m", scene.sample.section_length_m);
    return errors;
}

} // namespace sowsim::analytic
