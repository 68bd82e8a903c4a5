// sowsim::meters — the fall stage of the maximal scene (scene::SceneExtent::maximal): released
// seeds keep falling in DEM, past the outlet walls the builder made, onto the bench's belt plane
// (devices.md "Shared test-bench convention": the oiled belt runs at the planter speed under the
// fixed meter and a seed sticks where it lands), instead of being taken out at the outlet and
// flown to the belt in closed form (the minimal scene).
//
// The belt lies drop_height_m below the geometry's drop point, as the free-flight stage takes it.
// A seed is landed when its centre enters a thin slab over the belt (landing_region, a removal
// region of the run): the slab is as high as the largest seed, so no seed touches the belt before
// it is in the slab, and the few millimetres left between that step and the first touch are
// closed by touch_belt() under gravity alone (the engine's velocity-Verlet step is exact for a
// body under constant gravity, so the stage reproduces drag-free free flight to rounding).
// A stuck seed exerts nothing on the seeds still falling, so the belt needs no wall of its own.
#pragma once

#include "sowsim/common/result.hpp"
#include "sowsim/dem/types.hpp"
#include "sowsim/meters/meter_geometry.hpp"

#include <string>

namespace sowsim::meters {

struct FallStage {
    double belt_z_m = 0.0;
    // Over the fall column (the outlet's footprint grown by the farthest a released seed can
    // drift sideways before it reaches the belt), from the belt up by the largest seed radius.
    dem::Box landing_region;
    // The maximal scene's domain: the builder's region of interest, every part's bounding box and
    // the fall column down to the belt. A seed leaving it is removed (and counted).
    dem::Box full_box;
    double fall_time_s = 0.0;           // from rest at the outlet's top to the belt
    double drift_speed_bound_m_s = 0.0; // sideways speed the column allows for
    std::string description;            // for level_settings
};

// The stage for a built meter. largest_radius_m: the largest seed body's (bounding) radius.
// Error{invalid_value, drop_height_path} when the belt would lie above the outlet or cut a part.
Result<FallStage> plan_fall_stage(const MeterGeometry& geometry, double drop_height_m,
                                  double largest_radius_m, const std::string& drop_height_path);

struct BeltTouch {
    double time_s = 0.0;
    Vec3 position_m = Vec3::Zero(); // centre of the seed at the first touch
    Vec3 velocity_m_s = Vec3::Zero();
};

// From the state (time, centre, velocity) at which a seed entered the landing slab to the first
// touch of the belt, its centre contact_radius_m above the plane, under gravity g (m/s2, down):
// z(tau) = z0 + v_z tau - g tau^2 / 2 = belt_z + contact_radius. tau may be slightly negative (a
// seed already touching when the step ended in the slab). A seed rising or still at the touch
// height is returned as it is.
BeltTouch touch_belt(double time_s, const Vec3& position_m, const Vec3& velocity_m_s,
                     double contact_radius_m, double belt_z_m, double gravity_m_s2);

} // namespace sowsim::meters
