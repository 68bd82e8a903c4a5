// One DEM replicate of a meter: build geometry and simulation, then run in chunks. Between chunks:
// releases and escapes (observer events of the chunk), pocket read-outs (a chunk ends at each
// pocket's read-out crossing), top-up insertion to the declared layer, the time series, particle
// frames, progress and cancellation. The stages and their data: meter_run_state.hpp.
#include "sowsim/meters/meter_run.hpp"

#include "meter_run_state.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>

namespace sowsim::meters {
namespace {

using detail::MeterRun;

double progress_fraction(const MeterRun& r, double t) {
    return std::clamp(std::max(static_cast<double>(r.tally.counted_releases) /
                                   static_cast<double>(r.settings.releases_wanted),
                               t / r.cadence.t_max),
                      0.0, 1.0);
}

Error cancelled_at(const MeterRun& r, double t) {
    return Error{ErrorCode::cancelled,
                 "cancelled at t = " + detail::num(t) + " s of DEM replicate " +
                     std::to_string(r.replicate + 1),
                 {}};
}

// One chunk of steps up to the next series sample, pocket read-out or the end. The chunk (what
// happens between chunks) depends on simulated time only, so a replicate repeats
// bit-identically; within it, sub-runs of 400 steps keep progress and cancel responsive (well
// under a second for a few hundred seeds). A crush ends the chunk at the trip.
Result<void> run_chunk(MeterRun& r, const MeterProgress& progress) {
    dem::Simulation& sim = r.sim;
    const double t = sim.time_s();
    const double t_stop =
        std::min({t + r.cadence.series_dt, detail::next_readout_time(r, t), r.cadence.t_max});
    std::int64_t steps =
        std::max<std::int64_t>(1, static_cast<std::int64_t>(std::ceil((t_stop - t) / r.dt - 1e-9)));
    Result<void> ran;
    const std::int64_t step_at_chunk = sim.step();
    for (std::int64_t done = 0; done < steps && ran;) {
        // A fixed step count: where run() is split must not depend on the machine (a run()
        // call may rebuild the neighbour lists, which changes the summation order).
        const std::int64_t sub = std::min<std::int64_t>(steps - done, 400);
        ran = sim.run(sub, &r.obs);
        done += sub;
        if (ran && done < steps && progress &&
            !progress(progress_fraction(r, sim.time_s()), r.cadence.stage))
            return cancelled_at(r, sim.time_s());
    }
    r.obs.take_mean();
    for (std::size_t w = 0; w < r.geo.parts.size(); ++w)
        if (r.geo.parts[w].spring)
            r.tally.max_opening[w] =
                std::max(r.tally.max_opening[w], sim.wall_opening_m(r.b.walls[w]));
    if (!ran) {
        if (ran.error().code != ErrorCode::simulation_diverged)
            return ran;
        if (auto ok = detail::take_out_crushed(r, ran.error()); !ok)
            return ok;
        steps = sim.step() - step_at_chunk; // the chunk ends at the trip
    }
    r.rec.steps += steps;
    r.rec.particle_steps += steps * static_cast<std::int64_t>(sim.body_count());
    r.tally.max_particles =
        std::max<std::int64_t>(r.tally.max_particles, static_cast<std::int64_t>(sim.body_count()));
    return {};
}

// At the first chunk boundary at or after each multiple of every_s, or when asked.
Result<void> maybe_checkpoint(MeterRun& r, const MeterCheckpoints& checkpoints, double tn) {
    detail::Cadence& c = r.cadence;
    const bool scheduled = c.cp_every > 0.0 && tn >= c.next_checkpoint_t - 0.5 * r.dt;
    if (scheduled)
        while (c.next_checkpoint_t <= tn + 0.5 * r.dt)
            c.next_checkpoint_t += c.cp_every;
    if (!scheduled && !(checkpoints.wanted_now && checkpoints.wanted_now()))
        return {};
    if (!checkpoints.sink)
        return {};
    const auto save0 = std::chrono::steady_clock::now();
    auto state = detail::save_state(r);
    if (!state)
        return state.take_error();
    checkpoints.sink(
        std::move(*state), tn,
        std::chrono::duration<double>(std::chrono::steady_clock::now() - save0).count());
    return {};
}

Result<void> between_chunks(MeterRun& r, const MeterProgress& progress,
                            const MeterCheckpoints& checkpoints) {
    const double tn = r.sim.time_s();
    detail::handle_removed(r);
    detail::read_pockets(r, tn);
    if (auto ok = detail::apply_boosts(r); !ok)
        return ok;
    detail::Cadence& c = r.cadence;
    if (tn >= c.next_series_t - 0.5 * r.dt) {
        detail::sample_series(r, tn);
        c.next_series_t += c.series_dt;
    }
    if (c.next_snapshot_step >= 0 && r.sim.step() >= c.next_snapshot_step) {
        detail::take_frame(r, tn);
        c.next_snapshot_step = r.sim.step() + r.settings.snapshot_every_steps;
    }
    if (auto ok = detail::top_up(r); !ok)
        return ok;
    if (tn >= r.pockets.count_from_s)
        c.stage = "releasing";
    if (progress && !progress(progress_fraction(r, tn), c.stage))
        return cancelled_at(r, tn);
    return maybe_checkpoint(r, checkpoints, tn);
}

// The initial fill, or the state resumed from.
Result<void> start(MeterRun& r, const MeterCheckpoints& checkpoints) {
    if (!checkpoints.resume.empty())
        return detail::restore_state(r, checkpoints.resume);
    if (auto ok = detail::top_up(r); !ok)
        return ok;
    // The check needs the seeds in place (smallest sphere, pairs in use).
    r.ts = r.sim.time_step_report();
    r.rec.rayleigh_time_s = r.ts.rayleigh_time_s;
    if (!r.settings.force_time_step)
        return r.sim.check_time_step();
    return {};
}

} // namespace

Result<MeterRunRecord> run_meter(const scene::Scene& scene, const MeterRunSettings& settings,
                                 std::uint64_t seed, int replicate, const MeterProgress& progress,
                                 const MeterCheckpoints& checkpoints) {
    const auto wall0 = std::chrono::steady_clock::now();
    const double cpu0 = detail::cpu_now_s();
    detail::RunSetup setup;
    if (auto ok = detail::set_up_run(setup, scene, settings, seed, replicate); !ok)
        return ok.take_error();
    MeterRun r(scene, settings, seed, replicate, setup, wall0, cpu0);
    r.cadence.cp_every = checkpoints.every_s > 0.0 ? std::max(checkpoints.every_s, r.dt) : 0.0;
    r.cadence.next_checkpoint_t = r.cadence.cp_every;
    if (auto ok = start(r, checkpoints); !ok)
        return ok.take_error();
    for (;;) {
        const double t = r.sim.time_s();
        if (r.tally.counted_releases >= settings.releases_wanted ||
            t >= r.cadence.t_max - 0.5 * r.dt)
            break;
        if (auto ok = run_chunk(r, progress); !ok)
            return ok.take_error();
        if (auto ok = between_chunks(r, progress, checkpoints); !ok)
            return ok.take_error();
    }
    return detail::finish_run(r);
}

void MeterRunTotals::add(const MeterRunRecord& run) {
    ++runs;
    seeds_inserted += run.seeds_inserted;
    seeds_released += run.seeds_released;
    seeds_removed += run.seeds_removed;
    seeds_crushed += run.seeds_crushed;
    seeds_in_box_at_end += run.seeds_in_box_at_end;
    seeds_over_damage_threshold += run.seeds_over_damage_threshold;
    steps += run.steps;
    particle_steps += run.particle_steps;
    max_particles = std::max(max_particles, run.max_particles);
    simulated_s += run.simulated_s;
    cpu_s += run.cpu_s;
    wall_s += run.wall_s;
}

} // namespace sowsim::meters
