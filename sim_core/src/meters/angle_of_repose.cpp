// The lifted-cylinder angle-of-repose scene on the DEM engine: a plate (half-space), an open tube
// (analytic cylinder, seeds inside) lifted by a prescribed translation, seeds placed on a loose
// lattice in the tube, settled, run out into a heap, read by fit_repose_angle.
//
// The lift starts only once the fill has settled, and its height is the settled column's top plus
// one diameter, so the tube's lower rim always clears the heap; the motion is given to the engine
// through set_wall_motion at that time (the profile's past is the tube at rest, as the engine
// requires). The time step is the level's fraction of the Rayleigh time or, when shorter, a
// tenth and a half of the Hertz contact time at the fall speed out of the lattice, computed the
// way Simulation::check_time_step does (smallest sphere, mass from its own volume), so the run
// never starts with a step the engine would refuse.
#include "sowsim/common/number_text.hpp"
#include "sowsim/meters/angle_of_repose.hpp"

#include "sowsim/dem/simulation.hpp"
#include "sowsim/geometry/primitives.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <ctime>
#include <numbers>
#include <string>
#include <tuple>

namespace sowsim::meters {
namespace {

constexpr double kPi = std::numbers::pi;
constexpr double kGravity = 9.81;
constexpr double kLatticeGap = 1.05; // lattice pitch over the largest bounding diameter
constexpr double kRamp_s = 0.01;     // the lift's speed ramps (5 m/s^2 at 0.05 m/s)
constexpr double kRestChunk_s = 0.05;

Result<void> check_scene(const ReposeScene& s) {
    auto bad = [](const char* path, const std::string& msg) -> Result<void> {
        return Error::at(ErrorCode::invalid_value, path, msg);
    };
    auto pair_ok = [](const dem::PairInteraction& p) {
        return p.restitution > 0.0 && p.restitution <= 1.0 && p.static_friction >= 0.0 &&
               p.rolling_friction >= 0.0 && std::isfinite(p.static_friction) &&
               std::isfinite(p.rolling_friction);
    };
    const ReposeSeed& seed = s.seed;
    if (!(seed.size.length_m >= seed.size.width_m && seed.size.width_m >= seed.size.thickness_m &&
          seed.size.thickness_m > 0.0 && std::isfinite(seed.size.length_m)))
        return bad("/repose/seed/size", "seed sizes must be finite with L >= W >= T > 0");
    if (!(seed.mass_kg > 0.0) || !std::isfinite(seed.mass_kg))
        return bad("/repose/seed/mass_kg", "seed mass_kg must be positive");
    if (seed.spheres_per_seed < 1 || seed.spheres_per_seed > 128)
        return bad("/repose/seed/spheres_per_seed", "spheres_per_seed must be in 1..128");
    if (!(seed.size_spread >= 0.0 && seed.size_spread < 0.3))
        return bad("/repose/seed/size_spread", "size_spread must be in [0, 0.3)");
    if (seed.variants < 1 || seed.variants > 32)
        return bad("/repose/seed/variants", "variants must be in 1..32");
    if (!(seed.shear_modulus_pa > 0.0) || !(seed.poisson > -1.0 && seed.poisson < 0.5))
        return bad("/repose/seed/shear_modulus_pa",
                   "seed shear_modulus_pa must be > 0 and poisson in (-1, 0.5)");
    if (!pair_ok(s.seed_seed))
        return bad("/repose/seed_seed",
                   "seed-seed restitution must be in (0, 1] and frictions >= 0");
    struct Named {
        const char* path;
        const char* name;
        const ReposeWall* wall;
    };
    for (const Named& w :
         {Named{"/repose/plate", "plate", &s.plate}, Named{"/repose/tube", "tube", &s.tube}}) {
        if (!pair_ok(w.wall->with_seed))
            return bad(w.path,
                       std::string(w.name) +
                           " restitution with the seed must be in (0, 1] and frictions >= 0");
        if (!(w.wall->shear_modulus_pa > 0.0) || !(w.wall->poisson > -1.0 && w.wall->poisson < 0.5))
            return bad(w.path, std::string(w.name) +
                                   " shear_modulus_pa must be > 0 and poisson in (-1, 0.5)");
    }
    if (s.seed_count < 1 || s.seed_count > 20000)
        return bad("/repose/seed_count", "seed_count must be in 1..20000");
    if (!(s.tube_diameter_m > 0.0) || !std::isfinite(s.tube_diameter_m))
        return bad("/repose/tube_diameter_m", "tube_diameter_m must be positive");
    if (!(s.lift_speed_m_s > 0.0) || s.lift_speed_m_s > 5.0)
        return bad("/repose/lift_speed_m_s", "lift_speed_m_s must be in (0, 5]");
    if (!(s.settle_s >= 0.0) || !std::isfinite(s.settle_s))
        return bad("/repose/settle_s", "settle_s must be >= 0");
    if (!(s.rest_speed_m_s > 0.0))
        return bad("/repose/rest_speed_m_s", "rest_speed_m_s must be positive");
    if (!(s.max_rest_s > 0.0) || !std::isfinite(s.max_rest_s))
        return bad("/repose/max_rest_s", "max_rest_s must be positive");
    if (!(s.shear_modulus_scale > 0.0 && s.shear_modulus_scale <= 1.0))
        return bad("/repose/shear_modulus_scale", "shear_modulus_scale must be in (0, 1]");
    if (!(s.time_step_fraction > 0.0 && s.time_step_fraction <= 0.4))
        return bad("/repose/time_step_fraction", "time_step_fraction must be in (0, 0.4]");
    if (s.threads < 0)
        return bad("/repose/threads", "threads must be >= 0");
    return {};
}

struct SeedKind {
    dem::ClumpTemplate clump;       // principal frame (unused for plain spheres)
    dem::TemplateIdx index{};       // registered with the simulation
    double bounding_radius_m = 0.0; // sphere: its radius
};

double e_eff(const dem::Material& a, const dem::Material& b) {
    return 1.0 / ((1.0 - a.poisson * a.poisson) / a.youngs_modulus_pa() +
                  (1.0 - b.poisson * b.poisson) / b.youngs_modulus_pa());
}

// A uniformly distributed rotation (normalised Gaussian 4-vector).
dem::Quat random_rotation(RandomStream& rng) {
    dem::Quat q(rng.normal(), rng.normal(), rng.normal(), rng.normal());
    return q.norm() > 1e-12 ? q.normalized() : dem::Quat::Identity();
}

// The fastest seed's speed and where it is (a heap that will not come to rest says where).
std::pair<double, dem::Vec3> fastest(const dem::Simulation& sim) {
    double v = 0.0;
    dem::Vec3 at = dem::Vec3::Zero();
    for (dem::BodyId id : sim.body_ids())
        if (const double s = sim.velocity(id).norm(); s > v) {
            v = s;
            at = sim.position(id);
        }
    return {v, at};
}

} // namespace

Result<ReposeResult> run_angle_of_repose(const ReposeScene& scene) {
    if (auto ok = check_scene(scene); !ok)
        return ok.take_error();
    const std::clock_t cpu0 = std::clock();
    const ReposeSeed& sd = scene.seed;
    const bool spheres = sd.spheres_per_seed == 1;
    ReposeResult out;
    out.spheres_per_seed = sd.spheres_per_seed;

    // The mean seed sets the density (1000-seed mass over its fitted volume) and the diameter the
    // read-out measures in; size variants keep the density.
    auto mean_fit = fit_seed_clump(sd.shape, sd.size, sd.spheres_per_seed);
    if (!mean_fit)
        return mean_fit.take_error();
    const double density = seed_density_kg_m3(*mean_fit, sd.mass_kg);
    out.seed_density_kg_m3 = density;
    out.seed_diameter_m = std::cbrt(6.0 * mean_fit->clump_volume_m3 / kPi);
    const double d = out.seed_diameter_m;

    std::vector<SeedKind> kinds;
    if (!spheres) {
        for (int k = 0; k < sd.variants; ++k) {
            const double f = sd.variants == 1
                                 ? 1.0
                                 : 1.0 + sd.size_spread * (2.0 * (k + 0.5) / sd.variants - 1.0);
            SeedSize size{sd.size.length_m * f, sd.size.width_m * f, sd.size.thickness_m * f};
            auto fit = fit_seed_clump(sd.shape, size, sd.spheres_per_seed);
            if (!fit)
                return fit.take_error();
            auto clump = dem::ClumpTemplate::create(fit->spheres, density);
            if (!clump)
                return clump.take_error();
            const double br = clump->bounding_radius_m();
            kinds.push_back({std::move(*clump), {}, br});
        }
    }
    double bound_r = 0.5 * d * (1.0 + sd.size_spread), min_r = 0.5 * d * (1.0 - sd.size_spread);
    if (!spheres) {
        bound_r = min_r = 0.0;
        min_r = 1e30;
        for (const SeedKind& k : kinds) {
            bound_r = std::max(bound_r, k.bounding_radius_m);
            min_r = std::min(min_r, k.clump.min_radius_m());
        }
    }

    // The loose lattice the seeds start on: square layers, every other one shifted half a pitch.
    const double pitch = 2.0 * bound_r * kLatticeGap;
    const double tube_r = 0.5 * scene.tube_diameter_m;
    const double place_r = tube_r - bound_r - 0.05 * pitch;
    std::vector<dem::Vec3> layer_a, layer_b;
    for (int pass = 0; pass < 2; ++pass) {
        auto& layer = pass == 0 ? layer_a : layer_b;
        const double off = pass == 0 ? 0.0 : 0.5 * pitch;
        const int n = static_cast<int>(std::ceil(tube_r / pitch)) + 1;
        for (int i = -n; i <= n; ++i)
            for (int j = -n; j <= n; ++j) {
                const dem::Vec3 p(i * pitch + off, j * pitch + off, 0.0);
                if (p.norm() <= place_r)
                    layer.push_back(p);
            }
    }
    if (layer_a.empty() || layer_b.empty())
        return Error::at(ErrorCode::invalid_value, "/repose/tube_diameter_m",
                         "tube_diameter_m " + num4(scene.tube_diameter_m) +
                             " m holds no seed of bounding diameter " + num4(2.0 * bound_r) +
                             " m; it must be at least about two seeds across");
    std::vector<dem::Vec3> places;
    for (int layer = 0; static_cast<int>(places.size()) < scene.seed_count; ++layer) {
        const auto& l = layer % 2 == 0 ? layer_a : layer_b;
        for (const dem::Vec3& p : l) {
            if (static_cast<int>(places.size()) == scene.seed_count)
                break;
            places.push_back(p + dem::Vec3(0.0, 0.0, bound_r + 0.5 * pitch + layer * pitch));
        }
    }
    const double fill_top = places.back().z() + bound_r;
    const double tube_h = fill_top + d;

    dem::MaterialTable mats;
    const dem::Material seed_mat{"seed", density, sd.shear_modulus_pa * scene.shear_modulus_scale,
                                 sd.poisson};
    const dem::MaterialIdx seed_m = mats.add(seed_mat);
    const dem::Material plate_mat{scene.plate.name + " (plate)", 7800.0,
                                  scene.plate.shear_modulus_pa, scene.plate.poisson};
    const dem::Material tube_mat{scene.tube.name + " (tube)", 7800.0, scene.tube.shear_modulus_pa,
                                 scene.tube.poisson};
    const dem::MaterialIdx plate_m = mats.add(plate_mat);
    const dem::MaterialIdx tube_m = mats.add(tube_mat);
    mats.set_pair(seed_m, seed_m, scene.seed_seed);
    mats.set_pair(seed_m, plate_m, scene.plate.with_seed);
    mats.set_pair(seed_m, tube_m, scene.tube.with_seed);
    if (auto ok = mats.validate(); !ok)
        return ok.take_error();

    // Time step: as check_time_step judges it (smallest sphere, its own volume's mass).
    const double impact = std::sqrt(2.0 * kGravity * fill_top) + scene.lift_speed_m_s;
    const double tr = dem::rayleigh_time_s(min_r, seed_mat);
    const double m_min = density * 4.0 / 3.0 * kPi * min_r * min_r * min_r;
    double tc =
        dem::hertz_contact_time_s(0.5 * m_min, 0.5 * min_r, e_eff(seed_mat, seed_mat), impact);
    for (const auto* w : {&plate_mat, &tube_mat})
        tc = std::min(tc, dem::hertz_contact_time_s(m_min, min_r, e_eff(seed_mat, *w), impact));
    const double dt = std::min(scene.time_step_fraction * tr, tc / 10.5);
    out.dt_s = dt;
    out.rayleigh_fraction = dt / tr;

    dem::SimulationConfig cfg;
    cfg.dt_s = dt;
    // The heap may run far out when friction is low; seeds past the box are taken out, not an
    // error, and the read-out counts what is left.
    const double half = std::max(0.25, 6.0 * tube_r);
    cfg.domain = {dem::Vec3(-half, -half, -0.01), dem::Vec3(half, half, tube_h + 0.02)};
    cfg.guards.escape = dem::EscapePolicy::remove;
    cfg.contact.rolling = scene.rolling;
    cfg.skin_m = 0.25 * d;
    cfg.threads = scene.threads;
    cfg.sample_every = 0;
    cfg.time_step_limits.max_impact_speed_m_s = impact;
    auto sim_r = dem::Simulation::create(cfg, mats);
    if (!sim_r)
        return sim_r.take_error();
    dem::Simulation& sim = *sim_r;

    auto plate = geometry::Plane::create(dem::Vec3::Zero(), dem::Vec3::UnitZ());
    if (!plate)
        return plate.take_error();
    dem::WallOptions plate_o;
    plate_o.name = "plate";
    plate_o.material = plate_m;
    if (auto w = sim.add_plane(*plate, plate_o); !w)
        return w.take_error();
    auto tube = geometry::Cylinder::create(dem::Vec3::Zero(), dem::Vec3::UnitZ(), tube_r, 0.0,
                                           tube_h, geometry::CylinderSide::inside, false);
    if (!tube)
        return tube.take_error();
    dem::WallOptions tube_o;
    tube_o.name = "tube";
    tube_o.material = tube_m;
    auto tube_w = sim.add_cylinder(*tube, tube_o);
    if (!tube_w)
        return tube_w.take_error();
    for (SeedKind& k : kinds) {
        auto t = sim.add_template(k.clump);
        if (!t)
            return t.take_error();
        k.index = *t;
    }

    RandomStream rng(scene.random_seed, 0x7265706f7365ULL); // "repose"
    std::vector<int> kind_of; // by BodyId value; -1 for a plain sphere
    std::vector<double> sphere_r;
    for (const dem::Vec3& p0 : places) {
        const dem::Vec3 jitter(rng.uniform(-0.02, 0.02) * pitch, rng.uniform(-0.02, 0.02) * pitch,
                               0.0);
        Result<dem::BodyId> id = dem::BodyId{};
        double r = 0.0;
        int kind = -1;
        if (spheres) {
            r = 0.5 * d * rng.uniform(1.0 - sd.size_spread, 1.0 + sd.size_spread);
            id = sim.add_sphere({.radius_m = r, .material = seed_m, .position_m = p0 + jitter});
        } else {
            kind = std::min(sd.variants - 1, static_cast<int>(rng.uniform() * sd.variants));
            id = sim.add_clump({.clump = kinds[static_cast<std::size_t>(kind)].index,
                                .material = seed_m,
                                .position_m = p0 + jitter,
                                .orientation = random_rotation(rng)});
        }
        if (!id)
            return id.take_error();
        if (kind_of.size() <= id->value) {
            kind_of.resize(id->value + 1, -1);
            sphere_r.resize(id->value + 1, 0.0);
        }
        kind_of[id->value] = kind;
        sphere_r[id->value] = r;
    }
    out.seeds_inserted = scene.seed_count;

    // The seeds' spheres in the world (clump components one by one).
    auto gather = [&](std::vector<dem::Vec3>& c, std::vector<double>& r) {
        c.clear();
        r.clear();
        for (dem::BodyId id : sim.body_ids()) {
            const int k = kind_of[id.value];
            if (k < 0) {
                c.push_back(sim.position(id));
                r.push_back(sphere_r[id.value]);
                continue;
            }
            const dem::Vec3 p = sim.position(id);
            const dem::Quat q = sim.orientation(id);
            for (const auto& s : kinds[static_cast<std::size_t>(k)].clump.spheres()) {
                c.push_back(p + q * s.offset_m);
                r.push_back(s.radius_m);
            }
        }
    };

    if (auto ok = sim.run_for(scene.settle_s); !ok)
        return ok.take_error();
    std::vector<dem::Vec3> centres;
    std::vector<double> radii;
    gather(centres, radii);
    double top = 0.0;
    for (std::size_t i = 0; i < centres.size(); ++i)
        top = std::max(top, centres[i].z() + radii[i]);
    out.column_height_m = top;
    out.lift_height_m = top + d;

    const double t0 = sim.time_s();
    const double cruise = std::max(0.0, out.lift_height_m / scene.lift_speed_m_s - kRamp_s);
    auto profile =
        geometry::PiecewiseLinearProfile::create({{t0, 0.0},
                                                  {t0 + kRamp_s, scene.lift_speed_m_s},
                                                  {t0 + kRamp_s + cruise, scene.lift_speed_m_s},
                                                  {t0 + 2.0 * kRamp_s + cruise, 0.0}});
    if (!profile)
        return profile.take_error();
    geometry::TranslationSpec lift;
    lift.vz_m_s = *profile;
    auto motion = geometry::RigidMotion::create(std::nullopt, lift);
    if (!motion)
        return motion.take_error();
    if (auto ok = sim.set_wall_motion(*tube_w, *motion); !ok)
        return ok.take_error();
    if (auto ok = sim.run_for(2.0 * kRamp_s + cruise); !ok)
        return ok.take_error();

    double rested = 0.0;
    std::tie(out.max_speed_at_readout_m_s, out.fastest_seed_m) = fastest(sim);
    while (out.max_speed_at_readout_m_s >= scene.rest_speed_m_s && rested < scene.max_rest_s) {
        const double chunk = std::min(kRestChunk_s, scene.max_rest_s - rested);
        if (auto ok = sim.run_for(chunk); !ok)
            return ok.take_error();
        rested += chunk;
        std::tie(out.max_speed_at_readout_m_s, out.fastest_seed_m) = fastest(sim);
    }
    out.at_rest = out.max_speed_at_readout_m_s < scene.rest_speed_m_s;
    out.simulated_s = sim.time_s();
    out.steps = sim.step();
    out.seeds_in_heap = static_cast<int>(sim.body_count());

    gather(centres, radii);
    auto fit = fit_repose_angle(centres, radii, dem::Vec3::Zero(), d, scene.fit);
    if (!fit)
        return fit.take_error();
    out.fit = std::move(*fit);
    // A heap still slumping stands steeper than it will at rest (2000 seeds in a 50.4 mm tube:
    // 28.8 deg read 1.5 s after the lift while sliding at 3-6 cm/s, 25.3 deg once at rest), so an
    // angle read before rest is kept but said to be one.
    if (!out.at_rest) {
        char buf[200];
        std::snprintf(buf, sizeof buf,
                      "heap still moving at the read-out: fastest seed %.3g m/s (rest %.3g m/s) "
                      "after max_rest_s %.3g s; a slumping heap reads steeper than at rest",
                      out.max_speed_at_readout_m_s, scene.rest_speed_m_s, scene.max_rest_s);
        out.fit.note = buf + (out.fit.note.empty() ? "" : "; " + out.fit.note);
    }
    out.cpu_s = static_cast<double>(std::clock() - cpu0) / CLOCKS_PER_SEC;

    auto& a = out.assumptions;
    a.push_back({"repose_tube_diameter", scene.tube_diameter_m, "m",
                 "the study publishes the angle, not its tube; our figure"});
    a.push_back({"repose_lift_speed", scene.lift_speed_m_s, "m/s", "our figure"});
    a.push_back({"repose_seed_count", static_cast<double>(scene.seed_count), "",
                 "our figure; the angle depends on the heap size"});
    a.push_back({"repose_size_spread", sd.size_spread, "",
                 "uniform +/- spread of the seed size (our figure)"});
    a.push_back({"seed_density", density, "kg/m3",
                 "1000-seed mass over the fitted " + std::to_string(sd.spheres_per_seed) +
                     "-sphere volume"});
    a.push_back({"shear_modulus_scale", scene.shear_modulus_scale, "", "the level's softening"});
    a.push_back({"time_step_fraction_of_rayleigh", out.rayleigh_fraction, "",
                 "asked " + num4(scene.time_step_fraction) + "; Hertz limit t_c/10.5 applied"});
    a.push_back({"repose_rest_speed", scene.rest_speed_m_s, "m/s",
                 "heap read when no seed moves faster (or after max_rest_s)"});
    for (const auto* w : {&scene.plate, &scene.tube})
        a.push_back({w == &scene.plate ? "plate_shear_modulus" : "tube_shear_modulus",
                     w->shear_modulus_pa, "Pa",
                     w->name + " (our choice of material: the study names none); with the seed e " +
                         num4(w->with_seed.restitution) + ", mu_s " +
                         num4(w->with_seed.static_friction) + ", mu_r " +
                         num4(w->with_seed.rolling_friction)});
    return out;
}

} // namespace sowsim::meters
