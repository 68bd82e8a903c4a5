// The byte codec of MeterRunRecord and of a DEM job's progress (see meter_checkpoint.hpp).
// Fields are written one by one (no struct images), so padding never reaches the bytes and a
// record read back compares equal field by field.
#include "sowsim/meters/meter_checkpoint.hpp"

#include <omp.h>

#include <algorithm>
#include <charconv>

namespace sowsim::meters {

using dem::ByteReader;
using dem::ByteWriter;

namespace {

constexpr std::string_view kJobMagic = "SOWDEMJB";
constexpr std::uint32_t kJobVersion = 3; // 2: the record's fall stage; 3: events' partners

} // namespace

void encode_record(ByteWriter& w, const MeterRunRecord& rec) {
    w.put<std::uint64_t>(rec.events.size());
    for (const SeedEvent& e : rec.events) {
        w.put(static_cast<std::int32_t>(e.kind));
        w.put(e.time_s);
        w.put(e.body);
        w.put(e.pocket);
        w.put(e.pocket_pass);
        dem::put_vec3(w, e.position_m);
        dem::put_vec3(w, e.velocity_m_s);
        dem::put_bool(w, e.counted);
        w.put(e.zone_angle_rad);
        w.put(e.partner_part);
        w.put(e.partner_body);
        w.put(e.partner_overlap);
    }
    w.put<std::uint64_t>(rec.readings.size());
    for (const PocketReading& p : rec.readings) {
        w.put(p.time_s);
        w.put(p.pocket);
        w.put(p.pass);
        w.put(p.seeds);
        dem::put_bool(w, p.counted);
    }
    w.put<std::uint64_t>(rec.peaks.size());
    for (const SeedPeak& p : rec.peaks) {
        w.put(p.body);
        w.put(p.max_contact_force_n);
    }
    w.put<std::uint64_t>(rec.series.size());
    for (const SeriesSample& s : rec.series) {
        w.put(s.time_s);
        w.put(s.seeds_in_box);
        w.put(s.seeds_total);
        w.put(s.shaft_torque_nm);
        w.put(s.shaft_power_w);
        w.put(s.kinetic_energy_j);
        w.put(s.rotor_omega_rad_s);
    }
    w.put<std::uint64_t>(rec.frames.size());
    for (const ParticleFrame& f : rec.frames) {
        w.put(f.time_s);
        w.put_vec(f.body);
        w.put_vec(f.clump_template);
        for (const auto* v :
             {&f.x, &f.y, &f.z, &f.qw, &f.qx, &f.qy, &f.qz, &f.vx, &f.vy, &f.vz, &f.radius_m})
            w.put_vec(*v);
        w.put<std::uint64_t>(f.parts.size());
        for (const PartPose& p : f.parts) {
            w.put_string(p.name);
            dem::put_vec3(w, p.translation_m);
            w.put(p.rotation.w());
            w.put(p.rotation.x());
            w.put(p.rotation.y());
            w.put(p.rotation.z());
        }
    }
    for (std::int64_t v :
         {rec.seeds_inserted, rec.seeds_released, rec.seeds_removed, rec.seeds_crushed,
          rec.seeds_in_box_at_end, rec.steps, rec.particle_steps, rec.max_particles,
          rec.seeds_over_damage_threshold, rec.seeds_released_counted})
        w.put(v);
    for (double v : {rec.simulated_s, rec.dt_s, rec.rayleigh_time_s, rec.cpu_s, rec.wall_s,
                     rec.damage_force_threshold_n, rec.counted_from_s})
        w.put(v);
    w.put<std::uint64_t>(rec.settings.size());
    for (const auto& [k, v] : rec.settings) {
        w.put_string(k);
        w.put_string(v);
    }
    dem::put_vec3(w, rec.drop_point_m);
    dem::put_vec3(w, rec.travel_dir);
    dem::put_bool(w, rec.compensation_enabled);
    dem::put_bool(w, rec.fall_in_dem);
    w.put(rec.belt_z_m);
    w.put_vec(rec.compensation_events);
    w.put_vec(rec.motor_profile);
    w.put_vec(rec.blocked_pockets);
}

bool decode_record(ByteReader& r, MeterRunRecord& rec) {
    std::uint64_t n = 0;
    r.get_count(n, 61 + 8 + 4 + 8 + 8 + 8, "record events"); // + zone angle, partner
    rec.events.assign(static_cast<std::size_t>(n), SeedEvent{});
    for (SeedEvent& e : rec.events) {
        std::int32_t kind = 0;
        r.get(kind, "event kind");
        if (kind < 0 || kind > static_cast<std::int32_t>(SeedEventKind::crushed))
            return r.fail("event kind", std::to_string(kind) + " is not a kind");
        e.kind = static_cast<SeedEventKind>(kind);
        r.get(e.time_s, "event time");
        r.get(e.body, "event body");
        r.get(e.pocket, "event pocket");
        r.get(e.pocket_pass, "event pass");
        dem::get_vec3(r, e.position_m, "event position");
        dem::get_vec3(r, e.velocity_m_s, "event velocity");
        dem::get_bool(r, e.counted, "event counted");
        r.get(e.zone_angle_rad, "event zone angle");
        r.get(e.partner_part, "event partner part");
        r.get(e.partner_body, "event partner body");
        r.get(e.partner_overlap, "event partner overlap");
    }
    r.get_count(n, 25, "record readings");
    rec.readings.assign(static_cast<std::size_t>(n), PocketReading{});
    for (PocketReading& p : rec.readings) {
        r.get(p.time_s, "reading time");
        r.get(p.pocket, "reading pocket");
        r.get(p.pass, "reading pass");
        r.get(p.seeds, "reading seeds");
        dem::get_bool(r, p.counted, "reading counted");
    }
    r.get_count(n, 12, "record peaks");
    rec.peaks.assign(static_cast<std::size_t>(n), SeedPeak{});
    for (SeedPeak& p : rec.peaks) {
        r.get(p.body, "peak body");
        r.get(p.max_contact_force_n, "peak force");
    }
    r.get_count(n, 48, "record series");
    rec.series.assign(static_cast<std::size_t>(n), SeriesSample{});
    for (SeriesSample& s : rec.series) {
        r.get(s.time_s, "series time");
        r.get(s.seeds_in_box, "series seeds in box");
        r.get(s.seeds_total, "series seeds");
        r.get(s.shaft_torque_nm, "series torque");
        r.get(s.shaft_power_w, "series power");
        r.get(s.kinetic_energy_j, "series kinetic energy");
        r.get(s.rotor_omega_rad_s, "series omega");
    }
    r.get_count(n, 8 + 13 * 8, "record frames");
    rec.frames.assign(static_cast<std::size_t>(n), ParticleFrame{});
    for (ParticleFrame& f : rec.frames) {
        r.get(f.time_s, "frame time");
        r.get_vec(f.body, "frame bodies");
        r.get_vec(f.clump_template, "frame templates");
        for (auto* v :
             {&f.x, &f.y, &f.z, &f.qw, &f.qx, &f.qy, &f.qz, &f.vx, &f.vy, &f.vz, &f.radius_m})
            r.get_vec(*v, "frame arrays");
        std::uint64_t np = 0;
        r.get_count(np, 8 + 7 * 8, "frame parts");
        f.parts.assign(static_cast<std::size_t>(np), PartPose{});
        for (PartPose& p : f.parts) {
            r.get_string(p.name, "frame part name");
            dem::get_vec3(r, p.translation_m, "frame part translation");
            double qw = 1, qx = 0, qy = 0, qz = 0;
            r.get(qw, "frame part rotation");
            r.get(qx, "frame part rotation");
            r.get(qy, "frame part rotation");
            r.get(qz, "frame part rotation");
            p.rotation = dem::Quat(qw, qx, qy, qz);
        }
    }
    for (std::int64_t* v :
         {&rec.seeds_inserted, &rec.seeds_released, &rec.seeds_removed, &rec.seeds_crushed,
          &rec.seeds_in_box_at_end, &rec.steps, &rec.particle_steps, &rec.max_particles,
          &rec.seeds_over_damage_threshold, &rec.seeds_released_counted})
        r.get(*v, "record counts");
    for (double* v : {&rec.simulated_s, &rec.dt_s, &rec.rayleigh_time_s, &rec.cpu_s, &rec.wall_s,
                      &rec.damage_force_threshold_n, &rec.counted_from_s})
        r.get(*v, "record figures");
    r.get_count(n, 16, "record settings");
    rec.settings.assign(static_cast<std::size_t>(n), {});
    for (auto& [k, v] : rec.settings) {
        r.get_string(k, "setting name");
        r.get_string(v, "setting value");
    }
    dem::get_vec3(r, rec.drop_point_m, "drop point");
    dem::get_vec3(r, rec.travel_dir, "travel direction");
    dem::get_bool(r, rec.compensation_enabled, "compensation");
    dem::get_bool(r, rec.fall_in_dem, "fall stage");
    r.get(rec.belt_z_m, "belt plane");
    r.get_vec(rec.compensation_events, "compensation events");
    r.get_vec(rec.motor_profile, "motor profile");
    r.get_vec(rec.blocked_pockets, "blocked pockets");
    return r.ok();
}

int process_threads() {
    return std::max(1, omp_get_max_threads());
}

int engine_threads(const MeterRunRecord& record, int process_threads) {
    for (const auto& [name, value] : record.settings) {
        if (name != "threads")
            continue;
        if (value.rfind("all", 0) == 0)
            return process_threads;
        int n = 0;
        const auto [end, ec] = std::from_chars(value.data(), value.data() + value.size(), n);
        return ec == std::errc() && end == value.data() + value.size() && n > 0 ? n : 0;
    }
    return 0;
}

std::string thread_resume_note(const MeterRunRecord& rec, int replicate, int written_threads,
                               int resumed_threads, bool& differs) {
    differs = false;
    if (written_threads == resumed_threads)
        return {};
    const int before = engine_threads(rec, written_threads);
    const int after = engine_threads(rec, resumed_threads);
    const std::string head = "replicate " + std::to_string(replicate + 1) +
                             " resumed from a checkpoint written at " +
                             std::to_string(written_threads) + " OpenMP threads by a process of " +
                             std::to_string(resumed_threads) + ": ";
    if (before > 0 && before == after)
        return head + "its DEM engine ran on " + std::to_string(after) +
               " thread(s) either way, so it is bit-identical to an uninterrupted run";
    differs = true;
    // Across thread counts the engine sums a sphere's contact forces in another grouping.
    return head + "its DEM engine ran on " +
           (before > 0 ? std::to_string(before) : std::string("an unknown count of")) +
           " thread(s) before and " +
           (after > 0 ? std::to_string(after) : std::string("an unknown count")) +
           " after, so it agrees with an uninterrupted run to rounding, not bit for bit "
           "(bit-identity is promised at the same thread count only)";
}

std::vector<std::uint8_t> encode_job_progress(const DemJobProgress& p) {
    ByteWriter w;
    w.put_string(p.key);
    w.put<std::int32_t>(p.threads);
    w.put<std::uint64_t>(p.finished.size());
    for (const MeterRunRecord& rec : p.finished)
        encode_record(w, rec);
    w.put_bytes(p.running);
    w.put(p.running_simulated_s);
    const auto payload = w.take();
    return dem::frame(kJobMagic, kJobVersion, payload);
}

Result<DemJobProgress> decode_job_progress(std::span<const std::uint8_t> bytes,
                                           const std::string& expected_key) {
    auto payload = dem::unframe(bytes, kJobMagic, kJobVersion, "DEM job checkpoint");
    if (!payload)
        return payload.take_error();
    ByteReader r(*payload);
    DemJobProgress p;
    r.get_string(p.key, "job key");
    if (r.ok() && p.key != expected_key)
        return Error::at(ErrorCode::invalid_value, "/checkpoint",
                         "DEM job checkpoint refused: written for '" + p.key + "', this job is '" +
                             expected_key + "'");
    std::int32_t threads = 0;
    r.get(threads, "writer threads");
    if (r.ok() && (threads < 1 || threads > 4096))
        r.fail("writer threads", std::to_string(threads) + " is not a thread count");
    p.threads = threads;
    std::uint64_t n = 0;
    r.get_count(n, 64, "finished replicates");
    p.finished.assign(static_cast<std::size_t>(n), MeterRunRecord{});
    for (MeterRunRecord& rec : p.finished)
        decode_record(r, rec);
    r.get_bytes(p.running, "running replicate");
    r.get(p.running_simulated_s, "running replicate time");
    if (!r.ok())
        return Error::at(ErrorCode::invalid_value, "/checkpoint",
                         "DEM job checkpoint refused: " + r.error());
    if (!r.at_end())
        return Error::at(ErrorCode::invalid_value, "/checkpoint",
                         "DEM job checkpoint refused: " + std::to_string(r.remaining()) +
                             " bytes left over");
    return p;
}

} // namespace sowsim::meters
