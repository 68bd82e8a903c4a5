// Internal: the seed population's size figures the finger layouts are drawn from (the finger
// spoon's spoons, the pickup finger's clamps); the horizontal disc's cross-section has its own,
// seed_figures in horizontal_disc_geometry.cpp (mean + 3 sd, fitted shape volumes).
#pragma once

#include "sowsim/analytic/seeds.hpp"

#include <algorithm>

namespace sowsim::meters::detail {

struct PopulationSizes {
    double len_max_m = 0.0;      // largest length that occurs: mean + 2 sd of the longest class
    double mean_volume_m3 = 0.0; // weight-averaged ellipsoid volume pi/6 L W T of the class means
    double weights = 0.0;        // sum of the class weights; not > 0: no weighted class
};

inline PopulationSizes population_sizes(const analytic::SeedPopulation& seeds) {
    constexpr double kPi = 3.14159265358979323846;
    PopulationSizes s;
    double volume_sum_m3 = 0.0;
    for (const analytic::SeedClass& c : seeds.classes) {
        s.len_max_m = std::max(s.len_max_m, 1e-3 * (c.length_mm.mean + 2.0 * c.length_mm.sd));
        volume_sum_m3 +=
            c.weight * kPi / 6.0 * 1e-9 * c.length_mm.mean * c.width_mm.mean * c.thickness_mm.mean;
        s.weights += c.weight;
    }
    if (s.weights > 0.0)
        s.mean_volume_m3 = volume_sum_m3 / s.weights;
    return s;
}

} // namespace sowsim::meters::detail
