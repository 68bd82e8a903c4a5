// The maximal scene's fall stage: the belt plane, the landing slab over the fall column, the full
// box, and the closed-form last millimetres to the first touch (see dem_fall.hpp).
#include "sowsim/meters/dem_fall.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>

namespace sowsim::meters {
namespace {

std::string mm(double m) {
    std::ostringstream o;
    o.precision(4);
    o << 1e3 * m;
    return o.str();
}

void grow(dem::Box& box, const Vec3& p) {
    box.min = box.min.cwiseMin(p);
    box.max = box.max.cwiseMax(p);
}

} // namespace

Result<FallStage> plan_fall_stage(const MeterGeometry& geometry, double drop_height_m,
                                  double largest_radius_m, const std::string& drop_height_path) {
    constexpr double g = 9.81;
    FallStage f;
    const dem::Box& outlet = geometry.outlet;
    const double r = largest_radius_m;
    f.belt_z_m = geometry.drop_point_m.z() - drop_height_m;
    if (!(f.belt_z_m + 2.0 * r < outlet.max.z()))
        return Error::at(ErrorCode::invalid_value, drop_height_path,
                         "the maximal scene's belt plane " + mm(drop_height_m) +
                             " mm below the drop point lies within two seed radii (" + mm(2.0 * r) +
                             " mm) of the outlet's top: the DEM fall needs "
                             "the belt below the outlet");
    // A belt through a part would hold seeds on a surface the bench does not have.
    for (const MeterPart& p : geometry.parts)
        for (const Vec3& v : p.mesh.vertices())
            if (v.z() < f.belt_z_m + r)
                return Error::at(ErrorCode::invalid_value, drop_height_path,
                                 "the maximal scene's belt plane " + mm(drop_height_m) +
                                     " mm below the drop point cuts part " + p.name +
                                     " (which reaches " + mm(geometry.drop_point_m.z() - v.z()) +
                                     " mm below the drop point)");
    f.fall_time_s = std::sqrt(2.0 * (outlet.max.z() - f.belt_z_m) / g);
    // Sideways a released seed moves at about its pocket's speed (the release speed factor of
    // the analytic stage is 1): the column allows twice the fastest pocket plus 1 m/s for a seed
    // thrown off a part. One that drifts farther leaves the column and is removed, counted.
    double pocket_speed = 0.0;
    const Vec3& axis = geometry.rotor.dir;
    for (const Pocket& pk : geometry.pockets) {
        const Vec3 d = pk.centre_m - geometry.rotor.point_m;
        pocket_speed = std::max(pocket_speed, std::fabs(geometry.rotor.omega_rad_s) *
                                                  (d - d.dot(axis) * axis).norm());
    }
    f.drift_speed_bound_m_s = 2.0 * pocket_speed + 1.0;
    const double drift = f.drift_speed_bound_m_s * f.fall_time_s + r;
    const Vec3 side(drift, drift, 0.0);
    f.landing_region.min = Vec3(outlet.min.x(), outlet.min.y(), f.belt_z_m - r) - side;
    f.landing_region.max = Vec3(outlet.max.x(), outlet.max.y(), f.belt_z_m + r) + side;

    f.full_box = geometry.domain;
    for (const MeterPart& p : geometry.parts)
        for (const Vec3& v : p.mesh.vertices()) {
            grow(f.full_box, v - Vec3::Constant(r));
            grow(f.full_box, v + Vec3::Constant(r));
        }
    grow(f.full_box, f.landing_region.min - Vec3(0.0, 0.0, r));
    grow(f.full_box, f.landing_region.max);

    std::ostringstream o;
    o.precision(4);
    o << "DEM from the outlet to the belt plane at z = " << f.belt_z_m << " m ("
      << mm(drop_height_m)
      << " mm below the drop point, moving at the planter speed; a seed sticks at its first "
         "touch): past the outlet walls the builder makes, seed-seed contacts in flight "
         "included; landed when its centre comes within "
      << mm(r) << " mm of the belt (the largest seed's radius), the last millimetres to the touch "
      << "in closed form under gravity; fall column " << mm(2.0 * drift) << " mm wider than the "
      << "outlet (" << f.drift_speed_bound_m_s << " m/s sideways over the " << f.fall_time_s
      << " s fall): a seed leaving it is removed. The time step's impact speed is the fall's "
         "onto the lowest part over the column (impact_speed_m_s): the belt is met in closed "
         "form, never in a DEM contact. No seed tube: devices.md publishes none.";
    f.description = o.str();
    return f;
}

BeltTouch touch_belt(double time_s, const Vec3& position_m, const Vec3& velocity_m_s,
                     double contact_radius_m, double belt_z_m, double gravity_m_s2) {
    BeltTouch t{time_s, position_m, velocity_m_s};
    const double d = position_m.z() - (belt_z_m + contact_radius_m);
    const double vz = velocity_m_s.z();
    const double disc = vz * vz + 2.0 * gravity_m_s2 * d;
    if (disc < 0.0)
        return t;
    // tau = (v_z + sqrt(v_z^2 + 2 g d)) / g, written without the cancellation of a falling seed.
    const double den = std::sqrt(disc) - vz;
    if (!(den > 0.0))
        return t;
    const double tau = 2.0 * d / den;
    t.time_s = time_s + tau;
    t.position_m = position_m + tau * Vec3(velocity_m_s.x(), velocity_m_s.y(), 0.0);
    t.position_m.z() = belt_z_m + contact_radius_m;
    t.velocity_m_s.z() = vz - gravity_m_s2 * tau;
    return t;
}

} // namespace sowsim::meters
