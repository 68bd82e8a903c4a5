// The /dem group of schemas/trace.md: what a DEM replicate recorded (meters::MeterRunRecord),
// pooled over replicates like the analytic tables, plus the particle frames.
#include "dem_trace.hpp"

#include "sowsim/meters/meter_run.hpp"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <cstdio>

namespace sowsim::trace::detail {
namespace {

using meters::MeterRunRecord;

struct Rep {
    const MeterRunRecord* record;
    std::int32_t replicate;
};

// Bytes one particle of a frame takes in the file (body, template, 3 + 4 + 3 doubles, radius).
constexpr std::uint64_t kParticleBytes = 8 + 4 + 8 * (3 + 4 + 3 + 1);

std::string frame_name(std::size_t n) {
    char buf[16];
    std::snprintf(buf, sizeof buf, "%06zu", n);
    return buf;
}

template <class Row>
std::vector<std::int32_t>& replicate_column(DemColumns& c, const std::vector<Rep>& reps,
                                            const Row& rows, std::size_t total) {
    auto& col = c.new_i32(total);
    for (const auto& r : reps)
        col.insert(col.end(), rows(*r.record).size(), r.replicate);
    return col;
}

void add_runs(DemColumns& c, TraceContent& t, const std::vector<Rep>& reps) {
    auto& ds = t.datasets;
    const std::size_t n = reps.size();
    auto& rep = c.new_i32(n);
    auto& inserted = c.new_i64(n);
    auto& released = c.new_i64(n);
    auto& removed = c.new_i64(n);
    auto& in_box = c.new_i64(n);
    auto& steps = c.new_i64(n);
    auto& particle_steps = c.new_i64(n);
    auto& max_particles = c.new_i64(n);
    auto& over = c.new_i64(n);
    auto& simulated = c.new_f64(n);
    auto& dt = c.new_f64(n);
    auto& rayleigh = c.new_f64(n);
    auto& cpu = c.new_f64(n);
    auto& wall = c.new_f64(n);
    auto& threshold = c.new_f64(n);
    std::vector<std::string> settings;
    for (const auto& r : reps) {
        const MeterRunRecord& m = *r.record;
        rep.push_back(r.replicate);
        inserted.push_back(m.seeds_inserted);
        released.push_back(m.seeds_released);
        removed.push_back(m.seeds_removed);
        in_box.push_back(m.seeds_in_box_at_end);
        steps.push_back(m.steps);
        particle_steps.push_back(m.particle_steps);
        max_particles.push_back(m.max_particles);
        over.push_back(m.seeds_over_damage_threshold);
        simulated.push_back(m.simulated_s);
        dt.push_back(m.dt_s);
        rayleigh.push_back(m.rayleigh_time_s);
        cpu.push_back(m.cpu_s);
        wall.push_back(m.wall_s);
        threshold.push_back(m.damage_force_threshold_n);
        settings.push_back(settings_json(m));
    }
    const std::string p = "/dem/runs/";
    ds.push_back(DatasetSpec::i32(p + "replicate", rep, "", "replicate"));
    ds.push_back(DatasetSpec::i64(p + "seeds_inserted", inserted, "1", "seeds inserted"));
    ds.push_back(
        DatasetSpec::i64(p + "seeds_released", released, "1", "seeds released through the outlet"));
    ds.push_back(DatasetSpec::i64(p + "seeds_removed", removed, "1",
                                  "seeds that left the region of interest elsewhere"));
    ds.push_back(DatasetSpec::i64(p + "seeds_in_box_at_end", in_box, "1",
                                  "seeds in the meter at the end: inserted = in box + released + "
                                  "removed"));
    ds.push_back(DatasetSpec::i64(p + "steps", steps, "1", "time steps integrated"));
    ds.push_back(DatasetSpec::i64(p + "particle_steps", particle_steps, "1",
                                  "sum over steps of the particles present"));
    ds.push_back(DatasetSpec::i64(p + "max_particles", max_particles, "1",
                                  "most particles present at once"));
    ds.push_back(DatasetSpec::i64(p + "seeds_over_damage_threshold", over, "1",
                                  "seeds whose largest contact force passed the threshold"));
    ds.push_back(DatasetSpec::f64(p + "simulated_s", simulated, "s", "simulated time"));
    ds.push_back(DatasetSpec::f64(p + "dt_s", dt, "s", "time step"));
    ds.push_back(DatasetSpec::f64(p + "rayleigh_time_s", rayleigh, "s",
                                  "Rayleigh time of the smallest seed sphere"));
    ds.push_back(DatasetSpec::f64(p + "cpu_s", cpu, "s", "CPU time of the run"));
    ds.push_back(DatasetSpec::f64(p + "wall_s", wall, "s", "wall time of the run"));
    ds.push_back(DatasetSpec::f64(p + "damage_force_threshold_n", threshold, "N",
                                  "damage proxy threshold on the largest contact force"));
    ds.push_back(DatasetSpec::strings(p + "settings", std::move(settings),
                                      "JSON object: everything that made the number (parts built "
                                      "and left out, spheres per seed, materials, assumptions)"));
    t.group_descriptions.push_back(
        {"/dem/runs", std::string("one row per replicate: counts, time step, cost, settings")});

    // Totals over the replicates as attributes of /dem (h5py: f["/dem"].attrs).
    std::int64_t tot_inserted = 0, tot_released = 0, tot_removed = 0, tot_in_box = 0, tot_steps = 0,
                 tot_particle_steps = 0, most_particles = 0, tot_over = 0;
    double tot_simulated = 0, tot_cpu = 0, tot_wall = 0;
    for (const auto& r : reps) {
        const MeterRunRecord& m = *r.record;
        tot_inserted += m.seeds_inserted;
        tot_released += m.seeds_released;
        tot_removed += m.seeds_removed;
        tot_in_box += m.seeds_in_box_at_end;
        tot_steps += m.steps;
        tot_particle_steps += m.particle_steps;
        most_particles = std::max(most_particles, m.max_particles);
        tot_over += m.seeds_over_damage_threshold;
        tot_simulated += m.simulated_s;
        tot_cpu += m.cpu_s;
        tot_wall += m.wall_s;
    }
    const MeterRunRecord& first = *reps.front().record;
    auto attr = [&t](const char* name, AttributeValue v) {
        t.group_attributes.push_back({"/dem", {name, std::move(v)}});
    };
    attr("replicates", static_cast<std::int64_t>(reps.size()));
    attr("seeds_inserted", tot_inserted);
    attr("seeds_released", tot_released);
    attr("seeds_removed", tot_removed);
    attr("seeds_in_box_at_end", tot_in_box);
    attr("seeds_conserved",
         std::int64_t{tot_inserted == tot_in_box + tot_released + tot_removed ? 1 : 0});
    attr("steps", tot_steps);
    attr("particle_steps", tot_particle_steps);
    attr("max_particles", most_particles);
    attr("seeds_over_damage_threshold", tot_over);
    attr("simulated_s", tot_simulated);
    attr("cpu_s", tot_cpu);
    attr("wall_s", tot_wall);
    attr("dt_s", first.dt_s);
    attr("rayleigh_time_s", first.rayleigh_time_s);
    attr("damage_force_threshold_n", first.damage_force_threshold_n);
    attr("settings", settings_json(first));
}

void add_series(DemColumns& c, TraceContent& t, const std::vector<Rep>& reps) {
    std::size_t n = 0;
    for (const auto& r : reps)
        n += r.record->series.size();
    auto& time = c.new_f64(n);
    auto& in_box = c.new_i32(n);
    auto& total = c.new_i32(n);
    auto& torque = c.new_f64(n);
    auto& power = c.new_f64(n);
    auto& energy = c.new_f64(n);
    auto& omega = c.new_f64(n);
    for (const auto& r : reps)
        for (const auto& s : r.record->series) {
            time.push_back(s.time_s);
            in_box.push_back(s.seeds_in_box);
            total.push_back(s.seeds_total);
            torque.push_back(s.shaft_torque_nm);
            power.push_back(s.shaft_power_w);
            energy.push_back(s.kinetic_energy_j);
            omega.push_back(s.rotor_omega_rad_s);
        }
    auto& rep = replicate_column(
        c, reps, [](const MeterRunRecord& m) -> const auto& { return m.series; }, n);
    const std::string p = "/dem/series/";
    auto& ds = t.datasets;
    ds.push_back(DatasetSpec::f64(p + "time_s", time, "s", "sample time"));
    ds.push_back(DatasetSpec::i32(p + "seeds_in_box", in_box, "1", "seeds in the seed region"));
    ds.push_back(DatasetSpec::i32(p + "seeds_total", total, "1", "seeds in the simulation"));
    ds.push_back(DatasetSpec::f64(p + "shaft_torque_nm", torque, "N m",
                                  "rotor drive torque about its axis, mean since the last sample"));
    ds.push_back(DatasetSpec::f64(p + "shaft_power_w", power, "W", "rotor drive power"));
    ds.push_back(
        DatasetSpec::f64(p + "kinetic_energy_j", energy, "J", "kinetic energy of the seeds"));
    ds.push_back(DatasetSpec::f64(p + "rotor_omega_rad_s", omega, "rad/s", "rotor angular speed"));
    ds.push_back(DatasetSpec::i32(p + "replicate", rep, "", "replicate"));
    t.group_descriptions.push_back(
        {"/dem/series", std::string("sampled state of the run over time")});
}

void add_events(DemColumns& c, TraceContent& t, const std::vector<Rep>& reps) {
    std::size_t n = 0;
    for (const auto& r : reps)
        n += r.record->events.size();
    auto& kind = c.new_i32(n);
    auto& time = c.new_f64(n);
    auto& body = c.new_i64(n);
    auto& pocket = c.new_i32(n);
    auto& pass = c.new_i64(n);
    auto& position = c.new_f64(3 * n);
    auto& velocity = c.new_f64(3 * n);
    for (const auto& r : reps)
        for (const auto& e : r.record->events) {
            kind.push_back(static_cast<std::int32_t>(e.kind));
            time.push_back(e.time_s);
            body.push_back(static_cast<std::int64_t>(e.body));
            pocket.push_back(e.pocket);
            pass.push_back(e.pocket_pass);
            position.insert(position.end(), {e.position_m.x(), e.position_m.y(), e.position_m.z()});
            velocity.insert(velocity.end(),
                            {e.velocity_m_s.x(), e.velocity_m_s.y(), e.velocity_m_s.z()});
        }
    auto& rep = replicate_column(
        c, reps, [](const MeterRunRecord& m) -> const auto& { return m.events; }, n);
    const std::string p = "/dem/events/";
    auto& ds = t.datasets;
    ds.push_back(DatasetSpec::i32(
        p + "kind", kind, "", "0 released (entered the outlet), 1 removed elsewhere, 2 crushed"));
    ds.push_back(DatasetSpec::f64(p + "time_s", time, "s", "the step it happened"));
    ds.push_back(
        DatasetSpec::i64(p + "body", body, "", "seed body id (stable within a replicate)"));
    ds.push_back(
        DatasetSpec::i32(p + "pocket", pocket, "", "pocket that carried it at readout, -1 none"));
    ds.push_back(DatasetSpec::i64(p + "pass", pass, "",
                                  "which pass of that pocket it was read in, -1 none"));
    ds.push_back(DatasetSpec::f64_matrix(p + "position_m", position, n, 3, "m",
                                         "centre of mass at the event (world x, y, z)"));
    ds.push_back(DatasetSpec::f64_matrix(p + "velocity_m_s", velocity, n, 3, "m/s",
                                         "velocity at the event (world x, y, z)"));
    ds.push_back(DatasetSpec::i32(p + "replicate", rep, "", "replicate"));
    t.group_descriptions.push_back(
        {"/dem/events", std::string("seed releases and removals, time order per replicate")});
}

void add_readings(DemColumns& c, TraceContent& t, const std::vector<Rep>& reps) {
    std::size_t n = 0;
    for (const auto& r : reps)
        n += r.record->readings.size();
    auto& time = c.new_f64(n);
    auto& pocket = c.new_i32(n);
    auto& pass = c.new_i64(n);
    auto& seeds = c.new_i32(n);
    for (const auto& r : reps)
        for (const auto& k : r.record->readings) {
            time.push_back(k.time_s);
            pocket.push_back(k.pocket);
            pass.push_back(k.pass);
            seeds.push_back(k.seeds);
        }
    auto& rep = replicate_column(
        c, reps, [](const MeterRunRecord& m) -> const auto& { return m.readings; }, n);
    const std::string p = "/dem/readings/";
    auto& ds = t.datasets;
    ds.push_back(DatasetSpec::f64(p + "time_s", time, "s", "when the pocket passed readout"));
    ds.push_back(DatasetSpec::i32(p + "pocket", pocket, "", "pocket index"));
    ds.push_back(DatasetSpec::i64(p + "pass", pass, "1", "nth pass of that pocket"));
    ds.push_back(DatasetSpec::i32(p + "seeds", seeds, "1", "seeds in the pocket"));
    ds.push_back(DatasetSpec::i32(p + "replicate", rep, "", "replicate"));
    t.group_descriptions.push_back(
        {"/dem/readings", std::string("pocket occupancy at the readout angle")});
}

void add_peaks(DemColumns& c, TraceContent& t, const std::vector<Rep>& reps) {
    std::size_t n = 0;
    for (const auto& r : reps)
        n += r.record->peaks.size();
    auto& body = c.new_i64(n);
    auto& force = c.new_f64(n);
    auto& over = c.new_i32(n);
    for (const auto& r : reps)
        for (const auto& k : r.record->peaks) {
            body.push_back(static_cast<std::int64_t>(k.body));
            force.push_back(k.max_contact_force_n);
            over.push_back(r.record->damage_force_threshold_n > 0.0 &&
                                   k.max_contact_force_n > r.record->damage_force_threshold_n
                               ? 1
                               : 0);
        }
    auto& rep = replicate_column(
        c, reps, [](const MeterRunRecord& m) -> const auto& { return m.peaks; }, n);
    const std::string p = "/dem/peaks/";
    const double threshold = reps.front().record->damage_force_threshold_n;
    auto& ds = t.datasets;
    ds.push_back(DatasetSpec::i64(p + "body", body, "", "seed body id"));
    auto f = DatasetSpec::f64(p + "max_contact_force_n", force, "N",
                              "largest single contact force over the seed's life (damage proxy)");
    f.attributes.push_back({"damage_force_threshold_n", threshold});
    ds.push_back(std::move(f));
    ds.push_back(DatasetSpec::i32(p + "over_threshold", over, "",
                                  "1: the largest force passed the replicate's threshold"));
    ds.push_back(DatasetSpec::i32(p + "replicate", rep, "", "replicate"));
    t.group_descriptions.push_back(
        {"/dem/peaks", std::string("per seed ever present: largest contact force")});
    t.group_attributes.push_back({"/dem/peaks", {"damage_force_threshold_n", threshold}});
}

void add_frames(DemColumns& c, TraceContent& t, const std::vector<Rep>& reps,
                std::uint64_t budget_bytes) {
    std::size_t recorded = 0;
    std::uint64_t bytes = 0;
    for (const auto& r : reps)
        for (const auto& f : r.record->frames) {
            ++recorded;
            bytes += kParticleBytes * f.x.size();
        }
    // Thin uniformly (every stride-th frame of each replicate) rather than cut the end off.
    const std::uint64_t stride =
        budget_bytes == 0 ? 1
                          : std::max<std::uint64_t>(1, (bytes + budget_bytes - 1) / budget_bytes);
    std::size_t written = 0;
    for (const auto& r : reps) {
        const auto& frames = r.record->frames;
        for (std::size_t k = 0; k < frames.size(); k += stride) {
            const meters::ParticleFrame& f = frames[k];
            const std::size_t n = f.x.size();
            const std::string g = "/dem/frames/" + frame_name(written);
            auto& body = c.new_i64(n);
            for (std::uint32_t b : f.body)
                body.push_back(static_cast<std::int64_t>(b));
            body.resize(n, -1);
            auto& tmpl = c.new_i32(n);
            tmpl.assign(f.clump_template.begin(), f.clump_template.end());
            tmpl.resize(n, -1);
            auto& pos = c.new_f64(3 * n);
            auto& quat = c.new_f64(4 * n);
            auto& vel = c.new_f64(3 * n);
            auto& radius = c.new_f64(n);
            auto at = [](const std::vector<double>& v, std::size_t i) {
                return i < v.size() ? v[i] : 0.0;
            };
            for (std::size_t i = 0; i < n; ++i) {
                pos.insert(pos.end(), {f.x[i], at(f.y, i), at(f.z, i)});
                quat.insert(quat.end(), {at(f.qw, i), at(f.qx, i), at(f.qy, i), at(f.qz, i)});
                vel.insert(vel.end(), {at(f.vx, i), at(f.vy, i), at(f.vz, i)});
                radius.push_back(at(f.radius_m, i));
            }
            auto push = [&t](DatasetSpec spec) {
                spec.compress = true;
                t.datasets.push_back(std::move(spec));
            };
            push(DatasetSpec::i64(g + "/body", body, "", "body id of each particle"));
            push(DatasetSpec::i32(g + "/clump_template", tmpl, "",
                                  "clump template (seed shape and size variant) of each particle"));
            push(DatasetSpec::f64_matrix(g + "/positions_m", pos, n, 3, "m",
                                         "centre of mass (world x, y, z)"));
            push(DatasetSpec::f64_matrix(g + "/orientations", quat, n, 4, "1",
                                         "unit quaternion (w, x, y, z), body to world"));
            push(DatasetSpec::f64_matrix(g + "/velocities_m_s", vel, n, 3, "m/s",
                                         "velocity of the centre of mass"));
            push(DatasetSpec::f64(g + "/radius_m", radius, "m",
                                  "bounding radius (one-sphere seeds: the sphere)"));

            const std::size_t p = f.parts.size();
            std::vector<std::string> names;
            auto& trans = c.new_f64(3 * p);
            auto& rot = c.new_f64(4 * p);
            for (const auto& part : f.parts) {
                names.push_back(part.name);
                trans.insert(trans.end(), {part.translation_m.x(), part.translation_m.y(),
                                           part.translation_m.z()});
                rot.insert(rot.end(), {part.rotation.w(), part.rotation.x(), part.rotation.y(),
                                       part.rotation.z()});
            }
            t.datasets.push_back(DatasetSpec::strings(g + "/parts/name", std::move(names),
                                                      "part name (as GET .../geometry lists)"));
            t.datasets.push_back(
                DatasetSpec::f64_matrix(g + "/parts/translation_m", trans, p, 3, "m",
                                        "translation of the part from its t = 0 placement"));
            t.datasets.push_back(DatasetSpec::f64_matrix(
                g + "/parts/rotation", rot, p, 4, "1",
                "unit quaternion (w, x, y, z) from its t = 0 placement (applied first)"));
            t.group_attributes.push_back({g, {"time_s", f.time_s}});
            t.group_attributes.push_back({g, {"replicate", std::int64_t{r.replicate}}});
            t.group_attributes.push_back({g, {"particles", static_cast<std::int64_t>(n)}});
            ++written;
        }
    }
    t.group_descriptions.push_back(
        {"/dem/frames", std::string("particle snapshots every k steps, one group per frame")});
    t.group_attributes.push_back({"/dem/frames", {"count", static_cast<std::int64_t>(written)}});
    t.group_attributes.push_back(
        {"/dem/frames", {"recorded", static_cast<std::int64_t>(recorded)}});
    t.group_attributes.push_back({"/dem/frames", {"stride", static_cast<std::int64_t>(stride)}});
}

} // namespace

std::string settings_json(const meters::MeterRunRecord& record) {
    nlohmann::json s = nlohmann::json::object();
    for (const auto& [name, value] : record.settings)
        s[name] = value;
    return s.dump();
}

void add_dem_group(DemColumns& columns, TraceContent& content,
                   const std::vector<const meters::MeterRunRecord*>& records,
                   const std::vector<std::int32_t>& replicate_ids,
                   std::uint64_t frame_budget_bytes) {
    std::vector<Rep> reps;
    for (std::size_t i = 0; i < records.size(); ++i)
        if (records[i] != nullptr)
            reps.push_back({records[i], i < replicate_ids.size() ? replicate_ids[i]
                                                                 : static_cast<std::int32_t>(i)});
    if (reps.empty())
        return;
    content.group_descriptions.push_back(
        {"/dem", std::string("DEM run record: counts and settings (attributes), runs, series, "
                             "events, pocket readings, per-seed peak force, particle frames")});
    add_runs(columns, content, reps);
    add_series(columns, content, reps);
    add_events(columns, content, reps);
    add_readings(columns, content, reps);
    add_peaks(columns, content, reps);
    add_frames(columns, content, reps, frame_budget_bytes);
}

} // namespace sowsim::trace::detail
