// Device dispatch of the geometry builders and the STL export of a built meter.
#include "sowsim/meters/meter_geometry.hpp"

#include "sowsim/geometry/stl.hpp"
#include "sowsim/scene/job.hpp"

#include <cmath>

namespace sowsim::meters {

const char* to_string(PartRole role) {
    switch (role) {
    case PartRole::rotor:
        return "rotor";
    case PartRole::stationary:
        return "stationary";
    case PartRole::driven:
        return "driven";
    case PartRole::sprung:
        return "sprung";
    }
    return "stationary";
}

Result<MeterGeometry> build_geometry(const scene::Scene& scene, const GeometryOptions& options) {
    switch (scene.device) {
#define SOWSIM_METERS_GEOMETRY_DISPATCH(id, name, kind)                                            \
    case scene::Device::id:                                                                        \
        return build_##id##_geometry(scene, options);
        SOWSIM_DEVICES(SOWSIM_METERS_GEOMETRY_DISPATCH)
#undef SOWSIM_METERS_GEOMETRY_DISPATCH
    }
    return Error{ErrorCode::unsupported, "no geometry builder for this device", {}};
}

std::vector<PartStl> export_stl(const MeterGeometry& geometry, double t_s) {
    std::vector<PartStl> out;
    out.reserve(geometry.parts.size());
    for (const MeterPart& part : geometry.parts) {
        const geometry::TriangleMesh placed =
            part.motion.is_stationary() ? part.mesh : part.mesh.transformed(part.motion.pose(t_s));
        out.push_back({part.name, geometry::write_stl_binary(placed, "sowsim part " + part.name)});
    }
    return out;
}

bool pocket_contains(const Pocket& pocket, const geometry::Pose& pose, double holder_opening_m,
                     const Vec3& seed_m) {
    const Vec3 centre = pose.apply(pocket.centre_m);
    const Vec3 d = seed_m - centre;
    if (d.squaredNorm() > pocket.capture_radius_m * pocket.capture_radius_m ||
        !(d.z() < pocket.max_height_m))
        return false;
    if (!pocket.hold)
        return true;
    const PocketHold& h = *pocket.hold;
    const double n = d.dot(pose.rotate(h.normal));
    return std::fabs(d.dot(pose.rotate(h.across))) <= h.half_across_m &&
           std::fabs(d.dot(pose.rotate(h.along))) <= h.half_along_m && n > h.normal_from_m &&
           n < h.normal_to_m + holder_opening_m;
}

} // namespace sowsim::meters
