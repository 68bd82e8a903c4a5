// Diagnosis of a finger-spoon DEM run (not a test): runs one replicate of the example scene with
// the job's "dem" block for a bounded simulated time, with particle snapshots, and prints where
// the seeds are (plate angle x radius band), what every pocket held at the read-out, and the
// events. Used to see where seeds jam, which zones the spoons paddle them through and whether
// the spoons fill.
//   sowsim_probe_finger_spoon SIM_S [DEM_JSON [SEED [ONE_SPHERE_RULE [JOB_JSON]]]]
// ONE_SPHERE_RULE (volume_equivalent | arithmetic_mean_diameter | thickness_clump) overrides the
// builder's rule.
//   sowsim_probe_finger_spoon fingerprint
// prints one hash per builder configuration (1, 3 and 8 spheres per seed, every part, arc arm 0)
// over every part's STL, spring, pocket, zone, box and text: a refactor of the builder must leave
// them unchanged (bit-identical geometry).
#include "sowsim/meters/meter_geometry.hpp"
#include "sowsim/meters/meter_run.hpp"
#include "sowsim/runner/runner.hpp"
#include "sowsim/scene/job.hpp"

#include <nlohmann/json.hpp>

#include <cmath>
#include <cstdio>
#include <fstream>
#include <array>
#include <cstdint>
#include <map>
#include <sstream>
#include <string>

namespace {

constexpr double kPi = 3.14159265358979323846;

double dim(const sowsim::meters::MeterGeometry& g, const std::string& name) {
    for (const auto& [n, v] : g.dimensions)
        if (n == name)
            return v;
    return std::nan("");
}

// Angle in the plate frame of world point (x, z): 0 at -z, turning towards -x.
double angle_of(double x, double z) {
    return std::atan2(-x, -z);
}

// Where the seeds sit relative to the spoon pair they are nearest to, for spoons between the
// end of the filling zone and the read-out, binned by the spoon's angle past the filling zone
// (10 deg): in the pocket (between cup and finger, below the spoon top), on the finger's front
// face (within one seed diameter ahead of it, below the spoon top + one radius), on top of the
// spoon (above its top, over its outline), elsewhere within one pitch. For the seeds on the
// finger face: their mean position along the face (u, from the cup centre towards the outer end)
// and their mean speed relative to the plate.
void where_in_spoons(const sowsim::meters::MeterGeometry& geo, const sowsim::scene::Scene& scene,
                     const std::vector<sowsim::meters::ParticleFrame>& frames) {
    using Vec3 = sowsim::geometry::Vec3;
    const auto& g = scene.analytic.finger_spoon.geometry;
    const double r2 = 1e-3 * g.rotation_radius_mm, tilt = g.spoon_tilt_deg * kPi / 180.0;
    const double a = 0.5e-3 * g.clamping_depth_mm, b = 0.5e-3 * g.clamping_width_mm;
    const double h = 1e-3 * dim(geo, "spoon_height_mm"); // the spoon top
    const double omega = geo.rotor.omega_rad_s;
    const auto radial = [](double t) { return Vec3(-std::sin(t), 0.0, -std::cos(t)); };
    const auto tangential = [](double t) { return Vec3(-std::cos(t), 0.0, std::sin(t)); };
    struct Bin {
        long long pocket = 0, face = 0, top = 0, other = 0, samples = 0;
        double face_u = 0.0, face_v = 0.0, face_y = 0.0, face_speed = 0.0, opening = 0.0;
        long long pocket_low = 0, pocket_outer = 0; // below half the spoon height; u > 0
        long long pocket_touch = 0;                 // within 0.3 mm of the finger face
        long long other_in = 0, other_out = 0;      // elsewhere: inside / outside the spoon track
        double pocket_d = 0.0;                      // sum of the pocket seeds' diameters
    };
    std::map<int, Bin> bins;
    const double span = geo.readout_rad - geo.fill_end_rad;
    for (const auto& f : frames) {
        if (f.parts.empty())
            continue;
        const sowsim::dem::Quat rot = f.parts[static_cast<std::size_t>(geo.rotor_part)].rotation;
        const sowsim::dem::Quat inv = rot.conjugate();
        for (std::size_t k = 0; k < geo.pockets.size(); ++k) {
            const double th0 = geo.pockets[k].phase0_rad;
            const double now = th0 + omega * f.time_s;
            double past = std::fmod(now - geo.fill_end_rad, 2.0 * kPi);
            if (past < 0.0)
                past += 2.0 * kPi;
            if (past > span)
                continue;
            const Vec3 er = radial(th0), et = tangential(th0);
            const Vec3 u = std::cos(tilt) * er + std::sin(tilt) * et;
            const Vec3 v = -std::sin(tilt) * er + std::cos(tilt) * et;
            const Vec3 c = r2 * er + 4.0 * b / (3.0 * kPi) * v;
            // finger_kk follows the plate and opens along its own v: its translation is s R v.
            char name[32];
            std::snprintf(name, sizeof name, "finger_%02zu", k);
            double opening = 0.0;
            for (const auto& pp : f.parts)
                if (pp.name == name)
                    opening = pp.translation_m.dot(rot * v);
            Bin& bin = bins[static_cast<int>(std::floor(past * 180.0 / kPi / 10.0))];
            ++bin.samples;
            bin.opening += opening;
            for (std::size_t i = 0; i < f.x.size(); ++i) {
                const Vec3 p0 = inv * Vec3(f.x[i], f.y[i], f.z[i]);
                const double dth = std::remainder(angle_of(p0.x(), p0.z()) - th0, 2.0 * kPi);
                if (std::abs(dth) > kPi / static_cast<double>(geo.pockets.size()))
                    continue;
                const Vec3 d = p0 - c;
                const double cu = d.dot(u), cv = d.dot(v), y = p0.y();
                const double rad = f.radius_m[i];
                const bool over =
                    std::abs(cu) <= a + rad && cv >= -b - rad && cv <= opening + 2.0 * rad;
                if (over && y > h + 0.5 * rad) {
                    ++bin.top;
                } else if (std::abs(cu) <= a && cv < opening && y <= h) {
                    ++bin.pocket;
                    bin.pocket_low += y < 0.5 * h ? 1 : 0;
                    bin.pocket_outer += cu > 0.0 ? 1 : 0;
                    bin.pocket_touch += opening - cv - rad < 0.3e-3 ? 1 : 0;
                    bin.pocket_d += 2.0 * rad;
                } else if (over && cv >= opening) {
                    ++bin.face;
                    bin.face_u += cu;
                    bin.face_v += cv - opening;
                    bin.face_y += y;
                    // velocity relative to the plate: v - omega x r (axis +y)
                    const Vec3 pw(f.x[i], f.y[i], f.z[i]);
                    const Vec3 vr =
                        Vec3(f.vx[i], f.vy[i], f.vz[i]) - omega * Vec3::UnitY().cross(pw);
                    bin.face_speed += vr.norm();
                } else {
                    ++bin.other;
                    const double rr = std::hypot(p0.x(), p0.z());
                    bin.other_in += rr < r2 - a ? 1 : 0;
                    bin.other_out += rr > r2 + a ? 1 : 0;
                }
            }
        }
    }
    std::printf(
        "spoon-frame census past the filling zone (per spoon sample; face: mean u along "
        "the face from the cup centre, gap ahead of the finger, axial y, speed rel. plate)\n");
    for (const auto& [k, bn] : bins) {
        const double n = static_cast<double>(std::max<long long>(1, bn.samples));
        const double nf = static_cast<double>(std::max<long long>(1, bn.face));
        std::printf(
            "past %3d-%3d deg: spoons %lld opening %.2f mm | pocket %.2f face %.2f top "
            "%.2f other %.2f (in/out %.2f/%.2f) | pocket low/outer/at finger %.2f/%.2f/%.2f d %.2f "
            "mm | face u %.1f "
            "mm gap %.1f mm y %.1f mm speed %.3f m/s\n",
            10 * k, 10 * k + 10, bn.samples, 1e3 * bn.opening / n,
            static_cast<double>(bn.pocket) / n, static_cast<double>(bn.face) / n,
            static_cast<double>(bn.top) / n, static_cast<double>(bn.other) / n,
            static_cast<double>(bn.other_in) / n, static_cast<double>(bn.other_out) / n,
            static_cast<double>(bn.pocket_low) / n, static_cast<double>(bn.pocket_outer) / n,
            static_cast<double>(bn.pocket_touch) / n,
            1e3 * bn.pocket_d / static_cast<double>(std::max<long long>(1, bn.pocket)),
            1e3 * bn.face_u / nf, 1e3 * bn.face_v / nf, 1e3 * bn.face_y / nf, bn.face_speed / nf);
    }
}

// The path of every counted release whose read-out held two seeds or more, in its pocket's spoon
// frame (u along the cup from the ellipse centre, v along the opening from the cup's centroid
// line, y axial) with the pocket's finger opening, over the frames from 0.75 s before the release
// (the fill's end) to the release: to see where the extra seeds of a multiple ride.
void trace_multiple_releases(const sowsim::meters::MeterGeometry& geo,
                             const sowsim::scene::Scene& scene,
                             const sowsim::meters::MeterRunRecord& rec) {
    using Vec3 = sowsim::geometry::Vec3;
    const auto& fg = scene.analytic.finger_spoon.geometry;
    const double tilt = fg.spoon_tilt_deg * kPi / 180.0, b = 0.5e-3 * fg.clamping_width_mm;
    std::map<std::pair<int, long long>, int> held;
    for (const auto& r : rec.readings)
        held[{r.pocket, static_cast<long long>(r.pass)}] = r.seeds;
    for (const auto& e : rec.events) {
        if (e.kind != sowsim::meters::SeedEventKind::released || !e.counted || e.pocket < 0)
            continue;
        if (held[{e.pocket, static_cast<long long>(e.pocket_pass)}] < 2)
            continue;
        const std::size_t k = static_cast<std::size_t>(e.pocket);
        const double th0 = geo.pockets[k].phase0_rad;
        const Vec3 er(-std::sin(th0), 0.0, -std::cos(th0)), et(-std::cos(th0), 0.0, std::sin(th0));
        const Vec3 u = std::cos(tilt) * er + std::sin(tilt) * et;
        const Vec3 v = -std::sin(tilt) * er + std::cos(tilt) * et;
        const Vec3 c = 1e-3 * fg.rotation_radius_mm * er + 4.0 * b / (3.0 * kPi) * v;
        char name[32];
        std::snprintf(name, sizeof name, "finger_%02zu", k);
        std::printf("multiple release t=%.3f pocket %d pass %lld body %u:", e.time_s, e.pocket,
                    static_cast<long long>(e.pocket_pass), e.body);
        for (const auto& f : rec.frames) {
            if (f.time_s > e.time_s || f.time_s < e.time_s - 0.75 || f.parts.empty())
                continue;
            const auto rot = f.parts[static_cast<std::size_t>(geo.rotor_part)].rotation;
            double opening = 0.0;
            for (const auto& pp : f.parts)
                if (pp.name == name)
                    opening = pp.translation_m.dot(rot * v);
            const double past =
                std::fmod(th0 + geo.rotor.omega_rad_s * f.time_s - geo.fill_end_rad + 40.0 * kPi,
                          2.0 * kPi) *
                180.0 / kPi;
            for (std::size_t q = 0; q < f.body.size(); ++q)
                if (f.body[q] == e.body) {
                    const Vec3 d = rot.conjugate() * Vec3(f.x[q], f.y[q], f.z[q]) - c;
                    std::printf(" [%.0f deg: u %.1f v %.1f y %.1f open %.1f d %.1f]", past,
                                1e3 * d.dot(u), 1e3 * d.dot(v), 1e3 * d.y(), 1e3 * opening,
                                2e3 * f.radius_m[q]);
                }
        }
        std::printf("\n");
    }
}

// FNV-1a over bytes.
struct Fnv {
    std::uint64_t h = 1469598103934665603ull;
    void bytes(const void* p, std::size_t n) {
        const auto* c = static_cast<const unsigned char*>(p);
        for (std::size_t i = 0; i < n; ++i)
            h = (h ^ c[i]) * 1099511628211ull;
    }
    void num(double v) { bytes(&v, sizeof v); }
    void vec(const sowsim::geometry::Vec3& v) {
        num(v.x());
        num(v.y());
        num(v.z());
    }
    void text(const std::string& s) { bytes(s.data(), s.size() + 1); }
};

std::uint64_t fingerprint(const sowsim::meters::MeterGeometry& g) {
    Fnv f;
    for (const auto& stl : sowsim::meters::export_stl(g, 0.0)) {
        f.text(stl.name);
        f.text(stl.stl);
    }
    for (const auto& part : sowsim::meters::export_stl(g, 0.37))
        f.text(part.stl);
    for (const auto& part : g.parts) {
        f.text(part.material);
        f.num(static_cast<double>(part.role));
        if (part.spring) {
            const auto& s = *part.spring;
            f.vec(s.direction);
            f.num(s.mass_kg);
            f.num(s.preload_n);
            f.num(s.stiffness_n_m);
            f.num(s.damping_n_s_m);
            f.num(s.phase_offset_rad);
            f.num(s.max_opening_m);
            f.num(s.direction_in_world ? 1.0 : 0.0);
            for (int i = 0; i < 72; ++i)
                f.num(s.cam.displacement_m(i * kPi / 36.0));
        }
    }
    for (const auto& p : g.pockets) {
        f.num(p.index);
        f.num(p.part);
        f.vec(p.centre_m);
        f.num(p.capture_radius_m);
        f.num(p.phase0_rad);
    }
    for (double v :
         {g.fill_start_rad, g.fill_end_rad, g.readout_rad, g.release_rad, g.rotor.omega_rad_s,
          static_cast<double>(g.seeds_to_keep), static_cast<double>(g.one_sphere_rule)})
        f.num(v);
    for (const auto* b : {&g.seed_source, &g.seed_region, &g.outlet, &g.domain}) {
        f.vec(b->min);
        f.vec(b->max);
    }
    f.vec(g.drop_point_m);
    f.vec(g.travel_dir);
    for (const auto& s : g.left_out)
        f.text(s);
    for (const auto& s : g.assumptions)
        f.text(s);
    for (const auto& [n, v] : g.dimensions) {
        f.text(n);
        f.num(v);
    }
    f.text(g.one_sphere_refusal);
    return f.h;
}

int print_fingerprints() {
    std::ifstream in(std::string(SOWSIM_SOURCE_DIR) + "/schemas/examples/finger_spoon_maize.json");
    std::stringstream text;
    text << in.rdbuf();
    for (const double arm : {12.0, 0.0, 20.0})
        for (const int spheres : {1, 3, 8})
            for (const bool every : {false, true}) {
                nlohmann::json doc = nlohmann::json::parse(text.str());
                doc["scene"]["operating"]["arc_arm_adjustment_mm"] = arm;
                auto spec = sowsim::scene::parse_job_document(doc.dump());
                if (!spec.ok()) {
                    std::fprintf(stderr, "job: %s\n", spec.error().message.c_str());
                    return 1;
                }
                auto geo = sowsim::meters::build_geometry(
                    spec->scene, sowsim::meters::GeometryOptions{spheres, every});
                std::printf("fingerprint arm %g spheres %d every_part %d: %s\n", arm, spheres,
                            every ? 1 : 0,
                            geo.ok() ? std::to_string(fingerprint(*geo)).c_str()
                                     : ("error " + geo.error().message).c_str());
            }
    return 0;
}

} // namespace

int main(int argc, char** argv) {
    if (argc == 2 && std::string(argv[1]) == "fingerprint")
        return print_fingerprints();
    if (argc < 2) {
        std::fprintf(stderr,
                     "usage: sowsim_probe_finger_spoon SIM_S [DEM_JSON [SEED [RULE [JOB]]]]\n");
        return 2;
    }
    const double sim_s = std::atof(argv[1]);
    // A sixth argument names another job document (a single class, another operating point).
    std::ifstream in(argc > 5 ? std::string(argv[5])
                              : std::string(SOWSIM_SOURCE_DIR) +
                                    "/schemas/examples/finger_spoon_maize.json");
    std::stringstream text;
    text << in.rdbuf();
    nlohmann::json doc = nlohmann::json::parse(text.str());
    doc["fidelity"] = "dem_coarse";
    doc["replicates"] = 1;
    doc["scene"]["sample"]["spacings_per_replicate"] = 1000;
    doc["dem"] =
        argc > 2 ? nlohmann::json::parse(argv[2]) : nlohmann::json{{"spheres_per_seed", 4}};
    if (!doc["dem"].contains("snapshot_every_steps"))
        doc["dem"]["snapshot_every_steps"] = 4000;
    if (argc > 3)
        doc["seed"] = std::stoull(argv[3]);
    auto spec = sowsim::scene::parse_job_document(doc.dump());
    if (!spec.ok()) {
        std::fprintf(stderr, "job: %s\n", spec.error().message.c_str());
        return 1;
    }
    auto settings = sowsim::runner::dem_run_settings(*spec);
    if (!settings.ok()) {
        std::fprintf(stderr, "settings: %s\n", settings.error().message.c_str());
        return 1;
    }
    settings->max_simulated_s = sim_s;
    if (argc > 4) {
        const std::string rule = argv[4];
        if (rule == "volume_equivalent")
            settings->one_sphere_rule = sowsim::meters::OneSphereRule::volume_equivalent;
        else if (rule == "arithmetic_mean_diameter")
            settings->one_sphere_rule = sowsim::meters::OneSphereRule::arithmetic_mean_diameter;
        else if (rule == "thickness_clump")
            settings->one_sphere_rule = sowsim::meters::OneSphereRule::thickness_clump;
        else {
            std::fprintf(stderr, "unknown one-sphere rule %s\n", rule.c_str());
            return 2;
        }
    }
    auto geo = sowsim::meters::build_geometry(
        spec->scene, sowsim::meters::GeometryOptions{settings->spheres_per_seed});
    if (!geo.ok()) {
        std::fprintf(stderr, "geometry: %s\n", geo.error().message.c_str());
        return 1;
    }
    for (const auto& [n, v] : geo->dimensions)
        std::printf("dim %s=%.4g\n", n.c_str(), v);
    const double r_in = 1e-3 * dim(*geo, "spoon_inner_radius_mm");
    const double r_out = 1e-3 * dim(*geo, "spoon_outer_radius_mm");

    auto rec = sowsim::meters::run_meter(spec->scene, *settings, spec->seed, 0);
    if (!rec.ok()) {
        std::printf("run failed: %s\n", rec.error().message.c_str());
        return 1;
    }
    std::printf(
        "inserted=%lld released=%lld removed=%lld crushed=%lld in_box=%lld sim=%.3f "
        "steps=%lld particles=%lld cpu=%.1f dt=%.3g\n",
        static_cast<long long>(rec->seeds_inserted), static_cast<long long>(rec->seeds_released),
        static_cast<long long>(rec->seeds_removed), static_cast<long long>(rec->seeds_crushed),
        static_cast<long long>(rec->seeds_in_box_at_end), rec->simulated_s,
        static_cast<long long>(rec->steps), static_cast<long long>(rec->max_particles), rec->cpu_s,
        rec->dt_s);
    for (const auto& [name, value] : rec->settings)
        if (name == "spheres_per_seed" || name == "smallest_sphere_radius_m" ||
            name == "dt_limited_by" || name == "shear_modulus_scale" || name == "impact_speed_m_s")
            std::printf("setting %s=%s\n", name.c_str(), value.c_str());
    for (const auto& r : rec->readings)
        std::printf("reading t=%.3f pocket=%d pass=%lld seeds=%d counted=%d\n", r.time_s, r.pocket,
                    static_cast<long long>(r.pass), r.seeds, r.counted ? 1 : 0);
    for (const auto& e : rec->events)
        std::printf("event t=%.3f kind=%d pocket=%d pos=(%.1f %.1f %.1f) mm\n", e.time_s,
                    static_cast<int>(e.kind), e.pocket, 1e3 * e.position_m.x(),
                    1e3 * e.position_m.y(), 1e3 * e.position_m.z());
    // Where the releases come from: the pocket read-outs they were attributed to (a pocket
    // that held n at the read-out and released m), and releases no read-out carried (riders).
    {
        std::map<std::pair<int, long long>, int> released_from;
        int unattributed = 0, released = 0;
        for (const auto& e : rec->events) {
            if (e.kind != sowsim::meters::SeedEventKind::released || !e.counted)
                continue;
            ++released;
            if (e.pocket < 0)
                ++unattributed;
            else
                ++released_from[{e.pocket, static_cast<long long>(e.pocket_pass)}];
        }
        std::map<std::pair<int, int>, int> held_released; // (held, released) -> read-outs
        for (const auto& r : rec->readings)
            if (r.counted) {
                const auto it = released_from.find({r.pocket, static_cast<long long>(r.pass)});
                ++held_released[{r.seeds, it == released_from.end() ? 0 : it->second}];
            }
        std::printf("counted releases %d, unattributed %d\n", released, unattributed);
        for (const auto& [k, n] : held_released)
            std::printf("read-outs holding %d that released %d: %d\n", k.first, k.second, n);
    }
    // The path of every counted release that no read-out carried: plate angle, radius and axial
    // offset of its centre in the frames before it reached the outlet (the read-out is at
    // readout_rad, the drop at release_rad), to see whether it rode a spoon outside the capture
    // sphere, lay on the hub or came another way.
    std::printf("read-out at %.1f deg, drop at %.1f deg (plate angle), spoon track %.1f..%.1f mm\n",
                geo->readout_rad * 180.0 / kPi, geo->release_rad * 180.0 / kPi, 1e3 * r_in,
                1e3 * r_out);
    for (const auto& e : rec->events) {
        if (e.kind != sowsim::meters::SeedEventKind::released || !e.counted || e.pocket >= 0)
            continue;
        std::printf("unattributed release t=%.3f body %u:", e.time_s, e.body);
        for (const auto& f : rec->frames) {
            if (f.time_s > e.time_s - 0.45 || f.time_s < e.time_s - 0.6)
                continue;
            for (std::size_t k = 0; k < f.body.size(); ++k)
                if (f.body[k] == e.body) {
                    std::printf(" [t %.2f: %.0f deg r %.0f y %.0f", f.time_s,
                                angle_of(f.x[k], f.z[k]) * 180.0 / kPi,
                                1e3 * std::hypot(f.x[k], f.z[k]), 1e3 * f.y[k]);
                    if (!f.parts.empty()) {
                        // In the nearest spoon's frame (u along the cup from its ellipse
                        // centre, v its opening) and from its pocket's capture centre.
                        using Vec3 = sowsim::geometry::Vec3;
                        const auto rot =
                            f.parts[static_cast<std::size_t>(geo->rotor_part)].rotation;
                        const Vec3 p0 = rot.conjugate() * Vec3(f.x[k], f.y[k], f.z[k]);
                        const auto& fg = spec->scene.analytic.finger_spoon.geometry;
                        const double tilt = fg.spoon_tilt_deg * kPi / 180.0;
                        const double b = 0.5e-3 * fg.clamping_width_mm;
                        std::size_t best = 0;
                        double best_d = 1e9;
                        for (std::size_t q = 0; q < geo->pockets.size(); ++q) {
                            const double d = std::abs(std::remainder(
                                angle_of(p0.x(), p0.z()) - geo->pockets[q].phase0_rad, 2.0 * kPi));
                            if (d < best_d) {
                                best_d = d;
                                best = q;
                            }
                        }
                        const double th0 = geo->pockets[best].phase0_rad;
                        const Vec3 er(-std::sin(th0), 0.0, -std::cos(th0));
                        const Vec3 et(-std::cos(th0), 0.0, std::sin(th0));
                        const Vec3 u = std::cos(tilt) * er + std::sin(tilt) * et;
                        const Vec3 v = -std::sin(tilt) * er + std::cos(tilt) * et;
                        const Vec3 c =
                            1e-3 * fg.rotation_radius_mm * er + 4.0 * b / (3.0 * kPi) * v;
                        const Vec3 d = p0 - c;
                        std::printf(" pocket %zu u %.1f v %.1f from capture centre %.1f mm", best,
                                    1e3 * d.dot(u), 1e3 * d.dot(v),
                                    1e3 * (p0 - geo->pockets[best].centre_m).norm());
                    }
                    std::printf("]");
                }
        }
        std::printf("\n");
    }
    // Where each crushed seed was squeezed, in the plate's frame at the crush: plate angle past
    // the filling zone's start, radius (the housing and the spoon track's ends are dims), axial
    // offset, and its place at the nearest spoon pair (u along the cup from the ellipse centre,
    // v along the opening, and the groove's opening of that pair's moving spoon then).
    for (const auto& e : rec->events) {
        if (e.kind != sowsim::meters::SeedEventKind::crushed)
            continue;
        using Vec3 = sowsim::geometry::Vec3;
        const auto pose =
            geo->parts[static_cast<std::size_t>(geo->rotor_part)].motion.pose(e.time_s);
        const Vec3 p0 = pose.rotation.conjugate() * (e.position_m - pose.translation);
        const auto& fg = spec->scene.analytic.finger_spoon.geometry;
        const double tilt = fg.spoon_tilt_deg * kPi / 180.0;
        const double b = 0.5e-3 * fg.clamping_width_mm;
        std::size_t best = 0;
        double best_d = 1e9;
        for (std::size_t q = 0; q < geo->pockets.size(); ++q) {
            const double d = std::abs(
                std::remainder(angle_of(p0.x(), p0.z()) - geo->pockets[q].phase0_rad, 2.0 * kPi));
            if (d < best_d) {
                best_d = d;
                best = q;
            }
        }
        const double th0 = geo->pockets[best].phase0_rad;
        const Vec3 er(-std::sin(th0), 0.0, -std::cos(th0));
        const Vec3 et(-std::cos(th0), 0.0, std::sin(th0));
        const Vec3 u = std::cos(tilt) * er + std::sin(tilt) * et;
        const Vec3 v = -std::sin(tilt) * er + std::cos(tilt) * et;
        const Vec3 c = 1e-3 * fg.rotation_radius_mm * er + 4.0 * b / (3.0 * kPi) * v;
        const Vec3 d = p0 - c;
        const auto& finger = geo->parts[1 + best];
        const double world_angle = angle_of(e.position_m.x(), e.position_m.z());
        const double phase = std::fmod(
            th0 + geo->rotor.omega_rad_s * e.time_s - geo->fill_start_rad + 20.0 * kPi, 2.0 * kPi);
        std::printf("crushed t=%.3f body %u: world angle %.1f deg (phase %.1f past the filling "
                    "start), r %.2f mm, y %.2f mm; pocket %zu u %.2f v %.2f mm, groove opening "
                    "%.2f mm, speed %.3f m/s, against %s\n",
                    e.time_s, e.body, world_angle * 180.0 / kPi, phase * 180.0 / kPi,
                    1e3 * std::hypot(e.position_m.x(), e.position_m.z()), 1e3 * e.position_m.y(),
                    best, 1e3 * d.dot(u), 1e3 * d.dot(v),
                    finger.spring ? 1e3 * finger.spring->cam.displacement_m(phase) : -1.0,
                    e.velocity_m_s.norm(), sowsim::meters::crushed_against(e, *geo).c_str());
    }
    trace_multiple_releases(*geo, spec->scene, *rec);
    where_in_spoons(*geo, spec->scene, rec->frames);
    // Seed centres by angle (frame: axis +y, angle 0 at -z turning to -x; 20 deg bins) and band:
    // inside the spoon track (i), on it (t), outside it (o).
    for (const auto& f : rec->frames) {
        std::map<int, std::array<int, 3>> bins;
        for (std::size_t k = 0; k < f.x.size(); ++k) {
            const double x = f.x[k], z = f.z[k];
            const double r = std::hypot(x, z);
            const double ang = std::atan2(-x, -z) * 180.0 / kPi;
            const int bin = static_cast<int>(std::floor(ang / 20.0));
            const int band = r < r_in ? 0 : (r <= r_out ? 1 : 2);
            bins[bin][static_cast<std::size_t>(band)] += 1;
        }
        std::printf("frame t=%.2f n=%zu:", f.time_s, f.x.size());
        for (const auto& [b, c] : bins)
            std::printf(" [%d:%d/%d/%d]", 20 * b, c[0], c[1], c[2]);
        std::printf("\n");
    }
    return 0;
}
