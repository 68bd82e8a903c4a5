// Convex-hull special-hole cell wheel for ginseng (devices.md §1) as DEM walls: the wheel with its
// cells (elliptical pockets, guide slots) and convex hulls, the brush wheel, the hopper holding
// the declared seed layer over the fill zone, the guard shell from the brush to the drop point,
// the pockets, zones, insertion and outlet regions. Dimensions, frame and readings:
// cell_wheel_layout.hpp; the wheel mesh: cell_wheel_rim.hpp.
#include "sowsim/meters/meter_geometry.hpp"

#include "cell_wheel_layout.hpp"
#include "cell_wheel_rim.hpp"
#include "every_part.hpp"
#include "mesh_building.hpp"

#include "sowsim/analytic/kinematics.hpp"
#include "sowsim/geometry/mesh_generators.hpp"
#include "sowsim/scene/job.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numbers>
#include <string>

namespace sowsim::meters {
namespace {

constexpr double pi = std::numbers::pi;
constexpr double max_facet_rad = 4.0 * pi / 180.0;
constexpr const char* wheel_material = "ABS (cell wheel, brush bristles)";
constexpr const char* housing_material = "stainless steel (meter housing)";

std::string num(double v) {
    char b[32];
    std::snprintf(b, sizeof b, "%.3g", v);
    return b;
}

double wrap_2pi(double a) {
    a = std::fmod(a, 2.0 * pi);
    return a < 0.0 ? a + 2.0 * pi : a;
}

// Tuft k of the brush envelope, counted from the wheel's -y face.
Result<geometry::TriangleMesh> brush_mesh(const detail::CellWheelLayout& L, int k) {
    geometry::CylinderMeshSpec spec;
    spec.base_center =
        L.brush_axis_point + Vec3(0.0, -0.5 * L.wheel_width_m + k * L.brush_tuft_width_m, 0.0);
    spec.axis_dir = Vec3::UnitY();
    spec.radius_m = L.brush_contact_radius_m;
    spec.length_m = L.brush_tuft_width_m;
    spec.segments = static_cast<int>(std::ceil(2.0 * pi / max_facet_rad));
    spec.axial_divisions = 1;
    spec.cap_rings = 1;
    auto mesh = geometry::make_cylinder_mesh(spec);
    if (!mesh)
        return Error{ErrorCode::internal, "brush mesh: " + mesh.error().message, {}};
    return mesh;
}

// Radial unit vector (world, in the x-z plane) of bristle-tip row k round the brush at t = 0.
Vec3 tip_row_dir(const detail::CellWheelLayout& L, int k) {
    const double a = 2.0 * pi * k / L.brush_tip_rows;
    return Vec3(std::sin(a), 0.0, std::cos(a));
}

// Bristle-tip bar of row k over the cell band of wheel row `row`: a round bar across the axle
// whose outer side lies on the tip circle (down to a seated seed's top at the contact).
Result<geometry::TriangleMesh> tip_bar_mesh(const detail::CellWheelLayout& L, int row, int k) {
    geometry::CylinderMeshSpec spec;
    const double rc = L.brush_tip_radius_m - L.brush_tip_bar_radius_m;
    spec.base_center = L.brush_axis_point + rc * tip_row_dir(L, k) +
                       Vec3(0.0, L.row_centre_y_m(row) - L.cell_band_half_m, 0.0);
    spec.axis_dir = Vec3::UnitY();
    spec.radius_m = L.brush_tip_bar_radius_m;
    spec.length_m = 2.0 * L.cell_band_half_m;
    spec.segments = 12;
    spec.axial_divisions = 1;
    spec.cap_rings = 1;
    auto mesh = geometry::make_cylinder_mesh(spec);
    if (!mesh)
        return Error{ErrorCode::internal, "bristle tip mesh: " + mesh.error().message, {}};
    return mesh;
}

// Upstream and downstream walls and the two side plates of the seed box. One row: the plates
// stand over the rim, their lower edge an arc hopper_gap above it; several rows: at the faces.
Result<geometry::TriangleMesh> hopper_mesh(const detail::CellWheelLayout& L) {
    detail::MeshBuilder m;
    const double ys = L.hopper_half_width_m;
    const double top = L.hopper_top_z_m;
    m.rectangle(Vec3(L.upstream_x_m, -ys, L.upstream_bottom_z_m), Vec3(0.0, 2.0 * ys, 0.0),
                Vec3(0.0, 0.0, top - L.upstream_bottom_z_m), 1, 1);
    const double zb = L.brush_axis_point.z();
    if (top > zb + 1e-3) // below the brush axle the brush itself closes the box
        m.rectangle(Vec3(L.downstream_x_m, -ys, zb), Vec3(0.0, 2.0 * ys, 0.0),
                    Vec3(0.0, 0.0, top - zb), 1, 1);
    const double x_end = std::max(L.nip_x_m, L.downstream_x_m) + 5e-3;
    if (ys > 0.5 * L.wheel_width_m) {
        const double z_low = L.hopper_low_z_m - 5e-3;
        for (const double s : {-1.0, 1.0})
            m.rectangle(Vec3(L.upstream_x_m, s * ys, z_low), Vec3(x_end - L.upstream_x_m, 0.0, 0.0),
                        Vec3(0.0, 0.0, top - z_low), 1, 1);
    } else {
        const double r = L.wheel_radius_m + L.hopper_gap_m;
        const double a0 = std::asin(std::clamp(L.upstream_x_m / r, -1.0, 1.0));
        const double a1 = std::asin(std::clamp(x_end / r, -1.0, 1.0));
        const int n = std::max(2, static_cast<int>(std::ceil((a1 - a0) / max_facet_rad)));
        for (const double s : {-1.0, 1.0}) {
            std::vector<std::uint32_t> lo, hi;
            for (int i = 0; i <= n; ++i) {
                const double a = a0 + (a1 - a0) * i / n;
                lo.push_back(m.vertex(Vec3(r * std::sin(a), s * ys, r * std::cos(a))));
                hi.push_back(m.vertex(Vec3(r * std::sin(a), s * ys, top)));
            }
            for (int i = 0; i < n; ++i) {
                m.triangle_facing(lo[i], lo[i + 1], hi[i + 1], Vec3(0.0, -s, 0.0));
                m.triangle_facing(lo[i], hi[i + 1], hi[i], Vec3(0.0, -s, 0.0));
            }
        }
    }
    return m.build("hopper");
}

// Guard segment k: a lip rising guard_lip_rise over its leading guard_lip_rad (lying over the
// previous segment's end), then the shell guard_gap above the rim to the next segment's start.
// The plate covers the row's cell band only: a seed a hull carries past the brush is not held
// on the wheel and falls off its side (removed where it leaves the region of interest).
Result<geometry::TriangleMesh> guard_segment_mesh(const detail::CellWheelLayout& L, int row,
                                                  int k) {
    detail::MeshBuilder m;
    const double r = L.wheel_radius_m + L.guard_gap_m;
    const double span = (L.phi_guard_end_rad - L.phi_brush_rad) / L.guard_segments;
    const double a0 = L.phi_brush_rad + k * span;
    const double a1 = std::min(L.phi_guard_end_rad, a0 + span + L.guard_lip_rad);
    const double yc = L.row_centre_y_m(row);
    const double y0 = yc - L.cell_band_half_m, y1 = yc + L.cell_band_half_m;
    std::vector<std::uint32_t> lo, hi;
    auto add = [&](double a, double rr) {
        lo.push_back(m.vertex(Vec3(rr * std::sin(a), y0, rr * std::cos(a))));
        hi.push_back(m.vertex(Vec3(rr * std::sin(a), y1, rr * std::cos(a))));
    };
    add(a0, r + L.guard_lip_rise_m);
    const double s0 = a0 + L.guard_lip_rad;
    const int n = std::max(1, static_cast<int>(std::ceil((a1 - s0) / max_facet_rad)));
    for (int i = 0; i <= n; ++i)
        add(s0 + (a1 - s0) * i / n, r);
    for (std::size_t i = 0; i + 1 < lo.size(); ++i)
        m.quad(lo[i], lo[i + 1], hi[i + 1], hi[i]);
    return m.build("guard segment " + std::to_string(k + 1) + " of row " + std::to_string(row + 1));
}

// Where a seed is falling clear of the wheel: below the brush and the hopper, outside the outlet,
// and farther from the axle than anything that still holds a seed (over a row's cell band the
// guard segment fully open with its lip, elsewhere a seed on a hull; each plus the largest
// seed), in horizontal bands whose inner edge follows that circle.
// Seeds on the rim beside the cell band, past the brush, slide off it there; followed to the
// domain's bottom (~130 mm at up to 1.6 m/s) they set the neighbour rebuilds (a particle moving
// half the skin) to every ~6 steps (dem_coarse probe, 4 spacings: 7778 rebuilds in 47552 steps,
// 2 in 3 of them for such a faller).
std::vector<dem::Box> discard_regions(const detail::CellWheelLayout& L, const dem::Box& domain,
                                      const dem::Box& outlet) {
    const double R = L.wheel_radius_m, seed = L.seed_sphere_max_m;
    const double r_guard =
        R + L.guard_gap_m + L.guard_max_opening_m + L.guard_lip_rise_m + 0.5 * seed;
    const double r_hull = R + (L.has_hulls ? L.hull_height_m : 0.0) + 1.5 * seed;
    const double z_top =
        std::min(L.brush_axis_point.z() - L.brush_radius_m - seed, L.hopper_low_z_m - 5e-3 - seed);
    const double z_bottom = outlet.min.z();
    const double x_clear = std::max(std::fabs(outlet.min.x()), std::fabs(outlet.max.x())) + seed;
    // the guard's bands across the axle (rows in order), the hull bands between and beside them
    std::vector<std::pair<double, double>> y_cuts; // (y_from, circle radius), domain order
    double y = domain.min.y();
    for (int r = 0; r < L.rows; ++r) {
        const double y0 = L.row_centre_y_m(r) - L.cell_band_half_m - 0.5 * seed;
        const double y1 = L.row_centre_y_m(r) + L.cell_band_half_m + 0.5 * seed;
        if (y0 > y)
            y_cuts.push_back({y, r_hull});
        y_cuts.push_back({std::max(y, y0), r_guard});
        y = y1;
    }
    y_cuts.push_back({y, r_hull});
    // Few boxes: the engine screens every seed against their union at every step (which holds
    // the wheel), then against each box. The seeds that fall leave the rim downstream of the
    // brush, on the +x side; upstream the rim rises into the hopper.
    std::vector<std::pair<double, double>> z_bands;
    if (z_top > 0.0 && 0.0 > z_bottom)
        z_bands = {{z_bottom, 0.0}, {0.0, 0.5 * z_top}, {0.5 * z_top, z_top}};
    else if (z_top > z_bottom)
        z_bands = {{z_bottom, z_top}};
    std::vector<dem::Box> out;
    for (const auto& [z0, z1] : z_bands) {
        const double z_near =
            (z0 <= 0.0 && z1 >= 0.0) ? 0.0 : std::min(std::fabs(z0), std::fabs(z1));
        for (std::size_t k = 0; k < y_cuts.size(); ++k) {
            const double ya = y_cuts[k].first;
            const double yb = k + 1 < y_cuts.size() ? y_cuts[k + 1].first : domain.max.y();
            if (!(yb > ya))
                continue;
            // Below the axle nothing holds a seed on the outside of the rim (it faces down, and a
            // hull's leading face moves down at the rim speed, slower than the seed falls), so
            // over a hull band a seed clear of the hull tops is falling there.
            const double r_low = R + (L.has_hulls ? L.hull_height_m : 0.0) + 0.5 * seed;
            const double rc = (z1 <= 0.0 && y_cuts[k].second == r_hull) ? r_low : y_cuts[k].second;
            const double x_in =
                std::max(x_clear, std::sqrt(std::max(0.0, rc * rc - z_near * z_near)));
            if (domain.max.x() > x_in)
                out.push_back({Vec3(x_in, ya, z0), Vec3(domain.max.x(), yb, z1)});
        }
    }
    return out;
}

void add_bounds(geometry::Aabb& box, const geometry::TriangleMesh& mesh) {
    const geometry::Aabb b = mesh.bounds();
    box.add(b.lo);
    box.add(b.hi);
}

// The meshes of every part, as the layout gives them (tips and guard segments row-major: wheel
// row, then tip row or segment), with their triangle counts.
struct PartMeshes {
    geometry::TriangleMesh wheel, hopper;
    std::vector<geometry::TriangleMesh> brush, tips, guard;
    detail::WheelMeshStats stats;
};

struct TriangleCounts {
    std::size_t wheel = 0, brush = 0, tips = 0, hopper = 0, guard = 0;
    std::size_t total() const { return wheel + brush + tips + hopper + guard; }
};

std::size_t triangles_of(const std::vector<geometry::TriangleMesh>& meshes) {
    std::size_t n = 0;
    for (const auto& m : meshes)
        n += m.triangle_count();
    return n;
}

Result<PartMeshes> build_part_meshes(const detail::CellWheelLayout& L) {
    PartMeshes p;
    auto wheel = detail::build_wheel_mesh(L, &p.stats);
    if (!wheel)
        return wheel.error();
    p.wheel = std::move(*wheel);
    for (int k = 0; k < L.brush_tufts; ++k) {
        auto tuft = brush_mesh(L, k);
        if (!tuft)
            return tuft.error();
        p.brush.push_back(std::move(*tuft));
    }
    for (int r = 0; r < L.rows; ++r)
        for (int k = 0; k < L.brush_tip_rows; ++k) {
            auto bar = tip_bar_mesh(L, r, k);
            if (!bar)
                return bar.error();
            p.tips.push_back(std::move(*bar));
        }
    auto hopper = hopper_mesh(L);
    if (!hopper)
        return hopper.error();
    p.hopper = std::move(*hopper);
    for (int r = 0; r < L.rows; ++r)
        for (int k = 0; k < L.guard_segments; ++k) {
            auto seg = guard_segment_mesh(L, r, k);
            if (!seg)
                return seg.error();
            p.guard.push_back(std::move(*seg));
        }
    return p;
}

// Every part's bounds, the triangle counts (before the meshes move into the parts).
geometry::Aabb bounds_of(const PartMeshes& p) {
    geometry::Aabb box;
    add_bounds(box, p.wheel);
    for (const auto& tuft : p.brush)
        add_bounds(box, tuft);
    for (const auto& bar : p.tips)
        add_bounds(box, bar);
    add_bounds(box, p.hopper);
    for (const auto& seg : p.guard)
        add_bounds(box, seg);
    return box;
}

TriangleCounts count_triangles(const PartMeshes& p) {
    return {p.wheel.triangle_count(), triangles_of(p.brush), triangles_of(p.tips),
            p.hopper.triangle_count(), triangles_of(p.guard)};
}

// The brush tufts: each turns at the brush speed and gives way along the wheel radius (fixed in
// the world).
void add_brush_tufts(const detail::CellWheelLayout& L, std::vector<geometry::TriangleMesh>& brush,
                     const geometry::RigidMotion& motion, MeterGeometry& out) {
    for (int k = 0; k < L.brush_tufts; ++k) {
        SpringFollower b;
        b.direction = L.brush_direction;
        b.direction_in_world = true;
        b.mass_kg = L.brush_mass_kg;
        b.preload_n = L.brush_preload_n;
        b.stiffness_n_m = L.brush_stiffness_n_m;
        b.damping_n_s_m = L.brush_damping_n_s_m;
        b.max_opening_m = L.brush_max_opening_m;
        char name[32];
        std::snprintf(name, sizeof name, "brush_%02d", k + 1);
        out.parts.push_back({name, PartRole::sprung, std::move(brush[static_cast<std::size_t>(k)]),
                             motion, wheel_material, b});
    }
}

// The bristle-tip bars: each turns with the brush and gives way as a bent bristle's tip does: in
// towards the axle and back against the turn (the slide is in the brush's own frame).
void add_tip_bars(const detail::CellWheelLayout& L, std::vector<geometry::TriangleMesh>& tips,
                  const geometry::RigidMotion& motion, MeterGeometry& out) {
    for (int j = 0; j < L.rows * L.brush_tip_rows; ++j) {
        SpringFollower tip;
        const Vec3 out_dir = tip_row_dir(L, j % L.brush_tip_rows);
        const Vec3 turn_dir =
            (L.brush_omega_rad_s >= 0.0 ? 1.0 : -1.0) * Vec3::UnitY().cross(out_dir);
        tip.direction =
            -std::cos(L.brush_tip_bend_rad) * out_dir - std::sin(L.brush_tip_bend_rad) * turn_dir;
        tip.direction_in_world = false;
        tip.mass_kg = L.brush_tip_mass_kg;
        tip.preload_n = L.brush_tip_preload_n;
        tip.stiffness_n_m = L.brush_tip_stiffness_n_m;
        tip.damping_n_s_m = L.brush_tip_damping_n_s_m;
        tip.max_opening_m = L.brush_tip_max_opening_m;
        char name[40];
        if (L.rows == 1)
            std::snprintf(name, sizeof name, "bristle_tips_%02d", j + 1);
        else
            std::snprintf(name, sizeof name, "bristle_tips_r%d_%02d", j / L.brush_tip_rows + 1,
                          j % L.brush_tip_rows + 1);
        out.parts.push_back({name, PartRole::sprung, std::move(tips[static_cast<std::size_t>(j)]),
                             motion, wheel_material, tip});
    }
}

// The guard segments, each sprung along its mid radius.
void add_guard_segments(const detail::CellWheelLayout& L,
                        std::vector<geometry::TriangleMesh>& guard, MeterGeometry& out) {
    const double span = (L.phi_guard_end_rad - L.phi_brush_rad) / L.guard_segments;
    for (int j = 0; j < L.rows * L.guard_segments; ++j) {
        const int k = j % L.guard_segments;
        const double mid = L.phi_brush_rad + (k + 0.5) * span;
        SpringFollower plate;
        plate.direction = Vec3(std::sin(mid), 0.0, std::cos(mid));
        plate.mass_kg = L.guard_mass_kg;
        plate.preload_n = L.guard_preload_n;
        plate.stiffness_n_m = L.guard_stiffness_n_m;
        plate.max_opening_m = L.guard_max_opening_m;
        char name[32];
        if (L.rows == 1)
            std::snprintf(name, sizeof name, "guard_%02d", k + 1);
        else
            std::snprintf(name, sizeof name, "guard_r%d_%02d", j / L.guard_segments + 1, k + 1);
        out.parts.push_back({name, PartRole::sprung, std::move(guard[static_cast<std::size_t>(j)]),
                             geometry::RigidMotion::stationary(), housing_material, plate});
    }
}

// The parts in the order the frames and the export list them: wheel, brush tufts, bristle tips,
// hopper, guard segments.
Result<void> add_parts(const detail::CellWheelLayout& L, PartMeshes& p, MeterGeometry& out) {
    auto wheel_motion = geometry::RigidMotion::rotating(Vec3::Zero(), Vec3::UnitY(), L.omega_rad_s);
    auto brush_motion =
        geometry::RigidMotion::rotating(L.brush_axis_point, Vec3::UnitY(), L.brush_omega_rad_s);
    if (!wheel_motion || !brush_motion)
        return Error{ErrorCode::internal, "cell wheel: rotation could not be set up", {}};
    out.parts.push_back({"wheel", PartRole::rotor, std::move(p.wheel), *wheel_motion,
                         wheel_material, std::nullopt});
    add_brush_tufts(L, p.brush, *brush_motion, out);
    add_tip_bars(L, p.tips, *brush_motion, out);
    out.parts.push_back({"hopper", PartRole::stationary, std::move(p.hopper),
                         geometry::RigidMotion::stationary(), housing_material, std::nullopt});
    add_guard_segments(L, p.guard, out);
    out.rotor_part = 0;
    return {};
}

// Angles are measured from the upstream hopper wall, so the zones increase in the order a
// pocket meets them: fill start 0 < fill end < readout < release < 2 pi.
void set_zones(const detail::CellWheelLayout& L, MeterGeometry& out) {
    out.rotor.point_m = Vec3::Zero();
    out.rotor.dir = Vec3::UnitY();
    out.rotor.angle_reference_dir = Vec3(std::sin(L.phi_ref_rad), 0.0, std::cos(L.phi_ref_rad));
    out.rotor.omega_rad_s = L.omega_rad_s;
    out.fill_start_rad = 0.0;
    out.fill_end_rad = L.phi_brush_rad - L.phi_ref_rad;
    out.readout_rad = L.phi_readout_rad - L.phi_ref_rad;
    out.release_rad = L.phi_release_rad - L.phi_ref_rad;
}

// Pockets: a seed of the mean thickness lying on the floor of the cell. Returns the pocket
// centre's depth below the rim.
double add_pockets(const detail::CellWheelLayout& L, MeterGeometry& out) {
    const double R = L.wheel_radius_m;
    const double centre_depth =
        L.floor_depth_m - 0.5 * std::min(L.seed_mean_thickness_m, L.cell_depth_m);
    for (int r = 0; r < L.rows; ++r) {
        for (int k = 0; k < L.cells; ++k) {
            const double phi = L.cell_phi_rad(k);
            Pocket p;
            p.index = r * L.cells + k;
            p.row = r;
            p.part = 0;
            p.centre_m = Vec3((R - centre_depth) * std::sin(phi), L.row_centre_y_m(r),
                              (R - centre_depth) * std::cos(phi));
            p.capture_radius_m = 0.5 * L.opening_m;
            p.phase0_rad = wrap_2pi(phi - L.phi_ref_rad);
            out.pockets.push_back(p);
        }
    }
    return centre_depth;
}

// Seed layer: inserted anywhere in the hopper from just above the hull tops to 2 mm over the
// layer top, so the empty hopper fills where the seeds belong (a seed dropped from above
// the layer falls ~55 mm and meets a hull at ~1.1 m/s) and a top-up lands in the free space
// at the top of the bed; counted over the layer. The box keeps clear of the upstream wall,
// the side plates and the brush (its largest x free of the bristle tips' circle over the
// box's heights).
Result<void> set_seed_source(const detail::CellWheelLayout& L, MeterGeometry& out) {
    const double R = L.wheel_radius_m, mm = 1e-3;
    const double src_lo = R + (L.has_hulls ? L.hull_height_m : 0.0) + 0.5 * mm;
    const double src_hi = L.layer_top_z_m + 2.0 * mm;
    double x_right = L.upstream_x_m;
    for (int i = 0; i <= 400; ++i) {
        const double x = L.upstream_x_m + (L.nip_x_m - L.upstream_x_m) * i / 400.0;
        bool clear = x <= L.downstream_x_m;
        for (int k = 0; k <= 100 && clear; ++k)
            clear = !L.inside_tip_circle(x, src_lo + (src_hi - src_lo) * k / 100.0);
        if (!clear)
            break;
        x_right = x;
    }
    const double ys = std::min(L.hopper_half_width_m, 0.5 * L.wheel_width_m) - 0.5 * mm;
    out.seed_source.min = Vec3(L.upstream_x_m + 0.5 * mm, -ys, src_lo);
    out.seed_source.max = Vec3(x_right - 0.5 * mm, ys, src_hi);
    out.seed_region.min = Vec3(L.upstream_x_m, -L.hopper_half_width_m, L.hopper_low_z_m);
    out.seed_region.max = Vec3(L.nip_x_m, L.hopper_half_width_m, L.layer_top_z_m);
    out.seeds_to_keep = L.seeds_to_keep;
    if (!out.seed_source.valid())
        return Error::at(ErrorCode::invalid_value, "/scene/geometry/brush_diameter_mm",
                         "no room to insert seeds between the upstream wall and the brush");
    return {};
}

// The time step's impact speed (impact_speed.hpp): the cells carry their seeds down to the
// drop point, where a seed leaves its cell at the rim speed a few mm above the outlet, so the
// lowest cell does not bound a fall (the default rule charged 2R + layer, ~2.06 m/s here).
// Two falls end on a part: an inserted seed's, from the box top onto the floor of an empty
// cell under the box's end farthest from the wheel top (the lowest surface below the box),
// and a seed's that leaves the rim beside the cell band past the brush (on a hull top at
// the brush contact), which can meet a hull down to the axle's height; below it the rim
// turns away under the seed and the discard boxes take it out.
void set_free_fall(const detail::CellWheelLayout& L, MeterGeometry& out) {
    const double R = L.wheel_radius_m, mm = 1e-3;
    const double x_edge =
        std::max(std::fabs(out.seed_source.min.x()), std::fabs(out.seed_source.max.x()));
    const double r_floor = R - L.floor_depth_m;
    const double fall_insert =
        out.seed_source.max.z() - std::sqrt(std::max(0.0, r_floor * r_floor - x_edge * x_edge));
    const double fall_side =
        (R + (L.has_hulls ? L.hull_height_m : 0.0) + 0.5 * L.seed_sphere_max_m) *
        std::cos(L.phi_brush_rad);
    out.highest_free_fall_m = std::max(fall_insert, fall_side);
    out.highest_free_fall_basis =
        fall_insert >= fall_side
            ? "from the insertion box top onto the floor of an empty cell under the box's "
              "outer end (x " +
                  num(x_edge / mm) + " mm; longer than the " + num(fall_side / mm) +
                  " mm of a seed leaving the rim past the brush; the cells carry their seeds "
                  "down to the drop point)"
            : "of a seed leaving the rim past the brush from a hull top to the axle's height "
              "(longer than the " +
                  num(fall_insert / mm) +
                  " mm from the insertion box top onto an empty cell's floor; the cells carry "
                  "their seeds down to the drop point)";
}

// Release: the wheel bottom; the outlet box just below it; the domain round every part, the
// outlet and the insertion box; the discard boxes.
void set_outlet_and_domain(const detail::CellWheelLayout& L, geometry::Aabb box,
                           MeterGeometry& out) {
    const double R = L.wheel_radius_m, mm = 1e-3;
    out.drop_point_m = Vec3(0.0, 0.0, -R);
    out.travel_dir = Vec3::UnitX(); // the cell moves along -x at the bottom: backward
    const double ox = std::max(0.5 * R, 20.0 * mm);
    out.outlet.min = Vec3(-ox, -0.5 * L.wheel_width_m - 5.0 * mm, -R - 12.0 * mm);
    out.outlet.max = Vec3(ox, 0.5 * L.wheel_width_m + 5.0 * mm, -R - 2.0 * mm);
    box.add(out.outlet.min);
    box.add(out.outlet.max);
    box.add(out.seed_source.max);
    box.inflate(20.0 * mm);
    out.domain = {box.lo, box.hi};
    out.discard_regions = discard_regions(L, out.domain, out.outlet);
}

std::string clearance_mm(const detail::CellWheelLayout& L) {
    char clearance[32];
    std::snprintf(clearance, sizeof clearance, "%.2f", L.rim_clearance_m / 1e-3);
    return clearance;
}

std::vector<std::string> left_out_parts(const detail::CellWheelLayout& L,
                                        const MeterGeometry& out) {
    const double mm = 1e-3;
    const std::string clearance = clearance_mm(L);
    std::vector<std::string> left = {
        "frame and drive chain: carry no seed; the wheel and the brush turn at prescribed speeds",
        "torsion-spring ejector: the seed falls from the open cell at the drop point and the "
        "release is taken where it enters the outlet region below it",
        "toothed plate that cleans the brush: the brush is an envelope that holds no seeds",
        std::string("guard plate flex: the sprung plate is ") + std::to_string(L.guard_segments) +
            " rigid segments over each row's cell band, each sprung along its mid radius "
            "(preload " +
            num(L.guard_preload_n) + " N, " + num(L.guard_stiffness_n_m) + " N/m, " +
            num(L.guard_mass_kg * 1e3) + " g, our figures), " + clearance +
            " mm above the rim when closed",
        std::string("brush bristles: the bent-tip envelope (") +
            num(L.brush_contact_radius_m / mm) + " mm, " + clearance +
            " mm above the rim when closed) turns at the brush speed in " +
            std::to_string(L.brush_tufts) + " tufts of " + num(L.brush_tuft_width_m / mm) +
            " mm across the wheel, each giving way on its own along the wheel radius through "
            "its axle against " +
            num(L.brush_preload_n) + " N + " + num(L.brush_stiffness_n_m) + " N/m (" +
            num(L.brush_mass_kg * 1e3) + " g, " + num(L.brush_damping_n_s_m) +
            " N s/m; our figures, up to " + num(L.brush_max_opening_m / mm) +
            " mm): single bristles bending round a seed within a tuft are not modelled",
        std::string("brush bristle tips: over the cell band the tips reach ") +
            num((L.brush_tip_radius_m - L.brush_contact_radius_m) / mm) +
            " mm past the envelope (" + num(L.brush_tip_depth_m / mm) +
            " mm below the rim at the contact: the top of the largest seed seated on the floor; "
            "bristles springing deeper into an empty mouth, and bending round a seated seed, are "
            "not modelled) as " +
            std::to_string(L.brush_tip_rows) + " round bars (" +
            num(2.0 * L.brush_tip_bar_radius_m / mm) +
            " mm thick) round the brush, each giving way along a bent bristle's tip path, " +
            num(L.brush_tip_bend_rad * 180.0 / pi) +
            " deg off the radius in towards the brush axle and back against its turn, up to " +
            num(L.brush_tip_max_opening_m / mm) +
            " mm (inside the fully lifted envelope: no stop a seed can meet); the bent "
            "bristles over the solid rim are the envelope",
        "seed tube, belt and the fall to the bed: the flight is the free-flight stage",
        "wheel hub and shaft: inside the wheel, no seed reaches them",
        "the fall of a seed that leaves the wheel clear of the guard, the brush and the "
        "outlet: it is removed where it falls past the wheel (" +
            std::to_string(out.discard_regions.size()) +
            " boxes outside the guard or hull circle, below the brush), not at the domain's edge",
    };
    if (L.rows == 1)
        left.push_back("the machine's other two rows: one row answers the fill and "
                       "spacing question (rows = 1)");
    return left;
}

std::vector<std::string> stated_assumptions(const detail::CellWheelLayout& L,
                                            const GeometryOptions& options) {
    const double mm = 1e-3;
    std::vector<std::string> a = {
        "cell wheel brush bristles: each of the " + std::to_string(L.brush_tufts) + " tufts (" +
            num(L.brush_tuft_width_m / mm) +
            " mm, no wider than the narrowest seed class) gives way along the wheel radius "
            "against " +
            num(L.brush_preload_n) + " N preload + " + num(L.brush_stiffness_n_m) +
            " N/m, follower mass " + num(L.brush_mass_kg * 1e3) + " g, damping " +
            num(L.brush_damping_n_s_m) +
            " N s/m (not published: the preload holds back a seed the bed pushes, 230 times its "
            "weight; a second seed a cell drives into the brush lifts its tuft)",
        "cell wheel bristle tips: " + std::to_string(L.brush_tip_rows) +
            " rows (one cell width apart on the tip circle) of round bars " +
            num(2.0 * L.brush_tip_bar_radius_m / mm) + " mm thick over the cell band, each " +
            num(L.brush_tip_preload_n) + " N + " + num(L.brush_tip_stiffness_n_m) + " N/m, " +
            num(L.brush_tip_mass_kg * 1e3) + " g, " + num(L.brush_tip_damping_n_s_m) +
            " N s/m, sliding " + num(L.brush_tip_bend_rad * 180.0 / pi) +
            " deg off the brush radius, in and back against the turn, reaching " +
            num(L.brush_tip_depth_m / mm) +
            " mm below the rim at the contact (not published: the tips sweep a second seed out "
            "of the slot and ride over the seated one, whose top bounds their reach; a head-on "
            "push bends them back)",
        std::string("cell wheel brush and guard clearance ") + clearance_mm(L) +
            " mm above the rim when closed (not published: the largest seed seated in the cell, " +
            (options.spheres_per_seed > 1 ? std::string("lying flat, its thickness ")
                                          : std::string("its volume-equivalent sphere ")) +
            num(L.seated_height_m / mm) +
            " mm, passes + 0.3 mm, at least 0.5 mm) and bristle cut 2.5 mm (devices.md: 2..3)",
        "cell wheel guard plate: " + std::to_string(L.guard_segments) +
            " sprung segments per row, each " + num(L.guard_preload_n) + " N + " +
            num(L.guard_stiffness_n_m) + " N/m, " + num(L.guard_mass_kg * 1e3) +
            " g (not published: devices.md says only 'flexible guard plate (sprung)')",
    };
    if (L.floor_depth_m > L.cell_depth_m)
        a.push_back(
            "cell wheel storage floor " + num(L.floor_depth_m / mm) + " mm deep instead of " +
            num(L.cell_depth_m / mm) +
            " mm (the opening, the guide slot and its plane as the scene gives them): the level's "
            "one-sphere seed (" +
            num(L.seed_sphere_max_m / mm) + " mm for the largest) is thicker than the seed (" +
            num(L.seed_thickness_max_m / mm) +
            " mm) by that much, so seated it keeps the study's H_max < C margin under the rim");
    return a;
}

using Dimensions = std::vector<std::pair<std::string, double>>;

void add_cell_dimensions(const detail::CellWheelLayout& L, const analytic::CellWheelGeometry& g,
                         double centre_depth, Dimensions& d) {
    const double mm = 1e-3;
    d.push_back({"wheel_radius_mm", L.wheel_radius_m / mm});
    d.push_back({"row_width_mm", L.row_width_m / mm});
    d.push_back({"wheel_width_mm", L.wheel_width_m / mm});
    d.push_back({"cells", double(L.cells * L.rows)});
    d.push_back({"cell_pitch_mm", L.pitch_m / mm});
    d.push_back({"cell_web_mm", L.web_m / mm});
    d.push_back({"cell_gap_between_openings_mm", (L.pitch_m - L.opening_m) / mm});
    d.push_back({"guide_slot_length_mm", L.slot_length_m / mm});
    d.push_back({"storage_depth_mm", L.storage_depth_m / mm});
    d.push_back({"cell_floor_depth_mm", L.floor_depth_m / mm});
    d.push_back({"cell_opening_mm", L.opening_m / mm});
    d.push_back(
        {"guide_slot_length_closed_form_mm",
         analytic::guide_slot_length_mm(g.cell_depth_mm, g.cell_width_mm, L.slot_angle_rad)});
    d.push_back({"hull_height_mm", L.hull_height_m / mm});
    d.push_back({"hull_sphere_radius_mm", L.hull_sphere_radius_m / mm});
    d.push_back({"hulls", L.has_hulls ? double(L.cells * L.rows) : 0.0});
    d.push_back({"pocket_centre_depth_mm", centre_depth / mm});
    d.push_back({"pocket_capture_radius_mm", 0.5 * L.opening_m / mm});
    d.push_back({"meter_speed_rpm", L.meter_speed_rpm});
    d.push_back({"wheel_omega_rad_s", L.omega_rad_s});
    d.push_back({"rim_speed_m_s", L.rim_speed_m_s});
}

void add_brush_dimensions(const detail::CellWheelLayout& L, Dimensions& d) {
    const double mm = 1e-3;
    d.push_back({"brush_cut_mm", L.brush_cut_m / mm});
    d.push_back({"brush_contact_radius_mm", L.brush_contact_radius_m / mm});
    d.push_back({"guard_max_opening_mm", L.guard_max_opening_m / mm});
    d.push_back({"brush_tufts", double(L.brush_tufts)});
    d.push_back({"brush_tuft_width_mm", L.brush_tuft_width_m / mm});
    d.push_back({"brush_preload_n", L.brush_preload_n});
    d.push_back({"brush_stiffness_n_m", L.brush_stiffness_n_m});
    d.push_back({"brush_mass_g", L.brush_mass_kg * 1e3});
    d.push_back({"brush_damping_n_s_m", L.brush_damping_n_s_m});
    d.push_back({"brush_max_opening_mm", L.brush_max_opening_m / mm});
    d.push_back({"brush_tip_rows", double(L.brush_tip_rows)});
    d.push_back({"brush_tip_depth_mm", L.brush_tip_depth_m / mm});
    d.push_back({"brush_tip_radius_mm", L.brush_tip_radius_m / mm});
    d.push_back({"brush_tip_bar_radius_mm", L.brush_tip_bar_radius_m / mm});
    d.push_back({"brush_tip_preload_n", L.brush_tip_preload_n});
    d.push_back({"brush_tip_bend_deg", L.brush_tip_bend_rad * 180.0 / pi});
    d.push_back({"brush_tip_max_opening_mm", L.brush_tip_max_opening_m / mm});
    d.push_back({"guard_lip_rise_mm", L.guard_lip_rise_m / mm});
    d.push_back({"guard_segments", double(L.guard_segments)});
    d.push_back({"guard_preload_n", L.guard_preload_n});
    d.push_back({"guard_stiffness_n_m", L.guard_stiffness_n_m});
    d.push_back({"brush_axis_distance_mm", L.brush_axis_distance_m / mm});
    d.push_back({"brush_omega_rad_s", L.brush_omega_rad_s});
    d.push_back({"brush_envelope_speed_ratio",
                 L.brush_omega_rad_s * L.brush_contact_radius_m / L.rim_speed_m_s});
}

void add_housing_dimensions(const detail::CellWheelLayout& L, const MeterGeometry& out,
                            Dimensions& d) {
    const double mm = 1e-3;
    d.push_back({"fill_angle_deg", L.fill_angle_rad * 180.0 / pi});
    d.push_back({"readout_angle_deg", out.readout_rad * 180.0 / pi});
    d.push_back({"release_angle_deg", out.release_rad * 180.0 / pi});
    d.push_back({"guard_end_angle_deg", (L.phi_guard_end_rad - L.phi_ref_rad) * 180.0 / pi});
    d.push_back({"guard_gap_mm", L.guard_gap_m / mm});
    d.push_back({"rim_clearance_mm", L.rim_clearance_m / mm});
    d.push_back({"largest_seed_sphere_mm", L.seed_sphere_max_m / mm});
    d.push_back({"largest_seed_thickness_mm", L.seed_thickness_max_m / mm});
    d.push_back({"seated_seed_height_mm", L.seated_height_m / mm});
    d.push_back({"hopper_wall_gap_mm", L.hopper_gap_m / mm});
    d.push_back({"hopper_side_gap_mm", L.side_gap_m / mm});
    d.push_back({"hopper_width_mm", 2.0 * L.hopper_half_width_m / mm});
    d.push_back({"hopper_top_mm", L.hopper_top_z_m / mm});
    d.push_back({"seed_layer_top_mm", L.layer_top_z_m / mm});
    d.push_back({"layer_volume_mm3", L.layer_volume_m3 / (mm * mm * mm)});
    d.push_back({"seed_volume_mm3", L.seed_volume_m3 / (mm * mm * mm)});
    d.push_back({"packing_fraction", L.packing_fraction});
    d.push_back({"seeds_to_keep", double(L.seeds_to_keep)});
}

void add_mesh_dimensions(const detail::WheelMeshStats& stats, const TriangleCounts& n,
                         Dimensions& d) {
    d.push_back({"rim_segments", double(stats.rim_segments)});
    d.push_back({"pocket_triangles", double(stats.pocket_triangles)});
    d.push_back({"hull_triangles", double(stats.hull_triangles)});
    d.push_back({"rim_triangles", double(stats.rim_triangles)});
    d.push_back({"triangles_wheel", double(n.wheel)});
    d.push_back({"triangles_brush", double(n.brush)});
    d.push_back({"triangles_hopper", double(n.hopper)});
    d.push_back({"triangles_guard", double(n.guard)});
    d.push_back({"triangles_brush_tips", double(n.tips)});
    d.push_back({"triangles_total", double(n.total())});
}

} // namespace

Result<MeterGeometry> build_cell_wheel_geometry(const scene::Scene& scene,
                                                const GeometryOptions& options) {
    auto layout = detail::cell_wheel_layout(scene, options.spheres_per_seed);
    if (!layout)
        return layout.error();
    const detail::CellWheelLayout& L = *layout;
    auto meshes = build_part_meshes(L);
    if (!meshes)
        return meshes.error();
    const geometry::Aabb box = bounds_of(*meshes);
    const TriangleCounts triangles = count_triangles(*meshes);
    const detail::WheelMeshStats stats = meshes->stats;

    MeterGeometry out;
    if (auto ok = add_parts(L, *meshes, out); !ok)
        return ok.error();
    set_zones(L, out);
    const double centre_depth = add_pockets(L, out);
    if (auto ok = set_seed_source(L, out); !ok)
        return ok.error();
    set_free_fall(L, out);
    set_outlet_and_domain(L, box, out);
    out.left_out = left_out_parts(L, out);
    out.assumptions = stated_assumptions(L, options);

    add_cell_dimensions(L, scene.analytic.cell_wheel.geometry, centre_depth, out.dimensions);
    add_brush_dimensions(L, out.dimensions);
    add_housing_dimensions(L, out, out.dimensions);
    add_mesh_dimensions(stats, triangles, out.dimensions);
    if (options.every_part)
        if (auto ok = detail::add_cell_wheel_every_part(L, out); !ok)
            return ok.error();
    return out;
}

} // namespace sowsim::meters
