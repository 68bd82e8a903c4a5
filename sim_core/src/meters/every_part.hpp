// Internal: the parts a device's minimal scene leaves out because no seed reaches them (shafts,
// the cam groove's housing, the brush's cleaning plate), built for the maximal scene
// (GeometryOptions::every_part) so that the minimal-against-maximal bench measures what leaving
// them out saves. Each device's builder calls its function last, on its finished geometry; the
// parts are appended (no existing part, pocket or index changes), their unpublished sizes are
// reported in `dimensions` (every_part_*), and `left_out` stops naming what is now built.
#pragma once

#include "sowsim/common/result.hpp"
#include "sowsim/meters/meter_geometry.hpp"

#include <string>

namespace sowsim::scene {
struct Scene;
}

namespace sowsim::meters::detail {

struct CellWheelLayout;

Result<void> add_cell_wheel_every_part(const CellWheelLayout& layout, MeterGeometry& out);
Result<void> add_finger_spoon_every_part(const scene::Scene& scene, MeterGeometry& out);
Result<void> add_pickup_finger_every_part(MeterGeometry& out);

// --- shapes shared by the three (every_part_shapes.cpp) -------------------------------------

// Axial coordinate of p along the rotor axis (from its point).
double axial_of(const RotorAxis& axis, const Vec3& p);
// Largest distance of a vertex of `part` from the rotor axis.
double radial_extent(const RotorAxis& axis, const MeterPart& part);
// Axial extent [lo, hi] of a part's vertices along the rotor axis.
std::pair<double, double> axial_extent(const RotorAxis& axis, const MeterPart& part);
// +1 or -1: the direction along the rotor axis in which the rotor bounds every other part (the
// back of a plate meter, away from its seeds, where its drive and cam sit); 0 when it bounds the
// meter on neither side or on both.
double back_of_rotor(const MeterGeometry& g);
// The part named `name`, or nullptr.
const MeterPart* find_part(const MeterGeometry& g, const std::string& name);

// A closed cylinder about the line point + s dir, s in [s0, s1].
Result<geometry::TriangleMesh> closed_cylinder(const Vec3& point, const Vec3& dir, double radius_m,
                                               double s0, double s1, int segments,
                                               const std::string& what);
// An open cylindrical band (no caps) about the rotor axis, axial s0..s1.
Result<geometry::TriangleMesh> axial_band(const RotorAxis& axis, double radius_m, double s0,
                                          double s1, int segments, const std::string& what);
// A flat annulus r_in..r_out normal to the rotor axis at axial s.
Result<geometry::TriangleMesh> axial_annulus(const RotorAxis& axis, double r_in, double r_out,
                                             double s, int segments, const std::string& what);

// Replaces the left_out entry starting with `prefix` by `now` (erased when `now` is empty);
// internal error when there is none, so a reworded builder list cannot leave a stale entry.
Result<void> replace_left_out(MeterGeometry& g, const std::string& prefix, const std::string& now);

} // namespace sowsim::meters::detail
