// What the geometry tests share when they drive a built part in the engine (one seed against a
// plate, a finger or a splint): a one-thread engine over the meter's domain that removes escaped
// seeds, and a part's spring follower as the engine's wall spring, critically damped (the tests
// probe the part's kinematics, not the builder's damping choice).
#pragma once

#include "sowsim/dem/simulation.hpp"
#include "sowsim/meters/meter_geometry.hpp"

#include <cmath>

namespace sowsim::meters::test {

inline dem::SimulationConfig probe_config(const MeterGeometry& g, double dt_s,
                                          double max_impact_speed_m_s) {
    dem::SimulationConfig cfg;
    cfg.dt_s = dt_s;
    cfg.domain = g.domain;
    cfg.threads = 1;
    cfg.sample_every = 0;
    cfg.guards.escape = dem::EscapePolicy::remove;
    cfg.time_step_limits.max_impact_speed_m_s = max_impact_speed_m_s;
    return cfg;
}

inline dem::WallSpring critically_damped_spring(const SpringFollower& sp) {
    dem::WallSpring ws;
    ws.direction = sp.direction;
    ws.direction_in_world = sp.direction_in_world;
    ws.mass_kg = sp.mass_kg;
    ws.preload_n = sp.preload_n;
    ws.stiffness_n_m = sp.stiffness_n_m;
    ws.damping_n_s_m = 2.0 * std::sqrt(sp.stiffness_n_m * sp.mass_kg);
    ws.cam = sp.cam;
    ws.phase_offset_rad = sp.phase_offset_rad;
    ws.max_opening_m = sp.max_opening_m;
    return ws;
}

} // namespace sowsim::meters::test
