// Internal: every dimension of the ginseng cell wheel scene (devices.md §1), derived from the
// scene's typed geometry and operating blocks and checked, before any mesh is built. SI units
// (metres, radians) unless the name says otherwise.
//
// Frame: wheel axle = world y through the origin, world z up. A world angle phi is measured
// about +y from +z (a rim point is (R sin phi, y, R cos phi)); the wheel turns at +omega about +y,
// so its top moves along +x and a pocket's phi grows. Rim coordinates of a cell: u = arc length
// along the rim from the cell centre in the direction of motion, y along the axle from the row
// centre, depth d below the rim (radius R - d). Cells are laid out in these coordinates, so the
// closed forms (A1, B1, D_n) hold exactly as arc lengths; floors are concentric with the rim and
// walls radial.
//
// Readings of what the study does not print (each reported in MeterGeometry::dimensions):
// - row width 52 mm: the study's largest hull distance 23.4 mm puts the cap edge (d/2 = 1.6 mm
//   further) at 25 mm from the cell line; we give the rim 1 mm beyond it on each side;
// - the guide slot spans the cell length A across the axle and lies on the cell's leading side
//   (the side a seed resting on the rim enters from as the cell moves under it);
// - hulls at the cell's angle, on alternate sides (+y for even cells, -y for odd);
// - the hopper opening is the analytic fill angle (fill.fill_angle_deg, "our reading of the
//   hopper opening"), centred on the wheel top; its downstream end is the brush contact;
// - brush: the bristles (devices.md: cutting 2..3 mm into the rim, we take 2.5) bend against the
//   rim, so the surface a seed meets is the bent-tip envelope, a cylinder of radius r_b - 2.5 mm;
//   closed, it keeps the rim clearance c = max(0.5 mm, h_big - C + 0.3 mm), h_big the height
//   of the largest seed (class means + 2 sd) lying on the cell floor as the level models it:
//   one sphere, the volume-equivalent diameter (it stands h_big - C proud of the rim); a
//   multi-sphere clump, the seed's thickness (below the rim when H_max < C), so its axle is
//   R + c + r_b - 2.5 mm from the wheel axle; it turns the same way as the wheel so its surface
//   at the contact runs back towards the hopper, at omega_b = ratio x v_rim / r_b (the study's
//   surface speed, at the nominal bristle-tip radius); the bristles yield: the envelope, in
//   tufts across the axle no wider than a seed, gives way tuft by tuft along the wheel radius
//   through the brush axle against a spring (our figures, in cell_wheel_layout.cpp), so a seed
//   riding on a seated one or on a hull is swept back by the turning surface under a bounded
//   force instead of being pinched against a rigid nip, and lifts only the bristles over it;
// - bristle tips: over an opening the bristles are not held bent by the rim, so their free tips
//   spring into the cell mouth and the guide slot, but over a seated seed they rest on it; over
//   each row's cell band (where the openings are) they are rows of round bars on a tip circle
//   that reaches cut - c below the rim at the contact, for a multi-sphere seed only down to the
//   top of the largest seed seated flat on the floor (a rigid bar levers a flat seed's edge),
//   turning with the brush, each giving way towards the brush axle and back against its own
//   spring, as far as the tufts over it give, one cell width apart along the tip circle;
// - guard plate c above the rim from the brush contact to half a cell opening before the drop
//   point, over the row's cell band only (a seed a hull carries past the brush falls off the
//   side), in sprung segments of <= 15 deg, each lifting along its mid radius, with a 45 deg
//   lip one largest seed high over its leading end (the hulls pass beside it);
// - hopper walls 1.0 mm above the rim (below the thinnest seed, 2.0 mm); one row: side plates
//   over the rim just outside the hull bands with their lower edge 1.0 mm above it (the layer
//   over what fills the cells); several rows: 0.5 mm off the wheel faces;
// - seeds_to_keep: the layer volume (hopper cross-section from the rim to the layer top, times
//   the hopper width) x a random packing fraction 0.6 / the mean seed volume (class mean mass /
//   seed density, class weights as number shares).
#pragma once

#include "sowsim/common/result.hpp"
#include "sowsim/geometry/vec.hpp"

#include <string>
#include <utility>
#include <vector>

namespace sowsim::scene {
struct Scene;
}

namespace sowsim::meters::detail {

struct CellWheelLayout {
    // wheel and rows
    double wheel_radius_m = 0.0;
    int cells = 0; // per row
    int rows = 1;
    double row_width_m = 0.0;
    double wheel_width_m = 0.0;
    double pitch_m = 0.0; // arc length between cell centres
    double web_m = 0.0;   // rim left between the openings (with slots and hulls) of two cells

    // cell (rim coordinates)
    double cell_length_m = 0.0; // A, along the axle
    double cell_width_m = 0.0;  // B, along the rim
    double cell_depth_m = 0.0;  // C
    double floor_depth_m = 0.0; // the storage floor as built: C, lowered for a proud sphere
    bool has_slot = false;
    double slot_angle_rad = 0.0;
    double slot_end_u_m = 0.0;    // u where the slot meets the rim: C / tan(theta)
    double slot_length_m = 0.0;   // A1 = C / tan(theta) - B / 2
    double storage_depth_m = 0.0; // B1 = C - A1 tan(theta)
    double opening_m = 0.0;       // D_n = B + A1 (B without a slot), as built

    // convex hulls (spherical caps)
    bool has_hulls = false;
    double hull_base_diameter_m = 0.0;
    double hull_height_m = 0.0;
    double hull_sphere_radius_m = 0.0;
    double hull_distance_m = 0.0;

    // rim block layout of one cell tile (u relative to the cell centre)
    double tile_u_lo_m = 0.0, tile_u_hi_m = 0.0;   // one pitch
    double block_u_lo_m = 0.0, block_u_hi_m = 0.0; // the column holding the cell and its hull
    double cell_band_half_m = 0.0;                 // |y - row centre| of the cell block
    double hull_band_inner_m = 0.0, hull_band_outer_m = 0.0; // |y - row centre| of the hull block

    // motion and zones (world angles phi; the angle reference of MeterGeometry is phi_ref)
    double omega_rad_s = 0.0;
    double rim_speed_m_s = 0.0;
    double meter_speed_rpm = 0.0;
    double fill_angle_rad = 0.0;
    double phi_ref_rad = 0.0;     // fill start (upstream hopper wall), = -fill / 2
    double phi_brush_rad = 0.0;   // brush contact = fill end, = +fill / 2
    double phi_readout_rad = 0.0; // the bristle tips a seed length off the rim
    double phi_release_rad = 0.0; // the drop point (wheel bottom), pi
    double phi_guard_end_rad = 0.0;

    // brush
    double brush_radius_m = 0.0; // nominal (bristle tips), brush_diameter / 2
    double brush_cut_m = 0.0;
    double brush_contact_radius_m = 0.0; // the rigid envelope
    double brush_axis_distance_m = 0.0;
    geometry::Vec3 brush_axis_point = geometry::Vec3::Zero(); // at y = 0
    double brush_omega_rad_s = 0.0;
    double carried_height_m = 0.0; // tallest thing a cell or a hull carries (+ 0.3 mm)
    // The brush gives way (cell_wheel_layout.cpp, "Brush"): its envelope turns about the axle and
    // slides along brush_direction (world, radial to the wheel) against preload + k s, in
    // brush_tufts tufts side by side across the wheel, each on its own spring (the figures
    // below are one tuft's).
    geometry::Vec3 brush_direction = geometry::Vec3::UnitZ();
    int brush_tufts = 1;
    double brush_tuft_width_m = 0.0;
    double brush_preload_n = 0.0, brush_stiffness_n_m = 0.0, brush_mass_kg = 0.0;
    double brush_damping_n_s_m = 0.0, brush_max_opening_m = 0.0;
    // Bristle tips (cell_wheel_layout.cpp, "Bristle tips"): over each row's cell band the tips
    // reach brush_tip_radius_m (a clump seed: down to a seated seed's top), as round bars across
    // the band (radius brush_tip_bar_radius_m), brush_tip_rows of them round the brush, each
    // sliding against its own spring (the figures below are one bar's) along the path of a bent
    // bristle's tip: towards the brush axle and back against the brush's turn, brush_tip_bend_rad
    // off the radius.
    int brush_tip_rows = 0;
    double brush_tip_bend_rad = 0.0;
    double brush_tip_bar_radius_m = 0.0;
    double brush_tip_depth_m = 0.0;  // how far below the rim the tip bars reach at the contact
    double brush_tip_radius_m = 0.0; // the bars' outer side from the brush axle
    double brush_tip_preload_n = 0.0, brush_tip_stiffness_n_m = 0.0, brush_tip_mass_kg = 0.0;
    double brush_tip_damping_n_s_m = 0.0, brush_tip_max_opening_m = 0.0;
    // guard plate: sprung segments, each radial at its middle
    int guard_segments = 0;
    double guard_lip_rad = 0.0, guard_lip_rise_m = 0.0;
    double guard_preload_n = 0.0, guard_stiffness_n_m = 0.0, guard_mass_kg = 0.0;
    double guard_max_opening_m = 0.0;
    // Whether (x, z) lies inside the closed brush envelope, or inside the circle its free bristle
    // tips sweep (where no seed may be inserted).
    bool inside_brush(double x, double z) const;
    bool inside_tip_circle(double x, double z) const;

    // housing
    double rim_clearance_m = 0.0; // brush envelope and guard shell above the rim
    double guard_gap_m = 0.0;
    double hopper_gap_m = 0.0;
    double side_gap_m = 0.0;
    double hopper_half_width_m = 0.0; // side plates at +/- this (one row: over the rim)
    double upstream_x_m = 0.0;
    double upstream_bottom_z_m = 0.0;
    double downstream_x_m = 0.0; // vertical wall tangent to the closed brush on the hopper side
    double layer_top_z_m = 0.0;  // R + seed layer height
    double hopper_top_z_m = 0.0;
    double nip_x_m = 0.0, nip_z_m = 0.0; // brush contact point on the rim
    double hopper_low_z_m = 0.0;         // lowest rim point under the hopper

    // seeds and the layer
    double seed_length_m = 0.0;    // largest class mean length
    double seed_min_width_m = 0.0; // smallest class mean width
    double seed_mean_thickness_m = 0.0;
    double seed_volume_m3 = 0.0;
    double seed_sphere_max_m = 0.0; // volume-equivalent diameter of the largest seed (mean + 2 sd)
    double seed_thickness_max_m = 0.0; // thickness of the thickest seed (mean + 2 sd)
    double seated_height_m = 0.0;      // the largest seed on the cell floor as the level models it
    double layer_area_m2 = 0.0;        // hopper cross-section (x-z) holding the layer
    double layer_volume_m3 = 0.0;
    double packing_fraction = 0.0;
    int seeds_to_keep = 0;

    // world position of a rim-coordinate point of cell k in row r (w = height above the rim)
    double cell_phi_rad(int k) const;
    double row_centre_y_m(int r) const;
};

// The layout, or Error{invalid_value} naming the field (JSON pointer into the job document,
// "/scene/geometry/cell_depth_mm") for geometry that cannot be built.
// spheres_per_seed: the seed as the level simulates it (1: the volume-equivalent sphere, which
// stands prouder seated in a cell than the flat seed a clump keeps).
Result<CellWheelLayout> cell_wheel_layout(const scene::Scene& scene, int spheres_per_seed = 1);

} // namespace sowsim::meters::detail
