// Diagnostics of the DEM meter levels (not tests: nothing is asserted; they print what a run did
// so a fill or clearing problem can be traced to the seeds that caused it).
//   sowsim_probe_meters readings DEVICE LEVEL SPACINGS [SEED [DEM [SCENE]]]
//       one replicate of the device's example scene (as sowsim_bench_meters runs it), SCENE a
//       JSON merge patch onto its "scene" block: the level settings, every pocket read-out and
//       every seed event, then the indices.
//   sowsim_probe_meters disc-frames LEVEL SPACINGS SIM_S EVERY [SEED [DEM [SCENE]]]
//       the disc example scene with particle frames every EVERY steps: per frame the cutoff's
//       lift, the seeds sitting in cells (centre below the disc top) in the fill zone, between
//       the fill zone's end and the read-out, and after it, the seeds within one seed size of
//       the cutoff plate and the seeds in the hopper, then the read-outs and events.
//   sowsim_probe_meters disc-cells LEVEL SPACINGS SIM_S EVERY [SEED [DEM [SCENE]]]
//       the disc example scene, each cell's pass from the fill zone's start to the read-out as
//       one letter per frame ('.' nothing, f / e / n a seed on the mouth lying flat, on edge or
//       on end, F / E / N one in the cell, 2 two), with the read-out it ended in; per frame the
//       hopper's bottom layer (how its seeds lie, their slip against the disc). CELL_DETAIL=1
//       adds each seed's place and lie per frame.
//   sowsim_probe_meters pickup-clamps [G_SCALE [SIM_S [EVERY [WATCH]]]]
//       the default pickup-finger scene: every clamp in the window round the fill and clearing
//       zones, per particle frame, with the tubers near its splint in the splint's frame.
//       G_SCALE "rule" runs the level's own softening rule (the DEM job tests' job; the frames'
//       chunking lets the run drift from the test's after about 1.6 s, seed 7).
//   sowsim_probe_meters pickup-indices [G_SCALE [SPACINGS [SEED]]]
//       the default pickup-finger job's read-outs and indices at a chosen softening and seed.
//   sowsim_probe_meters pickup-jam JOB.json SIM_S EVERY [BODY...]
//       a pickup-finger job document run to SIM_S with particle frames every EVERY steps: its
//       crushed seeds, and per frame each watched body's disc angle, radius, distance off the
//       disc face and speed, with every splint and tuber it touches (in the splint's frame),
//       then the run's settings. SOWSIM_PROBE_SERIES_S=S chunks the run (and takes the frames)
//       every S simulated seconds instead of 0.01 (another summation order: another trajectory).
//   sowsim_probe_meters softening JOB.json SPHERES
//       the dem_coarse seed G scale the job document (or a trade study's base) gets at SPHERES.
//   sowsim_probe_meters tuber-pair [SPHERES [DT [G_SCALE [V [TRIALS [E]]]]]]
//       two whole-tuber clumps (potato G 2 MPa x G_SCALE) struck together in free space at V,
//       random sizes, orientations, offsets and spins, at the fixed step DT: the trials in which
//       a tuber ends faster than 1.5 V or a guard trips.
//   sowsim_probe_meters tuber-pile [SPHERES [DT [G_SCALE [N [SIM_S [SEED]]]]]]
//       N tuber clumps dropped into a 180 mm steel box at DT: whether the pile stays bounded.
// The example documents are read from the source tree; sim_core does no I/O.
#include "bench_examples.hpp"

#include "sowsim/meters/meter_geometry.hpp"
#include "sowsim/meters/meter_run.hpp"
#include "sowsim/runner/runner.hpp"
#include "sowsim/scene/job.hpp"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <map>
#include <optional>
#include <sstream>
#include <string>
#include <vector>
#include <random>
#include "sowsim/meters/seed_shapes.hpp"
#include "sowsim/dem/simulation.hpp"

namespace {

using json = nlohmann::json;
constexpr double kPi = 3.14159265358979323846;

double arg_or(int argc, char** argv, int i, double fallback) {
    return argc > i ? std::atof(argv[i]) : fallback;
}

void print_settings(const sowsim::runner::JobOutput& out) {
    for (const auto& s : out.level_settings)
        std::printf("setting %s = %s %g\n", s.name.c_str(), s.text.c_str(), s.value);
}

void print_record(const sowsim::meters::MeterRunRecord& d,
                  const sowsim::meters::MeterGeometry* geo = nullptr) {
    for (const auto& r : d.readings)
        std::printf("reading t %.4f pocket %d pass %lld seeds %d counted %d\n", r.time_s, r.pocket,
                    static_cast<long long>(r.pass), r.seeds, r.counted ? 1 : 0);
    static const char* kinds[] = {"released", "removed", "crushed"};
    for (const auto& e : d.events)
        std::printf("event t %.4f %s body %u pocket %d pass %lld counted %d at (%.1f %.1f %.1f) mm "
                    "v (%.2f %.2f %.2f)\n",
                    e.time_s, kinds[static_cast<int>(e.kind)], e.body, e.pocket,
                    static_cast<long long>(e.pocket_pass), e.counted ? 1 : 0,
                    1e3 * e.position_m.x(), 1e3 * e.position_m.y(), 1e3 * e.position_m.z(),
                    e.velocity_m_s.x(), e.velocity_m_s.y(), e.velocity_m_s.z());
    double next_series_s = 0.0;
    for (const auto& q : d.series)
        if (q.time_s >= next_series_s - 1e-9) {
            std::printf("series t %.3f region %d total %d torque %.4f N m\n", q.time_s,
                        q.seeds_in_box, q.seeds_total, q.shaft_torque_nm);
            next_series_s += 0.1;
        }
    for (const auto& e : d.events)
        if (e.kind == sowsim::meters::SeedEventKind::crushed)
            std::printf(
                "crush t %.4f body %u against %s overlap %.3f zone %.1f deg r %.1f mm z "
                "%.1f mm\n",
                e.time_s, e.body, geo ? sowsim::meters::crushed_against(e, *geo).c_str() : "?",
                e.partner_overlap, e.zone_angle_rad * 180.0 / kPi,
                1e3 * std::hypot(e.position_m.x(), e.position_m.y()), 1e3 * e.position_m.z());
    std::printf("inserted %lld released %lld (counted %lld) removed %lld (crushed %lld) in box "
                "%lld, %.3f s simulated, %lld steps, dt %.4g s, %.2f s cpu\n",
                static_cast<long long>(d.seeds_inserted), static_cast<long long>(d.seeds_released),
                static_cast<long long>(d.seeds_released_counted),
                static_cast<long long>(d.seeds_removed), static_cast<long long>(d.seeds_crushed),
                static_cast<long long>(d.seeds_in_box_at_end), d.simulated_s,
                static_cast<long long>(d.steps), d.dt_s, d.cpu_s);
}

// The device's example job as the bench runs it (one replicate, the meter alone), with the
// optional seed, dem block and scene patch of argv[first..first+2].
std::optional<sowsim::scene::JobSpec> example_spec(const std::string& device,
                                                   const std::string& level, int spacings, int argc,
                                                   char** argv, int first) {
    auto doc = sowsim::bench::example_job(device);
    if (!doc) {
        std::fprintf(stderr, "no example scene for device %s\n", device.c_str());
        return std::nullopt;
    }
    json& j = *doc;
    j["fidelity"] = level;
    j["replicates"] = 1;
    j["scene"]["sample"]["spacings_per_replicate"] = spacings;
    j["scene"].erase("compensation");
    if (argc > first)
        j["seed"] = std::stoull(argv[first]);
    if (argc > first + 1 && std::string(argv[first + 1]) != "{}")
        j["dem"] = json::parse(argv[first + 1]);
    if (argc > first + 2)
        j["scene"].merge_patch(json::parse(argv[first + 2]));
    auto spec = sowsim::scene::parse_job_document(j.dump());
    if (!spec.ok()) {
        std::fprintf(stderr, "job: %s\n", spec.error().message.c_str());
        return std::nullopt;
    }
    return std::move(spec.value());
}

int readings(int argc, char** argv) {
    if (argc < 5)
        return 2;
    auto spec = example_spec(argv[2], argv[3], std::atoi(argv[4]), argc, argv, 5);
    if (!spec)
        return 1;
    const auto run_settings = sowsim::runner::dem_run_settings(*spec);
    if (!run_settings.ok()) {
        std::fprintf(stderr, "settings: %s\n", run_settings.error().message.c_str());
        return 1;
    }
    std::printf("run shear_modulus_scale %g spheres_per_seed %d rayleigh_fraction %g\n",
                run_settings->shear_modulus_scale, run_settings->spheres_per_seed,
                run_settings->rayleigh_fraction);
    auto g = sowsim::meters::build_geometry(
        spec->scene, sowsim::meters::GeometryOptions{run_settings->spheres_per_seed});
    if (g.ok())
        for (const auto& [k, v] : g->dimensions)
            std::printf("dim %s = %g\n", k.c_str(), v);
    if (std::getenv("SETTINGS_ONLY"))
        return 0;
    sowsim::runner::NullControl control;
    auto out = sowsim::runner::run_job(*spec, control);
    if (!out.ok()) {
        std::fprintf(stderr, "run: %s\n", out.error().message.c_str());
        return 1;
    }
    print_settings(*out);
    const auto& rep = out->replicate_results.at(0);
    if (rep.dem)
        print_record(*rep.dem, g.ok() ? &g.value() : nullptr);
    const auto& s = rep.output.indices;
    std::printf("indices: qualified %.2f multiple %.2f miss %.2f; fill single %.2f multiple %.2f "
                "empty %.2f over %zu read-outs\n",
                s.qualified_pct, s.multiple_pct, s.miss_pct, rep.output.fill.single_fill_pct,
                rep.output.fill.multiple_fill_pct, rep.output.fill.missing_fill_pct,
                rep.output.fill_counts.size());
    return 0;
}

double angle_in(double a, double from, double to) {
    // a within [from, to] going round in increasing angle
    const double two_pi = 2.0 * kPi;
    const double span = std::fmod(std::fmod(to - from, two_pi) + two_pi, two_pi);
    const double off = std::fmod(std::fmod(a - from, two_pi) + two_pi, two_pi);
    return off <= span;
}

int disc_frames(int argc, char** argv) {
    if (argc < 6)
        return 2;
    auto spec = example_spec("horizontal_disc", argv[2], std::atoi(argv[3]), argc, argv, 6);
    if (!spec)
        return 1;
    sowsim::meters::MeterRunSettings s = sowsim::runner::dem_run_settings(*spec).value();
    s.max_simulated_s = std::atof(argv[4]);
    s.releases_wanted = 100000;
    s.snapshot_every_steps = std::atoll(argv[5]);
    auto geo_r = sowsim::meters::build_geometry(
        spec->scene, sowsim::meters::GeometryOptions{s.spheres_per_seed});
    if (!geo_r.ok()) {
        std::fprintf(stderr, "geometry: %s\n", geo_r.error().message.c_str());
        return 1;
    }
    const auto& geo = geo_r.value();
    std::map<std::string, double> dim;
    for (const auto& [k, v] : geo.dimensions) {
        dim[k] = v;
        std::printf("dim %s = %g\n", k.c_str(), v);
    }
    std::size_t cutoff = 0;
    for (std::size_t i = 0; i < geo.parts.size(); ++i)
        if (geo.parts[i].name == "cutoff")
            cutoff = i;
    const double h = 1e-3 * dim["disc_thickness_mm"];
    const double d = 1e-3 * dim["seed_d_eq_mean_mm"];
    const double r_in = 1e-3 * dim["hopper_inner_radius_mm"];
    const double r_out = 1e-3 * dim["hopper_outer_radius_mm"];
    auto rec_r = sowsim::meters::run_meter(spec->scene, s, spec->seed, 0);
    if (!rec_r.ok()) {
        std::fprintf(stderr, "run: %s\n", rec_r.error().message.c_str());
        return 1;
    }
    const auto& rec = rec_r.value();
    // The cutoff plate: the part's mesh vertices give its plane's trace on the disc.
    const auto& verts = geo.parts[cutoff].mesh.vertices();
    sowsim::meters::Vec3 a = verts.front(), b = verts.front();
    for (const auto& v : verts) {
        if ((v - verts.front()).head<2>().norm() > (b - a).head<2>().norm())
            b = v;
    }
    const Eigen::Vector2d c0 = a.head<2>(), c1 = b.head<2>();
    const Eigen::Vector2d u = (c1 - c0).normalized();
    std::printf("# frame: t lift_mm in_cells_fill in_cells_to_readout in_cells_after "
                "at_cutoff hopper bottom_on_track bottom_speed_over_disc raised_over_track "
                "bottom_beside_track\n");
    const double rc = geo.pockets.front().centre_m.head<2>().norm();
    const double half_w = 0.5e-3 * dim["cell_width_mm"];
    const double omega = geo.rotor.omega_rad_s;
    for (const auto& f : rec.frames) {
        int fill = 0, to_read = 0, after = 0, at_cut = 0, hopper = 0;
        // The bottom layer over the cell track in the fill zone (centre within a seed radius of
        // the disc top, radius within the cell's band): how many, and their mean tangential
        // speed over the disc's there (1: carried with the disc, no cell passes under them).
        int on_track = 0, raised = 0, beside = 0;
        double speed_ratio = 0.0;
        for (std::size_t i = 0; i < f.x.size(); ++i) {
            const double ang = std::atan2(f.y[i], f.x[i]);
            const double r = std::hypot(f.x[i], f.y[i]);
            const Eigen::Vector2d p(f.x[i], f.y[i]);
            const double along = (p - c0).dot(u);
            const double off = std::fabs((p - c0).x() * u.y() - (p - c0).y() * u.x());
            if (f.z[i] < h) {
                if (angle_in(ang, geo.fill_start_rad, geo.fill_end_rad))
                    ++fill;
                else if (angle_in(ang, geo.fill_end_rad, geo.readout_rad))
                    ++to_read;
                else
                    ++after;
            } else if (r > r_in && r < r_out &&
                       angle_in(ang, geo.fill_start_rad, geo.fill_end_rad)) {
                ++hopper;
            }
            if (off < d && along > -d && along < (c1 - c0).norm() + d && f.z[i] < h + 1.5 * d)
                ++at_cut;
            if (f.z[i] >= h && f.z[i] < h + 0.6 * d && std::fabs(r - rc) < half_w &&
                angle_in(ang, geo.fill_start_rad, geo.fill_end_rad)) {
                const double v_t = (-f.vx[i] * std::sin(ang) + f.vy[i] * std::cos(ang));
                speed_ratio += v_t / (omega * r);
                ++on_track;
            }
            // Over the track but held above the bottom layer (a seed wedged between two lying
            // beside the track), and the bottom layer on the solid disc beside the track.
            if (angle_in(ang, geo.fill_start_rad, geo.fill_end_rad)) {
                if (f.z[i] >= h + 0.6 * d && f.z[i] < h + 1.2 * d && std::fabs(r - rc) < half_w)
                    ++raised;
                if (f.z[i] >= h && f.z[i] < h + 0.6 * d && std::fabs(r - rc) >= half_w)
                    ++beside;
            }
        }
        std::printf("frame %.3f %.2f %d %d %d %d %d %d %.3f %d %d\n", f.time_s,
                    1e3 * f.parts[cutoff].translation_m.z(), fill, to_read, after, at_cut, hopper,
                    on_track, on_track ? speed_ratio / on_track : 0.0, raised, beside);
    }
    print_record(rec);
    return 0;
}

// One cell of the disc through the fill zone, frame by frame: what sits in it or on its mouth.
// Cell frame: radial offset dr, tangential offset ds (along the travel), height above the disc
// top dz; a clump's principal axes (ascending inertia: length, width, thickness normal) tell how
// it lies: flat (thickness normal vertical), on edge (width vertical) or on end.
struct CellLook {
    char code = '.';
    int in_cell = 0;
};

char lie_of(const Eigen::Matrix3d& rot) {
    const double t = std::fabs(rot(2, 2)), w = std::fabs(rot(2, 1)), l = std::fabs(rot(2, 0));
    if (t >= w && t >= l)
        return 'f'; // flat: thickness vertical
    if (w >= l)
        return 'e'; // on edge: width vertical
    return 'n';     // on end: length vertical
}

int disc_cells(int argc, char** argv) {
    if (argc < 6)
        return 2;
    auto spec = example_spec("horizontal_disc", argv[2], std::atoi(argv[3]), argc, argv, 6);
    if (!spec)
        return 1;
    sowsim::meters::MeterRunSettings s = sowsim::runner::dem_run_settings(*spec).value();
    s.max_simulated_s = std::atof(argv[4]);
    s.releases_wanted = 100000;
    s.snapshot_every_steps = std::atoll(argv[5]);
    auto geo_r = sowsim::meters::build_geometry(
        spec->scene, sowsim::meters::GeometryOptions{s.spheres_per_seed});
    if (!geo_r.ok()) {
        std::fprintf(stderr, "geometry: %s\n", geo_r.error().message.c_str());
        return 1;
    }
    const auto& geo = geo_r.value();
    std::map<std::string, double> dim;
    for (const auto& [k, v] : geo.dimensions) {
        dim[k] = v;
        std::printf("dim %s = %g\n", k.c_str(), v);
    }
    const double h = 1e-3 * dim["disc_thickness_mm"];
    const double width = 1e-3 * dim["cell_width_mm"];
    const double chamfer = 1e-3 * dim["cell_entry_chamfer_mm"];
    const double cap = geo.pockets.at(0).capture_radius_m;
    const double len = std::sqrt(std::max(4.0 * cap * cap - width * width, 0.0));
    const double omega = geo.rotor.omega_rad_s;
    std::printf("cell length %.2f mm width %.2f mm depth %.2f mm chamfer %.2f mm; omega %.3f "
                "rad/s\n",
                1e3 * len, 1e3 * width, 1e3 * h, 1e3 * chamfer, omega);
    auto rec_r = sowsim::meters::run_meter(spec->scene, s, spec->seed, 0);
    if (!rec_r.ok()) {
        std::fprintf(stderr, "run: %s\n", rec_r.error().message.c_str());
        return 1;
    }
    const auto& rec = rec_r.value();
    const int npk = static_cast<int>(geo.pockets.size());
    // Per pocket, the frames of its current pass through the fill zone up to the read-out.
    std::vector<std::string> story(static_cast<std::size_t>(npk));
    std::vector<std::string> detail(static_cast<std::size_t>(npk));
    std::vector<bool> inside(static_cast<std::size_t>(npk), false);
    // Bottom layer of the hopper: seeds whose centre is within one thickness of the disc top.
    std::printf("# layer: t n_bottom flat edge end mean_v_tangential_rel_disc_m_s\n");
    auto print_story = [&](int p, double t) {
        // The reading this pass ended with: the last reading of p before the frame that found
        // the pocket past the read-out.
        int seeds = -1, counted = 0;
        for (const auto& r : rec.readings)
            if (r.pocket == p && r.time_s <= t) {
                seeds = r.seeds;
                counted = r.counted ? 1 : 0;
            }
        std::printf("pass pocket %2d readout_seeds %2d counted %d | %s\n%s", p, seeds, counted,
                    story[static_cast<std::size_t>(p)].c_str(),
                    detail[static_cast<std::size_t>(p)].c_str());
        story[static_cast<std::size_t>(p)].clear();
        detail[static_cast<std::size_t>(p)].clear();
    };
    for (const auto& f : rec.frames) {
        const double t = f.time_s;
        int nb = 0, nf = 0, ne = 0, nn = 0;
        double vrel = 0.0;
        std::vector<Eigen::Matrix3d> rot(f.x.size());
        for (std::size_t i = 0; i < f.x.size(); ++i) {
            rot[i] = Eigen::Quaterniond(f.qw[i], f.qx[i], f.qy[i], f.qz[i]).toRotationMatrix();
            const double ang = std::atan2(f.y[i], f.x[i]);
            const double r = std::hypot(f.x[i], f.y[i]);
            if (f.z[i] > h && f.z[i] < h + 0.006 &&
                angle_in(ang, geo.fill_start_rad, geo.fill_end_rad)) {
                ++nb;
                const char c = lie_of(rot[i]);
                nf += c == 'f';
                ne += c == 'e';
                nn += c == 'n';
                const double vt = -std::sin(ang) * f.vx[i] + std::cos(ang) * f.vy[i];
                vrel += vt - omega * r;
            }
        }
        std::printf("layer %.3f %d %d %d %d %.3f\n", t, nb, nf, ne, nn, nb > 0 ? vrel / nb : 0.0);
        for (int p = 0; p < npk; ++p) {
            const double a = geo.pockets[static_cast<std::size_t>(p)].phase0_rad + omega * t;
            const bool in_zone = angle_in(a, geo.fill_start_rad, geo.readout_rad);
            auto& st = story[static_cast<std::size_t>(p)];
            if (!in_zone) {
                if (inside[static_cast<std::size_t>(p)])
                    print_story(p, t);
                inside[static_cast<std::size_t>(p)] = false;
                continue;
            }
            inside[static_cast<std::size_t>(p)] = true;
            const Eigen::Vector2d er(std::cos(a), std::sin(a)), et(-std::sin(a), std::cos(a));
            const double rc = geo.pockets[static_cast<std::size_t>(p)].centre_m.head<2>().norm();
            int in_cell = 0, on_mouth = 0;
            char lie_in = ' ', lie_mouth = ' ';
            std::string d;
            for (std::size_t i = 0; i < f.x.size(); ++i) {
                const Eigen::Vector2d q(f.x[i], f.y[i]);
                const double dr = q.dot(er) - rc, ds = q.dot(et);
                const double dz = f.z[i] - h;
                if (std::fabs(dr) > 0.5 * width + chamfer + 2e-3 ||
                    std::fabs(ds) > 0.5 * len + 3e-3 || dz > 6e-3)
                    continue;
                const char c = lie_of(rot[i]);
                // The length axis' angle to the travel in plan.
                const Eigen::Vector3d ax = rot[i].col(0);
                const double plan_deg = std::atan2(std::fabs(ax.x() * er.x() + ax.y() * er.y()),
                                                   std::fabs(ax.x() * et.x() + ax.y() * et.y())) *
                                        180.0 / kPi;
                if (dz < 0.0) {
                    ++in_cell;
                    lie_in = c;
                } else {
                    ++on_mouth;
                    lie_mouth = c;
                }
                char buf[200];
                std::snprintf(buf, sizeof buf,
                              "    t %.3f body %u %s %c dr %.2f ds %.2f dz %.2f mm plan %.0f deg "
                              "v (%.3f %.3f %.3f)\n",
                              t, f.body[i], dz < 0.0 ? "in" : "mouth", c, 1e3 * dr, 1e3 * ds,
                              1e3 * dz, plan_deg, f.vx[i], f.vy[i], f.vz[i]);
                d += buf;
            }
            char code = '.';
            if (in_cell >= 2)
                code = '2';
            else if (in_cell == 1)
                code = lie_in == 'e' ? 'E' : (lie_in == 'f' ? 'F' : 'N');
            else if (on_mouth > 0)
                code = lie_mouth;
            st += code;
            if (std::getenv("CELL_DETAIL"))
                detail[static_cast<std::size_t>(p)] += d;
        }
    }
    // Where each seed that left the region of interest (not crushed) came from: its place per
    // frame over the 0.5 s before, as angle about the axis, radius and height.
    for (const auto& e : rec.events) {
        if (e.kind != sowsim::meters::SeedEventKind::removed)
            continue;
        std::printf("escape body %u at t %.4f:\n", e.body, e.time_s);
        for (const auto& f : rec.frames) {
            if (f.time_s < e.time_s - 0.5 || f.time_s > e.time_s)
                continue;
            for (std::size_t i = 0; i < f.body.size(); ++i)
                if (f.body[i] == e.body)
                    std::printf(
                        "    t %.3f angle %.1f deg r %.1f mm z %.1f mm v (%.3f %.3f %.3f)\n",
                        f.time_s, std::atan2(f.y[i], f.x[i]) * 180.0 / kPi,
                        1e3 * std::hypot(f.x[i], f.y[i]), 1e3 * f.z[i], f.vx[i], f.vy[i], f.vz[i]);
        }
    }
    print_record(rec);
    return 0;
}

std::string pickup_job(int spacings, int seed, const std::string& g_scale) {
    // G_SCALE "rule": the level's own softening rule, as the DEM job tests run it.
    const std::string dem =
        g_scale == "rule" ? "" : R"(, "dem": {"shear_modulus_scale": )" + g_scale + "}";
    return R"({"fidelity": "dem_coarse", "seed": )" + std::to_string(seed) +
           R"(, "replicates": 1)" + dem +
           R"(, "scene": {"device": "pickup_finger", "sample": {"spacings_per_replicate": )" +
           std::to_string(spacings) + "}}}";
}

// Every counted read-out with the tubers it counted, in the splint's frame, and the story of each
// clamp pass from closing to read-out (how many tubers touch the splint).
int pickup_clamps(int argc, char** argv) {
    const std::string g_scale = argc > 2 ? argv[2] : "0.2";
    const double sim_s = arg_or(argc, argv, 3, 3.0);
    const int every = static_cast<int>(arg_or(argc, argv, 4, 5));
    const int watch = static_cast<int>(arg_or(argc, argv, 5, -1));
    // The carry past the top to the drop too (riders that stay in the splint's reach).
    const bool all_angles = std::getenv("PICKUP_ALL_ANGLES") != nullptr;
    auto spec = sowsim::scene::parse_job_document(pickup_job(20, 7, g_scale));
    if (!spec.ok()) {
        std::fprintf(stderr, "job: %s\n", spec.error().message.c_str());
        return 1;
    }
    auto geo_r = sowsim::meters::build_geometry(spec->scene);
    if (!geo_r.ok()) {
        std::fprintf(stderr, "geometry: %s\n", geo_r.error().message.c_str());
        return 1;
    }
    const auto& geo = geo_r.value();
    std::map<std::string, double> dim;
    for (const auto& [k, v] : geo.dimensions) {
        dim[k] = v;
        std::printf("dim %s = %g\n", k.c_str(), v);
    }
    sowsim::meters::MeterRunSettings s = sowsim::runner::dem_run_settings(*spec).value();
    s.max_simulated_s = sim_s;
    s.releases_wanted = 1000;
    s.snapshot_every_steps = every;
    s.threads = 2;
    auto rec_r = sowsim::meters::run_meter(spec->scene, s, 7, 0);
    if (!rec_r.ok()) {
        std::fprintf(stderr, "run: %s\n", rec_r.error().message.c_str());
        return 1;
    }
    const auto& rec = rec_r.value();
    for (const auto& [k, v] : rec.settings)
        if (k.rfind("pair", 0) != 0)
            std::printf("setting %s = %s\n", k.c_str(), v.c_str());

    const double r_pitch = 1e-3 * dim["splint_pitch_circle_radius_mm"];
    const double gap_min = 1e-3 * spec->scene.splint_gaps.min_mm;
    const double half_w = 0.5e-3 * spec->scene.analytic.pickup_finger.geometry.splint_width_mm;
    const double half_l = 0.5e-3 * spec->scene.analytic.pickup_finger.geometry.splint_length_mm;
    // Splint centres at t = 0 and their own frame (radial er, tangential et in the disc plane).
    struct Clamp {
        int part = -1;
        sowsim::meters::Vec3 c0, er, et;
    };
    std::vector<Clamp> clamps;
    for (std::size_t i = 0; i < geo.parts.size(); ++i)
        if (geo.parts[i].name.rfind("splint_", 0) == 0) {
            const auto& pk = geo.pockets[clamps.size()];
            Clamp c;
            c.part = static_cast<int>(i);
            c.er = sowsim::meters::Vec3(std::cos(pk.phase0_rad), 0.0, std::sin(pk.phase0_rad));
            c.et = sowsim::meters::Vec3(-std::sin(pk.phase0_rad), 0.0, std::cos(pk.phase0_rad));
            c.c0 = r_pitch * c.er + sowsim::meters::Vec3(0.0, -gap_min, 0.0);
            clamps.push_back(c);
        }
    for (const auto& f : rec.frames) {
        for (std::size_t k = 0; k < clamps.size(); ++k) {
            if (watch >= 0 && static_cast<int>(k) != watch)
                continue;
            sowsim::geometry::Pose P;
            P.translation = f.parts[static_cast<std::size_t>(clamps[k].part)].translation_m;
            P.rotation = f.parts[static_cast<std::size_t>(clamps[k].part)].rotation;
            const auto cw = P.apply(clamps[k].c0);
            double ang = std::atan2(cw.z(), cw.x()) * 180.0 / kPi;
            if (ang < 0)
                ang += 360.0;
            const double gap = -cw.y();
            if (!all_angles && !(ang > 250.0 || ang < 70.0))
                continue;
            std::string line;
            int touching = 0, near = 0;
            for (std::size_t i = 0; i < f.x.size(); ++i) {
                const sowsim::meters::Vec3 p(f.x[i], f.y[i], f.z[i]);
                const auto q = P.apply_inverse(p);
                const double ur = q.dot(clamps[k].er) - r_pitch;
                const double ut = q.dot(clamps[k].et);
                const double ax = -p.y();
                const double rad = f.radius_m[i];
                if (std::fabs(ur) > half_l + rad || std::fabs(ut) > half_w + rad)
                    continue;
                ++near;
                const double ov = ax + rad - gap; // into the splint
                const bool under = std::fabs(ur) <= half_l && std::fabs(ut) <= half_w;
                touching += (ov > 0.0 && under) ? 1 : 0;
                char b[200];
                std::snprintf(b, sizeof b,
                              " [%u ur %+.0f ut %+.0f ax %.1f r %.1f ov %+.1f d %.1f v %.2f]",
                              f.body[i], 1e3 * ur, 1e3 * ut, 1e3 * ax, 1e3 * rad, 1e3 * ov,
                              1e3 * (ax - rad), std::hypot(f.vx[i], std::hypot(f.vy[i], f.vz[i])));
                line += b;
            }
            if (near)
                std::printf("t %.3f clamp %zu ang %.1f gap %.1f touch %d near %d%s\n", f.time_s, k,
                            ang, 1e3 * gap, touching, near, line.c_str());
        }
    }
    // Where every tuber is at the last frame (disc angle, radius, distance off the disc face):
    // tubers kept in the carrying channel or on the guard show here.
    if (std::getenv("PICKUP_LAST_FRAME") && !rec.frames.empty()) {
        const auto& f = rec.frames.back();
        for (std::size_t i = 0; i < f.x.size(); ++i) {
            double ang = std::atan2(f.z[i], f.x[i]) * 180.0 / kPi;
            if (ang < 0)
                ang += 360.0;
            std::printf("tuber %u ang %.1f r %.1f ax %.1f v %.2f\n", f.body[i], ang,
                        1e3 * std::hypot(f.x[i], f.z[i]), -1e3 * f.y[i],
                        std::hypot(f.vx[i], std::hypot(f.vy[i], f.vz[i])));
        }
    }
    print_record(rec);
    return 0;
}

int pickup_indices(int argc, char** argv) {
    const std::string g_scale = argc > 2 ? argv[2] : "0.2";
    const int spacings = static_cast<int>(arg_or(argc, argv, 3, 50));
    const int seed = static_cast<int>(arg_or(argc, argv, 4, 7));
    auto spec = sowsim::scene::parse_job_document(pickup_job(spacings, seed, g_scale));
    if (!spec.ok()) {
        std::fprintf(stderr, "job: %s\n", spec.error().message.c_str());
        return 1;
    }
    sowsim::runner::NullControl control;
    auto out = sowsim::runner::run_job(*spec, control);
    if (!out.ok()) {
        std::fprintf(stderr, "run: %s\n", out.error().message.c_str());
        return 1;
    }
    const auto& rep = out->replicate_results.at(0);
    const auto& d = *rep.dem;
    int fills[4] = {0, 0, 0, 0};
    for (const auto& r : d.readings)
        if (r.counted)
            ++fills[std::min(r.seeds, 3)];
    const auto& s = rep.output.indices;
    std::printf("G x%s seed %d: released %lld removed %lld crushed %lld, %.2f s cpu; readings "
                "0/1/2/3+: %d %d %d %d; qualified %.1f multiple %.1f miss %.1f\n",
                g_scale.c_str(), seed, static_cast<long long>(d.seeds_released),
                static_cast<long long>(d.seeds_removed), static_cast<long long>(d.seeds_crushed),
                d.cpu_s, fills[0], fills[1], fills[2], fills[3], s.qualified_pct, s.multiple_pct,
                s.miss_pct);
    return 0;
}

// Where a tuber is squeezed: a job document run to just before its guard trip, the crushed seeds
// and the watched bodies frame by frame against the splints and their neighbours.
int pickup_jam(int argc, char** argv) {
    if (argc < 5)
        return 2;
    std::ifstream in(argv[2]);
    if (!in) {
        std::fprintf(stderr, "cannot read %s\n", argv[2]);
        return 1;
    }
    std::ostringstream text;
    text << in.rdbuf();
    auto spec = sowsim::scene::parse_job_document(text.str());
    if (!spec.ok()) {
        std::fprintf(stderr, "job: %s\n", spec.error().message.c_str());
        return 1;
    }
    std::vector<std::uint32_t> watch;
    for (int i = 5; i < argc; ++i)
        watch.push_back(static_cast<std::uint32_t>(std::atoi(argv[i])));
    sowsim::meters::MeterRunSettings s = sowsim::runner::dem_run_settings(*spec).value();
    s.max_simulated_s = std::atof(argv[3]);
    s.snapshot_every_steps = std::atoll(argv[4]);
    // The run is chunked at the series interval and frames are taken between chunks, so a
    // finer interval gives finer frames (and another summation order: another trajectory).
    if (const char* e = std::getenv("SOWSIM_PROBE_SERIES_S"))
        s.series_every_s = std::atof(e);
    auto geo_r = sowsim::meters::build_geometry(
        spec->scene, sowsim::meters::GeometryOptions{s.spheres_per_seed});
    if (!geo_r.ok()) {
        std::fprintf(stderr, "geometry: %s\n", geo_r.error().message.c_str());
        return 1;
    }
    const auto& geo = geo_r.value();
    std::map<std::string, double> dim;
    for (const auto& [k, v] : geo.dimensions) {
        dim[k] = v;
        std::printf("dim %s = %g\n", k.c_str(), v);
    }
    auto rec_r = sowsim::meters::run_meter(spec->scene, s, spec->seed, 0);
    if (!rec_r.ok()) {
        std::fprintf(stderr, "run: %s\n", rec_r.error().message.c_str());
        return 1;
    }
    const auto& rec = rec_r.value();
    auto polar = [](const sowsim::meters::Vec3& p, double& ang, double& r) {
        ang = std::atan2(p.z(), p.x()) * 180.0 / kPi;
        if (ang < 0)
            ang += 360.0;
        r = std::hypot(p.x(), p.z());
    };
    for (const auto& e : rec.events)
        if (e.kind == sowsim::meters::SeedEventKind::crushed) {
            double ang = 0, r = 0;
            polar(e.position_m, ang, r);
            std::printf("crushed t %.4f body %u ang %.1f r %.1f ax %.1f v %.2f\n", e.time_s, e.body,
                        ang, 1e3 * r, -1e3 * e.position_m.y(), e.velocity_m_s.norm());
        }
    const double r_pitch = 1e-3 * dim["splint_pitch_circle_radius_mm"];
    const double gap_min = 1e-3 * spec->scene.splint_gaps.min_mm;
    const double half_w = 0.5e-3 * spec->scene.analytic.pickup_finger.geometry.splint_width_mm;
    const double half_l = 0.5e-3 * spec->scene.analytic.pickup_finger.geometry.splint_length_mm;
    for (const auto& f : rec.frames)
        for (std::size_t i = 0; i < f.x.size(); ++i) {
            if (std::find(watch.begin(), watch.end(), f.body[i]) == watch.end())
                continue;
            const sowsim::meters::Vec3 p(f.x[i], f.y[i], f.z[i]);
            double ang = 0, r = 0;
            polar(p, ang, r);
            std::printf("t %.4f body %u ang %.1f r %.1f ax %.1f rad %.1f v %.2f", f.time_s,
                        f.body[i], ang, 1e3 * r, -1e3 * p.y(), 1e3 * f.radius_m[i],
                        std::hypot(f.vx[i], std::hypot(f.vy[i], f.vz[i])));
            for (std::size_t k = 0, pocket = 0; k < geo.parts.size(); ++k) {
                if (geo.parts[k].name.rfind("splint_", 0) != 0)
                    continue;
                const double ph = geo.pockets[pocket++].phase0_rad;
                const sowsim::meters::Vec3 er(std::cos(ph), 0.0, std::sin(ph));
                const sowsim::meters::Vec3 et(-std::sin(ph), 0.0, std::cos(ph));
                sowsim::geometry::Pose P;
                P.translation = f.parts[k].translation_m;
                P.rotation = f.parts[k].rotation;
                // the splint face's normal and centre now: its distance to the tuber's centre
                const sowsim::meters::Vec3 c =
                    P.apply(r_pitch * er - gap_min * sowsim::meters::Vec3::UnitY());
                const sowsim::meters::Vec3 n = P.rotation * sowsim::meters::Vec3(0.0, -1.0, 0.0);
                const sowsim::meters::Vec3 q = P.apply_inverse(p);
                const double ur = q.dot(er) - r_pitch, ut = q.dot(et);
                if (std::fabs(ur) > half_l + f.radius_m[i] ||
                    std::fabs(ut) > half_w + f.radius_m[i])
                    continue;
                const double d = (c - p).dot(n); // > 0: the tuber is on the disc's side
                double sang = 0, sr = 0;
                polar(c, sang, sr);
                std::printf(" | %s ang %.1f gap %.1f ur %+.0f ut %+.0f face %.1f tilt %.3f",
                            geo.parts[k].name.c_str(), sang, -1e3 * c.y(), 1e3 * ur, 1e3 * ut,
                            1e3 * d,
                            std::asin(std::clamp(n.cross(sowsim::meters::Vec3(0, -1, 0)).norm(),
                                                 0.0, 1.0)));
            }
            for (std::size_t j = 0; j < f.x.size(); ++j) {
                if (j == i)
                    continue;
                const sowsim::meters::Vec3 o(f.x[j], f.y[j], f.z[j]);
                const double gap = (o - p).norm() - f.radius_m[i] - f.radius_m[j];
                if (gap < 2e-3)
                    std::printf(" | tuber %u gap %.1f", f.body[j], 1e3 * gap);
            }
            std::printf("\n");
        }
    for (const auto& [k, v] : rec.settings)
        std::printf("setting %s = %s\n", k.c_str(), v.c_str());
    print_record(rec);
    return 0;
}

// Two tuber clumps struck together in free space at a chosen step: the largest overlap and speed.
int tuber_pair(int argc, char** argv) {
    const int spheres = argc > 2 ? std::atoi(argv[2]) : 8;
    const double dt = argc > 3 ? std::atof(argv[3]) : 1.04e-4;
    const double g_scale = argc > 4 ? std::atof(argv[4]) : 1.0;
    const double v0 = argc > 5 ? std::atof(argv[5]) : 1.0;
    const int trials = argc > 6 ? std::atoi(argv[6]) : 50;
    const double restitution = argc > 7 ? std::atof(argv[7]) : 0.3;
    using namespace sowsim;
    std::mt19937_64 rng(7);
    std::normal_distribution<double> nd(0.0, 1.0);
    std::uniform_real_distribution<double> ud(-1.0, 1.0);
    double worst = 0.0;
    int failed = 0;
    for (int trial = 0; trial < trials; ++trial) {
        meters::SeedSize size{1e-3 * (49.5 + 2.9 * nd(rng)), 0, 1e-3 * (38.9 + 2.7 * nd(rng))};
        size.width_m = 0.5 * (size.length_m + size.thickness_m);
        if (size.thickness_m > size.length_m)
            std::swap(size.thickness_m, size.length_m);
        size.width_m = 0.5 * (size.length_m + size.thickness_m);
        auto fit = meters::fit_seed_clump_near(meters::SeedShape::tuber_whole, size, spheres, 24);
        if (!fit) {
            std::printf("fit: %s\n", fit.error().message.c_str());
            return 1;
        }
        const double rho = meters::seed_density_kg_m3(*fit, 0.0521);
        auto t = dem::ClumpTemplate::create(fit->spheres, rho, 200);
        dem::MaterialTable mats;
        auto seed = mats.add({"seed", rho, g_scale * 2e6, 0.45});
        mats.set_pair(seed, seed, {restitution, 0.453, 0.024});
        dem::SimulationConfig cfg;
        cfg.dt_s = dt;
        cfg.gravity_m_s2 = dem::Vec3::Zero();
        cfg.domain = {dem::Vec3::Constant(-0.5), dem::Vec3::Constant(0.5)};
        cfg.skin_m = 2e-3;
        cfg.threads = 1;
        cfg.sample_every = 0;
        cfg.force_time_step = true;
        auto sim = dem::Simulation::create(cfg, mats);
        if (!t.ok() || !sim.ok())
            return 1;
        auto ti = sim->add_template(*t);
        auto rq = [&]() { return dem::Quat(nd(rng), nd(rng), nd(rng), nd(rng)).normalized(); };
        dem::ClumpSpec a, b;
        a.clump = b.clump = *ti;
        a.material = b.material = seed;
        a.orientation = rq();
        b.orientation = rq();
        const double rb = t->bounding_radius_m();
        a.position_m = dem::Vec3(0, 0, 0);
        b.position_m = dem::Vec3(2.05 * rb, 0.6 * rb * ud(rng), 0.6 * rb * ud(rng));
        b.velocity_m_s = dem::Vec3(-v0, 0, 0);
        b.angular_velocity_rad_s = dem::Vec3(20 * ud(rng), 20 * ud(rng), 20 * ud(rng));
        auto ia = sim->add_clump(a);
        auto ib = sim->add_clump(b);
        double vmax = 0.0;
        std::string err;
        for (int k = 0; k < 400; ++k) {
            auto ok = sim->run(1);
            if (!ok) {
                err = ok.error().message;
                break;
            }
            vmax = std::max({vmax, sim->velocity(*ia).norm(), sim->velocity(*ib).norm()});
        }
        worst = std::max(worst, vmax);
        if (!err.empty() || vmax > 1.5 * v0) {
            ++failed;
            std::printf(
                "trial %d spheres %zu rmin %.2f mm m %.1f g I %.3g %.3g %.3g vmax %.2f %s\n", trial,
                t->spheres().size(), 1e3 * t->min_radius_m(), 1e3 * t->mass_kg(),
                t->principal_inertia_kg_m2()[0], t->principal_inertia_kg_m2()[1],
                t->principal_inertia_kg_m2()[2], vmax, err.substr(0, 160).c_str());
        }
    }
    std::printf("spheres %d dt %.3g G x%.2f v %.2f: %d of %d trials failed, fastest %.2f m/s\n",
                spheres, dt, g_scale, v0, failed, trials, worst);
    return 0;
}

// Tuber clumps dropped into a box (gravity, five planes): does the pile stay bounded at this step?
int tuber_pile(int argc, char** argv) {
    const int spheres = argc > 2 ? std::atoi(argv[2]) : 8;
    const double dt = argc > 3 ? std::atof(argv[3]) : 1.04e-4;
    const double g_scale = argc > 4 ? std::atof(argv[4]) : 1.0;
    const int n = argc > 5 ? std::atoi(argv[5]) : 40;
    const double sim_s = argc > 6 ? std::atof(argv[6]) : 1.5;
    const unsigned seed = argc > 7 ? static_cast<unsigned>(std::atoi(argv[7])) : 7u;
    using namespace sowsim;
    std::mt19937_64 rng(seed);
    std::normal_distribution<double> nd(0.0, 1.0);
    std::uniform_real_distribution<double> ud(-1.0, 1.0);
    dem::MaterialTable mats;
    std::vector<dem::ClumpTemplate> temps;
    double rho = 0;
    for (int k = 0; k < 8; ++k) {
        meters::SeedSize size{1e-3 * (49.5 + 2.9 * nd(rng)), 0, 1e-3 * (38.9 + 2.7 * nd(rng))};
        if (size.thickness_m > size.length_m)
            std::swap(size.thickness_m, size.length_m);
        size.width_m = 0.5 * (size.length_m + size.thickness_m);
        auto fit = meters::fit_seed_clump_near(meters::SeedShape::tuber_whole, size, spheres, 24);
        if (!fit) {
            std::printf("fit: %s\n", fit.error().message.c_str());
            return 1;
        }
        rho = meters::seed_density_kg_m3(*fit, 0.0521);
        temps.push_back(*dem::ClumpTemplate::create(fit->spheres, rho, 200));
    }
    auto seedm = mats.add({"seed", rho, g_scale * 2e6, 0.45});
    auto steel = mats.add({"steel", 7850, 7.9e10, 0.3});
    mats.set_pair(seedm, seedm, {0.3, 0.453, 0.024});
    mats.set_pair(seedm, steel, {0.4, 0.45, 0.05});
    mats.set_pair(steel, steel, {0.4, 0.45, 0.05});
    dem::SimulationConfig cfg;
    cfg.dt_s = dt;
    const double half = 0.09;
    cfg.domain = {dem::Vec3(-0.2, -0.2, -0.05), dem::Vec3(0.2, 0.2, 1.0)};
    cfg.skin_m = 2e-3;
    cfg.threads = 1;
    cfg.sample_every = 0;
    cfg.force_time_step = true;
    auto sim = dem::Simulation::create(cfg, mats);
    dem::WallOptions wo;
    wo.material = steel;
    if (!sim.ok() ||
        !sim->add_plane(*geometry::Plane::create(dem::Vec3::Zero(), dem::Vec3::UnitZ()), wo))
        return 1;
    for (int ax = 0; ax < 2; ++ax)
        for (int sg : {-1, 1}) {
            dem::Vec3 nrm = dem::Vec3::Zero();
            nrm[ax] = -sg;
            dem::Vec3 pt = dem::Vec3::Zero();
            pt[ax] = sg * half;
            if (!sim->add_plane(*geometry::Plane::create(pt, nrm), wo))
                return 1;
        }
    std::vector<dem::TemplateIdx> ti;
    for (auto& t : temps)
        ti.push_back(*sim->add_template(t));
    std::vector<dem::BodyId> ids;
    for (int i = 0; i < n; ++i) {
        dem::ClumpSpec c;
        c.clump = ti[i % ti.size()];
        c.material = seedm;
        c.orientation = dem::Quat(nd(rng), nd(rng), nd(rng), nd(rng)).normalized();
        c.position_m =
            dem::Vec3(-0.06 + 0.06 * (i % 3), -0.06 + 0.06 * ((i / 3) % 3), 0.04 + 0.065 * (i / 9));
        c.velocity_m_s = dem::Vec3(0.3 * ud(rng), 0.3 * ud(rng), -0.5);
        ids.push_back(*sim->add_clump(c));
    }
    const std::int64_t steps = static_cast<std::int64_t>(sim_s / dt);
    double vmax_late = 0;
    for (std::int64_t k = 0; k < steps; k += 50) {
        auto ok = sim->run(50);
        if (!ok) {
            std::printf("spheres %d dt %.3g G x%.2f: FAILED at t %.3f s: %s\n", spheres, dt,
                        g_scale, sim->time_s(), ok.error().message.substr(0, 220).c_str());
            return 0;
        }
        if (sim->time_s() > 0.5 * sim_s)
            for (auto id : ids)
                vmax_late = std::max(vmax_late, sim->velocity(id).norm());
    }
    std::printf("spheres %d dt %.3g G x%.2f: ran %.2f s, fastest in the second half %.3f m/s\n",
                spheres, dt, g_scale, sim->time_s(), vmax_late);
    return 0;
}

// The dem_coarse seed G scale a job document gets (softening rule) at a given spheres per seed.
int softening(int argc, char** argv) {
    if (argc < 4)
        return 2;
    std::ifstream in(argv[2]);
    std::ostringstream text;
    text << in.rdbuf();
    auto doc = nlohmann::json::parse(text.str());
    if (doc.contains("base"))
        doc = doc["base"];
    doc["fidelity"] = "dem_coarse";
    doc["dem"]["spheres_per_seed"] = std::atoi(argv[3]);
    auto spec = sowsim::scene::parse_job_document(doc.dump());
    if (!spec.ok()) {
        std::fprintf(stderr, "job: %s\n", spec.error().message.c_str());
        return 1;
    }
    auto s = sowsim::runner::dem_run_settings(*spec);
    if (!s.ok()) {
        std::fprintf(stderr, "settings: %s\n", s.error().message.c_str());
        return 1;
    }
    std::printf("%s spheres %s: shear_modulus_scale %.4g\n", argv[2], argv[3],
                s.value().shear_modulus_scale);
    return 0;
}

int usage() {
    std::fprintf(stderr,
                 "usage: sowsim_probe_meters readings DEVICE LEVEL SPACINGS [SEED [DEM [SCENE]]]\n"
                 "       sowsim_probe_meters disc-frames LEVEL SPACINGS SIM_S EVERY [SEED [DEM "
                 "[SCENE]]]\n"
                 "       sowsim_probe_meters disc-cells LEVEL SPACINGS SIM_S EVERY [SEED [DEM "
                 "[SCENE]]]\n"
                 "       sowsim_probe_meters pickup-clamps [G_SCALE [SIM_S [EVERY [WATCH]]]]\n"
                 "       sowsim_probe_meters pickup-indices [G_SCALE [SPACINGS [SEED]]]\n"
                 "       sowsim_probe_meters pickup-jam JOB.json SIM_S EVERY [BODY...]\n"
                 "         (SOWSIM_PROBE_SERIES_S=S: chunks and frames every S simulated seconds)\n"
                 "       sowsim_probe_meters softening JOB.json SPHERES\n"
                 "       sowsim_probe_meters tuber-pair [SPHERES [DT [G_SCALE [V [TRIALS [E]]]]]]\n"
                 "       sowsim_probe_meters tuber-pile [SPHERES [DT [G_SCALE [N [SIM_S "
                 "[SEED]]]]]]\n");
    return 2;
}

} // namespace

int main(int argc, char** argv) {
    if (argc < 2)
        return usage();
    const std::string what = argv[1];
    int rc = 2;
    if (what == "readings")
        rc = readings(argc, argv);
    else if (what == "disc-frames")
        rc = disc_frames(argc, argv);
    else if (what == "disc-cells")
        rc = disc_cells(argc, argv);
    else if (what == "pickup-clamps")
        rc = pickup_clamps(argc, argv);
    else if (what == "pickup-indices")
        rc = pickup_indices(argc, argv);
    else if (what == "pickup-jam")
        rc = pickup_jam(argc, argv);
    else if (what == "tuber-pile")
        rc = tuber_pile(argc, argv);
    else if (what == "softening")
        rc = softening(argc, argv);
    else if (what == "tuber-pair")
        rc = tuber_pair(argc, argv);
    return rc == 2 ? usage() : rc;
}
