// Internal: generic helpers for meshes generated in code (any device builder may use them).
//
// MeshBuilder collects vertices by explicit id and triangles by id triple; a triangle whose ids
// repeat (a collapsed quad corner) is skipped, so surfaces of varying height can be emitted as
// quad strips without special cases. stitch_loops() closes the annulus between two closed loops
// given in a 2D parameter plane (an outer rectangle of a structured grid and the outline of a
// hole in it), the usual way a hole is cut into a structured surface without a general
// constrained triangulation.
#pragma once

#include "sowsim/common/result.hpp"
#include "sowsim/geometry/triangle_mesh.hpp"

#include <cstdint>
#include <string>
#include <vector>

namespace sowsim::meters::detail {

using Vec3 = geometry::Vec3;

struct Vec2 {
    double u = 0.0;
    double v = 0.0;
};

class MeshBuilder {
public:
    std::uint32_t vertex(const Vec3& p);
    // Skips the triangle when two ids are equal (collapsed corner).
    void triangle(std::uint32_t a, std::uint32_t b, std::uint32_t c);
    // Quad a-b-c-d split along a-c (corners may repeat: a collapsed side gives one triangle).
    void quad(std::uint32_t a, std::uint32_t b, std::uint32_t c, std::uint32_t d);
    // Triangle wound so that its normal has a positive component along `facing`.
    void triangle_facing(std::uint32_t a, std::uint32_t b, std::uint32_t c, const Vec3& facing);
    // Flat parallelogram origin + s * eu + t * ev (s, t in [0, 1]) in nu x nv quads, normals along
    // eu x ev.
    void rectangle(const Vec3& origin, const Vec3& eu, const Vec3& ev, int nu, int nv);

    std::size_t vertex_count() const { return vertices_.size(); }
    std::size_t triangle_count() const { return triangles_.size(); }
    const Vec3& position(std::uint32_t id) const { return vertices_[id]; }

    // TriangleMesh::build (coincident vertices merged, degenerate triangles refused, the message
    // naming `what`).
    Result<geometry::TriangleMesh> build(const std::string& what,
                                         const geometry::MeshBuildOptions& options = {}) const;

private:
    std::vector<Vec3> vertices_;
    std::vector<geometry::Triangle> triangles_;
};

// Triangulates the region between two closed loops of a 2D parameter plane, both given
// counter-clockwise, the inner inside the outer (meant for a convex hole in a rectangle): a
// zipper that advances along whichever loop gives the shorter new spoke. The triangles are
// counter-clockwise in the plane (ids as given). Error{internal} naming `what` when no valid
// triangle exists at some step or the triangles do not tile the annulus exactly (their areas
// must add up to its area), so a bad loop never yields a folded mesh.
Result<void> stitch_loops(MeshBuilder& mesh, const std::vector<std::uint32_t>& outer_ids,
                          const std::vector<Vec2>& outer,
                          const std::vector<std::uint32_t>& inner_ids,
                          const std::vector<Vec2>& inner, const std::string& what);

// Twice the signed area of the 2D triangle (positive counter-clockwise).
double signed_area2(const Vec2& a, const Vec2& b, const Vec2& c);

} // namespace sowsim::meters::detail
