// sowsim::scene — the parts every device's parameter struct has, reached through the device
// list (SOWSIM_DEVICES) instead of a switch per caller: the DEM run loop, the DEM level and the
// scene checks each had their own four-way switch for the same two members.
#pragma once

#include "sowsim/scene/job.hpp"

namespace sowsim::scene {

const analytic::SeedPopulation& seed_population(const Scene& scene);
const analytic::ReleaseParams& release_params(const Scene& scene);
// The peak contact force above which the DEM counts a seed as damaged, when the job gives none:
// not published for these seeds, so every DEM result states it (the device file's row).
double default_damage_threshold_n(const Scene& scene);

} // namespace sowsim::scene
