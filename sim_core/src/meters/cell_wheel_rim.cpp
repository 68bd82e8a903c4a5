#include "cell_wheel_rim.hpp"

#include "mesh_building.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <string>
#include <vector>

namespace sowsim::meters::detail {
namespace {

constexpr double pi = std::numbers::pi;
constexpr double max_facet_rad = 4.0 * pi / 180.0;
// A multiple of 4: the quadrant points are exact samples. The polygon is inscribed in the ellipse,
// cos(pi / n) of it at its chords' middles: at 16 the 1.9 % kept the study's largest seed (its
// kidney's shoulders fill 0.99 of the 7.2 x 6.2 mm ellipse) out of its cell; at 32, 0.5 %.
constexpr int ellipse_segments = 32;
constexpr int hull_segments = 12;
constexpr double y_band_step_m = 5e-3; // subdivision across the axle of the cell and hull bands

int parts_for(double length, double step) {
    return std::max(1, static_cast<int>(std::ceil(length / step - 1e-9)));
}

enum class Band { plain, cell, hull_plus, hull_minus };

struct Hole {
    std::vector<std::uint32_t> ids;
    std::vector<Vec2> uv; // (u, y - row centre)
};

// Maps rim coordinates of one cell (u along the rim from the cell centre, y from the row
// centre, w height above the rim) to the world.
struct CellFrame {
    double radius = 0.0;
    double phi = 0.0;
    double y_row = 0.0;
    Vec3 operator()(double u, double y, double w) const {
        const double a = phi + u / radius;
        const double r = radius + w;
        return {r * std::sin(a), y_row + y, r * std::cos(a)};
    }
};

// Ellipse samples (u, y) of the cell outline, alpha = 2 pi j / n from the leading point.
std::vector<Vec2> ellipse_samples(double half_u, double half_y) {
    std::vector<Vec2> e(ellipse_segments);
    for (int j = 0; j < ellipse_segments; ++j) {
        const double a = 2.0 * pi * j / ellipse_segments;
        double c = std::cos(a), s = std::sin(a);
        if (j % (ellipse_segments / 4) == 0) { // exact at the quadrant points
            const int q = j / (ellipse_segments / 4);
            c = q == 0 ? 1.0 : q == 2 ? -1.0 : 0.0;
            s = q == 1 ? 1.0 : q == 3 ? -1.0 : 0.0;
        }
        e[static_cast<std::size_t>(j)] = {half_u * c, half_y * s};
    }
    return e;
}

// The pocket of one cell: returns its rim outline (counter-clockwise seen from outside).
Hole build_pocket(MeshBuilder& m, const CellWheelLayout& L, const CellFrame& f) {
    const int n = ellipse_segments, q = n / 4;
    const double C = L.cell_depth_m;   // the slot's plane runs through this depth at the centre
    const double Cf = L.floor_depth_m; // the storage floor, at or below it
    const bool lowered = Cf > C + 1e-9;
    const std::vector<Vec2> e = ellipse_samples(0.5 * L.cell_width_m, 0.5 * L.cell_length_m);
    auto at = [&](int j) { return e[static_cast<std::size_t>(((j % n) + n) % n)]; };

    std::vector<std::uint32_t> floor(n), rim(n);
    for (int j = 0; j < n; ++j) {
        floor[j] = m.vertex(f(at(j).u, at(j).v, -Cf));
    }
    const std::uint32_t centre = m.vertex(f(0.0, 0.0, -Cf));
    for (int j = 0; j < n; ++j)
        m.triangle(centre, floor[j], floor[(j + 1) % n]);

    Hole hole;
    auto wall = [&](std::uint32_t top0, std::uint32_t top1, std::uint32_t bot1,
                    std::uint32_t bot0) { m.quad(top0, top1, bot1, bot0); };

    if (!L.has_slot) {
        for (int j = 0; j < n; ++j)
            rim[j] = m.vertex(f(at(j).u, at(j).v, 0.0));
        for (int j = 0; j < n; ++j) {
            const int k = (j + 1) % n;
            wall(rim[j], rim[k], floor[k], floor[j]);
            hole.ids.push_back(rim[j]);
            hole.uv.push_back(at(j));
        }
        return hole;
    }

    // Leading half (alpha -pi/2 .. pi/2): the step from the floor up to the ramp, the ramp up to
    // the rim at u = slot_end.
    const double tan_t = std::tan(L.slot_angle_rad);
    const double us = L.slot_end_u_m;
    std::vector<int> lead;
    for (int j = -q; j <= q; ++j)
        lead.push_back(j);
    std::vector<std::uint32_t> top(lead.size()), end(lead.size());
    for (std::size_t i = 0; i < lead.size(); ++i) {
        const Vec2 p = at(lead[i]);
        // (0, -/+A/2): the ramp meets the floor unless the floor was lowered below the slot
        const bool tip = (i == 0 || i + 1 == lead.size()) && !lowered;
        top[i] = tip ? floor[(lead[i] + n) % n] : m.vertex(f(p.u, p.v, -(C - p.u * tan_t)));
        end[i] = m.vertex(f(us, p.v, 0.0));
    }
    for (std::size_t i = 0; i + 1 < lead.size(); ++i) {
        const std::uint32_t f0 = floor[(lead[i] + n) % n], f1 = floor[(lead[i + 1] + n) % n];
        wall(top[i], top[i + 1], f1, f0);               // step, facing the floor
        m.quad(top[i], end[i], end[i + 1], top[i + 1]); // ramp, facing out
    }
    // Trailing half on the rim (alpha pi/2 .. 3 pi/2), full depth.
    for (int j = q; j <= 3 * q; ++j)
        rim[j] = m.vertex(f(at(j).u, at(j).v, 0.0));
    for (int j = q; j < 3 * q; ++j) {
        if (lowered && j == q) { // the ramp's tip splits the wall's edge rim[q] - floor[q]
            const std::uint32_t t = top.back();
            m.triangle(rim[j], rim[j + 1], t);
            m.triangle(rim[j + 1], floor[j + 1], t);
            m.triangle(floor[j + 1], floor[j], t);
        } else if (lowered && j + 1 == 3 * q) { // ... and rim[3q] - floor[3q]
            const std::uint32_t t = top.front();
            m.triangle(rim[j], rim[j + 1], t);
            m.triangle(rim[j], t, floor[j + 1]);
            m.triangle(rim[j], floor[j + 1], floor[j]);
        } else {
            wall(rim[j], rim[j + 1], floor[j + 1], floor[j]);
        }
    }
    // Slot sides (y = -A/2 and +A/2): triangles from the rim edge down to the ramp edge.
    m.triangle(rim[3 * q], end.front(), top.front());
    m.triangle(end.back(), rim[q], top.back());

    for (int j = q; j <= 3 * q; ++j) {
        hole.ids.push_back(rim[j]);
        hole.uv.push_back(at(j));
    }
    for (std::size_t i = 0; i < lead.size(); ++i) {
        hole.ids.push_back(end[i]);
        hole.uv.push_back({us, at(lead[i]).v});
    }
    return hole;
}

// A convex hull: spherical cap of base radius d/2 and height h at (0, y_h).
Hole build_hull(MeshBuilder& m, const CellWheelLayout& L, const CellFrame& f, double y_h) {
    const double rs = L.hull_sphere_radius_m, h = L.hull_height_m;
    const double rho0 = 0.5 * L.hull_base_diameter_m;
    const double beta0 = std::asin(std::min(1.0, rho0 / rs));
    const double beta1 = 0.5 * beta0;
    const double rho1 = rs * std::sin(beta1), w1 = (h - rs) + rs * std::cos(beta1);
    Hole hole;
    std::vector<std::uint32_t> ring(hull_segments);
    for (int i = 0; i < hull_segments; ++i) {
        const double a = 2.0 * pi * i / hull_segments;
        const Vec2 p{rho0 * std::cos(a), y_h + rho0 * std::sin(a)};
        hole.ids.push_back(m.vertex(f(p.u, p.v, 0.0)));
        hole.uv.push_back(p);
        ring[i] = m.vertex(f(rho1 * std::cos(a), y_h + rho1 * std::sin(a), w1));
    }
    const std::uint32_t apex = m.vertex(f(0.0, y_h, h));
    for (int i = 0; i < hull_segments; ++i) {
        const int k = (i + 1) % hull_segments;
        m.quad(hole.ids[i], hole.ids[k], ring[k], ring[i]);
        m.triangle(ring[i], ring[k], apex);
    }
    return hole;
}

// Around the rim: tiles in increasing angle are cells z-1, z-2, ..., 0; each tile's three
// columns (rim before the cell, the cell's block, rim after) in ncol samples each.
struct RimColumns {
    int ncol[3] = {0, 0, 0};
    int per_tile = 0;
    std::vector<double> angle; // world angle of each rim sample, increasing
    int first(int t, int c) const {
        return t * per_tile + (c == 0 ? 0 : c == 1 ? ncol[0] : ncol[0] + ncol[1]);
    }
};

RimColumns rim_columns(const CellWheelLayout& L) {
    const double R = L.wheel_radius_m;
    const int z = L.cells;
    const double step = R * max_facet_rad;
    const double cols[4] = {L.tile_u_lo_m, L.block_u_lo_m, L.block_u_hi_m, L.tile_u_hi_m};
    RimColumns rc;
    for (int c = 0; c < 3; ++c)
        rc.ncol[c] = parts_for(cols[c + 1] - cols[c], step);
    rc.per_tile = rc.ncol[0] + rc.ncol[1] + rc.ncol[2];
    for (int t = 0; t < z; ++t) {
        const double phi = L.cell_phi_rad(z - 1 - t);
        for (int c = 0; c < 3; ++c)
            for (int s = 0; s < rc.ncol[c]; ++s)
                rc.angle.push_back(phi + (cols[c] + (cols[c + 1] - cols[c]) * s / rc.ncol[c]) / R);
    }
    return rc;
}

// Across the axle: the bands of every row (rim, hull, rim, cell, rim, hull, rim) and their y
// samples.
struct AxleBands {
    std::vector<double> ys; // y samples
    std::vector<int> lo;    // first y sample of each band
    std::vector<int> n;     // segments of each band
    std::vector<Band> kind;
    std::vector<int> row;
};

// The band breaks of every row, sorted, duplicates dropped.
std::vector<double> band_breaks(const CellWheelLayout& L) {
    std::vector<double> breaks;
    for (int r = 0; r < L.rows; ++r) {
        const double yc = L.row_centre_y_m(r);
        for (double s : {-1.0, 1.0}) {
            breaks.push_back(yc + s * 0.5 * L.row_width_m);
            breaks.push_back(yc + s * L.cell_band_half_m);
            if (L.has_hulls) {
                breaks.push_back(yc + s * L.hull_band_inner_m);
                breaks.push_back(yc + s * L.hull_band_outer_m);
            }
        }
    }
    std::sort(breaks.begin(), breaks.end());
    std::vector<double> uniq;
    for (double b : breaks)
        if (uniq.empty() || b - uniq.back() > 1e-9)
            uniq.push_back(b);
    return uniq;
}

AxleBands axle_bands(const CellWheelLayout& L) {
    const std::vector<double> uniq = band_breaks(L);
    AxleBands ab;
    for (std::size_t b = 0; b + 1 < uniq.size(); ++b) {
        const double y0 = uniq[b], y1 = uniq[b + 1], ym = 0.5 * (y0 + y1);
        const int r =
            std::clamp(static_cast<int>(std::floor((ym + 0.5 * L.wheel_width_m) / L.row_width_m)),
                       0, L.rows - 1);
        const double yl = ym - L.row_centre_y_m(r);
        Band kind = Band::plain;
        if (std::abs(yl) < L.cell_band_half_m)
            kind = Band::cell;
        else if (L.has_hulls && std::abs(yl) > L.hull_band_inner_m &&
                 std::abs(yl) < L.hull_band_outer_m)
            kind = yl > 0 ? Band::hull_plus : Band::hull_minus;
        const int nb = kind == Band::plain ? 1 : parts_for(y1 - y0, y_band_step_m);
        ab.lo.push_back(static_cast<int>(ab.ys.size()));
        ab.n.push_back(nb);
        ab.kind.push_back(kind);
        ab.row.push_back(r);
        for (int s = 0; s < nb; ++s)
            ab.ys.push_back(y0 + (y1 - y0) * s / nb);
    }
    ab.ys.push_back(uniq.back());
    return ab;
}

// The rim grid's vertices, (angle sample, y sample), angle wrapping round.
struct RimGrid {
    std::vector<std::uint32_t> ids;
    int M = 0, NY = 0;
    std::uint32_t operator()(int a, int k) const {
        return ids[static_cast<std::size_t>(((a % M) + M) % M) * (NY + 1) + k];
    }
};

RimGrid rim_grid(MeshBuilder& m, double R, const RimColumns& rc, const AxleBands& ab) {
    RimGrid g;
    g.M = static_cast<int>(rc.angle.size());
    g.NY = static_cast<int>(ab.ys.size()) - 1;
    g.ids.resize(static_cast<std::size_t>(g.M) * (g.NY + 1));
    for (int a = 0; a < g.M; ++a)
        for (int k = 0; k <= g.NY; ++k)
            g.ids[static_cast<std::size_t>(a) * (g.NY + 1) + k] =
                m.vertex(Vec3(R * std::sin(rc.angle[a]), ab.ys[k], R * std::cos(rc.angle[a])));
    return g;
}

// The pocket or cap in the block of tile t, band b (cell `cell`, row r), stitched to the block's
// boundary (counter-clockwise in (u, y - row centre)).
Result<void> close_block(MeshBuilder& m, const CellWheelLayout& L, const RimColumns& rc,
                         const AxleBands& ab, const RimGrid& gid, int t, std::size_t b,
                         WheelMeshStats& st) {
    const double R = L.wheel_radius_m;
    const int cell = L.cells - 1 - t;
    const int k0 = ab.lo[b], nk = ab.n[b], r = ab.row[b];
    const int a_col = rc.first(t, 1);
    const CellFrame f{R, L.cell_phi_rad(cell), L.row_centre_y_m(r)};
    std::vector<std::uint32_t> oid;
    std::vector<Vec2> ouv;
    auto push = [&](int a, int k) {
        oid.push_back(gid(a, k));
        ouv.push_back({R * (rc.angle[static_cast<std::size_t>(a)] - f.phi), ab.ys[k] - f.y_row});
    };
    const int a1 = a_col + rc.ncol[1];
    for (int a = a_col; a < a1; ++a)
        push(a, k0);
    for (int k = k0; k < k0 + nk; ++k)
        push(a1, k);
    for (int a = a1; a > a_col; --a)
        push(a, k0 + nk);
    for (int k = k0 + nk; k > k0; --k)
        push(a_col, k);
    const std::size_t before = m.triangle_count();
    Hole hole;
    std::string what;
    if (ab.kind[b] == Band::cell) {
        hole = build_pocket(m, L, f);
        if (t == 0 && r == 0)
            st.pocket_triangles = m.triangle_count() - before;
        what = "cell " + std::to_string(cell) + " of row " + std::to_string(r);
    } else {
        const double hull_sign = cell % 2 == 0 ? 1.0 : -1.0;
        hole = build_hull(m, L, f, hull_sign * L.hull_distance_m);
        if (st.hull_triangles == 0)
            st.hull_triangles = m.triangle_count() - before;
        what = "hull of cell " + std::to_string(cell) + " of row " + std::to_string(r);
    }
    return stitch_loops(m, oid, ouv, hole.ids, hole.uv, "rim around the " + what);
}

// One tile (cell `L.cells - 1 - t`): the rim quads of every band, the block of a band that holds
// the cell or its hull left open and closed by close_block.
Result<void> build_tile(MeshBuilder& m, const CellWheelLayout& L, const RimColumns& rc,
                        const AxleBands& ab, const RimGrid& gid, int t, WheelMeshStats& st) {
    const int cell = L.cells - 1 - t;
    const double hull_sign = cell % 2 == 0 ? 1.0 : -1.0;
    for (std::size_t b = 0; b < ab.kind.size(); ++b) {
        const int k0 = ab.lo[b], nk = ab.n[b];
        const Band kind = ab.kind[b];
        const bool hole_here = kind == Band::cell || (kind == Band::hull_plus && hull_sign > 0) ||
                               (kind == Band::hull_minus && hull_sign < 0);
        for (int c = 0; c < 3; ++c) {
            const int a0 = rc.first(t, c);
            if (c == 1 && hole_here)
                continue;
            for (int a = a0; a < a0 + rc.ncol[c]; ++a)
                for (int k = k0; k < k0 + nk; ++k)
                    m.quad(gid(a, k), gid(a + 1, k), gid(a + 1, k + 1), gid(a, k + 1));
        }
        if (hole_here)
            if (auto s = close_block(m, L, rc, ab, gid, t, b, st); !s)
                return s.error();
    }
    return {};
}

} // namespace

Result<geometry::TriangleMesh> build_wheel_mesh(const CellWheelLayout& L, WheelMeshStats* stats) {
    const int z = L.cells;
    MeshBuilder m;
    WheelMeshStats st;
    st.ellipse_segments = ellipse_segments;
    st.hull_segments = hull_segments;
    const RimColumns rc = rim_columns(L);
    st.rim_segments = static_cast<int>(rc.angle.size());
    const AxleBands ab = axle_bands(L);
    const RimGrid gid = rim_grid(m, L.wheel_radius_m, rc, ab);
    for (int t = 0; t < z; ++t)
        if (auto s = build_tile(m, L, rc, ab, gid, t, st); !s)
            return s.error();
    const std::size_t cells_and_rim = m.triangle_count();

    // Side faces: fans from the axle to the rim edge.
    for (const int k : {0, gid.NY}) {
        const std::uint32_t c = m.vertex(Vec3(0.0, ab.ys[k], 0.0));
        const Vec3 facing(0.0, k == 0 ? -1.0 : 1.0, 0.0);
        for (int a = 0; a < gid.M; ++a)
            m.triangle_facing(c, gid(a, k), gid(a + 1, k), facing);
    }
    st.side_triangles = m.triangle_count() - cells_and_rim;
    st.rim_triangles = cells_and_rim - static_cast<std::size_t>(z) * L.rows * st.pocket_triangles -
                       (L.has_hulls ? static_cast<std::size_t>(z) * L.rows * st.hull_triangles : 0);
    if (stats)
        *stats = st;
    return m.build("cell wheel");
}

} // namespace sowsim::meters::detail
