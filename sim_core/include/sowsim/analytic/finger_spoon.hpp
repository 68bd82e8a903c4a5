// sowsim::analytic — static-and-dynamic finger-spoon clamping meter for maize (spec/devices.md §2).
//
// Defaults: the published design and the calibration point (round large seed, 30.5 r/min, arc-arm
// adjustment 12 mm). The planter speed default follows from the study's pairing of 15..45 r/min
// with belt 3..9 km/h, i.e. L = (3 / 3.6) * 60 / (15 * 18) = 0.1852 m at every speed.
//
// Reading of the study's "CV" (12.32 % for round large, 12.01 % ungraded): the CV of the QUALIFIED
// spacings (our cv_qualified_pct), not of all spacings as spec/metrics.md puts it. With 11.6 % of
// the spacings outside 0.5..1.5 L the CV of all spacings is above 17 % whatever the rest do (ours:
// about 35 %), so 12 % of all spacings cannot coexist with 88.4 % qualified. The fill model below
// is calibrated to qualified % and CV_qualified; the result says so in
// level_settings.calibration_note.
#pragma once

#include "sowsim/analytic/fill_coefficient.hpp"
#include "sowsim/analytic/operating.hpp"
#include "sowsim/analytic/seeds.hpp"

#include <array>
#include <vector>

namespace sowsim::analytic {

enum class CamLaw { dwell, linear, harmonic, cycloidal };

// One groove segment: the follower travel goes from rise_start_mm to rise_end_mm over
// [start_deg, start_deg + span_deg) with the given law (standard cam laws, normalised).
struct CamSegment {
    double start_deg = 0.0;
    double span_deg = 0.0;
    CamLaw law = CamLaw::dwell;
    double from_mm = 0.0;
    double to_mm = 0.0;
};

struct FingerSpoonGeometry {
    int spoons = 18;
    double rotation_radius_mm = 185.0; // R2
    double filling_zone_deg = 85.0;
    double clearing_zone_deg = 120.0;
    double guiding_zone_deg = 100.0;
    double dropping_zone_deg = 55.0;
    double spoon_tilt_deg = 30.0;     // alpha of the concave ellipse
    double clamping_depth_mm = 13.5;  // L
    double clamping_width_mm = 7.2;   // W
    double cam_base_radius_mm = 50.0; // r0
    // Groove segments placed at the zone boundaries (the study's phases and motion angles
    // disagree): filling far dwell h1 = 8, 20 deg linear rise to h2 = 14 at the fill/clear
    // boundary, clearing dwell, 55 deg cycloidal return to 0 across the guide/drop boundary, 35 deg
    // harmonic rise back to h1 = 8 before filling. Angles from the start of the filling zone.
    std::vector<CamSegment> cam_segments{{0.0, 75.0, CamLaw::dwell, 8.0, 8.0},
                                         {75.0, 20.0, CamLaw::linear, 8.0, 14.0},
                                         {95.0, 177.5, CamLaw::dwell, 14.0, 14.0},
                                         {272.5, 55.0, CamLaw::cycloidal, 14.0, 0.0},
                                         {327.5, 32.5, CamLaw::harmonic, 0.0, 8.0}};
};

struct FingerSpoonOperating {
    OperatingPoint point{6.1, 30.5, std::nullopt};
    double arc_arm_adjustment_mm = 12.0; // 0..24, optimum 12
};

// Clamping stability (kinematics.hpp clamping_limit_angle): the seed is wedged between the
// moving spoon (finger), whose spring presses it with N_f, and the fixed spoon's surface, tilted
// by alpha against the outward direction; the outward load P = m (omega^2 R2 + g) (worst case:
// gravity along the centrifugal force, at the bottom of the turn) pushes it out of the wedge, and
// friction mu acts on both faces. Force balance along and across the clamp:
//   P + N_s sin(a) = mu N_f + mu N_s cos(a),   N_f = N_s cos(a) + mu N_s sin(a)
// gives the limit tan(alpha_max - phi) = mu - P / N_f (phi = atan mu): 2 phi for a strong spring,
// less as the load grows. The finger's own centrifugal force opens it against its spring:
// N_f = F_s - m_f omega^2 R2. So alpha_max falls with omega (binding at omega_max), with the seed
// mass, and rises with the spring. Defaults (not printed): spring 0.25 N, finger mass 5 g, and
// mu = 0.314 (maize on the spoon; taken so that round large seed gives the study's 33.8 deg at
// 5.3 rad/s: alpha_max = 33.80 deg there, 34.33 deg at 1.5 rad/s).
struct ClampingParams {
    double spring_force_n = 0.25;
    double friction_coefficient = 0.314;
    double finger_mass_kg = 0.005;
    double omega_min_rad_s = 1.5;
    double omega_max_rad_s = 5.3;
};

// Per-spoon fill. The spoon opening along the filling zone follows the groove (the reading the
// DEM builder uses, meters/finger_spoon_cam.hpp): the roller's travel S reaches the finger 1:1
// and the finger is closed at the groove's largest travel S_close, so the opening is
// gap(phase) = S_close - S(phase); the arc arm lowers the groove's segment ends that lie in the
// filling zone by gap_per_adjust * (adjustment - 12) (the segments as given are the groove at the
// optimum 12 mm). With the default groove: 6 mm over the filling dwell at 12 mm, 3 mm at 0, 9 mm
// at 24. A seed of thickness t enters where the opening takes it:
//   P(0) = exp(-Lambda), Lambda = capture_rate * T * <enter(gap(phase) - t)>_filling zone,
// T = filling zone / omega, enter(x) = 1 / (1 + exp(-x / softness_mm)).
// Extra seed: P(extra | filled) = extra_base * exp(room_gain * (L / l - 1.2)) *
//   gap_gain^((<gap> - gap_ref) / 1 mm), the design rule 1.2 l >= L: a spoon deeper than 1.2 l
//   holds a second seed more often, a wider opening lets one in.
// An unstable clamp (alpha above the limit at this omega) loses the seed in the carrying zone with
// probability unstable_loss.
struct FingerSpoonFillModel {
    double capture_rate_1_s = 16.0;
    double gap_per_adjust = 0.25;
    double softness_mm = 0.6;
    double extra_base = 0.075;
    double room_gain = 1.6;
    double gap_ref_mm = 6.0;
    double gap_gain = 1.3;
    double unstable_loss = 0.5;
};

// Calibration (20 x 250 spacings): round large qualified 88.98 %, CV_qualified 12.18 %
// (study 88.41, 12.32); ungraded mixture 87.18 %, 12.23 % (study 87.11, 12.01); the study's "CV"
// read as CV_qualified (file header). The release jitter below sets CV_qualified.
struct FingerSpoonParams {
    FingerSpoonGeometry geometry;
    FingerSpoonOperating operating;
    SeedPopulation seeds = maize_population(MaizeClass::round_large);
    ClampingParams clamping;
    FingerSpoonFillModel fill;
    // The seed drops from the spoon at the bottom of the plate into the furrow / onto the belt;
    // release speed about the spoon speed omega R2, horizontal backward.
    ReleaseParams release{0.10, 0.0, std::nullopt, 1.0, 0.0075, 0.010, 0.004};

    // What the device-generic code reads (analytic/scene.hpp visit_params).
    int cells() const { return geometry.spoons; }
    // Filled half a turn before the drop point.
    double fill_centre_pitches() const { return 0.5 * cells(); }
    // The clamp's hold limit depends on the seed's own mass (clamping_limit_angle_rad).
    static constexpr bool draws_seed_mass = true;
    // None: the finger spoon's DEM does not complete yet; its analytic level keeps the
    // published-point fit.
    static constexpr std::array<FillCoefficient<FingerSpoonFillModel>, 0> calibrated_fill{};
};

} // namespace sowsim::analytic
