// Set-up of one DEM replicate: the meter's geometry (plugged pockets for induced misses), the seed
// templates, the maximal scene's fall stage, the simulation; then the run's own state from them.
#include "meter_run_state.hpp"

#include "sowsim/geometry/mesh_generators.hpp"
#include "sowsim/scene/device_parts.hpp"

#include <algorithm>
#include <cmath>
#include <ctime>
#include <numbers>
#include <sstream>

namespace sowsim::meters::detail {
namespace {

constexpr double pi = std::numbers::pi;

// Induced misses (compensation.md: the study blocked cells): plugged pockets, a lid flush on the
// disc over the cell that turns with it, so the pocket cannot fill.
Result<void> plug_blocked_pockets(RunSetup& s, const analytic::CompensationParams& comp) {
    MeterGeometry& geo = s.geo;
    const int n = static_cast<int>(geo.pockets.size());
    for (int p = 0; p < n && static_cast<int>(s.blocked.size()) < comp.induced_misses; ++p) {
        const int d = ((p - comp.block_first_cell) % n + n) % n;
        if (d % std::max(comp.block_every_cells, 1) < comp.block_run_length)
            s.blocked.push_back(p);
    }
    const MeterPart& disc = geo.parts[static_cast<std::size_t>(geo.rotor_part)];
    for (std::int32_t p : s.blocked) {
        const Pocket& pk = geo.pockets[static_cast<std::size_t>(p)];
        const Vec3 radial = Vec3(pk.centre_m.x(), pk.centre_m.y(), 0.0).normalized();
        const Vec3 tangent = geo.rotor.dir.cross(radial);
        const double a = pk.capture_radius_m;
        const Vec3 top(pk.centre_m.x(), pk.centre_m.y(), 2.0 * pk.centre_m.z() + 5e-5);
        auto lid = geometry::make_rect_mesh(top - a * radial - a * tangent, 2.0 * a * radial,
                                            2.0 * a * tangent);
        if (!lid)
            return lid.take_error();
        s.rotor_parts.push_back(geo.parts.size());
        geo.parts.push_back({"plug_" + std::to_string(p),
                             PartRole::rotor,
                             std::move(lid.value()),
                             disc.motion,
                             disc.material,
                             {}});
    }
    return {};
}

} // namespace

double cpu_now_s() {
    timespec ts{};
    clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
    return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

std::string num(double v) {
    std::ostringstream s;
    s.precision(6);
    s << v;
    return s.str();
}

std::uint64_t stream_id(int replicate, Purpose p) {
    return (static_cast<std::uint64_t>(replicate) << 36) ^ (static_cast<std::uint64_t>(p) << 32);
}

Result<void> set_up_run(RunSetup& s, const scene::Scene& scene, const MeterRunSettings& settings,
                        std::uint64_t seed, int replicate) {
    auto geo_r = build_geometry(
        scene, GeometryOptions{.spheres_per_seed = settings.spheres_per_seed,
                               .every_part = settings.scene_extent == scene::SceneExtent::maximal});
    if (!geo_r)
        return geo_r.take_error();
    s.geo = std::move(geo_r.value());
    MeterGeometry& geo = s.geo;
    if (settings.spheres_per_seed == 1 && !geo.one_sphere_refusal.empty())
        return Error{ErrorCode::unsupported, geo.one_sphere_refusal, {}};
    if (geo.pockets.empty() || !geo.outlet.valid() || !geo.seed_source.valid())
        return Error{
            ErrorCode::internal, "meter geometry without pockets, outlet or seed source", {}};
    if (settings.releases_wanted < 1)
        return Error{ErrorCode::invalid_value, "releases_wanted must be >= 1", {}};

    const analytic::CompensationParams& comp = scene.analytic.compensation;
    s.rotor_parts = {static_cast<std::size_t>(geo.rotor_part)};
    if (scene.device == scene::Device::horizontal_disc && comp.induced_misses > 0)
        if (auto ok = plug_blocked_pockets(s, comp); !ok)
            return ok;
    s.self_comp = scene.device == scene::Device::horizontal_disc &&
                  comp.mode == analytic::CompensationMode::self;

    RandomStream trng(seed, stream_id(replicate, Purpose::templates));
    s.sphere_rule = settings.one_sphere_rule.value_or(geo.one_sphere_rule);
    auto seeds_r = detail::make_seed_templates(
        scene::seed_population(scene), settings.spheres_per_seed, settings.seed_size_variants, trng,
        settings.thicken_thin_seeds, settings.max_spheres_per_seed, s.sphere_rule);
    if (!seeds_r)
        return seeds_r.take_error();
    s.seeds = std::move(seeds_r.value());

    // The maximal scene: the full box as the domain, and the belt's landing slab in place of the
    // outlet as the region whose entry is a release (the outlet's walls stay; its box takes no
    // one). The time step then allows for the fall onto the lowest part over the column.
    s.fall_in_dem = settings.scene_extent == scene::SceneExtent::maximal;
    s.outlet_box = geo.outlet;
    s.region_of_interest = geo.domain;
    if (s.fall_in_dem) {
        auto f = plan_fall_stage(geo, scene::release_params(scene).drop_height_m,
                                 s.seeds.largest_bounding_radius_m, "/scene/release/drop_height_m");
        if (!f)
            return f.take_error();
        s.fall = std::move(f.value());
        geo.domain = s.fall.full_box;
    }

    auto built_r = detail::build_run(scene, geo, s.seeds, settings,
                                     s.fall_in_dem ? &s.fall.landing_region : nullptr);
    if (!built_r)
        return built_r.take_error();
    s.built.emplace(std::move(built_r.value()));
    return {};
}

MeterRun::MeterRun(const scene::Scene& scene_in, const MeterRunSettings& settings_in,
                   std::uint64_t seed_in, int replicate_in, RunSetup& setup_in,
                   std::chrono::steady_clock::time_point wall0_in, double cpu0_in)
    : scene(scene_in), settings(settings_in), seed(seed_in), replicate(replicate_in),
      setup(setup_in), geo(setup_in.geo), seeds(setup_in.seeds), b(*setup_in.built),
      sim(setup_in.built->sim), wall0(wall0_in),
      cpu0(cpu0_in), feed{RandomStream(seed_in, stream_id(replicate_in, Purpose::insertion)), {}} {
    rec.dt_s = sim.config().dt_s;
    dt = rec.dt_s;
    damage_n = settings.damage_force_threshold_n > 0.0 ? settings.damage_force_threshold_n
                                                       : scene::default_damage_threshold_n(scene);
    rec.damage_force_threshold_n = damage_n;
    gravity_m_s2 = -sim.config().gravity_m_s2.z();
    rotor_wall = static_cast<std::size_t>(geo.rotor_part);
    obs.outlet = b.outlet;
    tally.max_opening.assign(geo.parts.size(), 0.0);
    start_pocket_clock(*this);
    const double pitch = 2.0 * pi / pockets.npk;
    motor.cell_dt = pockets.omega0 > 0.0 ? pitch / pockets.omega0 : 0.0;

    // The last seeds released still have to fall to the belt in the maximal scene.
    cadence.t_max = settings.max_simulated_s + (setup.fall_in_dem ? setup.fall.fall_time_s : 0.0);
    cadence.series_dt = std::max(settings.series_every_s, dt);
    cadence.next_snapshot_step = settings.snapshot_every_steps > 0 ? 0 : -1;
    cadence.state_key = state_key(*this);
}

} // namespace sowsim::meters::detail
