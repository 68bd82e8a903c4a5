// sowsim::dem — configuration of one simulation run.
#pragma once

#include "sowsim/dem/contact_model.hpp"
#include "sowsim/dem/types.hpp"

#include <cstdint>

namespace sowsim::dem {

// Limits that check_time_step() enforces (dem.md "Time step and stability").
struct TimeStepLimits {
    double max_rayleigh_fraction = 0.4;  // dt <= fraction * T_R of the smallest sphere
    double min_steps_per_contact = 10.0; // Hertz contact duration at the impact speed / dt
    // Highest expected impact speed; 0 = estimate as max initial body speed + sqrt(2 |g| H)
    // (H = domain height along g) + the fastest wall point speed.
    double max_impact_speed_m_s = 0.0;
};

enum class EscapePolicy { error, remove };

// Runtime guards; a tripped guard stops run() with Error{simulation_diverged} naming the step,
// the body and the quantity.
struct GuardOptions {
    bool enabled = true;
    double max_overlap_fraction = 0.25;     // overlap / smaller radius, checked every step
    std::int64_t energy_check_every = 2000; // steps between energy-balance checks (0 = off)
    // Trip when total energy rose by more than this fraction of (kinetic + elastic + work in +
    // inserted) over one check interval, beyond the work done by walls and insertion.
    double energy_rise_fraction = 0.5;
    EscapePolicy escape = EscapePolicy::error; // a body leaving the domain box
};

// A Verlet skin per sphere (neighbour.cpp). With one skin for all, the fastest sphere sets the
// rebuild rate of the whole scene (a seed sliding off a meter's rim at 0.9 m/s while the seeds in
// the cells move at 0.26 m/s). Enabled, each rebuild gives a sphere faster than the reference
// speed a skin larger in proportion to its speed, at most max_ratio times skin_m; its pairs are
// listed with the sum of both spheres' half skins and the rebuild comes when any sphere has moved
// more than its own half skin, so the list still holds every pair that can touch. The reference
// speed is the larger of the speed_quantile quantile of the spheres' speeds (so at most that
// share of spheres pays for longer pair rows) and the fastest speed / max_ratio. Changes only when
// rebuilds happen, hence the summation order, never which pairs interact.
struct FastSkin {
    bool enabled = false;
    double speed_quantile = 0.9; // in (0, 1]
    double max_ratio = 3.0;      // in [1, 8]
};

struct SimulationConfig {
    double dt_s = 1e-5;
    Vec3 gravity_m_s2 = Vec3(0.0, 0.0, -9.81);
    Box domain;            // bodies must stay inside (see GuardOptions::escape)
    double skin_m = 0.001; // Verlet skin; rebuild when any sphere moved more than skin/2
    int resort_every = 1;  // re-sort spheres by cell every n-th neighbour rebuild (0 = never)
    FastSkin fast_skin;
    ContactOptions contact;
    bool force_time_step = false; // run even when check_time_step() refuses dt
    TimeStepLimits time_step_limits;
    GuardOptions guards;
    int threads = 0;                  // OpenMP threads; 0 = omp_get_max_threads()
    std::int64_t sample_every = 1000; // steps between Observer samples (0 = only at the end)
    std::int64_t snapshot_every = 0;  // every n-th sample carries a ParticleSnapshot (0 = never)
};

// Wall-clock seconds spent in each stage since the simulation was created (thread 0's view).
struct Timings {
    double binning_s = 0.0;     // re-sort, cell lists, wall candidates (rebuild steps only)
    double neighbour_s = 0.0;   // neighbour list build and history carry-over
    double pair_force_s = 0.0;  // particle-particle contact forces
    double wall_force_s = 0.0;  // particle-wall contact forces
    double integration_s = 0.0; // both half kicks, drift, reduction of thread buffers
    double other_s = 0.0;       // samples, guards, insertion
    double total_s = 0.0;
    std::int64_t steps = 0;
    std::int64_t rebuilds = 0;
    std::int64_t particle_steps = 0; // sum over steps of the body count
};

} // namespace sowsim::dem
