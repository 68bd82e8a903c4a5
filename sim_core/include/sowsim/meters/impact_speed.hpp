// The highest speed at which a seed meets something in a built meter: the time-step check's
// impact speed (meters::run_meter) and dem_coarse's softening rule (runner/dem_level.cpp) take
// it from this one definition, so the rule bounds the impacts the step was sized for.
#pragma once

#include "sowsim/meters/meter_geometry.hpp"

namespace sowsim::meters {

struct ImpactSpeed {
    // Free fall from the top of the insertion box to the lowest point a seed still meets a part:
    // the lowest pocket on its circle, or the outlet plane where a falling seed leaves the scene
    // if that is lower. (The whole domain height counted margins no seed falls through.) A
    // builder that knows its longest fall better sets MeterGeometry::highest_free_fall_m.
    double free_fall_m = 0.0;
    double rotor_tip_m_s = 0.0; // |omega| times the rotor mesh's largest radius
    double speed_m_s = 0.0;     // sqrt(2 g free_fall_m) + rotor_tip_m_s
};

ImpactSpeed highest_impact_speed(const MeterGeometry& geometry);

// The maximal scene (meters/dem_fall.hpp): a released seed falls on past the outlet plane through
// fall_column (the landing slab over the belt) and can still strike every part whose footprint
// overlaps the column, down to the lowest point of such a part. The belt is not struck in DEM (the
// slab takes a seed out before its first touch, and the touch is closed in free flight), so the
// belt's depth does not size the time step; only the lowest part a falling seed meets does.
ImpactSpeed highest_impact_speed(const MeterGeometry& geometry, const dem::Box& fall_column);

} // namespace sowsim::meters
