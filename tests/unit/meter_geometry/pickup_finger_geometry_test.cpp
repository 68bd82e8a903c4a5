// Pickup-finger DEM geometry (sim_core/src/meters/pickup_finger_geometry.cpp): every geometry field
// reaches the built walls, clamps sit on the pitch circle, splints carry the slideway cam, the
// leaf spring and the clearing strokes, the STL export reads back, and impossible geometries are
// refused with their path.
#include "engine_probe.hpp"

#include "sowsim/analytic/kinematics.hpp"
#include "sowsim/dem/simulation.hpp"
#include "sowsim/geometry/stl.hpp"
#include "sowsim/meters/meter_geometry.hpp"
#include "sowsim/scene/job.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <functional>
#include <string>
#include <vector>

namespace {

using namespace sowsim;
constexpr double kPi = 3.14159265358979323846;
constexpr double kDeg = kPi / 180.0;

scene::Scene default_scene() {
    auto job = scene::parse_job_document(
        R"({"name": "pf", "fidelity": "analytic", "scene": {"device": "pickup_finger"}})");
    EXPECT_TRUE(job.ok()) << (job.ok() ? "" : job.error().message);
    return job.value().scene;
}

meters::MeterGeometry build(const scene::Scene& s) {
    auto g = meters::build_pickup_finger_geometry(s);
    EXPECT_TRUE(g.ok()) << (g.ok() ? "" : g.error().message);
    return g.ok() ? std::move(g.value()) : meters::MeterGeometry{};
}

const meters::MeterPart* part(const meters::MeterGeometry& g, const std::string& name) {
    for (const auto& p : g.parts)
        if (p.name == name)
            return &p;
    return nullptr;
}

double dimension(const meters::MeterGeometry& g, const std::string& name) {
    for (const auto& d : g.dimensions)
        if (d.first == name)
            return d.second;
    ADD_FAILURE() << "no dimension " << name;
    return 0.0;
}

// The largest tuber of the scene's classes (mean + 2 sd of the longest), m.
double largest_tuber_m(const scene::Scene& s) {
    double largest = 0.0;
    for (const auto& c : s.analytic.pickup_finger.seeds.classes)
        largest = std::max(largest, 1e-3 * (c.length_mm.mean + 2.0 * c.length_mm.sd));
    return largest;
}

// The splints' outer ends from the shaft, m.
double splint_outer_end_m(const meters::MeterGeometry& g, const scene::Scene& s) {
    return 1e-3 * (dimension(g, "splint_pitch_circle_radius_mm") +
                   0.5 * s.analytic.pickup_finger.geometry.splint_length_mm);
}

// Study angle theta (from +x towards +z, the disc's turning sense) of a world point.
double theta_of(const Eigen::Vector3d& p) {
    return std::atan2(p.z(), p.x());
}

// Clamp 0 standing at theta_deg: a point of its splint (t = 0 placement) carried by the splint's
// motion, taken back into the disc's t = 0 frame (so only the splint's own motion is left).
Eigen::Vector3d on_splint(const meters::MeterGeometry& g, double theta_deg,
                          const Eigen::Vector3d& x0) {
    const double phase0 = g.pockets[0].phase0_rad;
    const double t =
        std::fmod((theta_deg * kDeg - phase0) + 4.0 * kPi, 2.0 * kPi) / g.rotor.omega_rad_s;
    return g.parts[0].motion.pose(t).apply_inverse(g.parts[1].motion.pose(t).apply(x0));
}

// Clamp 0's splint centre (t = 0, in its face at the limit-ring gap) and its radial direction.
Eigen::Vector3d splint_centre(const meters::MeterGeometry& g, double gap_min_m) {
    const double phase0 = g.pockets[0].phase0_rad;
    const double r = 1e-3 * dimension(g, "splint_pitch_circle_radius_mm");
    return Eigen::Vector3d(r * std::cos(phase0), -gap_min_m, r * std::sin(phase0));
}

// The clearing tilt at theta_deg: the outer end's and the inner end's lift off the disc face
// (distance gained, m) relative to the untilted splint.
std::pair<double, double> end_lifts(const meters::MeterGeometry& g, double theta_deg,
                                    double gap_min_m, double length_m) {
    const double phase0 = g.pockets[0].phase0_rad;
    const Eigen::Vector3d er(std::cos(phase0), 0.0, std::sin(phase0));
    const Eigen::Vector3d c = splint_centre(g, gap_min_m);
    const Eigen::Vector3d outer = c + 0.5 * length_m * er, inner = c - 0.5 * length_m * er;
    const auto lift = [&](const Eigen::Vector3d& x0) {
        return -on_splint(g, theta_deg, x0).y() - gap_min_m;
    };
    return {lift(outer), lift(inner)};
}

std::vector<double> fingerprint(const meters::MeterGeometry& g) {
    std::vector<double> f;
    for (const auto& p : g.parts) {
        for (const auto& v : p.mesh.vertices())
            f.insert(f.end(), {v.x(), v.y(), v.z()});
        for (double t : {0.0, 0.05, 0.11, 0.23, 0.37, 0.52, 0.71, 0.9}) {
            const auto pose = p.motion.pose(t);
            f.insert(f.end(), {pose.translation.x(), pose.translation.y(), pose.translation.z(),
                               pose.rotation.w(), pose.rotation.y()});
        }
        if (p.spring) {
            const auto& s = *p.spring;
            f.insert(f.end(), {s.direction.y(), s.mass_kg, s.preload_n, s.stiffness_n_m,
                               s.phase_offset_rad, s.max_opening_m});
            for (int deg = 0; deg < 360; deg += 5)
                f.push_back(s.cam.displacement_m(deg * kDeg));
        }
    }
    for (const auto& k : g.pockets)
        f.insert(f.end(), {k.centre_m.x(), k.centre_m.y(), k.centre_m.z(), k.capture_radius_m,
                           k.phase0_rad});
    f.insert(f.end(), {g.fill_start_rad, g.fill_end_rad, g.readout_rad, g.release_rad,
                       double(g.seeds_to_keep), g.outlet.min.x(), g.outlet.max.z()});
    return f;
}

TEST(PickupFingerGeometry, DefaultPartsClampsAndMaterials) {
    const auto g = build(default_scene());
    ASSERT_EQ(g.parts.size(), 1u + 10u + 3u); // disc, 10 splints, housing, guard, cover
    EXPECT_EQ(g.parts[g.rotor_part].name, "disc");
    std::size_t total = 0;
    for (const auto& p : g.parts) {
        const auto* m = scene::find_material(p.material);
        ASSERT_NE(m, nullptr) << p.name << ": " << p.material;
        EXPECT_EQ(m->kind, scene::MaterialKind::wall);
        // the housing is the largest: 505 with its rising-side stand-off, the frame plate behind
        // the stand-off and the carrying channel, and the one beside the drop opening down to
        // the outlet's top
        EXPECT_LE(p.mesh.triangle_count(), 520u) << p.name;
        total += p.mesh.triangle_count();
        std::printf("part %-10s %4zu triangles\n", p.name.c_str(), p.mesh.triangle_count());
    }
    std::printf("total %zu triangles, seeds_to_keep %d\n", total, g.seeds_to_keep);
    for (const auto& d : g.dimensions)
        std::printf("  %-34s %.4g\n", d.first.c_str(), d.second);
    EXPECT_EQ(part(g, "splint_03")->material, "HDPE");

    // Splints centred on the D = 500 mm circle, 72 long, 35 wide; the plate reaches their ends.
    double disc_radius = 0.0;
    for (const auto& v : g.parts[0].mesh.vertices()) {
        EXPECT_NEAR(v.y(), 0.0, 1e-15);
        disc_radius = std::max(disc_radius, std::hypot(v.x(), v.z()));
    }
    EXPECT_NEAR(disc_radius, 0.286, 1e-12);
    ASSERT_EQ(g.pockets.size(), 10u);
    double previous = -1.0;
    for (std::size_t k = 0; k < g.pockets.size(); ++k) {
        const auto& pk = g.pockets[k];
        EXPECT_NEAR(std::hypot(pk.centre_m.x(), pk.centre_m.z()), 0.25, 1e-12);
        // One mean tuber radius off the disc face (the whole tuber's volume-equivalent sphere,
        // 49.5 x 44.2 x 38.9 mm at the means: 44.0 mm), where a clamped tuber's centre lies.
        EXPECT_NEAR(-pk.centre_m.y(), 1e-3 * dimension(g, "pocket_centre_off_disc_mm"), 1e-15);
        EXPECT_NEAR(-pk.centre_m.y(), 0.022, 0.0005);
        EXPECT_NEAR(std::remainder(theta_of(pk.centre_m) - pk.phase0_rad, 2.0 * kPi), 0.0, 1e-12);
        // The splint's half-diagonal (72 x 35 mm) and a tuber radius: what touches its face.
        EXPECT_NEAR(pk.capture_radius_m,
                    0.5e-3 * std::hypot(72.0, 35.0) +
                        1e-3 * dimension(g, "pocket_centre_off_disc_mm"),
                    1e-15);
        const double to_release = std::fmod(g.release_rad - pk.phase0_rad + 4.0 * kPi, 2.0 * kPi);
        EXPECT_GT(to_release, previous);
        previous = to_release;
        // The splint of clamp k: 20 mm from the disc face at t = 0 (limit ring), radial span
        // 214..286 mm, tangential width 35 mm.
        const auto& mesh = g.parts[1 + k].mesh;
        double rmin = 1.0, rmax = 0.0, tmin = 1.0, tmax = -1.0;
        const Eigen::Vector3d et(-std::sin(pk.phase0_rad), 0.0, std::cos(pk.phase0_rad));
        for (const auto& v : mesh.vertices()) {
            EXPECT_NEAR(v.y(), -0.020, 1e-12);
            const double along = v.x() * std::cos(pk.phase0_rad) + v.z() * std::sin(pk.phase0_rad);
            rmin = std::min(rmin, along);
            rmax = std::max(rmax, along);
            tmin = std::min(tmin, v.dot(et));
            tmax = std::max(tmax, v.dot(et));
        }
        EXPECT_NEAR(rmin, 0.214, 1e-12);
        EXPECT_NEAR(rmax, 0.286, 1e-12);
        EXPECT_NEAR(tmax - tmin, 0.035, 1e-12);
    }
    // The rotor turns counter-clockwise in the study frame at n = v_m / (S Z).
    const double omega = 2.0 * kPi * (6.0 / 3.6) / (0.2 * 10);
    EXPECT_NEAR(g.rotor.omega_rad_s, omega, 1e-12);
    const auto pose = g.parts[0].motion.pose(0.1);
    const Eigen::Vector3d moved = pose.apply(Eigen::Vector3d(0.25, 0.0, 0.0));
    EXPECT_NEAR(theta_of(moved), omega * 0.1, 1e-12);

    // Guard plate top at A = (-130, 110) mm.
    const auto guard = part(g, "guard")->mesh.bounds();
    EXPECT_NEAR(guard.hi.z(), 0.110, 1e-12);
    bool has_top = false;
    for (const auto& v : part(g, "guard")->mesh.vertices())
        has_top = has_top || (std::abs(v.x() + 0.130) < 1e-12 && std::abs(v.z() - 0.110) < 1e-12);
    EXPECT_TRUE(has_top);

    // Seed box at the bottom, the outlet below the drop opening and outside the housing.
    EXPECT_GT(g.seeds_to_keep, 5);
    EXPECT_LT(g.seeds_to_keep, 200);
    EXPECT_TRUE(g.seed_source.valid() && g.seed_region.valid() && g.outlet.valid());
    for (double x : {g.seed_source.min.x(), g.seed_source.max.x()})
        for (double z : {g.seed_source.min.z(), g.seed_source.max.z()})
            EXPECT_LT(std::hypot(x, z), 0.214);
    const double r_h = 1e-3 * dimension(g, "housing_radius_mm");
    for (double x : {g.outlet.min.x(), g.outlet.max.x()})
        EXPECT_GT(std::hypot(x, g.outlet.max.z()), r_h);
    const Eigen::Vector3d release(0.25 * std::cos(g.release_rad), 0.0,
                                  0.25 * std::sin(g.release_rad));
    EXPECT_LT(g.outlet.min.x(), release.x());
    EXPECT_GT(g.outlet.max.x(), release.x());
    EXPECT_LT(g.outlet.max.z(), release.z());
    EXPECT_NEAR(std::remainder(g.release_rad - 210.0 * kDeg, 2.0 * kPi), 0.0, 1e-12);
    EXPECT_TRUE(g.domain.contains(g.outlet.min) && g.domain.contains(g.seed_source.max));
    EXPECT_FALSE(g.left_out.empty());
}

TEST(PickupFingerGeometry, NoDegenerateTrianglesAndStlRoundTrip) {
    const auto g = build(default_scene());
    for (const auto& p : g.parts)
        for (std::size_t t = 0; t < p.mesh.triangle_count(); ++t) {
            const auto& a = p.mesh.corner(t, 0);
            const auto& b = p.mesh.corner(t, 1);
            const auto& c = p.mesh.corner(t, 2);
            const double longest =
                std::max({(b - a).squaredNorm(), (c - b).squaredNorm(), (a - c).squaredNorm()});
            EXPECT_GT((b - a).cross(c - a).norm(), 1e-4 * longest) << p.name << " " << t;
        }
    for (double t : {0.0, 0.3}) {
        const auto stls = meters::export_stl(g, t);
        ASSERT_EQ(stls.size(), g.parts.size());
        for (std::size_t i = 0; i < stls.size(); ++i) {
            auto mesh = geometry::parse_stl(stls[i].stl);
            ASSERT_TRUE(mesh.ok()) << stls[i].name << ": " << mesh.error().message;
            EXPECT_EQ(mesh->triangle_count(), g.parts[i].mesh.triangle_count()) << stls[i].name;
            const auto placed = g.parts[i].mesh.transformed(g.parts[i].motion.pose(t));
            EXPECT_LT((placed.bounds().lo - mesh->bounds().lo).norm(), 1e-6) << stls[i].name;
            EXPECT_LT((placed.bounds().hi - mesh->bounds().hi).norm(), 1e-6) << stls[i].name;
        }
    }
}

TEST(PickupFingerGeometry, SplintsCarryTheLeafSpringAndTheSlidewayCam) {
    scene::Scene s = default_scene();
    const auto g = build(s);
    const auto& pg = s.analytic.pickup_finger.geometry;
    const double compliance =
        analytic::leaf_spring(1.0, 0.200, 0.080, 206e9, 0.032, 0.0005).tip_displacement_m;
    EXPECT_NEAR(compliance, 30.4e-3, 0.1e-3); // devices.md reading: z / F = 30.4 mm/N
    int sprung = 0;
    for (const auto& p : g.parts) {
        if (p.role != meters::PartRole::sprung) {
            EXPECT_FALSE(p.spring) << p.name;
            continue;
        }
        ++sprung;
        ASSERT_TRUE(p.spring) << p.name;
        const auto& sp = *p.spring;
        EXPECT_DOUBLE_EQ(sp.preload_n, 2.0);
        EXPECT_NEAR(sp.stiffness_n_m, 1.0 / compliance, 1e-9);
        // Clamp force from the limit ring (20 mm) to the filling gap (60 mm): 2.0 .. 3.3 N,
        // inside the study's 2.0 .. 3.6 N.
        const double f_fill = sp.preload_n + sp.stiffness_n_m * 0.040;
        EXPECT_GT(f_fill, 3.0);
        EXPECT_LT(f_fill, 3.6);
        EXPECT_NEAR(sp.direction.y(), -1.0, 1e-12); // away from the disc face
        EXPECT_GT(sp.mass_kg, 0.0);
        // Gap = 20 + s_cam(delta), delta = theta - 225 deg: S1 linear to 70 over 340..350,
        // S2 sine acceleration from 60 over 30..45 (scaled to the travel above the ring).
        const auto gap_mm = [&](double delta_deg) {
            return 20.0 + 1e3 * sp.cam.displacement_m(delta_deg * kDeg);
        };
        EXPECT_NEAR(gap_mm(100.0), 20.0, 1e-9);
        EXPECT_NEAR(gap_mm(300.0), 20.0, 1e-9);
        EXPECT_NEAR(gap_mm(345.0), 20.0 + 50.0 * 0.5, 1e-9);
        EXPECT_NEAR(gap_mm(355.0), 70.0, 1e-9);
        EXPECT_NEAR(gap_mm(25.0), 60.0, 1e-9);
        for (double delta : {32.0, 37.5, 41.0}) {
            const double x = (delta - 30.0) / 15.0;
            EXPECT_NEAR(gap_mm(delta),
                        20.0 + 40.0 * (1.0 - x + std::sin(2.0 * kPi * x) / (2.0 * kPi)), 1e-9);
        }
    }
    EXPECT_EQ(sprung, 10);
    for (std::size_t k = 0; k < g.pockets.size(); ++k)
        EXPECT_NEAR(g.parts[1 + k].spring->phase_offset_rad, g.pockets[k].phase0_rad - 225 * kDeg,
                    1e-12);

    // The clearing tilt: at each roller (theta = 20, 30, 40 deg) the splint has turned about its
    // own tangential axis at mid-length so that its ends' distances to the disc face differ by
    // the clearing shift, the outer end lifted by half of it and the inner end lowered as much;
    // the centre stays where the disc carries it. At 6 km/h the leaf spring cannot bring the
    // switch back before the next roller (return 9.0 deg > 10 - 2.2 deg), so the splint stays
    // tilted from the first roller to the last; before the first touch and after the last return
    // nothing is tilted.
    const double gap_min = 1e-3 * s.splint_gaps.min_mm, length = 1e-3 * pg.splint_length_mm;
    const double shift = 1e-3 * pg.clearing_shift_mm;
    const double phi = std::asin(shift / length);
    for (double at : {pg.clearing_release_angle_deg - 10.0, pg.clearing_release_angle_deg,
                      pg.clearing_release_angle_deg + 10.0}) {
        const auto [outer, inner] = end_lifts(g, at, gap_min, length);
        EXPECT_NEAR(outer - inner, shift, 1e-9) << at;
        EXPECT_NEAR(outer, 0.5 * shift, 1e-9) << at;
        EXPECT_NEAR(inner, -0.5 * shift, 1e-9) << at;
        // The ends also come 0.5 L (1 - cos phi) closer to the centre along the splint.
        const Eigen::Vector3d c = splint_centre(g, gap_min);
        const Eigen::Vector3d er = Eigen::Vector3d(c.x(), 0.0, c.z()).normalized();
        EXPECT_NEAR((on_splint(g, at, c + 0.5 * length * er) - c).dot(er),
                    0.5 * length * std::cos(phi), 1e-9);
    }
    ASSERT_EQ(dimension(g, "clearing_switch_held_between_rollers"), 1.0);
    for (double at : {pg.clearing_release_angle_deg - 5.0, pg.clearing_release_angle_deg + 5.0}) {
        const auto [outer, inner] = end_lifts(g, at, gap_min, length);
        EXPECT_NEAR(outer - inner, shift, 1e-9) << at;
    }
    const double first_touch =
        pg.clearing_release_angle_deg - 10.0 - dimension(g, "clearing_stroke_rise_deg");
    const double back = dimension(g, "clearing_end_deg");
    for (double at : {0.0, first_touch - 0.01, back + 0.01, 120.0, 270.0}) {
        const auto [outer, inner] = end_lifts(g, at, gap_min, length);
        EXPECT_NEAR(outer, 0.0, 1e-12) << at;
        EXPECT_NEAR(inner, 0.0, 1e-12) << at;
    }
    for (double at : {first_touch + 0.5, back - 0.5}) {
        const auto [outer, inner] = end_lifts(g, at, gap_min, length);
        EXPECT_GT(outer - inner, 0.0) << at;
        EXPECT_LT(outer - inner, shift) << at;
    }
    for (double at : {0.0, 22.0, 30.0, 38.0, 200.0}) {
        const Eigen::Vector3d c = splint_centre(g, gap_min);
        EXPECT_LT((on_splint(g, at, c) - c).norm(), 1e-12) << at;
    }
    EXPECT_NEAR(dimension(g, "clearing_tilt_deg"), phi / kDeg, 1e-9);
}

TEST(PickupFingerGeometry, ClearingStrokesFollowTheReleaseAngleAndTheShift) {
    scene::Scene s = default_scene();
    s.analytic.pickup_finger.geometry.clearing_release_angle_deg = 45.0;
    s.analytic.pickup_finger.geometry.clearing_shift_mm = 15.0;
    const auto g = build(s);
    const double gap_min = 1e-3 * s.splint_gaps.min_mm;
    const double length = 1e-3 * s.analytic.pickup_finger.geometry.splint_length_mm;
    const auto difference_at = [&](double theta_deg) {
        const auto [outer, inner] = end_lifts(g, theta_deg, gap_min, length);
        return outer - inner;
    };
    for (double at : {35.0, 45.0, 55.0})
        EXPECT_NEAR(difference_at(at), 15e-3, 1e-9) << at;
    EXPECT_NEAR(difference_at(35.0 - dimension(g, "clearing_stroke_rise_deg") - 0.01), 0.0, 1e-12);
    EXPECT_NEAR(difference_at(dimension(g, "clearing_end_deg") + 0.01), 0.0, 1e-12);
    EXPECT_GT(difference_at(47.0), 0.0);

    s.analytic.pickup_finger.geometry.clearing_shift_mm = 0.0; // no tilt at all
    const auto still = build(s);
    for (std::size_t k = 0; k < still.pockets.size(); ++k)
        for (double t : {0.0, 0.1, 0.2, 0.3}) {
            const auto a = still.parts[1 + k].motion.pose(t), b = still.parts[0].motion.pose(t);
            EXPECT_LT((a.translation - b.translation).norm(), 1e-15);
            EXPECT_LT(a.rotation.angularDistance(b.rotation), 1e-15);
        }

    // A shift as long as the splint cannot be an end-to-end difference: refused naming it.
    s.analytic.pickup_finger.geometry.clearing_shift_mm = 72.0;
    auto refused = meters::build_pickup_finger_geometry(s);
    ASSERT_FALSE(refused.ok());
    EXPECT_EQ(refused.error().fields.at(0).path, "/scene/geometry/clearing_shift_mm");
}

// The clearing strokes are timed by the mechanism, not by a span in degrees: the switch tip climbs
// a roller of radius rho pushed h into its path over the half-chord sqrt(2 rho h - h^2), at the
// tip's speed; it comes back no faster than the leaf spring drives it (a harmonic return with the
// spring's preload over the splint's mass as its peak acceleration, T = pi sqrt(h / (2 a))). So the
// climb is a fixed disc angle and the return a fixed time: at 3 km/h the strokes are apart, at
// 6 km/h the next roller takes the switch before it is back and the splint stays tilted.
TEST(PickupFingerGeometry, ClearingStrokeTimingFollowsTheRollerTheSpringAndTheSpeed) {
    scene::Scene s = default_scene();
    const auto& pg = s.analytic.pickup_finger.geometry;
    const double gap_min = 1e-3 * s.splint_gaps.min_mm, length = 1e-3 * pg.splint_length_mm;
    const auto fast = build(s);
    s.analytic.pickup_finger.operating.point.planter_speed_kmh = 3.0;
    s.analytic.pickup_finger.operating.point.meter_speed_rpm.reset();
    const auto slow = build(s);
    for (const auto* g : {&fast, &slow}) {
        const double h = 1e-3 * dimension(*g, "clearing_switch_push_mm");
        const double rho = 1e-3 * dimension(*g, "clearing_roller_radius_mm");
        const double r_s = 1e-3 * dimension(*g, "clearing_switch_radius_mm");
        const double a =
            dimension(*g, "spring_preload_n") / (1e-3 * dimension(*g, "splint_follower_mass_g"));
        const double omega = dimension(*g, "meter_omega_rad_s");
        const double chord = std::sqrt(2.0 * rho * h - h * h);
        EXPECT_NEAR(1e-3 * dimension(*g, "clearing_contact_half_chord_mm"), chord, 1e-12);
        EXPECT_NEAR(dimension(*g, "clearing_stroke_rise_deg"), chord / r_s / kDeg, 1e-9);
        const double t_back = kPi * std::sqrt(h / (2.0 * a));
        EXPECT_NEAR(1e-3 * dimension(*g, "clearing_spring_return_ms"), t_back, 1e-12);
        EXPECT_NEAR(dimension(*g, "clearing_stroke_return_deg"),
                    std::max(chord / r_s, omega * t_back) / kDeg, 1e-9);
    }
    EXPECT_NEAR(dimension(slow, "meter_omega_rad_s"), 0.5 * dimension(fast, "meter_omega_rad_s"),
                1e-9);
    EXPECT_NEAR(dimension(slow, "clearing_stroke_return_deg"),
                0.5 * dimension(fast, "clearing_stroke_return_deg"), 1e-9);
    EXPECT_EQ(dimension(fast, "clearing_switch_held_between_rollers"), 1.0);
    ASSERT_EQ(dimension(slow, "clearing_switch_held_between_rollers"), 0.0);
    const double shift = 1e-3 * pg.clearing_shift_mm;
    const auto difference = [&](const meters::MeterGeometry& g, double at) {
        const auto [outer, inner] = end_lifts(g, at, gap_min, length);
        return outer - inner;
    };
    const double first = dimension(slow, "clearing_roller_angles_deg_first");
    const double middle = pg.clearing_release_angle_deg;
    const double gap_lo = first + dimension(slow, "clearing_stroke_return_deg");
    const double gap_hi = middle - dimension(slow, "clearing_stroke_rise_deg");
    ASSERT_LT(gap_lo, gap_hi);
    for (double at : {first, middle, dimension(slow, "clearing_roller_angles_deg_last")}) {
        EXPECT_NEAR(difference(slow, at), shift, 1e-9) << at;
        EXPECT_NEAR(difference(fast, at), shift, 1e-9) << at;
    }
    EXPECT_NEAR(difference(slow, 0.5 * (gap_lo + gap_hi)), 0.0, 1e-12);
    EXPECT_NEAR(difference(fast, 0.5 * (gap_lo + gap_hi)), shift, 1e-9);
}

// The read-out waits until a tuber let go at the splint centre at the last roller's top has flown
// the study's clearing trajectory (x = R cos th - v0 t sin th, y = R sin th + v0 t cos th - g
// t^2/2, v0 = omega R) out of the pocket's capture sphere while the splint turns on: before this it
// was read at the end of the last stroke, when that tuber is still within a few millimetres.
TEST(PickupFingerGeometry, ReadOutWaitsUntilALetGoTuberIsOutOfReach) {
    const scene::Scene s = default_scene();
    const auto g = build(s);
    const double R = 1e-3 * dimension(g, "clearing_switch_radius_mm");
    const double omega = dimension(g, "meter_omega_rad_s");
    const double reach = g.pockets[0].capture_radius_m;
    const double th0 = dimension(g, "clearing_roller_angles_deg_last") * kDeg;
    const double t = 1e-3 * dimension(g, "freed_tuber_clear_ms");
    const auto apart = [&](double tt) {
        const double v0 = omega * R, th = th0 + omega * tt;
        const double x = R * std::cos(th0) - v0 * tt * std::sin(th0);
        const double y = R * std::sin(th0) + v0 * tt * std::cos(th0) - 0.5 * 9.81 * tt * tt;
        return std::hypot(x - R * std::cos(th), y - R * std::sin(th));
    };
    EXPECT_GT(apart(t), reach);
    EXPECT_LT(apart(t - 2e-4), reach);
    const double readout_deg = dimension(g, "readout_deg");
    EXPECT_NEAR(readout_deg, (th0 + omega * t) / kDeg, 1e-9);
    EXPECT_GT(readout_deg, dimension(g, "clearing_end_deg"));
    // At the end of the last stroke the let-go tuber was still in reach.
    const double at_end = (dimension(g, "clearing_end_deg") * kDeg - th0) / omega;
    EXPECT_LT(apart(at_end), 0.5 * reach);
    EXPECT_NEAR(std::fmod(g.readout_rad + 4.0 * kPi, 2.0 * kPi), readout_deg * kDeg, 1e-9);
    EXPECT_LT(readout_deg, dimension(g, "drop_opening_start_deg"));
    // Stated in the result as an assumption.
    bool stated = false;
    for (const auto& a : g.assumptions)
        stated = stated || a.find("read-out at") != std::string::npos;
    EXPECT_TRUE(stated);
}

// The drop falls free past the seed-box wall: a tuber let go at the splint's inner end when the
// slideway cam has fully opened (the last and the nearest the shaft to leave) flies the study's
// trajectory x = r cos(theta) - v0 t sin(theta), y = r sin(theta) + v0 t cos(theta) - g t^2 / 2
// (v0 = omega r) past the wall's edge by the largest tuber's half-size, and a wall 1 deg earlier
// would be struck. Before, the wall stood 30 deg after the opening (245 deg): that flight struck
// it, and in dem_coarse the tubers held in the splint's inner half hit it and fell back, landing
// a spacing later on the belt than the rest.
TEST(PickupFingerGeometry, DropFallsFreePastTheSeedBoxWall) {
    const scene::Scene s = default_scene();
    const auto g = build(s);
    const double r0 = 1e-3 * dimension(g, "splint_inner_radius_mm");
    const double th0 = dimension(g, "drop_opening_end_deg") * kDeg;
    const double omega = dimension(g, "meter_omega_rad_s");
    const double wall_in = r0 - 5e-3; // the wall's inner end, 5 mm inside the splints' reach
    const double wall_out = 1e-3 * dimension(g, "housing_radius_mm");
    const double wall_deg = dimension(g, "box_wall_angle_deg");
    const double inner_deg = dimension(g, "box_wall_inner_angle_deg");
    // Largest default tuber (whole, devices.md §4): mean + 2 sd of the largest size.
    const double half_size = 0.5e-3 * (49.5 + 2.0 * 2.9);
    // The least distance of the study's trajectory of a tuber let go at the splint's inner end at
    // the drop opening's end to the straight wall from (wall_in, in_deg) to (wall_out, out_deg).
    const auto gap_to_wall = [&](double in_deg, double out_deg) {
        const double ax = wall_in * std::cos(in_deg * kDeg), ay = wall_in * std::sin(in_deg * kDeg);
        const double dx = wall_out * std::cos(out_deg * kDeg) - ax;
        const double dy = wall_out * std::sin(out_deg * kDeg) - ay;
        const double v0 = omega * r0;
        double least = 1e9;
        for (double t = 0.0; t < 0.3; t += 1e-5) {
            const double x = r0 * std::cos(th0) - v0 * t * std::sin(th0);
            const double y = r0 * std::sin(th0) + v0 * t * std::cos(th0) - 0.5 * 9.81 * t * t;
            const double u =
                std::clamp(((x - ax) * dx + (y - ay) * dy) / (dx * dx + dy * dy), 0.0, 1.0);
            least = std::min(least, std::hypot(x - ax - u * dx, y - ay - u * dy));
        }
        return least;
    };
    EXPECT_GT(gap_to_wall(inner_deg, wall_deg), half_size - 1e-4);
    // Each end is as near the drop as that clearance allows.
    EXPECT_LT(gap_to_wall(wall_deg - 1.0, wall_deg - 1.0), half_size);
    EXPECT_LT(gap_to_wall(inner_deg - 1.0, wall_deg), half_size);
    EXPECT_LT(gap_to_wall(245.0, 245.0), 0.5 * half_size); // the radial wall as it stood before
    // The wall leans: near the shaft the flight is still close to where it was let go, so the
    // inner end stands well before the outer end and keeps the open splint's inner half in the
    // seed mass before the cam starts closing it (255 deg).
    EXPECT_LT(inner_deg, wall_deg - 10.0);
    EXPECT_LT(inner_deg, 245.0);
    EXPECT_DOUBLE_EQ(dimension(g, "guard_foot_angle_deg"), inner_deg);
    // The outlet below the opening reaches past the wall's outer end, where the drop falls.
    EXPECT_GT(g.outlet.max.x(), wall_out * std::cos(wall_deg * kDeg));
    // The box still reaches the clamp before it has closed for the fill.
    EXPECT_LT(wall_deg, dimension(g, "clamp_closed_deg"));
    bool stated = false;
    for (const auto& a : g.assumptions)
        stated = stated || a.find("seed-box wall straight from") != std::string::npos;
    EXPECT_TRUE(stated);
}

// The read-out counts what a clamp holds: a tuber between its splint and the disc face, over the
// splint. Before, the occupancy was the whole capture sphere (centred a tuber radius off the disc
// face, the splint's half-diagonal plus a tuber radius), so a tuber lodged by the housing's step
// beyond the splints' outer ends, or one lifted on the splint's leading edge, counted too (seed 7:
// one shed tuber counted by the five clamps that passed it): the "old" column below is that rule.
TEST(PickupFingerGeometry, ReadOutCountsOnlyWhatTheClampHolds) {
    const scene::Scene s = default_scene();
    const auto g = build(s);
    const meters::Pocket& pk = g.pockets.at(0);
    ASSERT_TRUE(pk.hold.has_value());
    const meters::PocketHold& h = *pk.hold;
    const double width = 1e-3 * s.analytic.pickup_finger.geometry.splint_width_mm;
    const double length = 1e-3 * s.analytic.pickup_finger.geometry.splint_length_mm;
    const double gap_min = 1e-3 * s.splint_gaps.min_mm;
    const double rho = 1e-3 * dimension(g, "pocket_centre_off_disc_mm");
    EXPECT_NEAR(h.half_across_m, 0.5 * width, 1e-12);
    EXPECT_NEAR(h.half_along_m, 0.5 * length, 1e-12);
    EXPECT_NEAR(h.normal_to_m - h.normal_from_m, gap_min, 1e-12);
    EXPECT_NEAR(h.normal.dot(g.rotor.dir), 1.0, 1e-12);
    EXPECT_EQ(g.parts.at(static_cast<std::size_t>(h.holder_part)).name, "splint_00");
    const Eigen::Vector3d radial =
        Eigen::Vector3d(pk.centre_m.x(), 0.0, pk.centre_m.z()).normalized();
    EXPECT_NEAR(h.along.dot(radial), 1.0, 1e-12);
    // Clamp 0 at the read-out; points placed in the disc's t = 0 frame around its pocket centre.
    const double t = std::fmod(g.readout_rad - pk.phase0_rad + 4.0 * kPi, 2.0 * kPi) /
                     std::fabs(g.rotor.omega_rad_s);
    const geometry::Pose pose = g.parts[0].motion.pose(t);
    const auto at = [&](double across, double along, double off_face) {
        return pose.apply(pk.centre_m + across * h.across + along * h.along +
                          (off_face - rho) * h.normal);
    };
    const auto old_rule = [&](const Eigen::Vector3d& p) {
        return (p - pose.apply(pk.centre_m)).norm() <= pk.capture_radius_m;
    };
    const double r_pitch = 1e-3 * dimension(g, "splint_pitch_circle_radius_mm");
    const double r_out = r_pitch + 0.5 * length;
    const double shut = 0.0, holding = 0.04; // the splint's opening: shut, 40 mm on a tuber
    // Held: on the disc face under the splint, at its centre and near its outer corner.
    const Eigen::Vector3d held = at(0.0, 0.0, rho), corner = at(0.45 * width, 0.45 * length, rho);
    EXPECT_TRUE(meters::pocket_contains(pk, pose, holding, held));
    EXPECT_TRUE(meters::pocket_contains(pk, pose, holding, corner));
    // Lodged by the housing's step 300 mm from the shaft (the seed-7 tuber), 14 mm beyond the
    // splints' outer ends (286 mm): in the capture sphere, not in the clamp.
    const Eigen::Vector3d lodged = at(0.0, 0.300 - r_pitch, rho);
    EXPECT_NEAR(0.300 - r_out, 0.014, 1e-9);
    EXPECT_TRUE(old_rule(lodged));
    EXPECT_FALSE(meters::pocket_contains(pk, pose, holding, lodged));
    // Lifted on the splint's leading edge: touching it from ahead, beside the splint.
    const Eigen::Vector3d on_edge = at(0.5 * width + 0.5 * rho, 0.0, rho);
    EXPECT_TRUE(old_rule(on_edge));
    EXPECT_FALSE(meters::pocket_contains(pk, pose, holding, on_edge));
    // On the splint's back: beyond its clamping face, whatever it is open.
    EXPECT_FALSE(meters::pocket_contains(pk, pose, shut, at(0.0, 0.0, gap_min + 0.5 * rho)));
    EXPECT_TRUE(old_rule(at(0.0, 0.0, gap_min + 0.5 * rho)));
    EXPECT_TRUE(meters::pocket_contains(pk, pose, holding, at(0.0, 0.0, gap_min + 0.5 * rho)));
    EXPECT_FALSE(
        meters::pocket_contains(pk, pose, holding, at(0.0, 0.0, gap_min + holding + 1e-4)));
    // Behind the disc face: never.
    EXPECT_FALSE(meters::pocket_contains(pk, pose, holding, at(0.0, 0.0, -1e-4)));
    // Clamp 1's hold at the same read-out holds none of clamp 0's tubers (the clamps' holds are
    // disjoint: one tuber never counts for two clamps at one time).
    const meters::Pocket& next = g.pockets.at(1);
    for (const Eigen::Vector3d& p : {held, corner})
        EXPECT_FALSE(meters::pocket_contains(next, pose, holding, p));
}

TEST(PickupFingerGeometry, EveryGeometryFieldChangesTheBuiltGeometry) {
    // Every field of $defs/pickup_finger/properties/geometry (schemas/scene.schema.json); none is
    // legitimately without effect.
    const scene::Scene base_scene = default_scene();
    const std::vector<double> base = fingerprint(build(base_scene));
    using Edit = std::function<void(scene::Scene&)>;
    const std::vector<std::pair<std::string, Edit>> edits = {
        {"disc_diameter_mm",
         [](auto& s) { s.analytic.pickup_finger.geometry.disc_diameter_mm = 520; }},
        {"clamps", [](auto& s) { s.analytic.pickup_finger.geometry.clamps = 9; }},
        {"splint_distance_mm",
         [](auto& s) { s.analytic.pickup_finger.geometry.splint_distance_mm = 150.0; }},
        {"splint_width_mm",
         [](auto& s) { s.analytic.pickup_finger.geometry.splint_width_mm = 38; }},
        {"splint_length_mm",
         [](auto& s) { s.analytic.pickup_finger.geometry.splint_length_mm = 80; }},
        {"clearing_shift_mm",
         [](auto& s) { s.analytic.pickup_finger.geometry.clearing_shift_mm = 12; }},
        {"guard_top_x_mm",
         [](auto& s) { s.analytic.pickup_finger.geometry.guard_top_x_mm = -120; }},
        {"guard_top_y_mm", [](auto& s) { s.analytic.pickup_finger.geometry.guard_top_y_mm = 100; }},
        {"clearing_release_angle_deg",
         [](auto& s) { s.analytic.pickup_finger.geometry.clearing_release_angle_deg = 35; }},
        {"spring_thickness_mm",
         [](auto& s) { s.analytic.pickup_finger.geometry.spring_thickness_mm = 0.6; }},
        {"spring_width_mm",
         [](auto& s) { s.analytic.pickup_finger.geometry.spring_width_mm = 30; }},
        {"spring_length_mm",
         [](auto& s) { s.analytic.pickup_finger.geometry.spring_length_mm = 90; }},
        {"clamp_length_mm",
         [](auto& s) { s.analytic.pickup_finger.geometry.clamp_length_mm = 210; }},
        {"spring_modulus_pa",
         [](auto& s) { s.analytic.pickup_finger.geometry.spring_modulus_pa = 200e9; }},
        {"splint_gap_min_mm", [](auto& s) { s.splint_gaps.min_mm = 25; }},
        {"splint_gap_fill_mm", [](auto& s) { s.splint_gaps.fill_mm = 62; }},
        {"splint_gap_drop_mm", [](auto& s) { s.splint_gaps.drop_mm = 75; }},
    };
    for (const auto& [field, edit] : edits) {
        scene::Scene s = base_scene;
        edit(s);
        auto g = meters::build_pickup_finger_geometry(s);
        ASSERT_TRUE(g.ok()) << field << ": " << g.error().message;
        EXPECT_NE(fingerprint(g.value()), base) << field << " does not reach the geometry";
    }
}

TEST(PickupFingerGeometry, RefusesGeometriesThatCannotBeBuilt) {
    const auto expect_error = [](const scene::Scene& s, const std::string& path) {
        auto g = meters::build_pickup_finger_geometry(s);
        ASSERT_FALSE(g.ok()) << path;
        EXPECT_EQ(g.error().code, ErrorCode::invalid_value);
        bool found = false;
        for (const auto& f : g.error().fields)
            found = found || f.path == path;
        EXPECT_TRUE(found) << path << " not named in: " << g.error().message;
    };
    const scene::Scene base = default_scene();
    {
        scene::Scene s = base; // 40 clamps: inner ends 34 mm apart, splints 35 wide
        s.analytic.pickup_finger.geometry.clamps = 40;
        expect_error(s, "/scene/geometry/splint_width_mm");
    }
    {
        scene::Scene s = base; // corner radii 15 + 20 need 35 mm
        s.analytic.pickup_finger.geometry.splint_width_mm = 30.0;
        expect_error(s, "/scene/geometry/splint_width_mm");
    }
    {
        scene::Scene s = base; // D beyond the 157 mm arc: splints off the disc
        s.analytic.pickup_finger.geometry.splint_distance_mm = 200.0;
        expect_error(s, "/scene/geometry/splint_distance_mm");
    }
    {
        scene::Scene s = base; // guard top in the clamps' path
        s.analytic.pickup_finger.geometry.guard_top_x_mm = -200.0;
        expect_error(s, "/scene/geometry/guard_top_x_mm");
    }
    {
        scene::Scene s = base;
        s.splint_gaps.fill_mm = 20.0;
        expect_error(s, "/scene/geometry/splint_gap_fill_mm");
    }
    {
        scene::Scene s = base; // a 400 mm splint reaches the shaft
        s.analytic.pickup_finger.geometry.splint_length_mm = 400.0;
        expect_error(s, "/scene/geometry/splint_length_mm");
    }
}

} // namespace

namespace {

// The clamp force comes from DEM contacts: a whole tuber (volume-equivalent sphere, 44 mm) is put
// against the disc, moving with it, under a splint that is closing (gap 47 mm at delta 35.7 deg,
// S2); the cam closes the splint on it, the
// leaf spring holds it up the rising side, through the clearing strokes and over the top (the
// splint rests on the tuber, the contact carrying preload + stiffness x opening), and the cam
// opens it at the drop. Only the disc and that splint are walls; potato intrinsic values of the
// material table (already soft, G 2 MPa), contact parameters assumed (e 0.4, mu 0.5, rolling
// 0.05).
TEST(PickupFingerGeometry, DemSplintClampsATuberAndDropsIt) {
    const auto g = build(default_scene());
    const double mm = 1e-3;
    const std::size_t k = 9; // theta 228 deg at t = 0: just after the drop, settling to 60 mm
    const auto& pocket = g.pockets[k];
    const auto& splint = g.parts[1 + k];
    const auto& sp = *splint.spring;
    const double omega = g.rotor.omega_rad_s;
    const auto time_at_theta = [&](double theta_deg) {
        return std::fmod(theta_deg * kDeg - pocket.phase0_rad + 4.0 * kPi, 2.0 * kPi) / omega;
    };

    const scene::MaterialRecord* potato = scene::find_material("potato cut seed tuber");
    ASSERT_NE(potato, nullptr);
    dem::MaterialTable mats;
    const auto mt =
        mats.add({"potato", potato->density_kg_m3, potato->shear_modulus_pa, potato->poisson});
    const auto mw = mats.add({"steel", 7850.0, 7.9e10, 0.3});
    const auto mh = mats.add({"hdpe", 950.0, 3.5e8, 0.42});
    for (auto m : {mt, mw, mh})
        mats.set_pair(mt, m, {0.4, 0.5, 0.05});
    const double radius = 0.5 * std::cbrt(49.5 * 44.2 * 38.9) * mm;
    const dem::SimulationConfig cfg =
        meters::test::probe_config(g, 0.15 * dem::rayleigh_time_s(radius, mats.material(mt)), 2.0);
    auto sim = dem::Simulation::create(cfg, mats);
    ASSERT_TRUE(sim.ok()) << sim.error().message;
    dem::WallOptions disc;
    disc.name = "disc";
    disc.material = mw;
    disc.motion = g.parts[0].motion;
    ASSERT_TRUE(sim->add_mesh(g.parts[0].mesh, disc).ok());
    dem::WallOptions so;
    so.name = splint.name;
    so.material = mh;
    so.motion = splint.motion;
    so.spring = meters::test::critically_damped_spring(sp);
    auto sw = sim->add_mesh(splint.mesh, so);
    ASSERT_TRUE(sw.ok()) << sw.error().message;

    // The splint empty to the filling dwell (delta 25 deg, gap 60 mm), then into the closing.
    auto run = sim->run_for(time_at_theta(250.0));
    ASSERT_TRUE(run.ok()) << run.error().message;
    EXPECT_NEAR(sim->wall_opening_m(*sw), 40.0 * mm, 0.5 * mm);
    run = sim->run_for(time_at_theta(260.7) - sim->time_s());
    ASSERT_TRUE(run.ok()) << run.error().message;
    // Closing under the spring alone (force-closed): the 2 N preload cannot give the 77 g clamp
    // the cam's closing acceleration, so the splint trails the cam (gap about 54 mm, cam 47 mm).
    EXPECT_GT(sim->wall_opening_m(*sw), sp.cam.displacement_m(35.7 * kDeg));
    EXPECT_LT(sim->wall_opening_m(*sw), 40.0 * mm);
    const auto pocket_at = [&](double t) {
        return Eigen::Vector3d(g.parts[0].motion.pose(t).apply(pocket.centre_m));
    };
    Eigen::Vector3d start = pocket_at(sim->time_s());
    start.y() = -(radius + 0.5 * mm); // against the disc face (the splints stand at -y)
    auto tuber =
        sim->add_sphere({radius, mt, start, g.parts[0].motion.velocity_at(sim->time_s(), start),
                         Eigen::Vector3d::Zero()});
    ASSERT_TRUE(tuber.ok());

    const double t0 = sim->time_s();
    // (Not at the clearing rollers, 20..40 deg: their fast strokes lift the splint off the tuber
    // for a moment, the spring being too weak to follow them.)
    for (double theta : {300.0, 90.0, 130.0, 180.0}) {
        const double t =
            t0 + std::fmod(time_at_theta(theta) - time_at_theta(260.7) + 2.0 * 2.0 * kPi / omega,
                           2.0 * kPi / omega);
        run = sim->run_for(t - sim->time_s());
        ASSERT_TRUE(run.ok()) << run.error().message;
        ASSERT_TRUE(sim->alive(*tuber)) << "lost by " << theta << " deg";
        const double d = (sim->position(*tuber) - pocket_at(sim->time_s())).norm();
        const double opening = sim->wall_opening_m(*sw);
        double force = 0.0;
        for (const auto& c : sim->contacts())
            if (c.wall.valid() && c.wall.value == sw->value)
                force += c.normal_force_n;
        std::printf("theta %5.1f deg: tuber %.1f mm from the pocket centre, splint gap %.1f mm, "
                    "splint force %.3f N (spring %.3f N)\n",
                    theta, d / mm, 20.0 + opening / mm, force,
                    sp.preload_n + sp.stiffness_n_m * opening);
        EXPECT_LT(d, pocket.capture_radius_m) << theta;
        EXPECT_NEAR(20.0 * mm + opening, 2.0 * radius, 3.0 * mm) << theta; // gap = tuber size
        EXPECT_NEAR(force, sp.preload_n + sp.stiffness_n_m * opening, 0.05 * sp.preload_n) << theta;
    }
    // The drop (delta 340..350, theta 205..215): the cam opens the splint to 70 mm and the
    // tuber goes.
    const auto after_t0 = [&](double theta_deg) {
        return t0 + std::fmod((theta_deg - 260.7) * kDeg + 4.0 * kPi, 2.0 * kPi) / omega;
    };
    run = sim->run_for(after_t0(217.0) - sim->time_s());
    ASSERT_TRUE(run.ok()) << run.error().message;
    EXPECT_GT(sim->wall_opening_m(*sw), 45.0 * mm);
    run = sim->run_for(after_t0(245.0) - sim->time_s());
    ASSERT_TRUE(run.ok()) << run.error().message;
    // Out of the capture sphere (the splint's half-diagonal and a tuber radius): no read-out
    // would count it.
    const double left_by =
        sim->alive(*tuber) ? (sim->position(*tuber) - pocket_at(sim->time_s())).norm() : 1.0;
    EXPECT_GT(left_by, pocket.capture_radius_m) << "the tuber is still in the clamp after the drop";
}

} // namespace

namespace {

// The disc and splint 9 of a built meter in an engine of their own (whole tubers as
// volume-equivalent 44 mm spheres, steel disc, HDPE-covered splint on its critically damped
// spring, rocking if asked), run to theta 260.7 deg where the splint is about to close: the rig of
// the clamp tests below. centre and er are the pocket's centre and radial direction then.
struct ClampRig {
    static constexpr std::size_t k = 9;
    meters::MeterGeometry g;
    dem::MaterialTable mats;
    dem::MaterialIdx tuber_material{};
    double tuber_radius_m = 0.5 * std::cbrt(49.5 * 44.2 * 38.9) * 1e-3;
    double omega = 0.0;
    Result<dem::Simulation> sim = Error{ErrorCode::invalid_value, "not built", {}};
    Result<dem::WallIdx> splint_wall = Error{ErrorCode::invalid_value, "not built", {}};
    double t_in = 0.0;
    Eigen::Vector3d centre = Eigen::Vector3d::Zero(), er = Eigen::Vector3d::Zero();
};

ClampRig clamp_rig(const scene::Scene& s, bool rocking) {
    ClampRig rig;
    rig.g = build(s);
    const auto& g = rig.g;
    const auto& pocket = g.pockets[ClampRig::k];
    const auto& splint = g.parts[1 + ClampRig::k];
    rig.omega = g.rotor.omega_rad_s;
    const scene::MaterialRecord* potato = scene::find_material("potato cut seed tuber");
    const auto mt =
        rig.mats.add({"potato", potato->density_kg_m3, potato->shear_modulus_pa, potato->poisson});
    const auto mw = rig.mats.add({"steel", 7850.0, 7.9e10, 0.3});
    const auto mh = rig.mats.add({"hdpe", 950.0, 3.5e8, 0.42});
    for (auto m : {mt, mw, mh})
        rig.mats.set_pair(mt, m, {0.4, 0.5, 0.05});
    rig.tuber_material = mt;
    const dem::SimulationConfig cfg = meters::test::probe_config(
        g, 0.15 * dem::rayleigh_time_s(rig.tuber_radius_m, rig.mats.material(mt)), 2.0);
    rig.sim = dem::Simulation::create(cfg, rig.mats);
    EXPECT_TRUE(rig.sim.ok());
    if (!rig.sim.ok())
        return rig;
    auto& sim = rig.sim;
    dem::WallOptions disc;
    disc.name = "disc";
    disc.material = mw;
    disc.motion = g.parts[0].motion;
    EXPECT_TRUE(sim->add_mesh(g.parts[0].mesh, disc).ok());
    dem::WallOptions so;
    so.name = splint.name;
    so.material = mh;
    so.motion = splint.motion;
    so.spring = meters::test::critically_damped_spring(*splint.spring);
    if (rocking)
        so.rocking = splint.spring->rocking;
    rig.splint_wall = sim->add_mesh(splint.mesh, so);
    EXPECT_TRUE(rig.splint_wall.ok())
        << (rig.splint_wall.ok() ? "" : rig.splint_wall.error().message);
    if (!rig.splint_wall.ok())
        return rig;
    const double t_close =
        std::fmod(260.7 * kDeg - pocket.phase0_rad + 4.0 * kPi, 2.0 * kPi) / rig.omega;
    EXPECT_TRUE(sim->run_for(t_close).ok());
    rig.t_in = sim->time_s();
    rig.centre = g.parts[0].motion.pose(rig.t_in).apply(pocket.centre_m);
    rig.er = Eigen::Vector3d(rig.centre.x(), 0.0, rig.centre.z()).normalized();
    return rig;
}

// The clearing tilt sheds the second of two tubers clamped side by side along the splint (the
// dem_coarse runs' commonest multiple): the same disc-and-one-splint scene as above, two whole
// tubers (volume-equivalent spheres, 44 mm) against the disc face 22.5 mm either side of the
// splint's mid-length as the splint closes on them. Through the three clearing strokes the outer
// end lifts 4.75 mm off its tuber, which falls away; the inner one stays clamped. With the
// clearing shift 0 (no tilt) the splint carries both over the top: the test fails without the
// mechanism.
struct TwoTuberPass {
    int clamped_after_clearing = 0; // tubers touching the splint at theta 90 deg
    int in_clamp_at_130 = 0;        // tubers within the pocket's capture radius at theta 130
};

TwoTuberPass two_tubers_through_clearing(double clearing_shift_mm) {
    scene::Scene s = default_scene();
    s.analytic.pickup_finger.geometry.clearing_shift_mm = clearing_shift_mm;
    ClampRig rig = clamp_rig(s, false);
    TwoTuberPass out;
    if (!rig.sim.ok() || !rig.splint_wall.ok())
        return out;
    const auto& g = rig.g;
    const auto& pocket = g.pockets[ClampRig::k];
    auto& sim = rig.sim;
    const auto& sw = rig.splint_wall;
    const double mm = 1e-3, radius = rig.tuber_radius_m, omega = rig.omega, t_in = rig.t_in;
    const Eigen::Vector3d centre = rig.centre, er = rig.er;
    std::vector<dem::BodyId> tubers;
    for (double side : {-1.0, 1.0}) {
        Eigen::Vector3d at = centre + side * 22.5 * mm * er;
        at.y() = -(radius + 0.5 * mm);
        auto b =
            sim->add_sphere({radius, rig.tuber_material, at,
                             g.parts[0].motion.velocity_at(t_in, at), Eigen::Vector3d::Zero()});
        EXPECT_TRUE(b.ok());
        if (b.ok())
            tubers.push_back(*b);
    }
    const auto run_to = [&](double theta_deg) {
        const double t =
            t_in + std::fmod((theta_deg - 260.7) * kDeg + 4.0 * kPi, 2.0 * kPi) / omega;
        auto r = sim->run_for(t - sim->time_s());
        EXPECT_TRUE(r.ok()) << (r.ok() ? "" : r.error().message);
    };
    // Both are clamped before the clearing zone.
    run_to(10.0);
    int before = 0;
    for (const auto& c : sim->contacts())
        before += c.wall.valid() && c.wall.value == sw->value ? 1 : 0;
    EXPECT_EQ(before, 2) << "both tubers clamped on the rising side";
    run_to(90.0);
    for (const auto& c : sim->contacts())
        out.clamped_after_clearing += c.wall.valid() && c.wall.value == sw->value ? 1 : 0;
    run_to(130.0);
    const Eigen::Vector3d pocket_now = g.parts[0].motion.pose(sim->time_s()).apply(pocket.centre_m);
    for (const auto b : tubers)
        out.in_clamp_at_130 +=
            sim->alive(b) && (sim->position(b) - pocket_now).norm() < pocket.capture_radius_m ? 1
                                                                                              : 0;
    std::printf("clearing shift %.1f mm: %d tubers against the splint at 10 deg, %d at 90 deg, %d "
                "in the clamp at 130 deg\n",
                clearing_shift_mm, before, out.clamped_after_clearing, out.in_clamp_at_130);
    return out;
}

TEST(PickupFingerGeometry, DemClearingTiltShedsTheSecondOfTwoTubers) {
    const TwoTuberPass tilted = two_tubers_through_clearing(9.5);
    EXPECT_EQ(tilted.clamped_after_clearing, 1);
    EXPECT_EQ(tilted.in_clamp_at_130, 1);
    const TwoTuberPass flat = two_tubers_through_clearing(0.0);
    EXPECT_EQ(flat.clamped_after_clearing, 2);
    EXPECT_EQ(flat.in_clamp_at_130, 2);
}

} // namespace

namespace {

// The splint rocks on its leaf spring about the radial line through its crank-arm attachment:
// every splint carries a rocking whose stiffness is the leaf spring's end-moment stiffness E I / l2
// (computed here from the beam, not from the builder), its pivot on the splint's centre line 3 mm
// behind the clamping face (the 1 mm cover and the 2 mm plate), its axis along the splint.
TEST(PickupFingerGeometry, SplintsRockOnTheLeafSpring) {
    const scene::Scene s = default_scene();
    const auto g = build(s);
    const auto& pg = s.analytic.pickup_finger.geometry;
    const double ei = pg.spring_modulus_pa * 1e-3 * pg.spring_width_mm *
                      std::pow(1e-3 * pg.spring_thickness_mm, 3) / 12.0;
    const double k = ei / (1e-3 * pg.spring_length_mm);
    EXPECT_NEAR(k, 0.859, 0.002); // 65Mn 0.5 x 32 x 80
    const double gap_min = 1e-3 * s.splint_gaps.min_mm;
    for (std::size_t c = 0; c < g.pockets.size(); ++c) {
        const auto& p = g.parts[1 + c];
        ASSERT_TRUE(p.spring && p.spring->rocking) << p.name;
        const auto& r = *p.spring->rocking;
        EXPECT_NEAR(r.stiffness_nm_rad, k, 1e-9 * k) << p.name;
        const double th = g.pockets[c].phase0_rad;
        const double rp = 1e-3 * dimension(g, "splint_pitch_circle_radius_mm");
        const Eigen::Vector3d pivot(rp * std::cos(th), -(gap_min + 3e-3), rp * std::sin(th));
        EXPECT_LT((r.pivot_m - pivot).norm(), 1e-9) << p.name;
        EXPECT_LT((r.axis - Eigen::Vector3d(std::cos(th), 0.0, std::sin(th))).norm(), 1e-9);
        // plate 35 x 72 x 2 mm steel and 1 mm HDPE cover about the pivot: ~4.3e-6 kg m^2
        EXPECT_NEAR(r.inertia_kg_m2, 4.3e-6, 0.2e-6);
        EXPECT_GT(r.damping_nm_s_rad, 0.0);
    }
}

// One tuber clamped in the disc-and-one-splint rig of the tests above, at a tangential offset
// from the splint's centre line, carried up the rising side to theta 300 deg (before the
// clearing rollers).
struct RockedClamp {
    double psi_rad = 0.0;        // the splint's rocking angle
    double moment_nm = 0.0;      // the tuber's torque on the splint about the pivot axis
    double force_n = 0.0;        // the splint's normal force on the tuber
    double spring_force_n = 0.0; // preload + stiffness x opening
    double stiffness_nm_rad = 0.0;
};

RockedClamp clamp_one_tuber(double tangential_offset_m) {
    ClampRig rig = clamp_rig(default_scene(), true);
    RockedClamp out;
    if (!rig.sim.ok() || !rig.splint_wall.ok())
        return out;
    const auto& g = rig.g;
    const auto& splint = g.parts[1 + ClampRig::k];
    auto& sim = rig.sim;
    const auto& sw = rig.splint_wall;
    const double mm = 1e-3, radius = rig.tuber_radius_m, omega = rig.omega, t_in = rig.t_in;
    const Eigen::Vector3d centre = rig.centre, er = rig.er;
    const Eigen::Vector3d et = Eigen::Vector3d::UnitY().cross(er); // along the disc's turn
    Eigen::Vector3d at = centre + tangential_offset_m * et;
    at.y() = -(radius + 0.5 * mm);
    EXPECT_TRUE(sim->add_sphere({radius, rig.tuber_material, at,
                                 g.parts[0].motion.velocity_at(t_in, at), Eigen::Vector3d::Zero()})
                    .ok());
    const double t = t_in + std::fmod((300.0 - 260.7) * kDeg + 4.0 * kPi, 2.0 * kPi) / omega;
    auto r = sim->run_for(t - sim->time_s());
    EXPECT_TRUE(r.ok()) << (r.ok() ? "" : r.error().message);
    out.psi_rad = sim->wall_rocking_angle_rad(*sw);
    out.stiffness_nm_rad = splint.spring->rocking->stiffness_nm_rad;
    out.spring_force_n =
        splint.spring->preload_n + splint.spring->stiffness_n_m * sim->wall_opening_m(*sw);
    // the pivot and the axis where the splint is now (its pose includes the rocking, which
    // leaves both in place)
    const auto pose = sim->wall_pose(*sw);
    const Eigen::Vector3d pivot = pose.apply(splint.spring->rocking->pivot_m);
    const Eigen::Vector3d axis =
        g.parts[0].motion.pose(sim->time_s()).rotate(splint.spring->rocking->axis);
    for (const auto& c : sim->contacts())
        if (c.wall.valid() && c.wall.value == sw->value) {
            out.force_n += c.normal_force_n;
            out.moment_nm += (c.point_m - pivot).cross(-c.force_on_a_n).dot(axis);
        }
    std::printf("tuber %.1f mm off the splint's centre line: psi %.4f rad, moment %.4f N m, "
                "splint force %.3f N (spring %.3f N)\n",
                tangential_offset_m / mm, out.psi_rad, out.moment_nm, out.force_n,
                out.spring_force_n);
    return out;
}

// A tuber under the splint's centre takes the clamp force without turning it; one caught at the
// splint's side edge (its centre 6.5 mm beyond the 35 mm width, where the dem_coarse runs catch
// the extras) turns it until the leaf spring balances the tuber's moment, psi = M / k, the edge
// giving way by psi x 17.5 mm. (Before the splint rocked the angle was 0 whatever the load.)
TEST(PickupFingerGeometry, DemEdgeTuberRocksTheSplintCentredOneDoesNot) {
    const RockedClamp centred = clamp_one_tuber(0.0);
    const RockedClamp edge = clamp_one_tuber(24.0e-3);
    EXPECT_NEAR(centred.force_n, centred.spring_force_n, 0.05 * centred.spring_force_n);
    EXPECT_NEAR(edge.force_n, edge.spring_force_n, 0.05 * edge.spring_force_n);
    EXPECT_LT(std::abs(centred.psi_rad), 0.1 * std::abs(edge.psi_rad));
    EXPECT_GT(std::abs(edge.psi_rad), 0.03);
    EXPECT_NEAR(edge.psi_rad, edge.moment_nm / edge.stiffness_nm_rad,
                0.03 * std::abs(edge.psi_rad));
}

} // namespace

namespace {

// Where a tuber dropped into the seed box behind the splints' reach comes to rest: the housing,
// its sloped floor and the front cover of the built meter, the disc face standing still, one
// whole tuber (volume-equivalent sphere) let go at the bottom against the cover. Its final
// distance off the disc face (m).
double tuber_rest_off_disc_m(const meters::MeterGeometry& g) {
    const scene::MaterialRecord* potato = scene::find_material("potato cut seed tuber");
    dem::MaterialTable mats;
    const auto mt =
        mats.add({"potato", potato->density_kg_m3, potato->shear_modulus_pa, potato->poisson});
    const auto mw = mats.add({"steel", 7850.0, 7.9e10, 0.3});
    mats.set_pair(mt, mt, {0.4, 0.5, 0.05});
    mats.set_pair(mt, mw, {0.4, 0.5, 0.05});
    const double radius = 0.5 * std::cbrt(49.5 * 44.2 * 38.9) * 1e-3;
    auto sim = dem::Simulation::create(
        meters::test::probe_config(g, 0.15 * dem::rayleigh_time_s(radius, mats.material(mt)), 2.0),
        mats);
    EXPECT_TRUE(sim.ok());
    if (!sim.ok())
        return -1.0;
    for (const char* name : {"disc", "housing", "cover"}) {
        const meters::MeterPart* p = part(g, name);
        EXPECT_NE(p, nullptr) << name;
        if (!p)
            return -1.0;
        dem::WallOptions w;
        w.name = name;
        w.material = mw;
        EXPECT_TRUE(sim->add_mesh(p->mesh, w).ok()) << name;
    }
    const double depth = 1e-3 * dimension(g, "box_depth_mm");
    const double r_housing = 1e-3 * dimension(g, "housing_radius_mm");
    const double feed = 1e-3 * dimension(g, "box_floor_slope_from_mm");
    // Against the cover, just over the floor there (the level floor: the housing's radius).
    const double off = depth - radius - 1e-3;
    const double floor_r =
        off > feed
            ? r_housing - (off - feed) *
                              (r_housing - 1e-3 * dimension(g, "housing_radius_at_cover_mm")) /
                              (depth - feed)
            : r_housing;
    const Eigen::Vector3d start(0.0, -off, -(floor_r - radius - 2e-3));
    auto tuber =
        sim->add_sphere({radius, mt, start, Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero()});
    EXPECT_TRUE(tuber.ok());
    if (!tuber.ok())
        return -1.0;
    auto ran = sim->run_for(1.5);
    EXPECT_TRUE(ran.ok()) << (ran.ok() ? "" : ran.error().message);
    return sim->alive(*tuber) ? -sim->position(*tuber).y() : -1.0;
}

} // namespace

// The seed box's floor rises towards the front cover at 45 deg behind the splints' reach, so a
// tuber lying at the back of the box runs down to the disc face, where the clamps open in the
// mass. (With the cover two tubers behind the open splint and a level floor the splints swept
// the tubers in front of them away, the mass settled behind their reach and half the clamps came
// up empty.) The same tuber on the old level floor stays against the cover: the test fails
// without the slope.
TEST(PickupFingerGeometry, DemSlopedFloorRunsTubersDownToTheDiscFace) {
    const auto g = build(default_scene());
    const double feed = 1e-3 * dimension(g, "box_floor_slope_from_mm");
    const double depth = 1e-3 * dimension(g, "box_depth_mm");
    EXPECT_NEAR(dimension(g, "housing_radius_at_cover_mm"),
                dimension(g, "housing_radius_mm") - 1e3 * (depth - feed), 1e-6);
    EXPECT_NEAR(1e3 * feed, default_scene().splint_gaps.drop_mm + 10.0, 1e-9);
    // The housing's vertices reach the cover only on the cone's back rim.
    const meters::MeterPart* housing = part(g, "housing");
    ASSERT_NE(housing, nullptr);
    double r_at_cover = 0.0;
    for (const auto& v : housing->mesh.vertices()) {
        const double theta = theta_of(v) / kDeg;
        if (std::fabs(-v.y() - depth) < 1e-9 && theta > -100.0 && theta < -80.0)
            r_at_cover = std::max(r_at_cover, std::hypot(v.x(), v.z()));
    }
    EXPECT_NEAR(1e3 * r_at_cover, dimension(g, "housing_radius_at_cover_mm"), 1.0);

    const double rest = tuber_rest_off_disc_m(g);
    const double radius = 0.5 * std::cbrt(49.5 * 44.2 * 38.9) * 1e-3;
    std::printf("tuber let go %.1f mm off the disc face rests %.1f mm off it (slope from %.1f)\n",
                1e3 * (depth - radius - 1e-3), 1e3 * rest, 1e3 * feed);
    EXPECT_GT(rest, 0.0) << "tuber lost";
    EXPECT_LT(rest, feed) << "the tuber stayed behind the splints' reach";
}

// Above the seed mass on the rising side no tuber lying on the housing is within a splint's
// reach: from the horizontal to the top (theta 0..90 deg) the housing stands at least the
// splints' outer ends and the largest tuber (mean + 2 sd of the longest class) from the shaft,
// and below the horizontal it widens monotonically from the seed mass's level. With the shell
// 5 mm outside the splints' ends everywhere (before) a tuber lying on it sat in the corner of the
// shell, the disc face and a splint's leading edge and was carried through the clearing strokes
// over the top: whole-meter dem_coarse at 50 spacings, seeds 1-2, 37.5 / 35.6 % of the read-outs
// held two or more tubers (8.6-17.9 % over seeds 1-4 with the stand-off). Fails before: the
// housing's vertices there are 291 mm from the shaft.
TEST(PickupFingerGeometry, RisingSideHousingStandsOffBeyondTheSplintsReach) {
    const scene::Scene s = default_scene();
    const auto g = build(s);
    const double tuber_max_m = largest_tuber_m(s);
    const double r_out = splint_outer_end_m(g, s);
    const meters::MeterPart* housing = part(g, "housing");
    ASSERT_NE(housing, nullptr);
    const double from_deg = dimension(g, "housing_standoff_from_deg");
    EXPECT_LT(from_deg, 0.0);
    EXPECT_GT(from_deg, -90.0);
    double nearest_above = 1.0, r_prev = 0.0, theta_prev = -1e9;
    int on_spiral = 0;
    std::vector<std::pair<double, double>> spiral; // (theta, radius) on the disc face's rim
    for (const auto& v : housing->mesh.vertices()) {
        const double theta = theta_of(v) / kDeg, rho = std::hypot(v.x(), v.z());
        if (std::fabs(v.y()) > 1e-9 || rho < r_out + 0.5e-3)
            continue; // the cylinder's rim on the disc face only (not the frame plate's inner edge)
        if (theta >= 0.0 && theta < 89.0)
            nearest_above = std::min(nearest_above, rho);
        if (theta > from_deg + 1e-6 && theta < 0.0)
            spiral.push_back({theta, rho});
    }
    std::sort(spiral.begin(), spiral.end());
    for (const auto& [theta, rho] : spiral) {
        if (rho > 1e-3 * dimension(g, "housing_radius_mm") + 0.5e-3 && rho < r_out + tuber_max_m)
            ++on_spiral;
        if (theta > theta_prev + 1e-9) {
            EXPECT_GE(rho, r_prev - 1e-9) << "the floor narrows again at " << theta << " deg";
        }
        r_prev = std::max(r_prev, rho);
        theta_prev = theta;
    }
    std::printf("housing above the mass: from %.1f deg, nearest %.1f mm at 0..89 deg (splints' "
                "ends %.1f mm, largest tuber %.1f mm), %d rim vertices on the spiral\n",
                from_deg, 1e3 * nearest_above, 1e3 * r_out, 1e3 * tuber_max_m, on_spiral);
    EXPECT_GE(nearest_above, r_out + tuber_max_m);
    EXPECT_NEAR(1e3 * nearest_above, dimension(g, "housing_standoff_radius_mm"), 1e-6);
    EXPECT_GT(on_spiral, 3) << "the shell widens gradually (a floor back into the box)";
}

// Over the top to the drop (the carrying channel, theta 90..205 deg) a clamped tuber lies with its
// centre anywhere over the splint, so the housing stands at least the splints' outer ends and half
// the largest tuber from the shaft there, and the front cover reaches past it. With the channel at
// the box's 291 mm (before: the splints' ends and 5 mm) the step back from the stand-off at the top
// struck the tubers held in the splint's outer half out of their clamps (dem_coarse seed 7: held
// 20-30 mm outwards of the splint centre, lost at 92-104 deg, read out empty). Fails before: the
// channel's rim vertices are 291 mm from the shaft against 313.7 mm.
TEST(PickupFingerGeometry, CarryingChannelPassesATuberHeldAtTheSplintsOuterEnd) {
    const scene::Scene s = default_scene();
    const auto g = build(s);
    const double tuber_max_m = largest_tuber_m(s);
    const double r_out = splint_outer_end_m(g, s);
    const double open_deg = dimension(g, "drop_opening_start_deg");
    const meters::MeterPart* housing = part(g, "housing");
    const meters::MeterPart* cover = part(g, "cover");
    ASSERT_NE(housing, nullptr);
    ASSERT_NE(cover, nullptr);
    double nearest = 1.0;
    int rim = 0;
    for (const auto& v : housing->mesh.vertices()) {
        double theta = theta_of(v) / kDeg;
        theta = theta < 0.0 ? theta + 360.0 : theta;
        const double rho = std::hypot(v.x(), v.z());
        // the cylinder's rim on the disc face (not the frame plate's inner edge at the disc's rim)
        if (std::fabs(v.y()) > 1e-9 || rho < r_out + 0.5e-3 || theta < 91.0 ||
            theta > open_deg - 1.0)
            continue;
        nearest = std::min(nearest, rho);
        ++rim;
    }
    double cover_r = 0.0;
    for (const auto& v : cover->mesh.vertices())
        cover_r = std::max(cover_r, std::hypot(v.x(), v.z()));
    std::printf("carrying channel: nearest rim vertex %.1f mm (%d), splints' ends %.1f mm, half "
                "the largest tuber %.1f mm, cover to %.1f mm\n",
                1e3 * nearest, rim, 1e3 * r_out, 0.5e3 * tuber_max_m, 1e3 * cover_r);
    EXPECT_GT(rim, 10);
    EXPECT_GE(nearest, r_out + 0.5 * tuber_max_m);
    EXPECT_NEAR(1e3 * nearest, dimension(g, "carrying_channel_radius_mm"), 1e-6);
    EXPECT_GT(cover_r, nearest);
}

// Whether a wall of the part lies over the point (x, z) of the disc's plane at distance off_m off
// the disc face (a triangle in that plane whose projection holds the point).
bool covers(const meters::MeterPart& p, double off_m, double x, double z) {
    const auto& v = p.mesh.vertices();
    for (const auto& t : p.mesh.triangles()) {
        const Eigen::Vector3d &a = v[t[0]], &b = v[t[1]], &c = v[t[2]];
        if (std::fabs(a.y() + off_m) > 1e-9 || std::fabs(b.y() + off_m) > 1e-9 ||
            std::fabs(c.y() + off_m) > 1e-9)
            continue;
        const auto side = [&](const Eigen::Vector3d& p0, const Eigen::Vector3d& p1) {
            return (p1.x() - p0.x()) * (z - p0.z()) - (p1.z() - p0.z()) * (x - p0.x());
        };
        const double s0 = side(a, b), s1 = side(b, c), s2 = side(c, a);
        if ((s0 >= 0.0 && s1 >= 0.0 && s2 >= 0.0) || (s0 <= 0.0 && s1 <= 0.0 && s2 <= 0.0))
            return true;
    }
    return false;
}

// A tuber falls through the drop opening with the speed it had, an axial part included; the
// front cover (its face two tubers off the disc) and the frame plate behind the disc reach from
// the opening down to the outlet's top (the drop tube's mouth), so it cannot leave the scene
// axially between the opening and the outlet. Points 1 mm above the outlet's top, across the
// opening's span outside the cover's rim, lie under both walls. Before, the cover ended at its
// 323.7 mm rim (the outlet's top lies 295 mm below the shaft, up to 436 mm from it): 2 tubers
// over the 11 dem_coarse seeds left the scene there, uncounted (the test fails).
TEST(PickupFingerGeometry, DropChuteWallsReachTheOutletAcrossTheOpening) {
    const auto g = build(default_scene());
    const meters::MeterPart* housing = part(g, "housing");
    const meters::MeterPart* cover = part(g, "cover");
    ASSERT_NE(housing, nullptr);
    ASSERT_NE(cover, nullptr);
    const double depth = 1e-3 * dimension(g, "box_depth_mm");
    const double rim = 1e-3 * dimension(g, "front_cover_radius_mm");
    const double a0 = dimension(g, "drop_opening_start_deg") * kDeg;
    const double a1 = dimension(g, "box_wall_angle_deg") * kDeg;
    const double z = g.outlet.max.z() + 1e-3;
    int checked = 0, front = 0, back = 0;
    for (double x = g.outlet.min.x() + 1e-3; x < g.outlet.max.x(); x += 5e-3) {
        double a = std::atan2(z, x);
        a = a < 0.0 ? a + 2.0 * kPi : a;
        // inside the opening's span by 0.5 deg (the walls' arcs are 4 deg chords)
        if (std::hypot(x, z) <= rim + 1e-3 || a < a0 + 0.5 * kDeg || a > a1 - 0.5 * kDeg)
            continue;
        ++checked;
        front += covers(*cover, depth, x, z) ? 1 : 0;
        back += covers(*housing, 0.0, x, z) ? 1 : 0;
    }
    std::printf("drop chute: %d points on the outlet's top outside the cover's %.1f mm rim, %d "
                "under the cover, %d under the frame plate\n",
                checked, 1e3 * rim, front, back);
    EXPECT_GT(checked, 20);
    EXPECT_EQ(front, checked);
    EXPECT_EQ(back, checked);
}

// The clamp fills from the seed mass above it (devices.md: a tuber falls 2/3 of its size into the
// open splint), so the mass the feed keeps stands a largest tuber above the open splint's inner end
// where the slideway cam starts closing it (delta 30 deg), and the feed counts tubers up to there.
// Before, the mass was kept only up to the splints' inner ends at the bottom (z -214 mm against the
// open inner end's -206.7 mm at 255 deg): one layer of tubers on the housing.
TEST(PickupFingerGeometry, SeedMassStandsAboveTheOpenSplintWhereItStartsClosing) {
    const scene::Scene s = default_scene();
    const auto g = build(s);
    const double tuber_max_m = largest_tuber_m(s);
    const double close_start_deg = dimension(g, "clamp_closed_deg") - 15.0; // S2 spans 15 deg
    const double open_inner_z =
        1e-3 * dimension(g, "splint_inner_radius_mm") * std::sin(close_start_deg * kDeg);
    const double top = 1e-3 * dimension(g, "seed_pile_top_z_mm");
    std::printf("seed mass top %.1f mm, open splint's inner end at %.0f deg %.1f mm, largest tuber "
                "%.1f mm, feed counts to %.1f mm, keeps %d\n",
                1e3 * top, close_start_deg, 1e3 * open_inner_z, 1e3 * tuber_max_m,
                1e3 * g.seed_region.max.z(), g.seeds_to_keep);
    EXPECT_GE(top, open_inner_z + tuber_max_m - 1e-9);
    EXPECT_GE(g.seed_region.max.z(), top);
    EXPECT_GT(g.seed_source.min.z(), top) << "tubers are added above the mass";
}
