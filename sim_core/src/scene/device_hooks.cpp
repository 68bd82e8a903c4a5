#include "device_hooks.hpp"

#include "sowsim/scene/device_parts.hpp"

namespace sowsim::scene::detail {

const DeviceHooks& device_hooks(Device device) {
    static const DeviceHooks* const table[] = {
#define SOWSIM_DEVICE_HOOKS_ROW(id, name, kind) &id##_hooks,
        SOWSIM_DEVICES(SOWSIM_DEVICE_HOOKS_ROW)
#undef SOWSIM_DEVICE_HOOKS_ROW
    };
    return *table[static_cast<std::size_t>(device)];
}

const json& member(const json& j, const char* key) {
    static const json empty = json::object();
    auto it = j.find(key);
    return it == j.end() ? empty : *it;
}

} // namespace sowsim::scene::detail

namespace sowsim::scene {

const analytic::SeedPopulation& seed_population(const Scene& scene) {
    return analytic::visit_params(
        scene.analytic, [](const auto& p) -> const analytic::SeedPopulation& { return p.seeds; });
}

const analytic::ReleaseParams& release_params(const Scene& scene) {
    return analytic::visit_params(
        scene.analytic, [](const auto& p) -> const analytic::ReleaseParams& { return p.release; });
}

double default_damage_threshold_n(const Scene& scene) {
    return detail::device_hooks(scene.device).default_damage_threshold_n;
}

} // namespace sowsim::scene
