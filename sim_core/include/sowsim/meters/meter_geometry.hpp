// sowsim::meters — the parametric geometry of one seed meter, built from the scene's typed
// geometry block (one builder file per device in sim_core/src/meters/<device>_geometry.cpp).
//
// A builder turns the published design parameters into triangle meshes generated in code (and
// analytic primitives where they are exact), with the prescribed motion of every moving part, the
// pockets (cells, spoons, clamps) whose occupancy defines the fill indices, the region where seeds
// are inserted to keep the declared seed layer, and the outlet region whose crossing is a release.
// It touches no simulation: the DEM level (meter_run.hpp) turns a MeterGeometry into walls, and
// the STL export writes the same meshes, so what a user opens in ParaView is what was simulated.
//
// Frame (every device): SI metres, world z up (gravity -z), the planter travels along
// travel_dir (horizontal). Meshes are given in world coordinates at t = 0; a part's motion maps
// its t = 0 placement to its placement at t (geometry::RigidMotion).
#pragma once

#include "sowsim/common/result.hpp"
#include "sowsim/dem/types.hpp"
#include "sowsim/dem/wall_rocking.hpp"
#include "sowsim/geometry/motion.hpp"
#include "sowsim/geometry/triangle_mesh.hpp"
#include "sowsim/meters/one_sphere_seed.hpp"

#include <limits>
#include <optional>
#include <string>
#include <vector>

namespace sowsim::scene {
struct Scene;
}

namespace sowsim::meters {

using Vec3 = dem::Vec3;

enum class PartRole {
    rotor,      // the driven meter part that carries the pockets (wheel, plate, disc)
    stationary, // hopper, housing, guard, cutoff, outlet walls
    driven,     // moves with a prescribed motion of its own (brush wheel, cam-driven finger)
    sprung,     // pushed by a spring against a cam stop; its opening is a DEM degree of freedom
};
const char* to_string(PartRole role);

// A sprung part (finger-spoon dynamic finger, pickup-finger clamp): its opening s >= 0 along
// `direction` (part frame, rotating with the carrier) is integrated by the engine from the
// contact forces of the seeds on it, against a spring force preload_n + stiffness_n_m * s that
// closes it, while the cam groove holds it at least at s_cam(phase) open (force-closed roller
// follower: the finger rests on the seed or on the cam, whichever is further open).
// direction_in_world: the slide is fixed in the world while the part's own motion turns it (the
// cell wheel's brush: a turning envelope that gives way along the wheel radius);
// dem::WallSpring::direction_in_world.
struct SpringFollower {
    Vec3 direction = Vec3::UnitX();
    bool direction_in_world = false;
    double mass_kg = 0.01;
    double preload_n = 0.0;
    double stiffness_n_m = 0.0;
    double damping_n_s_m = 0.0;
    geometry::CamLaw cam; // s_cam(phase); phase = carrier rotation angle + phase_offset_rad
    double phase_offset_rad = 0.0;
    double max_opening_m = 0.02;
    // The follower also rocks about a pivot under the seeds' torque (dem::WallRocking, riding on
    // the motion and the slide): the pickup finger's splint on its leaf spring.
    std::optional<dem::WallRocking> rocking;
};

struct MeterPart {
    std::string name; // stable, lower_snake ("wheel", "hopper", "brush", "spoon_03_finger")
    PartRole role = PartRole::stationary;
    geometry::TriangleMesh mesh;          // world coordinates at t = 0
    geometry::RigidMotion motion;         // stationary for stationary parts
    std::string material;                 // a wall material of scene::materials() by exact name
    std::optional<SpringFollower> spring; // role == sprung only
};

// Where a clamp's pocket holds a seed (the pickup finger): a box in the frame of the pocket's
// carrier, centred on the pocket centre. A clamped seed is pressed between the carrier's face and
// the holder's clamping face, so its centre lies over the clamping face (across and along within
// the holder's outline) and between the two faces; a seed in the capture sphere but beside or
// beyond the holder (lodged on the housing, or lifted on the holder's leading edge) is not held.
struct PocketHold {
    Vec3 across = Vec3::UnitX(); // unit vectors, world at t = 0, turning with the pocket's part
    Vec3 along = Vec3::UnitY();
    Vec3 normal = Vec3::UnitZ(); // from the carrier's face towards the holder
    double half_across_m = 0.0;
    double half_along_m = 0.0;
    double normal_from_m = 0.0; // the carrier's face, offset from the pocket centre along normal
    double normal_to_m = 0.0;   // the holder's face when shut; its sprung opening adds to it
    int holder_part = -1;       // index into MeterGeometry::parts of the sprung holder
};

// One cell / spoon / clamp. A seed whose centre of mass lies within capture_radius_m of the
// pocket centre (moving with `part`), and inside `hold` where the pocket has one, is in the
// pocket.
struct Pocket {
    int index = 0; // 0 .. pockets-1 in the order they pass the outlet (row-major for rows > 1)
    int row = 0;
    int part = 0;                 // index into MeterGeometry::parts of the part that carries it
    Vec3 centre_m = Vec3::Zero(); // world at t = 0
    double capture_radius_m = 0.0;
    double phase0_rad = 0.0; // angle about the rotor axis at t = 0 (see MeterGeometry::angle_of)
    // A seed counts only with its centre less than this far above the pocket centre (world z at
    // the read-out; infinity: no limit). The horizontal disc's cells are holes through a level
    // disc: a seed lying on the disc top over a cell is not in it.
    double max_height_m = std::numeric_limits<double>::infinity();
    std::optional<PocketHold> hold;
};

// Angles about the rotor axis are measured from angle_reference_dir, right-handed about
// axis_dir; a pocket's angle at t is phase0_rad + rotor rotation angle(t) (mod 2 pi).
struct RotorAxis {
    Vec3 point_m = Vec3::Zero();
    Vec3 dir = Vec3::UnitX();
    Vec3 angle_reference_dir = Vec3::UnitZ(); // perpendicular to dir
    double omega_rad_s = 0.0;                 // nominal, signed about dir
};

struct MeterGeometry {
    std::vector<MeterPart> parts;
    int rotor_part = 0;
    RotorAxis rotor;
    std::vector<Pocket> pockets;

    // Zones as angles of a pocket about the rotor axis (the pocket moves from fill_start to
    // fill_end, then is read out at readout, then releases near release).
    double fill_start_rad = 0.0;
    double fill_end_rad = 0.0;
    double readout_rad = 0.0; // occupancy read here (end of the fill and clearing zones)
    double release_rad = 0.0; // the drop point

    // Seeds are inserted in seed_source (above the fill zone) whenever fewer than
    // seeds_to_keep are in seed_region, which keeps the declared seed layer.
    dem::Box seed_source;
    dem::Box seed_region;
    int seeds_to_keep = 0;
    // Where set, the seed centres are drawn in this sector of a ring about the world z axis
    // (area-uniform, at the box's heights shrunk by the largest seed) instead of in the box
    // shrunk by the largest seed; seed_source is then the sector's bounding box. The ring sector
    // keeps the largest seed off the walls it lies between. The horizontal disc's seed column
    // stands over the whole fill arc, so its layer is fed there, not from one rectangle.
    struct SourceSector {
        double r_min_m = 0.0, r_max_m = 0.0;     // seed centres' radii
        double a_min_rad = 0.0, a_max_rad = 0.0; // and angles (a_min < a_max)
    };
    std::optional<SourceSector> seed_source_sector;

    // A seed entering `outlet` is released (the event is taken at the step it happens);
    // drop_point_m is the point the scene's release.drop_height_m is measured from.
    dem::Box outlet;
    Vec3 drop_point_m = Vec3::Zero();
    Vec3 travel_dir = Vec3::UnitX(); // planter travel, horizontal

    dem::Box domain; // everything happens inside; a seed leaving it is removed and counted
    // Seeds entering one of these are removed (counted as removed, not released): where a seed
    // is already falling clear of every part, so it is not followed to the domain's edge (a fast
    // faller sets the neighbour-list rebuild rate of the whole scene).
    std::vector<dem::Box> discard_regions;

    // The longest free fall of a seed onto a part, where the builder knows it better than the
    // rule of highest_impact_speed (impact_speed.hpp: from the insertion box top to the lowest
    // pocket or the outlet plane, which charges a seed the fall to a cell that carries it down),
    // and the words the result states it with; unset: that rule.
    std::optional<double> highest_free_fall_m;
    std::string highest_free_fall_basis;

    // Parts of the real device not built, each with the reason ("frame: carries no seed").
    std::vector<std::string> left_out;
    // Unpublished figures the builder chose that drive the answer (a spring's preload and
    // stiffness), each with its value and why; results state them as assumptions.
    std::vector<std::string> assumptions;
    // Derived dimensions the builder computed (name with unit, value), reported in results and
    // checked by tests: {"slot_length_mm", 2.3}, {"hull_sphere_radius_mm", ...}.
    std::vector<std::pair<std::string, double>> dimensions;

    // Non-empty where the pockets cannot take the one-sphere (volume-equivalent) seed of
    // dem_coarse at all, with the reason and its figures; run_meter refuses such a level
    // (ErrorCode::unsupported) instead of reporting a fill rate of zero.
    std::string one_sphere_refusal;
    // How the one-sphere seed is sized for these pockets (one_sphere_seed.hpp); the builder
    // checks its pockets (one_sphere_refusal) with the same rule.
    OneSphereRule one_sphere_rule = OneSphereRule::volume_equivalent;
};

// What the level tells the builder about the seed it will simulate, for the few dimensions the
// scene leaves to the builder (a pocket cross-section sized for the seed as the level shapes it).
// Every dimension the scene gives is built as given, whatever the level.
struct GeometryOptions {
    int spheres_per_seed = 1; // 1 = the volume-equivalent sphere of dem_coarse
    // The maximal scene (scene_extent maximal): also build the parts the minimal scene leaves out
    // because no seed reaches them, so the comparison measures what leaving them out saves. A
    // builder lists what it still leaves out (unpublished dimensions) in left_out.
    bool every_part = false;
};

// The device's builder, dispatched on scene.device (one file per device).
Result<MeterGeometry> build_geometry(const scene::Scene& scene,
                                     const GeometryOptions& options = {});

Result<MeterGeometry> build_cell_wheel_geometry(const scene::Scene& scene,
                                                const GeometryOptions& options = {});
Result<MeterGeometry> build_finger_spoon_geometry(const scene::Scene& scene,
                                                  const GeometryOptions& options = {});
Result<MeterGeometry> build_horizontal_disc_geometry(const scene::Scene& scene,
                                                     const GeometryOptions& options = {});
Result<MeterGeometry> build_pickup_finger_geometry(const scene::Scene& scene,
                                                   const GeometryOptions& options = {});

// All parts as one binary STL per part ("solid <name>"), in world coordinates at time t_s.
struct PartStl {
    std::string name;
    std::string stl; // binary STL bytes
};
std::vector<PartStl> export_stl(const MeterGeometry& geometry, double t_s = 0.0);

// Whether a seed centred at `seed_m` (world) is in `pocket` when the pocket's part has `pose` and
// its hold's holder is `holder_opening_m` open: within the capture sphere, below max_height_m
// and inside the hold where the pocket has one (the read-out's occupancy test).
bool pocket_contains(const Pocket& pocket, const geometry::Pose& pose, double holder_opening_m,
                     const Vec3& seed_m);

} // namespace sowsim::meters
