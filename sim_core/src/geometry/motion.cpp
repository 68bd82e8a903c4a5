#include "sowsim/geometry/motion.hpp"

#include <algorithm>
#include <cmath>
#include <string>

namespace sowsim::geometry {
namespace {

constexpr double kRadPerDeg = 3.14159265358979323846 / 180.0;

Error invalid(std::string message) {
    return Error{ErrorCode::invalid_value, std::move(message), {}};
}

} // namespace

PiecewiseLinearProfile PiecewiseLinearProfile::constant(double value) {
    PiecewiseLinearProfile p;
    p.points_.front().value = value;
    return p;
}

Result<PiecewiseLinearProfile> PiecewiseLinearProfile::create(std::vector<ProfilePoint> points) {
    if (points.empty())
        return invalid("profile needs at least one point");
    for (std::size_t i = 0; i < points.size(); ++i) {
        if (!std::isfinite(points[i].t_s) || !std::isfinite(points[i].value))
            return invalid("profile point " + std::to_string(i) + " is not finite");
        if (i > 0 && !(points[i].t_s > points[i - 1].t_s))
            return invalid("profile point " + std::to_string(i) +
                           ": times must increase strictly (t = " + std::to_string(points[i].t_s) +
                           " s after " + std::to_string(points[i - 1].t_s) + " s)");
    }
    PiecewiseLinearProfile p;
    p.points_ = std::move(points);
    p.cumulative_.assign(p.points_.size(), 0.0);
    for (std::size_t i = 1; i < p.points_.size(); ++i) {
        const ProfilePoint& a = p.points_[i - 1];
        const ProfilePoint& b = p.points_[i];
        p.cumulative_[i] = p.cumulative_[i - 1] + 0.5 * (a.value + b.value) * (b.t_s - a.t_s);
    }
    p.offset_ = 0.0;
    p.offset_ = p.raw_integral(0.0);
    return p;
}

Result<PiecewiseLinearProfile>
PiecewiseLinearProfile::rate_limited(double value0, const std::vector<ProfilePoint>& commands,
                                     double max_slope, double latency_s) {
    if (!(max_slope > 0.0) || !std::isfinite(max_slope))
        return invalid("rate-limited profile: max slope must be positive");
    if (!(latency_s >= 0.0) || !std::isfinite(latency_s) || !std::isfinite(value0))
        return invalid("rate-limited profile: latency must be >= 0 and the start value finite");
    for (std::size_t i = 0; i < commands.size(); ++i) {
        if (!std::isfinite(commands[i].t_s) || !std::isfinite(commands[i].value))
            return invalid("rate-limited profile: command " + std::to_string(i) + " is not finite");
        if (i > 0 && !(commands[i].t_s > commands[i - 1].t_s))
            return invalid("rate-limited profile: command " + std::to_string(i) +
                           " is not later than the previous one");
    }
    std::vector<ProfilePoint> knots;
    double tau = commands.empty() ? 0.0 : std::min(0.0, commands.front().t_s + latency_s);
    double value = value0;
    double target = value0;
    knots.push_back({tau, value});
    auto add = [&](double t, double v) {
        if (t > knots.back().t_s)
            knots.push_back({t, v});
        else
            knots.back().value = v; // same instant: the later knot wins (slopes are unchanged)
    };
    for (const ProfilePoint& cmd : commands) {
        const double te = cmd.t_s + latency_s;
        // Ramp from (tau, value) towards target until te.
        const double reach = tau + std::abs(target - value) / max_slope;
        if (reach <= te) {
            add(reach, target);
            value = target;
        } else {
            value += std::copysign(max_slope * (te - tau), target - value);
        }
        add(te, value);
        tau = te;
        target = cmd.value;
    }
    add(tau + std::abs(target - value) / max_slope, target);
    return create(std::move(knots));
}

double PiecewiseLinearProfile::value(double t) const {
    if (t <= points_.front().t_s)
        return points_.front().value;
    if (t >= points_.back().t_s)
        return points_.back().value;
    const auto it = std::upper_bound(points_.begin(), points_.end(), t,
                                     [](double x, const ProfilePoint& p) { return x < p.t_s; });
    const ProfilePoint& b = *it;
    const ProfilePoint& a = *(it - 1);
    return a.value + (b.value - a.value) * (t - a.t_s) / (b.t_s - a.t_s);
}

double PiecewiseLinearProfile::slope(double t) const {
    if (t < points_.front().t_s || t >= points_.back().t_s)
        return 0.0;
    const auto it = std::upper_bound(points_.begin(), points_.end(), t,
                                     [](double x, const ProfilePoint& p) { return x < p.t_s; });
    const ProfilePoint& b = *it;
    const ProfilePoint& a = *(it - 1);
    return (b.value - a.value) / (b.t_s - a.t_s);
}

double PiecewiseLinearProfile::raw_integral(double t) const {
    const ProfilePoint& f = points_.front();
    if (t <= f.t_s)
        return (t - f.t_s) * f.value;
    const ProfilePoint& l = points_.back();
    if (t >= l.t_s)
        return cumulative_.back() + (t - l.t_s) * l.value;
    const auto it = std::upper_bound(points_.begin(), points_.end(), t,
                                     [](double x, const ProfilePoint& p) { return x < p.t_s; });
    const auto i = static_cast<std::size_t>(it - points_.begin()) - 1;
    const ProfilePoint& a = points_[i];
    return cumulative_[i] + 0.5 * (a.value + value(t)) * (t - a.t_s);
}

double PiecewiseLinearProfile::integral(double t) const {
    return raw_integral(t) - offset_;
}

TranslationSpec TranslationSpec::constant(const Vec3& v) {
    return TranslationSpec{PiecewiseLinearProfile::constant(v.x()),
                           PiecewiseLinearProfile::constant(v.y()),
                           PiecewiseLinearProfile::constant(v.z())};
}

Result<RigidMotion> RigidMotion::create(std::optional<RotationSpec> rotation,
                                        std::optional<TranslationSpec> translation,
                                        std::optional<FollowerSpec> follower,
                                        std::optional<BodyRotationSpec> body_rotation) {
    RigidMotion m;
    if (rotation) {
        if (!rotation->axis_point.allFinite() || !rotation->axis_dir.allFinite() ||
            !(rotation->axis_dir.norm() > 0.0))
            return invalid("rotation needs a finite axis point and a non-zero axis direction");
        rotation->axis_dir.normalize();
    }
    if (follower) {
        if (!follower->direction.allFinite() || !(follower->direction.norm() > 0.0))
            return invalid("follower needs a non-zero direction");
        if (!std::isfinite(follower->phase_offset_rad))
            return invalid("follower phase offset must be finite");
        if (!follower->driver_omega_rad_s && !rotation)
            return invalid("follower needs a driver profile or a rotation to take its phase from");
        follower->direction.normalize();
    }
    if (body_rotation) {
        BodyRotationSpec& b = *body_rotation;
        if (!b.axis_point.allFinite() || !b.axis_dir.allFinite() || !(b.axis_dir.norm() > 0.0))
            return invalid("body rotation needs a finite axis point and a non-zero axis direction");
        if (!(b.lever_arm_m > 0.0) || !std::isfinite(b.lever_arm_m))
            return invalid("body rotation lever_arm_m must be positive (got " +
                           std::to_string(b.lever_arm_m) + " m)");
        if (!std::isfinite(b.phase_offset_rad))
            return invalid("body rotation phase offset must be finite");
        if (!b.driver_omega_rad_s && !rotation)
            return invalid(
                "body rotation needs a driver profile or a rotation to take its phase from");
        // Every law segment is monotone, so |s| is largest at a segment's start or end.
        double s_max = 0.0;
        for (const CamSegment& seg : b.law.segments())
            for (const double deg : {seg.start_deg, seg.start_deg + seg.span_deg})
                s_max = std::max(s_max, std::abs(b.law.displacement_m(deg * kRadPerDeg)));
        s_max = std::max(s_max, std::abs(b.law.displacement_m(0.0)));
        if (!(s_max < b.lever_arm_m))
            return invalid("body rotation: the law's largest displacement " +
                           std::to_string(s_max) + " m reaches the lever arm " +
                           std::to_string(b.lever_arm_m) + " m (asin(s / arm) needs |s| < arm)");
        b.axis_dir.normalize();
    }
    m.rotation_ = std::move(rotation);
    m.translation_ = std::move(translation);
    m.follower_ = std::move(follower);
    m.body_rotation_ = std::move(body_rotation);
    return m;
}

Result<RigidMotion> RigidMotion::rotating(const Vec3& axis_point, const Vec3& axis_dir,
                                          double omega_rad_s) {
    if (!std::isfinite(omega_rad_s))
        return invalid("rotation speed must be finite");
    return create(RotationSpec{axis_point, axis_dir, AngularProfile::constant(omega_rad_s)},
                  std::nullopt);
}

double RigidMotion::rotation_angle_rad(double t) const {
    return rotation_ ? rotation_->omega_rad_s.integral(t) : 0.0;
}

double RigidMotion::rotation_rate_rad_s(double t) const {
    return rotation_ ? rotation_->omega_rad_s.value(t) : 0.0;
}

double RigidMotion::body_rotation_phase_rad(double t) const {
    if (!body_rotation_)
        return 0.0;
    const double driver = body_rotation_->driver_omega_rad_s
                              ? body_rotation_->driver_omega_rad_s->integral(t)
                              : rotation_angle_rad(t);
    return body_rotation_->phase_offset_rad + driver;
}

double RigidMotion::body_phase_rate(double t) const {
    return body_rotation_->driver_omega_rad_s ? body_rotation_->driver_omega_rad_s->value(t)
                                              : rotation_->omega_rad_s.value(t);
}

double RigidMotion::body_rotation_angle_rad(double t) const {
    if (!body_rotation_)
        return 0.0;
    return std::asin(body_rotation_->law.displacement_m(body_rotation_phase_rad(t)) /
                     body_rotation_->lever_arm_m);
}

// phi = asin(s / a), so phi' = s' / sqrt(a^2 - s^2) with s' = ds/dphase * dphase/dt.
double RigidMotion::body_rotation_rate_rad_s(double t) const {
    if (!body_rotation_)
        return 0.0;
    const CamState cs = body_rotation_->law.evaluate(body_rotation_phase_rad(t));
    const double a = body_rotation_->lever_arm_m;
    return cs.ds_m_per_rad * body_phase_rate(t) / std::sqrt(a * a - cs.s_m * cs.s_m);
}

double RigidMotion::follower_phase_rad(double t) const {
    if (!follower_)
        return 0.0;
    const double driver = follower_->driver_omega_rad_s ? follower_->driver_omega_rad_s->integral(t)
                                                        : rotation_angle_rad(t);
    return follower_->phase_offset_rad + driver;
}

Pose RigidMotion::pose(double t) const {
    Pose p;
    Vec3 shift = Vec3::Zero(); // s d - axis point, then rotated
    if (follower_)
        shift = follower_->law.displacement_m(follower_phase_rad(t)) * follower_->direction;
    Quat body = Quat::Identity();
    if (body_rotation_) {
        body = Quat(Eigen::AngleAxisd(body_rotation_angle_rad(t), body_rotation_->axis_dir));
        shift += body_rotation_->axis_point - body * body_rotation_->axis_point;
    }
    if (rotation_) {
        const Quat carrier(Eigen::AngleAxisd(rotation_angle_rad(t), rotation_->axis_dir));
        p.rotation = (carrier * body).normalized();
        p.translation = carrier * (shift - rotation_->axis_point) + rotation_->axis_point;
    } else {
        p.rotation = body;
        p.translation = shift;
    }
    if (translation_)
        p.translation += Vec3(translation_->vx_m_s.integral(t), translation_->vy_m_s.integral(t),
                              translation_->vz_m_s.integral(t));
    return p;
}

Vec3 RigidMotion::angular_velocity(double t) const {
    Vec3 w = rotation_ ? Vec3(rotation_->axis_dir * rotation_->omega_rad_s.value(t)) : Vec3::Zero();
    if (body_rotation_) {
        const Quat carrier =
            rotation_ ? Quat(Eigen::AngleAxisd(rotation_angle_rad(t), rotation_->axis_dir))
                      : Quat::Identity();
        w += body_rotation_rate_rad_s(t) * (carrier * body_rotation_->axis_dir);
    }
    return w;
}

Vec3 RigidMotion::velocity_at(double t, const Vec3& world_point) const {
    Vec3 v = Vec3::Zero();
    Vec3 u = Vec3::Zero();
    if (translation_) {
        u = Vec3(translation_->vx_m_s.integral(t), translation_->vy_m_s.integral(t),
                 translation_->vz_m_s.integral(t));
        v = Vec3(translation_->vx_m_s.value(t), translation_->vy_m_s.value(t),
                 translation_->vz_m_s.value(t));
    }
    Quat rot = Quat::Identity();
    if (rotation_) {
        rot = Quat(Eigen::AngleAxisd(rotation_angle_rad(t), rotation_->axis_dir));
        v += (rotation_->axis_dir * rotation_->omega_rad_s.value(t))
                 .cross(world_point - rotation_->axis_point - u);
    }
    if (follower_) {
        const double phase_rate = follower_->driver_omega_rad_s
                                      ? follower_->driver_omega_rad_s->value(t)
                                      : rotation_->omega_rad_s.value(t);
        const CamState cs = follower_->law.evaluate(follower_phase_rad(t));
        v += rot * follower_->direction * (cs.ds_m_per_rad * phase_rate);
    }
    if (body_rotation_) {
        // The body axis turns with the carrier only (B leaves its own axis fixed).
        const Vec3 axis_world = pose(t).apply(body_rotation_->axis_point);
        v += body_rotation_rate_rad_s(t) *
             (rot * body_rotation_->axis_dir).cross(world_point - axis_world);
    }
    return v;
}

} // namespace sowsim::geometry
