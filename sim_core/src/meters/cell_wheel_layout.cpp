#include "cell_wheel_layout.hpp"

#include "sowsim/analytic/kinematics.hpp"
#include "sowsim/analytic/operating.hpp"
#include "sowsim/scene/job.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <numbers>

namespace sowsim::meters::detail {
namespace {

constexpr double pi = std::numbers::pi;
constexpr double mm = 1e-3;
constexpr double deg = pi / 180.0;

// Readings (see the header).
constexpr double row_width_mm = 52.0;
constexpr double brush_cut_mm = 2.5;
constexpr double min_clearance_mm = 0.5; // brush envelope and guard above the rim
constexpr double clearance_margin_mm = 0.3;
constexpr double hopper_gap_mm = 1.0;
constexpr double side_gap_mm = 0.5;
constexpr double packing_fraction = 0.6;
// Smallest rim web the mesh keeps between two cell openings, and between a hull base and a cell
// or the row edge: thinner than this is not a part one could make.
constexpr double min_web_mm = 1.5;
constexpr double min_hull_web_mm = 0.2;
constexpr double min_slot_mm = 0.2;
// Sprung guard plate (our figures; no published stiffness): it holds seeds in their cells
// against their weight (0.4 mN) and lifts for a second seed a cell carries at a few hundredths
// of a newton (~0.05 of the seed radius of overlap at dem_coarse); a 0.5 g follower (2 mm in ~5 ms
// under 0.1 N of excess push) answers within milliseconds.
constexpr double guard_preload_n = 0.02;
constexpr double guard_stiffness_n_m = 5.0;
constexpr double follower_mass_kg = 0.0005;
constexpr double guard_segment_max_deg = 15.0;
// Brush bristles giving way (our figures; the study gives none): each tuft of the envelope
// slides radially against preload 0.1 N + 10 N/m. The preload is above what the bed presses on
// the whole brush along the radius (~0.03 N: lateral pressure ~110 Pa over its upstream face
// ~9 x 52 mm, times sin 30 deg) and 230 times a seed's weight (0.42 mN), so a tuft holds back
// the seeds the bed pushes into it. Mass 1 g: the bent tips that move, not the brush wheel;
// damping 0.1 N s/m is half of critical at that mass. Bristles bend where a seed presses them,
// not across the whole wheel, so the envelope is cut into tufts no wider than a seed, each on
// its own spring: as one piece, a seed on a hull (14.5 mm off the cell line, 5.7 mm proud)
// lifted the whole brush 4.1 mm. Sharing the figures out by tuft width (8 mN each) let the bed
// push rim seeds under the tufts (dem_coarse probe: 14 of 26 releases from no cell).
constexpr double brush_preload_n = 0.1;
constexpr double brush_stiffness_n_m = 10.0;
constexpr double brush_mass_kg = 0.001;
constexpr double brush_damping_n_s_m = 0.1;
// Bristle tips (our figures; the study gives only the 2..3 mm cut). Where the rim is solid the
// bristles lie bent on it, which the envelope above stands for; over an opening (cell mouth,
// guide slot) their free tips spring down into it by the cut and sweep it at the brush speed.
// The envelope cannot do that: kept clear of the rim for the seated seed, it meets a second seed
// in the cell only on its top (dem_coarse probe, sowsim_probe_cell_wheel: the extra seed of a
// double read-out lay in the mouth beside the seated one, against the trailing wall with its
// centre at the rim; pushed back at its centre height against the trailing edge it had no way
// up, the tuft lifted over it and it rode to the drop). A tip low in the mouth pushes it below
// its centre, so back and up, over the trailing edge.
// Tip bars: round (radius 1 mm, a bundle's bent-over end), so a head-on push on a seed the cell
// holds has a share along the bar's slide and the bar rides over it rather than jamming; rows
// one cell width apart along the tip circle, so each cell passes under several rows while they
// reach into it. Preload 0.03 N: 70 seed weights, ten times what the bed presses on one bar
// (~110 Pa over ~20 mm^2), so the bed does not hold the tips open; 5 N/m; 0.2 g (the tips that
// move); damping 0.03 N s/m, about half of critical.
constexpr double brush_tip_bar_radius_mm = 1.0;
constexpr double brush_tip_preload_n = 0.03;
constexpr double brush_tip_stiffness_n_m = 5.0;
constexpr double brush_tip_mass_kg = 0.0002;
constexpr double brush_tip_damping_n_s_m = 0.03;
// A bristle is a cantilever from the brush hub: its free tip, pushed, bends back against the
// brush's turn and, over the cut, in towards the axle. A tip that could only slide along its
// radius was rigid to a push along its own path, and a multi-sphere seed the tip drove head-on
// into the cell's trailing wall was crushed between two prescribed motions (dem_fine job: 33
// seeds past the overlap guard on one tip bar at t = 4.06 s). The slide is 45 deg between the
// two (our figure): a head-on push opens it at preload / sin 45 deg = 0.042 N, a radial one at
// the same.
constexpr double brush_tip_bend_deg = 45.0;
// A bristle has no stop: it bends as far as a seed pushes it, at a force that barely grows. A
// bar stopped at the cut plus its radius (3.5 mm radially) was a prescribed motion from there on:
// the dem_fine probe found 9 of the first 12 bars at that stop and 3 clumps crushed under them
// in the cell mouth, their centres up to 1.5 mm over the rim. The bar now draws back radially
// as far as the tufts over it give (its reach past the envelope and the tuft's full opening), so
// at its stop it lies inside the fully lifted envelope, where only a seed that has lifted a tuft
// to the tuft's own stop reaches it.

const std::string geo = "/scene/geometry/";

Error field_error(const std::string& field, const std::string& message,
                  std::vector<std::string> more = {}) {
    Error e = Error::at(ErrorCode::invalid_value, field, message);
    for (auto& f : more)
        e.fields.push_back({std::move(f), message});
    return e;
}

std::string fmt(double v) {
    char b[32];
    std::snprintf(b, sizeof b, "%.3g", v);
    return b;
}

using Params = analytic::CellWheelParams;
using Geometry = analytic::CellWheelGeometry;
// The wheel, its rows and the cell (A, B, C) as the scene gives them.
Result<void> set_wheel_and_cell(const Geometry& g, CellWheelLayout& L) {
    L.wheel_radius_m = 0.5 * g.wheel_diameter_mm * mm;
    const double R = L.wheel_radius_m;
    L.cells = g.cells_per_row;
    L.rows = g.rows;
    if (L.cells < 1 || L.rows < 1)
        return field_error(geo + (L.cells < 1 ? "cells_per_row" : "rows"),
                           "the wheel needs at least one cell and one row");
    L.row_width_m = row_width_mm * mm;
    L.wheel_width_m = L.rows * L.row_width_m;
    L.pitch_m = 2.0 * pi * R / L.cells;

    L.cell_length_m = g.cell_length_mm * mm;
    L.cell_width_m = g.cell_width_mm * mm;
    L.cell_depth_m = g.cell_depth_mm * mm;
    const double A = L.cell_length_m, B = L.cell_width_m, C = L.cell_depth_m;
    if (!(A > 0 && B > 0 && C > 0))
        return field_error(geo + "cell_depth_mm", "cell length, width and depth must be positive",
                           {geo + "cell_length_mm", geo + "cell_width_mm"});
    if (C > 0.5 * R)
        return field_error(geo + "cell_depth_mm",
                           "a cell " + fmt(g.cell_depth_mm) +
                               " mm deep reaches past half the wheel radius (" + fmt(0.5 * R / mm) +
                               " mm)");
    if (0.5 * A + min_hull_web_mm * mm > 0.5 * L.row_width_m)
        return field_error(geo + "cell_length_mm", "a cell " + fmt(g.cell_length_mm) +
                                                       " mm long does not fit the " +
                                                       fmt(row_width_mm) + " mm wide row");
    return {};
}

Result<void> set_guide_slot(const Geometry& g, CellWheelLayout& L) {
    const double B = L.cell_width_m, C = L.cell_depth_m;
    // Guide slot: the plane through the floor at the cell centre rising at theta towards the
    // leading side meets the rim at u = C / tan(theta), A1 = that - B/2 beyond the cell edge.
    L.slot_angle_rad = g.guide_slot_angle_deg * deg;
    L.has_slot = g.guide_slot_angle_deg < 90.0 - 1e-9;
    if (L.has_slot) {
        if (!(g.guide_slot_angle_deg > 0.0))
            return field_error(geo + "guide_slot_angle_deg", "the guide slot angle must be > 0");
        L.slot_end_u_m = C / std::tan(L.slot_angle_rad);
        L.slot_length_m = L.slot_end_u_m - 0.5 * B;
        if (L.slot_length_m < min_slot_mm * mm)
            return field_error(
                geo + "guide_slot_angle_deg",
                "a guide slot at " + fmt(g.guide_slot_angle_deg) +
                    " deg through the deepest point of a cell " + fmt(g.cell_depth_mm) +
                    " mm deep and " + fmt(g.cell_width_mm) +
                    " mm wide does not reach the rim beyond the cell (A1 = C/tan(theta) - B/2 = " +
                    fmt(L.slot_length_m / mm) + " mm); use an angle below " +
                    fmt(std::atan(2.0 * C / B) / deg) + " deg, or 90 for no slot",
                {geo + "cell_depth_mm", geo + "cell_width_mm"});
        L.storage_depth_m =
            analytic::storage_depth_mm(g.cell_depth_mm, L.slot_length_m / mm, L.slot_angle_rad) *
            mm;
        L.opening_m = B + L.slot_length_m;
    } else {
        L.slot_end_u_m = 0.5 * B;
        L.slot_length_m = 0.0;
        L.storage_depth_m = C;
        L.opening_m = B;
    }
    return {};
}

Result<void> set_hulls(const Geometry& g, CellWheelLayout& L) {
    const double A = L.cell_length_m;
    // Convex hulls.
    L.has_hulls = g.hull_height_ratio > 0.0 && g.hull_base_diameter_mm > 0.0;
    L.hull_base_diameter_m = g.hull_base_diameter_mm * mm;
    L.hull_distance_m = g.hull_distance_mm * mm;
    if (L.has_hulls) {
        L.hull_height_m = g.hull_height_ratio * L.hull_base_diameter_m;
        L.hull_sphere_radius_m =
            analytic::hull_sphere_radius_mm(g.hull_base_diameter_mm, L.hull_height_m / mm) * mm;
        const double d2 = 0.5 * L.hull_base_diameter_m;
        const double web_in = L.hull_distance_m - d2 - 0.5 * A;
        const double web_out = 0.5 * L.row_width_m - L.hull_distance_m - d2;
        if (web_in < min_hull_web_mm * mm)
            return field_error(geo + "hull_distance_mm",
                               "convex hulls " + fmt(g.hull_distance_mm) +
                                   " mm from the cell centre overlap the cell: the distance must "
                                   "be at least (A + d)/2 + " +
                                   fmt(min_hull_web_mm) + " = " +
                                   fmt((0.5 * A + d2) / mm + min_hull_web_mm) + " mm",
                               {geo + "hull_base_diameter_mm", geo + "cell_length_mm"});
        if (web_out < min_hull_web_mm * mm)
            return field_error(geo + "hull_distance_mm",
                               "convex hulls " + fmt(g.hull_distance_mm) +
                                   " mm from the cell centre do not fit the " + fmt(row_width_mm) +
                                   " mm wide row (at most " +
                                   fmt(0.5 * row_width_mm - d2 / mm - min_hull_web_mm) + " mm)",
                               {geo + "hull_base_diameter_mm"});
        L.hull_band_inner_m = L.hull_distance_m - d2 - std::min(1.0 * mm, 0.5 * web_in);
        L.hull_band_outer_m = L.hull_distance_m + d2 + std::min(1.0 * mm, 0.5 * web_out);
        L.cell_band_half_m = 0.5 * A + std::min(1.0 * mm, 0.5 * web_in);
    } else {
        L.cell_band_half_m = 0.5 * A + std::min(1.0 * mm, 0.5 * (0.5 * L.row_width_m - 0.5 * A));
    }
    return {};
}

Result<void> set_rim_columns(const Geometry& g, CellWheelLayout& L) {
    const double B = L.cell_width_m;
    // Around the rim: the column holding the opening (and the hull base, at the cell's angle).
    const double d2 = L.has_hulls ? 0.5 * L.hull_base_diameter_m : 0.0;
    const double u0 = std::min(-0.5 * B, -d2);
    const double u1 = std::max(L.has_slot ? L.slot_end_u_m : 0.5 * B, d2);
    L.web_m = L.pitch_m - (u1 - u0);
    if (L.web_m < min_web_mm * mm)
        return field_error(
            geo + "cells_per_row",
            std::to_string(L.cells) + " cells on a " + fmt(g.wheel_diameter_mm) +
                " mm wheel leave " + fmt(L.web_m / mm) +
                " mm of rim between two cell openings (with slot and hulls, " +
                fmt((u1 - u0) / mm) + " mm long); at least " + fmt(min_web_mm) + " mm is needed",
            {geo + "wheel_diameter_mm", geo + "cell_width_mm", geo + "guide_slot_angle_deg"});
    const double mu = std::min(1.5 * mm, 0.25 * L.web_m);
    L.block_u_lo_m = u0 - mu;
    L.block_u_hi_m = u1 + mu;
    const double uc = 0.5 * (u0 + u1);
    L.tile_u_lo_m = uc - 0.5 * L.pitch_m;
    L.tile_u_hi_m = uc + 0.5 * L.pitch_m;
    return {};
}

Result<void> set_motion_and_zones(const Params& p, const analytic::OperatingValues& op,
                                  CellWheelLayout& L) {
    const double R = L.wheel_radius_m;
    // Motion.
    L.meter_speed_rpm = op.meter_speed_rpm;
    L.omega_rad_s = 2.0 * pi * op.meter_speed_rpm / 60.0;
    L.rim_speed_m_s = L.omega_rad_s * R;

    // Zones.
    const double fill_deg = p.fill.fill_angle_deg;
    if (!(fill_deg >= 10.0 && fill_deg <= 150.0))
        return Error::at(ErrorCode::invalid_value, "/scene/fill/fill_angle_deg",
                         "the hopper opening (fill angle " + fmt(fill_deg) +
                             " deg) must lie within 10..150 deg for a hopper over the wheel");
    L.fill_angle_rad = fill_deg * deg;
    L.phi_ref_rad = -0.5 * L.fill_angle_rad;
    L.phi_brush_rad = 0.5 * L.fill_angle_rad;
    L.phi_release_rad = pi;
    L.phi_guard_end_rad = pi - 0.5 * L.opening_m / R;
    return {};
}

Result<void> set_seed_sizes(const scene::Scene& scene, const Params& p, CellWheelLayout& L) {
    // Seeds: the class means (weights as number shares).
    double wsum = 0.0, vol = 0.0, thick = 0.0;
    const double density = scene.seed_material ? scene.seed_material->density_kg_m3
                                               : std::numeric_limits<double>::quiet_NaN();
    for (const analytic::SeedClass& c : p.seeds.classes) {
        const double w = c.weight;
        const double l = c.length_mm.mean * mm, wd = c.width_mm.mean * mm,
                     t = c.thickness_mm.mean * mm;
        const double v = std::isfinite(density) && density > 0.0 && c.mass_g.mean > 0.0
                             ? c.mass_g.mean * 1e-3 / density
                             : pi / 6.0 * l * wd * t;
        wsum += w;
        vol += w * v;
        thick += w * t;
        L.seed_length_m = std::max(L.seed_length_m, l);
        if (w > 0.0)
            L.seed_min_width_m = L.seed_min_width_m > 0.0 ? std::min(L.seed_min_width_m, wd) : wd;
        const double big = std::cbrt((c.length_mm.mean + 2 * c.length_mm.sd) *
                                     (c.width_mm.mean + 2 * c.width_mm.sd) *
                                     (c.thickness_mm.mean + 2 * c.thickness_mm.sd)) *
                           mm;
        L.seed_sphere_max_m = std::max(L.seed_sphere_max_m, big);
        L.seed_thickness_max_m =
            std::max(L.seed_thickness_max_m, (c.thickness_mm.mean + 2 * c.thickness_mm.sd) * mm);
    }
    if (!(wsum > 0.0) || !(vol > 0.0) || !(L.seed_min_width_m > 0.0))
        return Error::at(ErrorCode::invalid_value, "/scene/seeds/mixture",
                         "the seed mixture has no class with a positive weight and size");
    L.seed_volume_m3 = vol / wsum;
    L.seed_mean_thickness_m = thick / wsum;
    return {};
}

Result<void> set_floor_and_clearance(int spheres_per_seed, CellWheelLayout& L) {
    const double R = L.wheel_radius_m, C = L.cell_depth_m;
    // A rigid surface cannot bend over a seated seed as the bristles and the sprung plate do: the
    // brush envelope and the guard keep a clearance that lets the largest seed, as the level
    // models it, pass seated in a cell, while a seed riding on a seated one stands far prouder
    // and is swept. A multi-sphere seed keeps the seed's flat shape: on the cell floor it stands
    // its thickness high, below the rim when H_max < C (devices.md's design rule).
    L.seated_height_m = spheres_per_seed > 1 ? L.seed_thickness_max_m : L.seed_sphere_max_m;
    // The rule H_max < C keeps a seated seed below the rim, so nothing a cell carries stands in
    // the brush's way but a second seed. The one-sphere seed is its volume-equivalent sphere,
    // 5.14 mm across for a seed 3.6 mm thick: on the 3.8 mm floor it stood 1.34 mm proud and,
    // driven by the cell's trailing wall, pushed the seeds resting on the rim web ahead of it
    // under the brush and the guard (dem_coarse: about half the releases came from no cell).
    // The storage floor is lowered by what the level's seed is thicker than the real one (the
    // opening, the guide slot and its plane stay as built from C), so the seated seed keeps the
    // study's margin C - H_max under the rim and the brush and the guard close to the smallest
    // clearance over the rim web (dem_coarse probe: 2 of 28 releases from no cell, was 11 of 27).
    L.floor_depth_m = C + std::max(0.0, L.seated_height_m - L.seed_thickness_max_m);
    if (L.floor_depth_m > 0.5 * R)
        return field_error(geo + "cell_depth_mm",
                           "the cell floor lowered for the simulated seed (" +
                               fmt(L.floor_depth_m / mm) +
                               " mm) reaches past half the wheel "
                               "radius (" +
                               fmt(0.5 * R / mm) + " mm)");
    L.rim_clearance_m = std::max(min_clearance_mm * mm,
                                 L.seated_height_m - L.floor_depth_m + clearance_margin_mm * mm);
    return {};
}

Result<void> set_brush(const Geometry& g, CellWheelLayout& L) {
    const double R = L.wheel_radius_m;
    // Brush.
    L.brush_radius_m = 0.5 * g.brush_diameter_mm * mm;
    L.brush_cut_m = brush_cut_mm * mm;
    L.brush_contact_radius_m = L.brush_radius_m - L.brush_cut_m;
    if (L.brush_contact_radius_m < 5.0 * mm)
        return field_error(geo + "brush_diameter_mm",
                           "a brush wheel " + fmt(g.brush_diameter_mm) +
                               " mm across is too small for bristles cutting " + fmt(brush_cut_mm) +
                               " mm into the rim");
    L.brush_axis_distance_m = R + L.rim_clearance_m + L.brush_contact_radius_m;
    L.brush_axis_point = geometry::Vec3(L.brush_axis_distance_m * std::sin(L.phi_brush_rad), 0.0,
                                        L.brush_axis_distance_m * std::cos(L.phi_brush_rad));
    L.brush_omega_rad_s = g.brush_speed_ratio * L.rim_speed_m_s / L.brush_radius_m;

    // What a cell or a hull carries at most (a seed on a hull or on a seated seed): the sprung
    // guard plate's largest opening.
    L.carried_height_m = std::max(L.has_hulls ? L.hull_height_m : 0.0,
                                  std::max(0.0, L.seed_sphere_max_m - L.floor_depth_m)) +
                         L.seed_sphere_max_m + clearance_margin_mm * mm;
    // Brush. A rigid envelope pinches: a cell or a hull is driven kinematically, and the seed it
    // pushes (a second seed in the guide slot ahead of the seated one, a seed on a hull) meets
    // it in a converging gap with the two contact normals nearly opposite, a force chain that
    // grows without bound (dem_coarse diagnosis: a seated sphere pushing a slot sphere into two
    // rim spheres pinned under the envelope 9 deg before the nip). The bristles give way
    // instead: the envelope keeps turning and slides out along the wheel radius through its
    // axle (a world-fixed direction; devices.md's brush does not move round the wheel), up to
    // the tallest thing a cell or a hull carries, against the spring.
    L.brush_direction = geometry::Vec3(std::sin(L.phi_brush_rad), 0.0, std::cos(L.phi_brush_rad));
    // Tufts no wider than the narrowest seed class's mean width: a seed lifts the bristles over
    // itself, and a neighbour beside it across the axle meets bristles that stayed down.
    L.brush_tufts = static_cast<int>(std::ceil(L.wheel_width_m / L.seed_min_width_m - 1e-9));
    L.brush_tuft_width_m = L.wheel_width_m / L.brush_tufts;
    L.brush_preload_n = brush_preload_n;
    L.brush_stiffness_n_m = brush_stiffness_n_m;
    L.brush_mass_kg = brush_mass_kg;
    L.brush_damping_n_s_m = brush_damping_n_s_m;
    L.brush_max_opening_m = L.carried_height_m + 1.0 * mm - L.rim_clearance_m;
    return {};
}

Result<void> set_bristle_tips(const Geometry& g, int spheres_per_seed, CellWheelLayout& L) {
    const double R = L.wheel_radius_m, B = L.cell_width_m;
    // Bristle tips over the cell band: free, they would reach the nominal brush radius,
    // brush_cut beyond the envelope, cut - rim_clearance (2 mm) below the rim at the contact.
    // Over a cell that holds a seed the bristles rest on the seed and bend round it; a rigid bar
    // cannot, and reaching under a flat seed's top (0.2..0.8 mm below the rim) it caught a kidney
    // clump by its top edge and levered it out (dem_fine probe: 2 of 14 read-outs empty, both
    // cells had held a seed through the hopper). So for a shaped (multi-sphere) seed the bars
    // reach down to the top of the largest seed seated flat on the floor and no further: a
    // seated seed is never touched, what stands above it is swept. A one-sphere seed has no edge
    // to be levered by (a bar on a seated sphere's top presses it down and back into its cell),
    // and a second sphere in the mouth beside the seated one rests with its centre at the rim,
    // so only a tip below the rim sweeps it out over the trailing edge: there the bars keep the
    // free tips' reach (dem_coarse bounded job with the shallow reach: 9 of 21 read-outs
    // multiple, against 0 of 21 with the free reach).
    L.brush_tip_rows = static_cast<int>(std::ceil(2.0 * pi * L.brush_radius_m / B - 1e-9));
    L.brush_tip_bar_radius_m = brush_tip_bar_radius_mm * mm;
    L.brush_tip_depth_m = L.brush_cut_m - L.rim_clearance_m;
    if (spheres_per_seed > 1)
        L.brush_tip_depth_m = std::min(L.brush_tip_depth_m, L.floor_depth_m - L.seated_height_m);
    // the bars' outer side, from the brush axle; never inside the closed envelope
    L.brush_tip_radius_m =
        std::max(L.brush_contact_radius_m, L.brush_axis_distance_m - R + L.brush_tip_depth_m);
    L.brush_tip_depth_m = L.brush_tip_radius_m - (L.brush_axis_distance_m - R);
    L.brush_tip_preload_n = brush_tip_preload_n;
    L.brush_tip_stiffness_n_m = brush_tip_stiffness_n_m;
    L.brush_tip_mass_kg = brush_tip_mass_kg;
    L.brush_tip_damping_n_s_m = brush_tip_damping_n_s_m;
    L.brush_tip_bend_rad = brush_tip_bend_deg * deg;
    // The slide carries the bar's centre (r from the axle) in by s cos(bend) and back by
    // s sin(bend); it stops where the whole bar has entered the disc r_contact - s_tuft about the
    // axle, which the envelope covers however far its tufts lift: |(r - s c, s sn)| = rho.
    {
        const double r = L.brush_tip_radius_m - L.brush_tip_bar_radius_m;
        const double rho =
            L.brush_contact_radius_m - L.brush_max_opening_m - L.brush_tip_bar_radius_m;
        const double c = std::cos(L.brush_tip_bend_rad), sn = std::sin(L.brush_tip_bend_rad);
        const double disc = rho * rho - r * r * sn * sn;
        if (!(rho > 0.0) || !(disc >= 0.0))
            return field_error(geo + "brush_diameter_mm",
                               "a brush wheel " + fmt(g.brush_diameter_mm) +
                                   " mm across cannot draw its bristle tips back inside its "
                                   "envelope lifted by " +
                                   fmt(L.brush_max_opening_m / mm) + " mm");
        L.brush_tip_max_opening_m = r * c - std::sqrt(disc);
    }
    return {};
}

Result<void> set_readout(const Geometry& g, CellWheelLayout& L) {
    const double R = L.wheel_radius_m;
    // Readout: the first angle past the brush where the bristle tips are a seed length off the
    // rim (nothing the brush still touches can be inside a pocket's capture radius there).
    const geometry::Vec3 axis = L.brush_axis_point;
    auto gap = [&](double phi) {
        const geometry::Vec3 rim(R * std::sin(phi), 0.0, R * std::cos(phi));
        return (rim - axis).norm() - L.brush_radius_m;
    };
    double lo = L.phi_brush_rad, hi = L.phi_brush_rad + 0.5 * pi;
    if (gap(hi) < L.seed_length_m) {
        L.phi_readout_rad = hi;
    } else {
        for (int it = 0; it < 60; ++it) {
            const double mid = 0.5 * (lo + hi);
            (gap(mid) < L.seed_length_m ? lo : hi) = mid;
        }
        L.phi_readout_rad = 0.5 * (lo + hi);
    }
    if (L.phi_readout_rad > L.phi_guard_end_rad - 0.5 * L.pitch_m / R)
        return field_error(geo + "brush_diameter_mm",
                           "the brush wheel (" + fmt(g.brush_diameter_mm) +
                               " mm) stays close to the rim down to the drop point: no room to "
                               "read the cells out before the release");
    return {};
}

Result<void> set_housing(const Geometry& g, const Params& p, CellWheelLayout& L) {
    const double R = L.wheel_radius_m;
    const geometry::Vec3 axis = L.brush_axis_point;
    // Housing.
    L.guard_gap_m = L.rim_clearance_m;
    // The sprung guard plate (devices.md: "flexible guard plate (sprung)"): segments of at most
    // 15 deg, each sprung along the radius at its middle, each with a 45 deg lip rising one
    // largest seed over its leading end (lying over the previous segment's end), so a seed
    // carried on a hull meets an underside that lifts the plate instead of an edge that presses
    // the plate shut.
    L.guard_segments =
        std::max(1, static_cast<int>(std::ceil((L.phi_guard_end_rad - L.phi_brush_rad) /
                                               (guard_segment_max_deg * deg))));
    L.guard_lip_rise_m = L.seed_sphere_max_m;
    L.guard_lip_rad = L.guard_lip_rise_m / R;
    L.guard_preload_n = guard_preload_n;
    L.guard_stiffness_n_m = guard_stiffness_n_m;
    L.guard_mass_kg = follower_mass_kg;
    L.guard_max_opening_m = L.carried_height_m;
    L.hopper_gap_m = hopper_gap_mm * mm;
    L.side_gap_m = side_gap_mm * mm;
    // One row: the side plates stand over the rim just outside the hull bands (hopper_gap above
    // it), so the layer covers what fills the cells (the cell and the hulls that stir the seeds
    // beside it) and not the plain rim out to the wheel faces: the minimal scene, 35 % fewer
    // seeds at defaults, at the same layer height. Several rows: plates at the wheel faces.
    L.hopper_half_width_m =
        L.rows == 1
            ? std::min(0.5 * L.wheel_width_m,
                       L.has_hulls ? L.hull_band_outer_m : L.cell_band_half_m + L.seed_length_m)
            : 0.5 * L.wheel_width_m + L.side_gap_m;
    L.upstream_x_m = R * std::sin(L.phi_ref_rad);
    L.upstream_bottom_z_m = R * std::cos(L.phi_ref_rad) + L.hopper_gap_m;
    L.downstream_x_m = axis.x() - L.brush_contact_radius_m; // tangent to the closed brush
    L.nip_x_m = R * std::sin(L.phi_brush_rad);
    L.nip_z_m = R * std::cos(L.phi_brush_rad);
    L.hopper_low_z_m = std::min(R * std::cos(L.phi_ref_rad), L.nip_z_m);
    L.layer_top_z_m = R + p.operating.seed_layer_height_mm * mm;
    L.hopper_top_z_m = L.layer_top_z_m + std::max(10.0 * mm, 2.0 * L.seed_length_m) + 5.0 * mm;
    // The insertion box needs the opening between the upstream wall and the brush side to hold
    // a few seeds side by side.
    if (L.downstream_x_m - L.upstream_x_m < 4.0 * L.seed_length_m)
        return field_error(
            geo + "brush_diameter_mm",
            "the brush wheel (" + fmt(g.brush_diameter_mm) +
                " mm) closes the hopper opening: " + fmt((L.downstream_x_m - L.upstream_x_m) / mm) +
                " mm left between the upstream wall and the brush",
            {"/scene/fill/fill_angle_deg"});
    return {};
}

Result<void> set_layer(CellWheelLayout& L) {
    const double R = L.wheel_radius_m;
    const geometry::Vec3 axis = L.brush_axis_point;
    // Layer: the hopper cross-section from the rim up to the layer top, outside the brush,
    // integrated on a 400 x 400 midpoint grid.
    {
        const double x0 = L.upstream_x_m, x1 = L.nip_x_m;
        const double z0 = L.hopper_low_z_m, z1 = L.layer_top_z_m;
        const int n = 400;
        const double dx = (x1 - x0) / n, dz = (z1 - z0) / n;
        long inside = 0;
        for (int i = 0; i < n; ++i) {
            const double x = x0 + (i + 0.5) * dx;
            for (int k = 0; k < n; ++k) {
                const double z = z0 + (k + 0.5) * dz;
                if (x * x + z * z < R * R)
                    continue;
                if (L.inside_brush(x, z))
                    continue;
                if (x > L.downstream_x_m && z > axis.z())
                    continue;
                ++inside;
            }
        }
        L.layer_area_m2 = double(inside) * dx * dz;
    }
    L.layer_volume_m3 = L.layer_area_m2 * 2.0 * L.hopper_half_width_m;
    L.packing_fraction = packing_fraction;
    L.seeds_to_keep =
        static_cast<int>(std::lround(L.packing_fraction * L.layer_volume_m3 / L.seed_volume_m3));
    if (L.seeds_to_keep < 1)
        return Error::at(ErrorCode::invalid_value, "/scene/operating/seed_layer_height_mm",
                         "the seed layer holds no seed");
    return {};
}

} // namespace

double CellWheelLayout::cell_phi_rad(int k) const {
    // Pocket k passes the drop point k-th: half a pitch before it at t = 0, then one pitch apart.
    return phi_release_rad - (k + 0.5) * 2.0 * pi / cells;
}

double CellWheelLayout::row_centre_y_m(int r) const {
    return -0.5 * wheel_width_m + (r + 0.5) * row_width_m;
}

bool CellWheelLayout::inside_tip_circle(double x, double z) const {
    const double bx = x - brush_axis_point.x(), bz = z - brush_axis_point.z();
    return bx * bx + bz * bz < brush_radius_m * brush_radius_m;
}

bool CellWheelLayout::inside_brush(double x, double z) const {
    const double bx = x - brush_axis_point.x(), bz = z - brush_axis_point.z();
    return bx * bx + bz * bz < brush_contact_radius_m * brush_contact_radius_m;
}

Result<CellWheelLayout> cell_wheel_layout(const scene::Scene& scene, int spheres_per_seed) {
    const analytic::CellWheelParams& p = scene.analytic.cell_wheel;
    const analytic::CellWheelGeometry& g = p.geometry;
    CellWheelLayout L;

    const analytic::OperatingValues op =
        analytic::operating_values(p.operating.point, g.cells_per_row);
    if (!op.ok)
        return Error::at(ErrorCode::invalid_value, "/scene/operating", op.message);
    // In order: each step reads what the ones before it set.
    if (auto s = set_wheel_and_cell(g, L); !s)
        return s.error();
    if (auto s = set_guide_slot(g, L); !s)
        return s.error();
    if (auto s = set_hulls(g, L); !s)
        return s.error();
    if (auto s = set_rim_columns(g, L); !s)
        return s.error();
    if (auto s = set_motion_and_zones(p, op, L); !s)
        return s.error();
    if (auto s = set_seed_sizes(scene, p, L); !s)
        return s.error();
    if (auto s = set_floor_and_clearance(spheres_per_seed, L); !s)
        return s.error();
    if (auto s = set_brush(g, L); !s)
        return s.error();
    if (auto s = set_bristle_tips(g, spheres_per_seed, L); !s)
        return s.error();
    if (auto s = set_readout(g, L); !s)
        return s.error();
    if (auto s = set_housing(g, p, L); !s)
        return s.error();
    if (auto s = set_layer(L); !s)
        return s.error();
    return L;
}

} // namespace sowsim::meters::detail
