// Walls: set-up, prescribed-motion kinematics per step, and the displacement bound that feeds
// the skin test.
#include "simulation_impl.hpp"
#include "wall_option_checks.hpp"
#include "wall_rocking_state.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numbers>
#include <string>

namespace sowsim::dem {

namespace {

Result<void> check_wall_options(const Simulation::Impl& im, const WallOptions& o) {
    if (auto v = im.validate_material(o.material, "wall"); !v)
        return v;
    if (!o.torque_reference_m.allFinite())
        return Error::at(ErrorCode::invalid_value, "/wall/torque_reference_m",
                         "torque reference must be finite");
    if (o.spring) {
        const WallSpring& sp = *o.spring;
        const std::string who = "wall '" + o.name + "': spring ";
        if (!sp.direction.allFinite() || !(sp.direction.norm() > 1e-12))
            return Error::at(ErrorCode::invalid_value, "/wall/spring/direction",
                             who + "direction must be a finite non-zero vector");
        if (auto ok = detail::check_wall_numbers(
                who,
                {{sp.mass_kg, detail::Bound::positive, "/wall/spring/mass_kg"},
                 {sp.preload_n, detail::Bound::finite, "/wall/spring/preload_n"},
                 {sp.stiffness_n_m, detail::Bound::non_negative, "/wall/spring/stiffness_n_m"},
                 {sp.damping_n_s_m, detail::Bound::non_negative, "/wall/spring/damping_n_s_m"},
                 {sp.max_opening_m, detail::Bound::positive, "/wall/spring/max_opening_m"},
                 {sp.phase_offset_rad, detail::Bound::finite, "/wall/spring/phase_offset_rad"}});
            !ok)
            return ok;
    }
    if (o.rocking)
        return detail::check_rocking(o);
    return {};
}

// d(rotation angle)/dt: |omega| signed by the way the angle runs (RigidMotion exposes the vector
// only).
double rotation_rate(const geometry::RigidMotion& m, double t, double dt) {
    const double w = m.angular_velocity(t).norm();
    return m.rotation_angle_rad(t + dt) >= m.rotation_angle_rad(t - dt) ? w : -w;
}

// Groups the points into at most 4 x 4 x 4 balls by a grid over their bounding box: a few dozen
// balls bound a mesh of any size, and for the drum's long strips (vertices on the two end rings
// only) each ball spans a few degrees of the ring, so the bound is within a few per cent of the
// largest vertex displacement where the box of the whole drum overstated it by sqrt(2).
void set_motion_balls(detail::Wall& w, const std::vector<Vec3>& points) {
    w.motion_ball_centre.clear();
    w.motion_ball_radius.clear();
    if (points.empty())
        return;
    geometry::Aabb box;
    for (const Vec3& p : points)
        box.add(p);
    constexpr int k = 4;
    const Vec3 ext = (box.hi - box.lo).cwiseMax(1e-12);
    auto cell = [&](const Vec3& p) {
        int c = 0;
        for (int a = 0; a < 3; ++a) {
            const int i = std::clamp(static_cast<int>((p[a] - box.lo[a]) / ext[a] * k), 0, k - 1);
            c = c * k + i;
        }
        return c;
    };
    std::vector<geometry::Aabb> cells(k * k * k);
    std::vector<std::uint8_t> used(k * k * k, 0);
    for (const Vec3& p : points) {
        const int c = cell(p);
        cells[static_cast<std::size_t>(c)].add(p);
        used[static_cast<std::size_t>(c)] = 1;
    }
    std::vector<double> radius(k * k * k, 0.0);
    for (const Vec3& p : points) {
        const auto c = static_cast<std::size_t>(cell(p));
        const Vec3 centre = 0.5 * (cells[c].lo + cells[c].hi);
        radius[c] = std::max(radius[c], (p - centre).norm());
    }
    for (std::size_t c = 0; c < cells.size(); ++c)
        if (used[c]) {
            w.motion_ball_centre.push_back(0.5 * (cells[c].lo + cells[c].hi));
            w.motion_ball_radius.push_back(radius[c]);
        }
}

// Corners of a box, the points of a geometry whose surface lies in it.
std::vector<Vec3> box_corners(const geometry::Aabb& b) {
    std::vector<Vec3> out;
    for (int k = 0; k < 8; ++k)
        out.emplace_back((k & 1) ? b.hi.x() : b.lo.x(), (k & 2) ? b.hi.y() : b.lo.y(),
                         (k & 4) ? b.hi.z() : b.lo.z());
    return out;
}

// How far any point of the wall's surface has moved since the last rebuild, at most. A plane's
// displacement field is affine, so within the domain it is largest at one of the domain's corners;
// a mesh or cylinder is bounded through its vertex balls (set_motion_balls).
double displacement_bound(const detail::Wall& w, const Box& domain) {
    if (w.kind == detail::WallKind::plane || w.motion_ball_centre.empty()) {
        const geometry::Pose rel = w.pose * w.pose_at_rebuild.inverse();
        geometry::Aabb box;
        box.add(domain.min);
        box.add(domain.max);
        double d2 = 0.0;
        for (const Vec3& c : box_corners(box))
            d2 = std::max(d2, (rel.apply(c) - c).squaredNorm());
        return std::sqrt(d2);
    }
    // |(R - R0) u| = |(R R0^T - I) R0 u| <= 2 sin(theta / 2) |u|, theta the angle of R R0^T
    const double theta = w.pose.rotation.angularDistance(w.pose_at_rebuild.rotation);
    const double spread = 2.0 * std::sin(0.5 * std::min(theta, std::numbers::pi));
    double d = 0.0;
    for (std::size_t k = 0; k < w.motion_ball_centre.size(); ++k) {
        const Vec3& c = w.motion_ball_centre[k];
        const double dc = (w.pose.apply(c) - w.pose_at_rebuild.apply(c)).norm();
        d = std::max(d, dc + spread * w.motion_ball_radius[k]);
    }
    return d;
}

// Pose, rotation, spin and the velocity field v(x) = v_origin + omega x x of a moving wall at t.
void set_kinematics(detail::Wall& w, double t) {
    if (w.rocking)
        return detail::set_rocking_kinematics(w, t);
    w.pose = w.pose_at(t);
    w.rot = w.pose.rotation.toRotationMatrix();
    w.omega = w.motion.angular_velocity(t);
    w.v_origin = w.motion.velocity_at(t, Vec3::Zero());
    if (w.sprung) {
        if (w.spring.direction_in_world) {
            // the body point at the origin is the motion's point at -s d (Wall::velocity_at)
            w.d_world = w.spring.direction;
            w.v_origin = w.motion.velocity_at(t, -w.s * w.d_world);
        } else {
            w.d_world = w.rot * w.spring.direction;
        }
        w.v_origin += w.s_dot * w.d_world;
    }
    w.reference_world = w.pose.apply(w.torque_reference);
}

detail::Wall make_wall(const Simulation::Impl& im, const WallOptions& o, detail::WallKind kind) {
    detail::Wall w;
    w.kind = kind;
    w.name = o.name;
    w.material = o.material.value;
    w.motion = o.motion;
    w.moving = !o.motion.is_stationary() || o.spring.has_value() || o.rocking.has_value();
    w.torque_reference = o.torque_reference_m;
    w.reference_world = o.torque_reference_m;
    if (o.spring) {
        w.sprung = true;
        w.spring = *o.spring;
        w.spring.direction.normalize();
        const double t = im.time_s();
        const auto cs =
            w.spring.cam.evaluate(w.motion.rotation_angle_rad(t) + w.spring.phase_offset_rad);
        // the wall starts where it was given unless the groove holds it open
        w.s = std::min(std::max(cs.s_m, 0.0), w.spring.max_opening_m);
        w.s_dot = 0.0;
    }
    if (o.rocking)
        detail::init_rocking(w, *o.rocking);
    // kinematics at the current time (a wall added between runs)
    if (w.moving) {
        set_kinematics(w, im.time_s());
        w.pose_at_rebuild = w.pose;
    }
    return w;
}

} // namespace

Result<WallIdx> Simulation::add_plane(const geometry::Plane& plane, const WallOptions& options) {
    auto& im = *impl_;
    if (auto v = check_wall_options(im, options); !v)
        return v.take_error();
    if (!plane.point.allFinite() || !plane.normal.allFinite() ||
        std::abs(plane.normal.norm() - 1.0) > 1e-9)
        return Error::at(ErrorCode::invalid_value, "/wall/plane",
                         "plane needs a finite point and a unit normal");
    auto w = make_wall(im, options, detail::WallKind::plane);
    w.plane = plane;
    im.walls.push_back(std::move(w));
    im.mark_dirty();
    return WallIdx{static_cast<std::uint32_t>(im.walls.size() - 1)};
}

Result<WallIdx> Simulation::add_cylinder(const geometry::Cylinder& cylinder,
                                         const WallOptions& options) {
    auto& im = *impl_;
    if (auto v = check_wall_options(im, options); !v)
        return v.take_error();
    if (!(cylinder.radius_m > 0.0) || !(cylinder.z_max_m > cylinder.z_min_m) ||
        std::abs(cylinder.axis_dir.norm() - 1.0) > 1e-9)
        return Error::at(
            ErrorCode::invalid_value, "/wall/cylinder",
            "cylinder needs radius > 0, z_max > z_min and a unit axis (use Cylinder::create)");
    auto w = make_wall(im, options, detail::WallKind::cylinder);
    w.cylinder = cylinder;
    // Bounding box of the finite cylinder (its two end discs) in the body frame.
    const Vec3 a = cylinder.axis_dir;
    const Vec3 e = (Vec3::Ones() - a.cwiseAbs2()).cwiseMax(0.0).cwiseSqrt() * cylinder.radius_m;
    for (double z : {cylinder.z_min_m, cylinder.z_max_m}) {
        const Vec3 c = cylinder.axis_point + z * a;
        w.body_bounds.add(c + e);
        w.body_bounds.add(c - e);
    }
    set_motion_balls(w, box_corners(w.body_bounds));
    im.walls.push_back(std::move(w));
    im.mark_dirty();
    return WallIdx{static_cast<std::uint32_t>(im.walls.size() - 1)};
}

Result<WallIdx> Simulation::add_mesh(geometry::TriangleMesh mesh, const WallOptions& options) {
    auto& im = *impl_;
    if (auto v = check_wall_options(im, options); !v)
        return v.take_error();
    if (mesh.triangle_count() == 0)
        return Error::at(ErrorCode::invalid_value, "/wall/mesh", "mesh wall has no triangles");
    auto w = make_wall(im, options, detail::WallKind::mesh);
    w.body_bounds = mesh.bounds();
    set_motion_balls(w, mesh.vertices());
    w.mesh = std::move(mesh);
    w.bins_margin = 0.0; // bins are built at the first rebuild, for the largest sphere + skin
    im.walls.push_back(std::move(w));
    im.mark_dirty();
    return WallIdx{static_cast<std::uint32_t>(im.walls.size() - 1)};
}

void Simulation::Impl::advance_springs(double t_next) {
    const double dt = config.dt_s;
    for (auto& w : walls) {
        if (w.rocking)
            detail::advance_rocking(w, dt);
        if (!w.sprung)
            continue;
        const WallSpring& sp = w.spring;
        // symplectic Euler on the force of the last evaluation
        const double a =
            (w.f_along - sp.preload_n - sp.stiffness_n_m * w.s - sp.damping_n_s_m * w.s_dot) /
            sp.mass_kg;
        w.s_dot += dt * a;
        w.s += dt * w.s_dot;
        const auto cs = sp.cam.evaluate(w.motion.rotation_angle_rad(t_next) + sp.phase_offset_rad);
        if (w.s < cs.s_m) {
            w.s = cs.s_m;
            w.s_dot = cs.ds_m_per_rad * rotation_rate(w.motion, t_next, dt);
        }
        if (w.s > sp.max_opening_m) {
            w.s = sp.max_opening_m;
            w.s_dot = std::min(w.s_dot, 0.0);
        }
    }
}

void Simulation::Impl::update_wall_kinematics(double t) {
    for (auto& w : walls) {
        if (!w.moving)
            continue;
        set_kinematics(w, t);
        w.displacement_since_rebuild = displacement_bound(w, config.domain);
    }
}

double Simulation::Impl::max_wall_displacement() const {
    double d = 0.0;
    for (const auto& w : walls)
        d = std::max(d, w.displacement_since_rebuild);
    return d;
}

std::size_t Simulation::wall_count() const {
    return impl_->walls.size();
}

WallLoad Simulation::wall_load(WallIdx wall) const {
    if (!wall.valid() || wall.value >= impl_->loads.last.size())
        return {};
    return impl_->loads.last[wall.value];
}

std::vector<WallLoad> Simulation::wall_loads() const {
    std::vector<WallLoad> out = impl_->loads.last;
    out.resize(impl_->walls.size());
    return out;
}

double Simulation::wall_work_j(WallIdx wall) const {
    if (!wall.valid() || wall.value >= impl_->walls.size())
        return 0.0;
    return impl_->walls[wall.value].work_j;
}

geometry::Pose Simulation::wall_pose(WallIdx wall) const {
    if (!wall.valid() || wall.value >= impl_->walls.size())
        return {};
    const auto& w = impl_->walls[wall.value];
    return w.moving ? w.pose_at(impl_->time_s()) : geometry::Pose{};
}

double Simulation::wall_opening_m(WallIdx wall) const {
    if (!wall.valid() || wall.value >= impl_->walls.size())
        return 0.0;
    const auto& w = impl_->walls[wall.value];
    return w.sprung ? w.s : 0.0;
}

Result<void> Simulation::set_wall_motion(WallIdx wall, geometry::RigidMotion motion) {
    auto& im = *impl_;
    if (!wall.valid() || wall.value >= im.walls.size())
        return Error::at(ErrorCode::invalid_value, "/wall",
                         "set_wall_motion: no wall with index " + std::to_string(wall.value));
    auto& w = im.walls[wall.value];
    const double t = im.time_s();
    const geometry::Pose a = w.motion.pose(t), b = motion.pose(t);
    const double dx = (a.translation - b.translation).norm();
    const double dq = a.rotation.angularDistance(b.rotation);
    if (!(dx <= 1e-9) || !(dq <= 1e-9)) {
        char buf[160];
        std::snprintf(buf, sizeof buf,
                      "set_wall_motion: the new motion of wall %u ('%s') is not continuous at t = "
                      "%.9g s: pose differs by %.3g m and %.3g rad (limit 1e-9)",
                      wall.value, w.name.c_str(), t, dx, dq);
        return Error::at(ErrorCode::invalid_value,
                         "/wall/" + std::to_string(wall.value) + "/motion", buf);
    }
    const bool was_moving = w.moving;
    w.motion = std::move(motion);
    w.moving = !w.motion.is_stationary() || w.sprung || w.rocking;
    if (w.moving) {
        set_kinematics(w, t);
        if (!was_moving) // a static wall's rebuild pose is the identity
            w.pose_at_rebuild = geometry::Pose{};
    } else {
        // the pose at t is the identity within 1e-9; a static wall is evaluated in world frame
        w.pose = geometry::Pose{};
        w.rot = Eigen::Matrix3d::Identity();
        w.omega = Vec3::Zero();
        w.v_origin = Vec3::Zero();
        w.reference_world = w.torque_reference;
        w.displacement_since_rebuild = 0.0;
        im.need_rebuild = true; // its motion since the last rebuild is no longer tracked
    }
    return {};
}

} // namespace sowsim::dem
