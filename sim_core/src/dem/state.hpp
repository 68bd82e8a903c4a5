// Internal state of the engine: structure-of-arrays for component spheres ("elements") and clump
// bodies, walls, neighbour list and contact history. Not part of the public API.
#pragma once

#include "pair_params.hpp"
#include "sowsim/dem/clump_template.hpp"
#include "sowsim/dem/config.hpp"
#include "sowsim/dem/material.hpp"
#include "sowsim/dem/observer.hpp"
#include "sowsim/dem/population.hpp"
#include "sowsim/dem/simulation.hpp"
#include "sowsim/geometry/mesh_bins.hpp"
#include "sowsim/geometry/motion.hpp"
#include "sowsim/geometry/primitives.hpp"
#include "sowsim/geometry/triangle_mesh.hpp"

#include <chrono>
#include <cstdint>
#include <string>
#include <vector>

namespace sowsim::dem::detail {

using DVec = std::vector<double>;
using U32Vec = std::vector<std::uint32_t>;
using I32Vec = std::vector<std::int32_t>;

inline constexpr std::uint32_t kNone = 0xffffffffu;

// One sphere that takes part in contacts: a single-sphere body, or one component of a clump.
// Single spheres carry the body state themselves (fast path: no indirection, no quaternion).
struct Elements {
    DVec x, y, z;    // centre
    DVec vx, vy, vz; // centre velocity (clump component: v + w x r)
    DVec wx, wy, wz; // angular velocity (clump component: the clump's)
    DVec radius;
    DVec mass;        // mass of the body it belongs to (m* uses it)
    DVec inv_mass;    // single: 1/m; component: 0
    DVec inv_inertia; // single: 1/(0.4 m R^2); component: 0
    DVec rx, ry, rz;  // component: offset from the clump centre of mass (world); single: 0
    DVec x0, y0, z0;  // centre at the last neighbour rebuild
    DVec half_skin;   // this sphere's share of a pair's skin (skin_m / 2 unless FastSkin)
    DVec skin_w2;     // (skin_m / 2 / half_skin)^2: scales its displacement in the skin test
    DVec fx, fy, fz;  // total contact force of the last step (gravity not included)
    DVec tx, ty, tz;  // total torque about the sphere centre of the last step
    DVec peak_f2;     // largest |single contact force|^2 since insertion
    U32Vec material;
    I32Vec owner;     // clump slot, -1 for a single sphere
    U32Vec component; // index of the sphere in its clump template
    U32Vec body_id;   // BodyId value of the body
    U32Vec uid;       // unique per element, never reused (history key)

    std::size_t size() const { return x.size(); }
    void resize(std::size_t n);
    // Reorders (and drops) elements: new slot k takes old slot new_to_old[k].
    void permute(const std::vector<std::uint32_t>& new_to_old);
};

// Every per-element array, for resize/permute. clang-format reflows an X-macro list differently
// on every pass, so it is kept out of it.
// clang-format off
#define SOWSIM_DEM_ELEMENT_ARRAYS(X) \
    X(x) X(y) X(z) X(vx) X(vy) X(vz) X(wx) X(wy) X(wz) \
    X(radius) X(mass) X(inv_mass) X(inv_inertia) X(rx) X(ry) X(rz) X(x0) X(y0) X(z0) \
    X(half_skin) X(skin_w2) \
    X(fx) X(fy) X(fz) X(tx) X(ty) X(tz) X(peak_f2) X(material) X(owner) X(component) \
    X(body_id) X(uid)
// clang-format on

struct Clumps {
    DVec x, y, z, vx, vy, vz;
    DVec lx, ly, lz;             // angular momentum about the centre of mass, world frame
    DVec qw, qx, qy, qz;         // principal frame -> world
    DVec wx, wy, wz;             // world angular velocity (derived from L)
    DVec fx, fy, fz, tx, ty, tz; // total force and torque about the centre of mass, last step
    DVec mass;
    DVec inertia_x, inertia_y, inertia_z; // principal moments of this body
    U32Vec tmpl;                          // template index
    U32Vec material;
    U32Vec body_id;
    U32Vec elem_start; // CSR into elems (size n+1)
    U32Vec elems;      // element slots of the components, in template order

    std::size_t size() const { return x.size(); }
    // Keeps clumps keep[c] != 0 in order; returns old -> new slot (kNone for dropped).
    std::vector<std::uint32_t> compact(const std::vector<std::uint8_t>& keep);
    // Clump new_to_old[k] becomes slot k (clumps not listed are dropped); returns old -> new.
    std::vector<std::uint32_t> reorder(const std::vector<std::uint32_t>& new_to_old);
};

enum class WallKind { plane, cylinder, mesh };

struct Wall {
    WallKind kind = WallKind::plane;
    std::string name;
    std::uint32_t material = 0;
    geometry::RigidMotion motion;
    bool moving = false;
    Vec3 torque_reference = Vec3::Zero(); // body frame (t = 0)
    geometry::Plane plane;
    geometry::Cylinder cylinder;
    geometry::TriangleMesh mesh;
    geometry::MeshBins bins;
    double bins_margin = 0.0;
    geometry::MeshBins bins_fast; // for spheres with a FastSkin larger than bins_margin allows
    double bins_fast_margin = 0.0;
    geometry::Aabb body_bounds; // of the geometry in its body frame (mesh/cylinder)
    // Balls (body frame) holding every vertex of the geometry, for the motion bound of the skin
    // test: a rigid motion moves no surface point farther than it moves some vertex, and no point
    // of a ball of radius rho farther than its centre plus 2 sin(theta/2) rho.
    std::vector<Vec3> motion_ball_centre;
    std::vector<double> motion_ball_radius;

    // kinematics at the current step
    geometry::Pose pose;
    Eigen::Matrix3d rot = Eigen::Matrix3d::Identity();
    Vec3 omega = Vec3::Zero();
    Vec3 v_origin = Vec3::Zero();        // velocity of the body point at the world origin
    Vec3 reference_world = Vec3::Zero(); // torque reference point at the current pose
    geometry::Pose pose_at_rebuild;
    double displacement_since_rebuild = 0.0;

    double work_j = 0.0;

    // sprung wall (WallOptions::spring): the slider state and the particle force along d_world
    bool sprung = false;
    WallSpring spring;
    double s = 0.0;       // opening (m)
    double s_dot = 0.0;   // opening rate (m/s)
    double f_along = 0.0; // force of the particles on the wall . d_world, last evaluation
    Vec3 d_world = Vec3::UnitX();

    // rocking wall (WallOptions::rocking, wall_rocking.cpp): angle, rate, the particles' torque
    // about the axis at the last evaluation, the axis and pivot in the world at this step
    bool rocking = false;
    WallRocking rock;
    double psi = 0.0;
    double psi_dot = 0.0;
    double m_about = 0.0;
    Vec3 rock_axis_world = Vec3::UnitX();
    Vec3 pivot_world = Vec3::Zero();

    // Pose of the wall geometry at time t for the current opening s (and rocking angle psi).
    geometry::Pose pose_at(double t) const {
        if (rocking) // never with a world-fixed slide (refused when the wall is added)
            return motion.pose(t) * geometry::Pose{Quat::Identity(), s * spring.direction} *
                   rocking_offset(rock, psi);
        if (!sprung)
            return motion.pose(t);
        geometry::Pose off;
        off.translation = s * spring.direction;
        return spring.direction_in_world ? off * motion.pose(t) : motion.pose(t) * off;
    }
    // Opening direction in the world at time t.
    Vec3 spring_direction_at(double t) const {
        return spring.direction_in_world ? spring.direction
                                         : motion.pose(t).rotate(spring.direction);
    }
    // Velocity of the wall's material point at world point p at time t, opening rate included.
    // A world-fixed slide shifts the moving body by s * direction, so the body point at p is the
    // motion's point at p - s * direction.
    Vec3 velocity_at(double t, const Vec3& p) const {
        if (rocking) {
            const Vec3 a = motion.pose(t).rotate(rock.axis);
            const Vec3 pivot = pose_at(t).apply(rock.pivot_m);
            return motion.velocity_at(t, p) + s_dot * spring_direction_at(t) +
                   psi_dot * a.cross(p - pivot);
        }
        if (!sprung)
            return motion.velocity_at(t, p);
        const Vec3 d = spring_direction_at(t);
        const Vec3 q = spring.direction_in_world ? Vec3(p - s * d) : p;
        return motion.velocity_at(t, q) + s_dot * d;
    }
};

struct WallAccum {
    double f[3] = {0, 0, 0};
    double t[3] = {0, 0, 0};
    double tr[3] = {0, 0, 0};
    double power = 0.0;
    std::int32_t contacts = 0;
};

struct ThreadBuffers {
    static constexpr std::size_t kBlock = 256; // neighbour entries per SIMD block
    std::vector<std::uint32_t> blk_k = std::vector<std::uint32_t>(kBlock);
    DVec blk_out = DVec(9 * kBlock);
    DVec blk_ratio = DVec(kBlock);
    DVec blk_hist = DVec(6 * kBlock);
    DVec fx, fy, fz, tx, ty, tz; // per element, zeroed by the reduction
    DVec pk;                     // per element, largest |contact force|^2 this step
    std::vector<WallAccum> walls;
    std::vector<geometry::SurfaceContact> scratch;
    std::vector<std::uint32_t> scratch_wall;
    std::vector<std::uint32_t> scratch_slot;
    std::uint32_t bad_elem = kNone; // first element with a non-finite state (reduction)
    double max_overlap_ratio = 0.0;
    std::uint32_t max_overlap_elem = kNone;
    std::uint32_t max_overlap_other = kNone; // the other element of that contact, or
    std::uint32_t max_overlap_wall = kNone;  // its wall
    std::int64_t contacts = 0;
    double max_disp2 = 0.0;
    // bodies whose centre entered a removal region at this thread's last reduction (events)
    std::vector<BodyRemoved> removed;
    // an element with more simultaneous wall contacts than slots (wall_forces)
    std::uint32_t slot_overflow_elem = kNone;
    std::uint32_t slot_overflow_count = 0;
    char pad[64];
};

// What a neighbour rebuild carries from its first stage (before the elements are re-sorted) to
// the later ones: the old pair and wall histories keyed by uid, and the searched parts.
struct RebuildScratch {
    struct OldWall {
        std::uint32_t uid;
        std::uint64_t key;
        std::uint32_t patch;
        std::uint32_t src;
    };
    std::vector<std::uint64_t> sorted_keys; // old touching pairs (smaller uid << 32 | larger)
    std::vector<std::uint32_t> old_order;   // sorted position -> row of old_h
    DVec old_h;                             // their histories, oriented from the smaller uid
    std::vector<OldWall> old_walls;         // old wall slots by (uid, key)
    DVec old_wall_h;
    std::vector<std::vector<std::uint32_t>> parts; // neighbours found per part of the rows
    std::vector<std::uint32_t> part_base;          // offset of each part in the joined list
    DVec speed, speed_sorted;                      // FastSkin: the spheres' speeds
    std::chrono::steady_clock::time_point t_neighbour;
};

struct InserterState {
    InserterConfig config;
    InserterStatus status;
    double next_time_s = 0.0;
    RandomStream rng{1, 0};
};

struct RemovalState {
    RemovalRegionConfig config;
    RemovalStatus status;
};

} // namespace sowsim::dem::detail
