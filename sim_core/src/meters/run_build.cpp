#include "run_build.hpp"
#include "rocking_contact.hpp"

#include "sowsim/meters/impact_speed.hpp"

#include "sowsim/scene/interactions.hpp"
#include "sowsim/scene/job.hpp"

#include <algorithm>
#include <cmath>
#include <map>
#include <sstream>

namespace sowsim::meters::detail {
namespace {

std::string num(double v) {
    std::ostringstream s;
    s.precision(4);
    s << v;
    return s.str();
}

std::string describe_pair(const std::string& a, const std::string& b,
                          const scene::InteractionValues& v) {
    std::string s = a + " / " + b + ": e " + num(v.restitution) +
                    (v.restitution_assumed ? "*" : "") + ", mu_s " + num(v.static_friction) +
                    (v.static_friction_assumed ? "*" : "") + ", mu_r " + num(v.rolling_friction) +
                    (v.rolling_friction_assumed ? "*" : "");
    if (!v.source.empty())
        s += " (" + v.source + "; " + v.reliability + ")";
    return s;
}

// The builder's own longest fall (MeterGeometry::highest_free_fall_m) where it gives one.
std::string fall_basis(const MeterGeometry& geometry, const std::string& default_rule) {
    return geometry.highest_free_fall_m ? geometry.highest_free_fall_basis : default_rule;
}

} // namespace

} // namespace sowsim::meters::detail

namespace sowsim::meters {

ImpactSpeed highest_impact_speed(const MeterGeometry& geometry) {
    ImpactSpeed out;
    if (geometry.parts.empty())
        return out;
    const MeterPart& rotor = geometry.parts[static_cast<std::size_t>(geometry.rotor_part)];
    const Vec3& axis = geometry.rotor.dir;
    double rim_m = 0.0;
    for (const Vec3& v : rotor.mesh.vertices()) {
        const Vec3 d = v - geometry.rotor.point_m;
        rim_m = std::max(rim_m, (d - d.dot(axis) * axis).norm());
    }
    double lowest_m = geometry.outlet.max.z();
    for (const Pocket& pk : geometry.pockets) {
        const Vec3 d = pk.centre_m - geometry.rotor.point_m;
        const Vec3 circle_centre = geometry.rotor.point_m + d.dot(axis) * axis;
        const double r = (d - d.dot(axis) * axis).norm();
        const double horizontal = std::sqrt(std::max(0.0, 1.0 - axis.z() * axis.z()));
        lowest_m = std::min(lowest_m, circle_centre.z() - r * horizontal);
    }
    out.free_fall_m = std::max(geometry.seed_source.max.z() - lowest_m, 0.0);
    if (geometry.highest_free_fall_m)
        out.free_fall_m = std::max(*geometry.highest_free_fall_m, 0.0);
    out.rotor_tip_m_s = std::fabs(geometry.rotor.omega_rad_s) * rim_m;
    out.speed_m_s = std::sqrt(2.0 * 9.81 * out.free_fall_m) + out.rotor_tip_m_s;
    return out;
}

ImpactSpeed highest_impact_speed(const MeterGeometry& geometry, const dem::Box& fall_column) {
    ImpactSpeed out = highest_impact_speed(geometry);
    double lowest_m = geometry.seed_source.max.z() - out.free_fall_m;
    // A part's bounding footprint, not its vertices, decides: a wall can span the column with
    // every vertex outside it.
    for (const MeterPart& part : geometry.parts) {
        const auto& vs = part.mesh.vertices();
        if (vs.empty())
            continue;
        dem::Box b{vs.front(), vs.front()};
        for (const Vec3& v : vs) {
            b.min = b.min.cwiseMin(v);
            b.max = b.max.cwiseMax(v);
        }
        const bool over_column =
            b.max.x() >= fall_column.min.x() && b.min.x() <= fall_column.max.x() &&
            b.max.y() >= fall_column.min.y() && b.min.y() <= fall_column.max.y();
        if (over_column && b.max.z() > fall_column.max.z())
            lowest_m = std::min(lowest_m, std::max(b.min.z(), fall_column.max.z()));
    }
    out.free_fall_m = std::max(geometry.seed_source.max.z() - lowest_m, 0.0);
    out.speed_m_s = std::sqrt(2.0 * 9.81 * out.free_fall_m) + out.rotor_tip_m_s;
    return out;
}

} // namespace sowsim::meters

namespace sowsim::meters::detail {
namespace {

// The simulation's materials as they are built, and what the later stages need of them.
struct RunMaterials {
    dem::MaterialTable mats;
    dem::MaterialIdx seed_m;
    std::vector<dem::MaterialIdx> seed_mats; // one per class for plain-sphere seeds
    std::map<std::string, dem::MaterialIdx> wall_mats;
    double g_seed = 0.0;  // after scaling
    double density = 0.0; // the least dense seed variant's
    bool spheres = false; // plain-sphere seeds, one seed material per class
};

// What the run records of itself as it is built: the settings and the assumptions.
struct RunRecord {
    std::vector<std::pair<std::string, std::string>> settings;
    std::vector<std::string> assumptions;
};

Result<const scene::MaterialRecord*> seed_record(const scene::Scene& scene,
                                                 const MeterRunSettings& settings) {
    const scene::MaterialRecord* seed_rec = scene.seed_material;
    if (!seed_rec)
        return Error::at(ErrorCode::invalid_value, "/scene/seeds/material", "no seed material");
    if (!std::isfinite(seed_rec->shear_modulus_pa) || !std::isfinite(seed_rec->poisson))
        return Error::at(ErrorCode::invalid_value, "/scene/seeds/material",
                         "seed material \"" + std::string(seed_rec->name) +
                             "\" has no shear modulus or Poisson ratio in the material table; "
                             "the DEM levels need both");
    if (!(settings.shear_modulus_scale > 0.0) || !(settings.rayleigh_fraction > 0.0))
        return Error{ErrorCode::invalid_value,
                     "shear-modulus scale and Rayleigh fraction must be positive",
                     {}};
    return seed_rec;
}

// The seed's material(s), its G scaled by the level.
void add_seed_materials(RunMaterials& m, RunRecord& rec, const scene::MaterialRecord& seed_rec,
                        const SeedTemplates& seeds, const MeterRunSettings& settings) {
    // The Rayleigh time uses the material density: the least dense seed variant is the binding one.
    m.density = 1e30;
    for (const auto& v : seeds.variants)
        m.density = std::min(m.density, v.density_kg_m3);
    m.g_seed = seed_rec.shear_modulus_pa * settings.shear_modulus_scale;
    // Plain-sphere seeds take their mass from the material: one seed material per class.
    m.spheres = seeds.plain_spheres &&
                seeds.class_density_kg_m3.size() == seeds.class_cumulative_weight.size();
    m.seed_m = m.mats.add({std::string(seed_rec.name),
                           m.spheres ? seeds.class_density_kg_m3[0] : m.density, m.g_seed,
                           seed_rec.poisson});
    m.seed_mats = {m.seed_m};
    for (std::size_t c = 1; m.spheres && c < seeds.class_density_kg_m3.size(); ++c)
        m.seed_mats.push_back(
            m.mats.add({std::string(seed_rec.name) + " (class " + std::to_string(c) + ")",
                        seeds.class_density_kg_m3[c], m.g_seed, seed_rec.poisson}));
    if (m.spheres) {
        std::string d;
        for (double r : seeds.class_density_kg_m3)
            d += (d.empty() ? "" : ", ") + num(r);
        rec.settings.push_back({"seed_bodies", "plain spheres; density by class (class mass over "
                                               "class sphere volume) " +
                                                   d + " kg/m3"});
    }
    rec.settings.push_back({"seed_material", std::string(seed_rec.name) + " (G " +
                                                 num(seed_rec.shear_modulus_pa) + " Pa, nu " +
                                                 num(seed_rec.poisson) + "; " +
                                                 std::string(seed_rec.reliability) + ")"});
    rec.settings.push_back({"seed_shear_modulus_pa", num(m.g_seed)});
}

// The parts' materials and the seed's pair coefficients with itself and with each of them.
Result<void> add_pair_materials(RunMaterials& m, RunRecord& rec, const std::string& seed_name,
                                const MeterGeometry& geometry) {
    const auto ss = scene::interaction(seed_name, seed_name);
    for (std::size_t i = 0; i < m.seed_mats.size(); ++i)
        for (std::size_t j = i; j < m.seed_mats.size(); ++j)
            m.mats.set_pair(m.seed_mats[i], m.seed_mats[j],
                            {ss.restitution, ss.static_friction, ss.rolling_friction, 0.3});
    rec.settings.push_back({"pair_seed_seed", describe_pair(seed_name, seed_name, ss)});
    if (ss.any_assumed())
        rec.assumptions.push_back("seed-seed interaction values marked * are not published: "
                                  "materials.json assumed defaults");
    for (const MeterPart& part : geometry.parts) {
        if (m.wall_mats.count(part.material))
            continue;
        const scene::MaterialRecord* w = scene::find_material(part.material);
        if (!w || !std::isfinite(w->shear_modulus_pa))
            return Error{ErrorCode::internal,
                         "part " + part.name + " names an unknown wall material " + part.material,
                         {}};
        const dem::MaterialIdx wm =
            m.mats.add({part.material, w->density_kg_m3, w->shear_modulus_pa, w->poisson});
        m.wall_mats[part.material] = wm;
        const auto sw = scene::interaction(seed_name, part.material);
        for (dem::MaterialIdx sm : m.seed_mats)
            m.mats.set_pair(sm, wm, {sw.restitution, sw.static_friction, sw.rolling_friction, 0.3});
        rec.settings.push_back(
            {"pair_seed_" + part.name, describe_pair(seed_name, part.material, sw)});
        if (sw.any_assumed())
            rec.assumptions.push_back(
                "seed-" + part.material +
                " interaction values marked * are not published: "
                "materials.json assumed defaults (e 0.4, mu_s 0.45, mu_r 0.05)");
    }
    rec.assumptions.insert(rec.assumptions.end(), geometry.assumptions.begin(),
                           geometry.assumptions.end());
    return m.mats.validate();
}

// The meter's highest impact speed, recorded with the fall it comes from.
double impact_speed(RunRecord& rec, const MeterGeometry& geometry, const dem::Box* release_region) {
    const ImpactSpeed speed = release_region ? highest_impact_speed(geometry, *release_region)
                                             : highest_impact_speed(geometry);
    const double impact = speed.speed_m_s;
    rec.settings.push_back(
        {"impact_speed_m_s",
         num(impact) + " (free fall " + num(1e3 * speed.free_fall_m) +
             (release_region ? " mm from the insertion box top to the lowest point of "
                               "a part over the fall column (or " +
                                   fall_basis(geometry, "the lowest pocket or outlet "
                                                        "plane, if lower") +
                                   "; the belt is met in closed form)"
                             : " mm " + fall_basis(geometry, "from the insertion box top "
                                                             "to the lowest pocket or "
                                                             "outlet plane")) +
             ", plus the rotor tip speed " + num(speed.rotor_tip_m_s) + " m/s)"});
    return impact;
}

// The shortest Hertz contact of a seed (its smallest sphere) with a seed or a part at `impact`.
double shortest_contact_s(const RunMaterials& m, const MeterGeometry& geometry,
                          const SeedTemplates& seeds, double impact) {
    const dem::Material& sm = m.mats.material(m.seed_m);
    double tc = 1e30;
    for (const auto& v : seeds.variants) {
        // The engine's view of the mass may be the material density times the sphere volume.
        const double r = v.clump.min_radius_m();
        const double mass =
            std::min(v.clump.mass_kg(), m.density * 4.0 / 3.0 * 3.141592653589793 * r * r * r);
        const double e_ss = sm.youngs_modulus_pa() / (2.0 * (1.0 - sm.poisson * sm.poisson));
        tc = std::min(tc, dem::hertz_contact_time_s(0.5 * mass, 0.5 * r, e_ss, impact));
        for (const auto& [name, wm] : m.wall_mats) {
            const dem::Material& w = m.mats.material(wm);
            const double e_sw = 1.0 / ((1.0 - sm.poisson * sm.poisson) / sm.youngs_modulus_pa() +
                                       (1.0 - w.poisson * w.poisson) / w.youngs_modulus_pa());
            tc = std::min(tc, dem::hertz_contact_time_s(mass, r, e_sw, impact));
        }
        tc = std::min(tc,
                      rocking_contact_time_s(geometry, m.mats, m.wall_mats, sm, mass, r, impact));
    }
    return tc;
}

// With a softened seed the Hertz contact duration at the highest impact speed, not T_R, is often
// the binding limit: dt is the smaller of the level's fraction of T_R and t_c / (10.5) (the
// engine asks for >= 10 steps per contact), at the meter's highest impact speed.
void set_time_step(dem::SimulationConfig& cfg, RunRecord& rec, const RunMaterials& m,
                   const MeterGeometry& geometry, const SeedTemplates& seeds,
                   const MeterRunSettings& settings, const dem::Box* release_region) {
    double tr = 1e30;
    for (dem::MaterialIdx sm : m.seed_mats)
        tr = std::min(tr, dem::rayleigh_time_s(seeds.smallest_sphere_m, m.mats.material(sm)));
    const double impact = impact_speed(rec, geometry, release_region);
    cfg.time_step_limits.max_impact_speed_m_s = impact;
    const double tc = shortest_contact_s(m, geometry, seeds, impact);
    const double dt_rayleigh = settings.rayleigh_fraction * tr;
    const double dt_hertz = tc / (1.05 * cfg.time_step_limits.min_steps_per_contact);
    cfg.dt_s = std::min(dt_rayleigh, dt_hertz);
    rec.settings.push_back(
        {"dt_limited_by", dt_hertz < dt_rayleigh
                              ? "Hertz contact duration at " + num(impact) + " m/s: t_c " +
                                    num(tc) + " s / 10.5 (the level's " +
                                    num(settings.rayleigh_fraction) + " T_R would give " +
                                    num(dt_rayleigh) + " s)"
                              : "the level's fraction " + num(settings.rayleigh_fraction) +
                                    " of the Rayleigh time"});
}

// Domain, neighbour skin, contact model, guards and threads.
void set_run_options(dem::SimulationConfig& cfg, RunRecord& rec, const MeterGeometry& geometry,
                     const SeedTemplates& seeds, const MeterRunSettings& settings) {
    cfg.domain = geometry.domain;
    cfg.skin_m = std::clamp(0.25 * seeds.smallest_sphere_m, 2e-4, 2e-3);
    // one seed sliding off a part or falling in the hopper would otherwise set every rebuild
    cfg.fast_skin.enabled = true;
    cfg.contact = dem::ContactOptions{}; // EDEM standard rolling friction (cdt), spec defaults
    cfg.force_time_step = settings.force_time_step;
    cfg.guards.escape = dem::EscapePolicy::remove;
    // Seeds are added between chunks; the engine accounts a body added between runs (and a
    // removed one) in its energy balance, so the energy guard stays on at its default interval.
    // A meter scene holds a few hundred seeds: there the OpenMP barriers of every step cost more
    // than the split saves (on the shared 2-core build machine 2 threads ran 30x slower than 1).
    // Unless the caller fixes the count, one thread below 1500 seeds.
    cfg.threads = settings.threads > 0 ? settings.threads : (geometry.seeds_to_keep < 1500 ? 1 : 0);
    rec.settings.push_back(
        {"threads", cfg.threads > 0 ? std::to_string(cfg.threads) : "all (OpenMP)"});
    cfg.sample_every = 0; // one sample at the end of every run() chunk
}

// The parts as mesh walls with their motions and springs.
Result<void> add_walls(BuiltRun& out, const MeterGeometry& geometry,
                       const std::map<std::string, dem::MaterialIdx>& wall_mats) {
    for (const MeterPart& part : geometry.parts) {
        dem::WallOptions opt;
        opt.name = part.name;
        opt.material = wall_mats.at(part.material);
        opt.motion = part.motion;
        if (&part == &geometry.parts[static_cast<std::size_t>(geometry.rotor_part)])
            opt.torque_reference_m = geometry.rotor.point_m;
        if (part.spring) {
            const SpringFollower& f = *part.spring;
            dem::WallSpring w;
            w.direction = f.direction;
            w.direction_in_world = f.direction_in_world;
            w.mass_kg = f.mass_kg;
            w.preload_n = f.preload_n;
            w.stiffness_n_m = f.stiffness_n_m;
            w.damping_n_s_m = f.damping_n_s_m;
            w.cam = f.cam;
            w.phase_offset_rad = f.phase_offset_rad;
            w.max_opening_m = f.max_opening_m;
            opt.spring = w;
            opt.rocking = f.rocking;
        }
        auto w = out.sim.add_mesh(part.mesh, opt);
        if (!w)
            return Error{w.error().code, "part " + part.name + ": " + w.error().message, {}};
        out.walls.push_back(w.value());
    }
    return {};
}

// The seed templates, the release region (the outlet or the landing slab) and the discard boxes.
Result<void> add_templates_and_regions(BuiltRun& out, const MeterGeometry& geometry,
                                       const SeedTemplates& seeds, const dem::Box* release_region) {
    for (const auto& v : seeds.variants) {
        auto t = out.sim.add_template(v.clump);
        if (!t)
            return t.take_error();
        out.templates.push_back(t.value());
    }
    auto outlet = out.sim.add_removal_region({release_region ? *release_region : geometry.outlet});
    if (!outlet)
        return outlet.take_error();
    out.outlet = outlet.value();
    for (const dem::Box& box : geometry.discard_regions)
        if (auto r = out.sim.add_removal_region({box}); !r)
            return r.take_error();
    return {};
}

} // namespace

Result<BuiltRun> build_run(const scene::Scene& scene, const MeterGeometry& geometry,
                           const SeedTemplates& seeds, const MeterRunSettings& settings,
                           const dem::Box* release_region) {
    auto seed_rec = seed_record(scene, settings);
    if (!seed_rec)
        return seed_rec.take_error();
    RunMaterials m;
    RunRecord rec;
    add_seed_materials(m, rec, *seed_rec.value(), seeds, settings);
    if (auto ok = add_pair_materials(m, rec, std::string(seed_rec.value()->name), geometry); !ok)
        return ok.take_error();

    dem::SimulationConfig cfg;
    set_time_step(cfg, rec, m, geometry, seeds, settings, release_region);
    set_run_options(cfg, rec, geometry, seeds, settings);
    auto sim = dem::Simulation::create(cfg, m.mats);
    if (!sim)
        return sim.take_error();

    BuiltRun out{std::move(sim.value()), m.seed_m, {}, {}, {}, m.g_seed, {}, {}, {}};
    if (auto ok = add_walls(out, geometry, m.wall_mats); !ok)
        return ok.take_error();
    if (auto ok = add_templates_and_regions(out, geometry, seeds, release_region); !ok)
        return ok.take_error();
    if (m.spheres)
        out.class_materials = m.seed_mats;
    out.settings = std::move(rec.settings);
    out.assumptions = std::move(rec.assumptions);
    return out;
}

} // namespace sowsim::meters::detail
