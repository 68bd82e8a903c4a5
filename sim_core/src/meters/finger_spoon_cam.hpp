// The finger-spoon groove as the dynamic finger sees it: the analytic cam travel S(phase)
// (scene cam_segments, mm from the base circle, phase from the start of the filling zone), with
// the arc arm's local change over the filling zone, turned into the finger's opening bound.
//
// Reading (devices.md §2 gives the travels, not the linkage): the roller's travel reaches the
// finger 1:1 along its clamping direction, and the finger is closed where the groove is at its
// largest travel (h2 = 14 in the clearing and guiding zones, where the seed is carried). So the
// opening bound is s_cam = S_close - S(phase): 0 while carrying (the finger rests on the seed),
// h2 - h1 = 6 mm while filling, h2 = 14 mm at the bottom of the cycloidal return (the drop).
//
// Arc arm (adjustment a, 0..24 mm, optimum 12): it carries the part of the groove that lies in
// the filling zone. Moving it by a - 12 lowers the groove there by shift = k (a - 12) with
// k = the fill model's gap_per_adjust (0.25 mm of spoon opening per mm of adjustment, so the
// analytic and the DEM levels read the arm alike): every segment end that lies in [0, filling]
// moves by -shift, so the filling dwell and the two ramps that meet it change and nothing else
// (the segments as given are the groove at the optimum a = 12).
#pragma once

#include "sowsim/analytic/finger_spoon.hpp"
#include "sowsim/common/result.hpp"
#include "sowsim/geometry/motion.hpp"

#include <vector>

namespace sowsim::meters::detail {

struct FingerGroove {
    geometry::CamLaw opening;        // s_cam(phase) in m, phase 0 = start of the filling zone
    double closed_travel_mm = 0.0;   // S_close: the largest travel of the (shifted) groove
    double shift_mm = 0.0;           // how far the arc arm lowers the filling-zone groove
    double max_opening_mm = 0.0;     // S_close - smallest travel
    double filling_opening_mm = 0.0; // opening at the middle of the filling zone
};

// Errors (invalid_value) name /scene/geometry/cam_segments/<i>/<field>: segments out of travel
// order or overlapping, a groove that jumps (from_mm != the previous to_mm), a dwell that rises,
// a groove that does not close over one revolution.
Result<FingerGroove> finger_groove(const std::vector<analytic::CamSegment>& segments,
                                   double filling_zone_deg, double arc_arm_shift_mm);

} // namespace sowsim::meters::detail
