// Rocking walls: checks, kinematics, the torque about the pivot and the integration of the angle.
#include "wall_rocking_state.hpp"
#include "simulation_impl.hpp"
#include "wall_option_checks.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <string>

namespace sowsim::dem::detail {

Result<void> check_rocking(const WallOptions& o) {
    const WallRocking& r = *o.rocking;
    const std::string who = "wall '" + o.name + "': rocking ";
    if (!r.pivot_m.allFinite())
        return Error::at(ErrorCode::invalid_value, "/wall/rocking/pivot_m",
                         who + "pivot_m must be finite");
    if (!r.axis.allFinite() || !(r.axis.norm() > 1e-12))
        return Error::at(ErrorCode::invalid_value, "/wall/rocking/axis",
                         who + "axis must be a finite non-zero vector");
    if (auto ok = check_wall_numbers(
            who, {{r.inertia_kg_m2, Bound::positive, "/wall/rocking/inertia_kg_m2"},
                  {r.stiffness_nm_rad, Bound::non_negative, "/wall/rocking/stiffness_nm_rad"},
                  {r.damping_nm_s_rad, Bound::non_negative, "/wall/rocking/damping_nm_s_rad"}});
        !ok)
        return ok;
    if (!(r.max_angle_rad > 0.0) || !(r.max_angle_rad < 0.5 * std::numbers::pi))
        return Error::at(ErrorCode::invalid_value, "/wall/rocking/max_angle_rad",
                         who + "max_angle_rad must lie in (0, pi/2)");
    if (o.spring && o.spring->direction_in_world)
        return Error::at(ErrorCode::invalid_value, "/wall/rocking",
                         who + "cannot ride on a world-fixed slide (spring.direction_in_world)");
    return {};
}

void init_rocking(Wall& w, const WallRocking& rocking) {
    w.rocking = true;
    w.rock = rocking;
    w.rock.axis.normalize();
    w.psi = 0.0;
    w.psi_dot = 0.0;
    w.m_about = 0.0;
}

void set_rocking_kinematics(Wall& w, double t) {
    const geometry::Pose carrier = w.motion.pose(t);
    w.pose = w.pose_at(t);
    w.rot = w.pose.rotation.toRotationMatrix();
    // the slide and the axis turn with the carrier only (the rocking turns about the axis, and
    // the slide is applied before it)
    w.d_world = carrier.rotate(w.spring.direction);
    w.rock_axis_world = carrier.rotate(w.rock.axis);
    w.pivot_world = w.pose.apply(w.rock.pivot_m);
    w.omega = w.motion.angular_velocity(t) + w.psi_dot * w.rock_axis_world;
    // v(x) = v_motion(x) + s' d_world + psi' a_world x (x - pivot), at x = 0
    w.v_origin = w.motion.velocity_at(t, Vec3::Zero()) + w.s_dot * w.d_world -
                 w.psi_dot * w.rock_axis_world.cross(w.pivot_world);
    w.reference_world = w.pose.apply(w.torque_reference);
}

void advance_rocking(Wall& w, double dt) {
    const WallRocking& r = w.rock;
    const double a =
        (w.m_about - r.stiffness_nm_rad * w.psi - r.damping_nm_s_rad * w.psi_dot) / r.inertia_kg_m2;
    w.psi_dot += dt * a;
    w.psi += dt * w.psi_dot;
    if (w.psi > r.max_angle_rad) {
        w.psi = r.max_angle_rad;
        w.psi_dot = std::min(w.psi_dot, 0.0);
    } else if (w.psi < -r.max_angle_rad) {
        w.psi = -r.max_angle_rad;
        w.psi_dot = std::max(w.psi_dot, 0.0);
    }
}

double rocking_moment(const Wall& w, const Vec3& force_n, const Vec3& torque_ref_nm,
                      const Vec3& rolling_nm) {
    const Vec3 about_pivot =
        torque_ref_nm + rolling_nm + (w.reference_world - w.pivot_world).cross(force_n);
    return about_pivot.dot(w.rock_axis_world);
}

double rocking_moment(const Wall& w, const std::vector<ThreadBuffers>& bufs, std::size_t wi) {
    Vec3 f = Vec3::Zero(), t = Vec3::Zero(), tr = Vec3::Zero();
    for (const auto& b : bufs) {
        const WallAccum& a = b.walls[wi];
        f += Vec3(a.f[0], a.f[1], a.f[2]);
        t += Vec3(a.t[0], a.t[1], a.t[2]);
        tr += Vec3(a.tr[0], a.tr[1], a.tr[2]);
    }
    return rocking_moment(w, f, t, tr);
}

} // namespace sowsim::dem::detail

namespace sowsim::dem {

double rocking_effective_mass_kg(const WallRocking& rocking, const geometry::TriangleMesh& mesh) {
    const Vec3 a = rocking.axis.normalized();
    double l2 = 0.0;
    for (const Vec3& v : mesh.vertices()) {
        const Vec3 u = v - rocking.pivot_m;
        l2 = std::max(l2, (u - u.dot(a) * a).squaredNorm());
    }
    return l2 > 0.0 ? rocking.inertia_kg_m2 / l2 : std::numeric_limits<double>::infinity();
}

double Simulation::wall_rocking_angle_rad(WallIdx wall) const {
    if (!wall.valid() || wall.value >= impl_->walls.size())
        return 0.0;
    const auto& w = impl_->walls[wall.value];
    return w.rocking ? w.psi : 0.0;
}

} // namespace sowsim::dem
