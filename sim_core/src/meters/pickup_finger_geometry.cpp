// Pickup-finger (clamping splint) potato meter (devices.md §4) as walls for the DEM level.
//
// Frame: the study's (x, y) with the origin at the disc centre is world (x, z); the disc turns
// counter-clockwise in it (rotor axis -y), so a clamp rises on the +x side, where the clearing
// rollers throw extras off at theta in (0, 50 deg) towards the guard plate's top A. Splints stand
// on the -y side of the disc face (frame axial +). The bottom of the disc runs towards +x, so the
// planter travels -x (the tuber leaves backwards).
//
// Our readings (the study gives the figures, not the assembly; sizes it leaves out are in
// `dimensions`):
// - The splint is a flat plate parallel to the disc face (35 wide, splint_length_mm long
//   radially, corner radii 15 upper left / 20 upper right at its outer end, left = trailing side),
//   its clamping face the 1 mm polyolefin cover (HDPE). The tuber is clamped between the disc face
//   and the splint. The splints are centred on the pitch circle Z D / (2 pi) (D =
//   splint_distance_mm, default the arc 2 pi R / Z: R = 250 is where the study's clearing
//   trajectory starts, i.e. the clamped tuber's radius), and the disc plate reaches the splints'
//   outer ends so the tuber has its counter-face (a plate only to R would clamp half a tuber).
// - Gap = splint_gap_min_mm (limit ring, s = 0) + the follower opening s. The slideway cam's
//   travels S1 = 70 (drop) and S2 = 60 (fill) are the gaps; the cam acts on the opening above the
//   ring, so geometry::pickup_finger_cam gets open = gap_drop - gap_min and fill = gap_fill -
//   gap_min with the study's angles. The roller phase delta is counted so that the clamp has
//   closed (delta = 45 deg, end of S2) at the bottom of the disc: theta = delta + 225 deg.
// - Leaf spring: stiffness 1 / (z per newton) of analytic::leaf_spring (65Mn, b, l2, E, I); the
//   preload is the study's smallest clamp force 2.0 N at the limit ring, so the force grows to
//   2.0 + k (gap_fill - gap_min) at the filling gap (3.3 N at the defaults against the printed
//   3.6 N: the printed 2.0..3.6 N over z = 49..89 mm is a stiffer spring than the formula gives;
//   see analytic/pickup_finger.hpp).
// - Rocking: the splint hangs on the leaf spring at the end of its crank arm, so it turns about
//   the radial line through that attachment (the back of the plate, on its centre line) under
//   the tubers' torque (dem::WallRocking on the SpringFollower), against the spring's end-moment
//   stiffness E I / l2 (0.86 N m/rad at the defaults, from the same beam as the tip rotation
//   0.186 rad/N); inertia of the plate and its cover, damping 0.1 of critical (unpublished).
//   A tuber under the centre line takes the clamp force without turning it; one at a side edge
//   turns it by F x lever / k, about 0.06 rad at the clamp's 2.7 N, so the edge gives way by
//   about 1 mm only and the tuber stays clamped (pickup_finger_geometry_test): at the clamp's
//   force the leaf spring is too stiff in rotation to let an edge tuber go.
// - Clearing swing: a clearing roller strikes the clearing switch and the crank arm turns in its
//   sleeve, so the splint tilts about its own axis while the disc carries it (a
//   geometry::BodyRotationSpec riding on the disc's rotation). The study's clearing shift is "the
//   largest difference of the splint ends' distance to the disc while it swings", so the axis is
//   tangential (across the splint) and lies in the splint's face at the limit-ring gap, at its
//   mid-length: the outer end lifts off the disc face by shift / 2 while the inner end comes
//   shift / 2 closer, and the ends differ by L sin(phi) = shift. Of two tubers clamped side by
//   side along the splint the outer one is let go while the inner one takes the clamp force; a
//   single tuber stays clamped, the leaf spring pressing the splint after it. Three strokes, one
//   per clearing roller at clearing_release_angle_deg and 10 deg either side (all three after
//   theta_behind, so an extra they throw off clears the clamp behind), each a harmonic
//   rise over 4 deg of disc turn and back. The switch is a lever of half the splint's length
//   (unpublished; with it the cam's rise is shift / 2 and phi = asin(shift / L)). Before, the
//   swing was read as a translation of the splint along its path (a rigid motion had one
//   rotation, the disc's); a stroke away from the disc face as a whole does nothing, the leaf
//   spring following it (its 2.8 N pushes the 77 g splint after it at 36 m/s^2).
//   Approximation: the engine applies the leaf spring's opening s before this motion, so the
//   tilt turns about the axis at the limit-ring gap rather than at the opened splint; at a 20 mm
//   opening and 7.6 deg that also slides the splint by s sin(phi) = 2.6 mm along its length.
//   The strokes fall in the slideway cam's dwell (theta 0..104 deg is delta 135..239 deg), so
//   the groove, which takes its phase from the disc's angle alone, never drives the spring while
//   the splint is tilted.
// - Front cover and floor: the cover stands two of the largest tubers behind the splint at its
//   filling gap (a wall one to two tubers from a moving face traps a loose tuber under a carried
//   one: see box_depth below); behind the splints' reach the housing narrows at 45 deg towards
//   the cover, the seed box's sloped floor, so the mass runs down to the disc face.
// - Seed box: the bottom of the housing between the disc and the front cover, closed towards the
//   drop by a wall the drop falls past, leaning with its flight (a slot lets the open splint
//   through), and towards the carrying channel by the guard plate from A down to that wall's
//   inner end. Extras that pass above A fall into the carrying channel and leave through the
//   drop opening with the clamped tuber, as in the study.
#include "every_part.hpp"
#include "finger_spoon_mesh.hpp"
#include "pickup_finger_clearing.hpp"
#include "pickup_finger_rocking.hpp"
#include "pickup_finger_splint.hpp"
#include "seed_population_sizes.hpp"
#include "sowsim/common/number_text.hpp"
#include "sowsim/analytic/kinematics.hpp"
#include "sowsim/analytic/operating.hpp"
#include "sowsim/meters/meter_geometry.hpp"
#include "sowsim/scene/job.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <string>
#include <vector>

namespace sowsim::meters {
namespace {

using detail::MeshAccumulator;
using detail::PlateFrame;

constexpr double kPi = 3.14159265358979323846;
constexpr double kDeg = kPi / 180.0;
constexpr double kMaxStepRad = 4.0 * kDeg;

// Published splint corner radii (devices.md §4), not scene fields.
constexpr double kCornerLeftM = 15e-3;
constexpr double kCornerRightM = 20e-3;

// Unpublished sizes (our readings, in `dimensions`).
constexpr double kDeltaToThetaDeg = 225.0; // clamp closed (delta 45) at the bottom (theta 270)
constexpr double kHousingClearanceM = 5e-3;
constexpr double kSlotHalfM = 3e-3; // box-wall slot around the passing splint
// Room past the splint's widest gap: its sleeve's stop, and the least room to the front cover.
constexpr double kFrontRoomM = 10e-3;
constexpr double kDropFlightS = 0.3;    // a let-go tuber is past the box wall well within this
constexpr double kOutletAheadM = 80e-3; // the outlet reaches this far along the tuber's carry
constexpr double kRollerSpacingDeg = analytic::pickup_clearing_roller_spacing_deg;
// The clearing rollers and the switch tip (unpublished): a 25 mm roller, the tip on the splints'
// pitch circle. The strokes' timing follows from them, the disc speed and the leaf spring.
constexpr double kRollerRadiusM = 12.5e-3;
constexpr double kSplintPlateM = 2e-3; // steel splint under its 1 mm cover
constexpr double kCoverM = 1e-3;       // polyolefin cover (devices.md)
constexpr double kCrankAreaM2 = 20e-6; // crank arm 5 x 4 mm over the clamp length b
constexpr double kSteelDensity = 7850.0;
constexpr double kCoverDensity = 950.0; // HDPE
constexpr double kPileFraction = 0.6;
// The seed box's floor behind the splints' reach slopes up towards the front cover at this angle
// (unpublished; steeper than a tuber's angle of repose, about 35 deg), so the mass runs down to
// the disc face and into the opened clamps instead of lying behind them.
constexpr double kFloorSlopeRad = 45.0 * kPi / 180.0;
constexpr double kPreloadN = 2.0; // the study's smallest clamp force
// The splint's rocking on its leaf spring (unpublished): the leaf spring's own damping with the
// crank arm's in its sleeve, as a ratio of critical; the sleeve's stop.
constexpr double kRockDampingRatio = 0.1;
constexpr double kRockStopRad = 0.5;

constexpr const char* kDiscMaterial = "steel (carbon, Q235/45#/65Mn)";
constexpr const char* kSplintMaterial = "HDPE"; // the polyolefin cover is the clamping face
constexpr const char* kHousingMaterial = "stainless steel 304";
constexpr const char* kCoverMaterial = "PMMA (acrylic, plexiglass)";

Error invalid(std::vector<std::string> paths, const std::string& message) {
    Error e{ErrorCode::invalid_value, message, {}};
    for (std::string& p : paths)
        e.fields.push_back({std::move(p), message});
    return e;
}

double wrap_2pi(double a) {
    a = std::fmod(a, 2.0 * kPi);
    return a < 0.0 ? a + 2.0 * kPi : a;
}

// The housing's profile (the cylinder off the disc face to feed_m, then the sloped floor narrowing
// towards the cover at box_m) over [a0, a1], its radius going linearly from r0 to r1; with
// plate_r > 0 also the frame plate behind the disc from plate_r out to the cylinder.
void add_housing_profile(MeshAccumulator& m, const PlateFrame& f, double r0, double r1, double a0,
                         double a1, double feed_m, double box_m, double plate_r = 0.0) {
    const double narrow = (box_m - feed_m) * std::tan(kFloorSlopeRad);
    const int n = std::max(1, static_cast<int>(std::ceil((a1 - a0) / kMaxStepRad)));
    for (int i = 0; i < n; ++i) {
        const double t0 = a0 + (a1 - a0) * i / n, t1 = a0 + (a1 - a0) * (i + 1) / n;
        const double q0 = r0 + (r1 - r0) * i / n, q1 = r0 + (r1 - r0) * (i + 1) / n;
        m.add_quad(f.point(q0, t0, 0.0), f.point(q1, t1, 0.0), f.point(q1, t1, feed_m),
                   f.point(q0, t0, feed_m));
        if (box_m - feed_m > 0.5e-3)
            m.add_quad(f.point(q0, t0, feed_m), f.point(q1, t1, feed_m),
                       f.point(q1 - narrow, t1, box_m), f.point(q0 - narrow, t0, box_m));
        if (plate_r > 0.0)
            m.add_quad(f.point(plate_r, t0, 0.0), f.point(q0, t0, 0.0), f.point(q1, t1, 0.0),
                       f.point(plate_r, t1, 0.0));
    }
}

// The radial step at angle a between the housing's profiles at r0 and r1 (r0 < r1).
void add_housing_step(MeshAccumulator& m, const PlateFrame& f, double r0, double r1, double a,
                      double feed_m, double box_m) {
    const double narrow = (box_m - feed_m) * std::tan(kFloorSlopeRad);
    m.add_quad(f.point(r0, a, 0.0), f.point(r1, a, 0.0), f.point(r1, a, feed_m),
               f.point(r0, a, feed_m));
    if (box_m - feed_m > 0.5e-3)
        m.add_quad(f.point(r0, a, feed_m), f.point(r1, a, feed_m), f.point(r1 - narrow, a, box_m),
                   f.point(r0 - narrow, a, box_m));
}

// The point of the straight seed-box wall w at radius r (inner_m <= r <= outer_m) as its disc
// angle: where the wall stands at that distance from the shaft.
double wall_angle_at(const detail::WallSegment& w, double r) {
    const double ax = w.inner_m * std::cos(w.inner_rad), ay = w.inner_m * std::sin(w.inner_rad);
    const double dx = w.outer_m * std::cos(w.outer_rad) - ax;
    const double dy = w.outer_m * std::sin(w.outer_rad) - ay;
    // |a + s d| = r, the root on the wall (s in [0, 1]; the radius grows along it)
    const double dd = dx * dx + dy * dy, ad = ax * dx + ay * dy;
    const double disc = std::max(0.0, ad * ad - dd * (ax * ax + ay * ay - r * r));
    const double s = dd > 0.0 ? std::clamp((-ad + std::sqrt(disc)) / dd, 0.0, 1.0) : 0.0;
    return wrap_2pi(std::atan2(ay + s * dy, ax + s * dx));
}

// A band of the straight wall w between radii r0 and r1, axial [a0, a1] off the disc face.
void add_wall_band(MeshAccumulator& m, const PlateFrame& f, const detail::WallSegment& w, double r0,
                   double r1, double a0, double a1) {
    const double t0 = wall_angle_at(w, r0), t1 = wall_angle_at(w, r1);
    m.add_quad(f.point(r0, t0, a0), f.point(r1, t1, a0), f.point(r1, t1, a1), f.point(r0, t0, a1));
}

// Over the drop opening, from the cover's rim down to the outlet's top (the drop tube's mouth):
// at each angle the ray leaves the rim and stops where it meets the outlet's top (z = z_top) or
// its far side (x = x_lo), whichever comes first.
struct DropChute {
    double r_rim = 0.0, a0 = 0.0, a1 = 0.0, x_lo = 0.0, z_top = 0.0;
};

void add_drop_chute_wall(MeshAccumulator& m, const PlateFrame& f, const DropChute& c,
                         double axial_m) {
    const auto reach = [&](double a) {
        double r = std::numeric_limits<double>::infinity();
        if (std::sin(a) < 0.0)
            r = std::min(r, c.z_top / std::sin(a));
        if (std::cos(a) < 0.0)
            r = std::min(r, c.x_lo / std::cos(a));
        return std::max(c.r_rim, r);
    };
    // Steps of at most kMaxStepRad, one of them ending at the outlet's far top corner (its two
    // sides are straight, so the chords between the steps follow them).
    const int n = std::max(1, static_cast<int>(std::ceil((c.a1 - c.a0) / kMaxStepRad)));
    std::vector<double> at;
    for (int i = 0; i <= n; ++i)
        at.push_back(c.a0 + (c.a1 - c.a0) * i / n);
    const double corner = wrap_2pi(std::atan2(c.z_top, c.x_lo));
    if (corner > c.a0 && corner < c.a1)
        at.insert(std::upper_bound(at.begin(), at.end(), corner), corner);
    for (std::size_t i = 0; i + 1 < at.size(); ++i) {
        const double t0 = at[i], t1 = at[i + 1];
        if (t1 - t0 < 1e-6)
            continue;
        const Vec3 rim0 = f.point(c.r_rim, t0, axial_m), rim1 = f.point(c.r_rim, t1, axial_m);
        const bool out0 = reach(t0) - c.r_rim > 0.5e-3, out1 = reach(t1) - c.r_rim > 0.5e-3;
        if (out0 && out1)
            m.add_quad(rim0, rim1, f.point(reach(t1), t1, axial_m),
                       f.point(reach(t0), t0, axial_m));
        else if (out0 || out1) {
            const double t = out0 ? t0 : t1;
            const std::uint32_t a = m.add_vertex(rim0), b = m.add_vertex(rim1);
            m.add_triangle(a, b, m.add_vertex(f.point(reach(t), t, axial_m)));
        }
    }
}

} // namespace

Result<MeterGeometry> build_pickup_finger_geometry(const scene::Scene& scene,
                                                   const GeometryOptions& options) {
    const analytic::PickupFingerParams& p = scene.analytic.pickup_finger;
    const analytic::PickupFingerGeometry& g = p.geometry;
    const scene::SplintGaps& gaps = scene.splint_gaps;

    // --- inputs ---------------------------------------------------------------------------
    const analytic::OperatingValues op = analytic::operating_values(p.operating.point, g.clamps);
    if (!op.ok)
        return Error::at(ErrorCode::invalid_value, "/scene/operating", op.message);
    const double omega = 2.0 * kPi * op.meter_speed_rpm / 60.0;
    const detail::PopulationSizes tubers = detail::population_sizes(p.seeds);
    if (!(tubers.len_max_m > 0.0) || !(tubers.weights > 0.0))
        return Error::at(ErrorCode::invalid_value, "/scene/seeds",
                         "the tuber population has no sized class");
    const double tuber_max_m = tubers.len_max_m, tuber_volume_m3 = tubers.mean_volume_m3;
    const double tuber_radius_m = std::cbrt(3.0 * tuber_volume_m3 / (4.0 * kPi));
    if (g.clamps < 1)
        return Error::at(ErrorCode::invalid_value, "/scene/geometry/clamps",
                         "the disc needs at least one clamp");

    const double radius = 0.5e-3 * g.disc_diameter_mm;
    const double arc_pitch_m = 2.0 * kPi * radius / g.clamps;
    const double distance_m = g.splint_distance_mm ? 1e-3 * *g.splint_distance_mm : arc_pitch_m;
    const double r_pitch = distance_m * g.clamps / (2.0 * kPi); // splint centres
    if (r_pitch > radius * (1.0 + 1e-9))
        return invalid({"/scene/geometry/splint_distance_mm"},
                       "splint distance D = " + num4(1e3 * distance_m) + " mm puts the " +
                           std::to_string(g.clamps) + " splints on a " + num4(2e3 * r_pitch) +
                           " mm circle, beyond the " + num4(g.disc_diameter_mm) +
                           " mm disc (D is at most 2 pi R / Z = " + num4(1e3 * arc_pitch_m) +
                           " mm)");
    const double width = 1e-3 * g.splint_width_mm;
    const double length = 1e-3 * g.splint_length_mm;
    if (kCornerLeftM + kCornerRightM > width + 1e-9)
        return invalid(
            {"/scene/geometry/splint_width_mm"},
            "a " + num4(g.splint_width_mm) +
                " mm splint cannot carry its 15 and 20 mm corner radii (at least 35 mm)");
    if (std::max(kCornerLeftM, kCornerRightM) > length + 1e-9)
        return invalid({"/scene/geometry/splint_length_mm"},
                       "a " + num4(g.splint_length_mm) +
                           " mm splint is shorter than its 20 mm corner radius");
    const double r_in = r_pitch - 0.5 * length;  // splints' inner ends
    const double r_out = r_pitch + 0.5 * length; // and outer ends
    if (r_in < 0.25 * r_pitch)
        return invalid({"/scene/geometry/splint_length_mm", "/scene/geometry/disc_diameter_mm"},
                       "a " + num4(g.splint_length_mm) + " mm splint reaches from the " +
                           num4(1e3 * r_pitch) + " mm pitch circle to within " + num4(1e3 * r_in) +
                           " mm of the shaft");
    const double pitch = 2.0 * kPi / g.clamps;
    const double inner_pitch_m = pitch * r_in;
    if (width + 2e-3 >= inner_pitch_m)
        return invalid({"/scene/geometry/splint_width_mm", "/scene/geometry/clamps"},
                       "splints " + num4(g.splint_width_mm) + " mm wide do not fit " +
                           std::to_string(g.clamps) + " to the disc: their inner ends are " +
                           num4(1e3 * inner_pitch_m) + " mm apart");
    if (!(gaps.fill_mm > gaps.min_mm))
        return invalid({"/scene/geometry/splint_gap_fill_mm"},
                       "the filling gap must exceed the limit-ring gap " + num4(gaps.min_mm) +
                           " mm");
    if (gaps.drop_mm < gaps.fill_mm)
        return invalid({"/scene/geometry/splint_gap_drop_mm"},
                       "the dropping gap must be at least the filling gap " + num4(gaps.fill_mm) +
                           " mm");
    const double guard_x = 1e-3 * g.guard_top_x_mm, guard_z = 1e-3 * g.guard_top_y_mm;
    const double wall_inner = r_in - kHousingClearanceM;
    if (std::hypot(guard_x, guard_z) >= r_in - 2e-3)
        return invalid({"/scene/geometry/guard_top_x_mm", "/scene/geometry/guard_top_y_mm"},
                       "the guard plate's top A = (" + num4(g.guard_top_x_mm) + ", " +
                           num4(g.guard_top_y_mm) + ") mm lies in the clamps' path (splints from " +
                           num4(1e3 * r_in) + " mm outwards)");

    // --- cam, spring, swing ----------------------------------------------------------------
    geometry::PickupFingerCamParams cam_params;
    cam_params.open_m = 1e-3 * (gaps.drop_mm - gaps.min_mm);
    cam_params.fill_m = 1e-3 * (gaps.fill_mm - gaps.min_mm);
    auto cam = geometry::pickup_finger_cam(cam_params);
    if (!cam.ok())
        return invalid({"/scene/geometry/splint_gap_drop_mm"},
                       "the slideway cam cannot be built: " + cam.error().message);
    const analytic::LeafSpringResponse per_newton = analytic::leaf_spring(
        1.0, 1e-3 * g.clamp_length_mm, 1e-3 * g.spring_length_mm, g.spring_modulus_pa,
        1e-3 * g.spring_width_mm, 1e-3 * g.spring_thickness_mm);
    if (!(per_newton.tip_displacement_m > 0.0) || !std::isfinite(per_newton.tip_displacement_m))
        return invalid({"/scene/geometry/spring_length_mm", "/scene/geometry/clamp_length_mm"},
                       "the leaf spring (l2 = " + num4(g.spring_length_mm) + " mm, b = " +
                           num4(g.clamp_length_mm) + " mm) has no positive tip compliance");
    const double stiffness = 1.0 / per_newton.tip_displacement_m;
    const double follower_mass =
        kSteelDensity *
            (width * length * kSplintPlateM + kCrankAreaM2 * 1e-3 * g.clamp_length_mm +
             1e-9 * g.spring_thickness_mm * g.spring_width_mm * g.spring_length_mm / 3.0) +
        kCoverDensity * width * length * kCoverM;

    const double spring_max_opening_m = cam_params.open_m + kFrontRoomM - kCoverM;
    detail::SplintRockingInputs rock_in;
    rock_in.width_m = width;
    rock_in.length_m = length;
    rock_in.plate_m = kSplintPlateM;
    rock_in.cover_m = kCoverM;
    rock_in.steel_density = kSteelDensity;
    rock_in.cover_density = kCoverDensity;
    rock_in.tip_rotation_rad_per_n = per_newton.tip_rotation_rad;
    rock_in.clamp_length_m = 1e-3 * g.clamp_length_mm;
    rock_in.spring_length_m = 1e-3 * g.spring_length_mm;
    rock_in.damping_ratio = kRockDampingRatio;
    rock_in.max_angle_rad = kRockStopRad;
    if (!(per_newton.tip_rotation_rad > 0.0) || !std::isfinite(per_newton.tip_rotation_rad))
        return invalid({"/scene/geometry/spring_length_mm", "/scene/geometry/clamp_length_mm"},
                       "the leaf spring (l2 = " + num4(g.spring_length_mm) + " mm, b = " +
                           num4(g.clamp_length_mm) + " mm) has no positive tip rotation");
    const detail::SplintRocking rock_ref = detail::pickup_splint_rocking(rock_in);

    const double lever_arm_m = 0.5 * length;             // the clearing switch's arm (unpublished)
    const double swing_m = 0.5e-3 * g.clearing_shift_mm; // the roller's push on the switch
    if (!(swing_m < lever_arm_m))
        return invalid({"/scene/geometry/clearing_shift_mm", "/scene/geometry/splint_length_mm"},
                       "a clearing shift of " + num4(g.clearing_shift_mm) +
                           " mm cannot be the difference of the ends' distance to the disc of a " +
                           num4(g.splint_length_mm) +
                           " mm splint (it must be shorter than the splint)");
    // The switch returns under the leaf spring's preload on the splint's mass (the clamp's own
    // spring; the arm's inertia in the tilt is left out).
    const double return_accel = kPreloadN / follower_mass;
    std::optional<geometry::CamLaw> swing;
    detail::ClearingStrokes strokes;
    const std::array<double, 3> rollers = analytic::clearing_roller_angles_deg(g);
    const std::vector<double> roller_angles(rollers.begin(), rollers.end());
    if (swing_m > 0.0) {
        auto built = detail::pickup_clearing_strokes(
            {roller_angles, swing_m, kRollerRadiusM, r_pitch, omega, return_accel});
        if (!built.ok())
            return invalid({"/scene/geometry/clearing_shift_mm"},
                           "the clearing strokes cannot be built: " + built.error().message);
        strokes = std::move(built.value());
        swing = strokes.law;
    } else {
        strokes.last_top_deg = strokes.end_deg = roller_angles.back();
    }

    // --- zones (study angles theta, increasing with the rotation) ---------------------------
    const double open_start =
        wrap_2pi((cam_params.open_start_deg + kDeltaToThetaDeg) * kDeg);  // 205 deg
    const double open_end = open_start + cam_params.open_span_deg * kDeg; // 215
    const double release = open_start + 0.5 * cam_params.open_span_deg * kDeg;
    // Box wall after the drop opening (the box's end towards the drop is unpublished; the study
    // lets the tuber fall free through the opening). A let-go tuber keeps the disc's speed where
    // it was held and flies out of the turn, so the one held at the splint's inner end, let go
    // when the cam has fully opened, leaves last and nearest the shaft: the wall stands where
    // that flight passes it by the largest tuber's half-size. A wall 30 deg after the opening
    // (before) caught the tubers held in the splint's inner half: they struck its edge at 242
    // deg, left the outlet at -0.85 m/s along x instead of +0.6 m/s and landed 216 mm (a
    // spacing) later on the belt (dem_coarse, 11 seeds: 181 of 435 held releases, and 76 of the
    // 82 close pairs of two held releases). A wall 5 deg after it pinched the tuber between the
    // splint and the wall's edge.
    const double r_housing = r_out + kHousingClearanceM;
    detail::WallSegment box_wall{wall_inner, 0.0, r_housing, 0.0};
    const double wall_angle = detail::freed_tuber_wall_clear_angle_rad(
        r_in, open_end, omega, box_wall, 0.5 * tuber_max_m, analytic::gravity_m_s2, kDropFlightS);
    // That flight leaves the turn outwards: near the shaft it is still close to where it was let
    // go, so the wall leans, its inner end as near the drop as the same clearance allows. A
    // radial wall at the outer end's angle kept the open splint's inner half out of the seed mass
    // until the cam starts closing it.
    box_wall.inner_rad = box_wall.outer_rad = wall_angle;
    box_wall.inner_rad = detail::freed_tuber_wall_inner_clear_angle_rad(
        r_in, open_end, omega, box_wall, 0.5 * tuber_max_m, analytic::gravity_m_s2, kDropFlightS);
    // The box must still reach the clamp before it has closed (the fill).
    const double closed = wrap_2pi(
        (cam_params.close_start_deg + cam_params.close_span_deg + kDeltaToThetaDeg) * kDeg);
    // The guard plate comes down to the wall's inner end.
    const double foot_angle = box_wall.inner_rad;
    if (!(wall_angle > open_end) || wall_angle >= closed)
        return invalid({"/scene/geometry/splint_length_mm", "/scene/operating"},
                       "a tuber let go at the splint's inner end (" + num4(1e3 * r_in) +
                           " mm) at the drop opening's end (" + num4(open_end / kDeg) +
                           " deg) flies past the seed-box wall's edge (" + num4(1e3 * r_housing) +
                           " mm) only after " +
                           (wall_angle > 0.0 ? num4(wall_angle / kDeg) + " deg"
                                             : std::string("a quarter turn")) +
                           ", not before the clamp has closed (" + num4(closed / kDeg) + " deg)");
    const double clear_end = strokes.end_deg * kDeg;
    // A tuber let go at the last roller's top (the splint centre, the worst case) is re-clamped
    // while the splint is back within its reach; the read-out waits until it has flown the
    // study's clearing trajectory out of the pocket's capture sphere, so it counts only what the
    // clamp still holds.
    // What the clamp holds touches its clamping face from the disc side, so its centre lies
    // within a tuber's radius of the splint's outline: within the half-diagonal and a radius of
    // the splint's centre. Half the splint's length, as before, missed the tubers held at the
    // ends and corners (default job: 14 of 52 releases rode no counted clamp, 9 of them read as
    // empty clamps).
    const double capture_radius_m = std::hypot(0.5 * length, 0.5 * width) + tuber_radius_m;
    const double freed_clear_s = detail::freed_tuber_clear_s(
        r_pitch, strokes.last_top_deg * kDeg, omega, capture_radius_m, analytic::gravity_m_s2, 1.0);
    if (!(freed_clear_s > 0.0))
        return invalid({"/scene/geometry/clearing_release_angle_deg"},
                       "a tuber let go at the last clearing roller (" + num4(strokes.last_top_deg) +
                           " deg) stays within the splint's reach for a second");
    const double readout_theta =
        std::max(clear_end, strokes.last_top_deg * kDeg + omega * freed_clear_s);
    if (readout_theta >= open_start)
        return invalid({"/scene/geometry/clearing_release_angle_deg"},
                       "a tuber let go at the last clearing roller (" + num4(strokes.last_top_deg) +
                           " deg) is within the splint's reach until " +
                           num4(readout_theta / kDeg) + " deg, past the drop opening at " +
                           num4(open_start / kDeg) + " deg");

    PlateFrame frame;
    frame.axis = -Vec3::UnitY();
    frame.reference = Vec3::UnitX();

    MeterGeometry out;
    out.rotor = {Vec3::Zero(), frame.axis, frame.reference, omega};
    out.travel_dir = -Vec3::UnitX();
    out.fill_start_rad = open_end - 2.0 * kPi; // clamp fully open after the drop
    out.fill_end_rad = closed - 2.0 * kPi;     // clamp closed at the bottom
    out.readout_rad =
        readout_theta +
        2.0 * kPi * std::floor((out.fill_end_rad - readout_theta) / (2.0 * kPi) + 1.0);
    out.release_rad =
        release + 2.0 * kPi * std::floor((out.readout_rad - release) / (2.0 * kPi) + 1.0);

    const double gap_min = 1e-3 * gaps.min_mm;
    // The splint crosses the leaning wall from its inner end's angle to its outer end's.
    const auto gap_at = [&](double theta) {
        return gap_min + cam.value().displacement_m(theta - kDeltaToThetaDeg * kDeg);
    };
    const double gap_at_wall = gap_at(wall_angle);
    const double slot_lo = std::min(gap_at_wall, gap_at(foot_angle)) - kSlotHalfM;
    const double slot_hi = std::max(gap_at_wall, gap_at(foot_angle)) + kSlotHalfM;
    // Disc face to the front cover. A stationary wall parallel to a moving face (the disc, or a
    // splint's back) at between one and two tubers from it is a trap: a loose tuber riding on
    // the wall rolls between it and a tuber the face carries (at half the face's speed, so it is
    // lifted with the clamps), and when the carried tuber comes under it the two form a wedge
    // whose contact normal is within about 20 deg of the axis; the face's and the wall's
    // friction lock it and the face drives the lower tuber into the upper one until it is
    // crushed. An 80 mm box (the splint's widest gap and 10 mm) jammed 62 mm splints at 4.6 km/h
    // on 47 mm tubers (3 crushed, the run failed at 3.5 s); a 111 mm box (two tubers off the
    // disc) moved the wedge behind the open splint. So the cover stands two of the largest tubers
    // (mean + 2 sd of the largest size, in any orientation) behind the splint at its filling
    // gap, where it opens in the seed mass: a tuber behind the splint or on a carried tuber is
    // not held against the cover and falls back into the box.
    const double stack_depth = 1e-3 * gaps.fill_mm + 2.0 * tuber_max_m;
    const double box_depth = std::max(1e-3 * gaps.drop_mm + kFrontRoomM, stack_depth);
    // The housing is a cylinder as far as the splint reaches (its widest gap and the sleeve's
    // room), then the sloped floor: a cone narrowing towards the cover. Without it the splints
    // swept the tubers in front of them away and the mass settled behind their reach against the
    // deep cover (tubers 80-150 mm off the disc face at the clamp's close, 30 of 63 read-outs
    // empty on the default job).
    const double feed_depth = std::min(box_depth, 1e-3 * gaps.drop_mm + kFrontRoomM);
    const double r_back = r_housing - (box_depth - feed_depth) * std::tan(kFloorSlopeRad);
    const double r_disc = std::max(radius, r_out);
    // Over the top to the drop the housing is the carrying channel: a clamped tuber lies with its
    // centre anywhere over the splint, so one held at the outer end reaches half the largest
    // tuber past it. At the splints' outer ends and the clearance (before) the step back from the
    // stand-off at the top struck the tubers held in the splint's outer half out of their clamps
    // (dem_coarse seed 7: clamped at 20-30 mm outwards of the splint centre, lost at 92-104 deg,
    // read out empty and dropped as no clamp's tuber).
    const double r_channel = r_out + 0.5 * tuber_max_m + kHousingClearanceM;
    // The front cover and, beside the drop opening, the frame plate behind the disc's rim reach
    // past the carrying channel, so a tuber falling out of it leaves through the opening
    // downwards (with the cover 5 mm past the box's 291 mm, 12 tubers over 11 seeds left the
    // scene uncounted past the cover's edge or behind the disc's rim at the opening).
    const double r_cover = std::max(r_housing, r_channel) + 5e-3;
    // Above the seed mass on the rising side the housing stands off the splints' outer ends by
    // the largest tuber and the clearance (unpublished; the study's clearing needs the extras to
    // fall free). A tuber lying on a shell 5 mm outside the splints' ends sits in the corner of
    // the shell, the disc face and the next splint's leading edge, which lifts it like an
    // elevator's bucket through the clearing strokes and over the top into the carrying channel
    // (dem_coarse, seed 7: three tubers in a row on the shell at 269 mm from the shaft, one of
    // them at the end of the splint ahead, carried from 340 to 48 deg; seeds 1-2: the extras
    // reached the outlet 0.05-0.17 s before their clamp). The shell widens along a spiral from
    // the seed mass's level to the horizontal (a floor sloping back into the box), stays wide to
    // the top and steps back to the carrying channel's radius there, where no tuber can lie on it.
    const double r_standoff = r_out + tuber_max_m + kHousingClearanceM;
    // The stand-off starts where the splints' inner ends pass the bottom (the lowest the seed
    // mass's top can be while every clamp still dips into it).
    const double standoff_level = std::max(-r_in, -r_housing + tuber_max_m);
    const double standoff_from = 2.0 * kPi + std::asin(standoff_level / r_housing);
    // The seed mass's top (the hopper's head is unpublished). The study fills a clamp by a tuber
    // falling into it from the mass above (2/3 of its size at the splint's edge), so the mass must
    // stand above the open splint while it closes. Kept only up to the splints' inner ends at the
    // bottom, the box held one layer of tubers on the housing: the disc face dragged the ones
    // between the splints and the disc up the rising side, the rest lay behind the splints' plane
    // (60-120 mm off the disc at the bottom, dem_coarse seed 7), and 3 of 5 empty clamps closed on
    // nothing. So the mass stands one largest tuber above the open splint's inner end where the
    // cam starts closing it.
    const double close_start = (cam_params.close_start_deg + kDeltaToThetaDeg) * kDeg;
    const double open_inner_z = r_in * std::sin(close_start);
    const double pile_level = std::max(standoff_level, open_inner_z + tuber_max_m);
    const double r_centre = r_pitch;

    auto rotating = geometry::RigidMotion::rotating(frame.origin, frame.axis, omega);
    if (!rotating.ok())
        return rotating.take_error();

    // --- disc (rotor) ---------------------------------------------------------------------
    {
        MeshAccumulator disc;
        disc.add_annular_sector(frame, 0.0, r_disc, 0.0, 2.0 * kPi, 0.0, kMaxStepRad);
        auto mesh = disc.build("pickup-finger disc");
        if (!mesh.ok())
            return mesh.take_error();
        out.rotor_part = 0;
        out.parts.push_back({"disc", PartRole::rotor, std::move(mesh.value()), rotating.value(),
                             kDiscMaterial, std::nullopt});
    }

    // --- splints (sprung) --------------------------------------------------------------------
    const auto outline = detail::pickup_splint_outline(width, length, kCornerLeftM, kCornerRightM);
    for (int k = 0; k < g.clamps; ++k) {
        // Clamp 0 reaches the drop first, half a pitch before it at t = 0.
        const double theta =
            out.fill_start_rad + wrap_2pi(release - (k + 0.5) * pitch - out.fill_start_rad);
        const Vec3 er = frame.radial(theta), et = frame.tangential(theta);
        const Vec3 centre = frame.point(r_centre, theta, gap_min);
        MeshAccumulator splint;
        Vec3 mid = Vec3::Zero();
        for (const auto& q : outline)
            mid += centre + q.first * et + q.second * er;
        mid /= static_cast<double>(outline.size());
        const std::uint32_t c = splint.add_vertex(mid);
        std::vector<std::uint32_t> ring;
        for (const auto& q : outline)
            ring.push_back(splint.add_vertex(centre + q.first * et + q.second * er));
        for (std::size_t i = 0; i < ring.size(); ++i)
            splint.add_triangle(c, ring[i], ring[(i + 1) % ring.size()]);
        char name[32];
        std::snprintf(name, sizeof name, "splint_%02d", k);
        auto mesh = splint.build(name);
        if (!mesh.ok())
            return mesh.take_error();

        geometry::RotationSpec rot{frame.origin, frame.axis,
                                   geometry::AngularProfile::constant(omega)};
        std::optional<geometry::BodyRotationSpec> tilt;
        if (swing) {
            // positive phi lifts the outer end (er from the centre) off the disc face (axis)
            tilt = geometry::BodyRotationSpec{centre, er.cross(frame.axis), *swing, lever_arm_m,
                                              theta,  std::nullopt};
        }
        auto motion = geometry::RigidMotion::create(rot, std::nullopt, std::nullopt, tilt);
        if (!motion.ok())
            return motion.take_error();

        SpringFollower spring;
        spring.direction = frame.axis; // away from the disc face
        spring.mass_kg = follower_mass;
        spring.preload_n = kPreloadN;
        spring.stiffness_n_m = stiffness;
        spring.cam = cam.value();
        spring.phase_offset_rad = theta - kDeltaToThetaDeg * kDeg;
        spring.max_opening_m = spring_max_opening_m;
        rock_in.face_centre_m = centre;
        rock_in.radial = er;
        rock_in.away_from_disc = frame.axis;
        spring.rocking = detail::pickup_splint_rocking(rock_in).wall;
        out.parts.push_back({name, PartRole::sprung, std::move(mesh.value()),
                             std::move(motion.value()), kSplintMaterial, spring});

        Pocket pocket;
        pocket.index = k;
        pocket.part = 0;
        // A clamped tuber lies on the disc face: the capture sphere is centred one tuber radius
        // off it, so a tuber behind the closed splint (centre at least its gap and a radius off
        // the face) is counted only close behind its centre, where nothing holds a tuber on the
        // upright splint's back at the read-out; centred at mid filling gap (30 mm) it counted
        // tubers rolling up between the splint's back and the old 80 mm cover (seed 7, 28
        // counted read-outs of 0/1/2/3+ tubers: 3/3/17/5 with it there, 3/6/19/0 here).
        pocket.centre_m = frame.point(r_centre, theta, tuber_radius_m);
        pocket.capture_radius_m = capture_radius_m;
        pocket.phase0_rad = theta;
        // The clamp holds what lies between the disc face and its splint, over the splint: a
        // tuber counted anywhere in the capture sphere also counted one shed against the next
        // splint's leading edge and lodged by the housing's step beyond the splints' ends
        // (seed 7: one tuber counted by five clamps in turn).
        PocketHold hold;
        hold.across = et;
        hold.along = er;
        hold.normal = frame.axis;
        hold.half_across_m = 0.5 * width;
        hold.half_along_m = 0.5 * length;
        hold.normal_from_m = -tuber_radius_m;        // the disc face
        hold.normal_to_m = gap_min - tuber_radius_m; // the shut splint's clamping face
        hold.holder_part = static_cast<int>(out.parts.size()) - 1;
        pocket.hold = hold;
        out.pockets.push_back(pocket);
    }

    // --- outlet below the drop opening -----------------------------------------------------------
    const Vec3 release_point = frame.point(r_centre, release, 0.5e-3 * gaps.fill_mm);
    // It spans the drop opening to the seed-box wall, which the drop falls past by half the
    // largest tuber: a whole one beyond the wall's outer end (the free drop reached 80 mm past
    // the release point only while the wall stood in its way; with the wall out of it, 13 of 50
    // read-outs' tubers fell beyond that and left the scene uncounted, dem_coarse seed 1).
    // From the carrying channel's edge at the opening's start (a tuber held at a splint's outer
    // end falls from there) to the wall.
    const double outlet_x_lo =
        std::min(release_point.x() - 70e-3, r_cover * std::cos(open_start) - 0.5 * tuber_max_m);
    const double outlet_x_hi =
        std::max(release_point.x() + kOutletAheadM, r_housing * std::cos(wall_angle) + tuber_max_m);
    double z_top = release_point.z();
    for (double x = outlet_x_lo; x <= outlet_x_hi; x += 1e-3)
        if (std::abs(x) < r_housing)
            z_top = std::min(z_top, -std::sqrt(r_housing * r_housing - x * x));
    z_top -= 5e-3;
    out.outlet = dem::Box{Vec3(outlet_x_lo, -box_depth - 5e-3, z_top - 80e-3),
                          Vec3(outlet_x_hi, 5e-3, z_top)};
    out.drop_point_m = Vec3(release_point.x(), release_point.y(), z_top);
    // The drop tube's mouth: over the drop opening the front cover and the frame plate behind
    // the disc reach down to the outlet's top, so a tuber falling through the opening with an
    // axial speed stays between them (with the cover ending at its rim, 2 tubers over the 11
    // dem_coarse seeds left the scene axially beside the outlet, uncounted).
    const DropChute chute{r_cover, open_start, wall_angle, outlet_x_lo, z_top};

    // --- housing: outer wall with the drop opening, seed-box wall with the splint slot ---------
    {
        MeshAccumulator housing;
        const double top = 2.5 * kPi; // theta 90 deg, one turn on from the box wall
        add_housing_profile(housing, frame, r_housing, r_housing, wall_angle, standoff_from,
                            feed_depth, box_depth);
        // where it stands off beyond the disc's edge, the frame plate behind the disc closes it
        add_housing_profile(housing, frame, r_housing, r_standoff, standoff_from, 2.0 * kPi,
                            feed_depth, box_depth, r_disc);
        add_housing_profile(housing, frame, r_standoff, r_standoff, 2.0 * kPi, top, feed_depth,
                            box_depth, r_disc);
        add_housing_step(housing, frame, r_channel, r_standoff, top, feed_depth, box_depth);
        add_housing_profile(housing, frame, r_channel, r_channel, top, open_start + 2.0 * kPi,
                            feed_depth, box_depth, r_disc);
        housing.add_annular_sector(frame, r_disc, r_cover, open_start, wall_angle, 0.0,
                                   kMaxStepRad);
        add_drop_chute_wall(housing, frame, chute, 0.0);
        const double slot_r0 = r_in - 2e-3, slot_r1 = r_out + 2e-3;
        add_wall_band(housing, frame, box_wall, wall_inner, r_housing, 0.0, slot_lo);
        add_wall_band(housing, frame, box_wall, wall_inner, slot_r0, slot_lo, slot_hi);
        if (r_housing - slot_r1 > 0.5e-3)
            add_wall_band(housing, frame, box_wall, slot_r1, r_housing, slot_lo, slot_hi);
        if (box_depth - slot_hi > 0.5e-3)
            add_wall_band(housing, frame, box_wall, wall_inner, r_housing, slot_hi, box_depth);
        if (auto ok = detail::add_stationary_part(out, "housing", housing.build("housing"),
                                                  kHousingMaterial);
            !ok)
            return ok.take_error();
    }

    // --- guard plate: from its top A down to the seed-box wall's inner end
    // ------------------------
    {
        const Vec3 top(guard_x, 0.0, guard_z);
        const Vec3 foot = frame.point(wall_inner, foot_angle, 0.0);
        MeshAccumulator guard;
        guard.add_quad(top, foot, foot + box_depth * frame.axis, top + box_depth * frame.axis);
        if (auto ok = detail::add_stationary_part(out, "guard", guard.build("guard plate"),
                                                  kHousingMaterial);
            !ok)
            return ok.take_error();
    }

    // --- front cover
    // ------------------------------------------------------------------------------
    {
        MeshAccumulator cover;
        cover.add_annular_sector(frame, 0.0, r_cover, 0.0, 2.0 * kPi, box_depth, kMaxStepRad);
        add_drop_chute_wall(cover, frame, chute, box_depth);
        if (auto ok = detail::add_stationary_part(out, "cover", cover.build("front cover"),
                                                  kCoverMaterial);
            !ok)
            return ok.take_error();
    }

    // --- seed box: tubers at the bottom, level with the splints' inner ends --------------------
    const double pile_top = pile_level;
    geometry::Aabb pile;
    double pile_volume = 0.0;
    {
        const double step = 1e-3;
        for (double x = -r_housing; x <= r_housing; x += step)
            for (double z = -r_housing; z <= pile_top; z += step) {
                const double theta = wrap_2pi(std::atan2(z, x));
                const double rho = std::hypot(x, z);
                const double box_from = rho < wall_inner
                                            ? foot_angle
                                            : wall_angle_at(box_wall, std::min(rho, r_housing));
                const bool in_box = wrap_2pi(theta - box_from) <=
                                    wrap_2pi(open_start - box_from); // not in the drop opening
                if (rho <= r_housing && in_box) {
                    // the depth the sloped floor leaves at this radius
                    pile_volume += step * step *
                                   std::min(box_depth, feed_depth + (r_housing - rho) /
                                                                        std::tan(kFloorSlopeRad));
                    pile.add(Vec3(x, 0.0, z));
                }
            }
    }
    out.seeds_to_keep =
        std::max(1, static_cast<int>(std::lround(kPileFraction * pile_volume / tuber_volume_m3)));
    pile.add(Vec3(pile.lo.x(), -box_depth, pile_top + tuber_max_m));
    out.seed_region = dem::Box{pile.lo, pile.hi};
    {
        const double z_lo = pile_top + 0.5 * tuber_max_m;
        const double z_hi = pile_top + 1.5 * tuber_max_m;
        const double track = r_in - 2e-3;
        const double hx = std::sqrt(std::max(0.0, track * track - z_lo * z_lo)) - 0.5 * tuber_max_m;
        // The guard plate leans over the box on the descending side: tubers are added on the
        // box's side of it (at the source's height it stands inside the splints' inner ends).
        const double foot_x = wall_inner * std::cos(foot_angle);
        const double foot_z = wall_inner * std::sin(foot_angle);
        const auto guard_x_at = [&](double z) {
            if (std::fabs(guard_z - foot_z) < 1e-9)
                return std::max(foot_x, guard_x);
            return foot_x + (guard_x - foot_x) * (z - foot_z) / (guard_z - foot_z);
        };
        const double x_lo =
            std::max(-hx, std::max(guard_x_at(z_lo), guard_x_at(z_hi)) + 0.5 * tuber_max_m);
        if (hx - x_lo < 0.5 * tuber_max_m)
            return invalid({"/scene/geometry/splint_length_mm", "/scene/geometry/disc_diameter_mm"},
                           "the seed box inside the splints' inner ends (" + num4(1e3 * r_in) +
                               " mm) has no room to add tubers above the seed mass");
        out.seed_source =
            dem::Box{Vec3(x_lo, -0.9 * box_depth, z_lo), Vec3(hx, -0.1 * box_depth, z_hi)};
        // Tubers are added inside the sloped floor at the source's deepest point.
        const double floor_there =
            r_housing - std::max(0.0, 0.9 * box_depth - feed_depth) * std::tan(kFloorSlopeRad);
        if (std::hypot(hx, z_lo) > floor_there)
            return invalid(
                {"/scene/geometry/splint_length_mm", "/scene/geometry/splint_gap_fill_mm"},
                "the seed box's sloped floor (" + num4(kFloorSlopeRad / kDeg) + " deg, " +
                    num4(1e3 * floor_there) +
                    " mm from the shaft at the back) leaves no room to add tubers "
                    "above the seed mass");
    }

    geometry::Aabb domain;
    for (const MeterPart& part : out.parts) {
        const geometry::Aabb b = part.mesh.bounds();
        domain.add(b.lo);
        domain.add(b.hi);
    }
    domain.add(out.outlet.min);
    domain.add(out.outlet.max);
    domain.inflate(30e-3);
    out.domain = dem::Box{domain.lo, domain.hi};

    out.left_out = {
        "crank arms, sleeves and leaf-spring bodies: off the tubers' path; the spring acts through "
        "each splint's SpringFollower",
        "slideway cam and roller: their travel is each splint's cam bound",
        "clearing rollers and clearing switch: their strike is a prescribed tilt of the splint "
        "about its own tangential axis at mid-length (asin(s / arm), arm half the splint), "
        "turning about the limit-ring gap rather than the opened splint",
        "crank arm's inertia in the tilt: the tilt is prescribed, not driven by a force",
        "leaf-spring bending rotation theta1 with the opening (the arm's swing on the spring): "
        "the splint opens parallel to the disc face; it rocks only about its length under the "
        "tubers' torque",
        "limit ring: the follower's s >= 0",
        "frame, drive, shaft: carry no tuber",
        "seed hopper above the box: the seed mass is kept by insertion (seed_source)",
        "drop tube below the outlet: the fall to the bed is the free-flight stage"};
    const double to_deg = 1.0 / kDeg;
    out.assumptions = {
        "clearing rollers " + num4(2e3 * kRollerRadiusM) + " mm in diameter, " +
            num4(kRollerSpacingDeg) + " deg apart about clearing_release_angle_deg " +
            num4(g.clearing_release_angle_deg) +
            " deg, so that at the optimum 6 km/h all three lie between the angle after which an "
            "extra let go at the splint's outer end clears the clamp behind and the guard top A's "
            "limit, striking a switch tip on the splints' pitch circle (unpublished): each "
            "stroke rises while the tip climbs the roller (" +
            num4(strokes.rise_deg) +
            " deg of disc turn) and returns as fast as the leaf spring's " + num4(kPreloadN) +
            " N preload brings the " + num4(1e3 * follower_mass) + " g splint back (" +
            num4(1e3 * strokes.spring_return_s) + " ms, " + num4(strokes.return_deg) + " deg)" +
            (strokes.held_between_rollers ? "; the next roller takes the switch before it is back, "
                                            "so the splint stays tilted from the first roller to "
                                            "the last"
                                          : ""),
        "clearing switch lever half the splint's length (unpublished): the tilt is asin(shift / "
        "length)",
        "read-out at " + num4(readout_theta * to_deg) +
            " deg: when a tuber let go at the splint centre at the last roller (" +
            num4(strokes.last_top_deg) +
            " deg) has flown the study's clearing trajectory out of "
            "the pocket's " +
            num4(1e3 * capture_radius_m) + " mm capture sphere (" + num4(1e3 * freed_clear_s) +
            " ms)",
        "splint rocking about the radial line through its crank-arm attachment (the back of the "
        "plate on its centre line) against the leaf spring's end-moment stiffness E I / l2 = " +
            num4(rock_ref.stiffness_nm_rad) + " N m/rad (from its tip rotation " +
            num4(per_newton.tip_rotation_rad) + " rad/N), inertia of plate and cover " +
            num4(1e7 * rock_ref.inertia_kg_m2) + " g cm^2 (free period " +
            num4(1e3 * rock_ref.period_s) + " ms), damping " + num4(kRockDampingRatio) +
            " of critical, stop at +-" + num4(kRockStopRad) + " rad (unpublished)",
        "leaf-spring preload " + num4(kPreloadN) +
            " N at the limit ring (the study's smallest clamp force)",
        "seed box kept " + num4(100.0 * kPileFraction) + " % full of tubers up to " +
            num4(1e3 * pile_level) +
            " mm below the shaft, one largest tuber above the open splint's inner end where the "
            "cam starts closing it (" +
            num4(close_start * to_deg) +
            " deg), so tubers fall into the open clamp from the mass above (the hopper head is "
            "unpublished)",
        "seed-box wall straight from " + num4(foot_angle * to_deg) + " deg at " +
            num4(1e3 * wall_inner) + " mm from the shaft (the guard plate's foot) to " +
            num4(wall_angle * to_deg) + " deg at " + num4(1e3 * r_housing) +
            " mm, each end as near the drop as lets a tuber let go at the splint's inner end at "
            "the drop opening's end fly past it by half the largest tuber (unpublished)",
        "housing on the rising side above the seed mass " + num4(1e3 * r_standoff) +
            " mm from the shaft (unpublished): the splints' outer ends, the largest tuber and " +
            num4(1e3 * kHousingClearanceM) +
            " mm, so a tuber lying on it is out of the splints' reach and an extra falls free; "
            "it widens along a spiral from the mass's level (" +
            num4(standoff_from * to_deg - 360.0) +
            " deg) to the horizontal and steps back to the carrying channel's " +
            num4(1e3 * r_housing) + " mm at the top",
        "front cover " + num4(1e3 * box_depth) +
            " mm from the disc face (unpublished): the farther of " + num4(1e3 * kFrontRoomM) +
            " mm behind the splint at its widest gap and two of the largest tubers behind it at "
            "its filling gap (" +
            num4(1e3 * stack_depth) +
            " mm), so no tuber is held against the cover by one the disc or a splint carries; "
            "beyond " +
            num4(1e3 * feed_depth) + " mm off the disc the housing narrows at " +
            num4(kFloorSlopeRad / kDeg) +
            " deg towards the cover (the seed box's sloped floor, steeper than a tuber's angle "
            "of repose), so the mass runs down to the clamps",
        "drop tube's mouth (unpublished): over the drop opening the front cover and the frame "
        "plate behind the disc reach from the cover's " +
            num4(1e3 * r_cover) +
            " mm rim down to the outlet's top, so a tuber falling through the opening with an "
            "axial speed stays between them"};
    out.dimensions = {
        {"splint_pitch_circle_radius_mm", 1e3 * r_pitch},
        {"disc_plate_radius_mm", 1e3 * r_disc},
        {"splint_inner_radius_mm", 1e3 * r_in},
        {"splint_distance_mm", 1e3 * distance_m},
        {"clamp_pitch_deg", pitch * to_deg},
        {"housing_radius_mm", 1e3 * r_housing},
        {"carrying_channel_radius_mm", 1e3 * r_channel},
        {"box_depth_mm", 1e3 * box_depth},
        {"box_tuber_stack_mm", 1e3 * stack_depth},
        {"box_floor_slope_from_mm", 1e3 * feed_depth},
        {"box_floor_slope_deg", kFloorSlopeRad / kDeg},
        {"housing_radius_at_cover_mm", 1e3 * r_back},
        {"front_cover_radius_mm", 1e3 * r_cover},
        {"drop_chute_outlet_top_z_mm", 1e3 * z_top},
        {"housing_standoff_radius_mm", 1e3 * r_standoff},
        {"housing_standoff_from_deg", standoff_from * to_deg - 360.0},
        {"housing_standoff_full_deg", 0.0},
        {"housing_standoff_to_deg", 90.0},
        {"box_wall_angle_deg", wall_angle * to_deg},
        {"box_wall_inner_angle_deg", foot_angle * to_deg},
        {"guard_foot_angle_deg", foot_angle * to_deg},
        {"box_wall_slot_gap_mm", 1e3 * gap_at_wall},
        {"drop_opening_start_deg", open_start * to_deg},
        {"drop_opening_end_deg", open_end * to_deg},
        {"clamp_closed_deg", wrap_2pi(closed) * to_deg},
        {"cam_open_above_ring_mm", 1e3 * cam_params.open_m},
        {"cam_fill_above_ring_mm", 1e3 * cam_params.fill_m},
        {"leaf_spring_compliance_mm_n", 1e3 * per_newton.tip_displacement_m},
        {"leaf_spring_tip_rotation_rad_n", per_newton.tip_rotation_rad},
        {"spring_stiffness_n_m", stiffness},
        {"splint_rocking_stiffness_nm_rad", rock_ref.stiffness_nm_rad},
        {"splint_rocking_inertia_kg_m2", rock_ref.inertia_kg_m2},
        {"splint_rocking_period_ms", 1e3 * rock_ref.period_s},
        {"splint_rocking_damping_ratio", kRockDampingRatio},
        {"splint_rocking_pivot_behind_face_mm", 1e3 * (kCoverM + kSplintPlateM)},
        {"spring_preload_n", kPreloadN},
        {"spring_preload_deflection_mm", 1e3 * kPreloadN * per_newton.tip_displacement_m},
        {"clamp_force_at_fill_gap_n", kPreloadN + stiffness * cam_params.fill_m},
        {"splint_follower_mass_g", 1e3 * follower_mass},
        {"clearing_switch_push_mm", 1e3 * swing_m},
        {"clearing_switch_arm_mm", 1e3 * lever_arm_m},
        {"clearing_tilt_deg", std::asin(swing_m / lever_arm_m) * to_deg},
        {"clearing_roller_angles_deg_first", rollers.front()},
        {"clearing_roller_angles_deg_last", rollers.back()},
        {"clearing_roller_radius_mm", 1e3 * kRollerRadiusM},
        {"clearing_switch_radius_mm", 1e3 * r_pitch},
        {"clearing_contact_half_chord_mm", 1e3 * strokes.contact_half_chord_m},
        {"clearing_stroke_rise_deg", strokes.rise_deg},
        {"clearing_stroke_return_deg", strokes.return_deg},
        {"clearing_spring_return_ms", 1e3 * strokes.spring_return_s},
        {"clearing_switch_return_accel_m_s2", return_accel},
        {"clearing_switch_held_between_rollers", strokes.held_between_rollers ? 1.0 : 0.0},
        {"clearing_end_deg", strokes.end_deg},
        {"freed_tuber_clear_ms", 1e3 * freed_clear_s},
        {"readout_deg", readout_theta * to_deg},
        {"guard_top_radius_mm", 1e3 * std::hypot(guard_x, guard_z)},
        {"pocket_capture_radius_mm", 1e3 * capture_radius_m},
        {"pocket_centre_off_disc_mm", 1e3 * tuber_radius_m},
        {"clamp_force_max_n", kPreloadN + stiffness * spring_max_opening_m},
        {"seed_pile_top_z_mm", 1e3 * pile_top},
        {"meter_omega_rad_s", omega},
    };
    if (options.every_part)
        if (auto ok = detail::add_pickup_finger_every_part(out); !ok)
            return ok.error();
    return out;
}

} // namespace sowsim::meters
