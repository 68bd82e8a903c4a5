// sowsim — a number as it appears in a message, a setting or an assumption.
#pragma once

#include <cstdio>
#include <string>

namespace sowsim {

// Four significant digits (printf %.4g): enough to name a value and its limit in a message
// without the noise of a full round-trip representation.
inline std::string num4(double v) {
    char buf[32];
    std::snprintf(buf, sizeof buf, "%.4g", v);
    return buf;
}

} // namespace sowsim
