// The /dem group of schemas/trace.md: what a DEM replicate recorded (meters::MeterRunRecord),
// pooled over replicates like the analytic tables, plus the particle frames.
#include "dem_trace.hpp"

#include "sowsim/meters/meter_run.hpp"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <cstdio>
#include <span>
#include <type_traits>

namespace sowsim::trace::detail {
namespace {

using meters::MeterRunRecord;
using meters::Vec3;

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

// One /dem table: its rows pooled over the replicates in order, one dataset per column, each
// column filled by a getter of the row (or of the row and its replicate's record), and the
// replicate column that every table ends with.
template <class Row> class Table {
public:
    using RowsOf = std::span<const Row> (*)(const MeterRunRecord&);

    Table(DemColumns& c, TraceContent& t, const std::vector<Rep>& reps, std::string group,
          RowsOf rows)
        : c_(c), t_(t), reps_(reps), group_(std::move(group)), rows_(rows) {
        for (const auto& r : reps_)
            n_ += rows_(*r.record).size();
    }

    template <class Get>
    Table& f64(const char* name, const char* units, const char* meaning, const Get& get) {
        auto& col = c_.new_f64(n_);
        each([&](const Row& row, const MeterRunRecord& m) { col.push_back(call(get, row, m)); });
        return add(DatasetSpec::f64(path(name), col, units, meaning));
    }
    template <class Get>
    Table& i64(const char* name, const char* units, const char* meaning, const Get& get) {
        auto& col = c_.new_i64(n_);
        each([&](const Row& row, const MeterRunRecord& m) {
            col.push_back(static_cast<std::int64_t>(call(get, row, m)));
        });
        return add(DatasetSpec::i64(path(name), col, units, meaning));
    }
    template <class Get>
    Table& i32(const char* name, const char* units, const char* meaning, const Get& get) {
        auto& col = c_.new_i32(n_);
        each([&](const Row& row, const MeterRunRecord& m) {
            col.push_back(static_cast<std::int32_t>(call(get, row, m)));
        });
        return add(DatasetSpec::i32(path(name), col, units, meaning));
    }
    // An [n, 3] column of world vectors.
    template <class Get>
    Table& vec3(const char* name, const char* units, const char* meaning, const Get& get) {
        auto& col = c_.new_f64(3 * n_);
        each([&](const Row& row, const MeterRunRecord& m) {
            const Vec3 v = call(get, row, m);
            col.insert(col.end(), {v.x(), v.y(), v.z()});
        });
        return add(DatasetSpec::f64_matrix(path(name), col, n_, 3, units, meaning));
    }
    template <class Get> Table& strings(const char* name, const char* meaning, const Get& get) {
        std::vector<std::string> col;
        col.reserve(n_);
        each([&](const Row& row, const MeterRunRecord& m) { col.push_back(call(get, row, m)); });
        return add(DatasetSpec::strings(path(name), std::move(col), meaning));
    }
    // Adds the replicate column and the group's description.
    void finish(const char* description) {
        auto& col = c_.new_i32(n_);
        for (const auto& r : reps_)
            col.insert(col.end(), rows_(*r.record).size(), r.replicate);
        add(DatasetSpec::i32(path("replicate"), col, "", "replicate"));
        t_.group_descriptions.push_back({group_, std::string(description)});
    }

private:
    DemColumns& c_;
    TraceContent& t_;
    const std::vector<Rep>& reps_;
    std::string group_;
    RowsOf rows_;
    std::size_t n_ = 0;

    std::string path(const char* name) const { return group_ + "/" + name; }
    Table& add(DatasetSpec spec) {
        t_.datasets.push_back(std::move(spec));
        return *this;
    }
    template <class Fn> void each(const Fn& fn) const {
        for (const auto& r : reps_)
            for (const Row& row : rows_(*r.record))
                fn(row, *r.record);
    }
    template <class Get>
    static decltype(auto) call(const Get& get, const Row& row, const MeterRunRecord& m) {
        if constexpr (std::is_invocable_v<const Get&, const Row&, const MeterRunRecord&>)
            return get(row, m);
        else
            return get(row);
    }
};

void add_runs(DemColumns& c, TraceContent& t, const std::vector<Rep>& reps) {
    using M = MeterRunRecord;
    Table<M>(c, t, reps, "/dem/runs", [](const M& m) { return std::span<const M>(&m, 1); })
        .i64("seeds_inserted", "1", "seeds inserted", [](const M& m) { return m.seeds_inserted; })
        .i64("seeds_released", "1", "seeds released through the outlet",
             [](const M& m) { return m.seeds_released; })
        .i64("seeds_removed", "1", "seeds that left the region of interest elsewhere",
             [](const M& m) { return m.seeds_removed; })
        .i64("seeds_in_box_at_end", "1",
             "seeds in the meter at the end: inserted = in box + released + removed",
             [](const M& m) { return m.seeds_in_box_at_end; })
        .i64("steps", "1", "time steps integrated", [](const M& m) { return m.steps; })
        .i64("particle_steps", "1", "sum over steps of the particles present",
             [](const M& m) { return m.particle_steps; })
        .i64("max_particles", "1", "most particles present at once",
             [](const M& m) { return m.max_particles; })
        .i64("seeds_over_damage_threshold", "1",
             "seeds whose largest contact force passed the threshold",
             [](const M& m) { return m.seeds_over_damage_threshold; })
        .f64("simulated_s", "s", "simulated time", [](const M& m) { return m.simulated_s; })
        .f64("dt_s", "s", "time step", [](const M& m) { return m.dt_s; })
        .f64("rayleigh_time_s", "s", "Rayleigh time of the smallest seed sphere",
             [](const M& m) { return m.rayleigh_time_s; })
        .f64("cpu_s", "s", "CPU time of the run", [](const M& m) { return m.cpu_s; })
        .f64("wall_s", "s", "wall time of the run", [](const M& m) { return m.wall_s; })
        .f64("damage_force_threshold_n", "N", "damage proxy threshold on the largest contact force",
             [](const M& m) { return m.damage_force_threshold_n; })
        .strings("settings",
                 "JSON object: everything that made the number (parts built and left out, "
                 "spheres per seed, materials, assumptions)",
                 [](const M& m) { return settings_json(m); })
        .finish("one row per replicate: counts, time step, cost, settings");

    // Totals over the replicates as attributes of /dem (h5py: f["/dem"].attrs).
    meters::MeterRunTotals tot;
    for (const auto& r : reps)
        tot.add(*r.record);
    const MeterRunRecord& first = *reps.front().record;
    auto attr = [&t](const char* name, AttributeValue v) {
        t.group_attributes.push_back({"/dem", {name, std::move(v)}});
    };
    attr("replicates", static_cast<std::int64_t>(reps.size()));
    attr("seeds_inserted", tot.seeds_inserted);
    attr("seeds_released", tot.seeds_released);
    attr("seeds_removed", tot.seeds_removed);
    attr("seeds_in_box_at_end", tot.seeds_in_box_at_end);
    attr("seeds_conserved", std::int64_t{tot.conserved() ? 1 : 0});
    attr("steps", tot.steps);
    attr("particle_steps", tot.particle_steps);
    attr("max_particles", tot.max_particles);
    attr("seeds_over_damage_threshold", tot.seeds_over_damage_threshold);
    attr("simulated_s", tot.simulated_s);
    attr("cpu_s", tot.cpu_s);
    attr("wall_s", tot.wall_s);
    attr("dt_s", first.dt_s);
    attr("rayleigh_time_s", first.rayleigh_time_s);
    attr("damage_force_threshold_n", first.damage_force_threshold_n);
    attr("settings", settings_json(first));
}

void add_series(DemColumns& c, TraceContent& t, const std::vector<Rep>& reps) {
    using S = meters::SeriesSample;
    Table<S>(c, t, reps, "/dem/series",
             [](const MeterRunRecord& m) { return std::span<const S>(m.series); })
        .f64("time_s", "s", "sample time", [](const S& s) { return s.time_s; })
        .i32("seeds_in_box", "1", "seeds in the seed region",
             [](const S& s) { return s.seeds_in_box; })
        .i32("seeds_total", "1", "seeds in the simulation",
             [](const S& s) { return s.seeds_total; })
        .f64("shaft_torque_nm", "N m",
             "rotor drive torque about its axis, mean since the last sample",
             [](const S& s) { return s.shaft_torque_nm; })
        .f64("shaft_power_w", "W", "rotor drive power", [](const S& s) { return s.shaft_power_w; })
        .f64("kinetic_energy_j", "J", "kinetic energy of the seeds",
             [](const S& s) { return s.kinetic_energy_j; })
        .f64("rotor_omega_rad_s", "rad/s", "rotor angular speed",
             [](const S& s) { return s.rotor_omega_rad_s; })
        .finish("sampled state of the run over time");
}

void add_events(DemColumns& c, TraceContent& t, const std::vector<Rep>& reps) {
    using E = meters::SeedEvent;
    Table<E>(c, t, reps, "/dem/events",
             [](const MeterRunRecord& m) { return std::span<const E>(m.events); })
        .i32("kind", "", "0 released (entered the outlet), 1 removed elsewhere, 2 crushed",
             [](const E& e) { return static_cast<std::int32_t>(e.kind); })
        .f64("time_s", "s", "the step it happened", [](const E& e) { return e.time_s; })
        .i64("body", "", "seed body id (stable within a replicate)",
             [](const E& e) { return e.body; })
        .i32("pocket", "", "pocket that carried it at readout, -1 none",
             [](const E& e) { return e.pocket; })
        .i64("pass", "", "which pass of that pocket it was read in, -1 none",
             [](const E& e) { return e.pocket_pass; })
        .vec3("position_m", "m", "centre of mass at the event (world x, y, z)",
              [](const E& e) { return e.position_m; })
        .vec3("velocity_m_s", "m/s", "velocity at the event (world x, y, z)",
              [](const E& e) { return e.velocity_m_s; })
        .f64("zone_angle_rad", "rad",
             "angle of the position about the rotor axis, as the geometry's zone angles",
             [](const E& e) { return e.zone_angle_rad; })
        .i32("partner_part", "",
             "crushed: the part the overlap guard found it pressed into, as an index into the "
             "meter's parts (the geometry's and the frames' order), -1 none",
             [](const E& e) { return e.partner_part; })
        .i64("partner_body", "", "crushed: the seed body it was pressed into, -1 none",
             [](const E& e) { return e.partner_body; })
        .f64("partner_overlap", "1", "crushed: overlap over the seed sphere's radius at the trip",
             [](const E& e) { return e.partner_overlap; })
        .finish("seed releases and removals, time order per replicate");
}

void add_readings(DemColumns& c, TraceContent& t, const std::vector<Rep>& reps) {
    using R = meters::PocketReading;
    Table<R>(c, t, reps, "/dem/readings",
             [](const MeterRunRecord& m) { return std::span<const R>(m.readings); })
        .f64("time_s", "s", "when the pocket passed readout", [](const R& k) { return k.time_s; })
        .i32("pocket", "", "pocket index", [](const R& k) { return k.pocket; })
        .i64("pass", "1", "nth pass of that pocket", [](const R& k) { return k.pass; })
        .i32("seeds", "1", "seeds in the pocket", [](const R& k) { return k.seeds; })
        .finish("pocket occupancy at the readout angle");
}

void add_peaks(DemColumns& c, TraceContent& t, const std::vector<Rep>& reps) {
    using P = meters::SeedPeak;
    const double threshold = reps.front().record->damage_force_threshold_n;
    Table<P> table(c, t, reps, "/dem/peaks",
                   [](const MeterRunRecord& m) { return std::span<const P>(m.peaks); });
    table.i64("body", "", "seed body id", [](const P& k) { return k.body; })
        .f64("max_contact_force_n", "N",
             "largest single contact force over the seed's life (damage proxy)",
             [](const P& k) { return k.max_contact_force_n; });
    t.datasets.back().attributes.push_back({"damage_force_threshold_n", threshold});
    table
        .i32("over_threshold", "", "1: the largest force passed the replicate's threshold",
             [](const P& k, const MeterRunRecord& m) {
                 return m.damage_force_threshold_n > 0.0 &&
                                k.max_contact_force_n > m.damage_force_threshold_n
                            ? 1
                            : 0;
             })
        .finish("per seed ever present: largest contact force");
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
