// Internal: what the finger-spoon builder reports about its geometry: the parts it leaves out,
// whether the one-sphere seed of dem_coarse fits the filling slot (one_sphere_refusal, with its
// figures and the remedy), the unpublished sizes as assumptions and the derived dimensions.
#pragma once

#include "finger_spoon_layout.hpp"

namespace sowsim::meters::detail::spoon {

// Fills out.left_out, one_sphere_rule, one_sphere_refusal, assumptions and dimensions from the
// layout; pile_top_m is the seed mass's top (z) as the builder placed it.
void describe_finger_spoon(const SpoonLayout& l, const GeometryOptions& options, double pile_top_m,
                           MeterGeometry& out);

} // namespace sowsim::meters::detail::spoon
