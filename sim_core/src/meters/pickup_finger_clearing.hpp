// The pickup finger's clearing (devices.md §4): the strokes the clearing rollers give the clearing
// switch, timed from the roller's size, the switch's speed and the leaf spring's return, and the
// time a tuber let go by the last stroke needs to leave the splint's reach (the read-out must not
// count it). For its builder (pickup_finger_geometry.cpp).
#pragma once

#include "sowsim/common/result.hpp"
#include "sowsim/geometry/motion.hpp"

#include <vector>

namespace sowsim::meters::detail {

struct ClearingStrokeParams {
    std::vector<double> roller_angles_deg; // disc angles at which the switch tip is on a roller top
    double push_m = 0.0;                   // the roller's push on the switch
    double roller_radius_m = 0.0;
    double switch_radius_m = 0.0; // the switch tip's distance from the shaft
    double omega_rad_s = 0.0;
    double return_accel_m_s2 = 0.0; // what the leaf spring gives the switch on its way back
};

struct ClearingStrokes {
    geometry::CamLaw law;              // the switch's push against the disc angle (deg)
    double contact_half_chord_m = 0.0; // tip travel from touching a roller to its top
    double rise_deg = 0.0;             // disc turn over that travel
    double spring_return_s = 0.0;      // the spring's time to bring the switch back
    double return_deg = 0.0;           // disc turn of the return
    bool held_between_rollers = false; // the next roller comes before the switch is back
    double first_touch_deg = 0.0;
    double last_top_deg = 0.0;
    double end_deg = 0.0; // the switch back at rest after the last roller
};

// invalid_value (message naming the figure) for a non-positive push, roller, radius, speed or
// return acceleration, a push reaching the roller's radius, or rollers not in increasing order.
Result<ClearingStrokes> pickup_clearing_strokes(const ClearingStrokeParams& p);

// Time (s) until a tuber let go at the splint centre (radius_m from the shaft, disc angle
// theta_rad, moving with the disc) is farther than reach_m from the splint centre, the tuber
// flying the study's clearing trajectory x = R cos(theta) - v0 t sin(theta), y = R sin(theta) +
// v0 t cos(theta) - g t^2 / 2 while the splint turns on. Negative when it stays within reach for
// max_s (it rides along: the read-out cannot wait for it).
double freed_tuber_clear_s(double radius_m, double theta_rad, double omega_rad_s, double reach_m,
                           double gravity_m_s2, double max_s);

// A straight wall in the disc's plane from inner_m from the shaft at disc angle inner_rad to
// outer_m at outer_rad (equal angles: a radial wall).
struct WallSegment {
    double inner_m = 0.0;
    double inner_rad = 0.0;
    double outer_m = 0.0;
    double outer_rad = 0.0;
};

// The least distance (m) from the centre of a tuber let go radius_m from the shaft at disc angle
// theta_rad, moving with the disc and flying the same trajectory as freed_tuber_clear_s for
// max_s, to the wall.
double freed_tuber_gap_to_wall_m(double radius_m, double theta_rad, double omega_rad_s,
                                 const WallSegment& wall, double gravity_m_s2, double max_s);

// The least disc angle in (theta_rad, theta_rad + pi / 2] (rad) at which the radial wall from
// wall.inner_m to wall.outer_m (both ends at that angle; wall.inner_rad and wall.outer_rad are
// not read) is farther than clear_m from the tuber's flight: where the wall may stand so the
// let-go tuber falls past it. Negative when no angle in that range clears it.
double freed_tuber_wall_clear_angle_rad(double radius_m, double theta_rad, double omega_rad_s,
                                        const WallSegment& wall, double clear_m,
                                        double gravity_m_s2, double max_s);

// With the wall's outer end fixed where it clears the flight (wall.outer_rad, e.g. from
// freed_tuber_wall_clear_angle_rad), the least angle in (theta_rad, wall.outer_rad] for its
// inner end at which the wall is still farther than clear_m from the flight: the flight leaves
// the turn outwards, so near the shaft the wall may stand closer to the drop. wall.inner_rad is
// not read; returns wall.outer_rad when no earlier angle clears.
double freed_tuber_wall_inner_clear_angle_rad(double radius_m, double theta_rad, double omega_rad_s,
                                              const WallSegment& wall, double clear_m,
                                              double gravity_m_s2, double max_s);

} // namespace sowsim::meters::detail
