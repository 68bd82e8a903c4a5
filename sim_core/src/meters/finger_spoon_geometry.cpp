// Static-and-dynamic finger-spoon clamping meter (maize, devices.md §2) as walls for the DEM level.
//
// Layout (world z up, rotor axis +y through the origin, angles from -z turning towards -x, the
// plate turning at +omega): the filling zone is centred at the bottom of the plate, then come the
// clearing zone (rising on the rear side, -x), the guiding zone (over the top) and the dropping
// zone (descending on the front side, +x), where the seed falls out of the opened finger through
// the open housing into the outlet below. Planter travel +x, so the bottom of the plate runs
// backwards.
//
// Parts (our reading of the study's figures; every unpublished size is in `dimensions`):
// - plate (rotor): the plate face (axial 0) with the 18 fixed spoons standing out of it towards
//   +y. A fixed spoon is the half of the concave ellipse 4 u^2 / L^2 + 4 v^2 / W^2 = 1 whose major
//   axis u is tilted from the radial direction by alpha towards the direction of motion; it stands
//   one seed width out of the plate (not printed: kSpoonHeightM) and its open side faces forward
//   (+v).
// - finger_kk (sprung): the moving (dynamic) spoon; it opens along +v (the groove's travel
//   reaches it 1:1 there: the follower linkage is not published). With clump seeds its face is
//   the fixed cup's arc, closed (s = 0) kClosedGapM in front of the cup, its back flat on the
//   cup's chord: a seed in the cup holds it open by about its thickness wherever it lies, so the
//   clamping force is the spring's for the thinnest seed too (a flat face on the major axis
//   leaves W/2 = 3.6 mm at the cup's deepest point, and never touches a seed thinner than
//   that). With one sphere per seed its face is that flat plate (see face_follows_cup). Its
//   SpringFollower carries the groove (finger_spoon_cam.hpp), the spring preload
//   (clamping.spring_force_n) and the follower mass.
// - seed_chamber: over the filling zone the channel between plate and cover (its outer wall
//   continues the housing) is open inwards (no hub), with an end wall on the dropping
//   side (a window lets the spoon pass). Beyond the spoon tops its floor slopes down to the
//   plate (kFloorSlopeDeg), so the seed mass beside the spoons slides onto their open tops:
//   seeds enter a spoon edge-on through its inner end or flat-side-down through its open top.
//   seeds_to_keep is the mass that fills the chamber to one seed length below the end wall's
//   window, counted over the lower half of the meter (the turning plate drags the bed up the
//   rising side).
// - housing: the outer wall just outside the spoons over the clearing and guiding zones (the
//   dropping zone is open outwards: the outlet) and the inner hub wall over the guiding and
//   dropping zones. The clearing zone is open inwards like the filling zone: seeds the rising
//   spoons carry out of the seed mass, or the brush strips, fall back to it past the hub (a hub
//   there made a channel in which the spoons paddled the seed mass up to the brush and crushed
//   it: 4-sphere seeds, crushed-seed limit at 0.86-1.07 s).
// - cover: the transparent front cover (axial offset one seed length beyond the spoons).
// - brush: the pig-bristle brush read as a comb across the channel a quarter into the clearing
//   zone (its outer end there, leaning 60 deg forward to its inner end), with a window the size
//   of a loaded spoon pair: seeds riding on top of the spoon or beside it are stripped inwards
//   and fall back into the chamber. The bristles give way: the comb is a sprung part that a
//   seed pressed against it by a spoon pushes along the spoons' path (a rigid comb crushed the
//   seeds queued at it).
#include "every_part.hpp"
#include "finger_spoon_cam.hpp"
#include "finger_spoon_mesh.hpp"
#include "sowsim/common/number_text.hpp"
#include "sowsim/analytic/kinematics.hpp"
#include "sowsim/meters/meter_geometry.hpp"
#include "sowsim/meters/one_sphere_seed.hpp"
#include "sowsim/meters/seed_shapes.hpp"
#include "sowsim/scene/job.hpp"

#include <algorithm>
#include <cmath>
#include <string>

namespace sowsim::meters {
namespace {

using detail::MeshAccumulator;
using detail::PlateFrame;

constexpr double kPi = 3.14159265358979323846;
constexpr double kDeg = kPi / 180.0;
constexpr double kMaxStepRad = 4.0 * kDeg; // arcs below the 5 deg flat-edge angle: smooth walls
constexpr int kCupSegments = 8;

// Unpublished sizes (our readings, reported in `dimensions`).
constexpr double kHousingClearanceM = 2.0e-3; // spoon/finger tips to the housing wall
// With clump seeds: the pair's end plate stands this far outside the cup's outermost point (so
// that it does not cut the cup's wall).
constexpr double kEndPlateOffsetM = 0.2e-3;
constexpr double kWindowClearanceM = 3.0e-3; // loaded spoon to the brush / end-wall window
constexpr double kBrushStandOutM = 8.0e-3;   // brush window above the spoon top
constexpr double kFingerPlateThicknessM = 1.5e-3;
// The closed moving spoon's face stands this far off the fixed cup (not published): thinner than
// any seed, and apart so that a seed on the empty spoon touches one wall, not two coincident ones.
constexpr double kClosedGapM = 0.3e-3;
// How far the spoon (and its finger) stands out of the plate, not printed: one seed width. The
// design rules put the seed's length along the cup (1.2 l >= L >= l sin alpha) and its thickness
// across it (1.5 w >= W >= 1.2 t), so the seed's width lies along the axis; the spoon is as tall
// as the mean width of the study's four graded maize classes (devices.md section 2 table: 9.24,
// 6.40, 10.45, 6.31 mm). Hardware, so not the job's population. A spoon L = 13.5 mm tall held
// two seeds one over the other, both under the flat finger (probe census at the start of the
// clearing zone: 4.1 seeds per spoon, half of them in the outer axial half), which clamped them
// together past the brush.
constexpr double kSpoonHeightM = 1e-3 * (9.24 + 6.40 + 10.45 + 6.31) / 4.0;
constexpr double kFollowerRodAreaM2 = 12.0e-6; // 4 x 3 mm steel rod, groove roller to finger
constexpr double kRollerMassKg = 3.0e-3;
constexpr double kSteelDensity = 7850.0;
constexpr double kPileFraction = 0.6; // random packing of the seed mass
constexpr double kCombLeanDeg = 60.0; // brush comb, from the radial line
constexpr double kSourceLayers = 6.0; // seed source height above the pile, in seed lengths
// Chamber floor beyond the spoon tops, sloping down towards the plate (from the horizontal at the
// bottom of the plate): steeper than maize on steel slides (friction angle ~17-22 deg), so the
// seed mass beside the spoons is fed onto their open tops.
constexpr double kFloorSlopeDeg = 45.0;
// Pig-bristle brush read as a comb that gives way along the spoons' path (our figures: a bristle
// tuft's effective mass, a preload that stops a free seed sliding on the spoon, a soft spring
// over one seed length, damped near critically).
constexpr double kBrushMassKg = 5.0e-3;
constexpr double kBrushPreloadN = 0.05;
constexpr double kBrushStiffnessNm = 5.0;
constexpr double kBrushDampingNsM = 0.3;

// The one-sphere seed (dem_coarse): a flat kernel fills the pocket edge-on, its length along the
// cup and its width along the spoon's height; its volume-equivalent sphere is far smaller than
// both, so two to five of them fit where one kernel does.
constexpr OneSphereRule kOneSphereRule = OneSphereRule::arithmetic_mean_diameter;

constexpr const char* kPlateMaterial = "steel (carbon, Q235/45#/65Mn)";
constexpr const char* kHousingMaterial = "stainless steel 304";
constexpr const char* kCoverMaterial = "PMMA (acrylic, plexiglass)";
constexpr const char* kBrushMaterial = "nylon (PA6/PA66)"; // no keratin row: nearest bristle

// The fewest spheres per seed whose clump fits every weighted class's mean seed within the fit's
// tolerances (seed_shapes.hpp): its thickness is the seed's T, so it enters the filling slot
// edge-on wherever T is narrower than the slot. 0 when no count up to 16 fits every class.
int fewest_clump_spheres(const analytic::SeedPopulation& seeds) {
    for (int n = 2; n <= 16; ++n) {
        bool all = true;
        for (const analytic::SeedClass& c : seeds.classes) {
            if (!(c.weight > 0.0))
                continue;
            double m[3] = {c.length_mm.mean, c.width_mm.mean, c.thickness_mm.mean};
            std::sort(m, m + 3, [](double a, double b) { return a > b; });
            if (!fit_seed_clump(shape_of_class(c.name), {1e-3 * m[0], 1e-3 * m[1], 1e-3 * m[2]},
                                n)) {
                all = false;
                break;
            }
        }
        if (all)
            return n;
    }
    return 0;
}

Error invalid(std::vector<std::string> paths, const std::string& message) {
    Error e{ErrorCode::invalid_value, message, {}};
    for (std::string& p : paths)
        e.fields.push_back({std::move(p), message});
    return e;
}

// A spoon pair in the plate plane at angle theta: ellipse centre, major axis u, opening v.
struct SpoonFrame {
    Vec3 centre;
    Vec3 u;
    Vec3 v;
};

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

// The moving spoon (the study's dynamic spoon) at s = 0: its face is the fixed cup's own arc
// kClosedGapM in front of it, so the groove's travel s along the cup's opening v leaves a
// crescent s + kClosedGapM wide (along v) between the two spoons, and the spring closes it onto
// a seed of any thickness wherever the seed lies along the cup. Its back is flat on the cup's
// chord, meeting the face at the cup's ends, and its top is closed: the moving spoon is one
// closed shell, so no seed rests in a hollow behind or inside it. (A face stopped short of the
// cup's ends, with flat end faces, let a 3 mm sphere in through an end face as the spoon closed
// on it there.)
void add_moving_spoon(MeshAccumulator& m, const PlateFrame& frame, const SpoonFrame& s,
                      double half_length_m, double cup_depth_m, double height_m) {
    std::vector<Vec3> face = cup_polyline(s, half_length_m, cup_depth_m);
    for (Vec3& q : face)
        q += kClosedGapM * s.v;
    m.add_extruded_polyline(frame, face, 0.0, height_m);
    const Vec3 up = height_m * frame.axis;
    m.add_quad(face.back(), face.front(), face.front() + up, face.back() + up);
    const std::uint32_t mid = m.add_vertex(0.5 * (face.front() + face.back()) + up);
    std::uint32_t prev = m.add_vertex(face.front() + up);
    for (std::size_t i = 1; i < face.size(); ++i) {
        const std::uint32_t next = m.add_vertex(face[i] + up);
        m.add_triangle(mid, prev, next);
        prev = next;
    }
}

dem::Box box_of(const geometry::Aabb& b) {
    return dem::Box{b.lo, b.hi};
}

} // namespace

Result<MeterGeometry> build_finger_spoon_geometry(const scene::Scene& scene,
                                                  const GeometryOptions& options) {
    const analytic::FingerSpoonParams& p = scene.analytic.finger_spoon;
    const analytic::FingerSpoonGeometry& g = p.geometry;

    // --- inputs ---------------------------------------------------------------------------
    const analytic::OperatingValues op = analytic::operating_values(p.operating.point, g.spoons);
    if (!op.ok)
        return Error::at(ErrorCode::invalid_value, "/scene/operating", op.message);
    const double omega = 2.0 * kPi * op.meter_speed_rpm / 60.0;
    double seed_len_max_m = 0.0, seed_volume_m3 = 0.0, weights = 0.0;
    for (const analytic::SeedClass& c : p.seeds.classes) {
        seed_len_max_m = std::max(seed_len_max_m, 1e-3 * (c.length_mm.mean + 2.0 * c.length_mm.sd));
        seed_volume_m3 +=
            c.weight * kPi / 6.0 * 1e-9 * c.length_mm.mean * c.width_mm.mean * c.thickness_mm.mean;
        weights += c.weight;
    }
    if (!(seed_len_max_m > 0.0) || !(weights > 0.0))
        return Error::at(ErrorCode::invalid_value, "/scene/seeds",
                         "the seed population has no sized class");
    seed_volume_m3 /= weights;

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
    auto groove_r = detail::finger_groove(g.cam_segments, g.filling_zone_deg, arm_shift_mm);
    if (!groove_r.ok())
        return groove_r.take_error();
    const detail::FingerGroove& groove = groove_r.value();

    const double r2 = 1e-3 * g.rotation_radius_mm;
    const double tilt = g.spoon_tilt_deg * kDeg;
    const double half_len = 0.5e-3 * g.clamping_depth_mm;  // a = L / 2
    const double cup_depth = 0.5e-3 * g.clamping_width_mm; // b = W / 2
    const double spoon_height = kSpoonHeightM;
    const double max_opening = 1e-3 * groove.max_opening_mm + cup_depth;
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
    const bool face_follows_cup = options.spheres_per_seed > 1;
    const double closed_gap = face_follows_cup ? kClosedGapM : 0.0;
    const double pitch = 2.0 * kPi / g.spoons;

    PlateFrame frame; // origin 0, axis +y, reference -z

    // --- extents of one spoon pair (cup and finger over its whole stroke) -------------------
    double r_in = r2, r_out = r2, ang_lo = 0.0, ang_hi = 0.0;
    {
        const SpoonFrame s = spoon_frame(frame, 0.0, r2, tilt, cup_depth);
        std::vector<Vec3> pts = cup_polyline(s, half_len, cup_depth);
        for (double open : {0.0, max_opening})
            for (double side : {-1.0, 1.0})
                pts.push_back(s.centre + side * half_len * s.u + (open + closed_gap) * s.v);
        for (const Vec3& q : pts) {
            r_in = std::min(r_in, frame.radius_of(q));
            r_out = std::max(r_out, frame.radius_of(q));
            ang_lo = std::min(ang_lo, frame.angle_of(q));
            ang_hi = std::max(ang_hi, frame.angle_of(q));
        }
    }
    const double footprint = ang_hi - ang_lo + kHousingClearanceM / r2;
    if (footprint >= pitch)
        return invalid({"/scene/geometry/spoons", "/scene/geometry/rotation_radius_mm",
                        "/scene/geometry/clamping_depth_mm", "/scene/geometry/spoon_tilt_deg"},
                       std::to_string(g.spoons) +
                           " spoon pairs overlap around the plate: one "
                           "pair (spoon and its finger opened " +
                           num4(1e3 * max_opening) + " mm) spans " + num4(footprint / kDeg) +
                           " deg at R2 = " + num4(g.rotation_radius_mm) + " mm, the pitch is " +
                           num4(pitch / kDeg) + " deg");

    // Seed room beside the spoon track: two seed lengths inside it (stripped seeds fall back
    // there); none outside it, also in the chamber: a seed riding on the spoon's outer end would
    // be pinched where a wider chamber steps (or ramps) back to the housing, as a first DEM run
    // of the whole meter showed.
    // With clump seeds each pair's outer end is closed by an end plate on the rotor (see
    // end_plate below) and the housing stands half the smallest clump sphere's radius outside it.
    // Clump spheres are the seed's thickness (1.2-5.4 mm for the maize classes' means -3 sd, the
    // draw's lower bound) and a 2 mm band let them into it: a sphere whose centre lies outside
    // the radius of the rotor edge that pushes it is driven into the housing (the normal points
    // outwards) and was crushed there by the cup's tip or the groove-held finger's outer corner
    // (probe, 3-sphere clump, 1 s: 8 crushed at the pair's outer end, u 6.5-10.3 mm along the
    // cup, against the plate, the finger or a seed caught the same way). No sphere's centre gets
    // outside the end plate's radius, so the end plate's edges push every seed inwards. A band
    // wider than the thickest seed instead (9.8 mm) let the seeds ride in it up to the brush,
    // where 15 were crushed in 2 s. The one-sphere seeds (5.7 mm and more) never enter 2 mm.
    double thinnest_m = 1e9;
    for (const analytic::SeedClass& c : p.seeds.classes)
        thinnest_m =
            std::min(thinnest_m, 1e-3 * std::max(c.thickness_mm.mean - 3.0 * c.thickness_mm.sd,
                                                 0.3 * c.thickness_mm.mean));
    const double r_end_plate = r_out + kEndPlateOffsetM;
    const double r_housing =
        face_follows_cup ? r_end_plate + 0.25 * thinnest_m : r_out + kHousingClearanceM;
    const double r_hub = r_in - 2.0 * seed_len_max_m;
    const double r_chamber = r_housing;
    const double r_plate = r_chamber + 5e-3;
    const double cover_gap = spoon_height + seed_len_max_m;
    const double r_floor_cover =
        r_chamber - std::tan(kFloorSlopeDeg * kDeg) * (cover_gap - spoon_height);
    const double groove_outer_m = 1e-3 * (g.cam_base_radius_mm + groove.closed_travel_mm);
    if (r_hub <= 0.0)
        return invalid({"/scene/geometry/rotation_radius_mm"},
                       "R2 = " + num4(g.rotation_radius_mm) +
                           " mm leaves no hub inside the spoons (the seed channel would reach "
                           "the axis)");
    if (groove_outer_m >= r_hub)
        return invalid({"/scene/geometry/cam_base_radius_mm", "/scene/geometry/cam_segments"},
                       "the cam groove (base radius " + num4(g.cam_base_radius_mm) +
                           " mm + travel " + num4(groove.closed_travel_mm) +
                           " mm) reaches into the seed channel (hub wall at " + num4(1e3 * r_hub) +
                           " mm)");

    // --- zones (angles increase with the rotation) -------------------------------------------
    const double fill_start = -0.5 * g.filling_zone_deg * kDeg; // filling centred at the bottom
    const double fill_end = fill_start + g.filling_zone_deg * kDeg;
    const double clear_end = fill_end + g.clearing_zone_deg * kDeg;
    const double guide_end = clear_end + g.guiding_zone_deg * kDeg;
    const double drop_end = guide_end + g.dropping_zone_deg * kDeg;
    const double brush_angle = fill_end + 0.25 * g.clearing_zone_deg * kDeg;
    const double window_lo = r_in - kWindowClearanceM;
    const double window_hi = r_out + kWindowClearanceM;
    const double window_top = spoon_height + kWindowClearanceM;
    // The brush lets a seed standing edge-on in the spoon pass (it may stand out of the spoon by
    // up to its length less the spoon height); a rigid bar lower pinched such a seed against
    // the spoon (whole-meter run with 17-sphere seeds: overlap guard at 0.54 s).
    const double brush_window_top = std::min(cover_gap, spoon_height + kBrushStandOutM);
    const double brush_give_m = seed_len_max_m; // a pinched seed pushes it this far at most

    MeterGeometry out;
    out.rotor = {Vec3::Zero(), frame.axis, frame.reference, omega};
    out.travel_dir = Vec3::UnitX();
    out.fill_start_rad = fill_start;
    out.fill_end_rad = fill_end;
    out.readout_rad = clear_end;
    out.release_rad = guide_end;

    auto rotating = geometry::RigidMotion::rotating(frame.origin, frame.axis, omega);
    if (!rotating.ok())
        return rotating.take_error();

    // --- plate with the fixed spoons (rotor) --------------------------------------------------
    std::vector<double> spoon_angles;
    MeshAccumulator plate;
    plate.add_annular_sector(frame, 0.0, r_plate, 0.0, 2.0 * kPi, 0.0, kMaxStepRad);
    for (int k = 0; k < g.spoons; ++k) {
        // Pocket 0 reaches the drop first, half a pitch before it at t = 0.
        const double theta = fill_start + wrap_2pi(guide_end - (k + 0.5) * pitch - fill_start);
        spoon_angles.push_back(theta);
        const SpoonFrame s = spoon_frame(frame, theta, r2, tilt, cup_depth);
        plate.add_extruded_polyline(frame, cup_polyline(s, half_len, cup_depth), 0.0, spoon_height);
        if (face_follows_cup) {
            // End plate: an arc at the pair's outer end from the cup's outermost point to the
            // moving spoon's outer corner at the filling opening, so the crescent between the
            // spoons has no mouth towards the housing (a seed in it sliding outwards along the
            // cup stops at the end plate and turns with the pair).
            const std::vector<Vec3> cup = cup_polyline(s, half_len, cup_depth);
            std::size_t outermost = 0;
            for (std::size_t i = 0; i < cup.size(); ++i)
                if (frame.radius_of(cup[i]) > frame.radius_of(cup[outermost]))
                    outermost = i;
            const Vec3 corner =
                s.centre + half_len * s.u + (1e-3 * groove.filling_opening_mm + closed_gap) * s.v;
            double a0 = frame.angle_of(cup[outermost]), a1 = frame.angle_of(corner);
            a1 = a0 + wrap_pi(a1 - a0);
            plate.add_arc_band(frame, r_end_plate, std::min(a0, a1), std::max(a0, a1), 0.0,
                               spoon_height, kMaxStepRad);
        }
    }
    auto plate_mesh = plate.build("finger-spoon plate");
    if (!plate_mesh.ok())
        return plate_mesh.take_error();
    out.rotor_part = 0;
    out.parts.push_back({"plate", PartRole::rotor, std::move(plate_mesh.value()), rotating.value(),
                         kPlateMaterial, std::nullopt});

    // --- dynamic fingers (sprung) --------------------------------------------------------------
    // The moving spoon as a steel shell (its face arc and its flat back) on the follower rod.
    double face_arc_m = 0.0;
    if (face_follows_cup) {
        const std::vector<Vec3> arc =
            cup_polyline(spoon_frame(frame, 0.0, r2, tilt, cup_depth), half_len, cup_depth);
        for (std::size_t i = 1; i < arc.size(); ++i)
            face_arc_m += (arc[i] - arc[i - 1]).norm();
    }
    const double follower_mass =
        kSteelDensity * ((2.0 * half_len + face_arc_m) * spoon_height * kFingerPlateThicknessM +
                         kFollowerRodAreaM2 * (r2 - 1e-3 * g.cam_base_radius_mm)) +
        kRollerMassKg;
    // What a spoon pair carries lies within its outline as it stands open over the filling zone:
    // the read-out counts seed centres within the farthest corner of that outline (the moving
    // spoon's end at the filling opening) of the cup's centroid. A sphere of L / 2 missed the
    // seeds the pair carries at its outer end, pressed against the housing by the moving spoon's
    // end (probe, seed 7: 6 of 21 counted releases, 8.1-8.7 mm from the centroid).
    const double capture_radius = std::hypot(
        half_len, 1e-3 * groove.filling_opening_mm + closed_gap + 4.0 * cup_depth / (3.0 * kPi));
    // Not printed: a soft spring whose force doubles over the groove's full stroke.
    const double stiffness =
        p.clamping.spring_force_n / (1e-3 * std::max(groove.max_opening_mm, 1.0));
    for (int k = 0; k < g.spoons; ++k) {
        const double theta = spoon_angles[static_cast<std::size_t>(k)];
        const SpoonFrame s = spoon_frame(frame, theta, r2, tilt, cup_depth);
        MeshAccumulator finger;
        if (face_follows_cup)
            add_moving_spoon(finger, frame, s, half_len, cup_depth, spoon_height);
        else
            finger.add_quad(s.centre - half_len * s.u, s.centre + half_len * s.u,
                            s.centre + half_len * s.u + spoon_height * frame.axis,
                            s.centre - half_len * s.u + spoon_height * frame.axis);
        char name[32];
        std::snprintf(name, sizeof name, "finger_%02d", k);
        auto mesh = finger.build(name);
        if (!mesh.ok())
            return mesh.take_error();
        SpringFollower spring;
        spring.direction = s.v;
        spring.mass_kg = follower_mass;
        spring.preload_n = p.clamping.spring_force_n;
        spring.stiffness_n_m = stiffness;
        spring.cam = groove.opening;
        spring.phase_offset_rad = theta - fill_start;
        spring.max_opening_m = max_opening;
        out.parts.push_back({name, PartRole::sprung, std::move(mesh.value()), rotating.value(),
                             kPlateMaterial, spring});
        Pocket pocket;
        pocket.index = k;
        pocket.part = 0;
        pocket.centre_m = frame.point(r2, theta, 0.5 * spoon_height);
        pocket.capture_radius_m = capture_radius;
        pocket.phase0_rad = theta;
        out.pockets.push_back(pocket);
    }

    // --- seed chamber over the filling zone ---------------------------------------------------
    {
        MeshAccumulator chamber;
        chamber.add_arc_band(frame, r_chamber, fill_start, fill_end, 0.0, spoon_height,
                             kMaxStepRad);
        chamber.add_cone_band(frame, r_chamber, r_floor_cover, fill_start, fill_end, spoon_height,
                              cover_gap, kMaxStepRad);
        // End wall on the dropping side, with the spoon's window.
        chamber.add_radial_strip(frame, fill_start, r_hub, window_lo, 0.0, cover_gap);
        chamber.add_radial_strip(frame, fill_start, window_lo, window_hi, window_top, cover_gap);
        chamber.add_radial_strip(frame, fill_start, window_hi, r_chamber, 0.0, cover_gap);
        if (auto ok = detail::add_stationary_part(out, "seed_chamber",
                                                  chamber.build("seed chamber"), kHousingMaterial);
            !ok)
            return ok.take_error();
    }

    // --- housing: hub outside the filling zone, outer wall over clearing and guiding ----------
    {
        MeshAccumulator housing;
        housing.add_arc_band(frame, r_hub, clear_end, fill_start + 2.0 * kPi, 0.0, cover_gap,
                             kMaxStepRad);
        // Beyond the spoon tops the outer wall keeps the chamber floor's slope: where a
        // cylinder met the sloping floor at the end of the filling zone, seeds sliding down it
        // fell through the step out of the meter (24 of 522 removed in the 20-spacing job).
        const auto outer_wall = [&](double a0, double a1) {
            housing.add_arc_band(frame, r_housing, a0, a1, 0.0, spoon_height, kMaxStepRad);
            housing.add_cone_band(frame, r_housing, r_floor_cover, a0, a1, spoon_height, cover_gap,
                                  kMaxStepRad);
        };
        outer_wall(fill_end, guide_end);
        if (fill_start + 2.0 * kPi - drop_end > 1e-6) // zones short of 360 deg: closed there
            outer_wall(drop_end, fill_start + 2.0 * kPi);
        if (auto ok = detail::add_stationary_part(out, "housing", housing.build("housing"),
                                                  kHousingMaterial);
            !ok)
            return ok.take_error();
    }

    // --- cover -------------------------------------------------------------------------------
    {
        MeshAccumulator cover;
        cover.add_annular_sector(frame, 0.0, r_plate, 0.0, 2.0 * kPi, cover_gap, kMaxStepRad);
        if (auto ok =
                detail::add_stationary_part(out, "cover", cover.build("cover"), kCoverMaterial);
            !ok)
            return ok.take_error();
    }

    // --- brush: a comb across the channel with the loaded spoon's window ----------------------
    {
        MeshAccumulator brush;
        // The comb leans 60 deg from the radial line, its inner end ahead of its outer end, so a
        // seed the spoon pushes into it slides inwards off the spoon (into the channel beside the
        // hub) instead of being pinched.
        const auto comb_angle = [&](double r) {
            return brush_angle +
                   std::tan(kCombLeanDeg * kDeg) * (r_housing - r) / (0.5 * (r_housing + r_hub));
        };
        const auto comb = [&](double r0, double r1, double a0, double a1) {
            brush.add_quad(frame.point(r0, comb_angle(r0), a0), frame.point(r1, comb_angle(r1), a0),
                           frame.point(r1, comb_angle(r1), a1),
                           frame.point(r0, comb_angle(r0), a1));
        };
        comb(r_hub, window_lo, 0.0, cover_gap);
        if (brush_window_top < cover_gap - 0.5e-3)
            comb(window_lo, window_hi, brush_window_top, cover_gap);
        if (r_housing - window_hi > 0.5e-3)
            comb(window_hi, r_housing, 0.0, cover_gap);
        auto mesh = brush.build("brush");
        if (!mesh.ok())
            return mesh.take_error();
        SpringFollower bristles;
        bristles.direction = frame.tangential(brush_angle);
        bristles.direction_in_world = true;
        bristles.mass_kg = kBrushMassKg;
        bristles.preload_n = kBrushPreloadN;
        bristles.stiffness_n_m = kBrushStiffnessNm;
        bristles.damping_n_s_m = kBrushDampingNsM;
        bristles.max_opening_m = brush_give_m;
        out.parts.push_back(
            {"brush", PartRole::sprung, std::move(mesh.value()), {}, kBrushMaterial, bristles});
    }

    // --- seed mass: pile at the bottom of the chamber ------------------------------------------
    // As much seed as fills the chamber up to one seed length below the end wall's window
    // (higher, seeds trickle through it into the dropping zone or are pinched in it by the
    // entering spoon).
    const double half_fill = 0.5 * g.filling_zone_deg * kDeg;
    double pile_top = -(r_in - seed_len_max_m);
    if (half_fill < 0.5 * kPi)
        pile_top = -window_hi * std::cos(half_fill) - seed_len_max_m;
    pile_top = std::max(pile_top, -r_chamber + seed_len_max_m);
    geometry::Aabb pile;
    double pile_volume = 0.0;
    {
        const double step = 1e-3;
        for (double x = -r_chamber; x <= r_chamber; x += step)
            for (double z = -r_chamber; z <= pile_top; z += step) {
                const double r = std::hypot(x, z);
                const double ang = std::atan2(-x, -z); // frame angle of (x, ., z)
                if (r <= r_chamber && std::abs(ang) <= half_fill) {
                    // axial room at this radius: the full gap inside the sloping floor
                    const double width =
                        r <= r_floor_cover
                            ? cover_gap
                            : spoon_height + (r_chamber - r) / std::tan(kFloorSlopeDeg * kDeg);
                    pile_volume += step * step * width;
                    pile.add(Vec3(x, 0.0, z));
                }
            }
    }
    if (pile.empty())
        return invalid({"/scene/geometry/filling_zone_deg"},
                       "a " + num4(g.filling_zone_deg) +
                           " deg filling zone leaves no room for the seed mass in the chamber");
    out.seeds_to_keep =
        std::max(1, static_cast<int>(std::lround(kPileFraction * pile_volume / seed_volume_m3)));
    pile.add(Vec3(pile.lo.x(), cover_gap, pile_top + seed_len_max_m));
    pile.add(Vec3(pile.hi.x(), 0.0, pile.lo.z()));
    // The mass is counted over the whole lower half on the rising side, up to the chamber's end
    // wall: the turning plate and spoons drag the bed up the rising side as in a drum, and a
    // count over the pile's own box topped the meter up to 2000 seeds in 2.5 s (one sphere per
    // seed) while the bed climbed to 100 deg. So the seed mass is fixed and the bed takes the
    // shape the plate gives it.
    out.seed_region =
        dem::Box{Vec3(-r_housing, 0.0, -r_chamber),
                 Vec3(std::max(pile.hi.x(), r_chamber * std::sin(std::min(half_fill, 0.5 * kPi))),
                      cover_gap, 0.0)};
    {
        // Above the pile, clear of the spoon track (seeds are not inserted into a passing spoon)
        // and inside the filling zone's wedge (the end walls reach in to the hub only). Tall:
        // the top-up adds seeds only where the box is free, and a box two seed lengths tall
        // added ~200 seeds/s, so the pile was still building when counting began (whole-meter
        // run, 4-sphere seeds: 175 of 245 seeds in at 0.84 s, 2 of 12 counted spoons filled).
        const double track = r_in - kWindowClearanceM;
        const double z_lo = pile_top + 0.5 * seed_len_max_m;
        double z_hi = z_lo, hx = 0.0;
        for (double layers = kSourceLayers; layers >= 2.0; layers -= 0.5) {
            z_hi = std::min(pile_top + layers * seed_len_max_m, -0.5 * r_hub);
            hx = std::sqrt(std::max(0.0, track * track - z_lo * z_lo));
            if (half_fill < 0.5 * kPi)
                hx = std::min(hx, std::abs(z_hi) * std::tan(half_fill) - 0.5 * seed_len_max_m);
            if (hx >= seed_len_max_m)
                break;
        }
        if (hx < 0.5 * seed_len_max_m)
            return invalid({"/scene/geometry/filling_zone_deg"},
                           "the seed chamber over a " + num4(g.filling_zone_deg) +
                               " deg filling zone has no room above the seed mass to add seeds");
        out.seed_source =
            dem::Box{Vec3(-hx, 0.1 * cover_gap, z_lo), Vec3(hx, 0.9 * cover_gap, z_hi)};
    }

    // --- outlet below the dropping zone --------------------------------------------------------
    const Vec3 release_point = frame.point(r2, guide_end, 0.5 * spoon_height);
    const double x_lo = release_point.x() - 25e-3, x_hi = release_point.x() + 35e-3;
    double z_top = release_point.z();
    for (int i = 0; i < 360; ++i) {
        const double ang = i * kDeg;
        const double rel = wrap_2pi(ang - fill_start);
        const bool in_fill = rel <= g.filling_zone_deg * kDeg;
        const double r_lo = in_fill ? 0.0 : r_hub;
        const double r_hi = in_fill ? r_chamber : r_housing;
        for (double r = r_lo; r <= r_hi; r += 1e-3) {
            const Vec3 q = frame.point(r, ang, 0.0);
            if (q.x() >= x_lo && q.x() <= x_hi && q.z() < z_top)
                z_top = q.z();
        }
    }
    z_top -= 5e-3;
    out.outlet = dem::Box{Vec3(x_lo, -5e-3, z_top - 50e-3), Vec3(x_hi, cover_gap + 5e-3, z_top)};
    out.drop_point_m = Vec3(release_point.x(), release_point.y(), z_top);

    geometry::Aabb domain;
    for (const MeterPart& part : out.parts) {
        const geometry::Aabb b = part.mesh.bounds();
        domain.add(b.lo);
        domain.add(b.hi);
    }
    domain.add(out.outlet.min);
    domain.add(out.outlet.max);
    domain.inflate(20e-3);
    out.domain = box_of(domain);

    out.left_out = {
        "cam groove and rollers: no seed touches them; the groove acts through each finger's "
        "SpringFollower (travel from cam_segments, arc arm)",
        "arc arm linkage: only its effect on the filling-zone groove is modelled",
        "drive shaft, bearings, frame: carry no seed",
        "seed hopper above the chamber: the seed mass is kept by insertion (seed_source)",
        "single bristles: the pig-bristle brush is one comb with a spoon-sized window that gives "
        "way as a whole along the spoons' path (" +
            num4(kBrushPreloadN) + " N + " + num4(kBrushStiffnessNm) + " N/m, up to " +
            num4(1e3 * brush_give_m) + " mm)",
        "seed tube below the outlet: the fall to the belt is the free-flight stage",
        "gravity and centrifugal load on the finger follower (the engine's follower feels only "
        "the spring, the groove and the seeds)"};
    // The filling slot. With the flat face (one sphere per seed) the cup's ends lie on the face's
    // closed line, so between them and the opened face the slot is the filling opening wide; at
    // the cup's deepest point W / 2 more. With the face that follows the cup it is a crescent as
    // wide (along the opening v) as the filling opening plus the closed gap, from end to end. The
    // design rule 1.5 w >= W >= 1.2 t sizes it to the seed's thickness: a flat seed drops into it
    // edge-on through the spoon's inner end (which faces up at the bottom of the plate). The
    // open top of the spoon faces along the horizontal axis; the sloping chamber floor feeds the
    // seed mass onto it, and a seed lying on it enters where it fits the opened pocket's
    // outline (the cup's length by the slot at its deepest point). The spoon's height (one seed
    // width) does not bound the entry: a seed standing out of the pocket is still clamped while
    // its centre lies below the finger's top edge (every class: half a seed below one seed width).
    const double slot_end_mm = groove.filling_opening_mm + 1e3 * closed_gap;
    const double slot_centre_mm = slot_end_mm + (face_follows_cup ? 0.0 : 1e3 * cup_depth);
    const double top_entry_mm = std::min(slot_centre_mm, 1e3 * 2.0 * half_len);
    // Every class must fit: a mixture whose large classes cannot enter would fill with its
    // small seeds only and report their fill as the mixture's.
    out.one_sphere_rule = thickness_clump_spheres(options.spheres_per_seed)
                              ? OneSphereRule::thickness_clump
                              : kOneSphereRule;
    double d_eq_max_mm = 0.0, t_of_max_mm = 0.0;
    std::string class_of_max;
    for (const analytic::SeedClass& c : p.seeds.classes) {
        if (!(c.weight > 0.0))
            continue;
        double m[3] = {c.length_mm.mean, c.width_mm.mean, c.thickness_mm.mean};
        std::sort(m, m + 3, [](double a, double b) { return a > b; });
        const double d = 1e3 * one_sphere_diameter_m(kOneSphereRule, shape_of_class(c.name),
                                                     {1e-3 * m[0], 1e-3 * m[1], 1e-3 * m[2]});
        if (d > d_eq_max_mm) {
            d_eq_max_mm = d;
            t_of_max_mm = c.thickness_mm.mean;
            class_of_max = c.name;
        }
    }
    const int clump_spheres = fewest_clump_spheres(p.seeds);
    if (d_eq_max_mm > slot_end_mm && d_eq_max_mm > top_entry_mm) {
        const std::string remedy =
            clump_spheres > 0
                ? "set dem.spheres_per_seed >= " + std::to_string(clump_spheres) +
                      " in the job (the fewest spheres whose clump fits every class's mean "
                      "seed with its length, width and thickness: a clump T thick enters the "
                      "slot edge-on), or use dem_fine"
                : "use dem_fine (multi-sphere seeds fitted to length, width and thickness)";
        out.one_sphere_refusal =
            "one sphere per seed cannot represent the finger-spoon clamp: the filling slot "
            "between the spoon's ends and the opened finger is " +
            num4(slot_end_mm) + " mm wide (" + num4(slot_centre_mm) +
            " mm at the cup's deepest point, W / 2 = " + num4(1e3 * cup_depth) +
            " mm more), sized to the seed's thickness (class " + class_of_max + ": mean " +
            num4(t_of_max_mm) + " mm, a flat seed enters edge-on), while its one-sphere seed (" +
            describe(kOneSphereRule) + ", " + num4(d_eq_max_mm) +
            " mm) does not fit it, nor the spoon's open top (" + num4(top_entry_mm) +
            " mm: the opened pocket's narrowest side), so its seeds would fill no spoon; " + remedy;
    }

    out.assumptions = {
        "finger-spoon brush: the comb gives way along the spoons' path against " +
            num4(kBrushPreloadN) + " N preload + " + num4(kBrushStiffnessNm) + " N/m, mass " +
            num4(1e3 * kBrushMassKg) + " g, damping " + num4(kBrushDampingNsM) + " N s/m, up to " +
            num4(1e3 * brush_give_m) +
            " mm (not published: the preload strips a free seed, a seed pinched by a spoon "
            "pushes it aside)",
        "finger-spoon spoon height: the spoons and fingers stand " + num4(1e3 * spoon_height) +
            " mm out of the plate (not published: one seed width, the mean width of the four "
            "graded maize classes; the seed lies with its length along the cup and its "
            "thickness across it, so a taller spoon holds a second seed over the clamped one)",
        "finger-spoon seed chamber: the floor beyond the spoon tops slopes " +
            num4(kFloorSlopeDeg) +
            " deg down to the plate (not published: steeper than maize slides on steel, so the "
            "seed mass reaches the spoons' open tops)",
        "finger-spoon seed mass: " + std::to_string(out.seeds_to_keep) +
            " seeds kept in the lower half of the meter, what fills the chamber at rest up to " +
            num4(-1e3 * pile_top) +
            " mm below the axis, one seed length below the chamber end wall's window (not "
            "published: the study's seed level is not given)"};
    out.assumptions.push_back(
        face_follows_cup
            ? "finger-spoon moving spoon: its face follows the fixed cup's arc, closed " +
                  num4(1e3 * kClosedGapM) +
                  " mm in front of it, and the groove's travel moves it 1:1 along the cup's "
                  "opening (not published: the study gives the travels, not the follower "
                  "linkage), so the spring clamps a seed of any thickness; an end plate on the "
                  "plate closes the pair's outer end out to the moving spoon's corner at the "
                  "filling opening, and the housing stands " +
                  num4(1e3 * (r_housing - r_end_plate)) +
                  " mm outside it (not published: half the thinnest clump sphere's radius, so "
                  "no seed is wedged between a moving edge and the housing)"
            : "finger-spoon moving spoon (one sphere per seed): its face is flat on the cup's "
              "major axis, " +
                  num4(1e3 * cup_depth) +
                  " mm from the cup's deepest point when closed, thinner than every one-sphere "
                  "seed (a face that follows the cup leaves a " +
                  num4(slot_end_mm + 1e3 * kClosedGapM) +
                  " mm crescent, which the larger classes' spheres cannot enter as the real seed "
                  "does edge-on); with clump seeds the face follows the cup");
    if (out.one_sphere_rule == OneSphereRule::thickness_clump)
        out.assumptions.push_back(
            "finger-spoon " + std::to_string(options.spheres_per_seed) +
            "-sphere seed (one_sphere_rule thickness_clump): " +
            describe(OneSphereRule::thickness_clump) +
            "; not a clump fitted to the seed's volume, which with so few spheres no larger than "
            "T / 2 must be thicker than the seed and so could not enter the " +
            num4(slot_end_mm) + " mm gap between the spoons edge-on as the real seed does");
    if (options.spheres_per_seed == 1)
        out.assumptions.push_back(
            std::string("finger-spoon one-sphere seed (one_sphere_rule ") +
            to_string(kOneSphereRule) + "): " + describe(kOneSphereRule) +
            ", not the volume-equivalent sphere of fidelity.md (largest class mean " +
            num4(d_eq_max_mm) +
            " mm): a flat kernel fills the pocket edge-on with its length and width, which "
            "the seed's mean extent represents better than its volume; the density is what "
            "keeps the 1000-seed mass");
    const double to_deg = 1.0 / kDeg;
    out.dimensions = {
        {"filling_slot_end_mm", slot_end_mm},
        {"filling_slot_centre_mm", slot_centre_mm},
        {"open_top_entry_mm", top_entry_mm},
        {"seed_thickness_of_largest_sphere_mm", t_of_max_mm},
        {"one_sphere_seed_diameter_max_mm", d_eq_max_mm},
        {"fewest_clump_spheres_per_seed", static_cast<double>(clump_spheres)},
        {"spoon_pitch_deg", pitch * to_deg},
        {"spoon_pair_span_deg", footprint * to_deg},
        {"spoon_height_mm", 1e3 * spoon_height},
        {"cup_depth_mm", 1e3 * cup_depth},
        {"spoon_inner_radius_mm", 1e3 * r_in},
        {"spoon_outer_radius_mm", 1e3 * r_out},
        {"hub_radius_mm", 1e3 * r_hub},
        {"housing_radius_mm", 1e3 * r_housing},
        {"pair_end_plate_radius_mm", face_follows_cup ? 1e3 * r_end_plate : 0.0},
        {"chamber_outer_radius_mm", 1e3 * r_chamber},
        {"plate_radius_mm", 1e3 * r_plate},
        {"cover_gap_mm", 1e3 * cover_gap},
        {"chamber_floor_radius_at_cover_mm", 1e3 * r_floor_cover},
        {"chamber_floor_slope_deg", kFloorSlopeDeg},
        {"brush_give_mm", 1e3 * brush_give_m},
        {"brush_angle_deg", wrap_pi(brush_angle) * to_deg},
        {"brush_window_mm", 1e3 * (window_hi - window_lo)},
        {"brush_window_top_mm", 1e3 * brush_window_top},
        {"arc_arm_groove_shift_mm", groove.shift_mm},
        {"groove_closed_travel_mm", groove.closed_travel_mm},
        {"groove_outer_radius_mm", 1e3 * groove_outer_m},
        {"finger_filling_opening_mm", groove.filling_opening_mm},
        {"finger_max_opening_mm", 1e3 * max_opening},
        {"finger_closed_gap_mm", 1e3 * closed_gap},
        {"finger_face_follows_cup", face_follows_cup ? 1.0 : 0.0},
        {"finger_follower_mass_g", 1e3 * follower_mass},
        {"spring_preload_n", p.clamping.spring_force_n},
        {"spring_stiffness_n_m", stiffness},
        {"pocket_capture_radius_mm", 1e3 * capture_radius},
        {"seed_pile_top_z_mm", 1e3 * pile_top},
        {"meter_omega_rad_s", omega},
    };
    if (options.every_part)
        if (auto ok = detail::add_finger_spoon_every_part(scene, out); !ok)
            return ok.error();
    return out;
}

} // namespace sowsim::meters
