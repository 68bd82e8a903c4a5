// A replicate's checkpoint: the engine's state and the run's own (record so far, pocket crossings
// and attributions, peaks, counters, the insertion stream's position, the motor commands), framed
// with the run's identity so that a state of another run is refused.
#include "meter_run_state.hpp"

#include "sowsim/meters/meter_checkpoint.hpp"

namespace sowsim::meters::detail {
namespace {

constexpr std::string_view kStateMagic = "SOWDEMMT";
constexpr std::uint32_t kStateVersion = 3; // 2: touch radii of the maximal scene; 3: partners

Error refuse(const std::string& why) {
    return Error::at(ErrorCode::invalid_value, "/checkpoint",
                     "DEM replicate checkpoint refused: " + why);
}

// The run's own state after the record, in the order save_state writes it.
void read_run_state(MeterRun& r, dem::ByteReader& in, std::uint64_t& draws) {
    in.get_vec(r.pockets.crossings, "pocket crossings");
    in.get_vec(r.pockets.passes, "pocket passes");
    std::uint64_t n = 0;
    in.get_count(n, 4 + 4 + 2 * 8, "attributions"); // body, pocket, pass, reading
    for (std::uint64_t k = 0; k < n && in.ok(); ++k) {
        std::uint32_t id = 0;
        Attribution a;
        in.get(id, "attribution body");
        in.get(a.pocket, "attribution pocket");
        in.get(a.pass, "attribution pass");
        in.get(a.reading, "attribution reading");
        r.pockets.attributed[id] = a;
    }
    in.get_vec(r.tally.max_opening, "spring openings");
    dem::get_map(in, r.tally.peaks, "peak forces");
    dem::get_map(in, r.feed.touch_radius, "touch radii");
    in.get(r.tally.counted_releases, "counted releases");
    in.get(r.cadence.next_snapshot_step, "next snapshot");
    in.get(r.cadence.next_series_t, "next series sample");
    in.get(r.tally.max_particles, "max particles");
    in.get_string(r.cadence.stage, "stage");
    in.get_vec(r.motor.commands, "motor commands");
    in.get(draws, "insertion stream position");
    in.get(r.obs.last_step, "last sample step");
    in.get(r.ts.hertz_contact_time_s, "contact time");
    in.get(r.ts.steps_per_contact, "steps per contact");
    in.get(r.ts.impact_speed_m_s, "impact speed");
    in.get(r.cadence.cpu_before_s, "cpu seconds");
    in.get(r.cadence.wall_before_s, "wall seconds");
    in.get(r.cadence.next_checkpoint_t, "next checkpoint");
}

} // namespace

// A state of another replicate, seed or level is refused.
std::string state_key(const MeterRun& r) {
    const MeterRunSettings& st = r.settings;
    return std::to_string(r.seed) + "/" + std::to_string(r.replicate) + "/" + num(r.dt) + "/" +
           std::to_string(r.geo.pockets.size()) + "/" + std::to_string(r.geo.parts.size()) + "/" +
           std::to_string(st.spheres_per_seed) + "/" + num(st.shear_modulus_scale) + "/" +
           std::to_string(st.releases_wanted) + "/" + num(st.max_simulated_s) + "/" +
           num(st.settle_s) + "/" + std::to_string(st.snapshot_every_steps) + "/" +
           num(st.series_every_s) + "/" + scene::to_string(st.scene_extent);
}

Result<std::vector<std::uint8_t>> save_state(MeterRun& r) {
    auto engine = r.sim.export_state();
    if (!engine)
        return engine.take_error();
    dem::ByteWriter w;
    w.put_string(r.cadence.state_key);
    w.put_bytes(*engine);
    encode_record(w, r.rec);
    w.put_vec(r.pockets.crossings);
    w.put_vec(r.pockets.passes);
    w.put<std::uint64_t>(r.pockets.attributed.size());
    for (const auto& [id, a] : r.pockets.attributed) {
        w.put(id);
        w.put(a.pocket);
        w.put(a.pass);
        w.put(a.reading);
    }
    w.put_vec(r.tally.max_opening);
    dem::put_map(w, r.tally.peaks);
    dem::put_map(w, r.feed.touch_radius);
    w.put(r.tally.counted_releases);
    w.put(r.cadence.next_snapshot_step);
    w.put(r.cadence.next_series_t);
    w.put(r.tally.max_particles);
    w.put_string(r.cadence.stage);
    w.put_vec(r.motor.commands);
    w.put(r.feed.irng.counter());
    w.put(r.obs.last_step);
    w.put(r.ts.hertz_contact_time_s);
    w.put(r.ts.steps_per_contact);
    w.put(r.ts.impact_speed_m_s);
    w.put(r.cadence.cpu_before_s + (cpu_now_s() - r.cpu0));
    w.put(r.cadence.wall_before_s +
          std::chrono::duration<double>(std::chrono::steady_clock::now() - r.wall0).count());
    w.put(r.cadence.next_checkpoint_t);
    const auto payload = w.take();
    return dem::frame(kStateMagic, kStateVersion, payload);
}

Result<void> restore_state(MeterRun& r, std::span<const std::uint8_t> bytes) {
    auto payload = dem::unframe(bytes, kStateMagic, kStateVersion, "DEM replicate checkpoint");
    if (!payload)
        return payload.take_error();
    dem::ByteReader in(*payload);
    std::string key;
    in.get_string(key, "run key");
    if (in.ok() && key != r.cadence.state_key)
        return refuse("written for run '" + key + "', this run is '" + r.cadence.state_key + "'");
    std::vector<std::uint8_t> engine;
    in.get_bytes(engine, "engine state");
    decode_record(in, r.rec);
    std::uint64_t draws = 0;
    read_run_state(r, in, draws);
    if (!in.ok())
        return refuse(in.error());
    if (!in.at_end())
        return refuse(std::to_string(in.remaining()) + " bytes left over");
    const auto npk = static_cast<std::size_t>(r.pockets.npk);
    if (r.pockets.crossings.size() != npk || r.pockets.passes.size() != npk ||
        r.tally.max_opening.size() != r.geo.parts.size())
        return refuse("pocket or part counts differ from this meter's");
    for (const auto& [id, a] : r.pockets.attributed)
        if (a.reading < 0 || static_cast<std::size_t>(a.reading) >= r.rec.readings.size())
            return refuse("an attribution names reading " + std::to_string(a.reading));
    if (auto ok = r.sim.import_state(engine); !ok)
        return ok;
    // The insertion stream is counter-based: its position is the number of draws made.
    while (r.feed.irng.counter() < draws)
        (void)r.feed.irng.next_u64();
    if (!r.motor.commands.empty())
        if (auto ok = drive_motor(r); !ok)
            return ok;
    r.ts.rayleigh_time_s = r.rec.rayleigh_time_s;
    r.ts.clump = r.sim.time_step_report().clump; // set-up and the seeds present: as at the start
    return {};
}

} // namespace sowsim::meters::detail
