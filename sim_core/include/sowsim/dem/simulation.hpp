// sowsim::dem — the discrete-element engine (Hertz-Mindlin no slip, spheres and rigid clumps).
//
// A Simulation owns the particle state (structure of arrays, re-sorted by cell), the walls, the
// contact history and the OpenMP work split. Typical use:
//
//   MaterialTable mats; auto seed = mats.add({...}); auto abs = mats.add({...});
//   mats.set_pair(seed, seed, {0.431, 0.613, 0.087}); mats.set_pair(seed, abs, {...});
//   SimulationConfig cfg; cfg.dt_s = ...; cfg.domain = {...}; cfg.contact =
//   ContactOptions::liggghts(); auto sim = Simulation::create(cfg, mats);            //
//   Result<Simulation> sim->add_plane(*geometry::Plane::create(...), {.material = abs});
//   sim->add_sphere({.radius_m = 0.002, .material = seed, .position_m = ...});
//   if (auto r = sim->check_time_step(); !r) ...;        // run() checks too unless forced
//   auto r = sim->run(10000, &observer);                  // Result<void>; Error on a tripped guard
//
// Physics (spec/dem.md, bench/liggghts/RESULTS.md): E* and G* per material pair, R*, m* per
// contact (wall: R_i and the body mass); F_n = k_n delta - gamma_n v_n (not clipped unless asked);
// tangential spring on the accumulated displacement s (s += v_t dt, then projected onto the
// current tangent plane, kept across neighbour rebuilds and re-sorting); Coulomb limit per
// ContactOptions::coulomb; lever arm c = R - delta/2; rolling resistance per ContactOptions.
// Integration: velocity Verlet as LIGGGHTS fix nve/sphere (forces see the half-step velocity);
// clumps rotate with the symplectic splitting of Dullweber, Leimkuhler & McLachlan (1997) on the
// body-frame angular momentum, which keeps |L| exactly and E_rot to O(dt^2) for torque-free bodies.
//
// Threads: results are bit-identical when repeated with the same thread count (static work split,
// per-thread force buffers summed in thread order, no atomics). Across thread counts the force on
// a sphere whose contacts fall into two threads' ranges is summed in a different grouping, so
// results agree to rounding (~1e-16 relative per step) and, in dense chaotic beds, diverge later;
// bulk quantities (energies, bed height, wall loads) agree statistically. (The unit test's 400-
// sphere bed shows no difference at all after 3000 steps at 1 vs 2 threads.)
//
// Walls may be sprung (WallOptions::spring: a 1-DOF slider on its prescribed motion held closed by
// a preloaded spring and a cam groove; wall_opening_m() reads it), and set_wall_motion() swaps a
// wall's motion between runs when the new one continues the old pose. A wall may also rock about
// a pivot axis under the particles' torque (WallOptions::rocking, wall_rocking.hpp; on its slider,
// if it has one). Removal regions are tested at every step, so Observer::on_removed gets the
// time, position and velocity of the step at which the centre of mass entered the region (removed
// bodies leave the contact loops at the next step).
// peak_contact_force_n() (and BodyRemoved::peak_contact_force_n) is the largest single contact
// force a body has felt.
//
// Not thread-safe: one Simulation is driven by one caller thread; it uses OpenMP internally.
#pragma once

#include "sowsim/common/result.hpp"
#include "sowsim/dem/clump_template.hpp"
#include "sowsim/dem/config.hpp"
#include "sowsim/dem/contact_model.hpp"
#include "sowsim/dem/material.hpp"
#include "sowsim/dem/observer.hpp"
#include "sowsim/dem/population.hpp"
#include "sowsim/dem/types.hpp"
#include "sowsim/dem/wall_rocking.hpp"
#include "sowsim/geometry/motion.hpp"
#include "sowsim/geometry/primitives.hpp"
#include "sowsim/geometry/triangle_mesh.hpp"

#include <cstdint>
#include <limits>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <vector>

namespace sowsim::dem {

struct SphereSpec {
    double radius_m = 0.0;
    MaterialIdx material{};
    Vec3 position_m = Vec3::Zero();
    Vec3 velocity_m_s = Vec3::Zero();
    Vec3 angular_velocity_rad_s = Vec3::Zero();
};

// orientation maps the frame the template's spheres were GIVEN in to the world; position is the
// world position of the template's centre of mass.
struct ClumpSpec {
    TemplateIdx clump{};
    MaterialIdx material{};
    Vec3 position_m = Vec3::Zero();
    Quat orientation = Quat::Identity();
    Vec3 velocity_m_s = Vec3::Zero();
    Vec3 angular_velocity_rad_s = Vec3::Zero();
};

// A sprung wall is a 1-DOF slider riding on its prescribed motion (the finger-spoon's dynamic
// finger, the pickup finger's clamp): its placement at t is motion.pose(t) applied to the t = 0
// geometry displaced by s * direction. Each step the engine integrates (symplectic Euler, the
// particle force of the previous step)
//   m s'' = F_particles_on_wall . d_world - (preload_n + stiffness_n_m * s) - damping_n_s_m * s'
// with d_world = direction rotated by the motion's current rotation, then enforces the groove
// s >= s_cam(phase) (a force-closed roller: below it, s = s_cam and s' = ds_cam/dphase *
// dphase/dt) and s <= max_opening_m (there s' <= 0). phase = motion.rotation_angle_rad(t) +
// phase_offset_rad. Contacts see the wall velocity including s' d_world. The follower feels no
// gravity (fold its weight into preload_n).
//
// direction_in_world: the slide is fixed in the world instead of riding on the motion (a
// turning brush whose axle sits in a sprung slot of the housing): the placement at t is the
// translation s * direction applied AFTER motion.pose(t), so the whole part, its rotation axis
// included, moves along the same world direction however far it has turned, and d_world =
// direction. The motion still turns the mesh, and the groove phase still follows its angle.
struct WallSpring {
    Vec3 direction = Vec3::UnitX();  // opening direction: the wall's t = 0 frame, or the world
    bool direction_in_world = false; // see above
    double mass_kg = 0.01;           // effective mass of the follower along direction (> 0)
    double preload_n = 0.0;          // spring force at s = 0 (closing)
    double stiffness_n_m = 0.0;      // closing force = preload_n + stiffness_n_m * s (>= 0)
    double damping_n_s_m = 0.0;      // (>= 0)
    geometry::CamLaw cam;            // groove: the opening is at least s_cam(phase)
    double phase_offset_rad = 0.0;
    double max_opening_m = 0.02; // > 0
};

// A wall's geometry is given in world coordinates at t = 0; `motion` moves it rigidly from there
// (pose(t) maps the t = 0 placement to the placement at t). The wall velocity at the contact
// point enters the relative velocity.
struct WallOptions {
    std::string name;
    MaterialIdx material{};
    geometry::RigidMotion motion{};
    Vec3 torque_reference_m = Vec3::Zero(); // WallLoad::torque_nm is about this point (world, t =
                                            // 0, moving with the wall)
    std::optional<WallSpring> spring;       // a sprung wall (see WallSpring); starts at
                                            // s = min(max(0, s_cam), max_opening_m), at rest
    std::optional<WallRocking> rocking;     // a rocking wall (wall_rocking.hpp); starts at
                                            // psi = 0, at rest
};

// The clump part of the time-step diagnosis: clump_contact.hpp's damped multi-contact limit (a
// rigid clump touching another, or a wall, through several sphere pairs at once, each damped with
// the bodies' m*), the least over every template added, taken with each material of the clump
// bodies present and of the clump inserters, against each other and against every wall material
// as a flat plane, at the report's impact speed. The sphere pairs are counted once per (template,
// material) pair (the geometry sampling is dear, ~20-40 ms a pair) at a fixed overlap: the peak
// overlap of one sphere contact at the configured TimeStepLimits::max_impact_speed_m_s, or, where
// the speed is estimated, GuardOptions::max_overlap_fraction of the smaller sphere (the deepest
// overlap a guarded run accepts).
struct ClumpStepLimit {
    double dt_s = std::numeric_limits<double>::infinity(); // infinite without clumps
    double dt_fraction = 0.0;                              // dt / dt_s
    int contacts = 0;          // sphere pairs touching at once in the binding pair; 0: none
    double mass_ratio = 1.0;   // its bodies' m* over the least inertia a contact meets
    bool against_wall = false; // the binding pair is a clump and a wall
    double counted_at_m = 0.0; // the overlap the binding pair's sphere pairs were counted at
    bool counted_at_impact_speed = false; // true: at the configured speed; false: guard overlap
};
// The limit, the pair that binds it and the basis of its count, as a phrase for results.
std::string describe(const ClumpStepLimit& limit);

// Diagnosis of check_time_step() (also available when it passes).
struct TimeStepReport {
    double dt_s = 0.0;
    double rayleigh_time_s = 0.0;      // of the smallest sphere over all materials in use
    double rayleigh_fraction = 0.0;    // dt / T_R
    double hertz_contact_time_s = 0.0; // shortest t_c at the impact speed over the pairs in use
    double impact_speed_m_s = 0.0;
    double steps_per_contact = 0.0; // t_c / dt
    double smallest_radius_m = 0.0;
    ClumpStepLimit clump;
};

// A touching contact at the current state (for tests and diagnostics; evaluated on demand).
struct ContactInfo {
    BodyId a;
    BodyId b;     // invalid for a wall contact
    WallIdx wall; // valid for a wall contact
    Vec3 point_m = Vec3::Zero();
    Vec3 normal = Vec3::Zero(); // unit, from b (or the wall) towards a
    double overlap_m = 0.0;
    double normal_force_n = 0.0; // signed: positive repulsive (damping included)
    Vec3 force_on_a_n = Vec3::Zero();
    Vec3 tangential_displacement_m = Vec3::Zero(); // the spring history s of a relative to b
};

// Which runtime guard stopped the last run() and where, as values (a caller that handles a trip,
// such as a meter taking a jammed seed out, reads this rather than the message).
enum class GuardKind {
    none,       // the last run() completed, or failed for another reason
    overlap,    // a contact overlap passed guards.max_overlap_fraction of the radius
    non_finite, // a non-finite position or velocity
    energy,     // total energy rose with no source
    escape,     // a body left the domain box (EscapePolicy::error or a non-finite position)
    wall_slots, // more simultaneous wall contacts than contact slots
};
const char* to_string(GuardKind kind);

struct GuardTrip {
    GuardKind kind = GuardKind::none;
    std::int64_t step = 0; // the step at which it tripped
    BodyId body;           // the body that tripped it (energy: the most energetic body)
    BodyId other;          // overlap with another body: that body (else invalid)
    WallIdx wall;          // overlap with a wall: that wall (else invalid)
    double value = 0.0;    // overlap / radius, energy rise J, wall contacts
    double limit = 0.0;    // the guard's limit in the same unit (energy: 0)
};

class Simulation {
public:
    static Result<Simulation> create(const SimulationConfig& config,
                                     const MaterialTable& materials);

    Simulation(Simulation&&) noexcept;
    Simulation& operator=(Simulation&&) noexcept;
    ~Simulation();

    // ---- set-up (also allowed between runs) -------------------------------------------------
    Result<BodyId> add_sphere(const SphereSpec& spec);
    Result<TemplateIdx> add_template(ClumpTemplate clump);
    Result<BodyId> add_clump(const ClumpSpec& spec);
    Result<WallIdx> add_plane(const geometry::Plane& plane, const WallOptions& options);
    Result<WallIdx> add_cylinder(const geometry::Cylinder& cylinder, const WallOptions& options);
    Result<WallIdx> add_mesh(geometry::TriangleMesh mesh, const WallOptions& options);
    Result<InserterIdx> add_inserter(const InserterConfig& config);
    Result<RegionIdx> add_removal_region(const RemovalRegionConfig& config);
    // Removes a body at once (no event). False when it does not exist.
    bool remove_body(BodyId id);
    // Replaces a wall's prescribed motion between runs (a motor whose omega(t) changes while the
    // simulation runs). The new motion must give the same pose at time_s() within 1e-9 m and
    // 1e-9 rad (a profile whose past is unchanged), else Error{invalid_value} naming the wall.
    // Contacts, their history and a sprung wall's opening are kept.
    Result<void> set_wall_motion(WallIdx wall, geometry::RigidMotion motion);

    // ---- running ---------------------------------------------------------------------------
    // Error{unstable_time_step} naming T_R, t_c and the limits when dt is too large. The result
    // carries the numbers either way through time_step_report(). A dt above the clump limit
    // (ClumpStepLimit) is named in the error, and bounds the dt it suggests, only where the
    // sphere limits refuse dt too: on its own it is reported, not refused.
    Result<void> check_time_step() const;
    TimeStepReport time_step_report() const;
    // Advances `steps` steps. Calls observer->on_sample every config.sample_every steps and once
    // at the end. Error{simulation_diverged} when a guard trips (state is left as it was at the
    // trip), Error{unstable_time_step} from check_time_step() unless config.force_time_step.
    Result<void> run(std::int64_t steps, Observer* observer = nullptr);
    Result<void> run_for(double seconds, Observer* observer = nullptr);

    // ---- state -----------------------------------------------------------------------------
    double time_s() const;
    std::int64_t step() const;
    const SimulationConfig& config() const;
    std::size_t body_count() const;
    std::size_t sphere_count() const; // component spheres (a single sphere counts once)
    bool alive(BodyId id) const;
    std::vector<BodyId> body_ids() const; // ascending

    Vec3 position(BodyId id) const; // centre of mass
    Vec3 velocity(BodyId id) const;
    Vec3 angular_velocity(BodyId id) const; // world frame
    Quat orientation(BodyId id) const;      // principal frame -> world; identity for spheres
    Vec3 angular_momentum(BodyId id) const; // about the centre of mass, world frame
    double mass(BodyId id) const;
    double radius(BodyId id) const; // sphere radius, or the clump's bounding radius
    // Sets the state of a body (tests, restarts); forces a neighbour rebuild.
    void set_velocity(BodyId id, const Vec3& v);
    void set_angular_velocity(BodyId id, const Vec3& w);
    void set_position(BodyId id, const Vec3& p);

    ParticleSnapshot snapshot() const;
    Energies energies() const;
    std::size_t wall_count() const;
    WallLoad wall_load(WallIdx wall) const; // at the last step
    std::vector<WallLoad> wall_loads() const;
    double wall_work_j(WallIdx wall) const;       // integral of power_w since creation
    geometry::Pose wall_pose(WallIdx wall) const; // at time_s() (a sprung wall's opening included)
    double wall_opening_m(WallIdx wall) const;    // a sprung wall's current s (0 for others)
    double wall_rocking_angle_rad(WallIdx wall) const; // a rocking wall's psi (0 for others)
    // Largest magnitude of a single contact force (pair or wall: normal + tangential) on the body
    // since it was inserted, a seed damage proxy (NaN for a body that is not alive; a removed
    // body's value comes with its BodyRemoved event).
    double peak_contact_force_n(BodyId id) const;
    std::size_t contact_count() const;         // touching at the last step (pairs + walls)
    std::vector<ContactInfo> contacts() const; // evaluated at the current state
    InserterStatus inserter_status(InserterIdx i) const;
    RemovalStatus removal_status(RegionIdx r) const;
    const Timings& timings() const;
    void reset_timings();
    // The guard that stopped the last run() (kind none when it did not trip a guard).
    GuardTrip last_guard_trip() const;

    // ---- checkpoints (between runs) --------------------------------------------------------
    // Everything the next step depends on as bytes (a framed, digested buffer; see
    // checkpoint_codec.hpp): bodies, history, neighbour lists, walls' kinematic and spring state,
    // inserters, step counter and rebuild schedule. Set-up is not in it.
    Result<std::vector<std::uint8_t>> export_state() const;
    // Restores an exported state into a Simulation set up the same way (same config, materials,
    // templates, walls, inserters and removal regions, added in the same order): the runs that
    // follow are bit-identical to the exporter's at the same thread count. A corrupt, foreign or
    // mismatched buffer is Error{invalid_value, "/checkpoint"} naming the defect and leaves this
    // simulation unchanged. A wall motion set by set_wall_motion is not in the state: set it
    // again after the import.
    Result<void> import_state(std::span<const std::uint8_t> bytes);

    struct Impl; // opaque engine state (sim_core/src/dem); public only so its stage functions can
                 // name it

private:
    explicit Simulation(std::unique_ptr<Impl> impl);
    std::unique_ptr<Impl> impl_;
};

// Rayleigh time T_R = pi R sqrt(rho/G) / (0.1631 nu + 0.8766) (dem.md).
double rayleigh_time_s(double radius_m, const Material& material);
// Hertz contact duration t_c = 2.868 (m*^2 / (R* E*^2 v))^(1/5) (dem.md, dem_verification.md §1).
double hertz_contact_time_s(double m_eff_kg, double r_eff_m, double e_eff_pa, double speed_m_s);

} // namespace sowsim::dem
