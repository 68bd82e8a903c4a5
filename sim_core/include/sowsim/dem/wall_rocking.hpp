// sowsim::dem — a wall that rocks about a pivot axis under the particles' torque.
//
// A rocking wall (WallOptions::rocking) is a rigid part with one rotational degree of freedom
// riding on its prescribed motion (and on its sprung slider, when it has one): the pickup
// finger's splint, which hangs on the leaf spring at the end of its crank arm, so a tuber pressed
// against one side edge turns it about the attachment instead of taking the whole clamp force.
// Its placement at t is
//   motion.pose(t) * T(s * spring.direction) * Rot(psi, axis about pivot)
// applied to the t = 0 geometry (s = 0 without a spring), so the pivot moves with the slider and
// the carrier. Each step the engine integrates (symplectic Euler, the particle torque of the
// previous step, as for the slider)
//   I psi'' = M_particles . a_world - stiffness_nm_rad * psi - damping_nm_s_rad * psi'
// with M_particles the torque of every contact force (and rolling couple) on the wall about the
// pivot's current world position and a_world the axis turned by the motion; |psi| is held at
// max_angle_rad (a stop: there the rate towards it is cut). Contacts see the wall velocity with
// the rocking spin psi' a_world about the pivot. The wall feels no gravity: a part whose weight
// has a moment about the pivot folds it into its stiffness or is balanced (a splint hanging
// from its centre line has none).
#pragma once

#include "sowsim/dem/types.hpp"
#include "sowsim/geometry/triangle_mesh.hpp"
#include "sowsim/geometry/vec.hpp"

#include <Eigen/Geometry>

namespace sowsim::dem {

struct WallRocking {
    Vec3 pivot_m = Vec3::Zero();   // a point of the axis, t = 0 frame (world at t = 0)
    Vec3 axis = Vec3::UnitX();     // t = 0 frame; normalised when the wall is added
    double inertia_kg_m2 = 1e-6;   // moment of inertia about the axis (> 0)
    double stiffness_nm_rad = 0.0; // restoring torque per radian (>= 0)
    double damping_nm_s_rad = 0.0; // (>= 0)
    double max_angle_rad = 0.5;    // stop at +-max_angle_rad (0 < max < pi / 2)
};

// The rocking offset Rot(psi, axis about pivot) as a pose (t = 0 frame).
inline geometry::Pose rocking_offset(const WallRocking& r, double psi_rad) {
    geometry::Pose p;
    p.rotation = Quat(Eigen::AngleAxisd(psi_rad, r.axis));
    p.translation = r.pivot_m - p.rotation * r.pivot_m;
    return p;
}

// The lightest the rocking wall is to a particle touching it: I / l^2 at the vertex of `mesh`
// (t = 0 frame) farthest from the axis. A contact there has the reduced mass m m_e / (m + m_e),
// whose Hertz contact duration the time step must resolve (a plate light in rotation rings the
// contact faster than two seeds do).
double rocking_effective_mass_kg(const WallRocking& rocking, const geometry::TriangleMesh& mesh);

} // namespace sowsim::dem
