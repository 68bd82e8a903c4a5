// The end of a replicate: per-seed peak forces, the counts (inserted = in box + released +
// removed, or an internal error), and the settings that state everything that made the number.
#include "meter_run_state.hpp"

#include <algorithm>
#include <cmath>
#include <map>
#include <numbers>
#include <sstream>

namespace sowsim::meters::detail {
namespace {

constexpr double pi = std::numbers::pi;
using Settings = std::vector<std::pair<std::string, std::string>>;

// The sizes the run drew (class index: L x W x T in mm, per variant), for a calibration that
// compares an analytic model with this run at the seeds it had rather than at the population.
std::string drawn_sizes_text(const SeedTemplates& seeds) {
    std::ostringstream o;
    o.precision(6);
    for (const SeedVariant& v : seeds.variants)
        o << (o.tellp() > 0 ? "; " : "") << v.class_index << ": " << 1e3 * v.size.length_m << " x "
          << 1e3 * v.size.width_m << " x " << 1e3 * v.size.thickness_m;
    return o.str();
}

std::string box_text(const dem::Box& x) {
    std::ostringstream o;
    o.precision(6);
    o << "[" << x.min.x() << ", " << x.min.y() << ", " << x.min.z() << "] .. [" << x.max.x() << ", "
      << x.max.y() << ", " << x.max.z() << "] m";
    return o.str();
}

void time_step_and_seed_settings(const MeterRun& r, Settings& s) {
    const MeterRunSettings& st = r.settings;
    const SeedTemplates& seeds = r.seeds;
    s.push_back({"shear_modulus_scale", num(st.shear_modulus_scale)});
    s.insert(s.end(), r.b.settings.begin(), r.b.settings.end());
    s.push_back({"dt_s", num(r.rec.dt_s)});
    s.push_back({"rayleigh_time_s", num(r.rec.rayleigh_time_s)});
    s.push_back({"dt_fraction_of_rayleigh", num(r.rec.dt_s / r.rec.rayleigh_time_s)});
    s.push_back({"hertz_contact_time_s", num(r.ts.hertz_contact_time_s)});
    s.push_back({"steps_per_contact", num(r.ts.steps_per_contact)});
    if (r.ts.clump.contacts > 0)
        s.push_back({"dt_over_clump_limit",
                     num(r.ts.clump.dt_fraction) + " (dt over " + dem::describe(r.ts.clump) + ")"});
    s.push_back({"time_step_forced", st.force_time_step ? "true" : "false"});
    s.push_back({"spheres_per_seed",
                 st.spheres_per_seed == 1
                     ? "1 (" + describe(r.setup.sphere_rule) + ")"
                     : std::to_string(seeds.min_spheres) + ".." +
                           std::to_string(seeds.max_spheres) + " over the size variants (from " +
                           std::to_string(st.spheres_per_seed) + ", up to " +
                           std::to_string(std::max(st.spheres_per_seed, st.max_spheres_per_seed)) +
                           " where the drawn shape needs more)"});
    s.push_back({"seed_size_variants_per_class", std::to_string(st.seed_size_variants)});
    s.push_back({"seed_size_variants_mm", drawn_sizes_text(seeds)});
    s.push_back({"smallest_sphere_radius_m", num(seeds.smallest_sphere_m)});
}

void scene_settings(const MeterRun& r, Settings& s) {
    const MeterGeometry& geo = r.geo;
    std::string parts;
    for (const auto& p : geo.parts)
        parts += (parts.empty() ? "" : ", ") + p.name + " (" + to_string(p.role) + ", " +
                 p.material + ", " + std::to_string(p.mesh.triangle_count()) + " triangles)";
    s.push_back({"parts_modelled", parts});
    std::string left;
    for (const auto& l : geo.left_out)
        left += (left.empty() ? "" : "; ") + l;
    s.push_back({"parts_left_out", left});
    for (const auto& [name, v] : geo.dimensions)
        s.push_back({"dimension_" + name, num(v)});
    if (r.setup.fall_in_dem) {
        s.push_back({"scene_extent",
                     "maximal: the full box round every part built, and the fall to the belt in "
                     "DEM; the parts in parts_left_out stay out at every extent (no seed touches "
                     "them, or their effect is modelled as stated there); seeds are still kept "
                     "at the declared layer by insertion (a hopper emptied over the run would "
                     "change the layer the question names)"});
        s.push_back({"fall_stage", r.setup.fall.description});
        s.push_back({"region_of_interest", box_text(geo.domain) +
                                               " (the full box; the minimal scene's region " +
                                               box_text(r.setup.region_of_interest) +
                                               "; seeds leaving the full box are removed)"});
        s.push_back({"landing_region", box_text(r.setup.fall.landing_region) +
                                           " (over the belt plane: a release is "
                                           "the first touch of the belt)"});
    } else {
        s.push_back({"scene_extent",
                     "minimal: the parts the question needs, seeds removed past the region of "
                     "interest, a release taken at the outlet and flown to the belt in closed "
                     "form by the runner"});
        s.push_back(
            {"region_of_interest", box_text(geo.domain) + " (seeds leaving it are removed)"});
    }
    s.push_back({"seed_region", box_text(geo.seed_region)});
    s.push_back({"seeds_to_keep", std::to_string(geo.seeds_to_keep)});
    s.push_back({"outlet_region", box_text(r.setup.outlet_box)});
}

// What the overlap guard found the crushed seeds pressed into, by part (or another seed).
std::string crushed_against_text(const MeterRunRecord& rec, const MeterGeometry& geo) {
    std::map<std::string, int> against;
    for (const SeedEvent& e : rec.events)
        if (e.kind == SeedEventKind::crushed)
            ++against[e.partner_part < 0
                          ? "another seed"
                          : "part " + geo.parts[static_cast<std::size_t>(e.partner_part)].name];
    std::string text;
    for (const auto& [what, n] : against)
        text += (text.empty() ? "" : ", ") + what + " " + std::to_string(n);
    return text + " (in this replicate; each crushed event carries its partner, the overlap at "
                  "the trip and the zone angle)";
}

void count_settings(const MeterRun& r, Settings& s) {
    const MeterRunRecord& rec = r.rec;
    s.push_back({"settle_s", num(r.settings.settle_s)});
    s.push_back({"counted_from_s", num(r.pockets.count_from_s)});
    s.push_back({"seeds_inserted", std::to_string(rec.seeds_inserted)});
    s.push_back({"seeds_released", std::to_string(rec.seeds_released)});
    s.push_back({"seeds_released_counted", std::to_string(r.tally.counted_releases)});
    s.push_back({"seeds_removed", std::to_string(rec.seeds_removed)});
    s.push_back({"seeds_crushed",
                 std::to_string(rec.seeds_crushed) +
                     " (squeezed past the overlap guard between a driven part and the housing or "
                     "other seeds at no more than the time step's impact speed; taken out as "
                     "crushed, counted in seeds_removed and as damage)"});
    if (rec.seeds_crushed > 0)
        s.push_back({"seeds_crushed_against", crushed_against_text(rec, r.geo)});
    s.push_back({"seeds_in_box_at_end", std::to_string(rec.seeds_in_box_at_end)});
    s.push_back({"damage_force_threshold_n", num(r.damage_n)});
    for (std::size_t w = 0; w < r.geo.parts.size(); ++w)
        if (r.geo.parts[w].spring)
            s.push_back(
                {"max_opening_mm_" + r.geo.parts[w].name, num(1e3 * r.tally.max_opening[w])});
    if (!r.setup.blocked.empty()) {
        std::string list;
        for (auto p : r.setup.blocked)
            list += (list.empty() ? "" : ", ") + std::to_string(p);
        s.push_back({"blocked_pockets", list + " (plugged: induced misses every turn)"});
    }
    if (r.setup.self_comp)
        s.push_back({"compensation",
                     "self: DEM miss sensor at the read-out (2 pitches before the outlet), motor "
                     "n_b = 2 n for one interval after the latency, rate-limited at the motor "
                     "acceleration, driving the disc in the simulation; two empty cells in a row "
                     "are two boosts; 'before' indices are not simulated at DEM levels"});
    else if (r.scene.analytic.compensation.mode != analytic::CompensationMode::none)
        s.push_back({"compensation", "not modelled at the DEM level for this mode/device"});
}

void assumption_settings(const MeterRun& r, Settings& s) {
    const MeterRunSettings& st = r.settings;
    const SeedTemplates& seeds = r.seeds;
    std::vector<std::string> assumptions = r.b.assumptions;
    if (seeds.thickened > 0)
        assumptions.push_back(
            std::to_string(seeds.thickened) + " of " + std::to_string(seeds.variants.size()) +
            " seed size variants were drawn thinner than " +
            std::to_string(std::max(st.spheres_per_seed, st.max_spheres_per_seed)) +
            " spheres can fill and were fitted at the thinnest thickness that count fills (up to " +
            num(1e3 * seeds.largest_thickening_m) + " mm thicker; length, width and mass kept)");
    for (std::size_t c = 0; c < seeds.class_names.size(); ++c)
        assumptions.push_back(
            "seed density " + num(seeds.class_implied_density_kg_m3[c]) + " kg/m3 (" +
            seeds.class_names[c] +
            "): implied by the published 1000-seed mass over the class shape's volume at its "
            "mean size, not a measured density; the mass is kept, so the density is what it "
            "takes");
    if (st.damage_force_threshold_n <= 0.0)
        assumptions.push_back("damage threshold " + num(r.damage_n) +
                              " N is not published for this seed: a placeholder (peak forces "
                              "also scale with the softened stiffness)");
    assumptions.push_back("contact model Hertz-Mindlin no slip with EDEM standard rolling "
                          "friction (cdt); walls keep their table stiffness");
    for (std::size_t i = 0; i < assumptions.size(); ++i)
        s.push_back({"assumption_" + std::to_string(i + 1), assumptions[i]});
}

void cost_settings(MeterRun& r, Settings& s) {
    const dem::Timings& tm = r.sim.timings();
    std::ostringstream o;
    o.precision(3);
    o << "binning " << tm.binning_s << ", neighbours " << tm.neighbour_s << ", pairs "
      << tm.pair_force_s << ", walls " << tm.wall_force_s << ", integration " << tm.integration_s
      << ", other " << tm.other_s << ", total " << tm.total_s << " s; " << tm.rebuilds
      << " rebuilds";
    s.push_back({"engine_timings", o.str()});
    s.push_back({"guards", "energy balance (every " +
                               std::to_string(r.sim.config().guards.energy_check_every) +
                               " steps), non-finite, overlap and escape guards on"});
    MeterRunRecord& rec = r.rec;
    rec.cpu_s = r.cadence.cpu_before_s + (cpu_now_s() - r.cpu0);
    rec.wall_s = r.cadence.wall_before_s +
                 std::chrono::duration<double>(std::chrono::steady_clock::now() - r.wall0).count();
    s.push_back({"simulated_s", num(rec.simulated_s)});
    s.push_back({"steps", std::to_string(rec.steps)});
    s.push_back({"max_particles", std::to_string(rec.max_particles)});
    s.push_back({"particle_steps", std::to_string(rec.particle_steps)});
    s.push_back({"cpu_s", num(rec.cpu_s)});
    s.push_back({"wall_s", num(rec.wall_s)});
}

} // namespace

Result<MeterRunRecord> finish_run(MeterRun& r) {
    MeterRunRecord& rec = r.rec;
    for (dem::BodyId id : r.sim.body_ids())
        r.tally.peaks[id.value] = std::max(r.tally.peaks[id.value], r.sim.peak_contact_force_n(id));
    for (const auto& [id, f] : r.tally.peaks) {
        rec.peaks.push_back({id, f});
        if (f > r.damage_n)
            ++rec.seeds_over_damage_threshold;
    }
    rec.seeds_in_box_at_end = static_cast<std::int64_t>(r.sim.body_count());
    rec.simulated_s = r.sim.time_s();
    rec.max_particles = r.tally.max_particles;
    rec.compensation_enabled = r.setup.self_comp;
    rec.blocked_pockets = r.setup.blocked;
    if (r.setup.self_comp && rec.motor_profile.empty())
        rec.motor_profile.push_back({0.0, r.pockets.omega0 * 60.0 / (2.0 * pi)});
    rec.drop_point_m = r.geo.drop_point_m;
    rec.travel_dir = r.geo.travel_dir;
    rec.fall_in_dem = r.setup.fall_in_dem;
    rec.belt_z_m = r.setup.fall.belt_z_m;
    rec.counted_from_s = r.pockets.count_from_s;
    rec.seeds_released_counted = r.tally.counted_releases;
    if (rec.seeds_inserted != rec.seeds_in_box_at_end + rec.seeds_released + rec.seeds_removed)
        return Error{ErrorCode::internal,
                     "seed count not conserved: inserted " + std::to_string(rec.seeds_inserted) +
                         " != in box " + std::to_string(rec.seeds_in_box_at_end) + " + released " +
                         std::to_string(rec.seeds_released) + " + removed " +
                         std::to_string(rec.seeds_removed),
                     {}};
    Settings& s = rec.settings;
    time_step_and_seed_settings(r, s);
    scene_settings(r, s);
    count_settings(r, s);
    assumption_settings(r, s);
    cost_settings(r, s);
    return std::move(rec);
}

} // namespace sowsim::meters::detail
