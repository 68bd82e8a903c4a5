#include "finger_spoon_mesh.hpp"

#include <algorithm>
#include <cmath>

namespace sowsim::meters::detail {

Vec3 PlateFrame::radial(double angle_rad) const {
    return std::cos(angle_rad) * reference + std::sin(angle_rad) * axis.cross(reference);
}

Vec3 PlateFrame::tangential(double angle_rad) const {
    return -std::sin(angle_rad) * reference + std::cos(angle_rad) * axis.cross(reference);
}

Vec3 PlateFrame::point(double radius_m, double angle_rad, double axial_m) const {
    return origin + radius_m * radial(angle_rad) + axial_m * axis;
}

double PlateFrame::angle_of(const Vec3& p) const {
    const Vec3 d = p - origin;
    return std::atan2(d.dot(axis.cross(reference)), d.dot(reference));
}

double PlateFrame::radius_of(const Vec3& p) const {
    const Vec3 d = p - origin;
    return (d - d.dot(axis) * axis).norm();
}

double PlateFrame::axial_of(const Vec3& p) const {
    return (p - origin).dot(axis);
}

int arc_segments(double span_rad, double max_step_rad) {
    return std::max(1, static_cast<int>(std::ceil(std::abs(span_rad) / max_step_rad - 1e-9)));
}

std::uint32_t MeshAccumulator::add_vertex(const Vec3& p) {
    vertices_.push_back(p);
    return static_cast<std::uint32_t>(vertices_.size() - 1);
}

void MeshAccumulator::add_triangle(std::uint32_t a, std::uint32_t b, std::uint32_t c) {
    triangles_.push_back({a, b, c});
}

void MeshAccumulator::add_quad(const Vec3& a, const Vec3& b, const Vec3& c, const Vec3& d) {
    const std::uint32_t ia = add_vertex(a), ib = add_vertex(b), ic = add_vertex(c),
                        id = add_vertex(d);
    add_triangle(ia, ib, ic);
    add_triangle(ia, ic, id);
}

void MeshAccumulator::add_arc_band(const PlateFrame& f, double radius_m, double angle0_rad,
                                   double angle1_rad, double axial0_m, double axial1_m,
                                   double max_step_rad) {
    const int n = arc_segments(angle1_rad - angle0_rad, max_step_rad);
    for (int i = 0; i < n; ++i) {
        const double t0 = angle0_rad + (angle1_rad - angle0_rad) * i / n;
        const double t1 = angle0_rad + (angle1_rad - angle0_rad) * (i + 1) / n;
        add_quad(f.point(radius_m, t0, axial0_m), f.point(radius_m, t1, axial0_m),
                 f.point(radius_m, t1, axial1_m), f.point(radius_m, t0, axial1_m));
    }
}

void MeshAccumulator::add_cone_band(const PlateFrame& f, double r0_m, double r1_m,
                                    double angle0_rad, double angle1_rad, double axial0_m,
                                    double axial1_m, double max_step_rad) {
    const int n = arc_segments(angle1_rad - angle0_rad, max_step_rad);
    for (int i = 0; i < n; ++i) {
        const double t0 = angle0_rad + (angle1_rad - angle0_rad) * i / n;
        const double t1 = angle0_rad + (angle1_rad - angle0_rad) * (i + 1) / n;
        add_quad(f.point(r0_m, t0, axial0_m), f.point(r0_m, t1, axial0_m),
                 f.point(r1_m, t1, axial1_m), f.point(r1_m, t0, axial1_m));
    }
}

void MeshAccumulator::add_radial_strip(const PlateFrame& f, double angle_rad, double r0_m,
                                       double r1_m, double axial0_m, double axial1_m) {
    add_quad(f.point(r0_m, angle_rad, axial0_m), f.point(r1_m, angle_rad, axial0_m),
             f.point(r1_m, angle_rad, axial1_m), f.point(r0_m, angle_rad, axial1_m));
}

void MeshAccumulator::add_annular_sector(const PlateFrame& f, double r0_m, double r1_m,
                                         double angle0_rad, double angle1_rad, double axial_m,
                                         double max_step_rad) {
    const int n = arc_segments(angle1_rad - angle0_rad, max_step_rad);
    const bool fan = r0_m <= 0.0;
    const std::uint32_t centre = fan ? add_vertex(f.point(0.0, 0.0, axial_m)) : 0;
    for (int i = 0; i < n; ++i) {
        const double t0 = angle0_rad + (angle1_rad - angle0_rad) * i / n;
        const double t1 = angle0_rad + (angle1_rad - angle0_rad) * (i + 1) / n;
        if (fan) {
            const std::uint32_t b = add_vertex(f.point(r1_m, t0, axial_m));
            const std::uint32_t c = add_vertex(f.point(r1_m, t1, axial_m));
            add_triangle(centre, b, c);
        } else {
            add_quad(f.point(r0_m, t0, axial_m), f.point(r1_m, t0, axial_m),
                     f.point(r1_m, t1, axial_m), f.point(r0_m, t1, axial_m));
        }
    }
}

void MeshAccumulator::add_extruded_polyline(const PlateFrame& f, const std::vector<Vec3>& points,
                                            double axial0_m, double axial1_m) {
    for (std::size_t i = 0; i + 1 < points.size(); ++i)
        add_quad(points[i] + axial0_m * f.axis, points[i + 1] + axial0_m * f.axis,
                 points[i + 1] + axial1_m * f.axis, points[i] + axial1_m * f.axis);
}

Result<geometry::TriangleMesh> MeshAccumulator::build(const std::string& what) const {
    auto mesh = geometry::TriangleMesh::build(vertices_, triangles_);
    if (!mesh.ok())
        return Error{ErrorCode::internal, "cannot mesh the " + what + ": " + mesh.error().message,
                     mesh.error().fields};
    return mesh;
}

Result<void> add_stationary_part(MeterGeometry& out, std::string name,
                                 Result<geometry::TriangleMesh> mesh, std::string material) {
    if (!mesh.ok())
        return mesh.take_error();
    out.parts.push_back({std::move(name),
                         PartRole::stationary,
                         std::move(mesh.value()),
                         {},
                         std::move(material),
                         std::nullopt});
    return {};
}

} // namespace sowsim::meters::detail
