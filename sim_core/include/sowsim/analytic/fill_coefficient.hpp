// sowsim::analytic — a fill-model coefficient a DEM calibration may fit (calibration.hpp): its
// name under /scene/fill/ and where it lives in the device's fill struct. Each device's Params
// struct lists its own in `calibrated_fill`, so the calibration code has no per-device switch.
#pragma once

#include <string_view>

namespace sowsim::analytic {

template <class Fill> struct FillCoefficient {
    std::string_view name;
    double Fill::*value;
};

} // namespace sowsim::analytic
