// One DEM replicate of a meter: build geometry and simulation, then run in chunks. Between chunks:
// releases and escapes (observer events of the chunk), pocket read-outs (a chunk ends at each
// pocket's read-out crossing), top-up insertion to the declared layer, the time series, particle
// frames, progress and cancellation. Random numbers: RandomStream(seed, stream of (replicate,
// purpose)) only.
#include "sowsim/meters/meter_run.hpp"

#include "sowsim/meters/meter_checkpoint.hpp"

#include "run_build.hpp"
#include "run_seeds.hpp"
#include "sowsim/geometry/mesh_generators.hpp"
#include "sowsim/meters/dem_fall.hpp"
#include "sowsim/meters/meter_geometry.hpp"
#include "sowsim/scene/device_parts.hpp"
#include "sowsim/scene/job.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <ctime>
#include <map>
#include <numbers>
#include <sstream>

namespace sowsim::meters {
namespace {

constexpr double pi = std::numbers::pi;

enum class Purpose : std::uint64_t { templates = 11, insertion = 12 };
std::uint64_t stream_id(int replicate, Purpose p) {
    return (static_cast<std::uint64_t>(replicate) << 36) ^ (static_cast<std::uint64_t>(p) << 32);
}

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

// The sizes the run drew (class index: L x W x T in mm, per variant), for a calibration that
// compares an analytic model with this run at the seeds it had rather than at the population.
std::string drawn_sizes_text(const detail::SeedTemplates& seeds) {
    std::ostringstream o;
    o.precision(6);
    for (const detail::SeedVariant& v : seeds.variants)
        o << (o.tellp() > 0 ? "; " : "") << v.class_index << ": " << 1e3 * v.size.length_m << " x "
          << 1e3 * v.size.width_m << " x " << 1e3 * v.size.thickness_m;
    return o.str();
}

class Collector final : public dem::Observer {
public:
    dem::RegionIdx outlet;
    std::vector<dem::BodyRemoved> removed; // this chunk
    dem::Sample last;
    std::vector<dem::WallLoad> walls_mean;
    // Step-weighted wall loads over the sub-runs of one chunk (reset by take_mean()).
    std::vector<dem::WallLoad> acc;
    std::int64_t acc_steps = 0, last_step = 0;
    void on_sample(const dem::Sample& s) override {
        last = s;
        last.walls = {};
        last.walls_mean = {};
        last.particles = nullptr;
        const std::int64_t d = s.step - last_step;
        const double w = static_cast<double>(d);
        last_step = s.step;
        acc_steps += d;
        acc.resize(s.walls_mean.size());
        for (std::size_t i = 0; i < s.walls_mean.size(); ++i) {
            acc[i].torque_nm += w * s.walls_mean[i].torque_nm;
            acc[i].force_n += w * s.walls_mean[i].force_n;
            acc[i].power_w += w * s.walls_mean[i].power_w;
        }
    }
    void take_mean() {
        walls_mean = acc;
        const double inv = acc_steps > 0 ? 1.0 / static_cast<double>(acc_steps) : 0.0;
        for (auto& l : walls_mean) {
            l.torque_nm *= inv;
            l.force_n *= inv;
            l.power_w *= inv;
        }
        acc.assign(acc.size(), dem::WallLoad{});
        acc_steps = 0;
    }
    void on_removed(const dem::BodyRemoved& e) override { removed.push_back(e); }
};

struct Attribution {
    std::int32_t pocket = -1;
    std::int64_t pass = -1;
    std::int64_t reading = -1; // index into the record's readings
};

} // namespace

Result<MeterRunRecord> run_meter(const scene::Scene& scene, const MeterRunSettings& settings,
                                 std::uint64_t seed, int replicate, const MeterProgress& progress,
                                 const MeterCheckpoints& checkpoints) {
    const auto wall0 = std::chrono::steady_clock::now();
    const double cpu0 = cpu_now_s();
    auto geo_r = build_geometry(
        scene, GeometryOptions{.spheres_per_seed = settings.spheres_per_seed,
                               .every_part = settings.scene_extent == scene::SceneExtent::maximal});
    if (!geo_r)
        return geo_r.take_error();
    MeterGeometry& geo = geo_r.value();
    if (settings.spheres_per_seed == 1 && !geo.one_sphere_refusal.empty())
        return Error{ErrorCode::unsupported, geo.one_sphere_refusal, {}};
    if (geo.pockets.empty() || !geo.outlet.valid() || !geo.seed_source.valid())
        return Error{
            ErrorCode::internal, "meter geometry without pockets, outlet or seed source", {}};
    if (settings.releases_wanted < 1)
        return Error{ErrorCode::invalid_value, "releases_wanted must be >= 1", {}};

    // Induced misses (compensation.md: the study blocked cells): plugged pockets, a lid flush on
    // the disc over the cell that turns with it, so the pocket cannot fill.
    const analytic::CompensationParams& comp = scene.analytic.compensation;
    std::vector<std::int32_t> blocked;
    std::vector<std::size_t> rotor_parts{static_cast<std::size_t>(geo.rotor_part)};
    if (scene.device == scene::Device::horizontal_disc && comp.induced_misses > 0) {
        const int n = static_cast<int>(geo.pockets.size());
        for (int p = 0; p < n && static_cast<int>(blocked.size()) < comp.induced_misses; ++p) {
            const int d = ((p - comp.block_first_cell) % n + n) % n;
            if (d % std::max(comp.block_every_cells, 1) < comp.block_run_length)
                blocked.push_back(p);
        }
        const MeterPart& disc = geo.parts[static_cast<std::size_t>(geo.rotor_part)];
        for (std::int32_t p : blocked) {
            const Pocket& pk = geo.pockets[static_cast<std::size_t>(p)];
            const Vec3 radial = Vec3(pk.centre_m.x(), pk.centre_m.y(), 0.0).normalized();
            const Vec3 tangent = geo.rotor.dir.cross(radial);
            const double a = pk.capture_radius_m;
            const Vec3 top(pk.centre_m.x(), pk.centre_m.y(), 2.0 * pk.centre_m.z() + 5e-5);
            auto lid = geometry::make_rect_mesh(top - a * radial - a * tangent, 2.0 * a * radial,
                                                2.0 * a * tangent);
            if (!lid)
                return lid.take_error();
            rotor_parts.push_back(geo.parts.size());
            geo.parts.push_back({"plug_" + std::to_string(p),
                                 PartRole::rotor,
                                 std::move(lid.value()),
                                 disc.motion,
                                 disc.material,
                                 {}});
        }
    }
    const bool self_comp = scene.device == scene::Device::horizontal_disc &&
                           comp.mode == analytic::CompensationMode::self;

    const analytic::SeedPopulation* population = &scene::seed_population(scene);
    const double drop_height_m = scene::release_params(scene).drop_height_m;
    RandomStream trng(seed, stream_id(replicate, Purpose::templates));
    const OneSphereRule sphere_rule = settings.one_sphere_rule.value_or(geo.one_sphere_rule);
    auto seeds_r = detail::make_seed_templates(
        *population, settings.spheres_per_seed, settings.seed_size_variants, trng,
        settings.thicken_thin_seeds, settings.max_spheres_per_seed, sphere_rule);
    if (!seeds_r)
        return seeds_r.take_error();
    const detail::SeedTemplates& seeds = seeds_r.value();

    // The maximal scene: the full box as the domain, and the belt's landing slab in place of the
    // outlet as the region whose entry is a release (the outlet's walls stay; its box takes no
    // one). The time step then allows for the fall onto the lowest part over the column.
    const bool fall_in_dem = settings.scene_extent == scene::SceneExtent::maximal;
    const dem::Box outlet_box = geo.outlet, region_of_interest = geo.domain;
    FallStage fall;
    if (fall_in_dem) {
        auto f = plan_fall_stage(geo, drop_height_m, seeds.largest_bounding_radius_m,
                                 "/scene/release/drop_height_m");
        if (!f)
            return f.take_error();
        fall = std::move(f.value());
        geo.domain = fall.full_box;
    }

    auto built_r = detail::build_run(scene, geo, seeds, settings,
                                     fall_in_dem ? &fall.landing_region : nullptr);
    if (!built_r)
        return built_r.take_error();
    detail::BuiltRun& b = built_r.value();
    dem::Simulation& sim = b.sim;

    MeterRunRecord rec;
    rec.dt_s = sim.config().dt_s;

    const MeterPart& rotor = geo.parts[static_cast<std::size_t>(geo.rotor_part)];
    geometry::RigidMotion rotor_motion = rotor.motion; // replaced when the motor changes omega
    const double omega0 = std::fabs(geo.rotor.omega_rad_s);
    const double sense = geo.rotor.omega_rad_s >= 0.0 ? 1.0 : -1.0;
    const int npk = static_cast<int>(geo.pockets.size());
    // Angle of pocket i past the read-out (unwrapped, in the direction of travel).
    auto past_readout = [&](int i, double t) {
        return sense * (geo.pockets[static_cast<std::size_t>(i)].phase0_rad +
                        rotor_motion.rotation_angle_rad(t) - geo.readout_rad);
    };
    std::vector<std::int64_t> crossings(static_cast<std::size_t>(npk));
    std::vector<std::int64_t> passes(static_cast<std::size_t>(npk), 0);
    for (int i = 0; i < npk; ++i)
        crossings[static_cast<std::size_t>(i)] =
            static_cast<std::int64_t>(std::floor(past_readout(i, 0.0) / (2.0 * pi)));
    // A reading counts once the hopper has settled: its pocket entered the fill zone after
    // settle_s.
    double fill_to_readout = sense * (geo.readout_rad - geo.fill_start_rad);
    fill_to_readout = std::fmod(fill_to_readout + 4.0 * pi, 2.0 * pi);
    const double count_from_s = settings.settle_s + (omega0 > 0.0 ? fill_to_readout / omega0 : 0.0);

    const double damage_n = settings.damage_force_threshold_n > 0.0
                                ? settings.damage_force_threshold_n
                                : scene::default_damage_threshold_n(scene);
    rec.damage_force_threshold_n = damage_n;

    Collector obs;
    obs.outlet = b.outlet;
    RandomStream irng(seed, stream_id(replicate, Purpose::insertion));
    std::map<std::uint32_t, Attribution> attributed;
    std::vector<double> pending_boosts;                     // read-out times of detected misses
    std::vector<double> max_opening(geo.parts.size(), 0.0); // sprung parts, at chunk ends
    std::map<std::uint32_t, double> peaks;
    // Maximal scene: the radius at which each seed touches the belt (a sphere's own; a clump's
    // bounding radius, whatever its orientation at the touch).
    std::map<std::uint32_t, double> touch_radius;
    const double gravity_m_s2 = -sim.config().gravity_m_s2.z();
    std::int64_t counted_releases = 0;
    std::int64_t next_snapshot_step = settings.snapshot_every_steps > 0 ? 0 : -1;
    const double dt = rec.dt_s;
    const double series_dt = std::max(settings.series_every_s, dt);
    double next_series_t = 0.0;
    std::int64_t max_particles = 0;
    const std::size_t rotor_wall = static_cast<std::size_t>(geo.rotor_part);

    auto seeds_in = [&](const dem::Box& box) {
        int n = 0;
        for (dem::BodyId id : sim.body_ids())
            if (box.contains(sim.position(id)))
                ++n;
        return n;
    };
    auto top_up = [&]() -> Result<void> {
        const int have = seeds_in(geo.seed_region);
        int want = geo.seeds_to_keep - have;
        if (want <= 0)
            return {};
        std::vector<std::pair<Vec3, double>> occupied;
        for (dem::BodyId id : sim.body_ids()) {
            const Vec3 p = sim.position(id);
            const double r = sim.radius(id);
            dem::Box grown{
                geo.seed_source.min - Vec3::Constant(r + seeds.largest_bounding_radius_m),
                geo.seed_source.max + Vec3::Constant(r + seeds.largest_bounding_radius_m)};
            if (grown.contains(p))
                occupied.push_back({p, r});
        }
        for (int attempts = 0; want > 0 && attempts < 20 * want; ++attempts) {
            const int v = seeds.pick(irng);
            const auto& var = seeds.variants[static_cast<std::size_t>(v)];
            const double r = var.clump.bounding_radius_m();
            Vec3 p;
            for (int k = 0; k < 3; ++k)
                p[k] = irng.uniform(geo.seed_source.min[k] + r, geo.seed_source.max[k] - r);
            bool free = true;
            for (const auto& [q, rq] : occupied)
                if ((p - q).squaredNorm() < (r + rq) * (r + rq)) {
                    free = false;
                    break;
                }
            // Orientation uniform on SO(3) (Shoemake 1992).
            const double u1 = irng.uniform(), u2 = irng.uniform(), u3 = irng.uniform();
            if (!free)
                continue;
            const dem::Quat q(
                std::sqrt(u1) * std::cos(2 * pi * u3), std::sqrt(1 - u1) * std::sin(2 * pi * u2),
                std::sqrt(1 - u1) * std::cos(2 * pi * u2), std::sqrt(u1) * std::sin(2 * pi * u3));
            Result<dem::BodyId> id = dem::BodyId{};
            if (var.plain_sphere && !b.class_materials.empty()) {
                dem::SphereSpec spec;
                spec.radius_m = var.sphere_radius_m;
                spec.material = b.class_materials[static_cast<std::size_t>(var.class_index)];
                spec.position_m = p;
                id = sim.add_sphere(spec);
            } else {
                dem::ClumpSpec spec;
                spec.clump = b.templates[static_cast<std::size_t>(v)];
                spec.material = b.seed_material;
                spec.position_m = p;
                spec.orientation = q.normalized();
                id = sim.add_clump(spec);
            }
            if (!id)
                return id.take_error();
            if (fall_in_dem)
                touch_radius[id.value().value] = var.plain_sphere ? var.sphere_radius_m : r;
            occupied.push_back({p, r});
            ++rec.seeds_inserted;
            --want;
        }
        return {};
    };
    auto handle_removed = [&]() {
        for (const dem::BodyRemoved& e : obs.removed) {
            SeedEvent ev;
            ev.kind = e.region == b.outlet ? SeedEventKind::released : SeedEventKind::removed;
            ev.time_s = e.time_s;
            ev.body = e.id.value;
            ev.position_m = e.position_m;
            ev.velocity_m_s = e.velocity_m_s;
            if (fall_in_dem && ev.kind == SeedEventKind::released) {
                const auto r = touch_radius.find(e.id.value);
                const BeltTouch t = touch_belt(
                    e.time_s, e.position_m, e.velocity_m_s,
                    r != touch_radius.end() ? r->second : seeds.largest_bounding_radius_m,
                    fall.belt_z_m, gravity_m_s2);
                ev.time_s = t.time_s;
                ev.position_m = t.position_m;
                ev.velocity_m_s = t.velocity_m_s;
            }
            if (fall_in_dem)
                touch_radius.erase(e.id.value);
            auto it = attributed.find(e.id.value);
            if (it != attributed.end()) {
                ev.pocket = it->second.pocket;
                ev.pocket_pass = it->second.pass;
            }
            peaks[e.id.value] = std::max(peaks[e.id.value], e.peak_contact_force_n);
            if (ev.kind == SeedEventKind::released) {
                ++rec.seeds_released;
                const bool counted =
                    it != attributed.end()
                        ? rec.readings[static_cast<std::size_t>(it->second.reading)].time_s >=
                              count_from_s
                        : e.time_s >= count_from_s + 2.0 * pi / std::max(omega0, 1e-9) / npk;
                if (counted)
                    ++counted_releases;
                ev.counted = counted;
            } else {
                ++rec.seeds_removed;
            }
            rec.events.push_back(ev);
        }
        obs.removed.clear();
    };
    // Self-compensation (compensation.md): the sensor reads the cell sensor_position_pitches
    // before the outlet (the read-out: 2 pitches, cell 3); an empty cell after a filled one
    // commands n_b = 2 n once the seed of the cell before has dropped (one pitch later), for
    // one interval, then n; the shaft follows after the latency at the motor's acceleration
    // limit (PiecewiseLinearProfile::rate_limited), driving the disc inside the simulation.
    std::vector<geometry::ProfilePoint> commands;
    const double pitch = 2.0 * pi / npk;
    const double cell_dt = omega0 > 0.0 ? pitch / omega0 : 0.0;
    // The disc's motion from every command so far (a resumed run rebuilds it the same way).
    auto drive_motor = [&]() -> Result<void> {
        const analytic::SelfCompensationParams& sp = comp.self;
        auto prof = geometry::PiecewiseLinearProfile::rate_limited(sense * omega0, commands,
                                                                   sp.motor_acceleration_rad_s2);
        if (!prof)
            return prof.take_error();
        auto motion = geometry::RigidMotion::create(
            geometry::RotationSpec{geo.rotor.point_m, geo.rotor.dir, prof.value()}, std::nullopt);
        if (!motion)
            return motion.take_error();
        for (std::size_t w : rotor_parts)
            if (auto ok = sim.set_wall_motion(b.walls[w], motion.value()); !ok)
                return ok.take_error();
        rotor_motion = motion.value();
        rec.motor_profile.clear();
        for (const auto& v : prof.value().points())
            rec.motor_profile.push_back({v.t_s, std::fabs(v.value) * 60.0 / (2.0 * pi)});
        return {};
    };
    auto boost = [&](double t_read) -> Result<void> {
        const analytic::SelfCompensationParams& sp = comp.self;
        const double t_cmd = t_read + cell_dt; // the seed of the cell before has dropped
        commands.push_back({t_cmd + sp.response_latency_s, sense * 2.0 * omega0});
        commands.push_back({t_cmd + cell_dt + sp.response_latency_s, sense * omega0});
        return drive_motor();
    };
    auto read_pockets = [&](double t) {
        for (int i = 0; i < npk; ++i) {
            const auto c = static_cast<std::int64_t>(std::floor(past_readout(i, t) / (2.0 * pi)));
            if (c <= crossings[static_cast<std::size_t>(i)])
                continue;
            crossings[static_cast<std::size_t>(i)] = c;
            const Pocket& pk = geo.pockets[static_cast<std::size_t>(i)];
            const geometry::Pose pose =
                pk.part == geo.rotor_part
                    ? rotor_motion.pose(t)
                    : geo.parts[static_cast<std::size_t>(pk.part)].motion.pose(t);
            const Vec3 centre = pose.apply(pk.centre_m);
            PocketReading rd;
            rd.time_s = t;
            rd.pocket = i;
            rd.pass = passes[static_cast<std::size_t>(i)]++;
            const double r2 = pk.capture_radius_m * pk.capture_radius_m;
            for (dem::BodyId id : sim.body_ids())
                if ((sim.position(id) - centre).squaredNorm() <= r2 &&
                    sim.position(id).z() - centre.z() < pk.max_height_m) {
                    ++rd.seeds;
                    attributed[id.value] = {i, rd.pass,
                                            static_cast<std::int64_t>(rec.readings.size())};
                }
            rd.counted = t >= count_from_s;
            rec.readings.push_back(rd);
            const bool is_blocked = std::find(blocked.begin(), blocked.end(), i) != blocked.end();
            if (self_comp && rd.counted && rd.seeds == 0 && rec.readings.size() >= 2 &&
                rec.readings[rec.readings.size() - 2].seeds > 0) {
                analytic::CompensationEvent ev;
                ev.cell_index = static_cast<std::int32_t>(rec.readings.size() - 1);
                ev.blocked = is_blocked;
                ev.detected = true;
                ev.detected_time_s = t;
                ev.reseed_attempted = true;
                ev.boost_cells = 1;
                rec.compensation_events.push_back(ev);
                pending_boosts.push_back(t);
            }
        }
    };
    auto next_readout_time = [&](double t) {
        double best = 1e300;
        const double w =
            std::max(std::fabs(rotor_motion.angular_velocity(t).dot(geo.rotor.dir)), 1e-9);
        for (int i = 0; i < npk; ++i) {
            const double ahead =
                static_cast<double>(crossings[static_cast<std::size_t>(i)] + 1) * 2.0 * pi -
                past_readout(i, t);
            best = std::min(best, t + std::max(ahead, 0.0) / w);
        }
        return best;
    };
    auto sample_series = [&](double t) {
        SeriesSample s;
        s.time_s = t;
        s.seeds_in_box = seeds_in(geo.seed_region);
        s.seeds_total = static_cast<std::int32_t>(sim.body_count());
        if (rotor_wall < obs.walls_mean.size()) {
            const dem::WallLoad& l = obs.walls_mean[rotor_wall];
            // The load is what the seeds exert on the disc: the drive supplies its opposite.
            s.shaft_torque_nm = -l.torque_nm.dot(geo.rotor.dir);
            s.shaft_power_w = l.power_w;
        }
        s.kinetic_energy_j = obs.last.energies.kinetic_j();
        s.rotor_omega_rad_s = rotor_motion.angular_velocity(t).dot(geo.rotor.dir);
        rec.series.push_back(s);
    };
    auto take_frame = [&](double t) {
        const dem::ParticleSnapshot snap = sim.snapshot();
        ParticleFrame f;
        f.time_s = t;
        f.body = snap.id;
        f.clump_template = snap.clump_template;
        f.x = snap.x;
        f.y = snap.y;
        f.z = snap.z;
        f.qw = snap.qw;
        f.qx = snap.qx;
        f.qy = snap.qy;
        f.qz = snap.qz;
        f.vx = snap.vx;
        f.vy = snap.vy;
        f.vz = snap.vz;
        f.radius_m = snap.radius_m;
        for (std::size_t w = 0; w < geo.parts.size(); ++w) {
            const geometry::Pose p = sim.wall_pose(b.walls[w]);
            f.parts.push_back({geo.parts[w].name, p.translation, p.rotation});
        }
        rec.frames.push_back(std::move(f));
    };

    // The last seeds released still have to fall to the belt in the maximal scene.
    const double t_max = settings.max_simulated_s + (fall_in_dem ? fall.fall_time_s : 0.0);
    std::string stage = "filling";
    dem::TimeStepReport ts;
    // Checkpoints: at the first chunk boundary at or after each multiple of every_s.
    const double cp_every = checkpoints.every_s > 0.0 ? std::max(checkpoints.every_s, dt) : 0.0;
    double next_checkpoint_t = cp_every;
    double cpu_before_s = 0.0, wall_before_s = 0.0; // spent before the checkpoint resumed from
    // The run's identity in its state: a state of another replicate, seed or level is refused.
    const std::string state_key =
        std::to_string(seed) + "/" + std::to_string(replicate) + "/" + num(dt) + "/" +
        std::to_string(npk) + "/" + std::to_string(geo.parts.size()) + "/" +
        std::to_string(settings.spheres_per_seed) + "/" + num(settings.shear_modulus_scale) + "/" +
        std::to_string(settings.releases_wanted) + "/" + num(settings.max_simulated_s) + "/" +
        num(settings.settle_s) + "/" + std::to_string(settings.snapshot_every_steps) + "/" +
        num(settings.series_every_s) + "/" + scene::to_string(settings.scene_extent);
    constexpr std::string_view kStateMagic = "SOWDEMMT";
    constexpr std::uint32_t kStateVersion = 2; // 2: touch radii of the maximal scene
    auto save_state = [&]() -> Result<std::vector<std::uint8_t>> {
        auto engine = sim.export_state();
        if (!engine)
            return engine.take_error();
        dem::ByteWriter w;
        w.put_string(state_key);
        w.put_bytes(*engine);
        encode_record(w, rec);
        w.put_vec(crossings);
        w.put_vec(passes);
        w.put<std::uint64_t>(attributed.size());
        for (const auto& [id, a] : attributed) {
            w.put(id);
            w.put(a.pocket);
            w.put(a.pass);
            w.put(a.reading);
        }
        w.put_vec(max_opening);
        dem::put_map(w, peaks);
        dem::put_map(w, touch_radius);
        w.put(counted_releases);
        w.put(next_snapshot_step);
        w.put(next_series_t);
        w.put(max_particles);
        w.put_string(stage);
        w.put_vec(commands);
        w.put(irng.counter());
        w.put(obs.last_step);
        w.put(ts.hertz_contact_time_s);
        w.put(ts.steps_per_contact);
        w.put(ts.impact_speed_m_s);
        w.put(cpu_before_s + (cpu_now_s() - cpu0));
        w.put(wall_before_s +
              std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count());
        w.put(next_checkpoint_t);
        const auto payload = w.take();
        return dem::frame(kStateMagic, kStateVersion, payload);
    };
    auto restore_state = [&](std::span<const std::uint8_t> bytes) -> Result<void> {
        auto payload = dem::unframe(bytes, kStateMagic, kStateVersion, "DEM replicate checkpoint");
        if (!payload)
            return payload.take_error();
        auto refuse = [](const std::string& why) {
            return Error::at(ErrorCode::invalid_value, "/checkpoint",
                             "DEM replicate checkpoint refused: " + why);
        };
        dem::ByteReader r(*payload);
        std::string key;
        r.get_string(key, "run key");
        if (r.ok() && key != state_key)
            return refuse("written for run '" + key + "', this run is '" + state_key + "'");
        std::vector<std::uint8_t> engine;
        r.get_bytes(engine, "engine state");
        decode_record(r, rec);
        r.get_vec(crossings, "pocket crossings");
        r.get_vec(passes, "pocket passes");
        std::uint64_t n = 0;
        r.get_count(n, 4 + 4 + 2 * 8, "attributions"); // body, pocket, pass, reading
        for (std::uint64_t k = 0; k < n && r.ok(); ++k) {
            std::uint32_t id = 0;
            Attribution a;
            r.get(id, "attribution body");
            r.get(a.pocket, "attribution pocket");
            r.get(a.pass, "attribution pass");
            r.get(a.reading, "attribution reading");
            attributed[id] = a;
        }
        r.get_vec(max_opening, "spring openings");
        dem::get_map(r, peaks, "peak forces");
        dem::get_map(r, touch_radius, "touch radii");
        r.get(counted_releases, "counted releases");
        r.get(next_snapshot_step, "next snapshot");
        r.get(next_series_t, "next series sample");
        r.get(max_particles, "max particles");
        r.get_string(stage, "stage");
        r.get_vec(commands, "motor commands");
        std::uint64_t draws = 0;
        r.get(draws, "insertion stream position");
        r.get(obs.last_step, "last sample step");
        r.get(ts.hertz_contact_time_s, "contact time");
        r.get(ts.steps_per_contact, "steps per contact");
        r.get(ts.impact_speed_m_s, "impact speed");
        r.get(cpu_before_s, "cpu seconds");
        r.get(wall_before_s, "wall seconds");
        r.get(next_checkpoint_t, "next checkpoint");
        if (!r.ok())
            return refuse(r.error());
        if (!r.at_end())
            return refuse(std::to_string(r.remaining()) + " bytes left over");
        if (crossings.size() != static_cast<std::size_t>(npk) ||
            passes.size() != static_cast<std::size_t>(npk) ||
            max_opening.size() != geo.parts.size())
            return refuse("pocket or part counts differ from this meter's");
        for (const auto& [id, a] : attributed)
            if (a.reading < 0 || static_cast<std::size_t>(a.reading) >= rec.readings.size())
                return refuse("an attribution names reading " + std::to_string(a.reading));
        if (auto ok = sim.import_state(engine); !ok)
            return ok;
        // The insertion stream is counter-based: its position is the number of draws made.
        while (irng.counter() < draws)
            (void)irng.next_u64();
        if (!commands.empty())
            if (auto ok = drive_motor(); !ok)
                return ok;
        ts.rayleigh_time_s = rec.rayleigh_time_s;
        return {};
    };
    if (!checkpoints.resume.empty()) {
        if (auto ok = restore_state(checkpoints.resume); !ok)
            return ok.take_error();
    } else {
        if (auto ok = top_up(); !ok)
            return ok.take_error();
        // The check needs the seeds in place (smallest sphere, pairs in use).
        ts = sim.time_step_report();
        rec.rayleigh_time_s = ts.rayleigh_time_s;
        if (!settings.force_time_step)
            if (auto ok = sim.check_time_step(); !ok)
                return ok.take_error();
    }
    for (;;) {
        const double t = sim.time_s();
        if (counted_releases >= settings.releases_wanted || t >= t_max - 0.5 * dt)
            break;
        double t_stop = std::min({t + series_dt, next_readout_time(t), t_max});
        std::int64_t steps = std::max<std::int64_t>(
            1, static_cast<std::int64_t>(std::ceil((t_stop - t) / dt - 1e-9)));
        // The chunk (what happens between chunks) depends on simulated time only, so a replicate
        // repeats bit-identically; within it, sub-runs of 400 steps keep progress and cancel
        // responsive (well under a second for a few hundred seeds).
        Result<void> ran;
        const std::int64_t step_at_chunk = sim.step();
        for (std::int64_t done = 0; done < steps && ran;) {
            // A fixed step count: where run() is split must not depend on the machine (a run()
            // call may rebuild the neighbour lists, which changes the summation order).
            const std::int64_t sub = std::min<std::int64_t>(steps - done, 400);
            ran = sim.run(sub, &obs);
            done += sub;
            if (ran && done < steps && progress &&
                !progress(std::clamp(std::max(static_cast<double>(counted_releases) /
                                                  static_cast<double>(settings.releases_wanted),
                                              sim.time_s() / t_max),
                                     0.0, 1.0),
                          stage))
                return Error{ErrorCode::cancelled,
                             "cancelled at t = " + num(sim.time_s()) + " s of DEM replicate " +
                                 std::to_string(replicate + 1),
                             {}};
        }
        obs.take_mean();
        for (std::size_t w = 0; w < geo.parts.size(); ++w)
            if (geo.parts[w].spring)
                max_opening[w] = std::max(max_opening[w], sim.wall_opening_m(b.walls[w]));
        if (!ran) {
            if (ran.error().code == ErrorCode::simulation_diverged) {
                // Where it happened, from the engine's record of the trip (body, and the part
                // or body it overlapped).
                const dem::GuardTrip trip = sim.last_guard_trip();
                const dem::BodyId jammed =
                    trip.kind == dem::GuardKind::overlap ? trip.body : dem::BodyId{};
                std::string where;
                if (trip.body.valid() && sim.alive(trip.body)) {
                    std::ostringstream o;
                    o.precision(4);
                    const Vec3 p = sim.position(trip.body);
                    o << "; guard " << dem::to_string(trip.kind) << " on body " << trip.body.value
                      << " at (" << p.x() << ", " << p.y() << ", " << p.z() << ") m";
                    if (trip.kind == dem::GuardKind::overlap) {
                        std::string against = "body " + std::to_string(trip.other.value);
                        for (std::size_t w = 0; trip.wall.valid() && w < b.walls.size(); ++w)
                            if (b.walls[w] == trip.wall)
                                against = "part " + geo.parts[w].name;
                        o << " against " << against << ", overlap " << trip.value
                          << " of its radius";
                    }
                    where = o.str();
                }
                // A jam, not a blow-up: the seed is squeezed past the overlap limit no faster than
                // the highest impact speed the time step was sized for, i.e. slowly, between a
                // driven part and the housing or the seeds behind it. A rigid wall gives without
                // limit where a real meter crushes the seed (or stalls); the run takes the seed
                // out as crushed, a damage event, and goes on. Many crushed seeds mean the
                // geometry jams this seed representation: that fails the run with the count.
                const double crush_speed_m_s = sim.time_step_report().impact_speed_m_s;
                const std::int64_t crush_limit = std::max<std::int64_t>(3, rec.seeds_inserted / 20);
                if (jammed.valid() && sim.alive(jammed) &&
                    sim.velocity(jammed).norm() <= crush_speed_m_s &&
                    rec.seeds_crushed < crush_limit) {
                    SeedEvent ev;
                    ev.kind = SeedEventKind::crushed;
                    ev.time_s = sim.time_s();
                    ev.body = jammed.value;
                    ev.position_m = sim.position(jammed);
                    ev.velocity_m_s = sim.velocity(jammed);
                    if (auto it = attributed.find(jammed.value); it != attributed.end()) {
                        ev.pocket = it->second.pocket;
                        ev.pocket_pass = it->second.pass;
                    }
                    peaks[jammed.value] =
                        std::max(peaks[jammed.value], sim.peak_contact_force_n(jammed));
                    rec.events.push_back(ev);
                    sim.remove_body(jammed);
                    ++rec.seeds_removed;
                    ++rec.seeds_crushed;
                    steps = sim.step() - step_at_chunk; // the chunk ends at the trip
                    ran = {};
                } else {
                    return Error{ErrorCode::simulation_diverged,
                                 "DEM replicate " + std::to_string(replicate + 1) + " at t = " +
                                     num(sim.time_s()) + " s: " + ran.error().message + where +
                                     (rec.seeds_crushed >= crush_limit
                                          ? "; " + std::to_string(rec.seeds_crushed) +
                                                " seeds were already crushed (limit " +
                                                std::to_string(crush_limit) +
                                                "): the parts jam this seed representation"
                                          : std::string()),
                                 ran.error().fields};
                }
            }
            if (!ran)
                return ran.take_error();
        }
        rec.steps += steps;
        rec.particle_steps += steps * static_cast<std::int64_t>(sim.body_count());
        max_particles =
            std::max<std::int64_t>(max_particles, static_cast<std::int64_t>(sim.body_count()));
        const double tn = sim.time_s();
        handle_removed();
        read_pockets(tn);
        for (double t_read : pending_boosts)
            if (auto ok = boost(t_read); !ok)
                return ok.take_error();
        pending_boosts.clear();
        if (tn >= next_series_t - 0.5 * dt) {
            sample_series(tn);
            next_series_t += series_dt;
        }
        if (next_snapshot_step >= 0 && sim.step() >= next_snapshot_step) {
            take_frame(tn);
            next_snapshot_step = sim.step() + settings.snapshot_every_steps;
        }
        if (auto ok = top_up(); !ok)
            return ok.take_error();
        if (tn >= count_from_s)
            stage = "releasing";
        if (progress) {
            const double f = std::max(static_cast<double>(counted_releases) /
                                          static_cast<double>(settings.releases_wanted),
                                      tn / t_max);
            if (!progress(std::clamp(f, 0.0, 1.0), stage))
                return Error{ErrorCode::cancelled,
                             "cancelled at t = " + num(tn) + " s of DEM replicate " +
                                 std::to_string(replicate + 1),
                             {}};
        }
        const bool scheduled = cp_every > 0.0 && tn >= next_checkpoint_t - 0.5 * dt;
        if (scheduled)
            while (next_checkpoint_t <= tn + 0.5 * dt)
                next_checkpoint_t += cp_every;
        if (scheduled || (checkpoints.wanted_now && checkpoints.wanted_now())) {
            if (checkpoints.sink) {
                const auto save0 = std::chrono::steady_clock::now();
                auto state = save_state();
                if (!state)
                    return state.take_error();
                checkpoints.sink(
                    std::move(*state), tn,
                    std::chrono::duration<double>(std::chrono::steady_clock::now() - save0)
                        .count());
            }
        }
    }

    for (dem::BodyId id : sim.body_ids())
        peaks[id.value] = std::max(peaks[id.value], sim.peak_contact_force_n(id));
    for (const auto& [id, f] : peaks) {
        rec.peaks.push_back({id, f});
        if (f > damage_n)
            ++rec.seeds_over_damage_threshold;
    }
    rec.seeds_in_box_at_end = static_cast<std::int64_t>(sim.body_count());
    rec.simulated_s = sim.time_s();
    rec.max_particles = max_particles;
    rec.compensation_enabled = self_comp;
    rec.blocked_pockets = blocked;
    if (self_comp && rec.motor_profile.empty())
        rec.motor_profile.push_back({0.0, omega0 * 60.0 / (2.0 * pi)});
    rec.drop_point_m = geo.drop_point_m;
    rec.travel_dir = geo.travel_dir;
    rec.fall_in_dem = fall_in_dem;
    rec.belt_z_m = fall.belt_z_m;
    rec.counted_from_s = count_from_s;
    rec.seeds_released_counted = counted_releases;
    if (rec.seeds_inserted != rec.seeds_in_box_at_end + rec.seeds_released + rec.seeds_removed)
        return Error{ErrorCode::internal,
                     "seed count not conserved: inserted " + std::to_string(rec.seeds_inserted) +
                         " != in box " + std::to_string(rec.seeds_in_box_at_end) + " + released " +
                         std::to_string(rec.seeds_released) + " + removed " +
                         std::to_string(rec.seeds_removed),
                     {}};

    auto& s = rec.settings;
    s.push_back({"shear_modulus_scale", num(settings.shear_modulus_scale)});
    s.insert(s.end(), b.settings.begin(), b.settings.end());
    s.push_back({"dt_s", num(rec.dt_s)});
    s.push_back({"rayleigh_time_s", num(rec.rayleigh_time_s)});
    s.push_back({"dt_fraction_of_rayleigh", num(rec.dt_s / rec.rayleigh_time_s)});
    s.push_back({"hertz_contact_time_s", num(ts.hertz_contact_time_s)});
    s.push_back({"steps_per_contact", num(ts.steps_per_contact)});
    s.push_back({"time_step_forced", settings.force_time_step ? "true" : "false"});
    s.push_back({"spheres_per_seed",
                 settings.spheres_per_seed == 1
                     ? "1 (" + describe(sphere_rule) + ")"
                     : std::to_string(seeds.min_spheres) + ".." +
                           std::to_string(seeds.max_spheres) + " over the size variants (from " +
                           std::to_string(settings.spheres_per_seed) + ", up to " +
                           std::to_string(
                               std::max(settings.spheres_per_seed, settings.max_spheres_per_seed)) +
                           " where the drawn shape needs more)"});
    s.push_back({"seed_size_variants_per_class", std::to_string(settings.seed_size_variants)});
    s.push_back({"seed_size_variants_mm", drawn_sizes_text(seeds)});
    s.push_back({"smallest_sphere_radius_m", num(seeds.smallest_sphere_m)});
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
    auto box = [](const dem::Box& x) {
        std::ostringstream o;
        o.precision(6);
        o << "[" << x.min.x() << ", " << x.min.y() << ", " << x.min.z() << "] .. [" << x.max.x()
          << ", " << x.max.y() << ", " << x.max.z() << "] m";
        return o.str();
    };
    if (fall_in_dem) {
        s.push_back({"scene_extent",
                     "maximal: the full box round every part built, and the fall to the belt in "
                     "DEM; the parts in parts_left_out stay out at every extent (no seed touches "
                     "them, or their effect is modelled as stated there); seeds are still kept "
                     "at the declared layer by insertion (a hopper emptied over the run would "
                     "change the layer the question names)"});
        s.push_back({"fall_stage", fall.description});
        s.push_back({"region_of_interest",
                     box(geo.domain) + " (the full box; the minimal scene's region " +
                         box(region_of_interest) + "; seeds leaving the full box are removed)"});
        s.push_back({"landing_region", box(fall.landing_region) +
                                           " (over the belt plane: a release is "
                                           "the first touch of the belt)"});
    } else {
        s.push_back({"scene_extent",
                     "minimal: the parts the question needs, seeds removed past the region of "
                     "interest, a release taken at the outlet and flown to the belt in closed "
                     "form by the runner"});
        s.push_back({"region_of_interest", box(geo.domain) + " (seeds leaving it are removed)"});
    }
    s.push_back({"seed_region", box(geo.seed_region)});
    s.push_back({"seeds_to_keep", std::to_string(geo.seeds_to_keep)});
    s.push_back({"outlet_region", box(outlet_box)});
    s.push_back({"settle_s", num(settings.settle_s)});
    s.push_back({"counted_from_s", num(count_from_s)});
    s.push_back({"seeds_inserted", std::to_string(rec.seeds_inserted)});
    s.push_back({"seeds_released", std::to_string(rec.seeds_released)});
    s.push_back({"seeds_released_counted", std::to_string(counted_releases)});
    s.push_back({"seeds_removed", std::to_string(rec.seeds_removed)});
    s.push_back({"seeds_crushed",
                 std::to_string(rec.seeds_crushed) +
                     " (squeezed past the overlap guard between a driven part and the housing or "
                     "other seeds at no more than the time step's impact speed; taken out as "
                     "crushed, counted in seeds_removed and as damage)"});
    s.push_back({"seeds_in_box_at_end", std::to_string(rec.seeds_in_box_at_end)});
    s.push_back({"damage_force_threshold_n", num(damage_n)});
    for (std::size_t w = 0; w < geo.parts.size(); ++w)
        if (geo.parts[w].spring)
            s.push_back({"max_opening_mm_" + geo.parts[w].name, num(1e3 * max_opening[w])});
    if (!blocked.empty()) {
        std::string list;
        for (auto p : blocked)
            list += (list.empty() ? "" : ", ") + std::to_string(p);
        s.push_back({"blocked_pockets", list + " (plugged: induced misses every turn)"});
    }
    if (self_comp)
        s.push_back({"compensation",
                     "self: DEM miss sensor at the read-out (2 pitches before the outlet), motor "
                     "n_b = 2 n for one interval after the latency, rate-limited at the motor "
                     "acceleration, driving the disc in the simulation; two empty cells in a row "
                     "are two boosts; 'before' indices are not simulated at DEM levels"});
    else if (scene.analytic.compensation.mode != analytic::CompensationMode::none)
        s.push_back({"compensation", "not modelled at the DEM level for this mode/device"});
    std::vector<std::string> assumptions = b.assumptions;
    if (seeds.thickened > 0)
        assumptions.push_back(
            std::to_string(seeds.thickened) + " of " + std::to_string(seeds.variants.size()) +
            " seed size variants were drawn thinner than " +
            std::to_string(std::max(settings.spheres_per_seed, settings.max_spheres_per_seed)) +
            " spheres can fill and were fitted at the thinnest thickness that count fills (up to " +
            num(1e3 * seeds.largest_thickening_m) + " mm thicker; length, width and mass kept)");
    for (std::size_t c = 0; c < seeds.class_names.size(); ++c)
        assumptions.push_back(
            "seed density " + num(seeds.class_implied_density_kg_m3[c]) + " kg/m3 (" +
            seeds.class_names[c] +
            "): implied by the published 1000-seed mass over the class shape's volume at its "
            "mean size, not a measured density; the mass is kept, so the density is what it "
            "takes");
    if (settings.damage_force_threshold_n <= 0.0)
        assumptions.push_back("damage threshold " + num(damage_n) +
                              " N is not published for this seed: a placeholder (peak forces "
                              "also scale with the softened stiffness)");
    assumptions.push_back("contact model Hertz-Mindlin no slip with EDEM standard rolling "
                          "friction (cdt); walls keep their table stiffness");
    for (std::size_t i = 0; i < assumptions.size(); ++i)
        s.push_back({"assumption_" + std::to_string(i + 1), assumptions[i]});

    const dem::Timings& tm = sim.timings();
    {
        std::ostringstream o;
        o.precision(3);
        o << "binning " << tm.binning_s << ", neighbours " << tm.neighbour_s << ", pairs "
          << tm.pair_force_s << ", walls " << tm.wall_force_s << ", integration "
          << tm.integration_s << ", other " << tm.other_s << ", total " << tm.total_s << " s; "
          << tm.rebuilds << " rebuilds";
        s.push_back({"engine_timings", o.str()});
    }
    s.push_back({"guards", "energy balance (every " +
                               std::to_string(sim.config().guards.energy_check_every) +
                               " steps), non-finite, overlap and escape guards on"});
    rec.cpu_s = cpu_before_s + (cpu_now_s() - cpu0);
    rec.wall_s = wall_before_s +
                 std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
    s.push_back({"simulated_s", num(rec.simulated_s)});
    s.push_back({"steps", std::to_string(rec.steps)});
    s.push_back({"max_particles", std::to_string(rec.max_particles)});
    s.push_back({"particle_steps", std::to_string(rec.particle_steps)});
    s.push_back({"cpu_s", num(rec.cpu_s)});
    s.push_back({"wall_s", num(rec.wall_s)});
    return rec;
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
