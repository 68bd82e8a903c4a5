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

// The third column of a device's row names both its analytic::DeviceKind and its member of
// analytic::DeviceScene.
const analytic::SeedPopulation& seed_population(const Scene& scene) {
    switch (scene.device) {
#define SOWSIM_DEVICE_SEEDS(id, name, kind)                                                        \
    case Device::id:                                                                               \
        return scene.analytic.kind.seeds;
        SOWSIM_DEVICES(SOWSIM_DEVICE_SEEDS)
#undef SOWSIM_DEVICE_SEEDS
    }
    return scene.analytic.cell_wheel.seeds;
}

const analytic::ReleaseParams& release_params(const Scene& scene) {
    switch (scene.device) {
#define SOWSIM_DEVICE_RELEASE(id, name, kind)                                                      \
    case Device::id:                                                                               \
        return scene.analytic.kind.release;
        SOWSIM_DEVICES(SOWSIM_DEVICE_RELEASE)
#undef SOWSIM_DEVICE_RELEASE
    }
    return scene.analytic.cell_wheel.release;
}

} // namespace sowsim::scene
