// Diagnosis of the cell wheel's fill at a DEM level (not a test: nothing is asserted). Runs the
// example scene (one replicate, as sowsim_bench_meters does) with particle frames and, at every
// pocket read-out, prints each seed near the pocket in the cell's rim coordinates: u along the rim
// from the cell centre (positive in the direction of motion, the guide-slot side), y along the
// axle from the row centre, the depth of the seed's centre below the rim and its radius, and where
// it lies (storage, slot, over the mouth, on the rim). A summary counts where the extra seeds of
// the multiple read-outs sit.
//   sowsim_probe_cell_wheel LEVEL SPACINGS [SEED [DEM [SCENE [FRAME_EVERY_S]]]]
// DEM is the job's "dem" block (JSON, "{}" for none), SCENE a JSON merge patch onto "scene".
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
#include <map>
#include <string>
#include <vector>

namespace {

using json = nlohmann::json;
constexpr double kPi = 3.14159265358979323846;

double dimension(const sowsim::meters::MeterGeometry& g, const std::string& name) {
    for (const auto& [k, v] : g.dimensions)
        if (k == name)
            return v;
    return std::nan("");
}

double peak_force(const std::vector<sowsim::meters::SeedPeak>& peaks, std::int64_t body) {
    for (const auto& pk : peaks)
        if (static_cast<std::int64_t>(pk.body) == body)
            return pk.max_contact_force_n;
    return std::nan("");
}

// How many seeds ever met a single contact force above each threshold: a jam against a driven
// or stopped part shows as a tail far above the bed's weight (mN).
void print_peak_forces(const std::vector<sowsim::meters::SeedPeak>& peaks) {
    const double limits[] = {0.003, 0.01, 0.03, 0.1, 0.3, 1.0};
    std::printf("seeds by largest contact force (%zu seeds):", peaks.size());
    for (const double f : limits) {
        int n = 0;
        for (const auto& pk : peaks)
            n += pk.max_contact_force_n > f;
        std::printf(" > %g N: %d;", f, n);
    }
    std::printf("\n");
}

// The seeds round a crushed pair in the last frame before the crush, in the crushed seed's rim
// frame (u along the motion, y, height over the rim), with their speed along the rim relative to
// the rim's own: a seed the cell carries moves at ~1, a stalled bed at ~0.
void print_crush_neighbourhood(const sowsim::meters::ParticleFrame& f,
                               const sowsim::meters::SeedEvent& ev, double R,
                               const std::vector<sowsim::meters::SeedPeak>& peaks, double omega,
                               const sowsim::meters::Vec3& brush_axis) {
    const sowsim::meters::Vec3& c = ev.position_m;
    const double phi_c = std::atan2(c.x(), c.z());
    std::printf("  crushed seed's peak force %.3f N, partner's %.3f N; seeds within 9 mm at t "
                "%.3f:\n",
                peak_force(peaks, ev.body), peak_force(peaks, ev.partner_body), f.time_s);
    for (std::size_t i = 0; i < f.x.size(); ++i) {
        const sowsim::meters::Vec3 q(f.x[i], f.y[i], f.z[i]);
        if ((q - c).norm() > 9e-3)
            continue;
        const double phi = std::atan2(q.x(), q.z());
        const double rho = std::hypot(q.x(), q.z());
        const sowsim::meters::Vec3 t_dir(std::cos(phi), 0.0, -std::sin(phi));
        const sowsim::meters::Vec3 v(f.vx[i], f.vy[i], f.vz[i]);
        const sowsim::meters::Vec3 n_dir(std::sin(phi), 0.0, std::cos(phi));
        std::printf("    body %u%s u %+.2f y %+.2f over rim %+.2f mm, v_rim/(omega r) %+.2f, "
                    "v_out %+.3f m/s, peak %.3f N, v%d\n",
                    f.body[i],
                    f.body[i] == ev.body                                      ? " (crushed)"
                    : static_cast<std::int64_t>(f.body[i]) == ev.partner_body ? " (partner)"
                                                                              : "",
                    R * std::remainder(phi - phi_c, 2.0 * kPi) * 1e3, (q.y() - c.y()) * 1e3,
                    (rho - R) * 1e3, v.dot(t_dir) / (omega * rho), v.dot(n_dir),
                    peak_force(peaks, f.body[i]),
                    f.clump_template.empty() ? -1 : f.clump_template[i]);
    }
    // Openings: a guard segment slides without turning; a brush tuft turns about its axle and
    // slides it (brush_axis at t = 0), so its opening is how far the axle has moved.
    for (const auto& part : f.parts) {
        double open = -1.0;
        if (part.name.rfind("guard", 0) == 0)
            open = part.translation_m.norm();
        else if (part.name.rfind("brush_", 0) == 0)
            open = (part.rotation * brush_axis + part.translation_m - brush_axis).norm();
        if (open > 1e-5)
            std::printf("    part %s open %.2f mm\n", part.name.c_str(), open * 1e3);
    }
}

} // namespace

int main(int argc, char** argv) {
    if (argc < 3) {
        std::fprintf(stderr, "usage: %s LEVEL SPACINGS [SEED [DEM [SCENE [FRAME_EVERY_S]]]]\n",
                     argv[0]);
        return 2;
    }
    auto doc = sowsim::bench::example_job("cell_wheel");
    if (!doc)
        return 1;
    json& j = *doc;
    j["fidelity"] = argv[1];
    j["replicates"] = 1;
    j["scene"]["sample"]["spacings_per_replicate"] = std::atoi(argv[2]);
    if (argc > 3)
        j["seed"] = std::stoull(argv[3]);
    if (argc > 4 && std::string(argv[4]) != "{}")
        j["dem"] = json::parse(argv[4]);
    if (argc > 5 && std::string(argv[5]) != "{}")
        j["scene"].merge_patch(json::parse(argv[5]));
    const double frame_every_s = argc > 6 ? std::atof(argv[6]) : 0.004;
    auto spec = sowsim::scene::parse_job_document(j.dump());
    if (!spec.ok()) {
        std::fprintf(stderr, "job: %s\n", spec.error().message.c_str());
        return 1;
    }
    auto settings = sowsim::runner::dem_run_settings(*spec);
    if (!settings.ok()) {
        std::fprintf(stderr, "settings: %s\n", settings.error().message.c_str());
        return 1;
    }
    auto geo = sowsim::meters::build_geometry(
        spec->scene, sowsim::meters::GeometryOptions{settings->spheres_per_seed});
    if (!geo.ok()) {
        std::fprintf(stderr, "geometry: %s\n", geo.error().message.c_str());
        return 1;
    }
    const double mm = 1e-3;
    const double R = dimension(*geo, "wheel_radius_mm") * mm;
    const double half_b = 0.5 * spec->scene.analytic.cell_wheel.geometry.cell_width_mm * mm;
    const double half_a = 0.5 * spec->scene.analytic.cell_wheel.geometry.cell_length_mm * mm;
    const double slot_end = half_b + dimension(*geo, "guide_slot_length_mm") * mm;
    for (const char* k :
         {"cell_floor_depth_mm", "rim_clearance_mm", "pocket_centre_depth_mm",
          "pocket_capture_radius_mm", "readout_angle_deg", "fill_angle_deg", "guide_slot_length_mm",
          "largest_seed_sphere_mm", "brush_tufts", "wheel_radius_mm", "brush_axis_distance_mm",
          "guard_end_angle_deg", "guard_max_opening_mm", "guard_gap_mm", "seed_layer_top_mm"})
        std::printf("dim %s = %g\n", k, dimension(*geo, k));

    // A first run without frames gives dt; frames every frame_every_s of simulated time.
    sowsim::meters::MeterRunSettings s = *settings;
    {
        sowsim::meters::MeterRunSettings dry = s;
        dry.max_simulated_s = 1e-3;
        auto r = sowsim::meters::run_meter(spec->scene, dry, spec->seed, 0);
        if (!r.ok()) {
            std::fprintf(stderr, "run: %s\n", r.error().message.c_str());
            return 1;
        }
        s.snapshot_every_steps = std::max<std::int64_t>(1, std::llround(frame_every_s / r->dt_s));
        std::printf("dt %.4g s, frames every %lld steps\n", r->dt_s,
                    static_cast<long long>(s.snapshot_every_steps));
        // The sizes drawn (L x W x T per variant) against the cell (A x B x C), so a crushed or
        // unseated seed can be told by its size.
        for (const auto& [k, v] : r->settings)
            if (k == "seed_size_variants_mm" || k == "seed_spheres")
                std::printf("%s = %s\n", k.c_str(), v.c_str());
        std::fflush(stdout);
    }
    auto run = sowsim::meters::run_meter(spec->scene, s, spec->seed, 0);
    if (!run.ok()) {
        std::fprintf(stderr, "run: %s\n", run.error().message.c_str());
        return 1;
    }
    const auto& rec = *run;
    std::printf("inserted %lld released %lld (counted %lld) removed %lld in box %lld, %.2f s "
                "simulated, %.1f s cpu\n",
                static_cast<long long>(rec.seeds_inserted),
                static_cast<long long>(rec.seeds_released),
                static_cast<long long>(rec.seeds_released_counted),
                static_cast<long long>(rec.seeds_removed),
                static_cast<long long>(rec.seeds_in_box_at_end), rec.simulated_s, rec.cpu_s);

    std::map<std::string, int> where_extra, where_single;
    std::map<int, int> stored_variant; // size variant (clump template) of the seeds read
    int counted = 0, multiples = 0, empties = 0;
    for (const auto& rd : rec.readings) {
        if (!rd.counted)
            continue;
        ++counted;
        multiples += rd.seeds > 1;
        empties += rd.seeds == 0;
        // the frame nearest the read-out
        const sowsim::meters::ParticleFrame* best = nullptr;
        for (const auto& f : rec.frames)
            if (!best || std::fabs(f.time_s - rd.time_s) < std::fabs(best->time_s - rd.time_s))
                best = &f;
        if (!best)
            continue;
        const auto& pk = geo->pockets[static_cast<std::size_t>(rd.pocket)];
        const auto& wheel_pose = best->parts.at(static_cast<std::size_t>(geo->rotor_part));
        const sowsim::meters::Vec3 c = wheel_pose.rotation * pk.centre_m + wheel_pose.translation_m;
        const double phi_c = std::atan2(c.x(), c.z());
        struct Near {
            double u, y, depth, r, dist;
            int variant;
        };
        std::vector<Near> near;
        for (std::size_t i = 0; i < best->x.size(); ++i) {
            const sowsim::meters::Vec3 p(best->x[i], best->y[i], best->z[i]);
            if ((p - c).norm() > 9.0 * mm)
                continue;
            double dphi = std::atan2(p.x(), p.z()) - phi_c;
            dphi = std::remainder(dphi, 2.0 * kPi);
            const double rho = std::hypot(p.x(), p.z());
            near.push_back({R * dphi, p.y() - c.y(), R - rho, best->radius_m[i], (p - c).norm(),
                            best->clump_template.empty() ? -1 : best->clump_template[i]});
        }
        std::sort(near.begin(), near.end(),
                  [](const Near& a, const Near& b) { return a.depth > b.depth; });
        std::printf("read t %.3f (frame %+.1f ms) pocket %d seeds %d:", rd.time_s,
                    1e3 * (best->time_s - rd.time_s), rd.pocket, rd.seeds);
        int k = 0;
        for (const auto& n : near) {
            const bool in = n.dist <= pk.capture_radius_m;
            std::string where;
            if (n.depth > 0.0 && std::fabs(n.u) <= half_b && std::fabs(n.y) <= half_a)
                where = n.depth - n.r > 0.0 ? "storage" : "mouth";
            else if (n.depth > -n.r && n.u > half_b && n.u <= slot_end + n.r &&
                     std::fabs(n.y) <= half_a)
                where = "slot";
            else
                where = "rim";
            std::printf(" [%s%s u %+.2f y %+.2f depth %+.2f r %.2f v%d]", in ? "IN " : "",
                        where.c_str(), n.u / mm, n.y / mm, n.depth / mm, n.r / mm, n.variant);
            if (in)
                ++stored_variant[n.variant];
            if (in) {
                if (rd.seeds == 1)
                    ++where_single[where];
                else if (k++ > 0)
                    ++where_extra[where];
            }
        }
        std::printf("\n");
    }
    std::printf("counted read-outs %d: multiple %d, empty %d\n", counted, multiples, empties);
    std::printf("single seeds lie:");
    for (const auto& [k, v] : where_single)
        std::printf(" %s %d", k.c_str(), v);
    std::printf("\nextra seeds (beyond the deepest) of multiples lie:");
    for (const auto& [k, v] : where_extra)
        std::printf(" %s %d", k.c_str(), v);
    std::printf("\nseeds in the counted read-outs by size variant:");
    for (const auto& [k, v] : stored_variant)
        std::printf(" v%d %d", k, v);
    std::printf("\n");
    // The fastest seed the frames show where it can still strike a part (outside the outlet and
    // the discard boxes, which take a falling seed out), against the time step's impact speed.
    {
        auto inside = [](const sowsim::dem::Box& b, const sowsim::meters::Vec3& p) {
            return (p.array() >= b.min.array()).all() && (p.array() <= b.max.array()).all();
        };
        double v_max = 0.0, t_max = 0.0;
        sowsim::meters::Vec3 at = sowsim::meters::Vec3::Zero();
        for (const auto& f : rec.frames)
            for (std::size_t i = 0; i < f.x.size(); ++i) {
                const sowsim::meters::Vec3 p(f.x[i], f.y[i], f.z[i]);
                bool out = inside(geo->outlet, p);
                for (const auto& b : geo->discard_regions)
                    out = out || inside(b, p);
                const double v =
                    std::sqrt(f.vx[i] * f.vx[i] + f.vy[i] * f.vy[i] + f.vz[i] * f.vz[i]);
                if (!out && v > v_max) {
                    v_max = v;
                    t_max = f.time_s;
                    at = p;
                }
            }
        std::printf("fastest seed in reach of a part: %.3f m/s at t %.3f s, (x %.1f y %.1f z %.1f) "
                    "mm (%zu frames)\n",
                    v_max, t_max, at.x() / mm, at.y() / mm, at.z() / mm, rec.frames.size());
    }
    // What sets the neighbour rebuilds: the engine rebuilds every pair list when any sphere has
    // moved half the skin, so the fastest seed of the scene sets the rate. Per frame the fastest
    // seed and where it is; the rate it implies at the skin build_run chooses (a quarter of the
    // smallest sphere radius, 0.2..2 mm) against the rebuilds the engine counted.
    {
        const double fe = geo->fill_end_rad * 180.0 / kPi;
        const double pref =
            std::atan2(geo->rotor.angle_reference_dir.x(), geo->rotor.angle_reference_dir.z());
        std::map<std::string, std::pair<int, double>> by_place; // frames, sum of v
        double r_min = 1e30, path_m = 0.0, t_prev = -1.0;
        for (const auto& f : rec.frames)
            for (double r : f.radius_m)
                r_min = std::min(r_min, r);
        for (const auto& f : rec.frames) {
            double v_max = 0.0;
            std::size_t k = 0;
            for (std::size_t i = 0; i < f.x.size(); ++i) {
                const double v =
                    std::sqrt(f.vx[i] * f.vx[i] + f.vy[i] * f.vy[i] + f.vz[i] * f.vz[i]);
                if (v > v_max) {
                    v_max = v;
                    k = i;
                }
            }
            if (f.x.empty())
                continue;
            double a = std::atan2(f.x[k], f.z[k]) - pref;
            a = std::fmod(a, 2.0 * kPi);
            const double deg = (a < 0.0 ? a + 2.0 * kPi : a) * 180.0 / kPi;
            const bool band = std::fabs(f.y[k]) < half_a;
            const double over = std::hypot(f.x[k], f.z[k]) - R;
            std::string place = deg < fe ? "hopper"
                                : f.z[k] < 0.0
                                    ? "below the axle"
                                    : std::string(band ? "cell band" : "beside the band") +
                                          (over > 4.0 * mm ? ", off the rim" : ", on the rim");
            by_place[place].first += 1;
            by_place[place].second += v_max;
            if (t_prev >= 0.0)
                path_m += v_max * (f.time_s - t_prev);
            t_prev = f.time_s;
        }
        const double skin = std::clamp(0.25 * r_min, 2e-4, 2e-3);
        std::printf("fastest seed per frame (%zu frames), by place: ", rec.frames.size());
        for (const auto& [k, v] : by_place)
            std::printf(" %s %d (mean %.3f m/s);", k.c_str(), v.first, v.second / v.first);
        std::printf("\nrebuilds the fastest seed implies at skin %.3f mm: %.0f\n", skin / mm,
                    path_m / (0.5 * skin));
    }
    // Where seeds were crushed (the overlap guard on a jam): the zone angle (from the fill start,
    // as the pockets' angles), the height of the centre over the rim, the axle position, so the
    // part (brush tips at the brush angle over the cell band, hull bands, guard) can be told.
    const double fill_end_deg = geo->fill_end_rad * 180.0 / kPi;
    const double readout_deg = geo->readout_rad * 180.0 / kPi;
    std::printf("zones (deg from the fill start): brush %.1f, read-out %.1f, release %.1f\n",
                fill_end_deg, readout_deg, geo->release_rad * 180.0 / kPi);
    const double phi_ref =
        std::atan2(geo->rotor.angle_reference_dir.x(), geo->rotor.angle_reference_dir.z());
    auto zone_deg = [&](const sowsim::meters::Vec3& p) {
        double a = std::atan2(p.x(), p.z()) - phi_ref;
        a = std::fmod(a, 2.0 * kPi);
        return (a < 0.0 ? a + 2.0 * kPi : a) * 180.0 / kPi;
    };
    const double half_fill = 0.5 * dimension(*geo, "fill_angle_deg") * kPi / 180.0;
    const sowsim::meters::Vec3 brush_axis =
        dimension(*geo, "brush_axis_distance_mm") * mm *
        sowsim::meters::Vec3(std::sin(half_fill), 0.0, std::cos(half_fill));
    for (const auto& ev : rec.events) {
        if (ev.kind != sowsim::meters::SeedEventKind::crushed)
            continue;
        const auto& p = ev.position_m;
        std::printf(
            "crushed t %.3f body %u at zone %.1f deg, %+.2f mm over the rim, y %+.2f mm, "
            "|v| %.3f m/s, pocket %d; against %s, overlap %.3f r\n",
            ev.time_s, ev.body, zone_deg(p), (std::hypot(p.x(), p.z()) - R) / mm, p.y() / mm,
            ev.velocity_m_s.norm(), ev.pocket,
            ev.partner_part < 0
                ? ("body " + std::to_string(ev.partner_body)).c_str()
                : ("part " + geo->parts[static_cast<std::size_t>(ev.partner_part)].name).c_str(),
            ev.partner_overlap);
        // the last frame before the crush (a frame at the crush's step no longer holds the seed)
        const sowsim::meters::ParticleFrame* before = nullptr;
        for (const auto& f : rec.frames)
            if (f.time_s < ev.time_s)
                before = &f;
        if (before == nullptr)
            continue;
        for (std::size_t i = 0; i < before->body.size() && !before->clump_template.empty(); ++i)
            if (before->body[i] == ev.body)
                std::printf("  crushed seed's size variant v%d\n", before->clump_template[i]);
        // The partner seed in the last frame before the crush: where it sat.
        for (std::size_t i = 0; i < before->body.size(); ++i)
            if (static_cast<std::int64_t>(before->body[i]) == ev.partner_body) {
                const sowsim::meters::Vec3 q(before->x[i], before->y[i], before->z[i]);
                std::printf("  partner at t %.3f: zone %.1f deg, %+.2f mm over the rim, y %+.2f "
                            "mm, %.2f mm from the crushed seed's centre at the crush, v%d\n",
                            before->time_s, zone_deg(q), (std::hypot(q.x(), q.z()) - R) / mm,
                            q.y() / mm, (q - p).norm() / mm,
                            before->clump_template.empty() ? -1 : before->clump_template[i]);
            }
        print_crush_neighbourhood(*before, ev, R, rec.peaks, geo->rotor.omega_rad_s, brush_axis);
    }
    print_peak_forces(rec.peaks);
    // Each counted empty read-out traced back through the fill zone: the seeds within the
    // pocket's capture radius in the frames while it passed (zone angle: count), so a cell that
    // never filled is told from one that filled and was emptied at the brush.
    const double omega = std::fabs(geo->rotor.omega_rad_s);
    for (const auto& rd : rec.readings) {
        if (!rd.counted || rd.seeds != 0)
            continue;
        const auto& pk = geo->pockets[static_cast<std::size_t>(rd.pocket)];
        std::printf("empty pocket %d read at t %.3f:", rd.pocket, rd.time_s);
        double last_deg = -1e9;
        for (const auto& f : rec.frames) {
            if (f.time_s < rd.time_s - geo->readout_rad / omega || f.time_s > rd.time_s)
                continue;
            const auto& w = f.parts.at(static_cast<std::size_t>(geo->rotor_part));
            const sowsim::meters::Vec3 c = w.rotation * pk.centre_m + w.translation_m;
            const double deg = zone_deg(c);
            if (deg - last_deg < 3.0)
                continue;
            last_deg = deg;
            int n = 0;
            double deepest = -1e9;
            for (std::size_t i = 0; i < f.x.size(); ++i) {
                const sowsim::meters::Vec3 q(f.x[i], f.y[i], f.z[i]);
                if ((q - c).norm() <= pk.capture_radius_m) {
                    ++n;
                    deepest = std::max(deepest, R - std::hypot(q.x(), q.z()));
                }
            }
            if (n > 0)
                std::printf(" %.0f:%d(%.1f)", deg, n, deepest / mm);
            else
                std::printf(" %.0f:0", deg);
        }
        std::printf("\n");
    }
    int from_pocket = 0, from_none = 0;
    for (const auto& ev : rec.events)
        if (ev.kind == sowsim::meters::SeedEventKind::released && ev.counted)
            (ev.pocket >= 0 ? from_pocket : from_none) += 1;
    std::printf("counted releases: %d from a pocket read at the read-out, %d from none (%.0f %% "
                "attributed)\n",
                from_pocket, from_none, 100.0 * from_pocket / std::max(1, from_pocket + from_none));
    for (const auto& [k, v] : rec.settings)
        if (k.rfind("max_opening_mm_", 0) == 0 || k == "engine_timings" || k == "dt_s" ||
            k == "dt_limited_by" || k == "steps" || k == "impact_speed_m_s")
            std::printf("%s = %s\n", k.c_str(), v.c_str());
    return 0;
}
