// The pickup-finger splint's rocking on its leaf spring (devices.md sec. 4), for its builder
// (pickup_finger_geometry.cpp).
#pragma once

#include "sowsim/dem/wall_rocking.hpp"

namespace sowsim::meters::detail {

using dem::Vec3;

struct SplintRockingInputs {
    Vec3 face_centre_m = Vec3::Zero(); // the clamping face's centre (t = 0)
    Vec3 radial = Vec3::UnitX();       // along the splint's length (the crank arm's line)
    Vec3 away_from_disc = Vec3::UnitY();
    double width_m = 0.035;
    double length_m = 0.072;
    double plate_m = 0.002; // steel plate behind the cover
    double cover_m = 0.001; // polyolefin cover (the clamping face)
    double steel_density = 7850.0;
    double cover_density = 950.0;
    // the leaf spring: tip rotation per newton of clamp force (analytic::leaf_spring), clamp
    // length b and spring length l2
    double tip_rotation_rad_per_n = 0.186;
    double clamp_length_m = 0.2;
    double spring_length_m = 0.08;
    double damping_ratio = 0.1;
    double max_angle_rad = 0.5;
};

struct SplintRocking {
    dem::WallRocking wall;
    double stiffness_nm_rad = 0.0; // E I / l2
    double inertia_kg_m2 = 0.0;
    double period_s = 0.0; // of the free splint, 2 pi sqrt(I / k)
};

// The splint rocks about the radial line through its crank-arm attachment (the back of the
// plate on its centre line) against the leaf spring under a pure end moment: theta = M l2 / (E I)
// of the same beam whose tip rotation per newton at the clamp length b is
// theta1 = b l2 (1 - l2 / (2 b)) / (E I), so k = E I / l2 = b (1 - k_s / 2) / theta1 with
// k_s = l2 / b. Inertia: the plate and its cover as rectangles (width^2 + thickness^2) / 12 plus
// the parallel-axis term of each layer's centre behind the face.
SplintRocking pickup_splint_rocking(const SplintRockingInputs& in);

} // namespace sowsim::meters::detail
