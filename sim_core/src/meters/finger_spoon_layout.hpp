// Internal: every size of the finger-spoon scene (devices.md §2) the part builders share, derived
// from the scene's typed blocks and checked before any mesh is built: the inputs (speed, seed
// sizes, the groove), one spoon pair's extents over its whole stroke, the radii of the hub,
// housing, chamber and cover, the zone angles and the finger follower. SI units (metres,
// radians) unless the name says otherwise. Frame and parts: finger_spoon_geometry.cpp.
//
// The unpublished sizes are here with the reason for each; the builder reports them in
// `dimensions` and `assumptions` (finger_spoon_report.cpp).
#pragma once

#include "finger_spoon_cam.hpp"
#include "finger_spoon_mesh.hpp"
#include "sowsim/analytic/finger_spoon.hpp"
#include "sowsim/common/result.hpp"
#include "sowsim/meters/meter_geometry.hpp"
#include "sowsim/meters/one_sphere_seed.hpp"
#include "sowsim/scene/job.hpp"

#include <vector>

namespace sowsim::meters::detail::spoon {

inline constexpr double kPi = 3.14159265358979323846;
inline constexpr double kDeg = kPi / 180.0;
inline constexpr double kMaxStepRad = 4.0 * kDeg; // arcs below the 5 deg flat-edge angle
inline constexpr int kCupSegments = 8;

// Unpublished sizes (our readings, reported in `dimensions`).
inline constexpr double kHousingClearanceM = 2.0e-3; // spoon/finger tips to the housing wall
// With clump seeds: the pair's end plate stands this far outside the cup's outermost point (so
// that it does not cut the cup's wall).
inline constexpr double kEndPlateOffsetM = 0.2e-3;
inline constexpr double kWindowClearanceM = 3.0e-3; // loaded spoon to the brush / end-wall window
inline constexpr double kBrushStandOutM = 8.0e-3;   // brush window above the spoon top
inline constexpr double kFingerPlateThicknessM = 1.5e-3;
// The closed moving spoon's face stands this far off the fixed cup (not published): thinner than
// any seed, and apart so that a seed on the empty spoon touches one wall, not two coincident ones.
inline constexpr double kClosedGapM = 0.3e-3;
// How far the spoon (and its finger) stands out of the plate, not printed: one seed width. The
// design rules put the seed's length along the cup (1.2 l >= L >= l sin alpha) and its thickness
// across it (1.5 w >= W >= 1.2 t), so the seed's width lies along the axis; the spoon is as tall
// as the mean width of the study's four graded maize classes (devices.md section 2 table: 9.24,
// 6.40, 10.45, 6.31 mm). Hardware, so not the job's population. A spoon L = 13.5 mm tall held
// two seeds one over the other, both under the flat finger (probe census at the start of the
// clearing zone: 4.1 seeds per spoon, half of them in the outer axial half), which clamped them
// together past the brush.
inline constexpr double kSpoonHeightM = 1e-3 * (9.24 + 6.40 + 10.45 + 6.31) / 4.0;
inline constexpr double kFollowerRodAreaM2 = 12.0e-6; // 4 x 3 mm steel rod, roller to finger
inline constexpr double kRollerMassKg = 3.0e-3;
inline constexpr double kSteelDensity = 7850.0;
inline constexpr double kPileFraction = 0.6; // random packing of the seed mass
inline constexpr double kCombLeanDeg = 60.0; // brush comb, from the radial line
inline constexpr double kSourceLayers = 6.0; // seed source height above the pile, in seed lengths
// Chamber floor beyond the spoon tops, sloping down towards the plate (from the horizontal at the
// bottom of the plate): steeper than maize on steel slides (friction angle ~17-22 deg), so the
// seed mass beside the spoons is fed onto their open tops.
inline constexpr double kFloorSlopeDeg = 45.0;
// Pig-bristle brush read as a comb that gives way along the spoons' path (our figures: a bristle
// tuft's effective mass, a preload that stops a free seed sliding on the spoon, a soft spring
// over one seed length, damped near critically).
inline constexpr double kBrushMassKg = 5.0e-3;
inline constexpr double kBrushPreloadN = 0.05;
inline constexpr double kBrushStiffnessNm = 5.0;
inline constexpr double kBrushDampingNsM = 0.3;

// The one-sphere seed (dem_coarse): a flat kernel fills the pocket edge-on, its length along the
// cup and its width along the spoon's height; its volume-equivalent sphere is far smaller than
// both, so two to five of them fit where one kernel does.
inline constexpr OneSphereRule kOneSphereRule = OneSphereRule::arithmetic_mean_diameter;

inline constexpr const char* kPlateMaterial = "steel (carbon, Q235/45#/65Mn)";
inline constexpr const char* kHousingMaterial = "stainless steel 304";
inline constexpr const char* kCoverMaterial = "PMMA (acrylic, plexiglass)";
inline constexpr const char* kBrushMaterial = "nylon (PA6/PA66)"; // no keratin row: nearest

struct SpoonLayout {
    const analytic::FingerSpoonParams* params = nullptr;
    int spheres_per_seed = 1;
    // inputs
    double omega = 0.0;          // rad/s
    double seed_len_max_m = 0.0; // longest class mean + 2 sd
    double seed_volume_m3 = 0.0; // weighted mean ellipsoid volume
    FingerGroove groove;
    double r2 = 0.0, tilt = 0.0, half_len = 0.0, cup_depth = 0.0, spoon_height = 0.0;
    double max_opening = 0.0; // the finger's largest opening from the cup's major axis
    // The moving spoon's face follows the cup (clump seeds) or is flat on its major axis.
    bool face_follows_cup = false;
    double closed_gap = 0.0;
    double pitch = 0.0;
    PlateFrame frame; // origin 0, axis +y, reference -z
    // one pair over its stroke, and the radii around it
    double r_in = 0.0, r_out = 0.0, footprint = 0.0;
    double thinnest_m = 0.0;
    double r_end_plate = 0.0, r_housing = 0.0, r_hub = 0.0, r_chamber = 0.0, r_plate = 0.0;
    double cover_gap = 0.0, r_floor_cover = 0.0, groove_outer_m = 0.0;
    // zones (angles increase with the rotation) and the brush
    double fill_start = 0.0, fill_end = 0.0, clear_end = 0.0, guide_end = 0.0, drop_end = 0.0;
    double brush_angle = 0.0, window_lo = 0.0, window_hi = 0.0, window_top = 0.0;
    double brush_window_top = 0.0, brush_give_m = 0.0;
    // finger follower and the read-out's capture sphere
    double follower_mass = 0.0, capture_radius = 0.0, stiffness = 0.0;
};

// A spoon pair in the plate plane at angle theta: ellipse centre, major axis u, opening v.
struct SpoonFrame {
    Vec3 centre;
    Vec3 u;
    Vec3 v;
};

SpoonFrame spoon_frame(const PlateFrame& f, double theta, double radius_m, double tilt_rad,
                       double cup_depth_m);
// The cup's half ellipse (the v <= 0 side), kCupSegments + 1 points.
std::vector<Vec3> cup_polyline(const SpoonFrame& s, double half_length_m, double cup_depth_m);
double wrap_pi(double a);
double wrap_2pi(double a);

// Errors (invalid_value) name the scene fields: operating point, seed sizes, zones adding up to
// more than 360 deg, no spoon, a groove that cannot be built, pairs overlapping around the
// plate, no hub inside the spoons, a groove reaching into the seed channel.
Result<SpoonLayout> spoon_layout(const scene::Scene& scene, const GeometryOptions& options);

} // namespace sowsim::meters::detail::spoon
