#include "mesh_building.hpp"

#include <algorithm>
#include <cmath>

namespace sowsim::meters::detail {

std::uint32_t MeshBuilder::vertex(const Vec3& p) {
    vertices_.push_back(p);
    return static_cast<std::uint32_t>(vertices_.size() - 1);
}

void MeshBuilder::triangle(std::uint32_t a, std::uint32_t b, std::uint32_t c) {
    if (a == b || b == c || a == c)
        return;
    triangles_.push_back({a, b, c});
}

void MeshBuilder::quad(std::uint32_t a, std::uint32_t b, std::uint32_t c, std::uint32_t d) {
    triangle(a, b, c);
    triangle(a, c, d);
}

void MeshBuilder::triangle_facing(std::uint32_t a, std::uint32_t b, std::uint32_t c,
                                  const Vec3& facing) {
    const Vec3 n = (vertices_[b] - vertices_[a]).cross(vertices_[c] - vertices_[a]);
    if (n.dot(facing) >= 0.0)
        triangle(a, b, c);
    else
        triangle(a, c, b);
}

void MeshBuilder::rectangle(const Vec3& origin, const Vec3& eu, const Vec3& ev, int nu, int nv) {
    std::vector<std::uint32_t> ids;
    ids.reserve(static_cast<std::size_t>((nu + 1) * (nv + 1)));
    for (int j = 0; j <= nv; ++j)
        for (int i = 0; i <= nu; ++i)
            ids.push_back(vertex(origin + eu * (double(i) / nu) + ev * (double(j) / nv)));
    auto at = [&](int i, int j) { return ids[static_cast<std::size_t>(j * (nu + 1) + i)]; };
    for (int j = 0; j < nv; ++j)
        for (int i = 0; i < nu; ++i)
            quad(at(i, j), at(i + 1, j), at(i + 1, j + 1), at(i, j + 1));
}

Result<geometry::TriangleMesh> MeshBuilder::build(const std::string& what,
                                                  const geometry::MeshBuildOptions& options) const {
    auto mesh = geometry::TriangleMesh::build(vertices_, triangles_, options);
    if (!mesh)
        return Error{ErrorCode::internal,
                     "the " + what + " mesh could not be built: " + mesh.error().message,
                     {}};
    return mesh;
}

double signed_area2(const Vec2& a, const Vec2& b, const Vec2& c) {
    return (b.u - a.u) * (c.v - a.v) - (b.v - a.v) * (c.u - a.u);
}

namespace {

double polygon_area2(const std::vector<Vec2>& p) {
    double s = 0.0;
    for (std::size_t k = 0; k < p.size(); ++k) {
        const Vec2& a = p[k];
        const Vec2& b = p[(k + 1) % p.size()];
        s += a.u * b.v - a.v * b.u;
    }
    return s;
}

double dist2(const Vec2& a, const Vec2& b) {
    return (a.u - b.u) * (a.u - b.u) + (a.v - b.v) * (a.v - b.v);
}

} // namespace

Result<void> stitch_loops(MeshBuilder& mesh, const std::vector<std::uint32_t>& outer_ids,
                          const std::vector<Vec2>& outer,
                          const std::vector<std::uint32_t>& inner_ids,
                          const std::vector<Vec2>& inner, const std::string& what) {
    const std::size_t no = outer.size(), ni = inner.size();
    if (no < 3 || ni < 3 || outer_ids.size() != no || inner_ids.size() != ni)
        return Error{ErrorCode::internal, what + ": stitch loops need 3 or more vertices each", {}};
    const double region_area2 = polygon_area2(outer) - polygon_area2(inner);
    if (!(region_area2 > 0.0) || polygon_area2(inner) <= 0.0)
        return Error{
            ErrorCode::internal, what + ": stitch loops are not counter-clockwise nested", {}};
    // The zipper paths from a start spoke (outer 0, inner j0) form a grid: step (i, j) -> (i+1, j)
    // adds triangle (o_i, o_i+1, h_j), (i, j) -> (i, j+1) adds (o_i, h_j+1, h_j). Take the path
    // whose worst triangle (area / longest edge^2) is best, trying start spokes nearest first.
    double scale2 = 0.0;
    for (const Vec2& p : outer)
        scale2 = std::max(scale2, dist2(p, outer[0]));
    const double min_area2 = 1e-10 * scale2;
    auto quality = [&](const Vec2& a, const Vec2& b, const Vec2& c) {
        const double a2 = signed_area2(a, b, c);
        if (!(a2 > min_area2))
            return -1.0;
        return a2 / std::max({dist2(a, b), dist2(b, c), dist2(a, c)});
    };
    std::vector<std::size_t> starts(ni);
    for (std::size_t j = 0; j < ni; ++j)
        starts[j] = j;
    std::stable_sort(starts.begin(), starts.end(), [&](std::size_t a, std::size_t b) {
        return dist2(outer[0], inner[a]) < dist2(outer[0], inner[b]);
    });
    const std::size_t W = ni + 1;
    std::vector<double> best((no + 1) * W);
    std::vector<char> from((no + 1) * W); // 1: came along the outer loop, 2: along the inner
    for (const std::size_t j0 : starts) {
        auto o = [&](std::size_t i) { return outer[i % no]; };
        auto h = [&](std::size_t j) { return inner[(j0 + j) % ni]; };
        std::fill(best.begin(), best.end(), -1.0);
        best[0] = 1.0;
        for (std::size_t i = 0; i <= no; ++i) {
            for (std::size_t j = 0; j <= ni; ++j) {
                const double b = best[i * W + j];
                if (b < 0.0)
                    continue;
                if (i < no) {
                    const double q = std::min(b, quality(o(i), o(i + 1), h(j)));
                    if (q > best[(i + 1) * W + j]) {
                        best[(i + 1) * W + j] = q;
                        from[(i + 1) * W + j] = 1;
                    }
                }
                if (j < ni) {
                    const double q = std::min(b, quality(o(i), h(j + 1), h(j)));
                    if (q > best[i * W + j + 1]) {
                        best[i * W + j + 1] = q;
                        from[i * W + j + 1] = 2;
                    }
                }
            }
        }
        if (!(best[no * W + ni] > 0.0))
            continue;
        std::vector<char> steps;
        for (std::size_t i = no, j = ni; i > 0 || j > 0;) {
            const char s = from[i * W + j];
            steps.push_back(s);
            (s == 1 ? i : j) -= 1;
        }
        double sum_area2 = 0.0;
        std::vector<geometry::Triangle> tris;
        std::size_t i = 0, j = 0;
        for (auto it = steps.rbegin(); it != steps.rend(); ++it) {
            const std::uint32_t oi = outer_ids[i % no], hj = inner_ids[(j0 + j) % ni];
            if (*it == 1) {
                sum_area2 += signed_area2(o(i), o(i + 1), h(j));
                tris.push_back({oi, outer_ids[(i + 1) % no], hj});
                ++i;
            } else {
                sum_area2 += signed_area2(o(i), h(j + 1), h(j));
                tris.push_back({oi, inner_ids[(j0 + j + 1) % ni], hj});
                ++j;
            }
        }
        // Every triangle is counter-clockwise; they tile the annulus without overlap exactly when
        // their areas add up to its area.
        if (std::abs(sum_area2 - region_area2) > 1e-9 * std::abs(region_area2))
            continue; // a start spoke across the annulus: the triangles overlap
        for (const geometry::Triangle& t : tris)
            mesh.triangle(t[0], t[1], t[2]);
        return {};
    }
    return Error{ErrorCode::internal,
                 what + ": no valid triangulation between the loops (not star-shaped)",
                 {}};
}

} // namespace sowsim::meters::detail
