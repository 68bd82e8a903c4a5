// sowsim::meters — one DEM replicate of a seed meter: geometry -> walls, seeds kept at the
// declared layer, pockets read out, releases taken at the step they happen, the record of the
// run. The runner's DEM levels (sim_core/src/runner/dem_level.cpp) call run_meter() once per
// replicate and turn its releases into landings, spacings and indices with the same free-flight
// and metric code as the analytic level.
#pragma once

#include "sowsim/analytic/output.hpp"
#include "sowsim/common/result.hpp"
#include "sowsim/dem/types.hpp"
#include "sowsim/meters/one_sphere_seed.hpp"
#include "sowsim/scene/job.hpp"

#include <cstdint>
#include <functional>
#include <optional>
#include <span>
#include <string>
#include <vector>

namespace sowsim::meters {

using Vec3 = dem::Vec3;

// What a DEM level asks of the run (dem_coarse and dem_fine differ only in these values).
struct MeterRunSettings {
    double shear_modulus_scale = 1.0; // seed G multiplied by this (softening), walls unchanged
    double rayleigh_fraction = 0.2;   // dt = fraction x T_R of the smallest seed sphere
    int spheres_per_seed = 1;         // 1 = volume-equivalent sphere
    int seed_size_variants = 8;       // clump templates sampled per class (sizes per seed)
    bool thicken_thin_seeds = false;  // a draw too thin for the count: fitted thicker
    // Multi-sphere seeds: the count follows each drawn shape, from spheres_per_seed up to this
    // cap (0 = exactly spheres_per_seed); see detail::make_seed_templates.
    int max_spheres_per_seed = 0;
    int releases_wanted = 100;             // stop after this many releases ...
    double max_simulated_s = 60.0;         // ... or this much simulated time
    double settle_s = 0.5;                 // initial fill before pockets are counted
    std::int64_t snapshot_every_steps = 0; // particle snapshots (0 = none)
    double series_every_s = 0.01;          // time series sampling
    int threads = 0;                       // OpenMP threads (0 = all)
    bool force_time_step = false;
    double damage_force_threshold_n = 0.0; // 0 = the seed class default (stated in the result)
    // One-sphere seeds: the sphere's size rule (one_sphere_seed.hpp); unset, the device's
    // (MeterGeometry::one_sphere_rule).
    std::optional<OneSphereRule> one_sphere_rule;
    // minimal: a release is the entry into the outlet (removed there; the runner flies it to the
    // belt). maximal: the full box and the DEM fall (meters/dem_fall.hpp): a release is the first
    // touch of the belt plane, and the run goes on past max_simulated_s by the longest fall.
    scene::SceneExtent scene_extent = scene::SceneExtent::minimal;
};

enum class SeedEventKind : std::int32_t {
    released = 0, // entered the outlet: the release that lands on the belt (maximal scene: the
                  // landing itself, the first touch of the belt; MeterRunRecord::fall_in_dem)
    removed = 1,  // left the region of interest elsewhere (spilled, escaped the domain)
    crushed = 2,  // squeezed past the overlap guard by a driven part: taken out as damaged
};

struct SeedEvent {
    SeedEventKind kind = SeedEventKind::released;
    double time_s = 0.0;
    std::uint32_t body = 0;
    std::int32_t pocket = -1;      // pocket it was carried in at readout (-1: none)
    std::int64_t pocket_pass = -1; // which pass of that pocket (0, 1, ...) it was read in
    Vec3 position_m = Vec3::Zero();
    Vec3 velocity_m_s = Vec3::Zero();
    // Released after the hopper settled (its pocket entered the fill zone after settle_s, or,
    // unattributed, late enough): the releases that make the sample.
    bool counted = false;
    // Where it happened about the rotor axis, in the geometry's zone angles (fill start, fill
    // end, read-out, release: MeterGeometry, right-handed about the axis from its reference).
    double zone_angle_rad = 0.0;
    // Crushed: what the overlap guard found it pressed into, a part (its index in the meter's
    // parts, MeterGeometry::parts, as the geometry export and the frames list them) or another
    // seed (its body id), and the overlap over the seed sphere's radius at the trip.
    std::int32_t partner_part = -1;
    std::int64_t partner_body = -1;
    double partner_overlap = 0.0;
};

struct MeterGeometry;

// A crushed event's partner as text, "part housing" or "body 212" (the geometry the run was
// built from names the part), so a jam can be traced to the two surfaces that close on the seed;
// empty for the other kinds.
std::string crushed_against(const SeedEvent& e, const MeterGeometry& geometry);

// Occupancy of one pocket when it passed the readout angle.
struct PocketReading {
    double time_s = 0.0;
    std::int32_t pocket = 0;
    std::int64_t pass = 0; // nth time this pocket passed readout
    std::int32_t seeds = 0;
    bool counted = false; // the pocket entered the fill zone after settle_s (a fill sample)
};

struct SeedPeak {
    std::uint32_t body = 0;
    double max_contact_force_n = 0.0; // largest single contact force over the seed's life
};

struct SeriesSample {
    double time_s = 0.0;
    std::int32_t seeds_in_box = 0;
    std::int32_t seeds_total = 0;
    double shaft_torque_nm = 0.0; // rotor drive torque about its axis (mean since last sample)
    double shaft_power_w = 0.0;
    double kinetic_energy_j = 0.0;
    double rotor_omega_rad_s = 0.0;
};

struct PartPose {
    std::string name;
    Vec3 translation_m = Vec3::Zero();
    dem::Quat rotation = dem::Quat::Identity(); // maps t = 0 placement to the placement at t
};

struct ParticleFrame {
    double time_s = 0.0;
    std::vector<std::uint32_t> body;
    std::vector<std::int32_t> clump_template;
    std::vector<double> x, y, z, qw, qx, qy, qz, vx, vy, vz, radius_m;
    std::vector<PartPose> parts;
};

struct MeterRunRecord {
    std::vector<SeedEvent> events;       // time order
    std::vector<PocketReading> readings; // time order
    std::vector<SeedPeak> peaks;         // per seed ever present
    std::vector<SeriesSample> series;
    std::vector<ParticleFrame> frames;
    std::int64_t seeds_inserted = 0;
    std::int64_t seeds_released = 0;
    std::int64_t seeds_removed = 0; // includes seeds_crushed
    std::int64_t seeds_crushed = 0;
    std::int64_t seeds_in_box_at_end = 0; // inserted = in box + released + removed
    double simulated_s = 0.0;
    std::int64_t steps = 0;
    std::int64_t particle_steps = 0;
    std::int64_t max_particles = 0;
    double dt_s = 0.0;
    double rayleigh_time_s = 0.0;
    double cpu_s = 0.0;
    double wall_s = 0.0;
    double damage_force_threshold_n = 0.0;
    std::int64_t seeds_over_damage_threshold = 0;
    // Everything that made the number, as (name, value or text): parts built and left out,
    // sphere counts, materials and their sources, assumptions (unpublished knobs).
    std::vector<std::pair<std::string, std::string>> settings;
    // Where the flight stage starts: the geometry's drop point (the scene's drop height is
    // measured down from it) and the planter's travel direction.
    Vec3 drop_point_m = Vec3::Zero();
    Vec3 travel_dir = Vec3::UnitX();
    // The fall ran in DEM (maximal scene): each released event is the seed's first touch of the
    // belt plane at belt_z_m (time, centre, velocity at that touch), not its outlet entry.
    bool fall_in_dem = false;
    double belt_z_m = 0.0;
    double counted_from_s = 0.0; // readings from here on are counted
    std::int64_t seeds_released_counted = 0;
    // DEM-coupled compensation (horizontal disc, compensation.mode self): the miss sensor's
    // detections at the sensor cell, each event's cell_index = the index into `readings` of the
    // empty cell; reseed_release_time_s etc. are filled by the runner from the landings. The
    // motor's speed profile n(t) as it drove the disc. Blocked pockets are plugged (never fill).
    bool compensation_enabled = false;
    std::vector<analytic::CompensationEvent> compensation_events;
    std::vector<analytic::MotorSample> motor_profile;
    std::vector<std::int32_t> blocked_pockets;
};

// Totals over the replicates of a job (the runner's level_settings and the trace's /dem
// attributes read the same numbers): counts, steps and times summed, particles the largest.
struct MeterRunTotals {
    std::int64_t runs = 0;
    std::int64_t seeds_inserted = 0;
    std::int64_t seeds_released = 0;
    std::int64_t seeds_removed = 0;
    std::int64_t seeds_crushed = 0;
    std::int64_t seeds_in_box_at_end = 0;
    std::int64_t seeds_over_damage_threshold = 0;
    std::int64_t steps = 0;
    std::int64_t particle_steps = 0;
    std::int64_t max_particles = 0;
    double simulated_s = 0.0;
    double cpu_s = 0.0;
    double wall_s = 0.0;

    void add(const MeterRunRecord& run);
    // inserted = in box + released + removed over every run
    bool conserved() const {
        return seeds_inserted == seeds_in_box_at_end + seeds_released + seeds_removed;
    }
};

// Called between chunks of steps (at least every ~0.1 s of wall time): progress in [0, 1] and a
// label; returning false cancels the run (Error{cancelled}).
using MeterProgress = std::function<bool(double fraction, const std::string& stage)>;

// Checkpoints of a long replicate. Every `every_s` simulated seconds (at the first chunk boundary
// at or after each multiple) run_meter hands `sink` its whole state: the engine's
// (dem::Simulation::export_state) and the run's own (record so far, pocket crossings and
// attributions, peaks, counters, the insertion stream's position, the motor commands). Taking one
// changes nothing in the run, so a run with a sink and one without take identical paths. Given a
// `resume` state from such a sink, run_meter builds the meter as usual, restores the state in
// place of the initial fill and goes on: the record it returns equals the uninterrupted run's
// field for field at the same thread count (cpu_s and wall_s add the time spent before the
// checkpoint; the engine timings' seconds are this process's). A state of another scene, seed,
// replicate or settings is Error{invalid_value, "/checkpoint"}.
struct MeterCheckpoints {
    double every_s = 0.0; // 0: no checkpoints
    // save_wall_s: what exporting and encoding the state took.
    std::function<void(std::vector<std::uint8_t> state, double simulated_s, double save_wall_s)>
        sink;
    std::span<const std::uint8_t> resume;
    // Polled at each chunk boundary: true hands `sink` a checkpoint there and then, off the
    // every_s schedule (which it leaves as it was, so the run and its later checkpoints are
    // those of a run without it).
    std::function<bool()> wanted_now;
};

Result<MeterRunRecord> run_meter(const scene::Scene& scene, const MeterRunSettings& settings,
                                 std::uint64_t seed, int replicate,
                                 const MeterProgress& progress = {},
                                 const MeterCheckpoints& checkpoints = {});

} // namespace sowsim::meters
