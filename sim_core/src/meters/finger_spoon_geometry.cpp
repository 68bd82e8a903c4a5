// PLACEHOLDER until the finger_spoon builder lands: replace this whole file.
#include "sowsim/meters/meter_geometry.hpp"

namespace sowsim::meters {

Result<MeterGeometry> build_finger_spoon_geometry(const scene::Scene&) {
    return Error{ErrorCode::unsupported, "the finger_spoon DEM geometry is not built yet", {}};
}

} // namespace sowsim::meters
