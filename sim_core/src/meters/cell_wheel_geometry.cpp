// PLACEHOLDER until the cell_wheel builder lands: replace this whole file.
#include "sowsim/meters/meter_geometry.hpp"

namespace sowsim::meters {

Result<MeterGeometry> build_cell_wheel_geometry(const scene::Scene&) {
    return Error{ErrorCode::unsupported, "the cell_wheel DEM geometry is not built yet", {}};
}

} // namespace sowsim::meters
