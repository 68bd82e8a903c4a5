// Internal: the stages of one DEM replicate of a meter (run_meter, meter_run.cpp) and the data
// each keeps. Set-up builds the meter once (meter_run_setup.cpp); the loop then alternates a step
// chunk (meter_run.cpp, crushes from the overlap guard in meter_run_events.cpp) with the work
// between chunks: releases and removals (meter_run_events.cpp), pocket read-outs and the motor of
// the compensation (meter_run_pockets.cpp), top-up insertion (meter_run_feed.cpp), the time series
// and particle frames (meter_run_observe.cpp), checkpoints (meter_run_checkpoint.cpp); the summary
// (meter_run_summary.cpp) closes the record. Random numbers: RandomStream(seed, stream of
// (replicate, purpose)) only.
#pragma once

#include "run_build.hpp"
#include "run_seeds.hpp"
#include "sowsim/common/random.hpp"
#include "sowsim/meters/dem_fall.hpp"
#include "sowsim/meters/meter_geometry.hpp"
#include "sowsim/meters/meter_run.hpp"

#include <chrono>
#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <vector>

namespace sowsim::meters::detail {

double cpu_now_s();
std::string num(double v);

enum class Purpose : std::uint64_t { templates = 11, insertion = 12 };
std::uint64_t stream_id(int replicate, Purpose p);

class Collector final : public dem::Observer {
public:
    dem::RegionIdx outlet;
    std::vector<dem::BodyRemoved> removed; // this chunk
    dem::Sample last;
    std::vector<dem::WallLoad> walls_mean;
    // Step-weighted wall loads over the sub-runs of one chunk (reset by take_mean()).
    std::vector<dem::WallLoad> acc;
    std::int64_t acc_steps = 0, last_step = 0;
    void on_sample(const dem::Sample& s) override;
    void take_mean();
    void on_removed(const dem::BodyRemoved& e) override { removed.push_back(e); }
};

struct Attribution {
    std::int32_t pocket = -1;
    std::int64_t pass = -1;
    std::int64_t reading = -1; // index into the record's readings
};

// Set-up: the meter as built, fixed once the loop starts (the rotor's motion lives in
// PocketClock, which the compensation motor may change).
struct RunSetup {
    MeterGeometry geo;
    // Induced misses: plugged pockets, and the parts that turn with the rotor (disc and plugs).
    std::vector<std::int32_t> blocked;
    std::vector<std::size_t> rotor_parts;
    bool self_comp = false;
    OneSphereRule sphere_rule = OneSphereRule::volume_equivalent;
    SeedTemplates seeds;
    bool fall_in_dem = false;
    dem::Box outlet_box, region_of_interest; // the builder's, before the maximal scene's
    FallStage fall;
    std::optional<BuiltRun> built;
};

// Builds `s` in place (the simulation refers to nothing in it, but it is never moved either).
Result<void> set_up_run(RunSetup& s, const scene::Scene& scene, const MeterRunSettings& settings,
                        std::uint64_t seed, int replicate);

// Pocket read-outs: when each pocket crosses the read-out angle, and which seeds it carried.
struct PocketClock {
    int npk = 0;
    double omega0 = 0.0;                // |nominal rotor speed|
    double sense = 1.0;                 // direction of travel
    geometry::RigidMotion rotor_motion; // replaced when the motor changes omega
    std::vector<std::int64_t> crossings, passes;
    std::map<std::uint32_t, Attribution> attributed;
    double count_from_s = 0.0; // readings from here on are counted
};

// Self-compensation's motor: the commands so far and the detected misses not yet acted on.
struct MotorDrive {
    std::vector<geometry::ProfilePoint> commands;
    std::vector<double> pending_boosts; // read-out times of detected misses
    double cell_dt = 0.0;               // one pitch at the nominal speed
};

// Top-up insertion to the declared layer.
struct Feed {
    RandomStream irng;
    // Maximal scene: the radius at which each seed touches the belt (a sphere's own; a clump's
    // bounding radius, whatever its orientation at the touch).
    std::map<std::uint32_t, double> touch_radius;
};

struct Tally {
    std::int64_t counted_releases = 0;
    std::int64_t max_particles = 0;
    std::map<std::uint32_t, double> peaks;
    std::vector<double> max_opening; // sprung parts, at chunk ends
};

// Time series, particle frames, progress and checkpoint cadence.
struct Cadence {
    double t_max = 0.0;
    double series_dt = 0.0;
    double next_series_t = 0.0;
    std::int64_t next_snapshot_step = -1;
    std::string stage = "filling";
    double cp_every = 0.0;
    double next_checkpoint_t = 0.0;
    double cpu_before_s = 0.0, wall_before_s = 0.0; // spent before the checkpoint resumed from
    std::string state_key;                          // the run's identity in its checkpoints
};

struct MeterRun {
    MeterRun(const scene::Scene& scene, const MeterRunSettings& settings, std::uint64_t seed,
             int replicate, RunSetup& setup, std::chrono::steady_clock::time_point wall0,
             double cpu0);

    const scene::Scene& scene;
    const MeterRunSettings& settings;
    const std::uint64_t seed;
    const int replicate;
    RunSetup& setup;
    MeterGeometry& geo;
    const SeedTemplates& seeds;
    BuiltRun& b;
    dem::Simulation& sim;
    const std::chrono::steady_clock::time_point wall0;
    const double cpu0;
    double dt = 0.0;
    double damage_n = 0.0;
    double gravity_m_s2 = 0.0;
    std::size_t rotor_wall = 0;

    MeterRunRecord rec;
    Collector obs;
    dem::TimeStepReport ts;
    PocketClock pockets;
    MotorDrive motor;
    Feed feed;
    Tally tally;
    Cadence cadence;
};

// Feed (meter_run_feed.cpp).
int seeds_in(const dem::Simulation& sim, const dem::Box& box);
Result<void> top_up(MeterRun& r);

// Events (meter_run_events.cpp): releases and removals the chunk's observer saw; a seed squeezed
// past the overlap guard taken out as crushed, or the run's error naming the guard.
void handle_removed(MeterRun& r);
Result<void> take_out_crushed(MeterRun& r, const Error& tripped);

// Pockets and the compensation motor (meter_run_pockets.cpp).
void start_pocket_clock(MeterRun& r);
void read_pockets(MeterRun& r, double t);
double next_readout_time(const MeterRun& r, double t);
Result<void> drive_motor(MeterRun& r);
Result<void> apply_boosts(MeterRun& r);

// Observers (meter_run_observe.cpp).
void sample_series(MeterRun& r, double t);
void take_frame(MeterRun& r, double t);

// Checkpoints (meter_run_checkpoint.cpp).
std::string state_key(const MeterRun& r);
Result<std::vector<std::uint8_t>> save_state(MeterRun& r);
Result<void> restore_state(MeterRun& r, std::span<const std::uint8_t> bytes);

// Summary (meter_run_summary.cpp): peaks, counts and the conservation check, then the settings.
Result<MeterRunRecord> finish_run(MeterRun& r);

} // namespace sowsim::meters::detail
