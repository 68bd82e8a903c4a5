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
#include "finger_spoon_layout.hpp"
#include "finger_spoon_report.hpp"
#include "sowsim/common/number_text.hpp"
#include "sowsim/meters/meter_geometry.hpp"
#include "sowsim/scene/job.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>

namespace sowsim::meters {
namespace {

using namespace detail::spoon;
using detail::MeshAccumulator;
using detail::PlateFrame;

Error invalid(std::vector<std::string> paths, const std::string& message) {
    Error e{ErrorCode::invalid_value, message, {}};
    for (std::string& p : paths)
        e.fields.push_back({std::move(p), message});
    return e;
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

// End plate (clump seeds): an arc at the pair's outer end from the cup's outermost point to the
// moving spoon's outer corner at the filling opening, so the crescent between the spoons has no
// mouth towards the housing (a seed in it sliding outwards along the cup stops at the end plate
// and turns with the pair).
void add_end_plate(MeshAccumulator& plate, const SpoonLayout& l, const SpoonFrame& s) {
    const PlateFrame& frame = l.frame;
    const std::vector<Vec3> cup = cup_polyline(s, l.half_len, l.cup_depth);
    std::size_t outermost = 0;
    for (std::size_t i = 0; i < cup.size(); ++i)
        if (frame.radius_of(cup[i]) > frame.radius_of(cup[outermost]))
            outermost = i;
    const Vec3 corner =
        s.centre + l.half_len * s.u + (1e-3 * l.groove.filling_opening_mm + l.closed_gap) * s.v;
    double a0 = frame.angle_of(cup[outermost]), a1 = frame.angle_of(corner);
    a1 = a0 + wrap_pi(a1 - a0);
    plate.add_arc_band(frame, l.r_end_plate, std::min(a0, a1), std::max(a0, a1), 0.0,
                       l.spoon_height, kMaxStepRad);
}

// The plate with the fixed spoons (the rotor, part 0); returns each spoon's angle at t = 0.
Result<std::vector<double>> add_plate(const SpoonLayout& l, const geometry::RigidMotion& rotating,
                                      MeterGeometry& out) {
    const int spoons = l.params->geometry.spoons;
    std::vector<double> spoon_angles;
    MeshAccumulator plate;
    plate.add_annular_sector(l.frame, 0.0, l.r_plate, 0.0, 2.0 * kPi, 0.0, kMaxStepRad);
    for (int k = 0; k < spoons; ++k) {
        // Pocket 0 reaches the drop first, half a pitch before it at t = 0.
        const double theta =
            l.fill_start + wrap_2pi(l.guide_end - (k + 0.5) * l.pitch - l.fill_start);
        spoon_angles.push_back(theta);
        const SpoonFrame s = spoon_frame(l.frame, theta, l.r2, l.tilt, l.cup_depth);
        plate.add_extruded_polyline(l.frame, cup_polyline(s, l.half_len, l.cup_depth), 0.0,
                                    l.spoon_height);
        if (l.face_follows_cup)
            add_end_plate(plate, l, s);
    }
    auto plate_mesh = plate.build("finger-spoon plate");
    if (!plate_mesh.ok())
        return plate_mesh.take_error();
    out.rotor_part = 0;
    out.parts.push_back({"plate", PartRole::rotor, std::move(plate_mesh.value()), rotating,
                         kPlateMaterial, std::nullopt});
    return spoon_angles;
}

// The dynamic fingers (sprung, one per spoon) and the pockets the read-out counts.
Result<void> add_fingers(const SpoonLayout& l, const std::vector<double>& spoon_angles,
                         const geometry::RigidMotion& rotating, MeterGeometry& out) {
    for (std::size_t k = 0; k < spoon_angles.size(); ++k) {
        const double theta = spoon_angles[k];
        const SpoonFrame s = spoon_frame(l.frame, theta, l.r2, l.tilt, l.cup_depth);
        MeshAccumulator finger;
        if (l.face_follows_cup)
            add_moving_spoon(finger, l.frame, s, l.half_len, l.cup_depth, l.spoon_height);
        else
            finger.add_quad(s.centre - l.half_len * s.u, s.centre + l.half_len * s.u,
                            s.centre + l.half_len * s.u + l.spoon_height * l.frame.axis,
                            s.centre - l.half_len * s.u + l.spoon_height * l.frame.axis);
        char name[32];
        std::snprintf(name, sizeof name, "finger_%02zu", k);
        auto mesh = finger.build(name);
        if (!mesh.ok())
            return mesh.take_error();
        SpringFollower spring;
        spring.direction = s.v;
        spring.mass_kg = l.follower_mass;
        spring.preload_n = l.params->clamping.spring_force_n;
        spring.stiffness_n_m = l.stiffness;
        spring.cam = l.groove.opening;
        spring.phase_offset_rad = theta - l.fill_start;
        spring.max_opening_m = l.max_opening;
        out.parts.push_back(
            {name, PartRole::sprung, std::move(mesh.value()), rotating, kPlateMaterial, spring});
        Pocket pocket;
        pocket.index = static_cast<int>(k);
        pocket.part = 0;
        pocket.centre_m = l.frame.point(l.r2, theta, 0.5 * l.spoon_height);
        pocket.capture_radius_m = l.capture_radius;
        pocket.phase0_rad = theta;
        out.pockets.push_back(pocket);
    }
    return {};
}

// The seed chamber over the filling zone: outer wall, sloping floor and the end wall on the
// dropping side with the spoon's window.
Result<void> add_seed_chamber(const SpoonLayout& l, MeterGeometry& out) {
    const PlateFrame& frame = l.frame;
    MeshAccumulator chamber;
    chamber.add_arc_band(frame, l.r_chamber, l.fill_start, l.fill_end, 0.0, l.spoon_height,
                         kMaxStepRad);
    chamber.add_cone_band(frame, l.r_chamber, l.r_floor_cover, l.fill_start, l.fill_end,
                          l.spoon_height, l.cover_gap, kMaxStepRad);
    chamber.add_radial_strip(frame, l.fill_start, l.r_hub, l.window_lo, 0.0, l.cover_gap);
    chamber.add_radial_strip(frame, l.fill_start, l.window_lo, l.window_hi, l.window_top,
                             l.cover_gap);
    chamber.add_radial_strip(frame, l.fill_start, l.window_hi, l.r_chamber, 0.0, l.cover_gap);
    return detail::add_stationary_part(out, "seed_chamber", chamber.build("seed chamber"),
                                       kHousingMaterial);
}

// The housing: hub outside the filling zone, outer wall over clearing and guiding.
Result<void> add_housing(const SpoonLayout& l, MeterGeometry& out) {
    MeshAccumulator housing;
    housing.add_arc_band(l.frame, l.r_hub, l.clear_end, l.fill_start + 2.0 * kPi, 0.0, l.cover_gap,
                         kMaxStepRad);
    // Beyond the spoon tops the outer wall keeps the chamber floor's slope: where a cylinder met
    // the sloping floor at the end of the filling zone, seeds sliding down it fell through the
    // step out of the meter (24 of 522 removed in the 20-spacing job).
    const auto outer_wall = [&](double a0, double a1) {
        housing.add_arc_band(l.frame, l.r_housing, a0, a1, 0.0, l.spoon_height, kMaxStepRad);
        housing.add_cone_band(l.frame, l.r_housing, l.r_floor_cover, a0, a1, l.spoon_height,
                              l.cover_gap, kMaxStepRad);
    };
    outer_wall(l.fill_end, l.guide_end);
    if (l.fill_start + 2.0 * kPi - l.drop_end > 1e-6) // zones short of 360 deg: closed there
        outer_wall(l.drop_end, l.fill_start + 2.0 * kPi);
    return detail::add_stationary_part(out, "housing", housing.build("housing"), kHousingMaterial);
}

Result<void> add_cover(const SpoonLayout& l, MeterGeometry& out) {
    MeshAccumulator cover;
    cover.add_annular_sector(l.frame, 0.0, l.r_plate, 0.0, 2.0 * kPi, l.cover_gap, kMaxStepRad);
    return detail::add_stationary_part(out, "cover", cover.build("cover"), kCoverMaterial);
}

// The brush: a comb across the channel with the loaded spoon's window, sprung along the spoons'
// path.
Result<void> add_brush(const SpoonLayout& l, MeterGeometry& out) {
    const PlateFrame& frame = l.frame;
    MeshAccumulator brush;
    // The comb leans 60 deg from the radial line, its inner end ahead of its outer end, so a seed
    // the spoon pushes into it slides inwards off the spoon (into the channel beside the hub)
    // instead of being pinched.
    const auto comb_angle = [&](double r) {
        return l.brush_angle +
               std::tan(kCombLeanDeg * kDeg) * (l.r_housing - r) / (0.5 * (l.r_housing + l.r_hub));
    };
    const auto comb = [&](double r0, double r1, double a0, double a1) {
        brush.add_quad(frame.point(r0, comb_angle(r0), a0), frame.point(r1, comb_angle(r1), a0),
                       frame.point(r1, comb_angle(r1), a1), frame.point(r0, comb_angle(r0), a1));
    };
    comb(l.r_hub, l.window_lo, 0.0, l.cover_gap);
    if (l.brush_window_top < l.cover_gap - 0.5e-3)
        comb(l.window_lo, l.window_hi, l.brush_window_top, l.cover_gap);
    if (l.r_housing - l.window_hi > 0.5e-3)
        comb(l.window_hi, l.r_housing, 0.0, l.cover_gap);
    auto mesh = brush.build("brush");
    if (!mesh.ok())
        return mesh.take_error();
    SpringFollower bristles;
    bristles.direction = frame.tangential(l.brush_angle);
    bristles.direction_in_world = true;
    bristles.mass_kg = kBrushMassKg;
    bristles.preload_n = kBrushPreloadN;
    bristles.stiffness_n_m = kBrushStiffnessNm;
    bristles.damping_n_s_m = kBrushDampingNsM;
    bristles.max_opening_m = l.brush_give_m;
    out.parts.push_back(
        {"brush", PartRole::sprung, std::move(mesh.value()), {}, kBrushMaterial, bristles});
    return {};
}

// The seed mass: as much seed as fills the chamber up to one seed length below the end wall's
// window (higher, seeds trickle through it into the dropping zone or are pinched in it by the
// entering spoon), counted over the lower half of the meter. Returns the pile's top (z).
Result<double> place_seed_mass(const SpoonLayout& l, MeterGeometry& out) {
    const analytic::FingerSpoonGeometry& g = l.params->geometry;
    const double half_fill = 0.5 * g.filling_zone_deg * kDeg;
    double pile_top = -(l.r_in - l.seed_len_max_m);
    if (half_fill < 0.5 * kPi)
        pile_top = -l.window_hi * std::cos(half_fill) - l.seed_len_max_m;
    pile_top = std::max(pile_top, -l.r_chamber + l.seed_len_max_m);
    geometry::Aabb pile;
    double pile_volume = 0.0;
    const double step = 1e-3;
    for (double x = -l.r_chamber; x <= l.r_chamber; x += step)
        for (double z = -l.r_chamber; z <= pile_top; z += step) {
            const double r = std::hypot(x, z);
            const double ang = std::atan2(-x, -z); // frame angle of (x, ., z)
            if (r <= l.r_chamber && std::abs(ang) <= half_fill) {
                // axial room at this radius: the full gap inside the sloping floor
                const double width =
                    r <= l.r_floor_cover
                        ? l.cover_gap
                        : l.spoon_height + (l.r_chamber - r) / std::tan(kFloorSlopeDeg * kDeg);
                pile_volume += step * step * width;
                pile.add(Vec3(x, 0.0, z));
            }
        }
    if (pile.empty())
        return invalid({"/scene/geometry/filling_zone_deg"},
                       "a " + num4(g.filling_zone_deg) +
                           " deg filling zone leaves no room for the seed mass in the chamber");
    out.seeds_to_keep =
        std::max(1, static_cast<int>(std::lround(kPileFraction * pile_volume / l.seed_volume_m3)));
    pile.add(Vec3(pile.lo.x(), l.cover_gap, pile_top + l.seed_len_max_m));
    pile.add(Vec3(pile.hi.x(), 0.0, pile.lo.z()));
    // The mass is counted over the whole lower half on the rising side, up to the chamber's end
    // wall: the turning plate and spoons drag the bed up the rising side as in a drum, and a
    // count over the pile's own box topped the meter up to 2000 seeds in 2.5 s (one sphere per
    // seed) while the bed climbed to 100 deg. So the seed mass is fixed and the bed takes the
    // shape the plate gives it.
    out.seed_region =
        dem::Box{Vec3(-l.r_housing, 0.0, -l.r_chamber),
                 Vec3(std::max(pile.hi.x(), l.r_chamber * std::sin(std::min(half_fill, 0.5 * kPi))),
                      l.cover_gap, 0.0)};
    return pile_top;
}

// Where seeds are added: above the pile, clear of the spoon track (seeds are not inserted into a
// passing spoon) and inside the filling zone's wedge (the end walls reach in to the hub only).
// Tall: the top-up adds seeds only where the box is free, and a box two seed lengths tall added
// ~200 seeds/s, so the pile was still building when counting began (whole-meter run, 4-sphere
// seeds: 175 of 245 seeds in at 0.84 s, 2 of 12 counted spoons filled).
Result<void> place_seed_source(const SpoonLayout& l, double pile_top, MeterGeometry& out) {
    const analytic::FingerSpoonGeometry& g = l.params->geometry;
    const double half_fill = 0.5 * g.filling_zone_deg * kDeg;
    const double track = l.r_in - kWindowClearanceM;
    const double z_lo = pile_top + 0.5 * l.seed_len_max_m;
    double z_hi = z_lo, hx = 0.0;
    for (double layers = kSourceLayers; layers >= 2.0; layers -= 0.5) {
        z_hi = std::min(pile_top + layers * l.seed_len_max_m, -0.5 * l.r_hub);
        hx = std::sqrt(std::max(0.0, track * track - z_lo * z_lo));
        if (half_fill < 0.5 * kPi)
            hx = std::min(hx, std::abs(z_hi) * std::tan(half_fill) - 0.5 * l.seed_len_max_m);
        if (hx >= l.seed_len_max_m)
            break;
    }
    if (hx < 0.5 * l.seed_len_max_m)
        return invalid({"/scene/geometry/filling_zone_deg"},
                       "the seed chamber over a " + num4(g.filling_zone_deg) +
                           " deg filling zone has no room above the seed mass to add seeds");
    out.seed_source =
        dem::Box{Vec3(-hx, 0.1 * l.cover_gap, z_lo), Vec3(hx, 0.9 * l.cover_gap, z_hi)};
    return {};
}

// The outlet below the dropping zone (below every part there) and the domain round everything.
void place_outlet_and_domain(const SpoonLayout& l, MeterGeometry& out) {
    const analytic::FingerSpoonGeometry& g = l.params->geometry;
    const PlateFrame& frame = l.frame;
    const Vec3 release_point = frame.point(l.r2, l.guide_end, 0.5 * l.spoon_height);
    const double x_lo = release_point.x() - 25e-3, x_hi = release_point.x() + 35e-3;
    double z_top = release_point.z();
    for (int i = 0; i < 360; ++i) {
        const double ang = i * kDeg;
        const double rel = wrap_2pi(ang - l.fill_start);
        const bool in_fill = rel <= g.filling_zone_deg * kDeg;
        const double r_lo = in_fill ? 0.0 : l.r_hub;
        const double r_hi = in_fill ? l.r_chamber : l.r_housing;
        for (double r = r_lo; r <= r_hi; r += 1e-3) {
            const Vec3 q = frame.point(r, ang, 0.0);
            if (q.x() >= x_lo && q.x() <= x_hi && q.z() < z_top)
                z_top = q.z();
        }
    }
    z_top -= 5e-3;
    out.outlet = dem::Box{Vec3(x_lo, -5e-3, z_top - 50e-3), Vec3(x_hi, l.cover_gap + 5e-3, z_top)};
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
}

} // namespace

Result<MeterGeometry> build_finger_spoon_geometry(const scene::Scene& scene,
                                                  const GeometryOptions& options) {
    auto layout_r = spoon_layout(scene, options);
    if (!layout_r.ok())
        return layout_r.take_error();
    const SpoonLayout& l = layout_r.value();

    MeterGeometry out;
    out.rotor = {Vec3::Zero(), l.frame.axis, l.frame.reference, l.omega};
    out.travel_dir = Vec3::UnitX();
    out.fill_start_rad = l.fill_start;
    out.fill_end_rad = l.fill_end;
    out.readout_rad = l.clear_end;
    out.release_rad = l.guide_end;
    auto rotating = geometry::RigidMotion::rotating(l.frame.origin, l.frame.axis, l.omega);
    if (!rotating.ok())
        return rotating.take_error();

    auto angles = add_plate(l, rotating.value(), out);
    if (!angles.ok())
        return angles.take_error();
    if (auto ok = add_fingers(l, angles.value(), rotating.value(), out); !ok)
        return ok.error();
    if (auto ok = add_seed_chamber(l, out); !ok)
        return ok.error();
    if (auto ok = add_housing(l, out); !ok)
        return ok.error();
    if (auto ok = add_cover(l, out); !ok)
        return ok.error();
    if (auto ok = add_brush(l, out); !ok)
        return ok.error();
    auto pile_top = place_seed_mass(l, out);
    if (!pile_top.ok())
        return pile_top.take_error();
    if (auto ok = place_seed_source(l, pile_top.value(), out); !ok)
        return ok.error();
    place_outlet_and_domain(l, out);
    detail::spoon::describe_finger_spoon(l, options, pile_top.value(), out);
    if (options.every_part)
        if (auto ok = detail::add_finger_spoon_every_part(scene, out); !ok)
            return ok.error();
    return out;
}

} // namespace sowsim::meters
