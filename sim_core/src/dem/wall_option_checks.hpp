// The checks a wall's option blocks (spring, rocking) make of their scalar fields, one rule each:
// walls.cpp and wall_rocking.cpp list their fields against these instead of spelling out the
// test and its message per field.
#pragma once

#include "sowsim/common/result.hpp"

#include <cmath>
#include <initializer_list>
#include <string>

namespace sowsim::dem::detail {

enum class Bound { finite, positive, non_negative };

struct WallNumber {
    double value;
    Bound bound;
    const char* path; // "/wall/spring/mass_kg": the message names its last segment
};

// The first field outside its bound, as Error{invalid_value} at its path with the message
// `who` + "<field> must be ..."; ok when every field is in bounds. NaN is never in bounds.
inline Result<void> check_wall_numbers(const std::string& who,
                                       std::initializer_list<WallNumber> fields) {
    for (const WallNumber& f : fields) {
        const bool ok = std::isfinite(f.value) && (f.bound != Bound::positive || f.value > 0.0) &&
                        (f.bound != Bound::non_negative || f.value >= 0.0);
        if (ok)
            continue;
        const std::string path = f.path;
        const char* rule = f.bound == Bound::finite     ? " must be finite"
                           : f.bound == Bound::positive ? " must be positive"
                                                        : " must be >= 0";
        return Error::at(ErrorCode::invalid_value, path,
                         who + path.substr(path.rfind('/') + 1) + rule);
    }
    return {};
}

} // namespace sowsim::dem::detail
