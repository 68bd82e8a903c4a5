#include "sowsim/scene/registry.hpp"

#include <array>

namespace sowsim::scene {
namespace {
constexpr const auto& k_devices = k_device_names;
constexpr std::string_view k_fidelities[] = {
#define SOWSIM_FIDELITY_NAME(id, name, what) name,
    SOWSIM_FIDELITIES(SOWSIM_FIDELITY_NAME)
#undef SOWSIM_FIDELITY_NAME
};
constexpr std::string_view k_fidelity_what[] = {
#define SOWSIM_FIDELITY_WHAT(id, name, what) what,
    SOWSIM_FIDELITIES(SOWSIM_FIDELITY_WHAT)
#undef SOWSIM_FIDELITY_WHAT
};
} // namespace

std::span<const std::string_view> device_names() {
    return k_devices;
}
std::span<const std::string_view> fidelity_names() {
    return k_fidelities;
}
std::string_view to_string(Device device) {
    return k_devices[static_cast<std::size_t>(device)];
}
std::string_view to_string(Fidelity fidelity) {
    return k_fidelities[static_cast<std::size_t>(fidelity)];
}
std::string_view describe(Fidelity fidelity) {
    return k_fidelity_what[static_cast<std::size_t>(fidelity)];
}

std::optional<Device> device_from_string(std::string_view name) {
    for (std::size_t i = 0; i < std::size(k_devices); ++i)
        if (k_devices[i] == name)
            return static_cast<Device>(i);
    return std::nullopt;
}

std::optional<Fidelity> fidelity_from_string(std::string_view name) {
    for (std::size_t i = 0; i < std::size(k_fidelities); ++i)
        if (k_fidelities[i] == name)
            return static_cast<Fidelity>(i);
    return std::nullopt;
}

} // namespace sowsim::scene
