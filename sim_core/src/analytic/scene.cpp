#include "sowsim/analytic/scene.hpp"

#include "device_model.hpp"

#include <algorithm>
#include <cmath>
#include <string>

namespace sowsim::analytic {

DeviceScene default_scene(Device device) {
    DeviceScene s;
    s.device = device;
    return s;
}

namespace device_model {

bool fill_zone_clear_of_boost(double centre_pitches, double zone_deg, int cells) {
    const double pitch_deg = 360.0 / std::max(cells, 1);
    return centre_pitches - 0.5 * zone_deg / pitch_deg >= 3.0 - 1e-9;
}

void Checker::positive(const std::string& path, double v) {
    if (!(v > 0.0) || !std::isfinite(v))
        out_.push_back({path, "must be a positive number"});
}
void Checker::non_negative(const std::string& path, double v) {
    if (!(v >= 0.0) || !std::isfinite(v))
        out_.push_back({path, "must not be negative"});
}
void Checker::range(const std::string& path, double v, double lo, double hi) {
    if (!(v >= lo && v <= hi)) {
        out_.push_back({path, "must be within " + fmt(lo) + " .. " + fmt(hi)});
    }
}
std::string Checker::fmt(double v) {
    std::string s = std::to_string(v);
    while (s.size() > 1 && s.back() == '0')
        s.pop_back();
    if (!s.empty() && s.back() == '.')
        s.pop_back();
    return s;
}
void Checker::fail(const std::string& path, std::string message) {
    out_.push_back({path, std::move(message)});
}

void Checker::operating(const std::string& base, const OperatingPoint& op, int cells) {
    const OperatingValues ov = operating_values(op, cells);
    if (!ov.ok)
        fail(base + "/operating/point", ov.message);
}
void Checker::seeds(const std::string& base, const SeedPopulation& p) {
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
void Checker::release(const std::string& base, const ReleaseParams& r) {
    non_negative(base + "/release/drop_height_m", r.drop_height_m);
    range(base + "/release/release_angle_deg", r.release_angle_deg, -90.0, 90.0);
    if (r.release_speed_m_s)
        non_negative(base + "/release/release_speed_m_s", *r.release_speed_m_s);
    non_negative(base + "/release/release_speed_factor", r.release_speed_factor);
    non_negative(base + "/release/release_jitter_s", r.release_jitter_s);
    non_negative(base + "/release/landing_jitter_m", r.landing_jitter_m);
    non_negative(base + "/release/multiple_separation_sd_s", r.multiple_separation_sd_s);
}

} // namespace device_model

std::vector<FieldError> check_scene(const DeviceScene& scene) {
    std::vector<FieldError> errors;
    device_model::Checker c(errors);
    visit_params(scene, [&](const auto& p) { device_model::check_device(c, p, scene); });
    const CompensationParams& k = scene.compensation;
    const std::string cb = "/compensation";
    if (k.mode == CompensationMode::self) {
        const bool clear =
            visit_params(scene, [](const auto& p) { return device_model::boost_clear_of_fill(p); });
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
