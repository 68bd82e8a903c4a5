#include "sowsim/analytic/disclosure.hpp"

#include "device_model.hpp"

namespace sowsim::analytic {
namespace device_model {

void seed_mass_not_modelled(NotModelledList& l, const SeedPopulation& seeds,
                            const SeedPopulation& defaults) {
    bool changed = seeds.classes.size() != defaults.classes.size();
    for (std::size_t i = 0; !changed && i < seeds.classes.size(); ++i)
        changed = differs(seeds.classes[i].mass_g.mean, defaults.classes[i].mass_g.mean) ||
                  differs(seeds.classes[i].mass_g.sd, defaults.classes[i].mass_g.sd);
    l.add("/scene/seeds/mixture/*/mass_g",
          "this device's fill model works on the seed sizes; the mass enters no number (only the "
          "finger spoon's clamping balance uses it)",
          changed);
}

void Assumptions::release(const ReleaseParams& r, const char* speed_basis) {
    add("/scene/release/release_speed_factor", r.release_speed_factor, speed_basis);
    add("/scene/release/release_jitter_s", r.release_jitter_s,
        "not printed: ejection timing scatter, sets the spacing CV with landing_jitter_m");
    add("/scene/release/landing_jitter_m", r.landing_jitter_m,
        "not printed: bounce and roll on the oiled belt");
    add("/scene/release/multiple_separation_sd_s", r.multiple_separation_sd_s,
        "not printed: how far behind the first seed the extras of a multiple cell leave");
}

void Assumptions::compensation(const CompensationParams& c) {
    if (c.mode == CompensationMode::self) {
        const SelfCompensationParams& s = c.self;
        add("/scene/compensation/self/motor_acceleration_rad_s2", s.motor_acceleration_rad_s2,
            "not printed: a 2 N m gear-motor output on about 0.01 kg m^2 of disc and drive");
        add("/scene/compensation/self/response_latency_s", s.response_latency_s,
            "not printed: controller and driver latency");
        add("/scene/compensation/self/response_latency_jitter_s", s.response_latency_jitter_s,
            "not printed");
        add("/scene/compensation/self/boost_landing_scatter_m", s.boost_landing_scatter_m,
            "not printed: calibrated against the study's reseed bands (compensation.md)");
        add("/scene/compensation/self/detection_probability", s.detection_probability,
            "not printed: an ideal sensor");
    } else if (c.mode == CompensationMode::auxiliary) {
        const AuxiliaryCompensationParams& a = c.auxiliary;
        add("/scene/compensation/auxiliary/offset_x_m", a.offset_x_m, "not printed: our layout");
        add("/scene/compensation/auxiliary/offset_height_m", a.offset_height_m,
            "not printed: our layout");
        add("/scene/compensation/auxiliary/release_speed_m_s", a.release_speed_m_s, "not printed");
        add("/scene/compensation/auxiliary/release_angle_deg", a.release_angle_deg, "not printed");
        add("/scene/compensation/auxiliary/response_jitter_s", a.response_jitter_s,
            "not printed: calibrated against the study's bands");
        add("/scene/compensation/auxiliary/landing_jitter_m", a.landing_jitter_m, "not printed");
        add("/scene/compensation/auxiliary/empty_probability", a.empty_probability,
            "not printed: the reseeder's own miss rate");
        add("/scene/compensation/auxiliary/double_probability", a.double_probability,
            "not printed: the reseeder's own double rate");
    }
}

const DeviceScene& published_defaults() {
    static const DeviceScene defaults;
    return defaults;
}

} // namespace device_model

namespace {
using device_model::NotModelledList;

void materials_not_modelled(NotModelledList& l) {
    l.add("/scene/seeds/material",
          "the analytic level uses no material values (density, stiffness, restitution, "
          "friction): its fill model stands for them",
          false);
}

} // namespace

std::vector<NotModelled> analytic_not_modelled(const DeviceScene& scene) {
    NotModelledList l;
    visit_params(scene, [&](const auto& p) { device_model::device_not_modelled(l, p, scene); });
    materials_not_modelled(l);
    return l.take();
}

std::vector<Assumption> analytic_assumptions(const DeviceScene& scene) {
    device_model::Assumptions a;
    visit_params(scene, [&](const auto& p) { device_model::device_assumptions(a, p, scene); });
    a.compensation(scene.compensation);
    return a.take();
}

} // namespace sowsim::analytic
