// Mesh pieces of plates that turn about a horizontal axis (the finger-spoon plate and the
// pickup-finger disc share them): points given in the plate's cylinder coordinates (radius,
// angle, axial offset), arc bands, radial strips, annular sectors, flat quads. Everything is
// accumulated into one vertex/triangle list and built once, so a part is one TriangleMesh.
#pragma once

#include "sowsim/common/result.hpp"
#include "sowsim/geometry/triangle_mesh.hpp"
#include "sowsim/meters/meter_geometry.hpp"

#include <string>
#include <vector>

namespace sowsim::meters::detail {

using Vec3 = geometry::Vec3;

// Right-handed cylinder frame about `axis` through `origin`: angle 0 points along `reference`
// (perpendicular to axis), positive angles turn towards axis x reference.
struct PlateFrame {
    Vec3 origin = Vec3::Zero();
    Vec3 axis = Vec3::UnitY();
    Vec3 reference = -Vec3::UnitZ();

    Vec3 radial(double angle_rad) const;     // unit, in the plate plane
    Vec3 tangential(double angle_rad) const; // d radial / d angle
    Vec3 point(double radius_m, double angle_rad, double axial_m) const;
    double angle_of(const Vec3& p) const; // in (-pi, pi]
    double radius_of(const Vec3& p) const;
    double axial_of(const Vec3& p) const;
};

// Segments for an arc of `span_rad` with at most `max_step_rad` each (at least one).
int arc_segments(double span_rad, double max_step_rad);

class MeshAccumulator {
public:
    std::uint32_t add_vertex(const Vec3& p);
    void add_triangle(std::uint32_t a, std::uint32_t b, std::uint32_t c);
    // Quad a-b-c-d in order, split along a-c.
    void add_quad(const Vec3& a, const Vec3& b, const Vec3& c, const Vec3& d);
    // Cylindrical band at radius r over [angle0, angle1], axial [axial0, axial1].
    void add_arc_band(const PlateFrame& f, double radius_m, double angle0_rad, double angle1_rad,
                      double axial0_m, double axial1_m, double max_step_rad);
    // Conical band over [angle0, angle1]: radius r0 at axial a0 to r1 at axial a1.
    void add_cone_band(const PlateFrame& f, double r0_m, double r1_m, double angle0_rad,
                       double angle1_rad, double axial0_m, double axial1_m, double max_step_rad);
    // Flat strip in the radial-axial plane at `angle`: radius [r0, r1], axial [a0, a1].
    void add_radial_strip(const PlateFrame& f, double angle_rad, double r0_m, double r1_m,
                          double axial0_m, double axial1_m);
    // Annular sector in the plane axial = `axial_m`; r0 = 0 gives a fan at the centre.
    void add_annular_sector(const PlateFrame& f, double r0_m, double r1_m, double angle0_rad,
                            double angle1_rad, double axial_m, double max_step_rad);
    // Open polyline (points in the plate plane at axial 0) extruded along the axis by height.
    void add_extruded_polyline(const PlateFrame& f, const std::vector<Vec3>& points,
                               double axial0_m, double axial1_m);

    bool empty() const { return triangles_.empty(); }
    std::size_t triangle_count() const { return triangles_.size(); }
    // Builds the part's mesh; a failure names the part (`what`).
    Result<geometry::TriangleMesh> build(const std::string& what) const;

private:
    std::vector<Vec3> vertices_;
    std::vector<geometry::Triangle> triangles_;
};

// Appends a built mesh to `out` as a stationary part (housing, cover, guard, chamber, brush);
// a failed build passes its error through.
Result<void> add_stationary_part(MeterGeometry& out, std::string name,
                                 Result<geometry::TriangleMesh> mesh, std::string material);

} // namespace sowsim::meters::detail
