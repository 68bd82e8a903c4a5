// The clump part of the time-step report (ClumpStepLimit in simulation.hpp): what it keeps of
// each (template, material) pair so that the geometry is sampled once per simulation.
#pragma once

#include "sowsim/dem/clump_contact.hpp"

#include <array>
#include <cstdint>
#include <map>

namespace sowsim::dem::detail {

// One (clump template, material) against another, or against a wall material: the speed-free
// terms of its sphere contacts and the sphere pairs counted touching at once.
struct ClumpPairTerms {
    ClumpContactPair pair;
    int contacts = 0;
    double counted_at_m = 0.0;
    bool counted_at_impact_speed = false;
};

// Keyed by (template a, material a, template b or kWallKey, material b).
constexpr std::uint32_t kWallKey = 0xffffffffu;
using ClumpPairCache = std::map<std::array<std::uint32_t, 4>, ClumpPairTerms>;

} // namespace sowsim::dem::detail
