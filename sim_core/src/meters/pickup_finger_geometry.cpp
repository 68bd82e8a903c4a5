// PLACEHOLDER until the pickup_finger builder lands: replace this whole file.
#include "sowsim/meters/meter_geometry.hpp"

namespace sowsim::meters {

Result<MeterGeometry> build_pickup_finger_geometry(const scene::Scene&) {
    return Error{ErrorCode::unsupported, "the pickup_finger DEM geometry is not built yet", {}};
}

} // namespace sowsim::meters
