// sowsim::dem — what a running simulation reports. sim_core writes no files: the caller passes an
// Observer to Simulation::run() and turns samples into traces, logs or test assertions.
#pragma once

#include "sowsim/dem/types.hpp"

#include <cstdint>
#include <span>
#include <vector>

namespace sowsim::dem {

// Energies in J. Gravitational potential is -m g.x summed (zero at the world origin). The elastic
// estimate is the normal Hertz energy (8/15) E* sqrt(R*) delta^(5/2) plus 1/2 k_t |s|^2 per
// contact.
struct Energies {
    double translational_j = 0.0;
    double rotational_j = 0.0;
    double gravitational_j = 0.0;
    double elastic_j = 0.0;
    double kinetic_j() const { return translational_j + rotational_j; }
    double total_j() const { return translational_j + rotational_j + gravitational_j + elastic_j; }
};

// Load on one wall: force and torque that the particles exert ON the wall; torque about the
// wall's torque reference point (given when the wall was added). Torque from rolling resistance
// is kept apart (EDEM leaves it out of geometry torque by default). power_w is the rate of work
// done BY the wall ON the particles (positive when a rotating drum drives the bed).
struct WallLoad {
    Vec3 force_n = Vec3::Zero();
    Vec3 torque_nm = Vec3::Zero();
    Vec3 rolling_torque_nm = Vec3::Zero();
    double power_w = 0.0;
    std::int32_t contacts = 0;
};

// Particle state per body, one entry per body (clumps once, at their centre of mass). Arrays are
// parallel; orientation is identity for single spheres. radius_m is the sphere radius, or the
// bounding radius for a clump (template >= 0).
struct ParticleSnapshot {
    std::vector<std::uint32_t> id;
    std::vector<std::int32_t> clump_template; // -1 for a single sphere
    std::vector<std::uint32_t> material;
    std::vector<double> radius_m;
    std::vector<double> x, y, z;
    std::vector<double> vx, vy, vz;
    std::vector<double> wx, wy, wz;
    std::vector<double> qw, qx, qy, qz;
    std::size_t size() const { return id.size(); }
};

struct Sample {
    std::int64_t step = 0;
    double time_s = 0.0;
    std::int64_t bodies = 0;
    std::int64_t contacts = 0; // particle-particle + particle-wall touching at this step
    Energies energies;
    std::span<const WallLoad> walls;             // at the last step, by WallIdx
    std::span<const WallLoad> walls_mean;        // time average since the previous sample
    const ParticleSnapshot* particles = nullptr; // only on snapshot samples
};

// time_s, position and velocity are those at the end of the step at which the centre of mass was
// first inside the region (removal regions are tested every step).
struct BodyRemoved {
    double time_s = 0.0;
    BodyId id;
    RegionIdx region; // invalid when removed for leaving the domain (EscapePolicy::remove)
    Vec3 position_m = Vec3::Zero();
    Vec3 velocity_m_s = Vec3::Zero();
    double mass_kg = 0.0;
    double peak_contact_force_n = 0.0; // largest single contact force since insertion
};

struct BodyInserted {
    double time_s = 0.0;
    BodyId id;
    InserterIdx inserter;
};

class Observer {
public:
    virtual ~Observer() = default;
    virtual void on_sample(const Sample& sample) = 0;
    virtual void on_removed(const BodyRemoved&) {}
    virtual void on_inserted(const BodyInserted&) {}
};

} // namespace sowsim::dem
