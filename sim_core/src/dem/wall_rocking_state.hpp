// The rocking wall's degree of freedom (sowsim/dem/wall_rocking.hpp) as stage functions on the
// engine's wall state; called from walls.cpp and step.cpp, kept here so the hooks there stay
// one line each.
#pragma once

#include "state.hpp"

#include <vector>

namespace sowsim::dem::detail {

// Error{invalid_value} naming the field of a bad WallRocking (or its combination with a
// world-fixed slide, whose offset is applied after the motion and cannot carry a body pivot).
Result<void> check_rocking(const WallOptions& options);
// Sets the wall's rocking state at rest at psi = 0 (axis normalised).
void init_rocking(Wall& w, const WallRocking& rocking);
// Pose, rotation, spin, velocity field, slide direction, axis, pivot and torque reference of a
// rocking wall at t (set_kinematics for this kind of wall).
void set_rocking_kinematics(Wall& w, double t);
// One symplectic Euler step of psi on m_about, then the stops.
void advance_rocking(Wall& w, double dt);
// The particles' torque about the pivot along the axis, from the wall's summed load at this step
// (force, torque about the torque reference, rolling couples).
double rocking_moment(const Wall& w, const Vec3& force_n, const Vec3& torque_ref_nm,
                      const Vec3& rolling_nm);
// The same from the per-thread accumulators of wall wi (prime_forces, before the reduction).
double rocking_moment(const Wall& w, const std::vector<ThreadBuffers>& bufs, std::size_t wi);

} // namespace sowsim::dem::detail
