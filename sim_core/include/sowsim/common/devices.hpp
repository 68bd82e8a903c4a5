// sowsim — the device list: the one list every layer dispatches on.
//
// It sits below every module (header only) so that the analytic level, the scene layer, the DEM
// meters and the runner all key their per-device rows on the same enum; the scene registry
// (scene/registry.hpp) adds the wire-name lookups. tests/unit/scene/device_list_test.cpp checks
// that every device has its row in each per-device table and its branch in the schemas.
#pragma once

#include <cstddef>
#include <string_view>

namespace sowsim {

// X(enumerator, "wire name", its analytic::<Params> struct: the member of analytic::DeviceScene
// named as the enumerator)
#define SOWSIM_DEVICES(X)                                                                          \
    X(cell_wheel, "cell_wheel", CellWheelParams)                /* ginseng, devices.md §1 */      \
    X(finger_spoon, "finger_spoon", FingerSpoonParams)          /* maize, §2 */                   \
    X(horizontal_disc, "horizontal_disc", HorizontalDiscParams) /* no-till maize, §3 */           \
    X(pickup_finger, "pickup_finger", PickupFingerParams)       /* potato, §4 */

enum class Device {
#define SOWSIM_DEVICE_ENUM(id, name, params) id,
    SOWSIM_DEVICES(SOWSIM_DEVICE_ENUM)
#undef SOWSIM_DEVICE_ENUM
};

inline constexpr std::string_view k_device_names[] = {
#define SOWSIM_DEVICE_NAME(id, name, params) name,
    SOWSIM_DEVICES(SOWSIM_DEVICE_NAME)
#undef SOWSIM_DEVICE_NAME
};

inline constexpr std::size_t k_device_count = std::size(k_device_names);

// Every device, in list order (for code and tests that go over all of them).
inline constexpr Device k_all_devices[] = {
#define SOWSIM_DEVICE_VALUE(id, name, params) Device::id,
    SOWSIM_DEVICES(SOWSIM_DEVICE_VALUE)
#undef SOWSIM_DEVICE_VALUE
};

constexpr std::string_view device_name(Device device) {
    return k_device_names[static_cast<std::size_t>(device)];
}

} // namespace sowsim
