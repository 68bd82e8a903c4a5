// sowsim::scene — the device and fidelity registries.
//
// The device list is SOWSIM_DEVICES (sowsim/common/devices.hpp, below every module); the fidelity
// list is here. Each is written once; the enums, the wire names and the dispatch follow from it,
// and tests/unit/scene/registry_test.cpp checks the lists against the enums of
// schemas/scene.schema.json and schemas/job.schema.json, so nothing is kept in sync by hand.
// Adding a DEM level is one row in SOWSIM_FIDELITIES plus its run function in the runner.
#pragma once

#include "sowsim/common/devices.hpp"

#include <optional>
#include <span>
#include <string_view>

namespace sowsim::scene {

using sowsim::Device; // the one device list: sowsim/common/devices.hpp

// X(enumerator, "wire name", "what it is")
#define SOWSIM_FIDELITIES(X)                                                                       \
    X(analytic, "analytic",                                                                        \
      "closed-form kinematics + stochastic per-cell fill model (fidelity.md)")                     \
    X(dem_coarse, "dem_coarse",                                                                    \
      "DEM: one sphere per seed (sized by the device's one-sphere rule), seed G softened by "      \
      "shear_modulus_scale_rule (x0.05, tubers about x0.48), dt <= 0.35 T_R and t_c / 10.5, "      \
      "fill zone + short steady window (fidelity.md)")                                             \
    X(dem_fine, "dem_fine",                                                                        \
      "DEM: seed clumps fitted to each drawn shape (8 spheres, up to 24 for thin seeds), seed G "  \
      "x0.2 (converged against x0.4 on the disc), dt 0.2 T_R, full fill-to-drop path "             \
      "(fidelity.md)")

enum class Fidelity {
#define SOWSIM_FIDELITY_ENUM(id, name, what) id,
    SOWSIM_FIDELITIES(SOWSIM_FIDELITY_ENUM)
#undef SOWSIM_FIDELITY_ENUM
};

std::span<const std::string_view> device_names();   // in enum order
std::span<const std::string_view> fidelity_names(); // in enum order
std::string_view to_string(Device device);
std::string_view to_string(Fidelity fidelity);
std::string_view describe(Fidelity fidelity);
std::optional<Device> device_from_string(std::string_view name);
std::optional<Fidelity> fidelity_from_string(std::string_view name);

} // namespace sowsim::scene
