// Internal: the cell wheel as one closed triangle mesh (rim with its cells, guide slots and
// convex hulls, and the two side faces), from a checked CellWheelLayout.
//
// The rim is a structured grid in (angle, y): around the rim each cell owns one pitch split
// into three columns (rim before the cell, the column holding the cell and its hull, rim after),
// each divided so no facet spans more than 4 deg (the mesh's 5 deg flat-edge angle then treats
// the rim as smooth); across the axle each row has bands (rim, hull, rim, cell, rim, hull, rim).
// The block where a cell or a hull sits is cut out and its hole stitched to the block's
// boundary; the pocket (walls, floor, slot ramp and the step between them) or the cap closes
// it. Facet normals point out of the solid (into the pockets), so the mesh encloses the wheel.
#pragma once

#include "cell_wheel_layout.hpp"

#include "sowsim/common/result.hpp"
#include "sowsim/geometry/triangle_mesh.hpp"

#include <cstddef>

namespace sowsim::meters::detail {

struct WheelMeshStats {
    std::size_t rim_triangles = 0;    // rim grid and the stitched annuli around holes
    std::size_t pocket_triangles = 0; // one pocket (walls, floor, slot)
    std::size_t hull_triangles = 0;   // one cap
    std::size_t side_triangles = 0;   // both side faces
    int rim_segments = 0;             // facets around the rim
    int ellipse_segments = 0;         // cell outline
    int hull_segments = 0;            // cap base
};

Result<geometry::TriangleMesh> build_wheel_mesh(const CellWheelLayout& layout,
                                                WheelMeshStats* stats = nullptr);

} // namespace sowsim::meters::detail
