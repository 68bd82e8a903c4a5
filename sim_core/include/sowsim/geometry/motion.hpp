// sowsim::geometry — prescribed rigid motion of walls as a function of time.
//
// A RigidMotion composes, in the body's reference frame (its position at t = 0):
//   1. an optional follower: displacement s(phase) along a body-fixed direction, s from a CamLaw;
//   2. an optional rotation by angle theta(t) = integral_0^t omega dt about an axis through a
//   point;
//   3. an optional translation u(t) = integral_0^t v dt.
//   x(t) = R(theta(t)) (x0 + s(phase(t)) d - p) + p + u(t)
// The follower's phase is the motion's own rotation angle plus an offset (a spoon on the rotating
// plate following a fixed groove), or the angle of a separate driver profile.
// An optional body rotation (BodyRotationSpec) turns the part about its own axis first, so the
// axis rides with the follower and the carrier rotation:
//   x(t) = R(theta(t)) (B(phi(t)) (x0 - q) + q + s(phase(t)) d - p) + p + u(t)
#pragma once

#include <optional>
#include <vector>

#include "sowsim/common/result.hpp"
#include "sowsim/geometry/vec.hpp"

namespace sowsim::geometry {

struct ProfilePoint {
    double t_s = 0.0;
    double value = 0.0;
};

// Piecewise-linear function of time with its exact integral from t = 0. Constant before the first
// point and after the last. Used for omega(t) (rad/s) and for each component of v(t) (m/s).
class PiecewiseLinearProfile {
public:
    PiecewiseLinearProfile() = default; // constant 0
    static PiecewiseLinearProfile constant(double value);
    // Times strictly increasing, values finite; invalid_value naming the point index otherwise.
    static Result<PiecewiseLinearProfile> create(std::vector<ProfilePoint> points);
    // Starts at value0 and follows step commands (at command.t_s + latency_s the target becomes
    // command.value) with |slope| <= max_slope (the motor's largest angular acceleration); a
    // command arriving during a ramp redirects it from where it is. Times strictly increasing,
    // max_slope > 0.
    static Result<PiecewiseLinearProfile> rate_limited(double value0,
                                                       const std::vector<ProfilePoint>& commands,
                                                       double max_slope, double latency_s = 0.0);

    double value(double t) const;
    double slope(double t) const;    // derivative (0 outside the points); right derivative at knots
    double integral(double t) const; // integral from 0 to t (negative for t < 0), exact
    const std::vector<ProfilePoint>& points() const { return points_; }

private:
    std::vector<ProfilePoint> points_{ProfilePoint{}};
    std::vector<double> cumulative_{0.0}; // integral from points_[0].t_s to points_[i].t_s
    double offset_ = 0.0;                 // integral from points_[0].t_s to 0
    double raw_integral(double t) const;
};

using AngularProfile = PiecewiseLinearProfile;

// --- cam laws ----------------------------------------------------------------------------------

enum class CamSegmentKind { dwell, linear, harmonic, cycloidal };
const char* to_string(CamSegmentKind kind);

// One segment of a cam: over [start_deg, start_deg + span_deg) the follower moves by rise_m
// (negative: return) with the given law, x = (phase - start) / span in [0, 1]:
//   linear    s = h x                      (velocity jumps at the ends)
//   harmonic  s = h (1 - cos(pi x)) / 2    (acceleration jumps at the ends)
//   cycloidal s = h (x - sin(2 pi x)/(2 pi))  (velocity and acceleration continuous; the "sine
//             acceleration" law; a return h < 0 reads h_abs [1 - x + sin(2 pi x)/(2 pi)] from the
//             top)
//   dwell     s = 0 (rise_m must be 0)
struct CamSegment {
    CamSegmentKind kind = CamSegmentKind::dwell;
    double start_deg = 0.0;
    double span_deg = 0.0;
    double rise_m = 0.0;
};

struct CamState {
    double s_m = 0.0;
    double ds_m_per_rad = 0.0;
    double d2s_m_per_rad2 = 0.0;
};

// Periodic cam (one revolution = 360 deg). Segments are listed in travel order starting anywhere:
// each starts at or after the end of the previous one (angles taken modulo 360 going round), the
// last ends no later than the first start + 360; gaps are dwells. The follower is at initial_m at
// the start of the first listed segment, and the rises must sum to zero (a closed groove).
class CamLaw {
public:
    CamLaw() = default;
    // invalid_value naming the segment index: span <= 0 or > 360, non-finite values, overlap with
    // the previous segment, rise != 0 for a dwell, travel exceeding one revolution, rises not
    // closing.
    static Result<CamLaw> create(std::vector<CamSegment> segments, double initial_m = 0.0);

    CamState evaluate(double phase_rad) const;
    double displacement_m(double phase_rad) const { return evaluate(phase_rad).s_m; }
    const std::vector<CamSegment>& segments() const { return segments_; }

private:
    std::vector<CamSegment> segments_;
    std::vector<double> start_unwrapped_deg_; // in [first start, first start + 360)
    std::vector<double> level_before_m_;      // follower position at each segment's start
};

// Finger-spoon meter groove (devices.md sec. 2, the static-and-dynamic finger-spoon clamping
// study). Phase 0 = start of the filling zone, zones filling 85, clearing 120, guiding 100,
// dropping 55 deg. Our reading (the study's phase ranges and motion angles disagree, see
// devices.md): follower displacement from the base circle r0 = 50 mm; far dwell h1 = 8 mm over
// filling; a harmonic rise to h2 = 14 mm over 20 deg at the filling/clearing boundary; dwell at h2;
// the cycloidal return S = h2 [1 - d/d2 + sin(2 pi d/d2)/(2 pi)] over d2 = 55 deg ending at the
// clearing/guiding boundary (clamped through guiding); the harmonic rise S = A [1 - cos(pi d/d3)]/2
// over d3 = 35 deg at the start of dropping. The study prints A = r0 (50 mm), which cannot close
// the groove after a 14 mm return; we read A = h1 (8 mm) so the groove is closed. All figures are
// parameters.
struct FingerSpoonCamParams {
    double h1_m = 0.008;
    double h2_m = 0.014;
    double filling_deg = 85.0;
    double clearing_deg = 120.0;
    double guiding_deg = 100.0;
    double dropping_deg = 55.0;
    double rise_span_deg = 20.0; // h1 -> h2
    double d2_deg = 55.0;        // cycloidal return
    double d3_deg = 35.0;        // harmonic rise
    double harmonic_rise_m = 0.008;
};
Result<CamLaw> finger_spoon_cam(const FingerSpoonCamParams& params = {});

// Pickup-finger meter slideway cam (devices.md sec. 4, the clamping-splint potato meter study):
// opening for the drop, linear S1 = 70 mm (delta - 340 deg)/10 deg over 340..350 deg; closing for
// the clamp, sine acceleration S2 = 60 mm [1 - (delta-30)/15 + sin(2 pi (delta-30)/15)/(2 pi)] over
// 30..45 deg. The study gives no law between the drop (70 mm) and the fill (60 mm); we close the
// cam with a harmonic 10 mm return over [settle_start_deg, settle_start_deg + settle_span_deg]
// (default 0..20 deg). s = 0 is the clamped position.
struct PickupFingerCamParams {
    double open_m = 0.070;
    double open_start_deg = 340.0;
    double open_span_deg = 10.0;
    double fill_m = 0.060;
    double close_start_deg = 30.0;
    double close_span_deg = 15.0;
    double settle_start_deg = 0.0;
    double settle_span_deg = 20.0;
};
Result<CamLaw> pickup_finger_cam(const PickupFingerCamParams& params = {});

// --- rigid motion ------------------------------------------------------------------------------

struct RotationSpec {
    Vec3 axis_point = Vec3::Zero();
    Vec3 axis_dir =
        Vec3::UnitZ(); // normalised by RigidMotion::create; positive omega is right-handed
    AngularProfile omega_rad_s = AngularProfile::constant(0.0);
};

struct TranslationSpec {
    PiecewiseLinearProfile vx_m_s = PiecewiseLinearProfile::constant(0.0);
    PiecewiseLinearProfile vy_m_s = PiecewiseLinearProfile::constant(0.0);
    PiecewiseLinearProfile vz_m_s = PiecewiseLinearProfile::constant(0.0);
    static TranslationSpec constant(const Vec3& v_m_s);
};

struct FollowerSpec {
    CamLaw law;
    Vec3 direction = Vec3::UnitX(); // body frame (rotates with the body), normalised by create
    double phase_offset_rad = 0.0;
    // Phase = phase_offset + driver angle when set, else + the motion's own rotation angle.
    std::optional<AngularProfile> driver_omega_rad_s;
};

// A part turning about its own axis while it is carried (the pickup finger's splint swung on its
// crank by the clearing switch): a lever of arm lever_arm_m fixed to the part has its tip pushed
// by the cam law's displacement s(phase), normal to the lever at rest, so the part turns by
//   phi = asin(s / lever_arm_m)
// about axis_dir through axis_point (the body's reference frame, i.e. world at t = 0; both move
// with the follower and the carrier). Positive phi is right-handed about axis_dir. The phase is
// phase_offset_rad plus the driver's angle when set, else plus the carrier rotation's angle.
struct BodyRotationSpec {
    Vec3 axis_point = Vec3::Zero();
    Vec3 axis_dir = Vec3::UnitX(); // normalised by RigidMotion::create
    CamLaw law;
    double lever_arm_m = 0.0;
    double phase_offset_rad = 0.0;
    std::optional<AngularProfile> driver_omega_rad_s;
};

class RigidMotion {
public:
    RigidMotion() = default; // stationary
    static RigidMotion stationary() { return RigidMotion{}; }
    // invalid_value for a zero/non-finite axis or follower direction, or a follower with neither a
    // driver nor a rotation.
    // A body rotation is also refused (invalid_value) for a lever arm that is not positive, a law
    // whose largest |s| reaches the lever arm (the lever would pass its dead point, phi' -> inf),
    // or no phase source.
    static Result<RigidMotion> create(std::optional<RotationSpec> rotation,
                                      std::optional<TranslationSpec> translation,
                                      std::optional<FollowerSpec> follower = std::nullopt,
                                      std::optional<BodyRotationSpec> body_rotation = std::nullopt);
    // Constant-speed rotation (the drum).
    static Result<RigidMotion> rotating(const Vec3& axis_point, const Vec3& axis_dir,
                                        double omega_rad_s);

    bool is_stationary() const {
        return !rotation_ && !translation_ && !follower_ && !body_rotation_;
    }

    // The carrier rotation's angle and signed rate about its axis (a body rotation not included:
    // grooves and cams take their phase from the carrier).
    double rotation_angle_rad(double t) const;
    double rotation_rate_rad_s(double t) const;
    double follower_phase_rad(double t) const;
    // The body rotation's phase, angle phi and rate phi' (0 without one).
    double body_rotation_phase_rad(double t) const;
    double body_rotation_angle_rad(double t) const;
    double body_rotation_rate_rad_s(double t) const;
    // Maps reference-frame points to world at time t.
    Pose pose(double t) const;
    // Velocity of the body point that is at world_point at time t: omega x (x - p - u) + v + R d
    // s_dot.
    // With a body rotation add phi' (R b) x (x - q_world).
    Vec3 velocity_at(double t, const Vec3& world_point) const;
    // The carrier's omega plus phi' R b.
    Vec3 angular_velocity(double t) const;

private:
    std::optional<RotationSpec> rotation_;
    std::optional<TranslationSpec> translation_;
    std::optional<FollowerSpec> follower_;
    std::optional<BodyRotationSpec> body_rotation_;
    double body_phase_rate(double t) const;
};

} // namespace sowsim::geometry
