// PLACEHOLDER until the horizontal_disc builder lands: replace this whole file.
#include "sowsim/meters/meter_geometry.hpp"

namespace sowsim::meters {

Result<MeterGeometry> build_horizontal_disc_geometry(const scene::Scene&) {
    return Error{ErrorCode::unsupported, "the horizontal_disc DEM geometry is not built yet", {}};
}

} // namespace sowsim::meters
