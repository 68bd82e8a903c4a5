#include "finger_spoon_layout.hpp"
#include "seed_population_sizes.hpp"

#include "sowsim/analytic/kinematics.hpp"
#include "sowsim/common/number_text.hpp"

#include <algorithm>
#include <cmath>
#include <string>

namespace sowsim::meters::detail::spoon {
namespace {

Error invalid(std::vector<std::string> paths, const std::string& message) {
    Error e{ErrorCode::invalid_value, message, {}};
    for (std::string& p : paths)
        e.fields.push_back({std::move(p), message});
    return e;
}

// Speed, seed sizes, zones, the groove and the cup as the scene gives them.
Result<void> read_inputs(const scene::Scene& scene, const GeometryOptions& options,
                         SpoonLayout& l) {
    const analytic::FingerSpoonParams& p = scene.analytic.finger_spoon;
    const analytic::FingerSpoonGeometry& g = p.geometry;
    l.params = &p;
    l.spheres_per_seed = options.spheres_per_seed;
    const analytic::OperatingValues op = analytic::operating_values(p.operating.point, g.spoons);
    if (!op.ok)
        return Error::at(ErrorCode::invalid_value, "/scene/operating", op.message);
    l.omega = 2.0 * kPi * op.meter_speed_rpm / 60.0;
    const PopulationSizes sizes = population_sizes(p.seeds);
    if (!(sizes.len_max_m > 0.0) || !(sizes.weights > 0.0))
        return Error::at(ErrorCode::invalid_value, "/scene/seeds",
                         "the seed population has no sized class");
    l.seed_len_max_m = sizes.len_max_m;
    l.seed_volume_m3 = sizes.mean_volume_m3;

    const double zones_deg =
        g.filling_zone_deg + g.clearing_zone_deg + g.guiding_zone_deg + g.dropping_zone_deg;
    if (zones_deg > 360.0 + 1e-6)
        return invalid({"/scene/geometry/filling_zone_deg", "/scene/geometry/clearing_zone_deg",
                        "/scene/geometry/guiding_zone_deg", "/scene/geometry/dropping_zone_deg"},
                       "the four zones add up to " + num4(zones_deg) +
                           " deg: they overlap around the plate (at most 360)");
    if (g.spoons < 1)
        return Error::at(ErrorCode::invalid_value, "/scene/geometry/spoons",
                         "the plate needs at least one spoon");

    const double arm_shift_mm = p.fill.gap_per_adjust * (p.operating.arc_arm_adjustment_mm - 12.0);
    auto groove_r = finger_groove(g.cam_segments, g.filling_zone_deg, arm_shift_mm);
    if (!groove_r.ok())
        return groove_r.take_error();
    l.groove = std::move(groove_r.value());

    l.r2 = 1e-3 * g.rotation_radius_mm;
    l.tilt = g.spoon_tilt_deg * kDeg;
    l.half_len = 0.5e-3 * g.clamping_depth_mm;  // a = L / 2
    l.cup_depth = 0.5e-3 * g.clamping_width_mm; // b = W / 2
    l.spoon_height = kSpoonHeightM;
    l.max_opening = 1e-3 * l.groove.max_opening_mm + l.cup_depth;
    // The moving spoon's face (see add_moving_spoon) where the seed is a clump, which is as thick
    // as the seed and enters the crescent between the spoons edge-on as the real seed does. The
    // one-sphere seed of dem_coarse (its mean extent, 5.7-9.0 mm by class) enters no 6.3 mm
    // crescent, so there the moving spoon keeps a flat face on the cup's major axis, which leaves
    // W / 2 = 3.6 mm at the cup's deepest point: thinner than any one-sphere seed, so it clamps
    // every one, and it lets them in through the open top. A clump default for dem_coarse instead
    // (5 spheres) took more than 89 CPU s for one 20-spacing job (one sphere: 13). A job asking
    // for 2 or 3 spheres gets the thickness clump (spheres of T, one_sphere_seed.hpp), which
    // enters the crescent edge-on, at ~10x the one sphere's CPU per simulated second (probe, 1 s:
    // 28.9 against 2.6 CPU s; dt 7.3 against 16.9 us from its 1.03 mm smallest sphere).
    l.face_follows_cup = options.spheres_per_seed > 1;
    l.closed_gap = l.face_follows_cup ? kClosedGapM : 0.0;
    l.pitch = 2.0 * kPi / g.spoons;
    return {};
}

// One spoon pair's radial and angular extents (cup and finger over its whole stroke).
Result<void> size_pair(SpoonLayout& l) {
    const analytic::FingerSpoonGeometry& g = l.params->geometry;
    double r_in = l.r2, r_out = l.r2, ang_lo = 0.0, ang_hi = 0.0;
    const SpoonFrame s = spoon_frame(l.frame, 0.0, l.r2, l.tilt, l.cup_depth);
    std::vector<Vec3> pts = cup_polyline(s, l.half_len, l.cup_depth);
    for (double open : {0.0, l.max_opening})
        for (double side : {-1.0, 1.0})
            pts.push_back(s.centre + side * l.half_len * s.u + (open + l.closed_gap) * s.v);
    for (const Vec3& q : pts) {
        r_in = std::min(r_in, l.frame.radius_of(q));
        r_out = std::max(r_out, l.frame.radius_of(q));
        ang_lo = std::min(ang_lo, l.frame.angle_of(q));
        ang_hi = std::max(ang_hi, l.frame.angle_of(q));
    }
    l.r_in = r_in;
    l.r_out = r_out;
    l.footprint = ang_hi - ang_lo + kHousingClearanceM / l.r2;
    if (l.footprint >= l.pitch)
        return invalid({"/scene/geometry/spoons", "/scene/geometry/rotation_radius_mm",
                        "/scene/geometry/clamping_depth_mm", "/scene/geometry/spoon_tilt_deg"},
                       std::to_string(g.spoons) +
                           " spoon pairs overlap around the plate: one "
                           "pair (spoon and its finger opened " +
                           num4(1e3 * l.max_opening) + " mm) spans " + num4(l.footprint / kDeg) +
                           " deg at R2 = " + num4(g.rotation_radius_mm) + " mm, the pitch is " +
                           num4(l.pitch / kDeg) + " deg");
    return {};
}

// Hub, housing, chamber, plate and cover around the spoon track.
//
// Seed room beside the spoon track: two seed lengths inside it (stripped seeds fall back there);
// none outside it, also in the chamber: a seed riding on the spoon's outer end would be pinched
// where a wider chamber steps (or ramps) back to the housing, as a first DEM run of the whole
// meter showed.
// With clump seeds each pair's outer end is closed by an end plate on the rotor (see the plate)
// and the housing stands half the smallest clump sphere's radius outside it. Clump spheres are
// the seed's thickness (1.2-5.4 mm for the maize classes' means -3 sd, the draw's lower bound)
// and a 2 mm band let them into it: a sphere whose centre lies outside the radius of the rotor
// edge that pushes it is driven into the housing (the normal points outwards) and was crushed
// there by the cup's tip or the groove-held finger's outer corner (probe, 3-sphere clump, 1 s: 8
// crushed at the pair's outer end, u 6.5-10.3 mm along the cup, against the plate, the finger or
// a seed caught the same way). No sphere's centre gets outside the end plate's radius, so the
// end plate's edges push every seed inwards. A band wider than the thickest seed instead
// (9.8 mm) let the seeds ride in it up to the brush, where 15 were crushed in 2 s. The one-sphere
// seeds (5.7 mm and more) never enter 2 mm.
Result<void> size_radii(SpoonLayout& l) {
    const analytic::FingerSpoonParams& p = *l.params;
    double thinnest_m = 1e9;
    for (const analytic::SeedClass& c : p.seeds.classes)
        thinnest_m =
            std::min(thinnest_m, 1e-3 * std::max(c.thickness_mm.mean - 3.0 * c.thickness_mm.sd,
                                                 0.3 * c.thickness_mm.mean));
    l.thinnest_m = thinnest_m;
    l.r_end_plate = l.r_out + kEndPlateOffsetM;
    l.r_housing =
        l.face_follows_cup ? l.r_end_plate + 0.25 * thinnest_m : l.r_out + kHousingClearanceM;
    l.r_hub = l.r_in - 2.0 * l.seed_len_max_m;
    l.r_chamber = l.r_housing;
    l.r_plate = l.r_chamber + 5e-3;
    l.cover_gap = l.spoon_height + l.seed_len_max_m;
    l.r_floor_cover =
        l.r_chamber - std::tan(kFloorSlopeDeg * kDeg) * (l.cover_gap - l.spoon_height);
    l.groove_outer_m = 1e-3 * (p.geometry.cam_base_radius_mm + l.groove.closed_travel_mm);
    if (l.r_hub <= 0.0)
        return invalid({"/scene/geometry/rotation_radius_mm"},
                       "R2 = " + num4(p.geometry.rotation_radius_mm) +
                           " mm leaves no hub inside the spoons (the seed channel would reach "
                           "the axis)");
    if (l.groove_outer_m >= l.r_hub)
        return invalid({"/scene/geometry/cam_base_radius_mm", "/scene/geometry/cam_segments"},
                       "the cam groove (base radius " + num4(p.geometry.cam_base_radius_mm) +
                           " mm + travel " + num4(l.groove.closed_travel_mm) +
                           " mm) reaches into the seed channel (hub wall at " +
                           num4(1e3 * l.r_hub) + " mm)");
    return {};
}

// Zone angles (filling centred at the bottom), the brush and the end wall's window.
void place_zones(SpoonLayout& l) {
    const analytic::FingerSpoonGeometry& g = l.params->geometry;
    l.fill_start = -0.5 * g.filling_zone_deg * kDeg;
    l.fill_end = l.fill_start + g.filling_zone_deg * kDeg;
    l.clear_end = l.fill_end + g.clearing_zone_deg * kDeg;
    l.guide_end = l.clear_end + g.guiding_zone_deg * kDeg;
    l.drop_end = l.guide_end + g.dropping_zone_deg * kDeg;
    l.brush_angle = l.fill_end + 0.25 * g.clearing_zone_deg * kDeg;
    l.window_lo = l.r_in - kWindowClearanceM;
    l.window_hi = l.r_out + kWindowClearanceM;
    l.window_top = l.spoon_height + kWindowClearanceM;
    // The brush lets a seed standing edge-on in the spoon pass (it may stand out of the spoon by
    // up to its length less the spoon height); a rigid bar lower pinched such a seed against
    // the spoon (whole-meter run with 17-sphere seeds: overlap guard at 0.54 s).
    l.brush_window_top = std::min(l.cover_gap, l.spoon_height + kBrushStandOutM);
    l.brush_give_m = l.seed_len_max_m; // a pinched seed pushes it this far at most
}

// The moving spoon as a steel shell (its face arc and its flat back) on the follower rod, its
// spring, and the read-out's capture sphere.
void size_follower(SpoonLayout& l) {
    const analytic::FingerSpoonParams& p = *l.params;
    double face_arc_m = 0.0;
    if (l.face_follows_cup) {
        const std::vector<Vec3> arc = cup_polyline(
            spoon_frame(l.frame, 0.0, l.r2, l.tilt, l.cup_depth), l.half_len, l.cup_depth);
        for (std::size_t i = 1; i < arc.size(); ++i)
            face_arc_m += (arc[i] - arc[i - 1]).norm();
    }
    l.follower_mass =
        kSteelDensity * ((2.0 * l.half_len + face_arc_m) * l.spoon_height * kFingerPlateThicknessM +
                         kFollowerRodAreaM2 * (l.r2 - 1e-3 * p.geometry.cam_base_radius_mm)) +
        kRollerMassKg;
    // What a spoon pair carries lies within its outline as it stands open over the filling zone:
    // the read-out counts seed centres within the farthest corner of that outline (the moving
    // spoon's end at the filling opening) of the cup's centroid. A sphere of L / 2 missed the
    // seeds the pair carries at its outer end, pressed against the housing by the moving spoon's
    // end (probe, seed 7: 6 of 21 counted releases, 8.1-8.7 mm from the centroid).
    l.capture_radius = std::hypot(l.half_len, 1e-3 * l.groove.filling_opening_mm + l.closed_gap +
                                                  4.0 * l.cup_depth / (3.0 * kPi));
    // Not printed: a soft spring whose force doubles over the groove's full stroke.
    l.stiffness = p.clamping.spring_force_n / (1e-3 * std::max(l.groove.max_opening_mm, 1.0));
}

} // namespace

SpoonFrame spoon_frame(const PlateFrame& f, double theta, double radius_m, double tilt_rad,
                       double cup_depth_m) {
    const Vec3 er = f.radial(theta), et = f.tangential(theta);
    SpoonFrame s;
    s.u = std::cos(tilt_rad) * er + std::sin(tilt_rad) * et;
    s.v = -std::sin(tilt_rad) * er + std::cos(tilt_rad) * et;
    // The seed rotates at R2: put the cup's centroid (4 b / 3 pi behind the axis) there.
    s.centre = f.origin + radius_m * er + 4.0 * cup_depth_m / (3.0 * kPi) * s.v;
    return s;
}

std::vector<Vec3> cup_polyline(const SpoonFrame& s, double half_length_m, double cup_depth_m) {
    std::vector<Vec3> pts;
    for (int i = 0; i <= kCupSegments; ++i) {
        const double phi = kPi + kPi * i / kCupSegments; // the v <= 0 half
        pts.push_back(s.centre + half_length_m * std::cos(phi) * s.u +
                      cup_depth_m * std::sin(phi) * s.v);
    }
    return pts;
}

double wrap_pi(double a) {
    a = std::fmod(a + kPi, 2.0 * kPi);
    if (a < 0.0)
        a += 2.0 * kPi;
    return a - kPi;
}

double wrap_2pi(double a) {
    a = std::fmod(a, 2.0 * kPi);
    return a < 0.0 ? a + 2.0 * kPi : a;
}

Result<SpoonLayout> spoon_layout(const scene::Scene& scene, const GeometryOptions& options) {
    SpoonLayout l;
    if (auto ok = read_inputs(scene, options, l); !ok)
        return ok.error();
    if (auto ok = size_pair(l); !ok)
        return ok.error();
    if (auto ok = size_radii(l); !ok)
        return ok.error();
    place_zones(l);
    size_follower(l);
    return l;
}

} // namespace sowsim::meters::detail::spoon
