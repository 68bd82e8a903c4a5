// Shapes the every_part builders share: cylinders and rings about a rotor axis, extents of a
// part along and round it, and the left_out bookkeeping (every_part.hpp).
#include "every_part.hpp"
#include "mesh_building.hpp"

#include "sowsim/geometry/mesh_generators.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

namespace sowsim::meters::detail {
namespace {

// A unit vector perpendicular to `dir`.
Vec3 perpendicular(const Vec3& dir) {
    const Vec3 t = std::abs(dir.x()) < 0.9 ? Vec3::UnitX() : Vec3::UnitY();
    return dir.cross(t).normalized();
}

} // namespace

double axial_of(const RotorAxis& axis, const Vec3& p) {
    return (p - axis.point_m).dot(axis.dir);
}

double radial_extent(const RotorAxis& axis, const MeterPart& part) {
    double r = 0.0;
    for (const Vec3& v : part.mesh.vertices()) {
        const Vec3 d = v - axis.point_m;
        r = std::max(r, (d - d.dot(axis.dir) * axis.dir).norm());
    }
    return r;
}

std::pair<double, double> axial_extent(const RotorAxis& axis, const MeterPart& part) {
    double lo = 1e30, hi = -1e30;
    for (const Vec3& v : part.mesh.vertices()) {
        lo = std::min(lo, axial_of(axis, v));
        hi = std::max(hi, axial_of(axis, v));
    }
    return {lo, hi};
}

double back_of_rotor(const MeterGeometry& g) {
    // The pockets may lie within the rotor's own extent (spoons standing out of the plate), so
    // the back is told by the other parts: the side where the rotor bounds the whole meter.
    const MeterPart& rotor = g.parts[static_cast<std::size_t>(g.rotor_part)];
    const auto [lo, hi] = axial_extent(g.rotor, rotor);
    double others_lo = 1e30, others_hi = -1e30;
    for (std::size_t i = 0; i < g.parts.size(); ++i) {
        if (static_cast<int>(i) == g.rotor_part)
            continue;
        const auto [a, b] = axial_extent(g.rotor, g.parts[i]);
        others_lo = std::min(others_lo, a);
        others_hi = std::max(others_hi, b);
    }
    const bool bounds_lo = lo <= others_lo + 1e-9, bounds_hi = hi >= others_hi - 1e-9;
    if (bounds_lo == bounds_hi)
        return 0.0;
    return bounds_lo ? -1.0 : 1.0;
}

const MeterPart* find_part(const MeterGeometry& g, const std::string& name) {
    for (const MeterPart& p : g.parts)
        if (p.name == name)
            return &p;
    return nullptr;
}

Result<geometry::TriangleMesh> closed_cylinder(const Vec3& point, const Vec3& dir, double radius_m,
                                               double s0, double s1, int segments,
                                               const std::string& what) {
    geometry::CylinderMeshSpec spec;
    spec.base_center = point + s0 * dir;
    spec.axis_dir = dir;
    spec.radius_m = radius_m;
    spec.length_m = s1 - s0;
    spec.segments = segments;
    auto mesh = geometry::make_cylinder_mesh(spec);
    if (!mesh)
        return Error{ErrorCode::internal, what + ": " + mesh.error().message, {}};
    return mesh;
}

Result<geometry::TriangleMesh> axial_band(const RotorAxis& axis, double radius_m, double s0,
                                          double s1, int segments, const std::string& what) {
    MeshBuilder m;
    const Vec3 e1 = perpendicular(axis.dir), e2 = axis.dir.cross(e1);
    std::vector<std::uint32_t> lo, hi;
    for (int k = 0; k < segments; ++k) {
        const double a = 2.0 * std::numbers::pi * k / segments;
        const Vec3 r = radius_m * (std::cos(a) * e1 + std::sin(a) * e2);
        lo.push_back(m.vertex(axis.point_m + s0 * axis.dir + r));
        hi.push_back(m.vertex(axis.point_m + s1 * axis.dir + r));
    }
    for (int k = 0; k < segments; ++k) {
        const int j = (k + 1) % segments;
        m.quad(lo[k], lo[j], hi[j], hi[k]);
    }
    return m.build(what);
}

Result<geometry::TriangleMesh> axial_annulus(const RotorAxis& axis, double r_in, double r_out,
                                             double s, int segments, const std::string& what) {
    if (!(r_in > 0.0 && r_out > r_in))
        return Error{ErrorCode::internal, what + ": the ring needs 0 < r_in < r_out", {}};
    MeshBuilder m;
    const Vec3 e1 = perpendicular(axis.dir), e2 = axis.dir.cross(e1);
    std::vector<std::uint32_t> in, out;
    for (int k = 0; k < segments; ++k) {
        const double a = 2.0 * std::numbers::pi * k / segments;
        const Vec3 u = std::cos(a) * e1 + std::sin(a) * e2;
        in.push_back(m.vertex(axis.point_m + s * axis.dir + r_in * u));
        out.push_back(m.vertex(axis.point_m + s * axis.dir + r_out * u));
    }
    for (int k = 0; k < segments; ++k) {
        const int j = (k + 1) % segments;
        m.quad(in[k], out[k], out[j], in[j]);
    }
    return m.build(what);
}

Result<void> replace_left_out(MeterGeometry& g, const std::string& prefix, const std::string& now) {
    for (auto it = g.left_out.begin(); it != g.left_out.end(); ++it) {
        if (it->rfind(prefix, 0) != 0)
            continue;
        if (now.empty())
            g.left_out.erase(it);
        else
            *it = now;
        return {};
    }
    return Error{ErrorCode::internal,
                 "every_part: the builder no longer lists '" + prefix + "' as left out",
                 {}};
}

} // namespace sowsim::meters::detail
