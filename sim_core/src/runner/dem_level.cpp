// The DEM levels: one meters::run_meter per replicate (the meter in DEM: fill, read-out, release
// events), then the same flight, landing, spacing and index code as the analytic level, so the
// result document, the histogram and the trace read a DEM job like an analytic one.
//
// dem_coarse (fidelity.md): one volume-equivalent sphere per seed, seed shear modulus softened by
// the level's rule (coarse_softening: x 0.05, or stiffer where the device's springs or its impacts
// would press two seeds too far into each other), dt = 0.35 T_R or, where shorter, 1/10.5 of the
// Hertz contact time (the binding limit for softened seeds), settle 0.3 s, then the steady window
// until the sample is released.
// dem_fine: clumps fitted to each drawn seed shape (8 spheres, up to 24 for thin draws), the seed
// G softened x 0.2 (k_fine_shear_modulus_scale), dt = 0.2 T_R or the Hertz limit, settle 0.5 s.
#include "levels.hpp"

#include "sowsim/common/number_text.hpp"
#include "sowsim/analytic/operating.hpp"
#include "sowsim/common/random.hpp"
#include "sowsim/meters/impact_speed.hpp"
#include "sowsim/meters/meter_checkpoint.hpp"
#include "sowsim/meters/meter_geometry.hpp"
#include "sowsim/meters/meter_run.hpp"
#include "sowsim/meters/seed_shapes.hpp"
#include "sowsim/scene/device_parts.hpp"
#include "sowsim/metrics/fill.hpp"
#include "sowsim/metrics/spacing.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <numbers>

namespace sowsim::runner::detail {
namespace {

constexpr std::uint64_t landing_purpose = 13;

// dem_fine's softened seed G (fidelity.md: "the published material stiffness or a converged
// softened one"): x 0.2. At x 0.05 and x 0.1 clumps jam past the overlap guard (their ~1 mm tip
// spheres reach 0.25 r at ~1.3 N seed on seed at x 0.05), the full G costs 2.2x the steps of x 0.2.
// Converged at x 0.2: tests/bench/meters/run_fine_convergence.sh (disc example scene, seed 42, 10
// spacings, 29 read-outs each) gave the same fill at x 0.2 and x 0.4: single 44.8 % [28.4,
// 62.5], multiple 0 % [0, 11.7], empty 55.2 % [37.6, 71.6] (Wilson 95 %); 120 vs 183 s CPU.
constexpr double k_fine_shear_modulus_scale = 0.2;

// dem_coarse's softening of the seed G, one rule for every device: the smallest scale s at which
// two seeds struck together at the highest impact speed v of the time-step check peak under 0.2 r,
// 80 % of the engine's 0.25 r overlap guard (Hertz, two equal spheres of radius r and mass m:
// delta_max = (15 m* v^2 / (16 E* sqrt(R*)))^(2/5) with m* = m / 2, R* = r / 2, E* = E / (2 (1 -
// nu^2)), E = 2 G (1 + nu) scaled by s, so delta_max ~ s^(-2/5)), at least x 0.05 (the common
// softening; at x 0.01 the disc's seeds reached the guard at a few newtons) and at most 1 (the
// material's own G). r and m are the smallest class's volume-equivalent sphere at its mean size
// and mass (the seed the level simulates). The potato meter's tubers are the case it was made
// for: G 2 MPa, r 22 mm, 52 g, struck at ~3.1 m/s: x 0.48; at x 0.05 tubers ran into each other
// past the guard (3 crushed in 20 spacings, the job failed at 30). The proposal to bound instead
// the overlap under the largest sprung-part force (preload + stiffness x largest opening) at 0.1 r
// gave the pickup x 0.075, where every one of seeds 1-4 and 7 failed on the guard at 50 spacings:
// the clamp's 3.9 N is not what presses tubers together; it is stated beside the rule (the held
// overlap at the chosen scale), not applied. Clump seeds (a job's dem.spheres_per_seed > 1) touch
// through their spheres, smaller than r, with the whole seed's mass behind each: the same bound on
// the clump's smallest sphere (radius r_s of the class's clump at its mean size, the class's mean
// mass), the class that needs the stiffest taken (coarse_clump_softening). At x 0.05 the potato
// meter's 5-sphere tubers (r_s 17.3 mm) passed the guard against the splints (3 crushed by 1.85 s
// on the convergence ladder's rung, 4 spacings, seed 7); the rule gives x 0.98 (3 spheres: x 0.69).
// The maize clumps of the disc and the spoon keep x 0.05 at 2-8 spheres (the disc x 0.084 at 8);
// the ginseng clumps of the cell wheel take x 0.095 at 6 and x 0.29 at 8 spheres (their ~1 mm
// spheres).
struct Softening {
    double scale = 0.05;
    std::string basis;
};

constexpr double k_coarse_floor_scale = 0.05, k_struck_overlap = 0.2;

// The scale s at which two seeds of mass m struck together at v through spheres of radius r peak
// at k_struck_overlap r (Hertz, m* = m / 2, R* = r / 2, delta ~ s^(-2/5)); delta_full / r at x 1
// is returned through struck_full.
// E* of two spheres of the seed material against each other.
double pair_modulus_pa(const scene::MaterialRecord& m) {
    const double e = 2.0 * m.shear_modulus_pa * (1.0 + m.poisson);
    return e / (2.0 * (1.0 - m.poisson * m.poisson));
}

double struck_scale(const scene::MaterialRecord& m, double r, double mass, double v,
                    double& struck_full) {
    const double e_star = pair_modulus_pa(m);
    struck_full =
        std::pow(15.0 * 0.5 * mass * v * v / (16.0 * e_star * std::sqrt(0.5 * r)), 0.4) / r;
    return std::pow(struck_full / k_struck_overlap, 2.5);
}

Softening coarse_clump_softening(const scene::JobSpec& spec, int spheres_per_seed) {
    Softening out;
    out.basis = "x " + num4(k_coarse_floor_scale) + ", the level's floor";
    auto geo = meters::build_geometry(spec.scene, meters::GeometryOptions{spheres_per_seed});
    const scene::MaterialRecord* m = spec.scene.seed_material;
    if (!geo || !m || !(m->shear_modulus_pa > 0.0) || geo.value().parts.empty())
        return out; // run_meter reports the geometry or material error itself
    const double v = meters::highest_impact_speed(geo.value()).speed_m_s;
    double need = 0.0, r_need = 0.0, mass_need = 0.0, full_need = 0.0;
    std::string cls;
    for (const analytic::SeedClass& c : scene::seed_population(spec.scene).classes) {
        double sz[3] = {c.length_mm.mean * 1e-3, c.width_mm.mean * 1e-3,
                        c.thickness_mm.mean * 1e-3};
        std::sort(sz, sz + 3, [](double a, double b) { return a > b; });
        // A class too thin for the count is thickened by the run; its spheres are then at least
        // half the thickness, the fit's smallest sphere otherwise.
        double r = 0.5 * sz[2];
        if (auto fit = meters::fit_seed_clump(meters::shape_of_class(c.name), {sz[0], sz[1], sz[2]},
                                              spheres_per_seed))
            for (const auto& sp : fit.value().spheres)
                r = std::min(r, sp.radius_m);
        const double mass = c.mass_g.mean * 1e-3;
        if (!(r > 0.0) || !(mass > 0.0))
            continue;
        double full = 0.0;
        const double s = struck_scale(*m, r, mass, v, full);
        if (cls.empty() || s > need) {
            need = s;
            r_need = r;
            mass_need = mass;
            full_need = full;
            cls = c.name;
        }
    }
    if (cls.empty())
        return out;
    out.scale = std::clamp(need, k_coarse_floor_scale, 1.0);
    out.basis =
        "x " + num4(out.scale) + " = max(" + num4(k_coarse_floor_scale) + ", " + num4(need) +
        ") capped at 1: two " + cls + " seeds (" + num4(1e3 * mass_need) + " g) as " +
        std::to_string(spheres_per_seed) + "-sphere clumps struck together at " + num4(v) +
        " m/s (the time step's highest impact speed) through their smallest " + num4(2e3 * r_need) +
        " mm spheres peak at " + num4(k_struck_overlap) + " r at x " + num4(need) +
        " (Hertz, the whole seed's mass behind the sphere); at x " + num4(out.scale) +
        " they peak at " + num4(full_need * std::pow(out.scale, -0.4)) + " r";
    return out;
}

Softening coarse_softening(const scene::JobSpec& spec, int spheres_per_seed) {
    constexpr double floor_scale = k_coarse_floor_scale;
    Softening out;
    out.basis = "x " + num4(floor_scale) + ", the level's floor";
    if (spheres_per_seed != 1)
        return coarse_clump_softening(spec, spheres_per_seed);
    auto geo = meters::build_geometry(spec.scene, meters::GeometryOptions{spheres_per_seed});
    const scene::MaterialRecord* m = spec.scene.seed_material;
    if (!geo || !m || !(m->shear_modulus_pa > 0.0) || geo.value().parts.empty())
        return out; // run_meter reports the geometry or material error itself
    double force_n = 0.0;
    std::string part = "none";
    for (const meters::MeterPart& p : geo.value().parts)
        if (p.spring) {
            const double f =
                p.spring->preload_n + p.spring->stiffness_n_m * p.spring->max_opening_m;
            if (f > force_n) {
                force_n = f;
                part = p.name;
            }
        }
    double r = 0.0, mass = 0.0;
    std::string cls;
    for (const analytic::SeedClass& c : scene::seed_population(spec.scene).classes) {
        double sz[3] = {c.length_mm.mean * 1e-3, c.width_mm.mean * 1e-3,
                        c.thickness_mm.mean * 1e-3};
        std::sort(sz, sz + 3, [](double a, double b) { return a > b; });
        auto fit = meters::fit_seed_clump(meters::shape_of_class(c.name), {sz[0], sz[1], sz[2]}, 1);
        if (!fit)
            continue;
        const double rc = std::cbrt(3.0 * fit.value().shape_volume_m3 / (4.0 * std::numbers::pi));
        if (cls.empty() || rc < r) {
            r = rc;
            mass = c.mass_g.mean * 1e-3;
            cls = c.name;
        }
    }
    if (cls.empty() || !(mass > 0.0))
        return out;
    const double held_full =
        std::pow(3.0 * force_n / (4.0 * pair_modulus_pa(*m) * std::sqrt(0.5 * r)), 2.0 / 3.0) / r;
    const double v = meters::highest_impact_speed(geo.value()).speed_m_s;
    double struck_full = 0.0;
    const double s_struck = struck_scale(*m, r, mass, v, struck_full);
    out.scale = std::clamp(s_struck, floor_scale, 1.0);
    out.basis = "x " + num4(out.scale) + " = max(" + num4(floor_scale) + ", " + num4(s_struck) +
                ") capped at 1: two " + num4(2e3 * r) + " mm " + cls +
                " seeds (volume-equivalent at the mean size, " + num4(1e3 * mass) +
                " g) struck together at " + num4(v) +
                " m/s (the time step's highest impact speed) peak at " + num4(k_struck_overlap) +
                " r at x " + num4(s_struck) + " (Hertz); held by the " + num4(force_n) +
                " N of part " + part + " (preload + stiffness x largest opening) they overlap " +
                num4(held_full * std::pow(out.scale, -2.0 / 3.0)) + " r at x " + num4(out.scale);
    return out;
}

meters::MeterRunSettings settings_for(scene::Fidelity level, const scene::JobSpec& spec,
                                      const analytic::DerivedKinematics& kin) {
    meters::MeterRunSettings s;
    if (level == scene::Fidelity::dem_coarse) {
        s.rayleigh_fraction = 0.35;
        s.spheres_per_seed = spec.dem.spheres_per_seed.value_or(1);
        s.shear_modulus_scale = coarse_softening(spec, s.spheres_per_seed).scale;
        // A few-sphere clump asked for in the job's dem block: thin draws are fitted thicker
        // rather than with the 15-80 spheres they would need (stated as an assumption).
        s.thicken_thin_seeds = true;
        s.settle_s = 0.3;
    } else {
        s.shear_modulus_scale = k_fine_shear_modulus_scale;
        s.rayleigh_fraction = 0.2;
        // The count follows the drawn shape: 8 spheres fit every preset class at its mean size,
        // thin draws take up to 24 (thin maize needs 15-17; the thinnest tails 36-110, whose
        // tip spheres of 0.15-0.4 mm would cut the time step 3-7 fold: those are fitted at 24
        // spheres, thickened, and counted in the result).
        s.spheres_per_seed = 8;
        s.max_spheres_per_seed = 24;
        s.thicken_thin_seeds = true;
        s.settle_s = 0.5;
    }
    const scene::DemOverrides& o = spec.dem;
    if (o.time_step_fraction)
        s.rayleigh_fraction = *o.time_step_fraction;
    if (o.shear_modulus_scale)
        s.shear_modulus_scale = *o.shear_modulus_scale;
    if (o.spheres_per_seed) {
        s.spheres_per_seed = *o.spheres_per_seed;
        if (s.max_spheres_per_seed > 0)
            s.max_spheres_per_seed = std::max(s.max_spheres_per_seed, s.spheres_per_seed);
    }
    if (o.snapshot_every_steps)
        s.snapshot_every_steps = *o.snapshot_every_steps;
    if (o.scene_extent)
        s.scene_extent = *o.scene_extent;
    s.seed_size_variants = 8;
    s.releases_wanted = spec.scene.analytic.sample.spacings_per_replicate + 1;
    // Room for a poor fill: three cell intervals per wanted seed beyond one turn and the settle.
    const double turn_s = kin.meter_speed_rpm > 0.0 ? 60.0 / kin.meter_speed_rpm : 1.0;
    s.max_simulated_s =
        s.settle_s + 1.5 * turn_s + 3.0 * s.releases_wanted * std::max(kin.cell_interval_s, 1e-3);
    s.series_every_s = 0.01;
    return s;
}

// Releases -> flights -> landings -> spacings and indices, as analytic::simulate_replicate does.
Result<void> fill_output(const scene::JobSpec& spec, const meters::MeterRunRecord& rec,
                         const analytic::DerivedKinematics& kin, int replicate,
                         analytic::ReplicateOutput& out) {
    const analytic::DeviceScene& scene = spec.scene.analytic;
    const analytic::ReleaseParams& rel = scene::release_params(spec.scene);
    const double v_m = kin.planter_speed_m_s;
    const double belt_z = rec.drop_point_m.z() - rel.drop_height_m;
    out = analytic::ReplicateOutput{};
    out.replicate = replicate;
    out.theoretical_spacing_m = kin.theoretical_spacing_m;
    std::int64_t k = 0;
    for (const meters::SeedEvent& e : rec.events) {
        if (e.kind != meters::SeedEventKind::released || !e.counted)
            continue;
        const double u_h = e.velocity_m_s.dot(rec.travel_dir);
        const double v_z = e.velocity_m_s.z();
        const double speed = std::hypot(u_h, v_z);
        const double beta = speed > 0.0 ? std::atan2(-v_z, -u_h) : 0.0;
        const double height = e.position_m.z() - belt_z;
        if (!(height > 0.0))
            return Error::at(ErrorCode::invalid_value, "/scene/release/drop_height_m",
                             "the belt lies above the DEM release point (release at " +
                                 std::to_string(e.position_m.z() - rec.drop_point_m.z()) +
                                 " m from the drop point)");
        // Maximal scene: the event is the first touch of the belt, which moves at v_m under the
        // meter, so the ground position is where the meter was plus where under it the seed
        // touched; no flight is left.
        const double dx_m =
            rec.fall_in_dem ? 0.0 : analytic::free_flight(v_m, speed, beta, height).dx_m;
        // The belt bounce is not in the DEM scene (a seed sticks at its first touch at either
        // extent): the analytic level's landing scatter.
        RandomStream rng(spec.seed, (static_cast<std::uint64_t>(replicate) << 36) ^
                                        (landing_purpose << 32) ^ static_cast<std::uint64_t>(k));
        const double x = v_m * e.time_s + (e.position_m - rec.drop_point_m).dot(rec.travel_dir) +
                         dx_m + rel.landing_jitter_m * rng.normal();
        std::int32_t cell = -1;
        if (e.pocket >= 0)
            for (std::size_t i = 0; i < rec.readings.size(); ++i)
                if (rec.readings[i].pocket == e.pocket && rec.readings[i].pass == e.pocket_pass) {
                    cell = static_cast<std::int32_t>(i);
                    break;
                }
        out.releases.push_back({e.time_s, analytic::ReleaseSource::main, cell, 1});
        out.landings.push_back({e.time_s, x, cell, analytic::ReleaseSource::main});
        ++k;
    }
    // DEM-coupled self-compensation: the cell after each detected empty one is the reseed.
    analytic::CompensationSummary& cs = out.compensation;
    if (rec.compensation_enabled) {
        cs.enabled = true;
        cs.motor_profile = rec.motor_profile;
        const double L = kin.theoretical_spacing_m;
        for (analytic::CompensationEvent ev : rec.compensation_events) {
            if (ev.detected)
                ++cs.misses_detected;
            if (ev.reseed_attempted)
                ++cs.reseeds_attempted;
            const std::int32_t reseed_cell = ev.cell_index + 1, prev_cell = ev.cell_index - 1;
            const analytic::SeedLanding* reseed = nullptr;
            const analytic::SeedLanding* prev = nullptr;
            for (auto& l : out.landings) {
                if (l.cell_index == reseed_cell) {
                    l.source = analytic::ReleaseSource::reseed;
                    if (!reseed)
                        reseed = &l;
                }
                if (l.cell_index == prev_cell && (!prev || l.landing_x_m > prev->landing_x_m))
                    prev = &l;
            }
            for (auto& r : out.releases)
                if (r.cell_index == reseed_cell)
                    r.source = analytic::ReleaseSource::reseed;
            if (static_cast<std::size_t>(reseed_cell) < rec.readings.size())
                ev.reseed_seeds = rec.readings[static_cast<std::size_t>(reseed_cell)].seeds;
            if (reseed) {
                ev.reseed_release_time_s = reseed->release_time_s;
                ev.reseed_landing_x_m = reseed->landing_x_m;
                if (prev) {
                    ev.spacing_from_previous_m = reseed->landing_x_m - prev->landing_x_m;
                    ev.qualified = ev.spacing_from_previous_m > 0.5 * L &&
                                   ev.spacing_from_previous_m <= 1.5 * L;
                }
            }
            if (ev.qualified)
                ++cs.reseeds_qualified;
            cs.events.push_back(ev);
        }
        cs.reseed_qualified_pct =
            cs.reseeds_attempted > 0 ? 100.0 * cs.reseeds_qualified / cs.reseeds_attempted : 0.0;
    }
    std::sort(out.landings.begin(), out.landings.end(),
              [](const analytic::SeedLanding& a, const analytic::SeedLanding& b) {
                  return a.landing_x_m < b.landing_x_m;
              });
    const std::size_t wanted = static_cast<std::size_t>(scene.sample.spacings_per_replicate) + 1;
    if (out.landings.size() > wanted)
        out.landings.resize(wanted);
    for (std::size_t i = 1; i < out.landings.size(); ++i)
        out.spacings_m.push_back(out.landings[i].landing_x_m - out.landings[i - 1].landing_x_m);
    out.indices = metrics::spacing_indices(out.spacings_m,
                                           metrics::SpacingOptions{kin.theoretical_spacing_m});
    for (const meters::PocketReading& r : rec.readings)
        if (r.counted)
            out.fill_counts.push_back(r.seeds);
    out.fill = metrics::fill_metrics(out.fill_counts);
    std::vector<double> xs;
    for (const auto& l : out.landings)
        xs.push_back(l.landing_x_m);
    out.density = metrics::seed_density(xs, scene.sample.section_length_m);
    return {};
}

void dem_metrics(const meters::MeterRunRecord& rec, std::vector<analytic::MetricValue>& m) {
    double torque = 0.0, power = 0.0;
    int n = 0;
    for (const auto& s : rec.series)
        if (s.time_s >= rec.counted_from_s) {
            torque += s.shaft_torque_nm;
            power += s.shaft_power_w;
            ++n;
        }
    const double nan = std::nan("");
    m.push_back({"shaft_torque_mean_nm", n > 0 ? torque / n : nan});
    m.push_back({"shaft_power_mean_w", n > 0 ? power / n : nan});
    double peak_sum = 0.0, peak_max = 0.0;
    for (const auto& p : rec.peaks) {
        peak_sum += p.max_contact_force_n;
        peak_max = std::max(peak_max, p.max_contact_force_n);
    }
    const double np = static_cast<double>(rec.peaks.size());
    m.push_back({"peak_contact_force_mean_n", np > 0 ? peak_sum / np : nan});
    m.push_back({"peak_contact_force_max_n", np > 0 ? peak_max : nan});
    m.push_back({"damage_pct",
                 np > 0 ? 100.0 * static_cast<double>(rec.seeds_over_damage_threshold) / np : nan});
    m.push_back({"seeds_released", static_cast<double>(rec.seeds_released)});
    m.push_back({"simulated_s", rec.simulated_s});
    m.push_back({"cpu_s", rec.cpu_s});
    m.push_back({"wall_s_per_100_released",
                 rec.seeds_released > 0
                     ? 100.0 * rec.wall_s / static_cast<double>(rec.seeds_released)
                     : nan});
}

// The settings the job's "dem" block changed from the level's own ("" = none).
std::string overridden_names(const scene::DemOverrides& o) {
    std::string names;
    auto add = [&](bool set, const char* name) {
        if (set)
            names += (names.empty() ? "" : ", ") + std::string(name);
    };
    add(o.time_step_fraction.has_value(), "time_step_fraction");
    add(o.shear_modulus_scale.has_value(), "shear_modulus_scale");
    add(o.spheres_per_seed.has_value(), "spheres_per_seed");
    add(o.snapshot_every_steps.has_value(), "snapshot_every_steps");
    add(o.scene_extent.has_value(), "scene_extent");
    return names.empty() ? "none" : names;
}

// What a DEM level does not use and what it assumes (result "not_modelled" / "assumptions"): the
// analytic fill model's knobs are replaced by contacts; compensation other than the disc's self
// mode is not simulated (the 'before' indices are stated in level_settings); every assumption the
// run stated is listed with the level's own numeric settings.
void dem_disclosure(const scene::JobSpec& spec, const meters::MeterRunSettings& settings,
                    const meters::MeterRunRecord& rec, JobOutput& out) {
    const analytic::CompensationMode mode = spec.scene.analytic.compensation.mode;
    out.not_modelled.push_back({"/scene/fill",
                                "the fill comes from DEM contacts in the built geometry; the "
                                "analytic fill model's probabilities and jitters are not used",
                                false});
    if (mode != analytic::CompensationMode::none && !rec.compensation_enabled)
        out.not_modelled.push_back(
            {"/scene/compensation/mode",
             "this compensation mode is not simulated at the DEM levels for this device", true});
    const char* level_basis =
        "the level's setting (fidelity.md), overridable in the job's dem block";
    out.assumptions.push_back({"shear_modulus_scale", settings.shear_modulus_scale, "",
                               spec.dem.shear_modulus_scale ? "set by the job" : level_basis});
    out.assumptions.push_back({"time_step_fraction_of_rayleigh", settings.rayleigh_fraction, "",
                               spec.dem.time_step_fraction ? "set by the job" : level_basis});
    out.assumptions.push_back({"spheres_per_seed", static_cast<double>(settings.spheres_per_seed),
                               "", spec.dem.spheres_per_seed ? "set by the job" : level_basis});
    out.assumptions.push_back({"damage_force_threshold_n", rec.damage_force_threshold_n, "",
                               "placeholder: no published damage force for these seeds"});
    for (const auto& [name, text] : rec.settings)
        if (name.rfind("assumption_", 0) == 0)
            out.assumptions.push_back({name, 0.0, text, "stated by the DEM run"});
}

bool is_count_setting(const std::string& name) {
    static const char* k[] = {"seeds_inserted",
                              "seeds_released",
                              "seeds_released_counted",
                              "seeds_removed",
                              "seeds_in_box_at_end",
                              "simulated_s",
                              "steps",
                              "max_particles",
                              "particle_steps",
                              "cpu_s",
                              "wall_s",
                              "counted_from_s"};
    return std::any_of(std::begin(k), std::end(k), [&](const char* s) { return name == s; });
}

Result<void> run_dem(scene::Fidelity level, const scene::JobSpec& spec, RunControl& control,
                     JobOutput& out) {
    control.progress(0.0, "kinematics");
    auto kin = analytic::derived_kinematics(spec.scene.analytic);
    if (!kin)
        return kin.take_error();
    out.kinematics = std::move(kin.value());
    out.theoretical_spacing_m = out.kinematics.theoretical_spacing_m;
    const meters::MeterRunSettings settings = settings_for(level, spec, out.kinematics);

    out.replicate_results.resize(static_cast<std::size_t>(spec.replicates));
    meters::MeterRunTotals totals;
    // Checkpoints (issue 9 item 3): the finished replicates' records and the running one's state.
    const double checkpoint_every_s =
        spec.dem.checkpoint_every_s.value_or(scene::DemOverrides::kDefaultCheckpointEveryS);
    meters::DemJobProgress job_progress;
    job_progress.key = std::string(scene::to_string(level)) + "/" +
                       std::string(scene::to_string(spec.device)) + "/" +
                       std::to_string(spec.seed) + "/" + std::to_string(spec.replicates);
    job_progress.threads = meters::process_threads();
    // The replicate a checkpoint resumed, and the thread count that wrote it (-1: none).
    int resumed_replicate = -1, written_threads = 0;
    if (const auto blob = control.resume_checkpoint(); !blob.empty()) {
        auto p = meters::decode_job_progress(blob, job_progress.key);
        if (p && p->finished.size() < static_cast<std::size_t>(spec.replicates)) {
            job_progress = std::move(*p);
            written_threads = job_progress.threads;
            resumed_replicate = static_cast<int>(job_progress.finished.size());
            job_progress.threads = meters::process_threads(); // what later checkpoints record
            control.resumed({static_cast<int>(job_progress.finished.size()),
                             static_cast<int>(job_progress.finished.size()),
                             job_progress.running.empty() ? 0.0 : job_progress.running_simulated_s,
                             0.0});
        } else {
            out.warnings.push_back(
                "checkpoint not used, the job ran from the start: " +
                (p ? std::string("it holds every replicate already") : p.error().message));
        }
    }
    std::string thread_note; // a resume at another thread count, said in level_settings
    for (int r = 0; r < spec.replicates; ++r) {
        if (control.cancelled())
            return Error{
                ErrorCode::cancelled, "cancelled before replicate " + std::to_string(r + 1), {}};
        ReplicateResult& rep = out.replicate_results[static_cast<std::size_t>(r)];
        const auto t0 = std::chrono::steady_clock::now();
        const std::string label =
            "replicate " + std::to_string(r + 1) + "/" + std::to_string(spec.replicates);
        auto progress = [&](double f, const std::string& stage) {
            control.progress((r + f) / spec.replicates, label + " " + stage);
            return !control.cancelled();
        };
        const auto ur = static_cast<std::size_t>(r);
        meters::MeterCheckpoints checkpoints;
        checkpoints.every_s = checkpoint_every_s;
        checkpoints.sink = [&](std::vector<std::uint8_t> state, double simulated_s,
                               double save_wall_s) {
            const auto encode0 = std::chrono::steady_clock::now();
            job_progress.running = std::move(state);
            job_progress.running_simulated_s = simulated_s;
            auto bytes = meters::encode_job_progress(job_progress);
            const double encode_s =
                std::chrono::duration<double>(std::chrono::steady_clock::now() - encode0).count();
            control.checkpoint(std::move(bytes), {r, static_cast<int>(job_progress.finished.size()),
                                                  simulated_s, save_wall_s + encode_s});
        };
        // The state resumed from is read before the first new checkpoint replaces it.
        std::vector<std::uint8_t> resume_state;
        if (ur == job_progress.finished.size())
            resume_state = std::move(job_progress.running);
        checkpoints.resume = resume_state;
        if (checkpoint_every_s > 0.0)
            checkpoints.wanted_now = [&] { return control.checkpoint_wanted(); };
        Result<meters::MeterRunRecord> rec = Error{ErrorCode::internal, "not run", {}};
        if (ur < job_progress.finished.size()) {
            rec = job_progress.finished[ur]; // finished before the checkpoint: not recomputed
        } else {
            rec = meters::run_meter(spec.scene, settings, spec.seed, r, progress, checkpoints);
            if (!rec && !checkpoints.resume.empty() && !rec.error().fields.empty() &&
                rec.error().fields[0].path == "/checkpoint") {
                out.warnings.push_back(
                    "checkpoint of replicate " + std::to_string(r + 1) +
                    " not used, the replicate ran from its start: " + rec.error().message);
                checkpoints.resume = {};
                rec = meters::run_meter(spec.scene, settings, spec.seed, r, progress, checkpoints);
            }
            if (rec && checkpoint_every_s > 0.0) {
                job_progress.finished.push_back(rec.value());
                job_progress.running.clear();
                job_progress.running_simulated_s = 0.0;
                if (r + 1 < spec.replicates)
                    control.checkpoint(meters::encode_job_progress(job_progress),
                                       {r + 1, r + 1, 0.0, 0.0});
            }
        }
        if (!rec)
            return rec.take_error();
        if (r == resumed_replicate && !checkpoints.resume.empty()) {
            bool differs = false;
            thread_note = meters::thread_resume_note(rec.value(), r, written_threads,
                                                     job_progress.threads, differs);
            if (differs)
                out.warnings.push_back(thread_note);
        }
        if (auto ok = fill_output(spec, rec.value(), out.kinematics, r, rep.output); !ok)
            return ok.take_error();
        analytic::flat_metrics(rep.output, rep.metrics);
        dem_metrics(rec.value(), rep.metrics);
        const meters::MeterRunRecord& m = rec.value();
        totals.add(m);
        if (r == 0) {
            out.level_settings = {{"level", std::string(scene::to_string(level)), 0.0},
                                  {"model", std::string(scene::describe(level)), 0.0}};
            out.level_settings.push_back({"overridden_by_job", overridden_names(spec.dem), 0.0});
            if (level == scene::Fidelity::dem_coarse)
                out.level_settings.push_back(
                    {"shear_modulus_scale_rule",
                     coarse_softening(spec, settings.spheres_per_seed).basis +
                         (spec.dem.shear_modulus_scale ? " (overridden by the job)" : ""),
                     0.0});
            for (const auto& [name, text] : m.settings)
                if (!is_count_setting(name))
                    out.level_settings.push_back({name, text, 0.0});
            dem_disclosure(spec, settings, m, out);
        }
        rep.dem = std::move(rec.value());
        rep.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    }
    if (!thread_note.empty())
        out.level_settings.push_back({"resumed_at_other_thread_count", thread_note, 0.0});
    auto add = [&](const char* name, double v) { out.level_settings.push_back({name, "", v}); };
    add("releases_wanted_per_replicate", settings.releases_wanted);
    const meters::MeterRunTotals& t = totals;
    add("seeds_inserted", static_cast<double>(t.seeds_inserted));
    add("seeds_released", static_cast<double>(t.seeds_released));
    add("seeds_removed", static_cast<double>(t.seeds_removed));
    add("simulated_s", t.simulated_s);
    add("steps", static_cast<double>(t.steps));
    add("particle_steps", static_cast<double>(t.particle_steps));
    add("max_particles", static_cast<double>(t.max_particles));
    add("cpu_s", t.cpu_s);
    add("wall_s", t.wall_s);
    add("particle_steps_per_s",
        t.wall_s > 0.0 ? static_cast<double>(t.particle_steps) / t.wall_s : 0.0);
    add("wall_s_per_100_released",
        t.seeds_released > 0 ? 100.0 * t.wall_s / static_cast<double>(t.seeds_released) : 0.0);
    return {};
}

} // namespace

Result<void> run_dem_coarse(const scene::JobSpec& spec, RunControl& control, JobOutput& out) {
    return run_dem(scene::Fidelity::dem_coarse, spec, control, out);
}

Result<void> run_dem_fine(const scene::JobSpec& spec, RunControl& control, JobOutput& out) {
    return run_dem(scene::Fidelity::dem_fine, spec, control, out);
}

} // namespace sowsim::runner::detail

namespace sowsim::runner {

Result<meters::MeterRunSettings> dem_run_settings(const scene::JobSpec& spec) {
    if (spec.fidelity != scene::Fidelity::dem_coarse && spec.fidelity != scene::Fidelity::dem_fine)
        return Error::at(ErrorCode::unsupported, "/fidelity",
                         "level \"" + spec.fidelity_name + "\" runs no DEM");
    auto kin = analytic::derived_kinematics(spec.scene.analytic);
    if (!kin)
        return kin.take_error();
    return detail::settings_for(spec.fidelity, spec, kin.value());
}

} // namespace sowsim::runner
